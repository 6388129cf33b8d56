//! The legs: found as the chains of revolute joints that leave the body, numbered by their
//! hips' azimuth, each joint frame turned so that its axis is `+z`, and the structure of the
//! closed form read from the geometry at zero angles.

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::tree::{Group, MovingJoint, Tree, read_axis};
use crate::{AngleMap, JointLimits, LegLengths, UrdfError};

/// Joints in each leg.
pub(crate) const LEG_JOINTS: usize = 3;

/// Tolerance (rad, or m relative to the leg's size) within which the closed form's structure
/// counts as exact: axes parallel or at right angles, offsets that vanish.
pub const STRUCTURE_TOLERANCE: f64 = 1e-12;

/// Tolerance (rad) within which the closed form is used as the inverse kinematics' first
/// guess, polished on the exact chain (published files round their angles: 4.7123 for
/// 3 pi / 2 is 9e-5 off). Beyond it a leg is not solved.
pub const APPROXIMATE_STRUCTURE_TOLERANCE: f64 = 0.1;

/// The largest angle (rad) between a coxa axis and the body's vertical: 30 degrees.
pub const MAX_COXA_TILT: f64 = PI / 6.0;

/// One chain of moving joints from the body to a leaf, with the rigid group each moves.
pub(crate) struct Chain<'a> {
    pub(crate) joints: Vec<MovingJoint<'a>>,
    pub(crate) groups: Vec<Group<'a>>,
}

impl Chain<'_> {
    /// The name of the chain's first joint.
    pub(crate) fn name(&self) -> &str {
        &self.joints[0].joint.name
    }
}

/// Follows the chain that starts at `first`, refusing a branch.
pub(crate) fn follow<'a>(tree: &Tree<'a>, first: MovingJoint<'a>) -> Result<Chain<'a>, UrdfError> {
    let mut chain = Chain {
        joints: Vec::new(),
        groups: Vec::new(),
    };
    let mut next = Some(first);
    while let Some(joint) = next.take() {
        let mut group = tree.group(&joint.joint.child.link, &[])?;
        chain.joints.push(joint);
        match group.moving.len() {
            0 => {}
            1 => next = group.moving.pop(),
            _ => {
                return Err(UrdfError::BranchingLeg {
                    link: group.link.to_owned(),
                    joints: group.moving.iter().map(|m| m.joint.name.clone()).collect(),
                });
            }
        }
        chain.groups.push(group);
    }
    Ok(chain)
}

/// Sorts the six legs by the azimuth of their hips (the first joint's origin) about the
/// centre of the hips, counter-clockwise from the body's front (+x): leg 1 is the first
/// at or left of straight ahead, so the order is LF, LM, LR, RR, RM, RF.
pub(crate) fn order_legs(chains: &mut [Chain<'_>]) -> Vec<f64> {
    let hips: Vec<Vector3<f64>> = chains
        .iter()
        .map(|c| c.joints[0].origin.translation.vector)
        .collect();
    let centre = hips.iter().sum::<Vector3<f64>>() / hips.len() as f64;
    let azimuth = |hip: &Vector3<f64>| {
        let a = (hip.y - centre.y).atan2(hip.x - centre.x);
        if a < -1e-9 { a + TAU } else { a.max(0.0) }
    };
    chains.sort_by(|a, b| {
        let (ha, hb) = (
            a.joints[0].origin.translation.vector,
            b.joints[0].origin.translation.vector,
        );
        azimuth(&ha).total_cmp(&azimuth(&hb))
    });
    chains
        .iter()
        .map(|c| azimuth(&c.joints[0].origin.translation.vector))
        .collect()
}

/// A leg in the toolkit's frames: each joint frame turned so that its axis is `+z`.
pub(crate) struct CanonicalLeg {
    /// Each joint's placement in the previous (turned) frame, the body's for the coxa.
    pub(crate) origins: [Isometry3<f64>; LEG_JOINTS],
    /// The turn from each link's URDF frame to its turned frame (`z` to the URDF axis).
    pub(crate) turns: [UnitQuaternion<f64>; LEG_JOINTS],
    /// Each joint's limits.
    pub(crate) limits: [JointLimits; LEG_JOINTS],
}

/// The rotation that takes `+z` to `axis` (unit): the identity for `+z`, a half turn about x
/// for `-z`, otherwise the shortest arc.
fn z_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    if *axis == Vector3::z() {
        UnitQuaternion::identity()
    } else if *axis == -Vector3::z() {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
    } else {
        UnitQuaternion::rotation_between(&Vector3::z(), axis)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI))
    }
}

