//! Seeded random scalpel work, every step validated, and one summary line.
//!
//! ```text
//! cargo run --release --example fuzz -- --steps 1000000 [--seed 0]
//! ```
//!
//! It runs, in turn, rounds of:
//! - **point strokes** in the plane, through the Delaunay cutter and the
//!   subdivision baseline, on `grid:10x10` and on non-uniform random meshes,
//!   with one to three scalpels at once: wandering walks, one-sample jumps
//!   across the mesh, strokes exactly along grid lines and through nodes,
//!   zigzags, spirals, doubling back with zero-length moves and 10⁻⁹
//!   trembles, and huge moves;
//! - **blades** on the bell, the fold, `saddle:3` and *Spot*, through the
//!   surface cutter and subdivision, one to three at once: tumbling blades,
//!   vertical blades along and through lattice nodes, blades lying in the
//!   surface's tangent plane, one-sample jumps;
//! - **the plugin**, on a headless app with a flat and a curved surface:
//!   scalpels with random `Transform`s, among them NaN, infinite, zero-scale
//!   and enormous ones, and scalpels and surfaces spawned and despawned in
//!   the middle of a cut.
//!
//! After every step (a cutter call, or a frame of the app) every mesh is
//! validated and its smallest angle checked against
//! `geom::DEGENERATE_ANGLE_DEG`. A panic, an invalid mesh or a degenerate
//! triangle prints the seed and the step and makes the run fail (exit code
//! 1). The last line is JSON: steps, strokes, incisions, panics, invalid
//! meshes, degenerate triangles, the smallest angle seen (in all, and with
//! each cutter and method: the subdivision baseline makes slivers by design)
//! and the slowest step. It also counts, with each cutter (not the plugin),
//! the steps that broke issue 28's per-step bound
//! (`metrics::first_quality_breach`: a triangle the step made or changed
//! under 5° or over 170°, or worse than the mesh's own), and prints the first
//! of them; that is reported, not yet a failure.

use bevy::asset::AssetPlugin;
use bevy::mesh::MeshPlugin;
use bevy::prelude::*;
use bevy_incision::cut::{
    Blade, BladeCutter, CutParams, Cutter, DelaunayCutter, ScalpelId, SubdivisionCutter,
    SurfaceCutter, ThresholdScale,
};
use bevy_incision::geom::DEGENERATE_ANGLE_DEG;
use bevy_incision::mesh::generate::{SplitMix64, bell, folded_sheet, grid, random, saddle};
use bevy_incision::mesh::{FaceId, SurfaceMesh, io, metrics};
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use glam::{DVec2, DVec3};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

#[derive(Default)]
struct Tally {
    steps: u64,
    strokes: u64,
    incisions: u64,
    panics: u64,
    invalid: u64,
    degenerate: u64,
    min_angle: f64,
    /// The smallest angle seen with each cutter and method (`kind`).
    min_angle_by: std::collections::BTreeMap<&'static str, (f64, String)>,
    /// What is cutting in this round.
    kind: &'static str,
    worst: Duration,
    /// The slowest step with each cutter and method, and where it was.
    worst_by: std::collections::BTreeMap<&'static str, (Duration, String)>,
    /// With each cutter and method, how many steps broke issue 28's
    /// per-step bound (a triangle the step made or changed under 5° or over
    /// 170°, or worse than the mesh's own), and the first of them.
    breaches_by: std::collections::BTreeMap<&'static str, (u64, String)>,
    failures: Vec<String>,
}

impl Tally {
    /// Checks `mesh` after a step that took `took`.
    fn check(&mut self, mesh: &SurfaceMesh, took: Duration, what: &dyn Fn() -> String) {
        self.steps += 1;
        self.worst = self.worst.max(took);
        let slowest = self.worst_by.entry(self.kind).or_default();
        if took > slowest.0 {
            *slowest = (took, what());
        }
        if let Err(e) = mesh.validate() {
            self.invalid += 1;
            self.fail(format!("{}: invalid mesh: {e}", what()));
            return;
        }
        let a = metrics::smallest_angle_deg(mesh);
        self.min_angle = self.min_angle.min(a);
        let by = self
            .min_angle_by
            .entry(self.kind)
            .or_insert((f64::INFINITY, String::new()));
        if a < by.0 {
            *by = (a, what());
        }
        if a < DEGENERATE_ANGLE_DEG {
            self.degenerate += 1;
            self.fail(format!("{}: a degenerate triangle ({a}°)", what()));
        }
    }

