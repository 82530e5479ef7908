//! A sub-move (§5.3.1): the new blade is intersected with the active
//! triangles, and the active node is moved there with step-size control;
//! when the blade no longer meets the surface around it, the incision is
//! withdrawn.

use super::chart::{TangentChart, vertex_normal};
use super::{Blade, FlipRule, PathPoint, SurfaceCutter, SurfacePhase};
use crate::cut::remesh::{self, Chart};
use crate::cut::report::{CutEvent, Refusal, StepReport};
use crate::cut::restrictions;
use crate::geom::{self, orient2d, segment_triangle_intersection};
use crate::mesh::{FaceId, HalfEdgeId, VertexId};
use glam::DVec3;

/// How near (degrees) to a cut edge at a snapped node the blade may be and
/// still be behind it ([`SurfaceCutter::behind_pinned`]): about in line
/// with the edge. (At 10° and more the hold also changes cuts that did not
/// stall: the tilted blade's smallest angle fell from 22.0° to 20.2°.)
const PINNED_BACK_DEG: f64 = 6.0;

/// How far behind the tip, in local edge lengths, the blade must meet the
/// surface to be in its own slit ([`SurfaceCutter::blade_in_own_slit`]): a
/// tilted blade's meeting point wanders a little about the tip as it moves
/// on (at 0.05 or 0.1 the tilted blade of the README kept 19.9° rather than
/// 20.6°; at 0.2 every paper_figures line is as without the slit).
const SLIT_BEHIND: f64 = 0.2;

/// How far behind the front (the farthest the tip has gone since the last
/// incision node), in local edge lengths, the blade is in its own slit
/// however near the tip it is ([`SurfaceCutter::blade_in_own_slit`]): a
/// blade that creeps back along its cut by less than [`SLIT_BEHIND`] at
/// each move dragged the tip back onto the last incision node (3.6° on
/// `bell:22` under a shaky blade). Twice [`SLIT_BEHIND`]: at that the
/// tilted blade of the README wanders about its tip as before (at
/// [`SLIT_BEHIND`] its smallest angle fell from 20.6° to 16.3°).
const SLIT_BEHIND_FRONT: f64 = 0.4;

/// Where the blade meets the surface around the active node.
#[derive(Clone, Copy, Debug)]
pub(super) struct Target {
    pub(super) at: DVec3,
    /// The triangle it lies in and its barycentric coordinates, when it is on
    /// the mesh (not in the tangent plane beyond its boundary).
    pub(super) face: Option<(FaceId, [f64; 3])>,
}

impl SurfaceCutter {
    /// One sub-move of the incision being worked on, to blade `to`: the
    /// active node follows the blade, then the active triangles are remeshed.
    pub(super) fn follow(&mut self, report: &mut StepReport, to: Blade) {
        let Some(a) = self.cur_active() else { return };
        if self.branch(report, a, to) {
            return;
        }
        let target = self.blade_meets_surface(a, to);
        if self.blade_in_own_slit(a, to, target) {
            report.push(CutEvent::InSlit);
            return;
        }
        let Some(target) = target else {
            report.push(CutEvent::Withdrawn);
            self.end_contact(report);
            return;
        };
        if let SurfacePhase::Dent { entry, .. } = self.inc().phase
            && target.face.is_none()
        {
            // Beyond the boundary while denting: moved back out the way it came.
            let chart = TangentChart::at(&self.mesh, a);
            if (chart.p2(target.at) - chart.p2(entry.at)).length()
                < (chart.p2(self.mesh.position(a)) - chart.p2(entry.at)).length()
            {
                self.end_contact(report);
                return;
            }
            // Or out across another part of the boundary (a corner), once the
            // node has left the entry point: the dent is undone, as in the
            // plane, rather than dragged along outside the mesh (on `bell:22`
            // a blade leaning 60° took a corner node 6 h̄ out).
            if self.mesh.position(a) != entry.at {
                if !self.undo_dent(report, a, entry) {
                    self.end_contact(report);
                }
                return;
            }
        }
        let cur = self.mesh.position(a);
        let dir = target.at - cur;
        let met = target.at;
        let target = self.held_near_puncture(a, target);
        self.drive(report, a, target);
        if self.inc().phase != SurfacePhase::Outside {
            let rec = self.record();
            if rec.scalpel.last() != Some(&met) {
                rec.scalpel.push(met);
            }
        }
        if let Some(a) = self.cur_active() {
            self.remesh(report, a, dir);
        }
    }

