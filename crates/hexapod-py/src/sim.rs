//! The simulation: `Simulation`, the Rapier world of [`hexapod_sim`] stepped from Python, and
//! `rollout` and `rollout_batch`, walks of the gait engine run natively
//! ([`hexapod_sim::walk`]), with numpy arrays.
//!
//! The world's settings are keyword arguments, the same for all three ([`SIM_KEYWORDS`]),
//! parsed into a [`SimConfig`] by [`sim_config`] alone; a walk takes those, its own and the
//! gait planner's ([`WalkArgs::parse`], which reuses `GaitPlanner`'s parsing), or instead the
//! TOML text of a `walk` configuration ([`WalkArgs::from_toml`], through
//! [`hexapod_sim::app::run::RunConfig`] as `walk --config` reads it), and a batch one dict of
//! keywords per walk. Long runs (`hold`, `rollout`, `rollout_batch`) release the GIL, and
//! their time series are copied out of the Rust samples without it. Every [`SimError`]
//! becomes a `ValueError` with the Rust message (in a batch, prefixed by `"configs[i]: "`).

use std::ops::ControlFlow;

use hexapod_kin::{JointVector, NUM_JOINTS, NUM_LEGS, Robot as KinRobot, WalkCommand};
use hexapod_sim::app::run::{RobotSection, RunConfig};
use hexapod_sim::control::{Detection, FeedforwardFeet, Recovery, WalkEvent};
use hexapod_sim::engine::JointHealth;
use hexapod_sim::walk::{
    Push, ScheduledFault, WalkConfig, WalkSample, WalkSeries, WalkSummary, until,
};
use hexapod_sim::{
    Articulation, ContactModel, Engine, RobotBody, Sensors, ServoModel, SimConfig, SimError,
    Simulation as SimSimulation, Terrain, Wrench, WrenchFrame,
};
use nalgebra::Vector3;
use numpy::ndarray::{Array1, ArrayD, IxDyn};
use numpy::{Element, IntoPyArray, PyArray1};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt, PyList, PyString};

use crate::Robot;
use crate::control::PyController;
use crate::convert::{
    Input, dict, interruptible, repr, sim_err, sim_error, value_error, wrong_type,
};
use crate::gait::GaitArgs;
use crate::state::{SimState, configuration_and_velocity};

/// Most steps one call may take: `hold`'s, a rollout's settling, a rollout's walk, and a
/// batch's walks in all. A recorded step holds about 3.5 kB until the call returns, and
/// 10^6 steps take a couple of minutes; longer runs are refused with a `ValueError` before
/// anything runs.
pub(crate) const MAX_STEPS: usize = 1_000_000;

/// The keyword arguments of the simulated world, in the order of [`SimConfig`]'s fields.
pub(crate) const SIM_KEYWORDS: [&str; 12] = [
    "time_step",
    "gravity",
    "friction",
    "restitution",
    "solver_iterations",
    "terrain",
    "compliance_slope",
    "armature",
    "stall_torque_scale",
    "articulation",
    "engine",
    "contact",
];

/// The keyword arguments of a walk besides the world's: the walk's and the gait planner's.
const WALK_KEYWORDS: [&str; 17] = [
    "duration",
    "settle_time",
    "gait",
    "step_length",
    "step_height",
    "step_time",
    "samples",
    "support",
    "ramp_time",
    "neutral_feet",
    "command",
    "feedforward",
    "feedforward_feet",
    "cross_checks",
    "pushes",
    "faults",
    "recovery",
];

// ------------------------------------------------------------------------------- settings

/// Keyword arguments (or a dict of them) taken key by key; the keys left at the end are
/// unknown.
pub(crate) struct Options<'py> {
    /// The keys not taken yet (a copy of the caller's dict).
    items: Bound<'py, PyDict>,
    /// Prefix of the names in the messages (`"terrain."` for the fields of a terrain).
    prefix: &'static str,
}

impl<'py> Options<'py> {
    /// A copy of `items` (`None`: no keywords).
    pub(crate) fn new(
        py: Python<'py>,
        items: Option<&Bound<'py, PyDict>>,
        prefix: &'static str,
    ) -> PyResult<Self> {
        let items = match items {
            Some(items) => items.copy()?,
            None => PyDict::new(py),
        };
        Ok(Self { items, prefix })
    }

    /// Removes `key` and returns its value, if given.
    fn take(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let value = self.items.get_item(key)?;
        if value.is_some() {
            self.items.del_item(key)?;
        }
        Ok(value)
    }

    /// [`Options::take`], `None` standing for not given (the keywords whose default is `None`).
    fn optional(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.take(key)?.filter(|value| !value.is_none()))
    }

    /// A float (any real number), if given.
    fn float(&self, key: &str) -> PyResult<Option<f64>> {
        self.take(key)?
            .map(|value| {
                value
                    .extract::<f64>()
                    .map_err(|_| wrong_type(&format!("{}{key}", self.prefix), "a float", &value))
            })
            .transpose()
    }

    /// A bool, if given.
    fn flag(&self, key: &str) -> PyResult<Option<bool>> {
        self.take(key)?
            .map(|value| {
                value
                    .extract::<bool>()
                    .map_err(|_| wrong_type(&format!("{}{key}", self.prefix), "a bool", &value))
            })
            .transpose()
    }

    /// A str, if given.
    fn string(&self, key: &str) -> PyResult<Option<String>> {
        self.take(key)?
            .map(|value| {
                value
                    .extract::<String>()
                    .map_err(|_| wrong_type(&format!("{}{key}", self.prefix), "a str", &value))
            })
            .transpose()
    }

    /// A key not taken, if any.
    fn left(&self) -> Option<Bound<'py, PyAny>> {
        self.items.keys().iter().next()
    }

    /// Refuses the keys not taken: `TypeError` as Python gives for a call of `function`
    /// with an unknown keyword, listing `keywords`.
    pub(crate) fn finish(self, function: &str, keywords: &[&[&str]]) -> PyResult<()> {
        match self.left() {
            None => Ok(()),
            Some(key) => Err(PyTypeError::new_err(format!(
                "{function} got an unexpected keyword argument {} (the keywords are {})",
                repr(&key),
                keywords.concat().join(", ")
            ))),
        }
    }
}

/// The simulated world from the keywords [`SIM_KEYWORDS`], taken from `options`; the ones
/// not given keep [`SimConfig::default`]. The values are checked by the simulation.
pub(crate) fn sim_config(options: &Options<'_>) -> PyResult<SimConfig> {
    let mut config = SimConfig::default();
    let set = |field: &mut f64, key: &str| -> PyResult<()> {
        if let Some(value) = options.float(key)? {
            *field = value;
        }
        Ok(())
    };
    set(&mut config.time_step, "time_step")?;
    set(&mut config.gravity, "gravity")?;
    set(&mut config.friction, "friction")?;
    set(&mut config.restitution, "restitution")?;
    if let Some(value) = options.take("solver_iterations")? {
        config.solver_iterations = solver_iterations(&value)?;
    }
    if let Some(value) = options.take("terrain")? {
        config.terrain = parse_terrain(&value)?;
    }
    set(&mut config.servo.compliance_slope, "compliance_slope")?;
    set(&mut config.servo.armature, "armature")?;
    set(&mut config.servo.stall_torque_scale, "stall_torque_scale")?;
    if let Some(articulation) = options.string("articulation")? {
        config.articulation = parse_articulation(&articulation)?;
    }
    if let Some(engine) = options.string("engine")? {
        config.engine = Engine::from_name(&engine).ok_or_else(|| {
            let allowed = one_of(&Engine::ALL.map(Engine::name));
            value_error(format!("engine must be {allowed}, got '{engine}'"))
        })?;
    }
    if let Some(contact) = options.optional("contact")? {
        config.contact = parse_contact(&contact)?;
    }
    Ok(config)
}

/// The names a keyword allows, quoted, for its error message: `'a' or 'b'`, `'a', 'b' or 'c'`.
fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The `articulation` keyword: an [`Articulation::name`].
fn parse_articulation(name: &str) -> PyResult<Articulation> {
    Articulation::from_name(name).ok_or_else(|| {
        let allowed = one_of(&Articulation::ALL.map(Articulation::name));
        value_error(format!("articulation must be {allowed}, got '{name}'"))
    })
}

/// The `solver_iterations` keyword: an `int`. A negative one gets the range error of
/// [`SimConfig::validate`] (which refuses 0 as well) with the value given; one beyond 64 bits
/// is refused.
fn solver_iterations(value: &Bound<'_, PyAny>) -> PyResult<usize> {
    const KEY: &str = "solver_iterations";
    match value.extract::<i64>() {
        Ok(n) => usize::try_from(n).map_err(|_| {
            let zero = SimConfig {
                solver_iterations: 0,
                ..SimConfig::default()
            };
            match zero.validate() {
                Err(SimError::OutOfRange {
                    name, lower, upper, ..
                }) => value_error(SimError::OutOfRange {
                    name,
                    value: n as f64,
                    lower,
                    upper,
                }),
                _ => value_error(format!("{KEY} = {n} is not allowed (a positive int)")),
            }
        }),
        Err(_) if value.is_instance_of::<PyInt>() => {
            Err(value_error(format!("{KEY} = {} is too large", repr(value))))
        }
        Err(_) => Err(wrong_type(KEY, "an int", value)),
    }
}

/// The fields of the `contact` keyword, in the order of [`ContactModel`]'s.
const CONTACT_FIELDS: [&str; 6] = [
    "time_constant",
    "damping_ratio",
    "friction_regularization",
    "margin",
    "tolerance",
    "max_iterations",
];

