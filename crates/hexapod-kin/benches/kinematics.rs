//! Criterion benchmarks of the kinematics hot paths (see BENCHMARKS.md):
//! `cargo bench -p hexapod-kin --bench kinematics`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexapod_kin::{BodyPose, Frame, JointVector, LegId, Robot};
use nalgebra::Vector3;

/// The standing pose with every joint moved a little, so no leg sits on a special value.
fn working_pose(robot: &Robot) -> JointVector {
    robot.standing_pose() + JointVector::from_fn(|i, _| 0.05 * ((i as f64) * 0.7).sin())
}

fn benches(c: &mut Criterion) {
    let robot = Robot::phantomx();
    let q = working_pose(&robot);
    let feet_body = robot.feet_positions(&q, Frame::Body);
    let pose = BodyPose::from_rpy(Vector3::new(0.01, -0.02, 0.14), 0.05, -0.04, 0.3);
    let feet_world = robot.feet_positions(&q, Frame::World(&pose));

    c.bench_function("ik_six_legs_body_frame", |b| {
        b.iter(|| robot.ik(black_box(&feet_body), Frame::Body).unwrap())
    });
    c.bench_function("ik_six_legs_one_at_a_time_scalar", |b| {
        b.iter(|| {
            let feet = black_box(&feet_body);
            LegId::ALL.map(|leg| robot.leg_ik(leg, &feet[leg.index()], Frame::Body).unwrap())
        })
    });
    c.bench_function("fk_and_jacobians_six_legs_body_frame", |b| {
        b.iter(|| {
            let q = black_box(&q);
            LegId::ALL.map(|leg| {
                let leg_q = q.fixed_rows::<3>(3 * leg.index()).into_owned();
                robot.leg_fk_and_jacobian(leg, &leg_q, Frame::Body)
            })
        })
    });
    c.bench_function("body_ik_six_legs", |b| {
        b.iter(|| {
            robot
                .body_ik(black_box(&pose), black_box(&feet_world))
                .unwrap()
        })
    });

    // Batch of 100 000 configurations (600 000 leg solves), as the Python batch call runs it.
    let rows = 100_000;
    let targets: Vec<[f64; 3]> = (0..rows)
        .flat_map(|r| {
            let q =
                working_pose(&robot) + JointVector::from_element(0.1 * ((r as f64) * 0.013).sin());
            robot.feet_positions(&q, Frame::Body).map(Into::into)
        })
        .collect();
    let mut out = vec![[0.0; 3]; targets.len()];
    let mut group = c.benchmark_group("batch");
    group.sample_size(20);
    group.bench_function("ik_batch_100k_rows_of_six_legs", |b| {
        b.iter(|| {
            robot
                .ik_batch(black_box(&targets), Frame::Body, &mut out)
                .unwrap()
        })
    });
    let one_leg: Vec<[f64; 3]> = targets.iter().step_by(6).copied().collect();
    let mut one_leg_out = vec![[0.0; 3]; one_leg.len()];
    group.bench_function("leg_ik_batch_100k_targets_of_leg_1", |b| {
        b.iter(|| {
            robot
                .leg_ik_batch(
                    LegId::LeftFront,
                    black_box(&one_leg),
                    Frame::Body,
                    &mut one_leg_out,
                )
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(kinematics, benches);
criterion_main!(kinematics);
