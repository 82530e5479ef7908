//! The plugin's systems: thin conversions between the ECS and the cutters.

use super::components::{
    CutOrigin, CuttableSurface, Observed, PlaneFrame, Scalpel, ScalpelSlot, SurfaceChunk,
    SurfaceCutState, SurfaceEngine, Uncuttable,
};
use super::messages::{
    CutRejected, IncisionFinished, IncisionStarted, RejectReason, SurfaceRemeshed, SurfaceRepaired,
};
use super::mirror::{Look, Mirror};
use super::record::{PlayCut, RecordCut};
use super::walls::{self, WoundLook, WoundWall};
use crate::cut::{Blade, IncisionId, ScalpelId};
use bevy::asset::{AssetServer, Assets, LoadState, RenderAssetUsages};
use bevy::ecs::component::ComponentId;
use bevy::ecs::entity::Entity;
use bevy::ecs::hierarchy::ChildOf;
use bevy::ecs::lifecycle::{Remove, RemovedComponents};
use bevy::ecs::message::MessageWriter;
use bevy::ecs::observer::On;
use bevy::ecs::query::{With, Without};
use bevy::ecs::reflect::AppTypeRegistry;
use bevy::ecs::system::Command;
use bevy::ecs::system::{Commands, Query, Res, ResMut, SystemParam};
use bevy::ecs::world::World;
use bevy::log::warn;
use bevy::math::Vec3;
use bevy::mesh::skinning::SkinnedMesh;
use bevy::mesh::{Mesh, Mesh3d, PrimitiveTopology};
use bevy::time::Time;
use bevy::transform::components::Transform;
use bevy::transform::helper::TransformHelper;
use glam::DVec2;

/// Where the plugin announces incisions: each as a message and as an event
/// triggered on the surface entity, in order.
#[derive(SystemParam)]
pub(crate) struct Outbox<'w, 's> {
    commands: Commands<'w, 's>,
    started: MessageWriter<'w, IncisionStarted>,
    finished: MessageWriter<'w, IncisionFinished>,
}

impl Outbox<'_, '_> {
    fn start(&mut self, ev: IncisionStarted) {
        self.started.write(ev);
        self.commands.trigger(ev);
    }

    fn finish(&mut self, ev: IncisionFinished) {
        self.finished.write(ev);
        self.commands.trigger(ev);
    }

    /// Ends (in the messages) every incision of `state` still open: the
    /// surface is reset, restored, removed or despawned.
    pub(crate) fn finish_open(&mut self, surface: Entity, state: &mut SurfaceCutState) {
        for id in std::mem::take(&mut state.open) {
            let scalpel = state.scalpel_entity(state.owners[id.index()]);
            self.finish(IncisionFinished {
                surface,
                scalpel,
                incision: id,
            });
        }
    }
}

/// Drops the cutting state of entities whose [`CuttableSurface`] was removed;
/// their mesh stays as cut (inserting the component again starts over from
/// the mesh the user gave).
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

/// A surface's cutting state goes (the component removed, or the entity
/// despawned): its open incisions end.
///
/// A surface drawn in chunks is drawn whole again by its own mesh, as cut,
/// and its chunk entities go.
pub(crate) fn finish_dropped_incisions(
    ev: On<Remove, SurfaceCutState>,
    mut states: Query<&mut SurfaceCutState>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut commands: Commands,
    mut out: Outbox,
) {
    if let Ok(mut state) = states.get_mut(ev.entity) {
        out.finish_open(ev.entity, &mut state);
        if state.chunks.is_empty() {
            return;
        }
        if let (Some(mirror), Some(mut mesh)) = (&state.mirror, meshes.get_mut(&state.mesh))
            && let Err(err) = mirror.write_whole(&mut mesh, state.carried.as_ref())
        {
            warn!(
                "bevy_incision: cannot write the cut of entity {} whole: {err}",
                ev.entity
            );
        }
        for (_, child) in state.chunks.drain(..) {
            if let Ok(mut c) = commands.get_entity(child) {
                c.try_despawn();
            }
        }
    }
}

