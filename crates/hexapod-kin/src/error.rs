//! The typed errors of the crate: [`UrdfError`] when a robot description is loaded,
//! [`KinError`] when a kinematic query has no valid answer.

use thiserror::Error;

use crate::{LegId, LegJoint, Quoted};

/// Why a URDF could not be made into a [`crate::Robot`]. Every variant names the element
/// that is wrong and says what is allowed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read URDF file {path}: {message}")]
    Io {
        /// Path that was given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not a URDF (XML or schema error, as reported by urdf-rs).
    #[error("cannot parse URDF: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// Two links or two joints share a name.
    #[error("URDF has two {kind}s named '{name}'")]
    DuplicateName {
        /// "link" or "joint".
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint the hexapod needs is not in the URDF.
    #[error(
        "URDF has no joint '{name}': a hexapod needs legN_coxa_joint, legN_femur_joint, \
         legN_tibia_joint (revolute) and legN_foot_joint (fixed) for N = 1..6"
    )]
    MissingJoint {
        /// Name of the missing joint.
        name: String,
    },
    /// The URDF has a joint the hexapod model does not know.
    #[error(
        "URDF joint '{name}' is not part of the hexapod model: only legN_coxa_joint, \
         legN_femur_joint, legN_tibia_joint and legN_foot_joint for N = 1..6 are allowed"
    )]
    UnexpectedJoint {
        /// Name of the extra joint.
        name: String,
    },
    /// A link the hexapod needs is not in the URDF.
    #[error(
        "URDF has no link '{name}': a hexapod needs base_link and legN_coxa, legN_femur, \
         legN_tibia, legN_foot for N = 1..6"
    )]
    MissingLink {
        /// Name of the missing link.
        name: String,
    },
    /// The URDF has a link the hexapod model does not know.
    #[error(
        "URDF link '{name}' is not part of the hexapod model: only base_link and legN_coxa, \
         legN_femur, legN_tibia, legN_foot for N = 1..6 are allowed"
    )]
    UnexpectedLink {
        /// Name of the extra link.
        name: String,
    },
    /// A joint has the wrong type.
    #[error("URDF joint '{joint}' is {found}, it must be {expected}")]
    WrongJointType {
        /// Joint name.
        joint: String,
        /// Required type.
        expected: &'static str,
        /// Type found.
        found: String,
    },
    /// A joint connects the wrong links (the tree is not six coxa-femur-tibia-foot chains
    /// hanging from `base_link`).
    #[error("URDF joint '{joint}' has {end} link '{found}', it must be '{expected}'")]
    WrongTopology {
        /// Joint name.
        joint: String,
        /// "parent" or "child".
        end: &'static str,
        /// Required link.
        expected: String,
        /// Link found.
        found: String,
    },
    /// A joint's frame or axis does not follow the paper's Table 1 (modified DH) structure,
    /// which the closed-form kinematics relies on.
    #[error(
        "URDF joint '{joint}' does not follow the DH structure of Table 1: {requirement}; it has {found}"
    )]
    NotDhChain {
        /// Joint name.
        joint: String,
        /// What the joint must satisfy.
        requirement: &'static str,
        /// What the joint has: its origin and axis.
        found: String,
    },
    /// A link of the leg has zero length.
    #[error("URDF link '{link}' has zero length: the joint after it must be offset along +x")]
    ZeroLengthLink {
        /// Link name.
        link: String,
    },
    /// A number in the URDF is NaN or infinite.
    #[error("URDF {element} has a non-finite {field}: {value}")]
    NotFinite {
        /// Element, for example "joint 'leg1_coxa_joint'".
        element: String,
        /// Field, for example "origin xyz".
        field: &'static str,
        /// The value read.
        value: f64,
    },
    /// Joint limits are missing or inconsistent.
    #[error(
        "URDF joint '{joint}' has invalid limits (lower {lower}, upper {upper}, effort {effort}, \
         velocity {velocity}): they must be finite with lower < upper, effort > 0 and velocity > 0"
    )]
    InvalidLimits {
        /// Joint name.
        joint: String,
        /// Lower limit (rad).
        lower: f64,
        /// Upper limit (rad).
        upper: f64,
        /// Effort limit (N.m).
        effort: f64,
        /// Velocity limit (rad/s).
        velocity: f64,
    },
    /// A parameter of a model change (payload, mass, effort) out of its range.
    #[error("{what} = {value} is not allowed: {allowed}")]
    BadParameter {
        /// The parameter.
        what: String,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A link that must carry mass has none, a negative one, or more than
    /// [`crate::MAX_LINK_MASS`].
    #[error(
        "URDF link '{link}' has mass {} kg: allowed is (0, {:e}] kg",
        Quoted(*.mass),
        crate::MAX_LINK_MASS
    )]
    MassOutOfRange {
        /// Link name.
        link: String,
        /// Mass read (kg).
        mass: f64,
    },
    /// A foot frame carries mass; the model keeps feet as massless frames.
    #[error(
        "URDF link '{link}' has mass {mass} kg: foot frames must be massless (put the mass in the tibia)"
    )]
    MassiveFoot {
        /// Link name.
        link: String,
        /// Mass read (kg).
        mass: f64,
    },
    /// An inertia tensor is not positive definite.
    #[error(
        "URDF link '{link}' has an inertia tensor that is not positive definite \
         (principal moments {principal:?} kg.m^2)"
    )]
    InertiaNotPositiveDefinite {
        /// Link name.
        link: String,
        /// Principal moments (kg.m^2).
        principal: [f64; 3],
    },
    /// A principal moment of inertia above [`crate::MAX_LINK_INERTIA`].
    #[error(
        "URDF link '{link}' has principal moments {principal:?} kg.m^2: allowed are moments up \
         to {:e} kg.m^2",
        crate::MAX_LINK_INERTIA
    )]
    InertiaTooLarge {
        /// Link name.
        link: String,
        /// Principal moments (kg.m^2), ascending.
        principal: [f64; 3],
    },
    /// An inertia tensor breaks the triangle inequality (no rigid body has it).
    #[error(
        "URDF link '{link}' has principal moments {principal:?} kg.m^2 that violate the \
         triangle inequality (each must be at most the sum of the other two)"
    )]
    InertiaTriangleInequality {
        /// Link name.
        link: String,
        /// Principal moments (kg.m^2).
        principal: [f64; 3],
    },
}

