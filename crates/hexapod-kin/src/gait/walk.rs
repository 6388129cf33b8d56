//! The state of a walk ([`GaitState`]) and how the planner moves it on: commands, lift-offs,
//! touch-downs, the body's motion, the start from standing and the stop back to it.

use nalgebra::{UnitQuaternion, Vector2, Vector3};

use super::motion::{Quintic, Se2, displacement};
use super::{GaitError, GaitPlanner, Interval, LegPhase, PHASE_TOLERANCE, WalkCommand};
use crate::{BodyPose, LegId, NUM_LEGS};

/// A swing is re-planned for a new command only before this fraction of it (its apex); later,
/// the foot lands where it was going and the next swing corrects the stroke.
const REPLAN_BEFORE: f64 = 0.5;

/// A foot within this distance (m) of its neutral point counts as on it, for the stop.
const NEUTRAL_TOLERANCE: f64 = 1e-9;

/// What one leg is doing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LegMotion {
    /// On the ground at this world point (x, y; the ground is `z = 0`). In `Paper` support
    /// it is the virtual foothold whose coxa angle the leg follows.
    Stance { foot: Vector2<f64> },
    /// In the air: horizontal path over the ground (world x, y; z unused), and lift-off time.
    Swing { path: Quintic, lift_off: f64 },
}

/// The state of a walk, advanced and evaluated by a [`GaitPlanner`] (the model): time, body
/// pose, the body's twist and its blend towards the command, the gait clock and what each leg
/// is doing. Fixed-size and `Copy`: stepping and evaluating it allocate nothing. Use it only
/// with the planner that made it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitState {
    pub(crate) time: f64,
    /// Planar body pose in the world at `time`.
    pub(crate) body: Se2,
    pub(crate) body_height: f64,
    /// Body-frame twist (forward, sideways, yaw rate) over time.
    pub(crate) twist: Quintic,
    pub(crate) command: WalkCommand,
    pub(crate) walking: bool,
    pub(crate) clock_start: f64,
    /// Cycle phase at `clock_start` while walking; the phase where the clock stopped otherwise.
    pub(crate) clock_phase: f64,
    pub(crate) period: f64,
    pub(crate) swing_time: f64,
    pub(crate) legs: [LegMotion; NUM_LEGS],
    /// Time of each leg's next lift-off (while walking).
    pub(crate) next_lift_off: [f64; NUM_LEGS],
}

impl GaitState {
    /// Time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether the gait clock runs (false when standing: every foot on its neutral point and
    /// the body still).
    pub fn is_walking(&self) -> bool {
        self.walking
    }

    /// The command last given (the twist blends towards it).
    pub fn command(&self) -> WalkCommand {
        self.command
    }

    /// The body's twist now: forward and sideways speed (m/s, body frame) and yaw rate
    /// (rad/s).
    pub fn twist(&self) -> WalkCommand {
        WalkCommand::from_twist(&self.twist.eval(self.time).0)
    }

    /// Pose of the body in the world: level, at the planner's body height above the ground.
    pub fn body_pose(&self) -> BodyPose {
        BodyPose {
            position: Vector3::new(self.body.x, self.body.y, self.body_height),
            rotation: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.body.yaw),
        }
    }

    /// Cycle phase in `[0, 1)` (frozen while standing).
    pub fn cycle_phase(&self) -> f64 {
        if self.walking {
            (self.clock_phase + (self.time - self.clock_start) / self.period).rem_euclid(1.0)
        } else {
            self.clock_phase
        }
    }

    /// Whether `leg` is in stance or swing, and the fraction of its swing done (0 in stance).
    pub fn leg_phase(&self, leg: LegId) -> (LegPhase, f64) {
        match self.legs[leg.index()] {
            LegMotion::Stance { .. } => (LegPhase::Stance, 0.0),
            LegMotion::Swing { lift_off, .. } => (
                LegPhase::Swing,
                ((self.time - lift_off) / self.swing_time).clamp(0.0, 1.0),
            ),
        }
    }

    /// The body-frame point of the world point `p` (x, y).
    fn body_point(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let (s, c) = (self.body.sin, self.body.cos);
        let d = p - Vector2::new(self.body.x, self.body.y);
        Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }
}

