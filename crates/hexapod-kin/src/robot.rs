//! The robot model: compiled once from a URDF ([`crate::compile`]), then read-only.

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Unit, UnitQuaternion, Vector3};

use crate::compile::{FootSource, LoadOptions, RobotReport};
use crate::{Frame, JointVector, LegId, NUM_LEGS, UrdfError};

/// Angles (rad) of each leg's closed form in the standing pose: femur level and tibia
/// vertical, the foot `Lc + Lf` out from the hip and `Lt` below it (for the PhantomX,
/// 134 mm and 140 mm: the check value of `docs/paper-errata.md`). For the PhantomX these are
/// its joint angles; another robot's are these through its [`AngleMap`].
pub const STANDING_LEG_ANGLES: [f64; 3] = [0.0, 0.0, -std::f64::consts::FRAC_PI_2];

/// The built-in robot description, `assets/phantomx.urdf`.
const PHANTOMX_URDF: &str = include_str!("../../../assets/phantomx.urdf");

/// The heaviest link (kg) a robot may have: 10 t, far above any walking machine's part; more
/// is a typo or a unit error, and the simulation's sums overflow near 1e308.
pub const MAX_LINK_MASS: f64 = 1e4;
/// The largest principal moment of inertia (kg.m^2) a link may have (a 10 t mass at 1 m).
pub const MAX_LINK_INERTIA: f64 = 1e4;

/// Limits of one revolute joint, from its URDF `<limit>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest angle (rad).
    pub lower: f64,
    /// Highest angle (rad).
    pub upper: f64,
    /// Largest torque the actuator gives (N.m).
    pub effort: f64,
    /// Largest speed of the actuator (rad/s).
    pub velocity: f64,
}

impl JointLimits {
    /// Whether `angle` (rad) lies within `[lower, upper]`.
    pub fn contains(&self, angle: f64) -> bool {
        (self.lower..=self.upper).contains(&angle)
    }
}

/// One revolute joint of a leg, in the toolkit's frames: the joint frame turned from the
/// URDF's so that its axis is `+z` (the same joint angle turns the same way).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Pose of the joint frame in the parent's (turned) frame at zero angle: the URDF
    /// `<origin>` with fixed links between them composed in, and both frames turned.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame (unit; always `+z`).
    pub axis: Unit<Vector3<f64>>,
    /// Angle, effort and velocity limits.
    pub limits: JointLimits,
}

/// Mass properties of a link, in the link's frame (which is the frame of the joint that moves
/// it, the DH frame for the PhantomX's leg links).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, link-frame axes (kg.m^2).
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// No mass.
    pub const ZERO: Inertial = Inertial {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// The same body seen from a frame in which this one has pose `pose`.
    pub fn moved(&self, pose: &Isometry3<f64>) -> Inertial {
        let r = pose.rotation.to_rotation_matrix();
        Inertial {
            mass: self.mass,
            com: (pose * nalgebra::Point3::from(self.com)).coords,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// The two bodies (in one frame) as one: masses summed, the centre their weighted mean,
    /// the inertias about it by the parallel-axis theorem.
    pub fn combined(&self, other: &Inertial) -> Inertial {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return Inertial::ZERO;
        }
        if other.mass == 0.0 {
            return *self;
        }
        if self.mass == 0.0 {
            return *other;
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shifted = |m: f64, d: Vector3<f64>| {
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
        };
        Inertial {
            mass,
            com,
            inertia: self.inertia
                + other.inertia
                + shifted(self.mass, self.com - com)
                + shifted(other.mass, other.com - com),
        }
    }
}

/// A collision shape of a link, in the link's (turned) frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Pose of the shape in the link frame (its centre; cylinders and capsules along its z).
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// A URDF collision shape (m).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box of edge lengths `size`.
    Box {
        /// Edge lengths along x, y, z (m).
        size: Vector3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// A capsule along z: a cylinder of `length` with hemispherical ends.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// A mesh file, as the URDF names it (unresolved).
    Mesh {
        /// The URDF's file name (`package://`, relative or absolute).
        filename: String,
        /// Scale along x, y, z.
        scale: Vector3<f64>,
    },
}

/// A rigid body of the model: a URDF link with the links fixed to it merged in.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF name of the link whose frame the body has.
    pub name: String,
    /// Mass properties of the whole body (every merged link), in its frame.
    pub inertial: Inertial,
    /// Collision shapes of the whole body, in its frame.
    pub collisions: Vec<Collision>,
    /// URDF names of the links merged into it by fixed joints.
    pub merged: Vec<String>,
}

/// How a leg's joint angles `q` map to the angles `theta` of its closed form:
/// `theta_k = sign_k q_k + offset_k`. The identity for the PhantomX, whose joint frames are
/// the paper's DH frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleMap {
    /// `+1` or `-1` for each of coxa, femur, tibia.
    pub sign: [f64; 3],
    /// Offsets (rad): each closed-form angle at zero joint angle.
    pub offset: [f64; 3],
}