/// The `contact` keyword: a dict of some of [`ContactModel`]'s fields ([`CONTACT_FIELDS`]);
/// the others keep their defaults. Their ranges are checked by the simulation.
fn parse_contact(value: &Bound<'_, PyAny>) -> PyResult<ContactModel> {
    let Ok(fields) = value.cast::<PyDict>() else {
        return Err(wrong_type("contact", "a dict", value));
    };
    let fields = Options::new(value.py(), Some(fields), "contact.")?;
    let mut model = ContactModel::default();
    for (field, key) in [
        (&mut model.time_constant, "time_constant"),
        (&mut model.damping_ratio, "damping_ratio"),
        (
            &mut model.friction_regularization,
            "friction_regularization",
        ),
        (&mut model.margin, "margin"),
        (&mut model.tolerance, "tolerance"),
    ] {
        if let Some(number) = fields.float(key)? {
            *field = number;
        }
    }
    if let Some(n) = fields.take("max_iterations")? {
        model.max_iterations = n.extract::<usize>().map_err(|_| {
            if n.is_instance_of::<PyInt>() {
                value_error(format!(
                    "contact.max_iterations = {} is not allowed (an int in [1, 1000])",
                    repr(&n)
                ))
            } else {
                wrong_type("contact.max_iterations", "an int", &n)
            }
        })?;
    }
    match fields.left() {
        Some(key) => Err(value_error(format!(
            "contact has no field {} (the fields are {})",
            repr(&key),
            CONTACT_FIELDS.join(", ")
        ))),
        None => Ok(model),
    }
}

/// The `contact` keyword's dict of `model`.
fn contact_object<'py>(py: Python<'py>, model: &ContactModel) -> PyResult<Bound<'py, PyAny>> {
    let ContactModel {
        time_constant,
        damping_ratio,
        friction_regularization,
        margin,
        tolerance,
        max_iterations,
    } = *model;
    let float = |value: f64| value.into_bound_py_any(py);
    dict(
        py,
        &[
            ("time_constant", float(time_constant)?),
            ("damping_ratio", float(damping_ratio)?),
            ("friction_regularization", float(friction_regularization)?),
            ("margin", float(margin)?),
            ("tolerance", float(tolerance)?),
            ("max_iterations", max_iterations.into_bound_py_any(py)?),
        ],
    )
    .map(Bound::into_any)
}

/// The forms of the `terrain` keyword, for the messages.
const TERRAIN_FORMS: &str = "'flat', {'kind': 'slope', 'angle': a} or {'kind': 'rough', \
                             'amplitude': a, 'cell': c, 'size': s, 'seed': n}";

/// The `terrain` keyword: `"flat"`, or a dict with the `kind` (`"flat"`, `"slope"` or
/// `"rough"`) and the fields of that [`Terrain`] (`angle`; `amplitude`, `cell`, `size` and
/// the optional `seed`, default 0). Their ranges are checked by the simulation.
fn parse_terrain(value: &Bound<'_, PyAny>) -> PyResult<Terrain> {
    let bad = |why: String| value_error(format!("terrain must be {TERRAIN_FORMS}; {why}"));
    if value.is_instance_of::<PyString>() {
        return match value.extract::<String>()?.as_str() {
            "flat" => Ok(Terrain::Flat),
            _ => Err(bad(format!("got {}", repr(value)))),
        };
    }
    let Ok(fields) = value.cast::<PyDict>() else {
        return Err(wrong_type(
            "terrain",
            &format!("a str or a dict ({TERRAIN_FORMS})"),
            value,
        ));
    };
    let fields = Options::new(value.py(), Some(fields), "terrain.")?;
    let Some(kind) = fields.string("kind")? else {
        return Err(bad(format!("{} has no 'kind'", repr(value))));
    };
    let number = |key: &str| -> PyResult<f64> {
        fields
            .float(key)?
            .ok_or_else(|| bad(format!("a {kind} terrain needs '{key}'")))
    };
    let terrain = match kind.as_str() {
        "flat" => Terrain::Flat,
        "slope" => Terrain::Slope {
            angle: number("angle")?,
        },
        "rough" => Terrain::Rough {
            amplitude: number("amplitude")?,
            cell: number("cell")?,
            size: number("size")?,
            seed: match fields.take("seed")? {
                Some(seed) => terrain_seed(&seed)?,
                None => 0,
            },
        },
        _ => return Err(bad(format!("got the kind '{kind}'"))),
    };
    match fields.left() {
        Some(key) => Err(bad(format!("a {kind} terrain has no field {}", repr(&key)))),
        None => Ok(terrain),
    }
}

/// The `seed` of a rough terrain: an `int` in [0, 2^64).
fn terrain_seed(value: &Bound<'_, PyAny>) -> PyResult<u64> {
    value.extract::<u64>().map_err(|_| {
        if value.is_instance_of::<PyInt>() {
            value_error(format!(
                "terrain.seed = {} is not allowed (an int in [0, 2**64))",
                repr(value)
            ))
        } else {
            wrong_type("terrain.seed", "an int", value)
        }
    })
}

/// A terrain in the form the `terrain` keyword takes.
fn terrain_object<'py>(py: Python<'py>, terrain: &Terrain) -> PyResult<Bound<'py, PyAny>> {
    let kind = || terrain.kind().into_bound_py_any(py);
    match *terrain {
        Terrain::Flat => kind(),
        Terrain::Slope { angle } => dict(
            py,
            &[("kind", kind()?), ("angle", angle.into_bound_py_any(py)?)],
        )
        .map(Bound::into_any),
        Terrain::Rough {
            amplitude,
            cell,
            size,
            seed,
        } => dict(
            py,
            &[
                ("kind", kind()?),
                ("amplitude", amplitude.into_bound_py_any(py)?),
                ("cell", cell.into_bound_py_any(py)?),
                ("size", size.into_bound_py_any(py)?),
                ("seed", seed.into_bound_py_any(py)?),
            ],
        )
        .map(Bound::into_any),
    }
}

/// The keywords of a world's settings (`Simulation.config`).
fn config_dict<'py>(py: Python<'py>, config: &SimConfig) -> PyResult<Bound<'py, PyDict>> {
    let SimConfig {
        time_step,
        gravity,
        friction,
        restitution,
        solver_iterations,
        terrain,
        servo:
            ServoModel {
                compliance_slope,
                armature,
                stall_torque_scale,
            },
        articulation,
        engine,
        contact,
    } = *config;
    let float = |value: f64| value.into_bound_py_any(py);
    dict(
        py,
        &[
            ("time_step", float(time_step)?),
            ("gravity", float(gravity)?),
            ("friction", float(friction)?),
            ("restitution", float(restitution)?),
            (
                "solver_iterations",
                solver_iterations.into_bound_py_any(py)?,
            ),
            ("terrain", terrain_object(py, &terrain)?),
            ("compliance_slope", float(compliance_slope)?),
            ("armature", float(armature)?),
            ("stall_torque_scale", float(stall_torque_scale)?),
            (
                "articulation",
                Articulation::name(articulation).into_bound_py_any(py)?,
            ),
            ("engine", engine.name().into_bound_py_any(py)?),
            ("contact", contact_object(py, &contact)?),
        ],
    )
}

/// A joint vector argument, (18,).
pub(crate) fn joint_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<JointVector> {
    let (input, _) = Input::with_shape(obj, name, &[&[Some(NUM_JOINTS)]])?;
    Ok(JointVector::from_column_slice(input.data()?))
}

/// The `robot` argument: the robot given, or the built-in PhantomX.
pub(crate) fn robot_or_default(robot: Option<PyRef<'_, Robot>>) -> KinRobot {
    robot.map_or_else(KinRobot::phantomx, |robot| robot.inner.clone())
}

/// The steps of `duration` s at `time_step` s, as the simulation counts them; more than
/// [`MAX_STEPS`] are refused.
fn steps_of(name: &str, duration: f64, time_step: f64) -> PyResult<usize> {
    let steps = (duration / time_step).round();
    if steps <= MAX_STEPS as f64 {
        Ok(steps as usize)
    } else {
        Err(value_error(format!(
            "{name} = {duration} s is {steps} steps of {time_step} s, more than the {MAX_STEPS} \
             one call may take"
        )))
    }
}

/// A walk's settings, parsed, with what its errors need.
pub(crate) struct WalkArgs {
    /// The walk.
    pub(crate) config: WalkConfig,
    /// Its gait parameters as given.
    gait: GaitArgs,
}

