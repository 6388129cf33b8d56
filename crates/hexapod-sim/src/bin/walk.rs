//! `walk`: the project's main program. Until the simulation lands it loads the robot (the
//! built-in PhantomX, or `--urdf PATH`) and prints its standing pose, a kinematics summary and
//! the static joint torques on six feet and on a tripod.

use std::process::ExitCode;

use hexapod_kin::Robot;

const USAGE: &str = "usage: walk [--urdf PATH]\n\n\
    Loads the hexapod (the built-in PhantomX AX-12 of assets/phantomx.urdf, or the URDF at PATH)\n\
    and prints its standing pose, a kinematics summary and the static joint torques.";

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
    ExitCode::SUCCESS
}