impl AngleMap {
    /// `theta = q`.
    pub const IDENTITY: AngleMap = AngleMap {
        sign: [1.0; 3],
        offset: [0.0; 3],
    };

    /// Whether this is [`AngleMap::IDENTITY`].
    #[inline]
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// The closed form's angles (rad) of joint angles `q` (rad).
    #[inline]
    pub fn to_theta(&self, q: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.sign[k] * q[k] + self.offset[k])
    }

    /// The joint angles (rad) of closed-form angles `theta` (rad), not wrapped.
    #[inline]
    pub fn to_joint(&self, theta: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| self.sign[k] * (theta[k] - self.offset[k]))
    }
}

/// A joint of the URDF as written (for drawing the user's robot from its own file).
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// Joint name.
    pub name: String,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// The URDF `<origin>`: the child frame in the parent's at zero angle.
    pub origin: Isometry3<f64>,
    /// The URDF `<axis>` (unit; `+z` for joints that do not move).
    pub axis: Unit<Vector3<f64>>,
    /// Index in a [`JointVector`] of the coordinate that turns it; `None` for joints that do
    /// not move (fixed, or held as extra).
    pub coordinate: Option<usize>,
}

impl UrdfJoint {
    /// The child link's pose in the parent's (URDF frames) at the joint angles `q` (rad).
    pub fn pose(&self, q: &JointVector) -> Isometry3<f64> {
        match self.coordinate {
            Some(i) => {
                self.origin
                    * Isometry3::from_parts(
                        nalgebra::Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&self.axis, q[i]),
                    )
            }
            None => self.origin,
        }
    }
}

/// Segment lengths of a leg (the paper's Table 1 `a_{i-1}`), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLengths {
    /// Coxa length `Lc`: coxa axis to femur axis (m).
    pub coxa: f64,
    /// Femur length `Lf`: femur axis to tibia axis (m).
    pub femur: f64,
    /// Tibia length `Lt`: tibia axis to foot (m).
    pub tibia: f64,
}

impl LegLengths {
    /// Smallest distance from the femur joint to the foot that the leg can reach, `|Lf - Lt|` (m).
    pub fn min_reach(&self) -> f64 {
        (self.femur - self.tibia).abs()
    }

    /// Largest distance from the femur joint to the foot, `Lf + Lt` (m).
    pub fn max_reach(&self) -> f64 {
        self.femur + self.tibia
    }
}

