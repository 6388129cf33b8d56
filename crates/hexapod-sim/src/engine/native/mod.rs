//! The native engine: the robot in hexapod-dyn's reduced coordinates (`nq` 25, `nv` 24), its
//! mass matrix and bias forces from hexapod-dyn every step, the servos implicit in joint
//! space, and soft contacts with exact Coulomb cones solved by Newton's method
//! ([`ContactModel`](crate::engine::ContactModel), [`solver`]).
//!
//! One step of `dt` from `(q, v)`, semi-implicit Euler as MuJoCo's:
//!
//! 1. `M(q)` ([`hexapod_dyn::crba`]) and the bias forces `h(q, v)` with gravity
//!    ([`hexapod_dyn::nonlinear_effects`]).
//! 2. Each servo is a joint torque `tau_0 - (D + dt K) v'` in the end-of-step rate `v'`
//!    ([`crate::engine::servo`]): `A = M + armature + dt D + dt^2 K` on the joint diagonal, and the
//!    velocity without contacts `v* = v + A^-1 (dt (tau_0 - h) - dt (D + dt K) v)`.
//! 3. The contacts at `q`: each foot sphere and each corner of the body's boxes against the
//!    ground ([`crate::engine::Ground::touch`]), with the point's Jacobian in the contact frame.
//! 4. `v'` from the contact problem ([`solver`]), and `q' = q (+) dt v'`
//!    ([`hexapod_dyn::integrate`]).

pub(crate) mod contact;
pub(crate) mod solver;

use hexapod_dyn::{
    ArrowheadFactor, Configuration, DynData, DynModel, MassMatrix, Tangent, crba, integrate,
    nonlinear_effects, robot_com_of_links,
};
use hexapod_kin::{LegId, NUM_JOINTS, NUM_LEGS, Robot};
use nalgebra::{Isometry3, Matrix3, Matrix3x6, Vector3};

use crate::engine::Ground;
use crate::engine::RobotBody;
use crate::engine::backend::{Backend, Build};
use crate::engine::geometry::{RobotShapes, from_vec, geometry};
use crate::engine::state::WarmStart;
use crate::engine::wrench::WorldWrench;
use crate::engine::{ContactModel, SimConfig, SimError};
use crate::engine::{Drive, Servo};
use crate::engine::{FootContact, Sensors};
use contact::{Contact, contact_frame};
use solver::{Problem, Solver};

/// Where the points of one leg are, at one configuration (base frame).
#[derive(Debug, Clone, Copy, Default)]
struct LegPlacement {
    /// Each joint's axis (unit) and a point on it.
    axes: [Vector3<f64>; 3],
    /// See [`LegPlacement::axes`].
    origins: [Vector3<f64>; 3],
    /// The link frames (coxa, femur, tibia) in the base frame.
    links: [Isometry3<f64>; 3],
    /// The foot sphere's centre.
    foot: Vector3<f64>,
}

/// A sphere fixed on a body: its centre (m, in that body's frame) and radius (m, 0 for a
/// point).
#[derive(Debug, Clone, Copy)]
struct Sphere {
    centre: Vector3<f64>,
    radius: f64,
}

/// The native world of one simulation.
#[derive(Clone)]
pub(crate) struct NativeWorld {
    model: DynModel,
    data: DynData,
    /// Configuration and velocity at the end of the last step.
    q: Configuration,
    v: Tangent,
    /// The velocity change of the last step: the next solve's warm start.
    last_change: Tangent,
    /// Where the legs' points are at `q`.
    legs: [LegPlacement; NUM_LEGS],
    feet: [Sphere; NUM_LEGS],
    /// The body's contact points and spheres (base frame).
    body: Vec<Sphere>,
    ground: Ground,
    contact: ContactModel,
    friction: f64,
    armature: f64,
    dt: f64,
    a: MassMatrix,
    factor: ArrowheadFactor,
    solver: Solver,
    /// The contact of each foot in [`Solver::contacts`] in the last step.
    foot_contacts: [Option<usize>; NUM_LEGS],
    /// The legs lost: their feet touch nothing.
    lost: [bool; NUM_LEGS],
}

