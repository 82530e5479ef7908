//! Annihilation (Figure 5.13): incisions that meet become one cut. One
//! implementation for both Delaunay cutters, in the plane and on surfaces
//! (where the 2D decisions are taken in the tangent plane of the active
//! node, a [`Chart`]).
//!
//! The restrictions of §5.3.2 ([`super::restrictions`]) keep an active node
//! from being joined to another; a node next to both (a *restricted* node)
//! cannot be removed and an edge between them (a *restricted* edge) cannot
//! be flipped. So when an active node comes within `eps_edge` of a
//! restricted node, every edge from that node to an active node is
//! dissected, and the incisions end there, joined. When it comes close to a
//! restricted edge instead, its movement is extrapolated, a node is put
//! where it meets the edge, and the annihilation proceeds from that node. (A
//! boundary exit, Figure 5.7, is the special case where what the incision
//! meets is the boundary.)
//!
//! Ours beyond the paper: the incisions must really meet. The other active
//! node must lie ahead of the moving one (within 60° of its movement) and
//! within `2 eps_edge` of the meeting node; incisions side by side or
//! converging without meeting, and branches that have just split (which
//! move away from the nodes between them), are left alone.

use super::CutParams;
use super::relax;
use super::remesh::{self, Chart};
use super::report::{CutEvent, StepReport};
use super::segment_crossing;
use crate::mesh::{EdgeId, HalfEdgeId, SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

/// Another incision is met when its active node lies within this cosine of
/// the direction the active node moves in (60°): head-on, or converging.
const MEETING: f64 = 0.5;

/// The meeting node moves toward the midpoint of the active nodes it joins
/// no farther than keeps every angle at it at least this (degrees, issue
/// 11's bound), or no smaller than it has.
const MEETING_FLOOR_DEG: f64 = 20.0;

/// What an annihilation did to the mesh.
#[derive(Clone, Debug)]
pub(crate) struct Annihilation {
    /// Where the incisions met.
    pub(crate) at: DVec3,
    /// The incisions that end there, each as the caller named it with its
    /// active node: the moving one first, then those it met.
    pub(crate) ended: Vec<(usize, VertexId)>,
    /// The boundary edges at the meeting point, forbidden for entry to every
    /// scalpel whose incision ended there, as after an exit.
    pub(crate) forbidden: Vec<EdgeId>,
}

/// Figure 5.13 for incision `moving` (the caller's number for it, and its
/// active node `a`), which just moved by `dir`, among the incisions `others`
/// past their entry fix-up (numbers and active nodes); `chart` is the 2D
/// frame at `a`; `surface` the surface before cutting (`None` in the plane).
/// Reports `Annihilated` and `Dissected`; the caller ends the incisions in
/// [`Annihilation::ended`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn annihilate(
    report: &mut StepReport,
    mesh: &mut SurfaceMesh,
    params: &CutParams,
    scale: &remesh::Scale,
    moving: (usize, VertexId),
    dir: DVec3,
    chart: &impl Chart,
    others: &[(usize, VertexId)],
    surface: Option<&dyn relax::Surface>,
) -> Option<Annihilation> {
    let a = moving.1;
    let pa = mesh.position(a);
    let ahead = dir.normalize_or_zero();
    let met_ahead: Vec<(VertexId, DVec3, f64)> = others
        .iter()
        .map(|o| o.1)
        .filter(|&b| b != a)
        .filter_map(|b| {
            let pb = mesh.position(b);
            let d = pb - pa;
            (d.dot(ahead) >= MEETING * d.length()).then(|| {
                let reach = 2.0 * params.eps_edge * scale.at(mesh, b);
                (b, pb, reach)
            })
        })
        .collect();
    if met_ahead.is_empty() {
        return None;
    }
    let is_met = |v: VertexId, at: DVec3| {
        met_ahead
            .iter()
            .any(|&(b, pb, reach)| b == v && (pb - at).length() <= reach)
    };
    // A restricted node within eps_edge that a moves towards ...
    let near = mesh.neighbours(a).find(|&r| {
        let pr = mesh.position(r);
        !mesh.is_boundary_vertex(r)
            && (pr - pa).dot(dir) > 0.0
            && mesh.neighbours(r).any(|b| is_met(b, pr))
            && remesh::too_close(mesh, params, scale, a, r)
    });
    let inserted = near.is_none();
    let r = match near {
        Some(r) => r,
        // ... or a restricted edge its extrapolated movement crosses, where a
        // node is put (the split interpolates texture coordinates along it).
        None => {
            let (l, y) = restricted_edge_ahead(mesh, params, scale, a, dir, chart, &is_met)?;
            if mesh.can_split_edge(l.edge(), y).is_err() {
                return None;
            }
            mesh.split_edge(l.edge(), y)
        }
    };
    // Every edge from r to an active node: a's and the others'.
    let mut path: Vec<EdgeId> = Vec::new();
    let mut met: Vec<VertexId> = Vec::new();
    let pr = mesh.position(r);
    for h in mesh.outgoing(r) {
        let v = mesh.target(h);
        if v == a {
            path.push(h.edge());
        } else if is_met(v, pr) {
            path.push(h.edge());
            met.push(v);
        }
    }
    if met.is_empty() || mesh.can_dissect_path(&path).is_err() {
        return None;
    }
    // Ours (issue 11): the incisions meet midway between their active nodes,
    // not wherever the node that separated them is or was put (up to
    // eps_edge from one and next to the other: a 5° triangle there on Figure
    // 5.13 in the plane, and 0.54 h̄ from one path on a leaning blade).
    if params.bend_tolerance.is_some() {
        let mid =
            (pa + met.iter().map(|&b| mesh.position(b)).sum::<DVec3>()) / (1 + met.len()) as f64;
        let least = MEETING_FLOOR_DEG.min(relax::star_min_angle_deg(mesh, r, mesh.position(r)));
        relax::move_toward(mesh, r, mid, least, surface);
    }
    let pr = mesh.position(r);
    let opened = mesh.dissect_path(&path);
    report.push(CutEvent::Annihilated {
        node: r,
        at: pr,
        incisions: 1 + met.len(),
        inserted,
    });
    report.push(CutEvent::Dissected {
        edges: opened.edges.iter().flatten().copied().collect(),
    });
    let mut nodes: Vec<VertexId> = vec![r, a];
    nodes.extend(met.iter().copied());
    nodes.extend(opened.duplicated.iter().copied());
    let mut forbidden: Vec<EdgeId> = Vec::new();
    for &v in nodes.iter().filter(|&&v| mesh.is_vertex_alive(v)) {
        for h in mesh.outgoing(v) {
            if mesh.is_boundary_edge(h.edge()) && !forbidden.contains(&h.edge()) {
                forbidden.push(h.edge());
            }
        }
    }
    let ended = std::iter::once(moving)
        .chain(others.iter().copied().filter(|o| met.contains(&o.1)))
        .collect();
    Some(Annihilation {
        at: pr,
        ended,
        forbidden,
    })
}