/// One leg: where it is mounted, its closed form's lengths and angle map, and its joints and
/// links. A read-only view of a validated model: change the URDF and load it again rather
/// than a copy's fields.
///
/// The closed form, in the hip frame (origin on the coxa axis at the femur axis' height, x
/// out towards the foot at zero coxa angle, z up): with `theta` the [`AngleMap`] of the joint
/// angles, `r = Lc + Lf cos t2 + Lt cos(t2 + t3)`, `z = Lf sin t2 + Lt sin(t2 + t3)`, the foot
/// is `Rz(t1) (r, d, z)`, `d` the lateral offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Which leg.
    pub id: LegId,
    /// Origin of the hip frame (on the coxa axis) in the body frame (m).
    pub hip_position: Vector3<f64>,
    /// Mounting yaw of the hip frame about the body's z axis (rad), the paper's `gamma_k`.
    pub hip_yaw: f64,
    /// Segment lengths of the closed form.
    pub lengths: LegLengths,
    /// Joint angles to the closed form's angles.
    pub angle_map: AngleMap,
    /// The foot's offset along the femur axis from the plane of the coxa axis (m), `d`.
    pub lateral_offset: f64,
    /// Coxa, femur and tibia joints.
    pub joints: [Joint; 3],
    /// Coxa, femur and tibia bodies, each in its joint's (turned) frame.
    pub links: [Link; 3],
    /// Name of the foot frame: its URDF link, or `<last link>_foot` where the URDF has none.
    pub foot_name: String,
    /// Pose of the foot frame in the tibia frame (a translation: the foot point).
    pub foot_origin: Isometry3<f64>,
    /// Radius of the foot's contact sphere, centred on the foot point (m).
    pub foot_radius: f64,
    /// How the foot point was found.
    pub foot_source: FootSource,
    /// The turn of each link's frame from its URDF frame (taking `+z` to the URDF axis).
    pub urdf_turns: [UnitQuaternion<f64>; 3],
    /// The exact chain, where the closed form is only approximate (axes off its structure
    /// by more than rounding): forward kinematics and Jacobian from it, inverse kinematics
    /// from the closed form polished on it. `None` where the closed form is exact.
    pub(crate) chain: Option<crate::chain::ChainKinematics>,
    /// `cos(hip_yaw)`.
    pub(crate) hip_cos: f64,
    /// `sin(hip_yaw)`.
    pub(crate) hip_sin: f64,
}

impl Leg {
    /// Whether the closed form is exact for this leg (its joint axes have the structure to
    /// rounding); if not, the kinematics runs on the exact chain (see [`Leg`]).
    pub fn closed_form_is_exact(&self) -> bool {
        self.chain.is_none()
    }

    /// The leg of `structure` (from the compiler).
    #[allow(
        clippy::too_many_arguments,
        reason = "the compiler's parts, named at its one call"
    )]
    pub(crate) fn new(
        id: LegId,
        structure: &crate::compile::Structure,
        joints: [Joint; 3],
        links: [Link; 3],
        foot_name: String,
        foot: Vector3<f64>,
        foot_radius: f64,
        foot_source: FootSource,
        urdf_turns: [UnitQuaternion<f64>; 3],
    ) -> Leg {
        let chain = (!structure.exact).then(|| {
            let hip = Isometry3::from_parts(
                nalgebra::Translation3::from(structure.hip_position),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), structure.hip_yaw),
            );
            let origins = joints.each_ref().map(|j| j.origin);
            crate::chain::ChainKinematics::new(&hip, &origins, &foot)
        });
        Leg {
            chain,
            id,
            hip_position: structure.hip_position,
            hip_yaw: structure.hip_yaw,
            lengths: structure.lengths,
            angle_map: structure.angle_map,
            lateral_offset: structure.lateral_offset,
            joints,
            links,
            foot_name,
            foot_origin: Isometry3::translation(foot.x, foot.y, foot.z),
            foot_radius,
            foot_source,
            urdf_turns,
            hip_cos: structure.hip_yaw.cos(),
            hip_sin: structure.hip_yaw.sin(),
        }
    }
}

/// The hexapod model, compiled from a URDF and validated: the body, six legs of three
/// revolute joints each, in the order of [`LegId::ALL`]. It serializes as its URDF text with
/// the options it was read with (and deserializes by compiling them again).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "RobotSource", try_from = "RobotSource")]
pub struct Robot {
    name: String,
    base: Link,
    legs: [Leg; NUM_LEGS],
    total_mass: f64,
    urdf: String,
    options: LoadOptions,
    report: RobotReport,
    urdf_joints: Vec<UrdfJoint>,
    body_in_root: Isometry3<f64>,
    standing: JointVector,
}

