//! The line scalpel (§5.3) and the bound on its movement, `d_max` (Figure
//! 5.11).

use crate::geom;
use crate::geom::sweep::{SweepOutcome, sweep_edge};
use crate::mesh::{FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The line scalpel: the segment from its head `h` (the end held) to its tip
/// `t` (the end that pierces a surface), the paper's `ht` (§5.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Blade {
    /// The head `h`.
    pub head: DVec3,
    /// The tip `t`.
    pub tip: DVec3,
}

impl Blade {
    /// The blade from `head` to `tip`.
    pub fn new(head: DVec3, tip: DVec3) -> Self {
        Self { head, tip }
    }

    /// The blade a fraction `s` of the way from `self` to `to` (both ends at
    /// constant velocity).
    pub fn lerp(self, to: Blade, s: f64) -> Blade {
        Blade {
            head: self.head.lerp(to.head, s),
            tip: self.tip.lerp(to.tip, s),
        }
    }

    /// How far the farther-moving end travels from `self` to `to`.
    pub fn movement(self, to: Blade) -> f64 {
        (to.head - self.head)
            .length()
            .max((to.tip - self.tip).length())
    }

    /// Whether both ends are finite.
    pub fn is_finite(self) -> bool {
        self.head.is_finite() && self.tip.is_finite()
    }

    /// The distance from `p` to the blade.
    pub fn distance_to(self, p: DVec3) -> f64 {
        geom::point_segment_distance(p, self.head, self.tip).0
    }
}

/// Figure 5.11: the smallest distance between the blade's line and the lines
/// of the edges opposite the active node `a`. If neither end of the blade
/// moves farther than this, the blade cannot reach any of those edges, so it
/// still meets the active triangles.
pub(super) fn d_max(mesh: &SurfaceMesh, a: VertexId, blade: Blade) -> f64 {
    let d1 = blade.tip - blade.head;
    let mut best = f64::INFINITY;
    for h in mesh.outgoing(a) {
        if mesh.face(h).is_none() {
            continue;
        }
        let l = mesh.next(h);
        let p = mesh.position(mesh.origin(l));
        let q = mesh.position(mesh.target(l));
        let d2 = q - p;
        let n = d1.cross(d2);
        let r = p - blade.head;
        let dist = if n.length_squared() > 1e-24 * d1.length_squared() * d2.length_squared() {
            r.dot(n).abs() / n.length()
        } else {
            r.cross(d1).length() / d1.length().max(f64::MIN_POSITIVE)
        };
        best = best.min(dist);
    }
    best
}

/// A sweep crossing this close to an end of the blade (as a fraction of its
/// length) is the end's contact, not the middle's.
const TIP_END: f64 = 1e-6;

/// The third case of Figure 5.12: where and when the middle of the blade,
/// moving from `from` to `to`, strikes interior half-edge `g` of `mesh`
/// while it is exposed to it. Seen along the blade, the edge is a line and
/// each of its triangles a half-plane: the edge is exposed when both lie on
/// the same side and the blade crosses into that side (it meets neither
/// triangle before and both after). A crossing at the tip is the tip's
/// contact. Both the Delaunay surface cutter and the subdivision baseline
/// start their cuts here.
pub(crate) fn strikes_exposed_edge(
    mesh: &SurfaceMesh,
    from: Blade,
    to: Blade,
    g: HalfEdgeId,
) -> Option<(DVec3, f64)> {
    let (a, b) = (mesh.position(mesh.origin(g)), mesh.position(mesh.target(g)));
    let o1 = mesh.position(mesh.origin(mesh.prev(g)));
    let o2 = mesh.position(mesh.origin(mesh.prev(g.twin())));
    let SweepOutcome::Hits(hits) = sweep_edge(from.head, from.tip, to.head, to.tip, a, b) else {
        return None;
    };
    for hit in hits {
        if hit.lambda <= TIP_END || hit.lambda >= 1.0 - TIP_END {
            continue;
        }
        let time = hit.time();
        let head = from.head.lerp(to.head, time);
        let tip = from.tip.lerp(to.tip, time);
        let axis = (head - tip).cross(b - a);
        let scale = (head - tip).length() * (b - a).length();
        if axis.length() <= 1e-9 * scale {
            continue; // the blade along the edge: no side to speak of
        }
        let (s1, s2) = (axis.dot(o1 - a), axis.dot(o2 - a));
        let v = (to.head - from.head) * hit.lambda + (to.tip - from.tip) * (1.0 - hit.lambda);
        let s = axis.dot(v);
        if s1 * s2 > 0.0 && s * s1 > 0.0 {
            return Some((a * hit.mu + b * (1.0 - hit.mu), time));
        }
    }
    None
}

/// How the blade touches the mesh during a move, where an incision (or the
/// subdivision baseline's cut) may start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Contact {
    /// The sweep crosses boundary half-edge `h` (its face is `None`) at `at`.
    Boundary { h: HalfEdgeId, at: DVec3 },
    /// The tip pierces face `face` at `at` (barycentric `w`).
    Tip {
        face: FaceId,
        at: DVec3,
        w: [f64; 3],
    },
    /// The middle of the blade strikes interior half-edge `h` at `at`, an
    /// *exposed* edge: both of its triangles lie ahead of the blade there (a
    /// ridge or the apex of a fold met from outside), so the blade meets
    /// neither before and both after (the third case of Figure 5.12,
    /// [`strikes_exposed_edge`]).
    Edge { h: HalfEdgeId, at: DVec3 },
}

impl Contact {
    /// Where it touches.
    pub(crate) fn at(&self) -> DVec3 {
        match *self {
            Contact::Boundary { at, .. } | Contact::Tip { at, .. } | Contact::Edge { at, .. } => at,
        }
    }

    /// Whether the element it names is still as it was found in `mesh` (an
    /// earlier entry in the same step may have split it): a boundary edge
    /// on the boundary, the triangle, an interior edge inside.
    pub(crate) fn is_alive(&self, mesh: &SurfaceMesh) -> bool {
        match *self {
            Contact::Boundary { h, .. } => mesh.is_halfedge_alive(h) && mesh.face(h).is_none(),
            Contact::Tip { face, .. } => mesh.is_face_alive(face),
            Contact::Edge { h, .. } => {
                mesh.is_halfedge_alive(h) && mesh.face(h).is_some() && mesh.face(h.twin()).is_some()
            }
        }
    }
}

/// For the tip going through a triangle of normal `normal` at time `t` of
/// the move from `from` to `to`: positive when the blade then reaches
/// through the triangle's plane from the tip on (the blade from head to tip
/// goes toward the side the tip went to), negative when the tip is pulled
/// back out of it.
pub(crate) fn tip_goes_through(normal: DVec3, from: Blade, to: Blade, t: f64) -> f64 {
    let blade = from.lerp(to, t);
    normal.dot(to.tip - from.tip) * normal.dot(blade.tip - blade.head)
}
