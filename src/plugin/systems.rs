//! The plugin's systems: thin conversions between the ECS and the cutters.

use super::components::{
    CuttableSurface, Probe, Scalpel, SurfaceCutState, SurfaceEngine, Uncuttable,
};
use super::convert::{Flatten, flatten, surface_from_bevy_mesh};
use super::messages::{
    CutRejected, IncisionFinished, IncisionStarted, RejectReason, SurfaceRemeshed,
};
use super::mirror::{Look, Mirror};
use crate::cut::{Blade, IncisionId, ScalpelId, StepReport};
use bevy::asset::{Assets, RenderAssetUsages};
use bevy::ecs::entity::Entity;
use bevy::ecs::lifecycle::RemovedComponents;
use bevy::ecs::message::MessageWriter;
use bevy::ecs::query::{With, Without};
use bevy::ecs::system::{Commands, Query, ResMut};
use bevy::log::warn;
use bevy::math::Vec3;
use bevy::mesh::{Mesh, Mesh3d};
use bevy::transform::helper::TransformHelper;

/// Drops the cutting state of entities whose [`CuttableSurface`] was removed;
/// their mesh stays as cut.
pub(crate) fn drop_removed_surfaces(
    mut commands: Commands,
    mut removed: RemovedComponents<CuttableSurface>,
    still: Query<(), With<CuttableSurface>>,
) {
    for e in removed.read() {
        if still.contains(e) {
            continue;
        }
        if let Ok(mut ec) = commands.get_entity(e) {
            ec.remove::<(SurfaceCutState, Uncuttable)>();
        }
    }
}

/// Cuttable surfaces not yet seen (no state, not refused).
type NewSurfaces = (Without<SurfaceCutState>, Without<Uncuttable>);

/// Builds the cutting state of newly seen surfaces once their mesh has
/// loaded, and gives each its own copy of the mesh asset.
pub(crate) fn init_surfaces(
    mut commands: Commands,
    surfaces: Query<(Entity, &CuttableSurface, &Mesh3d), NewSurfaces>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut rejected: MessageWriter<CutRejected>,
) {
    for (e, surface, mesh3d) in &surfaces {
        let Some(mut mesh) = meshes.get(&mesh3d.0).cloned() else {
            continue;
        };
        // The plugin's own copy stays readable in the main world, where
        // Regenerate writes the cut into it.
        mesh.asset_usage |= RenderAssetUsages::MAIN_WORLD;
        let reject = |reason: RejectReason,
                      commands: &mut Commands,
                      rejected: &mut MessageWriter<CutRejected>| {
            let text = match &reason {
                RejectReason::BadMesh(why) => why.clone(),
                RejectReason::Busy { cutting } => format!("scalpel {cutting} is cutting it"),
            };
            warn!("bevy_incision: entity {e} cannot be cut: {text}");
            rejected.write(CutRejected {
                surface: e,
                scalpel: None,
                reason,
            });
            commands.entity(e).insert(Uncuttable(text));
        };
        let kernel = match surface_from_bevy_mesh(&mesh) {
            Ok(k) => k,
            Err(err) => {
                reject(
                    RejectReason::BadMesh(err.to_string()),
                    &mut commands,
                    &mut rejected,
                );
                continue;
            }
        };
        let state = match flatten(kernel.clone()) {
            Ok((flat, frame)) => SurfaceCutState::planar(surface, flat, frame, meshes.add(mesh)),
            Err(Flatten::Curved) => SurfaceCutState::curved(surface, kernel, meshes.add(mesh)),
            Err(Flatten::Invalid(why)) => {
                reject(RejectReason::BadMesh(why), &mut commands, &mut rejected);
                continue;
            }
        };
        commands
            .entity(e)
            .insert((Mesh3d(state.mesh.clone()), state));
    }
}

