//! An exact active-set solve for the common case where the minimum-norm forces leave a few
//! friction cones or bounds: guess which constraints hold with equality, solve the KKT
//! conditions of that guess by Newton's method (the cone's surface is curved), update the guess
//! from the multipliers' signs and the violated constraints, and stop when every KKT condition
//! of the full problem is verified. The problem is convex, so a verified KKT point is its
//! optimum; anything else (no convergence within a few rounds, a singular system, a foot heading
//! for the cone's apex with a bound that forbids it) returns `None`, and the caller hands the
//! request to Clarabel.
//!
//! Conventions: each inequality is `g(f_i) <= 0` with multiplier `nu >= 0`, the Lagrangian is
//! `sum f_i^T Q_i f_i - lambda^T (G f - h) + sum nu g`. A foot at the cone's apex (`f_i = 0`,
//! where the cone's gradient is undefined) is held by the three equalities `f_i = 0`, whose
//! multiplier `nu` (3) is dual-feasible when `-nu` lies in the dual cone.

use hexapod_kin::NUM_LEGS;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::FrictionModel;
use super::closed_form::Prepared;

/// Rounds of guess updates before giving up.
const MAX_ROUNDS: usize = 8;
/// Newton steps per round before giving up.
const MAX_NEWTON: usize = 12;
/// Relative convergence tolerance of the Newton iteration.
const NEWTON_TOLERANCE: f64 = 1e-11;
/// Relative tolerance of the final KKT verification (primal violations against the force
/// scale, multipliers against the objective-gradient scale).
const KKT_TOLERANCE: f64 = 1e-10;

/// One inequality of one foot, `g(f) <= 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// `|(f_x, f_y)| - mu f_z`.
    Cone,
    /// Pyramid face `s f_axis - mu' f_z`: index `2 axis + (s < 0)`.
    Face(u8),
    /// `f_min - f_z`.
    Min,
    /// `f_z - f_max`.
    Max,
    /// `s (J^T f)_joint - L_joint`: index `2 joint + (s < 0)`.
    Torque(u8),
}

/// World-frame leg Jacobians (m/rad) and each leg's joint-torque limits (N.m).
pub(crate) type TorqueLimits<'a> = (&'a [Matrix3<f64>; NUM_LEGS], &'a [Vector3<f64>; NUM_LEGS]);

/// The constraints of one call, foot by foot.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits<'a> {
    /// Friction model.
    pub(crate) friction: FrictionModel,
    /// Coefficient of the cone (`mu`) or of the pyramid's faces (`mu / sqrt 2`).
    pub(crate) mu: f64,
    /// `f_min` (N), if above zero.
    pub(crate) min: Option<f64>,
    /// `f_max` (N).
    pub(crate) max: Option<f64>,
    /// World-frame Jacobians and the torque limits (N.m).
    pub(crate) torque: Option<TorqueLimits<'a>>,
}

/// Value, gradient and Hessian of a constraint at `f` (`None` where the cone's gradient is
/// undefined, at `f_t = 0`).
#[inline]
fn eval(
    kind: Kind,
    f: &Vector3<f64>,
    leg: usize,
    l: &Limits,
) -> Option<(f64, Vector3<f64>, Matrix3<f64>)> {
    let z = Vector3::z();
    Some(match kind {
        Kind::Cone => {
            let t = f.x.hypot(f.y);
            if t <= 1e-12 * f.norm().max(f64::MIN_POSITIVE) {
                return None;
            }
            let (ux, uy) = (f.x / t, f.y / t);
            #[rustfmt::skip]
            let h = Matrix3::new(
                (1.0 - ux * ux) / t, -ux * uy / t,        0.0,
                -ux * uy / t,        (1.0 - uy * uy) / t, 0.0,
                0.0,                 0.0,                 0.0,
            );
            (t - l.mu * f.z, Vector3::new(ux, uy, -l.mu), h)
        }
        Kind::Face(k) => {
            let (axis, sign) = ((k / 2) as usize, if k % 2 == 0 { 1.0 } else { -1.0 });
            let mut a = -l.mu * z;
            a[axis] += sign;
            (a.dot(f), a, Matrix3::zeros())
        }
        Kind::Min => (l.min.unwrap_or(0.0) - f.z, -z, Matrix3::zeros()),
        Kind::Max => (f.z - l.max.unwrap_or(f64::INFINITY), z, Matrix3::zeros()),
        Kind::Torque(k) => {
            let (joint, sign) = ((k / 2) as usize, if k % 2 == 0 { 1.0 } else { -1.0 });
            let (j, limits) = l.torque?;
            let a = j[leg].column(joint).into_owned() * sign;
            (a.dot(f) - limits[leg][joint], a, Matrix3::zeros())
        }
    })
}

