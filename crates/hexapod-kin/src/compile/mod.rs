//! A URDF compiled into the toolkit's robot, as MuJoCo compiles a spec into a model: the
//! floating body (fixed links merged into it), six legs found as the revolute chains that
//! leave it and numbered by their hips' azimuth, each joint frame turned so that its axis is
//! `+z`, the feet, the mass properties checked (or repaired when asked), and a report of
//! every choice. Nothing downstream reads the URDF's names or frames.

mod feet;
mod legs;
mod mass;
mod tree;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

pub use feet::DEFAULT_FOOT_RADIUS_PER_METRE;
pub use legs::{MAX_COXA_TILT, STRUCTURE_TOLERANCE};

pub(crate) use self::legs::Structure;
pub(crate) use self::legs::wrap;
use self::legs::{Chain, LEG_JOINTS};
pub(crate) use self::tree::read_inertial;
use self::tree::{Group, Tree, pose_to_isometry, read_axis};
use crate::{Collision, Joint, Leg, LegId, Link, NUM_LEGS, Robot, Shape, UrdfError, UrdfJoint};

/// How a URDF is read: what to use where it says nothing, and which repairs to make. The
/// default reads the file as it is and refuses what cannot be simulated.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadOptions {
    /// The foot point of every leg (m, in the frame of the leg's last URDF link), used
    /// instead of the one found in the geometry.
    pub foot_offset: Option<[f64; 3]>,
    /// The foot point of single legs (m), by the name of the leg's last URDF link (in its
    /// frame): for legs whose frames are mirrored. Takes precedence over `foot_offset`.
    pub feet: std::collections::BTreeMap<String, [f64; 3]>,
    /// Limits (rad, lower < upper) to read a leg's continuous joints with, as revolute joints
    /// (their effort and velocity stay the URDF's). Without it a continuous joint in a leg is
    /// refused: a leg that may turn without end needs its range said.
    pub continuous_limits: Option<[f64; 2]>,
    /// The mass repairs to make (none by default).
    pub repair: MassRepair,
}

/// MuJoCo's compiler repairs of mass properties, each off unless set; every one made is
/// listed in [`RobotReport::repairs`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MassRepair {
    /// Raise the smallest principal moment of a body that breaks the triangle inequality
    /// until it holds (MuJoCo's `balanceinertia`).
    pub balance: bool,
    /// The least mass of a body (kg; MuJoCo's `boundmass`).
    pub bound_mass: Option<f64>,
    /// The least principal moment of a body (kg.m^2; MuJoCo's `boundinertia`).
    pub bound_inertia: Option<f64>,
    /// Mass properties of every body with collision primitives computed from them at this
    /// density (kg/m^3; MuJoCo's `inertiafromgeom`), instead of the URDF's.
    pub density: Option<f64>,
}

impl MassRepair {
    /// Checks the repair's numbers: each bound finite and > 0.
    fn check(&self) -> Result<(), UrdfError> {
        for (what, value) in [
            ("bound-mass (kg)", self.bound_mass),
            ("bound-inertia (kg.m^2)", self.bound_inertia),
            ("from-geometry density (kg/m^3)", self.density),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0)
            {
                return Err(UrdfError::BadParameter {
                    what: what.to_owned(),
                    value: v,
                    allowed: "a finite number > 0",
                });
            }
        }
        Ok(())
    }
}

/// How a leg's foot point was found ([`crate::Leg::foot_source`]).
#[derive(Debug, Clone, PartialEq)]
pub enum FootSource {
    /// A fixed child frame at the end of the chain (its URDF link).
    FixedFrame {
        /// The frame's link name.
        link: String,
    },
    /// The centre of a sphere collision on the last link.
    Sphere,
    /// The far end of the last link's collision primitive, along the line from its joint.
    PrimitiveEnd {
        /// "capsule", "cylinder" or "box".
        shape: &'static str,
    },
    /// The point the user gave ([`LoadOptions::foot_offset`]).
    Given,
}

impl std::fmt::Display for FootSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FootSource::FixedFrame { link } => write!(f, "fixed frame '{link}'"),
            FootSource::Sphere => f.write_str("sphere collision's centre"),
            FootSource::PrimitiveEnd { shape } => write!(f, "far end of the {shape} collision"),
            FootSource::Given => f.write_str("given (foot offset)"),
        }
    }
}

