//! `walk sweep`: one walk experiment run over a grid (or random points) of some of its
//! settings, on all cores, with one CSV row per run and trade-off plots.
//!
//! A swept setting is an [`Axis`]: one of the [`PARAMS`] (named as `walk`'s flag with
//! underscores, `step_height`, or by its TOML key, `gait.step_height`) and its values, read
//! from `NAME=LO:HI:N` (N evenly spaced values from LO to HI, both included: [`linspace`]),
//! `NAME=LO:HI` (the interval, for random points) or `NAME=A,B,...` (a list: the only form for
//! named choices, as in `gait=tripod,ripple`). A [`Design`] makes the points: the grid
//! (cartesian product of the axes' values) or random points. Each run is the base
//! [`RunConfig`] with its point's values set as those TOML keys ([`apply`]), so that the
//! configuration's own types and checks ([`RunConfig::walk_config`], [`walk::check`])
//! judge every value: a [`Sweep`] is checked whole before any walk runs. [`Sweep::run`] runs
//! the walks with [`walk::rollout_batch_map`], keeping each walk's [`Figures`] only;
//! [`write_csv`] and [`write_plots`] write the results.

use std::borrow::Cow;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use std::sync::atomic::{AtomicBool, Ordering};

use hexapod_kin::Robot;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::app::plots::{FONT, Figure, LEGEND_WIDTH, PlotError, REFERENCE, SIZE, register_font};
use crate::app::run::{RobotSection, RunConfig};
pub use crate::app::settings::Kind;
use crate::app::settings::SETTINGS;
use crate::engine::SimError;
use crate::walk::{self, WalkConfig, WalkSeries, WalkSummary};

/// A setting that a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Param {
    /// Its name in `--param` and in the CSV's header: `walk`'s flag with underscores
    /// (`step_height` for `--step-height`).
    pub name: &'static str,
    /// Its key in the walk's TOML configuration (`gait.step_height`), which `--param`
    /// accepts too and which [`apply`] sets.
    pub key: &'static str,
    /// The values it takes.
    pub kind: Kind,
    /// Its unit (empty for none), for the plots' axes.
    pub unit: &'static str,
}

/// Every setting a sweep can vary, with its TOML key and unit: the rows of the settings table
/// ([`SETTINGS`]) that have a sweep name (the walk's durations, gait, command, world, payload
/// and feed-forward).
pub static PARAMS: LazyLock<Vec<Param>> = LazyLock::new(|| {
    SETTINGS
        .iter()
        .filter_map(|setting| {
            Some(Param {
                name: setting.sweep?,
                key: setting.toml?,
                kind: setting.kind,
                unit: setting.unit,
            })
        })
        .collect()
});

impl Param {
    /// The setting called `name`: a [`Param::name`] (dashes for its underscores allowed, as
    /// in `step-height`) or a [`Param::key`].
    pub fn named(name: &str) -> Option<&'static Param> {
        let name = name.trim();
        let underscored = name.replace('-', "_");
        PARAMS
            .iter()
            .find(|p| p.name == underscored || p.key == name)
    }

    /// Every [`Param::name`], comma-separated.
    pub fn names() -> String {
        PARAMS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
    }

    /// The name with its unit, for an axis: `step_height (m)`.
    pub fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.to_string()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }

    /// Whether its values are numbers (a [`Kind::Real`] or [`Kind::Integer`] setting).
    pub fn is_numeric(&self) -> bool {
        matches!(self.kind, Kind::Real | Kind::Integer)
    }
}

/// One value of a swept setting.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number, in the setting's [`Param::unit`] (a [`Kind::Real`] or [`Kind::Integer`]
    /// setting's).
    Number(f64),
    /// A name, or `true` / `false` (a [`Kind::Choice`] or [`Kind::Bool`] setting's).
    Text(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Number(x) => write!(f, "{x}"),
            Value::Text(text) => f.write_str(text),
        }
    }
}

/// The values of an [`Axis`], as given.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// `LO:HI:N` or `LO:HI`: the interval from `lo` to `hi` (both included, `lo <= hi`), in
    /// the setting's unit; on a grid its `count` evenly spaced values ([`linspace`]), which a
    /// grid needs; random points are drawn uniformly in it.
    Range {
        /// The low end.
        lo: f64,
        /// The high end.
        hi: f64,
        /// How many values on a grid (>= 1; 1 only when `lo == hi`).
        count: Option<usize>,
    },
    /// `A,B,...`: these values (random points pick one of them uniformly).
    List(Vec<Value>),
}

/// A swept setting and its values: one `--param NAME=VALUES`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The setting.
    pub param: &'static Param,
    /// Its values.
    pub values: Values,
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}=", self.param.name)?;
        match &self.values {
            Values::Range { lo, hi, count } => {
                write!(f, "{lo}:{hi}")?;
                match count {
                    Some(n) => write!(f, ":{n}"),
                    None => Ok(()),
                }
            }
            Values::List(values) => {
                let texts: Vec<String> = values.iter().map(Value::to_string).collect();
                f.write_str(&texts.join(","))
            }
        }
    }
}

/// Why a sweep cannot run: each is one line, naming what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A `--param` that cannot be read.
    #[error("--param '{text}': {reason}")]
    Param {
        /// The `--param`'s text.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A setting swept by two `--param`s.
    #[error("--param {name} is given twice: give each setting once, with all its values")]
    Repeated {
        /// The setting.
        name: &'static str,
    },
    /// No `--param` at all.
    #[error("nothing to sweep: give --param NAME=LO:HI:N or NAME=A,B,... (NAME one of: {allowed})")]
    Empty {
        /// The settings a sweep can vary.
        allowed: String,
    },
    /// A number of random points that cannot be drawn.
    #[error("--samples {samples}: {reason}")]
    Samples {
        /// The number asked for.
        samples: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// More runs than [`MAX_RUNS`].
    #[error("the sweep has {runs} runs: at most {max} are allowed (fewer values, or --samples)")]
    TooMany {
        /// The number of runs (the grid's size as text, which may not fit in a number).
        runs: String,
        /// [`MAX_RUNS`].
        max: usize,
    },
    /// A point whose configuration the walk's checks refuse.
    #[error("sweep point {point}: {reason}")]
    Point {
        /// The point's values, `step_height=0.01, step_time=1`.
        point: String,
        /// The configuration's error.
        reason: String,
    },
    /// An output (the CSV, the plots' directory) that cannot be written.
    #[error("{0}")]
    Output(String),
}

/// The most runs a sweep may have.
pub const MAX_RUNS: usize = 100_000;

/// `n` evenly spaced values from `lo` to `hi`, both included: `lo` and `hi` exactly, the
/// values between rounded to 12 significant digits (`0.01:0.05:5` gives 0.02, not
/// 0.020000000000000004), clamped to `[lo, hi]`. `[lo]` for `n = 1`, none for `n = 0`.
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![lo],
        _ => (0..n)
            .map(|i| match i {
                0 => lo,
                i if i == n - 1 => hi,
                i => {
                    let x = lo + (hi - lo) * (i as f64 / (n - 1) as f64);
                    round_significant(x).clamp(lo, hi)
                }
            })
            .collect(),
    }
}

