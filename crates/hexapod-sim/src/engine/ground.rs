//! The ground, one model of it for everything that needs it: its height and normal at any
//! `(x, y)` ([`Ground::height`], [`Ground::normal`]), where a sphere touches it (the native
//! engine's contacts), and its shape (Rapier's collider). Built from a [`Terrain`]; the walk's
//! force distributor takes its friction cones about [`Ground::normal`] under the feet.

use nalgebra::Vector3;
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Ball, HeightField};
use rapier3d_f64::parry::utils::Array2;
use rapier3d_f64::prelude::{Pose, SharedShape, Vector};

use crate::engine::geometry::{from_vec, geometry, to_vec, y_to_z};
use crate::engine::{SimError, Terrain};

/// Where a sphere touches the ground.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Touch {
    /// The ground's normal there (unit, world frame, out of the ground).
    pub(crate) normal: Vector3<f64>,
    /// The sphere's deepest point in the ground (m, world frame).
    pub(crate) point: Vector3<f64>,
    /// Signed distance (m) from the sphere to the ground, negative when they overlap.
    pub(crate) distance: f64,
}

/// The ground of a [`Terrain`]: a plane through the origin (flat ground, a slope) or a
/// heightfield (rough ground), with its shape and pose in the world for the colliders.
#[derive(Clone)]
pub struct Ground {
    /// The plane's unit normal (out of the ground); `None` for a heightfield.
    plane: Option<Vector3<f64>>,
    /// The shape (parry's; heightfields are y-up in their own frame) and its world pose.
    shape: SharedShape,
    pose: Pose,
    /// The highest point of a heightfield (m, world z): nothing above it can touch.
    top: f64,
}

impl std::fmt::Debug for Ground {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ground")
            .field("plane", &self.plane)
            .field("top", &self.top)
            .finish_non_exhaustive()
    }
}

/// A small, fixed pseudo-random generator (SplitMix64), uniform in `[0, 1)`: the terrain's
/// heights and the batch's sensor noise. The same seed gives the same numbers on every
/// platform.
pub(crate) fn split_mix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

impl Ground {
    /// The ground of `terrain` (checked by [`Terrain`]'s own validation first: a plane's
    /// normal, a heightfield's grid).
    pub fn new(terrain: &Terrain) -> Result<Ground, SimError> {
        Ok(match *terrain {
            Terrain::Flat => Self::plane(Vector3::z()),
            Terrain::Slope { angle } => Self::plane(Vector3::new(-angle.sin(), 0.0, angle.cos())),
            Terrain::Rough {
                amplitude,
                cell,
                size,
                seed,
            } => {
                let n = (size / cell).round() as usize + 1;
                if n < 2 {
                    return Err(geometry(None, "a heightfield needs two cells a side"));
                }
                let mut state = seed;
                let heights: Vec<f64> = (0..n * n)
                    .map(|_| amplitude * (2.0 * split_mix(&mut state) - 1.0))
                    .collect();
                let side = (n - 1) as f64 * cell;
                Ground {
                    plane: None,
                    shape: SharedShape::heightfield(
                        Array2::new(n, n, heights),
                        Vector::new(side, 1.0, side),
                    ),
                    // Parry's heightfields are y-up: turn y into world z.
                    pose: y_to_z(),
                    top: amplitude,
                }
            }
        })
    }

    fn plane(normal: Vector3<f64>) -> Ground {
        Ground {
            plane: Some(normal),
            shape: SharedShape::halfspace(to_vec(&normal)),
            pose: Pose::IDENTITY,
            top: f64::INFINITY,
        }
    }

    /// The shape and its world pose, for a collider.
    pub(crate) fn shape(&self) -> (&SharedShape, &Pose) {
        (&self.shape, &self.pose)
    }

    /// The highest ground (m) under a disc of `radius` (m) about the origin, where the robot
    /// is placed (a heightfield's highest point anywhere).
    pub fn top_within(&self, radius: f64) -> f64 {
        match self.plane {
            Some(n) => radius * n.xy().norm() / n.z,
            None => self.top,
        }
    }