/// What a [`Robot`] is compiled from: a URDF text and the options; as data, either the text
/// alone (read with the default options) or both.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum RobotSource {
    /// A URDF text, read with [`LoadOptions::default`].
    Text(String),
    /// A URDF text and the options to read it with.
    WithOptions {
        /// The URDF text.
        urdf: String,
        /// The options.
        options: LoadOptions,
    },
}

impl From<Robot> for RobotSource {
    /// The robot's URDF text, with its options where they are not the default.
    fn from(robot: Robot) -> RobotSource {
        if robot.options == LoadOptions::default() {
            RobotSource::Text(robot.urdf)
        } else {
            RobotSource::WithOptions {
                urdf: robot.urdf,
                options: robot.options,
            }
        }
    }
}

impl TryFrom<RobotSource> for Robot {
    type Error = UrdfError;

    /// The robot compiled from its source.
    fn try_from(source: RobotSource) -> Result<Robot, UrdfError> {
        match source {
            RobotSource::Text(text) => Robot::from_urdf_str(&text),
            RobotSource::WithOptions { urdf, options } => {
                Robot::from_urdf_str_with(&urdf, &options)
            }
        }
    }
}

impl Robot {
    /// The PhantomX AX-12 of the paper, from the built-in `assets/phantomx.urdf`.
    pub fn phantomx() -> Robot {
        // The built-in file is loaded and validated by this crate's tests, so this cannot fail.
        Self::from_urdf_str(PHANTOMX_URDF).expect("the built-in assets/phantomx.urdf is valid")
    }

