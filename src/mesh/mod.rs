//! The half-edge surface mesh: the kernel every cutter stands on.
//!
//! A [`SurfaceMesh`] is an oriented, manifold triangle mesh with boundary, in
//! 3D with `f64` positions (a planar mesh lives at z = 0). It stores
//!
//! - **vertices** (the paper's *nodes*): a position and one outgoing
//!   half-edge, which for a vertex on the boundary is its outgoing *boundary*
//!   half-edge;
//! - **half-edges** in twin pairs `2k`, `2k + 1` (so `twin = h ^ 1`, as in
//!   spade): an origin vertex, `next` and `prev` within the face (or within
//!   the boundary loop), the face on their left, or none for a boundary
//!   half-edge, and the *corner attributes* of their origin in that face;
//! - **faces**: one half-edge of their three;
//! - **edges** (half-edge pairs): a *locked* flag for constrained edges that
//!   Delaunay repair must never flip, and a *cut* flag for the two boundary
//!   edges a dissection makes of one interior edge (the sides of an
//!   incision, as opposed to the surface's own boundary).
//!
//! # Attributes
//!
//! Texture coordinates are kept **per corner** (on the half-edge leaving the
//! corner's vertex inside the face), so a texture seam, where one position
//! has two texture coordinates, is a single vertex for topology with two
//! corner values. Every operation that makes a vertex interpolates the corner
//! values of the face or edge it lies in; operations that would mix two sides
//! of a seam (a flip across a seam edge, a collapse of a seam vertex) are
//! refused with a reason, so a textured skin stays textured while it is cut.
//! A vertex's texture coordinate is [`SurfaceMesh::vertex_uv`].
//!
//! # Deletion and handles
//!
//! Deletion uses **tombstones and free lists**: a removed element's slot is
//! marked dead and pushed on a free list; a later insertion may reuse it. A
//! handle therefore stays valid, and means the same element, for as long as
//! that element lives; a handle to a removed element is invalid (accessors
//! panic on it in debug builds, and [`SurfaceMesh::is_vertex_alive`] and
//! friends say so), and may later name a new element. Nothing is ever moved
//! by an operation, so a cutter can keep handles across scalpel steps.
//! [`SurfaceMesh::compact`] squeezes out the tombstones between cuts and
//! returns the old-to-new maps; it is a global rebuild and never runs on the
//! path of a scalpel step.
//!
//! # Operations
//!
//! Each topological operation has its check, which says why it refuses, and
//! the operation asserts the check (the pmp-library habit):
//! [`can_flip`](SurfaceMesh::can_flip)/[`flip`](SurfaceMesh::flip),
//! [`can_split_edge`](SurfaceMesh::can_split_edge)/[`split_edge`](SurfaceMesh::split_edge),
//! [`can_insert_in_face`](SurfaceMesh::can_insert_in_face)/[`insert_in_face`](SurfaceMesh::insert_in_face),
//! [`can_collapse`](SurfaceMesh::can_collapse)/[`collapse`](SurfaceMesh::collapse),
//! [`can_dissect`](SurfaceMesh::can_dissect)/[`dissect`](SurfaceMesh::dissect),
//! [`remove_vertex`](SurfaceMesh::remove_vertex) (which undoes itself when it
//! cannot finish), and [`lock_edge`](SurfaceMesh::lock_edge). After any of
//! them [`validate`](SurfaceMesh::validate) holds.

mod build;
pub mod delaunay;
mod error;
pub mod generate;
mod handles;
pub mod io;
pub mod metrics;
mod ops;
pub mod reference;
mod remove;
pub mod repair;
pub mod svg;
mod validate;

pub use build::{BuildOptions, TriangleSoup};
pub use error::MeshError;
pub use handles::{EdgeId, FaceId, HalfEdgeId, VertexId};
pub use ops::{
    CollapseRefusal, DissectRefusal, Dissection, FlipRefusal, InsertRefusal, SplitRefusal,
};
pub use remove::{Removal, RemoveRefusal};
pub use repair::{RepairReport, RepairedSoup, repair};
pub use validate::ValidationError;

use crate::util::blocks::Blocks;
use glam::{DVec2, DVec3};

const INVALID_HALFEDGE: HalfEdgeId = HalfEdgeId(u32::MAX);

