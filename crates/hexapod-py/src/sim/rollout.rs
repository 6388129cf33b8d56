//! Walks run natively from Python: `rollout` (the walk's own controller or a Python one) and
//! `rollout_batch` (many walks on every core), their results as numpy arrays.

use std::ops::ControlFlow;

use hexapod_kin::Robot as KinRobot;
use hexapod_sim::walk::{WalkConfig, WalkSummary, until};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::common::columns::{Recorded, summary_dict};
use crate::common::convert::{interruptible, sim_err, sim_error, value_error, wrong_type};
use crate::common::options::MAX_STEPS;
use crate::kinematics::{Robot, robot_or_default};
use crate::sim::control::PyController;
use crate::sim::walk_args::WalkArgs;

/// Runs a walk of the gait engine in the simulation and records it: builds the world (the
/// keywords of ``Simulation``), settles the robot standing for ``settle_time`` s, then walks
/// for ``duration`` s, the planner's joint targets given to the servos at every step.
/// Computed in Rust without the GIL.
///
/// ``robot``: a ``Robot`` (default: the built-in PhantomX). The walk: ``duration`` (s,
/// default 10), ``settle_time`` (s, default 0.5), ``command`` (``(forward, sideways,
/// yaw_rate)``, m/s, m/s, rad/s, body frame, given at the start and blended in over the
/// ramp time; default ``None``: straight ahead at the planner's largest forward speed),
/// ``feedforward`` (default ``True``: add the Newton-Euler torques of the planned motion,
/// with the distributor's forces, to the servos' duty), ``feedforward_feet`` (the feet those
/// forces are planned for: ``"down"``, the default, the feet on the ground; or
/// ``"down-in-stance"``, those of them the gait has in stance, which unloads a lifting foot at
/// once), ``cross_checks`` (default ``True``:
/// the force distributor's prediction and the Newton-Euler torques every step). The gait:
/// ``gait``, ``step_length``, ``step_height``, ``step_time``, ``samples``, ``support``,
/// ``ramp_time``, ``neutral_feet`` as ``GaitPlanner`` takes them (default: the paper's walk,
/// fitted to another robot's size: ``step_length``, ``step_height``, ``step_time`` and
/// ``support`` not given are scaled to its legs' reach, as ``walk inspect`` prints them; the
/// signature's are the PhantomX's).
/// ``pushes``: a list of dicts of ``time`` (s, walk time), ``duration`` (s), ``force`` (3,)
/// (N, world axes) and optionally ``body`` (a URDF link, default ``"base_link"``) and
/// ``point`` (3,) (m, body frame). ``faults``: a list of ``"T,LEG,JOINT,KIND"`` strings as
/// ``walk --fault`` takes them (``"3,2,femur,limp"``, ``"4,5,all,weak:0.3"``,
/// ``"2,1,all,lost"``) or dicts of ``time`` (s, walk time), ``leg`` (1-6), ``joint``
/// (``"coxa"``, ``"femur"``, ``"tibia"``, ``"all"``: the default), ``kind`` (``"limp"``,
/// ``"stuck"``, ``"weak"``, ``"lost"``) and, for ``"weak"``, ``fraction``. ``recovery``: how
/// the walk answers them, a dict of any of ``replan`` (default ``True``: a wave on the
/// working legs, the body shifted over them), ``detection`` (``"delay"``, the default, or
/// ``"tracking"``: from the servos' position error), ``delay`` (s, 0.1),
/// ``tracking_error`` (rad, 0.2), ``tracking_time`` (s, 0.1), ``transition_time`` (s, 1).
/// What happened is ``summary["events"]``: dicts of ``time``, ``kind`` (``"fault"``,
/// ``"detected"``, ``"replanned"``, ``"replan-failed"``), ``description``, and ``leg`` or
/// ``working``.
///
/// ``controller``: a callable that drives the servos instead of the walk's own controller,
/// called every ``1 / control_rate`` s (default every step; the last command held between
/// calls) with the GIL taken for the call only. It gets the dict of ``Simulation.sensors()``
/// with ``time`` the walk time, plus ``gait_targets`` and ``gait_feedforward`` (18,) (the walk's
/// own command: returning both reproduces its walk exactly), ``stance`` (6,) and
/// ``cycle_phase``; the dict and its arrays are reused from call to call (copy what you keep).
/// It returns (18,) targets (rad), a dict of ``targets`` (and ``feedforward``, N.m) or of
/// ``torques`` (N.m), or ``None`` for the walk's own command (a callable that only watches,
/// or steps in now and then). Its exception is raised as it is.
///
/// ``config``: instead of those keywords, the settings of a walk as ``walk --config FILE``
/// reads them, the TOML text of the file (``walk --print-config`` prints every key; the keys
/// not given keep their defaults, the paper's walk; ``[output]`` is checked, not used): the
/// same walk as ``walk`` runs and logs. No other keyword may be given with it. Its ``urdf``,
/// if set, is the robot (a path from the current directory, as for ``walk``) and ``robot``
/// must be ``None``; without it, the robot is ``robot``. The settings the TOML has no key
/// for are the paper walk's: ``gravity``, ``compliance_slope``, ``armature`` and
/// ``neutral_feet`` their defaults (``[gait] ramp_time`` defaults to ``step_time``, as
/// the keyword does).
///
/// Returns a dict of arrays with one row per step of the walk (N steps, ``time`` from the
/// start of the walk, the end of each step): the keys of ``Simulation.sensors()`` with a rows
/// axis; ``target``, ``feedforward`` (N, 18): the joint targets (rad) and feed-forward
/// torques (N.m; zero without feed-forward); ``external_force`` (N, 3): the pushes' force over
/// each step (N, world axes); ``newton_euler_torque`` (N, 18): the joint
/// torques of the measured motion with the measured foot forces (N.m; NaN rows without
/// cross-checks); ``predicted_force`` (N, 6, 3): the distributor's quasi-static ground
/// forces for the feet in contact at the start of the step (N, world frame; NaN where it has
/// none); ``stance`` (N, 6) bool: the legs the gait has in stance; ``cycle_phase`` (N,);
/// ``planned_position`` (N, 3): the planned body position (m, world frame; its ground is the
/// start height, so compare x and y). Besides: ``summary``, the walk's figures of merit (a
/// dict of ``int``, ``float``, ``(low, high)`` tuples and arrays), ``weight`` (N),
/// ``command`` (the command walked), ``start`` (the sensors at the end of the settling,
/// at time 0: the walk's times count from there).
///
/// Raises ``ValueError`` with the Rust message for a bad setting (durations negative or not
/// finite, the world's ranges, the planner's parameters, a command it does not allow), for
/// more than a million steps, and if the simulation diverges; for a ``config`` that does not
/// parse (its message after ``"config: "``: TOML syntax, an unknown key, a value of the wrong
/// type or an unknown choice, a URDF that cannot be loaded), and for ``config`` given with
/// other keywords, or with ``robot`` when it sets ``urdf``; ``TypeError`` for an unknown
/// keyword, and for a ``config`` that is not a ``str``.
#[pyfunction]
#[pyo3(
    signature = (robot = None, *, config = None, controller = None, control_rate = None, **keywords),
    text_signature = "(robot=None, *, config=None, controller=None, control_rate=None, duration=10.0, settle_time=0.5, gait='tripod', \
                      step_length=0.04, step_height=0.03, step_time=2.0, samples=41, \
                      support='paper', ramp_time=None, neutral_feet=None, command=None, \
                      feedforward=True, feedforward_feet='down', cross_checks=True, \
                      pushes=None, faults=None, recovery=None, time_step=0.001, gravity=9.81, \
                      friction=0.8, restitution=0.0, solver_iterations=2, terrain='flat', \
                      compliance_slope=0.16378456323700455, armature=0.0, stall_torque_scale=1.0, \
                      articulation='multibody', engine='rapier', contact=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout<'py>(
    py: Python<'py>,
    robot: Option<PyRef<'py, Robot>>,
    config: Option<&str>,
    controller: Option<Bound<'py, PyAny>>,
    control_rate: Option<f64>,
    keywords: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (walk, robot) = match config {
        None => {
            let robot = robot_or_default(robot);
            (WalkArgs::parse(py, keywords, "rollout()", &robot)?, robot)
        }
        Some(text) => {
            if let Some(keywords) = keywords.filter(|k| !k.is_empty()) {
                let names: Vec<String> = keywords.keys().iter().map(|k| k.to_string()).collect();
                return Err(value_error(format!(
                    "rollout(): config (a walk's TOML) takes the place of the other keywords, \
                     got {} too: give the settings in one of the two",
                    names.join(", ")
                )));
            }
            let (walk, urdf_robot, payload) = WalkArgs::from_toml(text)?;
            let robot = match (urdf_robot, robot) {
                (Some(_), Some(_)) => {
                    return Err(value_error(
                        "rollout(): config sets urdf, the robot, and robot is given too: \
                         give the robot in one of the two",
                    ));
                }
                (Some(robot), None) => robot,
                // The given robot (or the built-in one) with the config's payload.
                (None, robot) => payload
                    .apply(robot_or_default(robot))
                    .map_err(|e| value_error(format!("config: {e}")))?,
            };
            (walk, robot)
        }
    };
    walk.steps()?;
    let config = walk.config.clone();
    let Some(callable) = controller.filter(|c| !c.is_none()) else {
        if control_rate.is_some() {
            return Err(value_error(
                "rollout(): control_rate is the rate of a controller; give controller too",
            ));
        }
        return interruptible(py, |cancel| {
            hexapod_sim::walk::rollout(&robot, &config, |_| until(cancel)).and_then(Recorded::new)
        })?
        .map_err(|error| sim_error(&error, walk.message(&error)))?
        .into_dict(py);
    };
    if !callable.is_callable() {
        return Err(wrong_type(
            "controller",
            "a callable taking the sensors dict",
            &callable,
        ));
    }
    let dt = config.sim.time_step;
    let every = match control_rate {
        None => 1,
        Some(rate) if rate.is_finite() && rate > 0.0 && rate <= 1.0 / dt * (1.0 + 1e-9) => {
            ((1.0 / (rate * dt)).round() as usize).max(1)
        }
        Some(rate) => {
            return Err(value_error(format!(
                "control_rate = {rate} Hz is not allowed: a finite rate > 0 and at most the \
                 step rate, {} Hz",
                1.0 / dt
            )));
        }
    };
    let mut controller = PyController::new(
        callable.unbind(),
        config.gait_controller(&robot).map_err(sim_err)?,
        every,
    );
    let result = py.detach(|| {
        hexapod_sim::walk::rollout_controlled(&robot, &config, &mut controller, |_| {
            ControlFlow::Continue(())
        })
    });
    if let Some(error) = controller.take_error() {
        return Err(error);
    }
    match result {
        Ok((series, None)) => Recorded::new(series).map_err(sim_err)?.into_dict(py),
        Ok((_, Some(error))) | Err(error) => Err(sim_error(&error, walk.message(&error))),
    }
}

