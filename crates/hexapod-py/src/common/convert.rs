//! Conversions at the Python boundary: array-likes in, numpy arrays out, frame and leg
//! arguments, and errors.

use std::ffi::c_int;
use std::fmt::Display;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;

use hexapod_kin::{BodyPose, Frame, KinError, LegId, LegJoint, NUM_LEGS};
use nalgebra::{SMatrix, Vector3};
use numpy::ndarray::Array2;
use numpy::npyffi::npy_intp;
use numpy::{
    IntoPyArray, PY_ARRAY_API, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods,
    PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;

/// A `ValueError` with the given message.
pub(crate) fn value_error(message: impl Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// The package's exception classes under `hexapod.HexapodError`, defined at import
/// ([`register_errors`]). Each subclasses the built-in exception the same error raised before
/// it existed, so `except ValueError` goes on catching them.
const ERRORS_PY: &std::ffi::CStr = c"
class HexapodError(Exception):
    \"\"\"Base of every error the hexapod package raises for what it was asked to do.\"\"\"
    __module__ = 'hexapod'

class ConfigError(HexapodError, ValueError):
    \"\"\"A setting, a robot or a state that cannot be used: out of range, of an unknown name,
    or inconsistent.\"\"\"
    __module__ = 'hexapod'

class UnreachableError(HexapodError, ValueError):
    \"\"\"A foot target no leg posture reaches.\"\"\"
    __module__ = 'hexapod'

class JointLimitError(HexapodError, ValueError):
    \"\"\"A joint angle or target beyond the joint's URDF limits.\"\"\"
    __module__ = 'hexapod'

class DivergenceError(HexapodError, ValueError, RuntimeError):
    \"\"\"A simulation that blew up: a state that is not finite, or the robot leaving the
    scene.\"\"\"
    __module__ = 'hexapod'
";

/// The names of the classes of [`ERRORS_PY`], in [`ErrorKind`] order (the base first).
pub(crate) const ERROR_NAMES: [&str; 5] = [
    "HexapodError",
    "ConfigError",
    "UnreachableError",
    "JointLimitError",
    "DivergenceError",
];

/// The exception classes, once the module is imported.
static ERROR_CLASSES: PyOnceLock<Vec<Py<PyAny>>> = PyOnceLock::new();

/// Which of the package's exceptions an error is (its index in [`ERROR_NAMES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ErrorKind {
    /// `ConfigError`.
    Config = 1,
    /// `UnreachableError`.
    Unreachable = 2,
    /// `JointLimitError`.
    JointLimit = 3,
    /// `DivergenceError`.
    Divergence = 4,
}

/// Defines the exception classes and adds them to the module `m`.
pub(crate) fn register_errors(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let code = PyModule::from_code(py, ERRORS_PY, c"hexapod_errors.py", c"hexapod_errors")?;
    let mut classes = Vec::with_capacity(ERROR_NAMES.len());
    for name in ERROR_NAMES {
        let class = code.getattr(name)?;
        m.add(name, &class)?;
        classes.push(class.unbind());
    }
    let _ = ERROR_CLASSES.set(py, classes);
    Ok(())
}

/// An exception of `kind` with `message` (a `ValueError` if the classes are not defined).
pub(crate) fn hexapod_error(kind: ErrorKind, message: impl Display) -> PyErr {
    let message = message.to_string();
    Python::attach(|py| {
        let Some(class) = ERROR_CLASSES.get(py).map(|c| c[kind as usize].bind(py)) else {
            return PyValueError::new_err(message);
        };
        match class.call1((message,)) {
            Ok(instance) => PyErr::from_value(instance),
            Err(error) => error,
        }
    })
}

/// How often [`interruptible`] checks for a signal.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(50);

/// Runs `work` without the GIL on a thread of its own while this thread checks for signals
/// every 50 ms (Python runs its handlers only on the main thread, between bytecodes, so a
/// long native call would otherwise keep Ctrl-C waiting until it ends). On a signal whose
/// handler raises (Ctrl-C's `KeyboardInterrupt`), sets the flag `work` is given, which it
/// polls to stop early, waits for it, and raises that exception instead of its result.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let (result, signal) = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = std::sync::mpsc::channel::<()>();
            let cancel = &cancel;
            let worker = scope.spawn(move || {
                let result = work(cancel);
                let _ = done.send(());
                result
            });
            let mut signal = None;
            while let Err(RecvTimeoutError::Timeout) = finished.recv_timeout(SIGNAL_POLL) {
                if signal.is_none()
                    && let Err(error) = Python::attach(|py| py.check_signals())
                {
                    cancel.store(true, Ordering::Relaxed);
                    signal = Some(error);
                }
            }
            (worker.join(), signal)
        })
    });
    match (result, signal) {
        (_, Some(error)) => Err(error),
        (Ok(result), None) => Ok(result),
        (Err(panic), None) => std::panic::resume_unwind(panic),
    }
}

