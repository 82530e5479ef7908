//! Annihilation (Figure 5.13): incisions that meet become one cut.
//!
//! The restrictions of §5.3.2 keep an active node from being joined to
//! another; a node next to both (a *restricted* node) cannot be removed and
//! an edge between them (a *restricted* edge) cannot be flipped. So when an
//! active node comes within `eps_edge` of a restricted node, every edge from
//! that node to an active node is dissected, and the incisions end there,
//! joined (an active node moving away from such a node, as two branches
//! do just after they split, leaves it be). When it comes close to a restricted edge instead, its movement is
//! extrapolated, a node is put where it meets the edge, and the annihilation
//! proceeds from that node. (A boundary exit, Figure 5.7, is the special case
//! where what the incision meets is the boundary.)

use super::chart::TangentChart;
use super::{SurfaceCutter, SurfacePhase};
use crate::cut::remesh::{self, Chart};
use crate::cut::report::{CutEvent, StepReport};
use crate::cut::segment_crossing;
use crate::mesh::{EdgeId, HalfEdgeId, VertexId};
use glam::{DVec2, DVec3};

/// Another incision is met when its active node lies within this cosine of
/// the direction the active node moves in (60°): head-on, or converging.
const MEETING: f64 = 0.5;

impl SurfaceCutter {
    /// The active nodes of incisions in progress, other than `a`, that are
    /// cut into the boundary (an incision past its entry fix-up), with their
    /// index in `active`.
    fn other_incising(&self, a: VertexId) -> Vec<(usize, VertexId)> {
        (0..self.active.len())
            .filter_map(|k| match self.active[k].phase {
                SurfacePhase::Incising { active, .. } if active != a => Some((k, active)),
                _ => None,
            })
            .collect()
    }

    /// Figure 5.13 for the incision being worked on, whose active node `a`
    /// just moved by `dir`. Returns whether it annihilated (the incision has
    /// then ended).
    pub(super) fn annihilate(&mut self, report: &mut StepReport, a: VertexId, dir: DVec3) -> bool {
        if !matches!(self.inc().phase, SurfacePhase::Incising { .. }) {
            return false;
        }
        let others = self.other_incising(a);
        if others.is_empty() {
            return false;
        }
        // The incisions a moves towards: their active nodes lie ahead of it,
        // within MEETING of its direction, and within 2 eps_edge of the node
        // they would meet at (incisions side by side or converging without
        // meeting, and branches that have just split, do not meet).
        let pa = self.mesh.position(a);
        let ahead = dir.normalize_or_zero();
        let met_ahead: Vec<(VertexId, DVec3, f64)> = others
            .iter()
            .map(|&(_, b)| b)
            .filter_map(|b| {
                let pb = self.mesh.position(b);
                let d = pb - pa;
                (d.dot(ahead) >= MEETING * d.length())
                    .then(|| (b, pb, 2.0 * self.params.eps_edge * self.scale_at(b)))
            })
            .collect();
        if met_ahead.is_empty() {
            return false;
        }
        let is_met = |v: VertexId, at: DVec3| {
            met_ahead
                .iter()
                .any(|&(b, pb, reach)| b == v && (pb - at).length() <= reach)
        };
        // A restricted node within eps_edge that a moves towards.
        let near = self.mesh.neighbours(a).find(|&r| {
            let pr = self.mesh.position(r);
            !self.mesh.is_boundary_vertex(r)
                && (pr - pa).dot(dir) > 0.0
                && self.mesh.neighbours(r).any(|b| is_met(b, pr))
                && remesh::too_close(&self.mesh, &self.params, self.h_mean, a, r)
        });
        let inserted = near.is_none();
        let r = match near {
            Some(r) => r,
            None => match self.restricted_edge_ahead(a, dir, &is_met) {
                Some((l, y)) => {
                    if self.mesh.can_split_edge(l.edge(), y).is_err() {
                        return false;
                    }
                    // The split interpolates the texture coordinates along it.
                    self.mesh.split_edge(l.edge(), y)
                }
                None => return false,
            },
        };
        // Every edge from r to an active node: a's and the others'.
        let mut path: Vec<EdgeId> = Vec::new();
        let mut met: Vec<usize> = Vec::new();
        let pr = self.mesh.position(r);
        for h in self.mesh.outgoing(r) {
            let v = self.mesh.target(h);
            if v == a {
                path.push(h.edge());
            } else if is_met(v, pr)
                && let Some(&(k, _)) = others.iter().find(|&&(_, b)| b == v)
            {
                path.push(h.edge());
                met.push(k);
            }
        }
        if met.is_empty() || self.mesh.can_dissect_path(&path).is_err() {
            return false;
        }
        let at = self.mesh.position(r);
        let opened = self.mesh.dissect_path(&path);
        report.push(CutEvent::Annihilated {
            node: r,
            at,
            incisions: 1 + met.len(),
            inserted,
        });
        report.push(CutEvent::Dissected {
            edges: opened.edges.iter().flatten().copied().collect(),
        });
        // The boundary edges now at the meeting point are forbidden to every
        // scalpel whose incision ended here, as after an exit.
        let mut nodes: Vec<VertexId> = vec![r, a];
        nodes.extend(
            met.iter()
                .filter_map(|&k| others.iter().find(|o| o.0 == k).map(|o| o.1)),
        );
        nodes.extend(opened.duplicated.iter().copied());
        let mut forbidden: Vec<EdgeId> = Vec::new();
        for &v in nodes.iter().filter(|&&v| self.mesh.is_vertex_alive(v)) {
            for h in self.mesh.outgoing(v) {
                if self.mesh.is_boundary_edge(h.edge()) && !forbidden.contains(&h.edge()) {
                    forbidden.push(h.edge());
                }
            }
        }
        let mine = self.cur;
        for k in std::iter::once(mine).chain(met) {
            let (id, owner) = (self.active[k].id, self.active[k].owner);
            self.active[k].phase = SurfacePhase::Outside;
            self.active[k].pinned = None;
            let rec = &mut self.incisions[id.index()];
            rec.realized.push(at);
            rec.finished = true;
            report.push(CutEvent::Finished);
            if let Some(s) = self.scalpels.iter_mut().find(|s| s.id == owner) {
                s.add_exit(at, forbidden.clone());
            }
        }
        true
    }

