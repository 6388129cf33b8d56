//! Faults on every engine and articulation: a limp servo gives no torque, a stuck joint holds
//! its angle whatever the command, a weak servo stays within its fraction of the stall torque,
//! a lost leg leaves the contact and the load; faults travel with the state and go at a reset.

use hexapod_kin::{JointVector, LegId, LegJoint, Robot, joint_index};
use hexapod_sim::engine::{Fault, FaultKind, JointHealth};
use hexapod_sim::{Articulation, SimConfig, SimState, Simulation};

mod common;
use common::{label, worlds};

/// A simulation of the built-in robot settled for 0.3 s on its feet.
fn settled(config: SimConfig) -> (Robot, Simulation) {
    let robot = Robot::phantomx();
    let mut sim = Simulation::new(&robot, config).unwrap();
    sim.hold(&robot.standing_pose(), 0.3).unwrap();
    (robot, sim)
}

/// Targets that swing every joint by up to 0.4 rad about the standing pose.
fn swinging(robot: &Robot, k: usize) -> JointVector {
    let stand = robot.standing_pose();
    let t = k as f64 * 1e-3;
    JointVector::from_fn(|j, _| stand[j] + 0.4 * (6.0 * t + j as f64).sin())
}

fn fault(leg: LegId, joint: Option<LegJoint>, kind: FaultKind) -> Fault {
    Fault { leg, joint, kind }
}

#[test]
fn a_limp_servo_gives_no_torque_and_its_leg_gives_way() {
    for config in worlds() {
        let (robot, mut sim) = settled(config);
        let j = joint_index(LegId::LeftMiddle, LegJoint::Femur);
        let before = sim.sensors().q[j];
        sim.apply_fault(&fault(
            LegId::LeftMiddle,
            Some(LegJoint::Femur),
            FaultKind::Limp,
        ))
        .unwrap();
        assert_eq!(sim.health().joints[j], JointHealth::Limp);
        for k in 0..300 {
            let s = sim.step(&swinging(&robot, k), None).unwrap();
            assert_eq!(s.torque[j], 0.0, "{}: step {k}", label(&config));
        }
        let moved = (sim.sensors().q[j] - before).abs();
        println!("{}: the limp femur moved {moved:.3} rad", label(&config));
        assert!(moved > 0.05, "{}: {moved}", label(&config));
    }
}

#[test]
fn a_stuck_joint_holds_its_angle_whatever_the_command() {
    for config in worlds() {
        let (robot, mut sim) = settled(config);
        let j = joint_index(LegId::RightFront, LegJoint::Coxa);
        let angle = sim.sensors().q[j];
        sim.apply_fault(&fault(
            LegId::RightFront,
            Some(LegJoint::Coxa),
            FaultKind::Stuck,
        ))
        .unwrap();
        assert_eq!(sim.health().joints[j], JointHealth::Stuck { angle });
        let mut worst: f64 = 0.0;
        let mut free: f64 = 0.0;
        let other = joint_index(LegId::RightFront, LegJoint::Femur);
        let other_start = sim.sensors().q[other];
        for k in 0..500 {
            let s = sim.step(&swinging(&robot, k), None).unwrap();
            worst = worst.max((s.q[j] - angle).abs());
            free = free.max((s.q[other] - other_start).abs());
        }
        println!(
            "{}: the stuck coxa strayed {worst:.2e} rad while the femur moved {free:.2} rad",
            label(&config)
        );
        // Rapier's impulse hips hold it with the servo's own law (stall-torque limited).
        let allowed = if config.articulation == Articulation::LegMultibodies {
            0.05
        } else {
            2e-3
        };
        assert!(worst < allowed, "{}: {worst}", label(&config));
        assert!(
            free > 0.2,
            "{}: the leg's other joints still move",
            label(&config)
        );
    }
}

#[test]
fn a_weak_servo_stays_within_its_fraction_of_the_stall_torque() {
    for config in worlds() {
        let (robot, mut sim) = settled(config);
        let fraction = 0.25;
        sim.apply_fault(&fault(LegId::RightRear, None, FaultKind::Weak { fraction }))
            .unwrap();
        let leg = 3 * LegId::RightRear.index();
        let servos = *sim.servos();
        let mut peak: f64 = 0.0;
        for k in 0..500 {
            let s = sim.step(&swinging(&robot, k), None).unwrap();
            // Rapier's impulse hips take the explicit law, its damping at the rate the step
            // started with: the motor's part is not `torque + D rate` there.
            let first = if config.articulation == Articulation::LegMultibodies {
                leg + 1
            } else {
                leg
            };
            for (j, servo) in servos.iter().enumerate().take(leg + 3).skip(first) {
                // The motor's part, without its back-EMF damping.
                let motor = s.torque[j] + servo.damping * s.dq[j];
                peak = peak.max(motor.abs() / servo.stall_torque);
                assert!(
                    motor.abs() <= fraction * servo.stall_torque * (1.0 + 1e-9),
                    "{}: joint {j} motor torque {motor}",
                    label(&config)
                );
            }
        }
        println!(
            "{}: the weak leg's motors reached {peak:.3} of stall",
            label(&config)
        );
        assert!(peak > 0.9 * fraction, "{}: {peak}", label(&config));
    }
}