/// The joints of a leg in turned frames, with their limits checked (revolute only).
/// A continuous joint is read as revolute within `continuous_limits` if given (noted in
/// `warnings`), and refused otherwise.
pub(crate) fn canonical(
    chain: &Chain<'_>,
    continuous_limits: Option<[f64; 2]>,
    warnings: &mut Vec<String>,
) -> Result<CanonicalLeg, UrdfError> {
    if chain.joints.len() != LEG_JOINTS {
        return Err(UrdfError::LegJointCount {
            first_joint: chain.name().to_owned(),
            joints: chain.joints.iter().map(|j| j.joint.name.clone()).collect(),
        });
    }
    let mut origins = [Isometry3::identity(); LEG_JOINTS];
    let mut turns = [UnitQuaternion::identity(); LEG_JOINTS];
    let mut limits = [JointLimits {
        lower: 0.0,
        upper: 0.0,
        effort: 0.0,
        velocity: 0.0,
    }; LEG_JOINTS];
    let mut previous = UnitQuaternion::identity();
    for (k, moving) in chain.joints.iter().enumerate() {
        let joint = moving.joint;
        let continuous = joint.joint_type == urdf_rs::JointType::Continuous;
        if let (true, Some([lower, upper])) = (continuous, continuous_limits) {
            warnings.push(format!(
                "joint '{}' is continuous: read as revolute within [{lower}, {upper}] rad \
                 (continuous limits)",
                joint.name
            ));
        } else if joint.joint_type != urdf_rs::JointType::Revolute {
            return Err(UrdfError::WrongJointType {
                joint: joint.name.clone(),
                expected: if continuous {
                    "revolute (a continuous leg joint is read as revolute with --continuous-limits \
                     LOWER,UPPER)"
                } else {
                    "revolute"
                },
                found: format!("{:?}", joint.joint_type).to_lowercase(),
            });
        }
        let turn = z_to(&read_axis(joint)?);
        origins[k] = Isometry3::from_parts(Translation3::identity(), previous.inverse())
            * moving.origin
            * Isometry3::from_parts(Translation3::identity(), turn);
        turns[k] = turn;
        previous = turn;
        limits[k] = match (continuous, continuous_limits) {
            (true, Some([lower, upper])) => {
                let mut with_range = joint.clone();
                (with_range.limit.lower, with_range.limit.upper) = (lower, upper);
                read_limits(&with_range)?
            }
            _ => read_limits(joint)?,
        };
    }
    Ok(CanonicalLeg {
        origins,
        turns,
        limits,
    })
}

/// A revolute joint's limits: finite, `lower < upper`, effort and velocity > 0.
fn read_limits(joint: &urdf_rs::Joint) -> Result<JointLimits, UrdfError> {
    let l = &joint.limit;
    let finite = [l.lower, l.upper, l.effort, l.velocity]
        .iter()
        .all(|v| v.is_finite());
    if !finite || l.lower >= l.upper || l.effort <= 0.0 || l.velocity <= 0.0 {
        return Err(UrdfError::InvalidLimits {
            joint: joint.name.clone(),
            lower: l.lower,
            upper: l.upper,
            effort: l.effort,
            velocity: l.velocity,
        });
    }
    Ok(JointLimits {
        lower: l.lower,
        upper: l.upper,
        effort: l.effort,
        velocity: l.velocity,
    })
}

/// The closed form of a leg, read from its turned joint frames at zero angles.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Structure {
    /// The hip frame's origin in the body frame: on the coxa axis, at the femur axis' height.
    pub(crate) hip_position: Vector3<f64>,
    /// The hip frame's yaw (rad): its x axis points from the coxa axis out to the foot.
    pub(crate) hip_yaw: f64,
    pub(crate) lengths: LegLengths,
    pub(crate) angle_map: AngleMap,
    /// The foot's offset along the femur axis from the coxa axis' plane (m).
    pub(crate) lateral_offset: f64,
    /// Whether the closed form is exact (the axes have its structure within
    /// [`STRUCTURE_TOLERANCE`]) or only the first guess of the exact chain's.
    pub(crate) exact: bool,
    /// How far (rad) the axes are from the structure.
    pub(crate) deviation: f64,
}

