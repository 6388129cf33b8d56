//! Evaluation of a walk at one instant: foot positions, velocities and accelerations in the
//! body and world frames, and the 18 joint angles, rates and accelerations through the
//! Jacobian.

use nalgebra::{Vector2, Vector3};

use super::motion::lift;
use super::walk::LegMotion;
use super::{GaitError, GaitPlanner, GaitState, LegPhase, SupportMode, WalkCommand};
use crate::jacobian::SINGULARITY_TOLERANCE;
use crate::{BodyPose, Frame, JointVector, KinError, Leg, LegId, NUM_LEGS};

/// Everything a walk gives at one instant. Arrays of six follow [`LegId::ALL`]; joint vectors
/// are leg-major (coxa, femur, tibia of leg 1, then leg 2, ...). Filled by
/// [`GaitPlanner::evaluate`] without allocating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSample {
    /// Time (s).
    pub time: f64,
    /// Cycle phase in `[0, 1)` (frozen while standing).
    pub cycle_phase: f64,
    /// Whether the gait clock runs (false when standing).
    pub walking: bool,
    /// Body pose in the world (level, at the body height above the ground `z = 0`).
    pub body_pose: BodyPose,
    /// Body twist: forward and sideways speed (m/s, body frame) and yaw rate (rad/s).
    pub body_twist: WalkCommand,
    /// Rate of the body twist (m/s^2, m/s^2, rad/s^2; body frame, the derivative of the
    /// components).
    pub body_twist_rate: WalkCommand,
    /// Joint angles (rad).
    pub q: JointVector,
    /// Joint rates (rad/s), `J^-1 v` with `v` the foot velocity relative to the body.
    pub dq: JointVector,
    /// Joint accelerations (rad/s^2), `J^-1 (a - dJ dq)` with `a` the foot acceleration
    /// relative to the body.
    pub ddq: JointVector,
    /// Stance or swing, per leg.
    pub phases: [LegPhase; NUM_LEGS],
    /// Fraction of the swing done (in `[0, 1]`; 0 in stance), per leg.
    pub swing_progress: [f64; NUM_LEGS],
    /// Foot positions, body frame (m).
    pub feet_body: [Vector3<f64>; NUM_LEGS],
    /// Foot velocities relative to the body, body frame (m/s): the time derivative of
    /// `feet_body`.
    pub feet_body_velocity: [Vector3<f64>; NUM_LEGS],
    /// Foot accelerations relative to the body, body frame (m/s^2): the time derivative of
    /// `feet_body_velocity`.
    pub feet_body_acceleration: [Vector3<f64>; NUM_LEGS],
    /// Foot positions, world frame (m; the ground is `z = 0`).
    pub feet_world: [Vector3<f64>; NUM_LEGS],
    /// Foot velocities in the world, world frame (m/s). Zero for stance feet in `Straight`
    /// support; in `Paper` support, the stance feet's slip.
    pub feet_world_velocity: [Vector3<f64>; NUM_LEGS],
    /// Foot accelerations in the world, world frame (m/s^2).
    pub feet_world_acceleration: [Vector3<f64>; NUM_LEGS],
}

impl Default for GaitSample {
    fn default() -> Self {
        let zero = [Vector3::zeros(); NUM_LEGS];
        Self {
            time: 0.0,
            cycle_phase: 0.0,
            walking: false,
            body_pose: BodyPose::identity(),
            body_twist: WalkCommand::STOP,
            body_twist_rate: WalkCommand::STOP,
            q: JointVector::zeros(),
            dq: JointVector::zeros(),
            ddq: JointVector::zeros(),
            phases: [LegPhase::Stance; NUM_LEGS],
            swing_progress: [0.0; NUM_LEGS],
            feet_body: zero,
            feet_body_velocity: zero,
            feet_body_acceleration: zero,
            feet_world: zero,
            feet_world_velocity: zero,
            feet_world_acceleration: zero,
        }
    }
}

impl GaitSample {
    /// Legs in stance.
    pub fn legs_in_stance(&self) -> usize {
        self.phases
            .iter()
            .filter(|&&p| p == LegPhase::Stance)
            .count()
    }
}

/// `w z x p` for a yaw rate `w` (planar cross product; z component 0).
#[inline]
fn yaw_cross(w: f64, p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-w * p.y, w * p.x, 0.0)
}

