//! The Delaunay cutter in the plane with a point scalpel (§5.2).
//!
//! The scalpel drags the **active node** through the mesh. After each move
//! the **active triangles** (those at the active node) are remeshed:
//!
//! 1. edges are flipped to the Delaunay criterion (§5.2.1, Figure 5.3);
//! 2. internal nodes within `eps_edge` of the active node are removed (by ear
//!    flipping, Figure 5.10);
//! 3. the **incision split** (Figure 5.5): when the cut edges, seen as one
//!    edge `ac`, fail the empty-circle test in the quadrilateral `a o1 c o2`,
//!    nodes c1′, c2′ are inserted in the cut edges where `o1o2` crosses the
//!    stored scalpel path, dilated slightly apart.
//!
//! **Entry** (Figure 5.6) snaps to a boundary node within `eps_entry` of the
//! entry point or inserts one there; the active node then dents the boundary
//! until it is `eps_entry` away, when the **entry fix-up** adds nodes at the
//! entry point and the dent becomes an incision. A scalpel lifted (or moved
//! back out) before that leaves the dent. **Exit** (Figure 5.7): the movement
//! is extrapolated; when it meets the boundary within `eps_exit` of the active
//! node, a node is inserted there, the edge to it is dissected and the short
//! edges left are contracted; the new boundary edges are **forbidden edges**,
//! ignored for entry until the scalpel is `2 eps_exit` away (at both ends of
//! a move: one that starts in the wound still ignores them). **Step-size
//! control**: a move that would invert a triangle is halved until it does not,
//! remeshing after each sub-move. An incision that reaches an earlier one exits
//! into it (the planar case of annihilation, §5.3.2); the scalpel then enters
//! again through the other side.
//!
//! Every step touches only the triangles around the active node; while the
//! scalpel is outside the mesh, entry is found through a bounding-volume
//! hierarchy over the faces that follows the mesh's changes.

use super::annihilation;
use super::incision::{IncisionRecord, ScalpelId};
use super::relax;
use super::remesh::{self, Plane};
use super::report::{CutEvent, Refusal, StepReport};
use super::restrictions::{self, separates_active, separates_from_other};
use super::{CutParams, Cutter, EntryIndex, segment_crossing};
use crate::geom::{self, orient2d};
use crate::mesh::delaunay::legalize;
use crate::mesh::{EdgeId, HalfEdgeId, SurfaceMesh, VertexId, metrics};
use glam::DVec2;

/// How many points of the stored path the bend test measures at most
/// ([`CutParams::bend_tolerance`]).
const BEND_PROBES: usize = 24;

/// A bound on how far the stored path strays from the incision's last
/// straight piece, kept from step to step so the bend test need not measure
/// while the path stays near it ([`DelaunayCutter::bend`]). The distance of
/// a point from the segment from `c` to the active node changes by no more
/// than the active node moves, so `bound` plus how far it has moved since
/// `pa` still bounds the `len` points measured; the points added since are
/// measured one by one.
#[derive(Clone, Copy, Debug)]
struct BendBound {
    c: DVec2,
    first: DVec2,
    pa: DVec2,
    len: usize,
    bound: f64,
}

/// How far ahead, in local edge lengths, an exit is looked for when the
/// active node is held off the boundary ([`remesh::move_keeps_shape`]).
const BLOCKED_EXIT_REACH: f64 = 1.0;

/// How many of the latest incisions a scalpel inside the mesh may be in the
/// slit of ([`DelaunayCutter::resumes_inside`]).
const SLIT_RECORDS: usize = 8;

/// How many flips in front of the active node one sub-move may make to clear
/// its way ([`DelaunayCutter::drive`]).
const CLEAR_TRIES: u32 = 3;

/// The longest path whose every point the bend test measures to renew its
/// bound; past it the test measures its probes each step, as without one.
const BEND_BOUND_POINTS: usize = 4 * BEND_PROBES;

/// The distance of `p` from the segment from `c` to `pa`.
fn from_chord(p: DVec2, c: DVec2, pa: DVec2) -> f64 {
    geom::point_segment_distance_squared(p.extend(0.0), c.extend(0.0), pa.extend(0.0))
        .0
        .sqrt()
}

/// Whether `bound` (kept for this `path` from `c`) shows every point of the
/// path within `tol` of the segment from `c` to the active node at `pa`;
/// if so, the bound is brought up to date.
fn within_bend_bound(
    bound: &mut Option<BendBound>,
    path: &[DVec2],
    c: DVec2,
    pa: DVec2,
    tol: f64,
) -> bool {
    let Some(b) = *bound else { return false };
    if b.c != c || path.first() != Some(&b.first) || b.len > path.len() {
        return false;
    }
    let added = path[b.len..]
        .iter()
        .map(|&p| from_chord(p, c, pa))
        .fold(0.0, f64::max);
    let now = (b.bound + (pa - b.pa).length()).max(added);
    if now > tol {
        return false;
    }
    *bound = Some(BendBound {
        pa,
        len: path.len(),
        bound: now,
        ..b
    });
    true
}

/// A bound measured on every point of `path`, if it is short enough
/// ([`BEND_BOUND_POINTS`]).
fn new_bend_bound(path: &[DVec2], c: DVec2, pa: DVec2) -> Option<BendBound> {
    (!path.is_empty() && path.len() <= BEND_BOUND_POINTS).then(|| BendBound {
        c,
        first: path[0],
        pa,
        len: path.len(),
        bound: path
            .iter()
            .map(|&p| from_chord(p, c, pa))
            .fold(0.0, f64::max),
    })
}

/// Where the cutter is in its cycle.
#[derive(Clone, Debug, PartialEq)]
pub enum Phase {
    /// The scalpel is not cutting (outside the mesh, or lifted).
    Outside,
    /// Entered through the boundary; the active node dents it and the entry
    /// fix-up has not happened yet (Figure 5.6).
    Dent {
        /// The active node.
        active: VertexId,
        /// The entry point (where the fix-up will put its nodes).
        entry: DVec2,
        /// The boundary edge entered, as two points with the outside on the
        /// left of the first to the second: moving back across it retracts.
        through: [DVec2; 2],
    },
    /// Entered inside the mesh: the scalpel went down away from the
    /// boundary, a puncture (the second case of Figure 5.12, §5.3.2, which
    /// we give the planar cutter too). Until the active node is `eps_entry`
    /// from the entry point, `entry_node` is `None`; then a node is put
    /// there, joined to the active node by a constrained (locked) edge until
    /// the first incision split opens it.
    Puncture {
        /// The active node.
        active: VertexId,
        /// The entry point.
        entry: DVec2,
        /// The node at the entry point, once inserted.
        entry_node: Option<VertexId>,
        /// The scalpel path since the entry.
        path: Vec<DVec2>,
    },
    /// An incision with the active node at its tip.
    Incising {
        /// The active node.
        active: VertexId,
        /// The scalpel path stored since the last node of the incision (the
        /// far end of the cut edges), for the incision split.
        path: Vec<DVec2>,
    },
}

