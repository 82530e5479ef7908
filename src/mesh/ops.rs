//! Topological operations, each with its check.
//!
//! A check (`can_*`) returns why it refuses; the operation asserts its check,
//! so a refused operation is a bug in the caller and never corrupts the mesh.
//! Geometric refusals (a triangle that would invert or become flat) are made
//! with [`geom::keeps_orientation`](crate::geom::keeps_orientation): exact in
//! the plane, relative on a surface.

use super::{EdgeId, FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use crate::geom;
use glam::DVec3;
use thiserror::Error;

/// Why an edge flip is refused.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
pub enum FlipRefusal {
    /// The edge is not live.
    #[error("edge is not live")]
    Dead,
    /// A boundary edge has one triangle; there is nothing to flip it in.
    #[error("boundary edges cannot be flipped")]
    Boundary,
    /// The edge is locked (a constrained edge, such as a cut edge in progress).
    #[error("edge is locked")]
    Locked,
    /// The edge is a texture seam: flipping it would stretch one triangle over
    /// two texture charts.
    #[error("edge is a texture seam")]
    UvSeam,
    /// Figure 5.9: the new edge already exists elsewhere in the complex, so the
    /// flip would make a non-manifold mesh.
    #[error("the flipped edge already exists (Figure 5.9)")]
    NewEdgeExists,
    /// The quadrilateral is not convex (or the result is flat): a new triangle
    /// would be inverted or degenerate.
    #[error("a new triangle would be inverted or degenerate")]
    WouldInvert,
}

/// Why an edge split is refused.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
pub enum SplitRefusal {
    /// The edge is not live.
    #[error("edge is not live")]
    Dead,
    /// The point is not finite.
    #[error("the split point is not finite")]
    NotFinite,
    /// A new triangle would be inverted or degenerate (the point coincides
    /// with an end of the edge, or lies off the edge so far that a triangle
    /// flips).
    #[error("a new triangle would be inverted or degenerate")]
    WouldInvert,
}

/// Why inserting a point into a triangle is refused.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
pub enum InsertRefusal {
    /// The face is not live.
    #[error("face is not live")]
    Dead,
    /// The point is not finite.
    #[error("the point is not finite")]
    NotFinite,
    /// The point is not strictly inside the triangle: a new triangle would be
    /// inverted or degenerate.
    #[error("the point is not strictly inside the triangle")]
    WouldInvert,
}

/// Why an edge collapse is refused.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
pub enum CollapseRefusal {
    /// The edge is not live.
    #[error("edge is not live")]
    Dead,
    /// The edge is locked.
    #[error("edge is locked")]
    Locked,
    /// Both ends are on the boundary but the edge is not: the collapse would
    /// pinch the surface into a non-manifold vertex.
    #[error("both ends lie on the boundary but the edge is interior")]
    PinchesBoundary,
    /// A triangle of the edge has both its other edges on the boundary: the
    /// collapse would leave a dangling edge.
    #[error("a triangle of the edge would leave a dangling edge")]
    DanglingEdge,
    /// The link condition fails: the two ends have a common neighbour other
    /// than the vertices opposite the edge.
    #[error("the link condition fails")]
    LinkCondition,
    /// The collapse would make two triangles with the same corners.
    #[error("the collapse would duplicate a triangle")]
    DuplicateFace,
    /// The removed vertex is on a texture seam, or the edge crosses one.
    #[error("the collapse would mix texture charts")]
    UvSeam,
    /// A surviving triangle would be inverted or become flat.
    #[error("a triangle would be inverted or become flat")]
    WouldInvert,
}

/// Why dissecting an edge is refused.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
pub enum DissectRefusal {
    /// The edge is not live.
    #[error("edge is not live")]
    Dead,
    /// The edge is already on the boundary (already open).
    #[error("the edge is already on the boundary")]
    Boundary,
    /// The path names an edge twice.
    #[error("the path names an edge twice")]
    Repeated,
    /// Both ends of an edge are interior nodes that no other opened edge
    /// reaches: the opening would be a hole bounded by two copies of one edge.
    /// Open a path of two or more edges, or one that starts at the boundary.
    #[error("the opening would be a hole bounded by two copies of one edge")]
    ClosedSlit,
}

impl SurfaceMesh {
    // ----- flip ------------------------------------------------------------

    /// Whether edge `e` can be flipped, or why not.
    pub fn can_flip(&self, e: EdgeId) -> Result<(), FlipRefusal> {
        if !self.is_edge_alive(e) {
            return Err(FlipRefusal::Dead);
        }
        if self.is_boundary_edge(e) {
            return Err(FlipRefusal::Boundary);
        }
        if self.is_locked(e) {
            return Err(FlipRefusal::Locked);
        }
        if self.is_seam_edge(e) {
            return Err(FlipRefusal::UvSeam);
        }
        let h = e.halfedge();
        let t = h.twin();
        let (a, b) = (self.origin(h), self.target(h));
        let c = self.origin(self.prev(h));
        let d = self.origin(self.prev(t));
        if c == d || self.find_halfedge(c, d).is_some() {
            return Err(FlipRefusal::NewEdgeExists);
        }
        let reference = self.reference_normal(self.face(h).unwrap())
            + self.reference_normal(self.face(t).unwrap());
        let (pa, pb, pc, pd) = (
            self.position(a),
            self.position(b),
            self.position(c),
            self.position(d),
        );
        if !geom::keeps_orientation(pa, pd, pc, reference)
            || !geom::keeps_orientation(pd, pb, pc, reference)
        {
            return Err(FlipRefusal::WouldInvert);
        }
        Ok(())
    }

    /// Flips edge `e` in its quadrilateral; the edge keeps its handle.
    ///
    /// ```text
    ///        c                    c
    ///      / | \                / | \
    ///     /  |  \              /  |  \
    ///    a   |   b    ==>     a---+---b      (Figure 5.3)
    ///     \  |  /              \  |  /
    ///      \ | /                \ | /
    ///        d                    d
    ///   before: edge a–b       after: edge c–d
    /// ```
    /// (drawn with `ab` vertical before and `cd` vertical after, turned a
    /// quarter for space). Panics if [`SurfaceMesh::can_flip`] refuses.
    pub fn flip(&mut self, e: EdgeId) {
        if let Err(why) = self.can_flip(e) {
            panic!("bevy_incision bug: flip of {e:?} refused: {why}");
        }
        self.flip_unchecked(e);
    }

    /// [`SurfaceMesh::flip`] without the check: for undoing a flip, whose
    /// reverse is always topologically valid.
    pub(super) fn flip_unchecked(&mut self, e: EdgeId) {
        let h = e.halfedge();
        let t = h.twin();
        let (h1, h2) = (self.next(h), self.prev(h));
        let (t1, t2) = (self.next(t), self.prev(t));
        let (f1, f2) = (self.face(h).unwrap(), self.face(t).unwrap());
        let (a, b) = (self.origin(h), self.origin(t));
        let c = self.origin(h2);
        let d = self.origin(t2);
        let uv_c = self.corner_uv(h2);
        let uv_d = self.corner_uv(t2);
        // f1 := (a→d, d→c, c→a); f2 := (d→b, b→c, c→d).
        self.set_origin(t, d);
        self.set_origin(h, c);
        self.set_corner_uv(t, uv_d);
        self.set_corner_uv(h, uv_c);
        self.make_triangle(f1, [t1, t, h2]);
        self.make_triangle(f2, [t2, h1, h]);
        if self.vertex_halfedge(a) == h {
            self.vertices[a.index()].halfedge = t1;
        }
        if self.vertex_halfedge(b) == t {
            self.vertices[b.index()].halfedge = h1;
        }
    }

    // ----- split an edge ------------------------------------------------------------

    /// Whether edge `e` can be split at `p`, or why not.
    pub fn can_split_edge(&self, e: EdgeId, p: DVec3) -> Result<(), SplitRefusal> {
        if !self.is_edge_alive(e) {
            return Err(SplitRefusal::Dead);
        }
        if !p.is_finite() {
            return Err(SplitRefusal::NotFinite);
        }
        for h in e.halfedges() {
            let Some(f) = self.face(h) else { continue };
            let reference = self.reference_normal(f);
            let a = self.position(self.origin(h));
            let b = self.position(self.target(h));
            let c = self.position(self.origin(self.prev(h)));
            if !geom::keeps_orientation(a, p, c, reference)
                || !geom::keeps_orientation(p, b, c, reference)
            {
                return Err(SplitRefusal::WouldInvert);
            }
        }
        Ok(())
    }

    /// Splits edge `e` at `p` with a new vertex, which is returned; each face
    /// of the edge is split in two. Corner texture coordinates of the new
    /// vertex are interpolated along the edge in each face; a locked edge
    /// stays locked in both halves.
    ///
    /// ```text
    ///        c                c
    ///       / \              /|\
    ///      /   \            / | \
    ///     a-----b   ==>    a--m--b
    ///      \   /            \ | /
    ///       \ /              \|/
    ///        d                d
    /// ```
    /// Panics if [`SurfaceMesh::can_split_edge`] refuses.
    pub fn split_edge(&mut self, e: EdgeId, p: DVec3) -> VertexId {
        if let Err(why) = self.can_split_edge(e, p) {
            panic!("bevy_incision bug: split of {e:?} refused: {why}");
        }
        let h = e.halfedge();
        let t = h.twin();
        let (a, b) = (self.origin(h), self.origin(t));
        let (pa, pb) = (self.position(a), self.position(b));
        let ab = pb - pa;
        let s = if ab.length_squared() > 0.0 {
            ((p - pa).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let locked = self.is_locked(e);
        let cut = self.is_cut_edge(e);
        let (h_next, h_prev, f1) = (self.next(h), self.prev(h), self.face(h));
        let (t_next, t_prev, f2) = (self.next(t), self.prev(t), self.face(t));
        // Corner values before anything moves.
        let uv_a1 = self.corner_uv(h);
        let uv_b1 = self.corner_uv(h_next);
        let uv_b2 = self.corner_uv(t);
        let uv_a2 = self.corner_uv(t_next);

        let m = self.alloc_vertex(p);
        let ge = self.alloc_edge();
        self.edges[ge.index()].locked = locked;
        self.set_cut(ge, cut);
        let [g, gt] = ge.halfedges(); // g: m→b, gt: b→m
        self.set_origin(g, m);
        self.set_origin(gt, b);
        self.set_origin(t, m); // t: m→a; h stays a→m

        // Side of f1 (left of a→b).
        if let Some(f1) = f1 {
            let c = self.origin(h_prev);
            let uv_c = self.corner_uv(h_prev);
            let ke = self.alloc_edge();
            let [k, kt] = ke.halfedges(); // k: m→c, kt: c→m
            self.set_origin(k, m);
            self.set_origin(kt, c);
            let uv_m = uv_a1.lerp(uv_b1, s);
            self.set_corner_uv(k, uv_m);
            self.set_corner_uv(g, uv_m);
            self.set_corner_uv(kt, uv_c);
            let f3 = self.alloc_face(g);
            self.make_triangle(f1, [h, k, h_prev]);
            self.make_triangle(f3, [g, h_next, kt]);
        } else {
            // h and g are boundary half-edges: ... → a→m → m→b → ...
            self.link(h, g);
            self.link(g, h_next);
        }
        // Side of f2 (left of b→a).
        if let Some(f2) = f2 {
            let d = self.origin(t_prev);
            let uv_d = self.corner_uv(t_prev);
            let le = self.alloc_edge();
            let [l, lt] = le.halfedges(); // l: m→d, lt: d→m
            self.set_origin(l, m);
            self.set_origin(lt, d);
            let uv_m = uv_b2.lerp(uv_a2, 1.0 - s);
            self.set_corner_uv(t, uv_m);
            self.set_corner_uv(l, uv_m);
            self.set_corner_uv(gt, uv_b2);
            self.set_corner_uv(lt, uv_d);
            let f4 = self.alloc_face(gt);
            self.make_triangle(f2, [t, t_next, lt]);
            self.make_triangle(f4, [gt, l, t_prev]);
        } else {
            // ... → b→m → m→a → ...
            self.link(t_prev, gt);
            self.link(gt, t);
        }
        if self.vertex_halfedge(b) == t {
            self.vertices[b.index()].halfedge = gt;
        }
        self.reanchor(m, g);
        m
    }

    // ----- insert a point into a triangle ----------------------------------------

    /// Whether `p` can be inserted into face `f`, or why not.
    pub fn can_insert_in_face(&self, f: FaceId, p: DVec3) -> Result<(), InsertRefusal> {
        if !self.is_face_alive(f) {
            return Err(InsertRefusal::Dead);
        }
        if !p.is_finite() {
            return Err(InsertRefusal::NotFinite);
        }
        let [a, b, c] = self.face_positions(f);
        let reference = self.reference_normal(f);
        if !geom::keeps_orientation(a, b, p, reference)
            || !geom::keeps_orientation(b, c, p, reference)
            || !geom::keeps_orientation(c, a, p, reference)
        {
            return Err(InsertRefusal::WouldInvert);
        }
        Ok(())
    }

    /// Inserts a new vertex at `p` inside face `f`, splitting it in three, and
    /// returns it. Its texture coordinate is interpolated barycentrically.
    ///
    /// ```text
    ///        c               c
    ///       / \             /|\
    ///      /   \           / m \
    ///     /     \   ==>   / / \ \
    ///    a-------b       a-------b
    /// ```
    /// Panics if [`SurfaceMesh::can_insert_in_face`] refuses.
    pub fn insert_in_face(&mut self, f: FaceId, p: DVec3) -> VertexId {
        if let Err(why) = self.can_insert_in_face(f, p) {
            panic!("bevy_incision bug: insertion into {f:?} refused: {why}");
        }
        let [h0, h1, h2] = self.face_halfedges(f);
        let [a, b, c] = self.face_vertices(f);
        let [pa, pb, pc] = self.face_positions(f);
        let [ua, ub, uc] = self.face_uvs(f);
        let w = barycentric(p, pa, pb, pc);
        let uv_m = ua * w[0] + ub * w[1] + uc * w[2];
        let m = self.alloc_vertex(p);
        let [ma, am] = self.alloc_edge().halfedges();
        let [mb, bm] = self.alloc_edge().halfedges();
        let [mc, cm] = self.alloc_edge().halfedges();
        for (h, o) in [(ma, m), (am, a), (mb, m), (bm, b), (mc, m), (cm, c)] {
            self.set_origin(h, o);
        }
        for (h, uv) in [
            (ma, uv_m),
            (mb, uv_m),
            (mc, uv_m),
            (am, ua),
            (bm, ub),
            (cm, uc),
        ] {
            self.set_corner_uv(h, uv);
        }
        let g1 = self.alloc_face(h1);
        let g2 = self.alloc_face(h2);
        self.make_triangle(f, [h0, bm, ma]);
        self.make_triangle(g1, [h1, cm, mb]);
        self.make_triangle(g2, [h2, am, mc]);
        self.vertices[m.index()].halfedge = ma;
        m
    }

    // ----- collapse ------------------------------------------------------------

    /// Whether half-edge `h` can be collapsed, merging its origin into its
    /// target (which keeps its position), or why not.
    pub fn can_collapse(&self, h: HalfEdgeId) -> Result<(), CollapseRefusal> {
        let e = h.edge();
        if !self.is_edge_alive(e) {
            return Err(CollapseRefusal::Dead);
        }
        if self.is_locked(e) {
            return Err(CollapseRefusal::Locked);
        }
        let t = h.twin();
        let (u, v) = (self.origin(h), self.target(h));
        if !self.is_boundary_edge(e) && self.is_boundary_vertex(u) && self.is_boundary_vertex(v) {
            return Err(CollapseRefusal::PinchesBoundary);
        }
        let mut opposite = Vec::with_capacity(2);
        for x in [h, t] {
            if self.face(x).is_some() {
                let n = self.next(x);
                let p = self.prev(x);
                if self.face(n.twin()).is_none() && self.face(p.twin()).is_none() {
                    return Err(CollapseRefusal::DanglingEdge);
                }
                opposite.push(self.origin(p));
            }
        }
        // Link condition: common neighbours of u and v are exactly the opposite
        // corners of the edge's triangles.
        for w in self.neighbours(u) {
            if w != v && !opposite.contains(&w) && self.find_halfedge(w, v).is_some() {
                return Err(CollapseRefusal::LinkCondition);
            }
        }
        // A surviving face (u, p, q) becomes (v, p, q); refuse when (v, q, p)
        // already exists (the closed tetrahedron).
        for x in self.outgoing(u) {
            let Some(f) = self.face(x) else { continue };
            if Some(f) == self.face(h) || Some(f) == self.face(t) {
                continue;
            }
            let pq = self.next(x);
            let tw = pq.twin();
            if self.face(tw).is_some() && self.origin(self.prev(tw)) == v {
                return Err(CollapseRefusal::DuplicateFace);
            }
        }
        if self.has_uvs && (self.is_seam_vertex(u) || self.is_seam_edge(e)) {
            return Err(CollapseRefusal::UvSeam);
        }
        let pv = self.position(v);
        for x in self.outgoing(u) {
            let Some(f) = self.face(x) else { continue };
            if Some(f) == self.face(h) || Some(f) == self.face(t) {
                continue;
            }
            let [a, b, c] = self.face_vertices(f);
            let moved = |w: VertexId| if w == u { pv } else { self.position(w) };
            if !geom::keeps_orientation(moved(a), moved(b), moved(c), self.reference_normal(f)) {
                return Err(CollapseRefusal::WouldInvert);
            }
        }
        Ok(())
    }

    /// Collapses half-edge `h`: its origin `u` is merged into its target `v`,
    /// which keeps its position; the one or two triangles of the edge vanish.
    /// Returns `v`.
    ///
    /// ```text
    ///        x                x
    ///       / \               |
    ///      u---v     ==>      v
    ///       \ /               |
    ///        y                y
    /// ```
    /// Panics if [`SurfaceMesh::can_collapse`] refuses.
    pub fn collapse(&mut self, h: HalfEdgeId) -> VertexId {
        if let Err(why) = self.can_collapse(h) {
            panic!("bevy_incision bug: collapse of {h:?} refused: {why}");
        }
        let t = h.twin();
        let (u, v) = (self.origin(h), self.target(h));
        // v's texture coordinate in the chart of u (the edge is not a seam).
        let uv_v = if self.face(h).is_some() {
            self.corner_uv(self.next(h))
        } else {
            self.corner_uv(t)
        };
        let ring_u: Vec<HalfEdgeId> = self.outgoing(u).collect();
        if self.changed.iter().any(Option::is_some) {
            // Every face around u gets v's position in place of u's.
            let faces: Vec<FaceId> = ring_u.iter().filter_map(|&x| self.face(x)).collect();
            for f in faces {
                self.log_face(f);
            }
        }
        let mut anchors: Vec<(VertexId, HalfEdgeId)> = Vec::new();

        // Face of h: (u→v = h, v→x = h1, x→u = h2). Keep edge h1, drop edge h2:
        // h1 takes the place of h2's twin (u→x, soon v→x) in the outer face.
        if let Some(f1) = self.face(h) {
            let h1 = self.next(h);
            let h2 = self.prev(h);
            let x = self.origin(h2);
            let outer = h2.twin();
            self.replace_halfedge(outer, h1);
            // h1's edge takes h2's place: on a cut side it is a cut edge.
            if self.is_cut_edge(h2.edge()) {
                self.set_cut(h1.edge(), true);
            }
            if self.face(h1).is_some() {
                self.set_corner_uv(h1, uv_v);
            }
            self.free_edge(h2.edge());
            self.free_face(f1);
            anchors.push((x, h1.twin()));
            anchors.push((v, h1));
        } else {
            // h is on the boundary: ... → p → u→v → v→... ; drop h from the loop.
            let p = self.prev(h);
            let n = self.next(h);
            self.link(p, n);
        }
        // Face of t: (v→u = t, u→y = t1, y→v = t2). Keep edge t2, drop edge t1:
        // t2 takes the place of t1's twin (y→u, soon y→v) in the outer face.
        if let Some(f2) = self.face(t) {
            let t1 = self.next(t);
            let t2 = self.prev(t);
            let y = self.origin(t2);
            let outer = t1.twin();
            self.replace_halfedge(outer, t2);
            if self.is_cut_edge(t1.edge()) {
                self.set_cut(t2.edge(), true);
            }
            self.free_edge(t1.edge());
            self.free_face(f2);
            anchors.push((y, t2));
            anchors.push((v, t2.twin()));
        } else {
            let p = self.prev(t);
            let n = self.next(t);
            self.link(p, n);
            anchors.push((v, n));
        }
        for x in ring_u {
            if self.is_halfedge_alive(x) && x != h {
                self.set_origin(x, v);
                if self.face(x).is_some() {
                    self.set_corner_uv(x, uv_v);
                }
            }
        }
        // Half-edges that took over a dropped one now leave v.
        for &(w, a) in &anchors {
            if w == v {
                self.set_origin(a, v);
            }
        }
        self.free_edge(h.edge());
        self.free_vertex(u);
        for (w, a) in anchors {
            if self.is_halfedge_alive(a) && self.origin(a) == w {
                self.reanchor(w, a);
            }
        }
        v
    }

    /// Puts `keep` in the place of `gone` in `gone`'s face or boundary loop
    /// (same next/prev neighbours, face and corner value); `keep` keeps its
    /// edge and twin.
    fn replace_halfedge(&mut self, gone: HalfEdgeId, keep: HalfEdgeId) {
        let (n, p, f, uv) = (
            self.next(gone),
            self.prev(gone),
            self.face(gone),
            self.corner_uv(gone),
        );
        self.set_face(keep, f);
        self.set_corner_uv(keep, uv);
        if n == gone {
            // Cannot happen in a valid mesh (a loop of one).
            self.link(keep, keep);
        } else {
            self.link(p, keep);
            self.link(keep, n);
        }
        if let Some(f) = f
            && self.faces[f.index()].halfedge == gone
        {
            self.faces[f.index()].halfedge = keep;
        }
        let o = self.origin(gone);
        if self.vertex_halfedge(o) == gone {
            self.vertices[o.index()].halfedge = keep;
        }
    }

    // ----- dissect ------------------------------------------------------------

    /// Whether interior edge `e` can be dissected, or why not
    /// (see [`SurfaceMesh::can_dissect_path`]).
    pub fn can_dissect(&self, e: EdgeId) -> Result<(), DissectRefusal> {
        self.can_dissect_path(&[e])
    }

    /// Whether a path (any set) of interior edges can be dissected together,
    /// or why not.
    pub fn can_dissect_path(&self, path: &[EdgeId]) -> Result<(), DissectRefusal> {
        let mut uses: std::collections::HashMap<VertexId, usize> = std::collections::HashMap::new();
        for (i, &e) in path.iter().enumerate() {
            if !self.is_edge_alive(e) {
                return Err(DissectRefusal::Dead);
            }
            if self.is_boundary_edge(e) {
                return Err(DissectRefusal::Boundary);
            }
            if path[..i].contains(&e) {
                return Err(DissectRefusal::Repeated);
            }
            for v in self.edge_vertices(e) {
                *uses.entry(v).or_default() += 1;
            }
        }
        for &e in path {
            let closed = |v: VertexId| uses[&v] == 1 && !self.is_boundary_vertex(v);
            let [a, b] = self.edge_vertices(e);
            if closed(a) && closed(b) {
                return Err(DissectRefusal::ClosedSlit);
            }
        }
        Ok(())
    }

    /// Dissects (opens) interior edge `e` into two boundary edges; see
    /// [`SurfaceMesh::dissect_path`].
    pub fn dissect(&mut self, e: EdgeId) -> Dissection {
        self.dissect_path(&[e])
    }

    /// Dissects (opens) a path of interior edges, each into two boundary
    /// edges, one on each side: this is the incision itself. A node where the
    /// opening meets the boundary or another opening would join two boundary
    /// gaps, so it is duplicated: each fan of triangles between two gaps gets
    /// its own node, at the same position with the same texture coordinates.
    ///
    /// ```text
    ///        c                 c
    ///       / \               / \
    ///      a---b     ==>     a---b       (both a–b edges on the boundary;
    ///       \ /              a'--b        a, already on the boundary,
    ///        d                \ /         is duplicated)
    ///                          d
    /// ```
    /// Panics if [`SurfaceMesh::can_dissect_path`] refuses.
    pub fn dissect_path(&mut self, path: &[EdgeId]) -> Dissection {
        if let Err(why) = self.can_dissect_path(path) {
            panic!("bevy_incision bug: dissection of {path:?} refused: {why}");
        }
        // Spokes of every node on the path, counter-clockwise, before anything moves.
        let mut rings: Vec<(VertexId, Vec<HalfEdgeId>)> = Vec::new();
        for &e in path {
            for v in self.edge_vertices(e) {
                if !rings.iter().any(|(w, _)| *w == v) {
                    rings.push((v, self.outgoing(v).collect()));
                }
            }
        }
        let mut edges = Vec::with_capacity(path.len());
        for &e in path {
            let h = e.halfedge(); // a→b, stays in its face
            let t = h.twin(); // b→a, becomes the boundary twin of h
            let (a, b) = (self.origin(h), self.origin(t));
            let ne = self.alloc_edge();
            let [n, nt] = ne.halfedges(); // n: b→a takes t's face; nt: a→b on the boundary
            self.set_origin(n, b);
            self.set_origin(nt, a);
            self.replace_halfedge(t, n);
            self.set_face(t, None);
            self.set_face(nt, None);
            self.edges[e.index()].locked = false;
            self.set_cut(e, true);
            self.set_cut(ne, true);
            // At a, spoke h (face after it) is preceded by t's old face, so it
            // becomes [nt (gap), h]; at b, spoke t becomes [t (gap), n].
            for (v, at, with) in [(a, h, [nt, h]), (b, t, [t, n])] {
                let ring = &mut rings.iter_mut().find(|(w, _)| *w == v).unwrap().1;
                let i = ring.iter().position(|&x| x == at).expect("spoke in ring");
                ring.splice(i..=i, with);
            }
            edges.push([e, ne]);
        }
        // The faces around the path change corners (a duplicated node takes
        // its fan) and their nodes join the boundary: a reader of the face
        // logs that draws the mesh must see them, though none moves.
        let faces: Vec<FaceId> = rings
            .iter()
            .flat_map(|(_, ring)| ring.iter().filter_map(|&h| self.face(h)))
            .collect();
        for f in faces {
            self.log_face(f);
        }
        let mut duplicated = Vec::new();
        for (v, ring) in rings {
            duplicated.extend(self.relink_fans(v, &ring));
        }
        Dissection { edges, duplicated }
    }

    /// Given the spokes of `v` counter-clockwise (each spoke its outgoing
    /// half-edge, whose face is the one after the spoke, `None` for a gap),
    /// relinks the boundary at `v` and splits `v` into one vertex per fan.
    /// Returns the new vertices.
    fn relink_fans(&mut self, v: VertexId, spokes: &[HalfEdgeId]) -> Vec<VertexId> {
        let n = spokes.len();
        let gaps: Vec<usize> = (0..n).filter(|&i| self.face(spokes[i]).is_none()).collect();
        if gaps.is_empty() {
            self.vertices[v.index()].halfedge = spokes[0];
            return Vec::new();
        }
        let mut created = Vec::new();
        for (k, &gap) in gaps.iter().enumerate() {
            // The fan runs from the spoke after the previous gap to this gap.
            let prev_gap = gaps[(k + gaps.len() - 1) % gaps.len()];
            let first = (prev_gap + 1) % n;
            let owner = if k == 0 {
                v
            } else {
                let w = self.alloc_vertex(self.position(v));
                created.push(w);
                w
            };
            let mut i = first;
            loop {
                self.set_origin(spokes[i], owner);
                if i == gap {
                    break;
                }
                i = (i + 1) % n;
            }
            // Into the fan along its first spoke, out along its gap.
            self.link(spokes[first].twin(), spokes[gap]);
            self.vertices[owner.index()].halfedge = spokes[gap];
        }
        created
    }

    // ----- lock ------------------------------------------------------------

    /// Locks edge `e`: flips refuse it and Delaunay repair leaves it alone.
    pub fn lock_edge(&mut self, e: EdgeId) {
        assert!(
            self.is_edge_alive(e),
            "bevy_incision bug: locking dead {e:?}"
        );
        self.edges[e.index()].locked = true;
    }

    /// Unlocks edge `e`.
    pub fn unlock_edge(&mut self, e: EdgeId) {
        assert!(
            self.is_edge_alive(e),
            "bevy_incision bug: unlocking dead {e:?}"
        );
        self.edges[e.index()].locked = false;
    }
}

/// What [`SurfaceMesh::dissect_path`] made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dissection {
    /// For each dissected edge, the two boundary edges along the cut: the
    /// edge itself (on the side of its first half-edge) and its new twin on
    /// the other side.
    pub edges: Vec<[EdgeId; 2]>,
    /// Vertices created by duplicating ends that were already on the boundary.
    pub duplicated: Vec<VertexId>,
}

/// Barycentric coordinates of `p` in triangle `abc` (3D, projected onto the
/// triangle's plane).
pub(crate) fn barycentric(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
    let v0 = b - a;
    let v1 = c - a;
    let v2 = p - a;
    let d00 = v0.dot(v0);
    let d01 = v0.dot(v1);
    let d11 = v1.dot(v1);
    let d20 = v2.dot(v0);
    let d21 = v2.dot(v1);
    let denom = d00 * d11 - d01 * d01;
    if denom == 0.0 {
        return [1.0 / 3.0; 3];
    }
    let v = (d11 * d20 - d01 * d21) / denom;
    let w = (d00 * d21 - d01 * d20) / denom;
    [1.0 - v - w, v, w]
}
