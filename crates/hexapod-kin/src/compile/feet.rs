//! Where each foot is: the point of the last link that touches the ground, and the radius of
//! the sphere that stands for it in contact.

use nalgebra::{Point3, Vector3};

use super::tree::{Group, Tree};
use crate::{Collision, FootSource, Shape};

/// The contact sphere's radius, per metre of the foot's distance from the last joint, where
/// the geometry gives none: 0.07 (for the PhantomX's 0.14 m tibia, about its 10 mm foot).
pub const DEFAULT_FOOT_RADIUS_PER_METRE: f64 = 0.07;

/// A foot found on a leg's last link: its point (m, in that link's URDF frame), its contact
/// sphere's radius (m) and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FoundFoot {
    pub(crate) point: Vector3<f64>,
    pub(crate) radius: f64,
    pub(crate) source: FootSource,
    /// The foot frame's URDF link, if the foot is one.
    pub(crate) frame: Option<String>,
}

/// The foot of the last link `group` (`tree` to tell leaves), in this order: the point the
/// user gave (`given`, in the last link's URDF frame); a fixed child frame at the end of the
/// chain (the farthest leaf, if several); the centre of a sphere collision (the farthest);
/// the far end of a collision primitive along the line from the joint. `None` if there is
/// none of these.
pub(crate) fn find_foot(
    tree: &Tree<'_>,
    group: &Group<'_>,
    collisions: &[Collision],
    given: Option<Vector3<f64>>,
) -> Option<FoundFoot> {
    let default_radius = |p: &Vector3<f64>| DEFAULT_FOOT_RADIUS_PER_METRE * p.norm();
    if let Some(point) = given {
        return Some(FoundFoot {
            point,
            radius: default_radius(&point),
            source: FootSource::Given,
            frame: None,
        });
    }
    let farthest =
        |a: &Vector3<f64>, b: &Vector3<f64>| a.norm_squared().total_cmp(&b.norm_squared());
    let leaf = group
        .members
        .iter()
        .skip(1)
        .filter(|m| tree.children(&m.link.name).is_empty())
        .max_by(|a, b| farthest(&a.pose.translation.vector, &b.pose.translation.vector));
    let spheres = collisions.iter().filter_map(|c| match c.shape {
        Shape::Sphere { radius } => Some((c.origin.translation.vector, radius)),
        _ => None,
    });
    if let Some(leaf) = leaf {
        let point = leaf.pose.translation.vector;
        // A sphere centred on the frame gives the radius.
        let radius = spheres
            .clone()
            .find(|(centre, _)| (centre - point).norm() <= 1e-9 * (1.0 + point.norm()))
            .map_or_else(|| default_radius(&point), |(_, r)| r);
        return Some(FoundFoot {
            point,
            radius,
            source: FootSource::FixedFrame {
                link: leaf.link.name.clone(),
            },
            frame: Some(leaf.link.name.clone()),
        });
    }
    if let Some((point, radius)) = spheres.max_by(|a, b| farthest(&a.0, &b.0)) {
        return Some(FoundFoot {
            point,
            radius,
            source: FootSource::Sphere,
            frame: None,
        });
    }
    collisions
        .iter()
        .filter_map(far_end)
        .max_by(|a, b| farthest(&a.0, &b.0))
        .map(|(tip, radius, shape)| {
            let radius = radius.unwrap_or_else(|| default_radius(&tip));
            // The sphere's centre one radius inside the tip, so that it touches where the
            // primitive ends.
            let point = tip - tip.normalize() * radius;
            FoundFoot {
                point,
                radius,
                source: FootSource::PrimitiveEnd { shape },
                frame: None,
            }
        })
}

/// The far end of a primitive along the line from the link's origin (its joint) through the
/// primitive's centre, and the primitive's own radius where its end is round (a capsule's).
/// For a capsule the point returned is its far end's surface; `None` for spheres and meshes.
fn far_end(collision: &Collision) -> Option<(Vector3<f64>, Option<f64>, &'static str)> {
    let pose = &collision.origin;
    let centre = pose.translation.vector;
    match collision.shape {
        Shape::Capsule { radius, length } | Shape::Cylinder { radius, length } => {
            let axis = pose.rotation * Vector3::z();
            let end = |s: f64| centre + axis * (s * length / 2.0);
            let (a, b) = (end(1.0), end(-1.0));
            let tip = if a.norm() >= b.norm() { a } else { b };
            if matches!(collision.shape, Shape::Capsule { .. }) {
                let out = (tip - centre).normalize();
                Some((tip + out * radius, Some(radius), "capsule"))
            } else {
                Some((tip, None, "cylinder"))
            }
        }
        Shape::Box { size } => {
            // The ray from the joint through the centre, in the box's frame, leaves the box
            // where the first slab is crossed.
            let inverse = pose.inverse();
            let origin = inverse * Point3::origin();
            let direction = (Point3::origin() - origin).normalize();
            let half = size / 2.0;
            let exit = (0..3)
                .filter(|&i| direction[i].abs() > 1e-12)
                .map(|i| (half[i] * direction[i].signum() - origin[i]) / direction[i])
                .fold(f64::INFINITY, f64::min);
            exit.is_finite()
                .then(|| (pose * (origin + direction * exit)).coords)
                .map(|tip| (tip, None, "box"))
        }
        Shape::Sphere { .. } | Shape::Mesh { .. } => None,
    }
}
