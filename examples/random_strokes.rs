//! Cut quality on strokes no test was tuned to: seeded random wavy strokes of
//! a vertical blade across `bell:N` (or, with `--grid N`, of a point scalpel
//! across `grid:NxN` in the plane, the same strokes scaled to the grid; with
//! `--random N`, across `random:N:SEED`, a non-uniform planar mesh of the
//! unit square, a new one for each stroke), each on a fresh mesh, every step
//! validated. Prints one JSON line: the mean smallest and largest angle of
//! the triangles each cut made or changed away from the incisions' ends,
//! the share of strokes meeting issue 11's targets, the mean Hausdorff
//! distance between path and incision over h̄, the mean growth, the
//! largest distance from the surface before cutting over h̄, and the mean
//! smallest angle of the meshes before the cut with the share of strokes
//! whose cut keeps every angle at least that (issue 11's rule for Spot; what
//! matters on a non-uniform mesh).
//!
//! With `--mesh FILE` (a glTF mesh named by Bevy's label,
//! `file.glb#Mesh2/Primitive0`, if the file holds more than one), the
//! blades cut that mesh the way they cut the body, up being the longest
//! axis of its bounding box. With `--body N`, the blades cut `body:N`, a closed character-like mesh
//! (issue 28, item 4): each stroke comes from a random side, its blade level
//! and pointing into the body, reaching 30% into the body's depth from that
//! side, and the same wavy paths sweep it over the body's front (1.8 high):
//! it cuts the near skin, grazes limbs and goes through thin ones.
//!
//! ```sh
//! cargo run --release --example random_strokes -- --bell 22 --strokes 40
//! cargo run --release --example random_strokes -- --bell 22 --flip-deviation 0.03
//! cargo run --release --example random_strokes -- --grid 19
//! cargo run --release --example random_strokes -- --random 400
//! cargo run --release --example random_strokes -- --bell 22 --lean 60
//! cargo run --release --example random_strokes -- --grid 19 --shaky 0.33
//! cargo run --release --example random_strokes -- --body 24 --strokes 20
//! cargo run --release --example random_strokes -- --mesh character.glb#Mesh0/Primitive0
//! ```
//!
//! `--each` also prints each stroke's replay figures (to stderr); `--dump K
//! FILE` writes stroke K's trajectory, as the mesh's coordinates, to FILE
//! (for `replay --events`).
//! `--paper` cuts with `CutParams::paper()`; `--flip-deviation F` sets that
//! parameter (a fraction of h̄) on whichever method is asked for; `--lean
//! DEG` leans the blade across its stroke by that much from upright (on the
//! bell; the plane's strokes are the blade's head's path); `--shaky J` makes
//! each stroke an unsteady hand's (issue 28): sampled every h̄/12 and each
//! sample moved by up to J h̄ along and across the stroke, so that it often
//! goes back (J from 0.1 to 0.33 is a trembling to a shaky hand).

use bevy_incision::cut::trajectory::Trajectory;
use bevy_incision::cut::{
    CutParams, DelaunayCutter, ReplayStats, SurfaceCutter, replay, replay_blade,
};
use bevy_incision::mesh::SurfaceMesh;
use bevy_incision::mesh::generate::{SplitMix64, bell, body, grid, random};
use bevy_incision::mesh::{io, metrics};
use glam::{DVec2, DVec3};
use std::process::ExitCode;

