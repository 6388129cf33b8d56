//! The gait planner (the model): parameters, walking commands, validation of both, and the
//! walking envelope each foot must be able to reach.

use std::sync::Arc;

use nalgebra::{Vector2, Vector3};

use super::motion::smoothstep5;
use super::{Gait, GaitError, GaitSample, Interval};
use crate::jacobian::SINGULARITY_TOLERANCE;
use crate::{Frame, KinError, LegId, LegJoint, NUM_LEGS, Robot, joint_index};

/// How a stance foot moves relative to the body (serialized by its [`SupportMode::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportMode {
    /// As in the paper (its Fig. 12): in stance only the coxa turns, femur and tibia are held at
    /// their neutral angles, so the foot follows an arc about the coxa axis at the neutral
    /// radius and slides on the ground by the arc's offset from the body's path. The coxa angle
    /// is that of the `Straight` target, so the arc spans the same stroke; in swing the foot
    /// lifts along the same quintics as in `Straight`, on the same cylinder about the coxa axis.
    Paper,
    /// The stance foot stays fixed in the world while the body moves, solved through the
    /// inverse kinematics (walking without slip).
    Straight,
}

impl SupportMode {
    /// Every mode.
    pub const ALL: [SupportMode; 2] = [SupportMode::Paper, SupportMode::Straight];

    /// The mode's name in configurations (TOML, CLI, Python): `paper` or `straight`.
    pub fn name(self) -> &'static str {
        match self {
            SupportMode::Paper => "paper",
            SupportMode::Straight => "straight",
        }
    }

    /// The mode of this [`SupportMode::name`].
    pub fn from_name(name: &str) -> Option<SupportMode> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The parameters of a walk, as the paper's Fig. 6 has them (step length, step height, step
/// time, samples) plus the gait, the support mode and how fast commands change. Checked by
/// [`GaitPlanner::new`]. Serialized with its field names; a missing field is the paper's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitParams {
    /// The gait pattern.
    pub gait: Gait,
    /// Step length (m): the largest stroke of a foot, the distance it travels relative to the
    /// body during one stance (and back during one swing). Walking straight ahead at the largest
    /// speed, the body advances one step length per stance, `step_length / duty_factor` per
    /// cycle. Allowed: `(0, max]`, `max` set by the legs' workspace ([`GaitError::OutOfWorkspace`]).
    pub step_length: f64,
    /// Step height (m): the apex of the swing foot above the ground. Allowed: `(0, max]`.
    pub step_height: f64,
    /// Step time (s): the duration of one gait cycle, in which every leg swings once (the
    /// paper's 2 s). Allowed: `(0, 3600]` ([`MAX_STEP_TIME`]), and short enough steps must
    /// still keep the joints within their velocity limits ([`GaitPlanner::check_joint_rates`]).
    pub step_time: f64,
    /// Samples per step time of the tables ([`GaitPlanner::cycle_table`]): `samples` instants
    /// from 0 to `step_time`, both included (the paper's 41: every 50 ms). Allowed: `[2, inf)`.
    pub samples: usize,
    /// Support mode of the stance legs.
    pub support: SupportMode,
    /// Duration (s) over which a new command is blended in (a quintic from the current twist,
    /// its rate and its second derivative, to the new one at rest): starts, stops and changes
    /// of speed take this long. Allowed: `(0, inf)`.
    pub ramp_time: f64,
    /// The neutral foot positions (body frame, m; order of [`LegId::ALL`]): the centre of each
    /// foot's stroke, on level ground below the hips. `None`: the feet of
    /// [`Robot::standing_pose`] (134 mm out, 140 mm below each hip for the PhantomX).
    pub neutral_feet: Option<[Vector3<f64>; NUM_LEGS]>,
}

impl GaitParams {
    /// The paper's walk: tripod, step length 40 mm, step height 30 mm, step time 2 s, 41
    /// samples, `Paper` support, commands blended over one step time, standing neutral feet.
    pub fn paper() -> Self {
        Self {
            gait: Gait::tripod(),
            step_length: 0.040,
            step_height: 0.030,
            step_time: 2.0,
            samples: 41,
            support: SupportMode::Paper,
            ramp_time: 2.0,
            neutral_feet: None,
        }
    }
}

/// The PhantomX's leg reach (m), `Lc + Lf + Lt`, which [`GaitParams::for_robot`] scales from.
const PHANTOMX_REACH: f64 = 0.052 + 0.082 + 0.140;

