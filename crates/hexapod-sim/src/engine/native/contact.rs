//! The native engine's contacts: the regularized Coulomb law of one contact (its impulse,
//! the Hessian of its cost and the cost), at the points where [`crate::engine::Ground::touch`] finds
//! the robot's spheres on the ground.

use nalgebra::{Matrix3, Matrix3x6, Vector2, Vector3};

use crate::engine::ContactModel;

/// One contact of a step: a point of a body (the base or a tibia) in the ground, its
/// Jacobian in the contact frame, and its law's constants.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contact {
    /// The leg whose tibia the point is on; `None` for the base.
    pub(crate) leg: Option<usize>,
    /// The contact frame's axes (world): rows are the two tangents and the normal.
    pub(crate) frame: Matrix3<f64>,
    /// Jacobian of the contact point's velocity in the contact frame: over the base's six
    /// velocities and, for a tibia, over its leg's three joint rates.
    pub(crate) base: Matrix3x6<f64>,
    /// See [`Contact::base`].
    pub(crate) joints: Matrix3<f64>,
    /// The contact's law, set by [`Contact::set_law`].
    law: Law,
    /// The impulse (N.s, contact frame: tangents, normal) of the last solve.
    pub(crate) impulse: Vector3<f64>,
}

/// The constants of one contact's regularized law, with `R = diag(r_t, r_t, r_n)` (1/kg) its
/// regularization: what [`Contact::response`] reads.
#[derive(Debug, Clone, Copy, Default)]
struct Law {
    /// `r_t^-1/2` and `r_n^-1/2`.
    inverse_sqrt_t: f64,
    /// See [`Law::inverse_sqrt_t`].
    inverse_sqrt_n: f64,
    /// The friction cone's slope in coordinates scaled by `R^1/2`: `mu (r_t / r_n)^1/2`.
    slope: f64,
    /// The normal velocity (m/s) at which the spring-damper gives no force.
    free_normal_speed: f64,
}

/// What a contact's law gives at one contact velocity.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Response {
    /// Impulse on the robot (N.s, contact frame).
    pub(crate) impulse: Vector3<f64>,
    /// Minus the derivative of the impulse with respect to the contact velocity: the
    /// Hessian of the contact's cost (kg, symmetric positive semi-definite).
    pub(crate) hessian: Matrix3<f64>,
    /// The contact's cost (J).
    pub(crate) cost: f64,
}

/// The unit tangents of a contact frame with normal `n`: the world x axis projected on the
/// ground, or y where the normal is near x.
pub(crate) fn contact_frame(n: &Vector3<f64>) -> Matrix3<f64> {
    let axis = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = (axis - n * n.dot(&axis)).normalize();
    let t2 = n.cross(&t1);
    Matrix3::from_rows(&[t1.transpose(), t2.transpose(), n.transpose()])
}

impl Contact {
    /// A contact with the Jacobian `base` (over the base's velocities) and `joints` (over the
    /// rates of leg `leg`, if any) in the contact `frame`; its law is set next.
    pub(crate) fn new(
        leg: Option<usize>,
        frame: Matrix3<f64>,
        base: Matrix3x6<f64>,
        joints: Matrix3<f64>,
    ) -> Self {
        Self {
            leg,
            frame,
            base,
            joints,
            law: Law::default(),
            impulse: Vector3::zeros(),
        }
    }

    /// Sets the law's constants for a contact `distance` m deep (negative) whose effective
    /// inverse mass is `inverse_mass` (1/kg, the mean diagonal of its Delassus block) over a
    /// step of `dt` s. The spring-damper gives the normal impulse
    /// `dt (k (-distance - dt v_n) - c v_n)` with `k` and `c` of [`ContactModel`]; the
    /// impulse is `-(v_n - free_normal_speed) / r_n`.
    pub(crate) fn set_law(
        &mut self,
        model: &ContactModel,
        mu: f64,
        distance: f64,
        inverse_mass: f64,
        dt: f64,
    ) {
        let (tau, zeta) = (model.time_constant, model.damping_ratio);
        // k = m / (tau zeta)^2, c = 2 m / tau, so c / k = 2 tau zeta^2.
        let dissipation = 2.0 * tau * zeta * zeta;
        let r_n = inverse_mass * (tau * zeta).powi(2) / (dt * (dt + dissipation));
        let r_t = model.friction_regularization * inverse_mass;
        self.law = Law {
            inverse_sqrt_t: 1.0 / r_t.sqrt(),
            inverse_sqrt_n: 1.0 / r_n.sqrt(),
            slope: mu * (r_t / r_n).sqrt(),
            free_normal_speed: -distance / (dt + dissipation),
        };
    }

