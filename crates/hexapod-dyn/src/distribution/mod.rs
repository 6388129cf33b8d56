//! Foot-force distribution: the ground forces on the stance feet that supply a desired
//! centroidal wrench at least cost, as a conic QP on Clarabel, with two exact shortcuts (the
//! closed-form minimum-norm solution, and an active-set method) that answer most calls without
//! it.
//!
//! # The problem
//!
//! For the stance feet `i` (positions `p_i`, world, m), the centre of mass `c` (world, m), the
//! total mass `m` (kg), a desired centre-of-mass acceleration `a` (m/s^2, world) and a desired
//! rate of the angular momentum about the centre of mass `dL/dt` (N.m, world axes; both zero for
//! quasi-static walking), find the forces `f_i` (N, world frame, **the ground's force on the
//! foot**) that
//!
//! * minimize `sum_i w_i |f_i|^2` ([`Objective::ForceNorm`], the paper's objective) or
//!   `sum_i |J_i^T f_i|^2 + eps |f_i|^2` ([`Objective::JointTorque`]);
//! * balance gravity (`GRAVITY` along world -z) and the acceleration:
//!   `sum_i f_i = m (a + g e_z)`, `sum_i (p_i - c) x f_i = dL/dt`;
//! * lie in their friction cones about the ground's normal `n` ([`ForceRequest::ground_normal`],
//!   world z on flat ground): with `f_n = n . f` and `f_t` the rest,
//!   `|f_t| <= mu f_n`, a true second-order cone ([`FrictionModel::Cone`]) or the
//!   inscribed four-sided pyramid ([`FrictionModel::Pyramid`]);
//! * keep `f_min <= f_n` and optionally `f_n <= f_max`;
//! * optionally keep each joint's contact torque within its limit, `|(J_i^T f_i)_k| <= L_ik`.
//!
//! Swing feet carry exactly zero force. Each leg's joint torques are returned as
//! `tau_i = -J_i^T f_i` (see [`ForceSolution::torques`] for the sign).
//!
//! # Built for a control loop
//!
//! A [`ForceDistributor`] sets the Clarabel problem up once, with all 18 force variables and
//! every row, so that its structure never changes (STYLE practice 8); each call rewrites `P`,
//! `A` and `b` in place (`update_P`, `update_A`, `update_b`; presolve is off so that updates
//! are allowed). Swing feet and unused rows are switched off through the numbers alone
//! (see `problem.rs`). Before calling Clarabel, each call tries two exact shortcuts:
//!
//! 1. the minimum-norm solution of the wrench equalities in closed form (a 6x6 system): when it
//!    already meets every cone, bound and limit it is the optimum ([`SolveMethod::ClosedForm`],
//!    well under a microsecond);
//! 2. otherwise an active-set method: Newton's method on the KKT conditions of a guessed set of
//!    active cones and bounds (the cone's curved surface, or its apex for a foot the optimum
//!    unloads), the guess updated from the multipliers' signs and the violated constraints,
//!    returned only when every KKT condition of the whole problem is verified
//!    ([`SolveMethod::ActiveSet`], a few microseconds). The problem is convex, so that is the
//!    optimum, to rounding rather than to an interior-point tolerance.
//!
//! Clarabel solves whatever neither settles: degenerate active sets (for example a fourth active
//! constraint on one foot), and every infeasible request, which it proves infeasible. Over
//! about 1,500 random feasible requests that the closed form could not answer, that was 1.5 %
//! (0.7 % with cones, 2 % with pyramids, nearly all with the torque objective).
//!
//! # Outcomes
//!
//! Bad input (NaN, a non-positive mass or friction coefficient, `f_max < f_min`, a constraint
//! the distributor was not built for) is a [`DistributionError`]. An infeasible request is not
//! an error: it is a [`DistributionStatus::Infeasible`] whose [`InfeasibleCause`] names why
//! (too few stance feet, centre of mass outside the support polygon, friction too low, ...),
//! with all forces zero. Nothing here panics on user input, and forces are never NaN.
//!
//! ```
//! use hexapod_dyn::{DistributionStatus, ForceDistributor, ForceRequest, SolveMethod};
//! use hexapod_kin::{BodyPose, Robot};
//! use nalgebra::Vector3;
//!
//! let robot = Robot::phantomx();
//! let pose = BodyPose::from_rpy(Vector3::new(0.0, 0.0, 0.15), 0.0, 0.0, 0.0);
//! // Tripod {2, 4, 6} in stance, quasi-static, friction coefficient 0.6.
//! let stance = [false, true, false, true, false, true];
//! let request = ForceRequest::from_robot(&robot, &robot.standing_pose(), &pose, stance, 0.6);
//! let mut distributor = ForceDistributor::new(Default::default())?;
//! let solution = distributor.solve(&request)?;
//! assert_eq!(solution.status, DistributionStatus::Solved);
//! assert_eq!(solution.method, SolveMethod::ClosedForm);
//! // The middle foot (leg 2) carries more than each corner foot.
//! assert!(solution.forces[1].z > solution.forces[3].z);
//! # Ok::<(), hexapod_dyn::DistributionError>(())
//! ```

mod active_set;
mod closed_form;
mod problem;
mod support;

use std::time::{Duration, Instant};

use clarabel::solver::SolverStatus;
use hexapod_kin::{BodyPose, Frame, JointVector, LegId, NUM_LEGS, Robot};
use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector2, Vector3};
use thiserror::Error;

use crate::GRAVITY;
use closed_form::Prepared;
use problem::{ConicProblem, FootData};

/// Default regularization `eps` of [`Objective::JointTorque`] (m^2): small beside the
/// entries of `J J^T` (about 0.01-0.05 m^2 for the PhantomX), enough to make the objective
/// strictly convex where a leg Jacobian is singular.
pub const DEFAULT_TORQUE_REGULARIZATION: f64 = 1e-6;

/// Friction coefficient (dimensionless) that the infeasibility diagnosis uses as
/// "unlimited friction" when it tests whether friction is what makes a request infeasible.
const RELAXED_FRICTION: f64 = 10.0;

