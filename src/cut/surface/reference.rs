//! The reference surface: the surface before cutting, which the surface
//! cutter keeps the cut mesh close to (our addition to §5.3.1, where flips
//! and node removals on a curved surface change its shape).

use crate::geom::{
    self,
    bvh::{Aabb, Bvh},
};
use crate::mesh::{EdgeId, SurfaceMesh};
use glam::DVec3;

/// The first search radius around a point, as a fraction of h̄: the points
/// asked about (chord midpoints, centroids, relaxed nodes) lie within a few
/// hundredths of h̄ of the surface, and a small box holds few triangles; the
/// box grows fourfold until the nearest point found lies inside it.
const SEARCH_START: f64 = 0.06;

/// The surface before cutting, for keeping the cut mesh close to it: flips
/// that would move the mesh farther than `flip_deviation` from it (and
/// farther than it already is) are skipped.
#[derive(Debug)]
pub(super) struct ReferenceSurface {
    triangles: Vec<[DVec3; 3]>,
    bvh: Bvh,
    h: f64,
}

impl ReferenceSurface {
    pub(super) fn new(mesh: &SurfaceMesh, h: f64) -> Self {
        let triangles: Vec<[DVec3; 3]> = mesh.faces().map(|f| mesh.face_positions(f)).collect();
        let items: Vec<(u32, Aabb)> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| (i as u32, Aabb::around(t)))
            .collect();
        Self {
            bvh: Bvh::build(0.0, &items),
            triangles,
            h: h.max(f64::MIN_POSITIVE),
        }
    }

    /// The distance from `p` to the surface.
    pub(super) fn distance(&self, p: DVec3) -> f64 {
        let mut r = SEARCH_START * self.h;
        loop {
            let mut best = f64::INFINITY;
            self.bvh.query(Aabb::around(&[p]).grown(r), |i| {
                let [a, b, c] = self.triangles[i as usize];
                best = best.min((geom::closest_point_on_triangle(p, a, b, c).0 - p).length());
            });
            if best <= r || r > 1e3 * self.h {
                return best;
            }
            r *= 4.0;
        }
    }

    /// The point of the surface nearest `p`.
    pub(super) fn closest_point(&self, p: DVec3) -> DVec3 {
        let mut r = SEARCH_START * self.h;
        loop {
            let mut best = (f64::INFINITY, p);
            self.bvh.query(Aabb::around(&[p]).grown(r), |i| {
                let [a, b, c] = self.triangles[i as usize];
                let q = geom::closest_point_on_triangle(p, a, b, c).0;
                let d = (q - p).length();
                if d < best.0 {
                    best = (d, q);
                }
            });
            if best.0 <= r || r > 1e3 * self.h {
                return best.1;
            }
            r *= 4.0;
        }
    }

    /// Whether flipping `e` keeps the mesh near the surface: the new
    /// diagonal's midpoint is within `limit` of it, or no farther than the
    /// old diagonal's.
    pub(super) fn flip_keeps_shape(&self, mesh: &SurfaceMesh, e: EdgeId, limit: f64) -> bool {
        if mesh.is_boundary_edge(e) {
            return true;
        }
        let h = e.halfedge();
        let t = h.twin();
        let a = mesh.position(mesh.origin(h));
        let b = mesh.position(mesh.target(h));
        let c = mesh.position(mesh.origin(mesh.prev(h)));
        let d = mesh.position(mesh.origin(mesh.prev(t)));
        let new = self.distance((c + d) * 0.5);
        new <= limit || new <= self.distance((a + b) * 0.5)
    }
}
