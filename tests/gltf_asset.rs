//! A mesh that Bevy loads from a glTF file through its `AssetServer` (Bevy's
//! own glTF loader, not ours) is cut once it has loaded. Needs the `viewer`
//! feature (Bevy's glTF loader comes with its renderer); runs headless, with
//! no GPU: `cargo test --features viewer --test gltf_asset`.

use base64::Engine;
use bevy::ecs::message::Messages;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::settings::{RenderCreation, WgpuSettings};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_incision::plugin::{SurfaceCutState, Uncuttable};
use bevy_incision::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

mod common;
use common::app::boundary_edges;

/// Writes a glTF file of an `n`×`n` patch of skin in the xz-plane facing +y
/// (unit cells, two triangles each, with texture coordinates), its buffer
/// inlined as a data URI, and returns the folder it is in.
fn write_patch_gltf(n: u16) -> PathBuf {
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f32, 0.0, -(j as f32)]);
            uvs.push([i as f32 / n as f32, j as f32 / n as f32]);
        }
    }
    let at = |i: u16, j: u16| j * (n + 1) + i;
    let mut indices: Vec<u16> = Vec::new();
    for j in 0..n {
        for i in 0..n {
            // Counter-clockwise seen from +y.
            indices.extend([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            indices.extend([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    let mut buffer: Vec<u8> = Vec::new();
    buffer.extend(positions.iter().flatten().flat_map(|c| c.to_le_bytes()));
    let uv_offset = buffer.len();
    buffer.extend(uvs.iter().flatten().flat_map(|c| c.to_le_bytes()));
    let index_offset = buffer.len();
    buffer.extend(indices.iter().flat_map(|c| c.to_le_bytes()));
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&buffer)
    );
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
        "buffers": [{"byteLength": buffer.len(), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": uv_offset},
            {"buffer": 0, "byteOffset": uv_offset, "byteLength": index_offset - uv_offset},
            {"buffer": 0, "byteOffset": index_offset, "byteLength": buffer.len() - index_offset},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
             "min": [0.0, 0.0, -(n as f32)], "max": [n as f32, 0.0, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": uvs.len(), "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": indices.len(), "type": "SCALAR"},
        ],
    });
    let dir = std::env::temp_dir().join(format!("bevy_incision_gltf_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("patch.gltf"), json.to_string()).unwrap();
    dir
}

/// A headless app with Bevy's default plugins (so its glTF loader), no window
/// and no GPU, reading assets from `dir`.
fn app(dir: &std::path::Path) -> App {
    let mut app = App::new();
    app.add_plugins((
        DefaultPlugins
            .set(AssetPlugin {
                file_path: dir.to_string_lossy().into_owned(),
                ..default()
            })
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .set(RenderPlugin {
                render_creation: RenderCreation::Automatic(Box::new(WgpuSettings {
                    backends: None,
                    ..default()
                })),
                ..default()
            })
            .disable::<WinitPlugin>(),
        IncisionPlugin::default(),
    ));
    // What `App::run` would do before the first update.
    app.finish();
    app.cleanup();
    app
}

fn drain<M: Message + Clone>(app: &mut App) -> Vec<M> {
    app.world_mut()
        .resource_mut::<Messages<M>>()
        .drain()
        .collect()
}

#[test]
fn a_mesh_bevy_loads_from_gltf_is_cut_once_it_has_loaded() {
    let dir = write_patch_gltf(6);
    let mut app = app(&dir);
    let handle: Handle<Mesh> = app.world().resource::<AssetServer>().load(
        GltfAssetLabel::Primitive {
            mesh: 0,
            primitive: 0,
        }
        .from_asset("patch.gltf"),
    );
    let surface = app
        .world_mut()
        .spawn((Mesh3d(handle.clone()), CuttableSurface::default()))
        .id();
    let scalpel = app
        .world_mut()
        .spawn((Scalpel::default(), Transform::from_xyz(-1.0, 0.2, -3.5)))
        .id();
    // The file loads on another thread; the plugin waits for it.
    let mut waited = 0;
    while app.world().get::<SurfaceCutState>(surface).is_none() {
        assert!(
            waited < 1000,
            "the glTF mesh never became cuttable: {:?}, {:?}",
            app.world()
                .resource::<AssetServer>()
                .get_load_state(&handle),
            app.world().get::<Uncuttable>(surface)
        );
        app.update();
        assert!(drain::<CutRejected>(&mut app).is_empty());
        std::thread::sleep(Duration::from_millis(5));
        waited += 1;
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert_eq!(state.mesh().face_count(), 72);
    // Across the patch at z = −3.5, then out of it. Messages are read after
    // every update: with Bevy's default plugins they last two frames.
    let (mut started, mut finished) = (Vec::new(), Vec::new());
    let path = (0..=80).map(|i| Vec3::new(-0.5 + 0.1 * i as f32, 0.2, -3.5));
    for at in path.chain([Vec3::new(8.0, 3.0, -3.5)]) {
        app.world_mut()
            .get_mut::<Transform>(scalpel)
            .unwrap()
            .translation = at;
        app.update();
        started.extend(drain::<IncisionStarted>(&mut app));
        finished.extend(drain::<IncisionFinished>(&mut app));
    }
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
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    let faces = state.mesh().face_count();
    assert!(faces > 72, "{faces}");
    // The entity's mesh asset shows the cut: boundary edges along z = −3.5,
    // on both sides, across the 6 units of the patch.
    let shown = app.world().get::<Mesh3d>(surface).unwrap().0.clone();
    let mesh = app.world().resource::<Assets<Mesh>>().get(&shown).unwrap();
    assert_eq!(mesh.indices().map_or(0, |i| i.len() / 3), faces);
    let covered: f32 = boundary_edges(mesh)
        .into_iter()
        .filter(|[a, b]| (a.z + 3.5).abs() < 0.05 && (b.z + 3.5).abs() < 0.05)
        .map(|[a, b]| (a.x - b.x).abs())
        .sum();
    assert!(covered > 2.0 * 5.9, "both sides of the cut: {covered}");
    // Texture coordinates came through Bevy's loader and onto the cut.
    assert!(mesh.attribute(Mesh::ATTRIBUTE_UV_0).is_some());
    std::fs::remove_dir_all(&dir).ok();
}

/// What the observer needs to start the walk.
#[derive(Component)]
struct Walk(Handle<AnimationGraph>, AnimationNodeIndex);

/// What a game does when its glTF scene is ready: every mesh cuttable, the
/// animation playing (the pattern of `examples/character.rs`).
fn make_cuttable_and_walk(
    ready: On<bevy::world_serialization::WorldInstanceReady>,
    children: Query<&Children>,
    meshes: Query<(), With<Mesh3d>>,
    walks: Query<&Walk>,
    mut players: Query<&mut AnimationPlayer>,
    mut commands: Commands,
) {
    let Ok(walk) = walks.get(ready.entity) else {
        return;
    };
    for e in children.iter_descendants(ready.entity) {
        if meshes.contains(e) {
            commands.entity(e).insert(CuttableSurface::default());
        }
        if let Ok(mut player) = players.get_mut(e) {
            player.play(walk.1).repeat();
            commands
                .entity(e)
                .insert(AnimationGraphHandle(walk.0.clone()));
        }
    }
}

#[test]
fn a_walking_glb_character_and_its_defective_props_are_repaired_and_cut() {
    // Issue 29: assets/character/character.glb (examples/write_character.rs):
    // a skinned body of two materials (skin, and a shirt on the torso) with
    // a walk cycle, and a crate of two materials whose sides have a doubled
    // triangle and whose caps a triangle with a repeated corner. Loaded
    // through the AssetServer as a scene, every mesh made cuttable by an
    // observer as a game would, the walk playing: no mesh is refused, the
    // two repairs are reported; a blade across the back cuts the shirt, one
    // from the shirt down onto a leg cuts both of the body's materials, two
    // more cut the crate's lid and side: each surface valid after every
    // step and keeping its material, every attribute of every drawn mesh
    // one per vertex.
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets");
    let mut app = app(&dir);
    let file = "character/character.glb";
    let server = app.world().resource::<AssetServer>().clone();
    let (graph, node) =
        AnimationGraph::from_clip(server.load(GltfAssetLabel::Animation(0).from_asset(file)));
    let graph = app
        .world_mut()
        .resource_mut::<Assets<AnimationGraph>>()
        .add(graph);
    app.world_mut()
        .spawn((
            WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset(file))),
            Walk(graph, node),
        ))
        .observe(make_cuttable_and_walk);
    let mut repaired = Vec::new();
    let mut surfaces: Vec<Entity> = Vec::new();
    for frame in 0.. {
        app.update();
        repaired.extend(drain::<SurfaceRepaired>(&mut app));
        assert!(drain::<CutRejected>(&mut app).is_empty());
        let mut q = app
            .world_mut()
            .query_filtered::<Entity, With<CuttableSurface>>();
        surfaces = q.iter(app.world()).collect();
        let ready = surfaces
            .iter()
            .filter(|&&e| app.world().get::<SurfaceCutState>(e).is_some())
            .count();
        if surfaces.len() == 4 && ready == 4 {
            break;
        }
        assert!(frame < 2000, "{} surfaces, {ready} ready", surfaces.len());
        std::thread::sleep(Duration::from_millis(5));
    }
    for &e in &surfaces {
        assert!(app.world().get::<Uncuttable>(e).is_none());
    }
    let mut reported: Vec<Entity> = repaired.iter().map(|r| r.surface).collect();
    reported.sort();
    reported.dedup();
    assert_eq!(reported.len(), 2, "{repaired:?}");
    assert!(repaired.iter().any(|r| r.report.duplicates.count == 1));
    assert!(repaired.iter().any(|r| r.report.degenerate.count == 1));
    // The body is two skinned surfaces (skin and shirt), each its own
    // material, kept through the cut.
    let skinned: Vec<Entity> = surfaces
        .iter()
        .copied()
        .filter(|&e| {
            app.world()
                .get::<bevy::mesh::skinning::SkinnedMesh>(e)
                .is_some()
        })
        .collect();
    assert_eq!(skinned.len(), 2);
    let material = |app: &App, e: Entity| {
        app.world()
            .get::<MeshMaterial3d<StandardMaterial>>(e)
            .map(|m| m.0.id())
    };
    let materials: Vec<_> = surfaces.iter().map(|&e| material(&app, e)).collect();
    assert!(materials.iter().all(Option::is_some));
    // The walk plays: a thigh turns.
    let mut names = app.world_mut().query::<(&Name, &Transform)>();
    let thigh = |app: &mut App, names: &mut QueryState<(&Name, &Transform)>| {
        names
            .iter(app.world())
            .find(|(n, _)| n.as_str() == "thigh.L")
            .map(|(_, t)| t.rotation)
            .expect("the left thigh")
    };
    // From here on the clock is the test's, not the machine's: each update
    // is one 60 Hz frame and the walk starts from a fixed time, so the pose
    // each blade meets is the same on a loaded machine as on an idle one.
    app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(
        Duration::from_secs_f64(1.0 / 60.0),
    ));
    let mut players = app.world_mut().query::<&mut AnimationPlayer>();
    for mut player in players.iter_mut(app.world_mut()) {
        for (_, active) in player.playing_animations_mut() {
            active.seek_to(0.0);
        }
    }
    app.update();
    let before = thigh(&mut app, &mut names);
    for _ in 0..20 {
        app.update();
    }
    assert!(thigh(&mut app, &mut names).angle_between(before) > 1e-3);
    // Blades, each pushed in from outside, drawn along and pulled out: across
    // the back at chest height and, at once, across the crate's lid from a
    // puncture; then down the crate's +x side.
    let valid = |app: &App, step: &str| {
        for &e in &surfaces {
            let state = app.world().get::<SurfaceCutState>(e).unwrap();
            if let Err(err) = state.mesh().validate() {
                panic!("{step}: {err}");
            }
        }
    };
    let strokes: [(Vec3, Vec3, Vec3, Vec3); 4] = [
        // (head, tip at the start; the move along; the push in)
        (
            Vec3::new(-0.12, 1.2, -0.37),
            Vec3::new(-0.12, 1.2, -0.17),
            Vec3::new(0.24, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 0.12),
        ),
        (
            Vec3::new(0.62, 0.65, 0.25),
            Vec3::new(0.62, 0.47, 0.25),
            Vec3::new(0.26, 0.0, 0.0),
            Vec3::new(0.0, -0.1, 0.0),
        ),
        (
            Vec3::new(1.25, 0.32, 0.25),
            Vec3::new(1.0, 0.32, 0.25),
            Vec3::new(0.0, -0.24, 0.0),
            Vec3::new(-0.1, 0.0, 0.0),
        ),
        // Down the back from the shirt onto the right leg's skin: across
        // the edge between the two materials.
        (
            Vec3::new(0.09, 1.0, -0.37),
            Vec3::new(0.09, 1.0, -0.17),
            Vec3::new(0.0, -0.25, 0.0),
            Vec3::new(0.0, 0.0, 0.12),
        ),
    ];
    for group in [&strokes[..2], &strokes[2..]] {
        let blades: Vec<Entity> = group
            .iter()
            .map(|&(head, tip, _, _)| app.world_mut().spawn(Scalpel::between(head, tip)).id())
            .collect();
        app.update();
        // In, along, out.
        for phase in 0..3 {
            let n = if phase == 1 { 60 } else { 10 };
            for k in 1..=n {
                for (&b, &(_, _, along, push)) in blades.iter().zip(group) {
                    let step = if phase == 1 {
                        along
                    } else if phase == 0 {
                        push
                    } else {
                        -push
                    };
                    app.world_mut().get_mut::<Transform>(b).unwrap().translation += step / n as f32;
                }
                app.update();
                valid(&app, &format!("phase {phase} step {k}"));
            }
        }
        for b in blades {
            app.world_mut().despawn(b);
        }
        app.update();
    }
    for &e in &surfaces {
        let state = app.world().get::<SurfaceCutState>(e).unwrap();
        state.mesh().validate().unwrap();
        assert!(!state.incisions().is_empty(), "surface {e} was not cut");
        // A real cut, from where the blade went in to where it came out.
        // (Drawn out of the leg, the blade met the sides of its own slit on
        // the moving skin: three one-point incisions, with the walk at 0 s.)
        let lens: Vec<usize> = state.incisions().iter().map(|r| r.realized.len()).collect();
        assert!(lens.iter().all(|&n| n >= 2), "{e}: {lens:?}");
        let shown = app.world().get::<Mesh3d>(e).unwrap().0.clone();
        let meshes = app.world().resource::<Assets<Mesh>>();
        let mesh = meshes.get(&shown).unwrap();
        for (id, values) in mesh.attributes() {
            assert_eq!(values.len(), mesh.count_vertices(), "{}", id.name);
        }
        if skinned.contains(&e) {
            assert!(mesh.attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT).is_some());
        }
    }
    let after: Vec<_> = surfaces.iter().map(|&e| material(&app, e)).collect();
    assert_eq!(after, materials);
}
