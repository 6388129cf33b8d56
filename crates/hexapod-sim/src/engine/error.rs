//! The simulation's one error type, and the checks of settings' ranges that raise it.

use hexapod_kin::{Interval, Quoted};
use thiserror::Error;

/// The most steps a rollout runs (settling and walk: it keeps every step in memory, about
/// 2 kB each), and the longest [`Simulation::hold`](crate::engine::Simulation::hold). Longer
/// runs step a [`Simulation`](crate::engine::Simulation) directly.
pub const MAX_STEPS: u64 = 2_000_000;

/// Checks that `value` is a number in `[lower, upper]`.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    lower: f64,
    upper: f64,
) -> Result<(), SimError> {
    if value >= lower && value <= upper {
        Ok(())
    } else {
        Err(SimError::OutOfRange {
            name,
            value,
            lower,
            upper,
        })
    }
}

/// What can go wrong building or running a simulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A configuration value outside its allowed range (or NaN).
    #[error("{name} = {value} is outside the allowed range [{lower}, {upper}]")]
    OutOfRange {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Smallest allowed value.
        lower: f64,
        /// Largest allowed value.
        upper: f64,
    },
    /// A joint target or torque that is not a finite number, or a target outside the joint's
    /// limits.
    #[error("{what} of joint {joint} = {value} is not allowed ({allowed})")]
    BadJointInput {
        /// "target" or "feed-forward torque".
        what: &'static str,
        /// Joint index (leg-major, 0..18).
        joint: usize,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: String,
    },
    /// The simulation blew up: a state that is not finite, or the robot leaving the scene.
    #[error("simulation diverged at step {step} (t = {time:.4} s): {reason}")]
    Diverged {
        /// Steps done when it was noticed.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// What was seen.
        reason: String,
    },
    /// The robot's geometry cannot be simulated (a mesh collision shape, a foot without
    /// its sphere...).
    #[error(
        "robot geometry{}: {reason}",
        .link.as_deref().map(|l| format!(" of link '{l}'")).unwrap_or_default()
    )]
    Geometry {
        /// The URDF link at fault, when one is.
        link: Option<String>,
        /// What is wrong, and what is allowed.
        reason: String,
    },
    /// The robot cannot be loaded or changed (its URDF, a payload).
    #[error("robot: {0}")]
    Robot(#[from] hexapod_kin::UrdfError),
    /// The force distributor refused its settings.
    #[error("force distributor: {0}")]
    Distributor(#[from] hexapod_dyn::DistributionError),
    /// The gait engine refused its parameters or command.
    #[error("gait: {0}")]
    Gait(#[from] hexapod_kin::GaitError),
    /// A rollout longer than the steps it may keep in memory.
    #[error(
        "the walk would take {steps} steps (duration and settle_time over time_step); a rollout keeps at most {max} in memory"
    )]
    TooLong {
        /// Steps the walk would take.
        steps: u64,
        /// The limit, [`MAX_STEPS`].
        max: u64,
    },
    /// A setting that names no known choice.
    #[error("{name} = {value:?} is not one of: {allowed}")]
    UnknownChoice {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: String,
        /// The choices.
        allowed: String,
    },
    /// A configuration file or URDF that cannot be read.
    #[error("{0}")]
    Config(String),
    /// A setting the chosen engine does not model.
    #[error("{name} is not modelled by the {engine} engine: allowed is {allowed}")]
    NotForEngine {
        /// The setting.
        name: &'static str,
        /// The engine's [`Engine::name`].
        engine: &'static str,
        /// What the engine allows.
        allowed: &'static str,
    },
    /// A wrench with a component that is not a finite number.
    #[error("wrench {name} has the component {value}: allowed are {allowed}")]
    BadWrench {
        /// "force", "torque" or "point".
        name: &'static str,
        /// The component.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A fault that cannot happen as given ([`crate::engine::health`]).
    #[error("fault {what}: {reason}")]
    BadFault {
        /// The fault, as given.
        what: String,
        /// What is wrong, and what is allowed.
        reason: String,
    },
    /// A controller failed or answered what cannot be simulated.
    #[error("controller: {0}")]
    Controller(String),
    /// More external wrenches at once than a simulation holds.
    #[error("at most {max} wrenches act at once")]
    TooManyWrenches {
        /// [`crate::engine::MAX_WRENCHES`].
        max: usize,
    },
    /// A configuration or velocity that cannot be simulated.
    #[error("{what}[{index}] = {value} is not allowed: {allowed}")]
    BadState {
        /// "q" (the configuration) or "v" (the velocity).
        what: &'static str,
        /// The index of the component (for the quaternion, its first: 3).
        index: usize,
        /// Its value (the quaternion's norm for a quaternion that is not unit).
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// Bytes that are not a simulation state of [`SimState::to_bytes`](crate::engine::SimState::to_bytes).
    #[error("not a simulation state: {0}")]
    StateBytes(String),
    /// Memory for a walk's record that the system refused (a memory limit, `ulimit -v`).
    #[error(
        "{what} need {} MB of memory, which the system refused (allowed: a walk whose record \
         fits in memory: walk less, or at a longer time step)",
        bytes.div_ceil(1_000_000)
    )]
    OutOfMemory {
        /// What the memory was for (`the walk's 2000000 samples`).
        what: String,
        /// Bytes asked for.
        bytes: u64,
    },
    /// A log rate that is not a finite number of hertz above zero.
    #[error("{name} = {} Hz is not allowed: a rate is a finite number > 0", Quoted(*.value))]
    BadRate {
        /// The setting (`output.log_rate`, `output.scene_rate`).
        name: &'static str,
        /// Its value (Hz).
        value: f64,
    },
    /// An output path that cannot be written as the setting needs (checked before a walk).
    #[error("{setting} = {path:?} {reason}")]
    BadOutput {
        /// The setting (`output.log`, `output.report`, `output.plots`).
        setting: &'static str,
        /// The path given.
        path: std::path::PathBuf,
        /// What is wrong with it, and what is allowed.
        reason: String,
    },
    /// A duration out of its range: a walk of at least one time step, a settling of at least
    /// zero, both at most [`MAX_STEPS`] time steps.
    #[error("{name} = {} s is not allowed: the allowed range is {allowed} s", Quoted(*.value))]
    BadDuration {
        /// The duration's name.
        name: &'static str,
        /// Its value (s).
        value: f64,
        /// The allowed range (s).
        allowed: Interval,
    },
}

/// Checks a duration (s): `Ok` when it lies in `allowed`, else [`SimError::BadDuration`] (NaN
/// never does).
pub(crate) fn check_duration(
    name: &'static str,
    value: f64,
    allowed: Interval,
) -> Result<(), SimError> {
    if allowed.contains(value) {
        Ok(())
    } else {
        Err(SimError::BadDuration {
            name,
            value,
            allowed,
        })
    }
}
