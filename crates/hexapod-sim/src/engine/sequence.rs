//! An open-loop sequence of commands run on a [`Simulation`] in one call ([`run_sequence`]),
//! as `mujoco.rollout` runs one.

use hexapod_kin::JointVector;

use crate::engine::{Sensors, SimError, SimState, Simulation};

/// An open-loop sequence of commands, one per step ([`run_sequence`]).
#[derive(Debug, Clone, Copy)]
pub enum Sequence<'a> {
    /// Joint targets (rad) and optionally feed-forward torques (N.m), one of each per step.
    Targets {
        /// The targets of each step.
        targets: &'a [JointVector],
        /// The feed-forward torques of each step (as many as targets).
        feedforward: Option<&'a [JointVector]>,
    },
    /// Motor torques (N.m), one per step.
    Torques(&'a [JointVector]),
}

impl Sequence<'_> {
    /// Steps in the sequence.
    pub fn len(&self) -> usize {
        match self {
            Sequence::Targets { targets, .. } => targets.len(),
            Sequence::Torques(torques) => torques.len(),
        }
    }

    /// Whether the sequence has no step.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Runs `sequence` on `sim` from `initial` (if given; else from where `sim` is), pushing the
/// sensors after each step onto `out` (cleared first): the whole run without a call back,
/// as `mujoco.rollout` does. On an error (a target outside its limits, a divergence) the
/// steps before it stay in `out`.
pub fn run_sequence(
    sim: &mut Simulation,
    initial: Option<&SimState>,
    sequence: &Sequence<'_>,
    out: &mut Vec<Sensors>,
) -> Result<(), SimError> {
    out.clear();
    if let Sequence::Targets {
        targets,
        feedforward: Some(feedforward),
    } = sequence
        && feedforward.len() != targets.len()
    {
        return Err(SimError::Controller(format!(
            "the sequence has {} targets and {} feed-forward torques: one of each per step",
            targets.len(),
            feedforward.len()
        )));
    }
    if let Some(state) = initial {
        sim.set_state(state)?;
    }
    out.reserve(sequence.len());
    for k in 0..sequence.len() {
        let sensors = match sequence {
            Sequence::Targets {
                targets,
                feedforward,
            } => sim.step(&targets[k], feedforward.map(|f| &f[k]))?,
            Sequence::Torques(torques) => sim.step_torques(&torques[k])?,
        };
        out.push(*sensors);
    }
    Ok(())
}
