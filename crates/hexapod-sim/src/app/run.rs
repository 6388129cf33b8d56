//! A walk as a user configures it: the TOML file (and `walk`'s flags) in one struct,
//! turned into a checked [`WalkConfig`], and the report of a finished walk as JSON and
//! Markdown.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hexapod_kin::{
    Gait, GaitKind, GaitParams, LegId, LoadOptions, MassRepair, Robot, SupportMode, WalkCommand,
};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::control::FeedforwardFeet;
use crate::control::{Recovery, WalkEvent};
use crate::engine::{Articulation, ContactModel, Engine, SimConfig, SimError, Terrain};
use crate::log::LogRates;
use crate::walk::ScheduledFault;
use crate::walk::{Push, WalkConfig, WalkSummary};

/// The gait section of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitSection {
    /// `tripod`, `ripple`, `wave` or `tetrapod`.
    pub gait: String,
    /// Step length (m); absent: fitted to the robot ([`GaitParams::for_robot`], the paper's
    /// 0.04 for the PhantomX).
    pub step_length: Option<f64>,
    /// Step height (m); absent: fitted to the robot (0.03 for the PhantomX).
    pub step_height: Option<f64>,
    /// Step time (s): one gait cycle; absent: fitted to the robot (2 for the PhantomX).
    pub step_time: Option<f64>,
    /// Samples per step time of the gait tables.
    pub samples: usize,
    /// Stance support: `paper` (coxa only, as the paper) or `straight` (feet fixed); absent:
    /// the robot's fitted walk's (`paper` for the PhantomX, `straight` for others).
    pub support: Option<String>,
    /// Time (s) over which a new command is blended in; absent: one step time.
    pub ramp_time: Option<f64>,
}

impl Default for GaitSection {
    fn default() -> Self {
        let p = GaitParams::paper();
        Self {
            gait: p.gait.kind().name().into(),
            step_length: None,
            step_height: None,
            step_time: None,
            samples: p.samples,
            support: None,
            ramp_time: None,
        }
    }
}

/// The command section of a run: the body's velocity in its own frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct CommandSection {
    /// Forward speed (m/s); absent: the largest the step length allows when `sideways` and
    /// `yaw_rate` are zero too, else zero (a sideways walk or a turn on the spot).
    pub forward: Option<f64>,
    /// Sideways speed (m/s, left positive).
    pub sideways: f64,
    /// Yaw rate (rad/s, counter-clockwise positive).
    pub yaw_rate: f64,
}

impl CommandSection {
    /// The walk's command: `None` (straight ahead at the largest speed) when nothing is set,
    /// else the velocity given, an absent `forward` being zero.
    pub fn walk_command(&self) -> Option<WalkCommand> {
        match *self {
            CommandSection {
                forward: None,
                sideways: 0.0,
                yaw_rate: 0.0,
            } => None,
            CommandSection {
                forward,
                sideways,
                yaw_rate,
            } => Some(WalkCommand::new(forward.unwrap_or(0.0), sideways, yaw_rate)),
        }
    }
}

/// The world section of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSection {
    /// Time step (s).
    pub time_step: f64,
    /// Friction coefficient of foot and ground.
    pub friction: f64,
    /// Restitution of foot and ground.
    pub restitution: f64,
    /// PGS iterations per step.
    pub solver_iterations: usize,
    /// `multibody` (exact joints) or `leg-multibodies` (faster, impulse hips), for Rapier.
    pub articulation: String,
    /// `rapier` or `native`: the engine that steps the world.
    pub engine: String,
    /// The native engine's contact model (`[sim.contact]`).
    pub contact: ContactModel,
    /// `flat`, `slope` or `rough`.
    pub terrain: String,
    /// Slope angle (rad), for `terrain = "slope"`.
    pub slope: f64,
    /// Largest height (m) of the rough terrain.
    pub rough_amplitude: f64,
    /// Grid spacing (m) of the rough terrain.
    pub rough_cell: f64,
    /// Side (m) of the rough terrain.
    pub rough_size: f64,
}

impl Default for SimSection {
    fn default() -> Self {
        let s = SimConfig::default();
        Self {
            time_step: s.time_step,
            friction: s.friction,
            restitution: s.restitution,
            solver_iterations: s.solver_iterations,
            articulation: Articulation::default().name().into(),
            engine: Engine::default().name().into(),
            contact: ContactModel::default(),
            terrain: Terrain::Flat.kind().into(),
            slope: 0.1,
            rough_amplitude: 0.005,
            rough_cell: 0.05,
            rough_size: 4.0,
        }
    }
}

