//! Leg and joint identifiers, in the order used by every array of the workspace.

use std::fmt;

use nalgebra::SVector;

use crate::KinError;

/// Number of legs.
pub const NUM_LEGS: usize = 6;
/// Number of actuated joints (3 per leg).
pub const NUM_JOINTS: usize = 3 * NUM_LEGS;

/// The 18 joint angles (rad), leg-major: leg 1 coxa, femur, tibia, then leg 2, ... leg 6.
pub type JointVector = SVector<f64, NUM_JOINTS>;

/// One of the six legs, numbered as in the paper (1..6) and counter-clockwise seen from above,
/// starting at the left front: 1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF. The tripods are {1, 3, 5}
/// and {2, 4, 6}; the middle legs are 2 and 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum LegId {
    /// Leg 1, left front.
    LeftFront = 0,
    /// Leg 2, left middle.
    LeftMiddle = 1,
    /// Leg 3, left rear.
    LeftRear = 2,
    /// Leg 4, right rear.
    RightRear = 3,
    /// Leg 5, right middle.
    RightMiddle = 4,
    /// Leg 6, right front.
    RightFront = 5,
}

impl LegId {
    /// All legs in array order (leg 1 first).
    pub const ALL: [LegId; NUM_LEGS] = [
        LegId::LeftFront,
        LegId::LeftMiddle,
        LegId::LeftRear,
        LegId::RightRear,
        LegId::RightMiddle,
        LegId::RightFront,
    ];

    /// Position of this leg in arrays of six legs (0..6).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The paper's leg number (1..=6).
    pub const fn number(self) -> usize {
        self as usize + 1
    }

    /// The leg with the paper's number `number` (1..=6).
    pub fn from_number(number: i64) -> Result<LegId, KinError> {
        usize::try_from(number)
            .ok()
            .and_then(|n| n.checked_sub(1))
            .and_then(|i| Self::ALL.get(i).copied())
            .ok_or(KinError::InvalidLeg { number })
    }

    /// Two-letter name: "LF", "LM", "LR", "RR", "RM", "RF".
    pub const fn short_name(self) -> &'static str {
        match self {
            LegId::LeftFront => "LF",
            LegId::LeftMiddle => "LM",
            LegId::LeftRear => "LR",
            LegId::RightRear => "RR",
            LegId::RightMiddle => "RM",
            LegId::RightFront => "RF",
        }
    }
}

impl fmt::Display for LegId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "leg {} ({})", self.number(), self.short_name())
    }
}

/// The three joints of a leg, from the body outwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum LegJoint {
    /// Coxa (hip yaw), angle `theta1` about the hip frame's z axis.
    Coxa = 0,
    /// Femur (hip pitch), angle `theta2`; positive lifts the femur.
    Femur = 1,
    /// Tibia (knee), angle `theta3`, measured from the femur; negative bends the knee down.
    Tibia = 2,
}

impl LegJoint {
    /// The joints of a leg in order.
    pub const ALL: [LegJoint; 3] = [LegJoint::Coxa, LegJoint::Femur, LegJoint::Tibia];

    /// Position of this joint within its leg (0..3).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name, as in the URDF joint names (`legN_<name>_joint`).
    pub const fn name(self) -> &'static str {
        match self {
            LegJoint::Coxa => "coxa",
            LegJoint::Femur => "femur",
            LegJoint::Tibia => "tibia",
        }
    }
}

impl fmt::Display for LegJoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Index of `joint` of `leg` in a [`JointVector`]: `3 * leg.index() + joint.index()`.
pub const fn joint_index(leg: LegId, joint: LegJoint) -> usize {
    3 * leg.index() + joint.index()
}
