//! The `ForceDistributor` class: the foot-force distributor of [`hexapod_dyn`]
//! ([`hexapod_dyn::ForceDistributor`]) with numpy arrays.
//!
//! The Rust distributor (its Clarabel problem set up once) lives inside the Python object behind
//! a mutex, so that every call reuses it. A batch runs one Rust loop without the GIL; the mutex
//! is taken and released inside that loop, never held while the GIL is being reacquired.
//! Every [`DistributionError`] becomes a `ValueError` with the Rust message (batch rows
//! prefixed by `"row r: "`).

use std::sync::{Mutex, PoisonError};

use hexapod_dyn::{
    DEFAULT_TORQUE_REGULARIZATION, DistributionStatus, DistributorSettings,
    ForceDistributor as DynDistributor, ForceRequest, ForceSolution, FrictionModel,
    InfeasibleCause, Objective, SolveMethod, SolverFailure,
};
use hexapod_kin::{JointVector, LegId, NUM_JOINTS, NUM_LEGS};
use nalgebra::{Matrix3, Vector3};
use numpy::IntoPyArray;
use numpy::ndarray::{Array1, ArrayD, IxDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::common::convert::{
    Input, check_joint_vector, dict, kin_error, pose_from_slice, six_vectors, six_vectors_array,
    value_error,
};
use crate::kinematics::Robot;

/// Any length (the batch axis) in a shape pattern.
const N: Option<usize> = None;

/// Names of the status codes of a batch (the code is the index).
const STATUSES: [&str; 4] = ["solved", "almost_solved", "infeasible", "failed"];

/// Names of the cause codes of a batch (the code is the index; -1 for none): the infeasibility
/// causes, then the solver failures.
const CAUSES: [&str; 12] = [
    "too_few_stance_feet",
    "ground_cannot_pull",
    "com_outside_support_polygon",
    "friction_too_low",
    "normal_force_bounds",
    "torque_limits",
    "unclassified",
    "max_iterations",
    "max_time",
    "numerical_error",
    "insufficient_progress",
    "other",
];

/// Names of the method codes of a batch (the code is the index).
const METHODS: [&str; 4] = ["closed_form", "active_set", "conic", "checks"];

/// The status code (index into [`STATUSES`]).
fn status_code(status: &DistributionStatus) -> usize {
    match status {
        DistributionStatus::Solved => 0,
        DistributionStatus::AlmostSolved => 1,
        DistributionStatus::Infeasible { .. } => 2,
        DistributionStatus::Failed { .. } => 3,
    }
}

/// The cause code (index into [`CAUSES`]) and its detail (name, value), if the status has a
/// cause.
fn cause_of(status: &DistributionStatus) -> Option<(usize, Option<(&'static str, f64)>)> {
    match *status {
        DistributionStatus::Solved | DistributionStatus::AlmostSolved => None,
        DistributionStatus::Infeasible { cause } => Some(match cause {
            InfeasibleCause::TooFewStanceFeet { count } => (0, Some(("count", count as f64))),
            InfeasibleCause::GroundCannotPull { normal_force } => {
                (1, Some(("normal_force", normal_force)))
            }
            InfeasibleCause::ComOutsideSupportPolygon { distance } => {
                (2, Some(("distance", distance)))
            }
            InfeasibleCause::FrictionTooLow { min_required } => {
                (3, Some(("min_required_mu", min_required)))
            }
            InfeasibleCause::NormalForceBounds => (4, None),
            InfeasibleCause::TorqueLimits => (5, None),
            InfeasibleCause::Unclassified => (6, None),
        }),
        DistributionStatus::Failed { reason } => Some((
            match reason {
                SolverFailure::MaxIterations => 7,
                SolverFailure::MaxTime => 8,
                SolverFailure::NumericalError => 9,
                SolverFailure::InsufficientProgress => 10,
                SolverFailure::Other => 11,
            },
            None,
        )),
    }
}

/// The method code (index into [`METHODS`]).
fn method_code(method: SolveMethod) -> usize {
    match method {
        SolveMethod::ClosedForm => 0,
        SolveMethod::ActiveSet => 1,
        SolveMethod::Conic => 2,
        SolveMethod::Checks => 3,
    }
}

/// The per-request parameters that are not geometry: friction, normal-force bounds, torque
/// limits and objective. The constructor's are the defaults of every call.
#[derive(Debug, Clone, Copy)]
struct Limits {
    mu: f64,
    f_min: f64,
    f_max: Option<f64>,
    torque_limits: Option<[Vector3<f64>; NUM_LEGS]>,
    objective: Objective,
    ground_normal: Vector3<f64>,
}

impl Limits {
    /// Whether the request needs the leg Jacobians (torque objective or torque limits).
    fn needs_jacobians(&self) -> bool {
        self.torque_limits.is_some() || matches!(self.objective, Objective::JointTorque { .. })
    }
}

/// Torque limits (N.m) from a float (every joint), (3,) (coxa, femur, tibia of every leg) or
/// (6, 3) (per leg).
fn parse_torque_limits(obj: &Bound<'_, PyAny>) -> PyResult<[Vector3<f64>; NUM_LEGS]> {
    let (input, form) = Input::with_shape(
        obj,
        "torque_limit",
        &[&[], &[Some(3)], &[Some(NUM_LEGS), Some(3)]],
    )?;
    let d = input.data()?;
    Ok(std::array::from_fn(|i| match form {
        0 => Vector3::repeat(d[0]),
        1 => Vector3::from_column_slice(d),
        _ => Vector3::from_column_slice(&d[3 * i..3 * i + 3]),
    }))
}

/// Force weights (6,), dimensionless.
fn parse_weights(obj: &Bound<'_, PyAny>) -> PyResult<[f64; NUM_LEGS]> {
    let (input, _) = Input::with_shape(obj, "weights", &[&[Some(NUM_LEGS)]])?;
    let mut w = [0.0; NUM_LEGS];
    w.copy_from_slice(input.data()?);
    Ok(w)
}

/// The stance flags of one row: booleans, or numbers 0 and 1.
pub(crate) fn stance_row(values: &[f64]) -> Result<[bool; NUM_LEGS], String> {
    let mut stance = [false; NUM_LEGS];
    for (leg, (s, &v)) in LegId::ALL.iter().zip(stance.iter_mut().zip(values)) {
        *s = match v {
            0.0 => false,
            1.0 => true,
            _ => {
                return Err(format!(
                    "stance must hold booleans (or 0 and 1), got {v} for {leg}"
                ));
            }
        };
    }
    Ok(stance)
}

/// Six 3x3 matrices from `9 * 6` values in C order (row-major matrices).
fn matrices(d: &[f64]) -> [Matrix3<f64>; NUM_LEGS] {
    std::array::from_fn(|i| Matrix3::from_row_slice(&d[9 * i..9 * i + 9]))
}

/// An optional 3-vector argument: shape (3,), zero when `None`.
fn vector_arg(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vector3<f64>> {
    match obj {
        None => Ok(Vector3::zeros()),
        Some(obj) => {
            let (input, _) = Input::with_shape(obj, name, &[&[Some(3)]])?;
            Ok(Vector3::from_column_slice(input.data()?))
        }
    }
}

/// A batch input of per-row shape `tail`: `(n, *tail)`, or `tail` alone when `broadcast`
/// allows one value for every row. Returns the input and whether it has the rows axis.
fn batch_arg<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    tail: &[usize],
    n: usize,
    broadcast: bool,
) -> PyResult<(Input<'py>, bool)> {
    let batch: Vec<Option<usize>> = std::iter::once(Some(n))
        .chain(tail.iter().copied().map(Some))
        .collect();
    let single: Vec<Option<usize>> = tail.iter().copied().map(Some).collect();
    let shapes: Vec<&[Option<usize>]> = if broadcast {
        vec![&batch, &single]
    } else {
        vec![&batch]
    };
    let (input, form) = Input::with_shape(obj, name, &shapes)?;
    Ok((input, form == 0))
}

/// The values of row `r` (of `size` values each) of a batch input, or its only row.
fn row_of(data: &[f64], per_row: bool, r: usize, size: usize) -> &[f64] {
    if per_row {
        &data[size * r..size * (r + 1)]
    } else {
        &data[..size]
    }
}

/// The mutex-guarded distributor, recovered if a panic ever poisoned it (it keeps no state
/// between calls beyond its buffers, which every call rewrites).
fn lock(inner: &Mutex<DynDistributor>) -> std::sync::MutexGuard<'_, DynDistributor> {
    inner.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The foot-force distributor: the ground forces on the stance feet that supply a desired
/// centroidal wrench at least cost, within friction cones, normal-force bounds and optional
/// joint-torque limits (the Rust ``hexapod_dyn::ForceDistributor``: an exact closed form and an
/// active-set method, else a conic QP on Clarabel, set up once and reused by every call).
///
/// The problem, for stance feet i at ``p_i`` (world, m), the centre of mass ``c`` (world, m),
/// mass ``m`` (kg), desired CoM acceleration ``a`` (m/s^2, world) and rate of the angular
/// momentum about the CoM ``dL/dt`` (N.m, world axes): find ``f_i`` (N, world frame, **the
/// ground's force on the foot**) minimizing ``sum w_i |f_i|^2`` (``objective="force"``) or
/// ``sum |J_i^T f_i|^2 + eps |f_i|^2`` (``objective="torque"``) subject to ``sum f_i = m (a +
/// g e_z)`` (g = 9.81 m/s^2 along world -z), ``sum (p_i - c) x f_i = dL/dt``, the friction
/// cone ``|(f_x, f_y)| <= mu f_z`` about world z (``friction="cone"``) or the inscribed pyramid
/// ``|f_x|, |f_y| <= mu f_z / sqrt 2`` (``"pyramid"``), ``f_min <= f_z <= f_max`` and
/// optionally ``|(J_i^T f_i)_k| <= L_ik``. Swing feet carry exactly zero force.
///
/// Built once (the friction model, which rows the problem has and the solver's tuning are
/// fixed then); ``mu``, ``f_min``, ``f_max``, ``torque_limit`` and ``weights`` given here are
/// the defaults of every call, which may override them. Infeasible requests are not errors:
/// their result has ``status`` ``"infeasible"``, a ``cause`` and zero forces. Bad input (NaN,
/// a non-positive mass or ``mu``, wrong shapes) raises ``ValueError``. Thread-safe: calls from
/// several threads take turns on the one solver.
#[pyclass(frozen, module = "hexapod", name = "ForceDistributor")]
pub(crate) struct ForceDistributor {
    inner: Mutex<DynDistributor>,
    settings: DistributorSettings,
    defaults: Limits,
}

impl ForceDistributor {
    /// The constructor's limits with a call's overrides.
    fn limits(
        &self,
        mu: Option<f64>,
        f_min: Option<f64>,
        f_max: Option<f64>,
        torque_limit: Option<&Bound<'_, PyAny>>,
        weights: Option<&Bound<'_, PyAny>>,
        ground_normal: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Limits> {
        let mut limits = self.defaults;
        if ground_normal.is_some() {
            limits.ground_normal = vector_arg(ground_normal, "ground_normal")?;
        }
        if let Some(mu) = mu {
            limits.mu = mu;
        }
        if let Some(f_min) = f_min {
            limits.f_min = f_min;
        }
        if let Some(f_max) = f_max {
            limits.f_max = Some(f_max);
        }
        if let Some(t) = torque_limit {
            limits.torque_limits = Some(parse_torque_limits(t)?);
        }
        if let Some(w) = weights {
            match limits.objective {
                Objective::ForceNorm { .. } => {
                    limits.objective = Objective::ForceNorm {
                        weights: parse_weights(w)?,
                    }
                }
                Objective::JointTorque { .. } => {
                    return Err(value_error(
                        "weights apply to objective='force' only, this distributor minimizes \
                         joint torques",
                    ));
                }
            }
        }
        Ok(limits)
    }

    /// A request with `limits` and the geometry given.
    #[allow(clippy::too_many_arguments)]
    fn request(
        limits: &Limits,
        stance: [bool; NUM_LEGS],
        feet: [Vector3<f64>; NUM_LEGS],
        jacobians: [Matrix3<f64>; NUM_LEGS],
        com: Vector3<f64>,
        mass: f64,
        com_acceleration: Vector3<f64>,
        momentum_rate: Vector3<f64>,
    ) -> ForceRequest {
        ForceRequest {
            stance,
            feet,
            jacobians,
            com,
            mass,
            com_acceleration,
            angular_momentum_rate: momentum_rate,
            friction: limits.mu,
            min_normal_force: limits.f_min,
            max_normal_force: limits.f_max,
            torque_limits: limits.torque_limits,
            objective: limits.objective,
            ground_normal: limits.ground_normal,
        }
    }

    /// Solves one request with the GIL held (a call takes microseconds).
    fn solve_one(&self, request: &ForceRequest) -> PyResult<ForceSolution> {
        lock(&self.inner).solve(request).map_err(value_error)
    }
}

/// The result dict of one solve.
fn solution_dict<'py>(
    py: Python<'py>,
    s: &ForceSolution,
    torques: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let details = PyDict::new(py);
    let cause = match cause_of(&s.status) {
        None => py.None().into_bound(py),
        Some((code, detail)) => {
            if let Some((name, value)) = detail {
                if name == "count" {
                    details.set_item(name, value as usize)?;
                } else {
                    details.set_item(name, value)?;
                }
            }
            CAUSES[code].into_pyobject(py)?.into_any()
        }
    };
    let torques = if torques {
        six_vectors_array(py, &s.torques).into_any()
    } else {
        py.None().into_bound(py)
    };
    dict(
        py,
        &[
            (
                "status",
                STATUSES[status_code(&s.status)]
                    .into_pyobject(py)?
                    .into_any(),
            ),
            ("cause", cause),
            ("details", details.into_any()),
            ("forces", six_vectors_array(py, &s.forces).into_any()),
            ("torques", torques),
            ("objective", s.objective.into_pyobject(py)?.into_any()),
            ("iterations", s.iterations.into_pyobject(py)?.into_any()),
            (
                "method",
                METHODS[method_code(s.method)].into_pyobject(py)?.into_any(),
            ),
            (
                "solve_time",
                s.solve_time.as_secs_f64().into_pyobject(py)?.into_any(),
            ),
        ],
    )
}

/// The jacobians argument of one call: (6, 3, 3), or zeros when `None` (then refused if the
/// request needs them).
fn jacobians_arg(
    obj: Option<&Bound<'_, PyAny>>,
    limits: &Limits,
) -> PyResult<[Matrix3<f64>; NUM_LEGS]> {
    match obj {
        Some(obj) => {
            let (input, _) =
                Input::with_shape(obj, "jacobians", &[&[Some(NUM_LEGS), Some(3), Some(3)]])?;
            Ok(matrices(input.data()?))
        }
        None if limits.needs_jacobians() => Err(no_jacobians()),
        None => Ok([Matrix3::zeros(); NUM_LEGS]),
    }
}

fn no_jacobians() -> PyErr {
    value_error(
        "jacobians (the world-frame leg Jacobians, shape (6, 3, 3) or (N, 6, 3, 3)) are needed \
         for objective='torque' and for torque limits",
    )
}

#[pymethods]
impl ForceDistributor {
    /// Builds the distributor and its solver.
    ///
    /// * ``friction``: ``"cone"`` (default; the exact cone, a second-order cone) or
    ///   ``"pyramid"`` (the inscribed four-sided pyramid, ``mu / sqrt 2`` per axis).
    /// * ``objective``: ``"force"`` (default; ``sum w_i |f_i|^2``, N^2, weights ``weights``
    ///   (6,), default all 1) or ``"torque"`` (``sum |J_i^T f_i|^2 + eps |f_i|^2``, N^2.m^2,
    ///   ``eps = regularization`` m^2, default 1e-6; needs ``jacobians`` in every call).
    /// * ``mu`` (default 0.5), ``f_min`` (N, default 0), ``f_max`` (N or ``None``),
    ///   ``torque_limit`` (N.m: a float, (3,) coxa/femur/tibia, or (6, 3) per leg, e.g.
    ///   ``robot.effort_limits.reshape(6, 3)``; or ``None``) and ``weights``: the defaults of
    ///   every call.
    /// * ``min_normal_force_rows`` (default ``True``), ``max_normal_force_rows`` and
    ///   ``torque_limit_rows`` (default: whether ``f_max``, ``torque_limit`` is given): whether
    ///   the problem has the rows that calls with ``f_min > 0``, an ``f_max`` or torque limits
    ///   need (unused rows cost solver time; a call using missing rows raises ``ValueError``).
    /// * ``tolerance`` (default 1e-8), ``max_iterations`` (default 50), ``fast_path``,
    ///   ``active_set`` (default ``True``: try the exact closed form and active-set method
    ///   before Clarabel), ``equilibrate`` and ``iterative_refinement`` (default ``False``):
    ///   Clarabel's tuning, as the Rust ``DistributorSettings``.
    ///
    /// Raises ``ValueError`` for unknown names and values the calls would refuse.
    #[new]
    #[pyo3(signature = (
        friction = "cone",
        objective = "force",
        mu = 0.5,
        f_min = 0.0,
        f_max = None,
        torque_limit = None,
        weights = None,
        regularization = 1e-6,
        *,
        min_normal_force_rows = true,
        max_normal_force_rows = None,
        torque_limit_rows = None,
        tolerance = 1e-8,
        max_iterations = 50,
        fast_path = true,
        active_set = true,
        equilibrate = false,
        iterative_refinement = false,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        friction: &str,
        objective: &str,
        mu: f64,
        f_min: f64,
        f_max: Option<f64>,
        torque_limit: Option<&Bound<'_, PyAny>>,
        weights: Option<&Bound<'_, PyAny>>,
        regularization: f64,
        min_normal_force_rows: bool,
        max_normal_force_rows: Option<bool>,
        torque_limit_rows: Option<bool>,
        tolerance: f64,
        max_iterations: i64,
        fast_path: bool,
        active_set: bool,
        equilibrate: bool,
        iterative_refinement: bool,
    ) -> PyResult<Self> {
        const _: () = assert!(DEFAULT_TORQUE_REGULARIZATION == 1e-6);
        let friction = FrictionModel::from_name(friction).ok_or_else(|| {
            let names = FrictionModel::ALL
                .map(|m| format!("'{}'", m.name()))
                .join(" or ");
            value_error(format!("friction must be {names}, got '{friction}'"))
        })?;
        let objective = match (objective, weights) {
            ("force", w) => Objective::ForceNorm {
                weights: w.map(parse_weights).transpose()?.unwrap_or([1.0; NUM_LEGS]),
            },
            ("torque", None) => Objective::JointTorque { regularization },
            ("torque", Some(_)) => {
                return Err(value_error("weights apply to objective='force' only"));
            }
            _ => {
                return Err(value_error(format!(
                    "objective must be 'force' or 'torque', got '{objective}'"
                )));
            }
        };
        let defaults = Limits {
            mu,
            f_min,
            f_max,
            torque_limits: torque_limit.map(parse_torque_limits).transpose()?,
            objective,
            ground_normal: Vector3::z(),
        };
        let settings = DistributorSettings {
            friction,
            min_normal_force_rows,
            max_normal_force_rows: max_normal_force_rows.unwrap_or(f_max.is_some()),
            torque_limit_rows: torque_limit_rows.unwrap_or(defaults.torque_limits.is_some()),
            fast_path,
            tolerance,
            max_iterations: u32::try_from(max_iterations.max(0)).unwrap_or(u32::MAX),
            equilibrate,
            iterative_refinement,
            active_set,
        };
        // Refuse now what every call would: the defaults as a request on all six feet.
        let zero = Vector3::zeros();
        let all_feet = Self::request(
            &defaults,
            [true; NUM_LEGS],
            [zero; NUM_LEGS],
            [Matrix3::zeros(); NUM_LEGS],
            zero,
            1.0,
            zero,
            zero,
        );
        all_feet.validate(&settings).map_err(value_error)?;
        let inner = DynDistributor::new(settings.clone()).map_err(value_error)?;
        Ok(Self {
            inner: Mutex::new(inner),
            settings,
            defaults,
        })
    }

    /// Names of the ``status`` codes of ``solve_batch`` (the code is the index):
    /// ``("solved", "almost_solved", "infeasible", "failed")``.
    #[classattr]
    #[pyo3(name = "STATUSES")]
    fn statuses() -> Vec<&'static str> {
        STATUSES.to_vec()
    }

    /// Names of the ``cause`` codes of ``solve_batch`` (the code is the index; -1 for none):
    /// the infeasibility causes, then the solver failures.
    #[classattr]
    #[pyo3(name = "CAUSES")]
    fn causes() -> Vec<&'static str> {
        CAUSES.to_vec()
    }

    /// Names of the ``method`` codes of ``solve_batch`` (the code is the index):
    /// ``("closed_form", "active_set", "conic", "checks")``.
    #[classattr]
    #[pyo3(name = "METHODS")]
    fn methods() -> Vec<&'static str> {
        METHODS.to_vec()
    }

    /// The friction model, ``"cone"`` or ``"pyramid"``.
    #[getter]
    fn friction(&self) -> &'static str {
        self.settings.friction.name()
    }

    /// The objective, ``"force"`` or ``"torque"``.
    #[getter]
    fn objective(&self) -> &'static str {
        match self.defaults.objective {
            Objective::ForceNorm { .. } => "force",
            Objective::JointTorque { .. } => "torque",
        }
    }

    /// The default friction coefficient (``float``).
    #[getter]
    fn mu(&self) -> f64 {
        self.defaults.mu
    }

    /// The default minimum normal force (``float``, N).
    #[getter]
    fn f_min(&self) -> f64 {
        self.defaults.f_min
    }

    /// The default maximum normal force (``float``, N, or ``None``).
    #[getter]
    fn f_max(&self) -> Option<f64> {
        self.defaults.f_max
    }

    /// The default torque limits, shape (6, 3), N.m (row i leg i + 1), or ``None``.
    #[getter]
    fn torque_limit<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.defaults
            .torque_limits
            .as_ref()
            .map(|t| six_vectors_array(py, t).into_any())
    }

    /// The default force weights, shape (6,), or ``None`` for ``objective="torque"``.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        match self.defaults.objective {
            Objective::ForceNorm { weights } => {
                Some(Array1::from(weights.to_vec()).into_pyarray(py).into_any())
            }
            Objective::JointTorque { .. } => None,
        }
    }

    /// The construction settings as a dict (the Rust ``DistributorSettings`` fields:
    /// ``friction``, ``min_normal_force_rows``, ``max_normal_force_rows``,
    /// ``torque_limit_rows``, ``fast_path``, ``tolerance``, ``max_iterations``,
    /// ``equilibrate``, ``iterative_refinement``, ``active_set``).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.settings;
        let b = |v: bool| -> PyResult<Bound<'py, PyAny>> {
            Ok(v.into_pyobject(py)?.to_owned().into_any())
        };
        dict(
            py,
            &[
                ("friction", self.friction().into_pyobject(py)?.into_any()),
                ("min_normal_force_rows", b(s.min_normal_force_rows)?),
                ("max_normal_force_rows", b(s.max_normal_force_rows)?),
                ("torque_limit_rows", b(s.torque_limit_rows)?),
                ("fast_path", b(s.fast_path)?),
                ("tolerance", s.tolerance.into_pyobject(py)?.into_any()),
                (
                    "max_iterations",
                    s.max_iterations.into_pyobject(py)?.into_any(),
                ),
                ("equilibrate", b(s.equilibrate)?),
                ("iterative_refinement", b(s.iterative_refinement)?),
                ("active_set", b(s.active_set)?),
            ],
        )
    }

    /// Distributes one request over its stance feet.
    ///
    /// * ``feet`` (6, 3): foot positions, m, world frame (row i leg i + 1).
    /// * ``stance`` (6,): bool (or 0/1), which feet are on the ground; the entries of swing
    ///   legs in the other arrays are ignored (they may be NaN).
    /// * ``com`` (3,): centre of mass, m, world; ``mass``: total mass, kg (> 0).
    /// * ``jacobians`` (6, 3, 3) or ``None``: the world-frame leg Jacobians ``d foot / d
    ///   (coxa, femur, tibia)`` (m/rad; ``robot.jacobians(q, "world", pose)``), needed for
    ///   ``objective="torque"``, for torque limits and for the returned ``torques``.
    /// * ``com_acceleration`` (3,): desired CoM acceleration, m/s^2, world (default 0).
    /// * ``momentum_rate`` (3,): desired rate of the angular momentum about the CoM, N.m,
    ///   world axes (default 0; ``Dynamics.centroidal``'s ``angular_momentum_rate``).
    /// * ``mu``, ``f_min``, ``f_max``, ``torque_limit``, ``weights``: override the
    ///   constructor's for this call (``None``: keep them).
    /// * ``ground_normal`` (3,): the ground's unit normal under the feet (world, default
    ///   ``(0, 0, 1)``): the friction cones and normal-force bounds are about it (a slope).
    ///
    /// Returns a dict: ``status`` (``"solved"``, ``"almost_solved"``, ``"infeasible"`` or
    /// ``"failed"``); ``cause`` (``None`` when solved; for ``"infeasible"`` one of
    /// ``"too_few_stance_feet"``, ``"ground_cannot_pull"``, ``"com_outside_support_polygon"``,
    /// ``"friction_too_low"``, ``"normal_force_bounds"``, ``"torque_limits"``,
    /// ``"unclassified"``; for ``"failed"`` one of ``"max_iterations"``, ``"max_time"``,
    /// ``"numerical_error"``, ``"insufficient_progress"``, ``"other"``); ``details`` (a dict,
    /// what the cause carries: ``count`` of stance feet, the ``normal_force`` needed (N), the
    /// ``distance`` (m) of the centre of pressure outside the support polygon, or
    /// ``min_required_mu``, a lower bound of the friction coefficient needed; else empty);
    /// ``forces`` (6, 3), N, world: the ground's force on each foot (zero for swing feet and
    /// unless solved); ``torques`` (6, 3), N.m (coxa, femur, tibia): each leg's contact joint
    /// torques ``tau_i = -J_i^T f_i``, what its servos must add to hold ``f_i`` beyond the
    /// leg's own gravity and inertia (the joint part of ``Dynamics.rnea`` with these foot
    /// forces minus without them), ``None`` without ``jacobians``; ``objective`` (float, the
    /// cost at ``forces``: N^2 or N^2.m^2, 0 unless solved); ``iterations`` (Clarabel's, 0
    /// for the shortcuts); ``method`` (``"closed_form"``, ``"active_set"``, ``"conic"`` or
    /// ``"checks"``, the analytic infeasibility checks); ``solve_time`` (s).
    ///
    /// Raises ``ValueError`` for bad input, with the Rust message.
    #[pyo3(signature = (
        feet,
        stance,
        com,
        mass,
        jacobians = None,
        com_acceleration = None,
        momentum_rate = None,
        mu = None,
        f_min = None,
        f_max = None,
        torque_limit = None,
        weights = None,
        ground_normal = None,
    ), text_signature = "(self, feet, stance, com, mass, jacobians=None, \
        com_acceleration=(0.0, 0.0, 0.0), momentum_rate=(0.0, 0.0, 0.0), mu=None, f_min=None, \
        f_max=None, torque_limit=None, weights=None, ground_normal=None)")]
    #[allow(clippy::too_many_arguments)]
    fn solve<'py>(
        &self,
        py: Python<'py>,
        feet: &Bound<'py, PyAny>,
        stance: &Bound<'py, PyAny>,
        com: &Bound<'py, PyAny>,
        mass: f64,
        jacobians: Option<&Bound<'py, PyAny>>,
        com_acceleration: Option<&Bound<'py, PyAny>>,
        momentum_rate: Option<&Bound<'py, PyAny>>,
        mu: Option<f64>,
        f_min: Option<f64>,
        f_max: Option<f64>,
        torque_limit: Option<&Bound<'py, PyAny>>,
        weights: Option<&Bound<'py, PyAny>>,
        ground_normal: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let limits = self.limits(mu, f_min, f_max, torque_limit, weights, ground_normal)?;
        let (feet, _) = Input::with_shape(feet, "feet", &[&[Some(NUM_LEGS), Some(3)]])?;
        let (stance, _) = Input::with_shape(stance, "stance", &[&[Some(NUM_LEGS)]])?;
        let stance = stance_row(stance.data()?).map_err(value_error)?;
        let (com, _) = Input::with_shape(com, "com", &[&[Some(3)]])?;
        let has_jacobians = jacobians.is_some();
        let jacobians = jacobians_arg(jacobians, &limits)?;
        let request = Self::request(
            &limits,
            stance,
            six_vectors(feet.data()?),
            jacobians,
            Vector3::from_column_slice(com.data()?),
            mass,
            vector_arg(com_acceleration, "com_acceleration")?,
            vector_arg(momentum_rate, "momentum_rate")?,
        );
        let solution = self.solve_one(&request)?;
        solution_dict(py, &solution, has_jacobians)
    }

    /// Distributes the weight (and the given acceleration) of ``robot`` at joint angles ``q``
    /// (18,), rad, leg-major, with its body at ``pose`` = [x, y, z, roll, pitch, yaw] (m, rad),
    /// over the feet in ``stance`` (6,): feet and world-frame Jacobians from the kinematics,
    /// centre of mass and mass from the model's links (the Rust ``ForceRequest::from_robot``).
    ///
    /// The other arguments are ``solve``'s. Returns ``solve``'s dict (``torques`` always
    /// given) with two more entries: ``com`` (3,), m, world, and ``mass`` (kg), the centre of
    /// mass and mass the request used.
    #[pyo3(signature = (
        robot,
        q,
        pose,
        stance,
        com_acceleration = None,
        momentum_rate = None,
        mu = None,
        f_min = None,
        f_max = None,
        torque_limit = None,
        weights = None,
        ground_normal = None,
    ), text_signature = "(self, robot, q, pose, stance, com_acceleration=(0.0, 0.0, 0.0), \
        momentum_rate=(0.0, 0.0, 0.0), mu=None, f_min=None, f_max=None, torque_limit=None, \
        weights=None, ground_normal=None)")]
    #[allow(clippy::too_many_arguments)]
    fn solve_robot<'py>(
        &self,
        py: Python<'py>,
        robot: PyRef<'py, Robot>,
        q: &Bound<'py, PyAny>,
        pose: &Bound<'py, PyAny>,
        stance: &Bound<'py, PyAny>,
        com_acceleration: Option<&Bound<'py, PyAny>>,
        momentum_rate: Option<&Bound<'py, PyAny>>,
        mu: Option<f64>,
        f_min: Option<f64>,
        f_max: Option<f64>,
        torque_limit: Option<&Bound<'py, PyAny>>,
        weights: Option<&Bound<'py, PyAny>>,
        ground_normal: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let limits = self.limits(mu, f_min, f_max, torque_limit, weights, ground_normal)?;
        let (q, _) = Input::with_shape(q, "q", &[&[Some(NUM_JOINTS)]])?;
        let q = q.data()?;
        check_joint_vector(q).map_err(kin_error)?;
        let joints = JointVector::from_column_slice(q);
        let (pose, _) = Input::with_shape(pose, "pose", &[&[Some(6)]])?;
        let pose = pose_from_slice(pose.data()?).map_err(kin_error)?;
        let (stance, _) = Input::with_shape(stance, "stance", &[&[Some(NUM_LEGS)]])?;
        let stance = stance_row(stance.data()?).map_err(value_error)?;
        let robot = &robot.inner;
        let base = ForceRequest::from_robot(robot, &joints, &pose, stance, limits.mu);
        let request = Self::request(
            &limits,
            stance,
            base.feet,
            base.jacobians,
            base.com,
            base.mass,
            vector_arg(com_acceleration, "com_acceleration")?,
            vector_arg(momentum_rate, "momentum_rate")?,
        );
        let solution = self.solve_one(&request)?;
        let result = solution_dict(py, &solution, true)?;
        result.set_item(
            "com",
            Array1::from(request.com.as_slice().to_vec()).into_pyarray(py),
        )?;
        result.set_item("mass", request.mass)?;
        Ok(result)
    }

    /// Distributes N requests in one Rust loop without the GIL (the same as N ``solve``
    /// calls, row by row).
    ///
    /// Shapes: ``feet`` (N, 6, 3), m, world; ``stance`` (N, 6) or (6,) (one for every row);
    /// ``com`` (N, 3) or (3,), m, world; ``mass`` a float, kg; ``jacobians`` (N, 6, 3, 3) or
    /// ``None``; ``com_acceleration`` and ``momentum_rate`` (N, 3) or (3,) (default 0).
    /// ``mu``, ``f_min``, ``f_max``, ``torque_limit`` and ``weights`` as in ``solve``, the same
    /// for every row.
    ///
    /// Returns a dict of arrays: ``status`` (N,) int8 codes, names in
    /// ``ForceDistributor.STATUSES`` (0 solved, 1 almost_solved, 2 infeasible, 3 failed);
    /// ``cause`` (N,) int8 codes, names in ``ForceDistributor.CAUSES``, -1 where there is
    /// none; ``method`` (N,) int8 codes, names in ``ForceDistributor.METHODS``; ``forces`` (N,
    /// 6, 3), N (zero in rows not solved); ``torques`` (N, 6, 3), N.m, or ``None`` without
    /// ``jacobians``; ``objective`` (N,); ``iterations`` (N,) int64.
    ///
    /// Raises ``ValueError`` for bad shapes, and for bad values (NaN, ...) with the Rust
    /// message prefixed by ``"row r: "``, r the first bad row.
    #[pyo3(signature = (
        feet,
        stance,
        com,
        mass,
        jacobians = None,
        com_acceleration = None,
        momentum_rate = None,
        mu = None,
        f_min = None,
        f_max = None,
        torque_limit = None,
        weights = None,
        ground_normal = None,
    ), text_signature = "(self, feet, stance, com, mass, jacobians=None, \
        com_acceleration=(0.0, 0.0, 0.0), momentum_rate=(0.0, 0.0, 0.0), mu=None, f_min=None, \
        f_max=None, torque_limit=None, weights=None, ground_normal=None)")]
    #[allow(clippy::too_many_arguments)]
    fn solve_batch<'py>(
        &self,
        py: Python<'py>,
        feet: &Bound<'py, PyAny>,
        stance: &Bound<'py, PyAny>,
        com: &Bound<'py, PyAny>,
        mass: f64,
        jacobians: Option<&Bound<'py, PyAny>>,
        com_acceleration: Option<&Bound<'py, PyAny>>,
        momentum_rate: Option<&Bound<'py, PyAny>>,
        mu: Option<f64>,
        f_min: Option<f64>,
        f_max: Option<f64>,
        torque_limit: Option<&Bound<'py, PyAny>>,
        weights: Option<&Bound<'py, PyAny>>,
        ground_normal: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let limits = self.limits(mu, f_min, f_max, torque_limit, weights, ground_normal)?;
        let (feet, _) = Input::with_shape(feet, "feet", &[&[N, Some(NUM_LEGS), Some(3)]])?;
        let n = feet.shape()[0];
        let (stance, stance_rows) = batch_arg(stance, "stance", &[NUM_LEGS], n, true)?;
        let (com, com_rows) = batch_arg(com, "com", &[3], n, true)?;
        let jacobians = match jacobians {
            Some(j) => Some(batch_arg(j, "jacobians", &[NUM_LEGS, 3, 3], n, false)?.0),
            None if limits.needs_jacobians() => return Err(no_jacobians()),
            None => None,
        };
        let optional = |obj: Option<&Bound<'py, PyAny>>, name| match obj {
            Some(obj) => batch_arg(obj, name, &[3], n, true),
            None => Input::new(
                &Array1::<f64>::zeros(3).into_pyarray(py).into_any(),
                name,
                "(3,)",
            )
            .map(|i| (i, false)),
        };
        let (acceleration, acceleration_rows) = optional(com_acceleration, "com_acceleration")?;
        let (momentum, momentum_rows) = optional(momentum_rate, "momentum_rate")?;
        let (fd, sd, cd) = (feet.data()?, stance.data()?, com.data()?);
        let jd = jacobians.as_ref().map(Input::data).transpose()?;
        let (ad, md) = (acceleration.data()?, momentum.data()?);
        let size = 3 * NUM_LEGS;
        let mut forces = vec![0.0; n * size];
        let mut torques = vec![0.0; if jd.is_some() { n * size } else { 0 }];
        let mut objective = vec![0.0; n];
        let mut iterations = vec![0i64; n];
        let mut status = vec![0i8; n];
        let mut cause = vec![-1i8; n];
        let mut method = vec![0i8; n];
        let inner = &self.inner;
        py.detach(|| -> Result<(), String> {
            let mut distributor = lock(inner);
            for r in 0..n {
                let at = |e: &dyn std::fmt::Display| format!("row {r}: {e}");
                let stance =
                    stance_row(row_of(sd, stance_rows, r, NUM_LEGS)).map_err(|e| at(&e))?;
                let request = Self::request(
                    &limits,
                    stance,
                    six_vectors(&fd[size * r..size * (r + 1)]),
                    jd.map_or([Matrix3::zeros(); NUM_LEGS], |jd| {
                        matrices(&jd[9 * NUM_LEGS * r..9 * NUM_LEGS * (r + 1)])
                    }),
                    Vector3::from_column_slice(row_of(cd, com_rows, r, 3)),
                    mass,
                    Vector3::from_column_slice(row_of(ad, acceleration_rows, r, 3)),
                    Vector3::from_column_slice(row_of(md, momentum_rows, r, 3)),
                );
                let s = distributor.solve(&request).map_err(|e| at(&e))?;
                for (k, f) in s.forces.iter().enumerate() {
                    forces[size * r + 3 * k..size * r + 3 * k + 3].copy_from_slice(f.as_slice());
                }
                if jd.is_some() {
                    for (k, t) in s.torques.iter().enumerate() {
                        torques[size * r + 3 * k..size * r + 3 * k + 3]
                            .copy_from_slice(t.as_slice());
                    }
                }
                objective[r] = s.objective;
                iterations[r] = i64::from(s.iterations);
                status[r] = status_code(&s.status) as i8;
                cause[r] = cause_of(&s.status).map_or(-1, |(code, _)| code as i8);
                method[r] = method_code(s.method) as i8;
            }
            Ok(())
        })
        .map_err(value_error)?;
        let shaped = |values: Vec<f64>| -> PyResult<Bound<'py, PyAny>> {
            Ok(ArrayD::from_shape_vec(IxDyn(&[n, NUM_LEGS, 3]), values)
                .map_err(value_error)?
                .into_pyarray(py)
                .into_any())
        };
        let codes = |values: Vec<i8>| Array1::from(values).into_pyarray(py).into_any();
        let torques = if jd.is_some() {
            shaped(torques)?
        } else {
            py.None().into_bound(py)
        };
        dict(
            py,
            &[
                ("status", codes(status)),
                ("cause", codes(cause)),
                ("method", codes(method)),
                ("forces", shaped(forces)?),
                ("torques", torques),
                (
                    "objective",
                    Array1::from(objective).into_pyarray(py).into_any(),
                ),
                (
                    "iterations",
                    Array1::from(iterations).into_pyarray(py).into_any(),
                ),
            ],
        )
    }

    /// Pickle (and ``copy``) support: the constructor's arguments that build this
    /// distributor again.
    fn __getnewargs_ex__<'py>(slf: &Bound<'py, Self>) -> PyResult<((), Bound<'py, PyDict>)> {
        let py = slf.py();
        let this = slf.get();
        let kwargs = this.settings(py)?;
        for key in [
            "friction",
            "objective",
            "mu",
            "f_min",
            "f_max",
            "torque_limit",
            "weights",
        ] {
            kwargs.set_item(key, slf.getattr(key)?)?;
        }
        if let Objective::JointTorque { regularization } = this.defaults.objective {
            kwargs.set_item("regularization", regularization)?;
        }
        Ok(((), kwargs))
    }

    fn __repr__(&self) -> String {
        let mut text = format!(
            "ForceDistributor(friction='{}', objective='{}', mu={}, f_min={}",
            self.friction(),
            self.objective(),
            self.defaults.mu,
            self.defaults.f_min
        );
        if let Some(max) = self.defaults.f_max {
            text += &format!(", f_max={max}");
        }
        if self.defaults.torque_limits.is_some() {
            text += ", torque_limit=...";
        }
        text + ")"
    }
}
