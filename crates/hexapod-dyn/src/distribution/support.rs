//! The support polygon (convex hull of the stance feet seen from above) and the distance of a
//! point from it, for the analytic infeasibility checks of the distributor.

use nalgebra::Vector2;

/// Points closer than this (m) count as one vertex of the support polygon.
const SAME_POINT: f64 = 1e-12;

/// z component of `(b - a) x (c - a)`: positive when `a, b, c` turn counter-clockwise.
#[inline]
fn cross(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Distance (m) from `p` to the segment `a b`.
#[inline]
fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Convex hull, counter-clockwise, of up to 6 points (Andrew's monotone chain, collinear and
/// repeated points dropped): returns the vertices in `hull[..len]`.
fn convex_hull(points: &[Vector2<f64>]) -> ([Vector2<f64>; 12], usize) {
    let mut sorted = [Vector2::zeros(); 6];
    let n = points.len().min(6);
    sorted[..n].copy_from_slice(&points[..n]);
    let sorted = &mut sorted[..n];
    sorted.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let mut hull = [Vector2::zeros(); 12];
    let mut len = 0;
    // Lower hull, then upper hull; a vertex is kept only on a strict left turn.
    for pass in 0..2 {
        let start = len;
        let mut visit = |p: &Vector2<f64>| {
            while len >= start + 2 && cross(&hull[len - 2], &hull[len - 1], p) <= 0.0 {
                len -= 1;
            }
            if len == start || (hull[len - 1] - p).norm() > SAME_POINT {
                hull[len] = *p;
                len += 1;
            }
        };
        if pass == 0 {
            sorted.iter().for_each(&mut visit);
        } else {
            sorted.iter().rev().for_each(&mut visit);
        }
        // The last point of each chain is the first of the other.
        if len > start + 1 {
            len -= 1;
        }
    }
    // Degenerate sets: all points equal (one vertex) or collinear (two end points).
    if len == 0 && n > 0 {
        hull[0] = sorted[0];
        len = 1;
    }
    if len == 2 && (hull[0] - hull[1]).norm() <= SAME_POINT {
        len = 1;
    }
    (hull, len)
}

/// Distance (m) from `p` to the convex hull of `points` in the plane: zero inside or on the
/// boundary, infinite when there are no points. With one point it is the distance to it, with
/// collinear points the distance to their segment.
pub(crate) fn distance_outside_hull(points: &[Vector2<f64>], p: &Vector2<f64>) -> f64 {
    let (hull, len) = convex_hull(points);
    let hull = &hull[..len];
    match len {
        0 => f64::INFINITY,
        1 => (p - hull[0]).norm(),
        2 => segment_distance(p, &hull[0], &hull[1]),
        _ => {
            let edges = || (0..len).map(|k| (&hull[k], &hull[(k + 1) % len]));
            if edges().all(|(a, b)| cross(a, b, p) >= 0.0) {
                0.0
            } else {
                edges()
                    .map(|(a, b)| segment_distance(p, a, b))
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn square_inside_outside_and_corners() {
        let square = [
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
            v(0.5, 0.5),
        ];
        assert_eq!(distance_outside_hull(&square, &v(0.5, 0.2)), 0.0);
        assert_eq!(distance_outside_hull(&square, &v(1.0, 0.5)), 0.0);
        assert!((distance_outside_hull(&square, &v(1.5, 0.5)) - 0.5).abs() < 1e-15);
        let corner = distance_outside_hull(&square, &v(2.0, 2.0));
        assert!((corner - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn degenerate_sets() {
        assert_eq!(distance_outside_hull(&[], &v(0.0, 0.0)), f64::INFINITY);
        let one = [v(1.0, 1.0), v(1.0, 1.0)];
        assert!((distance_outside_hull(&one, &v(1.0, 2.0)) - 1.0).abs() < 1e-15);
        let line = [v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0)];
        assert_eq!(distance_outside_hull(&line, &v(1.5, 0.0)), 0.0);
        assert!((distance_outside_hull(&line, &v(1.0, 0.3)) - 0.3).abs() < 1e-15);
        assert!((distance_outside_hull(&line, &v(3.0, 0.0)) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn triangle_any_order() {
        let tri = [v(0.0, 1.0), v(-1.0, -1.0), v(1.0, -1.0)];
        let rev = [tri[2], tri[1], tri[0]];
        for pts in [tri, rev] {
            assert_eq!(distance_outside_hull(&pts, &v(0.0, 0.0)), 0.0);
            assert!((distance_outside_hull(&pts, &v(0.0, -2.0)) - 1.0).abs() < 1e-15);
        }
    }
}
