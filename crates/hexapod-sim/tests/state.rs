//! The simulation's state (taken, restored, started anywhere), the base velocity it senses,
//! and external wrenches, on every engine and articulation.

use hexapod_dyn::{DynData, DynModel, Tangent, centroidal};
use hexapod_kin::{JointVector, LegId, Robot};
use hexapod_sim::{
    Articulation, Engine, RobotBody, SimConfig, SimError, SimState, Simulation, Wrench, WrenchFrame,
};
use nalgebra::{UnitQuaternion, Vector3};

mod common;
use common::{label, worlds};

/// Joint targets swinging around the standing pose at step `k`, so that feet lift, land and
/// slide.
fn swinging(robot: &Robot, k: usize) -> JointVector {
    let stand = robot.standing_pose();
    let t = k as f64 * 1e-3;
    JointVector::from_fn(|j, _| stand[j] + 0.25 * (9.0 * t + j as f64).sin())
}

#[test]
fn a_state_taken_and_restored_continues_bit_identically() {
    let robot = Robot::phantomx();
    for config in worlds() {
        let mut sim = Simulation::new(&robot, config).unwrap();
        for k in 0..300 {
            sim.step(&swinging(&robot, k), None).unwrap();
        }
        sim.apply_wrench(Wrench::on_base(Vector3::new(0.0, 3.0, 0.0)), 0.05)
            .unwrap();
        let state = sim.state();
        let run = |sim: &mut Simulation| {
            (300..500)
                .map(|k| *sim.step(&swinging(&robot, k), None).unwrap())
                .collect::<Vec<_>>()
        };
        let first = run(&mut sim);
        sim.set_state(&state).unwrap();
        assert_eq!(*sim.sensors(), state.sensors);
        assert_eq!(sim.time(), state.time);
        let again = run(&mut sim);
        assert_eq!(first, again, "{}", label(&config));
        // Into another simulation of the same robot and settings: a copy.
        let mut copy = Simulation::new(&robot, config).unwrap();
        copy.set_state(&state).unwrap();
        assert_eq!(run(&mut copy), first, "{}", label(&config));
    }
}

#[test]
fn a_serialized_state_resumes_bit_identically_in_a_simulation_of_its_own() {
    let robot = Robot::phantomx();
    let heavier = robot.with_payload(0.2, &Vector3::zeros()).unwrap();
    for config in worlds() {
        let mut sim = Simulation::new(&robot, config).unwrap();
        for k in 0..300 {
            sim.step(&swinging(&robot, k), None).unwrap();
        }
        sim.apply_wrench(Wrench::on_base(Vector3::new(0.0, 3.0, 0.0)), 0.05)
            .unwrap();
        let state = sim.state();
        let bytes = SimState::from_bytes(&state.to_bytes()).unwrap();
        let json: SimState = serde_json::from_str(&serde_json::to_string(&state).unwrap()).unwrap();
        let run = |sim: &mut Simulation| {
            (300..500)
                .map(|k| *sim.step(&swinging(&robot, k), None).unwrap())
                .collect::<Vec<_>>()
        };
        let first = run(&mut sim);
        // The engine's whole world travels with the state (Rapier's contacts, islands and
        // broad phase; the native engine's last velocity change), in bytes or in JSON.
        for back in [bytes, json] {
            assert_eq!(back, state);
            let mut copy = Simulation::new(&robot, config).unwrap();
            copy.set_state(&back).unwrap();
            assert_eq!(run(&mut copy), first, "{}", label(&config));
        }
        let bytes = state.to_bytes();
        for broken in [&bytes[..bytes.len() / 2], b"not a state".as_slice(), &[]] {
            assert!(matches!(
                SimState::from_bytes(broken),
                Err(SimError::StateBytes(_))
            ));
        }
        let back = SimState::from_bytes(&bytes).unwrap();
        // A simulation of another robot takes it cold, from its configuration.
        let mut other = Simulation::new(&heavier, config).unwrap();
        other.set_state(&back).unwrap();
        let (q, v) = other.sensors().dyn_state();
        assert!((q - state.q).norm() < 1e-12, "{}", (q - state.q).norm());
        assert!((v - state.v).norm() < 1e-9, "{}", (v - state.v).norm());
        assert_eq!(other.time(), state.time);
    }
}

