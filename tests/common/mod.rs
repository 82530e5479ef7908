//! Fixture meshes and helpers shared by the integration tests.
#![allow(dead_code)]

pub mod app;
pub mod tube;

use bevy_incision::cut::Blade;
use bevy_incision::mesh::generate::SplitMix64;
use bevy_incision::mesh::{BuildOptions, SurfaceMesh, TriangleSoup};
use glam::{DVec2, DVec3};

pub fn p(x: f64, y: f64) -> DVec3 {
    DVec3::new(x, y, 0.0)
}

/// Asserts the mesh is valid, with the error in the message.
#[track_caller]
pub fn valid(mesh: &SurfaceMesh) {
    if let Err(e) = mesh.validate() {
        panic!("mesh invalid: {e}");
    }
}

/// The closed tetrahedron.
pub fn tetrahedron() -> SurfaceMesh {
    let pts = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
    ];
    SurfaceMesh::from_triangles(&pts, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).unwrap()
}

/// One triangle.
pub fn single_triangle() -> SurfaceMesh {
    SurfaceMesh::from_triangles(&[p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)], &[[0, 1, 2]]).unwrap()
}

/// Two triangles sharing the edge (0,0)–(2,0), with the quad non-convex at (2,0).
pub fn dart() -> SurfaceMesh {
    SurfaceMesh::from_triangles(
        &[p(0.0, 0.0), p(2.0, 0.0), p(1.0, 1.0), p(3.0, -0.5)],
        &[[0, 1, 2], [1, 0, 3]],
    )
    .unwrap()
}

/// The unit square split by its diagonal, with a texture seam along the
/// diagonal (the two triangles use different texture charts).
pub fn seamed_square() -> SurfaceMesh {
    let soup = TriangleSoup {
        positions: vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        corner_uvs: Some(vec![
            [
                DVec2::new(0.0, 0.0),
                DVec2::new(0.5, 0.0),
                DVec2::new(0.5, 0.5),
            ],
            [
                DVec2::new(0.5, 0.5),
                DVec2::new(1.0, 1.0),
                DVec2::new(0.5, 1.0),
            ],
        ]),
    };
    SurfaceMesh::from_soup(&soup, Default::default()).unwrap()
}

/// A fan around a centre node at the origin whose rim is concave, so that
/// collapsing the centre onto the rim node at (1, 0) would invert a triangle.
pub fn concave_fan() -> SurfaceMesh {
    SurfaceMesh::from_triangles(
        &[
            p(0.0, 0.0),
            p(1.0, 0.0),
            p(0.5, 0.2),
            p(0.5, 0.6),
            p(-1.0, 0.0),
            p(0.0, -1.0),
        ],
        &[[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5], [0, 5, 1]],
    )
    .unwrap()
}

/// The vertex at `pos`.
pub fn vertex_at(mesh: &SurfaceMesh, pos: DVec3) -> bevy_incision::mesh::VertexId {
    mesh.vertices()
        .find(|&v| mesh.position(v) == pos)
        .unwrap_or_else(|| panic!("no vertex at {pos}"))
}

/// The edge between the vertices at `a` and `b`.
pub fn edge_between(mesh: &SurfaceMesh, a: DVec3, b: DVec3) -> bevy_incision::mesh::EdgeId {
    let (va, vb) = (vertex_at(mesh, a), vertex_at(mesh, b));
    mesh.find_halfedge(va, vb).expect("edge exists").edge()
}

/// The half-edge from the vertex at `a` to the one at `b`.
pub fn halfedge_between(mesh: &SurfaceMesh, a: DVec3, b: DVec3) -> bevy_incision::mesh::HalfEdgeId {
    let (va, vb) = (vertex_at(mesh, a), vertex_at(mesh, b));
    mesh.find_halfedge(va, vb).expect("edge exists")
}

/// Total area of the live faces.
pub fn total_area(mesh: &SurfaceMesh) -> f64 {
    mesh.faces().map(|f| mesh.face_area(f)).sum()
}

/// A canonical description of the mesh's triangles by corner positions, for
/// comparing meshes regardless of handles.
pub fn triangle_set(mesh: &SurfaceMesh) -> Vec<[[u64; 3]; 3]> {
    corner_set(mesh.faces().map(|f| {
        mesh.face_positions(f)
            .map(|q| q.to_array().map(f64::to_bits))
    }))
}

