//! `Batch`: many simulated walks stepped together on every core, without the GIL
//! ([`hexapod_sim::walk::batch`]), with actions in and observations out as `(N, ...)` arrays.

use hexapod_kin::{NUM_JOINTS, NUM_LEGS};
use hexapod_sim::walk::batch::{
    ActionMode, Batch as SimBatch, BatchError, Observation, SensorNoise, WorldSpec,
};
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::common::arrays::vector3;
use crate::common::convert::{Input, sim_error, value_error, wrong_type};
use crate::kinematics::Robot;
use crate::kinematics::robot_or_default;
use crate::sim::state::SimState;
use crate::sim::walk_args::WalkArgs;
use hexapod_sim::app::run::RobotSection;

/// Writes one world's values of an observation array into its row.
type Column = fn(&Observation, &mut [f64]);

/// The float observation arrays: name, values per world (`0`: one, a 1-D array), and what
/// fills a world's row.
const FLOAT_COLUMNS: [(&str, usize, Column); 14] = [
    ("time", 0, |o, r| r[0] = o.time),
    ("q", NUM_JOINTS, |o, r| r.copy_from_slice(o.q.as_slice())),
    ("dq", NUM_JOINTS, |o, r| r.copy_from_slice(o.dq.as_slice())),
    ("orientation", 4, |o, r| {
        r.copy_from_slice(o.orientation.coords.as_slice())
    }),
    ("linear_velocity", 3, |o, r| {
        r.copy_from_slice(o.linear_velocity.as_slice())
    }),
    ("angular_velocity", 3, |o, r| {
        r.copy_from_slice(o.angular_velocity.as_slice())
    }),
    ("position", 3, |o, r| {
        r.copy_from_slice(o.position.as_slice())
    }),
    ("normal_forces", NUM_LEGS, |o, r| {
        r.copy_from_slice(&o.normal_forces)
    }),
    ("cycle_phase", 0, |o, r| r[0] = o.cycle_phase),
    ("command", 3, |o, r| {
        r.copy_from_slice(&[o.command.forward, o.command.sideways, o.command.yaw_rate])
    }),
    ("gait_targets", NUM_JOINTS, |o, r| {
        r.copy_from_slice(o.gait_targets.as_slice())
    }),
    ("targets", NUM_JOINTS, |o, r| {
        r.copy_from_slice(o.targets.as_slice())
    }),
    ("torque", NUM_JOINTS, |o, r| {
        r.copy_from_slice(o.torque.as_slice())
    }),
    ("energy", 0, |o, r| r[0] = o.energy),
];

