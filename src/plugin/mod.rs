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
//! entity's local coordinates. Every scalpel cuts every surface it crosses,
//! several at once (§5.3.2).
//!
//! The messages are also entity events on the surface, for observers.
//!
//! A surface of more than twice [`CuttableSurface::chunk_triangles`]
//! triangles is drawn in chunks ([`SurfaceChunk`] child entities, with the
//! surface's material and skinning); a skinned surface (`SkinnedMesh`) is
//! posed on the CPU only where a blade can reach, and cut where the blade
//! meets the posed skin ([`DeformedSurface`] for any other deformation).
//!
//! # A training game
//!
//! A [`PlannedIncision`] on a surface gets a live [`CutScore`] (each figure
//! defined in [`crate::cut::score`]), updated with a [`ScoreChanged`] as the
//! scalpel moves. An attempt recorded with [`RecordCut`] is saved as JSON,
//! and restored or replayed on fresh skin:
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_incision::prelude::*;
//!
//! fn skin_app() -> (App, Entity, Entity) {
//!     let mut app = App::new();
//!     app.add_plugins((MinimalPlugins, AssetPlugin::default(), bevy::mesh::MeshPlugin))
//!         .add_plugins(IncisionPlugin::default());
//!     let plane = Plane3d::default().mesh().size(4.0, 4.0).subdivisions(7).build();
//!     let skin = app.world_mut().resource_mut::<Assets<Mesh>>().add(plane);
//!     // The line to cut, across the skin, in its local coordinates.
//!     let plan = PlannedIncision::line(Vec3::new(-2.0, 0.0, 0.1), Vec3::new(2.0, 0.0, 0.1));
//!     let surface = app
//!         .world_mut()
//!         .spawn((Mesh3d(skin), CuttableSurface::default(), plan, RecordCut::default()))
//!         .id();
//!     let scalpel = app.world_mut().spawn((Scalpel::default(), Transform::from_xyz(-2.5, 0.2, 0.1))).id();
//!     app.update();
//!     (app, surface, scalpel)
//! }
//!
//! // The trainee's attempt: along the plan, the scalpel dragged across.
//! let (mut app, surface, scalpel) = skin_app();
//! for _ in 0..50 {
//!     app.world_mut().get_mut::<Transform>(scalpel).unwrap().translation.x += 0.1;
//!     app.update();
//! }
//! let score = *app.world().get::<CutScore>(surface).unwrap();
//! assert!(score.coverage > 0.99 && score.max_distance < score.mean_edge / 4.0);
//!
//! // Saved as a trajectory, restored in another session: the same cut.
//! let save = app.world().get::<RecordCut>(surface).unwrap().trajectory().to_json();
//! let (mut later, surface2, _) = skin_app();
//! let restore = RestoreCut::new(Trajectory::parse(&save).unwrap());
//! later.world_mut().entity_mut(surface2).insert(restore);
//! later.update();
//! assert_eq!(*later.world().get::<CutScore>(surface2).unwrap(), CutScore { seconds: 0.0, ..score });
//!
//! // And back to fresh skin.
//! later.world_mut().entity_mut(surface2).insert(ResetCut);
//! later.update();
//! assert_eq!(later.world().get::<CutScore>(surface2).unwrap().coverage, 0.0);
//! ```
//!
//! # Recording, saving and restoring a cut
//!
//! **Cutting is deterministic.** The cutters use no clock, no randomness
//! and no hash-ordered iteration, and the plugin gives them the scalpels of
//! a frame in a fixed order (the order in which the surface first saw them).
//! So the same mesh, [`CuttableSurface`] settings and sequence of blades give
//! the identical mesh, on every run and machine. A [`RecordCut`] keeps that
//! sequence: each frame, each scalpel's blade in the surface entity's local
//! coordinates, exactly as the cutter got it, and the despawn of a scalpel.
//! Its [`Trajectory`](crate::cut::trajectory::Trajectory) (the format `replay` and the scenes' `--script` read,
//! numbers written so that they read back bit for bit) is therefore a
//! complete and small save of the cut: **a cut is saved as its trajectory**
//! rather than as the kernel's state, because that is a few kilobytes
//! instead of the whole mesh, it needs no versioned format for the
//! half-edge structure, and the same file replays the attempt to a trainee.
//! Restoring re-runs the cutter, which costs about what the cut cost.
//!
//! - [`RecordCut`]: insert it on a surface to record what its cutter is
//!   given; [`RecordCut::trajectory`] is the save.
//! - [`PlayCut`]: resets the surface and plays a trajectory back, one frame
//!   of it per frame of the app, through the same systems (live scalpels are
//!   ignored by that surface meanwhile).
//! - [`RestoreCut`]: resets the surface and runs a whole trajectory at once,
//!   in the frame it is inserted; scalpels still in contact at the end of a
//!   save ([`Trajectory::held`](crate::cut::trajectory::Trajectory::held)) can be handed to live scalpel entities, which
//!   then go on with their incisions.
//! - [`ResetCut`]: puts the surface back to the mesh the user gave, with a
//!   fresh cutting state.
//!
//! Each of these is a component inserted on the surface entity; the plugin
//! acts on it in [`IncisionSystems::Sweep`]
//! and removes the request ([`PlayCut`] once played).

