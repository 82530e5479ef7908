//! What one frame of the plugin costs while a scalpel cuts, over many
//! frames: the reporting companion of `benches/plugin_frame.rs`, on the same
//! set-ups (`benches/common/frames.rs`), printing the mean, the median, the
//! 99th percentile and the largest frame as one JSON line. Criterion's means
//! over ten samples of a few hundred frames move with where along the cut the
//! samples fall; this runs the cut again and again (a new one when the blade
//! reaches the far side, not timed) for as many frames as asked.
//!
//! ```text
//! cargo run --release --example frame_cost -- --bell 22 [--game] [--no-walls] [--frames 20000]
//! cargo run --release --example frame_cost -- --skinned [--frames 2000]
//! ```
//!
//! `--bell N` cuts `bell(N)` (22, 224 and 707 are the benchmark's 968,
//! 100,352 and 999,698 triangles); `--game` gives it a game mesh's
//! attributes (tangents, colours, a second UV set, joints and weights, a
//! custom float); `--skinned` cuts the skinned tube of 99,840 triangles
//! whose elbow swings every frame; `--no-walls` turns the wound walls off
//! (`CuttableSurface::walls`; on, the sides are parted by 0.15 h̄ and the
//! walls drawn). For a figure to compare with another
//! commit, run both builds one after the other, several times, pinned to one
//! core (`taskset -c 1`).

use bevy_incision::mesh::generate::bell;
use frames::{Cut, SkinnedCut};
use std::time::{Duration, Instant};

#[path = "../tests/common/tube.rs"]
#[allow(dead_code)]
mod tube;

#[path = "../benches/common/frames.rs"]
mod frames;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .map(|v| {
                v.parse::<usize>().unwrap_or_else(|_| {
                    eprintln!("{name} takes a whole number, not {v}");
                    std::process::exit(2)
                })
            })
    };
    let flag = |name: &str| args.iter().any(|a| a == name);
    if flag("--help") || flag("-h") {
        println!("frame_cost [--bell N] [--game] [--no-walls] [--skinned] [--frames N]");
        return;
    }
    let skinned = flag("--skinned");
    let game = flag("--game");
    let walls = !flag("--no-walls");
    let n = value("--bell").unwrap_or(22);
    let frames = value("--frames").unwrap_or(if skinned { 2_000 } else { 20_000 });
    let mut times: Vec<Duration> = Vec::with_capacity(frames);
    let (case, triangles) = if skinned {
        let mut cut: Option<SkinnedCut> = None;
        for _ in 0..frames {
            let c = match &mut cut {
                Some(c) if c.x + c.step < 3.6 => c,
                _ => cut.insert(SkinnedCut::new(312, 160)),
            };
            let t0 = Instant::now();
            c.advance();
            times.push(t0.elapsed());
        }
        ("plugin frame, skinned tube, joints moving", 2 * 312 * 160)
    } else {
        let mut cut: Option<Cut> = None;
        for _ in 0..frames {
            let c = match &mut cut {
                Some(c) if c.x + c.step < 0.5 => c,
                _ => cut.insert(Cut::with_walls(n, game, walls)),
            };
            let t0 = Instant::now();
            c.advance();
            times.push(t0.elapsed());
        }
        let case = match (game, walls) {
            (true, true) => "plugin frame, game mesh",
            (true, false) => "plugin frame, game mesh, no walls",
            (false, true) => "plugin frame",
            (false, false) => "plugin frame, no walls",
        };
        (case, bell(n).face_count())
    };
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    let mean = times.iter().map(|&d| us(d)).sum::<f64>() / times.len().max(1) as f64;
    times.sort();
    let at = |q: f64| {
        times
            .get(((times.len() as f64 - 1.0) * q).round() as usize)
            .map_or(0.0, |&d| us(d))
    };
    println!(
        "{{\"case\": \"{case}\", \"triangles\": {triangles}, \"frames\": {}, \"mean_us\": {mean:.1}, \"median_us\": {:.1}, \"p99_us\": {:.1}, \"max_us\": {:.1}}}",
        times.len(),
        at(0.5),
        at(0.99),
        at(1.0)
    );
}