/// What the cutter keeps of one scalpel: several may cut the plane at once,
/// each with its own incision (§5.3.2).
#[derive(Clone, Debug)]
struct PlanarScalpel {
    id: ScalpelId,
    phase: Phase,
    /// Its last position.
    at: Option<DVec2>,
    /// The forbidden edges of its last exit, and where that was.
    forbidden: Vec<EdgeId>,
    forbidden_at: Option<DVec2>,
    /// The record of its incision in progress.
    record: Option<usize>,
    /// What the bend test knows of the stored path.
    bend_bound: Option<BendBound>,
    /// With the guards: the scalpel went back out of the mesh through its
    /// own slit, and its tip waits for it (`out_through_slit`).
    out_of_slit: bool,
}

const OUTSIDE: Phase = Phase::Outside;

/// The active node of an incision in `phase`, if any.
fn active_of(phase: &Phase) -> Option<VertexId> {
    match phase {
        Phase::Outside => None,
        Phase::Dent { active, .. }
        | Phase::Puncture { active, .. }
        | Phase::Incising { active, .. } => Some(*active),
    }
}

/// The Delaunay cutter for planar meshes (all z = 0) and point scalpels.
#[derive(Clone, Debug)]
pub struct DelaunayCutter {
    mesh: SurfaceMesh,
    params: CutParams,
    /// The length the thresholds are fractions of.
    scale: remesh::Scale,
    scalpels: Vec<PlanarScalpel>,
    /// The scalpel being moved, while a call runs (in `scalpels`).
    cur: usize,
    incisions: Vec<IncisionRecord>,
    pub(crate) index: EntryIndex,
    /// Nodes an incision left, whose surroundings are relaxed once no active
    /// node is next to them (see [`relax`]).
    behind: relax::Behind,
}

impl DelaunayCutter {
    /// A cutter owning `mesh` (planar: z = 0), with thresholds from `params`
    /// measured against the mesh's mean edge length h̄.
    pub fn new(mesh: SurfaceMesh, params: CutParams) -> Self {
        let h_mean = metrics::mean_edge_length(&mesh);
        let mut mesh = mesh;
        mesh.reserve(2048, 6144, 4096);
        let index = EntryIndex::new(&mut mesh, 0.1 * h_mean);
        let reference =
            std::sync::Arc::new(crate::mesh::reference::ReferenceSurface::new(&mesh, h_mean));
        let mut cutter = Self {
            mesh,
            scale: remesh::Scale::new(&params, h_mean, &reference),
            params,
            scalpels: Vec::new(),
            cur: 0,
            incisions: Vec::new(),
            index,
            behind: relax::Behind::default(),
        };
        cutter.cur = cutter.slot(ScalpelId::DEFAULT);
        cutter
    }

    /// The parameters.
    pub fn params(&self) -> &CutParams {
        &self.params
    }

    /// The mean edge length h̄ of the starting mesh.
    pub fn mean_edge_length(&self) -> f64 {
        self.scale.h_mean
    }

    /// Where the default scalpel's incision is in its cycle.
    pub fn phase(&self) -> &Phase {
        self.phase_of(ScalpelId::DEFAULT)
    }

    /// Where `scalpel`'s incision is in its cycle.
    pub fn phase_of(&self, scalpel: ScalpelId) -> &Phase {
        self.scalpels
            .iter()
            .find(|s| s.id == scalpel)
            .map_or(&OUTSIDE, |s| &s.phase)
    }

    /// The default scalpel's active node, if an incision (or dent) is in
    /// progress.
    pub fn active_node(&self) -> Option<VertexId> {
        active_of(self.phase())
    }

    /// `scalpel`'s active node, if it cuts.
    pub fn active_node_of(&self, scalpel: ScalpelId) -> Option<VertexId> {
        active_of(self.phase_of(scalpel))
    }

    /// The active nodes of every scalpel.
    pub fn active_nodes(&self) -> Vec<VertexId> {
        self.scalpels
            .iter()
            .filter_map(|s| active_of(&s.phase))
            .collect()
    }

    /// The two cut edges at the default scalpel's active node (the boundary
    /// edges on either side of the incision at its tip).
    pub fn cut_edges(&self) -> Option<[EdgeId; 2]> {
        let a = self.active_node()?;
        let bo = self.mesh.vertex_halfedge(a);
        Some([self.mesh.prev(bo).edge(), bo.edge()])
    }

    /// The default scalpel's forbidden edges: boundary edges made by its last
    /// exit, ignored for entry until the scalpel is far enough from the exit
    /// point.
    pub fn forbidden_edges(&self) -> &[EdgeId] {
        self.scalpels
            .iter()
            .find(|s| s.id == ScalpelId::DEFAULT)
            .map_or(&[], |s| &s.forbidden)
    }

    /// Reserves room in the mesh for about `triangles` more triangles, so that
    /// the next steps never reallocate the mesh or its index (see
    /// [`SurfaceMesh::reserve`]). Done for 4096 when the cutter is made.
    pub fn reserve(&mut self, triangles: usize) {
        self.mesh
            .reserve(triangles / 2, 3 * triangles / 2, triangles);
        self.index.reserve(triangles);
    }

    /// Applies the mesh's pending changes to the entry index.
    #[cfg(test)]
    pub(crate) fn sync_index(&mut self) {
        self.index.sync(&mut self.mesh);
    }

    /// Takes the mesh out of the cutter.
    pub fn into_mesh(self) -> SurfaceMesh {
        self.mesh
    }

    // ----- thresholds ---------------------------------------------------------

    fn scale_at(&self, v: VertexId) -> f64 {
        self.scale.at(&self.mesh, v)
    }

    /// Whether node `n`, a neighbour of the active node `a`, is too close.
    fn too_close(&self, a: VertexId, n: VertexId) -> bool {
        remesh::too_close(&self.mesh, &self.params, &self.scale, a, n)
    }

    // ----- the step ---------------------------------------------------------

    fn pos2(&self, v: VertexId) -> DVec2 {
        self.mesh.position(v).truncate()
    }

    fn record(&mut self) -> &mut IncisionRecord {
        let k = self.scalpels[self.cur]
            .record
            .expect("bevy_incision bug: no incision record while an incision is in progress");
        &mut self.incisions[k]
    }

    /// The scalpel being moved.
    fn st(&self) -> &PlanarScalpel {
        &self.scalpels[self.cur]
    }

    fn st_mut(&mut self) -> &mut PlanarScalpel {
        &mut self.scalpels[self.cur]
    }

    /// The index in `scalpels` of `id`, added if new.
    fn slot(&mut self, id: ScalpelId) -> usize {
        super::incision::slot(
            &mut self.scalpels,
            |s| s.id == id,
            || PlanarScalpel {
                id,
                phase: Phase::Outside,
                at: None,
                forbidden: Vec::new(),
                forbidden_at: None,
                record: None,
                bend_bound: None,
                out_of_slit: false,
            },
        )
    }

    /// The active nodes of the scalpels other than the one being moved.
    fn other_active_nodes(&self) -> Vec<VertexId> {
        (0..self.scalpels.len())
            .filter(|&k| k != self.cur)
            .filter_map(|k| active_of(&self.scalpels[k].phase))
            .collect()
    }

