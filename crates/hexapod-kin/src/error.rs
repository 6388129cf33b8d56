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
    /// A link named by a model change is not in the URDF.
    #[error("URDF has no link '{name}'")]
    MissingLink {
        /// Name of the missing link.
        name: String,
    },
    /// A joint names a link the URDF does not have.
    #[error("URDF joint '{joint}' has {end} link '{link}', which is not in the URDF")]
    JointToMissingLink {
        /// Joint name.
        joint: String,
        /// "parent" or "child".
        end: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("URDF link '{link}' is the child of two joints, '{}' and '{}': a URDF is a tree", .joints[0], .joints[1])]
    TwoParents {
        /// Link name.
        link: String,
        /// The two joints.
        joints: [String; 2],
    },
    /// The URDF has no root link, or several.
    #[error("URDF must have exactly one root link (a link no joint moves), it has {roots:?}")]
    NotOneRoot {
        /// The links without a parent joint.
        roots: Vec<String>,
    },
    /// Links joined in a cycle.
    #[error("URDF link '{link}' is in a cycle of joints: a URDF is a tree")]
    Cycle {
        /// A link of the cycle.
        link: String,
    },
    /// A joint's axis is zero.
    #[error("URDF joint '{joint}' has a zero axis: it must be a non-zero vector")]
    ZeroAxis {
        /// Joint name.
        joint: String,
    },
    /// The body does not have six legs.
    #[error(
        "URDF body '{body}' has {found} chains of moving joints ({chains:?}): a hexapod has six \
         legs of three revolute joints (and, beside them, only chains of one or two joints, \
         which are held fixed)"
    )]
    LegCount {
        /// The body link.
        body: String,
        /// How many chains leave it.
        found: usize,
        /// The first joint of each.
        chains: Vec<String>,
    },
    /// A leg branches.
    #[error(
        "URDF link '{link}' of a leg has {} moving joints ({joints:?}): a leg is one chain",
        .joints.len()
    )]
    BranchingLeg {
        /// The link where the chain branches.
        link: String,
        /// The joints that leave it.
        joints: Vec<String>,
    },
    /// A leg of other than three joints.
    #[error(
        "the leg that starts at URDF joint '{first_joint}' has {} moving joints ({joints:?}): \
         a leg has three revolute joints (coxa, femur, tibia)",
        .joints.len()
    )]
    LegJointCount {
        /// The leg's first joint.
        first_joint: String,
        /// Its moving joints.
        joints: Vec<String>,
    },
    /// A coxa axis too far from the body's vertical.
    #[error(
        "URDF joint '{joint}' is a leg's first joint (the coxa) but its axis is {:.1} deg from \
         the body's vertical: allowed is up to 30 deg",
        .tilt.to_degrees()
    )]
    CoxaNotVertical {
        /// The coxa joint.
        joint: String,
        /// Angle between its axis and the body's z axis (rad).
        tilt: f64,
    },
    /// A leg whose joint axes do not have the closed form's structure.
    #[error(
        "{leg} (first joint '{first_joint}') does not have the structure this version solves: \
         the coxa axis parallel to the body's z, the femur axis at right angles to it and the \
         tibia axis parallel to the femur's (to 1e-9)"
    )]
    UnsupportedLeg {
        /// The leg.
        leg: LegId,
        /// Its first joint.
        first_joint: String,
    },
    /// No foot point could be found.
    #[error(
        "{leg}: no foot found on its last link '{link}' (no fixed child frame, no sphere, box, \
         cylinder or capsule collision): give the foot point with --foot-offset X,Y,Z (m, in \
         that link's frame; TOML [robot] foot_offset, Python feet=)"
    )]
    NoFoot {
        /// The leg.
        leg: LegId,
        /// Its last link.
        link: String,
    },
    /// A foot point was given for a link that ends no leg.
    #[error(
        "a foot point is given for link '{link}', which is not a leg's last link: those are {last_links:?}"
    )]
    FootOfNoLeg {
        /// The link named.
        link: String,
        /// Each leg's last link.
        last_links: Vec<String>,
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
    /// A link of the leg has zero length.
    #[error(
        "URDF link '{link}' has zero length: the next joint axis (or the foot) must lie away \
         from its own axis"
    )]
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
        "URDF link '{link}' has mass {} kg: allowed is (0, {:e}] kg (repair: --bound-mass KG, \
         or --inertia-from-geometry DENSITY)",
        Quoted(*.mass),
        crate::MAX_LINK_MASS
    )]
    MassOutOfRange {
        /// Link name.
        link: String,
        /// Mass read (kg).
        mass: f64,
    },
    /// An inertia tensor is not positive definite.
    #[error(
        "URDF link '{link}' has an inertia tensor that is not positive definite \
         (principal moments {principal:?} kg.m^2; repair: --bound-inertia KGM2, or \
         --inertia-from-geometry DENSITY)"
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
         triangle inequality (each must be at most the sum of the other two; repair: \
         --balance-inertia)"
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
    /// On a leg solved on its exact chain, the polish of the closed form's guess did not
    /// converge: the target is at the edge of reach, or beyond it.
    #[error(
        "foot target of {leg} is unreachable on its exact chain: the closed form's guess is \
         {residual:.6} m from it and Newton's method did not converge"
    )]
    ChainUnreachable {
        /// The leg.
        leg: LegId,
        /// Distance of the guess's foot from the target (m).
        residual: f64,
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
