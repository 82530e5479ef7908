//! Remeshing around an active node (§5.2.2, §5.3.1): one implementation of
//! each mechanism, used by the planar cutter ([`super::DelaunayCutter`]) and
//! the surface cutter ([`super::SurfaceCutter`]) alike.
//!
//! Every 2D decision is taken in a [`Chart`]: the plane itself for the planar
//! cutter ([`Plane`]), the tangent plane of the active node on a surface. In
//! the plane the chart is the identity, so the exact predicates see the
//! mesh's own coordinates.

use super::report::{CutEvent, Refusal, StepReport};
use super::restrictions;
use super::{CutParams, ThresholdScale, segment_crossing};
use crate::geom::{self, orient2d};
use crate::mesh::reference::ReferenceSurface;
use crate::mesh::{EdgeId, FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

/// A 2D frame in which the planar rules are applied.
pub(crate) trait Chart {
    /// The chart coordinates of `x`.
    fn p2(&self, x: DVec3) -> DVec2;
    /// The point of the edge `u3 w3` (seen in the chart as `u w`) whose chart
    /// coordinates are `y`.
    fn on_edge(&self, y: DVec2, u: DVec2, w: DVec2, u3: DVec3, w3: DVec3) -> DVec3;
}

/// The chart of a planar mesh (all z = 0): its own x and y.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane;

impl Chart for Plane {
    fn p2(&self, x: DVec3) -> DVec2 {
        x.truncate()
    }

    fn on_edge(&self, y: DVec2, _: DVec2, _: DVec2, _: DVec3, _: DVec3) -> DVec3 {
        y.extend(0.0)
    }
}

// ----- thresholds (§5.4) ------------------------------------------------------

/// The length the thresholds are fractions of (§5.4): the starting mesh's
/// mean edge length h̄, or with [`ThresholdScale::Local`] (the paper's
/// §5.5: "only usable for meshes with a uniform resolution") the local h,
/// the mean edge of the starting mesh's triangle nearest the point asked
/// about (as [`crate::mesh::metrics::LocalScale`] measures it). Taken from
/// the mesh before cutting, so that the cut's own short edges near the
/// active node do not shrink the thresholds.
#[derive(Clone, Debug)]
pub(crate) struct Scale {
    /// h̄ of the starting mesh.
    pub(crate) h_mean: f64,
    /// The starting mesh, with [`ThresholdScale::Local`].
    local: Option<std::sync::Arc<ReferenceSurface>>,
}

impl Scale {
    /// The scale `params` asks for, of a cutter whose starting mesh has mean
    /// edge length `h_mean` and is `reference`.
    pub(crate) fn new(
        params: &CutParams,
        h_mean: f64,
        reference: &std::sync::Arc<ReferenceSurface>,
    ) -> Self {
        Self {
            h_mean,
            local: (params.scale == ThresholdScale::Local).then(|| reference.clone()),
        }
    }

    /// The length at point `p`.
    pub(crate) fn at_point(&self, p: DVec3) -> f64 {
        match &self.local {
            None => self.h_mean,
            Some(r) => r.local_h(p).unwrap_or(self.h_mean),
        }
    }

    /// The length at node `v`.
    pub(crate) fn at(&self, mesh: &SurfaceMesh, v: VertexId) -> f64 {
        self.at_point(mesh.position(v))
    }
}

/// Whether node `n`, a neighbour of the active node `a`, is too close: nearer
/// than `eps_edge`, or (scale-independent, §5.5) with both angles opposite
/// the edge `an` below `edge_angle_deg`.
pub(crate) fn too_close(
    mesh: &SurfaceMesh,
    params: &CutParams,
    scale: &Scale,
    a: VertexId,
    n: VertexId,
) -> bool {
    let d = (mesh.position(a) - mesh.position(n)).length();
    match params.scale {
        ThresholdScale::MeanEdgeLength => d < params.eps_edge * scale.h_mean,
        ThresholdScale::Local => {
            let Some(h) = mesh.find_halfedge(a, n) else {
                return false;
            };
            let limit = params.edge_angle_deg.to_radians();
            let mut widest: f64 = 0.0;
            for x in [h, h.twin()] {
                if mesh.face(x).is_some() {
                    let o = mesh.position(mesh.origin(mesh.prev(x)));
                    let (p, q) = (mesh.position(a), mesh.position(n));
                    widest = widest.max(geom::angle_at(o, p, q));
                }
            }
            widest < limit
        }
    }
}

// ----- flips ----------------------------------------------------------------

/// The spokes of node `a` and the edges opposite it in its triangles: where
/// the Delaunay flips around an active node start.
pub(crate) fn star_edges(mesh: &SurfaceMesh, a: VertexId) -> Vec<EdgeId> {
    let mut edges: Vec<EdgeId> = Vec::with_capacity(16);
    for h in mesh.outgoing(a) {
        edges.push(h.edge());
        if mesh.face(h).is_some() {
            edges.push(mesh.next(h).edge());
        }
    }
    edges
}

/// Step-size control's helper: when the move of the active node `a` toward
/// `p` (chart coordinates) is blocked, flips the link edge of the triangle
/// that would invert first (the one whose opposite edge's line the node would
/// cross first), so that `a` connects to the node beyond it; when an end of
/// that edge is a reflex corner of the quadrilateral, one of the two spokes
/// to its ends instead. Only edges `may_flip` allows are flipped. Returns
/// whether it flipped one: the flip may only turn `a` toward the next link
/// edge in front, a cap at `a` (0.002°/179.99° on `grid:19x19`) until that
/// one is flipped too, so the planar cutter, when the move is still refused,
/// calls it again in the same step and, if that does not clear the way
/// either, legalizes around `a`.
pub(crate) fn clear_the_way(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    a: VertexId,
    p: DVec2,
    chart: &impl Chart,
    may_flip: impl Fn(&SurfaceMesh, EdgeId) -> bool,
) -> bool {
    let pa = chart.p2(mesh.position(a));
    let mut first: Option<(f64, EdgeId)> = None;
    for h in mesh.outgoing(a) {
        if mesh.face(h).is_none() {
            continue;
        }
        let l = mesh.next(h);
        let x = chart.p2(mesh.position(mesh.origin(l)));
        let y = chart.p2(mesh.position(mesh.target(l)));
        let (o0, o1) = (orient2d(x, y, pa), orient2d(x, y, p));
        if o1 > 0.0 || o0 <= 0.0 {
            continue;
        }
        let t = o0 / (o0 - o1);
        if first.is_none_or(|(ft, _)| t < ft) {
            first = Some((t, l.edge()));
        }
    }
    let Some((_, e)) = first else { return false };
    let h = e.halfedge();
    let spokes =
        [mesh.origin(h), mesh.target(h)].map(|x| mesh.find_halfedge(a, x).map(|s| s.edge()));
    for cand in std::iter::once(Some(e)).chain(spokes).flatten() {
        if mesh.can_flip(cand).is_ok() && may_flip(mesh, cand) {
            mesh.flip(cand);
            report.push(CutEvent::Flips(1));
            return true;
        }
    }
    false
}

// ----- entry (Figure 5.6) ---------------------------------------------------------

/// The first case of Figure 5.12, as in 2D: the scalpel crosses boundary
/// half-edge `h` at `x`. An end of the edge within `eps_entry` becomes the
/// active node, or a node is inserted at `x`. Reports `Entered` (or
/// `EntryRejected`) and returns the active node.
pub(crate) fn enter_boundary(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    params: &CutParams,
    scale: &Scale,
    h: HalfEdgeId,
    x: DVec3,
) -> Option<VertexId> {
    let (u, w) = (mesh.origin(h), mesh.target(h));
    let scale = scale.at_point(x);
    let eps = params.eps_entry * scale;
    let (du, dw) = (
        (mesh.position(u) - x).length(),
        (mesh.position(w) - x).length(),
    );
    let slide = params.boundary_slide.map(|f| f * scale);
    let (node, snapped) = if du.min(dw) < eps {
        (if du <= dw { u } else { w }, true)
    } else if let Some(n) = slide.and_then(|limit| slide_boundary_node(mesh, h, x, limit)) {
        (n, true)
    } else if mesh.can_split_edge(h.edge(), x).is_ok() {
        (mesh.split_edge(h.edge(), x), false)
    } else {
        report.push(CutEvent::Refused(Refusal::EntryRejected));
        return None;
    };
    report.push(CutEvent::Entered {
        node,
        at: x,
        snapped,
    });
    Some(node)
}

/// How straight a surface's boundary must be at a node for it to slide
/// there ([`slide_boundary_node`]): the sine of the angle it turns by.
const STRAIGHT_BOUNDARY_SIN: f64 = 0.02;

/// How straight a planar boundary must be at a node for it to slide there:
/// in line but for rounding. An entry point is where the scalpel's path
/// crosses a boundary edge, computed in floating point: on the straight
/// side `x = 0` of a `random:400` mesh one was at `x = -1.7e-18`, an exact
/// test found the boundary bent there, and a dent that needed the slide
/// to be fixed up stayed at the boundary for the rest of its stroke.
const STRAIGHT_PLANAR_SIN: f64 = 1e-9;

/// Whether the boundary from `a` through `b` to `c` goes straight on at `b`:
/// in the plane (`planar`), in line but for rounding
/// ([`STRAIGHT_PLANAR_SIN`]); on a surface, turning by less than
/// [`STRAIGHT_BOUNDARY_SIN`] (about a degree), so that a node slid along it
/// barely moves the boundary.
fn goes_straight(planar: bool, a: DVec3, b: DVec3, c: DVec3) -> bool {
    let (u, w) = (b - a, c - b);
    let sin = if planar {
        STRAIGHT_PLANAR_SIN
    } else {
        STRAIGHT_BOUNDARY_SIN
    };
    u.dot(w) > 0.0 && u.cross(w).length() <= sin * u.length() * w.length()
}

/// Sliding a boundary node ([`CutParams::boundary_slide`], our addition):
/// the end of boundary half-edge `h` nearest `x` (a point on it), when it is
/// within `limit` of `x`, lies on a straight stretch of the boundary (in the
/// plane in line with its two boundary neighbours but for rounding; on a surface
/// within about a degree of it), is not on a texture
/// seam and has no locked edge, is moved along the boundary to `x` if no
/// triangle inverts or becomes degenerate. Its texture coordinate follows
/// along the edge. Returns the node.
pub(crate) fn slide_boundary_node(
    mesh: &mut SurfaceMesh,
    h: HalfEdgeId,
    x: DVec3,
    limit: f64,
) -> Option<VertexId> {
    let (u, w) = (mesh.origin(h), mesh.target(h));
    let (pu, pw) = (mesh.position(u), mesh.position(w));
    let (n, other, pn, po) = if (pu - x).length() <= (pw - x).length() {
        (u, w, pu, pw)
    } else {
        (w, u, pw, pu)
    };
    if (pn - x).length() > limit || !mesh.is_boundary_vertex(n) || mesh.is_seam_vertex(n) {
        return None;
    }
    // Its two boundary neighbours: along its outgoing boundary half-edge and
    // the one coming in.
    let out = mesh.vertex_halfedge(n);
    if mesh.face(out).is_some() {
        return None;
    }
    let (next, prev) = (mesh.target(out), mesh.origin(mesh.prev(out)));
    let (a, b) = (mesh.position(prev), mesh.position(next));
    let planar = [a, b, pn, x].iter().all(|p| p.z == 0.0);
    if !goes_straight(planar, a, pn, b)
        || mesh.outgoing(n).any(|s| mesh.is_locked(s.edge()))
        || !mesh.can_move_vertex(n, x)
    {
        return None;
    }
    let t = ((x - pn).length() / (po - pn).length().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    let uv = mesh.vertex_uv(n).lerp(mesh.vertex_uv(other), t);
    mesh.set_position(n, x);
    mesh.set_vertex_uv(n, uv);
    Some(n)
}

/// Figure 5.6, the entry fix-up: nodes are added at the entry point `x` in
/// both boundary edges of the active node `a`, and the dent becomes an
/// incision. Returns the two nodes, or reports `FixUpDeferred` (the mesh as
/// it was) when a split would invert a triangle.
///
/// Our addition: a boundary edge of the dent whose far end `c` has the entry
/// point on the straight boundary beyond it cannot be split at `x` once the
/// triangle on it has its third corner on that boundary too (the triangle
/// `x c d` would be flat: a dent dragged along the boundary). There `c`
/// itself slides along the boundary to `x` and is that edge's node
/// ([`slide_dent_end`]); the boundary keeps its shape. Without it, a stroke
/// entering the side of `grid:19x19` and turning along it deferred the
/// fix-up at every step, and its dent dragged a 0.001° triangle until the
/// node could move no more. It slides with `slide` (when
/// [`CutParams::boundary_slide`] is on, not in the paper's method).
pub(crate) fn fix_up_dent(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    a: VertexId,
    x: DVec3,
    slide: bool,
) -> Option<[VertexId; 2]> {
    let bo = mesh.vertex_halfedge(a);
    let bi = mesh.prev(bo);
    let (split_in, split_out) = (
        mesh.can_split_edge(bi.edge(), x).is_ok(),
        mesh.can_split_edge(bo.edge(), x).is_ok(),
    );
    let nodes = match (split_in, split_out) {
        (true, true) => split_both(mesh, a, x),
        // The far end of a→c2 is c2, beyond it along the boundary c2→d.
        (true, false) if slide => {
            let c2 = mesh.target(bo);
            let d = mesh.target(mesh.vertex_halfedge(c2));
            slide_and_split(mesh, a, x, [c2, d], |m| m.prev(m.vertex_halfedge(a)))
                .map(|x1| [x1, c2])
        }
        // The far end of c1→a is c1, beyond it along the boundary d→c1.
        (false, true) if slide => {
            let c1 = mesh.origin(bi);
            let d = mesh.origin(mesh.prev(bi));
            slide_and_split(mesh, a, x, [c1, d], |m| m.vertex_halfedge(a)).map(|x2| [c1, x2])
        }
        _ => None,
    };
    match nodes {
        Some(nodes) => {
            // The dent's two boundary edges, from the new nodes to the
            // active node, are the incision's first sides.
            let bo = mesh.vertex_halfedge(a);
            let bi = mesh.prev(bo);
            mesh.set_cut(bi.edge(), true);
            mesh.set_cut(bo.edge(), true);
            report.push(CutEvent::EntryFixUp { nodes });
            Some(nodes)
        }
        None => {
            report.push(CutEvent::Refused(Refusal::FixUpDeferred));
            None
        }
    }
}

/// Figure 5.6 as the paper draws it: both boundary edges of `a` split at `x`
/// (the caller checked that each split alone keeps the triangles valid).
fn split_both(mesh: &mut SurfaceMesh, a: VertexId, x: DVec3) -> Option<[VertexId; 2]> {
    let bi = mesh.prev(mesh.vertex_halfedge(a));
    let c1 = mesh.origin(bi);
    let x1 = mesh.split_edge(bi.edge(), x);
    // When both boundary edges belong to one triangle, the first split
    // changed the triangle the second was checked against: check again, and
    // take the first back if the second would now invert a triangle.
    let bo = mesh.vertex_halfedge(a);
    if mesh.can_split_edge(bo.edge(), x).is_err() {
        if let Some(h) = mesh.find_halfedge(x1, c1)
            && mesh.can_collapse(h).is_ok()
        {
            mesh.collapse(h);
        }
        return None;
    }
    Some([x1, mesh.split_edge(bo.edge(), x)])
}

/// For [`fix_up_dent`]: `end`, the far end of the dent's edge that cannot
/// take a node at `x`, slides to `x` along the boundary from `beyond`
/// ([`slide_dent_end`]), and the dent's other edge (`other` of the mesh
/// after the slide) is split at `x`. Returns that split's node, or `None`
/// with the mesh as it was.
fn slide_and_split(
    mesh: &mut SurfaceMesh,
    a: VertexId,
    x: DVec3,
    [end, beyond]: [VertexId; 2],
    other: impl Fn(&SurfaceMesh) -> HalfEdgeId,
) -> Option<VertexId> {
    if beyond == a {
        return None;
    }
    let undo = slide_dent_end(mesh, end, beyond, x)?;
    let h = other(mesh);
    if mesh.can_split_edge(h.edge(), x).is_err() {
        undo.apply(mesh);
        return None;
    }
    Some(mesh.split_edge(h.edge(), x))
}

/// How to put a node back where it was.
struct Undo {
    node: VertexId,
    at: DVec3,
    uv: Option<DVec2>,
}

impl Undo {
    fn apply(self, mesh: &mut SurfaceMesh) {
        mesh.set_position(self.node, self.at);
        if let Some(uv) = self.uv {
            mesh.set_vertex_uv(self.node, uv);
        }
    }
}

/// For [`fix_up_dent`]: boundary node `c`, an end of one of the dent's
/// boundary edges, slides to the entry point `x` when `x` lies on the
/// straight line from its other boundary neighbour `d` through `c`, beyond
/// `c` (in the plane exactly; on a surface within about a degree), `c` is
/// off any seam, has no locked edge, and no triangle of `c` inverts or
/// becomes degenerate. Its texture coordinate goes on along `d c`.
fn slide_dent_end(mesh: &mut SurfaceMesh, c: VertexId, d: VertexId, x: DVec3) -> Option<Undo> {
    let (pc, pd) = (mesh.position(c), mesh.position(d));
    let (u, w) = (pc - pd, x - pc);
    let planar = [pc, pd, x].iter().all(|p| p.z == 0.0);
    if c == d
        || !goes_straight(planar, pd, pc, x)
        || u.dot(w) <= 0.0
        || !mesh.is_boundary_vertex(c)
        || mesh.is_seam_vertex(c)
        || mesh.outgoing(c).any(|h| mesh.is_locked(h.edge()))
        || !mesh.can_move_vertex(c, x)
    {
        return None;
    }
    let uv = mesh.has_uvs().then(|| mesh.vertex_uv(c));
    let undo = Undo {
        node: c,
        at: pc,
        uv,
    };
    if let Some(uc) = uv {
        let t = w.length() / u.length().max(f64::MIN_POSITIVE);
        mesh.set_vertex_uv(c, uc + (uc - mesh.vertex_uv(d)) * t);
    }
    mesh.set_position(c, x);
    Some(undo)
}

// ----- the incision split (Figure 5.5) ----------------------------------------------

/// The quadrilateral `a o1 c o2` of the incision split at active node `a`:
/// the cut edges `c1→a` (`bi`) and `a→c2` (`bo`), and the nodes `o1`, `o2`
/// opposite them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CutQuad {
    pub bi: HalfEdgeId,
    pub bo: HalfEdgeId,
    pub c1: VertexId,
    pub c2: VertexId,
    pub o1: VertexId,
    pub o2: VertexId,
}

/// The quadrilateral of the incision split at `a`, when `a` is on the
/// boundary with a triangle on each cut edge, two different triangles with
/// four different corners.
pub(crate) fn cut_quad(mesh: &SurfaceMesh, a: VertexId) -> Option<CutQuad> {
    let bo = mesh.vertex_halfedge(a); // a→c2, boundary
    if mesh.face(bo).is_some() {
        return None;
    }
    let bi = mesh.prev(bo); // c1→a, boundary
    let (tw1, tw2) = (bi.twin(), bo.twin()); // a→c1 in f1, c2→a in f2
    let (f1, f2) = (mesh.face(tw1)?, mesh.face(tw2)?);
    if f1 == f2 {
        return None;
    }
    let (c1, c2) = (mesh.origin(bi), mesh.target(bo));
    let o1 = mesh.origin(mesh.prev(tw1));
    let o2 = mesh.origin(mesh.prev(tw2));
    if o1 == o2 || o1 == c2 || o2 == c1 {
        return None;
    }
    Some(CutQuad {
        bi,
        bo,
        c1,
        c2,
        o1,
        o2,
    })
}

/// Ours (issue 28): no triangle at the active node is made thinner than
/// this many degrees by its move where no flip can mend it
/// ([`move_keeps_shape`]).
pub(crate) const MOVE_FLOOR_DEG: f64 = 5.0;

/// A triangle under [`MOVE_FLOOR_DEG`] whose largest angle is below this is
/// a needle (two corners close together), not a cap (one corner near the
/// opposite edge): a flip mends a cap, not a needle.
const NEEDLE_MAX_DEG: f64 = 120.0;

/// The smallest of a triangle's angles (radians), in degrees.
fn min_deg(t: [f64; 3]) -> f64 {
    t.iter().copied().fold(f64::INFINITY, f64::min).to_degrees()
}

/// Ours (issue 28): whether moving the active node `a` to `to` keeps every
/// triangle at it that would fall below [`MOVE_FLOOR_DEG`] (and get thinner
/// than it is) mendable by a flip of the edge opposite its largest angle: an
/// interior edge, not locked. A triangle flattened against the boundary
/// (or against a cut edge, or a locked one) stays flat after the remeshing,
/// so such a move is halved by the step-size control, as an inverting one
/// is (and the exit through that boundary is looked for farther ahead).
pub(crate) fn move_keeps_shape(mesh: &SurfaceMesh, a: VertexId, to: DVec3) -> bool {
    move_keeps_shape_with(mesh, a, to, |_, _| true)
}

/// [`move_keeps_shape`], where the remeshing flips an interior, unlocked
/// edge only when `may_flip` allows it (on a curved surface: a flip that
/// keeps its shape, of an edge no restriction of §5.3.2 holds).
pub(crate) fn move_keeps_shape_with(
    mesh: &SurfaceMesh,
    a: VertexId,
    to: DVec3,
    may_flip: impl Fn(&SurfaceMesh, EdgeId) -> bool,
) -> bool {
    let from = mesh.position(a);
    mesh.outgoing(a).all(|h| {
        if mesh.face(h).is_none() {
            return true;
        }
        let (pb, pc) = (
            mesh.position(mesh.target(h)),
            mesh.position(mesh.target(mesh.next(h))),
        );
        let new = geom::triangle_angles(to, pb, pc);
        let new_min = min_deg(new);
        if new_min >= MOVE_FLOOR_DEG || new_min >= min_deg(geom::triangle_angles(from, pb, pc)) {
            return true;
        }
        // The edge opposite the largest angle: at `a` it is b–c, else a spoke.
        let k = (0..3)
            .max_by(|&i, &j| new[i].total_cmp(&new[j]))
            .unwrap_or(0);
        // A needle whose short edge is a spoke (its smallest angle at b or
        // c, none flat): `a` is pressed onto that neighbour, which no flip
        // mends; only removing the neighbour does, and a boundary node (the
        // mesh's, or an incision's side) is never removed.
        let k_min = (0..3)
            .min_by(|&i, &j| new[i].total_cmp(&new[j]))
            .unwrap_or(0);
        if k_min != 0 && new[k].to_degrees() < NEEDLE_MAX_DEG {
            let n = if k_min == 1 {
                mesh.target(mesh.next(h))
            } else {
                mesh.target(h)
            };
            return !mesh.is_boundary_vertex(n);
        }
        let e = match k {
            0 => mesh.next(h).edge(),
            1 => mesh.prev(h).edge(),
            _ => h.edge(),
        };
        !mesh.is_boundary_edge(e) && !mesh.is_locked(e) && may_flip(mesh, e)
    })
}

/// Whether interior edge `e` could still be flipped once `a` is at `to`
/// (what [`SurfaceMesh::can_flip`] asks, with `a` moved): not a UV seam,
/// its new diagonal not an edge already, and both new triangles turning
/// as its two triangles do. The surface cutter's moves count on a flip
/// only where this holds: on the walking character's leg a cap at the
/// active node was to be mended by flipping a link edge whose quad the
/// move had made concave; the flip was refused and the cap went to 0.9°.
/// (Asked in the plane too, it left random meshes' strokes uncut for up
/// to 37 local h in `stroke_kinds`: a stalled tip there is withdrawn.)
pub(crate) fn flips_after_move(mesh: &SurfaceMesh, a: VertexId, to: DVec3, e: EdgeId) -> bool {
    if mesh.is_seam_edge(e) {
        return false;
    }
    let h = e.halfedge();
    let t = h.twin();
    let (Some(f), Some(g)) = (mesh.face(h), mesh.face(t)) else {
        return false;
    };
    let (u, w) = (mesh.origin(h), mesh.target(h));
    let c = mesh.origin(mesh.prev(h));
    let d = mesh.origin(mesh.prev(t));
    if c == d || mesh.find_halfedge(c, d).is_some() {
        return false;
    }
    let p = |v: VertexId| if v == a { to } else { mesh.position(v) };
    let reference = mesh.reference_normal(f) + mesh.reference_normal(g);
    geom::keeps_orientation(p(u), p(d), p(c), reference)
        && geom::keeps_orientation(p(d), p(w), p(c), reference)
}

/// The smallest angle (degrees) of the two triangles of interior edge `e`
/// now, and after a flip of it: `[before, after]`.
pub(crate) fn flip_min_angles_deg(mesh: &SurfaceMesh, e: EdgeId) -> [f64; 2] {
    let h = e.halfedge();
    let p = |v: VertexId| mesh.position(v);
    let (u, w) = (p(mesh.origin(h)), p(mesh.target(h)));
    let c = p(mesh.origin(mesh.prev(h)));
    let d = p(mesh.origin(mesh.prev(h.twin())));
    let lo = |t: [[DVec3; 3]; 2]| {
        t.iter()
            .map(|&[x, y, z]| min_deg(geom::triangle_angles(x, y, z)))
            .fold(f64::INFINITY, f64::min)
    };
    [lo([[u, w, c], [w, u, d]]), lo([[c, d, w], [d, c, u]])]
}

/// Ours (issue 28): whether a flip of `e` leaves both of its triangles at
/// [`MOVE_FLOOR_DEG`] or more, or no worse than they are.
pub(crate) fn flip_keeps_floor(mesh: &SurfaceMesh, e: EdgeId) -> bool {
    let [before, after] = flip_min_angles_deg(mesh, e);
    after >= MOVE_FLOOR_DEG || after >= before
}

/// Ours (issue 28): the shortest a cut edge at the active node may be made
/// by its move ([`keeps_cut_edges`]), or left by an incision split between
/// its new nodes and the active node, in local edge lengths.
pub(crate) const CUT_EDGE_FLOOR: f64 = 0.2;

/// Ours (issue 28): whether moving the active node `a` (on the boundary:
/// an incision's tip) to `to` keeps each boundary edge at it (its cut
/// edges) and each locked one (a puncture's constrained entry edge) at
/// least `floor` long, or no shorter than it is. A scalpel that turns back
/// at the last incision split drags the tip back onto the split node; no
/// flip lengthens a cut or locked edge, so every triangle on it goes thin
/// (3.6° on `bell:22` with a cut edge of 0.07 h, under a shaky blade; 4.5°
/// on `body:24` with an entry edge drawn back to 0.1 h just after its
/// fix-up).
/// With `locked_only`, the locked edges alone.
pub(crate) fn keeps_cut_edges(
    mesh: &SurfaceMesh,
    a: VertexId,
    to: DVec3,
    floor: f64,
    locked_only: bool,
) -> bool {
    let from = mesh.position(a);
    mesh.outgoing(a)
        .filter(|&h| mesh.is_locked(h.edge()) || (!locked_only && mesh.is_boundary_edge(h.edge())))
        .all(|h| {
            let c = mesh.position(mesh.target(h));
            let d = (to - c).length();
            d >= floor || d >= (from - c).length()
        })
}

/// Ours (issue 28): the nearest a move may bring the active node to a
/// boundary node it is joined to by an interior edge
/// ([`keeps_off_boundary_nodes`]), in local edge lengths. Below `eps_exit`
/// (h/6), so that a tip heading for a boundary node still comes near
/// enough to exit there.
pub(crate) const BOUNDARY_NODE_FLOOR: f64 = 0.1;

/// Ours (issue 28): whether moving the active node `a` to `to` keeps it at
/// least `floor` from each boundary node joined to it by an interior edge
/// (a node on another incision's side, or on the mesh's boundary), or no
/// nearer than it is. Node removal never takes a boundary node, so the
/// short edge stays, and every triangle on it is a needle (3.9° on
/// `body:24`, where a puncture's tip was dragged to 0.05 h of an old
/// incision's node).
pub(crate) fn keeps_off_boundary_nodes(
    mesh: &SurfaceMesh,
    a: VertexId,
    to: DVec3,
    floor: f64,
) -> bool {
    let from = mesh.position(a);
    mesh.outgoing(a)
        .filter(|&h| !mesh.is_boundary_edge(h.edge()) && mesh.is_boundary_vertex(mesh.target(h)))
        .all(|h| {
            let c = mesh.position(mesh.target(h));
            let d = (to - c).length();
            d >= floor || d >= (from - c).length()
        })
}

/// Ours (issue 28): how near a seam edge's ends, as a fraction of its
/// length, a crossing may be and still split it ([`seam_crossing_ahead`]);
/// nearer, the active node snaps to the end node itself.
const SEAM_SPLIT_MARGIN: f64 = 0.15;

/// Ours (issue 28): a texture seam in front of the active node `a`. A seam
/// edge cannot be flipped (the triangles would straddle two charts of the
/// texture), so a move of `a` to `to` that crosses the seam edge opposite
/// it in one of its triangles, or flattens that triangle against it below
/// [`MOVE_FLOOR_DEG`], would leave the triangle flat: every exported
/// character is split at seams, and on `body:N` such triangles went down to
/// 0.05°. Returns the edge and the point on it nearest the move, where a
/// split lets the incision cross the seam through the new node (the active
/// node then snaps to it); `None` when there is no such seam, or the point
/// is within [`SEAM_SPLIT_MARGIN`] of an end of the edge, or within
/// `min_part` (a length) of it (a seam node, which the active node snaps
/// to): a tip held at a seam split it again and again beside its last
/// split node, each new node nearer (down to 0.05° on `body:24`).
pub(crate) fn seam_crossing_ahead(
    mesh: &SurfaceMesh,
    a: VertexId,
    to: DVec3,
    min_part: f64,
) -> Option<(EdgeId, DVec3)> {
    if !mesh.has_uvs() {
        return None;
    }
    let from = mesh.position(a);
    mesh.outgoing(a).find_map(|h| {
        let f = mesh.face(h)?;
        let e = mesh.next(h).edge();
        if !mesh.is_seam_edge(e) || mesh.is_boundary_edge(e) || mesh.is_locked(e) {
            return None;
        }
        let (pb, pc) = (
            mesh.position(mesh.target(h)),
            mesh.position(mesh.target(mesh.next(h))),
        );
        let crosses = !geom::keeps_orientation(to, pb, pc, mesh.reference_normal(f));
        let new_min = min_deg(geom::triangle_angles(to, pb, pc));
        let flattens =
            new_min < MOVE_FLOOR_DEG && new_min < min_deg(geom::triangle_angles(from, pb, pc));
        if !(crosses || flattens) {
            return None;
        }
        let c = geom::closest_points_segments(from, to, pb, pc);
        let length = (pc - pb).length();
        if !(SEAM_SPLIT_MARGIN..=1.0 - SEAM_SPLIT_MARGIN).contains(&c.t)
            || c.t.min(1.0 - c.t) * length < min_part
        {
            return None;
        }
        mesh.can_split_edge(e, c.on_second)
            .is_ok()
            .then_some((e, c.on_second))
    })
}

// ----- puncture (§5.3.2, the second case of Figure 5.12) -----------------------

/// The interior node among `nodes` nearest `x`, if it is within `eps` (an
/// entry there takes it as the active node).
pub(crate) fn interior_node_within(
    mesh: &SurfaceMesh,
    nodes: impl IntoIterator<Item = VertexId>,
    x: DVec3,
    eps: f64,
) -> Option<VertexId> {
    nodes
        .into_iter()
        .filter(|&v| !mesh.is_boundary_vertex(v))
        .map(|v| ((mesh.position(v) - x).length(), v))
        .filter(|(d, _)| *d < eps)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, v)| v)
}

