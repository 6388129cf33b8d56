//! Keyword options and the simulation settings' parsers: what `Simulation(...)`, `rollout`,
//! `Batch` and the log take as keywords, checked and turned into the Rust settings, and back
//! into Python objects.

use hexapod_sim::control::{Detection, Recovery};
use hexapod_sim::walk::{Push, ScheduledFault};
use hexapod_sim::{
    Articulation, ContactModel, Engine, RobotBody, ServoModel, SimConfig, SimError, Terrain,
};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt, PyString};

use crate::common::arrays::vector3;
use crate::common::convert::{dict, repr, sim_err, value_error, wrong_type};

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
pub(crate) const WALK_KEYWORDS: [&str; 17] = [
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
    pub(crate) fn take(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let value = self.items.get_item(key)?;
        if value.is_some() {
            self.items.del_item(key)?;
        }
        Ok(value)
    }

    /// [`Options::take`], `None` standing for not given (the keywords whose default is `None`).
    pub(crate) fn optional(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.take(key)?.filter(|value| !value.is_none()))
    }

    /// A float (any real number), if given.
    pub(crate) fn float(&self, key: &str) -> PyResult<Option<f64>> {
        self.take(key)?
            .map(|value| {
                value
                    .extract::<f64>()
                    .map_err(|_| wrong_type(&format!("{}{key}", self.prefix), "a float", &value))
            })
            .transpose()
    }

    /// A bool, if given.
    pub(crate) fn flag(&self, key: &str) -> PyResult<Option<bool>> {
        self.take(key)?
            .map(|value| {
                value
                    .extract::<bool>()
                    .map_err(|_| wrong_type(&format!("{}{key}", self.prefix), "a bool", &value))
            })
            .transpose()
    }

    /// A str, if given.
    pub(crate) fn string(&self, key: &str) -> PyResult<Option<String>> {
        self.take(key)?
            .map(|value| {
                value
                    .extract::<String>()
                    .map_err(|_| wrong_type(&format!("{}{key}", self.prefix), "a str", &value))
            })
            .transpose()
    }

    /// A key not taken, if any.
    pub(crate) fn left(&self) -> Option<Bound<'py, PyAny>> {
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
pub(crate) fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The `articulation` keyword: an [`Articulation::name`].
pub(crate) fn parse_articulation(name: &str) -> PyResult<Articulation> {
    Articulation::from_name(name).ok_or_else(|| {
        let allowed = one_of(&Articulation::ALL.map(Articulation::name));
        value_error(format!("articulation must be {allowed}, got '{name}'"))
    })
}

/// The `solver_iterations` keyword: an `int`. A negative one gets the range error of
/// [`SimConfig::validate`] (which refuses 0 as well) with the value given; one beyond 64 bits
/// is refused.
pub(crate) fn solver_iterations(value: &Bound<'_, PyAny>) -> PyResult<usize> {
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
pub(crate) const CONTACT_FIELDS: [&str; 6] = [
    "time_constant",
    "damping_ratio",
    "friction_regularization",
    "margin",
    "tolerance",
    "max_iterations",
];

/// The `contact` keyword: a dict of some of [`ContactModel`]'s fields ([`CONTACT_FIELDS`]);
/// the others keep their defaults. Their ranges are checked by the simulation.
pub(crate) fn parse_contact(value: &Bound<'_, PyAny>) -> PyResult<ContactModel> {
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
pub(crate) fn contact_object<'py>(
    py: Python<'py>,
    model: &ContactModel,
) -> PyResult<Bound<'py, PyAny>> {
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
pub(crate) const TERRAIN_FORMS: &str = "'flat', {'kind': 'slope', 'angle': a} or {'kind': 'rough', \
                             'amplitude': a, 'cell': c, 'size': s, 'seed': n}";

/// The `terrain` keyword: `"flat"`, or a dict with the `kind` (`"flat"`, `"slope"` or
/// `"rough"`) and the fields of that [`Terrain`] (`angle`; `amplitude`, `cell`, `size` and
/// the optional `seed`, default 0). Their ranges are checked by the simulation.
pub(crate) fn parse_terrain(value: &Bound<'_, PyAny>) -> PyResult<Terrain> {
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
    let seed = || match fields.take("seed")? {
        Some(seed) => terrain_seed(&seed),
        None => Ok(0),
    };
    let terrain = Terrain::from_parts(&kind, number, seed)
        .unwrap_or_else(|| Err(bad(format!("got the kind '{kind}'"))))?;
    match fields.left() {
        Some(key) => Err(bad(format!("a {kind} terrain has no field {}", repr(&key)))),
        None => Ok(terrain),
    }
}

/// The `seed` of a rough terrain: an `int` in [0, 2^64).
pub(crate) fn terrain_seed(value: &Bound<'_, PyAny>) -> PyResult<u64> {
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
pub(crate) fn terrain_object<'py>(
    py: Python<'py>,
    terrain: &Terrain,
) -> PyResult<Bound<'py, PyAny>> {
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
pub(crate) fn config_dict<'py>(
    py: Python<'py>,
    config: &SimConfig,
) -> PyResult<Bound<'py, PyDict>> {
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

/// The steps of `duration` s at `time_step` s, as the simulation counts them; more than
/// [`MAX_STEPS`] are refused.
pub(crate) fn steps_of(name: &str, duration: f64, time_step: f64) -> PyResult<usize> {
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

/// The `pushes` keyword: a list of dicts of `time`, `duration` (s), `force` (3,) (N, world
/// axes), and optionally `body` (a URDF link name) and `point` (3,) (m, body frame).
pub(crate) fn parse_pushes(value: &Bound<'_, PyAny>) -> PyResult<Vec<Push>> {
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
pub(crate) fn parse_faults(value: &Bound<'_, PyAny>) -> PyResult<Vec<ScheduledFault>> {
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
pub(crate) fn parse_recovery<'py>(
    py: Python<'py>,
    value: &Bound<'py, PyAny>,
) -> PyResult<Recovery> {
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

/// A body of the robot by its URDF link name.
pub(crate) fn parse_body(name: &str) -> PyResult<RobotBody> {
    RobotBody::from_name(name).ok_or_else(|| {
        value_error(format!(
            "body must be 'base_link' or 'legN_coxa', 'legN_femur', 'legN_tibia' (N = 1..6), \
             got '{name}'"
        ))
    })
}

#[cfg(test)]
mod tests {
    use hexapod_sim::app::settings::SETTINGS;

    use super::{SIM_KEYWORDS, WALK_KEYWORDS};

    #[test]
    fn the_keywords_are_the_settings_table_s_python_column() {
        let mut keywords: Vec<&str> = SIM_KEYWORDS.iter().chain(&WALK_KEYWORDS).copied().collect();
        let mut tabled: Vec<&str> = SETTINGS.iter().filter_map(|s| s.python).collect();
        keywords.sort_unstable();
        tabled.sort_unstable();
        assert_eq!(keywords, tabled);
    }
}
