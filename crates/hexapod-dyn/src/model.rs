//! The dynamic model (built once from a [`Robot`]) and its workspace.

use hexapod_kin::{LegId, NUM_LEGS, Robot};
use nalgebra::{Isometry3, Quaternion, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

use crate::DynError;
use crate::crba::MassModel;
use crate::spatial::{Force, Motion, RigidInertia, Transform};

/// Size of a configuration: base position (3), base orientation quaternion (4), 18 joints.
pub const NQ: usize = 25;
/// Size of a velocity: base linear and angular velocity (6), 18 joint rates.
pub const NV: usize = 24;

/// Configuration `q` (dim [`NQ`]): world position of the base origin (m), base orientation
/// as a unit quaternion `(x, y, z, w)` (body to world), then the 18 joint angles (rad,
/// leg-major). The same layout as Pinocchio's free-flyer model.
pub type Configuration = SVector<f64, NQ>;
/// Velocity, acceleration or generalized force (dim [`NV`]): base linear then angular part in
/// the base frame (velocity of the base origin m/s and angular velocity rad/s; their spatial
/// time derivatives; or force N and moment N.m about the base origin), then the 18 joints
/// (rad/s, rad/s^2, N.m). The same layout as Pinocchio's free flyer.
pub type Tangent = SVector<f64, NV>;
/// Joint-space mass matrix (NV x NV), kg and kg.m^2.
pub type MassMatrix = SMatrix<f64, NV, NV>;

/// Standard gravity used by the paper's weight of 26 N for 2.65 kg (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// One leg of the dynamic model: joint placements and link inertias.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegModel {
    /// Placement of each joint frame in its parent link at zero angle (URDF `<origin>`).
    pub(crate) tree: [Transform; 3],
    /// Coxa, femur, tibia mass properties in their link (DH) frames.
    pub(crate) links: [RigidInertia; 3],
    /// Foot point in the tibia frame (m).
    pub(crate) foot: Vector3<f64>,
}

/// The dynamic model of the floating-base hexapod, built once from a [`Robot`] (its URDF) and
/// never changed: 19 rigid bodies (base, then coxa, femur, tibia of legs 1..6), revolute joints
/// about each joint frame's z axis, and gravity.
#[derive(Debug, Clone, PartialEq)]
pub struct DynModel {
    robot: Robot,
    pub(crate) base: RigidInertia,
    pub(crate) legs: [LegModel; NUM_LEGS],
    /// What the mass matrix reads, derived from `legs`. Boxed: its SIMD lanes are 64-byte
    /// aligned, and a model held where that alignment is not honoured (a PyO3 class, PyO3
    /// issue 3607) must still be sound.
    pub(crate) mass: Box<MassModel>,
    pub(crate) gravity: Vector3<f64>,
}

impl DynModel {
    /// The model of `robot`, with gravity `(0, 0, -GRAVITY)` in the world frame.
    pub fn new(robot: &Robot) -> Self {
        let rigid = |i: &hexapod_kin::Inertial| RigidInertia {
            mass: i.mass,
            com: i.com,
            inertia: i.inertia,
        };
        let legs = LegId::ALL.map(|id| {
            let leg = robot.leg(id);
            let links = leg.links.each_ref().map(|l| rigid(&l.inertial));
            LegModel {
                tree: leg
                    .joints
                    .each_ref()
                    .map(|j| Transform::from_isometry(&j.origin)),
                links,
                foot: leg.foot_origin.translation.vector,
            }
        });
        let base = rigid(&robot.base().inertial);
        Self {
            robot: robot.clone(),
            base,
            mass: Box::new(MassModel::new(&base, &legs)),
            legs,
            gravity: Vector3::new(0.0, 0.0, -GRAVITY),
        }
    }

    /// The same model with the links of every leg (coxa, femur, tibia) replaced by `links`.
    pub(crate) fn with_leg_links(&self, links: &[RigidInertia; 3]) -> Self {
        let mut model = self.clone();
        for leg in &mut model.legs {
            leg.links = *links;
        }
        model.mass = Box::new(MassModel::new(&model.base, &model.legs));
        model
    }

