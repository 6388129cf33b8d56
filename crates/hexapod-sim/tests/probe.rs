use hexapod_kin::Robot;
use hexapod_sim::rollout::{WalkConfig, rollout};
use std::ops::ControlFlow;

#[test]
fn sweep() {
    let robot = Robot::phantomx();
    for pgs in [1, 2, 4] {
        let mut config = WalkConfig::paper();
        config.sim.solver_iterations = pgs;
        config.cross_checks = false;
        config.feedforward = false;
        let t = std::time::Instant::now();
        let series = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
        let el = t.elapsed().as_secs_f64();
        config.cross_checks = true;
        config.feedforward = true;
        let t = std::time::Instant::now();
        let series2 = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
        let el2 = t.elapsed().as_secs_f64();
        let s = series2.summary();
        let _ = series;
        println!(
            "pgs {pgs}: sim alone {:.0} steps/s, with checks+ff {:.0}; dist {:.3}/{:.3} sum {:.4} within {:.3} matched {:.3} dist-rms {:.3} ne {:.4}",
            10500.0 / el,
            10500.0 / el2,
            s.distance,
            s.planned_distance,
            s.stance_sum_ratio,
            s.stance_sum_within_5_percent,
            s.matched_fraction,
            s.distributor_normal_rms,
            s.newton_euler_rms
        );
    }
}
