//! The cutting algorithm (no `bevy` here): the Delaunay cutter in the plane
//! with a point scalpel (§5.2, [`DelaunayCutter`]), the Delaunay cutter on
//! surfaces with a line scalpel (§5.3.1, [`SurfaceCutter`]), and the
//! subdivision baseline of Figure 5.16 ([`SubdivisionCutter`], with either
//! scalpel), driven by plain calls ([`Cutter::move_scalpel`],
//! [`BladeCutter::move_blade`], and their `lift`) that each return a
//! [`StepReport`] of what happened.

pub(crate) mod annihilation;
pub mod deformation;
mod incision;
mod params;
mod planar;
pub(crate) mod relax;
pub(crate) mod remesh;
mod replay;
mod report;
pub(crate) mod restrictions;
pub mod score;
mod subdivision;
mod surface;
pub mod tissue;
pub mod trajectory;
pub mod walls;

pub use incision::{IncisionId, IncisionRecord, ScalpelId};
pub use params::{CutParams, ThresholdScale};
pub use planar::{DelaunayCutter, Phase};
pub use replay::{ReplayStats, replay, replay_blade};
pub use report::{CutEvent, Refusal, StepReport};
pub use subdivision::SubdivisionCutter;
pub use surface::{
    ActiveIncision, Blade, PathPoint, SurfaceCutter, SurfacePhase, active_nodes_touch,
};

use crate::geom::bvh::{Aabb, Bvh};
use crate::geom::orient2d;
use crate::mesh::{FaceId, FaceLog, HalfEdgeId, SurfaceMesh};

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
    /// through its boundary (the cut is not changed).
    fn enters(&mut self, from: DVec2, to: DVec2) -> bool {
        find_entry(self.mesh(), from, to, |_| false).is_some()
    }
    /// The faces made, changed or freed since the last call, for a copy of
    /// the mesh kept in step elsewhere (the plugin's rendered mesh): the
    /// first call starts the record and returns nothing.
    fn take_mirror_changes(&mut self) -> Vec<FaceId>;
    /// Whether the cutter follows several scalpels at once, each with its own
    /// incision ([`Cutter::move_scalpel_of`]). This crate's cutters all do;
    /// the default is a cutter of one scalpel.
    fn several_scalpels(&self) -> bool {
        false
    }
    /// Moves `scalpel` to `p`. A cutter of one scalpel moves its only one.
    fn move_scalpel_of(&mut self, scalpel: ScalpelId, p: DVec2) -> StepReport {
        let _ = scalpel;
        self.move_scalpel(p)
    }
    /// Lifts `scalpel`. A cutter of one scalpel lifts its only one.
    fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        let _ = scalpel;
        self.lift()
    }
    /// The surface before cutting, if the cutter keeps it (the local edge
    /// length for [`walls`]).
    fn reference(&self) -> Option<&crate::mesh::reference::ReferenceSurface> {
        None
    }
}

/// A cutter driven by a line scalpel ([`Blade`], §5.3) on any surface: the
/// Delaunay surface cutter or the subdivision baseline.
pub trait BladeCutter {
    /// Moves the blade to `blade`.
    fn move_blade(&mut self, blade: Blade) -> StepReport;
    /// Lifts the blade: the current contact ends.
    fn lift(&mut self) -> StepReport;
    /// The mesh as cut so far.
    fn mesh(&self) -> &SurfaceMesh;
    /// The incisions made so far.
    fn incisions(&self) -> &[IncisionRecord];
    /// Whether a blade moving from `from` to `to` would enter the mesh (the
    /// cut is not changed).
    fn enters(&mut self, from: Blade, to: Blade) -> bool;
    /// Whether `blade` meets the mesh where it stands (through a triangle):
    /// a blade in the skin. The default is a cutter that cannot tell
    /// (`false`).
    fn touches(&mut self, blade: Blade) -> bool {
        let _ = blade;
        false
    }
    /// Whether the cutter still needs to follow the blade that touched it
    /// last: an incision is in progress, or its exit's forbidden edges are not
    /// cleared yet.
    fn holds_contact(&self) -> bool;
    /// Whether the cutter follows several scalpels at once, each with its own
    /// incisions ([`BladeCutter::move_blade_of`]). This crate's cutters all
    /// do; the default is a cutter of one scalpel.
    fn several_scalpels(&self) -> bool {
        false
    }
    /// Moves `scalpel`'s blade to `blade`. A cutter of one scalpel moves its
    /// only blade.
    fn move_blade_of(&mut self, scalpel: ScalpelId, blade: Blade) -> StepReport {
        let _ = scalpel;
        self.move_blade(blade)
    }
    /// Lifts `scalpel`: its incisions end. A cutter of one scalpel lifts its
    /// only blade.
    fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        let _ = scalpel;
        self.lift()
    }
    /// The faces made, changed or freed since the last call, for a copy of
    /// the mesh kept in step elsewhere (the plugin's rendered mesh): the
    /// first call starts the record and returns nothing.
    fn take_mirror_changes(&mut self) -> Vec<FaceId>;
    /// The surface before cutting, if the cutter keeps it (the local edge
    /// length and the body's thickness for [`walls`]).
    fn reference(&self) -> Option<&crate::mesh::reference::ReferenceSurface> {
        None
    }
}

