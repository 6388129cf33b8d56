//! The `Dynamics` class: Newton-Euler dynamics of the floating-base hexapod and of one leg with
//! its hip fixed ([`hexapod_dyn`]), with numpy arrays.

use std::fmt;
use std::sync::{Mutex, PoisonError};

use hexapod_dyn::{
    Configuration, DynData, DynError, DynModel, GRAVITY, NQ, NV, RodLeg, Tangent, centroidal, crba,
    foot_jacobian, forward_dynamics, integrate, leg_mass_matrix, leg_rnea, leg_terms,
    nonlinear_effects, rnea, rnea_with_foot_forces, rnea_with_foot_wrenches,
};
use hexapod_kin::{JointVector, LegId, NUM_JOINTS, NUM_LEGS};
use nalgebra::{SVector, UnitQuaternion, Vector3};
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::common::convert::{
    Input, dict, outputs, parse_leg, six_vectors, value_error, write_row_major,
};
use crate::kinematics::Robot;

/// The largest gravity magnitude (m/s^2) a model takes: about 100 g, beyond any planet a
/// robot walks on; larger ones overflow the dynamics of ordinary states.
const MAX_GRAVITY: f64 = 1000.0;

/// The return type of the single-array methods.
type Out<'py> = PyResult<Bound<'py, PyArrayDyn<f64>>>;

/// The arguments of `Dynamics(robot, gravity)`, for pickling.
type ConstructorArgs = (Robot, (f64, f64, f64));

/// `None` for the single form of a call, `Some(n)` for a batch of `n` rows.
type Rows = Option<usize>;

/// A dynamics error, with the batch row it happened in ("row r: ..." as the kinematics say).
struct RowError {
    row: Rows,
    error: DynError,
}

impl fmt::Display for RowError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.row {
            Some(row) => write!(f, "row {row}: {}", self.error),
            None => write!(f, "{}", self.error),
        }
    }
}

impl crate::common::convert::ToPyErr for RowError {
    fn to_py_err(self) -> PyErr {
        value_error(self)
    }
}

/// The leading input of a call: shape `tail` (single form) or `(N, *tail)` (batch of N).
fn leading<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    tail: &[usize],
) -> PyResult<(Input<'py>, Rows)> {
    let single: Vec<Option<usize>> = tail.iter().copied().map(Some).collect();
    let batch: Vec<Option<usize>> = std::iter::once(None)
        .chain(single.iter().copied())
        .collect();
    let (input, form) = Input::with_shape(obj, name, &[&single, &batch])?;
    let rows = (form == 1).then(|| input.shape()[0]);
    Ok((input, rows))
}

/// An input that follows the leading one: shape `tail` in the single form, `(n, *tail)` in a
/// batch of `n`.
fn following<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    tail: &[usize],
    rows: Rows,
) -> PyResult<Input<'py>> {
    let shape: Vec<Option<usize>> = rows.iter().chain(tail).copied().map(Some).collect();
    Ok(Input::with_shape(obj, name, &[&shape])?.0)
}

/// Row `r` of a C-ordered buffer of `D`-vectors.
fn row<const D: usize>(data: &[f64], r: usize) -> SVector<f64, D> {
    SVector::from_column_slice(&data[D * r..D * (r + 1)])
}

/// Checks that every value is finite, with the same error as hexapod-dyn's own checks.
fn finite(what: &'static str, values: &[f64]) -> Result<(), DynError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(DynError::NonFinite {
            what,
            index,
            value: values[index],
        }),
    }
}

/// The values of an optional input, if given.
fn data_of<'a>(input: &'a Option<Input<'_>>) -> PyResult<Option<&'a [f64]>> {
    input.as_ref().map(Input::data).transpose()
}