/// Cuttable surfaces not yet seen (no state, not refused).
type NewSurfaces = (Without<SurfaceCutState>, Without<Uncuttable>);

/// Refuses a surface: a warning, a [`CutRejected`] message and event, and
/// [`Uncuttable`] on it.
fn reject(
    e: Entity,
    reason: RejectReason,
    commands: &mut Commands,
    rejected: &mut MessageWriter<CutRejected>,
) {
    let text = match &reason {
        RejectReason::BadMesh(why)
        | RejectReason::LoadFailed(why)
        | RejectReason::BadTrajectory(why) => why.clone(),
    };
    warn!("bevy_incision: entity {e} cannot be cut: {text}");
    let message = CutRejected {
        surface: e,
        scalpel: None,
        reason,
    };
    rejected.write(message.clone());
    commands.trigger(message);
    commands.entity(e).insert(Uncuttable(text));
}

/// Builds the cutting state of newly seen surfaces once their mesh has
/// loaded (or refuses one whose mesh failed to load), and gives each its own
/// copy of the mesh asset. A surface that had a copy before (its
/// [`CuttableSurface`] removed and inserted again) starts over from the
/// mesh the user gave, in the same copy.
pub(crate) fn init_surfaces(
    mut commands: Commands,
    surfaces: Query<(Entity, &CuttableSurface, &Mesh3d, Option<&CutOrigin>), NewSurfaces>,
    mut meshes: ResMut<Assets<Mesh>>,
    server: Option<Res<AssetServer>>,
    mut rejected: MessageWriter<CutRejected>,
    mut repaired_messages: MessageWriter<SurfaceRepaired>,
) {
    for (e, surface, mesh3d, origin) in &surfaces {
        let (source, mesh, copy) = match origin {
            Some(o) if o.copy == mesh3d.0 => (
                o.original.clone(),
                Some((*o.source).clone()),
                Some(o.copy.clone()),
            ),
            _ => (mesh3d.0.clone(), meshes.get(&mesh3d.0).cloned(), None),
        };
        let Some(mesh) = mesh else {
            if let Some(server) = &server
                && let Some(LoadState::Failed(err)) = server.get_load_state(&source)
            {
                let name = server
                    .get_path(&source)
                    .map_or_else(|| format!("{:?}", source.id()), |p| p.to_string());
                let why = format!("the mesh asset \"{name}\" failed to load: {err}");
                reject(
                    e,
                    RejectReason::LoadFailed(why),
                    &mut commands,
                    &mut rejected,
                );
            }
            continue;
        };
        // Repaired if it must be (once: a surface built again starts from
        // the repaired copy, and says nothing more).
        let prepared = match super::convert::prepare_bevy_mesh(&mesh) {
            Ok(p) => p,
            Err(why) => {
                let why = why.to_string();
                reject(e, RejectReason::BadMesh(why), &mut commands, &mut rejected);
                continue;
            }
        };
        let mesh = match prepared.repaired {
            Some((repaired, report)) => {
                if origin.is_none_or(|o| o.copy != mesh3d.0) {
                    warn!(
                        "bevy_incision: the mesh of entity {e} was repaired before cutting: \
                         {report}; the repaired mesh is drawn and cut"
                    );
                    let message = SurfaceRepaired { surface: e, report };
                    repaired_messages.write(message.clone());
                    commands.trigger(message);
                }
                repaired
            }
            None => mesh,
        };
        let mut state = match SurfaceCutState::build_prepared(
            surface,
            &mesh,
            prepared.kernel,
            source.clone(),
        ) {
            Ok(state) => state,
            Err(why) => {
                reject(e, RejectReason::BadMesh(why), &mut commands, &mut rejected);
                continue;
            }
        };
        // The plugin's own copy stays readable in the main world, where
        // Regenerate writes the cut into it.
        let mut own = mesh.clone();
        own.asset_usage |= RenderAssetUsages::MAIN_WORLD;
        let copy = match copy {
            Some(h) if meshes.insert(&h, own.clone()).is_ok() => h,
            _ => meshes.add(own),
        };
        state.mesh = copy.clone();
        commands.entity(e).insert((
            Mesh3d(copy.clone()),
            CutOrigin {
                original: source,
                copy,
                source: std::sync::Arc::new(mesh),
            },
            state,
        ));
    }
}

