//! A check of the walls beside [`SurfaceMesh::validate`]: the skin and its
//! walls are one manifold surface that closes every cut, closed where the
//! skin was, no wall triangle crosses the skin or another wall (but where
//! the cut left the skin folded), and how well the walls are shaped.

use super::WoundWalls;
use crate::geom;
use crate::geom::bvh::{Aabb, Bvh};
use crate::geom::segment_triangle_intersection;
use crate::mesh::{BuildOptions, SurfaceMesh, TriangleSoup, VertexId};
use glam::DVec3;
use rustc_hash::FxHashSet as HashSet;

/// What [`WoundWalls::check`] found wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WallDefect {
    /// Skin and walls together are not an oriented manifold surface.
    #[error("skin and walls are not one manifold surface: {0}")]
    NotManifold(String),
    /// A side of an incision has no wall against it.
    #[error("the cut edge from {0:?} to {1:?} has no wall against it")]
    OpenCut(VertexId, VertexId),
    /// The skin was closed (its only boundary is its incisions) but skin and
    /// walls are not.
    #[error("the skin was closed, but skin and walls have {0} boundary edges")]
    NotClosed(usize),
    /// A wall triangle crosses the skin or another wall triangle.
    #[error("wall triangle {wall} crosses {what} triangle {other} of the closed surface")]
    Crossing {
        /// The wall triangle (in [`WoundWalls::triangles`] order).
        wall: usize,
        /// The triangle it crosses, in [`WoundWalls::closed_soup`] order.
        other: usize,
        /// `"skin"` or `"wall"`.
        what: &'static str,
    },
}

impl WoundWalls {
    /// Checks the walls against the mesh they were built from, drawn with
    /// the sides parted by `opening` (the opening they were built with).
    /// Where the sides are not parted, the walls of the two sides of an
    /// incision lie on one another, as the sides themselves do: the walls
    /// under the same slit points touching is not counted as a crossing.
    ///
    /// Costs a pass over the skin's triangles and a tree over the walls'.
    pub fn check(&self, mesh: &SurfaceMesh, opening: f64) -> Result<WallReport, WallDefect> {
        let mut report = WallReport::default();
        let (positions, triangles) = self.closed_soup(mesh, opening);
        let merged = closed_surface(positions.clone(), triangles.clone())
            .map_err(|e| WallDefect::NotManifold(e.to_string()))?;
        merged
            .validate()
            .map_err(|e| WallDefect::NotManifold(e.to_string()))?;

        // Directed edges of the soup: each cut side (a boundary half-edge of
        // the skin, a → b) must be an edge of a wall triangle.
        let directed: HashSet<(u32, u32)> = triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .collect();
        let mut index = vec![u32::MAX; mesh.vertex_capacity()];
        for (i, v) in mesh.vertices().enumerate() {
            index[v.index()] = i as u32;
        }
        let mut skin_closed = true;
        for e in mesh.edges() {
            let Some(h) = e.halfedges().into_iter().find(|&h| mesh.face(h).is_none()) else {
                continue;
            };
            if !mesh.is_cut_edge(e) {
                skin_closed = false;
                continue;
            }
            let (a, b) = (mesh.origin(h), mesh.target(h));
            if !directed.contains(&(index[a.index()], index[b.index()])) {
                return Err(WallDefect::OpenCut(a, b));
            }
        }
        if skin_closed && !merged.is_closed() {
            let open = merged
                .edges()
                .filter(|&e| merged.is_boundary_edge(e))
                .count();
            return Err(WallDefect::NotClosed(open));
        }

        // Crossings: a tree over the wall triangles, asked by every triangle
        // of the closed surface.
        let skin_count = mesh.face_count();
        let boxes: Vec<(u32, Aabb)> = triangles[skin_count..]
            .iter()
            .enumerate()
            .map(|(i, t)| (i as u32, Aabb::around(&t.map(|k| positions[k as usize]))))
            .collect();
        let tree = Bvh::build(0.0, &boxes);
        let sides = super::Sides::of(mesh);
        // Corner numbers for the crossing test: the copies of a slit point
        // are one corner where the sides are not parted.
        let live: Vec<VertexId> = mesh.vertices().collect();
        let base = positions.len() as u32;
        let ident: Vec<u32> = (0..positions.len())
            .map(|i| match live.get(i) {
                Some(&v) => match sides.corner_id(v, opening, base) {
                    k if k >= base => k,
                    _ => i as u32,
                },
                None => i as u32,
            })
            .collect();
        for (j, t) in triangles.iter().enumerate() {
            let tj = t.map(|k| positions[k as usize]);
            let mut found = None;
            tree.query(Aabb::around(&tj), |i| {
                let wall = i as usize;
                let i_soup = skin_count + wall;
                // Each pair of walls once.
                if found.is_some()
                    || (j >= skin_count
                        && (j <= i_soup || self.twins(wall, j - skin_count, &sides)))
                {
                    return;
                }
                if crosses(triangles[i_soup], *t, &positions, &ident) {
                    found = Some(wall);
                }
            });
            if let Some(wall) = found {
                let columns = self.faces[wall].map(|c| c.column);
                if columns.iter().any(|&v| folded(mesh, v)) {
                    report.crossings_at_folds += 1;
                    continue;
                }
                return Err(WallDefect::Crossing {
                    wall,
                    other: j,
                    what: if j < skin_count { "skin" } else { "wall" },
                });
            }
        }

        // Shape: each wall triangle against the skin it hangs from.
        for (t, corners) in self.faces.iter().enumerate() {
            let [a, b, c] = corners.map(|k| self.positions[k.node as usize]);
            let angle = geom::triangle_angles(a, b, c)
                .into_iter()
                .fold(f64::INFINITY, f64::min)
                .to_degrees();
            report.smallest_angle_deg = report.smallest_angle_deg.min(angle);
            let mut floor = corners
                .iter()
                .map(|k| fan_smallest_angle_deg(mesh, k.column))
                .fold(WALL_ANGLE_DEG, f64::min);
            if corners.iter().any(|k| self.thin[k.node as usize]) {
                // As shallow as the body (or the skin beside the cut)
                // leaves room for: no bound.
                floor = 0.0;
            }
            if t >= self.cap_start {
                // A cap has the shape of the hole the cuts opened, seen
                // from its slit points at the skin, bent by the floor
                // following the skin's normal: half that.
                let [a, b, c] = corners.map(|k| mesh.position(k.column));
                let hole = geom::triangle_angles(a, b, c)
                    .into_iter()
                    .fold(f64::INFINITY, f64::min)
                    .to_degrees();
                floor = 0.5 * floor.min(hole);
            }
            if angle < floor {
                report.slivers += 1;
                report.first_sliver.get_or_insert((t, angle, floor));
            }
        }
        Ok(report)
    }
}

