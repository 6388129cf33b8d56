//! Newton-Euler dynamics of the hexapod: for one leg with its hip fixed (the paper's Eq. 10-11)
//! and for the whole floating-base robot (`nq = 25`, `nv = 24`).
//!
//! Built from the same [`hexapod_kin::Robot`] (the URDF, with the full Table 2 inertias) as
//! the kinematics. Model and data apart, as Pinocchio's Model/Data: a [`DynModel`] built once,
//! a [`DynData`] workspace reused by every call; nothing allocates in a call.
//!
//! * [`rnea`], [`rnea_with_foot_forces`], [`rnea_with_foot_wrenches`], [`nonlinear_effects`],
//!   [`gravity`]: recursive Newton-Euler inverse dynamics in spatial-vector form.
//! * [`crba`]: the mass matrix (composite rigid bodies, the six legs at once on SIMD lanes);
//!   [`forward_dynamics`] by its [`ArrowheadFactor`] (the legs couple only through the base);
//!   [`integrate`] on SE(3) x R^18.
//! * [`foot_jacobian`] (3 x 24) and [`leg_foot_jacobian`] (3 x 3, hip fixed).
//! * [`centroidal`]: mass, centre of mass, its velocity, centroidal momentum and its rate.
//! * [`leg_rnea`], [`leg_mass_matrix`], [`leg_forward_dynamics`], [`leg_terms`]: one leg with
//!   its hip fixed, and the paper's split of Eq. 10 computed from
//!   the model, and [`RodLeg`], its closed forms as printed and as corrected.
//!
//! Layouts follow Pinocchio's free flyer: `q = [p (3), quaternion x y z w (4), joints (18)]`,
//! `v = [base linear velocity (3), base angular velocity (3), joint rates (18)]`, the base
//! parts in the base frame; spatial vectors are `[linear; angular]`.

mod arrowhead;
mod centroidal;
mod contact;
mod crba;
mod distribution;
mod error;
mod forward;
mod lanes;
mod model;
mod paper;
mod rnea;
pub mod spatial;
mod trig;

pub use arrowhead::ArrowheadFactor;
pub use centroidal::{Centroidal, centroidal};
pub use contact::{FootJacobian, foot_jacobian, leg_foot_jacobian};
pub use crba::{crba, leg_mass_matrix};
pub use distribution::{
    DEFAULT_TORQUE_REGULARIZATION, DistributionError, DistributionStatus, DistributorSettings,
    ForceDistributor, ForceRequest, ForceSolution, FrictionModel, InfeasibleCause, Objective,
    SolveMethod, SolverFailure, joint_effort_limits, leg_jacobians, robot_com, robot_com_of_links,
};
pub use error::DynError;
pub use forward::{forward_dynamics, integrate, leg_forward_dynamics};
pub use model::{Configuration, DynData, DynModel, GRAVITY, MassMatrix, NQ, NV, Tangent};
pub use paper::{LegTerms, RodLeg, leg_terms};
pub use rnea::{
    gravity, leg_rnea, nonlinear_effects, rnea, rnea_with_foot_forces, rnea_with_foot_wrenches,
};
