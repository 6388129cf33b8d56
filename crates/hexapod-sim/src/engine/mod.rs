//! The simulated robot and its world, and nothing of the walk: [`Simulation`] builds the robot
//! from its URDF on a ground ([`Ground`], from a [`Terrain`]) with AX-12 servos ([`servo`]),
//! steps it with joint targets or torques, and reads its [`Sensors`]; its whole state is a
//! [`SimState`]. Two engines do the physics behind one seam (module `backend`): Rapier
//! (multibodies, [`Articulation`]) and the native one (hexapod-dyn's dynamics with soft
//! contacts solved by Newton's method, [`ContactModel`]). What a fault does to the robot is
//! here too ([`health`]); when a walk has one happen is the walk's.

mod backend;
mod config;
mod error;
mod geometry;
mod ground;
pub mod health;
mod native;
mod rapier;
mod sensors;
mod sequence;
pub mod servo;
mod simulation;
mod state;
mod wrench;

pub use config::{Articulation, ContactModel, Engine, SimConfig, Terrain};
pub use error::{MAX_STEPS, SimError};
pub(crate) use error::{check, check_duration};
pub use ground::Ground;
pub(crate) use ground::split_mix;
pub use health::{Fault, FaultKind, Health, JointHealth};
pub use sensors::{FootContact, Sensors};
pub use sequence::{Sequence, run_sequence};
pub use servo::{Drive, Servo, ServoModel};
pub use simulation::{MAX_WRENCHES, Simulation};
pub use state::SimState;
pub use wrench::{ActiveWrench, RobotBody, Wrench, WrenchFrame};
