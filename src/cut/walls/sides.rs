//! The sides of the incisions: the cut edges (the boundary edges a
//! dissection made, [`SurfaceMesh::is_cut_edge`]) and the *slit points*, the
//! copies of one node of an incision.
//!
//! A node in the middle of an incision has two copies, one on each side
//! (Figure 5.5: c1′ and c2′); a node where incisions branch or cross has one
//! copy between each two of them; a node where an incision meets the
//! surface's boundary has two copies on that boundary. A node at the end of
//! an incision inside the skin, its *tip*, has one: its fan goes round it but
//! for the slit.
//!
//! ```text
//!        side A: a1 ── a2 ── a3
//!   tip ◄                          ► tip      (a_k and b_k: one slit point,
//!        side B: b1 ── b2 ── b3                at one position)
//! ```
//!
//! The copies of a node start at one position and move together (sliding
//! incision nodes move both copies the same fraction of their cut edges), so
//! they are told by position: two ends of cut edges closer than a tenth of
//! the shorter cut edge at either are one slit point.

use crate::mesh::{HalfEdgeId, SurfaceMesh, VertexId};
use glam::DVec3;
use rustc_hash::FxHashMap as HashMap;

/// The copies of two nodes closer than this fraction of the shortest cut
/// edge at either are one slit point.
pub(crate) const SAME_NODE: f64 = 0.1;

/// One node of the incisions: its copies on the sides.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SlitPoint {
    /// Its copies, in vertex order.
    pub members: Vec<VertexId>,
    /// An end of an incision inside the skin: one copy, both of whose
    /// boundary edges are cut and lead to one slit point. The walls close on
    /// it.
    pub tip: bool,
}

/// The sides of every incision of a mesh.
#[derive(Clone, Debug, Default)]
pub(crate) struct Sides {
    /// The boundary half-edge of each cut edge (the one with no face): the
    /// walls hang from these, each on the side its twin's face is.
    pub halfedges: Vec<HalfEdgeId>,
    /// The slit points.
    pub points: Vec<SlitPoint>,
    /// The slit point of each vertex on a side.
    pub point_of: HashMap<VertexId, usize>,
    /// The shortest cut edge at each slit point (at any of its copies).
    pub shortest: Vec<f64>,
    /// The longest cut edge at each slit point.
    pub longest: Vec<f64>,
}

impl Sides {
    /// The sides of the incisions of `mesh`, found from its cut edges (in
    /// time of the edges ever cut, not of the mesh).
    pub(crate) fn of(mesh: &SurfaceMesh) -> Self {
        let halfedges: Vec<HalfEdgeId> = mesh
            .cut_edges()
            .into_iter()
            .filter_map(|e| e.halfedges().into_iter().find(|&h| mesh.face(h).is_none()))
            .collect();
        // Each end of a cut edge, with the length of its shortest cut edge.
        let mut shortest: HashMap<VertexId, f64> = HashMap::default();
        let mut longest: HashMap<VertexId, f64> = HashMap::default();
        let mut order: Vec<VertexId> = Vec::new();
        for &h in &halfedges {
            let len = mesh.edge_length(h.edge());
            for v in [mesh.origin(h), mesh.target(h)] {
                let s = shortest.entry(v).or_insert_with(|| {
                    order.push(v);
                    f64::INFINITY
                });
                *s = s.min(len);
                let l = longest.entry(v).or_insert(0.0);
                *l = l.max(len);
            }
        }
        order.sort();
        let tolerance = |v: VertexId| SAME_NODE * shortest[&v];
        // Copies lie within a tolerance of each other: a grid of cells that
        // size finds them.
        let cell = order
            .iter()
            .map(|&v| tolerance(v))
            .fold(0.0f64, f64::max)
            .max(f64::MIN_POSITIVE);
        let key = |p: DVec3| (p / cell).floor().as_i64vec3().to_array();
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::default();
        for (i, &v) in order.iter().enumerate() {
            grid.entry(key(mesh.position(v))).or_default().push(i);
        }
        let mut parent: Vec<usize> = (0..order.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for (i, &v) in order.iter().enumerate() {
            let p = mesh.position(v);
            let [x, y, z] = key(p);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(near) = grid.get(&[x + dx, y + dy, z + dz]) else {
                            continue;
                        };
                        for &j in near {
                            let w = order[j];
                            if j <= i
                                || (mesh.position(w) - p).length() > tolerance(v).min(tolerance(w))
                                || mesh.find_halfedge(v, w).is_some()
                            {
                                continue;
                            }
                            let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                            parent[a.max(b)] = a.min(b);
                        }
                    }
                }
            }
        }
        let mut points: Vec<SlitPoint> = Vec::new();
        let mut point_shortest: Vec<f64> = Vec::new();
        let mut point_longest: Vec<f64> = Vec::new();
        let mut point_of = HashMap::with_capacity_and_hasher(order.len(), Default::default());
        let mut of_root: HashMap<usize, usize> = HashMap::default();
        for (i, &v) in order.iter().enumerate() {
            let r = root(&mut parent, i);
            let k = *of_root.entry(r).or_insert_with(|| {
                points.push(SlitPoint {
                    members: Vec::new(),
                    tip: false,
                });
                point_shortest.push(f64::INFINITY);
                point_longest.push(0.0);
                points.len() - 1
            });
            points[k].members.push(v);
            point_shortest[k] = point_shortest[k].min(shortest[&v]);
            point_longest[k] = point_longest[k].max(longest[&v]);
            point_of.insert(v, k);
        }
        // A tip: one copy, both of whose cut edges lead to one slit point
        // (the two copies of the node before it on either side). A single
        // copy whose cut edges lead to two different slit points is a
        // corner of a hole the cuts opened (a gap with no skin in it), and
        // gets walls and a floor like any other.
        for p in &mut points {
            if let [v] = p.members[..] {
                p.tip = tip_neighbours(mesh, v)
                    .is_some_and(|[a, b]| point_of.get(&a) == point_of.get(&b));
            }
        }
        Self {
            halfedges,
            points,
            point_of,
            shortest: point_shortest,
            longest: point_longest,
        }
    }
}

impl Sides {
    /// A number for vertex `v` as a corner in a crossing test: its own
    /// index, but where the sides are not parted (`opening` 0) the copies
    /// of one slit point, which lie on one another, share one (`base` plus
    /// the slit point's number), so that they count as one corner.
    pub(crate) fn corner_id(&self, v: VertexId, opening: f64, base: u32) -> u32 {
        match self.point_of.get(&v) {
            Some(&k) if opening == 0.0 => base + k as u32,
            _ => v.index() as u32,
        }
    }
}

/// The vertices before and after side vertex `v` along its boundary, if
/// both its boundary edges are cut: `v` is a tip if they are copies of one
/// node (one slit point).
pub(crate) fn tip_neighbours(mesh: &SurfaceMesh, v: VertexId) -> Option<[VertexId; 2]> {
    let [into, out] = boundary_halfedges(mesh, v);
    (mesh.is_cut_edge(into.edge()) && mesh.is_cut_edge(out.edge()))
        .then(|| [mesh.origin(into), mesh.target(out)])
}

/// The boundary half-edges into and out of boundary vertex `v`.
pub(crate) fn boundary_halfedges(mesh: &SurfaceMesh, v: VertexId) -> [HalfEdgeId; 2] {
    let out = mesh
        .outgoing(v)
        .find(|&h| mesh.face(h).is_none())
        .expect("a vertex on a side of an incision is on the boundary");
    [mesh.prev(out), out]
}
