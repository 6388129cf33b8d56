//! Python in the control loop: a callable as the walk's controller (`rollout(controller=)`),
//! and open-loop sequences run natively (`rollout_sequence`).

use hexapod_kin::{JointVector, NUM_JOINTS, NUM_LEGS};
use hexapod_sim::control::{Command, ControlInput, Controller, GaitController};
use hexapod_sim::engine::{Sequence, run_sequence};
use hexapod_sim::{Sensors, SimError, Simulation as SimSimulation};
use numpy::npyffi::{NPY_ARRAY_ALIGNED, NPY_ARRAY_C_CONTIGUOUS, NPY_ARRAY_WRITEABLE};
use numpy::{PyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice, PyTuple};

use crate::common::arrays::joint_vector;
use crate::common::columns::{Columns, NS, SENSOR_FIELDS, sensor_values};
use crate::common::convert::{Input, dict, sim_err, sim_error, value_error, wrong_type};
use crate::common::options::{MAX_STEPS, Options, SIM_KEYWORDS, sim_config};
use crate::kinematics::Robot;
use crate::kinematics::robot_or_default;
use crate::sim::state::SimState;

/// The dict a Python controller gets, made once and refilled in place at every call: its
/// arrays are the same objects from call to call, views of two buffers (one float64, one
/// bool) that the dict never holds itself, so that one check and one copy per buffer refill
/// them all.
pub(crate) struct ControlDict {
    dict: Py<PyDict>,
    /// The call's arguments, `(dict,)`, made once too: no Python container is allocated per
    /// call (which would run the garbage collector now and then).
    args: Py<PyTuple>,
    /// The float64 fields: those of [`SENSOR_FIELDS`] (the scalar `time` excepted) at
    /// `offsets`, then `gait_targets` and `gait_feedforward`.
    floats: Py<PyArray1<f64>>,
    /// Where each field of [`SENSOR_FIELDS`] starts in `floats` (`time`: unused).
    offsets: [usize; NS],
    /// Where `gait_targets` starts in `floats` (`gait_feedforward` follows; the end).
    gait_at: usize,
    /// The bool fields: `contact` (6) then `stance` (6).
    bools: Py<PyArray1<bool>>,
    /// The addresses of numpy's float64 and bool descriptors: the dtypes of the buffers, and
    /// float64 that of the answers read directly (a dtype is checked by its address, numpy's
    /// built-in descriptors being one object each).
    float64: usize,
    bool: usize,
}

