//! Who drives the servos in a walk, step by step: the [`Controller`] trait and its input, the
//! walk's own [`GaitController`] (the gait's targets with the Newton-Euler feed-forward), the
//! cross-checks it shares with the walk (module `checks`), and how a walk learns of faults
//! and answers them ([`recovery`]).

mod checks;
mod controller;
mod gait;
pub mod recovery;

pub(crate) use checks::Checks;
pub use controller::{Command, ControlInput, Controller};
pub use gait::{FeedforwardFeet, GaitController};
pub(crate) use recovery::Detector;
pub use recovery::{Detection, Recovery, WalkEvent, WalkEventKind, leg_numbers};
