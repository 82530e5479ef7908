//! ECS tests of the plugin on a headless app: `MinimalPlugins`, `AssetPlugin`,
//! `MeshPlugin` and `IncisionPlugin`.

use bevy::ecs::schedule::{LogLevel, ScheduleBuildSettings};
use bevy::mesh::Indices;
use bevy::prelude::*;
use bevy_incision::cut::{CutParams, Cutter, DelaunayCutter};
use bevy_incision::mesh::SurfaceMesh;
use bevy_incision::plugin::convert::{bevy_mesh_from_surface, flatten, surface_from_bevy_mesh};
use bevy_incision::plugin::{SurfaceCutState, Uncuttable};
use bevy_incision::prelude::*;
use glam::{DVec2, DVec3};

mod common;
use common::app::*;

#[test]
fn every_cut_parameter_can_be_set_from_the_surface_component() {
    // Issue 13: CuttableSurface carries every CutParams field, so a game can
    // ask for the paper's method, or any tuning, on a surface.
    let custom = CutParams {
        eps_edge: 0.2,
        eps_entry: 0.1,
        eps_exit: 0.12,
        scale: bevy_incision::cut::ThresholdScale::Local,
        edge_angle_deg: 15.0,
        split_dilation: 2e-3,
        max_submoves: 32,
        flip_deviation: 0.05,
        min_submove: 0.02,
        relaxation: 2,
        bend_tolerance: Some(0.3),
        boundary_slide: None,
        split_angle_deg: Some(100.0),
        guards: false,
    };
    for p in [CutParams::default(), CutParams::paper(), custom] {
        let surface = CuttableSurface::with_params(CutterChoice::Delaunay, p);
        assert_eq!(surface.params(), p);
    }
    assert_eq!(CuttableSurface::default().params(), CutParams::default());
    assert_ne!(
        CuttableSurface::with_params(CutterChoice::Delaunay, CutParams::paper()),
        CuttableSurface::default()
    );
}

#[test]
fn a_scalpel_spawned_with_only_its_component_gets_a_transform_and_cuts() {
    // `Scalpel` requires `Transform` (issue 13): spawned bare, it stands at
    // the origin, and moving the transform it was given cuts as usual. The
    // names a game needs are in the prelude.
    use bevy_incision::prelude::{SurfaceCutState as State, Uncuttable as NotCuttable};
    let mut app = app();
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let scalpel = app.world_mut().spawn(Scalpel::default()).id();
    app.update();
    assert_eq!(
        app.world().get::<Transform>(scalpel),
        Some(&Transform::default())
    );
    move_to(&mut app, scalpel, above(-1.0, 2.5, Vec3::ZERO));
    for (x, y) in stroke(2.5) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    move_to(&mut app, scalpel, Vec3::new(6.0, 2.0, -2.5));
    assert!(app.world().get::<NotCuttable>(surface).is_none());
    let state = app.world().get::<State>(surface).unwrap();
    assert_eq!(state.incisions().len(), 1);
    assert!(state.incisions()[0].finished);
    assert_eq!(drain::<IncisionFinished>(&mut app).len(), 1);
}

#[test]
fn a_scalpel_dragged_across_a_flat_grid_cuts_it() {
    let mut app = app();
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.5, Vec3::ZERO));
    app.update();
    let before = mesh_of(&app, surface);
    assert_eq!(triangle_count(&before), 50);
    for (x, y) in stroke(2.5) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    // Lift it out of the surface.
    move_to(&mut app, scalpel, Vec3::new(6.0, 2.0, -2.5));
    let after = mesh_of(&app, surface);
    assert!(triangle_count(&after) > 50);
    // Boundary edges run along the path (z = −2.5) across the grid.
    let along: Vec<_> = boundary_edges(&after)
        .into_iter()
        .filter(|[a, b]| (a.z + 2.5).abs() < 0.05 && (b.z + 2.5).abs() < 0.05)
        .collect();
    let covered: f32 = along.iter().map(|[a, b]| (a.x - b.x).abs()).sum();
    assert!(
        covered > 2.0 * 4.9,
        "both sides of the cut, 5 units long: {covered}"
    );
    let started = drain::<IncisionStarted>(&mut app);
    let finished = drain::<IncisionFinished>(&mut app);
    assert_eq!(
        started,
        vec![IncisionStarted {
            surface,
            scalpel,
            incision: IncisionId(0)
        }]
    );
    assert_eq!(
        finished,
        vec![IncisionFinished {
            surface,
            scalpel,
            incision: IncisionId(0)
        }]
    );
    let remeshed = drain::<SurfaceRemeshed>(&mut app);
    assert!(!remeshed.is_empty());
    assert_eq!(remeshed.last().unwrap().triangles, triangle_count(&after));
    // The kernel state is valid and the rendered mesh matches it.
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    assert_eq!(state.mesh().face_count(), triangle_count(&after));
    // The state names the incision: one, finished, along the path.
    let incisions = state.incisions();
    assert_eq!(incisions.len(), 1);
    assert!(incisions[0].finished);
    let realized: Vec<Vec3> = incisions[0]
        .realized
        .iter()
        .map(|&p| state.to_local(p).as_vec3())
        .collect();
    assert!(realized.len() >= 3, "entry, a split, exit: {realized:?}");
    assert!(
        realized.iter().all(|p| (p.z + 2.5).abs() < 0.05),
        "{realized:?}"
    );
    let (lo, hi) = realized.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p.x), hi.max(p.x))
    });
    assert!(lo < 0.05 && hi > 4.95, "across the grid: {lo}..{hi}");
}

