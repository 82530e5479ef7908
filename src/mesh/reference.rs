//! The reference surface: the surface before cutting, which the surface
//! cutter keeps the cut mesh close to (our addition to §5.3.1, where flips
//! and node removals on a curved surface change its shape), and where the
//! plugin finds, for a point of the cut mesh, the original triangle whose
//! vertex attributes it takes (the reference mapping of §5.5).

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

/// The surface before cutting, its triangles in a bounding-volume hierarchy:
/// the surface cutter skips flips that would move the mesh farther than
/// `flip_deviation` from it (and farther than it already is), and the plugin
/// takes vertex attributes from its nearest triangle. Its triangles are
/// numbered as the faces of the mesh it was made from, in handle order (for
/// a mesh just built from a soup: the soup's triangles).
#[derive(Debug)]
pub struct ReferenceSurface {
    triangles: Vec<[DVec3; 3]>,
    bvh: Bvh,
    h: f64,
    recent: Recent,
}

/// How many of the triangles that answered the latest questions are kept.
const RECENT: usize = 8;

/// The triangles that answered the latest questions, most recent first
/// (`u32::MAX` for none yet): a step asks about points near the active
/// node, so the triangle nearest one point is usually near the next, and is
/// tried before the hierarchy is searched. The answers do not depend on it
/// (a question the recent triangles settle is settled the same way by the
/// search); atomics (relaxed) let cutters on several threads share it.
#[derive(Debug)]
struct Recent([std::sync::atomic::AtomicU32; RECENT]);

impl Recent {
    fn new() -> Self {
        Self([const { std::sync::atomic::AtomicU32::new(u32::MAX) }; RECENT])
    }

    fn get(&self, k: usize) -> u32 {
        self.0[k].load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Puts `t` first (moving the others down, the last dropped).
    fn note(&self, t: u32) {
        if self.get(0) == t {
            return;
        }
        let mut carry = t;
        for slot in &self.0 {
            let old = slot.swap(carry, std::sync::atomic::Ordering::Relaxed);
            if old == t {
                return;
            }
            carry = old;
        }
    }
}

impl ReferenceSurface {
    /// The reference surface of `mesh`, whose mean edge length is `h` (the
    /// searches start at a few hundredths of it).
    pub fn new(mesh: &SurfaceMesh, h: f64) -> Self {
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
            recent: Recent::new(),
        }
    }

    /// The distance from `p` to triangle `t`.
    fn to_triangle(&self, t: u32, p: DVec3) -> f64 {
        let [a, b, c] = self.triangles[t as usize];
        (geom::closest_point_on_triangle(p, a, b, c).0 - p).length()
    }

    /// The first search radius for `p`: a few hundredths of h̄, or less
    /// when the most recent triangle lies nearer (the nearest triangle is
    /// then within that radius, and the smaller box holds fewer triangles).
    fn first_radius(&self, p: DVec3) -> f64 {
        let start = SEARCH_START * self.h;
        match self.recent.get(0) {
            u32::MAX => start,
            t => self.to_triangle(t, p).min(start),
        }
    }

    /// The distance from `p` to the surface.
    pub fn distance(&self, p: DVec3) -> f64 {
        let mut r = self.first_radius(p);
        loop {
            let mut best = (f64::INFINITY, u32::MAX);
            self.bvh.query(Aabb::around(&[p]).grown(r), |i| {
                let d = self.to_triangle(i, p);
                if d < best.0 {
                    best = (d, i);
                }
            });
            if best.0 <= r || r > 1e3 * self.h {
                if best.1 != u32::MAX {
                    self.recent.note(best.1);
                }
                return best.0;
            }
            r *= 4.0;
        }
    }

    /// Whether some point of the surface lies within `limit` of `p`
    /// (`distance(p) <= limit`, found sooner: the recent triangles are tried
    /// first, and the search stops at the first such triangle).
    pub fn within(&self, p: DVec3, limit: f64) -> bool {
        for k in 0..RECENT {
            let t = self.recent.get(k);
            if t == u32::MAX {
                break;
            }
            // The triangle's box grown by `limit` first: most are rejected
            // there.
            let box_ = Aabb::around(&self.triangles[t as usize]).grown(limit);
            if box_.overlaps(Aabb::around(&[p])) && self.to_triangle(t, p) <= limit {
                self.recent.note(t);
                return true;
            }
        }
        let mut found = u32::MAX;
        self.bvh.any(Aabb::around(&[p]).grown(limit), |i| {
            let near = self.to_triangle(i, p) <= limit;
            if near {
                found = i;
            }
            near
        });
        if found != u32::MAX {
            self.recent.note(found);
        }
        found != u32::MAX
    }

    /// The point of the surface nearest `p`.
    pub fn closest_point(&self, p: DVec3) -> DVec3 {
        self.closest(p).point
    }

