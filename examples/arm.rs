//! A skinned limb that keeps bending while it is cut: a generated tube of
//! about 5,000 triangles with a striped texture and tangents, skinned to two
//! joints (shoulder and elbow), its elbow swinging between −20° and −60°. The
//! plugin poses the skin on the CPU for the sweep (`SkinnedMesh` on a
//! `CuttableSurface`), maps each blade back to the bind pose through the
//! posed triangle it meets, cuts there, and the GPU skins the cut mesh with
//! the joint weights the cut carried onto its new vertices: the cut stays on
//! the skin as it moves.
//!
//! ```text
//! cargo run --release --example arm --features viewer
//! cargo run --release --example arm --features viewer -- --script docs/trajectories/arm_cut.json --screenshot arm.png
//! ```
//!
//! The scalpel stands on the posed skin under the cursor; hold the left
//! button to push it in and cut. `--script FILE` plays a blade trajectory in
//! the arm's bind pose (each sample posed with the elbow as it is in that
//! frame); `--screenshot PATH` stops the elbow at −40° once the script has
//! played, saves a picture after `--settle SECONDS` (4 by default), writes
//! where the incisions are in it (`PATH` with extension `.cut.json`) and
//! exits; `--closeup` looks at the elbow from near and leaves the cut's dark
//! red line out, so that the wound shows as its walls draw it.

#[path = "scene/cut_pixels.rs"]
#[allow(dead_code)]
mod cut_pixels;
#[path = "scene/panel_text.rs"]
mod panel_text;
#[path = "scene/wound.rs"]
mod wound;
use panel_text::label;

use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::NoFrustumCulling;
use bevy::image::Image;
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_incision::cut::trajectory::{Sample, Trajectory};
use bevy_incision::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

/// The tube: along x from 0 to `LENGTH`, radius `RADIUS`; the elbow at
/// x = `ELBOW`, where joint 1's weight rises smoothly over `BLEND`.
const LENGTH: f32 = 4.0;
const RADIUS: f32 = 0.45;
const ELBOW: f32 = 2.0;
const BLEND: f32 = 0.8;
/// The elbow angle in a picture (the forearm bent down, the cut along the
/// top running over the outside of the elbow).
const PICTURE_ANGLE: f32 = -40.0;

#[derive(Resource, Default)]
struct Options {
    script: Vec<(Vec3, Vec3)>,
    screenshot: Option<PathBuf>,
    settle: f32,
    /// `--closeup`: the camera close to the elbow, the cut drawn by its
    /// wound walls alone (no dark red line over them).
    closeup: bool,
}

/// The scene's state: which script sample is next, the elbow's angle, and
/// the entities.
#[derive(Resource)]
struct Arm {
    next: usize,
    frame: u64,
    angle: f32,
    /// Frames the elbow has stood still at the picture's angle.
    still: u32,
    elbow: Entity,
    surface: Entity,
    scalpel: Entity,
    triangles: Vec<[u32; 3]>,
    /// The tube's vertices in the bind pose.
    rest: Vec<Vec3>,
}