#[test]
fn the_plugin_cuts_exactly_what_the_cutter_alone_cuts() {
    let mut app = app();
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.3, Vec3::ZERO));
    app.update();
    let path: Vec<(f64, f64)> = (0..=60)
        .map(|i| (-0.5 + 0.1 * i as f64, 2.3 + 0.03 * i as f64))
        .collect();
    for &(x, y) in &path {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    move_to(&mut app, scalpel, Vec3::new(6.0, 2.0, -2.5));
    // The same path through the cutter alone, in the surface's plane frame,
    // from the same blade positions.
    let (kernel, frame) = flatten(surface_from_bevy_mesh(&flat_grid_mesh(5)).unwrap()).unwrap();
    let mut alone = DelaunayCutter::new(kernel, CutParams::default());
    let blade = |x: f64, y: f64| {
        let p = above(x, y, Vec3::ZERO);
        let q = frame.to_plane(p.as_dvec3());
        DVec2::new(q.x, q.y)
    };
    alone.move_scalpel(blade(-1.0, 2.3));
    for &(x, y) in &path {
        alone.move_scalpel(blade(x, y));
    }
    alone.lift();
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert_eq!(triangles(state.mesh()), triangles(alone.mesh()));
    // And it did cut (a cut need not add triangles: nodes are removed in
    // front of the scalpel and boundary nodes slide to the entry and exit).
    let (uncut, _) = flatten(surface_from_bevy_mesh(&flat_grid_mesh(5)).unwrap()).unwrap();
    assert!(!alone.incisions().is_empty());
    assert_ne!(triangles(&uncut), triangles(alone.mesh()));
}

fn triangles(m: &SurfaceMesh) -> Vec<[[u64; 3]; 3]> {
    let mut out: Vec<[[u64; 3]; 3]> = m
        .faces()
        .map(|f| {
            let mut c = m.face_positions(f).map(|q| q.to_array().map(f64::to_bits));
            let k = (0..3).min_by_key(|&i| c[i]).unwrap();
            c.rotate_left(k);
            c
        })
        .collect();
    out.sort();
    out
}

#[test]
fn two_surfaces_and_two_scalpels_each_cut_only_their_own() {
    let mut app = app();
    let (oa, ob) = (Vec3::ZERO, Vec3::new(20.0, 0.0, 0.0));
    let sa = spawn_surface(&mut app, flat_grid_mesh(5), oa);
    let sb = spawn_surface(&mut app, flat_grid_mesh(5), ob);
    let ka = spawn_scalpel(&mut app, above(-1.0, 1.5, oa));
    let kb = spawn_scalpel(&mut app, above(-1.0, 3.5, ob));
    app.update();
    for ((x, y), (x2, y2)) in stroke(1.5).into_iter().zip(stroke(3.5)) {
        app.world_mut()
            .get_mut::<Transform>(ka)
            .unwrap()
            .translation = above(x, y, oa);
        app.world_mut()
            .get_mut::<Transform>(kb)
            .unwrap()
            .translation = above(x2, y2, ob);
        app.update();
    }
    let mut started = drain::<IncisionStarted>(&mut app);
    started.sort_by_key(|s| s.surface);
    let mut expected = vec![
        IncisionStarted {
            surface: sa,
            scalpel: ka,
            incision: IncisionId(0),
        },
        IncisionStarted {
            surface: sb,
            scalpel: kb,
            incision: IncisionId(0),
        },
    ];
    expected.sort_by_key(|s| s.surface);
    assert_eq!(started, expected);
    assert!(drain::<CutRejected>(&mut app).is_empty());
    for (s, z) in [(sa, -1.5), (sb, -3.5)] {
        let along = boundary_edges(&mesh_of(&app, s))
            .into_iter()
            .filter(|[a, b]| (a.z - z).abs() < 0.05 && (b.z - z).abs() < 0.05)
            .count();
        assert!(along >= 4, "surface cut along its own scalpel's path");
    }
}

/// An app with the flat grid and a scalpel that has cut halfway across it.
fn halfway_across() -> (App, Entity, Entity) {
    let mut app = app();
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.5, Vec3::ZERO));
    app.update();
    for (x, y) in stroke(2.5).into_iter().take(30) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    (app, surface, scalpel)
}