    /// The scalpel's own active node.
    fn cur_active(&self) -> Option<VertexId> {
        active_of(&self.st().phase)
    }

    fn enter(&mut self, report: &mut StepReport, h: HalfEdgeId, x: DVec2) -> bool {
        let through = [
            self.pos2(self.mesh.origin(h)),
            self.pos2(self.mesh.target(h)),
        ];
        let x3 = x.extend(0.0);
        let Some(node) =
            remesh::enter_boundary(report, &mut self.mesh, &self.params, &self.scale, h, x3)
        else {
            return false;
        };
        let entry = self.pos2(node);
        let owner = self.st().id;
        self.incisions
            .push(IncisionRecord::starting(owner, entry.extend(0.0), x3));
        let record = self.incisions.len() - 1;
        let st = self.st_mut();
        st.phase = Phase::Dent {
            active: node,
            entry,
            through,
        };
        st.record = Some(record);
        true
    }

    /// §5.3.2's second case of Figure 5.12, given the planar cutter too
    /// (ours): the scalpel went down at `p` inside the mesh, away from its
    /// boundary. The active node is an interior node within `eps_entry` of
    /// `p` if there is one, else a node put on the edge `p` lies on, else a
    /// node inserted in the triangle around `p`. Returns whether it did.
    fn puncture(&mut self, report: &mut StepReport, p: DVec2) -> bool {
        let Some((f, w)) = self.index.locate(&mut self.mesh, p) else {
            return false;
        };
        let others = self.other_active_nodes();
        if restrictions::face_touches_active(&self.mesh, f, &others) {
            report.push(CutEvent::Refused(Refusal::AlreadyActive));
            return false;
        }
        let x = p.extend(0.0);
        let eps = self.params.eps_entry * self.scale.at_point(p.extend(0.0));
        let snap = remesh::interior_node_within(&self.mesh, self.mesh.face_vertices(f), x, eps);
        let Some((node, snapped)) =
            remesh::puncture_node(report, &mut self.mesh, f, x, w, snap, &others)
        else {
            return false;
        };
        report.push(CutEvent::Entered {
            node,
            at: x,
            snapped,
        });
        let owner = self.st().id;
        self.incisions.push(IncisionRecord::starting(owner, x, x));
        let record = self.incisions.len() - 1;
        let st = self.st_mut();
        st.phase = Phase::Puncture {
            active: node,
            entry: p,
            entry_node: None,
            path: vec![p],
        };
        st.record = Some(record);
        if self.params.guards && !snapped {
            // Ours (issue 28), as on surfaces: the new node's triangles are
            // made Delaunay at once, not at the next move: a point scalpel
            // pushed into `grid:19x19` next to an edge left a 0.27°/179.3°
            // triangle for a step.
            self.legalize_around(report, node);
        }
        true
    }

    /// §5.3.2: once the active node is `eps_entry` from the entry point, a
    /// node is put there (in the active node's star, which holds the entry
    /// point: the node came from there in a straight line), joined to the
    /// active node by a constrained edge.
    fn puncture_fix_up(&mut self, report: &mut StepReport, a: VertexId, entry: DVec2) {
        let x = entry.extend(0.0);
        let found = self.mesh.outgoing(a).find_map(|h| {
            let f = self.mesh.face(h)?;
            let t = self.mesh.face_positions(f).map(|p| p.truncate());
            super::barycentric_2d(t, entry).map(|w| (f, w))
        });
        let Some((f, w)) = found else {
            report.push(CutEvent::Refused(Refusal::FixUpDeferred));
            return;
        };
        let e = if w.iter().all(|&c| c > 1e-9) && self.mesh.can_insert_in_face(f, x).is_ok() {
            self.mesh.insert_in_face(f, x)
        } else {
            // On an edge of the triangle: split it (a spoke of `a`, or the
            // edge opposite `a`; both give a node joined to `a`).
            let k = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
            let h = self.mesh.face_halfedges(f)[(k + 1) % 3];
            let others = self.other_active_nodes();
            if self.mesh.is_boundary_edge(h.edge())
                || self.mesh.can_split_edge(h.edge(), x).is_err()
                || restrictions::edge_touches_other_active(&self.mesh, h.edge(), a, &others)
            {
                report.push(CutEvent::Refused(Refusal::FixUpDeferred));
                return;
            }
            self.mesh.split_edge(h.edge(), x)
        };
        if !remesh::constrain_entry_edge(report, &mut self.mesh, e, a) {
            return;
        }
        if let Phase::Puncture { entry_node, .. } = &mut self.st_mut().phase {
            *entry_node = Some(e);
        }
        self.legalize_around(report, a);
    }

    /// §5.3.2: the constrained edge from the entry node `e` to the active node
    /// `a` becomes a real incision when it fails the empty-circle test (or,
    /// with [`CutParams::bend_tolerance`], when the path strays from it): a
    /// node is put on it where the path crosses the line through the two
    /// opposite nodes (or where it strays most), and the two halves are
    /// dissected.
    fn puncture_split(&mut self, report: &mut StepReport, a: VertexId, e: VertexId) {
        let Some(ha) = self.mesh.find_halfedge(a, e) else {
            return;
        };
        let (Some(_), Some(_)) = (self.mesh.face(ha), self.mesh.face(ha.twin())) else {
            return;
        };
        let (pa, pe) = (self.pos2(a), self.pos2(e));
        let o1 = self.pos2(self.mesh.origin(self.mesh.prev(ha)));
        let o2 = self.pos2(self.mesh.origin(self.mesh.prev(ha.twin())));
        let legal = geom::is_delaunay_edge_2d(pa, pe, o1, o2);
        let Phase::Puncture { path, .. } = &self.st().phase else {
            return;
        };
        let tol = self.params.bend_tolerance.map(|t| t * self.scale_at(a));
        let farthest = path
            .iter()
            .enumerate()
            .skip(1)
            .take(path.len().saturating_sub(2))
            .map(|(i, p)| (from_chord(*p, pe, pa), i))
            .max_by(|x, y| x.0.total_cmp(&y.0));
        let strays = tol.zip(farthest).is_some_and(|(t, (d, _))| d > t);
        if legal && !strays {
            return;
        }
        let crossing = if legal {
            farthest.map(|(_, i)| (i, path[i]))
        } else {
            path.windows(2)
                .enumerate()
                .find_map(|(i, w)| segment_crossing(w[0], w[1], o1, o2).map(|(_, x)| (i, x)))
                .or_else(|| {
                    segment_crossing(pe, pa, o1, o2).map(|(_, x)| (path.len().saturating_sub(2), x))
                })
        };
        let Some((seg, x)) = crossing else {
            return;
        };
        let rest: Vec<DVec2> = std::iter::once(x)
            .chain(path.get(seg + 1..).unwrap_or(&[]).iter().copied())
            .collect();
        let x3 = x.extend(0.0);
        if remesh::open_puncture(report, &mut self.mesh, e, a, x3, |_, _| {}).is_none() {
            return;
        }
        let rec = self.record();
        rec.realized = vec![pe.extend(0.0), x3];
        self.st_mut().phase = Phase::Incising {
            active: a,
            path: rest,
        };
        self.st_mut().bend_bound = None;
        self.legalize_around(report, a);
    }