impl WalkArgs {
    /// Parses the keywords of `rollout` ([`WALK_KEYWORDS`] and [`SIM_KEYWORDS`]); the ones not
    /// given keep [`WalkConfig::paper`]'s values (a `None` given for a keyword whose default
    /// is `None` counts as not given). An unknown keyword is a `TypeError` naming `function`.
    pub(crate) fn parse<'py>(
        py: Python<'py>,
        items: Option<&Bound<'py, PyDict>>,
        function: &str,
    ) -> PyResult<Self> {
        let options = Options::new(py, items, "")?;
        let mut config = WalkConfig::paper();
        let paper = config.gait;
        if let Some(duration) = options.float("duration")? {
            config.duration = duration;
        }
        if let Some(settle_time) = options.float("settle_time")? {
            config.settle_time = settle_time;
        }
        let gait = options.optional("gait")?;
        let samples = options.optional("samples")?;
        let neutral_feet = options.optional("neutral_feet")?;
        let ramp_time = match options.optional("ramp_time")? {
            Some(value) => Some(
                value
                    .extract::<f64>()
                    .map_err(|_| wrong_type("ramp_time", "a float or None", &value))?,
            ),
            None => None,
        };
        let gait = GaitArgs::parse(
            gait.as_ref(),
            options.float("step_length")?.unwrap_or(paper.step_length),
            options.float("step_height")?.unwrap_or(paper.step_height),
            options.float("step_time")?.unwrap_or(paper.step_time),
            samples.as_ref(),
            options.string("support")?.as_deref().unwrap_or("paper"),
            ramp_time,
            neutral_feet.as_ref(),
        )?;
        config.gait = gait.params;
        if let Some(command) = options.optional("command")? {
            let (command, _) = Input::with_shape(&command, "command", &[&[Some(3)]])?;
            if let &[forward, sideways, yaw_rate] = command.data()? {
                config.command = Some(WalkCommand::new(forward, sideways, yaw_rate));
            }
        }
        if let Some(feedforward) = options.flag("feedforward")? {
            config.feedforward = feedforward;
        }
        if let Some(name) = options.string("feedforward_feet")? {
            config.feedforward_feet = FeedforwardFeet::from_name(&name).ok_or_else(|| {
                let allowed = one_of(&FeedforwardFeet::ALL.map(FeedforwardFeet::name));
                value_error(format!("feedforward_feet must be {allowed}, got '{name}'"))
            })?;
        }
        if let Some(cross_checks) = options.flag("cross_checks")? {
            config.cross_checks = cross_checks;
        }
        if let Some(pushes) = options.optional("pushes")? {
            config.pushes = parse_pushes(&pushes)?;
        }
        if let Some(faults) = options.optional("faults")? {
            config.faults = parse_faults(&faults)?;
        }
        if let Some(recovery) = options.optional("recovery")? {
            config.recovery = parse_recovery(py, &recovery)?;
        }
        config.sim = sim_config(&options)?;
        options.finish(function, &[&WALK_KEYWORDS, &SIM_KEYWORDS])?;
        Ok(Self { config, gait })
    }

    /// The walk of a `walk` configuration: `text` is the TOML that `walk --config` reads,
    /// parsed and checked by [`RunConfig::from_toml`] and [`RunConfig::walk_config`]; with
    /// the robot of its `urdf`, if set ([`RunConfig::robot`]). Their errors are `ValueError`s
    /// with the Rust message after `"config: "`.
    fn from_toml(text: &str) -> PyResult<(Self, Option<KinRobot>, RobotSection)> {
        let error = |e: SimError| value_error(format!("config: {e}"));
        let run = RunConfig::from_toml(text).map_err(error)?;
        let config = run.walk_config().map_err(error)?;
        let robot = match run.urdf {
            // With its payload, if any.
            Some(_) => Some(run.robot().map_err(error)?),
            None => None,
        };
        let gait = GaitArgs::from_params(config.gait);
        Ok((Self { config, gait }, robot, run.robot))
    }

    /// The steps the walk records. A settling or a walk of more than [`MAX_STEPS`] steps is
    /// refused, once the durations and the world pass the rollout's own checks (whose errors,
    /// from the rollout, come first; 0 until then).
    fn steps(&self) -> PyResult<usize> {
        let c = &self.config;
        let valid = |t: f64| t.is_finite() && t >= 0.0;
        if !(valid(c.duration) && valid(c.settle_time)) || c.sim.validate().is_err() {
            return Ok(0);
        }
        steps_of("settle_time", c.settle_time, c.sim.time_step)?;
        steps_of("duration", c.duration, c.sim.time_step)
    }

    /// The message of a rollout error: the Rust one, with a negative `samples` as given.
    fn message(&self, error: &SimError) -> String {
        match error {
            SimError::Gait(gait) => {
                error
                    .to_string()
                    .replacen(&gait.to_string(), &self.gait.message(gait), 1)
            }
            _ => error.to_string(),
        }
    }
}

// ------------------------------------------------------------------------------- readings

/// The float64 fields of a sensor reading and their shapes (without a rows axis), in the
/// order [`Columns::push_sensors`] writes them; the bool field `contact` (6,) follows
/// `contact_point`.
pub(crate) const SENSOR_FIELDS: [(&str, &[usize]); 13] = [
    ("time", &[]),
    ("q", &[NUM_JOINTS]),
    ("dq", &[NUM_JOINTS]),
    ("torque", &[NUM_JOINTS]),
    ("normal_force", &[NUM_LEGS, 3]),
    ("friction_force", &[NUM_LEGS, 3]),
    ("foot_position", &[NUM_LEGS, 3]),
    ("contact_point", &[NUM_LEGS, 3]),
    ("base_position", &[3]),
    ("base_orientation", &[4]),
    ("base_linear_velocity", &[3]),
    ("base_angular_velocity", &[3]),
    ("com", &[3]),
];

/// The number of float64 sensor fields.
pub(crate) const NS: usize = SENSOR_FIELDS.len();

/// The walk's own float64 fields, per step, in the order [`Columns::push_walk`] writes them;
/// the bool field `stance` (6,) follows `predicted_force`.
const WALK_FIELDS: [(&str, &[usize]); 7] = [
    ("target", &[NUM_JOINTS]),
    ("feedforward", &[NUM_JOINTS]),
    ("external_force", &[3]),
    ("newton_euler_torque", &[NUM_JOINTS]),
    ("predicted_force", &[NUM_LEGS, 3]),
    ("cycle_phase", &[]),
    ("planned_position", &[3]),
];

/// The number of the walk's float64 fields.
const NW: usize = WALK_FIELDS.len();

/// Calls `write(field, values)` for each float64 field of [`SENSOR_FIELDS`] of the reading `s`,
/// in order.
pub(crate) fn sensor_values(s: &Sensors, mut write: impl FnMut(usize, &[f64])) {
    let Sensors {
        time,
        q,
        dq,
        torque,
        feet,
        base_position,
        base_orientation,
        base_linear_velocity,
        base_angular_velocity,
        com,
    } = s;
    // The feet's normal force, friction force, position and contact point, six 3-vectors each,
    // row by row.
    let mut of_feet = [[0.0; 3 * NUM_LEGS]; 4];
    for (i, foot) in feet.iter().enumerate() {
        let vectors = [
            &foot.normal_force,
            &foot.friction_force,
            &foot.position,
            &foot.contact_point,
        ];
        for (field, vector) in of_feet.iter_mut().zip(vectors) {
            field[3 * i..3 * i + 3].copy_from_slice(vector.as_slice());
        }
    }
    // nalgebra keeps a quaternion as (i, j, k, w): x, y, z, w.
    let orientation = base_orientation.coords;
    let values: [&[f64]; NS] = [
        &[*time],
        q.as_slice(),
        dq.as_slice(),
        torque.as_slice(),
        &of_feet[0],
        &of_feet[1],
        &of_feet[2],
        &of_feet[3],
        base_position.as_slice(),
        orientation.as_slice(),
        base_linear_velocity.as_slice(),
        base_angular_velocity.as_slice(),
        com.as_slice(),
    ];
    for (field, values) in values.into_iter().enumerate() {
        write(field, values);
    }
}

/// Six 3-vectors, row by row.
fn flatten(v: &[Vector3<f64>; NUM_LEGS]) -> [f64; 3 * NUM_LEGS] {
    std::array::from_fn(|j| v[j / 3][j % 3])
}

/// Reserves room for `len` more items in `buffer`, adding their size to `bytes`; false if the
/// system refuses the memory.
fn reserve<T>(buffer: &mut Vec<T>, len: usize, bytes: &mut u64) -> bool {
    let size = std::mem::size_of::<T>() as u64;
    *bytes = bytes.saturating_add((len as u64).saturating_mul(size));
    buffer.try_reserve_exact(len).is_ok()
}

/// Sensor readings, and walk samples, copied row by row into one buffer per field, to
/// become numpy arrays (without a copy).
pub(crate) struct Columns {
    rows: usize,
    sensors: [Vec<f64>; NS],
    contact: Vec<bool>,
    /// Whether the rows are walk samples, with the walk's fields.
    walk: bool,
    walk_fields: [Vec<f64>; NW],
    stance: Vec<bool>,
}

impl Columns {
    /// Empty buffers for `rows` rows of sensor readings, or with `walk` of walk samples;
    /// [`SimError::OutOfMemory`] if the system refuses their memory.
    pub(crate) fn new(rows: usize, walk: bool) -> Result<Self, SimError> {
        let n = if walk { rows } else { 0 };
        let mut columns = Self {
            rows: 0,
            sensors: std::array::from_fn(|_| Vec::new()),
            contact: Vec::new(),
            walk,
            walk_fields: std::array::from_fn(|_| Vec::new()),
            stance: Vec::new(),
        };
        let mut bytes = 0_u64;
        let mut all = true;
        for (buffer, (_, tail)) in columns.sensors.iter_mut().zip(SENSOR_FIELDS) {
            all &= reserve(
                buffer,
                rows.saturating_mul(tail.iter().product()),
                &mut bytes,
            );
        }
        for (buffer, (_, tail)) in columns.walk_fields.iter_mut().zip(WALK_FIELDS) {
            all &= reserve(buffer, n.saturating_mul(tail.iter().product()), &mut bytes);
        }
        all &= reserve(
            &mut columns.contact,
            rows.saturating_mul(NUM_LEGS),
            &mut bytes,
        );
        all &= reserve(&mut columns.stance, n.saturating_mul(NUM_LEGS), &mut bytes);
        if all {
            Ok(columns)
        } else {
            Err(SimError::OutOfMemory {
                what: format!("the arrays of {rows} rows"),
                bytes,
            })
        }
    }

    /// Appends a sensor reading.
    pub(crate) fn push_sensors(&mut self, s: &Sensors) {
        sensor_values(s, |field, values| {
            self.sensors[field].extend_from_slice(values)
        });
        self.contact.extend(s.feet.iter().map(|f| f.in_contact));
        self.rows += 1;
    }

