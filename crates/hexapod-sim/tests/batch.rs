//! The batch of worlds: the same numbers as one world at a time and as a rollout, resets that
//! touch only their worlds, and per-world conditions that change what they say.

use hexapod_kin::{JointVector, NUM_JOINTS, NUM_LEGS, Robot};
use hexapod_sim::control::{Command, ControlInput, Controller};
use hexapod_sim::walk::batch::{
    ActionMode, Batch, BatchError, Observation, SensorNoise, WorldSpec,
};
use hexapod_sim::walk::{WalkConfig, rollout_controlled};
use hexapod_sim::{Engine, SimConfig, SimError};

/// A short walk on the native engine, settled for 0.2 s.
fn walk(engine: Engine) -> WalkConfig {
    WalkConfig {
        sim: SimConfig {
            engine,
            ..SimConfig::default()
        },
        settle_time: 0.2,
        duration: 1.0,
        ..WalkConfig::paper()
    }
}

/// Offsets (rad) that move every joint a little, differently in each world and step.
fn offsets(world: usize, step: usize) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|j| 0.05 * ((0.01 * step as f64 + 0.3 * j as f64 + world as f64).sin()))
}

fn specs(robot: &Robot) -> Vec<WorldSpec> {
    let mut heavy = WorldSpec::new(
        &robot
            .with_payload(0.4, &nalgebra::Vector3::new(0.01, 0.0, 0.02))
            .unwrap(),
        &walk(Engine::Native),
    );
    heavy.walk.sim.friction = 0.5;
    let mut late = WorldSpec::new(robot, &walk(Engine::Native));
    late.latency = 3;
    late.noise = SensorNoise {
        angle: 0.01,
        rate: 0.1,
    };
    late.seed = 7;
    vec![
        WorldSpec::new(robot, &walk(Engine::Native)),
        heavy,
        late,
        WorldSpec::new(robot, &walk(Engine::Rapier)),
    ]
}

/// Runs `steps` steps of the offsets on `batch`, worlds numbered from `first`.
fn run(batch: &mut Batch, first: usize, steps: usize) {
    for k in 0..steps {
        let actions: Vec<_> = (0..batch.len()).map(|i| offsets(first + i, k)).collect();
        batch.step(&actions, None).unwrap();
    }
}

#[test]
fn a_batch_equals_its_worlds_run_one_at_a_time() {
    let robot = Robot::phantomx();
    let specs = specs(&robot);
    let mut together = Batch::new(specs.clone(), ActionMode::Offsets, 2, None).unwrap();
    run(&mut together, 0, 60);
    for (i, spec) in specs.into_iter().enumerate() {
        let mut alone = Batch::new(vec![spec], ActionMode::Offsets, 2, Some(1)).unwrap();
        run(&mut alone, i, 60);
        assert_eq!(together.observation(i), alone.observation(0), "world {i}");
        assert_eq!(together.simulation(i).state(), alone.simulation(0).state());
        assert_eq!(together.observation(i).steps, 120);
    }
}

/// The rollout's controller that gives the gait's targets plus [`offsets`] of world 0.
struct Offsets(usize);

impl Controller for Offsets {
    fn control(&mut self, input: &ControlInput<'_>) -> Result<Command, SimError> {
        let offsets = offsets(0, self.0);
        self.0 += 1;
        Ok(Command::Targets {
            targets: input.gait.q + JointVector::from_row_slice(&offsets),
            feedforward: None,
        })
    }
}

