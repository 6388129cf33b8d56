//! How a walk answers faults ([`Recovery`]): it learns of a failed leg after a delay or from
//! its servos' tracking error, re-plans the gait for the legs that still work
//! ([`hexapod_kin::GaitPlanner::for_working_legs`]), moves the joints over to the new plan,
//! and has the distributor split the load over the working legs within their torque limits.
//! What happened is kept as [`WalkEvent`]s.

use hexapod_kin::{JointVector, LegId, NUM_JOINTS, NUM_LEGS, Quoted, WalkCommand};
use nalgebra::Vector2;
use serde_json::{Value, json};

use crate::engine::Fault;
use crate::engine::SimError;

/// How the walk's controller learns that a leg has failed (serialized by its
/// [`Detection::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Detection {
    /// [`Recovery::delay`] after the fault: a supervisor told of it (the servo's own error
    /// flags, a watchdog).
    #[default]
    Delay,
    /// From the servos' position readings: a joint further than [`Recovery::tracking_error`]
    /// from its target for [`Recovery::tracking_time`] has failed.
    Tracking,
}

impl Detection {
    /// Every choice.
    pub const ALL: [Detection; 2] = [Detection::Delay, Detection::Tracking];

    /// The choice's name in configurations: `delay` or `tracking`.
    pub fn name(self) -> &'static str {
        match self {
            Detection::Delay => "delay",
            Detection::Tracking => "tracking",
        }
    }

    /// The choice of this [`Detection::name`].
    pub fn from_name(name: &str) -> Option<Detection> {
        Self::ALL.into_iter().find(|d| d.name() == name)
    }
}

/// How a walk answers faults. Serialized with its field names; a missing field is the
/// default's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Recovery {
    /// Re-plan the gait for the working legs once a failed leg is known (default true); off,
    /// the walk goes on with its gait as if nothing happened.
    pub replan: bool,
    /// How a failed leg becomes known.
    pub detection: Detection,
    /// With [`Detection::Delay`]: how long after the fault (s, in [0, 10]; default 0.1).
    pub delay: f64,
    /// With [`Detection::Tracking`]: the position error (rad, in (0, 3]; default 0.2, 1.2
    /// times the servo's compliance slope, beyond which it gives its stall torque) ...
    pub tracking_error: f64,
    /// ... held for this long (s, in (0, 10]; default 0.1).
    pub tracking_time: f64,
    /// Time (s, in (0, 10]; default 1) over which the joints move from the old plan to the
    /// new one's standing pose before the new gait starts walking.
    pub transition_time: f64,
}

impl Default for Recovery {
    fn default() -> Self {
        Self {
            replan: true,
            detection: Detection::Delay,
            delay: 0.1,
            tracking_error: 0.2,
            tracking_time: 0.1,
            transition_time: 1.0,
        }
    }
}

impl Recovery {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), SimError> {
        use crate::engine::check;
        check("recovery.delay", self.delay, 0.0, 10.0)?;
        check("recovery.tracking_error", self.tracking_error, 1e-6, 3.0)?;
        check("recovery.tracking_time", self.tracking_time, 1e-6, 10.0)?;
        check("recovery.transition_time", self.transition_time, 1e-6, 10.0)
    }
}

/// Something that happened during a walk.
#[derive(Debug, Clone, PartialEq)]
pub enum WalkEventKind {
    /// A fault happened.
    Fault(Fault),
    /// The controller learned that a leg failed: `how` it knew (the delay, or the joint and
    /// its tracking error).
    Detected {
        /// The leg.
        leg: LegId,
        /// How it knew.
        how: String,
    },
    /// The gait was re-planned for the working legs.
    Replanned {
        /// The legs it walks on, in [`LegId::ALL`] order.
        working: [bool; NUM_LEGS],
        /// How far the body moved over its feet (m, body frame x and y).
        body_shift: Vector2<f64>,
        /// Whether the body sways over each support triangle instead (four legs).
        sways: bool,
        /// The plan's least static stability margin (m).
        margin: f64,
        /// The command it walks (scaled to the slower gait).
        command: WalkCommand,
    },
    /// No gait could be planned for the working legs: the walk goes on as it was.
    ReplanFailed(String),
    /// The legs cannot take up the ground (why): the gait is planned for level ground, and the
    /// body tilts with the ground.
    LevelPlan(String),
}

/// Something that happened during a walk, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkEvent {
    /// Walk time (s).
    pub time: f64,
    /// What happened.
    pub kind: WalkEventKind,
}

