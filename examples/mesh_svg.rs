//! Writes an SVG picture of a mesh: a generator spec or a mesh file.
//!
//! ```text
//! cargo run --example mesh_svg -- grid:5x5 out.svg
//! cargo run --example mesh_svg -- bell:14 bell.svg --view oblique --shade
//! cargo run --example mesh_svg -- assets/spot/spot_triangulated.obj spot.svg --view front
//! ```
//!
//! Boundary edges are drawn heavier; `--shade` colours each triangle by its
//! smallest angle (red at 0°, white at 60°). `--view` is `top` (x, y; the
//! default), `side` (x, z), `front` (y, z) or `oblique`. Prints the mesh's
//! counts and angles as one JSON line. Exit status 2 on bad arguments or input.

use bevy_incision::mesh::io::load_or_generate;
use bevy_incision::mesh::metrics;
use bevy_incision::mesh::svg::{Projection, SvgOptions, to_svg};
use std::process::ExitCode;

const USAGE: &str = "usage: mesh_svg MESH OUT.svg [--view top|side|front|oblique] [--shade]
  MESH is grid:NxM, bell:N, random:N:SEED, fold:NxM, ring:K, saddle:K, body:N, or an .obj/.gltf/.glb file";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("mesh_svg: {msg}\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &[String]) -> Result<(), String> {
    let mut positional = Vec::new();
    let mut options = SvgOptions::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--shade" => options.shade_by_min_angle = true,
            "--view" => {
                options.projection = match it.next().map(String::as_str) {
                    Some("top") => Projection::Top,
                    Some("side") => Projection::Side,
                    Some("front") => Projection::Front,
                    Some("oblique") => Projection::Oblique {
                        azimuth: 0.6,
                        elevation: 0.5,
                    },
                    other => return Err(format!("unknown view {other:?}")),
                }
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            _ => positional.push(a.clone()),
        }
    }
    let [mesh_arg, out] = positional.as_slice() else {
        return Err("expected MESH and OUT.svg".into());
    };
    let mesh = load_or_generate(mesh_arg).map_err(|e| e.to_string())?;
    let q = metrics::quality(&mesh);
    options.caption = Some(format!(
        "{mesh_arg}: {} triangles, angles {:.1}°–{:.1}°",
        q.triangles, q.min_angle_deg, q.max_angle_deg
    ));
    std::fs::write(out, to_svg(&mesh, &options)).map_err(|e| format!("cannot write {out}: {e}"))?;
    println!(
        "{{\"mesh\": \"{}\", \"svg\": \"{}\", \"triangles\": {}, \"vertices\": {}, \"min_angle_deg\": {:.3}, \"max_angle_deg\": {:.3}, \"mean_edge_length\": {:.6}}}",
        mesh_arg.replace('"', "\\\""),
        out.replace('"', "\\\""),
        q.triangles,
        q.vertices,
        q.min_angle_deg,
        q.max_angle_deg,
        q.mean_edge_length
    );
    Ok(())
}