#[derive(Clone, Debug)]
struct Vertex {
    position: DVec3,
    halfedge: HalfEdgeId,
    alive: bool,
}

#[derive(Clone, Debug)]
struct HalfEdge {
    origin: VertexId,
    next: HalfEdgeId,
    prev: HalfEdgeId,
    face: Option<FaceId>,
    /// Texture coordinate of the corner at `origin` in `face`.
    uv: DVec2,
}

#[derive(Clone, Debug)]
struct Face {
    halfedge: HalfEdgeId,
    alive: bool,
}

#[derive(Clone, Copy, Debug, Default)]
struct EdgeFlags {
    alive: bool,
    locked: bool,
    /// A side of an incision: one of the two boundary edges a dissection
    /// made (or a part of one).
    cut: bool,
}

/// An oriented manifold triangle mesh with boundary; see the [module
/// docs](self) for its layout, attributes and deletion rules.
#[derive(Clone, Debug, Default)]
pub struct SurfaceMesh {
    vertices: Blocks<Vertex>,
    halfedges: Blocks<HalfEdge>,
    edges: Blocks<EdgeFlags>,
    faces: Blocks<Face>,
    free_vertices: Vec<VertexId>,
    free_edges: Vec<EdgeId>,
    free_faces: Vec<FaceId>,
    live_vertices: usize,
    live_edges: usize,
    live_faces: usize,
    has_uvs: bool,
    /// Every edge that was made a cut edge, in order (an edge slot may be
    /// listed more than once, or after it died: readers check the flag).
    cut_list: Blocks<EdgeId>,
    /// For each [`FaceLog`] that is on, the faces made, changed or freed
    /// since its last [`SurfaceMesh::take_changed_faces`].
    changed: [Option<Vec<FaceId>>; 2],
}

/// A record of the faces that operations make, change or free, kept for one
/// reader of the mesh, so that it can keep something of its own in step
/// without rebuilding it. Each reader has its own log; a face is recorded in
/// every log that is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaceLog {
    /// For a spatial index over the faces (the cutters' entry index).
    Spatial = 0,
    /// For a copy of the mesh kept elsewhere (the plugin's rendered mesh).
    Mirror = 1,
}

impl SurfaceMesh {
    // ----- counts and liveness ------------------------------------------------

    /// The number of live vertices.
    pub fn vertex_count(&self) -> usize {
        self.live_vertices
    }

    /// The number of live edges.
    pub fn edge_count(&self) -> usize {
        self.live_edges
    }

    /// The number of live triangles.
    pub fn face_count(&self) -> usize {
        self.live_faces
    }

    /// Whether the mesh was built with texture coordinates.
    pub fn has_uvs(&self) -> bool {
        self.has_uvs
    }

    /// Whether `v` names a live vertex.
    pub fn is_vertex_alive(&self, v: VertexId) -> bool {
        self.vertices.get(v.index()).is_some_and(|x| x.alive)
    }

    /// Whether `e` names a live edge.
    pub fn is_edge_alive(&self, e: EdgeId) -> bool {
        self.edges.get(e.index()).is_some_and(|x| x.alive)
    }

    /// Whether `f` names a live face.
    pub fn is_face_alive(&self, f: FaceId) -> bool {
        self.faces.get(f.index()).is_some_and(|x| x.alive)
    }

    /// Whether `h` names a live half-edge.
    pub fn is_halfedge_alive(&self, h: HalfEdgeId) -> bool {
        self.is_edge_alive(h.edge())
    }

    /// The number of vertex slots, live or dead (handles are below this).
    pub fn vertex_capacity(&self) -> usize {
        self.vertices.len()
    }

    /// The number of edge slots, live or dead.
    pub fn edge_capacity(&self) -> usize {
        self.edges.len()
    }

    /// The number of face slots, live or dead.
    pub fn face_capacity(&self) -> usize {
        self.faces.len()
    }

    // ----- iteration ------------------------------------------------------------

