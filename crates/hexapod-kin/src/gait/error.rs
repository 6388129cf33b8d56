//! The typed errors of the gait planner, [`GaitError`], and the [`Interval`] of allowed values
//! they quote.

use std::fmt;

use thiserror::Error;

use crate::{KinError, LegId, LegJoint, NUM_LEGS};

/// A range of allowed values, open or closed at each end, as quoted by
/// [`GaitError::OutOfRange`]. Displays in the usual notation: `(0, 1)`, `[0, 1)`, `(0, inf)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end (may be `-inf`).
    pub lower: f64,
    /// Upper end (may be `inf`).
    pub upper: f64,
    /// Whether `lower` itself is allowed.
    pub lower_closed: bool,
    /// Whether `upper` itself is allowed.
    pub upper_closed: bool,
}

impl Interval {
    /// The open interval `(lower, upper)`.
    pub const fn open(lower: f64, upper: f64) -> Self {
        Self {
            lower,
            upper,
            lower_closed: false,
            upper_closed: false,
        }
    }

    /// The closed interval `[lower, upper]`.
    pub const fn closed(lower: f64, upper: f64) -> Self {
        Self {
            lower,
            upper,
            lower_closed: true,
            upper_closed: true,
        }
    }

    /// The interval `[lower, upper)`.
    pub const fn closed_open(lower: f64, upper: f64) -> Self {
        Self {
            lower,
            upper,
            lower_closed: true,
            upper_closed: false,
        }
    }

    /// The interval `(lower, upper]`.
    pub const fn open_closed(lower: f64, upper: f64) -> Self {
        Self {
            lower,
            upper,
            lower_closed: false,
            upper_closed: true,
        }
    }

    /// The positive numbers, `(0, inf)`.
    pub const POSITIVE: Interval = Interval::open(0.0, f64::INFINITY);

    /// The non-negative numbers, `[0, inf)`.
    pub const NON_NEGATIVE: Interval = Interval::closed_open(0.0, f64::INFINITY);

    /// The finite numbers, `(-inf, inf)`.
    pub const FINITE: Interval = Interval::open(f64::NEG_INFINITY, f64::INFINITY);

    /// Whether `value` lies in the interval (never for NaN).
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.lower_closed {
            value >= self.lower
        } else {
            value > self.lower
        };
        let below = if self.upper_closed {
            value <= self.upper
        } else {
            value < self.upper
        };
        above && below
    }

    /// `Ok(value)` if it lies in the interval, else [`GaitError::OutOfRange`] naming
    /// `parameter`.
    pub(crate) fn check(&self, parameter: &str, value: f64) -> Result<f64, GaitError> {
        if self.contains(value) {
            Ok(value)
        } else {
            Err(GaitError::OutOfRange {
                parameter: parameter.to_owned(),
                value,
                allowed: *self,
            })
        }
    }
}

/// A number as an error message quotes it: the shortest digits that read back exactly, in
/// exponent form beyond 1e16 and below 1e-5 (`1e308`, not 309 digits), `inf` and `NaN` as such.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quoted(pub f64);

impl fmt::Display for Quoted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let size = v.abs();
        if v.is_finite() && v != 0.0 && !(1e-5..1e16).contains(&size) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let end = |v: f64| {
            if v == f64::INFINITY {
                "inf".to_owned()
            } else if v == f64::NEG_INFINITY {
                "-inf".to_owned()
            } else {
                Quoted(v).to_string()
            }
        };
        write!(
            f,
            "{}{}, {}{}",
            if self.lower_closed { '[' } else { '(' },
            end(self.lower),
            end(self.upper),
            if self.upper_closed { ']' } else { ')' },
        )
    }
}

