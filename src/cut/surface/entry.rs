//! Entry (Figure 5.12): through a boundary edge, as in 2D (Figure 5.6), or
//! with the tip through the surface (§5.3.2), and the entry fix-ups that turn
//! either into an incision. Also the entries that only a line scalpel makes:
//! a sweep that meets the surface away from the scalpel's incisions, and a
//! blade that is already through the surface at its first sample.

use super::{PathPoint, SurfaceCutter, SurfacePhase};
use crate::cut::incision::IncisionRecord;
use crate::cut::remesh;
use crate::cut::report::{CutEvent, Refusal, StepReport};
use crate::cut::restrictions;
use crate::geom::sweep::{SweepOutcome, sweep_edge};
use crate::geom::{self, segment_triangle_intersection};
use crate::mesh::{FaceId, HalfEdgeId, VertexId};
use glam::DVec3;

use super::Blade;
use super::blade::{Contact, strikes_exposed_edge};

impl Contact {
    /// The order of contacts at the same time: a boundary edge, the tip, an
    /// exposed edge.
    fn rank(&self) -> u8 {
        match self {
            Contact::Boundary { .. } => 0,
            Contact::Tip { .. } => 1,
            Contact::Edge { .. } => 2,
        }
    }

    /// Whether `self` at `time` comes before `other` at `other_time`: earlier,
    /// or at the same time of a lower [`Contact::rank`].
    fn before(&self, time: f64, other: &Contact, other_time: f64) -> bool {
        time < other_time || (time == other_time && self.rank() < other.rank())
    }
}

/// How far from every active node a contact must be to start an incision of
/// its own, in h̄: nearer, it is the blade meeting the surface where an
/// incision already cuts it.
const ELSEWHERE: f64 = 2.0;

/// Whether the tip, crossing the plane through `p` with normal `n` at time
/// `t` of the move from `from` to `to`, comes back through it toward the
/// head's side: the blade is being pulled out of the surface (through a slit
/// it cut, or a skin that moved under it), not pushed in. A puncture takes
/// the tip away from the head through the surface (§5.3.2); a tip coming
/// back to the head's side enters nothing. (With the guards: a blade drawn
/// out of its slit on a walking character's leg made three one-point
/// incisions there.)
fn withdraws(from: Blade, to: Blade, t: f64, p: DVec3, n: DVec3) -> bool {
    let side = |q: DVec3| (q - p).dot(n);
    let head = from.head.lerp(to.head, t);
    let (goes_to, head_at) = (side(to.tip), side(head));
    goes_to * head_at > 0.0 && side(from.tip) * goes_to < 0.0
}

/// Whether the move from `from` to `to` draws the blade back along itself:
/// its middle goes more than 60° away from the blade's direction, toward
/// its head. Such a move sweeps little more than where the blade already
/// was; what it meets is the slit the blade is leaving (or a skin that moved
/// under it), and it enters nothing (with the guards: a blade drawn out of
/// its slit on a walking character's leg met the slit's sides in the
/// sweep, three times, each a one-point incision).
fn retracts(from: Blade, to: Blade) -> bool {
    let moved = 0.5 * ((to.head - from.head) + (to.tip - from.tip));
    let axis = from.tip - from.head;
    let (m, l) = (moved.length(), axis.length());
    m > 0.0 && l > 0.0 && moved.dot(axis) < -0.5 * m * l
}

impl SurfaceCutter {
    /// The first contact of the blade's sweep from `from` to `to` with the
    /// mesh, and its time in the move (0 at `from`, 1 at `to`). Ties go to the
    /// boundary edge.
    pub(super) fn first_contact(&self, from: Blade, to: Blade) -> Option<(Contact, f64)> {
        let mut best: Option<(Contact, f64)> = None;
        self.each_contact(from, to, |c, time| {
            if best.is_none_or(|(bc, bt)| c.before(time, &bc, bt)) {
                best = Some((c, time));
            }
        });
        best
    }