/// Stance feet whose heights differ by less than this (m) count as on one horizontal plane, for
/// which the support-polygon test is exact.
const COPLANAR_TOLERANCE: f64 = 1e-9;

/// How far outside the support polygon (m) the centre of pressure must be for the request to
/// be reported infeasible without calling the solver.
const OUTSIDE_TOLERANCE: f64 = 1e-9;

/// Relative narrowing of the friction cones in Clarabel's problem: its answers can sit outside
/// a cone by its tolerance times the forces' scale (3e-9 relative seen), and the request's
/// cones must hold to 1e-8 N. It changes the optimum by about as little (2e-8 relative).
const CONIC_MARGIN: f64 = 2e-8;

/// Violation (relative to the required force) that an answer of the active-set method may have:
/// its Newton iteration meets active constraints to about 1e-11 relative.
const ACTIVE_SET_SLACK: f64 = 1e-9;

/// Relative margin of the analytic necessary conditions (friction, normal-force bounds), so
/// that rounding never rejects a feasible request.
const CHECK_MARGIN: f64 = 1e-12;

/// How friction is modelled; fixed when the distributor is built (serialized by its
/// [`FrictionModel::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionModel {
    /// The exact cone `|(f_x, f_y)| <= mu f_z`, as a Clarabel second-order cone (3 rows per
    /// foot). The default.
    #[default]
    Cone,
    /// The inscribed four-sided pyramid `|f_x| <= mu' f_z`, `|f_y| <= mu' f_z` with
    /// `mu' = mu / sqrt 2` (4 linear rows per foot): every solution also lies in the true cone,
    /// at the price of up to 29 % less tangential force along the diagonals. For comparison
    /// with QP solvers that have no second-order cones.
    Pyramid,
}

impl FrictionModel {
    /// Every model.
    pub const ALL: [FrictionModel; 2] = [FrictionModel::Cone, FrictionModel::Pyramid];

    /// The model's name in configurations (Python): `cone` or `pyramid`.
    pub fn name(self) -> &'static str {
        match self {
            FrictionModel::Cone => "cone",
            FrictionModel::Pyramid => "pyramid",
        }
    }

    /// The model of this [`FrictionModel::name`].
    pub fn from_name(name: &str) -> Option<FrictionModel> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Construction-time settings of a [`ForceDistributor`]: which rows the problem has (its
/// structure never changes afterwards) and how Clarabel is tuned. Each field documents its
/// default ([`DistributorSettings::default`]), which a missing field takes when deserialized.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DistributorSettings {
    /// Friction model. Default: [`FrictionModel::Cone`].
    pub friction: FrictionModel,
    /// Build one row per foot for `f_z >= f_min`, needed for requests with
    /// `min_normal_force > 0` (with `f_min = 0` the friction cone alone keeps `f_z >= 0`).
    /// Default: `true`.
    ///
    /// Rows are the only part of the structure a request can leave unused (a swing foot's or a
    /// `None` bound's rows keep their place with zero coefficients), and Clarabel pays for them
    /// on every solve; the closed form and the active-set method do not.
    pub min_normal_force_rows: bool,
    /// Build one row per foot for `f_z <= f_max`, needed for requests with
    /// `max_normal_force`. Default: `false` (rows the solver carries even when unused: about
    /// 15 % more time per Clarabel solve, measured).
    pub max_normal_force_rows: bool,
    /// Build six rows per foot for `|(J_i^T f_i)_k| <= L_ik`, needed for requests with
    /// `torque_limits`. Default: `false` (they make every conic solve slower).
    pub torque_limit_rows: bool,
    /// Return the closed-form minimum-norm solution without calling Clarabel when it meets
    /// every constraint (it is then the optimum). Default: `true`; `false` skips it (with
    /// [`DistributorSettings::active_set`] `false` too, every request goes to Clarabel: for
    /// tests and benchmarks of the conic path).
    pub fast_path: bool,
    /// Clarabel's duality-gap (absolute and relative) and feasibility tolerances. The wrench
    /// equalities are met to rounding whatever this is, since the solver's answer is projected
    /// onto them. Default: `1e-8`.
    pub tolerance: f64,
    /// Clarabel's iteration limit. Default: `50` (a feasible request needs about 8-15).
    pub max_iterations: u32,
    /// Clarabel's Ruiz equilibration of the problem data (computed once at set-up from nominal
    /// PhantomX-sized data and reused by every update). Default: `false`: the data are already
    /// in comparable units (N, m), and scaling them costs time each call.
    pub equilibrate: bool,
    /// Clarabel's iterative refinement of each KKT solve. Default: `false`: these KKT systems
    /// are small and well scaled, so refinement changes the answers by less than the tolerance
    /// while costing about a third of the solve time.
    pub iterative_refinement: bool,
    /// When the closed form leaves a cone or bound, first try the exact active-set method
    /// ([`SolveMethod::ActiveSet`]): Newton's method on the KKT conditions of a guessed set of
    /// active constraints, returned only when every KKT condition of the whole problem is
    /// verified (to 1e-10 relative), else Clarabel solves the request. Default: `true`;
    /// `false` sends those requests straight to Clarabel.
    pub active_set: bool,
}

impl Default for DistributorSettings {
    fn default() -> Self {
        Self {
            friction: FrictionModel::Cone,
            min_normal_force_rows: true,
            max_normal_force_rows: false,
            torque_limit_rows: false,
            fast_path: true,
            tolerance: 1e-8,
            max_iterations: 50,
            equilibrate: false,
            iterative_refinement: false,
            active_set: true,
        }
    }
}

/// What the distributor minimizes (serialized tagged by `kind`: `force-norm` or
/// `joint-torque`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Objective {
    /// `sum_i w_i |f_i|^2` (N^2) over the stance feet, with a positive weight per leg (in
    /// [`LegId`] order): the paper's minimum-norm distribution when all weights are 1.
    ForceNorm {
        /// Weight of each leg (dimensionless, > 0; swing legs' are ignored).
        weights: [f64; NUM_LEGS],
    },
    /// `sum_i |J_i^T f_i|^2 + eps |f_i|^2` (N^2.m^2): the smallest joint torques, what a
    /// servo-limited robot wants. `eps` (m^2, > 0; see [`DEFAULT_TORQUE_REGULARIZATION`])
    /// keeps the objective strictly convex.
    JointTorque {
        /// The regularization `eps` (m^2).
        regularization: f64,
    },
}

