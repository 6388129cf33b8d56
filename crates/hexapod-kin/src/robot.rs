//! The robot model: built once from a URDF, validated, then read-only.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::{JointVector, LegId, NUM_LEGS, UrdfError};

/// Joint angles (coxa, femur, tibia; rad) of each leg in the standing pose: femur level and
/// tibia vertical, the foot `Lc + Lf` out from the hip and `Lt` below it (for the PhantomX,
/// 134 mm and 140 mm: the check value of `docs/paper-errata.md`).
pub const STANDING_LEG_ANGLES: [f64; 3] = [0.0, 0.0, -std::f64::consts::FRAC_PI_2];

/// The built-in robot description, `assets/phantomx.urdf`.
const PHANTOMX_URDF: &str = include_str!("../../../assets/phantomx.urdf");

/// Name of the floating body link.
const BASE_LINK: &str = "base_link";

/// Tolerance (rad, and m for offsets that must vanish) for the DH structure of the URDF.
const DH_TOLERANCE: f64 = 1e-9;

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

/// One revolute joint of a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name, `legN_<coxa|femur|tibia>_joint`.
    pub name: String,
    /// Pose of the joint frame in the parent link's frame at zero angle (URDF `<origin>`).
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame (unit; `+z` for this model).
    pub axis: Unit<Vector3<f64>>,
    /// Angle, effort and velocity limits.
    pub limits: JointLimits,
}

/// Mass properties of a link, in the link's frame (which is the frame of the joint that moves
/// it, the DH frame for the leg links).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, link-frame axes (kg.m^2).
    pub inertia: Matrix3<f64>,
}

/// A rigid link with mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// Mass properties.
    pub inertial: Inertial,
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

/// One leg: where it is mounted, its DH lengths, and its URDF joints and links. A read-only
/// view of a validated model: change the URDF and load it again rather than a copy's fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Which leg.
    pub id: LegId,
    /// Origin of the hip frame (on the coxa axis) in the body frame (m).
    pub hip_position: Vector3<f64>,
    /// Mounting yaw of the hip frame about the body's z axis (rad), the paper's `gamma_k`.
    pub hip_yaw: f64,
    /// Segment lengths.
    pub lengths: LegLengths,
    /// Coxa, femur and tibia joints.
    pub joints: [Joint; 3],
    /// Coxa, femur and tibia links, each in its DH frame.
    pub links: [Link; 3],
    /// URDF name of the foot frame, `legN_foot`.
    pub foot_name: String,
    /// Pose of the foot frame in the tibia frame (a translation by the tibia length).
    pub foot_origin: Isometry3<f64>,
    /// `cos(hip_yaw)`.
    pub(crate) hip_cos: f64,
    /// `sin(hip_yaw)`.
    pub(crate) hip_sin: f64,
}

/// The hexapod model, built from a URDF and validated: the body, six legs of three revolute
/// joints each, in the order of [`LegId::ALL`]. It serializes as its URDF text (and
/// deserializes by parsing and validating it again).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct Robot {
    name: String,
    base: Link,
    legs: [Leg; NUM_LEGS],
    total_mass: f64,
    urdf: String,
}

impl From<Robot> for String {
    /// The robot's URDF text.
    fn from(robot: Robot) -> String {
        robot.urdf
    }
}

impl TryFrom<String> for Robot {
    type Error = UrdfError;

    /// The robot of a URDF text, as [`Robot::from_urdf_str`].
    fn try_from(text: String) -> Result<Robot, UrdfError> {
        Robot::from_urdf_str(&text)
    }
}

impl Robot {
    /// The PhantomX AX-12 of the paper, from the built-in `assets/phantomx.urdf`.
    pub fn phantomx() -> Robot {
        // The built-in file is loaded and validated by this crate's tests, so this cannot fail.
        Self::from_urdf_str(PHANTOMX_URDF).expect("the built-in assets/phantomx.urdf is valid")
    }

