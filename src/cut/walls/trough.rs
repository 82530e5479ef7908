//! The trough: the wall triangles under the sides of the incisions.
//!
//! Each slit point but a tip gets a *floor node* at the wound depth below it
//! (along the surface's normal there, into the body), and each copy on a
//! side a *column* of nodes from itself down to that floor node, one per row.
//! Each cut edge `a → b` on a side is joined to the columns of its ends by a
//! strip of triangles, row by row; the strips of the two sides meet at the
//! floor nodes they share, so that an incision's walls are a V whose arms
//! are its sides:
//!
//! ```text
//!     side A   a1 ──── a2          side B   b1 ──── b2      (a_k, b_k: one
//!              │ \     │                    │     / │       slit point)
//!              │   \   │                    │   /   │
//!     floor    f1 ──── f2          floor    f1 ──── f2
//! ```
//!
//! At a tip the column is the tip itself: the strips of both sides close on
//! it. Where an incision meets the surface's boundary its slit point's
//! copies lie on that boundary, and the wall there ends open, as the
//! boundary does. A cut edge whose two ends are tips (a slit that has not
//! opened) needs no wall: its two sides are one edge of the closed surface.

use super::sides::{Sides, boundary_halfedges};
use super::{Corner, WallNode, WallParams};
use crate::mesh::reference::ReferenceSurface;
use crate::mesh::{HalfEdgeId, SurfaceMesh, VertexId};
use glam::DVec3;
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// A wall reaches at most this share of the body's thickness below it (the
/// distance along the normal to the skin on the far side), so that walls
/// hanging from opposite sides never meet.
pub(crate) const THICKNESS_SHARE: f64 = 0.45;

/// A row of the walls is at most this many times as deep as the shortest
/// cut edge at its slit point, and at least the longest over this, so that
/// wall triangles keep about 20° (atan 1/2.5 = 21.8°) where the cut made
/// short or long edges: the floor is raised or lowered there. Where a slit
/// point has both (a short edge next to a long one) and no depth does both,
/// the row is their geometric mean deep, which keeps the two triangles'
/// smallest angles equal.
pub(crate) const STEEPEST: f64 = 1.5;

/// Hits of the normal ray closer than this fraction of the local edge
/// length are the skin the ray starts from.
const SKIP: f64 = 0.05;

/// The floor node of each slit point (none for a tip), its depth, and
/// whether the depth was cut short by the body's thickness.
pub(crate) struct Floor {
    pub node: Vec<Option<u32>>,
    pub depth: Vec<f64>,
    pub clamped: usize,
    /// Whether each slit point's depth was cut short by the body.
    pub thin: Vec<bool>,
}

