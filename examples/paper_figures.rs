//! Reproduces the paper's Figures 5.16, 5.17 and 5.8 with this crate's
//! cutters, writing the pictures as SVG into a folder and printing one JSON
//! line per run (the `replay` fields plus `"experiment"`).
//!
//! ```text
//! cargo run --release --example paper_figures -- docs/figures
//! ```
//!
//! - Figure 5.16: `grid:5x5` (50 triangles), one straight-ish stroke across,
//!   cut by subdivision and by the Delaunay method with `eps_edge` = h̄/3 and
//!   h̄/8 (`fig5_16_*.svg`).
//! - Figure 5.17: histograms of the per-triangle smallest and largest angles
//!   of the subdivision and h̄/3 Delaunay cuts (`fig5_17_min.svg`,
//!   `fig5_17_max.svg`).
//! - Figure 5.8: `grid:19x19` (722 triangles), a strongly curved stroke, cut
//!   by the Delaunay method with h̄/3 (`fig5_8.svg`), subdivision beside it.
//!
//! The strokes are the trajectories in `docs/trajectories/`, generated here
//! and written there too when that folder exists.

use bevy_incision::cut::trajectory::Trajectory;
use bevy_incision::cut::{
    CutParams, Cutter, DelaunayCutter, ReplayStats, SubdivisionCutter, replay,
};
use bevy_incision::mesh::SurfaceMesh;
use bevy_incision::mesh::generate::grid;
use bevy_incision::mesh::metrics::AngleHistogram;
use bevy_incision::mesh::svg::{Overlay, Series, SvgOptions, histogram_svg, to_svg};
use glam::DVec2;
use std::path::Path;
use std::process::ExitCode;

/// Figure 5.16's stroke: across grid:5x5 from left to right, a gentle wave
/// (amplitude 0.45, period 2.2) on a slight slope, sampled every 0.02.
pub fn fig5_16_stroke() -> Trajectory {
    let pts = (0..=300)
        .map(|i| {
            let x = -0.5 + 6.0 * i as f64 / 300.0;
            DVec2::new(
                x,
                2.3 + 0.08 * x + 0.45 * (std::f64::consts::TAU * x / 2.2).sin(),
            )
        })
        .collect();
    Trajectory::points(vec![pts])
}

/// Figure 5.8's stroke: across grid:19x19, an S of tight bends in the middle.
pub fn fig5_8_stroke() -> Trajectory {
    let pts = (0..=800)
        .map(|i| {
            let t = i as f64 / 800.0;
            let x = -1.0 + 21.0 * t;
            let y = 9.5
                + 6.0
                    * (std::f64::consts::TAU * 1.5 * t).sin()
                    * (-((t - 0.5) * (t - 0.5)) / 0.08).exp();
            DVec2::new(x, y)
        })
        .collect();
    Trajectory::points(vec![pts])
}

struct Run {
    mesh: SurfaceMesh,
    stats: ReplayStats,
}

fn run(mut cutter: Box<dyn Cutter>, t: &Trajectory) -> Run {
    let stats = replay(cutter.as_mut(), t, true, |_, _| {});
    Run {
        mesh: cutter.mesh().clone(),
        stats,
    }
}

fn picture(run: &Run, t: &Trajectory, caption: String) -> String {
    let overlays = t
        .polylines()
        .into_iter()
        .map(Overlay::scalpel_path)
        .collect();
    to_svg(
        &run.mesh,
        &SvgOptions {
            overlays,
            shade_by_min_angle: true,
            caption: Some(caption),
            width: 420.0,
            ..Default::default()
        },
    )
}

