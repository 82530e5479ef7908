//! A game's character, cut: `assets/character/character.glb` (a skinned
//! body with a walk cycle and a crate of two materials, made by
//! `examples/write_character.rs`) loaded through Bevy's `AssetServer` as a
//! scene, the walk playing, and every mesh in it made cuttable by an
//! observer when the scene is ready: the pattern a game copies (see
//! `make_cuttable_and_walk`). The crate's two parts come with the defects
//! exporters leave (a doubled triangle, a degenerate one); the plugin
//! repairs them, says so once in the log, and cuts them.
//!
//! ```text
//! cargo run --release --example character --features viewer
//! cargo run --release --example character --features viewer -- --script docs/trajectories/character_cut.json --screenshot character.png
//! ```
//!
//! The scalpel stands on the posed skin (or the crate) under the cursor;
//! hold the left button to push it in and cut; space stops and starts the
//! walk. `--script FILE` plays a blade trajectory (world coordinates, the
//! character standing in its rest pose: with a script or a screenshot the
//! walk stands still at its first frame); `--screenshot PATH` saves a
//! picture once the script has played and `--settle SECONDS` (6 by
//! default) have passed, writes where the incisions are in it (`PATH` with
//! extension `.cut.json`) and exits. `--gltf FILE.glb` shows a glTF file of
//! your own the same way (its first scene; its first animation, if any; PNG
//! and JPEG textures), every mesh in it cut with the mouse.

#[path = "scene/cut_pixels.rs"]
#[allow(dead_code)]
mod cut_pixels;
#[path = "scene/panel_text.rs"]
mod panel_text;
use panel_text::label;

use bevy::gltf::Gltf;
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::prelude::*;
use bevy::world_serialization::WorldInstanceReady;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_incision::cut::trajectory::{Sample, Trajectory};
use bevy_incision::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

const FILE: &str = "character/character.glb";

#[derive(Resource, Default)]
struct Options {
    /// A glTF file of the user's instead of the character (`--gltf`).
    gltf: Option<PathBuf>,
    /// Blade samples, `None` where a stroke ends (the scalpel lifted).
    script: Vec<Option<(Vec3, Vec3)>>,
    screenshot: Option<PathBuf>,
    settle: f32,
}

impl Options {
    /// Whether the walk stands still (a scripted cut or a picture).
    fn still(&self) -> bool {
        !self.script.is_empty() || self.screenshot.is_some()
    }
}

/// The scene's state.
#[derive(Resource)]
struct Scene {
    next: usize,
    /// The scalpel; a scripted stroke spawns its own and despawns it at the
    /// stroke's end (the blade lifted, not swept to the next stroke's start).
    scalpel: Option<Entity>,
    walking: bool,
    /// Repairs reported by the plugin, one line each.
    repairs: Vec<String>,
}

/// The mouse's hand: it holds a [`Scalpel`] while the button is down.
#[derive(Component)]
struct Hand;

/// The length of the hand's blade.
const HAND: f32 = 0.2;

/// Surfaces made cuttable whose cutting state is not built yet.
type Pending = (
    With<CuttableSurface>,
    Without<SurfaceCutState>,
    Without<Uncuttable>,
);

/// The file's first animation (the character's walk) is played once its
/// scene is ready.
#[derive(Component)]
struct Walk(Handle<Gltf>);

/// The glTF file shown, under the asset folder.
#[derive(Resource)]
struct Source(String);

