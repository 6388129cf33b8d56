//! `walk`: the project's main program. With no arguments it simulates the paper's experiment
//! (tripod, 40 mm steps, 30 mm high, 2 s step time, 10 s on level ground) on the built-in
//! PhantomX and writes an MCAP log, a report (JSON and Markdown) and the paper's figures.
//!
//! # `walk sweep`
//!
//! `walk sweep --param step_height=0.01:0.05:5 --param step_time=1:3:5 --out sweep.csv` runs
//! the walk over a grid of its settings (the cartesian product of the `--param`s: `LO:HI:N` is
//! N evenly spaced values from LO to HI inclusive, `A,B,...` a list, as `gait=tripod,ripple`),
//! or over `--samples N [--seed S]` random points (uniform within each `LO:HI`, among each
//! list's values), on all cores. The walk's other flags and `--config FILE` set the base
//! experiment that the sweep varies (`walk sweep --engine native --duration 4 --param ...`);
//! each swept value is set as its TOML key ([`hexapod_sim::app::sweep::PARAMS`]), and every point
//! is checked as a walk's configuration is before any walk runs. It writes one CSV row per run
//! (the point, `status`, the report's figures, `error`; a walk that diverges is a row with its
//! error) and trade-off plots (`vs_<setting>.png`, `distance_vs_energy.png`) in `--plots DIR`
//! (default `<the CSV's stem>-plots` beside it). No log or report is written.

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::Parser;
use hexapod_sim::app::run::{RunConfig, RunOutcome};
use hexapod_sim::app::sweep::{self, Design, Status, Sweep};
use hexapod_sim::control::Detection;
use hexapod_sim::log::{BackgroundLog, WalkLog};
use hexapod_sim::walk::ScheduledFault;
use hexapod_sim::walk::{self, Push, rollout_keeping_partial};
use indicatif::{ProgressBar, ProgressStyle};

/// Exit code for bad input: flags, configuration, URDF, output paths.
const BAD_INPUT: u8 = 2;
/// Exit code for a simulation that failed (diverged); its log and report are written.
const FAILED: u8 = 1;
/// Exit code for a run stopped by Ctrl-C, SIGTERM or SIGHUP; its log and report are written.
const INTERRUPTED: u8 = 130;

/// Simulate a hexapod walk on Rapier and write its log, report and figures.
///
/// With no arguments: the paper's experiment (tripod, 40 mm steps, 30 mm high, 2 s step
/// time, 10 s on level ground) on the built-in PhantomX AX-12, writing walk.mcap (open it in
/// Foxglove with assets/foxglove-layout.json), walk-report/report.{json,md} and the figures
/// in walk-plots/. Settings come from the defaults, then --config FILE (TOML; see
/// --print-config for every key), then the flags. Exit codes: 0 done, 1 the simulation
/// failed (its log and report are still written), 2 bad input (nothing written), 130 stopped
/// by Ctrl-C or SIGTERM (log and report written).
///
/// `walk sweep --param NAME=LO:HI:N [--param ...]` runs the walk over a grid (or random
/// points) of its settings on all cores, writing a CSV and trade-off plots: walk sweep --help.
#[derive(Debug, Parser)]
#[command(
    name = "walk",
    version,
    allow_negative_numbers = true,
    args_conflicts_with_subcommands = true,
    disable_help_subcommand = true
)]
struct Args {
    #[command(subcommand)]
    command: Option<Commands>,
    /// Check the configuration, print it as TOML and exit.
    #[arg(long, conflicts_with = "statics")]
    print_config: bool,
    /// The MCAP log to write [default: walk.mcap].
    #[arg(long, short, value_name = "PATH")]
    output: Option<PathBuf>,
    /// Directory of the report [default: walk-report].
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Directory of the figures [default: walk-plots].
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Rate (Hz) of the log's numeric topics [default: 250].
    #[arg(long, value_name = "HZ")]
    log_rate: Option<f64>,
    /// Print the standing pose and its static joint torques, and exit.
    #[arg(long)]
    statics: bool,
    /// Also serve the log's topics over Foxglove's WebSocket protocol on 127.0.0.1 while the
    /// walk runs (open the connection in Foxglove); needs a build with the `live` feature:
    /// cargo run --release -p hexapod-sim --features live --bin walk -- --live.
    #[arg(long)]
    live: bool,
    /// Port of --live (0: any free port, printed) [default: 8765].
    #[arg(long, value_name = "PORT", requires = "live")]
    live_port: Option<u16>,
    /// Pace the walk to the wall clock (one simulated second a second) instead of running
    /// as fast as it goes, as one watching it live wants.
    #[arg(long)]
    real_time: bool,
    #[command(flatten)]
    experiment: Experiment,
    /// Samples per step time of the gait tables [default: 41].
    #[arg(long, help_heading = "Experiment")]
    samples: Option<usize>,
    /// Seed of the rough terrain [default: 0].
    #[arg(long, help_heading = "Experiment")]
    seed: Option<u64>,
}