fn main() -> ExitCode {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: paper_figures OUT_DIR");
        return ExitCode::from(2);
    };
    let out = Path::new(&out);
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("paper_figures: cannot create {}: {e}", out.display());
        return ExitCode::from(2);
    }
    let write = |name: &str, text: String| {
        let p = out.join(name);
        if let Err(e) = std::fs::write(&p, text) {
            eprintln!("paper_figures: cannot write {}: {e}", p.display());
            std::process::exit(2);
        }
    };
    let t16 = fig5_16_stroke();
    let t8 = fig5_8_stroke();
    let traj_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/trajectories");
    if traj_dir.is_dir() {
        let _ = std::fs::write(traj_dir.join("fig5_16.json"), t16.to_json());
        let _ = std::fs::write(traj_dir.join("fig5_8.json"), t8.to_json());
    }
    let line = |experiment: &str, mesh: &str, cutter: &str, s: &ReplayStats| {
        println!(
            "{{\"experiment\": \"{experiment}\", \"mesh\": \"{mesh}\", \"cutter\": \"{cutter}\", {}}}",
            s.json_fields()
        );
    };

    // Figure 5.16.
    let sub = run(Box::new(SubdivisionCutter::new(grid(5, 5))), &t16);
    let d3 = run(
        Box::new(DelaunayCutter::new(
            grid(5, 5),
            CutParams::with_eps_edge(1.0 / 3.0),
        )),
        &t16,
    );
    let d8 = run(
        Box::new(DelaunayCutter::new(
            grid(5, 5),
            CutParams::with_eps_edge(1.0 / 8.0),
        )),
        &t16,
    );
    line("fig5.16", "grid:5x5", "subdivision", &sub.stats);
    line("fig5.16", "grid:5x5", "delaunay eps_edge=h/3", &d3.stats);
    line("fig5.16", "grid:5x5", "delaunay eps_edge=h/8", &d8.stats);
    let grown = |r: &Run| r.stats.end_triangles as i64 - r.stats.start_triangles as i64;
    write(
        "fig5_16_subdivision.svg",
        picture(
            &sub,
            &t16,
            format!(
                "Subdivision: {:+} triangles, smallest angle {:.1}°",
                grown(&sub),
                sub.stats.min_angle_deg
            ),
        ),
    );
    write(
        "fig5_16_delaunay_h3.svg",
        picture(
            &d3,
            &t16,
            format!(
                "Delaunay, eps_edge = h̄/3: {:+} triangles, smallest angle {:.1}°",
                grown(&d3),
                d3.stats.min_angle_deg
            ),
        ),
    );
    write(
        "fig5_16_delaunay_h8.svg",
        picture(
            &d8,
            &t16,
            format!(
                "Delaunay, eps_edge = h̄/8: {:+} triangles, smallest angle {:.1}°",
                grown(&d8),
                d8.stats.min_angle_deg
            ),
        ),
    );

    // Figure 5.17.
    let hs = AngleHistogram::of(&sub.mesh, 36);
    let hd = AngleHistogram::of(&d3.mesh, 36);
    let chart = |title: &str, subdivision: &[usize], delaunay: &[usize]| {
        histogram_svg(
            title,
            hs.bin_width_deg,
            &[
                Series {
                    label: "subdivision",
                    counts: subdivision,
                    color: "#7f8c8d",
                },
                Series {
                    label: "Delaunay, h̄/3",
                    counts: delaunay,
                    color: "#c0392b",
                },
            ],
        )
    };
    let min_svg = chart(
        "Figure 5.17: smallest angle of each triangle",
        &hs.min_angle,
        &hd.min_angle,
    );
    let max_svg = chart(
        "Figure 5.17: largest angle of each triangle",
        &hs.max_angle,
        &hd.max_angle,
    );
    write("fig5_17_min.svg", min_svg);
    write("fig5_17_max.svg", max_svg);

    // Figure 5.8.
    let big = run(
        Box::new(DelaunayCutter::new(
            grid(19, 19),
            CutParams::with_eps_edge(1.0 / 3.0),
        )),
        &t8,
    );
    let big_sub = run(Box::new(SubdivisionCutter::new(grid(19, 19))), &t8);
    line("fig5.8", "grid:19x19", "delaunay eps_edge=h/3", &big.stats);
    line("fig5.8", "grid:19x19", "subdivision", &big_sub.stats);
    write(
        "fig5_8.svg",
        picture(
            &big,
            &t8,
            format!(
                "Delaunay, h̄/3, on 722 triangles: {:+} triangles",
                grown(&big)
            ),
        ),
    );
    let all_valid = [&sub, &d3, &d8, &big, &big_sub]
        .iter()
        .all(|r| r.stats.valid);
    if all_valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
