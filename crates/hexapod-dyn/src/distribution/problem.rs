//! The conic program of the distributor, set up once for Clarabel with a structure that never
//! changes (all 18 force variables, every row), and its numbers rewritten in place each call.
//!
//! Variables: `x = [f_1; ...; f_6]`, the ground's force on each foot (N, world), index
//! `3 i + k` for foot `i` and axis `k` (x, y, z). Clarabel's form: minimize `x^T P x / 2`
//! subject to `A x + s = b`, `s` in the cones below (in this row order):
//!
//! | rows | cone | stance foot `i` | row not in use |
//! |---|---|---|---|
//! | 6 | zero | `sum f_i = F`, `sum r_i x f_i = M` | (shared) |
//! | 4 per foot (pyramid) | nonnegative | `mu' f_z -+ f_x >= 0`, `mu' f_z -+ f_y >= 0` | `0 x + s = 1` |
//! | 1 per foot (if built) | nonnegative | `f_z - f_min >= 0` | `0 x + s = 1` |
//! | 1 per foot (if built) | nonnegative | `f_max - f_z >= 0` | `0 x + s = 1` |
//! | 6 per foot (if built) | nonnegative | `L_k -+ (J_i^T f_i)_k >= 0` | `0 x + s = 1` |
//! | 3 per foot (cone) | second-order | `(mu f_z, f_x, f_y)` | `s = (1, 0, 0)` |
//!
//! A swing foot's columns are zero in every row (its force appears only in the objective,
//! whose minimizer is then zero), and a row not in use has zero coefficients and `b` set to a
//! point strictly inside its cone, so that the slack is fixed there. Both keep the sparsity
//! pattern, which is what Clarabel's `update_P`, `update_A` and `update_b` require, and keep the
//! feasible set with a non-empty interior, which an interior-point method needs (pinning a
//! swing foot with `0 <= f_z <= 0` would not).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use hexapod_kin::NUM_LEGS;
use nalgebra::{Matrix3, Vector3};

use super::{DistributionError, DistributorSettings, FrictionModel};

/// Number of force variables (3 per foot).
const N: usize = 3 * NUM_LEGS;

/// The numbers of one call, foot by foot: what fills `P`, `A` and `b`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FootData {
    /// In stance (its columns are in use).
    pub(crate) stance: bool,
    /// Lever arm `p_i - c` (m, world).
    pub(crate) arm: Vector3<f64>,
    /// Objective block `Q_i` (symmetric positive definite).
    pub(crate) q: Matrix3<f64>,
    /// Friction coefficient used in the cone or pyramid rows (the pyramid's `mu / sqrt 2`).
    pub(crate) mu: f64,
    /// Minimum normal force (N), if its row is in use.
    pub(crate) min: Option<f64>,
    /// Maximum normal force (N), if its row is in use.
    pub(crate) max: Option<f64>,
    /// World-frame Jacobian and joint-torque limits (N.m), if the torque rows are in use.
    pub(crate) torque: Option<(Matrix3<f64>, Vector3<f64>)>,
}

impl Default for FootData {
    fn default() -> Self {
        Self {
            stance: false,
            arm: Vector3::zeros(),
            q: Matrix3::identity(),
            mu: 0.5,
            min: None,
            max: None,
            torque: None,
        }
    }
}

/// Row layout, fixed at construction.
#[derive(Debug, Clone, Copy)]
struct Layout {
    friction: FrictionModel,
    min_rows: bool,
    max_rows: bool,
    torque_rows: bool,
    /// First row of each group.
    pyramid: usize,
    min: usize,
    max: usize,
    torque: usize,
    soc: usize,
    /// Number of rows.
    m: usize,
}

