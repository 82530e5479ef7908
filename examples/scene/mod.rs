//! The 3D scenes' shared code (`skin`, `surface`, `compare`): a mesh (or two,
//! side by side) cut through the plugin by a scalpel that follows the cursor
//! or a script, an orbiting camera, and an egui panel.
//!
//! **Controls.** The scalpel (drawn as a line) follows the cursor, standing
//! on the surface point under it along the surface's normal. Hold the left
//! button to push it in: it pierces the skin (or enters through the mesh's
//! rim) and cuts as the mouse moves; release to pull it out. Drag with the
//! right button to orbit, scroll to zoom; the camera turns slowly on its own
//! when left alone. The incisions' edges are drawn in dark red. The panel
//! shows the triangle count, the smallest and largest angle (of the whole
//! mesh, and of the triangles the cut made or changed), how far the
//! incisions stray from the scalpel's path (the Hausdorff distance, over h̄)
//! and a histogram of smallest angles; it sets `eps_edge`, `eps_entry`, `eps_exit` and the
//! cutter (applied on *Reset*), toggles a wireframe, and records the scalpel
//! path and plays it back. The scalpel ignores the mouse over the panel.
//!
//! Arguments: `--mesh PATH|SPEC` another `.obj`/`.gltf`/`.glb` file or a
//! generator spec; `--script FILE` plays a blade trajectory (the `"segment"`
//! format of `replay`, in the mesh's coordinates, one sample per frame)
//! instead of the mouse (`--repeat` plays it over and over, cutting the mesh
//! as cut so far: a soak test); `--screenshot PATH` saves a picture once the script
//! has played and the scene has rendered (waiting `--settle SECONDS`, 4 by
//! default, for the shaders), writes where the incisions are in it (`PATH`
//! with extension `.cut.json`, for `screenshot_check --along`) and exits;
//! `--opening F` parts the sides of a cut by `F` h̄ (0.15 by default) so
//! that the wound walls show between them, and `--closeup` puts the camera
//! close to the planned incision and leaves the cut's dark red line out, so
//! that the wound shows as its walls draw it.

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::picking::mesh_picking::ray_cast::{MeshRayCast, MeshRayCastSettings};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_incision::cut::trajectory::{Sample, ScalpelKind, Trajectory};
use bevy_incision::geom::closest_point_on_triangle;
use bevy_incision::mesh::SurfaceMesh;
use bevy_incision::mesh::io::load_or_generate_repaired;
use bevy_incision::mesh::metrics::{self, AngleHistogram};
use bevy_incision::plugin::SurfaceCutState;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

pub mod cut_pixels;
pub mod panel_text;
pub mod wound;
use panel_text::label;

/// What distinguishes one scene from another.
pub struct SceneSpec {
    /// The example's name, for messages and the window title.
    pub name: &'static str,
    /// The mesh shown without `--mesh`: a generator spec, or a file under
    /// the asset folder (`assets/…`, found as Bevy finds its assets: see
    /// [`asset_path`]).
    pub mesh: &'static str,
    /// Two copies side by side, cut by the Delaunay method (left) and by
    /// subdivision (right) along the same path.
    pub compare: bool,
    /// The visual opening of the cuts, as a fraction of h̄.
    pub opening: f64,
    /// A planned incision: the straight line between these two points (in
    /// the mesh's coordinates), laid onto the surface, drawn dashed and
    /// scored in the panel.
    pub plan: Option<[[f32; 3]; 2]>,
}

#[derive(Resource, Clone)]
struct Options {
    name: &'static str,
    mesh: String,
    script: Option<PathBuf>,
    screenshot: Option<PathBuf>,
    settle: f32,
    compare: bool,
    opening: f64,
    repeat: bool,
    plan: Option<[[f32; 3]; 2]>,
    /// `--closeup`: the camera close to the planned incision, the cut drawn
    /// by its wound walls alone (no dark red line over them).
    closeup: bool,
}

/// Blade samples to play, one per frame, for each scalpel of the script;
/// `None` between strokes (the scalpel is pulled away).
#[derive(Resource, Default)]
struct Script {
    samples: Vec<Vec<Option<(Vec3, Vec3)>>>,
    next: usize,
}

