//! Wound walls (our addition, §5.5): "when cutting a closed surface, surface
//! triangles are added to the inside of the incision, so the surface remains
//! closed during cuts".
//!
//! The cutter's mesh keeps each incision as the cutter made it, a slit whose
//! two sides are boundary edges ([`SurfaceMesh::is_cut_edge`]); the walls
//! are a second surface, derived from the cut mesh after each step, that
//! joins the two sides of every incision under the skin. Skin and walls
//! together ([`WoundWalls::closed_soup`]) are a closed 2-manifold wherever
//! the skin was closed: while an incision grows, where incisions branch,
//! cross or annihilate, and at a puncture; where an incision meets the
//! surface's boundary the wall ends open, as the boundary does. The steps:
//!
//! 1. **The sides** (`sides`): the cut edges and the *slit points*, the
//!    copies of one node of an incision (a *tip*, the end of an incision in
//!    the skin, has one).
//! 2. **The floor** (`trough::floor`): a node at the wound depth under each
//!    slit point but a tip, along the skin's normal at the slit into the
//!    body (square to the slit), kept between about 0.7 and 1.5 times the
//!    cut edges there so that the walls are well shaped, and cut short to
//!    45% of the body's thickness there so that
//!    walls never reach the skin on the far side of a thin part.
//! 3. **The strips** (`trough::strip`): each side joined to the floor by
//!    a strip of triangles, row by row; the two sides' strips meet at the
//!    floor (a V) and close at the tips.
//! 4. **The caps** (`trough::caps`): where the two sides of a slit are not
//!    cut edge for edge alike (a hole of three cut edges left where
//!    incisions cross), the floor edges left over are closed by a cap.
//! 5. **Room**: where a wall at full depth crosses the skin beside the cut
//!    or another wall, the floor there is raised by half, up to
//!    [`SHRINK_ROUNDS`] times ([`WoundWalls::shrunk`]).
//!
//! Drawn, the sides of an incision may be parted ([`parted`]): each copy on
//! a side moves into its own side by the opening, a tip not at all, so the
//! walls show between them. The walls' top row is the sides as drawn.
//!
//! Building the walls costs the length of the incisions, not the size of
//! the mesh (the mesh keeps a list of the edges it cut); keeping them up to
//! date step by step ([`LiveWalls`]) costs what each step changed.
//! [`WoundWalls::check`] tells whether skin and walls are one closed,
//! manifold surface that does not cross itself.

mod check;
mod live;
mod sides;
mod trough;

pub use check::{WALL_ANGLE_DEG, WallDefect, WallReport, closed_surface};
pub use live::{LiveWalls, WallCorner, WallTriangle};

use crate::geom;
use crate::mesh::reference::ReferenceSurface;
use crate::mesh::{SurfaceMesh, VertexId};
use glam::DVec3;
use rustc_hash::FxHashMap as HashMap;

pub(crate) use sides::Sides;

/// How the walls are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallParams {
    /// How deep the walls reach below the skin, as a fraction of the local
    /// edge length (the mean edge of the starting mesh's triangle there).
    /// Cut short where the body is thinner (45%).
    pub depth: f64,
    /// How far each side of an incision is drawn apart from the other, in
    /// the mesh's units (0: the sides touch and the walls are hidden).
    pub opening: f64,
    /// Whether the surface's triangles face into the body (an inside-out
    /// export): the walls then go along the normal instead of against it.
    pub inward_normals: bool,
    /// The length one unit of the walls' texture coordinates spans.
    pub uv_length: f64,
}

impl Default for WallParams {
    fn default() -> Self {
        Self {
            depth: DEFAULT_DEPTH,
            opening: 0.0,
            inward_normals: false,
            uv_length: 1.0,
        }
    }
}

/// How many times the walls under a slit point are halved in depth at most
/// when they cross the skin or each other.
pub const SHRINK_ROUNDS: usize = 6;

/// The default wound depth, as a fraction of the local edge length.
pub const DEFAULT_DEPTH: f64 = 0.5;

/// The shallowest a wall may be, as a fraction of the local edge length:
/// a wall triangle under a cut edge one edge length long keeps about 11°
/// (atan 0.2).
pub const MIN_DEPTH: f64 = 0.2;

/// The deepest a wall may be, as a multiple of the local edge length (a
/// deeper request is cut to this).
pub const MAX_DEPTH: f64 = 20.0;

