//! The mass properties of each rigid body, checked; and MuJoCo's compiler repairs
//! (`inertiafromgeom`, `boundmass`, `boundinertia`, `balanceinertia`), only when asked.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use crate::{Collision, Inertial, MAX_LINK_INERTIA, MAX_LINK_MASS, MassRepair, Shape, UrdfError};

/// The mass properties of `link` (its rigid body, in its frame) after the repairs `repair`
/// asks for, each one noted in `notes`; refused if they still cannot be simulated.
pub(crate) fn checked(
    link: &str,
    mut inertial: Inertial,
    collisions: &[Collision],
    repair: &MassRepair,
    notes: &mut Vec<String>,
) -> Result<Inertial, UrdfError> {
    if let Some(density) = repair.density
        && let Some(from_geometry) = from_geometry(collisions, density)
    {
        notes.push(format!(
            "link '{link}': mass {:.6} kg and inertia from its collision geometry at {density} \
             kg/m^3 (the URDF gives {:.6} kg)",
            from_geometry.mass, inertial.mass
        ));
        inertial = from_geometry;
    }
    if let Some(bound) = repair.bound_mass
        && inertial.mass < bound
    {
        notes.push(format!(
            "link '{link}': mass raised from {} to {bound} kg (bound-mass)",
            inertial.mass
        ));
        inertial.mass = bound;
    }
    // Overflowed sums (or primitives) cannot be repaired: refused before their eigenvalues.
    if !inertial.mass.is_finite() || inertial.inertia.iter().any(|v| !v.is_finite()) {
        check(link, &inertial)?;
    }
    let (mut moments, axes) = principal(&inertial.inertia);
    let before = moments;
    if let Some(bound) = repair.bound_inertia {
        for m in &mut moments {
            *m = m.max(bound);
        }
    }
    if repair.balance {
        // The smallest moment raised until the largest is the sum of the other two.
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| moments[a].total_cmp(&moments[b]));
        let [small, middle, large] = order;
        if moments[large] > moments[small] + moments[middle] {
            moments[small] = moments[large] - moments[middle];
        }
    }
    if moments != before {
        notes.push(format!(
            "link '{link}': principal moments {before:?} kg.m^2 repaired to {moments:?}"
        ));
        inertial.inertia =
            axes * Matrix3::from_diagonal(&Vector3::from(moments)) * axes.transpose();
    }
    check(link, &inertial)?;
    Ok(inertial)
}

/// The principal moments (kg.m^2) of an inertia tensor and the axes (columns) they are about.
fn principal(inertia: &Matrix3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let eigen = inertia.symmetric_eigen();
    (eigen.eigenvalues.into(), eigen.eigenvectors)
}

/// Refuses a body that cannot be simulated: mass outside `(0, MAX_LINK_MASS]`, an inertia
/// that is not positive definite, too large, or breaks the triangle inequality.
fn check(link: &str, inertial: &Inertial) -> Result<(), UrdfError> {
    let mass = inertial.mass;
    if !(mass > 0.0 && mass <= MAX_LINK_MASS) {
        return Err(UrdfError::MassOutOfRange {
            link: link.to_owned(),
            mass,
        });
    }
    if inertial.inertia.iter().any(|v| !v.is_finite()) {
        // Merged links whose inertias overflow: no eigenvalues to speak of.
        return Err(UrdfError::InertiaTooLarge {
            link: link.to_owned(),
            principal: [f64::INFINITY; 3],
        });
    }
    let mut moments = principal(&inertial.inertia).0;
    moments.sort_by(f64::total_cmp);
    if moments[0] <= 0.0 {
        return Err(UrdfError::InertiaNotPositiveDefinite {
            link: link.to_owned(),
            principal: moments,
        });
    }
    if moments[2] > MAX_LINK_INERTIA {
        return Err(UrdfError::InertiaTooLarge {
            link: link.to_owned(),
            principal: moments,
        });
    }
    if moments[2] > (moments[0] + moments[1]) * (1.0 + 1e-9) {
        return Err(UrdfError::InertiaTriangleInequality {
            link: link.to_owned(),
            principal: moments,
        });
    }
    Ok(())
}

/// The mass properties of solid primitives of `density` (kg/m^3): boxes, spheres, cylinders
/// and capsules, in the link's frame. `None` if there are none (meshes are not counted).
pub(crate) fn from_geometry(collisions: &[Collision], density: f64) -> Option<Inertial> {
    let mut total = Inertial::ZERO;
    let mut any = false;
    for collision in collisions {
        let Some((mass, diagonal)) = solid(&collision.shape, density) else {
            continue;
        };
        any = true;
        let own = Inertial {
            mass,
            com: Vector3::zeros(),
            inertia: Matrix3::from_diagonal(&diagonal),
        };
        total = total.combined(&own.moved(&collision.origin));
    }
    any.then_some(total)
}

/// Mass (kg) and principal moments about the centre (kg.m^2, along the shape's axes, z the
/// long one) of a solid shape of `density`.
fn solid(shape: &Shape, density: f64) -> Option<(f64, Vector3<f64>)> {
    match *shape {
        Shape::Box { size } => {
            let m = density * size.x * size.y * size.z;
            let (x2, y2, z2) = (size.x * size.x, size.y * size.y, size.z * size.z);
            Some((m, Vector3::new(y2 + z2, x2 + z2, x2 + y2) * (m / 12.0)))
        }
        Shape::Sphere { radius: r } => {
            let m = density * 4.0 / 3.0 * PI * r.powi(3);
            Some((m, Vector3::repeat(0.4 * m * r * r)))
        }
        Shape::Cylinder {
            radius: r,
            length: l,
        } => {
            let m = density * PI * r * r * l;
            let across = m * (3.0 * r * r + l * l) / 12.0;
            Some((m, Vector3::new(across, across, 0.5 * m * r * r)))
        }
        Shape::Capsule {
            radius: r,
            length: l,
        } => {
            // A cylinder and two hemispheres, each hemisphere's inertia about the capsule's
            // centre by the parallel-axis theorem (its centre 3r/8 from its flat face).
            let mc = density * PI * r * r * l;
            let mh = density * 2.0 / 3.0 * PI * r.powi(3);
            let d = l / 2.0 + 3.0 * r / 8.0;
            let hemi_across = mh * (0.4 * r * r - (3.0 * r / 8.0).powi(2)) + mh * d * d;
            let across = mc * (3.0 * r * r + l * l) / 12.0 + 2.0 * hemi_across;
            let along = 0.5 * mc * r * r + 2.0 * 0.4 * mh * r * r;
            Some((mc + 2.0 * mh, Vector3::new(across, across, along)))
        }
        Shape::Mesh { .. } => None,
    }
}