/// §5.3.2: the active node of a puncture at `x` in triangle `f` (weights
/// `w` of its corners): `snap` (an interior node near `x`, taken as it is),
/// else a node inserted in `f`, else one put on the interior edge opposite
/// the smallest weight (`x` on or next to it). Returns the node and whether
/// it was taken, or reports why there is none (a node or edge next to one
/// of the `active` nodes, or no node that fits) and returns `None`.
pub(crate) fn puncture_node(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    f: FaceId,
    x: DVec3,
    w: [f64; 3],
    snap: Option<VertexId>,
    active: &[VertexId],
) -> Option<(VertexId, bool)> {
    let (node, snapped) = if let Some(v) = snap {
        if restrictions::node_touches_active(mesh, v, active) {
            report.push(CutEvent::Refused(Refusal::AlreadyActive));
            return None;
        }
        (v, true)
    } else if mesh.can_insert_in_face(f, x).is_ok() && w.iter().all(|&c| c > 1e-9) {
        (mesh.insert_in_face(f, x), false)
    } else {
        let k = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
        let h = mesh.face_halfedges(f)[(k + 1) % 3];
        if mesh.is_boundary_edge(h.edge()) || mesh.can_split_edge(h.edge(), x).is_err() {
            report.push(CutEvent::Refused(Refusal::EntryRejected));
            return None;
        }
        if restrictions::edge_touches_active(mesh, h.edge(), active) {
            report.push(CutEvent::Refused(Refusal::AlreadyActive));
            return None;
        }
        (mesh.split_edge(h.edge(), x), false)
    };
    if mesh.is_boundary_vertex(node) {
        report.push(CutEvent::Refused(Refusal::EntryRejected));
        return None;
    }
    Some((node, snapped))
}

