//! What a frame of a cut sends to the GPU, and what it costs a rendering
//! app: a bell of about 100k or 1M triangles cut by a blade crossing it, drawn
//! as one mesh (`chunk_triangles: 0`) or in chunks (the default). Prints one
//! JSON line: the mesh bytes changed per frame of the cut (the sum of the
//! sizes of the mesh assets modified in that frame, which Bevy uploads
//! again), and, when rendering, the frame times while idle and while
//! cutting.
//!
//! ```text
//! cargo run --release --features viewer --example frame_upload -- --triangles 1m [--whole] [--headless]
//! xvfb-run -a -s "-screen 0 1280x960x24" cargo run --release --features viewer --example frame_upload -- --triangles 100k
//! ```
//!
//! Rendering waits `--settle` seconds (10 by default) for the shaders, then
//! measures `--idle` frames (60) without a cut and `--frames` frames (200)
//! of the cut.

use bevy::asset::AssetEvent;
use bevy::prelude::*;
use bevy_incision::mesh::generate::bell;
use bevy_incision::mesh::metrics::mean_edge_length;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use std::time::{Duration, Instant};

#[derive(Resource, Clone)]
struct Options {
    n: usize,
    whole: bool,
    headless: bool,
    settle: f32,
    idle: usize,
    frames: usize,
}

/// Where the run is: waiting for the shaders, measuring idle frames, then
/// cutting frames.
#[derive(Resource, Default)]
struct Run {
    started: Option<Instant>,
    last: Option<Instant>,
    idle: Vec<Duration>,
    cutting: Vec<Duration>,
    bytes: Vec<usize>,
    step: usize,
    /// Frames since the surface was first written.
    since_written: usize,
    h: f64,
    triangles: usize,
    chunks: usize,
}

#[derive(Component)]
struct Blade;