    /// With [`CutParams::guards`](crate::cut::CutParams::guards): whether the
    /// blade `to` is back in the incision whose tip is `a`
    /// ([`remesh::in_own_slit`]): where it meets the active triangles
    /// (`target`), or, meeting none of them, where it goes through the mesh
    /// beside the cut. Then the tip waits for it, rather than being dragged
    /// back along its own cut or the incision being withdrawn.
    fn blade_in_own_slit(&mut self, a: VertexId, to: Blade, target: Option<Target>) -> bool {
        if !self.params.guards || !matches!(self.inc().phase, SurfacePhase::Incising { .. }) {
            return false;
        }
        let scale = self.scale_at(a);
        let mut points: Vec<DVec3> = match target {
            Some(t) => vec![t.at],
            None => self
                .blade_through(to)
                .into_iter()
                .filter_map(|(c, _)| match c {
                    super::blade::Contact::Tip { at, .. } => Some(at),
                    _ => None,
                })
                .collect(),
        };
        if points.is_empty()
            && let Some(at) = self.blade_meets_tangent_plane(a, to)
            && self.alongside_realized(at)
        {
            // Through the slit itself: a blade that runs along a cut edge
            // goes between its two sides and, by rounding, meets neither
            // triangle nor any other (a shaky blade back over its cut on
            // `bell:22` was withdrawn there, 0.26 h behind the tip, and
            // entered its own slit again as a dent that never fixed up).
            points.push(at);
        }
        if points.is_empty() {
            return false;
        }
        // The front: the path point farthest from the last incision node.
        let front = match &self.inc().phase {
            SurfacePhase::Incising { path, .. } => path.first().and_then(|back| {
                path.iter()
                    .max_by(|x, y| {
                        (x.at - back.at)
                            .length_squared()
                            .total_cmp(&(y.at - back.at).length_squared())
                    })
                    .map(|p| p.at)
            }),
            _ => None,
        }
        .unwrap_or(self.mesh.position(a));
        let realized = &self.incisions[self.inc().id.index()].realized;
        let (reach, behind) = (remesh::SLIT_REACH * scale, SLIT_BEHIND * scale);
        let behind_front = SLIT_BEHIND_FRONT * scale;
        points.into_iter().any(|p| {
            remesh::in_own_slit(&self.mesh, a, realized, p, reach, behind)
                || remesh::in_own_slit_from(&self.mesh, a, front, realized, p, reach, behind_front)
        })
    }

    /// Whether `at` lies alongside the realized incision being worked on
    /// (with the tip), not past either of its ends
    /// ([`remesh::nearest_piece`]): past its start, a blade that meets
    /// nothing is out of the mesh there, not in its slit.
    fn alongside_realized(&self, at: DVec3) -> bool {
        let mut line = self.incisions[self.inc().id.index()].realized.clone();
        if let Some(a) = self.cur_active() {
            line.push(self.mesh.position(a));
        }
        remesh::nearest_piece(&line, at).is_some_and(|(_, _, past_end)| !past_end)
    }

    /// Where `blade` crosses the tangent plane at `a` (the plane through it
    /// normal to its vertex normal), if its ends lie on both sides.
    fn blade_meets_tangent_plane(&self, a: VertexId, blade: Blade) -> Option<DVec3> {
        let pa = self.mesh.position(a);
        let n = vertex_normal(&self.mesh, a).normalize_or_zero();
        let (sh, st) = ((blade.head - pa).dot(n), (blade.tip - pa).dot(n));
        (sh * st < 0.0).then(|| blade.head + (blade.tip - blade.head) * (sh / (sh - st)))
    }

    /// Our addition (with `bend_tolerance`, following the path): before the
    /// puncture fix-up, the active node goes no farther than 2 `eps_entry`
    /// from the entry point in one sub-move, so that the fix-up, due at
    /// `eps_entry`, finds the entry point in the node's star and puts its
    /// node there. A blade nearly in the tangent plane moves its meeting with
    /// the surface fast: a blade leaning 60° over `bell:22` had its node in
    /// the nearest point of the star instead, and the incision started 1 h̄
    /// after the entry.
    fn held_near_puncture(&self, a: VertexId, target: Target) -> Target {
        let SurfacePhase::Puncture {
            entry,
            entry_node: None,
            ..
        } = &self.inc().phase
        else {
            return target;
        };
        let reach = 2.0 * self.params.eps_entry * self.scale_at(a);
        let d = (target.at - entry.at).length();
        if self.params.bend_tolerance.is_none() || target.face.is_none() || d <= reach {
            return target;
        }
        let toward = entry.at + (target.at - entry.at) * (reach / d);
        match self.locate_in_star(a, toward) {
            Some((f, w, at)) => Target {
                at,
                face: Some((f, w)),
            },
            None => target,
        }
    }

