//! The factorization of the hexapod's joint-space matrices, which are arrowheads: the legs
//! couple only through the base.

use hexapod_kin::NUM_LEGS;
use nalgebra::{Cholesky, Matrix3, Matrix3x6, Matrix6, Matrix6x3, U6, Vector3, Vector6};

use crate::DynError;
use crate::model::{MassMatrix, Tangent};

/// A factorization of a symmetric positive-definite NV x NV matrix with the sparsity of the
/// hexapod's mass matrix: a 6x6 base block, six 3x3 leg blocks on the diagonal and the 6x3
/// couplings `C_k` between the base and leg k; the blocks between two legs are zero (and not
/// read). Each leg block `D_k` is inverted on its own and the base is factorized on the 6x6
/// Schur complement `S = M_bb - sum_k C_k D_k^-1 C_k^T` by Cholesky: O(legs) work, against
/// O(NV^3) for a dense factorization. The mass matrix, and the mass matrix plus any term that
/// keeps its sparsity (joint damping and stiffness, contact Hessians), factorize this way.
///
/// Reuse one factor across calls ([`ArrowheadFactor::factor`] overwrites it): nothing
/// allocates.
#[derive(Debug, Clone)]
pub struct ArrowheadFactor {
    /// Per leg, `D_k^-1`.
    leg_inverse: [Matrix3<f64>; NUM_LEGS],
    /// Per leg, `Y_k = D_k^-1 C_k^T`.
    leg_coupling: [Matrix3x6<f64>; NUM_LEGS],
    /// Cholesky factor of the Schur complement `S`.
    schur: Cholesky<f64, U6>,
}

impl Default for ArrowheadFactor {
    /// The factor of the identity.
    fn default() -> Self {
        Self {
            leg_inverse: [Matrix3::identity(); NUM_LEGS],
            leg_coupling: [Matrix3x6::zeros(); NUM_LEGS],
            schur: Cholesky::new_unchecked(Matrix6::identity()),
        }
    }
}

impl ArrowheadFactor {
    /// Factorizes `m` in place of the previous factor. Fails with
    /// [`DynError::SingularMassMatrix`] if a leg block is singular or the Schur complement is
    /// not positive definite (the factor is then unusable until the next success).
    pub fn factor(&mut self, m: &MassMatrix) -> Result<(), DynError> {
        let mut schur: Matrix6<f64> = m.fixed_view::<6, 6>(0, 0).into_owned();
        for k in 0..NUM_LEGS {
            let at = 6 + 3 * k;
            // The 3x3 inverse in closed form: a generic factorization costs more than this.
            let inverse = m
                .fixed_view::<3, 3>(at, at)
                .into_owned()
                .try_inverse()
                .ok_or(DynError::SingularMassMatrix)?;
            let coupling: Matrix6x3<f64> = m.fixed_view::<6, 3>(0, at).into_owned();
            let y = inverse * coupling.transpose();
            schur -= coupling * y;
            self.leg_inverse[k] = inverse;
            self.leg_coupling[k] = y;
        }
        self.schur = Cholesky::new(schur).ok_or(DynError::SingularMassMatrix)?;
        Ok(())
    }