impl ControlDict {
    fn new(py: Python<'_>) -> PyResult<Self> {
        let dict = PyDict::new(py);
        let floats_len: usize = SENSOR_FIELDS
            .iter()
            .map(|(_, tail)| {
                if tail.is_empty() {
                    0
                } else {
                    tail.iter().product()
                }
            })
            .sum::<usize>()
            + 2 * NUM_JOINTS;
        let floats = PyArray1::<f64>::zeros(py, floats_len, false);
        let bools = PyArray1::<bool>::from_vec(py, vec![false; 2 * NUM_LEGS]);
        // A view of `buffer[start..start + product(shape)]` in `shape`, under `name`.
        let view = |name: &str, buffer: &Bound<'_, PyAny>, start: usize, shape: &[usize]| {
            let end = start + shape.iter().product::<usize>();
            let slice = PySlice::new(py, start as isize, end as isize, 1);
            let part = buffer
                .get_item(slice)?
                .call_method1("reshape", (shape.to_vec(),))?;
            dict.set_item(name, part)
        };
        let mut offsets = [0; NS];
        let mut at = 0;
        for (field, (name, tail)) in SENSOR_FIELDS.iter().enumerate() {
            if tail.is_empty() {
                dict.set_item(name, 0.0)?;
                continue;
            }
            offsets[field] = at;
            view(name, floats.as_any(), at, tail)?;
            at += tail.iter().product::<usize>();
            if *name == "contact_point" {
                view("contact", bools.as_any(), 0, &[NUM_LEGS])?;
            }
        }
        view("gait_targets", floats.as_any(), at, &[NUM_JOINTS])?;
        view(
            "gait_feedforward",
            floats.as_any(),
            at + NUM_JOINTS,
            &[NUM_JOINTS],
        )?;
        view("stance", bools.as_any(), NUM_LEGS, &[NUM_LEGS])?;
        Ok(Self {
            args: PyTuple::new(py, [&dict])?.unbind(),
            dict: dict.unbind(),
            floats: floats.unbind(),
            offsets,
            gait_at: at,
            bools: bools.unbind(),
            float64: numpy::dtype::<f64>(py).as_ptr() as usize,
            bool: numpy::dtype::<bool>(py).as_ptr() as usize,
        })
    }

    /// Fills the dict for `input` with the reference command `targets`, `feedforward`, and
    /// gives the call's arguments.
    fn fill<'py>(
        &self,
        py: Python<'py>,
        input: &ControlInput<'_>,
        targets: &JointVector,
        feedforward: &JointVector,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let floats_len = self.gait_at + 2 * NUM_JOINTS;
        fill_buffer(self.floats.bind(py), floats_len, self.float64, |floats| {
            sensor_values(input.sensors, |field, values| {
                if !SENSOR_FIELDS[field].1.is_empty() {
                    let at = self.offsets[field];
                    floats[at..at + values.len()].copy_from_slice(values);
                }
            });
            let (gait_targets, gait_feedforward) = floats[self.gait_at..].split_at_mut(NUM_JOINTS);
            gait_targets.copy_from_slice(targets.as_slice());
            gait_feedforward.copy_from_slice(feedforward.as_slice());
        })?;
        fill_buffer(self.bools.bind(py), 2 * NUM_LEGS, self.bool, |bools| {
            let (contact, stance) = bools.split_at_mut(NUM_LEGS);
            contact.copy_from_slice(&input.sensors.contacts());
            for (stance, phase) in stance.iter_mut().zip(&input.gait.phases) {
                *stance = *phase == hexapod_kin::LegPhase::Stance;
            }
        })?;
        let dict = self.dict.bind(py);
        dict.set_item(pyo3::intern!(py, "time"), input.time)?;
        dict.set_item(pyo3::intern!(py, "cycle_phase"), input.gait.cycle_phase)?;
        Ok(self.args.bind(py).clone())
    }

    /// The joint vector `answer` if it is a C-contiguous, aligned float64 array of 18, read
    /// directly (no borrow tracking, no conversion); `None` for anything else.
    fn direct_vector(&self, answer: &Bound<'_, PyAny>) -> Option<JointVector> {
        let array = answer.cast::<PyUntypedArray>().ok()?;
        let readable = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED;
        // Safety: `array` is a numpy array (checked by the cast) and the GIL is held; its
        // fields are read as numpy's C API defines them.
        let raw = unsafe { &(*array.as_array_ptr()).fields };
        let direct = raw.descr as usize == self.float64
            && raw.nd == 1
            // Safety: a 1-d array has one dimension.
            && unsafe { *raw.dimensions } == NUM_JOINTS as isize
            && raw.flags & readable == readable;
        // Safety: an aligned, C-contiguous float64 array of 18 elements (checked just now),
        // copied out before anything else runs.
        direct.then(|| {
            let values = unsafe { std::slice::from_raw_parts(raw.data as *const f64, NUM_JOINTS) };
            JointVector::from_column_slice(values)
        })
    }
}

/// Calls `write` with the data of `buffer`, one of [`ControlDict`]'s buffers, as a slice of
/// its `len` elements, after checking that it is still what it was made as, of the dtype
/// whose descriptor is at `descr` (a callable can reach it through a view's `base` and change
/// its dtype, shape or flags).
fn fill_buffer<T: numpy::Element>(
    buffer: &Bound<'_, PyArray1<T>>,
    len: usize,
    descr: usize,
    write: impl FnOnce(&mut [T]),
) -> PyResult<()> {
    let writable = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED | NPY_ARRAY_WRITEABLE;
    // Safety: `buffer` is a numpy array and the GIL is held; its fields are read as numpy's C
    // API defines them.
    let raw = unsafe { &(*buffer.as_array_ptr()).fields };
    let intact = raw.descr as usize == descr
        && raw.nd == 1
        // Safety: a 1-d array has one dimension.
        && unsafe { *raw.dimensions } == len as isize
        && raw.flags & writable == writable;
    if !intact {
        return Err(value_error(
            "the controller changed an array it was given (its dtype, shape or flags): copy \
             the arrays you change or keep",
        ));
    }
    // Safety: an aligned, C-contiguous, writeable array of `len` elements of `T` (checked just
    // now); the GIL is held and no Python code runs while `write` has the slice.
    write(unsafe { std::slice::from_raw_parts_mut(raw.data.cast::<T>(), len) });
    Ok(())
}

