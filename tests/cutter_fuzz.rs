//! Random scalpel strokes through both cutters, on the uniform grid and on a
//! non-uniform random mesh, with `validate()` after every step: no panic, no
//! invalid mesh, whatever the path does (crossing itself, doubling back,
//! grazing the boundary, resting on nodes).

mod common;
use bevy_incision::cut::{CutParams, Cutter, DelaunayCutter, SubdivisionCutter, ThresholdScale};
use bevy_incision::mesh::SurfaceMesh;
use bevy_incision::mesh::generate::{SplitMix64, grid, random};
use glam::DVec2;

/// A random stroke: a wandering walk with occasional sharp turns, starting
/// outside the square [0, size]² and often leaving it.
fn stroke(rng: &mut SplitMix64, size: f64, steps: usize) -> Vec<DVec2> {
    let mut p = DVec2::new(-0.3 * size, size * rng.next_f64());
    let mut heading = (rng.next_f64() - 0.5) * 1.2;
    let step = size / 60.0 * (0.3 + 2.0 * rng.next_f64());
    let mut out = vec![p];
    for _ in 0..steps {
        heading += (rng.next_f64() - 0.5) * 0.8;
        if rng.next_f64() < 0.05 {
            heading += std::f64::consts::PI * (rng.next_f64() - 0.5) * 2.0;
        }
        p += DVec2::from_angle(heading) * step * (0.2 + rng.next_f64());
        // Sometimes land exactly on a lattice point.
        if rng.next_f64() < 0.05 {
            p = (p * 4.0).round() / 4.0;
        }
        out.push(p);
    }
    out
}

fn fuzz(make: impl Fn() -> (Box<dyn Cutter>, f64), seeds: std::ops::Range<u64>, strokes: usize) {
    let mut incisions = 0;
    let runs = seeds.end - seeds.start;
    for seed in seeds {
        let (mut cutter, size) = make();
        let mut rng = SplitMix64(seed);
        for k in 0..strokes {
            for p in stroke(&mut rng, size, 120) {
                cutter.move_scalpel(p);
                if let Err(e) = cutter.mesh().validate() {
                    panic!("seed {seed}, stroke {k}: invalid after moving to {p}: {e}");
                }
            }
            cutter.lift();
            cutter.mesh().validate().unwrap();
        }
        incisions += cutter.incisions().len();
    }
    // The strokes do cut (a fuzz run whose scalpel never entered would prove nothing).
    assert!(
        incisions as u64 >= runs,
        "only {incisions} incisions in {runs} runs"
    );
}

fn delaunay(mesh: SurfaceMesh, scale: ThresholdScale) -> Box<dyn Cutter> {
    Box::new(DelaunayCutter::new(
        mesh,
        CutParams {
            scale,
            ..CutParams::default()
        },
    ))
}

#[test]
fn delaunay_cutter_survives_random_strokes_on_a_grid() {
    fuzz(
        || (delaunay(grid(10, 10), ThresholdScale::MeanEdgeLength), 10.0),
        0..60,
        4,
    );
}

#[test]
fn delaunay_cutter_survives_random_strokes_on_a_random_mesh() {
    fuzz(
        || (delaunay(random(200, 9), ThresholdScale::Local), 1.0),
        0..40,
        4,
    );
}

#[test]
fn subdivision_cutter_survives_random_strokes() {
    fuzz(
        || {
            (
                Box::new(SubdivisionCutter::new(grid(10, 10))) as Box<dyn Cutter>,
                10.0,
            )
        },
        0..60,
        4,
    );
}