#[test]
fn a_lost_leg_leaves_the_contact_and_the_load() {
    for config in worlds() {
        let (robot, mut sim) = settled(config);
        let leg = LegId::LeftFront;
        let leg_mass: f64 = robot.leg(leg).links.iter().map(|l| l.inertial.mass).sum();
        sim.apply_fault(&fault(leg, None, FaultKind::Lost)).unwrap();
        assert!(sim.health().lost[leg.index()]);
        let mut load = 0.0;
        let steps = 1500;
        for k in 0..steps {
            let s = *sim.hold(&robot.standing_pose(), 1e-3).unwrap();
            assert!(
                !s.feet[leg.index()].in_contact,
                "{}: step {k}",
                label(&config)
            );
            if k >= steps - 500 {
                load += s.total_normal_force() / 500.0;
            }
        }
        let expected = (robot.total_mass() - leg_mass) * sim.config().gravity;
        println!(
            "{}: the five feet carry {load:.3} N of the {expected:.3} N left ({:.3} N with the leg)",
            label(&config),
            robot.total_mass() * sim.config().gravity
        );
        assert!(
            (load - expected).abs() < 0.01 * expected,
            "{}: {load} against {expected}",
            label(&config)
        );
    }
}

#[test]
fn faults_travel_with_the_state_and_go_at_a_reset() {
    for config in worlds() {
        let (robot, mut sim) = settled(config);
        sim.apply_fault(&fault(LegId::LeftRear, None, FaultKind::Lost))
            .unwrap();
        sim.apply_fault(&fault(
            LegId::RightMiddle,
            Some(LegJoint::Tibia),
            FaultKind::Limp,
        ))
        .unwrap();
        let state = sim.state();
        let bytes = state.to_bytes();
        let mut a = Vec::new();
        for k in 0..200 {
            a.push(*sim.step(&swinging(&robot, k), None).unwrap());
        }
        // Restored warm, in this simulation and in a new one from bytes.
        let mut fresh = Simulation::new(&robot, config).unwrap();
        fresh
            .set_state(&SimState::from_bytes(&bytes).unwrap())
            .unwrap();
        sim.set_state(&state).unwrap();
        for (k, expected) in a.iter().enumerate() {
            let target = swinging(&robot, k);
            assert_eq!(
                sim.step(&target, None).unwrap(),
                expected,
                "{}",
                label(&config)
            );
            assert_eq!(
                fresh.step(&target, None).unwrap(),
                expected,
                "{}",
                label(&config)
            );
        }
        assert_eq!(fresh.health(), &state.health);
        sim.reset();
        assert!(sim.health().is_intact());
        let s = *sim.hold(&robot.standing_pose(), 0.3).unwrap();
        assert!(
            s.feet[LegId::LeftRear.index()].in_contact,
            "{}",
            label(&config)
        );
    }
}

#[test]
fn bad_faults_are_refused_and_change_nothing() {
    let (_, mut sim) = settled(SimConfig::default());
    for bad in [
        fault(LegId::LeftFront, None, FaultKind::Weak { fraction: 0.0 }),
        fault(
            LegId::LeftFront,
            None,
            FaultKind::Weak { fraction: f64::NAN },
        ),
        fault(LegId::LeftFront, Some(LegJoint::Coxa), FaultKind::Lost),
    ] {
        let error = sim.apply_fault(&bad).unwrap_err().to_string();
        assert!(
            error.contains("allowed") || error.contains("all"),
            "{error}"
        );
        assert!(sim.health().is_intact());
    }
}

/// A walk without faults is never taken for one by the tracking detection, on either engine.
#[test]
fn the_tracking_detection_takes_no_healthy_walk_for_a_fault() {
    use hexapod_sim::control::Detection;
    use hexapod_sim::walk::{WalkConfig, rollout};
    let robot = Robot::phantomx();
    for engine in [hexapod_sim::Engine::Native, hexapod_sim::Engine::Rapier] {
        let mut config = WalkConfig::paper();
        config.sim.engine = engine;
        config.recovery.detection = Detection::Tracking;
        let series = rollout(&robot, &config, |_| std::ops::ControlFlow::Continue(())).unwrap();
        let worst = series
            .samples
            .iter()
            .map(|s| (s.target - s.sensors.q).amax())
            .fold(0.0, f64::max);
        println!(
            "{}: largest tracking error {worst:.3} rad (threshold {} rad)",
            engine.name(),
            config.recovery.tracking_error
        );
        assert!(series.events.is_empty(), "{:?}", series.events);
        assert!(worst < 0.75 * config.recovery.tracking_error);
    }
}

