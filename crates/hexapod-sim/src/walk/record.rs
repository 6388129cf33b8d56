//! What a walk records: one [`WalkSample`] per step, and the whole walk as a [`WalkSeries`].

use hexapod_kin::{JointVector, NUM_LEGS, WalkCommand};
use nalgebra::Vector3;

use crate::control::WalkEvent;
use crate::engine::Sensors;
use crate::walk::WalkConfig;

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
