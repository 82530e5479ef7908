//! Delaunay repair by edge flips (Lawson's algorithm), with one hook for edges
//! that are legal by definition (spade's `is_defined_legal`), so that repair
//! never flips a cut edge or an edge between two incisions.
//!
//! The mesh operations themselves know nothing of Delaunay; this module layers
//! the empty-circle rule (§5.2.1, and its unfolded form of §5.3.1) on top of
//! [`SurfaceMesh::can_flip`]/[`SurfaceMesh::flip`].

use super::{EdgeId, SurfaceMesh};
use crate::geom;

/// How many flips a repair may make per seed edge before it stops. In the
/// plane Lawson's algorithm terminates on its own; on a curved surface the
/// unfolded criterion is a heuristic (§5.3.1: "it is not clear whether this
/// flipping criterion leads to a terminating algorithm"), so repair is bounded.
pub const MAX_FLIPS_PER_SEED: usize = 16;

/// Whether edge `e` satisfies the empty-circle criterion (§5.2.1, Figure 5.3),
/// its two triangles unfolded into one plane on a surface (§5.3.1). Boundary
/// edges are legal.
pub fn is_delaunay(mesh: &SurfaceMesh, e: EdgeId) -> bool {
    let Some([a, b, c, d]) = mesh.edge_quad(e) else {
        return true;
    };
    geom::is_delaunay_edge_unfolded(a, b, c, d)
}

/// What a Delaunay repair did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Legalization {
    /// Number of flips made.
    pub flips: usize,
    /// Whether the repair stopped at its flip budget with illegal edges left.
    pub capped: bool,
}

/// Flips illegal edges, starting from `seeds` and spreading to the outer
/// edges of every flipped quadrilateral, until every edge reached is legal,
/// cannot be flipped ([`SurfaceMesh::can_flip`] refuses: locked, seam,
/// Figure 5.9, not convex), or is legal by definition (`is_defined_legal`).
pub fn legalize(
    mesh: &mut SurfaceMesh,
    seeds: impl IntoIterator<Item = EdgeId>,
    is_defined_legal: impl Fn(&SurfaceMesh, EdgeId) -> bool,
) -> Legalization {
    let mut stack: Vec<EdgeId> = seeds.into_iter().collect();
    let budget = MAX_FLIPS_PER_SEED * stack.len() + 64;
    let mut out = Legalization::default();
    while let Some(e) = stack.pop() {
        if !mesh.is_edge_alive(e) || is_delaunay(mesh, e) || is_defined_legal(mesh, e) {
            continue;
        }
        if mesh.can_flip(e).is_err() {
            continue;
        }
        if out.flips == budget {
            out.capped = true;
            break;
        }
        mesh.flip(e);
        out.flips += 1;
        let h = e.halfedge();
        for x in [h, h.twin()] {
            stack.push(mesh.next(x).edge());
            stack.push(mesh.prev(x).edge());
        }
    }
    out
}

/// Repairs the whole mesh: every edge is a seed. A global pass, for building
/// meshes (for example the `random` generator), never for a scalpel step.
pub fn legalize_all(mesh: &mut SurfaceMesh) -> Legalization {
    let seeds: Vec<EdgeId> = mesh.edges().collect();
    legalize(mesh, seeds, |_, _| false)
}
