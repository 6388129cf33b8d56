//! The simulation: one API over two engines ([`Engine`]), the servos, and the sensors read
//! after each step.

use hexapod_dyn::{Configuration, DynModel, Tangent};
use hexapod_kin::{Interval, JointVector, LegId, NUM_JOINTS, Robot};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::PhysicsWorld;

use crate::engine::backend::{self, Backend, Build};
use crate::engine::geometry::RobotShapes;
use crate::engine::health::LOST_MASS_FRACTION;
use crate::engine::state::{WarmStart, check_configuration};
use crate::engine::wrench::WorldWrench;
use crate::engine::{
    ActiveWrench, Drive, Fault, FaultKind, Ground, Health, JointHealth, MAX_STEPS, RobotBody,
    Sensors, Servo, SimConfig, SimError, SimState, Wrench, check_duration,
};

/// A base farther than this from the origin (m), or faster than [`ESCAPE_SPEED`], has left the
/// scene.
const ESCAPE_DISTANCE: f64 = 100.0;
/// See [`ESCAPE_DISTANCE`] (m/s).
const ESCAPE_SPEED: f64 = 20.0;

/// The simulated robot and its world: built once from a [`Robot`] and a [`SimConfig`],
/// stepped with joint targets, read through [`Simulation::sensors`]. The same API and the same
/// [`Sensors`] for both engines ([`SimConfig::engine`]); its whole state is a [`SimState`]
/// ([`Simulation::state`], [`Simulation::set_state`]).
pub struct Simulation {
    robot: Robot,
    config: SimConfig,
    shapes: RobotShapes,
    ground: Ground,
    /// The engine's world, behind the engine seam.
    world: Box<dyn Backend>,
    servos: [Servo; NUM_JOINTS],
    /// The joints' and legs' faults, the servos as they leave them, and the robot as the
    /// dynamics see it (a lost leg's links all but massless).
    health: Health,
    effective: [Servo; NUM_JOINTS],
    loaded: Robot,
    /// The configuration [`Simulation::new`] starts from: standing, level, at rest.
    standing: Configuration,
    /// Drives of the step in progress, and the joint state it started from.
    drives: [Drive; NUM_JOINTS],
    start_q: JointVector,
    /// The external wrenches acting, and their world form for the step in progress.
    wrenches: Vec<ActiveWrench>,
    world_wrenches: Vec<(RobotBody, WorldWrench)>,
    steps: u64,
    sensors: Sensors,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("robot", &self.robot.name())
            .field("config", &self.config)
            .field("steps", &self.steps)
            .field("time", &self.sensors.time)
            .finish_non_exhaustive()
    }
}

/// Checks that every joint torque (N.m) of `torques` is a finite number.
fn check_torques(what: &'static str, torques: &JointVector) -> Result<(), SimError> {
    match torques.iter().position(|t| !t.is_finite()) {
        Some(joint) => Err(SimError::BadJointInput {
            what,
            joint,
            value: torques[joint],
            allowed: "a finite number of N.m".into(),
        }),
        None => Ok(()),
    }
}

/// The most external wrenches acting at once.
pub const MAX_WRENCHES: usize = 64;

impl Simulation {
    /// Builds the world with `robot` standing in its standing pose ([`Robot::standing_pose`]),
    /// level above the origin, its feet just clear of the ground, at rest. Checks `config`
    /// first.
    pub fn new(robot: &Robot, config: SimConfig) -> Result<Simulation, SimError> {
        config.validate()?;
        let shapes = RobotShapes::new(robot)?;
        let servos = std::array::from_fn(|j| {
            config
                .servo
                .servo(&robot.legs()[j / 3].joints[j % 3].limits)
        });
        let ground = Ground::new(&config.terrain)?;
        let ground_top = ground.top_within(shapes.reach);
        let standing = DynModel::configuration(
            &Vector3::new(0.0, 0.0, ground_top + shapes.standing_height),
            &UnitQuaternion::identity(),
            &robot.standing_pose(),
        );
        let build = Build {
            robot,
            config: &config,
            shapes: &shapes,
            ground: &ground,
            servos: &servos,
        };
        let world = backend::build(config.engine, &build, &standing, &Tangent::zeros())?;
        let mut sim = Simulation {
            robot: robot.clone(),
            config,
            shapes,
            ground,
            world,
            servos,
            health: Health::default(),
            effective: servos,
            loaded: robot.clone(),
            standing,
            drives: [Drive::Constant { torque: 0.0 }; NUM_JOINTS],
            start_q: robot.standing_pose(),
            wrenches: Vec::with_capacity(MAX_WRENCHES),
            world_wrenches: Vec::with_capacity(MAX_WRENCHES),
            steps: 0,
            sensors: Sensors::default(),
        };
        sim.read_sensors(false);
        Ok(sim)
    }

