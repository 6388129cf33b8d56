//! Simulation of the hexapod and the `walk` program, in five layers, each built only on those
//! before it (`tests/layers.rs` holds the rule):
//!
//! 1. [`engine`]: the simulated robot and its world ([`Simulation`]), on Rapier or the native
//!    engine, its sensors, state, external wrenches and faults' effects.
//! 2. [`control`]: who drives the servos in a walk ([`control::Controller`]; the walk's own,
//!    [`control::GaitController`]) and how a walk answers faults ([`control::recovery`]).
//! 3. [`walk`]: a walk's experiment, plan, rollout under a controller with its cross-checks,
//!    record and summary; many walks stepped together ([`walk::batch`]).
//! 4. [`log`]: the walk's MCAP log in Foxglove's schemas, written and read back.
//! 5. [`app`]: the `walk` program's run configuration, report, sweeps and figures.

pub mod app;
pub mod control;
pub mod engine;
pub mod log;
pub mod walk;

pub use engine::{
    ActiveWrench, Articulation, ContactModel, Drive, Engine, FootContact, Ground, MAX_WRENCHES,
    RobotBody, Sensors, Servo, ServoModel, SimConfig, SimError, SimState, Simulation, Terrain,
    Wrench, WrenchFrame,
};