/// §5.3.2: the node `e` put at a puncture's entry point is joined to the
/// active node `a` by a constrained (locked) edge until the first split
/// opens it; reports the entry fix-up. Returns whether they are joined
/// (else `FixUpDeferred` is reported).
pub(crate) fn constrain_entry_edge(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    e: VertexId,
    a: VertexId,
) -> bool {
    let Some(ea) = mesh.find_halfedge(e, a) else {
        report.push(CutEvent::Refused(Refusal::FixUpDeferred));
        return false;
    };
    mesh.lock_edge(ea.edge());
    report.push(CutEvent::EntryFixUp { nodes: [e, e] });
    true
}

/// §5.3.2: a puncture's constrained edge from the entry node `e` to the
/// active node `a` becomes a real incision: a node is put on it at `x`
/// (`placed` is called with it, before the cut copies it, for what the
/// node carries), and the two halves are dissected. Returns the node, or
/// `None` (nothing changed) when the edge cannot be split or the path cut
/// there.
pub(crate) fn open_puncture(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    e: VertexId,
    a: VertexId,
    x: DVec3,
    placed: impl FnOnce(&mut SurfaceMesh, VertexId),
) -> Option<VertexId> {
    let ea = mesh.find_halfedge(e, a)?;
    mesh.can_split_edge(ea.edge(), x).ok()?;
    let m = mesh.split_edge(ea.edge(), x);
    placed(mesh, m);
    let (em, ma) = (mesh.find_halfedge(e, m)?, mesh.find_halfedge(m, a)?);
    let cut = [em.edge(), ma.edge()];
    mesh.can_dissect_path(&cut).ok()?;
    let opened = mesh.dissect_path(&cut);
    report.push(CutEvent::IncisionSplit {
        nodes: [m, opened.duplicated.first().copied().unwrap_or(m)],
        at: x,
    });
    report.push(CutEvent::Dissected {
        edges: opened.edges.iter().flatten().copied().collect(),
    });
    Some(m)
}