    /// The regularized law at contact velocity `vc` (m/s, contact frame): the impulse is the
    /// projection of `-R^-1 (vc - v_free)` on the friction cone in the metric of
    /// `R = diag(r_t, r_t, r_n)`, and the cost is `|impulse|_R^2 / 2`. In coordinates scaled
    /// by `R^1/2` the cone has slope `mu (r_t / r_n)^1/2` and the projection is Euclidean:
    /// inside (stiction), onto the polar cone (separation), or onto the cone's surface
    /// (sliding).
    pub(crate) fn response(&self, vc: &Vector3<f64>) -> Response {
        let law = &self.law;
        let yt = Vector2::new(-vc.x, -vc.y) * law.inverse_sqrt_t;
        let yn = (law.free_normal_speed - vc.z) * law.inverse_sqrt_n;
        let slope = law.slope;
        let t = yt.norm();
        let (pt, pn, dp) = if t <= slope * yn {
            (yt, yn, Matrix3::identity())
        } else if slope * t <= -yn {
            return Response {
                impulse: Vector3::zeros(),
                hessian: Matrix3::zeros(),
                cost: 0.0,
            };
        } else {
            let s2 = slope * slope;
            let pn = (yn + slope * t) / (1.0 + s2);
            let dir = yt / t;
            let outer = dir * dir.transpose();
            let tangential = outer * (s2 / (1.0 + s2))
                + (nalgebra::Matrix2::identity() - outer) * (slope * pn / t);
            let cross = dir * (slope / (1.0 + s2));
            let mut dp = Matrix3::zeros();
            dp.fixed_view_mut::<2, 2>(0, 0).copy_from(&tangential);
            dp.fixed_view_mut::<2, 1>(0, 2).copy_from(&cross);
            dp.fixed_view_mut::<1, 2>(2, 0)
                .copy_from(&cross.transpose());
            dp[(2, 2)] = 1.0 / (1.0 + s2);
            (dir * (slope * pn), pn, dp)
        };
        let scale = Vector3::new(law.inverse_sqrt_t, law.inverse_sqrt_t, law.inverse_sqrt_n);
        Response {
            impulse: Vector3::new(pt.x, pt.y, pn).component_mul(&scale),
            hessian: Matrix3::from_fn(|i, j| scale[i] * dp[(i, j)] * scale[j]),
            cost: 0.5 * (pt.norm_squared() + pn * pn),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(mu: f64) -> Contact {
        let mut c = Contact::new(
            None,
            Matrix3::identity(),
            Matrix3x6::zeros(),
            Matrix3::zeros(),
        );
        c.set_law(&ContactModel::default(), mu, -1e-4, 2.0, 1e-3);
        c
    }

    /// The impulse is minus the gradient of the cost, and the Hessian its derivative, by
    /// central differences, in every zone of the cone.
    #[test]
    fn impulse_and_hessian_are_the_cost_derivatives() {
        let c = contact(0.8);
        for vc in [
            Vector3::new(0.0, 0.0, 0.0),    // stiction
            Vector3::new(0.01, -0.02, 0.0), // sliding
            Vector3::new(0.3, 0.1, -0.01),  // sliding, pressed
            Vector3::new(0.0, 0.0, 1.0),    // separating
        ] {
            let r = c.response(&vc);
            for i in 0..3 {
                let h = 1e-7 * (1.0 + vc[i].abs());
                let mut e = Vector3::zeros();
                e[i] = h;
                let (up, down) = (c.response(&(vc + e)), c.response(&(vc - e)));
                let gradient = (up.cost - down.cost) / (2.0 * h);
                assert!(
                    (gradient + r.impulse[i]).abs() <= 1e-5 * (1.0 + r.impulse.norm()),
                    "{vc}: {gradient} against {}",
                    -r.impulse[i]
                );
                let column = -(up.impulse - down.impulse) / (2.0 * h);
                let scale = 1e-5 * (1.0 + r.hessian.amax());
                assert!((column - r.hessian.column(i)).amax() <= scale, "{vc}");
            }
            assert!(r.impulse.z >= 0.0);
            assert!(r.impulse.xy().norm() <= 0.8 * r.impulse.z * (1.0 + 1e-12));
        }
    }

    #[test]
    fn a_pressed_contact_pushes_with_its_spring() {
        let c = contact(0.8);
        // At rest, 0.1 mm deep: the spring k = m / tau^2 with m = 1 / 2 kg.
        let r = c.response(&Vector3::zeros());
        let k = 0.5 / ContactModel::default().time_constant.powi(2);
        assert!((r.impulse.z / 1e-3 - k * 1e-4).abs() < 1e-9 * k * 1e-4);
        assert_eq!(r.impulse.xy(), Vector2::zeros());
    }

    #[test]
    fn frames_are_orthonormal_and_right_handed() {
        for n in [
            Vector3::z(),
            Vector3::new(-0.3f64.sin(), 0.0, 0.3f64.cos()),
            Vector3::x(),
        ] {
            let f = contact_frame(&n);
            assert!((f * f.transpose() - Matrix3::identity()).amax() < 1e-15);
            assert!((f.determinant() - 1.0).abs() < 1e-15);
            assert_eq!(f.row(2).transpose(), n);
        }
    }
}
