//! Quality metrics: triangle angles and their histograms (Figure 5.17),
//! counts, the mean edge length h̄, and the Hausdorff distance between two
//! polylines.

use super::SurfaceMesh;
use crate::geom::bvh::Aabb;
use crate::geom::{closest_point_on_triangle, point_segment_distance};
use glam::DVec3;

/// Summary figures of a mesh's size and shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshQuality {
    /// Live triangles.
    pub triangles: usize,
    /// Live vertices.
    pub vertices: usize,
    /// Live edges.
    pub edges: usize,
    /// The smallest triangle angle, in degrees.
    pub min_angle_deg: f64,
    /// The largest triangle angle, in degrees.
    pub max_angle_deg: f64,
    /// The mean edge length h̄.
    pub mean_edge_length: f64,
}

/// The quality summary of `mesh`.
pub fn quality(mesh: &SurfaceMesh) -> MeshQuality {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for f in mesh.faces() {
        for a in mesh.face_angles(f) {
            lo = lo.min(a);
            hi = hi.max(a);
        }
    }
    MeshQuality {
        triangles: mesh.face_count(),
        vertices: mesh.vertex_count(),
        edges: mesh.edge_count(),
        min_angle_deg: lo.to_degrees(),
        max_angle_deg: hi.to_degrees(),
        mean_edge_length: mean_edge_length(mesh),
    }
}

/// The per-step quality bound of issue 28: every triangle a cutter step
/// made or changed keeps its smallest angle at least this many degrees…
pub const STEP_MIN_ANGLE_DEG: f64 = 5.0;

/// …and its largest at most this many (unless the mesh had a worse triangle
/// before: see [`first_quality_breach`]).
pub const STEP_MAX_ANGLE_DEG: f64 = 170.0;

/// A triangle that breaks a quality bound ([`first_quality_breach`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QualityBreach {
    /// The triangle.
    pub face: super::FaceId,
    /// Its smallest angle, in degrees.
    pub min_angle_deg: f64,
    /// Its largest angle, in degrees.
    pub max_angle_deg: f64,
}

impl std::fmt::Display for QualityBreach {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "triangle {:?} has angles {:.4}° to {:.4}°",
            self.face, self.min_angle_deg, self.max_angle_deg
        )
    }
}

/// The first live triangle among `faces` (those a step made or changed, as
/// a cutter's change log gives them: `Cutter::take_mirror_changes`) whose
/// smallest angle is below `min_deg` or whose largest is above `max_deg`:
/// the check beside [`SurfaceMesh::validate`] of issue 28's per-step bound
/// ([`STEP_MIN_ANGLE_DEG`], [`STEP_MAX_ANGLE_DEG`]; a mesh that had worse
/// triangles before is held to those: pass its own smallest and largest
/// angle where they are worse). `None` when every one keeps the bound.
pub fn first_quality_breach(
    mesh: &SurfaceMesh,
    faces: impl IntoIterator<Item = super::FaceId>,
    min_deg: f64,
    max_deg: f64,
) -> Option<QualityBreach> {
    faces
        .into_iter()
        .filter(|&f| mesh.is_face_alive(f))
        .find_map(|f| {
            let [a, b, c] = mesh.face_positions(f);
            let t = crate::geom::triangle_angles(a, b, c);
            let lo = t.iter().copied().fold(f64::INFINITY, f64::min).to_degrees();
            let hi = t.iter().copied().fold(0.0, f64::max).to_degrees();
            (lo < min_deg || hi > max_deg).then_some(QualityBreach {
                face: f,
                min_angle_deg: lo,
                max_angle_deg: hi,
            })
        })
}

/// The smallest and largest angle, in degrees, of the triangles of `after`
/// that `before` does not have (the same three corner positions, in any
/// order): what a cut created or changed. `None` when there are none.
pub fn changed_angles_deg(before: &SurfaceMesh, after: &SurfaceMesh) -> Option<(f64, f64)> {
    // With no ends, every changed triangle is "away" from them.
    let [all, _] = changed_angles_near_deg(before, after, &[], 0.0);
    all
}