/// How long, in local edge lengths, a fixed-up puncture must be to be
/// opened when its contact ends (ours): a shorter one stays a dent. (A
/// whole local edge would keep the fuzz's planar steps past the per-step
/// bound at 99 instead of 252, but leaves a 0.6 h cut across a crate's
/// two-triangle lid a dent that vanishes.)
pub(crate) const OPEN_AT_END: f64 = 0.5;

/// Where a fixed-up puncture from `e` to the active node `a` whose contact
/// ends is opened (ours, with the guards): at its midpoint, when it is at
/// least [`OPEN_AT_END`] local edge lengths (`scale`) long and opens into
/// sound triangles ([`opens_well`]); `None` leaves it a dent.
pub(crate) fn opens_at_end(
    mesh: &SurfaceMesh,
    e: VertexId,
    a: VertexId,
    scale: f64,
) -> Option<DVec3> {
    let (pe, pa) = (mesh.position(e), mesh.position(a));
    let x = (pe + pa) * 0.5;
    ((pe - pa).length() >= OPEN_AT_END * scale && opens_well(mesh, e, a, x)).then_some(x)
}

/// Whether opening the puncture edge `e`–`a` at `x` (as [`open_puncture`]
/// does, when its contact ends) keeps the triangles on it within 5°–170°,
/// or no worse than they are (ours: a puncture held against an edge,
/// opened, left a 178.8° cap on the bell).
pub(crate) fn opens_well(mesh: &SurfaceMesh, e: VertexId, a: VertexId, x: DVec3) -> bool {
    let Some(ea) = mesh.find_halfedge(e, a) else {
        return false;
    };
    let (pe, pa) = (mesh.position(e), mesh.position(a));
    let (lo, hi) = (5f64.to_radians(), 170f64.to_radians());
    [ea, ea.twin()].into_iter().all(|h| {
        if mesh.face(h).is_none() {
            return true;
        }
        let o = mesh.position(mesh.origin(mesh.prev(h)));
        let before = geom::triangle_angles(pe, pa, o);
        let floor = before.iter().copied().fold(lo, f64::min);
        let ceiling = before.iter().copied().fold(hi, f64::max);
        [[pe, x, o], [x, pa, o]].iter().all(|t| {
            geom::triangle_angles(t[0], t[1], t[2])
                .iter()
                .all(|&g| g >= floor && g <= ceiling)
        })
    })
}

