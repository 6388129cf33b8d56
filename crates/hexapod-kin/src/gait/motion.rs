//! The time functions of the walk: quintic polynomials (swing paths, command blends), the
//! swing's lift profile, planar rigid motions of the body and their integration.

use nalgebra::{Vector2, Vector3};

/// `S(x) = 10 x^3 - 15 x^4 + 6 x^5` and its first two derivatives: the rest-to-rest quintic
/// from `S(0) = 0` to `S(1) = 1` with `S' = S'' = 0` at both ends.
#[inline]
pub fn smoothstep5(x: f64) -> (f64, f64, f64) {
    let x2 = x * x;
    (
        x2 * x * (10.0 + x * (-15.0 + 6.0 * x)),
        x2 * (30.0 + x * (-60.0 + 30.0 * x)),
        x * (60.0 + x * (-180.0 + 120.0 * x)),
    )
}

/// Height above the ground (m) and its first two time derivatives of a swing foot at swing
/// fraction `u` in `[0, 1]`, for a swing of `duration` s and apex `height` m: two quintics,
/// `height * S(2u)` up to the apex at mid-swing and `height * S(2 - 2u)` down, so that the
/// height, its velocity and acceleration are zero at lift-off and touch-down, and the
/// velocity and acceleration are zero at the apex, where the height is exactly `height`.
#[inline]
pub(crate) fn lift(u: f64, duration: f64, height: f64) -> (f64, f64, f64) {
    let u = u.clamp(0.0, 1.0);
    let rate = 2.0 / duration;
    if u <= 0.5 {
        let (s, ds, dds) = smoothstep5(2.0 * u);
        (height * s, height * ds * rate, height * dds * rate * rate)
    } else {
        let (s, ds, dds) = smoothstep5(2.0 - 2.0 * u);
        (height * s, -height * ds * rate, height * dds * rate * rate)
    }
}

/// A quintic polynomial in time of a 3-vector over `[start, start + duration]`, which holds
/// its end value (with zero rates) after that. Coefficients are in normalized time
/// `u = (t - start) / duration`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Quintic {
    start: f64,
    duration: f64,
    coefficients: [Vector3<f64>; 6],
    end_value: Vector3<f64>,
}

impl Quintic {
    /// The constant `value`, from `start` on.
    pub(crate) fn constant(start: f64, value: Vector3<f64>) -> Self {
        let mut coefficients = [Vector3::zeros(); 6];
        coefficients[0] = value;
        Self {
            start,
            duration: 0.0,
            coefficients,
            end_value: value,
        }
    }

    /// The quintic from value `p0`, rate `v0` and second derivative `a0` at `start` to `p1`
    /// with zero rate and second derivative at `start + duration` (a constant `p1` if
    /// `duration` is not positive).
    pub(crate) fn to_rest(
        start: f64,
        duration: f64,
        p0: Vector3<f64>,
        v0: Vector3<f64>,
        a0: Vector3<f64>,
        p1: Vector3<f64>,
    ) -> Self {
        if duration <= 0.0 {
            return Self::constant(start, p1);
        }
        let d = p1 - p0;
        let v = v0 * duration;
        let a = a0 * (duration * duration);
        Self {
            start,
            duration,
            coefficients: [
                p0,
                v,
                a * 0.5,
                d * 10.0 - v * 6.0 - a * 1.5,
                d * -15.0 + v * 8.0 + a * 1.5,
                d * 6.0 - v * 3.0 - a * 0.5,
            ],
            end_value: p1,
        }
    }

    /// Time at which the polynomial ends (s).
    pub(crate) fn end(&self) -> f64 {
        self.start + self.duration
    }

    /// The value it holds from [`Quintic::end`] on.
    pub(crate) fn end_value(&self) -> Vector3<f64> {
        self.end_value
    }

    /// Value, rate and second derivative at time `t` (the start values before `start`, the end
    /// value with zero rates after the end).
    #[inline]
    pub(crate) fn eval(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        if self.duration <= 0.0 || t >= self.end() {
            return (self.end_value, Vector3::zeros(), Vector3::zeros());
        }
        let u = ((t - self.start) / self.duration).max(0.0);
        let c = &self.coefficients;
        let p = c[0] + (c[1] + (c[2] + (c[3] + (c[4] + c[5] * u) * u) * u) * u) * u;
        let dp = c[1] + (c[2] * 2.0 + (c[3] * 3.0 + (c[4] * 4.0 + c[5] * (5.0 * u)) * u) * u) * u;
        let ddp = c[2] * 2.0 + (c[3] * 6.0 + (c[4] * 12.0 + c[5] * (20.0 * u)) * u) * u;
        let rate = 1.0 / self.duration;
        (p, dp * rate, ddp * (rate * rate))
    }

