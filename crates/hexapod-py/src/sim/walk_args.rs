//! A walk's keywords (`rollout`'s, a batch world's): the simulation's settings with the
//! gait's, the durations, pushes, faults and recovery, or a TOML file's.

use hexapod_kin::{GaitParams, Robot as KinRobot, WalkCommand};
use hexapod_sim::SimError;
use hexapod_sim::app::run::{RobotSection, RunConfig};
use hexapod_sim::control::FeedforwardFeet;
use hexapod_sim::walk::WalkConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::common::convert::{Input, value_error, wrong_type};
use crate::common::options::{
    Options, SIM_KEYWORDS, WALK_KEYWORDS, one_of, parse_faults, parse_pushes, parse_recovery,
    sim_config, steps_of,
};
use crate::gait::GaitArgs;

/// A walk's settings, parsed, with what its errors need.
pub(crate) struct WalkArgs {
    /// The walk.
    pub(crate) config: WalkConfig,
    /// Its gait parameters as given.
    gait: GaitArgs,
}

impl WalkArgs {
    /// Parses the keywords of `rollout` ([`WALK_KEYWORDS`] and [`SIM_KEYWORDS`]) for a walk
    /// of `robot`; the ones not given keep [`WalkConfig::paper`]'s values, with its gait
    /// fitted to the robot ([`GaitParams::for_robot`]: the paper's own for the PhantomX). A
    /// `None` given for a keyword whose default is `None` counts as not given. An unknown
    /// keyword is a `TypeError` naming `function`.
    pub(crate) fn parse<'py>(
        py: Python<'py>,
        items: Option<&Bound<'py, PyDict>>,
        function: &str,
        robot: &KinRobot,
    ) -> PyResult<Self> {
        let options = Options::new(py, items, "")?;
        let mut config = WalkConfig::paper();
        let paper = GaitParams::for_robot(robot);
        if let Some(duration) = options.float("duration")? {
            config.duration = duration;
        }
        if let Some(settle_time) = options.float("settle_time")? {
            config.settle_time = settle_time;
        }
        let gait = options.optional("gait")?;
        let samples = options.optional("samples")?;
        let neutral_feet = options.optional("neutral_feet")?;
        let ramp_time = match options.optional("ramp_time")? {
            Some(value) => Some(
                value
                    .extract::<f64>()
                    .map_err(|_| wrong_type("ramp_time", "a float or None", &value))?,
            ),
            None => None,
        };
        let gait = GaitArgs::parse(
            gait.as_ref(),
            options.float("step_length")?.unwrap_or(paper.step_length),
            options.float("step_height")?.unwrap_or(paper.step_height),
            options.float("step_time")?.unwrap_or(paper.step_time),
            samples.as_ref(),
            options
                .string("support")?
                .as_deref()
                .unwrap_or(paper.support.name()),
            ramp_time,
            neutral_feet.as_ref(),
        )?;
        config.gait = gait.params;
        if let Some(command) = options.optional("command")? {
            let (command, _) = Input::with_shape(&command, "command", &[&[Some(3)]])?;
            if let &[forward, sideways, yaw_rate] = command.data()? {
                config.command = Some(WalkCommand::new(forward, sideways, yaw_rate));
            }
        }
        if let Some(feedforward) = options.flag("feedforward")? {
            config.feedforward = feedforward;
        }
        if let Some(name) = options.string("feedforward_feet")? {
            config.feedforward_feet = FeedforwardFeet::from_name(&name).ok_or_else(|| {
                let allowed = one_of(&FeedforwardFeet::ALL.map(FeedforwardFeet::name));
                value_error(format!("feedforward_feet must be {allowed}, got '{name}'"))
            })?;
        }
        if let Some(cross_checks) = options.flag("cross_checks")? {
            config.cross_checks = cross_checks;
        }
        if let Some(pushes) = options.optional("pushes")? {
            config.pushes = parse_pushes(&pushes)?;
        }
        if let Some(faults) = options.optional("faults")? {
            config.faults = parse_faults(&faults)?;
        }
        if let Some(recovery) = options.optional("recovery")? {
            config.recovery = parse_recovery(py, &recovery)?;
        }
        config.sim = sim_config(&options)?;
        options.finish(function, &[&WALK_KEYWORDS, &SIM_KEYWORDS])?;
        Ok(Self { config, gait })
    }

    /// The walk of a `walk` configuration: `text` is the TOML that `walk --config` reads,
    /// parsed and checked by [`RunConfig::from_toml`] and [`RunConfig::walk_config`]; with
    /// the robot of its `urdf`, if set ([`RunConfig::robot`]). Their errors are `ValueError`s
    /// with the Rust message after `"config: "`.
    pub(crate) fn from_toml(text: &str) -> PyResult<(Self, Option<KinRobot>, RobotSection)> {
        let error = |e: SimError| value_error(format!("config: {e}"));
        let run = RunConfig::from_toml(text).map_err(error)?;
        let config = run.walk_config().map_err(error)?;
        let robot = match run.urdf {
            // With its payload, if any.
            Some(_) => Some(run.robot().map_err(error)?),
            None => None,
        };
        let gait = GaitArgs::from_params(config.gait);
        Ok((Self { config, gait }, robot, run.robot))
    }

    /// The steps the walk records. A settling or a walk of more than [`MAX_STEPS`] steps is
    /// refused, once the durations and the world pass the rollout's own checks (whose errors,
    /// from the rollout, come first; 0 until then).
    pub(crate) fn steps(&self) -> PyResult<usize> {
        let c = &self.config;
        let valid = |t: f64| t.is_finite() && t >= 0.0;
        if !(valid(c.duration) && valid(c.settle_time)) || c.sim.validate().is_err() {
            return Ok(0);
        }
        steps_of("settle_time", c.settle_time, c.sim.time_step)?;
        steps_of("duration", c.duration, c.sim.time_step)
    }

    /// The message of a rollout error: the Rust one, with a negative `samples` as given.
    pub(crate) fn message(&self, error: &SimError) -> String {
        match error {
            SimError::Gait(gait) => {
                error
                    .to_string()
                    .replacen(&gait.to_string(), &self.gait.message(gait), 1)
            }
            _ => error.to_string(),
        }
    }
}