    /// Puts the world back as [`Simulation::new`] built it: the robot standing at rest above
    /// the origin, time 0, no wrenches.
    pub fn reset(&mut self) {
        let standing = self.standing;
        self.reset_to(&standing, &Tangent::zeros())
            .expect("the standing configuration was simulated at the start");
    }

    /// Starts over at time 0 from the configuration `q` moving with the velocity `v`
    /// (hexapod-dyn's layout, as [`SimState`] has them), without wrenches: any pose, feet on
    /// the ground, in it or in the air (the contacts push a foot in the ground out). Refuses
    /// numbers that are not finite and a quaternion that is not unit (within 1e-6; it is
    /// normalized).
    pub fn reset_to(&mut self, q: &Configuration, v: &Tangent) -> Result<(), SimError> {
        self.start_at(0.0, q, v, &[])
    }

    /// The whole state at this instant (a copy: the world goes on unchanged).
    pub fn state(&self) -> SimState {
        let (q, v) = self.configuration_and_velocity();
        let mut warm = WarmStart {
            origin: Some(std::sync::Arc::new((self.robot.clone(), self.config))),
            q,
            v,
            native: None,
            rapier: None,
        };
        self.world.save(&mut warm);
        SimState {
            time: self.time(),
            q,
            v,
            wrenches: self.wrenches.clone(),
            sensors: self.sensors,
            health: self.health,
            warm: Some(warm),
        }
    }

    /// Puts the world in `state`. A state from [`Simulation::state`] on this engine continues
    /// bit-identically: the same steps from it give the same sensors. Otherwise (a state
    /// edited, deserialized or from the other engine) the world starts cold from its `q` and
    /// `v` at its time, as [`Simulation::reset_to`] does, and the sensors are read afresh.
    /// Refuses what `reset_to` refuses, a negative or non-finite time and a bad wrench, and
    /// leaves the world as it was.
    pub fn set_state(&mut self, state: &SimState) -> Result<(), SimError> {
        state.validate()?;
        let warm = state
            .warm
            .as_ref()
            .filter(|warm| warm.q == state.q && warm.v == state.v)
            .filter(|warm| {
                // A warm start is this simulation's robot's and settings' (a deserialized
                // native one, without its origin, is taken as it says).
                warm.origin
                    .as_ref()
                    .is_none_or(|origin| origin.1 == self.config && origin.0 == self.robot)
            });
        if !warm.is_some_and(|warm| self.world.restore(warm)) {
            self.start_at(state.time, &state.q, &state.v, &state.wrenches)?;
            return self.set_health(state.health);
        }
        self.set_health(state.health)?;
        self.wrenches.clear();
        self.wrenches.extend_from_slice(&state.wrenches);
        self.steps = (state.time / self.config.time_step).round() as u64;
        self.sensors = state.sensors;
        Ok(())
    }

    /// The world at `time` (s) in the configuration `q` with the velocity `v`, cold, with
    /// `wrenches` acting (checked by the caller: at most [`MAX_WRENCHES`]).
    fn start_at(
        &mut self,
        time: f64,
        q: &Configuration,
        v: &Tangent,
        wrenches: &[ActiveWrench],
    ) -> Result<(), SimError> {
        check_configuration(q, v)?;
        let mut q = *q;
        let unit = q.fixed_rows::<4>(3).normalize();
        q.fixed_rows_mut::<4>(3).copy_from(&unit);
        let build = Build {
            robot: &self.robot,
            config: &self.config,
            shapes: &self.shapes,
            ground: &self.ground,
            servos: &self.servos,
        };
        self.world.restart(&build, &q, v)?;
        self.set_health(Health::default())?;
        self.wrenches.clear();
        self.wrenches.extend_from_slice(wrenches);
        self.steps = (time / self.config.time_step).round() as u64;
        self.drives = [Drive::Constant { torque: 0.0 }; NUM_JOINTS];
        self.read_sensors(false);
        Ok(())
    }