/// An error of the Rust crates as the Python exception that says what it is.
pub(crate) trait ToPyErr {
    /// The exception, with exactly the Rust message.
    fn to_py_err(self) -> PyErr;
}

impl ToPyErr for KinError {
    /// `UnreachableError` and `JointLimitError` for those (also in a batch, naming the row);
    /// the others `ValueError`.
    fn to_py_err(self) -> PyErr {
        let mut cause = &self;
        while let KinError::InBatch { source, .. } = cause {
            cause = source;
        }
        match cause {
            KinError::Unreachable { .. } => hexapod_error(ErrorKind::Unreachable, self),
            KinError::JointLimit { .. } => hexapod_error(ErrorKind::JointLimit, self),
            _ => value_error(self),
        }
    }
}

/// A simulation error as its exception: `DivergenceError` for a divergence,
/// `JointLimitError` for a target beyond its joint's limits, `ValueError` for a controller's
/// failure, `ConfigError` for the rest (settings, robot, state, wrench, durations), with
/// `message`.
pub(crate) fn sim_error(error: &hexapod_sim::SimError, message: impl Display) -> PyErr {
    use hexapod_sim::SimError;
    match error {
        SimError::Diverged { .. } => hexapod_error(ErrorKind::Divergence, message),
        SimError::BadJointInput { what: "target", .. } => {
            hexapod_error(ErrorKind::JointLimit, message)
        }
        SimError::Controller(_) => value_error(message),
        SimError::OutOfMemory { .. } => PyMemoryError::new_err(message.to_string()),
        _ => hexapod_error(ErrorKind::Config, message),
    }
}

/// [`sim_error`] with the error's own message.
pub(crate) fn sim_err(error: hexapod_sim::SimError) -> PyErr {
    sim_error(&error, &error)
}

/// A robot model's error (a URDF that does not load, a payload out of range) as a
/// `ConfigError`.
pub(crate) fn config_error(error: hexapod_kin::UrdfError) -> PyErr {
    hexapod_error(ErrorKind::Config, error)
}

/// A kinematics error as its exception ([`ToPyErr`]).
pub(crate) fn kin_error(error: KinError) -> PyErr {
    error.to_py_err()
}

/// An input array converted to float64, with its shape and its values in C order.
pub(crate) struct Input<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
    /// A C-ordered copy, made when the array is not C-contiguous or not aligned.
    copy: Option<Vec<f64>>,
}

impl<'py> Input<'py> {
    /// Converts `obj` like `numpy.asarray(obj, dtype=numpy.float64)` (real numbers only; a
    /// float64 array is used in place, without a copy, if it is C-contiguous). `name` and `expected` (the shapes
    /// allowed, for example "(18,) or (N, 18)") go into the error messages.
    pub(crate) fn new(obj: &Bound<'py, PyAny>, name: &str, expected: &str) -> PyResult<Self> {
        let bad = |why: &dyn Display| {
            value_error(format!(
                "{name} must be an array of real numbers (float64) of shape {expected}: {why}"
            ))
        };
        let array = match obj.cast::<PyArrayDyn<f64>>() {
            Ok(array) => array.clone(),
            Err(_) => to_float64(obj)
                .map_err(|e| bad(&e))?
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(|e| bad(&e))?,
        };
        let array = array.try_readonly().map_err(|e| bad(&e))?;
        Ok(Self { array, copy: None })
    }

