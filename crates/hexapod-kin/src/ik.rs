//! Closed-form inverse kinematics (the paper's Eq. 3-9 as corrected in `docs/paper-errata.md`), on the
//! knee branch of the real robot (knee above the line from femur joint to foot, `t3 <= 0`).
//!
//! The formula is written once, over [`Lanes`]: scalar for one leg, eight SIMD lanes for six
//! legs at once and for batches. In the hip frame, with `rho = sqrt(x^2 + y^2) - Lc`:
//! `t1 = atan2(y, x)` (Eq. 3); `cos t3 = (rho^2 + z^2 - Lf^2 - Lt^2) / (2 Lf Lt)` and
//! `sin t3 = -sqrt(1 - cos^2 t3)` (Eq. 8-9: `t3 = phi - pi`); and
//! `t2 = atan2(z, rho) - atan2(Lt sin t3, Lf + Lt cos t3)` (Eq. 5-7: `t2 = q1 + q2`), folded
//! into one `atan2`. Arctangents replace the paper's arccosines, so that one vectorized
//! function serves all three angles. The closed form assumes the foot in front of the coxa
//! axis (`r >= 0`, `t1 = atan2(y, x)`), as on the real robot; a pose with the foot behind the
//! coxa axis comes back as the equivalent solution with the coxa turned by pi.

use nalgebra::Vector3;
use wide::f64x8;

use crate::jacobian::check_vector;
use crate::lanes::Lanes;
use crate::{BodyPose, Frame, JointVector, KinError, Leg, LegId, LegJoint, NUM_LEGS, Robot};

/// SIMD width of the vectorized paths.
const LANES: usize = 8;

/// How far (dimensionless, on `cos t3`) a target may lie outside the reachable annulus and
/// still count as on its boundary (rounding).
const REACH_TOLERANCE: f64 = 1e-12;

/// Leg constants of the closed form, one per lane.
#[derive(Clone, Copy)]
struct IkConstants<T> {
    coxa: T,
    femur: T,
    tibia: T,
    /// `Lf^2 + Lt^2` (m^2).
    sum_of_squares: T,
    /// `1 / (2 Lf Lt)` (1/m^2).
    inv_two_products: T,
    /// The lateral offset `d` (m) and its square, if any lane's is not zero.
    lateral: Option<(T, T)>,
    /// The angle map's signs and offsets, if any lane's is not the identity.
    map: Option<([T; 3], [T; 3])>,
}

impl IkConstants<f64> {
    fn new(leg: &Leg) -> Self {
        let l = &leg.lengths;
        let d = leg.lateral_offset;
        Self {
            coxa: l.coxa,
            femur: l.femur,
            tibia: l.tibia,
            sum_of_squares: l.femur * l.femur + l.tibia * l.tibia,
            inv_two_products: 0.5 / (l.femur * l.tibia),
            lateral: (d != 0.0).then_some((d, d * d)),
            map: (!leg.angle_map.is_identity())
                .then_some((leg.angle_map.sign, leg.angle_map.offset)),
        }
    }
}

impl IkConstants<f64x8> {
    /// Constants of eight legs, one per lane.
    fn gather(legs: [&Leg; LANES]) -> Self {
        let c = legs.map(IkConstants::new);
        let lane =
            |f: &dyn Fn(&IkConstants<f64>) -> f64| f64x8::new(std::array::from_fn(|i| f(&c[i])));
        let lateral = c.iter().any(|c| c.lateral.is_some()).then(|| {
            (
                lane(&|c| c.lateral.map_or(0.0, |l| l.0)),
                lane(&|c| c.lateral.map_or(0.0, |l| l.1)),
            )
        });
        let map = c.iter().any(|c| c.map.is_some()).then(|| {
            let part = |k: usize, which: usize| {
                lane(&move |c: &IkConstants<f64>| match c.map {
                    Some(m) => [m.0, m.1][which][k],
                    None => [1.0, 0.0][which],
                })
            };
            (
                std::array::from_fn(|k| part(k, 0)),
                std::array::from_fn(|k| part(k, 1)),
            )
        });
        Self {
            coxa: lane(&|c| c.coxa),
            femur: lane(&|c| c.femur),
            tibia: lane(&|c| c.tibia),
            sum_of_squares: lane(&|c| c.sum_of_squares),
            inv_two_products: lane(&|c| c.inv_two_products),
            lateral,
            map,
        }
    }
}