/// [`changed_angles_deg`] in two parts: the triangles the cut created or
/// changed that come within `radius` of one of the points `ends` (an
/// incision's entry and exit), and the others. Issue 11 asks for more of the
/// others (20° to 130°) than of the first (10°), where the boundary gives the
/// cutter little room.
pub fn changed_angles_near_deg(
    before: &SurfaceMesh,
    after: &SurfaceMesh,
    ends: &[DVec3],
    radius: f64,
) -> [Option<(f64, f64)>; 2] {
    let key = |m: &SurfaceMesh, f| {
        let mut c = m.face_positions(f).map(|p| p.to_array().map(f64::to_bits));
        c.sort_unstable();
        c
    };
    let old: std::collections::HashSet<[[u64; 3]; 3]> =
        before.faces().map(|f| key(before, f)).collect();
    let mut out = [(f64::INFINITY, f64::NEG_INFINITY); 2];
    for f in after.faces().filter(|&f| !old.contains(&key(after, f))) {
        let [a, b, c] = after.face_positions(f);
        let near = ends
            .iter()
            .any(|&e| (closest_point_on_triangle(e, a, b, c).0 - e).length() <= radius);
        let slot = &mut out[near as usize];
        for x in after.face_angles(f) {
            slot.0 = slot.0.min(x);
            slot.1 = slot.1.max(x);
        }
    }
    out.map(|(lo, hi)| (lo <= hi).then(|| (lo.to_degrees(), hi.to_degrees())))
}

/// The smallest triangle angle of `mesh`, in degrees (∞ for an empty mesh):
/// [`quality`]'s `min_angle_deg` at a third of the cost, one angle per
/// triangle (the one opposite its shortest edge), for figures reported every
/// frame.
pub fn smallest_angle_deg(mesh: &SurfaceMesh) -> f64 {
    mesh.faces()
        .map(|f| face_smallest_angle(mesh, f))
        .fold(f64::INFINITY, f64::min)
        .to_degrees()
}

/// The smallest angle of triangle `f`, in radians: the one opposite its
/// shortest edge.
pub fn face_smallest_angle(mesh: &SurfaceMesh, f: crate::mesh::FaceId) -> f64 {
    let [a, b, c] = mesh.face_positions(f);
    let (ab, bc, ca) = (
        a.distance_squared(b),
        b.distance_squared(c),
        c.distance_squared(a),
    );
    if ab <= bc && ab <= ca {
        crate::geom::angle_at(c, a, b)
    } else if bc <= ca {
        crate::geom::angle_at(a, b, c)
    } else {
        crate::geom::angle_at(b, c, a)
    }
}

/// The mean length h̄ of the live edges: the paper's unit for `eps_edge`,
/// `eps_entry` and `eps_exit` (§5.4).
pub fn mean_edge_length(mesh: &SurfaceMesh) -> f64 {
    let n = mesh.edge_count();
    if n == 0 {
        return 0.0;
    }
    mesh.edges().map(|e| mesh.edge_length(e)).sum::<f64>() / n as f64
}

/// Each live triangle's smallest and largest angle, in degrees.
pub fn triangle_extreme_angles(mesh: &SurfaceMesh) -> Vec<(f64, f64)> {
    mesh.faces()
        .map(|f| {
            let a = mesh.face_angles(f);
            (
                a.iter().copied().fold(f64::INFINITY, f64::min).to_degrees(),
                a.iter().copied().fold(0.0, f64::max).to_degrees(),
            )
        })
        .collect()
}

/// Histograms of the per-triangle smallest and largest angles over
/// [0°, 180°], in bins of equal width (Figure 5.17).
#[derive(Clone, Debug, PartialEq)]
pub struct AngleHistogram {
    /// The width of a bin in degrees.
    pub bin_width_deg: f64,
    /// Triangles whose smallest angle falls in each bin.
    pub min_angle: Vec<usize>,
    /// Triangles whose largest angle falls in each bin.
    pub max_angle: Vec<usize>,
}