impl Layout {
    fn new(s: &DistributorSettings) -> Self {
        let pyramid = 6;
        let pyramid_rows = if s.friction == FrictionModel::Pyramid {
            4 * NUM_LEGS
        } else {
            0
        };
        let min = pyramid + pyramid_rows;
        let max = min + if s.min_normal_force_rows { NUM_LEGS } else { 0 };
        let torque = max + if s.max_normal_force_rows { NUM_LEGS } else { 0 };
        let soc = torque + if s.torque_limit_rows { 6 * NUM_LEGS } else { 0 };
        let m = soc
            + if s.friction == FrictionModel::Cone {
                3 * NUM_LEGS
            } else {
                0
            };
        Self {
            friction: s.friction,
            min_rows: s.min_normal_force_rows,
            max_rows: s.max_normal_force_rows,
            torque_rows: s.torque_limit_rows,
            pyramid,
            min,
            max,
            torque,
            soc,
            m,
        }
    }

    fn cones(&self) -> Vec<SupportedConeT<f64>> {
        let mut cones = vec![SupportedConeT::ZeroConeT(6)];
        if self.soc > self.pyramid {
            cones.push(SupportedConeT::NonnegativeConeT(self.soc - self.pyramid));
        }
        if self.friction == FrictionModel::Cone {
            cones.extend((0..NUM_LEGS).map(|_| SupportedConeT::SecondOrderConeT(3)));
        }
        cones
    }

    /// Visits the entries of `A` in compressed-column order (column by column, rows
    /// ascending), with their values for `feet`. The same walk builds the pattern at set-up
    /// and writes the values each call, so the two always agree.
    #[inline]
    fn visit_a(&self, feet: &[FootData; NUM_LEGS], mut emit: impl FnMut(usize, usize, f64)) {
        for (i, foot) in feet.iter().enumerate() {
            let on = if foot.stance { 1.0 } else { 0.0 };
            let r = foot.arm * on;
            // [r]x: column k holds d(r x f)/d f_k.
            let skew = r.cross_matrix();
            for k in 0..3 {
                let col = 3 * i + k;
                emit(k, col, on);
                for j in (0..3).filter(|&j| j != k) {
                    emit(3 + j, col, skew[(j, k)]);
                }
                if self.friction == FrictionModel::Pyramid {
                    let row = self.pyramid + 4 * i;
                    match k {
                        0 => {
                            emit(row, col, on);
                            emit(row + 1, col, -on);
                        }
                        1 => {
                            emit(row + 2, col, on);
                            emit(row + 3, col, -on);
                        }
                        _ => (0..4).for_each(|t| emit(row + t, col, -foot.mu * on)),
                    }
                }
                if self.min_rows && k == 2 {
                    let used = foot.stance && foot.min.is_some();
                    emit(self.min + i, col, if used { -1.0 } else { 0.0 });
                }
                if self.max_rows && k == 2 {
                    let used = foot.stance && foot.max.is_some();
                    emit(self.max + i, col, if used { 1.0 } else { 0.0 });
                }
                if self.torque_rows {
                    let j = match (foot.stance, &foot.torque) {
                        (true, Some((j, _))) => *j,
                        _ => Matrix3::zeros(),
                    };
                    for joint in 0..3 {
                        // (J^T f)_joint = sum_k J[(k, joint)] f_k.
                        emit(self.torque + 6 * i + 2 * joint, col, -j[(k, joint)]);
                        emit(self.torque + 6 * i + 2 * joint + 1, col, j[(k, joint)]);
                    }
                }
                if self.friction == FrictionModel::Cone {
                    let row = self.soc + 3 * i;
                    match k {
                        0 => emit(row + 1, col, -on),
                        1 => emit(row + 2, col, -on),
                        _ => emit(row, col, -foot.mu * on),
                    }
                }
            }
        }
    }

