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
//! - Figure 5.19: `bell:14` (392 triangles, the paper's Gaussian bell), two
//!   strokes of a vertical blade, the second crossing over the top and the
//!   first cut, by the surface cutter (`fig5_19_top.svg` from above,
//!   `fig5_19_side.svg` from the side) and by subdivision
//!   (`fig5_19_subdivision.svg`); and a blade 15° from the horizontal
//!   dragged along the bell's crest (`bell_tilted`).
//! - The `skin` scene's scripted cut of `assets/spot` (`spot_cut.json`).
//! - §5.3.2, several incisions: one vertical blade swept across `fold:48x16`
//!   through both legs of the fold, which cuts each leg along its own path
//!   (`fold_both_legs.svg`, trajectory `fold_both_legs.json`); and two
//!   scalpels cutting `bell:14` at once on crossing paths, the second passing
//!   the crossing later, exiting into the first one's incision and entering
//!   again beyond it (`bell_two_scalpels.svg`, `bell_two_scalpels.json`).
//! - Figure 5.12, the three ways in, by three scalpels on `fold:48x16`
//!   (`fig5_12.svg`); Figure 5.13, two scalpels head-on on `bell:14` whose
//!   incisions annihilate (`fig5_13.svg`), and the same in the plane, two
//!   point scalpels head-on on `grid:19x19` (`fig5_13_plane.svg`); Figure
//!   5.14, a blade swept into the apex of `fold:48x16` that strikes it and
//!   branches round both legs (`fig5_14.svg`); Figure 5.18, a branch into
//!   three on a coarse monkey saddle (`fig5_18.svg`).
//!
//! Every Delaunay run is made twice (issue 11): with the paper's method as it
//! is written ([`CutParams::paper`]: `"method": "paper"`) and with ours, the
//! defaults (`"method": "ours"`: relaxation behind the scalpel, the path
//! followed at its bends). The pictures are of ours; Figures 5.16 (h̄/3) and
//! 5.8 are also drawn with the paper's method (`*_paper.svg`).
//!
//! The strokes are the trajectories in `docs/trajectories/`, generated here
//! and written there too when that folder exists.

use bevy_incision::cut::trajectory::Trajectory;
use bevy_incision::cut::{
    CutParams, Cutter, DelaunayCutter, ReplayStats, SubdivisionCutter, SurfaceCutter, replay,
    replay_blade,
};
use bevy_incision::mesh::SurfaceMesh;
use bevy_incision::mesh::generate::{bell, folded_sheet, grid, saddle};
use bevy_incision::mesh::metrics::AngleHistogram;
use bevy_incision::mesh::svg::{Overlay, Projection, Series, SvgOptions, histogram_svg, to_svg};
use glam::{DVec2, DVec3};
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

/// A vertical blade (head at z = 2, tip at z = −0.5) along the straight path
/// from `a` to `b`, sampled every 0.01.
fn vertical_stroke(a: DVec2, b: DVec2) -> Vec<(DVec3, DVec3)> {
    let n = ((b - a).length() / 0.01).ceil() as usize;
    (0..=n)
        .map(|i| {
            let p = a.lerp(b, i as f64 / n as f64);
            (p.extend(2.0), p.extend(-0.5))
        })
        .collect()
}

/// Figure 5.19's strokes on bell:14: one across the flank, one over the top
/// crossing the first.
pub fn fig5_19_strokes() -> Trajectory {
    Trajectory::blades(vec![
        vertical_stroke(DVec2::new(-1.2, -0.45), DVec2::new(1.2, -0.3)),
        vertical_stroke(DVec2::new(0.07, -1.2), DVec2::new(-0.05, 1.2)),
    ])
}

/// A blade across the bell's crest line (y = 0), 15° from the horizontal,
/// its middle 0.05 under the crest, dragged along x in steps of 0.02.
pub fn bell_tilted_stroke() -> Trajectory {
    let stroke = (0..=130)
        .map(|i| {
            let x = -1.3 + 0.02 * i as f64;
            let z = (-4.0 * x * x).exp() - 0.05;
            (DVec3::new(x, -0.7, z + 0.19), DVec3::new(x, 0.7, z - 0.19))
        })
        .collect();
    Trajectory::blades(vec![stroke])
}