impl GaitPlanner {
    /// Evaluates the walk `state` at its time into `out`: per leg the foot's position,
    /// velocity and acceleration relative to the body (stance: the world-fixed foothold seen
    /// from the moving body; swing: the ground quintic and the lift profile seen from it; in
    /// `Paper` support then turned onto the neutral radius about the coxa axis), the inverse
    /// kinematics for the angles, and the leg's Jacobian for rates and accelerations
    /// (`dq = J^-1 v`, `ddq = J^-1 (a - dJ dq)`, `dJ dq` in closed form).
    ///
    /// Errors: [`GaitError::Kinematics`] if a foot is unreachable, past a joint limit or on a
    /// singular configuration (not for steady walks within validated parameters). Allocates
    /// nothing.
    pub fn evaluate(&self, state: &GaitState, out: &mut GaitSample) -> Result<(), GaitError> {
        let t = state.time;
        let (xi, dxi, _) = state.twist.eval(t);
        let (w, dw) = (xi.z, dxi.z);
        let (s, c) = (state.body.sin, state.body.cos);
        let origin = Vector2::new(state.body.x, state.body.y);
        let to_body = |p: &Vector2<f64>| Vector2::new(c * p.x + s * p.y, -s * p.x + c * p.y);
        // The body's height over the ground's plane, and its vertical velocity and acceleration
        // as it moves along it (the body frame's z is the world's: the body stays level).
        let (h, gradient) = self.body_height_over(origin.x, origin.y);
        let world_velocity = Vector2::new(c * xi.x - s * xi.y, s * xi.x + c * xi.y);
        let body_acceleration = Vector2::new(dxi.x - w * xi.y, dxi.y + w * xi.x);
        let world_acceleration = Vector2::new(
            c * body_acceleration.x - s * body_acceleration.y,
            s * body_acceleration.x + c * body_acceleration.y,
        );
        let v = Vector3::new(xi.x, xi.y, gradient.dot(&world_velocity));
        let dv = Vector3::new(dxi.x, dxi.y, gradient.dot(&world_acceleration));
        let height = self.params.step_height;
        // The body's sway (body frame): every foot seen from the swayed body moves by minus it.
        let (sway, sway_v, sway_a) = self.sway_at(state);

        let mut hip_p = [Vector3::zeros(); NUM_LEGS];
        let mut hip_v = [Vector3::zeros(); NUM_LEGS];
        let mut hip_a = [Vector3::zeros(); NUM_LEGS];
        for i in 0..NUM_LEGS {
            if self.retired[i] {
                // Out of the walk: held still, lifted clear of the ground.
                out.phases[i] = LegPhase::Swing;
                out.swing_progress[i] = 0.0;
                hip_p[i] = self.retired_feet[i];
                hip_v[i] = Vector3::zeros();
                hip_a[i] = Vector3::zeros();
                continue;
            }
            let (p, dp, ddp) = match state.legs[i] {
                LegMotion::Stance { foot } => {
                    out.phases[i] = LegPhase::Stance;
                    out.swing_progress[i] = 0.0;
                    let d = to_body(&(foot - origin));
                    let p = Vector3::new(d.x, d.y, self.ground_point(&foot).z - h);
                    let dp = -v - yaw_cross(w, &p);
                    let ddp = -dv - yaw_cross(dw, &p) - yaw_cross(w, &dp);
                    (p, dp, ddp)
                }
                LegMotion::Swing { path, lift_off } => {
                    let u = ((t - lift_off) / self.swing_time).clamp(0.0, 1.0);
                    out.phases[i] = LegPhase::Swing;
                    out.swing_progress[i] = u;
                    let (g, dg, ddg) = path.eval(t);
                    let (z, dz, ddz) = lift(u, self.swing_time, height);
                    let d = to_body(&(g.xy() - origin));
                    // The path's z runs from the ground at lift-off to the ground at the
                    // foothold; the lift is above it.
                    let p = Vector3::new(d.x, d.y, g.z + z - h);
                    let gv = to_body(&dg.xy());
                    let gv = Vector3::new(gv.x, gv.y, dg.z + dz);
                    let ga = to_body(&ddg.xy());
                    let ga = Vector3::new(ga.x, ga.y, ddg.z + ddz);
                    let dp = gv - v - yaw_cross(w, &p);
                    let ddp = ga - yaw_cross(w, &gv) - dv - yaw_cross(dw, &p) - yaw_cross(w, &dp);
                    (p, dp, ddp)
                }
            };
            let (p, dp, ddp) = (p - sway, dp - sway_v, ddp - sway_a);
            let hip = &self.hips[i];
            let (mut hp, mut hv, mut ha) = (
                hip.vector_to_hip(&(p - hip.position)),
                hip.vector_to_hip(&dp),
                hip.vector_to_hip(&ddp),
            );
            if self.params.support == SupportMode::Paper {
                (hp, hv, ha) = onto_cylinder(self.neutral_hip[i].xy().norm(), &hp, &hv, &ha);
            }
            hip_p[i] = hp;
            hip_v[i] = hv;
            hip_a[i] = ha;
        }

        let kin = |source: KinError| GaitError::Kinematics { time: t, source };
        out.q = self.robot.ik(&hip_p, Frame::Hip).map_err(kin)?;
        let (vb, wb) = (v, w);
        for leg in LegId::ALL {
            let i = leg.index();
            let (dq, ddq) = leg_rates(
                self.robot.leg(leg),
                &out.q.fixed_rows::<3>(3 * i).into_owned(),
                &hip_p[i],
                &hip_v[i],
                &hip_a[i],
            )
            .map_err(kin)?;
            out.dq.fixed_rows_mut::<3>(3 * i).copy_from(&dq);
            out.ddq.fixed_rows_mut::<3>(3 * i).copy_from(&ddq);

            let hip = &self.hips[i];
            let p = hip.vector_to_body(&hip_p[i]) + hip.position;
            let dp = hip.vector_to_body(&hip_v[i]);
            let ddp = hip.vector_to_body(&hip_a[i]);
            out.feet_body[i] = p;
            out.feet_body_velocity[i] = dp;
            out.feet_body_acceleration[i] = ddp;
            // World, from the body's nominal origin: P = c + R p, dP = R u,
            // ddP = R (w z x u + du), u = v + w z x p + dp, with p the foot seen from there.
            let (p, dp, ddp) = (p + sway, dp + sway_v, ddp + sway_a);
            let u = vb + yaw_cross(wb, &p) + dp;
            let du = dv + yaw_cross(dw, &p) + yaw_cross(wb, &dp) + ddp;
            let a = yaw_cross(wb, &u) + du;
            let rot = |x: &Vector3<f64>| Vector3::new(c * x.x - s * x.y, s * x.x + c * x.y, x.z);
            out.feet_world[i] = rot(&p) + Vector3::new(origin.x, origin.y, h);
            out.feet_world_velocity[i] = rot(&u);
            out.feet_world_acceleration[i] = rot(&a);
        }
        out.time = t;
        out.cycle_phase = state.cycle_phase();
        out.walking = state.walking;
        out.body_pose = state.body_pose();
        out.body_pose.position.z = h;
        out.body_pose.position +=
            Vector3::new(c * sway.x - s * sway.y, s * sway.x + c * sway.y, 0.0);
        out.body_twist = WalkCommand::from_twist(&xi);
        out.body_twist_rate = WalkCommand::from_twist(&dxi);
        Ok(())
    }

