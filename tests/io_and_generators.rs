//! Loading files, generator specs and counts, metrics, and the Bevy mesh
//! round trip.

mod common;
use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology, VertexAttributeValues};
use bevy_incision::mesh::delaunay::is_delaunay;
use bevy_incision::mesh::generate::{self, bell, folded_sheet, grid, random};
use bevy_incision::mesh::io::{load, load_or_generate, obj_soup_from_bytes};
use bevy_incision::mesh::metrics::{self, AngleHistogram, hausdorff_polylines};
use bevy_incision::mesh::svg::{Overlay, SvgOptions, to_svg};
use bevy_incision::plugin::convert::{bevy_mesh_from_surface, surface_from_bevy_mesh};
use common::{p, triangle_set, valid};
use glam::{DVec2, DVec3};
use std::path::Path;

const SPOT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/spot/spot_triangulated.obj"
);

#[test]
fn spot_loads_with_5856_triangles_and_texture_coordinates() {
    let m = load(SPOT).expect("spot loads");
    valid(&m);
    assert_eq!(m.face_count(), 5856);
    assert!(m.has_uvs());
    assert!(m.is_closed());
    // Genus 0: V - E + F = 2.
    assert_eq!(
        m.vertex_count() as i64 - m.edge_count() as i64 + m.face_count() as i64,
        2
    );
    // Spot has texture seams: some vertices carry two texture coordinates.
    assert!(m.vertices().any(|v| m.is_seam_vertex(v)));
    // Texture coordinates span the texture square (spot strays a little outside it).
    let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
    for f in m.faces() {
        for uv in m.face_uvs(f) {
            lo = lo.min(uv);
            hi = hi.max(uv);
        }
    }
    assert!(
        lo.cmpge(DVec2::splat(-0.1)).all() && hi.cmple(DVec2::splat(1.1)).all(),
        "{lo} {hi}"
    );
    assert!((hi - lo).cmpgt(DVec2::splat(0.8)).all(), "{lo} {hi}");
}

#[test]
fn obj_with_split_seam_vertices_is_welded() {
    // Two triangles of a square whose shared edge is split into separate
    // vertices (as exporters do at seams): 6 positions, welded to 4.
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 0 0\nv 1 1 0\nv 0 1 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvt 0.9 0.9\nvt 0 1\n\
f 1/1 2/2 3/3\nf 4/4 5/5 6/6\n";
    let soup = obj_soup_from_bytes(obj, Path::new("seam.obj")).unwrap();
    let m = bevy_incision::mesh::SurfaceMesh::from_soup(&soup, Default::default()).unwrap();
    valid(&m);
    assert_eq!(
        (m.vertex_count(), m.face_count(), m.edge_count()),
        (4, 2, 5)
    );
    let diag = common::edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    assert!(m.is_seam_edge(diag));
    // v is flipped to the top-down convention.
    let f = m
        .faces()
        .find(|&f| m.face_positions(f).contains(&p(0.0, 1.0)))
        .unwrap();
    let h = m
        .face_halfedges(f)
        .into_iter()
        .find(|&h| m.position(m.origin(h)) == p(0.0, 1.0))
        .unwrap();
    assert_eq!(m.corner_uv(h), DVec2::new(0.0, 0.0));
}

#[test]
fn gltf_file_loads_with_its_node_transform() {
    let dir = std::env::temp_dir().join("bevy_incision_gltf_ok");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("square.gltf");
    let json = common::gltf_json(
        4,
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        &[0, 1, 2, 0, 2, 3],
        [0.0, 0.0, 2.0],
    );
    std::fs::write(&path, json).unwrap();
    let m = load(&path).unwrap();
    valid(&m);
    assert_eq!(m.face_count(), 2);
    // The node translates by (0, 0, 2).
    assert!(m.vertices().all(|v| m.position(v).z == 2.0));
}

#[test]
fn generator_counts_match_the_paper() {
    let g5 = grid(5, 5);
    let g19 = grid(19, 19);
    let b14 = bell(14);
    for m in [&g5, &g19, &b14] {
        valid(m);
    }
    assert_eq!(g5.face_count(), 50); // Figure 5.16
    assert_eq!(g19.face_count(), 722); // Figure 5.8
    assert_eq!(b14.face_count(), 392); // Figure 5.19
    assert_eq!(grid(3, 2).face_count(), 12);
    assert_eq!(grid(3, 2).vertex_count(), 12);
    // The bell's top is at the centre.
    let top = b14
        .vertices()
        .map(|v| b14.position(v).z)
        .fold(0.0, f64::max);
    assert!((top - 1.0).abs() < 1e-12);
    let corner = b14
        .vertices()
        .find(|&v| b14.position(v).truncate() == DVec2::new(-1.0, -1.0))
        .unwrap();
    assert!((b14.position(corner).z - (-8.0f64).exp()).abs() < 1e-15);
}

