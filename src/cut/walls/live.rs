//! The walls kept up to date as the cut goes on: [`LiveWalls`].

use super::check::{folded, triangles_cross};
use super::sides::{SAME_NODE, boundary_halfedges, tip_neighbours};
use super::trough::{self, PointFloor};
use super::{Corner, SHRINK_ROUNDS, WallNode, WallParams, WoundWalls, parted};
use crate::geom;
use crate::geom::bvh::Aabb;
use crate::mesh::reference::ReferenceSurface;
use crate::mesh::{FaceId, HalfEdgeId, SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use std::collections::BTreeSet;

/// A node of the walls, named by what it hangs from (so that it keeps its
/// name while the walls round it are made again).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Node {
    /// A side vertex: the walls' top row.
    Side(VertexId),
    /// Row `1..rows` of the column under a side vertex.
    Inner(VertexId, u32),
    /// The floor node of the slit point whose first copy is this vertex.
    Floor(VertexId),
}

/// A corner of a wall triangle as drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallCorner {
    node: Node,
    /// The side vertex whose column it stands in (its attributes, such as
    /// joint weights, are the wall's there).
    pub hangs_from: VertexId,
    /// Where it is, in the frame of the cut mesh.
    pub position: DVec3,
    /// Its normal, into the wound: the same at one node of one column in
    /// every triangle, so that the walls shade smoothly along the cut.
    pub normal: DVec3,
    /// Its texture coordinate: `u` along the incision, `v` with depth, in
    /// units of [`WallParams::uv_length`].
    pub uv: DVec2,
    /// Its depth below the skin.
    depth: f64,
    /// Its `u` along the side, in the mesh's units.
    u: f64,
}

/// A wall triangle, counter-clockwise seen from the wound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallTriangle {
    /// Its corners.
    pub corners: [WallCorner; 3],
}

impl WallTriangle {
    /// Its corners' positions.
    pub fn positions(&self) -> [DVec3; 3] {
        self.corners.map(|c| c.position)
    }
}

/// A node of the incisions: its copies, and its floor (none for a tip).
#[derive(Clone, Debug)]
struct Point {
    members: Vec<VertexId>,
    tip: bool,
    floor: Option<PointFloor>,
    /// How much its depth was scaled down because its walls crossed.
    scale: f64,
    shortest: f64,
    longest: f64,
}

/// The walls along one cut half-edge.
#[derive(Clone, Debug)]
struct Strip {
    ends: [VertexId; 2],
    u: [f64; 2],
    slots: Vec<u32>,
    /// Its floor edge (from the bottom of `b`'s column to the bottom of
    /// `a`'s), for the caps.
    bottom: Option<[WallCorner; 2]>,
}

/// The walls of a cut kept up to date as the cut goes on: after a
/// step, only the walls of the slit points the step touched are built
/// again, so that a step costs what it changed, not the incisions' length.
///
/// The walls are made of the same pieces as [`WoundWalls::build`]'s (the
/// steps of the [module docs](crate::cut::walls)), kept apart so that each can be made
/// again alone:
///
/// - a **slit point** (its copies, whether it is a tip, its floor) for each
///   node of the incisions, found from a grid of the side vertices: its
///   floor depends only on its copies' fans;
/// - a **strip** for each cut half-edge, between the columns of its two ends
///   (it depends on their two slit points and their positions drawn);
/// - the **caps**, made again from the floor edges left unmatched (only
///   where incisions cross) whenever one of those changes.
///
/// A step that changes the faces round some vertices (the cutter's
/// changed-face log) makes the slit points of those vertices again, and the
/// strips at their copies; the rest stays. Where a strip made again crosses
/// the skin near it (two rings round its columns) or another wall (a grid
/// over the walls), its slit points are made shallower, as
/// [`WoundWalls::build`] does ([`SHRINK_ROUNDS`]).
///
/// The triangles live in *slots* that keep their number while they last,
/// so that a mesh drawing them (three vertices a slot) is written only
/// where a step changed it ([`LiveWalls::take_changed_slots`]).
#[derive(Clone, Debug, Default)]
pub struct LiveWalls {
    params: WallParams,
    rows: usize,
    /// The side of a cell of the grids of side vertices (a tenth of the
    /// mean edge) and of wall triangles (the mean edge).
    cell: f64,
    side_grid: HashMap<[i64; 3], Vec<VertexId>>,
    side_cell: HashMap<VertexId, [i64; 3]>,
    points: HashMap<VertexId, Point>,
    rep_of: HashMap<VertexId, VertexId>,
    strips: HashMap<HalfEdgeId, Strip>,
    strips_at: HashMap<VertexId, Vec<HalfEdgeId>>,
    slots: Vec<Option<WallTriangle>>,
    free: Vec<u32>,
    changed: Vec<u32>,
    tri_grid: HashMap<[i64; 3], Vec<u32>>,
    /// The strips with each floor edge.
    bottoms: HashMap<[Node; 2], Vec<HalfEdgeId>>,
    /// The floor edges (each pair once, the smaller first) with a different
    /// number of strips one way than the other: the caps' edges.
    unbalanced: HashSet<[Node; 2]>,
    caps: Vec<u32>,
    caps_dirty: bool,
    shrunk: usize,
    clamped: usize,
}