/// The structure of the closed form for a leg of turned joint placements `origins` and foot
/// point `foot` (m, last link's turned frame): the coxa axis parallel to the body's z, the
/// femur axis at right angles to it, the tibia axis parallel to the femur's. `None` if the
/// leg does not have it.
pub(crate) fn structure(
    origins: &[Isometry3<f64>; LEG_JOINTS],
    foot: &Vector3<f64>,
) -> Option<Structure> {
    if let Some(dh) = dh_structure(origins, foot) {
        return Some(dh);
    }
    let f1 = origins[0];
    let f2 = f1 * origins[1];
    let f3 = f2 * origins[2];
    let axis = |f: &Isometry3<f64>| f.rotation * Vector3::z();
    let (a1, a2, a3) = (axis(&f1), axis(&f2), axis(&f3));
    let (o1, o2, o3) = (
        f1.translation.vector,
        f2.translation.vector,
        f3.translation.vector,
    );
    let foot = f3 * nalgebra::Point3::from(*foot);
    let size = (o2 - o1).norm() + (o3 - o2).norm() + (foot.coords - o3).norm();
    let off = a1
        .cross(&Vector3::z())
        .norm()
        .max(a2.z.abs())
        .max(a3.cross(&a2).norm());
    if off > APPROXIMATE_STRUCTURE_TOLERANCE {
        return None;
    }
    let exact = off <= STRUCTURE_TOLERANCE;
    let tol = STRUCTURE_TOLERANCE;
    let hip = Vector3::new(o1.x, o1.y, o2.z);
    let mut x = a2.cross(&Vector3::z()).normalize();
    if (foot.coords - hip).dot(&x) < 0.0 {
        x = -x;
    }
    let y = Vector3::z().cross(&x);
    let in_hip = |p: &Vector3<f64>| {
        let d = p - hip;
        Vector3::new(d.dot(&x), d.dot(&y), d.z)
    };
    let snap = |v: f64| if v.abs() <= tol * size { 0.0 } else { v };
    let sign = |a: &Vector3<f64>| if a.dot(&y) < 0.0 { 1.0 } else { -1.0 };
    let (p2, p3, pf) = (in_hip(&o2), in_hip(&o3), in_hip(&foot.coords));
    let coxa = snap(p2.x);
    let (fx, fz) = (p3.x - coxa, snap(p3.z));
    let (tx, tz) = (pf.x - p3.x, snap(pf.z - p3.z));
    let femur = fx.hypot(fz);
    let tibia = tx.hypot(tz);
    let offset2 = fz.atan2(fx);
    let offset3 = wrap(tz.atan2(tx) - offset2);
    Some(Structure {
        hip_position: hip,
        hip_yaw: x.y.atan2(x.x),
        lengths: LegLengths { coxa, femur, tibia },
        angle_map: AngleMap {
            sign: [if a1.z > 0.0 { 1.0 } else { -1.0 }, sign(&a2), sign(&a3)],
            offset: [0.0, offset2, offset3],
        },
        lateral_offset: snap(pf.y),
        exact,
        deviation: off,
    })
}

/// The paper's DH structure (Table 1), read exactly as written: the coxa placed by a yaw,
/// the femur by `(Lc, 0, 0)` and a quarter turn about x, the tibia by `(Lf, 0, 0)`, the foot
/// at `(Lt, 0, 0)`. The general reading gives the same to rounding; this one gives the
/// lengths and yaw exactly as the file has them.
fn dh_structure(origins: &[Isometry3<f64>; LEG_JOINTS], foot: &Vector3<f64>) -> Option<Structure> {
    let near = |a: f64, b: f64| (a - b).abs() <= STRUCTURE_TOLERANCE;
    let (roll, pitch, yaw) = origins[0].rotation.euler_angles();
    let quarter = UnitQuaternion::from_euler_angles(PI / 2.0, 0.0, 0.0);
    let is = |iso: &Isometry3<f64>, rotation: &UnitQuaternion<f64>| {
        let t = iso.translation.vector;
        near(t.y, 0.0)
            && near(t.z, 0.0)
            && t.x > STRUCTURE_TOLERANCE
            && (iso.rotation.to_rotation_matrix().into_inner()
                - rotation.to_rotation_matrix().into_inner())
            .norm()
                <= STRUCTURE_TOLERANCE
    };
    let dh = near(roll, 0.0)
        && near(pitch, 0.0)
        && is(&origins[1], &quarter)
        && is(&origins[2], &UnitQuaternion::identity())
        && near(foot.y, 0.0)
        && near(foot.z, 0.0)
        && foot.x > STRUCTURE_TOLERANCE;
    dh.then(|| Structure {
        hip_position: origins[0].translation.vector,
        hip_yaw: yaw,
        lengths: LegLengths {
            coxa: origins[1].translation.x,
            femur: origins[2].translation.x,
            tibia: foot.x,
        },
        angle_map: AngleMap::IDENTITY,
        lateral_offset: 0.0,
        exact: true,
        deviation: 0.0,
    })
}

/// `angle` (rad) in `[-pi, pi]`: less the nearest multiple of a full turn, as the inverse
/// kinematics' lanes wrap it.
pub(crate) fn wrap(angle: f64) -> f64 {
    angle - TAU * (angle * (1.0 / TAU)).round()
}

/// The angle (rad) between a coxa axis, in the body frame, and the body's vertical.
pub(crate) fn coxa_tilt(origins: &[Isometry3<f64>; LEG_JOINTS]) -> f64 {
    let axis = origins[0].rotation * Vector3::z();
    axis.z.abs().clamp(0.0, 1.0).acos()
}
