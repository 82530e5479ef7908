//! Mesh files written to hurt the game that loads them (issue 14): buffers
//! outside the file's folder, node cycles, accessors past their data,
//! indices out of range, short buffers, sparse accessors, non-triangle
//! primitives, OBJ faces past their vertices and a million-sided polygon.
//! Each is a typed error, never a panic, a hang or an unbounded allocation.

use bevy_incision::mesh::MeshError;
use bevy_incision::mesh::io::load_soup;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

mod common;

/// A fresh folder for one test's files.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "bevy_incision_hostile_{name}_{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A valid two-triangle glTF as JSON, to spoil.
fn square() -> Value {
    let text = common::gltf_json(
        4,
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        &[0, 1, 2, 0, 2, 3],
        [0.0; 3],
    );
    serde_json::from_str(&text).unwrap()
}

fn write(dir: &Path, name: &str, gltf: &Value) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, gltf.to_string()).unwrap();
    path
}

/// The square's buffer as bytes (decoded from its data URI).
fn buffer_bytes(gltf: &Value) -> Vec<u8> {
    use base64::Engine;
    let uri = gltf["buffers"][0]["uri"].as_str().unwrap();
    let b64 = uri.split_once(";base64,").unwrap().1;
    base64::engine::general_purpose::STANDARD
        .decode(b64)
        .unwrap()
}

#[test]
fn the_valid_square_loads() {
    let dir = folder("valid");
    let soup = load_soup(write(&dir, "square.gltf", &square())).unwrap();
    assert_eq!(soup.triangles.len(), 2);
}

#[test]
fn a_buffer_may_name_only_files_inside_the_folder_of_its_gltf() {
    let dir = folder("uris");
    let bytes = buffer_bytes(&square());
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(dir.join("square.bin"), &bytes).unwrap();
    // A secret beside the folder, which a hostile file would like to read.
    std::fs::write(dir.parent().unwrap().join("secret.bin"), &bytes).unwrap();
    let with_uri = |uri: &str| {
        let mut g = square();
        g["buffers"][0]["uri"] = json!(uri);
        g
    };
    for uri in [
        "square.bin",
        "./square.bin",
        "sub/../square.bin",
        "sub%2F..%2Fsquare.bin",
    ] {
        let soup = load_soup(write(&dir, "inside.gltf", &with_uri(uri)));
        assert_eq!(soup.unwrap().triangles.len(), 2, "{uri}");
    }
    let secret = dir.parent().unwrap().join("secret.bin");
    for uri in [
        "../secret.bin",
        "sub/../../secret.bin",
        "%2e%2e/secret.bin",
        "..\\secret.bin",
        secret.to_str().unwrap(),
        "file:///etc/passwd",
        "http://example.com/square.bin",
        "C:\\secret.bin",
        "",
        "%zz",
    ] {
        match load_soup(write(&dir, "outside.gltf", &with_uri(uri))) {
            Err(MeshError::UriOutsideFolder { uri: named, .. }) => assert_eq!(named, uri),
            other => panic!("{uri}: {other:?}"),
        }
    }
}

