//! Faults of the robot: a servo that goes limp, sticks or weakens, or a leg lost, on either
//! engine ([`crate::Simulation::apply_fault`]), and when a walk has them happen
//! ([`ScheduledFault`], the walk config's `[[faults]]`).
//!
//! | kind | what the joint gets from then on |
//! |---|---|
//! | `limp` | no torque: the motor's duty and its back-EMF damping are gone (a dead servo) |
//! | `stuck` | locked at its angle of that instant, whatever the command: a stiff spring ([`STUCK_STIFFNESS`] times the servo's gain, no torque limit, the jammed gear train) |
//! | `weak` | the servo's law with its stall torque and gain times `fraction` (its back-EMF damping kept, so its no-load speed drops likewise) |
//! | `lost` | the whole leg: its links keep [`LOST_MASS_FRACTION`] of their mass and inertia, its foot leaves the contact, its joints are locked as `stuck` (a leg broken off at the hip) |

use hexapod_kin::{LegId, LegJoint, NUM_JOINTS, Quoted, joint_index};

use crate::SimError;
use crate::servo::{Drive, Servo};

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

/// A fault that happens during a walk. Serialized as `time`, `leg` (1..=6), `joint`
/// (`coxa`, `femur`, `tibia` or `all`, the default), `kind` and, for `weak`, `fraction`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "FaultSpec", into = "FaultSpec")]
pub struct ScheduledFault {
    /// Walk time (s, >= 0) of the step it happens at (rounded to a whole step).
    pub time: f64,
    /// The fault.
    pub fault: Fault,
}

/// The serialized form of a [`ScheduledFault`].
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultSpec {
    time: f64,
    leg: i64,
    #[serde(default = "all_joints")]
    joint: String,
    kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fraction: Option<f64>,
}

fn all_joints() -> String {
    "all".into()
}

impl TryFrom<FaultSpec> for ScheduledFault {
    type Error = SimError;

    fn try_from(spec: FaultSpec) -> Result<Self, SimError> {
        ScheduledFault::parse_parts(spec.time, spec.leg, &spec.joint, &spec.kind, spec.fraction)
    }
}

impl From<ScheduledFault> for FaultSpec {
    fn from(f: ScheduledFault) -> FaultSpec {
        FaultSpec {
            time: f.time,
            leg: f.fault.leg.number() as i64,
            joint: f.fault.joint.map_or("all", |j| j.name()).into(),
            kind: f.fault.kind.name().into(),
            fraction: match f.fault.kind {
                FaultKind::Weak { fraction } => Some(fraction),
                _ => None,
            },
        }
    }
}

impl ScheduledFault {
    /// The fault of `time` (s), `leg` (1..=6), `joint` (`coxa`, `femur`, `tibia`, `all`),
    /// `kind` (`limp`, `stuck`, `weak`, `lost`) and, for `weak` only, `fraction`; checked.
    pub fn parse_parts(
        time: f64,
        leg: i64,
        joint: &str,
        kind: &str,
        fraction: Option<f64>,
    ) -> Result<ScheduledFault, SimError> {
        let bad = |reason: String| SimError::BadFault {
            what: format!("at {} s on leg {leg} {joint} {kind}", Quoted(time)),
            reason,
        };
        if !(time.is_finite() && time >= 0.0) {
            return Err(bad(format!(
                "time = {} s is outside its allowed range [0, inf)",
                Quoted(time)
            )));
        }
        let leg = LegId::from_number(leg)
            .map_err(|_| bad(format!("leg = {leg} is not a leg: the legs are 1 to 6")))?;
        let joint = match joint {
            "all" => None,
            name => Some(
                LegJoint::ALL
                    .into_iter()
                    .find(|j| j.name() == name)
                    .ok_or_else(|| {
                        bad(format!(
                            "joint = {name:?} is not one of: coxa, femur, tibia, all"
                        ))
                    })?,
            ),
        };
        let kind = match (kind, fraction) {
            ("limp", None) => FaultKind::Limp,
            ("stuck", None) => FaultKind::Stuck,
            ("lost", None) => FaultKind::Lost,
            ("weak", Some(fraction)) => FaultKind::Weak { fraction },
            ("weak", None) => {
                return Err(bad(
                    "a weak servo needs the fraction of its stall torque it keeps, in (0, 1)"
                        .into(),
                ));
            }
            ("limp" | "stuck" | "lost", Some(_)) => {
                return Err(bad(format!("fraction is for weak servos only, not {kind}")));
            }
            (other, _) => {
                return Err(bad(format!(
                    "kind = {other:?} is not one of: {}",
                    FaultKind::NAMES
                )));
            }
        };
        let fault = Fault { leg, joint, kind };
        fault.validate()?;
        Ok(ScheduledFault { time, fault })
    }