mod attributes;
mod components;
pub mod convert;
mod deform;
mod messages;
mod mirror;
mod record;
mod score;
mod systems;
mod walls;

pub use components::{
    CuttableSurface, CutterChoice, PlaneFrame, Scalpel, SurfaceChunk, SurfaceCutState, Uncuttable,
};
pub use deform::{DeformedSurface, skinned_positions};
pub use messages::{
    CutRejected, IncisionFinished, IncisionStarted, RejectReason, ScoreChanged, SurfaceRemeshed,
    SurfaceRepaired,
};
pub use mirror::CHUNK_TRIANGLES;
pub use record::{PlayCut, RecordCut, ResetCut, RestoreCut};
pub use score::{CutScore, PlannedIncision};
pub use walls::{WoundLook, WoundWall};

use bevy::app::{App, Plugin, Update};
use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::{IntoScheduleConfigs, ScheduleLabel, SystemSet};

/// The plugin's system sets, run in this order (chained) in the plugin's
/// schedule.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IncisionSystems {
    /// Builds the kernel mesh of newly seen [`CuttableSurface`]s, drops the
    /// state of removed ones, acts on [`ResetCut`], [`RestoreCut`] and
    /// [`PlayCut`], and turns each [`Scalpel`]'s blade into the surface's
    /// local coordinates.
    Sweep,
    /// Runs the cutters on what `Sweep` found, and reports incisions that
    /// started or finished ([`IncisionStarted`], [`IncisionFinished`]).
    Remesh,
    /// Writes the cut surfaces back into their `Mesh` assets, only for
    /// surfaces that changed and, after the first time, only the triangles
    /// and vertices the cut changed, in the chunks that hold them (a large
    /// surface is drawn in chunks, each its own asset on a [`SurfaceChunk`]
    /// child, so a frame uploads only what changed), every vertex attribute of the mesh
    /// carried per corner (untouched vertices keep theirs bit for bit, new
    /// ones get them interpolated: see `attributes.rs`), and reports
    /// [`SurfaceRemeshed`].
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
            .register_type::<SurfaceChunk>()
            .register_type::<WoundWall>()
            .register_type::<WoundLook>()
            .register_type::<CutterChoice>()
            .register_type::<PlannedIncision>()
            .register_type::<CutScore>()
            .add_message::<IncisionStarted>()
            .add_message::<IncisionFinished>()
            .add_message::<SurfaceRemeshed>()
            .add_message::<CutRejected>()
            .add_message::<SurfaceRepaired>()
            .add_message::<ScoreChanged>()
            .add_observer(systems::finish_dropped_incisions)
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
                        record::requests,
                        deform::pose_skinned_surfaces,
                        deform::update_deformations,
                        systems::sweep,
                    )
                        .chain()
                        .in_set(IncisionSystems::Sweep),
                    systems::remesh.in_set(IncisionSystems::Remesh),
                    (systems::regenerate, score::score_cuts)
                        .chain()
                        .in_set(IncisionSystems::Regenerate),
                ),
            );
    }
}

/// What a game needs: `use bevy_incision::prelude::*;`.
pub mod prelude {
    pub use super::{
        CutRejected, CutScore, CuttableSurface, CutterChoice, DeformedSurface, IncisionFinished,
        IncisionPlugin, IncisionStarted, IncisionSystems, PlannedIncision, PlayCut, RecordCut,
        RejectReason, ResetCut, RestoreCut, Scalpel, ScoreChanged, SurfaceChunk, SurfaceCutState,
        SurfaceRemeshed, SurfaceRepaired, Uncuttable, WoundLook, WoundWall,
    };
    pub use crate::cut::IncisionId;
    pub use crate::cut::trajectory::Trajectory;
}