/// What the loader understood and chose, beyond the model itself: shown by `walk inspect`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotReport {
    /// The URDF's root link.
    pub root_link: String,
    /// Links merged into a moving body by fixed joints: (merged link, the body's link).
    pub merged: Vec<(String, String)>,
    /// Moving joints that belong to no leg, held fixed at zero.
    pub extra_joints: Vec<String>,
    /// Each mass repair made, with the link and the values.
    pub repairs: Vec<String>,
    /// Everything else the loader guessed or noticed.
    pub warnings: Vec<String>,
    /// Each leg's hip azimuth (rad) about the centre of the hips, by which legs are numbered.
    pub hip_azimuths: [f64; NUM_LEGS],
}

/// The URDF text `text` compiled with `options`.
pub(crate) fn compile(text: &str, options: &LoadOptions) -> Result<Robot, UrdfError> {
    options.repair.check()?;
    if let Some(offset) = options.foot_offset {
        tree::check_finite("foot offset", "xyz", &offset)?;
    }
    if let Some([lower, upper]) = options.continuous_limits
        && !(lower.is_finite() && upper.is_finite() && lower < upper)
    {
        return Err(UrdfError::BadParameter {
            what: format!("continuous limits [{lower}, {upper}] (rad)"),
            value: lower,
            allowed: "two finite angles, lower < upper",
        });
    }
    for (link, point) in &options.feet {
        tree::check_finite(&format!("foot of '{link}'"), "xyz", point)?;
    }
    let urdf = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
        message: e.to_string(),
    })?;
    let tree = Tree::new(&urdf)?;
    let mut report = RobotReport {
        root_link: tree.root.to_owned(),
        ..RobotReport::default()
    };
    let (body_link, body_in_root) = body_link(&tree)?;
    if body_link != tree.root {
        report.warnings.push(format!(
            "the root link '{}' has no mass: the body is '{body_link}'",
            tree.root
        ));
    }

    // The chains that leave the body: six legs, and any short chains beside them (a head,
    // a mast), held fixed.
    let first = tree.group(body_link, &[])?;
    let mut held: Vec<&str> = Vec::new();
    let sizes: Vec<usize> = first
        .moving
        .iter()
        .map(|m| subtree_joints(&tree, &m.joint.child.link).len() + 1)
        .collect();
    if first.moving.len() != NUM_LEGS {
        let legs = sizes.iter().filter(|&&n| n >= LEG_JOINTS).count();
        if legs != NUM_LEGS {
            return Err(UrdfError::LegCount {
                body: body_link.to_owned(),
                found: first.moving.len(),
                chains: first.moving.iter().map(|m| m.joint.name.clone()).collect(),
            });
        }
        for (m, &n) in first.moving.iter().zip(&sizes) {
            if n < LEG_JOINTS {
                held.push(&m.joint.name);
                held.extend(subtree_joints(&tree, &m.joint.child.link));
            }
        }
        report.extra_joints = held.iter().map(|j| (*j).to_owned()).collect();
    }
    let body_group = tree.group(body_link, &held)?;
    let mut chains: Vec<Chain<'_>> = Vec::with_capacity(NUM_LEGS);
    for moving in &body_group.moving {
        chains.push(legs::follow(&tree, *moving)?);
    }
    report.hip_azimuths = legs::order_legs(&mut chains)
        .try_into()
        .expect("six chains were found");

    let body = read_body(
        &body_group,
        &UnitQuaternion::identity(),
        options,
        &mut report,
    )?;
    let mut legs = Vec::with_capacity(NUM_LEGS);
    for (id, chain) in LegId::ALL.into_iter().zip(&chains) {
        legs.push(read_leg(id, &tree, chain, options, &mut report)?);
    }
    let legs: [Leg; NUM_LEGS] = legs.try_into().expect("six legs were read");
    let last_links: Vec<String> = legs.iter().map(|leg| leg.links[2].name.clone()).collect();
    if let Some(link) = options.feet.keys().find(|link| !last_links.contains(link)) {
        return Err(UrdfError::FootOfNoLeg {
            link: link.clone(),
            last_links,
        });
    }
    for group in std::iter::once(&body_group).chain(chains.iter().flat_map(|c| c.groups.iter())) {
        report.merged.extend(
            group
                .merged()
                .map(|m| (m.to_owned(), group.link.to_owned())),
        );
    }
    warn_of_placeholder_inertias(&body, &legs, &mut report.warnings);
    if !body
        .collisions
        .iter()
        .any(|c| !matches!(c.shape, Shape::Mesh { .. }))
    {
        report.warnings.push(format!(
            "the body '{}' has no collision primitive (meshes are not read): its contact shape \
             is the convex hull of its hips, thickened above and below by a tenth of their mean \
             distance from the body's origin",
            body.name
        ));
    }
    let urdf_joints = urdf_joints(&urdf, &legs)?;
    Ok(Robot::from_parts(
        urdf.name.clone(),
        body,
        legs,
        text.to_owned(),
        options.clone(),
        report,
        urdf_joints,
        body_in_root,
    ))
}

