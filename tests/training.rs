//! The training-game API on a headless app (issue 13): a planned incision
//! and its live score, recording and replaying a cut, saving and restoring
//! it, resetting a surface, per-entity events, and a mesh that fails to load.

use bevy::prelude::*;
use bevy_incision::cut::trajectory::Trajectory;
use bevy_incision::mesh::generate::bell;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;

mod common;
use common::app::*;

/// The flat `grid:5x5` (h̄ ≈ 1.1) and a scalpel standing beside it.
fn grid_app() -> (App, Entity, Entity) {
    let mut app = app();
    app.init_resource::<Collected<ScoreChanged>>()
        .add_systems(Last, collect::<ScoreChanged>);
    let surface = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::ZERO);
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.5, Vec3::ZERO));
    app.update();
    (app, surface, scalpel)
}

/// Grid coordinates (x, y) as a point of the flat surface (local).
fn on_grid(x: f32, y: f32) -> Vec3 {
    Vec3::new(x, 0.0, -y)
}

/// The stroke at height `y` from `x0` to `x1` (grid coordinates), then the
/// scalpel lifted off the surface.
fn cut_along(app: &mut App, scalpel: Entity, y: f64, x0: f64, x1: f64) {
    let n = ((x1 - x0) / 0.1).round() as usize;
    for i in 0..=n {
        let x = x0 + (x1 - x0) * i as f64 / n as f64;
        move_to(app, scalpel, above(x, y, Vec3::ZERO));
    }
    lift(app, scalpel);
}

fn lift(app: &mut App, scalpel: Entity) {
    let at = app.world().get::<Transform>(scalpel).unwrap().translation;
    move_to(app, scalpel, at + Vec3::Y * 2.0);
}

fn score(app: &App, surface: Entity) -> CutScore {
    *app.world()
        .get::<CutScore>(surface)
        .expect("a planned surface has a score")
}

fn plan_across(app: &mut App, surface: Entity, y: f32) {
    app.world_mut()
        .entity_mut(surface)
        .insert(PlannedIncision::line(on_grid(0.0, y), on_grid(5.0, y)));
    app.update();
}

#[test]
fn a_cut_along_the_plan_covers_it_and_stays_within_a_quarter_edge() {
    let (mut app, surface, scalpel) = grid_app();
    plan_across(&mut app, surface, 2.5);
    let s = score(&app, surface);
    assert_eq!((s.coverage, s.incisions, s.strokes), (0.0, 0, 0));
    cut_along(&mut app, scalpel, 2.5, -0.5, 5.5);
    let s = score(&app, surface);
    assert!(s.coverage > 0.999, "{s:?}");
    assert!(s.max_distance <= s.mean_edge / 4.0, "{s:?}");
    assert_eq!(s.outside_length, 0.0);
    assert!((s.incision_length - 5.0).abs() < 0.05, "{s:?}");
    assert_eq!((s.strokes, s.incisions), (1, 1));
    assert!(s.path_length >= 5.0, "{s:?}");
    assert!(s.triangles_added > 0);
    let angle = s.min_angle_deg.expect("the cut changed triangles");
    assert!(angle > 10.0 && angle < 60.0, "{s:?}");
    assert!((s.tolerance - s.mean_edge / 2.0).abs() < 1e-12);
}

#[test]
fn a_cut_beside_the_plan_scores_no_coverage() {
    let (mut app, surface, scalpel) = grid_app();
    plan_across(&mut app, surface, 3.5);
    cut_along(&mut app, scalpel, 1.5, -0.5, 5.5);
    let s = score(&app, surface);
    assert_eq!(s.coverage, 0.0, "{s:?}");
    assert!(s.mean_distance > 1.9 && s.max_distance < 2.1, "{s:?}");
    assert!((s.outside_length - s.incision_length).abs() < 1e-9);
}