/// Newton-Euler dynamics of the floating-base hexapod (19 rigid bodies: the body and the
/// coxa, femur and tibia of six legs) and of one leg with its hip fixed, built from a
/// ``Robot`` (its URDF inertias) and then read-only.
///
/// Layouts are Pinocchio's free flyer: a configuration ``q`` has 25 entries (``nq``): the
/// world position of the body origin (m), the body orientation as a unit quaternion ``x, y,
/// z, w`` (body to world), then the 18 joint angles (rad, leg-major: leg 1 coxa, femur,
/// tibia, then leg 2, ...). A velocity ``v``, acceleration ``a`` or generalized force
/// ``tau`` has 24 entries (``nv``): the body's linear then angular part **in the body frame**
/// (velocity of the body origin m/s and angular velocity rad/s; their time derivatives
/// m/s^2 and rad/s^2 as Pinocchio's spatial acceleration; or force N and moment N.m about
/// the body origin), then the 18 joints (rad/s, rad/s^2, N.m). Foot forces are the ground's
/// forces on the robot at the six foot points, shape (6, 3), N, world frame, row i leg i + 1.
///
/// Every method accepts one state or a batch with a leading axis of length N (every array
/// argument then has that axis, with the same N); a batch runs in Rust without the GIL.
/// Legs are numbered 1..6 as in the paper. Errors (NaN or infinity, a quaternion whose
/// norm is not 1 to 1e-9, wrong shapes, legs out of 1..6, finite inputs so large that the
/// result overflows) raise ``ValueError``; batch errors start with ``"row r: "``.
#[pyclass(frozen, module = "hexapod", name = "Dynamics")]
pub(crate) struct Dynamics {
    model: DynModel,
    /// The workspace of the single-state calls (a batch makes its own).
    data: Mutex<DynData>,
}

impl Dynamics {
    /// Runs `one(row, data, outputs of the row)` for each row and returns the `K` arrays of
    /// per-row shapes `tails` (with a leading N for a batch). The single form uses the
    /// shared workspace with the GIL held; a batch, a workspace of its own without the GIL.
    fn run<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        rows: Rows,
        tails: [&[usize]; K],
        one: F,
    ) -> PyResult<[Bound<'py, PyArrayDyn<f64>>; K]>
    where
        F: Fn(usize, &mut DynData, [&mut [f64]; K]) -> Result<(), DynError> + Sync,
    {
        let shapes: [Vec<usize>; K] = tails.map(|t| rows.iter().chain(t).copied().collect());
        let sizes: [usize; K] = tails.map(|t| t.iter().product());
        let fill = |mut outs: [&mut [f64]; K], data: &mut DynData| -> Result<(), RowError> {
            for r in 0..rows.unwrap_or(1) {
                let mut k = 0;
                let chunks = outs.each_mut().map(|out| {
                    let size = sizes[k];
                    k += 1;
                    &mut out[size * r..size * (r + 1)]
                });
                let row_error = |error| RowError {
                    row: rows.map(|_| r),
                    error,
                };
                one(r, data, chunks).map_err(row_error)?;
                for (out, size) in outs.iter().zip(sizes) {
                    let values = &out[size * r..size * (r + 1)];
                    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                        let value = values[index];
                        return Err(row_error(DynError::Overflow { index, value }));
                    }
                }
            }
            Ok(())
        };
        let shapes = shapes.each_ref().map(Vec::as_slice);
        match rows {
            None => {
                let mut guard = self.data.lock().unwrap_or_else(PoisonError::into_inner);
                let data: &mut DynData = &mut guard;
                outputs(py, shapes, false, |outs| fill(outs, data))
            }
            Some(_) => outputs(py, shapes, true, |outs| {
                fill(outs, &mut DynData::new(&self.model))
            }),
        }
    }

    /// [`Dynamics::run`] with one output.
    fn run1<'py, F>(&self, py: Python<'py>, rows: Rows, tail: &[usize], one: F) -> Out<'py>
    where
        F: Fn(usize, &mut DynData, &mut [f64]) -> Result<(), DynError> + Sync,
    {
        let [out] = self.run(py, rows, [tail], |r, data, [out]| one(r, data, out))?;
        Ok(out)
    }
}

