//! The joint-space mass matrix by the composite-rigid-body algorithm.

use hexapod_kin::{LegId, NUM_LEGS};
use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::DynError;
use crate::model::{Configuration, DynData, DynModel, LegModel, MassMatrix, check_finite};
use crate::rnea::joint_transform;
use crate::spatial::{Force, Transform};

/// One leg's part of the mass matrix at angles `q`: the 3x3 joint block, each joint's column
/// of the coupling to the base (a force at the base origin, base coordinates), and the leg's
/// composite inertia in base coordinates.
fn leg_crba(leg: &LegModel, q: &[f64]) -> (Matrix3<f64>, [Force; 3], Matrix6<f64>) {
    let x: [Transform; 3] = std::array::from_fn(|j| joint_transform(leg, j, q[j]));
    let mut composite = leg.links.map(|l| l.matrix());
    for j in (1..3).rev() {
        let up = x[j].inertia_to_parent(&composite[j]);
        composite[j - 1] += up;
    }
    let mut block = Matrix3::zeros();
    let mut coupling = [Force::default(); 3];
    for j in 0..3 {
        // F = Ic_j S_j with S_j the unit rotation about z: column 5 of the composite inertia.
        let column = composite[j].column(5);
        let mut f = Force {
            linear: Vector3::new(column[0], column[1], column[2]),
            angular: Vector3::new(column[3], column[4], column[5]),
        };
        block[(j, j)] = f.angular.z;
        for i in (0..j).rev() {
            f = x[i + 1].force_to_parent(&f);
            block[(i, j)] = f.angular.z;
            block[(j, i)] = f.angular.z;
        }
        coupling[j] = x[0].force_to_parent(&f);
        // The loop above stopped at the coxa's frame; one more step reaches the base.
    }
    (block, coupling, x[0].inertia_to_parent(&composite[0]))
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
    m.fill(0.0);
    let mut base = model.base.matrix();
    for k in 0..NUM_LEGS {
        let (block, coupling, composite) =
            leg_crba(&model.legs[k], &q.as_slice()[7 + 3 * k..10 + 3 * k]);
        let at = 6 + 3 * k;
        m.fixed_view_mut::<3, 3>(at, at).copy_from(&block);
        for (j, f) in coupling.iter().enumerate() {
            let column = f.to_vector();
            m.fixed_view_mut::<6, 1>(0, at + j).copy_from(&column);
            m.fixed_view_mut::<1, 6>(at + j, 0)
                .copy_from(&column.transpose());
        }
        base += composite;
    }
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&base);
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
    Ok(leg_crba(&model.legs[leg.index()], q.as_slice()).0)
}
