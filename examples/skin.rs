//! The main scene: the textured *Spot* mesh, loaded through the crate's kernel
//! (welded at its texture seams, validated), rendered with its texture, lit,
//! under an orbiting camera, and cut with a scalpel by the plugin.
//!
//! ```text
//! cargo run --release --example skin --features viewer
//! cargo run --release --example skin --features viewer -- --script docs/trajectories/spot_cut.json --screenshot spot.png
//! ```
//!
//! **Controls.** The scalpel (drawn as a line) follows the cursor, standing
//! on the surface point under it along the surface's normal. Hold the left
//! button to push it in: it pierces the skin and cuts as the mouse moves;
//! release to pull it out. Drag with the right button to orbit, scroll to
//! zoom; the camera turns slowly on its own when left alone. The incision's
//! edges are drawn in dark red.
//!
//! `--mesh PATH` shows another `.obj`/`.gltf`/`.glb` file (or a generator spec
//! such as `bell:14`); `--script FILE` plays a blade trajectory (the
//! `"segment"` format of `replay`, in the mesh's coordinates, one sample per
//! frame) instead of the mouse; `--screenshot PATH` saves a picture once the
//! script has played and the scene has rendered (waiting `--settle SECONDS`,
//! 4 by default, for the shaders) and exits.

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::picking::mesh_picking::ray_cast::{MeshRayCast, MeshRayCastSettings};
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_incision::cut::trajectory::{Sample, ScalpelKind, Trajectory};
use bevy_incision::mesh::io::load_or_generate;
use bevy_incision::mesh::{SurfaceMesh, metrics};
use bevy_incision::plugin::SurfaceCutState;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Resource, Clone)]
struct Options {
    mesh: String,
    script: Option<PathBuf>,
    screenshot: Option<PathBuf>,
    settle: f32,
}

/// The blade samples of `--script`, played one per frame; `None` between
/// strokes (the scalpel is pulled away).
#[derive(Resource, Default)]
struct Script {
    samples: Vec<Option<(Vec3, Vec3)>>,
    next: usize,
}

impl Script {
    fn done(&self) -> bool {
        self.next >= self.samples.len()
    }
}

/// The scalpel and the scene's size (for the blade's length).
#[derive(Component)]
struct Blade {
    size: f32,
}

#[derive(Resource)]
struct Surface(SurfaceMesh);

#[derive(Component)]
struct Orbit {
    yaw: f32,
    pitch: f32,
    distance: f32,
    target: Vec3,
    idle: f32,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        mesh: concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/spot/spot_triangulated.obj"
        )
        .to_string(),
        script: None,
        screenshot: None,
        settle: 4.0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--mesh" => o.mesh = it.next().ok_or("--mesh needs a path or spec")?,
            "--script" => o.script = Some(it.next().ok_or("--script needs a path")?.into()),
            "--screenshot" => {
                o.screenshot = Some(it.next().ok_or("--screenshot needs a path")?.into())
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
    let options = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!(
                "skin: {e}\nusage: skin [--mesh PATH|SPEC] [--script FILE] [--screenshot OUT.png] [--settle SECONDS]"
            );
            std::process::exit(2);
        }
    };
    let surface = match load_or_generate(&options.mesh) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("skin: cannot use {}: {e}", options.mesh);
            std::process::exit(2);
        }
    };
    let mut script = Script::default();
    if let Some(path) = &options.script {
        let t = match Trajectory::load(path) {
            Ok(t) if t.kind == ScalpelKind::Segment => t,
            Ok(_) => {
                eprintln!(
                    "skin: {}: a point trajectory; the skin needs a blade (\"segment\") trajectory",
                    path.display()
                );
                std::process::exit(2);
            }
            Err(e) => {
                eprintln!("skin: {}: {e}", path.display());
                std::process::exit(2);
            }
        };
        for stroke in &t.strokes {
            for s in stroke {
                if let Sample::Segment { head, tail } = *s {
                    script.samples.push(Some((head.as_vec3(), tail.as_vec3())));
                }
            }
            script.samples.push(None);
        }
    }
    let q = metrics::quality(&surface);
    println!(
        "skin: {} triangles, {} vertices, angles {:.1}°–{:.1}°",
        q.triangles, q.vertices, q.min_angle_deg, q.max_angle_deg
    );
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_incision: skin".into(),
                resolution: (960u32, 720u32).into(),
                ..default()
            }),
            ..default()
        }))
        .insert_resource(ClearColor(Color::srgb(0.11, 0.12, 0.14)))
        .insert_resource(options)
        .insert_resource(Surface(surface))
        .insert_resource(script)
        .add_plugins(IncisionPlugin::default())
        .add_systems(Startup, setup)
        .add_systems(
            Update,
            (
                orbit_camera,
                (follow_cursor, play_script).before(IncisionSystems::Sweep),
                draw_incisions.after(IncisionSystems::Regenerate),
                screenshot_when_settled,
            ),
        )
        .run()
}

