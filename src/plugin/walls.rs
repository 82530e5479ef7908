//! The wound walls drawn ([`crate::cut::walls`]): after a frame that cut,
//! the walls of the surface's incisions are built again from the cut mesh
//! (in time of the incisions' length, not the mesh's size) and written
//! into a mesh of their own, on a child entity of the surface
//! ([`WoundWall`]), which takes its look from the surface or from the
//! entity a [`WoundLook`] names.

use super::attributes::{Carried, copy_element, empty_like};
use super::mirror::Mirror;
use crate::cut::walls::{WallBuffers, WallParams, WoundWalls};
use crate::mesh::SurfaceMesh;
use crate::mesh::reference::ReferenceSurface;
use bevy::asset::RenderAssetUsages;
use bevy::ecs::prelude::*;
use bevy::mesh::{Indices, Mesh, MeshAccessError, PrimitiveTopology};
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
    /// The walls as last built.
    pub walls: WoundWalls,
    /// The child entity and its mesh asset, once made.
    pub entity: Option<Entity>,
    pub mesh: Option<bevy::asset::Handle<Mesh>>,
    /// The walls must be emptied though the surface did not change (after
    /// a reset).
    pub stale: bool,
}

impl WallsState {
    /// The walls of the incisions of `kernel`, built again after a step
    /// that changed the faces round the vertices for which `changed` holds
    /// (`None`: from nothing).
    pub(crate) fn rebuild(
        &mut self,
        kernel: &SurfaceMesh,
        reference: Option<&ReferenceSurface>,
        changed: Option<&dyn Fn(crate::mesh::VertexId) -> bool>,
    ) {
        self.walls = match (self.enabled, changed) {
            (false, _) => WoundWalls::default(),
            (true, Some(changed)) => {
                WoundWalls::rebuild_after(kernel, &self.params, reference, &self.walls, changed)
            }
            (true, None) => WoundWalls::build(kernel, &self.params, reference),
        };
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

/// Writes the walls' buffers into `mesh`: positions (mapped by `place`, and
/// posed by `pose` when the surface is drawn deformed), normals into the
/// wound, texture coordinates, and every attribute the surface carries but
/// its normals (joint weights, colours, tangents), taken from the side
/// vertex each wall vertex hangs from as the mirror wrote it.
pub(crate) fn write(
    walls: &WoundWalls,
    place: impl Fn(DVec3) -> DVec3,
    pose: Option<&dyn Fn(crate::mesh::VertexId, DVec3) -> DVec3>,
    mirror: &Mirror,
    carried: Option<&Carried>,
    mesh: &mut Mesh,
) -> Result<(), MeshAccessError> {
    let WallBuffers {
        positions,
        normals,
        uvs,
        hangs_from,
        triangles,
    } = walls.buffers(&place);
    let positions: Vec<[f32; 3]> = positions
        .iter()
        .zip(&hangs_from)
        .map(|(&p, &v)| pose.map_or(p, |f| f(v, p)).as_vec3().to_array())
        .collect();
    let normals: Vec<[f32; 3]> = normals.iter().map(|n| n.as_vec3().to_array()).collect();
    let uvs: Vec<[f32; 2]> = uvs.iter().map(|uv| uv.as_vec2().to_array()).collect();
    let mut fresh = Mesh::new(PrimitiveTopology::TriangleList, mesh.asset_usage);
    fresh.try_insert_attribute(Mesh::ATTRIBUTE_POSITION, positions)?;
    fresh.try_insert_attribute(Mesh::ATTRIBUTE_NORMAL, normals)?;
    fresh.try_insert_attribute(Mesh::ATTRIBUTE_UV_0, uvs)?;
    if let Some(carried) = carried {
        let (normal_at, _) = carried.normal_and_tangent();
        for (k, id) in carried.ids().enumerate() {
            if Some(k) == normal_at {
                continue;
            }
            let Some(first) = hangs_from.iter().find_map(|&v| mirror.extra_of(v, k)) else {
                continue;
            };
            let mut values = empty_like(first.0);
            for (slot, &v) in hangs_from.iter().enumerate() {
                let (src, i) = mirror.extra_of(v, k).unwrap_or(first);
                copy_element(&mut values, slot, src, i);
            }
            fresh.try_insert_attribute(*id, values)?;
        }
    }
    fresh.try_insert_indices(Indices::U32(triangles.into_iter().flatten().collect()))?;
    *mesh = fresh;
    Ok(())
}

/// A mesh asset for the walls, with the surface's asset usage.
pub(crate) fn new_mesh(usage: RenderAssetUsages) -> Mesh {
    Mesh::new(PrimitiveTopology::TriangleList, usage)
}
