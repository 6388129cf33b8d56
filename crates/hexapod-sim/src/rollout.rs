//! A walk run natively: the gait engine's joint targets fed to the servos at every step, from
//! the robot settled on the ground in its standing pose, with two cross-checks each step:
//!
//! - the force distributor's quasi-static prediction of the ground forces for the feet that
//!   are down (`hexapod_dyn::ForceDistributor`), beside the measured ones;
//! - the Newton-Euler joint torques of the measured motion with the measured foot forces at
//!   their contact points (the paper's Eq. 11, `hexapod_dyn::rnea_with_foot_wrenches`), beside
//!   the applied ones.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use hexapod_dyn::joint_effort_limits;
use hexapod_kin::{
    GaitParams, GaitPlanner, GaitSample, Interval, JointVector, LegId, LegPhase, NUM_LEGS, Robot,
    WalkCommand, support_margin,
};
use nalgebra::Vector3;

use crate::config::check_duration;
use crate::control::{Checks, Command, ControlInput, Controller, GaitController};
use crate::fault::{FaultKind, ScheduledFault};
use crate::recovery::{Detector, Recovery, Reference, WalkEvent, WalkEventKind};
use crate::{Engine, RobotBody, Sensors, SimConfig, SimError, Simulation, Wrench, WrenchFrame};

/// The most steps (settling and walk) a rollout runs: it keeps every step in memory, about
/// 2 kB each. Longer runs step a [`Simulation`] directly.
pub const MAX_STEPS: u64 = 2_000_000;

/// Which feet the feed-forward plans the ground's forces for (serialized by its
/// [`FeedforwardFeet::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedforwardFeet {
    /// The feet that are down at the start of the step. A foot the gait has just lifted keeps
    /// its share of the weight until it leaves the ground.
    #[default]
    Down,
    /// The feet that are down and in the gait's stance: a foot is unloaded as soon as the gait
    /// lifts it. On the paper's walk the swing feet then carry half as much (1.6 against
    /// 3.2 N), and the robot walks 80 % of the plan against 81 % (README, "The paper's walk").
    DownInStance,
}

impl FeedforwardFeet {
    /// Every choice.
    pub const ALL: [FeedforwardFeet; 2] = [FeedforwardFeet::Down, FeedforwardFeet::DownInStance];

    /// The choice's name in configurations (TOML, Python): `down` or `down-in-stance`.
    pub fn name(self) -> &'static str {
        match self {
            FeedforwardFeet::Down => "down",
            FeedforwardFeet::DownInStance => "down-in-stance",
        }
    }

    /// The choice of this [`FeedforwardFeet::name`].
    pub fn from_name(name: &str) -> Option<FeedforwardFeet> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// A push on the robot during a walk: a force on one body for a time window.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// Walk time (s, from the start of the walk, >= 0) of the first step it acts in (rounded
    /// to a whole step).
    pub time: f64,
    /// How long it acts (s, rounded to whole steps).
    pub duration: f64,
    /// The force (N, world axes).
    pub force: Vector3<f64>,
    /// The body it acts on (default the base, `base_link`).
    #[serde(default = "base_body")]
    pub body: RobotBody,
    /// Where on the body (m, its own frame; default its origin).
    #[serde(default)]
    pub point: Vector3<f64>,
}

fn base_body() -> RobotBody {
    RobotBody::Base
}

impl Push {
    /// A push of `force` (N, world axes) on the base's origin from `time` for `duration` (s).
    pub fn on_base(time: f64, duration: f64, force: Vector3<f64>) -> Push {
        Push {
            time,
            duration,
            force,
            body: RobotBody::Base,
            point: Vector3::zeros(),
        }
    }

    /// The push's wrench.
    pub fn wrench(&self) -> Wrench {
        Wrench {
            body: self.body,
            force: self.force,
            torque: Vector3::zeros(),
            point: self.point,
            frame: WrenchFrame::World,
        }
    }

    /// Checks the time, the duration and the force.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, value) in [("push time", self.time), ("push duration", self.duration)] {
            check_duration(name, value, Interval::NON_NEGATIVE)?;
        }
        self.wrench().validate()
    }
}