impl GaitParams {
    /// The paper's walk fitted to `robot`'s size: step length and height scaled by the ratio
    /// `s` of its shortest leg's reach (`|Lc| + Lf + Lt`) to the PhantomX's (0.274 m), step
    /// and ramp times by `sqrt(s)` (Froude scaling: the walk dynamically similar, the same
    /// fraction of gravity), and the stance feet fixed on the ground
    /// ([`SupportMode::Straight`]): the paper's coxa-only stance slides each foot along its
    /// coxa's arc, which a leg mounted along the walk (a hexagon's front leg) cannot follow.
    /// For the PhantomX, exactly [`GaitParams::paper`].
    pub fn for_robot(robot: &Robot) -> GaitParams {
        let reach = robot
            .legs()
            .iter()
            .map(|leg| leg.lengths.coxa.abs() + leg.lengths.femur + leg.lengths.tibia)
            .fold(f64::INFINITY, f64::min);
        let scale = reach / PHANTOMX_REACH;
        let paper = GaitParams::paper();
        if scale == 1.0 {
            return paper;
        }
        GaitParams {
            step_length: paper.step_length * scale,
            step_height: paper.step_height * scale,
            step_time: paper.step_time * scale.sqrt(),
            ramp_time: paper.ramp_time * scale.sqrt(),
            support: SupportMode::Straight,
            ..paper
        }
    }
}

impl Default for GaitParams {
    /// [`GaitParams::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

/// A walking command: the body's velocity in its own frame (planar; the body stays level at
/// its standing height). Turning about a point is a yaw rate with the matching velocity
/// ([`WalkCommand::turning_about`]). Serialized with its field names; a missing one is zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkCommand {
    /// Forward speed, along body x (m/s).
    pub forward: f64,
    /// Sideways speed, along body y (left positive, m/s).
    pub sideways: f64,
    /// Yaw rate, about body z (counter-clockwise seen from above positive, rad/s).
    pub yaw_rate: f64,
}

impl WalkCommand {
    /// Standing still.
    pub const STOP: WalkCommand = WalkCommand {
        forward: 0.0,
        sideways: 0.0,
        yaw_rate: 0.0,
    };

    /// A command of forward and sideways speed (m/s, body frame) and yaw rate (rad/s).
    pub const fn new(forward: f64, sideways: f64, yaw_rate: f64) -> Self {
        Self {
            forward,
            sideways,
            yaw_rate,
        }
    }

    /// Straight ahead at `speed` (m/s; negative walks backwards).
    pub const fn forward(speed: f64) -> Self {
        Self::new(speed, 0.0, 0.0)
    }

    /// Turning about the point `center` (body frame, m; it stays fixed in the world) at
    /// `yaw_rate` (rad/s): the body's velocity is `-yaw_rate z x center`. `center = 0` turns
    /// on the spot.
    pub fn turning_about(center: Vector2<f64>, yaw_rate: f64) -> Self {
        Self::new(yaw_rate * center.y, -yaw_rate * center.x, yaw_rate)
    }

    /// Whether this is [`WalkCommand::STOP`].
    pub fn is_stop(&self) -> bool {
        *self == Self::STOP
    }

    /// (forward, sideways, yaw rate).
    pub(crate) fn twist(&self) -> Vector3<f64> {
        Vector3::new(self.forward, self.sideways, self.yaw_rate)
    }

    pub(crate) fn from_twist(twist: &Vector3<f64>) -> Self {
        Self::new(twist.x, twist.y, twist.z)
    }
}

/// Horizontal placement of one hip: its origin in the body frame and its mounting yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hip {
    pub(crate) position: Vector3<f64>,
    pub(crate) cos: f64,
    pub(crate) sin: f64,
}

impl Hip {
    /// A body-frame vector in the hip frame.
    #[inline]
    pub(crate) fn vector_to_hip(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.cos * v.x + self.sin * v.y,
            -self.sin * v.x + self.cos * v.y,
            v.z,
        )
    }

    /// A hip-frame vector in the body frame.
    #[inline]
    pub(crate) fn vector_to_body(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.cos * v.x - self.sin * v.y,
            self.sin * v.x + self.cos * v.y,
            v.z,
        )
    }
}

