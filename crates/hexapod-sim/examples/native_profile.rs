//! The paper's walk (10 s of 1 ms steps, no feed-forward or cross-checks, as the benchmark's
//! `native_sim_alone`) on the native engine, three times: the wall time per step and how many
//! Newton iterations the contact solves took. Under `perf` it gives the per-phase profile of a
//! step that BENCHMARKS.md records:
//!
//! ```sh
//! cargo build --release -p hexapod-sim --example native_profile
//! perf record --call-graph dwarf -F 2000 -o /tmp/native.perf target/release/examples/native_profile
//! perf report -i /tmp/native.perf --children --stdio
//! ```
//!
//! `native_profile rough` walks on the benchmark's rough ground instead; a number, as in
//! `native_profile 1e-6`, sets stiction's regularization (`ContactModel`).

use hexapod_kin::{GaitParams, GaitPlanner, GaitSample, Robot, WalkCommand};
use hexapod_sim::{Engine, SimConfig, SimError, Simulation, Terrain};

fn main() -> Result<(), SimError> {
    let robot = Robot::phantomx();
    let mut config = SimConfig {
        engine: Engine::Native,
        ..SimConfig::default()
    };
    for arg in std::env::args().skip(1) {
        if arg == "rough" {
            config.terrain = Terrain::Rough {
                amplitude: 0.005,
                cell: 0.05,
                size: 4.0,
                seed: 0,
            };
        } else if let Ok(sigma) = arg.parse() {
            config.contact.friction_regularization = sigma;
        } else {
            return Err(SimError::Config(format!(
                "native_profile takes 'rough' and a stiction regularization, not '{arg}'"
            )));
        }
    }
    let steps = 10_000;
    for _ in 0..3 {
        let mut sim = Simulation::new(&robot, config)?;
        let planner = GaitPlanner::new(&robot, GaitParams::paper())?;
        let mut state = planner.standing();
        let mut plan = GaitSample::default();
        planner.evaluate(&state, &mut plan)?;
        planner.set_command(
            &mut state,
            WalkCommand::forward(planner.max_forward_speed()),
        )?;
        // Steps that took 0, 1, ... 9 and 10 or more Newton iterations.
        let mut iterations = [0usize; 11];
        let start = std::time::Instant::now();
        for step in 1..=steps {
            let lag = step as f64 * config.time_step - state.time();
            planner.advance(&mut state, lag)?;
            planner.evaluate(&state, &mut plan)?;
            sim.step(&plan.q, None)?;
            iterations[sim.contact_iterations().unwrap_or(0).min(10)] += 1;
        }
        let elapsed = start.elapsed();
        println!(
            "{:.2} us per step ({:.0} steps/s); steps by Newton iterations 0, 1, .. 10+: {iterations:?}",
            elapsed.as_secs_f64() * 1e6 / steps as f64,
            steps as f64 / elapsed.as_secs_f64()
        );
    }
    Ok(())
}