#[test]
fn reset_to_starts_anywhere_and_refuses_what_cannot_be_simulated() {
    let robot = Robot::phantomx();
    for config in worlds() {
        let mut sim = Simulation::new(&robot, config).unwrap();
        let (mut q, mut v) = sim.sensors().dyn_state();
        q[2] = 0.3;
        let tilt = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.5);
        q.fixed_rows_mut::<4>(3)
            .copy_from(&tilt.quaternion().coords);
        v[0] = 0.5;
        v[5] = 1.0;
        v[8] = -2.0;
        sim.reset_to(&q, &v).unwrap();
        let s = *sim.sensors();
        assert_eq!(s.time, 0.0);
        assert!((s.base_position.z - 0.3).abs() < 1e-12);
        assert!(s.base_orientation.angle_to(&tilt) < 1e-9);
        let (q2, v2) = s.dyn_state();
        assert!(
            (q2 - q).norm() < 1e-9,
            "{}: {}",
            label(&config),
            (q2 - q).norm()
        );
        assert!(
            (v2 - v).norm() < 1e-9,
            "{}: {}",
            label(&config),
            (v2 - v).norm()
        );
        assert!(s.contacts().iter().all(|c| !c));
        // It falls, lands and stands again on its feet.
        sim.hold(&robot.standing_pose(), 1.5).unwrap();
        assert!(sim.sensors().contacts().iter().filter(|c| **c).count() >= 3);

        let mut bad = q;
        bad[3] = 2.0;
        let error = sim.reset_to(&bad, &v).unwrap_err();
        assert!(
            matches!(error, SimError::BadState { what: "q", .. }),
            "{error}"
        );
        let mut bad = v;
        bad[7] = f64::NAN;
        let error = sim.reset_to(&q, &bad).unwrap_err();
        assert!(
            matches!(
                error,
                SimError::BadState {
                    what: "v",
                    index: 7,
                    ..
                }
            ),
            "{error}"
        );
        assert!(error.to_string().contains("v[7] = NaN"), "{error}");
    }
}

/// The regression of the base velocity one step old on Rapier's multibody: after each step,
/// the sensed base velocity is the one that moved the base over that step.
#[test]
fn the_sensed_base_velocity_is_that_of_the_step_just_taken() {
    let robot = Robot::phantomx();
    for config in worlds() {
        let mut sim = Simulation::new(&robot, config).unwrap();
        let dt = config.time_step;
        let (mut off_now, mut off_before, mut spin_now) = (0.0, 0.0, 0.0);
        let mut previous = *sim.sensors();
        let mut previous_difference = Vector3::zeros();
        for k in 0..600 {
            let s = *sim.step(&swinging(&robot, k), None).unwrap();
            let difference = (s.base_position - previous.base_position) / dt;
            let turn =
                (s.base_orientation * previous.base_orientation.inverse()).scaled_axis() / dt;
            if k > 100 {
                off_now += (s.base_linear_velocity - difference).norm_squared();
                off_before += (s.base_linear_velocity - previous_difference).norm_squared();
                spin_now += (s.base_angular_velocity - turn).norm_squared();
            }
            previous = s;
            previous_difference = difference;
        }
        let (now, before, spin) = (off_now.sqrt(), off_before.sqrt(), spin_now.sqrt());
        println!(
            "{}: off the step's {now:.2e}, off the last step's {before:.2e}, spin {spin:.2e}",
            label(&config)
        );
        assert!(
            now < 0.2 * before,
            "{}: {now} against {before}",
            label(&config)
        );
        assert!(
            spin < 1e-6 * 500.0f64.sqrt() + 0.2 * before,
            "{}: {spin}",
            label(&config)
        );
    }
}