/// A restricted edge (opposite `a` in one of its triangles, with the active
/// node of an incision it meets, `is_met`, opposite it in the other) that the
/// movement `dir` of `a`, extrapolated by `eps_edge`, crosses: the edge (as
/// the half-edge in `a`'s triangle) and the point.
fn restricted_edge_ahead(
    mesh: &SurfaceMesh,
    params: &CutParams,
    scale: &remesh::Scale,
    a: VertexId,
    dir: DVec3,
    chart: &impl Chart,
    is_met: &impl Fn(VertexId, DVec3) -> bool,
) -> Option<(HalfEdgeId, DVec3)> {
    let pa3 = mesh.position(a);
    let pa = chart.p2(pa3);
    let d = (chart.p2(pa3 + dir) - pa).normalize_or_zero();
    if d == DVec2::ZERO {
        return None;
    }
    let reach = params.eps_edge * scale.at(mesh, a);
    let ray_end = pa + d * reach;
    let mut best: Option<(f64, HalfEdgeId, DVec3)> = None;
    for h in mesh.outgoing(a) {
        if mesh.face(h).is_none() {
            continue;
        }
        let l = mesh.next(h);
        let across = l.twin();
        if mesh.face(across).is_none() {
            continue;
        }
        let b = mesh.origin(mesh.prev(across));
        let (u3, w3) = (mesh.position(mesh.origin(l)), mesh.position(mesh.target(l)));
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