    /// Writes `b` for `feet` and the wrench `h` (force N, moment N.m).
    fn fill_b(&self, feet: &[FootData; NUM_LEGS], h: &[f64; 6], b: &mut [f64]) {
        b[..6].copy_from_slice(h);
        for (i, foot) in feet.iter().enumerate() {
            if self.friction == FrictionModel::Pyramid {
                let v = if foot.stance { 0.0 } else { 1.0 };
                b[self.pyramid + 4 * i..self.pyramid + 4 * i + 4].fill(v);
            }
            if self.min_rows {
                b[self.min + i] = match (foot.stance, foot.min) {
                    (true, Some(min)) => -min,
                    _ => 1.0,
                };
            }
            if self.max_rows {
                b[self.max + i] = match (foot.stance, foot.max) {
                    (true, Some(max)) => max,
                    _ => 1.0,
                };
            }
            if self.torque_rows {
                let rows = &mut b[self.torque + 6 * i..self.torque + 6 * i + 6];
                match (foot.stance, &foot.torque) {
                    (true, Some((_, limits))) => {
                        for joint in 0..3 {
                            rows[2 * joint] = limits[joint];
                            rows[2 * joint + 1] = limits[joint];
                        }
                    }
                    _ => rows.fill(1.0),
                }
            }
            if self.friction == FrictionModel::Cone {
                let row = self.soc + 3 * i;
                b[row] = if foot.stance { 0.0 } else { 1.0 };
                b[row + 1] = 0.0;
                b[row + 2] = 0.0;
            }
        }
    }
}

/// Visits the upper triangle of `P` (block diagonal, one dense 3x3 block per foot) in
/// compressed-column order.
#[inline]
fn visit_p(feet: &[FootData; NUM_LEGS], mut emit: impl FnMut(usize, usize, f64)) {
    for (i, foot) in feet.iter().enumerate() {
        for k in 0..3 {
            for j in 0..=k {
                emit(3 * i + j, 3 * i + k, foot.q[(j, k)]);
            }
        }
    }
}

/// Builds a CSC matrix from entries visited in compressed-column order.
fn csc(
    m: usize,
    n: usize,
    visit: impl FnOnce(&mut dyn FnMut(usize, usize, f64)),
) -> CscMatrix<f64> {
    let mut colptr = vec![0usize; n + 1];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    visit(&mut |row, col, value| {
        debug_assert!(row < m && col < n);
        colptr[col + 1] += 1;
        rowval.push(row);
        nzval.push(value);
    });
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

/// What Clarabel returned.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ConicResult {
    pub(crate) status: SolverStatus,
    pub(crate) iterations: u32,
}

/// The Clarabel solver of the distributor, with the value buffers it is updated from.
pub(crate) struct ConicProblem {
    layout: Layout,
    solver: DefaultSolver<f64>,
    p: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl std::fmt::Debug for ConicProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConicProblem")
            .field("rows", &self.layout.m)
            .field("a_nonzeros", &self.a.len())
            .finish_non_exhaustive()
    }
}

/// A nominal request used only to give the set-up data representative magnitudes (for
/// Clarabel's equilibration, if enabled): six feet on a 0.2 m circle 0.15 m below the centre
/// of mass, 26 N of weight, unit force weights, `mu = 0.5`, 0.1 m Jacobians, 30 N and 1.5 N.m
/// limits.
fn nominal_feet(layout: &Layout) -> ([FootData; NUM_LEGS], [f64; 6]) {
    let feet = std::array::from_fn(|i| {
        let angle = std::f64::consts::PI / 3.0 * i as f64;
        FootData {
            stance: true,
            arm: Vector3::new(0.2 * angle.cos(), 0.2 * angle.sin(), -0.15),
            q: Matrix3::identity(),
            mu: 0.5,
            min: layout.min_rows.then_some(0.5),
            max: layout.max_rows.then_some(30.0),
            torque: layout
                .torque_rows
                .then_some((Matrix3::from_diagonal_element(0.1), Vector3::repeat(1.5))),
        }
    });
    (feet, [0.0, 0.0, 26.0, 0.0, 0.0, 0.0])
}