/// `x` rounded to 12 significant digits.
fn round_significant(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// A number of a `--param`: finite.
fn parse_number(text: &str) -> Result<f64, String> {
    if text.is_empty() {
        return Err("a value is empty (two commas or colons in a row, or one at an end)".into());
    }
    let x: f64 = text
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if !x.is_finite() {
        return Err(format!("'{text}' is not a finite number"));
    }
    Ok(x)
}

/// `x` is a whole number, for a [`Kind::Integer`] setting.
fn check_whole(param: &Param, x: f64) -> Result<(), String> {
    if x.fract() != 0.0 || x.abs() > 2f64.powi(53) {
        return Err(format!("{} takes whole numbers, not {x}", param.name));
    }
    Ok(())
}

impl Axis {
    /// Reads one `--param`: `NAME=LO:HI:N`, `NAME=LO:HI` or `NAME=A,B,...` (spaces around the
    /// parts allowed). The numbers must be finite, `LO <= HI`, `N >= 1` (`N = 1` only for
    /// `LO = HI`); a named choice takes a list only, a whole-number setting whole numbers.
    pub fn parse(text: &str) -> Result<Axis, SweepError> {
        let bad = |reason: String| SweepError::Param {
            text: text.to_string(),
            reason,
        };
        let Some((name, values)) = text.split_once('=') else {
            return Err(bad(
                "is not NAME=VALUES: NAME=LO:HI:N (N values from LO to HI) or NAME=A,B,... (a list)"
                    .into(),
            ));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(bad(format!(
                "names no setting: NAME=VALUES, NAME one of: {}",
                Param::names()
            )));
        }
        let param = Param::named(name).ok_or_else(|| {
            bad(format!(
                "unknown setting '{name}': allowed are {}",
                Param::names()
            ))
        })?;
        let values = values.trim();
        if values.is_empty() {
            return Err(bad(
                "gives no values: LO:HI:N (N values from LO to HI) or A,B,... (a list)".into(),
            ));
        }
        let values = if values.contains(':') {
            if !param.is_numeric() {
                return Err(bad(format!(
                    "{} takes names, not a range: give a list, as {}=A,B",
                    param.name, param.name
                )));
            }
            parse_range(param, values).map_err(bad)?
        } else {
            let list = values
                .split(',')
                .map(|item| parse_value(param, item.trim()))
                .collect::<Result<Vec<_>, _>>()
                .map_err(bad)?;
            Values::List(list)
        };
        Ok(Axis { param, values })
    }

    /// The axis's values on a grid: a range's `count` evenly spaced ones ([`linspace`]; each
    /// whole for a [`Kind::Integer`] setting), a list's own.
    pub fn grid_values(&self) -> Result<Vec<Value>, SweepError> {
        let bad = |reason: String| SweepError::Param {
            text: self.to_string(),
            reason,
        };
        match &self.values {
            Values::List(values) => Ok(values.clone()),
            Values::Range {
                lo,
                hi,
                count: Some(n),
            } => linspace(*lo, *hi, *n)
                .into_iter()
                .map(|x| {
                    if self.param.kind == Kind::Integer {
                        check_whole(self.param, x)
                            .map_err(|e| format!("{e}: {n} values from {lo} to {hi} are not"))
                            .map_err(bad)?;
                    }
                    Ok(Value::Number(x))
                })
                .collect(),
            Values::Range { count: None, .. } => Err(bad(
                "a grid needs the number of values: LO:HI:N (LO:HI alone is for --samples)".into(),
            )),
        }
    }

    /// A value drawn uniformly: in `[lo, hi)` for a real range (`lo` if they are equal),
    /// among `lo..=hi` for a whole-number one, among its values for a list.
    fn draw(&self, rng: &mut SplitMix64) -> Value {
        match &self.values {
            Values::List(values) => {
                let i = ((rng.uniform() * values.len() as f64) as usize).min(values.len() - 1);
                values[i].clone()
            }
            Values::Range { lo, hi, .. } if self.param.kind == Kind::Integer => {
                let x = (lo + (rng.uniform() * (hi - lo + 1.0)).floor()).min(*hi);
                Value::Number(x)
            }
            Values::Range { lo, hi, .. } => {
                Value::Number((lo + rng.uniform() * (hi - lo)).min(*hi))
            }
        }
    }
}

/// A range `LO:HI:N` or `LO:HI` of `param`.
fn parse_range(param: &Param, text: &str) -> Result<Values, String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    let (lo, hi, count) = match parts[..] {
        [lo, hi] => (lo, hi, None),
        [lo, hi, n] => (lo, hi, Some(n)),
        _ => {
            return Err(format!(
                "'{text}' is not a range: LO:HI:N (N values from LO to HI), or LO:HI with --samples"
            ));
        }
    };
    let (lo, hi) = (parse_number(lo)?, parse_number(hi)?);
    if lo > hi {
        return Err(format!(
            "the range's low end {lo} is above its high end {hi}"
        ));
    }
    if param.kind == Kind::Integer {
        check_whole(param, lo)?;
        check_whole(param, hi)?;
    }
    let count = match count {
        None => None,
        Some(n) => {
            let n: usize = n
                .parse()
                .map_err(|_| format!("the number of values '{n}' is not a whole number >= 1"))?;
            match n {
                0 => return Err("0 values: N must be at least 1".into()),
                1 if lo != hi => {
                    return Err(format!(
                        "1 value cannot span {lo} to {hi}: give N >= 2, or LO = HI"
                    ));
                }
                n if n > MAX_RUNS => {
                    return Err(format!("{n} values: at most {MAX_RUNS} runs are allowed"));
                }
                n => Some(n),
            }
        }
    };
    Ok(Values::Range { lo, hi, count })
}

/// One value of a list of `param`.
fn parse_value(param: &Param, text: &str) -> Result<Value, String> {
    match param.kind {
        Kind::Real => Ok(Value::Number(parse_number(text)?)),
        Kind::Integer => {
            let x = parse_number(text)?;
            check_whole(param, x)?;
            Ok(Value::Number(x))
        }
        Kind::Bool => match text {
            "true" | "false" => Ok(Value::Text(text.into())),
            _ => Err(format!("{} is true or false, not '{text}'", param.name)),
        },
        Kind::Choice if text.is_empty() => {
            Err("a value is empty (two commas in a row, or one at an end)".into())
        }
        Kind::Choice => Ok(Value::Text(text.into())),
        // Paths, vectors, ranges and tables are no sweep's (the settings table gives them no sweep
        // name).
        Kind::Path | Kind::Vector | Kind::Range | Kind::Table => {
            Err(format!("{} cannot be swept", param.name))
        }
    }
}

/// Reads the `--param`s: one [`Axis`] each, at least one, no setting twice.
pub fn parse_params<S: AsRef<str>>(texts: &[S]) -> Result<Vec<Axis>, SweepError> {
    let mut axes: Vec<Axis> = Vec::with_capacity(texts.len());
    for text in texts {
        let axis = Axis::parse(text.as_ref())?;
        if axes.iter().any(|a| a.param == axis.param) {
            return Err(SweepError::Repeated {
                name: axis.param.name,
            });
        }
        axes.push(axis);
    }
    if axes.is_empty() {
        return Err(SweepError::Empty {
            allowed: Param::names(),
        });
    }
    Ok(axes)
}

/// How a sweep picks its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Design {
    /// Every combination of the axes' values (their cartesian product, the last axis varying
    /// fastest); every range needs its number of values.
    Grid,
    /// `samples` points, each axis's value drawn uniformly and independently (a range within
    /// its interval, a list among its values; a range's number of values is not used), from
    /// the pseudo-random sequence of `seed`.
    Random {
        /// The number of points (>= 1).
        samples: usize,
        /// The seed of the draw: the same seed, the same points.
        seed: u64,
    },
}

