//! Sliding incision nodes: once the scalpel has passed an incision split,
//! its two copies move along their cut edges where their stars are best
//! (see [`super`]).

use super::*;

/// How far the incision may move where an incision node slides
/// ([`slide_incision_node`]): the old node's distance from the new
/// incision, as a fraction of the length scale.
pub(crate) const SLIDE_CORNER: f64 = 0.05;

/// The two boundary neighbours of `v` (the nodes before and after it along
/// the cut), if it has exactly two.
pub(super) fn boundary_ends(mesh: &SurfaceMesh, v: VertexId) -> Option<[VertexId; 2]> {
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
pub(super) fn uv_along(mesh: &SurfaceMesh, v: VertexId, e: VertexId, along: f64) -> Option<DVec2> {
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
pub(super) const SLIDE_LIMIT: f64 = 0.3;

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
pub(super) fn candidates(toward: DVec2, curved: Option<impl Iterator<Item = DVec2>>) -> Vec<DVec2> {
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
pub(super) fn star_corners(
    mesh: &SurfaceMesh,
    f: crate::mesh::FaceId,
    v: VertexId,
) -> [VertexId; 3] {
    star_halfedges(mesh, f, v).map(|h| mesh.origin(h))
}

/// The half-edges of `f` starting at the one leaving `v`.
pub(super) fn star_halfedges(
    mesh: &SurfaceMesh,
    f: crate::mesh::FaceId,
    v: VertexId,
) -> [crate::mesh::HalfEdgeId; 3] {
    let hs = mesh.face_halfedges(f);
    let k = hs.iter().position(|&h| mesh.origin(h) == v).unwrap_or(0);
    [hs[k], hs[(k + 1) % 3], hs[(k + 2) % 3]]
}
