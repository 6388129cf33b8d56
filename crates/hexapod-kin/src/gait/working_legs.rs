//! Walking on the legs that still work: a wave over them (one leg in the air at a time), the
//! body shifted over their support polygon, the other legs held lifted out of the way.

use nalgebra::{Vector2, Vector3};

use super::motion::smoothstep5;
use super::{Gait, GaitError, GaitParams, GaitPlanner, WalkCommand};
use crate::{LegId, NUM_LEGS, Robot};

/// The fewest working legs a walk can keep statically stable on: one in the air at a time
/// leaves three on the ground.
pub const MIN_WORKING_LEGS: usize = 4;

/// How far (m) above its neutral point a leg out of the walk holds its foot.
pub const RETIRED_LIFT: f64 = 0.05;

/// The stability margin (m) a body shift aims for: among the shifts that reach it, the walk
/// takes the fastest; if none does, the shift with the largest margin.
pub const TARGET_MARGIN: f64 = 0.025;

/// The order of a wave: rear to front on the left, then rear to front on the right.
const WAVE_ORDER: [LegId; NUM_LEGS] = [
    LegId::LeftRear,
    LegId::LeftMiddle,
    LegId::LeftFront,
    LegId::RightRear,
    LegId::RightMiddle,
    LegId::RightFront,
];

/// Body shifts tried (m, body frame): a square grid of this step ...
const SHIFT_STEP: f64 = 0.005;
/// ... out to this distance in x and y.
const SHIFT_REACH: f64 = 0.040;

/// The wave over the legs of `working` (`working[i]` for [`LegId::ALL`]`[i]`): `n` working
/// legs swing one at a time in [`WAVE_ORDER`] order, each lifting `1 / n` of a cycle after the
/// one before, duty factor `(n - 1) / n` (4/5 on five legs). On four legs (the quadruped
/// crawl, rear then front on each side) each swing takes 1/6 of the cycle (duty factor 5/6),
/// leaving all four feet down for 1/12 of a cycle between swings, for the body to sway over
/// the next support triangle. The legs out of the walk get the first working leg's phase (the
/// planner holds them lifted whatever their phase, [`GaitPlanner::for_working_legs`]). Six
/// working legs give the six-leg wave. Errors: [`GaitError::TooFewLegs`] below
/// [`MIN_WORKING_LEGS`].
pub fn working_legs_gait(working: &[bool; NUM_LEGS]) -> Result<Gait, GaitError> {
    let order: Vec<LegId> = WAVE_ORDER
        .into_iter()
        .filter(|leg| working[leg.index()])
        .collect();
    let n = order.len();
    if n < MIN_WORKING_LEGS {
        return Err(GaitError::TooFewLegs {
            working: n,
            required: MIN_WORKING_LEGS,
        });
    }
    let mut offsets = [0.0; NUM_LEGS];
    for (k, leg) in order.iter().enumerate() {
        offsets[leg.index()] = k as f64 / n as f64;
    }
    let duty = if n == MIN_WORKING_LEGS {
        5.0 / 6.0
    } else {
        (n - 1) as f64 / n as f64
    };
    Gait::new(duty, offsets)
}

/// A body sway over the gait cycle: while a leg swings the body is shifted by its target
/// (m, body frame x and y), and it moves from one target to the next, a quintic from rest to
/// rest, in the interval before that leg lifts off, when all the working feet are down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sway {
    /// The shift while each leg swings, in [`LegId::ALL`] order.
    targets: [Vector2<f64>; NUM_LEGS],
    /// The working legs (indices) in the order they swing, and how many.
    order: [usize; NUM_LEGS],
    legs: usize,
}