/// [`WoundWalls::closed_soup`]'s positions and triangles as one kernel
/// mesh, each vertex its own (copies of a slit point stay apart).
pub fn closed_surface(
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
) -> Result<SurfaceMesh, crate::mesh::MeshError> {
    SurfaceMesh::from_soup(
        &TriangleSoup {
            positions,
            triangles,
            corner_uvs: None,
        },
        BuildOptions {
            weld_by_position: false,
        },
    )
}

/// The smallest angle the walls keep (degrees), where the skin they hang
/// from keeps it too ([`WallReport::slivers`]).
pub const WALL_ANGLE_DEG: f64 = 10.0;

/// What [`WoundWalls::check`] measured of walls that passed.
#[derive(Clone, Debug, PartialEq)]
pub struct WallReport {
    /// The smallest angle of any wall triangle, in degrees (180 without
    /// walls).
    pub smallest_angle_deg: f64,
    /// Wall triangles whose smallest angle is under [`WALL_ANGLE_DEG`] and
    /// under every angle of the skin at the side vertices they hang from
    /// (a sliver the cut itself did not make there; for a cap, half of that
    /// and of the angles of the hole it closes; where the body's thickness or a
    /// crossing at full depth cut the walls short, they are as shallow as
    /// the room there, unbounded).
    pub slivers: usize,
    /// The first of them: its number, its smallest angle and the floor it
    /// broke.
    pub first_sliver: Option<(usize, f64, f64)>,
    /// Crossings of a wall triangle with the skin or another wall where the
    /// cut left the skin at a side vertex it hangs from spoiled (two
    /// triangles of its fan facing more than 90° apart, or one outside the
    /// cutter's per-step bound of 5°–170°): no wall hangs cleanly from such
    /// a fan. Counted, not failed.
    pub crossings_at_folds: usize,
}

impl Default for WallReport {
    fn default() -> Self {
        Self {
            smallest_angle_deg: 180.0,
            slivers: 0,
            first_sliver: None,
            crossings_at_folds: 0,
        }
    }
}

/// The smallest angle of the triangles round `v`, in degrees.
fn fan_smallest_angle_deg(mesh: &SurfaceMesh, v: VertexId) -> f64 {
    mesh.outgoing(v)
        .filter_map(|h| mesh.face(h))
        .map(|f| {
            let [a, b, c] = mesh.face_positions(f);
            geom::triangle_angles(a, b, c)
                .into_iter()
                .fold(f64::INFINITY, f64::min)
                .to_degrees()
        })
        .fold(180.0, f64::min)
}