impl NativeWorld {
    /// The world with `robot` at the configuration `q` moving with the velocity `v`.
    pub(crate) fn new(
        robot: &Robot,
        config: &SimConfig,
        shapes: &RobotShapes,
        ground: &Ground,
        q: &Configuration,
        v: &Tangent,
    ) -> Result<Self, SimError> {
        let model = DynModel::new(robot).with_gravity(Vector3::new(0.0, 0.0, -config.gravity));
        let feet = shapes.feet.each_ref().map(|(pose, shape)| Sphere {
            centre: from_vec(pose.translation),
            radius: shape.as_ball().map_or(0.0, |b| b.radius),
        });
        if let Some(leg) = shapes.feet.iter().position(|(_, s)| s.as_ball().is_none()) {
            return Err(geometry(
                Some(&robot.legs()[leg].foot_name),
                "the native engine needs a sphere as a foot's collision shape",
            ));
        }
        let mut body = Vec::new();
        for (pose, shape) in &shapes.body {
            if let Some(cuboid) = shape.as_cuboid() {
                let h = from_vec(cuboid.half_extents);
                for corner in 0..8 {
                    let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
                    let local = Vector3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z);
                    body.push(Sphere {
                        centre: from_vec(
                            pose.transform_point(crate::engine::geometry::to_vec(&local)),
                        ),
                        radius: 0.0,
                    });
                }
            } else if let Some(ball) = shape.as_ball() {
                body.push(Sphere {
                    centre: from_vec(pose.translation),
                    radius: ball.radius,
                });
            } else if let Some(capsule) = shape.as_capsule() {
                // Exactly its two end spheres where it meets a plane.
                for end in [capsule.segment.a, capsule.segment.b] {
                    body.push(Sphere {
                        centre: from_vec(pose.transform_point(end)),
                        radius: capsule.radius,
                    });
                }
            } else if let Some(cylinder) = shape.as_cylinder() {
                // The rims, sixteen points each (a cylinder's corners where it meets a plane).
                for k in 0..32 {
                    let angle = std::f64::consts::TAU * (k % 16) as f64 / 16.0;
                    let y = if k < 16 { -1.0 } else { 1.0 } * cylinder.half_height;
                    let (s, c) = angle.sin_cos();
                    let local = Vector3::new(c * cylinder.radius, y, s * cylinder.radius);
                    body.push(Sphere {
                        centre: from_vec(
                            pose.transform_point(crate::engine::geometry::to_vec(&local)),
                        ),
                        radius: 0.0,
                    });
                }
            } else if let Some(hull) = shape.as_convex_polyhedron() {
                for point in hull.points() {
                    body.push(Sphere {
                        centre: from_vec(pose.transform_point(*point)),
                        radius: 0.0,
                    });
                }
            } else {
                return Err(geometry(
                    Some(&robot.base().name),
                    "the native engine takes boxes, spheres, capsules, cylinders and convex hulls \
                     as the body's collision shapes",
                ));
            }
        }
        let capacity = NUM_LEGS + body.len();
        let mut world = Self {
            data: DynData::new(&model),
            model,
            q: *q,
            v: *v,
            last_change: Tangent::zeros(),
            legs: [LegPlacement::default(); NUM_LEGS],
            feet,
            body,
            ground: ground.clone(),
            contact: config.contact,
            friction: config.friction,
            armature: config.servo.armature,
            dt: config.time_step,
            a: MassMatrix::zeros(),
            factor: ArrowheadFactor::default(),
            solver: Solver::new(capacity),
            foot_contacts: [None; NUM_LEGS],
            lost: [false; NUM_LEGS],
        };
        world.place_legs();
        Ok(world)
    }

    /// Puts the world at `q` moving with `v`, the next contact solve warm-started from the
    /// velocity change `change`.
    pub(crate) fn set_state(&mut self, q: &Configuration, v: &Tangent, change: &Tangent) {
        self.q = *q;
        self.v = *v;
        self.last_change = *change;
        self.foot_contacts = [None; NUM_LEGS];
        self.place_legs();
    }

    fn base_pose(&self) -> Isometry3<f64> {
        DynModel::base_pose(&self.q)
    }

    /// Recomputes [`NativeWorld::legs`] at `q`.
    fn place_legs(&mut self) {
        let robot = self.model.robot();
        for (k, leg) in robot.legs().iter().enumerate() {
            let q = self.q.fixed_rows::<3>(7 + 3 * k).into_owned();
            let [coxa, femur, tibia, _] = leg.link_frames(&q);
            let links = [coxa, femur, tibia];
            let place = &mut self.legs[k];
            place.axes =
                std::array::from_fn(|j| links[j].rotation * leg.joints[j].axis.into_inner());
            place.origins = links.map(|frame| frame.translation.vector);
            place.links = links;
            place.foot = tibia.transform_point(&self.feet[k].centre.into()).coords;
        }
    }

    /// The generalized force (hexapod-dyn's layout) of `wrench` on `body` at `q`: its power
    /// over any velocity is that of the wrench over the body's motion.
    fn generalized_force(&self, body: RobotBody, wrench: &WorldWrench) -> Tangent {
        let pose = self.base_pose();
        let to_base = pose.rotation.inverse();
        // Force, point, and torque about the base origin, in the base frame.
        let force = to_base * wrench.force;
        let point = pose.inverse_transform_point(&wrench.point.into()).coords;
        let torque = to_base * wrench.torque;
        let mut tau = Tangent::zeros();
        tau.fixed_rows_mut::<3>(0).copy_from(&force);
        tau.fixed_rows_mut::<3>(3)
            .copy_from(&(torque + point.cross(&force)));
        if let RobotBody::Link { leg, link } = body {
            let place = &self.legs[leg.index()];
            for j in 0..=link.min(2) {
                let moment = torque + (point - place.origins[j]).cross(&force);
                tau[6 + 3 * leg.index() + j] = place.axes[j].dot(&moment);
            }
        }
        tau
    }

    /// Fills [`Solver::contacts`] with the points in the ground at `q`, their frames,
    /// Jacobians and laws.
    fn find_contacts(&mut self) {
        let pose = self.base_pose();
        let rotation = pose.rotation.to_rotation_matrix().into_inner();
        let factor = &self.factor;
        let (model, dt, friction) = (&self.contact, self.dt, self.friction);
        let contacts = &mut self.solver.contacts;
        contacts.clear();
        self.foot_contacts = [None; NUM_LEGS];
        // A sphere of `radius` centred at `centre` (base frame) on the base, or on the tibia of
        // leg `k` placed at `place`: its contact, if within the margin of the ground.
        let mut add = |leg: Option<(usize, &LegPlacement)>, centre: &Vector3<f64>, radius: f64| {
            let world_centre = pose.transform_point(&(*centre).into()).coords;
            let touch = self.ground.touch(&world_centre, radius, model.margin)?;
            let frame = contact_frame(&touch.normal);
            let to_contact = frame * rotation;
            let point = pose.inverse_transform_point(&touch.point.into()).coords;
            let mut base = Matrix3x6::zeros();
            base.fixed_view_mut::<3, 3>(0, 0).copy_from(&to_contact);
            base.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-to_contact * point.cross_matrix()));
            let joints = leg.map_or(Matrix3::zeros(), |(_, place)| {
                Matrix3::from_fn(|i, j| {
                    let column = place.axes[j].cross(&(point - place.origins[j]));
                    to_contact.row(i).dot(&column.transpose())
                })
            });
            let leg_index = leg.map(|(k, _)| k);
            let delassus = factor.delassus(&base, leg_index.map(|k| (k, &joints)));
            let mut contact = Contact::new(leg_index, frame, base, joints);
            contact.set_law(model, friction, touch.distance, delassus.trace() / 3.0, dt);
            contacts.push(contact);
            Some(contacts.len() - 1)
        };
        for k in (0..NUM_LEGS).filter(|&k| !self.lost[k]) {
            let place = self.legs[k];
            self.foot_contacts[k] = add(Some((k, &place)), &place.foot, self.feet[k].radius);
        }
        for sphere in &self.body {
            add(None, &sphere.centre, sphere.radius);
        }
    }
}