/// The test: with the middle leg's femur limp from 2 s and re-planning, however the
/// fault becomes known, the body stays above 0.10 m and the robot walks on forward on five
/// legs.
#[test]
fn a_limp_middle_leg_with_replanning_keeps_the_body_up_and_walks_forward() {
    use hexapod_sim::control::{Detection, WalkEventKind};
    use hexapod_sim::walk::{WalkConfig, rollout};
    let robot = Robot::phantomx();
    for detection in Detection::ALL {
        let mut config = WalkConfig::paper();
        config.sim.engine = hexapod_sim::Engine::Native;
        config.faults = vec![hexapod_sim::walk::ScheduledFault::parse("2,2,femur,limp").unwrap()];
        config.recovery.detection = detection;
        let series = rollout(&robot, &config, |_| std::ops::ControlFlow::Continue(())).unwrap();
        for event in &series.events {
            println!("{}: {event}", detection.name());
        }
        let detected = series
            .events
            .iter()
            .find(|e| matches!(e.kind, WalkEventKind::Detected { .. }))
            .expect("the fault is detected");
        // The tracking error shows once the leg swings: within one gait cycle.
        assert!(
            detected.time >= 2.0 && detected.time < 2.0 + config.gait.step_time,
            "{}",
            detected.time
        );
        let replanned = series
            .events
            .iter()
            .find_map(|e| match e.kind {
                WalkEventKind::Replanned { working, .. } => Some(working),
                _ => None,
            })
            .expect("the gait is re-planned");
        assert_eq!(replanned, [true, false, true, true, true, true]);
        let after = &series.samples[2000..];
        let lowest = after
            .iter()
            .map(|s| s.sensors.base_position.z)
            .fold(f64::INFINITY, f64::min);
        let end = after.last().unwrap().sensors.base_position.x;
        let at_fault = after[0].sensors.base_position.x;
        let late = series.samples[6000].sensors.base_position.x;
        println!(
            "{}: body down to {lowest:.4} m; forward {:.3} m after the fault, {:.3} m in the last 4 s",
            detection.name(),
            end - at_fault,
            end - late
        );
        assert!(lowest > 0.10, "{lowest}");
        assert!(end - late > 0.05, "{}", end - late);
    }
}

/// Once a leg is lost, the walk's distributor predicts the weight of the robot that is left:
/// its forces sum to it exactly (the leg's 0.216 kg is 8 % of the robot).
#[test]
fn after_a_lost_leg_the_distributor_carries_the_robot_that_is_left() {
    use hexapod_sim::walk::{WalkConfig, rollout};
    let robot = Robot::phantomx();
    let mut config = WalkConfig::paper();
    config.sim.engine = hexapod_sim::Engine::Native;
    config.duration = 4.0;
    config.faults = vec![hexapod_sim::walk::ScheduledFault::parse("1,1,all,lost").unwrap()];
    let series = rollout(&robot, &config, |_| std::ops::ControlFlow::Continue(())).unwrap();
    let leg: f64 = robot
        .leg(LegId::LeftFront)
        .links
        .iter()
        .map(|l| l.inertial.mass)
        .sum();
    let left = (robot.total_mass() - (1.0 - hexapod_sim::engine::health::LOST_MASS_FRACTION) * leg)
        * config.sim.gravity;
    let mut checked = 0;
    for s in series.samples.iter().filter(|s| s.sensors.time > 1.01) {
        if let Some(forces) = &s.predicted_forces {
            let sum: f64 = forces.iter().map(|f| f.z).sum();
            assert!((sum - left).abs() < 1e-6 * left, "{sum} against {left}");
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
}

/// The walk's own controller, told of the robot that is left after a lost leg, plans its
/// feed-forward for it: the same command as a controller built on that robot, not the
/// intact one's.
#[test]
fn the_walks_feedforward_takes_the_robot_that_is_left() {
    use hexapod_kin::{GaitPlanner, GaitSample};
    use hexapod_sim::control::{ControlInput, Controller};
    use hexapod_sim::walk::WalkConfig;
    let robot = Robot::phantomx();
    let mut config = WalkConfig::paper();
    config.sim.engine = hexapod_sim::Engine::Native;
    let mut sim = Simulation::new(&robot, config.sim).unwrap();
    sim.hold(&robot.standing_pose(), 0.3).unwrap();
    sim.apply_fault(&fault(LegId::LeftFront, None, FaultKind::Lost))
        .unwrap();
    sim.hold(&robot.standing_pose(), 0.05).unwrap();
    let loaded = sim.loaded_robot().clone();
    assert!(loaded.total_mass() < robot.total_mass() - 0.2);
    let planner = GaitPlanner::new(&robot, config.gait).unwrap();
    let mut plan = GaitSample::default();
    planner.evaluate(&planner.standing(), &mut plan).unwrap();
    let command = |built_on: &Robot, told: &Robot| {
        let input = ControlInput {
            sensors: sim.sensors(),
            time: 0.0,
            gait: &plan,
            predicted_forces: None,
            working: [false, true, true, true, true, true],
            robot: told,
        };
        config
            .gait_controller(built_on)
            .unwrap()
            .control(&input)
            .unwrap()
    };
    let told = command(&robot, &loaded);
    assert_eq!(told, command(&loaded, &loaded));
    assert_ne!(told, command(&robot, &robot));
}