    /// Solves `M x = b` with the factorized `M`.
    pub fn solve(&self, b: &Tangent) -> Tangent {
        let mut base_rhs: Vector6<f64> = b.fixed_rows::<6>(0).into_owned();
        let mut leg_parts = [Vector3::zeros(); NUM_LEGS];
        for (k, z) in leg_parts.iter_mut().enumerate() {
            *z = self.leg_inverse[k] * b.fixed_rows::<3>(6 + 3 * k);
            // C_k z = (D_k Y_k)^T z = Y_k^T b_k.
            base_rhs -= self.leg_coupling[k].tr_mul(&b.fixed_rows::<3>(6 + 3 * k));
        }
        let base = self.schur.solve(&base_rhs);
        let mut x = Tangent::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&base);
        for (k, z) in leg_parts.iter().enumerate() {
            x.fixed_rows_mut::<3>(6 + 3 * k)
                .copy_from(&(z - self.leg_coupling[k] * base));
        }
        x
    }

    /// `J M^-1 J^T` (3x3) for a 3 x NV Jacobian `J` whose only non-zero columns are the base's
    /// (`base`, 3x6) and, if given, those of one leg (`(k, leg)`, 3x3): the inverse effective
    /// mass of a point on the base or on leg k, in the Jacobian's row directions (the
    /// Delassus block of a contact there).
    pub fn delassus(
        &self,
        base: &Matrix3x6<f64>,
        leg: Option<(usize, &Matrix3<f64>)>,
    ) -> Matrix3<f64> {
        // With z = J_b^T - Y_k^T J_k^T: J M^-1 J^T = z^T S^-1 z + J_k D_k^-1 J_k^T.
        let mut z: Matrix6x3<f64> = base.transpose();
        let mut leg_part = Matrix3::zeros();
        if let Some((k, jl)) = leg {
            z -= self.leg_coupling[k].tr_mul(&jl.transpose());
            leg_part = jl * self.leg_inverse[k] * jl.transpose();
        }
        let l = self.schur.l_dirty();
        let mut w = z;
        if !l.solve_lower_triangular_mut(&mut w) {
            return Matrix3::from_element(f64::NAN);
        }
        w.tr_mul(&w) + leg_part
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DynData, DynModel, crba};
    use hexapod_kin::Robot;

    fn mass_matrix() -> MassMatrix {
        let robot = Robot::phantomx();
        let model = DynModel::new(&robot);
        let mut data = DynData::new(&model);
        let q = DynModel::configuration(
            &Vector3::new(0.1, -0.2, 0.3),
            &nalgebra::UnitQuaternion::from_euler_angles(0.2, -0.3, 0.7),
            &hexapod_kin::JointVector::from_fn(|i, _| 0.3 * (i as f64).sin()),
        );
        *crba(&model, &mut data, &q).unwrap()
    }

    #[test]
    fn solves_like_a_dense_factorization() {
        let m = mass_matrix();
        let mut factor = ArrowheadFactor::default();
        factor.factor(&m).unwrap();
        let b = Tangent::from_fn(|i, _| (i as f64 * 0.7).cos());
        let x = factor.solve(&b);
        let dense = m.cholesky().unwrap().solve(&b);
        assert!(
            (x - dense).amax() < 1e-10 * dense.amax(),
            "{}",
            (x - dense).amax()
        );
    }

    #[test]
    fn delassus_is_j_m_inverse_j_transpose() {
        let m = mass_matrix();
        let mut factor = ArrowheadFactor::default();
        factor.factor(&m).unwrap();
        let base = Matrix3x6::from_fn(|i, j| ((i * 6 + j) as f64).sin());
        let leg = Matrix3::from_fn(|i, j| ((i * 3 + j) as f64 + 0.5).cos());
        let mut j = nalgebra::SMatrix::<f64, 3, 24>::zeros();
        j.fixed_view_mut::<3, 6>(0, 0).copy_from(&base);
        j.fixed_view_mut::<3, 3>(0, 6 + 3 * 4).copy_from(&leg);
        let inverse = m.try_inverse().unwrap();
        let expected = j * inverse * j.transpose();
        let got = factor.delassus(&base, Some((4, &leg)));
        assert!(
            (got - expected).amax() < 1e-9 * expected.amax(),
            "{got} {expected}"
        );
        let expected = base * inverse.fixed_view::<6, 6>(0, 0) * base.transpose();
        let got = factor.delassus(&base, None);
        assert!((got - expected).amax() < 1e-9 * expected.amax());
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let mut factor = ArrowheadFactor::default();
        assert_eq!(
            factor.factor(&MassMatrix::zeros()),
            Err(DynError::SingularMassMatrix)
        );
    }
}