    /// The fault of a command-line argument `T,LEG,JOINT,KIND` (`KIND` is `limp`, `stuck`,
    /// `lost` or `weak:FRACTION`): `3,2,femur,limp`, `4,5,all,weak:0.3`, `2,1,all,lost`.
    pub fn parse(text: &str) -> Result<ScheduledFault, SimError> {
        let bad = |reason: &str| SimError::BadFault {
            what: format!("{text:?}"),
            reason: format!(
                "{reason}; a fault is T,LEG,JOINT,KIND: time (s), leg 1-6, joint (coxa, femur, \
                 tibia or all) and kind (limp, stuck, lost or weak:FRACTION), as in 3,2,femur,limp"
            ),
        };
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [time, leg, joint, kind] = parts[..] else {
            return Err(bad(&format!("it has {} parts, not 4", parts.len())));
        };
        let time: f64 = time
            .parse()
            .map_err(|_| bad(&format!("time {time:?} is not a number")))?;
        let leg: i64 = leg
            .parse()
            .map_err(|_| bad(&format!("leg {leg:?} is not a whole number")))?;
        let (kind, fraction) = match kind.split_once(':') {
            Some((kind, fraction)) => (
                kind,
                Some(
                    fraction
                        .parse::<f64>()
                        .map_err(|_| bad(&format!("fraction {fraction:?} is not a number")))?,
                ),
            ),
            None => (kind, None),
        };
        ScheduledFault::parse_parts(time, leg, joint, kind, fraction)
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

/// Every joint's health and which legs are lost: what [`crate::Simulation::apply_fault`]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_parse_from_the_command_line_and_round_trip_through_toml() {
        let limp = ScheduledFault::parse("3,2,femur,limp").unwrap();
        assert_eq!(limp.time, 3.0);
        assert_eq!(limp.fault.leg, LegId::LeftMiddle);
        assert_eq!(limp.fault.joint, Some(LegJoint::Femur));
        assert_eq!(limp.fault.kind, FaultKind::Limp);
        let weak = ScheduledFault::parse("4, 5, all, weak:0.3").unwrap();
        assert_eq!(weak.fault.kind, FaultKind::Weak { fraction: 0.3 });
        assert_eq!(weak.fault.joints().collect::<Vec<_>>(), vec![12, 13, 14]);
        #[derive(serde::Serialize, serde::Deserialize)]
        struct Walk {
            faults: Vec<ScheduledFault>,
        }
        let text = toml::to_string(&Walk {
            faults: vec![limp, weak],
        })
        .unwrap();
        let back: Walk = toml::from_str(&text).unwrap();
        assert_eq!(back.faults, vec![limp, weak]);
        let lost: Walk = toml::from_str("[[faults]]\ntime = 1\nleg = 6\nkind = \"lost\"").unwrap();
        assert_eq!(lost.faults[0].fault.joint, None);
    }

    #[test]
    fn bad_faults_name_what_is_wrong_and_what_is_allowed() {
        for (text, expected) in [
            ("3,7,femur,limp", "the legs are 1 to 6"),
            ("3,2,knee,limp", "not one of: coxa, femur, tibia, all"),
            ("3,2,femur,broken", "not one of: limp, stuck, weak"),
            ("3,2,femur,weak", "needs the fraction"),
            ("3,2,femur,weak:1.5", "(0, 1)"),
            ("3,2,femur,weak:nan", "(0, 1)"),
            ("3,2,femur,limp:0.5", "for weak servos only"),
            ("3,2,femur,lost", "loses all its joints"),
            ("-1,2,femur,limp", "[0, inf)"),
            ("inf,2,femur,limp", "[0, inf)"),
            ("3,2,femur", "3 parts, not 4"),
            ("x,2,femur,limp", "not a number"),
        ] {
            let error = ScheduledFault::parse(text).unwrap_err().to_string();
            assert!(error.contains(expected), "{text}: {error}");
        }
    }
}
