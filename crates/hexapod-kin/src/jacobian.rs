//! The analytic 3x3 Jacobian of each leg and its solve, with singularity detection.

use nalgebra::{Matrix3, Vector3};

use crate::{Frame, KinError, LegId, Robot};

/// Below this value of the normalized determinant `|det J| / (Lf Lt (Lc + Lf + Lt))`
/// (dimensionless; equal to `|r sin t3| / (Lc + Lf + Lt)`), a leg Jacobian counts as singular.
pub const SINGULARITY_TOLERANCE: f64 = 1e-6;

impl Robot {
    /// Jacobian of the foot position of `leg` with respect to its joint angles `q`
    /// (coxa, femur, tibia; rad): column k is `d foot / d q_k` (m/rad), expressed in `frame`.
    /// It maps joint rates to the foot's velocity relative to the body.
    pub fn leg_jacobian(&self, leg: LegId, q: &Vector3<f64>, frame: Frame) -> Matrix3<f64> {
        let leg = self.leg(leg);
        let l = &leg.lengths;
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s23, c23) = (q[1] + q[2]).sin_cos();
        let r = l.coxa + l.femur * c2 + l.tibia * c23;
        let dr2 = -l.femur * s2 - l.tibia * s23;
        let dz2 = l.femur * c2 + l.tibia * c23;
        let dr3 = -l.tibia * s23;
        let dz3 = l.tibia * c23;
        #[rustfmt::skip]
        let hip = Matrix3::new(
            -r * s1, dr2 * c1, dr3 * c1,
             r * c1, dr2 * s1, dr3 * s1,
                0.0,      dz2,      dz3,
        );
        let (c, s) = (leg.hip_cos, leg.hip_sin);
        #[rustfmt::skip]
        let yaw = Matrix3::new(
            c,  -s,  0.0,
            s,   c,  0.0,
            0.0, 0.0, 1.0,
        );
        match frame {
            Frame::Hip => hip,
            Frame::Body => yaw * hip,
            Frame::World(pose) => pose.rotation.to_rotation_matrix() * yaw * hip,
        }
    }

    /// Joint rates (rad/s) of `leg` at angles `q` that move its foot at `foot_velocity` (m/s,
    /// relative to the body, expressed in `frame`): the solve of `J dq = v`. Fails with
    /// [`KinError::Singular`] where the Jacobian is singular (see [`SINGULARITY_TOLERANCE`]),
    /// and with [`KinError::NonFinite`] for NaN or infinite input.
    pub fn leg_joint_rates(
        &self,
        leg: LegId,
        q: &Vector3<f64>,
        foot_velocity: &Vector3<f64>,
        frame: Frame,
    ) -> Result<Vector3<f64>, KinError> {
        check_vector(leg, "joint angles", q)?;
        check_vector(leg, "foot velocity", foot_velocity)?;
        if let Frame::World(pose) = frame {
            pose.check_finite()?;
        }
        let l = &self.leg(leg).lengths;
        let r = l.coxa + l.femur * q[1].cos() + l.tibia * (q[1] + q[2]).cos();
        let measure = (r * q[2].sin()).abs() / (l.coxa + l.femur + l.tibia);
        let jacobian = self.leg_jacobian(leg, q, frame);
        match jacobian.lu().solve(foot_velocity) {
            Some(rates) if measure >= SINGULARITY_TOLERANCE => Ok(rates),
            _ => Err(KinError::Singular {
                leg,
                measure,
                tolerance: SINGULARITY_TOLERANCE,
            }),
        }
    }
}

/// Checks that a per-leg input vector is finite.
pub(crate) fn check_vector(leg: LegId, what: &str, v: &Vector3<f64>) -> Result<(), KinError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(axis) => Err(KinError::NonFinite {
            what: format!("{what} of {leg}, component {axis}"),
            value: v[axis],
        }),
    }
}