impl Backend for NativeWorld {
    fn restart(
        &mut self,
        _build: &Build<'_>,
        q: &Configuration,
        v: &Tangent,
    ) -> Result<(), SimError> {
        self.set_state(q, v, &Tangent::zeros());
        Ok(())
    }

    fn restore(&mut self, warm: &WarmStart) -> bool {
        match &warm.native {
            Some(change) => {
                self.set_state(&warm.q, &warm.v, change);
                true
            }
            None => false,
        }
    }

    fn save(&self, warm: &mut WarmStart) {
        warm.native = Some(self.last_change);
    }

    fn set_health(
        &mut self,
        loaded: &Robot,
        lost: &[bool; NUM_LEGS],
        lost_changed: bool,
        _servos: &[Servo; NUM_JOINTS],
    ) {
        // The servos' faults reach the native engine through the drives and servos of each
        // step; a lost leg changes the dynamics' masses and the contacts.
        if lost_changed {
            self.model = DynModel::new(loaded).with_gravity(self.model.gravity());
            self.lost = *lost;
        }
    }

    fn is_implicit(&self, _joint: usize) -> bool {
        true
    }

    /// One step with each joint driven by `drives` (leg-major) of `servos`; on failure (a
    /// state the dynamics refuse), what went wrong.
    fn step(
        &mut self,
        drives: &[Drive; NUM_JOINTS],
        servos: &[Servo; NUM_JOINTS],
        wrenches: &[(RobotBody, WorldWrench)],
    ) -> Result<(), String> {
        let dt = self.dt;
        let diverged = |e: hexapod_dyn::DynError| format!("the dynamics failed: {e}");
        let bias =
            *nonlinear_effects(&self.model, &mut self.data, &self.q, &self.v).map_err(diverged)?;
        self.a
            .copy_from(crba(&self.model, &mut self.data, &self.q).map_err(diverged)?);
        // The servos, implicit: A = M + armature + dt D + dt^2 K, and the impulse without
        // contacts dt (tau_0 - h) - dt (D + dt K) v.
        let mut impulse = -bias * dt;
        for (j, (drive, servo)) in drives.iter().zip(servos).enumerate() {
            let dof = 6 + j;
            let (torque, stiffness, damping) = match *drive {
                Drive::Spring { stiffness, rest } => {
                    (stiffness * (rest - self.q[7 + j]), stiffness, servo.damping)
                }
                Drive::Constant { torque } => (torque, 0.0, servo.damping),
                Drive::Explicit { torque } => (torque, 0.0, 0.0),
            };
            let implicit = dt * (damping + dt * stiffness);
            self.a[(dof, dof)] += self.armature + implicit;
            impulse[dof] += dt * torque - implicit * self.v[dof];
        }
        for (body, wrench) in wrenches {
            impulse += self.generalized_force(*body, wrench) * dt;
        }
        self.factor.factor(&self.a).map_err(diverged)?;
        let free = self.v + self.factor.solve(&impulse);

        self.find_contacts();
        let guess = self.v + self.last_change;
        let problem = Problem {
            a: &self.a,
            free: &free,
            tolerance: self.contact.tolerance,
            max_iterations: self.contact.max_iterations,
        };
        let v = self
            .solver
            .solve(&problem, &guess)
            .map_err(|e| format!("the contact solve failed: its Newton matrix: {e}"))?;
        self.q = integrate(&self.q, &v, dt).map_err(diverged)?;
        // Composed rotations drift from unit length by rounding; `integrate` refuses a
        // quaternion off by more than 1e-9, which a long run would reach.
        let quaternion = self.q.fixed_rows::<4>(3).normalize();
        self.q.fixed_rows_mut::<4>(3).copy_from(&quaternion);
        self.last_change = v - self.v;
        self.v = v;
        self.place_legs();
        Ok(())
    }