    /// The steady walk under `command` evaluated at `time` (s):
    /// [`GaitPlanner::steady_state`] then [`GaitPlanner::evaluate`], the closed form at any
    /// instant. Allocates nothing.
    pub fn evaluate_steady(
        &self,
        command: WalkCommand,
        time: f64,
        out: &mut GaitSample,
    ) -> Result<(), GaitError> {
        let state = self.steady_state(command, time)?;
        self.evaluate(&state, out)
    }
}

/// The `Paper` support map, in the hip frame: the foot at the horizontal angle of the target
/// `p` about the coxa axis, at radius `r0` (the neutral one) and the target's height, with
/// the velocity and acceleration that follow from those of `p`. In stance the height is the
/// ground's, so femur and tibia stay at their neutral angles and only the coxa turns.
#[inline]
fn onto_cylinder(
    r0: f64,
    p: &Vector3<f64>,
    v: &Vector3<f64>,
    a: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let rho2 = p.x * p.x + p.y * p.y;
    let rho = rho2.sqrt();
    let (cp, sp) = (p.x / rho, p.y / rho);
    let dphi = (p.x * v.y - p.y * v.x) / rho2;
    let ddphi = (p.x * a.y - p.y * a.x) / rho2 - 2.0 * dphi * (p.x * v.x + p.y * v.y) / rho2;
    (
        Vector3::new(r0 * cp, r0 * sp, p.z),
        Vector3::new(-r0 * dphi * sp, r0 * dphi * cp, v.z),
        Vector3::new(
            -r0 * (ddphi * sp + dphi * dphi * cp),
            r0 * (ddphi * cp - dphi * dphi * sp),
            a.z,
        ),
    )
}