impl Default for Objective {
    /// [`Objective::ForceNorm`] with unit weights.
    fn default() -> Self {
        Objective::ForceNorm {
            weights: [1.0; NUM_LEGS],
        }
    }
}

impl Objective {
    /// [`Objective::JointTorque`] with [`DEFAULT_TORQUE_REGULARIZATION`].
    pub const fn joint_torque() -> Self {
        Objective::JointTorque {
            regularization: DEFAULT_TORQUE_REGULARIZATION,
        }
    }
}

/// One call's data. Arrays of six are in [`LegId`] order (1 LF, 2 LM, 3 LR, 4 RR, 5 RM, 6 RF);
/// entries of swing legs are ignored (they may be anything, even NaN).
///
/// The leg Jacobians are taken directly, in the world frame, rather than a robot and its joint
/// angles: the distributor then depends on no particular model or frame convention, a
/// controller already has them (`Robot::leg_fk_and_jacobian` with `Frame::World`), and
/// [`ForceRequest::from_robot`] fills everything from the kinematic model in one call.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceRequest {
    /// Which feet are on the ground.
    pub stance: [bool; NUM_LEGS],
    /// Foot positions (m, world frame).
    pub feet: [Vector3<f64>; NUM_LEGS],
    /// Leg Jacobians `d foot / d (coxa, femur, tibia)` (m/rad, world frame): column k is the
    /// world-frame velocity of the foot per unit rate of joint k, as
    /// `Robot::leg_jacobian(leg, q, Frame::World(&pose))`.
    pub jacobians: [Matrix3<f64>; NUM_LEGS],
    /// Centre of mass (m, world frame).
    pub com: Vector3<f64>,
    /// Total mass (kg, > 0).
    pub mass: f64,
    /// Desired acceleration of the centre of mass (m/s^2, world frame); zero when
    /// quasi-static.
    pub com_acceleration: Vector3<f64>,
    /// Desired rate of the angular momentum about the centre of mass (N.m, world axes); zero
    /// when quasi-static.
    pub angular_momentum_rate: Vector3<f64>,
    /// Friction coefficient `mu` (dimensionless, > 0) of the ground, the same at every foot.
    pub friction: f64,
    /// Minimum normal force `f_min` (N, >= 0) of each stance foot. Values above zero need
    /// [`DistributorSettings::min_normal_force_rows`].
    pub min_normal_force: f64,
    /// Maximum normal force `f_max` (N, >= `f_min`, > 0) of each stance foot, if any. Needs
    /// [`DistributorSettings::max_normal_force_rows`].
    pub max_normal_force: Option<f64>,
    /// Limits `L_i` (N.m, > 0; coxa, femur, tibia) of each leg's contact torques
    /// `|(J_i^T f_i)_k|`, if any (the AX-12's 1.5 N.m: [`joint_effort_limits`]). Needs
    /// [`DistributorSettings::torque_limit_rows`].
    pub torque_limits: Option<[Vector3<f64>; NUM_LEGS]>,
    /// What to minimize. Default: [`Objective::ForceNorm`] with unit weights.
    pub objective: Objective,
    /// The ground's unit normal under the stance feet (world frame, out of the ground): the
    /// friction cones and the normal-force bounds are about it. Default: world z, flat ground.
    /// Exact for flat ground and slopes; on uneven ground, the normal of the plane the stance
    /// feet stand on.
    pub ground_normal: Vector3<f64>,
}

impl ForceRequest {
    /// A quasi-static request (zero acceleration and momentum rate, `f_min = 0`, no `f_max`,
    /// no torque limits, unit force weights) on the given stance feet.
    pub fn quasi_static(
        stance: [bool; NUM_LEGS],
        feet: [Vector3<f64>; NUM_LEGS],
        jacobians: [Matrix3<f64>; NUM_LEGS],
        com: Vector3<f64>,
        mass: f64,
        friction: f64,
    ) -> Self {
        Self {
            stance,
            feet,
            jacobians,
            com,
            mass,
            com_acceleration: Vector3::zeros(),
            angular_momentum_rate: Vector3::zeros(),
            friction,
            min_normal_force: 0.0,
            max_normal_force: None,
            torque_limits: None,
            objective: Objective::default(),
            ground_normal: Vector3::z(),
        }
    }

    /// This request seen in a world frame turned by `turn`, in which its ground normal is z:
    /// positions, Jacobians, the acceleration and the momentum rate turned, the acceleration
    /// corrected so that `a - g` turns with them (gravity stays along -z in every frame).
    fn turned(&self, turn: &UnitQuaternion<f64>) -> ForceRequest {
        let g = Vector3::new(0.0, 0.0, -GRAVITY);
        ForceRequest {
            feet: self.feet.map(|p| turn * p),
            jacobians: self.jacobians.map(|j| turn.to_rotation_matrix() * j),
            com: turn * self.com,
            com_acceleration: turn * (self.com_acceleration - g) + g,
            angular_momentum_rate: turn * self.angular_momentum_rate,
            ground_normal: Vector3::z(),
            ..self.clone()
        }
    }

