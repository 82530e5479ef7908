//! Closest points of segments and segment/triangle intersection.

use glam::DVec3;

/// The closest points of two segments `p0p1` and `q0q1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoints {
    /// Parameter along the first segment: the point is `p0 + s (p1 − p0)`, `s ∈ [0, 1]`.
    pub s: f64,
    /// Parameter along the second segment: the point is `q0 + t (q1 − q0)`, `t ∈ [0, 1]`.
    pub t: f64,
    /// The closest point on the first segment.
    pub on_first: DVec3,
    /// The closest point on the second segment.
    pub on_second: DVec3,
    /// The distance between them.
    pub distance: f64,
}

/// The closest points of segments `p0p1` and `q0q1` (Ericson, *Real-Time
/// Collision Detection*, §5.1.9), handling zero-length and parallel segments.
///
/// For parallel segments the answer is one of the closest pairs (the one with
/// the smallest `s`, then the smallest `t`, among the clamped candidates).
pub fn closest_points_segments(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> ClosestPoints {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t);
    if a == 0.0 && e == 0.0 {
        s = 0.0;
        t = 0.0;
    } else if a == 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e == 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let on_first = p0 + d1 * s;
    let on_second = q0 + d2 * t;
    ClosestPoints {
        s,
        t,
        on_first,
        on_second,
        distance: (on_first - on_second).length(),
    }
}

/// The distance from point `p` to segment `ab`, and the parameter `t ∈ [0, 1]`
/// of the closest point `a + t (b − a)`.
pub fn point_segment_distance(p: DVec3, a: DVec3, b: DVec3) -> (f64, f64) {
    let (d2, t) = point_segment_distance_squared(p, a, b);
    (d2.sqrt(), t)
}

/// [`point_segment_distance`] squared (its distance is exactly the square
/// root of this one), for a search of the farthest of many points that takes
/// one square root instead of one for each point.
#[inline]
pub fn point_segment_distance_squared(p: DVec3, a: DVec3, b: DVec3) -> (f64, f64) {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((a + ab * t - p).length_squared(), t)
}

/// The point of triangle `abc` closest to `p` (Ericson, *Real-Time Collision
/// Detection*, §5.1.5), and its barycentric coordinates with respect to
/// `(a, b, c)`.
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, [f64; 3]) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, [0.0, 1.0 - w, w]);
    }
    let denom = va + vb + vc;
    if denom == 0.0 || !denom.is_finite() {
        // A degenerate triangle: the nearest of its corners.
        let best = [(a, 0), (b, 1), (c, 2)]
            .into_iter()
            .min_by(|x, y| {
                (x.0 - p)
                    .length_squared()
                    .total_cmp(&(y.0 - p).length_squared())
            })
            .unwrap_or((a, 0));
        let mut w = [0.0; 3];
        w[best.1] = 1.0;
        return (best.0, w);
    }
    let v = vb / denom;
    let w = vc / denom;
    (a + ab * v + ac * w, [1.0 - v - w, v, w])
}

/// Where a segment meets a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentTriangleHit {
    /// Parameter along the segment `p0 + t (p1 − p0)`, in `[0, 1]`.
    pub t: f64,
    /// Barycentric coordinates of the hit point with respect to the
    /// triangle's corners `(a, b, c)`; they sum to 1 and are all in `[0, 1]`.
    pub barycentric: [f64; 3],
    /// The hit point.
    pub point: DVec3,
}