    /// Appends a walk sample (the buffers must be for walk samples).
    fn push_walk(&mut self, w: &WalkSample) {
        let WalkSample {
            sensors,
            target,
            feedforward,
            external_force,
            stance,
            cycle_phase,
            planned_position,
            predicted_forces,
            newton_euler_torque,
        } = w;
        self.push_sensors(sensors);
        let no_torque = [f64::NAN; NUM_JOINTS];
        let predicted = predicted_forces
            .as_ref()
            .map_or([f64::NAN; 3 * NUM_LEGS], flatten);
        let values: [&[f64]; NW] = [
            target.as_slice(),
            feedforward.as_slice(),
            external_force.as_slice(),
            newton_euler_torque
                .as_ref()
                .map_or(&no_torque[..], |t| t.as_slice()),
            &predicted,
            &[*cycle_phase],
            planned_position.as_slice(),
        ];
        for (column, values) in self.walk_fields.iter_mut().zip(values) {
            column.extend_from_slice(values);
        }
        self.stance.extend_from_slice(stance);
    }

    /// The named arrays, with a rows axis; or with `single` the one row without it (and
    /// `time` a float).
    pub(crate) fn into_items<'py>(self, py: Python<'py>, single: bool) -> PyResult<Vec<Item<'py>>> {
        let rows = (!single).then_some(self.rows);
        let mut items = Vec::with_capacity(NS + NW + 2);
        let mut contact = self.contact;
        for ((name, tail), values) in SENSOR_FIELDS.iter().zip(self.sensors) {
            items.push((*name, float_column(py, rows, tail, values)?));
            if *name == "contact_point" {
                let contact = std::mem::take(&mut contact);
                items.push(("contact", array(py, rows, &[NUM_LEGS], contact)?));
            }
        }
        if self.walk {
            let mut stance = self.stance;
            for ((name, tail), values) in WALK_FIELDS.iter().zip(self.walk_fields) {
                items.push((*name, float_column(py, rows, tail, values)?));
                if *name == "predicted_force" {
                    let stance = std::mem::take(&mut stance);
                    items.push(("stance", array(py, rows, &[NUM_LEGS], stance)?));
                }
            }
        }
        Ok(items)
    }
}

/// A named value of a result dict.
type Item<'py> = (&'static str, Bound<'py, PyAny>);

/// A numpy array of shape `[rows, tail..]` (no rows axis for `None`) holding `values`.
pub(crate) fn array<'py, T: Element>(
    py: Python<'py>,
    rows: Option<usize>,
    tail: &[usize],
    values: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    let shape: Vec<usize> = rows.iter().chain(tail).copied().collect();
    let array = ArrayD::from_shape_vec(IxDyn(&shape), values).map_err(value_error)?;
    Ok(array.into_pyarray(py).into_any())
}

/// [`array`] of float64, a Python float for a scalar without a rows axis.
fn float_column<'py>(
    py: Python<'py>,
    rows: Option<usize>,
    tail: &[usize],
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    match (rows, tail) {
        (None, []) => values
            .first()
            .copied()
            .unwrap_or(f64::NAN)
            .into_bound_py_any(py),
        _ => array(py, rows, tail, values),
    }
}

/// The dict of one sensor reading.
pub(crate) fn sensors_dict<'py>(
    py: Python<'py>,
    sensors: &Sensors,
) -> PyResult<Bound<'py, PyDict>> {
    let mut columns = Columns::new(1, false).map_err(sim_err)?;
    columns.push_sensors(sensors);
    dict(py, &columns.into_items(py, true)?)
}

/// The dict of a walk's figures of merit: the fields of [`WalkSummary`].
fn summary_dict<'py>(py: Python<'py>, s: &WalkSummary) -> PyResult<Bound<'py, PyDict>> {
    let WalkSummary {
        engine,
        steps,
        duration,
        distance,
        planned_distance,
        weight,
        matched_fraction,
        stance_sum_ratio,
        stance_sum_within_5_percent,
        swing_force,
        stance_normal_force,
        peak_torque,
        stall_torque,
        energy,
        stability_margin,
        slip_speed,
        height_range,
        roll_range,
        pitch_range,
        distributor_normal_rms,
        distributor_steps,
        measured_normal_rms,
        newton_euler_rms,
        applied_torque_rms,
        pushes,
        events,
    } = s;
    let float = |value: &f64| value.into_bound_py_any(py);
    let range = |value: &(f64, f64)| value.into_bound_py_any(py);
    let vector = |values: &[f64]| Array1::from(values.to_vec()).into_pyarray(py).into_any();
    dict(
        py,
        &[
            ("engine", engine.name().into_bound_py_any(py)?),
            ("steps", steps.into_bound_py_any(py)?),
            ("duration", float(duration)?),
            ("distance", float(distance)?),
            ("planned_distance", float(planned_distance)?),
            ("weight", float(weight)?),
            ("matched_fraction", float(matched_fraction)?),
            ("stance_sum_ratio", float(stance_sum_ratio)?),
            (
                "stance_sum_within_5_percent",
                float(stance_sum_within_5_percent)?,
            ),
            ("swing_force", float(swing_force)?),
            ("stance_normal_force", vector(stance_normal_force)),
            ("peak_torque", vector(peak_torque.as_slice())),
            ("stall_torque", vector(stall_torque.as_slice())),
            ("energy", float(energy)?),
            ("stability_margin", float(stability_margin)?),
            ("slip_speed", float(slip_speed)?),
            ("height_range", range(height_range)?),
            ("roll_range", range(roll_range)?),
            ("pitch_range", range(pitch_range)?),
            ("distributor_normal_rms", float(distributor_normal_rms)?),
            (
                "distributor_steps",
                distributor_steps.into_bound_py_any(py)?,
            ),
            ("measured_normal_rms", float(measured_normal_rms)?),
            ("newton_euler_rms", float(newton_euler_rms)?),
            ("applied_torque_rms", float(applied_torque_rms)?),
            ("pushes", pushes_list(py, pushes)?.into_any()),
            ("events", events_list(py, events)?),
        ],
    )
}

/// The events of a walk as a list of dicts ([`WalkEvent::to_json`]: `time` (s), `kind`,
/// `description`, and `leg` or `working`).
fn events_list<'py>(py: Python<'py>, events: &[WalkEvent]) -> PyResult<Bound<'py, PyAny>> {
    let values: Vec<serde_json::Value> = events.iter().map(WalkEvent::to_json).collect();
    let text = serde_json::Value::Array(values).to_string();
    py.import("json")?.call_method1("loads", (text,))
}