impl AngleHistogram {
    /// The histograms of `mesh` with `bins` bins over [0°, 180°].
    pub fn of(mesh: &SurfaceMesh, bins: usize) -> Self {
        let bins = bins.max(1);
        let width = 180.0 / bins as f64;
        let mut out = Self {
            bin_width_deg: width,
            min_angle: vec![0; bins],
            max_angle: vec![0; bins],
        };
        let bin = |deg: f64| ((deg / width) as usize).min(bins - 1);
        for (lo, hi) in triangle_extreme_angles(mesh) {
            out.min_angle[bin(lo)] += 1;
            out.max_angle[bin(hi)] += 1;
        }
        out
    }
}

/// The distance from `p` to the polyline `line` (a single point counts as a
/// polyline of one point).
pub fn point_polyline_distance(p: DVec3, line: &[DVec3]) -> f64 {
    match line {
        [] => f64::INFINITY,
        [q] => (p - *q).length(),
        _ => line
            .windows(2)
            .map(|w| point_segment_distance(p, w[0], w[1]).0)
            .fold(f64::INFINITY, f64::min),
    }
}

/// The directed Hausdorff distance `sup_{p ∈ a} d(p, b)` between polylines,
/// sampled: every segment of `a` is sampled at `samples_per_segment + 1`
/// evenly spaced points, each measured exactly against `b`.
pub fn directed_hausdorff(a: &[DVec3], b: &[DVec3], samples_per_segment: usize) -> f64 {
    let k = samples_per_segment.max(1);
    let mut worst: f64 = 0.0;
    if a.len() == 1 {
        return point_polyline_distance(a[0], b);
    }
    for w in a.windows(2) {
        for i in 0..=k {
            let p = w[0].lerp(w[1], i as f64 / k as f64);
            worst = worst.max(point_polyline_distance(p, b));
        }
    }
    worst
}

/// The (symmetric) Hausdorff distance between polylines `a` and `b`, sampled
/// with 32 points per segment (see [`directed_hausdorff`]). Exact at the
/// polylines' vertices; between samples it may under-estimate by at most half
/// a sample spacing.
pub fn hausdorff_polylines(a: &[DVec3], b: &[DVec3]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return if a.is_empty() && b.is_empty() {
            0.0
        } else {
            f64::INFINITY
        };
    }
    directed_hausdorff(a, b, 32).max(directed_hausdorff(b, a, 32))
}

/// How far the surface `cut` strays from the surface `original`: the largest
/// distance from a sample of `cut` (each vertex, edge midpoint and triangle
/// centroid) to the nearest triangle of `original`. A one-sided Hausdorff
/// distance, exact at the samples. Flips and node moves on a curved surface
/// change its shape (§5.3.1); this measures by how much.
pub fn max_surface_deviation(original: &SurfaceMesh, cut: &SurfaceMesh) -> f64 {
    let bvh = original.face_bvh(0.0);
    let h = mean_edge_length(original).max(f64::MIN_POSITIVE);
    let distance = |p: DVec3| -> f64 {
        let mut r = h;
        loop {
            let mut best = f64::INFINITY;
            bvh.query(Aabb::around(&[p]).grown(r), |f| {
                let [a, b, c] = original.face_positions(super::FaceId(f));
                let (q, _) = closest_point_on_triangle(p, a, b, c);
                best = best.min((q - p).length());
            });
            if best <= r || r > 1e6 * h {
                return best;
            }
            r *= 2.0;
        }
    };
    let mut worst: f64 = 0.0;
    for v in cut.vertices() {
        worst = worst.max(distance(cut.position(v)));
    }
    for e in cut.edges() {
        let [a, b] = cut.edge_vertices(e);
        worst = worst.max(distance((cut.position(a) + cut.position(b)) * 0.5));
    }
    for f in cut.faces() {
        let [a, b, c] = cut.face_positions(f);
        worst = worst.max(distance((a + b + c) / 3.0));
    }
    worst
}