/// A walk experiment. Serialized with its field names; a missing field is the paper's
/// ([`WalkConfig::paper`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkConfig {
    /// The simulated world.
    pub sim: SimConfig,
    /// The gait.
    pub gait: GaitParams,
    /// The command, given at the start of the walk (the planner blends it in over its ramp
    /// time). `None`: straight ahead at the largest speed the step length allows.
    pub command: Option<WalkCommand>,
    /// Walking time (s, >= 0).
    pub duration: f64,
    /// Standing time before the walk (s, >= 0), for the robot to settle on its feet.
    pub settle_time: f64,
    /// Add the Newton-Euler torques of the planned motion, with the distributor's forces, to
    /// the servos' duty (computed-torque feed-forward).
    pub feedforward: bool,
    /// The feet whose forces the feed-forward plans.
    pub feedforward_feet: FeedforwardFeet,
    /// Run the distributor and Newton-Euler cross-checks every step.
    pub cross_checks: bool,
    /// Pushes on the robot during the walk.
    pub pushes: Vec<Push>,
    /// Faults during the walk ([`crate::fault`]).
    pub faults: Vec<ScheduledFault>,
    /// How the walk answers them.
    pub recovery: Recovery,
}

impl WalkConfig {
    /// The paper's experiment: tripod, step length 40 mm, step height 30 mm, step time 2 s, 41
    /// samples, `Paper` support, straight ahead at the largest speed, 10 s on level ground,
    /// after 0.5 s of settling; cross-checks and feed-forward on (without it the servos'
    /// compliance lets the body sag 2 mm and the swing feet scuff: 76 % of the distance
    /// instead of 81 %).
    pub fn paper() -> Self {
        Self {
            sim: SimConfig::default(),
            gait: GaitParams::paper(),
            command: None,
            duration: 10.0,
            settle_time: 0.5,
            feedforward: true,
            feedforward_feet: FeedforwardFeet::Down,
            cross_checks: true,
            pushes: Vec::new(),
            faults: Vec::new(),
            recovery: Recovery::default(),
        }
    }
}

impl Default for WalkConfig {
    /// [`WalkConfig::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

/// One step of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkSample {
    /// What the sensors read at the end of the step (time from the start of the walk).
    pub sensors: Sensors,
    /// The joint targets of the step (rad).
    pub target: JointVector,
    /// The feed-forward torques added to the duty (N.m; zero without feed-forward). With a
    /// controller that commands torques, those torques, and `target` the measured angles.
    pub feedforward: JointVector,
    /// The sum of the external forces (pushes) acting over the step (N, world axes).
    pub external_force: Vector3<f64>,
    /// Which legs the gait (the walk's plan, whatever the controller) has in stance.
    pub stance: [bool; NUM_LEGS],
    /// Gait cycle phase in `[0, 1)`.
    pub cycle_phase: f64,
    /// The planned body position (m, world frame; the planner's ground is the simulation's
    /// start height, so compare x and y).
    pub planned_position: Vector3<f64>,
    /// The distributor's prediction of the ground force on each foot (N, world frame) for
    /// the feet in contact at the start of the step, quasi-static; `None` without
    /// cross-checks or when the distributor finds no forces (fewer than three feet down, the
    /// centre of mass outside their polygon...).
    pub predicted_forces: Option<[Vector3<f64>; NUM_LEGS]>,
    /// The Newton-Euler joint torques (N.m) of the step's motion with the measured foot
    /// forces: `rnea(q, v, (v' - v) / dt) - J^T F` at the start state `(q, v)`; `None`
    /// without cross-checks.
    pub newton_euler_torque: Option<JointVector>,
}

/// A whole walk.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkSeries {
    /// The configuration it ran.
    pub config: WalkConfig,
    /// The command it walked (the resolved [`WalkConfig::command`]).
    pub command: WalkCommand,
    /// The robot's weight (N).
    pub weight: f64,
    /// Each joint's stall torque (N.m, leg-major): its URDF effort limit.
    pub stall_torque: JointVector,
    /// The sensors at the end of the settling, where the walk starts (time 0).
    pub start: Sensors,
    /// One sample per step of the walk.
    pub samples: Vec<WalkSample>,
    /// Whether the caller stopped the walk before its end.
    pub interrupted: bool,
    /// What happened during the walk: faults, their detection, re-plans.
    pub events: Vec<WalkEvent>,
}