    /// Reads and validates a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Robot, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| UrdfError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text)
    }

    /// Parses (with urdf-rs) and validates a URDF document. The tree must be `base_link` with
    /// six chains `legN_coxa_joint -> legN_coxa -> legN_femur_joint -> legN_femur ->
    /// legN_tibia_joint -> legN_tibia -> legN_foot_joint -> legN_foot` (N = 1..6), nothing else,
    /// with the DH structure of the paper's Table 1, positive masses and physical inertias.
    pub fn from_urdf_str(text: &str) -> Result<Robot, UrdfError> {
        let urdf = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
            message: e.to_string(),
        })?;
        let links = index_by_name("link", urdf.links.iter().map(|l| (l.name.as_str(), l)))?;
        let joints = index_by_name("joint", urdf.joints.iter().map(|j| (j.name.as_str(), j)))?;
        check_names(&links, &joints)?;

        let base = read_link(links[BASE_LINK])?;
        let mut legs = Vec::with_capacity(NUM_LEGS);
        for id in LegId::ALL {
            legs.push(read_leg(id, &links, &joints)?);
        }
        let legs: [Leg; NUM_LEGS] = legs.try_into().expect("exactly six legs were read");
        let total_mass = base.inertial.mass
            + legs
                .iter()
                .flat_map(|leg| leg.links.iter())
                .map(|link| link.inertial.mass)
                .sum::<f64>();
        Ok(Robot {
            name: urdf.name,
            base,
            legs,
            total_mass,
            urdf: text.to_owned(),
        })
    }

    /// The URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The body link (`base_link`), with its mass properties in the body frame.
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

    /// Mass of the body and all 18 leg links (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// The URDF text this model was built from (for logs and other tools).
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// The standing pose: every leg at [`STANDING_LEG_ANGLES`] (femur level, tibia vertical).
    pub fn standing_pose(&self) -> JointVector {
        JointVector::from_fn(|i, _| STANDING_LEG_ANGLES[i % 3])
    }

    /// This robot carrying a payload: a point mass of `mass` kg (> 0, finite) at `com` (m,
    /// body frame) fixed to the body, merged into `base_link`'s `<inertial>` (its mass, centre
    /// and inertia about the new centre, by the parallel-axis theorem). The URDF of the result
    /// says so ([`Robot::urdf`]), so that every engine and tool sees the same robot.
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
        let body = self.base.inertial;
        let total = body.mass + mass;
        let centre = (body.com * body.mass + com * mass) / total;
        let shifted = |m: f64, d: Vector3<f64>| {
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
        };
        let inertia =
            body.inertia + shifted(body.mass, body.com - centre) + shifted(mass, com - centre);
        self.edited(|urdf| {
            let link = find_link(urdf, BASE_LINK)?;
            set_inertial(link, total, &centre, &inertia);
            Ok(())
        })
    }

    /// This robot with every link's mass and inertia multiplied by `factor` (> 0, finite):
    /// the same shapes, denser or lighter.
    pub fn with_mass_scale(&self, factor: f64) -> Result<Robot, UrdfError> {
        check_parameter("mass scale", factor, "a finite number > 0")?;
        let links: Vec<String> = std::iter::once(&self.base)
            .chain(self.legs.iter().flat_map(|leg| leg.links.iter()))
            .map(|link| link.name.clone())
            .collect();
        self.edited(|urdf| {
            for name in &links {
                scale_inertial(find_link(urdf, name)?, factor);
            }
            Ok(())
        })
    }

    /// This robot with link `link` (a URDF link name with mass: `base_link`, `legN_coxa`,
    /// `legN_femur`, `legN_tibia`) of `mass` kg (> 0, finite), its inertia scaled with it and
    /// its centre of mass where it was.
    pub fn with_link_mass(&self, link: &str, mass: f64) -> Result<Robot, UrdfError> {
        check_parameter(
            &format!("mass of link '{link}' (kg)"),
            mass,
            "a finite number > 0",
        )?;
        let Some(old) = std::iter::once(&self.base)
            .chain(self.legs.iter().flat_map(|leg| leg.links.iter()))
            .find(|l| l.name == link)
        else {
            return Err(UrdfError::MissingLink {
                name: link.to_owned(),
            });
        };
        let factor = mass / old.inertial.mass;
        self.edited(|urdf| {
            let urdf_link = find_link(urdf, link)?;
            scale_inertial(urdf_link, factor);
            urdf_link.inertial.mass.value = mass;
            Ok(())
        })
    }

    /// This robot with every joint's effort limit, the servo's stall torque (N.m), set to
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

    /// The robot of this robot's URDF after `edit`, written out and validated again.
    fn edited(
        &self,
        edit: impl FnOnce(&mut urdf_rs::Robot) -> Result<(), UrdfError>,
    ) -> Result<Robot, UrdfError> {
        let to_error = |e: urdf_rs::UrdfError| UrdfError::Parse {
            message: e.to_string(),
        };
        let mut urdf = urdf_rs::read_from_string(&self.urdf).map_err(to_error)?;
        edit(&mut urdf)?;
        Robot::from_urdf_str(&urdf_rs::write_to_string(&urdf).map_err(to_error)?)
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

/// The URDF names of leg `id`: links coxa, femur, tibia, foot, and the joints that move them.
fn leg_names(id: LegId) -> ([String; 4], [String; 4]) {
    let n = id.number();
    let parts = ["coxa", "femur", "tibia", "foot"];
    (
        parts.map(|p| format!("leg{n}_{p}")),
        parts.map(|p| format!("leg{n}_{p}_joint")),
    )
}

fn index_by_name<'a, T>(
    kind: &'static str,
    items: impl Iterator<Item = (&'a str, &'a T)>,
) -> Result<HashMap<&'a str, &'a T>, UrdfError> {
    let mut map = HashMap::new();
    for (name, item) in items {
        if map.insert(name, item).is_some() {
            return Err(UrdfError::DuplicateName {
                kind,
                name: name.to_owned(),
            });
        }
    }
    Ok(map)
}

