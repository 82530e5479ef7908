//! Relaxation behind the scalpel: our addition to the paper (issue 11), used
//! by both Delaunay cutters.
//!
//! The paper's remeshing (§5.2.2) only flips edges and removes nodes, so the
//! triangles an incision leaves keep the angles its nodes happened to give
//! them (7.4° after Figure 5.16's stroke). Once the incision split has passed
//! a region (its nodes are no longer next to an active node), the **free
//! nodes** around the incision's new nodes (internal, not on a texture seam,
//! not at a locked edge, not next to an active node) are moved to improve the
//! worst triangle around them: to the optimal-Delaunay position (the
//! area-weighted mean of their triangles' circumcentres; the centroid of
//! their neighbours where no circumcentre can be weighed), else halfway or a
//! quarter of the way to it, else a slide along one of their edges toward
//! it, the first that makes the worst triangle of their star better and
//! inverts none (each is checked against the surface on a curved mesh,
//! which is what relaxation costs). Each move is followed by
//! Delaunay flips (by the cutter, with its own restrictions). On a curved
//! surface the moved node is put back on the surface before cutting, so
//! relaxation does not change the skin's shape; its texture coordinate is
//! interpolated where it lands. No node is added or removed.

use super::report::{CutEvent, StepReport};
use crate::mesh::{SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

mod behind;
mod node;
mod slide;
#[cfg(test)]
mod tests;

pub(crate) use behind::*;
pub(crate) use node::*;
pub(crate) use slide::*;

/// The mean ratio of triangle `abc`: 4√3·area / (sum of squared edges), 1 for
/// an equilateral triangle, 0 for a flat one. Small when an angle is small or
/// large.
pub(crate) fn mean_ratio(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let s = (b - a).length_squared() + (c - b).length_squared() + (a - c).length_squared();
    if s <= 0.0 {
        return 0.0;
    }
    2.0 * 3f64.sqrt() * (b - a).cross(c - a).length() / s
}

/// The worst mean ratio of the triangles at `v`, with `v` at `p`.
pub(super) fn star_quality(mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> f64 {
    mesh.vertex_faces(v)
        .map(|f| {
            let [a, b, c] = mesh
                .face_vertices(f)
                .map(|x| if x == v { p } else { mesh.position(x) });
            mean_ratio(a, b, c)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The surface before cutting, for relaxation on a curved surface.
pub(crate) trait Surface {
    /// The point of the surface nearest `p`.
    fn onto(&self, p: DVec3) -> DVec3;
    /// How far the triangles at `v` stray from the surface with `v` at `p`.
    fn stray(&self, mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> f64;
    /// Whether they stray no farther than they may (a limit of the
    /// surface's; farther is allowed only when no farther than with `v`
    /// where it is). Usually answered sooner than [`Surface::stray`].
    fn keeps_to(&self, mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> bool;
}

/// What [`relax_behind`] needs of a cutter: the planar and the surface
/// cutter both relax behind their scalpels through it.
pub(crate) trait Relaxing {
    /// The mesh, the incision records and what waits behind the scalpels.
    fn relax_parts(
        &mut self,
    ) -> (
        &mut SurfaceMesh,
        &mut [crate::cut::IncisionRecord],
        &mut Behind,
    );
    /// The active nodes of every scalpel.
    fn relax_active(&self) -> Vec<VertexId>;
    /// The cutter's parameters and its mean edge length h̄.
    fn relax_params(&self) -> (&crate::cut::CutParams, &crate::cut::remesh::Scale);
    /// The cutter's Delaunay flips around `v` after it moved.
    fn relax_legalize(&mut self, report: &mut StepReport, v: VertexId);
}

/// [`Relaxing`] for a cutter with the fields `mesh`, `incisions`, `behind`,
/// `params` and `h_mean` and the methods `active_nodes` and
/// `legalize_around` (the planar and the surface cutter).
macro_rules! impl_relaxing {
    ($cutter:ty) => {
        impl $crate::cut::relax::Relaxing for $cutter {
            fn relax_parts(
                &mut self,
            ) -> (
                &mut $crate::mesh::SurfaceMesh,
                &mut [$crate::cut::IncisionRecord],
                &mut $crate::cut::relax::Behind,
            ) {
                (&mut self.mesh, &mut self.incisions, &mut self.behind)
            }

            fn relax_active(&self) -> Vec<$crate::mesh::VertexId> {
                self.active_nodes()
            }

            fn relax_params(&self) -> (&$crate::cut::CutParams, &$crate::cut::remesh::Scale) {
                (&self.params, &self.scale)
            }

            fn relax_legalize(
                &mut self,
                report: &mut $crate::cut::report::StepReport,
                v: $crate::mesh::VertexId,
            ) {
                self.legalize_around(report, v);
            }
        }
    };
}
pub(crate) use impl_relaxing;

/// Relaxation behind the scalpel (our addition, issue 11), for both cutters:
/// what the step left waits until no active node is next to it
/// ([`Behind::take`]); then each incision split's copies may slide along the
/// incision ([`slide_split`]), and the free nodes around the nodes the
/// incisions left are moved to better their triangles ([`relax_node`]), each
/// move followed by the cutter's flips. `surface` keeps the moves on a curved
/// surface before cutting; `None` in the plane.
pub(crate) fn relax_behind(
    cutter: &mut impl Relaxing,
    report: &mut StepReport,
    before: &[VertexId],
    surface: Option<&dyn Surface>,
) {
    let (params, scale) = cutter.relax_params();
    let (h_mean, scale) = (scale.h_mean, scale.clone());
    let (params, rounds) = (*params, params.relaxation);
    if rounds == 0 {
        return;
    }
    let gap = params.split_dilation * h_mean * 2.0;
    let active = cutter.relax_active();
    let ready = {
        let (mesh, _, behind) = cutter.relax_parts();
        behind.take(mesh, report, before, &active)
    };
    let mut slid = 0;
    for copies in ready.splits {
        let (mesh, incisions, _) = cutter.relax_parts();
        let scale = scale.at(mesh, copies[0]);
        if slide_split(mesh, incisions, copies, &active, (scale, gap), surface) {
            slid += 1;
            for v in copies {
                cutter.relax_legalize(report, v);
            }
        }
    }
    if slid > 0 {
        report.push(CutEvent::Slid(slid));
    }
    let nodes = free_nodes_around(cutter.relax_parts().0, &ready.seeds, &active);
    let mut queue = Rounds::new(nodes, rounds);
    while let Some(v) = queue.next(cutter.relax_parts().0, &active) {
        if relax_node(cutter.relax_parts().0, v, surface) {
            queue.moved(cutter.relax_parts().0, v);
            cutter.relax_legalize(report, v);
        }
    }
    if queue.moved > 0 {
        report.push(CutEvent::Relaxed(queue.moved));
    }
}