    /// Counts a step whose changed triangles broke the per-step bound.
    fn breach(&mut self, breach: Option<metrics::QualityBreach>, what: &dyn Fn() -> String) {
        if let Some(b) = breach {
            let by = self.breaches_by.entry(self.kind).or_default();
            if by.0 == 0 {
                by.1 = format!("{}: {b}", what());
            }
            by.0 += 1;
        }
    }

    fn fail(&mut self, message: String) {
        eprintln!("fuzz: FAILED {message}");
        if self.failures.len() < 20 {
            self.failures.push(message);
        }
    }
}

fn r(rng: &mut SplitMix64) -> f64 {
    rng.next_f64()
}

/// A point stroke of one of the kinds over the square [0, size]².
fn point_stroke(rng: &mut SplitMix64, size: f64) -> Vec<DVec2> {
    let mid = size / 2.0;
    let k = (r(rng) * size).floor().max(1.0);
    match rng.next_u64() % 8 {
        0 => vec![
            DVec2::new(-1.0, r(rng) * size),
            DVec2::new(size + 1.0, r(rng) * size),
        ],
        1 => (0..=4 * (size as usize + 2))
            .map(|i| DVec2::new(-1.0 + 0.25 * i as f64, k))
            .collect(),
        2 => (0..=2 * (size as usize + 2))
            .map(|i| {
                let t = -1.0 + 0.5 * i as f64;
                DVec2::new(t, t + k - mid.floor())
            })
            .collect(),
        3 => {
            let amp = 0.2 + r(rng);
            (0..=40)
                .map(|i| {
                    let x = -1.0 + (size + 2.0) * i as f64 / 40.0;
                    DVec2::new(x, mid + if i % 2 == 0 { amp } else { -amp })
                })
                .collect()
        }
        4 => {
            let turns = 1.0 + 3.0 * r(rng);
            (0..=300)
                .map(|i| {
                    let s = i as f64 / 300.0;
                    let radius = (0.1 + 0.9 * (1.0 - s)) * (mid + 0.5);
                    DVec2::from_angle(std::f64::consts::TAU * turns * s) * radius
                        + DVec2::splat(mid)
                })
                .chain([DVec2::new(mid, -1.0)])
                .collect()
        }
        5 => {
            let y = k + 0.5 * r(rng);
            let mut back: Vec<DVec2> = (0..=20)
                .map(|i| DVec2::new(-0.5 + 0.05 * i as f64 * size, y))
                .collect();
            let turn = *back.last().unwrap();
            back.push(turn);
            for j in 0..10 {
                back.push(turn + DVec2::from_angle(j as f64) * 1e-9);
            }
            back.extend(
                (0..=20)
                    .rev()
                    .map(|i| DVec2::new(-0.5 + 0.05 * i as f64 * size, y)),
            );
            back
        }
        6 => {
            // Huge moves, in and out.
            let p = DVec2::new(r(rng), r(rng)) * size;
            vec![DVec2::new(-1e6, p.y), p, DVec2::new(p.x, 1e9), p]
        }
        _ => {
            // A wandering walk with sharp turns and landings on lattice points.
            let mut p = DVec2::new(-0.3 * size, size * r(rng));
            let mut heading = (r(rng) - 0.5) * 1.2;
            let step = size / 60.0 * (0.3 + 2.0 * r(rng));
            let mut out = vec![p];
            for _ in 0..120 {
                heading += (r(rng) - 0.5) * 0.8;
                if r(rng) < 0.05 {
                    heading += std::f64::consts::PI * (r(rng) - 0.5) * 2.0;
                }
                p += DVec2::from_angle(heading) * step * (0.2 + r(rng));
                if r(rng) < 0.05 {
                    p = (p * 4.0).round() / 4.0;
                }
                out.push(p);
            }
            out
        }
    }
}

