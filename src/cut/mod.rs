//! The cutting algorithm (no `bevy` here): the Delaunay cutter of §5.2 and the
//! subdivision baseline of Figure 5.16, driven by plain calls
//! ([`Cutter::move_scalpel`], [`Cutter::lift`]) that each return a
//! [`StepReport`] of what happened.

mod params;
mod planar;
mod replay;
mod report;
mod subdivision;
pub mod trajectory;

pub use params::{CutParams, ThresholdScale};
pub use planar::{DelaunayCutter, IncisionRecord, Phase};
pub use replay::{ReplayStats, replay};
pub use report::{CutEvent, Refusal, StepReport};
pub use subdivision::SubdivisionCutter;

use crate::geom::orient2d;
use crate::mesh::{HalfEdgeId, SurfaceMesh};
use glam::DVec2;

/// A cutter driven by scalpel positions: the Delaunay method or the
/// subdivision baseline.
pub trait Cutter {
    /// Moves the scalpel (a point in the plane of the mesh) to `p`.
    fn move_scalpel(&mut self, p: DVec2) -> StepReport;
    /// Lifts the scalpel: the current contact ends.
    fn lift(&mut self) -> StepReport;
    /// The mesh as cut so far.
    fn mesh(&self) -> &SurfaceMesh;
    /// The incisions made so far: the realized incision and the scalpel path
    /// inside the mesh, for each contact that entered the mesh.
    fn incisions(&self) -> &[IncisionRecord];
    /// Whether a scalpel moving from `from` to `to` would enter the mesh
    /// through its boundary (no state changes). Tests the boundary edges.
    fn enters(&self, from: DVec2, to: DVec2) -> bool {
        find_entry(self.mesh(), from, to, |_| false).is_some()
    }
}

/// Where a scalpel moving from `q` to `p` enters the mesh: the first boundary
/// half-edge it crosses from outside (the left of a boundary half-edge) to
/// inside, skipping edges `skip` rejects. Returns the half-edge, the crossing
/// point and its parameter along `qp`. Exact orientation tests decide the
/// crossing; only the point is rounded.
pub(crate) fn find_entry(
    mesh: &SurfaceMesh,
    q: DVec2,
    p: DVec2,
    skip: impl Fn(HalfEdgeId) -> bool,
) -> Option<(HalfEdgeId, DVec2, f64)> {
    let mut best: Option<(HalfEdgeId, DVec2, f64)> = None;
    for h in mesh.halfedges() {
        if mesh.face(h).is_some() || skip(h) {
            continue;
        }
        let u = mesh.position(mesh.origin(h)).truncate();
        let w = mesh.position(mesh.target(h)).truncate();
        let oq = orient2d(u, w, q);
        if !(oq >= 0.0 && orient2d(u, w, p) < 0.0) {
            continue;
        }

        // The scalpel crosses the line uw; does it cross the segment?
        let (a, b) = (orient2d(q, p, u), orient2d(q, p, w));
        if (a > 0.0 && b > 0.0) || (a < 0.0 && b < 0.0) {
            continue;
        }
        // Through an end of the edge, the scalpel enters only if it heads into
        // a triangle there (and not along the outside of the boundary).
        if a == 0.0 && !heads_into_mesh(mesh, mesh.origin(h), p)
            || b == 0.0 && !heads_into_mesh(mesh, mesh.target(h), p)
        {
            continue;
        }
        if let Some((t, x)) = line_crossing(q, p, u, w)
            && best.is_none_or(|(_, _, bt)| t < bt)
        {
            best = Some((h, x, t));
        }
    }
    best
}

/// Whether the direction from node `n` toward `p` points into one of its
/// triangles (exact).
pub(crate) fn heads_into_mesh(mesh: &SurfaceMesh, n: crate::mesh::VertexId, p: DVec2) -> bool {
    let pn = mesh.position(n).truncate();
    if pn == p {
        return false;
    }
    mesh.outgoing(n).any(|h| {
        if mesh.face(h).is_none() {
            return false;
        }
        let u = mesh.position(mesh.target(h)).truncate();
        let w = mesh.position(mesh.target(mesh.next(h))).truncate();
        orient2d(pn, u, p) >= 0.0 && orient2d(pn, p, w) >= 0.0
    })
}

/// Where segment `ab` meets the line through `cd`: the parameter along `ab`
/// and the point, or `None` when parallel.
pub(crate) fn line_crossing(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<(f64, DVec2)> {
    let r = b - a;
    let s = d - c;
    let den = r.perp_dot(s);
    if den == 0.0 {
        return None;
    }
    let t = ((c - a).perp_dot(s) / den).clamp(0.0, 1.0);
    Some((t, a + r * t))
}

/// Where segment `ab` properly meets segment `cd` (exact test), with the
/// parameter along `ab`.
pub(crate) fn segment_crossing(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<(f64, DVec2)> {
    let (o1, o2) = (orient2d(a, b, c), orient2d(a, b, d));
    let (o3, o4) = (orient2d(c, d, a), orient2d(c, d, b));
    let straddles = |x: f64, y: f64| (x >= 0.0 && y <= 0.0) || (x <= 0.0 && y >= 0.0);
    if !(straddles(o1, o2) && straddles(o3, o4)) || (o1 == 0.0 && o2 == 0.0) {
        return None;
    }
    line_crossing(a, b, c, d)
}
