//! One frame of the plugin while a scalpel cuts: a scalpel step through
//! `IncisionSystems::{Sweep, Remesh, Regenerate}` on a headless app, on
//! Gaussian bells of about 1,000, 100,000 and 1,000,000 triangles, beside the
//! same step of the surface cutter alone (`surface_step`, the baseline run
//! here too). The cutter's step is local, and so is `Regenerate` after its
//! first write of a surface (it rewrites only the triangles a step changed);
//! these figures show whether the frame still grows with the mesh.
//!
//! ```text
//! cargo bench --bench plugin_frame
//! ```
//!
//! A vertical blade enters from the bell's left side at y = 0.3 and is
//! dragged in to x = −0.5 (not timed); then each timed frame moves it a
//! quarter of h̄ along the cut and runs `app.update()`. The `game mesh`
//! frames cut the same bell carrying a game mesh's attributes (tangents, a
//! colour set, a second UV set, joint indices and weights, a custom float),
//! every one of them written for the vertices a step changed.
//!
//! The `skinned tube` frames cut a tube of about 100,000 triangles skinned
//! to two joints whose elbow swings every frame (45° ± 15°), the blade
//! standing on the posed skin: the plugin poses only the triangles the blade
//! can reach (its `Skin`), so the frame does not grow with the mesh either.

use bevy::asset::AssetPlugin;
use bevy::mesh::{MeshPlugin, MeshVertexAttribute, VertexAttributeValues, VertexFormat};
use bevy::prelude::*;
use bevy_incision::cut::{Blade, CutParams, SurfaceCutter};
use bevy_incision::mesh::generate::bell;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use std::f32::consts::FRAC_PI_2;
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "../tests/common/tube.rs"]
#[allow(dead_code)]
mod tube;

const Y: f64 = 0.3;

/// A cut in progress through the plugin: the app, its scalpel, where the
/// blade is and how far a step moves it.
struct Cut {
    app: App,
    scalpel: Entity,
    x: f64,
    step: f64,
}

/// `mesh` with the attributes of a game's skin, each a function of the
/// position.
fn game_mesh(mut mesh: Mesh) -> Mesh {
    let Some(VertexAttributeValues::Float32x3(p)) =
        mesh.attribute(Mesh::ATTRIBUTE_POSITION).cloned()
    else {
        panic!("positions")
    };
    const CUSTOM: MeshVertexAttribute =
        MeshVertexAttribute::new("Vertex_Custom", 988_540_917, VertexFormat::Float32);
    let each = |f: &dyn Fn([f32; 3]) -> [f32; 4]| p.iter().map(|&q| f(q)).collect::<Vec<_>>();
    mesh.insert_attribute(Mesh::ATTRIBUTE_TANGENT, each(&|_| [1.0, 0.0, 0.0, 1.0]));
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, each(&|q| [q[0], q[1], q[2], 1.0]));
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_UV_1,
        p.iter().map(|q| [q[1], q[0]]).collect::<Vec<[f32; 2]>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        VertexAttributeValues::Uint16x4(p.iter().map(|q| [(q[0] > 0.0) as u16, 2, 3, 0]).collect()),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_WEIGHT,
        each(&|q| [0.5 + 0.4 * q[0], 0.4 - 0.4 * q[0], 0.1, 0.0]),
    );
    mesh.insert_attribute(CUSTOM, p.iter().map(|q| q[0] * q[1]).collect::<Vec<f32>>());
    mesh
}

impl Cut {
    fn new(n: usize, attributes: bool) -> Self {
        let mesh = bell(n);
        let h = SurfaceCutter::new(mesh.clone(), CutParams::default()).mean_edge_length();
        let mut app = headless_app();
        let handle = app
            .world_mut()
            .resource_mut::<Assets<Mesh>>()
            .add(if attributes {
                game_mesh(bevy_mesh_from_surface(&mesh))
            } else {
                bevy_mesh_from_surface(&mesh)
            });
        app.world_mut()
            .spawn((Mesh3d(handle), CuttableSurface::default()));
        // The blade, from its origin to -Y * length, turned to point down -Z.
        let scalpel = app
            .world_mut()
            .spawn((
                Scalpel { length: 2.5 },
                Transform::from_xyz(-1.1, Y as f32, 2.0)
                    .with_rotation(Quat::from_rotation_x(FRAC_PI_2)),
            ))
            .id();
        app.update();
        let mut cut = Cut {
            app,
            scalpel,
            x: -1.1,
            step: 0.5 * h,
        };
        while cut.x < -0.5 {
            cut.advance();
        }
        cut.step = 0.25 * h;
        cut
    }