/// The gait planner: a robot, validated [`GaitParams`] and what follows from them (neutral
/// feet, body height, the walking envelope). Built once and read-only; the walk's state lives
/// in a [`crate::GaitState`] that the planner's methods advance and evaluate without
/// allocating.
///
/// * [`Gait`]: a duty factor and a lift-off phase per leg ([`Gait::tripod`],
///   [`Gait::ripple`], [`Gait::wave`], [`Gait::tetrapod`], or [`Gait::new`]), checked to keep
///   at least three legs in stance at every instant.
/// * [`GaitParams`]: step length, step height, step time and samples as in the paper
///   ([`GaitParams::paper`]: 40 mm, 30 mm, 2 s, 41), the gait, the [`SupportMode`] and the
///   time over which commands blend in. [`GaitPlanner::new`] checks them against the robot's
///   workspace and builds the planner (the model).
/// * [`GaitState`](crate::GaitState): the walk (the data): [`GaitPlanner::standing`], or
///   [`GaitPlanner::steady_state`] for the steady walk under a constant [`WalkCommand`] at
///   any time in closed form; [`GaitPlanner::set_command`] and [`GaitPlanner::advance`] move
///   it on (start from standing, changes of speed, direction and yaw rate, stop back to
///   standing, all without jumps in position, velocity or acceleration).
/// * [`GaitPlanner::evaluate`] fills a [`GaitSample`](crate::GaitSample) (joint angles,
///   rates and accelerations; feet in the body and world frames; stance or swing per leg)
///   without allocating; [`GaitPlanner::stability_margin`] gives the static stability
///   margin; [`GaitPlanner::cycle_table`], [`GaitPlanner::steady_table`] and
///   [`GaitPlanner::simulate`] sample whole walks into a [`GaitTable`](crate::GaitTable)
///   (CSV export).
///
/// The swing of a foot is a fifth-degree polynomial over the ground in each horizontal
/// direction, from its lift-off point to its next foothold with zero velocity and acceleration
/// relative to the ground at both ends, and two fifth-degree polynomials vertically, up to the
/// step height at mid-swing and down, with zero velocity and acceleration at lift-off, apex and
/// touch-down. Seen from the moving body (the frame the joints act in) the foot therefore
/// leaves and meets the ground at the stance's velocity, so positions, velocities and
/// accelerations are continuous at every phase boundary. Each foothold is the point that the
/// body, moving as commanded, sees on the leg's neutral point at mid-stance, so every stance
/// is centred on it.
///
/// ```
/// use hexapod_kin::{GaitParams, GaitPlanner, GaitSample, LegId, LegPhase, Robot, WalkCommand};
///
/// let robot = Robot::phantomx();
/// let planner = GaitPlanner::new(&robot, GaitParams::paper())?; // 40 mm, 30 mm, 2 s, 41
/// let command = WalkCommand::forward(planner.max_forward_speed()); // 0.04 m/s
/// let mut sample = GaitSample::default();
/// planner.evaluate_steady(command, 0.5, &mut sample)?;
/// assert_eq!(sample.phases[LegId::LeftFront.index()], LegPhase::Swing); // legs 1, 3, 5 first
/// assert_eq!(sample.phases[LegId::LeftMiddle.index()], LegPhase::Stance);
/// let table = planner.cycle_table(command)?; // Fig. 12: 41 samples over 2 s
/// assert_eq!(table.len(), 41);
/// assert!(table.min_margin() > 0.0);
/// # Ok::<(), hexapod_kin::GaitError>(())
/// ```
///
/// Frames: the body frame of the crate (x forward, y left, z up, origin at hip height); the
/// world frame z up with the ground at `z = 0`, so the body stands at
/// [`GaitPlanner::body_height`] above it, level, and moves in the plane.
#[derive(Debug, Clone)]
pub struct GaitPlanner {
    pub(crate) robot: Robot,
    pub(crate) params: GaitParams,
    pub(crate) neutral: [Vector3<f64>; NUM_LEGS],
    pub(crate) neutral_hip: [Vector3<f64>; NUM_LEGS],
    pub(crate) hips: [Hip; NUM_LEGS],
    pub(crate) body_height: f64,
    pub(crate) envelope_radius: f64,
    pub(crate) swing_time: f64,
    pub(crate) stance_time: f64,
    /// The legs out of the walk ([`GaitPlanner::for_working_legs`]), and the point (hip
    /// frame) each of them is held at, lifted clear of the ground.
    pub(crate) retired: [bool; NUM_LEGS],
    pub(crate) retired_feet: [Vector3<f64>; NUM_LEGS],
    /// The body's sway over the cycle, if any ([`crate::GaitPlanner::for_working_legs`]).
    pub(crate) sway: Option<super::working_legs::Sway>,
    /// The ground walked on, if not level ([`GaitPlanner::with_ground`]).
    pub(crate) ground: Option<Arc<dyn GroundHeight>>,
}