fn parse() -> Result<Options, String> {
    let mut o = Options {
        settle: 6.0,
        ..default()
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--script" => {
                let path = it.next().ok_or("--script needs a path")?;
                let t = Trajectory::load(&path).map_err(|e| format!("{path}: {e}"))?;
                for stroke in t.scalpels().flatten() {
                    for s in stroke {
                        if let Sample::Segment { head, tail } = *s {
                            o.script.push(Some((head.as_vec3(), tail.as_vec3())));
                        }
                    }
                    o.script.push(None);
                }
            }
            "--screenshot" => {
                o.screenshot = Some(it.next().ok_or("--screenshot needs a path")?.into())
            }
            "--gltf" => {
                let path = PathBuf::from(it.next().ok_or("--gltf needs a .glb or .gltf file")?);
                let path = path
                    .canonicalize()
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                o.gltf = Some(path);
            }
            "--settle" => {
                o.settle = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--settle needs a number of seconds")?
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(o)
}

fn main() -> AppExit {
    let options = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!(
                "character: {e}\nusage: character [--gltf FILE.glb] [--script FILE] [--screenshot OUT.png] [--settle SECONDS]"
            );
            std::process::exit(2);
        }
    };
    // The character, or a file of the user's read from its own folder.
    let (asset_plugin, file) = match &options.gltf {
        Some(path) => (
            AssetPlugin {
                file_path: path
                    .parent()
                    .map_or_else(String::new, |d| d.to_string_lossy().into_owned()),
                ..default()
            },
            path.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        ),
        None => (AssetPlugin::default(), FILE.to_string()),
    };
    App::new()
        .add_plugins(
            DefaultPlugins
                .set(WindowPlugin {
                    primary_window: Some(Window {
                        title: "bevy_incision: character".into(),
                        resolution: (960u32, 720u32).into(),
                        ..default()
                    }),
                    ..default()
                })
                .set(asset_plugin),
        )
        .insert_resource(Source(file))
        .add_plugins((EguiPlugin::default(), IncisionPlugin::default()))
        .insert_resource(ClearColor(Color::srgb(0.11, 0.12, 0.14)))
        .insert_resource(options)
        .add_systems(Startup, setup)
        .add_systems(
            Update,
            (
                (toggle_walk, drive_scalpel).before(IncisionSystems::Sweep),
                (note_repairs, draw_scalpel).after(IncisionSystems::Regenerate),
                (stop_if_not_loaded, frame_a_file, screenshot_when_settled),
            ),
        )
        .add_systems(EguiPrimaryContextPass, panel)
        .run()
}

fn setup(
    mut commands: Commands,
    options: Res<Options>,
    source: Res<Source>,
    assets: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let file = source.0.clone();
    commands
        .spawn((
            WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(file.clone()))),
            Walk(assets.load(file)),
        ))
        .observe(make_cuttable_and_walk);
    // The floor (not cuttable: it is not in the character's scene).
    if options.gltf.is_none() {
        commands.spawn((
            Mesh3d(meshes.add(Plane3d::default().mesh().size(6.0, 6.0))),
            MeshMaterial3d(materials.add(Color::srgb(0.22, 0.24, 0.27))),
        ));
    }
    let scalpel = options.script.is_empty().then(|| {
        commands
            .spawn((Hand, Transform::from_xyz(0.0, 10.0, 0.0)))
            .id()
    });
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(2.0, 4.0, -3.0).looking_at(Vec3::new(0.0, 1.0, 0.0), Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 500.0,
        ..default()
    });
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(1.9, 1.7, -2.3).looking_at(Vec3::new(0.3, 0.85, 0.1), Vec3::Y),
    ));
    commands.insert_resource(Scene {
        next: 0,
        scalpel,
        walking: true,
        repairs: Vec::new(),
    });
}

/// When the character's scene is ready: every mesh in it cuttable (the
/// incisions drawn a little open), the walk playing (standing still at its
/// first frame for a scripted cut or a picture).
#[allow(clippy::too_many_arguments)]
fn make_cuttable_and_walk(
    ready: On<WorldInstanceReady>,
    children: Query<&Children>,
    meshes: Query<Has<SkinnedMesh>, With<Mesh3d>>,
    walks: Query<&Walk>,
    mut players: Query<&mut AnimationPlayer>,
    options: Res<Options>,
    files: Res<Assets<Gltf>>,
    mut graphs: ResMut<Assets<AnimationGraph>>,
    mut commands: Commands,
) {
    let Ok(walk) = walks.get(ready.entity) else {
        return;
    };
    // The file's first animation, if it has one.
    let clip = files
        .get(&walk.0)
        .and_then(|f| f.animations.first().cloned());
    let graph = clip.map(|clip| {
        let (graph, node) = AnimationGraph::from_clip(clip);
        (graphs.add(graph), node)
    });
    for e in children.iter_descendants(ready.entity) {
        if let Ok(skinned) = meshes.get(e) {
            // The sides of a cut drawn apart by a fraction of the mesh's
            // mean edge: less on the crate, whose edges are its own sides.
            commands.entity(e).insert(CuttableSurface {
                opening: if skinned { 0.3 } else { 0.04 },
                ..default()
            });
        }
        if let (Ok(mut player), Some((graph, node))) = (players.get_mut(e), &graph) {
            let active = player.play(*node).repeat();
            if options.still() {
                active.seek_to(0.0).pause();
            }
            commands
                .entity(e)
                .insert(AnimationGraphHandle(graph.clone()));
        }
    }
}