    /// Checks this request against a distributor built with `settings`, as
    /// [`ForceDistributor::solve`] does first (STYLE practice 5: once, at the boundary): finite
    /// numbers, a positive mass and friction coefficient, consistent bounds, positive weights
    /// and torque limits, and only the constraints `settings` built rows for.
    pub fn validate(&self, settings: &DistributorSettings) -> Result<(), DistributionError> {
        let r = self;
        let finite = |what: &'static str, leg: Option<LegId>, values: &[f64]| match values
            .iter()
            .find(|v| !v.is_finite())
        {
            Some(&value) => Err(DistributionError::NonFinite { what, leg, value }),
            None => Ok(()),
        };
        finite("the total mass", None, &[r.mass])?;
        if r.mass <= 0.0 {
            return Err(DistributionError::NonPositiveMass { mass: r.mass });
        }
        finite("the centre of mass", None, r.com.as_slice())?;
        finite("the ground normal", None, r.ground_normal.as_slice())?;
        if (r.ground_normal.norm() - 1.0).abs() > 1e-6 {
            return Err(DistributionError::BadGroundNormal {
                norm: r.ground_normal.norm(),
            });
        }
        finite(
            "the centre-of-mass acceleration",
            None,
            r.com_acceleration.as_slice(),
        )?;
        finite(
            "the angular momentum rate",
            None,
            r.angular_momentum_rate.as_slice(),
        )?;
        for leg in LegId::ALL.into_iter().filter(|l| r.stance[l.index()]) {
            let i = leg.index();
            finite("the foot position", Some(leg), r.feet[i].as_slice())?;
            finite("the leg Jacobian", Some(leg), r.jacobians[i].as_slice())?;
        }
        if !(r.friction.is_finite() && r.friction > 0.0) {
            return Err(DistributionError::BadFriction { mu: r.friction });
        }
        finite("the minimum normal force", None, &[r.min_normal_force])?;
        if r.min_normal_force < 0.0 {
            return Err(DistributionError::NegativeMinNormalForce {
                min: r.min_normal_force,
            });
        }
        if r.min_normal_force > 0.0 && !settings.min_normal_force_rows {
            return Err(DistributionError::NotConfigured {
                constraint: "min_normal_force > 0",
                setting: "min_normal_force_rows",
            });
        }
        if let Some(max) = r.max_normal_force {
            finite("the maximum normal force", None, &[max])?;
            if max <= 0.0 || max < r.min_normal_force {
                return Err(DistributionError::MaxBelowMin {
                    min: r.min_normal_force,
                    max,
                });
            }
            if !settings.max_normal_force_rows {
                return Err(DistributionError::NotConfigured {
                    constraint: "max_normal_force",
                    setting: "max_normal_force_rows",
                });
            }
        }
        if let Some(limits) = &r.torque_limits {
            for leg in LegId::ALL.into_iter().filter(|l| r.stance[l.index()]) {
                let l = &limits[leg.index()];
                finite("the torque limits", Some(leg), l.as_slice())?;
                if let Some(joint) = l.iter().position(|&v| v <= 0.0) {
                    return Err(DistributionError::BadTorqueLimit {
                        leg,
                        joint,
                        value: l[joint],
                    });
                }
            }
            if !settings.torque_limit_rows {
                return Err(DistributionError::NotConfigured {
                    constraint: "torque_limits",
                    setting: "torque_limit_rows",
                });
            }
        }
        match r.objective {
            Objective::ForceNorm { weights } => {
                for leg in LegId::ALL.into_iter().filter(|l| r.stance[l.index()]) {
                    let weight = weights[leg.index()];
                    if !(weight.is_finite() && weight > 0.0) {
                        return Err(DistributionError::BadWeight { leg, weight });
                    }
                }
            }
            Objective::JointTorque { regularization } => {
                if !(regularization.is_finite() && regularization > 0.0) {
                    return Err(DistributionError::BadRegularization {
                        value: regularization,
                    });
                }
            }
        }
        Ok(())
    }

    /// A quasi-static request for `robot` at joint angles `joints` (rad, leg-major) with its
    /// body at `pose`: feet and world-frame Jacobians from the kinematics, centre of mass and
    /// mass from the model's links ([`robot_com`], `Robot::total_mass`).
    pub fn from_robot(
        robot: &Robot,
        joints: &JointVector,
        pose: &BodyPose,
        stance: [bool; NUM_LEGS],
        friction: f64,
    ) -> Self {
        let feet = robot.feet_positions(joints, Frame::World(pose));
        let jacobians = leg_jacobians(robot, joints, pose);
        let com = robot_com(robot, joints, pose);
        Self::quasi_static(stance, feet, jacobians, com, robot.total_mass(), friction)
    }
}

/// The six leg Jacobians of `robot` at joint angles `joints` (rad, leg-major) with the body at
/// `pose`, in the world frame (m/rad), in [`LegId`] order: what [`ForceRequest::jacobians`]
/// takes.
pub fn leg_jacobians(
    robot: &Robot,
    joints: &JointVector,
    pose: &BodyPose,
) -> [Matrix3<f64>; NUM_LEGS] {
    LegId::ALL.map(|leg| {
        let q = joints.fixed_rows::<3>(3 * leg.index()).into_owned();
        robot.leg_jacobian(leg, &q, Frame::World(pose))
    })
}

/// Centre of mass (m, world frame) of `robot` at joint angles `joints` (rad, leg-major) with
/// the body at `pose`, from the URDF link masses and centres of mass.
pub fn robot_com(robot: &Robot, joints: &JointVector, pose: &BodyPose) -> Vector3<f64> {
    let links = LegId::ALL.map(|leg| {
        let q = joints.fixed_rows::<3>(3 * leg.index()).into_owned();
        let [coxa, femur, tibia, _] = robot.leg(leg).link_frames(&q);
        [coxa, femur, tibia]
    });
    robot_com_of_links(robot, &links, pose)
}

/// [`robot_com`] from the legs' link frames (coxa, femur, tibia, in the body frame, in
/// [`LegId::ALL`] order, as [`hexapod_kin::Leg::link_frames`] gives them), for a caller that
/// has them.
pub fn robot_com_of_links(
    robot: &Robot,
    links: &[[Isometry3<f64>; 3]; NUM_LEGS],
    pose: &BodyPose,
) -> Vector3<f64> {
    let base = &robot.base().inertial;
    let mut moment = base.com * base.mass;
    let mut mass = base.mass;
    for (leg, frames) in robot.legs().iter().zip(links) {
        for (link, frame) in leg.links.iter().zip(frames) {
            moment += frame.transform_point(&link.inertial.com.into()).coords * link.inertial.mass;
            mass += link.inertial.mass;
        }
    }
    pose.body_to_world(&(moment / mass))
}