    /// Fills the joint, base and foot sensors and the centre of mass from the state; with
    /// `after_step`, also the contact forces of the step just taken.
    fn read_sensors(&self, s: &mut Sensors, after_step: bool, _dt: f64, _loaded: &Robot) {
        let pose = self.base_pose();
        for j in 0..NUM_JOINTS {
            s.q[j] = self.q[7 + j];
            s.dq[j] = self.v[6 + j];
        }
        s.base_position = pose.translation.vector;
        s.base_orientation = pose.rotation;
        s.base_linear_velocity = pose.rotation * self.v.fixed_rows::<3>(0);
        s.base_angular_velocity = pose.rotation * self.v.fixed_rows::<3>(3);
        let links = self.legs.map(|leg| leg.links);
        s.com = robot_com_of_links(self.model.robot(), &links, &s.base_pose());
        for (k, foot) in s.feet.iter_mut().enumerate() {
            let centre = pose.transform_point(&self.legs[k].foot.into()).coords;
            *foot = FootContact {
                position: centre,
                contact_point: centre,
                ..FootContact::default()
            };
            let Some(i) = self.foot_contacts[k].filter(|_| after_step) else {
                continue;
            };
            let c = &self.solver.contacts[i];
            let [t1, t2, n] = [0, 1, 2].map(|r| c.frame.row(r).transpose());
            foot.in_contact = c.impulse.z > 0.0;
            foot.normal_force = n * (c.impulse.z / self.dt);
            foot.friction_force = (t1 * c.impulse.x + t2 * c.impulse.y) / self.dt;
            if foot.in_contact {
                foot.contact_point = centre - n * self.feet[k].radius;
            }
        }
    }

