//! What a step of the tissue model costs (issue 31): the model's own step
//! for regions of growing size on one mesh, a tip pressing in its middle,
//! and a whole step (the surface cutter's step, the model kept in step with
//! it, its region moved with the blade, and the model's step) while a blade
//! crosses the bell. One JSON line per case: the region's vertices, the
//! median, the 99th percentile and the largest step, in microseconds.
//!
//! ```text
//! taskset -c 1 cargo run --release --example tissue_cost -- [--bell 224] [--steps 400]
//! ```

use bevy_incision::cut::tissue::{TipContact, Tissue, TissueParams};
use bevy_incision::cut::{Blade, CutParams, ScalpelId, SurfaceCutter};
use bevy_incision::mesh::{SurfaceMesh, VertexId, generate};
use glam::DVec3;
use std::time::Instant;

const DT: f64 = 1.0 / 1000.0;

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn report(case: &str, region: usize, mut us: Vec<f64>) {
    us.sort_by(f64::total_cmp);
    let at = |q: f64| us[((us.len() - 1) as f64 * q).round() as usize];
    println!(
        "{{\"case\": \"{case}\", \"region_vertices\": {region}, \"steps\": {}, \"median_us\": {:.1}, \"p99_us\": {:.1}, \"max_us\": {:.1}}}",
        us.len(),
        at(0.5),
        at(0.99),
        at(1.0)
    );
}

fn nearest(mesh: &SurfaceMesh, p: DVec3) -> VertexId {
    mesh.vertices()
        .min_by(|&a, &b| {
            mesh.position(a)
                .distance(p)
                .total_cmp(&mesh.position(b).distance(p))
        })
        .expect("a vertex")
}

fn main() {
    let n = arg("--bell", 224);
    let steps = arg("--steps", 400);
    let mesh = generate::bell(n);
    let top = nearest(&mesh, DVec3::new(0.0, 0.0, 1.0));
    let (mut tissue, _) = Tissue::new(&mesh, TissueParams::default());
    let h = tissue.mean_edge_length();
    let tip = TipContact {
        tip: mesh.position(top) - DVec3::Z * 0.2 * h,
        toward: DVec3::NEG_Z,
    };
    println!(
        "{{\"mesh\": \"bell:{n}\", \"triangles\": {}, \"h\": {h:.5}}}",
        mesh.face_count()
    );
    for radius in [2.0, 5.0, 10.0, 20.0, 40.0, 60.0] {
        tissue.set_region(&mesh, &[top], radius);
        let region = mesh.vertices().filter(|&v| tissue.in_region(v)).count();
        for _ in 0..20 {
            tissue.step(&mesh, DT, &[tip]);
        }
        let us: Vec<f64> = (0..steps)
            .map(|_| {
                let t = Instant::now();
                tissue.step(&mesh, DT, &[tip]);
                t.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        report(&format!("tissue step, radius {radius} h"), region, us);
    }

    // A whole step: a vertical blade across the bell, the region 5 h̄ round
    // its active node.
    let mut cutter = SurfaceCutter::new(mesh, CutParams::default());
    cutter.take_mirror_changes();
    let (mut tissue, _) = Tissue::new(cutter.mesh(), TissueParams::default());
    let mut us = Vec::new();
    let mut largest = 0;
    let moves = steps.max(100);
    for i in 0..=moves {
        let s = -0.9 + 1.8 * i as f64 / moves as f64;
        let blade = Blade::new(DVec3::new(s, 0.07, 2.0), DVec3::new(s, 0.07, 0.5));
        let t = Instant::now();
        cutter.move_blade_of(ScalpelId(1), blade);
        let changed = cutter.take_mirror_changes();
        let mesh = cutter.mesh();
        tissue.sync(mesh, &changed);
        let active = cutter.active_nodes();
        tissue.set_region(mesh, &active, 5.0);
        let tips: Vec<TipContact> = active
            .iter()
            .map(|&v| TipContact {
                tip: mesh.position(v),
                toward: DVec3::NEG_Z,
            })
            .collect();
        tissue.step(mesh, DT, &tips);
        if !active.is_empty() {
            us.push(t.elapsed().as_secs_f64() * 1e6);
            largest = largest.max(mesh.vertices().filter(|&v| tissue.in_region(v)).count());
        }
    }
    report("whole step (cutter, sync, region 5 h, tissue)", largest, us);
}
