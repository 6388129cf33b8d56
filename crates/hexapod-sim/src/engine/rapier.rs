//! The Rapier engine: the robot as reduced-coordinate multibodies (one for the whole robot, or
//! one per leg with impulse hips: [`Articulation`]) built from the URDF, and the ground.

use hexapod_dyn::{Configuration, DynModel, Tangent};
use hexapod_kin::{JointVector, LegId, NUM_JOINTS, NUM_LEGS, Robot};
use nalgebra::{Isometry3, Matrix3, Vector3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::engine::Ground;
use crate::engine::RobotBody;
use crate::engine::backend::{Backend, Build};
use crate::engine::geometry::{
    RobotShapes, from_pose, from_rotation, from_vec, geometry, to_pose, to_vec,
};
use crate::engine::state::WarmStart;
use crate::engine::wrench::WorldWrench;
use crate::engine::{Articulation, SimConfig, SimError};
use crate::engine::{Drive, Servo};
use crate::engine::{FootContact, Sensors};

/// Collision group of the ground.
const GROUND: Group = Group::GROUP_1;
/// Collision group of the feet.
const FEET: Group = Group::GROUP_2;
/// Collision group of the body.
const BODY: Group = Group::GROUP_3;
/// The spatial axis of a revolute multibody joint's coordinate (angular x of its frames).
const REVOLUTE_AXIS: usize = 3;

/// Where a joint lives in the Rapier world.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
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
    fn impulse_state(&self, world: &RapierWorld) -> (f64, f64) {
        let bodies = &world.world.bodies;
        let (parent, child) = (&bodies[self.parent], &bodies[self.child]);
        let relative = (*parent.position() * self.frame1).rotation.inverse()
            * (*child.position() * self.frame2).rotation;
        let angle = 2.0 * relative.x.atan2(relative.w);
        let axis = *child.rotation() * self.axis;
        let spin = world.body_velocity(self.child).1 - world.body_velocity(self.parent).1;
        (
            (angle + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI,
            axis.dot(spin),
        )
    }
}

/// The Rapier world of one simulation. It serializes whole (Rapier's `serde-serialize`: its
/// pipelines, workspaces only, start empty), so that a deserialized world continues as the
/// original does.
#[derive(Serialize, Deserialize)]
pub(crate) struct RapierWorld {
    world: PhysicsWorld,
    base: RigidBodyHandle,
    /// The joints, leg-major.
    joints: [SimJoint; NUM_JOINTS],
    ground: ColliderHandle,
    feet: [ColliderHandle; NUM_LEGS],
}

/// `builder` with the friction and restitution of `config`, combined by their minimum: the
/// ground's and the feet's contact material.
fn ground_contact(builder: ColliderBuilder, config: &SimConfig) -> ColliderBuilder {
    builder
        .friction(config.friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(config.restitution)
        .restitution_combine_rule(CoefficientCombineRule::Min)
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

impl RapierWorld {
    /// The world with `robot` at the configuration `q` moving with the velocity `v` (both in
    /// hexapod-dyn's layout); `servos` give the joints' damping.
    pub(crate) fn new(
        robot: &Robot,
        config: &SimConfig,
        shapes: &RobotShapes,
        ground: &Ground,
        servos: &[Servo; NUM_JOINTS],
        q: &Configuration,
        v: &Tangent,
    ) -> Result<Self, SimError> {
        let q0 = JointVector::from_fn(|j, _| q[7 + j]);
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -config.gravity);
        let params = &mut world.integration_parameters;
        params.dt = config.time_step;
        params.num_solver_iterations = 1;
        params.num_internal_pgs_iterations = config.solver_iterations;
        // The stabilization pass made the standing robot's contact forces alternate between
        // 70 % and 130 % of its share from one step to the next (BENCHMARKS.md).
        params.num_internal_stabilization_iterations = 0;

        let (ground_shape, ground_pose) = ground.shape();
        let ground_collider = ground_contact(ColliderBuilder::new(ground_shape.clone()), config)
            .position(*ground_pose)
            .collision_groups(InteractionGroups::new(
                GROUND,
                FEET | BODY,
                InteractionTestMode::And,
            ));
        let ground_body = world.bodies.insert(RigidBodyBuilder::fixed());
        let ground =
            world
                .colliders
                .insert_with_parent(ground_collider, ground_body, &mut world.bodies);

        let base_pose = DynModel::base_pose(q);
        let base = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(to_pose(&base_pose))
                .additional_mass_properties(mass_properties(&robot.base().inertial))
                .can_sleep(false),
        );
        for (pose, shape) in &shapes.body {
            world.colliders.insert_with_parent(
                ColliderBuilder::new(shape.clone())
                    .position(*pose)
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

        let mut feet = [ground; NUM_LEGS];
        let mut joints = Vec::with_capacity(NUM_JOINTS);
        let mut on_impulse_joints = [false; NUM_JOINTS];
        for (leg, (foot_pose, foot_shape)) in robot.legs().iter().zip(&shapes.feet) {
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
                            geometry(
                                Some(&leg.links[k].name),
                                format!("its joint '{}' closes a loop", joint.name),
                            )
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
                parent = link;
            }
            feet[i] = world.colliders.insert_with_parent(
                ground_contact(ColliderBuilder::new(foot_shape.clone()), config)
                    .position(*foot_pose)
                    .density(0.0)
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
            .map_err(|_| geometry(None, "the robot does not have 18 joints"))?;

        // Multibody joints: where they are, the standing pose, and the servos' damping and
        // armature; the roots' free joints take the bodies' poses.
        let mut multibodies: Vec<MultibodyIndex> = Vec::new();
        for (j, joint) in joints.iter_mut().enumerate() {
            if on_impulse_joints[j] {
                continue;
            }
            let Some(id) = world.multibody_joints.rigid_body_link(joint.child).copied() else {
                return Err(geometry(None, "a leg link is not in a multibody"));
            };
            let mb = world
                .multibody_joints
                .get_multibody_mut(id.multibody)
                .ok_or_else(|| geometry(None, "no multibody"))?;
            let link = mb
                .link(id.id)
                .filter(|l| !l.is_root())
                .ok_or_else(|| geometry(None, "a joint is a multibody's root"))?;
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
            mb.armature_mut()[dof] = config.servo.armature;
        }
        for index in &multibodies {
            let mb = world
                .multibody_joints
                .get_multibody_mut(*index)
                .ok_or_else(|| geometry(None, "no multibody"))?;
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }

        // Rapier merges the additional mass properties at the first step; the centre of mass
        // is needed before (a velocity set at it, a force at a point in the first step).
        let handles: Vec<RigidBodyHandle> = world.bodies.iter().map(|(h, _)| h).collect();
        for handle in handles {
            world.bodies[handle].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let mut rapier = RapierWorld {
            world,
            base,
            joints,
            ground,
            feet,
        };
        rapier.set_velocity(robot, q, v);
        Ok(rapier)
    }

    /// Sets every body's velocity, and the multibodies' generalized velocities, to those of
    /// the robot at `q` moving with `v`.
    fn set_velocity(&mut self, robot: &Robot, q: &Configuration, v: &Tangent) {
        let pose = DynModel::base_pose(q);
        let rotation = pose.rotation;
        let (base_linear, base_angular) = (
            v.fixed_rows::<3>(0).into_owned(),
            v.fixed_rows::<3>(3).into_owned(),
        );
        // Linear (at `centre`) and angular velocity, world frame, of a body whose centre of
        // mass is `centre` (base frame) moved by `joints`: (axis, point on it, rate), base frame.
        let velocity = |centre: &Vector3<f64>, joints: &[(Vector3<f64>, Vector3<f64>, f64)]| {
            let mut linear = base_linear + base_angular.cross(centre);
            let mut angular = base_angular;
            for (axis, origin, rate) in joints {
                linear += axis.cross(&(centre - origin)) * *rate;
                angular += axis * *rate;
            }
            (rotation * linear, rotation * angular)
        };
        let mut bodies = vec![(self.base, velocity(&robot.base().inertial.com, &[]))];
        for leg in robot.legs() {
            let i = leg.id.index();
            let angles = Vector3::new(q[7 + 3 * i], q[8 + 3 * i], q[9 + 3 * i]);
            let frames = leg.link_frames(&angles);
            let mut joints = Vec::with_capacity(3);
            for k in 0..3 {
                joints.push((
                    frames[k].rotation * leg.joints[k].axis.into_inner(),
                    frames[k].translation.vector,
                    v[6 + 3 * i + k],
                ));
                let centre = frames[k] * nalgebra::Point3::from(leg.links[k].inertial.com);
                bodies.push((
                    self.joints[3 * i + k].child,
                    velocity(&centre.coords, &joints),
                ));
            }
        }
        for (handle, (linear, angular)) in &bodies {
            let body = &mut self.world.bodies[*handle];
            body.set_linvel(to_vec(linear), false);
            body.set_angvel(to_vec(angular), false);
        }
        for (j, joint) in self.joints.iter().enumerate() {
            if let JointKind::Reduced { multibody, dof, .. } = joint.kind
                && let Some(mb) = self.world.multibody_joints.get_multibody_mut(multibody)
            {
                mb.generalized_velocity_mut()[dof] = v[6 + j];
                let root = mb.root().rigid_body_handle();
                let (linear, angular) = bodies
                    .iter()
                    .find(|(handle, _)| *handle == root)
                    .map_or((Vector3::zeros(), Vector3::zeros()), |(_, vel)| *vel);
                let mut root_velocity = mb.generalized_velocity_mut();
                for r in 0..3 {
                    root_velocity[r] = linear[r];
                    root_velocity[3 + r] = angular[r];
                }
            }
        }
    }

    /// The velocity (linear at the centre of mass, angular; world frame) of `body` at the end
    /// of the last step. A multibody's root body holds the velocity its multibody started the
    /// step with (Rapier refreshes it between substeps, and the world runs one): that of the
    /// step just taken is the multibody's generalized velocity of its free root.
    fn body_velocity(&self, body: RigidBodyHandle) -> (Vector, Vector) {
        let rb = &self.world.bodies[body];
        match self.world.multibody_joints.rigid_body_link(body) {
            Some(link) if link.id == 0 => {
                let mb = &self.world.multibody_joints[link.multibody];
                let v = mb.generalized_velocity();
                (Vector::new(v[0], v[1], v[2]), Vector::new(v[3], v[4], v[5]))
            }
            _ => (rb.linvel(), rb.angvel()),
        }
    }

    /// A copy of the world's state: bodies, colliders, joints, contacts and their impulses,
    /// islands and broad phase (the pipelines hold workspaces only).
    pub(crate) fn snapshot(&self) -> RapierWorld {
        let w = &self.world;
        let mut world = PhysicsWorld::new();
        world.gravity = w.gravity;
        world.integration_parameters = w.integration_parameters;
        world.islands = w.islands.clone();
        world.broad_phase = w.broad_phase.clone();
        world.narrow_phase = w.narrow_phase.clone();
        world.bodies = w.bodies.clone();
        world.colliders = w.colliders.clone();
        world.impulse_joints = w.impulse_joints.clone();
        world.multibody_joints = w.multibody_joints.clone();
        world.soft_bodies = w.soft_bodies.clone();
        RapierWorld {
            world,
            base: self.base,
            joints: self.joints,
            ground: self.ground,
            feet: self.feet,
        }
    }

    /// The rigid body of `body`.
    fn handle(&self, body: RobotBody) -> RigidBodyHandle {
        match body {
            RobotBody::Base => self.base,
            RobotBody::Link { leg, link } => self.joints[3 * leg.index() + link.min(2)].child,
        }
    }
}

impl Backend for RapierWorld {
    fn restart(
        &mut self,
        build: &Build<'_>,
        q: &Configuration,
        v: &Tangent,
    ) -> Result<(), SimError> {
        // Rapier keeps contact and solver history in many places: a cold start is a new world.
        *self = RapierWorld::new(
            build.robot,
            build.config,
            build.shapes,
            build.ground,
            build.servos,
            q,
            v,
        )?;
        Ok(())
    }

    fn restore(&mut self, warm: &WarmStart) -> bool {
        match &warm.rapier {
            Some(snapshot) => {
                *self = snapshot.snapshot();
                true
            }
            None => false,
        }
    }

    fn save(&self, warm: &mut WarmStart) {
        warm.rapier = Some(std::sync::Arc::new(self.snapshot()));
    }

    /// Puts the servos' damping at `servos`' and loses the legs of `lost`: their feet touch
    /// nothing and their links take the masses of `robot` (the robot with the lost legs'
    /// masses taken out).
    fn set_health(
        &mut self,
        robot: &Robot,
        lost: &[bool; NUM_LEGS],
        _lost_changed: bool,
        servos: &[Servo; NUM_JOINTS],
    ) {
        for (joint, servo) in self.joints.iter().zip(servos) {
            if let JointKind::Reduced { multibody, dof, .. } = joint.kind
                && let Some(mb) = self.world.multibody_joints.get_multibody_mut(multibody)
            {
                mb.damping_mut()[dof] = servo.damping;
            }
        }
        for leg in robot.legs().iter().filter(|l| lost[l.id.index()]) {
            let i = leg.id.index();
            self.world.colliders[self.feet[i]].set_enabled(false);
            for k in 0..3 {
                let body = &mut self.world.bodies[self.joints[3 * i + k].child];
                body.set_additional_mass_properties(mass_properties(&leg.links[k].inertial), true);
            }
        }
    }

    /// Whether joint `j` is in a multibody, where its servo is integrated implicitly.
    fn is_implicit(&self, j: usize) -> bool {
        matches!(self.joints[j].kind, JointKind::Reduced { .. })
    }

    /// One step with each joint driven by `drives` (leg-major) and the external `wrenches`
    /// acting.
    fn step(
        &mut self,
        drives: &[Drive; NUM_JOINTS],
        _servos: &[Servo; NUM_JOINTS],
        wrenches: &[(RobotBody, WorldWrench)],
    ) -> Result<(), String> {
        for body in std::iter::once(self.base).chain(self.joints.iter().map(|j| j.child)) {
            self.world.bodies[body].reset_torques(false);
            self.world.bodies[body].reset_forces(false);
        }
        for (body, wrench) in wrenches {
            let handle = self.handle(*body);
            let rb = &mut self.world.bodies[handle];
            rb.add_force_at_point(to_vec(&wrench.force), to_vec(&wrench.point), false);
            rb.add_torque(to_vec(&wrench.torque), false);
        }
        for (joint, drive) in self.joints.iter().zip(drives) {
            if let JointKind::Reduced {
                multibody, link, ..
            } = joint.kind
            {
                let (stiffness, rest) = match *drive {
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
            }
            if let Drive::Constant { torque } | Drive::Explicit { torque } = *drive {
                // A torque pair about the joint axis: exactly the generalized force `torque`
                // on this joint and nothing on any other.
                let axis = *self.world.bodies[joint.child].rotation() * joint.axis;
                self.world.bodies[joint.child].add_torque(axis * torque, false);
                self.world.bodies[joint.parent].add_torque(-axis * torque, false);
            }
        }
        self.world.step();
        Ok(())
    }

    /// Fills the joint, base and foot sensors from the world; with `after_step`, also the
    /// contact forces of the step just taken (over the step `dt`, s).
    fn read_sensors(&self, s: &mut Sensors, after_step: bool, dt: f64, loaded: &Robot) {
        let bodies = &self.world.bodies;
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
                JointKind::Impulse => joint.impulse_state(self),
            };
        }

        let base = &bodies[self.base];
        let pose = base.position();
        let origin = pose.translation;
        let (linear, angular) = self.body_velocity(self.base);
        s.base_position = from_vec(origin);
        s.base_orientation = from_rotation(pose.rotation);
        s.base_angular_velocity = from_vec(angular);
        s.base_linear_velocity = from_vec(linear + angular.cross(origin - base.center_of_mass()));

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
        // From the model at the sensed pose (Rapier has the bodies' mass properties only once
        // it has stepped).
        s.com = hexapod_dyn::robot_com(loaded, &s.q, &s.base_pose());
    }

    fn configuration_and_velocity(&self, sensors: &Sensors) -> (Configuration, Tangent) {
        sensors.dyn_state()
    }

    /// World pose of link `k` (0 coxa, 1 femur, 2 tibia) of `leg`.
    fn link_pose(&self, leg: LegId, k: usize) -> Isometry3<f64> {
        from_pose(self.world.bodies[self.joints[3 * leg.index() + k.min(2)].child].position())
    }

    /// The Rapier world, for inspection (bodies, colliders, contacts).
    fn physics(&self) -> Option<&PhysicsWorld> {
        Some(&self.world)
    }

    /// The largest gap (m) between the two sides of a joint.
    fn joint_error(&self) -> f64 {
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
}
