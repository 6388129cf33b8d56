//! Spatial (6D) vectors and transforms, with the linear part first as Pinocchio orders them:
//! a motion is `[v; w]` (velocity of the frame's origin, angular velocity) and a force
//! `[f; n]` (force, moment about the frame's origin), both in the coordinates of a frame.

use nalgebra::{Isometry3, Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion (twist or spatial acceleration) in a frame's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Linear part: velocity of the frame's origin (m/s) or its spatial-acceleration part.
    pub linear: Vector3<f64>,
    /// Angular velocity (rad/s) or angular acceleration (rad/s^2).
    pub angular: Vector3<f64>,
}

/// A spatial force (wrench) in a frame's coordinates, moment about the frame's origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Force (N).
    pub linear: Vector3<f64>,
    /// Moment about the frame's origin (N.m).
    pub angular: Vector3<f64>,
}

impl Motion {
    /// Spatial cross product for motions, `self x m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// Spatial cross product for forces, `self x* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    fn add(self, m: Motion) -> Motion {
        Motion {
            linear: self.linear + m.linear,
            angular: self.angular + m.angular,
        }
    }
}

impl Force {
    /// The force `[linear; angular]` as a 6-vector.
    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    fn add(self, f: Force) -> Force {
        Force {
            linear: self.linear + f.linear,
            angular: self.angular + f.angular,
        }
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    fn sub(self, f: Force) -> Force {
        Force {
            linear: self.linear - f.linear,
            angular: self.angular - f.angular,
        }
    }
}

/// The change of coordinates from a parent frame to a child frame whose pose in the parent is
/// `(R, p)`: motions map as `[R^T (v - p x w); R^T w]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// `R`: orientation of the child frame in the parent frame.
    pub rotation: Matrix3<f64>,
    /// `p`: child origin in parent coordinates (m).
    pub translation: Vector3<f64>,
}

impl Transform {
    /// The transform of a child frame that coincides with its parent.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// The transform of a child frame with pose `pose` in its parent.
    pub fn from_isometry(pose: &Isometry3<f64>) -> Self {
        Self {
            rotation: pose.rotation.to_rotation_matrix().into_inner(),
            translation: pose.translation.vector,
        }
    }

    /// `self * child`: the pose of the grandchild in this transform's parent.
    #[inline]
    pub fn compose(&self, child: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * child.rotation,
            translation: self.translation + self.rotation * child.translation,
        }
    }

    /// A point given in the child frame, in the parent frame.
    #[inline]
    pub fn point_to_parent(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// A motion given in parent coordinates, in child coordinates.
    #[inline]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            linear: self
                .rotation
                .tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            angular: self.rotation.tr_mul(&m.angular),
        }
    }

    /// A force given in child coordinates, in parent coordinates (moment about the parent's
    /// origin).
    #[inline]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }
}

/// Mass properties of a rigid body in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, body-frame axes (kg.m^2).
    pub inertia: Matrix3<f64>,
}

impl RigidInertia {
    /// Momentum `I m` of the body moving with the spatial velocity `m` (body frame).
    #[inline]
    pub fn momentum(&self, m: &Motion) -> Force {
        let linear = self.mass * (m.linear + m.angular.cross(&self.com));
        Force {
            linear,
            angular: self.inertia * m.angular + self.com.cross(&linear),
        }
    }
}

/// Mass properties of a set of rigid bodies about the origin of one frame (10 numbers rather
/// than a 6x6 matrix): a link's, or the whole robot's in the mass matrix's base block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Composite {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` (kg.m), frame coordinates.
    pub first_moment: Vector3<f64>,
    /// Inertia tensor about the frame's origin (kg.m^2), frame axes.
    pub inertia: Matrix3<f64>,
}

impl Composite {
    /// The composite of one body.
    pub fn from_rigid(body: &RigidInertia) -> Self {
        let c = body.com;
        Self {
            mass: body.mass,
            first_moment: body.mass * c,
            inertia: body.inertia
                + body.mass
                    * (Matrix3::from_diagonal_element(c.norm_squared()) - c * c.transpose()),
        }
    }

    /// The 6x6 spatial inertia `[[m 1, -[h]x], [[h]x, I]]` (`[linear; angular]`).
    pub fn matrix(&self) -> Matrix6<f64> {
        let h = self.first_moment.cross_matrix();
        let mut i = Matrix6::zeros();
        i.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        i.fixed_view_mut::<3, 3>(0, 0).scale_mut(self.mass);
        i.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        i.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
        i.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.inertia);
        i
    }
}

impl std::ops::AddAssign for Composite {
    fn add_assign(&mut self, other: Composite) {
        self.mass += other.mass;
        self.first_moment += other.first_moment;
        self.inertia += other.inertia;
    }
}

/// The sine and cosine of `rotation` if it turns about z only (exactly), else `None`.
pub(crate) fn z_turn(rotation: &Matrix3<f64>) -> Option<(f64, f64)> {
    let (c, s) = (rotation[(0, 0)], rotation[(1, 0)]);
    #[rustfmt::skip]
    let about_z = Matrix3::new(
        c,   -s,  0.0,
        s,    c,  0.0,
        0.0, 0.0, 1.0,
    );
    (*rotation == about_z).then_some((s, c))
}

/// The sine and cosine of `rotation` if it turns about x only (exactly), else `None`.
pub(crate) fn x_turn(rotation: &Matrix3<f64>) -> Option<(f64, f64)> {
    let (c, s) = (rotation[(1, 1)], rotation[(2, 1)]);
    #[rustfmt::skip]
    let about_x = Matrix3::new(
        1.0, 0.0, 0.0,
        0.0, c,   -s,
        0.0, s,    c,
    );
    (*rotation == about_x).then_some((s, c))
}
