//! # bevy_incision
//!
//! Interactive cutting of triangulated surfaces (skin, membranes, organ
//! surfaces) with a virtual scalpel, after Nienhuys and van der Stappen, *A
//! Delaunay approach to interactive cutting in triangulated surfaces*. The
//! scalpel drags an **active node** through the mesh; after each move the
//! triangles around it are remeshed by Delaunay edge flips, internal nodes
//! that come too close are removed, and nodes are inserted behind the scalpel
//! (the **incision split**), so the mesh stays small and well shaped where
//! subdivision cutting would grow it about six times more.
//!
//! | bevy_incision | Bevy |
//! |---|---|
//! | 0.1 | 0.19 |
//!
//! ## Quick start
//!
//! In a Bevy app: add the plugin, mark a mesh cuttable, spawn a scalpel and
//! move it. Its blade runs from its origin to `-Y * length`; where it crosses
//! the surface between two frames, the surface is cut. Here, headless, as a
//! test (a game adds `DefaultPlugins` instead of the three plugins):
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_incision::prelude::*;
//!
//! fn setup(mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>) {
//!     let skin = meshes.add(Plane3d::default().mesh().size(4.0, 4.0).subdivisions(7));
//!     commands.spawn((Mesh3d(skin), CuttableSurface::default()));
//!     commands.spawn((Scalpel::default(), Transform::from_xyz(-2.5, 0.2, 0.1)));
//! }
//!
//! fn drag(mut scalpels: Query<&mut Transform, With<Scalpel>>) {
//!     for mut t in &mut scalpels {
//!         t.translation.x += 0.1; // across the skin, frame by frame
//!     }
//! }
//!
//! #[derive(Resource, Default)]
//! struct Cuts(usize);
//!
//! fn count(mut finished: MessageReader<IncisionFinished>, mut cuts: ResMut<Cuts>) {
//!     cuts.0 += finished.read().count();
//! }
//!
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, AssetPlugin::default(), bevy::mesh::MeshPlugin))
//!     .add_plugins(IncisionPlugin::default())
//!     .init_resource::<Cuts>()
//!     .add_systems(Startup, setup)
//!     .add_systems(Update, (drag.before(IncisionSystems::Sweep), count.after(IncisionSystems::Regenerate)));
//! for _ in 0..60 {
//!     app.update();
//! }
//! assert_eq!(app.world().resource::<Cuts>().0, 1, "one incision, across the skin");
//! ```
//!
//! The crate's README has the same with a window, and the observer that
//! makes a glTF character cuttable when its scene is ready; its `docs/`
//! folder holds the guide (game skin, the training API, the scenes) and the
//! measurements (quality, the paper's figures, reliability, performance).
//!
//! ## Layers
//!
//! The crate has three layers:
//!
//! - the **kernel**, [`mesh`] and [`geom`]: a half-edge surface mesh with
//!   checked topological operations, exact predicates, loaders, generators,
//!   metrics and SVG pictures (no Bevy);
//! - the **algorithm**, [`cut`]: the Delaunay cutter of the paper in the
//!   plane (a point scalpel) and on curved surfaces (a line scalpel), and the
//!   subdivision baseline (no Bevy);
//! - the **Bevy layer**, [`plugin`]: conversion between Bevy meshes and the
//!   kernel, and the plugin.
//!
//! Below them all, [`util`] holds containers they share.
//!
//! The kernel and the cutters are usable without Bevy:
//!
//! ```
//! use bevy_incision::mesh::generate::grid;
//!
//! let mut mesh = grid(5, 5); // the 50-triangle mesh of Figure 5.16
//! assert_eq!(mesh.face_count(), 50);
//! let e = mesh.edges().find(|&e| mesh.can_flip(e).is_ok()).unwrap();
//! mesh.flip(e);
//! mesh.validate().unwrap();
//! ```
//!
//! ## Feature flags
//!
//! - `viewer`: rendering, windowing, picking and `bevy_egui`, for the example
//!   scenes. The library and its tests do not need it.
//! - `validate`: run [`mesh::SurfaceMesh::validate`] after every cutter step
//!   (slow; for debugging).
#![warn(missing_docs)]

/// The README's Rust examples, compiled as doc tests (with the `viewer`
/// feature, which has Bevy's windowing and glTF loader):
/// `cargo test --features viewer --doc`.
#[cfg(all(doctest, feature = "viewer"))]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

pub mod cut;
pub mod geom;
pub mod mesh;
pub mod plugin;
pub mod util;

/// The plugin's names a game writes: `use bevy_incision::prelude::*;`.
pub mod prelude {
    pub use crate::plugin::prelude::*;
}
