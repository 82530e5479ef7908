//! One scalpel step of each cutter on meshes of 50, 722 and about 100,000
//! triangles. A step touches only the triangles around the active node, so
//! its cost should not grow with the mesh: compare the three sizes (the ratio
//! of the largest to the smallest is the figure that matters).
//!
//! ```text
//! cargo bench --bench step
//! ```
//!
//! A cut is entered from the left boundary and dragged 2.5 units in; each
//! measurement then clones that cutter (with room reserved, as a cutter has
//! when it is made; the clone is not timed) and times up to 200 consecutive
//! steps of 0.01 along the cut (2 units: the cut stays inside even the
//! smallest grid), so a step is measured in the steady state of a cut in
//! progress rather than on the cache the clone left cold.

use bevy_incision::cut::{CutParams, Cutter, DelaunayCutter, SubdivisionCutter};
use bevy_incision::mesh::generate::grid;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec2;
use std::hint::black_box;
use std::time::{Duration, Instant};

const STEP: DVec2 = DVec2::new(0.01, 0.0008);
const RUN: u64 = 200;

/// Enters at the middle of the left side and drags the scalpel 2.5 units in.
fn prepare<C: Cutter>(cutter: &mut C, m: usize) -> DVec2 {
    let y = m as f64 / 2.0 + 0.3;
    let mut p = DVec2::new(-0.5, y);
    cutter.move_scalpel(p);
    while p.x < 2.5 {
        p.x += 0.05;
        p.y = y + 0.1 * (p.x * 1.7).sin();
        cutter.move_scalpel(p);
    }
    p
}

/// Times `iters` steps, in runs of up to [`RUN`] consecutive steps on fresh
/// clones made by `fresh`.
fn time_steps<C: Cutter>(iters: u64, start: DVec2, fresh: impl Fn() -> C) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut cutter = fresh();
        let k = RUN.min(iters - done);
        let mut p = start;
        let t0 = Instant::now();
        for _ in 0..k {
            p += STEP;
            black_box(cutter.move_scalpel(p));
        }
        total += t0.elapsed();
        done += k;
    }
    total
}

fn bench_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (name, n) in [
        ("grid:5x5", 5usize),
        ("grid:19x19", 19),
        ("grid:224x224", 224),
    ] {
        let mesh = grid(n, n);
        // Ours (the defaults) and the paper's method (issue 11's additions
        // off), side by side: what they cost per step.
        for (method, params) in [
            ("delaunay", CutParams::default()),
            ("delaunay paper", CutParams::paper()),
        ] {
            let mut delaunay = DelaunayCutter::new(mesh.clone(), params);
            let start = prepare(&mut delaunay, n);
            assert!(delaunay.active_node().is_some(), "the cut is in progress");
            group.bench_function(BenchmarkId::new(method, name), |b| {
                b.iter_custom(|iters| {
                    time_steps(iters, start, || {
                        let mut c = delaunay.clone();
                        c.reserve(4096);
                        c
                    })
                })
            });
        }
        let mut subdivision = SubdivisionCutter::new(mesh);
        let start = prepare(&mut subdivision, n);
        assert!(subdivision.cut_tip().is_some(), "the cut is in progress");
        group.bench_function(BenchmarkId::new("subdivision", name), |b| {
            b.iter_custom(|iters| {
                time_steps(iters, start, || {
                    let mut c = subdivision.clone();
                    c.reserve(4096);
                    c
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_steps);
criterion_main!(benches);
