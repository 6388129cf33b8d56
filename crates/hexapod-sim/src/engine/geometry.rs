//! What both engines build the world from: the robot's collision shapes from its URDF and
//! where the robot stands, and the conversions between nalgebra (the workspace's types) and
//! glam (Rapier's and parry's).

use hexapod_kin::{Collision, Frame, NUM_LEGS, Robot, Shape};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

use crate::engine::SimError;

/// Clearance (m) between the feet and the ground when the robot is placed.
const PLACEMENT_CLEARANCE: f64 = 1e-4;

/// The quarter turn about x that takes a parry shape's y axis (its cylinders', capsules' and
/// heightfields' up) to z.
pub(crate) fn y_to_z() -> Pose {
    Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2))
}

/// A nalgebra vector as glam's.
pub(crate) fn to_vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A glam vector as nalgebra's.
pub(crate) fn from_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A nalgebra isometry as glam's pose.
pub(crate) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        to_vec(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A glam rotation as nalgebra's unit quaternion.
pub(crate) fn from_rotation(r: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z))
}

/// A glam pose as nalgebra's isometry.
pub(crate) fn from_pose(pose: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::from(from_vec(pose.translation)),
        from_rotation(pose.rotation),
    )
}

/// A [`SimError::Geometry`] of `link` (if one is at fault): `reason`.
pub(crate) fn geometry(link: Option<&str>, reason: impl Into<String>) -> SimError {
    SimError::Geometry {
        link: link.map(str::to_owned),
        reason: reason.into(),
    }
}

/// The parry shape of a collision primitive, and its pose in the link frame; `None` for a
/// mesh (the caller decides what stands for it).
fn primitive(collision: &Collision) -> Option<(Pose, SharedShape)> {
    let pose = to_pose(&collision.origin);
    match collision.shape {
        Shape::Box { size } => Some((
            pose,
            SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
        )),
        Shape::Sphere { radius } => Some((pose, SharedShape::ball(radius))),
        // URDF cylinders and capsules run along z, parry's along y.
        Shape::Cylinder { radius, length } => {
            Some((pose * y_to_z(), SharedShape::cylinder(length / 2.0, radius)))
        }
        Shape::Capsule { radius, length } => Some((
            pose * y_to_z(),
            SharedShape::capsule_y(length / 2.0, radius),
        )),
        Shape::Mesh { .. } => None,
    }
}

/// The body's contact shapes: its collision primitives; if it has none (only meshes, or no
/// collision at all), the convex hull of its hips thickened by a tenth of their mean distance
/// from the body origin above and below (the robot's report says so).
fn body_shapes(robot: &Robot) -> Result<Vec<(Pose, SharedShape)>, SimError> {
    let shapes: Vec<_> = robot
        .base()
        .collisions
        .iter()
        .filter_map(primitive)
        .collect();
    if !shapes.is_empty() {
        return Ok(shapes);
    }
    let hips: Vec<Vector3<f64>> = robot.legs().iter().map(|leg| leg.hip_position).collect();
    let radius = hips.iter().map(|h| h.xy().norm()).sum::<f64>() / hips.len() as f64;
    let points: Vec<Vector> = hips
        .iter()
        .flat_map(|h| [-0.1, 0.1].map(|dz| to_vec(&(h + Vector3::z() * (dz * radius)))))
        .collect();
    SharedShape::convex_hull(&points)
        .map(|hull| vec![(Pose::IDENTITY, hull)])
        .ok_or_else(|| geometry(Some(&robot.base().name), "the hips span no volume"))
}

/// The robot's collision shapes, read from its URDF once for both engines.
pub(crate) struct RobotShapes {
    /// Each foot's sphere and its pose in the tibia frame, in [`hexapod_kin::LegId::ALL`]
    /// order.
    pub(crate) feet: [(Pose, SharedShape); NUM_LEGS],
    /// The body's shapes and their poses in the base frame.
    pub(crate) body: Vec<(Pose, SharedShape)>,
    /// Height (m) of the base origin above the highest ground under the standing robot, so
    /// that its lowest foot is [`PLACEMENT_CLEARANCE`] clear of it.
    pub(crate) standing_height: f64,
    /// The largest horizontal distance (m) of a foot from the base origin in the standing
    /// pose: the radius of the disc the robot stands over.
    pub(crate) reach: f64,
}

impl RobotShapes {
    /// The shapes of `robot`: each foot a sphere of its radius on its foot point.
    pub(crate) fn new(robot: &Robot) -> Result<Self, SimError> {
        let feet_body = robot.feet_positions(&robot.standing_pose(), Frame::Body);
        let lowest_foot = robot
            .legs()
            .iter()
            .map(|leg| feet_body[leg.id.index()].z - leg.foot_radius)
            .fold(f64::INFINITY, f64::min);
        let feet = robot.legs().each_ref().map(|leg| {
            (
                to_pose(&leg.foot_origin),
                SharedShape::ball(leg.foot_radius),
            )
        });
        Ok(Self {
            feet,
            body: body_shapes(robot)?,
            standing_height: PLACEMENT_CLEARANCE - lowest_foot,
            reach: feet_body.iter().map(|f| f.xy().norm()).fold(0.0, f64::max),
        })
    }
}