/// What a rollout tells its observer after each step.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// The state the walk started from (at time 0, after the settling).
    pub start: &'a Sensors,
    /// The step just done.
    pub sample: &'a WalkSample,
    /// Steps done and steps in all.
    pub step: usize,
    /// See `step`.
    pub steps: usize,
    /// What happened since the last call (faults, detections, re-plans).
    pub events: &'a [WalkEvent],
}

/// Checks the walk `config` on `robot` without running it: durations, the world's settings
/// and its build from the robot's geometry, the gait and the command. Returns the command it
/// resolves to.
pub fn check(robot: &Robot, config: &WalkConfig) -> Result<WalkCommand, SimError> {
    let (_, command, _) = planner_and_command(robot, config)?;
    Simulation::new(robot, config.sim)?;
    Ok(command)
}

/// The walk's planner and command, checked, and on a ground the legs cannot take up, why the
/// planner plans for level ground instead.
pub(crate) fn planner_and_command(
    robot: &Robot,
    config: &WalkConfig,
) -> Result<(GaitPlanner, WalkCommand, Option<String>), SimError> {
    config.sim.validate()?;
    let longest = MAX_STEPS as f64 * config.sim.time_step;
    let walk_range = Interval::closed(config.sim.time_step, longest);
    check_duration("duration", config.duration, walk_range)?;
    check_duration(
        "settle_time",
        config.settle_time,
        Interval::closed(0.0, longest),
    )?;
    for push in &config.pushes {
        push.validate()?;
    }
    for fault in &config.faults {
        check_duration("fault time", fault.time, Interval::NON_NEGATIVE)?;
        fault.fault.validate()?;
    }
    config.recovery.validate()?;
    if config.pushes.len() > crate::MAX_WRENCHES {
        return Err(SimError::TooManyWrenches {
            max: crate::MAX_WRENCHES,
        });
    }
    let steps = ((config.duration + config.settle_time) / config.sim.time_step).round();
    if steps > MAX_STEPS as f64 {
        return Err(SimError::TooLong {
            steps: steps as u64,
            max: MAX_STEPS,
        });
    }
    let planner = GaitPlanner::new(robot, config.gait)?;
    let command = config
        .command
        .unwrap_or_else(|| WalkCommand::forward(planner.max_forward_speed()));
    planner.check_joint_rates(&command)?;
    if config.sim.terrain == crate::Terrain::Flat {
        return Ok((planner, command, None));
    }
    // Footholds on the ground, the body level above it; where the legs cannot reach that (a
    // slope over about 0.28 rad for the PhantomX), the level plan, the body tilting with the
    // ground.
    let ground = std::sync::Arc::new(crate::Ground::new(&config.sim.terrain)?);
    let on_ground = planner.clone().with_ground(ground);
    match on_ground.check_joint_rates(&command) {
        Ok(()) => Ok((on_ground, command, None)),
        Err(error @ hexapod_kin::GaitError::Kinematics { .. }) => {
            Ok((planner, command, Some(error.to_string())))
        }
        Err(error) => Err(error.into()),
    }
}