/// The points of `design` over `axes`: each one value per axis, in the axes' order.
pub fn points(axes: &[Axis], design: Design) -> Result<Vec<Vec<Value>>, SweepError> {
    if axes.is_empty() {
        return Err(SweepError::Empty {
            allowed: Param::names(),
        });
    }
    match design {
        Design::Grid => {
            let values = axes
                .iter()
                .map(Axis::grid_values)
                .collect::<Result<Vec<_>, _>>()?;
            let runs = values
                .iter()
                .try_fold(1usize, |n, v| n.checked_mul(v.len()))
                .filter(|&n| n <= MAX_RUNS);
            if runs.is_none() {
                let sizes: Vec<String> = values.iter().map(|v| v.len().to_string()).collect();
                return Err(SweepError::TooMany {
                    runs: sizes.join(" x "),
                    max: MAX_RUNS,
                });
            }
            let mut points: Vec<Vec<Value>> = vec![Vec::new()];
            for axis_values in &values {
                points = points
                    .into_iter()
                    .flat_map(|point| {
                        axis_values.iter().map(move |v| {
                            let mut next = point.clone();
                            next.push(v.clone());
                            next
                        })
                    })
                    .collect();
            }
            Ok(points)
        }
        Design::Random { samples, seed } => {
            if samples == 0 {
                return Err(SweepError::Samples {
                    samples,
                    reason: "at least one point is needed".into(),
                });
            }
            if samples > MAX_RUNS {
                return Err(SweepError::TooMany {
                    runs: samples.to_string(),
                    max: MAX_RUNS,
                });
            }
            let mut rng = SplitMix64(seed);
            Ok((0..samples)
                .map(|_| axes.iter().map(|axis| axis.draw(&mut rng)).collect())
                .collect())
        }
    }
}

/// The pseudo-random sequence of the random points: the terrain's SplitMix64
/// ([`crate::engine::split_mix`]), uniform in `[0, 1)`.
struct SplitMix64(u64);

impl SplitMix64 {
    /// Uniform in `[0, 1)`.
    fn uniform(&mut self) -> f64 {
        crate::engine::split_mix(&mut self.0)
    }
}

/// `axes`' values at `point`, as `step_height=0.01, gait=ripple`.
pub fn describe(axes: &[Axis], point: &[Value]) -> String {
    axes.iter()
        .zip(point)
        .map(|(axis, value)| format!("{}={value}", axis.param.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Sets `key` (dotted: `gait.step_height`) in `table` to `value`, making the sections on the
/// way that are missing.
fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let (sections, last) = key.rsplit_once('.').unwrap_or(("", key));
    let mut table = table;
    for section in sections.split('.').filter(|s| !s.is_empty()) {
        table = table
            .entry(section)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("{section} is not a section of the configuration"))?;
    }
    table.insert(last.to_string(), value);
    Ok(())
}

/// `base` with `point`'s values (one per axis of `axes`) set as their settings' TOML keys:
/// the configuration that a file with those keys added would give, the values' types
/// checked as the file's are (an error is one line). The values' ranges are checked by
/// [`RunConfig::walk_config`] and [`walk::check`], as [`Sweep::new`] does.
pub fn apply(base: &RunConfig, axes: &[Axis], point: &[Value]) -> Result<RunConfig, String> {
    let mut table = toml::Table::try_from(base).map_err(|e| e.to_string())?;
    for (axis, value) in axes.iter().zip(point) {
        let value = match (axis.param.kind, value) {
            (Kind::Integer, Value::Number(x)) => toml::Value::Integer(*x as i64),
            (_, Value::Number(x)) => toml::Value::Float(*x),
            (Kind::Bool, Value::Text(text)) => toml::Value::Boolean(text == "true"),
            (_, Value::Text(text)) => toml::Value::String(text.clone()),
        };
        set_key(&mut table, axis.param.key, value)?;
    }
    toml::Value::Table(table)
        .try_into::<RunConfig>()
        .map_err(|e| {
            e.to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
        })
}

/// Checks, without writing anything that stays, that the CSV `csv` and the plots' directory
/// `plots` can be written, with [`RunConfig::check_outputs`]'s rules for a walk's log and
/// figures (an error names `--out` or `--plots`).
pub fn check_outputs(csv: &Path, plots: &Path) -> Result<(), SweepError> {
    let mut config = RunConfig::default();
    config.output.log = csv.to_path_buf();
    config.output.report = plots.to_path_buf();
    config.output.plots = plots.to_path_buf();
    match config.check_outputs() {
        Ok(()) => Ok(()),
        Err(SimError::BadOutput {
            setting,
            path,
            reason,
        }) => {
            let flag = if setting == "output.log" {
                "--out"
            } else {
                "--plots"
            };
            let reason = reason
                .replace("the log's path", "the CSV's path")
                .replace("the log's directory", "the CSV's directory")
                .replace("the log is a file", "the CSV is a file");
            Err(SweepError::Output(format!(
                "{flag} {}: {reason}",
                path.display()
            )))
        }
        Err(e) => Err(SweepError::Output(e.to_string())),
    }
}

/// The plots' directory of the CSV `csv` when none is given: `<its stem>-plots` beside it
/// (`runs/sweep.csv`: `runs/sweep-plots`).
pub fn default_plots_dir(csv: &Path) -> PathBuf {
    let stem = csv
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy());
    csv.with_file_name(format!("{stem}-plots"))
}

/// A sweep ready to run: its axes, its points and each point's checked walk.
#[derive(Debug)]
pub struct Sweep {
    /// The swept settings.
    pub axes: Vec<Axis>,
    /// The points, one value per axis each, in the order of the runs and the CSV's rows.
    pub points: Vec<Vec<Value>>,
    /// The robots of the runs (one per payload).
    robots: Vec<(RobotSection, Robot)>,
    /// Each point's walk and the index of its robot in `robots`.
    walks: Vec<(usize, WalkConfig)>,
}

/// Walks a chunk of [`Sweep::run`] holds per core: after Ctrl-C, the chunks not started are
/// not run (a walk that [`walk::rollout_batch_map`] starts after a cancel still settles).
const CHUNK_PER_CORE: usize = 16;