/// Runs many walks on the available cores (the Rust ``rollout_batch``, one thread per core,
/// without the GIL): ``configs`` is a list of dicts of ``rollout``'s keyword arguments, one
/// per walk, each on ``robot`` (default: the built-in PhantomX) or on the ``Robot`` under its
/// own ``"robot"`` key (a payload sweep: ``[{"robot": robot.with_payload(m)} for m in
/// masses]``). Returns the list of their results, in order: with ``keep="all"`` (default)
/// each is what ``rollout(robot, **config)`` gives; with ``keep="summary"`` only its
/// ``"summary"`` dict (no per-step arrays: each walk's samples are freed when it ends).
///
/// With ``errors="raise"`` (default), raises the error of the first failing config, its
/// message prefixed by ``"configs[i]: "``: an unknown keyword, a value of the wrong type or
/// form (an unknown terrain, gait or support...) or more than a million steps before anything
/// runs, an error of the rollout (``ValueError``) after all have run. With
/// ``errors="return"``, a failing config's item is that exception (an instance, not raised)
/// and the others run. ``ValueError`` for more than a million steps in all.
#[pyfunction]
#[pyo3(signature = (configs, robot = None, *, keep = "all", errors = "raise"))]
pub(crate) fn rollout_batch<'py>(
    py: Python<'py>,
    configs: &Bound<'py, PyAny>,
    robot: Option<PyRef<'py, Robot>>,
    keep: &str,
    errors: &str,
) -> PyResult<Bound<'py, PyList>> {
    let summary_only = match keep {
        "all" => false,
        "summary" => true,
        other => {
            return Err(value_error(format!(
                "keep must be 'all' or 'summary', got '{other}'"
            )));
        }
    };
    let raise = match errors {
        "raise" => true,
        "return" => false,
        other => {
            return Err(value_error(format!(
                "errors must be 'raise' or 'return', got '{other}'"
            )));
        }
    };
    let in_config = |i: usize, error: PyErr| {
        PyErr::from_type(
            error.get_type(py),
            format!("configs[{i}]: {}", error.value(py)),
        )
    };
    let default_robot = robot_or_default(robot);
    // Per config: its robot and walk, or the error that keeps it from running.
    let mut items: Vec<Result<(KinRobot, WalkArgs), PyErr>> = Vec::new();
    let mut total = 0;
    for (i, item) in configs.try_iter()?.enumerate() {
        let item = item?;
        let Ok(keywords) = item.cast::<PyDict>() else {
            return Err(wrong_type(
                &format!("configs[{i}]"),
                "a dict of rollout's keyword arguments (and robot)",
                &item,
            ));
        };
        let parsed = (|| -> PyResult<(KinRobot, WalkArgs)> {
            let keywords = keywords.copy()?;
            let robot = match keywords.get_item("robot")? {
                Some(value) => {
                    keywords.del_item("robot")?;
                    match value.cast::<Robot>() {
                        Ok(robot) => robot.get().inner.clone(),
                        Err(_) if value.is_none() => default_robot.clone(),
                        Err(_) => return Err(wrong_type("robot", "a Robot or None", &value)),
                    }
                }
                None => default_robot.clone(),
            };
            let walk = WalkArgs::parse(py, Some(&keywords), "rollout()", &robot)?;
            total += walk.steps()?;
            // Every walk is checked before any runs.
            hexapod_sim::walk::check(&robot, &walk.config)
                .map_err(|e| sim_error(&e, walk.message(&e)))?;
            Ok((robot, walk))
        })()
        .map_err(|e| in_config(i, e));
        if raise && let Err(error) = parsed {
            return Err(error);
        }
        items.push(parsed);
    }
    if total > MAX_STEPS {
        return Err(value_error(format!(
            "the walks are {total} steps in all, more than the {MAX_STEPS} one call may take"
        )));
    }
    let runnable: Vec<(&KinRobot, &WalkConfig)> = items
        .iter()
        .filter_map(|item| item.as_ref().ok())
        .map(|(robot, walk)| (robot, &walk.config))
        .collect();
    /// A walk as the batch keeps it.
    enum Kept {
        All(Box<Recorded>),
        Summary(Box<WalkSummary>),
    }
    let mut results = interruptible(py, |cancel| {
        hexapod_sim::walk::rollout_batch_map(&runnable, cancel, |result| {
            result.and_then(|series| {
                Ok(if summary_only {
                    Kept::Summary(Box::new(series.summary()))
                } else {
                    Kept::All(Box::new(Recorded::new(series)?))
                })
            })
        })
    })?
    .into_iter();
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.into_iter().enumerate() {
        let result = match item {
            Err(error) => Err(error),
            Ok((_, walk)) => match results.next().expect("one result per runnable walk") {
                Ok(Kept::All(recorded)) => Ok(recorded.into_dict(py)?),
                Ok(Kept::Summary(summary)) => Ok(summary_dict(py, &summary)?),
                Err(error) => Err(sim_error(
                    &error,
                    format!("configs[{i}]: {}", walk.message(&error)),
                )),
            },
        };
        match result {
            Ok(dict) => out.push(dict.into_any()),
            Err(error) if raise => return Err(error),
            Err(error) => out.push(error.into_value(py).into_bound(py).into_any()),
        }
    }
    PyList::new(py, out)
}
