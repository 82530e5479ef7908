//! The distribution of single steps, not their mean: median, 99th and
//! 99.9th percentile and maximum over many consecutive steps of long
//! strokes, for the planar cutters (point scalpel on `grid:N`), the surface
//! cutters (blades on `bell:N`) and the plugin's frame (a headless app),
//! on meshes of about 1k, 100k and 1M triangles. One JSON line each.
//!
//! ```text
//! cargo run --release --example worst_step -- [--steps 100000] [--sizes 1k,100k,1m]
//! ```
//!
//! A stroke crosses the mesh from left to right in steps of h̄/4, at a
//! height that changes from stroke to stroke (with a gentle wave), and the
//! scalpel is lifted at its end; strokes follow one another until the steps
//! are done. The first 200 steps are not counted (warm-up).
//!
//! Each run is made twice, the same steps on the same mesh (the cutters are
//! deterministic). Beside the first run's maximum, `max_repeatable_us` is
//! the largest over the steps of the smaller of a step's two times: a step
//! slow in one run only was slowed by the machine (another process, the
//! hypervisor), not by its work; `max_repeatable_step` says which step that
//! is (counted from the first, warm-up included), to look at it again.

use bevy::asset::AssetPlugin;
use bevy::mesh::MeshPlugin;
use bevy::prelude::*;
use bevy_incision::cut::{
    Blade, BladeCutter, CutParams, Cutter, DelaunayCutter, SubdivisionCutter, SurfaceCutter,
};
use bevy_incision::mesh::generate::{bell, grid};
use bevy_incision::mesh::metrics::mean_edge_length;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use glam::{DVec2, DVec3};
use std::time::{Duration, Instant};

const WARM_UP: usize = 200;

/// The scalpel's place at step `k`, over the square [lo, hi]² and its
/// strokes: `(point, end of stroke)`.
fn along(k: usize, lo: f64, hi: f64, step: f64) -> (DVec2, bool) {
    let span = hi - lo;
    let per_stroke = ((span + 0.4 * span) / step) as usize + 1;
    let (stroke, i) = (k / per_stroke, k % per_stroke);
    let y = lo + span * (0.15 + 0.7 * ((stroke as f64 * 0.618_034) % 1.0));
    let x = lo - 0.2 * span + i as f64 * step;
    let p = DVec2::new(x, y + 0.05 * span * (x * 7.0 / span).sin());
    (p, i + 1 == per_stroke)
}

fn report(what: &str, triangles: usize, mut times: Vec<Duration>, again: Vec<Duration>) {
    // The step (counted from the first, warm-up included) whose smaller
    // time is the largest, and that time.
    let (repeatable_at, repeatable) = times
        .iter()
        .zip(&again)
        .enumerate()
        .skip(WARM_UP)
        .map(|(k, (a, b))| (k, *a.min(b)))
        .max_by_key(|&(_, t)| t)
        .unwrap_or_default();
    times.drain(..WARM_UP.min(times.len()));
    times.sort();
    let at = |q: f64| {
        let i = ((times.len() as f64 * q).ceil() as usize).clamp(1, times.len()) - 1;
        times[i].as_secs_f64() * 1e6
    };
    println!(
        "{{\"what\": \"{what}\", \"triangles\": {triangles}, \"steps\": {}, \"median_us\": {:.1}, \"p99_us\": {:.1}, \"p999_us\": {:.1}, \"max_us\": {:.1}, \"max_repeatable_us\": {:.1}, \"max_repeatable_step\": {repeatable_at}}}",
        times.len(),
        at(0.5),
        at(0.99),
        at(0.999),
        at(1.0),
        repeatable.as_secs_f64() * 1e6
    );
}

