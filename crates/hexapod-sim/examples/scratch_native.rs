//! scratch
use hexapod_kin::Robot;
use hexapod_sim::{Engine, SimConfig, ContactModel};
use hexapod_sim::rollout::{WalkConfig, rollout};
use std::ops::ControlFlow;
fn main() {
    let robot = Robot::phantomx();
    let env = |k: &str, d: f64| std::env::var(k).map_or(d, |s| s.parse().unwrap());
    for ff in [true, false] {
    let mut series = vec![];
    for engine in Engine::ALL {
        let config = WalkConfig { sim: SimConfig { engine, contact: ContactModel { friction_regularization: env("SIGMA", 1e-5), time_constant: env("TAU", 0.001), damping_ratio: env("ZETA", 1.0), margin: env("MARGIN", 5e-4), ..ContactModel::default() }, ..SimConfig::default() }, feedforward: ff, ..WalkConfig::paper() };
        let s = rollout(&robot, &config, |_| ControlFlow::Continue(())).unwrap();
        series.push(s);
    }
    let (a, b) = (&series[0], &series[1]);
    let mut sq = [0.0; 6]; let mut n = [0.0; 6];
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for l in 0..6 { if x.stance[l] { let d = x.sensors.feet[l].normal_force.z - y.sensors.feet[l].normal_force.z; sq[l] += d*d; n[l] += 1.0; } }
    }
    let (sa, sb) = (a.summary(), b.summary());
    let rms: Vec<f64> = (0..6).map(|l| ((sq[l]/n[l]).sqrt()*1000.0).round()/1000.0).collect();
    let ratio: Vec<f64> = (0..18).map(|j| ((sb.peak_torque[j]/sa.peak_torque[j] - 1.0)*100.0).round()).collect();
    println!("ff {ff}: dist {:.4} {:.4} ({:+.2}%) rms {:?} max {:.3}\n  peaks % {:?}", sa.distance, sb.distance, (sb.distance/sa.distance-1.0)*100.0, rms, rms.iter().cloned().fold(0.0, f64::max), ratio);
    }
}
