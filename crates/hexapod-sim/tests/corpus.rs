//! The corpus of public hexapod descriptions (`assets/robots`) in the simulation: each robot,
//! read as its `walk.toml` says, stands on its feet with the ground holding its weight, and
//! walks the paper's walk fitted to its size ([`GaitParams::for_robot`]) on both engines:
//! forward at least half the plan, the body clear of the ground (the stance feet carry the
//! weight), the distributor's prediction within 10 % RMS of the measured stance forces.

use std::ops::ControlFlow;

use hexapod_kin::GaitParams;
use hexapod_sim::app::run::RunConfig;
use hexapod_sim::engine::{Engine, SimConfig, Simulation};
use hexapod_sim::walk::{WalkConfig, rollout};
use nalgebra::Vector3;

/// The corpus robots that walk (Ochs' PhantomX loads, but its inertias are placeholders).
const WALKERS: [&str; 5] = ["pxmark4", "pexod", "kraby", "phantomx_huma", "daisy"];

/// The run configuration of a corpus robot: its `walk.toml`, read from the repository root.
fn run_config(name: &str) -> RunConfig {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let text = std::fs::read_to_string(format!("{root}/assets/robots/{name}/walk.toml")).unwrap();
    let mut config = RunConfig::from_toml(&text).unwrap();
    config.urdf = config
        .urdf
        .map(|path| std::path::Path::new(root).join(path));
    config
}

#[test]
fn every_corpus_robot_stands_with_the_ground_holding_its_weight() {
    for name in WALKERS {
        let robot = run_config(name).robot().unwrap();
        for engine in Engine::ALL {
            let config = SimConfig {
                engine,
                ..SimConfig::default()
            };
            let mut sim = Simulation::new(&robot, config).unwrap();
            let s = *sim.hold(&robot.standing_pose(), 1.5).unwrap();
            let weight = robot.total_mass() * config.gravity;
            let total: Vector3<f64> = s.feet.iter().map(|f| f.force()).sum();
            assert!(
                (total.z - weight).abs() < 0.005 * weight,
                "{name} on {engine:?}: {total} against {weight} N"
            );
        }
    }
}

#[test]
fn every_corpus_robot_walks_forward_on_both_engines() {
    for name in WALKERS {
        let robot = run_config(name).robot().unwrap();
        let gait = GaitParams::for_robot(&robot);
        for engine in Engine::ALL {
            let mut config = WalkConfig::paper();
            config.gait = gait;
            config.duration = 3.0 * gait.step_time;
            config.sim.engine = engine;
            let summary = rollout(&robot, &config, |_| ControlFlow::Continue(()))
                .unwrap_or_else(|e| panic!("{name} on {engine:?}: {e}"))
                .summary();
            let context = format!("{name} on {engine:?}: {summary:?}");
            assert!(
                summary.distance >= 0.5 * summary.planned_distance,
                "{context}"
            );
            assert!(
                summary.distributor_normal_rms <= 0.1 * summary.measured_normal_rms,
                "{context}"
            );
            // The body clear of the ground: the stance feet carry the whole weight.
            assert!((summary.stance_sum_ratio - 1.0).abs() < 0.05, "{context}");
        }
    }
}
