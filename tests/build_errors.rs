//! One test per kind of bad input: each gets its own typed error, never a
//! panic, and the message says where.

mod common;
use bevy_incision::mesh::io::{load, obj_soup_from_bytes};
use bevy_incision::mesh::{BuildOptions, MeshError, SurfaceMesh, TriangleSoup};
use common::p;
use glam::{DVec2, DVec3};
use std::path::Path;

fn build(positions: &[DVec3], triangles: &[[u32; 3]]) -> Result<SurfaceMesh, MeshError> {
    SurfaceMesh::from_triangles(positions, triangles)
}

fn square() -> Vec<DVec3> {
    vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]
}

#[test]
fn empty_mesh() {
    assert!(matches!(build(&[], &[]), Err(MeshError::Empty { .. })));
    assert!(matches!(
        build(&square(), &[]),
        Err(MeshError::Empty { .. })
    ));
}

#[test]
fn index_out_of_range() {
    let err = build(&square(), &[[0, 1, 7]]).unwrap_err();
    match &err {
        MeshError::IndexOutOfRange {
            triangle: 0,
            corner: 2,
            index: 7,
            vertex_count: 4,
        } => {}
        other => panic!("wrong error {other:?}"),
    }
    assert!(err.to_string().contains("triangle 0"));
}

#[test]
fn nan_or_infinite_coordinate() {
    let mut pts = square();
    pts[2].y = f64::NAN;
    let err = build(&pts, &[[0, 1, 2]]).unwrap_err();
    assert!(
        matches!(err, MeshError::NonFinitePosition { vertex: 2, .. }),
        "{err:?}"
    );
    pts[2].y = f64::INFINITY;
    assert!(matches!(
        build(&pts, &[[0, 1, 2]]),
        Err(MeshError::NonFinitePosition { vertex: 2, .. })
    ));
}

#[test]
fn nan_texture_coordinate() {
    let soup = TriangleSoup {
        positions: square(),
        triangles: vec![[0, 1, 2]],
        corner_uvs: Some(vec![[DVec2::ZERO, DVec2::NAN, DVec2::ONE]]),
    };
    assert!(matches!(
        SurfaceMesh::from_soup(&soup, BuildOptions::default()),
        Err(MeshError::NonFiniteUv {
            triangle: 0,
            corner: 1
        })
    ));
}

#[test]
fn sliver_triangle() {
    // The fourth corner is 10⁻⁷ from the line of the first triangle's base:
    // not zero area, but an angle within rounding of 0°.
    let pts = vec![p(0.0, 0.0), p(2.0, 0.0), p(1.0, 1.0), p(1.0, -1e-7)];
    match build(&pts, &[[0, 1, 2], [0, 3, 1]]) {
        Err(
            e @ MeshError::SliverTriangle {
                triangle: 1,
                angles_deg,
                ..
            },
        ) => {
            assert!(angles_deg.iter().any(|&a| a > 179.99), "{angles_deg:?}");
            assert!(e.to_string().contains("dissolve"), "{e}");
        }
        other => panic!("expected a sliver, got {other:?}"),
    }
    // A thin triangle that is not within rounding of flat is accepted.
    let pts = vec![p(0.0, 0.0), p(2.0, 0.0), p(1.0, 1.0), p(1.0, -1e-3)];
    build(&pts, &[[0, 1, 2], [0, 3, 1]]).unwrap();
}

#[test]
fn zero_area_triangle() {
    let pts = vec![p(0.0, 0.0), p(1.0, 0.0), p(2.0, 0.0), p(0.0, 1.0)];
    assert!(matches!(
        build(&pts, &[[0, 1, 3], [1, 2, 0]]),
        Err(MeshError::ZeroAreaTriangle { triangle: 1, .. })
    ));
    // A repeated corner.
    assert!(matches!(
        build(&pts, &[[0, 0, 3]]),
        Err(MeshError::ZeroAreaTriangle { triangle: 0, .. })
    ));
    // Also on a 3D surface.
    let pts3 = vec![DVec3::ZERO, DVec3::ONE, DVec3::ONE * 2.0];
    assert!(matches!(
        build(&pts3, &[[0, 1, 2]]),
        Err(MeshError::ZeroAreaTriangle { .. })
    ));
}