/// The linear momentum (kg.m/s, world) of the sensed state.
fn momentum(model: &DynModel, data: &mut DynData, sim: &Simulation) -> Vector3<f64> {
    let (q, v) = sim.sensors().dyn_state();
    centroidal(model, data, &q, &v, &Tangent::zeros())
        .unwrap()
        .linear_momentum
}

#[test]
fn a_push_in_flight_changes_the_momentum_by_its_impulse() {
    let robot = Robot::phantomx();
    let model = DynModel::new(&robot).with_gravity(Vector3::new(0.0, 0.0, -9.81));
    let mut data = DynData::new(&model);
    let tibia = RobotBody::Link {
        leg: LegId::RightMiddle,
        link: 2,
    };
    let pushes = [
        Wrench::on_base(Vector3::new(0.0, 20.0, 0.0)),
        Wrench {
            body: tibia,
            force: Vector3::new(4.0, -3.0, 6.0),
            torque: Vector3::new(0.0, 0.1, 0.0),
            point: Vector3::new(0.05, 0.0, 0.0),
            frame: WrenchFrame::Body,
        },
    ];
    for config in worlds() {
        for push in pushes {
            let mut sim = Simulation::new(&robot, config).unwrap();
            let (mut q, v) = sim.sensors().dyn_state();
            q[2] = 2.0;
            sim.reset_to(&q, &v).unwrap();
            let before = momentum(&model, &mut data, &sim);
            sim.apply_wrench(push, 0.1).unwrap();
            let mut impulse = Vector3::zeros();
            for _ in 0..100 {
                impulse += sim.external_force() * config.time_step;
                sim.step(&robot.standing_pose(), None).unwrap();
            }
            assert!(sim.wrenches().is_empty());
            let gravity = Vector3::new(0.0, 0.0, -9.81 * robot.total_mass() * 0.1);
            let change = momentum(&model, &mut data, &sim) - before - gravity;
            let error = (change - impulse).norm() / impulse.norm();
            println!(
                "{} {}: impulse {impulse:?}, momentum change {change:?}, {:.3} %",
                label(&config),
                push.body.name(),
                100.0 * error
            );
            assert!(
                error < 0.02,
                "{}: {change:?} against {impulse:?}",
                label(&config)
            );
            if push.frame == WrenchFrame::World {
                assert!((impulse - push.force * 0.1).norm() < 1e-12);
            }
        }
    }
}

#[test]
fn bad_wrenches_are_refused() {
    let robot = Robot::phantomx();
    let mut sim = Simulation::new(&robot, SimConfig::default()).unwrap();
    let error = sim
        .apply_wrench(Wrench::on_base(Vector3::new(f64::NAN, 0.0, 0.0)), 0.1)
        .unwrap_err();
    assert!(error.to_string().contains("force"), "{error}");
    let error = sim
        .apply_wrench(Wrench::on_base(Vector3::x()), -1.0)
        .unwrap_err();
    assert!(matches!(error, SimError::BadDuration { .. }), "{error}");
    assert_eq!(
        RobotBody::from_name("leg4_femur"),
        Some(RobotBody::Link {
            leg: LegId::ALL[3],
            link: 1
        })
    );
    assert_eq!(RobotBody::from_name("leg7_femur"), None);
}

