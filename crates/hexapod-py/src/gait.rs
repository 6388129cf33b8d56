//! The gait classes: `Gait` (a pattern), `GaitPlanner` (the model: a robot and walking
//! parameters checked against it) and `GaitState` (a walk), bindings of the gait engine of
//! [`hexapod_kin`] ([`hexapod_kin::GaitPlanner`]) with numpy arrays.
//!
//! Whole trajectories are written by Rust straight into the numpy arrays, without the GIL
//! and without an intermediate [`hexapod_kin::GaitTable`]; every [`GaitError`] becomes a
//! `ValueError` with the Rust message.

use std::sync::Arc;

use hexapod_kin::{
    BodyPose, Gait as KinGait, GaitError, GaitKind, GaitParams, GaitPlanner as KinGaitPlanner,
    GaitSample, GaitState as KinGaitState, Interval, LegId, LegPhase, NUM_JOINTS, NUM_LEGS,
    StabilityMargin, SupportMode, WalkCommand,
};
use nalgebra::Vector3;
use numpy::ndarray::{Array1, ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::{PyDict, PyInt};

use crate::common::convert::{
    Input, dict, outputs, parse_leg, repr, six_vectors, six_vectors_array, value_error, wrong_type,
};
use crate::kinematics::Robot;

/// Most rows a trajectory may have (a row holds about 190 numbers, 1.5 kB): longer ones are
/// refused with a `ValueError` before anything is allocated.
const MAX_ROWS: usize = 10_000_000;

/// Most gait cycles one call may walk through (`advance`'s `dt`, `simulate`'s `duration`):
/// each cycle is up to a dozen lift-offs and touch-downs, handled one by one.
const MAX_CYCLES: f64 = 1e6;

/// Any length (the rows axis) in a shape pattern.
const N: Option<usize> = None;

/// `Ok(value)` if it lies in `allowed`, else the [`GaitError::OutOfRange`] naming `parameter`
/// that hexapod-kin gives for its own parameters.
fn check(parameter: &str, value: f64, allowed: Interval) -> Result<f64, GaitError> {
    if allowed.contains(value) {
        Ok(value)
    } else {
        Err(GaitError::OutOfRange {
            parameter: parameter.to_owned(),
            value,
            allowed,
        })
    }
}

/// The interval `[0, upper]`.
fn zero_to(upper: f64) -> Interval {
    Interval {
        lower: 0.0,
        upper,
        lower_closed: true,
        upper_closed: true,
    }
}

/// A gait error as a `ValueError` carrying exactly the Rust message.
fn gait_error(error: GaitError) -> PyErr {
    value_error(error)
}

impl crate::common::convert::ToPyErr for GaitError {
    fn to_py_err(self) -> PyErr {
        gait_error(self)
    }
}

/// `"stance"` or `"swing"`.
fn phase_name(phase: LegPhase) -> &'static str {
    match phase {
        LegPhase::Stance => "stance",
        LegPhase::Swing => "swing",
    }
}

/// A body pose as `[x, y, z, roll, pitch, yaw]` (m, rad; ROS roll-pitch-yaw, yaw in
/// (-pi, pi]), with -0 shown as 0.
fn pose_row(pose: &BodyPose) -> [f64; 6] {
    let (roll, pitch, yaw) = pose.rpy();
    let p = &pose.position;
    [p.x, p.y, p.z, roll, pitch, yaw].map(|v| v + 0.0)
}

/// A (6,) numpy array.
fn six_array<'py>(py: Python<'py>, values: [f64; NUM_LEGS]) -> Bound<'py, PyArray1<f64>> {
    Array1::from(values.to_vec()).into_pyarray(py)
}

// ------------------------------------------------------------------------------- Gait

/// A periodic gait pattern: the duty factor ``beta`` (the fraction of the cycle each leg
/// spends in stance, on the ground) and, per leg, the cycle phase at which it lifts off.
///
/// Time within a cycle is the cycle phase ``phi`` in [0, 1) (``phi = t / step_time``). Leg i
/// lifts off at ``phi = phase_offsets[i - 1]``, swings for ``1 - beta`` of the cycle and is in
/// stance for the rest. Every gait keeps at least 3 legs in stance at every instant.
///
/// Built-in patterns: ``Gait.tripod()`` (the paper's: legs 1, 3, 5 swing in the first half
/// of the cycle, 2, 4, 6 in the second; duty factor 1/2), ``Gait.ripple()`` (2/3),
/// ``Gait.wave()`` (5/6, one leg at a time) and ``Gait.tetrapod()`` (2/3, diagonal pairs);
/// ``Gait(duty_factor, phase_offsets)`` is a pattern of your own. Legs are numbered 1..6 as
/// in the paper (1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF). Immutable, comparable with ``==``.
#[pyclass(frozen, eq, module = "hexapod", name = "Gait")]
#[derive(Clone, PartialEq)]
pub(crate) struct Gait {
    inner: KinGait,
}

#[pymethods]
impl Gait {
    /// A user-defined gait: ``duty_factor`` in (0, 1) and ``phase_offsets`` (6,), the
    /// lift-off phase of legs 1..6 (fractions of a cycle in [0, 1)).
    ///
    /// Raises ``ValueError`` naming ``duty_factor`` or ``phase_offsets[i]`` for values out of
    /// range (NaN included), and when fewer than 3 legs would be in stance at some instant
    /// (every duty factor below 1/2 does that).
    #[new]
    fn new(duty_factor: f64, phase_offsets: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (offsets, _) = Input::with_shape(phase_offsets, "phase_offsets", &[&[Some(NUM_LEGS)]])?;
        let mut values = [0.0; NUM_LEGS];
        values.copy_from_slice(offsets.data()?);
        KinGait::new(duty_factor, values)
            .map(|inner| Self { inner })
            .map_err(gait_error)
    }

