use super::*;
use crate::cut::{Blade, CutParams, Cutter, DelaunayCutter, ScalpelId, SurfaceCutter};
use crate::mesh::generate;
use glam::DVec2;

/// A planar grid cut by a point scalpel along `path`, lifted at the end;
/// the walls are checked after every step.
fn cut_grid(n: usize, path: &[DVec2], params: &WallParams) -> DelaunayCutter {
    let mut c = DelaunayCutter::new(generate::grid(n, n), CutParams::default());
    for &p in path {
        c.move_scalpel(p);
        walls_hold(c.mesh(), None, params);
    }
    c.lift();
    walls_hold(c.mesh(), None, params);
    c
}

#[track_caller]
fn walls_hold(
    mesh: &SurfaceMesh,
    body: Option<&ReferenceSurface>,
    params: &WallParams,
) -> WoundWalls {
    mesh.validate().expect("the cut mesh is valid");
    let walls = WoundWalls::build(mesh, params, body);
    match walls.check(mesh, params.opening) {
        Ok(report) => assert_eq!(report.slivers, 0, "{report:?}"),
        Err(e) => panic!("{e}"),
    }
    walls
}

fn line(from: DVec2, to: DVec2, steps: usize) -> Vec<DVec2> {
    (0..=steps)
        .map(|i| from.lerp(to, i as f64 / steps as f64))
        .collect()
}

fn opened() -> WallParams {
    WallParams {
        opening: 0.1,
        ..WallParams::default()
    }
}

#[test]
fn an_uncut_mesh_has_no_walls() {
    let mesh = generate::grid(4, 4);
    let walls = WoundWalls::build(&mesh, &WallParams::default(), None);
    assert!(walls.is_empty());
    assert_eq!(walls.closed_soup(&mesh, 0.0).1.len(), mesh.face_count());
}

#[test]
fn a_cut_across_a_grid_is_walled_along_both_sides_and_open_at_the_boundary() {
    let params = opened();
    let c = cut_grid(
        12,
        &line(DVec2::new(-0.5, 5.3), DVec2::new(12.5, 6.1), 60),
        &params,
    );
    let mesh = c.mesh();
    assert_eq!(mesh.boundary_loops().len(), 2, "the grid falls in two");
    let walls = WoundWalls::build(mesh, &params, None);
    let cut = mesh.cut_edges().len();
    assert!(cut >= 2 * 10, "{cut} cut edges");
    // One strip (two triangles) under every cut edge: the row is one deep.
    assert_eq!(walls.triangle_count(), 2 * cut);
    // Skin and walls are one piece with one boundary: the grid's own, with
    // each wall's two end columns in it.
    let (positions, triangles) = walls.closed_soup(mesh, params.opening);
    let merged = closed_surface(positions, triangles).unwrap();
    assert_eq!(merged.boundary_loops().len(), 1);
    assert!(
        walls.smallest_angle_deg() >= 10.0,
        "{}",
        walls.smallest_angle_deg()
    );
    // Every wall node is below the skin (z = 0; the grid faces +z).
    assert!(walls.triangles().flatten().all(|p| p.z <= 1e-12));
    assert!(walls.triangles().flatten().any(|p| p.z < -0.2));
}

#[test]
fn a_puncture_in_the_middle_of_a_pad_is_closed_at_both_tips() {
    let params = opened();
    let mut path = line(DVec2::new(4.3, 6.2), DVec2::new(8.4, 6.9), 30);
    path.extend(line(DVec2::new(8.4, 6.9), DVec2::new(8.9, 4.1), 15));
    let c = cut_grid(12, &path, &params);
    let mesh = c.mesh();
    assert_eq!(c.incisions().len(), 1);
    assert!(mesh.cut_edges().len() >= 8);
    let walls = WoundWalls::build(mesh, &params, None);
    let (positions, triangles) = walls.closed_soup(mesh, params.opening);
    let merged = closed_surface(positions, triangles).unwrap();
    // The slit is closed: the only boundary left is the pad's own.
    let loops = merged.boundary_loops();
    assert_eq!(loops.len(), 1);
    assert_eq!(loops[0].len(), 4 * 12);
    assert!(
        walls.smallest_angle_deg() >= 10.0,
        "{}",
        walls.smallest_angle_deg()
    );
}

