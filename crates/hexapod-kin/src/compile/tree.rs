//! The URDF as a tree of rigid groups: each link together with the links fixed to it (fixed
//! joints merged, as MuJoCo's `fusestatic` does), and the moving joints that leave it.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::{Inertial, UrdfError};

/// The URDF's links and joints by name, with the parent-child structure checked: one root,
/// every joint's links present, every link reached once.
pub(crate) struct Tree<'a> {
    pub(crate) links: HashMap<&'a str, &'a urdf_rs::Link>,
    /// The joints that leave each link, in the file's order.
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    /// The link no joint moves.
    pub(crate) root: &'a str,
}

impl<'a> Tree<'a> {
    /// The tree of `urdf`.
    pub(crate) fn new(urdf: &'a urdf_rs::Robot) -> Result<Self, UrdfError> {
        let links = index_by_name("link", urdf.links.iter().map(|l| (l.name.as_str(), l)))?;
        index_by_name("joint", urdf.joints.iter().map(|j| (j.name.as_str(), j)))?;
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        for joint in &urdf.joints {
            for (end, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return Err(UrdfError::JointToMissingLink {
                        joint: joint.name.clone(),
                        end,
                        link: link.clone(),
                    });
                }
            }
            if let Some(first) = parent_of.insert(&joint.child.link, &joint.name) {
                return Err(UrdfError::TwoParents {
                    link: joint.child.link.clone(),
                    joints: [first.to_owned(), joint.name.clone()],
                });
            }
            children.entry(&joint.parent.link).or_default().push(joint);
        }
        let roots: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|name| !parent_of.contains_key(name))
            .collect();
        let [root] = roots[..] else {
            return Err(UrdfError::NotOneRoot {
                roots: roots.iter().map(|r| (*r).to_owned()).collect(),
            });
        };
        let tree = Tree {
            links,
            children,
            root,
        };
        // A link in a cycle is never reached from the root.
        let mut reached = std::collections::HashSet::new();
        let mut stack = vec![root];
        while let Some(link) = stack.pop() {
            reached.insert(link);
            stack.extend(tree.children(link).iter().map(|j| j.child.link.as_str()));
        }
        if let Some(link) = urdf
            .links
            .iter()
            .find(|l| !reached.contains(l.name.as_str()))
        {
            return Err(UrdfError::Cycle {
                link: link.name.clone(),
            });
        }
        Ok(tree)
    }

    /// The joints that leave `link`.
    pub(crate) fn children(&self, link: &str) -> &[&'a urdf_rs::Joint] {
        self.children.get(link).map_or(&[], Vec::as_slice)
    }

    /// The rigid group of `link`: it and every link fixed to it, and the moving joints that
    /// leave them, all in `link`'s frame. Joints in `held` count as fixed (at zero angle).
    pub(crate) fn group(&self, link: &'a str, held: &[&str]) -> Result<Group<'a>, UrdfError> {
        let mut group = Group {
            link,
            members: Vec::new(),
            moving: Vec::new(),
        };
        let mut stack = vec![(link, Isometry3::identity())];
        while let Some((name, pose)) = stack.pop() {
            group.members.push(Member {
                link: self.links[name],
                pose,
            });
            for joint in self.children(name) {
                let origin =
                    pose * pose_to_isometry(&format!("joint '{}'", joint.name), &joint.origin)?;
                let fixed = joint.joint_type == urdf_rs::JointType::Fixed
                    || held.contains(&joint.name.as_str());
                if fixed {
                    stack.push((joint.child.link.as_str(), origin));
                } else {
                    group.moving.push(MovingJoint { joint, origin });
                }
            }
        }
        Ok(group)
    }
}

/// A link of a rigid group and its pose in the group's frame.
pub(crate) struct Member<'a> {
    pub(crate) link: &'a urdf_rs::Link,
    pub(crate) pose: Isometry3<f64>,
}

/// A joint that leaves a rigid group, with its origin in the group's frame.
#[derive(Clone, Copy)]
pub(crate) struct MovingJoint<'a> {
    pub(crate) joint: &'a urdf_rs::Joint,
    pub(crate) origin: Isometry3<f64>,
}

/// A link and the links fixed to it, in the frame of the first.
pub(crate) struct Group<'a> {
    /// The link whose frame the group has.
    pub(crate) link: &'a str,
    /// Every link of the group (the first is `link` itself, at the identity).
    pub(crate) members: Vec<Member<'a>>,
    /// The joints that leave the group.
    pub(crate) moving: Vec<MovingJoint<'a>>,
}

impl Group<'_> {
    /// The mass properties of the whole group in its frame: each member's `<inertial>` moved
    /// into the group's frame and summed (parallel-axis theorem), exactly.
    pub(crate) fn inertial(&self) -> Result<Inertial, UrdfError> {
        let mut total = Inertial::ZERO;
        for member in &self.members {
            let own = read_inertial(member.link)?;
            total = total.combined(&own.moved(&member.pose));
        }
        Ok(total)
    }

    /// The names of the members other than the group's own link.
    pub(crate) fn merged(&self) -> impl Iterator<Item = &str> {
        self.members.iter().skip(1).map(|m| m.link.name.as_str())
    }
}

/// `link`'s own `<inertial>` in its frame, checked finite (a link without one has zero mass).
pub(crate) fn read_inertial(link: &urdf_rs::Link) -> Result<Inertial, UrdfError> {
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
    #[rustfmt::skip]
    let in_inertial_frame = Matrix3::new(
        i.ixx, i.ixy, i.ixz,
        i.ixy, i.iyy, i.iyz,
        i.ixz, i.iyz, i.izz,
    );
    let rotation = frame.rotation.to_rotation_matrix();
    Ok(Inertial {
        mass: inertial.mass.value,
        com: frame.translation.vector,
        inertia: rotation * in_inertial_frame * rotation.transpose(),
    })
}

/// Each item by its name; two of one name are refused.
pub(crate) fn index_by_name<'a, T>(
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

/// Checks that every value of `field` of `element` is finite.
pub(crate) fn check_finite(
    element: &str,
    field: &'static str,
    values: &[f64],
) -> Result<(), UrdfError> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(UrdfError::NotFinite {
            element: element.to_owned(),
            field,
            value,
        }),
    }
}

/// A URDF `<origin>` as an isometry (rpy: fixed-axis roll, pitch, yaw), checked finite.
pub(crate) fn pose_to_isometry(
    element: &str,
    pose: &urdf_rs::Pose,
) -> Result<Isometry3<f64>, UrdfError> {
    check_finite(element, "origin xyz", &pose.xyz.0)?;
    check_finite(element, "origin rpy", &pose.rpy.0)?;
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    ))
}

/// A URDF `<axis>` as a unit vector, checked finite and non-zero.
pub(crate) fn read_axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>, UrdfError> {
    check_finite(
        &format!("joint '{}'", joint.name),
        "axis",
        &joint.axis.xyz.0,
    )?;
    let axis = Vector3::from(joint.axis.xyz.0);
    let norm = axis.norm();
    if norm < 1e-9 {
        return Err(UrdfError::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    Ok(axis / norm)
}
