//! The simulation from Python: `Simulation` (`simulation`) and its `SimState` (`state`),
//! Python controllers and open-loop sequences (`control`), walks run natively (`rollout`,
//! with a walk's keywords in `walk_args`), many worlds stepped together (`batch`), and the
//! walk's MCAP log written and read back (`log`).

pub(crate) mod batch;
pub(crate) mod control;
pub(crate) mod log;
pub(crate) mod rollout;
pub(crate) mod simulation;
pub(crate) mod state;
pub(crate) mod walk_args;
