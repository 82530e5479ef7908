//! The Bevy layer: a thin plugin that converts between ECS data and the
//! kernel and calls the cutters. Nothing geometric is decided here.
//!
//! Add [`IncisionPlugin`], put [`CuttableSurface`] on an entity with a
//! [`Mesh3d`](bevy::mesh::Mesh3d), spawn an entity with a [`Scalpel`] and a
//! `Transform`, and move it: where its blade crosses the surface between two
//! runs, the surface is cut. The plugin's systems run in three chained sets,
//! [`IncisionSystems::Sweep`], [`IncisionSystems::Remesh`] and
//! [`IncisionSystems::Regenerate`], in `Update` by default or in the
//! schedule given to [`IncisionPlugin::in_schedule`]; order systems that
//! move scalpels `.before(IncisionSystems::Sweep)` to cut in the same frame.
//!
//! A flat surface (a mesh whose vertices lie in one plane, in any
//! orientation) is the paper's 2D case: the point where the blade crosses the
//! plane is a point scalpel for the planar cutters. A curved surface is cut
//! by the surface cutter ([`crate::cut::SurfaceCutter`], §5.3.1), or by the
//! subdivision baseline's line scalpel, with the blade itself, in the surface
//! entity's local coordinates. One scalpel cuts a surface at a time.

mod components;
pub mod convert;
mod messages;
mod mirror;
mod systems;

pub use components::{
    CuttableSurface, CutterChoice, PlaneFrame, Scalpel, SurfaceCutState, Uncuttable,
};
pub use messages::{CutRejected, IncisionFinished, IncisionStarted, RejectReason, SurfaceRemeshed};

use bevy::app::{App, Plugin, Update};
use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::{IntoScheduleConfigs, ScheduleLabel, SystemSet};

/// The plugin's system sets, run in this order (chained) in the plugin's
/// schedule.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IncisionSystems {
    /// Builds the kernel mesh of newly seen [`CuttableSurface`]s, drops the
    /// state of removed ones, and turns each [`Scalpel`]'s blade into the
    /// surface's frame: where it crosses the surface, or that it left it.
    Sweep,
    /// Runs the cutters on what `Sweep` found, and reports incisions that
    /// started or finished ([`IncisionStarted`], [`IncisionFinished`]).
    Remesh,
    /// Writes the cut surfaces back into their `Mesh` assets (positions,
    /// normals, texture coordinates, indices), only for surfaces that changed
    /// and, after the first time, only the triangles and vertices the cut
    /// changed (other vertex attributes of the mesh are dropped then), and
    /// reports [`SurfaceRemeshed`].
    Regenerate,
}

/// Cuttable surfaces and scalpels for Bevy. `IncisionPlugin::default()` runs
/// in `Update`.
#[derive(Debug, Clone)]
pub struct IncisionPlugin {
    schedule: Interned<dyn ScheduleLabel>,
}

impl Default for IncisionPlugin {
    fn default() -> Self {
        Self {
            schedule: Update.intern(),
        }
    }
}

impl IncisionPlugin {
    /// The plugin running in another schedule (for example `FixedUpdate` at a
    /// haptic rate).
    pub fn in_schedule(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
        }
    }
}

impl Plugin for IncisionPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<CuttableSurface>()
            .register_type::<Scalpel>()
            .register_type::<CutterChoice>()
            .add_message::<IncisionStarted>()
            .add_message::<IncisionFinished>()
            .add_message::<SurfaceRemeshed>()
            .add_message::<CutRejected>()
            .configure_sets(
                self.schedule,
                (
                    IncisionSystems::Sweep,
                    IncisionSystems::Remesh,
                    IncisionSystems::Regenerate,
                )
                    .chain(),
            )
            .add_systems(
                self.schedule,
                (
                    (
                        systems::drop_removed_surfaces,
                        systems::init_surfaces,
                        systems::sweep,
                    )
                        .chain()
                        .in_set(IncisionSystems::Sweep),
                    systems::remesh.in_set(IncisionSystems::Remesh),
                    systems::regenerate.in_set(IncisionSystems::Regenerate),
                ),
            );
    }
}

/// What a game needs: `use bevy_incision::prelude::*;`.
pub mod prelude {
    pub use super::{
        CutRejected, CuttableSurface, CutterChoice, IncisionFinished, IncisionPlugin,
        IncisionStarted, IncisionSystems, RejectReason, Scalpel, SurfaceCutState, SurfaceRemeshed,
        Uncuttable,
    };
    pub use crate::cut::IncisionId;
}