/// Why a kinematic query has no valid answer. Each variant says which leg or input, the
/// offending value and what is allowed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KinError {
    /// An input is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which input, for example "foot target of leg 1 (LF), x".
        what: String,
        /// The value given.
        value: f64,
    },
    /// A foot target lies outside the annulus the femur and tibia can reach.
    #[error(
        "foot target of {leg} is unreachable: it is {distance:.6} m from the femur joint, \
         {excess:.6} m outside the reachable range [{min:.6}, {max:.6}] m"
    )]
    Unreachable {
        /// The leg.
        leg: LegId,
        /// Distance from the femur joint to the target (m).
        distance: f64,
        /// Smallest reachable distance, `|Lf - Lt|` (m).
        min: f64,
        /// Largest reachable distance, `Lf + Lt` (m).
        max: f64,
        /// How far outside the range the target is (m, positive).
        excess: f64,
    },
    /// The inverse kinematics needs a joint angle outside its limits.
    #[error(
        "{leg} {joint} angle {value:.6} rad is outside its limits [{lower:.6}, {upper:.6}] rad"
    )]
    JointLimit {
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: LegJoint,
        /// Angle needed (rad).
        value: f64,
        /// Lower limit (rad).
        lower: f64,
        /// Upper limit (rad).
        upper: f64,
    },
    /// The leg Jacobian is singular (foot on the coxa axis, or knee straight or folded), so
    /// joint rates for a foot velocity are not determined.
    #[error(
        "Jacobian of {leg} is singular: normalized determinant {measure:e} is below {tolerance:e} \
         (foot on the coxa axis, or knee straight or folded)"
    )]
    Singular {
        /// The leg.
        leg: LegId,
        /// `|det J| / (Lf Lt (Lc + Lf + Lt))`, dimensionless.
        measure: f64,
        /// The threshold it fell below.
        tolerance: f64,
    },
    /// A leg number outside 1..=6.
    #[error(
        "invalid leg number {number}: legs are numbered 1 to 6 (1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF)"
    )]
    InvalidLeg {
        /// The number given.
        number: i64,
    },
    /// Input and output buffers of a batch call differ in length.
    #[error("{what} has length {found}, expected {expected}")]
    SizeMismatch {
        /// Which buffer.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// One row of a batch call failed.
    #[error("row {row}: {source}")]
    InBatch {
        /// Index of the failing row.
        row: usize,
        /// What went wrong there.
        source: Box<KinError>,
    },
}