/// Whether the cut left the skin round side vertex `v` spoiled for walls:
/// two triangles of its fan facing more than 90° apart (a crease), or one
/// outside the cutter's per-step bound of 5°–170° (a sliver, a node lying
/// on an edge of another incision). No wall hangs cleanly from such a fan.
pub(super) fn folded(mesh: &SurfaceMesh, v: VertexId) -> bool {
    let mut normals: Vec<DVec3> = Vec::new();
    for h in mesh.outgoing(v) {
        let Some(f) = mesh.face(h) else { continue };
        let [a, b, c] = mesh.face_positions(f);
        let angles = geom::triangle_angles(a, b, c).map(f64::to_degrees);
        if angles
            .iter()
            .any(|&x| !(SPOILED_BELOW_DEG..=SPOILED_ABOVE_DEG).contains(&x))
        {
            return true;
        }
        normals.push((b - a).cross(c - a).normalize_or_zero());
    }
    normals
        .iter()
        .enumerate()
        .any(|(i, n)| normals[i + 1..].iter().any(|m| n.dot(*m) < 0.0))
}

/// The cutter's per-step bound on the angles it makes (issue 28): a fan
/// with a triangle outside it is taken as spoiled by the cut.
const SPOILED_BELOW_DEG: f64 = 5.0;
const SPOILED_ABOVE_DEG: f64 = 170.0;

/// Whether triangles `s` and `t` (indices into `positions`, numbered as
/// corners by `ident`) cross anywhere but at the corners they share.
fn crosses(s: [u32; 3], t: [u32; 3], positions: &[DVec3], ident: &[u32]) -> bool {
    let at = |x: [u32; 3]| x.map(|k| positions[k as usize]);
    let id = |x: [u32; 3]| x.map(|k| ident[k as usize]);
    triangles_cross(id(s), at(s), id(t), at(t))
}

/// Whether triangles with corner numbers `s` and `t` (equal numbers: a
/// shared corner) at positions `ps` and `pt` cross anywhere but at the
/// corners they share. Two that share an edge are taken as neighbours and
/// not tested; with one corner shared, the edges opposite it are tested
/// against the other triangle (where two triangles that share a corner
/// cross, the crossing runs from it to such an edge); with none, every
/// edge. A touch in the plane of both is not seen, nor a hit within a tenth
/// of the shortest edge of a shared corner.
pub(super) fn triangles_cross(s: [u32; 3], ps: [DVec3; 3], t: [u32; 3], pt: [DVec3; 3]) -> bool {
    // The corners the two share (no allocation: this is asked hundreds of
    // times a step).
    let mut shared = [u32::MAX; 3];
    let mut n_shared = 0;
    for &k in &s {
        if t.contains(&k) {
            shared[n_shared] = k;
            n_shared += 1;
        }
    }
    if n_shared >= 2 {
        return false;
    }
    let is_shared = |k: u32| shared[..n_shared].contains(&k);
    // Apart if one lies wholly on one side of the other's plane (a corner
    // the two share at one position may lie on it: they meet only there).
    let apart = |a: [u32; 3], pa: [DVec3; 3], b: [u32; 3], pb: [DVec3; 3]| {
        let n = (pa[1] - pa[0]).cross(pa[2] - pa[0]);
        let mut side = 0.0f64;
        for k in 0..3 {
            if is_shared(b[k]) && a.iter().zip(&pa).any(|(&i, &p)| i == b[k] && p == pb[k]) {
                continue;
            }
            let d = n.dot(pb[k] - pa[0]);
            if d == 0.0 || d * side < 0.0 {
                return false;
            }
            side = d;
        }
        true
    };
    if apart(s, ps, t, pt) || apart(t, pt, s, ps) {
        return false;
    }
    // A shared corner may be two copies of one slit point, a little apart
    // (sliding moves the copies alike, up to rounding): a hit that near
    // either is where the two meet.
    let shortest = [ps, pt]
        .iter()
        .flat_map(|p| (0..3).map(move |k| (p[k] - p[(k + 1) % 3]).length()))
        .fold(f64::INFINITY, f64::min);
    let near = (0.1 * shortest).max(1e-12).powi(2);
    let mut corners = [DVec3::ZERO; 2];
    let mut n_corners = 0;
    for &k in &shared[..n_shared] {
        for (ids, p) in [(s, ps), (t, pt)] {
            if let Some(i) = ids.iter().position(|&x| x == k) {
                corners[n_corners] = p[i];
                n_corners += 1;
            }
        }
    }
    let corners = &corners[..n_corners];
    let hits = |a: [u32; 3], pa: [DVec3; 3], [x, y, z]: [DVec3; 3]| {
        (0..3)
            .filter(|&k| !is_shared(a[k]) && !is_shared(a[(k + 1) % 3]))
            .any(|k| {
                segment_triangle_intersection(pa[k], pa[(k + 1) % 3], x, y, z).is_some_and(|hit| {
                    // A hit at a shared corner is where the two meet.
                    !corners
                        .iter()
                        .any(|&c| (hit.point - c).length_squared() < near)
                })
            })
    };
    hits(s, ps, pt) || hits(t, pt, ps)
}
