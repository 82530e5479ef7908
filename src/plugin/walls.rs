//! The wound walls drawn ([`crate::cut::walls`]): after a frame that cut,
//! the walls of the surface's incisions are made again where the frame
//! changed the cut ([`LiveWalls::update`], from the vertices of the faces
//! it changed) and written, slot by slot, into a mesh of their own on a
//! child entity of the surface ([`WoundWall`]), which takes its look from
//! the surface or from the entity a [`WoundLook`] names. A frame costs what
//! it changed, not the incisions' length or the mesh's size.

use super::attributes::{Carried, copy_element, empty_like};
use super::mirror::Mirror;
use crate::cut::walls::{LiveWalls, WallParams};
use crate::mesh::reference::ReferenceSurface;
use crate::mesh::{SurfaceMesh, VertexId};
use bevy::asset::RenderAssetUsages;
use bevy::ecs::prelude::*;
use bevy::mesh::{Indices, Mesh, MeshAccessError, PrimitiveTopology, VertexAttributeValues};
use bevy::reflect::Reflect;
use glam::DVec3;

/// The child entity that draws a surface's wound walls (one per surface,
/// made at its first incision that opens). It has a `Mesh3d` of its own and
/// the surface's look (material, skinning, shadows, layers), or that of the
/// entity a [`WoundLook`] on the surface names.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct WoundWall {
    /// The surface entity (the walls' parent).
    pub surface: Entity,
}

/// On a cuttable surface: the entity whose look (its `MeshMaterial3d` of
/// any material type, shadow and layer settings) the wound walls take
/// instead of the surface's own, so that a game gives the inside of a wound
/// a material of its own. The entity needs no mesh; it is not drawn.
///
/// ```
/// # use bevy::prelude::*;
/// # use bevy_incision::prelude::*;
/// # fn spawn(mut commands: Commands, skin: Handle<Mesh>) {
/// // let wound = commands.spawn(MeshMaterial3d(materials.add(Color::srgb(0.55, 0.05, 0.05)))).id();
/// let wound = commands.spawn_empty().id();
/// commands.spawn((Mesh3d(skin), CuttableSurface::default(), WoundLook(wound)));
/// # }
/// ```
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct WoundLook(pub Entity);

/// A surface's walls: how they are made, and where they are drawn.
#[derive(Debug, Default)]
pub(crate) struct WallsState {
    /// Whether the surface has walls at all ([`CuttableSurface::walls`](super::CuttableSurface::walls)).
    pub enabled: bool,
    pub params: WallParams,
    /// The walls, kept up to date step by step.
    pub walls: LiveWalls,
    /// The child entity and its mesh asset, once made.
    pub entity: Option<Entity>,
    pub mesh: Option<bevy::asset::Handle<Mesh>>,
    /// The walls must be emptied though the surface did not change (after
    /// a reset).
    pub stale: bool,
    /// How many of the walls' slots their mesh holds (three vertices each).
    pub drawn: usize,
}

impl WallsState {
    /// The walls of the incisions of `kernel` after a step that changed the
    /// faces `changed` (`None`: from nothing).
    pub(crate) fn update(
        &mut self,
        kernel: &SurfaceMesh,
        reference: Option<&ReferenceSurface>,
        changed: Option<&[crate::mesh::FaceId]>,
    ) {
        match (self.enabled, changed) {
            (false, _) => self.walls = LiveWalls::default(),
            (true, Some(faces)) => self.walls.update_from_faces(kernel, reference, faces),
            (true, None) => self.walls = LiveWalls::build(kernel, &self.params, reference),
        }
    }
}

/// Whether a closed kernel mesh faces into its body (its signed volume is
/// negative): an inside-out export, whose walls must go along its normals.
pub(crate) fn faces_inward(mesh: &SurfaceMesh) -> bool {
    if !mesh.is_closed() {
        return false;
    }
    let volume: f64 = mesh
        .faces()
        .map(|f| {
            let [a, b, c] = mesh.face_positions(f);
            a.dot(b.cross(c))
        })
        .sum();
    volume < 0.0
}

