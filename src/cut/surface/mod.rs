//! The Delaunay cutter on curved surfaces with a line scalpel (§5.3).
//!
//! The cutter and its mechanisms are described on [`SurfaceCutter`].
mod annihilation;
mod blade;
mod branch;
mod chart;
mod entry;
mod exit;
mod follow;
mod remeshing;
mod split;

pub use crate::cut::restrictions::active_nodes_touch;
pub use blade::Blade;
pub(crate) use blade::{Contact, strikes_exposed_edge, tip_goes_through};

use super::incision::{IncisionId, IncisionRecord, ScalpelId};
use super::report::{CutEvent, Refusal, StepReport};
use super::{CutParams, EntryIndex};
use crate::mesh::reference::ReferenceSurface;
use crate::mesh::{EdgeId, SurfaceMesh, VertexId, metrics};
use glam::{DVec2, DVec3};

/// A point of the stored scalpel path on the surface, with its texture
/// coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Where the active node was.
    pub at: DVec3,
    /// The texture coordinate there.
    pub uv: DVec2,
}

/// Where an incision is in its cycle.
#[derive(Clone, Debug, PartialEq)]
pub enum SurfacePhase {
    /// Not cutting (an incision that has ended).
    Outside,
    /// Entered through a boundary edge; the active node dents the boundary
    /// until the entry fix-up (Figure 5.6).
    Dent {
        /// The active node.
        active: VertexId,
        /// The entry point.
        entry: PathPoint,
    },
    /// Entered with the tip through the surface (§5.3.2). Until the active
    /// node is `eps_entry` from the entry point, `entry_node` is `None`; then a
    /// node is put there, joined to the active node by a constrained (locked)
    /// edge until the first incision split opens it.
    Puncture {
        /// The active node.
        active: VertexId,
        /// The entry point.
        entry: PathPoint,
        /// The node at the entry point, once inserted.
        entry_node: Option<VertexId>,
        /// The scalpel path since the entry.
        path: Vec<PathPoint>,
    },
    /// An incision with the active node at its tip.
    Incising {
        /// The active node.
        active: VertexId,
        /// The scalpel path since the last node of the incision.
        path: Vec<PathPoint>,
    },
}

impl SurfacePhase {
    /// The active node, if any.
    pub fn active_node(&self) -> Option<VertexId> {
        match self {
            SurfacePhase::Outside => None,
            SurfacePhase::Dent { active, .. }
            | SurfacePhase::Puncture { active, .. }
            | SurfacePhase::Incising { active, .. } => Some(*active),
        }
    }

    /// Whether the incision is still before its entry fix-up.
    pub fn is_entering(&self) -> bool {
        matches!(
            self,
            SurfacePhase::Dent { .. } | SurfacePhase::Puncture { .. }
        )
    }
}

/// An incision in progress (§5.3.2): its record's number, the scalpel that
/// owns it, and its phase (which holds its active node and stored path).
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveIncision {
    /// Its record in [`SurfaceCutter::incisions`].
    pub id: IncisionId,
    /// The scalpel cutting it.
    pub owner: ScalpelId,
    /// Where it is in its cycle.
    pub phase: SurfacePhase,
    /// An active node the incision was snapped onto: it stays where it is and
    /// the incision continues from it with a new active node.
    pinned: Option<VertexId>,
    /// The node the active node last snapped to, until the next split: no
    /// split goes right before it (our addition, issue 11).
    snapped: Option<VertexId>,
}

/// What the cutter keeps of one scalpel between its calls.
#[derive(Clone, Debug)]
struct ScalpelState {
    id: ScalpelId,
    /// Its last position.
    blade: Option<Blade>,
    /// The forbidden edges of its exits, each exit's with where it was:
    /// they are cleared once the blade is `2 eps_exit` from it at both ends
    /// of a move.
    exits: Vec<(DVec3, Vec<EdgeId>)>,
    /// All of them.
    forbidden: Vec<EdgeId>,
}

