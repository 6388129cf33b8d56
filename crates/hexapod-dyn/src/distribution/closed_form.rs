//! The per-call data of a request (wrench, lever arms, objective blocks) and the closed-form
//! minimum-norm solution of the wrench equalities, which is the optimum whenever no friction
//! cone, bound or torque limit is active.

use hexapod_kin::NUM_LEGS;
use nalgebra::{Cholesky, Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};

use super::{ForceRequest, Objective};
use crate::GRAVITY;

/// Relative size (of the largest) below which a pivot or eigenvalue of the scaled 6x6 system
/// counts as zero: the stance feet then cannot produce every wrench (fewer than three feet, or
/// collinear feet).
const RANK_TOLERANCE: f64 = 1e-11;

/// Relative residual of the wrench equalities above which they count as unsolvable.
pub(crate) const WRENCH_TOLERANCE: f64 = 1e-9;

/// How the scaled 6x6 system `S' = D S D` was factored.
#[derive(Debug, Clone, Copy)]
enum Factor {
    /// Cholesky factor (full rank).
    Cholesky(Cholesky<f64, nalgebra::U6>),
    /// Pseudo-inverse (rank deficient).
    PseudoInverse(Matrix6<f64>),
}

/// Everything about one request that the closed form, the checks and the conic problem share.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    /// Which feet are in stance.
    pub(crate) stance: [bool; NUM_LEGS],
    /// Number of stance feet.
    pub(crate) count: usize,
    /// Lever arms `p_i - c` (m, world) of the stance feet (zero for swing feet).
    pub(crate) arms: [Vector3<f64>; NUM_LEGS],
    /// The wrench the contact forces must supply, about the centre of mass (world):
    /// `[m (a + g e_z) (N); dL/dt (N.m)]`.
    pub(crate) wrench: Vector6<f64>,
    /// Objective blocks `Q_i` (objective `sum f_i^T Q_i f_i`); identity for swing feet.
    pub(crate) q: [Matrix3<f64>; NUM_LEGS],
    /// Their inverses.
    q_inv: [Matrix3<f64>; NUM_LEGS],
    /// Length scale (m) of the moment rows: the largest lever arm (1 if none).
    length: f64,
    /// The factored system, if it was built.
    factor: Option<Factor>,
}

/// `[r]x`, the matrix of `f -> r x f`.
#[inline]
pub(crate) fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    r.cross_matrix()
}

impl Prepared {
    /// Wrench, lever arms and objective blocks of a (validated) request.
    pub(crate) fn new(request: &ForceRequest) -> Self {
        let mut arms = [Vector3::zeros(); NUM_LEGS];
        let mut q = [Matrix3::identity(); NUM_LEGS];
        let mut q_inv = [Matrix3::identity(); NUM_LEGS];
        let mut count = 0;
        let mut length: f64 = 0.0;
        for i in 0..NUM_LEGS {
            if !request.stance[i] {
                continue;
            }
            count += 1;
            arms[i] = request.feet[i] - request.com;
            length = length.max(arms[i].norm());
            match request.objective {
                Objective::ForceNorm { weights } => {
                    q[i] = Matrix3::from_diagonal_element(weights[i]);
                    q_inv[i] = Matrix3::from_diagonal_element(1.0 / weights[i]);
                }
                Objective::JointTorque { regularization } => {
                    let j = &request.jacobians[i];
                    q[i] = j * j.transpose() + Matrix3::from_diagonal_element(regularization);
                    // Positive definite (regularization > 0): the closed-form inverse exists.
                    q_inv[i] = q[i].try_inverse().unwrap_or_else(Matrix3::identity);
                }
            }
        }
        let force = request.mass * (request.com_acceleration + Vector3::new(0.0, 0.0, GRAVITY));
        let mut wrench = Vector6::zeros();
        wrench.fixed_rows_mut::<3>(0).copy_from(&force);
        wrench
            .fixed_rows_mut::<3>(3)
            .copy_from(&request.angular_momentum_rate);
        Self {
            stance: request.stance,
            count,
            arms,
            wrench,
            q,
            q_inv,
            length: if length > 0.0 { length } else { 1.0 },
            factor: None,
        }
    }

    /// The force part of the wrench (N, world).
    pub(crate) fn force(&self) -> Vector3<f64> {
        self.wrench.fixed_rows::<3>(0).into_owned()
    }

    /// The moment part of the wrench (N.m, world axes, about the centre of mass).
    pub(crate) fn moment(&self) -> Vector3<f64> {
        self.wrench.fixed_rows::<3>(3).into_owned()
    }

