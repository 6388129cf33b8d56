//! Gaits and leg trajectories: the paper's tripod walk (40 mm, 30 mm, 2 s, 41 samples),
//! the gait patterns, continuity at every phase boundary, stance feet still in the world,
//! analytic joint rates and accelerations against finite differences, the stability margin,
//! commands that change during a walk, start and stop, typed errors, and evaluation without
//! allocation. Numbers the report quotes are printed (`cargo test --release -p hexapod-kin
//! --test gait -- --nocapture`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hexapod_kin::{
    Frame, Gait, GaitError, GaitKind, GaitParams, GaitPlanner, GaitSample, GaitState, JointVector,
    KinError, LegId, LegPhase, MAX_STEP_TIME, NUM_JOINTS, NUM_LEGS, Quoted, Robot, SupportMode,
    WalkCommand,
};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

// ---------------------------------------------------------------- allocation counting

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts the allocations of the current thread, so that a test can assert that a call makes
/// none while the other tests run in parallel.
struct CountingAllocator;

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

// ---------------------------------------------------------------- helpers

fn params(gait: Gait, support: SupportMode) -> GaitParams {
    GaitParams {
        gait,
        support,
        ..GaitParams::paper()
    }
}

fn planner(gait: Gait, support: SupportMode) -> GaitPlanner {
    GaitPlanner::new(&Robot::phantomx(), params(gait, support)).unwrap()
}

fn paper() -> GaitPlanner {
    planner(Gait::tripod(), SupportMode::Paper)
}

fn all_gaits() -> [Gait; 4] {
    [
        Gait::tripod(),
        Gait::ripple(),
        Gait::wave(),
        Gait::tetrapod(),
    ]
}

/// `command` scaled down, if needed, so that its largest stroke is `fraction` of the step
/// length.
fn within(planner: &GaitPlanner, command: WalkCommand, fraction: f64) -> WalkCommand {
    let largest = LegId::ALL
        .iter()
        .map(|&leg| planner.stroke(&command, leg))
        .fold(0.0, f64::max);
    let scale = fraction * planner.params().step_length / largest;
    if scale < 1.0 {
        WalkCommand::new(
            command.forward * scale,
            command.sideways * scale,
            command.yaw_rate * scale,
        )
    } else {
        command
    }
}

/// Commands at the largest stroke: straight ahead, backwards, sideways, diagonally, on the
/// spot, and about a point beside the robot while moving.
fn commands(planner: &GaitPlanner) -> Vec<WalkCommand> {
    let v = planner.max_forward_speed();
    let w = planner.max_yaw_rate();
    let list = [
        WalkCommand::forward(v),
        WalkCommand::forward(-v),
        WalkCommand::new(0.0, 0.8 * v, 0.0),
        WalkCommand::new(0.5 * v, -0.5 * v, 0.0),
        WalkCommand::new(0.0, 0.0, w),
        WalkCommand::new(0.0, 0.0, -0.9 * w),
        WalkCommand::turning_about(Vector2::new(0.0, 0.5), 0.05),
        WalkCommand::new(0.4 * v, 0.1 * v, 0.3 * w),
    ];
    // Each scaled to the step length, so all are admissible and most are at the limit.
    list.iter().map(|&c| within(planner, c, 1.0)).collect()
}

fn sample_at(planner: &GaitPlanner, command: WalkCommand, t: f64) -> GaitSample {
    let mut s = GaitSample::default();
    planner.evaluate_steady(command, t, &mut s).unwrap();
    s
}

fn eval(planner: &GaitPlanner, state: &GaitState) -> GaitSample {
    let mut s = GaitSample::default();
    planner.evaluate(state, &mut s).unwrap();
    s
}

fn max_abs(v: &JointVector) -> f64 {
    v.amax()
}

fn max_diff3(a: &[Vector3<f64>; NUM_LEGS], b: &[Vector3<f64>; NUM_LEGS]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
}