/// Space stops and starts the walk (not while a script plays).
fn toggle_walk(
    keys: Res<ButtonInput<KeyCode>>,
    options: Res<Options>,
    mut scene: ResMut<Scene>,
    mut players: Query<&mut AnimationPlayer>,
) {
    if options.still() || !keys.just_pressed(KeyCode::Space) {
        return;
    }
    scene.walking = !scene.walking;
    for mut player in &mut players {
        if scene.walking {
            player.resume_all();
        } else {
            player.pause_all();
        }
    }
}

/// The triangles of every cuttable surface as they are drawn: a skinned one
/// posed by its joints (as the GPU poses it), the others placed by their
/// transforms.
fn drawn_triangles(
    surfaces: &Query<(&Mesh3d, &GlobalTransform, Option<&SkinnedMesh>), With<SurfaceCutState>>,
    meshes: &Assets<Mesh>,
    bindposes: &Assets<SkinnedMeshInverseBindposes>,
    joints: &Query<&GlobalTransform>,
) -> Vec<[Vec3; 3]> {
    let mut out = Vec::new();
    for (mesh3d, at, skin) in surfaces {
        let Some(mesh) = meshes.get(&mesh3d.0) else {
            continue;
        };
        let posed = skin.and_then(|s| {
            let inverse = bindposes.get(&s.inverse_bindposes)?;
            let matrices: Vec<_> = s
                .joints
                .iter()
                .zip(inverse.iter())
                .map(|(&j, ib)| {
                    joints
                        .get(j)
                        .map(|g| g.affine() * bevy::math::Affine3A::from_mat4(*ib))
                        .unwrap_or_default()
                })
                .collect();
            bevy_incision::plugin::skinned_positions(mesh, &matrices)
        });
        let positions: Vec<Vec3> = match (posed, mesh.attribute(Mesh::ATTRIBUTE_POSITION)) {
            (Some(p), _) => p,
            (None, Some(bevy::mesh::VertexAttributeValues::Float32x3(p))) => p
                .iter()
                .map(|&q| at.transform_point(Vec3::from(q)))
                .collect(),
            _ => continue,
        };
        let Some(ix) = mesh.indices() else { continue };
        let ix: Vec<usize> = ix.iter().collect();
        for t in ix.chunks_exact(3) {
            if let (Some(&a), Some(&b), Some(&c)) = (
                positions.get(t[0]),
                positions.get(t[1]),
                positions.get(t[2]),
            ) {
                out.push([a, b, c]);
            }
        }
    }
    out
}