impl GaitPlanner {
    /// The robot standing at the world origin (body frame on the world's, at the body height),
    /// every foot on its neutral point, time 0, gait clock stopped at phase 0.
    pub fn standing(&self) -> GaitState {
        let body = Se2::IDENTITY;
        GaitState {
            time: 0.0,
            body,
            body_height: self.body_height,
            twist: Quintic::constant(0.0, Vector3::zeros()),
            command: WalkCommand::STOP,
            walking: false,
            clock_start: 0.0,
            clock_phase: 0.0,
            period: self.params.step_time,
            swing_time: self.swing_time,
            legs: std::array::from_fn(|i| LegMotion::Stance {
                foot: body.apply(&self.neutral[i].xy()),
            }),
            next_lift_off: [f64::INFINITY; NUM_LEGS],
        }
    }

    /// The state at `time` (s) of the steady walk under the constant `command`: walking since
    /// forever, cycle phase `time / step_time` (legs lift off at their phase offsets from
    /// `t = 0`), the body on the world origin at `t = 0`. Every stance is centred on the neutral
    /// point. Closed form, for any `time`. [`WalkCommand::STOP`] gives the robot standing.
    /// Errors as for [`GaitPlanner::check_command`], and [`GaitError::OutOfRange`] for a
    /// non-finite `time`.
    pub fn steady_state(&self, command: WalkCommand, time: f64) -> Result<GaitState, GaitError> {
        self.check_command(&command)?;
        Interval::FINITE.check("time", time)?;
        let period = self.params.step_time;
        let phase = (time / period).rem_euclid(1.0);
        let mut state = self.standing();
        state.time = time;
        state.clock_phase = phase;
        if command.is_stop() {
            return Ok(state);
        }
        let xi = command.twist();
        let pose = |t: f64| Se2::exp(&xi, t);
        let swing = self.params.gait.swing_fraction();
        let half_stance = 0.5 * self.stance_time;
        for leg in LegId::ALL {
            let i = leg.index();
            let n = self.neutral[i].xy();
            let (leg_phase, local) = self.params.gait.local_phase(leg, phase);
            if leg_phase == LegPhase::Swing {
                let lift_off = time - local * period;
                let from = pose(lift_off - half_stance).apply(&n);
                let to = pose(lift_off + self.swing_time + half_stance).apply(&n);
                state.legs[i] = LegMotion::Swing {
                    path: Quintic::to_rest(
                        lift_off,
                        self.swing_time,
                        self.ground_point(&from),
                        Vector3::zeros(),
                        Vector3::zeros(),
                        self.ground_point(&to),
                    ),
                    lift_off,
                };
                state.next_lift_off[i] = lift_off + period;
            } else {
                let touch_down = time - (local - swing) * period;
                state.legs[i] = LegMotion::Stance {
                    foot: pose(touch_down + half_stance).apply(&n),
                };
                state.next_lift_off[i] = touch_down + self.stance_time;
            }
        }
        state.body = pose(time);
        state.twist = Quintic::constant(time, xi);
        state.command = command;
        state.walking = true;
        state.clock_start = 0.0;
        state.clock_phase = 0.0;
        Ok(state)
    }

