//! Removal of an interior node by ear flipping (§5.3.1, Figure 5.10).

use super::delaunay::{self, Legalization};
use super::{EdgeId, HalfEdgeId, SurfaceMesh, VertexId};
use crate::geom;
use std::f64::consts::PI;
use thiserror::Error;

/// Why a vertex removal is refused. A refused removal leaves the mesh exactly
/// as it was (the ear flips it made are undone).
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
pub enum RemoveRefusal {
    /// The vertex is not live.
    #[error("vertex is not live")]
    Dead,
    /// The vertex is on the boundary; only interior nodes are removed this way.
    #[error("boundary vertices are not removed by ear flipping")]
    Boundary,
    /// No ear could be flipped (every candidate spoke is locked, a seam, a
    /// Figure 5.9 flip, or not convex).
    #[error("no ear around the vertex can be flipped")]
    NoFlippableEar,
    /// At degree 3, the triangle that would replace the vertex is degenerate,
    /// inverted, or already exists.
    #[error("the triangle replacing the vertex would be invalid")]
    FinalTriangle,
}

/// What a vertex removal did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Removal {
    /// Ear flips made to bring the vertex down to degree 3.
    pub ear_flips: usize,
    /// The Delaunay repair afterwards.
    pub repair: Legalization,
}

impl SurfaceMesh {
    /// Whether interior vertex `v` can be considered for removal (it is live
    /// and interior). Whether its ears can be flipped is only known by trying;
    /// [`SurfaceMesh::remove_vertex`] undoes itself when it cannot finish.
    pub fn can_remove_vertex(&self, v: VertexId) -> Result<(), RemoveRefusal> {
        if !self.is_vertex_alive(v) {
            return Err(RemoveRefusal::Dead);
        }
        if self.is_boundary_vertex(v) {
            return Err(RemoveRefusal::Boundary);
        }
        Ok(())
    }

    /// Removes interior vertex `v` (§5.3.1, Figure 5.10): ears are flipped
    /// until `v` is in only 3 triangles, then `v` is deleted and its three
    /// triangles become one, and the edges involved are flipped back where they
    /// violate the empty-circle criterion (edges for which `is_defined_legal`
    /// holds are left alone).
    ///
    /// Two triangles `(v, w₋, w)` and `(v, w, w₊)` form an *ear* at spoke `vw`
    /// when their angles at `w` sum to less than π (the paper's
    /// `α₍ᵢ₊₁₎ + βᵢ < π`); such an ear always exists. The flattest-free ear
    /// (smallest sum) whose flip [`SurfaceMesh::can_flip`] allows is flipped
    /// first.
    ///
    /// ```text
    ///     w₋----w₊          w₋----w₊
    ///      \ \  /            \    /
    ///       \ v/     ==>      \  /      (spoke v–w flipped to w₋–w₊,
    ///        \/                \/        then v deleted at degree 3)
    ///        w                 w
    /// ```
    pub fn remove_vertex(
        &mut self,
        v: VertexId,
        is_defined_legal: impl Fn(&SurfaceMesh, EdgeId) -> bool,
    ) -> Result<Removal, RemoveRefusal> {
        self.can_remove_vertex(v)?;
        let mut flipped: Vec<EdgeId> = Vec::new();
        while self.degree(v) > 4 {
            match self.best_ear(v) {
                Some(e) => {
                    self.flip(e);
                    flipped.push(e);
                }
                None => {
                    self.undo_flips(&flipped);
                    return Err(RemoveRefusal::NoFlippableEar);
                }
            }
        }
        let spokes: Vec<HalfEdgeId> = self.outgoing(v).collect();
        let outer: Vec<EdgeId> = match spokes.len() {
            3 if self.can_delete_degree3(&spokes) => self.delete_degree3(v, &spokes).to_vec(),
            4 => match self.degree4_diagonal(&spokes) {
                Some(k) => self.delete_degree4(v, &spokes, k).to_vec(),
                None => {
                    self.undo_flips(&flipped);
                    return Err(RemoveRefusal::FinalTriangle);
                }
            },
            _ => {
                self.undo_flips(&flipped);
                return Err(RemoveRefusal::FinalTriangle);
            }
        };
        let seeds = flipped.iter().copied().chain(outer).collect::<Vec<_>>();
        let repair = delaunay::legalize(self, seeds, is_defined_legal);
        Ok(Removal {
            ear_flips: flipped.len(),
            repair,
        })
    }