/// Turns each scalpel's blade into each surface's frame: for a flat surface,
/// where it crosses the plane, or that it does not; for a curved one, the
/// blade itself in the surface's local coordinates (the surface cutter runs
/// the sweep solve against its hierarchy of triangles). Ends the contact of
/// despawned scalpels.
pub(crate) fn sweep(
    scalpels: Query<(Entity, &Scalpel)>,
    mut surfaces: Query<(Entity, &mut SurfaceCutState)>,
    transforms: TransformHelper,
) {
    for (surface, mut state) in &mut surfaces {
        let Ok(surface_global) = transforms.compute_global_transform(surface) else {
            continue;
        };
        let to_local = surface_global.affine().inverse();
        let frame = state.frame;
        let mut pending = Vec::new();
        for (scalpel, blade) in &scalpels {
            let Ok(g) = transforms.compute_global_transform(scalpel) else {
                continue;
            };
            let head = to_local.transform_point3(g.transform_point(Vec3::ZERO));
            let tail = to_local.transform_point3(g.transform_point(Vec3::NEG_Y * blade.length));
            if let SurfaceEngine::Surface(_) = state.engine {
                pending.push((
                    scalpel,
                    Probe::Blade(Blade::new(head.as_dvec3(), tail.as_dvec3())),
                ));
                continue;
            }
            let (h, t) = (
                frame.to_plane(head.as_dvec3()),
                frame.to_plane(tail.as_dvec3()),
            );
            let crosses = (h.z <= 0.0 && t.z >= 0.0 || h.z >= 0.0 && t.z <= 0.0)
                && !(h.z == 0.0 && t.z == 0.0);
            let hit = crosses.then(|| {
                let s = if h.z == t.z { 0.0 } else { h.z / (h.z - t.z) };
                (h + (t - h) * s).truncate()
            });
            pending.push((scalpel, Probe::Point(hit)));
        }
        // Scalpels despawned: the one in contact, and any a cutter of several
        // scalpels follows.
        let followed = state
            .contact
            .into_iter()
            .chain(state.blade_tracks.iter().map(|t| t.0))
            .chain(state.tracks.iter().map(|t| t.0));
        for e in followed {
            if !scalpels.contains(e) && !pending.contains(&(e, Probe::Gone)) {
                pending.push((e, Probe::Gone));
            }
        }
        state.pending = pending;
    }
}

/// Runs the cutters on what the sweep found. Every cutter of this crate
/// (Delaunay or subdivision, flat or curved) follows every scalpel at once,
/// each with its own incisions (§5.3.2). A cutter of one scalpel would follow
/// one at a time: the first that enters the mesh takes the contact. On a
/// flat surface it keeps it until its blade leaves the plane (so that after
/// an exit the cutter still sees it, for the forbidden edges and for entering
/// again through the far side of an earlier incision); on a curved surface
/// until the incision has ended and the forbidden edges of its exit are
/// cleared.
///
/// Each incision that starts or ends is announced with its scalpel and its
/// number.
pub(crate) fn remesh(
    mut surfaces: Query<(Entity, &mut SurfaceCutState)>,
    mut started: MessageWriter<IncisionStarted>,
    mut finished: MessageWriter<IncisionFinished>,
    mut rejected: MessageWriter<CutRejected>,
) {
    for (surface, mut state) in &mut surfaces {
        let state = &mut *state;
        let pending = std::mem::take(&mut state.pending);
        for (scalpel, probe) in pending {
            let before = state.incisions().len();
            let report = match probe {
                Probe::Gone | Probe::Point(None) => forget(state, scalpel),
                Probe::Point(Some(p)) => move_point(state, surface, scalpel, p, &mut rejected),
                Probe::Blade(b) => move_blade(state, surface, scalpel, b, &mut rejected),
            };
            let Some(report) = report else { continue };
            // Every incision made in this call is this scalpel's; one that
            // ended in it may be another's (met by this one, Figure 5.13).
            for k in before..state.incisions().len() {
                state.owners.push(scalpel);
                state.open.push(IncisionId(k as u32));
                started.write(IncisionStarted {
                    surface,
                    scalpel,
                    incision: IncisionId(k as u32),
                });
            }
            let records = match &state.engine {
                SurfaceEngine::Planar(c) => c.incisions(),
                SurfaceEngine::Surface(c) => c.incisions(),
            };
            let owners = &state.owners;
            state.open.retain(|&id| {
                let done = records[id.index()].finished;
                if done {
                    finished.write(IncisionFinished {
                        surface,
                        scalpel: owners[id.index()],
                        incision: id,
                    });
                }
                !done
            });
            if !report.events.is_empty() || report.active.is_some() {
                state.dirty = true;
            }
        }
    }
}

/// The scalpel left (its blade off a flat surface's plane, or despawned).
fn forget(state: &mut SurfaceCutState, scalpel: Entity) -> Option<StepReport> {
    state.tracks.retain(|(e, _)| *e != scalpel);
    state.blade_tracks.retain(|(e, _)| *e != scalpel);
    state.busy_reported.retain(|&e| e != scalpel);
    match &mut state.engine {
        SurfaceEngine::Surface(c) if c.several_scalpels() => {
            return Some(c.lift_scalpel(scalpel_id(scalpel)));
        }
        SurfaceEngine::Planar(c) if c.several_scalpels() => {
            return Some(c.lift_scalpel(scalpel_id(scalpel)));
        }
        _ => {}
    }
    if state.contact != Some(scalpel) {
        return None;
    }
    state.contact = None;
    Some(match &mut state.engine {
        SurfaceEngine::Planar(c) => c.lift(),
        SurfaceEngine::Surface(c) => c.lift(),
    })
}