/// The scalpel: the next script sample, or standing on what is under the
/// cursor (pushed in while the left button is held).
#[allow(clippy::too_many_arguments)]
fn drive_scalpel(
    mut commands: Commands,
    options: Res<Options>,
    mut scene: ResMut<Scene>,
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    surfaces: Query<(&Mesh3d, &GlobalTransform, Option<&SkinnedMesh>), With<SurfaceCutState>>,
    meshes: Res<Assets<Mesh>>,
    bindposes: Res<Assets<SkinnedMeshInverseBindposes>>,
    joints: Query<&GlobalTransform>,
    pending: Query<(), Pending>,
) {
    if !options.script.is_empty() {
        // Not before every surface is ready (the scene loads in frames).
        if surfaces.is_empty() || !pending.is_empty() {
            return;
        }
        match (options.script.get(scene.next), scene.scalpel) {
            (Some(Some((head, tip))), Some(e)) => {
                commands.entity(e).insert(Scalpel::between(*head, *tip));
            }
            (Some(Some((head, tip))), None) => {
                scene.scalpel = Some(commands.spawn(Scalpel::between(*head, *tip)).id());
            }
            (_, Some(e)) => {
                commands.entity(e).despawn();
                scene.scalpel = None;
            }
            (_, None) => {}
        }
        scene.next += 1;
        return;
    }
    // The mouse: the hand stands on what is under the cursor; it holds a
    // blade only while the button is down (a blade carried between two
    // places cuts whatever it sweeps on the way).
    let Some(hand) = scene.scalpel else {
        return;
    };
    let (Ok(window), Some((camera, at))) = (windows.single(), cameras.iter().next()) else {
        return;
    };
    let ray = window
        .cursor_position()
        .and_then(|c| camera.viewport_to_world(at, c).ok());
    let mut best: Option<(f32, Vec3, Vec3)> = None;
    for [a, b, c] in ray
        .map(|_| drawn_triangles(&surfaces, &meshes, &bindposes, &joints))
        .unwrap_or_default()
    {
        let Some(ray) = ray else { break };
        let n = (b - a).cross(c - a);
        let denom = n.dot(*ray.direction);
        if denom.abs() < 1e-12 {
            continue;
        }
        let d = n.dot(a - ray.origin) / denom;
        let q = ray.origin + *ray.direction * d;
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
        if d > 0.0 && inside && best.is_none_or(|(e, ..)| d < e) {
            best = Some((d, q, n.normalize()));
        }
    }
    let pressed = buttons.pressed(MouseButton::Left);
    let Some((_, q, n)) = best else {
        // Off the surfaces: the blade is lifted where it is.
        commands.entity(hand).remove::<Scalpel>();
        return;
    };
    // Above the skin while hovering and on the frame the button goes down
    // (the blade appears there), in it while the button is held.
    let depth = if pressed && !buttons.just_pressed(MouseButton::Left) {
        -0.03
    } else {
        0.02
    };
    let tip = q + n * depth;
    let (blade, t) = Scalpel::between(tip + n * HAND, tip);
    commands.entity(hand).insert(t);
    if pressed {
        commands.entity(hand).insert(blade);
    } else {
        commands.entity(hand).remove::<Scalpel>();
    }
}

/// A character file that fails to load stops the scene with a message
/// saying where it was looked for (rather than a window that waits).
fn stop_if_not_loaded(
    roots: Query<&WorldAssetRoot>,
    server: Res<AssetServer>,
    options: Res<Options>,
    mut exit: MessageWriter<AppExit>,
) {
    for root in &roots {
        let Some(bevy::asset::LoadState::Failed(err)) = server.get_load_state(&root.0) else {
            continue;
        };
        if let Some(path) = &options.gltf {
            eprintln!("character: cannot load {}: {err}", path.display());
        } else {
            eprintln!(
                "character: cannot load assets/{FILE}: {err}\nThe scene looks for its assets as \
                 Bevy does: under BEVY_ASSET_ROOT if set, else the crate's folder under `cargo \
                 run`, else the executable's folder. Make the file with `cargo run --example \
                 write_character`, or set BEVY_ASSET_ROOT to the folder that holds assets/."
            );
        }
        exit.write(AppExit::from_code(2));
    }
}

/// A file of the user's: once its surfaces are ready, the camera looks at
/// all of them from behind and above (as it looks at the character).
#[allow(clippy::too_many_arguments)]
fn frame_a_file(
    options: Res<Options>,
    surfaces: Query<(&Mesh3d, &GlobalTransform, Option<&SkinnedMesh>), With<SurfaceCutState>>,
    pending: Query<(), Pending>,
    meshes: Res<Assets<Mesh>>,
    bindposes: Res<Assets<SkinnedMeshInverseBindposes>>,
    joints: Query<&GlobalTransform>,
    mut cameras: Query<&mut Transform, With<Camera3d>>,
    mut framed: Local<bool>,
) {
    if options.gltf.is_none() || *framed || surfaces.is_empty() || !pending.is_empty() {
        return;
    }
    let corners: Vec<Vec3> = drawn_triangles(&surfaces, &meshes, &bindposes, &joints)
        .into_iter()
        .flatten()
        .collect();
    if corners.is_empty() {
        return;
    }
    let (lo, hi) = corners.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| {
        (lo.min(p), hi.max(p))
    });
    let (centre, radius) = ((lo + hi) * 0.5, (hi - lo).length().max(1e-3) * 0.5);
    for mut t in &mut cameras {
        let eye = centre + Vec3::new(0.55, 0.45, -0.7).normalize() * 2.6 * radius;
        *t = Transform::from_translation(eye).looking_at(centre, Vec3::Y);
    }
    *framed = true;
}

