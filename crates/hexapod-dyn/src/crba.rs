//! The joint-space mass matrix by the composite-rigid-body algorithm.

use hexapod_kin::LegId;
use nalgebra::{Matrix3, Vector3};

use crate::DynError;
use crate::model::{Configuration, DynData, DynModel, LegModel, MassMatrix, check_finite};
use crate::rnea::joint_transform;
use crate::spatial::{Composite, Force, Transform};
use crate::trig::{LegSinCos, leg_sin_cos, robot_sin_cos};

/// One leg's part of the mass matrix at angles `q`: the 3x3 joint block, each joint's column
/// of the coupling to the base (a force at the base origin, base coordinates), the leg's
/// composite inertia about the coxa frame's origin, and the coxa frame's pose in the base.
fn leg_crba(leg: &LegModel, trig: &LegSinCos) -> (Matrix3<f64>, [Force; 3], Composite, Transform) {
    let x: [Transform; 3] = std::array::from_fn(|j| joint_transform(leg, j, trig[j]));
    let mut composite = leg.composites;
    for j in (1..3).rev() {
        let up = to_parent(leg, j, &composite[j], &x[j], trig[j]);
        composite[j - 1] += up;
    }
    let mut block = Matrix3::zeros();
    let mut coupling = [Force::default(); 3];
    for j in 0..3 {
        let mut f = composite[j].times_z_rotation();
        block[(j, j)] = f.angular.z;
        for i in (0..j).rev() {
            f = x[i + 1].force_to_parent(&f);
            block[(i, j)] = f.angular.z;
            block[(j, i)] = f.angular.z;
        }
        coupling[j] = x[0].force_to_parent(&f);
    }
    (block, coupling, composite[0], x[0])
}

/// `composite` of body `j` seen from its parent, through its pose `x` at the joint angle of
/// sine and cosine `(s, c)`: about z alone where the joint's placement turns only about z.
#[inline]
fn to_parent(
    leg: &LegModel,
    j: usize,
    composite: &Composite,
    x: &Transform,
    (s, c): (f64, f64),
) -> Composite {
    match leg.placement_yaw[j] {
        // Placement Rz(a) times joint Rz(q): one turn by a + q.
        Some((sa, ca)) => {
            composite.to_parent_about_z((sa * c + ca * s, ca * c - sa * s), &x.translation)
        }
        None => composite.to_parent(x),
    }
}

/// The mass matrix `M(q)` (NV x NV, symmetric positive definite; base rows and columns in the
/// base frame, `[linear; angular]`), also left in `data.mass_matrix`.
pub fn crba<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
) -> Result<&'a MassMatrix, DynError> {
    model.check_configuration(q)?;
    let m = &mut data.mass_matrix;
    m.as_mut_slice().fill(0.0);
    let mut base = Composite::from_rigid(&model.base);
    let trig = robot_sin_cos(&q.as_slice()[7..]);
    for (k, (leg, trig)) in model.legs.iter().zip(&trig).enumerate() {
        let (block, coupling, composite, coxa) = leg_crba(leg, trig);
        let at = 6 + 3 * k;
        m.fixed_view_mut::<3, 3>(at, at).copy_from(&block);
        for (j, f) in coupling.iter().enumerate() {
            let column = f.to_vector();
            m.fixed_view_mut::<6, 1>(0, at + j).copy_from(&column);
            m.fixed_view_mut::<1, 6>(at + j, 0)
                .copy_from(&column.transpose());
        }
        base += to_parent(leg, 0, &composite, &coxa, trig[0]);
    }
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&base.matrix());
    Ok(&data.mass_matrix)
}

/// Mass matrix (3x3, kg.m^2) of one leg with its hip fixed, at angles `q` (rad): the paper's
/// `M(Theta)` of Eq. 10.
pub fn leg_mass_matrix(
    model: &DynModel,
    leg: LegId,
    q: &Vector3<f64>,
) -> Result<Matrix3<f64>, DynError> {
    check_finite("leg angles", q.as_slice())?;
    Ok(leg_crba(&model.legs[leg.index()], &leg_sin_cos(q.as_slice())).0)
}
