//! Criterion benchmarks of the gait planner's hot paths: all 18 joint targets with rates and
//! accelerations at one instant (the bar: under 1 us), a 1 ms controller tick, the
//! stability margin and the paper's 41-sample table. `cargo bench -p hexapod-kin --bench gait`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hexapod_kin::{Gait, GaitParams, GaitPlanner, GaitSample, Robot, SupportMode, WalkCommand};

fn benches(c: &mut Criterion) {
    let robot = Robot::phantomx();
    for support in [SupportMode::Straight, SupportMode::Paper] {
        let params = GaitParams {
            support,
            ..GaitParams::paper()
        };
        let planner = GaitPlanner::new(&robot, params).unwrap();
        let command = WalkCommand::new(0.6 * planner.max_forward_speed(), 0.005, 0.05);
        // A state mid-walk, with legs in swing and in stance, reached by stepping.
        let mut state = planner.standing();
        planner.set_command(&mut state, command).unwrap();
        for _ in 0..3_370 {
            planner.advance(&mut state, 1e-3).unwrap();
        }
        let mut sample = GaitSample::default();
        let name = format!("{support:?}").to_lowercase();

        c.bench_function(&format!("gait_evaluate_18_joints_{name}"), |b| {
            b.iter(|| {
                planner.evaluate(black_box(&state), &mut sample).unwrap();
                black_box(&sample.ddq);
            })
        });
        c.bench_function(&format!("gait_evaluate_steady_closed_form_{name}"), |b| {
            b.iter(|| {
                planner
                    .evaluate_steady(black_box(command), black_box(3.37), &mut sample)
                    .unwrap();
                black_box(&sample.ddq);
            })
        });
        c.bench_function(&format!("gait_tick_advance_1ms_and_evaluate_{name}"), |b| {
            let mut tick = state;
            b.iter(|| {
                planner.advance(&mut tick, black_box(1e-3)).unwrap();
                planner.evaluate(&tick, &mut sample).unwrap();
                black_box(&sample.ddq);
            })
        });
    }
    let planner = GaitPlanner::new(&robot, GaitParams::paper()).unwrap();
    let command = WalkCommand::forward(planner.max_forward_speed());
    let mut sample = GaitSample::default();
    planner.evaluate_steady(command, 0.7, &mut sample).unwrap();
    c.bench_function("gait_stability_margin", |b| {
        b.iter(|| planner.stability_margin(black_box(&sample)))
    });
    c.bench_function("gait_cycle_table_41_samples_paper", |b| {
        b.iter(|| planner.cycle_table(black_box(command)).unwrap())
    });
    let wave = GaitPlanner::new(
        &robot,
        GaitParams {
            gait: Gait::wave(),
            ..GaitParams::paper()
        },
    )
    .unwrap();
    c.bench_function("gait_planner_new_with_envelope_check", |b| {
        b.iter(|| GaitPlanner::new(black_box(&robot), *wave.params()).unwrap())
    });
}

criterion_group!(gait, benches);
criterion_main!(gait);
