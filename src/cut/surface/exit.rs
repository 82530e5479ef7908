//! How an incision ends: exit prediction at the boundary (Figure 5.7, taken
//! in the tangent plane), or the contact ending where the active node is
//! (the blade withdrawn or lifted).

use super::chart::TangentChart;
use super::{SurfaceCutter, SurfacePhase};
use crate::cut::relax;
use crate::cut::remesh::{self, Chart};
use crate::cut::report::{CutEvent, StepReport};
use crate::mesh::VertexId;
use glam::{DVec2, DVec3};

impl SurfaceCutter {
    /// Figure 5.7 on a surface: exit prediction (in the tangent plane),
    /// dissection and contraction.
    pub(super) fn predict_exit(&mut self, report: &mut StepReport, a: VertexId, dir: DVec3) {
        let chart = TangentChart::at(&self.mesh, a);
        let d = chart.p2(chart.o + dir).normalize_or_zero();
        if d == DVec2::ZERO {
            return;
        }
        let pa = chart.p2(self.mesh.position(a));
        let reach = self.params.eps_exit * self.scale_at(a);
        let ray_end = pa + d * reach;
        let forbidden = &self.scalpels[self.sc].forbidden;
        let Some((l, y)) = remesh::exit_crossing(
            &self.mesh,
            a,
            &chart,
            pa,
            ray_end,
            forbidden,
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
        let pz = self.mesh.position(z);
        self.scalpels[self.sc].add_exit(pz, forbidden);
        let rec = self.record();
        rec.realized.push(pz);
        rec.scalpel.push(y);
        rec.finished = true;
        self.inc_mut().phase = SurfacePhase::Outside;
        report.push(CutEvent::Finished);
    }

    /// Ours (issue 28, with the guards and `relaxation`): the node a
    /// puncture leaves where its blade was drawn out, inside the skin, is
    /// relaxed as the nodes behind the scalpel are (up to three moves, each
    /// followed by flips), instead of staying where the tip dragged it: a
    /// blade that went in and straight back out on `body:24` left 0.16°.
    fn settle_dent(&mut self, report: &mut StepReport, v: VertexId) {
        if !self.params.guards || self.params.relaxation == 0 {
            return;
        }
        let frozen = self.active_nodes();
        let surface = self.on_reference();
        let mut moved = 0;
        for _ in 0..3 {
            if !relax::is_free(&self.mesh, v, &frozen)
                || !relax::relax_node(&mut self.mesh, v, Some(&surface))
            {
                break;
            }
            moved += 1;
            self.legalize_around(report, v);
        }
        if moved > 0 {
            report.push(CutEvent::Relaxed(moved));
        }
    }

    /// The incision being worked on ends where its active node is: a dent or
    /// a puncture not yet fixed up stays as it is, an incision ends at the
    /// active node.
    pub(super) fn end_contact(&mut self, report: &mut StepReport) {
        match std::mem::replace(&mut self.inc_mut().phase, SurfacePhase::Outside) {
            SurfacePhase::Outside => {}
            SurfacePhase::Dent { active, .. } => {
                report.push(CutEvent::DentLeft { node: active });
                self.record().finished = true;
                report.push(CutEvent::Finished);
            }
            SurfacePhase::Puncture {
                active,
                entry_node,
                entry,
                ..
            } => {
                // Ours, as in the plane: a puncture fixed up is opened as an
                // incision from the entry to the active node (at its
                // midpoint), not left as a dent.
                if let Some(e) = entry_node
                    && self.params.guards
                    && let Some(x) =
                        remesh::opens_at_end(&self.mesh, e, active, self.scale_at(active))
                {
                    let uv = (self.mesh.vertex_uv(e) + self.mesh.vertex_uv(active)) * 0.5;
                    let placed = |mesh: &mut crate::mesh::SurfaceMesh, m| mesh.set_vertex_uv(m, uv);
                    if remesh::open_puncture(report, &mut self.mesh, e, active, x, placed).is_some()
                    {
                        let pa = self.mesh.position(active);
                        let rec = self.record();
                        rec.realized = vec![entry.at, x, pa];
                        rec.finished = true;
                        report.push(CutEvent::Finished);
                        return;
                    }
                }
                remesh::free_entry_edge(&mut self.mesh, active, entry_node);
                self.settle_dent(report, active);
                report.push(CutEvent::DentLeft { node: active });
                self.record().finished = true;
                report.push(CutEvent::Finished);
            }
            SurfacePhase::Incising { active, .. } => {
                self.inc_mut().pinned = None;
                let at = self.mesh.position(active);
                let rec = self.record();
                rec.realized.push(at);
                rec.finished = true;
                report.push(CutEvent::Finished);
            }
        }
    }
}
