//! The walk's plan: its planner and command, checked before anything runs, and the plan over
//! time ([`Reference`]): the gait it started with, then each re-plan after a fault.

use std::sync::Arc;

use hexapod_kin::{
    GaitPlanner, GaitSample, GaitState, GroundHeight, Interval, JointVector, NUM_JOINTS, Robot,
    WalkCommand, WorkingLegsPlan, smoothstep5,
};
use nalgebra::{UnitQuaternion, Vector2, Vector3};

use crate::engine::{
    Ground, MAX_STEPS, MAX_WRENCHES, SimError, Simulation, Terrain, check_duration,
};
use crate::walk::WalkConfig;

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
    if config.pushes.len() > MAX_WRENCHES {
        return Err(SimError::TooManyWrenches { max: MAX_WRENCHES });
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
    if config.sim.terrain == Terrain::Flat {
        return Ok((planner, command, None));
    }
    // Footholds on the ground, the body level above it; where the legs cannot reach that (a
    // slope over about 0.28 rad for the PhantomX), the level plan, the body tilting with the
    // ground.
    let ground = Arc::new(Ground::new(&config.sim.terrain)?);
    let on_ground = planner.clone().with_ground(ground);
    match on_ground.check_joint_rates(&command) {
        Ok(()) => Ok((on_ground, command, None)),
        Err(error @ hexapod_kin::GaitError::Kinematics { .. }) => {
            Ok((planner, command, Some(error.to_string())))
        }
        Err(error) => Err(error.into()),
    }
}

/// The walk's plan over time: the gait it started with, then each re-plan, reached by a
/// blend of the joint targets.
pub(crate) struct Reference {
    planner: GaitPlanner,
    state: GaitState,
    /// Walk time (s) at which `planner`'s clock reads 0.
    start: f64,
    /// The command `planner` walks once any blend is over.
    command: WalkCommand,
    /// Where `planner`'s world frame sits in the walk's: origin (m) and yaw (rad).
    origin: (Vector3<f64>, f64),
    /// A blend from the targets `from` over `duration` s from `start`, and whether the
    /// planner's command has been given.
    blend: Option<(JointVector, f64)>,
    commanded: bool,
}

impl Reference {
    /// The walk of `planner`, standing at walk time 0; it walks `command` from
    /// [`Reference::walk`] on.
    pub(crate) fn new(planner: GaitPlanner, command: WalkCommand) -> Reference {
        Reference {
            state: planner.standing(),
            planner,
            start: 0.0,
            command,
            origin: (Vector3::zeros(), 0.0),
            blend: None,
            commanded: false,
        }
    }

    /// Gives the planner its command now.
    pub(crate) fn walk(&mut self) -> Result<(), SimError> {
        self.planner.set_command(&mut self.state, self.command)?;
        self.commanded = true;
        Ok(())
    }

    /// The planner in use.
    pub(crate) fn planner(&self) -> &GaitPlanner {
        &self.planner
    }

    /// Moves on to walk time `time` (s) and evaluates the plan there into `out`.
    pub(crate) fn evaluate(&mut self, time: f64, out: &mut GaitSample) -> Result<(), SimError> {
        let local = time - self.start;
        if let Some((_, duration)) = self.blend
            && !self.commanded
            && local >= duration
        {
            let lag = duration - self.state.time();
            self.planner.advance(&mut self.state, lag)?;
            self.walk()?;
        }
        let lag = (local - self.state.time()).max(0.0);
        self.planner.advance(&mut self.state, lag)?;
        self.planner.evaluate(&self.state, out)?;
        if let Some((from, duration)) = self.blend {
            let u = (local / duration).clamp(0.0, 1.0);
            let (s, ds, dds) = smoothstep5(u);
            let (ds, dds) = if u < 1.0 {
                (ds / duration, dds / (duration * duration))
            } else {
                (0.0, 0.0)
            };
            for j in 0..NUM_JOINTS {
                let gap = out.q[j] - from[j];
                out.ddq[j] = dds * gap + 2.0 * ds * out.dq[j] + s * out.ddq[j];
                out.dq[j] = ds * gap + s * out.dq[j];
                out.q[j] = from[j] + s * gap;
            }
            if u >= 1.0 && self.commanded {
                // Blended in: the new plan alone from now on.
                self.blend = None;
            }
        }
        let (offset, yaw) = self.origin;
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        let place = |p: &Vector3<f64>| {
            let q = turn * p;
            Vector3::new(q.x + offset.x, q.y + offset.y, q.z)
        };
        out.body_pose.position = place(&out.body_pose.position);
        out.body_pose.rotation = turn * out.body_pose.rotation;
        for foot in &mut out.feet_world {
            *foot = place(foot);
        }
        out.feet_world_velocity = out.feet_world_velocity.map(|v| turn * v);
        out.feet_world_acceleration = out.feet_world_acceleration.map(|a| turn * a);
        Ok(())
    }

    /// Switches at walk time `time` to `plan`, blending over `duration` s from the targets of
    /// `last` (the plan's sample at `time`), which also places the new plan's world frame.
    pub(crate) fn switch(
        &mut self,
        plan: WorkingLegsPlan,
        time: f64,
        last: &GaitSample,
        duration: f64,
    ) {
        let (_, _, yaw) = last.body_pose.rpy();
        let mut offset = last.body_pose.position;
        offset.z = 0.0;
        let mut planner = plan.planner;
        if let Some(ground) = self.planner.ground() {
            // The old plan's ground, seen from the new plan's frame.
            planner = planner.with_ground(Arc::new(Placed {
                ground: ground.clone(),
                offset: offset.xy(),
                yaw,
            }));
        }
        self.state = planner.standing();
        self.planner = planner;
        self.command = plan.command;
        self.start = time;
        self.origin = (offset, yaw);
        self.blend = Some((last.q, duration));
        self.commanded = false;
    }
}

/// A ground in a frame placed at `offset` (m) turned by `yaw` (rad) in its own.
#[derive(Debug)]
struct Placed {
    ground: Arc<dyn GroundHeight>,
    offset: Vector2<f64>,
    yaw: f64,
}

impl Placed {
    /// A point of the placed frame in the ground's.
    fn outer(&self, x: f64, y: f64) -> Vector2<f64> {
        let (s, c) = self.yaw.sin_cos();
        self.offset + Vector2::new(c * x - s * y, s * x + c * y)
    }
}

impl GroundHeight for Placed {
    fn height(&self, x: f64, y: f64) -> f64 {
        let p = self.outer(x, y);
        self.ground.height(p.x, p.y)
    }

    fn plane(&self) -> (f64, Vector2<f64>) {
        let (z0, gradient) = self.ground.plane();
        let (s, c) = self.yaw.sin_cos();
        (
            z0 + gradient.dot(&self.offset),
            Vector2::new(
                c * gradient.x + s * gradient.y,
                -s * gradient.x + c * gradient.y,
            ),
        )
    }
}
