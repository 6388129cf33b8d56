//! `Robot`: the robot model of [`hexapod_kin::Robot`] from its URDF, read-only, with its
//! kinematics (feet, inverse kinematics, Jacobians, body IK) on one configuration or a batch.

use std::path::PathBuf;

use hexapod_kin::{
    BodyPose, JointVector, KinError, LegId, LoadOptions, MassRepair, NUM_JOINTS, NUM_LEGS,
    Robot as KinRobot,
};
use nalgebra::Vector3;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn};
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;

use crate::common::convert::{
    FrameArg, Input, check_joint_vector, check_leg_angles, config_error, output, parse_leg,
    per_row, pose_from_slice, six_vectors, six_vectors_array, value_error, write_row_major,
};

/// The return type of the kinematics methods.
type Out<'py> = PyResult<Bound<'py, PyArrayDyn<f64>>>;

/// Any length (the batch axis) in a shape pattern.
const N: Option<usize> = None;

/// A hexapod robot model: six legs of three revolute joints (coxa, femur, tibia), compiled
/// from a URDF and validated, then read-only.
///
/// ``Robot()`` is the built-in PhantomX AX-12 (``assets/phantomx.urdf``); ``Robot.from_urdf``
/// and ``Robot.from_urdf_string`` read any hexapod's URDF as its authors publish it: any
/// names, fixed links merged, any joint frames and axes; ``describe()`` says how it was read.
///
/// Conventions: SI units (m, rad, kg, s), float64 numpy arrays. Legs are numbered as in the
/// paper, 1..6: 1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF. Joint vectors hold 18 angles leg-major
/// (leg 1 coxa, femur, tibia, then leg 2, ...). Frames (ROS REP 103, z up): ``"hip"`` is a
/// leg's hip frame (origin on the coxa axis, x along the leg's mounting direction), ``"body"``
/// the body frame (x forward, y left), ``"world"`` the world frame with the body at ``pose =
/// [x, y, z, roll, pitch, yaw]`` (m, rad; R = Rz(yaw) Ry(pitch) Rx(roll)).
///
/// Every method accepts one configuration or a batch with a leading axis of length N, and any
/// array-like convertible to float64. Errors (unreachable targets, joint limits, NaN, singular
/// Jacobians, bad shapes, legs or frames) raise ``ValueError``; batch errors start with
/// ``"row r: "``.
#[pyclass(frozen, module = "hexapod", name = "Robot")]
pub(crate) struct Robot {
    pub(crate) inner: KinRobot,
}

/// The load options of `Robot.from_urdf`'s keywords (`bounds`: bound_mass, bound_inertia,
/// inertia_from_geometry), shared by `from_urdf` and `from_urdf_string`.
fn load_options(
    foot_offset: Option<[f64; 3]>,
    feet: Option<std::collections::BTreeMap<String, [f64; 3]>>,
    continuous_limits: Option<[f64; 2]>,
    [bound_mass, bound_inertia, density]: [Option<f64>; 3],
    balance: bool,
) -> LoadOptions {
    LoadOptions {
        foot_offset,
        feet: feet.unwrap_or_default(),
        continuous_limits,
        repair: MassRepair {
            balance,
            bound_mass,
            bound_inertia,
            density,
        },
    }
}

/// The values of one joint-limit field for the 18 joints.
fn limits_array<'py>(
    py: Python<'py>,
    robot: &KinRobot,
    field: fn(&hexapod_kin::JointLimits) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    let values: Vec<f64> = robot
        .legs()
        .iter()
        .flat_map(|leg| leg.joints.iter().map(move |j| field(&j.limits)))
        .collect();
    Array1::from(values).into_pyarray(py)
}

#[pymethods]
impl Robot {
    /// The built-in PhantomX AX-12 model (``assets/phantomx.urdf``).
    #[new]
    fn new() -> Self {
        Self {
            inner: KinRobot::phantomx(),
        }
    }