    /// Every contact of the sweep from `from` to `to` with the mesh (the
    /// tip's path through a triangle; the sweep across a boundary edge,
    /// inward, at its first such time), in the order of the entry index.
    fn each_contact(&self, from: Blade, to: Blade, mut found: impl FnMut(Contact, f64)) {
        if self.params.guards && retracts(from, to) {
            return;
        }
        let sweep = [from.head, from.tip, to.head, to.tip];
        let mesh = &self.mesh;
        let forbidden = &self.scalpels[self.sc].forbidden;
        let mut faces: Vec<FaceId> = Vec::new();
        self.index
            .bvh()
            .query_hull(&sweep, |f| faces.push(FaceId(f)));
        for f in faces {
            if !mesh.is_face_alive(f) {
                continue;
            }
            let [pa, pb, pc] = mesh.face_positions(f);
            if let Some(hit) = segment_triangle_intersection(from.tip, to.tip, pa, pb, pc)
                && !(self.params.guards && withdraws(from, to, hit.t, pa, mesh.face_normal(f)))
            {
                let [wa, wb, wc] = hit.barycentric;
                found(
                    Contact::Tip {
                        face: f,
                        at: pa * wa + pb * wb + pc * wc,
                        w: hit.barycentric,
                    },
                    hit.t,
                );
            }
            for g in mesh.face_halfedges(f) {
                let h = g.twin();
                if mesh.face(h).is_some() {
                    // Each interior edge once, from the face of its first half-edge.
                    if g == g.edge().halfedge()
                        && let Some((at, time)) = strikes_exposed_edge(mesh, from, to, g)
                    {
                        found(Contact::Edge { h: g, at }, time);
                    }
                    continue;
                }
                if forbidden.contains(&h.edge()) {
                    continue;
                }
                let (a, b) = (mesh.position(mesh.origin(g)), mesh.position(mesh.target(g)));
                let SweepOutcome::Hits(hits) =
                    sweep_edge(from.head, from.tip, to.head, to.tip, a, b)
                else {
                    continue;
                };
                let inward = mesh.face_normal(f).cross(b - a);
                for hit in hits {
                    let v = (to.head - from.head) * hit.lambda
                        + (to.tip - from.tip) * (1.0 - hit.lambda);
                    if v.dot(inward) > 0.0 {
                        let at = a * hit.mu + b * (1.0 - hit.mu);
                        found(Contact::Boundary { h, at }, hit.time());
                        break;
                    }
                }
            }
        }
    }

    /// Whether `p` is within [`ELSEWHERE`] h̄ of an active node, or of an
    /// exit of the scalpel being moved whose forbidden edges it still holds:
    /// where an incision cuts, or has just cut, the surface.
    fn near_an_incision(&self, p: DVec3, also: &[DVec3]) -> bool {
        let r = ELSEWHERE * self.scale.at_point(p);
        let exits = self.scalpels[self.sc].exits.iter().map(|(at, _)| *at);
        let actives = self.active.iter().filter_map(|i| i.phase.active_node());
        exits
            .chain(actives.map(|a| self.mesh.position(a)))
            .chain(also.iter().copied())
            .any(|x| (x - p).length() < r)
    }

    /// Where the active nodes of the scalpel being moved are.
    pub(super) fn my_active_points(&self) -> Vec<DVec3> {
        self.mine()
            .into_iter()
            .filter_map(|k| self.active[k].phase.active_node())
            .map(|a| self.mesh.position(a))
            .collect()
    }