/// The ground a walk is planned on ([`GaitPlanner::with_ground`]), in the planner's world
/// frame (z up): its height under any point, for the footholds and the swings, and the plane
/// the body keeps its height above.
pub trait GroundHeight: Send + Sync + std::fmt::Debug {
    /// Height (m, world z) of the ground under `(x, y)` (m, world).
    fn height(&self, x: f64, y: f64) -> f64;

    /// The plane the body rides at [`GaitPlanner::body_height`] above: its height (m) at the
    /// origin and its gradient (dz/dx, dz/dy). Default: level at 0 (uneven ground whose mean
    /// is level).
    fn plane(&self) -> (f64, Vector2<f64>) {
        (0.0, Vector2::zeros())
    }
}

/// Samples of the normalized swing for the envelope factor.
const ENVELOPE_SAMPLES: usize = 4000;
/// Angles round each ring of the envelope check.
const ENVELOPE_ANGLES: usize = 48;
/// Height levels of the envelope check between the ground and the step height.
const ENVELOPE_LEVELS: usize = 6;
/// Bisection steps for the largest allowed step length or height (to below 1e-9 m).
const BISECTION_STEPS: usize = 48;
/// The longest step time allowed (s): one hour. Longer ones plan a robot that does not move.
pub const MAX_STEP_TIME: f64 = 3600.0;
/// Instants per step time at which [`GaitPlanner::check_joint_rates`] evaluates the walk.
const RATE_SAMPLES: usize = 400;

impl GaitPlanner {
    /// Checks `params` for `robot` and builds the planner.
    ///
    /// Errors, in this order: [`GaitError::OutOfRange`] for `step_time` not in `(0, 3600]`,
    /// `step_length`, `step_height`, `ramp_time` not in `(0, inf)`; [`GaitError::TooFewSamples`] for
    /// `samples < 2`; [`GaitError::NeutralNotLevel`] or [`GaitError::NeutralFoot`] for
    /// neutral feet off one level plane below the hips, unreachable, past a joint limit or
    /// singular; [`GaitError::OutOfWorkspace`] when the walking envelope of a foot (every point
    /// the feet reach for any command within the step length, see
    /// [`GaitPlanner::envelope_radius`]) leaves the workspace, naming `step_length` if it fails
    /// on the ground and `step_height` if only above it, with the largest value that works.
    pub fn new(robot: &Robot, params: GaitParams) -> Result<GaitPlanner, GaitError> {
        Interval::open_closed(0.0, MAX_STEP_TIME).check("step_time", params.step_time)?;
        if params.samples < 2 {
            return Err(GaitError::TooFewSamples {
                value: params.samples,
                min: 2,
            });
        }
        Interval::POSITIVE.check("step_length", params.step_length)?;
        Interval::POSITIVE.check("step_height", params.step_height)?;
        Interval::POSITIVE.check("ramp_time", params.ramp_time)?;

        let hips = robot.legs().each_ref().map(|leg| Hip {
            position: leg.hip_position,
            cos: leg.hip_cos,
            sin: leg.hip_sin,
        });
        let neutral = params
            .neutral_feet
            .unwrap_or_else(|| robot.feet_positions(&robot.standing_pose(), Frame::Body));
        let z = neutral[0].z;
        for leg in LegId::ALL {
            let foot = &neutral[leg.index()];
            if let Some(value) = foot.iter().copied().find(|v| !v.is_finite()) {
                return Err(GaitError::NeutralFoot {
                    leg,
                    source: KinError::NonFinite {
                        what: format!("neutral foot of {leg}"),
                        value,
                    },
                });
            }
            let hip_z = hips[leg.index()].position.z;
            if (foot.z - z).abs() > 1e-9 || foot.z >= hip_z {
                return Err(GaitError::NeutralNotLevel {
                    leg,
                    z: foot.z,
                    expected: z,
                });
            }
            check_point(robot, leg, foot)
                .map_err(|source| GaitError::NeutralFoot { leg, source })?;
        }
        let neutral_hip: [Vector3<f64>; NUM_LEGS] =
            std::array::from_fn(|i| hips[i].vector_to_hip(&(neutral[i] - hips[i].position)));
        let beta = params.gait.duty_factor();
        let planner = GaitPlanner {
            robot: robot.clone(),
            params,
            neutral,
            neutral_hip,
            hips,
            body_height: -z,
            envelope_radius: params.step_length * envelope_factor(beta),
            swing_time: params.gait.swing_fraction() * params.step_time,
            stance_time: beta * params.step_time,
            retired: [false; NUM_LEGS],
            retired_feet: neutral_hip,
            sway: None,
            ground: None,
        };
        planner.check_envelope()?;
        Ok(planner)
    }

