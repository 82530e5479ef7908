//! `validate()`: a check of every invariant of the mesh.

use super::{EdgeId, FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use crate::geom;
use std::collections::HashMap;
use thiserror::Error;

/// An invariant of [`SurfaceMesh`] that does not hold. Seeing one means a bug
/// in this crate (every operation keeps the mesh valid); the variant says what
/// and where.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ValidationError {
    /// The live-element counters disagree with the arrays.
    #[error("live counts are off: {what} counted {counted}, stored {stored}")]
    Counts {
        /// Which kind of element.
        what: &'static str,
        /// Live elements found.
        counted: usize,
        /// The stored count.
        stored: usize,
    },
    /// A free list holds a live element or holds one twice.
    #[error("free list of {what} is inconsistent at slot {slot}")]
    FreeList {
        /// Which kind of element.
        what: &'static str,
        /// The slot.
        slot: usize,
    },
    /// A half-edge links to a dead element.
    #[error("{0:?} links to a dead {1}")]
    DeadLink(HalfEdgeId, &'static str),
    /// `next`/`prev` are not inverse, or `next` does not start where `h` ends.
    #[error("{0:?}: next/prev cycle broken ({1})")]
    Cycle(HalfEdgeId, &'static str),
    /// A face's half-edge cycle is not a triangle, or names another face.
    #[error("{0:?} is not a triangle of three half-edges naming it")]
    NotTriangle(FaceId),
    /// A boundary loop is shorter than 2 half-edges or does not close.
    #[error("boundary loop through {0:?} is malformed")]
    BoundaryLoop(HalfEdgeId),
    /// A vertex's anchor half-edge is dead or does not leave it, or a boundary
    /// vertex is not anchored at its outgoing boundary half-edge.
    #[error("{0:?} is anchored wrongly")]
    Anchor(VertexId),
    /// A vertex's half-edges do not form a single fan (a non-manifold vertex).
    #[error(
        "{vertex:?} is non-manifold: its ring reaches {ring} of its {total} outgoing half-edges, with {gaps} boundary gaps"
    )]
    NonManifoldVertex {
        /// The vertex.
        vertex: VertexId,
        /// Outgoing half-edges reached by rotating around it.
        ring: usize,
        /// Outgoing half-edges it has.
        total: usize,
        /// Boundary gaps met on the way.
        gaps: usize,
    },
    /// Two edges join the same two vertices (Figure 5.9), or an edge is a loop.
    #[error("edges {0:?} and {1:?} join the same vertices")]
    DuplicateEdge(EdgeId, EdgeId),
    /// An edge starts and ends at the same vertex.
    #[error("{0:?} is a loop")]
    LoopEdge(EdgeId),
    /// A cut edge (a side of an incision) is not on the boundary.
    #[error("{0:?} is marked as a side of an incision but is not a boundary edge")]
    InteriorCutEdge(EdgeId),
    /// Two faces have the same three corners.
    #[error("faces {0:?} and {1:?} have the same corners")]
    DuplicateFace(FaceId, FaceId),
    /// A triangle has zero (or vanishing) area.
    #[error("{0:?} is degenerate (zero area)")]
    Degenerate(FaceId),
    /// A triangle has an angle within rounding of 0° (below
    /// [`geom::DEGENERATE_ANGLE_DEG`]), so its largest is within rounding of
    /// 180°: a sliver no solver or renderer can use.
    #[error(
        "{face:?} is a sliver: its angles are {:.6}°, {:.6}° and {:.6}° (below {}° is degenerate)",
        angles_deg[0], angles_deg[1], angles_deg[2], geom::DEGENERATE_ANGLE_DEG
    )]
    Sliver {
        /// The triangle.
        face: FaceId,
        /// Its angles at its three corners, in degrees.
        angles_deg: [f64; 3],
    },
    /// In a planar mesh, a triangle is oriented against the others.
    #[error("{0:?} is inverted")]
    Inverted(FaceId),
    /// A position or texture coordinate is not finite.
    #[error("{0}")]
    NotFinite(String),
    /// Attribute storage is out of step with the elements.
    #[error("attribute arrays out of step: {0}")]
    Attributes(String),
}