/// Why a wound depth was not taken as given.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum DepthRefusal {
    /// Not a number.
    #[error("the wound depth is NaN; give a fraction of the edge length such as 0.5")]
    NotANumber,
    /// Zero or below: a wound has depth.
    #[error("the wound depth {0} is not positive; give a fraction of the edge length such as 0.5")]
    NotPositive(f64),
    /// Above zero but shallower than [`MIN_DEPTH`]: the walls' triangles
    /// would be slivers.
    #[error(
        "the wound depth {0} is shallower than {MIN_DEPTH} edge lengths (its walls would be slivers); it is raised to that"
    )]
    TooShallow(f64),
    /// Deeper than [`MAX_DEPTH`] edge lengths.
    #[error("the wound depth {0} is deeper than {MAX_DEPTH} edge lengths; it is cut to that")]
    TooDeep(f64),
}

impl WallParams {
    /// `depth` as a wound depth: the value itself, or the one used instead
    /// ([`DEFAULT_DEPTH`] for NaN or a depth not above zero, [`MIN_DEPTH`]
    /// for one shallower, [`MAX_DEPTH`] for one deeper) with the reason.
    pub fn checked_depth(depth: f64) -> Result<f64, (f64, DepthRefusal)> {
        if depth.is_nan() {
            Err((DEFAULT_DEPTH, DepthRefusal::NotANumber))
        } else if depth <= 0.0 {
            Err((DEFAULT_DEPTH, DepthRefusal::NotPositive(depth)))
        } else if depth < MIN_DEPTH {
            Err((MIN_DEPTH, DepthRefusal::TooShallow(depth)))
        } else if depth > MAX_DEPTH {
            Err((MAX_DEPTH, DepthRefusal::TooDeep(depth)))
        } else {
            Ok(depth)
        }
    }
}

/// A node of the walls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallNode {
    /// A vertex of the cut mesh on a side of an incision: the walls' top row.
    Side(VertexId),
    /// A node of the column under side vertex `column`, `row` rows down.
    Inner {
        /// The side vertex whose column it is in.
        column: VertexId,
        /// Its row (1 is the first below the skin).
        row: u32,
    },
    /// The floor node under slit point `point`, shared by its copies'
    /// columns.
    Floor {
        /// The slit point.
        point: u32,
    },
}

/// A corner of a wall triangle: its node, the side vertex whose column it
/// stands in (a floor node is in the column of each copy above it), and its
/// texture coordinate along the side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Corner {
    pub node: u32,
    pub column: VertexId,
    pub u: f64,
}

/// The walls of every incision of a cut mesh; see the [module docs](self).
#[derive(Clone, Debug, Default)]
pub struct WoundWalls {
    nodes: Vec<WallNode>,
    positions: Vec<DVec3>,
    faces: Vec<[Corner; 3]>,
    /// The depth below the skin of each node.
    depth: Vec<f64>,
    clamped: usize,
    /// Whether each node's depth was cut short by the body's thickness or
    /// by a crossing at full depth.
    thin: Vec<bool>,
    /// How many times a slit point's walls were made shallower because they
    /// crossed the skin or each other.
    shrunk: usize,
    /// The opening the walls were built with.
    opening: f64,
    /// The faces from this one on are caps (`trough::caps`).
    cap_start: usize,
}

impl WoundWalls {
    /// The walls of the incisions of `mesh`. `body` is the surface before
    /// cutting (the cutters' [`ReferenceSurface`]): it gives the local edge
    /// length and the body's thickness; without it the local edge length is
    /// the mean of the edges at each slit point and the depth is not cut
    /// short.
    /// A depth out of range is taken as [`WallParams::checked_depth`] says
    /// (the plugin warns about it once).
    ///
    /// To keep the walls of a cut in progress, [`LiveWalls`] makes them
    /// again only where each step changed the cut.
    pub fn build(mesh: &SurfaceMesh, params: &WallParams, body: Option<&ReferenceSurface>) -> Self {
        let params = &WallParams {
            depth: WallParams::checked_depth(params.depth).unwrap_or_else(|(d, _)| d),
            opening: if params.opening.is_finite() {
                params.opening.max(0.0)
            } else {
                0.0
            },
            ..*params
        };
        let sides = Sides::of(mesh);
        let mut scale = vec![1.0; sides.points.len()];
        let test = vec![true; sides.points.len()];
        let mut walls = Self::build_scaled(mesh, params, body, &sides, &scale);
        for _ in 0..SHRINK_ROUNDS {
            let crossing = walls.crossing_points(mesh, &sides, &test);
            if crossing.is_empty() {
                break;
            }
            for k in crossing {
                scale[k] *= 0.5;
                walls.shrunk += 1;
            }
            let shrunk = walls.shrunk;
            walls = Self::build_scaled(mesh, params, body, &sides, &scale);
            walls.shrunk = shrunk;
        }
        walls
    }