/// A Python callable as the walk's [`Controller`], called every `every` steps (the last
/// command held between calls), with the GIL taken for the call only.
pub(crate) struct PyController {
    callable: Py<PyAny>,
    /// The dict the callable gets, made at the first call.
    dict: Option<ControlDict>,
    /// The walk's own controller: its command is the callable's reference.
    default: GaitController,
    every: usize,
    step: usize,
    last: Option<Command>,
    /// The exception the callable raised, to re-raise as it is.
    error: Option<PyErr>,
}

impl PyController {
    /// `callable` called every `every` steps, with `default`'s command as its reference.
    pub(crate) fn new(callable: Py<PyAny>, default: GaitController, every: usize) -> Self {
        Self {
            callable,
            dict: None,
            default,
            every,
            step: 0,
            last: None,
            error: None,
        }
    }

    /// The exception the callable raised, if it did (once).
    pub(crate) fn take_error(&mut self) -> Option<PyErr> {
        self.error.take()
    }

    /// The command of the callable's answer: an (18,) array of targets, a dict of `targets`
    /// (and `feedforward`) or of `torques`, or `None` for the `reference` command (the walk's
    /// own).
    fn command(
        dict: &ControlDict,
        answer: &Bound<'_, PyAny>,
        reference: Command,
    ) -> PyResult<Command> {
        if answer.is_none() {
            return Ok(reference);
        }
        let vector = |value: &Bound<'_, PyAny>, name: &str| match dict.direct_vector(value) {
            Some(vector) => Ok(vector),
            None => joint_vector(value, name),
        };
        let Ok(fields) = answer.cast::<PyDict>() else {
            return Ok(Command::Targets {
                targets: vector(answer, "the controller's targets")?,
                feedforward: None,
            });
        };
        let py = answer.py();
        let targets = fields.get_item(pyo3::intern!(py, "targets"))?;
        let feedforward = fields.get_item(pyo3::intern!(py, "feedforward"))?;
        let torques = fields.get_item(pyo3::intern!(py, "torques"))?;
        let known = [&targets, &feedforward, &torques]
            .iter()
            .filter(|value| value.is_some())
            .count();
        if fields.len() != known {
            let allowed = ["targets", "feedforward", "torques"];
            let unknown = fields
                .keys()
                .iter()
                .map(|key| key.to_string())
                .find(|key| !allowed.contains(&key.as_str()))
                .unwrap_or_default();
            return Err(value_error(format!(
                "the controller's dict has the unknown key '{unknown}': allowed are targets, \
                 feedforward (with targets) or torques"
            )));
        }
        match (targets, feedforward, torques) {
            (Some(targets), feedforward, None) => Ok(Command::Targets {
                targets: vector(&targets, "the controller's targets")?,
                feedforward: feedforward
                    .map(|f| vector(&f, "the controller's feedforward"))
                    .transpose()?,
            }),
            (None, None, Some(torques)) => Ok(Command::Torques(vector(
                &torques,
                "the controller's torques",
            )?)),
            _ => Err(value_error(
                "the controller must return (18,) targets, a dict of targets (and \
                 feedforward) or of torques, or None (the walk's own command)",
            )),
        }
    }
}