impl Sweep {
    /// The sweep of `design` over `axes` from the base experiment `base`: every point's
    /// configuration made ([`apply`]) and checked as `walk` checks its own (the robot,
    /// [`RunConfig::walk_config`], [`walk::check`]); the first refused point is the error.
    pub fn new(base: &RunConfig, axes: Vec<Axis>, design: Design) -> Result<Sweep, SweepError> {
        let points = points(&axes, design)?;
        let mut robots: Vec<(RobotSection, Robot)> = Vec::new();
        let mut walks = Vec::with_capacity(points.len());
        for point in &points {
            let at = |reason: String| SweepError::Point {
                point: describe(&axes, point),
                reason,
            };
            let config = apply(base, &axes, point).map_err(at)?;
            let index = match robots.iter().position(|(r, _)| *r == config.robot) {
                Some(index) => index,
                None => {
                    let robot = config.robot().map_err(|e| at(e.to_string()))?;
                    robots.push((config.robot.clone(), robot));
                    robots.len() - 1
                }
            };
            let walk = config.walk_config().map_err(|e| at(e.to_string()))?;
            walk::check(&robots[index].1, &walk).map_err(|e| at(e.to_string()))?;
            walks.push((index, walk));
        }
        Ok(Sweep {
            axes,
            points,
            robots,
            walks,
        })
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no runs (never, for a sweep [`Sweep::new`] made).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Each run's walk.
    pub fn walks(&self) -> impl Iterator<Item = &WalkConfig> {
        self.walks.iter().map(|(_, walk)| walk)
    }

    /// Runs every walk on all cores with [`walk::rollout_batch_map`], keeping only each
    /// one's [`Outcome`] (its samples are freed as it ends), and calls `done` as each ends (on
    /// the thread that ran it). Once `cancel` is set (by a signal handler, say), the walks
    /// running stop (interrupted) and the rest are not run. Outcomes in the order of the
    /// points.
    pub fn run(&self, cancel: &AtomicBool, done: impl Fn(&Outcome) + Sync) -> Vec<Outcome> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let mut outcomes = Vec::with_capacity(self.walks.len());
        for chunk in self.walks.chunks(CHUNK_PER_CORE * cores) {
            if cancel.load(Ordering::SeqCst) {
                outcomes.extend(chunk.iter().map(|_| Outcome::not_run()));
                continue;
            }
            let walks: Vec<(&Robot, &WalkConfig)> = chunk
                .iter()
                .map(|(robot, walk)| (&self.robots[*robot].1, walk))
                .collect();
            outcomes.extend(walk::rollout_batch_map(&walks, cancel, |result| {
                let outcome = match result {
                    // Started after the cancel: stopped at its first step.
                    Ok(series) if series.interrupted && series.samples.len() <= 1 => {
                        Outcome::not_run()
                    }
                    result => Outcome::of(result),
                };
                done(&outcome);
                outcome
            }));
        }
        outcomes
    }
}

/// How a run of a sweep ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The walk ran to its end.
    Ok,
    /// The simulation failed (diverged): [`Outcome::error`] says how.
    Failed,
    /// Ctrl-C (or SIGTERM) stopped it midway: its figures are of the part that ran.
    Interrupted,
    /// Ctrl-C stopped the sweep before it started (or at its first step).
    NotRun,
}

impl Status {
    /// Its name in the CSV: `ok`, `failed`, `interrupted` or `not-run`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Failed => "failed",
            Status::Interrupted => "interrupted",
            Status::NotRun => "not-run",
        }
    }
}

/// One run of a sweep, as kept: its figures, not its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// How it ended.
    pub status: Status,
    /// The walk's figures (of the part that ran); `None` for a failed walk (its series is
    /// lost with the divergence) or one not run.
    pub figures: Option<Figures>,
    /// The error that ended it.
    pub error: Option<String>,
}

impl Outcome {
    /// The outcome of a walk's result.
    pub fn of(result: Result<WalkSeries, SimError>) -> Outcome {
        match result {
            Ok(series) => Outcome {
                status: if series.interrupted {
                    Status::Interrupted
                } else {
                    Status::Ok
                },
                figures: Some(Figures::of(&series.summary())),
                error: None,
            },
            Err(error) => Outcome {
                status: Status::Failed,
                figures: None,
                error: Some(error.to_string()),
            },
        }
    }

    fn not_run() -> Outcome {
        Outcome {
            status: Status::NotRun,
            figures: None,
            error: None,
        }
    }
}

/// The figures of a walk that a sweep keeps: the walk report's (`report.json`), in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// Steps walked.
    pub steps: usize,
    /// Walked time (s).
    pub simulated_time: f64,
    /// Distance the base moved in the ground plane (m).
    pub distance: f64,
    /// The planner's distance for the same time (m).
    pub planned_distance: f64,
    /// `distance / simulated_time` (m/s).
    pub mean_speed: f64,
    /// The largest `|torque|` of any joint (N.m).
    pub peak_torque: f64,
    /// The least stall torque of the joints (N.m).
    pub stall_torque: f64,
    /// The largest ratio of a joint's peak `|torque|` to its own stall torque (1: at stall).
    pub peak_torque_over_stall: f64,
    /// The servos' absolute mechanical work (J), [`WalkSummary::energy`].
    pub energy: f64,
    /// The least static stability margin (m; negative: the centre of mass outside the
    /// support polygon, `-inf` with no foot down), [`WalkSummary::stability_margin`].
    pub stability_margin: f64,
    /// Mean, over the steps whose feet down are the gait's stance legs, of those legs'
    /// normal forces summed over the weight (1: they carry the robot).
    pub stance_sum_ratio: f64,
    /// Fraction of the steps whose feet down are the gait's stance legs.
    pub matched_fraction: f64,
    /// Mean normal force (N) on the legs the gait has in swing.
    pub swing_force: f64,
    /// Mean horizontal speed (m/s) of the feet in contact: slip.
    pub slip_speed: f64,
    /// Lowest base height (m).
    pub min_height: f64,
    /// Largest `|roll|` of the base (rad).
    pub max_roll: f64,
    /// Largest `|pitch|` of the base (rad).
    pub max_pitch: f64,
    /// Events of the walk (faults, detections, re-plans).
    pub events: usize,
}

impl Figures {
    /// The figures of `summary`.
    pub fn of(summary: &WalkSummary) -> Figures {
        let s = summary;
        let simulated = s.duration;
        let over_stall = s
            .peak_torque
            .iter()
            .zip(s.stall_torque.iter())
            .map(|(peak, stall)| peak / stall)
            .fold(0.0, f64::max);
        let largest = |(a, b): (f64, f64)| a.abs().max(b.abs());
        Figures {
            steps: s.steps,
            simulated_time: simulated,
            distance: s.distance,
            planned_distance: s.planned_distance,
            mean_speed: if simulated > 0.0 {
                s.distance / simulated
            } else {
                0.0
            },
            peak_torque: s.peak_torque.amax(),
            stall_torque: s.stall_torque.min(),
            peak_torque_over_stall: over_stall,
            energy: s.energy,
            stability_margin: s.stability_margin,
            stance_sum_ratio: s.stance_sum_ratio,
            matched_fraction: s.matched_fraction,
            swing_force: s.swing_force,
            slip_speed: s.slip_speed,
            min_height: s.height_range.0,
            max_roll: largest(s.roll_range),
            max_pitch: largest(s.pitch_range),
            events: s.events.len(),
        }
    }

    /// The CSV's columns of the figures: name and value, in the order of [`FIGURE_COLUMNS`].
    fn values(&self) -> [f64; FIGURE_COLUMNS.len()] {
        [
            self.steps as f64,
            self.simulated_time,
            self.distance,
            self.planned_distance,
            self.mean_speed,
            self.peak_torque,
            self.stall_torque,
            self.peak_torque_over_stall,
            self.energy,
            self.stability_margin,
            self.stance_sum_ratio,
            self.matched_fraction,
            self.swing_force,
            self.slip_speed,
            self.min_height,
            self.max_roll,
            self.max_pitch,
            self.events as f64,
        ]
    }
}

/// The names of the CSV's columns of [`Figures`], in order (their fields' names; units in
/// their docs).
pub const FIGURE_COLUMNS: [&str; 18] = [
    "steps",
    "simulated_time",
    "distance",
    "planned_distance",
    "mean_speed",
    "peak_torque",
    "stall_torque",
    "peak_torque_over_stall",
    "energy",
    "stability_margin",
    "stance_sum_ratio",
    "matched_fraction",
    "swing_force",
    "slip_speed",
    "min_height",
    "max_roll",
    "max_pitch",
    "events",
];

