//! Sines and cosines of the joint angles, computed together on SIMD lanes: the recursions need
//! one pair per joint, and 18 scalar `sin_cos` calls would cost more than the rest of a pass.

use hexapod_kin::NUM_LEGS;
use wide::{f64x4, f64x8};

/// `(sin, cos)` of the coxa, femur and tibia angles of one leg.
pub(crate) type LegSinCos = [(f64, f64); 3];

/// `(sin, cos)` of the three angles `q` (rad) of one leg.
#[inline]
pub(crate) fn leg_sin_cos(q: &[f64]) -> LegSinCos {
    let (s, c) = f64x4::new([q[0], q[1], q[2], 0.0]).sin_cos();
    let (s, c) = (s.to_array(), c.to_array());
    std::array::from_fn(|j| (s[j], c[j]))
}

/// `(sin, cos)` of the 18 joint angles `joints` (rad, leg-major), by leg.
#[inline]
pub(crate) fn robot_sin_cos(joints: &[f64]) -> [LegSinCos; NUM_LEGS] {
    let mut s = [0.0; 24];
    let mut c = [0.0; 24];
    for k in 0..3 {
        let lanes: [f64; 8] =
            std::array::from_fn(|i| joints.get(8 * k + i).copied().unwrap_or(0.0));
        let (sk, ck) = f64x8::new(lanes).sin_cos();
        s[8 * k..8 * k + 8].copy_from_slice(&sk.to_array());
        c[8 * k..8 * k + 8].copy_from_slice(&ck.to_array());
    }
    std::array::from_fn(|leg| std::array::from_fn(|j| (s[3 * leg + j], c[3 * leg + j])))
}