/// Checks that the URDF has exactly the links and joints of the hexapod model.
fn check_names(
    links: &HashMap<&str, &urdf_rs::Link>,
    joints: &HashMap<&str, &urdf_rs::Joint>,
) -> Result<(), UrdfError> {
    let mut expected_links = vec![BASE_LINK.to_owned()];
    let mut expected_joints = Vec::new();
    for id in LegId::ALL {
        let (l, j) = leg_names(id);
        expected_links.extend(l);
        expected_joints.extend(j);
    }
    if let Some(name) = expected_joints
        .iter()
        .find(|n| !joints.contains_key(n.as_str()))
    {
        return Err(UrdfError::MissingJoint { name: name.clone() });
    }
    if let Some(name) = expected_links
        .iter()
        .find(|n| !links.contains_key(n.as_str()))
    {
        return Err(UrdfError::MissingLink { name: name.clone() });
    }
    let mut extra_joints: Vec<&str> = joints
        .keys()
        .copied()
        .filter(|n| !expected_joints.iter().any(|e| e == n))
        .collect();
    extra_joints.sort_unstable();
    if let Some(name) = extra_joints.first() {
        return Err(UrdfError::UnexpectedJoint {
            name: (*name).to_owned(),
        });
    }
    let mut extra_links: Vec<&str> = links
        .keys()
        .copied()
        .filter(|n| !expected_links.iter().any(|e| e == n))
        .collect();
    extra_links.sort_unstable();
    if let Some(name) = extra_links.first() {
        return Err(UrdfError::UnexpectedLink {
            name: (*name).to_owned(),
        });
    }
    Ok(())
}

fn check_finite(element: &str, field: &'static str, values: &[f64]) -> Result<(), UrdfError> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(UrdfError::NotFinite {
            element: element.to_owned(),
            field,
            value,
        }),
    }
}

fn pose_to_isometry(element: &str, pose: &urdf_rs::Pose) -> Result<Isometry3<f64>, UrdfError> {
    check_finite(element, "origin xyz", &pose.xyz.0)?;
    check_finite(element, "origin rpy", &pose.rpy.0)?;
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    ))
}