/// One vertical blade at x = 0.5 swept across `fold:NxM` (along y, from
/// outside to outside), long enough to reach through both legs.
pub fn fold_both_legs_stroke() -> Trajectory {
    let stroke = (0..=140)
        .map(|i| {
            let y = -0.2 + 0.01 * i as f64;
            (DVec3::new(0.5, y, 1.0), DVec3::new(0.5, y, -0.25))
        })
        .collect();
    Trajectory::blades(vec![stroke])
}

/// Two vertical blades moving at once over bell:14: the first along
/// y = −0.3, the second along x = 0.5, both from outside to outside; the
/// second passes their crossing first.
pub fn bell_two_scalpels_strokes() -> Trajectory {
    let a = (0..=130)
        .map(|i| DVec2::new(-1.3 + 0.02 * i as f64, -0.3))
        .map(|p| (p.extend(2.0), p.extend(-0.5)))
        .collect();
    let b = (0..=130)
        .map(|i| DVec2::new(0.5, -1.3 + 0.02 * i as f64))
        .map(|p| (p.extend(2.0), p.extend(-0.5)))
        .collect();
    Trajectory::several_blades(vec![vec![a], vec![b]])
}

/// A vertical blade at `(x, y)` from z = 1 to z = `tip`.
fn upright(x: f64, y: f64, tip: f64) -> (DVec3, DVec3) {
    (DVec3::new(x, y, 1.0), DVec3::new(x, y, tip))
}

/// Figure 5.12's three ways in, by three scalpels at once on `fold:48x16`:
/// through the boundary (a blade swept in across y = 0 whose tip stays
/// between the legs, so it cuts the upper leg only), with the tip through
/// the surface (a blade let down onto the upper leg, then dragged), and with
/// the middle of the blade striking an exposed interior edge (a blade swept
/// into the apex of the fold, which then branches round both legs).
pub fn fig5_12_strokes() -> Trajectory {
    let boundary = (0..=60)
        .map(|i| upright(0.3, -0.2 + 0.01 * i as f64, 0.25))
        .collect();
    let tip = (0..=20)
        .map(|i| upright(0.6, 0.75, 0.62 - 0.01 * i as f64))
        .chain((1..=40).map(|i| upright(0.6 + 0.01 * i as f64, 0.75, 0.42)))
        .collect();
    let apex = (0..=60)
        .map(|i| upright(1.5 - 0.01 * i as f64, 0.3, -0.25))
        .collect();
    Trajectory::several_blades(vec![vec![boundary], vec![tip], vec![apex]])
}

/// Figure 5.13: two scalpels cutting bell:14 head-on along y = 0.1, from
/// either side; their incisions meet near x = 0 and annihilate into one cut.
pub fn fig5_13_strokes() -> Trajectory {
    let from = |x0: f64, dx: f64| -> Vec<(DVec3, DVec3)> {
        (0..=64)
            .map(|i| {
                let x = x0 + dx * i as f64;
                (DVec3::new(x, 0.1, 2.0), DVec3::new(x, 0.1, -0.5))
            })
            .collect()
    };
    Trajectory::several_blades(vec![vec![from(-1.3, 0.02)], vec![from(1.3, -0.02)]])
}

/// Figure 5.13 in the plane: two point scalpels head-on across grid:19x19
/// along y = 9.3, from either side, until they are 0.1 apart.
pub fn fig5_13_plane_strokes() -> Trajectory {
    let from = |x0: f64, dx: f64| -> Vec<DVec2> {
        (0..=104)
            .map(|i| DVec2::new(x0 + dx * i as f64, 9.3))
            .collect()
    };
    Trajectory::several_points(vec![vec![from(-1.0, 0.1)], vec![from(20.0, -0.1)]])
}

/// Figure 5.14: a vertical blade at y = 0.5 swept along −x into the apex of
/// `fold:48x16` and on to beyond the legs' ends: it strikes the apex, then
/// branches into an incision on each leg.
pub fn fig5_14_stroke() -> Trajectory {
    let stroke = (0..=170)
        .map(|i| upright(1.5 - 0.01 * i as f64, 0.5, -0.25))
        .collect();
    Trajectory::blades(vec![stroke])
}

