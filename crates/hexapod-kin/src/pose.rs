//! Body pose in the world and the frames in which positions are given.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use crate::KinError;

/// The frame a position, velocity or Jacobian is expressed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame<'a> {
    /// The leg's hip frame (the paper's frame 0): origin on the coxa axis at the coxa joint,
    /// z up along the coxa axis, x along the leg's mounting direction (the body frame turned by
    /// the leg's mounting yaw, Eq. 2).
    Hip,
    /// The body frame: origin at the body centre, x forward, y left, z up (REP 103).
    Body,
    /// The world frame (z up), with the body at the given pose.
    World(&'a BodyPose),
}

/// Pose of the body frame in the world: `p_world = rotation * p_body + position`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    /// Body origin in the world frame (m).
    pub position: Vector3<f64>,
    /// Orientation of the body frame in the world frame.
    pub rotation: UnitQuaternion<f64>,
}

impl Default for BodyPose {
    fn default() -> Self {
        Self::identity()
    }
}

impl BodyPose {
    /// The body at the world origin, level and facing +x.
    pub fn identity() -> Self {
        Self {
            position: Vector3::zeros(),
            rotation: UnitQuaternion::identity(),
        }
    }

    /// Pose from a position (m) and ROS roll, pitch, yaw (rad):
    /// `R = Rz(yaw) * Ry(pitch) * Rx(roll)`, roll about x (forward), pitch about y (left),
    /// yaw about z (up).
    ///
    /// The paper's body-to-global matrix (after its Table 1) is `Rz(gamma) Rx(beta) Ry(alpha)`
    /// with its alpha named roll but turning about y and beta named pitch but turning about x
    /// (see [`BodyPose::from_paper_angles`]). So the paper's alpha is a pitch here and its beta
    /// a roll, and the two agree exactly when only one of roll and pitch is non-zero; with both,
    /// the paper applies roll after pitch and this convention pitch after roll.
    pub fn from_rpy(position: Vector3<f64>, roll: f64, pitch: f64, yaw: f64) -> Self {
        Self {
            position,
            rotation: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        }
    }

    /// Pose from the paper's angles: `R = Rz(gamma) * Rx(beta) * Ry(alpha)`, which is the
    /// paper's printed body-to-global matrix with entry (2,1) corrected to
    /// `c(alpha) s(gamma) + c(gamma) s(alpha) s(beta)` (`docs/paper-errata.md`).
    pub fn from_paper_angles(position: Vector3<f64>, alpha: f64, beta: f64, gamma: f64) -> Self {
        let rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), gamma)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), beta)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), alpha);
        Self {
            position,
            rotation: UnitQuaternion::from_rotation_matrix(&rotation),
        }
    }

    /// ROS roll, pitch, yaw (rad) of this pose, as in [`BodyPose::from_rpy`]; pitch in
    /// `[-pi/2, pi/2]`.
    pub fn rpy(&self) -> (f64, f64, f64) {
        self.rotation.euler_angles()
    }

    /// A point given in the body frame, expressed in the world frame (m).
    pub fn body_to_world(&self, p_body: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p_body + self.position
    }

    /// A point given in the world frame, expressed in the body frame (m).
    pub fn world_to_body(&self, p_world: &Vector3<f64>) -> Vector3<f64> {
        self.rotation
            .inverse_transform_vector(&(p_world - self.position))
    }

    /// Checks that every component is finite ([`KinError::NonFinite`] otherwise).
    pub fn check_finite(&self) -> Result<(), KinError> {
        let q = self.rotation.quaternion();
        let values = self.position.iter().chain(q.coords.iter());
        match values.copied().find(|v| !v.is_finite()) {
            None => Ok(()),
            Some(value) => Err(KinError::NonFinite {
                what: "body pose".to_owned(),
                value,
            }),
        }
    }
}