    /// Makes the C-ordered copy if the array is not C-contiguous or not aligned (a
    /// Fortran-ordered array is contiguous too, but its buffer is not in C order).
    fn ensure_c_order(&mut self) -> PyResult<()> {
        if self.array.is_c_contiguous() && self.array.as_slice().is_ok() {
            return Ok(());
        }
        let mut copy = Vec::new();
        copy.try_reserve_exact(self.array.len())
            .map_err(|_| PyMemoryError::new_err("cannot allocate a C-ordered copy of the input"))?;
        copy.extend(self.array.as_array().iter().copied());
        self.copy = Some(copy);
        Ok(())
    }

    /// Converts `obj` and checks that its shape is one of `shapes` (`None` stands for any
    /// length N >= 0); returns the input, in C order, and the index of the shape that matched.
    pub(crate) fn with_shape(
        obj: &Bound<'py, PyAny>,
        name: &str,
        shapes: &[&[Option<usize>]],
    ) -> PyResult<(Self, usize)> {
        let expected = shapes
            .iter()
            .map(|s| shape_text(s))
            .collect::<Vec<_>>()
            .join(" or ");
        let mut input = Self::new(obj, name, &expected)?;
        let shape = input.shape();
        let matches = |s: &[Option<usize>]| {
            s.len() == shape.len() && s.iter().zip(shape).all(|(e, &n)| e.is_none_or(|e| e == n))
        };
        match shapes.iter().position(|s| matches(s)) {
            Some(k) => {
                input.ensure_c_order()?;
                Ok((input, k))
            }
            None => Err(value_error(format!(
                "{name} must have shape {expected}, got shape {}",
                shape_text(&shape.iter().map(|&n| Some(n)).collect::<Vec<_>>())
            ))),
        }
    }

    /// The shape.
    pub(crate) fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// The values in C order.
    pub(crate) fn data(&self) -> PyResult<&[f64]> {
        match &self.copy {
            Some(copy) => Ok(copy),
            None => self
                .array
                .as_slice()
                .map_err(|e| PyRuntimeError::new_err(e.to_string())),
        }
    }
}

/// `numpy.asarray(obj)` cast to native float64, refusing complex, string and other non-real
/// dtypes (which `astype` would cast with a warning or reject with another exception type).
fn to_float64<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = obj.py();
    let array = ASARRAY.import(py, "numpy", "asarray")?.call1((obj,))?;
    let dtype = array.cast::<numpy::PyUntypedArray>()?.dtype();
    let kind = dtype.kind();
    if !matches!(kind, b'b' | b'i' | b'u' | b'f' | b'O') {
        return Err(value_error(format!("got dtype {dtype}")));
    }
    array.call_method1("astype", (numpy::dtype::<f64>(py),))
}

/// A shape as Python prints it, with `N` for any length: "(N, 6, 3)", "(18,)".
fn shape_text(shape: &[Option<usize>]) -> String {
    let parts: Vec<String> = shape
        .iter()
        .map(|n| n.map_or_else(|| "N".to_owned(), |n| n.to_string()))
        .collect();
    match parts.as_slice() {
        [one] => format!("({one},)"),
        _ => format!("({})", parts.join(", ")),
    }
}

/// A new float64 array of `shape` whose C-ordered buffer is filled by `fill`; with `detach`,
/// `fill` runs without the GIL (for batch work). An error of `fill` becomes a `ValueError`.
pub(crate) fn output<'py, F>(
    py: Python<'py>,
    shape: &[usize],
    detach: bool,
    fill: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: FnOnce(&mut [f64]) -> Result<(), KinError> + Send,
{
    let [array] = outputs(py, [shape], detach, |[out]| fill(out))?;
    Ok(array)
}

