//! What the simulation's sensors read after each step ([`Sensors`]), the same on both
//! engines.

use hexapod_dyn::{Configuration, DynModel, Tangent};
use hexapod_kin::{JointVector, NUM_LEGS};
use nalgebra::{UnitQuaternion, Vector3};

/// One foot's contact with the ground over the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sensors {
    /// Simulated time (s) at the end of the step.
    pub time: f64,
    /// Joint angles (rad).
    pub q: JointVector,
    /// Joint rates (rad/s).
    pub dq: JointVector,
    /// The torque each servo applied to its joint over the step (N.m): the servo law as the
    /// multibody integrated it (see [`crate::engine::servo`]).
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
    /// The configuration and velocity of the sensed state in hexapod-dyn's layout, as
    /// [`hexapod_dyn::rnea`] and [`SimState`] take them: `q` (nq 25: base position,
    /// quaternion x y z w, joint angles) and `v` (nv 24: the base's velocity of its origin and
    /// its angular velocity, both turned into the base frame, then the joint rates).
    pub fn dyn_state(&self) -> (Configuration, Tangent) {
        let q = DynModel::configuration(&self.base_position, &self.base_orientation, &self.q);
        let to_base = self.base_orientation.inverse();
        let mut v = Tangent::zeros();
        v.fixed_rows_mut::<3>(0)
            .copy_from(&(to_base * self.base_linear_velocity));
        v.fixed_rows_mut::<3>(3)
            .copy_from(&(to_base * self.base_angular_velocity));
        v.fixed_rows_mut::<18>(6).copy_from(&self.dq);
        (q, v)
    }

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

    /// The servos' absolute mechanical power (W): `sum |torque * rate|` over the joints, what
    /// a walk's energy integrates.
    pub fn servo_power(&self) -> f64 {
        self.torque
            .iter()
            .zip(self.dq.iter())
            .map(|(t, w)| (t * w).abs())
            .sum()
    }

    /// Which feet touch the ground, in [`LegId::ALL`] order.
    pub fn contacts(&self) -> [bool; NUM_LEGS] {
        self.feet.map(|f| f.in_contact)
    }
}
