//! Recording a cut, playing it back, saving and restoring it, and resetting
//! a surface to the mesh the user gave (see the plugin's module docs).

use super::components::{CutOrigin, CuttableSurface, Observed, ScalpelSlot, SurfaceCutState};
use super::messages::{CutRejected, RejectReason};
use super::systems::{Outbox, step};
use crate::cut::Blade;
use crate::cut::trajectory::{Sample, ScalpelKind, Step, Trajectory};
use bevy::asset::{Assets, RenderAssetUsages};
use bevy::ecs::component::Component;
use bevy::ecs::entity::Entity;
use bevy::ecs::message::MessageWriter;
use bevy::ecs::query::Has;
use bevy::ecs::system::{Commands, Query, ResMut};
use bevy::log::warn;
use bevy::mesh::Mesh;

/// Records every cutter call of a surface: insert it on the surface entity
/// with [`CuttableSurface`] (or right after a [`ResetCut`]) and read
/// [`RecordCut::trajectory`] at any time. A reset clears it; a restore or a
/// playback records what it runs, so a save taken later holds all of the
/// cut. A recording started in the middle of a cut lacks what came before.
#[derive(Component, Clone, Debug, Default)]
pub struct RecordCut {
    frames: Vec<Vec<(usize, Observed)>>,
}

impl RecordCut {
    /// How many frames (in which a scalpel was seen) were recorded.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    pub(crate) fn push(&mut self, frame: &[(usize, Observed)]) {
        if !frame.is_empty() {
            self.frames.push(frame.to_vec());
        }
    }

    pub(crate) fn clear(&mut self) {
        self.frames.clear();
    }

    /// The recording as a blade trajectory in the surface entity's local
    /// coordinates: one scalpel per scalpel the surface saw (in the order it
    /// first saw them), a stroke from its first blade to its despawn (or
    /// the lift of a played-back stroke), an empty stroke for each frame
    /// before its first, and [`Trajectory::held`] for those still there at
    /// the end. Playing it ([`PlayCut`], [`RestoreCut`]) makes the same
    /// cutter calls in the same order.
    pub fn trajectory(&self) -> Trajectory {
        let count = self
            .frames
            .iter()
            .flatten()
            .map(|&(i, _)| i + 1)
            .max()
            .unwrap_or(0);
        let mut scalpels = vec![Vec::new(); count.max(1)];
        let mut held = Vec::new();
        for (i, strokes) in scalpels.iter_mut().enumerate() {
            let mut current: Vec<Sample> = Vec::new();
            let last = self
                .frames
                .iter()
                .rposition(|f| f.iter().any(|&(k, _)| k == i));
            let Some(last) = last else { continue };
            for frame in &self.frames[..=last] {
                match frame.iter().find(|&&(k, _)| k == i).map(|&(_, o)| o) {
                    Some(Observed::Blade(b)) => current.push(Sample::Segment {
                        head: b.head,
                        tail: b.tip,
                    }),
                    Some(Observed::Gone) => strokes.push(std::mem::take(&mut current)),
                    // A frame without this scalpel: it waits (before it
                    // came or after a lift); within a stroke this cannot
                    // happen, the sweep sees every scalpel every frame.
                    None if current.is_empty() => strokes.push(Vec::new()),
                    None => {}
                }
            }
            if !current.is_empty() {
                strokes.push(current);
                held.push(i);
            }
        }
        let mut t = Trajectory::several_blades(Vec::new());
        let mut all = scalpels.into_iter();
        t.strokes = all.next().unwrap_or_default();
        t.others = all.collect();
        t.kind = ScalpelKind::Segment;
        t.held = held;
        t
    }
}

/// Plays a blade trajectory (in the surface entity's local coordinates, as
/// [`RecordCut::trajectory`] gives it) back on the surface: the surface is
/// reset when this is inserted, then the trajectory's frame `k` is played in
/// the `k`-th frame of the app after. The component is removed when the
/// trajectory ends; scalpels it [holds](Trajectory::held) stay in contact.
#[derive(Component, Clone, Debug)]
pub struct PlayCut {
    trajectory: Trajectory,
    frames: Vec<Vec<(usize, Step)>>,
    next: usize,
    started: bool,
}

impl PlayCut {
    /// Plays `trajectory` from its first frame.
    pub fn new(trajectory: Trajectory) -> Self {
        let frames = trajectory.frames();
        Self {
            trajectory,
            frames,
            next: 0,
            started: false,
        }
    }