#[test]
fn grid_triangles_are_right_isosceles() {
    let m = grid(4, 3);
    let q = metrics::quality(&m);
    assert!((q.min_angle_deg - 45.0).abs() < 1e-9);
    assert!((q.max_angle_deg - 90.0).abs() < 1e-9);
    // h̄ over 2NM + N + M unit edges and NM diagonals of √2.
    let (n, mm) = (4.0, 3.0);
    let expected = (2.0 * n * mm + n + mm + n * mm * 2f64.sqrt()) / (3.0 * n * mm + n + mm);
    assert!((q.mean_edge_length - expected).abs() < 1e-12);
}

#[test]
fn the_smallest_angle_alone_agrees_with_the_quality_summary() {
    let spot = load(SPOT).expect("spot loads");
    for m in [
        grid(4, 3),
        bell(14),
        random(300, 5),
        folded_sheet(12, 4),
        spot,
    ] {
        let q = metrics::quality(&m);
        let lo = metrics::smallest_angle_deg(&m);
        assert!(
            (lo - q.min_angle_deg).abs() < 1e-9,
            "{lo} against {}",
            q.min_angle_deg
        );
    }
}

#[test]
fn random_mesh_is_a_delaunay_triangulation_and_deterministic() {
    let m = random(500, 7);
    valid(&m);
    // 500 inside, 4 corners, ⌊√500⌋ = 22 on each side.
    assert_eq!(m.vertex_count(), 500 + 4 + 4 * 22);
    // A triangulation of V points with B of them on its boundary has 2V - 2 - B faces.
    let b = m.boundary_loops()[0].len();
    assert_eq!(b, 4 + 4 * 22);
    assert_eq!(m.face_count(), 2 * m.vertex_count() - 2 - b);
    for e in m.edges() {
        assert!(is_delaunay(&m, e), "{e:?} is not Delaunay");
    }
    assert_eq!(triangle_set(&m), triangle_set(&random(500, 7)));
    assert_ne!(triangle_set(&m), triangle_set(&random(500, 8)));
    let area: f64 = m.faces().map(|f| m.face_area(f)).sum();
    assert!((area - 1.0).abs() < 1e-12);
}

#[test]
fn folded_sheet_is_crossed_twice_by_a_vertical_blade() {
    let m = folded_sheet(24, 4);
    valid(&m);
    let (a, b) = (DVec3::new(0.5, 0.5, -1.0), DVec3::new(0.5, 0.5, 2.0));
    let hits = m
        .faces()
        .filter(|&f| {
            let [x, y, z] = m.face_positions(f);
            bevy_incision::geom::segment_triangle_intersection(a, b, x, y, z).is_some()
        })
        .count();
    assert!(hits >= 2, "blade crosses {hits} triangles");
    let mut zs: Vec<f64> = m
        .faces()
        .filter_map(|f| {
            let [x, y, z] = m.face_positions(f);
            bevy_incision::geom::segment_triangle_intersection(a, b, x, y, z).map(|h| h.point.z)
        })
        .collect();
    zs.sort_by(f64::total_cmp);
    assert!((zs[0] - 0.0).abs() < 1e-12 && (zs[zs.len() - 1] - 0.5).abs() < 1e-12);
}

#[test]
fn specs_parse_and_bad_specs_say_why() {
    assert_eq!(load_or_generate("grid:5x5").unwrap().face_count(), 50);
    assert_eq!(load_or_generate("bell:14").unwrap().face_count(), 392);
    assert_eq!(load_or_generate("ring:6").unwrap().face_count(), 6);
    assert_eq!(load_or_generate("fold:8x2").unwrap().face_count(), 32);
    let saddle = load_or_generate("saddle:3").unwrap();
    assert_eq!(saddle.face_count(), 6);
    let mut zs: Vec<f64> = saddle.vertices().map(|v| saddle.position(v).z).collect();
    zs.sort_by(f64::total_cmp);
    assert_eq!(zs, vec![-0.5, -0.5, -0.5, 0.0, 0.5, 0.5, 0.5]);
    assert_eq!(
        load_or_generate("random:20:1").unwrap().vertex_count(),
        20 + 4 + 4 * 4
    );
    for bad in [
        "grid:5",
        "grid:0x3",
        "bell:x",
        "random:10",
        "cube:3",
        "ring:2",
        "saddle:1",
    ] {
        let e = generate::from_spec(bad).unwrap_err();
        assert!(e.to_string().contains(bad), "{e}");
    }
}

#[test]
fn angle_histogram_counts_every_triangle_once() {
    let m = grid(5, 5);
    let h = AngleHistogram::of(&m, 18);
    assert_eq!(h.min_angle.iter().sum::<usize>(), 50);
    assert_eq!(h.max_angle.iter().sum::<usize>(), 50);
    assert_eq!(h.min_angle[4], 50); // 45° falls in [40°, 50°)
    assert_eq!(h.max_angle[9], 50); // 90° falls in [90°, 100°)
}