    /// Moves the active node toward `p` with step-size control, remeshing
    /// after each sub-move.
    fn drive(&mut self, report: &mut StepReport, p: DVec2, dir: DVec2) {
        let mut submoves = 0;
        while let Some(a) = self.cur_active() {
            let cur = self.pos2(a);
            if cur == p {
                break;
            }
            if self.in_own_slit(a, p) {
                // Back in its own incision (a shaky hand, a stroke gone back
                // over the cut): the tip stays until the scalpel is ahead of
                // it again.
                report.push(CutEvent::InSlit);
                break;
            }
            let p = self.puncture_goal(cur, p);
            // Whether the whole move keeps the triangles around `a` as they
            // are; if so, a first try that lands on `p` need not ask again.
            let clear = self.mesh.can_move_vertex(a, p.extend(0.0));
            let cleared = !clear && self.clear_the_way(report, a, p);
            let mut moved = false;
            let active = self.active_nodes();
            for attempt in 1..=CLEAR_TRIES {
                let mut t = 1.0;
                for _ in 0..13 {
                    let target = cur.lerp(p, t);
                    if ((clear && target == p) || self.mesh.can_move_vertex(a, target.extend(0.0)))
                        && !restrictions::presses_on_restricted_edge(
                            &self.mesh,
                            a,
                            target.extend(0.0),
                            &active,
                        )
                        && (!self.params.guards
                            || remesh::move_keeps_shape(&self.mesh, a, target.extend(0.0)))
                    {
                        self.mesh.set_position(a, target.extend(0.0));
                        moved = true;
                        break;
                    }
                    t *= 0.5;
                }
                // With the guards, a flip that did not clear the way is
                // followed by the next one in front, in the same step: the
                // first may only turn the node toward the next link edge,
                // a cap at `a` until it is flipped too (0.002°/179.99° on
                // `grid:19x19` for one step).
                if moved
                    || !cleared
                    || !self.params.guards
                    || attempt == CLEAR_TRIES
                    || !self.clear_the_way(report, a, p)
                {
                    break;
                }
            }
            if !moved {
                // With the guards, a node held off the boundary (a triangle
                // there would go flat) exits through it from where it is.
                if self.params.guards && matches!(self.st().phase, Phase::Incising { .. }) {
                    let reach = BLOCKED_EXIT_REACH * self.scale_at(a);
                    self.predict_exit_within(report, a, dir, reach);
                    if self.cur_active().is_none() {
                        break;
                    }
                }
                // Blocked by a restricted edge or node in front: the incision
                // it separates this one from may be met (Figure 5.13).
                if self.annihilate(report, a, dir) {
                    break;
                }
                // A dent that cannot go deeper (a boundary node cannot always
                // move without inverting a triangle, §5.5) is fixed up early.
                if let Phase::Dent { entry, .. } = self.scalpels[self.cur].phase
                    && cur != entry
                {
                    self.entry_fix_up(report, a, entry);
                    if matches!(self.scalpels[self.cur].phase, Phase::Incising { .. }) {
                        continue;
                    }
                    // Past another part of the boundary, out of the mesh
                    // (across a corner): the dent is undone.
                    if !self.index.contains(&mut self.mesh, p) && self.undo_dent(report, a, entry) {
                        break;
                    }
                }
                // With the guards, a dent that cannot leave its entry point at
                // all (a thin triangle of the mesh's own against the boundary
                // there, which every move makes thinner) is given up once the
                // scalpel is `eps_entry` inside: the scalpel, in the mesh,
                // punctures it away from the entry (`resumes_inside`). On
                // `random:400` meshes such dents held 11 of 40 strokes at the
                // boundary while the scalpel crossed the mesh uncut. (A dent
                // that has left its entry is not undone so: moved back, its
                // node left slivers, 106 -> 295 steps past the per-step bound
                // in the fuzz.)
                if self.params.guards
                    && let Phase::Dent { entry, .. } = self.scalpels[self.cur].phase
                    && cur == entry
                    && (p - entry).length() > self.params.eps_entry * self.scale_at(a)
                    && self.index.contains(&mut self.mesh, p)
                    && self.undo_dent(report, a, entry)
                {
                    break;
                }
                report.push(CutEvent::Refused(Refusal::StepLimited));
                break;
            }
            submoves += 1;
            let reached = self.pos2(a);
            if let Phase::Incising { path, .. } | Phase::Puncture { path, .. } =
                &mut self.scalpels[self.cur].phase
            {
                path.push(reached);
            }
            self.remesh(report, dir);
            if submoves >= self.params.max_submoves && self.cur_active().is_some() {
                report.push(CutEvent::Refused(Refusal::StepLimited));
                break;
            }
        }
        if submoves > 1 {
            report.push(CutEvent::SubMoves(submoves));
        }
    }

    /// Where the active node at `cur` goes on its way to `p`: while a
    /// puncture has no entry node yet, no farther than a little past
    /// `eps_entry` from the entry point, so that the entry point stays in
    /// the active node's star for the fix-up (the node came from there in a
    /// straight line); then on to `p`.
    fn puncture_goal(&self, cur: DVec2, p: DVec2) -> DVec2 {
        let Phase::Puncture {
            entry,
            entry_node: None,
            ..
        } = self.st().phase
        else {
            return p;
        };
        let eps = self.params.eps_entry * self.scale.at_point(cur.extend(0.0));
        if (cur - entry).length() >= eps || (p - entry).length() <= 2.0 * eps {
            return p;
        }
        entry + (p - entry).normalize_or_zero() * (1.5 * eps)
    }

    /// With [`CutParams::guards`]: whether the scalpel, outside any
    /// incision of its own, at `p` inside the mesh, goes on cutting there
    /// with a puncture: its last exit's forbidden edges are cleared (it has
    /// left where the exit was predicted) and `p` is farther than
    /// [`remesh::SLIT_REACH`] h̄ from the latest incisions (not in a slit).
    fn resumes_inside(&mut self, p: DVec2) -> bool {
        if !self.params.guards || !self.st().forbidden.is_empty() || self.st().record.is_none() {
            return false;
        }
        // Inside the mesh first (a query of the entry index): a scalpel
        // outside it asks nothing more.
        if !self.index.contains(&mut self.mesh, p) {
            return false;
        }
        let reach = remesh::SLIT_REACH * self.scale.at_point(p.extend(0.0));
        let p3 = p.extend(0.0);
        !self
            .incisions
            .iter()
            .rev()
            .take(SLIT_RECORDS)
            .any(|r| match r.realized.as_slice() {
                [q] => (*q - p3).length() <= reach,
                line => metrics::point_polyline_distance(p3, line) <= reach,
            })
    }

