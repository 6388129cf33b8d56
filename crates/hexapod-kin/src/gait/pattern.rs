//! Gaits as data: a duty factor and a lift-off phase per leg.

use std::fmt;

use super::{GaitError, Interval};
use crate::{LegId, NUM_LEGS};

/// Two gait events (lift-offs, touch-downs) closer than this, in fractions of a cycle, count as
/// simultaneous when a pattern is checked (so that `1 - 2/3` and `1/3` are the same instant).
pub const PHASE_TOLERANCE: f64 = 1e-12;

/// Least number of legs in stance at every instant of a statically stable gait.
pub const MIN_LEGS_IN_STANCE: usize = 3;

/// Which of the built-in patterns a [`Gait`] is (serialized by its [`GaitKind::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GaitKind {
    /// Two tripods {1, 3, 5} and {2, 4, 6} alternate; duty factor 1/2 (the paper's gait).
    Tripod,
    /// Each side runs a wave from rear to front, the two sides half a cycle apart; duty factor
    /// 2/3, two legs in the air at a time.
    Ripple,
    /// One leg at a time, rear to front on the left, then rear to front on the right; duty factor
    /// 5/6.
    Wave,
    /// Three diagonal pairs (3, 5), (2, 6), (1, 4) swing in turn; duty factor 2/3.
    Tetrapod,
    /// A user-defined pattern ([`Gait::new`]).
    Custom,
}

impl GaitKind {
    /// The built-in patterns, the ones [`Gait::of_kind`] makes (not `Custom`).
    pub const ALL: [GaitKind; 4] = [
        GaitKind::Tripod,
        GaitKind::Ripple,
        GaitKind::Wave,
        GaitKind::Tetrapod,
    ];

    /// The pattern's name in configurations (TOML, CLI, Python): `tripod`, `ripple`, `wave`,
    /// `tetrapod` (or `custom`).
    pub fn name(self) -> &'static str {
        match self {
            GaitKind::Tripod => "tripod",
            GaitKind::Ripple => "ripple",
            GaitKind::Wave => "wave",
            GaitKind::Tetrapod => "tetrapod",
            GaitKind::Custom => "custom",
        }
    }

    /// The built-in pattern of this [`GaitKind::name`].
    pub fn from_name(name: &str) -> Option<GaitKind> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl fmt::Display for GaitKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Whether a foot is on the ground (stance, support) or in the air (swing, transfer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LegPhase {
    /// On the ground, carrying the body (the paper's support phase).
    Stance,
    /// In the air, moving to its next foothold (the paper's transfer phase).
    Swing,
}

/// A periodic gait: the duty factor `beta` (the fraction of the cycle each leg spends in
/// stance) and, per leg, the cycle phase at which it lifts off.
///
/// Time within a cycle is the cycle phase `phi` in `[0, 1)` (`phi = t / T` for a cycle of
/// step time `T`). Leg `i` is in swing while its local phase `frac(phi - offset_i)` is below
/// `1 - beta`, and in stance for the rest of the cycle: it lifts off at `phi = offset_i` and
/// touches down at `offset_i + 1 - beta`. A validated `Gait` keeps at least
/// [`MIN_LEGS_IN_STANCE`] legs in stance at every instant.
///
/// It serializes as `{kind, duty_factor, phase_offsets}`; it deserializes from a built-in
/// `kind` alone, or from `duty_factor` and `phase_offsets` (a custom gait, checked as by
/// [`Gait::new`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "GaitSpec")]
pub struct Gait {
    kind: GaitKind,
    duty_factor: f64,
    phase_offsets: [f64; NUM_LEGS],
}

/// The serialized form of a [`Gait`]: a built-in kind, or a custom pattern's numbers.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct GaitSpec {
    kind: Option<GaitKind>,
    duty_factor: Option<f64>,
    phase_offsets: Option<[f64; NUM_LEGS]>,
}

impl TryFrom<GaitSpec> for Gait {
    type Error = String;