/// A puncture that ends before it opened (the scalpel lifted or withdrawn):
/// the active node `a` stays where it was dragged, as a dent does, and its
/// constrained edge to the entry node, if there is one yet, is free again.
pub(crate) fn free_entry_edge(mesh: &mut SurfaceMesh, a: VertexId, entry_node: Option<VertexId>) {
    if let Some(e) = entry_node
        && let Some(h) = mesh.find_halfedge(a, e)
    {
        mesh.unlock_edge(h.edge());
    }
}

// ----- the blade in its slit (ours, issue 28) ---------------------------------

/// How near its incision, in local edge lengths, a scalpel behind the tip is
/// in its own slit ([`in_own_slit`]).
pub(crate) const SLIT_REACH: f64 = 0.5;

/// How near the direction of an incision, in degrees, a scalpel's move runs
/// along it in its slit (the cutters' `runs_in_a_slit`).
pub(crate) const SLIT_ALONG_DEG: f64 = 30.0;

/// The piece of the polyline `line` (a realized incision) nearest `q`: its
/// distance from `q`, its direction, and whether `q` lies past an end of
/// the line (nearest to an end point, beyond it). `None` for a line of fewer
/// than two points.
pub(crate) fn nearest_piece(line: &[DVec3], q: DVec3) -> Option<(f64, DVec3, bool)> {
    let last = line.len().checked_sub(2)?;
    line.windows(2)
        .enumerate()
        .map(|(i, w)| {
            let (dist, t) = geom::point_segment_distance(q, w[0], w[1]);
            let past_end = (i == 0 && t <= 0.0) || (i == last && t >= 1.0);
            (dist, (w[1] - w[0]).normalize_or_zero(), past_end)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// How many of the incision's last nodes the slit test looks at: the slit
/// near the tip, at a cost that does not grow with the incision.
const SLIT_POINTS: usize = 32;

/// Whether a scalpel at `p` is back in the incision whose tip is the active
/// node `a` and whose realized points are `realized`: more than `behind`
/// behind the tip (against the incision's direction there, from the far
/// ends of the cut edges to `a`) and within `reach` of the incision near the
/// tip. Then the
/// tip waits, and the incision goes on from it when the scalpel comes
/// forward again, rather than the tip being dragged back into its own cut
/// and exiting there (a shaky hand, a stroke gone back over the cut).
pub(crate) fn in_own_slit(
    mesh: &SurfaceMesh,
    a: VertexId,
    realized: &[DVec3],
    p: DVec3,
    reach: f64,
    behind: f64,
) -> bool {
    in_own_slit_from(mesh, a, mesh.position(a), realized, p, reach, behind)
}

/// [`in_own_slit`], with "behind" measured from `front` (the farthest the
/// tip has gone from the last incision node, `c`, since that node was put)
/// rather than from where the tip is: a scalpel that creeps back, a little
/// at each move, is then in its slit once it is `behind` behind the front,
/// not dragging the tip back along its cut by `behind` at every move.
pub(crate) fn in_own_slit_from(
    mesh: &SurfaceMesh,
    a: VertexId,
    front: DVec3,
    realized: &[DVec3],
    p: DVec3,
    reach: f64,
    behind: f64,
) -> bool {
    let Some(quad) = cut_quad(mesh, a) else {
        return false;
    };
    let pa = mesh.position(a);
    let c = (mesh.position(quad.c1) + mesh.position(quad.c2)) * 0.5;
    let front = if (front - c).length() > (pa - c).length() {
        front
    } else {
        pa
    };
    if (p - front).dot((front - c).normalize_or_zero()) >= -behind {
        return false;
    }
    let from = realized.len().saturating_sub(SLIT_POINTS);
    let tail: Vec<DVec3> = realized[from..]
        .iter()
        .copied()
        .chain([c, front, pa])
        .collect();
    tail.windows(2)
        .any(|w| geom::point_segment_distance(p, w[0], w[1]).0 <= reach)
}

/// No incision split is made whose smallest angle would be below this many
/// degrees ([`shapely_split`]).
pub(crate) const SPLIT_FLOOR_DEG: f64 = 5.0;

/// The smallest angle, in degrees, of the four triangles that an incision
/// split with nodes at `x1` (in the cut edge to c1) and `x2` (to c2) makes
/// of the two triangles on the cut edges at `a`, before any flip.
pub(crate) fn split_min_angle_deg(
    mesh: &SurfaceMesh,
    quad: &CutQuad,
    a: VertexId,
    [x1, x2]: [DVec3; 2],
) -> f64 {
    let p = |v: VertexId| mesh.position(v);
    let (pa, c1, c2, o1, o2) = (p(a), p(quad.c1), p(quad.c2), p(quad.o1), p(quad.o2));
    [[pa, x1, o1], [x1, c1, o1], [pa, x2, o2], [x2, c2, o2]]
        .into_iter()
        .flat_map(|[u, v, w]| geom::triangle_angles(u, v, w))
        .fold(f64::INFINITY, f64::min)
        .to_degrees()
}

/// Ours (issue 28): the first of `candidates` for an incision split (each a
/// point and its two dilated nodes, the path's point first) that the mesh
/// allows and whose four triangles keep [`SPLIT_FLOOR_DEG`]. A jittery path
/// crosses the line of the opposite nodes close to an end of the cut edges,
/// where the paper's split point leaves a sliver; with no candidate the
/// split waits for the next step, when the active node has moved on and the
/// quadrilateral is another.
pub(crate) fn shapely_split<P: Copy>(
    mesh: &SurfaceMesh,
    quad: &CutQuad,
    a: VertexId,
    candidates: impl IntoIterator<Item = (P, [DVec3; 2])>,
) -> Option<P> {
    candidates
        .into_iter()
        .find(|&(_, nodes)| {
            mesh.can_split_edge(quad.bi.edge(), nodes[0]).is_ok()
                && mesh.can_split_edge(quad.bo.edge(), nodes[1]).is_ok()
                && split_min_angle_deg(mesh, quad, a, nodes) >= SPLIT_FLOOR_DEG
        })
        .map(|(y, _)| y)
}

/// Figure 5.5: inserts the nodes c1′ at `x1` in the cut edge `bi` and c2′ at
/// `x2` in `bo` (the split point `at`, dilated to either side), reporting
/// the split; `None` (nothing changed) when a split would invert a triangle.
pub(crate) fn split_cut_edges(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    quad: &CutQuad,
    [x1, x2]: [DVec3; 2],
    at: DVec3,
) -> Option<[VertexId; 2]> {
    if mesh.can_split_edge(quad.bi.edge(), x1).is_err()
        || mesh.can_split_edge(quad.bo.edge(), x2).is_err()
    {
        return None;
    }
    let n1 = mesh.split_edge(quad.bi.edge(), x1);
    let n2 = mesh.split_edge(quad.bo.edge(), x2);
    report.push(CutEvent::IncisionSplit {
        nodes: [n1, n2],
        at,
    });
    Some([n1, n2])
}

// ----- exit (Figure 5.7) ----------------------------------------------------------

/// Exit prediction, Figure 5.7a: the first boundary edge opposite the active
/// node `a` (not a forbidden one) that the extrapolated movement from `pa` to
/// `ray_end` (chart coordinates) crosses, and the point where it does.
pub(crate) fn exit_crossing(
    mesh: &SurfaceMesh,
    a: VertexId,
    chart: &impl Chart,
    pa: DVec2,
    ray_end: DVec2,
    forbidden: &[EdgeId],
    slit_ends: bool,
) -> Option<(HalfEdgeId, DVec3)> {
    let mut best: Option<(f64, HalfEdgeId, DVec3)> = None;
    for h in mesh.outgoing(a) {
        if mesh.face(h).is_none() {
            continue;
        }
        let l = mesh.next(h);
        if !mesh.is_boundary_edge(l.edge()) || forbidden.contains(&l.edge()) {
            continue;
        }
        let (u3, w3) = (mesh.position(mesh.origin(l)), mesh.position(mesh.target(l)));
        let (u, w) = (chart.p2(u3), chart.p2(w3));
        if let Some((t, y)) = segment_crossing(pa, ray_end, u, w)
            && best.is_none_or(|(bt, _, _)| t < bt)
        {
            best = Some((t, l, chart.on_edge(y, u, w, u3, w3)));
        }
    }
    // Ours: a boundary node of the link that the extrapolation runs into,
    // with none of its boundary edges in the link: the end of an old slit,
    // met end-on (a scalpel gone back past where its incision started, and
    // forward again). No boundary edge is crossed there, and the active node
    // was driven onto the node (0.001° on `random:400`).
    // (With `slit_ends`: the cutters' guards, off for the paper's method.)
    let snap = 0.5 * (ray_end - pa).length();
    for h in mesh.outgoing(a).filter(|_| slit_ends) {
        let v = mesh.target(h);
        if mesh.face(h).is_none() || mesh.is_boundary_edge(h.edge()) || !mesh.is_boundary_vertex(v)
        {
            continue;
        }
        let (t, y) = along_ray(pa, ray_end, chart.p2(mesh.position(v)));
        if t > 0.0 && t <= 1.0 && y <= snap && best.is_none_or(|(bt, _, _)| t < bt) {
            let Some(l) = mesh.outgoing(v).find(|&o| mesh.face(o).is_none()) else {
                continue;
            };
            best = Some((t, l, mesh.position(v)));
        }
    }
    best.map(|(_, l, y)| (l, y))
}

/// Where `v` lies along the ray from `p` to `q`: the parameter of its
/// projection and its distance from the ray's line.
fn along_ray(p: DVec2, q: DVec2, v: DVec2) -> (f64, f64) {
    let d = q - p;
    let len2 = d.length_squared();
    if len2 == 0.0 {
        return (f64::NAN, f64::INFINITY);
    }
    let t = (v - p).dot(d) / len2;
    (t, (v - p).perp_dot(d).abs() / len2.sqrt())
}

/// The end of `l` nearest `y`, if within `reach` of it.
fn nearest_end_within(mesh: &SurfaceMesh, l: HalfEdgeId, y: DVec3, reach: f64) -> Option<VertexId> {
    [mesh.origin(l), mesh.target(l)]
        .into_iter()
        .map(|v| ((mesh.position(v) - y).length(), v))
        .filter(|&(d, _)| d < reach)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, v)| v)
}

/// Our additions to the exit of Figure 5.7, each off in the paper's method.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ExitRules<'a> {
    /// [`CutParams::boundary_slide`](crate::cut::CutParams::boundary_slide),
    /// in the mesh's units.
    pub slide: Option<f64>,
    /// With the guards: the boundary half-edges near the exit point (from
    /// the cutter's spatial index, [`crate::cut::EntryIndex::boundary_around`]),
    /// among which an exit into an old incision's side finds its far side
    /// to put a node on too ([`join_other_side`]).
    pub join: Option<&'a [HalfEdgeId]>,
}