/// Reads a link that must carry mass: positive mass, positive-definite inertia that obeys the
/// triangle inequality. The inertia is rotated from the URDF inertial frame into the link frame.
fn read_link(link: &urdf_rs::Link) -> Result<Link, UrdfError> {
    let element = format!("link '{}' inertial", link.name);
    let inertial = &link.inertial;
    let frame = pose_to_isometry(&element, &inertial.origin)?;
    let i = &inertial.inertia;
    check_finite(&element, "mass", &[inertial.mass.value])?;
    check_finite(
        &element,
        "inertia",
        &[i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz],
    )?;
    let mass = inertial.mass.value;
    if !(mass > 0.0 && mass <= MAX_LINK_MASS) {
        return Err(UrdfError::MassOutOfRange {
            link: link.name.clone(),
            mass,
        });
    }
    #[rustfmt::skip]
    let in_inertial_frame = Matrix3::new(
        i.ixx, i.ixy, i.ixz,
        i.ixy, i.iyy, i.iyz,
        i.ixz, i.iyz, i.izz,
    );
    let rotation = frame.rotation.to_rotation_matrix();
    let inertia = rotation * in_inertial_frame * rotation.transpose();
    let mut principal: [f64; 3] = in_inertial_frame.symmetric_eigenvalues().into();
    principal.sort_by(f64::total_cmp);
    if principal[0] <= 0.0 {
        return Err(UrdfError::InertiaNotPositiveDefinite {
            link: link.name.clone(),
            principal,
        });
    }
    if principal[2] > MAX_LINK_INERTIA {
        return Err(UrdfError::InertiaTooLarge {
            link: link.name.clone(),
            principal,
        });
    }
    if principal[2] > (principal[0] + principal[1]) * (1.0 + 1e-9) {
        return Err(UrdfError::InertiaTriangleInequality {
            link: link.name.clone(),
            principal,
        });
    }
    Ok(Link {
        name: link.name.clone(),
        inertial: Inertial {
            mass,
            com: frame.translation.vector,
            inertia,
        },
    })
}

/// What each joint of a leg chain must look like, in the order coxa, femur, tibia, foot.
const DH_REQUIREMENTS: [&str; 4] = [
    "its origin may only turn about z (rpy = (0, 0, mounting yaw)) and its axis must be +z",
    "its origin must be xyz = (coxa length, 0, 0), rpy = (pi/2, 0, 0) and its axis +z",
    "its origin must be xyz = (femur length, 0, 0), rpy = (0, 0, 0) and its axis +z",
    "its origin must be xyz = (tibia length, 0, 0), rpy = (0, 0, 0)",
];