/// The blade of each scalpel in the local coordinates of each surface (the
/// surface cutter runs the sweep solve against its hierarchy of triangles;
/// for a flat surface [`step`] takes where it crosses the plane), in the
/// order the surface first saw the scalpels, and the despawn of scalpels it
/// followed. A surface playing a [`PlayCut`] takes its blades from that.
pub(crate) fn sweep(
    scalpels: Query<(Entity, &Scalpel)>,
    mut surfaces: Query<(Entity, &mut SurfaceCutState), Without<PlayCut>>,
    transforms: TransformHelper,
) {
    for (surface, mut state) in &mut surfaces {
        let Ok(surface_global) = transforms.compute_global_transform(surface) else {
            continue;
        };
        let to_local = surface_global.affine().inverse();
        let state = &mut *state;
        let mut pending = Vec::new();
        for (scalpel, blade) in &scalpels {
            let Ok(g) = transforms.compute_global_transform(scalpel) else {
                continue;
            };
            let head = to_local.transform_point3(g.transform_point(Vec3::ZERO));
            let tail = to_local.transform_point3(g.transform_point(Vec3::NEG_Y * blade.length));
            let index = match state
                .scalpels
                .iter()
                .position(|s| s.entity == Some(scalpel))
            {
                Some(i) => i,
                None => {
                    state.scalpels.push(ScalpelSlot {
                        entity: Some(scalpel),
                        active: false,
                        held_off: false,
                    });
                    state.scalpels.len() - 1
                }
            };
            // On a deforming surface, the blade on the surface's own shape.
            let (head, tail) = match (&state.skin, &state.deformation) {
                (Some(s), _) => {
                    s.blade_to_reference(&state.skin_pose, head.as_dvec3(), tail.as_dvec3())
                }
                (None, Some(d)) => d.blade_to_reference(head.as_dvec3(), tail.as_dvec3()),
                (None, None) => (head.as_dvec3(), tail.as_dvec3()),
            };
            pending.push((index, Observed::Blade(Blade::new(head, tail))));
        }
        for (i, slot) in state.scalpels.iter().enumerate() {
            if slot.active && slot.entity.is_some_and(|e| !scalpels.contains(e)) {
                pending.push((i, Observed::Gone));
            }
        }
        pending.sort_by_key(|&(i, _)| i);
        state.pending = pending;
    }
}

/// Runs the cutters on what the sweep found, and records it. Every cutter
/// of this crate (Delaunay or subdivision, flat or curved) follows every
/// scalpel at once, each with its own incisions (§5.3.2). Each incision that
/// starts or ends is announced with its scalpel and its number.
pub(crate) fn remesh(
    mut surfaces: Query<(Entity, &mut SurfaceCutState, Option<&mut RecordCut>)>,
    time: Option<Res<Time>>,
    mut out: Outbox,
) {
    let dt = time.map_or(0.0, |t| t.delta_secs_f64());
    for (surface, mut state, record) in &mut surfaces {
        let state = &mut *state;
        if !state.open.is_empty() {
            state.seconds += dt;
            state.rescore = true;
        }
        let pending = std::mem::take(&mut state.pending);
        for &(index, observed) in &pending {
            step(state, surface, index, observed, &mut out);
        }
        if let Some(mut record) = record {
            record.push(&pending);
        }
    }
}

/// Where a blade (in a flat surface's local coordinates) crosses the plane
/// of `frame`, in plane coordinates: the point scalpel of the paper's 2D
/// case.
fn plane_crossing(frame: &PlaneFrame, b: Blade) -> Option<DVec2> {
    let (h, t) = (frame.to_plane(b.head), frame.to_plane(b.tip));
    let crosses =
        (h.z <= 0.0 && t.z >= 0.0 || h.z >= 0.0 && t.z <= 0.0) && !(h.z == 0.0 && t.z == 0.0);
    crosses.then(|| {
        let s = if h.z == t.z { 0.0 } else { h.z / (h.z - t.z) };
        (h + (t - h) * s).truncate()
    })
}

