//! Building a [`SurfaceMesh`] from indexed triangles, with typed errors for
//! every kind of bad input.

use super::{EdgeId, FaceId, HalfEdgeId, MeshError, SurfaceMesh, VertexId};
use crate::geom;
use glam::{DVec2, DVec3};
use std::collections::HashMap;
use std::collections::hash_map::Entry;

/// Indexed triangles with optional per-corner texture coordinates: the common
/// input of every loader.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleSoup {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`, counter-clockwise seen from the
    /// side the surface faces.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates of each triangle's three corners, if any.
    pub corner_uvs: Option<Vec<[DVec2; 3]>>,
}

impl TriangleSoup {
    /// Triangles with one texture coordinate per vertex (`uvs[i]` for
    /// `positions[i]`).
    pub fn with_vertex_uvs(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>, uvs: &[DVec2]) -> Self {
        let corner_uvs = triangles
            .iter()
            .map(|t| t.map(|i| uvs.get(i as usize).copied().unwrap_or(DVec2::ZERO)))
            .collect();
        Self {
            positions,
            triangles,
            corner_uvs: Some(corner_uvs),
        }
    }
}

/// Options for [`SurfaceMesh::from_soup`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildOptions {
    /// Weld vertices with exactly the same position into one vertex for
    /// topology (their texture coordinates stay per corner). Meshes exported
    /// for rendering split vertices at texture seams and hard edges; welding
    /// makes them one connected surface again. Default `true`.
    pub weld_by_position: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            weld_by_position: true,
        }
    }
}