/// N simulated walks stepped together on every core, without the GIL: parameter sweeps,
/// randomized conditions and learned controllers (``hexapod.gym`` builds on it).
///
/// ``Batch(worlds=1, robot=None, *, action="offsets", substeps=1, threads=None,
/// **settings)``: ``worlds`` is a number of worlds alike, or a list of dicts, one per world,
/// each overriding ``settings`` for its world. A world's settings are ``rollout``'s keywords
/// (the world: ``engine``, ``friction``, ``terrain``, ``compliance_slope``,
/// ``stall_torque_scale``, ``time_step``...; the gait and its ``command``;
/// ``settle_time``; ``pushes`` and ``faults`` at their times; ``feedforward`` and
/// ``cross_checks`` are off and must stay so: the action is the controller; ``duration`` is
/// not used) and these:
///
/// * ``robot``: a ``Robot`` (default ``robot``, or the built-in PhantomX);
/// * ``payload_mass`` (kg, default 0) and ``payload_com`` ((3,), m, body frame): a payload
///   fixed to the body (``Robot.with_payload``);
/// * ``latency``: control latency (simulation steps, an int in [0, 1000]; 0): an action's
///   targets reach the servos that many steps later;
/// * ``angle_noise`` (rad, in [0, 1]) and ``rate_noise`` (rad/s, in [0, 10]): standard
///   deviations of Gaussian noise on the observed joint angles and rates; ``seed`` (int) seeds
///   it;
/// * ``initial_state``: a ``SimState`` to start from instead of the robot settled standing.
///
/// Each world is built settled on its feet (``settle_time`` holding the gait's first
/// targets, as ``rollout`` starts) and its gait planned. ``step(actions)`` takes an (N, 18)
/// array (rad, leg-major): with ``action="offsets"`` offsets added to each world's gait
/// targets of every simulation step, with ``"absolute"`` the targets themselves; clamped to
/// the joints' limits, delayed by the latency, held for ``substeps`` simulation steps. A world
/// that diverges stops (``failed``, ``errors()``) until ``reset`` starts it again; the others
/// go on. ``threads`` sets the number of threads (default: every core).
///
/// ``observation()`` (and what ``step`` and ``reset`` return) is one dict of arrays with a
/// leading axis of N worlds, refilled in place by every ``step`` and ``reset`` (copy what
/// you keep): ``time`` (s since the world's start or reset), ``steps`` (int64), ``q`` and
/// ``dq`` (rad, rad/s, with the noise), ``orientation`` ((N, 4), base to world, x y z w),
/// ``linear_velocity`` and ``angular_velocity`` ((N, 3), m/s and rad/s, base frame),
/// ``position`` ((N, 3), m, world frame), ``contacts`` ((N, 6) bool), ``normal_forces``
/// ((N, 6), N), ``cycle_phase`` (in [0, 1), the gait's, at the end of the next step),
/// ``command`` ((N, 3): forward, sideways m/s, yaw rate rad/s), ``gait_targets`` (rad, the
/// gait's for the next step: what offsets add to), ``targets`` (rad, what drove the last
/// step), ``torque`` (N.m, applied over the last step), ``energy`` (J, the servos' absolute
/// work over the last ``step``), ``failed`` (bool).
///
/// Raises ``ValueError`` for a bad setting (``"worlds[i]: "`` and the message), a bad shape
/// or a non-finite action, ``TypeError`` for an unknown key.
#[pyclass(module = "hexapod", name = "Batch")]
pub(crate) struct Batch {
    inner: SimBatch,
    /// The observation dict, and its arrays by name (floats in [`FLOAT_COLUMNS`] order).
    observation: Py<PyDict>,
    floats: Vec<Py<PyArrayDyn<f64>>>,
    steps: Py<PyArray1<i64>>,
    contacts: Py<PyArray2<bool>>,
    failed: Py<PyArray1<bool>>,
}

/// The world of one dict of settings: `rollout`'s keywords and the batch's own (`robot`,
/// `payload_mass`, `payload_com`, `latency`, `angle_noise`, `rate_noise`, `seed`,
/// `initial_state`).
fn world_spec(
    py: Python<'_>,
    settings: &Bound<'_, PyDict>,
    default_robot: &hexapod_kin::Robot,
) -> PyResult<WorldSpec> {
    let settings = settings.copy()?;
    let take = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        let value = settings.get_item(key)?;
        if value.is_some() {
            settings.del_item(key)?;
        }
        Ok(value.filter(|v| !v.is_none()))
    };
    let float = |value: Option<Bound<'_, PyAny>>, name: &str| -> PyResult<Option<f64>> {
        value
            .map(|v| {
                v.extract::<f64>()
                    .map_err(|_| wrong_type(name, "a float", &v))
            })
            .transpose()
    };
    let robot = match take("robot")? {
        Some(value) => match value.cast::<Robot>() {
            Ok(robot) => robot.get().inner.clone(),
            Err(_) => return Err(wrong_type("robot", "a Robot or None", &value)),
        },
        None => default_robot.clone(),
    };
    let payload_mass = float(take("payload_mass")?, "payload_mass")?.unwrap_or(0.0);
    let payload_com = match take("payload_com")? {
        Some(value) => vector3(&value, "payload_com")?.into(),
        None => [0.0; 3],
    };
    let robot = RobotSection {
        payload_mass,
        payload_com,
        ..RobotSection::default()
    }
    .apply(robot)
    .map_err(|e| value_error(e.to_string()))?;
    let latency = match take("latency")? {
        Some(value) => value
            .extract::<i64>()
            .ok()
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| wrong_type("latency", "an int >= 0 (simulation steps)", &value))?,
        None => 0,
    };
    let noise = SensorNoise {
        angle: float(take("angle_noise")?, "angle_noise")?.unwrap_or(0.0),
        rate: float(take("rate_noise")?, "rate_noise")?.unwrap_or(0.0),
    };
    let seed = match take("seed")? {
        Some(value) => value
            .extract::<u64>()
            .map_err(|_| wrong_type("seed", "an int >= 0", &value))?,
        None => 0,
    };
    let initial = match take("initial_state")? {
        Some(value) => Some(
            value
                .cast::<SimState>()
                .map_err(|_| wrong_type("initial_state", "a SimState or None", &value))?
                .borrow()
                .inner
                .clone(),
        ),
        None => None,
    };
    for key in ["feedforward", "cross_checks"] {
        if !settings.contains(key)? {
            settings.set_item(key, false)?;
        }
    }
    let walk = WalkArgs::parse(py, Some(&settings), "Batch()", &robot)?;
    Ok(WorldSpec {
        robot,
        walk: walk.config,
        latency,
        noise,
        seed,
        initial,
    })
}