    /// With [`CutParams::guards`]: whether the scalpel, entering at `x` on
    /// its way to `p`, runs along an incision already made (its own that
    /// ended, or another scalpel's): `x` and `p` within
    /// [`remesh::SLIT_REACH`] h̄ of it and the move within
    /// [`remesh::SLIT_ALONG_DEG`] of its direction there. It is in that cut, and
    /// cuts nothing: entered, it dented a side of the slit that it never got
    /// `eps_entry` away from, dragging the node along the boundary (down to
    /// 0.23° on a stroke that went back over a cut through `grid:19x19`). A
    /// scalpel that crosses the old cut, or goes on past its end, enters as
    /// before.
    fn runs_in_a_slit(&self, x: DVec2, p: DVec2) -> bool {
        if !self.params.guards || (p - x).length() == 0.0 {
            return false;
        }
        let reach = remesh::SLIT_REACH * self.scale.at_point(x.extend(0.0));
        let (x3, p3) = (x.extend(0.0), p.extend(0.0));
        let along = (p3 - x3).normalize();
        let cos_max = remesh::SLIT_ALONG_DEG.to_radians().cos();
        self.incisions.iter().rev().take(SLIT_RECORDS).any(|r| {
            let (Some((dx, _, _)), Some((dp, d, past_end))) = (
                remesh::nearest_piece(&r.realized, x3),
                remesh::nearest_piece(&r.realized, p3),
            ) else {
                return false;
            };
            // `p` alongside the cut, not past one of its ends: a scalpel
            // that goes on beyond where the cut ended (its own, having
            // crossed another incision) cuts on.
            !past_end && dx <= reach && dp <= reach && along.dot(d).abs() >= cos_max
        })
    }

    /// Whether the scalpel at `p` is back in the incision whose tip is the
    /// active node `a`: behind the tip (against the incision's direction
    /// there, the cut edges' far ends to `a`) and within
    /// [`remesh::SLIT_REACH`] local edge lengths of the realized incision.
    fn in_own_slit(&self, a: VertexId, p: DVec2) -> bool {
        let (Phase::Incising { .. }, Some(k)) = (&self.st().phase, self.st().record) else {
            return false;
        };
        let reach = remesh::SLIT_REACH * self.scale_at(a);
        remesh::in_own_slit(
            &self.mesh,
            a,
            &self.incisions[k].realized,
            p.extend(0.0),
            reach,
            0.0,
        )
    }

    /// With [`CutParams::guards`]: whether the scalpel at `p` is out of the
    /// mesh behind its incision's tip, having come there through its own
    /// slit (from `q` in the slit, [`Self::in_own_slit`], or already out
    /// that way: `was_out`): a stroke gone back over the cut and on out of
    /// the mesh, or a jump back to where it started. The tip waits
    /// ([`CutEvent::InSlit`]): the incision goes on from it if the scalpel
    /// comes back the same way, and ends where it is if the scalpel is
    /// lifted or comes into the mesh elsewhere ([`Self::back_through_slit`]).
    /// Dragged back toward `p` instead, the tip went back along its own cut
    /// edges (down to 0.08° on `grid:19x19`), and an incision ended there
    /// was entered again piece by piece as the scalpel came back along it.
    fn out_through_slit(&mut self, q: DVec2, p: DVec2, was_out: bool) -> bool {
        if !self.params.guards {
            return false;
        }
        let Phase::Incising { active: a, .. } = self.st().phase else {
            return false;
        };
        // Behind the tip, at any distance (the slit test without its reach).
        let behind = remesh::in_own_slit(
            &self.mesh,
            a,
            std::slice::from_ref(&self.mesh.position(a)),
            p.extend(0.0),
            f64::INFINITY,
            0.0,
        );
        behind && !self.index.contains(&mut self.mesh, p) && (was_out || self.in_own_slit(a, q))
    }

    /// With the scalpel out of the mesh through its slit (at `q`): whether
    /// its move to `p` comes back the same way, so that its tip still waits
    /// for it: to `p` out of the mesh behind the tip again, into the slit,
    /// or on through the tip (within [`remesh::SLIT_REACH`] local edge
    /// lengths of the move).
    fn back_through_slit(&mut self, q: DVec2, p: DVec2) -> bool {
        let Phase::Incising { active: a, .. } = self.st().phase else {
            return false;
        };
        let pa = self.pos2(a);
        let reach = remesh::SLIT_REACH * self.scale_at(a);
        self.out_through_slit(q, p, true)
            || self.in_own_slit(a, p)
            || geom::point_segment_distance(pa.extend(0.0), q.extend(0.0), p.extend(0.0)).0 <= reach
    }

    /// When the move toward `p` is blocked, clears the way (see
    /// [`remesh::clear_the_way`]): a thin triangle in front of the node would
    /// otherwise stop it.
    fn clear_the_way(&mut self, report: &mut StepReport, a: VertexId, p: DVec2) -> bool {
        let active = self.active_nodes();
        let forbidden = &self.scalpels[self.cur].forbidden;
        remesh::clear_the_way(report, &mut self.mesh, a, p, &Plane, |m, e| {
            !forbidden.contains(&e) && !separates_active(m, e, &active)
        })
    }

    /// Delaunay flips around `a`, none that joins two active nodes (§5.3.2).
    fn legalize_around(&mut self, report: &mut StepReport, a: VertexId) {
        let seeds = remesh::star_edges(&self.mesh, a);
        let active = self.active_nodes();
        let forbidden = &self.scalpels[self.cur].forbidden;
        let r = legalize(&mut self.mesh, seeds, |m, e| {
            forbidden.contains(&e) || separates_active(m, e, &active)
        });
        if r.flips > 0 {
            report.push(CutEvent::Flips(r.flips));
        }
    }

    fn remesh(&mut self, report: &mut StepReport, dir: DVec2) {
        let Some(a) = self.cur_active() else { return };
        self.legalize_around(report, a);
        self.remove_close_nodes(report, a);
        if self.annihilate(report, a, dir) {
            return;
        }
        let eps = self.params.eps_entry * self.scale_at(a);
        match self.scalpels[self.cur].phase {
            Phase::Dent { entry, .. } if (self.pos2(a) - entry).length() >= eps => {
                self.entry_fix_up(report, a, entry);
            }
            Phase::Puncture {
                entry,
                entry_node: None,
                ..
            } if (self.pos2(a) - entry).length() >= eps => {
                self.puncture_fix_up(report, a, entry);
            }
            Phase::Puncture {
                entry_node: Some(e),
                ..
            } => self.puncture_split(report, a, e),
            _ => {}
        }
        if matches!(self.scalpels[self.cur].phase, Phase::Incising { .. }) {
            for _ in 0..4 {
                if !self.incision_split(report, a) {
                    break;
                }
                self.legalize_around(report, a);
            }
        }
        // A puncture not yet opened has no boundary at its tip to exit
        // through: it becomes an incision first.
        if !matches!(self.scalpels[self.cur].phase, Phase::Puncture { .. }) {
            self.predict_exit(report, a, dir);
        }
    }