/// Writes the walls into `mesh`, three vertices a slot of the walls
/// ([`LiveWalls::slots`]; an empty slot is a triangle folded to a point):
/// positions (mapped by `place`, and posed by `pose` when the surface is
/// drawn deformed), normals into the wound, texture coordinates, and every
/// attribute the surface carries but its normals (joint weights, colours,
/// tangents), taken from the side vertex each wall vertex hangs from as the
/// mirror wrote it. Only the slots a step changed are written, in place,
/// unless `whole` (or the mesh does not hold the walls yet): then the mesh
/// is made again.
pub(crate) fn write(
    state: &mut WallsState,
    place: impl Fn(DVec3) -> DVec3,
    pose: Option<&dyn Fn(VertexId, DVec3) -> DVec3>,
    mirror: &Mirror,
    carried: Option<&Carried>,
    mesh: &mut Mesh,
    whole: bool,
) -> Result<(), MeshAccessError> {
    let changed = state.walls.take_changed_slots();
    let slots = state.walls.slots();
    let n = slots.len();
    let held = mesh
        .try_attribute_option(Mesh::ATTRIBUTE_POSITION)?
        .map_or(0, |a| a.len());
    let has = mesh
        .try_attribute_option(Mesh::ATTRIBUTE_POSITION)?
        .is_some();
    let whole = whole || !has || held != 3 * state.drawn || state.drawn > n;
    let write: Vec<u32> = if whole {
        (0..n as u32).collect()
    } else {
        changed
    };
    let from = if whole { 0 } else { state.drawn };
    // Each vertex written: its slot's corner, or the slot's first vertex
    // where the slot is empty.
    let corner = |s: u32, k: usize| slots[s as usize].as_ref().map(|t| t.corners[k]);
    let placed = |c: &crate::cut::walls::WallCorner| {
        let p = place(c.position);
        pose.map_or(p, |f| f(c.hangs_from, p)).as_vec3().to_array()
    };
    if whole {
        *mesh = Mesh::new(PrimitiveTopology::TriangleList, mesh.asset_usage);
        mesh.try_insert_attribute(Mesh::ATTRIBUTE_POSITION, Vec::<[f32; 3]>::new())?;
        mesh.try_insert_attribute(Mesh::ATTRIBUTE_NORMAL, Vec::<[f32; 3]>::new())?;
        mesh.try_insert_attribute(Mesh::ATTRIBUTE_UV_0, Vec::<[f32; 2]>::new())?;
        mesh.try_insert_indices(Indices::U32(Vec::new()))?;
    }
    {
        let mut set3 = |id, f: &dyn Fn(&crate::cut::walls::WallCorner) -> [f32; 3]| {
            if let VertexAttributeValues::Float32x3(values) = mesh.try_attribute_mut(id)? {
                values.resize(3 * n, [0.0; 3]);
                for &s in &write {
                    let at = 3 * s as usize;
                    for k in 0..3 {
                        values[at + k] = match corner(s, k) {
                            Some(c) => f(&c),
                            None => values[at],
                        };
                    }
                }
            }
            Ok::<(), MeshAccessError>(())
        };
        set3(Mesh::ATTRIBUTE_POSITION, &placed)?;
        set3(Mesh::ATTRIBUTE_NORMAL, &|c| c.normal.as_vec3().to_array())?;
    }
    if let VertexAttributeValues::Float32x2(values) =
        mesh.try_attribute_mut(Mesh::ATTRIBUTE_UV_0)?
    {
        values.resize(3 * n, [0.0; 2]);
        for &s in &write {
            for k in 0..3 {
                if let Some(c) = corner(s, k) {
                    values[3 * s as usize + k] = c.uv.as_vec2().to_array();
                }
            }
        }
    }
    if let Some(carried) = carried {
        let (normal_at, _) = carried.normal_and_tangent();
        let any = slots
            .iter()
            .flatten()
            .next()
            .map(|t| t.corners[0].hangs_from);
        for (k, id) in carried.ids().enumerate() {
            if Some(k) == normal_at {
                continue;
            }
            let Some(first) = any.and_then(|v| mirror.extra_of(v, k)) else {
                continue;
            };
            // An attribute the walls did not have yet is written whole.
            let fresh = mesh.try_attribute_option(*id)?.is_none();
            if fresh {
                mesh.try_insert_attribute(*id, empty_like(first.0))?;
            }
            let values = mesh.try_attribute_mut(*id)?;
            let all: Vec<u32>;
            let which = if fresh {
                all = (0..n as u32).collect();
                &all
            } else {
                &write
            };
            for &s in which {
                for c in 0..3 {
                    let (src, i) = corner(s, c)
                        .and_then(|c| mirror.extra_of(c.hangs_from, k))
                        .unwrap_or(first);
                    copy_element(values, 3 * s as usize + c, src, i);
                }
            }
        }
    }
    if let Indices::U32(indices) = mesh.try_indices_mut()? {
        indices.extend((3 * from as u32)..(3 * n as u32));
    }
    state.drawn = n;
    Ok(())
}

/// A mesh asset for the walls, with the surface's asset usage.
pub(crate) fn new_mesh(usage: RenderAssetUsages) -> Mesh {
    Mesh::new(PrimitiveTopology::TriangleList, usage)
}