#[test]
fn a_scalpel_despawned_mid_cut_ends_its_incision() {
    let (mut app, surface, scalpel) = halfway_across();
    let cutting = |app: &App| {
        app.world()
            .get::<SurfaceCutState>(surface)
            .unwrap()
            .incisions_by_scalpel()
            .filter(|(k, r)| *k == scalpel && !r.finished)
            .count()
    };
    assert_eq!(cutting(&app), 1, "the scalpel is cutting");
    app.world_mut().despawn(scalpel);
    app.update();
    assert_eq!(cutting(&app), 0);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    assert_eq!(
        drain::<IncisionFinished>(&mut app),
        vec![IncisionFinished {
            surface,
            scalpel,
            incision: IncisionId(0)
        }]
    );
}

#[test]
fn a_surface_despawned_mid_cut_drops_its_state() {
    let (mut app, surface, scalpel) = halfway_across();
    app.world_mut().despawn(surface);
    for (x, y) in stroke(2.5).into_iter().skip(30) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    let mut q = app.world_mut().query::<&SurfaceCutState>();
    assert_eq!(q.iter(app.world()).count(), 0);
}

#[test]
fn removing_cuttable_surface_stops_cutting_and_keeps_the_cut() {
    let (mut app, surface, scalpel) = halfway_across();
    let cut = triangle_count(&mesh_of(&app, surface));
    assert!(cut > 50);
    app.world_mut()
        .entity_mut(surface)
        .remove::<CuttableSurface>();
    for (x, y) in stroke(1.5) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    assert!(app.world().get::<SurfaceCutState>(surface).is_none());
    assert_eq!(triangle_count(&mesh_of(&app, surface)), cut);
}

/// A Bevy mesh of `positions` and `triangles`, with a vertex colour that
/// tells each vertex apart (its index in the red channel).
fn coloured_mesh(positions: &[Vec3], triangles: &[[u32; 3]]) -> Mesh {
    let mut mesh = Mesh::new(
        bevy::mesh::PrimitiveTopology::TriangleList,
        bevy::asset::RenderAssetUsages::default(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_POSITION,
        positions.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_COLOR,
        (0..positions.len())
            .map(|i| [i as f32, 0.0, 0.0, 1.0])
            .collect::<Vec<_>>(),
    );
    mesh.insert_indices(Indices::U32(triangles.iter().flatten().copied().collect()));
    mesh
}

fn positions_of(mesh: &Mesh) -> Vec<Vec3> {
    match mesh.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(bevy::mesh::VertexAttributeValues::Float32x3(p)) => {
            p.iter().map(|&p| Vec3::from(p)).collect()
        }
        _ => panic!("positions"),
    }
}

fn triangles_of(mesh: &Mesh) -> Vec<[u32; 3]> {
    let ix: Vec<u32> = mesh.indices().unwrap().iter().map(|i| i as u32).collect();
    ix.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
}

#[test]
fn a_mesh_with_duplicate_and_degenerate_triangles_is_repaired_reported_once_and_cut() {
    // Issue 29: what an exporter leaves (a doubled triangle, a triangle with
    // a repeated corner, a needle) no longer makes the surface uncuttable.
    let grid = flat_grid_mesh(5);
    let mut positions = positions_of(&grid);
    let mut triangles = triangles_of(&grid);
    let n = triangles.len();
    triangles.push(triangles[7]);
    triangles.push([triangles[3][0], triangles[3][0], triangles[3][1]]);
    // A needle on a boundary edge: a vertex a hair from a corner.
    let [a, b, _] = triangles[0];
    positions.push(positions[a as usize] + Vec3::new(1e-7, 0.0, 0.0));
    triangles.push([(positions.len() - 1) as u32, a, b]);
    let mut app = app();
    let surface = spawn_surface(&mut app, coloured_mesh(&positions, &triangles), Vec3::ZERO);
    for _ in 0..3 {
        app.update();
    }
    assert!(app.world().get::<Uncuttable>(surface).is_none());
    assert!(drain::<CutRejected>(&mut app).is_empty());
    let repaired = drain::<SurfaceRepaired>(&mut app);
    assert_eq!(repaired.len(), 1);
    assert_eq!(repaired[0].surface, surface);
    let report = &repaired[0].report;
    assert_eq!(report.duplicates.count, 1, "{report}");
    assert_eq!(report.duplicates.first, Some(n));
    assert!(report.degenerate.count >= 2, "{report}");
    // Drawn: the repaired mesh, every vertex with its colour.
    let drawn = mesh_of(&app, surface);
    assert_eq!(triangle_count(&drawn), n);
    let colours = drawn
        .attribute(Mesh::ATTRIBUTE_COLOR)
        .expect("colours kept");
    assert_eq!(colours.len(), drawn.count_vertices());
    // And cut, the kernel valid after every step.
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.5, Vec3::ZERO));
    app.update();
    for (x, y) in stroke(2.5) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().expect("valid after every step");
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert_eq!(state.incisions().len(), 1);
    let drawn = mesh_of(&app, surface);
    assert!(triangle_count(&drawn) > n);
    let colours = drawn
        .attribute(Mesh::ATTRIBUTE_COLOR)
        .expect("colours kept");
    assert_eq!(colours.len(), drawn.count_vertices());
    // Said once: nothing more on later frames.
    app.update();
    assert!(drain::<SurfaceRepaired>(&mut app).is_empty());
}

