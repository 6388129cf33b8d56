//! `walk`: the project's main program. It loads the robot (the built-in PhantomX, or
//! `--urdf PATH`), prints its standing pose and static joint torques, then simulates the
//! paper's experiment (tripod, 40 mm step, 30 mm height, 2 s step time, 10 s on level ground)
//! on Rapier and prints the walk's figures of merit.

use std::io::Write;
use std::ops::ControlFlow;
use std::process::ExitCode;
use std::time::Instant;

use hexapod_kin::Robot;
use hexapod_sim::rollout::{WalkConfig, rollout};

const USAGE: &str = "usage: walk [--urdf PATH]\n\n\
    Loads the hexapod (the built-in PhantomX AX-12 of assets/phantomx.urdf, or the URDF at PATH),\n\
    prints its standing pose, a kinematics summary and the static joint torques, then simulates\n\
    the paper's 10 s tripod walk on Rapier and prints its contact forces, torques and\n\
    cross-checks.\n\n\
    Exit codes: 0 success, 2 bad input, 1 the simulation failed.";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robot = match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        [] => Robot::phantomx(),
        ["--help" | "-h"] => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        ["--urdf", path] => match Robot::from_urdf_file(path) {
            Ok(robot) => robot,
            Err(e) => {
                eprintln!("walk: {e}");
                return ExitCode::from(2);
            }
        },
        _ => {
            eprintln!("walk: unexpected arguments {args:?}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    print!("{}", hexapod_sim::standing_report(&robot));

    let config = WalkConfig::paper();
    let started = Instant::now();
    let mut shown = usize::MAX;
    let result = rollout(&robot, &config, |p| {
        // Progress on stderr, every tenth of the walk.
        let tenth = 10 * p.step / p.steps.max(1);
        if tenth != shown {
            shown = tenth;
            let elapsed = started.elapsed().as_secs_f64();
            eprint!(
                "\rsimulating: {:5.2} s of {:.2} s, {:.1}x real time ",
                p.sample.sensors.time,
                config.duration,
                p.sample.sensors.time / elapsed.max(1e-9)
            );
            let _ = std::io::stderr().flush();
        }
        ControlFlow::Continue(())
    });
    eprintln!();
    let series = match result {
        Ok(series) => series,
        Err(e @ hexapod_sim::SimError::Diverged { .. }) => {
            eprintln!("walk: {e}");
            return ExitCode::from(1);
        }
        Err(e) => {
            eprintln!("walk: {e}");
            return ExitCode::from(2);
        }
    };
    let wall = started.elapsed().as_secs_f64();
    println!("\n{}", series.summary().table());
    println!(
        "wall time {wall:.2} s for {:.1} s simulated ({:.1}x real time, {:.0} steps/s with settling and cross-checks)",
        config.settle_time + config.duration,
        (config.settle_time + config.duration) / wall,
        (config.settle_time + config.duration) / config.sim.time_step / wall
    );
    ExitCode::SUCCESS
}