#[test]
fn hausdorff_distance_between_polylines() {
    let a = [p(0.0, 0.0), p(2.0, 0.0)];
    let b = [p(0.0, 0.5), p(1.0, 0.5), p(2.0, 0.5)];
    assert!((hausdorff_polylines(&a, &b) - 0.5).abs() < 1e-12);
    let c = [p(0.0, 0.0), p(1.0, 1.0), p(2.0, 0.0)];
    assert!((hausdorff_polylines(&a, &c) - 1.0).abs() < 1e-12);
    assert_eq!(hausdorff_polylines(&a, &a), 0.0);
}

#[test]
fn svg_shows_every_triangle_and_heavier_boundary() {
    let m = grid(5, 5);
    let svg = to_svg(
        &m,
        &SvgOptions {
            overlays: vec![Overlay {
                points: vec![p(0.0, 2.5), p(5.0, 2.6)],
                color: "red".into(),
                dashed: true,
            }],
            shade_by_min_angle: true,
            ..Default::default()
        },
    );
    assert_eq!(svg.matches("<polygon").count(), 50);
    assert_eq!(svg.matches("<line").count(), 20);
    assert_eq!(svg.matches("<polyline").count(), 1);
    assert!(svg.starts_with("<svg"));
}

#[test]
fn bevy_mesh_round_trip_keeps_triangles_and_texture_coordinates() {
    // A Bevy mesh split at a seam: the two triangles of a square with
    // separate vertices on the diagonal, and different UVs there.
    let positions: Vec<[f32; 3]> = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let uvs: Vec<[f32; 2]> = vec![
        [0.0, 0.0],
        [0.5, 0.0],
        [0.5, 0.5],
        [0.5, 0.5],
        [1.0, 1.0],
        [0.5, 1.0],
    ];
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    mesh.insert_attribute(Mesh::ATTRIBUTE_POSITION, positions);
    mesh.insert_attribute(Mesh::ATTRIBUTE_UV_0, uvs.clone());
    mesh.insert_indices(Indices::U16(vec![0, 1, 2, 3, 4, 5]));
    let surface = surface_from_bevy_mesh(&mesh).unwrap();
    valid(&surface);
    assert_eq!((surface.vertex_count(), surface.face_count()), (4, 2));
    let back = bevy_mesh_from_surface(&surface);
    let Some(VertexAttributeValues::Float32x3(pos)) = back.attribute(Mesh::ATTRIBUTE_POSITION)
    else {
        panic!("positions")
    };
    let Some(VertexAttributeValues::Float32x2(uv)) = back.attribute(Mesh::ATTRIBUTE_UV_0) else {
        panic!("uvs")
    };
    let Some(Indices::U32(ix)) = back.indices() else {
        panic!("indices")
    };
    assert_eq!(ix.len(), 6);
    // Six render vertices: the seam splits the diagonal's two nodes.
    assert_eq!(pos.len(), 6);
    let mut corners: Vec<([u32; 3], [u32; 2])> = ix
        .iter()
        .map(|&i| {
            (
                pos[i as usize].map(f32::to_bits),
                uv[i as usize].map(f32::to_bits),
            )
        })
        .collect();
    corners.sort();
    let mut expected: Vec<([u32; 3], [u32; 2])> = [
        ([0.0f32, 0.0, 0.0], [0.0f32, 0.0]),
        ([1.0, 0.0, 0.0], [0.5, 0.0]),
        ([1.0, 1.0, 0.0], [0.5, 0.5]),
        ([0.0, 0.0, 0.0], [0.5, 0.5]),
        ([1.0, 1.0, 0.0], [1.0, 1.0]),
        ([0.0, 1.0, 0.0], [0.5, 1.0]),
    ]
    .iter()
    .map(|(q, t)| (q.map(f32::to_bits), t.map(f32::to_bits)))
    .collect();
    expected.sort();
    assert_eq!(corners, expected);
    // And back again to the same kernel mesh.
    let again = surface_from_bevy_mesh(&back).unwrap();
    assert_eq!(triangle_set(&again), triangle_set(&surface));
}

#[test]
fn bevy_mesh_that_is_not_a_triangle_list_is_refused() {
    let mut mesh = Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default());
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_POSITION,
        vec![[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0]],
    );
    assert!(matches!(
        surface_from_bevy_mesh(&mesh),
        Err(bevy_incision::mesh::MeshError::NonTrianglePrimitive { .. })
    ));
    let empty = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    assert!(matches!(
        surface_from_bevy_mesh(&empty),
        Err(bevy_incision::mesh::MeshError::MissingAttribute { .. })
    ));
}

