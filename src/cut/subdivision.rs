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
//! 5.1, [`sweep_edge`]), taken in the order of the sweep. A cut starts where
//! the sweep crosses the boundary inward, or where the blade's tip goes
//! through a triangle (a puncture: a node is put at the point, and the first
//! cut edge is opened once a second makes it a path from the puncture); it
//! ends at the last crossing when the blade is pulled out.
//!
//! A blade may meet the surface in several places at once (over a crest,
//! across both legs of a fold), and each of those crossings is cut, as the
//! Delaunay cutter cuts an incision at each (§5.3.2): the baseline cuts what
//! the scalpel cuts. Several scalpels may cut at once, each with its own cuts
//! (`move_blade_of`, [`Cutter::move_scalpel_of`]); a cut that reaches
//! another's ends there, as it would at the boundary.

use super::report::{CutEvent, Refusal, StepReport};
use super::surface::{Contact, strikes_exposed_edge, tip_goes_through};
use super::{Blade, Cutter, EntryIndex, IncisionRecord, ScalpelId, line_crossing};
use crate::geom::sweep::sweep_edge;
use crate::geom::{orient2d, segment_triangle_intersection};
use crate::mesh::metrics;
use crate::mesh::{DissectRefusal, EdgeId, FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

/// What the baseline keeps of one scalpel: several may cut at once, each
/// with its own cut.
#[derive(Clone, Debug)]
struct SubScalpel {
    id: ScalpelId,
    scalpel: Option<DVec2>,
    blade: Option<Blade>,
    /// The last crossing node of the cut being walked (for a point scalpel,
    /// its one cut in progress).
    last: Option<VertexId>,
    /// The record of the cut being walked.
    record: Option<usize>,
    /// The cut edges of the cut being walked not yet opened: a cut from a
    /// puncture is opened once it is a path of two edges.
    pending: Vec<EdgeId>,
    /// Until its first crossing, the corner of the triangles the cut being
    /// walked goes into (one of the two cuts from a struck edge).
    side: Option<VertexId>,
    /// A line scalpel's other cuts in progress, one for each place the blade
    /// meets the surface; the cut being walked is parked here between moves.
    cuts: Vec<SubCut>,
}

/// One cut in progress of a line scalpel, parked while another is walked.
#[derive(Clone, Debug)]
struct SubCut {
    last: VertexId,
    record: usize,
    pending: Vec<EdgeId>,
    side: Option<VertexId>,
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
    /// The nodes cuts started at, went through or ended at in the move being
    /// made: a contact at one of them is that cut's, not a new one.
    met: Vec<VertexId>,
    /// The mesh's mean edge length before cutting.
    h_mean: f64,
}

impl SubdivisionCutter {
    /// A subdivision cutter owning `mesh` (planar: z = 0, for point
    /// scalpels).
    pub fn new(mut mesh: SurfaceMesh) -> Self {
        mesh.reserve(2048, 6144, 4096);
        let h_mean = metrics::mean_edge_length(&mesh);
        let margin = 0.1 * h_mean;
        let index = EntryIndex::new(&mut mesh, margin);
        let mut c = Self {
            mesh,
            scalpels: Vec::new(),
            cur: 0,
            incisions: Vec::new(),
            index,
            met: Vec::new(),
            h_mean,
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
            .and_then(|s| s.last.or(s.cuts.first().map(|c| c.last)))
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
                pending: Vec::new(),
                side: None,
                cuts: Vec::new(),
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

/// At most this many cuts start in one move of one blade (a bound on the
/// search for contacts; a blade meets a surface in a few places).
const MAX_STARTS: usize = 64;

/// A contact this early in a move is where the blade already was at the end
/// of the one before (on a node or edge a crossing was put on then), not a
/// new one.
const START_OF_MOVE: f64 = 1e-9;

impl SubdivisionCutter {
    /// Moves the default line scalpel to `blade` (on any surface): each cut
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
        self.met.clear();
        // Each cut in progress follows its crossing through the move ...
        for cut in std::mem::take(&mut self.scalpels[self.cur].cuts) {
            self.unpark(cut);
            self.blade_walk(&mut report, prev, blade, 0.0);
            self.park();
        }
        // ... and a cut starts wherever else the sweep meets the mesh.
        self.start_cuts(&mut report, prev, blade);
        report.active = self.cut_tip_of(scalpel);
        self.index.sync_if_long(&mut self.mesh);
        report
    }

    /// Lifts the default line scalpel: its cuts in progress end.
    pub fn lift_blade(&mut self) -> StepReport {
        self.lift_blade_of(ScalpelId::DEFAULT)
    }

    /// Lifts line scalpel `scalpel`: its cuts in progress end.
    pub fn lift_blade_of(&mut self, scalpel: ScalpelId) -> StepReport {
        self.cur = self.slot(scalpel);
        let mut report = StepReport::default();
        self.park();
        for cut in std::mem::take(&mut self.scalpels[self.cur].cuts) {
            let at = self.mesh.position(cut.last);
            self.unpark(cut);
            self.finish3(&mut report, at);
            self.park();
        }
        self.scalpels[self.cur].blade = None;
        report
    }

    /// Whether a blade moving from `from` to `to` meets the mesh where no cut
    /// is in progress (the cut is not changed).
    pub fn blade_enters(&mut self, from: Blade, to: Blade) -> bool {
        self.index.sync(&mut self.mesh);
        let owners = self.cut_nodes();
        self.contacts(from, to)
            .iter()
            .any(|(c, time)| *time > START_OF_MOVE && !self.is_a_cuts(c, &owners))
    }

    /// Makes the cut being walked a parked one (if it is still in progress).
    fn park(&mut self) {
        let s = &mut self.scalpels[self.cur];
        let pending = std::mem::take(&mut s.pending);
        let side = s.side.take();
        if let (Some(last), Some(record)) = (s.last.take(), s.record) {
            s.cuts.push(SubCut {
                last,
                record,
                pending,
                side,
            });
        }
        s.record = None;
    }

    /// Makes parked `cut` the cut being walked.
    fn unpark(&mut self, cut: SubCut) {
        let s = &mut self.scalpels[self.cur];
        s.last = Some(cut.last);
        s.record = Some(cut.record);
        s.pending = cut.pending;
        s.side = cut.side;
    }

    /// The nodes that own a contact: the last node of every cut in progress,
    /// and every node cuts started at, went through or ended at in this move.
    fn cut_nodes(&self) -> Vec<VertexId> {
        let mut nodes = self.met.clone();
        for s in &self.scalpels {
            nodes.extend(s.last);
            nodes.extend(s.cuts.iter().map(|c| c.last));
        }
        nodes
    }

    /// Whether `contact` is where a cut of `owners` meets the mesh (its edge
    /// or triangle is at one of them): the blade leaving through its tip, or
    /// an entry already made. A crossing through a node of theirs that an
    /// incision duplicated (the copy on the wound's other side) is theirs
    /// too: it is the cut leaving the mesh there. (So a cut that reaches an
    /// earlier one exactly at a node of it does not go on beyond it.)
    fn is_a_cuts(&self, contact: &Contact, owners: &[VertexId]) -> bool {
        let m = &self.mesh;
        let at = |v: VertexId| (m.position(v) - contact.at()).length() <= 1e-9 * self.h_mean;
        let owned = |v: VertexId| owners.contains(&v) || (at(v) && owners.iter().any(|&o| at(o)));
        match *contact {
            Contact::Boundary { h, .. } | Contact::Edge { h, .. } => {
                owned(m.origin(h)) || owned(m.target(h))
            }
            Contact::Tip { face, .. } => m.face_vertices(face).into_iter().any(owned),
        }
    }

    /// Every place where the sweep from `from` to `to` meets the mesh so that
    /// a cut may start, with its time in the move: each boundary edge it
    /// crosses inward (the first such crossing), each triangle the tip goes
    /// through (not the tip pulled back out), and each exposed edge the
    /// blade's middle strikes.
    fn contacts(&self, from: Blade, to: Blade) -> Vec<(Contact, f64)> {
        let sweep = [from.head, from.tip, to.head, to.tip];
        let mut faces: Vec<FaceId> = Vec::new();
        self.index
            .bvh()
            .query_hull(&sweep, |f| faces.push(FaceId(f)));
        let m = &self.mesh;
        let mut found = Vec::new();
        for f in faces {
            if !m.is_face_alive(f) {
                continue;
            }
            let normal = m.face_normal(f);
            let [pa, pb, pc] = m.face_positions(f);
            if let Some(hit) = segment_triangle_intersection(from.tip, to.tip, pa, pb, pc) {
                // Not the tip pulled back out of it.
                if tip_goes_through(normal, from, to, hit.t) > 0.0 {
                    let [wa, wb, wc] = hit.barycentric;
                    let at = pa * wa + pb * wb + pc * wc;
                    let w = hit.barycentric;
                    found.push((Contact::Tip { face: f, at, w }, hit.t));
                }
            }
            for g in m.face_halfedges(f) {
                let h = g.twin();
                if m.face(h).is_some() {
                    // Each interior edge once, from the face of its first half-edge.
                    if g == g.edge().halfedge()
                        && let Some((at, time)) = strikes_exposed_edge(m, from, to, g)
                    {
                        found.push((Contact::Edge { h: g, at }, time));
                    }
                    continue;
                }
                let (a, b) = (m.position(m.origin(g)), m.position(m.target(g)));
                let inward = normal.cross(b - a);
                for hit in sweep_edge(from.head, from.tip, to.head, to.tip, a, b).hits() {
                    let v = (to.head - from.head) * hit.lambda
                        + (to.tip - from.tip) * (1.0 - hit.lambda);
                    if v.dot(inward) > 0.0 {
                        let at = a * hit.mu + b * (1.0 - hit.mu);
                        found.push((Contact::Boundary { h, at }, hit.time()));
                        break;
                    }
                }
            }
        }
        found
    }

    /// Starts a cut at each contact of the sweep from `from` to `to` that no
    /// cut owns, earliest first, and walks it to the end of the move.
    fn start_cuts(&mut self, report: &mut StepReport, from: Blade, to: Blade) {
        self.index.sync(&mut self.mesh);
        let mut found = self.contacts(from, to);
        found.retain(|&(_, time)| time > START_OF_MOVE);
        found.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut started = 0;
        for (contact, time) in found {
            // A cut started before may have split the contact's edge or
            // triangle (it went through there, so the contact is its own) or
            // reached it.
            if started == MAX_STARTS
                || !contact.is_alive(&self.mesh)
                || self.is_a_cuts(&contact, &self.cut_nodes())
            {
                continue;
            }
            // A struck edge starts a cut into each of its triangles, the
            // others one cut.
            let sides: Vec<Option<VertexId>> = match contact {
                Contact::Edge { h, .. } => vec![
                    Some(self.mesh.origin(self.mesh.prev(h))),
                    Some(self.mesh.origin(self.mesh.prev(h.twin()))),
                ],
                _ => vec![None],
            };
            let Some(node) = self.start_node(contact) else {
                continue;
            };
            started += 1;
            for side in sides {
                let mark = report.events.len();
                self.start_cut(report, node, contact.at());
                self.scalpels[self.cur].side = side;
                self.blade_walk(report, from, to, time);
                // A cut that ended in the move it started in, before it
                // sliced a triangle (a crossing that left through the tip at
                // once: one of the two from a struck edge), cut nothing: its
                // record and its events go.
                if self.scalpels[self.cur].last.is_none()
                    && !report.events[mark..]
                        .iter()
                        .any(|e| matches!(e, CutEvent::TriangleSliced))
                {
                    self.incisions.pop();
                    self.scalpels[self.cur].record = None;
                    report.events.truncate(mark);
                }
                self.park();
            }
        }
    }

    /// The node a cut starts from at `contact`: at the point (on the boundary
    /// or struck edge; in the triangle, or on its edge or at its corner where
    /// the tip's point is on one), unless that is a node of a cut in progress.
    fn start_node(&mut self, contact: Contact) -> Option<VertexId> {
        let node = match contact {
            Contact::Boundary { h, at } | Contact::Edge { h, at } => self.node_on_edge3(h, at),
            Contact::Tip { face, at, w } => {
                if w.iter().all(|&c| c > 1e-9) && self.mesh.can_insert_in_face(face, at).is_ok() {
                    self.mesh.insert_in_face(face, at)
                } else {
                    // On (or next to) an edge: the node goes on the edge
                    // opposite the smallest weight, or at one of its ends.
                    let k = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
                    let h = self.mesh.face_halfedges(face)[(k + 1) % 3];
                    self.node_on_edge3(h, at)
                }
            }
        };
        let taken = self
            .scalpels
            .iter()
            .any(|s| s.last == Some(node) || s.cuts.iter().any(|c| c.last == node));
        (!taken).then_some(node)
    }

    /// Starts a cut of the scalpel being moved at `node`, the blade meeting
    /// the mesh at `x`.
    fn start_cut(&mut self, report: &mut StepReport, node: VertexId, x: DVec3) {
        let at = self.mesh.position(node);
        report.push(CutEvent::Entered {
            node,
            at: x,
            snapped: at != x,
        });
        self.met.push(node);
        self.scalpels[self.cur].last = Some(node);
        self.start_record(at, x);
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
    /// to `to`, from time `t` on (its first crossing in a triangle with
    /// corner `side`, if one is set).
    fn blade_walk(&mut self, report: &mut StepReport, from: Blade, to: Blade, mut t: f64) {
        self.met.extend(self.scalpels[self.cur].last);
        for _ in 0..4 * self.mesh.face_count() + 16 {
            let Some(x) = self.scalpels[self.cur].last else {
                return;
            };
            // The edge across a triangle at x that the sweep crosses next.
            let mut next: Option<(f64, HalfEdgeId, DVec3)> = None;
            let side = self.scalpels[self.cur].side;
            for h in self.mesh.outgoing(x) {
                if self.mesh.face(h).is_none()
                    || side.is_some_and(|o| {
                        self.mesh.target(h) != o && self.mesh.target(self.mesh.next(h)) != o
                    })
                {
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
                // triangle at x (wait for it to leave), or it was pulled out
                // (its tip left the surface by x, or it is off it).
                if self.tip_leaves_star(x, from, to, t) || !self.blade_meets_star(x, to) {
                    report.push(CutEvent::Withdrawn);
                    let at = self.mesh.position(x);
                    self.finish3(report, at);
                }
                return;
            };
            if self.scalpels[self.cur].pending.contains(&l.edge()) {
                // Back across its own unopened start: the cut ends here.
                let at = self.mesh.position(x);
                self.finish3(report, at);
                return;
            }
            t = time;
            self.scalpels[self.cur].side = None;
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
            self.open(report, xn.edge());
            self.met.push(n);
            if reached_boundary {
                // On into the mesh beyond an earlier cut: a contact there
                // starts a cut of its own (SubdivisionCutter::start_cuts).
                self.finish3(report, crossing);
                return;
            }
            self.scalpels[self.cur].last = Some(n);
        }
    }

    /// Opens cut edge `e` of the cut being walked, with its unopened edges
    /// before it: a cut from a puncture waits for its second edge (one edge
    /// between two interior nodes would be a closed slit); an edge that
    /// cannot be opened otherwise (on the boundary) stays closed.
    fn open(&mut self, report: &mut StepReport, e: EdgeId) {
        let mut path = std::mem::take(&mut self.scalpels[self.cur].pending);
        path.push(e);
        match self.mesh.can_dissect_path(&path) {
            Ok(()) => {
                let d = self.mesh.dissect_path(&path);
                report.push(CutEvent::Dissected {
                    edges: d.edges.iter().flatten().copied().collect(),
                });
            }
            Err(DissectRefusal::ClosedSlit) => self.scalpels[self.cur].pending = path,
            Err(_) => {
                path.pop();
                self.scalpels[self.cur].pending = path;
            }
        }
    }

    /// The triangles at `x` and at its neighbours.
    fn star_faces(&self, x: VertexId) -> Vec<FaceId> {
        let mut faces: Vec<FaceId> = self.mesh.vertex_faces(x).collect();
        for n in self.mesh.neighbours(x) {
            faces.extend(self.mesh.vertex_faces(n));
        }
        faces
    }

    /// Whether `blade` meets a triangle at `x` or at a neighbour of it (or
    /// goes through `x` itself, within rounding: a blade pushed along its
    /// length through a puncture).
    fn blade_meets_star(&self, x: VertexId, blade: Blade) -> bool {
        if blade.distance_to(self.mesh.position(x)) <= 1e-9 * self.h_mean {
            return true;
        }
        self.star_faces(x).into_iter().any(|f| {
            let [a, b, c] = self.mesh.face_positions(f);
            segment_triangle_intersection(blade.head, blade.tip, a, b, c).is_some()
        })
    }

    /// Whether the blade's tip, moving from `from` to `to`, leaves the
    /// surface through a triangle at `x` or at a neighbour after time `t`:
    /// the blade's meeting with that triangle ends at its tip (the contrary
    /// of a tip's contact, SubdivisionCutter::contacts).
    fn tip_leaves_star(&self, x: VertexId, from: Blade, to: Blade, t: f64) -> bool {
        self.star_faces(x).into_iter().any(|f| {
            let [a, b, c] = self.mesh.face_positions(f);
            segment_triangle_intersection(from.tip, to.tip, a, b, c).is_some_and(|hit| {
                hit.t >= t && tip_goes_through(self.mesh.face_normal(f), from, to, hit.t) < 0.0
            })
        })
    }

    fn finish3(&mut self, report: &mut StepReport, at: DVec3) {
        if let Some(x) = self.scalpels[self.cur].last.take() {
            self.met.push(x);
            self.scalpels[self.cur].pending.clear();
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