const USAGE: &str = "usage: random_strokes [--bell N | --grid N | --random N | --body N | --mesh FILE[#LABEL]] [--strokes K] [--seed S] [--paper] [--flip-deviation F] [--lean DEG] [--shaky J] [--each] [--dump K FILE]";

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("random_strokes: {e}\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let (mut n, mut strokes, mut seed, mut paper, mut flip) = (22usize, 40usize, 7u64, false, None);
    let (mut planar, mut random_mesh, mut on_body) = (false, false, false);
    let mut file: Option<String> = None;
    let mut lean = 0.0f64;
    let mut shaky: Option<f64> = None;
    let mut each = false;
    let mut dump: Option<(usize, String)> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |what: &str| args.next().ok_or(format!("{a} needs {what}"));
        match a.as_str() {
            "--bell" | "--grid" | "--random" | "--body" => {
                planar = a == "--grid" || a == "--random";
                random_mesh = a == "--random";
                on_body = a == "--body";
                n = value("a size")?.parse().map_err(|e| format!("{a}: {e}"))?
            }
            "--mesh" => file = Some(value("a file")?),
            "--strokes" => {
                strokes = value("a count")?
                    .parse()
                    .map_err(|e| format!("--strokes: {e}"))?
            }
            "--seed" => {
                seed = value("a seed")?
                    .parse()
                    .map_err(|e| format!("--seed: {e}"))?
            }
            "--paper" => paper = true,
            "--each" => each = true,
            "--dump" => {
                let k: usize = value("a stroke number")?
                    .parse()
                    .map_err(|e| format!("--dump: {e}"))?;
                dump = Some((k, value("a file")?));
            }
            "--lean" => {
                let d: f64 = value("degrees")?
                    .parse()
                    .map_err(|e| format!("--lean: {e}"))?;
                if !(d.is_finite() && d.abs() < 90.0) {
                    return Err(format!("--lean {d}: expected degrees between -90 and 90"));
                }
                lean = d;
            }
            "--shaky" => {
                let j: f64 = value("a fraction of h")?
                    .parse()
                    .map_err(|e| format!("--shaky: {e}"))?;
                if !(j.is_finite() && (0.0..=2.0).contains(&j)) {
                    return Err(format!("--shaky {j}: expected a fraction of h from 0 to 2"));
                }
                shaky = Some(j);
            }
            "--flip-deviation" => {
                let f: f64 = value("a fraction of h")?
                    .parse()
                    .map_err(|e| format!("--flip-deviation: {e}"))?;
                if !(f.is_finite() && f >= 0.0) {
                    return Err(format!(
                        "--flip-deviation {f}: expected a non-negative number"
                    ));
                }
                flip = Some(f);
            }
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    if n < 2 || strokes == 0 {
        return Err("--bell, --grid and --random need at least 2, --strokes at least 1".into());
    }
    let mut params = if paper {
        CutParams::paper()
    } else {
        CutParams::default()
    };
    if let Some(f) = flip {
        params.flip_deviation = f;
    }
    // A file (`--mesh`, a glTF mesh named by its label if need be), cut
    // as the body is: level blades from random sides.
    let file_mesh = match &file {
        Some(f) => Some(io::load(f).map_err(|e| format!("--mesh {f}: {e}"))?),
        None => None,
    };
    // h̄ in the strokes' coordinates ([-1, 1]² onto the mesh), for --shaky.
    let h_stroke = if let Some(mesh) = &file_mesh {
        let (lo, hi) = bounds(mesh);
        metrics::mean_edge_length(mesh) / (0.45 * (hi - lo).max_element())
    } else if on_body {
        // The strokes' [-1, 1]² is 0.9 of the body's height on each side.
        metrics::mean_edge_length(&body(n)) / 0.9
    } else if random_mesh {
        2.0 * metrics::mean_edge_length(&random(n, seed))
    } else if planar {
        metrics::mean_edge_length(&grid(n, n)) * 2.0 / n as f64
    } else {
        metrics::mean_edge_length(&bell(n))
    };
    let mut rng = SplitMix64(seed);
    let mut rows: Vec<ReplayStats> = Vec::new();
    // Each cut mesh's own smallest angle before the cut.
    let mut own: Vec<f64> = Vec::new();
    for k in 0..strokes {
        let stroke = wavy_stroke(&mut rng, lean);
        let stroke = match shaky {
            Some(j) => shake(&mut rng, &stroke, h_stroke, j),
            None => stroke,
        };
        let own_min;
        let s = if planar {
            // [-1, 1]² onto the grid's [0, N]² (the random mesh's [0, 1]²).
            let side = if random_mesh { 1.0 } else { n as f64 };
            let points = stroke
                .iter()
                .map(|(head, _)| (head.truncate() + DVec2::ONE) * (side / 2.0))
                .collect();
            let mesh = if random_mesh {
                random(n, seed.wrapping_mul(1_000_003).wrapping_add(k as u64))
            } else {
                grid(n, n)
            };
            own_min = metrics::smallest_angle_deg(&mesh);
            let t = Trajectory::points(vec![points]);
            write_dump(&dump, k, &t)?;
            let mut c = DelaunayCutter::new(mesh, params);
            replay(&mut c, &t, true, |_, _| {})
        } else if let Some(mesh) = &file_mesh {
            own_min = metrics::smallest_angle_deg(mesh);
            let t = Trajectory::blades(vec![onto_mesh(&mut rng, mesh, &stroke)]);
            write_dump(&dump, k, &t)?;
            let mut c = SurfaceCutter::new(mesh.clone(), params);
            replay_blade(&mut c, &t, true, |_, _| {})
        } else if on_body {
            let mesh = body(n);
            own_min = metrics::smallest_angle_deg(&mesh);
            let t = Trajectory::blades(vec![onto_body(&mut rng, &mesh, &stroke)]);
            write_dump(&dump, k, &t)?;
            let mut c = SurfaceCutter::new(mesh, params);
            replay_blade(&mut c, &t, true, |_, _| {})
        } else {
            let mesh = bell(n);
            own_min = metrics::smallest_angle_deg(&mesh);
            let t = Trajectory::blades(vec![stroke]);
            write_dump(&dump, k, &t)?;
            let mut c = SurfaceCutter::new(mesh, params);
            replay_blade(&mut c, &t, true, |_, _| {})
        };
        if let Some(reason) = &s.invalid_reason {
            return Err(format!(
                "stroke {k} (seed {seed}) left an invalid mesh: {reason}"
            ));
        }
        if each {
            let first = s
                .first_step_breach
                .as_ref()
                .map_or("null".to_string(), |(k, b)| format!("\"step {k}: {b}\""));
            eprintln!(
                "{{\"stroke\": {k}, {}, \"first_step_breach\": {first}}}",
                s.json_fields()
            );
        }
        if s.cut_angles_away_deg.is_some() {
            rows.push(s);
            own.push(own_min);
        }
    }
    let m = rows.len().max(1) as f64;
    let away = |r: &ReplayStats| r.cut_angles_away_deg.unwrap_or((0.0, 0.0));
    let mean = |f: &dyn Fn(&ReplayStats) -> f64| rows.iter().map(f).sum::<f64>() / m;
    let share = |f: &dyn Fn(&ReplayStats) -> bool| rows.iter().filter(|r| f(r)).count() as f64 / m;
    let worst = rows.iter().map(|r| away(r).0).fold(f64::INFINITY, f64::min);
    println!(
        "{{\"mesh\": \"{}\", \"method\": \"{}\", \"flip_deviation\": {}, \"shaky\": {}, \"strokes\": {strokes}, \"cut\": {}, \"mean_min_angle_deg\": {:.1}, \"worst_min_angle_deg\": {:.1}, \"mean_max_angle_deg\": {:.1}, \"share_min_20\": {:.2}, \"share_max_130\": {:.2}, \"share_hausdorff_quarter\": {:.2}, \"share_hausdorff_half\": {:.2}, \"max_hausdorff_over_h\": {:.3}, \"mean_hausdorff_over_h\": {:.3}, \"mean_growth\": {:.1}, \"max_surface_deviation_over_h\": {:.3}, \"mean_own_min_angle_deg\": {:.1}, \"share_keep_own_min\": {:.2}, \"max_hausdorff_over_local_h\": {:.3}, \"share_local_hausdorff_half\": {:.2}, \"max_uncut_over_local_h\": {:.3}, \"share_uncut_half\": {:.2}, \"worst_step_us\": {:.0}, \"step_breaches\": {}, \"share_strokes_step_bound\": {:.2}}}",
        if let Some(f) = &file {
            f.clone()
        } else if on_body {
            format!("body:{n}")
        } else if random_mesh {
            format!("random:{n}")
        } else if planar {
            format!("grid:{n}x{n}")
        } else {
            format!("bell:{n}")
        },
        if paper { "paper" } else { "ours" },
        params.flip_deviation,
        shaky.unwrap_or(0.0),
        rows.len(),
        mean(&|r| away(r).0),
        worst,
        mean(&|r| away(r).1),
        share(&|r| away(r).0 >= 20.0),
        share(&|r| away(r).1 <= 130.0),
        share(&|r| r.hausdorff_over_h.is_some_and(|h| h <= 0.25)),
        share(&|r| r.hausdorff_over_h.is_some_and(|h| h <= 0.5)),
        rows.iter()
            .map(|r| r.hausdorff_over_h.unwrap_or(0.0))
            .fold(0.0, f64::max),
        mean(&|r| r.hausdorff_over_h.unwrap_or(0.0)),
        mean(&|r| r.end_triangles as f64 - r.start_triangles as f64),
        rows.iter()
            .map(|r| r.max_surface_deviation_over_h)
            .fold(0.0, f64::max),
        own.iter().sum::<f64>() / m,
        rows.iter()
            .zip(&own)
            .filter(|(r, own)| r.cut_angles_deg.is_some_and(|(lo, _)| lo >= **own))
            .count() as f64
            / m,
        rows.iter()
            .map(|r| r.hausdorff_over_local_h.unwrap_or(0.0))
            .fold(0.0, f64::max),
        share(&|r| r.hausdorff_over_local_h.is_some_and(|h| h <= 0.5)),
        rows.iter()
            .map(|r| r.uncut_path_over_local_h.unwrap_or(0.0).min(1e9))
            .fold(0.0, f64::max),
        share(&|r| r.uncut_path_over_local_h.is_none_or(|h| h <= 0.5)),
        rows.iter().map(|r| r.step_us_max).fold(0.0, f64::max),
        rows.iter().map(|r| r.step_breaches).sum::<usize>(),
        share(&|r| r.step_breaches == 0),
    );
    Ok(())
}

/// A stroke of a blade across the bell ([-1, 1]²), upright or leaning `lean`
/// degrees across the stroke: a random direction and offset from the
/// centre, waving about its line with a random amplitude (up to an eighth
/// of the bell) and wavelength.
fn wavy_stroke(rng: &mut SplitMix64, lean: f64) -> Vec<(DVec3, DVec3)> {
    let angle = rng.next_f64() * std::f64::consts::TAU;
    let offset = (rng.next_f64() - 0.5) * 1.2;
    let amplitude = rng.next_f64() * 0.25;
    let waves = 0.5 + rng.next_f64() * 2.0;
    let d = DVec2::new(angle.cos(), angle.sin());
    let across = d.perp();
    (0..=150)
        .map(|i| {
            let s = -1.6 + 3.2 * i as f64 / 150.0;
            let p = d * s + across * (offset + amplitude * (waves * s * 3.0).sin());
            // Leaning across the stroke by `lean` degrees from upright.
            let l = across * lean.to_radians().tan() * 1.25;
            (
                DVec3::new(p.x + l.x, p.y + l.y, 2.0),
                DVec3::new(p.x - l.x, p.y - l.y, -0.5),
            )
        })
        .collect()
}

/// Writes `t` to the `--dump` file if stroke `k` is the one asked for.
fn write_dump(dump: &Option<(usize, String)>, k: usize, t: &Trajectory) -> Result<(), String> {
    match dump {
        Some((want, file)) if *want == k => {
            std::fs::write(file, t.to_json()).map_err(|e| format!("cannot write {file}: {e}"))
        }
        _ => Ok(()),
    }
}

/// A bell stroke moved onto the body (`--body`): from a random side `w`
/// (level), the stroke's plane is the body's front seen from there, its
/// [-1, 1]² the body's middle 1.8 × 1.8; each blade is level, along `-w`,
/// from outside the body to 30% of the torso's depth along `w` (through the
/// limbs on that side, and into the near skin of the torso).
fn onto_body(
    rng: &mut SplitMix64,
    mesh: &SurfaceMesh,
    stroke: &[(DVec3, DVec3)],
) -> Vec<(DVec3, DVec3)> {
    let phi = rng.next_f64() * std::f64::consts::TAU;
    let w = DVec3::new(phi.cos(), phi.sin(), 0.0);
    let side = DVec3::Z.cross(w);
    let extent = |near: &dyn Fn(DVec3) -> bool| {
        mesh.vertices()
            .map(|v| mesh.position(v))
            .filter(|p| near(*p))
            .map(|p| p.dot(w))
            .fold((f64::MAX, f64::MIN), |(lo, hi), d| (lo.min(d), hi.max(d)))
    };
    let (_, hi) = extent(&|_| true);
    let (lo_t, hi_t) = extent(&|p| p.truncate().length() < 0.25 && (0.9..1.5).contains(&p.z));
    let reach = hi_t - 0.3 * (hi_t - lo_t);
    stroke
        .iter()
        .map(|(head, _)| {
            let at = side * (0.9 * head.x) + DVec3::Z * (0.9 + 0.9 * head.y);
            (at + w * (hi + 0.3), at + w * reach)
        })
        .collect()
}

/// The corners of `mesh`'s bounding box.
fn bounds(mesh: &SurfaceMesh) -> (DVec3, DVec3) {
    mesh.vertices().map(|v| mesh.position(v)).fold(
        (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

/// A bell stroke moved onto a mesh from a file (`--mesh`), as
/// [`onto_body`] does for the body, with no knowledge of its parts: up is
/// the bounding box's longest axis (a standing character's height, whether
/// the file is z-up or y-up); from a random level side `w`, the stroke's
/// [-1, 1]² covers the middle 0.9 of the box seen from there, and each blade
/// is level, along `-w`, from outside the mesh to 30% of its depth along `w`.
fn onto_mesh(
    rng: &mut SplitMix64,
    mesh: &SurfaceMesh,
    stroke: &[(DVec3, DVec3)],
) -> Vec<(DVec3, DVec3)> {
    let (lo, hi) = bounds(mesh);
    let size = hi - lo;
    let centre = (lo + hi) * 0.5;
    let up = if size.z >= size.x && size.z >= size.y {
        DVec3::Z
    } else if size.y >= size.x {
        DVec3::Y
    } else {
        DVec3::X
    };
    // Two level directions, square to `up`.
    let a = up.any_orthonormal_vector();
    let b = up.cross(a);
    let phi = rng.next_f64() * std::f64::consts::TAU;
    let w = a * phi.cos() + b * phi.sin();
    let side = up.cross(w);
    let depth = |d: DVec3| {
        mesh.vertices()
            .map(|v| (mesh.position(v) - centre).dot(d))
            .fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(x), h.max(x)))
    };
    let (near_lo, near_hi) = depth(w);
    let (side_lo, side_hi) = depth(side);
    let width = 0.45 * (side_hi - side_lo);
    let height = 0.45 * size.dot(up);
    let reach = near_hi - 0.3 * (near_hi - near_lo);
    stroke
        .iter()
        .map(|(head, _)| {
            let at = centre + side * (width * head.x) + up * (height * head.y);
            (
                at + w * (near_hi + 0.3 * (near_hi - near_lo)),
                at + w * reach,
            )
        })
        .collect()
}

/// An unsteady hand's version of `stroke` (`--shaky`): its heads' path
/// sampled every `h`/12, each sample moved by up to `j h` along and across
/// the path (uniformly), the blade kept as it leans.
fn shake(rng: &mut SplitMix64, stroke: &[(DVec3, DVec3)], h: f64, j: f64) -> Vec<(DVec3, DVec3)> {
    let step = h / 12.0;
    let mut out = Vec::new();
    for w in stroke.windows(2) {
        let (a, b) = (w[0].0, w[1].0);
        let lean = w[0].1 - w[0].0;
        let d = (b - a).truncate();
        let along = d.normalize_or_zero();
        let across = along.perp();
        let n = (d.length() / step).ceil().max(1.0) as usize;
        for i in 0..n {
            let (u, v) = (rng.next_f64() - 0.5, rng.next_f64() - 0.5);
            let moved = (along * u + across * v) * (2.0 * j * h);
            let head = a.lerp(b, i as f64 / n as f64) + moved.extend(0.0);
            out.push((head, head + lean));
        }
    }
    if let Some(&last) = stroke.last() {
        out.push(last);
    }
    out
}