    /// The triangle nearest `p`, the point of it nearest `p` and that
    /// point's barycentric coordinates in it (the first of equally near
    /// triangles, in the hierarchy's order).
    pub fn closest(&self, p: DVec3) -> Closest {
        let mut r = self.first_radius(p);
        loop {
            let mut best = Closest {
                triangle: usize::MAX,
                point: p,
                barycentric: [1.0, 0.0, 0.0],
                distance: f64::INFINITY,
            };
            self.bvh.query(Aabb::around(&[p]).grown(r), |i| {
                let [a, b, c] = self.triangles[i as usize];
                let (q, w) = geom::closest_point_on_triangle(p, a, b, c);
                let d = (q - p).length();
                if d < best.distance {
                    best = Closest {
                        triangle: i as usize,
                        point: q,
                        barycentric: w,
                        distance: d,
                    };
                }
            });
            if best.distance <= r || r > 1e3 * self.h {
                if best.triangle != usize::MAX {
                    self.recent.note(best.triangle as u32);
                }
                return best;
            }
            r *= 4.0;
        }
    }

    /// The triangles nearest `p` (within a millionth of h̄ of the nearest),
    /// for [`ReferenceSurface::toward`]: found once for a point that several
    /// faces ask about.
    pub fn nearest(&self, p: DVec3) -> Nearest {
        let tie = 1e-6 * self.h;
        let mut r = SEARCH_START * self.h;
        let mut near: Vec<(f64, u32)> = Vec::new();
        loop {
            near.clear();
            self.bvh.query(Aabb::around(&[p]).grown(r), |i| {
                near.push((self.to_triangle(i, p), i));
            });
            let nearest = near.iter().map(|n| n.0).fold(f64::INFINITY, f64::min);
            // Every triangle within `tie` of the nearest is in the box.
            if nearest + tie <= r || r > 1e3 * self.h {
                near.retain(|n| n.0 <= nearest + tie);
                return Nearest::new(p, near.into_iter().map(|n| n.1));
            }
            r *= 4.0;
        }
    }

    /// Of the triangles `near` (those nearest a point `p`), the one nearest
    /// `toward` (the first in the search's order of equally near ones), with
    /// the point of it nearest `p`: for a point on an edge or at a vertex of
    /// the surface, the triangle on the side of `toward`
    /// ([`Closest::triangle`] is `usize::MAX` when there is none).
    pub fn toward(&self, near: &Nearest, toward: DVec3) -> Closest {
        let mut best: Option<(f64, u32)> = None;
        let single = near.len() == 1;
        for i in near.triangles() {
            let side = if single {
                0.0
            } else {
                self.to_triangle(i, toward)
            };
            if best.is_none_or(|(s, _)| side < s) {
                best = Some((side, i));
            }
        }
        let p = near.p;
        let Some((_, i)) = best else {
            return Closest {
                triangle: usize::MAX,
                point: p,
                barycentric: [1.0, 0.0, 0.0],
                distance: f64::INFINITY,
            };
        };
        let [a, b, c] = self.triangles[i as usize];
        let (point, barycentric) = geom::closest_point_on_triangle(p, a, b, c);
        Closest {
            triangle: i as usize,
            point,
            barycentric,
            distance: (point - p).length(),
        }
    }

    /// The local edge length at `p`: the mean length of the three edges of
    /// the triangle nearest `p` (`None` without triangles). On a uniform
    /// mesh it is about h̄; the scale-independent thresholds of the cutters
    /// are fractions of it.
    pub fn local_h(&self, p: DVec3) -> Option<f64> {
        let c = self.closest(p);
        (c.triangle != usize::MAX).then(|| {
            let [a, b, c] = self.triangles[c.triangle];
            ((a - b).length() + (b - c).length() + (c - a).length()) / 3.0
        })
    }

    /// How far from `from` the segment `from`–`to` first crosses the
    /// surface, past `skip` (`None` if it does not): how thick the body is
    /// along a ray into it from a point on its skin (the skin around that
    /// point lies within `skip`).
    pub fn first_crossing(&self, from: DVec3, to: DVec3, skip: f64) -> Option<f64> {
        let length = (to - from).length();
        let mut first: Option<f64> = None;
        self.bvh.query(Aabb::around(&[from, to]), |i| {
            let [a, b, c] = self.triangles[i as usize];
            if let Some(hit) = geom::segment_triangle_intersection(from, to, a, b, c) {
                let d = hit.t * length;
                if d > skip && first.is_none_or(|f| d < f) {
                    first = Some(d);
                }
            }
        });
        first
    }