/// One cutter call for scalpel `index` of a surface, and its bookkeeping:
/// the incisions it started (this scalpel's) and ended (perhaps another's,
/// met by this one, Figure 5.13), the strokes, and whether the mesh must be
/// written again. A lift of a scalpel that is not cutting calls nothing.
pub(crate) fn step(
    state: &mut SurfaceCutState,
    surface: Entity,
    index: usize,
    observed: Observed,
    out: &mut Outbox,
) {
    let id = ScalpelId(index as u64);
    let before = state.incisions().len();
    let was_cutting = state.open.iter().any(|k| state.owners[k.index()] == index);
    let frame = state.frame;
    let slot = &mut state.scalpels[index];
    let point = match (&state.engine, observed) {
        (SurfaceEngine::Planar(_), Observed::Blade(b)) => plane_crossing(&frame, b),
        _ => None,
    };
    if slot.held_off {
        let in_skin = match (&mut state.engine, observed) {
            (SurfaceEngine::Planar(_), Observed::Blade(_)) => point.is_some(),
            (SurfaceEngine::Surface(c), Observed::Blade(b)) => c.touches(b),
            (_, Observed::Gone) => false,
        };
        if in_skin {
            return;
        }
        slot.held_off = false;
    }
    let report = match (&mut state.engine, observed) {
        (SurfaceEngine::Planar(c), Observed::Blade(_)) if point.is_some() => {
            slot.active = true;
            c.move_scalpel_of(id, point.unwrap_or_default())
        }
        (SurfaceEngine::Surface(c), Observed::Blade(b)) => {
            slot.active = true;
            c.move_blade_of(id, b)
        }
        _ if !slot.active => return,
        (SurfaceEngine::Planar(c), _) => {
            slot.active = false;
            c.lift_scalpel(id)
        }
        (SurfaceEngine::Surface(c), _) => {
            slot.active = false;
            c.lift_scalpel(id)
        }
    };
    let scalpel = state.scalpel_entity(index);
    let after = state.incisions().len();
    for k in before..after {
        let incision = IncisionId(k as u32);
        state.owners.push(index);
        state.open.push(incision);
        out.start(IncisionStarted {
            surface,
            scalpel,
            incision,
        });
    }
    if after > before && !was_cutting {
        state.strokes += 1;
    }
    let records = match &state.engine {
        SurfaceEngine::Planar(c) => c.incisions(),
        SurfaceEngine::Surface(c) => c.incisions(),
    };
    let mut ended = Vec::new();
    state.open.retain(|&k| {
        let done = records[k.index()].finished;
        if done {
            ended.push(k);
        }
        !done
    });
    for incision in ended {
        let scalpel = state.scalpel_entity(state.owners[incision.index()]);
        out.finish(IncisionFinished {
            surface,
            scalpel,
            incision,
        });
    }
    if !report.events.is_empty() || report.active.is_some() {
        state.dirty = true;
        state.rescore = true;
    }
}

