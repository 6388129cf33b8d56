//! The simulation: one API over two engines ([`Engine`]), the servos, and the sensors read
//! after each step.

use hexapod_kin::{JointVector, LegId, NUM_JOINTS, NUM_LEGS, Robot};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::PhysicsWorld;

use crate::config::{Engine, SimConfig, SimError};
use crate::geometry::RobotShapes;
use crate::native::NativeWorld;
use crate::rapier::RapierWorld;
use crate::servo::{Drive, Servo};

/// A base farther than this from the origin (m), or faster than [`ESCAPE_SPEED`], has left the
/// scene.
const ESCAPE_DISTANCE: f64 = 100.0;
/// See [`ESCAPE_DISTANCE`] (m/s).
const ESCAPE_SPEED: f64 = 20.0;

/// One foot's contact with the ground over the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootContact {
    /// Whether the foot touched the ground (a contact point carried a normal impulse).
    pub in_contact: bool,
    /// Normal part of the ground's force on the foot (N, world frame): the contact impulses
    /// along the contact normal over the step, divided by the step.
    pub normal_force: Vector3<f64>,
    /// Friction part of the ground's force on the foot (N, world frame), likewise.
    pub friction_force: Vector3<f64>,
    /// Centre of the foot sphere (m, world frame) at the end of the step.
    pub position: Vector3<f64>,
    /// Where the ground force acts (m, world frame): the contact points on the foot weighted
    /// by their normal impulses; the foot centre when not in contact.
    pub contact_point: Vector3<f64>,
}

impl FootContact {
    /// The whole ground force on the foot (N, world frame).
    pub fn force(&self) -> Vector3<f64> {
        self.normal_force + self.friction_force
    }
}

/// What the sensors read after a step. Joint vectors are leg-major (coxa, femur, tibia of
/// leg 1, then leg 2, ...; legs in [`LegId::ALL`] order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Simulated time (s) at the end of the step.
    pub time: f64,
    /// Joint angles (rad).
    pub q: JointVector,
    /// Joint rates (rad/s).
    pub dq: JointVector,
    /// The torque each servo applied to its joint over the step (N.m): the servo law as the
    /// multibody integrated it (see [`crate::servo`]).
    pub torque: JointVector,
    /// Each foot's contact, in [`LegId::ALL`] order.
    pub feet: [FootContact; NUM_LEGS],
    /// Position of the base frame's origin (m, world frame).
    pub base_position: Vector3<f64>,
    /// Orientation of the base (base to world).
    pub base_orientation: UnitQuaternion<f64>,
    /// Velocity of the base frame's origin (m/s, world frame).
    pub base_linear_velocity: Vector3<f64>,
    /// Angular velocity of the base (rad/s, world frame).
    pub base_angular_velocity: Vector3<f64>,
    /// Centre of mass of the whole robot (m, world frame).
    pub com: Vector3<f64>,
}

impl Default for Sensors {
    fn default() -> Self {
        Self {
            time: 0.0,
            q: JointVector::zeros(),
            dq: JointVector::zeros(),
            torque: JointVector::zeros(),
            feet: [FootContact::default(); NUM_LEGS],
            base_position: Vector3::zeros(),
            base_orientation: UnitQuaternion::identity(),
            base_linear_velocity: Vector3::zeros(),
            base_angular_velocity: Vector3::zeros(),
            com: Vector3::zeros(),
        }
    }
}

impl Sensors {
    /// The base's pose (world frame).
    pub fn base_pose(&self) -> hexapod_kin::BodyPose {
        hexapod_kin::BodyPose {
            position: self.base_position,
            rotation: self.base_orientation,
        }
    }

    /// Sum of the feet's normal forces along world z (N).
    pub fn total_normal_force(&self) -> f64 {
        self.feet.iter().map(|f| f.normal_force.z).sum()
    }

    /// Which feet touch the ground, in [`LegId::ALL`] order.
    pub fn contacts(&self) -> [bool; NUM_LEGS] {
        self.feet.map(|f| f.in_contact)
    }
}

/// The engine's world inside a [`Simulation`] (boxed: the two differ in size).
enum World {
    Rapier(Box<RapierWorld>),
    Native(Box<NativeWorld>),
}

