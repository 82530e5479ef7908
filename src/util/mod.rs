//! Containers the layers above share, with no knowledge of meshes or
//! geometry: the lowest layer, below the kernel's [`geom`](crate::geom).
//!
//! No `bevy` import here.

pub mod blocks;