#[test]
fn spot_round_trips_through_a_bevy_mesh() {
    let m = load(SPOT).unwrap();
    let back = surface_from_bevy_mesh(&bevy_mesh_from_surface(&m)).unwrap();
    valid(&back);
    assert_eq!(back.face_count(), 5856);
    assert_eq!(back.vertex_count(), m.vertex_count());
}

/// Found by `examples/fuzz.rs` (round seed 1000073): a random point so near
/// an edge of the triangulation that splitting the face there would make a
/// sliver, which the kernel refuses; the generator panicked on it.
#[test]
fn regression_fuzz_1000073_a_random_point_next_to_an_edge_is_skipped() {
    use bevy_incision::mesh::generate::{SplitMix64, random};
    let mut rng = SplitMix64(1000073);
    // The fuzz round's first draws pick the mesh and its seed.
    let _kind = rng.next_u64();
    let mesh = random(150, rng.next_u64());
    mesh.validate().unwrap();
    assert!(mesh.vertex_count() > 150);
    // And a sweep of seeds around it.
    for seed in 0..300 {
        random(150, seed).validate().unwrap();
    }
}

/// Issue 28, item 4: `body:N` is closed, of genus 0, outward-facing, split at
/// texture seams, with a range of triangle sizes and thin parts.
#[test]
fn a_generated_body_is_a_closed_character_with_seams_and_a_range_of_sizes() {
    for n in [12, 24, 40] {
        let m = generate::from_spec(&format!("body:{n}")).expect("body builds");
        valid(&m);
        assert!(m.is_closed(), "body:{n} is closed");
        assert_eq!(
            m.vertex_count() as i64 - m.edge_count() as i64 + m.face_count() as i64,
            2,
            "body:{n} has genus 0"
        );
        // Outward: the enclosed volume (divergence theorem) is positive and
        // about a body's (1.8 m tall, some 0.05 to 0.1 m³).
        let volume: f64 = m
            .faces()
            .map(|f| {
                let [a, b, c] = m.face_positions(f);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        assert!((0.02..0.2).contains(&volume), "body:{n} volume {volume}");
        assert!(m.has_uvs() && m.vertices().any(|v| m.is_seam_vertex(v)));
        let q = metrics::quality(&m);
        assert!(
            q.min_angle_deg >= 10.0,
            "body:{n} smallest angle {}",
            q.min_angle_deg
        );
        // A range of sizes: the largest triangles at least eight times the
        // area of the smallest tenth.
        let mut areas: Vec<f64> = m.faces().map(|f| m.face_area(f)).collect();
        areas.sort_by(f64::total_cmp);
        let (small, large) = (areas[areas.len() / 10], areas[areas.len() * 99 / 100]);
        assert!(large > 8.0 * small, "body:{n} areas {small} .. {large}");
    }
    assert_eq!(
        generate::from_spec("body:24").unwrap().face_count(),
        generate::body(24).face_count()
    );
    assert!(generate::from_spec("body:8").is_err());
}

/// Issue 28, item 4: the local edge length, a blade's crossings and the
/// distance over local h that the replay figures use.
#[test]
fn the_local_scale_measures_edges_crossings_and_distances_where_they_are() {
    let m = grid(5, 5);
    let local = metrics::LocalScale::new(&m);
    let h = (2.0 + 2f64.sqrt()) / 3.0;
    assert!((local.at(DVec3::new(2.3, 1.6, 0.0)) - h).abs() < 1e-12);
    // Off the mesh: the nearest triangle's.
    assert!((local.at(DVec3::new(9.0, 9.0, 4.0)) - h).abs() < 1e-12);
    let x = local.crossings(DVec3::new(2.3, 1.6, 1.0), DVec3::new(2.3, 1.6, -1.0));
    assert_eq!(x.len(), 1);
    assert!((x[0] - DVec3::new(2.3, 1.6, 0.0)).length() < 1e-12);
    assert!(
        local
            .crossings(DVec3::new(2.3, 1.6, 1.0), DVec3::new(2.3, 1.6, 0.5))
            .is_empty()
    );
    let line = vec![DVec3::new(0.0, 1.0, 0.0), DVec3::new(5.0, 1.0, 0.0)];
    let d = local.directed_over_local_h(&[DVec3::new(2.0, 3.0, 0.0)], std::slice::from_ref(&line));
    assert!((d - 2.0 / h).abs() < 1e-12);
    assert_eq!(local.directed_over_local_h(&[], &[line]), 0.0);
    // A body's hands are several times finer than its torso.
    let b = generate::body(24);
    let local = metrics::LocalScale::new(&b);
    let torso = local.at(DVec3::new(0.0, 0.12, 1.2));
    let hand = local.at(DVec3::new(0.8, 0.0, 1.25));
    assert!(torso > 2.5 * hand, "torso {torso}, hand {hand}");
}