/// Angles of the closed form and the knee cosine, which tells whether the target was reachable
/// (`|cos t3| <= 1`).
struct IkLanes<T> {
    coxa: T,
    femur: T,
    tibia: T,
    cos_knee: T,
}

/// The closed form on hip-frame targets `(x, y, z)` (m), lane by lane, as joint angles.
/// With a lateral offset `d` the foot is `d` beside the coxa's radial line, so the coxa
/// turns by `atan2(y, x) - atan2(d, r)` with `r = sqrt(x^2 + y^2 - d^2)`.
#[inline(always)]
fn solve_lanes<T: Lanes>(x: T, y: T, z: T, k: &IkConstants<T>) -> IkLanes<T> {
    let (coxa, radial) = match k.lateral {
        None => (y.atan2(x), (x * x + y * y).sqrt()),
        Some((d, d2)) => {
            let r = (x * x + y * y - d2).max(T::splat(0.0)).sqrt();
            (y.atan2(x) - d.atan2(r), r)
        }
    };
    let rho = radial - k.coxa;
    let cos_knee = (rho * rho + z * z - k.sum_of_squares) * k.inv_two_products;
    let sin_knee = -(T::splat(1.0) - cos_knee * cos_knee)
        .max(T::splat(0.0))
        .sqrt();
    let tibia = sin_knee.atan2(cos_knee);
    let a = k.femur + k.tibia * cos_knee;
    let b = k.tibia * sin_knee;
    let femur = (z * a - rho * b).atan2(rho * a + z * b);
    let [coxa, femur, tibia] = match &k.map {
        None => [coxa, femur, tibia],
        Some((sign, offset)) => {
            let theta = [coxa, femur, tibia];
            std::array::from_fn(|j| {
                let q = sign[j] * (theta[j] - offset[j]);
                q - T::splat(std::f64::consts::TAU)
                    * (q * T::splat(1.0 / std::f64::consts::TAU)).round()
            })
        }
    };
    IkLanes {
        coxa,
        femur,
        tibia,
        cos_knee,
    }
}

/// The change from a query frame to a leg's hip frame, prepared once for many points.
pub(crate) struct ToHip {
    /// World to body: `R^T` (row-major entries of the body rotation's transpose) and the body
    /// position, for [`Frame::World`].
    world: Option<([[f64; 3]; 3], Vector3<f64>)>,
    /// Body to hip: hip position, `cos` and `sin` of the mounting yaw; `None` for [`Frame::Hip`].
    body: Option<(Vector3<f64>, f64, f64)>,
}

impl ToHip {
    /// The change from `frame` to the hip frame of `leg`.
    pub(crate) fn new(leg: &Leg, frame: Frame) -> Self {
        Self::for_leg(leg, frame, Self::world_part(frame))
    }

    /// The world-to-body part of a change from `frame` (`None` unless [`Frame::World`]), to be
    /// shared by the legs of one query.
    fn world_part(frame: Frame) -> Option<([[f64; 3]; 3], Vector3<f64>)> {
        match frame {
            Frame::World(pose) => Some(world_to_body_parts(pose)),
            Frame::Hip | Frame::Body => None,
        }
    }

    /// The change from `frame` to the hip frame of `leg`, with its world part computed already.
    fn for_leg(leg: &Leg, frame: Frame, world: Option<([[f64; 3]; 3], Vector3<f64>)>) -> Self {
        let body =
            (!matches!(frame, Frame::Hip)).then_some((leg.hip_position, leg.hip_cos, leg.hip_sin));
        Self { world, body }
    }

    /// The point `p` (m, in the query frame) in the hip frame, lane by lane.
    #[inline(always)]
    pub(crate) fn apply<T: Lanes>(&self, p: [T; 3]) -> [T; 3] {
        let [mut x, mut y, mut z] = p;
        if let Some((rt, t)) = &self.world {
            let d = [x - T::splat(t.x), y - T::splat(t.y), z - T::splat(t.z)];
            let row = |r: &[f64; 3]| {
                T::splat(r[0]) * d[0] + T::splat(r[1]) * d[1] + T::splat(r[2]) * d[2]
            };
            (x, y, z) = (row(&rt[0]), row(&rt[1]), row(&rt[2]));
        }
        if let Some((hip, c, s)) = &self.body {
            let (dx, dy) = (x - T::splat(hip.x), y - T::splat(hip.y));
            let (c, s) = (T::splat(*c), T::splat(*s));
            (x, y, z) = (c * dx + s * dy, c * dy - s * dx, z - T::splat(hip.z));
        }
        [x, y, z]
    }
}