/// The normal of the skin at side vertex `v`, as the slit sees it: the mean
/// of the unit normals of the triangles on its cut edges (falling back on
/// its fan), so that where an incision runs along a crease the floor goes
/// down the crease's bisector, however large the triangles on either side.
fn side_normal(mesh: &SurfaceMesh, v: VertexId) -> DVec3 {
    let n: DVec3 = boundary_halfedges(mesh, v)
        .into_iter()
        .filter(|h| mesh.is_cut_edge(h.edge()))
        .filter_map(|h| mesh.face(h.twin()))
        .map(|f| {
            let [a, b, c] = mesh.face_positions(f);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .sum();
    n.try_normalize()
        .unwrap_or_else(|| fan_normal(mesh, v).normalize_or_zero())
}

/// The area-weighted normal of the fan of `v` (its triangles' orientation).
fn fan_normal(mesh: &SurfaceMesh, v: VertexId) -> DVec3 {
    mesh.outgoing(v)
        .filter_map(|h| mesh.face(h))
        .map(|f| {
            let [a, b, c] = mesh.face_positions(f);
            (b - a).cross(c - a)
        })
        .sum()
}

/// The direction of the incision through the copies `members` of a slit
/// point: along their cut edges (a copy on the far side runs the other
/// way, and is turned).
fn slit_direction(mesh: &SurfaceMesh, members: &[VertexId]) -> DVec3 {
    let mut sum = DVec3::ZERO;
    for &v in members {
        let [into, out] = boundary_halfedges(mesh, v);
        let p = mesh.position(v);
        let mut d = DVec3::ZERO;
        if mesh.is_cut_edge(into.edge()) {
            d += (p - mesh.position(mesh.origin(into))).normalize_or_zero();
        }
        if mesh.is_cut_edge(out.edge()) {
            d += (mesh.position(mesh.target(out)) - p).normalize_or_zero();
        }
        sum += if sum.dot(d) < 0.0 { -d } else { d };
    }
    sum.normalize_or_zero()
}

/// The mean length of the edges at `v`.
fn fan_h(mesh: &SurfaceMesh, v: VertexId) -> f64 {
    let (sum, n) = mesh.outgoing(v).fold((0.0, 0usize), |(s, n), h| {
        (s + mesh.edge_length(h.edge()), n + 1)
    });
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// The floor under one slit point: where its node is, how deep below the
/// slit, and whether the body's thickness cut the depth short.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PointFloor {
    pub position: DVec3,
    pub depth: f64,
    pub thin: bool,
}

/// The floor under the slit point whose copies are `members` (not a tip),
/// its shortest and longest cut edges `(shortest, longest)`, for walls of
/// `rows` rows, its depth scaled by `scale`: along the skin's normal at the
/// slit into the body, square to the slit, kept between the cut edges'
/// bounds ([`STEEPEST`]) and cut short by the body ([`THICKNESS_SHARE`]).
/// Depends only on the copies' fans (what a step that changes none of
/// them leaves alone).
pub(crate) fn floor_under(
    mesh: &SurfaceMesh,
    members: &[VertexId],
    (shortest, longest): (f64, f64),
    params: &WallParams,
    (rows, scale): (usize, f64),
    body: Option<&ReferenceSurface>,
) -> PointFloor {
    let n = members.len() as f64;
    let p = members.iter().map(|&v| mesh.position(v)).sum::<DVec3>() / n;
    let normal = members
        .iter()
        .map(|&v| side_normal(mesh, v))
        .sum::<DVec3>()
        .normalize_or_zero();
    let down = if params.inward_normals {
        normal
    } else {
        -normal
    };
    // Square to the slit: where the normal leans along the incision (a
    // narrow fan near a tip, a cut over a tight curve), a floor straight
    // along it would make the walls there slivers.
    let along = slit_direction(mesh, members);
    let down = (down - along * down.dot(along)).normalize_or(down);
    let h = body
        .and_then(|b| b.local_h(p))
        .unwrap_or_else(|| members.iter().map(|&v| fan_h(mesh, v)).sum::<f64>() / n);
    let rows = rows as f64;
    let (lo, hi) = (rows * longest / STEEPEST, STEEPEST * rows * shortest);
    let mut depth = if lo <= hi {
        (params.depth * h).clamp(lo, hi)
    } else {
        (lo * hi).sqrt()
    };
    let mut thin = false;
    if let Some(b) = body
        && depth > 0.0
    {
        let reach = p + down * (depth / THICKNESS_SHARE);
        if let Some(t) = b.first_crossing(p, reach, SKIP * h) {
            let allowed = THICKNESS_SHARE * t;
            if allowed < depth {
                depth = allowed;
                thin = true;
            }
        }
    }
    depth *= scale;
    PointFloor {
        position: p + down * depth,
        depth,
        thin,
    }
}

/// Puts a floor node under every slit point but the tips, for walls of
/// `rows` rows, its depth scaled by `scale` (per slit point).
pub(crate) fn floor(
    mesh: &SurfaceMesh,
    sides: &Sides,
    params: &WallParams,
    (rows, scale): (usize, &[f64]),
    body: Option<&ReferenceSurface>,
    nodes: &mut Vec<WallNode>,
    positions: &mut Vec<DVec3>,
) -> Floor {
    let mut out = Floor {
        node: vec![None; sides.points.len()],
        depth: vec![0.0; sides.points.len()],
        clamped: 0,
        thin: vec![false; sides.points.len()],
    };
    for (k, point) in sides.points.iter().enumerate() {
        if point.tip {
            continue;
        }
        let f = floor_under(
            mesh,
            &point.members,
            (sides.shortest[k], sides.longest[k]),
            params,
            (rows, scale[k]),
            body,
        );
        if f.thin {
            out.clamped += 1;
            out.thin[k] = true;
        }
        out.node[k] = Some(nodes.len() as u32);
        out.depth[k] = f.depth;
        nodes.push(WallNode::Floor { point: k as u32 });
        positions.push(f.position);
    }
    out
}

/// How far along its side (the boundary of the cut) each vertex on a side
/// lies, from the start of its run of cut edges: the `u` of the walls'
/// texture strip, in the mesh's units. Each cut half-edge gets the `u` of
/// its origin and of its target (a run that closes on itself ends at its
/// full length, not at 0).
pub(crate) fn along(mesh: &SurfaceMesh, sides: &Sides) -> HashMap<HalfEdgeId, [f64; 2]> {
    let set: HashSet<HalfEdgeId> = sides.halfedges.iter().copied().collect();
    let mut out: HashMap<HalfEdgeId, [f64; 2]> =
        HashMap::with_capacity_and_hasher(set.len(), Default::default());
    for &h in &sides.halfedges {
        if out.contains_key(&h) {
            continue;
        }
        let mut at = 0.0;
        for x in run_through(mesh, &set, h) {
            let len = mesh.edge_length(x.edge());
            out.insert(x, [at, at + len]);
            at += len;
        }
    }
    out
}

/// The run of half-edges of `set` along the boundary through `h`, in
/// order: from the first whose previous is not in `set` (or from `h`, where
/// the run closes on itself) to the last.
pub(crate) fn run_through(
    mesh: &SurfaceMesh,
    set: &HashSet<HalfEdgeId>,
    h: HalfEdgeId,
) -> Vec<HalfEdgeId> {
    let mut start = h;
    loop {
        let p = mesh.prev(start);
        if !set.contains(&p) || p == h {
            break;
        }
        start = p;
    }
    let mut run = vec![start];
    loop {
        let x = mesh.next(*run.last().expect("a run"));
        if !set.contains(&x) || x == start {
            break;
        }
        run.push(x);
    }
    run
}

/// The column under side vertex `v`, from the skin down: `rows + 1` nodes,
/// or only `v` for a tip. Inner nodes are made the first time they are
/// asked for.
pub(crate) struct Columns<'a> {
    pub rows: usize,
    pub floor: &'a Floor,
    pub of: HashMap<VertexId, Vec<u32>>,
}

impl Columns<'_> {
    pub(crate) fn column(
        &mut self,
        v: VertexId,
        sides: &Sides,
        top: &dyn Fn(VertexId) -> DVec3,
        nodes: &mut Vec<WallNode>,
        positions: &mut Vec<DVec3>,
    ) -> Vec<u32> {
        if let Some(c) = self.of.get(&v) {
            return c.clone();
        }
        let point = sides.point_of[&v];
        let side = nodes.len() as u32;
        nodes.push(WallNode::Side(v));
        let from = top(v);
        positions.push(from);
        let mut column = vec![side];
        if let Some(bottom) = self.floor.node[point] {
            let to = positions[bottom as usize];
            for j in 1..self.rows {
                column.push(nodes.len() as u32);
                nodes.push(WallNode::Inner {
                    column: v,
                    row: j as u32,
                });
                positions.push(from.lerp(to, j as f64 / self.rows as f64));
            }
            column.push(bottom);
        }
        self.of.insert(v, column.clone());
        column
    }
}

