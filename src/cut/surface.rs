//! The Delaunay cutter on curved surfaces with a line scalpel (§5.3, §5.3.1).
//!
//! The scalpel is a [`Blade`], the segment from its head `h` to its tip `t`;
//! between two samples both ends move at constant velocity (§5.3). One
//! incision at a time is cut, as in §5.3.1:
//!
//! * **Entry** (Figure 5.12), whichever happens first along the move (ties in
//!   this order): the blade's sweep crosses a **boundary edge** (Equation 5.1,
//!   [`sweep_edge`]), handled as in 2D (Figure 5.6: snap or insert a node, dent,
//!   entry fix-up); or the **tip enters through the surface**: a new active
//!   node is put where the tip's path pierces a triangle (on the triangle's
//!   edge, or an interior node within `eps_entry`, when the tip lands there),
//!   and once it is `eps_entry` from the entry point a node is inserted at the
//!   entry point, joined to the active node by a **constrained edge** that
//!   becomes a real incision at the first incision split (§5.3.2). The third
//!   case of Figure 5.12 (the middle of the blade striking an interior edge)
//!   and branching belong to multiple incisions and are not cut here: such a
//!   blade passes through without cutting.
//! * **Each move** is cut into sub-moves no longer than the paper's `d_max`
//!   (Figure 5.11: the smallest distance between the blade's line and the
//!   lines of the edges opposite the active node), so that the new blade meets
//!   the **active triangles**; the active node is moved to where it meets them
//!   (the one nearest the active node if several do), with step-size control
//!   as in 2D.
//! * **Remeshing** as in 2D, each 2D decision taken in the tangent plane of the
//!   active node (its *chart*): flips by the empty-circle criterion on the
//!   unfolded pair of triangles (`is_delaunay`), never a topologically
//!   impossible flip (Figure 5.9, refused by [`SurfaceMesh::can_flip`]) nor
//!   one that moves the surface by more than `flip_deviation`; removal of
//!   close nodes by ear flipping (Figure 5.10); the incision split (Figure
//!   5.5) where the stored path is closest to the line through the nodes
//!   opposite the cut edges; exit prediction at the boundary (Figure 5.7).
//! * **Withdrawal**: when the blade no longer meets the surface around the
//!   active node (it was pulled out), the incision ends there.
//!
//! New nodes get texture coordinates interpolated from the triangle or the
//! stored path they come from; the active node's follow it across the
//! triangles it moves through; nodes duplicated by a dissection keep theirs.

use super::report::{CutEvent, Refusal, StepReport};
use super::{CutParams, EntryIndex, IncisionRecord, ThresholdScale, segment_crossing};
use crate::geom::bvh::{Aabb, Bvh};
use crate::geom::sweep::{SweepOutcome, sweep_edge};
use crate::geom::{self, orient2d, segment_triangle_intersection};
use crate::mesh::delaunay::{is_delaunay, legalize};
use crate::mesh::{EdgeId, FaceId, HalfEdgeId, SurfaceMesh, VertexId, metrics};
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// The line scalpel: the segment from its head `h` (the end held) to its tip
/// `t` (the end that pierces a surface), the paper's `ht` (§5.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Blade {
    /// The head `h`.
    pub head: DVec3,
    /// The tip `t`.
    pub tip: DVec3,
}

impl Blade {
    /// The blade from `head` to `tip`.
    pub fn new(head: DVec3, tip: DVec3) -> Self {
        Self { head, tip }
    }

    /// The blade a fraction `s` of the way from `self` to `to` (both ends at
    /// constant velocity).
    pub fn lerp(self, to: Blade, s: f64) -> Blade {
        Blade {
            head: self.head.lerp(to.head, s),
            tip: self.tip.lerp(to.tip, s),
        }
    }

    /// How far the farther-moving end travels from `self` to `to`.
    pub fn movement(self, to: Blade) -> f64 {
        (to.head - self.head)
            .length()
            .max((to.tip - self.tip).length())
    }

    /// Whether both ends are finite.
    pub fn is_finite(self) -> bool {
        self.head.is_finite() && self.tip.is_finite()
    }

    /// The distance from `p` to the blade.
    pub fn distance_to(self, p: DVec3) -> f64 {
        geom::point_segment_distance(p, self.head, self.tip).0
    }
}

/// A point of the stored scalpel path on the surface, with its texture
/// coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Where the active node was.
    pub at: DVec3,
    /// The texture coordinate there.
    pub uv: DVec2,
}

/// Where the surface cutter is in its cycle.
#[derive(Clone, Debug, PartialEq)]
pub enum SurfacePhase {
    /// The blade is not cutting.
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
}

/// How the blade first touches the mesh during a move.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Contact {
    /// The sweep crosses boundary half-edge `h` (its face is `None`) at `at`.
    Boundary { h: HalfEdgeId, at: DVec3 },
    /// The tip pierces face `face` at `at` (barycentric `w`).
    Tip {
        face: FaceId,
        at: DVec3,
        w: [f64; 3],
    },
}

/// Where the blade meets the surface around the active node.
#[derive(Clone, Copy, Debug)]
struct Target {
    at: DVec3,
    /// The triangle it lies in and its barycentric coordinates, when it is on
    /// the mesh (not in the tangent plane beyond its boundary).
    face: Option<(FaceId, [f64; 3])>,
}

/// The tangent plane of a node: the 2D frame in which the planar rules are
/// applied on a surface.
#[derive(Clone, Copy, Debug)]
struct Chart {
    o: DVec3,
    u: DVec3,
    v: DVec3,
}

impl Chart {
    /// The plane through `o` with normal `n`, oriented so that a triangle
    /// facing `n` is counter-clockwise. For `n = ±z` the coordinates are
    /// exactly `(±x, y)`, so planar meshes keep exact predicates.
    fn new(o: DVec3, n: DVec3) -> Self {
        let n = n.normalize_or(DVec3::Z);
        let a = n.abs();
        let axis = if (a.z >= a.x && a.z >= a.y) || a.y < a.x {
            DVec3::Y
        } else {
            DVec3::X
        };
        let u = axis.cross(n).normalize();
        let v = n.cross(u);
        Self { o, u, v }
    }

    fn p2(&self, x: DVec3) -> DVec2 {
        let d = x - self.o;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }

    fn dir3(&self, d: DVec2) -> DVec3 {
        self.u * d.x + self.v * d.y
    }
}

/// The Delaunay cutter for curved (or flat) surface meshes and a line
/// scalpel; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct SurfaceCutter {
    mesh: SurfaceMesh,
    params: CutParams,
    h_mean: f64,
    phase: SurfacePhase,
    blade: Option<Blade>,
    forbidden: Vec<EdgeId>,
    forbidden_at: Option<DVec3>,
    incisions: Vec<IncisionRecord>,
    index: EntryIndex,
    reference: std::sync::Arc<ReferenceSurface>,
    /// An active node the incision was snapped onto: it stays where it is and
    /// the incision continues from it with a new active node.
    pinned: Option<VertexId>,
}