    /// Reads and compiles a URDF file with the default options.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Robot, UrdfError> {
        Self::from_urdf_file_with(path, &LoadOptions::default())
    }

    /// Reads and compiles a URDF file with `options`.
    pub fn from_urdf_file_with(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<Robot, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| UrdfError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str_with(&text, options)
    }

    /// Parses (with urdf-rs) and compiles a URDF document with the default options: any
    /// names and joint frames; the body is the root link (or the first with mass under an
    /// empty root), the legs are the six chains of three revolute joints that leave it (see
    /// [`crate::compile`]).
    pub fn from_urdf_str(text: &str) -> Result<Robot, UrdfError> {
        Self::from_urdf_str_with(text, &LoadOptions::default())
    }

    /// [`Robot::from_urdf_str`] with `options` (foot points, mass repairs).
    pub fn from_urdf_str_with(text: &str, options: &LoadOptions) -> Result<Robot, UrdfError> {
        crate::compile::compile(text, options)
    }

    /// The robot of the compiler's parts.
    #[allow(
        clippy::too_many_arguments,
        reason = "the compiler's parts, named at its one call"
    )]
    pub(crate) fn from_parts(
        name: String,
        base: Link,
        legs: [Leg; NUM_LEGS],
        urdf: String,
        options: LoadOptions,
        report: RobotReport,
        urdf_joints: Vec<UrdfJoint>,
        body_in_root: Isometry3<f64>,
    ) -> Robot {
        let total_mass = base.inertial.mass
            + legs
                .iter()
                .flat_map(|leg| leg.links.iter())
                .map(|link| link.inertial.mass)
                .sum::<f64>();
        let mut robot = Robot {
            name,
            base,
            legs,
            total_mass,
            urdf,
            options,
            report,
            urdf_joints,
            body_in_root,
            standing: JointVector::zeros(),
        };
        robot.standing = robot.level_standing_pose();
        robot
    }

    /// The standing pose: each leg's closed form at [`STANDING_LEG_ANGLES`] (femur level,
    /// tibia vertical); where the hips are not at one height, the higher legs' feet are moved
    /// down to the lowest foot's level (by the inverse kinematics, if they reach it).
    fn level_standing_pose(&self) -> JointVector {
        let mut q = JointVector::zeros();
        for (i, leg) in self.legs.iter().enumerate() {
            let angles = leg.angle_map.to_joint(STANDING_LEG_ANGLES);
            for k in 0..3 {
                q[3 * i + k] = if leg.angle_map.is_identity() {
                    angles[k]
                } else {
                    crate::compile::wrap(angles[k])
                };
            }
        }
        let feet = self.feet_positions(&q, Frame::Body);
        let lowest = feet.iter().map(|f| f.z).fold(f64::INFINITY, f64::min);
        for leg in LegId::ALL {
            let foot = feet[leg.index()];
            if foot.z - lowest > 1e-12 {
                let target = Vector3::new(foot.x, foot.y, lowest);
                if let Ok(angles) = self.leg_ik(leg, &target, Frame::Body) {
                    q.fixed_rows_mut::<3>(3 * leg.index()).copy_from(&angles);
                }
            }
        }
        q
    }

    /// The URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The body, with its mass properties in the body frame (its URDF link's frame).
    pub fn base(&self) -> &Link {
        &self.base
    }

    /// The six legs, in the order of [`LegId::ALL`].
    pub fn legs(&self) -> &[Leg; NUM_LEGS] {
        &self.legs
    }

    /// One leg.
    pub fn leg(&self, id: LegId) -> &Leg {
        &self.legs[id.index()]
    }

    /// Mass of the body and all 18 leg bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// The URDF text this model was built from (for logs and other tools).
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// The options the URDF was read with.
    pub fn options(&self) -> &LoadOptions {
        &self.options
    }

    /// What the loader understood and chose: merged links, extra joints, repairs, warnings.
    pub fn report(&self) -> &RobotReport {
        &self.report
    }

    /// Every joint of the URDF as written, for drawing the robot from its own file.
    pub fn urdf_joints(&self) -> &[UrdfJoint] {
        &self.urdf_joints
    }

    /// The body link's pose in the URDF's root link (the identity when the body is the
    /// root; else the fixed joints between them).
    pub fn body_in_root(&self) -> &Isometry3<f64> {
        &self.body_in_root
    }

    /// The standing pose (rad, leg-major): femur level and tibia vertical in every leg's
    /// closed form, the feet on one level (see [`STANDING_LEG_ANGLES`]).
    pub fn standing_pose(&self) -> JointVector {
        self.standing
    }

    /// This robot carrying a payload: a point mass of `mass` kg (> 0, finite) at `com` (m,
    /// body frame) fixed to the body, merged into the body link's `<inertial>` (its mass,
    /// centre and inertia about the new centre, by the parallel-axis theorem). The URDF of the
    /// result says so ([`Robot::urdf`]), so that every engine and tool sees the same robot.
    pub fn with_payload(&self, mass: f64, com: &Vector3<f64>) -> Result<Robot, UrdfError> {
        if !(mass > 0.0 && mass <= MAX_LINK_MASS) {
            return Err(UrdfError::BadParameter {
                what: "payload mass (kg)".to_owned(),
                value: mass,
                allowed: "a number in (0, 1e4] (MAX_LINK_MASS)",
            });
        }
        for (axis, value) in ["x", "y", "z"].iter().zip(com.iter()) {
            if !value.is_finite() || value.abs() > 10.0 {
                return Err(UrdfError::BadParameter {
                    what: format!("payload centre {axis} (m)"),
                    value: *value,
                    allowed: "a finite number within 10 m of the body origin",
                });
            }
        }
        let name = self.base.name.clone();
        self.edited(|urdf| {
            let link = find_link(urdf, &name)?;
            let own = crate::compile::read_inertial(link)?;
            let point = Inertial {
                mass,
                com: *com,
                inertia: Matrix3::zeros(),
            };
            let both = own.combined(&point);
            set_inertial(link, both.mass, &both.com, &both.inertia);
            Ok(())
        })
    }

    /// This robot with every link's mass and inertia multiplied by `factor` (> 0, finite):
    /// the same shapes, denser or lighter.
    pub fn with_mass_scale(&self, factor: f64) -> Result<Robot, UrdfError> {
        check_parameter("mass scale", factor, "a finite number > 0")?;
        self.edited(|urdf| {
            for link in &mut urdf.links {
                scale_inertial(link, factor);
            }
            Ok(())
        })
    }

    /// This robot with link `link` (a URDF link name with mass) of `mass` kg (> 0, finite),
    /// its inertia scaled with it and its centre of mass where it was.
    pub fn with_link_mass(&self, link: &str, mass: f64) -> Result<Robot, UrdfError> {
        check_parameter(
            &format!("mass of link '{link}' (kg)"),
            mass,
            "a finite number > 0",
        )?;
        self.edited(|urdf| {
            let urdf_link = find_link(urdf, link)?;
            let old = urdf_link.inertial.mass.value;
            if old <= 0.0 {
                return Err(UrdfError::MassOutOfRange {
                    link: link.to_owned(),
                    mass: old,
                });
            }
            scale_inertial(urdf_link, mass / old);
            urdf_link.inertial.mass.value = mass;
            Ok(())
        })
    }

    /// This robot with every leg joint's effort limit, the servo's stall torque (N.m), set to
    /// `effort` (> 0, finite); for example a stronger or weaker servo than the AX-12's 1.5.
    pub fn with_joint_effort(&self, effort: f64) -> Result<Robot, UrdfError> {
        check_parameter("joint effort (N.m)", effort, "a finite number > 0")?;
        let joints: Vec<String> = self
            .legs
            .iter()
            .flat_map(|leg| leg.joints.iter())
            .map(|joint| joint.name.clone())
            .collect();
        self.edited(|urdf| {
            for joint in urdf.joints.iter_mut().filter(|j| joints.contains(&j.name)) {
                joint.limit.effort = effort;
            }
            Ok(())
        })
    }

    /// The robot of this robot's URDF after `edit`, written out and compiled again with the
    /// same options.
    fn edited(
        &self,
        edit: impl FnOnce(&mut urdf_rs::Robot) -> Result<(), UrdfError>,
    ) -> Result<Robot, UrdfError> {
        let to_error = |e: urdf_rs::UrdfError| UrdfError::Parse {
            message: e.to_string(),
        };
        let mut urdf = urdf_rs::read_from_string(&self.urdf).map_err(to_error)?;
        edit(&mut urdf)?;
        Robot::from_urdf_str_with(
            &urdf_rs::write_to_string(&urdf).map_err(to_error)?,
            &self.options,
        )
    }
}