fn weight_of_elbow(x: f32) -> f32 {
    let t = ((x - (ELBOW - BLEND / 2.0)) / BLEND).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn elbow_transform(angle_deg: f32) -> Transform {
    Transform::from_xyz(ELBOW, 0.0, 0.0)
        .with_rotation(Quat::from_rotation_z(angle_deg.to_radians()))
}

/// A bind-pose point of the arm skinned with the elbow at `angle_deg`.
fn posed(p: Vec3, angle_deg: f32) -> Vec3 {
    let w = weight_of_elbow(p.x);
    let elbow = elbow_transform(angle_deg).to_matrix() * Mat4::from_translation(-Vec3::X * ELBOW);
    (Mat4::IDENTITY * (1.0 - w) + elbow * w).transform_point3(p)
}

/// The tube, with texture coordinates, normals, tangents, joints and weights.
fn tube() -> Mesh {
    let (rings, around) = (80usize, 32usize);
    let (mut p, mut n, mut uv, mut j, mut w, mut ix) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for i in 0..=rings {
        let x = LENGTH * i as f32 / rings as f32;
        for k in 0..=around {
            // The seam column k = around repeats k = 0 (the very same
            // position, so the kernel welds the seam shut) with u = 1.
            let a = std::f32::consts::TAU * (k % around) as f32 / around as f32;
            p.push([x, RADIUS * a.cos(), RADIUS * a.sin()]);
            n.push([0.0, a.cos(), a.sin()]);
            uv.push([k as f32 / around as f32, x / LENGTH]);
            let e = weight_of_elbow(x);
            j.push([0u16, 1, 0, 0]);
            w.push([1.0 - e, e, 0.0, 0.0]);
        }
    }
    let at = |i: usize, k: usize| (i * (around + 1) + k) as u32;
    for i in 0..rings {
        for k in 0..around {
            let (a, b, c, d) = (at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k + 1));
            ix.extend([a, c, b, a, d, c]);
        }
    }
    let mut mesh = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, p)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, n)
    .with_inserted_attribute(Mesh::ATTRIBUTE_UV_0, uv)
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        VertexAttributeValues::Uint16x4(j),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT, w)
    .with_inserted_indices(Indices::U32(ix));
    if let Err(e) = mesh.generate_tangents() {
        warn!("arm: no tangents: {e}");
    }
    mesh
}

/// Skin-coloured stripes around the limb.
fn stripes() -> Image {
    let (wd, ht) = (64u32, 64u32);
    let mut data = Vec::with_capacity((wd * ht * 4) as usize);
    for y in 0..ht {
        for x in 0..wd {
            let band = ((x / 8) + (y / 16)) % 2 == 0;
            let c = if band {
                [232, 182, 160, 255]
            } else {
                [214, 160, 140, 255]
            };
            data.extend(c);
        }
    }
    Image::new(
        Extent3d {
            width: wd,
            height: ht,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::default(),
    )
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        settle: 4.0,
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
                            o.script.push((head.as_vec3(), tail.as_vec3()));
                        }
                    }
                }
            }
            "--screenshot" => {
                o.screenshot = Some(it.next().ok_or("--screenshot needs a path")?.into())
            }
            "--closeup" => o.closeup = true,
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
                "arm: {e}\nusage: arm [--script FILE] [--screenshot OUT.png] [--settle SECONDS]"
            );
            std::process::exit(2);
        }
    };
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_incision: arm".into(),
                resolution: (960u32, 720u32).into(),
                ..default()
            }),
            ..default()
        }))
        .add_plugins((EguiPlugin::default(), IncisionPlugin::default()))
        .insert_resource(ClearColor(Color::srgb(0.11, 0.12, 0.14)))
        .insert_resource(options)
        .add_systems(Startup, setup)
        .add_systems(
            Update,
            (
                (bend, drive_scalpel).chain().before(IncisionSystems::Sweep),
                draw.after(IncisionSystems::Regenerate),
                screenshot_when_settled,
            ),
        )
        .add_systems(EguiPrimaryContextPass, panel)
        .run()
}

