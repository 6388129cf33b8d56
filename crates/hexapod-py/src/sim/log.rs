//! `read_log`: the MCAP log of `walk`, read by [`hexapod_sim::log::reader`], as numpy arrays in
//! the layout of `rollout`'s, with its metadata records and its URDF; and `LogWriter`, the same
//! log written from a simulation stepped in Python.

use std::path::PathBuf;
use std::sync::Mutex;

use hexapod_kin::{JointVector, NUM_LEGS, Robot as KinRobot};
use hexapod_sim::log::reader::{FIELDS, LogContents, LogSeries, METADATA};
use hexapod_sim::log::{BackgroundLog, LogRates, WalkLog};
use hexapod_sim::walk::WalkSample;
use nalgebra::Vector3;
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::common::arrays::{array, joint_vector, vector3};
use crate::common::convert::{Input, six_vectors, value_error};
use crate::distribution::stance_row;
use crate::kinematics::Robot;
use crate::kinematics::robot_or_default;
use crate::sim::simulation::Simulation;

/// The result dict of `read_log`.
fn into_dict<'py>(
    py: Python<'py>,
    log: LogContents,
    series: LogSeries,
) -> PyResult<Bound<'py, PyDict>> {
    let rows = Some(series.time.len());
    let out = PyDict::new(py);
    out.set_item("time", array(py, rows, &[], series.time)?)?;
    for ((name, _, shape, is_bool), column) in FIELDS.iter().zip(series.columns) {
        let value = if *is_bool {
            let flags = column.iter().map(|&x| x != 0.0).collect();
            array(py, rows, shape, flags)?
        } else {
            array(py, rows, shape, column)?
        };
        out.set_item(*name, value)?;
    }
    let loads = py.import("json")?.getattr("loads")?;
    for name in METADATA {
        let value = match log.metadata.get(name) {
            Some(text) => loads.call1((text,)).map_err(|e| {
                value_error(format!(
                    "the metadata record '{name}' is not JSON: {}",
                    e.value(py)
                ))
            })?,
            None => py.None().into_bound(py),
        };
        out.set_item(name, value)?;
    }
    out.set_item("urdf", log.urdf.into_bound_py_any(py)?)?;
    out.set_item("complete", log.complete)?;
    Ok(out)
}

/// Reads the MCAP log that ``walk`` writes (``walk.mcap``, or the ``walk.mcap.partial`` a
/// killed run leaves) with the Rust ``mcap`` crate, without the GIL. The file is read from
/// its start, not through its summary section, so a ``.partial`` file gives what its
/// complete chunks hold.
///
/// ``path``: ``str`` or ``os.PathLike``. Returns a dict of arrays with one row per logged
/// step (N, at the log's ``output.log_rate``; float64 arrays holding the log's float32 values
/// exactly, in the layout of ``rollout``'s keys):
///
/// * ``time`` (N,): the log time of the ``/joint_states`` messages (s from the start of the
///   walk, the end of each step); ``q``, ``dq``, ``torque``, ``target``, ``feedforward``
///   (N, 18) from ``/joint_states`` (rad, rad/s, N.m, rad, N.m); ``newton_euler_torque``
///   (N, 18) from ``/newton_euler`` (N.m; NaN rows at steps without the check).
/// * ``normal_force``, ``friction_force`` (N, 6, 3) (N, world frame) and ``contact`` (N, 6)
///   bool from ``/foot_forces``; ``predicted_force`` (N, 6, 3) from ``/distributor`` (N;
///   NaN rows where it is not ``available``).
/// * ``base_position`` (N, 3) (m) and ``base_orientation`` (N, 4) (quaternion x, y, z, w)
///   from ``/base``; ``base_linear_velocity``, ``base_angular_velocity`` (N, 3) (m/s, rad/s,
///   world frame) from ``/base_twist``.
/// * ``cycle_phase`` (N,), ``stance`` (N, 6) bool and ``planned_position`` (N, 3) (m) from
///   ``/gait``.
/// * ``config``, ``robot``, ``summary``: the metadata records, parsed from their JSON
///   (``None`` when missing: a ``.partial`` file has no ``summary``); ``urdf``: the URDF
///   attachment (``str``, ``None`` when missing); ``complete``: whether the file ends as a
///   finished log does (``False`` for one cut off).
///
/// A row is a step at which every topic logged at every step has its message (in a cut-off
/// file, the last steps may lack some). Raises ``ValueError`` with a message naming the file
/// when it cannot be opened or read, is not an MCAP file, has no ``/joint_states`` topic, or
/// holds a record or message that does not parse (a chunk whose CRC does not match, a
/// message that does not decode or lacks a field).
#[pyfunction]
pub(crate) fn read_log(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let (log, series) = py
        .detach(|| {
            let log = hexapod_sim::log::reader::read_log(&path)?;
            let series = log.series();
            Ok::<_, String>((log, series))
        })
        .map_err(value_error)?;
    into_dict(py, log, series)
}

