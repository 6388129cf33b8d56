//! Steps per second of the simulation on the paper's walk (10 s of 1 ms steps), on both engines,
//! alone, with the sensors' cross-checks and with the MCAP log, on level and rough ground; the
//! log's own cost; and one step of the standing robot. MuJoCo's time for the same walks comes from `scripts/bench_mujoco.py`, in
//! the same sitting (`scripts/bench.sh`). The group `batch`: simulation steps per second of a
//! `hexapod_sim::walk::batch::Batch` of native worlds on its own pool of 1 and 2 threads
//! (`scripts/bench_batch.py` times the same from Python, with MuJoCo's batch). The group
//! `corpus_native_walk_2s`: the native walk of each corpus robot.

use std::hint::black_box;
use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hexapod_kin::{NUM_JOINTS, Robot};
use hexapod_sim::log::{BackgroundLog, LogRates, WalkLog};
use hexapod_sim::walk::batch::{ActionMode, Batch, WorldSpec};
use hexapod_sim::walk::{WalkConfig, rollout, rollout_batch};
use hexapod_sim::{Articulation, Engine, SimConfig, Simulation, Terrain};

/// The rough ground of the benchmark (`scripts/bench_mujoco.py --terrain rough` builds the same
/// heightfield).
const ROUGH: Terrain = Terrain::Rough {
    amplitude: 0.005,
    cell: 0.05,
    size: 4.0,
    seed: 0,
};

fn walks(c: &mut Criterion) {
    let robot = Robot::phantomx();
    let mut group = c.benchmark_group("paper_walk_10s");
    group.sample_size(10);
    let legs = SimConfig {
        articulation: Articulation::LegMultibodies,
        solver_iterations: 4,
        ..SimConfig::default()
    };
    let native = SimConfig {
        engine: Engine::Native,
        ..SimConfig::default()
    };
    let rough = SimConfig {
        terrain: ROUGH,
        ..SimConfig::default()
    };
    let native_rough = SimConfig {
        terrain: ROUGH,
        ..native
    };
    let variants = [
        ("native_sim_alone", native, false, false),
        (
            "native_with_cross_checks_and_feedforward",
            native,
            true,
            true,
        ),
        ("native_rough_sim_alone", native_rough, false, false),
        ("rough_sim_alone", rough, false, false),
        ("sim_alone", SimConfig::default(), false, false),
        ("with_cross_checks", SimConfig::default(), true, false),
        (
            "with_cross_checks_and_feedforward",
            SimConfig::default(),
            true,
            true,
        ),
        ("leg_multibodies_sim_alone", legs, false, false),
        (
            "leg_multibodies_with_cross_checks_and_feedforward",
            legs,
            true,
            true,
        ),
    ];
    for (name, sim, cross_checks, feedforward) in variants {
        let config = WalkConfig {
            sim,
            cross_checks,
            feedforward,
            // Time the walk, not the settling.
            settle_time: 0.0,
            ..WalkConfig::paper()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let series = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
                black_box(series.samples.len())
            })
        });
    }
    // The walk `walk` runs (both engines), logging to an MCAP file as `walk` does.
    let path = std::env::temp_dir().join("hexapod-bench-walk.mcap");
    let rates = LogRates::from_hz(1e-3, 250.0, 50.0).unwrap();
    for (name, sim) in [
        (
            "with_cross_checks_feedforward_and_log",
            SimConfig::default(),
        ),
        ("native_with_cross_checks_feedforward_and_log", native),
    ] {
        let config = WalkConfig {
            sim,
            settle_time: 0.0,
            ..WalkConfig::paper()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let log = WalkLog::create(&path, &robot, &serde_json::json!({}), rates).unwrap();
                let mut log = BackgroundLog::spawn(log);
                let series = rollout(&robot, &config, |p| {
                    if p.step == 1 {
                        assert!(log.start(p.start));
                    }
                    assert!(log.write(p.sample));
                    ControlFlow::Continue(())
                })
                .unwrap();
                black_box(log.finish(&serde_json::json!({})).unwrap());
                black_box(series.samples.len())
            })
        });
    }
    if let Ok(meta) = std::fs::metadata(&path) {
        eprintln!("log of the 10 s walk: {} bytes", meta.len());
    }
    group.finish();

    // What the log's thread does for that walk: its 10 000 steps encoded, compressed and
    // written, on the calling thread.
    let config = WalkConfig {
        sim: native,
        settle_time: 0.0,
        ..WalkConfig::paper()
    };
    let series = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
    let mut group = c.benchmark_group("walk_log");
    group.sample_size(10);
    group.bench_function("write_10s_walk", |b| {
        b.iter(|| {
            let mut log = WalkLog::create(&path, &robot, &serde_json::json!({}), rates).unwrap();
            log.write_start(&series.start).unwrap();
            for sample in &series.samples {
                log.write(sample).unwrap();
            }
            black_box(log.finish(&serde_json::json!({})).unwrap())
        })
    });
    group.finish();
}

