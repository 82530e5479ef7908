//! Geometry for the kernel: exact predicates, the empty-circle test in the
//! plane and on unfolded surface triangles, triangle angles, closest points,
//! segment/triangle intersection and the sweep of a line scalpel.
//!
//! Every decision that changes the mesh's topology goes through the exact
//! predicates of the [`robust`] crate (Shewchuk's adaptive arithmetic), so a
//! Delaunay flip never depends on a hand-tuned epsilon. Tolerances that remain
//! (the paper's `eps_edge`, `eps_entry`, `eps_exit`) are parameters of the
//! cutter, not of this module.
//!
//! No `bevy` import here: this module is usable from a plain `cargo test`.

pub mod bvh;
mod predicates;
mod segment;
pub mod sweep;

pub use predicates::{
    Orientation, incircle, is_delaunay_edge_2d, is_delaunay_edge_unfolded, orient2d, unfold_quad,
};
pub use segment::{
    ClosestPoints, SegmentTriangleHit, closest_point_on_triangle, closest_points_segments,
    point_segment_distance, point_segment_distance_squared, segment_triangle_intersection,
};
pub use sweep::{Degeneracy, SweepHit, SweepOutcome, sweep_edge};

use glam::{DVec2, DVec3};

/// The three interior angles of triangle `abc`, in radians, at `a`, `b` and `c`.
///
/// Works in 3D (a 2D triangle is given with z = 0). A degenerate triangle gives
/// angles that still sum to π where they are defined; a repeated point gives
/// `0` at the two coincident corners and π at the third.
pub fn triangle_angles(a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
    [angle_at(a, b, c), angle_at(b, c, a), angle_at(c, a, b)]
}

/// The angle at `p` between the rays `p→q` and `p→r`, in radians, in `[0, π]`.
///
/// Computed with `atan2(|u×v|, u·v)`, which stays accurate for angles close to
/// 0 and π (unlike `acos`).
pub fn angle_at(p: DVec3, q: DVec3, r: DVec3) -> f64 {
    let u = q - p;
    let v = r - p;
    let cross = u.cross(v).length();
    let dot = u.dot(v);
    if cross == 0.0 && dot == 0.0 {
        return 0.0;
    }
    // libm's atan2 rounds the same on every platform, so a cut replays bit
    // for bit everywhere (the standard library calls the system's).
    libm::atan2(cross, dot)
}

/// Twice the signed area of the planar triangle `abc` (positive when
/// counter-clockwise), computed exactly in sign by [`orient2d`].
pub fn signed_area_2d(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    0.5 * orient2d(a, b, c)
}

/// The (unsigned) area of triangle `abc` in 3D.
pub fn triangle_area(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    0.5 * (b - a).cross(c - a).length()
}

/// The non-normalized normal `(b − a) × (c − a)` of triangle `abc`.
pub fn triangle_normal(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    (b - a).cross(c - a)
}

/// Relative threshold below which a 3D triangle counts as flat: its area is
/// below `FLAT_TRIANGLE_RELATIVE_AREA` times the square of its longest edge.
///
/// This is the one tolerance of the kernel for 3D surfaces, where exactness is
/// not available for "is this triangle degenerate": the positions themselves
/// are rounded. Planar triangles (all z = 0) use the exact [`orient2d`] instead.
/// A triangle at this limit has a smallest angle of about 2·10⁻¹⁰ rad.
pub const FLAT_TRIANGLE_RELATIVE_AREA: f64 = 1e-10;

/// The smallest angle, in degrees, that a triangle of a valid mesh may have:
/// one below it is within rounding of 0° (and its largest angle of 180°), a
/// *degenerate* triangle that a finite-element solver or a renderer cannot
/// use. [`crate::mesh::SurfaceMesh::validate`] reports it, and no cutter step
/// leaves one (issue 11). About 1.7·10⁻⁵ rad: a triangle of unit edges whose
/// third corner is 10⁻⁵ from the opposite edge.
pub const DEGENERATE_ANGLE_DEG: f64 = 1e-3;