/// One round of point strokes in the plane.
fn planar_round(rng: &mut SplitMix64, tally: &mut Tally, seed: u64, budget: u64) {
    let (mesh, size) = match rng.next_u64() % 3 {
        0 => (grid(10, 10), 10.0),
        1 => (random(150, rng.next_u64()), 1.0),
        _ => (grid(5, 5), 5.0),
    };
    let scale = if r(rng) < 0.5 {
        ThresholdScale::MeanEdgeLength
    } else {
        ThresholdScale::Local
    };
    let mut cutter: Box<dyn Cutter> = if r(rng) < 0.75 {
        let (params, kind) = if r(rng) < 0.2 {
            (CutParams::paper(), "planar delaunay paper")
        } else {
            (CutParams::default(), "planar delaunay ours")
        };
        tally.kind = kind;
        Box::new(DelaunayCutter::new(mesh, CutParams { scale, ..params }))
    } else {
        tally.kind = "planar subdivision";
        Box::new(SubdivisionCutter::new(mesh))
    };
    drive(
        rng,
        tally,
        budget,
        &mut *cutter,
        |rng| point_stroke(rng, size),
        |c, id, p| {
            c.move_scalpel_of(id, p);
        },
        |c, id| {
            c.lift_scalpel(id);
        },
        |c| c.mesh(),
        |c| c.take_mirror_changes(),
        &|step| format!("seed {seed}, planar step {step}"),
    );
    tally.incisions += cutter.incisions().len() as u64;
}

/// Moves one to three scalpels along strokes of `new_stroke` (`mv`; a new
/// stroke after a lift, `lift`) until `budget` steps are done, checking the
/// mesh after each.
#[allow(clippy::too_many_arguments)]
fn drive<C: ?Sized, S>(
    rng: &mut SplitMix64,
    tally: &mut Tally,
    budget: u64,
    cutter: &mut C,
    mut new_stroke: impl FnMut(&mut SplitMix64) -> Vec<S>,
    mv: impl Fn(&mut C, ScalpelId, S),
    lift: impl Fn(&mut C, ScalpelId),
    mesh: impl Fn(&C) -> &SurfaceMesh,
    changed: impl Fn(&mut C) -> Vec<FaceId>,
    what: &dyn Fn(u64) -> String,
) {
    let bound = {
        let own = metrics::quality(mesh(cutter));
        (
            own.min_angle_deg.min(metrics::STEP_MIN_ANGLE_DEG),
            own.max_angle_deg.max(metrics::STEP_MAX_ANGLE_DEG),
        )
    };
    changed(cutter);
    let scalpels = 1 + rng.next_u64() % 3;
    let mut strokes: Vec<std::collections::VecDeque<S>> =
        (0..scalpels).map(|_| new_stroke(rng).into()).collect();
    let start = tally.steps;
    while tally.steps - start < budget {
        for (i, stroke) in strokes.iter_mut().enumerate() {
            let id = ScalpelId(i as u64);
            let step = tally.steps;
            let t0 = Instant::now();
            match stroke.pop_front() {
                Some(x) => mv(cutter, id, x),
                None => {
                    lift(cutter, id);
                    *stroke = new_stroke(rng).into();
                    tally.strokes += 1;
                }
            }
            tally.check(mesh(cutter), t0.elapsed(), &|| what(step));
            let faces = changed(cutter);
            let breach = metrics::first_quality_breach(mesh(cutter), faces, bound.0, bound.1);
            tally.breach(breach, &|| what(step));
        }
    }
}