/// Throughput of `rollout_batch`: four 2 s walks, on one thread and on every core.
fn batch(c: &mut Criterion) {
    let robot = Robot::phantomx();
    let configs = vec![
        WalkConfig {
            duration: 2.0,
            settle_time: 0.0,
            cross_checks: false,
            feedforward: false,
            ..WalkConfig::paper()
        };
        4
    ];
    let mut group = c.benchmark_group("four_2s_walks");
    group.sample_size(10);
    group.bench_function("one_after_another", |b| {
        b.iter(|| {
            for config in &configs {
                black_box(rollout(&robot, config, |_| ControlFlow::Continue(())).unwrap());
            }
        })
    });
    group.bench_function("rollout_batch", |b| {
        b.iter(|| black_box(rollout_batch(&robot, &configs)))
    });
    group.finish();
}

/// Simulation steps per call of `Batch::step` in the group `batch`.
const BATCH_SUBSTEPS: usize = 10;
/// The group `batch` resets its worlds once they have walked this many steps (the paper's
/// 10 s walk), so that every sample steps the same walk from standing.
const BATCH_WALK_STEPS: u64 = 10_000;

/// Throughput of `Batch::step` (elements: simulation steps, N worlds times the substeps) on
/// the paper's walk with zero offsets, N = 1, 8, 64 native worlds alike, on a pool of 1 and
/// of 2 threads. The worlds are built (and settled) once; a reset back to the settled start,
/// untimed, follows every 10 s of walking.
fn batch_step(c: &mut Criterion) {
    let robot = Robot::phantomx();
    let walk = WalkConfig {
        sim: SimConfig {
            engine: Engine::Native,
            ..SimConfig::default()
        },
        ..WalkConfig::paper()
    };
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    for n in [1usize, 8, 64] {
        for threads in [1usize, 2] {
            let specs = vec![WorldSpec::new(&robot, &walk); n];
            let mut batch =
                Batch::new(specs, ActionMode::Offsets, BATCH_SUBSTEPS, Some(threads)).unwrap();
            let actions = vec![[0.0; NUM_JOINTS]; n];
            let everyone = vec![true; n];
            group.throughput(Throughput::Elements((n * BATCH_SUBSTEPS) as u64));
            group.bench_function(format!("native_{n}_worlds_{threads}_threads"), |b| {
                b.iter_custom(|iters| {
                    let mut elapsed = Duration::ZERO;
                    for _ in 0..iters {
                        if batch.observation(0).steps >= BATCH_WALK_STEPS {
                            batch.reset(&everyone, None).unwrap();
                        }
                        let start = Instant::now();
                        batch.step(black_box(&actions), None).unwrap();
                        elapsed += start.elapsed();
                        if let Some(i) = (0..n).find(|&i| batch.error(i).is_some()) {
                            panic!("world {i} failed: {}", batch.error(i).unwrap());
                        }
                    }
                    black_box(batch.observation(n - 1).position);
                    elapsed
                })
            });
        }
    }
    group.finish();
}

fn standing_step(c: &mut Criterion) {
    let robot = Robot::phantomx();
    for (name, engine) in [
        ("standing_step", Engine::Rapier),
        ("native_standing_step", Engine::Native),
    ] {
        let config = SimConfig {
            engine,
            ..SimConfig::default()
        };
        let mut sim = Simulation::new(&robot, config).unwrap();
        let targets = robot.standing_pose();
        sim.hold(&targets, 0.5).unwrap();
        c.bench_function(name, |b| {
            b.iter(|| black_box(sim.step(&targets, None).unwrap().com))
        });
    }
}

/// The native walk of each corpus robot (`assets/robots`, read as its `walk.toml` says), and
/// of the built-in PhantomX beside them: its fitted walk ([`hexapod_kin::GaitParams::for_robot`])
/// for 2 s of 1 ms steps, without the cross-checks; steps per second as the throughput.
fn corpus_walks(c: &mut Criterion) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let mut group = c.benchmark_group("corpus_native_walk_2s");
    group.sample_size(10);
    for name in [
        "phantomx",
        "pxmark4",
        "pexod",
        "kraby",
        "phantomx_huma",
        "daisy",
    ] {
        let robot = if name == "phantomx" {
            Robot::phantomx()
        } else {
            let text = std::fs::read_to_string(format!("{root}/assets/robots/{name}/walk.toml"))
                .expect("the corpus robot's walk.toml");
            let mut run = hexapod_sim::app::run::RunConfig::from_toml(&text).expect("its config");
            run.urdf = run.urdf.map(|path| std::path::Path::new(root).join(path));
            run.robot().expect("the corpus robot loads")
        };
        let mut config = WalkConfig::paper();
        config.gait = hexapod_kin::GaitParams::for_robot(&robot);
        config.sim.engine = Engine::Native;
        config.duration = 2.0;
        config.settle_time = 0.0;
        config.cross_checks = false;
        config.feedforward = false;
        group.throughput(Throughput::Elements(2000));
        group.bench_function(name, |b| {
            b.iter(|| rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap())
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    walks,
    batch,
    batch_step,
    standing_step,
    corpus_walks
);
criterion_main!(benches);