/// The local edge length of a mesh, for figures over *local* h (issue 28,
/// item 4: on a mesh whose triangles range tenfold in size, a distance of
/// h̄/2 is a fraction of an edge in one place and several edges in
/// another). At a point it is the mean length of the three edges of the
/// mesh's triangle nearest that point: on a uniform mesh, h̄ itself.
/// For measuring, not for a cutter's step.
pub struct LocalScale<'a> {
    mesh: &'a SurfaceMesh,
    bvh: crate::geom::bvh::Bvh,
    h: f64,
}

impl<'a> LocalScale<'a> {
    /// The local scale of `mesh` (usually the mesh before a cut).
    pub fn new(mesh: &'a SurfaceMesh) -> Self {
        Self {
            mesh,
            bvh: mesh.face_bvh(0.0),
            h: mean_edge_length(mesh).max(f64::MIN_POSITIVE),
        }
    }

    /// The triangle of the mesh nearest `p` and the distance to it.
    pub fn nearest_face(&self, p: DVec3) -> Option<(super::FaceId, f64)> {
        let mut r = self.h;
        loop {
            let mut best: Option<(super::FaceId, f64)> = None;
            self.bvh.query(Aabb::around(&[p]).grown(r), |f| {
                let f = super::FaceId(f);
                let [a, b, c] = self.mesh.face_positions(f);
                let d = (closest_point_on_triangle(p, a, b, c).0 - p).length();
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((f, d));
                }
            });
            if best.is_some_and(|(_, d)| d <= r) || r > 1e6 * self.h || !p.is_finite() {
                return best;
            }
            r *= 2.0;
        }
    }

    /// The local edge length at `p` (h̄ if the mesh has no triangle).
    pub fn at(&self, p: DVec3) -> f64 {
        self.nearest_face(p).map_or(self.h, |(f, _)| {
            let [a, b, c] = self.mesh.face_positions(f);
            ((a - b).length() + (b - c).length() + (c - a).length()) / 3.0
        })
    }

    /// Where the segment from `a` to `b` crosses the mesh's triangles (a
    /// blade's crossings with the surface), in no particular order.
    pub fn crossings(&self, a: DVec3, b: DVec3) -> Vec<DVec3> {
        let mut out = Vec::new();
        if !(a.is_finite() && b.is_finite()) {
            return out;
        }
        self.bvh.query(Aabb::around(&[a, b]), |f| {
            let [p, q, r] = self.mesh.face_positions(super::FaceId(f));
            if let Some(x) = segment_triangle(a, b, p, q, r) {
                out.push(x);
            }
        });
        out
    }

    /// The largest distance, over the local h there, from a point of `a` to
    /// the polylines `b` (each segment of `a` sampled as in
    /// [`directed_hausdorff`]); 0 if `a` is empty, infinite if `b` is.
    pub fn directed_over_local_h(&self, a: &[DVec3], b: &[Vec<DVec3>]) -> f64 {
        let to_b = |p: DVec3| {
            b.iter()
                .map(|l| point_polyline_distance(p, l))
                .fold(f64::INFINITY, f64::min)
                / self.at(p)
        };
        match a {
            [] => 0.0,
            [p] => to_b(*p),
            _ => a
                .windows(2)
                .flat_map(|w| (0..=8).map(move |i| w[0].lerp(w[1], i as f64 / 8.0)))
                .map(to_b)
                .fold(0.0, f64::max),
        }
    }
}

/// Where the segment `a`–`b` crosses the triangle `p q r`, if it does
/// (Möller–Trumbore; a segment in the triangle's plane does not cross it).
fn segment_triangle(a: DVec3, b: DVec3, p: DVec3, q: DVec3, r: DVec3) -> Option<DVec3> {
    let d = b - a;
    let (e1, e2) = (q - p, r - p);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() <= 1e-15 * d.length() * e1.length() * e2.length() {
        return None;
    }
    let tv = a - p;
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    ((0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && (0.0..=1.0).contains(&t))
        .then(|| a + d * t)
}