/// The repairs the plugin reported (it also logs them).
fn note_repairs(mut repaired: MessageReader<SurfaceRepaired>, mut scene: ResMut<Scene>) {
    for r in repaired.read() {
        scene.repairs.push(r.report.to_string());
    }
}

fn draw_scalpel(
    mut gizmos: Gizmos,
    options: Res<Options>,
    scene: Res<Scene>,
    scalpels: Query<(&GlobalTransform, &Scalpel)>,
    hands: Query<&GlobalTransform, (With<Hand>, Without<Scalpel>)>,
) {
    // (Not once a scripted picture's script has played.)
    if !options.script.is_empty() && scene.next >= options.script.len() {
        return;
    }
    for (g, s) in &scalpels {
        gizmos.line(
            g.transform_point(Vec3::ZERO),
            g.transform_point(Vec3::NEG_Y * s.length),
            Color::srgb(0.85, 0.88, 0.92),
        );
    }
    // The hand's blade while it hovers, dimmer.
    for g in &hands {
        gizmos.line(
            g.transform_point(Vec3::ZERO),
            g.transform_point(Vec3::NEG_Y * HAND),
            Color::srgb(0.55, 0.58, 0.62),
        );
    }
}

fn panel(
    mut contexts: EguiContexts,
    scene: Res<Scene>,
    options: Res<Options>,
    states: Query<(&SurfaceCutState, Option<&Name>)>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("character")
        .default_pos(egui::pos2(8.0, 8.0))
        .resizable(false)
        .show(ctx, |ui| {
            for (state, name) in &states {
                label(
                    ui,
                    format!(
                        "{}: {} triangles, {} incisions",
                        name.map_or("mesh", |n| n.as_str()),
                        state.mesh().face_count(),
                        state.incisions().len()
                    ),
                );
            }
            for r in &scene.repairs {
                label(ui, format!("repaired: {r}"));
            }
            let walk = if options.still() {
                "the walk stands still for the script or the picture"
            } else if scene.walking {
                "walking (space stops)"
            } else {
                "standing (space walks)"
            };
            label(ui, walk);
        });
    Ok(())
}

/// Saves one screenshot once the script has played and `--settle` seconds
/// have passed, with where the incisions are in it, then exits.
#[allow(clippy::too_many_arguments)]
fn screenshot_when_settled(
    mut commands: Commands,
    time: Res<Time<Real>>,
    options: Res<Options>,
    scene: Res<Scene>,
    cameras: Query<(&Camera, &GlobalTransform), With<Camera3d>>,
    windows: Query<&Window, With<bevy::window::PrimaryWindow>>,
    states: Query<(&SurfaceCutState, &GlobalTransform)>,
    pending: Query<(), Pending>,
    mut requested: Local<Option<Duration>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &options.screenshot else {
        return;
    };
    if scene.next < options.script.len() {
        return;
    }
    let now = time.elapsed();
    let ready = now.as_secs_f32() >= options.settle && !states.is_empty() && pending.is_empty();
    match cut_pixels::screenshot_step(&mut commands, path, now, ready, &mut requested) {
        cut_pixels::Shot::Take => {
            if let (Some((camera, at)), Ok(window)) = (cameras.iter().next(), windows.single()) {
                // The body stands in its rest pose where it is cut (the
                // back: joints the walk does not turn), so its mesh's
                // coordinates are where it is drawn.
                let size = UVec2::new(window.physical_width(), window.physical_height());
                let lines = cut_pixels::incisions_in_pixels(
                    camera,
                    at,
                    window.scale_factor(),
                    states.iter(),
                );
                if let Err(e) = cut_pixels::write_cut_file(path, size, &lines) {
                    error!("character: cannot write where the cut is: {e}");
                }
            }
        }
        cut_pixels::Shot::Exit(e) => {
            exit.write(e);
        }
        cut_pixels::Shot::Wait => {}
    }
}
