//! What a simulation is built from, and its errors.

use thiserror::Error;

use crate::ServoModel;

/// The ground. The world is z-up (ROS); the robot starts above the origin facing +x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Terrain {
    /// Level ground: the plane `z = 0`.
    Flat,
    /// A plane through the origin that rises along world +x by `angle` (rad, in
    /// `[-0.5, 0.5]`): uphill ahead of the robot for a positive angle.
    Slope {
        /// Inclination (rad).
        angle: f64,
    },
    /// A heightfield of `size` x `size` m centred on the origin, with grid spacing `cell` (m)
    /// and heights drawn uniformly in `[-amplitude, amplitude]` (m) from `seed`; the cell
    /// under the start is level at 0.
    Rough {
        /// Largest height above or below `z = 0` (m, in `[0, 0.05]`).
        amplitude: f64,
        /// Grid spacing (m, in `[0.01, 1]`).
        cell: f64,
        /// Side of the square field (m, in `[0.5, 50]`).
        size: f64,
        /// Seed of the heights.
        seed: u64,
    },
}

/// How the robot's joints are simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Articulation {
    /// The whole robot as one reduced-coordinate multibody (free base and 18 revolute
    /// joints): exact joints, all servos integrated implicitly.
    #[default]
    Multibody,
    /// Each leg a reduced-coordinate multibody (coxa, femur, tibia; femur and tibia joints
    /// exact, servos implicit) fixed to the body by an impulse revolute joint at the hip, which
    /// the contact solver holds together and whose servo is applied explicitly. Faster: six
    /// 8-dof mass matrices instead of one of 24 dofs (BENCHMARKS.md).
    LegMultibodies,
}

impl Articulation {
    /// Every articulation.
    pub const ALL: [Articulation; 2] = [Articulation::Multibody, Articulation::LegMultibodies];

    /// The articulation's name in configurations (TOML, `walk --articulation`, Python):
    /// `multibody` or `leg-multibodies`.
    pub fn name(self) -> &'static str {
        match self {
            Articulation::Multibody => "multibody",
            Articulation::LegMultibodies => "leg-multibodies",
        }
    }

    /// The articulation of this [`Articulation::name`].
    pub fn from_name(name: &str) -> Option<Articulation> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// Settings of the simulated world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Time step (s, in `[1e-4, 1e-2]`). Default 1 ms.
    pub time_step: f64,
    /// Gravity (m/s^2 along world -z, in `[0, 100]`). Default 9.81, the paper's.
    pub gravity: f64,
    /// Coulomb friction coefficient of foot and ground (in `[0, 10]`). Default 0.8.
    pub friction: f64,
    /// Restitution of foot and ground (in `[0, 1]`). Default 0.
    pub restitution: f64,
    /// Projected Gauss-Seidel iterations of the contact solver per step (in `[1, 50]`).
    /// Default 2: one lets the contact forces alternate from step to step (BENCHMARKS.md).
    pub solver_iterations: usize,
    /// The ground.
    pub terrain: Terrain,
    /// The servo model of every joint.
    pub servo: ServoModel,
    /// How the joints are simulated.
    pub articulation: Articulation,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            time_step: 1e-3,
            gravity: hexapod_dyn::GRAVITY,
            friction: 0.8,
            restitution: 0.0,
            solver_iterations: 2,
            terrain: Terrain::Flat,
            servo: ServoModel::default(),
            articulation: Articulation::default(),
        }
    }
}

impl SimConfig {
    /// Checks every value against its allowed range; the error names the first one outside.
    pub fn validate(&self) -> Result<(), SimError> {
        check("time_step", self.time_step, 1e-4, 1e-2)?;
        check("gravity", self.gravity, 0.0, 100.0)?;
        check("friction", self.friction, 0.0, 10.0)?;
        check("restitution", self.restitution, 0.0, 1.0)?;
        check(
            "solver_iterations",
            self.solver_iterations as f64,
            1.0,
            50.0,
        )?;
        match self.terrain {
            Terrain::Flat => {}
            Terrain::Slope { angle } => check("terrain.angle", angle, -0.5, 0.5)?,
            Terrain::Rough {
                amplitude,
                cell,
                size,
                ..
            } => {
                check("terrain.amplitude", amplitude, 0.0, 0.05)?;
                check("terrain.cell", cell, 0.01, 1.0)?;
                check("terrain.size", size, 0.5, 50.0)?;
                check("terrain.size / terrain.cell", size / cell, 2.0, 2000.0)?;
            }
        }
        self.servo.validate()
    }
}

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
    #[error("robot geometry: {0}")]
    Geometry(String),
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
        /// The limit, [`crate::rollout::MAX_STEPS`].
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
    /// A duration that is not a finite, non-negative number of seconds.
    #[error("{name} = {value} s is not allowed (finite and >= 0)")]
    BadDuration {
        /// The duration's name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_bad_values_are_named() {
        SimConfig::default().validate().unwrap();
        let bad = |c: SimConfig| c.validate().unwrap_err().to_string();
        let message = bad(SimConfig {
            time_step: 0.0,
            ..SimConfig::default()
        });
        assert!(message.starts_with("time_step = 0 "), "{message}");
        let message = bad(SimConfig {
            friction: f64::NAN,
            ..SimConfig::default()
        });
        assert!(message.starts_with("friction = NaN"), "{message}");
        let message = bad(SimConfig {
            terrain: Terrain::Slope { angle: 1.0 },
            ..SimConfig::default()
        });
        assert!(message.starts_with("terrain.angle = 1 "), "{message}");
        let message = bad(SimConfig {
            servo: ServoModel {
                compliance_slope: -1.0,
                armature: 0.0,
            },
            ..SimConfig::default()
        });
        assert!(message.starts_with("servo.compliance_slope"), "{message}");
    }
}