/// The simulated robot and its world: built once from a [`Robot`] and a [`SimConfig`],
/// stepped with joint targets, read through [`Simulation::sensors`]. The same API and the same
/// [`Sensors`] for both engines ([`SimConfig::engine`]).
pub struct Simulation {
    robot: Robot,
    config: SimConfig,
    world: World,
    servos: [Servo; NUM_JOINTS],
    /// Drives of the step in progress, and the joint state it started from.
    drives: [Drive; NUM_JOINTS],
    start_q: JointVector,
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

impl Simulation {
    /// Builds the world with `robot` standing in its standing pose ([`Robot::standing_pose`]),
    /// level above the origin, its feet just clear of the ground, at rest. Checks `config`
    /// first.
    pub fn new(robot: &Robot, config: SimConfig) -> Result<Simulation, SimError> {
        config.validate()?;
        let urdf = urdf_rs::read_from_string(robot.urdf())
            .map_err(|e| SimError::Geometry(format!("the robot's URDF: {e}")))?;
        let shapes = RobotShapes::new(robot, &urdf)?;
        let servos = std::array::from_fn(|j| {
            config
                .servo
                .servo(&robot.legs()[j / 3].joints[j % 3].limits)
        });
        let world = match config.engine {
            Engine::Rapier => World::Rapier(Box::new(RapierWorld::new(
                robot, &config, &shapes, &servos,
            )?)),
            Engine::Native => World::Native(Box::new(NativeWorld::new(robot, &config, &shapes)?)),
        };
        let mut sim = Simulation {
            robot: robot.clone(),
            config,
            world,
            servos,
            drives: [Drive::Constant { torque: 0.0 }; NUM_JOINTS],
            start_q: robot.standing_pose(),
            steps: 0,
            sensors: Sensors::default(),
        };
        sim.read_sensors(false);
        Ok(sim)
    }

    /// Puts the world back as [`Simulation::new`] built it: the robot standing at rest above
    /// the origin, time 0.
    pub fn reset(&mut self) {
        *self = Simulation::new(&self.robot, self.config)
            .expect("a simulation rebuilds from the robot and configuration it was built from");
    }

    /// The robot simulated.
    pub fn robot(&self) -> &Robot {
        &self.robot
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

    /// Each joint's servo.
    pub fn servos(&self) -> &[Servo; NUM_JOINTS] {
        &self.servos
    }

    /// The Rapier world, for inspection (bodies, colliders, contacts); `None` on the native
    /// engine.
    pub fn physics(&self) -> Option<&PhysicsWorld> {
        match &self.world {
            World::Rapier(w) => Some(w.physics()),
            World::Native(_) => None,
        }
    }

    /// The configuration in hexapod-dyn's layout (`nq` 25: base position, quaternion x y z w,
    /// 18 joint angles) on the native engine, whose state it is; `None` on Rapier.
    pub fn native_configuration(&self) -> Option<&hexapod_dyn::Configuration> {
        match &self.world {
            World::Rapier(_) => None,
            World::Native(w) => Some(w.configuration()),
        }
    }

    /// Newton iterations of the last step's contact solve on the native engine (0 without
    /// contacts); `None` on Rapier.
    pub fn contact_iterations(&self) -> Option<usize> {
        match &self.world {
            World::Rapier(_) => None,
            World::Native(w) => Some(w.solver_iterations()),
        }
    }

    /// The largest gap (m) between the two sides of a joint: zero for reduced coordinates
    /// (the native engine, Rapier's multibody joints), the constraint solver's error for
    /// Rapier's impulse hips ([`crate::Articulation::LegMultibodies`]).
    pub fn joint_error(&self) -> f64 {
        match &self.world {
            World::Rapier(w) => w.joint_error(),
            World::Native(_) => 0.0,
        }
    }

    /// World pose of link `k` (0 coxa, 1 femur, 2 tibia) of `leg`.
    pub fn link_pose(&self, leg: LegId, k: usize) -> Isometry3<f64> {
        match &self.world {
            World::Rapier(w) => w.link_pose(leg, k),
            World::Native(w) => w.link_pose(leg, k),
        }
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
    /// joint receives that torque less the motor's back-EMF damping (see [`crate::servo`]),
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
        for j in 0..NUM_JOINTS {
            let implicit = match &self.world {
                World::Rapier(w) => w.is_implicit(j),
                World::Native(_) => true,
            };
            self.drives[j] = drive_of(
                j,
                &self.servos[j],
                implicit,
                self.sensors.q[j],
                self.sensors.dq[j],
            );
        }
        let stepped = match &mut self.world {
            World::Rapier(w) => {
                w.step(&self.drives);
                Ok(())
            }
            World::Native(w) => w.step(&self.drives, &self.servos),
        };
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
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SimError::BadDuration {
                name: "duration",
                value: duration,
            });
        }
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
        match &self.world {
            World::Rapier(w) => {
                w.read_sensors(s, after_step, dt);
                // From the model at the sensed pose (Rapier has the bodies' mass properties
                // only once it has stepped).
                s.com = hexapod_dyn::robot_com(&self.robot, &s.q, &s.base_pose());
            }
            World::Native(w) => w.read_sensors(s, after_step),
        }
        for j in 0..NUM_JOINTS {
            s.torque[j] = if after_step {
                // The implicit spring and damper act at the end-of-step rate: both engines
                // answer contact impulses with the same augmented mass.
                self.servos[j].applied_torque(self.drives[j], self.start_q[j], s.dq[j], dt)
            } else {
                0.0
            };
        }
        s.time = self.steps as f64 * dt;
    }
}
