//! Newton-Euler dynamics and foot-force distribution of the hexapod. This crate is the next
//! step of the workspace (see the project's issues); it holds no algorithms yet and re-exports
//! the robot model it will build on.

pub use hexapod_kin::Robot;