    /// The configuration and velocity (hexapod-dyn's layout) of the sensed state: the base's
    /// pose and twist (in the base frame) and the joints'.
    fn configuration_and_velocity(&self) -> (Configuration, Tangent) {
        self.world.configuration_and_velocity(&self.sensors)
    }

    /// Applies `wrench` for `duration` s (rounded to whole steps) from the next step on: in
    /// each of those steps, the force and torque act on the body as a constant over the step,
    /// so the impulse is `force x steps x time_step`. At most [`MAX_WRENCHES`] act at once.
    pub fn apply_wrench(&mut self, wrench: Wrench, duration: f64) -> Result<(), SimError> {
        wrench.validate()?;
        check_duration("wrench duration", duration, Interval::NON_NEGATIVE)?;
        if self.wrenches.len() >= MAX_WRENCHES {
            return Err(SimError::TooManyWrenches { max: MAX_WRENCHES });
        }
        let steps_left = (duration / self.config.time_step).round();
        if steps_left >= 1.0 {
            self.wrenches.push(ActiveWrench {
                wrench,
                steps_left: steps_left.min(u64::MAX as f64) as u64,
            });
        }
        Ok(())
    }

    /// Makes `fault` happen now, from the next step on ([`crate::engine::health`]): a servo limp,
    /// stuck at its present angle, or weak, or a whole leg lost. A joint's new fault replaces
    /// the one it had; a lost leg stays lost. Refuses a fault that cannot happen
    /// ([`Fault::validate`]), leaving the world as it was.
    pub fn apply_fault(&mut self, fault: &Fault) -> Result<(), SimError> {
        fault.validate()?;
        let mut health = self.health;
        let i = fault.leg.index();
        for j in fault.joints() {
            if health.lost[i] {
                break;
            }
            health.joints[j] = match fault.kind {
                FaultKind::Limp => JointHealth::Limp,
                FaultKind::Stuck | FaultKind::Lost => JointHealth::Stuck {
                    angle: self.sensors.q[j],
                },
                FaultKind::Weak { fraction } => JointHealth::Weak { fraction },
            };
        }
        if fault.kind == FaultKind::Lost {
            health.lost[i] = true;
        }
        self.set_health(health)
    }

    /// The robot as the dynamics see it now: [`Simulation::robot`] with each lost leg's links at
    /// [`crate::engine::health::LOST_MASS_FRACTION`] of their mass.
    pub fn loaded_robot(&self) -> &Robot {
        &self.loaded
    }

    /// The joints' and legs' faults ([`Simulation::apply_fault`]).
    pub fn health(&self) -> &Health {
        &self.health
    }

    /// Puts the servos and the world in `health`.
    fn set_health(&mut self, health: Health) -> Result<(), SimError> {
        health.validate()?;
        let lost_changed = health.lost != self.health.lost;
        if lost_changed {
            // The robot's mass as the dynamics see it: a lost leg's links all but massless.
            let mut robot = self.robot.clone();
            for leg in LegId::ALL.into_iter().filter(|l| health.lost[l.index()]) {
                for link in &self.robot.leg(leg).links {
                    robot = robot
                        .with_link_mass(&link.name, link.inertial.mass * LOST_MASS_FRACTION)?;
                }
            }
            self.loaded = robot;
        }
        self.health = health;
        self.effective = health.servos(&self.servos);
        self.world
            .set_health(&self.loaded, &health.lost, lost_changed, &self.effective);
        Ok(())
    }

    /// The external wrenches acting, and the steps each still acts for.
    pub fn wrenches(&self) -> &[ActiveWrench] {
        &self.wrenches
    }