#[test]
fn a_non_manifold_mesh_is_split_into_sheets_and_cuttable() {
    // Three triangles on one edge (a fin): each becomes its own sheet along
    // it; the surface is cut as a curved one.
    let positions = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.5, 0.0, 1.0),
        Vec3::new(0.5, 0.0, -1.0),
        Vec3::new(0.5, 1.0, 0.0),
    ];
    let mut app = app();
    let mesh = coloured_mesh(&positions, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
    let surface = spawn_surface(&mut app, mesh, Vec3::ZERO);
    for _ in 0..3 {
        app.update();
    }
    assert!(app.world().get::<Uncuttable>(surface).is_none());
    let repaired = drain::<SurfaceRepaired>(&mut app);
    assert_eq!(repaired.len(), 1);
    assert_eq!(repaired[0].report.non_manifold_edges.count, 1);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().expect("a valid kernel mesh");
    assert_eq!(state.mesh().face_count(), 3);
    // The fin's vertices are split: more drawn vertices than given.
    assert!(mesh_of(&app, surface).count_vertices() > positions.len());
}

#[test]
fn a_mesh_of_degenerate_triangles_only_is_rejected_once_and_left_as_it_was() {
    let positions = [Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0), Vec3::Z];
    let mesh = coloured_mesh(&positions, &[[0, 1, 2], [1, 1, 3]]);
    let original = mesh.clone();
    let mut app = app();
    let surface = spawn_surface(&mut app, mesh, Vec3::ZERO);
    for _ in 0..5 {
        app.update();
    }
    let rejected = drain::<CutRejected>(&mut app);
    assert_eq!(rejected.len(), 1);
    assert_eq!(rejected[0].surface, surface);
    assert!(
        matches!(&rejected[0].reason, RejectReason::BadMesh(why) if why.contains("no triangles left")),
        "{rejected:?}"
    );
    assert!(app.world().get::<Uncuttable>(surface).is_some());
    assert!(drain::<SurfaceRepaired>(&mut app).is_empty());
    assert_eq!(
        mesh_of(&app, surface).indices().unwrap().len(),
        original.indices().unwrap().len()
    );
    assert!(app.world().get::<SurfaceCutState>(surface).is_none());
}

#[test]
fn the_plugins_systems_have_no_ambiguities() {
    let mut app = app();
    app.edit_schedule(Update, |s| {
        s.set_build_settings(ScheduleBuildSettings {
            ambiguity_detection: LogLevel::Error,
            ..Default::default()
        });
    });
    spawn_surface(&mut app, flat_grid_mesh(2), Vec3::ZERO);
    // Building the schedule with ambiguity detection at Error fails on any.
    app.update();
    app.update();
}

#[test]
fn a_surface_whose_mesh_loads_later_is_cut_once_it_has_loaded() {
    let mut app = app();
    // A handle to a mesh that is not there yet (as while the AssetServer loads it).
    let handle = app.world().resource::<Assets<Mesh>>().reserve_handle();
    let surface = app
        .world_mut()
        .spawn((
            Mesh3d(handle.clone()),
            Transform::default(),
            CuttableSurface::default(),
        ))
        .id();
    for _ in 0..3 {
        app.update();
    }
    assert!(app.world().get::<SurfaceCutState>(surface).is_none());
    assert!(drain::<CutRejected>(&mut app).is_empty());
    app.world_mut()
        .resource_mut::<Assets<Mesh>>()
        .insert(handle.id(), flat_grid_mesh(5))
        .unwrap();
    app.update();
    let state = app
        .world()
        .get::<SurfaceCutState>(surface)
        .expect("built once loaded");
    assert_eq!(state.mesh().face_count(), 50);
    // The entity now has its own copy of the mesh.
    assert_ne!(app.world().get::<Mesh3d>(surface).unwrap().0, handle);
}

#[test]
fn the_plugin_runs_in_the_schedule_it_is_given() {
    let mut app = app_with(IncisionPlugin::in_schedule(PostUpdate));
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.5, Vec3::ZERO));
    app.update();
    for (x, y) in stroke(2.5) {
        move_to(&mut app, scalpel, above(x, y, Vec3::ZERO));
    }
    assert_eq!(
        drain::<IncisionStarted>(&mut app),
        vec![IncisionStarted {
            surface,
            scalpel,
            incision: IncisionId(0)
        }]
    );
    assert!(triangle_count(&mesh_of(&app, surface)) > 50);
}

/// A vertical scalpel of length 2.5 with its head at (x, y, 2): its blade,
/// local −Y, points down −Z onto the bell (whose up is +Z).
fn vertical_scalpel(x: f64, y: f64) -> Transform {
    Transform::from_translation(Vec3::new(x as f32, y as f32, 2.0))
        .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2))
}