    /// This planner on `ground` instead of level ground: each foothold at the ground's height
    /// there, each swing from one to the next (the rest-to-rest quintic carries the height
    /// too) with the step height above it, and the body, level, at the body height above the
    /// ground's plane ([`GroundHeight::plane`]), so that the legs take up the slope (in `Paper`
    /// support a stance foot keeps its foothold's height while it slides along the coxa's arc,
    /// up to about 10 mm: 2 mm of height on a 0.2 rad slope). Check the
    /// walk with [`GaitPlanner::check_joint_rates`]: it evaluates a steady cycle, where a foot
    /// the slope puts out of reach is a [`GaitError::Kinematics`].
    pub fn with_ground(mut self, ground: Arc<dyn GroundHeight>) -> GaitPlanner {
        self.ground = Some(ground);
        self
    }

    /// The ground walked on, if not level.
    pub fn ground(&self) -> Option<&Arc<dyn GroundHeight>> {
        self.ground.as_ref()
    }

    /// The body's height (m, world z) over the point `(x, y)` of the ground's plane, and the
    /// plane's gradient.
    pub(crate) fn body_height_over(&self, x: f64, y: f64) -> (f64, Vector2<f64>) {
        match &self.ground {
            None => (self.body_height, Vector2::zeros()),
            Some(g) => {
                let (z0, gradient) = g.plane();
                (
                    self.body_height + z0 + gradient.dot(&Vector2::new(x, y)),
                    gradient,
                )
            }
        }
    }

    /// The robot model.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The parameters, as checked.
    pub fn params(&self) -> &GaitParams {
        &self.params
    }

    /// The gait pattern.
    pub fn gait(&self) -> &Gait {
        &self.params.gait
    }

    /// Neutral foot positions, body frame (m), order of [`LegId::ALL`].
    pub fn neutral_feet(&self) -> &[Vector3<f64>; NUM_LEGS] {
        &self.neutral
    }

    /// Height of the body origin above the ground (m): minus the neutral feet's body-frame z.
    pub fn body_height(&self) -> f64 {
        self.body_height
    }

    /// Duration of one swing, `(1 - beta) * step_time` (s).
    pub fn swing_time(&self) -> f64 {
        self.swing_time
    }

    /// Duration of one stance, `beta * step_time` (s).
    pub fn stance_time(&self) -> f64 {
        self.stance_time
    }

    /// Radius (m) of each foot's walking envelope: a vertical cylinder about its neutral
    /// point, from the ground to the step height, that holds every point a foot reaches in
    /// steady walking with any command within the step length. Half the step length for the
    /// stance, plus the swing's overshoot: the swing is a rest-to-rest quintic over the ground
    /// while the body moves on, so seen from the body the foot first drifts back past its
    /// lift-off point (about 0.1 step length for the tripod: 23.9 mm for the paper's 40 mm).
    /// [`GaitPlanner::new`] checks that the whole envelope is reachable.
    pub fn envelope_radius(&self) -> f64 {
        self.envelope_radius
    }

    /// Stroke of the foot of `leg` under `command` (m): the arc it travels relative to the
    /// body during one stance, `|v + w z x p_n| * beta * T` for body velocity `v`, yaw rate `w`
    /// and neutral point `p_n`.
    pub fn stroke(&self, command: &WalkCommand, leg: LegId) -> f64 {
        let p = &self.neutral[leg.index()];
        let w = command.yaw_rate;
        Vector2::new(command.forward - w * p.y, command.sideways + w * p.x).norm()
            * self.stance_time
    }