/// The `n` flags of `value` (a sequence of bools, one per world).
fn bools(value: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<bool>> {
    let flags: Vec<bool> = value
        .try_iter()
        .and_then(|items| items.map(|b| b?.is_truthy()).collect())
        .map_err(|_| wrong_type(name, "a sequence of N bools", value))?;
    if flags.len() != n {
        return Err(value_error(format!(
            "{name} has {} values for {n} worlds: one per world",
            flags.len()
        )));
    }
    Ok(flags)
}

/// A batch error as its exception, the world named.
fn batch_error(error: BatchError) -> PyErr {
    match error {
        BatchError::World { world, error } => {
            sim_error(&error, format!("worlds[{world}]: {error}"))
        }
        BatchError::Input(message) => value_error(message),
    }
}

/// The shape of an observation array of `width` values per world over `n` worlds.
fn shape(n: usize, width: usize) -> Vec<usize> {
    if width == 0 { vec![n] } else { vec![n, width] }
}

impl Batch {
    /// Refills the observation arrays from the worlds and returns their dict.
    fn refill<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.inner;
        let busy = |name: &str, e: &dyn std::fmt::Display| {
            value_error(format!("observation[{name:?}] cannot be refilled: {e}"))
        };
        for ((name, width, write), array) in FLOAT_COLUMNS.iter().zip(&self.floats) {
            let mut array = array.bind(py).readwrite();
            let data = array.as_slice_mut().map_err(|e| busy(name, &e))?;
            for (row, o) in data.chunks_exact_mut((*width).max(1)).zip(b.observations()) {
                write(o, row);
            }
        }
        let mut steps = self.steps.bind(py).readwrite();
        let steps = steps.as_slice_mut().map_err(|e| busy("steps", &e))?;
        let mut contacts = self.contacts.bind(py).readwrite();
        let contacts = contacts.as_slice_mut().map_err(|e| busy("contacts", &e))?;
        let mut failed = self.failed.bind(py).readwrite();
        let failed = failed.as_slice_mut().map_err(|e| busy("failed", &e))?;
        for (i, o) in b.observations().enumerate() {
            steps[i] = o.steps as i64;
            contacts[NUM_LEGS * i..NUM_LEGS * (i + 1)].copy_from_slice(&o.contacts);
            failed[i] = b.error(i).is_some();
        }
        Ok(self.observation.bind(py).clone())
    }
}