    /// A restricted edge (opposite `a` in one of its triangles, with the
    /// active node of an incision it meets, `is_met`, opposite it in the other) that the movement `dir` of `a`,
    /// extrapolated by `eps_edge`, crosses: the edge (as the half-edge in
    /// `a`'s triangle) and the point.
    fn restricted_edge_ahead(
        &self,
        a: VertexId,
        dir: DVec3,
        is_met: &impl Fn(VertexId, DVec3) -> bool,
    ) -> Option<(HalfEdgeId, DVec3)> {
        let chart = TangentChart::at(&self.mesh, a);
        let d = chart.p2(chart.o + dir).normalize_or_zero();
        if d == DVec2::ZERO {
            return None;
        }
        let pa = chart.p2(self.mesh.position(a));
        let reach = self.params.eps_edge * self.scale_at(a);
        let ray_end = pa + d * reach;
        let mut best: Option<(f64, HalfEdgeId, DVec3)> = None;
        for h in self.mesh.outgoing(a) {
            if self.mesh.face(h).is_none() {
                continue;
            }
            let l = self.mesh.next(h);
            let across = l.twin();
            if self.mesh.face(across).is_none() {
                continue;
            }
            let b = self.mesh.origin(self.mesh.prev(across));
            let (u3, w3) = (
                self.mesh.position(self.mesh.origin(l)),
                self.mesh.position(self.mesh.target(l)),
            );
            let (u, w) = (chart.p2(u3), chart.p2(w3));
            if let Some((t, y)) = segment_crossing(pa, ray_end, u, w)
                && best.is_none_or(|(bt, _, _)| t < bt)
            {
                let y3 = chart.on_edge(y, u, w, u3, w3);
                if is_met(b, y3) {
                    best = Some((t, l, y3));
                }
            }
        }
        best.map(|(_, l, y)| (l, y))
    }
}