    /// Gives the walk a new command, checked first ([`GaitPlanner::check_command`]; on error
    /// the state is unchanged). The body's twist blends into it over
    /// [`GaitParams::ramp_time`](crate::GaitParams::ramp_time) by a quintic that starts from the
    /// current twist, its rate and its second derivative, so the body's velocity and
    /// acceleration and the feet's stay continuous. Swinging legs before their apex re-plan
    /// their footholds (from their current position, velocity and acceleration); later ones
    /// land where they were going. From standing, a non-zero command starts the gait clock
    /// where it stopped: each leg lifts off at its next phase offset. [`WalkCommand::STOP`]
    /// brings the body to rest, then each foot steps back to its neutral point at its next
    /// lift-off, and once all are there the clock stops (the robot stands again). The start is
    /// the paper's "mapping" to the gait's initial conditions, done by walking: the first
    /// swings carry each foot from its standing position to its first foothold.
    ///
    /// The envelope [`GaitPlanner::new`] checks holds every foot of a steady walk. While a
    /// command blends in, a stance foot can go further (a reversal of full speed within one
    /// stance carries it up to 1.5 step lengths from its neutral point, less the longer the
    /// ramp); should that leave the workspace, [`GaitPlanner::evaluate`] reports it with
    /// [`GaitError::Kinematics`]. With the paper's parameters and ramp (one step time) full
    /// reversals of forward, sideways and yaw speed, given at any instant, carry a foot at most
    /// 27.6 mm from its neutral point (the steady envelope is 23.9 mm), well inside the
    /// workspace (tested).
    pub fn set_command(
        &self,
        state: &mut GaitState,
        command: WalkCommand,
    ) -> Result<(), GaitError> {
        self.check_command(&command)?;
        if command == state.command {
            return Ok(());
        }
        let now = state.time;
        let (x, dx, ddx) = state.twist.eval(now);
        state.twist = Quintic::to_rest(now, self.params.ramp_time, x, dx, ddx, command.twist());
        state.command = command;
        if !state.walking {
            if command.is_stop() {
                return Ok(());
            }
            state.walking = true;
            state.clock_start = now;
            let phase = state.clock_phase;
            for leg in LegId::ALL {
                let wait = (self.params.gait.phase_offset(leg) - phase).rem_euclid(1.0);
                state.next_lift_off[leg.index()] = now + wait * state.period;
            }
        }
        for i in 0..NUM_LEGS {
            if let LegMotion::Swing { path, lift_off } = state.legs[i]
                && (now - lift_off) < REPLAN_BEFORE * self.swing_time
            {
                let touch_down = lift_off + self.swing_time;
                let (p, v, a) = path.eval(now);
                let target = self.foothold(state, i, touch_down);
                state.legs[i] = LegMotion::Swing {
                    path: Quintic::to_rest(
                        now,
                        touch_down - now,
                        p,
                        v,
                        a,
                        self.ground_point(&target),
                    ),
                    lift_off,
                };
            }
        }
        self.run_events(state, now);
        Ok(())
    }

    /// Moves the walk on by `dt` s (`dt >= 0`, else [`GaitError::OutOfRange`]): the body along
    /// its twist, legs lifting off and touching down at their instants in between, in order.
    /// Allocates nothing.
    pub fn advance(&self, state: &mut GaitState, dt: f64) -> Result<(), GaitError> {
        Interval::NON_NEGATIVE.check("dt", dt)?;
        let end = state.time + dt;
        self.run_events(state, end);
        self.move_body(state, end);
        self.settle(state);
        Ok(())
    }

    /// Handles every event up to `end`, in order, moving the body to each. Events within
    /// [`PHASE_TOLERANCE`] of a cycle after an instant happen at that instant, as in
    /// [`crate::Gait::leg_phase`], so that rounding of the time cannot put a leg on the wrong
    /// side of its lift-off or touch-down.
    fn run_events(&self, state: &mut GaitState, end: f64) {
        let tolerance = PHASE_TOLERANCE * state.period;
        while let Some(t) = self.next_event(state).filter(|&t| t <= end + tolerance) {
            self.move_body(state, t.min(end));
            let now = state.time;
            for i in 0..NUM_LEGS {
                if let LegMotion::Swing { path, lift_off } = state.legs[i]
                    && lift_off + self.swing_time <= now + tolerance
                {
                    state.legs[i] = LegMotion::Stance {
                        foot: path.end_value().xy(),
                    };
                }
            }
            if state.walking {
                for i in 0..NUM_LEGS {
                    if matches!(state.legs[i], LegMotion::Stance { .. })
                        && state.next_lift_off[i] <= now + tolerance
                    {
                        state.next_lift_off[i] += state.period;
                        self.lift_off(state, i);
                    }
                }
            }
            self.settle(state);
        }
    }