/// An open-loop sequence run at once equals the same commands stepped one by one.
#[test]
fn a_sequence_equals_stepping_its_commands() {
    use hexapod_sim::engine::{Sequence, run_sequence};
    let robot = Robot::phantomx();
    for config in worlds() {
        let mut sim = Simulation::new(&robot, config).unwrap();
        sim.hold(&robot.standing_pose(), 0.1).unwrap();
        let start = sim.state();
        let targets: Vec<JointVector> = (0..150).map(|k| swinging(&robot, k)).collect();
        let feedforward: Vec<JointVector> = (0..150)
            .map(|k| JointVector::from_element(0.05 * (k as f64 * 0.1).sin()))
            .collect();
        let mut out = Vec::new();
        let sequence = Sequence::Targets {
            targets: &targets,
            feedforward: Some(&feedforward),
        };
        run_sequence(&mut sim, Some(&start), &sequence, &mut out).unwrap();
        sim.set_state(&start).unwrap();
        let by_hand: Vec<_> = targets
            .iter()
            .zip(&feedforward)
            .map(|(t, f)| *sim.step(t, Some(f)).unwrap())
            .collect();
        assert_eq!(out, by_hand, "{}", label(&config));
        let torques = vec![JointVector::from_element(0.1); 50];
        run_sequence(
            &mut sim,
            Some(&start),
            &Sequence::Torques(&torques),
            &mut out,
        )
        .unwrap();
        assert_eq!(out.len(), 50);
        let mut bad = targets.clone();
        bad[20][0] = 10.0;
        let error = run_sequence(
            &mut sim,
            Some(&start),
            &Sequence::Targets {
                targets: &bad,
                feedforward: None,
            },
            &mut out,
        )
        .unwrap_err();
        assert!(
            matches!(error, SimError::BadJointInput { joint: 0, .. }),
            "{error}"
        );
        assert_eq!(out.len(), 20);
    }
}

/// Every enumerated setting has one name table: each name gives back its choice, and the
/// configuration's errors list the table.
#[test]
fn every_choice_has_one_name_table() {
    use hexapod_dyn::FrictionModel;
    use hexapod_kin::{GaitKind, SupportMode};
    use hexapod_sim::control::FeedforwardFeet;
    macro_rules! round_trip {
        ($($kind:ty),*) => {$(
            for choice in <$kind>::ALL {
                assert_eq!(<$kind>::from_name(choice.name()), Some(choice));
                // Serialized by the same name.
                let json = serde_json::to_value(choice).unwrap();
                assert_eq!(json, choice.name());
                assert_eq!(serde_json::from_value::<$kind>(json).unwrap(), choice);
            }
            assert_eq!(<$kind>::from_name("nonsense"), None);
        )*};
    }
    round_trip!(
        GaitKind,
        SupportMode,
        FrictionModel,
        Engine,
        Articulation,
        FeedforwardFeet,
        WrenchFrame
    );
    for body in RobotBody::all() {
        assert_eq!(RobotBody::from_name(&body.name()), Some(body));
    }
    assert_eq!(RobotBody::all().count(), 19);
    for kind in GaitKind::ALL {
        assert_eq!(
            hexapod_kin::Gait::of_kind(kind).map(|g| g.kind()),
            Some(kind)
        );
    }
    let mut run = hexapod_sim::app::run::RunConfig::default();
    run.gait.gait = "gallop".into();
    let error = run.walk_config().unwrap_err().to_string();
    assert!(error.contains("tripod, ripple, wave, tetrapod"), "{error}");
    run.gait.gait = "wave".into();
    run.sim.terrain = "ice".into();
    let error = run.walk_config().unwrap_err().to_string();
    assert!(error.contains("flat, slope, rough"), "{error}");
}

