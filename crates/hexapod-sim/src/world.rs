//! The Rapier world: the robot as one reduced-coordinate multibody (free base plus 18 revolute
//! joints) built from the URDF, the ground, the servos, and the sensors read after each step.

use hexapod_kin::{JointVector, LegId, NUM_JOINTS, NUM_LEGS, Robot};
use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::parry::utils::Array2;
use rapier3d_f64::prelude::*;

use crate::config::{Articulation, SimConfig, SimError, Terrain};
use crate::servo::{Drive, Servo};

/// Collision group of the ground.
const GROUND: Group = Group::GROUP_1;
/// Collision group of the feet.
const FEET: Group = Group::GROUP_2;
/// Collision group of the body.
const BODY: Group = Group::GROUP_3;
/// The spatial axis of a revolute multibody joint's coordinate (angular x of its frames).
const REVOLUTE_AXIS: usize = 3;
/// Clearance (m) between the feet and the ground when the robot is placed.
const PLACEMENT_CLEARANCE: f64 = 1e-4;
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

/// Where a joint lives in the Rapier world.
#[derive(Debug, Clone, Copy)]
enum JointKind {
    /// A multibody joint: its multibody, link id and index in the generalized velocity.
    Reduced {
        multibody: MultibodyIndex,
        link: usize,
        dof: usize,
    },
    /// An impulse joint between two rigid bodies.
    Impulse,
}

/// One revolute joint of the robot in the Rapier world.
#[derive(Debug, Clone, Copy)]
struct SimJoint {
    kind: JointKind,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// The joint frame in the parent (x along the axis) and in the child.
    frame1: Pose,
    frame2: Pose,
    /// The axis in the child link frame.
    axis: Vector,
}

impl SimJoint {
    /// Angle (rad) and rate (rad/s) of an impulse joint, from its bodies' poses and
    /// velocities: the turn about x between its two frames.
    fn impulse_state(&self, bodies: &RigidBodySet) -> (f64, f64) {
        let (parent, child) = (&bodies[self.parent], &bodies[self.child]);
        let relative = (*parent.position() * self.frame1).rotation.inverse()
            * (*child.position() * self.frame2).rotation;
        let angle = 2.0 * relative.x.atan2(relative.w);
        let axis = *child.rotation() * self.axis;
        (
            (angle + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI,
            axis.dot(child.angvel() - parent.angvel()),
        )
    }
}

/// The simulated robot and its world: built once from a [`Robot`] and a [`SimConfig`],
/// stepped with joint targets, read through [`Simulation::sensors`].
pub struct Simulation {
    robot: Robot,
    config: SimConfig,
    world: PhysicsWorld,
    base: RigidBodyHandle,
    /// The joints, leg-major.
    joints: [SimJoint; NUM_JOINTS],
    ground: ColliderHandle,
    feet: [ColliderHandle; NUM_LEGS],
    servos: [Servo; NUM_JOINTS],
    /// Drives of the step in progress, and the joint state it started from.
    drives: [Drive; NUM_JOINTS],
    start_q: JointVector,
    start_dq: JointVector,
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

fn to_vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn from_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        to_vec(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn from_rotation(r: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z))
}

fn to_matrix(m: &Matrix3<f64>) -> Matrix {
    Matrix::from_cols(
        Vector::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
        Vector::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
        Vector::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
    )
}

fn mass_properties(inertial: &hexapod_kin::Inertial) -> MassProperties {
    MassProperties::with_inertia_matrix(
        to_vec(&inertial.com),
        inertial.mass,
        to_matrix(&inertial.inertia),
    )
}

/// The collision shapes of `link` in the URDF, with their poses in the link frame.
fn link_shapes(urdf: &urdf_rs::Robot, link: &str) -> Result<Vec<(Pose, SharedShape)>, SimError> {
    let Some(link) = urdf.links.iter().find(|l| l.name == link) else {
        return Err(SimError::Geometry(format!("no link '{link}' in the URDF")));
    };
    link.collision
        .iter()
        .map(|c| {
            let [x, y, z] = *c.origin.xyz;
            let [roll, pitch, yaw] = *c.origin.rpy;
            let pose = to_pose(&Isometry3::new(
                Vector3::new(x, y, z),
                nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw).scaled_axis(),
            ));
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
                }
                urdf_rs::Geometry::Sphere { radius } => SharedShape::ball(*radius),
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    // URDF cylinders run along z, parry's along y.
                    let along_z =
                        Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
                    return Ok((pose * along_z, SharedShape::cylinder(length / 2.0, *radius)));
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    let along_z =
                        Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
                    return Ok((
                        pose * along_z,
                        SharedShape::capsule_y(length / 2.0, *radius),
                    ));
                }
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    return Err(SimError::Geometry(format!(
                        "link '{}': mesh collision geometry ({filename}) is not supported; \
                         use boxes, spheres, cylinders or capsules",
                        link.name
                    )));
                }
            };
            Ok((pose, shape))
        })
        .collect()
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