/// The candidate constraints of a foot.
fn candidates(l: &Limits) -> impl Iterator<Item = Kind> + 'static {
    let friction: &'static [Kind] = match l.friction {
        FrictionModel::Cone => &[Kind::Cone],
        FrictionModel::Pyramid => &[Kind::Face(0), Kind::Face(1), Kind::Face(2), Kind::Face(3)],
    };
    let min = l.min.map(|_| Kind::Min);
    let max = l.max.map(|_| Kind::Max);
    let torque = if l.torque.is_some() { 0..6 } else { 0..0 };
    friction
        .iter()
        .copied()
        .chain(min)
        .chain(max)
        .chain(torque.map(Kind::Torque))
}

/// Two constraints that cannot hold together (opposite faces, opposite torque signs, both
/// normal bounds).
fn excludes(a: Kind, b: Kind) -> bool {
    match (a, b) {
        (Kind::Face(x), Kind::Face(y)) | (Kind::Torque(x), Kind::Torque(y)) => x / 2 == y / 2,
        (Kind::Min, Kind::Max) | (Kind::Max, Kind::Min) => true,
        _ => false,
    }
}

/// The working set of one foot: at the apex (`f = 0`), or up to three active inequalities.
#[derive(Debug, Clone, Copy)]
struct Working {
    apex: bool,
    kinds: [Kind; 3],
    count: usize,
    /// Multipliers of the active constraints (of `f = 0` at the apex).
    nu: Vector3<f64>,
}

impl Default for Working {
    fn default() -> Self {
        Self {
            apex: false,
            kinds: [Kind::Cone; 3],
            count: 0,
            nu: Vector3::zeros(),
        }
    }
}

impl Working {
    fn contains(&self, kind: Kind) -> bool {
        self.kinds[..self.count].contains(&kind)
    }

    fn remove(&mut self, slot: usize) {
        for s in slot..self.count - 1 {
            self.kinds[s] = self.kinds[s + 1];
            self.nu[s] = self.nu[s + 1];
        }
        self.count -= 1;
        self.nu[self.count] = 0.0;
    }
}

/// Outcome of the Newton iteration for one working set.
enum Newton {
    Converged,
    /// A foot's cone constraint met `f_t = 0`: it belongs at the apex.
    Apex(usize),
    Failed,
}

/// Solver state: forces, equality multipliers, working sets.
struct State<'a> {
    p: &'a Prepared,
    l: &'a Limits<'a>,
    f: [Vector3<f64>; NUM_LEGS],
    lambda: Vector6<f64>,
    work: [Working; NUM_LEGS],
    /// Scales: force (N), objective gradient (N), moment (N.m).
    force_scale: f64,
    gradient_scale: f64,
    moment_scale: f64,
    /// Newton has converged once: `lambda` and the multipliers belong to the current point.
    converged: bool,
}

