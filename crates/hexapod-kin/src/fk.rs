//! Forward kinematics: the paper's closed form (Eq. 1 with Table 1, then Eq. 2 and the
//! body-to-world pose), and the same chain composed from the URDF joint transforms.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::ik::ToHip;
use crate::jacobian::LegTerms;
use crate::{Frame, JointVector, Leg, LegId, NUM_LEGS, Robot};

impl Leg {
    /// Foot position in the hip frame (m) for joint angles `q` = (coxa, femur, tibia) (rad):
    /// `(r cos t1 - d sin t1, r sin t1 + d cos t1, z)` with `r = Lc + Lf cos t2 + Lt cos(t2 +
    /// t3)` and `z = Lf sin t2 + Lt sin(t2 + t3)` (Eq. 1 with Table 1; `t` the closed form's
    /// angles of `q`, `d` the lateral offset, 0 for the PhantomX).
    #[inline]
    pub fn foot_in_hip(&self, q: &Vector3<f64>) -> Vector3<f64> {
        match &self.chain {
            None => LegTerms::new(self, q).foot(),
            Some(chain) => chain.foot(q),
        }
    }

    /// A vector given in the hip frame, expressed in the body frame (rotation by the mounting
    /// yaw only).
    #[inline]
    pub fn hip_vector_to_body(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let (c, s) = (self.hip_cos, self.hip_sin);
        Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
    }

    /// A point given in the hip frame, expressed in the body frame (Eq. 2, with its (3,3)
    /// entry 1 and the hip's height as z translation).
    #[inline]
    pub fn hip_to_body(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.hip_vector_to_body(p) + self.hip_position
    }

    /// A point given in the body frame, expressed in the hip frame.
    #[inline]
    pub fn body_to_hip(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from(ToHip::new(self, Frame::Body).apply([p.x, p.y, p.z]))
    }

    /// Poses in the body frame of the coxa, femur, tibia and foot frames, composed from the
    /// URDF joint origins and axes (`origin_k * Rot(axis_k, q_k)`): the generic chain, an
    /// independent path to the same foot position as [`Leg::foot_in_hip`].
    pub fn link_frames(&self, q: &Vector3<f64>) -> [Isometry3<f64>; 4] {
        let mut frames = [Isometry3::identity(); 4];
        let mut pose = Isometry3::identity();
        for (k, joint) in self.joints.iter().enumerate() {
            let turn = UnitQuaternion::from_axis_angle(&joint.axis, q[k]);
            pose = pose * joint.origin * Isometry3::from_parts(Translation3::identity(), turn);
            frames[k] = pose;
        }
        frames[3] = pose * self.foot_origin;
        frames
    }
}

impl Robot {
    /// Position of the foot of `leg` (m) for its joint angles `q` = (coxa, femur, tibia)
    /// (rad), in `frame` (with [`Frame::World`], the body at the given pose). Non-finite angles
    /// give non-finite positions.
    pub fn foot_position(&self, leg: LegId, q: &Vector3<f64>, frame: Frame) -> Vector3<f64> {
        let leg = self.leg(leg);
        let hip = leg.foot_in_hip(q);
        match frame {
            Frame::Hip => hip,
            Frame::Body => leg.hip_to_body(&hip),
            Frame::World(pose) => pose.body_to_world(&leg.hip_to_body(&hip)),
        }
    }

    /// Positions of all six feet (m, in `frame`) for the 18 joint angles `q` (rad, leg-major),
    /// in the order of [`LegId::ALL`]. With [`Frame::Hip`] each foot is in its own hip frame.
    pub fn feet_positions(&self, q: &JointVector, frame: Frame) -> [Vector3<f64>; NUM_LEGS] {
        LegId::ALL.map(|leg| {
            let i = 3 * leg.index();
            self.foot_position(leg, &q.fixed_rows::<3>(i).into_owned(), frame)
        })
    }
}
