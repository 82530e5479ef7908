//! Remeshing around an active node on a surface (§5.3.1): the 2D actions of
//! §5.2.2 ([`crate::cut::remesh`]) with the criteria unfolded into the
//! tangent plane, and kept close to the surface before cutting.

use super::chart::vertex_normal;
use super::{FlipRule, PathPoint, SurfaceCutter, SurfacePhase};
use crate::cut::report::{CutEvent, StepReport};
use crate::cut::restrictions;
use crate::cut::{relax, remesh};
use crate::mesh::VertexId;
use crate::mesh::delaunay::legalize;
use glam::DVec3;
use restrictions::separates_active;

impl SurfaceCutter {
    /// Up to four incision splits behind active node `a` (Figure 5.5), each
    /// followed by flips.
    fn incision_splits(&mut self, report: &mut StepReport, a: VertexId) {
        for _ in 0..4 {
            if !self.incision_split(report, a) {
                break;
            }
            self.legalize_around(report, a);
        }
    }

    /// Whether the chord of the cut edges behind active node `a` (from the
    /// middle of their far ends to `a`) strays from the surface before
    /// cutting by more than `flip_deviation` at its middle.
    fn cut_edges_sag(&self, a: VertexId) -> bool {
        let Some(quad) = remesh::cut_quad(&self.mesh, a) else {
            return false;
        };
        let m = &self.mesh;
        let back = (m.position(quad.c1) + m.position(quad.c2)) * 0.5;
        let mid = back.lerp(m.position(a), 0.5);
        !self
            .reference
            .within(mid, self.params.flip_deviation * self.scale_at(a))
    }

    /// The remeshing after a sub-move of active node `a` by `dir`: flips,
    /// removal of close nodes, the entry fix-up when due, incision splits and
    /// exit prediction.
    pub(super) fn remesh(&mut self, report: &mut StepReport, a: VertexId, dir: DVec3) {
        self.legalize_around(report, a);
        self.remove_close_nodes(report, a);
        let Some(a) = self.cur_active() else { return };
        // Our addition (with bend_tolerance): where the chord of the cut
        // edges strays from the surface (a grazing blade drags the active
        // node far in one sub-move), the incision splits come before the
        // annihilation test, so that an incision ending there does not keep
        // those edges as they are (0.16 h̄ off the bell on a blade leaning
        // 75°).
        // (Only with another incision to meet: alone, it takes the same
        // splits below, and the step asks the surface nothing more.)
        if self.params.bend_tolerance.is_some()
            && matches!(self.inc().phase, SurfacePhase::Incising { .. })
            && self
                .active
                .iter()
                .filter(|i| matches!(i.phase, SurfacePhase::Incising { .. }))
                .count()
                > 1
            && self.cut_edges_sag(a)
        {
            self.incision_splits(report, a);
        }
        if self.annihilate(report, a, dir) {
            return;
        }
        match self.inc().phase.clone() {
            SurfacePhase::Dent { entry, .. } => {
                let eps = self.params.eps_entry * self.scale_at(a);
                if (self.mesh.position(a) - entry.at).length() >= eps {
                    self.entry_fix_up(report, a, entry);
                }
            }
            SurfacePhase::Puncture {
                entry, entry_node, ..
            } => match entry_node {
                None => {
                    let eps = self.params.eps_entry * self.scale_at(a);
                    let d = (self.mesh.position(a) - entry.at).length();
                    if d >= eps && (d >= 2.0 * eps || self.entry_edge_keeps_floor(a, entry.at)) {
                        self.puncture_fix_up(report, a, entry);
                    }
                }
                Some(e) => self.puncture_split(report, a, e),
            },
            _ => {}
        }
        if matches!(self.inc().phase, SurfacePhase::Incising { .. }) {
            self.incision_splits(report, a);
            self.predict_exit(report, a, dir);
        } else if matches!(self.inc().phase, SurfacePhase::Dent { .. }) {
            self.predict_exit(report, a, dir);
        }
    }

    /// With [`CutParams::guards`](crate::cut::CutParams::guards) (issue 28):
    /// whether the constrained entry edge of a puncture, from `entry` to the
    /// active node `a`, would have on each side a neighbour of `a` that sees
    /// it at [`remesh::MOVE_FLOOR_DEG`] or more (the corner its Delaunay
    /// triangle there would have). Until it does, the fix-up waits, at most
    /// until the node is 2 `eps_entry` from the entry (on `body:24` an entry
    /// edge of 0.15 h fixed up at once had a 4.3° triangle on it).
    fn entry_edge_keeps_floor(&self, a: VertexId, entry: DVec3) -> bool {
        if !self.params.guards {
            return true;
        }
        let pa = self.mesh.position(a);
        let normal = vertex_normal(&self.mesh, a);
        let mut best = [0.0f64; 2];
        for n in self.mesh.neighbours(a) {
            let pn = self.mesh.position(n);
            let side = usize::from((pa - entry).cross(pn - entry).dot(normal) < 0.0);
            best[side] = best[side].max(crate::geom::angle_at(pn, entry, pa).to_degrees());
        }
        best.iter().all(|&b| b >= remesh::MOVE_FLOOR_DEG)
    }

