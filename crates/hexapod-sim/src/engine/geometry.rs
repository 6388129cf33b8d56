//! What both engines build the world from: the robot's collision shapes from its URDF and
//! where the robot stands, and the conversions between nalgebra (the workspace's types) and
//! glam (Rapier's and parry's).

use hexapod_kin::{Frame, NUM_LEGS, Robot};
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

/// The collision shapes of `link` in the URDF, with their poses in the link frame.
pub(crate) fn link_shapes(
    urdf: &urdf_rs::Robot,
    link: &str,
) -> Result<Vec<(Pose, SharedShape)>, SimError> {
    let Some(link) = urdf.links.iter().find(|l| l.name == link) else {
        return Err(geometry(Some(link), "not in the URDF"));
    };
    link.collision
        .iter()
        .map(|c| {
            let [x, y, z] = *c.origin.xyz;
            let [roll, pitch, yaw] = *c.origin.rpy;
            let pose = to_pose(&Isometry3::new(
                Vector3::new(x, y, z),
                nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw).scaled_axis(),
            ));
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
                }
                urdf_rs::Geometry::Sphere { radius } => SharedShape::ball(*radius),
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    // URDF cylinders run along z, parry's along y.
                    return Ok((
                        pose * y_to_z(),
                        SharedShape::cylinder(length / 2.0, *radius),
                    ));
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    return Ok((
                        pose * y_to_z(),
                        SharedShape::capsule_y(length / 2.0, *radius),
                    ));
                }
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    return Err(geometry(
                        Some(&link.name),
                        format!(
                            "mesh collision geometry ({filename}) is not supported; use boxes, \
                             spheres, cylinders or capsules"
                        ),
                    ));
                }
            };
            Ok((pose, shape))
        })
        .collect()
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
    /// The shapes of `robot`, from its URDF `urdf`; a foot must have exactly one collision
    /// shape.
    pub(crate) fn new(robot: &Robot, urdf: &urdf_rs::Robot) -> Result<Self, SimError> {
        let feet_body = robot.feet_positions(&robot.standing_pose(), Frame::Body);
        let mut lowest_foot = f64::INFINITY;
        let mut feet = Vec::with_capacity(NUM_LEGS);
        for leg in robot.legs() {
            let shapes = link_shapes(urdf, &leg.foot_name)?;
            let [(pose, shape)] = <[_; 1]>::try_from(shapes).map_err(|shapes| {
                geometry(
                    Some(&leg.foot_name),
                    format!("{} collision shapes where one is needed", shapes.len()),
                )
            })?;
            let aabb = shape.compute_aabb(&pose);
            lowest_foot = lowest_foot.min(feet_body[leg.id.index()].z + aabb.mins.z);
            feet.push((to_pose(&leg.foot_origin) * pose, shape));
        }
        let feet = feet
            .try_into()
            .map_err(|_| geometry(None, "the robot does not have six feet"))?;
        Ok(Self {
            feet,
            body: link_shapes(urdf, &robot.base().name)?,
            standing_height: PLACEMENT_CLEARANCE - lowest_foot,
            reach: feet_body.iter().map(|f| f.xy().norm()).fold(0.0, f64::max),
        })
    }
}
