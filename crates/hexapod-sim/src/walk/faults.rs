//! When a walk has faults happen: [`ScheduledFault`], the walk config's `[[faults]]` and
//! `walk --fault`. What a fault does to the robot is the engine's
//! ([`crate::engine::health`]).

use hexapod_kin::{LegId, LegJoint, Quoted};

use crate::engine::{Fault, FaultKind, SimError};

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
