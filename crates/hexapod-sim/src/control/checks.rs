//! The walk's two cross-checks (the force distributor's prediction of the ground forces, the
//! Newton-Euler torques of the measured motion) and the feed-forward torques, with their
//! workspaces allocated once.

use hexapod_dyn::{
    DistributorSettings, DynData, DynModel, ForceDistributor, ForceRequest, NV, Tangent,
    joint_effort_limits, leg_jacobians, rnea_with_foot_forces, rnea_with_foot_wrenches,
};
use hexapod_kin::{GaitSample, JointVector, NUM_LEGS, Robot};
use nalgebra::Vector3;

use crate::engine::{Ground, Sensors, SimConfig, SimError};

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

    /// The robot whose masses the checks use.
    pub(crate) fn robot(&self) -> &Robot {
        self.model.robot()
    }

    /// Takes the masses of `robot` (the simulation's [`crate::engine::Simulation::loaded_robot`] once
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