impl SurfaceMesh {
    /// Checks every invariant: twins, next/prev cycles, face and vertex rings,
    /// manifoldness, consistent orientation, boundary loops, no zero-area or
    /// (in the plane) inverted triangle, no duplicate edges or faces, finite
    /// data, and storage in step. O(n); call it after each mutation in tests,
    /// never in a release hot path (the `validate` feature makes cutters call
    /// it after every step).
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.validate_storage()?;
        self.validate_halfedges()?;
        self.validate_faces()?;
        self.validate_vertices()?;
        self.validate_edges()?;
        self.validate_geometry()?;
        Ok(())
    }

    fn validate_storage(&self) -> Result<(), ValidationError> {
        if self.halfedges.len() != 2 * self.edges.len() {
            return Err(ValidationError::Attributes(format!(
                "{} half-edges for {} edges",
                self.halfedges.len(),
                self.edges.len()
            )));
        }
        let counted = self.vertices.iter().filter(|v| v.alive).count();
        if counted != self.live_vertices {
            return Err(ValidationError::Counts {
                what: "vertices",
                counted,
                stored: self.live_vertices,
            });
        }
        let counted = self.edges.iter().filter(|e| e.alive).count();
        if counted != self.live_edges {
            return Err(ValidationError::Counts {
                what: "edges",
                counted,
                stored: self.live_edges,
            });
        }
        let counted = self.faces.iter().filter(|f| f.alive).count();
        if counted != self.live_faces {
            return Err(ValidationError::Counts {
                what: "faces",
                counted,
                stored: self.live_faces,
            });
        }
        let check_free = |what: &'static str,
                          slots: &mut dyn Iterator<Item = usize>,
                          alive: &dyn Fn(usize) -> bool,
                          n: usize| {
            let mut seen = vec![false; n];
            for s in slots {
                if s >= n || alive(s) || seen[s] {
                    return Err(ValidationError::FreeList { what, slot: s });
                }
                seen[s] = true;
            }
            Ok(())
        };
        check_free(
            "vertices",
            &mut self.free_vertices.iter().map(|v| v.index()),
            &|i| self.vertices[i].alive,
            self.vertices.len(),
        )?;
        check_free(
            "edges",
            &mut self.free_edges.iter().map(|e| e.index()),
            &|i| self.edges[i].alive,
            self.edges.len(),
        )?;
        check_free(
            "faces",
            &mut self.free_faces.iter().map(|f| f.index()),
            &|i| self.faces[i].alive,
            self.faces.len(),
        )?;
        Ok(())
    }

    fn validate_halfedges(&self) -> Result<(), ValidationError> {
        for h in self.halfedges() {
            let x = &self.halfedges[h.index()];
            if !self.is_vertex_alive(x.origin) {
                return Err(ValidationError::DeadLink(h, "origin vertex"));
            }
            if !self.is_halfedge_alive(x.next) || !self.is_halfedge_alive(x.prev) {
                return Err(ValidationError::DeadLink(h, "next/prev half-edge"));
            }
            if let Some(f) = x.face
                && !self.is_face_alive(f)
            {
                return Err(ValidationError::DeadLink(h, "face"));
            }
            if self.prev(x.next) != h || self.next(x.prev) != h {
                return Err(ValidationError::Cycle(h, "next and prev are not inverse"));
            }
            if self.origin(x.next) != self.target(h) {
                return Err(ValidationError::Cycle(
                    h,
                    "next does not start where h ends",
                ));
            }
            if self.face(x.next) != x.face {
                return Err(ValidationError::Cycle(h, "next lies in another face"));
            }
            if x.face.is_none() {
                let mut len = 1;
                let mut y = x.next;
                while y != h {
                    len += 1;
                    if len > self.halfedges.len() {
                        return Err(ValidationError::BoundaryLoop(h));
                    }
                    y = self.next(y);
                }
                if len < 2 {
                    return Err(ValidationError::BoundaryLoop(h));
                }
            } else if !x.uv.is_finite() {
                return Err(ValidationError::NotFinite(format!(
                    "texture coordinate at corner {h:?}"
                )));
            }
        }
        Ok(())
    }

    fn validate_faces(&self) -> Result<(), ValidationError> {
        for f in self.faces() {
            let h0 = self.face_halfedge(f);
            if !self.is_halfedge_alive(h0) {
                return Err(ValidationError::NotTriangle(f));
            }
            let h3 = self.next(self.next(self.next(h0)));
            let ok = h3 == h0
                && self.next(h0) != h0
                && self.next(self.next(h0)) != h0
                && self
                    .face_halfedges(f)
                    .iter()
                    .all(|&h| self.face(h) == Some(f));
            if !ok {
                return Err(ValidationError::NotTriangle(f));
            }
        }
        Ok(())
    }

    fn validate_vertices(&self) -> Result<(), ValidationError> {
        let mut outgoing = vec![0usize; self.vertices.len()];
        for h in self.halfedges() {
            outgoing[self.origin(h).index()] += 1;
        }
        for v in self.vertices() {
            let p = self.position(v);
            if !p.is_finite() {
                return Err(ValidationError::NotFinite(format!("position of {v:?}")));
            }
            let a = self.vertex_halfedge(v);
            if !self.is_halfedge_alive(a) || self.origin(a) != v {
                return Err(ValidationError::Anchor(v));
            }
            let mut ring = 0;
            let mut gaps = 0;
            for h in self.outgoing(v) {
                if self.origin(h) != v {
                    return Err(ValidationError::Anchor(v));
                }
                ring += 1;
                if self.face(h).is_none() {
                    gaps += 1;
                }
            }
            let total = outgoing[v.index()];
            if ring != total || gaps > 1 {
                return Err(ValidationError::NonManifoldVertex {
                    vertex: v,
                    ring,
                    total,
                    gaps,
                });
            }
            if gaps == 1 && self.face(a).is_some() {
                return Err(ValidationError::Anchor(v));
            }
        }
        Ok(())
    }

    fn validate_edges(&self) -> Result<(), ValidationError> {
        let mut seen: HashMap<(VertexId, VertexId), EdgeId> =
            HashMap::with_capacity(self.live_edges);
        for e in self.edges() {
            let [a, b] = self.edge_vertices(e);
            if a == b {
                return Err(ValidationError::LoopEdge(e));
            }
            let key = (a.min(b), a.max(b));
            if let Some(&other) = seen.get(&key) {
                return Err(ValidationError::DuplicateEdge(other, e));
            }
            seen.insert(key, e);
            let [h, t] = e.halfedges();
            if self.face(h).is_none() && self.face(t).is_none() {
                return Err(ValidationError::Cycle(h, "edge has no face on either side"));
            }
            if self.is_cut_edge(e) && !self.is_boundary_edge(e) {
                return Err(ValidationError::InteriorCutEdge(e));
            }
        }
        Ok(())
    }

    fn validate_geometry(&self) -> Result<(), ValidationError> {
        let mut seen: HashMap<[VertexId; 3], FaceId> = HashMap::with_capacity(self.live_faces);
        let planar = self.is_planar();
        let mut sign = 0.0f64;
        for f in self.faces() {
            let mut key = self.face_vertices(f);
            key.sort();
            if let Some(&other) = seen.get(&key) {
                return Err(ValidationError::DuplicateFace(other, f));
            }
            seen.insert(key, f);
            let [a, b, c] = self.face_positions(f);
            if geom::is_degenerate_triangle(a, b, c) {
                return Err(ValidationError::Degenerate(f));
            }
            if geom::has_degenerate_angle(a, b, c) {
                return Err(ValidationError::Sliver {
                    face: f,
                    angles_deg: geom::triangle_angles(a, b, c).map(f64::to_degrees),
                });
            }
            if planar {
                let o = geom::orient2d(a.truncate(), b.truncate(), c.truncate()).signum();
                if sign == 0.0 {
                    sign = o;
                } else if o != sign {
                    return Err(ValidationError::Inverted(f));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::grid;
    use glam::DVec3;

    #[test]
    fn a_broken_next_link_is_caught() {
        let mut m = grid(2, 2);
        let h = m.halfedges().next().unwrap();
        let n = m.next(h);
        m.halfedges[h.index()].next = m.next(n);
        assert!(matches!(m.validate(), Err(ValidationError::Cycle(..))));
    }

    #[test]
    fn a_flattened_triangle_is_caught() {
        let mut m = grid(1, 1);
        let v = m
            .vertices()
            .find(|&v| m.position(v) == DVec3::new(1.0, 1.0, 0.0))
            .unwrap();
        m.set_position(v, DVec3::new(2.0, 0.0, 0.0));
        assert!(matches!(m.validate(), Err(ValidationError::Degenerate(_))));
    }

    #[test]
    fn a_sliver_is_caught_with_its_angles() {
        // Two triangles on the segment (0,0)-(2,0); the third corner of the
        // second is 10⁻⁷ below it: angles of about 10⁻⁵ degrees, and 180°.
        let sliver = |d: f64| {
            let p = [
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(2.0, 0.0, 0.0),
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::new(1.0, -d, 0.0),
            ];
            SurfaceMesh::from_triangles(&p, &[[0, 1, 2], [0, 3, 1]])
        };
        let mut m = sliver(1e-2).unwrap();
        let v = m.vertices().find(|&v| m.position(v).y < 0.0).unwrap();
        m.set_position(v, DVec3::new(1.0, -1e-7, 0.0));
        match m.validate() {
            Err(ValidationError::Sliver { angles_deg, .. }) => {
                let lo = angles_deg.into_iter().fold(f64::INFINITY, f64::min);
                let hi = angles_deg.into_iter().fold(0.0, f64::max);
                assert!(
                    lo < geom::DEGENERATE_ANGLE_DEG && hi > 179.99,
                    "{angles_deg:?}"
                );
            }
            other => panic!("expected a sliver, got {other:?}"),
        }
        // Built from triangles, it is a typed error naming the triangle.
        assert!(matches!(
            sliver(1e-7),
            Err(crate::mesh::MeshError::SliverTriangle { triangle: 1, .. })
        ));
        // Farther from the line, it is a valid (if thin) triangle.
        sliver(1e-3).unwrap().validate().unwrap();
    }

    #[test]
    fn an_inverted_planar_triangle_is_caught() {
        let mut m = grid(2, 2);
        let v = m
            .vertices()
            .find(|&v| m.position(v) == DVec3::new(1.0, 1.0, 0.0))
            .unwrap();
        m.set_position(v, DVec3::new(2.6, 1.2, 0.0));
        assert!(matches!(m.validate(), Err(ValidationError::Inverted(_))));
    }

    #[test]
    fn a_wrong_anchor_and_a_miscounted_vertex_are_caught() {
        let mut m = grid(2, 2);
        let v = m.vertices().next().unwrap();
        let inner = m.outgoing(v).find(|&h| m.face(h).is_some()).unwrap();
        m.vertices[v.index()].halfedge = inner;
        assert!(matches!(m.validate(), Err(ValidationError::Anchor(_))));
        let mut m = grid(2, 2);
        m.live_faces += 1;
        assert!(matches!(m.validate(), Err(ValidationError::Counts { .. })));
    }
}