fn tri_box(t: &WallTriangle) -> Aabb {
    Aabb::around(&t.positions())
}

impl LiveWalls {
    /// The walls of the incisions of `mesh` from nothing (as
    /// [`WoundWalls::build`] makes them), to be kept up to date with
    /// [`LiveWalls::update`].
    pub fn build(mesh: &SurfaceMesh, params: &WallParams, body: Option<&ReferenceSurface>) -> Self {
        let params = WallParams {
            depth: WallParams::checked_depth(params.depth).unwrap_or_else(|(d, _)| d),
            opening: if params.opening.is_finite() {
                params.opening.max(0.0)
            } else {
                0.0
            },
            uv_length: params.uv_length.max(f64::MIN_POSITIVE),
            ..*params
        };
        let h = crate::mesh::metrics::mean_edge_length(mesh);
        let mut walls = Self {
            params,
            rows: (params.depth.ceil() as usize).clamp(1, super::MAX_DEPTH as usize),
            cell: if h > 0.0 && h.is_finite() { h } else { 1.0 },
            ..Self::default()
        };
        let mut all: Vec<VertexId> = mesh
            .cut_edges()
            .into_iter()
            .flat_map(|e| {
                let h = e.halfedges()[0];
                [mesh.origin(h), mesh.target(h)]
            })
            .collect();
        all.sort_unstable();
        all.dedup();
        walls.update(mesh, body, &all);
        walls
    }

    /// [`LiveWalls::update`] with the faces a step made or changed, as the
    /// cutter's changed-face log gives them (`take_mirror_changes`; faces
    /// removed since are skipped).
    ///
    /// ```
    /// use bevy_incision::cut::walls::{LiveWalls, WallParams};
    /// use bevy_incision::cut::{CutParams, Cutter, DelaunayCutter};
    /// use bevy_incision::mesh::generate;
    /// use glam::DVec2;
    ///
    /// let mut cutter = DelaunayCutter::new(generate::grid(12, 12), CutParams::default());
    /// cutter.take_mirror_changes(); // starts the log
    /// let mut walls = LiveWalls::build(cutter.mesh(), &WallParams::default(), None);
    /// for i in 0..=40 {
    ///     cutter.move_scalpel(DVec2::new(-0.5 + 0.3 * i as f64, 5.3));
    ///     let faces = cutter.take_mirror_changes();
    ///     walls.update_from_faces(cutter.mesh(), None, &faces);
    /// }
    /// assert!(!walls.is_empty());
    /// // Skin and walls: one manifold, no wall crossing the skin or another.
    /// walls.to_walls().check(cutter.mesh(), 0.0).expect("walls hold");
    /// ```
    pub fn update_from_faces(
        &mut self,
        mesh: &SurfaceMesh,
        body: Option<&ReferenceSurface>,
        faces: &[FaceId],
    ) {
        let changed: Vec<VertexId> = faces
            .iter()
            .filter(|&&f| mesh.is_face_alive(f))
            .flat_map(|&f| mesh.face_vertices(f))
            .collect();
        self.update(mesh, body, &changed);
    }