    /// The spoke of the flippable ear with the smallest angle sum at its outer
    /// vertex, if any.
    fn best_ear(&self, v: VertexId) -> Option<EdgeId> {
        let spokes: Vec<HalfEdgeId> = self.outgoing(v).collect();
        let n = spokes.len();
        let pv = self.position(v);
        let mut candidates: Vec<(f64, EdgeId)> = Vec::with_capacity(n);
        for i in 0..n {
            let w_prev = self.position(self.target(spokes[(i + n - 1) % n]));
            let w = self.position(self.target(spokes[i]));
            let w_next = self.position(self.target(spokes[(i + 1) % n]));
            let sum = geom::angle_at(w, w_prev, pv) + geom::angle_at(w, pv, w_next);
            if sum < PI {
                candidates.push((sum, spokes[i].edge()));
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        candidates
            .into_iter()
            .map(|(_, e)| e)
            .find(|&e| self.can_flip(e).is_ok())
    }

    fn undo_flips(&mut self, flipped: &[EdgeId]) {
        // Flipping an edge twice restores its quadrilateral's diagonal.
        for &e in flipped.iter().rev() {
            self.flip_unchecked(e);
        }
    }

    fn can_delete_degree3(&self, spokes: &[HalfEdgeId]) -> bool {
        if spokes.iter().any(|s| self.is_seam_edge(s.edge())) {
            return false;
        }
        let outer: Vec<HalfEdgeId> = spokes.iter().map(|&s| self.next(s)).collect();
        // The triangle w0 w1 w2 must not exist already (a closed tetrahedron).
        let back = outer[0].twin();
        if self.face(back).is_some() && self.origin(self.prev(back)) == self.target(outer[1]) {
            return false;
        }
        let p = outer
            .iter()
            .map(|&h| self.position(self.origin(h)))
            .collect::<Vec<_>>();
        let reference = spokes
            .iter()
            .map(|&s| self.reference_normal(self.face(s).expect("interior spoke")))
            .sum();
        geom::keeps_orientation(p[0], p[1], p[2], reference)
    }

    /// At degree 4, the diagonal of the link quadrilateral (`Some(0)`: w0–w2,
    /// `Some(1)`: w1–w3) whose two triangles are valid, the Delaunay one first;
    /// `None` if neither is.
    fn degree4_diagonal(&self, spokes: &[HalfEdgeId]) -> Option<usize> {
        if spokes.iter().any(|s| self.is_seam_edge(s.edge())) {
            return None;
        }
        let w: Vec<VertexId> = spokes.iter().map(|&s| self.target(s)).collect();
        let p: Vec<_> = w.iter().map(|&x| self.position(x)).collect();
        let reference = spokes
            .iter()
            .map(|&s| self.reference_normal(self.face(s).expect("interior spoke")))
            .sum();
        let ok = |k: usize| {
            let [a, b, c, d] = [k, k + 1, k + 2, k + 3].map(|i| i % 4);
            self.find_halfedge(w[a], w[c]).is_none()
                && geom::keeps_orientation(p[a], p[b], p[c], reference)
                && geom::keeps_orientation(p[a], p[c], p[d], reference)
        };
        let first_legal = if geom::is_delaunay_edge_unfolded(p[0], p[2], p[3], p[1]) {
            0
        } else {
            1
        };
        [first_legal, 1 - first_legal].into_iter().find(|&k| ok(k))
    }

    /// Deletes degree-4 vertex `v`, filling its link quadrilateral with the
    /// diagonal from `w_k` to `w_(k+2)`. This is the last ear flip and the
    /// degree-3 deletion in one step, which also covers a node lying exactly
    /// on both diagonals (where no single ear flip is valid). Returns the
    /// outer edges and the diagonal.
    fn delete_degree4(&mut self, v: VertexId, spokes: &[HalfEdgeId], k: usize) -> [EdgeId; 5] {
        let s: Vec<HalfEdgeId> = (0..4).map(|i| spokes[(k + i) % 4]).collect();
        let o: Vec<HalfEdgeId> = s.iter().map(|&x| self.next(x)).collect();
        let keep = [self.face(s[0]).unwrap(), self.face(s[2]).unwrap()];
        let drop = [self.face(s[1]).unwrap(), self.face(s[3]).unwrap()];
        let (uv0, uv2) = (self.corner_uv(o[0]), self.corner_uv(o[2]));
        for &x in &s {
            self.free_edge(x.edge());
        }
        for f in drop {
            self.free_face(f);
        }
        self.free_vertex(v);
        let (w0, w2) = (self.origin(o[0]), self.origin(o[2]));
        let [d, dt] = self.alloc_edge().halfedges(); // d: w2→w0, dt: w0→w2
        self.set_origin(d, w2);
        self.set_origin(dt, w0);
        self.set_corner_uv(d, uv2);
        self.set_corner_uv(dt, uv0);
        self.make_triangle(keep[0], [o[0], o[1], d]);
        self.make_triangle(keep[1], [dt, o[2], o[3]]);
        for &h in &o {
            self.reanchor(self.origin(h), h);
        }
        [o[0].edge(), o[1].edge(), o[2].edge(), o[3].edge(), d.edge()]
    }

    /// Deletes degree-3 vertex `v`; its three triangles become one. Returns the
    /// three edges of that triangle.
    fn delete_degree3(&mut self, v: VertexId, spokes: &[HalfEdgeId]) -> [EdgeId; 3] {
        let outer = [
            self.next(spokes[0]),
            self.next(spokes[1]),
            self.next(spokes[2]),
        ];
        let keep = self.face(spokes[0]).expect("interior spoke");
        let drop = [self.face(spokes[1]).unwrap(), self.face(spokes[2]).unwrap()];
        self.make_triangle(keep, outer);
        for f in drop {
            self.free_face(f);
        }
        for &s in spokes {
            self.free_edge(s.edge());
        }
        self.free_vertex(v);
        for h in outer {
            self.reanchor(self.origin(h), h);
        }
        outer.map(|h| h.edge())
    }
}