#[allow(clippy::too_many_arguments)]
fn setup(
    mut commands: Commands,
    mut gizmo_config: ResMut<GizmoConfigStore>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut images: ResMut<Assets<Image>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut bindposes: ResMut<Assets<SkinnedMeshInverseBindposes>>,
    options: Res<Options>,
) {
    let (config, _) = gizmo_config.config_mut::<DefaultGizmoConfigGroup>();
    config.line.width = 3.0;
    config.depth_bias = -0.01;
    let mesh = tube();
    let triangles: Vec<[u32; 3]> = match mesh.indices() {
        Some(ix) => ix
            .iter()
            .map(|i| i as u32)
            .collect::<Vec<_>>()
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        None => Vec::new(),
    };
    let rest: Vec<Vec3> = match mesh.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(VertexAttributeValues::Float32x3(p)) => p.iter().map(|&q| Vec3::from(q)).collect(),
        _ => Vec::new(),
    };
    let shoulder = commands.spawn(Transform::default()).id();
    let elbow = commands.spawn(elbow_transform(PICTURE_ANGLE)).id();
    let inverse = bindposes.add(SkinnedMeshInverseBindposes::from(vec![
        Mat4::IDENTITY,
        Mat4::from_translation(-Vec3::X * ELBOW),
    ]));
    let material = materials.add(StandardMaterial {
        base_color_texture: Some(images.add(stripes())),
        perceptual_roughness: 0.6,
        cull_mode: None,
        double_sided: true,
        ..default()
    });
    let wound = wound::spawn_wound_look(&mut commands, &mut materials);
    let surface = commands
        .spawn((
            Mesh3d(meshes.add(mesh)),
            MeshMaterial3d(material),
            Transform::default(),
            CuttableSurface {
                opening: 0.3,
                walls: true,
                ..default()
            },
            WoundLook(wound),
            SkinnedMesh {
                inverse_bindposes: inverse,
                joints: vec![shoulder, elbow],
            },
            NoFrustumCulling,
        ))
        .id();
    let scalpel = commands
        .spawn((Scalpel { length: 0.8 }, Transform::from_xyz(0.0, 10.0, 0.0)))
        .id();
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(2.0, 4.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 400.0,
        ..default()
    });
    commands.spawn((
        Camera3d::default(),
        if options.closeup {
            Transform::from_xyz(2.2, 2.0, 0.9).looking_at(Vec3::new(2.1, 0.0, 0.2), Vec3::Y)
        } else {
            Transform::from_xyz(2.3, 4.8, 1.6).looking_at(Vec3::new(2.1, -0.5, 0.0), Vec3::Y)
        },
    ));
    commands.insert_resource(Arm {
        next: 0,
        frame: 0,
        angle: PICTURE_ANGLE,
        still: 0,
        elbow,
        surface,
        scalpel,
        triangles,
        rest,
    });
}

/// The elbow swings while the arm is used (and while a script plays); it
/// stops at 45° for a picture.
fn bend(options: Res<Options>, mut arm: ResMut<Arm>, mut transforms: Query<&mut Transform>) {
    let playing = arm.next < options.script.len();
    arm.frame += 1;
    let still = options.screenshot.is_some() && !playing;
    arm.angle = if still {
        PICTURE_ANGLE
    } else {
        PICTURE_ANGLE + 20.0 * (arm.frame as f32 * 0.04).sin()
    };
    arm.still = if still { arm.still + 1 } else { 0 };
    if let Ok(mut t) = transforms.get_mut(arm.elbow) {
        *t = elbow_transform(arm.angle);
    }
}

fn place(t: &mut Transform, scalpel: &mut Scalpel, head: Vec3, tip: Vec3) {
    (*scalpel, *t) = Scalpel::between(head, tip);
}