/// `text` as a CSV field: quoted (its quotes doubled) when it holds a comma, a quote, a line
/// break or spaces at its ends.
pub fn csv_field(text: &str) -> Cow<'_, str> {
    let needs_quotes = text.contains([',', '"', '\n', '\r']) || text.trim() != text;
    if needs_quotes {
        Cow::Owned(format!("\"{}\"", text.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(text)
    }
}

/// The sweep's table as CSV: a header (the axes' names, `status`, the [`FIGURE_COLUMNS`],
/// `error`) and one row per run (`points[i]` and `outcomes[i]`), numbers in full precision
/// (Rust's shortest round trip), a missing figure an empty field. Lines end with `\n`.
pub fn csv(axes: &[Axis], points: &[Vec<Value>], outcomes: &[Outcome]) -> String {
    let mut out = String::new();
    let header: Vec<&str> = axes
        .iter()
        .map(|a| a.param.name)
        .chain(["status"])
        .chain(FIGURE_COLUMNS)
        .chain(["error"])
        .collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for (point, outcome) in points.iter().zip(outcomes) {
        let mut fields: Vec<String> = point
            .iter()
            .map(|v| csv_field(&v.to_string()).into_owned())
            .collect();
        fields.push(outcome.status.name().into());
        match &outcome.figures {
            Some(figures) => fields.extend(figures.values().iter().map(|x| x.to_string())),
            None => fields.extend(FIGURE_COLUMNS.iter().map(|_| String::new())),
        }
        fields.push(csv_field(outcome.error.as_deref().unwrap_or("")).into_owned());
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// Writes [`csv`] to `path` whole or not at all: to `<path>.partial`, renamed into place.
pub fn write_csv(
    path: &Path,
    axes: &[Axis],
    points: &[Vec<Value>],
    outcomes: &[Outcome],
) -> std::io::Result<()> {
    let partial = crate::log::partial_path(path);
    std::fs::write(&partial, csv(axes, points, outcomes))?;
    std::fs::rename(&partial, path)
}

/// The colours of the series of a trade-off plot.
const PALETTE: [RGBColor; 8] = [
    crate::app::plots::MEASURED,
    RGBColor(230, 110, 0),
    RGBColor(40, 150, 40),
    crate::app::plots::PREDICTED,
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The figures plotted against each swept setting: label of the y axis, value, and the
/// reference line drawn across (if any) with its label.
type Metric = (
    &'static str,
    fn(&Figures) -> f64,
    Option<(f64, &'static str)>,
);

/// The panels of the `vs_<setting>.png` figures.
const METRICS: [Metric; 4] = [
    ("distance (m)", |f| f.distance, None),
    (
        "peak torque / stall torque",
        |f| f.peak_torque_over_stall,
        Some((1.0, "stall torque")),
    ),
    ("energy (J)", |f| f.energy, None),
    (
        "least stability margin (mm)",
        |f| 1e3 * f.stability_margin,
        None,
    ),
];

/// Points of one colour in a plot: joined by a line (in the order of x) or not.
struct Series {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    line: bool,
}

/// A panel of a figure: its y axis's label, its series and the reference line drawn across
/// (if any) with its label.
struct Panel<'a> {
    y_label: &'a str,
    series: Vec<Series>,
    reference: Option<(f64, &'a str)>,
}

/// How a plot's x axis reads its values.
enum Scale {
    /// Numbers.
    Numeric,
    /// Names, at 0, 1, 2...
    Names(Vec<String>),
}

/// Writes the sweep's trade-off figures into `dir` (created if missing), of the runs that
/// ran to their end (`outcomes[i]` of `points[i]`); returns what it wrote:
///
/// - `vs_<setting>.png` for each swept setting: the distance (m), the peak torque over the
///   stall torque, the energy (J) and the least stability margin (mm) against it, the runs
///   that differ only in it joined by a line (one colour each, up to 8 such lines; else
///   points);
/// - `distance_vs_energy.png`: distance against energy, one colour per value of the first
///   swept setting (up to 8 values), with the Pareto front (the runs that no other walks
///   farther on less energy).
pub fn write_plots(
    dir: &Path,
    axes: &[Axis],
    points: &[Vec<Value>],
    outcomes: &[Outcome],
) -> Result<Vec<Figure>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Directory {
        path: dir.to_owned(),
        source,
    })?;
    let done: Vec<(&[Value], &Figures)> = points
        .iter()
        .zip(outcomes)
        .filter(|(_, o)| o.status == Status::Ok)
        .filter_map(|(p, o)| o.figures.as_ref().map(|f| (p.as_slice(), f)))
        .collect();
    let left_out = outcomes.len() - done.len();
    let note = match left_out {
        0 => String::new(),
        1 => "1 run that failed or did not finish is not shown".into(),
        n => format!("{n} runs that failed or did not finish are not shown"),
    };
    let mut figures = Vec::new();
    for (a, axis) in axes.iter().enumerate() {
        let file = format!("vs_{}.png", axis.param.name);
        let title = format!("Sweep: the walk's figures against {}", axis.param.name);
        let scale = scale_of(axis, done.iter().map(|(p, _)| &p[a]));
        let x = |point: &[Value]| x_of(&scale, &point[a]);
        // The runs that differ only in this setting: the other settings' values.
        let key = |point: &[Value]| {
            let others: Vec<&Value> = point
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != a)
                .map(|(_, v)| v)
                .collect();
            describe_others(axes, a, &others)
        };
        let panels: Vec<Panel<'_>> = METRICS
            .iter()
            .map(|&(label, metric, reference)| {
                let series = group(
                    done.iter()
                        .map(|(point, f)| (key(point), (x(point), metric(f)))),
                    true,
                );
                Panel {
                    y_label: label,
                    series,
                    reference,
                }
            })
            .collect();
        let path = dir.join(&file);
        draw_to(&path, |root| {
            draw_panels(root, &title, &axis.param.label(), &scale, &panels, &note)
                .map_err(|e| e.to_string())
        })?;
        figures.push(Figure { path, title });
    }
    let first = &axes[0];
    let title = "Sweep: distance against energy".to_string();
    let mut series = group(
        done.iter().map(|(point, f)| {
            (
                format!("{}={}", first.param.name, point[0]),
                (f.energy, f.distance),
            )
        }),
        false,
    );
    let front = pareto_front(done.iter().map(|(_, f)| (f.energy, f.distance)));
    series.push(Series {
        label: "Pareto front".into(),
        color: REFERENCE,
        points: front,
        line: true,
    });
    let path = dir.join("distance_vs_energy.png");
    draw_to(&path, |root| {
        let panels = [Panel {
            y_label: "distance (m)",
            series,
            reference: None,
        }];
        draw_panels(root, &title, "energy (J)", &Scale::Numeric, &panels, &note)
            .map_err(|e| e.to_string())
    })?;
    figures.push(Figure { path, title });
    Ok(figures)
}

/// The label of the runs with the values `others` of every axis but `skip`: `a=1, b=2`.
fn describe_others(axes: &[Axis], skip: usize, others: &[&Value]) -> String {
    axes.iter()
        .enumerate()
        .filter(|&(i, _)| i != skip)
        .zip(others)
        .map(|((_, axis), v)| format!("{}={v}", axis.param.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The points `(key, (x, y))` as series, one per key in the order they come (sorted by x,
/// joined when `lines`), while there are at most [`PALETTE`]'s colours; else one series of
/// points. Non-finite points are left out.
fn group(points: impl Iterator<Item = (String, (f64, f64))>, lines: bool) -> Vec<Series> {
    let points: Vec<(String, (f64, f64))> = points
        .filter(|(_, (x, y))| x.is_finite() && y.is_finite())
        .collect();
    let mut keys: Vec<&str> = Vec::new();
    for (key, _) in &points {
        if !keys.contains(&key.as_str()) {
            keys.push(key);
        }
    }
    if keys.len() > PALETTE.len() {
        return vec![Series {
            label: format!("{} runs", points.len()),
            color: PALETTE[0],
            points: points.iter().map(|(_, p)| *p).collect(),
            line: false,
        }];
    }
    keys.iter()
        .zip(PALETTE)
        .map(|(key, color)| {
            let mut xy: Vec<(f64, f64)> = points
                .iter()
                .filter(|(k, _)| k == key)
                .map(|(_, p)| *p)
                .collect();
            xy.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series {
                label: key.to_string(),
                color,
                points: xy,
                line: lines,
            }
        })
        .collect()
}

/// The points `(energy, distance)` that no other point beats on both (more distance for no
/// more energy), by energy.
fn pareto_front(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = points
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    // By energy, the farthest first among equal energies.
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.total_cmp(&a.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in points {
        if front.last().is_none_or(|last| p.1 > last.1) {
            front.push(p);
        }
    }
    front
}

/// The x scale of `axis` over the values `values` of the runs shown.
fn scale_of<'a>(axis: &Axis, values: impl Iterator<Item = &'a Value>) -> Scale {
    if axis.param.is_numeric() {
        return Scale::Numeric;
    }
    // The list's order, then any other value.
    let mut names: Vec<String> = match &axis.values {
        Values::List(list) => list.iter().map(Value::to_string).collect(),
        Values::Range { .. } => Vec::new(),
    };
    for v in values {
        let name = v.to_string();
        if !names.contains(&name) {
            names.push(name);
        }
    }
    Scale::Names(names)
}

/// Where `value` goes on the x axis of `scale`.
fn x_of(scale: &Scale, value: &Value) -> f64 {
    match (scale, value) {
        (_, Value::Number(x)) => *x,
        (Scale::Names(names), Value::Text(name)) => names
            .iter()
            .position(|n| n == name)
            .map_or(f64::NAN, |i| i as f64),
        (Scale::Numeric, Value::Text(_)) => f64::NAN,
    }
}

/// Draws a figure with `draw` into the PNG `path`.
fn draw_to(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let fail = |message: String| PlotError::Draw {
        path: path.to_owned(),
        message,
    };
    if !register_font() {
        return Err(fail("the embedded font DejaVuSans.ttf is invalid".into()));
    }
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    draw(&root)
        .and_then(|()| root.present().map_err(|e| e.to_string()))
        .map_err(fail)
}

/// The range of `values` padded by 6 % (a unit either side of a single value, `[-1, 1]` for
/// none).
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (low, high) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if low < high {
        let pad = 0.06 * (high - low);
        (low - pad, high + pad)
    } else if low == high {
        let pad = if low == 0.0 { 1.0 } else { 0.1 * low.abs() };
        (low - pad, high + pad)
    } else {
        (-1.0, 1.0)
    }
}

/// A tick label of an axis spanning `span`: enough decimals to tell the ticks apart, trailing
/// zeros dropped.
fn tick_label(value: f64, span: f64) -> String {
    let decimals = (2 - span.abs().max(1e-12).log10().floor() as i32).clamp(0, 12) as usize;
    let text = format!("{:.*}", decimals, value + 0.0);
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".into() } else { text }
}

/// Draws the panels `panels` (y label, series, reference line) of a figure on `root`, in a
/// grid of two columns (one panel: the whole figure), with the x axis `x_label` of `scale`
/// and one legend (with `note` under it) beside the grid.
fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    scale: &Scale,
    panels: &[Panel<'_>],
    note: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = root.margin(10, 4, 4, 4).titled(title, (FONT, 30))?;
    let (grid, legend) = area.split_horizontally(SIZE.0 - LEGEND_WIDTH);
    let columns = if panels.len() > 1 { 2 } else { 1 };
    let rows = panels.len().div_ceil(columns);
    let cells = grid.split_evenly((rows, columns));
    let xs = || {
        panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)))
    };
    let (x_low, x_high) = match scale {
        Scale::Numeric => padded(xs()),
        Scale::Names(names) => (-0.5, names.len().max(1) as f64 - 0.5),
    };
    for (cell, panel) in cells.iter().zip(panels) {
        let Panel {
            y_label,
            series,
            reference,
        } = panel;
        let ys = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(reference.map(|r| r.0));
        let (y_low, y_high) = padded(ys);
        let mut chart = ChartBuilder::on(cell)
            .margin_left(8)
            .margin_right(16)
            .margin_top(12)
            .margin_bottom(4)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x_low..x_high, y_low..y_high)?;
        let x_span = x_high - x_low;
        let y_span = y_high - y_low;
        let x_tick = |x: &f64| match scale {
            Scale::Numeric => tick_label(*x, x_span),
            Scale::Names(names) => {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            }
        };
        let y_tick = |y: &f64| tick_label(*y, y_span);
        let x_labels = match scale {
            Scale::Numeric => 8,
            Scale::Names(names) => names.len().max(1),
        };
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .x_desc(x_label)
            .y_desc(*y_label)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .x_labels(x_labels)
            .y_labels(6)
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .draw()?;
        if let Some((y, _)) = reference {
            chart.draw_series(DashedLineSeries::new(
                [(x_low, *y), (x_high, *y)],
                6,
                4,
                REFERENCE.stroke_width(2),
            ))?;
        }
        for s in series {
            if s.line && s.points.len() > 1 {
                let style = s.color.stroke_width(2);
                if s.color == REFERENCE {
                    chart.draw_series(DashedLineSeries::new(
                        s.points.iter().copied(),
                        6,
                        4,
                        style,
                    ))?;
                } else {
                    chart.draw_series(
                        s.points
                            .windows(2)
                            .map(|pair| PathElement::new([pair[0], pair[1]], style)),
                    )?;
                }
            }
            if s.color != REFERENCE {
                chart.draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, 4, s.color.filled())),
                )?;
            }
        }
    }
    let (series, references): (&[Series], Vec<&str>) = (
        panels.first().map_or(&[][..], |p| p.series.as_slice()),
        panels
            .iter()
            .filter_map(|p| p.reference.map(|r| r.1))
            .collect(),
    );
    draw_legend(&legend, series, &references, note)
}