    /// The ground's height (m, world z) and unit normal (world frame, out of the ground)
    /// under `(x, y)` (m, world); beyond the edge of a heightfield, the height of flat
    /// ground at 0 and world z.
    pub fn height_and_normal(&self, x: f64, y: f64) -> (f64, Vector3<f64>) {
        if let Some(n) = self.plane {
            return (-(n.x * x + n.y * y) / n.z, n);
        }
        let local = self.pose.inverse_transform_point(Vector::new(x, y, 0.0));
        let Some(field) = self.shape.as_heightfield() else {
            return (0.0, Vector3::z());
        };
        let Some((i, j)) = field.cell_at_point(local) else {
            return (0.0, Vector3::z());
        };
        let (first, second) = field.triangles_at(i, j);
        for triangle in [first, second].into_iter().flatten() {
            // The triangle over the point in the field's horizontal plane (its x and z), and
            // the height there (its y) by barycentric weights.
            let [a, b, c] = [triangle.a, triangle.b, triangle.c];
            let det = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);
            let u = ((local.x - a.x) * (c.z - a.z) - (c.x - a.x) * (local.z - a.z)) / det;
            let v = ((b.x - a.x) * (local.z - a.z) - (local.x - a.x) * (b.z - a.z)) / det;
            if u < -1e-12 || v < -1e-12 || u + v > 1.0 + 1e-12 {
                continue;
            }
            let height = a.y + u * (b.y - a.y) + v * (c.y - a.y);
            let mut normal = (b - a).cross(c - a).normalize();
            if normal.y < 0.0 {
                normal = -normal;
            }
            let on = self
                .pose
                .transform_point(Vector::new(local.x, height, local.z));
            return (on.z, from_vec(self.pose.rotation * normal));
        }
        (0.0, Vector3::z())
    }

    /// The ground's height (m, world z) under `(x, y)` (m, world).
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.height_and_normal(x, y).0
    }

    /// The ground's unit normal (world frame, out of the ground) under `(x, y)` (m, world).
    pub fn normal(&self, x: f64, y: f64) -> Vector3<f64> {
        self.height_and_normal(x, y).1
    }

    /// Where the sphere of `radius` (m, 0 for a point) centred at `centre` (m, world)
    /// comes within `margin` (m) of the ground; `None` if it does not.
    pub(crate) fn touch(&self, centre: &Vector3<f64>, radius: f64, margin: f64) -> Option<Touch> {
        if let Some(normal) = self.plane {
            let distance = normal.dot(centre) - radius;
            return (distance < margin).then(|| Touch {
                normal,
                point: centre - normal * radius,
                distance,
            });
        }
        if centre.z - radius > self.top + margin {
            return None;
        }
        let field: &HeightField = self.shape.as_heightfield()?;
        let contact = query::contact(
            &self.pose,
            field,
            &Pose::from_translation(to_vec(centre)),
            &Ball::new(radius),
            margin,
        )
        .ok()
        .flatten()?;
        (contact.dist < margin).then(|| Touch {
            normal: from_vec(contact.normal1),
            point: from_vec(contact.point2),
            distance: contact.dist,
        })
    }
}

impl hexapod_kin::GroundHeight for Ground {
    fn height(&self, x: f64, y: f64) -> f64 {
        Ground::height(self, x, y)
    }

    /// A plane's own; level at 0 for a heightfield (its mean).
    fn plane(&self) -> (f64, nalgebra::Vector2<f64>) {
        match self.plane {
            Some(n) => (0.0, -n.xy() / n.z),
            None => (0.0, nalgebra::Vector2::zeros()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The height and normal agree with where a point touches the ground, on every terrain.
    #[test]
    fn height_and_normal_are_where_the_ground_is() {
        for terrain in [
            Terrain::Flat,
            Terrain::Slope { angle: 0.2 },
            Terrain::Rough {
                amplitude: 0.005,
                cell: 0.05,
                size: 2.0,
                seed: 3,
            },
        ] {
            let ground = Ground::new(&terrain).unwrap();
            for (x, y) in [(0.0, 0.0), (0.123, -0.07), (-0.31, 0.2), (0.4, 0.41)] {
                let (h, n) = ground.height_and_normal(x, y);
                assert!(
                    (n.norm() - 1.0).abs() < 1e-12 && n.z > 0.9,
                    "{terrain:?}: {n}"
                );
                // A foot-sized sphere just above is clear of the ground, one a little lower
                // touches it there.
                let r = 1e-3;
                let above = ground.touch(&Vector3::new(x, y, h + r / n.z + 1e-5), r, 0.0);
                let below = ground.touch(&Vector3::new(x, y, h + r / n.z - 1e-5), r, 0.0);
                assert!(above.is_none(), "{terrain:?} at ({x}, {y}): {above:?}");
                let below = below.expect("a sphere in the ground touches it");
                // In it by about 1e-5 m along the normal (on a heightfield the sphere's
                // nearest point may lie on a neighbouring triangle), with the plane's normal.
                assert!(
                    below.distance < 0.0 && below.distance > -3e-5,
                    "{terrain:?}: {}",
                    below.distance
                );
                if !matches!(terrain, Terrain::Rough { .. }) {
                    assert!(
                        (below.normal - n).norm() < 1e-12,
                        "{terrain:?}: {}",
                        below.normal
                    );
                }
            }
        }
        let slope = Ground::new(&Terrain::Slope { angle: 0.2 }).unwrap();
        assert!((slope.height(1.0, 5.0) - 0.2f64.tan()).abs() < 1e-12);
        assert!((slope.top_within(0.3) - 0.3 * 0.2f64.tan()).abs() < 1e-12);
    }
}