    /// Time of the next lift-off or touch-down, if any.
    fn next_event(&self, state: &GaitState) -> Option<f64> {
        let mut next = f64::INFINITY;
        for i in 0..NUM_LEGS {
            let t = match state.legs[i] {
                LegMotion::Swing { lift_off, .. } => lift_off + self.swing_time,
                LegMotion::Stance { .. } if state.walking => state.next_lift_off[i],
                LegMotion::Stance { .. } => f64::INFINITY,
            };
            next = next.min(t);
        }
        next.is_finite().then_some(next)
    }

    /// Moves the body along its twist to time `t`.
    fn move_body(&self, state: &mut GaitState, t: f64) {
        if t > state.time {
            state.body = state
                .body
                .compose(&displacement(&state.twist, state.time, t));
            state.time = t;
        }
    }

    /// World foothold (x, y) of leg `i` for a touch-down at `touch_down`: the point that the
    /// body, moving on as its twist is planned, will see on the leg's neutral point at
    /// mid-stance.
    fn foothold(&self, state: &GaitState, i: usize, touch_down: f64) -> Vector2<f64> {
        let mid_stance = touch_down + 0.5 * self.stance_time;
        state
            .body
            .compose(&displacement(&state.twist, state.time, mid_stance))
            .apply(&self.neutral[i].xy())
    }

    /// Whether the body is at rest from now on.
    fn at_rest(&self, state: &GaitState) -> bool {
        state.command.is_stop() && state.twist.end() <= state.time
    }

    /// Whether the stance foot of leg `i` is on its neutral point.
    fn on_neutral(&self, state: &GaitState, i: usize) -> bool {
        match state.legs[i] {
            LegMotion::Stance { foot } => {
                (state.body_point(&foot) - self.neutral[i].xy()).norm() < NEUTRAL_TOLERANCE
            }
            LegMotion::Swing { .. } => false,
        }
    }

    /// Lifts leg `i` off now, towards its foothold; a leg already on its neutral point while
    /// the body is at rest stays down.
    fn lift_off(&self, state: &mut GaitState, i: usize) {
        let LegMotion::Stance { foot } = state.legs[i] else {
            return;
        };
        if self.at_rest(state) && self.on_neutral(state, i) {
            return;
        }
        let now = state.time;
        let target = self.foothold(state, i, now + self.swing_time);
        state.legs[i] = LegMotion::Swing {
            path: Quintic::to_rest(
                now,
                self.swing_time,
                self.ground_point(&foot),
                Vector3::zeros(),
                Vector3::zeros(),
                self.ground_point(&target),
            ),
            lift_off: now,
        };
    }

    /// Stops the gait clock once the body is at rest with every foot on its neutral point.
    fn settle(&self, state: &mut GaitState) {
        if state.walking && self.at_rest(state) && (0..NUM_LEGS).all(|i| self.on_neutral(state, i))
        {
            state.clock_phase = state.cycle_phase();
            state.walking = false;
            state.next_lift_off = [f64::INFINITY; NUM_LEGS];
        }
    }
}

impl GaitPlanner {
    /// A ground point (x, y) as a 3-vector at the ground's height there (0 on level ground).
    pub(crate) fn ground_point(&self, p: &Vector2<f64>) -> Vector3<f64> {
        let z = self.ground.as_ref().map_or(0.0, |g| g.height(p.x, p.y));
        Vector3::new(p.x, p.y, z)
    }
}