/// Whether triangle `abc` has an angle below [`DEGENERATE_ANGLE_DEG`] (or is
/// flat).
pub fn has_degenerate_angle(a: DVec3, b: DVec3, c: DVec3) -> bool {
    // The smallest angle α lies opposite the shortest edge, between the two
    // longer ones (lengths l₁ ≤ l₂), and sin α = 2·area / (l₁ l₂); α ≤ 60°, so
    // α < θ exactly when (2·area)² < sin²θ · l₁² · l₂². No trigonometry: this
    // runs on every operation's validity test.
    let [x, y, z] = [
        (b - a).length_squared(),
        (c - b).length_squared(),
        (a - c).length_squared(),
    ];
    // l₁² · l₂², the product of the two largest: the largest of the three
    // products (rounding is monotonic, so it is exactly that product).
    let longer = (x * y).max(y * z).max(x * z);
    let doubled_area_sq = triangle_normal(a, b, c).length_squared();
    // Written so that NaN counts as degenerate.
    doubled_area_sq.partial_cmp(&(SIN_SQ_DEGENERATE * longer)) != Some(std::cmp::Ordering::Greater)
}

/// sin² of [`DEGENERATE_ANGLE_DEG`] (a test checks it against `libm::sin`).
const SIN_SQ_DEGENERATE: f64 = 3.046174197557781e-10;

/// Whether triangle `abc` is degenerate (zero area or flatter than
/// [`FLAT_TRIANGLE_RELATIVE_AREA`]).
///
/// When all three points lie in the plane z = 0 the answer is exact
/// (`orient2d == 0`); otherwise the relative area test is used.
pub fn is_degenerate_triangle(a: DVec3, b: DVec3, c: DVec3) -> bool {
    if a.z == 0.0 && b.z == 0.0 && c.z == 0.0 {
        return orient2d(a.truncate(), b.truncate(), c.truncate()) == 0.0;
    }
    let longest = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let doubled_area = triangle_normal(a, b, c).length();
    // Written so that a NaN area counts as degenerate.
    doubled_area.partial_cmp(&(2.0 * FLAT_TRIANGLE_RELATIVE_AREA * longest))
        != Some(std::cmp::Ordering::Greater)
}

/// Whether the triangle `abc` has the same orientation as a reference normal.
///
/// In the plane (all z = 0, reference along +z) this is the exact test
/// `orient2d(a, b, c) > 0`. On a surface it asks that the triangle's normal
/// make an acute angle with `reference` and that the triangle is not
/// degenerate. Either way a triangle with an angle below
/// [`DEGENERATE_ANGLE_DEG`] does not count as oriented: every operation of
/// the kernel refuses to make one, as it refuses to invert a triangle.
pub fn keeps_orientation(a: DVec3, b: DVec3, c: DVec3, reference: DVec3) -> bool {
    if a.z == 0.0 && b.z == 0.0 && c.z == 0.0 && reference.x == 0.0 && reference.y == 0.0 {
        let o = orient2d(a.truncate(), b.truncate(), c.truncate());
        let turns = if reference.z > 0.0 { o > 0.0 } else { o < 0.0 };
        return turns && !has_degenerate_angle(a, b, c);
    }
    if is_degenerate_triangle(a, b, c) || has_degenerate_angle(a, b, c) {
        return false;
    }
    triangle_normal(a, b, c).dot(reference) > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sliver_threshold_is_the_sine_of_the_degenerate_angle_squared() {
        let s = libm::sin(DEGENERATE_ANGLE_DEG.to_radians());
        assert_eq!(SIN_SQ_DEGENERATE, s * s);
    }

    /// Triangles whose smallest angle is just above and just below the
    /// threshold, in every order of their corners (the smallest angle
    /// opposite each edge in turn) and at several scales.
    #[test]
    fn a_triangle_is_degenerate_exactly_when_its_smallest_angle_is_below_the_threshold() {
        for scale in [1e-6, 1.0, 1e6] {
            for (factor, degenerate) in [(0.5, true), (0.9, true), (1.1, false), (10.0, false)] {
                let angle = (DEGENERATE_ANGLE_DEG * factor).to_radians();
                // A right triangle with its smallest angle `angle` at the origin.
                let corners = [
                    DVec3::ZERO,
                    DVec3::new(scale, 0.0, 0.0),
                    DVec3::new(scale, scale * angle.tan(), 0.0),
                ];
                for k in 0..3 {
                    let [a, b, c] = [corners[k], corners[(k + 1) % 3], corners[(k + 2) % 3]];
                    assert_eq!(
                        has_degenerate_angle(a, b, c),
                        degenerate,
                        "scale {scale}, {factor} of the threshold, rotation {k}"
                    );
                }
            }
        }
        let nan = DVec3::new(f64::NAN, 0.0, 0.0);
        assert!(has_degenerate_angle(nan, DVec3::X, DVec3::Y));
        assert!(!has_degenerate_angle(DVec3::ZERO, DVec3::X, DVec3::Y));
    }
}