/// The world's settings serialize with the names of the name tables (the terrain tagged by
/// its kind), and back.
#[test]
fn settings_serialize_with_their_names() {
    let config = SimConfig {
        terrain: hexapod_sim::Terrain::Rough {
            amplitude: 0.01,
            cell: 0.05,
            size: 4.0,
            seed: 7,
        },
        articulation: Articulation::LegMultibodies,
        engine: Engine::Native,
        ..SimConfig::default()
    };
    let json = serde_json::to_value(config).unwrap();
    assert_eq!(json["terrain"]["kind"], "rough");
    assert_eq!(json["articulation"], Articulation::LegMultibodies.name());
    assert_eq!(json["engine"], Engine::Native.name());
    let back: SimConfig = serde_json::from_value(json).unwrap();
    assert_eq!(back, config);
    let slope: hexapod_sim::Terrain =
        serde_json::from_str(r#"{"kind": "slope", "angle": 0.1}"#).unwrap();
    assert_eq!(slope.kind(), "slope");
    assert!(serde_json::from_str::<hexapod_sim::Terrain>(r#"{"kind": "ice"}"#).is_err());
    let partial: SimConfig = serde_json::from_str(r#"{"friction": 0.5}"#).unwrap();
    assert_eq!(partial.friction, 0.5);
    assert_eq!(partial.time_step, SimConfig::default().time_step);
}

/// A walk's whole configuration serializes (JSON here) and reads back the same; a missing
/// field is the paper's; gaits read from a kind or a custom pattern's numbers, checked.
#[test]
fn walk_configs_serialize_and_read_back_checked() {
    use hexapod_kin::{Gait, GaitKind, WalkCommand};
    use hexapod_sim::walk::{Push, WalkConfig};
    let mut config = WalkConfig::paper();
    config.gait.gait = Gait::new(0.75, [0.0, 0.25, 0.5, 0.75, 0.5, 0.25]).unwrap();
    config.command = Some(WalkCommand::new(0.01, 0.005, 0.1));
    config.pushes = vec![Push::on_base(1.0, 0.1, Vector3::new(0.0, 20.0, 0.0))];
    config.sim.engine = Engine::Native;
    let json = serde_json::to_string(&config).unwrap();
    let back: WalkConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, config);
    for kind in GaitKind::ALL {
        let paper = WalkConfig {
            gait: hexapod_kin::GaitParams {
                gait: Gait::of_kind(kind).unwrap(),
                ..hexapod_kin::GaitParams::paper()
            },
            ..WalkConfig::paper()
        };
        let text = serde_json::to_string(&paper).unwrap();
        assert_eq!(serde_json::from_str::<WalkConfig>(&text).unwrap(), paper);
    }
    let partial: WalkConfig =
        serde_json::from_str(r#"{"duration": 2.0, "gait": {"gait": {"kind": "wave"}}}"#).unwrap();
    assert_eq!(partial.duration, 2.0);
    assert_eq!(partial.gait.gait, Gait::wave());
    assert_eq!(partial.gait.step_time, WalkConfig::paper().gait.step_time);
    let refused = |text: &str| {
        serde_json::from_str::<WalkConfig>(text)
            .unwrap_err()
            .to_string()
    };
    // Fewer than three legs in stance.
    let thin =
        refused(r#"{"gait": {"gait": {"duty_factor": 0.3, "phase_offsets": [0,0,0,0,0,0]}}}"#);
    assert!(thin.contains("legs in stance"), "{thin}");
    let mixed = refused(r#"{"gait": {"gait": {"kind": "tripod", "duty_factor": 0.9}}}"#);
    assert!(mixed.contains("its own duty_factor"), "{mixed}");
    assert!(refused(r#"{"gait": {"gait": {}}}"#).contains("tripod, ripple, wave, tetrapod"));
    assert!(refused(r#"{"durtion": 2.0}"#).contains("unknown field"));
}

/// A state carries its engine's warm start only into a simulation of the same robot and
/// settings: into another robot it starts cold, at its configuration, with that robot.
#[test]
fn a_state_restores_warm_only_into_its_own_world() {
    let robot = Robot::phantomx();
    let heavy = robot
        .with_payload(0.5, &Vector3::new(0.02, 0.0, 0.0))
        .unwrap();
    for config in worlds() {
        let mut sim = Simulation::new(&robot, config).unwrap();
        sim.hold(&robot.standing_pose(), 0.2).unwrap();
        let state = sim.state();
        let mut other = Simulation::new(&heavy, config).unwrap();
        other.set_state(&state).unwrap();
        assert_eq!(other.robot(), &heavy);
        let warm = *sim.hold(&robot.standing_pose(), 0.3).unwrap();
        let cold = *other.hold(&robot.standing_pose(), 0.3).unwrap();
        // The heavier robot's centre of mass, not the snapshot's.
        let expected = heavy.total_mass() * 9.81;
        let weight = cold.total_normal_force();
        assert!(
            (weight - expected).abs() < 0.05 * expected,
            "{}: {weight}",
            label(&config)
        );
        assert!((warm.com - cold.com).norm() > 1e-3, "{}", label(&config));
    }
}