    /// [`CutEvent::DentUndone`]: the dented node `a` goes back to the entry
    /// point when no triangle inverts or becomes degenerate there, and the
    /// incision ends. Returns whether it did.
    fn undo_dent(&mut self, report: &mut StepReport, a: VertexId, entry: PathPoint) -> bool {
        if !self.mesh.can_move_vertex(a, entry.at) {
            return false;
        }
        self.mesh.set_position(a, entry.at);
        self.mesh.set_vertex_uv(a, entry.uv);
        self.inc_mut().phase = SurfacePhase::Outside;
        report.push(CutEvent::DentUndone { node: a });
        self.record().finished = true;
        report.push(CutEvent::Finished);
        self.legalize_around(report, a);
        true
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
        let forbidden = &self.scalpels[self.sc].forbidden;
        let near_boundary = matches!(self.inc().phase, SurfacePhase::Dent { .. })
            || self.mesh.outgoing(a).any(|h: HalfEdgeId| {
                self.mesh.face(h).is_some() && {
                    let l = self.mesh.next(h).edge();
                    self.mesh.is_boundary_edge(l) && !forbidden.contains(&l)
                }
            });
        if let Some(at) = self.blade_meets_tangent_plane(a, blade) {
            let d = (at - pa).length();
            // Beyond the boundary (for the exit), or through the active node
            // itself, where rounding can make every triangle test miss.
            if (near_boundary && d < 2.0 * self.scale_at(a)) || d < 0.1 * self.scale_at(a) {
                return Some(Target { at, face: None });
            }
        }
        None
    }

    /// The face of `a`'s star nearest `x`, with the barycentric coordinates of
    /// the nearest point.
    pub(super) fn locate_in_star(
        &self,
        a: VertexId,
        x: DVec3,
    ) -> Option<(FaceId, [f64; 3], DVec3)> {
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
        if (target.at - self.mesh.position(a)).length() < self.params.min_submove * self.scale_at(a)
        {
            self.inc_mut().pinned = Some(a);
            return true;
        }
        // With the guards, nor while the blade is within the cut edges'
        // floor of the node and its cut edges (`near_own_cut`).
        if self.behind_pinned(a, target.at)
            || (self.params.guards && self.near_own_cut(a, target.at))
        {
            self.inc_mut().pinned = Some(a);
            return true;
        }
        let uv = self.uv_in(f, w);
        if !w.iter().all(|&c| c > 1e-6) || self.mesh.can_insert_in_face(f, target.at).is_err() {
            return false;
        }
        let n = self.mesh.insert_in_face(f, target.at);
        self.mesh.set_vertex_uv(n, uv);
        self.cut_on_to(report, a, n, PathPoint { at: target.at, uv })
    }

    /// With the guards: whether `at` lies within [`remesh::CUT_EDGE_FLOOR`]
    /// local edge lengths of a cut edge at the snapped node `a` (or of `a`
    /// itself). A node put there, to go on cutting from `a`, would make a
    /// cut edge shorter than the floor or a sliver with the old one, and
    /// the exit prediction could find the slit's own side ahead of it: on
    /// the walking character's leg, whose swing takes the blade back and
    /// forth along the cut in the leg's own pose, 2.8° (and, with the node
    /// nudged toward its triangle's middle instead, an exit at the
    /// incision's own split node on a straight drag across the bell); on
    /// the tilted blade of the README, 1.1°. The snapped node waits for the
    /// blade.
    fn near_own_cut(&self, a: VertexId, at: DVec3) -> bool {
        let r = remesh::CUT_EDGE_FLOOR * self.scale_at(a);
        let pa = self.mesh.position(a);
        self.mesh
            .outgoing(a)
            .filter(|&h| self.mesh.is_boundary_edge(h.edge()))
            .any(|h| {
                let pb = self.mesh.position(self.mesh.target(h));
                geom::point_segment_distance(at, pa, pb).0 < r
            })
    }