impl ConicProblem {
    /// Sets the problem up once (pattern, symbolic factorization, workspaces).
    pub(crate) fn new(settings: &DistributorSettings) -> Result<Self, DistributionError> {
        let layout = Layout::new(settings);
        let (feet, h) = nominal_feet(&layout);
        let p = csc(N, N, |emit| visit_p(&feet, emit));
        let a = csc(layout.m, N, |emit| layout.visit_a(&feet, emit));
        let mut b = vec![0.0; layout.m];
        layout.fill_b(&feet, &h, &mut b);
        let tol = settings.tolerance;
        let clarabel: DefaultSettings<f64> = DefaultSettingsBuilder::default()
            .verbose(false)
            // Data updates are refused once presolve or zero-dropping changed the structure.
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .equilibrate_enable(settings.equilibrate)
            .max_iter(settings.max_iterations)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .direct_solve_method("qdldl".to_owned())
            .iterative_refinement_enable(settings.iterative_refinement)
            .build()
            .map_err(|e| DistributionError::SolverSetup(e.to_string()))?;
        let q = vec![0.0; N];
        let solver = DefaultSolver::new(&p, &q, &a, &b, &layout.cones(), clarabel)
            .map_err(|e| DistributionError::SolverSetup(e.to_string()))?;
        Ok(Self {
            layout,
            solver,
            p: p.nzval,
            a: a.nzval,
            b,
        })
    }

    /// Rewrites `P`, `A` and `b` in place for `feet` and the wrench `h`, and solves.
    /// Allocation-free on this side; Clarabel's own solve keeps timers that may allocate.
    pub(crate) fn solve(&mut self, feet: &[FootData; NUM_LEGS], h: &[f64; 6]) -> ConicResult {
        let mut k = 0;
        let p = &mut self.p;
        visit_p(feet, |_, _, v| {
            p[k] = v;
            k += 1;
        });
        let mut k = 0;
        let a = &mut self.a;
        self.layout.visit_a(feet, |_, _, v| {
            a[k] = v;
            k += 1;
        });
        self.layout.fill_b(feet, h, &mut self.b);
        // The sizes always match the set-up pattern and presolve is off, so the updates
        // cannot be refused; a refusal would be a bug of this module, reported as a failure.
        let updated = self.solver.update_P(&self.p).is_ok()
            && self.solver.update_A(&self.a).is_ok()
            && self.solver.update_b(&self.b).is_ok();
        if !updated {
            return ConicResult {
                status: SolverStatus::NumericalError,
                iterations: 0,
            };
        }
        self.solver.solve();
        ConicResult {
            status: self.solver.solution.status,
            iterations: self.solver.solution.iterations,
        }
    }

    /// The forces of the last solve (N, world), read from Clarabel's primal solution.
    pub(crate) fn forces(&self, out: &mut [Vector3<f64>; NUM_LEGS]) {
        let x = &self.solver.solution.x;
        for (i, f) in out.iter_mut().enumerate() {
            *f = Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        }
    }

    /// The matrices and vectors of the last update, unscaled, for tests that compare with a
    /// fresh solver: `(P, A, b, cones)`.
    #[cfg(test)]
    pub(crate) fn data(
        &self,
        feet: &[FootData; NUM_LEGS],
        h: &[f64; 6],
    ) -> (
        CscMatrix<f64>,
        CscMatrix<f64>,
        Vec<f64>,
        Vec<SupportedConeT<f64>>,
    ) {
        let p = csc(N, N, |emit| visit_p(feet, emit));
        let a = csc(self.layout.m, N, |emit| self.layout.visit_a(feet, emit));
        let mut b = vec![0.0; self.layout.m];
        self.layout.fill_b(feet, h, &mut b);
        (p, a, b, self.layout.cones())
    }

    /// The Clarabel settings in use.
    #[cfg(test)]
    pub(crate) fn clarabel_settings(&self) -> DefaultSettings<f64> {
        self.solver.settings().clone()
    }
}

#[cfg(test)]
mod tests {
    //! Clarabel's own `data_updating` test pattern: a solver updated in place answers as a
    //! solver built fresh from the same matrices.

    use super::*;

