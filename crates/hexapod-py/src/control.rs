//! Python in the control loop: a callable as the walk's controller (`rollout(controller=)`),
//! and open-loop sequences run natively (`rollout_sequence`).

use hexapod_kin::{JointVector, NUM_JOINTS, NUM_LEGS};
use hexapod_sim::control::{
    Command, ControlInput, Controller, GaitController, Sequence, run_sequence,
};
use hexapod_sim::{Sensors, SimError, Simulation as SimSimulation};
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::Robot;
use crate::convert::{Input, dict, sim_error, value_error, wrong_type};
use crate::sim::{
    Columns, MAX_STEPS, NS, Options, SENSOR_FIELDS, SIM_KEYWORDS, joint_vector, robot_or_default,
    sensor_values, sim_config,
};
use crate::state::SimState;

/// The dict a Python controller gets, made once and refilled in place at every call: its
/// arrays are the same objects from call to call.
pub(crate) struct ControlDict {
    dict: Py<PyDict>,
    /// The call's arguments, `(dict,)`, made once too: no Python container is allocated per
    /// call (which would run the garbage collector now and then).
    args: Py<PyTuple>,
    /// The float64 arrays of [`SENSOR_FIELDS`] (the scalar `time` excepted: `None`).
    sensors: Vec<Option<Py<PyArray1<f64>>>>,
    contact: Py<PyArray1<bool>>,
    gait_targets: Py<PyArray1<f64>>,
    gait_feedforward: Py<PyArray1<f64>>,
    stance: Py<PyArray1<bool>>,
}

impl ControlDict {
    fn new(py: Python<'_>) -> PyResult<Self> {
        let dict = PyDict::new(py);
        let mut sensors = Vec::with_capacity(NS);
        let zeros = |n: usize| PyArray1::<f64>::zeros(py, n, false);
        let falses = |n: usize| PyArray1::<bool>::from_vec(py, vec![false; n]);
        let contact = falses(NUM_LEGS);
        for (name, tail) in SENSOR_FIELDS {
            if tail.is_empty() {
                dict.set_item(name, 0.0)?;
                sensors.push(None);
                continue;
            }
            // Flat buffers viewed in the field's shape.
            let flat = zeros(tail.iter().product());
            let shaped = flat.reshape(tail.to_vec())?;
            dict.set_item(name, &shaped)?;
            sensors.push(Some(flat.unbind()));
            if name == "contact_point" {
                dict.set_item("contact", &contact)?;
            }
        }
        let gait_targets = zeros(NUM_JOINTS);
        let gait_feedforward = zeros(NUM_JOINTS);
        let stance = falses(NUM_LEGS);
        dict.set_item("gait_targets", &gait_targets)?;
        dict.set_item("gait_feedforward", &gait_feedforward)?;
        dict.set_item("stance", &stance)?;
        Ok(Self {
            args: PyTuple::new(py, [&dict])?.unbind(),
            dict: dict.unbind(),
            sensors,
            contact: contact.unbind(),
            gait_targets: gait_targets.unbind(),
            gait_feedforward: gait_feedforward.unbind(),
            stance: stance.unbind(),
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
        let dict = self.dict.bind(py);
        let write = |array: &Py<PyArray1<f64>>, values: &[f64]| -> PyResult<()> {
            copy_into(array.bind(py), values)
        };
        let mut result = Ok(());
        sensor_values(input.sensors, |field, values| {
            if result.is_ok()
                && let Some(array) = &self.sensors[field]
            {
                result = write(array, values);
            }
        });
        result?;
        dict.set_item(pyo3::intern!(py, "time"), input.time)?;
        copy_into(self.contact.bind(py), &input.sensors.contacts())?;
        write(&self.gait_targets, targets.as_slice())?;
        write(&self.gait_feedforward, feedforward.as_slice())?;
        let stance = input
            .gait
            .phases
            .map(|p| p == hexapod_kin::LegPhase::Stance);
        copy_into(self.stance.bind(py), &stance)?;
        dict.set_item(pyo3::intern!(py, "cycle_phase"), input.gait.cycle_phase)?;
        Ok(self.args.bind(py).clone())
    }
}

/// Copies `values` into `array`, one of the arrays a controller was given, after checking that
/// it is still what it was made as (the callable may have changed its dtype or shape).
fn copy_into<T: numpy::Element + Copy>(
    array: &Bound<'_, PyArray1<T>>,
    values: &[T],
) -> PyResult<()> {
    let py = array.py();
    let intact = array.dtype().is_equiv_to(&numpy::dtype::<T>(py))
        && array.is_contiguous()
        && PyUntypedArrayMethods::len(array) == values.len();
    if !intact {
        return Err(value_error(
            "the controller changed an array it was given (its dtype or shape): copy the \
             arrays you change or keep",
        ));
    }
    // Safety: the array is C-contiguous with `values.len()` elements of `T` (checked just
    // now), the GIL is held, and no other reference into its data lives across this copy.
    unsafe { array.as_slice_mut() }?.copy_from_slice(values);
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

    /// The command of the callable's answer: an (18,) array of targets, or a dict of
    /// `targets` (and `feedforward`) or of `torques`.
    fn command(answer: &Bound<'_, PyAny>) -> PyResult<Command> {
        // The common answer, a float64 vector of 18, read without numpy's borrow tracking.
        if let Ok(array) = answer.cast::<PyArray1<f64>>()
            && PyUntypedArrayMethods::len(array) == NUM_JOINTS
            && array.is_contiguous()
        {
            // Safety: the GIL is held, and the data is copied out before anything else runs.
            let values = unsafe { array.as_slice() }?;
            return Ok(Command::Targets {
                targets: JointVector::from_column_slice(values),
                feedforward: None,
            });
        }
        let Ok(fields) = answer.cast::<PyDict>() else {
            return Ok(Command::Targets {
                targets: joint_vector(answer, "the controller's targets")?,
                feedforward: None,
            });
        };
        for key in fields.keys() {
            let key = key.to_string();
            if !["targets", "feedforward", "torques"].contains(&key.as_str()) {
                return Err(value_error(format!(
                    "the controller's dict has the unknown key '{key}': allowed are targets, \
                     feedforward (with targets) or torques"
                )));
            }
        }
        let get = |key: &str| fields.get_item(key);
        match (get("targets")?, get("feedforward")?, get("torques")?) {
            (Some(targets), feedforward, None) => Ok(Command::Targets {
                targets: joint_vector(&targets, "the controller's targets")?,
                feedforward: feedforward
                    .map(|f| joint_vector(&f, "the controller's feedforward"))
                    .transpose()?,
            }),
            (None, None, Some(torques)) => Ok(Command::Torques(joint_vector(
                &torques,
                "the controller's torques",
            )?)),
            _ => Err(value_error(
                "the controller must return (18,) targets, or a dict of targets (and \
                 feedforward), or of torques",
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
            Self::command(&answer)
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
    let mut columns = Columns::new(batch * steps, false);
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