/// The scalpel: the next script sample posed with the elbow as it is, or
/// standing on the posed skin under the cursor.
#[allow(clippy::too_many_arguments)]
fn drive_scalpel(
    options: Res<Options>,
    mut arm: ResMut<Arm>,
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut scalpels: Query<(&mut Transform, &mut Scalpel)>,
) {
    let Ok((mut t, mut s)) = scalpels.get_mut(arm.scalpel) else {
        return;
    };
    if !options.script.is_empty() {
        match options.script.get(arm.next) {
            Some(&(head, tip)) => place(
                &mut t,
                &mut s,
                posed(head, arm.angle),
                posed(tip, arm.angle),
            ),
            None => t.translation = Vec3::new(0.0, 100.0, -100.0),
        }
        arm.next += 1;
        return;
    }
    // The cursor's ray against the skin posed as it is drawn (the uncut
    // tube is near enough to place the scalpel).
    let (Ok(window), Ok((camera, at))) = (windows.single(), cameras.single()) else {
        return;
    };
    let posed_rest: Vec<Vec3> = arm.rest.iter().map(|&p| posed(p, arm.angle)).collect();
    let Some(ray) = window
        .cursor_position()
        .and_then(|c| camera.viewport_to_world(at, c).ok())
    else {
        return;
    };
    let mut best: Option<(f32, Vec3, Vec3)> = None;
    for tri in &arm.triangles {
        let [a, b, c] = tri.map(|i| posed_rest[i as usize]);
        let n = (b - a).cross(c - a);
        let denom = n.dot(*ray.direction);
        if denom.abs() < 1e-9 {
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
    let Some((_, q, n)) = best else { return };
    let depth = if buttons.pressed(MouseButton::Left) {
        -0.08
    } else {
        0.05
    };
    let tip = q + n * depth;
    place(&mut t, &mut s, tip + n * 0.7, tip);
}

/// The incisions' edges (skinned on the CPU as the GPU skins the mesh) and
/// the scalpel.
fn draw(
    mut gizmos: Gizmos,
    arm: Res<Arm>,
    options: Res<Options>,
    states: Query<&SurfaceCutState>,
    scalpels: Query<(&GlobalTransform, &Scalpel)>,
) {
    if let Ok(state) = states.get(arm.surface) {
        let m = state.mesh();
        for e in m.edges() {
            if m.is_boundary_edge(e) && !(options.closeup && m.is_cut_edge(e)) {
                let [a, b] = m
                    .edge_vertices(e)
                    .map(|v| posed(m.position(v).as_vec3(), arm.angle));
                // Not the tube's own ends.
                if a.distance(posed(Vec3::ZERO, arm.angle)) > 0.6
                    && a.x < LENGTH - 0.05
                    && b.x < LENGTH - 0.05
                {
                    gizmos.line(a, b, Color::srgb(0.45, 0.0, 0.02));
                }
            }
        }
    }
    // (Not once a scripted picture's script has played.)
    let done = !options.script.is_empty() && arm.next >= options.script.len();
    for (g, s) in scalpels.iter().filter(|_| !done) {
        gizmos.line(
            g.transform_point(Vec3::ZERO),
            g.transform_point(Vec3::NEG_Y * s.length),
            Color::srgb(0.85, 0.88, 0.92),
        );
    }
}

fn panel(mut contexts: EguiContexts, arm: Res<Arm>, states: Query<&SurfaceCutState>) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("arm")
        .default_pos(egui::pos2(8.0, 8.0))
        .resizable(false)
        .show(ctx, |ui| {
            if let Ok(state) = states.get(arm.surface) {
                label(ui, format!("{} triangles", state.mesh().face_count()));
                label(ui, format!("{} incisions", state.incisions().len()));
            }
            label(ui, format!("elbow at {:.0} degrees", arm.angle));
            label(
                ui,
                "the skin is posed on the CPU for the cut, skinned on the GPU for the picture",
            );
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
    arm: Res<Arm>,
    cameras: Query<(&Camera, &GlobalTransform), With<Camera3d>>,
    windows: Query<&Window, With<bevy::window::PrimaryWindow>>,
    states: Query<&SurfaceCutState>,
    mut requested: Local<Option<Duration>>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &options.screenshot else {
        return;
    };
    if arm.next < options.script.len() {
        return;
    }
    let now = time.elapsed();
    // Once the elbow stands at the picture's angle: where the incisions
    // are in the picture is worked out with that angle (a script that
    // plays past the settling time ends in a frame whose elbow still swung).
    let ready = now.as_secs_f32() >= options.settle && arm.still >= 2;
    match cut_pixels::screenshot_step(&mut commands, path, now, ready, &mut requested) {
        cut_pixels::Shot::Take => {
            if let (Some((camera, at)), Ok(window), Ok(state)) = (
                cameras.iter().next(),
                windows.single(),
                states.get(arm.surface),
            ) {
                // The incisions posed as the picture shows them.
                let size = UVec2::new(window.physical_width(), window.physical_height());
                let scale = window.scale_factor();
                let lines: Vec<Vec<[f32; 2]>> = state
                    .incisions()
                    .iter()
                    .map(|r| {
                        r.realized
                            .iter()
                            .filter_map(|&p| {
                                let world = posed(state.to_local(p).as_vec3(), arm.angle);
                                camera
                                    .world_to_viewport(at, world)
                                    .ok()
                                    .map(|px| [px.x * scale, px.y * scale])
                            })
                            .collect::<Vec<_>>()
                    })
                    .filter(|l| l.len() > 1)
                    .collect();
                if let Err(e) = cut_pixels::write_cut_file(path, size, &lines) {
                    error!("arm: cannot write where the cut is: {e}");
                }
            }
        }
        cut_pixels::Shot::Exit(e) => {
            exit.write(e);
        }
        cut_pixels::Shot::Wait => {}
    }
}