impl Script {
    fn done(&self) -> bool {
        self.next >= self.len()
    }

    fn len(&self) -> usize {
        self.samples.iter().map(Vec::len).max().unwrap_or(0)
    }

    /// How many scalpels each copy of the mesh gets: one per scalpel of the
    /// script (one for the mouse).
    fn scalpels(&self) -> usize {
        self.samples.len().max(1)
    }
}

/// The mesh as loaded and the scene's size.
#[derive(Resource)]
struct Surface {
    mesh: SurfaceMesh,
    size: f32,
}

/// The panel's settings and what it shows.
#[derive(Resource)]
struct Panel {
    eps_edge: f64,
    eps_entry: f64,
    eps_exit: f64,
    subdivision: bool,
    wireframe: bool,
    recording: bool,
    pointer_over: bool,
    reset: bool,
    message: String,
}

/// A cuttable copy of the mesh and where it sits.
#[derive(Component)]
struct Copy {
    place: Transform,
    label: &'static str,
}

/// Scalpel `index` (of the script; the mouse moves scalpel 0) of the copy
/// placed at `place`.
#[derive(Component)]
struct Blade {
    place: Transform,
    index: usize,
}

#[derive(Component)]
struct Orbit {
    yaw: f32,
    pitch: f32,
    distance: f32,
    target: Vec3,
    idle: f32,
}