impl State<'_> {
    /// Newton's method on the KKT conditions of the current working sets. Each step
    /// eliminates every foot's force and multipliers (a 3x3 block and at most three active
    /// constraints, by its Schur complement), which leaves a 6x6 system for `dlambda`:
    /// per foot, with `H` the Lagrangian's Hessian, `A` the active gradients, `b = -r + G^T
    /// dlambda`, `M = A^T H^-1 A`: `dnu = M^-1 (A^T H^-1 b + g)`, `df = H^-1 (b - A dnu)`.
    fn newton(&mut self) -> Newton {
        for _ in 0..MAX_NEWTON {
            let mut s = Matrix6::zeros();
            let mut rhs_s = Vector6::zeros();
            // Per foot: df = df0 + P G^T dlambda, dnu = dnu0 + Y G^T dlambda.
            let mut parts = [(
                Vector3::zeros(),
                Matrix3::zeros(),
                Vector3::zeros(),
                Matrix3::zeros(),
            ); NUM_LEGS];
            let mut worst_r: f64 = 0.0;
            let mut worst_g: f64 = 0.0;
            let lambda_f = self.lambda.fixed_rows::<3>(0).into_owned();
            let lambda_m = self.lambda.fixed_rows::<3>(3).into_owned();
            for i in (0..NUM_LEGS).filter(|&i| self.p.stance[i]) {
                let w = &self.work[i];
                let f = &self.f[i];
                let arm = &self.p.arms[i];
                let mut h = 2.0 * self.p.q[i];
                // r = 2 Q f - G^T lambda + A nu, G^T lambda = lambda_f - arm x lambda_m.
                let mut r = h * f - (lambda_f - arm.cross(&lambda_m));
                let mut a = Matrix3::zeros();
                let mut g = Vector3::zeros();
                let rows = if w.apex { 3 } else { w.count };
                for c in 0..rows {
                    let (value, gradient, hessian) = if w.apex {
                        (f[c], Vector3::ith(c, 1.0), Matrix3::zeros())
                    } else {
                        match eval(w.kinds[c], f, i, self.l) {
                            Some(v) => v,
                            None => return Newton::Apex(i),
                        }
                    };
                    r += gradient * w.nu[c];
                    h += hessian * w.nu[c];
                    a.set_column(c, &gradient);
                    g[c] = value;
                    worst_g = worst_g.max(value.abs());
                }
                worst_r = worst_r.max(r.norm());
                let Some(h_inv) = h.try_inverse() else {
                    return Newton::Failed;
                };
                let ha = h_inv * a;
                let mut m = a.transpose() * ha;
                for c in rows..3 {
                    m[(c, c)] = 1.0;
                }
                let Some(m_inv) = m.try_inverse() else {
                    return Newton::Failed;
                };
                let y = m_inv * ha.transpose();
                let p = h_inv - ha * y;
                let nu0 = y * (-r) + m_inv * g;
                let f0 = h_inv * (-r) - ha * nu0;
                // G P G^T = [[P, P R^T], [R P, R P R^T]] with R = [arm]x.
                let rm = arm.cross_matrix();
                let b = rm * p;
                let mut block = s.fixed_view_mut::<3, 3>(0, 0);
                block += p;
                let mut block = s.fixed_view_mut::<3, 3>(3, 0);
                block += b;
                let mut block = s.fixed_view_mut::<3, 3>(0, 3);
                block += b.transpose();
                let mut block = s.fixed_view_mut::<3, 3>(3, 3);
                block -= b * rm;
                let mut top = rhs_s.fixed_rows_mut::<3>(0);
                top += f0;
                let mut bottom = rhs_s.fixed_rows_mut::<3>(3);
                bottom += arm.cross(&f0);
                parts[i] = (f0, p, nu0, y);
            }
            let residual = self.p.wrench - self.p.wrench_of(&self.f);
            let converged = worst_r <= NEWTON_TOLERANCE * self.gradient_scale
                && worst_g <= NEWTON_TOLERANCE * self.force_scale
                && residual.fixed_rows::<3>(0).norm() <= NEWTON_TOLERANCE * self.force_scale
                && residual.fixed_rows::<3>(3).norm() <= NEWTON_TOLERANCE * self.moment_scale;
            if converged {
                return Newton::Converged;
            }
            let Some(d_lambda) = s.lu().solve(&(residual - rhs_s)) else {
                return Newton::Failed;
            };
            let (dl_f, dl_m) = (
                d_lambda.fixed_rows::<3>(0).into_owned(),
                d_lambda.fixed_rows::<3>(3).into_owned(),
            );
            for i in (0..NUM_LEGS).filter(|&i| self.p.stance[i]) {
                let (f0, p, nu0, y) = &parts[i];
                let gl = dl_f - self.p.arms[i].cross(&dl_m);
                self.f[i] += f0 + p * gl;
                let d_nu = nu0 + y * gl;
                let w = &mut self.work[i];
                let rows = if w.apex { 3 } else { w.count };
                for c in 0..rows {
                    w.nu[c] += d_nu[c];
                }
                if !self.f[i].iter().all(|v| v.is_finite()) {
                    return Newton::Failed;
                }
            }
            self.lambda += d_lambda;
        }
        Newton::Failed
    }

    /// Whether `-nu` of an apex foot lies in the dual cone (with tolerance): the ground could
    /// hold the foot at zero force.
    fn apex_dual_feasible(&self, nu: &Vector3<f64>) -> bool {
        let y = -nu;
        let tol = KKT_TOLERANCE * self.gradient_scale;
        match self.l.friction {
            FrictionModel::Cone => self.l.mu * y.x.hypot(y.y) <= y.z + tol,
            FrictionModel::Pyramid => self.l.mu * (y.x.abs() + y.y.abs()) <= y.z + tol,
        }
    }

    /// Updates the working sets from the current point: drops constraints with negative
    /// multipliers, adds the most violated constraint of each foot. Returns whether anything
    /// changed (nothing changed: every KKT condition holds).
    fn update_working_sets(&mut self) -> Option<bool> {
        let mut changed = false;
        let nu_tol = KKT_TOLERANCE * self.gradient_scale;
        let g_tol = KKT_TOLERANCE * self.force_scale;
        for i in (0..NUM_LEGS).filter(|&i| self.p.stance[i]) {
            let f = self.f[i];
            if self.work[i].apex {
                if !self.apex_dual_feasible(&self.work[i].nu) {
                    self.work[i] = Working::default();
                    changed = true;
                }
                continue;
            }
            let l = self.l;
            let (moment_scale, force_scale) = (self.moment_scale, self.force_scale);
            let w = &mut self.work[i];
            // Drop the most negative multiplier.
            let worst = (0..w.count)
                .filter(|&c| w.nu[c] < -nu_tol)
                .min_by(|&a, &b| w.nu[a].total_cmp(&w.nu[b]));
            if let Some(slot) = worst {
                w.remove(slot);
                changed = true;
                continue;
            }
            // A foot that would need to pull goes to the apex, if a zero force is allowed.
            if f.z < -g_tol && l.min.is_none() {
                *w = Working {
                    apex: true,
                    ..Working::default()
                };
                changed = true;
                continue;
            }
            // Add the most violated constraint.
            let mut most: Option<(Kind, f64)> = None;
            for kind in candidates(l) {
                if w.contains(kind) {
                    continue;
                }
                let g = match eval(kind, &f, i, l) {
                    Some((g, _, _)) => g,
                    // f_t = 0 with the cone violated means f_z < 0: handled above.
                    None => -f64::INFINITY,
                };
                let scale = if matches!(kind, Kind::Torque(_)) {
                    moment_scale / force_scale.max(f64::MIN_POSITIVE)
                } else {
                    1.0
                };
                if g > g_tol * scale && most.is_none_or(|(_, m)| g > m) {
                    most = Some((kind, g));
                }
            }
            if let Some((kind, _)) = most {
                // A constraint that cannot hold with one already active, or a fourth one:
                // beyond this method (degenerate); Clarabel takes over.
                if w.count == 3 || w.kinds[..w.count].iter().any(|&k| excludes(k, kind)) {
                    return None;
                }
                w.kinds[w.count] = kind;
                w.nu[w.count] = 0.0;
                w.count += 1;
                changed = true;
            }
        }
        Some(changed)
    }
}

