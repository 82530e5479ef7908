#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod geom;
pub mod mesh;
pub mod plugin;
