//! The paper's planar demo: the grid of Figure 5.16 (`grid:5x5`, or
//! `--mesh grid:19x19` for Figure 5.8's) seen from above, cut by a point
//! scalpel under the mouse through the plugin.
//!
//! ```text
//! cargo run --release --example cut_2d --features viewer
//! cargo run --release --example cut_2d --features viewer -- --mesh grid:19x19
//! cargo run --release --example cut_2d --features viewer -- --script docs/trajectories/fig5_16.json --screenshot cut.png
//! ```
//!
//! Hold the left mouse button and drag across the grid to cut; release to
//! lift the scalpel. The triangulation is drawn thin, the boundary (and with
//! it every incision) thick. The panel shows the triangle count, the smallest
//! and largest angle and a histogram of smallest angles; it switches between
//! `grid:5x5` and `grid:19x19`, sets `eps_edge`, `eps_entry`, `eps_exit` and
//! the cutter (applied on *Reset*), and records the scalpel path, saves it
//! (`cut_2d_recorded.json`, a point trajectory for `replay`) and plays it
//! back; the scalpel ignores the mouse over the panel. `--script FILE` plays a
//! point trajectory (the format of the `replay` example, in the mesh's own
//! coordinates) instead of the mouse, one sample a frame, each of its
//! scalpels with a scalpel of its own (`--repeat`: over and over, a soak
//! test); `--screenshot PATH`
//! saves a picture once the script has played (or the scene has settled),
//! writes where the incisions are in it (`PATH` with extension `.cut.json`,
//! for `screenshot_check --along`) and exits.

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_incision::cut::trajectory::{Sample, Trajectory};
use bevy_incision::mesh::io::load_or_generate;
use bevy_incision::mesh::metrics::{self, AngleHistogram};
use bevy_incision::plugin::SurfaceCutState;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use std::f32::consts::FRAC_PI_2;
use std::path::PathBuf;
use std::time::Duration;

#[path = "scene/cut_pixels.rs"]
mod cut_pixels;

#[derive(Resource, Clone, Default)]
struct Options {
    mesh: String,
    /// The script's strokes, for each of its scalpels.
    script: Option<Vec<Vec<Vec<Vec2>>>>,
    screenshot: Option<PathBuf>,
    repeat: bool,
}

/// Where the scripted playback is: for each scalpel, its stroke and sample;
/// and when all had played.
#[derive(Resource, Default)]
struct Playback {
    at: Vec<(usize, usize)>,
    done_at: Option<Duration>,
}

/// Scalpel `.0` of the script (the mouse moves scalpel 0).
#[derive(Component)]
struct Blade(usize);

/// Everything `setup` spawns, despawned on reset.
#[derive(Component)]
struct SceneEntity;

/// The panel's settings.
#[derive(Resource)]
struct Panel {
    eps_edge: f64,
    eps_entry: f64,
    eps_exit: f64,
    subdivision: bool,
    /// Draw the interior edges (the triangulation), not only the boundary.
    wireframe: bool,
    recording: bool,
    recorded: Vec<Vec<Vec2>>,
    pointer_over: bool,
    reset: bool,
    message: String,
}

impl Default for Panel {
    fn default() -> Self {
        let d = CuttableSurface::default();
        Self {
            eps_edge: d.eps_edge,
            eps_entry: d.eps_entry,
            eps_exit: d.eps_exit,
            subdivision: false,
            wireframe: true,
            recording: false,
            recorded: Vec::new(),
            pointer_over: false,
            reset: false,
            message: String::new(),
        }
    }
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        mesh: "grid:5x5".into(),
        ..Default::default()
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--mesh" => o.mesh = it.next().ok_or("--mesh needs a spec or file")?,
            "--script" => {
                let path = it.next().ok_or("--script needs a trajectory file")?;
                let t = Trajectory::load(&path).map_err(|e| format!("{path}: {e}"))?;
                let strokes = t
                    .scalpels()
                    .map(|strokes| {
                        strokes
                            .iter()
                            .map(|s| {
                                s.iter()
                                    .filter_map(|x| {
                                        if let Sample::Point(p) = x {
                                            Some(p.as_vec2())
                                        } else {
                                            None
                                        }
                                    })
                                    .collect()
                            })
                            .collect()
                    })
                    .collect();
                o.script = Some(strokes);
            }
            "--screenshot" => {
                o.screenshot = Some(it.next().ok_or("--screenshot needs a path")?.into())
            }
            "--repeat" => o.repeat = true,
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
                "cut_2d: {e}\nusage: cut_2d [--mesh SPEC|FILE] [--script FILE [--repeat]] [--screenshot OUT.png]"
            );
            std::process::exit(2);
        }
    };
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_incision: cut_2d".into(),
                resolution: (800u32, 800u32).into(),
                ..default()
            }),
            ..default()
        }))
        .add_plugins(EguiPlugin::default())
        .add_plugins(IncisionPlugin::default())
        .insert_resource(ClearColor(Color::srgb(0.96, 0.96, 0.94)))
        .insert_resource(options)
        .init_resource::<Playback>()
        .init_resource::<Panel>()
        .add_systems(Startup, setup)
        .add_systems(EguiPrimaryContextPass, panel)
        .add_systems(Update, reset_when_asked.before(IncisionSystems::Sweep))
        .add_systems(
            Update,
            (
                drive_scalpel.before(IncisionSystems::Sweep),
                draw_mesh.after(IncisionSystems::Regenerate),
            ),
        )
        .add_systems(Update, (report, screenshot_when_done))
        .run()
}