/// Figure 5.18: on the monkey saddle `saddle:3` the tip enters next to the centre, the
/// blade turns horizontal (along x at y = 0.2) just under it, where it meets
/// three of the centre's triangles, and is lowered on.
pub fn fig5_18_stroke() -> Trajectory {
    let mut stroke = vec![
        upright(0.02, 0.1, 0.25),
        (DVec3::new(0.02, 0.1, 0.3), DVec3::new(0.02, 0.1, -0.05)),
    ];
    stroke.extend((0..=30).map(|i| {
        let z = -0.04 - 0.01 * i as f64;
        (DVec3::new(-0.35, 0.2, z), DVec3::new(0.35, 0.2, z))
    }));
    Trajectory::blades(vec![stroke])
}

/// A blade stroke on `assets/spot` for the `skin` scene: on the flank that
/// scene's camera looks at, the blade comes down along the surface normal,
/// pierces the skin, is dragged 10 h̄ along the surface (each sample put back
/// on the surface, the blade along its normal, 0.4 h̄ deep), and is pulled out.
pub fn spot_stroke(mesh: &SurfaceMesh) -> Trajectory {
    use bevy_incision::geom::closest_point_on_triangle;
    let h = bevy_incision::mesh::metrics::mean_edge_length(mesh);
    let view = DVec3::new(0.72, 0.25, -0.65).normalize();
    let centre =
        mesh.vertices().map(|v| mesh.position(v)).sum::<DVec3>() / mesh.vertex_count() as f64;
    let nearest = |p: DVec3| {
        mesh.faces()
            .map(|f| {
                let [a, b, c] = mesh.face_positions(f);
                let q = closest_point_on_triangle(p, a, b, c).0;
                ((q - p).length(), q, mesh.face_normal(f).normalize())
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, q, n)| (q, n))
            .unwrap_or((p, DVec3::Y))
    };
    let start = mesh
        .faces()
        .max_by(|&a, &b| {
            let score = |f| {
                let [x, y, z] = mesh.face_positions(f);
                let c = (x + y + z) / 3.0;
                mesh.face_normal(f).normalize().dot(view) - 3.0 * (c - centre).length()
            };
            score(a).total_cmp(&score(b))
        })
        .map(|f| {
            let [x, y, z] = mesh.face_positions(f);
            (x + y + z) / 3.0
        })
        .unwrap_or(centre);
    let (p0, n0) = nearest(start);
    let blade = |p: DVec3, n: DVec3, depth: f64| (p + n * (4.0 * h - depth), p - n * depth);
    let mut stroke = Vec::new();
    for i in 0..=10 {
        stroke.push(blade(p0, n0, -1.5 * h + 1.9 * h * i as f64 / 10.0));
    }
    let along = n0.cross(DVec3::Y).normalize_or(DVec3::X);
    let (mut p, mut n) = (p0, n0);
    for _ in 0..100 {
        let dir = (along - n * along.dot(n)).normalize_or(along);
        (p, n) = nearest(p + dir * 0.1 * h);
        stroke.push(blade(p, n, 0.4 * h));
    }
    for i in 1..=10 {
        stroke.push(blade(p, n, 0.4 * h - 2.0 * h * i as f64 / 10.0));
    }
    Trajectory::blades(vec![stroke])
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
    // The crate's folder, found as Bevy finds its assets (BEVY_ASSET_ROOT,
    // the crate under `cargo run`, else beside the executable).
    let root = bevy::asset::io::file::FileAssetReader::get_base_path();
    let traj_dir = root.join("docs/trajectories");
    if traj_dir.is_dir() {
        let _ = std::fs::write(traj_dir.join("fig5_16.json"), t16.to_json());
        let _ = std::fs::write(traj_dir.join("fig5_8.json"), t8.to_json());
        let _ = std::fs::write(traj_dir.join("fig5_19.json"), fig5_19_strokes().to_json());
        let _ = std::fs::write(
            traj_dir.join("bell_tilted.json"),
            bell_tilted_stroke().to_json(),
        );
    }
    let spot_path = root.join("assets/spot/spot_triangulated.obj");
    let spot = match bevy_incision::mesh::io::load(&spot_path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("paper_figures: {}: {e}", spot_path.display());
            return ExitCode::from(2);
        }
    };
    let spot_traj = spot_stroke(&spot);
    if traj_dir.is_dir() {
        let _ = std::fs::write(traj_dir.join("spot_cut.json"), spot_traj.to_json());
        let _ = std::fs::write(
            traj_dir.join("fold_both_legs.json"),
            fold_both_legs_stroke().to_json(),
        );
        let _ = std::fs::write(
            traj_dir.join("bell_two_scalpels.json"),
            bell_two_scalpels_strokes().to_json(),
        );
        for (name, t) in [
            ("fig5_12", fig5_12_strokes()),
            ("fig5_13", fig5_13_strokes()),
            ("fig5_13_plane", fig5_13_plane_strokes()),
            ("fig5_14", fig5_14_stroke()),
            ("fig5_18", fig5_18_stroke()),
        ] {
            let _ = std::fs::write(traj_dir.join(format!("{name}.json")), t.to_json());
        }
    }
    let line_of = |experiment: &str, mesh: &str, cutter: &str, method: &str, s: &ReplayStats| {
        println!(
            "{{\"experiment\": \"{experiment}\", \"mesh\": \"{mesh}\", \"cutter\": \"{cutter}\", \"method\": \"{method}\", {}}}",
            s.json_fields()
        );
    };
    // Ours (the defaults); subdivision has no method but its own.
    let line = |experiment: &str, mesh: &str, cutter: &str, s: &ReplayStats| {
        let method = if cutter == "subdivision" {
            "subdivision"
        } else {
            "ours"
        };
        line_of(experiment, mesh, cutter, method, s)
    };
    // The same Delaunay run with the paper's method.
    let paper_line = |experiment: &str, mesh: &str, cutter: &str, s: &ReplayStats| {
        line_of(experiment, mesh, cutter, "paper", s)
    };
    let paper = |p: CutParams| CutParams {
        relaxation: 0,
        bend_tolerance: None,
        boundary_slide: None,
        ..p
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
    let d3p = run(
        Box::new(DelaunayCutter::new(
            grid(5, 5),
            paper(CutParams::with_eps_edge(1.0 / 3.0)),
        )),
        &t16,
    );
    let d8p = run(
        Box::new(DelaunayCutter::new(
            grid(5, 5),
            paper(CutParams::with_eps_edge(1.0 / 8.0)),
        )),
        &t16,
    );
    line("fig5.16", "grid:5x5", "subdivision", &sub.stats);
    paper_line("fig5.16", "grid:5x5", "delaunay eps_edge=h/3", &d3p.stats);
    line("fig5.16", "grid:5x5", "delaunay eps_edge=h/3", &d3.stats);
    paper_line("fig5.16", "grid:5x5", "delaunay eps_edge=h/8", &d8p.stats);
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
        "fig5_16_delaunay_h3_paper.svg",
        picture(
            &d3p,
            &t16,
            format!(
                "The paper's method, h̄/3: {:+} triangles, smallest angle {:.1}°",
                grown(&d3p),
                d3p.stats.min_angle_deg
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
    let bigp = run(
        Box::new(DelaunayCutter::new(
            grid(19, 19),
            paper(CutParams::with_eps_edge(1.0 / 3.0)),
        )),
        &t8,
    );
    paper_line("fig5.8", "grid:19x19", "delaunay eps_edge=h/3", &bigp.stats);
    line("fig5.8", "grid:19x19", "delaunay eps_edge=h/3", &big.stats);
    write(
        "fig5_8_paper.svg",
        picture(
            &bigp,
            &t8,
            format!(
                "The paper's method, h̄/3, on 722 triangles: {:+} triangles",
                grown(&bigp)
            ),
        ),
    );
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
    // Figure 5.13 in the plane: two point scalpels head-on.
    let t13p = fig5_13_plane_strokes();
    let plane13 = run(
        Box::new(DelaunayCutter::new(grid(19, 19), CutParams::default())),
        &t13p,
    );
    let plane13p = run(
        Box::new(DelaunayCutter::new(grid(19, 19), CutParams::paper())),
        &t13p,
    );
    paper_line("fig5_13_plane", "grid:19x19", "delaunay", &plane13p.stats);
    line("fig5_13_plane", "grid:19x19", "delaunay", &plane13.stats);
    write(
        "fig5_13_plane.svg",
        picture(
            &plane13,
            &t13p,
            format!(
                "Two scalpels head-on on 722 triangles: {} incisions, {:+} triangles",
                plane13.stats.incisions,
                grown(&plane13)
            ),
        ),
    );
    // Figure 5.19.
    let t19 = fig5_19_strokes();
    let mut surface = SurfaceCutter::new(bell(14), CutParams::default());
    let stats = replay_blade(&mut surface, &t19, true, |_, _| {});
    let mut surface_paper = SurfaceCutter::new(bell(14), CutParams::paper());
    let stats_paper = replay_blade(&mut surface_paper, &t19, true, |_, _| {});
    paper_line("fig5.19", "bell:14", "delaunay", &stats_paper);
    line("fig5.19", "bell:14", "delaunay", &stats);
    let b19 = Run {
        mesh: surface.into_mesh(),
        stats,
    };
    for (name, projection) in [
        ("fig5_19_top.svg", Projection::Top),
        ("fig5_19_side.svg", Projection::Side),
    ] {
        // The blade's tip path, drawn from above (from the side it runs
        // under the bell).
        let overlays = match projection {
            Projection::Top => t19
                .polylines()
                .into_iter()
                .map(Overlay::scalpel_path)
                .collect(),
            _ => Vec::new(),
        };
        write(
            name,
            to_svg(
                &b19.mesh,
                &SvgOptions {
                    overlays,
                    projection,
                    shade_by_min_angle: true,
                    caption: Some(format!(
                        "bell:14: {:+} triangles, min {:.1}°, deviation {:.3} h̄",
                        grown(&b19),
                        b19.stats.min_angle_deg,
                        b19.stats.max_surface_deviation_over_h
                    )),
                    width: 420.0,
                },
            ),
        );
    }
    let mut sub19 = SubdivisionCutter::new(bell(14));
    let sub19_stats = replay_blade(&mut sub19, &t19, true, |_, _| {});
    line("fig5.19", "bell:14", "subdivision", &sub19_stats);
    let sub19 = Run {
        mesh: sub19.into_mesh(),
        stats: sub19_stats,
    };
    write(
        "fig5_19_subdivision.svg",
        to_svg(
            &sub19.mesh,
            &SvgOptions {
                overlays: t19
                    .polylines()
                    .into_iter()
                    .map(Overlay::scalpel_path)
                    .collect(),
                shade_by_min_angle: true,
                caption: Some(format!(
                    "Subdivision: {:+} triangles, min {:.1}°",
                    grown(&sub19),
                    sub19.stats.min_angle_deg
                )),
                width: 420.0,
                ..Default::default()
            },
        ),
    );
    let mut tilted = SurfaceCutter::new(bell(14), CutParams::default());
    let tilted_stats = replay_blade(&mut tilted, &bell_tilted_stroke(), true, |_, _| {});
    let mut tilted_paper = SurfaceCutter::new(bell(14), CutParams::paper());
    let tilted_paper_stats =
        replay_blade(&mut tilted_paper, &bell_tilted_stroke(), true, |_, _| {});
    paper_line("bell_tilted", "bell:14", "delaunay", &tilted_paper_stats);
    line("bell_tilted", "bell:14", "delaunay", &tilted_stats);
    let mut tilted_sub = SubdivisionCutter::new(bell(14));
    let tilted_sub_stats = replay_blade(&mut tilted_sub, &bell_tilted_stroke(), true, |_, _| {});
    line("bell_tilted", "bell:14", "subdivision", &tilted_sub_stats);

    let mut spot_paper = SurfaceCutter::new(spot.clone(), CutParams::paper());
    let spot_paper_stats = replay_blade(&mut spot_paper, &spot_traj, true, |_, _| {});
    paper_line("skin", "assets/spot", "delaunay", &spot_paper_stats);
    let mut spot_cutter = SurfaceCutter::new(spot.clone(), CutParams::default());
    let spot_stats = replay_blade(&mut spot_cutter, &spot_traj, true, |_, _| {});
    line("skin", "assets/spot", "delaunay", &spot_stats);
    let mut spot_sub = SubdivisionCutter::new(spot);
    let spot_sub_stats = replay_blade(&mut spot_sub, &spot_traj, true, |_, _| {});
    line("skin", "assets/spot", "subdivision", &spot_sub_stats);

    // §5.3.2: one blade through both legs of a fold; two scalpels at once;
    // Figures 5.12, 5.13, 5.14 and 5.18.
    let fold_view = Projection::Oblique {
        azimuth: -0.9,
        elevation: 0.35,
    };
    let several = [
        (
            "fold_both_legs",
            "fold:48x16",
            folded_sheet(48, 16),
            fold_both_legs_stroke(),
            Projection::Oblique {
                azimuth: -0.9,
                elevation: 0.35,
            },
        ),
        (
            "bell_two_scalpels",
            "bell:14",
            bell(14),
            bell_two_scalpels_strokes(),
            Projection::Top,
        ),
        (
            "fig5_12",
            "fold:48x16",
            folded_sheet(48, 16),
            fig5_12_strokes(),
            fold_view,
        ),
        (
            "fig5_13",
            "bell:14",
            bell(14),
            fig5_13_strokes(),
            Projection::Top,
        ),
        (
            "fig5_14",
            "fold:48x16",
            folded_sheet(48, 16),
            fig5_14_stroke(),
            fold_view,
        ),
        (
            "fig5_18",
            "saddle:3",
            saddle(3),
            fig5_18_stroke(),
            Projection::Top,
        ),
    ];
    let mut several_valid = true;
    for (name, spec, mesh, t, projection) in several {
        let mut p = SurfaceCutter::new(mesh.clone(), CutParams::paper());
        let paper_stats = replay_blade(&mut p, &t, true, |_, _| {});
        paper_line(name, spec, "delaunay", &paper_stats);
        let mesh_for_sub = mesh.clone();
        let mut c = SurfaceCutter::new(mesh, CutParams::default());
        let stats = replay_blade(&mut c, &t, true, |_, _| {});
        line(name, spec, "delaunay", &stats);
        let mut b = SubdivisionCutter::new(mesh_for_sub);
        let sub_stats = replay_blade(&mut b, &t, true, |_, _| {});
        line(name, spec, "subdivision", &sub_stats);
        several_valid &= stats.valid && paper_stats.valid && sub_stats.valid;
        let overlays = match projection {
            Projection::Top => t
                .polylines()
                .into_iter()
                .map(Overlay::scalpel_path)
                .collect(),
            _ => Vec::new(),
        };
        let start = stats.start_triangles;
        write(
            &format!("{name}.svg"),
            to_svg(
                c.mesh(),
                &SvgOptions {
                    overlays,
                    projection,
                    shade_by_min_angle: true,
                    caption: Some(format!(
                        "{spec}: {} incisions by {}, {:+} triangles, min {:.1}°",
                        stats.incisions,
                        match t.scalpel_count() {
                            1 => "one blade".to_string(),
                            n => format!("{n} scalpels"),
                        },
                        stats.end_triangles as i64 - start as i64,
                        stats.min_angle_deg
                    )),
                    width: 420.0,
                },
            ),
        );
    }

    let all_valid = [
        &sub, &d3, &d8, &d3p, &d8p, &big, &bigp, &big_sub, &plane13, &plane13p, &b19, &sub19,
    ]
    .iter()
    .all(|r| r.stats.valid)
        && stats_paper.valid
        && tilted_stats.valid
        && tilted_paper_stats.valid
        && tilted_sub_stats.valid
        && spot_paper_stats.valid
        && spot_stats.valid
        && spot_sub_stats.valid
        && several_valid;
    if all_valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