/// The output section of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSection {
    /// The MCAP log.
    pub log: PathBuf,
    /// Directory of the report (`report.json`, `report.md`).
    pub report: PathBuf,
    /// Directory of the figures.
    pub plots: PathBuf,
    /// Rate (Hz) of the numeric topics in the log (joints, forces, base, gait).
    pub log_rate: f64,
    /// Rate (Hz) of `/tf` and the scene in the log.
    pub scene_rate: f64,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self {
            log: "walk.mcap".into(),
            report: "walk-report".into(),
            plots: "walk-plots".into(),
            log_rate: 250.0,
            scene_rate: 50.0,
        }
    }
}

/// The robot section of a run: how the URDF `urdf` is read (its feet, continuous joints and
/// mass repairs: [`LoadOptions`]) and changes to the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct RobotSection {
    /// Mass (kg, >= 0; 0: none) of a payload fixed to the body ([`Robot::with_payload`]).
    pub payload_mass: f64,
    /// Where the payload's centre of mass is (m, body frame).
    pub payload_com: [f64; 3],
    /// The foot point of every leg (m, in its last link's URDF frame), instead of the one
    /// found in the geometry ([`LoadOptions::foot_offset`]).
    pub foot_offset: Option<[f64; 3]>,
    /// Foot points of single legs by their last link's name ([`LoadOptions::feet`]).
    pub feet: BTreeMap<String, [f64; 3]>,
    /// Limits (rad) to read continuous leg joints with ([`LoadOptions::continuous_limits`]).
    pub continuous_limits: Option<[f64; 2]>,
    /// Mass repairs (`[robot.repair]`: `balance`, `bound_mass`, `bound_inertia`, `density`).
    pub repair: MassRepair,
}

impl RobotSection {
    /// How the URDF is read.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            foot_offset: self.foot_offset,
            feet: self.feet.clone(),
            continuous_limits: self.continuous_limits,
            repair: self.repair.clone(),
        }
    }

    /// `robot` with this section's payload; unchanged without one (mass 0 and centre at the
    /// origin). The one place a payload is applied: `walk`'s config, `rollout`'s and a
    /// batch world's keywords. A centre without a mass is refused, not ignored.
    pub fn apply(&self, robot: Robot) -> Result<Robot, SimError> {
        if self.payload_mass == 0.0 && self.payload_com == [0.0; 3] {
            return Ok(robot);
        }
        robot
            .with_payload(self.payload_mass, &self.payload_com.into())
            .map_err(SimError::Robot)
    }
}

/// A whole run, as the TOML file has it (every field optional: the defaults are the paper's
/// experiment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Walking time (s).
    pub duration: f64,
    /// Standing time before the walk (s).
    pub settle_time: f64,
    /// Newton-Euler feed-forward on the servos.
    pub feedforward: bool,
    /// The feet whose forces the feed-forward plans: a [`FeedforwardFeet::name`].
    pub feedforward_feet: String,
    /// Distributor and Newton-Euler cross-checks every step.
    pub cross_checks: bool,
    /// Seed of the rough terrain.
    pub seed: u64,
    /// A URDF to load instead of the built-in PhantomX.
    pub urdf: Option<PathBuf>,
    /// Changes to the robot (`[robot]`).
    pub robot: RobotSection,
    /// Pushes during the walk (`[[pushes]]` tables: `time`, `duration`, `force`, and
    /// optionally `body`, `point`).
    pub pushes: Vec<Push>,
    /// Faults during the walk (`[[faults]]` tables: `time`, `leg`, `joint`, `kind`, and
    /// `fraction` for a weak servo; [`crate::engine::health`]).
    pub faults: Vec<ScheduledFault>,
    /// How the walk answers faults (`[recovery]`).
    pub recovery: Recovery,
    /// The gait.
    pub gait: GaitSection,
    /// The command.
    pub command: CommandSection,
    /// The world.
    pub sim: SimSection,
    /// Where results go.
    pub output: OutputSection,
}

impl Default for RunConfig {
    fn default() -> Self {
        let w = WalkConfig::paper();
        Self {
            duration: w.duration,
            settle_time: w.settle_time,
            feedforward: w.feedforward,
            feedforward_feet: w.feedforward_feet.name().into(),
            cross_checks: w.cross_checks,
            seed: 0,
            urdf: None,
            robot: RobotSection::default(),
            pushes: Vec::new(),
            faults: Vec::new(),
            recovery: Recovery::default(),
            gait: GaitSection::default(),
            command: CommandSection::default(),
            sim: SimSection::default(),
            output: OutputSection::default(),
        }
    }
}