    /// Relaxation behind the scalpel ([`relax`](crate::cut::relax), our
    /// addition): once no active node is next to the nodes the incisions
    /// left, the free nodes around them are moved to better their triangles,
    /// each put back on the surface before cutting and followed by flips.
    pub(super) fn relax_behind(&mut self, report: &mut StepReport, before: &[VertexId]) {
        let surface = self.on_reference();
        relax::relax_behind(self, report, before, Some(&surface));
    }

    /// The surface before cutting, as a moved node keeps to it.
    pub(super) fn on_reference(&self) -> OnReference {
        OnReference {
            reference: std::sync::Arc::clone(&self.reference),
            deviation: self.params.flip_deviation,
            scale: self.scale.clone(),
        }
    }

    /// Delaunay flips around `a` (on the unfolded pairs of triangles), none
    /// that moves the surface more than `flip_deviation` or joins two active
    /// nodes.
    pub(super) fn legalize_around(&mut self, report: &mut StepReport, a: VertexId) {
        let seeds = remesh::star_edges(&self.mesh, a);
        let limit = self.params.flip_deviation * self.scale_at(a);
        let active = self.active_nodes();
        let rule = FlipRule::new(
            &self.scalpels[self.sc].forbidden,
            &self.reference,
            limit,
            &active,
        );
        let r = legalize(&mut self.mesh, seeds, |m, e| !rule.allows(m, e));
        let flips = r.flips + self.improve_shape_around(a, &active);
        if flips > 0 {
            report.push(CutEvent::Flips(flips));
        }
    }

    /// On a curved surface the edges at the active node are chords of the
    /// surface; a spoke or link edge whose midpoint is more than
    /// `flip_deviation` off the surface before cutting is flipped when the
    /// other diagonal lies closer to it (our addition to §5.3.1, which keeps
    /// the dragged triangles on the surface). Returns the flips made.
    fn improve_shape_around(&mut self, a: VertexId, active: &[VertexId]) -> usize {
        let limit = self.params.flip_deviation * self.scale_at(a);
        let mut flips = 0;
        for _ in 0..2 {
            let candidates = remesh::star_edges(&self.mesh, a);
            let mut any = false;
            for e in candidates {
                if !self.mesh.is_edge_alive(e)
                    || self.mesh.is_boundary_edge(e)
                    || self.scalpels[self.sc].forbidden.contains(&e)
                    || separates_active(&self.mesh, e, active)
                {
                    continue;
                }
                let [p, q] = self.mesh.edge_vertices(e);
                let mid = (self.mesh.position(p) + self.mesh.position(q)) * 0.5;
                if self.reference.within(mid, limit) || self.mesh.can_flip(e).is_err() {
                    continue;
                }
                let now = self.reference.distance(mid);
                let h = e.halfedge();
                let c = self.mesh.position(self.mesh.origin(self.mesh.prev(h)));
                let d = self
                    .mesh
                    .position(self.mesh.origin(self.mesh.prev(h.twin())));
                // With the guards, not into a sliver: flipped toward the
                // surface, a triangle with two cut edges went to 2.6°/173°
                // on `bell:22` under a shaky blade.
                if self.reference.distance((c + d) * 0.5) < 0.5 * now
                    && (!self.params.guards || remesh::flip_keeps_floor(&self.mesh, e))
                {
                    self.mesh.flip(e);
                    flips += 1;
                    any = true;
                }
            }
            if !any {
                break;
            }
        }
        flips
    }