/// The wall triangles along cut half-edge `h` (`a → b`, no face): the strip
/// between the columns of `a` and `b`, row by row, each triangle with `a → b`
/// (or its part of the row) the way the skin's boundary runs, so that skin
/// and walls are one oriented surface. Each quad of the strip is split along
/// the diagonal from the top of `a`'s column to the bottom of `b`'s when
/// `a_first` ([`deeper_first`]), else the other, the same on both sides of
/// an incision: where the two walls nearly meet (sides barely parted, and
/// the surface's normal turning from one slit point to the next), splitting
/// the two alike keeps them apart, where opposite diagonals would cross.
/// Triangles that would repeat a node (against a tip's column) are left out.
pub(crate) fn strip(
    ca: &[u32],
    cb: &[u32],
    [ua, ub]: [f64; 2],
    (va, vb): (VertexId, VertexId),
    a_first: bool,
    faces: &mut Vec<[Corner; 3]>,
) {
    if ca.len() == 1 && cb.len() == 1 {
        return;
    }
    let rows = ca.len().max(cb.len()) - 1;
    let at = |c: &[u32], j: usize| c[j.min(c.len() - 1)];
    for j in 0..rows {
        let (a0, a1, b0, b1) = (at(ca, j), at(ca, j + 1), at(cb, j), at(cb, j + 1));
        let a = |node: u32| Corner {
            node,
            column: va,
            u: ua,
        };
        let b = |node: u32| Corner {
            node,
            column: vb,
            u: ub,
        };
        let pair = if a_first {
            [[a(a0), b(b0), b(b1)], [a(a0), b(b1), a(a1)]]
        } else {
            [[a(a0), b(b0), a(a1)], [b(b0), b(b1), a(a1)]]
        };
        for tri in pair {
            let [x, y, z] = tri.map(|c| c.node);
            if x != y && y != z && z != x {
                faces.push(tri);
            }
        }
    }
}