    /// Largest forward speed (m/s) alone: one step length per stance, `L / (beta T)` (0.04 m/s
    /// for the paper's walk).
    pub fn max_forward_speed(&self) -> f64 {
        self.params.step_length / self.stance_time
    }

    /// Largest yaw rate (rad/s) turning on the spot: the farthest neutral foot makes one step
    /// length per stance.
    pub fn max_yaw_rate(&self) -> f64 {
        let farthest = self
            .neutral
            .iter()
            .map(|p| p.xy().norm())
            .fold(0.0, f64::max);
        self.params.step_length / (self.stance_time * farthest)
    }

    /// Checks a command: finite components ([`GaitError::OutOfRange`] naming
    /// `command.forward`, `command.sideways` or `command.yaw_rate`) and every leg's
    /// [`GaitPlanner::stroke`] within the step length ([`GaitError::CommandTooLarge`]).
    pub fn check_command(&self, command: &WalkCommand) -> Result<(), GaitError> {
        Interval::FINITE.check("command.forward", command.forward)?;
        Interval::FINITE.check("command.sideways", command.sideways)?;
        Interval::FINITE.check("command.yaw_rate", command.yaw_rate)?;
        let (leg, stroke) = LegId::ALL
            .iter()
            .map(|&leg| (leg, self.stroke(command, leg)))
            .fold(
                (LegId::LeftFront, -1.0),
                |a, b| if b.1 > a.1 { b } else { a },
            );
        let max = self.params.step_length;
        if stroke > max * (1.0 + 1e-9) {
            return Err(GaitError::CommandTooLarge {
                forward: command.forward,
                sideways: command.sideways,
                yaw_rate: command.yaw_rate,
                leg,
                stroke,
                max_stroke: max,
                stance_time: self.stance_time,
                max_forward_speed: self.max_forward_speed(),
            });
        }
        Ok(())
    }

    /// Checks that the steady walk under `command` keeps every joint within its velocity limit
    /// (the URDF's `limit velocity`), sampled at 400 instants a step time: as
    /// [`GaitPlanner::check_command`], then [`GaitError::TooFast`] naming the fastest joint
    /// relative to its limit.
    pub fn check_joint_rates(&self, command: &WalkCommand) -> Result<(), GaitError> {
        self.check_command(command)?;
        let mut sample = GaitSample::default();
        // (rate / limit, leg, joint, rate, limit) of the fastest joint.
        let mut fastest = (0.0, LegId::LeftFront, LegJoint::Coxa, 0.0, 0.0);
        for k in 0..RATE_SAMPLES {
            let time = k as f64 * self.params.step_time / RATE_SAMPLES as f64;
            self.evaluate_steady(*command, time, &mut sample)?;
            for leg in LegId::ALL {
                for joint in LegJoint::ALL {
                    let rate = sample.dq[joint_index(leg, joint)].abs();
                    let limit = self.robot.legs()[leg.index()].joints[joint.index()]
                        .limits
                        .velocity;
                    if rate / limit > fastest.0 {
                        fastest = (rate / limit, leg, joint, rate, limit);
                    }
                }
            }
        }
        let (ratio, leg, joint, rate, limit) = fastest;
        if ratio <= 1.0 {
            return Ok(());
        }
        Err(GaitError::TooFast {
            forward: command.forward,
            sideways: command.sideways,
            yaw_rate: command.yaw_rate,
            step_time: self.params.step_time,
            leg,
            joint,
            rate,
            limit,
            min_step_time: self.params.step_time * ratio,
        })
    }

    /// Checks the walking envelope at the parameters' step length and height, and on failure
    /// finds the largest value of the parameter to blame.
    fn check_envelope(&self) -> Result<(), GaitError> {
        let (length, height) = (self.params.step_length, self.params.step_height);
        if let Some((leg, source)) = self.envelope_failure(length, 0.0) {
            let max = self.bisect(length, |l| self.envelope_failure(l, 0.0).is_none());
            return Err(GaitError::OutOfWorkspace {
                parameter: "step_length",
                value: length,
                max,
                leg,
                source,
            });
        }
        if let Some((leg, source)) = self.envelope_failure(length, height) {
            let max = self.bisect(height, |h| self.envelope_failure(length, h).is_none());
            return Err(GaitError::OutOfWorkspace {
                parameter: "step_height",
                value: height,
                max,
                leg,
                source,
            });
        }
        Ok(())
    }

