//! Moving one free node where its worst triangle gets better: the
//! optimal-Delaunay point of its star, halfway or a quarter of the way, or a
//! slide along one of its edges (see [`super`]).

use super::*;

/// A 2D frame at a node: its tangent plane (the plane itself in a planar
/// mesh).
#[derive(Clone, Copy)]
pub(super) struct Frame {
    pub(super) o: DVec3,
    pub(super) u: DVec3,
    pub(super) w: DVec3,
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
pub(super) fn circumcentre(p: DVec2, q: DVec2) -> Option<DVec2> {
    let d = 2.0 * p.perp_dot(q);
    if d.abs() <= f64::MIN_POSITIVE {
        return None;
    }
    let (pp, qq) = (p.length_squared(), q.length_squared());
    Some(DVec2::new(q.y * pp - p.y * qq, p.x * qq - q.x * pp) / d)
}

/// A star whose worst triangle has at least this mean ratio is left alone
/// (a right isosceles triangle has 0.87, one of 30°, 60° and 90° 0.75): it
/// is good already, and the work goes to the stars that need it.
pub(super) const GOOD_ENOUGH: f64 = 0.75;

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
pub(super) struct Star {
    pub(super) frame: Frame,
    pub(super) planar: bool,
    /// Each face with its two other corners (in order).
    pub(super) faces: Vec<(crate::mesh::FaceId, [VertexId; 2])>,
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
pub(super) fn place(
    mesh: &mut SurfaceMesh,
    v: VertexId,
    target: DVec3,
    f: crate::mesh::FaceId,
    w: [f64; 3],
) {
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
