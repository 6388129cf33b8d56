//! Faults of the robot: a servo that goes limp, sticks or weakens, or a leg lost, on either
//! engine ([`crate::engine::Simulation::apply_fault`]), and when a walk has them happen
//! ([`ScheduledFault`], the walk config's `[[faults]]`).
//!
//! | kind | what the joint gets from then on |
//! |---|---|
//! | `limp` | no torque: the motor's duty and its back-EMF damping are gone (a dead servo) |
//! | `stuck` | locked at its angle of that instant, whatever the command: a stiff spring ([`STUCK_STIFFNESS`] times the servo's gain, no torque limit, the jammed gear train) |
//! | `weak` | the servo's law with its stall torque and gain times `fraction` (its back-EMF damping kept, so its no-load speed drops likewise) |
//! | `lost` | the whole leg: its links keep [`LOST_MASS_FRACTION`] of their mass and inertia, its foot leaves the contact, its joints are locked as `stuck` (a leg broken off at the hip) |

use hexapod_kin::{LegId, LegJoint, NUM_JOINTS, Quoted, joint_index};

use crate::engine::SimError;
use crate::engine::{Drive, Servo};

/// How many times the servo's proportional gain holds a stuck joint.
pub const STUCK_STIFFNESS: f64 = 100.0;

/// The fraction of their mass and inertia a lost leg's links keep: enough for the dynamics to
/// stay regular, 0.1 % of the leg.
pub const LOST_MASS_FRACTION: f64 = 1e-3;

/// What goes wrong (serialized by its [`FaultKind::name`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The servo gives no torque at all.
    Limp,
    /// The joint locks at its angle of that instant.
    Stuck,
    /// The servo keeps `fraction` (in `(0, 1)`) of its stall torque and gain.
    Weak {
        /// The fraction kept.
        fraction: f64,
    },
    /// The whole leg is lost.
    Lost,
}

impl FaultKind {
    /// The kind's name in configurations: `limp`, `stuck`, `weak`, `lost`.
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::Limp => "limp",
            FaultKind::Stuck => "stuck",
            FaultKind::Weak { .. } => "weak",
            FaultKind::Lost => "lost",
        }
    }

    /// The names allowed, for error messages.
    pub const NAMES: &'static str = "limp, stuck, weak (with a fraction in (0, 1)), lost";
}

/// One fault: which joints, and what happens to them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// The leg.
    pub leg: LegId,
    /// The joint; `None` for every joint of the leg (a `lost` leg has `None`).
    pub joint: Option<LegJoint>,
    /// What happens.
    pub kind: FaultKind,
}

impl Fault {
    /// Checks the fault: a weak fraction in `(0, 1)`, no joint for a lost leg.
    pub fn validate(&self) -> Result<(), SimError> {
        match self.kind {
            FaultKind::Weak { fraction } if !(fraction > 0.0 && fraction < 1.0) => {
                Err(SimError::BadFault {
                    what: self.to_string(),
                    reason: format!(
                        "fraction = {} is outside its allowed range (0, 1)",
                        Quoted(fraction)
                    ),
                })
            }
            FaultKind::Lost if self.joint.is_some() => Err(SimError::BadFault {
                what: self.to_string(),
                reason: "a lost leg loses all its joints: give joint \"all\" (or none)".into(),
            }),
            _ => Ok(()),
        }
    }

    /// The joints it touches (leg-major indices).
    pub fn joints(&self) -> impl Iterator<Item = usize> + '_ {
        LegJoint::ALL
            .into_iter()
            .filter(|j| self.joint.is_none_or(|mine| mine == *j))
            .map(|j| joint_index(self.leg, j))
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let joint = self.joint.map_or("all joints", |j| j.name());
        match self.kind {
            FaultKind::Weak { fraction } => {
                write!(f, "{} {joint} weak ({})", self.leg, Quoted(fraction))
            }
            kind => write!(f, "{} {joint} {}", self.leg, kind.name()),
        }
    }
}

/// The state of one joint's servo.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum JointHealth {
    /// As built.
    #[default]
    Working,
    /// No torque.
    Limp,
    /// Locked at `angle` (rad).
    Stuck {
        /// The angle (rad).
        angle: f64,
    },
    /// `fraction` of its stall torque and gain.
    Weak {
        /// The fraction kept, in `(0, 1)`.
        fraction: f64,
    },
}

/// Every joint's health and which legs are lost: what [`crate::engine::Simulation::apply_fault`]
/// changed.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Health {
    /// Each joint's servo, leg-major.
    pub joints: [JointHealth; NUM_JOINTS],
    /// Which legs are lost, in [`LegId::ALL`] order.
    pub lost: [bool; hexapod_kin::NUM_LEGS],
}

impl Health {
    /// Whether every joint works and no leg is lost.
    pub fn is_intact(&self) -> bool {
        *self == Health::default()
    }
}

impl Health {
    /// Checks that each fault could happen: stuck angles finite, weak fractions in `(0, 1)`.
    pub fn validate(&self) -> Result<(), SimError> {
        for (j, health) in self.joints.iter().enumerate() {
            let ok = match *health {
                JointHealth::Working | JointHealth::Limp => true,
                JointHealth::Stuck { angle } => angle.is_finite(),
                JointHealth::Weak { fraction } => fraction > 0.0 && fraction < 1.0,
            };
            if !ok {
                return Err(SimError::BadFault {
                    what: format!("of joint {j} in a state, {health:?}"),
                    reason: "a stuck angle is a finite number of rad, a weak fraction is in (0, 1)"
                        .into(),
                });
            }
        }
        Ok(())
    }

    /// The servo of each joint as its health leaves it, from the servos as built: a limp one
    /// without torque or damping, a weak one with its stall torque and gain scaled.
    pub(crate) fn servos(&self, built: &[Servo; NUM_JOINTS]) -> [Servo; NUM_JOINTS] {
        std::array::from_fn(|j| match self.joints[j] {
            JointHealth::Working | JointHealth::Stuck { .. } => built[j],
            JointHealth::Limp => Servo {
                stall_torque: 0.0,
                stiffness: 0.0,
                damping: 0.0,
            },
            JointHealth::Weak { fraction } => Servo {
                stall_torque: built[j].stall_torque * fraction,
                stiffness: built[j].stiffness * fraction,
                damping: built[j].damping,
            },
        })
    }

    /// The drive of joint `j` with this health: `working` (its servo's own drive) unless it
    /// is limp (no torque) or stuck (the stiff spring at its angle; the servo's explicit law
    /// holding that angle for a joint integrated explicitly, `implicit` false, where a stiff
    /// spring would not be stable; no torque on such a joint of a lost leg). `servo` is the
    /// built one, `q` and `rate` the joint's state.
    pub(crate) fn drive(
        &self,
        j: usize,
        servo: &Servo,
        implicit: bool,
        q: f64,
        rate: f64,
        working: impl FnOnce() -> Drive,
    ) -> Drive {
        match (self.joints[j], implicit) {
            // An explicit spring on a link all but massless would not be stable.
            (_, false) if self.lost[j / 3] => Drive::Explicit { torque: 0.0 },
            (JointHealth::Working | JointHealth::Weak { .. }, _) => working(),
            (JointHealth::Limp, true) => Drive::Constant { torque: 0.0 },
            (JointHealth::Limp, false) => Drive::Explicit { torque: 0.0 },
            (JointHealth::Stuck { angle }, true) => Drive::Spring {
                stiffness: STUCK_STIFFNESS * servo.stiffness,
                rest: angle,
            },
            (JointHealth::Stuck { angle }, false) => servo.explicit(q, rate, angle, 0.0),
        }
    }
}