/// Each leg's joint effort limits (N.m; coxa, femur, tibia) from `robot`'s URDF, in
/// [`LegId`] order: the AX-12's 1.5 N.m for the PhantomX. What
/// [`ForceRequest::torque_limits`] takes.
pub fn joint_effort_limits(robot: &Robot) -> [Vector3<f64>; NUM_LEGS] {
    LegId::ALL.map(|leg| {
        let joints = &robot.leg(leg).joints;
        Vector3::new(
            joints[0].limits.effort,
            joints[1].limits.effort,
            joints[2].limits.effort,
        )
    })
}

/// Why a request has no solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InfeasibleCause {
    /// Fewer than three feet are in stance and they cannot produce the requested wrench: for
    /// a quasi-static request, the centre of mass is not exactly above the one foot or the
    /// segment between the two (no stance foot at all, unless the request is free fall).
    TooFewStanceFeet {
        /// Number of stance feet (0, 1 or 2).
        count: usize,
    },
    /// The request needs a total normal force `<= 0` (for example a downward acceleration
    /// beyond `g`): the ground can push but not pull.
    GroundCannotPull {
        /// The normal force the request needs (N, world z).
        normal_force: f64,
    },
    /// The centre of pressure the request needs lies outside the support polygon (the convex
    /// hull of the stance feet seen from above, a segment if they are collinear). For a
    /// quasi-static request that point is the centre of mass's ground projection; with an
    /// acceleration or momentum rate it is the zero-moment point, taken on the plane of the
    /// stance feet. Exact for feet on one horizontal plane; on uneven ground it is reported
    /// only after the solver has proved infeasibility and no other cause was found.
    ComOutsideSupportPolygon {
        /// Horizontal distance (m) from that point to the support polygon.
        distance: f64,
    },
    /// The friction coefficient is too low for the request: for example a horizontal
    /// acceleration `|a_h| > mu (g + a_z)`, or a yaw moment the feet cannot grip for.
    FrictionTooLow {
        /// A lower bound of the coefficient the request needs: the ratio `|F_t| / F_z` of the
        /// total force when that is what fails (`sqrt 2 max(|F_x|, |F_y|) / F_z` for the
        /// pyramid), else the coefficient given (which the solver proved too low).
        min_required: f64,
    },
    /// `f_min` and `f_max` cannot be met by the stance feet (for example `n f_min` above the
    /// weight, or `n f_max` below it).
    NormalForceBounds,
    /// The joint-torque limits cannot be met (the request is feasible without them).
    TorqueLimits,
    /// The solver proved the request infeasible, but no single cause above explains it (for
    /// example a combination of constraints on uneven ground).
    Unclassified,
}

/// Why the solver stopped without an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverFailure {
    /// Clarabel reached [`DistributorSettings::max_iterations`].
    MaxIterations,
    /// Clarabel reached its time limit.
    MaxTime,
    /// Clarabel reported a numerical error, or returned non-finite values.
    NumericalError,
    /// Clarabel stopped for lack of progress.
    InsufficientProgress,
    /// Any other status (never expected: the objective is bounded below).
    Other,
}

/// The outcome of a call: a status, never an error (STYLE practice 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DistributionStatus {
    /// The optimum, to the solver's tolerance (exact for [`SolveMethod::ClosedForm`]).
    Solved,
    /// Clarabel's reduced-accuracy answer (its `AlmostSolved`): usable, slightly less exact.
    AlmostSolved,
    /// No forces meet the request; `cause` says why. Forces and torques are zero.
    Infeasible {
        /// Why.
        cause: InfeasibleCause,
    },
    /// The solver failed. Forces and torques are zero (a controller can keep its previous
    /// ones).
    Failed {
        /// Why.
        reason: SolverFailure,
    },
}

/// How the answer was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveMethod {
    /// The closed-form minimum-norm solution of the equalities, which met every constraint.
    ClosedForm,
    /// The exact active-set method (see [`DistributorSettings::active_set`]), verified
    /// optimal.
    ActiveSet,
    /// Clarabel's interior-point solve of the conic problem.
    Conic,
    /// Infeasibility proved by the analytic checks, without calling the solver.
    Checks,
}

/// The result of [`ForceDistributor::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceSolution {
    /// Outcome.
    pub status: DistributionStatus,
    /// How it was found.
    pub method: SolveMethod,
    /// Ground force on each foot (N, world frame), in [`LegId`] order: exactly zero for swing
    /// feet, and for every foot unless the status is solved.
    pub forces: [Vector3<f64>; NUM_LEGS],
    /// Each leg's contact joint torques `tau_i = -J_i^T f_i` (N.m; coxa, femur, tibia): what
    /// its servos must add to hold the ground force `f_i`, beyond the leg's own gravity and
    /// inertia. With `F_i = -f_i`, the force the foot applies to the ground, this is the
    /// paper's Eq. 11 term `J^T F_i`; it equals `leg_rnea` with the foot force minus
    /// `leg_rnea` without it. Zero where the forces are.
    pub torques: [Vector3<f64>; NUM_LEGS],
    /// Objective value at `forces`: `sum w_i |f_i|^2` (N^2) or
    /// `sum |J_i^T f_i|^2 + eps |f_i|^2` (N^2.m^2); zero unless solved.
    pub objective: f64,
    /// Clarabel's interior-point iterations of the main solve (0 for the closed form, the
    /// active-set method and the analytic checks; the extra solves of an infeasibility
    /// diagnosis are not counted).
    pub iterations: u32,
    /// Wall-clock time of the whole call.
    pub solve_time: Duration,
}

impl ForceSolution {
    /// Whether forces were found ([`DistributionStatus::Solved`] or `AlmostSolved`).
    pub fn is_solved(&self) -> bool {
        matches!(
            self.status,
            DistributionStatus::Solved | DistributionStatus::AlmostSolved
        )
    }
}