/// Runs the walk `config` on `robot`: builds the world, settles the robot standing for
/// `settle_time`, then walks for `duration` under the walk's own [`GaitController`], calling
/// `observe` after every step (return `ControlFlow::Break` to stop early: the series so far
/// is returned, marked interrupted). Everything is checked before the first step; an error
/// during the walk (a divergence) is returned as it is, the series lost:
/// [`rollout_keeping_partial`] keeps it.
pub fn rollout(
    robot: &Robot,
    config: &WalkConfig,
    observe: impl FnMut(Progress<'_>) -> ControlFlow<()>,
) -> Result<WalkSeries, SimError> {
    match rollout_keeping_partial(robot, config, observe)? {
        (series, None) => Ok(series),
        (_, Some(error)) => Err(error),
    }
}

/// [`rollout`], keeping the series when an error stops the walk midway: `Err` only for what
/// the checks before the first step refuse; otherwise the series up to the last good step
/// and the error that ended it, if any.
pub fn rollout_keeping_partial(
    robot: &Robot,
    config: &WalkConfig,
    observe: impl FnMut(Progress<'_>) -> ControlFlow<()>,
) -> Result<(WalkSeries, Option<SimError>), SimError> {
    let mut controller = GaitController::new(robot, config)?;
    rollout_controlled(robot, config, &mut controller, observe)
}

/// The walk `config` on `robot` with `controller` driving the servos at every step of the
/// walk (the settling holds the gait's standing pose), recorded as [`rollout`] records the
/// walk's own: the gait is planned as a reference (its targets, stance and phase are in each
/// [`ControlInput`] and [`WalkSample`]), the cross-checks and pushes are the config's. As
/// [`rollout_keeping_partial`], the series up to the last good step and the error that ended
/// it; an error of the controller ends it too.
pub fn rollout_controlled(
    robot: &Robot,
    config: &WalkConfig,
    controller: &mut dyn Controller,
    mut observe: impl FnMut(Progress<'_>) -> ControlFlow<()>,
) -> Result<(WalkSeries, Option<SimError>), SimError> {
    let (planner, command, level_plan) = planner_and_command(robot, config)?;
    let mut sim = Simulation::new(robot, config.sim)?;
    let mut checks = if config.cross_checks {
        Some(Checks::new(robot, &config.sim)?)
    } else {
        None
    };

    let dt = config.sim.time_step;
    let walk_steps = (config.duration / dt).round() as usize;
    let mut samples = Vec::new();
    // Refused memory is an error before anything runs, not an abort (a 2000 s walk keeps
    // 3.6 GB).
    samples
        .try_reserve_exact(walk_steps)
        .map_err(|_| SimError::OutOfMemory {
            what: format!("the walk's {walk_steps} samples"),
            bytes: (walk_steps as u64).saturating_mul(std::mem::size_of::<WalkSample>() as u64),
        })?;

    let walk_command = command;
    let mut reference = Reference::new(planner, command);
    let mut plan = GaitSample::default();
    reference.evaluate(0.0, &mut plan)?;
    // A divergence while settling ends the walk before its first step, as one during it does.
    let mut failure = sim.hold(&plan.q, config.settle_time).err();
    // Times are from the start of the walk, the end of the settling.
    let start = Sensors {
        time: 0.0,
        ..*sim.sensors()
    };
    let settle_steps = sim.steps();
    reference.walk()?;

    let steps = if failure.is_some() { 0 } else { walk_steps };
    let at_step = |time: f64| (time / dt).round() as usize;
    let mut detector = Detector::new(config.recovery);
    let mut found = Vec::new();
    let mut events: Vec<WalkEvent> = level_plan
        .map(|reason| WalkEvent {
            time: 0.0,
            kind: WalkEventKind::LevelPlan(reason),
        })
        .into_iter()
        .collect();
    let mut reported = 0;
    let mut working = [true; NUM_LEGS];
    let mut interrupted = false;
    for step in 1..=steps {
        let mut advance = || -> Result<WalkSample, SimError> {
            let time = (step - 1) as f64 * dt;
            for push in config.pushes.iter().filter(|p| at_step(p.time) == step - 1) {
                sim.apply_wrench(push.wrench(), push.duration)?;
            }
            for fault in config.faults.iter().filter(|f| at_step(f.time) == step - 1) {
                sim.apply_fault(&fault.fault)?;
                if let (FaultKind::Lost, Some(checks)) = (fault.fault.kind, checks.as_mut()) {
                    checks.set_robot(sim.loaded_robot());
                }
                detector.fault(time, fault.fault.leg);
                events.push(WalkEvent {
                    time,
                    kind: WalkEventKind::Fault(fault.fault),
                });
            }
            reference.evaluate(step as f64 * dt, &mut plan)?;
            let before = *sim.sensors();
            let predicted = checks
                .as_mut()
                .and_then(|checks| checks.predict(&checks.request(&before)));
            let input = ControlInput {
                sensors: &before,
                time,
                gait: &plan,
                predicted_forces: predicted.as_ref(),
                working,
                robot: sim.loaded_robot(),
            };
            let command = controller.control(&input)?;
            let external_force = sim.external_force();
            let (target, feedforward, after) = match command {
                Command::Targets {
                    targets,
                    feedforward,
                } => {
                    let after = *sim.step(&targets, feedforward.as_ref())?;
                    (
                        targets,
                        feedforward.unwrap_or_else(JointVector::zeros),
                        after,
                    )
                }
                Command::Torques(torques) => {
                    let after = *sim.step_torques(&torques)?;
                    (before.q, torques, after)
                }
            };
            let newton_euler_torque = checks
                .as_mut()
                .and_then(|checks| checks.newton_euler(&before, &after, dt));
            let mut sensors = after;
            sensors.time = (sim.steps() - settle_steps) as f64 * dt;
            let sample = WalkSample {
                sensors,
                target,
                feedforward,
                external_force,
                stance: plan.phases.map(|p| p == LegPhase::Stance),
                cycle_phase: plan.cycle_phase,
                planned_position: plan.body_pose.position,
                predicted_forces: predicted,
                newton_euler_torque,
            };
            let targets = matches!(command, Command::Targets { .. }).then_some(&target);
            detector.update(sensors.time, dt, targets, &sensors.q, &mut found);
            for (leg, how) in found.drain(..) {
                events.push(WalkEvent {
                    time: sensors.time,
                    kind: WalkEventKind::Detected { leg, how },
                });
            }
            if config.recovery.replan && detector.known() != working.map(|w| !w) {
                working = detector.known().map(|k| !k);
                let replanned = GaitPlanner::for_working_legs(
                    robot,
                    *reference.planner().params(),
                    working,
                    &walk_command,
                );
                let kind = match replanned {
                    Ok(new) => {
                        let kind = WalkEventKind::Replanned {
                            working,
                            body_shift: new.body_shift,
                            sways: new.sways,
                            margin: new.margin,
                            command: new.command,
                        };
                        reference.switch(new, sensors.time, &plan, config.recovery.transition_time);
                        kind
                    }
                    Err(error) => WalkEventKind::ReplanFailed(error.to_string()),
                };
                events.push(WalkEvent {
                    time: sensors.time,
                    kind,
                });
                if let Some(checks) = checks.as_mut() {
                    checks.count_on(working);
                }
            }
            Ok(sample)
        };
        match advance() {
            Ok(sample) => samples.push(sample),
            Err(error) => {
                failure = Some(error);
                break;
            }
        }
        let progress = Progress {
            start: &start,
            sample: samples.last().expect("a sample was just pushed"),
            step,
            steps,
            events: &events[reported..],
        };
        reported = events.len();
        if observe(progress).is_break() {
            interrupted = true;
            break;
        }
    }
    let series = WalkSeries {
        config: config.clone(),
        command,
        weight: robot.total_mass() * config.sim.gravity,
        stall_torque: {
            let limits = joint_effort_limits(robot);
            JointVector::from_fn(|j, _| limits[j / 3][j % 3])
        },
        start,
        samples,
        interrupted,
        events,
    };
    Ok((series, failure))
}

/// Runs many walks on the available cores (one thread per core, each taking the next walk
/// in turn): results in the order of `configs`.
pub fn rollout_batch(robot: &Robot, configs: &[WalkConfig]) -> Vec<Result<WalkSeries, SimError>> {
    let walks: Vec<(&Robot, &WalkConfig)> = configs.iter().map(|c| (robot, c)).collect();
    rollout_batch_map(&walks, &AtomicBool::new(false), |result| result)
}

/// An observer of [`rollout`] that stops the walk once `cancel` is set.
pub fn until(cancel: &AtomicBool) -> ControlFlow<()> {
    if cancel.load(Ordering::Relaxed) {
        ControlFlow::Break(())
    } else {
        ControlFlow::Continue(())
    }
}

/// Runs the walks `walks` (a robot and a walk each) on the available cores, as
/// [`rollout_batch`], turning each result into what `keep` makes of it on the thread that ran
/// it (a summary, say, so that the walk's samples are freed at once): results in the order
/// of `walks`. Once `cancel` is set (by a signal handler, say), the walks running stop as an
/// observer's break stops them (interrupted) and those not started stop at their first step.
pub fn rollout_batch_map<T: Send>(
    walks: &[(&Robot, &WalkConfig)],
    cancel: &AtomicBool,
    keep: impl Fn(Result<WalkSeries, SimError>) -> T + Sync,
) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(walks.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<Option<T>> = (0..walks.len()).map(|_| None).collect();
    let slots = std::sync::Mutex::new(&mut results);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some((robot, config)) = walks.get(i) else {
                        break;
                    };
                    let result = keep(rollout(robot, config, |_| until(cancel)));
                    slots.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(result);
                }
            });
        }
    });
    results
        .into_iter()
        .map(|r| r.expect("every walk was run"))
        .collect()
}

