//! A walk: its experiment ([`WalkConfig`], with pushes and [`ScheduledFault`]s), its plan
//! (module `plan`), and the walk run natively under a controller with the distributor's and
//! Newton-Euler cross-checks ([`rollout`]), recorded ([`WalkSeries`]) and summarized
//! ([`WalkSummary`]); and many walks stepped together ([`batch`]).

pub mod batch;
mod config;
mod faults;
mod plan;
mod record;
pub mod rollout;
mod summary;

pub use config::{Push, WalkConfig};
pub use faults::ScheduledFault;
pub use plan::check;
pub(crate) use plan::{Reference, planner_and_command};
pub use record::{WalkSample, WalkSeries};
pub use rollout::{
    Progress, rollout, rollout_batch, rollout_batch_map, rollout_controlled,
    rollout_keeping_partial, until,
};
pub use summary::WalkSummary;
