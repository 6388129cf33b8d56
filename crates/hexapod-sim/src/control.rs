//! Who drives the servos during a walk: a [`Controller`] gets the sensors and the walk's
//! plan at every step and answers with a [`Command`]; [`GaitController`], the walk's own, gives
//! the gait's joint targets with the Newton-Euler feed-forward. Any controller's walk is
//! recorded, logged, summarized and plotted the same way ([`crate::rollout`]).

use hexapod_dyn::{
    DistributorSettings, DynData, DynModel, ForceDistributor, ForceRequest, NV, Tangent,
    joint_effort_limits, leg_jacobians, rnea_with_foot_forces, rnea_with_foot_wrenches,
};
use hexapod_kin::{GaitSample, JointVector, NUM_LEGS, Robot};
use nalgebra::Vector3;

use crate::rollout::{FeedforwardFeet, WalkConfig};
use crate::{Ground, Sensors, SimConfig, SimError};

/// What a controller asks of the servos for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Position targets (rad, leg-major, within the joints' limits), and torques (N.m) added
    /// to the servos' duty if given ([`crate::Simulation::step`]).
    Targets {
        /// The joint targets (rad).
        targets: JointVector,
        /// Feed-forward torques (N.m).
        feedforward: Option<JointVector>,
    },
    /// Motor torques (N.m, leg-major; [`crate::Simulation::step_torques`]).
    Torques(JointVector),
}

/// What a controller knows at the start of a step.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// The sensors at the start of the step (time from the start of the simulation).
    pub sensors: &'a Sensors,
    /// Walk time (s) at the start of the step.
    pub time: f64,
    /// The walk's gait at the end of the step: its joint targets, rates and accelerations, its
    /// stance legs and phase (a reference: a controller may follow it or not).
    pub gait: &'a GaitSample,
    /// The force distributor's quasi-static ground forces (N, world frame) for the feet down at
    /// the start of the step, when the walk's cross-checks computed them.
    pub predicted_forces: Option<&'a [Vector3<f64>; NUM_LEGS]>,
    /// The legs the walk counts on, in [`hexapod_kin::LegId::ALL`] order: all but those known
    /// to have failed ([`crate::recovery`]).
    pub working: [bool; NUM_LEGS],
    /// The robot as the dynamics see it now ([`crate::Simulation::loaded_robot`]: a lost leg's
    /// links all but massless).
    pub robot: &'a Robot,
}

/// A controller of the walk: called once per step, before it.
pub trait Controller {
    /// The command for the step that starts at `input`. An error stops the walk there (the
    /// walk so far is kept, [`crate::rollout::rollout_controlled`]).
    fn control(&mut self, input: &ControlInput<'_>) -> Result<Command, SimError>;
}

/// An open-loop sequence of commands, one per step ([`run_sequence`]).
#[derive(Debug, Clone, Copy)]
pub enum Sequence<'a> {
    /// Joint targets (rad) and optionally feed-forward torques (N.m), one of each per step.
    Targets {
        /// The targets of each step.
        targets: &'a [JointVector],
        /// The feed-forward torques of each step (as many as targets).
        feedforward: Option<&'a [JointVector]>,
    },
    /// Motor torques (N.m), one per step.
    Torques(&'a [JointVector]),
}

impl Sequence<'_> {
    /// Steps in the sequence.
    pub fn len(&self) -> usize {
        match self {
            Sequence::Targets { targets, .. } => targets.len(),
            Sequence::Torques(torques) => torques.len(),
        }
    }

