//! Cut quality, path following and step cost on kinds of strokes no test
//! was tuned to (issue 28, item 6), over grids, random meshes, the bell, the
//! fold, Spot and the character-like `body:24`: one table per kind.
//!
//! ```sh
//! cargo run --release --example stroke_kinds -- [--strokes K] [--seed S] [--kinds a,b] [--meshes a,b] [--dump DIR] [--scale mean|local] [--assert]
//! ```
//!
//! `--assert` fails (exit code 1) unless, on every kind and mesh run,
//! every stroke cuts, every point of its path in the mesh is within local
//! h/2 of an incision and no step leaves a triangle outside 5°–170°
//! (issue 28's items 2 and 3), naming each kind and mesh that does not.
//! Not yet in CI: no kind holds it on every seed (smooth and back-and-forth
//! strokes over the grid come nearest: seeds 11–13 pass, 14 has one step
//! past the bound).
//!
//! After the tables of the kinds, one more sums each kind over every mesh
//! (the README's summary; the random meshes, whose own triangles go down
//! to 0.2°, are left out of its angle columns).
//!
//! `--dump DIR` writes every stroke's trajectory, in the mesh's coordinates,
//! to `DIR/KIND_MESH_K.json` (for `replay --events`; the random mesh of
//! stroke K is `random:400:SEED+K`). `--scale local` runs the cutters with
//! every threshold over the local edge length (`ThresholdScale::Local`)
//! instead of h̄.
//!
//! Kinds (each stroke drawn from a seeded generator):
//! - `smooth`: a wavy line across the mesh;
//! - `shaky`: the same, sampled every h̄/12 and each sample moved by up to
//!   J h̄ along and across (J from 0.1 to 0.33): an unsteady hand that often
//!   goes back;
//! - `back-and-forth`: along one line, forward and back three times, a
//!   little farther each time;
//! - `spiral`: a circle or a spiral (inward or outward) about a point;
//! - `push`: the scalpel goes down in the middle of the mesh (a point
//!   scalpel's first sample inside the mesh; a blade pushed in with its tip),
//!   drags a short way and comes out;
//! - `grazing`: a blade that only just reaches the surface (its tip 5% of
//!   the depth in, or at a shallow slant on the bell), along the silhouette;
//! - `several`: two to four scalpels at once, crossing, head-on, converging
//!   on a point, or one following another.
//!
//! Meshes: `grid` (`grid:19x19`) and `random` (`random:400:SEED`, a new one
//! each stroke) are cut in the plane by a point scalpel; `bell` (`bell:22`),
//! `fold` (`fold:48x16`: the blade goes through both legs), `spot` and
//! `body` (`body:24`) by blades, each level and reaching 30% into the mesh
//! from a random side (on the bell and the fold, upright from above). Every
//! step is validated; a stroke that leaves an invalid mesh stops the run
//! (exit status 1).
//!
//! The mesh column gives the mesh's own smallest angle (a random mesh's
//! goes down to a fraction of a degree, so that its cuts rarely keep 20°).
//! Columns, over the strokes that cut: the share keeping 20° and 130° away
//! from the incisions' ends; the smallest angle any cut made; the largest
//! Hausdorff distance between an incision and its path over local h; the
//! share of strokes whose every point in the mesh is within local h/2 of an
//! incision (item 2; `uncut` is the largest such distance); how many steps
//! broke the per-step bound of 5°–170° (item 3) and on how many strokes;
//! and the worst repeatable step: each stroke is played twice more without
//! validation, and a step's time is the smaller of its two (as `worst_step`
//! measures it), in µs.

use bevy_incision::cut::trajectory::{Sample as TrajectorySample, Step, Trajectory};
use bevy_incision::cut::{
    Blade, CutParams, DelaunayCutter, ReplayStats, ScalpelId, SurfaceCutter, ThresholdScale,
    replay, replay_blade,
};
use bevy_incision::mesh::generate::{SplitMix64, from_spec};
use bevy_incision::mesh::{SurfaceMesh, io, metrics};
use glam::{DVec2, DVec3};
use std::f64::consts::TAU;
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: stroke_kinds [--strokes K] [--seed S] [--kinds smooth,shaky,back-and-forth,spiral,push,grazing,several] [--meshes grid,random,bell,fold,spot,body] [--dump DIR] [--scale mean|local] [--assert]";