/// The pushes of a walk as a list of dicts of `time`, `duration` (s), `force` (3,) (N, world
/// axes), `body` (its URDF link name) and `point` (3,) (m, body frame).
fn pushes_list<'py>(py: Python<'py>, pushes: &[Push]) -> PyResult<Bound<'py, PyList>> {
    let items = pushes
        .iter()
        .map(|p| {
            let vector = |v: &Vector3<f64>| Array1::from(v.as_slice().to_vec()).into_pyarray(py);
            dict(
                py,
                &[
                    ("time", p.time.into_bound_py_any(py)?),
                    ("duration", p.duration.into_bound_py_any(py)?),
                    ("force", vector(&p.force).into_any()),
                    ("body", p.body.name().into_bound_py_any(py)?),
                    ("point", vector(&p.point).into_any()),
                ],
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// A walk as its dict holds it, made without the GIL.
struct Recorded {
    steps: Columns,
    summary: WalkSummary,
    weight: f64,
    command: WalkCommand,
    start: Columns,
}

impl Recorded {
    /// The walk's time series, figures of merit and start, copied out of `series`.
    fn new(series: WalkSeries) -> Result<Self, SimError> {
        let summary = series.summary();
        let mut steps = Columns::new(series.samples.len(), true)?;
        for sample in &series.samples {
            steps.push_walk(sample);
        }
        let mut start = Columns::new(1, false)?;
        start.push_sensors(&series.start);
        Ok(Self {
            steps,
            summary,
            weight: series.weight,
            command: series.command,
            start,
        })
    }

    /// The dict of the walk (see `rollout`).
    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let c = self.command;
        let mut items = self.steps.into_items(py, false)?;
        items.push(("summary", summary_dict(py, &self.summary)?.into_any()));
        items.push(("weight", self.weight.into_bound_py_any(py)?));
        items.push((
            "command",
            (c.forward, c.sideways, c.yaw_rate).into_bound_py_any(py)?,
        ));
        let start = dict(py, &self.start.into_items(py, true)?)?;
        items.push(("start", start.into_any()));
        dict(py, &items)
    }
}

// ------------------------------------------------------------------------------- Simulation

/// The simulated robot and its world (Rapier, the Rust ``hexapod_sim::Simulation``): the robot
/// from its URDF as one reduced-coordinate multibody (a free base and the 18 revolute joints),
/// an AX-12 position servo on each joint, and the ground.
///
/// ``Simulation(robot=None, **config)`` builds the world with ``robot`` (default: the built-in
/// PhantomX) in its standing pose, level above the origin facing +x, its feet just clear of
/// the ground, at rest, at t = 0. The settings are keyword arguments (``rollout`` takes the
/// same ones):
///
/// * ``time_step`` (s, in [1e-4, 1e-2]; default 1e-3), ``gravity`` (m/s^2 along world -z, in
///   [0, 100]; 9.81), ``friction`` (Coulomb coefficient of foot and ground, in [0, 10]; 0.8),
///   ``restitution`` (in [0, 1]; 0), ``solver_iterations`` (contact-solver iterations per
///   step, an int in [1, 50]; 2).
/// * ``terrain``: ``"flat"`` (default: the plane z = 0); ``{"kind": "slope", "angle": a}``, a
///   plane through the origin rising along world +x by ``a`` rad (in [-0.5, 0.5]); or
///   ``{"kind": "rough", "amplitude": a, "cell": c, "size": s, "seed": n}``, a heightfield of
///   ``s`` x ``s`` m (in [0.5, 50]) centred on the origin, grid spacing ``c`` m (in [0.01, 1]),
///   heights uniform in [-a, a] m (``a`` in [0, 0.05]) drawn from the int ``seed`` (default
///   0), level under the start.
/// * The servos: ``compliance_slope`` (rad, in [1e-6, 10]: the position error at which the
///   duty saturates; default the AX-12's 32 position units, 0.1638 rad), ``armature``
///   (kg.m^2 added to each joint, in [0, 1]; 0) and ``stall_torque_scale`` (in [0.1, 10]; 1:
///   the factor on every joint's stall torque, its URDF effort limit, and with it on the
///   servo's gain and damping).
/// * ``articulation``: ``"multibody"`` (default: the whole robot one multibody, exact joints,
///   every servo implicit) or ``"leg-multibodies"`` (each leg a multibody on an impulse hip
///   joint held by the contact solver, its servo explicit: about twice as fast, the hips
///   apart by up to ``joint_error``), for Rapier.
/// * ``engine``: ``"rapier"`` (default) or ``"native"``: the workspace's own engine on its
///   dynamics (reduced coordinates, soft contacts with exact friction cones solved by Newton's
///   method), several times faster, with the same sensors (README, "Engines"). It takes
///   ``restitution`` 0 only and ignores ``solver_iterations`` and ``articulation``.
/// * ``contact``: the native engine's contact model, a dict of some of ``time_constant`` (s, in
///   [1e-4, 1]; 0.001), ``damping_ratio`` (in [0.1, 10]; 1), ``friction_regularization`` (in
///   [1e-8, 1]; 1e-5), ``margin`` (m, in [0, 0.01]; 5e-4), ``tolerance`` (in [1e-14, 1e-2];
///   1e-8) and ``max_iterations`` (an int in [1, 1000]; 50); the Rust ``ContactModel`` says
///   what each does and why its default.
///
/// ``step(targets)`` advances one time step with the servos driving towards the joint
/// targets, ``hold(targets, duration)`` many (without the GIL), ``sensors()`` reads the state
/// after the last step. Joint vectors are (18,) leg-major (rad, N.m); the world frame is z up.
/// ``state()``, ``set_state(s)`` and ``reset_to(q, v)`` take and put the whole state,
/// ``apply_wrench`` pushes a body; ``copy.deepcopy`` continues bit-identically, and so does an
/// unpickled native simulation (a Rapier one from its state with its contacts cold).
/// Bad settings, targets outside the joint limits, NaN and a simulation that diverges raise
/// ``ValueError`` with the Rust message (``ConfigError``, ``JointLimitError``,
/// ``DivergenceError``), an unknown keyword ``TypeError``. While ``hold`` runs, a call from
/// another thread raises ``RuntimeError`` (already borrowed).
#[pyclass(module = "hexapod", name = "Simulation")]
pub(crate) struct Simulation {
    pub(crate) inner: SimSimulation,
}

#[pymethods]
impl Simulation {
    /// Builds the world (see the class docstring for the keywords). Raises ``ValueError``
    /// naming the first setting out of its range, or for a robot whose geometry cannot be
    /// simulated (mesh collision shapes, a foot without its sphere); ``TypeError`` for an
    /// unknown keyword or a value of the wrong type.
    #[new]
    #[pyo3(
        signature = (robot = None, **config),
        text_signature = "(robot=None, *, time_step=0.001, gravity=9.81, friction=0.8, \
                          restitution=0.0, solver_iterations=2, terrain='flat', \
                          compliance_slope=0.16378456323700455, armature=0.0, stall_torque_scale=1.0, \
                          articulation='multibody', engine='rapier', contact=None)"
    )]
    fn new(
        py: Python<'_>,
        robot: Option<PyRef<'_, Robot>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let options = Options::new(py, config, "")?;
        let config = sim_config(&options)?;
        options.finish("Simulation()", &[&SIM_KEYWORDS])?;
        let robot = robot_or_default(robot);
        py.detach(|| SimSimulation::new(&robot, config))
            .map(|inner| Self { inner })
            .map_err(sim_err)
    }

    /// Advances one time step (``time_step`` s) with the servos driving towards ``targets``
    /// (18,) (rad, leg-major; within the joints' URDF limits), adding ``feedforward`` (18,)
    /// torques (N.m) to their duty if given. Afterwards ``sensors()`` holds the state at the
    /// end of the step.
    ///
    /// Raises ``ValueError`` for a wrong shape, a target outside its joint's limits or NaN, a
    /// non-finite feed-forward torque (before stepping), and if the simulation diverged (a
    /// state that is not finite, the base more than 100 m from the origin or faster than
    /// 20 m/s; after the step).
    #[pyo3(signature = (targets, feedforward = None))]
    fn step(
        &mut self,
        targets: &Bound<'_, PyAny>,
        feedforward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let targets = joint_vector(targets, "targets")?;
        let feedforward = feedforward
            .map(|f| joint_vector(f, "feedforward"))
            .transpose()?;
        self.inner
            .step(&targets, feedforward.as_ref())
            .map(|_| ())
            .map_err(sim_err)
    }

    /// Advances one time step with each servo's motor commanded to a torque (18,) (N.m,
    /// leg-major) instead of a position: its duty is ``torque / 1.5 N.m``, clamped to full
    /// duty, so each joint receives that torque less the motor's back-EMF damping, which
    /// ``sensors()["torque"]`` reports.
    ///
    /// Raises ``ValueError`` for a wrong shape or a non-finite torque (before stepping) and if
    /// the simulation diverged (after the step).
    fn step_torques(&mut self, torques: &Bound<'_, PyAny>) -> PyResult<()> {
        let torques = joint_vector(torques, "torques")?;
        self.inner
            .step_torques(&torques)
            .map(|_| ())
            .map_err(sim_err)
    }

    /// Puts the world back as it was built: the robot standing at rest above the origin,
    /// time 0.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Runs ``duration`` s (rounded to whole steps) holding ``targets`` (18,) (rad), without
    /// feed-forward and without the GIL.
    ///
    /// Raises ``ValueError`` as ``step`` does (at the step where it happens), and for a
    /// negative or non-finite ``duration`` or one of more than a million steps.
    fn hold(&mut self, py: Python<'_>, targets: &Bound<'_, PyAny>, duration: f64) -> PyResult<()> {
        let targets = joint_vector(targets, "targets")?;
        if duration.is_finite() && duration >= 0.0 {
            steps_of("duration", duration, self.inner.config().time_step)?;
        }
        let sim = &mut self.inner;
        py.detach(|| sim.hold(&targets, duration).map(|_| ()))
            .map_err(sim_err)
    }

    /// What the sensors read after the last step (at rest before the first), as a dict:
    ///
    /// * ``time`` (``float``, s); ``q``, ``dq`` (18,): joint angles and rates (rad, rad/s);
    ///   ``torque`` (18,): the torque each servo applied over the step (N.m).
    /// * Per foot, world frame: ``normal_force``, ``friction_force`` (6, 3): the normal and
    ///   friction parts of the ground's force on the foot over the step (N);
    ///   ``foot_position`` (6, 3): the centre of the foot sphere (m); ``contact_point``
    ///   (6, 3): where the ground force acts (m; the foot centre when not in contact);
    ///   ``contact`` (6,) bool: whether the foot touched the ground.
    /// * ``base_position`` (3,) m and ``base_orientation`` (4,), the quaternion (x, y, z, w)
    ///   of the base (base to world); ``base_linear_velocity`` (3,) m/s (of the base
    ///   frame's origin) and ``base_angular_velocity`` (3,) rad/s, world frame; ``com`` (3,)
    ///   m, the robot's centre of mass.
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        sensors_dict(py, self.inner.sensors())
    }

    /// Simulated time (``float``, s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Steps done (``int``).
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    /// The largest gap between the two sides of a joint (``float``, m): 0 with
    /// ``articulation="multibody"``, the constraint solver's error at the impulse hips with
    /// ``"leg-multibodies"``.
    #[getter]
    fn joint_error(&self) -> f64 {
        self.inner.joint_error()
    }

    /// The settings the world was built with, as the keywords of the constructor (a new
    /// ``dict``: ``Simulation(robot, **sim.config)`` builds the same world).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config_dict(py, self.inner.config())
    }

    /// The robot simulated (a ``Robot``; a new copy at each access).
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.inner.robot().clone(),
        }
    }

    /// The whole state now (a ``SimState``: time, ``q`` (25,), ``v`` (24,), the sensors, and
    /// kept inside, the wrenches still acting and the engine's warm start); the world goes on
    /// unchanged.
    fn state(&self) -> SimState {
        SimState {
            inner: self.inner.state(),
        }
    }

    /// Puts the world in ``state`` (a ``SimState``). One taken by ``state()`` (or unpickled
    /// from one) in a simulation of the same robot and settings continues bit-identically; one
    /// edited, or taken on another robot, settings or engine, starts cold from its ``q`` and
    /// ``v`` (``reset_to``) at its time. Raises
    /// ``ValueError`` for numbers that are not finite or a quaternion that is not unit, leaving
    /// the world as it was.
    fn set_state(&mut self, state: PyRef<'_, SimState>) -> PyResult<()> {
        self.inner.set_state(&state.inner).map_err(sim_err)
    }

    /// Starts over at time 0 from the configuration ``q`` (25,) (base position m, quaternion
    /// x y z w, 18 joint angles rad) moving with ``v`` (24,) (the base's linear velocity m/s of
    /// its origin and angular velocity rad/s, both in the base frame, then the joint rates;
    /// default at rest): hexapod-dyn's layout, as ``Dynamics`` and ``sensors_to_state`` have
    /// them. Feet may start in the air or in the ground. Raises ``ValueError`` for numbers that
    /// are not finite or a quaternion whose norm is not 1 within 1e-6.
    #[pyo3(signature = (q, v = None))]
    fn reset_to(&mut self, q: &Bound<'_, PyAny>, v: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let (q, v) = configuration_and_velocity(q, v)?;
        self.inner.reset_to(&q, &v).map_err(sim_err)
    }

    /// Applies an external ``force`` (3,) (N) and ``torque`` (3,) (N.m, default none) to
    /// ``body`` (a URDF link name: ``"base_link"``, the default, or ``"legN_coxa"``,
    /// ``"legN_femur"``, ``"legN_tibia"``) for ``duration`` s (rounded to whole steps) from the
    /// next step on: the impulse is ``force * duration``. The force acts at ``point`` (3,) (m,
    /// in the body's own frame; default its origin); ``frame`` says the axes of force and
    /// torque: ``"world"`` (default, fixed directions) or ``"body"`` (turning with the body).
    /// Raises ``ValueError`` for numbers that are not finite, a negative duration, an unknown
    /// body or frame, or more than 64 wrenches at once.
    #[pyo3(signature = (force, torque = None, point = None, *, duration, body = "base_link", frame = "world"))]
    fn apply_wrench(
        &mut self,
        force: &Bound<'_, PyAny>,
        torque: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
        duration: f64,
        body: &str,
        frame: &str,
    ) -> PyResult<()> {
        let wrench = Wrench {
            body: parse_body(body)?,
            force: vector3(force, "force")?,
            torque: torque.map_or(Ok(Vector3::zeros()), |t| vector3(t, "torque"))?,
            point: point.map_or(Ok(Vector3::zeros()), |p| vector3(p, "point"))?,
            frame: WrenchFrame::from_name(frame).ok_or_else(|| {
                value_error(format!("frame must be 'world' or 'body', got '{frame}'"))
            })?,
        };
        self.inner.apply_wrench(wrench, duration).map_err(sim_err)
    }

    /// Makes a fault happen now, from the next step on: on ``leg`` (1-6), ``joint``
    /// (``"coxa"``, ``"femur"``, ``"tibia"`` or ``"all"``) goes ``kind``: ``"limp"`` (no
    /// torque), ``"stuck"`` (locked at its present angle whatever the command), ``"weak"``
    /// (``fraction``, in (0, 1), of its stall torque and gain kept) or, for ``joint="all"``,
    /// ``"lost"`` (the leg's links out of the contact and, but for 0.1 %, of the load). A
    /// joint's new fault replaces its old one. Raises ``ValueError`` naming what is wrong and
    /// what is allowed.
    #[pyo3(signature = (leg, joint, kind, *, fraction = None))]
    fn apply_fault(
        &mut self,
        leg: i64,
        joint: &str,
        kind: &str,
        fraction: Option<f64>,
    ) -> PyResult<()> {
        let scheduled =
            ScheduledFault::parse_parts(0.0, leg, joint, kind, fraction).map_err(sim_err)?;
        self.inner.apply_fault(&scheduled.fault).map_err(sim_err)
    }

    /// The faults in effect: a dict of ``joints`` (18 str, leg-major: ``"working"``,
    /// ``"limp"``, ``"stuck"`` or ``"weak"``), ``stuck_angle`` (18,) (rad; NaN where not
    /// stuck), ``strength`` (18,) (the fraction of its stall torque each servo keeps: 1 working
    /// or stuck, 0 limp) and ``lost`` (6,) bool (legs lost).
    #[getter]
    fn health<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let health = self.inner.health();
        let mut names = Vec::with_capacity(NUM_JOINTS);
        let mut angles = Vec::with_capacity(NUM_JOINTS);
        let mut strength = Vec::with_capacity(NUM_JOINTS);
        for joint in &health.joints {
            let (name, angle, kept) = match *joint {
                JointHealth::Working => ("working", f64::NAN, 1.0),
                JointHealth::Limp => ("limp", f64::NAN, 0.0),
                JointHealth::Stuck { angle } => ("stuck", angle, 1.0),
                JointHealth::Weak { fraction } => ("weak", f64::NAN, fraction),
            };
            names.push(name);
            angles.push(angle);
            strength.push(kept);
        }
        dict(
            py,
            &[
                ("joints", names.into_bound_py_any(py)?),
                (
                    "stuck_angle",
                    Array1::from(angles).into_pyarray(py).into_any(),
                ),
                (
                    "strength",
                    Array1::from(strength).into_pyarray(py).into_any(),
                ),
                (
                    "lost",
                    Array1::from(health.lost.to_vec())
                        .into_pyarray(py)
                        .into_any(),
                ),
            ],
        )
    }

    /// The sum of the external forces that act in the next step (3,) (N, world axes).
    #[getter]
    fn external_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.external_force().as_slice().to_vec()).into_pyarray(py)
    }

    /// A simulation of the same robot and settings in the same state, continuing as this one
    /// would (bit-identically).
    fn __copy__(&self) -> PyResult<Self> {
        let mut copy =
            SimSimulation::new(self.inner.robot(), *self.inner.config()).map_err(sim_err)?;
        copy.set_state(&self.inner.state()).map_err(sim_err)?;
        Ok(Self { inner: copy })
    }

    /// See ``__copy__`` (a simulation shares nothing with its copies).
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.__copy__()
    }

    /// Pickle support: the robot, the settings and the state (the engine's warm start
    /// included: Rapier's whole world, or the native engine's last velocity change). An
    /// unpickled simulation continues bit-identically on either engine.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        let py = slf.py();
        let this = slf.borrow();
        let restore = slf.get_type().getattr("_restore")?;
        Ok((
            restore,
            (
                Robot {
                    inner: this.inner.robot().clone(),
                },
                config_dict(py, this.inner.config())?,
                SimState {
                    inner: this.inner.state(),
                },
            ),
        ))
    }

    /// The simulation of ``robot`` with the settings ``config`` (the keywords of the
    /// constructor) put in ``state``: what a pickle holds.
    #[staticmethod]
    fn _restore(
        py: Python<'_>,
        robot: PyRef<'_, Robot>,
        config: &Bound<'_, PyDict>,
        state: PyRef<'_, SimState>,
    ) -> PyResult<Self> {
        let options = Options::new(py, Some(config), "")?;
        let config = sim_config(&options)?;
        options.finish("Simulation()", &[&SIM_KEYWORDS])?;
        let mut inner = SimSimulation::new(&robot.inner, config).map_err(sim_err)?;
        inner.set_state(&state.inner).map_err(sim_err)?;
        Ok(Self { inner })
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(robot='{}', time={} s, steps={}, time_step={} s)",
            self.inner.robot().name(),
            self.inner.time(),
            self.inner.steps(),
            self.inner.config().time_step
        )
    }
}