fn setup(
    mut commands: Commands,
    surface: Res<Surface>,
    options: Res<Options>,
    assets: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut gizmo_config: ResMut<GizmoConfigStore>,
) {
    gizmo_config
        .config_mut::<DefaultGizmoConfigGroup>()
        .0
        .line
        .width = 3.0;
    let s = &surface.0;
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for v in s.vertices() {
        let p = s.position(v).as_vec3();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let centre = (lo + hi) / 2.0;
    let size = (hi - lo).length();
    let is_spot = options.mesh.ends_with("spot_triangulated.obj");
    let material = if is_spot && s.has_uvs() {
        StandardMaterial {
            base_color_texture: Some(assets.load("spot/spot_texture.png")),
            perceptual_roughness: 0.6,
            ..default()
        }
    } else {
        StandardMaterial {
            base_color: Color::srgb(0.93, 0.72, 0.64),
            perceptual_roughness: 0.6,
            double_sided: true,
            cull_mode: None,
            ..default()
        }
    };
    commands.spawn((
        Mesh3d(meshes.add(bevy_mesh_from_surface(s))),
        MeshMaterial3d(materials.add(material)),
        Transform::default(),
        // The sides of a cut are drawn 0.15 h̄ apart in the rendered mesh.
        CuttableSurface {
            opening: 0.15,
            ..default()
        },
    ));
    // The scalpel starts far away; it follows the cursor (or the script).
    commands.spawn((
        Scalpel {
            length: 0.12 * size,
        },
        Blade { size },
        Transform::from_translation(centre + Vec3::Y * 10.0 * size),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(2.0, 3.0, 2.5).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 400.0,
        ..default()
    });
    let orbit = Orbit {
        yaw: 2.3,
        pitch: 0.25,
        distance: 1.05 * size,
        target: centre,
        idle: 10.0,
    };
    commands.spawn((Camera3d::default(), orbit_transform(&orbit), orbit));
}

fn orbit_transform(o: &Orbit) -> Transform {
    let dir = Vec3::new(
        o.yaw.sin() * o.pitch.cos(),
        o.pitch.sin(),
        o.yaw.cos() * o.pitch.cos(),
    );
    Transform::from_translation(o.target + dir * o.distance).looking_at(o.target, Vec3::Y)
}

fn orbit_camera(
    time: Res<Time>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    options: Res<Options>,
    mut cameras: Query<(&mut Orbit, &mut Transform)>,
) {
    for (mut o, mut t) in &mut cameras {
        if buttons.pressed(MouseButton::Right) && motion.delta != Vec2::ZERO {
            o.yaw -= motion.delta.x * 0.008;
            o.pitch = (o.pitch + motion.delta.y * 0.008).clamp(-1.4, 1.4);
            o.idle = 0.0;
        }
        if scroll.delta.y != 0.0 {
            o.distance = (o.distance * (1.0 - 0.1 * scroll.delta.y)).max(0.05);
            o.idle = 0.0;
        }
        o.idle += time.delta_secs();
        // Turn slowly when left alone (not while taking a scripted picture).
        if o.idle > 3.0 && options.screenshot.is_none() {
            o.yaw += 0.25 * time.delta_secs();
        }
        *t = orbit_transform(&o);
    }
}

/// Places a blade from `head` to `tip`.
fn place(t: &mut Transform, scalpel: &mut Scalpel, head: Vec3, tip: Vec3) {
    let d = tip - head;
    scalpel.length = d.length().max(1e-6);
    *t = Transform::from_translation(head).with_rotation(Quat::from_rotation_arc(
        Vec3::NEG_Y,
        d.normalize_or(Vec3::NEG_Y),
    ));
}

/// The blade stands on the surface point under the cursor along its normal:
/// its tip just above the surface, or (left button held) pushed in.
fn follow_cursor(
    options: Res<Options>,
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    surfaces: Query<(), With<CuttableSurface>>,
    mut ray_cast: MeshRayCast,
    mut scalpels: Query<(&mut Transform, &mut Scalpel, &Blade)>,
) {
    if options.script.is_some() {
        return;
    }
    let (Ok(window), Ok((camera, cam))) = (windows.single(), cameras.single()) else {
        return;
    };
    let Some(cursor) = window.cursor_position() else {
        return;
    };
    let Ok(ray) = camera.viewport_to_world(cam, cursor) else {
        return;
    };
    let hit = ray_cast
        .cast_ray(ray, &MeshRayCastSettings::default())
        .iter()
        .find(|(e, _)| surfaces.contains(*e))
        .map(|(_, h)| (h.point, h.normal.normalize_or(Vec3::Y)));
    let Some((point, normal)) = hit else { return };
    for (mut t, mut scalpel, blade) in &mut scalpels {
        let depth = if buttons.pressed(MouseButton::Left) {
            -0.02 * blade.size
        } else {
            0.02 * blade.size
        };
        let tip = point + normal * depth;
        place(&mut t, &mut scalpel, tip + normal * 0.12 * blade.size, tip);
    }
}

/// Plays `--script`: one blade sample per frame.
fn play_script(
    mut script: ResMut<Script>,
    mut scalpels: Query<(&mut Transform, &mut Scalpel, &Blade)>,
) {
    if script.done() {
        return;
    }
    let sample = script.samples[script.next];
    script.next += 1;
    for (mut t, mut scalpel, blade) in &mut scalpels {
        match sample {
            Some((head, tip)) => place(&mut t, &mut scalpel, head, tip),
            None => {
                t.translation = Vec3::Y * 10.0 * blade.size;
            }
        }
    }
}

/// Draws the incisions (the cut mesh's boundary edges) and the scalpel.
fn draw_incisions(
    mut gizmos: Gizmos,
    surfaces: Query<(&SurfaceCutState, &GlobalTransform)>,
    scalpels: Query<(&GlobalTransform, &Scalpel)>,
) {
    for (state, g) in &surfaces {
        let m = state.mesh();
        for e in m.edges().filter(|&e| m.is_boundary_edge(e)) {
            let [a, b] = m.edge_vertices(e);
            let p = |v| g.transform_point(state.to_local(m.position(v)).as_vec3());
            gizmos.line(p(a), p(b), Color::srgb(0.45, 0.0, 0.02));
        }
    }
    for (g, s) in &scalpels {
        gizmos.line(
            g.transform_point(Vec3::ZERO),
            g.transform_point(Vec3::NEG_Y * s.length),
            Color::srgb(0.85, 0.88, 0.92),
        );
    }
}

/// Saves one screenshot after `--settle` seconds (debug builds need a few
/// seconds to compile shaders; earlier frames are black), then exits once the
/// file exists.
fn screenshot_when_settled(
    mut commands: Commands,
    time: Res<Time<Real>>,
    options: Res<Options>,
    script: Res<Script>,
    mut played: Local<Option<Duration>>,
    mut requested: Local<Option<Duration>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &options.screenshot else {
        return;
    };
    if !script.done() {
        return;
    }
    // Time since the script ended (or since start without a script).
    let since = *played.get_or_insert(time.elapsed());
    let now = time.elapsed() - since
        + if options.script.is_some() {
            Duration::ZERO
        } else {
            since
        };
    match *requested {
        None if now.as_secs_f32() >= options.settle => {
            commands
                .spawn(Screenshot::primary_window())
                .observe(save_to_disk(path.clone()));
            *requested = Some(now);
        }
        Some(at) if path.exists() || now - at > Duration::from_secs(30) => {
            if !path.exists() {
                error!("skin: the screenshot was not saved");
                exit.write(AppExit::error());
            } else {
                exit.write(AppExit::Success);
            }
        }
        _ => {}
    }
}