#[test]
fn a_scalpel_dragged_across_the_bell_cuts_it_as_the_surface_cutter_alone_does() {
    use bevy_incision::cut::{Blade, SurfaceCutter};
    use bevy_incision::mesh::generate::bell;
    let mut app = app();
    let surface = spawn_surface(&mut app, bevy_mesh_from_surface(&bell(14)), Vec3::ZERO);
    let scalpel = app
        .world_mut()
        .spawn((Scalpel { length: 2.5 }, vertical_scalpel(-1.3, 0.1)))
        .id();
    app.update();
    assert_eq!(triangle_count(&mesh_of(&app, surface)), 392);
    let path: Vec<(f64, f64)> = (0..=130)
        .map(|i| (-1.3 + 0.02 * i as f64, 0.1 - 0.001 * i as f64))
        .collect();
    for &(x, y) in &path {
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = vertical_scalpel(x, y);
        app.update();
    }
    // Pulled up out of the surface.
    *app.world_mut().get_mut::<Transform>(scalpel).unwrap() =
        vertical_scalpel(1.4, 0.0).with_translation(Vec3::new(1.4, 0.0, 5.0));
    app.update();
    let after = mesh_of(&app, surface);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    assert!(state.blade_cutter().is_some(), "cut by the surface cutter");
    assert_eq!(state.mesh().face_count(), triangle_count(&after));
    assert!(triangle_count(&after) > 392);
    // Cut from side to side: the bell is in two pieces.
    assert_eq!(state.mesh().boundary_loops().len(), 2);
    // Boundary edges of the rendered mesh run along the path, near y = 0.05.
    let covered: f32 = boundary_edges(&after)
        .into_iter()
        .filter(|[a, b]| a.y.abs() < 0.2 && b.y.abs() < 0.2 && a.x.abs() < 0.99 && b.x.abs() < 0.99)
        .map(|[a, b]| (a.x - b.x).abs())
        .sum();
    // (Edges reaching past |x| = 0.99 are left out of the sum.)
    assert!(
        covered > 2.0 * 1.6,
        "both sides of the cut, 2 units long: {covered}"
    );
    let cut = triangles(state.mesh());
    let started = drain::<IncisionStarted>(&mut app);
    let finished = drain::<IncisionFinished>(&mut app);
    assert_eq!(
        started,
        vec![IncisionStarted {
            surface,
            scalpel,
            incision: IncisionId(0)
        }]
    );
    assert_eq!(
        finished,
        vec![IncisionFinished {
            surface,
            scalpel,
            incision: IncisionId(0)
        }]
    );
    // The same blades through the surface cutter alone.
    let blade = |t: Transform| {
        let g = GlobalTransform::from(t);
        Blade::new(
            g.transform_point(Vec3::ZERO).as_dvec3(),
            g.transform_point(Vec3::NEG_Y * 2.5).as_dvec3(),
        )
    };
    let mut alone = SurfaceCutter::new(
        surface_from_bevy_mesh(&bevy_mesh_from_surface(&bell(14))).unwrap(),
        CutParams::default(),
    );
    alone.move_blade(blade(vertical_scalpel(-1.3, 0.1)));
    for &(x, y) in &path {
        alone.move_blade(blade(vertical_scalpel(x, y)));
    }
    assert_eq!(cut, triangles(alone.mesh()));
}

/// `bell:14` as a surface cut by the subdivision baseline.
fn spawn_subdivided_bell(app: &mut App) -> Entity {
    use bevy_incision::mesh::generate::bell;
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(bevy_mesh_from_surface(&bell(14)));
    app.world_mut()
        .spawn((
            Mesh3d(handle),
            Transform::default(),
            CuttableSurface {
                cutter: CutterChoice::Subdivision,
                ..default()
            },
        ))
        .id()
}

#[test]
fn a_curved_surface_asking_for_subdivision_is_cut_by_its_line_scalpel() {
    let mut app = app();
    let surface = spawn_subdivided_bell(&mut app);
    let scalpel = app
        .world_mut()
        .spawn((Scalpel { length: 2.5 }, vertical_scalpel(-1.3, 0.1)))
        .id();
    app.update();
    for i in 0..=130 {
        let (x, y) = (-1.3 + 0.02 * i as f64, 0.1 - 0.001 * i as f64);
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = vertical_scalpel(x, y);
        app.update();
    }
    assert!(drain::<CutRejected>(&mut app).is_empty());
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    assert_eq!(state.mesh().boundary_loops().len(), 2);
    assert!(triangle_count(&mesh_of(&app, surface)) > 392 + 20);
    assert_eq!(drain::<IncisionFinished>(&mut app).len(), 1);
}