/// Bad input to the distributor (STYLE practice 6): the request cannot be posed. Sizes cannot
/// be wrong, the arrays being fixed-size.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DistributionError {
    /// An input holds NaN or infinity.
    #[error("{what}{} must be finite, got {value}", leg_suffix(.leg))]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The leg it belongs to, for per-leg inputs.
        leg: Option<LegId>,
        /// The first bad value.
        value: f64,
    },
    /// The total mass is not positive.
    #[error("the total mass must be positive, got {mass} kg")]
    NonPositiveMass {
        /// The mass given (kg).
        mass: f64,
    },
    /// The friction coefficient is not positive (a frictionless contact leaves the cone
    /// without interior, which an interior-point solver cannot handle: use a small value).
    #[error("the friction coefficient must be positive, got {mu}")]
    BadFriction {
        /// The coefficient given.
        mu: f64,
    },
    /// The minimum normal force is negative.
    #[error("the minimum normal force must be >= 0, got {min} N")]
    NegativeMinNormalForce {
        /// The value given (N).
        min: f64,
    },
    /// The maximum normal force is below the minimum, or not positive.
    #[error("the maximum normal force ({max} N) must be positive and >= the minimum ({min} N)")]
    MaxBelowMin {
        /// The minimum given (N).
        min: f64,
        /// The maximum given (N).
        max: f64,
    },
    /// The ground normal is not a unit vector.
    #[error("the ground normal must be a unit vector (norm within 1e-6 of 1), got norm {norm}")]
    BadGroundNormal {
        /// Its norm.
        norm: f64,
    },
    /// A joint-torque limit is not positive.
    #[error("the torque limit of joint {joint} of {leg} must be positive, got {value} N.m")]
    BadTorqueLimit {
        /// The leg.
        leg: LegId,
        /// The joint within the leg (0 coxa, 1 femur, 2 tibia).
        joint: usize,
        /// The value given (N.m).
        value: f64,
    },
    /// A force weight is not positive.
    #[error("the force weight of {leg} must be positive, got {weight}")]
    BadWeight {
        /// The leg.
        leg: LegId,
        /// The weight given.
        weight: f64,
    },
    /// The torque objective's regularization is not positive.
    #[error("the torque objective's regularization must be positive, got {value} m^2")]
    BadRegularization {
        /// The value given (m^2).
        value: f64,
    },
    /// The request uses a constraint whose rows the distributor was built without.
    #[error(
        "the request sets {constraint}, but the distributor was built without its rows ({setting})"
    )]
    NotConfigured {
        /// The request's field.
        constraint: &'static str,
        /// The [`DistributorSettings`] field that builds its rows.
        setting: &'static str,
    },
    /// Invalid settings, or Clarabel refused the set-up (with its message).
    #[error("the distributor could not be set up: {0}")]
    SolverSetup(String),
}

fn leg_suffix(leg: &Option<LegId>) -> String {
    leg.map(|l| format!(" of {l}")).unwrap_or_default()
}

/// One step of the infeasibility diagnosis: what it relaxes, the cause it names if that
/// restores feasibility, and whether the request has that constraint at all.
type RelaxStep = (fn(&mut Relax), InfeasibleCause, bool);

/// Which constraint groups a diagnosis solve relaxes.
#[derive(Debug, Clone, Copy, Default)]
struct Relax {
    torque: bool,
    friction: bool,
    bounds: bool,
}

/// The foot-force distributor: a Clarabel problem set up once, and the two exact shortcuts
/// tried before it (closed form, active set).
/// Build it once ([`ForceDistributor::new`]) and call [`ForceDistributor::solve`] every
/// control tick; it holds no state between calls other than its buffers, so every answer
/// depends on the request alone.
#[derive(Debug)]
pub struct ForceDistributor {
    settings: DistributorSettings,
    conic: ConicProblem,
}