/// Writes changed surfaces back into their mesh assets: whole the first
/// time, then only the triangles and vertices the cut changed, in the chunks
/// that hold them (see [`Mirror`]); a chunk seen for the first time gets a
/// mesh asset and a child entity ([`SurfaceChunk`]).
pub(crate) fn regenerate(
    mut commands: Commands,
    mut surfaces: Query<(Entity, &mut SurfaceCutState, Option<&WoundLook>)>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut remeshed: MessageWriter<SurfaceRemeshed>,
) {
    for (surface, mut state, wound_look) in &mut surfaces {
        if !state.dirty && state.walls.stale {
            // Reset: the walls go with the cut.
            state.walls.stale = false;
            if let Some(mut mesh) = state.walls.mesh.as_ref().and_then(|h| meshes.get_mut(h)) {
                let usage = mesh.asset_usage;
                *mesh = walls::new_mesh(usage);
            }
        }
        if !state.dirty || !meshes.contains(&state.mesh) {
            continue;
        }
        let changed = state.take_mirror_changes();
        let state = &mut *state;
        // With walls: the faces this frame changed, where the walls are made
        // again.
        let wall_faces = if state.walls.enabled {
            changed.clone()
        } else {
            Vec::new()
        };
        state.touched.extend(changed.iter().copied());
        state.dirty = false;
        let frame = state.frame;
        let look = Look {
            place: |p| frame.to_local(p),
            opening: state.opening,
            // Only the sides of incisions part (`walls::parted`).
            keep: |_| false,
            carried: state.carried.as_ref(),
        };
        let kernel = match &state.engine {
            SurfaceEngine::Planar(c) => c.mesh(),
            SurfaceEngine::Surface(c) => c.mesh(),
        };
        let built = state.mirror.is_none();
        let mirror = match &mut state.mirror {
            Some(mirror) => {
                mirror.update(kernel, changed, &look);
                mirror
            }
            None => state
                .mirror
                .insert(Mirror::build(kernel, &look, state.chunk_triangles)),
        };
        let posed = state.deformation.as_ref().filter(|_| state.render_deformed);
        let mut which = mirror.take_changed_chunks();
        if posed.is_some() {
            which = (0..mirror.chunk_count()).collect();
        }
        let usage = meshes
            .get(&state.mesh)
            .map_or(RenderAssetUsages::default(), |m| m.asset_usage);
        let mut failed = None;
        for k in which {
            // A new chunk: its own asset, on a child entity.
            while state.chunks.len() < k {
                let mesh = Mesh::new(PrimitiveTopology::TriangleList, usage);
                let handle = meshes.add(mesh);
                let index = state.chunks.len() + 1;
                let child = commands
                    .spawn((
                        Mesh3d(handle.clone()),
                        SurfaceChunk { surface, index },
                        Transform::IDENTITY,
                        ChildOf(surface),
                    ))
                    .id();
                commands.queue(CopyLook {
                    from: surface,
                    to: child,
                });
                state.chunks.push((handle, child));
            }
            let handle = if k == 0 {
                &state.mesh
            } else {
                &state.chunks[k - 1].0
            };
            let Some(mut mesh) = meshes.get_mut(handle) else {
                continue;
            };
            let written = match posed {
                Some(d) => mirror.write_chunk_posed(k, kernel, &mut mesh, &look, d),
                None => mirror.write_chunk(k, &mut mesh, look.carried),
            };
            if let Err(err) = written {
                failed = Some(err);
                break;
            }
        }
        if built {
            // Chunks of an earlier build that this one does not have.
            for (handle, _) in state.chunks.iter().skip(mirror.chunk_count().max(1) - 1) {
                if let Some(mut mesh) = meshes.get_mut(handle) {
                    *mesh = Mesh::new(PrimitiveTopology::TriangleList, usage);
                }
            }
        }
        if let Some(err) = failed {
            warn!(
                "bevy_incision: cannot write the cut of entity {surface} into its mesh: {err}; \
                 keep the mesh in the main world (RenderAssetUsages::default())"
            );
            state.mirror = None;
            continue;
        }
        if state.walls.enabled {
            let reference = match &state.engine {
                SurfaceEngine::Planar(_) => None,
                SurfaceEngine::Surface(c) => c.reference(),
            };
            // A mirror built this frame: the walls from nothing.
            state
                .walls
                .update(kernel, reference, (!built).then_some(&wall_faces[..]));
            let drawn = DrawnWalls {
                surface,
                look_from: wound_look.map(|l| l.0),
                mirror,
                carried: state.carried.as_ref(),
                frame,
                posed,
                usage,
            };
            if let Err(err) = drawn.write(&mut state.walls, &mut commands, &mut meshes) {
                warn!("bevy_incision: cannot write the wound walls of entity {surface}: {err}");
            }
        }
        let min_angle_deg = mirror.smallest_angle_deg();
        remeshed.write(SurfaceRemeshed {
            surface,
            triangles: kernel.face_count(),
            min_angle_deg,
        });
    }
}

