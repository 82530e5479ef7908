//! The plugin's messages.

use crate::cut::IncisionId;
use bevy::ecs::entity::Entity;
use bevy::ecs::message::Message;

/// A scalpel started an incision in a surface. A blade that meets a curved
/// surface in several places starts one incision in each.
#[derive(Message, Clone, Copy, Debug, PartialEq, Eq)]
pub struct IncisionStarted {
    /// The surface entity.
    pub surface: Entity,
    /// The scalpel entity.
    pub scalpel: Entity,
    /// Which incision: its index in [`SurfaceCutState::incisions`](super::SurfaceCutState::incisions).
    pub incision: IncisionId,
}

/// An incision ended: the scalpel left the surface, exited through its
/// boundary, or was despawned.
#[derive(Message, Clone, Copy, Debug, PartialEq, Eq)]
pub struct IncisionFinished {
    /// The surface entity.
    pub surface: Entity,
    /// The scalpel entity (it may no longer exist).
    pub scalpel: Entity,
    /// Which incision: its index in [`SurfaceCutState::incisions`](super::SurfaceCutState::incisions).
    pub incision: IncisionId,
}

/// A surface's mesh asset was rewritten after a cut.
#[derive(Message, Clone, Copy, Debug, PartialEq)]
pub struct SurfaceRemeshed {
    /// The surface entity.
    pub surface: Entity,
    /// Its triangle count now.
    pub triangles: usize,
    /// Its smallest triangle angle now, in degrees.
    pub min_angle_deg: f64,
}

/// Why a surface or a cut was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RejectReason {
    /// The mesh cannot be cut (the message says what is wrong and where: a
    /// non-manifold edge, a NaN coordinate, …). The mesh is left as it was.
    BadMesh(String),
    /// Another scalpel is already cutting this surface, whose cutter follows
    /// one scalpel at a time ([`crate::cut::Cutter::several_scalpels`] false).
    /// This crate's cutters all follow every scalpel at once, so none sends
    /// it.
    Busy {
        /// The scalpel that is cutting.
        cutting: Entity,
    },
}

/// A surface or a cut was refused. Sent once per cause, with a warning in
/// the log; no system panics.
#[derive(Message, Clone, Debug, PartialEq, Eq)]
pub struct CutRejected {
    /// The surface entity.
    pub surface: Entity,
    /// The scalpel, when a cut was refused.
    pub scalpel: Option<Entity>,
    /// Why.
    pub reason: RejectReason,
}