    /// Whether `at` lies back along the incision from the node `a` it was
    /// snapped onto, within [`PINNED_BACK_DEG`] of one of its cut edges. The
    /// active node snaps onto a node ahead of it before the blade gets
    /// there; a node put at the blade then, behind the snapped node, made a
    /// triangle with the last cut edge that was flat already (176°), the
    /// new active node could not move in it, and the incision stalled and
    /// was withdrawn, 1.9 h̄ from the path (two of 200 random strokes on
    /// `bell:22`). The snapped node waits for the blade instead.
    fn behind_pinned(&self, a: VertexId, at: DVec3) -> bool {
        let pa = self.mesh.position(a);
        self.mesh
            .outgoing(a)
            .filter(|&h| self.mesh.is_boundary_edge(h.edge()))
            .any(|h| {
                geom::angle_at(pa, self.mesh.position(self.mesh.target(h)), at).to_degrees()
                    < PINNED_BACK_DEG
            })
    }

    /// The incision being worked on, at node `a`, goes on to the node `n`
    /// next to it: the edge between them is dissected, `a` becomes a node of
    /// the realized incision and `n` the active node. Returns whether it did.
    pub(super) fn cut_on_to(
        &mut self,
        report: &mut StepReport,
        a: VertexId,
        n: VertexId,
        point: PathPoint,
    ) -> bool {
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
        self.inc_mut().pinned = None;
        self.inc_mut().phase = SurfacePhase::Incising {
            active: n,
            path: vec![from, point],
        };
        true
    }

    /// Whether moving `a` to `p` keeps its triangles valid, in 3D and seen in
    /// the tangent plane at `a`.
    fn can_move(&self, a: VertexId, p: DVec3, chart: &TangentChart) -> bool {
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
        if self.inc_mut().pinned.take() == Some(a) && self.continue_from_pinned(report, a, target) {
            return;
        }
        if self.params.guards
            && let Some((e, x)) = remesh::seam_crossing_ahead(
                &self.mesh,
                a,
                target.at,
                remesh::CUT_EDGE_FLOOR * self.scale_at(a),
            )
        {
            let node = self.mesh.split_edge(e, x);
            report.push(CutEvent::SeamSplit { node, at: x });
        }
        let chart = TangentChart::at(&self.mesh, a);
        if !self.can_move(a, target.at, &chart) {
            self.clear_the_way(report, a, target.at, &chart);
            let chart = TangentChart::at(&self.mesh, a);
            if self.params.relaxation > 0
                && !self.can_move(a, cur.lerp(target.at, 1.0 / 64.0), &chart)
            {
                self.relax_blockers(report, a);
            }
        }
        let chart = TangentChart::at(&self.mesh, a);
        let old_uv = self.mesh.vertex_uv(a);
        let new_uv = match target.face {
            Some((f, w))
                if self.mesh.is_face_alive(f) && self.mesh.vertex_faces(a).any(|g| g == f) =>
            {
                Some(self.uv_in(f, w))
            }
            _ => None,
        };
        // (In a puncture, once its entry edge is in: that edge is locked.
        // In a dent, its edges along the boundary: the blade drawn back to
        // the nodes it went in beside made 3.9° on `body:24`.)
        let cut_floor = (self.params.guards
            && matches!(
                self.inc().phase,
                SurfacePhase::Incising { .. }
                    | SurfacePhase::Dent { .. }
                    | SurfacePhase::Puncture {
                        entry_node: Some(_),
                        ..
                    }
            ))
        .then(|| remesh::CUT_EDGE_FLOOR * self.scale_at(a));
        // With the guards, a second try with the floor on the locked edges
        // alone (a puncture's entry edge) when the first finds no move: the
        // floor holds the tip where the blade wanders about it, but a tip
        // cut on back from a node it snapped to comes forward past that
        // node (on `bell:14` it stayed behind it). A locked edge keeps its
        // floor: nothing else lengthens it.
        // (A dent keeps its floor: one that cannot deepen is fixed up below.)
        let incising = matches!(self.inc().phase, SurfacePhase::Incising { .. });
        let tries = if cut_floor.is_some() && incising {
            2
        } else {
            1
        };
        for attempt in 0..tries {
            let floor = cut_floor.map(|f| (f, attempt == 1));
            if let Some((x, t)) = self.first_move(a, target.at, &chart, floor) {
                self.mesh.set_position(a, x);
                if let Some(uv) = new_uv
                    && !self.mesh.is_seam_vertex(a)
                {
                    self.mesh.set_vertex_uv(a, old_uv.lerp(uv, t));
                }
                let uv = self.mesh.vertex_uv(a);
                if let Some(path) = self.path_mut() {
                    path.push(PathPoint { at: x, uv });
                }
                return;
            }
        }
        if let SurfacePhase::Dent { entry, .. } = self.inc().phase
            && cur != entry.at
        {
            // A dent that cannot deepen is fixed up early (as in 2D).
            self.entry_fix_up(report, a, entry);
            return;
        }
        report.push(CutEvent::Refused(Refusal::StepLimited));
    }