    /// The paper's tripod: duty factor 1/2; legs 1, 3, 5 swing during the first half of the
    /// cycle (phase offset 0), legs 2, 4, 6 during the second (offset 1/2).
    #[staticmethod]
    fn tripod() -> Self {
        Self {
            inner: KinGait::tripod(),
        }
    }

    /// Ripple gait: duty factor 2/3; on each side the legs swing rear to front a third of a
    /// cycle apart (left: 3, 2, 1), the right side half a cycle behind the left; two legs, one
    /// on each side, in the air at any instant.
    #[staticmethod]
    fn ripple() -> Self {
        Self {
            inner: KinGait::ripple(),
        }
    }

    /// Wave gait: duty factor 5/6; one leg at a time, in the order 3, 2, 1 (left, rear to
    /// front) then 4, 5, 6 (right, rear to front), a sixth of a cycle apart.
    #[staticmethod]
    fn wave() -> Self {
        Self {
            inner: KinGait::wave(),
        }
    }

    /// Tetrapod gait: duty factor 2/3; the diagonal pairs (3, 5), (2, 6) and (1, 4) swing in
    /// turn (phase offsets 0, 1/3, 2/3), so four legs are always on the ground.
    #[staticmethod]
    fn tetrapod() -> Self {
        Self {
            inner: KinGait::tetrapod(),
        }
    }

    /// Which pattern this is: ``"tripod"``, ``"ripple"``, ``"wave"``, ``"tetrapod"`` or
    /// ``"custom"`` (``str``).
    #[getter]
    fn kind(&self) -> String {
        self.inner.kind().to_string()
    }

    /// Duty factor ``beta``: the fraction of a cycle each leg spends in stance (``float``, in
    /// (0, 1)).
    #[getter]
    fn duty_factor(&self) -> f64 {
        self.inner.duty_factor()
    }

    /// Fraction of a cycle each leg spends in swing, ``1 - duty_factor`` (``float``).
    #[getter]
    fn swing_fraction(&self) -> f64 {
        self.inner.swing_fraction()
    }

    /// The lift-off phase of legs 1..6, shape (6,), fractions of a cycle in [0, 1).
    #[getter]
    fn phase_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        six_array(py, self.inner.phase_offsets())
    }

    /// The fewest legs in stance at any instant of the cycle (``int``, at least 3).
    #[getter]
    fn min_legs_in_stance(&self) -> usize {
        self.inner.min_legs_in_stance().0
    }

    /// The number of legs in stance at cycle phase ``phase`` (any finite float, taken
    /// modulo 1). Raises ``ValueError`` for a non-finite phase.
    fn legs_in_stance(&self, phase: f64) -> PyResult<usize> {
        check("phase", phase, Interval::FINITE).map_err(gait_error)?;
        Ok(self.inner.legs_in_stance(phase))
    }

    /// Whether leg ``leg`` (1..6) is in ``"stance"`` or ``"swing"`` at cycle phase ``phase``
    /// (any finite float, taken modulo 1), and the fraction of that phase already done (in
    /// [0, 1]): ``(str, float)``. At its lift-off instant a leg is in swing, at its
    /// touch-down instant in stance. Raises ``ValueError`` for a bad leg or a non-finite
    /// phase.
    fn leg_phase(&self, leg: &Bound<'_, PyAny>, phase: f64) -> PyResult<(&'static str, f64)> {
        let leg = parse_leg(leg)?;
        check("phase", phase, Interval::FINITE).map_err(gait_error)?;
        let (which, progress) = self.inner.leg_phase(leg, phase);
        Ok((phase_name(which), progress))
    }

    /// Pickle support: a built-in gait is rebuilt by its static method, a custom one by the
    /// constructor.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let gait = &slf.get().inner;
        let py = slf.py();
        match gait.kind() {
            GaitKind::Custom => (
                slf.get_type(),
                (gait.duty_factor(), gait.phase_offsets().to_vec()),
            )
                .into_pyobject(py)
                .map(Bound::into_any),
            kind => (slf.get_type().getattr(kind.to_string())?, ())
                .into_pyobject(py)
                .map(Bound::into_any),
        }
    }

    fn __repr__(&self) -> String {
        match self.inner.kind() {
            GaitKind::Custom => format!(
                "Gait(duty_factor={}, phase_offsets={:?})",
                self.inner.duty_factor(),
                self.inner.phase_offsets()
            ),
            kind => format!("Gait.{kind}()"),
        }
    }
}

// ------------------------------------------------------------------------------- GaitState

/// The state of a walk: time, body pose, the body's twist and its blend towards the last
/// command, the gait clock and what each leg is doing.
///
/// Made by a ``GaitPlanner`` (``standing()``, ``steady_state(...)``, ``simulate(...)``),
/// moved on in place by its ``set_command`` and ``advance``, and read by its ``evaluate``;
/// it can be used only with that planner (or one with the same robot and parameters).
/// ``copy()`` (or ``copy.copy``) makes an independent copy; ``==`` compares two states.
#[pyclass(eq, module = "hexapod", name = "GaitState")]
pub(crate) struct GaitState {
    inner: KinGaitState,
    /// The planner that made it.
    planner: Arc<KinGaitPlanner>,
}

impl PartialEq for GaitState {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

/// A command as the tuple (forward, sideways, yaw_rate).
fn command_tuple(c: WalkCommand) -> (f64, f64, f64) {
    (c.forward, c.sideways, c.yaw_rate)
}

#[pymethods]
impl GaitState {
    /// Time (``float``, s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Whether the gait clock runs (``bool``; false when standing: every foot on its neutral
    /// point and the body still).
    #[getter]
    fn walking(&self) -> bool {
        self.inner.is_walking()
    }

    /// Cycle phase (``float``, in [0, 1); frozen while standing).
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.cycle_phase()
    }

    /// The command last given, ``(forward, sideways, yaw_rate)`` (m/s, m/s, rad/s; body
    /// frame); the body's twist blends towards it.
    #[getter]
    fn command(&self) -> (f64, f64, f64) {
        command_tuple(self.inner.command())
    }