/// Reports (once) a scalpel that would enter while another one cuts.
fn busy(
    state: &mut SurfaceCutState,
    surface: Entity,
    scalpel: Entity,
    cutting: Entity,
    rejected: &mut MessageWriter<CutRejected>,
) {
    if !state.busy_reported.contains(&scalpel) {
        state.busy_reported.push(scalpel);
        warn!(
            "bevy_incision: scalpel {scalpel} enters surface {surface} while scalpel {cutting} cuts it; ignored"
        );
        rejected.write(CutRejected {
            surface,
            scalpel: Some(scalpel),
            reason: RejectReason::Busy { cutting },
        });
    }
}

fn move_point(
    state: &mut SurfaceCutState,
    surface: Entity,
    scalpel: Entity,
    p: glam::DVec2,
    rejected: &mut MessageWriter<CutRejected>,
) -> Option<StepReport> {
    let SurfaceEngine::Planar(cutter) = &mut state.engine else {
        return None;
    };
    let last = state.tracks.iter().position(|(e, _)| *e == scalpel);
    let previous = last.map(|i| state.tracks[i].1);
    match last {
        Some(i) => state.tracks[i].1 = p,
        None => state.tracks.push((scalpel, p)),
    }
    if cutter.several_scalpels() {
        return Some(cutter.move_scalpel_of(scalpel_id(scalpel), p));
    }
    if state.contact == Some(scalpel) {
        return Some(cutter.move_scalpel(p));
    }
    let q = previous?;
    if !cutter.enters(q, p) {
        return None;
    }
    if let Some(c) = state.contact {
        busy(state, surface, scalpel, c, rejected);
        return None;
    }
    state.contact = Some(scalpel);
    cutter.lift();
    cutter.move_scalpel(q);
    Some(cutter.move_scalpel(p))
}

fn move_blade(
    state: &mut SurfaceCutState,
    surface: Entity,
    scalpel: Entity,
    b: Blade,
    rejected: &mut MessageWriter<CutRejected>,
) -> Option<StepReport> {
    let SurfaceEngine::Surface(cutter) = &mut state.engine else {
        return None;
    };
    let last = state.blade_tracks.iter().position(|(e, _)| *e == scalpel);
    let previous = last.map(|i| state.blade_tracks[i].1);
    match last {
        Some(i) => state.blade_tracks[i].1 = b,
        None => state.blade_tracks.push((scalpel, b)),
    }
    if cutter.several_scalpels() {
        return Some(cutter.move_blade_of(scalpel_id(scalpel), b));
    }
    let report = if state.contact == Some(scalpel) {
        cutter.move_blade(b)
    } else {
        let q = previous?;
        if !cutter.enters(q, b) {
            return None;
        }
        if let Some(c) = state.contact {
            busy(state, surface, scalpel, c, rejected);
            return None;
        }
        state.contact = Some(scalpel);
        cutter.lift();
        cutter.move_blade(q);
        cutter.move_blade(b)
    };
    if !cutter.holds_contact() {
        state.contact = None;
        state.busy_reported.clear();
    }
    Some(report)
}

/// The cutter's name for a scalpel entity.
pub(crate) fn scalpel_id(scalpel: Entity) -> ScalpelId {
    ScalpelId(scalpel.to_bits())
}

/// Writes changed surfaces back into their mesh assets: whole the first
/// time, then only the triangles and vertices the cut changed (see
/// [`Mirror`]).
pub(crate) fn regenerate(
    mut surfaces: Query<(Entity, &mut SurfaceCutState)>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut remeshed: MessageWriter<SurfaceRemeshed>,
) {
    for (surface, mut state) in &mut surfaces {
        if !state.dirty {
            continue;
        }
        let Some(mut mesh) = meshes.get_mut(&state.mesh) else {
            continue;
        };
        let changed = state.take_mirror_changes();
        let state = &mut *state;
        state.dirty = false;
        let frame = state.frame;
        let rim = &state.rim;
        let look = Look {
            place: |p| frame.to_local(p),
            opening: state.opening,
            keep: |v| rim.contains(&v),
        };
        let kernel = match &state.engine {
            SurfaceEngine::Planar(c) => c.mesh(),
            SurfaceEngine::Surface(c) => c.mesh(),
        };
        let written = match &mut state.mirror {
            Some(mirror) => mirror.update(kernel, &mut mesh, changed, &look),
            None => Mirror::build(kernel, &mut mesh, &look).map(|m| {
                state.mirror = Some(m);
            }),
        };
        if let Err(err) = written {
            warn!(
                "bevy_incision: cannot write the cut of entity {surface} into its mesh: {err}; \
                 keep the mesh in the main world (RenderAssetUsages::default())"
            );
            state.mirror = None;
            continue;
        }
        let min_angle_deg = state
            .mirror
            .as_ref()
            .map_or(f64::INFINITY, Mirror::smallest_angle_deg);
        remeshed.write(SurfaceRemeshed {
            surface,
            triangles: kernel.face_count(),
            min_angle_deg,
        });
    }
}
