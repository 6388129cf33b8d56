//! The warm Clarabel solve of the six-foot accelerating instance of `benches/distribution.rs`
//! under each Clarabel setting that `DistributorSettings` exposes: iterations and the median
//! of 3000 warm solves (BENCHMARKS.md, "What was tried").
//!
//! `cargo run --release -p hexapod-dyn --example clarabel_settings`

use std::hint::black_box;
use std::time::Instant;

use hexapod_dyn::{DistributorSettings, ForceDistributor, ForceRequest, FrictionModel};
use hexapod_kin::{BodyPose, Robot};
use nalgebra::Vector3;

/// Warm solves timed per setting.
const SOLVES: usize = 3000;

fn main() {
    let robot = Robot::phantomx();
    let pose = BodyPose::from_rpy(Vector3::new(0.0, 0.0, 0.15), 0.0, 0.0, 0.0);
    let mut request =
        ForceRequest::from_robot(&robot, &robot.standing_pose(), &pose, [true; 6], 0.6);
    request.com_acceleration = Vector3::new(4.0, 1.0, 0.0);
    let clarabel = DistributorSettings {
        fast_path: false,
        active_set: false,
        ..Default::default()
    };
    let settings = [
        ("the defaults", clarabel.clone()),
        (
            "no f_min rows",
            DistributorSettings {
                min_normal_force_rows: false,
                ..clarabel.clone()
            },
        ),
        (
            "tolerance 1e-7",
            DistributorSettings {
                tolerance: 1e-7,
                ..clarabel.clone()
            },
        ),
        (
            "tolerance 1e-6",
            DistributorSettings {
                tolerance: 1e-6,
                ..clarabel.clone()
            },
        ),
        (
            "no f_min rows, tolerance 1e-6",
            DistributorSettings {
                min_normal_force_rows: false,
                tolerance: 1e-6,
                ..clarabel.clone()
            },
        ),
        (
            "equilibration on",
            DistributorSettings {
                equilibrate: true,
                ..clarabel.clone()
            },
        ),
        (
            "pyramids",
            DistributorSettings {
                friction: FrictionModel::Pyramid,
                ..clarabel
            },
        ),
    ];
    println!("| Clarabel setting | iterations | median |\n|---|---:|---:|");
    for (name, settings) in settings {
        let mut distributor = ForceDistributor::new(settings).expect("valid settings");
        let first = distributor.solve(&request).expect("a valid request");
        assert!(first.is_solved(), "{name}: {:?}", first.status);
        let mut times: Vec<f64> = (0..SOLVES)
            .map(|_| {
                let start = Instant::now();
                black_box(
                    distributor
                        .solve(black_box(&request))
                        .expect("a valid request"),
                );
                start.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "| {name} | {} | {:.1} us |",
            first.iterations,
            times[SOLVES / 2]
        );
    }
}