/// `--scale`: the length the cutters' thresholds are fractions of (h̄ by
/// default).
static SCALE: std::sync::OnceLock<ThresholdScale> = std::sync::OnceLock::new();

const KINDS: [&str; 7] = [
    "smooth",
    "shaky",
    "back-and-forth",
    "spiral",
    "push",
    "grazing",
    "several",
];
const MESHES: [&str; 6] = ["grid", "random", "bell", "fold", "spot", "body"];

/// One sample of a stroke in the stroke plane's [-1, 1]², with how deep the
/// blade reaches (1: its full reach; 0: just outside the surface).
type Sample = (DVec2, f64);

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("stroke_kinds: {e}\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn list(value: &str, known: &[&'static str]) -> Result<Vec<&'static str>, String> {
    value
        .split(',')
        .map(|k| {
            known.iter().find(|&&x| x == k).copied().ok_or(format!(
                "unknown `{k}`; expected one of {}",
                known.join(", ")
            ))
        })
        .collect()
}

fn run() -> Result<bool, String> {
    let (mut strokes, mut seed) = (8usize, 7u64);
    let (mut kinds, mut meshes) = (KINDS.to_vec(), MESHES.to_vec());
    let mut dump: Option<String> = None;
    let mut assert = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--assert" {
            assert = true;
            continue;
        }
        let v = args.next().ok_or(format!("{a} needs a value"))?;
        match a.as_str() {
            "--strokes" => strokes = v.parse().map_err(|e| format!("--strokes: {e}"))?,
            "--seed" => seed = v.parse().map_err(|e| format!("--seed: {e}"))?,
            "--kinds" => kinds = list(&v, &KINDS)?,
            "--meshes" => meshes = list(&v, &MESHES)?,
            "--dump" => dump = Some(v),
            "--scale" => {
                let scale = match v.as_str() {
                    "mean" => ThresholdScale::MeanEdgeLength,
                    "local" => ThresholdScale::Local,
                    _ => return Err(format!("--scale {v}: expected mean or local")),
                };
                SCALE.set(scale).map_err(|_| "--scale given twice")?;
            }
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    if strokes == 0 {
        return Err("--strokes must be at least 1".into());
    }
    let mut ok = true;
    let mut summary = Vec::new();
    // One row per kind over every mesh run (the README's summary): the
    // random meshes' own triangles go down to 0.2°, so they are left out of
    // the angle columns.
    let mut totals: Vec<String> = Vec::new();
    for kind in &kinds {
        println!("\n### `{kind}`\n");
        println!(
            "| mesh | strokes cut | 20°/130° away from ends | smallest angle | Hausdorff / local h | within h/2 (uncut) | steps past 5°–170° (strokes) | worst step |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        let mut all = Totals::default();
        for mesh in &meshes {
            let mut rng = SplitMix64(seed ^ hash(kind) ^ hash(mesh).rotate_left(17));
            let mut rows: Vec<(ReplayStats, f64)> = Vec::new();
            for k in 0..strokes {
                let file = dump.as_ref().map(|d| format!("{d}/{kind}_{mesh}_{k}.json"));
                let (s, worst) =
                    one_stroke(kind, mesh, &mut rng, seed.wrapping_add(k as u64), file)?;
                if let Some(reason) = &s.invalid_reason {
                    eprintln!("stroke_kinds: {kind} on {mesh}, stroke {k}: invalid mesh: {reason}");
                    ok = false;
                }
                rows.push((s, worst));
            }
            let cut: Vec<&(ReplayStats, f64)> = rows
                .iter()
                .filter(|(s, _)| s.cut_angles_deg.is_some())
                .collect();
            let m = cut.len().max(1) as f64;
            let share = |f: &dyn Fn(&ReplayStats) -> bool| {
                cut.iter().filter(|(s, _)| f(s)).count() as f64 / m
            };
            let keep = share(&|s| {
                s.cut_angles_away_deg
                    .is_none_or(|(lo, hi)| lo >= 20.0 && hi <= 130.0)
            });
            let smallest = cut
                .iter()
                .filter_map(|(s, _)| s.cut_angles_deg.map(|a| a.0))
                .fold(f64::INFINITY, f64::min);
            let hausdorff = cut
                .iter()
                .filter_map(|(s, _)| s.hausdorff_over_local_h)
                .fold(0.0, f64::max);
            let within = share(&|s| s.uncut_path_over_local_h.is_none_or(|u| u <= 0.5));
            let uncut = cut
                .iter()
                .filter_map(|(s, _)| s.uncut_path_over_local_h)
                .fold(0.0, f64::max);
            let breaches: usize = rows.iter().map(|(s, _)| s.step_breaches).sum();
            if assert && (cut.len() < rows.len() || within < 1.0 || breaches > 0) {
                // Issue 28's items 2 and 3 on this kind and mesh: every
                // stroke cuts, its path within local h/2 of an incision, no
                // step past 5°–170°.
                eprintln!(
                    "stroke_kinds: {kind} on {mesh}: {} of {} strokes cut, {:.0}% within h/2, {breaches} steps past 5°–170°",
                    cut.len(),
                    rows.len(),
                    100.0 * within
                );
                ok = false;
            }
            let breaching = rows.iter().filter(|(s, _)| s.step_breaches > 0).count();
            let worst = rows.iter().map(|r| r.1).fold(0.0, f64::max);
            all.add(mesh, &rows, breaches, breaching, worst);
            let own = metrics::smallest_angle_deg(&mesh_of(mesh, seed)?);
            let smallest_text = if cut.is_empty() {
                "–".to_string()
            } else {
                format!("{smallest:.2}°")
            };
            let uncut_text = if uncut.is_finite() {
                format!("{uncut:.2}")
            } else {
                "no cut".to_string()
            };
            let pct = |x: f64| {
                if cut.is_empty() {
                    "–".to_string()
                } else {
                    format!("{:.0}%", 100.0 * x)
                }
            };
            println!(
                "| {mesh} ({own:.1}°) | {}/{} | {} | {smallest_text} | {:.2} | {} ({uncut_text}) | {breaches} ({breaching}) | {:.0} µs |",
                cut.len(),
                rows.len(),
                pct(keep),
                hausdorff,
                pct(within),
                worst
            );
            summary.push(format!(
                "{{\"kind\": \"{kind}\", \"mesh\": \"{mesh}\", \"strokes\": {}, \"cut\": {}, \"share_keep_20_130\": {keep:.2}, \"min_angle_deg\": {smallest:.3}, \"max_hausdorff_over_local_h\": {hausdorff:.3}, \"share_within_half\": {within:.2}, \"max_uncut_over_local_h\": {:.3}, \"step_breaches\": {breaches}, \"strokes_breaching\": {breaching}, \"worst_repeatable_step_us\": {worst:.0}}}",
                rows.len(),
                cut.len(),
                uncut.min(1e9)
            ));
        }
        totals.push(all.row(kind));
    }
    println!("\n### All meshes\n");
    println!(
        "| kind | strokes cut | 20°/130° away from ends (but random) | smallest angle (but random) | within h/2 | steps past 5°–170° (strokes) | worst step |"
    );
    println!("|---|---|---|---|---|---|---|");
    for row in totals {
        println!("{row}");
    }
    println!();
    for s in summary {
        eprintln!("{s}");
    }
    Ok(ok)
}

fn hash(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

/// The mesh `name` (a random mesh seeded by `seed`).
fn mesh_of(name: &str, seed: u64) -> Result<SurfaceMesh, String> {
    match name {
        "grid" => from_spec("grid:19x19").map_err(|e| e.to_string()),
        "random" => from_spec(&format!("random:400:{seed}")).map_err(|e| e.to_string()),
        "bell" => from_spec("bell:22").map_err(|e| e.to_string()),
        "fold" => from_spec("fold:48x16").map_err(|e| e.to_string()),
        "body" => from_spec("body:24").map_err(|e| e.to_string()),
        // Found as Bevy finds its assets (BEVY_ASSET_ROOT, the crate under
        // `cargo run`, else beside the executable).
        _ => io::load(
            bevy::asset::io::file::FileAssetReader::get_base_path()
                .join("assets/spot/spot_triangulated.obj"),
        )
        .map_err(|e| format!("{e} (set BEVY_ASSET_ROOT to the folder that holds assets/)")),
    }
}

/// Plays one stroke of `kind` on `mesh`, validated, and twice more for the
/// worst repeatable step (µs).
fn one_stroke(
    kind: &str,
    name: &str,
    rng: &mut SplitMix64,
    seed: u64,
    dump: Option<String>,
) -> Result<(ReplayStats, f64), String> {
    let write = |t: &Trajectory| -> Result<(), String> {
        match &dump {
            Some(f) => std::fs::write(f, t.to_json()).map_err(|e| format!("cannot write {f}: {e}")),
            None => Ok(()),
        }
    };
    let mesh = mesh_of(name, seed)?;
    let h = metrics::mean_edge_length(&mesh);
    let planar = mesh.is_planar();
    let place = Placement::new(&mesh, name, rng);
    // h̄ in the stroke plane's units.
    let h_plane = h / place.scale;
    let scalpels = strokes_of(kind, rng, h_plane, !planar);
    let params = CutParams {
        scale: SCALE.get().copied().unwrap_or_default(),
        ..CutParams::default()
    };
    if planar {
        let to_mesh = |p: DVec2| place.plane_point(p);
        let t = Trajectory::several_points(
            scalpels
                .iter()
                .map(|s| vec![s.iter().map(|&(p, _)| to_mesh(p)).collect()])
                .collect(),
        );
        write(&t)?;
        let mut c = DelaunayCutter::new(mesh.clone(), params);
        let stats = replay(&mut c, &t, true, |_, _| {});
        let times: Vec<Vec<f64>> = (0..2)
            .map(|_| {
                let mut c = DelaunayCutter::new(mesh.clone(), params);
                timed(&t, |id, s| match s {
                    Step::Move(TrajectorySample::Point(p)) => {
                        c.move_scalpel_of(id, p);
                    }
                    Step::Move(_) => {}
                    Step::Lift => {
                        c.lift_scalpel(id);
                    }
                })
            })
            .collect();
        Ok((stats, repeatable(&times)))
    } else {
        let t = Trajectory::several_blades(
            scalpels
                .iter()
                .map(|s| vec![s.iter().map(|&(p, d)| place.blade(p, d)).collect()])
                .collect(),
        );
        write(&t)?;
        let mut c = SurfaceCutter::new(mesh.clone(), params);
        let stats = replay_blade(&mut c, &t, true, |_, _| {});
        let times: Vec<Vec<f64>> = (0..2)
            .map(|_| {
                let mut c = SurfaceCutter::new(mesh.clone(), params);
                timed(&t, |id, s| match s {
                    Step::Move(TrajectorySample::Segment { head, tail }) => {
                        c.move_blade_of(id, Blade::new(head, tail));
                    }
                    Step::Move(_) => {}
                    Step::Lift => {
                        c.lift_scalpel(id);
                    }
                })
            })
            .collect();
        Ok((stats, repeatable(&times)))
    }
}

/// The largest over the steps of the smaller of a step's two times.
fn repeatable(times: &[Vec<f64>]) -> f64 {
    times[0]
        .iter()
        .zip(&times[1])
        .map(|(a, b)| a.min(*b))
        .fold(0.0, f64::max)
}

/// Times every step of `t` (a move or a lift of one scalpel), in µs.
fn timed(t: &Trajectory, mut step: impl FnMut(ScalpelId, Step)) -> Vec<f64> {
    let mut out = Vec::new();
    for frame in t.frames() {
        for (i, s) in frame {
            let t0 = Instant::now();
            step(ScalpelId(i as u64), s);
            out.push(t0.elapsed().as_secs_f64() * 1e6);
        }
    }
    out
}

/// Where the stroke plane's [-1, 1]² lies on a mesh, and how a blade is held
/// there.
struct Placement {
    /// The plane's centre, its two axes (each of half-length `scale`).
    centre: DVec3,
    across: DVec3,
    up: DVec3,
    scale: f64,
    /// The direction the blade points (from its head to its tip), and where
    /// along it the head and the full reach are.
    into: DVec3,
    head_at: f64,
    reach_at: f64,
    /// Where along `into` the surface is first met (for grazing and push).
    surface_at: f64,
}

impl Placement {
    fn new(mesh: &SurfaceMesh, name: &str, rng: &mut SplitMix64) -> Self {
        let (lo, hi) = bounds(mesh);
        let centre = (lo + hi) * 0.5;
        let size = hi - lo;
        match name {
            "grid" | "random" => Self {
                centre,
                across: DVec3::X,
                up: DVec3::Y,
                scale: size.x.max(size.y) * 0.5,
                into: -DVec3::Z,
                head_at: 0.0,
                reach_at: 0.0,
                surface_at: 0.0,
            },
            "bell" | "fold" => Self {
                // From above, upright, through everything.
                centre: DVec3::new(centre.x, centre.y, 0.0),
                across: DVec3::X,
                up: DVec3::Y,
                scale: size.x.max(size.y) * 0.5,
                into: -DVec3::Z,
                head_at: -(hi.z + 1.0),
                reach_at: -(lo.z - 0.5),
                surface_at: -hi.z,
            },
            _ => {
                // From a random side, level, 30% of the depth in (on the
                // body, of the torso's depth: its arms span much more).
                let phi = rng.next_f64() * TAU;
                let w = DVec3::new(phi.cos(), phi.sin(), 0.0);
                let along = |near: &dyn Fn(DVec3) -> bool| {
                    mesh.vertices()
                        .map(|v| mesh.position(v))
                        .filter(|p| near(*p))
                        .map(|p| p.dot(w))
                        .fold((f64::MAX, f64::MIN), |(a, b), d| (a.min(d), b.max(d)))
                };
                let (_, far) = along(&|_| true);
                let (lo_w, hi_w) = if name == "body" {
                    along(&|p| p.truncate().length() < 0.25 && (0.9..1.5).contains(&p.z))
                } else {
                    along(&|_| true)
                };
                let up = DVec3::Z;
                let across = up.cross(w);
                let c = centre - w * centre.dot(w);
                Self {
                    centre: c,
                    across,
                    up,
                    scale: size.z.max(size.x.max(size.y)) * 0.5,
                    into: -w,
                    head_at: -(far + 0.3 * size.length()),
                    reach_at: -(hi_w - 0.3 * (hi_w - lo_w)),
                    surface_at: -hi_w,
                }
            }
        }
    }

    fn plane_point(&self, p: DVec2) -> DVec2 {
        (self.centre + (self.across * p.x + self.up * p.y) * self.scale).truncate()
    }

    /// The blade at `p` reaching `depth` of its full reach (0: to the
    /// surface's near side, below 0: short of it).
    fn blade(&self, p: DVec2, depth: f64) -> (DVec3, DVec3) {
        let at = self.centre + (self.across * p.x + self.up * p.y) * self.scale;
        let tip = self.surface_at + (self.reach_at - self.surface_at) * depth;
        (at + self.into * self.head_at, at + self.into * tip)
    }
}

fn bounds(mesh: &SurfaceMesh) -> (DVec3, DVec3) {
    mesh.vertices().map(|v| mesh.position(v)).fold(
        (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

/// The strokes of one trial of `kind`, one per scalpel, in the stroke
/// plane's [-1, 1]² (`h`: h̄ there); `blade` when blades cut.
fn strokes_of(kind: &str, rng: &mut SplitMix64, h: f64, blade: bool) -> Vec<Vec<Sample>> {
    let step = h / 4.0;
    let mut f = || rng.next_f64();
    let line = |a: DVec2, b: DVec2, step: f64| -> Vec<Sample> {
        let n = ((b - a).length() / step).ceil().max(1.0) as usize;
        (0..=n)
            .map(|i| (a.lerp(b, i as f64 / n as f64), 1.0))
            .collect()
    };
    let dir = |t: f64| DVec2::new((t * TAU).cos(), (t * TAU).sin());
    match kind {
        "smooth" | "shaky" => {
            let (d, off, amp, waves) = (dir(f()), (f() - 0.5) * 1.2, f() * 0.25, 0.5 + 2.0 * f());
            let n = (3.2 / step).ceil() as usize;
            let mut s: Vec<Sample> = (0..=n)
                .map(|i| {
                    let t = -1.6 + 3.2 * i as f64 / n as f64;
                    (
                        d * t + d.perp() * (off + amp * (waves * t * 3.0).sin()),
                        1.0,
                    )
                })
                .collect();
            if kind == "shaky" {
                let j = 0.1 + (1.0 / 3.0 - 0.1) * f();
                let fine = h / 12.0;
                let mut out = Vec::new();
                for w in s.windows(2) {
                    let (a, b) = (w[0].0, w[1].0);
                    let k = ((b - a).length() / fine).ceil().max(1.0) as usize;
                    let along = (b - a).normalize_or_zero();
                    for i in 0..k {
                        let moved =
                            (along * (f() - 0.5) + along.perp() * (f() - 0.5)) * (2.0 * j * h);
                        out.push((a.lerp(b, i as f64 / k as f64) + moved, 1.0));
                    }
                }
                s = out;
            }
            vec![s]
        }
        "back-and-forth" => {
            let (d, c) = (dir(f()), DVec2::new(f() - 0.5, f() - 0.5));
            let start = c - d * 1.6;
            let mut s = Vec::new();
            let mut reach = 1.6 + 0.3;
            for _ in 0..3 {
                s.extend(line(start, c + d * (reach - 1.6), step));
                s.extend(line(c + d * (reach - 1.6), c - d * 0.2, step));
                reach += 0.25;
            }
            s.extend(line(c - d * 0.2, c + d * 1.7, step));
            vec![s]
        }
        "spiral" => {
            let c = DVec2::new(f() - 0.5, f() - 0.5) * 0.6;
            let (r0, r1) = match (f() * 3.0) as u32 {
                0 => (0.5, 0.5),
                1 => (0.1, 0.7),
                _ => (0.7, 0.1),
            };
            let turns = 1.0 + f();
            let start = -0.25 * TAU;
            // From outside the mesh in, round, and out again (a straight
            // lead-in from the border of the plane).
            let mut s = line(c + dir(start / TAU) * 1.7, c + dir(start / TAU) * r0, step);
            let n = ((turns * TAU * r0.max(r1)) / step).ceil() as usize;
            s.extend((0..=n).map(|i| {
                let t = i as f64 / n as f64;
                let r = r0 + (r1 - r0) * t;
                (c + dir(start / TAU + turns * t) * r, 1.0)
            }));
            let end = s.last().map(|x| x.0).unwrap_or(c);
            s.extend(line(end, end + (end - c).normalize_or_zero() * 2.0, step));
            vec![s]
        }
        "push" => {
            let p = DVec2::new(f() - 0.5, f() - 0.5) * 0.8;
            let d = dir(f());
            let len = 0.2 + 0.4 * f();
            let mut s: Vec<Sample> = Vec::new();
            if blade {
                // Down through the surface, along, and out.
                s.extend((0..=8).map(|i| (p, -0.2 + 1.2 * i as f64 / 8.0)));
            }
            s.extend(line(p, p + d * len, step));
            if blade {
                let q = p + d * len;
                s.extend((0..=8).map(|i| (q, 1.0 - 1.2 * i as f64 / 8.0)));
            }
            vec![s]
        }
        "grazing" => {
            let (d, off) = (dir(f()), (f() - 0.5) * 1.2);
            let depth = 0.05 + 0.1 * f();
            let n = (3.2 / step).ceil() as usize;
            let s = (0..=n)
                .map(|i| {
                    let t = -1.6 + 3.2 * i as f64 / n as f64;
                    // Only `depth` of the way in (a point scalpel in the
                    // plane: along the mesh's edge).
                    let p = d * t + d.perp() * off;
                    if blade {
                        (p, depth)
                    } else {
                        (d * t + d.perp() * (0.98 + 0.04 * (t * 5.0).sin()), 1.0)
                    }
                })
                .collect();
            vec![s]
        }
        _ => {
            let k = 2 + (f() * 3.0) as usize;
            let pattern = (f() * 4.0) as u32;
            let c = DVec2::new(f() - 0.5, f() - 0.5) * 0.5;
            let d0 = f();
            (0..k)
                .map(|i| match pattern {
                    // Crossing: lines through a common point at spread angles.
                    0 => {
                        let d = dir(d0 + i as f64 / (2 * k) as f64);
                        line(c - d * 1.7, c + d * 1.7, step)
                    }
                    // Head-on, in pairs along one line.
                    1 => {
                        let d = dir(d0 + (i / 2) as f64 * 0.17);
                        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                        line(c - d * 1.7 * s, c + d * 0.05 * s, step)
                    }
                    // Converging on `c` from all round.
                    2 => {
                        let d = dir(d0 + i as f64 / k as f64);
                        line(c + d * 1.7, c, step)
                    }
                    // Following one another along one line, 12 samples apart.
                    _ => {
                        let d = dir(d0);
                        let mut s = vec![(c - d * 1.8, 1.0); 12 * i];
                        s.extend(line(c - d * 1.8, c + d * 1.7, step));
                        s
                    }
                })
                .collect()
        }
    }
}

/// The strokes of one kind over every mesh.
#[derive(Default)]
struct Totals {
    strokes: usize,
    cut: usize,
    /// Cut strokes on meshes other than the random ones, and how many of
    /// them keep 20° and 130° away from the ends.
    judged: usize,
    kept: usize,
    smallest: Option<f64>,
    within: usize,
    breaches: usize,
    breaching: usize,
    worst_us: f64,
}

impl Totals {
    fn add(
        &mut self,
        mesh: &str,
        rows: &[(ReplayStats, f64)],
        breaches: usize,
        breaching: usize,
        worst: f64,
    ) {
        self.strokes += rows.len();
        for (s, _) in rows.iter().filter(|(s, _)| s.cut_angles_deg.is_some()) {
            self.cut += 1;
            if s.uncut_path_over_local_h.is_none_or(|u| u <= 0.5) {
                self.within += 1;
            }
            if mesh != "random" {
                self.judged += 1;
                if s.cut_angles_away_deg
                    .is_none_or(|(lo, hi)| lo >= 20.0 && hi <= 130.0)
                {
                    self.kept += 1;
                }
                let lo = s.cut_angles_deg.map_or(f64::INFINITY, |a| a.0);
                self.smallest = Some(self.smallest.map_or(lo, |m: f64| m.min(lo)));
            }
        }
        self.breaches += breaches;
        self.breaching += breaching;
        self.worst_us = self.worst_us.max(worst);
    }

    fn row(&self, kind: &str) -> String {
        let pct = |n: usize, of: usize| {
            if of == 0 {
                "–".to_string()
            } else {
                format!("{:.0}%", 100.0 * n as f64 / of as f64)
            }
        };
        let smallest = self
            .smallest
            .map_or("–".to_string(), |m| format!("{m:.2}°"));
        format!(
            "| {kind} | {}/{} | {} | {smallest} | {} | {} ({}) | {:.0} µs |",
            self.cut,
            self.strokes,
            pct(self.kept, self.judged),
            pct(self.within, self.cut),
            self.breaches,
            self.breaching,
            self.worst_us
        )
    }
}