impl ForceDistributor {
    /// Sets the problem up (its sparsity pattern, Clarabel's symbolic factorization and
    /// workspaces). Fails with [`DistributionError::SolverSetup`] for a tolerance that is not
    /// positive and finite or a zero iteration limit.
    pub fn new(settings: DistributorSettings) -> Result<Self, DistributionError> {
        if !(settings.tolerance.is_finite() && settings.tolerance > 0.0) {
            return Err(DistributionError::SolverSetup(format!(
                "the tolerance must be positive and finite, got {}",
                settings.tolerance
            )));
        }
        if settings.max_iterations == 0 {
            return Err(DistributionError::SolverSetup(
                "the iteration limit must be at least 1".to_owned(),
            ));
        }
        let conic = ConicProblem::new(&settings)?;
        Ok(Self { settings, conic })
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &DistributorSettings {
        &self.settings
    }

    /// Distributes the request's wrench over its stance feet. Bad input is an error;
    /// everything else, infeasible requests and solver failures included, is a
    /// [`ForceSolution`] whose status says what happened. Allocates nothing itself (Clarabel's
    /// solve keeps internal timers, which make one small allocation per conic solve).
    pub fn solve(&mut self, request: &ForceRequest) -> Result<ForceSolution, DistributionError> {
        request.validate(&self.settings)?;
        if (request.ground_normal - Vector3::z()).norm() > 1e-12 {
            // Solved in a frame whose z is the ground normal, the forces turned back.
            let turn = UnitQuaternion::rotation_between(&request.ground_normal, &Vector3::z())
                .unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                });
            let mut solution = self.solve_level(&request.turned(&turn))?;
            solution.forces = solution.forces.map(|f| turn.inverse() * f);
            return Ok(solution);
        }
        self.solve_level(request)
    }

    /// [`ForceDistributor::solve`] of a checked request on level ground.
    fn solve_level(&mut self, request: &ForceRequest) -> Result<ForceSolution, DistributionError> {
        let start = Instant::now();
        let mut prepared = Prepared::new(request);
        let mut forces = [Vector3::zeros(); NUM_LEGS];
        if !prepared.min_norm(&mut forces) {
            let cause = unsolvable_cause(request, &prepared);
            return Ok(infeasible(cause, SolveMethod::Checks, 0, start));
        }
        if self.settings.fast_path && self.satisfies(request, &forces) {
            return Ok(solved(
                request,
                &prepared,
                forces,
                DistributionStatus::Solved,
                SolveMethod::ClosedForm,
                0,
                start,
            ));
        }
        if let Some(cause) = self.necessary_conditions(request, &prepared, true) {
            return Ok(infeasible(cause, SolveMethod::Checks, 0, start));
        }
        if self.settings.active_set {
            let limits = active_set::Limits {
                friction: self.settings.friction,
                mu: self.row_friction(request.friction),
                min: (request.min_normal_force > 0.0).then_some(request.min_normal_force),
                max: request.max_normal_force,
                torque: request
                    .torque_limits
                    .as_ref()
                    .map(|limits| (&request.jacobians, limits)),
            };
            if let Some(found) = active_set::solve(&prepared, &limits, &forces)
                && self.satisfies_within(
                    request,
                    &found,
                    ACTIVE_SET_SLACK * prepared.force().norm(),
                )
            {
                return Ok(solved(
                    request,
                    &prepared,
                    found,
                    DistributionStatus::Solved,
                    SolveMethod::ActiveSet,
                    0,
                    start,
                ));
            }
        }
        let feet = self.foot_data(request, &prepared, Relax::default());
        let h: [f64; 6] = prepared.wrench.into();
        let result = self.conic.solve(&feet, &h);
        let status = match result.status {
            SolverStatus::Solved => DistributionStatus::Solved,
            SolverStatus::AlmostSolved => DistributionStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                let cause = self.attribute(request, &prepared);
                return Ok(infeasible(
                    cause,
                    SolveMethod::Conic,
                    result.iterations,
                    start,
                ));
            }
            other => {
                let reason = match other {
                    SolverStatus::MaxIterations => SolverFailure::MaxIterations,
                    SolverStatus::MaxTime => SolverFailure::MaxTime,
                    SolverStatus::NumericalError => SolverFailure::NumericalError,
                    SolverStatus::InsufficientProgress => SolverFailure::InsufficientProgress,
                    _ => SolverFailure::Other,
                };
                return Ok(failed(reason, result.iterations, start));
            }
        };
        self.conic.forces(&mut forces);
        if forces.iter().any(|f| !f.iter().all(|v| v.is_finite())) {
            return Ok(failed(
                SolverFailure::NumericalError,
                result.iterations,
                start,
            ));
        }
        for (f, &on) in forces.iter_mut().zip(&request.stance) {
            if !on {
                *f = Vector3::zeros();
            }
        }
        // Remove the solver's residual from the wrench equalities (a change of the order of
        // its tolerance, in the objective's metric).
        prepared.project(&mut forces);
        Ok(solved(
            request,
            &prepared,
            forces,
            status,
            SolveMethod::Conic,
            result.iterations,
            start,
        ))
    }

    /// The friction coefficient of the rows: `mu`, or `mu / sqrt 2` for the pyramid.
    fn row_friction(&self, mu: f64) -> f64 {
        match self.settings.friction {
            FrictionModel::Cone => mu,
            FrictionModel::Pyramid => mu * std::f64::consts::FRAC_1_SQRT_2,
        }
    }

    /// Whether `forces` meet every cone, bound and torque limit of the request (exactly: the
    /// closed form is returned only if it needs no rounding allowance).
    fn satisfies(&self, r: &ForceRequest, forces: &[Vector3<f64>; NUM_LEGS]) -> bool {
        self.satisfies_within(r, forces, 0.0)
    }

    /// Whether `forces` meet every cone, bound and torque limit of the request to `slack` (N;
    /// N.m for the torques, scaled by the Jacobian's size).
    fn satisfies_within(
        &self,
        r: &ForceRequest,
        forces: &[Vector3<f64>; NUM_LEGS],
        slack: f64,
    ) -> bool {
        let mu = self.row_friction(r.friction);
        (0..NUM_LEGS).filter(|&i| r.stance[i]).all(|i| {
            let f = &forces[i];
            let friction = match self.settings.friction {
                FrictionModel::Cone => f.x.hypot(f.y) <= mu * f.z + slack,
                FrictionModel::Pyramid => {
                    f.x.abs() <= mu * f.z + slack && f.y.abs() <= mu * f.z + slack
                }
            };
            let bounds = f.z >= r.min_normal_force - slack
                && r.max_normal_force.is_none_or(|m| f.z <= m + slack);
            let torques = r.torque_limits.as_ref().is_none_or(|limits| {
                let j = &r.jacobians[i];
                let tau = j.tr_mul(f);
                let slack = slack * j.amax();
                tau.iter()
                    .zip(limits[i].iter())
                    .all(|(t, l)| t.abs() <= *l + slack)
            });
            friction && bounds && torques
        })
    }

    /// Analytic necessary conditions of feasibility (each exact for feet on horizontal ground;
    /// the support-polygon test only where the stance feet are at one height, unless
    /// `coplanar_only` is false). Returns the first that fails.
    fn necessary_conditions(
        &self,
        r: &ForceRequest,
        p: &Prepared,
        coplanar_only: bool,
    ) -> Option<InfeasibleCause> {
        let force = p.force();
        let n = p.count as f64;
        if force.z <= 0.0 && p.wrench.norm() > 0.0 {
            return Some(InfeasibleCause::GroundCannotPull {
                normal_force: force.z,
            });
        }
        if force.z > 0.0 {
            if let Some(distance) = cop_distance(r, p, coplanar_only)
                && distance > OUTSIDE_TOLERANCE
            {
                return Some(InfeasibleCause::ComOutsideSupportPolygon { distance });
            }
            let tangential = match self.settings.friction {
                FrictionModel::Cone => force.x.hypot(force.y),
                FrictionModel::Pyramid => force.x.abs().max(force.y.abs()),
            };
            let mu = self.row_friction(r.friction);
            if tangential > mu * force.z * (1.0 + CHECK_MARGIN) {
                let ratio = tangential / force.z;
                return Some(InfeasibleCause::FrictionTooLow {
                    min_required: r.friction * ratio / mu,
                });
            }
        }
        let below_min = force.z < n * r.min_normal_force * (1.0 - CHECK_MARGIN);
        let above_max = r
            .max_normal_force
            .is_some_and(|max| force.z > n * max * (1.0 + CHECK_MARGIN));
        if below_min || above_max {
            return Some(InfeasibleCause::NormalForceBounds);
        }
        None
    }

    /// Names the cause of an infeasibility the solver proved: the first constraint group
    /// (torque limits, friction, normal-force bounds) whose relaxation, with those before it,
    /// makes the request feasible; else the support polygon on uneven ground; else
    /// [`InfeasibleCause::Unclassified`]. Costs up to three more solves.
    fn attribute(&mut self, r: &ForceRequest, p: &Prepared) -> InfeasibleCause {
        let h: [f64; 6] = p.wrench.into();
        let mut relax = Relax::default();
        let steps: [RelaxStep; 3] = [
            (
                |x| x.torque = true,
                InfeasibleCause::TorqueLimits,
                r.torque_limits.is_some(),
            ),
            (
                |x| x.friction = true,
                InfeasibleCause::FrictionTooLow {
                    min_required: r.friction,
                },
                r.friction < RELAXED_FRICTION,
            ),
            (
                |x| x.bounds = true,
                InfeasibleCause::NormalForceBounds,
                r.min_normal_force > 0.0 || r.max_normal_force.is_some(),
            ),
        ];
        for (apply, cause, applies) in steps {
            if !applies {
                continue;
            }
            apply(&mut relax);
            let feet = self.foot_data(r, p, relax);
            let result = self.conic.solve(&feet, &h);
            if matches!(
                result.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ) {
                return cause;
            }
        }
        match self.necessary_conditions(r, p, false) {
            Some(cause) => cause,
            None => InfeasibleCause::Unclassified,
        }
    }

    /// The numbers of the conic problem for this request, with some constraint groups
    /// relaxed for a diagnosis.
    fn foot_data(&self, r: &ForceRequest, p: &Prepared, relax: Relax) -> [FootData; NUM_LEGS] {
        let mu = if relax.friction {
            r.friction.max(RELAXED_FRICTION)
        } else {
            r.friction
        };
        // Clarabel meets its cones to a relative tolerance; a cone narrowed by a little more
        // keeps its answer inside the true one (to 1e-8 N at these forces).
        let mu = self.row_friction(mu) * (1.0 - CONIC_MARGIN);
        // With f_min = 0 the cone already keeps f_z >= 0: the row is left unused.
        let min = (r.min_normal_force > 0.0 && !relax.bounds).then_some(r.min_normal_force);
        let max = r.max_normal_force.filter(|_| !relax.bounds);
        std::array::from_fn(|i| FootData {
            stance: r.stance[i],
            arm: p.arms[i],
            q: p.q[i],
            mu,
            min,
            max,
            torque: match (&r.torque_limits, relax.torque) {
                (Some(limits), false) => Some((r.jacobians[i], limits[i])),
                _ => None,
            },
        })
    }
}