    fn try_from(spec: GaitSpec) -> Result<Gait, String> {
        match spec {
            GaitSpec {
                kind: None | Some(GaitKind::Custom),
                duty_factor: Some(duty_factor),
                phase_offsets: Some(phase_offsets),
            } => Gait::new(duty_factor, phase_offsets).map_err(|e| e.to_string()),
            GaitSpec {
                kind: Some(kind), ..
            } if kind != GaitKind::Custom => {
                let gait = Gait::of_kind(kind).expect("a built-in kind");
                let agrees = spec.duty_factor.is_none_or(|d| d == gait.duty_factor)
                    && spec.phase_offsets.is_none_or(|o| o == gait.phase_offsets);
                if agrees {
                    Ok(gait)
                } else {
                    Err(format!(
                        "the {kind} gait has its own duty_factor and phase_offsets: give the \
                         kind alone, or the numbers of a custom gait"
                    ))
                }
            }
            _ => Err(format!(
                "a gait is a kind (one of: {}) or a custom duty_factor with phase_offsets",
                GaitKind::ALL.map(GaitKind::name).join(", ")
            )),
        }
    }
}

impl Gait {
    /// The paper's tripod: duty factor 1/2, legs {1, 3, 5} swing during the first half of the
    /// cycle (phase offset 0) and legs {2, 4, 6} during the second (offset 1/2).
    pub fn tripod() -> Gait {
        Self::builtin(GaitKind::Tripod, 0.5, [0.0, 0.5, 0.0, 0.5, 0.0, 0.5])
    }

    /// Ripple gait: duty factor 2/3; on each side the legs swing rear to front a third of a
    /// cycle apart (left: 3 at 0, 2 at 1/3, 1 at 2/3), the right side half a cycle behind the
    /// left (4 at 1/2, 5 at 5/6, 6 at 1/6). Two legs, one on each side, swing at any instant.
    pub fn ripple() -> Gait {
        Self::builtin(
            GaitKind::Ripple,
            2.0 / 3.0,
            [2.0 / 3.0, 1.0 / 3.0, 0.0, 0.5, 5.0 / 6.0, 1.0 / 6.0],
        )
    }

    /// Wave gait: duty factor 5/6, one leg at a time, in the order 3, 2, 1 (left, rear to
    /// front) then 4, 5, 6 (right, rear to front), a sixth of a cycle apart.
    pub fn wave() -> Gait {
        Self::builtin(
            GaitKind::Wave,
            5.0 / 6.0,
            [2.0 / 6.0, 1.0 / 6.0, 0.0, 3.0 / 6.0, 4.0 / 6.0, 5.0 / 6.0],
        )
    }

    /// Tetrapod gait: duty factor 2/3; the diagonal pairs (3, 5), (2, 6) and (1, 4) swing in
    /// turn (phase offsets 0, 1/3, 2/3), so four legs are always on the ground.
    pub fn tetrapod() -> Gait {
        Self::builtin(
            GaitKind::Tetrapod,
            2.0 / 3.0,
            [2.0 / 3.0, 1.0 / 3.0, 0.0, 2.0 / 3.0, 0.0, 1.0 / 3.0],
        )
    }

    /// The built-in gait of `kind`; `None` for [`GaitKind::Custom`].
    pub fn of_kind(kind: GaitKind) -> Option<Gait> {
        match kind {
            GaitKind::Tripod => Some(Gait::tripod()),
            GaitKind::Ripple => Some(Gait::ripple()),
            GaitKind::Wave => Some(Gait::wave()),
            GaitKind::Tetrapod => Some(Gait::tetrapod()),
            GaitKind::Custom => None,
        }
    }

    fn builtin(kind: GaitKind, duty_factor: f64, phase_offsets: [f64; NUM_LEGS]) -> Gait {
        Gait {
            kind,
            duty_factor,
            phase_offsets,
        }
    }

    /// A user-defined gait: `duty_factor` in `(0, 1)` and the lift-off phase of each leg
    /// (`phase_offsets[i]` for [`LegId::ALL`]`[i]`, fractions of a cycle in `[0, 1)`).
    ///
    /// Errors: [`GaitError::OutOfRange`] naming `duty_factor` or `phase_offsets[i]` (NaN
    /// included), and [`GaitError::TooFewInStance`] when fewer than [`MIN_LEGS_IN_STANCE`] legs
    /// would be on the ground at some instant (every duty factor below 1/2 does that).
    pub fn new(duty_factor: f64, phase_offsets: [f64; NUM_LEGS]) -> Result<Gait, GaitError> {
        Interval::open(0.0, 1.0).check("duty_factor", duty_factor)?;
        for (i, &offset) in phase_offsets.iter().enumerate() {
            Interval::closed_open(0.0, 1.0).check(&format!("phase_offsets[{i}]"), offset)?;
        }
        let gait = Self::builtin(GaitKind::Custom, duty_factor, phase_offsets);
        let (in_stance, phase) = gait.min_legs_in_stance();
        if in_stance < MIN_LEGS_IN_STANCE {
            return Err(GaitError::TooFewInStance {
                duty_factor,
                phase_offsets,
                in_stance,
                phase,
                required: MIN_LEGS_IN_STANCE,
            });
        }
        Ok(gait)
    }