    /// Builds and factors `S' = D (sum_i G_i Q_i^-1 G_i^T) D` with `G_i = [I; [r_i]x]` and
    /// `D = diag(1, 1, 1, 1/L, 1/L, 1/L)` (so that force and moment rows have one scale).
    fn factor(&mut self) -> Factor {
        if let Some(f) = self.factor {
            return f;
        }
        let inv_l = 1.0 / self.length;
        let mut s = Matrix6::zeros();
        for i in (0..NUM_LEGS).filter(|&i| self.stance[i]) {
            let m = &self.q_inv[i];
            let r = skew(&(self.arms[i] * inv_l));
            let b = r * m;
            let mut top_left = s.fixed_view_mut::<3, 3>(0, 0);
            top_left += m;
            let mut bottom_left = s.fixed_view_mut::<3, 3>(3, 0);
            bottom_left += b;
            let mut top_right = s.fixed_view_mut::<3, 3>(0, 3);
            top_right += b.transpose();
            let mut bottom_right = s.fixed_view_mut::<3, 3>(3, 3);
            bottom_right -= b * r;
        }
        let largest = s.diagonal().max();
        let factor = match Cholesky::new(s) {
            Some(c)
                if largest > 0.0 && {
                    let d = c.l_dirty().diagonal();
                    d.min() * d.min() > RANK_TOLERANCE * largest
                } =>
            {
                Factor::Cholesky(c)
            }
            _ => {
                let eigen = SymmetricEigen::new(s);
                let top = eigen.eigenvalues.amax();
                let mut pinv = Matrix6::zeros();
                for k in 0..6 {
                    let value = eigen.eigenvalues[k];
                    if top > 0.0 && value > RANK_TOLERANCE * top {
                        let v = eigen.eigenvectors.column(k);
                        pinv += v * v.transpose() / value;
                    }
                }
                Factor::PseudoInverse(pinv)
            }
        };
        self.factor = Some(factor);
        factor
    }

    /// `f_i = Q_i^-1 G_i^T lambda` for the multipliers that solve `S lambda = rhs` (in the
    /// least-squares sense if `S` is singular), written into `forces` (swing feet zero).
    fn forces_for(&mut self, rhs: &Vector6<f64>, forces: &mut [Vector3<f64>; NUM_LEGS]) {
        let inv_l = 1.0 / self.length;
        let mut scaled = *rhs;
        scaled.fixed_rows_mut::<3>(3).scale_mut(inv_l);
        let lambda = match self.factor() {
            Factor::Cholesky(c) => c.solve(&scaled),
            Factor::PseudoInverse(p) => p * scaled,
        };
        let lf = lambda.fixed_rows::<3>(0).into_owned();
        let lm = lambda.fixed_rows::<3>(3).into_owned() * inv_l;
        for (i, f) in forces.iter_mut().enumerate() {
            *f = if self.stance[i] {
                // G_i^T lambda = lambda_f + [r_i]x^T lambda_m = lambda_f - r_i x lambda_m.
                self.q_inv[i] * (lf - self.arms[i].cross(&lm))
            } else {
                Vector3::zeros()
            };
        }
    }

    /// The wrench (force N, moment N.m about the centre of mass) that `forces` produce on the
    /// stance feet.
    pub(crate) fn wrench_of(&self, forces: &[Vector3<f64>; NUM_LEGS]) -> Vector6<f64> {
        let mut w = Vector6::zeros();
        for i in (0..NUM_LEGS).filter(|&i| self.stance[i]) {
            let f = &forces[i];
            let m = self.arms[i].cross(f);
            w += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        }
        w
    }

    /// Whether `forces` meet the wrench equalities to the relative tolerance
    /// [`WRENCH_TOLERANCE`] (force rows against the force scale, moment rows against the
    /// moment scale plus the force scale times the lever-arm length).
    pub(crate) fn meets_wrench(&self, forces: &[Vector3<f64>; NUM_LEGS]) -> bool {
        let residual = self.wrench_of(forces) - self.wrench;
        let force_scale = self.force().norm().max(f64::MIN_POSITIVE);
        let moment_scale = self.moment().norm() + self.length * force_scale;
        residual.fixed_rows::<3>(0).norm() <= WRENCH_TOLERANCE * force_scale
            && residual.fixed_rows::<3>(3).norm() <= WRENCH_TOLERANCE * moment_scale
    }

    /// The minimum-norm solution of the wrench equalities (in the objective's metric):
    /// `f_i = Q_i^-1 G_i^T S^-1 h`. Returns whether it meets the equalities (it does not when
    /// the stance feet cannot produce the wrench).
    pub(crate) fn min_norm(&mut self, forces: &mut [Vector3<f64>; NUM_LEGS]) -> bool {
        let wrench = self.wrench;
        self.forces_for(&wrench, forces);
        self.meets_wrench(forces)
    }

    /// Projects `forces` onto the wrench equalities in the objective's metric (the smallest
    /// change `delta` with `G delta = h - G f`): removes the solver's residual.
    pub(crate) fn project(&mut self, forces: &mut [Vector3<f64>; NUM_LEGS]) {
        let residual = self.wrench - self.wrench_of(forces);
        let mut delta = [Vector3::zeros(); NUM_LEGS];
        self.forces_for(&residual, &mut delta);
        for (f, d) in forces.iter_mut().zip(&delta) {
            *f += d;
        }
    }

    /// Objective value `sum_i f_i^T Q_i f_i` (N^2 for the force norm, N^2.m^2 for the
    /// torques).
    pub(crate) fn objective(&self, forces: &[Vector3<f64>; NUM_LEGS]) -> f64 {
        (0..NUM_LEGS)
            .filter(|&i| self.stance[i])
            .map(|i| forces[i].dot(&(self.q[i] * forces[i])))
            .sum()
    }
}