/// A blade stroke over a surface whose box is `lo`–`hi`.
fn blade_stroke(rng: &mut SplitMix64, lo: DVec3, hi: DVec3, nodes: &[DVec3]) -> Vec<Blade> {
    let size = (hi - lo).length();
    let at = |u: f64, v: f64| lo + (hi - lo) * DVec3::new(u, v, 0.5);
    let up = DVec3::Z * size;
    match rng.next_u64() % 5 {
        0 => {
            // Vertical blades through mesh nodes, in a straight line.
            let a = nodes[(rng.next_u64() % nodes.len() as u64) as usize];
            let b = nodes[(rng.next_u64() % nodes.len() as u64) as usize];
            (0..=30)
                .map(|i| {
                    let p = a.lerp(b, i as f64 / 30.0);
                    Blade::new(p + up, p - up)
                })
                .collect()
        }
        1 => vec![
            Blade::new(at(-0.2, r(rng)) + up, at(-0.2, r(rng)) - up),
            Blade::new(at(1.2, r(rng)) + up, at(1.2, r(rng)) - up),
        ],
        2 => {
            // Lying flat, in the plane of the surface's middle.
            let y = r(rng);
            (0..=30)
                .map(|i| {
                    let x = -0.2 + 1.4 * i as f64 / 30.0;
                    Blade::new(
                        at(x, y) - DVec3::X * 0.3 * size,
                        at(x, y) + DVec3::X * 0.3 * size,
                    )
                })
                .collect()
        }
        _ => {
            // A tumbling blade.
            let mut tip = at(-0.2, r(rng));
            let mut dir = DVec3::new(r(rng) - 0.5, r(rng) - 0.5, 1.0).normalize();
            let heading = DVec2::from_angle((r(rng) - 0.5) * 1.5);
            let step = size * (0.004 + 0.03 * r(rng));
            (0..=80)
                .map(|_| {
                    tip += DVec3::new(heading.x, heading.y, (r(rng) - 0.5) * 0.2) * step;
                    dir = (dir + DVec3::new(r(rng) - 0.5, r(rng) - 0.5, r(rng) - 0.5) * 0.3)
                        .normalize_or(DVec3::Z);
                    Blade::new(tip + dir * size * 0.6, tip - dir * size * 0.1)
                })
                .collect()
        }
    }
}