    /// The same model with another gravity vector (world frame, m/s^2); zero turns it off.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// Gravity in the world frame (m/s^2).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The kinematic model this was built from.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.robot.total_mass()
    }

    /// The neutral configuration: base at the origin, level, joints at zero.
    pub fn neutral(&self) -> Configuration {
        let mut q = Configuration::zeros();
        q[6] = 1.0;
        q
    }

    /// `q` with the base position `position` (m), orientation `rotation` and joint angles
    /// `joints` (rad, leg-major).
    pub fn configuration(
        position: &Vector3<f64>,
        rotation: &UnitQuaternion<f64>,
        joints: &hexapod_kin::JointVector,
    ) -> Configuration {
        let mut q = Configuration::zeros();
        q.fixed_rows_mut::<3>(0).copy_from(position);
        q.fixed_rows_mut::<4>(3).copy_from(&rotation.coords);
        q.fixed_rows_mut::<18>(7).copy_from(joints);
        q
    }

    /// The base's pose (base to world) in `q`, the inverse of [`DynModel::configuration`]:
    /// position `q[0..3]` (m), the quaternion `q[3..7]` (x y z w) normalized.
    pub fn base_pose(q: &Configuration) -> Isometry3<f64> {
        let (x, y, z, w) = (q[3], q[4], q[5], q[6]);
        Isometry3::from_parts(
            Translation3::new(q[0], q[1], q[2]),
            UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z)),
        )
    }

    /// Checks a configuration: finite, with a unit quaternion (to 1e-9).
    pub fn check_configuration(&self, q: &Configuration) -> Result<(), DynError> {
        check_configuration(q)
    }
}

/// [`DynModel::check_configuration`], which needs no model.
pub(crate) fn check_configuration(q: &Configuration) -> Result<(), DynError> {
    check_finite("configuration", q.as_slice())?;
    let norm = q.fixed_rows::<4>(3).norm();
    if (norm - 1.0).abs() > 1e-9 {
        return Err(DynError::NotUnitQuaternion { norm });
    }
    Ok(())
}

/// Checks that every value is finite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<(), DynError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(DynError::NonFinite {
            what,
            index,
            value: values[index],
        }),
    }
}

/// State of one leg body after a pass of the recursion.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyState {
    /// Pose of the body in its parent (joint placement times joint rotation).
    pub(crate) parent_to_body: Transform,
    /// Spatial velocity, body coordinates.
    pub(crate) velocity: Motion,
    /// Net spatial force the body receives from its parent joint, body coordinates.
    pub(crate) force: Force,
}

impl Default for BodyState {
    fn default() -> Self {
        Self {
            parent_to_body: Transform::identity(),
            velocity: Motion::default(),
            force: Force::default(),
        }
    }
}

/// Work buffers and results of the algorithms, sized once for a [`DynModel`] (model and data
/// apart, as Pinocchio's Model/Data): reuse one `DynData` across calls, nothing allocates.
#[derive(Debug, Clone)]
pub struct DynData {
    pub(crate) legs: [[BodyState; 3]; NUM_LEGS],
    /// Generalized forces of the last [`crate::rnea`] call (dim NV).
    pub tau: Tangent,
    /// Mass matrix of the last [`crate::crba`] call (NV x NV, symmetric).
    pub mass_matrix: MassMatrix,
    /// Accelerations of the last [`crate::forward_dynamics`] call (dim NV).
    pub acceleration: Tangent,
}

impl DynData {
    /// Buffers for `model`.
    pub fn new(_model: &DynModel) -> Self {
        Self {
            legs: [[BodyState::default(); 3]; NUM_LEGS],
            tau: Tangent::zeros(),
            mass_matrix: MassMatrix::zeros(),
            acceleration: Tangent::zeros(),
        }
    }
}