    /// The body's twist now, ``(forward, sideways, yaw_rate)`` (m/s, m/s, rad/s; body
    /// frame).
    #[getter]
    fn twist(&self) -> (f64, f64, f64) {
        command_tuple(self.inner.twist())
    }

    /// Pose of the body in the world, ``[x, y, z, roll, pitch, yaw]`` (m, rad; shape (6,)):
    /// level (roll = pitch = 0) at the planner's body height above the ground ``z = 0``; yaw
    /// in (-pi, pi].
    #[getter]
    fn body_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(pose_row(&self.inner.body_pose()).to_vec()).into_pyarray(py)
    }

    /// Whether leg ``leg`` (1..6) is in ``"stance"`` or ``"swing"``, and the fraction of its
    /// swing done (0 in stance): ``(str, float)``.
    fn leg_phase(&self, leg: &Bound<'_, PyAny>) -> PyResult<(&'static str, f64)> {
        let (which, progress) = self.inner.leg_phase(parse_leg(leg)?);
        Ok((phase_name(which), progress))
    }

    /// An independent copy of this state.
    fn copy(&self) -> Self {
        Self {
            inner: self.inner,
            planner: Arc::clone(&self.planner),
        }
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    fn __repr__(&self) -> String {
        let (forward, sideways, yaw_rate) = command_tuple(self.inner.command());
        format!(
            "GaitState(time={} s, walking={}, phase={}, command=(forward={forward} m/s, \
             sideways={sideways} m/s, yaw_rate={yaw_rate} rad/s))",
            self.inner.time(),
            if self.inner.is_walking() {
                "True"
            } else {
                "False"
            },
            self.inner.cycle_phase(),
        )
    }
}

// ------------------------------------------------------------------------------- samples

/// The float64 fields of a sample dict and their shapes per row, in the order
/// [`Sink::put`] writes them.
const FIELDS: [(&str, &[usize]); 17] = [
    ("t", &[]),
    ("phase", &[]),
    ("margin", &[]),
    ("com", &[3]),
    ("body_pose", &[6]),
    ("body_twist", &[3]),
    ("body_twist_rate", &[3]),
    ("q", &[NUM_JOINTS]),
    ("dq", &[NUM_JOINTS]),
    ("ddq", &[NUM_JOINTS]),
    ("swing_progress", &[NUM_LEGS]),
    ("feet_body", &[NUM_LEGS, 3]),
    ("feet_body_velocity", &[NUM_LEGS, 3]),
    ("feet_body_acceleration", &[NUM_LEGS, 3]),
    ("feet_world", &[NUM_LEGS, 3]),
    ("feet_world_velocity", &[NUM_LEGS, 3]),
    ("feet_world_acceleration", &[NUM_LEGS, 3]),
];

/// The number of float64 fields.
const NF: usize = FIELDS.len();

/// The buffers of a sample dict being filled, row by row.
struct Sink<'a> {
    outs: [&'a mut [f64]; NF],
    walking: &'a mut [bool],
    stance: &'a mut [bool],
}

impl Sink<'_> {
    /// Writes row `r`: the sample `s` and its stability margin `m`.
    fn put(&mut self, r: usize, s: &GaitSample, m: &StabilityMargin) {
        let [x, y, z, roll, pitch, yaw] = pose_row(&s.body_pose);
        let twist = |c: &WalkCommand| [c.forward, c.sideways, c.yaw_rate];
        let feet = |f: &[Vector3<f64>; NUM_LEGS]| -> [f64; 3 * NUM_LEGS] {
            std::array::from_fn(|j| f[j / 3][j % 3])
        };
        let rows: [&[f64]; NF] = [
            &[s.time],
            &[s.cycle_phase],
            &[m.margin],
            m.center_of_mass.as_slice(),
            &[x, y, z, roll, pitch, yaw],
            &twist(&s.body_twist),
            &twist(&s.body_twist_rate),
            s.q.as_slice(),
            s.dq.as_slice(),
            s.ddq.as_slice(),
            &s.swing_progress,
            &feet(&s.feet_body),
            &feet(&s.feet_body_velocity),
            &feet(&s.feet_body_acceleration),
            &feet(&s.feet_world),
            &feet(&s.feet_world_velocity),
            &feet(&s.feet_world_acceleration),
        ];
        for ((out, values), (_, tail)) in self.outs.iter_mut().zip(rows).zip(&FIELDS) {
            let n = values.len();
            debug_assert_eq!(n, tail.iter().product::<usize>());
            out[n * r..n * (r + 1)].copy_from_slice(values);
        }
        self.walking[r] = s.walking;
        for (flag, phase) in self.stance[NUM_LEGS * r..NUM_LEGS * (r + 1)]
            .iter_mut()
            .zip(&s.phases)
        {
            *flag = *phase == LegPhase::Stance;
        }
    }
}

/// A buffer of `n` flags, raising `MemoryError` instead of aborting when it cannot be had.
fn flags(n: usize) -> PyResult<Vec<bool>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| PyMemoryError::new_err("cannot allocate the trajectory"))?;
    v.resize(n, false);
    Ok(v)
}

/// A bool numpy array of `shape` holding `values`.
fn bool_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    values: Vec<bool>,
) -> PyResult<Bound<'py, PyAny>> {
    let array = ArrayD::from_shape_vec(IxDyn(shape), values).map_err(value_error)?;
    Ok(array.into_pyarray(py).into_any())
}

