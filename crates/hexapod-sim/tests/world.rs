//! The Rapier world against the kinematics and statics it is built from, its terrains and its
//! errors.

use std::ops::ControlFlow;

use hexapod_kin::{JointVector, LegId, NUM_JOINTS, Robot};
use hexapod_sim::control::FeedforwardFeet;
use hexapod_sim::walk::{WalkConfig, rollout};
use hexapod_sim::{Articulation, Engine, Sensors, SimConfig, SimError, Simulation, Terrain};
use nalgebra::{Isometry3, Vector3};

/// Link poses of the multibody equal the kinematics at the simulated joint angles: zero
/// joint drift, whatever the motion.
#[test]
fn links_follow_the_kinematics_exactly() {
    let robot = Robot::phantomx();
    let mut sim = Simulation::new(&robot, SimConfig::default()).unwrap();
    let stand = robot.standing_pose();
    let mut worst: f64 = 0.0;
    for k in 0..400 {
        // Swing the joints around the standing pose.
        let t = k as f64 * 1e-3;
        let targets = JointVector::from_fn(|j, _| stand[j] + 0.3 * (7.0 * t + j as f64).sin());
        let s = *sim.step(&targets, None).unwrap();
        let base = Isometry3::from_parts(s.base_position.into(), s.base_orientation);
        for leg in LegId::ALL {
            let q = s.q.fixed_rows::<3>(3 * leg.index()).into_owned();
            let frames = robot.leg(leg).link_frames(&q);
            for (k, frame) in frames.iter().take(3).enumerate() {
                let error = (sim.link_pose(leg, k).translation.vector
                    - (base * frame).translation.vector)
                    .norm();
                worst = worst.max(error);
            }
        }
    }
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn reset_gives_back_the_world_as_built() {
    let robot = Robot::phantomx();
    for engine in Engine::ALL {
        let mut sim = Simulation::new(&robot, on(engine, SimConfig::default())).unwrap();
        let built = *sim.sensors();
        let first = *sim.hold(&robot.standing_pose(), 0.2).unwrap();
        sim.reset();
        assert_eq!(sim.steps(), 0);
        assert_eq!(*sim.sensors(), built);
        assert_eq!(*sim.hold(&robot.standing_pose(), 0.2).unwrap(), first);
    }
}

/// `config` on `engine`.
fn on(engine: Engine, config: SimConfig) -> SimConfig {
    SimConfig { engine, ..config }
}

#[test]
fn on_a_slope_friction_holds_the_robot_uphill() {
    for engine in Engine::ALL {
        slope_holds_the_robot(engine);
    }
}

fn slope_holds_the_robot(engine: Engine) {
    let robot = Robot::phantomx();
    let angle: f64 = 0.15;
    let config = on(
        engine,
        SimConfig {
            terrain: Terrain::Slope { angle },
            ..SimConfig::default()
        },
    );
    let mut sim = Simulation::new(&robot, config).unwrap();
    let s = *sim.hold(&robot.standing_pose(), 1.5).unwrap();
    let weight = robot.total_mass() * config.gravity;
    let total: Vector3<f64> = s.feet.iter().map(|f| f.force()).sum();
    // The ground holds the weight: straight up in all, normal and friction parts split by
    // the slope.
    assert!(
        (total - Vector3::new(0.0, 0.0, weight)).norm() < 0.01 * weight,
        "{total}"
    );
    let normal: Vector3<f64> = s.feet.iter().map(|f| f.normal_force).sum();
    let friction: Vector3<f64> = s.feet.iter().map(|f| f.friction_force).sum();
    assert!((normal.norm() - weight * angle.cos()).abs() < 0.01 * weight);
    assert!((friction.norm() - weight * angle.sin()).abs() < 0.01 * weight);
    // Uphill is +x.
    assert!(friction.x > 0.0, "{friction}");
}

#[test]
fn rough_terrain_is_walkable_and_set_by_its_seed() {
    let robot = Robot::phantomx();
    let walk = |seed| {
        let config = WalkConfig {
            duration: 2.0,
            sim: SimConfig {
                terrain: Terrain::Rough {
                    amplitude: 0.005,
                    cell: 0.05,
                    size: 2.0,
                    seed,
                },
                ..SimConfig::default()
            },
            ..WalkConfig::paper()
        };
        rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap()
    };
    let (a, b, c) = (walk(1), walk(1), walk(2));
    assert_eq!(a.samples, b.samples);
    assert_ne!(a.samples, c.samples);
    let s = a.summary();
    assert!(s.distance > 0.5 * s.planned_distance, "{s:?}");
}

#[test]
fn a_divergence_is_reported_with_its_step_and_time() {
    // Frictionless steep slope, strong gravity: the robot slides away ever faster.
    let robot = Robot::phantomx();
    for engine in Engine::ALL {
        let config = on(
            engine,
            SimConfig {
                terrain: Terrain::Slope { angle: 0.5 },
                friction: 0.0,
                gravity: 100.0,
                ..SimConfig::default()
            },
        );
        let mut sim = Simulation::new(&robot, config).unwrap();
        let error = sim.hold(&robot.standing_pose(), 5.0).unwrap_err();
        let SimError::Diverged { step, time, reason } = &error else {
            panic!("{error}");
        };
        assert!(*step > 0 && *time > 0.0, "{error}");
        assert!(reason.contains("m/s"), "{error}");
        assert!(error.to_string().starts_with("simulation diverged at step"));
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    let robot = Robot::phantomx();
    let bad = SimConfig {
        time_step: -1.0,
        ..SimConfig::default()
    };
    assert!(matches!(
        Simulation::new(&robot, bad),
        Err(SimError::OutOfRange {
            name: "time_step",
            ..
        })
    ));
    for engine in Engine::ALL {
        let mut sim = Simulation::new(&robot, on(engine, SimConfig::default())).unwrap();
        let mut targets = robot.standing_pose();
        targets[4] = f64::NAN;
        let error = sim.step(&targets, None).unwrap_err();
        assert!(
            matches!(error, SimError::BadJointInput { joint: 4, .. }),
            "{error}"
        );
        targets[4] = 10.0;
        assert!(sim.step(&targets, None).is_err());
        let ff = JointVector::from_element(f64::INFINITY);
        assert!(sim.step(&robot.standing_pose(), Some(&ff)).is_err());
        assert!(sim.hold(&robot.standing_pose(), f64::NAN).is_err());
        assert_eq!(sim.steps(), 0, "nothing was stepped");
    }
    let walk = WalkConfig {
        duration: -1.0,
        ..WalkConfig::paper()
    };
    let error = rollout(&robot, &walk, |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(
        error.to_string(),
        "duration = -1 s is not allowed: the allowed range is [0.001, 2000] s"
    );
}

#[test]
fn an_observer_can_stop_a_walk() {
    let robot = Robot::phantomx();
    let series = rollout(&robot, &WalkConfig::paper(), |p| {
        if p.step == 100 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert!(series.interrupted);
    assert_eq!(series.samples.len(), 100);
}

/// The faster layout (each leg a multibody on an impulse hip) keeps its hips together within
/// 0.1 mm through a walk, and its torques stay within 5 % of the rigid robot's Newton-Euler
/// torques.
#[test]
fn leg_multibodies_hold_their_hips_within_a_tenth_of_a_millimetre() {
    let robot = Robot::phantomx();
    let config = WalkConfig {
        duration: 3.0,
        sim: SimConfig {
            articulation: Articulation::LegMultibodies,
            solver_iterations: 4,
            ..SimConfig::default()
        },
        ..WalkConfig::paper()
    };
    let series = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
    // The same walk again, step by step (settling included), to read the joint error.
    let planner = hexapod_kin::GaitPlanner::new(&robot, config.gait).unwrap();
    let mut standing = hexapod_kin::GaitSample::default();
    planner
        .evaluate(&planner.standing(), &mut standing)
        .unwrap();
    let mut sim = Simulation::new(&robot, config.sim).unwrap();
    sim.hold(&standing.q, config.settle_time).unwrap();
    // The walk's start is the settled state, with the walk's clock at 0.
    let settled = *sim.sensors();
    assert_eq!(series.start.time, 0.0);
    assert_eq!(
        Sensors {
            time: 0.0,
            ..settled
        },
        series.start
    );
    let mut worst: f64 = 0.0;
    for sample in &series.samples {
        let s = *sim.step(&sample.target, Some(&sample.feedforward)).unwrap();
        assert_eq!(s.q, sample.sensors.q, "a different walk");
        worst = worst.max(sim.joint_error());
    }
    assert!(worst > 0.0 && worst < 1e-4, "{worst}");
    let s = series.summary();
    assert!(
        (s.stance_sum_ratio - 1.0).abs() < 0.05,
        "{}",
        s.stance_sum_ratio
    );
    assert!(s.newton_euler_rms < 0.05 * s.applied_torque_rms, "{s:?}");
}

/// Torque control: the holding torques the servos settled on keep the robot up (the physics),
/// and the torque reported is the commanded one less the motor's back-EMF damping (the
/// bookkeeping; that the multibody receives the reported torques is what the Newton-Euler
/// cross-check of the walk shows).
#[test]
fn torque_control_holds_the_robot_with_its_holding_torques() {
    for engine in Engine::ALL {
        torque_control_holds_the_robot(engine);
    }
}

fn torque_control_holds_the_robot(engine: Engine) {
    let robot = Robot::phantomx();
    let mut sim = Simulation::new(&robot, on(engine, SimConfig::default())).unwrap();
    let hold = sim.hold(&robot.standing_pose(), 1.0).unwrap().torque;
    let start = sim.sensors().base_position;
    for _ in 0..300 {
        let s = *sim.step_torques(&hold).unwrap();
        for j in 0..NUM_JOINTS {
            let expected = hold[j] - sim.servos()[j].damping * s.dq[j];
            assert!((s.torque[j] - expected).abs() < 1e-12, "joint {j}");
        }
    }
    let drift = (sim.sensors().base_position - start).norm();
    assert!(drift < 2e-3, "{drift}");
    let mut bad = hold;
    bad[7] = f64::NAN;
    assert!(matches!(
        sim.step_torques(&bad),
        Err(SimError::BadJointInput { joint: 7, .. })
    ));
}

/// The simulation needs no more alignment than Python's allocator gives (16 bytes): the PyO3
/// class that holds it does not honour more (PyO3 issue 3607).
#[test]
fn simulation_needs_at_most_16_byte_alignment() {
    assert!(std::mem::align_of::<hexapod_sim::Simulation>() <= 16);
}

/// Planning the feed-forward for the feet that are down and in the gait's stance unloads a
/// lifting foot at once: the swing feet carry less than with the feet that are merely down,
/// and one tripod alone is down on more of the steps.
#[test]
fn feedforward_for_the_stance_feet_unloads_the_swing_feet() {
    let robot = Robot::phantomx();
    let walk = |feet| {
        let config = WalkConfig {
            duration: 4.0,
            feedforward_feet: feet,
            ..WalkConfig::paper()
        };
        rollout(&robot, &config, |_| ControlFlow::Continue(()))
            .unwrap()
            .summary()
    };
    let down = walk(FeedforwardFeet::Down);
    let stance = walk(FeedforwardFeet::DownInStance);
    assert!(
        stance.swing_force < 0.7 * down.swing_force,
        "swing feet {} N against {} N",
        stance.swing_force,
        down.swing_force
    );
    assert!(stance.matched_fraction > down.matched_fraction);
}

/// A payload through `Robot::with_payload` is the same robot as one whose URDF has the body's
/// `<inertial>` edited by hand to the merged mass, centre and inertia: identical sensors on
/// both engines. And the robot's other parameters change without a URDF edit.
#[test]
fn a_payload_is_the_robot_of_the_edited_urdf() {
    let robot = Robot::phantomx();
    let (mass, at) = (0.4, Vector3::new(0.03, -0.01, 0.02));
    let carrying = robot.with_payload(mass, &at).unwrap();
    // The merged inertial, by hand: the body's is at its origin, axes aligned.
    let body = robot.base().inertial;
    let total = body.mass + mass;
    let centre = at * (mass / total);
    let parallel = |m: f64, d: Vector3<f64>| {
        nalgebra::Matrix3::from_fn(|i, j| {
            m * (if i == j { d.norm_squared() } else { 0.0 } - d[i] * d[j])
        })
    };
    let inertia = body.inertia + parallel(body.mass, -centre) + parallel(mass, at - centre);
    let edited = robot.urdf().replacen(
        r#"<origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.356202"/>
      <inertia ixx="0.00470150027" ixy="0" ixz="0" iyy="0.00669059653" iyz="0" izz="0.0110304429"/>"#,
        &format!(
            r#"<origin xyz="{} {} {}" rpy="0 0 0"/>
      <mass value="{total}"/>
      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>"#,
            centre.x,
            centre.y,
            centre.z,
            inertia[(0, 0)],
            inertia[(0, 1)],
            inertia[(0, 2)],
            inertia[(1, 1)],
            inertia[(1, 2)],
            inertia[(2, 2)]
        ),
        1,
    );
    assert_ne!(edited, robot.urdf());
    let by_hand = Robot::from_urdf_str(&edited).unwrap();
    assert!((carrying.total_mass() - robot.total_mass() - mass).abs() < 1e-12);
    assert_eq!(carrying.base().inertial.mass, by_hand.base().inertial.mass);
    for engine in Engine::ALL {
        let config = on(engine, SimConfig::default());
        let run = |robot: &Robot| {
            let mut sim = Simulation::new(robot, config).unwrap();
            (0..300)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    let targets = JointVector::from_fn(|j, _| {
                        robot.standing_pose()[j] + 0.2 * (6.0 * t + j as f64).sin()
                    });
                    *sim.step(&targets, None).unwrap()
                })
                .collect::<Vec<_>>()
        };
        let (a, b, plain) = (run(&carrying), run(&by_hand), run(&robot));
        let off = a
            .iter()
            .zip(&b)
            .map(|(a, b)| (a.base_position - b.base_position).norm())
            .fold(0.0, f64::max);
        // The same numbers up to the last digit of the merged values as written out.
        assert!(off < 1e-12, "{}: {off}", engine.name());
        assert!((a[299].com - plain[299].com).norm() > 1e-3);
    }

    let strong = robot.with_joint_effort(3.0).unwrap();
    assert!(
        strong
            .legs()
            .iter()
            .all(|l| l.joints.iter().all(|j| j.limits.effort == 3.0))
    );
    let heavy = robot.with_mass_scale(1.5).unwrap();
    assert!((heavy.total_mass() - 1.5 * robot.total_mass()).abs() < 1e-12);
    let tibia = robot.with_link_mass("leg2_tibia", 0.1).unwrap();
    assert_eq!(tibia.legs()[1].links[2].inertial.mass, 0.1);
    for error in [
        robot.with_payload(-1.0, &at).unwrap_err(),
        robot.with_payload(f64::NAN, &at).unwrap_err(),
        robot
            .with_payload(1.0, &Vector3::new(0.0, 1e9, 0.0))
            .unwrap_err(),
        robot.with_mass_scale(0.0).unwrap_err(),
        robot.with_joint_effort(f64::INFINITY).unwrap_err(),
        robot.with_link_mass("leg9_tibia", 1.0).unwrap_err(),
    ] {
        assert!(
            matches!(
                error,
                hexapod_kin::UrdfError::BadParameter { .. }
                    | hexapod_kin::UrdfError::MissingLink { .. }
            ),
            "{error}"
        );
    }
}

/// Errors carry what they wrap, typed (the URDF error of a robot change); and a foot frame
/// whose shape is not a sphere is no error: its contact sphere gets the default radius.
#[test]
fn errors_carry_their_causes_typed() {
    let robot = Robot::phantomx();
    let boxed_foot = robot.urdf().replacen(
        r#"<collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>"#,
        r#"<collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.02"/></geometry>"#,
        1,
    );
    // A foot frame without a sphere keeps its point; its contact sphere gets the default
    // radius for the leg's size, and both engines build.
    let boxed = Robot::from_urdf_str(&boxed_foot).unwrap();
    let foot = &boxed.leg(hexapod_kin::LegId::LeftFront);
    let default = hexapod_kin::compile::DEFAULT_FOOT_RADIUS_PER_METRE * 0.14;
    assert!(
        (foot.foot_radius - default).abs() < 1e-15,
        "{}",
        foot.foot_radius
    );
    for engine in [Engine::Rapier, Engine::Native] {
        Simulation::new(
            &boxed,
            SimConfig {
                engine,
                ..SimConfig::default()
            },
        )
        .unwrap();
    }
    let mut run = hexapod_sim::app::run::RunConfig::default();
    run.robot.payload_mass = -2.0;
    let error = run.robot().unwrap_err();
    assert!(
        matches!(
            error,
            SimError::Robot(hexapod_kin::UrdfError::BadParameter { .. })
        ),
        "{error:?}"
    );
}

/// On the 0.2 rad slope, with the footholds planned on the ground and the body level, the
/// distributor, its friction cones about the ground's normal and its forces compared along
/// each contact's normal, predicts the measured normal forces within 10 % of its RMS error on
/// flat ground, on both engines (it was 0.49 N against 0.34 N with the cones about world z,
/// the forces compared along it and the legs planned for level ground).
#[test]
fn on_the_slope_the_distributor_predicts_as_well_as_on_flat_ground() {
    let robot = Robot::phantomx();
    for engine in [Engine::Rapier, Engine::Native] {
        let rms = |terrain: Terrain| {
            let mut config = WalkConfig::paper();
            config.sim.engine = engine;
            config.sim.terrain = terrain;
            let summary = rollout(&robot, &config, |_| ControlFlow::Continue(()))
                .unwrap()
                .summary();
            assert!(
                summary.distributor_steps > 5000,
                "{}",
                summary.distributor_steps
            );
            // The planner puts the footholds on the ground: the body stays level (on the
            // slope it pitched 12.8 degrees with the legs planned for level ground).
            let pitch = summary.pitch_range.0.abs().max(summary.pitch_range.1.abs());
            assert!(
                pitch < 3f64.to_radians(),
                "{terrain:?}: {}",
                pitch.to_degrees()
            );
            summary.distributor_normal_rms
        };
        let flat = rms(Terrain::Flat);
        let slope = rms(Terrain::Slope { angle: 0.2 });
        println!(
            "{}: {slope:.3} N RMS on the slope, {flat:.3} N on flat ground",
            engine.name()
        );
        assert!(
            slope <= 1.1 * flat,
            "{}: {slope} against {flat}",
            engine.name()
        );
    }
}