/// The `pushes` keyword: a list of dicts of `time`, `duration` (s), `force` (3,) (N, world
/// axes), and optionally `body` (a URDF link name) and `point` (3,) (m, body frame).
fn parse_pushes(value: &Bound<'_, PyAny>) -> PyResult<Vec<Push>> {
    let mut pushes = Vec::new();
    for (i, item) in value.try_iter()?.enumerate() {
        let item = item?;
        let name = format!("pushes[{i}]");
        let Ok(fields) = item.cast::<PyDict>() else {
            return Err(wrong_type(
                &name,
                "a dict of time, duration, force (and body, point)",
                &item,
            ));
        };
        let get = |key: &str| fields.get_item(key);
        let number = |key: &str| -> PyResult<f64> {
            let value = get(key)?.ok_or_else(|| value_error(format!("{name} needs '{key}'")))?;
            value
                .extract::<f64>()
                .map_err(|_| wrong_type(&format!("{name}['{key}']"), "a float", &value))
        };
        let force = get("force")?.ok_or_else(|| value_error(format!("{name} needs 'force'")))?;
        let mut push = Push::on_base(
            number("time")?,
            number("duration")?,
            vector3(&force, "force")?,
        );
        if let Some(body) = get("body")? {
            push.body = parse_body(
                &body
                    .extract::<String>()
                    .map_err(|_| wrong_type(&format!("{name}['body']"), "a str", &body))?,
            )?;
        }
        if let Some(point) = get("point")? {
            push.point = vector3(&point, "point")?;
        }
        for key in fields.keys() {
            let key = key.to_string();
            if !["time", "duration", "force", "body", "point"].contains(&key.as_str()) {
                return Err(value_error(format!(
                    "{name} has the unknown key '{key}': allowed are time, duration, force, body, point"
                )));
            }
        }
        push.validate()
            .map_err(|e| value_error(format!("{name}: {e}")))?;
        pushes.push(push);
    }
    Ok(pushes)
}