/// A setting that names no known choice.
fn unknown(name: &'static str, value: &str, allowed: &str) -> SimError {
    SimError::UnknownChoice {
        name,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// `Ok` if a file can be made in the directory `dir` (tried with a probe file, removed at
/// once: permission bits do not tell, for root or on read-only mounts), else the OS's reason.
fn writable(dir: &Path) -> Result<(), String> {
    let probe = dir.join(format!(".walk-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(file) => {
            drop(file);
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(format!(
            "cannot be written: {} refuses new files ({e})",
            dir.display()
        )),
    }
}

/// A TOML error as one line: `line L, column C: message` (the message's own lines joined).
fn one_line_toml_error(text: &str, error: &toml::de::Error) -> String {
    let message = error
        .message()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let Some(span) = error.span() else {
        return message;
    };
    let before = text.get(..span.start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    format!("line {line}, column {column}: {message}")
}

impl RunConfig {
    /// Reads a TOML file; unknown keys are errors. An error is one line: where (line and
    /// column, 1-based) and what, for example `line 2, column 13: invalid type: string "a",
    /// expected f64`.
    pub fn from_toml(text: &str) -> Result<RunConfig, SimError> {
        toml::from_str(text).map_err(|e| SimError::Config(one_line_toml_error(text, &e)))
    }

    /// This configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a run configuration serializes")
    }

    /// This configuration as JSON (for the log's metadata).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("a run configuration serializes")
    }

    /// The robot: the URDF at `urdf`, or the built-in PhantomX.
    pub fn robot(&self) -> Result<Robot, SimError> {
        let options = self.robot.load_options();
        let robot = match &self.urdf {
            Some(path) => Robot::from_urdf_file_with(path, &options)?,
            None if options == LoadOptions::default() => Robot::phantomx(),
            None => Robot::from_urdf_str_with(Robot::phantomx().urdf(), &options)?,
        };
        self.robot.apply(robot)
    }

    /// The log's rates ([`LogRates::from_hz`] of `[output] log_rate` and `scene_rate` at the
    /// time step).
    pub fn log_rates(&self) -> Result<LogRates, SimError> {
        LogRates::from_hz(
            self.sim.time_step,
            self.output.log_rate,
            self.output.scene_rate,
        )
    }

    /// Checks, before a walk runs and without writing anything that stays, that its outputs
    /// can be written: `[output] log` a file (not empty, not a directory, nor the report's or
    /// figures' directory) in an existing writable directory; `report` and `plots`
    /// directories, existing or to be made inside a writable one.
    pub fn check_outputs(&self) -> Result<(), SimError> {
        let out = &self.output;
        let bad = |setting, path: &Path, reason: &str| SimError::BadOutput {
            setting,
            path: path.to_path_buf(),
            reason: reason.to_string(),
        };
        let paths = [
            ("output.log", &out.log),
            ("output.report", &out.report),
            ("output.plots", &out.plots),
        ];
        for (setting, path) in paths {
            if path.as_os_str().is_empty() {
                return Err(bad(setting, path, "is empty: a path is needed"));
            }
        }
        let log = &out.log;
        if log.is_dir() || log.file_name().is_none() {
            return Err(bad("output.log", log, "is a directory: the log is a file"));
        }
        let log_dir = match log.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        if !log_dir.is_dir() {
            return Err(bad(
                "output.log",
                log,
                "is in no existing directory: the log's directory must exist",
            ));
        }
        writable(log_dir).map_err(|e| bad("output.log", log, &e))?;
        let same = |a: &Path, b: &Path| match (std::path::absolute(a), std::path::absolute(b)) {
            (Ok(a), Ok(b)) => a == b,
            _ => a == b,
        };
        for (setting, dir) in &paths[1..] {
            if same(dir, log) {
                return Err(bad(
                    setting,
                    dir,
                    "is the log's path too: give each its own",
                ));
            }
            if dir.exists() && !dir.is_dir() {
                return Err(bad(setting, dir, "is a file: it must be a directory"));
            }
            // The directory itself if it exists, else the nearest one above it to make it in.
            let absolute =
                std::path::absolute(dir).map_err(|e| bad(setting, dir, &e.to_string()))?;
            let existing = absolute
                .ancestors()
                .find(|p| p.exists())
                .unwrap_or(Path::new("/"));
            if !existing.is_dir() {
                return Err(bad(
                    setting,
                    dir,
                    &format!("cannot be made: {} is a file", existing.display()),
                ));
            }
            writable(existing).map_err(|e| bad(setting, dir, &e))?;
        }
        Ok(())
    }

    /// The walk this configures; the names and ranges of every setting are checked (the
    /// values' physical ranges again by [`crate::walk::check`]), the log's rates too. The
    /// gait settings left out are the robot's fitted walk's ([`GaitParams::for_robot`]), so
    /// the robot is read ([`RunConfig::robot`]).
    pub fn walk_config(&self) -> Result<WalkConfig, SimError> {
        self.log_rates()?;
        let fitted = GaitParams::for_robot(&self.robot()?);
        let gait = GaitKind::from_name(&self.gait.gait)
            .and_then(Gait::of_kind)
            .ok_or_else(|| {
                unknown(
                    "gait.gait",
                    &self.gait.gait,
                    &GaitKind::ALL.map(GaitKind::name).join(", "),
                )
            })?;
        let support = match &self.gait.support {
            None => fitted.support,
            Some(name) => SupportMode::from_name(name).ok_or_else(|| {
                unknown(
                    "gait.support",
                    name,
                    &SupportMode::ALL.map(SupportMode::name).join(", "),
                )
            })?,
        };
        let step_time = self.gait.step_time.unwrap_or(fitted.step_time);
        let articulation = Articulation::from_name(&self.sim.articulation).ok_or_else(|| {
            unknown(
                "sim.articulation",
                &self.sim.articulation,
                &Articulation::ALL.map(Articulation::name).join(", "),
            )
        })?;
        let engine = Engine::from_name(&self.sim.engine).ok_or_else(|| {
            unknown(
                "sim.engine",
                &self.sim.engine,
                &Engine::ALL.map(Engine::name).join(", "),
            )
        })?;
        let feedforward_feet =
            FeedforwardFeet::from_name(&self.feedforward_feet).ok_or_else(|| {
                unknown(
                    "feedforward_feet",
                    &self.feedforward_feet,
                    &FeedforwardFeet::ALL.map(FeedforwardFeet::name).join(", "),
                )
            })?;
        let sim = &self.sim;
        let part = |name: &str| {
            Ok(match name {
                "angle" => sim.slope,
                "amplitude" => sim.rough_amplitude,
                "cell" => sim.rough_cell,
                "size" => sim.rough_size,
                // Not a field of any terrain: refused by the ranges' check.
                _ => f64::NAN,
            })
        };
        let terrain =
            Terrain::from_parts(&sim.terrain, part, || Ok(self.seed)).unwrap_or_else(|| {
                Err(unknown(
                    "sim.terrain",
                    &sim.terrain,
                    &Terrain::KINDS.join(", "),
                ))
            })?;
        let paper = WalkConfig::paper();
        Ok(WalkConfig {
            sim: SimConfig {
                time_step: self.sim.time_step,
                friction: self.sim.friction,
                restitution: self.sim.restitution,
                solver_iterations: self.sim.solver_iterations,
                terrain,
                articulation,
                engine,
                contact: self.sim.contact,
                ..paper.sim
            },
            gait: GaitParams {
                gait,
                step_length: self.gait.step_length.unwrap_or(fitted.step_length),
                step_height: self.gait.step_height.unwrap_or(fitted.step_height),
                step_time,
                samples: self.gait.samples,
                support,
                ramp_time: self.gait.ramp_time.unwrap_or(step_time),
                ..paper.gait
            },
            command: self.command.walk_command(),
            duration: self.duration,
            settle_time: self.settle_time,
            feedforward: self.feedforward,
            feedforward_feet,
            cross_checks: self.cross_checks,
            pushes: self.pushes.clone(),
            faults: self.faults.clone(),
            recovery: self.recovery,
        })
    }
}

/// How a run ended, for the report.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// The walk's figures of merit (of the part that ran).
    pub summary: WalkSummary,
    /// The command walked.
    pub command: WalkCommand,
    /// Wall-clock time of the simulation (s).
    pub wall_time: f64,
    /// Whether Ctrl-C stopped it.
    pub interrupted: bool,
    /// The error that stopped it, if any.
    pub error: Option<String>,
}

impl RunOutcome {
    /// Simulated time over wall-clock time (0 when no time was measured).
    pub fn real_time_factor(&self) -> f64 {
        if self.wall_time > 0.0 {
            self.summary.duration / self.wall_time
        } else {
            0.0
        }
    }

    /// The report as JSON.
    pub fn to_json(&self) -> Value {
        let s = &self.summary;
        let legs: Vec<Value> = LegId::ALL
            .iter()
            .map(|leg| {
                let i = leg.index();
                json!({
                    "leg": leg.number(),
                    "name": leg.to_string(),
                    "middle": matches!(leg, LegId::LeftMiddle | LegId::RightMiddle),
                    "mean_stance_normal_force": s.stance_normal_force[i],
                    "peak_torque": [s.peak_torque[3 * i], s.peak_torque[3 * i + 1], s.peak_torque[3 * i + 2]],
                })
            })
            .collect();
        let simulated = s.duration;
        json!({
            "engine": s.engine.name(),
            "steps": s.steps,
            "simulated_time": simulated,
            "interrupted": self.interrupted,
            "error": self.error,
            "distance": s.distance,
            "planned_distance": s.planned_distance,
            "mean_speed": if simulated > 0.0 { s.distance / simulated } else { 0.0 },
            "command": {"forward": self.command.forward, "sideways": self.command.sideways,
                        "yaw_rate": self.command.yaw_rate},
            "weight": s.weight,
            "matched_fraction": s.matched_fraction,
            "stance_sum_ratio": s.stance_sum_ratio,
            "stance_sum_within_5_percent": s.stance_sum_within_5_percent,
            "swing_force": s.swing_force,
            "legs": legs,
            "stall_torque": s.stall_torque.as_slice(),
            "peak_torque": s.peak_torque.amax(),
            "energy": s.energy,
            "stability_margin": s.stability_margin,
            "slip_speed": s.slip_speed,
            "height_range": [s.height_range.0, s.height_range.1],
            "roll_range": [s.roll_range.0, s.roll_range.1],
            "pitch_range": [s.pitch_range.0, s.pitch_range.1],
            "distributor_normal_rms": s.distributor_normal_rms,
            "distributor_steps": s.distributor_steps,
            "measured_normal_rms": s.measured_normal_rms,
            "newton_euler_rms": s.newton_euler_rms,
            "applied_torque_rms": s.applied_torque_rms,
            "pushes": s.pushes,
            "events": s.events.iter().map(WalkEvent::to_json).collect::<Vec<_>>(),
            "wall_time": self.wall_time,
            "real_time_factor": self.real_time_factor(),
        })
    }

    /// The report as Markdown.
    pub fn to_markdown(&self) -> String {
        use std::fmt::Write;
        let s = &self.summary;
        let mut out = String::from("# Walk report\n\n");
        let w = &mut out;
        if self.interrupted {
            let _ = writeln!(w, "**Interrupted** (Ctrl-C) after {:.3} s.\n", s.duration);
        }
        if let Some(error) = &self.error {
            let _ = writeln!(w, "**Stopped by an error:** {error}\n");
        }
        let _ = writeln!(w, "```\n{}```\n", s.table());
        let _ = writeln!(
            w,
            "| leg | mean stance normal force (N) | peak coxa / femur / tibia torque (N.m) |"
        );
        let _ = writeln!(w, "|---|---:|---:|");
        for leg in LegId::ALL {
            let i = leg.index();
            let _ = writeln!(
                w,
                "| {} | {:.2} | {:.3} / {:.3} / {:.3} |",
                leg,
                s.stance_normal_force[i],
                s.peak_torque[3 * i],
                s.peak_torque[3 * i + 1],
                s.peak_torque[3 * i + 2]
            );
        }
        let _ = writeln!(
            w,
            "\nStall torque {:.2} N.m. Wall time {:.2} s ({:.1}x real time).",
            s.stall_torque.min(),
            self.wall_time,
            self.real_time_factor()
        );
        out
    }

    /// Writes `report.json` and `report.md` into `dir` (created if missing); returns their
    /// paths.
    pub fn write(&self, dir: &Path) -> std::io::Result<[PathBuf; 2]> {
        std::fs::create_dir_all(dir)?;
        let json_path = dir.join("report.json");
        let md_path = dir.join("report.md");
        let json = serde_json::to_string_pretty(&self.to_json()).expect("a report serializes");
        write_whole(&json_path, (json + "\n").as_bytes())?;
        write_whole(&md_path, self.to_markdown().as_bytes())?;
        Ok([json_path, md_path])
    }
}

/// Writes `bytes` to `path` whole or not at all: to `<path>.partial`, renamed into place, so
/// that a reader (or a second walk writing the same report) never sees half a file.
fn write_whole(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let partial = crate::log::partial_path(path);
    std::fs::write(&partial, bytes)?;
    std::fs::rename(&partial, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_papers_walk_and_round_trips_through_toml() {
        let config = RunConfig::default();
        assert_eq!(config.walk_config().unwrap(), WalkConfig::paper());
        let back = RunConfig::from_toml(&config.to_toml()).unwrap();
        assert_eq!(back, config);
    }

    #[test]
    fn the_ramp_follows_the_step_time_unless_set() {
        let config = RunConfig::from_toml("[gait]\nstep_time = 1.0\n").unwrap();
        assert_eq!(config.walk_config().unwrap().gait.ramp_time, 1.0);
        let config = RunConfig::from_toml("[gait]\nstep_time = 1.0\nramp_time = 3.0\n").unwrap();
        assert_eq!(config.walk_config().unwrap().gait.ramp_time, 3.0);
    }

    #[test]
    fn sideways_and_yaw_are_walked_without_forward() {
        let command = |text: &str| {
            RunConfig::from_toml(text)
                .unwrap()
                .walk_config()
                .unwrap()
                .command
        };
        assert_eq!(command(""), None);
        assert_eq!(
            command("[command]\nsideways = 0.01\n"),
            Some(WalkCommand::new(0.0, 0.01, 0.0))
        );
        assert_eq!(
            command("[command]\nyaw_rate = 0.1\n"),
            Some(WalkCommand::new(0.0, 0.0, 0.1))
        );
        assert_eq!(
            command("[command]\nforward = 0.01\nyaw_rate = 0.1\n"),
            Some(WalkCommand::new(0.01, 0.0, 0.1))
        );
    }

    #[test]
    fn bad_settings_are_named() {
        let error = RunConfig::from_toml("[gait]\ngait = \"gallop\"\n")
            .unwrap()
            .walk_config()
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "gait.gait = \"gallop\" is not one of: tripod, ripple, wave, tetrapod"
        );
        let error = RunConfig::from_toml("speed = 3\n").unwrap_err().to_string();
        assert!(
            error.starts_with("line 1, column 1: unknown field `speed`"),
            "{error}"
        );
        let error = RunConfig::from_toml("[gait]\nstep_time = \"a\"\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            error,
            "line 2, column 13: invalid type: string \"a\", expected f64"
        );
        let error = RunConfig::from_toml("[gait]\nstep_time = \n")
            .unwrap_err()
            .to_string();
        assert!(
            !error.contains('\n') && error.starts_with("line 2, column"),
            "{error}"
        );
        let error = RunConfig::from_toml("feedforward_feet = \"swing\"\n")
            .unwrap()
            .walk_config()
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "feedforward_feet = \"swing\" is not one of: down, down-in-stance"
        );
    }

    #[test]
    fn every_engine_is_read_by_its_name_and_an_unknown_one_is_named() {
        for engine in Engine::ALL {
            let text = format!("[sim]\nengine = \"{}\"\n", engine.name());
            let config = RunConfig::from_toml(&text).unwrap().walk_config().unwrap();
            assert_eq!(config.sim.engine, engine);
        }
        let text = "[sim]\nengine = \"native\"\n[sim.contact]\ntime_constant = 0.002\n";
        let config = RunConfig::from_toml(text).unwrap().walk_config().unwrap();
        assert_eq!(config.sim.contact.time_constant, 0.002);
        assert_eq!(config.sim.contact.margin, ContactModel::default().margin);
        let error = RunConfig::from_toml("[sim.contact]\nstiffness = 1\n").unwrap_err();
        assert!(
            error.to_string().contains("unknown field `stiffness`"),
            "{error}"
        );
        let error = RunConfig::from_toml("[sim]\nengine = \"mujoco\"\n")
            .unwrap()
            .walk_config()
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "sim.engine = \"mujoco\" is not one of: rapier, native"
        );
    }

    #[test]
    fn every_feedforward_choice_is_read_by_its_name() {
        for feet in FeedforwardFeet::ALL {
            let text = format!("feedforward_feet = \"{}\"\n", feet.name());
            let config = RunConfig::from_toml(&text).unwrap().walk_config().unwrap();
            assert_eq!(config.feedforward_feet, feet);
        }
    }
}