/// The figures of merit of a walk: what the paper reports and what the cross-checks give.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkSummary {
    /// The engine that simulated the walk.
    pub engine: Engine,
    /// Steps summarized.
    pub steps: usize,
    /// Walked time (s).
    pub duration: f64,
    /// Distance the base moved in the ground plane (m), and the planner's distance for the
    /// same time.
    pub distance: f64,
    /// See `distance` (m).
    pub planned_distance: f64,
    /// The robot's weight (N).
    pub weight: f64,
    /// Fraction of the steps where the feet on the ground are exactly the legs the gait has
    /// in stance (the rest are load transfers, with lifting or landing feet still loaded).
    pub matched_fraction: f64,
    /// Mean, over the matched steps, of the sum of the stance legs' normal forces over the
    /// weight.
    pub stance_sum_ratio: f64,
    /// Fraction of the matched steps where that sum is within 5 % of the weight.
    pub stance_sum_within_5_percent: f64,
    /// Mean normal force (N) on the legs the gait has in swing, per step, over all steps.
    pub swing_force: f64,
    /// Each leg's mean normal force (N) while the gait has it in stance, over the matched
    /// steps.
    pub stance_normal_force: [f64; NUM_LEGS],
    /// The largest `|torque|` (N.m) of each joint, leg-major.
    pub peak_torque: JointVector,
    /// The servos' absolute mechanical work (J): `sum |torque * rate| dt` over the joints and
    /// steps, what the walk costs in energy before the motors' losses.
    pub energy: f64,
    /// The least static stability margin (m) over the steps: the distance from the measured
    /// centre of mass's vertical projection to the nearest edge of the support polygon of the
    /// feet in contact ([`hexapod_kin::support_margin`]; negative outside it, `-inf` with no
    /// foot down).
    pub stability_margin: f64,
    /// Each joint's stall torque (N.m, leg-major), what `peak_torque` compares with.
    pub stall_torque: JointVector,
    /// Mean horizontal speed (m/s) of the feet in contact: slip.
    pub slip_speed: f64,
    /// Range of the base height (m): lowest and highest.
    pub height_range: (f64, f64),
    /// Ranges (rad) of the base roll and pitch: lowest and highest.
    pub roll_range: (f64, f64),
    /// See `roll_range`.
    pub pitch_range: (f64, f64),
    /// RMS difference (N) between the distributor's and the measured normal forces of the
    /// stance feet (along each contact's normal: world z on flat ground), over the matched
    /// steps with a prediction (three feet down for a tripod: statically determinate), and the
    /// number of those steps.
    pub distributor_normal_rms: f64,
    /// See `distributor_normal_rms`.
    pub distributor_steps: usize,
    /// RMS (N) of the measured normal forces over the same feet and steps, for scale.
    pub measured_normal_rms: f64,
    /// RMS difference (N.m) between the Newton-Euler and the applied joint torques, and the
    /// RMS of the applied torques, over the steps with the check.
    pub newton_euler_rms: f64,
    /// See `newton_euler_rms`.
    pub applied_torque_rms: f64,
    /// The pushes of the walk.
    pub pushes: Vec<Push>,
    /// What happened during the walk: faults, their detection, re-plans.
    pub events: Vec<WalkEvent>,
}