#[pymethods]
impl Batch {
    #[new]
    #[pyo3(signature = (worlds = None, robot = None, *, action = "offsets", substeps = 1, threads = None, **settings))]
    fn new(
        py: Python<'_>,
        worlds: Option<&Bound<'_, PyAny>>,
        robot: Option<PyRef<'_, Robot>>,
        action: &str,
        substeps: usize,
        threads: Option<usize>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mode = ActionMode::from_name(action).ok_or_else(|| {
            value_error(format!(
                "action must be 'offsets' or 'absolute', got '{action}'"
            ))
        })?;
        let robot = robot_or_default(robot);
        let common = match settings {
            Some(settings) => settings.copy()?,
            None => PyDict::new(py),
        };
        let overrides: Vec<Bound<'_, PyDict>> = match worlds {
            None => vec![PyDict::new(py)],
            Some(value) if value.extract::<usize>().is_ok() => {
                let n = value.extract::<usize>()?;
                if !(1..=100_000).contains(&n) {
                    return Err(value_error(format!(
                        "worlds = {n} is not allowed: 1 to 100000 worlds"
                    )));
                }
                (0..n).map(|_| PyDict::new(py)).collect()
            }
            Some(value) => value
                .try_iter()
                .map_err(|_| wrong_type("worlds", "an int or a list of dicts", value))?
                .enumerate()
                .map(|(i, item)| {
                    let item = item?;
                    item.cast_into::<PyDict>().map_err(|e| {
                        wrong_type(
                            &format!("worlds[{i}]"),
                            "a dict of settings",
                            e.into_inner().as_any(),
                        )
                    })
                })
                .collect::<PyResult<_>>()?,
        };
        let mut specs = Vec::with_capacity(overrides.len());
        for (i, world) in overrides.iter().enumerate() {
            let merged = common.copy()?;
            merged.update(world.as_mapping())?;
            let spec = world_spec(py, &merged, &robot).map_err(|e| {
                PyErr::from_type(e.get_type(py), format!("worlds[{i}]: {}", e.value(py)))
            })?;
            specs.push(spec);
        }
        let n = specs.len();
        let inner = py
            .detach(|| SimBatch::new(specs, mode, substeps, threads))
            .map_err(batch_error)?;
        let observation = PyDict::new(py);
        let mut floats = Vec::with_capacity(FLOAT_COLUMNS.len());
        for (name, width, _) in FLOAT_COLUMNS {
            let array = numpy::PyArrayDyn::<f64>::zeros(py, shape(n, width), false);
            observation.set_item(name, &array)?;
            floats.push(array.unbind());
        }
        let steps = PyArray1::<i64>::zeros(py, n, false);
        let contacts = PyArray2::<bool>::zeros(py, [n, NUM_LEGS], false);
        let failed = PyArray1::<bool>::zeros(py, n, false);
        observation.set_item("steps", &steps)?;
        observation.set_item("contacts", &contacts)?;
        observation.set_item("failed", &failed)?;
        let batch = Batch {
            inner,
            observation: observation.unbind(),
            floats,
            steps: steps.unbind(),
            contacts: contacts.unbind(),
            failed: failed.unbind(),
        };
        batch.refill(py)?;
        Ok(batch)
    }

    /// Steps every world that has not failed (and is set in ``mask``, (N,) bools, if given)
    /// ``substeps`` simulation steps with its row of ``actions`` ((N, 18), rad, leg-major;
    /// read as ``action`` says), without the GIL, and returns the observation dict (refilled
    /// in place). ``ValueError`` for another shape or a number that is not finite in an
    /// active row (nothing is stepped).
    #[pyo3(signature = (actions, mask = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.inner.len();
        let (input, _) = Input::with_shape(actions, "actions", &[&[Some(n), Some(NUM_JOINTS)]])?;
        let (rows, _) = input.data()?.as_chunks::<NUM_JOINTS>();
        let mask = mask
            .filter(|m| !m.is_none())
            .map(|m| bools(m, "mask", n))
            .transpose()?;
        let inner = &mut self.inner;
        py.detach(|| inner.step(rows, mask.as_deref()))
            .map_err(batch_error)?;
        self.refill(py)
    }

    /// Puts the worlds of ``mask`` ((N,) bools; default every world) back at their start and
    /// returns the observation dict; the others are untouched. ``seed`` reseeds their noise:
    /// an int (world i gets ``seed + i``) or a sequence of N ints or ``None`` (keep the
    /// stream).
    #[pyo3(signature = (mask = None, seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<&Bound<'py, PyAny>>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.inner.len();
        let mask = match mask.filter(|m| !m.is_none()) {
            None => vec![true; n],
            Some(value) => bools(value, "mask", n)?,
        };
        let seeds: Option<Vec<Option<u64>>> = match seed.filter(|s| !s.is_none()) {
            None => None,
            Some(value) => Some(if let Ok(base) = value.extract::<u64>() {
                (0..n as u64).map(|i| Some(base.wrapping_add(i))).collect()
            } else {
                let seeds: Vec<Option<u64>> = value
                    .try_iter()
                    .and_then(|items| items.map(|s| s?.extract::<Option<u64>>()).collect())
                    .map_err(|_| {
                        wrong_type(
                            "seed",
                            "an int >= 0, or a sequence of N ints >= 0 or None",
                            value,
                        )
                    })?;
                if seeds.len() != n {
                    return Err(value_error(format!(
                        "seed has {} values for {n} worlds: one per world",
                        seeds.len()
                    )));
                }
                seeds
            }),
        };
        let inner = &mut self.inner;
        py.detach(|| inner.reset(&mask, seeds.as_deref()))
            .map_err(batch_error)?;
        self.refill(py)
    }

    /// The observation dict (see the class): arrays with a leading axis of N worlds, refilled
    /// in place by every ``step`` and ``reset``.
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.observation.bind(py).clone()
    }

    /// The error that stopped each world (its message), or ``None``, in order.
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let errors = (0..self.inner.len()).map(|i| self.inner.error(i).map(|e| e.to_string()));
        PyList::new(py, errors)
    }

    /// The whole state of world ``i`` now (a ``SimState``: ``Simulation.set_state`` continues
    /// it bit for bit in a simulation of the same robot and settings).
    fn state(&self, i: usize) -> PyResult<SimState> {
        self.check_world(i)?;
        Ok(SimState {
            inner: self.inner.simulation(i).state(),
        })
    }

    /// The joint limits (rad) of each world's robot: ``(lower, upper)``, each (N, 18).
    #[getter]
    fn joint_limits<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>) {
        let n = self.inner.len();
        let lower = PyArray2::<f64>::zeros(py, [n, NUM_JOINTS], false);
        let upper = PyArray2::<f64>::zeros(py, [n, NUM_JOINTS], false);
        {
            let mut lo = lower.readwrite();
            let mut up = upper.readwrite();
            let (lo, up) = (
                lo.as_slice_mut().expect("new array"),
                up.as_slice_mut().expect("new array"),
            );
            for i in 0..n {
                let (l, u) = self.inner.joint_limits(i);
                lo[NUM_JOINTS * i..NUM_JOINTS * (i + 1)].copy_from_slice(l.as_slice());
                up[NUM_JOINTS * i..NUM_JOINTS * (i + 1)].copy_from_slice(u.as_slice());
            }
        }
        (lower, upper)
    }

    /// Each joint's stall torque (N.m) in each world, (N, 18): its URDF effort limit times
    /// the world's ``stall_torque_scale``.
    #[getter]
    fn stall_torques<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = (0..self.inner.len())
            .map(|i| {
                self.inner
                    .simulation(i)
                    .servos()
                    .iter()
                    .map(|s| s.stall_torque)
                    .collect()
            })
            .collect();
        Ok(PyArray2::from_vec2(py, &rows)?)
    }

    /// Each world's simulation time step (s), (N,).
    #[getter]
    fn time_steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let steps: Vec<f64> = (0..self.inner.len())
            .map(|i| self.inner.simulation(i).config().time_step)
            .collect();
        PyArray1::from_vec(py, steps)
    }

    /// How actions are read: ``"offsets"`` or ``"absolute"``.
    #[getter]
    fn action(&self) -> &'static str {
        self.inner.mode().name()
    }

    /// Simulation steps per ``step``.
    #[getter]
    fn substeps(&self) -> usize {
        self.inner.substeps()
    }

    /// Number of worlds.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Batch(worlds={}, action={:?}, substeps={})",
            self.inner.len(),
            self.inner.mode().name(),
            self.inner.substeps()
        )
    }
}

impl Batch {
    /// `IndexError` unless world `i` exists.
    fn check_world(&self, i: usize) -> PyResult<()> {
        if i < self.inner.len() {
            Ok(())
        } else {
            Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "world {i} of {} worlds",
                self.inner.len()
            )))
        }
    }
}
