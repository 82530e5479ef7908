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
//! every one of them written for the vertices a step changed. Every cut
//! draws its wound walls (the plugin's default, sides parted by 0.15 h̄);
//! `no walls` is the same frame with `CuttableSurface::walls` off.
//!
//! The `skinned tube` frames cut a tube of about 100,000 triangles skinned
//! to two joints whose elbow swings every frame (45° ± 15°), the blade
//! standing on the posed skin: the plugin poses only the triangles the blade
//! can reach (its `Skin`), so the frame does not grow with the mesh either.

use bevy_incision::mesh::generate::bell;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use frames::{Alone, Cut, SkinnedCut, blade};
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "../tests/common/tube.rs"]
#[allow(dead_code)]
mod tube;

#[path = "common/frames.rs"]
mod frames;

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
        for (label, attributes, walls) in [
            ("plugin frame", false, true),
            ("plugin frame, no walls", false, false),
            ("plugin frame, game mesh", true, true),
        ] {
            let mut cut: Option<Cut> = None;
            group.bench_function(BenchmarkId::new(label, &name), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let c = match &mut cut {
                            Some(c) if c.x + c.step < 0.5 => c,
                            _ => cut.insert(Cut::with_walls(n, attributes, walls)),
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