impl WalkSeries {
    /// The figures of merit of this walk.
    pub fn summary(&self) -> WalkSummary {
        let n = self.samples.len().max(1) as f64;
        let dt = self.config.sim.time_step;
        let end = self.samples.last().map_or(&self.start, |s| &s.sensors);
        let planned_end = self
            .samples
            .last()
            .map_or(Vector3::zeros(), |s| s.planned_position);
        let weight = self.weight;
        let mut stance_sum = 0.0;
        let mut within = 0usize;
        let mut matched = 0usize;
        let mut swing = 0.0;
        let mut leg_sum = [0.0; NUM_LEGS];
        let mut leg_count = [0usize; NUM_LEGS];
        let mut peak = JointVector::zeros();
        let (mut energy, mut margin) = (0.0, f64::INFINITY);
        let (mut slip, mut slip_count) = (0.0, 0usize);
        let mut height = (f64::INFINITY, f64::NEG_INFINITY);
        let mut roll = height;
        let mut pitch = height;
        let (mut dist_sq, mut meas_sq, mut dist_n, mut dist_steps) = (0.0, 0.0, 0usize, 0usize);
        let (mut ne_sq, mut tau_sq, mut ne_n) = (0.0, 0.0, 0usize);
        let widen = |r: &mut (f64, f64), x: f64| *r = (r.0.min(x), r.1.max(x));
        for (k, s) in self.samples.iter().enumerate() {
            let sensors = &s.sensors;
            let previous = k
                .checked_sub(1)
                .map_or(&self.start, |k| &self.samples[k].sensors);
            let is_matched = sensors.contacts() == s.stance;
            let mut sum = 0.0;
            for (i, foot) in sensors.feet.iter().enumerate() {
                let fz = foot.normal_force.norm();
                if s.stance[i] {
                    sum += fz;
                    if is_matched {
                        leg_sum[i] += fz;
                        leg_count[i] += 1;
                    }
                } else {
                    swing += fz;
                }
                if foot.in_contact {
                    let velocity = (foot.position - previous.feet[i].position) / dt;
                    slip += velocity.xy().norm();
                    slip_count += 1;
                }
            }
            if is_matched {
                matched += 1;
                stance_sum += sum / weight;
                if (sum / weight - 1.0).abs() <= 0.05 {
                    within += 1;
                }
            }
            for j in 0..peak.len() {
                peak[j] = peak[j].max(sensors.torque[j].abs());
            }
            energy += sensors.servo_power() * dt;
            let mut feet = [(nalgebra::Vector2::zeros(), LegId::LeftFront); NUM_LEGS];
            let mut down = 0;
            for (leg, foot) in LegId::ALL.into_iter().zip(&sensors.feet) {
                if foot.in_contact {
                    feet[down] = (foot.contact_point.xy(), leg);
                    down += 1;
                }
            }
            margin = margin.min(support_margin(&mut feet[..down], &sensors.com.xy()).0);
            let (r, p, _) = sensors.base_pose().rpy();
            widen(&mut height, sensors.base_position.z);
            widen(&mut roll, r);
            widen(&mut pitch, p);
            if let (true, Some(predicted)) = (is_matched, &s.predicted_forces) {
                dist_steps += 1;
                for (i, foot) in sensors.feet.iter().enumerate() {
                    if foot.in_contact {
                        // Along the contact's normal (world z on flat ground).
                        let measured = foot.normal_force.norm();
                        let normal = foot.normal_force / measured.max(f64::MIN_POSITIVE);
                        dist_sq += (predicted[i].dot(&normal) - measured).powi(2);
                        meas_sq += measured.powi(2);
                        dist_n += 1;
                    }
                }
            }
            if let Some(ne) = &s.newton_euler_torque {
                ne_sq += (ne - sensors.torque).norm_squared();
                tau_sq += sensors.torque.norm_squared();
                ne_n += ne.len();
            }
        }
        let rms = |sq: f64, n: usize| {
            if n > 0 {
                (sq / n as f64).sqrt()
            } else {
                f64::NAN
            }
        };
        WalkSummary {
            engine: self.config.sim.engine,
            steps: self.samples.len(),
            duration: self.samples.len() as f64 * dt,
            distance: (end.base_position - self.start.base_position).xy().norm(),
            planned_distance: planned_end.xy().norm(),
            weight,
            matched_fraction: matched as f64 / n,
            stance_sum_ratio: stance_sum / matched.max(1) as f64,
            stance_sum_within_5_percent: within as f64 / matched.max(1) as f64,
            swing_force: swing / n,
            stance_normal_force: std::array::from_fn(|i| leg_sum[i] / leg_count[i].max(1) as f64),
            peak_torque: peak,
            energy,
            stability_margin: if self.samples.is_empty() {
                f64::NAN
            } else {
                margin
            },
            stall_torque: self.stall_torque,
            slip_speed: if slip_count > 0 {
                slip / slip_count as f64
            } else {
                0.0
            },
            height_range: height,
            roll_range: roll,
            pitch_range: pitch,
            distributor_normal_rms: rms(dist_sq, dist_n),
            distributor_steps: dist_steps,
            measured_normal_rms: rms(meas_sq, dist_n),
            newton_euler_rms: rms(ne_sq, ne_n),
            applied_torque_rms: rms(tau_sq, ne_n),
            pushes: self.config.pushes.clone(),
            events: self.events.clone(),
        }
    }
}