/// The surface before cutting, for keeping the cut mesh close to it: flips
/// that would move the mesh farther than `flip_deviation` from it (and
/// farther than it already is) are skipped.
#[derive(Debug)]
struct ReferenceSurface {
    triangles: Vec<[DVec3; 3]>,
    bvh: Bvh,
    h: f64,
}

impl ReferenceSurface {
    fn new(mesh: &SurfaceMesh, h: f64) -> Self {
        let triangles: Vec<[DVec3; 3]> = mesh.faces().map(|f| mesh.face_positions(f)).collect();
        let items: Vec<(u32, Aabb)> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| (i as u32, Aabb::around(t)))
            .collect();
        Self {
            bvh: Bvh::build(0.0, &items),
            triangles,
            h: h.max(f64::MIN_POSITIVE),
        }
    }

    /// The distance from `p` to the surface.
    fn distance(&self, p: DVec3) -> f64 {
        let mut r = 0.25 * self.h;
        loop {
            let mut best = f64::INFINITY;
            self.bvh.query(Aabb::around(&[p]).grown(r), |i| {
                let [a, b, c] = self.triangles[i as usize];
                best = best.min((geom::closest_point_on_triangle(p, a, b, c).0 - p).length());
            });
            if best <= r || r > 1e3 * self.h {
                return best;
            }
            r *= 4.0;
        }
    }

    /// Whether flipping `e` keeps the mesh near the surface: the new
    /// diagonal's midpoint is within `limit` of it, or no farther than the
    /// old diagonal's.
    fn flip_keeps_shape(&self, mesh: &SurfaceMesh, e: EdgeId, limit: f64) -> bool {
        if mesh.is_boundary_edge(e) {
            return true;
        }
        let h = e.halfedge();
        let t = h.twin();
        let a = mesh.position(mesh.origin(h));
        let b = mesh.position(mesh.target(h));
        let c = mesh.position(mesh.origin(mesh.prev(h)));
        let d = mesh.position(mesh.origin(mesh.prev(t)));
        let new = self.distance((c + d) * 0.5);
        new <= limit || new <= self.distance((a + b) * 0.5)
    }
}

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
            reference,
            pinned: None,
            mesh,
            params,
            h_mean,
            phase: SurfacePhase::Outside,
            blade: None,
            forbidden: Vec::new(),
            forbidden_at: None,
            incisions: Vec::new(),
            index,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &CutParams {
        &self.params
    }

    /// The mean edge length h̄ of the starting mesh.
    pub fn mean_edge_length(&self) -> f64 {
        self.h_mean
    }

    /// Where the cutter is in its cycle.
    pub fn phase(&self) -> &SurfacePhase {
        &self.phase
    }

    /// The active node, if an incision (or dent, or puncture) is in progress.
    pub fn active_node(&self) -> Option<VertexId> {
        self.phase.active_node()
    }

    /// The last blade position given.
    pub fn blade(&self) -> Option<Blade> {
        self.blade
    }

    /// The mesh as cut so far.
    pub fn mesh(&self) -> &SurfaceMesh {
        &self.mesh
    }

    /// See [`super::BladeCutter::take_mirror_changes`].
    pub fn take_mirror_changes(&mut self) -> Vec<crate::mesh::FaceId> {
        super::mirror_changes(&mut self.mesh)
    }

    /// The incisions made so far.
    pub fn incisions(&self) -> &[IncisionRecord] {
        &self.incisions
    }

    /// The forbidden edges (boundary edges made by the last exit).
    pub fn forbidden_edges(&self) -> &[EdgeId] {
        &self.forbidden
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

    /// Moves the blade to `blade` (§5.3.1); see the [module docs](self).
    pub fn move_blade(&mut self, blade: Blade) -> StepReport {
        let mut report = StepReport::default();
        if !blade.is_finite() {
            report.push(CutEvent::Refused(Refusal::NotFinite));
            report.active = self.active_node();
            return report;
        }
        let Some(prev) = self.blade.replace(blade) else {
            report.active = self.active_node();
            return report;
        };
        if let Some(at) = self.forbidden_at
            && blade.distance_to(at) > 2.0 * self.params.eps_exit * self.h_mean
        {
            self.forbidden.clear();
            self.forbidden_at = None;
        }
        report.dent = matches!(
            self.phase,
            SurfacePhase::Dent { .. } | SurfacePhase::Puncture { .. }
        );
        let total = prev.movement(blade);
        let mut s = 0.0;
        let mut submoves = 0;
        let mut entries = 0;
        while s < 1.0 {
            let from = prev.lerp(blade, s);
            match self.active_node() {
                None => {
                    self.index.sync(&mut self.mesh);
                    let Some((contact, time)) = self.first_contact(from, blade) else {
                        break;
                    };
                    entries += 1;
                    if entries > 2 || !self.enter(&mut report, contact) {
                        break;
                    }
                    s += (1.0 - s) * time;
                }
                Some(a) => {
                    // Figure 5.11: a sub-move no longer than d_max.
                    let d_max = self
                        .d_max(a, from)
                        .max(self.params.min_submove * self.h_mean);
                    let rest = (1.0 - s) * total;
                    let min_step = 1.0 / self.params.max_submoves.max(1) as f64;
                    let ds = if rest <= d_max {
                        1.0 - s
                    } else {
                        ((1.0 - s) * d_max / rest).max(min_step).min(1.0 - s)
                    };
                    let to = prev.lerp(blade, s + ds);
                    self.follow(&mut report, to);
                    submoves += 1;
                    s += ds;
                    if s >= 1.0 - 1e-12 {
                        break;
                    }
                }
            }
        }
        if submoves > 1 {
            report.push(CutEvent::SubMoves(submoves));
        }
        report.dent |= matches!(
            self.phase,
            SurfacePhase::Dent { .. } | SurfacePhase::Puncture { .. }
        );
        self.index.sync_if_long(&mut self.mesh);
        self.check();
        report.active = self.active_node();
        report
    }

    /// Lifts the blade: the current contact ends where it is.
    pub fn lift(&mut self) -> StepReport {
        let mut report = StepReport::default();
        self.end_contact(&mut report);
        self.blade = None;
        self.forbidden.clear();
        self.forbidden_at = None;
        self.index.sync_if_long(&mut self.mesh);
        self.check();
        report
    }

    // ----- thresholds ---------------------------------------------------------

    fn scale_at(&self, v: VertexId) -> f64 {
        match self.params.scale {
            ThresholdScale::MeanEdgeLength => self.h_mean,
            ThresholdScale::Local => {
                let (mut sum, mut n) = (0.0, 0);
                for h in self.mesh.outgoing(v) {
                    sum += self.mesh.edge_length(h.edge());
                    n += 1;
                }
                if n == 0 { self.h_mean } else { sum / n as f64 }
            }
        }
    }

    fn too_close(&self, a: VertexId, n: VertexId) -> bool {
        let d = (self.mesh.position(a) - self.mesh.position(n)).length();
        match self.params.scale {
            ThresholdScale::MeanEdgeLength => d < self.params.eps_edge * self.h_mean,
            ThresholdScale::Local => {
                let Some(h) = self.mesh.find_halfedge(a, n) else {
                    return false;
                };
                let limit = self.params.edge_angle_deg.to_radians();
                let mut widest: f64 = 0.0;
                for x in [h, h.twin()] {
                    if self.mesh.face(x).is_some() {
                        let o = self.mesh.position(self.mesh.origin(self.mesh.prev(x)));
                        let (p, q) = (self.mesh.position(a), self.mesh.position(n));
                        widest = widest.max(geom::angle_at(o, p, q));
                    }
                }
                widest < limit
            }
        }
    }

    // ----- geometry around the active node ---------------------------------

    fn vertex_normal(&self, v: VertexId) -> DVec3 {
        self.mesh
            .vertex_faces(v)
            .map(|f| self.mesh.face_normal(f))
            .sum::<DVec3>()
    }

    fn chart(&self, v: VertexId) -> Chart {
        Chart::new(self.mesh.position(v), self.vertex_normal(v))
    }

    /// Figure 5.11: the smallest distance between the blade's line and the
    /// lines of the edges opposite `a`.
    fn d_max(&self, a: VertexId, blade: Blade) -> f64 {
        let d1 = blade.tip - blade.head;
        let mut best = f64::INFINITY;
        for h in self.mesh.outgoing(a) {
            if self.mesh.face(h).is_none() {
                continue;
            }
            let l = self.mesh.next(h);
            let p = self.mesh.position(self.mesh.origin(l));
            let q = self.mesh.position(self.mesh.target(l));
            let d2 = q - p;
            let n = d1.cross(d2);
            let r = p - blade.head;
            let dist = if n.length_squared() > 1e-24 * d1.length_squared() * d2.length_squared() {
                r.dot(n).abs() / n.length()
            } else {
                r.cross(d1).length() / d1.length().max(f64::MIN_POSITIVE)
            };
            best = best.min(dist);
        }
        best
    }

    /// The first contact of the blade's sweep from `from` to `to` with the
    /// mesh, and its time in the move (0 at `from`, 1 at `to`). Ties go to the
    /// boundary edge.
    fn first_contact(&self, from: Blade, to: Blade) -> Option<(Contact, f64)> {
        let bbox = Aabb::around(&[from.head, from.tip, to.head, to.tip]);
        let mut best: Option<(Contact, f64)> = None;
        let consider = |c: Contact, time: f64, best: &mut Option<(Contact, f64)>| {
            let better = match best {
                None => true,
                Some((bc, bt)) => {
                    time < *bt
                        || (time == *bt
                            && matches!(c, Contact::Boundary { .. })
                            && matches!(bc, Contact::Tip { .. }))
                }
            };
            if better {
                *best = Some((c, time));
            }
        };
        let mesh = &self.mesh;
        let mut faces: Vec<FaceId> = Vec::new();
        self.index.bvh().query(bbox, |f| faces.push(FaceId(f)));
        for f in faces {
            if !mesh.is_face_alive(f) {
                continue;
            }
            let [pa, pb, pc] = mesh.face_positions(f);
            if let Some(hit) = segment_triangle_intersection(from.tip, to.tip, pa, pb, pc) {
                let [wa, wb, wc] = hit.barycentric;
                consider(
                    Contact::Tip {
                        face: f,
                        at: pa * wa + pb * wb + pc * wc,
                        w: hit.barycentric,
                    },
                    hit.t,
                    &mut best,
                );
            }
            for g in mesh.face_halfedges(f) {
                let h = g.twin();
                if mesh.face(h).is_some() || self.forbidden.contains(&h.edge()) {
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
                        consider(Contact::Boundary { h, at }, hit.time(), &mut best);
                        break;
                    }
                }
            }
        }
        best
    }

    /// §5.3.1: where `blade` meets the active triangles (the faces at `a`),
    /// else the triangles next to them, else (beyond the boundary) the
    /// tangent plane at `a`; `None` once the blade is out of the surface.
    fn blade_meets_surface(&self, a: VertexId, blade: Blade) -> Option<Target> {
        let pa = self.mesh.position(a);
        let nearest = |faces: &mut dyn Iterator<Item = FaceId>| -> Option<Target> {
            let mut best: Option<(f64, Target)> = None;
            for f in faces {
                let [x, y, z] = self.mesh.face_positions(f);
                if let Some(hit) = segment_triangle_intersection(blade.head, blade.tip, x, y, z) {
                    let [wa, wb, wc] = hit.barycentric;
                    let at = x * wa + y * wb + z * wc;
                    let d = (at - pa).length();
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((
                            d,
                            Target {
                                at,
                                face: Some((f, hit.barycentric)),
                            },
                        ));
                    }
                }
            }
            best.map(|(_, t)| t)
        };
        if let Some(t) = nearest(&mut self.mesh.vertex_faces(a)) {
            return Some(t);
        }
        let mut ring: Vec<FaceId> = Vec::with_capacity(24);
        for n in self.mesh.neighbours(a) {
            for f in self.mesh.vertex_faces(n) {
                if !ring.contains(&f) {
                    ring.push(f);
                }
            }
        }
        if let Some(t) = nearest(&mut ring.into_iter()) {
            return Some(t);
        }
        let near_boundary = matches!(self.phase, SurfacePhase::Dent { .. })
            || self.mesh.outgoing(a).any(|h: HalfEdgeId| {
                self.mesh.face(h).is_some() && {
                    let l = self.mesh.next(h).edge();
                    self.mesh.is_boundary_edge(l) && !self.forbidden.contains(&l)
                }
            });
        let n = self.vertex_normal(a).normalize_or_zero();
        let (sh, st) = ((blade.head - pa).dot(n), (blade.tip - pa).dot(n));
        if sh * st < 0.0 {
            let at = blade.head + (blade.tip - blade.head) * (sh / (sh - st));
            let d = (at - pa).length();
            // Beyond the boundary (for the exit), or through the active node
            // itself, where rounding can make every triangle test miss.
            if (near_boundary && d < 2.0 * self.h_mean) || d < 0.1 * self.h_mean {
                return Some(Target { at, face: None });
            }
        }
        None
    }

    /// The face of `a`'s star nearest `x`, with the barycentric coordinates of
    /// the nearest point.
    fn locate_in_star(&self, a: VertexId, x: DVec3) -> Option<(FaceId, [f64; 3], DVec3)> {
        let mut best: Option<(f64, FaceId, [f64; 3], DVec3)> = None;
        for f in self.mesh.vertex_faces(a) {
            let [p, q, r] = self.mesh.face_positions(f);
            let (y, w) = geom::closest_point_on_triangle(x, p, q, r);
            let d = (y - x).length();
            if best.is_none_or(|(bd, ..)| d < bd) {
                best = Some((d, f, w, y));
            }
        }
        best.map(|(_, f, w, y)| (f, w, y))
    }

    fn uv_in(&self, f: FaceId, w: [f64; 3]) -> DVec2 {
        self.mesh.face_point(f, w).1
    }

    fn set_vertex_uv(&mut self, v: VertexId, uv: DVec2) {
        if !self.mesh.has_uvs() {
            return;
        }
        let spokes: Vec<HalfEdgeId> = self.mesh.outgoing(v).collect();
        for h in spokes {
            if self.mesh.face(h).is_some() {
                self.mesh.set_corner_uv(h, uv);
            }
        }
    }

    fn record(&mut self) -> &mut IncisionRecord {
        self.incisions
            .last_mut()
            .expect("bevy_incision bug: no incision record while an incision is in progress")
    }

    fn path_mut(&mut self) -> Option<&mut Vec<PathPoint>> {
        match &mut self.phase {
            SurfacePhase::Puncture { path, .. } | SurfacePhase::Incising { path, .. } => Some(path),
            _ => None,
        }
    }

    // ----- entry ------------------------------------------------------------

    fn enter(&mut self, report: &mut StepReport, contact: Contact) -> bool {
        match contact {
            Contact::Boundary { h, at } => self.enter_boundary(report, h, at),
            Contact::Tip { face, at, w } => self.enter_tip(report, face, at, w),
        }
    }

    /// Figure 5.6 on a surface: the first case of Figure 5.12.
    fn enter_boundary(&mut self, report: &mut StepReport, h: HalfEdgeId, x: DVec3) -> bool {
        let (u, w) = (self.mesh.origin(h), self.mesh.target(h));
        let len = self.mesh.edge_length(h.edge());
        let scale = match self.params.scale {
            ThresholdScale::MeanEdgeLength => self.h_mean,
            ThresholdScale::Local => len,
        };
        let eps = self.params.eps_entry * scale;
        let (du, dw) = (
            (self.mesh.position(u) - x).length(),
            (self.mesh.position(w) - x).length(),
        );
        let (node, snapped) = if du.min(dw) < eps {
            (if du <= dw { u } else { w }, true)
        } else if self.mesh.can_split_edge(h.edge(), x).is_ok() {
            (self.mesh.split_edge(h.edge(), x), false)
        } else {
            report.push(CutEvent::Refused(Refusal::EntryRejected));
            return false;
        };
        let entry = PathPoint {
            at: self.mesh.position(node),
            uv: self.mesh.vertex_uv(node),
        };
        report.push(CutEvent::Entered {
            node,
            at: x,
            snapped,
        });
        self.phase = SurfacePhase::Dent {
            active: node,
            entry,
        };
        self.incisions.push(IncisionRecord {
            realized: vec![entry.at],
            scalpel: vec![x],
            finished: false,
        });
        true
    }

    /// §5.3.2, the second case of Figure 5.12: the tip enters through the
    /// surface. The active node is an interior node within `eps_entry` of the
    /// entry point if there is one, else a node on the edge the tip landed on,
    /// else a node inserted in the pierced triangle.
    fn enter_tip(&mut self, report: &mut StepReport, f: FaceId, x: DVec3, w: [f64; 3]) -> bool {
        let corners = self.mesh.face_vertices(f);
        let uv = self.uv_in(f, w);
        let eps = self.params.eps_entry * self.h_mean;
        let snap = corners
            .iter()
            .copied()
            .filter(|&v| !self.mesh.is_boundary_vertex(v))
            .map(|v| ((self.mesh.position(v) - x).length(), v))
            .filter(|(d, _)| *d < eps)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let (node, snapped) = if let Some((_, v)) = snap {
            (v, true)
        } else if self.mesh.can_insert_in_face(f, x).is_ok() && w.iter().all(|&c| c > 1e-9) {
            (self.mesh.insert_in_face(f, x), false)
        } else {
            // On (or next to) an edge: split the interior edge opposite the
            // smallest weight.
            let k = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
            let h = self.mesh.face_halfedges(f)[(k + 1) % 3];
            if self.mesh.is_boundary_edge(h.edge())
                || self.mesh.can_split_edge(h.edge(), x).is_err()
            {
                report.push(CutEvent::Refused(Refusal::EntryRejected));
                return false;
            }
            (self.mesh.split_edge(h.edge(), x), false)
        };
        if self.mesh.is_boundary_vertex(node) {
            report.push(CutEvent::Refused(Refusal::EntryRejected));
            return false;
        }
        report.push(CutEvent::Entered {
            node,
            at: x,
            snapped,
        });
        let entry = PathPoint { at: x, uv };
        self.phase = SurfacePhase::Puncture {
            active: node,
            entry,
            entry_node: None,
            path: vec![entry],
        };
        self.incisions.push(IncisionRecord {
            realized: vec![x],
            scalpel: vec![x],
            finished: false,
        });
        true
    }

    // ----- a sub-move -------------------------------------------------------

    /// One sub-move of the blade from `from` to `to`: the active node follows
    /// the blade, then the active triangles are remeshed.
    fn follow(&mut self, report: &mut StepReport, to: Blade) {
        let Some(a) = self.active_node() else { return };
        let Some(target) = self.blade_meets_surface(a, to) else {
            report.push(CutEvent::Withdrawn);
            self.end_contact(report);
            return;
        };
        if let SurfacePhase::Dent { entry, .. } = self.phase
            && target.face.is_none()
        {
            // Beyond the boundary while denting: moved back out the way it came.
            let chart = self.chart(a);
            if (chart.p2(target.at) - chart.p2(entry.at)).length()
                < (chart.p2(self.mesh.position(a)) - chart.p2(entry.at)).length()
            {
                self.end_contact(report);
                return;
            }
        }
        let cur = self.mesh.position(a);
        let dir = target.at - cur;
        self.drive(report, a, target);
        if let Some(rec) = self.incisions.last_mut()
            && !rec.finished
            && rec.scalpel.last() != Some(&target.at)
        {
            rec.scalpel.push(target.at);
        }
        if let Some(a) = self.active_node() {
            self.remesh(report, a, dir);
        }
    }

    /// The incision passed through node `a` (snapped onto it), which stays
    /// where it is: a new active node is put at `target` in `a`'s star and the
    /// edge to it is dissected, so the incision goes on from `a`. Returns
    /// whether it was done (otherwise `a` moves on as usual).
    fn continue_from_pinned(
        &mut self,
        report: &mut StepReport,
        a: VertexId,
        target: Target,
    ) -> bool {
        let Some((f, w)) = target.face else {
            return false;
        };
        if !self.mesh.is_face_alive(f) || !self.mesh.vertex_faces(a).any(|g| g == f) {
            return false;
        }
        if (target.at - self.mesh.position(a)).length() < self.params.min_submove * self.h_mean {
            self.pinned = Some(a);
            return true;
        }
        let uv = self.uv_in(f, w);
        if !w.iter().all(|&c| c > 1e-6) || self.mesh.can_insert_in_face(f, target.at).is_err() {
            return false;
        }
        let n = self.mesh.insert_in_face(f, target.at);
        self.set_vertex_uv(n, uv);
        let Some(an) = self.mesh.find_halfedge(a, n) else {
            return false;
        };
        if self.mesh.can_dissect(an.edge()).is_err() {
            return false;
        }
        let opened = self.mesh.dissect(an.edge());
        report.push(CutEvent::Dissected {
            edges: opened.edges.iter().flatten().copied().collect(),
        });
        let from = PathPoint {
            at: self.mesh.position(a),
            uv: self.mesh.vertex_uv(a),
        };
        self.record().realized.push(from.at);
        self.phase = SurfacePhase::Incising {
            active: n,
            path: vec![from, PathPoint { at: target.at, uv }],
        };
        true
    }

    /// Whether moving `a` to `p` keeps its triangles valid, in 3D and seen in
    /// the tangent plane at `a`.
    fn can_move(&self, a: VertexId, p: DVec3, chart: &Chart) -> bool {
        if !self.mesh.can_move_vertex(a, p) {
            return false;
        }
        let p2 = chart.p2(p);
        self.mesh.outgoing(a).all(|h| {
            if self.mesh.face(h).is_none() {
                return true;
            }
            let l = self.mesh.next(h);
            let x = chart.p2(self.mesh.position(self.mesh.origin(l)));
            let y = chart.p2(self.mesh.position(self.mesh.target(l)));
            orient2d(p2, x, y) > 0.0
        })
    }

    /// Moves the active node toward `target` with step-size control.
    fn drive(&mut self, report: &mut StepReport, a: VertexId, target: Target) {
        let cur = self.mesh.position(a);
        if cur == target.at {
            return;
        }
        if self.pinned.take() == Some(a) && self.continue_from_pinned(report, a, target) {
            return;
        }
        let chart = self.chart(a);
        if !self.can_move(a, target.at, &chart) {
            self.clear_the_way(report, a, target.at, &chart);
        }
        let chart = self.chart(a);
        let old_uv = self.mesh.vertex_uv(a);
        let new_uv = match target.face {
            Some((f, w))
                if self.mesh.is_face_alive(f) && self.mesh.vertex_faces(a).any(|g| g == f) =>
            {
                Some(self.uv_in(f, w))
            }
            _ => None,
        };
        let mut t = 1.0;
        for _ in 0..13 {
            let x = cur.lerp(target.at, t);
            if self.can_move(a, x, &chart) {
                self.mesh.set_position(a, x);
                if let Some(uv) = new_uv
                    && !self.mesh.is_seam_vertex(a)
                {
                    self.set_vertex_uv(a, old_uv.lerp(uv, t));
                }
                let uv = self.mesh.vertex_uv(a);
                if let Some(path) = self.path_mut() {
                    path.push(PathPoint { at: x, uv });
                }
                return;
            }
            t *= 0.5;
        }
        if let SurfacePhase::Dent { entry, .. } = self.phase
            && cur != entry.at
        {
            // A dent that cannot deepen is fixed up early (as in 2D).
            self.entry_fix_up(report, a, entry);
            return;
        }
        report.push(CutEvent::Refused(Refusal::StepLimited));
    }

    /// As in 2D: when the move is blocked, flips the link edge of the
    /// triangle that would invert first (or a spoke to one of its ends).
    fn clear_the_way(&mut self, report: &mut StepReport, a: VertexId, p: DVec3, chart: &Chart) {
        let pa = chart.p2(self.mesh.position(a));
        let p = chart.p2(p);
        let mut first: Option<(f64, EdgeId)> = None;
        for h in self.mesh.outgoing(a) {
            if self.mesh.face(h).is_none() {
                continue;
            }
            let l = self.mesh.next(h);
            let x = chart.p2(self.mesh.position(self.mesh.origin(l)));
            let y = chart.p2(self.mesh.position(self.mesh.target(l)));
            let (o0, o1) = (orient2d(x, y, pa), orient2d(x, y, p));
            if o1 > 0.0 || o0 <= 0.0 {
                continue;
            }
            let t = o0 / (o0 - o1);
            if first.is_none_or(|(ft, _)| t < ft) {
                first = Some((t, l.edge()));
            }
        }
        let Some((_, e)) = first else { return };
        let h = e.halfedge();
        let spokes = [self.mesh.origin(h), self.mesh.target(h)]
            .map(|x| self.mesh.find_halfedge(a, x).map(|s| s.edge()));
        let limit = self.params.flip_deviation * self.h_mean;
        for cand in std::iter::once(Some(e)).chain(spokes).flatten() {
            if !self.forbidden.contains(&cand)
                && self.mesh.can_flip(cand).is_ok()
                && self.reference.flip_keeps_shape(&self.mesh, cand, limit)
            {
                self.mesh.flip(cand);
                report.push(CutEvent::Flips(1));
                return;
            }
        }
    }

    fn legalize_around(&mut self, report: &mut StepReport, a: VertexId) {
        let mut seeds: Vec<EdgeId> = Vec::with_capacity(16);
        for h in self.mesh.outgoing(a) {
            seeds.push(h.edge());
            if self.mesh.face(h).is_some() {
                seeds.push(self.mesh.next(h).edge());
            }
        }
        let forbidden = &self.forbidden;
        let reference = &self.reference;
        let limit = self.params.flip_deviation * self.h_mean;
        let r = legalize(&mut self.mesh, seeds, |m, e| {
            forbidden.contains(&e) || !reference.flip_keeps_shape(m, e, limit)
        });
        let flips = r.flips + self.improve_shape_around(a);
        if flips > 0 {
            report.push(CutEvent::Flips(flips));
        }
    }

    /// On a curved surface the edges at the active node are chords of the
    /// surface; a spoke or link edge whose midpoint is more than
    /// `flip_deviation` off the surface before cutting is flipped when the
    /// other diagonal lies closer to it (our addition to §5.3.1, which keeps
    /// the dragged triangles on the surface). Returns the flips made.
    fn improve_shape_around(&mut self, a: VertexId) -> usize {
        let limit = self.params.flip_deviation * self.h_mean;
        let mut flips = 0;
        for _ in 0..2 {
            let mut candidates: Vec<EdgeId> = Vec::with_capacity(16);
            for h in self.mesh.outgoing(a) {
                candidates.push(h.edge());
                if self.mesh.face(h).is_some() {
                    candidates.push(self.mesh.next(h).edge());
                }
            }
            let mut any = false;
            for e in candidates {
                if !self.mesh.is_edge_alive(e)
                    || self.mesh.is_boundary_edge(e)
                    || self.forbidden.contains(&e)
                {
                    continue;
                }
                let [p, q] = self.mesh.edge_vertices(e);
                let mid = (self.mesh.position(p) + self.mesh.position(q)) * 0.5;
                let now = self.reference.distance(mid);
                if now <= limit || self.mesh.can_flip(e).is_err() {
                    continue;
                }
                let h = e.halfedge();
                let c = self.mesh.position(self.mesh.origin(self.mesh.prev(h)));
                let d = self
                    .mesh
                    .position(self.mesh.origin(self.mesh.prev(h.twin())));
                if self.reference.distance((c + d) * 0.5) < 0.5 * now {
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

    fn remesh(&mut self, report: &mut StepReport, a: VertexId, dir: DVec3) {
        self.legalize_around(report, a);
        self.remove_close_nodes(report, a);
        let Some(a) = self.active_node() else { return };
        match self.phase.clone() {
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
                    if (self.mesh.position(a) - entry.at).length() >= eps {
                        self.puncture_fix_up(report, a, entry);
                    }
                }
                Some(e) => self.puncture_split(report, a, e),
            },
            _ => {}
        }
        if matches!(self.phase, SurfacePhase::Incising { .. }) {
            for _ in 0..4 {
                if !self.incision_split(report, a) {
                    break;
                }
                self.legalize_around(report, a);
            }
            self.predict_exit(report, a, dir);
        } else if matches!(self.phase, SurfacePhase::Dent { .. }) {
            self.predict_exit(report, a, dir);
        }
    }

    /// §5.2.2: internal nodes within `eps_edge` of the active node are
    /// removed by ear flipping. On a curved surface a node that sticks out of
    /// the plane of its neighbours (a peak of a coarse mesh) would take the
    /// surface's shape with it; the active node is snapped onto such a node
    /// instead (the incision passes through it), which keeps the shape.
    fn remove_close_nodes(&mut self, report: &mut StepReport, a: VertexId) {
        let keep = match self.phase {
            SurfacePhase::Puncture { entry_node, .. } => entry_node,
            _ => None,
        };
        let mut a = a;
        let mut tried: Vec<VertexId> = Vec::new();
        for _ in 0..8 {
            let candidate = self.mesh.neighbours(a).find(|&n| {
                !tried.contains(&n)
                    && Some(n) != keep
                    && !self.mesh.is_boundary_vertex(n)
                    && self.too_close(a, n)
            });
            let Some(n) = candidate else { break };
            tried.push(n);
            let at = self.mesh.position(n);
            if !self.removal_keeps_shape(n) {
                if let Some(h) = self.mesh.find_halfedge(a, n)
                    && self.mesh.can_collapse(h).is_ok()
                {
                    self.mesh.collapse(h);
                    self.set_active(n);
                    if matches!(self.phase, SurfacePhase::Incising { .. }) {
                        self.pinned = Some(n);
                    }
                    report.push(CutEvent::SnappedTo { node: n, at });
                    a = n;
                    self.legalize_around(report, a);
                }
                continue;
            }
            let forbidden = &self.forbidden;
            let reference = &self.reference;
            let limit = self.params.flip_deviation * self.h_mean;
            if self
                .mesh
                .remove_vertex(n, |m, e| {
                    forbidden.contains(&e) || !reference.flip_keeps_shape(m, e, limit)
                })
                .is_ok()
            {
                report.push(CutEvent::NodeRemoved { at });
                self.legalize_around(report, a);
            }
        }
    }

    fn set_active(&mut self, n: VertexId) {
        match &mut self.phase {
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
        let normal = self.vertex_normal(n).normalize_or_zero();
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
            <= 2.0 * self.params.flip_deviation * self.h_mean
    }

    /// Figure 5.6: nodes are added at the entry point and the dent becomes an
    /// incision.
    fn entry_fix_up(&mut self, report: &mut StepReport, a: VertexId, entry: PathPoint) {
        let bo = self.mesh.vertex_halfedge(a);
        let bi = self.mesh.prev(bo);
        let x = entry.at;
        if self.mesh.can_split_edge(bi.edge(), x).is_err()
            || self.mesh.can_split_edge(bo.edge(), x).is_err()
        {
            report.push(CutEvent::Refused(Refusal::FixUpDeferred));
            return;
        }
        let c1 = self.mesh.origin(bi);
        let x1 = self.mesh.split_edge(bi.edge(), x);
        // When both boundary edges belong to one triangle, the first split
        // changed the triangle the second was checked against: check again,
        // and take the first back if the second would now invert a triangle.
        let bo = self.mesh.vertex_halfedge(a);
        if self.mesh.can_split_edge(bo.edge(), x).is_err() {
            if let Some(h) = self.mesh.find_halfedge(x1, c1)
                && self.mesh.can_collapse(h).is_ok()
            {
                self.mesh.collapse(h);
            }
            report.push(CutEvent::Refused(Refusal::FixUpDeferred));
            return;
        }
        let x2 = self.mesh.split_edge(bo.edge(), x);
        self.set_vertex_uv(x1, entry.uv);
        self.set_vertex_uv(x2, entry.uv);
        report.push(CutEvent::EntryFixUp { nodes: [x1, x2] });
        let here = PathPoint {
            at: self.mesh.position(a),
            uv: self.mesh.vertex_uv(a),
        };
        self.phase = SurfacePhase::Incising {
            active: a,
            path: vec![entry, here],
        };
        self.legalize_around(report, a);
    }

    /// §5.3.2: once the active node is `eps_entry` from the entry point, a node
    /// is inserted there, joined to the active node by a constrained edge.
    fn puncture_fix_up(&mut self, report: &mut StepReport, a: VertexId, entry: PathPoint) {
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
            if p == a || q == a {
                // y is at `a` itself: too close to place a node yet.
                if (y - self.mesh.position(a)).length() < small * self.h_mean {
                    return;
                }
            }
            if self.mesh.can_split_edge(h.edge(), y).is_err() {
                report.push(CutEvent::Refused(Refusal::FixUpDeferred));
                return;
            }
            self.mesh.split_edge(h.edge(), y)
        };
        self.set_vertex_uv(e, entry.uv);
        let Some(ea) = self.mesh.find_halfedge(e, a) else {
            report.push(CutEvent::Refused(Refusal::FixUpDeferred));
            return;
        };
        self.mesh.lock_edge(ea.edge());
        report.push(CutEvent::EntryFixUp { nodes: [e, e] });
        if let SurfacePhase::Puncture { entry_node, .. } = &mut self.phase {
            *entry_node = Some(e);
        }
        self.legalize_around(report, a);
    }

    /// §5.3.2: the constrained edge from the entry node `e` to the active node
    /// becomes a real incision when it fails the empty-circle test: a node is
    /// put on it where the path is closest to the line through the two
    /// opposite nodes, and the two halves are dissected.
    fn puncture_split(&mut self, report: &mut StepReport, a: VertexId, e: VertexId) {
        let Some(ha) = self.mesh.find_halfedge(a, e) else {
            return;
        };
        let limit = self.params.flip_deviation * self.h_mean;
        let legal = is_delaunay(&self.mesh, ha.edge());
        if legal
            && match &self.phase {
                SurfacePhase::Puncture { path, .. } => {
                    farthest_from_chord(path, self.mesh.position(e), self.mesh.position(a))
                        .is_none_or(|(d, _)| d <= limit)
                }
                _ => true,
            }
        {
            return;
        }
        let (Some(_), Some(_)) = (self.mesh.face(ha), self.mesh.face(ha.twin())) else {
            return;
        };
        let o1 = self.mesh.origin(self.mesh.prev(ha));
        let o2 = self.mesh.origin(self.mesh.prev(ha.twin()));
        let chart = self.chart(a);
        let (p1, p2) = (
            chart.p2(self.mesh.position(o1)),
            chart.p2(self.mesh.position(o2)),
        );
        let SurfacePhase::Puncture { path, .. } = &self.phase else {
            return;
        };
        let pe = PathPoint {
            at: self.mesh.position(e),
            uv: self.mesh.vertex_uv(e),
        };
        let pa = PathPoint {
            at: self.mesh.position(a),
            uv: self.mesh.vertex_uv(a),
        };
        let crossing = if legal {
            farthest_from_chord(path, pe.at, pa.at).map(|(_, i)| (i, path[i]))
        } else {
            path_crossing(&chart, path, p1, p2).or_else(|| {
                path_crossing(&chart, &[pe, pa], p1, p2)
                    .map(|(_, x)| (path.len().saturating_sub(2), x))
            })
        };
        let Some((seg, x)) = crossing else {
            return;
        };
        let rest: Vec<PathPoint> = std::iter::once(x)
            .chain(path.get(seg + 1..).unwrap_or(&[]).iter().copied())
            .collect();
        if self.mesh.can_split_edge(ha.edge(), x.at).is_err() {
            return;
        }
        let m = self.mesh.split_edge(ha.edge(), x.at);
        self.set_vertex_uv(m, x.uv);
        let (Some(em), Some(ma)) = (self.mesh.find_halfedge(e, m), self.mesh.find_halfedge(m, a))
        else {
            return;
        };
        let cut = [em.edge(), ma.edge()];
        if self.mesh.can_dissect_path(&cut).is_err() {
            return;
        }
        let opened = self.mesh.dissect_path(&cut);
        report.push(CutEvent::IncisionSplit {
            nodes: [m, opened.duplicated.first().copied().unwrap_or(m)],
            at: x.at,
        });
        report.push(CutEvent::Dissected {
            edges: opened.edges.iter().flatten().copied().collect(),
        });
        let entry_at = pe.at;
        let rec = self.record();
        rec.realized = vec![entry_at, x.at];
        self.phase = SurfacePhase::Incising {
            active: a,
            path: rest,
        };
        self.legalize_around(report, a);
    }

    /// Figure 5.5 on a surface: the incision split. Returns whether a split
    /// was made.
    fn incision_split(&mut self, report: &mut StepReport, a: VertexId) -> bool {
        let m = &self.mesh;
        let bo = m.vertex_halfedge(a);
        if m.face(bo).is_some() {
            return false;
        }
        let bi = m.prev(bo);
        let (tw1, tw2) = (bi.twin(), bo.twin());
        let (Some(f1), Some(f2)) = (m.face(tw1), m.face(tw2)) else {
            return false;
        };
        if f1 == f2 {
            return false;
        }
        let (c1, c2) = (m.origin(bi), m.target(bo));
        let o1 = m.origin(m.prev(tw1));
        let o2 = m.origin(m.prev(tw2));
        if o1 == o2 || o1 == c2 || o2 == c1 {
            return false;
        }
        let chart = self.chart(a);
        let pa = chart.p2(m.position(a));
        let c = (chart.p2(m.position(c1)) + chart.p2(m.position(c2))) * 0.5;
        let (p1, p2) = (chart.p2(m.position(o1)), chart.p2(m.position(o2)));
        let SurfacePhase::Incising { path, .. } = &self.phase else {
            return false;
        };
        let back3 = (m.position(c1) + m.position(c2)) * 0.5;
        let stray = farthest_from_chord(path, back3, m.position(a));
        let limit = self.params.flip_deviation * self.h_mean;
        let legal = geom::is_delaunay_edge_2d(pa, c, p1, p2);
        if legal && stray.is_none_or(|(d, _)| d <= limit) {
            return false;
        }
        let tip = PathPoint {
            at: m.position(a),
            uv: m.vertex_uv(a),
        };
        let back = PathPoint {
            at: (m.position(c1) + m.position(c2)) * 0.5,
            uv: (m.vertex_uv(c1) + m.vertex_uv(c2)) * 0.5,
        };
        let crossing = if legal {
            // The path strays from the chord of the cut edges: split where it
            // strays most, so the incision follows the surface.
            stray.map(|(_, i)| (i, path[i]))
        } else {
            path_crossing(&chart, path, p1, p2)
                .or_else(|| path_crossing(&chart, &[back, tip], p1, p2).map(|(_, x)| (0, x)))
        };
        let Some((seg, x)) = crossing else {
            return false;
        };
        let normal = chart.dir3((c - pa).perp().normalize_or_zero());
        let delta = self.params.split_dilation * self.h_mean;
        let (x1, x2) = (x.at + normal * delta, x.at - normal * delta);
        if self.mesh.can_split_edge(bi.edge(), x1).is_err()
            || self.mesh.can_split_edge(bo.edge(), x2).is_err()
        {
            return false;
        }
        let n1 = self.mesh.split_edge(bi.edge(), x1);
        let n2 = self.mesh.split_edge(bo.edge(), x2);
        self.set_vertex_uv(n1, x.uv);
        self.set_vertex_uv(n2, x.uv);
        report.push(CutEvent::IncisionSplit {
            nodes: [n1, n2],
            at: x.at,
        });
        if let SurfacePhase::Incising { path, .. } = &mut self.phase {
            let mut rest = vec![x];
            rest.extend_from_slice(&path[(seg + 1).min(path.len())..]);
            *path = rest;
        }
        self.record().realized.push(x.at);
        true
    }

    /// Figure 5.7 on a surface: exit prediction (in the tangent plane),
    /// dissection and contraction.
    fn predict_exit(&mut self, report: &mut StepReport, a: VertexId, dir: DVec3) {
        let chart = self.chart(a);
        let d = chart.p2(chart.o + dir).normalize_or_zero();
        if d == DVec2::ZERO {
            return;
        }
        let pa = chart.p2(self.mesh.position(a));
        let reach = self.params.eps_exit * self.scale_at(a);
        let ray_end = pa + d * reach;
        let mut best: Option<(f64, HalfEdgeId, DVec3)> = None;
        for h in self.mesh.outgoing(a) {
            if self.mesh.face(h).is_none() {
                continue;
            }
            let l = self.mesh.next(h);
            if !self.mesh.is_boundary_edge(l.edge()) || self.forbidden.contains(&l.edge()) {
                continue;
            }
            let (u3, w3) = (
                self.mesh.position(self.mesh.origin(l)),
                self.mesh.position(self.mesh.target(l)),
            );
            let (u, w) = (chart.p2(u3), chart.p2(w3));
            if let Some((t, y)) = segment_crossing(pa, ray_end, u, w)
                && best.is_none_or(|(bt, _, _)| t < bt)
            {
                let s =
                    ((y - u).length() / (w - u).length().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
                best = Some((t, l, u3.lerp(w3, s)));
            }
        }
        let Some((_, l, y)) = best else { return };
        let (u, w) = (self.mesh.origin(l), self.mesh.target(l));
        let snap = 0.5 * reach;
        let z = if (self.mesh.position(u) - y).length() < snap {
            u
        } else if (self.mesh.position(w) - y).length() < snap {
            w
        } else if self.mesh.can_split_edge(l.edge(), y).is_ok() {
            self.mesh.split_edge(l.edge(), y)
        } else {
            report.push(CutEvent::Refused(Refusal::ExitDeferred));
            return;
        };
        let Some(az) = self.mesh.find_halfedge(a, z) else {
            report.push(CutEvent::Refused(Refusal::ExitDeferred));
            return;
        };
        if self.mesh.can_dissect(az.edge()).is_err() {
            report.push(CutEvent::Refused(Refusal::ExitDeferred));
            return;
        }
        report.push(CutEvent::ExitPredicted {
            node: z,
            at: self.mesh.position(z),
        });
        let cut = self.mesh.dissect(az.edge());
        let opened: Vec<EdgeId> = cut.edges.iter().flatten().copied().collect();
        report.push(CutEvent::Dissected {
            edges: opened.clone(),
        });
        let pz = self.mesh.position(z);
        let mut contracted = 0;
        let mut exit_nodes: Vec<VertexId> = Vec::new();
        for e in opened {
            if !self.mesh.is_edge_alive(e) {
                continue;
            }
            let h = e.halfedge();
            let toward_exit = if self.mesh.position(self.mesh.target(h)) == pz {
                h
            } else {
                h.twin()
            };
            exit_nodes.push(self.mesh.target(toward_exit));
            if self.mesh.can_collapse(toward_exit).is_ok() {
                self.mesh.collapse(toward_exit);
                contracted += 1;
            }
        }
        if contracted > 0 {
            report.push(CutEvent::Contracted(contracted));
        }
        self.forbidden = exit_nodes
            .iter()
            .filter(|&&v| self.mesh.is_vertex_alive(v))
            .flat_map(|&v| self.mesh.outgoing(v).map(|h| h.edge()).collect::<Vec<_>>())
            .filter(|&e| self.mesh.is_boundary_edge(e))
            .collect();
        self.forbidden_at = Some(pz);
        let rec = self.record();
        rec.realized.push(pz);
        rec.scalpel.push(y);
        rec.finished = true;
        self.phase = SurfacePhase::Outside;
        report.push(CutEvent::Finished);
    }

    fn end_contact(&mut self, report: &mut StepReport) {
        match std::mem::replace(&mut self.phase, SurfacePhase::Outside) {
            SurfacePhase::Outside => {}
            SurfacePhase::Dent { active, .. } => {
                report.push(CutEvent::DentLeft { node: active });
                self.record().finished = true;
                report.push(CutEvent::Finished);
            }
            SurfacePhase::Puncture {
                active, entry_node, ..
            } => {
                if let Some(e) = entry_node
                    && let Some(h) = self.mesh.find_halfedge(active, e)
                {
                    self.mesh.unlock_edge(h.edge());
                }
                report.push(CutEvent::DentLeft { node: active });
                self.record().finished = true;
                report.push(CutEvent::Finished);
            }
            SurfacePhase::Incising { active, .. } => {
                self.pinned = None;
                let at = self.mesh.position(active);
                let rec = self.record();
                rec.realized.push(at);
                rec.finished = true;
                report.push(CutEvent::Finished);
            }
        }
    }

    #[cfg(feature = "validate")]
    fn check(&self) {
        if let Err(e) = self.mesh.validate() {
            panic!("bevy_incision bug: the surface cutter left an invalid mesh: {e}");
        }
    }

    #[cfg(not(feature = "validate"))]
    fn check(&self) {}
}

/// Where the stored `path`, seen in `chart`, first crosses segment `p1p2`:
/// the index of the path segment and the point (position and texture
/// coordinate interpolated along it).
fn path_crossing(
    chart: &Chart,
    path: &[PathPoint],
    p1: DVec2,
    p2: DVec2,
) -> Option<(usize, PathPoint)> {
    for (i, w) in path.windows(2).enumerate() {
        let (q0, q1) = (chart.p2(w[0].at), chart.p2(w[1].at));
        if let Some((t, _)) = segment_crossing(q0, q1, p1, p2) {
            return Some((
                i,
                PathPoint {
                    at: w[0].at.lerp(w[1].at, t),
                    uv: w[0].uv.lerp(w[1].uv, t),
                },
            ));
        }
    }
    None
}

/// The inner point of `path` farthest from the chord `from`–`to`: its
/// distance and index (none for a path of fewer than three points).
fn farthest_from_chord(path: &[PathPoint], from: DVec3, to: DVec3) -> Option<(f64, usize)> {
    path.iter()
        .enumerate()
        .skip(1)
        .take(path.len().saturating_sub(2))
        .map(|(i, p)| (geom::point_segment_distance(p.at, from, to).0, i))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}