    /// [`WoundWalls::build`] with the depth under each slit point scaled.
    fn build_scaled(
        mesh: &SurfaceMesh,
        params: &WallParams,
        body: Option<&ReferenceSurface>,
        sides: &Sides,
        scale: &[f64],
    ) -> Self {
        let mut nodes = Vec::new();
        let mut positions = Vec::new();
        // Rows about one local edge length deep each.
        let rows = (params.depth.ceil() as usize).clamp(1, MAX_DEPTH as usize);
        let floor = trough::floor(
            mesh,
            sides,
            params,
            (rows, scale),
            body,
            &mut nodes,
            &mut positions,
        );
        let along = trough::along(mesh, sides);
        let top = |v: VertexId| parted(mesh, v, params.opening);
        let mut columns = trough::Columns {
            rows,
            floor: &floor,
            of: HashMap::default(),
        };
        let mut faces = Vec::new();
        let mut bottoms = Vec::new();
        for &h in &sides.halfedges {
            let (a, b) = (mesh.origin(h), mesh.target(h));
            let ca = columns.column(a, sides, &top, &mut nodes, &mut positions);
            let cb = columns.column(b, sides, &top, &mut nodes, &mut positions);
            let (pa, pb) = (sides.point_of[&a], sides.point_of[&b]);
            let a_first = trough::deeper_first(floor.depth[pa], floor.depth[pb], pa < pb);
            let [ua, ub] = along[&h];
            trough::strip(&ca, &cb, [ua, ub], (a, b), a_first, &mut faces);
            if ca.len() > 1 || cb.len() > 1 {
                let corner = |c: &[u32], column, u| Corner {
                    node: c[c.len() - 1],
                    column,
                    u,
                };
                bottoms.push((corner(&cb, b, ub), corner(&ca, a, ua)));
            }
        }
        let cap_start = faces.len();
        trough::caps(&bottoms, |c| positions[c.node as usize], &mut faces);
        let thin = nodes
            .iter()
            .map(|n| match *n {
                WallNode::Side(_) => false,
                WallNode::Inner { column, .. } => {
                    let k = sides.point_of[&column];
                    floor.thin[k] || scale[k] < 1.0
                }
                WallNode::Floor { point } => {
                    floor.thin[point as usize] || scale[point as usize] < 1.0
                }
            })
            .collect();
        let depth = nodes
            .iter()
            .map(|n| match *n {
                WallNode::Side(_) => 0.0,
                WallNode::Inner { column, row } => {
                    floor.depth[sides.point_of[&column]] * row as f64 / rows as f64
                }
                WallNode::Floor { point } => floor.depth[point as usize],
            })
            .collect();
        Self {
            nodes,
            positions,
            faces,
            depth,
            clamped: floor.clamped,
            thin,
            shrunk: 0,
            opening: params.opening,
            cap_start,
        }
    }

    /// The slit points of the columns wall triangle `t` stands in, each
    /// once, in order (a set of up to three).
    fn point_set(&self, t: usize, sides: &Sides) -> [usize; 3] {
        let mut p = self.faces[t].map(|c| sides.point_of[&c.column]);
        p.sort_unstable();
        if p[1] == p[2] {
            p[2] = usize::MAX;
        }
        if p[0] == p[1] {
            p[1] = p[2];
            p[2] = usize::MAX;
        }
        p
    }

    /// Whether wall triangles `i` and `j` stand under the same slit points:
    /// the walls of the two sides of one stretch of an incision, which lie
    /// on one another when the sides are not parted (as the sides do), so
    /// their touching is not a crossing.
    fn twins(&self, i: usize, j: usize, sides: &Sides) -> bool {
        self.point_set(i, sides) == self.point_set(j, sides)
    }