/// One round of blades on a curved surface.
fn blade_round(
    rng: &mut SplitMix64,
    tally: &mut Tally,
    seed: u64,
    budget: u64,
    spot: &SurfaceMesh,
) {
    let mesh = match rng.next_u64() % 4 {
        0 => bell(14),
        1 => folded_sheet(24, 8),
        2 => saddle(3),
        _ => spot.clone(),
    };
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    let nodes: Vec<DVec3> = mesh.vertices().map(|v| mesh.position(v)).collect();
    for &p in &nodes {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let mut cutter: Box<dyn BladeCutter> = if r(rng) < 0.75 {
        let (params, kind) = if r(rng) < 0.2 {
            (CutParams::paper(), "surface delaunay paper")
        } else {
            (CutParams::default(), "surface delaunay ours")
        };
        tally.kind = kind;
        Box::new(SurfaceCutter::new(mesh, params))
    } else {
        tally.kind = "surface subdivision";
        Box::new(SubdivisionCutter::new(mesh))
    };
    drive(
        rng,
        tally,
        budget,
        &mut *cutter,
        |rng| blade_stroke(rng, lo, hi, &nodes),
        |c, id, b| {
            c.move_blade_of(id, b);
        },
        |c, id| {
            c.lift_scalpel(id);
        },
        |c| c.mesh(),
        |c| c.take_mirror_changes(),
        &|step| format!("seed {seed}, blade step {step}"),
    );
    tally.incisions += cutter.incisions().len() as u64;
}

/// A random, sometimes hostile, scalpel transform near the surfaces.
fn hostile_transform(rng: &mut SplitMix64, around: Vec3) -> Transform {
    let f = |rng: &mut SplitMix64| r(rng) as f32;
    let mut t = Transform::from_translation(
        around + Vec3::new(f(rng) - 0.5, f(rng) - 0.5, f(rng) - 0.5) * 3.0,
    )
    .with_rotation(Quat::from_euler(
        EulerRot::XYZ,
        f(rng) * 6.3,
        f(rng) * 6.3,
        f(rng) * 6.3,
    ));
    match rng.next_u64() % 16 {
        0 => t.translation.x = f32::NAN,
        1 => t.translation.y = f32::INFINITY,
        2 => t.scale = Vec3::ZERO,
        3 => t.translation *= 1e30,
        4 => t.rotation = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
        5 => t.scale = Vec3::splat(1e20),
        _ => {}
    }
    t
}

/// One round of the plugin on a headless app.
fn plugin_round(rng: &mut SplitMix64, tally: &mut Tally, seed: u64, budget: u64) {
    tally.kind = "plugin";
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        MeshPlugin,
        IncisionPlugin::default(),
    ));
    let mut flat = grid(8, 8);
    for v in flat.vertices().collect::<Vec<_>>() {
        let p = flat.position(v);
        flat.set_position(v, DVec3::new(p.x, 0.0, -p.y) * 0.25);
    }
    let meshes = [
        bevy_mesh_from_surface(&flat),
        bevy_mesh_from_surface(&bell(12)),
    ];
    let spawn_surface = |app: &mut App, k: usize| {
        let handle = app
            .world_mut()
            .resource_mut::<Assets<Mesh>>()
            .add(meshes[k].clone());
        app.world_mut()
            .spawn((
                Mesh3d(handle),
                Transform::from_xyz(3.0 * k as f32, 0.0, 0.0),
                // Tiny chunks, so that chunk entities come and go with the
                // surfaces and scalpels.
                CuttableSurface {
                    chunk_triangles: 24,
                    ..default()
                },
            ))
            .id()
    };
    let mut surfaces = [spawn_surface(&mut app, 0), spawn_surface(&mut app, 1)];
    let mut scalpels: Vec<(Entity, Vec3)> = Vec::new();
    let start = tally.steps;
    while tally.steps - start < budget {
        // Now and then a scalpel or a surface comes or goes.
        let dice = rng.next_u64() % 40;
        if dice == 0 || scalpels.is_empty() {
            let at = Vec3::new(3.0 * (rng.next_u64() % 2) as f32 + 1.0, 0.5, -1.0);
            let e = app
                .world_mut()
                .spawn((Scalpel { length: 1.5 }, Transform::from_translation(at)))
                .id();
            scalpels.push((e, at));
        } else if dice == 1 && scalpels.len() > 1 {
            let (e, _) = scalpels.remove((rng.next_u64() % scalpels.len() as u64) as usize);
            app.world_mut().despawn(e);
        } else if dice == 2 {
            let k = (rng.next_u64() % 2) as usize;
            app.world_mut().despawn(surfaces[k]);
            surfaces[k] = spawn_surface(&mut app, k);
        }
        for (e, at) in scalpels.iter_mut() {
            // Mostly a smooth drag, now and then a hostile jump.
            let t = if rng.next_u64().is_multiple_of(10) {
                hostile_transform(rng, *at)
            } else {
                *at += Vec3::new(0.05, 0.0, 0.02 * (r(rng) as f32 - 0.5));
                if at.x > 7.0 {
                    *at = Vec3::new(-0.5, 0.5, -1.0 + 2.0 * r(rng) as f32);
                }
                Transform::from_translation(*at)
                    .with_rotation(Quat::from_rotation_z(0.3 * (r(rng) as f32 - 0.5)))
            };
            if let Some(mut tr) = app.world_mut().get_mut::<Transform>(*e) {
                *tr = t;
            }
        }
        let step = tally.steps;
        let t0 = Instant::now();
        app.update();
        let took = t0.elapsed();
        let mut q = app.world_mut().query::<&SurfaceCutState>();
        let states: Vec<SurfaceMesh> = q.iter(app.world()).map(|s| s.mesh().clone()).collect();
        if states.is_empty() {
            tally.steps += 1;
        }
        for m in &states {
            tally.check(m, took, &|| format!("seed {seed}, plugin frame {step}"));
        }
    }
    let mut q = app.world_mut().query::<&SurfaceCutState>();
    tally.incisions += q
        .iter(app.world())
        .map(|s| s.incisions().len() as u64)
        .sum::<u64>();
}