/// The `faults` keyword: a list of `"T,LEG,JOINT,KIND"` strings (as `walk --fault` takes
/// them) or dicts of `time` (s), `leg` (1-6), `joint` (`"coxa"`, `"femur"`, `"tibia"` or
/// `"all"`, the default), `kind` (`"limp"`, `"stuck"`, `"weak"`, `"lost"`) and, for `"weak"`,
/// `fraction`.
fn parse_faults(value: &Bound<'_, PyAny>) -> PyResult<Vec<ScheduledFault>> {
    let mut faults = Vec::new();
    for (i, item) in value.try_iter()?.enumerate() {
        let item = item?;
        let name = format!("faults[{i}]");
        let error = |e: SimError| value_error(format!("{name}: {e}"));
        if let Ok(text) = item.extract::<String>() {
            faults.push(ScheduledFault::parse(&text).map_err(error)?);
            continue;
        }
        let Ok(fields) = item.cast::<PyDict>() else {
            return Err(wrong_type(
                &name,
                "a str 'T,LEG,JOINT,KIND' or a dict of time, leg, joint, kind (and fraction)",
                &item,
            ));
        };
        let options = Options::new(value.py(), Some(fields), "")?;
        let missing = |key: &str| value_error(format!("{name} needs '{key}'"));
        let time = options.float("time")?.ok_or_else(|| missing("time"))?;
        let leg = options.take("leg")?.ok_or_else(|| missing("leg"))?;
        let leg = leg
            .extract::<i64>()
            .map_err(|_| wrong_type(&format!("{name}['leg']"), "an int from 1 to 6", &leg))?;
        let joint = options.string("joint")?.unwrap_or_else(|| "all".into());
        let kind = options.string("kind")?.ok_or_else(|| missing("kind"))?;
        let fraction = options.float("fraction")?;
        if let Some(key) = options.left() {
            return Err(value_error(format!(
                "{name} has the unknown key {}: allowed are time, leg, joint, kind, fraction",
                repr(&key)
            )));
        }
        faults
            .push(ScheduledFault::parse_parts(time, leg, &joint, &kind, fraction).map_err(error)?);
    }
    Ok(faults)
}

/// The `recovery` keyword: a dict of any of `replan` (bool), `detection` (`"delay"` or
/// `"tracking"`), `delay`, `tracking_error`, `tracking_time`, `transition_time` (floats);
/// the others keep [`Recovery::default`]'s values.
fn parse_recovery<'py>(py: Python<'py>, value: &Bound<'py, PyAny>) -> PyResult<Recovery> {
    let Ok(fields) = value.cast::<PyDict>() else {
        return Err(wrong_type(
            "recovery",
            "a dict of replan, detection, delay, tracking_error, tracking_time, transition_time",
            value,
        ));
    };
    let options = Options::new(py, Some(fields), "recovery.")?;
    let mut recovery = Recovery::default();
    if let Some(replan) = options.flag("replan")? {
        recovery.replan = replan;
    }
    if let Some(name) = options.string("detection")? {
        recovery.detection = Detection::from_name(&name).ok_or_else(|| {
            value_error(format!(
                "recovery.detection must be 'delay' or 'tracking', got '{name}'"
            ))
        })?;
    }
    for (key, field) in [
        ("delay", &mut recovery.delay),
        ("tracking_error", &mut recovery.tracking_error),
        ("tracking_time", &mut recovery.tracking_time),
        ("transition_time", &mut recovery.transition_time),
    ] {
        if let Some(value) = options.float(key)? {
            *field = value;
        }
    }
    options.finish(
        "recovery",
        &[&[
            "replan",
            "detection",
            "delay",
            "tracking_error",
            "tracking_time",
            "transition_time",
        ]],
    )?;
    recovery.validate().map_err(sim_err)?;
    Ok(recovery)
}

/// What `Simulation.__reduce__` gives: the function that rebuilds it and its arguments.
type Reduced<'py> = (Bound<'py, PyAny>, (Robot, Bound<'py, PyDict>, SimState));

/// A float64 vector returned to Python.
pub(crate) type Array<'py> = Bound<'py, PyArray1<f64>>;

/// A (3,) vector argument.
pub(crate) fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let (input, _) = Input::with_shape(obj, name, &[&[Some(3)]])?;
    Ok(Vector3::from_column_slice(input.data()?))
}

/// A body of the robot by its URDF link name.
fn parse_body(name: &str) -> PyResult<RobotBody> {
    RobotBody::from_name(name).ok_or_else(|| {
        value_error(format!(
            "body must be 'base_link' or 'legN_coxa', 'legN_femur', 'legN_tibia' (N = 1..6), \
             got '{name}'"
        ))
    })
}

// ------------------------------------------------------------------------------- rollouts

/// Runs a walk of the gait engine in the simulation and records it: builds the world (the
/// keywords of ``Simulation``), settles the robot standing for ``settle_time`` s, then walks
/// for ``duration`` s, the planner's joint targets given to the servos at every step.
/// Computed in Rust without the GIL.
///
/// ``robot``: a ``Robot`` (default: the built-in PhantomX). The walk: ``duration`` (s,
/// default 10), ``settle_time`` (s, default 0.5), ``command`` (``(forward, sideways,
/// yaw_rate)``, m/s, m/s, rad/s, body frame, given at the start and blended in over the
/// ramp time; default ``None``: straight ahead at the planner's largest forward speed),
/// ``feedforward`` (default ``True``: add the Newton-Euler torques of the planned motion,
/// with the distributor's forces, to the servos' duty), ``feedforward_feet`` (the feet those
/// forces are planned for: ``"down"``, the default, the feet on the ground; or
/// ``"down-in-stance"``, those of them the gait has in stance, which unloads a lifting foot at
/// once), ``cross_checks`` (default ``True``:
/// the force distributor's prediction and the Newton-Euler torques every step). The gait:
/// ``gait``, ``step_length``, ``step_height``, ``step_time``, ``samples``, ``support``,
/// ``ramp_time``, ``neutral_feet`` as ``GaitPlanner`` takes them (default: the paper's walk).
/// ``pushes``: a list of dicts of ``time`` (s, walk time), ``duration`` (s), ``force`` (3,)
/// (N, world axes) and optionally ``body`` (a URDF link, default ``"base_link"``) and
/// ``point`` (3,) (m, body frame). ``faults``: a list of ``"T,LEG,JOINT,KIND"`` strings as
/// ``walk --fault`` takes them (``"3,2,femur,limp"``, ``"4,5,all,weak:0.3"``,
/// ``"2,1,all,lost"``) or dicts of ``time`` (s, walk time), ``leg`` (1-6), ``joint``
/// (``"coxa"``, ``"femur"``, ``"tibia"``, ``"all"``: the default), ``kind`` (``"limp"``,
/// ``"stuck"``, ``"weak"``, ``"lost"``) and, for ``"weak"``, ``fraction``. ``recovery``: how
/// the walk answers them, a dict of any of ``replan`` (default ``True``: a wave on the
/// working legs, the body shifted over them), ``detection`` (``"delay"``, the default, or
/// ``"tracking"``: from the servos' position error), ``delay`` (s, 0.1),
/// ``tracking_error`` (rad, 0.2), ``tracking_time`` (s, 0.1), ``transition_time`` (s, 1).
/// What happened is ``summary["events"]``: dicts of ``time``, ``kind`` (``"fault"``,
/// ``"detected"``, ``"replanned"``, ``"replan-failed"``), ``description``, and ``leg`` or
/// ``working``.
///
/// ``controller``: a callable that drives the servos instead of the walk's own controller,
/// called every ``1 / control_rate`` s (default every step; the last command held between
/// calls) with the GIL taken for the call only. It gets the dict of ``Simulation.sensors()``
/// with ``time`` the walk time, plus ``gait_targets`` and ``gait_feedforward`` (18,) (the walk's
/// own command: returning both reproduces its walk exactly), ``stance`` (6,) and
/// ``cycle_phase``; the dict and its arrays are reused from call to call (copy what you keep).
/// It returns (18,) targets (rad), a dict of ``targets`` (and ``feedforward``, N.m) or of
/// ``torques`` (N.m), or ``None`` for the walk's own command (a callable that only watches,
/// or steps in now and then). Its exception is raised as it is.
///
/// ``config``: instead of those keywords, the settings of a walk as ``walk --config FILE``
/// reads them, the TOML text of the file (``walk --print-config`` prints every key; the keys
/// not given keep their defaults, the paper's walk; ``[output]`` is checked, not used): the
/// same walk as ``walk`` runs and logs. No other keyword may be given with it. Its ``urdf``,
/// if set, is the robot (a path from the current directory, as for ``walk``) and ``robot``
/// must be ``None``; without it, the robot is ``robot``. The settings the TOML has no key
/// for are the paper walk's: ``gravity``, ``compliance_slope``, ``armature`` and
/// ``neutral_feet`` their defaults (``[gait] ramp_time`` defaults to ``step_time``, as
/// the keyword does).
///
/// Returns a dict of arrays with one row per step of the walk (N steps, ``time`` from the
/// start of the walk, the end of each step): the keys of ``Simulation.sensors()`` with a rows
/// axis; ``target``, ``feedforward`` (N, 18): the joint targets (rad) and feed-forward
/// torques (N.m; zero without feed-forward); ``external_force`` (N, 3): the pushes' force over
/// each step (N, world axes); ``newton_euler_torque`` (N, 18): the joint
/// torques of the measured motion with the measured foot forces (N.m; NaN rows without
/// cross-checks); ``predicted_force`` (N, 6, 3): the distributor's quasi-static ground
/// forces for the feet in contact at the start of the step (N, world frame; NaN where it has
/// none); ``stance`` (N, 6) bool: the legs the gait has in stance; ``cycle_phase`` (N,);
/// ``planned_position`` (N, 3): the planned body position (m, world frame; its ground is the
/// start height, so compare x and y). Besides: ``summary``, the walk's figures of merit (a
/// dict of ``int``, ``float``, ``(low, high)`` tuples and arrays), ``weight`` (N),
/// ``command`` (the command walked), ``start`` (the sensors at the end of the settling,
/// at time 0: the walk's times count from there).
///
/// Raises ``ValueError`` with the Rust message for a bad setting (durations negative or not
/// finite, the world's ranges, the planner's parameters, a command it does not allow), for
/// more than a million steps, and if the simulation diverges; for a ``config`` that does not
/// parse (its message after ``"config: "``: TOML syntax, an unknown key, a value of the wrong
/// type or an unknown choice, a URDF that cannot be loaded), and for ``config`` given with
/// other keywords, or with ``robot`` when it sets ``urdf``; ``TypeError`` for an unknown
/// keyword, and for a ``config`` that is not a ``str``.
#[pyfunction]
#[pyo3(
    signature = (robot = None, *, config = None, controller = None, control_rate = None, **keywords),
    text_signature = "(robot=None, *, config=None, controller=None, control_rate=None, duration=10.0, settle_time=0.5, gait='tripod', \
                      step_length=0.04, step_height=0.03, step_time=2.0, samples=41, \
                      support='paper', ramp_time=None, neutral_feet=None, command=None, \
                      feedforward=True, feedforward_feet='down', cross_checks=True, \
                      pushes=None, faults=None, recovery=None, time_step=0.001, gravity=9.81, \
                      friction=0.8, restitution=0.0, solver_iterations=2, terrain='flat', \
                      compliance_slope=0.16378456323700455, armature=0.0, stall_torque_scale=1.0, \
                      articulation='multibody', engine='rapier', contact=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout<'py>(
    py: Python<'py>,
    robot: Option<PyRef<'py, Robot>>,
    config: Option<&str>,
    controller: Option<Bound<'py, PyAny>>,
    control_rate: Option<f64>,
    keywords: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (walk, robot) = match config {
        None => (
            WalkArgs::parse(py, keywords, "rollout()")?,
            robot_or_default(robot),
        ),
        Some(text) => {
            if let Some(keywords) = keywords.filter(|k| !k.is_empty()) {
                let names: Vec<String> = keywords.keys().iter().map(|k| k.to_string()).collect();
                return Err(value_error(format!(
                    "rollout(): config (a walk's TOML) takes the place of the other keywords, \
                     got {} too: give the settings in one of the two",
                    names.join(", ")
                )));
            }
            let (walk, urdf_robot, payload) = WalkArgs::from_toml(text)?;
            let robot = match (urdf_robot, robot) {
                (Some(_), Some(_)) => {
                    return Err(value_error(
                        "rollout(): config sets urdf, the robot, and robot is given too: \
                         give the robot in one of the two",
                    ));
                }
                (Some(robot), None) => robot,
                // The given robot (or the built-in one) with the config's payload.
                (None, robot) if payload.payload_mass != 0.0 => robot_or_default(robot)
                    .with_payload(payload.payload_mass, &payload.payload_com.into())
                    .map_err(|e| value_error(format!("config: robot: {e}")))?,
                (None, robot) => robot_or_default(robot),
            };
            (walk, robot)
        }
    };
    walk.steps()?;
    let config = walk.config.clone();
    let Some(callable) = controller.filter(|c| !c.is_none()) else {
        if control_rate.is_some() {
            return Err(value_error(
                "rollout(): control_rate is the rate of a controller; give controller too",
            ));
        }
        return interruptible(py, |cancel| {
            hexapod_sim::walk::rollout(&robot, &config, |_| until(cancel)).and_then(Recorded::new)
        })?
        .map_err(|error| sim_error(&error, walk.message(&error)))?
        .into_dict(py);
    };
    if !callable.is_callable() {
        return Err(wrong_type(
            "controller",
            "a callable taking the sensors dict",
            &callable,
        ));
    }
    let dt = config.sim.time_step;
    let every = match control_rate {
        None => 1,
        Some(rate) if rate.is_finite() && rate > 0.0 && rate <= 1.0 / dt * (1.0 + 1e-9) => {
            ((1.0 / (rate * dt)).round() as usize).max(1)
        }
        Some(rate) => {
            return Err(value_error(format!(
                "control_rate = {rate} Hz is not allowed: a finite rate > 0 and at most the \
                 step rate, {} Hz",
                1.0 / dt
            )));
        }
    };
    let mut controller = PyController::new(
        callable.unbind(),
        config.gait_controller(&robot).map_err(sim_err)?,
        every,
    );
    let result = py.detach(|| {
        hexapod_sim::walk::rollout_controlled(&robot, &config, &mut controller, |_| {
            ControlFlow::Continue(())
        })
    });
    if let Some(error) = controller.take_error() {
        return Err(error);
    }
    match result {
        Ok((series, None)) => Recorded::new(series).map_err(sim_err)?.into_dict(py),
        Ok((_, Some(error))) | Err(error) => Err(sim_error(&error, walk.message(&error))),
    }
}