    /// §5.2.2: internal nodes within `eps_edge` of the active node are
    /// removed by ear flipping. On a curved surface a node that sticks out of
    /// the plane of its neighbours (a peak of a coarse mesh) would take the
    /// surface's shape with it; the active node is snapped onto such a node
    /// instead (the incision passes through it), which keeps the shape. A
    /// node that separates the active node from another is left (§5.3.2).
    fn remove_close_nodes(&mut self, report: &mut StepReport, a: VertexId) {
        let keep = match self.inc().phase {
            SurfacePhase::Puncture { entry_node, .. } => entry_node,
            _ => None,
        };
        let mut a = a;
        let mut tried: Vec<VertexId> = Vec::new();
        for _ in 0..8 {
            let active = self.active_nodes();
            let candidate = self.mesh.neighbours(a).find(|&n| {
                !tried.contains(&n)
                    && Some(n) != keep
                    && !self.mesh.is_boundary_vertex(n)
                    && remesh::too_close(&self.mesh, &self.params, &self.scale, a, n)
                    && !restrictions::separates_from_other(&self.mesh, n, a, &active)
            });
            let Some(n) = candidate else { break };
            tried.push(n);
            let at = self.mesh.position(n);
            // With the guards, a node on a texture seam (which no removal
            // may take) is snapped to as one that removal would move the
            // surface off is (issue 28).
            let seam = self.params.guards && self.mesh.is_seam_vertex(n);
            if seam || !self.removal_keeps_shape(n) {
                if self.beyond_snap(a, n) {
                    continue;
                }
                if let Some(h) = self.mesh.find_halfedge(a, n)
                    && self.mesh.can_collapse(h).is_ok()
                {
                    self.mesh.collapse(h);
                    self.set_active(n);
                    if matches!(self.inc().phase, SurfacePhase::Incising { .. }) {
                        self.inc_mut().pinned = Some(n);
                    }
                    report.push(CutEvent::SnappedTo { node: n, at });
                    self.inc_mut().snapped = Some(n);
                    a = n;
                    self.undo_split_next_to(a);
                    self.legalize_around(report, a);
                }
                continue;
            }
            let limit = self.params.flip_deviation * self.scale_at(a);
            let rule = FlipRule::new(
                &self.scalpels[self.sc].forbidden,
                &self.reference,
                limit,
                &active,
            );
            if self
                .mesh
                .remove_vertex(n, |m, e| !rule.allows(m, e))
                .is_ok()
            {
                report.push(CutEvent::NodeRemoved { at });
                self.legalize_around(report, a);
            }
        }
    }

    /// Our addition (issue 11, with `bend_tolerance`; off in the paper's
    /// method): the active node `a` snaps only to a node within
    /// `bend_tolerance` of it, not within the whole of `eps_edge`. The
    /// incision goes through the node it snaps to, so that node's distance
    /// from the active node (on the path) is about how far the incision
    /// strays from the path there: on the tilted blade over the bell, nodes
    /// of the crest snapped to at up to h̄/3 took it 0.31 h̄ from the path. A
    /// node farther away is passed, or snapped to when the active node comes
    /// nearer.
    fn beyond_snap(&self, a: VertexId, n: VertexId) -> bool {
        self.params.bend_tolerance.is_some_and(|t| {
            (self.mesh.position(a) - self.mesh.position(n)).length() > t * self.scale_at(a)
        })
    }

    /// Our addition (issue 11, with `bend_tolerance`; off in the paper's
    /// method): when the active node `a` has just snapped to a node within
    /// h̄/2 of the incision's last split, that split is taken back (its two
    /// nodes are contracted into `a`), so the incision goes straight from
    /// the node before to the snapped node instead of through two nodes a
    /// few hundredths of h̄ apart, with slivers between them. So is a split
    /// farther from `a` that the incision does not need
    /// ([`SurfaceCutter::split_not_needed`]): where the blade runs beside a
    /// row of nodes it snaps to, the incision goes from node to node.
    fn undo_split_next_to(&mut self, a: VertexId) {
        if self.params.bend_tolerance.is_none()
            || !matches!(self.inc().phase, SurfacePhase::Incising { .. })
        {
            return;
        }
        let Some(quad) = remesh::cut_quad(&self.mesh, a) else {
            return;
        };
        let gap = 0.5 * self.scale_at(a);
        let pa = self.mesh.position(a);
        let (p1, p2) = (self.mesh.position(quad.c1), self.mesh.position(quad.c2));
        let split_at = 0.5 * (p1 + p2);
        let id = self.active[self.cur].id;
        let rec = &self.incisions[id.index()];
        // The far ends of the cut edges are the last split's nodes (not the
        // entry's): the record's last point, with one before it.
        let is_last_split = rec.realized.len() >= 2
            && rec
                .realized
                .last()
                .is_some_and(|&x| (x - split_at).length() <= 1e-9 + 1e-3 * self.scale.h_mean);
        if !is_last_split {
            return;
        }
        let next_to = (p1 - pa).length() < gap && (p2 - pa).length() < gap;
        if !next_to && !self.split_not_needed(a, rec.realized[rec.realized.len() - 2], split_at) {
            return;
        }
        if self.mesh.can_collapse(quad.bi).is_err() {
            return;
        }
        self.mesh.collapse(quad.bi);
        let bo = self.mesh.vertex_halfedge(a);
        if self.mesh.face(bo).is_none()
            && self.mesh.target(bo) == quad.c2
            && self.mesh.can_collapse(bo.twin()).is_ok()
        {
            self.mesh.collapse(bo.twin());
        }
        self.incisions[id.index()].realized.pop();
    }