/// One result of shape `row_shape`, or with `batch` one per row (shape `[rows, row_shape..]`,
/// filled without the GIL), written row by row by `one(r, out)`; in a batch, a failing row's
/// error names the row.
pub(crate) fn per_row<'py, F>(
    py: Python<'py>,
    batch: bool,
    rows: usize,
    row_shape: &[usize],
    one: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: Fn(usize, &mut [f64]) -> Result<(), KinError> + Sync,
{
    let len: usize = row_shape.iter().product();
    let shape: Vec<usize> = batch
        .then_some(rows)
        .into_iter()
        .chain(row_shape.iter().copied())
        .collect();
    output(py, &shape, batch, |out| {
        for (r, o) in out.chunks_exact_mut(len).enumerate() {
            one(r, o).map_err(|e| if batch { in_batch(r, e) } else { e })?;
        }
        Ok(())
    })
}

/// New float64 arrays of the given `shapes` whose C-ordered buffers are filled together by
/// `fill` (one pass computing several results); with `detach`, `fill` runs without the GIL.
/// An error of `fill` becomes a `ValueError` with its message.
pub(crate) fn outputs<'py, const K: usize, E, F>(
    py: Python<'py>,
    shapes: [&[usize]; K],
    detach: bool,
    fill: F,
) -> PyResult<[Bound<'py, PyArrayDyn<f64>>; K]>
where
    E: ToPyErr + Send,
    F: FnOnce([&mut [f64]; K]) -> Result<(), E> + Send,
{
    let internal = |e: &dyn Display| PyRuntimeError::new_err(e.to_string());
    let arrays = shapes
        .iter()
        .map(|shape| zeros(py, shape))
        .collect::<PyResult<Vec<_>>>()?;
    {
        let mut buffers = arrays
            .iter()
            .map(|a| a.try_readwrite().map_err(|e| internal(&e)))
            .collect::<PyResult<Vec<_>>>()?;
        let slices = buffers
            .iter_mut()
            .map(|b| b.as_slice_mut().map_err(|e| internal(&e)))
            .collect::<PyResult<Vec<_>>>()?;
        let slices: [&mut [f64]; K] = slices
            .try_into()
            .map_err(|_| internal(&"wrong number of output buffers"))?;
        let result = if detach {
            py.detach(|| fill(slices))
        } else {
            fill(slices)
        };
        result.map_err(ToPyErr::to_py_err)?;
    }
    arrays
        .try_into()
        .map_err(|_| internal(&"wrong number of output arrays"))
}

/// A dict of named arrays (and other values).
pub(crate) fn dict<'py>(
    py: Python<'py>,
    items: &[(&str, Bound<'py, PyAny>)],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (key, value) in items {
        dict.set_item(key, value)?;
    }
    Ok(dict)
}

/// A new C-ordered float64 array of zeros, like `PyArrayDyn::zeros` but raising
/// `MemoryError` instead of panicking when numpy cannot allocate it.
fn zeros<'py>(py: Python<'py>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut dims = shape
        .iter()
        .map(|&n| npy_intp::try_from(n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| PyMemoryError::new_err("array too large"))?;
    let ndim = c_int::try_from(dims.len()).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    // SAFETY: `dims` holds `ndim` dimensions; PyArray_Zeros steals the reference to the
    // descriptor and returns a new reference to a float64 array, or null with an exception
    // set, which `from_owned_ptr_or_err` turns into an error.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_Zeros(
            py,
            ndim,
            dims.as_mut_ptr(),
            numpy::dtype::<f64>(py).into_dtype_ptr(),
            0,
        );
        Ok(Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked())
    }
}

/// The `frame` and `pose` arguments, checked.
pub(crate) enum FrameArg {
    /// `"hip"`.
    Hip,
    /// `"body"`.
    Body,
    /// `"world"`, with the body pose.
    World(BodyPose),
}

impl FrameArg {
    /// Parses `frame` ("hip", "body" or "world") and `pose` (required with "world" only).
    pub(crate) fn parse(frame: &str, pose: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        match (frame, pose) {
            ("hip", None) => Ok(FrameArg::Hip),
            ("body", None) => Ok(FrameArg::Body),
            ("world", Some(pose)) => Ok(FrameArg::World(parse_pose(pose)?)),
            ("world", None) => Err(value_error(
                "frame 'world' needs pose = [x, y, z, roll, pitch, yaw] (m, rad)",
            )),
            ("hip" | "body", Some(_)) => Err(value_error(format!(
                "pose is only used with frame 'world', got frame '{frame}'"
            ))),
            _ => Err(value_error(format!(
                "frame must be 'hip', 'body' or 'world', got '{frame}'"
            ))),
        }
    }