    /// The slit points under which a wall triangle crosses the skin near
    /// it (the faces round its side vertices and theirs) or another wall
    /// triangle: the walls there are made shallower.
    fn crossing_points(&self, mesh: &SurfaceMesh, sides: &Sides, test: &[bool]) -> Vec<usize> {
        use crate::geom::bvh::{Aabb, Bvh};
        if !test.contains(&true) {
            return Vec::new();
        }
        let boxes: Vec<(u32, Aabb)> = self
            .triangles()
            .enumerate()
            .map(|(i, t)| (i as u32, Aabb::around(&t)))
            .collect();
        let tree = Bvh::build(0.0, &boxes);
        // Each wall node as a number shared with the skin: a side node is
        // its vertex, the others follow the mesh's vertex slots.
        let base = mesh.vertex_capacity() as u32;
        let vertex = |v: VertexId| sides.corner_id(v, self.opening, base + self.nodes.len() as u32);
        let id = |node: u32| match self.nodes[node as usize] {
            WallNode::Side(v) => vertex(v),
            _ => base + node,
        };
        let mut out = std::collections::BTreeSet::new();
        let mut folded: HashMap<VertexId, bool> = HashMap::default();
        // The skin near the walls tested (two rings round the side vertices
        // they hang from: on both sides of a slit, as the copies of a slit
        // point are tested together), in a tree of its own.
        let mut near: Vec<crate::mesh::FaceId> = Vec::new();
        let mut columns: Vec<VertexId> = self
            .faces
            .iter()
            .filter(|t| t.iter().any(|c| test[sides.point_of[&c.column]]))
            .flat_map(|t| t.map(|c| c.column))
            .collect();
        columns.sort_unstable();
        columns.dedup();
        for v in columns {
            for h in mesh.outgoing(v) {
                for w in [mesh.origin(h), mesh.target(h)] {
                    near.extend(mesh.outgoing(w).filter_map(|g| mesh.face(g)));
                }
            }
        }
        near.sort_unstable();
        near.dedup();
        let skin: Vec<([u32; 3], [DVec3; 3])> = near
            .iter()
            .map(|&f| {
                let vs = mesh.face_vertices(f);
                (vs.map(vertex), vs.map(|v| parted(mesh, v, self.opening)))
            })
            .collect();
        let skin_boxes: Vec<(u32, Aabb)> = skin
            .iter()
            .enumerate()
            .map(|(i, (_, p))| (i as u32, Aabb::around(p)))
            .collect();
        let skin_tree = Bvh::build(0.0, &skin_boxes);
        for (i, t) in self.faces.iter().enumerate() {
            let mut points = t.map(|c| sides.point_of[&c.column]);
            if !points.iter().any(|&k| test[k]) {
                continue;
            }
            let ids = t.map(|c| id(c.node));
            let pos = t.map(|c| self.positions[c.node as usize]);
            if t.iter().any(|c| {
                *folded
                    .entry(c.column)
                    .or_insert_with(|| check::folded(mesh, c.column))
            }) {
                // No depth hangs cleanly from a folded fan.
                continue;
            }
            let mut hit = false;
            skin_tree.query(Aabb::around(&pos), |k| {
                let (sk, sp) = skin[k as usize];
                hit = hit || check::triangles_cross(ids, pos, sk, sp);
            });
            tree.query(Aabb::around(&pos), |j| {
                let j = j as usize;
                if j <= i {
                    return;
                }
                let other = &self.faces[j];
                if self.twins(i, j, sides) {
                    return;
                }
                let ids_j = other.map(|c| id(c.node));
                let pos_j = other.map(|c| self.positions[c.node as usize]);
                if check::triangles_cross(ids, pos, ids_j, pos_j) {
                    hit = true;
                    out.extend(other.map(|c| sides.point_of[&c.column]));
                }
            });
            if hit {
                points.sort_unstable();
                out.extend(points);
            }
        }
        out.into_iter().collect()
    }

    /// How many times the walls under a slit point were made shallower (by
    /// half, up to [`SHRINK_ROUNDS`] times) because at full depth they
    /// crossed the skin near them or another wall (where the skin folds
    /// sharply at a cut, or two cuts run close).
    pub fn shrunk(&self) -> usize {
        self.shrunk
    }

    /// Whether there are no walls (no incision has opened).
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// The number of wall triangles.
    pub fn triangle_count(&self) -> usize {
        self.faces.len()
    }

    /// How many of the wall triangles are caps (the last ones): where the
    /// two sides of a slit are not cut edge for edge alike (`trough::caps`).
    pub fn cap_count(&self) -> usize {
        self.faces.len() - self.cap_start
    }