impl GaitPlanner {
    /// The body's sway (m, body frame) at `state`, and its first two time derivatives: zero
    /// without one.
    pub(crate) fn sway_at(
        &self,
        state: &crate::GaitState,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let zero = Vector3::zeros();
        let Some(sway) = &self.sway else {
            return (zero, zero, zero);
        };
        let n = sway.legs as f64;
        let swing = self.params.gait.swing_fraction();
        let gap = 1.0 / n - swing;
        let phase = state.cycle_phase();
        let rate = if state.is_walking() {
            1.0 / self.params.step_time
        } else {
            0.0
        };
        for k in 0..sway.legs {
            let start = k as f64 / n - gap;
            let u = (phase - start).rem_euclid(1.0);
            if u >= 1.0 / n {
                continue;
            }
            let to = sway.targets[sway.order[k]];
            let from = sway.targets[sway.order[(k + sway.legs - 1) % sway.legs]];
            let lift = |v: Vector2<f64>| Vector3::new(v.x, v.y, 0.0);
            if u >= gap {
                return (lift(to), zero, zero);
            }
            let (s, ds, dds) = smoothstep5(u / gap);
            let step = to - from;
            return (
                lift(from + step * s),
                lift(step * (ds * rate / gap)),
                lift(step * (dds * (rate / gap).powi(2))),
            );
        }
        (zero, zero, zero)
    }
}

/// A walk planned for the working legs ([`GaitPlanner::for_working_legs`]).
#[derive(Debug, Clone)]
pub struct WorkingLegsPlan {
    /// The planner: [`working_legs_gait`], the neutral feet of the working legs moved by
    /// `-body_shift`, the other legs held lifted.
    pub planner: GaitPlanner,
    /// The command asked for, scaled down (the same direction) to what the slower gait's
    /// step length allows.
    pub command: WalkCommand,
    /// How far the body moves over its feet (m, body frame x and y): the neutral feet of the
    /// working legs are moved by its opposite. Zero on four legs, where the body sways instead.
    pub body_shift: Vector2<f64>,
    /// Whether the body sways over the support triangle of each swing (the four-leg crawl).
    pub sways: bool,
    /// The least static stability margin (m) of the steady walk under `command` over one
    /// cycle ([`crate::GaitTable::min_margin`]).
    pub margin: f64,
}

impl GaitPlanner {
    /// A walk on the legs of `working` only, for `robot` with the parameters `params` (its gait
    /// replaced): the wave of [`working_legs_gait`], and on five legs the body shifted over the
    /// working feet, chosen among shifts up to 40 mm in x and y (a 5 mm grid) as the fastest
    /// walk under `command` whose least stability margin reaches [`TARGET_MARGIN`] (the
    /// largest margin if none does); on four legs, the crawl with the body swaying over the
    /// support triangle of each swing (the largest sway, at the shortest step time up to
    /// twice `params`', that plans and reaches the target margin). A shift whose envelope leaves a leg's workspace shortens the
    /// step length to what fits (down to a quarter of it). The legs out of the walk are
    /// held still with their feet [`RETIRED_LIFT`] above their standing neutral points (in
    /// swing for every reader of the plan). Errors: [`GaitError::TooFewLegs`], or the
    /// unshifted walk's error when no shift gives a walk; the plan's joint rates are checked
    /// ([`GaitPlanner::check_joint_rates`]).
    pub fn for_working_legs(
        robot: &Robot,
        params: GaitParams,
        working: [bool; NUM_LEGS],
        command: &WalkCommand,
    ) -> Result<WorkingLegsPlan, GaitError> {
        let gait = working_legs_gait(&working)?;
        let base = GaitPlanner::new(robot, GaitParams { gait, ..params })?;
        let standing = *base.neutral_feet();
        if working.iter().filter(|w| **w).count() == MIN_WORKING_LEGS {
            return swaying_plan(robot, params, gait, &working, &standing, command);
        }
        let steps = (SHIFT_REACH / SHIFT_STEP).round() as i32;
        let mut best: Option<(WorkingLegsPlan, f64)> = None;
        let mut first_error = None;
        for ix in -steps..=steps {
            for iy in -steps..=steps {
                let shift = Vector2::new(ix as f64, iy as f64) * SHIFT_STEP;
                let candidate = shifted_plan(robot, params, gait, &working, &standing, shift)
                    .and_then(|planner| planner.plan_for(command, shift));
                let plan = match candidate {
                    Ok(plan) => plan,
                    Err(error) => {
                        if shift == Vector2::zeros() {
                            first_error = Some(error);
                        }
                        continue;
                    }
                };
                let speed =
                    plan.command.forward.hypot(plan.command.sideways) + plan.command.yaw_rate.abs();
                // Reaching the target margin first, then speed, then margin, then the
                // smallest shift.
                let score = (
                    plan.margin >= TARGET_MARGIN,
                    speed,
                    plan.margin,
                    -shift.norm(),
                );
                let better = best.as_ref().is_none_or(|(b, b_speed)| {
                    let b_score = (
                        b.margin >= TARGET_MARGIN,
                        *b_speed,
                        b.margin,
                        -b.body_shift.norm(),
                    );
                    score.partial_cmp(&b_score) == Some(std::cmp::Ordering::Greater)
                });
                if better {
                    best = Some((plan, speed));
                }
            }
        }
        match best {
            Some((plan, _)) => {
                plan.planner.check_joint_rates(&plan.command)?;
                Ok(plan)
            }
            None => Err(first_error.unwrap_or(GaitError::TooFewLegs {
                working: working.iter().filter(|w| **w).count(),
                required: MIN_WORKING_LEGS,
            })),
        }
    }