impl BladeCutter for SurfaceCutter {
    fn move_blade(&mut self, blade: Blade) -> StepReport {
        SurfaceCutter::move_blade(self, blade)
    }
    fn lift(&mut self) -> StepReport {
        SurfaceCutter::lift(self)
    }
    fn mesh(&self) -> &SurfaceMesh {
        SurfaceCutter::mesh(self)
    }
    fn incisions(&self) -> &[IncisionRecord] {
        SurfaceCutter::incisions(self)
    }
    fn enters(&mut self, from: Blade, to: Blade) -> bool {
        SurfaceCutter::enters(self, from, to)
    }
    fn touches(&mut self, blade: Blade) -> bool {
        SurfaceCutter::touches(self, blade)
    }
    fn holds_contact(&self) -> bool {
        self.holds_contact_of(ScalpelId::DEFAULT)
    }
    fn several_scalpels(&self) -> bool {
        true
    }
    fn move_blade_of(&mut self, scalpel: ScalpelId, blade: Blade) -> StepReport {
        SurfaceCutter::move_blade_of(self, scalpel, blade)
    }
    fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        SurfaceCutter::lift_scalpel(self, scalpel)
    }
    fn take_mirror_changes(&mut self) -> Vec<FaceId> {
        SurfaceCutter::take_mirror_changes(self)
    }
    fn reference(&self) -> Option<&crate::mesh::reference::ReferenceSurface> {
        Some(SurfaceCutter::reference(self))
    }
}

impl BladeCutter for SubdivisionCutter {
    fn move_blade(&mut self, blade: Blade) -> StepReport {
        SubdivisionCutter::move_blade(self, blade)
    }
    fn lift(&mut self) -> StepReport {
        self.lift_blade()
    }
    fn mesh(&self) -> &SurfaceMesh {
        Cutter::mesh(self)
    }
    fn incisions(&self) -> &[IncisionRecord] {
        Cutter::incisions(self)
    }
    fn enters(&mut self, from: Blade, to: Blade) -> bool {
        self.blade_enters(from, to)
    }
    fn holds_contact(&self) -> bool {
        self.cut_tip().is_some()
    }
    fn several_scalpels(&self) -> bool {
        true
    }
    fn move_blade_of(&mut self, scalpel: ScalpelId, blade: Blade) -> StepReport {
        SubdivisionCutter::move_blade_of(self, scalpel, blade)
    }
    fn lift_scalpel(&mut self, scalpel: ScalpelId) -> StepReport {
        self.lift_blade_of(scalpel)
    }
    fn take_mirror_changes(&mut self) -> Vec<FaceId> {
        Cutter::take_mirror_changes(self)
    }
}

/// With the `validate` feature, checks the mesh after a cutter step: an
/// invalid mesh is a bug of this crate.
#[cfg(feature = "validate")]
pub(crate) fn check_mesh(mesh: &SurfaceMesh) {
    if let Err(e) = mesh.validate() {
        panic!("bevy_incision bug: a cutter left an invalid mesh: {e}");
    }
}

/// Without the `validate` feature, nothing (no validation on a hot path).
#[cfg(not(feature = "validate"))]
pub(crate) fn check_mesh(_: &SurfaceMesh) {}