/// Draws the legend of a sweep figure in `area`: its series, its reference lines and `note`.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
    references: &[&str],
    note: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let (x0, x1) = (8, 44);
    let mut y = 60;
    for s in series {
        if s.color == REFERENCE {
            area.draw(&DashedPathElement::new(
                [(x0, y), (x1, y)],
                6,
                4,
                s.color.stroke_width(2),
            ))?;
        } else {
            if s.line {
                area.draw(&PathElement::new(
                    [(x0, y), (x1, y)],
                    s.color.stroke_width(2),
                ))?;
            }
            area.draw(&Circle::new(((x0 + x1) / 2, y), 4, s.color.filled()))?;
        }
        // The label, cut to the strip's width.
        let label: String = if s.label.chars().count() > 22 {
            s.label.chars().take(21).chain(['…']).collect()
        } else {
            s.label.clone()
        };
        area.draw(&Text::new(label, (x1 + 8, y), text.clone()))?;
        y += 26;
    }
    for label in references {
        area.draw(&DashedPathElement::new(
            [(x0, y), (x1, y)],
            6,
            4,
            REFERENCE.stroke_width(2),
        ))?;
        area.draw(&Text::new(label.to_string(), (x1 + 8, y), text.clone()))?;
        y += 26;
    }
    // The note, over as many lines as its words need.
    let mut line = String::new();
    y += 10;
    for word in note.split_whitespace() {
        if !line.is_empty() && line.len() + word.len() > 26 {
            area.draw(&Text::new(std::mem::take(&mut line), (x0, y), text.clone()))?;
            y += 20;
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        area.draw(&Text::new(line, (x0, y), text.clone()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbers(values: &[Value]) -> Vec<f64> {
        values
            .iter()
            .map(|v| match v {
                Value::Number(x) => *x,
                Value::Text(t) => panic!("{t} is not a number"),
            })
            .collect()
    }

    fn reason(text: &str) -> String {
        match Axis::parse(text) {
            Err(SweepError::Param { reason, .. }) => reason,
            other => panic!("{text}: {other:?}"),
        }
    }

    #[test]
    fn a_range_gives_n_evenly_spaced_values_with_both_ends() {
        let axis = Axis::parse("step_height=0.01:0.05:5").unwrap();
        assert_eq!(axis.param.key, "gait.step_height");
        let values = numbers(&axis.grid_values().unwrap());
        assert_eq!(values, [0.01, 0.02, 0.03, 0.04, 0.05]);
        assert_eq!(
            numbers(
                &Axis::parse("step_time = 1 : 3 : 5")
                    .unwrap()
                    .grid_values()
                    .unwrap()
            ),
            [1.0, 1.5, 2.0, 2.5, 3.0]
        );
        assert_eq!(
            numbers(
                &Axis::parse("friction=0.5:0.5:1")
                    .unwrap()
                    .grid_values()
                    .unwrap()
            ),
            [0.5]
        );
    }

    /// Property-like: over many ranges drawn at random, `n` values, the ends exact, evenly
    /// spaced and increasing.
    #[test]
    fn linspace_has_n_values_its_ends_and_even_steps() {
        let mut rng = SplitMix64(7);
        for _ in 0..2000 {
            let lo = (rng.uniform() - 0.5) * 10f64.powi((rng.uniform() * 8.0) as i32 - 4);
            let hi = lo + rng.uniform() * 10f64.powi((rng.uniform() * 8.0) as i32 - 4);
            let n = 2 + (rng.uniform() * 60.0) as usize;
            let xs = linspace(lo, hi, n);
            assert_eq!(xs.len(), n);
            assert_eq!((xs[0], xs[n - 1]), (lo, hi));
            let step = (hi - lo) / (n - 1) as f64;
            for (i, x) in xs.iter().enumerate() {
                let exact = lo + step * i as f64;
                assert!(
                    (x - exact).abs() <= 1e-11 * lo.abs().max(hi.abs()) + 1e-300,
                    "{lo}:{hi}:{n}, value {i}: {x} against {exact}"
                );
                assert!(lo <= *x && *x <= hi);
            }
            assert!(xs.windows(2).all(|w| w[0] <= w[1]), "{xs:?}");
        }
        assert_eq!(linspace(1.0, 1.0, 1), [1.0]);
        assert!(linspace(0.0, 1.0, 0).is_empty());
    }

    #[test]
    fn lists_take_numbers_names_and_booleans() {
        let axis = Axis::parse("gait=tripod, ripple").unwrap();
        assert_eq!(
            axis.grid_values().unwrap(),
            [Value::Text("tripod".into()), Value::Text("ripple".into())]
        );
        let axis = Axis::parse("step-length=0.02,0.04").unwrap();
        assert_eq!(axis.param.name, "step_length");
        assert_eq!(numbers(&axis.grid_values().unwrap()), [0.02, 0.04]);
        let axis = Axis::parse("robot.payload_mass=0.5").unwrap();
        assert_eq!(axis.param.name, "payload");
        let axis = Axis::parse("feedforward=true,false").unwrap();
        assert_eq!(axis.grid_values().unwrap().len(), 2);
        let axis = Axis::parse("seed=0:9:10").unwrap();
        assert_eq!(
            numbers(&axis.grid_values().unwrap()),
            linspace(0.0, 9.0, 10)
        );
    }

    #[test]
    fn bad_params_say_what_is_wrong() {
        let unknown = reason("speed=1:2:3");
        assert!(
            unknown.starts_with("unknown setting 'speed': allowed are duration,"),
            "{unknown}"
        );
        assert!(
            unknown.contains("step_height") && unknown.contains("gait"),
            "{unknown}"
        );
        for (text, needle) in [
            ("step_height", "is not NAME=VALUES"),
            ("=0.1", "names no setting"),
            ("step_height=", "gives no values"),
            ("step_height=0.01:0.05:5:2", "is not a range"),
            ("step_height=0.01:0.05:0", "0 values: N must be at least 1"),
            ("step_height=0.01:0.05:-1", "is not a whole number >= 1"),
            ("step_height=0.01:0.05:2.5", "is not a whole number >= 1"),
            (
                "step_height=0.01:0.05:1",
                "1 value cannot span 0.01 to 0.05",
            ),
            (
                "step_height=0.05:0.01:3",
                "low end 0.05 is above its high end 0.01",
            ),
            ("step_height=a:0.05:3", "'a' is not a number"),
            ("step_height=0.01:b:3", "'b' is not a number"),
            ("step_height=0.01,x", "'x' is not a number"),
            ("step_height=0.01,,0.02", "a value is empty"),
            ("step_height=:0.05:3", "a value is empty"),
            ("step_height=nan:1:3", "is not a finite number"),
            ("step_height=0:inf:3", "is not a finite number"),
            ("gait=0:1:2", "gait takes names, not a range"),
            ("gait=tripod,", "a value is empty"),
            ("samples=10.5,20", "samples takes whole numbers, not 10.5"),
            ("seed=0.5:3:2", "seed takes whole numbers, not 0.5"),
            ("feedforward=yes", "feedforward is true or false, not 'yes'"),
            ("duration=1:2:1000000", "at most 100000 runs"),
        ] {
            let got = reason(text);
            assert!(got.contains(needle), "{text}: {got}");
            assert!(!got.contains('\n'), "{text}: {got}");
        }
        // Whole ends, values between that are not.
        let axis = Axis::parse("samples=10:20:3").unwrap();
        assert_eq!(numbers(&axis.grid_values().unwrap()), [10.0, 15.0, 20.0]);
        let error = Axis::parse("samples=10:20:4")
            .unwrap()
            .grid_values()
            .unwrap_err();
        assert!(
            error.to_string().contains("samples takes whole numbers"),
            "{error}"
        );
    }

    #[test]
    fn the_params_are_read_together() {
        let axes = parse_params(&["step_height=0.01:0.05:5", "gait=tripod,ripple"]).unwrap();
        assert_eq!(axes.len(), 2);
        assert_eq!(
            parse_params(&["step_height=0.01", "gait.step_height=0.02"]).unwrap_err(),
            SweepError::Repeated {
                name: "step_height"
            }
        );
        let empty: [&str; 0] = [];
        let error = parse_params(&empty).unwrap_err().to_string();
        assert!(error.starts_with("nothing to sweep"), "{error}");
        assert!(error.contains("step_height"), "{error}");
    }

    #[test]
    fn the_grid_is_the_cartesian_product_and_random_points_stay_in_their_ranges() {
        let axes = parse_params(&["step_height=0.01:0.03:3", "gait=tripod,ripple"]).unwrap();
        let grid = points(&axes, Design::Grid).unwrap();
        assert_eq!(grid.len(), 6);
        assert_eq!(describe(&axes, &grid[0]), "step_height=0.01, gait=tripod");
        assert_eq!(describe(&axes, &grid[1]), "step_height=0.01, gait=ripple");
        assert_eq!(describe(&axes, &grid[5]), "step_height=0.03, gait=ripple");
        let no_count = parse_params(&["step_height=0.01:0.03"]).unwrap();
        let error = points(&no_count, Design::Grid).unwrap_err().to_string();
        assert!(
            error.contains("a grid needs the number of values"),
            "{error}"
        );
        let axes =
            parse_params(&["step_height=0.01:0.03", "samples=20:40", "gait=tripod,wave"]).unwrap();
        let random = Design::Random {
            samples: 500,
            seed: 3,
        };
        let drawn = points(&axes, random).unwrap();
        assert_eq!(drawn.len(), 500);
        assert_eq!(
            drawn,
            points(&axes, random).unwrap(),
            "the same seed, the same points"
        );
        let other = points(
            &axes,
            Design::Random {
                samples: 500,
                seed: 4,
            },
        )
        .unwrap();
        assert_ne!(drawn, other);
        let mut gaits = std::collections::BTreeSet::new();
        let mut samples = std::collections::BTreeSet::new();
        for point in &drawn {
            let [Value::Number(h), Value::Number(n), Value::Text(gait)] = &point[..] else {
                panic!("{point:?}");
            };
            assert!((0.01..=0.03).contains(h), "{h}");
            assert!((20.0..=40.0).contains(n) && n.fract() == 0.0, "{n}");
            samples.insert(*n as u32);
            gaits.insert(gait.clone());
        }
        assert_eq!(
            samples.len(),
            21,
            "every whole number of the range is drawn"
        );
        assert_eq!(gaits.len(), 2);
        let error = points(
            &axes,
            Design::Random {
                samples: 0,
                seed: 0,
            },
        )
        .unwrap_err();
        assert!(error.to_string().contains("--samples 0"), "{error}");
        let error = points(&[], random).unwrap_err();
        assert!(matches!(error, SweepError::Empty { .. }), "{error}");
        let big = parse_params(&["step_height=0:1:1000", "step_time=1:2:1000"]).unwrap();
        let error = points(&big, Design::Grid).unwrap_err().to_string();
        assert_eq!(
            error,
            "the sweep has 1000 x 1000 runs: at most 100000 are allowed (fewer values, or --samples)"
        );
    }

    #[test]
    fn every_param_sets_its_toml_key() {
        let base = RunConfig::default();
        for param in PARAMS.iter() {
            let value = match param.kind {
                Kind::Real => Value::Number(0.125),
                Kind::Integer => Value::Number(7.0),
                Kind::Bool => Value::Text("false".into()),
                Kind::Choice => Value::Text("x".into()),
                Kind::Path | Kind::Vector | Kind::Range | Kind::Table => {
                    unreachable!("swept: {}", param.name)
                }
            };
            let axes = [Axis {
                param,
                values: Values::List(vec![value.clone()]),
            }];
            let config = apply(&base, &axes, &[value]).unwrap();
            assert_ne!(config, base, "{} changes nothing", param.name);
            let toml = config.to_toml();
            let (section, key) = param.key.rsplit_once('.').unwrap_or(("", param.key));
            let expected = match param.kind {
                Kind::Real => format!("{key} = 0.125"),
                Kind::Integer => format!("{key} = 7"),
                Kind::Bool => format!("{key} = false"),
                Kind::Choice => format!("{key} = \"x\""),
                Kind::Path | Kind::Vector | Kind::Range | Kind::Table => {
                    unreachable!("swept: {}", param.name)
                }
            };
            let in_section = toml
                .split("\n[")
                .find(|part| section.is_empty() || part.starts_with(&format!("{section}]")))
                .unwrap();
            assert!(in_section.contains(&expected), "{}: {toml}", param.name);
        }
        let axes = parse_params(&["step_height=0.02", "payload=0.5", "forward=0.01"]).unwrap();
        let point = points(&axes, Design::Grid).unwrap().remove(0);
        let config = apply(&base, &axes, &point).unwrap();
        assert_eq!(config.gait.step_height, Some(0.02));
        assert_eq!(config.robot.payload_mass, 0.5);
        assert_eq!(config.command.forward, Some(0.01));
        // The file's type checks: a negative count.
        let axes = parse_params(&["samples=-3"]).unwrap();
        let error = apply(&base, &axes, &[Value::Number(-3.0)]).unwrap_err();
        assert!(error.contains("-3") && !error.contains('\n'), "{error}");
    }

    #[test]
    fn a_point_the_walk_refuses_is_named() {
        let base = RunConfig::default();
        let sweep = |params: &[&str]| {
            Sweep::new(&base, parse_params(params).unwrap(), Design::Grid).map(|s| s.len())
        };
        assert_eq!(
            sweep(&["step_height=0.02:0.03:2", "gait=tripod,ripple"]),
            Ok(4)
        );
        let error = sweep(&["step_height=0.02", "step_time=0.2:2:2"])
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("sweep point step_height=0.02, step_time=0.2: "),
            "{error}"
        );
        let error = sweep(&["friction=-1:1:3"]).unwrap_err().to_string();
        assert!(error.starts_with("sweep point friction=-1: "), "{error}");
        assert!(error.contains("friction"), "{error}");
        let error = sweep(&["gait=tripod,gallop"]).unwrap_err().to_string();
        assert_eq!(
            error,
            "sweep point gait=gallop: gait.gait = \"gallop\" is not one of: tripod, ripple, wave, tetrapod"
        );
        let error = sweep(&["payload=-1,0"]).unwrap_err().to_string();
        assert!(error.contains("payload mass (kg) = -1"), "{error}");
    }

    #[test]
    fn csv_fields_are_quoted_when_they_need_it() {
        assert_eq!(csv_field("ok"), "ok");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
        assert_eq!(csv_field(" padded"), "\" padded\"");
        let axes = parse_params(&["gait=tripod,ripple"]).unwrap();
        let points = points(&axes, Design::Grid).unwrap();
        let outcomes = [
            Outcome::not_run(),
            Outcome {
                status: Status::Failed,
                figures: None,
                error: Some("simulation diverged at step 3 (t = 0.0030 s): a, b".into()),
            },
        ];
        let text = csv(&axes, &points, &outcomes);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(
            lines[0].starts_with("gait,status,steps,simulated_time,distance,"),
            "{}",
            lines[0]
        );
        assert!(lines[0].ends_with(",events,error"), "{}", lines[0]);
        let empty = ",".repeat(FIGURE_COLUMNS.len());
        assert_eq!(lines[1], format!("tripod,not-run{empty},"));
        assert_eq!(
            lines[2],
            format!("ripple,failed{empty},\"simulation diverged at step 3 (t = 0.0030 s): a, b\"")
        );
    }

    #[test]
    fn ticks_and_the_pareto_front() {
        assert_eq!(tick_label(0.015, 0.04), "0.015");
        assert_eq!(tick_label(2.0, 2.0), "2");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(0.0005, 0.001), "0.0005");
        let front =
            pareto_front([(1.0, 0.1), (2.0, 0.05), (2.0, 0.3), (3.0, 0.2), (0.5, 0.0)].into_iter());
        assert_eq!(front, [(0.5, 0.0), (1.0, 0.1), (2.0, 0.3)]);
    }
}