    /// Whether the incision could go straight from its node `before` the
    /// last split (at `split_at`) to the snapped node `a`: the split and the
    /// stored path since it lie within `bend_tolerance` of that chord, which
    /// lies on the surface ([`SurfaceCutter::chord_serves`]) and is no longer
    /// than two edges (a longer cut edge fails the Delaunay test and is split
    /// again at once, about where it was: on Figure 5.13 that left a 174°
    /// triangle).
    fn split_not_needed(&self, a: VertexId, before: DVec3, split_at: DVec3) -> bool {
        let pa = self.mesh.position(a);
        let off = |p: DVec3| crate::geom::point_segment_distance(p, before, pa).0;
        let path_off = self.path().map_or(0.0, |path| {
            path.iter().map(|q| off(q.at)).fold(0.0, f64::max)
        });
        (pa - before).length() <= 2.0 * self.scale_at(a)
            && self.chord_serves(off(split_at).max(path_off), before, pa)
    }

    fn set_active(&mut self, n: VertexId) {
        match &mut self.inc_mut().phase {
            SurfacePhase::Outside => {}
            SurfacePhase::Dent { active, .. }
            | SurfacePhase::Puncture { active, .. }
            | SurfacePhase::Incising { active, .. } => *active = n,
        }
        let uv = self.mesh.vertex_uv(n);
        let at = self.mesh.position(n);
        if let Some(path) = self.path_mut() {
            path.push(PathPoint { at, uv });
        }
    }

    /// Whether node `n` lies within `2 flip_deviation · h̄` of the plane of
    /// its neighbours (so removing it barely changes the surface).
    fn removal_keeps_shape(&self, n: VertexId) -> bool {
        let normal = vertex_normal(&self.mesh, n).normalize_or_zero();
        let (mut sum, mut k) = (DVec3::ZERO, 0.0);
        for w in self.mesh.neighbours(n) {
            sum += self.mesh.position(w);
            k += 1.0;
        }
        if k == 0.0 {
            return false;
        }
        let centre = sum / k;
        (self.mesh.position(n) - centre).dot(normal).abs()
            <= 2.0 * self.params.flip_deviation * self.scale_at(n)
    }
}

relax::impl_relaxing!(SurfaceCutter);

/// The reference surface as relaxation sees it: a moved node goes back onto
/// it, and its triangles stay within `flip_deviation` of it (the limit flips
/// keep), or no farther than they were.
pub(super) struct OnReference {
    reference: std::sync::Arc<crate::mesh::reference::ReferenceSurface>,
    /// How far a moved node's triangles may stray, over the length scale
    /// where it goes (`CutParams::flip_deviation`).
    deviation: f64,
    scale: crate::cut::remesh::Scale,
}

impl OnReference {
    /// The points at which the triangles at `v`, with `v` at `p`, are
    /// measured against the surface: the midpoints of the edges at `v` and
    /// the triangles' centroids.
    fn probes(
        mesh: &crate::mesh::SurfaceMesh,
        v: VertexId,
        p: DVec3,
    ) -> impl Iterator<Item = DVec3> + '_ {
        mesh.outgoing(v).flat_map(move |h| {
            let b = mesh.position(mesh.target(h));
            let centroid = mesh
                .face(h)
                .map(|_| (p + b + mesh.position(mesh.target(mesh.next(h)))) / 3.0);
            std::iter::once(0.5 * (p + b)).chain(centroid)
        })
    }
}

impl relax::Surface for OnReference {
    fn onto(&self, p: DVec3) -> DVec3 {
        self.reference.closest_point(p)
    }

    /// The largest distance of [`OnReference::probes`] from the surface.
    fn stray(&self, mesh: &crate::mesh::SurfaceMesh, v: VertexId, p: DVec3) -> f64 {
        Self::probes(mesh, v, p)
            .map(|q| self.reference.distance(q))
            .fold(0.0, f64::max)
    }

    /// Whether every probe lies within the limit (found sooner than the
    /// stray: the surface's recent triangles usually answer).
    fn keeps_to(&self, mesh: &crate::mesh::SurfaceMesh, v: VertexId, p: DVec3) -> bool {
        let limit = self.deviation * self.scale.at_point(p);
        Self::probes(mesh, v, p).all(|q| self.reference.within(q, limit))
    }
}