    /// Largest `x` in `(0, value)` with `works(x)`, given `works(0)` and not `works(value)`.
    fn bisect(&self, value: f64, works: impl Fn(f64) -> bool) -> f64 {
        let (mut good, mut bad) = (0.0, value);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (good + bad);
            if works(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        good
    }

    /// The first leg and error where the walking envelope of step length `length` and height
    /// `height` fails, if any. `Straight`: the cylinder of [`GaitPlanner::envelope_radius`]
    /// about each neutral point (rings at three radii on the ground and at the top, the outer
    /// ring at every level). `Paper`: that cylinder (the coxa follows its targets) and the arc
    /// of the neutral radius about the coxa axis that it subtends, at every level.
    fn envelope_failure(&self, length: f64, height: f64) -> Option<(LegId, KinError)> {
        let radius = length * envelope_factor(self.params.gait.duty_factor());
        let levels = if height > 0.0 { ENVELOPE_LEVELS } else { 0 };
        for leg in LegId::ALL {
            let i = leg.index();
            let fail = |p: Vector3<f64>| check_point(&self.robot, leg, &p).err();
            let straight = || {
                let n = self.neutral[i];
                let ring = |rho: f64, z: f64| {
                    (0..ENVELOPE_ANGLES).find_map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / ENVELOPE_ANGLES as f64;
                        fail(n + Vector3::new(rho * a.cos(), rho * a.sin(), z))
                    })
                };
                [radius, radius * 2.0 / 3.0, radius / 3.0]
                    .iter()
                    .find_map(|&rho| ring(rho, 0.0).or_else(|| ring(rho, height)))
                    .or_else(|| {
                        (1..levels).find_map(|k| ring(radius, height * k as f64 / levels as f64))
                    })
            };
            let paper = || {
                let hip = &self.hips[i];
                let n = self.neutral_hip[i];
                let r0 = n.xy().norm();
                let centre = n.y.atan2(n.x);
                let half = (radius / r0).min(1.0).asin();
                (0..=levels).find_map(|level| {
                    let z = n.z + height * level as f64 / levels.max(1) as f64;
                    (0..=ENVELOPE_ANGLES).find_map(|k| {
                        let a = centre - half + 2.0 * half * k as f64 / ENVELOPE_ANGLES as f64;
                        let p_hip = Vector3::new(r0 * a.cos(), r0 * a.sin(), z);
                        fail(hip.vector_to_body(&p_hip) + hip.position)
                    })
                })
            };
            // `Paper` takes its coxa angle from the `Straight` target: both must be reachable.
            let found = match self.params.support {
                SupportMode::Straight => straight(),
                SupportMode::Paper => straight().or_else(paper),
            };
            if let Some(error) = found {
                return Some((leg, error));
            }
        }
        None
    }
}

/// Envelope radius per unit step length for duty factor `beta`: the largest horizontal
/// distance from the neutral point of a foot walking straight at full stroke, over stance
/// (half a step length) and swing. The swing, seen from the body, is
/// `x(u) = (L / beta) (-beta/2 + S(u) - (1 - beta) u)` for `u` in `[0, 1]` (`S` the
/// rest-to-rest quintic), which first drifts back past `-L/2`.
pub(crate) fn envelope_factor(beta: f64) -> f64 {
    let mut largest: f64 = 0.5;
    for k in 0..=ENVELOPE_SAMPLES {
        let u = k as f64 / ENVELOPE_SAMPLES as f64;
        let x = (-0.5 * beta + smoothstep5(u).0 - (1.0 - beta) * u) / beta;
        largest = largest.max(x.abs());
    }
    // The sampled maximum is within (0.5 / ENVELOPE_SAMPLES)^2 * max|x''| / 2 of the true one.
    largest * (1.0 + 1e-6)
}

/// A body-frame foot position of `leg` is usable: reachable, within the joint limits and away
/// from singular configurations.
pub(crate) fn check_point(robot: &Robot, leg: LegId, p: &Vector3<f64>) -> Result<(), KinError> {
    let q = robot.leg_ik(leg, p, Frame::Body)?;
    let measure = crate::jacobian::singularity_measure(robot.leg(leg), &q);
    if measure < SINGULARITY_TOLERANCE {
        return Err(KinError::Singular {
            leg,
            measure,
            tolerance: SINGULARITY_TOLERANCE,
        });
    }
    Ok(())
}
