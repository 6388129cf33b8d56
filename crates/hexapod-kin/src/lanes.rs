//! The arithmetic the closed-form kinematics needs, over one `f64` or eight SIMD lanes
//! (`wide::f64x8`), so that a formula is written once and runs scalar or vectorized.

use std::ops::{Add, Mul, Neg, Sub};

use wide::f64x8;

/// A number, or several numbers processed in lock-step.
pub(crate) trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// Every lane set to `value`.
    fn splat(value: f64) -> Self;
    /// Square root of each lane.
    fn sqrt(self) -> Self;
    /// Four-quadrant arctangent of `self / x` in each lane, in `[-pi, pi]`.
    fn atan2(self, x: Self) -> Self;
    /// Larger of the two, lane by lane.
    fn max(self, other: Self) -> Self;
    /// Nearest integer of each lane (half away from zero for `f64`, to even for lanes; the
    /// angle wrap that uses it only needs a nearest one).
    fn round(self) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64::round(self)
    }
}

impl Lanes for f64x8 {
    #[inline(always)]
    fn splat(value: f64) -> Self {
        f64x8::splat(value)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x8::sqrt(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64x8::atan2(self, x)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64x8::max(self, other)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64x8::round(self)
    }
}