/// The intersection of segment `p0p1` with triangle `abc`
/// (Möller–Trumbore), including hits on the triangle's edges and corners.
///
/// Returns `None` when they do not meet, and also when the segment lies in the
/// triangle's plane (a coplanar segment has no single crossing point; callers
/// that need that case test the triangle's edges with
/// [`closest_points_segments`]).
pub fn segment_triangle_intersection(
    p0: DVec3,
    p1: DVec3,
    a: DVec3,
    b: DVec3,
    c: DVec3,
) -> Option<SegmentTriangleHit> {
    let dir = p1 - p0;
    let e1 = b - a;
    let e2 = c - a;
    let pvec = dir.cross(e2);
    let det = e1.dot(pvec);
    let scale = dir.length() * e1.length() * e2.length();
    if scale == 0.0 || det.abs() <= 1e-14 * scale {
        return None;
    }
    let inv = 1.0 / det;
    let tvec = p0 - a;
    let u = tvec.dot(pvec) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qvec = tvec.cross(e1);
    let v = dir.dot(qvec) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qvec) * inv;
    if !(0.0..=1.0).contains(&t) {
        return None;
    }
    Some(SegmentTriangleHit {
        t,
        barycentric: [1.0 - u - v, u, v],
        point: p0 + dir * t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments_meet_at_their_crossing() {
        let c = closest_points_segments(
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, -1.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        );
        assert!((c.s - 0.5).abs() < 1e-12 && (c.t - 0.5).abs() < 1e-12);
        assert!((c.distance - 1.0).abs() < 1e-12);
    }

    #[test]
    fn parallel_and_point_segments_are_handled() {
        let c = closest_points_segments(
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(3.0, 1.0, 0.0),
        );
        assert!((c.distance - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.s, 1.0);
        let p = closest_points_segments(DVec3::Y, DVec3::Y, DVec3::ZERO, DVec3::X * 2.0);
        assert!((p.distance - 1.0).abs() < 1e-12);
        assert_eq!(p.on_second, DVec3::ZERO);
    }

    #[test]
    fn segment_hits_triangle_inside_and_misses_outside() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let hit = segment_triangle_intersection(
            DVec3::new(0.25, 0.25, 1.0),
            DVec3::new(0.25, 0.25, -1.0),
            a,
            b,
            c,
        )
        .expect("hits");
        assert!((hit.t - 0.5).abs() < 1e-12);
        assert!((hit.barycentric[1] - 0.25).abs() < 1e-12);
        assert!(
            segment_triangle_intersection(
                DVec3::new(0.8, 0.8, 1.0),
                DVec3::new(0.8, 0.8, -1.0),
                a,
                b,
                c
            )
            .is_none()
        );
        // Too short to reach.
        assert!(
            segment_triangle_intersection(
                DVec3::new(0.25, 0.25, 1.0),
                DVec3::new(0.25, 0.25, 0.5),
                a,
                b,
                c
            )
            .is_none()
        );
        // Coplanar.
        assert!(
            segment_triangle_intersection(
                DVec3::new(-1.0, 0.2, 0.0),
                DVec3::new(2.0, 0.2, 0.0),
                a,
                b,
                c
            )
            .is_none()
        );
    }

    #[test]
    fn point_segment_distance_clamps_to_the_ends() {
        let (d, t) = point_segment_distance(DVec3::new(2.0, 1.0, 0.0), DVec3::ZERO, DVec3::X);
        assert_eq!(t, 1.0);
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn the_squared_distance_is_the_square_of_the_distance_bit_for_bit() {
        // The planar cutter's path following compares squared distances and
        // takes one root: its decisions must be those the distances give.
        let mut x = 0.37f64;
        let mut next = || {
            x = (x * 7919.0 + 0.123).fract();
            4.0 * x - 2.0
        };
        for _ in 0..1000 {
            let p = DVec3::new(next(), next(), 0.0);
            let a = DVec3::new(next(), next(), 0.0);
            let b = if next() > 1.5 {
                a
            } else {
                DVec3::new(next(), next(), 0.0)
            };
            let (d, t) = point_segment_distance(p, a, b);
            let (d2, t2) = point_segment_distance_squared(p, a, b);
            assert_eq!(t, t2);
            assert_eq!(d.to_bits(), d2.sqrt().to_bits());
            assert!((d2 - (p - (a + (b - a) * t)).length_squared()).abs() <= 1e-12);
        }
    }
}