    /// Whether the sequence has no step.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Runs `sequence` on `sim` from `initial` (if given; else from where `sim` is), pushing the
/// sensors after each step onto `out` (cleared first): the whole run without a call back,
/// as `mujoco.rollout` does. On an error (a target outside its limits, a divergence) the
/// steps before it stay in `out`.
pub fn run_sequence(
    sim: &mut crate::Simulation,
    initial: Option<&crate::SimState>,
    sequence: &Sequence<'_>,
    out: &mut Vec<Sensors>,
) -> Result<(), SimError> {
    out.clear();
    if let Sequence::Targets {
        targets,
        feedforward: Some(feedforward),
    } = sequence
        && feedforward.len() != targets.len()
    {
        return Err(SimError::Controller(format!(
            "the sequence has {} targets and {} feed-forward torques: one of each per step",
            targets.len(),
            feedforward.len()
        )));
    }
    if let Some(state) = initial {
        sim.set_state(state)?;
    }
    out.reserve(sequence.len());
    for k in 0..sequence.len() {
        let sensors = match sequence {
            Sequence::Targets {
                targets,
                feedforward,
            } => sim.step(&targets[k], feedforward.map(|f| &f[k]))?,
            Sequence::Torques(torques) => sim.step_torques(&torques[k])?,
        };
        out.push(*sensors);
    }
    Ok(())
}

/// The walk's own controller: the gait's joint targets and, with
/// [`WalkConfig::feedforward`], the Newton-Euler torques of the planned joint motion from the
/// sensed base state with the distributor's forces of [`WalkConfig::feedforward_feet`].
pub struct GaitController {
    feet: FeedforwardFeet,
    /// The feed-forward's dynamics and distributor; `None` without feed-forward.
    checks: Option<Checks>,
}

impl GaitController {
    /// The controller of `config` on `robot`.
    pub fn new(robot: &Robot, config: &WalkConfig) -> Result<GaitController, SimError> {
        Ok(GaitController {
            feet: config.feedforward_feet,
            checks: if config.feedforward {
                Some(Checks::new(robot, &config.sim)?)
            } else {
                None
            },
        })
    }
}

impl Controller for GaitController {
    fn control(&mut self, input: &ControlInput<'_>) -> Result<Command, SimError> {
        let Some(checks) = &mut self.checks else {
            return Ok(Command::Targets {
                targets: input.gait.q,
                feedforward: None,
            });
        };
        checks.count_on(input.working);
        if checks.model.robot().total_mass() != input.robot.total_mass() {
            checks.set_robot(input.robot);
        }
        let down = checks.feet_down(input.sensors);
        let feet = match self.feet {
            FeedforwardFeet::Down => down,
            FeedforwardFeet::DownInStance => std::array::from_fn(|i| {
                down[i] && input.gait.phases[i] == hexapod_kin::LegPhase::Stance
            }),
        };
        // The walk's cross-check solved the same request (the working feet down) when it ran:
        // one request, one set of leg Jacobians per step.
        let forces = match input.predicted_forces {
            Some(forces) if feet == down => Some(*forces),
            _ => {
                let mut request = checks.request(input.sensors);
                request.stance = feet;
                checks.predict(&request)
            }
        };
        let feedforward = forces
            .and_then(|f| checks.feedforward(input.sensors, input.gait, &f))
            .unwrap_or_else(JointVector::zeros);
        Ok(Command::Targets {
            targets: input.gait.q,
            feedforward: Some(feedforward),
        })
    }
}

/// The configuration of the dynamic model with the base of `s` and the joint angles `q`.
fn model_configuration(s: &Sensors, q: &JointVector) -> hexapod_dyn::Configuration {
    DynModel::configuration(&s.base_position, &s.base_orientation, q)
}

/// The velocity of the dynamic model with the base motion of `s` (in the base frame) and the
/// joint rates `dq`.
fn model_velocity(s: &Sensors, dq: &JointVector) -> Tangent {
    let (_, mut v) = s.dyn_state();
    v.fixed_rows_mut::<18>(6).copy_from(dq);
    v
}

/// The two cross-checks and the feed-forward, with their workspaces allocated once.
pub(crate) struct Checks {
    model: DynModel,
    data: DynData,
    distributor: ForceDistributor,
    friction: f64,
    ground: Ground,
    /// The legs counted on, and once one has failed, the joints' torque limits (N.m) the
    /// distributor keeps the others within.
    working: [bool; NUM_LEGS],
    torque_limits: Option<[Vector3<f64>; NUM_LEGS]>,
}

impl Checks {
    pub(crate) fn new(robot: &Robot, config: &SimConfig) -> Result<Self, SimError> {
        let model = DynModel::new(robot).with_gravity(Vector3::new(0.0, 0.0, -config.gravity));
        let data = DynData::new(&model);
        let distributor = ForceDistributor::new(DistributorSettings {
            torque_limit_rows: true,
            ..DistributorSettings::default()
        })?;
        Ok(Self {
            model,
            data,
            distributor,
            friction: config.friction,
            ground: Ground::new(&config.terrain)?,
            working: [true; NUM_LEGS],
            torque_limits: None,
        })
    }

