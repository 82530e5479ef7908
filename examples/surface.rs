//! The Gaussian bell of Figure 5.19 (`bell:14`, 392 triangles) cut with a line
//! scalpel through the plugin: the blade enters through the bell's rim or
//! with its tip through the surface, and follows the cursor over the curve.
//!
//! ```text
//! cargo run --release --example surface --features viewer
//! cargo run --release --example surface --features viewer -- --script docs/trajectories/fig5_19.json --screenshot bell.png
//! ```
//!
//! The scalpel follows the cursor; hold the left button to push it in and cut,
//! release to pull it out; right-drag to orbit, scroll to zoom; toggle the
//! wireframe in the panel to see the remeshing (see `examples/scene/mod.rs`
//! for every control and argument).

mod scene;

fn main() -> bevy::app::AppExit {
    scene::run(scene::SceneSpec {
        name: "surface",
        mesh: "bell:14",
        compare: false,
        plan: None,
        opening: 0.15,
    })
}
