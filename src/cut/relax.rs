//! Relaxation behind the scalpel: our addition to the paper (issue 11), used
//! by both Delaunay cutters.
//!
//! The paper's remeshing (§5.2.2) only flips edges and removes nodes, so the
//! triangles an incision leaves keep the angles its nodes happened to give
//! them (7.4° after Figure 5.16's stroke). Once the incision split has passed
//! a region (its nodes are no longer next to an active node), the **free
//! nodes** around the incision's new nodes (internal, not on a texture seam,
//! not at a locked edge, not next to an active node) are moved to improve the
//! worst triangle around them: to the optimal-Delaunay position (the
//! area-weighted mean of their triangles' circumcentres; the centroid of
//! their neighbours where no circumcentre can be weighed), else halfway or a
//! quarter of the way to it, else a slide along one of their edges toward
//! it, the first that makes the worst triangle of their star better and
//! inverts none (each is checked against the surface on a curved mesh,
//! which is what relaxation costs). Each move is followed by
//! Delaunay flips (by the cutter, with its own restrictions). On a curved
//! surface the moved node is put back on the surface before cutting, so
//! relaxation does not change the skin's shape; its texture coordinate is
//! interpolated where it lands. No node is added or removed.

use super::report::{CutEvent, StepReport};
use crate::mesh::{SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

/// The mean ratio of triangle `abc`: 4√3·area / (sum of squared edges), 1 for
/// an equilateral triangle, 0 for a flat one. Small when an angle is small or
/// large.
pub(crate) fn mean_ratio(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let s = (b - a).length_squared() + (c - b).length_squared() + (a - c).length_squared();
    if s <= 0.0 {
        return 0.0;
    }
    2.0 * 3f64.sqrt() * (b - a).cross(c - a).length() / s
}

/// The worst mean ratio of the triangles at `v`, with `v` at `p`.
fn star_quality(mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> f64 {
    mesh.vertex_faces(v)
        .map(|f| {
            let [a, b, c] = mesh
                .face_vertices(f)
                .map(|x| if x == v { p } else { mesh.position(x) });
            mean_ratio(a, b, c)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The free nodes at and around `seeds` (their neighbours), each once: nodes
/// relaxation may move.
pub(crate) fn free_nodes_around(
    mesh: &SurfaceMesh,
    seeds: &[VertexId],
    frozen: &[VertexId],
) -> Vec<VertexId> {
    let mut out: Vec<VertexId> = Vec::new();
    for &s in seeds {
        if !mesh.is_vertex_alive(s) {
            continue;
        }
        for n in std::iter::once(s).chain(mesh.neighbours(s)) {
            if !out.contains(&n) && is_free(mesh, n, frozen) {
                out.push(n);
            }
        }
    }
    out
}

/// What waits behind the scalpels for relaxation: the nodes the incisions
/// left, and the two copies of each node the incision split inserted (for
/// [`slide_incision_node`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct Behind {
    nodes: Vec<VertexId>,
    splits: Vec<[VertexId; 2]>,
}

/// What is ready behind the scalpels after a step ([`Behind::take`]).
pub(crate) struct Ready {
    /// The nodes whose free neighbours are to be relaxed.
    pub(crate) seeds: Vec<VertexId>,
    /// The incision splits whose nodes may slide along the incision.
    pub(crate) splits: Vec<[VertexId; 2]>,
}

impl Behind {
    /// Notes what the step left ([`note_behind`]) and takes what is ready:
    /// the nodes no active node is next to any more ([`take_ready`]), and
    /// the splits both of whose copies are.
    pub(crate) fn take(
        &mut self,
        mesh: &SurfaceMesh,
        report: &StepReport,
        before: &[VertexId],
        active: &[VertexId],
    ) -> Ready {
        note_behind(&mut self.nodes, report, before, active);
        for e in &report.events {
            if let CutEvent::IncisionSplit { nodes, .. } = e {
                self.splits.push(*nodes);
            }
        }
        let mut splits = Vec::new();
        self.splits.retain(|copies| {
            if !copies.iter().all(|&v| mesh.is_vertex_alive(v)) {
                return false;
            }
            if copies.iter().any(|&v| near_active(mesh, v, active)) {
                return true;
            }
            splits.push(*copies);
            false
        });
        let seeds = take_ready(&mut self.nodes, mesh, active);
        Ready { seeds, splits }
    }
}

/// Whether `v` is an active node or next to one.
fn near_active(mesh: &SurfaceMesh, v: VertexId, active: &[VertexId]) -> bool {
    active.contains(&v) || mesh.neighbours(v).any(|n| active.contains(&n))
}

/// Adds to `behind` the nodes a step's incisions left: those its report
/// names (entry fix-up, incision split, exit, annihilation and branch nodes)
/// and the active nodes of `before` that are active no more.
pub(crate) fn note_behind(
    behind: &mut Vec<VertexId>,
    report: &StepReport,
    before: &[VertexId],
    active: &[VertexId],
) {
    for e in &report.events {
        match e {
            CutEvent::EntryFixUp { nodes } | CutEvent::IncisionSplit { nodes, .. } => {
                behind.extend_from_slice(nodes)
            }
            CutEvent::ExitPredicted { node, .. }
            | CutEvent::Annihilated { node, .. }
            | CutEvent::Branched { node, .. } => behind.push(*node),
            _ => {}
        }
    }
    behind.extend(before.iter().filter(|v| !active.contains(v)));
    behind.sort_unstable();
    behind.dedup();
}

/// Takes from `behind` the nodes no active node is next to any more (and
/// drops those gone), leaving the others to wait.
pub(crate) fn take_ready(
    behind: &mut Vec<VertexId>,
    mesh: &SurfaceMesh,
    active: &[VertexId],
) -> Vec<VertexId> {
    let mut ready = Vec::new();
    behind.retain(|&v| {
        if !mesh.is_vertex_alive(v) {
            return false;
        }
        if near_active(mesh, v, active) {
            return true;
        }
        ready.push(v);
        false
    });
    ready
}

/// The rounds of relaxation over `nodes`, as the cutters drive them: the
/// first round visits every node, each later one only the nodes next to one
/// that moved in the round before (the others' stars did not change), until
/// a round moves none or `rounds` are done.
pub(crate) struct Rounds {
    nodes: Vec<VertexId>,
    visit: Vec<bool>,
    next_visit: Vec<bool>,
    round: usize,
    rounds: usize,
    at: usize,
    /// Nodes moved so far.
    pub(crate) moved: usize,
}

impl Rounds {
    pub(crate) fn new(nodes: Vec<VertexId>, rounds: usize) -> Self {
        let n = nodes.len();
        Self {
            nodes,
            visit: vec![true; n],
            next_visit: vec![false; n],
            round: 0,
            rounds,
            at: 0,
            moved: 0,
        }
    }

    /// The next node to try, free in `mesh` with the active nodes `active`.
    pub(crate) fn next(&mut self, mesh: &SurfaceMesh, active: &[VertexId]) -> Option<VertexId> {
        while self.round < self.rounds {
            while self.at < self.nodes.len() {
                let k = self.at;
                self.at += 1;
                let v = self.nodes[k];
                if self.visit[k] && mesh.is_vertex_alive(v) && is_free(mesh, v, active) {
                    return Some(v);
                }
            }
            self.round += 1;
            self.at = 0;
            std::mem::swap(&mut self.visit, &mut self.next_visit);
            self.next_visit.iter_mut().for_each(|x| *x = false);
            if !self.visit.iter().any(|&x| x) {
                break;
            }
        }
        None
    }

    /// `v` (the node last given) moved: its neighbours are visited again.
    pub(crate) fn moved(&mut self, mesh: &SurfaceMesh, v: VertexId) {
        self.moved += 1;
        for (k, &n) in self.nodes.iter().enumerate() {
            if n == v || mesh.neighbours(v).any(|x| x == n) {
                self.next_visit[k] = true;
            }
        }
    }
}

/// Whether relaxation may move `v`: internal, not on a texture seam, with no
/// locked edge, not an active node or next to one.
pub(crate) fn is_free(mesh: &SurfaceMesh, v: VertexId, frozen: &[VertexId]) -> bool {
    !mesh.is_boundary_vertex(v)
        && !mesh.is_seam_vertex(v)
        && !frozen.contains(&v)
        && !mesh.neighbours(v).any(|n| frozen.contains(&n))
        && !mesh.outgoing(v).any(|h| mesh.is_locked(h.edge()))
}

/// A 2D frame at a node: its tangent plane (the plane itself in a planar
/// mesh).
#[derive(Clone, Copy)]
struct Frame {
    o: DVec3,
    u: DVec3,
    w: DVec3,
}

impl Frame {
    fn at(mesh: &SurfaceMesh, v: VertexId) -> Self {
        let n = mesh
            .vertex_faces(v)
            .map(|f| mesh.face_normal(f))
            .sum::<DVec3>()
            .normalize_or(DVec3::Z);
        let axis = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let u = n.cross(axis).cross(n).normalize();
        Self {
            o: mesh.position(v),
            u,
            w: n.cross(u),
        }
    }

    fn p2(&self, x: DVec3) -> DVec2 {
        let d = x - self.o;
        DVec2::new(d.dot(self.u), d.dot(self.w))
    }
}

/// The circumcentre of the 2D triangle `(0, p, q)`.
fn circumcentre(p: DVec2, q: DVec2) -> Option<DVec2> {
    let d = 2.0 * p.perp_dot(q);
    if d.abs() <= f64::MIN_POSITIVE {
        return None;
    }
    let (pp, qq) = (p.length_squared(), q.length_squared());
    Some(DVec2::new(q.y * pp - p.y * qq, p.x * qq - q.x * pp) / d)
}

/// The surface before cutting, for relaxation on a curved surface.
pub(crate) trait Surface {
    /// The point of the surface nearest `p`.
    fn onto(&self, p: DVec3) -> DVec3;
    /// How far the triangles at `v` stray from the surface with `v` at `p`.
    fn stray(&self, mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> f64;
    /// Whether they stray no farther than they may (a limit of the
    /// surface's; farther is allowed only when no farther than with `v`
    /// where it is). Usually answered sooner than [`Surface::stray`].
    fn keeps_to(&self, mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> bool;
}

/// What [`relax_behind`] needs of a cutter: the planar and the surface
/// cutter both relax behind their scalpels through it.
pub(crate) trait Relaxing {
    /// The mesh, the incision records and what waits behind the scalpels.
    fn relax_parts(
        &mut self,
    ) -> (
        &mut SurfaceMesh,
        &mut [crate::cut::IncisionRecord],
        &mut Behind,
    );
    /// The active nodes of every scalpel.
    fn relax_active(&self) -> Vec<VertexId>;
    /// The cutter's parameters and its mean edge length h̄.
    fn relax_params(&self) -> (&crate::cut::CutParams, f64);
    /// The cutter's Delaunay flips around `v` after it moved.
    fn relax_legalize(&mut self, report: &mut StepReport, v: VertexId);
}

/// [`Relaxing`] for a cutter with the fields `mesh`, `incisions`, `behind`,
/// `params` and `h_mean` and the methods `active_nodes` and
/// `legalize_around` (the planar and the surface cutter).
macro_rules! impl_relaxing {
    ($cutter:ty) => {
        impl $crate::cut::relax::Relaxing for $cutter {
            fn relax_parts(
                &mut self,
            ) -> (
                &mut $crate::mesh::SurfaceMesh,
                &mut [$crate::cut::IncisionRecord],
                &mut $crate::cut::relax::Behind,
            ) {
                (&mut self.mesh, &mut self.incisions, &mut self.behind)
            }

            fn relax_active(&self) -> Vec<$crate::mesh::VertexId> {
                self.active_nodes()
            }

            fn relax_params(&self) -> (&$crate::cut::CutParams, f64) {
                (&self.params, self.h_mean)
            }

            fn relax_legalize(
                &mut self,
                report: &mut $crate::cut::report::StepReport,
                v: $crate::mesh::VertexId,
            ) {
                self.legalize_around(report, v);
            }
        }
    };
}
pub(crate) use impl_relaxing;

/// Relaxation behind the scalpel (our addition, issue 11), for both cutters:
/// what the step left waits until no active node is next to it
/// ([`Behind::take`]); then each incision split's copies may slide along the
/// incision ([`slide_split`]), and the free nodes around the nodes the
/// incisions left are moved to better their triangles ([`relax_node`]), each
/// move followed by the cutter's flips. `surface` keeps the moves on a curved
/// surface before cutting; `None` in the plane.
pub(crate) fn relax_behind(
    cutter: &mut impl Relaxing,
    report: &mut StepReport,
    before: &[VertexId],
    surface: Option<&dyn Surface>,
) {
    let (params, h_mean) = cutter.relax_params();
    let (params, rounds) = (*params, params.relaxation);
    if rounds == 0 {
        return;
    }
    let gap = params.split_dilation * h_mean * 2.0;
    let active = cutter.relax_active();
    let ready = {
        let (mesh, _, behind) = cutter.relax_parts();
        behind.take(mesh, report, before, &active)
    };
    let mut slid = 0;
    for copies in ready.splits {
        let (mesh, incisions, _) = cutter.relax_parts();
        let scale = crate::cut::remesh::scale_at(mesh, &params, h_mean, copies[0]);
        if slide_split(mesh, incisions, copies, &active, (scale, gap), surface) {
            slid += 1;
            for v in copies {
                cutter.relax_legalize(report, v);
            }
        }
    }
    if slid > 0 {
        report.push(CutEvent::Slid(slid));
    }
    let nodes = free_nodes_around(cutter.relax_parts().0, &ready.seeds, &active);
    let mut queue = Rounds::new(nodes, rounds);
    while let Some(v) = queue.next(cutter.relax_parts().0, &active) {
        if relax_node(cutter.relax_parts().0, v, surface) {
            queue.moved(cutter.relax_parts().0, v);
            cutter.relax_legalize(report, v);
        }
    }
    if queue.moved > 0 {
        report.push(CutEvent::Relaxed(queue.moved));
    }
}

/// A star whose worst triangle has at least this mean ratio is left alone
/// (a right isosceles triangle has 0.87, one of 30°, 60° and 90° 0.75): it
/// is good already, and the work goes to the stars that need it.
const GOOD_ENOUGH: f64 = 0.75;

/// Moves the free node `v` where its worst triangle gets better (see the
/// module's documentation). On a curved surface `surface` puts the node back
/// on the surface before cutting; `None` for a planar mesh (z = 0). Returns
/// whether it moved.
pub(crate) fn relax_node(
    mesh: &mut SurfaceMesh,
    v: VertexId,
    surface: Option<&dyn Surface>,
) -> bool {
    let planar = surface.is_none();
    let here = mesh.position(v);
    let before = star_quality(mesh, v, here);
    if before >= GOOD_ENOUGH {
        return false;
    }
    let frame = Frame::at(mesh, v);
    let star = Star::of(mesh, v, frame, planar);
    if star.faces.len() < 3 {
        return false;
    }
    let p2 = |x: VertexId| star.p2(mesh, x);
    let (mut area, mut odt, mut centroid) = (0.0, DVec2::ZERO, DVec2::ZERO);
    for &(_, [b, c]) in &star.faces {
        let (pb, pc) = (p2(b), p2(c));
        centroid += pb;
        let a = 0.5 * pb.perp_dot(pc);
        if let Some(cc) = circumcentre(pb, pc)
            && a > 0.0
        {
            odt += cc * a;
            area += a;
        }
    }
    centroid /= star.faces.len() as f64;
    let toward = if area > 0.0 { odt / area } else { centroid };
    let candidates = candidates(
        toward,
        (!planar).then(|| star.faces.iter().map(|&(_, [b, _])| p2(b))),
    );
    let mut stray_before: Option<f64> = None;
    for c in candidates {
        // The star triangle the candidate lies in, and where that is in 3D.
        let Some((f, w)) = star.locate(mesh, c) else {
            continue;
        };
        let target = match surface {
            None => (frame.o.truncate() + c).extend(0.0),
            Some(s) => {
                let [_, b, cc] = star_corners(mesh, f, v);
                let lifted = here * w[0] + mesh.position(b) * w[1] + mesh.position(cc) * w[2];
                // The point in the mesh first (no search of the surface): a
                // candidate that does not better the star there is dropped.
                if star_quality(mesh, v, lifted) <= before * (1.0 + 1e-9) {
                    continue;
                }
                s.onto(lifted)
            }
        };
        if !target.is_finite() || !mesh.can_move_vertex(v, target) {
            continue;
        }
        let after = star_quality(mesh, v, target);
        if after <= before * (1.0 + 1e-9) {
            continue;
        }
        if let Some(s) = surface
            && !s.keeps_to(mesh, v, target)
            && s.stray(mesh, v, target)
                > *stray_before.get_or_insert_with(|| s.stray(mesh, v, here))
        {
            continue;
        }
        place(mesh, v, target, f, w);
        return true;
    }
    false
}

/// The triangles at a node `v`, seen in a 2D frame at it.
struct Star {
    frame: Frame,
    planar: bool,
    /// Each face with its two other corners (in order).
    faces: Vec<(crate::mesh::FaceId, [VertexId; 2])>,
}

impl Star {
    fn of(mesh: &SurfaceMesh, v: VertexId, frame: Frame, planar: bool) -> Self {
        let faces = mesh
            .outgoing(v)
            .filter_map(|h| {
                let f = mesh.face(h)?;
                Some((f, [mesh.target(h), mesh.target(mesh.next(h))]))
            })
            .collect();
        Self {
            frame,
            planar,
            faces,
        }
    }

    /// Node `x` in the frame (in the plane, its own coordinates about `v`).
    fn p2(&self, mesh: &SurfaceMesh, x: VertexId) -> DVec2 {
        self.at(mesh.position(x))
    }

    fn at(&self, p: DVec3) -> DVec2 {
        if self.planar {
            (p - self.frame.o).truncate()
        } else {
            self.frame.p2(p)
        }
    }

    /// The triangle that point `c` of the frame lies in, and its barycentric
    /// weights there (`v`'s first).
    fn locate(&self, mesh: &SurfaceMesh, c: DVec2) -> Option<(crate::mesh::FaceId, [f64; 3])> {
        self.faces.iter().find_map(|&(f, [b, cc])| {
            let (pb, pc) = (self.p2(mesh, b), self.p2(mesh, cc));
            let d = pb.perp_dot(pc);
            if d <= 0.0 {
                return None;
            }
            let wb = c.perp_dot(pc) / d;
            let wc = pb.perp_dot(c) / d;
            let wa = 1.0 - wb - wc;
            (wa >= 0.0 && wb >= 0.0 && wc >= 0.0).then_some((f, [wa, wb, wc]))
        })
    }
}

/// Moves `v` to `target`, in its star's triangle `f` at weights `w`: its
/// texture coordinate is interpolated there.
fn place(mesh: &mut SurfaceMesh, v: VertexId, target: DVec3, f: crate::mesh::FaceId, w: [f64; 3]) {
    let uv = mesh.has_uvs().then(|| {
        let [ha, hb, hc] = star_halfedges(mesh, f, v);
        mesh.corner_uv(ha) * w[0] + mesh.corner_uv(hb) * w[1] + mesh.corner_uv(hc) * w[2]
    });
    mesh.set_position(v, target);
    if let Some(uv) = uv {
        mesh.set_vertex_uv(v, uv);
    }
}

/// The smallest angle (degrees) of the triangles at `v`, with `v` at `p`.
pub(crate) fn star_min_angle_deg(mesh: &SurfaceMesh, v: VertexId, p: DVec3) -> f64 {
    mesh.vertex_faces(v)
        .map(|f| {
            let [a, b, c] = mesh
                .face_vertices(f)
                .map(|x| if x == v { p } else { mesh.position(x) });
            crate::geom::triangle_angles(a, b, c)
                .into_iter()
                .fold(f64::INFINITY, f64::min)
                .to_degrees()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Moves the free node `v` toward `want` (our addition, issue 11: where the
/// incisions it joins would meet), as far as it goes of the whole way, three
/// quarters, half or a quarter: within its star, no angle there falling below
/// `least` degrees, and on a curved surface put back on `surface` and its
/// triangles kept to it, as in [`relax_node`]. Returns whether it moved.
pub(crate) fn move_toward(
    mesh: &mut SurfaceMesh,
    v: VertexId,
    want: DVec3,
    least: f64,
    surface: Option<&dyn Surface>,
) -> bool {
    let planar = surface.is_none();
    let here = mesh.position(v);
    let star = Star::of(mesh, v, Frame::at(mesh, v), planar);
    if star.faces.len() < 3 {
        return false;
    }
    let goal = star.at(want);
    for part in [1.0, 0.75, 0.5, 0.25] {
        let Some((f, w)) = star.locate(mesh, goal * part) else {
            continue;
        };
        let [_, b, c] = star_corners(mesh, f, v);
        let lifted = here * w[0] + mesh.position(b) * w[1] + mesh.position(c) * w[2];
        let target = match surface {
            None => lifted.truncate().extend(0.0),
            Some(s) => s.onto(lifted),
        };
        if !target.is_finite()
            || !mesh.can_move_vertex(v, target)
            || star_min_angle_deg(mesh, v, target) < least
            || surface.is_some_and(|s| {
                !s.keeps_to(mesh, v, target) && s.stray(mesh, v, target) > s.stray(mesh, v, here)
            })
        {
            continue;
        }
        place(mesh, v, target, f, w);
        return true;
    }
    false
}

/// How far the incision may move where an incision node slides
/// ([`slide_incision_node`]): the old node's distance from the new
/// incision, as a fraction of the length scale.
pub(crate) const SLIDE_CORNER: f64 = 0.05;

/// The two boundary neighbours of `v` (the nodes before and after it along
/// the cut), if it has exactly two.
fn boundary_ends(mesh: &SurfaceMesh, v: VertexId) -> Option<[VertexId; 2]> {
    let mut ends = mesh
        .outgoing(v)
        .filter(|&h| mesh.face(h).is_none() || mesh.face(h.twin()).is_none())
        .map(|h| mesh.target(h));
    match [ends.next(), ends.next(), ends.next()] {
        [Some(a), Some(b), None] if a != b => Some([a, b]),
        _ => None,
    }
}

/// The texture coordinate at `along` of the way from `v` to its neighbour
/// `e`, in a triangle on the edge between them.
fn uv_along(mesh: &SurfaceMesh, v: VertexId, e: VertexId, along: f64) -> Option<DVec2> {
    let h = mesh.find_halfedge(v, e)?;
    let (at_v, at_e) = if mesh.face(h).is_some() {
        (mesh.corner_uv(h), mesh.corner_uv(mesh.next(h)))
    } else {
        let t = h.twin();
        mesh.face(t)?;
        (mesh.corner_uv(mesh.next(t)), mesh.corner_uv(t))
    };
    Some(at_v.lerp(at_e, along))
}

/// An incision node slides along the incision (our addition, issue 11):
/// `copies` are the two nodes an incision split inserted, one on each side
/// of the cut (Figure 5.5: c1′ and c2′). Once the scalpel has passed, both
/// move the same fraction of the way (a tenth, a fifth or three tenths)
/// along their cut edges toward the node before them or the one after, to
/// where the worse of their two stars is best, if that betters it. An
/// incision node the surface's curvature or the path put close to the one
/// before leaves a short cut edge, and the triangles on it have a small
/// angle opposite it that relaxation of the free nodes cannot open; a slide
/// lengthens the edge. The incision keeps to its path: the slide is refused
/// where the old node would lie farther than `corner` from the new
/// incision. On a curved surface each copy is put back on the surface before
/// cutting and its triangles kept to it, as in [`relax_node`]. Returns the
/// midpoint of the copies before and after.
pub(crate) fn slide_incision_node(
    mesh: &mut SurfaceMesh,
    copies: [VertexId; 2],
    frozen: &[VertexId],
    corner: f64,
    surface: Option<&dyn Surface>,
) -> Option<(DVec3, DVec3)> {
    let [u, w] = copies;
    // (Copies joined by an edge would share a triangle that the two stars,
    // measured one at a time, do not see move whole.)
    if u == w
        || mesh.neighbours(u).any(|n| n == w)
        || copies.iter().any(|&v| {
            !mesh.is_vertex_alive(v)
                || !mesh.is_boundary_vertex(v)
                || mesh.is_seam_vertex(v)
                || near_active(mesh, v, frozen)
                || mesh.outgoing(v).any(|h| mesh.is_locked(h.edge()))
        })
    {
        return None;
    }
    let (pu, pw) = (mesh.position(u), mesh.position(w));
    let eu = boundary_ends(mesh, u)?;
    let ew = boundary_ends(mesh, w)?;
    // Each end of u with the end of w beside it.
    let d = |a: VertexId, b: VertexId| (mesh.position(a) - mesh.position(b)).length();
    let ew = if d(eu[0], ew[0]) + d(eu[1], ew[1]) <= d(eu[0], ew[1]) + d(eu[1], ew[0]) {
        ew
    } else {
        [ew[1], ew[0]]
    };
    for k in 0..2 {
        if d(eu[k], ew[k]) > 0.1 * d(u, eu[k]).min(d(w, ew[k])) {
            return None;
        }
    }
    let before = star_quality(mesh, u, pu).min(star_quality(mesh, w, pw));
    if before >= GOOD_ENOUGH {
        return None;
    }
    let mid = 0.5 * (pu + pw);
    let ends = [0, 1].map(|k| 0.5 * (mesh.position(eu[k]) + mesh.position(ew[k])));
    let at = |k: usize, along: f64| {
        [
            pu.lerp(mesh.position(eu[k]), along),
            pw.lerp(mesh.position(ew[k]), along),
        ]
    };
    let mut best: Option<(f64, usize, f64)> = None;
    for k in 0..2 {
        for along in [0.1, 0.2, 0.3] {
            let x = mid.lerp(ends[k], along);
            if crate::geom::point_segment_distance(mid, ends[1 - k], x).0 > corner {
                break;
            }
            let [xu, xw] = at(k, along);
            let q = star_quality(mesh, u, xu).min(star_quality(mesh, w, xw));
            if q > before * (1.0 + 1e-9) && best.is_none_or(|(b, _, _)| q > b) {
                best = Some((q, k, along));
            }
        }
    }
    let (_, k, along) = best?;
    let [mut xu, mut xw] = at(k, along);
    if let Some(s) = surface {
        (xu, xw) = (s.onto(xu), s.onto(xw));
    }
    for (v, x) in [(u, xu), (w, xw)] {
        if !x.is_finite() || !mesh.can_move_vertex(v, x) {
            return None;
        }
    }
    if star_quality(mesh, u, xu).min(star_quality(mesh, w, xw)) <= before * (1.0 + 1e-9) {
        return None;
    }
    if let Some(s) = surface {
        for (v, here, x) in [(u, pu, xu), (w, pw, xw)] {
            if !s.keeps_to(mesh, v, x) && s.stray(mesh, v, x) > s.stray(mesh, v, here) {
                return None;
            }
        }
    }
    let uvs = mesh.has_uvs().then(|| {
        [
            uv_along(mesh, u, eu[k], along),
            uv_along(mesh, w, ew[k], along),
        ]
    });
    mesh.set_position(u, xu);
    mesh.set_position(w, xw);
    if let Some([uv_u, uv_w]) = uvs {
        if let Some(uv) = uv_u {
            mesh.set_vertex_uv(u, uv);
        }
        if let Some(uv) = uv_w {
            mesh.set_vertex_uv(w, uv);
        }
    }
    Some((mid, 0.5 * (xu + xw)))
}

/// [`slide_incision_node`] for the copies of one incision split, the corner
/// check at [`SLIDE_CORNER`] of the local length `scale`; the incision's
/// realized point follows the copies ([`node_moved`], within the split's
/// gap `gap` of their midpoint). Returns whether they slid. The planar and
/// the surface cutter both slide this way.
///
/// [`node_moved`]: crate::cut::incision::node_moved
pub(crate) fn slide_split(
    mesh: &mut SurfaceMesh,
    incisions: &mut [crate::cut::IncisionRecord],
    copies: [VertexId; 2],
    active: &[VertexId],
    (scale, gap): (f64, f64),
    surface: Option<&dyn Surface>,
) -> bool {
    let corner = SLIDE_CORNER * scale;
    let Some((from, to)) = slide_incision_node(mesh, copies, active, corner, surface) else {
        return false;
    };
    crate::cut::incision::node_moved(incisions, from, to, gap + 1e-12 * scale);
    true
}

/// The farthest a node slides along one of its edges, as a fraction of the
/// edge.
const SLIDE_LIMIT: f64 = 0.3;

/// Where relaxation tries to put a node, in order, given `toward` (the
/// optimal-Delaunay position, or the centroid of its neighbours) and the
/// directions to its neighbours (all in the node's frame, the node at the
/// origin): `toward`, then halfway and a quarter of the way to it; then, for
/// each neighbour `toward` leans to, a slide along the edge to that
/// neighbour as far as `toward` reaches along it (at most
/// [`SLIDE_LIMIT`] of the edge), then half as far. A slide keeps the node on
/// the line of one of its edges: on a curved surface, where the straight
/// moves take the node's triangles too far from the surface (a node on the
/// crest of a bell), a slide often does not. The slides are tried only when
/// the straight moves fail. In the plane (`curved` is `None`) only `toward`
/// and halfway: nothing but the star stops a straight move there, and the
/// others changed one figure of `paper_figures` in the plane, by half a
/// degree (Figure 5.8's largest angle).
fn candidates(toward: DVec2, curved: Option<impl Iterator<Item = DVec2>>) -> Vec<DVec2> {
    let Some(neighbours) = curved else {
        return vec![toward, toward * 0.5];
    };
    let mut out = vec![toward, toward * 0.5, toward * 0.25];
    for d in neighbours {
        let along = toward.dot(d) / d.length_squared();
        if along > 0.0 && along.is_finite() {
            out.push(d * along.min(SLIDE_LIMIT));
            out.push(d * (0.5 * along).min(SLIDE_LIMIT));
        }
    }
    out
}

/// The corners of `f` starting at `v`.
fn star_corners(mesh: &SurfaceMesh, f: crate::mesh::FaceId, v: VertexId) -> [VertexId; 3] {
    star_halfedges(mesh, f, v).map(|h| mesh.origin(h))
}

/// The half-edges of `f` starting at the one leaving `v`.
fn star_halfedges(
    mesh: &SurfaceMesh,
    f: crate::mesh::FaceId,
    v: VertexId,
) -> [crate::mesh::HalfEdgeId; 3] {
    let hs = mesh.face_halfedges(f);
    let k = hs.iter().position(|&h| mesh.origin(h) == v).unwrap_or(0);
    [hs[k], hs[(k + 1) % 3], hs[(k + 2) % 3]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::grid;

    /// grid:4x4 with its middle node pulled to `to`.
    fn grid_with_middle_at(to: DVec3) -> (SurfaceMesh, VertexId) {
        let mut m = grid(4, 4);
        let v = m
            .vertices()
            .find(|&v| m.position(v) == DVec3::new(2.0, 2.0, 0.0))
            .unwrap();
        m.set_position(v, to);
        (m, v)
    }

    #[test]
    fn a_node_pulled_aside_is_moved_back_to_improve_its_star() {
        let (mut m, v) = grid_with_middle_at(DVec3::new(2.7, 2.1, 0.0));
        let before = star_quality(&m, v, m.position(v));
        assert!(relax_node(&mut m, v, None));
        let after = star_quality(&m, v, m.position(v));
        assert!(after > before, "{before} -> {after}");
        m.validate().unwrap();
        // The node lands nearer its lattice place, and has no reason to move
        // on from a star that is already at its best.
        assert!((m.position(v) - DVec3::new(2.0, 2.0, 0.0)).length() < 0.7);
        let mut moves = 0;
        while moves < 50 && relax_node(&mut m, v, None) {
            moves += 1;
        }
        assert!(moves < 50, "relaxation does not settle");
    }

    /// A surface on which a node may only move along the lines of its edges
    /// (as on a bell's crest, where straight moves leave the surface).
    struct AlongEdgesOnly {
        from: DVec3,
        to: Vec<DVec3>,
    }

    impl AlongEdgesOnly {
        fn on_an_edge_line(&self, p: DVec3) -> bool {
            self.to.iter().any(|&b| {
                let d = (b - self.from).normalize();
                let off = p - self.from;
                (off - d * off.dot(d)).length() < 1e-9
            })
        }
    }

    impl Surface for AlongEdgesOnly {
        fn onto(&self, p: DVec3) -> DVec3 {
            p
        }
        fn stray(&self, _: &SurfaceMesh, _: VertexId, p: DVec3) -> f64 {
            if self.on_an_edge_line(p) { 0.0 } else { 1.0 }
        }
        fn keeps_to(&self, _: &SurfaceMesh, _: VertexId, p: DVec3) -> bool {
            self.on_an_edge_line(p)
        }
    }

    #[test]
    fn a_node_the_straight_moves_may_not_take_slides_along_an_edge() {
        let (mut m, v) = grid_with_middle_at(DVec3::new(2.45, 2.2, 0.0));
        let here = m.position(v);
        let surface = AlongEdgesOnly {
            from: here,
            to: m.neighbours(v).map(|n| m.position(n)).collect(),
        };
        // The move toward the optimal-Delaunay position is not along an edge.
        let straight = {
            let mut probe = m.clone();
            assert!(relax_node(&mut probe, v, None));
            probe.position(v)
        };
        assert!(!surface.on_an_edge_line(straight), "{straight}");
        let before = star_quality(&m, v, here);
        assert!(relax_node(&mut m, v, Some(&surface)));
        let p = m.position(v);
        assert!(surface.on_an_edge_line(p) && p != here, "{here} -> {p}");
        let longest = surface
            .to
            .iter()
            .map(|&b| (b - here).length())
            .fold(0.0, f64::max);
        assert!((p - here).length() <= SLIDE_LIMIT * longest + 1e-12);
        assert!(star_quality(&m, v, p) > before);
        m.validate().unwrap();
    }

    #[test]
    fn an_incision_node_pushed_close_to_the_next_slides_back_along_the_cut() {
        use crate::cut::{CutEvent, Cutter, DelaunayCutter};
        // A straight cut across grid:6x6 between two rows of nodes.
        let mut c = DelaunayCutter::new(grid(6, 6), crate::cut::CutParams::default());
        let mut splits = Vec::new();
        for k in 0..=70 {
            let r = c.move_scalpel(glam::DVec2::new(-0.5 + 0.1 * k as f64, 2.5));
            for e in r.events {
                if let CutEvent::IncisionSplit { nodes, .. } = e {
                    splits.push(nodes);
                }
            }
        }
        c.lift();
        let mut m = c.mesh().clone();
        m.validate().unwrap();
        // A split whose copies each still have two boundary neighbours, both
        // copies pushed 60% of the way to the next node along their side.
        let (copies, ends) = splits
            .iter()
            .find_map(|&[u, w]| {
                let (eu, ew) = (boundary_ends(&m, u)?, boundary_ends(&m, w)?);
                let near = |a: VertexId, b: VertexId| (m.position(a) - m.position(b)).length();
                let ew = if near(eu[0], ew[0]) < near(eu[0], ew[1]) {
                    ew
                } else {
                    [ew[1], ew[0]]
                };
                Some(([u, w], [eu, ew]))
            })
            .expect("an incision node between two others");
        let pushed = [0, 1].map(|i| {
            let (v, e) = (copies[i], ends[i][1]);
            m.position(v).lerp(m.position(e), 0.6)
        });
        for i in 0..2 {
            assert!(m.can_move_vertex(copies[i], pushed[i]));
            m.set_position(copies[i], pushed[i]);
        }
        m.validate().unwrap();
        let worst = |m: &SurfaceMesh| {
            copies
                .iter()
                .map(|&v| star_quality(m, v, m.position(v)))
                .fold(f64::INFINITY, f64::min)
        };
        let before = worst(&m);
        let (from, to) = slide_incision_node(&mut m, copies, &[], 0.05, None).expect("a slide");
        m.validate().unwrap();
        assert!(worst(&m) > before, "{before} -> {}", worst(&m));
        assert!((from - 0.5 * (pushed[0] + pushed[1])).length() < 1e-12);
        assert!((to - 0.5 * (m.position(copies[0]) + m.position(copies[1]))).length() < 1e-12);
        for i in 0..2 {
            // Back toward the node before, along the cut (y stays 2.5 within
            // the split's dilation), by the same fraction on both sides.
            let (p, back) = (m.position(copies[i]), m.position(ends[i][0]));
            let along = (pushed[i] - p).length() / (pushed[i] - back).length();
            assert!((0.05..=0.31).contains(&along), "{along}");
            assert!((p.y - 2.5).abs() < 1e-2 && p.z == 0.0, "{p}");
            assert!(
                (p - pushed[i])
                    .normalize()
                    .dot((back - pushed[i]).normalize())
                    > 1.0 - 1e-9
            );
        }
        // Where the old node would lie farther than the corner allows from
        // the new incision, nothing moves: the cut bent at the node (both
        // copies lifted off the line), the same slide allowed with a loose
        // corner is refused with a tight one.
        let mut bent = m.clone();
        for v in copies {
            let p = bent.position(v) + glam::DVec3::new(0.0, 0.2, 0.0);
            assert!(bent.can_move_vertex(v, p));
            bent.set_position(v, p);
        }
        assert!(slide_incision_node(&mut bent.clone(), copies, &[], 1.0, None).is_some());
        let at = copies.map(|v| bent.position(v));
        assert!(slide_incision_node(&mut bent, copies, &[], 1e-3, None).is_none());
        assert_eq!(copies.map(|v| bent.position(v)), at);
        // Nor next to an active node.
        let frozen = [ends[0][0]];
        let mut near = m.clone();
        assert!(slide_incision_node(&mut near, copies, &frozen, 0.05, None).is_none());
    }

    #[test]
    fn boundary_seam_and_frozen_nodes_are_not_free() {
        let m = grid(3, 3);
        let centre = m
            .vertices()
            .find(|&v| m.position(v) == DVec3::new(1.0, 1.0, 0.0))
            .unwrap();
        let corner = m
            .vertices()
            .find(|&v| m.position(v) == DVec3::ZERO)
            .unwrap();
        let free = free_nodes_around(&m, &[corner], &[]);
        assert!(
            free.contains(&centre) && !free.contains(&corner),
            "{free:?}"
        );
        assert!(free_nodes_around(&m, &[corner], &[centre]).is_empty());
    }
}