impl<'a> ExitRules<'a> {
    /// The rules with `slide`, `near` holding the boundary half-edges round
    /// the exit point ([`ExitRules::near_exit`]: none without the guards).
    pub(crate) fn new(slide: Option<f64>, near: &'a Option<Vec<HalfEdgeId>>) -> Self {
        Self {
            slide,
            join: near.as_deref(),
        }
    }

    /// With the guards, the boundary half-edges round exit point `y` of
    /// boundary edge `l`, where [`join_other_side`] looks for the far side
    /// of an old slit the exit may go into.
    pub(crate) fn near_exit(
        guards: bool,
        index: &mut crate::cut::EntryIndex,
        mesh: &mut SurfaceMesh,
        l: HalfEdgeId,
        y: DVec3,
    ) -> Option<Vec<HalfEdgeId>> {
        guards.then(|| {
            let r = JOIN_SIDE * mesh.edge_length(l.edge());
            index.boundary_around(mesh, y, r)
        })
    }
}

/// Figure 5.7b–d: a node at the exit point `y` of boundary edge `l` (an end
/// of the edge within half of `reach`, or a new one; with
/// [`CutParams::boundary_slide`](crate::cut::CutParams::boundary_slide), an
/// end within `reach` that cannot slide), the edge from the
/// active node `a` to it dissected, and the short edges left contracted
/// toward the exit node. Returns the exit node and the forbidden edges (the
/// boundary edges at the exit nodes, and at a copy of the active node that
/// could not be contracted), or reports `ExitDeferred`.
pub(crate) fn exit_through(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    a: VertexId,
    l: HalfEdgeId,
    y: DVec3,
    reach: f64,
    ExitRules { slide, join }: ExitRules<'_>,
) -> Option<(VertexId, Vec<EdgeId>)> {
    let (u, w) = (mesh.origin(l), mesh.target(l));
    let old_side = join
        .filter(|_| mesh.is_cut_edge(l.edge()))
        .map(|near| (near, mesh.position(u).distance(mesh.position(w))));
    let snap = 0.5 * reach;
    let z = if (mesh.position(u) - y).length() < snap {
        u
    } else if (mesh.position(w) - y).length() < snap {
        w
    } else if let Some(n) = slide.and_then(|limit| slide_boundary_node(mesh, l, y, limit)) {
        n
    } else if let Some(n) = slide
        .is_some()
        .then(|| nearest_end_within(mesh, l, y, reach))
        .flatten()
    {
        // Our addition, with the sliding of boundary nodes: an end that
        // cannot slide (a corner, or a node of an incision, whose copy on
        // the other side would stay) but lies within `reach` takes the exit,
        // rather than a node beside it and a short boundary edge.
        n
    } else if mesh.can_split_edge(l.edge(), y).is_ok() {
        mesh.split_edge(l.edge(), y)
    } else {
        report.push(CutEvent::Refused(Refusal::ExitDeferred));
        return None;
    };
    let Some(az) = mesh.find_halfedge(a, z) else {
        report.push(CutEvent::Refused(Refusal::ExitDeferred));
        return None;
    };
    if mesh.can_dissect(az.edge()).is_err() {
        report.push(CutEvent::Refused(Refusal::ExitDeferred));
        return None;
    }
    report.push(CutEvent::ExitPredicted {
        node: z,
        at: mesh.position(z),
    });
    let cut = mesh.dissect(az.edge());
    let opened: Vec<EdgeId> = cut.edges.iter().flatten().copied().collect();
    report.push(CutEvent::Dissected {
        edges: opened.clone(),
    });
    // Contract the short edges from the active node's copies to the exit
    // node's copies; the exit node keeps its place on the boundary.
    let pz = mesh.position(z);
    let mut contracted = 0;
    let mut exit_nodes: Vec<VertexId> = Vec::new();
    for e in opened {
        if !mesh.is_edge_alive(e) {
            continue;
        }
        let h = e.halfedge();
        let toward_exit = if mesh.position(mesh.target(h)) == pz {
            h
        } else {
            h.twin()
        };
        exit_nodes.push(mesh.target(toward_exit));
        if mesh.can_collapse(toward_exit).is_ok() {
            mesh.collapse(toward_exit);
            contracted += 1;
        } else {
            // The copy of the active node stays, on the boundary next to the
            // scalpel: its edges are forbidden too, or the scalpel would
            // enter again at once through them.
            exit_nodes.push(mesh.origin(toward_exit));
        }
    }
    if contracted > 0 {
        report.push(CutEvent::Contracted(contracted));
    }
    if let Some((near, length)) = old_side {
        join_other_side(report, mesh, z, length, near);
    }
    let mut forbidden: Vec<EdgeId> = Vec::new();
    for &v in exit_nodes.iter().filter(|&&v| mesh.is_vertex_alive(v)) {
        for h in mesh.outgoing(v) {
            if mesh.is_boundary_edge(h.edge()) && !forbidden.contains(&h.edge()) {
                forbidden.push(h.edge());
            }
        }
    }
    Some((z, forbidden))
}

