//! The subdivision baseline (Figure 5.16, top): every triangle the scalpel
//! path slices is replaced by three, and the cut is opened behind the scalpel.
//!
//! Driven like the Delaunay cutter. As the scalpel leaves a triangle through
//! an edge, that edge is split where the path crosses it (both its triangles
//! split in two; the triangle the path leaves next is split again where the
//! path leaves it, so each sliced triangle ends as three), and the edge from
//! the previous crossing to the new one is dissected. The cut thus follows
//! the path exactly at the crossings, at the cost of many small and flat
//! triangles: the point of the comparison.
//!
//! On a curved surface the scalpel is a line segment ([`Blade`],
//! [`SubdivisionCutter::move_blade`]), and the crossings are where the
//! blade's sweep between two samples crosses the triangles' edges (Equation
//! 5.1, [`sweep_edge`]), taken in the order of the sweep. The baseline
//! enters through the boundary only (a closed surface is not cut by it), and
//! its cut ends at the last crossing when the blade is pulled out.
//!
//! Several scalpels may cut at once, each with its own cut (`move_blade_of`,
//! [`Cutter::move_scalpel_of`]); a cut that reaches another's ends there, as
//! it would at the boundary.

use super::report::{CutEvent, Refusal, StepReport};
use super::{Blade, Cutter, EntryIndex, IncisionRecord, ScalpelId, line_crossing};
use crate::geom::sweep::sweep_edge;
use crate::geom::{orient2d, segment_triangle_intersection};
use crate::mesh::metrics;
use crate::mesh::{FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

/// What the baseline keeps of one scalpel: several may cut at once, each
/// with its own cut.
#[derive(Clone, Debug)]
struct SubScalpel {
    id: ScalpelId,
    scalpel: Option<DVec2>,
    blade: Option<Blade>,
    /// The last crossing node of its cut in progress (on the boundary).
    last: Option<VertexId>,
    /// The record of its cut in progress.
    record: Option<usize>,
}

/// The subdivision cutter, for planar meshes and point scalpels or any
/// surface and line scalpels.
#[derive(Clone, Debug)]
pub struct SubdivisionCutter {
    mesh: SurfaceMesh,
    scalpels: Vec<SubScalpel>,
    /// The scalpel being moved, while a call runs.
    cur: usize,
    incisions: Vec<IncisionRecord>,
    index: EntryIndex,
}

impl SubdivisionCutter {
    /// A subdivision cutter owning `mesh` (planar: z = 0, for point
    /// scalpels).
    pub fn new(mut mesh: SurfaceMesh) -> Self {
        mesh.reserve(2048, 6144, 4096);
        let margin = 0.1 * metrics::mean_edge_length(&mesh);
        let index = EntryIndex::new(&mut mesh, margin);
        let mut c = Self {
            mesh,
            scalpels: Vec::new(),
            cur: 0,
            incisions: Vec::new(),
            index,
        };
        c.cur = c.slot(ScalpelId::DEFAULT);
        c
    }

    /// The last node of the default scalpel's cut in progress, if any.
    pub fn cut_tip(&self) -> Option<VertexId> {
        self.cut_tip_of(ScalpelId::DEFAULT)
    }

    /// The last node of `scalpel`'s cut in progress, if any.
    pub fn cut_tip_of(&self, scalpel: ScalpelId) -> Option<VertexId> {
        self.scalpels
            .iter()
            .find(|s| s.id == scalpel)
            .and_then(|s| s.last)
    }

    fn slot(&mut self, id: ScalpelId) -> usize {
        super::incision::slot(
            &mut self.scalpels,
            |s| s.id == id,
            || SubScalpel {
                id,
                scalpel: None,
                blade: None,
                last: None,
                record: None,
            },
        )
    }

    /// The record of the cut in progress of the scalpel being moved.
    fn record(&mut self) -> Option<&mut IncisionRecord> {
        let k = self.scalpels[self.cur].record?;
        self.incisions.get_mut(k)
    }

    /// Starts the record of a cut of the scalpel being moved.
    fn start_record(&mut self, entry: DVec3, at: DVec3) {
        let owner = self.scalpels[self.cur].id;
        self.incisions
            .push(IncisionRecord::starting(owner, entry, at));
        self.scalpels[self.cur].record = Some(self.incisions.len() - 1);
    }

    /// Reserves room in the mesh for about `triangles` more triangles, so that
    /// the next steps never reallocate the mesh or its index (see
    /// [`SurfaceMesh::reserve`]). Done for 4096 when the cutter is made.
    pub fn reserve(&mut self, triangles: usize) {
        self.mesh
            .reserve(triangles / 2, 3 * triangles / 2, triangles);
        self.index.reserve(triangles);
    }

    /// Takes the mesh out of the cutter.
    pub fn into_mesh(self) -> SurfaceMesh {
        self.mesh
    }

    fn pos2(&self, v: VertexId) -> DVec2 {
        self.mesh.position(v).truncate()
    }

    /// A node at `x` on the edge of `h`: an end if `x` is one (or a split there
    /// would make a degenerate triangle), otherwise a new node.
    fn node_on_edge(&mut self, h: HalfEdgeId, x: DVec2) -> VertexId {
        let (u, w) = (self.mesh.origin(h), self.mesh.target(h));
        if x == self.pos2(u) {
            return u;
        }
        if x == self.pos2(w) {
            return w;
        }
        if self.mesh.can_split_edge(h.edge(), x.extend(0.0)).is_ok() {
            return self.mesh.split_edge(h.edge(), x.extend(0.0));
        }
        if (self.pos2(u) - x).length() <= (self.pos2(w) - x).length() {
            u
        } else {
            w
        }
    }

    /// The triangle at node `x` that the direction toward `p` points into:
    /// the outgoing half-edge `x→u` of triangle `(x, u, w)`.
    fn wedge_toward(&self, x: VertexId, p: DVec2) -> Option<HalfEdgeId> {
        let px = self.pos2(x);
        self.mesh.outgoing(x).find(|&h| {
            if self.mesh.face(h).is_none() {
                return false;
            }
            let u = self.pos2(self.mesh.target(h));
            let w = self.pos2(self.mesh.target(self.mesh.next(h)));
            orient2d(px, u, p) >= 0.0 && orient2d(px, p, w) >= 0.0
        })
    }

    fn try_enter(
        &mut self,
        report: &mut StepReport,
        q: DVec2,
        p: DVec2,
        skip: &[VertexId],
    ) -> bool {
        let skip_edges: Vec<_> = skip
            .iter()
            .filter(|&&v| self.mesh.is_vertex_alive(v))
            .flat_map(|&v| self.mesh.outgoing(v).map(|h| h.edge()).collect::<Vec<_>>())
            .collect();
        self.index.sync(&mut self.mesh);
        let Some((h, x, _)) = self
            .index
            .find_entry(&self.mesh, q, p, |h| skip_edges.contains(&h.edge()))
        else {
            return false;
        };
        let node = self.node_on_edge(h, x);
        let at = self.pos2(node);
        report.push(CutEvent::Entered {
            node,
            at: x.extend(0.0),
            snapped: at != x,
        });
        self.scalpels[self.cur].last = Some(node);
        self.start_record(at.extend(0.0), x.extend(0.0));
        true
    }

    /// Walks the cut from the last crossing node toward `p`.
    fn walk(&mut self, report: &mut StepReport, p: DVec2) {
        for _ in 0..4 * self.mesh.face_count() + 16 {
            let Some(x) = self.scalpels[self.cur].last else {
                return;
            };
            let px = self.pos2(x);
            if px == p {
                return;
            }
            let Some(h) = self.wedge_toward(x, p) else {
                // The path leaves the mesh here (back into the cut or out).
                self.finish(report, px);
                return;
            };
            let l = self.mesh.next(h); // u→w, the edge across the triangle from x
            let (u, w) = (
                self.pos2(self.mesh.origin(l)),
                self.pos2(self.mesh.target(l)),
            );
            if orient2d(u, w, p) > 0.0 {
                return; // the scalpel is inside this triangle: wait for it to leave
            }
            let Some((_, y)) = line_crossing(px, p, u, w) else {
                report.push(CutEvent::Refused(Refusal::StepLimited));
                return;
            };
            let n = self.node_on_edge(l, y);
            // The cut reaches the boundary (the mesh's or an earlier cut's).
            let reached_boundary = self.mesh.is_boundary_vertex(n);
            if n == x {
                report.push(CutEvent::Refused(Refusal::StepLimited));
                return;
            }
            let Some(xn) = self.mesh.find_halfedge(x, n) else {
                report.push(CutEvent::Refused(Refusal::StepLimited));
                return;
            };
            report.push(CutEvent::TriangleSliced);
            let crossing = self.pos2(n);
            let rec = self
                .record()
                .expect("bevy_incision bug: no incision record while a cut is in progress");
            rec.realized.push(crossing.extend(0.0));
            rec.scalpel.push(y.extend(0.0));
            if self.mesh.can_dissect(xn.edge()).is_ok() {
                let d = self.mesh.dissect(xn.edge());
                report.push(CutEvent::Dissected {
                    edges: d.edges.iter().flatten().copied().collect(),
                });
            }
            if reached_boundary {
                self.finish(report, crossing);
                // The scalpel may go on into the mesh on the far side of an
                // earlier cut: enter again from the crossing point.
                if self.try_enter(report, crossing, p, &[n]) {
                    continue;
                }
                return;
            }
            self.scalpels[self.cur].last = Some(n);
        }
    }

    fn finish(&mut self, report: &mut StepReport, at: DVec2) {
        if self.scalpels[self.cur].last.take().is_some() {
            if let Some(rec) = self.record() {
                if rec.realized.last() != Some(&at.extend(0.0)) {
                    rec.realized.push(at.extend(0.0));
                }
                rec.finished = true;
            }
            report.push(CutEvent::Finished);
        }
    }
}

impl SubdivisionCutter {
    /// Moves the default line scalpel to `blade` (on any surface): the cut
    /// follows the crossings of the blade's sweep with the triangles' edges.
    pub fn move_blade(&mut self, blade: Blade) -> StepReport {
        self.move_blade_of(ScalpelId::DEFAULT, blade)
    }

    /// Moves line scalpel `scalpel` to `blade`; other scalpels' cuts stay as
    /// they are.
    pub fn move_blade_of(&mut self, scalpel: ScalpelId, blade: Blade) -> StepReport {
        self.cur = self.slot(scalpel);
        let mut report = StepReport::default();
        if !blade.is_finite() {
            report.push(CutEvent::Refused(Refusal::NotFinite));
            return report;
        }
        let Some(prev) = self.scalpels[self.cur].blade.replace(blade) else {
            return report;
        };
        let mut t = 0.0;
        if self.scalpels[self.cur].last.is_none() {
            match self.blade_entry(&mut report, prev, blade, &[]) {
                Some(time) => t = time,
                None => return report,
            }
        }
        self.blade_walk(&mut report, prev, blade, t);
        report.active = self.scalpels[self.cur].last;
        self.index.sync_if_long(&mut self.mesh);
        report
    }

    /// Lifts the default line scalpel: the cut in progress ends.
    pub fn lift_blade(&mut self) -> StepReport {
        self.lift_blade_of(ScalpelId::DEFAULT)
    }

    /// Lifts line scalpel `scalpel`: its cut in progress ends.
    pub fn lift_blade_of(&mut self, scalpel: ScalpelId) -> StepReport {
        self.cur = self.slot(scalpel);
        let mut report = StepReport::default();
        if let Some(x) = self.scalpels[self.cur].last {
            let at = self.mesh.position(x);
            self.finish3(&mut report, at);
        }
        self.scalpels[self.cur].blade = None;
        report
    }

    /// Whether a blade moving from `from` to `to` enters through the
    /// boundary (the cut is not changed).
    pub fn blade_enters(&mut self, from: Blade, to: Blade) -> bool {
        self.index.sync(&mut self.mesh);
        self.first_boundary_crossing(from, to, &[]).is_some()
    }

    /// The earliest crossing of the sweep from `from` to `to` with a
    /// boundary edge, inward: the boundary half-edge, the point and the time.
    fn first_boundary_crossing(
        &self,
        from: Blade,
        to: Blade,
        skip: &[VertexId],
    ) -> Option<(HalfEdgeId, DVec3, f64)> {
        let sweep = [from.head, from.tip, to.head, to.tip];
        let mut faces: Vec<FaceId> = Vec::new();
        self.index
            .bvh()
            .query_hull(&sweep, |f| faces.push(FaceId(f)));
        let m = &self.mesh;
        let mut best: Option<(HalfEdgeId, DVec3, f64)> = None;
        for f in faces {
            if !m.is_face_alive(f) {
                continue;
            }
            for g in m.face_halfedges(f) {
                let h = g.twin();
                if m.face(h).is_some() || skip.contains(&m.origin(g)) || skip.contains(&m.target(g))
                {
                    continue;
                }
                let (a, b) = (m.position(m.origin(g)), m.position(m.target(g)));
                let inward = m.face_normal(f).cross(b - a);
                for hit in sweep_edge(from.head, from.tip, to.head, to.tip, a, b).hits() {
                    let v = (to.head - from.head) * hit.lambda
                        + (to.tip - from.tip) * (1.0 - hit.lambda);
                    if v.dot(inward) > 0.0 && best.is_none_or(|(.., bt)| hit.time() < bt) {
                        best = Some((h, a * hit.mu + b * (1.0 - hit.mu), hit.time()));
                    }
                }
            }
        }
        best
    }

    fn blade_entry(
        &mut self,
        report: &mut StepReport,
        from: Blade,
        to: Blade,
        skip: &[VertexId],
    ) -> Option<f64> {
        self.index.sync(&mut self.mesh);
        let (h, x, time) = self.first_boundary_crossing(from, to, skip)?;
        let node = self.node_on_edge3(h, x);
        let at = self.mesh.position(node);
        report.push(CutEvent::Entered {
            node,
            at: x,
            snapped: at != x,
        });
        self.scalpels[self.cur].last = Some(node);
        self.start_record(at, x);
        Some(time)
    }

    /// [`SubdivisionCutter::node_on_edge`] in 3D.
    fn node_on_edge3(&mut self, h: HalfEdgeId, x: DVec3) -> VertexId {
        let (u, w) = (self.mesh.origin(h), self.mesh.target(h));
        let (pu, pw) = (self.mesh.position(u), self.mesh.position(w));
        if x == pu {
            return u;
        }
        if x == pw {
            return w;
        }
        if self.mesh.can_split_edge(h.edge(), x).is_ok() {
            return self.mesh.split_edge(h.edge(), x);
        }
        if (pu - x).length() <= (pw - x).length() {
            u
        } else {
            w
        }
    }

    /// Walks the cut from the last crossing node along the sweep from `from`
    /// to `to`, from time `t` on.
    fn blade_walk(&mut self, report: &mut StepReport, from: Blade, to: Blade, mut t: f64) {
        for _ in 0..4 * self.mesh.face_count() + 16 {
            let Some(x) = self.scalpels[self.cur].last else {
                return;
            };
            // The edge across a triangle at x that the sweep crosses next.
            let mut next: Option<(f64, HalfEdgeId, DVec3)> = None;
            for h in self.mesh.outgoing(x) {
                if self.mesh.face(h).is_none() {
                    continue;
                }
                let l = self.mesh.next(h);
                let a = self.mesh.position(self.mesh.origin(l));
                let b = self.mesh.position(self.mesh.target(l));
                for hit in sweep_edge(from.head, from.tip, to.head, to.tip, a, b).hits() {
                    if hit.time() > t + 1e-12 && next.is_none_or(|(nt, ..)| hit.time() < nt) {
                        next = Some((hit.time(), l, a * hit.mu + b * (1.0 - hit.mu)));
                    }
                }
            }
            let Some((time, l, y)) = next else {
                // No further crossing in this move: the blade is still in a
                // triangle at x (wait for it to leave), or it was pulled out.
                if !self.blade_meets_star(x, to) {
                    report.push(CutEvent::Withdrawn);
                    let at = self.mesh.position(x);
                    self.finish3(report, at);
                }
                return;
            };
            t = time;
            let n = self.node_on_edge3(l, y);
            let reached_boundary = self.mesh.is_boundary_vertex(n);
            if n == x {
                continue;
            }
            let Some(xn) = self.mesh.find_halfedge(x, n) else {
                report.push(CutEvent::Refused(Refusal::StepLimited));
                return;
            };
            report.push(CutEvent::TriangleSliced);
            let crossing = self.mesh.position(n);
            let rec = self
                .record()
                .expect("bevy_incision bug: no incision record while a cut is in progress");
            rec.realized.push(crossing);
            rec.scalpel.push(y);
            if self.mesh.can_dissect(xn.edge()).is_ok() {
                let d = self.mesh.dissect(xn.edge());
                report.push(CutEvent::Dissected {
                    edges: d.edges.iter().flatten().copied().collect(),
                });
            }
            if reached_boundary {
                self.finish3(report, crossing);
                // On into the mesh beyond an earlier cut.
                let rest = from.lerp(to, t);
                if let Some(t2) = self.blade_entry(report, rest, to, &[n]) {
                    t += (1.0 - t) * t2;
                    continue;
                }
                return;
            }
            self.scalpels[self.cur].last = Some(n);
        }
    }

    fn blade_meets_star(&self, x: VertexId, blade: Blade) -> bool {
        let mut faces: Vec<FaceId> = self.mesh.vertex_faces(x).collect();
        for n in self.mesh.neighbours(x) {
            faces.extend(self.mesh.vertex_faces(n));
        }
        faces.into_iter().any(|f| {
            let [a, b, c] = self.mesh.face_positions(f);
            segment_triangle_intersection(blade.head, blade.tip, a, b, c).is_some()
        })
    }

    fn finish3(&mut self, report: &mut StepReport, at: DVec3) {
        if self.scalpels[self.cur].last.take().is_some() {
            if let Some(rec) = self.record() {
                if rec.realized.last() != Some(&at) {
                    rec.realized.push(at);
                }
                rec.finished = true;
            }
            report.push(CutEvent::Finished);
        }
    }
}

impl Cutter for SubdivisionCutter {
    fn move_scalpel(&mut self, p: DVec2) -> StepReport {
        self.move_scalpel_of(ScalpelId::DEFAULT, p)
    }

    fn several_scalpels(&self) -> bool {
        true
    }

    fn move_scalpel_of(&mut self, scalpel: ScalpelId, p: DVec2) -> StepReport {
        self.cur = self.slot(scalpel);
        let mut report = StepReport::default();
        if !p.is_finite() {
            report.push(CutEvent::Refused(Refusal::NotFinite));
            return report;
        }
        let Some(q) = self.scalpels[self.cur].scalpel.replace(p) else {
            return report;
        };
        if self.scalpels[self.cur].last.is_none() && !self.try_enter(&mut report, q, p, &[]) {
            return report;
        }
        self.walk(&mut report, p);
        if self.scalpels[self.cur].last.is_some()
            && let Some(rec) = self.record()
        {
            rec.scalpel.push(p.extend(0.0));
        }
        report.active = self.scalpels[self.cur].last;
        self.index.sync_if_long(&mut self.mesh);
        report
    }

    fn lift(&mut self) -> StepReport {
        self.lift_scalpel(ScalpelId::DEFAULT)
    }

    fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        self.cur = self.slot(scalpel);
        let mut report = StepReport::default();
        if let Some(x) = self.scalpels[self.cur].last {
            let at = self.pos2(x);
            self.finish(&mut report, at);
        }
        self.scalpels[self.cur].scalpel = None;
        report
    }

    fn mesh(&self) -> &SurfaceMesh {
        &self.mesh
    }

    fn take_mirror_changes(&mut self) -> Vec<crate::mesh::FaceId> {
        super::mirror_changes(&mut self.mesh)
    }

    fn incisions(&self) -> &[IncisionRecord] {
        &self.incisions
    }

    fn enters(&mut self, from: DVec2, to: DVec2) -> bool {
        self.index.enters(&mut self.mesh, from, to)
    }
}