impl Controller for PyController {
    fn control(&mut self, input: &ControlInput<'_>) -> Result<Command, SimError> {
        let step = self.step;
        self.step += 1;
        if let Some(last) = self.last.filter(|_| !step.is_multiple_of(self.every)) {
            return Ok(last);
        }
        let reference = self.default.control(input)?;
        let (targets, feedforward) = match reference {
            Command::Targets {
                targets,
                feedforward,
            } => (targets, feedforward.unwrap_or_else(JointVector::zeros)),
            Command::Torques(torques) => (input.gait.q, torques),
        };
        let answer = Python::attach(|py| -> PyResult<Command> {
            if self.dict.is_none() {
                self.dict = Some(ControlDict::new(py)?);
            }
            let dict = self.dict.as_ref().expect("made above");
            let args = dict.fill(py, input, &targets, &feedforward)?;
            let answer = self.callable.bind(py).call1(args)?;
            Self::command(dict, &answer, reference)
        });
        match answer {
            Ok(command) => {
                self.last = Some(command);
                Ok(command)
            }
            Err(error) => {
                let message = Python::attach(|py| error.value(py).to_string());
                self.error = Some(error);
                Err(SimError::Controller(message))
            }
        }
    }
}

/// Joint vectors of a sequence argument: (N, 18) or (B, N, 18), as B rows of N steps (B = 1
/// and `batched` false for the first).
fn sequence_rows(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<Vec<JointVector>>, bool)> {
    let (input, k) = Input::with_shape(
        obj,
        name,
        &[&[None, Some(NUM_JOINTS)], &[None, None, Some(NUM_JOINTS)]],
    )?;
    let shape = input.shape().to_vec();
    let (batch, steps) = if k == 0 {
        (1, shape[0])
    } else {
        (shape[0], shape[1])
    };
    let data = input.data()?;
    let rows = (0..batch)
        .map(|b| {
            (0..steps)
                .map(|n| {
                    let at = (b * steps + n) * NUM_JOINTS;
                    JointVector::from_column_slice(&data[at..at + NUM_JOINTS])
                })
                .collect()
        })
        .collect();
    Ok((rows, k == 1))
}