impl WalkSummary {
    /// A plain-text table of this summary, for people: the paper's figures of merit beside
    /// what they are compared with.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let w = &mut out;
        let deg = f64::to_degrees;
        // Writing to a String cannot fail.
        let _ = writeln!(
            w,
            "walk of {:.2} s ({} steps) on the {} engine:",
            self.duration,
            self.steps,
            self.engine.name()
        );
        let _ = writeln!(
            w,
            "  distance                 {:.4} m of {:.4} m planned ({:.0} %)",
            self.distance,
            self.planned_distance,
            100.0 * self.distance / self.planned_distance.max(1e-12)
        );
        let _ = writeln!(
            w,
            "  one tripod down          {:.0} % of the steps; its normal forces sum to {:.3} x the weight ({:.2} N), within 5 % on {:.0} % of them",
            100.0 * self.matched_fraction,
            self.stance_sum_ratio,
            self.weight,
            100.0 * self.stance_sum_within_5_percent
        );
        let _ = writeln!(
            w,
            "  swing feet               {:.2} N on average (load transfers at lift-off and touch-down)",
            self.swing_force
        );
        let _ = write!(w, "  stance normal force (N)  ");
        for (leg, f) in hexapod_kin::LegId::ALL.iter().zip(self.stance_normal_force) {
            let _ = write!(w, "  {}: {f:.2}", leg.number());
        }
        let _ = writeln!(w, "  (mean while one tripod is down)");
        let _ = write!(w, "  peak |torque| (N.m)      coxa/femur/tibia:");
        for leg in hexapod_kin::LegId::ALL {
            let i = 3 * leg.index();
            let _ = write!(
                w,
                "  {}: {:.2}/{:.2}/{:.2}",
                leg.number(),
                self.peak_torque[i],
                self.peak_torque[i + 1],
                self.peak_torque[i + 2]
            );
        }
        let _ = writeln!(w, "  (stall torque {:.2})", self.stall_torque.min());
        let _ = writeln!(
            w,
            "  energy                   {:.2} J servo work; least stability margin {:.1} mm",
            self.energy,
            1e3 * self.stability_margin
        );
        let _ = writeln!(
            w,
            "  foot slip                {:.2} mm/s mean horizontal speed of the feet down",
            1e3 * self.slip_speed
        );
        let _ = writeln!(
            w,
            "  body height              {:.4} .. {:.4} m; roll {:.2} .. {:.2} deg; pitch {:.2} .. {:.2} deg",
            self.height_range.0,
            self.height_range.1,
            deg(self.roll_range.0),
            deg(self.roll_range.1),
            deg(self.pitch_range.0),
            deg(self.pitch_range.1)
        );
        let _ = writeln!(
            w,
            "  distributor - measured   {:.3} N RMS on the tripod's normal forces (RMS of the forces {:.2} N, {} steps)",
            self.distributor_normal_rms, self.measured_normal_rms, self.distributor_steps
        );
        let _ = writeln!(
            w,
            "  Newton-Euler - applied   {:.4} N.m RMS (RMS of the applied torques {:.3} N.m)",
            self.newton_euler_rms, self.applied_torque_rms
        );
        for push in &self.pushes {
            let f = push.force;
            let _ = writeln!(
                w,
                "  push                     [{:.2}, {:.2}, {:.2}] N on {} from {:.3} s for {:.3} s",
                f.x,
                f.y,
                f.z,
                push.body.name(),
                push.time,
                push.duration
            );
        }
        for event in &self.events {
            let _ = writeln!(w, "  event                    {event}");
        }
        out
    }
}