/// A small, fixed pseudo-random generator (SplitMix64) for the terrain's heights: the same
/// seed gives the same ground on every platform.
fn split_mix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The ground collider of `terrain`, and the highest ground (m) under a disc of `radius`
/// about the origin, where the robot is placed.
fn ground_collider(
    terrain: &Terrain,
    friction: f64,
    restitution: f64,
    radius: f64,
) -> (Collider, f64) {
    let (builder, top) = match *terrain {
        Terrain::Flat => (ColliderBuilder::new(SharedShape::halfspace(Vector::Z)), 0.0),
        Terrain::Slope { angle } => (
            ColliderBuilder::new(SharedShape::halfspace(Vector::new(
                -angle.sin(),
                0.0,
                angle.cos(),
            ))),
            radius * angle.abs().tan(),
        ),
        Terrain::Rough {
            amplitude,
            cell,
            size,
            seed,
        } => {
            let n = (size / cell).round() as usize + 1;
            let mut state = seed;
            let heights: Vec<f64> = (0..n * n)
                .map(|_| amplitude * (2.0 * split_mix(&mut state) - 1.0))
                .collect();
            let side = (n - 1) as f64 * cell;
            // Parry's heightfields are y-up: turn y into world z.
            let y_up_to_z_up =
                Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
            (
                ColliderBuilder::new(SharedShape::heightfield(
                    Array2::new(n, n, heights),
                    Vector::new(side, 1.0, side),
                ))
                .position(y_up_to_z_up),
                amplitude,
            )
        }
    };
    let collider = builder
        .friction(friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(restitution)
        .restitution_combine_rule(CoefficientCombineRule::Min)
        .collision_groups(InteractionGroups::new(
            GROUND,
            FEET | BODY,
            InteractionTestMode::And,
        ))
        .build();
    (collider, top)
}

impl Simulation {
    /// Builds the world with `robot` standing in its standing pose ([`Robot::standing_pose`]),
    /// level above the origin, its feet just clear of the ground, at rest. Checks `config`
    /// first.
    pub fn new(robot: &Robot, config: SimConfig) -> Result<Simulation, SimError> {
        config.validate()?;
        let urdf = urdf_rs::read_from_string(robot.urdf())
            .map_err(|e| SimError::Geometry(format!("the robot's URDF: {e}")))?;
        let q0 = robot.standing_pose();
        let feet_body = robot.feet_positions(&q0, hexapod_kin::Frame::Body);
        let reach = feet_body.iter().map(|f| f.xy().norm()).fold(0.0, f64::max);

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -config.gravity);
        let params = &mut world.integration_parameters;
        params.dt = config.time_step;
        params.num_solver_iterations = 1;
        params.num_internal_pgs_iterations = config.solver_iterations;
        // The stabilization pass made the standing robot's contact forces alternate between
        // 70 % and 130 % of its share from one step to the next (BENCHMARKS.md).
        params.num_internal_stabilization_iterations = 0;

        let (ground_collider, ground_top) =
            ground_collider(&config.terrain, config.friction, config.restitution, reach);
        let ground_body = world.bodies.insert(RigidBodyBuilder::fixed());
        let ground =
            world
                .colliders
                .insert_with_parent(ground_collider, ground_body, &mut world.bodies);

        // Feet: the foot link's collision spheres, fixed on the tibia.
        let mut foot_shapes = Vec::with_capacity(NUM_LEGS);
        let mut lowest_foot = f64::INFINITY;
        for leg in robot.legs() {
            let shapes = link_shapes(&urdf, &leg.foot_name)?;
            let [(pose, shape)] = <[_; 1]>::try_from(shapes).map_err(|shapes| {
                SimError::Geometry(format!(
                    "foot link '{}' has {} collision shapes; one is needed",
                    leg.foot_name,
                    shapes.len()
                ))
            })?;
            let aabb = shape.compute_aabb(&pose);
            lowest_foot = lowest_foot.min(feet_body[leg.id.index()].z + aabb.mins.z);
            foot_shapes.push((to_pose(&leg.foot_origin) * pose, shape));
        }
        let base_height = ground_top - lowest_foot + PLACEMENT_CLEARANCE;
        let base_pose = Isometry3::translation(0.0, 0.0, base_height);

        let base = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(to_pose(&base_pose))
                .additional_mass_properties(mass_properties(&robot.base().inertial))
                .can_sleep(false),
        );
        for (pose, shape) in link_shapes(&urdf, &robot.base().name)? {
            world.colliders.insert_with_parent(
                ColliderBuilder::new(shape)
                    .position(pose)
                    .density(0.0)
                    .friction(config.friction)
                    .collision_groups(InteractionGroups::new(
                        BODY,
                        GROUND,
                        InteractionTestMode::And,
                    )),
                base,
                &mut world.bodies,
            );
        }

        let servo_model = config.servo;
        let mut servos = [servo_model.servo(&robot.legs()[0].joints[0].limits); NUM_JOINTS];
        let mut feet = [ground; NUM_LEGS];
        let mut joints = Vec::with_capacity(NUM_JOINTS);
        let mut on_impulse_joints = [false; NUM_JOINTS];
        for (leg, foot_shape) in robot.legs().iter().zip(foot_shapes) {
            let i = leg.id.index();
            let q = q0.fixed_rows::<3>(3 * i).into_owned();
            let frames = leg.link_frames(&q);
            let mut parent = base;
            for k in 0..3 {
                let joint = &leg.joints[k];
                let link = world.bodies.insert(
                    RigidBodyBuilder::dynamic()
                        .pose(to_pose(&(base_pose * frames[k])))
                        .additional_mass_properties(mass_properties(&leg.links[k].inertial))
                        .can_sleep(false),
                );
                // Rapier turns a revolute joint about the x axis of its frames: align x with
                // the URDF axis in both, the parent's frame placed by the joint's origin.
                let axis = to_vec(&joint.axis);
                let axis_frame = Pose::from_rotation(Rotation::from_rotation_arc(Vector::X, axis));
                let frame1 = to_pose(&joint.origin) * axis_frame;
                let generic = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(frame1)
                    .local_frame2(axis_frame)
                    .contacts_enabled(false)
                    .build();
                let on_impulse_hip = k == 0 && config.articulation == Articulation::LegMultibodies;
                if on_impulse_hip {
                    on_impulse_joints[3 * i + k] = true;
                    world.impulse_joints.insert(parent, link, generic, true);
                } else {
                    world
                        .multibody_joints
                        .insert(parent, link, generic, true)
                        .ok_or_else(|| {
                            SimError::Geometry(format!("joint '{}' closes a loop", joint.name))
                        })?;
                }
                joints.push(SimJoint {
                    kind: JointKind::Impulse,
                    parent,
                    child: link,
                    frame1,
                    frame2: axis_frame,
                    axis,
                });
                servos[3 * i + k] = servo_model.servo(&joint.limits);
                parent = link;
            }
            let (pose, shape) = foot_shape;
            feet[i] = world.colliders.insert_with_parent(
                ColliderBuilder::new(shape)
                    .position(pose)
                    .density(0.0)
                    .friction(config.friction)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .restitution(config.restitution)
                    .restitution_combine_rule(CoefficientCombineRule::Min)
                    .collision_groups(InteractionGroups::new(
                        FEET,
                        GROUND,
                        InteractionTestMode::And,
                    )),
                parent,
                &mut world.bodies,
            );
        }
        let mut joints: [SimJoint; NUM_JOINTS] = joints
            .try_into()
            .map_err(|_| SimError::Geometry("the robot does not have 18 joints".into()))?;

        // Multibody joints: where they are, the standing pose, and the servos' damping and
        // armature; the roots' free joints take the bodies' poses.
        let mut multibodies: Vec<MultibodyIndex> = Vec::new();
        for (j, joint) in joints.iter_mut().enumerate() {
            if on_impulse_joints[j] {
                continue;
            }
            let Some(id) = world.multibody_joints.rigid_body_link(joint.child).copied() else {
                return Err(SimError::Geometry(
                    "a leg link is not in a multibody".into(),
                ));
            };
            let mb = world
                .multibody_joints
                .get_multibody_mut(id.multibody)
                .ok_or_else(|| SimError::Geometry("no multibody".into()))?;
            let link = mb
                .link(id.id)
                .filter(|l| !l.is_root())
                .ok_or_else(|| SimError::Geometry("a joint is a multibody's root".into()))?;
            let dof = link.assembly_id();
            joint.kind = JointKind::Reduced {
                multibody: id.multibody,
                link: id.id,
                dof,
            };
            if !multibodies.contains(&id.multibody) {
                multibodies.push(id.multibody);
                mb.damping_mut().fill(0.0);
                mb.armature_mut().fill(0.0);
            }
            let mut displacement = vec![0.0; mb.ndofs()];
            displacement[dof] = q0[j];
            mb.apply_displacements(&displacement);
            mb.damping_mut()[dof] = servos[j].damping;
            mb.armature_mut()[dof] = servo_model.armature;
        }
        for index in &multibodies {
            let mb = world
                .multibody_joints
                .get_multibody_mut(*index)
                .ok_or_else(|| SimError::Geometry("no multibody".into()))?;
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }

        let mut sim = Simulation {
            robot: robot.clone(),
            config,
            world,
            base,
            joints,
            ground,
            feet,
            servos,
            drives: [Drive::Constant { torque: 0.0 }; NUM_JOINTS],
            start_q: q0,
            start_dq: JointVector::zeros(),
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

    /// The Rapier world, for inspection (bodies, colliders, contacts).
    pub fn physics(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The largest gap (m) between the two sides of a joint: zero for multibody joints, the
    /// constraint solver's error for impulse hips ([`Articulation::LegMultibodies`]).
    pub fn joint_error(&self) -> f64 {
        let bodies = &self.world.bodies;
        self.joints
            .iter()
            .map(|j| {
                let a = (*bodies[j.parent].position() * j.frame1).translation;
                let b = (*bodies[j.child].position() * j.frame2).translation;
                (a - b).length()
            })
            .fold(0.0, f64::max)
    }

    /// World pose of link `k` (0 coxa, 1 femur, 2 tibia) of `leg`.
    pub fn link_pose(&self, leg: LegId, k: usize) -> Isometry3<f64> {
        let pose = self.world.bodies[self.joints[3 * leg.index() + k.min(2)].child].position();
        Isometry3::from_parts(
            nalgebra::Translation3::from(from_vec(pose.translation)),
            from_rotation(pose.rotation),
        )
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

    /// One step with each joint driven by `drive_of(joint, servo, in a multibody, angle,
    /// rate)`.
    fn advance(
        &mut self,
        drive_of: impl Fn(usize, &Servo, bool, f64, f64) -> Drive,
    ) -> Result<&Sensors, SimError> {
        self.start_q = self.sensors.q;
        self.start_dq = self.sensors.dq;
        for body in std::iter::once(self.base).chain(self.joints.iter().map(|j| j.child)) {
            self.world.bodies[body].reset_torques(false);
        }
        for (j, joint) in self.joints.iter().enumerate() {
            let servo = &self.servos[j];
            let (q, rate) = (self.start_q[j], self.start_dq[j]);
            let drive = match joint.kind {
                JointKind::Reduced {
                    multibody, link, ..
                } => {
                    let drive = drive_of(j, servo, true, q, rate);
                    let (stiffness, rest) = match drive {
                        Drive::Spring { stiffness, rest } => (stiffness, rest),
                        _ => (0.0, 0.0),
                    };
                    self.world
                        .multibody_joints
                        .get_multibody_mut(multibody)
                        .and_then(|mb| mb.link_mut(link))
                        .expect("the robot's multibodies live as long as the simulation")
                        .joint
                        .set_spring(REVOLUTE_AXIS, stiffness, rest);
                    drive
                }
                JointKind::Impulse => drive_of(j, servo, false, q, rate),
            };
            self.drives[j] = drive;
            if let Drive::Constant { torque } | Drive::Explicit { torque } = drive {
                // A torque pair about the joint axis: exactly the generalized force `torque`
                // on this joint and nothing on any other.
                let axis = *self.world.bodies[joint.child].rotation() * joint.axis;
                self.world.bodies[joint.child].add_torque(axis * torque, false);
                self.world.bodies[joint.parent].add_torque(-axis * torque, false);
            }
        }

        self.world.step();
        self.steps += 1;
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
        let bodies = &self.world.bodies;
        let s = &mut self.sensors;
        for (j, joint) in self.joints.iter().enumerate() {
            (s.q[j], s.dq[j]) = match joint.kind {
                JointKind::Reduced {
                    multibody,
                    link,
                    dof,
                } => {
                    let mb = self
                        .world
                        .multibody_joints
                        .get_multibody(multibody)
                        .expect("the robot's multibodies live as long as the simulation");
                    let link = mb.link(link).expect("joint links were found at build time");
                    (
                        link.joint.coords()[REVOLUTE_AXIS],
                        mb.generalized_velocity()[dof],
                    )
                }
                JointKind::Impulse => joint.impulse_state(bodies),
            };
            s.torque[j] = if after_step {
                // The implicit spring and damper act at the end-of-step rate: the multibody
                // answers contact impulses with the same augmented mass.
                self.servos[j].applied_torque(self.drives[j], self.start_q[j], s.dq[j], dt)
            } else {
                0.0
            };
        }

        let base = &bodies[self.base];
        let pose = base.position();
        let origin = pose.translation;
        s.base_position = from_vec(origin);
        s.base_orientation = from_rotation(pose.rotation);
        s.base_angular_velocity = from_vec(base.angvel());
        s.base_linear_velocity =
            from_vec(base.linvel() + base.angvel().cross(origin - base.center_of_mass()));
        // From the model at the sensed pose (Rapier has the bodies' mass properties only
        // once it has stepped).
        let pose = s.base_pose();
        s.com = hexapod_dyn::robot_com(&self.robot, &s.q, &pose);

        for (i, foot) in self.feet.iter().enumerate() {
            let collider = &self.world.colliders[*foot];
            let centre = from_vec(collider.position().translation);
            let mut contact = FootContact {
                position: centre,
                contact_point: centre,
                ..FootContact::default()
            };
            if after_step
                && let Some(pair) = self.world.narrow_phase.contact_pair(self.ground, *foot)
                && let Some(rigid) = pair.rigid()
            {
                // The normal points from collider 1 into collider 2; the impulses act on
                // collider 1's body (their opposite on collider 2's).
                let foot_is_first = pair.collider1 == *foot;
                let sign = if foot_is_first { -1.0 } else { 1.0 };
                let mut weighted = Vector3::zeros();
                let mut total = 0.0;
                for manifold in rigid.solver_manifolds() {
                    for point in &manifold.points {
                        if point.data.impulse > 0.0 {
                            contact.in_contact = true;
                        }
                        let local = if foot_is_first {
                            point.local_p1
                        } else {
                            point.local_p2
                        };
                        weighted += from_vec(collider.position().transform_point(local))
                            * point.data.impulse;
                        total += point.data.impulse;
                        contact.normal_force +=
                            from_vec(manifold.data.normal * (sign * point.data.impulse / dt));
                        contact.friction_force +=
                            from_vec(point.data.warmstart_tangent_world * (-sign / dt));
                    }
                }
                if total > 0.0 {
                    contact.contact_point = weighted / total;
                }
            }
            s.feet[i] = contact;
        }
        s.time = self.steps as f64 * dt;
    }
}
