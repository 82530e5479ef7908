//! Exact orientation and in-circle predicates, and the empty-circle test for a
//! mesh edge (§5.2.1, Figure 5.3), in the plane and on a surface unfolded into
//! a plane (§5.3.1).

use glam::{DVec2, DVec3};
use robust::Coord;

fn coord(p: DVec2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Twice the signed area of `abc`: positive when `a, b, c` turn
/// counter-clockwise, negative when clockwise, exactly zero when collinear.
///
/// Exact in sign for any finite input (Shewchuk's adaptive predicate from the
/// `robust` crate).
pub fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    robust::orient2d(coord(a), coord(b), coord(c))
}

/// Positive when `d` lies strictly inside the circle through `a, b, c`
/// (given counter-clockwise), negative when outside, zero when cocircular.
///
/// Exact in sign (the `robust` crate). If `a, b, c` are clockwise the sign is
/// reversed.
pub fn incircle(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> f64 {
    robust::incircle(coord(a), coord(b), coord(c), coord(d))
}

/// The sign of an exact predicate, as a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    /// Counter-clockwise turn (positive area).
    CounterClockwise,
    /// Clockwise turn (negative area).
    Clockwise,
    /// Collinear points (zero area).
    Collinear,
}

impl Orientation {
    /// The orientation of `a, b, c`.
    pub fn of(a: DVec2, b: DVec2, c: DVec2) -> Self {
        let o = orient2d(a, b, c);
        if o > 0.0 {
            Self::CounterClockwise
        } else if o < 0.0 {
            Self::Clockwise
        } else {
            Self::Collinear
        }
    }
}

/// The empty-circle test for the edge `ab` in the plane, with `c` the node
/// opposite the edge on its left (triangle `abc` counter-clockwise) and `d` the
/// node opposite on its right (triangle `bad` counter-clockwise).
///
/// Returns `true` when the edge is *legal* (Delaunay): `d` is not strictly
/// inside the circumcircle of `abc`. Cocircular points count as legal, so a
/// flip is only ever done when it strictly helps, which guarantees that
/// repeated flipping terminates in the plane.
pub fn is_delaunay_edge_2d(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    incircle(a, b, c, d) <= 0.0
}

/// Unfolds the two triangles `abc` and `bad` of an edge `ab` of a surface into
/// one plane (§5.3.1: "the incident triangles are unfolded to be coplanar").
///
/// Returns the 2D positions of `a, b, c, d`: `a` at the origin, `b` on the
/// positive x-axis, `c` above the axis and `d` below it, each at its true 3D
/// distances from `a` and `b`. For a planar pair this is a rigid motion of the
/// plane; for a folded pair it is the hinge rotation about `ab` that lays
/// `bad` flat beside `abc`.
pub fn unfold_quad(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> [DVec2; 4] {
    let ab = b - a;
    let len = ab.length();
    let axis = if len > 0.0 { ab / len } else { DVec3::X };
    let place = |p: DVec3, above: bool| {
        let v = p - a;
        let x = v.dot(axis);
        let y = (v - axis * x).length();
        DVec2::new(x, if above { y } else { -y })
    };
    [
        DVec2::ZERO,
        DVec2::new(len, 0.0),
        place(c, true),
        place(d, false),
    ]
}

/// The 3D empty-circle test of §5.3.1 for the edge `ab` with opposite nodes
/// `c` (triangle `abc`) and `d` (triangle `bad`): the two triangles are
/// unfolded into one plane ([`unfold_quad`]) and the 2D criterion is applied.
///
/// Returns `true` when the edge is legal. In the plane z = 0 this agrees with
/// [`is_delaunay_edge_2d`] on exact inputs; on a surface the unfolded positions
/// are rounded, after which the predicate is exact.
pub fn is_delaunay_edge_unfolded(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> bool {
    if a.z == 0.0 && b.z == 0.0 && c.z == 0.0 && d.z == 0.0 {
        let (a2, b2, c2, d2) = (a.truncate(), b.truncate(), c.truncate(), d.truncate());
        // Orient so that abc is counter-clockwise.
        return if orient2d(a2, b2, c2) >= 0.0 {
            is_delaunay_edge_2d(a2, b2, c2, d2)
        } else {
            is_delaunay_edge_2d(b2, a2, c2, d2)
        };
    }
    let [a2, b2, c2, d2] = unfold_quad(a, b, c, d);
    is_delaunay_edge_2d(a2, b2, c2, d2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_signs_are_exact_for_nearly_collinear_points() {
        let a = DVec2::new(0.5, 0.5);
        let b = DVec2::new(12.0, 12.0);
        let c = DVec2::new(24.0, 24.0);
        assert_eq!(Orientation::of(a, b, c), Orientation::Collinear);
        let c_up = DVec2::new(24.0, 24.0 + f64::EPSILON * 32.0);
        assert_eq!(Orientation::of(a, b, c_up), Orientation::CounterClockwise);
        assert_eq!(Orientation::of(a, c_up, b), Orientation::Clockwise);
    }

    #[test]
    fn square_diagonal_is_cocircular_hence_legal_and_a_long_diamond_is_not() {
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(1.0, 1.0));
        let (c, d) = (DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0));
        // c is left of a→b and d right of it; all four are cocircular.
        assert_eq!(incircle(a, b, c, d), 0.0);
        assert!(is_delaunay_edge_2d(a, b, c, d));
        assert!(is_delaunay_edge_2d(b, a, d, c));
        // A long thin diamond: the long diagonal is illegal.
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(4.0, 0.0));
        let (c, d) = (DVec2::new(2.0, 0.3), DVec2::new(2.0, -0.3));
        assert!(!is_delaunay_edge_2d(a, b, c, d));
        // Its short diagonal is legal.
        assert!(is_delaunay_edge_2d(d, c, a, b));
    }

    #[test]
    fn unfolding_a_folded_pair_matches_the_flat_pair() {
        let a = DVec3::new(0.0, 0.0, 0.0);
        let b = DVec3::new(4.0, 0.0, 0.0);
        let c = DVec3::new(2.0, 0.3, 0.0);
        // d rotated about the x-axis by 90 degrees out of the plane.
        let d = DVec3::new(2.0, 0.0, -0.3);
        let [a2, b2, c2, d2] = unfold_quad(a, b, c, d);
        assert!((c2 - DVec2::new(2.0, 0.3)).length() < 1e-12);
        assert!((d2 - DVec2::new(2.0, -0.3)).length() < 1e-12);
        assert_eq!(a2, DVec2::ZERO);
        assert_eq!(b2, DVec2::new(4.0, 0.0));
        assert!(!is_delaunay_edge_unfolded(a, b, c, d));
        // The same pair laid flat gives the same verdict.
        assert!(!is_delaunay_edge_unfolded(
            a,
            b,
            c,
            DVec3::new(2.0, -0.3, 0.0)
        ));
    }
}