    /// The frame for hexapod-kin.
    pub(crate) fn get(&self) -> Frame<'_> {
        match self {
            FrameArg::Hip => Frame::Hip,
            FrameArg::Body => Frame::Body,
            FrameArg::World(pose) => Frame::World(pose),
        }
    }
}

/// A body pose `[x, y, z, roll, pitch, yaw]` (m, rad; ROS roll-pitch-yaw) from Python.
pub(crate) fn parse_pose(obj: &Bound<'_, PyAny>) -> PyResult<BodyPose> {
    let (input, _) = Input::with_shape(obj, "pose", &[&[Some(6)]])?;
    pose_from_slice(input.data()?).map_err(kin_error)
}

/// A body pose from six finite numbers `[x, y, z, roll, pitch, yaw]`.
pub(crate) fn pose_from_slice(p: &[f64]) -> Result<BodyPose, KinError> {
    const NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
    if let Some(k) = p.iter().position(|v| !v.is_finite()) {
        return Err(KinError::NonFinite {
            what: format!("body pose {}", NAMES[k]),
            value: p[k],
        });
    }
    Ok(BodyPose::from_rpy(
        Vector3::new(p[0], p[1], p[2]),
        p[3],
        p[4],
        p[5],
    ))
}

/// The leg with the paper's number (1..=6).
pub(crate) fn parse_leg(leg: &Bound<'_, PyAny>) -> PyResult<LegId> {
    match leg.extract::<i64>() {
        Ok(number) => LegId::from_number(number).map_err(kin_error),
        Err(_) => Err(value_error(format!(
            "leg must be an integer from 1 to 6 (1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF), got {}",
            repr(leg)
        ))),
    }
}

/// Checks that the 18 joint angles of one configuration are finite.
pub(crate) fn check_joint_vector(q: &[f64]) -> Result<(), KinError> {
    match q.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(non_finite_angle(
            LegId::ALL[(i / 3) % NUM_LEGS],
            i % 3,
            q[i],
        )),
    }
}

/// Checks that the three joint angles of `leg` are finite.
pub(crate) fn check_leg_angles(leg: LegId, q: &[f64; 3]) -> Result<(), KinError> {
    match q.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(non_finite_angle(leg, k, q[k])),
    }
}

fn non_finite_angle(leg: LegId, joint: usize, value: f64) -> KinError {
    KinError::NonFinite {
        what: format!("joint angle of {leg} {}", LegJoint::ALL[joint % 3]),
        value,
    }
}

/// Wraps an error of row `row` of a batch.
fn in_batch(row: usize, error: KinError) -> KinError {
    KinError::InBatch {
        row,
        source: Box::new(error),
    }
}

/// Six 3-vectors (one per leg) from the first `3 * 6` values of `d`, in C order.
pub(crate) fn six_vectors(d: &[f64]) -> [Vector3<f64>; NUM_LEGS] {
    std::array::from_fn(|i| Vector3::from_column_slice(&d[3 * i..3 * i + 3]))
}

/// A (6, 3) numpy array of six 3-vectors (one per leg).
pub(crate) fn six_vectors_array<'py>(
    py: Python<'py>,
    v: &[Vector3<f64>; NUM_LEGS],
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((NUM_LEGS, 3), |(i, k)| v[i][k]).into_pyarray(py)
}

/// Writes `m` into `out` in row-major (C) order.
pub(crate) fn write_row_major<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    out: &mut [f64],
) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = m[(k / C, k % C)];
    }
}

/// The name of the type of `value`.
fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
}

/// `repr(value)`.
pub(crate) fn repr(value: &Bound<'_, PyAny>) -> String {
    value
        .repr()
        .map_or_else(|_| "?".to_owned(), |r| r.to_string())
}

/// A `TypeError`: `name` must be `expected`.
pub(crate) fn wrong_type(name: &str, expected: &str, value: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!(
        "{name} must be {expected}, got {}",
        type_name(value)
    ))
}
