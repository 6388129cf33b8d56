//! The contact problem of one step, solved by Newton's method.
//!
//! The velocity `v` at the end of the step minimizes
//!
//! ```text
//! l(v) = 1/2 (v - v*)^T A (v - v*) + sum_i l_i(J_i v),
//! ```
//!
//! with `A` the mass matrix plus the servos' implicit damping and stiffness, `v*` the velocity
//! without contacts, `J_i` contact i's Jacobian and `l_i` its cost ([`Contact::response`]),
//! whose gradient is minus the contact's impulse: at the minimum `A (v - v*) = sum_i J_i^T
//! gamma_i`, the momentum balance. `l` is convex and continuously differentiable, so Newton's
//! method with an exact line search converges from any start, in a few steps from the last
//! step's solution. Its Hessian `A + sum_i J_i^T G_i J_i` keeps the arrowhead sparsity of the
//! mass matrix (a contact couples only the base and its own leg), so each Newton step costs
//! one [`ArrowheadFactor`].

use hexapod_dyn::{ArrowheadFactor, DynError, MassMatrix, Tangent};
use nalgebra::{Matrix3, Vector3};

use super::contact::Contact;

/// Largest step of the line search, in units of the Newton step.
const MAX_STEP: f64 = 1.5;
/// The line search stops when the cost's slope is this small against its slope at the start.
const LINE_SEARCH_TOLERANCE: f64 = 1e-10;
/// Most iterations of the line search.
const LINE_SEARCH_ITERATIONS: usize = 30;
/// The first and the last relative raise of the Newton matrix's diagonal when rounding leaves
/// it short of positive definite ([`Solver::factor_hessian`]); each raise is a hundred times
/// the one before and they compound, to about 1 % in all.
const DIAGONAL_SHIFT: f64 = 1e-12;
/// See [`DIAGONAL_SHIFT`].
const MAX_DIAGONAL_SHIFT: f64 = 1e-2;

/// The solver's work buffers, reused by every step.
#[derive(Debug, Clone)]
pub(crate) struct Solver {
    /// The contacts of the step.
    pub(crate) contacts: Vec<Contact>,
    /// Per contact at the iterate: its velocity, its law's Hessian, and the velocity's rate
    /// along the Newton step.
    evaluated: Vec<(Vector3<f64>, Matrix3<f64>, Vector3<f64>)>,
    hessian: MassMatrix,
    factor: ArrowheadFactor,
    /// Newton iterations of the last solve.
    pub(crate) iterations: usize,
}

/// What one solve is given.
pub(crate) struct Problem<'a> {
    /// The matrix `A` (NV x NV, arrowhead).
    pub(crate) a: &'a MassMatrix,
    /// The velocity without contacts `v*`.
    pub(crate) free: &'a Tangent,
    /// Relative tolerance on the gradient.
    pub(crate) tolerance: f64,
    /// Most Newton iterations.
    pub(crate) max_iterations: usize,
}

/// The velocity of `contact` (its contact frame) at the robot velocity `v`.
#[inline]
fn contact_velocity(contact: &Contact, v: &Tangent) -> Vector3<f64> {
    let base = v.fixed_rows::<6>(0).into_owned();
    let leg = contact.leg.map_or(Vector3::zeros(), |k| {
        v.fixed_rows::<3>(6 + 3 * k).into_owned()
    });
    contact.base * base + contact.joints * leg
}

impl Solver {
    /// Buffers for up to `capacity` contacts.
    pub(crate) fn new(capacity: usize) -> Self {
        Self {
            contacts: Vec::with_capacity(capacity),
            evaluated: Vec::with_capacity(capacity),
            hessian: MassMatrix::zeros(),
            factor: ArrowheadFactor::default(),
            iterations: 0,
        }
    }

    /// The total cost `l(v)`.
    fn cost(&self, problem: &Problem, v: &Tangent) -> f64 {
        let dv = v - problem.free;
        let contacts: f64 = self
            .contacts
            .iter()
            .map(|c| c.response(&contact_velocity(c, v)).cost)
            .sum();
        0.5 * dv.dot(&(problem.a * dv)) + contacts
    }