/// Notes each body whose radius of gyration is over ten times the longest leg's reach: an
/// inertia no part of the robot can have (a placeholder such as `I = 1` on 10 g).
fn warn_of_placeholder_inertias(body: &Link, legs: &[Leg; NUM_LEGS], warnings: &mut Vec<String>) {
    let reach = legs
        .iter()
        .map(|l| l.lengths.coxa.abs() + l.lengths.femur + l.lengths.tibia)
        .fold(0.0, f64::max);
    for link in std::iter::once(body).chain(legs.iter().flat_map(|l| l.links.iter())) {
        let largest = link.inertial.inertia.symmetric_eigenvalues().max();
        let gyration = (largest / link.inertial.mass).sqrt();
        if gyration > 10.0 * reach {
            warnings.push(format!(
                "link '{}': radius of gyration {gyration:.3} m, over ten times the legs' reach \
                 ({reach:.3} m): its inertia looks like a placeholder (repair: \
                 --inertia-from-geometry DENSITY)",
                link.name
            ));
        }
    }
}

/// The floating body's link: the root, or, under a root without mass, the first link with
/// mass down the single fixed (or floating) joints; and its pose in the root.
fn body_link<'a>(tree: &Tree<'a>) -> Result<(&'a str, Isometry3<f64>), UrdfError> {
    let mut link = tree.root;
    let mut pose = Isometry3::identity();
    loop {
        let children = tree.children(link);
        let massless = tree.links[link].inertial.mass.value == 0.0;
        match children {
            [only]
                if massless
                    && matches!(
                        only.joint_type,
                        urdf_rs::JointType::Fixed | urdf_rs::JointType::Floating
                    ) =>
            {
                pose *= pose_to_isometry(&format!("joint '{}'", only.name), &only.origin)?;
                link = &only.child.link;
            }
            _ => return Ok((link, pose)),
        }
    }
}

/// Every moving joint below `link`.
fn subtree_joints<'a>(tree: &Tree<'a>, link: &str) -> Vec<&'a str> {
    let mut joints = Vec::new();
    let mut stack = vec![link.to_owned()];
    while let Some(link) = stack.pop() {
        for joint in tree.children(&link) {
            if joint.joint_type != urdf_rs::JointType::Fixed {
                joints.push(joint.name.as_str());
            }
            stack.push(joint.child.link.clone());
        }
    }
    joints
}

/// The collision geometry of every link of `group`, in the group's frame turned by `turn`
/// (the frame's rotation from the URDF link frame to the toolkit's).
fn collisions(group: &Group<'_>, turn: &UnitQuaternion<f64>) -> Result<Vec<Collision>, UrdfError> {
    let to_turned = Isometry3::from_parts(nalgebra::Translation3::identity(), turn.inverse());
    let mut out = Vec::new();
    for member in &group.members {
        for c in &member.link.collision {
            let origin =
                pose_to_isometry(&format!("link '{}' collision", member.link.name), &c.origin)?;
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => Shape::Box {
                    size: Vector3::from(size.0),
                },
                urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
                urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Mesh { filename, scale } => Shape::Mesh {
                    filename: filename.clone(),
                    scale: Vector3::from(scale.map_or([1.0; 3], |s| s.0)),
                },
            };
            out.push(Collision {
                origin: to_turned * member.pose * origin,
                shape,
            });
        }
    }
    Ok(out)
}