fn position_key(p: DVec3) -> [u64; 3] {
    // +0.0 and -0.0 weld together.
    p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

impl SurfaceMesh {
    /// Builds a mesh from indexed triangles (no texture coordinates).
    pub fn from_triangles(positions: &[DVec3], triangles: &[[u32; 3]]) -> Result<Self, MeshError> {
        Self::from_soup(
            &TriangleSoup {
                positions: positions.to_vec(),
                triangles: triangles.to_vec(),
                corner_uvs: None,
            },
            BuildOptions::default(),
        )
    }

    /// Builds a mesh from a [`TriangleSoup`], checking it on the way: empty
    /// input, indices out of range, non-finite data, zero-area, duplicate and
    /// folded triangles, edges with three or more triangles, non-manifold
    /// vertices and inconsistent orientation each give their own
    /// [`MeshError`]. Vertices no triangle uses are dropped.
    pub fn from_soup(soup: &TriangleSoup, options: BuildOptions) -> Result<Self, MeshError> {
        if soup.triangles.is_empty() {
            return Err(MeshError::Empty {
                what: "no triangles",
            });
        }
        if soup.positions.is_empty() {
            return Err(MeshError::Empty {
                what: "no vertices",
            });
        }
        let n = soup.positions.len();
        for (t, tri) in soup.triangles.iter().enumerate() {
            for (corner, &i) in tri.iter().enumerate() {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        corner,
                        index: i,
                        vertex_count: n,
                    });
                }
            }
        }
        for tri in &soup.triangles {
            for &i in tri {
                let p = soup.positions[i as usize];
                if !p.is_finite() {
                    return Err(MeshError::NonFinitePosition {
                        vertex: i as usize,
                        position: p.to_array(),
                    });
                }
            }
        }
        if let Some(uvs) = &soup.corner_uvs {
            if uvs.len() != soup.triangles.len() {
                return Err(MeshError::MissingAttribute {
                    attribute: "texture coordinate (one per triangle corner)",
                });
            }
            for (t, c) in uvs.iter().enumerate() {
                if let Some(corner) = c.iter().position(|uv| !uv.is_finite()) {
                    return Err(MeshError::NonFiniteUv {
                        triangle: t,
                        corner,
                    });
                }
            }
        }

        // Weld by position; `rep[w]` is the first input index of welded vertex w.
        let mut welded = vec![u32::MAX; n];
        let mut rep: Vec<usize> = Vec::new();
        let mut by_key: HashMap<[u64; 3], u32> = HashMap::new();
        for tri in &soup.triangles {
            for &i in tri {
                let i = i as usize;
                if welded[i] != u32::MAX {
                    continue;
                }
                let next = rep.len() as u32;
                let w = if options.weld_by_position {
                    *by_key
                        .entry(position_key(soup.positions[i]))
                        .or_insert(next)
                } else {
                    next
                };
                if w == next {
                    rep.push(i);
                }
                welded[i] = w;
            }
        }
        let tris: Vec<[u32; 3]> = soup
            .triangles
            .iter()
            .map(|t| t.map(|i| welded[i as usize]))
            .collect();
        let pos = |w: u32| soup.positions[rep[w as usize]];

        // Zero-area, duplicate and planar-folded triangles.
        let mut seen_tri: HashMap<[u32; 3], usize> = HashMap::new();
        for (t, tri) in tris.iter().enumerate() {
            let [a, b, c] = tri.map(pos);
            if tri[0] == tri[1]
                || tri[1] == tri[2]
                || tri[0] == tri[2]
                || geom::is_degenerate_triangle(a, b, c)
            {
                return Err(MeshError::ZeroAreaTriangle {
                    triangle: t,
                    vertices: soup.triangles[t],
                });
            }
            if geom::has_degenerate_angle(a, b, c) {
                return Err(MeshError::SliverTriangle {
                    triangle: t,
                    vertices: soup.triangles[t],
                    angles_deg: geom::triangle_angles(a, b, c).map(f64::to_degrees),
                });
            }
            let mut key = *tri;
            key.sort();
            if let Some(&first) = seen_tri.get(&key) {
                return Err(MeshError::DuplicateTriangle { first, second: t });
            }
            seen_tri.insert(key, t);
        }

        // Edge use: three or more triangles, then orientation.
        let mut undirected: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                undirected.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        let mut bad: Vec<(&(u32, u32), &Vec<usize>)> =
            undirected.iter().filter(|(_, ts)| ts.len() > 2).collect();
        if !bad.is_empty() {
            bad.sort();
            let (&(a, b), ts) = bad[0];
            return Err(MeshError::NonManifoldEdge {
                a: rep[a as usize],
                b: rep[b as usize],
                triangles: ts.clone(),
            });
        }
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if let Some(&first) = directed.get(&(a, b)) {
                    return Err(MeshError::InconsistentOrientation {
                        a: rep[a as usize],
                        b: rep[b as usize],
                        first,
                        second: t,
                    });
                }
                directed.insert((a, b), t);
            }
        }

        // In the plane, a triangle wound against the others is folded over them.
        if tris.iter().all(|t| t.iter().all(|&w| pos(w).z == 0.0)) {
            let sign = |t: &[u32; 3]| {
                let [a, b, c] = t.map(|w| pos(w).truncate());
                geom::orient2d(a, b, c).signum()
            };
            let first = sign(&tris[0]);
            if let Some(t) = tris.iter().position(|t| sign(t) != first) {
                return Err(MeshError::InvertedTriangle { triangle: t });
            }
        }

        // Build the half-edge structure.
        let mut mesh = SurfaceMesh {
            has_uvs: soup.corner_uvs.is_some(),
            ..Default::default()
        };
        mesh.reserve(rep.len(), undirected.len(), tris.len());
        let verts: Vec<VertexId> = rep
            .iter()
            .map(|&i| mesh.alloc_vertex(soup.positions[i]))
            .collect();
        let mut edge_of: HashMap<(u32, u32), EdgeId> = HashMap::with_capacity(undirected.len());
        for (t, tri) in tris.iter().enumerate() {
            let mut hs = [HalfEdgeId(0); 3];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let h = match edge_of.entry((a.min(b), a.max(b))) {
                    Entry::Occupied(o) => {
                        let e = *o.get();
                        let h0 = e.halfedge();
                        if mesh.origin(h0) == verts[a as usize] {
                            h0
                        } else {
                            h0.twin()
                        }
                    }
                    Entry::Vacant(slot) => {
                        let e = mesh.alloc_edge();
                        slot.insert(e);
                        let [h0, h1] = e.halfedges();
                        mesh.set_origin(h0, verts[a as usize]);
                        mesh.set_origin(h1, verts[b as usize]);
                        h0
                    }
                };
                hs[k] = h;
                if let Some(uvs) = &soup.corner_uvs {
                    mesh.set_corner_uv(h, uvs[t][k]);
                }
            }
            let f: FaceId = mesh.alloc_face(hs[0]);
            mesh.make_triangle(f, hs);
        }
        // Boundary loops: a boundary half-edge a→b continues with the boundary
        // half-edge leaving b; two of those at one vertex is a non-manifold vertex.
        let mut boundary_out: HashMap<VertexId, HalfEdgeId> = HashMap::new();
        let boundary: Vec<HalfEdgeId> = mesh
            .halfedges()
            .filter(|&h| mesh.face(h).is_none())
            .collect();
        for &h in &boundary {
            let v = mesh.origin(h);
            if boundary_out.insert(v, h).is_some() {
                let w = rep[verts.iter().position(|&x| x == v).unwrap()];
                return Err(MeshError::NonManifoldVertex {
                    vertex: w,
                    position: soup.positions[w].to_array(),
                });
            }
        }
        for &h in &boundary {
            let next = boundary_out[&mesh.target(h)];
            mesh.link(h, next);
        }
        // Anchors, then one fan per vertex.
        for h in mesh.halfedges().collect::<Vec<_>>() {
            let v = mesh.origin(h);
            let current = mesh.vertices[v.index()].halfedge;
            if current == super::INVALID_HALFEDGE || mesh.face(h).is_none() {
                mesh.vertices[v.index()].halfedge = h;
            }
        }
        let mut outgoing = vec![0usize; mesh.vertices.len()];
        for h in mesh.halfedges() {
            outgoing[mesh.origin(h).index()] += 1;
        }
        for (w, &v) in verts.iter().enumerate() {
            if mesh.outgoing(v).count() != outgoing[v.index()] {
                let i = rep[w];
                return Err(MeshError::NonManifoldVertex {
                    vertex: i,
                    position: soup.positions[i].to_array(),
                });
            }
        }
        mesh.validate()?;
        Ok(mesh)
    }

    /// The mesh as indexed triangles with per-corner texture coordinates (live
    /// elements only, in handle order). Returns the soup and, for each soup
    /// vertex, the vertex it came from.
    pub fn to_soup(&self) -> (TriangleSoup, Vec<VertexId>) {
        let mut index = vec![u32::MAX; self.vertex_capacity()];
        let mut positions = Vec::with_capacity(self.vertex_count());
        let mut origin = Vec::with_capacity(self.vertex_count());
        for v in self.vertices() {
            index[v.index()] = positions.len() as u32;
            positions.push(self.position(v));
            origin.push(v);
        }
        let mut triangles = Vec::with_capacity(self.face_count());
        let mut uvs = Vec::with_capacity(self.face_count());
        for f in self.faces() {
            triangles.push(self.face_vertices(f).map(|v| index[v.index()]));
            uvs.push(self.face_uvs(f));
        }
        (
            TriangleSoup {
                positions,
                triangles,
                corner_uvs: self.has_uvs.then_some(uvs),
            },
            origin,
        )
    }
}