/// Writes the MCAP log ``walk`` writes (the same topics, schemas, layout and reader) from a
/// simulation stepped in Python, so that a controller of one's own gives a log that opens in
/// Foxglove and Rerun as ``walk``'s does::
///
///     with hexapod.LogWriter("mine.mcap") as log:
///         sim = hexapod.Simulation()
///         log.record(sim)                      # the start: /tf and /scene at its time
///         for _ in range(2000):
///             sim.step(targets)
///             log.record(sim, targets=targets)  # after each step
///
/// ``path``: ``str`` or ``os.PathLike``, written as ``<path>.partial`` and renamed when the
/// writer is closed (by ``close``, the ``with`` block, or when it is garbage-collected), so
/// that an existing file is never half-overwritten. ``robot``: the robot simulated (the
/// built-in PhantomX by default; its URDF goes into the log). ``time_step`` (s): the
/// simulation's. ``log_rate`` and ``scene_rate`` (Hz): how often the numeric topics and
/// ``/tf`` with ``/scene`` are recorded (``walk --log-rate``, and ``scene_rate`` in the
/// ``[output]`` table of its config), counted in the simulation's steps.
/// ``config``: a dict of JSON values kept as the log's ``config`` metadata record, with
/// ``output`` (the rates) and ``sim`` (``time_step``) added (replacing any of its own).
///
/// Raises ``ValueError`` for rates or a time step that are not positive, a path that cannot
/// be written (naming the OS error), or a ``config`` holding NaN or infinity; ``TypeError``
/// for a ``config`` that is not JSON.
#[pyclass(module = "hexapod", name = "LogWriter")]
pub(crate) struct LogWriter {
    /// The log, `None` once closed (in a mutex: a Python object may move between threads).
    log: Mutex<Option<BackgroundLog>>,
    robot: KinRobot,
    time_step: f64,
    /// The simulation's step count at the first record (the log's start) and at the last
    /// (`None` before the first).
    first_step: u64,
    last_step: Option<u64>,
}

impl LogWriter {
    /// The simulation's steps the log covers so far.
    fn steps(&self) -> u64 {
        self.last_step.map_or(0, |last| last - self.first_step)
    }

    /// Hands `write` the open log; its answer (false: the log's thread stopped).
    fn with_log(&mut self, write: impl FnOnce(&mut BackgroundLog) -> bool) -> PyResult<bool> {
        let log = self.log.get_mut().unwrap_or_else(|e| e.into_inner());
        log.as_mut()
            .map(write)
            .ok_or_else(|| value_error("the log writer is closed"))
    }

    /// Ends the log with `summary` as its `summary` record; the error that stopped its
    /// thread, if one did.
    fn finish(&mut self, summary: serde_json::Value) -> PyResult<Option<PathBuf>> {
        let log = self.log.get_mut().unwrap_or_else(|e| e.into_inner());
        match log.take() {
            Some(log) => log.finish(&summary).map(Some).map_err(value_error),
            None => Ok(None),
        }
    }

    /// Fails with the log thread's error after a write it refused.
    fn written(&mut self, ok: bool) -> PyResult<()> {
        if ok {
            return Ok(());
        }
        let steps = self.steps();
        self.finish(serde_json::json!({"steps": steps, "error": "the log stopped"}))?;
        Err(value_error("the log stopped writing"))
    }
}

/// A dict of JSON values as JSON (through Python's `json`: `TypeError` for what it cannot
/// serialize, `ValueError` for NaN and infinity).
fn json_value(py: Python<'_>, dict: &Bound<'_, PyDict>) -> PyResult<serde_json::Value> {
    let dumps = py.import("json")?.getattr("dumps")?;
    let options = PyDict::new(py);
    options.set_item("allow_nan", false)?;
    let text: String = dumps.call((dict,), Some(&options))?.extract()?;
    serde_json::from_str(&text).map_err(value_error)
}

