//! Branching (Figures 5.14 and 5.18): a blade that meets several of the
//! active triangles of one incision (a fold, the apex of a ridge struck by
//! the blade's middle) splits the incision.
//!
//! "When a scalpel movement is processed, the next position of the active
//! node is determined by intersecting all triangles incident with the new
//! scalpel position. If multiple active triangles are intersected, then the
//! cut will branch. New incisions are inserted, the old incision is marked as
//! no longer active, and the edges connecting old and new active nodes are
//! dissected." (§5.3.2). The new nodes start close to the old one; the short
//! edges between them disappear as the branches move apart.

use super::{Blade, PathPoint, SurfaceCutter, SurfacePhase};
use crate::cut::incision::IncisionRecord;
use crate::cut::remesh;
use crate::cut::report::{CutEvent, StepReport};
use crate::geom::segment_triangle_intersection;
use crate::mesh::{EdgeId, FaceId, VertexId};
use glam::DVec3;

/// Where the blade meets one active triangle.
#[derive(Clone, Copy, Debug)]
struct StarHit {
    /// Along the blade, from the head (0) to the tip (1).
    t: f64,
    face: FaceId,
    w: [f64; 3],
    at: DVec3,
}

/// Hits closer than this (in h̄) are one place where the blade meets the
/// surface (an edge or a node shared by the triangles it crosses there).
const SAME_PLACE: f64 = 1e-6;

impl SurfaceCutter {
    /// Every place where `blade` meets the triangles at `a` (and, with
    /// `beyond`, the triangles next to them), from the head of the blade to
    /// its tip.
    fn star_hits(&self, a: VertexId, blade: Blade, beyond: bool) -> Vec<StarHit> {
        let mut hits: Vec<StarHit> = Vec::new();
        let mut faces: Vec<FaceId> = self.mesh.vertex_faces(a).collect();
        if beyond {
            for n in self.mesh.neighbours(a) {
                for f in self.mesh.vertex_faces(n) {
                    if !faces.contains(&f) {
                        faces.push(f);
                    }
                }
            }
        }
        for face in faces {
            let [x, y, z] = self.mesh.face_positions(face);
            if let Some(hit) = segment_triangle_intersection(blade.head, blade.tip, x, y, z) {
                let w = hit.barycentric;
                let at = x * w[0] + y * w[1] + z * w[2];
                hits.push(StarHit {
                    t: hit.t,
                    face,
                    w,
                    at,
                });
            }
        }
        hits.sort_by(|p, q| p.t.total_cmp(&q.t));
        let same = SAME_PLACE * self.scale_at(a);
        let mut places: Vec<StarHit> = Vec::with_capacity(hits.len());
        for hit in hits {
            if !places.iter().any(|p| (p.at - hit.at).length() < same) {
                places.push(hit);
            }
        }
        places
    }

    /// Whether a hit lies on a boundary edge of its triangle (the blade
    /// leaving the surface there is an exit, not a branch).
    fn on_boundary_edge(&self, hit: &StarHit) -> bool {
        let hs = self.mesh.face_halfedges(hit.face);
        (0..3).any(|k| hit.w[k] < 1e-9 && self.mesh.is_boundary_edge(hs[(k + 1) % 3].edge()))
    }