    fn advance(&mut self) {
        self.x += self.step;
        self.app
            .world_mut()
            .get_mut::<Transform>(self.scalpel)
            .unwrap()
            .translation
            .x = self.x as f32;
        self.app.update();
    }
}

fn blade(x: f64) -> Blade {
    Blade::new(DVec3::new(x, Y, 2.0), DVec3::new(x, Y, -0.5))
}

/// The surface cutter alone, in the same cut: the baseline.
struct Alone {
    cutter: SurfaceCutter,
    x: f64,
    step: f64,
}

impl Alone {
    fn new(n: usize) -> Self {
        let mut cutter = SurfaceCutter::new(bell(n), CutParams::default());
        let h = cutter.mean_edge_length();
        let mut x = -1.1;
        cutter.move_blade(blade(x));
        while x < -0.5 {
            x += 0.5 * h;
            cutter.move_blade(blade(x));
        }
        Alone {
            cutter,
            x,
            step: 0.25 * h,
        }
    }
}

/// A headless app with the plugin.
fn headless_app() -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        MeshPlugin,
        IncisionPlugin::default(),
    ));
    app
}

/// A cut in progress on a skinned tube whose elbow keeps swinging.
struct SkinnedCut {
    app: App,
    scalpel: Entity,
    elbow: Entity,
    x: f32,
    step: f32,
    frame: usize,
}

impl SkinnedCut {
    fn new(rings: usize, around: usize) -> Self {
        let mut app = headless_app();
        let (_, elbow) =
            tube::spawn_skinned(&mut app, tube::skinned_tube(rings, around), Self::angle(0));
        let scalpel = app
            .world_mut()
            .spawn((Scalpel { length: 0.8 }, Transform::default()))
            .id();
        let h = (4.0 / rings as f32).max(std::f32::consts::PI / around as f32);
        let mut cut = SkinnedCut {
            app,
            scalpel,
            elbow,
            x: 0.3,
            step: 0.5 * h,
            frame: 0,
        };
        while cut.x < 0.8 {
            cut.advance();
        }
        cut.step = 0.25 * h;
        cut
    }

    fn angle(frame: usize) -> f32 {
        (45.0 + 15.0 * (frame as f32 * 0.05).sin()).to_radians()
    }

    fn advance(&mut self) {
        self.frame += 1;
        self.x += self.step;
        let a = Self::angle(self.frame);
        let world = self.app.world_mut();
        *world.get_mut::<Transform>(self.elbow).unwrap() = tube::joint_1(a);
        *world.get_mut::<Transform>(self.scalpel).unwrap() =
            tube::blade_on_posed_tube(Vec3::new(self.x, 0.5, 0.02), a);
        self.app.update();
    }
}

fn bench_plugin_frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("plugin_frame");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for n in [22usize, 224, 707] {
        let faces = bell(n).face_count();
        let name = format!("bell:{n} ({faces} triangles)");
        // One cut goes on across samples (making one takes seconds on the
        // largest bell); a new one is made when the blade reaches x = 0.5.
        for (label, attributes) in [("plugin frame", false), ("plugin frame, game mesh", true)] {
            let mut cut: Option<Cut> = None;
            group.bench_function(BenchmarkId::new(label, &name), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let c = match &mut cut {
                            Some(c) if c.x + c.step < 0.5 => c,
                            _ => cut.insert(Cut::new(n, attributes)),
                        };
                        let t0 = Instant::now();
                        c.advance();
                        total += t0.elapsed();
                    }
                    total
                })
            });
        }
        // The baseline beside it: the same steps by the surface cutter alone.
        let mut alone: Option<Alone> = None;
        group.bench_function(BenchmarkId::new("cutter step", &name), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let a = match &mut alone {
                        Some(a) if a.x + a.step < 0.5 => a,
                        _ => alone.insert(Alone::new(n)),
                    };
                    a.x += a.step;
                    let t0 = Instant::now();
                    black_box(a.cutter.move_blade(blade(a.x)));
                    total += t0.elapsed();
                }
                total
            })
        });
    }
    // 2 · 312 · 160 = 99,840 triangles.
    let mut cut: Option<SkinnedCut> = None;
    group.bench_function(
        BenchmarkId::new(
            "plugin frame, skinned tube, joints moving",
            "99840 triangles",
        ),
        |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let c = match &mut cut {
                        Some(c) if c.x + c.step < 3.6 => c,
                        _ => cut.insert(SkinnedCut::new(312, 160)),
                    };
                    let t0 = Instant::now();
                    c.advance();
                    total += t0.elapsed();
                }
                total
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench_plugin_frames);
criterion_main!(benches);