/// `value` of the parameter `what` if it is finite and > 0.
fn check_parameter(what: &str, value: f64, allowed: &'static str) -> Result<(), UrdfError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(UrdfError::BadParameter {
            what: what.to_owned(),
            value,
            allowed,
        })
    }
}

/// The URDF link `name`.
fn find_link<'a>(
    urdf: &'a mut urdf_rs::Robot,
    name: &str,
) -> Result<&'a mut urdf_rs::Link, UrdfError> {
    urdf.links
        .iter_mut()
        .find(|l| l.name == name)
        .ok_or_else(|| UrdfError::MissingLink {
            name: name.to_owned(),
        })
}

/// Sets `link`'s inertial to `mass` (kg) at `com` (m, link frame) with `inertia` (kg.m^2,
/// about the centre, link-frame axes).
fn set_inertial(link: &mut urdf_rs::Link, mass: f64, com: &Vector3<f64>, inertia: &Matrix3<f64>) {
    let inertial = &mut link.inertial;
    inertial.mass.value = mass;
    inertial.origin.xyz = urdf_rs::Vec3([com.x, com.y, com.z]);
    inertial.origin.rpy = urdf_rs::Vec3([0.0; 3]);
    let i = &mut inertial.inertia;
    (i.ixx, i.ixy, i.ixz) = (inertia[(0, 0)], inertia[(0, 1)], inertia[(0, 2)]);
    (i.iyy, i.iyz, i.izz) = (inertia[(1, 1)], inertia[(1, 2)], inertia[(2, 2)]);
}

/// Multiplies `link`'s mass and inertia by `factor`.
fn scale_inertial(link: &mut urdf_rs::Link, factor: f64) {
    let inertial = &mut link.inertial;
    inertial.mass.value *= factor;
    let i = &mut inertial.inertia;
    for value in [
        &mut i.ixx, &mut i.ixy, &mut i.ixz, &mut i.iyy, &mut i.iyz, &mut i.izz,
    ] {
        *value *= factor;
    }
}
