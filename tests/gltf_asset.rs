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