#[derive(Debug, clap::Subcommand)]
enum Commands {
    /// Run the walk over a grid (or random points) of its settings on all cores: a CSV row
    /// per run and trade-off plots.
    ///
    /// Each --param NAME=VALUES is a swept setting: LO:HI:N gives N evenly spaced values from
    /// LO to HI inclusive, A,B,... a list (the only form for names: gait=tripod,ripple). The
    /// runs are the grid of every combination, or with --samples N, N random points (uniform
    /// within each LO:HI, among each list's values). The walk's other flags and --config FILE
    /// set the base experiment that the sweep varies (walk sweep --engine native --duration 4
    /// --param ...); here --samples and --seed are the sweep's, so the gait tables' samples
    /// and the rough terrain's seed are set with --param samples=N, --param seed=S (or
    /// --config). Every point is checked as a walk's settings are before any walk runs.
    ///
    /// NAME is a setting of the walk's configuration, as its flag (with _ for -) or its TOML
    /// key: duration, settle_time, step_length, step_height, step_time, ramp_time, samples,
    /// forward, sideways, yaw_rate, time_step, friction, slope, rough_amplitude, seed,
    /// payload (robot.payload_mass), feedforward (true,false), feedforward_feet, gait,
    /// support, terrain, engine, articulation.
    ///
    /// The CSV (--out) has the point's values, status (ok, failed, interrupted, not-run),
    /// the walk report's figures in SI units (steps, simulated_time s, distance m,
    /// planned_distance m, mean_speed m/s, peak_torque N.m, stall_torque N.m,
    /// peak_torque_over_stall, energy J, stability_margin m, stance_sum_ratio,
    /// matched_fraction, swing_force N, slip_speed m/s, min_height m, max_roll rad,
    /// max_pitch rad, events) and error; a walk that diverges is a row with its error. The
    /// plots (--plots) are vs_<NAME>.png (distance, peak torque over stall, energy and
    /// stability margin against each setting) and distance_vs_energy.png. No log or report
    /// is written. Exit codes: 0 done (failed walks included), 1 the CSV or plots could not
    /// be written, 2 bad input (nothing written), 130 stopped by Ctrl-C or SIGTERM (the CSV
    /// and plots hold the runs so far).
    #[command(allow_negative_numbers = true)]
    Sweep(SweepArgs),
    /// Print the robot as the toolkit reads it, and exit: the body link, the six legs in
    /// order with their joints' names and roles, hip positions and yaws, leg lengths, feet
    /// and how each was found, masses and repairs, extra joints held fixed, warnings; then
    /// the standing pose with its static torques and the walk fitted to the robot.
    ///
    /// walk inspect ROBOT.urdf [--foot-offset X,Y,Z] [--balance-inertia] ... (the robot
    /// flags of walk); without ROBOT.urdf, the built-in PhantomX or --config's urdf.
    #[command(allow_negative_numbers = true)]
    Inspect(InspectArgs),
}

/// `walk inspect`'s arguments.
#[derive(Debug, clap::Args)]
struct InspectArgs {
    /// The URDF to read [default: the built-in PhantomX, or --config's urdf].
    #[arg(value_name = "ROBOT.urdf")]
    robot: Option<PathBuf>,
    #[command(flatten)]
    experiment: Experiment,
}