#[test]
fn duplicate_triangle() {
    assert!(matches!(
        build(&square(), &[[0, 1, 2], [0, 2, 3], [1, 2, 0]]),
        Err(MeshError::DuplicateTriangle {
            first: 0,
            second: 2
        })
    ));
}

#[test]
fn edge_shared_by_three_triangles() {
    let pts = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.5, 1.0, 0.0),
        DVec3::new(0.5, -1.0, 0.0),
        DVec3::new(0.5, 0.0, 1.0),
    ];
    let err = build(&pts, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap_err();
    match &err {
        MeshError::NonManifoldEdge { a, b, triangles } => {
            assert_eq!((*a.min(b), *a.max(b)), (0, 1));
            assert_eq!(triangles.len(), 3);
        }
        other => panic!("wrong error {other:?}"),
    }
}

#[test]
fn non_manifold_vertex_bowtie() {
    // Two triangles touching at one vertex (two boundary gaps there).
    let pts = vec![
        p(0.0, 0.0),
        p(1.0, -1.0),
        p(1.0, 1.0),
        p(-1.0, 1.0),
        p(-1.0, -1.0),
    ];
    let err = build(&pts, &[[0, 1, 2], [0, 3, 4]]).unwrap_err();
    assert!(
        matches!(err, MeshError::NonManifoldVertex { vertex: 0, .. }),
        "{err:?}"
    );
}

#[test]
fn non_manifold_vertex_two_closed_cones() {
    // Two tetrahedra sharing one vertex: no boundary, but two fans.
    let pts = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(-1.0, 0.0, 0.0),
        DVec3::new(0.0, -1.0, 0.0),
        DVec3::new(0.0, 0.0, -1.0),
    ];
    let tet = |a: u32, b: u32, c: u32, d: u32| [[a, c, b], [a, b, d], [b, c, d], [c, a, d]];
    let mut tris = tet(0, 1, 2, 3).to_vec();
    tris.extend(tet(0, 4, 6, 5));
    let err = build(&pts, &tris).unwrap_err();
    assert!(
        matches!(err, MeshError::NonManifoldVertex { vertex: 0, .. }),
        "{err:?}"
    );
}

#[test]
fn inconsistent_orientation() {
    let err = build(&square(), &[[0, 1, 2], [0, 3, 2]]).unwrap_err();
    assert!(
        matches!(err, MeshError::InconsistentOrientation { .. }),
        "{err:?}"
    );
}

#[test]
fn folded_planar_triangle() {
    // Consistent winding topologically, but the second triangle is folded over
    // the first in the plane.
    let pts = vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0), p(0.2, 0.2)];
    let err = build(&pts, &[[0, 1, 2], [1, 0, 3]]).unwrap_err();
    assert!(
        matches!(err, MeshError::InvertedTriangle { triangle: 1 }),
        "{err:?}"
    );
}

#[test]
fn unreadable_file() {
    let err = load("/nonexistent/skin.obj").unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/skin.obj"));
}

#[test]
fn unsupported_format() {
    assert!(matches!(
        load("skin.stl"),
        Err(MeshError::UnsupportedFormat { .. })
    ));
}

#[test]
fn malformed_obj() {
    let err = obj_soup_from_bytes(
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n",
        Path::new("bad.obj"),
    )
    .unwrap_err();
    assert!(matches!(err, MeshError::Malformed { .. }), "{err:?}");
    assert!(err.to_string().contains("bad.obj"));
}

#[test]
fn malformed_gltf() {
    let dir = std::env::temp_dir().join("bevy_incision_malformed_gltf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.gltf");
    std::fs::write(&path, b"{ \"asset\": { \"version\": 2 ").unwrap();
    let err = load(&path).unwrap_err();
    assert!(matches!(err, MeshError::Malformed { .. }), "{err:?}");
    let glb = dir.join("bad.glb");
    std::fs::write(&glb, b"glTF\x02\x00\x00\x00garbage").unwrap();
    assert!(matches!(load(&glb), Err(MeshError::Malformed { .. })));
}

#[test]
fn non_triangle_primitive_in_gltf() {
    let dir = std::env::temp_dir().join("bevy_incision_lines_gltf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lines.gltf");
    std::fs::write(
        &path,
        common::gltf_json(1, &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], &[0, 1], [0.0; 3]),
    )
    .unwrap();
    let err = load(&path).unwrap_err();
    assert!(
        matches!(err, MeshError::NonTrianglePrimitive { .. }),
        "{err:?}"
    );
}