    /// The nodes of the walls.
    pub fn nodes(&self) -> &[WallNode] {
        &self.nodes
    }

    /// How many floor nodes were raised because the body is thinner there
    /// than the wound depth allows.
    pub fn clamped(&self) -> usize {
        self.clamped
    }

    /// Each wall triangle, as its three corners' positions.
    pub fn triangles(&self) -> impl Iterator<Item = [DVec3; 3]> + '_ {
        self.faces
            .iter()
            .map(|t| t.map(|c| self.positions[c.node as usize]))
    }

    /// The smallest angle of any wall triangle, in degrees (180 without
    /// walls).
    pub fn smallest_angle_deg(&self) -> f64 {
        self.triangles()
            .map(|[a, b, c]| {
                geom::triangle_angles(a, b, c)
                    .into_iter()
                    .fold(f64::INFINITY, f64::min)
                    .to_degrees()
            })
            .fold(180.0, f64::min)
    }

    /// The cut skin and its walls as one triangle soup, each vertex once:
    /// the mesh's live vertices first (parted as the walls were built), in
    /// handle order, then the walls' own nodes. Where the skin was closed,
    /// this is a closed, oriented 2-manifold. `mesh` must be the mesh the
    /// walls were built from.
    pub fn closed_soup(&self, mesh: &SurfaceMesh, opening: f64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut index = vec![u32::MAX; mesh.vertex_capacity()];
        let mut positions = Vec::with_capacity(mesh.vertex_count() + self.nodes.len());
        for v in mesh.vertices() {
            index[v.index()] = positions.len() as u32;
            positions.push(parted(mesh, v, opening));
        }
        let node_index: Vec<u32> = self
            .nodes
            .iter()
            .zip(&self.positions)
            .map(|(n, &p)| match *n {
                WallNode::Side(v) => index[v.index()],
                _ => {
                    positions.push(p);
                    positions.len() as u32 - 1
                }
            })
            .collect();
        let mut triangles: Vec<[u32; 3]> = mesh
            .faces()
            .map(|f| mesh.face_vertices(f).map(|v| index[v.index()]))
            .collect();
        triangles.extend(
            self.faces
                .iter()
                .map(|t| t.map(|c| node_index[c.node as usize])),
        );
        (positions, triangles)
    }
}

/// A side vertex moves apart by at most this share of its shortest edge, so
/// that a fixed opening on a mesh of varying size never folds a small fan.
pub const PART_SHARE: f64 = 0.3;

/// Where vertex `v` of the cut mesh is drawn when the sides of the incisions
/// are parted by `opening`: a vertex on a side moves that far into its own
/// side (toward the middle of its fan; at most [`PART_SHARE`] of its
/// shortest edge), scaled by how much of a full turn its fan leaves open, so
/// that a copy on a side (half a turn) moves the whole opening and a tip (a
/// full turn but for the slit) stays. Every other vertex stays where it is.
pub fn parted(mesh: &SurfaceMesh, v: VertexId, opening: f64) -> DVec3 {
    let p = mesh.position(v);
    if opening == 0.0 || !mesh.is_cut_vertex(v) {
        return p;
    }
    let mut inward = DVec3::ZERO;
    let mut normal = DVec3::ZERO;
    let mut turn = 0.0;
    let mut shortest = f64::INFINITY;
    for h in mesh.outgoing(v) {
        shortest = shortest.min(mesh.edge_length(h.edge()));
        if mesh.face(h).is_some() {
            let [x, y] = [mesh.target(h), mesh.target(mesh.next(h))];
            let (px, py) = (mesh.position(x), mesh.position(y));
            inward += (px + py) * 0.5 - p;
            normal += (px - p).cross(py - p);
            turn += geom::angle_at(p, px, py);
        }
    }
    let open = ((std::f64::consts::TAU - turn) / std::f64::consts::PI).clamp(0.0, 1.0);
    // Across the side in the tangent plane: square to the boundary through
    // `v` (from the vertex before it to the one after), toward its fan.
    let [into, out] = sides::boundary_halfedges(mesh, v);
    let along = mesh.position(mesh.target(out)) - mesh.position(mesh.origin(into));
    let mut across = normal.cross(along).normalize_or_zero();
    if across.dot(inward) < 0.0 {
        across = -across;
    }
    p + across * opening.min(PART_SHARE * shortest) * open
}

#[cfg(test)]
mod tests;