/// `walk sweep`'s own flags, and the base experiment's.
#[derive(Debug, clap::Args)]
struct SweepArgs {
    /// A swept setting: NAME=LO:HI:N (N values from LO to HI inclusive), NAME=A,B,... (a
    /// list) or, with --samples, NAME=LO:HI; repeat for each setting.
    #[arg(long = "param", value_name = "NAME=VALUES")]
    params: Vec<String>,
    /// Run N random points instead of the grid.
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Seed of --samples' random points [default: 0].
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// The CSV to write [default: sweep.csv].
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Directory of the plots [default: <the CSV's stem>-plots beside it].
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    #[command(flatten)]
    experiment: Experiment,
}

/// The flags of the experiment, shared by `walk` and `walk sweep` (the base experiment).
#[derive(Debug, clap::Args)]
#[command(next_help_heading = "Experiment")]
struct Experiment {
    /// TOML file with the settings (flags override it).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Walking time (s) [default: 10].
    #[arg(long)]
    duration: Option<f64>,
    /// Standing time (s) before the walk, for the robot to settle on its feet [default: 0.5].
    #[arg(long)]
    settle_time: Option<f64>,
    /// The feet whose ground forces the feed-forward plans: down (in contact) or
    /// down-in-stance (in contact and in the gait's stance) [default: down].
    #[arg(long, value_name = "FEET")]
    feedforward_feet: Option<String>,
    /// Gait: tripod, ripple, wave or tetrapod [default: tripod].
    #[arg(long)]
    gait: Option<String>,
    /// Step length (m) [default: 0.04].
    #[arg(long)]
    step_length: Option<f64>,
    /// Step height (m) [default: 0.03].
    #[arg(long)]
    step_height: Option<f64>,
    /// Step time (s): one gait cycle [default: 2].
    #[arg(long)]
    step_time: Option<f64>,
    /// Stance support: paper (coxa only) or straight (feet fixed on the ground) [default:
    /// paper].
    #[arg(long)]
    support: Option<String>,
    /// Forward speed (m/s) [default: the largest the step length allows, 0.04].
    #[arg(long)]
    forward: Option<f64>,
    /// Sideways speed (m/s, left positive) [default: 0].
    #[arg(long)]
    sideways: Option<f64>,
    /// Yaw rate (rad/s, counter-clockwise positive) [default: 0].
    #[arg(long)]
    yaw_rate: Option<f64>,
    /// Time step (s) [default: 0.001].
    #[arg(long)]
    time_step: Option<f64>,
    /// Friction coefficient of foot and ground [default: 0.8].
    #[arg(long)]
    friction: Option<f64>,
    /// Terrain: flat, slope or rough [default: flat].
    #[arg(long)]
    terrain: Option<String>,
    /// Slope angle (rad, uphill along +x) for --terrain slope [default: 0.1].
    #[arg(long)]
    slope: Option<f64>,
    /// Joints: multibody (exact) or leg-multibodies (faster, impulse hips) [default:
    /// multibody].
    #[arg(long)]
    articulation: Option<String>,
    /// Engine: rapier or native (several times faster; README "Engines") [default: rapier].
    #[arg(long)]
    engine: Option<String>,
    /// A URDF of the same structure instead of the built-in PhantomX.
    #[arg(long, value_name = "PATH")]
    urdf: Option<PathBuf>,
    /// A push on the base during the walk: walk time T (s), DURATION (s) and the force FX,
    /// FY, FZ (N, world axes), at the base's origin; repeat for more pushes (added to the
    /// config's [[pushes]]).
    #[arg(long, value_name = "T,DURATION,FX,FY,FZ", value_parser = parse_push)]
    push: Vec<Push>,
    /// A fault during the walk: walk time T (s), LEG (1-6), JOINT (coxa, femur, tibia or
    /// all) and KIND (limp, stuck, lost, or weak:FRACTION of the stall torque kept), as in
    /// 3,2,femur,limp; repeat for more (added to the config's [[faults]]).
    #[arg(long, value_name = "T,LEG,JOINT,KIND", value_parser = parse_fault)]
    fault: Vec<ScheduledFault>,
    /// Walk on after a fault without re-planning the gait for the working legs ([recovery]
    /// replan = false).
    #[arg(long)]
    no_replan: bool,
    /// How a failed leg becomes known: delay (0.1 s after the fault) or tracking (from the
    /// servos' position error) [default: delay].
    #[arg(long, value_name = "HOW")]
    detection: Option<String>,
    /// A payload (kg) fixed at the body's origin [default: 0, none]; `[robot] payload_com` in
    /// the config places it elsewhere.
    #[arg(long, value_name = "KG")]
    payload: Option<f64>,
    /// The foot point of every leg (m, in its last link's URDF frame), instead of the one
    /// found in the URDF's geometry ([robot] foot_offset; [robot.feet] sets single legs).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vector, help_heading = "Robot")]
    foot_offset: Option<[f64; 3]>,
    /// Read continuous leg joints as revolute within these limits (rad) instead of refusing
    /// them ([robot] continuous_limits).
    #[arg(long, value_name = "LOWER,UPPER", value_parser = parse_range, help_heading = "Robot")]
    continuous_limits: Option<[f64; 2]>,
    /// Repair inertias that break the triangle inequality by raising their smallest moment
    /// (MuJoCo's balanceinertia; [robot.repair] balance).
    #[arg(long, help_heading = "Robot")]
    balance_inertia: bool,
    /// Raise every body's mass to at least KG (MuJoCo's boundmass).
    #[arg(long, value_name = "KG", help_heading = "Robot")]
    bound_mass: Option<f64>,
    /// Raise every body's principal moments to at least KGM2 (kg.m^2; MuJoCo's boundinertia).
    #[arg(long, value_name = "KGM2", help_heading = "Robot")]
    bound_inertia: Option<f64>,
    /// Mass properties of every body from its collision primitives at DENSITY (kg/m^3;
    /// MuJoCo's inertiafromgeom), instead of the URDF's.
    #[arg(long, value_name = "DENSITY", help_heading = "Robot")]
    inertia_from_geometry: Option<f64>,
}

impl Experiment {
    /// The defaults, then the file, then the flags.
    fn config(&self) -> Result<RunConfig, String> {
        let mut c = match &self.config {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| format!("config {}: {e}", path.display()))?;
                RunConfig::from_toml(&text)
                    .map_err(|e| format!("config {}: {e}", path.display()))?
            }
            None => RunConfig::default(),
        };
        macro_rules! set {
            ($($flag:ident => $($field:ident).+),* $(,)?) => {
                $(if let Some(value) = &self.$flag { c.$($field).+ = value.clone().into(); })*
            };
        }
        set!(
            duration => duration, settle_time => settle_time,
            feedforward_feet => feedforward_feet, gait => gait.gait, step_length => gait.step_length,
            step_height => gait.step_height, step_time => gait.step_time,
            support => gait.support,
            sideways => command.sideways, yaw_rate => command.yaw_rate,
            time_step => sim.time_step, friction => sim.friction, terrain => sim.terrain,
            slope => sim.slope, articulation => sim.articulation, engine => sim.engine,
        );
        if let Some(forward) = self.forward {
            c.command.forward = Some(forward);
        }
        if let Some(urdf) = &self.urdf {
            c.urdf = Some(urdf.clone());
        }
        if let Some(payload) = self.payload {
            c.robot.payload_mass = payload;
        }
        let robot = &mut c.robot;
        robot.foot_offset = self.foot_offset.or(robot.foot_offset);
        robot.continuous_limits = self.continuous_limits.or(robot.continuous_limits);
        robot.repair.balance |= self.balance_inertia;
        robot.repair.bound_mass = self.bound_mass.or(robot.repair.bound_mass);
        robot.repair.bound_inertia = self.bound_inertia.or(robot.repair.bound_inertia);
        robot.repair.density = self.inertia_from_geometry.or(robot.repair.density);
        c.pushes.extend_from_slice(&self.push);
        c.faults.extend_from_slice(&self.fault);
        if self.no_replan {
            c.recovery.replan = false;
        }
        if let Some(how) = &self.detection {
            c.recovery.detection = Detection::from_name(how)
                .ok_or_else(|| format!("--detection {how:?} is not one of: delay, tracking"))?;
        }
        Ok(c)
    }
}

