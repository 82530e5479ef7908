//! Annihilation (Figure 5.13) on a surface: the shared mechanism
//! ([`crate::cut::annihilation`]) in the tangent plane of the active node,
//! and the bookkeeping of the incisions that end there.

use super::chart::TangentChart;
use super::{SurfaceCutter, SurfacePhase};
use crate::cut::annihilation;
use crate::cut::report::{CutEvent, StepReport};
use crate::mesh::VertexId;
use glam::DVec3;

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
    /// then ended, with those it met).
    pub(super) fn annihilate(&mut self, report: &mut StepReport, a: VertexId, dir: DVec3) -> bool {
        if !matches!(self.inc().phase, SurfacePhase::Incising { .. }) {
            return false;
        }
        let others = self.other_incising(a);
        if others.is_empty() {
            return false;
        }
        let chart = TangentChart::at(&self.mesh, a);
        let surface = self.on_reference();
        let Some(met) = annihilation::annihilate(
            report,
            &mut self.mesh,
            &self.params,
            &self.scale,
            (self.cur, a),
            dir,
            &chart,
            &others,
            Some(&surface),
        ) else {
            return false;
        };
        for (k, node) in met.ended {
            // Its exit is where its own active node was: the forbidden edges
            // are cleared once its blade is 2 eps_exit from there.
            let was = self.mesh.position(node);
            let (id, owner) = (self.active[k].id, self.active[k].owner);
            self.active[k].phase = SurfacePhase::Outside;
            self.active[k].pinned = None;
            let rec = &mut self.incisions[id.index()];
            rec.realized.push(met.at);
            rec.finished = true;
            report.push(CutEvent::Finished);
            if let Some(s) = self.scalpels.iter_mut().find(|s| s.id == owner) {
                s.add_exit(was, met.forbidden.clone());
            }
        }
        true
    }
}