    fn configuration_and_velocity(&self, _sensors: &Sensors) -> (Configuration, Tangent) {
        (self.q, self.v)
    }

    /// World pose of link `k` (0 coxa, 1 femur, 2 tibia) of `leg`.
    fn link_pose(&self, leg: LegId, k: usize) -> Isometry3<f64> {
        self.base_pose() * self.legs[leg.index()].links[k.min(2)]
    }

    fn native_configuration(&self) -> Option<&Configuration> {
        Some(&self.q)
    }

    fn contact_iterations(&self) -> Option<usize> {
        Some(self.solver.iterations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexapod_dyn::{Tangent, centroidal};
    use nalgebra::UnitQuaternion;

    /// The native world of the built-in robot, its servos, and their drives off: the motor
    /// unpowered, its back-EMF damping left (`damped`) or not.
    fn unpowered(damped: bool) -> (NativeWorld, [Servo; NUM_JOINTS], [Drive; NUM_JOINTS]) {
        let robot = Robot::phantomx();
        let config = SimConfig::default();
        let shapes = RobotShapes::new(&robot).unwrap();
        let q = DynModel::configuration(
            &Vector3::new(0.0, 0.0, shapes.standing_height),
            &UnitQuaternion::identity(),
            &robot.standing_pose(),
        );
        let ground = Ground::new(&config.terrain).unwrap();
        let world =
            NativeWorld::new(&robot, &config, &shapes, &ground, &q, &Tangent::zeros()).unwrap();
        let mut servos = [config.servo.servo(&robot.legs()[0].joints[0].limits); NUM_JOINTS];
        if !damped {
            for s in &mut servos {
                s.damping = 0.0;
            }
        }
        (world, servos, [Drive::Constant { torque: 0.0 }; NUM_JOINTS])
    }

    /// Kinetic plus gravitational energy (J), with the centre of mass's motion.
    fn energy(world: &mut NativeWorld) -> (f64, hexapod_dyn::Centroidal) {
        let c = centroidal(
            &world.model,
            &mut world.data,
            &world.q,
            &world.v,
            &Tangent::zeros(),
        )
        .unwrap();
        let m = *crba(&world.model, &mut world.data, &world.q).unwrap();
        let kinetic = 0.5 * world.v.dot(&(m * world.v));
        (kinetic + c.mass * 9.81 * c.com.z, c)
    }

    /// In flight, tumbling with its legs swinging: the centre of mass falls as gravity says,
    /// the angular momentum about it stays, and energy is conserved without damping and never
    /// gained with it.
    #[test]
    fn in_flight_momentum_follows_gravity_and_energy_is_not_gained() {
        for damped in [false, true] {
            let (mut world, servos, drives) = unpowered(damped);
            world.q[2] = 2.0;
            world.v = Tangent::from_fn(|i, _| 0.5 * ((i as f64) * 1.3).sin());
            let (e0, c0) = energy(&mut world);
            let steps = (0.3 / world.dt).round() as usize;
            let mut last = e0;
            for _ in 0..steps {
                world.step(&drives, &servos, &[]).unwrap();
                let (e, _) = energy(&mut world);
                assert!(e <= last + 1e-4 * e0.abs().max(1.0), "{e} after {last}");
                if damped {
                    last = e;
                }
            }
            let (e, c) = energy(&mut world);
            let t = steps as f64 * world.dt;
            let expected = c0.com_velocity - Vector3::new(0.0, 0.0, 9.81 * t);
            let fall = (c.com_velocity - expected).norm();
            println!("damped {damped}: centre of mass's velocity off gravity's by {fall:.2e} m/s");
            // Semi-implicit Euler in these coordinates: first order in the step (1.7e-3 m/s
            // here, 1.7e-4 m/s at a 0.1 ms step).
            assert!(fall < 1e-3 * 9.81 * t, "{fall}");
            let spin = (c.angular_momentum - c0.angular_momentum).norm();
            println!(
                "damped {damped}: energy {e0:.6} -> {e:.6} J, angular momentum moved {spin:.2e}"
            );
            assert!(spin < 2e-3 * c0.angular_momentum.norm(), "{spin}");
            if damped {
                assert!(e < e0);
            } else {
                assert!((e - e0).abs() < 1e-3 * e0.abs(), "{e} against {e0}");
            }
        }
    }

    /// Dropped from 5 cm with the servos off, the robot lands and folds down onto its body:
    /// energy never exceeds what it had, the impact and the motors' back-EMF dissipate it, and
    /// it comes to rest on the ground.
    #[test]
    fn a_drop_dissipates_and_comes_to_rest() {
        let (mut world, servos, drives) = unpowered(true);
        world.q[2] += 0.05;
        let (e0, _) = energy(&mut world);
        let mut lowest = f64::INFINITY;
        for _ in 0..6000 {
            world.step(&drives, &servos, &[]).unwrap();
            let (e, _) = energy(&mut world);
            assert!(e <= e0 + 1e-9, "{e} against {e0}");
            lowest = lowest.min(world.q[2]);
        }
        let (e, c) = energy(&mut world);
        println!("drop: energy {e0:.4} -> {e:.4} J, base down to {lowest:.4} m");
        assert!(e < e0 - 0.5 * 9.81 * c.mass * 0.05, "{e} against {e0}");
        assert!(c.com_velocity.norm() < 1e-3, "{}", c.com_velocity.norm());
        assert!(world.q[2] > 0.0);
    }
}