#[test]
fn half_the_plan_scores_about_half_and_the_score_follows_the_scalpel() {
    let (mut app, surface, scalpel) = grid_app();
    plan_across(&mut app, surface, 2.5);
    drain::<ScoreChanged>(&mut app);
    cut_along(&mut app, scalpel, 2.5, -0.5, 2.5);
    let s = score(&app, surface);
    assert!((s.coverage - 0.5).abs() < 0.1, "{s:?}");
    let changes = drain::<ScoreChanged>(&mut app);
    assert!(changes.len() >= 10, "{} score messages", changes.len());
    assert!(changes.iter().all(|c| c.surface == surface));
    assert_eq!(changes.last().unwrap().score, s);
    let coverage: Vec<f64> = changes.iter().map(|c| c.score.coverage).collect();
    assert!(
        coverage.windows(2).filter(|w| w[1] > w[0]).count() >= 5,
        "coverage grows as the scalpel moves: {coverage:?}"
    );
    // A second stroke over the rest covers the plan.
    move_to(&mut app, scalpel, above(2.0, 2.5, Vec3::Y * 2.0));
    cut_along(&mut app, scalpel, 2.5, 2.0, 5.5);
    let s = score(&app, surface);
    assert!(s.coverage > 0.95, "{s:?}");
    assert_eq!(s.strokes, 2, "{s:?}");
}

/// The kernel and the rendered mesh of a surface, for comparing cuts bit for
/// bit: the kernel's positions and triangles (by handle) and the asset's
/// positions and indices.
fn fingerprint(app: &App, surface: Entity) -> (Vec<[u64; 3]>, Vec<[u32; 3]>, Mesh) {
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let m = state.mesh();
    m.validate().unwrap();
    let positions = m
        .vertices()
        .map(|v| m.position(v).to_array().map(f64::to_bits))
        .collect();
    let triangles = m.faces().map(|f| m.face_vertices(f).map(|v| v.0)).collect();
    (positions, triangles, mesh_of(app, surface))
}

/// The same buffers, attribute for attribute and index for index.
fn same_mesh(a: &Mesh, b: &Mesh) -> bool {
    let attrs = |m: &Mesh| -> Vec<(String, Vec<u8>)> {
        m.attributes()
            .map(|(id, v)| (format!("{:?}", id.id), v.get_bytes().to_vec()))
            .collect()
    };
    attrs(a) == attrs(b) && a.indices() == b.indices()
}

/// The rendered triangles, each as its three corners' bytes (every
/// attribute), in a canonical order: the same picture whatever the order of
/// the buffers (the plugin rewrites them in place as a cut goes on, or whole
/// after a restore).
fn rendered_triangles(m: &Mesh) -> Vec<Vec<Vec<u8>>> {
    let attrs: Vec<(usize, &[u8])> = m
        .attributes()
        .map(|(_, v)| (v.get_bytes().len() / v.len(), v.get_bytes()))
        .collect();
    let corner = |i: usize| -> Vec<u8> {
        attrs
            .iter()
            .flat_map(|&(size, bytes)| bytes[i * size..(i + 1) * size].to_vec())
            .collect()
    };
    let index: Vec<usize> = m.indices().unwrap().iter().collect();
    let mut tris: Vec<Vec<Vec<u8>>> = index
        .chunks_exact(3)
        .map(|t| {
            let c: Vec<Vec<u8>> = t.iter().map(|&i| corner(i)).collect();
            let k = (0..3).min_by_key(|&k| c[k].clone()).unwrap();
            (0..3).map(|j| c[(k + j) % 3].clone()).collect()
        })
        .collect();
    tris.sort();
    tris
}

/// Two strokes across the grid, recorded.
fn two_strokes(app: &mut App, scalpel: Entity) {
    cut_along(app, scalpel, 1.5, -0.5, 5.5);
    move_to(app, scalpel, above(-0.6, 3.2, Vec3::Y * 2.0));
    cut_along(app, scalpel, 3.2, -0.6, 5.4);
}