impl ScalpelState {
    /// Keeps the forbidden edges of the exits `keep` accepts.
    fn keep_exits(&mut self, keep: impl Fn(DVec3) -> bool) {
        let before = self.exits.len();
        self.exits.retain(|(at, _)| keep(*at));
        if self.exits.len() != before {
            self.forbidden = self
                .exits
                .iter()
                .flat_map(|(_, e)| e.iter().copied())
                .collect();
        }
    }

    /// Adds the forbidden edges of an exit at `at`.
    fn add_exit(&mut self, at: DVec3, edges: Vec<EdgeId>) {
        self.forbidden.extend_from_slice(&edges);
        self.exits.push((at, edges));
    }
}

/// The Delaunay cutter on curved surfaces with a line scalpel (§5.3).
///
/// The scalpel is a [`Blade`], the segment from its head `h` to its tip `t`;
/// between two samples both ends move at constant velocity (§5.3). A blade
/// may meet the surface in several places, and several scalpels may cut one
/// surface, so the cutter holds a set of **incisions** in progress
/// ([`ActiveIncision`]), each with its own active node, phase, stored path
/// and owner (§5.3.2). One file of `src/cut/surface/` a step of the method:
///
/// * `entry.rs` (Figure 5.12), whichever happens first along the move (ties in
///   this order): the blade's sweep crosses a **boundary edge** (Equation 5.1,
///   [`sweep_edge`](crate::geom::sweep::sweep_edge)), handled as in 2D
///   (Figure 5.6: snap or insert a node, dent, entry fix-up); or the **tip
///   enters through the surface**: a new active node is put where the tip's
///   path pierces a triangle (on the triangle's edge, or an interior node
///   within `eps_entry`, when the tip lands there), and once it is
///   `eps_entry` from the entry point a node is inserted at the entry point,
///   joined to the active node by a **constrained edge** that becomes a real
///   incision at the first incision split (§5.3.2). While a scalpel cuts, a
///   sweep that meets the surface away from its incisions (a blade through
///   both legs of a fold) starts another incision there; a blade that is
///   already through the surface at its first sample starts one wherever it
///   meets it, as a tip entry would. Third, the **middle of the blade
///   strikes an exposed interior edge** (a ridge, the apex of a fold): one
///   active node is put in the edge, and on the next move the cut branches.
/// * `follow.rs`: **each move** is cut into sub-moves no longer than the
///   paper's `d_max` (`blade.rs`, Figure 5.11: the smallest distance between
///   the blade's line and the lines of the edges opposite an active node), so
///   that the new blade meets the **active triangles**; each active node is
///   moved to where it meets them (the one nearest the active node if several
///   do), with step-size control as in 2D. **Withdrawal**: when the blade no
///   longer meets the surface around an active node (it was pulled out), that
///   incision ends there.
/// * `remeshing.rs`: as in 2D (the shared `cut/remesh.rs`
///   mechanisms), each 2D decision taken in the tangent plane of the active
///   node (`chart.rs`): flips by the empty-circle criterion on the unfolded pair
///   of triangles (`is_delaunay`), never a topologically impossible flip
///   (Figure 5.9, refused by [`SurfaceMesh::can_flip`]) nor one that moves
///   the surface by more than `flip_deviation` from the `reference.rs`
///   surface; removal of close nodes by ear flipping (Figure 5.10).
/// * `split.rs`: the incision split (Figure 5.5) where the stored path is
///   closest to the line through the nodes opposite the cut edges. Ours
///   (`CutParams::split_angle_deg`) waits while the two triangles on the cut
///   edges keep their angles opposite them under it (120° by default), even
///   where the empty-circle test fails.
/// * `exit.rs`: exit prediction at the boundary (Figure 5.7).
/// * `cut/restrictions.rs` (§5.3.2): every triangle is incident with at most one
///   active node: an entry into an active edge or triangle is refused, nodes
///   that separate active nodes are not removed, edges that separate two
///   active nodes are not flipped.
///
/// * `annihilation.rs` (Figure 5.13): an active node that comes within
///   `eps_edge` of a node (or an edge) separating it from another active node
///   joins the incisions through it: they become one cut and end.
///
/// * `branch.rs` (Figures 5.14, 5.18): a blade that meets several of the
///   active triangles of one incision splits it: a node at each meeting
///   point, the edges from the old active node to them dissected, the old
///   incision ended and one new incision per node.
///
/// New nodes get texture coordinates interpolated from the triangle or the
/// stored path they come from; the active node's follow it across the
/// triangles it moves through; nodes duplicated by a dissection keep theirs.
#[derive(Clone, Debug)]
pub struct SurfaceCutter {
    mesh: SurfaceMesh,
    params: CutParams,
    /// The length the thresholds are fractions of.
    scale: crate::cut::remesh::Scale,
    /// Every incision made, in the order they started.
    incisions: Vec<IncisionRecord>,
    /// The incisions in progress.
    active: Vec<ActiveIncision>,
    scalpels: Vec<ScalpelState>,
    /// The incision being worked on (in `active`) and the scalpel being moved
    /// (in `scalpels`), while a call runs.
    cur: usize,
    sc: usize,
    index: EntryIndex,
    reference: std::sync::Arc<ReferenceSurface>,
    /// Nodes the incisions left, whose surroundings are relaxed once no
    /// active node is next to them ([`crate::cut::relax`]).
    behind: crate::cut::relax::Behind,
}