    /// The live vertices, in handle order.
    pub fn vertices(&self) -> impl Iterator<Item = VertexId> + '_ {
        (0..self.vertices.len())
            .filter(|&i| self.vertices[i].alive)
            .map(VertexId::from_index)
    }

    /// The live edges, in handle order.
    pub fn edges(&self) -> impl Iterator<Item = EdgeId> + '_ {
        (0..self.edges.len())
            .filter(|&i| self.edges[i].alive)
            .map(EdgeId::from_index)
    }

    /// The live half-edges, in handle order.
    pub fn halfedges(&self) -> impl Iterator<Item = HalfEdgeId> + '_ {
        self.edges().flat_map(|e| e.halfedges())
    }

    /// The live faces, in handle order.
    pub fn faces(&self) -> impl Iterator<Item = FaceId> + '_ {
        (0..self.faces.len())
            .filter(|&i| self.faces[i].alive)
            .map(FaceId::from_index)
    }

    // ----- vertex data ------------------------------------------------------------

    /// The position of `v`.
    pub fn position(&self, v: VertexId) -> DVec3 {
        self.vertices[v.index()].position
    }

    /// Moves `v` to `p` without any check: the caller (a cutter moving its
    /// active node) is responsible for not inverting a triangle, and can ask
    /// [`SurfaceMesh::can_move_vertex`] first.
    pub fn set_position(&mut self, v: VertexId, p: DVec3) {
        self.vertices[v.index()].position = p;
        let start = self.vertices[v.index()].halfedge;
        if self.changed.iter().any(Option::is_some) && start != INVALID_HALFEDGE {
            // The faces around v, without borrowing the whole mesh.
            let mut h = start;
            for _ in 0..self.halfedges.len() {
                if let Some(f) = self.halfedges[h.index()].face {
                    for log in self.changed.iter_mut().flatten() {
                        log.push(f);
                    }
                }
                h = self.halfedges[h.index()].prev.twin();
                if h == start {
                    break;
                }
            }
        }
    }

    /// Starts (or stops) recording in `log` which faces operations make,
    /// change or free (moving a vertex changes the faces around it, and so
    /// does setting a corner's texture coordinate). Starting empties the log.
    pub fn track_changed_faces(&mut self, log: FaceLog, on: bool) {
        self.changed[log as usize] = on.then(Vec::new);
    }

    /// Whether `log` is recording.
    pub fn tracks_changed_faces(&self, log: FaceLog) -> bool {
        self.changed[log as usize].is_some()
    }

    /// How many faces `log` holds.
    pub fn changed_faces_len(&self, log: FaceLog) -> usize {
        self.changed[log as usize].as_ref().map_or(0, Vec::len)
    }

    /// The faces recorded in `log` since its last call (possibly with
    /// repeats; a freed face is no longer alive, and its slot may have been
    /// used again since). Empty when `log` is not recording.
    pub fn take_changed_faces(&mut self, log: FaceLog) -> Vec<FaceId> {
        match &mut self.changed[log as usize] {
            Some(log) => std::mem::take(log),
            None => Vec::new(),
        }
    }

    /// Records `f` in every log that is on.
    pub(crate) fn log_face(&mut self, f: FaceId) {
        for log in self.changed.iter_mut().flatten() {
            log.push(f);
        }
    }

    /// Whether moving `v` to `p` keeps every triangle around `v` oriented as it
    /// is now and non-degenerate.
    pub fn can_move_vertex(&self, v: VertexId, p: DVec3) -> bool {
        // The corners' positions are looked up once per triangle, for its
        // present orientation and for the moved one (this is in every scalpel
        // step's inner loop).
        self.outgoing(v).all(|h| {
            let Some(f) = self.face(h) else { return true };
            let corners = self.face_vertices(f);
            let now = corners.map(|x| self.position(x));
            let reference = Self::orientation_of(now);
            let [a, b, c] = std::array::from_fn(|i| if corners[i] == v { p } else { now[i] });
            crate::geom::keeps_orientation(a, b, c, reference)
        })
    }

    /// One outgoing half-edge of `v`; for a boundary vertex, its outgoing
    /// boundary half-edge.
    pub fn vertex_halfedge(&self, v: VertexId) -> HalfEdgeId {
        self.vertices[v.index()].halfedge
    }

    /// Whether `v` lies on the boundary.
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        self.is_boundary_halfedge(self.vertex_halfedge(v))
    }

    /// The texture coordinate of `v`: that of one of its corners. On a seam the
    /// corners differ; use [`SurfaceMesh::corner_uv`] there.
    pub fn vertex_uv(&self, v: VertexId) -> DVec2 {
        self.outgoing(v)
            .find(|&h| self.face(h).is_some())
            .map(|h| self.corner_uv(h))
            .unwrap_or_default()
    }

    /// Sets the texture coordinate of every corner of `v` (nothing for a
    /// mesh without texture coordinates). For a vertex off any seam, such as
    /// one a cutter made or moved.
    pub fn set_vertex_uv(&mut self, v: VertexId, uv: DVec2) {
        if !self.has_uvs {
            return;
        }
        let spokes: Vec<HalfEdgeId> = self.outgoing(v).collect();
        for h in spokes {
            if self.face(h).is_some() {
                self.set_corner_uv(h, uv);
            }
        }
    }

    /// Whether the corners of `v` carry more than one texture coordinate.
    pub fn is_seam_vertex(&self, v: VertexId) -> bool {
        if !self.has_uvs {
            return false;
        }
        let mut corners = self
            .outgoing(v)
            .filter(|&h| self.face(h).is_some())
            .map(|h| self.corner_uv(h));
        let Some(first) = corners.next() else {
            return false;
        };
        corners.any(|uv| uv != first)
    }

    /// The number of edges at `v`.
    pub fn degree(&self, v: VertexId) -> usize {
        self.outgoing(v).count()
    }

    /// The outgoing half-edges of `v`, counter-clockwise (seen from the side
    /// the normals point to). For a boundary vertex the first one is its
    /// outgoing boundary half-edge, followed by the spokes in order across the
    /// fan.
    pub fn outgoing(&self, v: VertexId) -> OutgoingIter<'_> {
        let start = self.vertex_halfedge(v);
        OutgoingIter {
            mesh: self,
            start,
            current: Some(start),
            guard: 0,
        }
    }

    /// The vertices adjacent to `v`, in the order of [`SurfaceMesh::outgoing`].
    pub fn neighbours(&self, v: VertexId) -> impl Iterator<Item = VertexId> + '_ {
        self.outgoing(v).map(|h| self.target(h))
    }

    /// The faces around `v`, counter-clockwise.
    pub fn vertex_faces(&self, v: VertexId) -> impl Iterator<Item = FaceId> + '_ {
        self.outgoing(v).filter_map(|h| self.face(h))
    }

    /// The half-edge from `a` to `b`, if the edge exists.
    pub fn find_halfedge(&self, a: VertexId, b: VertexId) -> Option<HalfEdgeId> {
        self.outgoing(a).find(|&h| self.target(h) == b)
    }

    // ----- half-edge data ------------------------------------------------------------

    /// The vertex `h` leaves.
    pub fn origin(&self, h: HalfEdgeId) -> VertexId {
        self.halfedges[h.index()].origin
    }

    /// The vertex `h` points to.
    pub fn target(&self, h: HalfEdgeId) -> VertexId {
        self.halfedges[h.twin().index()].origin
    }

    /// The next half-edge in the face (or boundary loop) of `h`.
    pub fn next(&self, h: HalfEdgeId) -> HalfEdgeId {
        self.halfedges[h.index()].next
    }

    /// The previous half-edge in the face (or boundary loop) of `h`.
    pub fn prev(&self, h: HalfEdgeId) -> HalfEdgeId {
        self.halfedges[h.index()].prev
    }

    /// The face on the left of `h`, or `None` for a boundary half-edge.
    pub fn face(&self, h: HalfEdgeId) -> Option<FaceId> {
        self.halfedges[h.index()].face
    }

    /// Whether `h` is a boundary half-edge (no face on its left).
    pub fn is_boundary_halfedge(&self, h: HalfEdgeId) -> bool {
        self.face(h).is_none()
    }

    /// Whether edge `e` lies on the boundary (one of its half-edges has no face).
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        let [h, t] = e.halfedges();
        self.face(h).is_none() || self.face(t).is_none()
    }

    /// The texture coordinate of the corner at `origin(h)` in `face(h)`.
    pub fn corner_uv(&self, h: HalfEdgeId) -> DVec2 {
        self.halfedges[h.index()].uv
    }

    /// Sets the texture coordinate of the corner at `origin(h)` in `face(h)`.
    pub fn set_corner_uv(&mut self, h: HalfEdgeId, uv: DVec2) {
        self.halfedges[h.index()].uv = uv;
        if let Some(f) = self.halfedges[h.index()].face {
            self.log_face(f);
        }
    }

    /// The two endpoints of edge `e` (origin and target of its first half-edge).
    pub fn edge_vertices(&self, e: EdgeId) -> [VertexId; 2] {
        let h = e.halfedge();
        [self.origin(h), self.target(h)]
    }

    /// The length of edge `e`.
    pub fn edge_length(&self, e: EdgeId) -> f64 {
        let [a, b] = self.edge_vertices(e);
        (self.position(a) - self.position(b)).length()
    }

    /// Whether edge `e` is locked (a constrained edge that Delaunay repair must
    /// never flip).
    pub fn is_locked(&self, e: EdgeId) -> bool {
        self.edges[e.index()].locked
    }

    /// Whether edge `e` is a side of an incision: one of the two boundary
    /// edges that [`SurfaceMesh::dissect_path`] made of an interior edge, or
    /// a part of one (the surface's own boundary is not cut).
    pub fn is_cut_edge(&self, e: EdgeId) -> bool {
        self.edges[e.index()].cut
    }

    /// Whether vertex `v` lies on a side of an incision (an end of a cut
    /// edge).
    pub fn is_cut_vertex(&self, v: VertexId) -> bool {
        self.is_boundary_vertex(v) && self.outgoing(v).any(|h| self.is_cut_edge(h.edge()))
    }

    /// Every live cut edge, each once, in the order they were cut: the sides
    /// of every incision. Costs the number of edges ever cut, not the size of
    /// the mesh.
    pub fn cut_edges(&self) -> Vec<EdgeId> {
        let mut seen = rustc_hash::FxHashSet::with_capacity_and_hasher(
            self.cut_list.len(),
            Default::default(),
        );
        self.cut_list
            .iter()
            .copied()
            .filter(|&e| self.is_edge_alive(e) && self.is_cut_edge(e) && seen.insert(e))
            .collect()
    }

    /// Makes `e` a cut edge (or not).
    pub(crate) fn set_cut(&mut self, e: EdgeId, cut: bool) {
        if cut && !self.edges[e.index()].cut {
            self.cut_list.push(e);
        }
        self.edges[e.index()].cut = cut;
    }

    /// Whether edge `e` is a texture seam: a corner at one of its ends has
    /// different texture coordinates in its two faces.
    pub fn is_seam_edge(&self, e: EdgeId) -> bool {
        if !self.has_uvs {
            return false;
        }
        let [h, t] = e.halfedges();
        if self.face(h).is_none() || self.face(t).is_none() {
            return false;
        }
        self.corner_uv(h) != self.corner_uv(self.next(t))
            || self.corner_uv(t) != self.corner_uv(self.next(h))
    }

    // ----- face data ------------------------------------------------------------

    /// One half-edge of face `f`.
    pub fn face_halfedge(&self, f: FaceId) -> HalfEdgeId {
        self.faces[f.index()].halfedge
    }

    /// The three half-edges of `f`, starting at [`SurfaceMesh::face_halfedge`].
    pub fn face_halfedges(&self, f: FaceId) -> [HalfEdgeId; 3] {
        let h0 = self.face_halfedge(f);
        let h1 = self.next(h0);
        [h0, h1, self.next(h1)]
    }

    /// The three corners of `f`, counter-clockwise.
    pub fn face_vertices(&self, f: FaceId) -> [VertexId; 3] {
        self.face_halfedges(f).map(|h| self.origin(h))
    }

    /// The bounding box of `f`.
    pub fn face_aabb(&self, f: FaceId) -> crate::geom::bvh::Aabb {
        crate::geom::bvh::Aabb::around(&self.face_positions(f))
    }

    /// A bounding-volume hierarchy over the live faces (leaves fattened by
    /// `margin`), indexed by face handle.
    pub fn face_bvh(&self, margin: f64) -> crate::geom::bvh::Bvh {
        let items: Vec<(u32, crate::geom::bvh::Aabb)> =
            self.faces().map(|f| (f.0, self.face_aabb(f))).collect();
        crate::geom::bvh::Bvh::build(margin, &items)
    }

    /// The quad around interior edge `e`: its ends `a` (origin of its first
    /// half-edge) and `b`, and the corners `c` and `d` opposite it in the
    /// triangles left and right of `a → b` (`None` for a boundary edge).
    /// Flipping `e` would join `c` and `d`.
    #[inline(always)]
    pub fn edge_quad(&self, e: EdgeId) -> Option<[DVec3; 4]> {
        if self.is_boundary_edge(e) {
            return None;
        }
        let h = e.halfedge();
        let t = h.twin();
        Some([
            self.position(self.origin(h)),
            self.position(self.target(h)),
            self.position(self.origin(self.prev(h))),
            self.position(self.origin(self.prev(t))),
        ])
    }

    /// The three corner positions of `f`.
    pub fn face_positions(&self, f: FaceId) -> [DVec3; 3] {
        self.face_vertices(f).map(|v| self.position(v))
    }

    /// The non-normalized normal of `f` (twice its area in length).
    pub fn face_normal(&self, f: FaceId) -> DVec3 {
        let [a, b, c] = self.face_positions(f);
        crate::geom::triangle_normal(a, b, c)
    }

    /// The orientation of `f` for the checks that refuse to invert a triangle:
    /// in the plane (z = 0) exactly `±z` by [`orient2d`](crate::geom::orient2d)
    /// (a rounded cross product can have the wrong sign on a nearly flat
    /// triangle), otherwise the unit normal.
    pub fn reference_normal(&self, f: FaceId) -> DVec3 {
        Self::orientation_of(self.face_positions(f))
    }

    /// [`SurfaceMesh::reference_normal`] of a triangle with corners `[a, b, c]`.
    fn orientation_of([a, b, c]: [DVec3; 3]) -> DVec3 {
        if a.z == 0.0 && b.z == 0.0 && c.z == 0.0 {
            DVec3::new(
                0.0,
                0.0,
                crate::geom::orient2d(a.truncate(), b.truncate(), c.truncate()).signum(),
            )
        } else {
            crate::geom::triangle_normal(a, b, c).normalize_or_zero()
        }
    }

    /// The area of `f`.
    pub fn face_area(&self, f: FaceId) -> f64 {
        0.5 * self.face_normal(f).length()
    }

    /// The three interior angles of `f`, at the corners of
    /// [`SurfaceMesh::face_vertices`], in radians.
    pub fn face_angles(&self, f: FaceId) -> [f64; 3] {
        let [a, b, c] = self.face_positions(f);
        crate::geom::triangle_angles(a, b, c)
    }

    /// The texture coordinates of the three corners of `f`.
    pub fn face_uvs(&self, f: FaceId) -> [DVec2; 3] {
        self.face_halfedges(f).map(|h| self.corner_uv(h))
    }

    /// The point with barycentric coordinates `w` in `f`, and its interpolated
    /// texture coordinate.
    pub fn face_point(&self, f: FaceId, w: [f64; 3]) -> (DVec3, DVec2) {
        let [a, b, c] = self.face_positions(f);
        let [ua, ub, uc] = self.face_uvs(f);
        (
            a * w[0] + b * w[1] + c * w[2],
            ua * w[0] + ub * w[1] + uc * w[2],
        )
    }

    /// Whether every vertex lies in the plane z = 0 (a 2D mesh).
    pub fn is_planar(&self) -> bool {
        self.vertices().all(|v| self.position(v).z == 0.0)
    }

    /// Whether the mesh has no boundary.
    pub fn is_closed(&self) -> bool {
        self.halfedges().all(|h| self.face(h).is_some())
    }

    /// The boundary half-edges, one loop after another (each loop in `next`
    /// order).
    pub fn boundary_loops(&self) -> Vec<Vec<HalfEdgeId>> {
        let mut seen = vec![false; self.halfedges.len()];
        let mut loops = Vec::new();
        for h in self.halfedges() {
            if self.face(h).is_some() || seen[h.index()] {
                continue;
            }
            let mut lp = Vec::new();
            let mut x = h;
            loop {
                seen[x.index()] = true;
                lp.push(x);
                x = self.next(x);
                if x == h || lp.len() > self.halfedges.len() {
                    break;
                }
            }
            loops.push(lp);
        }
        loops
    }

    /// Reserves room for at least `vertices`, `edges` and `faces` more
    /// elements, so that the operations of the next steps never reallocate
    /// (a reallocation copies the whole mesh: a hitch in a haptic loop).
    /// Cutters call this when they are made (it may copy the tables once); a
    /// clone keeps the room.
    pub fn reserve(&mut self, vertices: usize, edges: usize, faces: usize) {
        self.vertices.reserve(vertices);
        self.edges.reserve(edges);
        self.halfedges.reserve(2 * edges);
        self.faces.reserve(faces);
    }

    // ----- compaction ------------------------------------------------------------

    /// Squeezes out dead slots, renumbering the live elements in their current
    /// order. Returns the maps from old to new handles (`None` for dead
    /// slots). A global rebuild: call it between cuts, never during one. The
    /// face logs are emptied, since every handle they held is renumbered: a
    /// reader keeping something in step must rebuild it.
    pub fn compact(&mut self) -> Compaction {
        let mut vmap = vec![None; self.vertices.len()];
        let mut emap = vec![None; self.edges.len()];
        let mut fmap = vec![None; self.faces.len()];
        let mut n = 0;
        for (i, v) in self.vertices.iter().enumerate() {
            if v.alive {
                vmap[i] = Some(VertexId::from_index(n));
                n += 1;
            }
        }
        n = 0;
        for (i, e) in self.edges.iter().enumerate() {
            if e.alive {
                emap[i] = Some(EdgeId::from_index(n));
                n += 1;
            }
        }
        n = 0;
        for (i, f) in self.faces.iter().enumerate() {
            if f.alive {
                fmap[i] = Some(FaceId::from_index(n));
                n += 1;
            }
        }
        let map_h = |h: HalfEdgeId| -> HalfEdgeId {
            let e = emap[h.edge().index()].expect("bevy_incision bug: live link to a dead edge");
            HalfEdgeId((e.0 << 1) | (h.0 & 1))
        };
        let vertices = self
            .vertices
            .iter()
            .filter(|v| v.alive)
            .map(|v| Vertex {
                position: v.position,
                halfedge: map_h(v.halfedge),
                alive: true,
            })
            .collect();
        let mut halfedges = Blocks::default();
        let mut edges = Blocks::default();
        halfedges.reserve(self.halfedges.len());
        edges.reserve(self.edges.len());
        for (i, e) in self.edges.iter().enumerate() {
            if !e.alive {
                continue;
            }
            edges.push(*e);
            for h in EdgeId::from_index(i).halfedges() {
                let x = &self.halfedges[h.index()];
                halfedges.push(HalfEdge {
                    origin: vmap[x.origin.index()].expect("bevy_incision bug: dead origin"),
                    next: map_h(x.next),
                    prev: map_h(x.prev),
                    face: x
                        .face
                        .map(|f| fmap[f.index()].expect("bevy_incision bug: dead face")),
                    uv: x.uv,
                });
            }
        }
        let faces = self
            .faces
            .iter()
            .filter(|f| f.alive)
            .map(|f| Face {
                halfedge: map_h(f.halfedge),
                alive: true,
            })
            .collect();
        self.vertices = vertices;
        self.halfedges = halfedges;
        self.edges = edges;
        self.faces = faces;
        self.free_vertices.clear();
        self.free_edges.clear();
        self.free_faces.clear();
        self.cut_list = Blocks::default();
        for i in 0..self.edges.len() {
            if self.edges[i].cut {
                self.cut_list.push(EdgeId::from_index(i));
            }
        }
        for log in self.changed.iter_mut().flatten() {
            log.clear();
        }
        Compaction {
            vertices: vmap,
            edges: emap,
            faces: fmap,
        }
    }

    // ----- allocation (crate-internal) ------------------------------------------

    fn alloc_vertex(&mut self, position: DVec3) -> VertexId {
        self.live_vertices += 1;
        let data = Vertex {
            position,
            halfedge: INVALID_HALFEDGE,
            alive: true,
        };
        if let Some(v) = self.free_vertices.pop() {
            self.vertices[v.index()] = data;
            v
        } else {
            self.vertices.push(data);
            VertexId::from_index(self.vertices.len() - 1)
        }
    }

    /// A new edge pair; both half-edges start as self-loops with no face.
    fn alloc_edge(&mut self) -> EdgeId {
        self.live_edges += 1;
        let e = if let Some(e) = self.free_edges.pop() {
            e
        } else {
            self.edges.push(EdgeFlags::default());
            let blank = HalfEdge {
                origin: VertexId(u32::MAX),
                next: INVALID_HALFEDGE,
                prev: INVALID_HALFEDGE,
                face: None,
                uv: DVec2::ZERO,
            };
            self.halfedges.push(blank.clone());
            self.halfedges.push(blank);
            EdgeId::from_index(self.edges.len() - 1)
        };
        self.edges[e.index()] = EdgeFlags {
            alive: true,
            locked: false,
            cut: false,
        };
        for h in e.halfedges() {
            let x = &mut self.halfedges[h.index()];
            x.next = h;
            x.prev = h;
            x.face = None;
            x.uv = DVec2::ZERO;
        }
        e
    }

    fn alloc_face(&mut self, halfedge: HalfEdgeId) -> FaceId {
        self.live_faces += 1;
        let data = Face {
            halfedge,
            alive: true,
        };
        if let Some(f) = self.free_faces.pop() {
            self.faces[f.index()] = data;
            f
        } else {
            self.faces.push(data);
            FaceId::from_index(self.faces.len() - 1)
        }
    }

    fn free_vertex(&mut self, v: VertexId) {
        debug_assert!(self.vertices[v.index()].alive);
        self.vertices[v.index()].alive = false;
        self.vertices[v.index()].halfedge = INVALID_HALFEDGE;
        self.free_vertices.push(v);
        self.live_vertices -= 1;
    }

    fn free_edge(&mut self, e: EdgeId) {
        debug_assert!(self.edges[e.index()].alive);
        self.edges[e.index()] = EdgeFlags::default();
        self.free_edges.push(e);
        self.live_edges -= 1;
    }

    fn free_face(&mut self, f: FaceId) {
        debug_assert!(self.faces[f.index()].alive);
        self.log_face(f);
        self.faces[f.index()].alive = false;
        self.free_faces.push(f);
        self.live_faces -= 1;
    }

    fn link(&mut self, a: HalfEdgeId, b: HalfEdgeId) {
        self.halfedges[a.index()].next = b;
        self.halfedges[b.index()].prev = a;
    }

    fn set_origin(&mut self, h: HalfEdgeId, v: VertexId) {
        self.halfedges[h.index()].origin = v;
    }

    fn set_face(&mut self, h: HalfEdgeId, f: Option<FaceId>) {
        self.halfedges[h.index()].face = f;
    }

    /// Makes the three half-edges one triangle `f` (linked in the given order).
    fn make_triangle(&mut self, f: FaceId, hs: [HalfEdgeId; 3]) {
        self.link(hs[0], hs[1]);
        self.link(hs[1], hs[2]);
        self.link(hs[2], hs[0]);
        for h in hs {
            self.set_face(h, Some(f));
        }
        self.faces[f.index()].halfedge = hs[0];
        self.log_face(f);
    }

    /// Points `v` at `candidate` (an outgoing half-edge), then moves it to the
    /// outgoing boundary half-edge if `v` has one, restoring the anchor rule.
    fn reanchor(&mut self, v: VertexId, candidate: HalfEdgeId) {
        debug_assert_eq!(self.origin(candidate), v);
        self.vertices[v.index()].halfedge = candidate;
        if let Some(b) = self.outgoing(v).find(|&h| self.face(h).is_none()) {
            self.vertices[v.index()].halfedge = b;
        }
    }
}

/// The old-to-new handle maps of [`SurfaceMesh::compact`].
#[derive(Clone, Debug, Default)]
pub struct Compaction {
    /// New handle of each old vertex slot (`None`: it was dead).
    pub vertices: Vec<Option<VertexId>>,
    /// New handle of each old edge slot.
    pub edges: Vec<Option<EdgeId>>,
    /// New handle of each old face slot.
    pub faces: Vec<Option<FaceId>>,
}

/// Iterator over the outgoing half-edges of a vertex; see
/// [`SurfaceMesh::outgoing`].
pub struct OutgoingIter<'a> {
    mesh: &'a SurfaceMesh,
    start: HalfEdgeId,
    current: Option<HalfEdgeId>,
    guard: usize,
}

impl Iterator for OutgoingIter<'_> {
    type Item = HalfEdgeId;

    fn next(&mut self) -> Option<HalfEdgeId> {
        let h = self.current?;
        // Rotate counter-clockwise: the twin of the previous half-edge.
        let n = self.mesh.prev(h).twin();
        self.guard += 1;
        self.current = if n == self.start || self.guard > self.mesh.halfedges.len() {
            None
        } else {
            Some(n)
        };
        Some(h)
    }
}
