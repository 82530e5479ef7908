//! The main scene: the textured *Spot* mesh, loaded through the crate's kernel
//! (welded at its texture seams, validated) and rendered with its texture,
//! lit, under an orbiting camera.
//!
//! ```text
//! cargo run --release --example skin --features viewer
//! cargo run --release --example skin --features viewer -- --screenshot spot.png
//! ```
//!
//! Drag with the left mouse button to orbit, scroll to zoom; the camera turns
//! slowly on its own when left alone. The cutting scalpel arrives with the
//! plugin (the next issues); this scene already shows the mesh it will cut.
//!
//! `--mesh PATH` shows another `.obj`/`.gltf`/`.glb` file (or a generator spec
//! such as `bell:14`); `--screenshot PATH` saves a picture once the scene has
//! rendered (waiting `--settle SECONDS`, 4 by default, for the shaders) and
//! exits.

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_incision::mesh::io::load_or_generate;
use bevy_incision::mesh::{SurfaceMesh, metrics};
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Resource, Clone)]
struct Options {
    mesh: String,
    screenshot: Option<PathBuf>,
    settle: f32,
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
        screenshot: None,
        settle: 4.0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--mesh" => o.mesh = it.next().ok_or("--mesh needs a path or spec")?,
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
                "skin: {e}\nusage: skin [--mesh PATH|SPEC] [--screenshot OUT.png] [--settle SECONDS]"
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
        .add_systems(Startup, setup)
        .add_systems(Update, (orbit_camera, screenshot_when_settled))
        .run()
}

fn setup(
    mut commands: Commands,
    surface: Res<Surface>,
    options: Res<Options>,
    assets: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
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
        if buttons.pressed(MouseButton::Left) && motion.delta != Vec2::ZERO {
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

/// Saves one screenshot after `--settle` seconds (debug builds need a few
/// seconds to compile shaders; earlier frames are black), then exits once the
/// file exists.
fn screenshot_when_settled(
    mut commands: Commands,
    time: Res<Time<Real>>,
    options: Res<Options>,
    mut requested: Local<Option<Duration>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &options.screenshot else {
        return;
    };
    let now = time.elapsed();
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
