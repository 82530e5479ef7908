//! Delaunay against subdivision, side by side: two copies of the same mesh
//! (`bell:14` unless `--mesh` says otherwise), the left cut by the Delaunay
//! method, the right by the subdivision baseline, both scalpels driven by the
//! same mouse path (or `--script`), with live triangle counts and histograms
//! of the smallest angles in the panel (the paper's Figures 5.16 and 5.17,
//! live).
//!
//! ```text
//! cargo run --release --example compare --features viewer
//! cargo run --release --example compare --features viewer -- --script docs/trajectories/fig5_19.json --screenshot compare.png
//! ```
//!
//! Cut either copy with the mouse (hold the left button); the other copy's
//! scalpel follows the same point of the mesh. See `examples/scene/mod.rs`
//! for every control and argument.

mod scene;

fn main() -> bevy::app::AppExit {
    scene::run(scene::SceneSpec {
        name: "compare",
        mesh: "bell:14",
        compare: true,
        plan: None,
        opening: 0.0,
    })
}