    /// Reads and compiles a URDF file (``str`` or ``os.PathLike``): the body, six legs
    /// found and numbered, the feet, the mass properties checked.
    ///
    /// Options, each as ``walk``'s flag of the same name: ``foot_offset`` (3,) the foot point
    /// of every leg (m, in its last link's URDF frame); ``feet`` a dict of single legs' foot
    /// points by their last link's name; ``continuous_limits`` (lower, upper) rad to read
    /// continuous leg joints as revolute; the mass repairs ``balance_inertia``,
    /// ``bound_mass`` (kg), ``bound_inertia`` (kg.m^2), ``inertia_from_geometry`` (a density,
    /// kg/m^3). Raises ``hexapod.ConfigError`` (a ``ValueError``) with the loader's message
    /// when the file cannot be read or is not a hexapod it can read.
    #[staticmethod]
    #[pyo3(signature = (path, *, foot_offset = None, feet = None, continuous_limits = None,
        balance_inertia = false, bound_mass = None, bound_inertia = None,
        inertia_from_geometry = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "Python's keywords, one per load option"
    )]
    fn from_urdf(
        path: PathBuf,
        foot_offset: Option<[f64; 3]>,
        feet: Option<std::collections::BTreeMap<String, [f64; 3]>>,
        continuous_limits: Option<[f64; 2]>,
        balance_inertia: bool,
        bound_mass: Option<f64>,
        bound_inertia: Option<f64>,
        inertia_from_geometry: Option<f64>,
    ) -> PyResult<Self> {
        let options = load_options(
            foot_offset,
            feet,
            continuous_limits,
            [bound_mass, bound_inertia, inertia_from_geometry],
            balance_inertia,
        );
        KinRobot::from_urdf_file_with(&path, &options)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// Parses and compiles a URDF document given as text, with the options of
    /// ``Robot.from_urdf``. Raises ``hexapod.ConfigError`` (a ``ValueError``) with the loader's
    /// message when the text is not a hexapod it can read.
    #[staticmethod]
    #[pyo3(signature = (text, *, foot_offset = None, feet = None, continuous_limits = None,
        balance_inertia = false, bound_mass = None, bound_inertia = None,
        inertia_from_geometry = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "Python's keywords, one per load option"
    )]
    fn from_urdf_string(
        text: &str,
        foot_offset: Option<[f64; 3]>,
        feet: Option<std::collections::BTreeMap<String, [f64; 3]>>,
        continuous_limits: Option<[f64; 2]>,
        balance_inertia: bool,
        bound_mass: Option<f64>,
        bound_inertia: Option<f64>,
        inertia_from_geometry: Option<f64>,
    ) -> PyResult<Self> {
        let options = load_options(
            foot_offset,
            feet,
            continuous_limits,
            [bound_mass, bound_inertia, inertia_from_geometry],
            balance_inertia,
        );
        KinRobot::from_urdf_str_with(text, &options)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// How the URDF was read, in words (``str``): the body link, the six legs in order with
    /// their joints' names and roles, hips, lengths, feet and how each was found, masses and
    /// repairs, extra joints held fixed, merged links, warnings. What ``walk inspect`` prints.
    fn describe(&self) -> String {
        self.inner.describe()
    }

    /// The body's URDF link (``str``): the root, or the first link with mass under an empty
    /// root.
    #[getter]
    fn body_link(&self) -> String {
        self.inner.base().name.clone()
    }

    /// Each leg's foot point in its last link's (turned) frame, shape (6, 3), m; and see
    /// ``foot_sources``.
    #[getter]
    fn foot_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        six_vectors_array(
            py,
            &self
                .inner
                .legs()
                .each_ref()
                .map(|leg| leg.foot_origin.translation.vector),
        )
    }

    /// Each leg's foot contact sphere radius, shape (6,), m.
    #[getter]
    fn foot_radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let radii: Vec<f64> = self
            .inner
            .legs()
            .iter()
            .map(|leg| leg.foot_radius)
            .collect();
        Array1::from(radii).into_pyarray(py)
    }

    /// How each leg's foot was found (``list[str]``): a fixed frame, a sphere, a primitive's
    /// end, or given.
    #[getter]
    fn foot_sources(&self) -> Vec<String> {
        self.inner
            .legs()
            .iter()
            .map(|leg| leg.foot_source.to_string())
            .collect()
    }

    /// The moving joints that belong to no leg, held fixed at zero (``list[str]``).
    #[getter]
    fn extra_joints(&self) -> Vec<String> {
        self.inner.report().extra_joints.clone()
    }

    /// Each mass repair made (``list[str]``).
    #[getter]
    fn repairs(&self) -> Vec<String> {
        self.inner.report().repairs.clone()
    }

    /// What the loader guessed or noticed (``list[str]``).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.report().warnings.clone()
    }

    /// This robot carrying a payload: a point mass of ``mass`` kg (> 0) at ``com`` (3,) (m, body
    /// frame; default the body's origin) fixed to the body, merged into ``base_link``'s
    /// inertial (mass, centre, inertia by the parallel-axis theorem) and written into the new
    /// robot's ``urdf``. Raises ``ValueError`` for a mass that is not finite and > 0 or a
    /// centre more than 10 m away.
    #[pyo3(signature = (mass, com = None))]
    fn with_payload(&self, mass: f64, com: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let com = match com {
            Some(com) => {
                let (values, _) = Input::with_shape(com, "com", &[&[Some(3)]])?;
                let v = values.data()?;
                Vector3::new(v[0], v[1], v[2])
            }
            None => Vector3::zeros(),
        };
        self.inner
            .with_payload(mass, &com)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// This robot with every link's mass and inertia multiplied by ``factor`` (> 0).
    fn with_mass_scale(&self, factor: f64) -> PyResult<Self> {
        self.inner
            .with_mass_scale(factor)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// This robot with the URDF link ``link`` (one with mass: for the PhantomX
    /// ``"base_link"``, ``"legN_coxa"``, ``"legN_femur"``, ``"legN_tibia"``) of ``mass`` kg
    /// (> 0), its inertia scaled with it.
    fn with_link_mass(&self, link: &str, mass: f64) -> PyResult<Self> {
        self.inner
            .with_link_mass(link, mass)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// This robot with every joint's effort limit, the servo's stall torque, set to ``effort``
    /// N.m (> 0; the AX-12's is 1.5).
    fn with_joint_effort(&self, effort: f64) -> PyResult<Self> {
        self.inner
            .with_joint_effort(effort)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// The URDF robot name (``str``).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Mass of the body and all 18 leg links (``float``, kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// The 18 URDF joint names, leg-major, as the file names them (the PhantomX's
    /// ``leg1_coxa_joint``, ``leg1_femur_joint``, ``leg1_tibia_joint``, ``leg2_coxa_joint``,
    /// ...) (``list[str]``).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .legs()
            .iter()
            .flat_map(|leg| leg.joints.iter().map(|j| j.name.clone()))
            .collect()
    }

    /// Two-letter names of legs 1..6: ``["LF", "LM", "LR", "RR", "RM", "RF"]``.
    #[getter]
    fn leg_names(&self) -> Vec<&'static str> {
        LegId::ALL.iter().map(|leg| leg.short_name()).collect()
    }

    /// Origins of the six hip frames in the body frame, shape (6, 3), m.
    #[getter]
    fn hip_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        six_vectors_array(
            py,
            &self.inner.legs().each_ref().map(|leg| leg.hip_position),
        )
    }

    /// Mounting yaws of the six hip frames about the body z axis, shape (6,), rad.
    #[getter]
    fn hip_yaws<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let yaws: Vec<f64> = self.inner.legs().iter().map(|leg| leg.hip_yaw).collect();
        Array1::from(yaws).into_pyarray(py)
    }

    /// Segment lengths (coxa, femur, tibia) of the six legs, shape (6, 3), m.
    #[getter]
    fn lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let legs = self.inner.legs();
        Array2::from_shape_fn((NUM_LEGS, 3), |(i, k)| {
            let l = &legs[i].lengths;
            [l.coxa, l.femur, l.tibia][k]
        })
        .into_pyarray(py)
    }

    /// Lower joint limits, shape (18,), rad, leg-major.
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        limits_array(py, &self.inner, |l| l.lower)
    }

    /// Upper joint limits, shape (18,), rad, leg-major.
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        limits_array(py, &self.inner, |l| l.upper)
    }

    /// Actuator torque limits, shape (18,), N.m, leg-major.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        limits_array(py, &self.inner, |l| l.effort)
    }

    /// Actuator speed limits, shape (18,), rad/s, leg-major.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        limits_array(py, &self.inner, |l| l.velocity)
    }

    /// The URDF text the model was built from (``str``).
    #[getter]
    fn urdf(&self) -> &str {
        self.inner.urdf()
    }

    /// The standing pose: every leg at coxa 0, femur 0, tibia -pi/2 (femur level, tibia
    /// vertical). Shape (18,), rad.
    fn standing_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.standing_pose().as_slice().to_vec()).into_pyarray(py)
    }

    /// Forward kinematics of the whole robot: the six foot positions (m) for joint angles
    /// ``q`` (rad, leg-major).
    ///
    /// Shapes: q (18,) -> (6, 3); q (N, 18) -> (N, 6, 3). Row i of a result is leg i + 1.
    /// ``frame``: ``"body"`` (default), ``"hip"`` (each foot in its own hip frame) or
    /// ``"world"`` (with ``pose = [x, y, z, roll, pitch, yaw]``). Raises ``ValueError`` for
    /// non-finite angles.
    #[pyo3(signature = (q, frame = "body", pose = None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let frame = FrameArg::parse(frame, pose)?;
        let (q, form) = Input::with_shape(q, "q", &[&[Some(NUM_JOINTS)], &[N, Some(NUM_JOINTS)]])?;
        let (rows, _) = q.data()?.as_chunks::<NUM_JOINTS>();
        let robot = &self.inner;
        per_row(py, form == 1, rows.len(), &[NUM_LEGS, 3], |r, out| {
            check_joint_vector(&rows[r])?;
            let q = JointVector::from_column_slice(&rows[r]);
            for (o, f) in out
                .chunks_exact_mut(3)
                .zip(&robot.feet_positions(&q, frame.get()))
            {
                o.copy_from_slice(f.as_slice());
            }
            Ok(())
        })
    }

    /// Forward kinematics of one leg: the foot position (m) for its joint angles ``q`` =
    /// (coxa, femur, tibia) (rad).
    ///
    /// ``leg``: 1..6. Shapes: q (3,) -> (3,); q (N, 3) -> (N, 3). ``frame``: ``"hip"``
    /// (default), ``"body"`` or ``"world"`` (with ``pose``). Raises ``ValueError`` for
    /// non-finite angles.
    #[pyo3(signature = (leg, q, frame = "hip", pose = None))]
    fn leg_fk<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let frame = FrameArg::parse(frame, pose)?;
        let (q, form) = Input::with_shape(q, "q", &[&[Some(3)], &[N, Some(3)]])?;
        let (rows, _) = q.data()?.as_chunks::<3>();
        let robot = &self.inner;
        per_row(py, form == 1, rows.len(), &[3], |r, out| {
            check_leg_angles(leg, &rows[r])?;
            let foot = robot.foot_position(leg, &Vector3::from(rows[r]), frame.get());
            out.copy_from_slice(foot.as_slice());
            Ok(())
        })
    }

    /// Inverse kinematics of the whole robot: the 18 joint angles (rad, leg-major) that put
    /// the six feet at ``feet`` (m), on the knee-up branch of the real robot.
    ///
    /// Shapes: feet (6, 3) -> (18,); feet (N, 6, 3) -> (N, 18). Row i of ``feet`` is leg i + 1.
    /// ``frame``: ``"body"`` (default), ``"hip"`` (each foot in its own hip frame) or
    /// ``"world"`` (with ``pose``). Raises ``UnreachableError`` for targets out of reach,
    /// ``JointLimitError`` for solutions outside the joint limits (both ``ValueError``s, in a
    /// batch for the first failing row) and ``ValueError`` for non-finite targets. With
    /// ``on_error="mask"``, returns ``(q, ok)`` instead: ``ok`` (N,) bool (or a bool) says which
    /// rows have a solution, the others' ``q`` rows are NaN.
    #[pyo3(signature = (feet, frame = "body", pose = None, *, on_error = "raise"))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        feet: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
        on_error: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let frame = FrameArg::parse(frame, pose)?;
        let (feet, form) = Input::with_shape(
            feet,
            "feet",
            &[&[Some(NUM_LEGS), Some(3)], &[N, Some(NUM_LEGS), Some(3)]],
        )?;
        let (targets, _) = feet.data()?.as_chunks::<3>();
        let robot = &self.inner;
        match on_error {
            "raise" => {}
            "mask" => {
                let rows = targets.len() / NUM_LEGS;
                let (q, ok) = py.detach(|| {
                    let mut q = vec![f64::NAN; rows * NUM_JOINTS];
                    let mut ok = vec![false; rows];
                    for (r, row) in targets.chunks_exact(NUM_LEGS).enumerate() {
                        if let Ok(angles) = robot.ik(&six_vectors(row.as_flattened()), frame.get())
                        {
                            q[r * NUM_JOINTS..(r + 1) * NUM_JOINTS]
                                .copy_from_slice(angles.as_slice());
                            ok[r] = true;
                        }
                    }
                    (q, ok)
                });
                let batch = (form == 1).then_some(rows);
                let q = crate::common::arrays::array(py, batch, &[NUM_JOINTS], q)?;
                let ok = match batch {
                    Some(_) => crate::common::arrays::array(py, batch, &[], ok)?,
                    None => ok[0].into_bound_py_any(py)?,
                };
                return (q, ok).into_bound_py_any(py);
            }
            other => {
                return Err(value_error(format!(
                    "on_error must be 'raise' or 'mask', got '{other}'"
                )));
            }
        }
        let q = self.ik_raising(py, targets, form, &frame)?;
        Ok(q.into_any())
    }

    /// Inverse kinematics of one leg: the joint angles (coxa, femur, tibia; rad) that put its
    /// foot at ``target`` (m), on the knee-up branch.
    ///
    /// ``leg``: 1..6. Shapes: target (3,) -> (3,); target (N, 3) -> (N, 3). ``frame``:
    /// ``"hip"`` (default), ``"body"`` or ``"world"`` (with ``pose``). Raises ``ValueError``
    /// for non-finite targets, targets out of reach and solutions outside the joint limits;
    /// in a batch, for the first failing row.
    #[pyo3(signature = (leg, target, frame = "hip", pose = None))]
    fn leg_ik<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        target: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let frame = FrameArg::parse(frame, pose)?;
        let (target, form) = Input::with_shape(target, "target", &[&[Some(3)], &[N, Some(3)]])?;
        let (targets, _) = target.data()?.as_chunks::<3>();
        let robot = &self.inner;
        if form == 0 {
            output(py, &[3], false, |out| {
                let q = robot.leg_ik(leg, &Vector3::from(targets[0]), frame.get())?;
                out.copy_from_slice(q.as_slice());
                Ok(())
            })
        } else {
            output(py, &[targets.len(), 3], true, |out| {
                let (out, _) = out.as_chunks_mut::<3>();
                robot.leg_ik_batch(leg, targets, frame.get(), out)
            })
        }
    }

    /// Body inverse kinematics: the 18 joint angles (rad, leg-major) that hold the body at
    /// ``pose`` = [x, y, z, roll, pitch, yaw] (m, rad) with the six feet at ``feet_world`` (m,
    /// world frame) -- shifting and tilting the body with the feet planted.
    ///
    /// Shapes: pose (6,) and feet_world (6, 3) -> (18,); pose (N, 6) and/or feet_world
    /// (N, 6, 3) -> (N, 18), a single pose or single set of feet being used for every row.
    /// Raises ``ValueError`` as ``ik`` does; in a batch, for the first failing row.
    fn body_ik<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        feet_world: &Bound<'py, PyAny>,
    ) -> Out<'py> {
        let (pose, pose_form) = Input::with_shape(pose, "pose", &[&[Some(6)], &[N, Some(6)]])?;
        let (feet, feet_form) = Input::with_shape(
            feet_world,
            "feet_world",
            &[&[Some(NUM_LEGS), Some(3)], &[N, Some(NUM_LEGS), Some(3)]],
        )?;
        let (poses, _) = pose.data()?.as_chunks::<6>();
        let (targets, _) = feet.data()?.as_chunks::<3>();
        let robot = &self.inner;
        let one = |r: usize, out: &mut [f64]| -> Result<(), KinError> {
            let pose: BodyPose = pose_from_slice(&poses[if pose_form == 0 { 0 } else { r }])?;
            let row = if feet_form == 0 { 0 } else { r };
            let feet = six_vectors(targets[NUM_LEGS * row..].as_flattened());
            out.copy_from_slice(robot.body_ik(&pose, &feet)?.as_slice());
            Ok(())
        };
        let rows = match (pose_form, feet_form) {
            (0, 0) => 1,
            (1, 1) if poses.len() * NUM_LEGS != targets.len() => {
                return Err(value_error(format!(
                    "pose (N, 6) and feet_world (N, 6, 3) must have the same N, got {} and {}",
                    poses.len(),
                    targets.len() / NUM_LEGS
                )));
            }
            (1, _) => poses.len(),
            _ => targets.len() / NUM_LEGS,
        };
        per_row(
            py,
            pose_form == 1 || feet_form == 1,
            rows,
            &[NUM_JOINTS],
            one,
        )
    }

    /// Jacobian of one leg's foot position with respect to its joint angles ``q`` = (coxa,
    /// femur, tibia) (rad): column k is d foot / d q_k (m/rad), expressed in ``frame``; it maps
    /// joint rates to the foot's velocity relative to the body.
    ///
    /// ``leg``: 1..6. Shapes: q (3,) -> (3, 3); q (N, 3) -> (N, 3, 3). ``frame``: ``"hip"``
    /// (default), ``"body"`` or ``"world"`` (with ``pose``; rotates the axes only). Raises
    /// ``ValueError`` for non-finite angles.
    #[pyo3(signature = (leg, q, frame = "hip", pose = None))]
    fn leg_jacobian<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let frame = FrameArg::parse(frame, pose)?;
        let (q, form) = Input::with_shape(q, "q", &[&[Some(3)], &[N, Some(3)]])?;
        let (rows, _) = q.data()?.as_chunks::<3>();
        let robot = &self.inner;
        per_row(py, form == 1, rows.len(), &[3, 3], |r, out| {
            check_leg_angles(leg, &rows[r])?;
            write_row_major(
                &robot.leg_jacobian(leg, &Vector3::from(rows[r]), frame.get()),
                out,
            );
            Ok(())
        })
    }

    /// Jacobians of all six legs: entry i is leg i + 1's 3x3 Jacobian d foot / d (coxa, femur,
    /// tibia) (m/rad) at the joint angles ``q`` (rad, leg-major), expressed in ``frame``.
    ///
    /// Shapes: q (18,) -> (6, 3, 3); q (N, 18) -> (N, 6, 3, 3). ``frame``: ``"body"``
    /// (default), ``"hip"`` (each in its own hip frame) or ``"world"`` (with ``pose``). Raises
    /// ``ValueError`` for non-finite angles.
    #[pyo3(signature = (q, frame = "body", pose = None))]
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let frame = FrameArg::parse(frame, pose)?;
        let (q, form) = Input::with_shape(q, "q", &[&[Some(NUM_JOINTS)], &[N, Some(NUM_JOINTS)]])?;
        let (rows, _) = q.data()?.as_chunks::<NUM_JOINTS>();
        let robot = &self.inner;
        per_row(py, form == 1, rows.len(), &[NUM_LEGS, 3, 3], |r, out| {
            check_joint_vector(&rows[r])?;
            let (legs, _) = rows[r].as_chunks::<3>();
            for ((leg, q), o) in LegId::ALL.iter().zip(legs).zip(out.chunks_exact_mut(9)) {
                write_row_major(
                    &robot.leg_jacobian(*leg, &Vector3::from(*q), frame.get()),
                    o,
                );
            }
            Ok(())
        })
    }

    /// Joint rates (rad/s) of one leg at joint angles ``q`` (rad) that move its foot at
    /// ``foot_velocity`` (m/s, relative to the body, expressed in ``frame``): the solution of
    /// ``J dq = v``.
    ///
    /// ``leg``: 1..6. Shapes: q (3,) and foot_velocity (3,) -> (3,); q (N, 3) and
    /// foot_velocity (N, 3) -> (N, 3). ``frame``: ``"hip"`` (default), ``"body"`` or
    /// ``"world"`` (with ``pose``). Raises ``ValueError`` where the Jacobian is singular (foot
    /// on the coxa axis, knee straight or folded) and for non-finite input.
    #[pyo3(signature = (leg, q, foot_velocity, frame = "hip", pose = None))]
    fn leg_joint_rates<'py>(
        &self,
        py: Python<'py>,
        leg: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        foot_velocity: &Bound<'py, PyAny>,
        frame: &str,
        pose: Option<&Bound<'py, PyAny>>,
    ) -> Out<'py> {
        let leg = parse_leg(leg)?;
        let frame = FrameArg::parse(frame, pose)?;
        let (q, form) = Input::with_shape(q, "q", &[&[Some(3)], &[N, Some(3)]])?;
        let expected: &[Option<usize>] = if form == 0 {
            &[Some(3)]
        } else {
            &[Some(q.shape()[0]), Some(3)]
        };
        let (v, _) = Input::with_shape(foot_velocity, "foot_velocity", &[expected])?;
        let (angles, _) = q.data()?.as_chunks::<3>();
        let (velocities, _) = v.data()?.as_chunks::<3>();
        let robot = &self.inner;
        per_row(py, form == 1, angles.len(), &[3], |r, out| {
            let (q, v) = (Vector3::from(angles[r]), Vector3::from(velocities[r]));
            out.copy_from_slice(robot.leg_joint_rates(leg, &q, &v, frame.get())?.as_slice());
            Ok(())
        })
    }

    /// Pickle support: a robot is rebuilt from its URDF text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_urdf_string = slf.get_type().getattr("from_urdf_string")?;
        Ok((from_urdf_string, (slf.get().inner.urdf().to_owned(),)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name='{}', legs={NUM_LEGS}, joints={NUM_JOINTS}, total_mass={} kg)",
            self.inner.name(),
            self.inner.total_mass()
        )
    }
}

impl Robot {
    /// [`Robot::ik`] raising the first failing row's error.
    fn ik_raising<'py>(
        &self,
        py: Python<'py>,
        targets: &[[f64; 3]],
        form: usize,
        frame: &FrameArg,
    ) -> Out<'py> {
        let robot = &self.inner;
        if form == 0 {
            return output(py, &[NUM_JOINTS], false, |out| {
                let q = robot.ik(&six_vectors(targets.as_flattened()), frame.get())?;
                out.copy_from_slice(q.as_slice());
                Ok(())
            });
        }
        let rows = targets.len() / NUM_LEGS;
        output(py, &[rows, NUM_JOINTS], true, |out| {
            let (out, _) = out.as_chunks_mut::<3>();
            robot.ik_batch(targets, frame.get(), out)
        })
    }
}

/// The `robot` argument: the robot given, or the built-in PhantomX.
pub(crate) fn robot_or_default(robot: Option<PyRef<'_, Robot>>) -> KinRobot {
    robot.map_or_else(KinRobot::phantomx, |robot| robot.inner.clone())
}