    /// Whether each leg is out of the walk (held lifted), in [`LegId::ALL`] order.
    pub fn retired_legs(&self) -> [bool; NUM_LEGS] {
        self.retired
    }

    /// This planner's plan for `command` scaled to fit, with its margin.
    fn plan_for(
        self,
        command: &WalkCommand,
        shift: Vector2<f64>,
    ) -> Result<WorkingLegsPlan, GaitError> {
        let stroke = LegId::ALL
            .into_iter()
            .filter(|leg| !self.retired[leg.index()])
            .map(|leg| self.stroke(command, leg))
            .fold(0.0, f64::max);
        let scale = if stroke > self.params.step_length {
            self.params.step_length / stroke * (1.0 - 1e-9)
        } else {
            1.0
        };
        let command = WalkCommand::new(
            command.forward * scale,
            command.sideways * scale,
            command.yaw_rate * scale,
        );
        let margin = self.cycle_table(command)?.min_margin();
        Ok(WorkingLegsPlan {
            sways: self.sway.is_some(),
            planner: self,
            command,
            body_shift: shift,
            margin,
        })
    }
}

/// Fractions of the full sway (the centre of mass over the centroid of each support
/// triangle) tried on four legs, ...
const SWAY_FRACTIONS: [f64; 5] = [1.0, 0.85, 0.7, 0.55, 0.4];
/// ... at these multiples of the step time (a crawl's swings are short: 1/6 of a cycle).
const CRAWL_STEP_TIMES: [f64; 3] = [1.0, 1.5, 2.0];

