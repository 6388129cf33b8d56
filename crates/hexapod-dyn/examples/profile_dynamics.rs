//! Runs one of the dynamics benchmarks' calls in a loop, for a profiler such as
//! `valgrind --tool=callgrind`, whose instruction counts (unlike the times of a shared
//! machine) repeat from run to run:
//! `cargo build --release -p hexapod-dyn --example profile_dynamics` then
//! `valgrind --tool=callgrind target/release/examples/profile_dynamics crba 1000`.
//! The work is that of `benches/dynamics.rs`: `rnea`, `crba`, `forward` (floating base),
//! `leg_rnea`, `leg_crba`, `leg_forward` (one leg). It prints the mean time per call.

use std::hint::black_box;

use hexapod_dyn::{
    DynData, DynModel, Tangent, crba, forward_dynamics, leg_forward_dynamics, leg_mass_matrix,
    leg_rnea, rnea,
};
use hexapod_kin::{JointVector, LegId, Robot};
use nalgebra::{UnitQuaternion, Vector3};

fn main() {
    let mut args = std::env::args().skip(1);
    let work = args.next().unwrap_or_else(|| "crba".into());
    let calls: usize = args
        .next()
        .map_or(1000, |n| n.parse().expect("a number of calls"));
    let model = DynModel::new(&Robot::phantomx());
    let mut data = DynData::new(&model);
    let joints = JointVector::from_fn(|i, _| 0.8 * ((i as f64) * 0.7).sin());
    let q = DynModel::configuration(
        &Vector3::new(0.1, -0.2, 0.15),
        &UnitQuaternion::from_euler_angles(0.1, -0.05, 0.7),
        &joints,
    );
    let v = Tangent::from_fn(|i, _| ((i as f64) * 1.3).cos());
    let a = Tangent::from_fn(|i, _| ((i as f64) * 0.9).sin());
    let leg = LegId::LeftFront;
    let (lq, lv, la) = (
        q.fixed_rows::<3>(7).into_owned(),
        v.fixed_rows::<3>(6).into_owned(),
        a.fixed_rows::<3>(6).into_owned(),
    );
    let start = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..calls {
        sum += match work.as_str() {
            "rnea" => rnea(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&a),
            )
            .unwrap()[0],
            "crba" => crba(&model, &mut data, black_box(&q)).unwrap()[(0, 6)],
            "forward" => forward_dynamics(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&a),
                None,
            )
            .unwrap()[0],
            "leg_rnea" => leg_rnea(&model, leg, black_box(&lq), &lv, &la, None).unwrap()[0],
            "leg_crba" => leg_mass_matrix(&model, leg, black_box(&lq)).unwrap()[0],
            "leg_forward" => {
                leg_forward_dynamics(&model, leg, black_box(&lq), &lv, &la, None).unwrap()[0]
            }
            other => panic!("unknown work {other}"),
        };
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / calls as f64;
    println!("{work}: {ns:.0} ns per call ({sum:e})");
}
