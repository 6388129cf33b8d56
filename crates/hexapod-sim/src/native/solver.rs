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
use nalgebra::{Vector3, Vector6};

use super::contact::Contact;

/// Largest step of the line search, in units of the Newton step.
const MAX_STEP: f64 = 1.5;
/// The line search stops when the cost's slope is this small against its slope at the start.
const LINE_SEARCH_TOLERANCE: f64 = 1e-10;
/// Most iterations of the line search.
const LINE_SEARCH_ITERATIONS: usize = 30;

/// The solver's work buffers, reused by every step.
#[derive(Debug, Clone)]
pub(crate) struct Solver {
    /// The contacts of the step.
    pub(crate) contacts: Vec<Contact>,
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

/// The base and leg parts of a velocity for `contact`.
#[inline]
fn parts(contact: &Contact, v: &Tangent) -> (Vector6<f64>, Vector3<f64>) {
    let base = v.fixed_rows::<6>(0).into_owned();
    let leg = contact
        .leg
        .map_or(Vector3::zeros(), |k| v.fixed_rows::<3>(6 + 3 * k).into_owned());
    (base, leg)
}

impl Solver {
    /// Buffers for up to `capacity` contacts.
    pub(crate) fn new(capacity: usize) -> Self {
        Self {
            contacts: Vec::with_capacity(capacity),
            hessian: MassMatrix::zeros(),
            factor: ArrowheadFactor::default(),
            iterations: 0,
        }
    }

    /// The contact velocity of `contact` at `v`.
    fn contact_velocity(contact: &Contact, v: &Tangent) -> Vector3<f64> {
        let (base, leg) = parts(contact, v);
        contact.velocity(&base, &leg)
    }

    /// The total cost `l(v)`.
    fn cost(&self, problem: &Problem, v: &Tangent) -> f64 {
        let dv = v - problem.free;
        let contacts: f64 = self
            .contacts
            .iter()
            .map(|c| c.response(&Self::contact_velocity(c, v)).cost)
            .sum();
        0.5 * dv.dot(&(problem.a * dv)) + contacts
    }

    /// Minimizes `l` from the better of `guess` and `v*`; returns the velocity and leaves each
    /// contact's impulse there in [`Contact::impulse`].
    pub(crate) fn solve(&mut self, problem: &Problem, guess: &Tangent) -> Result<Tangent, DynError> {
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
            // The gradient A (v - v*) - J^T gamma and the Hessian A + J^T G J.
            let av = a * v;
            let mut contact_force = Tangent::zeros();
            self.hessian.copy_from(a);
            for c in &mut self.contacts {
                let (base, leg) = parts(c, &v);
                let r = c.response(&c.velocity(&base, &leg));
                c.impulse = r.impulse;
                add_transpose_times(&mut contact_force, c, &r.impulse);
                add_hessian(&mut self.hessian, c, &r.hessian);
            }
            let gradient = av - a_free - contact_force;
            let size = av
                .component_mul(&scale)
                .norm()
                .max(contact_force.component_mul(&scale).norm());
            if gradient.component_mul(&scale).norm() <= problem.tolerance * size + 1e-300
                || self.iterations >= problem.max_iterations
            {
                return Ok(v);
            }
            self.iterations += 1;
            self.factor.factor(&self.hessian)?;
            let step = -self.factor.solve(&gradient);
            let alpha = self.line_search(problem, &v, &step, &gradient);
            v += step * alpha;
        }
    }

    /// The step length along `step` that minimizes `l(v + alpha step)`: a safeguarded Newton
    /// iteration on the slope, which is monotone and piecewise smooth.
    fn line_search(&self, problem: &Problem, v: &Tangent, step: &Tangent, gradient: &Tangent) -> f64 {
        let a_step = problem.a * step;
        let curvature = step.dot(&a_step);
        let offset = step.dot(&(problem.a * (v - problem.free)));
        let start_slope = gradient.dot(step);
        if start_slope >= 0.0 {
            return 0.0;
        }
        // Contact velocities at v and their rates along the step.
        let slope_at = |alpha: f64| -> (f64, f64) {
            let mut slope = offset + alpha * curvature;
            let mut second = curvature;
            for c in &self.contacts {
                let w = Self::contact_velocity(c, step);
                let r = c.response(&(Self::contact_velocity(c, v) + w * alpha));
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
fn add_hessian(h: &mut MassMatrix, contact: &Contact, g: &nalgebra::Matrix3<f64>) {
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