/// A rigid body of the model from its group: mass properties and collisions in its turned
/// frame, checked or repaired.
fn read_body(
    group: &Group<'_>,
    turn: &UnitQuaternion<f64>,
    options: &LoadOptions,
    report: &mut RobotReport,
) -> Result<Link, UrdfError> {
    let to_turned = Isometry3::from_parts(nalgebra::Translation3::identity(), turn.inverse());
    let collisions = collisions(group, turn)?;
    let inertial = group.inertial()?.moved(&to_turned);
    let inertial = mass::checked(
        group.link,
        inertial,
        &collisions,
        &options.repair,
        &mut report.repairs,
    )?;
    Ok(Link {
        name: group.link.to_owned(),
        inertial,
        collisions,
        merged: group.merged().map(str::to_owned).collect(),
    })
}

/// Leg `id` from its chain.
fn read_leg(
    id: LegId,
    tree: &Tree<'_>,
    chain: &Chain<'_>,
    options: &LoadOptions,
    report: &mut RobotReport,
) -> Result<Leg, UrdfError> {
    let canonical = legs::canonical(chain, options.continuous_limits, &mut report.warnings)?;
    let tilt = legs::coxa_tilt(&canonical.origins);
    if tilt > MAX_COXA_TILT {
        return Err(UrdfError::CoxaNotVertical {
            joint: chain.joints[0].joint.name.clone(),
            tilt,
        });
    }
    let mut links = Vec::with_capacity(LEG_JOINTS);
    for (group, turn) in chain.groups.iter().zip(&canonical.turns) {
        links.push(read_body(group, turn, options, report)?);
    }
    let last = &chain.groups[LEG_JOINTS - 1];
    let last_turn = canonical.turns[LEG_JOINTS - 1];
    let urdf_collisions = collisions(last, &UnitQuaternion::identity())?;
    let given = options
        .feet
        .get(last.link)
        .or(options.foot_offset.as_ref())
        .map(|p| Vector3::from(*p));
    let foot =
        feet::find_foot(tree, last, &urdf_collisions, given).ok_or_else(|| UrdfError::NoFoot {
            leg: id,
            link: last.link.to_owned(),
        })?;
    let foot_point = last_turn.inverse() * Point3::from(foot.point);
    let Some(structure) = legs::structure(&canonical.origins, &foot_point.coords) else {
        return Err(UrdfError::UnsupportedLeg {
            leg: id,
            first_joint: chain.name().to_owned(),
        });
    };
    if !structure.exact {
        report.warnings.push(format!(
            "{id}: its joint axes are {:.2e} rad off the closed form's structure (coxa axis \
             vertical, femur and tibia axes parallel and at right angles to it): its kinematics \
             runs on the exact chain, the closed form only as the inverse kinematics' first guess",
            structure.deviation
        ));
    }
    for (k, length) in [structure.lengths.femur, structure.lengths.tibia]
        .into_iter()
        .enumerate()
    {
        if length <= STRUCTURE_TOLERANCE {
            return Err(UrdfError::ZeroLengthLink {
                link: chain.groups[k + 1].link.to_owned(),
            });
        }
    }
    let joints = std::array::from_fn(|k| Joint {
        name: chain.joints[k].joint.name.clone(),
        origin: canonical.origins[k],
        axis: Vector3::z_axis(),
        limits: canonical.limits[k],
    });
    let links: [Link; LEG_JOINTS] = links.try_into().expect("three links were read");
    let foot_name = foot
        .frame
        .clone()
        .unwrap_or_else(|| format!("{}_foot", last.link));
    Ok(Leg::new(
        id,
        &structure,
        joints,
        links,
        foot_name,
        foot_point.coords,
        foot.radius,
        foot.source,
        canonical.turns,
    ))
}

/// Every joint of the URDF as it is written, with the coordinate that moves it.
fn urdf_joints(urdf: &urdf_rs::Robot, legs: &[Leg; NUM_LEGS]) -> Result<Vec<UrdfJoint>, UrdfError> {
    urdf.joints
        .iter()
        .map(|joint| {
            let coordinate = legs.iter().enumerate().find_map(|(i, leg)| {
                leg.joints
                    .iter()
                    .position(|j| j.name == joint.name)
                    .map(|k| 3 * i + k)
            });
            let axis = match coordinate {
                Some(_) => read_axis(joint)?,
                None => Vector3::z(),
            };
            Ok(UrdfJoint {
                name: joint.name.clone(),
                parent: joint.parent.link.clone(),
                child: joint.child.link.clone(),
                origin: pose_to_isometry(&format!("joint '{}'", joint.name), &joint.origin)?,
                axis: nalgebra::Unit::new_normalize(axis),
                coordinate,
            })
        })
        .collect()
}
