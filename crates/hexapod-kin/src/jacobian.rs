//! The analytic 3x3 Jacobian of each leg and its solve, with singularity detection.

use nalgebra::{Matrix3, Vector3};

use crate::{Frame, KinError, LegId, LegLengths, Robot};

/// Below this value of the normalized determinant `|det J| / (Lf Lt (Lc + Lf + Lt))`
/// (dimensionless; equal to `|r sin t3| / (Lc + Lf + Lt)`), a leg Jacobian counts as singular.
/// (`1e-3`: for this robot, `|r sin t3|` under 0.27 mm, a knee within about 0.1 deg of straight.)
pub const SINGULARITY_TOLERANCE: f64 = 1e-3;

impl Robot {
    /// Jacobian of the foot position of `leg` with respect to its joint angles `q`
    /// (coxa, femur, tibia; rad): column k is `d foot / d q_k` (m/rad), expressed in `frame`.
    /// It maps joint rates to the foot's velocity relative to the body.
    pub fn leg_jacobian(&self, leg: LegId, q: &Vector3<f64>, frame: Frame) -> Matrix3<f64> {
        self.leg_fk_and_jacobian(leg, q, frame).1
    }

    /// Foot position (m) and Jacobian (m/rad) of `leg` at angles `q`, both in `frame`, from
    /// one evaluation of the trigonometric terms: what a controller needs every tick.
    pub fn leg_fk_and_jacobian(
        &self,
        leg: LegId,
        q: &Vector3<f64>,
        frame: Frame,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let leg = self.leg(leg);
        let terms = LegTerms::new(&leg.lengths, q);
        let (foot, jacobian) = (terms.foot(), terms.jacobian());
        let (c, s) = (leg.hip_cos, leg.hip_sin);
        #[rustfmt::skip]
        let yaw = Matrix3::new(
            c,  -s,  0.0,
            s,   c,  0.0,
            0.0, 0.0, 1.0,
        );
        match frame {
            Frame::Hip => (foot, jacobian),
            Frame::Body => (leg.hip_to_body(&foot), yaw * jacobian),
            Frame::World(pose) => (
                pose.body_to_world(&leg.hip_to_body(&foot)),
                pose.rotation.to_rotation_matrix() * yaw * jacobian,
            ),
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
        let r = LegTerms::new(l, q).r;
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

/// The terms of one leg's closed form at angles `q`, shared by its position and Jacobian:
/// `r = Lc + Lf cos t2 + Lt cos(t2 + t3)`, `z = Lf sin t2 + Lt sin(t2 + t3)` and their
/// derivatives with respect to `t2` and `t3`.
pub(crate) struct LegTerms {
    s1: f64,
    c1: f64,
    /// Horizontal distance of the foot from the coxa axis (m).
    pub(crate) r: f64,
    z: f64,
    dr2: f64,
    dz2: f64,
    dr3: f64,
    dz3: f64,
}

impl LegTerms {
    #[inline]
    pub(crate) fn new(l: &LegLengths, q: &Vector3<f64>) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s23, c23) = (q[1] + q[2]).sin_cos();
        let dr3 = -l.tibia * s23;
        let dz3 = l.tibia * c23;
        let dz2 = l.femur * c2 + dz3;
        Self {
            s1,
            c1,
            r: l.coxa + dz2,
            z: l.femur * s2 + l.tibia * s23,
            dr2: -l.femur * s2 + dr3,
            dz2,
            dr3,
            dz3,
        }
    }

    /// Foot position in the hip frame (m).
    #[inline]
    pub(crate) fn foot(&self) -> Vector3<f64> {
        Vector3::new(self.r * self.c1, self.r * self.s1, self.z)
    }

    /// Jacobian in the hip frame (m/rad), columns coxa, femur, tibia.
    #[inline]
    pub(crate) fn jacobian(&self) -> Matrix3<f64> {
        let (s1, c1) = (self.s1, self.c1);
        #[rustfmt::skip]
        let j = Matrix3::new(
            -self.r * s1, self.dr2 * c1, self.dr3 * c1,
             self.r * c1, self.dr2 * s1, self.dr3 * s1,
                     0.0,      self.dz2,      self.dz3,
        );
        j
    }
}
