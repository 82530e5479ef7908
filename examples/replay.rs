//! Replays a recorded scalpel trajectory through a cutter and prints what it
//! did as one JSON line.
//!
//! ```text
//! cargo run --release --example replay -- --mesh grid:5x5 --trajectory docs/trajectories/fig5_16.json --cutter delaunay
//! cargo run --release --example replay -- --mesh grid:5x5 --trajectory T.json --cutter subdivision --svg cut.svg
//! ```
//!
//! `--mesh` is a generator spec (`grid:5x5`, `bell:14`, `random:500:7`, …) or
//! an `.obj`/`.gltf`/`.glb` file; `--trajectory` a trajectory file
//! (`{"kind": "point", "strokes": [[[x, y], ...], ...]}` for a point scalpel
//! on a planar mesh, `{"kind": "segment", "strokes": [[[hx, hy, hz, tx, ty,
//! tz], ...], ...]}` for a blade, head then tip, on any surface, cut by the
//! surface cutter); `--eps-edge` the
//! node-removal threshold as a fraction of h̄ (default 1/3); `--scale local`
//! measures every threshold against the local edge length instead of h̄
//! (`ThresholdScale::Local`, for meshes of varying size); `--svg` writes a
//! picture of the cut mesh with the scalpel path dotted over it; `--events`
//! prints each step's events (the `StepReport`) to stderr, one line a step,
//! with the smallest and largest angle of the whole mesh after it.
//!
//! Prints `{"mesh", "cutter", "start_triangles", "end_triangles",
//! "min_angle_deg", "max_angle_deg", "hausdorff_over_h",
//! "max_surface_deviation_over_h", "steps", "valid", "step_us_median",
//! "step_us_max"}`: `hausdorff_over_h` is the Hausdorff distance between the
//! realized incision and the scalpel path inside the mesh over h̄,
//! `max_surface_deviation_over_h` how far the cut mesh strays from the mesh
//! before cutting over h̄, `valid` whether `validate()` held after every
//! step. Exit
//! status 0 when it ran, 2 on bad arguments or input.

use bevy_incision::cut::trajectory::{ScalpelKind, Trajectory};
use bevy_incision::cut::{
    BladeCutter, CutParams, Cutter, DelaunayCutter, SubdivisionCutter, SurfaceCutter,
    ThresholdScale, replay, replay_blade,
};
use bevy_incision::mesh::io::load_or_generate_repaired;
use bevy_incision::mesh::metrics;
use bevy_incision::mesh::svg::{Overlay, SvgOptions, to_svg};
use std::process::ExitCode;

const USAGE: &str = "usage: replay --mesh MESH --trajectory FILE --cutter delaunay|subdivision [--eps-edge F] [--scale mean|local] [--svg OUT] [--events]";

struct Args {
    mesh: String,
    trajectory: String,
    cutter: String,
    eps_edge: f64,
    scale: ThresholdScale,
    svg: Option<String>,
    events: bool,
}

fn parse() -> Result<Args, String> {
    let mut mesh = None;
    let mut trajectory = None;
    let mut cutter = None;
    let mut eps_edge = CutParams::default().eps_edge;
    let mut svg = None;
    let mut scale = CutParams::default().scale;
    let mut events = false;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--mesh" => mesh = Some(value()?),
            "--trajectory" => trajectory = Some(value()?),
            "--cutter" => cutter = Some(value()?),
            "--eps-edge" => {
                let v = value()?;
                eps_edge = v
                    .parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite() && *x >= 0.0)
                    .ok_or(format!(
                        "--eps-edge {v}: expected a non-negative number (a fraction of h̄)"
                    ))?
            }
            "--scale" => scale = scale_of(&value()?)?,
            "--svg" => svg = Some(value()?),
            "--events" => events = true,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let cutter = cutter.ok_or("--cutter is required")?;
    if cutter != "delaunay" && cutter != "subdivision" {
        return Err(format!(
            "--cutter {cutter}: expected delaunay or subdivision"
        ));
    }
    Ok(Args {
        mesh: mesh.ok_or("--mesh is required")?,
        trajectory: trajectory.ok_or("--trajectory is required")?,
        cutter,
        eps_edge,
        scale,
        svg,
        events,
    })
}