fn main() {
    let mut steps: u64 = 10_000;
    let mut seed: u64 = 0;
    let mut only: Option<(u64, u64)> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let value = args.next().and_then(|v| v.parse().ok());
        match (a.as_str(), value) {
            ("--steps", Some(v)) => steps = v,
            ("--seed", Some(v)) => seed = v,
            // One round again, as a failure printed it: its seed and kind.
            ("--round", Some(v)) => {
                let kind = args.next().and_then(|k| k.parse().ok()).unwrap_or(0);
                only = Some((v, kind));
            }
            _ => {
                eprintln!("usage: fuzz [--steps N] [--seed S] [--round SEED KIND]");
                std::process::exit(2);
            }
        }
    }
    // Panics are counted and reported here, not printed by the hook (but
    // a replayed round shows its backtrace).
    if only.is_none() {
        std::panic::set_hook(Box::new(|_| {}));
    }
    // Found as Bevy finds its assets (BEVY_ASSET_ROOT, the crate under
    // `cargo run`, else beside the executable).
    let spot = io::load(
        bevy::asset::io::file::FileAssetReader::get_base_path()
            .join("assets/spot/spot_triangulated.obj"),
    )
    .expect("assets/spot loads (set BEVY_ASSET_ROOT to the folder that holds assets/)");
    let mut tally = Tally {
        min_angle: f64::INFINITY,
        kind: "",
        ..Tally::default()
    };
    let t0 = Instant::now();
    let mut round = 0u64;
    while tally.steps < steps {
        let (round_seed, kind) =
            only.unwrap_or((seed.wrapping_mul(1_000_003).wrapping_add(round), round % 5));
        let mut rng = SplitMix64(round_seed);
        let budget = (steps - tally.steps).min(2_000);
        let before = tally.steps;
        let result = catch_unwind(AssertUnwindSafe(|| match kind {
            0 | 1 => planar_round(&mut rng, &mut tally, round_seed, budget),
            2 | 3 => blade_round(&mut rng, &mut tally, round_seed, budget, &spot),
            _ => plugin_round(&mut rng, &mut tally, round_seed, budget.min(300)),
        }));
        if let Err(e) = result {
            let what = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            tally.panics += 1;
            tally.fail(format!(
                "seed {round_seed} (round {round}, kind {kind}), after step {}: panic: {what}",
                tally.steps
            ));
            tally.steps = tally.steps.max(before + 1);
        }
        round += 1;
        if only.is_some() {
            break;
        }
    }
    let _ = std::panic::take_hook();
    for (k, (a, at)) in &tally.min_angle_by {
        eprintln!("fuzz: {k}: smallest angle {a:.4}° at {at}");
    }
    for (k, (n, at)) in &tally.breaches_by {
        eprintln!("fuzz: {k}: {n} steps broke the per-step bound, the first at {at}");
    }
    for (k, (took, at)) in &tally.worst_by {
        eprintln!(
            "fuzz: {k}: slowest step {:.0} µs at {at}",
            took.as_secs_f64() * 1e6
        );
    }
    println!(
        "{{\"steps\": {}, \"strokes\": {}, \"incisions\": {}, \"panics\": {}, \"invalid\": {}, \"degenerate\": {}, \"min_angle_deg\": {:.4}, \"min_angle_by_cutter_deg\": {{{}}}, \"steps_past_step_bound_by_cutter\": {{{}}}, \"worst_step_us\": {:.0}, \"seconds\": {:.1}, \"seed\": {seed}}}",
        tally.steps,
        tally.strokes,
        tally.incisions,
        tally.panics,
        tally.invalid,
        tally.degenerate,
        tally.min_angle,
        tally
            .min_angle_by
            .iter()
            .map(|(k, (a, _))| format!("\"{k}\": {a:.4}"))
            .collect::<Vec<_>>()
            .join(", "),
        tally
            .breaches_by
            .iter()
            .map(|(k, (n, _))| format!("\"{k}\": {n}"))
            .collect::<Vec<_>>()
            .join(", "),
        tally.worst.as_secs_f64() * 1e6,
        t0.elapsed().as_secs_f64()
    );
    if !tally.failures.is_empty() {
        std::process::exit(1);
    }
}