impl WalkEvent {
    /// The event as the report (and Python) has it: `time` (s), `kind` (`fault`, `detected`,
    /// `replanned`, `replan-failed`, `level-plan`), `leg` (1..=6, for a fault or a detection) or, for a
    /// re-plan, `working` (the legs walked on), `body_shift` (m), `sways` and `margin` (m);
    /// and `description`, the sentence the summary prints.
    pub fn to_json(&self) -> Value {
        let mut value = json!({
            "time": self.time,
            "description": self.to_string(),
        });
        let (kind, extra) = match &self.kind {
            WalkEventKind::Fault(fault) => ("fault", json!({"leg": fault.leg.number()})),
            WalkEventKind::Detected { leg, .. } => ("detected", json!({"leg": leg.number()})),
            WalkEventKind::Replanned {
                working,
                body_shift,
                sways,
                margin,
                ..
            } => (
                "replanned",
                json!({
                    "working": LegId::ALL.iter().filter(|l| working[l.index()]).map(|l| l.number()).collect::<Vec<_>>(),
                    "body_shift": [body_shift.x, body_shift.y],
                    "sways": sways,
                    "margin": margin,
                }),
            ),
            WalkEventKind::ReplanFailed(_) => ("replan-failed", json!({})),
            WalkEventKind::LevelPlan(_) => ("level-plan", json!({})),
        };
        value["kind"] = kind.into();
        if let (Value::Object(all), Value::Object(extra)) = (&mut value, extra) {
            all.extend(extra);
        }
        value
    }
}

/// Leg numbers of the legs set in `legs`, as `1, 3, 4`.
pub fn leg_numbers(legs: &[bool; NUM_LEGS]) -> String {
    LegId::ALL
        .into_iter()
        .filter(|l| legs[l.index()])
        .map(|l| l.number().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

impl std::fmt::Display for WalkEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.3} s: ", self.time)?;
        match &self.kind {
            WalkEventKind::Fault(fault) => write!(f, "fault: {fault}"),
            WalkEventKind::Detected { leg, how } => write!(f, "{leg} known to have failed ({how})"),
            WalkEventKind::Replanned {
                working,
                body_shift,
                sways,
                margin,
                command,
            } => {
                write!(f, "re-planned on legs {}: wave, ", leg_numbers(working))?;
                if *sways {
                    write!(f, "body swaying over each support triangle")?;
                } else {
                    write!(
                        f,
                        "body shifted ({:.3}, {:.3}) m",
                        body_shift.x, body_shift.y
                    )?;
                }
                write!(
                    f,
                    ", stability margin {:.1} mm, forward {:.4} m/s",
                    1e3 * margin,
                    command.forward
                )
            }
            WalkEventKind::ReplanFailed(reason) => write!(f, "no re-plan: {reason}"),
            WalkEventKind::LevelPlan(reason) => write!(
                f,
                "the legs cannot take up this ground ({reason}): the gait is planned for level \
                 ground, the body tilting with it"
            ),
        }
    }
}

/// Learns of failed legs as [`Recovery`] says.
pub(crate) struct Detector {
    recovery: Recovery,
    /// Steps each joint has been beyond the tracking error.
    beyond: [usize; NUM_JOINTS],
    /// Legs known to have failed.
    known: [bool; NUM_LEGS],
    /// The faults so far and their times, for the delay.
    happened: Vec<(f64, LegId)>,
}

impl Detector {
    pub(crate) fn new(recovery: Recovery) -> Detector {
        Detector {
            recovery,
            beyond: [0; NUM_JOINTS],
            known: [false; NUM_LEGS],
            happened: Vec::new(),
        }
    }

    /// A fault of `leg` happened at walk time `time`.
    pub(crate) fn fault(&mut self, time: f64, leg: LegId) {
        self.happened.push((time, leg));
    }

    /// Legs known to have failed.
    pub(crate) fn known(&self) -> [bool; NUM_LEGS] {
        self.known
    }

    /// After a step ending at walk time `time` (s) of `dt` s towards `targets` that reached
    /// `q`: the legs that have just become known, with how.
    pub(crate) fn update(
        &mut self,
        time: f64,
        dt: f64,
        targets: Option<&JointVector>,
        q: &JointVector,
        found: &mut Vec<(LegId, String)>,
    ) {
        found.clear();
        let r = self.recovery;
        match r.detection {
            Detection::Delay => {
                for &(at, leg) in &self.happened {
                    if !self.known[leg.index()] && time + 0.5 * dt >= at + r.delay {
                        self.known[leg.index()] = true;
                        found.push((leg, format!("told {} s after the fault", Quoted(r.delay))));
                    }
                }
            }
            Detection::Tracking => {
                let Some(targets) = targets else { return };
                let needed = (r.tracking_time / dt).round().max(1.0) as usize;
                for j in 0..NUM_JOINTS {
                    let error = (targets[j] - q[j]).abs();
                    self.beyond[j] = if error > r.tracking_error {
                        self.beyond[j] + 1
                    } else {
                        0
                    };
                    let leg = LegId::ALL[j / 3];
                    if self.beyond[j] >= needed && !self.known[leg.index()] {
                        self.known[leg.index()] = true;
                        found.push((
                            leg,
                            format!(
                                "its {} {error:.3} rad off its target for {} s",
                                hexapod_kin::LegJoint::ALL[j % 3],
                                Quoted(r.tracking_time)
                            ),
                        ));
                    }
                }
            }
        }
    }
}