/// Why a gait, a set of gait parameters, a walking command or a step of the walk was refused.
/// Every variant names the parameter, the value given and what is allowed. Parameters and
/// commands are checked when they are given ([`crate::GaitPlanner::new`],
/// [`crate::Gait::new`], [`crate::GaitPlanner::set_command`]), before anything runs.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GaitError {
    /// A number is outside its allowed range (or NaN).
    #[error("{parameter} = {} is outside its allowed range {allowed}", Quoted(*.value))]
    OutOfRange {
        /// The parameter, as named in the API (for example `"step_time"`,
        /// `"phase_offsets[3]"`, `"command.forward"`).
        parameter: String,
        /// The value given (in the parameter's SI unit).
        value: f64,
        /// The values allowed.
        allowed: Interval,
    },
    /// Fewer than two samples a step time were asked for.
    #[error(
        "samples = {value} is too few: the allowed range is [{min}, inf) (a table needs the first \
         and the last instant of the step time)"
    )]
    TooFewSamples {
        /// The number given.
        value: usize,
        /// The least number allowed (2).
        min: usize,
    },
    /// The gait pattern leaves fewer legs on the ground than static stability needs at some
    /// instant of the cycle.
    #[error(
        "the gait pattern (duty factor {duty_factor}, phase offsets {phase_offsets:?}) leaves \
         {in_stance} legs in stance at cycle phase {phase:.6}; a statically stable gait needs at \
         least {required} at every instant (allowed: duty factor and offsets that keep {required} \
         or more of the six legs in stance)"
    )]
    TooFewInStance {
        /// Duty factor of the pattern.
        duty_factor: f64,
        /// Lift-off phases of the six legs.
        phase_offsets: [f64; NUM_LEGS],
        /// Fewest legs in stance over the cycle.
        in_stance: usize,
        /// A cycle phase (in `[0, 1)`) where that happens.
        phase: f64,
        /// The number needed (3).
        required: usize,
    },
    /// Too few legs work for a statically stable walk ([`crate::GaitPlanner::for_working_legs`]).
    #[error(
        "{working} working legs cannot walk statically stable: a walk with one leg in the air at \
         a time needs at least {required} (allowed: {required} to 6 working legs)"
    )]
    TooFewLegs {
        /// Legs that work.
        working: usize,
        /// The least number needed ([`crate::MIN_WORKING_LEGS`]).
        required: usize,
    },
    /// The step length or step height takes a foot out of the leg's reachable workspace, past a
    /// joint limit, or onto a singular configuration somewhere in the walking envelope.
    #[error(
        "{parameter} = {value} m takes the foot of {leg} out of its workspace ({source}); with \
         these parameters the allowed range is (0, {max:.6}] m"
    )]
    OutOfWorkspace {
        /// `"step_length"` or `"step_height"`.
        parameter: &'static str,
        /// The value given (m).
        value: f64,
        /// The largest value that keeps every foot of the envelope reachable, the others
        /// parameters unchanged (m, found by bisection to 1e-9 m).
        max: f64,
        /// The first leg that fails.
        leg: LegId,
        /// What fails there.
        source: KinError,
    },
    /// A neutral foot position (the centre of a foot's stroke) is not usable.
    #[error("neutral foot position of {leg} is not usable: {source}")]
    NeutralFoot {
        /// The leg.
        leg: LegId,
        /// Why (unreachable, joint limit, singular, non-finite).
        source: KinError,
    },
    /// The neutral feet are not on one level ground plane below the hips.
    #[error(
        "neutral foot of {leg} is at z = {z} m in the body frame, but leg 1's is at {expected} m: \
         all neutral feet must lie on one level ground plane below the hips (one z below every \
         hip's, to 1e-9 m)"
    )]
    NeutralNotLevel {
        /// The leg.
        leg: LegId,
        /// Its neutral foot's z, body frame (m).
        z: f64,
        /// The z of leg 1's neutral foot (m).
        expected: f64,
    },
    /// A walking command would move a foot further during one stance than the step length.
    #[error(
        "command (forward {forward} m/s, sideways {sideways} m/s, yaw rate {yaw_rate} rad/s) \
         moves the foot of {leg} {stroke:.6} m during a stance of {stance_time} s; the allowed \
         stroke is [0, {max_stroke}] m (the step length), so forward speed alone may reach \
         {max_forward_speed:.6} m/s"
    )]
    CommandTooLarge {
        /// Forward speed asked for (m/s).
        forward: f64,
        /// Sideways speed asked for (m/s).
        sideways: f64,
        /// Yaw rate asked for (rad/s).
        yaw_rate: f64,
        /// The leg whose stroke is the largest.
        leg: LegId,
        /// Its stroke, the arc its foot travels relative to the body in one stance (m).
        stroke: f64,
        /// The step length (m).
        max_stroke: f64,
        /// Duration of one stance, duty factor times step time (s).
        stance_time: f64,
        /// The largest forward speed alone (m/s).
        max_forward_speed: f64,
    },
    /// The steady walk under a command turns a joint faster than its velocity limit (the
    /// URDF's `limit velocity`): the servo cannot follow the plan.
    #[error(
        "command (forward {} m/s, sideways {} m/s, yaw rate {} rad/s) with step time {} s \
         turns the {joint} joint of {leg} at {rate:.4} rad/s; its limit is {limit} rad/s \
         (allowed: a plan within every joint's velocity limit, here a step time of at least \
         about {min_step_time:.3} s, or a shorter or lower step)",
        Quoted(*.forward),
        Quoted(*.sideways),
        Quoted(*.yaw_rate),
        Quoted(*.step_time)
    )]
    TooFast {
        /// Forward speed asked for (m/s).
        forward: f64,
        /// Sideways speed asked for (m/s).
        sideways: f64,
        /// Yaw rate asked for (rad/s).
        yaw_rate: f64,
        /// The step time (s).
        step_time: f64,
        /// The leg with the fastest joint, relative to its limit.
        leg: LegId,
        /// That joint.
        joint: LegJoint,
        /// Its largest planned rate (rad/s, absolute).
        rate: f64,
        /// Its velocity limit (rad/s).
        limit: f64,
        /// The step time at which the same strokes and lift keep it within the limit (s): the
        /// rates scale with the inverse of the step time.
        min_step_time: f64,
    },
    /// The kinematics failed while the walk ran (a target left the workspace during a command
    /// change). Parameters that pass [`crate::GaitPlanner::new`] and commands within the step
    /// length do not cause it in steady walking.
    #[error("at t = {time} s: {source}")]
    Kinematics {
        /// Time of the failing instant (s).
        time: f64,
        /// The kinematic error.
        source: KinError,
    },
}