#[test]
fn a_visual_opening_parts_the_rendered_cut_and_leaves_the_kernel_mesh_alone() {
    use bevy_incision::mesh::generate::bell;
    let run = |opening: f64| {
        let mut app = app();
        let handle = app
            .world_mut()
            .resource_mut::<Assets<Mesh>>()
            .add(bevy_mesh_from_surface(&bell(14)));
        let surface = app
            .world_mut()
            .spawn((
                Mesh3d(handle),
                Transform::default(),
                CuttableSurface {
                    opening,
                    ..default()
                },
            ))
            .id();
        let scalpel = app
            .world_mut()
            .spawn((Scalpel { length: 2.5 }, vertical_scalpel(-1.3, 0.1)))
            .id();
        app.update();
        for i in 0..=130 {
            let (x, y) = (-1.3 + 0.02 * i as f64, 0.1 - 0.001 * i as f64);
            *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = vertical_scalpel(x, y);
            app.update();
        }
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        (triangles(state.mesh()), mesh_of(&app, surface))
    };
    let (closed_kernel, closed) = run(0.0);
    let (open_kernel, open) = run(0.1);
    assert_eq!(closed_kernel, open_kernel, "the kernel mesh is the same");
    let positions = |m: &Mesh| match m.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(bevy::mesh::VertexAttributeValues::Float32x3(p)) => p.clone(),
        _ => panic!("positions"),
    };
    let (a, b) = (positions(&closed), positions(&open));
    assert_eq!(a.len(), b.len());
    let moved: Vec<f32> = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (Vec3::from(*p) - Vec3::from(*q)).length())
        .filter(|d| *d > 0.0)
        .collect();
    // The incision's vertices moved (by 0.1 h̄), and only those: the bell's
    // rim and its inside stay.
    let h = 0.17f32;
    assert!(moved.len() >= 10, "{}", moved.len());
    assert!(moved.len() < a.len() / 4);
    assert!(moved.iter().all(|d| *d < 0.11 * h), "{moved:?}");
}

/// Spawns the bell and two vertical scalpels of length 2.5 at `a` and `b`.
fn bell_and_two_scalpels(a: (f64, f64), b: (f64, f64)) -> (App, Entity, Entity, Entity) {
    use bevy_incision::mesh::generate::bell;
    let mut app = app();
    let surface = spawn_surface(&mut app, bevy_mesh_from_surface(&bell(14)), Vec3::ZERO);
    let mut spawn = |(x, y): (f64, f64)| {
        app.world_mut()
            .spawn((Scalpel { length: 2.5 }, vertical_scalpel(x, y)))
            .id()
    };
    let (ka, kb) = (spawn(a), spawn(b));
    app.update();
    (app, surface, ka, kb)
}

fn place(app: &mut App, scalpel: Entity, (x, y): (f64, f64)) {
    *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = vertical_scalpel(x, y);
}

fn pull_up(app: &mut App, scalpel: Entity) {
    let t = app.world().get::<Transform>(scalpel).unwrap().translation;
    app.world_mut()
        .get_mut::<Transform>(scalpel)
        .unwrap()
        .translation = Vec3::new(t.x, t.y, 6.0);
}

