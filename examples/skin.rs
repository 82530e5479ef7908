//! The main scene: the textured *Spot* mesh (`assets/spot`), loaded through
//! the crate's kernel (welded at its texture seams, validated), rendered with
//! its texture, lit, under an orbiting camera, and cut with a scalpel by the
//! plugin; the sides of a cut are drawn 0.15 h̄ apart (a visual opening; the
//! kernel mesh is not changed).
//!
//! ```text
//! cargo run --release --example skin --features viewer
//! cargo run --release --example skin --features viewer -- --script docs/trajectories/spot_cut.json --screenshot spot.png
//! ```
//!
//! The scalpel follows the cursor; hold the left button to push it into the
//! skin and cut, release to pull it out; right-drag to orbit, scroll to zoom.
//! The panel shows the mesh's figures and sets the cutter (see
//! `examples/scene/mod.rs` for every control and argument).

mod scene;

fn main() -> bevy::app::AppExit {
    scene::run(scene::SceneSpec {
        name: "skin",
        mesh: "assets/spot/spot_triangulated.obj",
        compare: false,
        plan: Some([[0.24, 0.27, -0.13], [0.37, 0.1, 0.64]]),
        opening: 0.15,
    })
}