/// The optimum by the active-set method, starting from the minimum-norm forces `start`, or
/// `None` if the method cannot verify one (the caller then calls Clarabel).
pub(crate) fn solve(
    p: &Prepared,
    l: &Limits,
    start: &[Vector3<f64>; NUM_LEGS],
) -> Option<[Vector3<f64>; NUM_LEGS]> {
    let force_scale = p.force().norm().max(f64::MIN_POSITIVE);
    let q_scale = (0..NUM_LEGS)
        .filter(|&i| p.stance[i])
        .map(|i| p.q[i].amax())
        .fold(0.0, f64::max);
    let length = p
        .arms
        .iter()
        .map(|a| a.norm())
        .fold(0.0, f64::max)
        .max(1e-3);
    let mut state = State {
        p,
        l,
        f: *start,
        lambda: Vector6::zeros(),
        work: [Working::default(); NUM_LEGS],
        force_scale,
        gradient_scale: 2.0 * q_scale * force_scale,
        moment_scale: p.moment().norm() + length * force_scale,
        converged: false,
    };
    for _ in 0..MAX_ROUNDS {
        let changed = state.update_working_sets()?;
        if !changed && state.converged {
            return Some(state.f);
        }
        loop {
            match state.newton() {
                Newton::Converged => break,
                Newton::Apex(i) => {
                    if l.min.is_some() {
                        return None;
                    }
                    state.work[i] = Working {
                        apex: true,
                        ..Working::default()
                    };
                }
                Newton::Failed => return None,
            }
        }
        state.converged = true;
    }
    None
}