fn read_leg(
    id: LegId,
    links: &HashMap<&str, &urdf_rs::Link>,
    joints: &HashMap<&str, &urdf_rs::Joint>,
) -> Result<Leg, UrdfError> {
    let (link_names, joint_names) = leg_names(id);
    let mut origins = [Isometry3::identity(); 4];
    let mut axes = [Vector3::z_axis(); 3];
    let mut limits = [None; 3];
    for k in 0..4 {
        let joint = joints[joint_names[k].as_str()];
        let element = format!("joint '{}'", joint.name);
        let parent = if k == 0 {
            BASE_LINK
        } else {
            &link_names[k - 1]
        };
        let (expected_type, is_revolute) = if k < 3 {
            ("revolute", joint.joint_type == urdf_rs::JointType::Revolute)
        } else {
            ("fixed", joint.joint_type == urdf_rs::JointType::Fixed)
        };
        if !is_revolute {
            return Err(UrdfError::WrongJointType {
                joint: joint.name.clone(),
                expected: expected_type,
                found: format!("{:?}", joint.joint_type).to_lowercase(),
            });
        }
        for (end, found, expected) in [
            ("parent", &joint.parent.link, parent),
            ("child", &joint.child.link, link_names[k].as_str()),
        ] {
            if found != expected {
                return Err(UrdfError::WrongTopology {
                    joint: joint.name.clone(),
                    end,
                    expected: expected.to_owned(),
                    found: found.clone(),
                });
            }
        }
        let [x, y, z] = joint.origin.xyz.0;
        let [roll, pitch, yaw] = joint.origin.rpy.0;
        origins[k] = pose_to_isometry(&element, &joint.origin)?;
        let not_dh = || UrdfError::NotDhChain {
            joint: joint.name.clone(),
            requirement: DH_REQUIREMENTS[k],
            found: format!(
                "origin xyz {:?}, rpy {:?}, axis {:?}",
                joint.origin.xyz.0, joint.origin.rpy.0, joint.axis.xyz.0
            ),
        };
        let near = |a: f64, b: f64| (a - b).abs() <= DH_TOLERANCE;
        let frame_ok = match k {
            0 => near(roll, 0.0) && near(pitch, 0.0),
            1 => {
                near(y, 0.0)
                    && near(z, 0.0)
                    && near(roll, std::f64::consts::FRAC_PI_2)
                    && near(pitch, 0.0)
                    && near(yaw, 0.0)
            }
            _ => {
                near(y, 0.0)
                    && near(z, 0.0)
                    && near(roll, 0.0)
                    && near(pitch, 0.0)
                    && near(yaw, 0.0)
            }
        };
        if !frame_ok {
            return Err(not_dh());
        }
        if k > 0 {
            if x.abs() <= DH_TOLERANCE {
                return Err(UrdfError::ZeroLengthLink {
                    link: link_names[k - 1].clone(),
                });
            }
            if x < 0.0 {
                return Err(not_dh());
            }
        }
        if k < 3 {
            check_finite(&element, "axis", &joint.axis.xyz.0)?;
            let axis = Vector3::from(joint.axis.xyz.0);
            let unit = Unit::try_new(axis, 1e-12).ok_or_else(not_dh)?;
            if (unit.into_inner() - Vector3::z()).norm() > DH_TOLERANCE {
                return Err(not_dh());
            }
            axes[k] = unit;
            let l = &joint.limit;
            let valid = [l.lower, l.upper, l.effort, l.velocity]
                .iter()
                .all(|v| v.is_finite())
                && l.lower < l.upper
                && l.effort > 0.0
                && l.velocity > 0.0;
            if !valid {
                return Err(UrdfError::InvalidLimits {
                    joint: joint.name.clone(),
                    lower: l.lower,
                    upper: l.upper,
                    effort: l.effort,
                    velocity: l.velocity,
                });
            }
            limits[k] = Some(JointLimits {
                lower: l.lower,
                upper: l.upper,
                effort: l.effort,
                velocity: l.velocity,
            });
        }
    }

    let foot = links[link_names[3].as_str()];
    if foot.inertial.mass.value != 0.0 {
        return Err(UrdfError::MassiveFoot {
            link: foot.name.clone(),
            mass: foot.inertial.mass.value,
        });
    }
    let leg_links = [
        read_link(links[link_names[0].as_str()])?,
        read_link(links[link_names[1].as_str()])?,
        read_link(links[link_names[2].as_str()])?,
    ];
    let joints = std::array::from_fn(|k| Joint {
        name: joint_names[k].clone(),
        origin: origins[k],
        axis: axes[k],
        limits: limits[k].expect("limits of every revolute joint were read"),
    });
    let hip_yaw = yaw_of(&origins[0]);
    Ok(Leg {
        id,
        hip_position: origins[0].translation.vector,
        hip_yaw,
        lengths: LegLengths {
            coxa: origins[1].translation.x,
            femur: origins[2].translation.x,
            tibia: origins[3].translation.x,
        },
        joints,
        links: leg_links,
        foot_name: link_names[3].clone(),
        foot_origin: origins[3],
        hip_cos: hip_yaw.cos(),
        hip_sin: hip_yaw.sin(),
    })
}

/// Yaw (rad) of a frame that only turns about z.
fn yaw_of(origin: &Isometry3<f64>) -> f64 {
    origin.rotation.euler_angles().2
}