    /// Triangle `t` (its corners).
    pub fn triangle(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t]
    }

    /// How many triangles it has.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether it has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Whether flipping `e` keeps the mesh near the surface: the new
    /// diagonal's midpoint is within `limit` of it, or no farther than the
    /// old diagonal's, or the flip moves the mesh by no more than `limit`
    /// (its two diagonals pass within `limit` of each other). The last
    /// matters where one of the quad's triangles is going flat with a corner
    /// near the edge: both pairs of triangles then cover nearly the same
    /// surface, however far the new diagonal's middle lies from the surface
    /// before cutting, and the flip is what keeps the triangle from going
    /// flat.
    pub fn flip_keeps_shape(&self, mesh: &SurfaceMesh, e: EdgeId, limit: f64) -> bool {
        let Some([a, b, c, d]) = mesh.edge_quad(e) else {
            return true;
        };
        let new = (c + d) * 0.5;
        // (The diagonals' distance is plain arithmetic; the other two ask
        // the surface, the second twice.)
        self.within(new, limit)
            || crate::geom::closest_points_segments(a, b, c, d).distance <= limit
            || self.distance(new) <= self.distance((a + b) * 0.5)
    }
}

/// The triangles nearest a point, as [`ReferenceSurface::nearest`] found
/// them.
#[derive(Clone, Debug)]
pub struct Nearest {
    p: DVec3,
    /// The first [`NEAR_INLINE`] triangles, in the search's order.
    first: [u32; NEAR_INLINE],
    /// How many of `first` are used.
    count: u8,
    /// Any more (empty, so never allocated, for a point inside a triangle,
    /// on an edge, or at a vertex of up to `NEAR_INLINE` triangles): a memo
    /// of many points is dropped without a free per point.
    more: Vec<u32>,
}

/// How many nearest triangles a [`Nearest`] holds without a heap
/// allocation.
const NEAR_INLINE: usize = 6;

impl Nearest {
    fn new(p: DVec3, triangles: impl IntoIterator<Item = u32>) -> Self {
        let mut n = Nearest {
            p,
            first: [u32::MAX; NEAR_INLINE],
            count: 0,
            more: Vec::new(),
        };
        for t in triangles {
            if (n.count as usize) < NEAR_INLINE {
                n.first[n.count as usize] = t;
                n.count += 1;
            } else {
                n.more.push(t);
            }
        }
        n
    }

    /// How many triangles are nearest.
    pub fn len(&self) -> usize {
        self.count as usize + self.more.len()
    }

    /// Whether no triangle is (an empty surface).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The nearest triangles, in the search's order.
    pub fn triangles(&self) -> impl Iterator<Item = u32> + '_ {
        self.first[..self.count as usize]
            .iter()
            .chain(&self.more)
            .copied()
    }
}

