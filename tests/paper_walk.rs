//! The paper's experiment in the simulation, on both engines: tripod, step length 40 mm, step
//! height 30 mm, step time 2 s, 10 s on level ground, AX-12 servos. Checked against the
//! paper's results (docs/paper-errata.md, "Results to reproduce") and against the project's
//! own distributor and Newton-Euler dynamics, with the same bounds on Rapier and the native
//! engine.

use std::ops::ControlFlow;

use hexapod::kin::{LegId, Robot};
use hexapod::sim::Engine;
use hexapod::sim::walk::{WalkConfig, WalkSeries, rollout};

fn paper_walk(engine: Engine) -> WalkSeries {
    let robot = Robot::phantomx();
    let mut config = WalkConfig::paper();
    config.sim.engine = engine;
    rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap()
}

#[test]
fn the_paper_walk_reproduces_the_papers_results() {
    check_the_papers_results(Engine::Rapier);
}

#[test]
fn the_paper_walk_reproduces_the_papers_results_on_the_native_engine() {
    check_the_papers_results(Engine::Native);
}

fn check_the_papers_results(engine: Engine) {
    let series = paper_walk(engine);
    let s = series.summary();
    println!("{s:#?}");
    assert_eq!(s.steps, 10_000);
    assert!(!series.interrupted);

    // While one tripod is on the ground (the feet down are exactly the gait's stance legs),
    // its three normal forces carry the weight.
    assert!(s.matched_fraction > 0.65, "{}", s.matched_fraction);
    assert!(
        (s.stance_sum_ratio - 1.0).abs() < 0.05,
        "{}",
        s.stance_sum_ratio
    );
    assert!(s.stance_sum_within_5_percent > 0.9);

    // The middle stance leg carries more than each corner stance leg, in both tripods, in
    // the shares statics gives (the distributor's, statically determinate for three feet)
    // to within 2 % of the weight RMS.
    let n = s.stance_normal_force;
    let [lf, lm, lr, rr, rm, rf] = LegId::ALL.map(|l| n[l.index()]);
    assert!(rm > lf && rm > lr, "tripod 1-3-5: {n:?}");
    assert!(lm > rr && lm > rf, "tripod 2-4-6: {n:?}");
    assert!(
        s.distributor_normal_rms < 0.02 * s.weight,
        "{}",
        s.distributor_normal_rms
    );

    // The applied torques are the Newton-Euler torques of the measured motion and forces.
    assert!(
        s.newton_euler_rms < 0.02 * s.applied_torque_rms.max(0.1),
        "{} against {}",
        s.newton_euler_rms,
        s.applied_torque_rms
    );

    // The robot walks: at least 80 % of the planned distance, level within 5 degrees.
    assert!(
        s.distance >= 0.8 * s.planned_distance,
        "{} of {}",
        s.distance,
        s.planned_distance
    );
    let five = 5f64.to_radians();
    for (lo, hi) in [s.roll_range, s.pitch_range] {
        assert!(lo > -five && hi < five, "{lo} {hi}");
    }
    // No servo reaches its stall torque.
    for j in 0..s.peak_torque.len() {
        assert!(
            s.peak_torque[j] < s.stall_torque[j],
            "joint {j}: {}",
            s.peak_torque[j]
        );
    }
}

#[test]
fn standing_still_the_six_feet_carry_the_weight() {
    let robot = Robot::phantomx();
    let config = WalkConfig {
        duration: 1.0,
        command: Some(hexapod::kin::WalkCommand::STOP),
        ..WalkConfig::paper()
    };
    let series = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
    let last = series.samples.last().unwrap();
    let sum = last.sensors.total_normal_force();
    assert!((sum / series.weight - 1.0).abs() < 0.01, "{sum}");
    assert!(last.sensors.contacts().iter().all(|&c| c));
    // Still: once the feed-forward has lifted the sag out (1 mm), the base moves less than
    // 1 um in the last half second.
    let mid = &series.samples[series.samples.len() / 2].sensors;
    let drift = (last.sensors.base_position - mid.base_position).norm();
    assert!(drift < 1e-6, "{drift}");
}

#[test]
fn the_same_config_gives_bit_identical_sensors() {
    let robot = Robot::phantomx();
    for engine in Engine::ALL {
        let mut config = WalkConfig {
            duration: 1.5,
            ..WalkConfig::paper()
        };
        config.sim.engine = engine;
        let run = || rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
        let (a, b) = (run(), run());
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!(x, y, "{} at t = {}", engine.name(), x.sensors.time);
        }
    }
}
