//! One whole scalpel step of the surface cutter (the sweep and the remesh)
//! on Gaussian bells of about 1,000, 100,000 and 1,000,000 triangles
//! (`bell:22`, `bell:224`, `bell:707`). A step touches only the triangles
//! around the active node, and first contact goes through a bounding-volume
//! hierarchy, so its cost should grow at most logarithmically with the mesh:
//! the ratio of the largest to the smallest is the figure that matters.
//!
//! ```text
//! cargo bench --bench surface_step
//! ```
//!
//! A vertical blade enters from the bell's left side at y = 0.3 and is
//! dragged in to x = −0.5. Each measurement then clones that cutter (with
//! room reserved; the clone is not timed) and times runs of consecutive steps
//! of a quarter of the mesh's mean edge length h̄ along the cut, so a step
//! does the same work on every mesh, for one unit of length (to x = 0.5, on
//! the bell's flank): 40 steps on the coarsest bell, up to 1,000 on the
//! finest, so that the clone's cold cache does not dominate.
//!
//! Several incisions at once (§5.3.2): on `fold:500x100` (100,000
//! triangles), a vertical blade at x = 0.5 swept across the sheet, once with
//! its tip between the legs (one incision, in the upper leg) and once reaching
//! through both legs (two incisions cut in the same steps). The same steps,
//! of h̄/4, are timed on both; the second should cost at most 2.5 times the
//! first, and neither grows with the mesh.

use bevy_incision::cut::{Blade, CutParams, SurfaceCutter};
use bevy_incision::mesh::generate::{bell, folded_sheet};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use std::hint::black_box;
use std::time::{Duration, Instant};

const Y: f64 = 0.3;

fn blade(x: f64) -> Blade {
    Blade::new(DVec3::new(x, Y, 2.0), DVec3::new(x, Y, -0.5))
}

/// Enters from the left and drags the blade to x = −0.5 in half-h̄ moves.
fn prepare(cutter: &mut SurfaceCutter) -> f64 {
    let h = cutter.mean_edge_length();
    let mut x = -1.1;
    cutter.move_blade(blade(x));
    while x < -0.5 {
        x += 0.5 * h;
        cutter.move_blade(blade(x));
    }
    x
}

/// Times `iters` steps, in runs of up to `run` steps on fresh clones.
fn time_steps(
    iters: u64,
    start: f64,
    step: f64,
    run: u64,
    fresh: impl Fn() -> SurfaceCutter,
) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut cutter = fresh();
        let k = run.min(iters - done);
        let mut x = start;
        let t0 = Instant::now();
        for _ in 0..k {
            x += step;
            black_box(cutter.move_blade(blade(x)));
        }
        total += t0.elapsed();
        done += k;
    }
    total
}

fn bench_surface_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("surface_step");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for n in [22usize, 224, 707] {
        let mesh = bell(n);
        let name = format!("bell:{n} ({} triangles)", mesh.face_count());
        // Ours (the defaults) and the paper's method (issue 11's additions
        // off), side by side: what relaxation behind the scalpel costs.
        for (method, params) in [
            ("delaunay", CutParams::default()),
            ("delaunay paper", CutParams::paper()),
        ] {
            let mut cutter = SurfaceCutter::new(mesh.clone(), params);
            let start = prepare(&mut cutter);
            assert!(cutter.active_node().is_some(), "the cut is in progress");
            let step = 0.25 * cutter.mean_edge_length();
            let run = ((1.0 / step) as u64).clamp(1, 1000);
            group.bench_function(BenchmarkId::new(method, &name), |b| {
                b.iter_custom(|iters| {
                    time_steps(iters, start, step, run, || {
                        let mut c = cutter.clone();
                        c.reserve(4096);
                        c
                    })
                })
            });
        }
    }
    group.finish();
}

/// The blade across the fold at y, its tip at `bottom`.
fn across_fold(y: f64, bottom: f64) -> Blade {
    Blade::new(DVec3::new(0.5, y, 1.0), DVec3::new(0.5, y, bottom))
}

fn bench_fold(c: &mut Criterion) {
    let mut group = c.benchmark_group("surface_step_fold");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let mesh = folded_sheet(500, 100);
    let triangles = mesh.face_count();
    let base = SurfaceCutter::new(mesh, CutParams::default());
    let h = base.mean_edge_length();
    let step = 0.25 * h;
    let run = ((0.4 / step) as u64).clamp(1, 1000);
    // Tip between the legs (z = 0.25): one incision; below both: two.
    for (label, bottom, incisions) in [("one incision", 0.25, 1), ("two incisions", -0.25, 2)] {
        let mut cutter = base.clone();
        let mut y = -0.05;
        cutter.move_blade(across_fold(y, bottom));
        while y < 0.3 {
            y += 0.5 * h;
            cutter.move_blade(across_fold(y, bottom));
        }
        assert_eq!(
            cutter.active_incisions().len(),
            incisions,
            "{label} in progress"
        );
        let start = y;
        let name = format!("fold:500x100 ({triangles} triangles), {label}");
        group.bench_function(BenchmarkId::new("delaunay", name), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let mut c = cutter.clone();
                    c.reserve(4096);
                    let k = run.min(iters - done);
                    let mut y = start;
                    let t0 = Instant::now();
                    for _ in 0..k {
                        y += step;
                        black_box(c.move_blade(across_fold(y, bottom)));
                    }
                    total += t0.elapsed();
                    done += k;
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_surface_steps, bench_fold);
criterion_main!(benches);