/// Six 3-vectors from a (6, 3) argument.
fn six(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[Vector3<f64>; NUM_LEGS]> {
    let (input, _) = Input::with_shape(obj, name, &[&[Some(NUM_LEGS), Some(3)]])?;
    Ok(six_vectors(input.data()?))
}

#[pymethods]
impl LogWriter {
    #[new]
    #[pyo3(signature = (path, robot = None, *, time_step = 0.001, log_rate = 250.0, scene_rate = 50.0, config = None))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        robot: Option<PyRef<'_, Robot>>,
        time_step: f64,
        log_rate: f64,
        scene_rate: f64,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        if !(time_step.is_finite() && time_step > 0.0) {
            return Err(value_error(format!(
                "time_step must be a positive number of seconds, not {time_step}"
            )));
        }
        let rates = LogRates::from_hz(time_step, log_rate, scene_rate).map_err(value_error)?;
        let mut metadata = match config {
            Some(config) => json_value(py, config)?,
            None => serde_json::json!({}),
        };
        metadata["output"] = serde_json::json!({"log_rate": log_rate, "scene_rate": scene_rate});
        metadata["sim"] = serde_json::json!({"time_step": time_step});
        let robot = robot_or_default(robot);
        let log = py
            .detach(|| WalkLog::create(&path, &robot, &metadata, rates))
            .map_err(value_error)?;
        Ok(Self {
            log: Mutex::new(Some(BackgroundLog::spawn(log))),
            robot,
            time_step,
            first_step: 0,
            last_step: None,
        })
    }

    /// Records the simulation's state after a step: the topics due at its step by the rates
    /// (counted in the simulation's steps from the first record, so that recording only
    /// some steps keeps the rates). The first call records the state the log starts from
    /// (``/tf`` and ``/scene`` at the simulation's time).
    ///
    /// What the simulation does not know is given, or takes a default: ``targets`` (18,) rad,
    /// the servos' targets (default: the joint angles); ``feedforward`` (18,) N.m (default
    /// zeros); ``stance`` (6,) bool, the legs the controller has down (default: the feet in
    /// contact); ``cycle_phase`` (default 0); ``planned_position`` (3,) m (default: the base's
    /// position); ``predicted_forces`` (6, 3) N, a force distributor's (default: none, so
    /// ``/distributor`` is not ``available``).
    ///
    /// Raises ``ValueError`` for a simulation of another robot or time step than the
    /// writer's, one that has not stepped since the last record (or was set back), wrong
    /// shapes or values, or a closed writer.
    #[pyo3(signature = (sim, targets = None, feedforward = None, *, stance = None, cycle_phase = 0.0, planned_position = None, predicted_forces = None))]
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        sim: PyRef<'_, Simulation>,
        targets: Option<&Bound<'_, PyAny>>,
        feedforward: Option<&Bound<'_, PyAny>>,
        stance: Option<&Bound<'_, PyAny>>,
        cycle_phase: f64,
        planned_position: Option<&Bound<'_, PyAny>>,
        predicted_forces: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        // A closed writer says so before anything else is checked.
        self.with_log(|_| true)?;
        let inner = &sim.inner;
        if inner.robot().name() != self.robot.name() || inner.config().time_step != self.time_step {
            return Err(value_error(format!(
                "the writer logs {} at a time step of {} s; this simulation is of {} at {} s",
                self.robot.name(),
                self.time_step,
                inner.robot().name(),
                inner.config().time_step
            )));
        }
        let sensors = *inner.sensors();
        let contacts = sensors.feet.map(|f| f.in_contact);
        let stance = match stance {
            Some(s) => {
                let (input, _) = Input::with_shape(s, "stance", &[&[Some(NUM_LEGS)]])?;
                stance_row(input.data()?).map_err(value_error)?
            }
            None => contacts,
        };
        let planned_position = planned_position
            .map(|p| vector3(p, "planned_position"))
            .transpose()?
            .unwrap_or(sensors.base_position);
        let sample = WalkSample {
            sensors,
            target: targets
                .map(|t| joint_vector(t, "targets"))
                .transpose()?
                .unwrap_or(sensors.q),
            feedforward: feedforward
                .map(|f| joint_vector(f, "feedforward"))
                .transpose()?
                .unwrap_or_else(JointVector::zeros),
            external_force: inner.external_force(),
            stance,
            cycle_phase,
            planned_position,
            predicted_forces: predicted_forces
                .map(|p| six(p, "predicted_forces"))
                .transpose()?,
            newton_euler_torque: None,
        };
        let step = inner.steps();
        let ok = match self.last_step {
            None => {
                self.first_step = step;
                self.with_log(|log| log.start(&sample.sensors))?
            }
            Some(last) if step <= last => {
                return Err(value_error(format!(
                    "the simulation is at step {step}, and step {last} was recorded: record \
                     after each step (a simulation set back needs a new writer)"
                )));
            }
            Some(_) => {
                // The log counts its steps from the first record's.
                let step = (step - self.first_step) as usize;
                self.with_log(|log| log.write_at(step, &sample))?
            }
        };
        self.last_step = Some(step);
        self.written(ok)
    }

    /// Finishes the log: waits for what is queued, writes ``summary`` (a dict of JSON values;
    /// by default the simulation steps the log covers) as its ``summary`` metadata record and
    /// renames the file into place. Returns its path (``pathlib.Path``); ``None`` if it was already closed.
    #[pyo3(signature = (summary = None))]
    fn close(
        &mut self,
        py: Python<'_>,
        summary: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Option<PathBuf>> {
        let summary = match summary {
            Some(summary) => json_value(py, summary)?,
            None => serde_json::json!({"steps": self.steps()}),
        };
        py.detach(|| self.finish(summary))
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// Closes the log (with an ``error`` in its summary when the block raised).
    fn __exit__(
        &mut self,
        py: Python<'_>,
        kind: Option<&Bound<'_, PyAny>>,
        value: Option<&Bound<'_, PyAny>>,
        _traceback: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let summary = match (kind, value) {
            (Some(_), Some(value)) => {
                serde_json::json!({"steps": self.steps(), "error": value.str()?.to_string()})
            }
            _ => serde_json::json!({"steps": self.steps()}),
        };
        py.detach(|| self.finish(summary))?;
        Ok(false)
    }
}

impl Drop for LogWriter {
    /// A writer dropped open still finishes its file, so that it is always a readable log.
    fn drop(&mut self) {
        let steps = self.steps();
        let _ = self.finish(serde_json::json!({"steps": steps}));
    }
}