    /// Which pattern this is.
    pub fn kind(&self) -> GaitKind {
        self.kind
    }

    /// Duty factor `beta`: the fraction of a cycle each leg spends in stance (in `(0, 1)`).
    pub fn duty_factor(&self) -> f64 {
        self.duty_factor
    }

    /// Fraction of a cycle each leg spends in swing, `1 - beta`.
    pub fn swing_fraction(&self) -> f64 {
        1.0 - self.duty_factor
    }

    /// The lift-off phase of each leg (fractions of a cycle in `[0, 1)`), order of
    /// [`LegId::ALL`].
    pub fn phase_offsets(&self) -> [f64; NUM_LEGS] {
        self.phase_offsets
    }

    /// Lift-off phase of one leg (fraction of a cycle in `[0, 1)`).
    pub fn phase_offset(&self, leg: LegId) -> f64 {
        self.phase_offsets[leg.index()]
    }

    /// Phase of `leg` at cycle phase `cycle_phase` (any real; taken modulo 1), and the fraction
    /// of that phase already done (in `[0, 1]`). Swing is the half-open interval from lift-off
    /// to touch-down: at its lift-off instant a leg is in swing, at its touch-down instant in
    /// stance.
    pub fn leg_phase(&self, leg: LegId, cycle_phase: f64) -> (LegPhase, f64) {
        let (phase, local) = self.local_phase(leg, cycle_phase);
        match phase {
            LegPhase::Swing => (phase, local / self.swing_fraction()),
            LegPhase::Stance => (
                phase,
                ((local - self.swing_fraction()) / self.duty_factor).clamp(0.0, 1.0),
            ),
        }
    }

    /// Phase of `leg` and its local phase `frac(cycle_phase - offset)` in `[0, 1)`. An instant
    /// within [`PHASE_TOLERANCE`] before a lift-off or touch-down counts as that event (so
    /// that rounding cannot put a leg on the wrong side of it): the local phase snaps to 0 or
    /// to `1 - beta`.
    pub(crate) fn local_phase(&self, leg: LegId, cycle_phase: f64) -> (LegPhase, f64) {
        let mut local = (cycle_phase - self.phase_offsets[leg.index()]).rem_euclid(1.0);
        let swing = self.swing_fraction();
        if local > 1.0 - PHASE_TOLERANCE {
            local = 0.0;
        } else if local < swing && local > swing - PHASE_TOLERANCE {
            local = swing;
        }
        if local < swing {
            (LegPhase::Swing, local)
        } else {
            (LegPhase::Stance, local)
        }
    }

    /// Number of legs in stance at `cycle_phase`.
    pub fn legs_in_stance(&self, cycle_phase: f64) -> usize {
        LegId::ALL
            .iter()
            .filter(|&&leg| self.leg_phase(leg, cycle_phase).0 == LegPhase::Stance)
            .count()
    }

    /// The fewest legs in stance over the cycle, and a cycle phase where that happens. Events
    /// closer than [`PHASE_TOLERANCE`] count as simultaneous, so the count is taken in the
    /// middle of each interval between distinct events.
    pub fn min_legs_in_stance(&self) -> (usize, f64) {
        let mut events = [0.0; 2 * NUM_LEGS];
        for (i, &offset) in self.phase_offsets.iter().enumerate() {
            events[2 * i] = offset;
            events[2 * i + 1] = (offset + self.swing_fraction()).rem_euclid(1.0);
        }
        events.sort_by(f64::total_cmp);
        let mut best = (NUM_LEGS + 1, 0.0);
        for (k, &start) in events.iter().enumerate() {
            // The next distinct event after `start`, going round the cycle.
            let next = events[k + 1..]
                .iter()
                .copied()
                .find(|&e| e - start > PHASE_TOLERANCE)
                .unwrap_or(events[0] + 1.0);
            if next - start <= PHASE_TOLERANCE {
                continue;
            }
            let middle = (0.5 * (start + next)).rem_euclid(1.0);
            let count = self.legs_in_stance(middle);
            if count < best.0 {
                best = (count, middle);
            }
        }
        if best.0 > NUM_LEGS {
            // Every event coincides: the stance count is constant on the rest of the cycle.
            let middle = (events[0] + 0.5).rem_euclid(1.0);
            best = (self.legs_in_stance(middle), middle);
        }
        best
    }
}
