//! Robot model, forward and inverse kinematics and Jacobians of the PhantomX AX-12 hexapod.
//!
//! The model is built once from a URDF ([`Robot::from_urdf_str`], [`Robot::from_urdf_file`],
//! or the built-in [`Robot::phantomx`], which embeds `assets/phantomx.urdf`) and never
//! changes; every algorithm is a method that takes the state (joint angles, foot targets,
//! body pose) as an argument and allocates nothing.
//!
//! Conventions, shared by the whole workspace:
//! * SI units: m, rad, kg, N, N.m, s.
//! * Frames (ROS REP 103): body x forward, y left, z up; world z up. Each leg has a hip frame
//!   at its coxa joint, turned by the leg's mounting yaw (the paper's Eq. 2); see [`Frame`].
//! * Legs are numbered as in the paper, 1..6: 1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF
//!   (tripods {1,3,5} and {2,4,6}, middle legs 2 and 5); see [`LegId`].
//! * Joint vectors hold 18 angles leg-major, each leg coxa, femur, tibia ([`JointVector`]).
//! * Gaits and leg trajectories (the paper's tripod walk, ripple, wave, tetrapod and user
//!   patterns; joint targets with rates and accelerations at any instant; stability margin):
//!   [`GaitPlanner`], whose documentation has the overview.
//! * The leg kinematics is the paper's Table 1 (modified DH, Eq. 1), with the corrections of
//!   `docs/paper-errata.md`: in the hip frame, with `r = Lc + Lf cos t2 + Lt cos(t2 + t3)`
//!   and `z = Lf sin t2 + Lt sin(t2 + t3)`, the foot is at `(r cos t1, r sin t1, z)`.
//!
//! ```
//! use hexapod_kin::{Frame, LegId, Robot};
//! use nalgebra::Vector3;
//!
//! let robot = Robot::phantomx();
//! // The ERRATA check value: a foot 134 mm out and 140 mm below the hip.
//! let q = robot.leg_ik(LegId::LeftFront, &Vector3::new(0.134, 0.0, -0.140), Frame::Hip)?;
//! assert!(q[1].abs() < 1e-12 && (q[2] + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
//! # Ok::<(), hexapod_kin::KinError>(())
//! ```

mod chain;
pub mod compile;
mod describe;
mod error;
mod fk;
mod gait;
mod ik;
mod jacobian;
mod lanes;
mod leg;
mod pose;
mod robot;

pub use compile::{FootSource, LoadOptions, MassRepair, RobotReport};
pub use error::{KinError, UrdfError};
pub use gait::{
    Gait, GaitError, GaitKind, GaitParams, GaitPlanner, GaitSample, GaitState, GaitTable,
    GroundHeight, Interval, LegPhase, MAX_STEP_TIME, MIN_LEGS_IN_STANCE, MIN_WORKING_LEGS,
    PHASE_TOLERANCE, Quoted, RETIRED_LIFT, StabilityMargin, SupportMode, TARGET_MARGIN,
    WalkCommand, WorkingLegsPlan, smoothstep5, support_margin, working_legs_gait,
};
pub use jacobian::SINGULARITY_TOLERANCE;
pub use leg::{JointVector, LegId, LegJoint, NUM_JOINTS, NUM_LEGS, joint_index};
pub use pose::{BodyPose, Frame};
pub use robot::{
    AngleMap, Collision, Inertial, Joint, JointLimits, Leg, LegLengths, Link, MAX_LINK_INERTIA,
    MAX_LINK_MASS, Robot, RobotSource, STANDING_LEG_ANGLES, Shape, UrdfJoint,
};