/// The four-leg crawl: the body swaying over the support triangle of each swing, by the
/// largest fraction of [`SWAY_FRACTIONS`] (and the shortest step time of
/// [`CRAWL_STEP_TIMES`]) that plans within the workspace and the joints' rates and reaches
/// [`TARGET_MARGIN`], else the one with the largest margin.
fn swaying_plan(
    robot: &Robot,
    params: GaitParams,
    gait: Gait,
    working: &[bool; NUM_LEGS],
    standing: &[Vector3<f64>; NUM_LEGS],
    command: &WalkCommand,
) -> Result<WorkingLegsPlan, GaitError> {
    let order: Vec<usize> = WAVE_ORDER
        .into_iter()
        .map(LegId::index)
        .filter(|&i| working[i])
        .collect();
    let mut first_error = None;
    let mut best: Option<WorkingLegsPlan> = None;
    for scale in CRAWL_STEP_TIMES {
        let params = GaitParams {
            step_time: params.step_time * scale,
            ramp_time: params.ramp_time * scale,
            ..params
        };
        for fraction in SWAY_FRACTIONS {
            let planned = shifted_plan(robot, params, gait, working, standing, Vector2::zeros())
                .and_then(|mut planner| {
                    let mut sample = crate::GaitSample::default();
                    planner.evaluate(&planner.standing(), &mut sample)?;
                    let com = planner.center_of_mass(&sample.q).xy();
                    let mut targets = [Vector2::zeros(); NUM_LEGS];
                    for &i in &order {
                        let others: Vector2<f64> = order
                            .iter()
                            .filter(|&&k| k != i)
                            .map(|&k| planner.neutral[k].xy())
                            .sum();
                        targets[i] = (others / (order.len() - 1) as f64 - com) * fraction;
                    }
                    let mut legs = [0; NUM_LEGS];
                    legs[..order.len()].copy_from_slice(&order);
                    planner.sway = Some(Sway {
                        targets,
                        order: legs,
                        legs: order.len(),
                    });
                    let plan = planner.plan_for(command, Vector2::zeros())?;
                    plan.planner.check_joint_rates(&plan.command)?;
                    Ok(plan)
                });
            match planned {
                Ok(plan) => {
                    if plan.margin >= TARGET_MARGIN {
                        return Ok(plan);
                    }
                    if best.as_ref().is_none_or(|b| plan.margin > b.margin) {
                        best = Some(plan);
                    }
                }
                Err(error) => {
                    first_error.get_or_insert(error);
                }
            }
        }
    }
    best.ok_or_else(|| {
        first_error.unwrap_or(GaitError::TooFewLegs {
            working: order.len(),
            required: MIN_WORKING_LEGS,
        })
    })
}

