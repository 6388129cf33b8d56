//! What the `walk` program does with a walk: its TOML run configuration, outputs and report
//! ([`run`]), every setting and its exposures ([`settings`]), `walk sweep` ([`sweep`]), the paper's figures ([`plots`]) and the statics
//! report ([`standing_report`]).

pub mod plots;
pub mod run;
pub mod settings;
mod statics;
pub mod sweep;

pub use statics::standing_report;
