//! The plugin's messages. Each is also an [`EntityEvent`] triggered on the
//! surface entity, for observers (`commands.entity(surface).observe(...)`, or
//! a global `app.add_observer`), in the order the messages are written, at
//! the end of the system that writes them.

use super::score::CutScore;
use crate::cut::IncisionId;
use bevy::ecs::entity::Entity;
use bevy::ecs::event::EntityEvent;
use bevy::ecs::message::Message;

/// A scalpel started an incision in a surface. A blade that meets a curved
/// surface in several places starts one incision in each.
#[derive(Message, EntityEvent, Clone, Copy, Debug, PartialEq, Eq)]
pub struct IncisionStarted {
    /// The surface entity.
    #[event_target]
    pub surface: Entity,
    /// The scalpel entity.
    pub scalpel: Entity,
    /// Which incision: its index in [`SurfaceCutState::incisions`](super::SurfaceCutState::incisions).
    pub incision: IncisionId,
}

/// An incision ended: the scalpel left the surface, exited through its
/// boundary, or was despawned, or the surface was reset, restored, despawned
/// or stopped being cuttable while it was open.
#[derive(Message, EntityEvent, Clone, Copy, Debug, PartialEq, Eq)]
pub struct IncisionFinished {
    /// The surface entity.
    #[event_target]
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
    /// The surface's mesh asset failed to load (the message names the asset
    /// and says why). Sent once; fix the file or the path and insert the
    /// component again.
    LoadFailed(String),
    /// A trajectory given to [`PlayCut`](super::PlayCut) or
    /// [`RestoreCut`](super::RestoreCut) cannot drive this surface (a point
    /// trajectory: those are for the cutters alone, in the plane's
    /// coordinates; record a blade trajectory with
    /// [`RecordCut`](super::RecordCut)).
    BadTrajectory(String),
}

/// A surface or a cut was refused. Sent once per cause, with a warning in
/// the log; no system panics.
#[derive(Message, EntityEvent, Clone, Debug, PartialEq, Eq)]
pub struct CutRejected {
    /// The surface entity.
    #[event_target]
    pub surface: Entity,
    /// The scalpel, when a cut was refused.
    pub scalpel: Option<Entity>,
    /// Why.
    pub reason: RejectReason,
}

/// A surface's mesh had what exporters leave in it (duplicate or degenerate
/// triangles, edges or vertices shared by more than one sheet), and a
/// repaired copy is drawn and cut instead (see [`crate::mesh::repair()`]).
/// Sent once, when the surface is first built, with a warning in the log.
#[derive(Message, EntityEvent, Clone, Debug, PartialEq, Eq)]
pub struct SurfaceRepaired {
    /// The surface entity.
    #[event_target]
    pub surface: Entity,
    /// What was repaired: counts, and the first triangle or vertex (indices
    /// of the mesh as given) of each kind.
    pub report: crate::mesh::RepairReport,
}

/// The [`CutScore`] of a surface with a [`PlannedIncision`](super::PlannedIncision)
/// changed (the scalpel moved, the plan changed, the surface was reset).
#[derive(Message, EntityEvent, Clone, Debug, PartialEq)]
pub struct ScoreChanged {
    /// The surface entity.
    #[event_target]
    pub surface: Entity,
    /// The score now (also the surface's `CutScore` component).
    pub score: CutScore,
}