fn parse() -> Result<Options, String> {
    let mut o = Options {
        n: 224,
        whole: false,
        headless: false,
        settle: 10.0,
        idle: 60,
        frames: 200,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--whole" => o.whole = true,
            "--headless" => o.headless = true,
            "--triangles" => {
                o.n = match args.next().as_deref() {
                    Some("100k") => 224,
                    Some("1m") => 707,
                    Some("10k") => 71,
                    other => return Err(format!("--triangles 10k|100k|1m, not {other:?}")),
                }
            }
            flag @ ("--settle" | "--idle" | "--frames") => {
                let v = args.next().ok_or(format!("{flag} needs a value"))?;
                match flag {
                    "--settle" => o.settle = v.parse().map_err(|_| "--settle SECONDS")?,
                    "--idle" => o.idle = v.parse().map_err(|_| "--idle N")?,
                    _ => o.frames = v.parse().map_err(|_| "--frames N")?,
                }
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
                "frame_upload: {e}\nusage: frame_upload [--triangles 10k|100k|1m] [--whole] [--headless] \
                 [--settle S] [--idle N] [--frames N]"
            );
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    if options.headless {
        app.add_plugins((
            MinimalPlugins,
            bevy::asset::AssetPlugin::default(),
            bevy::mesh::MeshPlugin,
        ));
    } else {
        app.add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_incision: frame_upload".into(),
                resolution: (960u32, 720u32).into(),
                // Frames as fast as they come, not at the display's rate.
                present_mode: bevy::window::PresentMode::AutoNoVsync,
                ..default()
            }),
            ..default()
        }));
    }
    app.add_plugins(IncisionPlugin::default())
        .insert_resource(options)
        .init_resource::<Run>()
        .add_systems(Startup, setup)
        .add_systems(Update, drive.before(IncisionSystems::Sweep))
        .add_systems(Last, measure)
        .run()
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    options: Res<Options>,
    mut run: ResMut<Run>,
) {
    let surface = bell(options.n);
    run.h = mean_edge_length(&surface);
    run.triangles = surface.face_count();
    let mesh = meshes.add(bevy_mesh_from_surface(&surface));
    let mut e = commands.spawn((
        Mesh3d(mesh),
        CuttableSurface {
            chunk_triangles: if options.whole {
                0
            } else {
                bevy_incision::plugin::CHUNK_TRIANGLES
            },
            ..default()
        },
        // The bell's z up, seen from above and aside.
        Transform::from_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
    ));
    if !options.headless {
        e.insert(MeshMaterial3d::<StandardMaterial>::default());
    }
    let surface_entity = e.id();
    if !options.headless {
        commands.spawn((
            Camera3d::default(),
            Transform::from_xyz(0.0, 2.4, 2.2).looking_at(Vec3::ZERO, Vec3::Y),
        ));
        commands.spawn((
            DirectionalLight::default(),
            Transform::from_xyz(1.0, 3.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
        ));
    }
    // The blade lives in the bell's frame (a child of the surface), above
    // it until the cut starts.
    let (scalpel, at) = Scalpel::between(Vec3::new(-1.5, 0.1, 10.0), Vec3::new(-1.5, 0.1, 7.5));
    commands.spawn((scalpel, at, Blade, ChildOf(surface_entity)));
}

/// Once the surface was written, after the settling time and the idle
/// frames, the blade crosses the bell, h̄/4 a frame, along y = 0.1 (in the
/// bell's frame, z up).
fn drive(
    options: Res<Options>,
    mut run: ResMut<Run>,
    mut blades: Query<&mut Transform, With<Blade>>,
) {
    let now = Instant::now();
    let started = *run.started.get_or_insert(now);
    let settled = options.headless || now.duration_since(started).as_secs_f32() > options.settle;
    if !settled || run.since_written < 3 || !options.headless && run.idle.len() < options.idle {
        return;
    }
    let Ok(mut t) = blades.single_mut() else {
        return;
    };
    // From just outside the rim, inward.
    let x = -1.0 - 2.0 * run.h + run.step as f64 * run.h / 4.0;
    run.step += 1;
    let (_, place) = Scalpel::between(
        Vec3::new(x as f32, 0.1, 2.0),
        Vec3::new(x as f32, 0.1, -0.5),
    );
    *t = place;
}

fn measure(
    options: Res<Options>,
    mut run: ResMut<Run>,
    mut events: MessageReader<AssetEvent<Mesh>>,
    meshes: Res<Assets<Mesh>>,
    states: Query<&SurfaceCutState>,
    mut exit: MessageWriter<AppExit>,
) {
    let now = Instant::now();
    let frame = run.last.map(|l| now.duration_since(l));
    run.last = Some(now);
    let mut modified: Vec<AssetId<Mesh>> = Vec::new();
    for e in events.read() {
        if let AssetEvent::Modified { id } = e
            && !modified.contains(id)
        {
            modified.push(*id);
        }
    }
    if let Ok(state) = states.single() {
        run.chunks = state.chunk_meshes().count();
        run.since_written += 1;
    }
    let Some(started) = run.started else {
        return;
    };
    let settled = options.headless || now.duration_since(started).as_secs_f32() > options.settle;
    if !settled {
        return;
    }
    if run.step == 0 {
        if let Some(d) = frame
            && !options.headless
        {
            run.idle.push(d);
        }
        return;
    }
    let bytes: usize = modified
        .iter()
        .filter_map(|id| meshes.get(*id))
        .map(|m| {
            m.attributes()
                .map(|(_, v)| v.get_bytes().len())
                .sum::<usize>()
                + m.indices().map_or(0, |i| i.len() * 4)
        })
        .sum();
    run.bytes.push(bytes);
    if let Some(d) = frame {
        run.cutting.push(d);
    }
    if run.bytes.len() >= options.frames {
        let ms = |v: &[Duration], q: f64| {
            let mut s: Vec<_> = v.to_vec();
            s.sort();
            s.get(((s.len() as f64 * q) as usize).min(s.len().saturating_sub(1)))
                .map_or(f64::NAN, |d| d.as_secs_f64() * 1e3)
        };
        let mean_bytes = run.bytes.iter().sum::<usize>() as f64 / run.bytes.len() as f64;
        let max_bytes = run.bytes.iter().max().copied().unwrap_or(0);
        let changed = run.bytes.iter().filter(|&&b| b > 0).count();
        println!(
            "{{\"triangles\": {}, \"chunks\": {}, \"frames\": {}, \"frames_changed\": {changed}, \"mean_bytes_per_frame\": {mean_bytes:.0}, \"max_bytes_per_frame\": {max_bytes}, \"idle_median_ms\": {:.2}, \"cutting_median_ms\": {:.2}, \"cutting_p90_ms\": {:.2}, \"cutting_max_ms\": {:.2}}}",
            run.triangles,
            run.chunks,
            run.bytes.len(),
            ms(&run.idle, 0.5),
            ms(&run.cutting, 0.5),
            ms(&run.cutting, 0.9),
            ms(&run.cutting, 1.0),
        );
        exit.write(AppExit::Success);
    }
}