/// Runs open-loop sequences natively, without the GIL and without a call back per step, as
/// ``mujoco.rollout`` does: each step of a new world of ``robot`` (default: the built-in
/// PhantomX) with the keywords of ``Simulation`` takes the next row of ``targets`` (N, 18)
/// (rad; with ``feedforward`` (N, 18) torques N.m added to the duty, if given) or of
/// ``torques`` (N, 18) (N.m, the motors commanded as ``step_torques``), from
/// ``initial_state`` (a ``SimState``; default the world as built, standing). Batched: a
/// leading axis B on the sequences ((B, N, 18)) and/or a list of B states runs B rollouts on
/// the available cores (one sequence from many states, many from one, or one each).
///
/// Returns the sensors after each step as the dict of ``Simulation.sensors()`` with a rows
/// axis N (and the batch axis B first when batched). Equals stepping the same commands one by
/// one from the same state. Raises ``ValueError`` for wrong shapes, sequences and states of
/// different batch sizes, both or neither of ``targets`` and ``torques``, and for a step that
/// fails (a target outside its limits, a divergence: ``"sequence b, step k: ..."``).
#[pyfunction]
#[pyo3(signature = (robot = None, *, targets = None, feedforward = None, torques = None, initial_state = None, **config))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout_sequence<'py>(
    py: Python<'py>,
    robot: Option<PyRef<'py, Robot>>,
    targets: Option<&Bound<'py, PyAny>>,
    feedforward: Option<&Bound<'py, PyAny>>,
    torques: Option<&Bound<'py, PyAny>>,
    initial_state: Option<&Bound<'py, PyAny>>,
    config: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let options = Options::new(py, config, "")?;
    let sim_config = sim_config(&options)?;
    options.finish("rollout_sequence()", &[&SIM_KEYWORDS])?;
    let robot = robot_or_default(robot);
    let (rows, feedforward_rows, torques, mut batched) = match (targets, torques) {
        (Some(targets), None) => {
            let (rows, batched) = sequence_rows(targets, "targets")?;
            let feedforward = feedforward
                .map(|f| sequence_rows(f, "feedforward"))
                .transpose()?;
            if let Some((f, _)) = &feedforward
                && (f.len() != rows.len() || f.iter().zip(&rows).any(|(f, t)| f.len() != t.len()))
            {
                return Err(value_error(
                    "feedforward must have the shape of targets: one row per step",
                ));
            }
            (rows, feedforward.map(|(f, _)| f), false, batched)
        }
        (None, Some(torques)) => {
            if feedforward.is_some() {
                return Err(value_error(
                    "feedforward goes with targets, not with torques",
                ));
            }
            let (rows, batched) = sequence_rows(torques, "torques")?;
            (rows, None, true, batched)
        }
        _ => {
            return Err(value_error(
                "rollout_sequence() takes targets (and feedforward) or torques: one of the two",
            ));
        }
    };
    let states: Vec<Option<hexapod_sim::SimState>> = match initial_state {
        None => vec![None],
        Some(state) if state.is_none() => vec![None],
        Some(state) => match state.cast::<SimState>() {
            Ok(state) => vec![Some(state.get().inner.clone())],
            Err(_) => {
                batched = true;
                let mut states = Vec::new();
                for (i, item) in state.try_iter()?.enumerate() {
                    let item = item?;
                    let one = item.cast::<SimState>().map_err(|_| {
                        wrong_type(&format!("initial_state[{i}]"), "a SimState", &item)
                    })?;
                    states.push(Some(one.get().inner.clone()));
                }
                states
            }
        },
    };
    let batch = rows.len().max(states.len());
    if (rows.len() != 1 && rows.len() != batch) || (states.len() != 1 && states.len() != batch) {
        return Err(value_error(format!(
            "{} sequences and {} initial states: give one of either, or as many of both",
            rows.len(),
            states.len()
        )));
    }
    let Some(steps) = rows.first().map(Vec::len).filter(|_| batch > 0) else {
        return Err(value_error(
            "rollout_sequence() needs at least one sequence and one initial state",
        ));
    };
    if batch.saturating_mul(steps) > MAX_STEPS {
        return Err(value_error(format!(
            "{batch} sequences of {steps} steps are more than the {MAX_STEPS} one call may take"
        )));
    }
    let results: Vec<Result<Vec<Sensors>, (usize, SimError)>> = py.detach(|| {
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(batch);
        let next = std::sync::atomic::AtomicUsize::new(0);
        let slots = std::sync::Mutex::new(vec![None; batch]);
        std::thread::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(|| {
                    let mut sim = match SimSimulation::new(&robot, sim_config) {
                        Ok(sim) => Some(sim),
                        Err(error) => {
                            let mut slots = slots.lock().unwrap_or_else(|e| e.into_inner());
                            slots.fill(Some(Err((0, error))));
                            None
                        }
                    };
                    let Some(sim) = sim.as_mut() else { return };
                    let built = sim.state();
                    loop {
                        let b = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if b >= batch {
                            break;
                        }
                        let pick = |n: usize| if n == 1 { 0 } else { b };
                        let state = states[pick(states.len())].as_ref().unwrap_or(&built);
                        let sequence = if torques {
                            Sequence::Torques(&rows[pick(rows.len())])
                        } else {
                            Sequence::Targets {
                                targets: &rows[pick(rows.len())],
                                feedforward: feedforward_rows
                                    .as_ref()
                                    .map(|f| f[pick(f.len())].as_slice()),
                            }
                        };
                        let mut out = Vec::new();
                        let result = match run_sequence(sim, Some(state), &sequence, &mut out) {
                            Ok(()) => Ok(out),
                            Err(e) => Err((out.len(), e)),
                        };
                        slots.lock().unwrap_or_else(|e| e.into_inner())[b] = Some(result);
                    }
                });
            }
        });
        slots
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .into_iter()
            .map(|r| r.expect("every sequence was run"))
            .collect()
    });
    let mut columns = Columns::new(batch * steps, false).map_err(sim_err)?;
    for (b, result) in results.into_iter().enumerate() {
        let steps =
            result.map_err(|(k, e)| sim_error(&e, format!("sequence {b}, step {k}: {e}")))?;
        for sensors in &steps {
            columns.push_sensors(sensors);
        }
    }
    let items = columns.into_items(py, false)?;
    if !batched {
        return dict(py, &items);
    }
    let reshaped = items
        .into_iter()
        .map(|(name, array)| {
            let mut shape: Vec<usize> = vec![batch, steps];
            shape.extend(
                array
                    .getattr("shape")?
                    .extract::<Vec<usize>>()?
                    .into_iter()
                    .skip(1),
            );
            Ok((name, array.call_method1("reshape", (shape,))?))
        })
        .collect::<PyResult<Vec<_>>>()?;
    dict(py, &reshaped)
}