#[test]
fn a_node_hierarchy_with_a_cycle_is_an_error_not_a_hang() {
    let dir = folder("cycle");
    let mut g = square();
    g["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    let err = load_soup(write(&dir, "cycle.gltf", &g)).unwrap_err();
    assert!(matches!(err, MeshError::NodeCycle { .. }), "{err:?}");
    // A node with two parents.
    g["scenes"] = json!([{"nodes": [0, 1]}]);
    g["nodes"] = json!([{"children": [2]}, {"children": [2]}, {"mesh": 0}]);
    let err = load_soup(write(&dir, "two_parents.gltf", &g)).unwrap_err();
    assert!(
        matches!(err, MeshError::NodeCycle { node: 2, .. }),
        "{err:?}"
    );
}

#[test]
fn accessors_and_views_that_read_past_their_data_are_errors() {
    let dir = folder("bounds");
    // More positions than the view holds.
    let mut g = square();
    g["accessors"][0]["count"] = json!(4000);
    let err = load_soup(write(&dir, "count.gltf", &g)).unwrap_err();
    assert!(
        matches!(err, MeshError::AccessorOutOfBounds { accessor: 0, .. }),
        "{err:?}"
    );
    // An offset past the view.
    let mut g = square();
    g["accessors"][1]["byteOffset"] = json!(1000);
    let err = load_soup(write(&dir, "offset.gltf", &g)).unwrap_err();
    assert!(
        matches!(err, MeshError::AccessorOutOfBounds { accessor: 1, .. }),
        "{err:?}"
    );
    // A view past its buffer.
    let mut g = square();
    g["bufferViews"][1]["byteLength"] = json!(100_000);
    g["accessors"][1]["count"] = json!(50_000);
    let err = load_soup(write(&dir, "view.gltf", &g)).unwrap_err();
    assert!(
        matches!(err, MeshError::AccessorOutOfBounds { .. }),
        "{err:?}"
    );
    // A count so large that its byte size overflows.
    let mut g = square();
    g["accessors"][0]["count"] = json!(u64::MAX / 2);
    assert!(load_soup(write(&dir, "huge.gltf", &g)).is_err());
}

#[test]
fn a_buffer_shorter_than_it_claims_indices_out_of_range_sparse_and_lines_are_errors() {
    let dir = folder("misc");
    let mut g = square();
    g["buffers"][0]["byteLength"] = json!(10_000);
    g["bufferViews"][1]["byteLength"] = json!(9000);
    let err = load_soup(write(&dir, "short.gltf", &g)).unwrap_err();
    assert!(matches!(err, MeshError::Malformed { .. }), "{err:?}");

    let text = common::gltf_json(
        4,
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        &[0, 1, 2, 0, 2, 9],
        [0.0; 3],
    );
    let path = dir.join("index.gltf");
    std::fs::write(&path, text).unwrap();
    match load_soup(&path) {
        Err(MeshError::IndexOutOfRange {
            triangle: 1,
            corner: 2,
            index: 9,
            vertex_count: 4,
        }) => {}
        other => panic!("{other:?}"),
    }

    let mut g = square();
    g["accessors"][0]["sparse"] = json!({
        "count": 1,
        "indices": {"bufferView": 1, "componentType": 5123},
        "values": {"bufferView": 0}
    });
    let err = load_soup(write(&dir, "sparse.gltf", &g)).unwrap_err();
    assert!(
        matches!(err, MeshError::SparseAccessor { accessor: 0, .. }),
        "{err:?}"
    );

    let mut g = square();
    g["meshes"][0]["primitives"][0]["mode"] = json!(1);
    let err = load_soup(write(&dir, "lines.gltf", &g)).unwrap_err();
    assert!(
        matches!(err, MeshError::NonTrianglePrimitive { .. }),
        "{err:?}"
    );
}

fn obj(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn obj_faces_past_their_vertices_or_texture_coordinates_are_errors() {
    let dir = folder("obj");
    let square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let faces = obj(&dir, "faces.obj", &format!("{square}f 1 2 3\nf 1 3 9\n"));
    let err = bevy_incision::mesh::io::load(&faces).unwrap_err();
    assert!(
        matches!(&err, MeshError::Malformed { message, .. } if message.contains("out of bounds")),
        "{err:?}"
    );
    let negative = obj(
        &dir,
        "negative.obj",
        &format!("{square}f 1 2 3\nf -1 -9 3\n"),
    );
    assert!(bevy_incision::mesh::io::load(&negative).is_err());
    let texture = obj(
        &dir,
        "texture.obj",
        &format!("{square}vt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/7\n"),
    );
    let err = bevy_incision::mesh::io::load(&texture).unwrap_err();
    assert!(
        matches!(&err, MeshError::Malformed { message, .. } if message.contains("texcoord")),
        "{err:?}"
    );
}

#[test]
fn a_million_sided_polygon_is_read_without_a_hang() {
    let dir = folder("polygon");
    let n = 1_000_000;
    let mut text = String::with_capacity(40 * n);
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        text.push_str(&format!("v {} {} 0\n", a.cos(), a.sin()));
    }
    text.push('f');
    for k in 1..=n {
        text.push_str(&format!(" {k}"));
    }
    text.push('\n');
    let path = obj(&dir, "polygon.obj", &text);
    // Fanned into a million triangles too thin for their area to round
    // above zero: refused as such by the strict loader, with the triangle
    // named.
    let soup = load_soup(&path).unwrap();
    assert_eq!(soup.triangles.len(), n - 2);
    let err = bevy_incision::mesh::io::load_strict(&path).unwrap_err();
    assert!(
        matches!(
            err,
            MeshError::SliverTriangle { .. } | MeshError::ZeroAreaTriangle { .. }
        ),
        "{err:?}"
    );
}

#[test]
fn a_labelled_mesh_loads_though_another_mesh_of_the_file_is_bad() {
    // The square, placed 2 up by its node, beside a second mesh whose
    // accessor reads past its buffer: the file as a whole is refused, the
    // square named by Bevy's label loads, in its own coordinates.
    let mut gltf: Value = serde_json::from_str(&common::gltf_json(
        4,
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        &[0, 1, 2, 0, 2, 3],
        [0.0, 0.0, 2.0],
    ))
    .unwrap();
    let mut past = gltf["accessors"][0].clone();
    past["count"] = json!(1000);
    gltf["accessors"].as_array_mut().unwrap().push(past);
    gltf["meshes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"primitives": [{"attributes": {"POSITION": 2}, "mode": 4}]}));
    gltf["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"mesh": 1}));
    gltf["scenes"][0]["nodes"] = json!([0, 1]);
    let dir = folder("labelled");
    let path = write(&dir, "two.gltf", &gltf);
    let labelled = |label: &str| load_soup(format!("{}#{label}", path.display()));
    assert!(matches!(
        load_soup(&path),
        Err(MeshError::AccessorOutOfBounds { .. })
    ));
    assert!(matches!(
        labelled("Scene0"),
        Err(MeshError::AccessorOutOfBounds { .. })
    ));
    for label in ["Mesh0", "Mesh0/Primitive0"] {
        let soup = labelled(label).unwrap();
        assert_eq!(soup.triangles.len(), 2, "{label}");
        assert!(soup.positions.iter().all(|p| p.z == 0.0), "{label}");
    }
    assert!(matches!(
        labelled("Mesh1"),
        Err(MeshError::AccessorOutOfBounds { .. })
    ));
    for label in ["Mesh7", "Mesh0/Primitive3", "Scene2", "Node0", "Mesh"] {
        let e = labelled(label).unwrap_err();
        assert!(matches!(e, MeshError::NoSuchLabel { .. }), "{label}: {e}");
        assert!(e.to_string().contains("Mesh0..Mesh1"), "{e}");
    }
}

#[test]
fn a_file_with_doubled_and_degenerate_triangles_loads_repaired_and_says_so() {
    // Issue 29: the loaders repair what an exporter leaves, and the strict
    // loader still names the first defect.
    let dir = folder("repair");
    let text = common::gltf_json(
        4,
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        &[0, 1, 2, 0, 2, 3, 0, 2, 3, 1, 1, 2],
        [0.0; 3],
    );
    let path = dir.join("doubled.gltf");
    std::fs::write(&path, text).unwrap();
    let strict = bevy_incision::mesh::io::load_strict(&path).unwrap_err();
    assert!(
        matches!(
            strict,
            MeshError::DuplicateTriangle {
                first: 1,
                second: 2
            }
        ),
        "{strict:?}"
    );
    let (mesh, report) = bevy_incision::mesh::io::load_repaired(&path).unwrap();
    mesh.validate().unwrap();
    assert_eq!(mesh.face_count(), 2);
    let report = report.expect("a repair");
    assert_eq!(
        (report.duplicates.count, report.duplicates.first),
        (1, Some(2))
    );
    assert_eq!(
        (report.degenerate.count, report.degenerate.first),
        (1, Some(3))
    );
    assert_eq!(
        bevy_incision::mesh::io::load(&path).unwrap().face_count(),
        2
    );
}
