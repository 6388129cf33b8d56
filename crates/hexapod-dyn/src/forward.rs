//! Forward dynamics (mass matrix and Cholesky solve) and configuration integration.

use hexapod_kin::NUM_LEGS;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::ArrowheadFactor;
use crate::model::{Configuration, DynData, DynModel, Tangent, check_configuration, check_finite};
use crate::rnea::{Loads, base_rotation, check_feet, rnea_unchecked};
use crate::{DynError, crba, leg_mass_matrix, leg_rnea};
use hexapod_kin::LegId;

/// Forward dynamics: the acceleration `a = M(q)^-1 (tau - h(q, v) + sum_k J_k^T F_k)` (dim NV)
/// under generalized forces `tau` and, optionally, the ground's forces on the feet
/// (`foot_forces[k]`, N, world frame). The result is also in `data.acceleration`.
pub fn forward_dynamics<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
    v: &Tangent,
    tau: &Tangent,
    foot_forces: Option<&[Vector3<f64>; NUM_LEGS]>,
) -> Result<&'a Tangent, DynError> {
    model.check_configuration(q)?;
    check_finite("velocity", v.as_slice())?;
    check_finite("generalized forces", tau.as_slice())?;
    check_feet("foot forces", foot_forces)?;
    let loads = Loads::gravity_and(foot_forces);
    rnea_unchecked(model, data, q, v, &Tangent::zeros(), loads);
    let rhs = tau - data.tau;
    crba(model, data, q)?;
    let mut factor = ArrowheadFactor::default();
    factor.factor(&data.mass_matrix)?;
    data.acceleration = factor.solve(&rhs);
    Ok(&data.acceleration)
}

/// Forward dynamics of one leg with its hip fixed (the paper's setting): joint accelerations
/// (rad/s^2) under joint torques `tau` (N.m) at angles `q` and rates `v`, with gravity and
/// optionally the ground's force on the foot (N, hip frame): `M^-1 (tau - h + J^T F)`.
pub fn leg_forward_dynamics(
    model: &DynModel,
    leg: LegId,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    tau: &Vector3<f64>,
    foot_force: Option<&Vector3<f64>>,
) -> Result<Vector3<f64>, DynError> {
    check_finite("leg torques", tau.as_slice())?;
    let h = leg_rnea(model, leg, q, v, &Vector3::zeros(), foot_force)?;
    let inverse = leg_mass_matrix(model, leg, q)?
        .try_inverse()
        .ok_or(DynError::SingularMassMatrix)?;
    Ok(inverse * (tau - h))
}

/// The configuration reached from `q` by moving with the constant velocity `v` for `dt`
/// seconds: the base follows the exponential of its body twist on SE(3) (so the quaternion
/// stays a unit quaternion), the joints move by `v dt`. The same as Pinocchio's `integrate`.
/// Fails for a non-finite input or a quaternion in `q` that is not of unit length (to 1e-9).
pub fn integrate(q: &Configuration, v: &Tangent, dt: f64) -> Result<Configuration, DynError> {
    check_configuration(q)?;
    check_finite("velocity", v.as_slice())?;
    check_finite("dt", &[dt])?;
    let rotation = base_rotation(q);
    let base = Isometry3::from_parts(
        Translation3::from(q.fixed_rows::<3>(0).into_owned()),
        rotation,
    );
    let linear = v.fixed_rows::<3>(0) * dt;
    let angular = v.fixed_rows::<3>(3) * dt;
    let next = base * exp_se3(&linear, &angular);
    let mut out = *q;
    out.fixed_rows_mut::<3>(0)
        .copy_from(&next.translation.vector);
    out.fixed_rows_mut::<4>(3).copy_from(&next.rotation.coords);
    for i in 0..18 {
        out[7 + i] += v[6 + i] * dt;
    }
    Ok(out)
}

/// Exponential of the twist `(linear, angular)` (body frame): the pose reached after one unit
/// of time at that twist.
fn exp_se3(linear: &Vector3<f64>, angular: &Vector3<f64>) -> Isometry3<f64> {
    let theta = angular.norm();
    let w = angular.cross_matrix();
    // V = I + (1 - cos t)/t^2 [w] + (t - sin t)/t^3 [w]^2, by series near t = 0.
    let (a, b) = if theta < 1e-6 {
        (
            0.5 - theta * theta / 24.0,
            1.0 / 6.0 - theta * theta / 120.0,
        )
    } else {
        (
            (1.0 - theta.cos()) / (theta * theta),
            (theta - theta.sin()) / (theta * theta * theta),
        )
    };
    let v = nalgebra::Matrix3::identity() + w * a + w * w * b;
    Isometry3::from_parts(
        Translation3::from(v * linear),
        UnitQuaternion::from_scaled_axis(*angular),
    )
}