/// What every cutter answers for [`Cutter::take_mirror_changes`].
pub(crate) fn mirror_changes(mesh: &mut SurfaceMesh) -> Vec<FaceId> {
    if !mesh.tracks_changed_faces(FaceLog::Mirror) {
        mesh.track_changed_faces(FaceLog::Mirror, true);
    }
    mesh.take_changed_faces(FaceLog::Mirror)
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
    find_entry_among(mesh, q, p, mesh.halfedges(), skip)
}

/// [`find_entry`] among the given candidate half-edges (those that are not
/// boundary half-edges are passed over).
pub(crate) fn find_entry_among(
    mesh: &SurfaceMesh,
    q: DVec2,
    p: DVec2,
    candidates: impl IntoIterator<Item = HalfEdgeId>,
    skip: impl Fn(HalfEdgeId) -> bool,
) -> Option<(HalfEdgeId, DVec2, f64)> {
    let mut best: Option<(HalfEdgeId, DVec2, f64)> = None;
    for h in candidates {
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

/// A bounding-volume hierarchy over a cutter's faces, kept in step with the
/// mesh from its log of changed faces, so that finding where the scalpel
/// enters costs O(log n) rather than a scan of every edge. The log is applied
/// when an entry is looked for (or when it grows past [`LOG_LIMIT`]), so steps
/// of an incision in progress only append to it.
/// How many changed faces the entry index lets pile up before it applies them.
pub(crate) const LOG_LIMIT: usize = 4096;

#[derive(Clone, Debug)]
pub(crate) struct EntryIndex {
    bvh: Bvh,
}

impl EntryIndex {
    /// Builds the index and turns on the mesh's change log.
    pub(crate) fn new(mesh: &mut SurfaceMesh, margin: f64) -> Self {
        mesh.track_changed_faces(FaceLog::Spatial, true);
        let mut bvh = mesh.face_bvh(margin);
        bvh.reserve(4096);
        Self { bvh }
    }

    /// The tree over the faces (as of the last sync).
    pub(crate) fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// Reserves room for `faces` more faces.
    pub(crate) fn reserve(&mut self, faces: usize) {
        self.bvh.reserve(faces);
    }

    /// Applies the log if it has grown past [`LOG_LIMIT`] (called after each
    /// step, so the log stays bounded however long an incision lasts).
    pub(crate) fn sync_if_long(&mut self, mesh: &mut SurfaceMesh) {
        if mesh.changed_faces_len(FaceLog::Spatial) > LOG_LIMIT {
            self.sync(mesh);
        }
    }

    /// Applies the faces changed since the last call.
    pub(crate) fn sync(&mut self, mesh: &mut SurfaceMesh) {
        for f in mesh.take_changed_faces(FaceLog::Spatial) {
            if mesh.is_face_alive(f) {
                self.bvh.update(f.0, mesh.face_aabb(f));
            } else {
                self.bvh.remove(f.0);
            }
        }
    }

    /// The boundary half-edges of the faces whose boxes the segment `qp`'s box
    /// overlaps.
    pub(crate) fn boundary_near(&self, mesh: &SurfaceMesh, q: DVec2, p: DVec2) -> Vec<HalfEdgeId> {
        self.boundary_in(mesh, Aabb::around(&[q.extend(0.0), p.extend(0.0)]))
    }

    /// The boundary half-edges of the faces whose boxes come within `r` of
    /// `p` (applying the log first).
    pub(crate) fn boundary_around(
        &mut self,
        mesh: &mut SurfaceMesh,
        p: glam::DVec3,
        r: f64,
    ) -> Vec<HalfEdgeId> {
        self.sync(mesh);
        let r = glam::DVec3::splat(r);
        self.boundary_in(
            mesh,
            Aabb {
                min: p - r,
                max: p + r,
            },
        )
    }

    /// The boundary half-edges of the live faces whose boxes overlap `b`.
    fn boundary_in(&self, mesh: &SurfaceMesh, b: Aabb) -> Vec<HalfEdgeId> {
        let mut out = Vec::new();
        self.bvh.query(b, |f| {
            let f = FaceId(f);
            if !mesh.is_face_alive(f) {
                return;
            }
            for h in mesh.face_halfedges(f) {
                if mesh.face(h.twin()).is_none() {
                    out.push(h.twin());
                }
            }
        });
        out
    }

    /// Whether `p` lies in a triangle of the planar `mesh`, its boundary
    /// included, whichever way the triangle turns (applying the log first).
    pub(crate) fn contains(&mut self, mesh: &mut SurfaceMesh, p: DVec2) -> bool {
        self.sync(mesh);
        let p3 = p.extend(0.0);
        self.bvh.any(Aabb::around(&[p3]), |f| {
            let f = FaceId(f);
            mesh.is_face_alive(f) && {
                let [a, b, c] = mesh.face_positions(f).map(|x| x.truncate());
                let o = [orient2d(a, b, p), orient2d(b, c, p), orient2d(c, a, p)];
                o.iter().all(|&x| x >= 0.0) || o.iter().all(|&x| x <= 0.0)
            }
        })
    }

    /// The triangle of the planar `mesh` that holds `p` (its boundary
    /// included, whichever way it turns), with the barycentric weights of
    /// `p` in it, in the order of its corners (applying the log first).
    pub(crate) fn locate(
        &mut self,
        mesh: &mut SurfaceMesh,
        p: DVec2,
    ) -> Option<(FaceId, [f64; 3])> {
        self.sync(mesh);
        let mut found = None;
        self.bvh.any(Aabb::around(&[p.extend(0.0)]), |f| {
            let f = FaceId(f);
            found = mesh
                .is_face_alive(f)
                .then(|| barycentric_2d(mesh.face_positions(f).map(|x| x.truncate()), p))
                .flatten()
                .map(|w| (f, w));
            found.is_some()
        });
        found
    }

    /// Whether a scalpel moving from `q` to `p` enters `mesh` (applying the
    /// log first): what the cutters answer for [`Cutter::enters`].
    pub(crate) fn enters(&mut self, mesh: &mut SurfaceMesh, q: DVec2, p: DVec2) -> bool {
        self.sync(mesh);
        self.find_entry(mesh, q, p, |_| false).is_some()
    }

    /// [`find_entry`] through the index.
    pub(crate) fn find_entry(
        &self,
        mesh: &SurfaceMesh,
        q: DVec2,
        p: DVec2,
        skip: impl Fn(HalfEdgeId) -> bool,
    ) -> Option<(HalfEdgeId, DVec2, f64)> {
        find_entry_among(mesh, q, p, self.boundary_near(mesh, q, p), skip)
    }
}

/// The barycentric weights of `p` in the triangle `t` when `p` lies in it
/// (its edges included, whichever way it turns; exact sign tests), else
/// `None`.
pub(crate) fn barycentric_2d(t: [DVec2; 3], p: DVec2) -> Option<[f64; 3]> {
    let [a, b, c] = t;
    let o = [orient2d(b, c, p), orient2d(c, a, p), orient2d(a, b, p)];
    let inside = o.iter().all(|&x| x >= 0.0) || o.iter().all(|&x| x <= 0.0);
    let sum = o[0] + o[1] + o[2];
    (inside && sum != 0.0).then(|| o.map(|x| x / sum))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::{SplitMix64, grid};

    /// The index finds exactly the entries a scan of every edge finds, on a
    /// mesh that has been cut (so the index has followed many changes).
    #[test]
    fn the_entry_index_agrees_with_a_full_scan_after_cutting() {
        let mut c = DelaunayCutter::new(grid(8, 8), CutParams::default());
        for stroke in 0..3 {
            let y = 1.5 + 2.3 * stroke as f64;
            for i in 0..=100 {
                c.move_scalpel(DVec2::new(
                    -0.5 + 0.09 * i as f64,
                    y + 0.4 * (i as f64 * 0.2).sin(),
                ));
            }
            c.lift();
        }
        c.sync_index();
        let mut rng = SplitMix64(5);
        let mut entries = 0;
        for _ in 0..2000 {
            let q = DVec2::new(rng.next_f64(), rng.next_f64()) * 10.0 - 1.0;
            let p = q + DVec2::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 3.0;
            let scan = find_entry(c.mesh(), q, p, |_| false);
            let fast = c.index.find_entry(c.mesh(), q, p, |_| false);
            assert_eq!(scan, fast);
            entries += scan.is_some() as usize;
        }
        assert!(entries > 100, "{entries}");
    }
}