/// The planner of `gait` with the working legs' neutral feet moved by `-shift`, the step
/// length shortened to fit if need be, and the other legs retired.
fn shifted_plan(
    robot: &Robot,
    params: GaitParams,
    gait: Gait,
    working: &[bool; NUM_LEGS],
    standing: &[Vector3<f64>; NUM_LEGS],
    shift: Vector2<f64>,
) -> Result<GaitPlanner, GaitError> {
    let neutral: [Vector3<f64>; NUM_LEGS] = std::array::from_fn(|i| {
        if working[i] {
            standing[i] - Vector3::new(shift.x, shift.y, 0.0)
        } else {
            standing[i]
        }
    });
    let mut params = GaitParams {
        gait,
        neutral_feet: Some(neutral),
        ..params
    };
    let mut planner = match GaitPlanner::new(robot, params) {
        Err(GaitError::OutOfWorkspace {
            parameter: "step_length",
            max,
            ..
        }) if max >= 0.25 * params.step_length => {
            params.step_length = max * (1.0 - 1e-6);
            GaitPlanner::new(robot, params)?
        }
        other => other?,
    };
    for leg in LegId::ALL {
        let i = leg.index();
        if working[i] {
            continue;
        }
        let lifted = (0..4)
            .map(|k| {
                planner.neutral_hip[i] + Vector3::new(0.0, 0.0, RETIRED_LIFT / (1 << k) as f64)
            })
            .find(|p| {
                let hip = &planner.hips[i];
                super::planner::check_point(robot, leg, &(hip.vector_to_body(p) + hip.position))
                    .is_ok()
            })
            .unwrap_or(planner.neutral_hip[i]);
        planner.retired[i] = true;
        planner.retired_feet[i] = lifted;
    }
    Ok(planner)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LegPhase;

    /// With the two middle legs out, or a diagonal pair, the crawl sways the body over each
    /// support triangle: a positive margin where a fixed body has none, continuous motion.
    #[test]
    fn four_legs_crawl_with_the_body_swaying_over_each_triangle() {
        let robot = Robot::phantomx();
        let command = paper_command(&robot);
        for working in [
            [true, false, true, true, false, true],
            [false, true, true, false, true, true],
        ] {
            let plan =
                GaitPlanner::for_working_legs(&robot, GaitParams::paper(), working, &command)
                    .unwrap();
            println!(
                "working {working:?}: sway, margin {:.4} m, forward {:.4} m/s, step time {} s",
                plan.margin,
                plan.command.forward,
                plan.planner.params().step_time
            );
            assert!(plan.sways);
            assert!(plan.margin > 0.01, "{working:?}: margin {}", plan.margin);
            assert!(plan.command.forward > 0.2 * command.forward);
            // The body's path and the joints are continuous and their rates are their
            // derivatives, in walking and across the sway's blends.
            let period = plan.planner.params().step_time;
            let (mut a, mut b) = (crate::GaitSample::default(), crate::GaitSample::default());
            let h = 1e-6;
            for k in 0..2000 {
                let t = 2.0 * period * k as f64 / 2000.0;
                plan.planner
                    .evaluate_steady(plan.command, t, &mut a)
                    .unwrap();
                plan.planner
                    .evaluate_steady(plan.command, t + h, &mut b)
                    .unwrap();
                let rate_error = ((b.q - a.q) / h - a.dq).amax();
                assert!(rate_error < 1e-2, "{working:?} at {t} s: {rate_error}");
                let jump = (b.body_pose.position - a.body_pose.position).norm();
                assert!(jump < 1e-6, "{working:?} at {t} s: the body jumps {jump} m");
            }
        }
    }

    fn paper_command(robot: &Robot) -> WalkCommand {
        let planner = GaitPlanner::new(robot, GaitParams::paper()).unwrap();
        WalkCommand::forward(planner.max_forward_speed())
    }

    #[test]
    fn waves_keep_all_but_one_working_leg_down() {
        for out in 0..NUM_LEGS {
            let mut working = [true; NUM_LEGS];
            working[out] = false;
            let gait = working_legs_gait(&working).unwrap();
            assert!((gait.duty_factor() - 0.8).abs() < 1e-12);
            for k in 0..100 {
                let phase = k as f64 / 100.0 + 0.001;
                let down = LegId::ALL
                    .into_iter()
                    .filter(|l| working[l.index()])
                    .filter(|l| gait.leg_phase(*l, phase).0 == LegPhase::Stance)
                    .count();
                assert_eq!(down, 4, "leg {out} out, phase {phase}");
            }
        }
        let mut corners = [true; NUM_LEGS];
        corners[LegId::LeftMiddle.index()] = false;
        corners[LegId::RightMiddle.index()] = false;
        assert!((working_legs_gait(&corners).unwrap().duty_factor() - 5.0 / 6.0).abs() < 1e-12);
        let three = [true, true, true, false, false, false];
        assert_eq!(
            working_legs_gait(&three).unwrap_err(),
            GaitError::TooFewLegs {
                working: 3,
                required: 4
            }
        );
    }

    /// For every single leg out, the plan walks forward with a positive margin over the
    /// working feet and holds the other leg lifted.
    #[test]
    fn every_single_leg_out_gives_a_stable_walk() {
        let robot = Robot::phantomx();
        let command = paper_command(&robot);
        for out in 0..NUM_LEGS {
            let working = std::array::from_fn(|i| i != out);
            let plan =
                GaitPlanner::for_working_legs(&robot, GaitParams::paper(), working, &command)
                    .unwrap();
            println!(
                "working {working:?}: shift ({:.3}, {:.3}) m, margin {:.4} m, forward {:.4} m/s, step {:.4} m",
                plan.body_shift.x,
                plan.body_shift.y,
                plan.margin,
                plan.command.forward,
                plan.planner.params().step_length
            );
            assert!(plan.margin > 0.01, "{working:?}: margin {}", plan.margin);
            assert!(plan.command.forward > 0.3 * command.forward);
            assert_eq!(plan.planner.retired_legs(), working.map(|w| !w));
            assert!(!plan.sways);
            let table = plan.planner.cycle_table(plan.command).unwrap();
            for sample in &table.samples {
                for leg in LegId::ALL.into_iter().filter(|l| !working[l.index()]) {
                    assert_eq!(sample.phases[leg.index()], LegPhase::Swing);
                    assert!(sample.feet_world[leg.index()].z > 0.02);
                    assert_eq!(sample.dq.fixed_rows::<3>(3 * leg.index()).amax(), 0.0);
                }
            }
        }
    }
}