fn setup(
    mut commands: Commands,
    options: Res<Options>,
    panel: Res<Panel>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut exit: MessageWriter<AppExit>,
) {
    let surface = match load_or_generate(&options.mesh) {
        Ok(s) => s,
        Err(e) => {
            error!("cut_2d: cannot use {}: {e}", options.mesh);
            exit.write(AppExit::error());
            return;
        }
    };
    let (mut lo, mut hi) = (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN));
    for v in surface.vertices() {
        let p = surface.position(v).truncate().as_vec2();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let centre = (lo + hi) / 2.0;
    let size = (hi - lo).max_element();
    commands.spawn((
        Mesh3d(meshes.add(bevy_mesh_from_surface(&surface))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.86, 0.90, 0.97),
            unlit: true,
            cull_mode: None,
            ..default()
        })),
        CuttableSurface {
            cutter: if panel.subdivision {
                CutterChoice::Subdivision
            } else {
                CutterChoice::Delaunay
            },
            eps_edge: panel.eps_edge,
            eps_entry: panel.eps_entry,
            eps_exit: panel.eps_exit,
            ..default()
        },
        SceneEntity,
    ));
    commands.spawn((
        SceneEntity,
        Camera3d::default(),
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: bevy::camera::ScalingMode::FixedVertical {
                viewport_height: size * 1.2,
            },
            ..OrthographicProjection::default_3d()
        }),
        Transform::from_xyz(centre.x, centre.y, 10.0).looking_at(centre.extend(0.0), Vec3::Y),
    ));
    // A blade pointing down -Z (the plane's normal), lifted above the plane;
    // one for each scalpel of the script.
    let scalpels = options.script.as_ref().map_or(1, |s| s.len().max(1));
    for index in 0..scalpels {
        commands.spawn((
            SceneEntity,
            Scalpel { length: 0.5 },
            Blade(index),
            Transform::from_xyz(lo.x - 1.0, centre.y, 1.0)
                .with_rotation(Quat::from_rotation_x(FRAC_PI_2)),
        ));
    }
}