impl Args {
    /// The defaults, then the file, then the flags.
    fn config(&self) -> Result<RunConfig, String> {
        let mut c = self.experiment.config()?;
        macro_rules! set {
            ($($flag:ident => $($field:ident).+),* $(,)?) => {
                $(if let Some(value) = &self.$flag { c.$($field).+ = value.clone().into(); })*
            };
        }
        set!(
            samples => gait.samples, seed => seed,
            output => output.log, report => output.report, plots => output.plots,
            log_rate => output.log_rate,
        );
        Ok(c)
    }
}

/// A `--fault T,LEG,JOINT,KIND`.
fn parse_fault(text: &str) -> Result<ScheduledFault, String> {
    ScheduledFault::parse(text).map_err(|e| e.to_string())
}

/// Comma-separated numbers, exactly `N` of them, named `what` in the message.
fn parse_numbers<const N: usize>(text: &str, what: &str) -> Result<[f64; N], String> {
    let numbers: Vec<f64> = text
        .split(',')
        .map(|part| part.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{e} in '{text}': {N} numbers {what} are needed"))?;
    numbers
        .try_into()
        .map_err(|n: Vec<f64>| format!("'{text}' has {} numbers: {N}, {what}, are needed", n.len()))
}

/// A `--foot-offset X,Y,Z`.
fn parse_vector(text: &str) -> Result<[f64; 3], String> {
    parse_numbers(text, "X,Y,Z (m)")
}

/// A `--continuous-limits LOWER,UPPER`.
fn parse_range(text: &str) -> Result<[f64; 2], String> {
    parse_numbers(text, "LOWER,UPPER (rad)")
}

/// A `--push T,DURATION,FX,FY,FZ`.
fn parse_push(text: &str) -> Result<Push, String> {
    let [time, duration, fx, fy, fz] = parse_numbers(text, "T,DURATION,FX,FY,FZ (s, s, N)")?;
    Ok(Push::on_base(
        time,
        duration,
        nalgebra::Vector3::new(fx, fy, fz),
    ))
}

/// Prints a line of the walk's output on stdout. A closed stdout (`walk | head -1`) stops
/// nothing: the walk, its log and its report go on, and the lines are dropped.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

/// Writes `text` to stdout as it is, dropping it if stdout is closed.
fn print_text(text: &str) {
    use std::io::Write as _;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// The port `walk --live` serves on by default (Foxglove's WebSocket default).
const LIVE_PORT: u16 = 8765;

/// Starts the live view of `log` on `port`; its address.
#[cfg(feature = "live")]
fn serve_live(log: &mut WalkLog, port: u16) -> Result<String, String> {
    log.serve_live(port).map_err(|e| e.to_string())
}

/// Without the `live` feature, `--live` is refused, saying how to build it.
#[cfg(not(feature = "live"))]
fn serve_live(_log: &mut WalkLog, _port: u16) -> Result<String, String> {
    Err(
        "--live needs the `live` feature: cargo run --release -p hexapod-sim --features live \
         --bin walk -- --live"
            .into(),
    )
}

/// `walk inspect`: the robot as read, its standing statics and its fitted walk.
fn inspect(args: &InspectArgs) -> ExitCode {
    let mut config = match args.experiment.config() {
        Ok(config) => config,
        Err(e) => return fail(e),
    };
    if let Some(path) = &args.robot {
        config.urdf = Some(path.clone());
    }
    let (robot, walk) = match config.robot().and_then(|r| Ok((r, config.walk_config()?))) {
        Ok(both) => both,
        Err(e) => return fail(e),
    };
    print_text(&robot.describe());
    print_text(&hexapod_sim::app::standing_report(&robot));
    let g = &walk.gait;
    say!(
        "walk: {} gait, step length {:.4} m, step height {:.4} m, step time {:.3} s, {} \
         support{}",
        g.gait.kind().name(),
        g.step_length,
        g.step_height,
        g.step_time,
        g.support.name(),
        match walk::check(&robot, &walk) {
            Ok(_) => String::new(),
            Err(e) => format!(" (this walk is refused: {e})"),
        }
    );
    ExitCode::SUCCESS
}

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("walk: {message}");
    ExitCode::from(BAD_INPUT)
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(args) => args,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // One line: clap's first, without its usage block.
            let text = e.to_string();
            let first = text.lines().next().unwrap_or_default();
            let help = if std::env::args_os().nth(1).is_some_and(|a| a == "sweep") {
                "walk sweep --help"
            } else {
                "walk --help"
            };
            return fail(format!(
                "{} ({help} lists the flags)",
                first.trim_start_matches("error: ")
            ));
        }
    };
    match &args.command {
        Some(Commands::Sweep(sweep_args)) => return sweep(sweep_args),
        Some(Commands::Inspect(inspect_args)) => return inspect(inspect_args),
        None => {}
    }
    let config = match args.config() {
        Ok(config) => config,
        Err(e) => return fail(e),
    };
    // Everything is checked before anything is printed or written.
    let robot = match config.robot() {
        Ok(robot) => robot,
        Err(e) => return fail(e),
    };
    if args.statics {
        print_text(&robot.describe());
        print_text(&hexapod_sim::app::standing_report(&robot));
        return ExitCode::SUCCESS;
    }
    let walk = match config.walk_config() {
        Ok(walk) => walk,
        Err(e) => return fail(e),
    };
    let command = match walk::check(&robot, &walk) {
        Ok(command) => command,
        Err(e) => return fail(e),
    };
    if args.print_config {
        print_text(&config.to_toml());
        return ExitCode::SUCCESS;
    }
    let rates = match config.check_outputs().and_then(|()| config.log_rates()) {
        Ok(rates) => rates,
        Err(e) => return fail(e),
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Without a handler Ctrl-C (or SIGTERM, SIGHUP) would kill the run and leave only the
        // partial log; it is set before the log exists.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let mut log = match WalkLog::create(&config.output.log, &robot, &config.to_json(), rates) {
        Ok(log) => log,
        Err(e) => return fail(e),
    };
    if args.live {
        match serve_live(&mut log, args.live_port.unwrap_or(LIVE_PORT)) {
            Ok(url) => say!("live: {url} (Foxglove: Open connection, Foxglove WebSocket)"),
            Err(e) => {
                log.abandon();
                return fail(e);
            }
        }
    }
    let mut log = BackgroundLog::spawn(log);

    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new((walk.duration / walk.sim.time_step).round() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {msg}").expect("the progress template is valid"),
    );
    let started = Instant::now();
    // When the walk proper starts (after the settling), for `--real-time`.
    let mut walk_started = started;
    let mut log_failed = false;
    let result = rollout_keeping_partial(&robot, &walk, |p| {
        if p.step == 1 {
            walk_started = Instant::now();
            log_failed |= !log.start(p.start);
        }
        for event in p.events {
            bar.suspend(|| say!("{event}"));
            log_failed |= !log.event(event);
        }
        if log_failed || !log.write(p.sample) {
            // The log's thread stopped on an error, which `finish` returns.
            log_failed = true;
            return ControlFlow::Break(());
        }
        if p.step % 100 == 0 || p.step == p.steps {
            let t = p.sample.sensors.time;
            bar.set_position(p.step as u64);
            bar.set_message(format!(
                "{t:.2} / {:.2} s simulated, {:.1}x real time",
                walk.duration,
                t / started.elapsed().as_secs_f64().max(1e-9)
            ));
        }
        if args.real_time {
            let ahead = p.sample.sensors.time - walk_started.elapsed().as_secs_f64();
            if ahead > 0.0 {
                std::thread::sleep(std::time::Duration::from_secs_f64(ahead));
            }
        }
        if stop.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    bar.finish_and_clear();
    let wall_time = started.elapsed().as_secs_f64();
    let (series, error) = match result {
        Ok(result) => result,
        // Refused before its first step (its memory): nothing is written.
        Err(e) => {
            log.abandon();
            return fail(e);
        }
    };
    let mut outcome = RunOutcome {
        summary: series.summary(),
        command,
        wall_time,
        interrupted: series.interrupted && !log_failed,
        error: error.map(|e| e.to_string()),
    };
    let mut status = match (&outcome.error, outcome.interrupted) {
        (Some(_), _) => FAILED,
        (None, true) => INTERRUPTED,
        (None, false) => 0,
    };
    match log.finish(&outcome.to_json()) {
        Ok(path) => say!("log: {}", path.display()),
        // The walk stopped for the log: its error is the run's, in the report too.
        Err(e) if log_failed => {
            outcome.error = Some(format!("the log stopped the walk: {e}"));
            status = FAILED;
        }
        Err(e) => {
            eprintln!("walk: {e}");
            status = FAILED;
        }
    }
    match outcome.write(&config.output.report) {
        Ok([json, md]) => say!("report: {} and {}", json.display(), md.display()),
        Err(e) => {
            eprintln!("walk: report {}: {e}", config.output.report.display());
            status = FAILED;
        }
    }
    match hexapod_sim::app::plots::write_figures(&series, &config.output.plots) {
        Ok(figures) => say!(
            "figures: {} in {}",
            figures.len(),
            config.output.plots.display()
        ),
        Err(e) => {
            eprintln!("walk: {e}");
            status = FAILED;
        }
    }
    say!("\n{}", outcome.summary.table());
    say!(
        "wall time {wall_time:.2} s for {:.2} s walked ({:.1}x real time)",
        outcome.summary.duration,
        outcome.real_time_factor()
    );
    if let Some(error) = &outcome.error {
        eprintln!("walk: {error}");
    }
    if outcome.interrupted {
        eprintln!(
            "walk: stopped by a signal (Ctrl-C or SIGTERM); the log and report hold the walk so far"
        );
    }
    ExitCode::from(status)
}

/// `walk sweep`: checks everything (flags, the base experiment, every point, the outputs)
/// before any walk runs, runs the walks on all cores with a progress bar on a terminal, and
/// writes the CSV and the plots.
fn sweep(args: &SweepArgs) -> ExitCode {
    let base = match args.experiment.config() {
        Ok(base) => base,
        Err(e) => return fail(e),
    };
    let design = match (args.samples, args.seed) {
        (Some(samples), seed) => Design::Random {
            samples,
            seed: seed.unwrap_or(0),
        },
        (None, Some(_)) => {
            return fail(
                "--seed seeds the random points of --samples N; the rough terrain's seed is \
                 --param seed=S",
            );
        }
        (None, None) => Design::Grid,
    };
    let axes = match sweep::parse_params(&args.params) {
        Ok(axes) => axes,
        Err(e) => return fail(e),
    };
    let csv = args.out.clone().unwrap_or_else(|| "sweep.csv".into());
    let plots = args
        .plots
        .clone()
        .unwrap_or_else(|| sweep::default_plots_dir(&csv));
    let sweep = match Sweep::new(&base, axes, design)
        .and_then(|s| sweep::check_outputs(&csv, &plots).map(|()| s))
    {
        Ok(sweep) => sweep,
        Err(e) => return fail(e),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let shape = match design {
        Design::Grid => sweep
            .axes
            .iter()
            .map(|a| {
                let n = a.grid_values().map_or(0, |v| v.len());
                format!("{} ({n})", a.param.name)
            })
            .collect::<Vec<_>>()
            .join(" x "),
        Design::Random { samples, seed } => {
            let names: Vec<&str> = sweep.axes.iter().map(|a| a.param.name).collect();
            format!(
                "{samples} random points of {} (seed {seed})",
                names.join(", ")
            )
        }
    };
    say!(
        "sweep: {} runs, {shape}, on {} threads",
        sweep.len(),
        cores.min(sweep.len())
    );
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(sweep.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} ({eta} left) {msg}")
            .expect("the progress template is valid"),
    );
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let started = Instant::now();
    let outcomes = sweep.run(&stop, |outcome| {
        if outcome.status == Status::Failed {
            let n = failed.fetch_add(1, Ordering::Relaxed) + 1;
            bar.set_message(format!("{n} failed"));
        }
        bar.inc(1);
    });
    bar.finish_and_clear();
    let wall_time = started.elapsed().as_secs_f64();
    let count = |status| outcomes.iter().filter(|o| o.status == status).count();
    let mut status = 0;
    match sweep::write_csv(&csv, &sweep.axes, &sweep.points, &outcomes) {
        Ok(()) => say!("rows: {}", csv.display()),
        Err(e) => {
            eprintln!("walk: {}: {e}", csv.display());
            status = FAILED;
        }
    }
    match sweep::write_plots(&plots, &sweep.axes, &sweep.points, &outcomes) {
        Ok(figures) => say!("plots: {} in {}", figures.len(), plots.display()),
        Err(e) => {
            eprintln!("walk: {e}");
            status = FAILED;
        }
    }
    say!(
        "sweep: {} runs in {wall_time:.2} s: {} ok, {} failed{}",
        outcomes.len(),
        count(Status::Ok),
        count(Status::Failed),
        match count(Status::Interrupted) + count(Status::NotRun) {
            0 => String::new(),
            n => format!(", {n} stopped"),
        }
    );
    if stop.load(Ordering::SeqCst) {
        eprintln!(
            "walk: stopped by a signal (Ctrl-C or SIGTERM); the CSV holds the runs so far \
             (status interrupted or not-run for the others)"
        );
        if status == 0 {
            status = INTERRUPTED;
        }
    }
    ExitCode::from(status)
}