    /// The walls after a step that changed the faces round the vertices
    /// `changed` (the vertices of the faces the cutter's changed-face log
    /// lists): the walls of their slit points are made again, and nothing
    /// else. Costs what the step changed.
    pub fn update(
        &mut self,
        mesh: &SurfaceMesh,
        body: Option<&ReferenceSurface>,
        changed: &[VertexId],
    ) {
        let mut sorted: Vec<VertexId> = changed.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        let changed = &sorted[..];
        // Vertices whose walls hang near the changed faces but that the step
        // removed, or took off the sides, or whose strips the mesh no longer
        // has (a slit closed whole, as where two incisions annihilate): their
        // walls go too.
        let mut hanging: Vec<VertexId> = Vec::new();
        if !self.slots.is_empty() {
            for &v in changed {
                if !mesh.is_vertex_alive(v) {
                    continue;
                }
                let p = mesh.position(v);
                let fan = mesh
                    .outgoing(v)
                    .map(|h| mesh.position(mesh.target(h)))
                    .fold(Aabb { min: p, max: p }, |b, q| Aabb {
                        min: b.min.min(q),
                        max: b.max.max(q),
                    });
                self.walls_near_each(&fan, |t| {
                    hanging.extend(t.corners.iter().map(|c| c.hangs_from));
                });
            }
        }
        hanging.sort_unstable();
        hanging.dedup();
        let stale: Vec<VertexId> = hanging
            .into_iter()
            .filter(|v| changed.binary_search(v).is_err())
            .filter(|&v| !self.is_side(mesh, v) || !self.strips_agree(mesh, v))
            .collect();
        let changed: Vec<VertexId> = changed.iter().copied().chain(stale).collect();
        let changed = &changed[..];
        for &v in changed {
            self.index_side(mesh, v);
        }
        // The slit points of the changed vertices, and of every copy that was
        // or is one of theirs, made again.
        let mut dirty: HashSet<VertexId> = HashSet::default();
        let mut fresh: Vec<VertexId> = Vec::new();
        let mut seeds: Vec<VertexId> = changed.to_vec();
        while !seeds.is_empty() {
            let mut assigned: HashSet<VertexId> = HashSet::default();
            let mut made: Vec<Vec<VertexId>> = Vec::new();
            let mut seen: HashSet<VertexId> = HashSet::default();
            let mut queue = std::mem::take(&mut seeds);
            while let Some(v) = queue.pop() {
                if !seen.insert(v) {
                    continue;
                }
                dirty.insert(v);
                if let Some(r) = self.rep_of.get(&v).copied() {
                    self.drop_point(r, &mut queue);
                }
                if assigned.contains(&v) || !self.is_side(mesh, v) {
                    continue;
                }
                let copies = self.copies(mesh, v);
                for &w in &copies {
                    assigned.insert(w);
                    queue.push(w);
                }
                made.push(copies);
            }
            let this_round: Vec<VertexId> = made.iter().map(|m| m[0]).collect();
            for members in made {
                let rep = members[0];
                let (shortest, longest) = members
                    .iter()
                    .map(|&v| cut_lengths(mesh, v))
                    .fold((f64::INFINITY, 0.0f64), |(s, l), (a, b)| {
                        (s.min(a), l.max(b))
                    });
                for &m in &members {
                    self.rep_of.insert(m, rep);
                }
                self.points.insert(
                    rep,
                    Point {
                        members,
                        tip: false,
                        floor: None,
                        scale: 1.0,
                        shortest,
                        longest,
                    },
                );
            }
            for &rep in &this_round {
                let tip = self.is_tip(mesh, &self.points[&rep].members);
                self.points.get_mut(&rep).expect("made").tip = tip;
            }
            // A tip next to a slit point that changed may have stopped being
            // one (or become one): made again too.
            for &rep in &this_round {
                for &m in &self.points[&rep].members {
                    let [into, out] = boundary_halfedges(mesh, m);
                    for n in [mesh.origin(into), mesh.target(out)] {
                        let Some(&r) = self.rep_of.get(&n) else {
                            continue;
                        };
                        let p = &self.points[&r];
                        if this_round.contains(&r) || fresh.contains(&r) || p.members.len() != 1 {
                            continue;
                        }
                        if self.is_tip(mesh, &p.members) != p.tip {
                            seeds.push(n);
                        }
                    }
                }
            }
            fresh.extend(this_round);
        }
        fresh.retain(|r| self.points.contains_key(r));
        fresh.sort_unstable();
        fresh.dedup();
        for &rep in &fresh {
            self.make_floor(mesh, body, rep);
        }
        // Every strip at a vertex made again goes; the cut half-edges at the
        // new slit points get strips.
        let mut gone: Vec<VertexId> = dirty.into_iter().collect();
        gone.sort_unstable();
        for v in gone {
            if let Some(hs) = self.strips_at.remove(&v) {
                for h in hs {
                    self.remove_strip(h);
                }
            }
        }
        let mut build: Vec<HalfEdgeId> = fresh
            .iter()
            .flat_map(|r| self.points[r].members.iter())
            .flat_map(|&m| boundary_halfedges(mesh, m))
            .filter(|h| mesh.is_cut_edge(h.edge()) && mesh.face(*h).is_none())
            .collect();
        build.sort_unstable();
        build.dedup();
        let u = self.along(mesh, &build);
        let mut test = Vec::new();
        for &h in &build {
            test.extend(self.make_strip(mesh, h, u[&h]));
        }
        // Room: where a new wall crosses the skin or another wall, its slit
        // points are made shallower.
        for _ in 0..SHRINK_ROUNDS {
            let hits = self.crossing_points(mesh, &test);
            if hits.is_empty() {
                break;
            }
            let mut again: Vec<HalfEdgeId> = Vec::new();
            for rep in hits {
                let Some(p) = self.points.get_mut(&rep) else {
                    continue;
                };
                if p.floor.is_none() {
                    continue;
                }
                p.scale *= 0.5;
                self.shrunk += 1;
                self.make_floor(mesh, body, rep);
                for m in &self.points[&rep].members {
                    again.extend(self.strips_at.get(m).into_iter().flatten());
                }
            }
            again.sort_unstable();
            again.dedup();
            test.clear();
            for h in again {
                let Some(u) = self.strips.get(&h).map(|s| s.u) else {
                    continue;
                };
                test.extend(self.make_strip(mesh, h, u));
            }
        }
        if self.caps_dirty {
            self.make_caps();
        }
    }

    /// Whether the strips at `v` are still along cut half-edges of the mesh
    /// between the vertices they were made for.
    fn strips_agree(&self, mesh: &SurfaceMesh, v: VertexId) -> bool {
        self.strips_at.get(&v).into_iter().flatten().all(|&h| {
            let ends = self.strips[&h].ends;
            mesh.is_edge_alive(h.edge())
                && mesh.face(h).is_none()
                && mesh.is_cut_edge(h.edge())
                && [mesh.origin(h), mesh.target(h)] == ends
        })
    }