const OUTSIDE: SurfacePhase = SurfacePhase::Outside;

/// Contacts this close in time (a fraction of the move) happen at once.
const SAME_TIME: f64 = 1e-9;

impl SurfaceCutter {
    /// A cutter owning `mesh`, with thresholds from `params` measured against
    /// the mesh's mean edge length h̄.
    pub fn new(mesh: SurfaceMesh, params: CutParams) -> Self {
        let h_mean = metrics::mean_edge_length(&mesh);
        let mut mesh = mesh;
        mesh.reserve(2048, 6144, 4096);
        let index = EntryIndex::new(&mut mesh, 0.1 * h_mean);
        let reference = std::sync::Arc::new(ReferenceSurface::new(&mesh, h_mean));
        Self {
            scale: crate::cut::remesh::Scale::new(&params, h_mean, &reference),
            reference,
            mesh,
            params,
            incisions: Vec::new(),
            active: Vec::new(),
            scalpels: Vec::new(),
            cur: 0,
            sc: 0,
            index,
            behind: crate::cut::relax::Behind::default(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &CutParams {
        &self.params
    }

    /// The mean edge length h̄ of the starting mesh.
    pub fn mean_edge_length(&self) -> f64 {
        self.scale.h_mean
    }

    /// Where the first incision in progress of the default scalpel is in its
    /// cycle ([`SurfacePhase::Outside`] when it cuts none).
    pub fn phase(&self) -> &SurfacePhase {
        self.active
            .iter()
            .find(|i| i.owner == ScalpelId::DEFAULT)
            .map_or(&OUTSIDE, |i| &i.phase)
    }

    /// The active node of the default scalpel's first incision in progress.
    pub fn active_node(&self) -> Option<VertexId> {
        self.active_node_of(ScalpelId::DEFAULT)
    }

    /// The active node of `scalpel`'s first incision in progress.
    pub fn active_node_of(&self, scalpel: ScalpelId) -> Option<VertexId> {
        self.active
            .iter()
            .find(|i| i.owner == scalpel)
            .and_then(|i| i.phase.active_node())
    }

    /// The incisions in progress, of every scalpel, in the order they started.
    pub fn active_incisions(&self) -> &[ActiveIncision] {
        &self.active
    }

    /// The active nodes of every incision in progress.
    pub fn active_nodes(&self) -> Vec<VertexId> {
        self.active
            .iter()
            .filter_map(|i| i.phase.active_node())
            .collect()
    }

    /// The last blade position the default scalpel was given.
    pub fn blade(&self) -> Option<Blade> {
        self.scalpel(ScalpelId::DEFAULT).and_then(|s| s.blade)
    }

    /// The mesh as cut so far.
    pub fn mesh(&self) -> &SurfaceMesh {
        &self.mesh
    }

    /// The surface before cutting (what the cut is kept close to, and where
    /// the local edge length is measured).
    pub fn reference(&self) -> &ReferenceSurface {
        &self.reference
    }

    /// See [`super::BladeCutter::take_mirror_changes`].
    pub fn take_mirror_changes(&mut self) -> Vec<crate::mesh::FaceId> {
        super::mirror_changes(&mut self.mesh)
    }

    /// Every incision made so far, of every scalpel, in the order they
    /// started.
    pub fn incisions(&self) -> &[IncisionRecord] {
        &self.incisions
    }

    /// The forbidden edges of the default scalpel (boundary edges made by its
    /// last exit).
    pub fn forbidden_edges(&self) -> &[EdgeId] {
        self.forbidden_edges_of(ScalpelId::DEFAULT)
    }

    /// The forbidden edges of `scalpel`.
    pub fn forbidden_edges_of(&self, scalpel: ScalpelId) -> &[EdgeId] {
        self.scalpel(scalpel).map_or(&[], |s| &s.forbidden)
    }

    /// Whether the cutter still follows `scalpel`: it has an incision in
    /// progress, or the forbidden edges of its exit are not cleared yet.
    pub fn holds_contact_of(&self, scalpel: ScalpelId) -> bool {
        self.active.iter().any(|i| i.owner == scalpel)
            || !self.forbidden_edges_of(scalpel).is_empty()
    }

    /// Reserves room for about `triangles` more triangles (see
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

    /// Whether a blade moving from `from` to `to` would enter the mesh (by
    /// the rules of [`SurfaceCutter::move_blade`]; the cut is not changed).
    pub fn enters(&mut self, from: Blade, to: Blade) -> bool {
        self.index.sync(&mut self.mesh);
        self.first_contact(from, to).is_some()
    }

    /// Whether `blade`, where it stands, goes through the mesh (a blade in
    /// the skin); the cut is not changed.
    pub fn touches(&mut self, blade: Blade) -> bool {
        blade.head.is_finite() && blade.tip.is_finite() && !self.blade_through(blade).is_empty()
    }

    /// Moves the default scalpel's blade to `blade` (§5.3); see
    /// [`SurfaceCutter`].
    pub fn move_blade(&mut self, blade: Blade) -> StepReport {
        self.move_blade_of(ScalpelId::DEFAULT, blade)
    }

    /// Lifts the default scalpel: its incisions end where they are.
    pub fn lift(&mut self) -> StepReport {
        self.lift_scalpel(ScalpelId::DEFAULT)
    }

    /// Moves `scalpel`'s blade to `blade`: its incisions follow it, and where
    /// its sweep meets the surface away from them, new incisions start. Other
    /// scalpels' incisions stay as they are.
    pub fn move_blade_of(&mut self, scalpel: ScalpelId, blade: Blade) -> StepReport {
        let before = self.active_nodes();
        let report = self.move_blade_inner(scalpel, blade);
        self.end_step(report, scalpel, &before)
    }

    fn move_blade_inner(&mut self, scalpel: ScalpelId, blade: Blade) -> StepReport {
        let mut report = StepReport::default();
        self.sc = self.scalpel_slot(scalpel);
        if !blade.is_finite() {
            report.push(CutEvent::Refused(Refusal::NotFinite));
            report.active = self.active_node_of(scalpel);
            return report;
        }
        let Some(prev) = self.scalpels[self.sc].blade.replace(blade) else {
            self.start_inside(&mut report, blade);
            report.dent = self
                .mine()
                .iter()
                .any(|&k| self.active[k].phase.is_entering());
            return report;
        };
        // An exit's forbidden edges go once the blade is 2 eps_exit from it at
        // both ends of a move (as in the plane: a move away from a predicted
        // exit starts inside the wound).
        let scale = &self.scale;
        let eps_exit = self.params.eps_exit;
        self.scalpels[self.sc].keep_exits(|at| {
            let clear = 2.0 * eps_exit * scale.at_point(at);
            blade.distance_to(at) <= clear || prev.distance_to(at) <= clear
        });
        report.dent = self
            .mine()
            .iter()
            .any(|&k| self.active[k].phase.is_entering());
        let total = prev.movement(blade);
        let mut s = 0.0;
        let mut submoves = 0;
        let mut entries = 0;
        while s < 1.0 {
            let from = prev.lerp(blade, s);
            let mine = self.mine();
            if mine.is_empty() {
                self.index.sync(&mut self.mesh);
                let contacts = self.contacts(from, blade);
                let Some(&(contact, time)) = contacts.first() else {
                    self.resume_inside(&mut report, blade);
                    break;
                };
                if self.runs_in_a_slit(&contact, from, blade) {
                    report.push(CutEvent::InSlit);
                    break;
                }
                entries += 1;
                if entries > 2 || !self.enter(&mut report, contact) {
                    break;
                }
                // The blade meets the surface elsewhere at the same time (a
                // blade swept into both legs of a fold): an incision there too.
                self.enter_each(&mut report, &contacts[1..], &[], |t| t - time <= SAME_TIME);
                s += (1.0 - s) * time;
                continue;
            }
            // Figure 5.11: a sub-move no longer than d_max of any active node.
            let d_max = mine
                .iter()
                .filter_map(|&k| self.active[k].phase.active_node())
                .map(|a| {
                    blade::d_max(&self.mesh, a, from)
                        .max(self.params.min_submove * self.scale_at(a))
                })
                .fold(f64::INFINITY, f64::min);
            let rest = (1.0 - s) * total;
            let min_step = 1.0 / self.params.max_submoves.max(1) as f64;
            let ds = if rest <= d_max {
                1.0 - s
            } else {
                ((1.0 - s) * d_max / rest).max(min_step).min(1.0 - s)
            };
            let to = prev.lerp(blade, s + ds);
            let before = self.my_active_points();
            for k in mine {
                self.cur = k;
                self.follow(&mut report, to);
            }
            self.enter_elsewhere(&mut report, from, to, &before);
            submoves += 1;
            s += ds;
            if s >= 1.0 - 1e-12 {
                break;
            }
        }
        if submoves > 1 {
            report.push(CutEvent::SubMoves(submoves));
        }
        report.dent |= self
            .mine()
            .iter()
            .any(|&k| self.active[k].phase.is_entering());
        report
    }

    /// Lifts `scalpel`: its incisions end where they are.
    pub fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        let before = self.active_nodes();
        let mut report = StepReport::default();
        self.sc = self.scalpel_slot(scalpel);
        for k in self.mine() {
            self.cur = k;
            self.end_contact(&mut report);
        }
        let state = &mut self.scalpels[self.sc];
        state.blade = None;
        state.keep_exits(|_| false);
        self.end_step(report, scalpel, &before)
    }

    // ----- bookkeeping ------------------------------------------------------

    fn scalpel(&self, id: ScalpelId) -> Option<&ScalpelState> {
        self.scalpels.iter().find(|s| s.id == id)
    }

    fn scalpel_slot(&mut self, id: ScalpelId) -> usize {
        super::incision::slot(
            &mut self.scalpels,
            |s| s.id == id,
            || ScalpelState {
                id,
                blade: None,
                exits: Vec::new(),
                forbidden: Vec::new(),
            },
        )
    }

    /// The incisions in progress of the scalpel being moved (their indices in
    /// `active`, in the order they started).
    fn mine(&self) -> Vec<usize> {
        let owner = self.scalpels[self.sc].id;
        (0..self.active.len())
            .filter(|&k| self.active[k].owner == owner && self.active[k].phase != OUTSIDE)
            .collect()
    }

    /// Drops the incisions that ended, relaxes behind the scalpels, and
    /// finishes the report. `before`: the active nodes when the call began.
    fn end_step(
        &mut self,
        mut report: StepReport,
        scalpel: ScalpelId,
        before: &[VertexId],
    ) -> StepReport {
        self.active.retain(|i| i.phase != OUTSIDE);
        self.relax_behind(&mut report, before);
        self.index.sync_if_long(&mut self.mesh);
        self.check();
        report.active = self.active_node_of(scalpel);
        report
    }

    /// The incision being worked on.
    fn inc(&self) -> &ActiveIncision {
        &self.active[self.cur]
    }

    fn inc_mut(&mut self) -> &mut ActiveIncision {
        &mut self.active[self.cur]
    }

    /// The active node of the incision being worked on.
    fn cur_active(&self) -> Option<VertexId> {
        self.inc().phase.active_node()
    }

    /// The record of the incision being worked on.
    fn record(&mut self) -> &mut IncisionRecord {
        let id = self.active[self.cur].id;
        &mut self.incisions[id.index()]
    }

    /// Starts an incision in progress for the scalpel being moved, with its
    /// record; it becomes the incision being worked on.
    fn start_incision(&mut self, phase: SurfacePhase, record: IncisionRecord) {
        let owner = self.scalpels[self.sc].id;
        let id = IncisionId(self.incisions.len() as u32);
        self.incisions.push(IncisionRecord { owner, ..record });
        self.active.push(ActiveIncision {
            id,
            owner,
            phase,
            pinned: None,
            snapped: None,
        });
        self.cur = self.active.len() - 1;
    }

    /// The stored path of the incision being worked on (since its last
    /// split), while it is in the mesh.
    fn path(&self) -> Option<&[PathPoint]> {
        match &self.active[self.cur].phase {
            SurfacePhase::Puncture { path, .. } | SurfacePhase::Incising { path, .. } => Some(path),
            _ => None,
        }
    }

    fn path_mut(&mut self) -> Option<&mut Vec<PathPoint>> {
        match &mut self.active[self.cur].phase {
            SurfacePhase::Puncture { path, .. } | SurfacePhase::Incising { path, .. } => Some(path),
            _ => None,
        }
    }

    fn scale_at(&self, v: VertexId) -> f64 {
        self.scale.at(&self.mesh, v)
    }

    fn uv_in(&self, f: crate::mesh::FaceId, w: [f64; 3]) -> DVec2 {
        self.mesh.face_point(f, w).1
    }

    fn check(&self) {
        super::check_mesh(&self.mesh);
    }
}

/// The surface's flip rule, for every flip the surface cutter makes
/// (Delaunay legalization, clearing the way, node removal, and what a move
/// of the active node counts on): an edge may be flipped unless it is one
/// of the moved scalpel's forbidden exit edges, its flip moves the mesh
/// more than `flip_deviation` off the surface before cutting (our addition
/// to §5.3.1), or it would join two active nodes (§5.3.2). Made of the
/// fields it reads, so that the mesh can be changed beside it.
pub(super) struct FlipRule<'a> {
    forbidden: &'a [EdgeId],
    reference: &'a ReferenceSurface,
    limit: f64,
    active: &'a [VertexId],
}

impl<'a> FlipRule<'a> {
    /// The rule for the scalpel whose forbidden edges are `forbidden`,
    /// with the active nodes `active`; `limit` is `flip_deviation` in
    /// lengths (`flip_deviation · h̄`).
    pub(super) fn new(
        forbidden: &'a [EdgeId],
        reference: &'a ReferenceSurface,
        limit: f64,
        active: &'a [VertexId],
    ) -> Self {
        Self {
            forbidden,
            reference,
            limit,
            active,
        }
    }

    /// Whether edge `e` of `mesh` may be flipped.
    pub(super) fn allows(&self, mesh: &SurfaceMesh, e: EdgeId) -> bool {
        !self.forbidden.contains(&e)
            && self.reference.flip_keeps_shape(mesh, e, self.limit)
            && !super::restrictions::separates_active(mesh, e, self.active)
    }
}