fn parse_args(spec: &SceneSpec) -> Result<Options, String> {
    let mut o = Options {
        name: spec.name,
        mesh: asset_path(spec.mesh),
        script: None,
        screenshot: None,
        settle: 4.0,
        compare: spec.compare,
        opening: spec.opening,
        repeat: false,
        plan: spec.plan,
        closeup: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--mesh" => o.mesh = it.next().ok_or("--mesh needs a path or spec")?,
            "--script" => o.script = Some(it.next().ok_or("--script needs a path")?.into()),
            "--repeat" => o.repeat = true,
            "--closeup" => o.closeup = true,
            "--opening" => {
                o.opening = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--opening needs a fraction of the mean edge length")?
            }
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

/// `path` under the folder Bevy's `AssetServer` loads from, if it starts
/// with `assets/` (else `path` as it is: a generator spec or a file named on
/// the command line): `BEVY_ASSET_ROOT` if set, else the crate's folder
/// under `cargo run`, else the executable's folder. A scene built once and
/// moved elsewhere finds its mesh and its texture the same way: beside the
/// executable, or where `BEVY_ASSET_ROOT` says.
pub fn asset_path(path: &str) -> String {
    match path.strip_prefix("assets/") {
        Some(_) => bevy::asset::io::file::FileAssetReader::get_base_path()
            .join(path)
            .to_string_lossy()
            .into_owned(),
        None => path.to_string(),
    }
}

/// `x`, a length, distance, share or duration, shown without a sign: no
/// "-0.0" for a path not yet walked (a zero computed with a sign, or a
/// rounding below zero).
pub fn nonnegative(x: f64) -> f64 {
    if x > 0.0 { x } else { 0.0 }
}

fn script_from(t: &Trajectory) -> Script {
    let mut script = Script::default();
    for strokes in t.scalpels() {
        let mut samples = Vec::new();
        for stroke in strokes {
            for s in stroke {
                if let Sample::Segment { head, tail } = *s {
                    samples.push(Some((head.as_vec3(), tail.as_vec3())));
                }
            }
            samples.push(None);
        }
        script.samples.push(samples);
    }
    script
}

/// Runs the scene.
pub fn run(spec: SceneSpec) -> AppExit {
    let options = match parse_args(&spec) {
        Ok(o) => o,
        Err(e) => {
            eprintln!(
                "{}: {e}\nusage: {} [--mesh PATH|SPEC] [--script FILE [--repeat]] [--screenshot OUT.png] [--settle SECONDS]",
                spec.name, spec.name
            );
            std::process::exit(2);
        }
    };
    let mesh = match load_or_generate_repaired(&options.mesh) {
        Ok((s, repaired)) => {
            if let Some(report) = repaired {
                eprintln!(
                    "{}: {} repaired before cutting: {report}",
                    spec.name, options.mesh
                );
            }
            s
        }
        Err(e) => {
            eprintln!("{}: cannot use {}: {e}", spec.name, options.mesh);
            if spec.mesh.starts_with("assets/") && options.mesh == asset_path(spec.mesh) {
                eprintln!(
                    "The scene looks for its assets as Bevy does: under BEVY_ASSET_ROOT if set, \
                     else the crate's folder under `cargo run`, else the executable's folder. \
                     Copy the crate's `assets/` folder beside the executable, or set \
                     BEVY_ASSET_ROOT to the folder that holds it."
                );
            }
            std::process::exit(2);
        }
    };
    let mut script = Script::default();
    if let Some(path) = &options.script {
        match Trajectory::load(path) {
            Ok(t) if t.kind == ScalpelKind::Segment => script = script_from(&t),
            Ok(_) => {
                eprintln!(
                    "{}: {}: a point trajectory; this scene needs a blade (\"segment\") trajectory",
                    spec.name,
                    path.display()
                );
                std::process::exit(2);
            }
            Err(e) => {
                eprintln!("{}: {}: {e}", spec.name, path.display());
                std::process::exit(2);
            }
        }
    }
    let q = metrics::quality(&mesh);
    println!(
        "{}: {} triangles, {} vertices, angles {:.1}°–{:.1}°",
        spec.name, q.triangles, q.vertices, q.min_angle_deg, q.max_angle_deg
    );
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for v in mesh.vertices() {
        let p = mesh.position(v).as_vec3();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let size = (hi - lo).length();
    let defaults = CuttableSurface::default();
    App::new()
        .add_plugins(
            DefaultPlugins.set(WindowPlugin {
                primary_window: Some(Window {
                    title: format!("bevy_incision: {}", spec.name),
                    resolution: if spec.compare {
                        (1280u32, 720u32)
                    } else {
                        (960u32, 720u32)
                    }
                    .into(),
                    ..default()
                }),
                ..default()
            }),
        )
        .add_plugins(EguiPlugin::default())
        .insert_resource(ClearColor(Color::srgb(0.11, 0.12, 0.14)))
        .insert_resource(options)
        .insert_resource(Surface { mesh, size })
        .insert_resource(script)
        .insert_resource(Panel {
            eps_edge: defaults.eps_edge,
            eps_entry: defaults.eps_entry,
            eps_exit: defaults.eps_exit,
            subdivision: false,
            wireframe: false,
            recording: false,
            pointer_over: false,
            reset: false,
            message: String::new(),
        })
        .add_plugins(IncisionPlugin::default())
        .add_systems(Startup, (setup, spawn_copies))
        .add_systems(EguiPrimaryContextPass, panel)
        .add_systems(
            Update,
            (
                orbit_camera,
                reset_when_asked,
                (follow_cursor, play_script)
                    .chain()
                    .before(IncisionSystems::Sweep),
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
    mut gizmo_config: ResMut<GizmoConfigStore>,
) {
    gizmo_config
        .config_mut::<DefaultGizmoConfigGroup>()
        .0
        .line
        .width = 3.0;
    let s = &surface.mesh;
    let mesh_centre = s.vertices().map(|v| s.position(v).as_vec3()).sum::<Vec3>()
        / s.vertex_count().max(1) as f32;
    let placed = places(&options, surface.size);
    let centre = placed
        .iter()
        .map(|(p, ..)| p.transform_point(mesh_centre))
        .sum::<Vec3>()
        / placed.len() as f32;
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
    // The compare scene looks at its two copies from the front, a little to
    // the left of their middle so the panel does not hide the first.
    let orbit = if options.compare {
        Orbit {
            yaw: 0.0,
            pitch: 0.6,
            distance: 2.3 * surface.size,
            target: centre - Vec3::X * 0.2 * surface.size,
            idle: 10.0,
        }
    } else if let (true, Some([a, b])) = (options.closeup, options.plan) {
        // Close to the middle of the planned incision.
        Orbit {
            yaw: 2.3,
            pitch: 0.25,
            distance: 0.3 * surface.size,
            target: placed[0]
                .0
                .transform_point((Vec3::from(a) + Vec3::from(b)) * 0.5),
            idle: 10.0,
        }
    } else {
        Orbit {
            yaw: 2.3,
            pitch: 0.25,
            distance: 1.05 * surface.size,
            target: centre,
            idle: 10.0,
        }
    };
    commands.spawn((Camera3d::default(), orbit_transform(&orbit), orbit));
}

/// Where the copies sit: one at the origin, or two side by side. A
/// generated mesh (`bell:14`, …) has its up along +z and is turned to stand
/// on Bevy's +y; a file is shown as it is.
fn places(options: &Options, size: f32) -> Vec<(Transform, &'static str, bool)> {
    let turn = if std::path::Path::new(&options.mesh).exists() {
        Quat::IDENTITY
    } else {
        Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)
    };
    let at = |x: f32| Transform::from_translation(Vec3::X * x).with_rotation(turn);
    if options.compare {
        let d = 0.55 * size;
        vec![(at(-d), "Delaunay", false), (at(d), "subdivision", true)]
    } else {
        vec![(at(0.0), "", false)]
    }
}

/// Spawns the cuttable copies (and their scalpels) with the panel's settings.
#[allow(clippy::too_many_arguments)]
fn spawn_copies(
    mut commands: Commands,
    surface: Res<Surface>,
    options: Res<Options>,
    panel: Res<Panel>,
    script: Res<Script>,
    assets: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut wound: Local<Option<Entity>>,
) {
    let s = &surface.mesh;
    let wound =
        *wound.get_or_insert_with(|| wound::spawn_wound_look(&mut commands, &mut materials));
    let is_spot = options.mesh.ends_with("spot_triangulated.obj");
    let material = materials.add(if is_spot && s.has_uvs() {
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
    });
    let mesh = meshes.add(bevy_mesh_from_surface(s));
    let plan = options.plan.map(|[a, b]| PlannedIncision {
        points: laid_on(s, Vec3::from(a), Vec3::from(b), 24),
        tolerance: None,
    });
    for (place, label, subdivision) in places(&options, surface.size) {
        let cutter = if subdivision || panel.subdivision {
            CutterChoice::Subdivision
        } else {
            CutterChoice::Delaunay
        };
        let mut copy = commands.spawn((
            Mesh3d(mesh.clone()),
            MeshMaterial3d(material.clone()),
            place,
            CuttableSurface {
                cutter,
                eps_edge: panel.eps_edge,
                eps_entry: panel.eps_entry,
                eps_exit: panel.eps_exit,
                opening: options.opening,
                walls: true,
                // Tiles of about 1024 triangles: Spot (5,856) is drawn in
                // several chunks, so the scripted pictures check them.
                chunk_triangles: 1024,
                ..default()
            },
            Copy { place, label },
            WoundLook(wound),
        ));
        if let Some(plan) = &plan {
            copy.insert(plan.clone());
        }
        // The scalpels start far away; the first follows the cursor (or
        // the script, which may move several).
        for index in 0..script.scalpels() {
            commands.spawn((
                Scalpel {
                    length: 0.12 * surface.size,
                },
                Blade { place, index },
                Transform::from_translation(Vec3::Y * 10.0 * surface.size),
            ));
        }
    }
}

/// Reset: the copies and scalpels are replaced by fresh ones with the
/// panel's settings.
fn reset_when_asked(
    mut commands: Commands,
    mut panel: ResMut<Panel>,
    copies: Query<Entity, With<Copy>>,
    blades: Query<Entity, With<Blade>>,
) {
    if !panel.reset {
        return;
    }
    panel.reset = false;
    for e in copies.iter().chain(blades.iter()) {
        commands.entity(e).despawn();
    }
    commands.run_system_cached(spawn_copies);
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
    panel: Res<Panel>,
    mut cameras: Query<(&mut Orbit, &mut Transform)>,
) {
    for (mut o, mut t) in &mut cameras {
        if !panel.pointer_over {
            if buttons.pressed(MouseButton::Right) && motion.delta != Vec2::ZERO {
                o.yaw -= motion.delta.x * 0.008;
                o.pitch = (o.pitch + motion.delta.y * 0.008).clamp(-1.4, 1.4);
                o.idle = 0.0;
            }
            if scroll.delta.y != 0.0 {
                o.distance = (o.distance * (1.0 - 0.1 * scroll.delta.y)).max(0.05);
                o.idle = 0.0;
            }
        }
        if buttons.pressed(MouseButton::Left) {
            o.idle = 0.0;
        }
        o.idle += time.delta_secs();
        // Turn slowly when left alone (not while taking a scripted picture).
        if o.idle > 3.0 && options.screenshot.is_none() && options.script.is_none() {
            o.yaw += 0.25 * time.delta_secs();
        }
        *t = orbit_transform(&o);
    }
}

/// Places a blade from `head` to `tip`.
fn place(t: &mut Transform, scalpel: &mut Scalpel, head: Vec3, tip: Vec3) {
    (*scalpel, *t) = Scalpel::between(head, tip);
}

/// The blade stands on the surface point under the cursor along its normal:
/// its tip just above the surface, or (left button held) pushed in. In the
/// compare scene both copies' scalpels follow the same point of the mesh.
#[allow(clippy::too_many_arguments)]
fn follow_cursor(
    options: Res<Options>,
    surface: Res<Surface>,
    panel: Res<Panel>,
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    copies: Query<&Copy>,
    chunks: Query<&SurfaceChunk>,
    mut ray_cast: MeshRayCast,
    mut scalpels: Query<(&mut Transform, &mut Scalpel, &Blade)>,
) {
    if options.script.is_some() || panel.pointer_over {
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
        .find_map(|(e, h)| {
            // A large surface is drawn in chunks, on child entities.
            let e = chunks.get(*e).map_or(*e, |c| c.surface);
            copies.get(e).ok().map(|c| (c.place, h.point, h.normal))
        });
    let Some((hit_copy, point, normal)) = hit else {
        return;
    };
    // The point and normal in the mesh's own coordinates.
    let local = hit_copy.compute_affine().inverse().transform_point3(point);
    let normal = (hit_copy.rotation.inverse() * normal).normalize_or(Vec3::Y);
    let size = surface.size;
    for (mut t, mut scalpel, blade) in &mut scalpels {
        if blade.index != 0 {
            continue;
        }
        let depth = if buttons.pressed(MouseButton::Left) {
            -0.02 * size
        } else {
            0.02 * size
        };
        let tip = local + normal * depth;
        let to_world = |p: Vec3| blade.place.transform_point(p);
        place(
            &mut t,
            &mut scalpel,
            to_world(tip + normal * 0.12 * size),
            to_world(tip),
        );
    }
}

/// Plays the script: one blade sample per frame, in the mesh's coordinates.
fn play_script(
    mut script: ResMut<Script>,
    options: Res<Options>,
    surface: Res<Surface>,
    mut scalpels: Query<(&mut Transform, &mut Scalpel, &Blade)>,
) {
    if script.done() && options.repeat && script.len() > 0 {
        // `--repeat`: over and over, on the mesh as cut so far (a soak test).
        script.next = 0;
    }
    if script.done() {
        return;
    }
    let next = script.next;
    script.next += 1;
    for (mut t, mut scalpel, blade) in &mut scalpels {
        let sample = script
            .samples
            .get(blade.index)
            .and_then(|s| s.get(next))
            .copied()
            .flatten();
        match sample {
            Some((head, tip)) => place(
                &mut t,
                &mut scalpel,
                blade.place.transform_point(head),
                blade.place.transform_point(tip),
            ),
            None => t.translation = Vec3::Y * 10.0 * surface.size,
        }
    }
}

/// The straight line from `a` to `b` laid onto the mesh: `n` + 1 points
/// along it, each moved to the closest point of the surface.
fn laid_on(mesh: &SurfaceMesh, a: Vec3, b: Vec3, n: usize) -> Vec<Vec3> {
    (0..=n)
        .map(|k| {
            let p = a.lerp(b, k as f32 / n as f32).as_dvec3();
            mesh.faces()
                .map(|f| {
                    let [x, y, z] = mesh.face_positions(f);
                    closest_point_on_triangle(p, x, y, z).0
                })
                .min_by(|u, v| u.distance_squared(p).total_cmp(&v.distance_squared(p)))
                .unwrap_or(p)
                .as_vec3()
        })
        .collect()
}

/// Draws the incisions (the cut meshes' boundary edges), the wireframe when
/// asked, and the scalpels.
fn draw_incisions(
    mut gizmos: Gizmos,
    panel: Res<Panel>,
    options: Res<Options>,
    surface: Res<Surface>,
    surfaces: Query<(
        &SurfaceCutState,
        &GlobalTransform,
        Option<&PlannedIncision>,
        Option<&PlayCut>,
    )>,
    scalpels: Query<(&GlobalTransform, &Scalpel)>,
    cameras: Query<&GlobalTransform, With<Camera3d>>,
) {
    let eye = cameras
        .iter()
        .next()
        .map_or(Vec3::ZERO, |c| c.translation());
    for (state, g, plan, play) in &surfaces {
        // The planned incision, dashed, drawn a little toward the eye so the
        // skin does not hide it.
        if let Some(plan) = plan {
            let dash = 0.012 * surface.size;
            let lift = |p: Vec3| {
                let w = g.transform_point(p);
                w + (eye - w).normalize_or_zero() * 0.004 * surface.size
            };
            let line: Vec<Vec3> = plan.points.iter().map(|&p| lift(p)).collect();
            let mut ends = vec![0.0f32];
            for w in line.windows(2) {
                ends.push(ends.last().unwrap() + w[0].distance(w[1]));
            }
            let total = *ends.last().unwrap();
            let at = |s: f32| -> Vec3 {
                let k = ends.partition_point(|&e| e < s).clamp(1, line.len() - 1);
                let (e0, e1) = (ends[k - 1], ends[k]);
                let t = if e1 > e0 { (s - e0) / (e1 - e0) } else { 0.0 };
                line[k - 1].lerp(line[k], t.clamp(0.0, 1.0))
            };
            let dashes = (total / dash).ceil() as usize;
            for k in (0..dashes).step_by(2) {
                let (s0, s1) = (k as f32 * dash, ((k + 1) as f32 * dash).min(total));
                // A dash bends with the line: a few pieces each.
                let pieces = 3;
                for q in 0..pieces {
                    let u = s0 + (s1 - s0) * q as f32 / pieces as f32;
                    let v = s0 + (s1 - s0) * (q + 1) as f32 / pieces as f32;
                    gizmos.line(at(u), at(v), Color::srgb(0.1, 0.75, 0.95));
                }
            }
        }
        // The blades of a replay, which no scalpel entity holds.
        if let Some(play) = play {
            for (_, b) in play.current_blades() {
                gizmos.line(
                    g.transform_point(b.head.as_vec3()),
                    g.transform_point(b.tip.as_vec3()),
                    Color::srgb(0.95, 0.85, 0.4),
                );
            }
        }
        let m = state.mesh();
        let p = |v| g.transform_point(state.to_local(m.position(v)).as_vec3());
        for e in m.edges() {
            let [a, b] = m.edge_vertices(e);
            if m.is_boundary_edge(e) && !(options.closeup && m.is_cut_edge(e)) {
                gizmos.line(p(a), p(b), Color::srgb(0.45, 0.0, 0.02));
            } else if panel.wireframe {
                gizmos.line(p(a), p(b), Color::srgba(0.1, 0.1, 0.12, 0.6));
            }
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

/// A bar chart of a histogram.
fn histogram(ui: &mut egui::Ui, counts: &[usize], color: egui::Color32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(220.0, 60.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(30));
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f32;
    let w = rect.width() / counts.len().max(1) as f32;
    for (i, &c) in counts.iter().enumerate() {
        // Square-root scale: the many untouched triangles do not hide the few.
        let h = (c as f32 / top).sqrt() * rect.height();
        let x = rect.left() + i as f32 * w;
        painter.rect_filled(
            egui::Rect::from_min_max(
                egui::pos2(x + 1.0, rect.bottom() - h),
                egui::pos2(x + w - 1.0, rect.bottom()),
            ),
            0.0,
            color,
        );
    }
}

#[allow(clippy::type_complexity)]
fn panel(
    mut commands: Commands,
    mut contexts: EguiContexts,
    mut panel: ResMut<Panel>,
    options: Res<Options>,
    surfaces: Query<(
        Entity,
        &SurfaceCutState,
        &Copy,
        Option<&CutScore>,
        Option<&RecordCut>,
        Has<PlayCut>,
    )>,
    mut before: Local<Vec<(Entity, SurfaceMesh)>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let panel = &mut *panel;
    // Each copy's mesh as it was when first seen, to tell the triangles the
    // cut made or changed.
    before.retain(|(e, _)| surfaces.contains(*e));
    for (e, state, ..) in &surfaces {
        if !before.iter().any(|(b, _)| *b == e) {
            before.push((e, state.mesh().clone()));
        }
    }
    egui::Window::new(options.name)
        .default_pos(egui::pos2(8.0, 8.0))
        .resizable(false)
        .show(ctx, |ui| {
            let mut copies: Vec<_> = surfaces.iter().collect();
            copies.sort_by(|a, b| a.2.place.translation.x.total_cmp(&b.2.place.translation.x));
            for (e, state, copy, score, ..) in copies.iter().copied() {
                let q = metrics::quality(state.mesh());
                if !copy.label.is_empty() {
                    label(ui, egui::RichText::new(copy.label).strong());
                }
                label(ui, format!(
                    "{} triangles, angles {:.1}°–{:.1}°",
                    q.triangles, q.min_angle_deg, q.max_angle_deg
                ));
                let changed = before
                    .iter()
                    .find(|(b, _)| *b == e)
                    .and_then(|(_, m)| metrics::changed_angles_deg(m, state.mesh()));
                label(ui, match changed {
                    Some((lo, hi)) => format!("cut triangles: angles {lo:.1}°–{hi:.1}°"),
                    None => "cut triangles: none yet".to_string(),
                });
                // How far the incisions stray from the scalpel's path, over
                // the mean edge length before cutting (as replay reports it).
                let h = before
                    .iter()
                    .find(|(b, _)| *b == e)
                    .map_or(1.0, |(_, m)| metrics::mean_edge_length(m));
                let hausdorff = state
                    .incisions()
                    .iter()
                    .filter(|r| r.realized.len() >= 2 && r.scalpel.len() >= 2)
                    .map(|r| metrics::hausdorff_polylines(&r.realized, &r.scalpel) / h)
                    .reduce(f64::max);
                if let Some(d) = hausdorff {
                    label(ui, format!("path to incision: at most {:.2} h", nonnegative(d)));
                }
                if let Some(s) = score {
                    let h = s.mean_edge;
                    label(ui, egui::RichText::new("planned incision (dashed)").strong());
                    label(ui, format!(
                        "covered {:.0}% (within {:.2} h), off it by {:.2} h at most, {:.2} h on average",
                        nonnegative(100.0 * s.coverage),
                        nonnegative(s.tolerance / h),
                        nonnegative(s.max_distance / h),
                        nonnegative(s.mean_distance / h)
                    ));
                    label(ui, format!(
                        "cut outside the plan: {:.1} h of {:.1} h",
                        nonnegative(s.outside_length / h),
                        nonnegative(s.incision_length / h)
                    ));
                    label(ui, format!(
                        "{} strokes, {} incisions, path {:.1} h, {:.1} s",
                        s.strokes,
                        s.incisions,
                        nonnegative(s.path_length / h),
                        nonnegative(s.seconds)
                    ));
                    label(ui, match s.min_angle_deg {
                        Some(a) => format!(
                            "{:+} triangles from the cut, none under {a:.1}°",
                            s.triangles_added
                        ),
                        None => "no triangle cut yet".to_string(),
                    });
                }
                let h = AngleHistogram::of(state.mesh(), 30);
                label(ui, "smallest angle per triangle, 0°–60°:");
                histogram(
                    ui,
                    &h.min_angle[..10.min(h.min_angle.len())],
                    egui::Color32::from_rgb(192, 57, 43),
                );
            }
            label(ui, "lengths in h: the mean edge length before cutting");
            ui.separator();
            ui.add(egui::Slider::new(&mut panel.eps_edge, 0.0..=0.6).text("eps_edge (h̄)"));
            ui.add(egui::Slider::new(&mut panel.eps_entry, 0.0..=0.5).text("eps_entry (h̄)"));
            ui.add(egui::Slider::new(&mut panel.eps_exit, 0.0..=0.5).text("eps_exit (h̄)"));
            if !options.compare {
                ui.horizontal(|ui| {
                    ui.radio_value(&mut panel.subdivision, false, "Delaunay");
                    ui.radio_value(&mut panel.subdivision, true, "subdivision");
                });
            }
            ui.checkbox(&mut panel.wireframe, "wireframe");
            if ui.button("Reset (applies the settings)").clicked() {
                panel.reset = true;
            }
            ui.separator();
            ui.horizontal(|ui| {
                let label = if panel.recording {
                    "Stop recording"
                } else {
                    "Record (on fresh skin)"
                };
                if ui.button(label).clicked() {
                    panel.recording = !panel.recording;
                    for (e, ..) in &copies {
                        if panel.recording {
                            commands.entity(*e).insert((ResetCut, RecordCut::default()));
                        }
                    }
                }
                if ui.button("Replay").clicked() {
                    panel.recording = false;
                    for (e, _, _, _, record, _) in &copies {
                        if let Some(r) = record.filter(|r| r.frames() > 0) {
                            commands.entity(*e).insert(PlayCut::new(r.trajectory()));
                        }
                    }
                }
                if ui.button("Save").clicked() {
                    for (_, _, copy, _, record, _) in &copies {
                        let Some(r) = record else { continue };
                        let path = if copy.label.is_empty() {
                            format!("{}_recorded.json", options.name)
                        } else {
                            format!("{}_{}_recorded.json", options.name, copy.label)
                        };
                        panel.message = match std::fs::write(&path, r.trajectory().to_json()) {
                            Ok(()) => format!("saved {path}"),
                            Err(e) => format!("cannot write {path}: {e}"),
                        };
                    }
                }
            });
            if let Some((.., Some(r), playing)) = copies.first() {
                label(ui, if *playing {
                    "replaying".to_string()
                } else {
                    format!("{} frames recorded", r.frames())
                });
            }
            if !panel.message.is_empty() {
                label(ui, panel.message.clone());
            }
        });
    panel.pointer_over = ctx.is_pointer_over_egui() || ctx.egui_wants_pointer_input();
    Ok(())
}

/// Saves one screenshot once the script has played and `--settle` seconds
/// have passed (debug builds need a few seconds to compile shaders; earlier
/// frames are black), writes where the incisions are in it
/// ([`cut_pixels`]), then exits once the file exists.
#[allow(clippy::too_many_arguments)]
fn screenshot_when_settled(
    mut commands: Commands,
    time: Res<Time<Real>>,
    options: Res<Options>,
    script: Res<Script>,
    cameras: Query<(&Camera, &GlobalTransform), With<Camera3d>>,
    windows: Query<&Window, With<bevy::window::PrimaryWindow>>,
    surfaces: Query<(&SurfaceCutState, &GlobalTransform)>,
    mut requested: Local<Option<Duration>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &options.screenshot else {
        return;
    };
    if !script.done() {
        return;
    }
    let now = time.elapsed();
    let ready = now.as_secs_f32() >= options.settle;
    match cut_pixels::screenshot_step(&mut commands, path, now, ready, &mut requested) {
        cut_pixels::Shot::Take => {
            if let (Some((camera, at)), Ok(window)) = (cameras.iter().next(), windows.single()) {
                let size = UVec2::new(window.physical_width(), window.physical_height());
                let lines =
                    cut_pixels::incisions_in_pixels(camera, at, window.scale_factor(), surfaces);
                if let Err(e) = cut_pixels::write_cut_file(path, size, &lines) {
                    error!("{}: cannot write where the cut is: {e}", options.name);
                }
            }
        }
        cut_pixels::Shot::Exit(e) => {
            exit.write(e);
        }
        cut_pixels::Shot::Wait => {}
    }
}
