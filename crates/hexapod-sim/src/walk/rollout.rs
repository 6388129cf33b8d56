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
use hexapod_kin::{GaitPlanner, GaitSample, JointVector, LegPhase, NUM_LEGS, Robot};

use crate::control::{
    Checks, Command, ControlInput, Controller, Detector, WalkEvent, WalkEventKind,
};
use crate::engine::{FaultKind, Sensors, SimError, Simulation};
use crate::walk::{Reference, WalkConfig, WalkSample, WalkSeries, planner_and_command};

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
    let mut controller = config.gait_controller(robot)?;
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
            config.apply_scheduled(&mut sim, step as u64 - 1, |sim, fault| {
                if let (FaultKind::Lost, Some(checks)) = (fault.fault.kind, checks.as_mut()) {
                    checks.set_robot(sim.loaded_robot());
                }
                detector.fault(time, fault.fault.leg);
                events.push(WalkEvent {
                    time,
                    kind: WalkEventKind::Fault(fault.fault),
                });
            })?;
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