    /// Minimizes `l` from the better of `guess` and `v*`; returns the velocity and leaves each
    /// contact's impulse there in [`Contact::impulse`].
    pub(crate) fn solve(
        &mut self,
        problem: &Problem,
        guess: &Tangent,
    ) -> Result<Tangent, DynError> {
        let a = problem.a;
        let mut v = *problem.free;
        self.iterations = 0;
        if self.contacts.is_empty() {
            return Ok(v);
        }
        if self.cost(problem, guess) < self.cost(problem, &v) {
            v = *guess;
        }
        let a_free = a * problem.free;
        // Scales of the convergence test: diag(A)^-1/2, per coordinate.
        let scale = Tangent::from_fn(|i, _| 1.0 / a[(i, i)].sqrt());
        loop {
            // The gradient A (v - v*) - J^T gamma; then, unless it is small enough, the
            // Hessian A + J^T G J and the Newton step.
            let av = a * v;
            let momentum = av - a_free;
            let mut contact_impulse = Tangent::zeros();
            self.evaluated.clear();
            for c in &mut self.contacts {
                let vc = contact_velocity(c, &v);
                let r = c.response(&vc);
                c.impulse = r.impulse;
                add_transpose_times(&mut contact_impulse, c, &r.impulse);
                self.evaluated.push((vc, r.hessian, Vector3::zeros()));
            }
            let gradient = momentum - contact_impulse;
            let size = av
                .component_mul(&scale)
                .norm()
                .max(contact_impulse.component_mul(&scale).norm());
            if gradient.component_mul(&scale).norm() <= problem.tolerance * size + 1e-300
                || self.iterations >= problem.max_iterations
            {
                return Ok(v);
            }
            self.iterations += 1;
            self.hessian.copy_from(a);
            for (c, (_, g, _)) in self.contacts.iter().zip(&self.evaluated) {
                add_hessian(&mut self.hessian, c, g);
            }
            self.factor_hessian()?;
            let step = -self.factor.solve(&gradient);
            for (c, (_, _, rate)) in self.contacts.iter().zip(&mut self.evaluated) {
                *rate = contact_velocity(c, &step);
            }
            let alpha = self.line_search(problem, &step, &momentum, &gradient);
            if alpha == 0.0 {
                // Not a descent direction at rounding level: nothing left to gain.
                return Ok(v);
            }
            v += step * alpha;
        }
    }

    /// Factorizes the Newton matrix. Stiff stiction makes its contact part many orders of
    /// magnitude larger than the legs' inertia, and rounding in the base's Schur complement
    /// can then leave it short of positive definite: the diagonal is then raised by a growing
    /// fraction of itself (from 1e-12, compounding), which keeps the step a descent direction
    /// for the exact line search.
    fn factor_hessian(&mut self) -> Result<(), DynError> {
        let mut shift = DIAGONAL_SHIFT;
        loop {
            match self.factor.factor(&self.hessian) {
                Ok(()) => return Ok(()),
                Err(e) if shift > MAX_DIAGONAL_SHIFT => return Err(e),
                Err(_) => {
                    for i in 0..self.hessian.nrows() {
                        self.hessian[(i, i)] *= 1.0 + shift;
                    }
                    shift *= 100.0;
                }
            }
        }
    }

    /// The step length along `step` that minimizes `l(v + alpha step)`, given the momentum
    /// part of the gradient `A (v - v*)` and the gradient at `v`: a safeguarded Newton
    /// iteration on the slope, which is monotone and piecewise smooth.
    fn line_search(
        &self,
        problem: &Problem,
        step: &Tangent,
        momentum: &Tangent,
        gradient: &Tangent,
    ) -> f64 {
        let curvature = step.dot(&(problem.a * step));
        let offset = step.dot(momentum);
        let start_slope = gradient.dot(step);
        if start_slope >= 0.0 {
            return 0.0;
        }
        let slope_at = |alpha: f64| -> (f64, f64) {
            let mut slope = offset + alpha * curvature;
            let mut second = curvature;
            for (c, (vc, _, w)) in self.contacts.iter().zip(&self.evaluated) {
                let r = c.response(&(vc + w * alpha));
                slope -= w.dot(&r.impulse);
                second += w.dot(&(r.hessian * w));
            }
            (slope, second)
        };
        let (mut low, mut high) = (0.0, f64::INFINITY);
        let mut alpha = 1.0;
        for _ in 0..LINE_SEARCH_ITERATIONS {
            let (slope, second) = slope_at(alpha);
            if slope.abs() <= LINE_SEARCH_TOLERANCE * -start_slope {
                return alpha;
            }
            if slope < 0.0 {
                if alpha >= MAX_STEP {
                    return MAX_STEP;
                }
                low = alpha;
            } else {
                high = alpha;
            }
            let mut next = alpha - slope / second;
            if !(next > low && next < high) {
                next = if high.is_finite() {
                    0.5 * (low + high)
                } else {
                    2.0 * alpha
                };
            }
            alpha = next.min(MAX_STEP);
        }
        alpha
    }
}

/// `f += J^T impulse` for `contact`.
fn add_transpose_times(f: &mut Tangent, contact: &Contact, impulse: &Vector3<f64>) {
    let base = contact.base.tr_mul(impulse);
    for i in 0..6 {
        f[i] += base[i];
    }
    if let Some(k) = contact.leg {
        let leg = contact.joints.tr_mul(impulse);
        for i in 0..3 {
            f[6 + 3 * k + i] += leg[i];
        }
    }
}

/// `h += J^T G J` for `contact`: the base block, the leg block and their couplings.
fn add_hessian(h: &mut MassMatrix, contact: &Contact, g: &Matrix3<f64>) {
    let gb = g * contact.base;
    let base = contact.base.tr_mul(&gb);
    for j in 0..6 {
        for i in 0..6 {
            h[(i, j)] += base[(i, j)];
        }
    }
    if let Some(k) = contact.leg {
        let at = 6 + 3 * k;
        let gl = g * contact.joints;
        let leg = contact.joints.tr_mul(&gl);
        let coupling = contact.base.tr_mul(&gl);
        for j in 0..3 {
            for i in 0..3 {
                h[(at + i, at + j)] += leg[(i, j)];
            }
            for i in 0..6 {
                h[(i, at + j)] += coupling[(i, j)];
                h[(at + j, i)] += coupling[(i, j)];
            }
        }
    }
}