#[test]
fn a_world_walks_as_a_rollout_with_the_same_targets_does() {
    let robot = Robot::phantomx();
    for engine in [Engine::Native, Engine::Rapier] {
        let config = WalkConfig {
            feedforward: false,
            cross_checks: false,
            duration: 0.3,
            ..walk(engine)
        };
        let (series, error) = rollout_controlled(&robot, &config, &mut Offsets(0), |_| {
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        assert!(error.is_none());
        let spec = WorldSpec::new(&robot, &config);
        let mut batch = Batch::new(vec![spec], ActionMode::Offsets, 1, None).unwrap();
        let start = batch.simulation(0).sensors().q;
        assert_eq!(start, series.start.q, "{engine:?}: the same settled start");
        for (k, sample) in series.samples.iter().enumerate() {
            batch.step(&[offsets(0, k)], None).unwrap();
            let sensors = batch.simulation(0).sensors();
            assert_eq!(sensors.q, sample.sensors.q, "{engine:?} step {k}");
            assert_eq!(sensors.feet, sample.sensors.feet, "{engine:?} step {k}");
            let o = batch.observation(0);
            assert_eq!(o.targets, sample.target, "{engine:?} step {k}");
            assert_eq!(o.q, sensors.q, "no noise: the sensors as they are");
        }
    }
}

#[test]
fn reset_puts_back_only_the_masked_worlds() {
    let robot = Robot::phantomx();
    let specs: Vec<_> = (0..3)
        .map(|_| WorldSpec::new(&robot, &walk(Engine::Native)))
        .collect();
    let mut batch = Batch::new(specs, ActionMode::Offsets, 1, None).unwrap();
    let fresh: Vec<Observation> = batch.observations().copied().collect();
    assert_eq!(fresh[0].steps, 0);
    run(&mut batch, 0, 50);
    let before: Vec<Observation> = batch.observations().copied().collect();
    batch.reset(&[false, true, false], None).unwrap();
    assert_eq!(*batch.observation(0), before[0]);
    assert_eq!(*batch.observation(1), fresh[1], "world 1 back at its start");
    assert_eq!(*batch.observation(2), before[2]);
    // After a reset a world runs again as it did from the start.
    let mut again = Batch::new(
        vec![WorldSpec::new(&robot, &walk(Engine::Native))],
        ActionMode::Offsets,
        1,
        None,
    )
    .unwrap();
    for k in 0..30 {
        let actions: Vec<_> = (0..3).map(|i| offsets(i, 50 + k)).collect();
        batch.step(&actions, None).unwrap();
        again.step(&[offsets(1, 50 + k)], None).unwrap();
    }
    assert_eq!(batch.observation(1), again.observation(0));
    assert_eq!(batch.observation(0).steps, 80);
}

#[test]
fn a_payload_raises_the_stance_forces_by_its_weight() {
    let robot = Robot::phantomx();
    let mass = 0.5;
    let heavy = robot
        .with_payload(mass, &nalgebra::Vector3::zeros())
        .unwrap();
    let walk = walk(Engine::Native);
    let batch = Batch::new(
        vec![WorldSpec::new(&robot, &walk), WorldSpec::new(&heavy, &walk)],
        ActionMode::Offsets,
        1,
        None,
    )
    .unwrap();
    let total = |i: usize| batch.observation(i).normal_forces.iter().sum::<f64>();
    let gravity = walk.sim.gravity;
    assert!((total(0) - robot.total_mass() * gravity).abs() < 0.01 * total(0));
    let raised = total(1) - total(0);
    assert!(
        (raised - mass * gravity).abs() < 0.02 * mass * gravity,
        "{raised} N"
    );
}

#[test]
fn latency_delays_the_targets_and_noise_is_seeded() {
    let robot = Robot::phantomx();
    let mut spec = WorldSpec::new(&robot, &walk(Engine::Native));
    spec.latency = 4;
    let mut noisy = spec.clone();
    noisy.noise = SensorNoise {
        angle: 0.02,
        rate: 0.5,
    };
    noisy.seed = 11;
    let mut batch = Batch::new(
        vec![spec, noisy.clone(), noisy],
        ActionMode::Absolute,
        1,
        None,
    )
    .unwrap();
    let start = batch.observation(0).targets;
    let mut given = Vec::new();
    let mut angle_error = Vec::new();
    for k in 0..200 {
        let target: [f64; NUM_JOINTS] =
            std::array::from_fn(|j| start[j] + 0.001 * k as f64 * (j % 2) as f64);
        batch.step(&[target; 3], None).unwrap();
        given.push(target);
        let applied = batch.observation(0).targets;
        let expected = if k >= 4 {
            JointVector::from_row_slice(&given[k - 4])
        } else {
            start
        };
        assert_eq!(applied, expected, "step {k}");
        assert_eq!(
            batch.observation(1).q,
            batch.observation(2).q,
            "the same seed, the same noise"
        );
        let truth = batch.simulation(1).sensors().q;
        angle_error.extend((batch.observation(1).q - truth).iter().copied());
    }
    let n = angle_error.len() as f64;
    let std = (angle_error.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    assert!((std - 0.02).abs() < 0.002, "noise std {std}");
    // A reseed on reset gives another stream; the same seed the same one.
    batch
        .reset(&[false, true, true], Some(&[None, Some(1), Some(2)]))
        .unwrap();
    assert_ne!(batch.observation(1).q, batch.observation(2).q);
    batch
        .reset(&[false, true, true], Some(&[None, Some(3), Some(3)]))
        .unwrap();
    assert_eq!(batch.observation(1).q, batch.observation(2).q);
}

#[test]
fn bad_inputs_are_refused_and_a_failed_world_stops_alone() {
    let robot = Robot::phantomx();
    let spec = || WorldSpec::new(&robot, &walk(Engine::Native));
    let message = |e: BatchError| e.to_string();
    assert!(
        message(Batch::new(vec![], ActionMode::Offsets, 1, None).unwrap_err())
            .contains("at least one world")
    );
    assert!(
        message(Batch::new(vec![spec()], ActionMode::Offsets, 0, None).unwrap_err())
            .starts_with("substeps = 0")
    );
    assert!(
        message(Batch::new(vec![spec()], ActionMode::Offsets, 1, Some(0)).unwrap_err())
            .starts_with("threads = 0")
    );
    let mut bad = spec();
    bad.walk.feedforward = true;
    let error = message(Batch::new(vec![spec(), bad], ActionMode::Offsets, 1, None).unwrap_err());
    assert!(
        error.starts_with("world 1: ") && error.contains("feed-forward"),
        "{error}"
    );
    let mut bad = spec();
    bad.latency = 5000;
    assert!(
        message(Batch::new(vec![bad], ActionMode::Offsets, 1, None).unwrap_err())
            .starts_with("world 0: latency = 5000")
    );
    let mut bad = spec();
    bad.walk.sim.friction = -1.0;
    assert!(
        message(Batch::new(vec![bad], ActionMode::Offsets, 1, None).unwrap_err())
            .starts_with("world 0: friction = -1")
    );

    let mut batch = Batch::new(vec![spec(), spec()], ActionMode::Absolute, 1, None).unwrap();
    assert!(
        message(batch.step(&[[0.0; NUM_JOINTS]], None).unwrap_err())
            .starts_with("1 actions and 2 flags for 2 worlds")
    );
    let mut nan = [0.0; NUM_JOINTS];
    nan[5] = f64::NAN;
    let error = message(batch.step(&[[0.0; NUM_JOINTS], nan], None).unwrap_err());
    assert!(error.contains("world 1 at joint 5 is NaN"), "{error}");
    assert_eq!(batch.observation(0).steps, 0, "nothing stepped");
    // An inactive world's action is not read, and it does not move.
    batch
        .step(&[[0.0; NUM_JOINTS], nan], Some(&[true, false]))
        .unwrap();
    assert_eq!(
        (batch.observation(0).steps, batch.observation(1).steps),
        (1, 0)
    );
    batch.reset(&[true, true], None).unwrap();
    assert!(batch.reset(&[true], None).is_err());
    // Targets far outside the limits are clamped, not refused.
    batch
        .step(&[[10.0; NUM_JOINTS], [0.0; NUM_JOINTS]], None)
        .unwrap();
    let (_, upper) = batch.joint_limits(0);
    assert_eq!(batch.observation(0).targets, upper);
    assert!(batch.error(0).is_none() && batch.error(1).is_none());

    // A world thrown off the ground fails, keeps its last observation and its error until
    // reset; the other goes on.
    let mut thrown = spec();
    thrown.walk.pushes = vec![hexapod_sim::walk::Push::on_base(
        0.01,
        0.05,
        nalgebra::Vector3::new(0.0, 0.0, 2000.0),
    )];
    let mut batch = Batch::new(vec![spec(), thrown], ActionMode::Offsets, 10, None).unwrap();
    let mut last = *batch.observation(1);
    for _ in 0..20 {
        batch.step(&[[0.0; NUM_JOINTS]; 2], None).unwrap();
        if batch.error(1).is_some() {
            break;
        }
        last = *batch.observation(1);
    }
    assert!(
        matches!(batch.error(1), Some(SimError::Diverged { .. })),
        "{:?}",
        batch.error(1)
    );
    assert_eq!(*batch.observation(1), last);
    let steps = batch.observation(0).steps;
    batch.step(&[[0.0; NUM_JOINTS]; 2], None).unwrap();
    assert_eq!(batch.observation(0).steps, steps + 10);
    assert_eq!(*batch.observation(1), last);
    batch.reset(&[false, true], None).unwrap();
    assert!(batch.error(1).is_none());
    assert_eq!(batch.observation(1).steps, 0);
    assert_eq!(batch.observation(0).contacts.len(), NUM_LEGS);
}
