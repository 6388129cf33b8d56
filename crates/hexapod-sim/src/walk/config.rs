//! A walk experiment ([`WalkConfig`]): the world, the gait and its command, the durations,
//! the feed-forward and cross-checks, and what happens during the walk (pushes, faults).

use hexapod_kin::{GaitParams, Interval, Robot, WalkCommand};
use nalgebra::Vector3;

use crate::control::{FeedforwardFeet, GaitController, Recovery};
use crate::engine::{
    RobotBody, SimConfig, SimError, Simulation, Wrench, WrenchFrame, check_duration,
};
use crate::walk::ScheduledFault;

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
    /// Faults during the walk ([`crate::engine::health`]).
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

impl WalkConfig {
    /// Applies to `sim` the pushes and faults of this walk that start at its step `step` (the
    /// step from walk time `step` times the time step; each event's time rounded to a whole
    /// step): the pushes, then the faults in their order, telling `on_fault` of each fault
    /// once it is applied. The one schedule of both [`crate::walk::rollout`] and
    /// [`crate::walk::batch`].
    pub(crate) fn apply_scheduled(
        &self,
        sim: &mut Simulation,
        step: u64,
        mut on_fault: impl FnMut(&Simulation, &ScheduledFault),
    ) -> Result<(), SimError> {
        let at_step = |time: f64| (time / self.sim.time_step).round() as u64;
        for push in self.pushes.iter().filter(|p| at_step(p.time) == step) {
            sim.apply_wrench(push.wrench(), push.duration)?;
        }
        for fault in self.faults.iter().filter(|f| at_step(f.time) == step) {
            sim.apply_fault(&fault.fault)?;
            on_fault(sim, fault);
        }
        Ok(())
    }

    /// The walk's own controller of this experiment on `robot`: the gait's targets, with the
    /// feed-forward of [`WalkConfig::feedforward_feet`] when [`WalkConfig::feedforward`].
    pub fn gait_controller(&self, robot: &Robot) -> Result<GaitController, SimError> {
        let feet = self.feedforward.then_some(self.feedforward_feet);
        GaitController::new(robot, &self.sim, feet)
    }
}

impl Default for WalkConfig {
    /// [`WalkConfig::paper`].
    fn default() -> Self {
        Self::paper()
    }
}
