//! The analytic 3x3 Jacobian of each leg and its solve, with singularity detection.

use nalgebra::{Matrix3, Vector3};

use crate::{Frame, KinError, Leg, LegId, Robot};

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
        let (foot, jacobian) = match &leg.chain {
            None => {
                let terms = LegTerms::new(leg, q);
                (terms.foot(), terms.jacobian())
            }
            Some(chain) => chain.foot_and_jacobian(q),
        };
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
        let measure = singularity_measure(self.leg(leg), q);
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

/// The normalized determinant of `leg`'s Jacobian at joint angles `q`:
/// `|r sin t3| / (|Lc| + Lf + Lt)` (dimensionless; see [`SINGULARITY_TOLERANCE`]).
pub(crate) fn singularity_measure(leg: &Leg, q: &Vector3<f64>) -> f64 {
    let l = &leg.lengths;
    match &leg.chain {
        None => {
            let terms = LegTerms::new(leg, q);
            (terms.r * terms.theta3.sin()).abs() / (l.coxa.abs() + l.femur + l.tibia)
        }
        Some(chain) => chain.measure(q, determinant_scale(l)),
    }
}

/// `Lf Lt (|Lc| + Lf + Lt)` (m^3): what a Jacobian determinant is divided by to be the
/// dimensionless measure of [`SINGULARITY_TOLERANCE`].
pub(crate) fn determinant_scale(l: &crate::LegLengths) -> f64 {
    l.femur * l.tibia * (l.coxa.abs() + l.femur + l.tibia)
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

/// The terms of one leg's closed form at joint angles `q` (the closed form's angles `t` by
/// its [`crate::AngleMap`]), shared by its position and Jacobian:
/// `r = Lc + Lf cos t2 + Lt cos(t2 + t3)`, `z = Lf sin t2 + Lt sin(t2 + t3)` and their
/// derivatives with respect to `t2` and `t3`.
pub(crate) struct LegTerms {
    s1: f64,
    c1: f64,
    /// Distance of the foot from the coxa axis along the coxa's radial direction (m).
    pub(crate) r: f64,
    z: f64,
    dr2: f64,
    dz2: f64,
    dr3: f64,
    dz3: f64,
    /// The closed form's knee angle `t3` (rad).
    pub(crate) theta3: f64,
    /// The lateral offset `d` (m).
    lateral: f64,
    /// `d theta / d q`: the angle map's signs, `None` for the identity.
    signs: Option<[f64; 3]>,
}

impl LegTerms {
    #[inline]
    pub(crate) fn new(leg: &Leg, q: &Vector3<f64>) -> Self {
        let l = &leg.lengths;
        let (q, signs) = if leg.angle_map.is_identity() {
            (*q, None)
        } else {
            (leg.angle_map.to_theta(q), Some(leg.angle_map.sign))
        };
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
            theta3: q[2],
            lateral: leg.lateral_offset,
            signs,
        }
    }

    /// Foot position in the hip frame (m).
    #[inline]
    pub(crate) fn foot(&self) -> Vector3<f64> {
        let (r, d) = (self.r, self.lateral);
        if d == 0.0 {
            Vector3::new(r * self.c1, r * self.s1, self.z)
        } else {
            Vector3::new(r * self.c1 - d * self.s1, r * self.s1 + d * self.c1, self.z)
        }
    }

    /// Jacobian in the hip frame (m/rad), columns coxa, femur, tibia (joint angles).
    #[inline]
    pub(crate) fn jacobian(&self) -> Matrix3<f64> {
        let (s1, c1, d) = (self.s1, self.c1, self.lateral);
        #[rustfmt::skip]
        let mut j = Matrix3::new(
            -self.r * s1 - d * c1, self.dr2 * c1, self.dr3 * c1,
             self.r * c1 - d * s1, self.dr2 * s1, self.dr3 * s1,
                     0.0,      self.dz2,      self.dz3,
        );
        if let Some(signs) = self.signs {
            for (k, sign) in signs.iter().enumerate() {
                j.column_mut(k).scale_mut(*sign);
            }
        }
        j
    }
}