    /// Whether `v` is a live vertex on a side of an incision.
    fn is_side(&self, mesh: &SurfaceMesh, v: VertexId) -> bool {
        mesh.is_vertex_alive(v) && mesh.is_cut_vertex(v)
    }

    fn key(&self, p: DVec3, scale: f64) -> [i64; 3] {
        (p / (self.cell * scale)).floor().as_i64vec3().to_array()
    }

    /// Files side vertex `v` in the grid where it is now (or nowhere).
    fn index_side(&mut self, mesh: &SurfaceMesh, v: VertexId) {
        if let Some(old) = self.side_cell.remove(&v)
            && let Some(list) = self.side_grid.get_mut(&old)
        {
            list.retain(|&w| w != v);
            if list.is_empty() {
                self.side_grid.remove(&old);
            }
        }
        if self.is_side(mesh, v) {
            let k = self.key(mesh.position(v), SAME_NODE);
            self.side_grid.entry(k).or_default().push(v);
            self.side_cell.insert(v, k);
        }
    }

    /// The copies of one node with `v` (as `Sides::of` tells them: side
    /// vertices closer than a tenth of the shorter cut edge at either, not
    /// joined by an edge), in vertex order.
    fn copies(&self, mesh: &SurfaceMesh, v: VertexId) -> Vec<VertexId> {
        let tolerance = |x: VertexId| SAME_NODE * cut_lengths(mesh, x).0;
        let mut out = vec![v];
        let mut i = 0;
        while i < out.len() {
            let x = out[i];
            i += 1;
            let (p, t) = (mesh.position(x), tolerance(x));
            let r = ((t / (self.cell * SAME_NODE)).ceil() as i64).clamp(1, 64);
            let [cx, cy, cz] = self.key(p, SAME_NODE);
            for dx in -r..=r {
                for dy in -r..=r {
                    for dz in -r..=r {
                        let Some(near) = self.side_grid.get(&[cx + dx, cy + dy, cz + dz]) else {
                            continue;
                        };
                        for &w in near {
                            if out.contains(&w)
                                || !self.is_side(mesh, w)
                                || (mesh.position(w) - p).length() > t.min(tolerance(w))
                                || mesh.find_halfedge(x, w).is_some()
                            {
                                continue;
                            }
                            out.push(w);
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// Forgets slit point `rep`, putting its copies on `queue` (they are
    /// made again).
    fn drop_point(&mut self, rep: VertexId, queue: &mut Vec<VertexId>) {
        if let Some(p) = self.points.remove(&rep) {
            if p.floor.is_some_and(|f| f.thin) {
                self.clamped -= 1;
            }
            for m in p.members {
                if self.rep_of.get(&m) == Some(&rep) {
                    self.rep_of.remove(&m);
                }
                queue.push(m);
            }
        }
    }

    /// Whether the slit point of copies `members` is a tip (as in
    /// `Sides::of`).
    fn is_tip(&self, mesh: &SurfaceMesh, members: &[VertexId]) -> bool {
        let [v] = members else {
            return false;
        };
        tip_neighbours(mesh, *v).is_some_and(|[a, b]| self.rep_of.get(&a) == self.rep_of.get(&b))
    }

    /// Puts slit point `rep`'s floor where its copies and scale say.
    fn make_floor(&mut self, mesh: &SurfaceMesh, body: Option<&ReferenceSurface>, rep: VertexId) {
        let (params, rows) = (self.params, self.rows);
        let p = self.points.get_mut(&rep).expect("a slit point");
        if p.floor.is_some_and(|f| f.thin) {
            self.clamped -= 1;
        }
        p.floor = (!p.tip).then(|| {
            trough::floor_under(
                mesh,
                &p.members,
                (p.shortest, p.longest),
                &params,
                (rows, p.scale),
                body,
            )
        });
        if p.floor.is_some_and(|f| f.thin) {
            self.clamped += 1;
        }
    }

    /// The `u` of each cut half-edge of `build` along its side: on from the
    /// strip before it where that one stays, back from the one after it
    /// where that one stays, else from 0 (as `trough::along` counts a run).
    fn along(&self, mesh: &SurfaceMesh, build: &[HalfEdgeId]) -> HashMap<HalfEdgeId, [f64; 2]> {
        let set: HashSet<HalfEdgeId> = build.iter().copied().collect();
        let mut out: HashMap<HalfEdgeId, [f64; 2]> = HashMap::default();
        for &h in build {
            if out.contains_key(&h) {
                continue;
            }
            let run = trough::run_through(mesh, &set, h);
            let lengths: Vec<f64> = run.iter().map(|x| mesh.edge_length(x.edge())).collect();
            let before = self.strips.get(&mesh.prev(run[0])).map(|s| s.u[1]);
            let after = self
                .strips
                .get(&mesh.next(*run.last().expect("a run")))
                .map(|s| s.u[0]);
            let mut at = match (before, after) {
                (Some(u), _) => u,
                (None, Some(u)) => u - lengths.iter().sum::<f64>(),
                (None, None) => 0.0,
            };
            for (x, len) in run.into_iter().zip(lengths) {
                out.insert(x, [at, at + len]);
                at += len;
            }
        }
        out
    }

    /// The column under side vertex `v`: its nodes from the skin down, with
    /// their positions and depths.
    fn column(&self, mesh: &SurfaceMesh, v: VertexId) -> Vec<(Node, DVec3, f64)> {
        let rep = self.rep_of[&v];
        let top = parted(mesh, v, self.params.opening);
        let mut out = vec![(Node::Side(v), top, 0.0)];
        if let Some(f) = self.points[&rep].floor {
            for j in 1..self.rows {
                let s = j as f64 / self.rows as f64;
                out.push((
                    Node::Inner(v, j as u32),
                    top.lerp(f.position, s),
                    f.depth * s,
                ));
            }
            out.push((Node::Floor(rep), f.position, f.depth));
        }
        out
    }

    /// Makes the strip along cut half-edge `h` (as `trough::strip`), with
    /// `u` at its two ends; returns its slots.
    fn make_strip(&mut self, mesh: &SurfaceMesh, h: HalfEdgeId, u: [f64; 2]) -> Vec<u32> {
        // The strip along `h` made before (or along the edge whose handle
        // the mesh gave again to this one) goes.
        self.remove_strip(h);
        let (a, b) = (mesh.origin(h), mesh.target(h));
        let (Some(&ra), Some(&rb)) = (self.rep_of.get(&a), self.rep_of.get(&b)) else {
            return Vec::new();
        };
        let (col_a, col_b) = (self.column(mesh, a), self.column(mesh, b));
        // The nodes numbered for `trough::strip`, each once.
        let mut nodes: Vec<(Node, DVec3, f64)> = Vec::new();
        let mut number = |n: &(Node, DVec3, f64)| match nodes.iter().position(|m| m.0 == n.0) {
            Some(i) => i as u32,
            None => {
                nodes.push(*n);
                nodes.len() as u32 - 1
            }
        };
        let ca: Vec<u32> = col_a.iter().map(&mut number).collect();
        let cb: Vec<u32> = col_b.iter().map(&mut number).collect();
        let mut faces = Vec::new();
        let depth = |col: &[(Node, DVec3, f64)]| col[col.len() - 1].2;
        let a_first = trough::deeper_first(depth(&col_a), depth(&col_b), ra < rb);
        trough::strip(&ca, &cb, u, (a, b), a_first, &mut faces);
        // The normal of a column's nodes: square to the side there and to
        // the column (the same in the strips on either side of it).
        let square = |v: VertexId, col: &[(Node, DVec3, f64)]| {
            let [into, out] = boundary_halfedges(mesh, v);
            let along = mesh.position(mesh.target(out)) - mesh.position(mesh.origin(into));
            along.cross(col[col.len() - 1].1 - col[0].1)
        };
        let (square_a, square_b) = (square(a, &col_a), square(b, &col_b));
        let corner = |c: &Corner, face: DVec3| {
            let (node, position, depth) = nodes[c.node as usize];
            let n = if c.column == a { square_a } else { square_b };
            let n = if n.dot(face) < 0.0 { -n } else { n };
            WallCorner {
                node,
                hangs_from: c.column,
                position,
                normal: n.normalize_or(face.normalize_or(DVec3::Z)),
                uv: DVec2::new(c.u, depth) / self.params.uv_length,
                depth,
                u: c.u,
            }
        };
        let triangles: Vec<WallTriangle> = faces
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|c| nodes[c.node as usize].1);
                let face = (q - p).cross(r - p);
                WallTriangle {
                    corners: t.map(|c| corner(&c, face)),
                }
            })
            .collect();
        let bottom = (ca.len() > 1 || cb.len() > 1).then(|| {
            let (ka, kb) = (col_a.len() - 1, col_b.len() - 1);
            let at = |col: &[(Node, DVec3, f64)], k: usize, v: VertexId, u: f64| WallCorner {
                node: col[k].0,
                hangs_from: v,
                position: col[k].1,
                normal: DVec3::ZERO,
                uv: DVec2::new(u, col[k].2) / self.params.uv_length,
                depth: col[k].2,
                u,
            };
            [at(&col_b, kb, b, u[1]), at(&col_a, ka, a, u[0])]
        });
        let slots: Vec<u32> = triangles.into_iter().map(|t| self.put(t)).collect();
        if let Some([x, y]) = bottom {
            self.bottom_change([x.node, y.node], h, true);
        }
        self.strips.insert(
            h,
            Strip {
                ends: [a, b],
                u,
                slots: slots.clone(),
                bottom,
            },
        );
        for v in [a, b] {
            self.strips_at.entry(v).or_default().push(h);
        }
        slots
    }

    /// Removes the strip along `h`, if any.
    fn remove_strip(&mut self, h: HalfEdgeId) {
        let Some(strip) = self.strips.remove(&h) else {
            return;
        };
        for s in strip.slots {
            self.take(s);
        }
        if let Some([x, y]) = strip.bottom {
            self.bottom_change([x.node, y.node], h, false);
        }
        for v in strip.ends {
            if let Some(list) = self.strips_at.get_mut(&v) {
                list.retain(|&g| g != h);
                if list.is_empty() {
                    self.strips_at.remove(&v);
                }
            }
        }
    }

    /// Counts floor edge `key` of the strip along `h` in (or out).
    fn bottom_change(&mut self, key: [Node; 2], h: HalfEdgeId, add: bool) {
        let list = self.bottoms.entry(key).or_default();
        if add {
            list.push(h);
        } else {
            list.retain(|&g| g != h);
            if list.is_empty() {
                self.bottoms.remove(&key);
            }
        }
        let count = |k: &[Node; 2]| self.bottoms.get(k).map_or(0, Vec::len);
        let pair = if key[0] <= key[1] {
            key
        } else {
            [key[1], key[0]]
        };
        let was = self.unbalanced.contains(&pair);
        let is = count(&key) != count(&[key[1], key[0]]);
        if is {
            self.unbalanced.insert(pair);
        } else {
            self.unbalanced.remove(&pair);
        }
        if was || is {
            self.caps_dirty = true;
        }
    }

    /// Closes the floor edges left unmatched with caps (`trough::caps`),
    /// made again whole (they are only where incisions cross).
    fn make_caps(&mut self) {
        self.caps_dirty = false;
        for s in std::mem::take(&mut self.caps) {
            self.take(s);
        }
        let mut keys: Vec<[Node; 2]> = self.unbalanced.iter().copied().collect();
        keys.sort_unstable();
        let mut corners: Vec<WallCorner> = Vec::new();
        let mut number: HashMap<Node, u32> = HashMap::default();
        let mut bottoms = Vec::new();
        for pair in keys {
            for key in [pair, [pair[1], pair[0]]] {
                for h in self.bottoms.get(&key).into_iter().flatten() {
                    let Some(b) = self.strips[h].bottom else {
                        continue;
                    };
                    let [x, y] = b.map(|c| {
                        let next = number.len() as u32;
                        let node = *number.entry(c.node).or_insert(next);
                        corners.push(c);
                        Corner {
                            node,
                            column: c.hangs_from,
                            u: c.u,
                        }
                    });
                    bottoms.push((x, y));
                }
            }
        }
        let mut at: Vec<DVec3> = vec![DVec3::ZERO; number.len()];
        for c in &corners {
            at[number[&c.node] as usize] = c.position;
        }
        let mut faces = Vec::new();
        trough::caps(&bottoms, |c| at[c.node as usize], &mut faces);
        let find = |c: &Corner| {
            *corners
                .iter()
                .find(|k| number[&k.node] == c.node && k.hangs_from == c.column && k.u == c.u)
                .expect("a cap corner is a floor corner")
        };
        for t in faces {
            let mut corners = t.map(|c| find(&c));
            let [p, q, r] = corners.map(|c| c.position);
            let n = (q - p).cross(r - p).normalize_or(DVec3::Z);
            for c in &mut corners {
                c.normal = n;
            }
            let s = self.put(WallTriangle { corners });
            self.caps.push(s);
        }
    }

    /// Puts triangle `t` in a free slot.
    fn put(&mut self, t: WallTriangle) -> u32 {
        let s = self.free.pop().unwrap_or_else(|| {
            self.slots.push(None);
            self.slots.len() as u32 - 1
        });
        self.each_cell(&tri_box(&t), |grid, k| grid.entry(k).or_default().push(s));
        self.slots[s as usize] = Some(t);
        self.changed.push(s);
        s
    }

    /// Empties slot `s`.
    fn take(&mut self, s: u32) {
        if let Some(t) = self.slots[s as usize].take() {
            self.each_cell(&tri_box(&t), |grid, k| {
                if let Some(list) = grid.get_mut(&k) {
                    list.retain(|&x| x != s);
                    if list.is_empty() {
                        grid.remove(&k);
                    }
                }
            });
            self.free.push(s);
            self.changed.push(s);
        }
    }

    /// Calls `f` with the wall grid and each of its cells that `b` meets.
    fn each_cell(
        &mut self,
        b: &Aabb,
        mut f: impl FnMut(&mut HashMap<[i64; 3], Vec<u32>>, [i64; 3]),
    ) {
        let (lo, hi) = (self.key(b.min, 1.0), self.key(b.max, 1.0));
        for x in lo[0]..=hi[0].min(lo[0] + 64) {
            for y in lo[1]..=hi[1].min(lo[1] + 64) {
                for z in lo[2]..=hi[2].min(lo[2] + 64) {
                    f(&mut self.tri_grid, [x, y, z]);
                }
            }
        }
    }

    /// Calls `f` with each wall triangle filed in a cell that `b` meets
    /// (a triangle in several such cells, once for each).
    fn walls_near_each(&self, b: &Aabb, mut f: impl FnMut(&WallTriangle)) {
        let (lo, hi) = (self.key(b.min, 1.0), self.key(b.max, 1.0));
        for x in lo[0]..=hi[0].min(lo[0] + 64) {
            for y in lo[1]..=hi[1].min(lo[1] + 64) {
                for z in lo[2]..=hi[2].min(lo[2] + 64) {
                    for &s in self.tri_grid.get(&[x, y, z]).into_iter().flatten() {
                        if let Some(t) = &self.slots[s as usize] {
                            f(t);
                        }
                    }
                }
            }
        }
    }

    /// A number for wall node `n` in a crossing test, shared with the skin
    /// (a side node is its vertex; where the sides are not parted the copies
    /// of a slit point share one).
    fn node_id(&self, n: Node, cap: u64) -> u32 {
        let id = match n {
            Node::Side(v) => self.vertex_id(v, cap),
            Node::Floor(r) => 2 * cap + r.index() as u64,
            Node::Inner(v, j) => 3 * cap + v.index() as u64 * self.rows as u64 + j as u64,
        };
        id as u32
    }

    fn vertex_id(&self, v: VertexId, cap: u64) -> u64 {
        match self.rep_of.get(&v) {
            Some(r) if self.params.opening == 0.0 => cap + r.index() as u64,
            _ => v.index() as u64,
        }
    }

    /// The slit points (by first copy) of the corners of triangle `t`.
    fn point_set(&self, t: &WallTriangle) -> [Option<VertexId>; 3] {
        let mut p = t.corners.map(|c| self.rep_of.get(&c.hangs_from).copied());
        p.sort_unstable();
        if p[1] == p[2] {
            p[2] = None;
        }
        if p[0] == p[1] {
            p[1] = p[2];
            p[2] = None;
        }
        p
    }

    /// The slit points under which a triangle of `test` crosses the skin
    /// near it (two rings round its columns) or another wall triangle
    /// (where the skin is folded at a column, no test: no depth hangs
    /// cleanly from a folded fan).
    fn crossing_points(&self, mesh: &SurfaceMesh, test: &[u32]) -> BTreeSet<VertexId> {
        let mut out = BTreeSet::new();
        let test: Vec<&WallTriangle> = test
            .iter()
            .filter_map(|&s| self.slots[s as usize].as_ref())
            .collect();
        if test.is_empty() {
            return out;
        }
        let cap = mesh.vertex_capacity() as u64;
        let mut columns: Vec<VertexId> = test
            .iter()
            .flat_map(|t| t.corners.map(|c| c.hangs_from))
            .collect();
        columns.sort_unstable();
        columns.dedup();
        let mut ring: Vec<VertexId> = columns.clone();
        for &v in &columns {
            ring.extend(mesh.outgoing(v).map(|h| mesh.target(h)));
        }
        ring.sort_unstable();
        ring.dedup();
        let mut near: Vec<FaceId> = Vec::with_capacity(8 * ring.len());
        near.extend(
            ring.iter()
                .flat_map(|&w| mesh.outgoing(w).filter_map(|g| mesh.face(g))),
        );
        near.sort_unstable();
        near.dedup();
        let opening = self.params.opening;
        // Only the skin that can meet a tested wall: a face whose box (grown
        // by the opening, as far as a side is drawn apart) misses the
        // tested walls' box is left out before its sides are parted.
        let reach = test
            .iter()
            .map(|t| tri_box(t))
            .reduce(Aabb::union)
            .expect("a tested wall")
            .grown(opening);
        let mut drawn: HashMap<VertexId, DVec3> = HashMap::default();
        let skin: Vec<([u32; 3], [DVec3; 3], Aabb)> = near
            .iter()
            .filter_map(|&f| {
                let vs = mesh.face_vertices(f);
                if !Aabb::around(&vs.map(|v| mesh.position(v)))
                    .grown(opening)
                    .overlaps(reach)
                {
                    return None;
                }
                let ps = vs.map(|v| *drawn.entry(v).or_insert_with(|| parted(mesh, v, opening)));
                Some((
                    vs.map(|v| self.vertex_id(v, cap) as u32),
                    ps,
                    Aabb::around(&ps),
                ))
            })
            .collect();
        // Whether a column's fan is folded, asked only of walls that cross.
        let mut folds: HashMap<VertexId, bool> = HashMap::default();
        for t in test {
            let ids = t.corners.map(|c| self.node_id(c.node, cap));
            let pos = t.positions();
            let b = Aabb::around(&pos);
            let mut hit = skin
                .iter()
                .any(|(sk, sp, sb)| sb.overlaps(b) && triangles_cross(ids, pos, *sk, *sp));
            let mut others = Vec::new();
            let mine = self.point_set(t);
            // A wall filed in several cells is met once for each: tested
            // again, which changes nothing.
            self.walls_near_each(&b, |other| {
                if std::ptr::eq(other, t)
                    || !tri_box(other).overlaps(b)
                    || self.point_set(other) == mine
                {
                    return;
                }
                let ids_o = other.corners.map(|c| self.node_id(c.node, cap));
                if triangles_cross(ids, pos, ids_o, other.positions()) {
                    hit = true;
                    others.extend(self.point_set(other).into_iter().flatten());
                }
            });
            // No depth hangs cleanly from a folded fan: no test there.
            if hit
                && !t.corners.iter().any(|c| {
                    *folds
                        .entry(c.hangs_from)
                        .or_insert_with(|| folded(mesh, c.hangs_from))
                })
            {
                out.extend(others);
                out.extend(mine.into_iter().flatten());
            }
        }
        out
    }

    /// The slots the walls' triangles are in: a triangle keeps its slot
    /// while it lasts; an empty slot is `None`.
    pub fn slots(&self) -> &[Option<WallTriangle>] {
        &self.slots
    }

    /// The slots made, changed or emptied since the last call, each once,
    /// in order: what a mesh drawing the walls must write again.
    pub fn take_changed_slots(&mut self) -> Vec<u32> {
        let mut out = std::mem::take(&mut self.changed);
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The wall triangles.
    pub fn triangles(&self) -> impl Iterator<Item = &WallTriangle> + '_ {
        self.slots.iter().flatten()
    }

    /// The number of wall triangles.
    pub fn triangle_count(&self) -> usize {
        self.slots.len() - self.free.len()
    }

    /// Whether there are no walls.
    pub fn is_empty(&self) -> bool {
        self.triangle_count() == 0
    }

    /// How many times the walls under a slit point were made shallower
    /// because they crossed (over every update).
    pub fn shrunk(&self) -> usize {
        self.shrunk
    }

    /// How many slit points have walls made shallower than their depth
    /// because, at full depth, they crossed.
    pub fn shallow(&self) -> usize {
        self.points.values().filter(|p| p.scale < 1.0).count()
    }

    /// How many floor nodes are raised because the body is thinner there.
    pub fn clamped(&self) -> usize {
        self.clamped
    }

    /// The smallest angle of any wall triangle, in degrees (180 without
    /// walls).
    pub fn smallest_angle_deg(&self) -> f64 {
        self.triangles()
            .map(|t| {
                let [a, b, c] = t.positions();
                geom::triangle_angles(a, b, c)
                    .into_iter()
                    .fold(f64::INFINITY, f64::min)
                    .to_degrees()
            })
            .fold(180.0, f64::min)
    }

    /// The walls as a [`WoundWalls`] (for [`WoundWalls::check`] and
    /// [`WoundWalls::closed_soup`]): each node once, the strips' triangles
    /// then the caps'.
    pub fn to_walls(&self) -> WoundWalls {
        let mut out = WoundWalls {
            clamped: self.clamped,
            shrunk: self.shrunk,
            opening: self.params.opening,
            ..WoundWalls::default()
        };
        let mut index: HashMap<Node, u32> = HashMap::default();
        let mut floors: HashMap<VertexId, u32> = HashMap::default();
        let caps: HashSet<u32> = self.caps.iter().copied().collect();
        let order: Vec<u32> = (0..self.slots.len() as u32)
            .filter(|s| !caps.contains(s))
            .chain(self.caps.iter().copied())
            .collect();
        let mut cap_start = None;
        for s in order {
            let Some(t) = &self.slots[s as usize] else {
                continue;
            };
            if caps.contains(&s) && cap_start.is_none() {
                cap_start = Some(out.faces.len());
            }
            let face = t.corners.map(|c| {
                let next = out.nodes.len() as u32;
                let node = *index.entry(c.node).or_insert_with(|| {
                    let (wall, point) = match c.node {
                        Node::Side(v) => (WallNode::Side(v), None),
                        Node::Inner(v, j) => (
                            WallNode::Inner { column: v, row: j },
                            self.rep_of.get(&v).copied(),
                        ),
                        Node::Floor(r) => {
                            let k = floors.len() as u32;
                            let point = *floors.entry(r).or_insert(k);
                            (WallNode::Floor { point }, Some(r))
                        }
                    };
                    let thin = point
                        .and_then(|r| self.points.get(&r))
                        .is_some_and(|p| p.scale < 1.0 || p.floor.is_some_and(|f| f.thin));
                    out.nodes.push(wall);
                    out.positions.push(c.position);
                    out.depth.push(c.depth);
                    out.thin.push(thin);
                    next
                });
                Corner {
                    node,
                    column: c.hangs_from,
                    u: c.u,
                }
            });
            out.faces.push(face);
        }
        out.cap_start = cap_start.unwrap_or(out.faces.len());
        out
    }
}

/// The shortest and the longest cut edge at side vertex `v`.
fn cut_lengths(mesh: &SurfaceMesh, v: VertexId) -> (f64, f64) {
    boundary_halfedges(mesh, v)
        .into_iter()
        .filter(|h| mesh.is_cut_edge(h.edge()))
        .map(|h| mesh.edge_length(h.edge()))
        .fold((f64::INFINITY, 0.0f64), |(s, l), x| (s.min(x), l.max(x)))
}
