//! The restrictions of §5.3.2, which keep incisions from interacting:
//! every triangle is incident with at most one active node. So
//!
//! - an incision into an edge or a triangle that is already active is
//!   refused;
//! - a node that separates active nodes (a neighbour of two of them) is not
//!   removed;
//! - an edge that separates two active nodes (whose flip would join them) is
//!   not flipped;
//! - an active node is not merged into a neighbour of another.
//!
//! With one incision in progress none of them ever applies. Both Delaunay
//! cutters, in the plane and on surfaces, check them with these functions.

use crate::geom;
use crate::mesh::{EdgeId, FaceId, SurfaceMesh, VertexId};
use glam::DVec3;

/// The smallest angle (radians, 5°) step-size control lets an active node
/// make when it is pressed against a restricted edge.
const FLAT: f64 = 0.0873;

/// Whether flipping `e` would join two different active nodes: the nodes
/// opposite it in its two triangles are both in `active`.
pub(crate) fn separates_active(mesh: &SurfaceMesh, e: EdgeId, active: &[VertexId]) -> bool {
    if active.len() < 2 || mesh.is_boundary_edge(e) {
        return false;
    }
    let h = e.halfedge();
    let c = mesh.origin(mesh.prev(h));
    let d = mesh.origin(mesh.prev(h.twin()));
    c != d && active.contains(&c) && active.contains(&d)
}

/// Whether some edge joins two active nodes: the invariant of §5.3.2 broken
/// (for tests: after every step this is `false`).
pub fn active_nodes_touch(mesh: &SurfaceMesh, active: &[VertexId]) -> bool {
    active
        .iter()
        .any(|&a| mesh.neighbours(a).any(|n| n != a && active.contains(&n)))
}

/// Whether node `v` is active or a neighbour of an active node (a new
/// incision there would share a triangle with one).
pub(crate) fn node_touches_active(mesh: &SurfaceMesh, v: VertexId, active: &[VertexId]) -> bool {
    active.contains(&v) || mesh.neighbours(v).any(|n| active.contains(&n))
}

/// Whether triangle `f` is active (a corner is an active node).
pub(crate) fn face_touches_active(mesh: &SurfaceMesh, f: FaceId, active: &[VertexId]) -> bool {
    mesh.face_vertices(f).iter().any(|v| active.contains(v))
}

/// Whether a node put on edge `e` (a boundary edge entered, or an edge
/// split) would share a triangle with an active node: a corner of a
/// triangle at `e` is active, or (for a boundary node taken as it is) an
/// end of `e` is next to one.
pub(crate) fn edge_touches_active(mesh: &SurfaceMesh, e: EdgeId, active: &[VertexId]) -> bool {
    if active.is_empty() {
        return false;
    }
    let [p, q] = mesh.edge_vertices(e);
    edge_touches_other_active(mesh, e, VertexId(u32::MAX), active)
        || node_touches_active(mesh, p, active)
        || node_touches_active(mesh, q, active)
}

/// Whether a corner of a triangle at `e` other than `a` is active.
pub(crate) fn edge_touches_other_active(
    mesh: &SurfaceMesh,
    e: EdgeId,
    a: VertexId,
    active: &[VertexId],
) -> bool {
    let h = e.halfedge();
    [h, h.twin()].into_iter().any(|x| {
        mesh.face(x).is_some_and(|f| {
            mesh.face_vertices(f)
                .iter()
                .any(|&v| v != a && active.contains(&v))
        })
    })
}

/// Whether node `n`, a neighbour of the active node `a`, separates `a` from
/// another active node (so it must not be removed, nor `a` merged into it).
pub(crate) fn separates_from_other(
    mesh: &SurfaceMesh,
    n: VertexId,
    a: VertexId,
    active: &[VertexId],
) -> bool {
    active.len() > 1 && mesh.neighbours(n).any(|m| m != a && active.contains(&m))
}

/// Whether moving active node `a` to `p` would press it onto a restricted
/// edge in front of it (one it may not flip away): a triangle at `a` whose
/// far edge separates `a` from another active node would get an angle below
/// 5° (and smaller than it has). Step-size control, halving the move until
/// it inverts nothing, would otherwise creep onto the edge and leave a sliver
/// there until the other incision arrives (Figure 5.13).
pub(crate) fn presses_on_restricted_edge(
    mesh: &SurfaceMesh,
    a: VertexId,
    p: DVec3,
    active: &[VertexId],
) -> bool {
    if active.len() < 2 {
        return false;
    }
    let smallest = |x: DVec3, y: DVec3, z: DVec3| {
        geom::triangle_angles(x, y, z)
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    };
    mesh.outgoing(a).any(|h| {
        if mesh.face(h).is_none() {
            return false;
        }
        let l = mesh.next(h);
        if !separates_active(mesh, l.edge(), active) {
            return false;
        }
        let (u, w) = (mesh.position(mesh.origin(l)), mesh.position(mesh.target(l)));
        let after = smallest(p, u, w);
        after < FLAT && after < smallest(mesh.position(a), u, w)
    })
}