/// The dict of a trajectory of `rows` rows (`Some`, filled by `fill` without the GIL) or of
/// one instant (`None`: no rows axis, and `t`, `phase`, `walking`, `margin` Python scalars).
fn sample_dict<'py, F>(
    py: Python<'py>,
    rows: Option<usize>,
    fill: F,
) -> PyResult<Bound<'py, PyDict>>
where
    F: FnOnce(&mut Sink<'_>) -> Result<(), GaitError> + Send,
{
    let n = rows.unwrap_or(1);
    let shapes: [Vec<usize>; NF] =
        FIELDS.map(|(_, tail)| rows.iter().chain(tail).copied().collect());
    let mut walking = flags(n)?;
    let mut stance = flags(n * NUM_LEGS)?;
    let arrays = outputs(
        py,
        shapes.each_ref().map(Vec::as_slice),
        rows.is_some(),
        |outs| {
            fill(&mut Sink {
                outs,
                walking: &mut walking,
                stance: &mut stance,
            })
        },
    )?;
    let mut items: Vec<(&str, Bound<'py, PyAny>)> = Vec::with_capacity(NF + 2);
    for ((name, tail), array) in FIELDS.iter().zip(arrays) {
        let value = if rows.is_none() && tail.is_empty() {
            array.call_method0("item")?
        } else {
            array.into_any()
        };
        items.push((name, value));
        if *name == "phase" {
            let walking = match rows {
                None => walking[0].into_pyobject(py)?.to_owned().into_any(),
                Some(n) => bool_array(py, &[n], std::mem::take(&mut walking))?,
            };
            items.push(("walking", walking));
        }
        if *name == "ddq" {
            let shape: Vec<usize> = rows.iter().chain(&[NUM_LEGS]).copied().collect();
            items.push((
                "stance",
                bool_array(py, &shape, std::mem::take(&mut stance))?,
            ));
        }
    }
    dict(py, &items)
}

/// Refuses a trajectory of more than [`MAX_ROWS`] rows.
fn check_rows(rows: f64, what: impl FnOnce() -> String) -> PyResult<usize> {
    if rows <= MAX_ROWS as f64 {
        Ok(rows as usize)
    } else {
        Err(value_error(format!(
            "{} gives {rows} rows, more than the {MAX_ROWS} a trajectory may have",
            what()
        )))
    }
}

// ------------------------------------------------------------------------------- GaitPlanner

/// Parses the `gait` argument: a built-in name or a `Gait`.
fn parse_gait(gait: Option<&Bound<'_, PyAny>>) -> PyResult<KinGait> {
    let Some(gait) = gait else {
        return Ok(GaitParams::paper().gait);
    };
    if let Ok(g) = gait.cast::<Gait>() {
        return Ok(g.get().inner);
    }
    // A `PyBackedStr`, not a `&str`: the stable ABI of Python 3.9 (the portable wheel's abi3
    // build, scripts/build_wheel.sh) cannot lend a str's UTF-8.
    let named = gait.extract::<PyBackedStr>().ok();
    let named = named.and_then(|name| GaitKind::from_name(&name));
    named.and_then(KinGait::of_kind).ok_or_else(|| {
        let names = GaitKind::ALL.map(|k| format!("'{}'", k.name())).join(", ");
        value_error(format!(
            "gait must be {names} or a hexapod.Gait, got {}",
            repr(gait)
        ))
    })
}

/// Parses the `support` argument.
fn parse_support(support: &str) -> PyResult<SupportMode> {
    SupportMode::from_name(support).ok_or_else(|| {
        let names = SupportMode::ALL
            .map(|m| format!("'{}'", m.name()))
            .join(" or ");
        value_error(format!("support must be {names}, got '{support}'"))
    })
}

/// The `samples` argument: an `int`. A negative one is passed on as 0 (refused by the
/// planner as too few) and reported with its own value; one beyond 64 bits is refused.
fn parse_samples(samples: Option<&Bound<'_, PyAny>>) -> PyResult<(usize, Option<i64>)> {
    let Some(samples) = samples else {
        return Ok((GaitParams::paper().samples, None));
    };
    match samples.extract::<i64>() {
        Ok(n) if n < 0 => Ok((0, Some(n))),
        Ok(n) => usize::try_from(n)
            .map(|n| (n, None))
            .map_err(|_| value_error(format!("samples = {n} is too large"))),
        Err(_) if samples.is_instance_of::<PyInt>() => Err(value_error(format!(
            "samples = {} is too large",
            repr(samples)
        ))),
        Err(_) => Err(wrong_type("samples", "an int", samples)),
    }
}

/// The optional `neutral_feet` argument, (6, 3).
fn parse_neutral(neutral: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[Vector3<f64>; NUM_LEGS]>> {
    let Some(neutral) = neutral else {
        return Ok(None);
    };
    let (input, _) = Input::with_shape(neutral, "neutral_feet", &[&[Some(NUM_LEGS), Some(3)]])?;
    Ok(Some(six_vectors(input.data()?)))
}

/// The walking parameters as `GaitPlanner(...)` takes them, parsed; the simulation's walks
/// (`hexapod.rollout`) take the same ones.
pub(crate) struct GaitArgs {
    /// The parameters for hexapod-kin.
    pub(crate) params: GaitParams,
    /// The `samples` given, when negative (passed on as 0, see [`parse_samples`]).
    negative_samples: Option<i64>,
}

impl GaitArgs {
    /// Parses the arguments (see `GaitPlanner.__new__`; `None`: the default). The values are
    /// checked by the planner, not here.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn parse(
        gait: Option<&Bound<'_, PyAny>>,
        step_length: f64,
        step_height: f64,
        step_time: f64,
        samples: Option<&Bound<'_, PyAny>>,
        support: &str,
        ramp_time: Option<f64>,
        neutral_feet: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let gait = parse_gait(gait)?;
        let support = parse_support(support)?;
        let (samples, negative_samples) = parse_samples(samples)?;
        let params = GaitParams {
            gait,
            step_length,
            step_height,
            step_time,
            samples,
            support,
            ramp_time: ramp_time.unwrap_or(step_time),
            neutral_feet: parse_neutral(neutral_feet)?,
        };
        Ok(Self {
            params,
            negative_samples,
        })
    }

    /// Parameters given as numbers, not as Python arguments (`samples` cannot be negative):
    /// the gait of a `walk` configuration.
    pub(crate) fn from_params(params: GaitParams) -> Self {
        Self {
            params,
            negative_samples: None,
        }
    }

    /// The message of an error of the planner built from these parameters, with a negative
    /// `samples` reported as given.
    pub(crate) fn message(&self, error: &GaitError) -> String {
        match (error, self.negative_samples) {
            (GaitError::TooFewSamples { .. }, Some(given)) => {
                error
                    .to_string()
                    .replacen("samples = 0", &format!("samples = {given}"), 1)
            }
            _ => error.to_string(),
        }
    }
}

/// The sampling of a steady trajectory: a grid from 0 every `dt` s, or given times.
enum Times {
    Grid(f64),
    List(Vec<f64>),
}

/// The gait planner: a robot and the parameters of a walk (the paper's Fig. 6: step length,
/// step height, step time, samples; plus the gait, the support mode and how fast commands
/// blend in), checked against the robot's workspace when built, then read-only.
///
/// ``GaitPlanner()`` is the paper's experiment: the built-in PhantomX, tripod gait, step
/// length 40 mm, step height 30 mm, step time 2 s, 41 samples a step time, ``"paper"``
/// support. Walking commands are the body's velocity in its own frame: ``forward`` and
/// ``sideways`` (m/s, x forward, y left) and ``yaw_rate`` (rad/s, counter-clockwise seen from
/// above positive); the body stays level at ``body_height`` above the ground.
///
/// * Whole trajectories in one call, computed in Rust without the GIL:
///   ``steady_trajectory`` (the steady walk under a constant command, in closed form; by
///   default one step time at ``samples`` rows, the paper's Fig. 12 table) and ``simulate``
///   (a walk from standing, or from a given state, under a schedule of commands).
/// * Stepwise: ``standing()`` or ``steady_state(...)`` make a ``GaitState``;
///   ``set_command(state, ...)`` and ``advance(state, dt)`` move it on in place;
///   ``evaluate(state)`` reads one instant.
///
/// Results are dicts of float64 numpy arrays (SI units), one row per instant (``evaluate``:
/// no rows axis, and ``t``, ``phase``, ``walking``, ``margin`` are Python scalars):
///
/// * ``t`` (N,) s; ``phase`` (N,) cycle phase in [0, 1); ``walking`` (N,) bool, whether the
///   gait clock runs; ``margin`` (N,) m, the static stability margin (distance of the centre
///   of mass's ground projection to the nearest edge of the support polygon, positive
///   inside); ``com`` (N, 3) m, the centre of mass, world frame.
/// * ``body_pose`` (N, 6): ``[x, y, z, roll, pitch, yaw]`` of the body in the world (m, rad;
///   level, so roll = pitch = 0; yaw in (-pi, pi]); ``body_twist`` (N, 3): forward speed,
///   sideways speed (m/s, body frame) and yaw rate (rad/s) -- planar, 3 numbers, not a 6-D
///   twist; ``body_twist_rate`` (N, 3): their time derivatives (m/s^2, m/s^2, rad/s^2).
/// * ``q``, ``dq``, ``ddq`` (N, 18): joint angles, rates and accelerations (rad, rad/s,
///   rad/s^2; leg-major: coxa, femur, tibia of leg 1, then leg 2, ...).
/// * ``stance`` (N, 6) bool, true where leg i + 1 is on the ground; ``swing_progress``
///   (N, 6), the fraction of its swing done (0 in stance).
/// * ``feet_body``, ``feet_body_velocity``, ``feet_body_acceleration`` (N, 6, 3): the feet
///   relative to the body, body frame (m, m/s, m/s^2; the time derivatives of the body-frame
///   positions, what the joints produce); ``feet_world``, ``feet_world_velocity``,
///   ``feet_world_acceleration`` (N, 6, 3): in the world frame (the ground is z = 0).
///
/// Frames: body x forward, y left, z up, origin at hip height; world z up, the robot
/// standing at the origin at t = 0 heading along x. Legs 1..6 as in the paper. Every error
/// of the planner (parameters, commands, the walk) raises ``ValueError`` with the Rust
/// message, which names the parameter, the value and what is allowed.
#[pyclass(frozen, module = "hexapod", name = "GaitPlanner")]
pub(crate) struct GaitPlanner {
    inner: Arc<KinGaitPlanner>,
}

impl GaitPlanner {
    /// The command from its three components.
    fn command(forward: f64, sideways: f64, yaw_rate: f64) -> WalkCommand {
        WalkCommand::new(forward, sideways, yaw_rate)
    }

    /// A Python state of this planner.
    fn state(&self, inner: KinGaitState) -> GaitState {
        GaitState {
            inner,
            planner: Arc::clone(&self.inner),
        }
    }

    /// Checks that `state` was made by this planner or one equal to it.
    fn check_state(&self, state: &GaitState) -> PyResult<()> {
        let (a, b) = (&*self.inner, &*state.planner);
        if Arc::ptr_eq(&self.inner, &state.planner)
            || (a.params() == b.params() && a.robot() == b.robot())
        {
            Ok(())
        } else {
            Err(value_error(
                "state was made by another GaitPlanner (other parameters or another robot); a \
                 walk can only be advanced and evaluated by the planner that made it",
            ))
        }
    }

    /// Seconds between two rows of a table: `step_time / (samples - 1)`.
    fn sample_dt(&self) -> f64 {
        let p = self.inner.params();
        p.step_time / (p.samples - 1) as f64
    }

    /// The longest a single call may walk (s): [`MAX_CYCLES`] step times.
    fn max_walk(&self) -> f64 {
        MAX_CYCLES * self.inner.params().step_time
    }
}

#[pymethods]
impl GaitPlanner {
    /// Checks the parameters against the robot and builds the planner.
    ///
    /// ``robot``: a ``Robot`` (default: the built-in PhantomX). ``gait``: ``"tripod"``
    /// (default), ``"ripple"``, ``"wave"``, ``"tetrapod"`` or a ``Gait``. ``step_length``
    /// (m): the stroke of a foot relative to the body during one stance at full speed (the
    /// body advances one step length per stance). ``step_height`` (m): the swing foot's apex
    /// above the ground. ``step_time`` (s): one gait cycle, in which every leg swings once.
    /// ``samples``: rows per step time of ``steady_trajectory``'s default table (first and
    /// last instant included; the paper's 41: every 50 ms). ``support``: ``"paper"`` (in
    /// stance only the coxa turns, femur and tibia held, as in the paper's Fig. 12) or
    /// ``"straight"`` (stance feet fixed on the ground, walking without slip). ``ramp_time``
    /// (s): how long a new command takes to blend in (default: one step time).
    /// ``neutral_feet`` (6, 3), m, body frame: the centre of each foot's stroke, all at one
    /// height below the hips (default: the feet of ``Robot.standing_pose()``).
    ///
    /// Raises ``ValueError`` naming the parameter: ``step_time``, ``step_length``,
    /// ``step_height``, ``ramp_time`` not positive; ``samples`` below 2; a bad ``gait`` or
    /// ``support``; neutral feet off one level plane or unusable; a step length or height
    /// that takes a foot out of its workspace somewhere in its walking envelope (with the
    /// largest value that works).
    #[new]
    #[pyo3(
        signature = (
            robot = None,
            gait = None,
            step_length = GaitParams::paper().step_length,
            step_height = GaitParams::paper().step_height,
            step_time = GaitParams::paper().step_time,
            samples = None,
            support = "paper",
            ramp_time = None,
            neutral_feet = None,
        ),
        text_signature = "(robot=None, gait='tripod', step_length=0.04, step_height=0.03, \
                          step_time=2.0, samples=41, support='paper', ramp_time=None, \
                          neutral_feet=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: Option<PyRef<'_, Robot>>,
        gait: Option<&Bound<'_, PyAny>>,
        step_length: f64,
        step_height: f64,
        step_time: f64,
        samples: Option<&Bound<'_, PyAny>>,
        support: &str,
        ramp_time: Option<f64>,
        neutral_feet: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let args = GaitArgs::parse(
            gait,
            step_length,
            step_height,
            step_time,
            samples,
            support,
            ramp_time,
            neutral_feet,
        )?;
        let robot = match robot {
            Some(robot) => robot.inner.clone(),
            None => hexapod_kin::Robot::phantomx(),
        };
        KinGaitPlanner::new(&robot, args.params)
            .map(|planner| Self {
                inner: Arc::new(planner),
            })
            .map_err(|error| value_error(args.message(&error)))
    }

    /// The robot model (a ``Robot``; a new copy at each access).
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.inner.robot().clone(),
        }
    }

    /// The gait pattern (a ``Gait``).
    #[getter]
    fn gait(&self) -> Gait {
        Gait {
            inner: *self.inner.gait(),
        }
    }

    /// Step length (``float``, m): the largest stroke of a foot relative to the body during
    /// one stance.
    #[getter]
    fn step_length(&self) -> f64 {
        self.inner.params().step_length
    }

    /// Step height (``float``, m): the apex of the swing foot above the ground.
    #[getter]
    fn step_height(&self) -> f64 {
        self.inner.params().step_height
    }

    /// Step time (``float``, s): the duration of one gait cycle.
    #[getter]
    fn step_time(&self) -> f64 {
        self.inner.params().step_time
    }

    /// Rows per step time of the default table (``int``; both ends included).
    #[getter]
    fn samples(&self) -> usize {
        self.inner.params().samples
    }

    /// Seconds between two rows of the default table and ``simulate``'s default step,
    /// ``step_time / (samples - 1)`` (``float``; 0.05 s for the paper's walk).
    #[getter]
    fn sample_interval(&self) -> f64 {
        self.sample_dt()
    }

    /// The support mode, ``"paper"`` or ``"straight"`` (``str``).
    #[getter]
    fn support(&self) -> &'static str {
        SupportMode::name(self.inner.params().support)
    }

    /// Time over which a new command is blended in (``float``, s).
    #[getter]
    fn ramp_time(&self) -> f64 {
        self.inner.params().ramp_time
    }

    /// Largest forward speed alone (``float``, m/s): one step length per stance (0.04 m/s
    /// for the paper's walk).
    #[getter]
    fn max_forward_speed(&self) -> f64 {
        self.inner.max_forward_speed()
    }

    /// Largest yaw rate turning on the spot (``float``, rad/s): the farthest neutral foot
    /// makes one step length per stance.
    #[getter]
    fn max_yaw_rate(&self) -> f64 {
        self.inner.max_yaw_rate()
    }

    /// Height of the body origin above the ground (``float``, m).
    #[getter]
    fn body_height(&self) -> f64 {
        self.inner.body_height()
    }

    /// Radius of each foot's walking envelope (``float``, m): a vertical cylinder about its
    /// neutral point, from the ground to the step height, that holds every point the foot
    /// reaches in steady walking with any allowed command; checked reachable when the
    /// planner is built (23.9 mm for the paper's walk).
    #[getter]
    fn envelope_radius(&self) -> f64 {
        self.inner.envelope_radius()
    }

    /// Duration of one swing, ``(1 - duty_factor) * step_time`` (``float``, s).
    #[getter]
    fn swing_time(&self) -> f64 {
        self.inner.swing_time()
    }

    /// Duration of one stance, ``duty_factor * step_time`` (``float``, s).
    #[getter]
    fn stance_time(&self) -> f64 {
        self.inner.stance_time()
    }

    /// Neutral foot positions, the centres of the strokes, shape (6, 3), m, body frame.
    #[getter]
    fn neutral_feet<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        six_vectors_array(py, self.inner.neutral_feet())
    }

    /// Checks a walking command (``forward``, ``sideways`` in m/s, body frame; ``yaw_rate``
    /// in rad/s): returns ``None`` if it is allowed, raises ``ValueError`` if a component is
    /// not finite or a foot would travel further than the step length during one stance.
    #[pyo3(signature = (forward = 0.0, sideways = 0.0, yaw_rate = 0.0))]
    fn check_command(&self, forward: f64, sideways: f64, yaw_rate: f64) -> PyResult<()> {
        self.inner
            .check_command(&Self::command(forward, sideways, yaw_rate))
            .map_err(gait_error)
    }

    /// The stroke of each foot under a command: the arc it travels relative to the body
    /// during one stance, shape (6,), m. A command is allowed when every stroke is at most
    /// the step length.
    #[pyo3(signature = (forward = 0.0, sideways = 0.0, yaw_rate = 0.0))]
    fn strokes<'py>(
        &self,
        py: Python<'py>,
        forward: f64,
        sideways: f64,
        yaw_rate: f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let command = Self::command(forward, sideways, yaw_rate);
        six_array(py, LegId::ALL.map(|leg| self.inner.stroke(&command, leg)))
    }

    /// The steady walk under a constant command, in closed form (walking since forever; legs
    /// lift off at their phase offsets from t = 0; the body on the world origin at t = 0),
    /// as a dict of arrays with one row per instant (see the class docstring).
    ///
    /// The instants: by default one step time, ``samples`` rows from 0 to ``step_time``
    /// (both included; the paper's Fig. 12 table: 41 rows over 2 s); with ``duration`` (s),
    /// from 0 to ``duration`` every ``sample_interval`` s; with ``times`` (N,), those
    /// instants (s, any finite values, in any order). Computed without the GIL.
    ///
    /// Raises ``ValueError`` for a command that is not allowed (``check_command``), a
    /// negative or non-finite ``duration``, non-finite ``times``, both ``duration`` and
    /// ``times``, or more than 10 million rows.
    #[pyo3(signature = (forward = 0.0, sideways = 0.0, yaw_rate = 0.0, duration = None, times = None))]
    fn steady_trajectory<'py>(
        &self,
        py: Python<'py>,
        forward: f64,
        sideways: f64,
        yaw_rate: f64,
        duration: Option<f64>,
        times: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let planner = &*self.inner;
        let command = Self::command(forward, sideways, yaw_rate);
        planner.check_command(&command).map_err(gait_error)?;
        let (times, rows) = match (duration, times) {
            (Some(_), Some(_)) => {
                return Err(value_error(
                    "give duration (a grid every sample_interval s) or times, not both",
                ));
            }
            (None, Some(times)) => {
                let (times, _) = Input::with_shape(times, "times", &[&[N]])?;
                let times = times.data()?;
                check_rows(times.len() as f64, || {
                    format!("times of {} rows", times.len())
                })?;
                for (i, &t) in times.iter().enumerate() {
                    check(&format!("times[{i}]"), t, Interval::FINITE).map_err(gait_error)?;
                }
                (Times::List(times.to_vec()), times.len())
            }
            (duration, None) => {
                let duration = duration.unwrap_or(planner.params().step_time);
                check("duration", duration, Interval::NON_NEGATIVE).map_err(gait_error)?;
                let dt = self.sample_dt();
                // As hexapod-kin's `steady_table` counts them.
                let steps = (duration / dt + 1e-9).floor();
                let rows = check_rows(steps + 1.0, || {
                    format!("duration = {duration} s at one row every {dt} s")
                })?;
                (Times::Grid(dt), rows)
            }
        };
        sample_dict(py, Some(rows), move |sink| {
            let mut sample = GaitSample::default();
            for r in 0..rows {
                let t = match &times {
                    Times::Grid(dt) => r as f64 * dt,
                    Times::List(times) => times[r],
                };
                planner.evaluate_steady(command, t, &mut sample)?;
                sink.put(r, &sample, &planner.stability_margin(&sample));
            }
            Ok(())
        })
    }

    /// Runs a walk under a schedule of commands and records it: returns ``(trajectory,
    /// state)``, the dict of arrays (see the class docstring) with a row at the start and
    /// after every step of ``dt`` s up to ``duration`` s, and the ``GaitState`` at the end.
    ///
    /// ``commands``: rows ``(t, forward, sideways, yaw_rate)`` (s from the start, m/s, m/s,
    /// rad/s; shape (K, 4), times non-decreasing); each is given to the walk at its time
    /// (``set_command``) and blends in over ``ramp_time``. ``dt`` defaults to
    /// ``sample_interval``. ``state``: where to start (default: ``standing()``, at t = 0);
    /// it is not changed. Computed without the GIL.
    ///
    /// Raises ``ValueError`` before anything runs for ``dt`` not positive, ``duration``
    /// negative or longer than a million step times, command times out of order, commands
    /// that are not allowed, more than 10 million rows, or a state of another planner; and
    /// if a foot leaves the workspace during a command change (the message gives the time).
    #[pyo3(signature = (commands, duration, dt = None, state = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        commands: &Bound<'py, PyAny>,
        duration: f64,
        dt: Option<f64>,
        state: Option<PyRef<'py, GaitState>>,
    ) -> PyResult<(Bound<'py, PyDict>, GaitState)> {
        let planner = &*self.inner;
        let mut walk = match &state {
            Some(state) => {
                self.check_state(state)?;
                state.inner
            }
            None => planner.standing(),
        };
        drop(state);
        let (schedule, _) = Input::with_shape(commands, "commands", &[&[N, Some(4)], &[Some(0)]])?;
        let schedule: Vec<(f64, WalkCommand)> = schedule
            .data()?
            .chunks_exact(4)
            .map(|c| (c[0], WalkCommand::new(c[1], c[2], c[3])))
            .collect();
        // The checks of hexapod-kin's `simulate`, in its order, then the binding's limits.
        let dt = dt.unwrap_or_else(|| self.sample_dt());
        let err = gait_error;
        check("dt", dt, Interval::POSITIVE).map_err(err)?;
        check("duration", duration, Interval::NON_NEGATIVE).map_err(err)?;
        let mut previous = 0.0;
        for (i, (time, command)) in schedule.iter().enumerate() {
            let allowed = Interval::closed_open(previous, f64::INFINITY);
            check(&format!("commands[{i}].time"), *time, allowed).map_err(err)?;
            previous = *time;
            planner.check_command(command).map_err(err)?;
        }
        check("duration", duration, zero_to(self.max_walk())).map_err(err)?;
        let steps = (duration / dt + 1e-9).floor();
        let rows = check_rows(steps + 1.0, || {
            format!("duration = {duration} s at one row every {dt} s")
        })?;
        let start = walk.time();
        let trajectory = sample_dict(py, Some(rows), |sink| {
            // hexapod-kin's `GaitPlanner::simulate`, writing each row into the arrays.
            let mut sample = GaitSample::default();
            let mut next = 0;
            for k in 0..rows {
                let elapsed = k as f64 * dt;
                while let Some(&(time, command)) = schedule.get(next) {
                    if time > elapsed + 1e-12 {
                        break;
                    }
                    let step = (start + time - walk.time()).max(0.0);
                    planner.advance(&mut walk, step)?;
                    planner.set_command(&mut walk, command)?;
                    next += 1;
                }
                let step = (start + elapsed - walk.time()).max(0.0);
                planner.advance(&mut walk, step)?;
                planner.evaluate(&walk, &mut sample)?;
                sink.put(k, &sample, &planner.stability_margin(&sample));
            }
            Ok(())
        })?;
        Ok((trajectory, self.state(walk)))
    }

    /// The robot standing at the world origin, every foot on its neutral point, at t = 0,
    /// gait clock stopped at phase 0 (a new ``GaitState``).
    fn standing(&self) -> GaitState {
        self.state(self.inner.standing())
    }

    /// The state at ``time`` (s, any finite value) of the steady walk under a constant
    /// command, in closed form, as ``steady_trajectory`` has it (a new ``GaitState``; the
    /// zero command gives the robot standing). Raises ``ValueError`` for a command that is
    /// not allowed or a non-finite time.
    #[pyo3(signature = (forward = 0.0, sideways = 0.0, yaw_rate = 0.0, time = 0.0))]
    fn steady_state(
        &self,
        forward: f64,
        sideways: f64,
        yaw_rate: f64,
        time: f64,
    ) -> PyResult<GaitState> {
        self.inner
            .steady_state(Self::command(forward, sideways, yaw_rate), time)
            .map(|inner| self.state(inner))
            .map_err(gait_error)
    }

    /// Gives the walk ``state`` a new command (in place; ``forward``, ``sideways`` m/s, body
    /// frame, ``yaw_rate`` rad/s; all zero: stop). The body's twist blends into it over
    /// ``ramp_time`` without jumps in position, velocity or acceleration; from standing, the
    /// gait clock starts and each leg lifts off at its next phase offset; the zero command
    /// brings the body to rest and steps every foot back to its neutral point, then the
    /// robot stands. Raises ``ValueError`` (leaving the state unchanged) for a command that
    /// is not allowed or a state of another planner.
    #[pyo3(signature = (state, forward = 0.0, sideways = 0.0, yaw_rate = 0.0))]
    fn set_command(
        &self,
        mut state: PyRefMut<'_, GaitState>,
        forward: f64,
        sideways: f64,
        yaw_rate: f64,
    ) -> PyResult<()> {
        self.check_state(&state)?;
        self.inner
            .set_command(&mut state.inner, Self::command(forward, sideways, yaw_rate))
            .map_err(gait_error)
    }

    /// Moves the walk ``state`` on by ``dt`` s (in place): the body along its twist, legs
    /// lifting off and touching down at their instants in between. Raises ``ValueError``
    /// (leaving the state unchanged) for ``dt`` negative, non-finite or longer than a
    /// million step times, or a state of another planner.
    fn advance(&self, mut state: PyRefMut<'_, GaitState>, dt: f64) -> PyResult<()> {
        self.check_state(&state)?;
        check("dt", dt, Interval::NON_NEGATIVE).map_err(gait_error)?;
        check("dt", dt, zero_to(self.max_walk())).map_err(gait_error)?;
        self.inner.advance(&mut state.inner, dt).map_err(gait_error)
    }

    /// The walk ``state`` at its time, as a dict for one instant: the keys of a trajectory
    /// (see the class docstring) without the rows axis; ``t``, ``phase``, ``margin`` are
    /// floats and ``walking`` a bool. Raises ``ValueError`` if a foot is out of reach (the
    /// message gives the time) or for a state of another planner.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        state: PyRef<'py, GaitState>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.check_state(&state)?;
        let walk = state.inner;
        drop(state);
        let planner = &*self.inner;
        sample_dict(py, None, |sink| {
            let mut sample = GaitSample::default();
            planner.evaluate(&walk, &mut sample)?;
            sink.put(0, &sample, &planner.stability_margin(&sample));
            Ok(())
        })
    }

    /// Pickle support: rebuilt from its robot and parameters.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.get();
        let p = this.inner.params();
        let neutral = p.neutral_feet.map(|feet| six_vectors_array(py, &feet));
        let args = (
            this.robot(),
            Gait { inner: p.gait },
            p.step_length,
            p.step_height,
            p.step_time,
            p.samples,
            SupportMode::name(p.support),
            p.ramp_time,
            neutral,
        );
        (slf.get_type(), args)
            .into_pyobject(py)
            .map(Bound::into_any)
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "GaitPlanner(robot='{}', gait={}, step_length={} m, step_height={} m, step_time={} s, \
             samples={}, support='{}', ramp_time={} s)",
            self.inner.robot().name(),
            Gait { inner: p.gait }.__repr__(),
            p.step_length,
            p.step_height,
            p.step_time,
            p.samples,
            SupportMode::name(p.support),
            p.ramp_time,
        )
    }
}