/// Which diagonal splits the quads of the strip from slit point `a` (its
/// floor `depth_a` deep) to `b`: from the top of the deeper column to the
/// bottom of the shallower, the shorter diagonal (a strip from a point
/// 0.0028 deep to one 0.0092 deep, 0.006 apart, split the other way, left
/// 8.7° on `body:24`); at equal depths, from the lower-numbered point
/// (`a_before_b`). It depends only on the two slit points, so both sides of
/// an incision split alike.
pub(crate) fn deeper_first(depth_a: f64, depth_b: f64, a_before_b: bool) -> bool {
    match depth_a.total_cmp(&depth_b) {
        std::cmp::Ordering::Greater => true,
        std::cmp::Ordering::Less => false,
        std::cmp::Ordering::Equal => a_before_b,
    }
}

/// The bottom edge of a strip, as its strip leaves it: from the bottom of
/// `b`'s column to the bottom of `a`'s (for cut half-edge `a → b`).
pub(crate) type Bottom = (Corner, Corner);

/// Closes the floor where the two sides of an incision are not cut edge for
/// edge alike: each strip leaves its bottom edge, and where the one side
/// runs straight from one slit point to another while the other side goes
/// round through a third (a gap of three cut edges with no skin in it, left
/// where incisions cross or meet), the bottom edges do not pair up. The
/// ones left over run in loops; each is capped by a fan of triangles, so
/// that every floor edge has a triangle on either side: the fan, from the
/// corner of the loop (at `position`) whose triangles keep the largest
/// smallest angle (a fan from the first corner left a 0.86° cap where one
/// incision crossed another on the tube). Returns how many loops were
/// capped.
pub(crate) fn caps(
    bottoms: &[Bottom],
    position: impl Fn(&Corner) -> DVec3,
    faces: &mut Vec<[Corner; 3]>,
) -> usize {
    let mut count: HashMap<(u32, u32), i64> = HashMap::default();
    for (x, y) in bottoms {
        *count.entry((x.node, y.node)).or_default() += 1;
    }
    // The bottom edges not matched by one the other way, by their start.
    let mut left: HashMap<u32, Vec<Bottom>> = HashMap::default();
    let mut taken: HashMap<(u32, u32), i64> = HashMap::default();
    for &(x, y) in bottoms {
        let key = (x.node, y.node);
        let spare = count[&key] - count.get(&(y.node, x.node)).copied().unwrap_or(0);
        let t = taken.entry(key).or_default();
        if *t < spare {
            *t += 1;
            left.entry(x.node).or_default().push((x, y));
        }
    }
    let mut starts: Vec<u32> = left.keys().copied().collect();
    starts.sort_unstable();
    let mut capped = 0;
    for start in starts {
        while let Some(first) = left.get_mut(&start).and_then(Vec::pop) {
            let mut ring = vec![first.0];
            let mut at = first.1;
            let mut closed = false;
            for _ in 0..bottoms.len() {
                if at.node == start {
                    closed = true;
                    break;
                }
                let Some(next) = left.get_mut(&at.node).and_then(Vec::pop) else {
                    break;
                };
                ring.push(next.0);
                at = next.1;
            }
            if closed && ring.len() >= 3 {
                let n = ring.len();
                let at: Vec<DVec3> = ring.iter().map(&position).collect();
                let fan_from =
                    |k: usize| (1..n - 1).map(move |i| [k, (k + i + 1) % n, (k + i) % n]);
                let smallest = |k: usize| {
                    fan_from(k)
                        .map(|t| {
                            let [a, b, c] = t.map(|i| at[i]);
                            crate::geom::triangle_angles(a, b, c)
                                .into_iter()
                                .fold(f64::INFINITY, f64::min)
                        })
                        .fold(f64::INFINITY, f64::min)
                };
                let best = (0..n)
                    .map(|k| (smallest(k), k))
                    .fold((f64::NEG_INFINITY, 0), |b, x| if x.0 > b.0 { x } else { b })
                    .1;
                faces.extend(fan_from(best).map(|t| t.map(|i| ring[i])));
                capped += 1;
            }
        }
    }
    capped
}