    /// `integral of the polynomial from start to t` for `t` in `[start, end]` (value-seconds).
    #[inline]
    fn antiderivative(&self, t: f64) -> Vector3<f64> {
        let u = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let c = &self.coefficients;
        let inner = c[0]
            + (c[1] / 2.0
                + (c[2] / 3.0 + (c[3] / 4.0 + (c[4] / 5.0 + c[5] * (u / 6.0)) * u) * u) * u)
                * u;
        inner * (u * self.duration)
    }
}

/// A planar rigid motion: heading `yaw` (rad, about z) and position `(x, y)` (m). As a pose it
/// maps a point of its own frame into the parent frame: `p -> R(yaw) p + (x, y)`. Keeps the
/// cosine and sine of its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Se2 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) yaw: f64,
    pub(crate) cos: f64,
    pub(crate) sin: f64,
}

impl Se2 {
    pub(crate) const IDENTITY: Se2 = Se2 {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
        cos: 1.0,
        sin: 0.0,
    };

    /// The motion to `(x, y)` with heading `yaw`.
    pub(crate) fn new(x: f64, y: f64, yaw: f64) -> Se2 {
        let (sin, cos) = yaw.sin_cos();
        Se2 {
            x,
            y,
            yaw,
            cos,
            sin,
        }
    }

    /// Motion of the body over `tau` s at the constant body-frame twist `twist` = (forward,
    /// sideways, yaw rate) (m/s, m/s, rad/s): the exponential of SE(2).
    pub(crate) fn exp(twist: &Vector3<f64>, tau: f64) -> Se2 {
        let theta = twist.z * tau;
        let (sin, cos) = theta.sin_cos();
        // a = sin(theta) / theta, b = (1 - cos(theta)) / theta, by series near zero.
        let (a, b) = if theta.abs() < 1e-4 {
            let t2 = theta * theta;
            (
                1.0 - t2 / 6.0 * (1.0 - t2 / 20.0),
                theta / 2.0 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0)),
            )
        } else {
            (sin / theta, (1.0 - cos) / theta)
        };
        let (vx, vy) = (twist.x * tau, twist.y * tau);
        Se2 {
            x: a * vx - b * vy,
            y: b * vx + a * vy,
            yaw: theta,
            cos,
            sin,
        }
    }

    /// `self * other`: the motion `other`, given in the frame of `self`, then expressed in the
    /// parent frame.
    pub(crate) fn compose(&self, other: &Se2) -> Se2 {
        let p = self.apply(&Vector2::new(other.x, other.y));
        Se2::new(p.x, p.y, self.yaw + other.yaw)
    }

    /// A point of this frame in the parent frame.
    #[inline]
    pub(crate) fn apply(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let (c, s) = (self.cos, self.sin);
        Vector2::new(c * p.x - s * p.y + self.x, s * p.x + c * p.y + self.y)
    }
}

/// Step (s) of the composite Gauss-Legendre quadrature that integrates the body's position
/// while the twist changes.
const QUADRATURE_STEP: f64 = 0.02;

/// Nodes (on `[-1, 1]`) and weights of 5-point Gauss-Legendre quadrature.
const GAUSS_5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Motion of the body from `t0` to `t1` (`t1 >= t0`), expressed in the body frame at `t0`,
/// when its body-frame twist (forward, sideways, yaw rate) follows `twist`: the heading is
/// the exact integral of the yaw rate, the position a 5-point Gauss-Legendre quadrature on
/// steps of at most 20 ms while the twist changes, and the exact SE(2) exponential once it
/// is constant.
pub(crate) fn displacement(twist: &Quintic, t0: f64, t1: f64) -> Se2 {
    if t1 <= t0 {
        return Se2::IDENTITY;
    }
    let blend_end = twist.end().clamp(t0, t1);
    let mut motion = Se2::IDENTITY;
    if blend_end > t0 {
        let base = twist.antiderivative(t0).z;
        let heading = |t: f64| twist.antiderivative(t).z - base;
        let steps = ((blend_end - t0) / QUADRATURE_STEP).ceil().max(1.0);
        let h = (blend_end - t0) / steps;
        let (mut x, mut y) = (0.0, 0.0);
        for k in 0..steps as usize {
            let mid = t0 + (k as f64 + 0.5) * h;
            for (node, weight) in GAUSS_5 {
                let t = mid + 0.5 * h * node;
                let v = twist.eval(t).0;
                let (s, c) = heading(t).sin_cos();
                x += 0.5 * h * weight * (c * v.x - s * v.y);
                y += 0.5 * h * weight * (s * v.x + c * v.y);
            }
        }
        motion = Se2::new(x, y, heading(blend_end));
    }
    if t1 > blend_end {
        motion = motion.compose(&Se2::exp(&twist.end_value(), t1 - blend_end));
    }
    motion
}