#[pymethods]
impl Dynamics {
    /// The dynamic model of ``robot`` (default: the built-in PhantomX, ``Robot()``) with
    /// ``gravity`` (3,), m/s^2, world frame (default ``(0, 0, -9.81)``, also for ``None``; zeros
    /// turn it off).
    ///
    /// Raises ``ValueError`` if gravity is not 3 finite numbers of magnitude at most 1000
    /// m/s^2.
    #[new]
    #[pyo3(
        signature = (robot = None, gravity = None),
        text_signature = "(robot=None, gravity=(0.0, 0.0, -9.81))"
    )]
    fn new(robot: Option<PyRef<'_, Robot>>, gravity: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let gravity = match gravity {
            None => Vector3::new(0.0, 0.0, -GRAVITY),
            Some(g) => {
                let (g, _) = Input::with_shape(g, "gravity", &[&[Some(3)]])?;
                let g = g.data()?;
                finite("gravity", g).map_err(value_error)?;
                let norm = g.iter().fold(0.0_f64, |norm, v| norm.hypot(*v));
                if norm > MAX_GRAVITY {
                    return Err(value_error(format!(
                        "gravity has magnitude {norm} m/s^2: allowed is at most {MAX_GRAVITY} \
                         m/s^2 (about 100 g)"
                    )));
                }
                Vector3::from_column_slice(g)
            }
        };
        let robot = match robot {
            Some(robot) => robot.inner.clone(),
            None => hexapod_kin::Robot::phantomx(),
        };
        let model = DynModel::new(&robot).with_gravity(gravity);
        let data = Mutex::new(DynData::new(&model));
        Ok(Self { model, data })
    }

    /// Size of a configuration ``q`` (25): position (3), quaternion x y z w (4), joints (18).
    #[getter]
    fn nq(&self) -> usize {
        NQ
    }

    /// Size of a velocity, acceleration or generalized force (24): body linear and angular
    /// part (6, body frame), joints (18).
    #[getter]
    fn nv(&self) -> usize {
        NV
    }

    /// Mass of the body and all 18 leg links (``float``, kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Gravity, shape (3,), m/s^2, world frame.
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.model.gravity().as_slice().to_vec()).into_pyarray(py)
    }

    /// The kinematic model this was built from (a ``Robot``; a new copy at each access).
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.model.robot().clone(),
        }
    }

    /// The neutral configuration: body at the world origin, level (quaternion ``(0, 0, 0,
    /// 1)``), joints at zero. Shape (25,).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.model.neutral().as_slice().to_vec()).into_pyarray(py)
    }

    /// The configuration ``q`` with the body origin at ``position`` (m, world frame), the body
    /// orientation ``rpy`` = [roll, pitch, yaw] (rad, ROS: R = Rz(yaw) Ry(pitch) Rx(roll),
    /// turned into the quaternion x y z w) and the joint angles ``joints`` (rad, leg-major).
    ///
    /// Shapes: position (3,), rpy (3,), joints (18,) -> (25,); position (N, 3), rpy (N, 3),
    /// joints (N, 18) -> (N, 25). Raises ``ValueError`` for non-finite input.
    fn configuration<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        rpy: &Bound<'py, PyAny>,
        joints: &Bound<'py, PyAny>,
    ) -> Out<'py> {
        let (position, rows) = leading(position, "position", &[3])?;
        let rpy = following(rpy, "rpy", &[3], rows)?;
        let joints = following(joints, "joints", &[NUM_JOINTS], rows)?;
        let (p, e, j) = (position.data()?, rpy.data()?, joints.data()?);
        self.run1(py, rows, &[NQ], |r, _, out| {
            let (p, e, j) = (row::<3>(p, r), row::<3>(e, r), row::<NUM_JOINTS>(j, r));
            let j: JointVector = j;
            finite("position", p.as_slice())?;
            finite("rpy", e.as_slice())?;
            finite("joints", j.as_slice())?;
            let rotation = UnitQuaternion::from_euler_angles(e[0], e[1], e[2]);
            let q = DynModel::configuration(&p, &rotation, &j);
            out.copy_from_slice(q.as_slice());
            Ok(())
        })
    }

    /// Inverse dynamics (recursive Newton-Euler): the generalized forces ``tau = M(q) a +
    /// h(q, v) - sum_k J_k(q)^T F_k`` (body wrench N, N.m in the body frame about its origin,
    /// then the 18 joint torques N.m) that produce the acceleration ``a`` at configuration
    /// ``q`` and velocity ``v``, with gravity, and with the optional ``foot_forces`` F (the
    /// ground's forces on the robot at the feet, N, world frame) inside the recursion.
    /// ``foot_moments`` n (N.m, world axes) adds a moment on each tibia about its foot point,
    /// ``- sum_k J_wk^T n_k`` (``J_wk`` the tibia's angular-velocity Jacobian): for a force
    /// applied at a contact point ``c`` off the foot point ``p``, ``n = (c - p) x F``.
    ///
    /// Shapes: q (25,), v (24,), a (24,), foot_forces and foot_moments (6, 3) -> (24,);
    /// q (N, 25), v (N, 24), a (N, 24), foot_forces and foot_moments (N, 6, 3) -> (N, 24).
    #[pyo3(signature = (q, v, a, foot_forces = None, foot_moments = None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        foot_forces: Option<&Bound<'py, PyAny>>,
        foot_moments: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let v = following(v, "v", &[NV], rows)?;
        let a = following(a, "a", &[NV], rows)?;
        let feet = |obj: Option<&Bound<'py, PyAny>>, name| {
            obj.map(|f| following(f, name, &[NUM_LEGS, 3], rows))
                .transpose()
        };
        let (f, m) = (
            feet(foot_forces, "foot_forces")?,
            feet(foot_moments, "foot_moments")?,
        );
        let (qd, vd, ad) = (q.data()?, v.data()?, a.data()?);
        let (fd, md) = (data_of(&f)?, data_of(&m)?);
        let model = &self.model;
        self.run1(py, rows, &[NV], |r, data, out| {
            let (q, v, a) = (row::<NQ>(qd, r), row::<NV>(vd, r), row::<NV>(ad, r));
            let at = 3 * NUM_LEGS * r;
            let tau = match (fd, md) {
                (None, None) => rnea(model, data, &q, &v, &a)?,
                (Some(fd), None) => {
                    rnea_with_foot_forces(model, data, &q, &v, &a, &six_vectors(&fd[at..]))?
                }
                (fd, Some(md)) => {
                    let forces =
                        fd.map_or([Vector3::zeros(); NUM_LEGS], |fd| six_vectors(&fd[at..]));
                    let moments = six_vectors(&md[at..]);
                    rnea_with_foot_wrenches(model, data, &q, &v, &a, &forces, &moments)?
                }
            };
            out.copy_from_slice(tau.as_slice());
            Ok(())
        })
    }

    /// The joint-space mass matrix ``M(q)`` (composite rigid bodies), symmetric positive
    /// definite, kg and kg.m^2; the body rows and columns in the body frame, linear then
    /// angular.
    ///
    /// Shapes: q (25,) -> (24, 24); q (N, 25) -> (N, 24, 24).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let qd = q.data()?;
        let model = &self.model;
        self.run1(py, rows, &[NV, NV], |r, data, out| {
            write_row_major(crba(model, data, &row::<NQ>(qd, r))?, out);
            Ok(())
        })
    }

    /// The nonlinear effects ``h(q, v)``: Coriolis, centrifugal and gravity forces, the
    /// inverse dynamics at zero acceleration (layout of ``tau``, N and N.m).
    ///
    /// Shapes: q (25,), v (24,) -> (24,); q (N, 25), v (N, 24) -> (N, 24).
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let v = following(v, "v", &[NV], rows)?;
        let (qd, vd) = (q.data()?, v.data()?);
        let model = &self.model;
        self.run1(py, rows, &[NV], |r, data, out| {
            let h = nonlinear_effects(model, data, &row::<NQ>(qd, r), &row::<NV>(vd, r))?;
            out.copy_from_slice(h.as_slice());
            Ok(())
        })
    }

    /// The generalized gravity forces ``g(q)``: the inverse dynamics at rest (layout of
    /// ``tau``, N and N.m).
    ///
    /// Shapes: q (25,) -> (24,); q (N, 25) -> (N, 24).
    fn gravity_forces<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let qd = q.data()?;
        let model = &self.model;
        self.run1(py, rows, &[NV], |r, data, out| {
            let g = hexapod_dyn::gravity(model, data, &row::<NQ>(qd, r))?;
            out.copy_from_slice(g.as_slice());
            Ok(())
        })
    }

    /// Forward dynamics: the acceleration ``a = M(q)^-1 (tau - h(q, v) + sum_k J_k(q)^T F_k)``
    /// (layout of ``v``, m/s^2 and rad/s^2) under the generalized forces ``tau`` (layout of
    /// ``rnea``'s result) and the optional ``foot_forces`` F (the ground's forces on the robot
    /// at the feet, N, world frame). Solved on the mass matrix's block structure (leg blocks,
    /// then the base on the 6x6 Schur complement).
    ///
    /// Shapes: q (25,), v (24,), tau (24,), foot_forces (6, 3) -> (24,); q (N, 25), v (N, 24),
    /// tau (N, 24), foot_forces (N, 6, 3) -> (N, 24).
    #[pyo3(signature = (q, v, tau, foot_forces = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        foot_forces: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let v = following(v, "v", &[NV], rows)?;
        let tau = following(tau, "tau", &[NV], rows)?;
        let f = foot_forces
            .map(|f| following(f, "foot_forces", &[NUM_LEGS, 3], rows))
            .transpose()?;
        let (qd, vd, td, fd) = (q.data()?, v.data()?, tau.data()?, data_of(&f)?);
        let model = &self.model;
        self.run1(py, rows, &[NV], |r, data, out| {
            let (q, v, tau) = (row::<NQ>(qd, r), row::<NV>(vd, r), row::<NV>(td, r));
            let forces = fd.map(|fd| six_vectors(&fd[3 * NUM_LEGS * r..]));
            let a = forward_dynamics(model, data, &q, &v, &tau, forces.as_ref())?;
            out.copy_from_slice(a.as_slice());
            Ok(())
        })
    }

    /// The configuration reached from ``q`` by moving at the constant velocity ``v`` for
    /// ``dt`` seconds: the body follows the exponential of its body-frame twist on SE(3) (the
    /// quaternion stays a unit quaternion), the joints move by ``v dt``. The same as
    /// Pinocchio's ``integrate(model, q, v * dt)``.
    ///
    /// Shapes: q (25,), v (24,) -> (25,); q (N, 25), v (N, 24) -> (N, 25); ``dt`` a float (s,
    /// may be negative). Raises ``ValueError`` for non-finite input and a non-unit
    /// quaternion in ``q``.
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        dt: f64,
    ) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let v = following(v, "v", &[NV], rows)?;
        finite("dt", &[dt]).map_err(value_error)?;
        let (qd, vd) = (q.data()?, v.data()?);
        self.run1(py, rows, &[NQ], |r, _, out| {
            let (q, v): (Configuration, Tangent) = (row::<NQ>(qd, r), row::<NV>(vd, r));
            out.copy_from_slice(integrate(&q, &v, dt)?.as_slice());
            Ok(())
        })
    }

    /// Jacobian of the world-frame velocity of the foot point of ``leg`` (1..6) with respect
    /// to the velocity ``v``: ``foot velocity (m/s, world) = J v``, shape (3, 24); the
    /// translational rows of Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian.
    ///
    /// Shapes: q (25,) -> (3, 24); q (N, 25) -> (N, 3, 24).
    fn foot_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        leg: &Bound<'py, PyAny>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let (q, rows) = leading(q, "q", &[NQ])?;
        let qd = q.data()?;
        let model = &self.model;
        self.run1(py, rows, &[3, NV], |r, _, out| {
            write_row_major(&foot_jacobian(model, &row::<NQ>(qd, r), leg)?, out);
            Ok(())
        })
    }

    /// The foot Jacobians of all six legs (entry i is leg i + 1's, as ``foot_jacobian``).
    ///
    /// Shapes: q (25,) -> (6, 3, 24); q (N, 25) -> (N, 6, 3, 24).
    fn foot_jacobians<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let qd = q.data()?;
        let model = &self.model;
        self.run1(py, rows, &[NUM_LEGS, 3, NV], |r, _, out| {
            let q = row::<NQ>(qd, r);
            for (leg, out) in LegId::ALL.iter().zip(out.chunks_exact_mut(3 * NV)) {
                write_row_major(&foot_jacobian(model, &q, *leg)?, out);
            }
            Ok(())
        })
    }

    /// Centroidal quantities at configuration ``q``, velocity ``v`` and acceleration ``a``,
    /// all in the world frame, as a dict: ``mass`` (float, kg), ``com`` (centre of mass, m),
    /// ``com_velocity`` (m/s), ``linear_momentum`` (kg.m/s), ``angular_momentum`` (about the
    /// centre of mass, kg.m^2/s), ``linear_momentum_rate`` (N: the net external force less
    /// gravity's) and ``angular_momentum_rate`` (about the centre of mass, N.m).
    ///
    /// Shapes: q (25,), v (24,), a (24,) -> each array (3,); q (N, 25), v (N, 24),
    /// a (N, 24) -> each array (N, 3) (``mass`` stays a float).
    fn centroidal<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q, rows) = leading(q, "q", &[NQ])?;
        let v = following(v, "v", &[NV], rows)?;
        let a = following(a, "a", &[NV], rows)?;
        let (qd, vd, ad) = (q.data()?, v.data()?, a.data()?);
        let model = &self.model;
        let arrays = self.run(py, rows, [&[3]; 6], |r, data, outs| {
            let (q, v, a) = (row::<NQ>(qd, r), row::<NV>(vd, r), row::<NV>(ad, r));
            let c = centroidal(model, data, &q, &v, &a)?;
            let values = [
                c.com,
                c.com_velocity,
                c.linear_momentum,
                c.angular_momentum,
                c.linear_momentum_rate,
                c.angular_momentum_rate,
            ];
            for (out, value) in outs.into_iter().zip(values) {
                out.copy_from_slice(value.as_slice());
            }
            Ok(())
        })?;
        let [
            com,
            com_velocity,
            linear,
            angular,
            linear_rate,
            angular_rate,
        ] = arrays.map(Bound::into_any);
        dict(
            py,
            &[
                (
                    "mass",
                    self.model.total_mass().into_pyobject(py)?.into_any(),
                ),
                ("com", com),
                ("com_velocity", com_velocity),
                ("linear_momentum", linear),
                ("angular_momentum", angular),
                ("linear_momentum_rate", linear_rate),
                ("angular_momentum_rate", angular_rate),
            ],
        )
    }

    /// Inverse dynamics of one leg with its hip fixed and the body level (the paper's
    /// setting, Eq. 10-11): the joint torques (N.m; coxa, femur, tibia) ``tau = M a + B [dq
    /// dq] + C [dq^2] + G - J^T F`` for angles ``q``, rates ``v`` and accelerations ``a``
    /// (rad, rad/s, rad/s^2), with the model's gravity (world axes = body axes) and
    /// ``foot_force`` F the ground's force on the foot (N, the leg's hip frame).
    ///
    /// ``leg``: 1..6. Shapes: q, v, a, foot_force (3,) -> (3,); (N, 3) -> (N, 3).
    #[pyo3(signature = (leg, q, v, a, foot_force = None))]
    fn leg_rnea<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        foot_force: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let (q, rows) = leading(q, "q", &[3])?;
        let v = following(v, "v", &[3], rows)?;
        let a = following(a, "a", &[3], rows)?;
        let f = foot_force
            .map(|f| following(f, "foot_force", &[3], rows))
            .transpose()?;
        let (qd, vd, ad, fd) = (q.data()?, v.data()?, a.data()?, data_of(&f)?);
        let model = &self.model;
        self.run1(py, rows, &[3], |r, _, out| {
            let (q, v, a) = (row::<3>(qd, r), row::<3>(vd, r), row::<3>(ad, r));
            let force = fd.map(|fd| row::<3>(fd, r));
            let tau = leg_rnea(model, leg, &q, &v, &a, force.as_ref())?;
            out.copy_from_slice(tau.as_slice());
            Ok(())
        })
    }

    /// Mass matrix of one leg with its hip fixed (the paper's ``M(Theta)`` of Eq. 10), kg.m^2,
    /// at angles ``q`` (rad; coxa, femur, tibia): the leg's 3x3 diagonal block of
    /// ``mass_matrix``.
    ///
    /// ``leg``: 1..6. Shapes: q (3,) -> (3, 3); q (N, 3) -> (N, 3, 3).
    fn leg_mass_matrix<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let (q, rows) = leading(q, "q", &[3])?;
        let qd = q.data()?;
        let model = &self.model;
        self.run1(py, rows, &[3, 3], |r, _, out| {
            write_row_major(&leg_mass_matrix(model, leg, &row::<3>(qd, r))?, out);
            Ok(())
        })
    }

    /// The terms of the paper's Eq. 10 for one leg with its hip fixed, ``tau = M ddq + B [dq1
    /// dq2, dq1 dq3, dq2 dq3] + C [dq1^2, dq2^2, dq3^2] + G``, computed from the model by the
    /// recursion at angles ``q`` (rad), as a dict: ``mass_matrix`` M (3, 3) kg.m^2,
    /// ``coriolis`` B (3, 3) and ``centrifugal`` C (3, 3) kg.m^2 (N.m s^2), ``gravity`` G (3,)
    /// N.m.
    ///
    /// ``leg``: 1..6. Shapes: q (3,) -> as above; q (N, 3) -> each with a leading N.
    fn leg_terms<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let leg = parse_leg(leg)?;
        let (q, rows) = leading(q, "q", &[3])?;
        let qd = q.data()?;
        let model = &self.model;
        let [m, b, c, g] =
            self.run(py, rows, [&[3, 3], &[3, 3], &[3, 3], &[3]], |r, _, outs| {
                let t = leg_terms(model, leg, &row::<3>(qd, r))?;
                let [m, b, c, g] = outs;
                write_row_major(&t.mass_matrix, m);
                write_row_major(&t.coriolis, b);
                write_row_major(&t.centrifugal, c);
                g.copy_from_slice(t.gravity.as_slice());
                Ok(())
            })?;
        dict(
            py,
            &[
                ("mass_matrix", m.into_any()),
                ("coriolis", b.into_any()),
                ("centrifugal", c.into_any()),
                ("gravity", g.into_any()),
            ],
        )
    }

    /// The paper's closed forms of ``M`` and ``G`` (Eq. 10) for one leg, under its
    /// simplifying assumptions (each link a rod with its centre of gravity at half its length
    /// on the link axis and a diagonal inertia in its DH frame), with this leg's lengths,
    /// masses and inertia diagonals and g = 9.81 m/s^2 (whatever this model's gravity), at
    /// angles ``q`` (rad; coxa, femur, tibia, in this package's convention).
    ///
    /// ``form``: ``"corrected"`` (default; as corrected in the errata, exact for the rods) or
    /// ``"printed"`` (as printed in the paper, whose m11 and m22 are wrong). Returns a dict:
    /// ``mass_matrix`` (3, 3) kg.m^2, ``gravity`` (3,) N.m, and the rod parameters
    /// ``lengths`` (3,) m, ``masses`` (3,) kg and ``inertias`` (3, 3) kg.m^2 (row j: Ixx, Iyy,
    /// Izz of link j about its centre, DH-frame axes).
    ///
    /// ``leg``: 1..6. Shapes: q (3,) -> as above; q (N, 3) -> mass_matrix (N, 3, 3) and
    /// gravity (N, 3) (the rod parameters do not depend on q).
    #[pyo3(signature = (leg, q, form = "corrected"))]
    fn paper_leg_terms<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        form: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let leg = parse_leg(leg)?;
        let closed_form = match form {
            "corrected" => RodLeg::corrected,
            "printed" => RodLeg::printed,
            _ => {
                return Err(value_error(format!(
                    "form must be 'corrected' or 'printed', got '{form}'"
                )));
            }
        };
        let (q, rows) = leading(q, "q", &[3])?;
        let qd = q.data()?;
        let rods = RodLeg::from_model(&self.model, leg);
        let [m, g] = self.run(py, rows, [&[3, 3], &[3]], |r, _, [m, g]| {
            let q = row::<3>(qd, r);
            finite("leg angles", q.as_slice())?;
            let (mass_matrix, gravity) = closed_form(&rods, &q);
            write_row_major(&mass_matrix, m);
            g.copy_from_slice(gravity.as_slice());
            Ok(())
        })?;
        let inertias: Vec<f64> = rods
            .inertias
            .iter()
            .flat_map(|i| i.iter().copied())
            .collect();
        let inertias = Array1::from(inertias)
            .into_shape_with_order((3, 3))
            .map_err(value_error)?;
        dict(
            py,
            &[
                ("mass_matrix", m.into_any()),
                ("gravity", g.into_any()),
                (
                    "lengths",
                    Array1::from(rods.lengths.to_vec())
                        .into_pyarray(py)
                        .into_any(),
                ),
                (
                    "masses",
                    Array1::from(rods.masses.to_vec())
                        .into_pyarray(py)
                        .into_any(),
                ),
                ("inertias", inertias.into_pyarray(py).into_any()),
            ],
        )
    }

    /// Pickle support: rebuilt from its robot and gravity.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, ConstructorArgs)> {
        let this = slf.get();
        let g = this.model.gravity();
        Ok((slf.get_type().into_any(), (this.robot(), (g.x, g.y, g.z))))
    }

    fn __repr__(&self) -> String {
        let g = self.model.gravity();
        format!(
            "Dynamics(robot='{}', nq={NQ}, nv={NV}, total_mass={} kg, gravity=({}, {}, {}) m/s^2)",
            self.model.robot().name(),
            self.model.total_mass(),
            g.x,
            g.y,
            g.z
        )
    }
}