/// Moves the blade: down into the plane (z from 0.25 to −0.25) where the
/// mouse or the script says, up out of it otherwise.
#[allow(clippy::too_many_arguments)]
fn drive_scalpel(
    options: Res<Options>,
    mut panel: ResMut<Panel>,
    mut playback: ResMut<Playback>,
    time: Res<Time<Real>>,
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut blades: Query<(&mut Transform, &Blade)>,
) {
    if let Some(script) = &options.script {
        let pb = &mut *playback;
        pb.at.resize(script.len(), (0, 0));
        let finished = |pb: &Playback| {
            pb.at
                .iter()
                .zip(script)
                .all(|(&(stroke, _), strokes)| stroke >= strokes.len())
        };
        if options.repeat && finished(pb) {
            // `--repeat`: over and over, on the mesh as cut so far.
            *pb = Playback::default();
            pb.at.resize(script.len(), (0, 0));
        }
        for (mut blade, &Blade(index)) in &mut blades {
            let (Some(strokes), Some((stroke, sample))) = (script.get(index), pb.at.get_mut(index))
            else {
                continue;
            };
            let (at, down) = match strokes.get(*stroke) {
                None => (blade.translation.truncate(), false),
                Some(s) if *sample < s.len() => {
                    *sample += 1;
                    (s[*sample - 1], true)
                }
                Some(_) => {
                    // One lifted frame between strokes.
                    *stroke += 1;
                    *sample = 0;
                    (blade.translation.truncate(), false)
                }
            };
            blade.translation = at.extend(if down { 0.25 } else { 1.0 });
        }
        if finished(pb) {
            pb.done_at.get_or_insert(time.elapsed());
        }
        return;
    }
    let Some((mut blade, _)) = blades.iter_mut().find(|(_, b)| b.0 == 0) else {
        return;
    };
    let (at, down) = {
        if panel.pointer_over {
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
        let Some(d) = ray.intersect_plane(Vec3::ZERO, InfinitePlane3d::new(Vec3::Z)) else {
            return;
        };
        let at = ray.get_point(d).truncate();
        let down = buttons.pressed(MouseButton::Left);
        if panel.recording {
            if buttons.just_pressed(MouseButton::Left) {
                panel.recorded.push(Vec::new());
            }
            if down && let Some(stroke) = panel.recorded.last_mut() {
                stroke.push(at);
            }
        }
        (at, down)
    };
    blade.translation = at.extend(if down { 0.25 } else { 1.0 });
}

fn draw_mesh(mut gizmos: Gizmos, panel: Res<Panel>, surfaces: Query<&SurfaceCutState>) {
    for state in &surfaces {
        let m = state.mesh();
        let place = |v| state.to_local(m.position(v)).as_vec3() + Vec3::Z * 0.01;
        for e in m.edges() {
            let [a, b] = m.edge_vertices(e);
            let (color, lift) = if m.is_boundary_edge(e) {
                (Color::srgb(0.1, 0.1, 0.12), 0.02)
            } else if !panel.wireframe {
                continue;
            } else {
                (Color::srgb(0.55, 0.58, 0.65), 0.0)
            };
            gizmos.line(place(a) + Vec3::Z * lift, place(b) + Vec3::Z * lift, color);
        }
    }
}

fn report(
    mut started: MessageReader<IncisionStarted>,
    mut finished: MessageReader<IncisionFinished>,
    mut remeshed: MessageReader<SurfaceRemeshed>,
) {
    for m in started.read() {
        info!(
            "cut_2d: incision {} started (scalpel {})",
            m.incision.0, m.scalpel
        );
    }
    for m in finished.read() {
        info!(
            "cut_2d: incision {} finished (scalpel {})",
            m.incision.0, m.scalpel
        );
    }
    if let Some(r) = remeshed.read().last() {
        debug!(
            "cut_2d: {} triangles, smallest angle {:.1}°",
            r.triangles, r.min_angle_deg
        );
    }
}

/// With `--screenshot`: waits for the script and at least 8 s (the shaders of a
/// debug build take seconds to compile; earlier frames are black), saves a
/// picture, and exits once it is written.
#[allow(clippy::too_many_arguments)]
fn screenshot_when_done(
    mut commands: Commands,
    options: Res<Options>,
    playback: Res<Playback>,
    time: Res<Time<Real>>,
    cameras: Query<(&Camera, &GlobalTransform), With<Camera3d>>,
    windows: Query<&Window, With<bevy::window::PrimaryWindow>>,
    surfaces: Query<(&SurfaceCutState, &GlobalTransform)>,
    mut requested: Local<Option<Duration>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &options.screenshot else {
        return;
    };
    let now = time.elapsed();
    let ready = match (&options.script, playback.done_at) {
        (Some(_), Some(done)) => {
            now >= done + Duration::from_secs(1) && now >= Duration::from_secs(8)
        }
        (Some(_), None) => false,
        (None, _) => now >= Duration::from_secs(8),
    };
    match cut_pixels::screenshot_step(&mut commands, path, now, ready, &mut requested) {
        cut_pixels::Shot::Take => {
            // Where the incisions are in the picture, for `screenshot_check --along`.
            if let (Some((camera, at)), Ok(window)) = (cameras.iter().next(), windows.single()) {
                let size = UVec2::new(window.physical_width(), window.physical_height());
                let lines =
                    cut_pixels::incisions_in_pixels(camera, at, window.scale_factor(), surfaces);
                if let Err(e) = cut_pixels::write_cut_file(path, size, &lines) {
                    error!("cut_2d: cannot write where the cut is: {e}");
                }
            }
        }
        cut_pixels::Shot::Exit(e) => {
            exit.write(e);
        }
        cut_pixels::Shot::Wait => {}
    }
}

/// Reset: the scene is rebuilt with the panel's settings (and mesh).
fn reset_when_asked(
    mut commands: Commands,
    mut panel: ResMut<Panel>,
    entities: Query<Entity, With<SceneEntity>>,
) {
    if !panel.reset {
        return;
    }
    panel.reset = false;
    for e in &entities {
        commands.entity(e).despawn();
    }
    commands.run_system_cached(setup);
}

/// A bar chart of a histogram.
fn histogram(ui: &mut egui::Ui, counts: &[usize]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(220.0, 60.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(30));
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f32;
    let w = rect.width() / counts.len().max(1) as f32;
    for (i, &c) in counts.iter().enumerate() {
        let h = (c as f32 / top).sqrt() * rect.height();
        let x = rect.left() + i as f32 * w;
        painter.rect_filled(
            egui::Rect::from_min_max(
                egui::pos2(x + 1.0, rect.bottom() - h),
                egui::pos2(x + w - 1.0, rect.bottom()),
            ),
            0.0,
            egui::Color32::from_rgb(192, 57, 43),
        );
    }
}

fn panel(
    mut contexts: EguiContexts,
    mut panel: ResMut<Panel>,
    mut options: ResMut<Options>,
    mut playback: ResMut<Playback>,
    surfaces: Query<&SurfaceCutState>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let panel = &mut *panel;
    egui::Window::new("cut_2d")
        .default_pos(egui::pos2(8.0, 8.0))
        .resizable(false)
        .default_open(options.screenshot.is_none())
        .show(ctx, |ui| {
            for state in &surfaces {
                let q = metrics::quality(state.mesh());
                ui.label(format!(
                    "{} triangles, angles {:.1}°–{:.1}°",
                    q.triangles, q.min_angle_deg, q.max_angle_deg
                ));
                let h = AngleHistogram::of(state.mesh(), 30);
                ui.label("smallest angle per triangle, 0°–60°:");
                histogram(ui, &h.min_angle[..10.min(h.min_angle.len())]);
            }
            ui.separator();
            ui.horizontal(|ui| {
                for grid in ["grid:5x5", "grid:19x19"] {
                    if ui.selectable_label(options.mesh == grid, grid).clicked() {
                        options.mesh = grid.to_string();
                        panel.reset = true;
                    }
                }
            });
            ui.add(egui::Slider::new(&mut panel.eps_edge, 0.0..=0.6).text("eps_edge (h̄)"));
            ui.add(egui::Slider::new(&mut panel.eps_entry, 0.0..=0.5).text("eps_entry (h̄)"));
            ui.add(egui::Slider::new(&mut panel.eps_exit, 0.0..=0.5).text("eps_exit (h̄)"));
            ui.horizontal(|ui| {
                ui.radio_value(&mut panel.subdivision, false, "Delaunay");
                ui.radio_value(&mut panel.subdivision, true, "subdivision");
            });
            ui.checkbox(&mut panel.wireframe, "wireframe");
            if ui.button("Reset (applies the settings)").clicked() {
                panel.reset = true;
            }
            ui.separator();
            ui.horizontal(|ui| {
                let label = if panel.recording {
                    "Stop recording"
                } else {
                    "Record"
                };
                if ui.button(label).clicked() {
                    if !panel.recording {
                        panel.recorded.clear();
                    }
                    panel.recording = !panel.recording;
                }
                if ui.button("Replay").clicked() && !panel.recorded.is_empty() {
                    options.script = Some(vec![panel.recorded.clone()]);
                    *playback = Playback::default();
                    panel.recording = false;
                    panel.reset = true;
                }
                if ui.button("Save").clicked() && !panel.recorded.is_empty() {
                    let strokes = panel
                        .recorded
                        .iter()
                        .map(|s| s.iter().map(|p| p.as_dvec2()).collect())
                        .collect();
                    let path = "cut_2d_recorded.json";
                    panel.message =
                        match std::fs::write(path, Trajectory::points(strokes).to_json()) {
                            Ok(()) => format!("saved {path}"),
                            Err(e) => format!("cannot write {path}: {e}"),
                        };
                }
            });
            ui.label(format!("{} recorded strokes", panel.recorded.len()));
            if !panel.message.is_empty() {
                ui.label(&panel.message);
            }
        });
    panel.pointer_over = ctx.is_pointer_over_egui() || ctx.egui_wants_pointer_input();
    Ok(())
}
