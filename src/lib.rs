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
//! The crate has three layers:
//!
//! - the **kernel**, [`mesh`] and [`geom`]: a half-edge surface mesh with
//!   checked topological operations, exact predicates, loaders, generators,
//!   metrics and SVG pictures (no Bevy);
//! - the **algorithm**, `cut` (the issues after the foundation): the Delaunay
//!   cutter of the paper and the subdivision baseline (no Bevy);
//! - the **Bevy layer**, [`plugin`]: conversion between Bevy meshes and the
//!   kernel, and the plugin.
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

pub mod cut;
pub mod geom;
pub mod mesh;
pub mod plugin;