fn planar(n: usize, steps: usize, mut cutter: Box<dyn Cutter>) -> (usize, Vec<Duration>) {
    let triangles = cutter.mesh().face_count();
    let h = mean_edge_length(cutter.mesh());
    let mut times = Vec::with_capacity(steps + WARM_UP);
    for k in 0..steps + WARM_UP {
        let (p, end) = along(k, 0.0, n as f64, h / 4.0);
        let t0 = Instant::now();
        cutter.move_scalpel(p);
        if end {
            cutter.lift();
        }
        times.push(t0.elapsed());
    }
    (triangles, times)
}

fn blade_at(p: DVec2) -> Blade {
    Blade::new(p.extend(2.0), p.extend(-0.5))
}

fn surface(steps: usize, mut cutter: Box<dyn BladeCutter>) -> (usize, Vec<Duration>) {
    let triangles = cutter.mesh().face_count();
    let h = mean_edge_length(cutter.mesh());
    let mut times = Vec::with_capacity(steps + WARM_UP);
    for k in 0..steps + WARM_UP {
        let (p, end) = along(k, -1.0, 1.0, h / 4.0);
        let t0 = Instant::now();
        cutter.move_blade(blade_at(p));
        if end {
            cutter.lift();
        }
        times.push(t0.elapsed());
    }
    (triangles, times)
}

fn plugin(n: usize, steps: usize) -> (usize, Vec<Duration>) {
    let mesh = bell(n);
    let triangles = mesh.face_count();
    let h = mean_edge_length(&mesh);
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        MeshPlugin,
        IncisionPlugin::default(),
    ));
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(bevy_mesh_from_surface(&mesh));
    app.world_mut()
        .spawn((Mesh3d(handle), CuttableSurface::default()));
    let scalpel = app
        .world_mut()
        .spawn((
            Scalpel { length: 2.5 },
            Transform::from_xyz(-1.5, 0.0, 2.0)
                .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ))
        .id();
    app.update();
    let mut times = Vec::with_capacity(steps + WARM_UP);
    for k in 0..steps + WARM_UP {
        let (p, end) = along(k, -1.0, 1.0, h / 4.0);
        let at = if end {
            DVec3::new(p.x, p.y, 10.0)
        } else {
            p.extend(2.0)
        };
        app.world_mut()
            .get_mut::<Transform>(scalpel)
            .unwrap()
            .translation = at.as_vec3();
        let t0 = Instant::now();
        app.update();
        times.push(t0.elapsed());
    }
    (triangles, times)
}

/// Runs `run` twice and reports it.
fn twice(what: &str, run: impl Fn() -> (usize, Vec<Duration>)) {
    let (triangles, times) = run();
    let (_, again) = run();
    report(what, triangles, times, again);
}

fn main() {
    let mut steps = 100_000usize;
    let mut sizes = vec!["1k".to_string(), "100k".into(), "1m".into()];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match (a.as_str(), args.next()) {
            ("--steps", Some(v)) => steps = v.parse().expect("--steps N"),
            ("--sizes", Some(v)) => sizes = v.split(',').map(str::to_string).collect(),
            _ => {
                eprintln!("usage: worst_step [--steps N] [--sizes 1k,100k,1m]");
                std::process::exit(2);
            }
        }
    }
    for size in &sizes {
        // grid:N has 2N² triangles, bell:N 2N².
        let n = match size.as_str() {
            "1k" => 22,
            "100k" => 224,
            "1m" => 707,
            other => {
                eprintln!("worst_step: unknown size {other}");
                std::process::exit(2);
            }
        };
        twice("planar Delaunay (grid)", || {
            planar(
                n,
                steps,
                Box::new(DelaunayCutter::new(grid(n, n), CutParams::default())),
            )
        });
        twice("planar subdivision (grid)", || {
            planar(n, steps, Box::new(SubdivisionCutter::new(grid(n, n))))
        });
        twice("surface Delaunay (bell)", || {
            surface(
                steps,
                Box::new(SurfaceCutter::new(bell(n), CutParams::default())),
            )
        });
        twice("surface subdivision (bell)", || {
            surface(steps, Box::new(SubdivisionCutter::new(bell(n))))
        });
        twice("plugin frame (bell, Delaunay)", || plugin(n, steps));
    }
}