#[test]
fn the_walls_of_a_closed_body_keep_it_closed_at_every_step() {
    let mesh = generate::body(24);
    let (lo, hi) = bounds(&mesh);
    let size = hi - lo;
    let mut c = SurfaceCutter::new(mesh, CutParams::default());
    let params = WallParams {
        opening: 0.1 * c.mean_edge_length(),
        ..WallParams::default()
    };
    // A level blade pushed 30% into the front of the body, swept across
    // its middle and out again.
    let mid = (lo + hi) * 0.5;
    let mut worst = 180.0f64;
    for i in 0..=80 {
        let t = i as f64 / 80.0;
        let y = mid.y + 0.15 * size.y * (t * 6.0).sin();
        let x = lo.x - 0.05 * size.x + 1.1 * size.x * t;
        let blade = Blade::new(
            DVec3::new(x, y, hi.z + 0.1 * size.z),
            DVec3::new(x, y, hi.z - 0.3 * size.z),
        );
        c.move_blade_of(ScalpelId::DEFAULT, blade);
        let walls = walls_hold(c.mesh(), Some(c.reference()), &params);
        worst = worst.min(walls.smallest_angle_deg());
    }
    c.lift();
    let walls = walls_hold(c.mesh(), Some(c.reference()), &params);
    assert!(!walls.is_empty(), "the blade cut");
    assert!(worst >= 10.0, "a wall triangle of {worst}°");
}

#[test]
fn a_deep_wound_in_a_thin_part_is_cut_short_before_the_far_skin() {
    // The fold's legs are 0.5 apart (z = 0 and z = 0.5); a blade through
    // both cuts each, and a wound 20 edges deep would reach from one leg
    // through to the other.
    let mut c = SurfaceCutter::new(generate::folded_sheet(48, 16), CutParams::default());
    for i in 0..=60 {
        let y = -0.1 + 0.02 * i as f64;
        c.move_blade_of(
            ScalpelId::DEFAULT,
            Blade::new(DVec3::new(0.5, y, 0.8), DVec3::new(0.5, y, -0.2)),
        );
    }
    c.lift();
    // The fold's triangles face into the U: with inward normals its walls
    // go from each leg toward the other.
    let params = WallParams {
        depth: MAX_DEPTH,
        opening: 0.01,
        inward_normals: true,
        ..WallParams::default()
    };
    let walls = walls_hold(c.mesh(), Some(c.reference()), &params);
    assert!(walls.clamped() > 0);
    // The walls that hang between the legs stop at 45% of the gap.
    let reach = trough::THICKNESS_SHARE * 0.5 + 1e-9;
    for p in walls.triangles().flatten() {
        assert!(p.z <= reach || p.z >= 0.5 - reach, "{p}");
    }
}

#[test]
fn a_bad_depth_is_replaced_and_named() {
    assert_eq!(WallParams::checked_depth(0.5), Ok(0.5));
    assert!(matches!(
        WallParams::checked_depth(f64::NAN),
        Err((DEFAULT_DEPTH, DepthRefusal::NotANumber))
    ));
    assert!(matches!(
        WallParams::checked_depth(-1.0),
        Err((DEFAULT_DEPTH, DepthRefusal::NotPositive(_)))
    ));
    assert!(matches!(
        WallParams::checked_depth(0.01),
        Err((MIN_DEPTH, DepthRefusal::TooShallow(_)))
    ));
    assert!(matches!(
        WallParams::checked_depth(f64::INFINITY),
        Err((MAX_DEPTH, DepthRefusal::TooDeep(_)))
    ));
    // Built with a bad depth, the walls are made with the replacement.
    let params = WallParams {
        depth: f64::NAN,
        opening: 0.1,
        ..WallParams::default()
    };
    let c = cut_grid(
        8,
        &line(DVec2::new(-0.5, 3.3), DVec2::new(8.5, 3.6), 30),
        &params,
    );
    let walls = WoundWalls::build(c.mesh(), &params, None);
    assert!(walls.triangles().flatten().all(|p| p.is_finite()));
}

fn bounds(mesh: &SurfaceMesh) -> (DVec3, DVec3) {
    mesh.vertices().map(|v| mesh.position(v)).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}