    /// Figure 5.14 for the incision being worked on, whose active node is `a`
    /// and whose blade moves to `to`. If the blade meets the active triangles
    /// in several places, a node is put at each, the edges from `a` to them
    /// (and a puncture's constrained edge) are dissected, the incision ends at
    /// `a` and one new incision per node goes on from there. Returns whether
    /// the sub-move was taken care of here.
    pub(super) fn branch(&mut self, report: &mut StepReport, a: VertexId, to: Blade) -> bool {
        let entry_node = match self.inc().phase {
            SurfacePhase::Incising { .. } => None,
            SurfacePhase::Puncture { entry_node, .. } => entry_node,
            _ => return false,
        };
        let pa = self.mesh.position(a);
        // A puncture (a node just put in a struck edge, or by the tip) looks
        // one triangle further: the star of a node in a struck edge is thin,
        // and the blade moving on soon meets one side of the ridge beyond it.
        let puncture = matches!(self.inc().phase, SurfacePhase::Puncture { .. });
        let h = self.scale_at(a);
        let least = self.params.min_submove * h;
        // With the guards (issue 28), no branch of an incision into a node
        // nearer its tip `a` than a cut edge's floor: a blade that went in
        // through a node on the body's ridge branched at once into nodes
        // 0.05 h from it, 2.1°. (A puncture branches as the paper's does:
        // Figure 5.18's three branches start 0.1 h apart.)
        let near = if self.params.guards && !puncture {
            least.max(remesh::CUT_EDGE_FLOOR * h)
        } else {
            least
        };
        let active = self.active_nodes();
        let places: Vec<StarHit> = self
            .star_hits(a, to, puncture)
            .into_iter()
            .filter(|h| {
                let to_a = (h.at - pa).length();
                !self
                    .mesh
                    .face_vertices(h.face)
                    .iter()
                    .any(|&v| v != a && active.contains(&v))
                    && !active
                        .iter()
                        .any(|&b| b != a && (self.mesh.position(b) - h.at).length() <= to_a)
                    && !self.on_boundary_edge(h)
            })
            .collect();
        let hits: Vec<StarHit> = places
            .iter()
            .copied()
            .filter(|h| (h.at - pa).length() > near)
            .collect();
        if hits.len() < 2 {
            // A node struck by the blade's middle (or a puncture) that the
            // blade meets on both sides, too close yet for nodes there: it
            // waits until the blade is deeper and the places are apart.
            // (With the guards, so does an incision whose places are apart
            // but not yet by the floor.)
            let apart = places
                .iter()
                .filter(|h| (h.at - pa).length() > least)
                .count();
            return places.len() >= 2 && (puncture || (self.params.guards && apart >= 2));
        }
        // A node at each place, none joined to another (§5.3.2: a triangle
        // has at most one active node).
        let mut nodes: Vec<(VertexId, PathPoint)> = Vec::with_capacity(hits.len());
        for hit in &hits {
            let Some(n) = self.node_at(a, hit.at) else {
                continue;
            };
            if nodes
                .iter()
                .any(|&(m, _)| self.mesh.find_halfedge(m, n).is_some())
            {
                continue;
            }
            let point = PathPoint {
                at: self.mesh.position(n),
                uv: self.mesh.vertex_uv(n),
            };
            nodes.push((n, point));
        }
        let mut path: Vec<EdgeId> = nodes
            .iter()
            .filter_map(|&(n, _)| self.mesh.find_halfedge(a, n).map(|h| h.edge()))
            .collect();
        if let Some(e) = entry_node
            && let Some(h) = self.mesh.find_halfedge(e, a)
        {
            path.push(h.edge());
        }
        if nodes.len() < 2 || path.len() < nodes.len() || self.mesh.can_dissect_path(&path).is_err()
        {
            // Not a branch after all: the incision goes on from the nearest node.
            return match nodes.first() {
                Some(&(n, point)) => {
                    self.go_on_from(report, a, n, point);
                    true
                }
                None => false,
            };
        }
        let a_point = PathPoint {
            at: pa,
            uv: self.mesh.vertex_uv(a),
        };
        let opened = self.mesh.dissect_path(&path);
        report.push(CutEvent::Branched {
            node: a,
            at: pa,
            into: nodes.len(),
        });
        report.push(CutEvent::Dissected {
            edges: opened.edges.iter().flatten().copied().collect(),
        });
        // The old incision ends at a ...
        {
            let inc = self.inc_mut();
            inc.phase = SurfacePhase::Outside;
            inc.pinned = None;
        }
        let rec = self.record();
        rec.realized.push(pa);
        rec.finished = true;
        report.push(CutEvent::Finished);
        // ... and a new one goes on from it to each node, in the order they lie
        // along the blade.
        let mut new = Vec::with_capacity(nodes.len());
        for &(n, point) in &nodes {
            self.start_incision(
                SurfacePhase::Incising {
                    active: n,
                    path: vec![a_point, point],
                },
                IncisionRecord {
                    realized: vec![pa],
                    scalpel: vec![pa, point.at],
                    ..Default::default()
                },
            );
            new.push(self.cur);
        }
        for k in new {
            self.cur = k;
            if let Some(n) = self.cur_active() {
                self.legalize_around(report, n);
            }
        }
        true
    }

    /// A node at `x` in the star of `a`: inserted in the triangle it lies in,
    /// or on the (interior) edge it lies on. `None` where no node can go.
    fn node_at(&mut self, a: VertexId, x: DVec3) -> Option<VertexId> {
        let (f, w, y) = self.locate_in_star(a, x)?;
        let uv = self.uv_in(f, w);
        let n = if w.iter().all(|&c| c > 1e-6) && self.mesh.can_insert_in_face(f, y).is_ok() {
            self.mesh.insert_in_face(f, y)
        } else {
            let k = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
            let e = self.mesh.face_halfedges(f)[(k + 1) % 3].edge();
            if self.mesh.is_boundary_edge(e) || self.mesh.can_split_edge(e, y).is_err() {
                return None;
            }
            self.mesh.split_edge(e, y)
        };
        self.mesh.set_vertex_uv(n, uv);
        Some(n)
    }

    /// The incision being worked on goes on from `a` to the new node `n`
    /// next to it, as one incision.
    fn go_on_from(&mut self, report: &mut StepReport, a: VertexId, n: VertexId, point: PathPoint) {
        match self.inc().phase.clone() {
            SurfacePhase::Incising { .. } => {
                self.cut_on_to(report, a, n, point);
            }
            SurfacePhase::Puncture {
                entry,
                entry_node,
                mut path,
                ..
            } => {
                // The puncture's active node moves to n; a constrained edge to
                // the old one is let go, and the entry fix-up starts again.
                if let Some(e) = entry_node
                    && let Some(h) = self.mesh.find_halfedge(e, a)
                {
                    self.mesh.unlock_edge(h.edge());
                }
                path.push(point);
                self.inc_mut().phase = SurfacePhase::Puncture {
                    active: n,
                    entry,
                    entry_node: None,
                    path,
                };
            }
            _ => {}
        }
    }
}