    /// The trajectory being played.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// How many of its frames have been played.
    pub fn played(&self) -> usize {
        self.next
    }

    /// How many frames it has.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether it has no frame.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The blades of the frame played last, by scalpel index, for drawing
    /// the replayed scalpels (in the surface entity's local coordinates).
    pub fn current_blades(&self) -> Vec<(usize, Blade)> {
        let Some(frame) = self.next.checked_sub(1).and_then(|k| self.frames.get(k)) else {
            return Vec::new();
        };
        frame
            .iter()
            .filter_map(|&(i, s)| match observed(s) {
                Some(Observed::Blade(b)) => Some((i, b)),
                _ => None,
            })
            .collect()
    }
}

/// Restores a saved cut: the surface is reset, then the whole trajectory is
/// run through its cutter in the frame this is inserted (and the component
/// removed). A scalpel the save [holds](Trajectory::held) goes on with its
/// incision when it is [bound](RestoreCut::bind) to a live scalpel entity,
/// which should then stand where the save's blade was; a held scalpel left
/// unbound is lifted, which ends its incision.
#[derive(Component, Clone, Debug)]
pub struct RestoreCut {
    /// The saved cut.
    pub trajectory: Trajectory,
    /// Held scalpels of the save (their indices) and the live scalpels that
    /// take them over.
    pub bindings: Vec<(usize, Entity)>,
}

impl RestoreCut {
    /// Restores `trajectory`, lifting every held scalpel at its end.
    pub fn new(trajectory: Trajectory) -> Self {
        Self {
            trajectory,
            bindings: Vec::new(),
        }
    }

    /// Hands the save's held scalpel `index` to the live scalpel `scalpel`.
    pub fn bind(mut self, index: usize, scalpel: Entity) -> Self {
        self.bindings.push((index, scalpel));
        self
    }
}

/// Puts a surface back to the mesh the user gave: the mesh asset of its
/// `Mesh3d` gets the original's triangles and attributes again, the cutting
/// state starts afresh (open incisions end with an
/// [`IncisionFinished`](super::IncisionFinished)), a [`RecordCut`] is
/// cleared. Insert it on the surface entity; the plugin removes it.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct ResetCut;

/// What a trajectory step gives the cutter (`None`: a point sample, which a
/// surface cannot take).
fn observed(step: Step) -> Option<Observed> {
    match step {
        Step::Move(Sample::Segment { head, tail }) => Some(Observed::Blade(Blade::new(head, tail))),
        Step::Move(Sample::Point(_)) => None,
        Step::Lift => Some(Observed::Gone),
    }
}

/// The surface back to its original mesh and a fresh state.
fn reset(
    surface: Entity,
    state: &mut SurfaceCutState,
    settings: &CuttableSurface,
    origin: &CutOrigin,
    meshes: &mut Assets<Mesh>,
    out: &mut Outbox,
    hold_off: bool,
) -> Result<(), String> {
    out.finish_open(surface, state);
    let mut fresh = SurfaceCutState::build(settings, &origin.source, origin.original.clone())?;
    let mut mesh = (*origin.source).clone();
    mesh.asset_usage |= RenderAssetUsages::MAIN_WORLD;
    meshes
        .insert(&origin.copy, mesh)
        .map_err(|e| format!("cannot write the original back into the mesh asset: {e}"))?;
    fresh.mesh = origin.copy.clone();
    // The walls' entity stays; its mesh is emptied at the next regenerate.
    fresh.walls.entity = state.walls.entity.take();
    fresh.walls.mesh = state.walls.mesh.take();
    fresh.walls.stale = fresh.walls.mesh.is_some();
    // The asset is the original as given, buffer for buffer; the first cut
    // after the reset writes it whole.
    fresh.dirty = false;
    if hold_off {
        // The live scalpels keep their numbers; those in the skin wait until
        // they have left it.
        fresh.scalpels = state
            .scalpels
            .iter()
            .map(|s| ScalpelSlot {
                entity: s.entity,
                active: false,
                held_off: s.active && s.entity.is_some(),
            })
            .collect();
    }
    *state = fresh;
    Ok(())
}