    fn remove_close_nodes(&mut self, report: &mut StepReport, a: VertexId) {
        let mut tried: Vec<VertexId> = Vec::new();
        let active = self.active_nodes();
        // A puncture's entry node stays: the incision starts there.
        let keep = match self.st().phase {
            Phase::Puncture { entry_node, .. } => entry_node,
            _ => None,
        };
        for _ in 0..8 {
            let candidate = self.mesh.neighbours(a).find(|&n| {
                !tried.contains(&n)
                    && Some(n) != keep
                    && !self.mesh.is_boundary_vertex(n)
                    && self.too_close(a, n)
                    && !separates_from_other(&self.mesh, n, a, &active)
            });
            let Some(n) = candidate else { break };
            tried.push(n);
            let at = self.mesh.position(n);
            let forbidden = &self.scalpels[self.cur].forbidden;
            if self
                .mesh
                .remove_vertex(n, |m, e| {
                    forbidden.contains(&e) || separates_active(m, e, &active)
                })
                .is_ok()
            {
                report.push(CutEvent::NodeRemoved { at });
                self.legalize_around(report, a);
            }
        }
    }

    /// Figure 5.6: nodes are added at the entry point and the dent becomes an
    /// incision.
    fn entry_fix_up(&mut self, report: &mut StepReport, a: VertexId, entry: DVec2) {
        if remesh::fix_up_dent(
            report,
            &mut self.mesh,
            a,
            entry.extend(0.0),
            self.params.boundary_slide.is_some(),
        )
        .is_none()
        {
            return;
        }
        let here = self.pos2(a);
        let mut path: Vec<DVec2> = self.record().scalpel.iter().map(|p| p.truncate()).collect();
        path[0] = entry;
        if path.last() != Some(&here) {
            path.push(here);
        }
        self.scalpels[self.cur].phase = Phase::Incising { active: a, path };
        self.legalize_around(report, a);
    }

    /// Figure 5.5: the incision split. Returns whether a split was made.
    fn incision_split(&mut self, report: &mut StepReport, a: VertexId) -> bool {
        let Some(quad) = remesh::cut_quad(&self.mesh, a) else {
            return false;
        };
        let pa = self.pos2(a);
        let c = (self.pos2(quad.c1) + self.pos2(quad.c2)) * 0.5;
        let (p1, p2) = (self.pos2(quad.o1), self.pos2(quad.o2));
        let legal = geom::is_delaunay_edge_2d(pa, c, p1, p2);
        let bend = if legal {
            let mut bound = self.scalpels[self.cur].bend_bound.take();
            let found = match &self.scalpels[self.cur].phase {
                Phase::Incising { path, .. } => self.bend(path, c, a, &mut bound),
                _ => None,
            };
            self.scalpels[self.cur].bend_bound = bound;
            found
        } else {
            None
        };
        let Phase::Incising { path, .. } = &self.scalpels[self.cur].phase else {
            return false;
        };
        if legal && bend.is_none() {
            return false;
        }
        let mut hit: Option<(usize, DVec2)> = bend.map(|i| (i, path[i]));
        if !legal {
            for (i, w) in path.windows(2).enumerate() {
                if let Some((_, x)) = segment_crossing(w[0], w[1], p1, p2) {
                    hit = Some((i, x));
                    break;
                }
            }
        }
        let Some((mut seg, mut x)) =
            hit.or_else(|| segment_crossing(c, pa, p1, p2).map(|(_, x)| (0, x)))
        else {
            return false;
        };
        if !legal && let Some(gap) = self.params.bend_tolerance.map(|_| 0.5 * self.scale_at(a)) {
            // Our addition: a split this close behind the last incision node
            // would leave a short incision edge and thin triangles on it; the
            // nodes go a little farther along the path, if it is long enough.
            if (x - c).length() < gap
                && (pa - c).length() > 2.0 * gap
                && let Some(i) = path.iter().position(|p| (*p - c).length() >= gap)
                && i + 1 < path.len()
            {
                seg = i;
                x = path[i];
            }
        }
        let normal = (c - pa).perp().normalize_or_zero();
        let delta = self.params.split_dilation * self.scale_at(a);
        // A bend far off the cut edges may not fit (the split would invert a
        // triangle): then the node goes halfway back toward the cut edges,
        // up to three times, so the incision follows the path as far as it
        // can.
        let on_chord = {
            let d = pa - c;
            c + d * ((x - c).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0)
        };
        let dilated = |y: DVec2| {
            [
                (y + normal * delta).extend(0.0),
                (y - normal * delta).extend(0.0),
            ]
        };
        let split = if self.params.guards {
            // Ours: the split goes where its triangles keep their shape.
            let candidates = (0..4)
                .map(|k| on_chord + (x - on_chord) * 0.5f64.powi(k))
                .chain([on_chord]);
            let best =
                remesh::shapely_split(&self.mesh, &quad, a, candidates.map(|y| (y, dilated(y))));
            best.and_then(|y| {
                remesh::split_cut_edges(report, &mut self.mesh, &quad, dilated(y), y.extend(0.0))
                    .map(|_| y)
            })
        } else {
            let tries = if bend.is_some() { 4 } else { 1 };
            (0..tries)
                .map(|k| on_chord + (x - on_chord) * 0.5f64.powi(k))
                .find(|&y| {
                    remesh::split_cut_edges(
                        report,
                        &mut self.mesh,
                        &quad,
                        dilated(y),
                        y.extend(0.0),
                    )
                    .is_some()
                })
        };
        let Some(y) = split else {
            return false;
        };
        x = y;
        if let Phase::Incising { path, .. } = &mut self.scalpels[self.cur].phase {
            let mut rest = vec![x];
            rest.extend_from_slice(&path[seg + 1..]);
            *path = rest;
        }
        self.record().realized.push(x.extend(0.0));
        true
    }

    /// Following the path (our addition, [`CutParams::bend_tolerance`]): the
    /// index of the point of the stored `path` that strays most from the
    /// incision's last straight piece, from `c` to the active node `a`, when
    /// it strays more than the tolerance and lies `eps_edge` from both ends.
    fn bend(
        &self,
        path: &[DVec2],
        c: DVec2,
        a: VertexId,
        bound: &mut Option<BendBound>,
    ) -> Option<usize> {
        let tol = self.params.bend_tolerance? * self.scale_at(a);
        let eps = self.params.eps_edge * self.scale_at(a);
        let pa = self.pos2(a);
        let inner = path.len().saturating_sub(2);
        if inner == 0 {
            *bound = None;
            return None;
        }
        // Nothing strays farther than the bound: no bend, nothing measured
        // but the points added since.
        if within_bend_bound(bound, path, c, pa, tol) {
            return None;
        }
        // A new bound, from every point (where the path is short enough):
        // within the tolerance, no probe can be beyond it.
        *bound = new_bend_bound(path, c, pa);
        if bound.is_some_and(|b| b.bound <= tol) {
            return None;
        }
        let (c3, pa3) = (c.extend(0.0), pa.extend(0.0));
        let dist2 = |p: DVec2| geom::point_segment_distance_squared(p.extend(0.0), c3, pa3).0;
        // The path is sampled far more finely than the tolerance: at most
        // BEND_PROBES of its inner points are measured, evenly spread, so a
        // step costs the same however long the path since the last node.
        let stride = inner.div_ceil(BEND_PROBES).max(1);
        // Compared squared: one square root, not one for each probe (the
        // probes were a tenth of the planar step).
        let (mut far2, mut i) = (f64::NEG_INFINITY, 0);
        for k in (1..=inner).step_by(stride) {
            let d2 = dist2(path[k]);
            // `>=`: the last of equally far probes, as before.
            if d2 >= far2 {
                (far2, i) = (d2, k);
            }
        }
        let x = path[i];
        (far2.sqrt() > tol && (x - c).length() >= eps && (x - pa).length() >= eps).then_some(i)
    }

