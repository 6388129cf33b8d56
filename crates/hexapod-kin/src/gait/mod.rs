//! Gaits and leg trajectories: the paper's tripod walk (its Fig. 6 and Fig. 12) and the gaits
//! real hexapods use, as a planner that gives the 18 joint targets with their rates and
//! accelerations at any instant.
//!
//! The overview, with an example, is on [`GaitPlanner`].

mod error;
mod motion;
mod pattern;
mod planner;
mod sample;
mod stability;
mod table;
mod walk;
mod working_legs;

pub use error::{GaitError, Interval, Quoted};
pub use motion::smoothstep5;
pub use pattern::{Gait, GaitKind, LegPhase, MIN_LEGS_IN_STANCE, PHASE_TOLERANCE};
pub use planner::{GaitParams, GaitPlanner, GroundHeight, MAX_STEP_TIME, SupportMode, WalkCommand};
pub use sample::GaitSample;
pub use stability::{StabilityMargin, support_margin};
pub use table::GaitTable;
pub use walk::GaitState;
pub use working_legs::{
    MIN_WORKING_LEGS, RETIRED_LIFT, TARGET_MARGIN, WorkingLegsPlan, working_legs_gait,
};