/// What the wound walls of a surface are drawn with, this frame.
struct DrawnWalls<'a> {
    surface: Entity,
    /// The entity of the surface's [`WoundLook`], if any.
    look_from: Option<Entity>,
    mirror: &'a Mirror,
    carried: Option<&'a super::attributes::Carried>,
    frame: PlaneFrame,
    posed: Option<&'a crate::cut::deformation::Deformation>,
    usage: RenderAssetUsages,
}

impl DrawnWalls<'_> {
    /// Writes the walls as built into their mesh, making the child entity
    /// ([`WoundWall`]) and its asset at the first walls.
    fn write(
        &self,
        walls: &mut walls::WallsState,
        commands: &mut Commands,
        meshes: &mut Assets<Mesh>,
    ) -> Result<(), bevy::mesh::MeshAccessError> {
        if walls.mesh.is_none() {
            if walls.walls.is_empty() {
                return Ok(());
            }
            let handle = meshes.add(walls::new_mesh(self.usage));
            let child = commands
                .spawn((
                    Mesh3d(handle.clone()),
                    WoundWall {
                        surface: self.surface,
                    },
                    Transform::IDENTITY,
                    ChildOf(self.surface),
                ))
                .id();
            // The surface's look (and skinning), then the wound's own.
            commands.queue(CopyLook {
                from: self.surface,
                to: child,
            });
            if let Some(from) = self.look_from {
                commands.queue(CopyLook { from, to: child });
            }
            walls.mesh = Some(handle);
            walls.entity = Some(child);
        }
        let Some(mut mesh) = walls.mesh.as_ref().and_then(|h| meshes.get_mut(h)) else {
            return Ok(());
        };
        let frame = self.frame;
        let pose = self.posed.map(|d| {
            move |v: crate::mesh::VertexId, p: glam::DVec3| match self.mirror.source_triangle(v) {
                Some(t) if t < d.len() => d.forward(t).transform_point3(p),
                _ => p,
            }
        });
        walls::write(
            walls,
            |p| frame.to_local(p),
            pose.as_ref()
                .map(|f| f as &dyn Fn(crate::mesh::VertexId, glam::DVec3) -> glam::DVec3),
            self.mirror,
            self.carried,
            &mut mesh,
            // Posed, every vertex moves: the walls are written whole, as the
            // surface's chunks are.
            self.posed.is_some(),
        )
    }
}

/// Copies the rendering components of a surface onto one of its chunk
/// entities (see [`SurfaceChunk`]), by their registered type: the material
/// whatever its type, skinning, shadow and layer settings.
struct CopyLook {
    from: Entity,
    to: Entity,
}

/// The components [`CopyLook`] copies, by type name (without generics).
const LOOK: &[&str] = &[
    "MeshMaterial3d",
    "SkinnedMesh",
    "NotShadowCaster",
    "NotShadowReceiver",
    "TransmittedShadowReceiver",
    "RenderLayers",
    "MeshTag",
    "Wireframe",
    "NoWireframe",
    "WireframeColor",
    "NoFrustumCulling",
];

impl Command for CopyLook {
    type Out = ();
    fn apply(self, world: &mut World) {
        let (Ok(from), true) = (
            world.get_entity(self.from),
            world.get_entity(self.to).is_ok(),
        ) else {
            return;
        };
        let ids: Vec<ComponentId> = {
            let registry = world.resource::<AppTypeRegistry>().read();
            from.archetype()
                .components()
                .iter()
                .copied()
                .filter(|&id| {
                    let t = world
                        .components()
                        .get_info(id)
                        .and_then(|info| info.type_id());
                    // (Skinning is known here even when not registered.)
                    t == Some(std::any::TypeId::of::<SkinnedMesh>())
                        || t.and_then(|t| registry.get(t)).is_some_and(|r| {
                            LOOK.contains(&r.type_info().type_path_table().ident().unwrap_or(""))
                        })
                })
                .collect()
        };
        if ids.is_empty() {
            return;
        }
        world.entity_mut(self.from).clone_with_opt_in(self.to, |b| {
            b.without_required_components(|b| {
                b.allow_by_ids(ids);
            });
        });
    }
}