    /// Figure 5.7: exit prediction, dissection and contraction.
    fn predict_exit(&mut self, report: &mut StepReport, a: VertexId, dir: DVec2) {
        let reach = self.params.eps_exit * self.scale_at(a);
        self.predict_exit_within(report, a, dir, reach);
    }

    /// [`Self::predict_exit`] with the extrapolation reaching `reach`.
    fn predict_exit_within(
        &mut self,
        report: &mut StepReport,
        a: VertexId,
        dir: DVec2,
        reach: f64,
    ) {
        let d = dir.normalize_or_zero();
        if d == DVec2::ZERO {
            return;
        }
        let pa = self.pos2(a);
        let ray_end = pa + d * reach;
        let Some((l, y)) = remesh::exit_crossing(
            &self.mesh,
            a,
            &Plane,
            pa,
            ray_end,
            &self.scalpels[self.cur].forbidden,
            self.params.guards,
        ) else {
            return;
        };
        let slide = self.params.boundary_slide.map(|f| f * self.scale_at(a));
        let near =
            remesh::ExitRules::near_exit(self.params.guards, &mut self.index, &mut self.mesh, l, y);
        let rules = remesh::ExitRules::new(slide, &near);
        let Some((z, forbidden)) =
            remesh::exit_through(report, &mut self.mesh, a, l, y, reach, rules)
        else {
            return;
        };
        self.scalpels[self.cur].forbidden = forbidden;
        self.scalpels[self.cur].forbidden_at = Some(self.pos2(z));
        let at = self.pos2(z);
        let rec = self.record();
        rec.realized.push(at.extend(0.0));
        rec.scalpel.push(y);
        rec.finished = true;
        self.scalpels[self.cur].phase = Phase::Outside;
        report.push(CutEvent::Finished);
    }

    fn end_contact(&mut self, report: &mut StepReport) {
        match std::mem::replace(&mut self.scalpels[self.cur].phase, Phase::Outside) {
            Phase::Outside => {}
            Phase::Dent { active, .. } => {
                report.push(CutEvent::DentLeft { node: active });
                let rec = self.record();
                rec.finished = true;
                report.push(CutEvent::Finished);
            }
            Phase::Puncture {
                active,
                entry_node,
                entry,
                ..
            } => {
                // Ours: a puncture fixed up (its node `eps_entry` from the
                // entry) is an incision from the entry to the active node,
                // though its constrained edge never failed the empty-circle
                // test (on a coarse mesh, a crate's two-triangle lid, it
                // never does): opened as §5.3.2 opens it, at its midpoint,
                // when it is long enough and opens into sound triangles.
                // Left as a dent, the scalpel's cut vanished.
                if let Some(e) = entry_node
                    && self.params.guards
                    && let Some(x) =
                        remesh::opens_at_end(&self.mesh, e, active, self.scale_at(active))
                    && remesh::open_puncture(report, &mut self.mesh, e, active, x, |_, _| {})
                        .is_some()
                {
                    let pa = self.mesh.position(active);
                    let rec = self.record();
                    rec.realized = vec![entry.extend(0.0), x, pa];
                    rec.finished = true;
                    report.push(CutEvent::Finished);
                    return;
                }
                remesh::free_entry_edge(&mut self.mesh, active, entry_node);
                report.push(CutEvent::DentLeft { node: active });
                let rec = self.record();
                rec.finished = true;
                report.push(CutEvent::Finished);
            }
            Phase::Incising { active, .. } => {
                let at = self.mesh.position(active);
                let rec = self.record();
                rec.realized.push(at);
                rec.finished = true;
                report.push(CutEvent::Finished);
            }
        }
    }

    /// [`CutEvent::DentUndone`]: the dented node `a` goes back to its entry
    /// point when no triangle inverts or becomes degenerate there, and the
    /// scalpel is outside. Returns whether it did.
    fn undo_dent(&mut self, report: &mut StepReport, a: VertexId, entry: DVec2) -> bool {
        if !self.mesh.can_move_vertex(a, entry.extend(0.0)) {
            return false;
        }
        self.mesh.set_position(a, entry.extend(0.0));
        self.scalpels[self.cur].phase = Phase::Outside;
        report.push(CutEvent::DentUndone { node: a });
        let rec = self.record();
        rec.finished = true;
        report.push(CutEvent::Finished);
        self.legalize_around(report, a);
        true
    }

    /// Relaxation behind the scalpel ([`relax`], our addition): the nodes
    /// this step's incisions left (and the active nodes it ended) wait until
    /// no active node is next to them; then the free nodes around them are
    /// moved to better their triangles, each followed by Delaunay flips.
    fn relax_behind(&mut self, report: &mut StepReport, before: &[VertexId]) {
        relax::relax_behind(self, report, before, None);
    }

    /// Figure 5.13 in the plane ([`annihilation::annihilate`]): an incision
    /// that meets another head-on becomes one cut with it, and both end.
    /// Returns whether it did.
    fn annihilate(&mut self, report: &mut StepReport, a: VertexId, dir: DVec2) -> bool {
        if !matches!(self.st().phase, Phase::Incising { .. }) {
            return false;
        }
        let others: Vec<(usize, VertexId)> = (0..self.scalpels.len())
            .filter(|&k| k != self.cur)
            .filter_map(|k| match self.scalpels[k].phase {
                Phase::Incising { active, .. } => Some((k, active)),
                _ => None,
            })
            .collect();
        if others.is_empty() {
            return false;
        }
        let Some(met) = annihilation::annihilate(
            report,
            &mut self.mesh,
            &self.params,
            &self.scale,
            (self.cur, a),
            dir.extend(0.0),
            &Plane,
            &others,
            None,
        ) else {
            return false;
        };
        for (k, node) in met.ended {
            // Forbidden until the scalpel is 2 eps_exit from where it is now
            // (not from the meeting point, which may be farther, nor from its
            // active node, which a blocked scalpel may have left behind:
            // either would let it in again at once).
            let node_at = self.pos2(node);
            let st = &mut self.scalpels[k];
            let was = st.at.unwrap_or(node_at);
            st.phase = Phase::Outside;
            st.forbidden = met.forbidden.clone();
            st.forbidden_at = Some(was);
            if let Some(r) = st.record.take() {
                self.incisions[r].realized.push(met.at);
                self.incisions[r].finished = true;
            }
            report.push(CutEvent::Finished);
        }
        true
    }

    fn check(&self) {
        super::check_mesh(&self.mesh);
    }

