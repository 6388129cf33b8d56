//! Who drives the servos during a walk: a [`Controller`] gets the sensors and the walk's
//! plan at every step ([`ControlInput`]) and answers with a [`Command`]. Any controller's walk
//! is recorded, logged, summarized and plotted the same way ([`crate::walk`]).

use hexapod_kin::{GaitSample, JointVector, NUM_LEGS, Robot};
use nalgebra::Vector3;

use crate::engine::{Sensors, SimError};

/// What a controller asks of the servos for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Position targets (rad, leg-major, within the joints' limits), and torques (N.m) added
    /// to the servos' duty if given ([`crate::engine::Simulation::step`]).
    Targets {
        /// The joint targets (rad).
        targets: JointVector,
        /// Feed-forward torques (N.m).
        feedforward: Option<JointVector>,
    },
    /// Motor torques (N.m, leg-major; [`crate::engine::Simulation::step_torques`]).
    Torques(JointVector),
}

/// What a controller knows at the start of a step.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// The sensors at the start of the step (time from the start of the simulation).
    pub sensors: &'a Sensors,
    /// Walk time (s) at the start of the step.
    pub time: f64,
    /// The walk's gait at the end of the step: its joint targets, rates and accelerations, its
    /// stance legs and phase (a reference: a controller may follow it or not).
    pub gait: &'a GaitSample,
    /// The force distributor's quasi-static ground forces (N, world frame) for the feet down at
    /// the start of the step, when the walk's cross-checks computed them.
    pub predicted_forces: Option<&'a [Vector3<f64>; NUM_LEGS]>,
    /// The legs the walk counts on, in [`hexapod_kin::LegId::ALL`] order: all but those known
    /// to have failed ([`crate::control::recovery`]).
    pub working: [bool; NUM_LEGS],
    /// The robot as the dynamics see it now ([`crate::engine::Simulation::loaded_robot`]: a lost leg's
    /// links all but massless).
    pub robot: &'a Robot,
}

/// A controller of the walk: called once per step, before it.
pub trait Controller {
    /// The command for the step that starts at `input`. An error stops the walk there (the
    /// walk so far is kept, [`crate::walk::rollout_controlled`]).
    fn control(&mut self, input: &ControlInput<'_>) -> Result<Command, SimError>;
}