/// Plays one frame of trajectory steps through the cutter.
fn play_frame(
    surface: Entity,
    state: &mut SurfaceCutState,
    frame: &[(usize, Step)],
    out: &mut Outbox,
) -> Vec<(usize, Observed)> {
    let played: Vec<(usize, Observed)> = frame
        .iter()
        .filter_map(|&(i, s)| observed(s).map(|o| (i, o)))
        .collect();
    for &(i, o) in &played {
        while state.scalpels.len() <= i {
            state.scalpels.push(ScalpelSlot {
                entity: None,
                active: false,
                held_off: false,
            });
        }
        step(state, surface, i, o, out);
    }
    played
}

/// Refuses a point trajectory given to a surface.
fn refuse(surface: Entity, commands: &mut Commands, rejected: &mut MessageWriter<CutRejected>) {
    let why = "a trajectory played or restored on a surface must be a blade (\"segment\") \
               trajectory, as RecordCut records; a point trajectory is for the planar cutters \
               alone"
        .to_string();
    warn!("bevy_incision: surface {surface}: {why}");
    let message = CutRejected {
        surface,
        scalpel: None,
        reason: RejectReason::BadTrajectory(why),
    };
    rejected.write(message.clone());
    commands.trigger(message);
}

type Requests<'a> = (
    Entity,
    &'a mut SurfaceCutState,
    &'a CuttableSurface,
    &'a CutOrigin,
    Option<&'a mut RecordCut>,
    Option<&'a mut PlayCut>,
    Option<&'a RestoreCut>,
    Has<ResetCut>,
);

/// Acts on [`ResetCut`], [`RestoreCut`] and [`PlayCut`]: resets, restores,
/// and plays this frame of a playback (after the sweep, in place of the live
/// scalpels).
pub(crate) fn requests(
    mut commands: Commands,
    mut surfaces: Query<Requests>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut out: Outbox,
    mut rejected: MessageWriter<CutRejected>,
) {
    for (surface, mut state, settings, origin, mut record, play, restore, reset_asked) in
        &mut surfaces
    {
        let state = &mut *state;
        // A point trajectory cannot drive a surface: refuse it before
        // resetting anything.
        let bad = |t: &Trajectory| t.kind != ScalpelKind::Segment;
        if let Some(r) = restore
            && bad(&r.trajectory)
        {
            refuse(surface, &mut commands, &mut rejected);
            commands.entity(surface).remove::<RestoreCut>();
            continue;
        }
        if let Some(p) = &play
            && !p.started
            && bad(&p.trajectory)
        {
            refuse(surface, &mut commands, &mut rejected);
            commands.entity(surface).remove::<PlayCut>();
            continue;
        }
        let starting = play.as_ref().is_some_and(|p| !p.started);
        if reset_asked || restore.is_some() || starting {
            commands.entity(surface).remove::<ResetCut>();
            let hold_off = reset_asked && restore.is_none() && !starting;
            if let Err(why) = reset(
                surface,
                state,
                settings,
                origin,
                &mut meshes,
                &mut out,
                hold_off,
            ) {
                warn!("bevy_incision: cannot reset surface {surface}: {why}");
                continue;
            }
            if let Some(r) = record.as_deref_mut() {
                r.clear();
            }
        }
        if let Some(restore) = restore {
            commands.entity(surface).remove::<RestoreCut>();
            for frame in restore.trajectory.frames() {
                let played = play_frame(surface, state, &frame, &mut out);
                if let Some(r) = record.as_deref_mut() {
                    r.push(&played);
                }
            }
            let mut lift = Vec::new();
            for &i in &restore.trajectory.held {
                match restore.bindings.iter().find(|b| b.0 == i) {
                    Some(&(_, scalpel)) if i < state.scalpels.len() => {
                        state.scalpels[i].entity = Some(scalpel);
                    }
                    _ => lift.push((i, Observed::Gone)),
                }
            }
            for &(i, o) in &lift {
                if i < state.scalpels.len() {
                    step(state, surface, i, o, &mut out);
                }
            }
            if let Some(r) = record.as_deref_mut() {
                r.push(&lift);
            }
            state.mirror = None;
            state.dirty = true;
        }
        if let Some(mut play) = play {
            play.started = true;
            // The live scalpels' blades of this frame give way to the
            // trajectory's.
            state.pending.clear();
            match play.frames.get(play.next).cloned() {
                Some(frame) => {
                    play.next += 1;
                    let played = play_frame(surface, state, &frame, &mut out);
                    if let Some(r) = record.as_deref_mut() {
                        r.push(&played);
                    }
                }
                None => {
                    commands.entity(surface).remove::<PlayCut>();
                }
            }
        }
    }
}