#[test]
fn two_scalpels_cut_one_curved_surface_at_once_on_crossing_paths() {
    // a goes along y = -0.3, b along x = 0.5: b passes the crossing first, a
    // meets b's incision later, exits into it and enters again beyond it.
    let (mut app, surface, ka, kb) = bell_and_two_scalpels((-1.3, -0.3), (0.5, -1.3));
    let (mut started, mut finished, mut rejected) = (Vec::new(), Vec::new(), Vec::new());
    let mut collect = |app: &mut App| {
        started.extend(drain::<IncisionStarted>(app));
        finished.extend(drain::<IncisionFinished>(app));
        rejected.extend(drain::<CutRejected>(app));
    };
    for i in 1..=130 {
        let s = 0.02 * i as f64;
        place(&mut app, ka, (-1.3 + s, -0.3));
        place(&mut app, kb, (0.5, -1.3 + s));
        app.update();
        collect(&mut app);
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
    pull_up(&mut app, ka);
    pull_up(&mut app, kb);
    app.update();
    collect(&mut app);
    assert!(rejected.is_empty(), "no scalpel is busy: {rejected:?}");
    let of = |k: Entity| started.iter().filter(|m| m.scalpel == k).count();
    assert!(of(ka) >= 2, "a crossed b's incision: {started:?}");
    assert!(of(kb) >= 1, "{started:?}");
    // Every incision started has finished, announced with its own scalpel.
    let mut begun: Vec<_> = started.iter().map(|m| (m.scalpel, m.incision)).collect();
    let mut ended: Vec<_> = finished.iter().map(|m| (m.scalpel, m.incision)).collect();
    begun.sort();
    ended.sort();
    assert_eq!(begun, ended);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let owners: Vec<_> = state
        .incisions_by_scalpel()
        .map(|(k, r)| {
            assert!(r.finished);
            k
        })
        .collect();
    assert_eq!(owners.len(), begun.len());
    for (k, id) in &begun {
        assert_eq!(owners[id.index()], *k);
    }
    // b's incision runs along x = 0.5, a's along y = -0.3.
    for (k, r) in state.incisions_by_scalpel() {
        let along = |p: &DVec3| {
            if k == ka {
                (p.y + 0.3).abs()
            } else {
                (p.x - 0.5).abs()
            }
        };
        assert!(
            r.realized.iter().all(|p| along(p) < 0.1),
            "{k}: {:?}",
            r.realized
        );
    }
    // Both cut from side to side across each other: four pieces.
    assert_eq!(state.mesh().boundary_loops().len(), 4);
}

#[test]
fn a_scalpel_despawned_while_its_incision_is_one_of_several_ends_only_that_one() {
    let (mut app, surface, ka, kb) = bell_and_two_scalpels((-1.3, -0.4), (-1.3, 0.45));
    for i in 1..=60 {
        let x = -1.3 + 0.02 * i as f64;
        place(&mut app, ka, (x, -0.4));
        place(&mut app, kb, (x, 0.45));
        app.update();
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert_eq!(state.incisions().iter().filter(|r| !r.finished).count(), 2);
    drain::<IncisionFinished>(&mut app);
    app.world_mut().despawn(ka);
    app.update();
    let finished = drain::<IncisionFinished>(&mut app);
    assert_eq!(finished.len(), 1, "{finished:?}");
    assert_eq!(finished[0].scalpel, ka);
    for i in 61..=130 {
        place(&mut app, kb, (-1.3 + 0.02 * i as f64, 0.45));
        app.update();
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
    pull_up(&mut app, kb);
    app.update();
    let finished = drain::<IncisionFinished>(&mut app);
    assert_eq!(finished.len(), 1, "{finished:?}");
    assert_eq!(finished[0].scalpel, kb);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    // b cut across; a's incision stopped halfway: two pieces.
    assert_eq!(state.mesh().boundary_loops().len(), 2);
    assert!(state.incisions().iter().all(|r| r.finished));
}

#[test]
fn incisions_of_two_scalpels_that_meet_head_on_annihilate_into_one_cut() {
    let (mut app, surface, ka, kb) = bell_and_two_scalpels((-1.3, 0.1), (1.3, 0.1));
    let mut finished = Vec::new();
    for i in 1..=64 {
        let s = 0.02 * i as f64;
        place(&mut app, ka, (-1.3 + s, 0.1));
        place(&mut app, kb, (1.3 - s, 0.1));
        app.update();
        finished.extend(drain::<IncisionFinished>(&mut app));
    }
    // Both ended where they met, before either scalpel was pulled out,
    // each announced with its own scalpel.
    let mut by: Vec<Entity> = finished.iter().map(|m| m.scalpel).collect();
    by.sort();
    let mut both = vec![ka, kb];
    both.sort();
    assert_eq!(by, both, "{finished:?}");
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    assert_eq!(
        state.mesh().boundary_loops().len(),
        2,
        "one cut across the bell"
    );
    let ends: Vec<DVec3> = state
        .incisions()
        .iter()
        .map(|r| *r.realized.last().unwrap())
        .collect();
    assert_eq!(ends.len(), 2);
    assert_eq!(ends[0], ends[1], "they met at one node");
}

#[test]
fn two_scalpels_cut_one_flat_surface_at_once_on_crossing_paths() {
    // On the flat grid (its planar cutter): a goes across at y = 1.5 from the
    // left, b at y = 3.5 from the right, then both are lifted off the plane.
    let mut app = app();
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let ka = spawn_scalpel(&mut app, above(-1.0, 1.5, Vec3::ZERO));
    let kb = spawn_scalpel(&mut app, above(6.0, 3.5, Vec3::ZERO));
    app.update();
    for i in 0..=70 {
        let s = 0.1 * i as f64;
        for (k, at) in [
            (ka, above(-1.0 + s, 1.5, Vec3::ZERO)),
            (kb, above(6.0 - s, 3.5, Vec3::ZERO)),
        ] {
            app.world_mut().get_mut::<Transform>(k).unwrap().translation = at;
        }
        app.update();
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
        assert!(state.cutter().is_some(), "cut by the planar cutter");
    }
    for k in [ka, kb] {
        move_to(&mut app, k, Vec3::new(0.0, 5.0, 0.0));
    }
    assert!(
        drain::<CutRejected>(&mut app).is_empty(),
        "no scalpel is busy"
    );
    let mut started: Vec<_> = drain::<IncisionStarted>(&mut app)
        .into_iter()
        .map(|m| (m.scalpel, m.incision))
        .collect();
    let mut ended: Vec<_> = drain::<IncisionFinished>(&mut app)
        .into_iter()
        .map(|m| (m.scalpel, m.incision))
        .collect();
    started.sort();
    ended.sort();
    assert_eq!(started.len(), 2, "{started:?}");
    assert_eq!(started, ended);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    for (k, r) in state.incisions_by_scalpel() {
        // The cutter's frame is the plane's: its y is the grid's.
        let y = if k == ka { 1.5 } else { 3.5 };
        assert!(
            r.realized
                .iter()
                .all(|p| (state.to_local(*p).z + y).abs() < 0.5),
            "{k}: {:?}",
            r.realized
        );
    }
    // Both cut across: three pieces.
    assert_eq!(state.mesh().boundary_loops().len(), 3);
}

#[test]
fn the_subdivision_baseline_follows_two_scalpels_at_once_too() {
    // On the bell, subdivision: a along y = -0.4 and b along y = 0.45, both
    // from the left, side by side; each makes its own cut and none is busy.
    let mut app = app();
    let surface = spawn_subdivided_bell(&mut app);
    let mut spawn = |y: f64| {
        app.world_mut()
            .spawn((Scalpel { length: 2.5 }, vertical_scalpel(-1.3, y)))
            .id()
    };
    let (ka, kb) = (spawn(-0.4), spawn(0.45));
    app.update();
    for i in 1..=130 {
        let x = -1.3 + 0.02 * i as f64;
        place(&mut app, ka, (x, -0.4));
        place(&mut app, kb, (x, 0.45));
        app.update();
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
    assert!(
        drain::<CutRejected>(&mut app).is_empty(),
        "no scalpel is busy"
    );
    let mut started: Vec<Entity> = drain::<IncisionStarted>(&mut app)
        .into_iter()
        .map(|m| m.scalpel)
        .collect();
    started.sort();
    let mut both = vec![ka, kb];
    both.sort();
    assert_eq!(started, both);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    for (k, r) in state.incisions_by_scalpel() {
        let y = if k == ka { -0.4 } else { 0.45 };
        assert!(r.finished);
        assert!(
            r.realized.iter().all(|p| (p.y - y).abs() < 0.15),
            "{k}: {:?}",
            r.realized
        );
    }
    // Both cut across: three pieces.
    assert_eq!(state.mesh().boundary_loops().len(), 3);
}

/// A 12×12 practice pad, `grid:12x12` laid in the XZ plane as
/// [`flat_grid_mesh`] lays it, raised by `bulge` at its middle (a paraboloid
/// cap; 0 for a flat pad).
fn pad_mesh(bulge: f64) -> Mesh {
    let mut g = bevy_incision::mesh::generate::grid(12, 12);
    for v in g.vertices().collect::<Vec<_>>() {
        let p = g.position(v);
        let r2 = ((p.x - 6.0).powi(2) + (p.y - 6.0).powi(2)) / 72.0;
        g.set_position(v, DVec3::new(p.x, bulge * (1.0 - r2), -p.y));
    }
    bevy_mesh_from_surface(&g)
}

/// Issue 28's practice pad: the scalpel pushed down through the pad at
/// (3.3, 6.2), away from its boundary, dragged 5 units and pulled out. Returns
/// the incisions started and the state's one incision's realized points
/// (local), after checking the kernel mesh is valid after every frame.
fn push_drag_pull(bulge: f64) -> (usize, Vec<Vec3>) {
    let mut app = app();
    let surface = spawn_surface(&mut app, pad_mesh(bulge), Vec3::ZERO);
    let lift = Vec3::Y * (2.0 + bulge as f32);
    let rise = |x: f64, y: f64| {
        let r2 = ((x - 6.0).powi(2) + (y - 6.0).powi(2)) / 72.0;
        Vec3::Y * (bulge * (1.0 - r2)) as f32
    };
    let scalpel = spawn_scalpel(&mut app, above(3.3, 6.2, lift));
    app.update();
    let valid = |app: &App| {
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    };
    for k in 0..=50 {
        let x = 3.3 + 0.1 * k as f64;
        move_to(&mut app, scalpel, above(x, 6.2, rise(x, 6.2)));
        valid(&app);
    }
    move_to(&mut app, scalpel, above(8.3, 6.2, lift));
    valid(&app);
    let started = drain::<IncisionStarted>(&mut app).len();
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let realized = state
        .incisions()
        .iter()
        .flat_map(|r| r.realized.iter().map(|&p| state.to_local(p).as_vec3()))
        .collect();
    (started, realized)
}

/// The realized incision of [`push_drag_pull`] runs along the drag, from
/// about where the scalpel went down to where it was pulled out.
fn assert_cut_along_the_drag(started: usize, realized: &[Vec3]) {
    assert_eq!(started, 1, "one incision: {realized:?}");
    assert!(
        realized.iter().all(|p| (p.z + 6.2).abs() < 0.3),
        "along z = -6.2: {realized:?}"
    );
    let (lo, hi) = realized.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p.x), hi.max(p.x))
    });
    assert!(lo < 3.6 && hi > 8.0, "from 3.3 to 8.3: {lo}..{hi}");
}

#[test]
fn a_scalpel_pushed_into_the_middle_of_a_flat_pad_cuts_it() {
    let (started, realized) = push_drag_pull(0.0);
    assert_cut_along_the_drag(started, &realized);
}

#[test]
fn a_scalpel_pushed_into_the_middle_of_a_curved_pad_cuts_it() {
    let (started, realized) = push_drag_pull(0.3);
    assert_cut_along_the_drag(started, &realized);
}