/// Distance (m) of the centre of pressure the request needs from the support polygon, on the
/// plane at the stance feet's mean height (`None` when `coplanar_only` and the feet are not at
/// one height, or when the normal force is not positive).
fn cop_distance(r: &ForceRequest, p: &Prepared, coplanar_only: bool) -> Option<f64> {
    let force = p.force();
    if p.count == 0 || force.z <= 0.0 {
        return None;
    }
    let heights = (0..NUM_LEGS).filter(|&i| r.stance[i]).map(|i| r.feet[i].z);
    let (low, high) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
        (lo.min(z), hi.max(z))
    });
    if coplanar_only && high - low > COPLANAR_TOLERANCE {
        return None;
    }
    let ground = (0..NUM_LEGS)
        .filter(|&i| r.stance[i])
        .map(|i| r.feet[i].z)
        .sum::<f64>()
        / p.count as f64;
    // Moment about a ground point q of the contact wrench: M + (c - q) x F. Its horizontal
    // components vanish at the centre of pressure.
    let moment = p.moment();
    let height = r.com.z - ground;
    let cop = Vector2::new(
        r.com.x - (moment.y + height * force.x) / force.z,
        r.com.y + (moment.x - height * force.y) / force.z,
    );
    let mut points = [Vector2::zeros(); NUM_LEGS];
    let mut n = 0;
    for i in (0..NUM_LEGS).filter(|&i| r.stance[i]) {
        points[n] = r.feet[i].xy();
        n += 1;
    }
    Some(support::distance_outside_hull(&points[..n], &cop))
}

/// The cause when the wrench equalities themselves have no solution.
fn unsolvable_cause(r: &ForceRequest, p: &Prepared) -> InfeasibleCause {
    if p.count < 3 {
        return InfeasibleCause::TooFewStanceFeet { count: p.count };
    }
    let force = p.force();
    if force.z <= 0.0 {
        return InfeasibleCause::GroundCannotPull {
            normal_force: force.z,
        };
    }
    match cop_distance(r, p, false) {
        Some(distance) if distance > OUTSIDE_TOLERANCE => {
            InfeasibleCause::ComOutsideSupportPolygon { distance }
        }
        _ => InfeasibleCause::Unclassified,
    }
}

fn solved(
    r: &ForceRequest,
    p: &Prepared,
    forces: [Vector3<f64>; NUM_LEGS],
    status: DistributionStatus,
    method: SolveMethod,
    iterations: u32,
    start: Instant,
) -> ForceSolution {
    let torques = std::array::from_fn(|i| {
        if r.stance[i] {
            -r.jacobians[i].tr_mul(&forces[i])
        } else {
            Vector3::zeros()
        }
    });
    ForceSolution {
        status,
        method,
        forces,
        torques,
        objective: p.objective(&forces),
        iterations,
        solve_time: start.elapsed(),
    }
}

fn empty(
    status: DistributionStatus,
    method: SolveMethod,
    iterations: u32,
    start: Instant,
) -> ForceSolution {
    ForceSolution {
        status,
        method,
        forces: [Vector3::zeros(); NUM_LEGS],
        torques: [Vector3::zeros(); NUM_LEGS],
        objective: 0.0,
        iterations,
        solve_time: start.elapsed(),
    }
}

fn infeasible(
    cause: InfeasibleCause,
    method: SolveMethod,
    iterations: u32,
    start: Instant,
) -> ForceSolution {
    empty(
        DistributionStatus::Infeasible { cause },
        method,
        iterations,
        start,
    )
}

fn failed(reason: SolverFailure, iterations: u32, start: Instant) -> ForceSolution {
    empty(
        DistributionStatus::Failed { reason },
        SolveMethod::Conic,
        iterations,
        start,
    )
}
