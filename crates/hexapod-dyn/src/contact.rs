//! Foot contact Jacobians.

use hexapod_kin::{Frame, LegId};
use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::DynError;
use crate::model::{Configuration, DynModel, NV};
use crate::rnea::base_rotation;

/// Jacobian of a foot's position in the world (3 x NV, m per unit of velocity).
pub type FootJacobian = SMatrix<f64, 3, NV>;

/// Jacobian of the world-frame velocity of the foot point of `leg` with respect to the
/// velocity `v` (3 x NV): `[R, -R [p]x, 0 .. R J_leg .. 0]` with `R` the base orientation, `p`
/// the foot in the base frame and `J_leg` the leg's 3x3 Jacobian in the body frame.
pub fn foot_jacobian(
    model: &DynModel,
    q: &Configuration,
    leg: LegId,
) -> Result<FootJacobian, DynError> {
    model.check_configuration(q)?;
    let rotation = base_rotation(q).to_rotation_matrix().into_inner();
    let leg_q: Vector3<f64> = q.fixed_rows::<3>(7 + 3 * leg.index()).into_owned();
    let (foot, leg_jacobian) = model.robot().leg_fk_and_jacobian(leg, &leg_q, Frame::Body);
    let mut j = FootJacobian::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&rotation);
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rotation * foot.cross_matrix()));
    j.fixed_view_mut::<3, 3>(0, 6 + 3 * leg.index())
        .copy_from(&(rotation * leg_jacobian));
    Ok(j)
}

/// Jacobian (3x3, m/rad) of the foot of `leg` with its hip fixed, in the hip frame (the `J`
/// of the paper's Eq. 11), at angles `q` (rad).
pub fn leg_foot_jacobian(model: &DynModel, leg: LegId, q: &Vector3<f64>) -> Matrix3<f64> {
    model.robot().leg_jacobian(leg, q, Frame::Hip)
}