    /// Moves `scalpel` to `p` (see [`Cutter::move_scalpel`]): its incision
    /// follows it, and it enters the mesh where its path crosses the
    /// boundary, unless the edge it crosses is next to another scalpel's
    /// active node (§5.3.2). Other scalpels' incisions stay as they are.
    pub fn move_scalpel_of(&mut self, scalpel: ScalpelId, p: DVec2) -> StepReport {
        self.cur = self.slot(scalpel);
        let before = self.active_nodes();
        let mut report = self.move_scalpel_inner(p);
        self.relax_behind(&mut report, &before);
        self.index.sync_if_long(&mut self.mesh);
        self.check();
        report
    }

    fn move_scalpel_inner(&mut self, p: DVec2) -> StepReport {
        let mut report = StepReport::default();
        if !p.is_finite() {
            report.push(CutEvent::Refused(Refusal::NotFinite));
            report.active = self.cur_active();
            return report;
        }
        let Some(q) = self.st_mut().at.replace(p) else {
            // The scalpel went down: inside the mesh, it punctures it.
            if self.st().phase == Phase::Outside && self.puncture(&mut report, p) {
                self.drive(&mut report, p, DVec2::ZERO);
            }
            report.active = self.cur_active();
            return report;
        };
        // The forbidden edges are cleared once the scalpel is 2 eps_exit from
        // the exit at both ends of a move: a move away from a predicted exit
        // starts inside the wound, and may cross the line of a cut edge just
        // before the exit as it leaves (it entered there, and dragged the
        // node it entered at out of the mesh, before this).
        let clear = self.st().forbidden_at.map_or(0.0, |at| {
            2.0 * self.params.eps_exit * self.scale.at_point(at.extend(0.0))
        });
        let st = self.st_mut();
        if let Some(at) = st.forbidden_at
            && (p - at).length() > clear
            && (q - at).length() > clear
        {
            st.forbidden.clear();
            st.forbidden_at = None;
        }
        let dir = p - q;
        report.dent = matches!(self.st().phase, Phase::Dent { .. });
        if let Phase::Dent { through, .. } = &self.st().phase
            && orient2d(through[0], through[1], p) > 0.0
        {
            // Retracting across the boundary entered: the dent stays.
            self.end_contact(&mut report);
        }
        let was_out_of_slit = std::mem::take(&mut self.st_mut().out_of_slit);
        if was_out_of_slit && !self.back_through_slit(q, p) {
            // Out through its slit and back into the mesh elsewhere: the
            // incision ended where the scalpel left it.
            report.push(CutEvent::Withdrawn);
            self.end_contact(&mut report);
        }
        if self.st().phase == Phase::Outside {
            self.index.sync(&mut self.mesh);
            let forbidden = &self.scalpels[self.cur].forbidden;
            if let Some((h, x, _)) = self
                .index
                .find_entry(&self.mesh, q, p, |h| forbidden.contains(&h.edge()))
            {
                let others = self.other_active_nodes();
                if restrictions::edge_touches_active(&self.mesh, h.edge(), &others) {
                    report.push(CutEvent::Refused(Refusal::AlreadyActive));
                } else if self.runs_in_a_slit(x, p) {
                    report.push(CutEvent::InSlit);
                } else if self.enter(&mut report, h, x) {
                    self.drive(&mut report, p, dir);
                }
            } else if self.resumes_inside(p) && self.puncture(&mut report, p) {
                self.drive(&mut report, p, dir);
            }
        } else if self.out_through_slit(q, p, was_out_of_slit) {
            self.st_mut().out_of_slit = true;
            report.push(CutEvent::InSlit);
        } else {
            self.drive(&mut report, p, dir);
        }
        if let (Phase::Dent { .. } | Phase::Incising { .. }, Some(r)) =
            (&self.st().phase, self.st().record)
            && !self.st().out_of_slit
            && self.incisions[r].scalpel.last() != Some(&p.extend(0.0))
        {
            self.incisions[r].scalpel.push(p.extend(0.0));
        }
        report.dent |= matches!(self.st().phase, Phase::Dent { .. });
        report.active = self.cur_active();
        report
    }

    /// Lifts `scalpel`: its incision ends where it is.
    pub fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        self.cur = self.slot(scalpel);
        let before = self.active_nodes();
        let mut report = StepReport::default();
        self.end_contact(&mut report);
        let st = self.st_mut();
        st.at = None;
        st.forbidden.clear();
        st.forbidden_at = None;
        st.out_of_slit = false;
        self.relax_behind(&mut report, &before);
        self.index.sync_if_long(&mut self.mesh);
        self.check();
        report
    }

    /// Whether `scalpel` has an incision (or a dent) in progress.
    pub fn holds_contact_of(&self, scalpel: ScalpelId) -> bool {
        self.active_node_of(scalpel).is_some()
    }
}

relax::impl_relaxing!(DelaunayCutter);

impl Cutter for DelaunayCutter {
    fn move_scalpel(&mut self, p: DVec2) -> StepReport {
        self.move_scalpel_of(ScalpelId::DEFAULT, p)
    }

    fn lift(&mut self) -> StepReport {
        self.lift_scalpel(ScalpelId::DEFAULT)
    }

    fn several_scalpels(&self) -> bool {
        true
    }

    fn move_scalpel_of(&mut self, scalpel: ScalpelId, p: DVec2) -> StepReport {
        DelaunayCutter::move_scalpel_of(self, scalpel, p)
    }

    fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        DelaunayCutter::lift_scalpel(self, scalpel)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bend_bound_never_hides_a_point_farther_than_the_tolerance() {
        // A wandering path from c, the active node at its end and then a
        // little beyond: whenever the bound says the path stays within the
        // tolerance, every point of it does; when it cannot, a new one is
        // measured, as the bend test does.
        let mut rng = crate::mesh::generate::SplitMix64(7);
        let tol = 0.25;
        let (mut spared, mut renewed) = (0, 0);
        for _ in 0..200 {
            let c = DVec2::new(rng.next_f64(), rng.next_f64());
            let mut path = vec![c];
            let mut bound = None;
            let heading = DVec2::from_angle(6.3 * rng.next_f64());
            for _ in 0..120 {
                let last = *path.last().unwrap();
                let wobble = DVec2::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5);
                path.push(last + heading * 0.01 + wobble * 0.01);
                let pa = *path.last().unwrap() + wobble * 0.003;
                let far = path
                    .iter()
                    .map(|&p| from_chord(p, c, pa))
                    .fold(0.0, f64::max);
                if within_bend_bound(&mut bound, &path, c, pa, tol) {
                    assert!(far <= tol, "{far}");
                    assert!(bound.unwrap().bound >= far - 1e-12);
                    spared += 1;
                } else {
                    bound = new_bend_bound(&path, c, pa);
                    if let Some(b) = bound {
                        assert!((b.bound - far).abs() < 1e-12);
                    }
                    renewed += 1;
                }
            }
        }
        // Both happen: the bound saves most steps, and does not hold forever.
        assert!(spared > renewed && renewed > 200, "{spared} / {renewed}");
    }
}