    fn feet(seed: usize, settings: &DistributorSettings) -> ([FootData; NUM_LEGS], [f64; 6]) {
        let layout = Layout::new(settings);
        let (mut feet, mut h) = nominal_feet(&layout);
        for (i, foot) in feet.iter_mut().enumerate() {
            let t = (seed * 7 + i) as f64;
            foot.stance = !(seed + i).is_multiple_of(4);
            foot.arm += Vector3::new(0.02 * t.sin(), 0.02 * t.cos(), 0.01 * (2.0 * t).sin());
            foot.mu = 0.4 + 0.1 * (seed % 3) as f64;
            foot.q = Matrix3::identity() * (1.0 + 0.2 * i as f64);
            foot.min = foot
                .min
                .map(|_| 0.5 * (seed % 2) as f64)
                .filter(|&m| m > 0.0);
        }
        // A sideways and forward push that makes some cones active.
        h[0] = 8.0 + seed as f64;
        h[1] = -4.0;
        h[5] = 0.2;
        (feet, h)
    }

    #[test]
    fn updated_solver_equals_fresh_solver() {
        for (friction, equilibrate) in [
            (FrictionModel::Cone, false),
            (FrictionModel::Pyramid, false),
            (FrictionModel::Cone, true),
            (FrictionModel::Pyramid, true),
        ] {
            // Without equilibration both solvers see the same numbers and must agree bit for
            // bit; with it, their scalings differ (set-up data against these data) and they
            // agree to the accuracy of a tight tolerance.
            let settings = DistributorSettings {
                friction,
                max_normal_force_rows: true,
                torque_limit_rows: true,
                equilibrate,
                tolerance: if equilibrate { 1e-11 } else { 1e-8 },
                max_iterations: 100,
                ..Default::default()
            };
            let mut problem = ConicProblem::new(&settings).unwrap();
            let mut solved = 0;
            for seed in 0..8 {
                let (feet, h) = feet(seed, &settings);
                let result = problem.solve(&feet, &h);
                let mut updated = [Vector3::zeros(); NUM_LEGS];
                problem.forces(&mut updated);
                let (p, a, b, cones) = problem.data(&feet, &h);
                let q = vec![0.0; N];
                let mut fresh =
                    DefaultSolver::new(&p, &q, &a, &b, &cones, problem.clarabel_settings())
                        .unwrap();
                fresh.solve();
                assert_eq!(fresh.solution.status, result.status, "seed {seed}");
                if result.status != SolverStatus::Solved {
                    continue;
                }
                solved += 1;
                if !equilibrate {
                    assert_eq!(fresh.solution.iterations, result.iterations);
                }
                for i in 0..NUM_LEGS {
                    let f = Vector3::from_column_slice(&fresh.solution.x[3 * i..3 * i + 3]);
                    if equilibrate {
                        assert!((f - updated[i]).norm() < 1e-5, "seed {seed} foot {i}");
                    } else {
                        assert_eq!(f, updated[i], "seed {seed} foot {i}");
                    }
                    if !feet[i].stance {
                        assert!(updated[i].norm() < 1e-12 && f.norm() < 1e-12);
                    }
                }
            }
            assert!(solved >= 4, "{solved} of 8 solved");
        }
    }

    #[test]
    fn the_walk_visits_the_set_up_pattern() {
        let settings = DistributorSettings {
            friction: FrictionModel::Pyramid,
            min_normal_force_rows: true,
            max_normal_force_rows: true,
            torque_limit_rows: true,
            ..Default::default()
        };
        let layout = Layout::new(&settings);
        let (feet, _) = nominal_feet(&layout);
        let a = csc(layout.m, N, |emit| layout.visit_a(&feet, emit));
        assert!(a.check_format().is_ok());
        let p = csc(N, N, |emit| visit_p(&feet, emit));
        assert!(p.check_format().is_ok());
        for col in 0..N {
            for k in p.colptr[col]..p.colptr[col + 1] {
                assert!(p.rowval[k] <= col, "P must be upper triangular");
            }
        }
        // Rows: 6 equalities, 24 pyramid, 6 + 6 bounds, 36 torque.
        assert_eq!(layout.m, 6 + 24 + 12 + 36);
    }
}