    /// Every contact of the sweep from `from` to `to`, first first (ties: a
    /// boundary edge before a tip; then in the order of the entry index).
    pub(super) fn contacts(&self, from: Blade, to: Blade) -> Vec<(Contact, f64)> {
        let mut found: Vec<(Contact, f64)> = Vec::new();
        self.each_contact(from, to, |c, time| found.push((c, time)));
        found.sort_by(|(a, ta), (b, tb)| {
            if a.before(*ta, b, *tb) {
                std::cmp::Ordering::Less
            } else if b.before(*tb, a, *ta) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        found
    }

    /// Starts an incision at each of `contacts` whose time `when` accepts
    /// and that is away from every incision in progress (and from the points
    /// `also`), in order.
    pub(super) fn enter_each(
        &mut self,
        report: &mut StepReport,
        contacts: &[(Contact, f64)],
        also: &[DVec3],
        when: impl Fn(f64) -> bool,
    ) {
        for &(contact, time) in contacts {
            if !when(time) {
                break;
            }
            if self.near_an_incision(contact.at(), also) || !contact.is_alive(&self.mesh) {
                continue;
            }
            self.enter(report, contact);
        }
    }

    /// §5.3.2: the sub-move from `from` to `to` of a scalpel that cuts already
    /// meets the surface away from every incision in progress (a blade
    /// through both legs of a fold, one reached later than the other): each
    /// such contact, in the order of their times, starts an incision of its
    /// own. `before` are where the scalpel's active nodes were when the
    /// sub-move began (an incision withdrawn in it is not met again).
    pub(super) fn enter_elsewhere(
        &mut self,
        report: &mut StepReport,
        from: Blade,
        to: Blade,
        before: &[DVec3],
    ) {
        self.index.sync(&mut self.mesh);
        let found: Vec<(Contact, f64)> = self
            .contacts(from, to)
            .into_iter()
            // A blade waiting in its own slit meets that slit's sides; it
            // runs along them and enters nothing there (with the guards).
            // (Asked only of contacts away from the incisions in progress,
            // which `enter_each` passes over anyway: the test looks at every
            // realized incision, and the sweep meets the sides next to the
            // tip at every sub-move.)
            .filter(|(c, _)| {
                self.near_an_incision(c.at(), before) || !self.runs_in_a_slit(c, from, to)
            })
            .collect();
        self.enter_each(report, &found, before, |_| true);
    }

    /// A blade that is already through the surface at its first sample (a
    /// tracked hand that jumps, a script that places it inside): wherever it
    /// meets the surface, in order from its head, an incision starts as a tip
    /// entry would start it.
    pub(super) fn start_inside(&mut self, report: &mut StepReport, blade: Blade) {
        let contacts = self.blade_through(blade);
        self.enter_each(report, &contacts, &[], |_| true);
    }

    /// With [`CutParams::guards`](crate::cut::CutParams::guards) (issue 28,
    /// item 2): a blade that cuts nothing (its incisions withdrawn or ended,
    /// or none found) but goes through the surface away from every incision
    /// (more than [`remesh::SLIT_REACH`] local edge lengths from each realized
    /// incision) starts an incision wherever it does, as a blade through the
    /// surface at its first sample does. A blade that grazed off its active
    /// triangles, or whose incision was withdrawn while it stayed in the
    /// skin, thus cuts on instead of passing through the skin uncut.
    pub(super) fn resume_inside(&mut self, report: &mut StepReport, blade: Blade) {
        if !self.params.guards {
            return;
        }
        let fresh: Vec<(Contact, f64)> = self
            .blade_through(blade)
            .into_iter()
            .filter(|(c, _)| !self.in_a_slit(c))
            .collect();
        self.enter_each(report, &fresh, &[], |_| true);
    }

    /// With [`CutParams::guards`](crate::cut::CutParams::guards): whether the
    /// blade, meeting the slit side of an incision already made at
    /// `contact` (a boundary or an exposed edge within
    /// [`remesh::SLIT_REACH`] local edge lengths of its realized path) on
    /// its move from `from` to `to`, runs along that incision: its move,
    /// in the surface's tangent plane there, within [`remesh::SLIT_ALONG_DEG`] of
    /// the incision's direction, and where it goes alongside the incision,
    /// not past one of its ends. It is in that cut and cuts nothing
    /// ([`CutEvent::InSlit`]): entered, it dented a side of the slit and
    /// undid the dent, step after step (0.05°/179.8° on a blade going back
    /// and forth over `bell:22`, 22–31 incisions a stroke). A blade that
    /// crosses the old cut, or goes on past its end, enters as before (the
    /// crossing of §5.3.2).
    pub(super) fn runs_in_a_slit(&self, contact: &Contact, from: Blade, to: Blade) -> bool {
        if !self.params.guards {
            return false;
        }
        let (Contact::Boundary { h, at } | Contact::Edge { h, at }) = *contact else {
            return false;
        };
        let reach = remesh::SLIT_REACH * self.mesh.edge_length(h.edge());
        // The normal of the edge's triangle.
        let n = self
            .mesh
            .face(h)
            .or_else(|| self.mesh.face(h.twin()))
            .map_or(DVec3::Z, |f| self.mesh.face_normal(f));
        // The blade sweeps the plane of its direction and its move; it meets
        // the surface along that plane's line through the tangent plane
        // there (the direction an incision it cut would take).
        let moved = 0.5 * ((to.head - from.head) + (to.tip - from.tip));
        let d = n.cross((from.tip - from.head).cross(moved));
        let d = if d.dot(moved) < 0.0 { -d } else { d };
        // A move nearly across the surface there (the blade meeting a wall
        // of the fold edge-on) does not run along anything.
        if d.length() <= 0.0 || moved.length() <= 0.0 || d.normalize().dot(moved.normalize()) < 0.5
        {
            return false;
        }
        // Where it goes, looked at least `reach` ahead: a blade just short of
        // the slit's end on a small move cuts on from there.
        let d = d.normalize() * moved.length();
        let ahead = at + d.normalize() * d.length().max(reach);
        // The nearest piece of every realized incision to `q`.
        let nearest = |q: DVec3| {
            self.incisions
                .iter()
                .filter_map(|r| remesh::nearest_piece(&r.realized, q))
                .min_by(|a, b| a.0.total_cmp(&b.0))
        };
        let (Some((dx, along, _)), Some((da, _, past_end))) = (nearest(at), nearest(ahead)) else {
            return false;
        };
        let cos_max = remesh::SLIT_ALONG_DEG.to_radians().cos();
        !past_end
            && dx <= reach
            && da <= reach.max(d.length())
            && d.normalize().dot(along).abs() >= cos_max
    }

    /// Whether a tip contact lies within [`remesh::SLIT_REACH`] local edge
    /// lengths (of its triangle) of a realized incision.
    fn in_a_slit(&self, c: &Contact) -> bool {
        let Contact::Tip { face, at, .. } = *c else {
            return true;
        };
        let [pa, pb, pc] = self.mesh.face_positions(face);
        let h = ((pa - pb).length() + (pb - pc).length() + (pc - pa).length()) / 3.0;
        let reach = remesh::SLIT_REACH * h;
        self.incisions
            .iter()
            .any(|r| crate::mesh::metrics::point_polyline_distance(at, &r.realized) <= reach)
    }

    /// Where `blade`, standing still, goes through the mesh's triangles, as
    /// tip contacts in order from its head, with their parameters along it.
    pub(super) fn blade_through(&mut self, blade: Blade) -> Vec<(Contact, f64)> {
        self.index.sync(&mut self.mesh);
        let mut hits: Vec<(f64, Contact)> = Vec::new();
        self.index.bvh().query_hull(&[blade.head, blade.tip], |f| {
            let f = FaceId(f);
            if !self.mesh.is_face_alive(f) {
                return;
            }
            let [pa, pb, pc] = self.mesh.face_positions(f);
            if let Some(hit) = segment_triangle_intersection(blade.head, blade.tip, pa, pb, pc) {
                let [wa, wb, wc] = hit.barycentric;
                let at = pa * wa + pb * wb + pc * wc;
                hits.push((
                    hit.t,
                    Contact::Tip {
                        face: f,
                        at,
                        w: hit.barycentric,
                    },
                ));
            }
        });
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        hits.into_iter().map(|(t, c)| (c, t)).collect()
    }

    /// Starts an incision at `contact`, unless its edge or triangle is active
    /// already (§5.3.2). Returns whether it did.
    pub(super) fn enter(&mut self, report: &mut StepReport, contact: Contact) -> bool {
        let active = self.active_nodes();
        let touches = match contact {
            Contact::Boundary { h, .. } => {
                restrictions::edge_touches_active(&self.mesh, h.edge(), &active)
            }
            Contact::Tip { face, .. } => {
                restrictions::face_touches_active(&self.mesh, face, &active)
            }
            Contact::Edge { h, .. } => {
                restrictions::edge_touches_active(&self.mesh, h.edge(), &active)
            }
        };
        if touches {
            report.push(CutEvent::Refused(Refusal::AlreadyActive));
            return false;
        }
        match contact {
            Contact::Boundary { h, at } => self.enter_boundary(report, h, at),
            Contact::Tip { face, at, w } => self.enter_tip(report, face, at, w),
            Contact::Edge { h, at } => self.enter_edge(report, h, at),
        }
    }

    /// The interior node among `nodes` nearest `x`, if it is within
    /// `eps_entry` (an entry there takes it as the active node).
    fn interior_node_within_eps_entry(
        &self,
        nodes: impl IntoIterator<Item = VertexId>,
        x: DVec3,
    ) -> Option<VertexId> {
        remesh::interior_node_within(
            &self.mesh,
            nodes,
            x,
            self.params.eps_entry * self.scale.at_point(x),
        )
    }

    /// §5.3.2, the third case of Figure 5.12: the blade's middle strikes an
    /// exposed interior edge. One active node is put in the edge (or an end
    /// of it within `eps_entry` is taken), as a puncture: on the next move the
    /// blade meets the triangles on both sides of it and the cut branches into
    /// two incisions ([`SurfaceCutter::branch`]).
    fn enter_edge(&mut self, report: &mut StepReport, h: HalfEdgeId, x: DVec3) -> bool {
        let e = h.edge();
        let [p, q] = self.mesh.edge_vertices(e);
        let snap = self.interior_node_within_eps_entry([p, q], x);
        let active = self.active_nodes();
        let (node, snapped) = if let Some(v) = snap {
            if restrictions::node_touches_active(&self.mesh, v, &active) {
                report.push(CutEvent::Refused(Refusal::AlreadyActive));
                return false;
            }
            (v, true)
        } else if self.mesh.can_split_edge(e, x).is_ok() {
            (self.mesh.split_edge(e, x), false)
        } else {
            report.push(CutEvent::Refused(Refusal::EntryRejected));
            return false;
        };
        if self.mesh.is_boundary_vertex(node) {
            report.push(CutEvent::Refused(Refusal::EntryRejected));
            return false;
        }
        let entry = PathPoint {
            at: self.mesh.position(node),
            uv: self.mesh.vertex_uv(node),
        };
        self.start_puncture(report, node, entry, x, snapped);
        true
    }

    /// Starts an incision whose active node `node` was put (or, `snapped`,
    /// taken) at `entry`, the blade being at `x`: a puncture, until the entry
    /// fix-up joins it to a node at the entry point (§5.3.2).
    fn start_puncture(
        &mut self,
        report: &mut StepReport,
        node: VertexId,
        entry: PathPoint,
        x: DVec3,
        snapped: bool,
    ) {
        report.push(CutEvent::Entered {
            node,
            at: entry.at,
            snapped,
        });
        self.start_incision(
            SurfacePhase::Puncture {
                active: node,
                entry,
                entry_node: None,
                path: vec![entry],
            },
            IncisionRecord::starting(Default::default(), entry.at, x),
        );
    }

    /// Figure 5.6 on a surface: the first case of Figure 5.12.
    fn enter_boundary(&mut self, report: &mut StepReport, h: HalfEdgeId, x: DVec3) -> bool {
        let Some(node) =
            remesh::enter_boundary(report, &mut self.mesh, &self.params, &self.scale, h, x)
        else {
            return false;
        };
        let entry = PathPoint {
            at: self.mesh.position(node),
            uv: self.mesh.vertex_uv(node),
        };
        let record = IncisionRecord::starting(Default::default(), entry.at, x);
        self.start_incision(
            SurfacePhase::Dent {
                active: node,
                entry,
            },
            record,
        );
        true
    }

    /// §5.3.2, the second case of Figure 5.12: the tip enters through the
    /// surface. The active node is an interior node within `eps_entry` of the
    /// entry point if there is one, else a node on the edge the tip landed on,
    /// else a node inserted in the pierced triangle.
    fn enter_tip(&mut self, report: &mut StepReport, f: FaceId, x: DVec3, w: [f64; 3]) -> bool {
        if let Some((h, y)) = self.boundary_within_eps_entry(f, x) {
            return self.enter_boundary(report, h, y);
        }
        let corners = self.mesh.face_vertices(f);
        let uv = self.uv_in(f, w);
        let snap = self.interior_node_within_eps_entry(corners, x);
        let active = self.active_nodes();
        let Some((node, snapped)) =
            remesh::puncture_node(report, &mut self.mesh, f, x, w, snap, &active)
        else {
            return false;
        };
        self.start_puncture(report, node, PathPoint { at: x, uv }, x, snapped);
        if self.params.guards && !snapped {
            // Our addition (issue 28): the new node's triangles are made
            // Delaunay at once, not at the next move: a tip that went in
            // 0.03 h from an edge left a 2.8°/172° triangle for a step.
            self.legalize_around(report, node);
        }
        true
    }

    /// With [`CutParams::guards`](crate::cut::CutParams::guards): a boundary
    /// edge of triangle `f` within `eps_entry` (local) of the tip's entry
    /// point `x`, as the boundary half-edge and the point on it nearest `x`.
    /// A tip that goes in there enters through the boundary (Figure 5.6)
    /// rather than as a puncture: a node put in `f` so near its boundary
    /// edge makes a triangle as flat as the gap (2.3° on `bell:22`, a shaky
    /// blade back in the skin 0.02 h from the edge it had left by).
    fn boundary_within_eps_entry(&self, f: FaceId, x: DVec3) -> Option<(HalfEdgeId, DVec3)> {
        if !self.params.guards {
            return None;
        }
        // The boundary edges of `f`, and those at its corners on the
        // boundary: a tip 0.1 h from a node of an old incision's side, in a
        // triangle with no boundary edge, left a 3.9° needle on `body:24`.
        let mut edges: Vec<HalfEdgeId> = self
            .mesh
            .face_halfedges(f)
            .into_iter()
            .map(|h| h.twin())
            .collect();
        for v in self.mesh.face_vertices(f) {
            if self.mesh.is_boundary_vertex(v) {
                edges.extend(
                    self.mesh
                        .outgoing(v)
                        .filter(|h| self.mesh.face(*h).is_none()),
                );
                edges.extend(
                    self.mesh
                        .outgoing(v)
                        .map(|h| h.twin())
                        .filter(|h| self.mesh.face(*h).is_none()),
                );
            }
        }
        edges.sort_unstable();
        edges.dedup();
        edges
            .into_iter()
            .filter(|&h| self.mesh.face(h).is_none())
            .filter_map(|h| {
                let (p, q) = (
                    self.mesh.position(self.mesh.origin(h)),
                    self.mesh.position(self.mesh.target(h)),
                );
                let (d, t) = geom::point_segment_distance(x, p, q);
                let eps = self.params.eps_entry * self.mesh.edge_length(h.edge());
                (d < eps).then(|| (d, h, p.lerp(q, t)))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, h, y)| (h, y))
    }

    /// Figure 5.6: nodes are added at the entry point and the dent becomes an
    /// incision.
    pub(super) fn entry_fix_up(&mut self, report: &mut StepReport, a: VertexId, entry: PathPoint) {
        let Some([x1, x2]) = remesh::fix_up_dent(
            report,
            &mut self.mesh,
            a,
            entry.at,
            self.params.boundary_slide.is_some(),
        ) else {
            return;
        };
        self.mesh.set_vertex_uv(x1, entry.uv);
        self.mesh.set_vertex_uv(x2, entry.uv);
        let here = PathPoint {
            at: self.mesh.position(a),
            uv: self.mesh.vertex_uv(a),
        };
        self.inc_mut().phase = SurfacePhase::Incising {
            active: a,
            path: vec![entry, here],
        };
        self.legalize_around(report, a);
    }

    /// §5.3.2: once the active node is `eps_entry` from the entry point, a node
    /// is inserted there, joined to the active node by a constrained edge.
    pub(super) fn puncture_fix_up(
        &mut self,
        report: &mut StepReport,
        a: VertexId,
        entry: PathPoint,
    ) {
        let Some((f, w, y)) = self.locate_in_star(a, entry.at) else {
            return;
        };
        let hs = self.mesh.face_halfedges(f);
        let small = 1e-6;
        // The node goes at the entry point itself (on the surface before
        // cutting) when the triangle allows, else at the nearest point of the
        // active node's star.
        let at = if self.mesh.can_insert_in_face(f, entry.at).is_ok() {
            entry.at
        } else {
            y
        };
        let e = if w.iter().all(|&c| c > small) && self.mesh.can_insert_in_face(f, at).is_ok() {
            self.mesh.insert_in_face(f, at)
        } else {
            // On an edge of the triangle: split it (a spoke of `a`, or the
            // edge opposite `a`; both give a node joined to `a`).
            let k = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
            let h = hs[(k + 1) % 3];
            let [p, q] = self.mesh.edge_vertices(h.edge());
            if (p == a || q == a) && (y - self.mesh.position(a)).length() < small * self.scale_at(a)
            {
                // y is at `a` itself: too close to place a node yet.
                return;
            }
            let active = self.active_nodes();
            if self.mesh.can_split_edge(h.edge(), y).is_err()
                || restrictions::edge_touches_other_active(&self.mesh, h.edge(), a, &active)
            {
                report.push(CutEvent::Refused(Refusal::FixUpDeferred));
                return;
            }
            self.mesh.split_edge(h.edge(), y)
        };
        self.mesh.set_vertex_uv(e, entry.uv);
        if !remesh::constrain_entry_edge(report, &mut self.mesh, e, a) {
            return;
        }
        if let SurfacePhase::Puncture { entry_node, .. } = &mut self.inc_mut().phase {
            *entry_node = Some(e);
        }
        self.legalize_around(report, a);
    }
}

#[cfg(test)]
mod tests {
    use super::{Blade, retracts, withdraws};
    use glam::DVec3;

    fn blade(head: [f64; 3], tip: [f64; 3]) -> Blade {
        Blade::new(DVec3::from(head), DVec3::from(tip))
    }

    #[test]
    fn a_blade_drawn_back_along_itself_retracts_and_one_pushed_or_swept_does_not() {
        let through = blade([0.0, 0.0, 1.0], [0.0, 0.0, -0.5]);
        // Pulled out, with a little sideways slip.
        assert!(retracts(through, blade([0.05, 0.0, 1.5], [0.05, 0.0, 0.0])));
        // Pushed in, swept sideways, or going back at 70° from the blade.
        assert!(!retracts(through, blade([0.0, 0.0, 0.5], [0.0, 0.0, -1.0])));
        assert!(!retracts(through, blade([1.0, 0.0, 1.0], [1.0, 0.0, -0.5])));
        assert!(!retracts(
            through,
            blade([1.0, 0.0, 1.36], [1.0, 0.0, -0.14])
        ));
        // Back at 45° it still does.
        assert!(retracts(through, blade([0.7, 0.0, 1.7], [0.7, 0.0, 0.2])));
        // A blade that does not move retracts nowhere.
        assert!(!retracts(through, through));
    }

    #[test]
    fn a_tip_coming_back_to_its_heads_side_of_the_surface_withdraws() {
        let (p, n) = (DVec3::ZERO, DVec3::Z);
        // In: the tip goes from the head's side (above) to below.
        let above = blade([0.0, 0.0, 1.0], [0.0, 0.0, 0.2]);
        let below = blade([0.0, 0.0, 0.5], [0.0, 0.0, -0.3]);
        assert!(!withdraws(above, below, 0.4, p, n));
        // Out: back from below to the head's side.
        assert!(withdraws(below, above, 0.6, p, n));
        // A blade lying on its side swept down through: no withdrawal.
        let flat = blade([-1.0, 0.0, 0.2], [1.0, 0.0, 0.2]);
        let down = blade([-1.0, 0.0, -0.2], [1.0, 0.0, -0.2]);
        assert!(!withdraws(flat, down, 0.5, p, n));
    }
}