fn in_limits(robot: &Robot, q: &JointVector) -> Result<(), String> {
    for leg in robot.legs() {
        for (k, joint) in leg.joints.iter().enumerate() {
            let value = q[3 * leg.id.index() + k];
            if !joint.limits.contains(value) {
                return Err(format!("{} = {value} rad", joint.name));
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- gait patterns

/// The legs in swing at cycle phase `phi`, as leg numbers.
fn swinging(gait: &Gait, phi: f64) -> Vec<usize> {
    LegId::ALL
        .iter()
        .filter(|&&leg| gait.leg_phase(leg, phi).0 == LegPhase::Swing)
        .map(|leg| leg.number())
        .collect()
}

#[test]
fn tripod_is_the_papers_pattern() {
    let g = Gait::tripod();
    assert_eq!(g.kind(), GaitKind::Tripod);
    assert_eq!(g.duty_factor(), 0.5);
    for k in 0..100 {
        let phi = k as f64 / 100.0;
        let expected = if phi < 0.5 {
            vec![1, 3, 5]
        } else {
            vec![2, 4, 6]
        };
        assert_eq!(swinging(&g, phi), expected, "phase {phi}");
    }
    assert_eq!(g.min_legs_in_stance().0, 3);
}

#[test]
fn ripple_wave_and_tetrapod_have_their_duty_factors_and_phase_patterns() {
    // Ripple: duty 2/3, one leg per side in the air, each side rear to front, sides half a
    // cycle apart.
    let ripple = Gait::ripple();
    assert_eq!(ripple.kind(), GaitKind::Ripple);
    assert!((ripple.duty_factor() - 2.0 / 3.0).abs() < 1e-15);
    let o = ripple.phase_offsets();
    for (left, right) in [(2, 3), (1, 4), (0, 5)] {
        assert!(((o[right] - o[left]).rem_euclid(1.0) - 0.5).abs() < 1e-12);
    }
    // Rear to front on each side: 3 -> 2 -> 1 and 4 -> 5 -> 6, a third of a cycle apart.
    for (a, b) in [(2, 1), (1, 0), (3, 4), (4, 5)] {
        assert!(((o[b] - o[a]).rem_euclid(1.0) - 1.0 / 3.0).abs() < 1e-12);
    }
    // Wave: duty 5/6, one leg at a time in the order 3, 2, 1, 4, 5, 6.
    let wave = Gait::wave();
    assert!((wave.duty_factor() - 5.0 / 6.0).abs() < 1e-15);
    let order: Vec<usize> = (0..6)
        .map(|k| swinging(&wave, (k as f64 + 0.5) / 6.0))
        .map(|legs| {
            assert_eq!(legs.len(), 1);
            legs[0]
        })
        .collect();
    assert_eq!(order, vec![3, 2, 1, 4, 5, 6]);
    // Tetrapod: duty 2/3, the diagonal pairs (3, 5), (2, 6), (1, 4) in turn.
    let tetrapod = Gait::tetrapod();
    assert!((tetrapod.duty_factor() - 2.0 / 3.0).abs() < 1e-15);
    let pairs: Vec<Vec<usize>> = (0..3)
        .map(|k| swinging(&tetrapod, (k as f64 + 0.5) / 3.0))
        .collect();
    assert_eq!(pairs, vec![vec![3, 5], vec![2, 6], vec![1, 4]]);

    // Legs in the air at every instant (sampled finely, boundaries included).
    for (gait, in_air, stance_min) in [(ripple, 2, 4), (wave, 1, 5), (tetrapod, 2, 4)] {
        assert_eq!(gait.min_legs_in_stance().0, stance_min, "{:?}", gait.kind());
        for k in 0..6000 {
            let phi = k as f64 / 6000.0;
            let n = swinging(&gait, phi).len();
            assert!(
                n <= in_air,
                "{:?} at {phi}: {n} legs in the air",
                gait.kind()
            );
            if gait.kind() == GaitKind::Ripple {
                let legs = swinging(&gait, phi);
                let left = legs.iter().filter(|&&l| l <= 3).count();
                assert!(
                    left <= 1 && legs.len() - left <= 1,
                    "ripple at {phi}: {legs:?}"
                );
            }
        }
    }
    // Every leg spends its duty factor in stance.
    for gait in all_gaits() {
        for leg in LegId::ALL {
            let n = 60_000;
            let stance = (0..n)
                .filter(|k| gait.leg_phase(leg, *k as f64 / n as f64).0 == LegPhase::Stance)
                .count();
            assert!((stance as f64 / n as f64 - gait.duty_factor()).abs() < 1e-4);
        }
    }
}

#[test]
fn user_gaits_are_checked() {
    let custom = Gait::new(0.75, [0.0, 0.25, 0.5, 0.75, 0.0, 0.5]).unwrap();
    assert_eq!(custom.kind(), GaitKind::Custom);
    assert!(custom.min_legs_in_stance().0 >= 3);
    for bad in [0.0, 1.0, -0.2, 1.5, f64::NAN] {
        match Gait::new(bad, [0.0; 6]) {
            Err(GaitError::OutOfRange {
                parameter,
                value,
                allowed,
            }) => {
                assert_eq!(parameter, "duty_factor");
                assert!(value.is_nan() || value == bad);
                assert_eq!(allowed.to_string(), "(0, 1)");
            }
            other => panic!("duty factor {bad}: {other:?}"),
        }
    }
    let e = Gait::new(0.7, [0.0, 0.1, 1.0, 0.3, 0.4, 0.5]).unwrap_err();
    assert!(
        matches!(&e, GaitError::OutOfRange { parameter, value, .. } if parameter == "phase_offsets[2]" && *value == 1.0)
    );
    assert!(e.to_string().contains("phase_offsets[2] = 1") && e.to_string().contains("[0, 1)"));
    // All legs together: nothing holds the body during the swing.
    let e = Gait::new(0.8, [0.3; 6]).unwrap_err();
    assert!(
        matches!(
            e,
            GaitError::TooFewInStance {
                in_stance: 0,
                required: 3,
                ..
            }
        ),
        "{e:?}"
    );
    // A duty factor under 1/2 always leaves fewer than three legs down somewhere.
    let e = Gait::new(0.45, [0.0, 0.5, 0.0, 0.5, 0.0, 0.5]).unwrap_err();
    assert!(
        matches!(e, GaitError::TooFewInStance { in_stance: 0, .. }),
        "{e:?}"
    );
    // Four legs up at once with a 2/3 duty factor.
    let e = Gait::new(2.0 / 3.0, [0.0, 0.0, 0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0]).unwrap_err();
    assert!(
        matches!(e, GaitError::TooFewInStance { in_stance: 2, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("at least 3"));
    // Exactly simultaneous events are one instant: a user tetrapod passes.
    let third = 1.0 / 3.0;
    Gait::new(
        1.0 - third,
        [2.0 * third, third, 0.0, 2.0 * third, 0.0, third],
    )
    .unwrap();
}

// ---------------------------------------------------------------- parameters

fn expect_range(result: Result<GaitPlanner, GaitError>, name: &str, allowed: &str) -> String {
    match result {
        Err(e @ GaitError::OutOfRange { .. }) => {
            let GaitError::OutOfRange {
                parameter,
                allowed: range,
                ..
            } = &e
            else {
                unreachable!()
            };
            assert_eq!(parameter, name);
            assert_eq!(range.to_string(), allowed);
            e.to_string()
        }
        other => panic!("{name}: expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn bad_parameters_give_typed_errors_before_anything_runs() {
    let robot = Robot::phantomx();
    let p = GaitParams::paper();
    // Over an hour a step plans a robot that does not move; 1e308 once hung the event loop.
    for bad in [
        0.0,
        -2.0,
        f64::NAN,
        f64::INFINITY,
        MAX_STEP_TIME * 1.001,
        1e308,
    ] {
        let message = expect_range(
            GaitPlanner::new(
                &robot,
                GaitParams {
                    step_time: bad,
                    ..p
                },
            ),
            "step_time",
            "(0, 3600]",
        );
        assert!(
            message.starts_with(&format!("step_time = {}", Quoted(bad))),
            "{message}"
        );
    }
    assert!(
        GaitPlanner::new(
            &robot,
            GaitParams {
                step_time: MAX_STEP_TIME,
                ..p
            }
        )
        .is_ok()
    );
    for (name, change) in [
        (
            "step_length",
            GaitParams {
                step_length: 0.0,
                ..p
            },
        ),
        (
            "step_length",
            GaitParams {
                step_length: -0.01,
                ..p
            },
        ),
        (
            "step_height",
            GaitParams {
                step_height: 0.0,
                ..p
            },
        ),
        (
            "step_height",
            GaitParams {
                step_height: f64::NAN,
                ..p
            },
        ),
        (
            "ramp_time",
            GaitParams {
                ramp_time: 0.0,
                ..p
            },
        ),
    ] {
        expect_range(GaitPlanner::new(&robot, change), name, "(0, inf)");
    }
    for samples in [0, 1] {
        let e = GaitPlanner::new(&robot, GaitParams { samples, ..p }).unwrap_err();
        assert_eq!(
            e,
            GaitError::TooFewSamples {
                value: samples,
                min: 2
            }
        );
        assert!(e.to_string().contains(&format!("samples = {samples}")));
    }

    // Too long a step: the foot leaves the workspace; the error gives the longest that works,
    // and that one is accepted.
    for support in [SupportMode::Paper, SupportMode::Straight] {
        let long = GaitParams {
            step_length: 0.5,
            support,
            ..p
        };
        let e = GaitPlanner::new(&robot, long).unwrap_err();
        let GaitError::OutOfWorkspace {
            parameter,
            value,
            max,
            ..
        } = e.clone()
        else {
            panic!("{e:?}")
        };
        assert_eq!((parameter, value), ("step_length", 0.5));
        assert!(max > 0.04 && max < 0.5, "{max}");
        println!("{support:?}: longest step length {max:.4} m; {e}");
        GaitPlanner::new(
            &robot,
            GaitParams {
                step_length: max,
                support,
                ..long
            },
        )
        .unwrap();
        assert!(
            GaitPlanner::new(
                &robot,
                GaitParams {
                    step_length: max + 1e-6,
                    support,
                    ..long
                }
            )
            .is_err()
        );
        // Too high a step.
        let high = GaitParams {
            step_height: 0.3,
            support,
            ..p
        };
        let e = GaitPlanner::new(&robot, high).unwrap_err();
        let GaitError::OutOfWorkspace {
            parameter,
            max,
            source,
            ..
        } = e.clone()
        else {
            panic!("{e:?}")
        };
        assert_eq!(parameter, "step_height");
        assert!(matches!(
            source,
            KinError::Unreachable { .. } | KinError::JointLimit { .. }
        ));
        assert!(max > 0.03 && max < 0.3, "{max}");
        println!("{support:?}: highest step height {max:.4} m; {e}");
        assert!(e.to_string().contains("step_height = 0.3 m") && e.to_string().contains("(0, "));
    }

    // Neutral feet off the ground plane, above the hips, or out of reach.
    let mut feet = robot.feet_positions(&robot.standing_pose(), Frame::Body);
    feet[3].z += 0.01;
    let e = GaitPlanner::new(
        &robot,
        GaitParams {
            neutral_feet: Some(feet),
            ..p
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            GaitError::NeutralNotLevel {
                leg: LegId::RightRear,
                ..
            }
        ),
        "{e:?}"
    );
    let mut feet = robot.feet_positions(&robot.standing_pose(), Frame::Body);
    for f in &mut feet {
        f.z = 0.05;
    }
    let e = GaitPlanner::new(
        &robot,
        GaitParams {
            neutral_feet: Some(feet),
            ..p
        },
    )
    .unwrap_err();
    assert!(matches!(e, GaitError::NeutralNotLevel { .. }), "{e:?}");
    let mut feet = robot.feet_positions(&robot.standing_pose(), Frame::Body);
    feet[1].y = 0.6;
    let e = GaitPlanner::new(
        &robot,
        GaitParams {
            neutral_feet: Some(feet),
            ..p
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            GaitError::NeutralFoot {
                leg: LegId::LeftMiddle,
                source: KinError::Unreachable { .. }
            }
        ),
        "{e:?}"
    );
}

/// The paper's gait at its full speed with the step time `step_time` (s).
fn full_speed_rates(step_time: f64) -> Result<(), GaitError> {
    let robot = Robot::phantomx();
    let planner = GaitPlanner::new(
        &robot,
        GaitParams {
            step_time,
            ..GaitParams::paper()
        },
    )
    .unwrap();
    planner.check_joint_rates(&WalkCommand::forward(planner.max_forward_speed()))
}

#[test]
fn a_plan_faster_than_the_servos_is_refused_with_the_step_time_that_works() {
    // The paper's walk turns its joints far below the AX-12's 6.18 rad/s.
    full_speed_rates(2.0).unwrap();
    // A step of 1 us once planned 80 000 m/s and ran.
    let e = full_speed_rates(1e-6).unwrap_err();
    let GaitError::TooFast {
        rate,
        limit,
        min_step_time,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert!(rate > 1e6 && (limit - 6.178465).abs() < 1e-12, "{e}");
    let message = e.to_string();
    assert!(message.contains("step time 1e-6 s"), "{message}");
    assert!(message.contains("its limit is 6.178465 rad/s"), "{message}");
    // The rates scale with the inverse of the step time: the step time it names is the edge.
    assert!((0.3..0.7).contains(&min_step_time), "{min_step_time}");
    assert!(matches!(
        full_speed_rates(0.98 * min_step_time),
        Err(GaitError::TooFast { .. })
    ));
    full_speed_rates(1.02 * min_step_time).unwrap();
    // Commands the stroke cannot take are refused first, as by check_command.
    let planner = paper();
    assert!(matches!(
        planner.check_joint_rates(&WalkCommand::forward(1.0)),
        Err(GaitError::CommandTooLarge { .. })
    ));
}

#[test]
fn commands_beyond_the_step_length_are_refused_and_leave_the_walk_unchanged() {
    let planner = paper();
    let v = planner.max_forward_speed();
    assert!((v - 0.04).abs() < 1e-15, "paper: 40 mm a stance of 1 s");
    let e = planner
        .check_command(&WalkCommand::forward(1.5 * v))
        .unwrap_err();
    let GaitError::CommandTooLarge {
        stroke, max_stroke, ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert!((stroke - 0.06).abs() < 1e-12 && max_stroke == 0.04);
    assert!(
        e.to_string().contains("allowed stroke is [0, 0.04] m"),
        "{e}"
    );
    let e = planner
        .check_command(&WalkCommand::new(0.0, f64::NAN, 0.0))
        .unwrap_err();
    assert!(
        matches!(e, GaitError::OutOfRange { ref parameter, .. } if parameter == "command.sideways")
    );
    assert!(
        planner
            .steady_state(WalkCommand::new(0.0, 0.0, 1.0), 0.0)
            .is_err()
    );

    let mut state = planner.standing();
    let before = state;
    assert!(
        planner
            .set_command(&mut state, WalkCommand::forward(0.05))
            .is_err()
    );
    assert_eq!(state, before);
    assert!(planner.advance(&mut state, -1e-3).is_err());
    assert!(planner.advance(&mut state, f64::NAN).is_err());
    assert_eq!(state, before);
    // The whole schedule is checked before the walk starts.
    let schedule = [
        (0.0, WalkCommand::forward(0.02)),
        (1.0, WalkCommand::forward(0.2)),
    ];
    assert!(planner.simulate(&mut state, &schedule, 2.0, 0.01).is_err());
    let unordered = [(1.0, WalkCommand::forward(0.02)), (0.5, WalkCommand::STOP)];
    let e = planner
        .simulate(&mut state, &unordered, 2.0, 0.01)
        .unwrap_err();
    assert!(
        matches!(e, GaitError::OutOfRange { ref parameter, .. } if parameter == "commands[1].time")
    );
    assert_eq!(state, before);
}

// ---------------------------------------------------------------- the paper's walk

#[test]
fn paper_walk_swings_legs_1_3_5_then_2_4_6_with_every_joint_within_limits() {
    let robot = Robot::phantomx();
    for support in [SupportMode::Paper, SupportMode::Straight] {
        let planner = planner(Gait::tripod(), support);
        let command = WalkCommand::forward(planner.max_forward_speed());
        let table = planner.cycle_table(command).unwrap();
        assert_eq!(table.len(), 41);
        for (k, s) in table.samples.iter().enumerate() {
            assert!((s.time - 0.05 * k as f64).abs() < 1e-12);
            let first_second = s.time < 1.0 - 1e-12 || s.time > 2.0 - 1e-12;
            for leg in LegId::ALL {
                let odd = leg.number() % 2 == 1;
                let expected = if odd == first_second {
                    LegPhase::Swing
                } else {
                    LegPhase::Stance
                };
                assert_eq!(
                    s.phases[leg.index()],
                    expected,
                    "{support:?} {leg} at {} s",
                    s.time
                );
            }
            in_limits(&robot, &s.q).unwrap();
        }
        // Ten seconds, finely: every joint within its limits, rates within the AX-12's speed.
        let mut largest_rate: f64 = 0.0;
        let mut range = [(f64::INFINITY, f64::NEG_INFINITY); NUM_JOINTS];
        for k in 0..=10_000 {
            let s = sample_at(&planner, command, k as f64 * 1e-3);
            in_limits(&robot, &s.q).unwrap_or_else(|e| panic!("{support:?} at {} s: {e}", s.time));
            largest_rate = largest_rate.max(max_abs(&s.dq));
            for (r, &q) in range.iter_mut().zip(s.q.iter()) {
                *r = (r.0.min(q), r.1.max(q));
            }
        }
        assert!(largest_rate < robot.legs()[0].joints[0].limits.velocity);
        let deg = |r: (f64, f64)| (r.0.to_degrees(), r.1.to_degrees());
        println!(
            "{support:?}: legs 1-3 ranges (deg) coxa {:.2?} {:.2?} {:.2?}, femur {:.2?} {:.2?} {:.2?}, \
             tibia {:.2?} {:.2?} {:.2?}; largest joint rate {largest_rate:.3} rad/s",
            deg(range[0]),
            deg(range[3]),
            deg(range[6]),
            deg(range[1]),
            deg(range[4]),
            deg(range[7]),
            deg(range[2]),
            deg(range[5]),
            deg(range[8]),
        );
    }
}

#[test]
fn paper_support_turns_only_the_coxa() {
    let planner = paper();
    let command = WalkCommand::forward(planner.max_forward_speed());
    let (femur, tibia) = (0.0, -std::f64::consts::FRAC_PI_2);
    let mut coxa_range = [(f64::INFINITY, f64::NEG_INFINITY); NUM_LEGS];
    let mut slip: f64 = 0.0;
    for k in 0..=4000 {
        let s = sample_at(&planner, command, k as f64 * 5e-4);
        for leg in LegId::ALL {
            let i = leg.index();
            if s.phases[i] == LegPhase::Stance {
                assert!(
                    (s.q[3 * i + 1] - femur).abs() < 1e-12,
                    "{leg} femur {}",
                    s.q[3 * i + 1]
                );
                assert!(
                    (s.q[3 * i + 2] - tibia).abs() < 1e-12,
                    "{leg} tibia {}",
                    s.q[3 * i + 2]
                );
                assert!(s.dq[3 * i + 1].abs() < 1e-12 && s.dq[3 * i + 2].abs() < 1e-12);
                assert!(s.ddq[3 * i + 1].abs() < 1e-11 && s.ddq[3 * i + 2].abs() < 1e-11);
                let c = s.q[3 * i];
                coxa_range[i] = (coxa_range[i].0.min(c), coxa_range[i].1.max(c));
                slip = slip.max(s.feet_world_velocity[i].norm());
                assert!(s.feet_world[i].z.abs() < 1e-12, "stance foot on the ground");
            }
        }
    }
    for (i, (lo, hi)) in coxa_range.iter().enumerate() {
        assert!(
            hi - lo > 0.2,
            "leg {}: the coxa turns in stance ({lo}..{hi})",
            i + 1
        );
    }
    println!(
        "Paper support: stance coxa sweeps (deg) {:?}; largest stance-foot slip speed {:.4} m/s",
        coxa_range.map(|(lo, hi)| ((hi - lo).to_degrees() * 100.0).round() / 100.0),
        slip
    );
}

#[test]
fn straight_support_keeps_stance_feet_still_in_the_world() {
    for gait in all_gaits() {
        let planner = planner(gait, SupportMode::Straight);
        for command in commands(&planner) {
            let mut held: [Option<Vector3<f64>>; NUM_LEGS] = [None; NUM_LEGS];
            let mut worst: f64 = 0.0;
            for k in 0..=2000 {
                let s = sample_at(&planner, command, k as f64 * 5e-3);
                for (i, slot) in held.iter_mut().enumerate() {
                    match (s.phases[i], *slot) {
                        (LegPhase::Stance, None) => *slot = Some(s.feet_world[i]),
                        (LegPhase::Stance, Some(p)) => {
                            worst = worst.max((s.feet_world[i] - p).norm());
                            assert!(s.feet_world_velocity[i].norm() < 1e-12);
                            assert!(s.feet_world_acceleration[i].norm() < 1e-11);
                        }
                        (LegPhase::Swing, _) => *slot = None,
                    }
                }
            }
            assert!(
                worst < 1e-9,
                "{:?} {command:?}: stance foot moved {worst} m",
                gait.kind()
            );
        }
    }
}

#[test]
fn swing_apex_equals_the_step_height() {
    for gait in all_gaits() {
        for support in [SupportMode::Paper, SupportMode::Straight] {
            let planner = planner(gait, support);
            let command = commands(&planner)[3];
            let swing = planner.swing_time();
            let h = planner.body_height();
            for leg in LegId::ALL {
                // Mid-swing of the first swing after t = 0.
                let lift_off = gait.phase_offset(leg) * planner.params().step_time;
                let s = sample_at(&planner, command, lift_off + 0.5 * swing);
                let i = leg.index();
                assert_eq!(s.phases[i], LegPhase::Swing);
                assert!((s.swing_progress[i] - 0.5).abs() < 1e-12);
                assert!(
                    (s.feet_world[i].z - 0.030).abs() < 1e-12,
                    "{}",
                    s.feet_world[i].z
                );
                assert!((s.feet_body[i].z + h - 0.030).abs() < 1e-12);
                assert!(s.feet_body_velocity[i].z.abs() < 1e-12);
                // Highest point over the swing, finely sampled.
                let top = (0..=1000)
                    .map(|k| sample_at(&planner, command, lift_off + swing * k as f64 / 1000.0))
                    .map(|s| s.feet_world[i].z)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!((top - 0.030).abs() < 1e-12, "{top}");
            }
        }
    }
}

// ---------------------------------------------------------------- continuity and rates

/// The instants of every lift-off and touch-down (and apex) in `[0, 2 cycles)`.
fn boundaries(planner: &GaitPlanner) -> Vec<f64> {
    let t = planner.params().step_time;
    let gait = planner.gait();
    let mut times = Vec::new();
    for leg in LegId::ALL {
        let lift = gait.phase_offset(leg) * t;
        for cycle in 0..2 {
            let base = lift + cycle as f64 * t;
            times.extend([
                base,
                base + planner.swing_time(),
                base + 0.5 * planner.swing_time(),
            ]);
        }
    }
    times
}

#[test]
fn position_velocity_and_acceleration_are_continuous_at_every_phase_boundary() {
    let eps = 1e-10;
    let mut worst = [0.0f64; 6];
    for gait in all_gaits() {
        for support in [SupportMode::Paper, SupportMode::Straight] {
            let planner = planner(gait, support);
            for command in commands(&planner) {
                for t in boundaries(&planner) {
                    let a = sample_at(&planner, command, t - eps);
                    let b = sample_at(&planner, command, t + eps);
                    let jumps = jumps(&a, &b);
                    let limits = JUMP_LIMITS;
                    for k in 0..6 {
                        worst[k] = worst[k].max(jumps[k]);
                        assert!(
                            jumps[k] < limits[k],
                            "{:?} {support:?} {command:?} at t = {t}: jump {k} = {}",
                            gait.kind(),
                            jumps[k]
                        );
                    }
                }
            }
        }
    }
    println!(
        "largest change across a boundary (2e-10 s): q {:.1e}, dq {:.1e}, ddq {:.1e}, foot {:.1e}, vel {:.1e}, acc {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
}

/// Central differences of angles and foot positions against the analytic rates.
fn check_rates(planner: &GaitPlanner, at: impl Fn(f64) -> GaitSample, t: f64) -> [f64; 4] {
    let h = 2e-6;
    let (m, s, p) = (at(t - h), at(t), at(t + h));
    let dq = (p.q - m.q) / (2.0 * h);
    let ddq = (p.dq - m.dq) / (2.0 * h);
    let scale = 1.0 + max_abs(&s.dq);
    let e_dq = (dq - s.dq).amax() / scale;
    let e_ddq = (ddq - s.ddq).amax() / (1.0 + max_abs(&s.ddq));
    let mut e_feet: f64 = 0.0;
    for i in 0..NUM_LEGS {
        let v_body = (p.feet_body[i] - m.feet_body[i]) / (2.0 * h);
        let a_body = (p.feet_body_velocity[i] - m.feet_body_velocity[i]) / (2.0 * h);
        let v_world = (p.feet_world[i] - m.feet_world[i]) / (2.0 * h);
        let a_world = (p.feet_world_velocity[i] - m.feet_world_velocity[i]) / (2.0 * h);
        e_feet = e_feet
            .max((v_body - s.feet_body_velocity[i]).amax())
            .max((a_body - s.feet_body_acceleration[i]).amax())
            .max((v_world - s.feet_world_velocity[i]).amax())
            .max((a_world - s.feet_world_acceleration[i]).amax());
    }
    // The Jacobian path agrees with the crate's own solve of J dq = v.
    let mut e_jac: f64 = 0.0;
    for leg in LegId::ALL {
        let i = leg.index();
        let q = s.q.fixed_rows::<3>(3 * i).into_owned();
        let rates = planner
            .robot()
            .leg_joint_rates(leg, &q, &s.feet_body_velocity[i], Frame::Body)
            .unwrap();
        e_jac = e_jac.max((rates - s.dq.fixed_rows::<3>(3 * i)).amax());
    }
    [e_dq, e_ddq, e_feet, e_jac]
}

#[test]
fn analytic_rates_and_accelerations_equal_finite_differences() {
    let mut worst = [0.0f64; 4];
    for gait in all_gaits() {
        for support in [SupportMode::Paper, SupportMode::Straight] {
            let planner = planner(gait, support);
            let bounds = boundaries(&planner);
            for command in commands(&planner) {
                for k in 0..40 {
                    let t = 0.0731 + 0.0997 * k as f64;
                    if bounds.iter().any(|b| (b - t).abs() < 1e-3) {
                        continue;
                    }
                    let e = check_rates(&planner, |t| sample_at(&planner, command, t), t);
                    for j in 0..4 {
                        worst[j] = worst[j].max(e[j]);
                    }
                    assert!(
                        e[0] < 1e-7 && e[1] < 1e-6 && e[2] < 1e-7 && e[3] < 1e-12,
                        "{:?} {support:?} {command:?} t = {t}: {e:?}",
                        gait.kind()
                    );
                }
            }
        }
    }
    println!(
        "finite differences vs analytic: dq {:.1e}, ddq {:.1e}, feet {:.1e}, vs crate Jacobian {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

// ---------------------------------------------------------------- stability

#[test]
fn stability_margin_is_positive_through_the_tripod_walk() {
    for support in [SupportMode::Paper, SupportMode::Straight] {
        let planner = planner(Gait::tripod(), support);
        let command = WalkCommand::forward(planner.max_forward_speed());
        // The paper's 10 s walk at its 41 samples a step time, and every millisecond.
        let table = planner.steady_table(command, 10.0).unwrap();
        assert_eq!(table.len(), 201);
        let sampled = table.min_margin();
        let mut fine = f64::INFINITY;
        let mut at = 0.0;
        for k in 0..=10_000 {
            let s = sample_at(&planner, command, k as f64 * 1e-3);
            let m = planner.stability_margin(&s);
            assert_eq!(m.legs_in_stance, s.legs_in_stance());
            assert!(m.legs_in_stance >= 3);
            if m.margin < fine {
                (fine, at) = (m.margin, s.time);
            }
        }
        assert!(sampled > 0.0 && fine > 0.0);
        println!(
            "tripod, {support:?}: smallest stability margin {:.2} mm (41 samples a step over 10 s: {:.2} mm), at t = {at:.3} s",
            fine * 1e3,
            sampled * 1e3
        );
    }
    // Standing on six feet, and the other gaits.
    let standing_planner = paper();
    let s = eval(&standing_planner, &standing_planner.standing());
    let m = standing_planner.stability_margin(&s);
    assert_eq!(m.legs_in_stance, 6);
    println!(
        "standing: margin {:.2} mm, centre of mass {:?} m (world)",
        m.margin * 1e3,
        m.center_of_mass
    );
    assert!(m.margin > 0.05);
    for gait in all_gaits() {
        let planner = planner(gait, SupportMode::Straight);
        let worst = commands(&planner)
            .into_iter()
            .map(|c| planner.steady_table(c, 4.0).unwrap().min_margin())
            .fold(f64::INFINITY, f64::min);
        println!(
            "{:?}: smallest margin over eight commands at full stroke {:.2} mm",
            gait.kind(),
            worst * 1e3
        );
        assert!(worst > 0.0);
    }
}

#[test]
fn the_centre_of_mass_is_the_mass_weighted_mean_of_the_links() {
    let planner = paper();
    let robot = planner.robot();
    let q = robot.standing_pose();
    let com = planner.center_of_mass(&q);
    // Symmetric robot, symmetric pose: on the body's x-z plane, below the hips (the servos
    // hang under the links).
    assert!(com.y.abs() < 1e-12, "{com}");
    assert!(com.z < 0.0 && com.z > -0.05, "{com}");
    // Turning every coxa forward moves it forward.
    let mut forward = q;
    for leg in LegId::ALL {
        forward[3 * leg.index()] += if leg.number() <= 3 { -0.2 } else { 0.2 };
    }
    assert!(planner.center_of_mass(&forward).x > com.x + 1e-3);
}

// ---------------------------------------------------------------- walking with commands

/// The largest changes of angles, rates, accelerations, foot positions, velocities and
/// accelerations (body frame) from `a` to `b`.
fn jumps(a: &GaitSample, b: &GaitSample) -> [f64; 6] {
    [
        (b.q - a.q).amax(),
        (b.dq - a.dq).amax(),
        (b.ddq - a.ddq).amax(),
        max_diff3(&a.feet_body, &b.feet_body),
        max_diff3(&a.feet_body_velocity, &b.feet_body_velocity),
        max_diff3(&a.feet_body_acceleration, &b.feet_body_acceleration),
    ]
}

/// Over 2e-10 s angles and positions move by rate * 2e-10, rates by acceleration * 2e-10,
/// accelerations by jerk * 2e-10 (jerk below 1e4 rad/s^3 and m/s^3, the wave gait's short
/// swing): a jump is far larger.
const JUMP_LIMITS: [f64; 6] = [1e-9, 1e-8, 3e-6, 1e-10, 1e-9, 3e-6];

/// Stance or swing of each leg, and whether its swing is past the apex: the instants where
/// these change are where the trajectory's jerk jumps.
fn signature(s: &GaitSample) -> [(LegPhase, bool); NUM_LEGS] {
    std::array::from_fn(|i| (s.phases[i], s.swing_progress[i] >= 0.5))
}

/// Steps the walk in `dt` steps for `duration` s. Where a leg lifts off, passes its apex or
/// touches down within a step, the instant is found by bisection and the walk is compared just before and
/// just after it (no jump in position, velocity or acceleration); on the other steps the
/// analytic rates must integrate to the angles and the accelerations to the rates (mid-point
/// rule), also while the body's twist changes. In `Straight` support stance feet must stay
/// put in the world. Returns the number of events checked.
fn walk_and_check(planner: &GaitPlanner, state: &mut GaitState, duration: f64) -> usize {
    let dt = 2e-4;
    let steps = (duration / dt).round() as usize;
    let mut previous = eval(planner, state);
    let mut held: [Option<Vector3<f64>>; NUM_LEGS] = [None; NUM_LEGS];
    let mut events = 0;
    let after = |state: &GaitState, tau: f64| {
        let mut s = *state;
        planner.advance(&mut s, tau.max(0.0)).unwrap();
        eval(planner, &s)
    };
    for _ in 0..steps {
        let mut next_state = *state;
        planner.advance(&mut next_state, dt).unwrap();
        let next = eval(planner, &next_state);
        if signature(&next) != signature(&previous) {
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if signature(&after(state, mid)) == signature(&previous) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let (a, b) = (after(state, lo - 1e-10), after(state, hi + 1e-10));
            let jump = jumps(&a, &b);
            for k in 0..6 {
                assert!(
                    jump[k] < JUMP_LIMITS[k],
                    "t = {}: jump {k} = {} at a lift-off, apex or touch-down",
                    a.time,
                    jump[k]
                );
            }
            events += 1;
        } else {
            // Mid-point rule: (q1 - q0) / dt = (dq0 + dq1) / 2 + O(dt^2).
            let e_q = ((next.q - previous.q) / dt - (next.dq + previous.dq) * 0.5).amax();
            let e_dq = ((next.dq - previous.dq) / dt - (next.ddq + previous.ddq) * 0.5).amax();
            assert!(
                e_q < 1e-4,
                "t = {}: angles and rates disagree by {e_q}",
                next.time
            );
            assert!(
                e_dq < 5e-3,
                "t = {}: rates and accelerations disagree by {e_dq}",
                next.time
            );
        }
        if planner.params().support == SupportMode::Straight {
            for (i, slot) in held.iter_mut().enumerate() {
                match (next.phases[i], *slot) {
                    (LegPhase::Stance, None) => *slot = Some(next.feet_world[i]),
                    (LegPhase::Stance, Some(p)) => {
                        assert!((next.feet_world[i] - p).norm() < 1e-9, "{}", next.time)
                    }
                    (LegPhase::Swing, _) => *slot = None,
                }
            }
        }
        *state = next_state;
        previous = next;
    }
    events
}

#[test]
fn the_walk_starts_from_standing_and_stops_back_to_it() {
    for gait in all_gaits() {
        for support in [SupportMode::Paper, SupportMode::Straight] {
            let planner = planner(gait, support);
            let robot = planner.robot();
            let mut state = planner.standing();
            let standing = eval(&planner, &state);
            assert!((standing.q - robot.standing_pose()).amax() < 1e-12);
            assert!(max_abs(&standing.dq) == 0.0 && !standing.walking);
            // A command changes nothing at its own instant: the twist blends in from rest.
            let command = within(
                &planner,
                WalkCommand::new(planner.max_forward_speed(), 0.0, 0.05),
                1.0,
            );
            planner.set_command(&mut state, command).unwrap();
            let started = eval(&planner, &state);
            assert!((started.q - standing.q).amax() < 1e-12);
            assert!(max_abs(&started.dq) < 1e-12 && max_abs(&started.ddq) < 1e-12);
            assert!(state.is_walking());
            walk_and_check(&planner, &mut state, 6.0);
            assert!((state.twist().forward - command.forward).abs() < 1e-12);
            let moved = state.body_pose().position;
            assert!(moved.x > 0.05, "{:?}: walked {moved}", gait.kind());
            planner.set_command(&mut state, WalkCommand::STOP).unwrap();
            walk_and_check(&planner, &mut state, 2.0);
            // Within the ramp and two more cycles every foot is back on its neutral point.
            let mut waited = 0.0;
            while state.is_walking() && waited < 3.0 * planner.params().step_time {
                walk_and_check(&planner, &mut state, 0.2);
                waited += 0.2;
            }
            assert!(
                !state.is_walking(),
                "{:?} {support:?}: still walking",
                gait.kind()
            );
            let end = eval(&planner, &state);
            assert!(
                (end.q - robot.standing_pose()).amax() < 1e-9,
                "{:?}",
                end.q - robot.standing_pose()
            );
            assert!(max_abs(&end.dq) < 1e-12 && max_abs(&end.ddq) < 1e-12);
            // Standing still: time passes, nothing moves.
            let pose = state.body_pose();
            planner.advance(&mut state, 1.0).unwrap();
            assert_eq!(state.body_pose(), pose);
            assert_eq!(eval(&planner, &state).q, end.q);
        }
    }
}

#[test]
fn commands_change_during_a_walk_without_jumps() {
    for support in [SupportMode::Straight, SupportMode::Paper] {
        let planner = planner(Gait::tripod(), support);
        let v = planner.max_forward_speed();
        let schedule = [
            WalkCommand::forward(v),
            WalkCommand::turning_about(Vector2::new(0.0, 0.4), 0.08),
            WalkCommand::new(0.0, -0.6 * v, 0.0),
            WalkCommand::forward(-v),
            WalkCommand::new(0.3 * v, 0.3 * v, -0.1),
        ];
        let mut state = planner.standing();
        for (k, command) in schedule.iter().enumerate() {
            let command = &within(&planner, *command, 1.0);
            // Change at odd instants: during swings, before and after their apex.
            let before = eval(&planner, &state);
            planner.set_command(&mut state, *command).unwrap();
            let after = eval(&planner, &state);
            assert!((after.q - before.q).amax() < 1e-12, "change {k}");
            assert!((after.dq - before.dq).amax() < 1e-12, "change {k}");
            assert!((after.ddq - before.ddq).amax() < 1e-12, "change {k}");
            assert!(max_diff3(&after.feet_world, &before.feet_world) < 1e-12);
            walk_and_check(&planner, &mut state, 1.37 + 0.41 * k as f64);
        }
    }
}

#[test]
fn turning_about_a_point_keeps_that_point_fixed() {
    let planner = planner(Gait::tripod(), SupportMode::Straight);
    let center = Vector2::new(0.1, 0.5);
    let command = WalkCommand::turning_about(center, 0.05);
    planner.check_command(&command).unwrap();
    for k in 0..50 {
        let s = sample_at(&planner, command, 0.2 * k as f64);
        let world = s
            .body_pose
            .body_to_world(&Vector3::new(center.x, center.y, 0.0));
        assert!((world.xy() - center).norm() < 1e-12, "{world}");
        assert!(
            (s.body_pose.rpy().2
                - (0.05 * s.time + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                + std::f64::consts::PI)
                .abs()
                < 1e-12
        );
    }
}

#[test]
fn stepping_the_walk_reproduces_the_steady_closed_form() {
    for gait in [Gait::tripod(), Gait::ripple()] {
        for support in [SupportMode::Paper, SupportMode::Straight] {
            let planner = planner(gait, support);
            for command in commands(&planner).into_iter().step_by(3) {
                let mut state = planner.steady_state(command, 0.3).unwrap();
                let mut worst: f64 = 0.0;
                for k in 1..=600 {
                    planner.advance(&mut state, 0.01).unwrap();
                    let t = 0.3 + 0.01 * k as f64;
                    assert!((state.time() - t).abs() < 1e-9);
                    let stepped = eval(&planner, &state);
                    let exact = sample_at(&planner, command, state.time());
                    worst = worst
                        .max((stepped.q - exact.q).amax())
                        .max((stepped.dq - exact.dq).amax())
                        .max(max_diff3(&stepped.feet_world, &exact.feet_world));
                    assert_eq!(stepped.phases, exact.phases, "t = {t}");
                }
                assert!(
                    worst < 1e-9,
                    "{:?} {support:?} {command:?}: {worst}",
                    gait.kind()
                );
            }
        }
    }
}

#[test]
fn a_schedule_runs_in_one_call() {
    let planner = paper();
    let v = planner.max_forward_speed();
    let mut state = planner.standing();
    let schedule = [(0.0, WalkCommand::forward(v)), (6.0, WalkCommand::STOP)];
    let table = planner.simulate(&mut state, &schedule, 12.0, 0.01).unwrap();
    assert_eq!(table.len(), 1201);
    assert!(!state.is_walking(), "stopped and standing after 12 s");
    assert!(table.min_margin() > 0.0);
    let x = state.body_pose().position.x;
    println!(
        "start, 6 s at 40 mm/s, stop: walked {x:.4} m, smallest margin {:.2} mm",
        table.min_margin() * 1e3
    );
    assert!(x > 0.2 && x < 0.28, "{x}");

    let mut csv = Vec::new();
    planner
        .cycle_table(WalkCommand::forward(v))
        .unwrap()
        .write_csv(&mut csv)
        .unwrap();
    let text = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 42);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header.len(), 6 + 54 + 36 + 6 + 1);
    assert_eq!(
        &header[..7],
        &["t", "phase", "x", "y", "z", "yaw", "q_leg1_coxa"]
    );
    assert!(
        lines[1..]
            .iter()
            .all(|l| l.split(',').count() == header.len())
    );
}

// ---------------------------------------------------------------- envelope and allocation

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn feet_stay_within_the_walking_envelope(
        heading in -3.2f64..3.2, turn in -1.0f64..1.0, scale in 0.2f64..1.0, gait in 0usize..4,
    ) {
        let planner = planner(all_gaits()[gait], SupportMode::Straight);
        let raw = WalkCommand::new(heading.cos(), heading.sin(), turn * 10.0);
        let largest = LegId::ALL.iter().map(|&l| planner.stroke(&raw, l)).fold(0.0, f64::max);
        let k = scale * planner.params().step_length / largest;
        let command = WalkCommand::new(raw.forward * k, raw.sideways * k, raw.yaw_rate * k);
        let radius = planner.envelope_radius();
        for step in 0..400 {
            let s = sample_at(&planner, command, step as f64 * 0.005);
            for i in 0..NUM_LEGS {
                let d = (s.feet_body[i] - planner.neutral_feet()[i]).xy().norm();
                prop_assert!(d <= radius + 1e-12, "leg {}: {d} > {radius}", i + 1);
            }
        }
    }
}

#[test]
fn the_envelope_of_the_papers_walk() {
    let planner = paper();
    // 0.5 L plus the swing's overshoot for a duty factor of 1/2.
    let r = planner.envelope_radius();
    println!(
        "walking envelope radius: {:.2} mm for a 40 mm step",
        r * 1e3
    );
    assert!(r > 0.0235 && r < 0.0242, "{r}");
}

#[test]
fn evaluation_and_stepping_do_not_allocate() {
    let planner = planner(Gait::ripple(), SupportMode::Straight);
    let command = within(&planner, WalkCommand::new(0.02, 0.005, 0.05), 0.9);
    let mut state = planner.standing();
    planner.set_command(&mut state, command).unwrap();
    let mut sample = GaitSample::default();
    let before = allocations();
    for _ in 0..2000 {
        planner.advance(&mut state, 1e-3).unwrap();
        planner.evaluate(&state, &mut sample).unwrap();
        let _ = planner.stability_margin(&sample);
        planner
            .evaluate_steady(command, state.time(), &mut sample)
            .unwrap();
    }
    planner.set_command(&mut state, WalkCommand::STOP).unwrap();
    planner.advance(&mut state, 0.5).unwrap();
    assert_eq!(allocations() - before, 0);
}

#[test]
fn full_reversals_at_any_instant_stay_in_the_workspace() {
    // The harshest changes the paper's parameters allow: full speed to full speed the other
    // way (forward, sideways, yaw), given at twenty instants of the cycle.
    for support in [SupportMode::Straight, SupportMode::Paper] {
        let planner = planner(Gait::tripod(), support);
        let robot = planner.robot();
        let v = planner.max_forward_speed();
        let pairs = [
            (WalkCommand::forward(v), WalkCommand::forward(-v)),
            (
                within(&planner, WalkCommand::new(0.0, v, 0.0), 1.0),
                within(&planner, WalkCommand::new(0.0, -v, 0.0), 1.0),
            ),
            (
                WalkCommand::new(0.0, 0.0, planner.max_yaw_rate()),
                WalkCommand::new(0.0, 0.0, -planner.max_yaw_rate()),
            ),
        ];
        let mut farthest: f64 = 0.0;
        for (from, to) in pairs {
            for k in 0..20 {
                let mut state = planner.steady_state(from, 0.1 * k as f64).unwrap();
                planner.set_command(&mut state, to).unwrap();
                for _ in 0..600 {
                    planner.advance(&mut state, 0.01).unwrap();
                    let s = eval(&planner, &state);
                    in_limits(robot, &s.q).unwrap();
                    for i in 0..NUM_LEGS {
                        let d = (s.feet_body[i] - planner.neutral_feet()[i]).xy().norm();
                        farthest = farthest.max(d);
                    }
                }
            }
        }
        println!(
            "{support:?}: full reversals carry a foot at most {:.1} mm from its neutral point \
             (steady envelope {:.1} mm)",
            farthest * 1e3,
            planner.envelope_radius() * 1e3
        );
    }
}

/// A slope rising `tan(angle)` per metre along world x, as `hexapod_sim::Ground` gives it.
#[derive(Debug)]
struct Slope(f64);

impl hexapod_kin::GroundHeight for Slope {
    fn height(&self, x: f64, _: f64) -> f64 {
        self.0.tan() * x
    }

    fn plane(&self) -> (f64, nalgebra::Vector2<f64>) {
        (0.0, nalgebra::Vector2::new(self.0.tan(), 0.0))
    }
}

/// On a slope every stance foot stands on the ground, every swing foot clears it, the body
/// keeps its height above it (level), and the joints' rates are their angles' derivatives;
/// on level "ground" the plan is the level plan.
#[test]
fn on_a_slope_the_feet_stand_on_the_ground_and_the_body_rides_above_it() {
    let angle = 0.2;
    for support in SupportMode::ALL {
        let level = planner(Gait::tripod(), support);
        let sloped =
            planner(Gait::tripod(), support).with_ground(std::sync::Arc::new(Slope(angle)));
        let command = WalkCommand::forward(level.max_forward_speed());
        sloped.check_joint_rates(&command).unwrap();
        // In `Paper` support a stance foot slides off its foothold along the coxa's arc (up to
        // about 10 mm), at the foothold's height.
        let on_ground = match support {
            SupportMode::Straight => 1e-9,
            SupportMode::Paper => 0.012 * angle.tan(),
        };
        let (mut a, mut b) = (GaitSample::default(), GaitSample::default());
        let h = 1e-6;
        let mut lowest_clearance = f64::INFINITY;
        for k in 0..4000 {
            let t = 4.0 * k as f64 / 4000.0;
            sloped.evaluate_steady(command, t, &mut a).unwrap();
            sloped.evaluate_steady(command, t + h, &mut b).unwrap();
            let body = a.body_pose.position;
            let expected = level.body_height() + angle.tan() * body.x;
            assert!(
                (body.z - expected).abs() < 1e-12,
                "{} against {expected}",
                body.z
            );
            for leg in LegId::ALL {
                let i = leg.index();
                let foot = a.feet_world[i];
                let ground = angle.tan() * foot.x;
                match a.phases[i] {
                    LegPhase::Stance => {
                        assert!(
                            (foot.z - ground).abs() < on_ground,
                            "{support:?} {leg} at {t} s: {}",
                            foot.z - ground
                        )
                    }
                    LegPhase::Swing => lowest_clearance = lowest_clearance.min(foot.z - ground),
                }
            }
            let rate_error = ((b.q - a.q) / h - a.dq).amax();
            assert!(rate_error < 1e-2, "at {t} s: {rate_error}");
            let foot_rate =
                ((b.feet_world[0] - a.feet_world[0]) / h - a.feet_world_velocity[0]).norm();
            assert!(foot_rate < 1e-3, "at {t} s: {foot_rate}");
        }
        // A swing foot leaves and meets the ground, and is above it in between.
        assert!(
            lowest_clearance > -on_ground,
            "{support:?}: {lowest_clearance}"
        );
    }
    let (mut a, mut b) = (GaitSample::default(), GaitSample::default());
    let level = paper();
    let command = WalkCommand::forward(level.max_forward_speed());
    // Level ground planned as a ground is the level plan.
    #[derive(Debug)]
    struct Level;
    impl hexapod_kin::GroundHeight for Level {
        fn height(&self, _: f64, _: f64) -> f64 {
            0.0
        }
    }
    let flat = paper().with_ground(std::sync::Arc::new(Level));
    level.evaluate_steady(command, 0.37, &mut a).unwrap();
    flat.evaluate_steady(command, 0.37, &mut b).unwrap();
    assert_eq!(a, b);
}