/// Joint rates and accelerations of one leg with its foot at `p` (hip frame, m; reachable, as
/// the inverse kinematics has checked) for a foot velocity `v` and acceleration `a` relative
/// to the body (hip frame, m/s and m/s^2): `dq = J^-1 v` and
/// `ddq = J^-1 (a - dJ dq)`, solved in the frame that turns with the coxa, where the leg
/// Jacobian is block-diagonal (the coxa column is `r` times the tangent; femur and tibia act
/// in the radial-vertical plane through a 2x2 block of determinant `Lf Lt sin t3`). `dJ dq` is
/// the closed form of `d^2 foot / dt^2` at zero joint accelerations: radial
/// `r'' - r q1'^2`, tangential `2 r' q1'`, vertical `z''`, with
/// `r'' = -Lf cos t2 q2'^2 - Lt cos(t2+t3) (q2'+q3')^2` and
/// `z'' = -Lf sin t2 q2'^2 - Lt sin(t2+t3) (q2'+q3')^2`.
/// The sines and cosines of the angles come from `p` by the inverse kinematics' own closed
/// form (no trigonometric call): `(c1, s1) = (x, y) / rho`; `cos t3` by the law of cosines,
/// `sin t3 <= 0` (knee up); `(cos t2, sin t2)` the normalized `(rho' a + z b, z a - rho' b)`
/// with `rho' = rho - Lc`, `a = Lf + Lt cos t3`, `b = Lt sin t3`.
/// On a leg whose closed form is only approximate, the exact chain's rates at the joint
/// angles `q` (rad) instead. Fails with [`KinError::Singular`] as
/// [`crate::Robot::leg_joint_rates`] does.
#[inline]
pub(crate) fn leg_rates(
    leg: &Leg,
    q: &Vector3<f64>,
    p: &Vector3<f64>,
    v: &Vector3<f64>,
    a: &Vector3<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>), KinError> {
    let (l, d) = (&leg.lengths, leg.lateral_offset);
    if let Some(chain) = &leg.chain {
        let scale = crate::jacobian::determinant_scale(l);
        return chain.rates(leg.id, q, v, a, scale, SINGULARITY_TOLERANCE);
    }
    let rho2 = p.x * p.x + p.y * p.y;
    // The coxa's radial direction (c1, s1) and the foot's distance along it, `rho`.
    let (rho, c1, s1) = if d == 0.0 {
        let rho = rho2.sqrt();
        (rho, p.x / rho, p.y / rho)
    } else {
        let rho = (rho2 - d * d).max(0.0).sqrt();
        (
            rho,
            (rho * p.x + d * p.y) / rho2,
            (rho * p.y - d * p.x) / rho2,
        )
    };
    let rho_f = rho - l.coxa;
    let c3 = ((rho_f * rho_f + p.z * p.z - l.femur * l.femur - l.tibia * l.tibia)
        / (2.0 * l.femur * l.tibia))
        .clamp(-1.0, 1.0);
    let s3 = -(1.0 - c3 * c3).sqrt();
    let (ka, kb) = (l.femur + l.tibia * c3, l.tibia * s3);
    let (x2, y2) = (rho_f * ka + p.z * kb, p.z * ka - rho_f * kb);
    let n2 = (x2 * x2 + y2 * y2).sqrt();
    let (c2, s2) = (x2 / n2, y2 / n2);
    let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
    let r = l.coxa + l.femur * c2 + l.tibia * c23;
    let dr3 = -l.tibia * s23;
    let dz3 = l.tibia * c23;
    let dr2 = -l.femur * s2 + dr3;
    let dz2 = l.femur * c2 + dz3;
    let det = dr2 * dz3 - dr3 * dz2;
    let measure = (r * det).abs() / (l.femur * l.tibia * (l.coxa.abs() + l.femur + l.tibia));
    if measure.is_nan() || measure < SINGULARITY_TOLERANCE {
        return Err(KinError::Singular {
            leg: leg.id,
            measure,
            tolerance: SINGULARITY_TOLERANCE,
        });
    }
    // Velocity and acceleration in the coxa frame: radial, tangential, vertical; the foot
    // is `r` out along the radial direction and `d` along the tangential one, so the rate
    // of `r` is the radial velocity plus `d` times the coxa's rate.
    let (vu, vt) = (c1 * v.x + s1 * v.y, -s1 * v.x + c1 * v.y);
    let (ar, at) = (c1 * a.x + s1 * a.y, -s1 * a.x + c1 * a.y);
    let dq1 = vt / r;
    let vr = vu + d * dq1;
    let dq2 = (dz3 * vr - dr3 * v.z) / det;
    let dq3 = (-dz2 * vr + dr2 * v.z) / det;
    let dq23 = dq2 + dq3;
    let r_vp = -l.femur * c2 * dq2 * dq2 - l.tibia * c23 * dq23 * dq23;
    let z_vp = -l.femur * s2 * dq2 * dq2 - l.tibia * s23 * dq23 * dq23;
    let ddq1 = (at - 2.0 * vr * dq1 + d * dq1 * dq1) / r;
    let br = ar + d * ddq1 + r * dq1 * dq1 - r_vp;
    let bz = a.z - z_vp;
    let ddq2 = (dz3 * br - dr3 * bz) / det;
    let ddq3 = (-dz2 * br + dr2 * bz) / det;
    let (dq, ddq) = (Vector3::new(dq1, dq2, dq3), Vector3::new(ddq1, ddq2, ddq3));
    if leg.angle_map.is_identity() {
        Ok((dq, ddq))
    } else {
        let sign = Vector3::from(leg.angle_map.sign);
        Ok((dq.component_mul(&sign), ddq.component_mul(&sign)))
    }
}
