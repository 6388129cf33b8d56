//! The kinematics of a leg as the product of its joint transforms, for the legs whose closed
//! form is only approximate (axes a little off the structure, as published files with
//! rounded angles have): exact forward kinematics and Jacobian, and the inverse kinematics
//! as the approximate closed form polished by Newton's method on the exact chain.

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::{KinError, LegId};

/// Newton steps at most for the polish of the inverse kinematics.
const MAX_NEWTON_STEPS: usize = 25;

/// The polish stops when the foot is this close to its target, per metre of the leg (m/m).
const NEWTON_TOLERANCE: f64 = 1e-14;

/// A leg's exact chain, in its hip frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChainKinematics {
    /// Each joint's placement in the previous joint's frame (the first in the hip frame);
    /// every joint turns about its frame's z.
    placements: [Isometry3<f64>; 3],
    /// The foot point in the last joint's frame (m).
    foot: Vector3<f64>,
    /// The leg's size (m): the sum of its segments, for tolerances.
    size: f64,
}

/// The chain at joint angles `q`: each joint's origin and axis, and the foot, in the hip frame.
struct ChainPose {
    origins: [Vector3<f64>; 3],
    axes: [Vector3<f64>; 3],
    foot: Vector3<f64>,
}

impl ChainKinematics {
    /// The chain of turned joint placements `origins` (the first in the body frame) and foot
    /// point `foot` (last joint's frame), seen from the hip frame `hip` (in the body frame).
    pub(crate) fn new(
        hip: &Isometry3<f64>,
        origins: &[Isometry3<f64>; 3],
        foot: &Vector3<f64>,
    ) -> Self {
        let placements = [hip.inverse() * origins[0], origins[1], origins[2]];
        let size = origins[1].translation.vector.norm()
            + origins[2].translation.vector.norm()
            + foot.norm();
        Self {
            placements,
            foot: *foot,
            size,
        }
    }

    fn pose(&self, q: &Vector3<f64>) -> ChainPose {
        let mut frame = Isometry3::identity();
        let mut origins = [Vector3::zeros(); 3];
        let mut axes = [Vector3::zeros(); 3];
        for k in 0..3 {
            frame = frame
                * self.placements[k]
                * Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[k]),
                );
            origins[k] = frame.translation.vector;
            axes[k] = frame.rotation * Vector3::z();
        }
        ChainPose {
            origins,
            axes,
            foot: (frame * Point3::from(self.foot)).coords,
        }
    }

    /// The foot (m, hip frame) at joint angles `q` (rad).
    pub(crate) fn foot(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.pose(q).foot
    }

    /// The foot (m) and its Jacobian (m/rad), hip frame, at `q`.
    pub(crate) fn foot_and_jacobian(&self, q: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let pose = self.pose(q);
        (pose.foot, jacobian(&pose))
    }

    /// `q` polished from `seed` (rad) until the foot is at `target` (m, hip frame), by
    /// Newton's method on the exact chain; `None` if it does not converge (the target is out of
    /// reach, or the seed too far).
    pub(crate) fn polish(
        &self,
        target: &Vector3<f64>,
        seed: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        let mut q = *seed;
        for _ in 0..MAX_NEWTON_STEPS {
            let pose = self.pose(&q);
            let error = target - pose.foot;
            if error.norm() <= NEWTON_TOLERANCE * self.size {
                return Some(q);
            }
            q += jacobian(&pose).lu().solve(&error)?;
        }
        let error = (target - self.pose(&q).foot).norm();
        (error <= 1e3 * NEWTON_TOLERANCE * self.size).then_some(q)
    }

    /// The leg's normalized Jacobian determinant at `q`: `|det J| / normalizer`.
    pub(crate) fn measure(&self, q: &Vector3<f64>, normalizer: f64) -> f64 {
        jacobian(&self.pose(q)).determinant().abs() / normalizer
    }

    /// Joint rates and accelerations (rad/s, rad/s^2) at `q` for a foot velocity `v` and
    /// acceleration `a` (hip frame, relative to the body): `dq = J^-1 v`,
    /// `ddq = J^-1 (a - dJ dq)`, with `dJ dq` the chain's own: for each joint
    /// `(dz_k x (p - o_k) + z_k x (dp - do_k)) dq_k`, the axis turning with the joints before it.
    pub(crate) fn rates(
        &self,
        leg: LegId,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        a: &Vector3<f64>,
        normalizer: f64,
        tolerance: f64,
    ) -> Result<(Vector3<f64>, Vector3<f64>), KinError> {
        let pose = self.pose(q);
        let j = jacobian(&pose);
        let m = j.determinant().abs() / normalizer;
        let lu = j.lu();
        let (Some(dq), true) = (lu.solve(v), m >= tolerance) else {
            return Err(KinError::Singular {
                leg,
                measure: m,
                tolerance,
            });
        };
        let mut omega = Vector3::zeros();
        let mut bias = Vector3::zeros();
        for k in 0..3 {
            let (o, z) = (pose.origins[k], pose.axes[k]);
            let o_rate: Vector3<f64> = (0..k)
                .map(|i| pose.axes[i].cross(&(o - pose.origins[i])) * dq[i])
                .sum();
            let z_rate = omega.cross(&z);
            bias += (z_rate.cross(&(pose.foot - o)) + z.cross(&(v - o_rate))) * dq[k];
            omega += z * dq[k];
        }
        let ddq = lu.solve(&(a - bias)).unwrap_or_else(Vector3::zeros);
        Ok((dq, ddq))
    }
}

/// The Jacobian of the foot: column k is `z_k x (p - o_k)`.
fn jacobian(pose: &ChainPose) -> Matrix3<f64> {
    Matrix3::from_fn(|row, k| pose.axes[k].cross(&(pose.foot - pose.origins[k]))[row])
}