#[test]
fn a_recorded_session_replayed_into_a_fresh_app_gives_the_identical_mesh() {
    let (mut app, surface, scalpel) = grid_app();
    app.world_mut()
        .entity_mut(surface)
        .insert(RecordCut::default());
    two_strokes(&mut app, scalpel);
    let original = fingerprint(&app, surface);
    assert!(original.1.len() > 50);
    let saved = app
        .world()
        .get::<RecordCut>(surface)
        .unwrap()
        .trajectory()
        .to_json();
    let trajectory = Trajectory::parse(&saved).unwrap();

    let (mut fresh, surface2, _) = grid_app();
    fresh
        .world_mut()
        .entity_mut(surface2)
        .insert(PlayCut::new(trajectory));
    for _ in 0..1000 {
        fresh.update();
        if fresh.world().get::<PlayCut>(surface2).is_none() {
            break;
        }
    }
    assert!(fresh.world().get::<PlayCut>(surface2).is_none());
    let replayed = fingerprint(&fresh, surface2);
    assert_eq!(original.0, replayed.0, "positions, bit for bit");
    assert_eq!(original.1, replayed.1, "triangles");
    assert_eq!(
        rendered_triangles(&original.2),
        rendered_triangles(&replayed.2),
        "the mesh assets"
    );
    let incisions = |app: &App, s| {
        app.world()
            .get::<SurfaceCutState>(s)
            .unwrap()
            .incisions()
            .iter()
            .map(|r| r.realized.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(incisions(&app, surface), incisions(&fresh, surface2));
}

/// The bell (curved: the surface cutter with the blade itself) with a
/// vertical scalpel, recorded.
fn bell_app() -> (App, Entity, Entity) {
    let mut app = app();
    let surface = spawn_surface(&mut app, bevy_mesh_from_surface(&bell(14)), Vec3::ZERO);
    app.world_mut()
        .entity_mut(surface)
        .insert(RecordCut::default());
    let scalpel = app
        .world_mut()
        .spawn((Scalpel { length: 2.5 }, vertical(-1.3, 0.1)))
        .id();
    app.update();
    (app, surface, scalpel)
}

fn vertical(x: f32, y: f32) -> Transform {
    Transform::from_translation(Vec3::new(x, y, 2.0))
        .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2))
}

fn bell_path() -> Vec<(f32, f32)> {
    (0..=26)
        .map(|i| (-1.3 + 0.1 * i as f32, 0.1 + 0.3 * (i as f32 * 0.4).sin()))
        .collect()
}

#[test]
fn a_cut_saved_mid_stroke_and_restored_then_finished_gives_the_identical_mesh() {
    let path = bell_path();
    let half = path.len() / 2;
    let place = |app: &mut App, s: Entity, (x, y): (f32, f32)| {
        *app.world_mut().get_mut::<Transform>(s).unwrap() = vertical(x, y);
        app.update();
    };
    // The whole stroke in one session.
    let (mut whole, surface, scalpel) = bell_app();
    for &p in &path {
        place(&mut whole, scalpel, p);
    }
    let expected = fingerprint(&whole, surface);
    assert!(expected.1.len() > bell(14).face_count(), "the stroke cut");

    // Half of it, saved while the blade is in the skin.
    let (mut first, surface1, scalpel1) = bell_app();
    for &p in &path[..half] {
        place(&mut first, scalpel1, p);
    }
    let state = first.world().get::<SurfaceCutState>(surface1).unwrap();
    assert_eq!(state.open_incisions().len(), 1, "saved mid-cut");
    let save = first
        .world()
        .get::<RecordCut>(surface1)
        .unwrap()
        .trajectory();
    assert_eq!(save.held, vec![0]);
    let save = Trajectory::parse(&save.to_json()).unwrap();

    // Restored into a fresh app, and the rest of the stroke by a new
    // scalpel entity that takes the saved one over.
    let (mut second, surface2, scalpel2) = bell_app();
    second
        .world_mut()
        .entity_mut(surface2)
        .insert(RestoreCut::new(save).bind(0, scalpel2));
    for &p in &path[half..] {
        place(&mut second, scalpel2, p);
    }
    let restored = fingerprint(&second, surface2);
    assert_eq!(expected.0, restored.0, "positions, bit for bit");
    assert_eq!(expected.1, restored.1, "triangles");
    assert_eq!(
        rendered_triangles(&expected.2),
        rendered_triangles(&restored.2),
        "the mesh assets"
    );
    // And the restored app's own recording is a save of all of it.
    let resaved = second
        .world()
        .get::<RecordCut>(surface2)
        .unwrap()
        .trajectory();
    let (mut third, surface3, _) = bell_app();
    third
        .world_mut()
        .entity_mut(surface3)
        .insert(RestoreCut::new(resaved.clone()));
    third.update();
    let again = fingerprint(&third, surface3);
    assert_eq!(expected.1, again.1, "a save of a restored cut restores it");
    assert_eq!(resaved.held, vec![0]);
}