    /// Takes the masses of `robot` (the simulation's [`crate::Simulation::loaded_robot`] once
    /// a leg is lost).
    pub(crate) fn set_robot(&mut self, robot: &Robot) {
        self.model = DynModel::new(robot).with_gravity(self.model.gravity());
    }

    /// Counts on the legs of `working` only: the others carry nothing, and with any leg out
    /// the distributor keeps the joints within their stall torques.
    pub(crate) fn count_on(&mut self, working: [bool; NUM_LEGS]) {
        if working != self.working {
            self.working = working;
            self.torque_limits =
                (working != [true; NUM_LEGS]).then(|| joint_effort_limits(self.model.robot()));
        }
    }

    /// The feet of the state `s` that are down, of the legs counted on.
    pub(crate) fn feet_down(&self, s: &Sensors) -> [bool; NUM_LEGS] {
        std::array::from_fn(|i| s.feet[i].in_contact && self.working[i])
    }

    /// The quasi-static request of the state `s` with the feet down of the legs counted on,
    /// the friction cones about the ground's normal under them (their mean).
    pub(crate) fn request(&self, s: &Sensors) -> ForceRequest {
        let robot = self.model.robot();
        let down = self.feet_down(s);
        let normal: Vector3<f64> = (0..NUM_LEGS)
            .filter(|&i| down[i])
            .map(|i| {
                self.ground
                    .normal(s.feet[i].position.x, s.feet[i].position.y)
            })
            .sum();
        let mut request = ForceRequest::quasi_static(
            down,
            s.feet.map(|f| f.position),
            leg_jacobians(robot, &s.q, &s.base_pose()),
            s.com,
            robot.total_mass(),
            self.friction.max(1e-3),
        );
        request.torque_limits = self.torque_limits;
        request.ground_normal = normal.try_normalize(1e-9).unwrap_or_else(Vector3::z);
        request
    }

    /// The distributor's forces for `request`, if it solves it.
    pub(crate) fn predict(&mut self, request: &ForceRequest) -> Option<[Vector3<f64>; NUM_LEGS]> {
        match self.distributor.solve(request) {
            Ok(solution) if solution.is_solved() => Some(solution.forces),
            _ => None,
        }
    }

    /// Newton-Euler joint torques of the step from `before` to `after` (the start state and
    /// the end velocity), with the measured foot forces of `after`.
    pub(crate) fn newton_euler(
        &mut self,
        before: &Sensors,
        after: &Sensors,
        dt: f64,
    ) -> Option<JointVector> {
        let (q, v) = before.dyn_state();
        let (_, v_next) = after.dyn_state();
        // Pinocchio's free-flyer acceleration is the rate of the base-frame components.
        let a: Tangent = (v_next - v) / dt;
        // The ground pushes at the contact point, off the foot sphere's centre where the
        // recursion applies the force: the difference is a moment on the tibia.
        let forces = after.feet.map(|f| f.force());
        let moments = after
            .feet
            .map(|f| (f.contact_point - f.position).cross(&f.force()));
        let tau =
            rnea_with_foot_wrenches(&self.model, &mut self.data, &q, &v, &a, &forces, &moments)
                .ok()?;
        Some(tau.fixed_rows::<18>(NV - 18).into_owned())
    }

    /// Feed-forward torques: the Newton-Euler torques of the planned joint motion from the
    /// measured base state, with the predicted foot forces.
    pub(crate) fn feedforward(
        &mut self,
        s: &Sensors,
        plan: &GaitSample,
        forces: &[Vector3<f64>; NUM_LEGS],
    ) -> Option<JointVector> {
        let q = model_configuration(s, &plan.q);
        let v = model_velocity(s, &plan.dq);
        let mut a = Tangent::zeros();
        a.fixed_rows_mut::<18>(6).copy_from(&plan.ddq);
        let tau = rnea_with_foot_forces(&self.model, &mut self.data, &q, &v, &a, forces).ok()?;
        Some(tau.fixed_rows::<18>(NV - 18).into_owned())
    }
}