/// Rows of `R^T` and the position of a body pose.
fn world_to_body_parts(pose: &BodyPose) -> ([[f64; 3]; 3], Vector3<f64>) {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    (
        std::array::from_fn(|i| [m[(0, i)], m[(1, i)], m[(2, i)]]),
        pose.position,
    )
}

/// Checks one leg's solution for reachability and joint limits; on a leg whose closed form
/// is only approximate, polishes it on the exact chain first.
#[inline]
fn check_solution(
    leg: &Leg,
    hip_target: &Vector3<f64>,
    mut angles: [f64; 3],
    cos_knee: f64,
) -> Result<Vector3<f64>, KinError> {
    // Written so that a NaN knee cosine also counts as unreachable.
    let d = leg.lateral_offset;
    let reachable =
        cos_knee.abs() <= 1.0 + REACH_TOLERANCE && hip_target.xy().norm_squared() >= d * d;
    if !reachable {
        let l = &leg.lengths;
        let rho = (hip_target.xy().norm_squared() - d * d).max(0.0).sqrt() - l.coxa;
        let distance = rho.hypot(hip_target.z);
        let (min, max) = (l.min_reach(), l.max_reach());
        return Err(KinError::Unreachable {
            leg: leg.id,
            distance,
            min,
            max,
            excess: if distance > max {
                distance - max
            } else {
                min - distance
            },
        });
    }
    if let Some(chain) = &leg.chain {
        let polished = chain.polish(hip_target, &Vector3::from(angles));
        let Some(q) = polished else {
            return Err(KinError::ChainUnreachable {
                leg: leg.id,
                residual: (hip_target - chain.foot(&Vector3::from(angles))).norm(),
            });
        };
        angles = std::array::from_fn(|k| crate::compile::wrap(q[k]));
    }
    for joint in LegJoint::ALL {
        let limits = &leg.joints[joint.index()].limits;
        let value = angles[joint.index()];
        if !limits.contains(value) {
            return Err(KinError::JointLimit {
                leg: leg.id,
                joint,
                value,
                lower: limits.lower,
                upper: limits.upper,
            });
        }
    }
    Ok(Vector3::from(angles))
}

fn check_frame(frame: Frame) -> Result<(), KinError> {
    match frame {
        Frame::World(pose) => pose.check_finite(),
        Frame::Hip | Frame::Body => Ok(()),
    }
}

impl Robot {
    /// Joint angles (coxa, femur, tibia; rad) that put the foot of `leg` at `target`
    /// (m, in `frame`).
    ///
    /// Errors: [`KinError::NonFinite`] for NaN or infinite input, [`KinError::Unreachable`]
    /// outside the annulus `|Lf - Lt| <= L <= Lf + Lt` around the femur joint (with how far
    /// out), [`KinError::JointLimit`] when the solution leaves a joint's range.
    pub fn leg_ik(
        &self,
        leg: LegId,
        target: &Vector3<f64>,
        frame: Frame,
    ) -> Result<Vector3<f64>, KinError> {
        check_vector(leg, "foot target", target)?;
        check_frame(frame)?;
        let leg = self.leg(leg);
        let hip = Vector3::from(ToHip::new(leg, frame).apply([target.x, target.y, target.z]));
        let s = solve_lanes(hip.x, hip.y, hip.z, &IkConstants::new(leg));
        check_solution(leg, &hip, [s.coxa, s.femur, s.tibia], s.cos_knee)
    }