/// How near the other side of an old slit an exit node must be for
/// [`join_other_side`], as a fraction of the cut edge it went into: ten
/// times the two sides' parting by the default `split_dilation` on an
/// edge of h̄, and half of what the wound walls take for one node.
const JOIN_SIDE: f64 = 0.05;

/// Ours (issue 30, with the guards): exit node `z` was put in a cut edge
/// of length `length`, a side of an old incision, where the new incision
/// meets it (a T-junction). The incision split's dilation (§5.2.2) keeps
/// an old slit's sides a hair apart, so `z` lies just off the cut edge of
/// the other side, which has no node there, and the wound walls under
/// the two sides crossed at the junction (`tube` under two crossing
/// blades, 0.14% of the edge apart). That side gets a node too, at the
/// point of its edge nearest `z`, when it is not at an end of the edge
/// already and its two triangles keep their shape (5°, or the old
/// triangle's smallest angle if less); otherwise the junction stays as
/// it was. The far side is looked for among `near`, boundary half-edges
/// round the exit point found before it (those the exit changed are
/// skipped or tested as they are now).
fn join_other_side(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    z: VertexId,
    length: f64,
    near: &[HalfEdgeId],
) {
    if !mesh.is_vertex_alive(z) {
        return;
    }
    let pz = mesh.position(z);
    let within = JOIN_SIDE * length;
    let mut best: Option<(f64, HalfEdgeId, f64)> = None;
    for &g in near {
        if !mesh.is_halfedge_alive(g) || mesh.face(g).is_some() || !mesh.is_cut_edge(g.edge()) {
            continue;
        }
        let (p, q) = (mesh.origin(g), mesh.target(g));
        if p == z || q == z {
            continue;
        }
        let (pp, pq) = (mesh.position(p), mesh.position(q));
        let (d, t) = crate::geom::point_segment_distance(pz, pp, pq);
        let len = pp.distance(pq);
        if d <= within.min(JOIN_SIDE * len)
            && pz.distance(pp).min(pz.distance(pq)) > 2.0 * JOIN_SIDE * len
            && best.is_none_or(|(bd, _, _)| d < bd)
        {
            best = Some((d, g, t));
        }
    }
    let Some((_, g, t)) = best else {
        return;
    };
    let inner = g.twin();
    if mesh.face(inner).is_none() {
        return;
    }
    let (p, q) = (mesh.origin(g), mesh.target(g));
    let o = mesh.origin(mesh.prev(inner));
    let (pp, pq, po) = (mesh.position(p), mesh.position(q), mesh.position(o));
    let y = pp.lerp(pq, t);
    let smallest = |a: DVec3, b: DVec3, c: DVec3| min_deg(geom::triangle_angles(a, b, c));
    let floor = smallest(pp, pq, po).min(5.0);
    if smallest(pp, y, po).min(smallest(y, pq, po)) < floor
        || mesh.can_split_edge(g.edge(), y).is_err()
    {
        return;
    }
    let n = mesh.split_edge(g.edge(), y);
    report.push(CutEvent::SideJoined { node: n, at: y });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::grid;

    /// The node of grid `g` at (`x`, `y`).
    fn grid_node(g: &SurfaceMesh, x: f64, y: f64) -> VertexId {
        g.vertices()
            .find(|&v| g.position(v) == DVec3::new(x, y, 0.0))
            .expect("a grid node")
    }

    #[test]
    fn a_move_onto_a_boundary_neighbour_is_refused_and_onto_an_interior_one_allowed() {
        let g = grid(4, 4);
        // Node (1, 1) pressed onto the boundary node (0, 1): the triangle
        // with (0, 0) becomes a needle on the spoke to (0, 1), which no flip
        // mends (a flip of the edge opposite its largest angle would have
        // been taken for a cure) and no removal takes.
        let at = |x: f64, y: f64| grid_node(&g, x, y);
        let a = at(1.0, 1.0);
        assert!(move_keeps_shape(&g, a, DVec3::new(0.5, 1.0, 0.0)));
        assert!(!move_keeps_shape(&g, a, DVec3::new(0.01, 1.0, 0.0)));
        // Node (2, 2) pressed onto the interior node (3, 2): the node removal
        // that follows mends the needles.
        let a = at(2.0, 2.0);
        assert!(move_keeps_shape(&g, a, DVec3::new(2.99, 2.0, 0.0)));
    }

    #[test]
    fn a_boundary_node_is_not_moved_onto_its_boundary_neighbour_but_may_move_away() {
        let g = grid(4, 4);
        let at = |x: f64, y: f64| grid_node(&g, x, y);
        // (2, 0) on the bottom side, its boundary edges to (1, 0) and (3, 0)
        // of length 1, stands for an incision's tip and its cut edges.
        let a = at(2.0, 0.0);
        assert!(keeps_cut_edges(
            &g,
            a,
            DVec3::new(1.5, 0.2, 0.0),
            0.2,
            false
        ));
        assert!(!keeps_cut_edges(
            &g,
            a,
            DVec3::new(1.1, 0.05, 0.0),
            0.2,
            false
        ));
        // Below the floor already, a move that does not go nearer is allowed.
        let mut h = g.clone();
        h.set_position(a, DVec3::new(1.1, 0.05, 0.0));
        assert!(keeps_cut_edges(
            &h,
            a,
            DVec3::new(1.12, 0.1, 0.0),
            0.2,
            false
        ));
        assert!(!keeps_cut_edges(
            &h,
            a,
            DVec3::new(1.05, 0.05, 0.0),
            0.2,
            false
        ));
    }

    #[test]
    fn a_flip_into_a_sliver_is_told_apart_from_one_out_of_it() {
        // A long, flat kite: u = (0, 0), w = (30, 0), c = (15, 1) and
        // d = (15, -1). Across the short diagonal c–d its smallest angle is
        // 7.6° (at u and w); across the long one, u–w, 3.8° (at u and w).
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(30.0, 0.0, 0.0),
            DVec3::new(15.0, 1.0, 0.0),
            DVec3::new(15.0, -1.0, 0.0),
        ];
        let diagonal = |m: &SurfaceMesh| m.edges().find(|&e| !m.is_boundary_edge(e)).unwrap();
        let short = SurfaceMesh::from_triangles(&p, &[[2, 3, 1], [3, 2, 0]]).unwrap();
        let [before, after] = flip_min_angles_deg(&short, diagonal(&short));
        assert!(
            (before - 7.6).abs() < 0.1 && (after - 3.8).abs() < 0.1,
            "{before} {after}"
        );
        assert!(!flip_keeps_floor(&short, diagonal(&short)));
        let long = SurfaceMesh::from_triangles(&p, &[[0, 1, 2], [1, 0, 3]]).unwrap();
        assert!(flip_keeps_floor(&long, diagonal(&long)));
    }
}
