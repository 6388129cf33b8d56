//! Static stability: the centre of mass from the links' masses, and its margin to the edge of
//! the support polygon of the stance feet.

use nalgebra::{Point3, Vector2, Vector3};

use super::{GaitPlanner, GaitSample, LegPhase};
use crate::{JointVector, LegId, NUM_LEGS};

/// The static stability margin at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityMargin {
    /// Distance (m) from the centre of mass's vertical projection to the nearest edge of the
    /// support polygon (the convex hull of the stance feet on the ground): positive inside,
    /// negative outside (minus the distance to the polygon). With fewer than three stance feet
    /// off one line the polygon has no inside and the margin is minus the distance to the
    /// segment or point; with none, `-inf`.
    pub margin: f64,
    /// Centre of mass of the robot, world frame (m).
    pub center_of_mass: Vector3<f64>,
    /// The two stance legs whose feet span the nearest edge (`None` with fewer than two).
    pub nearest_edge: Option<(LegId, LegId)>,
    /// Number of legs in stance.
    pub legs_in_stance: usize,
}

impl GaitPlanner {
    /// Centre of mass of the robot (m, body frame) at joint angles `q` (rad): the body's and
    /// the 18 links' masses at their centres of gravity, placed by the URDF chain
    /// ([`crate::Leg::link_frames`]). The swing legs move it by a few millimetres.
    pub fn center_of_mass(&self, q: &JointVector) -> Vector3<f64> {
        let base = &self.robot.base().inertial;
        let mut moment = base.com * base.mass;
        for leg in self.robot.legs() {
            let angles = q.fixed_rows::<3>(3 * leg.id.index()).into_owned();
            let frames = leg.link_frames(&angles);
            for (frame, link) in frames.iter().zip(&leg.links) {
                let com = frame * Point3::from(link.inertial.com);
                moment += com.coords * link.inertial.mass;
            }
        }
        moment / self.robot.total_mass()
    }

    /// Static stability margin of `sample`: its centre of mass (from its joint angles and body
    /// pose) against the support polygon of its stance feet (their world positions). Allocates
    /// nothing.
    pub fn stability_margin(&self, sample: &GaitSample) -> StabilityMargin {
        let com_body = self.center_of_mass(&sample.q);
        let com = sample.body_pose.body_to_world(&com_body);
        let mut points = [(Vector2::zeros(), LegId::LeftFront); NUM_LEGS];
        let mut n = 0;
        for leg in LegId::ALL {
            if sample.phases[leg.index()] == LegPhase::Stance {
                points[n] = (sample.feet_world[leg.index()].xy(), leg);
                n += 1;
            }
        }
        let (margin, nearest_edge) = support_margin(&mut points[..n], &com.xy());
        StabilityMargin {
            margin,
            center_of_mass: com,
            nearest_edge,
            legs_in_stance: n,
        }
    }
}

/// `(b - a) x (c - a)`, positive when `a, b, c` turn counter-clockwise.
fn cross(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Distance from `p` to the segment `a b`.
fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * s - p).norm()
}

/// Margin (m) of the point `p` in the convex hull of the foot positions `points` (ground
/// plane, sorted in place), as [`StabilityMargin::margin`] defines it, and the legs of the
/// nearest edge. Allocates nothing.
pub fn support_margin(
    points: &mut [(Vector2<f64>, LegId)],
    p: &Vector2<f64>,
) -> (f64, Option<(LegId, LegId)>) {
    match points.len() {
        0 => return (f64::NEG_INFINITY, None),
        1 => return (-(points[0].0 - p).norm(), None),
        _ => {}
    }
    // Andrew's monotone chain, counter-clockwise, on at most six points.
    points.sort_by(|a, b| a.0.x.total_cmp(&b.0.x).then(a.0.y.total_cmp(&b.0.y)));
    let mut hull = [(Vector2::zeros(), LegId::LeftFront); 2 * NUM_LEGS];
    let mut k = 0;
    for point in points.iter() {
        while k >= 2 && cross(&hull[k - 2].0, &hull[k - 1].0, &point.0) <= 0.0 {
            k -= 1;
        }
        hull[k] = *point;
        k += 1;
    }
    let lower = k + 1;
    for point in points.iter().rev().skip(1) {
        while k >= lower && cross(&hull[k - 2].0, &hull[k - 1].0, &point.0) <= 0.0 {
            k -= 1;
        }
        hull[k] = *point;
        k += 1;
    }
    k -= 1; // the chain ends on its first point
    let hull = &hull[..k.max(2)];
    let m = hull.len();
    let edges = (0..m).map(|e| (hull[e], hull[(e + 1) % m]));
    if m >= 3 {
        let inside = edges.clone().all(|(a, b)| cross(&a.0, &b.0, p) >= 0.0);
        let mut best = (f64::INFINITY, None);
        for (a, b) in edges {
            let d = if inside {
                cross(&a.0, &b.0, p) / (b.0 - a.0).norm()
            } else {
                segment_distance(p, &a.0, &b.0)
            };
            if d < best.0 {
                best = (d, Some((a.1, b.1)));
            }
        }
        if inside { best } else { (-best.0, best.1) }
    } else {
        let (a, b) = (hull[0], hull[1]);
        (-segment_distance(p, &a.0, &b.0), Some((a.1, b.1)))
    }
}