    /// All 18 joint angles (rad, leg-major) that put the six feet at `targets` (m, in `frame`,
    /// in the order of [`LegId::ALL`]; with [`Frame::Hip`] each in its own hip frame). The six
    /// legs are solved together on SIMD lanes. Errors as for [`Robot::leg_ik`], for the first
    /// leg that fails.
    pub fn ik(
        &self,
        targets: &[Vector3<f64>; NUM_LEGS],
        frame: Frame,
    ) -> Result<JointVector, KinError> {
        for leg in LegId::ALL {
            check_vector(leg, "foot target", &targets[leg.index()])?;
        }
        check_frame(frame)?;
        let legs = self.legs();
        // The body pose's rotation matrix once for the six legs.
        let world = ToHip::world_part(frame);
        let hip: [Vector3<f64>; NUM_LEGS] = std::array::from_fn(|i| {
            let t = &targets[i];
            Vector3::from(ToHip::for_leg(&legs[i], frame, world).apply([t.x, t.y, t.z]))
        });
        // Lanes 0-5 hold legs 1-6; lanes 6 and 7 repeat legs 1 and 2 and are discarded.
        let lane_leg = |lane: usize| lane % NUM_LEGS;
        let pick =
            |f: fn(&Vector3<f64>) -> f64| f64x8::new(std::array::from_fn(|l| f(&hip[lane_leg(l)])));
        let k = IkConstants::gather(std::array::from_fn(|l| &legs[lane_leg(l)]));
        let s = solve_lanes(pick(|p| p.x), pick(|p| p.y), pick(|p| p.z), &k);
        let (coxa, femur, tibia, cos_knee) = (
            s.coxa.to_array(),
            s.femur.to_array(),
            s.tibia.to_array(),
            s.cos_knee.to_array(),
        );
        let mut q = JointVector::zeros();
        for i in 0..NUM_LEGS {
            let angles = check_solution(
                &legs[i],
                &hip[i],
                [coxa[i], femur[i], tibia[i]],
                cos_knee[i],
            )?;
            q.fixed_rows_mut::<3>(3 * i).copy_from(&angles);
        }
        Ok(q)
    }

    /// Body inverse kinematics: the 18 joint angles (rad) that hold the body at `pose` with the
    /// six feet at `feet_world` (m, world frame, order of [`LegId::ALL`]), the computation that
    /// shifts and tilts the body with the feet planted. Errors as for [`Robot::ik`].
    pub fn body_ik(
        &self,
        pose: &BodyPose,
        feet_world: &[Vector3<f64>; NUM_LEGS],
    ) -> Result<JointVector, KinError> {
        self.ik(feet_world, Frame::World(pose))
    }

    /// Inverse kinematics of one leg for many targets: `out[i]` = angles (coxa, femur, tibia;
    /// rad) for `targets[i]` (m, in `frame`), eight targets per SIMD step. On failure returns
    /// [`KinError::InBatch`] naming the first failing row; `out` is then partly written.
    pub fn leg_ik_batch(
        &self,
        leg: LegId,
        targets: &[[f64; 3]],
        frame: Frame,
        out: &mut [[f64; 3]],
    ) -> Result<(), KinError> {
        if out.len() != targets.len() {
            return Err(KinError::SizeMismatch {
                what: "output",
                expected: targets.len(),
                found: out.len(),
            });
        }
        check_frame(frame)?;
        let batch = LegBatch::new(self.leg(leg), frame);
        for first in (0..targets.len()).step_by(LANES) {
            let count = (targets.len() - first).min(LANES);
            if !batch.solve_chunk(targets, 0, 1, first, count, out) {
                self.solve_rows(&[leg], frame, targets, first..first + count, out)?;
            }
        }
        Ok(())
    }

    /// Inverse kinematics of N robot configurations: `targets` holds N rows of six feet
    /// (`targets[6 r + leg.index()]`, m, in `frame`), `out` the angles of the same legs
    /// (`out[6 r + leg.index()]` = coxa, femur, tibia; rad), so that both read as N x 18 arrays.
    /// Errors as for [`Robot::leg_ik_batch`], with the row `r`.
    pub fn ik_batch(
        &self,
        targets: &[[f64; 3]],
        frame: Frame,
        out: &mut [[f64; 3]],
    ) -> Result<(), KinError> {
        if !targets.len().is_multiple_of(NUM_LEGS) {
            return Err(KinError::SizeMismatch {
                what: "targets (six feet per row)",
                expected: targets.len().next_multiple_of(NUM_LEGS),
                found: targets.len(),
            });
        }
        if out.len() != targets.len() {
            return Err(KinError::SizeMismatch {
                what: "output",
                expected: targets.len(),
                found: out.len(),
            });
        }
        check_frame(frame)?;
        // Chunk-major, so that the six legs of a chunk of rows are solved while in cache.
        let legs = self.legs().each_ref().map(|leg| LegBatch::new(leg, frame));
        let rows = targets.len() / NUM_LEGS;
        for first in (0..rows).step_by(LANES) {
            let count = (rows - first).min(LANES);
            let mut solved = true;
            for (i, batch) in legs.iter().enumerate() {
                solved &= batch.solve_chunk(targets, i, NUM_LEGS, first, count, out);
            }
            if !solved {
                self.solve_rows(&LegId::ALL, frame, targets, first..first + count, out)?;
            }
        }
        Ok(())
    }