#[test]
fn reset_returns_the_original_mesh_and_a_new_cut_behaves_as_on_fresh_skin() {
    let (mut app, surface, scalpel) = grid_app();
    let original = mesh_of(&app, surface);
    app.world_mut()
        .entity_mut(surface)
        .insert(RecordCut::default());
    cut_along(&mut app, scalpel, 1.5, -0.5, 5.5);
    move_to(&mut app, scalpel, above(-0.5, 2.5, Vec3::Y * 2.0));
    // Reset with the scalpel in the skin: its incision ends.
    for k in 0..=25 {
        move_to(
            &mut app,
            scalpel,
            above(-0.5 + 0.1 * k as f64, 2.5, Vec3::ZERO),
        );
    }
    drain::<IncisionFinished>(&mut app);
    assert!(!same_mesh(&mesh_of(&app, surface), &original));
    app.world_mut().entity_mut(surface).insert(ResetCut);
    app.update();
    assert!(same_mesh(&mesh_of(&app, surface), &original));
    assert!(app.world().get::<ResetCut>(surface).is_none());
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(state.incisions().is_empty());
    assert_eq!(app.world().get::<RecordCut>(surface).unwrap().frames(), 1);
    let finished = drain::<IncisionFinished>(&mut app);
    assert!(
        finished.iter().any(|f| f.incision == IncisionId(1)),
        "{finished:?}"
    );

    // A new cut after the reset is the cut of a fresh surface.
    lift(&mut app, scalpel);
    cut_along(&mut app, scalpel, 3.2, -0.6, 5.4);
    let (mut fresh, surface2, scalpel2) = grid_app();
    move_to(&mut fresh, scalpel2, above(2.0, 4.5, Vec3::Y * 2.0));
    cut_along(&mut fresh, scalpel2, 3.2, -0.6, 5.4);
    assert_eq!(
        fingerprint(&app, surface).1,
        fingerprint(&fresh, surface2).1
    );
}

#[test]
fn a_surface_made_cuttable_again_starts_over_from_the_original() {
    let (mut app, surface, scalpel) = grid_app();
    let original = mesh_of(&app, surface);
    cut_along(&mut app, scalpel, 1.5, -0.5, 5.5);
    app.world_mut()
        .entity_mut(surface)
        .remove::<CuttableSurface>();
    app.update();
    assert!(
        !same_mesh(&mesh_of(&app, surface), &original),
        "kept as cut"
    );
    app.world_mut()
        .entity_mut(surface)
        .insert(CuttableSurface::default());
    app.update();
    assert!(same_mesh(&mesh_of(&app, surface), &original));
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(state.incisions().is_empty());
    assert_eq!(
        state.mesh().face_count(),
        triangle_count(&original),
        "the kernel is the original's"
    );
}

#[derive(Resource, Default)]
struct Heard(Vec<String>);

#[test]
fn an_observer_on_the_surface_hears_its_incisions_in_order() {
    let (mut app, surface, scalpel) = grid_app();
    app.init_resource::<Heard>();
    app.world_mut()
        .entity_mut(surface)
        .observe(|ev: On<IncisionStarted>, mut heard: ResMut<Heard>| {
            heard.0.push(format!("started {}", ev.incision.0));
        })
        .observe(|ev: On<IncisionFinished>, mut heard: ResMut<Heard>| {
            heard.0.push(format!("finished {}", ev.incision.0));
        });
    let other = spawn_surface(&mut app, flat_grid_mesh(5), Vec3::X * 20.0);
    app.world_mut().entity_mut(other).observe(
        |_: On<IncisionStarted>, mut heard: ResMut<Heard>| {
            heard.0.push("the other surface".into());
        },
    );
    app.update();
    two_strokes(&mut app, scalpel);
    // A third incision left open, ended by removing the surface.
    move_to(&mut app, scalpel, above(2.5, 5.5, Vec3::Y * 2.0));
    for k in 0..=12 {
        move_to(
            &mut app,
            scalpel,
            above(2.5, 5.5 - 0.1 * k as f64, Vec3::ZERO),
        );
    }
    drain::<IncisionFinished>(&mut app);
    app.world_mut()
        .entity_mut(surface)
        .remove::<CuttableSurface>();
    app.update();
    assert_eq!(
        app.world().resource::<Heard>().0,
        [
            "started 0",
            "finished 0",
            "started 1",
            "finished 1",
            "started 2",
            "finished 2"
        ]
    );
    assert_eq!(
        drain::<IncisionFinished>(&mut app),
        vec![IncisionFinished {
            surface,
            scalpel,
            incision: IncisionId(2)
        }],
        "a surface removed mid-cut finishes its incisions"
    );
}