/// What [`ReferenceSurface::closest`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// The triangle's number (`usize::MAX` for an empty surface).
    pub triangle: usize,
    /// The point of it nearest the point asked about.
    pub point: DVec3,
    /// The point's barycentric coordinates in the triangle (they sum to 1).
    pub barycentric: [f64; 3],
    /// Its distance from the point asked about.
    pub distance: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::{bell, folded_sheet};

    /// The answers over every triangle, with no hierarchy and no recent
    /// triangles: (distance, first nearest triangle in the numbering).
    fn brute(s: &ReferenceSurface, p: DVec3) -> f64 {
        (0..s.len() as u32)
            .map(|t| s.to_triangle(t, p))
            .fold(f64::INFINITY, f64::min)
    }

    /// A point at the centre of a fan of ten triangles is nearest all ten
    /// (four more than are held inline), in the search's order; a point
    /// inside one triangle is nearest that one, with nothing on the heap.
    #[test]
    fn the_nearest_triangles_of_a_vertex_of_many_are_all_kept() {
        use crate::mesh::SurfaceMesh;
        let k = 10;
        let mut positions = vec![DVec3::ZERO];
        for i in 0..k {
            let a = std::f64::consts::TAU * i as f64 / k as f64;
            positions.push(DVec3::new(a.cos(), a.sin(), 0.0));
        }
        let triangles: Vec<[u32; 3]> = (0..k as u32)
            .map(|i| [0, 1 + i, 1 + (i + 1) % k as u32])
            .collect();
        let soup = crate::mesh::build::TriangleSoup {
            positions,
            triangles,
            corner_uvs: None,
        };
        let mesh = SurfaceMesh::from_soup(&soup, Default::default()).unwrap();
        let s = ReferenceSurface::new(&mesh, 1.0);
        let centre = s.nearest(DVec3::ZERO);
        assert_eq!(centre.len(), k);
        let mut all: Vec<u32> = centre.triangles().collect();
        all.sort_unstable();
        assert_eq!(all, (0..k as u32).collect::<Vec<_>>());
        // Toward each triangle's centroid, that triangle.
        for t in 0..k {
            let [a, b, c] = s.triangle(t);
            assert_eq!(s.toward(&centre, (a + b + c) / 3.0).triangle, t);
        }
        let [a, b, c] = s.triangle(3);
        let inside = s.nearest((a + b + c) / 3.0);
        assert_eq!(inside.triangles().collect::<Vec<_>>(), vec![3]);
        assert_eq!(inside.more.capacity(), 0);
    }

    /// A quad with one triangle gone flat (its corner c all but on the
    /// edge a–b), tilted away from the surface: the new diagonal's middle
    /// lies far off the surface, the old one's on it, yet the two pairs of
    /// triangles cover the same surface, so the flip keeps its shape. Lift
    /// c off the edge and the flip is refused again.
    #[test]
    fn a_flip_in_a_quad_gone_flat_keeps_the_shape() {
        use crate::mesh::SurfaceMesh;
        let reference = ReferenceSurface::new(&crate::mesh::generate::grid(4, 4), 1.0);
        let quad = |c: DVec3| {
            let soup = crate::mesh::build::TriangleSoup {
                positions: vec![
                    DVec3::new(1.0, 2.0, 0.0),
                    DVec3::new(3.0, 2.0, 0.0),
                    c,
                    DVec3::new(2.0, 1.0, 0.5),
                ],
                triangles: vec![[0, 1, 2], [1, 0, 3]],
                corner_uvs: None,
            };
            let mesh = SurfaceMesh::from_soup(&soup, Default::default()).unwrap();
            let e = mesh.edges().find(|&e| !mesh.is_boundary_edge(e)).unwrap();
            reference.flip_keeps_shape(&mesh, e, 0.1)
        };
        assert!(quad(DVec3::new(2.0, 2.001, 0.0)));
        assert!(!quad(DVec3::new(2.0, 2.5, 0.0)));
    }

    /// Points near and far, in an order that jumps about (so the recent
    /// triangles are sometimes near the next point and sometimes not): on a
    /// bell, and on a folded sheet whose two legs lie close together (the
    /// triangle nearest the last point is then often on the other leg).
    #[test]
    fn the_recent_triangles_never_change_an_answer() {
        for mesh in [bell(9), folded_sheet(24, 6)] {
            let h = crate::mesh::metrics::mean_edge_length(&mesh);
            let s = ReferenceSurface::new(&mesh, h);
            let faces: Vec<[DVec3; 3]> = (0..s.len()).map(|t| s.triangle(t)).collect();
            let mut seed = 7u64;
            let mut next = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64
            };
            for k in 0..400 {
                let [a, b, c] = faces[(next() * faces.len() as f64) as usize % faces.len()];
                let n = (b - a).cross(c - a).normalize();
                // Off the surface by up to h̄ (a few far, most within 0.1 h̄),
                // beside the last point every other time.
                let off = if k % 7 == 0 { next() } else { 0.1 * next() } * h;
                let p = (a + b + c) / 3.0 + n * (off * if k % 2 == 0 { 1.0 } else { -1.0 });
                let want = brute(&s, p);
                assert_eq!(s.distance(p), want, "distance at {p}");
                let got = s.closest(p);
                assert_eq!(got.distance, want, "closest at {p}");
                assert_eq!(s.to_triangle(got.triangle as u32, p), want);
                for limit in [0.5 * want, want, 1.5 * want + 1e-12] {
                    assert_eq!(s.within(p, limit), want <= limit, "within {limit} at {p}");
                }
            }
        }
    }

    /// The cutters' local h is the figures' local h
    /// ([`crate::mesh::metrics::LocalScale`]), and on a body twice as dense on
    /// the head as round the neck it follows the triangles' size, where h̄
    /// is one number for all.
    #[test]
    fn the_local_edge_length_is_the_nearest_triangle_s() {
        let mesh = crate::mesh::generate::from_spec("body:24").unwrap();
        let h = crate::mesh::metrics::mean_edge_length(&mesh);
        let s = ReferenceSurface::new(&mesh, h);
        let figures = crate::mesh::metrics::LocalScale::new(&mesh);
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for (k, v) in mesh.vertices().enumerate().filter(|(k, _)| k % 7 == 0) {
            let p = mesh.position(v) + DVec3::new(0.01, -0.02, 0.015) * (k % 3 + 1) as f64 * h;
            let l = s.local_h(p).unwrap();
            assert!(
                (l - figures.at(p)).abs() <= 1e-12 * l,
                "at {p}: {l} and {}",
                figures.at(p)
            );
            (lo, hi) = (lo.min(l), hi.max(l));
        }
        assert!(hi > 2.0 * lo, "local h from {lo} to {hi}, h̄ {h}");
        let empty = ReferenceSurface::new(&SurfaceMesh::default(), 1.0);
        assert_eq!(empty.local_h(DVec3::ZERO), None);
    }
}
