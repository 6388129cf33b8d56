//! Criterion benchmarks of the floating-base dynamics (see BENCHMARKS.md):
//! `cargo bench -p hexapod-dyn --bench dynamics`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexapod_dyn::{
    DynData, DynModel, Tangent, crba, forward_dynamics, leg_forward_dynamics, leg_mass_matrix,
    leg_rnea, rnea,
};
use hexapod_kin::{JointVector, LegId, Robot};
use nalgebra::{UnitQuaternion, Vector3};

fn benches(c: &mut Criterion) {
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
    c.bench_function("rnea_floating_base", |b| {
        b.iter(|| {
            *rnea(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&a),
            )
            .unwrap()
        })
    });
    c.bench_function("crba_floating_base", |b| {
        b.iter(|| *crba(&model, &mut data, black_box(&q)).unwrap())
    });
    c.bench_function("forward_dynamics_floating_base", |b| {
        b.iter(|| {
            *forward_dynamics(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&a),
                None,
            )
            .unwrap()
        })
    });
    let leg = LegId::LeftFront;
    let (lq, lv, la) = (
        q.fixed_rows::<3>(7).into_owned(),
        v.fixed_rows::<3>(6).into_owned(),
        a.fixed_rows::<3>(6).into_owned(),
    );
    c.bench_function("rnea_one_leg", |b| {
        b.iter(|| {
            leg_rnea(
                &model,
                leg,
                black_box(&lq),
                black_box(&lv),
                black_box(&la),
                None,
            )
            .unwrap()
        })
    });
    c.bench_function("crba_one_leg", |b| {
        b.iter(|| leg_mass_matrix(&model, leg, black_box(&lq)).unwrap())
    });
    c.bench_function("forward_dynamics_one_leg", |b| {
        b.iter(|| {
            leg_forward_dynamics(
                &model,
                leg,
                black_box(&lq),
                black_box(&lv),
                black_box(&la),
                None,
            )
            .unwrap()
        })
    });
}

criterion_group!(dynamics, benches);
criterion_main!(dynamics);