    /// The scalar path of the batches, over `rows` in order (every leg of a row before the
    /// next row), for a SIMD chunk that had a failing lane: it writes what it solves and
    /// names the first failing row. `targets` and `out` hold `legs.len()` entries a row.
    fn solve_rows(
        &self,
        legs: &[LegId],
        frame: Frame,
        targets: &[[f64; 3]],
        rows: std::ops::Range<usize>,
        out: &mut [[f64; 3]],
    ) -> Result<(), KinError> {
        for row in rows {
            for (i, &leg) in legs.iter().enumerate() {
                let at = legs.len() * row + i;
                let angles = self
                    .leg_ik(leg, &Vector3::from(targets[at]), frame)
                    .map_err(|e| KinError::InBatch {
                        row,
                        source: Box::new(e),
                    })?;
                out[at] = angles.into();
            }
        }
        Ok(())
    }
}

/// One leg's constants for the vectorized batch path, prepared once per call.
struct LegBatch {
    to_hip: ToHip,
    constants: IkConstants<f64x8>,
    /// `d^2` (m^2): a target nearer the coxa axis than the lateral offset is unreachable.
    lateral_squared: f64x8,
    /// Whether the leg's closed form is only approximate (the scalar path polishes it).
    exact_chain: bool,
    lower: [f64x8; 3],
    upper: [f64x8; 3],
}

impl LegBatch {
    fn new(leg: &Leg, frame: Frame) -> Self {
        Self {
            to_hip: ToHip::new(leg, frame),
            constants: IkConstants::gather([leg; LANES]),
            lateral_squared: f64x8::splat(leg.lateral_offset * leg.lateral_offset),
            exact_chain: leg.chain.is_some(),
            lower: leg.joints.each_ref().map(|j| f64x8::splat(j.limits.lower)),
            upper: leg.joints.each_ref().map(|j| f64x8::splat(j.limits.upper)),
        }
    }

    /// Solves rows `first .. first + count` (`count <= LANES`) of this leg, the target of row
    /// `r` at `targets[start + stride * r]`, into the same places of `out`, on SIMD lanes.
    /// Returns whether every row was finite, reachable and within the joint limits; if not,
    /// nothing is written and the caller takes the scalar path to name the failing row.
    #[inline]
    fn solve_chunk(
        &self,
        targets: &[[f64; 3]],
        start: usize,
        stride: usize,
        first: usize,
        count: usize,
        out: &mut [[f64; 3]],
    ) -> bool {
        if self.exact_chain {
            // The scalar path polishes each row on the exact chain.
            return false;
        }
        // A short final chunk repeats its last row in the unused lanes.
        let input: [[f64; 3]; LANES] =
            std::array::from_fn(|lane| targets[start + stride * (first + lane.min(count - 1))]);
        let [x, y, z]: [f64x8; 3] = std::array::from_fn(|axis| f64x8::new(input.map(|t| t[axis])));
        let [hx, hy, hz] = self.to_hip.apply([x, y, z]);
        let s = solve_lanes(hx, hy, hz, &self.constants);
        let angles = [s.coxa, s.femur, s.tibia];
        let mut valid = x.is_finite()
            & y.is_finite()
            & z.is_finite()
            & s.cos_knee
                .abs()
                .simd_le(f64x8::splat(1.0 + REACH_TOLERANCE))
            & (hx * hx + hy * hy).simd_ge(self.lateral_squared);
        for ((angle, lower), upper) in angles.iter().zip(&self.lower).zip(&self.upper) {
            valid = valid & angle.simd_ge(*lower) & angle.simd_le(*upper);
        }
        if !valid.all() {
            return false;
        }
        let [coxa, femur, tibia] = angles.map(f64x8::to_array);
        for lane in 0..count {
            out[start + stride * (first + lane)] = [coxa[lane], femur[lane], tibia[lane]];
        }
        true
    }
}