#[test]
fn a_surface_despawned_mid_cut_finishes_its_incision() {
    let (mut app, surface, scalpel) = grid_app();
    for k in 0..=25 {
        move_to(
            &mut app,
            scalpel,
            above(-0.5 + 0.1 * k as f64, 2.5, Vec3::ZERO),
        );
    }
    drain::<IncisionFinished>(&mut app);
    app.world_mut().despawn(surface);
    app.update();
    let finished = drain::<IncisionFinished>(&mut app);
    assert_eq!(finished.len(), 1);
    assert_eq!(
        (finished[0].surface, finished[0].scalpel),
        (surface, scalpel)
    );
}

#[test]
fn a_mesh_asset_that_fails_to_load_is_rejected_once_naming_it() {
    let mut app = app();
    let handle: Handle<Mesh> = app
        .world()
        .resource::<AssetServer>()
        .load("no/such/skin.mesh");
    let surface = app
        .world_mut()
        .spawn((Mesh3d(handle), CuttableSurface::default()))
        .id();
    let mut rejected = Vec::new();
    for _ in 0..500 {
        app.update();
        rejected.extend(drain::<CutRejected>(&mut app));
        if !rejected.is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    for _ in 0..5 {
        app.update();
        rejected.extend(drain::<CutRejected>(&mut app));
    }
    assert_eq!(rejected.len(), 1, "{rejected:?}");
    assert_eq!(rejected[0].surface, surface);
    let RejectReason::LoadFailed(why) = &rejected[0].reason else {
        panic!("{:?}", rejected[0].reason)
    };
    assert!(why.contains("no/such/skin.mesh"), "{why}");
    assert!(app.world().get::<Uncuttable>(surface).is_some());
}

#[test]
fn a_point_trajectory_cannot_be_played_on_a_surface_and_leaves_it_alone() {
    let (mut app, surface, scalpel) = grid_app();
    cut_along(&mut app, scalpel, 1.5, -0.5, 5.5);
    let cut = fingerprint(&app, surface);
    drain::<CutRejected>(&mut app);
    let points = Trajectory::points(vec![vec![glam::DVec2::new(0.5, 0.5)]]);
    app.world_mut()
        .entity_mut(surface)
        .insert(PlayCut::new(points));
    app.update();
    let rejected = drain::<CutRejected>(&mut app);
    assert!(matches!(
        rejected.as_slice(),
        [CutRejected {
            reason: RejectReason::BadTrajectory(_),
            ..
        }]
    ));
    assert_eq!(fingerprint(&app, surface).1, cut.1);
}

#[test]
fn a_recording_of_two_scalpels_coming_and_going_replays_identically() {
    // The second scalpel comes later (its first strokes in the trajectory
    // are waits), the first is despawned in the skin (a lift), and both cut
    // at once in between.
    let (mut app, surface, first) = bell_app();
    let path = bell_path();
    let mut second = None;
    for (k, &(x, y)) in path.iter().enumerate() {
        *app.world_mut().get_mut::<Transform>(first).unwrap() = vertical(x, y);
        if k == 6 {
            second = Some(
                app.world_mut()
                    .spawn((Scalpel { length: 2.5 }, vertical(0.2, -1.3)))
                    .id(),
            );
        }
        if let Some(s) = second {
            let t = (k as f32 - 6.0) * 0.1;
            *app.world_mut().get_mut::<Transform>(s).unwrap() = vertical(0.2 + 0.2 * t, -1.3 + t);
        }
        if k == 20 {
            app.world_mut().despawn(first);
            break;
        }
        app.update();
    }
    app.update();
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let owners: Vec<Entity> = state.incisions_by_scalpel().map(|(e, _)| e).collect();
    assert!(
        owners.contains(&first) && owners.contains(&second.unwrap()),
        "both cut"
    );
    let expected = fingerprint(&app, surface);
    let saved = app.world().get::<RecordCut>(surface).unwrap().trajectory();
    assert_eq!(saved.scalpel_count(), 2);
    assert!(saved.others[0].iter().take(6).all(Vec::is_empty), "waits");
    assert_eq!(saved.held, vec![1]);

    let (mut fresh, surface2, _) = bell_app();
    fresh
        .world_mut()
        .entity_mut(surface2)
        .insert(PlayCut::new(Trajectory::parse(&saved.to_json()).unwrap()));
    while fresh.world().get::<PlayCut>(surface2).is_some() {
        fresh.update();
    }
    let replayed = fingerprint(&fresh, surface2);
    assert_eq!(expected.0, replayed.0);
    assert_eq!(expected.1, replayed.1);
}
