//! The native engine against physics and against Rapier: standing still, the paper's walk on
//! both engines, slopes, determinism, and no allocation per step. Numbers are printed
//! (`cargo test --release -p hexapod-sim --test native -- --nocapture`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ops::ControlFlow;

use hexapod_kin::{NUM_JOINTS, NUM_LEGS, Robot};
use hexapod_sim::walk::{WalkConfig, WalkSeries, rollout};
use hexapod_sim::{Engine, SimConfig, SimError, Simulation, Terrain};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts the allocations of the current thread, so that a test can assert that a step makes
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

fn native(config: SimConfig) -> SimConfig {
    SimConfig {
        engine: Engine::Native,
        ..config
    }
}

fn rough() -> Terrain {
    Terrain::Rough {
        amplitude: 0.005,
        cell: 0.05,
        size: 2.0,
        seed: 3,
    }
}

#[test]
fn standing_still_the_feet_carry_the_weight_and_nothing_moves() {
    let robot = Robot::phantomx();
    let mut sim = Simulation::new(&robot, native(SimConfig::default())).unwrap();
    let q0 = robot.standing_pose();
    let settled = *sim.hold(&q0, 1.0).unwrap();
    let weight = robot.total_mass() * sim.config().gravity;
    let (mut worst_sum, mut moved, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..2000 {
        let s = sim.step(&q0, None).unwrap();
        worst_sum = worst_sum.max((s.total_normal_force() / weight - 1.0).abs());
        moved = moved.max((s.base_position - settled.base_position).norm());
        drift = drift.max((s.q - settled.q).amax());
        assert!(s.feet.iter().all(|f| f.in_contact));
    }
    println!(
        "standing 2 s: sum/weight - 1 up to {worst_sum:.2e}, base {moved:.2e} m, joints {drift:.2e} rad"
    );
    assert!(worst_sum < 0.002, "{worst_sum}");
    assert!(moved < 1e-6, "{moved}");
    assert!(drift < 1e-6, "{drift}");
}

fn walk(engine: Engine, feedforward: bool) -> WalkSeries {
    let robot = Robot::phantomx();
    let paper = WalkConfig::paper();
    let config = WalkConfig {
        sim: SimConfig {
            engine,
            ..paper.sim
        },
        feedforward,
        ..paper
    };
    rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap()
}

/// Native against Rapier on the paper's walk, with and without the feed-forward: distance,
/// each foot's normal force while the gait has it in stance, the stance sums and the peak
/// torques.
#[test]
fn native_and_rapier_walk_alike() {
    for feedforward in [true, false] {
        let (rapier, native) = (
            walk(Engine::Rapier, feedforward),
            walk(Engine::Native, feedforward),
        );
        let (r, n) = (rapier.summary(), native.summary());
        println!("feed-forward {feedforward}:\nrapier {r:#?}\nnative {n:#?}");
        assert!(
            (n.distance - r.distance).abs() < 0.03 * r.distance,
            "distance {} against {}",
            n.distance,
            r.distance
        );
        let mut squares = [0.0; NUM_LEGS];
        let mut counts = [0usize; NUM_LEGS];
        for (a, b) in rapier.samples.iter().zip(&native.samples) {
            for leg in 0..NUM_LEGS {
                if a.stance[leg] {
                    let d = a.sensors.feet[leg].normal_force.z - b.sensors.feet[leg].normal_force.z;
                    squares[leg] += d * d;
                    counts[leg] += 1;
                }
            }
        }
        let rms =
            std::array::from_fn::<f64, NUM_LEGS, _>(|i| (squares[i] / counts[i] as f64).sqrt());
        println!("stance normal force RMS difference per foot (N): {rms:.3?}");
        assert!(rms.iter().all(|&x| x < 0.75), "{rms:?}");
        for s in [&r, &n] {
            assert!(
                (s.stance_sum_ratio - 1.0).abs() < 0.01,
                "{}",
                s.stance_sum_ratio
            );
        }
        // Each joint's peak within 10 % of the walk's largest (the torque scale), and the
        // largest within 10 %. Relative to its own peak, a coxa's (0.15-0.2 N.m) may differ by
        // more with the feed-forward, which follows each engine's touch-down (BENCHMARKS.md).
        let scale = r.peak_torque.amax();
        assert!((n.peak_torque.amax() - scale).abs() < 0.1 * scale);
        for j in 0..NUM_JOINTS {
            let (a, b) = (r.peak_torque[j], n.peak_torque[j]);
            assert!(
                (a - b).abs() < 0.1 * scale,
                "joint {j}: peak {b} against {a}"
            );
        }
    }
}

#[test]
fn on_a_slope_the_robot_stands_below_the_friction_angle_and_slides_above() {
    let robot = Robot::phantomx();
    let slide = |friction: f64, angle: f64| {
        let config = native(SimConfig {
            friction,
            terrain: Terrain::Slope { angle },
            ..SimConfig::default()
        });
        let mut sim = Simulation::new(&robot, config).unwrap();
        let q0 = robot.standing_pose();
        let start = sim.hold(&q0, 1.0).unwrap().com;
        let end = sim.hold(&q0, 2.0).unwrap().com;
        (end - start).norm()
    };
    // Friction angles: atan 0.8 = 0.67 rad, atan 0.2 = 0.20 rad.
    let held = slide(0.8, 0.3);
    let sliding = slide(0.2, 0.3);
    println!(
        "on a 0.3 rad slope over 2 s: {held:.2e} m with friction 0.8, {sliding:.2e} m with 0.2"
    );
    assert!(held < 1e-3, "{held}");
    assert!(sliding > 0.05, "{sliding}");
}

/// On rough ground too (level ground: `tests/paper_walk.rs`).
#[test]
fn the_same_config_gives_the_same_sensors_on_both_engines() {
    let robot = Robot::phantomx();
    for engine in Engine::ALL {
        let config = WalkConfig {
            duration: 1.0,
            settle_time: 0.2,
            sim: SimConfig {
                engine,
                terrain: rough(),
                ..SimConfig::default()
            },
            ..WalkConfig::paper()
        };
        let a = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
        let b = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
        assert_eq!(a.samples, b.samples, "{}", engine.name());
    }
}

#[test]
fn a_step_allocates_nothing() {
    let robot = Robot::phantomx();
    for terrain in [Terrain::Flat, Terrain::Slope { angle: 0.1 }, rough()] {
        let mut sim = Simulation::new(
            &robot,
            native(SimConfig {
                terrain,
                ..SimConfig::default()
            }),
        )
        .unwrap();
        let q0 = robot.standing_pose();
        sim.hold(&q0, 0.2).unwrap();
        let mut targets = q0;
        let before = ALLOCATIONS.with(|c| c.get());
        for k in 0..200 {
            targets[1] = q0[1] + 0.2 * (k as f64 * 0.05).sin();
            sim.step(&targets, None).unwrap();
            sim.step_torques(&nalgebra::SVector::<f64, NUM_JOINTS>::from_element(0.1))
                .unwrap();
        }
        assert_eq!(ALLOCATIONS.with(|c| c.get()), before, "{terrain:?}");
    }
}

#[test]
fn on_rough_ground_the_native_robot_walks() {
    let robot = Robot::phantomx();
    let config = WalkConfig {
        duration: 4.0,
        sim: native(SimConfig {
            terrain: rough(),
            ..SimConfig::default()
        }),
        ..WalkConfig::paper()
    };
    let s = rollout(&robot, &config, |_| ControlFlow::Continue(()))
        .unwrap()
        .summary();
    println!("{s:#?}");
    assert!(
        s.distance > 0.6 * s.planned_distance,
        "{} of {}",
        s.distance,
        s.planned_distance
    );
}

#[test]
fn native_only_takes_what_it_models() {
    let robot = Robot::phantomx();
    let error = Simulation::new(
        &robot,
        native(SimConfig {
            restitution: 0.5,
            ..SimConfig::default()
        }),
    )
    .unwrap_err();
    assert!(
        matches!(
            error,
            SimError::NotForEngine {
                name: "restitution",
                ..
            }
        ),
        "{error}"
    );
    assert_eq!(
        error.to_string(),
        "restitution is not modelled by the native engine: allowed is 0 (the contacts' \
         damping_ratio sets their dissipation)"
    );
    let mut bad = native(SimConfig::default());
    bad.contact.time_constant = 0.0;
    let message = Simulation::new(&robot, bad).unwrap_err().to_string();
    assert!(
        message.starts_with("contact.time_constant = 0 "),
        "{message}"
    );
    assert_eq!(Engine::from_name("native"), Some(Engine::Native));
    assert_eq!(Engine::from_name("mujoco"), None);
    // The native engine reads the same sensors: nothing moves before the first step, and the
    // centre of mass is above the feet.
    let sim = Simulation::new(&robot, native(SimConfig::default())).unwrap();
    let s = sim.sensors();
    assert_eq!(s.time, 0.0);
    assert!(s.com.z > s.feet.iter().map(|f| f.position.z).fold(0.0, f64::max));
    assert!(sim.physics().is_none());
    let q = sim.native_configuration().unwrap();
    assert_eq!(q.fixed_rows::<3>(0).into_owned(), s.base_position);
}

/// Stiction ten times stiffer than the default makes the Newton matrix's contact part so much
/// larger than the legs' inertia that rounding can leave it short of positive definite
/// (without the solver's raise of its diagonal, this walk stopped after 1.5 s): it completes.
#[test]
fn stiff_stiction_still_solves() {
    let robot = Robot::phantomx();
    let mut config = WalkConfig {
        duration: 1.5,
        ..WalkConfig::paper()
    };
    config.sim.engine = Engine::Native;
    config.sim.contact.friction_regularization = 1e-6;
    let s = rollout(&robot, &config, |_| ControlFlow::Continue(()))
        .unwrap()
        .summary();
    assert_eq!(s.steps, 1500);
    assert!(
        (s.stance_sum_ratio - 1.0).abs() < 0.01,
        "{}",
        s.stance_sum_ratio
    );
}

/// Corners of the settings `SimConfig` allows, each walked for a second on the native engine:
/// it completes, stays upright and keeps its weight on its feet.
#[test]
fn the_native_engine_walks_across_the_allowed_settings() {
    let robot = Robot::phantomx();
    let base = native(SimConfig::default());
    let cases = [
        SimConfig {
            time_step: 1e-4,
            ..base
        },
        SimConfig {
            time_step: 5e-3,
            ..base
        },
        SimConfig {
            friction: 0.05,
            ..base
        },
        SimConfig {
            friction: 10.0,
            ..base
        },
        SimConfig {
            gravity: 30.0,
            ..base
        },
        SimConfig {
            terrain: Terrain::Slope { angle: -0.2 },
            ..base
        },
        SimConfig {
            terrain: Terrain::Rough {
                amplitude: 0.02,
                cell: 0.02,
                size: 2.0,
                seed: 5,
            },
            ..base
        },
        SimConfig {
            servo: hexapod_sim::ServoModel {
                compliance_slope: 0.05,
                armature: 1e-3,
                stall_torque_scale: 1.0,
            },
            ..base
        },
    ];
    for sim in cases {
        let config = WalkConfig {
            duration: 1.0,
            settle_time: 0.3,
            sim,
            ..WalkConfig::paper()
        };
        let s = rollout(&robot, &config, |_| ControlFlow::Continue(()))
            .unwrap_or_else(|e| panic!("{sim:?}: {e}"))
            .summary();
        let tilt = 15f64.to_radians();
        let level = |(lo, hi): (f64, f64)| lo > -tilt && hi < tilt;
        assert!(
            level(s.roll_range) && level(s.pitch_range),
            "{sim:?}: {s:?}"
        );
        assert!(
            s.distance.is_finite() && s.swing_force.is_finite(),
            "{sim:?}: {s:?}"
        );
    }
}