    /// The step-size control of [`Self::drive`]: the first of the moves of
    /// `a` toward `to`, the whole way then halved twelve times, that keeps
    /// its triangles valid (in 3D and in `chart`), presses on no restricted
    /// edge and, with the guards, keeps the triangles at `a` in shape and
    /// its cut and locked edges at least `floor` long (its locked ones
    /// alone when `floor` says so) and `a` off the boundary nodes joined to
    /// it ([`remesh::keeps_off_boundary_nodes`]). Returns where, and the fraction
    /// of the way.
    fn first_move(
        &self,
        a: VertexId,
        to: DVec3,
        chart: &TangentChart,
        floor: Option<(f64, bool)>,
    ) -> Option<(DVec3, f64)> {
        let cur = self.mesh.position(a);
        let active = self.active_nodes();
        let limit = self.params.flip_deviation * self.scale_at(a);
        let node_floor = remesh::BOUNDARY_NODE_FLOOR * self.scale_at(a);
        let rule = FlipRule::new(
            &self.scalpels[self.sc].forbidden,
            &self.reference,
            limit,
            &active,
        );
        let mut t = 1.0;
        for _ in 0..13 {
            let x = cur.lerp(to, t);
            if self.can_move(a, x, chart)
                && !restrictions::presses_on_restricted_edge(&self.mesh, a, x, &active)
                && (!self.params.guards
                    || remesh::move_keeps_shape_with(&self.mesh, a, x, |m, e| {
                        rule.allows(m, e) && remesh::flips_after_move(m, a, x, e)
                    }))
                && floor
                    .is_none_or(|(f, locked)| remesh::keeps_cut_edges(&self.mesh, a, x, f, locked))
                && (!self.params.guards
                    || remesh::keeps_off_boundary_nodes(&self.mesh, a, x, node_floor))
            {
                return Some((x, t));
            }
            t *= 0.5;
        }
        None
    }

    /// Our addition (with `relaxation`; off in the paper's method): when the
    /// active node `a` cannot move even a sixty-fourth of the way because a
    /// triangle at it has gone flat (an angle of 150° or more) against nodes
    /// of its link (too far to be removed, and no flip opens the triangle:
    /// the link edge's quad is not convex), those nodes are relaxed as the
    /// nodes behind the scalpel are, kept on the surface before cutting:
    /// each moves where its worst triangle, the flat one, gets better. On
    /// `bell:30` and `bell:40` such a triangle stopped the active node and
    /// the incision was withdrawn 0.9 and 1.6 h̄ from the path.
    fn relax_blockers(&mut self, report: &mut StepReport, a: VertexId) {
        let active = self.active_nodes();
        let flat = 150f64.to_radians();
        let mut blockers: Vec<VertexId> = Vec::new();
        for f in self.mesh.vertex_faces(a) {
            if self.mesh.face_angles(f).iter().all(|&x| x < flat) {
                continue;
            }
            for v in self.mesh.face_vertices(f) {
                // Free as relaxation means it (`relax::is_free`), but next
                // to the active node: that is where it stands in the way.
                if v != a
                    && !blockers.contains(&v)
                    && !active.contains(&v)
                    && crate::cut::relax::is_free(&self.mesh, v, &[])
                {
                    blockers.push(v);
                }
            }
        }
        let surface = self.on_reference();
        let mut moved = 0;
        for v in blockers {
            if crate::cut::relax::relax_node(&mut self.mesh, v, Some(&surface)) {
                moved += 1;
            }
        }
        if moved > 0 {
            report.push(CutEvent::Relaxed(moved));
        }
    }

    /// As in 2D ([`remesh::clear_the_way`]), with flips that keep the shape of
    /// the surface and the restrictions of §5.3.2.
    fn clear_the_way(
        &mut self,
        report: &mut StepReport,
        a: VertexId,
        p: DVec3,
        chart: &TangentChart,
    ) {
        let limit = self.params.flip_deviation * self.scale_at(a);
        let active = self.active_nodes();
        let rule = FlipRule::new(
            &self.scalpels[self.sc].forbidden,
            &self.reference,
            limit,
            &active,
        );
        remesh::clear_the_way(report, &mut self.mesh, a, chart.p2(p), chart, |m, e| {
            rule.allows(m, e)
        });
    }
}