/// A one-mesh glTF with an embedded base64 buffer: primitive `mode` (4 =
/// triangles, 1 = lines), the node translated by `translation`.
pub fn gltf_json(
    mode: u32,
    positions: &[[f32; 3]],
    indices: &[u16],
    translation: [f32; 3],
) -> String {
    use base64::Engine;
    let mut bytes = Vec::new();
    for q in positions {
        for c in q {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    let pos_len = bytes.len();
    for i in indices {
        bytes.extend_from_slice(&i.to_le_bytes());
    }
    while bytes.len() % 4 != 0 {
        bytes.push(0);
    }
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for q in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let [tx, ty, tz] = translation;
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"translation":[{tx},{ty},{tz}]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"mode":{mode}}}]}}],
"buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{b64}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pos_len}}},{{"buffer":0,"byteOffset":{pos_len},"byteLength":{ilen}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"VEC3","min":[{l0},{l1},{l2}],"max":[{h0},{h1},{h2}]}},
{{"bufferView":1,"componentType":5123,"count":{ni},"type":"SCALAR"}}]}}"#,
        len = bytes.len(),
        ilen = indices.len() * 2,
        n = positions.len(),
        ni = indices.len(),
        l0 = lo[0],
        l1 = lo[1],
        l2 = lo[2],
        h0 = hi[0],
        h1 = hi[1],
        h2 = hi[2],
    )
}

/// A blade of random orientation and length tumbling along a straight-ish
/// path through the box around `centre`: it strikes ridges sideways, lies
/// along the surface, passes through it several times at once.
pub fn tumble(rng: &mut SplitMix64, steps: usize, centre: DVec3, size: f64) -> Vec<Blade> {
    let r = |rng: &mut SplitMix64| rng.next_f64() * 2.0 - 1.0;
    let mut at = centre + DVec3::new(r(rng), r(rng), r(rng)) * size;
    let mut dir = DVec3::new(r(rng), r(rng), r(rng)).normalize_or(DVec3::X);
    let vel = DVec3::new(r(rng), r(rng), r(rng)) * size * 0.03;
    let spin = DVec3::new(r(rng), r(rng), r(rng)) * 0.05;
    let len = size * (0.5 + rng.next_f64());
    (0..steps)
        .map(|_| {
            at += vel + DVec3::new(r(rng), r(rng), r(rng)) * size * 0.005;
            dir = (dir + spin.cross(dir)).normalize();
            Blade::new(at + dir * len, at - dir * len)
        })
        .collect()
}

/// Triangles (each a corner triple, rounded by the caller) as a set:
/// each started from its least corner, keeping its orientation, sorted.
pub fn corner_set<T: Ord + Copy>(triangles: impl Iterator<Item = [T; 3]>) -> Vec<[T; 3]> {
    let mut out: Vec<[T; 3]> = triangles
        .map(|r| {
            let k = (0..3).min_by_key(|&k| r[k]).unwrap_or(0);
            [r[k], r[(k + 1) % 3], r[(k + 2) % 3]]
        })
        .collect();
    out.sort_unstable();
    out
}

/// The arm scene's limb: an open tube along x, 4 long and of radius 0.45,
/// `rings` × `around` quads, its seam welded.
pub fn arm_tube(rings: usize, around: usize) -> SurfaceMesh {
    let mut positions = Vec::new();
    for i in 0..=rings {
        let x = 4.0 * i as f64 / rings as f64;
        for k in 0..around {
            let a = std::f64::consts::TAU * k as f64 / around as f64;
            positions.push(DVec3::new(x, 0.45 * a.cos(), 0.45 * a.sin()));
        }
    }
    let at = |i: usize, k: usize| (i * around + k % around) as u32;
    let mut triangles = Vec::new();
    for i in 0..rings {
        for k in 0..around {
            let (a, b, c, d) = (at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k + 1));
            triangles.extend([[a, c, b], [a, d, c]]);
        }
    }
    SurfaceMesh::from_soup(
        &TriangleSoup {
            positions,
            triangles,
            corner_uvs: None,
        },
        BuildOptions::default(),
    )
    .expect("the tube builds")
}