/// `--scale`: the length the thresholds are fractions of.
fn scale_of(v: &str) -> Result<ThresholdScale, String> {
    match v {
        "mean" => Ok(ThresholdScale::MeanEdgeLength),
        "local" => Ok(ThresholdScale::Local),
        _ => Err(format!(
            "--scale {v}: expected mean (h̄) or local (the local edge length)"
        )),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("replay: {e}\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let args = parse()?;
    let (mesh, repaired) =
        load_or_generate_repaired(&args.mesh).map_err(|e| format!("{}: {e}", args.mesh))?;
    if let Some(report) = repaired {
        eprintln!("replay: {} repaired before cutting: {report}", args.mesh);
    }
    let traj =
        Trajectory::load(&args.trajectory).map_err(|e| format!("{}: {e}", args.trajectory))?;
    let params = CutParams {
        scale: args.scale,
        ..CutParams::with_eps_edge(args.eps_edge)
    };
    let (stats, cut) = if traj.kind == ScalpelKind::Segment {
        let mut cutter: Box<dyn BladeCutter> = match args.cutter.as_str() {
            "delaunay" => Box::new(SurfaceCutter::new(mesh, params)),
            _ => Box::new(SubdivisionCutter::new(mesh)),
        };
        let mut k = 0;
        let stats = replay_blade(cutter.as_mut(), &traj, true, |c, r| {
            if args.events {
                let q = metrics::quality(c.mesh());
                eprintln!(
                    "step {k}: {:?} active {:?} angles {:.2}°..{:.2}°",
                    r.events, r.active, q.min_angle_deg, q.max_angle_deg
                );
            }
            k += 1;
        });
        (stats, cutter.mesh().clone())
    } else {
        if !mesh.is_planar() {
            return Err(format!(
                "{}: a point trajectory drives the planar cutter, which needs a mesh in the plane z = 0; give a segment (blade) trajectory for a surface",
                args.mesh
            ));
        }
        let mut cutter: Box<dyn Cutter> = match args.cutter.as_str() {
            "delaunay" => Box::new(DelaunayCutter::new(mesh, params)),
            _ => Box::new(SubdivisionCutter::new(mesh)),
        };
        let mut k = 0;
        let stats = replay(cutter.as_mut(), &traj, true, |c, r| {
            if args.events {
                let q = metrics::quality(c.mesh());
                eprintln!(
                    "step {k}: {:?} active {:?} angles {:.2}°..{:.2}°",
                    r.events, r.active, q.min_angle_deg, q.max_angle_deg
                );
            }
            k += 1;
        });
        (stats, cutter.mesh().clone())
    };
    if let Some(out) = &args.svg {
        let overlays = traj
            .polylines()
            .into_iter()
            .map(Overlay::scalpel_path)
            .collect();
        let svg = to_svg(
            &cut,
            &SvgOptions {
                overlays,
                shade_by_min_angle: true,
                caption: Some(format!(
                    "{} {}: {} → {} triangles, smallest angle {:.1}°",
                    args.mesh,
                    args.cutter,
                    stats.start_triangles,
                    stats.end_triangles,
                    stats.min_angle_deg
                )),
                ..Default::default()
            },
        );
        std::fs::write(out, svg).map_err(|e| format!("cannot write {out}: {e}"))?;
    }
    if let Some(reason) = &stats.invalid_reason {
        eprintln!("replay: the mesh failed validation: {reason}");
    }
    println!(
        "{{\"mesh\": {}, \"cutter\": \"{}\", {}}}",
        serde_json::to_string(&args.mesh).unwrap_or_default(),
        args.cutter,
        stats.json_fields()
    );
    Ok(())
}
