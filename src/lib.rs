//! The hexapod workspace in one crate: re-exports of its parts, so that a user (and the
//! cross-crate tests in `tests/`) can depend on `hexapod` alone.
//!
//! * [`kin`]: the robot model from `assets/phantomx.urdf`, forward and inverse kinematics,
//!   Jacobians and body inverse kinematics.
//! * [`dynamics`]: Newton-Euler dynamics and foot-force distribution.
//! * [`sim`]: the multibody simulation and the `walk` program.

pub use hexapod_dyn as dynamics;
pub use hexapod_kin as kin;
pub use hexapod_sim as sim;