    /// The sum of the external forces acting in the next step (N, world axes).
    pub fn external_force(&self) -> Vector3<f64> {
        self.wrenches
            .iter()
            .filter(|active| active.steps_left > 0)
            .map(|active| {
                active
                    .wrench
                    .in_world(&self.body_pose(active.wrench.body))
                    .force
            })
            .sum()
    }

    /// World pose of `body` at the end of the last step.
    pub fn body_pose(&self, body: RobotBody) -> Isometry3<f64> {
        match body {
            RobotBody::Base => Isometry3::from_parts(
                self.sensors.base_position.into(),
                self.sensors.base_orientation,
            ),
            RobotBody::Link { leg, link } => self.link_pose(leg, link),
        }
    }

    /// The robot simulated.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The ground the robot walks on.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// The configuration the world was built with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The sensors after the last step (at rest before the first).
    pub fn sensors(&self) -> &Sensors {
        &self.sensors
    }

    /// Steps done.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.sensors.time
    }

    /// Each joint's servo as built (what a fault leaves of it: [`Simulation::health`]).
    pub fn servos(&self) -> &[Servo; NUM_JOINTS] {
        &self.servos
    }

    /// The Rapier world, for inspection (bodies, colliders, contacts); `None` on the native
    /// engine.
    pub fn physics(&self) -> Option<&PhysicsWorld> {
        self.world.physics()
    }

    /// The configuration in hexapod-dyn's layout (`nq` 25: base position, quaternion x y z w,
    /// 18 joint angles) on the native engine, whose state it is; `None` on Rapier.
    pub fn native_configuration(&self) -> Option<&hexapod_dyn::Configuration> {
        self.world.native_configuration()
    }

    /// Newton iterations of the last step's contact solve on the native engine (0 without
    /// contacts); `None` on Rapier.
    pub fn contact_iterations(&self) -> Option<usize> {
        self.world.contact_iterations()
    }

    /// The largest gap (m) between the two sides of a joint: zero for reduced coordinates
    /// (the native engine, Rapier's multibody joints), the constraint solver's error for
    /// Rapier's impulse hips ([`crate::engine::Articulation::LegMultibodies`]).
    pub fn joint_error(&self) -> f64 {
        self.world.joint_error()
    }

    /// World pose of link `k` (0 coxa, 1 femur, 2 tibia) of `leg`.
    pub fn link_pose(&self, leg: LegId, k: usize) -> Isometry3<f64> {
        self.world.link_pose(leg, k)
    }

    /// Advances one time step with the servos driving towards `targets` (rad, leg-major),
    /// adding `feedforward` torques (N.m) to their duty if given. Targets must lie within the
    /// joints' URDF limits. On success the sensors hold the state at the end of the step.
    pub fn step(
        &mut self,
        targets: &JointVector,
        feedforward: Option<&JointVector>,
    ) -> Result<&Sensors, SimError> {
        for (joint, &target) in targets.iter().enumerate() {
            let limits = &self.robot.legs()[joint / 3].joints[joint % 3].limits;
            if !limits.contains(target) {
                return Err(SimError::BadJointInput {
                    what: "target",
                    joint,
                    value: target,
                    allowed: format!("within [{}, {}] rad", limits.lower, limits.upper),
                });
            }
        }
        if let Some(ff) = feedforward {
            check_torques("feed-forward torque", ff)?;
        }

        self.advance(|j, servo, in_multibody, q, rate| {
            let ff = feedforward.map_or(0.0, |f| f[j]);
            if in_multibody {
                servo.drive(q, targets[j], ff)
            } else {
                servo.explicit(q, rate, targets[j], ff)
            }
        })
    }

    /// Advances one time step with each servo's motor commanded to a torque (N.m, leg-major)
    /// instead of a position: its duty is `torque / tau_stall`, clamped to full duty, so the
    /// joint receives that torque less the motor's back-EMF damping (see [`crate::engine::servo`]),
    /// which the sensors report.
    pub fn step_torques(&mut self, torques: &JointVector) -> Result<&Sensors, SimError> {
        check_torques("torque", torques)?;
        self.advance(|j, servo, in_multibody, _, rate| {
            let torque = torques[j].clamp(-servo.stall_torque, servo.stall_torque);
            if in_multibody {
                Drive::Constant { torque }
            } else {
                Drive::Explicit {
                    torque: torque - servo.damping * rate,
                }
            }
        })
    }

    /// One step with each joint driven by `drive_of(joint, servo, integrated implicitly,
    /// angle, rate)`.
    fn advance(
        &mut self,
        drive_of: impl Fn(usize, &Servo, bool, f64, f64) -> Drive,
    ) -> Result<&Sensors, SimError> {
        self.start_q = self.sensors.q;
        self.world_wrenches.clear();
        for k in 0..self.wrenches.len() {
            let ActiveWrench { wrench, steps_left } = self.wrenches[k];
            if steps_left > 0 {
                let world = wrench.in_world(&self.body_pose(wrench.body));
                self.world_wrenches.push((wrench.body, world));
            }
        }
        for active in &mut self.wrenches {
            active.steps_left = active.steps_left.saturating_sub(1);
        }
        self.wrenches.retain(|active| active.steps_left > 0);
        for j in 0..NUM_JOINTS {
            let implicit = self.world.is_implicit(j);
            let (q, rate) = (self.sensors.q[j], self.sensors.dq[j]);
            let servo = &self.effective[j];
            self.drives[j] = self
                .health
                .drive(j, &self.servos[j], implicit, q, rate, || {
                    drive_of(j, servo, implicit, q, rate)
                });
        }
        let stepped = self
            .world
            .step(&self.drives, &self.effective, &self.world_wrenches);
        self.steps += 1;
        if let Err(reason) = stepped {
            return Err(SimError::Diverged {
                step: self.steps,
                time: self.steps as f64 * self.config.time_step,
                reason,
            });
        }
        self.read_sensors(true);
        self.check_divergence()?;
        Ok(&self.sensors)
    }

    /// Runs `duration` s (rounded to whole steps) holding `targets`.
    pub fn hold(&mut self, targets: &JointVector, duration: f64) -> Result<&Sensors, SimError> {
        let longest = MAX_STEPS as f64 * self.config.time_step;
        check_duration("duration", duration, Interval::closed(0.0, longest))?;
        let steps = (duration / self.config.time_step).round() as u64;
        for _ in 0..steps {
            self.step(targets, None)?;
        }
        Ok(&self.sensors)
    }

    fn check_divergence(&self) -> Result<(), SimError> {
        let s = &self.sensors;
        let finite = s.q.iter().chain(s.dq.iter()).all(|x| x.is_finite())
            && s.base_position.iter().all(|x| x.is_finite())
            && s.base_linear_velocity.iter().all(|x| x.is_finite());
        let reason = if !finite {
            Some("a joint or base state is not finite".to_string())
        } else if s.base_position.norm() > ESCAPE_DISTANCE {
            Some(format!(
                "the base is {:.1} m from the origin",
                s.base_position.norm()
            ))
        } else if s.base_linear_velocity.norm() > ESCAPE_SPEED {
            Some(format!(
                "the base moves at {:.1} m/s",
                s.base_linear_velocity.norm()
            ))
        } else {
            None
        };
        match reason {
            Some(reason) => Err(SimError::Diverged {
                step: self.steps,
                time: s.time,
                reason,
            }),
            None => Ok(()),
        }
    }

    /// Fills the sensors from the world; with `after_step`, also the applied torques and the
    /// contact forces of the step just taken.
    fn read_sensors(&mut self, after_step: bool) {
        let dt = self.config.time_step;
        let s = &mut self.sensors;
        self.world.read_sensors(s, after_step, dt, &self.loaded);
        for j in 0..NUM_JOINTS {
            s.torque[j] = if after_step {
                // The implicit spring and damper act at the end-of-step rate: both engines
                // answer contact impulses with the same augmented mass.
                self.effective[j].applied_torque(self.drives[j], self.start_q[j], s.dq[j], dt)
            } else {
                0.0
            };
        }
        s.time = self.steps as f64 * dt;
    }
}