/// Runs many walks on the available cores (the Rust ``rollout_batch``, one thread per core,
/// without the GIL): ``configs`` is a list of dicts of ``rollout``'s keyword arguments, one
/// per walk, each on ``robot`` (default: the built-in PhantomX) or on the ``Robot`` under its
/// own ``"robot"`` key (a payload sweep: ``[{"robot": robot.with_payload(m)} for m in
/// masses]``). Returns the list of their results, in order: with ``keep="all"`` (default)
/// each is what ``rollout(robot, **config)`` gives; with ``keep="summary"`` only its
/// ``"summary"`` dict (no per-step arrays: each walk's samples are freed when it ends).
///
/// With ``errors="raise"`` (default), raises the error of the first failing config, its
/// message prefixed by ``"configs[i]: "``: an unknown keyword, a value of the wrong type or
/// form (an unknown terrain, gait or support...) or more than a million steps before anything
/// runs, an error of the rollout (``ValueError``) after all have run. With
/// ``errors="return"``, a failing config's item is that exception (an instance, not raised)
/// and the others run. ``ValueError`` for more than a million steps in all.
#[pyfunction]
#[pyo3(signature = (configs, robot = None, *, keep = "all", errors = "raise"))]
pub(crate) fn rollout_batch<'py>(
    py: Python<'py>,
    configs: &Bound<'py, PyAny>,
    robot: Option<PyRef<'py, Robot>>,
    keep: &str,
    errors: &str,
) -> PyResult<Bound<'py, PyList>> {
    let summary_only = match keep {
        "all" => false,
        "summary" => true,
        other => {
            return Err(value_error(format!(
                "keep must be 'all' or 'summary', got '{other}'"
            )));
        }
    };
    let raise = match errors {
        "raise" => true,
        "return" => false,
        other => {
            return Err(value_error(format!(
                "errors must be 'raise' or 'return', got '{other}'"
            )));
        }
    };
    let in_config = |i: usize, error: PyErr| {
        PyErr::from_type(
            error.get_type(py),
            format!("configs[{i}]: {}", error.value(py)),
        )
    };
    let default_robot = robot_or_default(robot);
    // Per config: its robot and walk, or the error that keeps it from running.
    let mut items: Vec<Result<(KinRobot, WalkArgs), PyErr>> = Vec::new();
    let mut total = 0;
    for (i, item) in configs.try_iter()?.enumerate() {
        let item = item?;
        let Ok(keywords) = item.cast::<PyDict>() else {
            return Err(wrong_type(
                &format!("configs[{i}]"),
                "a dict of rollout's keyword arguments (and robot)",
                &item,
            ));
        };
        let parsed = (|| -> PyResult<(KinRobot, WalkArgs)> {
            let keywords = keywords.copy()?;
            let robot = match keywords.get_item("robot")? {
                Some(value) => {
                    keywords.del_item("robot")?;
                    match value.cast::<Robot>() {
                        Ok(robot) => robot.get().inner.clone(),
                        Err(_) if value.is_none() => default_robot.clone(),
                        Err(_) => return Err(wrong_type("robot", "a Robot or None", &value)),
                    }
                }
                None => default_robot.clone(),
            };
            let walk = WalkArgs::parse(py, Some(&keywords), "rollout()")?;
            total += walk.steps()?;
            // Every walk is checked before any runs.
            hexapod_sim::walk::check(&robot, &walk.config)
                .map_err(|e| sim_error(&e, walk.message(&e)))?;
            Ok((robot, walk))
        })()
        .map_err(|e| in_config(i, e));
        if raise && let Err(error) = parsed {
            return Err(error);
        }
        items.push(parsed);
    }
    if total > MAX_STEPS {
        return Err(value_error(format!(
            "the walks are {total} steps in all, more than the {MAX_STEPS} one call may take"
        )));
    }
    let runnable: Vec<(&KinRobot, &WalkConfig)> = items
        .iter()
        .filter_map(|item| item.as_ref().ok())
        .map(|(robot, walk)| (robot, &walk.config))
        .collect();
    /// A walk as the batch keeps it.
    enum Kept {
        All(Box<Recorded>),
        Summary(Box<WalkSummary>),
    }
    let mut results = interruptible(py, |cancel| {
        hexapod_sim::walk::rollout_batch_map(&runnable, cancel, |result| {
            result.and_then(|series| {
                Ok(if summary_only {
                    Kept::Summary(Box::new(series.summary()))
                } else {
                    Kept::All(Box::new(Recorded::new(series)?))
                })
            })
        })
    })?
    .into_iter();
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.into_iter().enumerate() {
        let result = match item {
            Err(error) => Err(error),
            Ok((_, walk)) => match results.next().expect("one result per runnable walk") {
                Ok(Kept::All(recorded)) => Ok(recorded.into_dict(py)?),
                Ok(Kept::Summary(summary)) => Ok(summary_dict(py, &summary)?),
                Err(error) => Err(sim_error(
                    &error,
                    format!("configs[{i}]: {}", walk.message(&error)),
                )),
            },
        };
        match result {
            Ok(dict) => out.push(dict.into_any()),
            Err(error) if raise => return Err(error),
            Err(error) => out.push(error.into_value(py).into_bound(py).into_any()),
        }
    }
    PyList::new(py, out)
}
