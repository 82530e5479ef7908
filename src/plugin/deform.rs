//! Cutting a surface that deforms: the game gives the plugin the surface's
//! current shape each frame ([`DeformedSurface`]); the cutter keeps working
//! on the shape the mesh had (its rest or bind pose), each blade mapped back
//! to it through the deformed triangle it meets
//! ([`crate::cut::deformation`], the reference mapping of §5.5), and the cut
//! is shown deformed.

use super::components::{CutOrigin, SurfaceCutState};
use crate::cut::deformation::{Deformation, Skin};
use bevy::asset::Assets;
use bevy::ecs::component::Component;
use bevy::ecs::entity::Entity;
use bevy::ecs::lifecycle::RemovedComponents;
use bevy::ecs::query::{Changed, Without};
use bevy::ecs::system::{Commands, Query, Res};
use bevy::log::warn;
use bevy::math::Vec3;
use bevy::math::{Affine3A, Mat4};
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::mesh::{Mesh, VertexAttributeValues};
use bevy::transform::helper::TransformHelper;
use glam::DVec3;

/// The current shape of a deforming cuttable surface (morph targets, a
/// soft-body or cloth solver, an animation computed on the CPU): one
/// position for each vertex of the mesh the user gave (the surface's
/// `Mesh3d` before the plugin first saw it, in its vertex order), in the
/// surface entity's local coordinates. Insert it beside
/// [`CuttableSurface`](super::CuttableSurface) and update it each frame
/// (before [`IncisionSystems::Sweep`](super::IncisionSystems::Sweep)).
///
/// Scalpels then cut where their blades meet this shape: each blade is
/// mapped onto the mesh's own shape through the deformed triangle it meets,
/// the cut is made there, and with `render` the rendered mesh shows the cut
/// surface deformed the same way (every vertex the cut made placed by the
/// deformation of the original triangle it lies in; normals and tangents
/// turned with it). Without `render` the rendered mesh keeps the mesh's own
/// shape, for a renderer that deforms it itself (GPU skinning).
///
/// A surface with a `SkinnedMesh` needs none: the plugin poses it itself
/// (only where the blades are), and a `DeformedSurface` on it is not used.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct DeformedSurface {
    /// The deformed position of each vertex of the mesh the user gave.
    pub positions: Vec<Vec3>,
    /// Whether the plugin writes the deformed shape into the rendered mesh.
    pub render: bool,
}

/// Builds the deformation of each surface whose [`DeformedSurface`] changed,
/// and drops it from those that lost theirs (their mesh is shown in its own
/// shape again).
pub(crate) fn update_deformations(
    mut surfaces: Query<(Entity, &mut SurfaceCutState, &DeformedSurface), Changed<DeformedSurface>>,
    mut removed: RemovedComponents<DeformedSurface>,
    mut states: Query<&mut SurfaceCutState, Without<DeformedSurface>>,
) {
    for e in removed.read() {
        if let Ok(mut state) = states.get_mut(e)
            && state.deformation.take().is_some()
        {
            state.mirror = None;
            state.dirty = true;
        }
    }
    for (e, mut state, shape) in &mut surfaces {
        let state = &mut *state;
        let Some(carried) = &state.carried else {
            continue;
        };
        if shape.positions.len() != carried.vertex_count() {
            if !state.deformation_refused {
                warn!(
                    "bevy_incision: entity {e}: DeformedSurface has {} positions but the mesh has \
                     {} vertices; give one position per vertex of the mesh as it was given",
                    shape.positions.len(),
                    carried.vertex_count()
                );
                state.deformation_refused = true;
            }
            state.deformation = None;
            continue;
        }
        let frame = state.frame;
        let (reference, deformed) = carried
            .reference_triangles()
            .map(|(tri, ix)| {
                (
                    tri.map(|p| frame.to_local(p)),
                    ix.map(|i| shape.positions[i as usize].as_dvec3()),
                )
            })
            .unzip::<[DVec3; 3], [DVec3; 3], Vec<_>, Vec<_>>();
        state.deformation = Some(Deformation::new(reference, deformed));
        state.deformation_refused = false;
        state.render_deformed = shape.render;
        if shape.render {
            state.dirty = true;
        }
    }
}

/// Poses the cuttable surfaces that have a [`SkinnedMesh`], for the sweep:
/// each frame, the joints' transforms (their global transforms times their
/// inverse bind poses, in the surface entity's local coordinates), with
/// which the surface's [`Skin`] finds the posed triangles a blade can reach
/// and poses only those, by the same linear blend the renderer uses. The
/// renderer skins the cut mesh itself (its new vertices carry blended joint
/// weights). A skinned mesh without joint attributes, or whose joints are not
/// all there, is left unposed. One whose weights are no weighted mean (they
/// sum to less than ½, or some are negative) is posed whole each frame
/// instead, as a [`DeformedSurface`] the renderer does not need.
pub(crate) fn pose_skinned_surfaces(
    mut commands: Commands,
    mut surfaces: Query<(
        Entity,
        &CutOrigin,
        &SkinnedMesh,
        &mut SurfaceCutState,
        Option<&mut DeformedSurface>,
    )>,
    mut unskinned: RemovedComponents<SkinnedMesh>,
    mut states: Query<&mut SurfaceCutState, Without<SkinnedMesh>>,
    bindposes: Option<Res<Assets<SkinnedMeshInverseBindposes>>>,
    transforms: TransformHelper,
) {
    for e in unskinned.read() {
        if let Ok(mut state) = states.get_mut(e) {
            state.skin = None;
            state.skin_refused = false;
        }
    }
    let Some(bindposes) = bindposes else { return };
    for (e, origin, skin, mut state, shape) in &mut surfaces {
        let Some(inverse) = bindposes.get(&skin.inverse_bindposes) else {
            continue;
        };
        let Ok(surface) = transforms.compute_global_transform(e) else {
            continue;
        };
        let to_local = surface.affine().inverse();
        let joints: Option<Vec<Affine3A>> = skin
            .joints
            .iter()
            .zip(inverse.iter())
            .map(|(&j, ibp)| {
                let g = transforms.compute_global_transform(j).ok()?;
                Some(to_local * g.affine() * Affine3A::from_mat4(*ibp))
            })
            .collect();
        let Some(joints) = joints else { continue };
        let state = &mut *state;
        if state.skin.is_none() && !state.skin_refused {
            state.skin = skin_of(&origin.source, state);
            state.skin_refused = state.skin.is_none();
        }
        if state.skin.is_some() {
            state.skin_pose.clear();
            state.skin_pose.extend(
                joints
                    .iter()
                    .map(|m| glam::DAffine3::from_mat4(Mat4::from(*m).as_dmat4())),
            );
            continue;
        }
        let Some(positions) = skinned_positions(&origin.source, &joints) else {
            continue;
        };
        match shape {
            Some(mut shape) => {
                shape.positions = positions;
                shape.render = false;
            }
            None => {
                commands.entity(e).insert(DeformedSurface {
                    positions,
                    render: false,
                });
            }
        }
    }
}

/// The [`Skin`] of the mesh the user gave (its positions, joints and
/// weights, over the triangles the cut carries attributes from), if it has
/// one that is a weighted mean.
fn skin_of(mesh: &Mesh, state: &SurfaceCutState) -> Option<Skin> {
    let carried = state.carried.as_ref()?;
    let (p, j, w) = skin_attributes(mesh)?;
    let rest = p.iter().map(|&x| Vec3::from(x).as_dvec3()).collect();
    let triangles = carried.reference_triangles().map(|(_, ix)| ix).collect();
    Skin::new(rest, j, w, triangles)
}

/// The linear-blend-skinned positions of `mesh`'s vertices by `joints` (each
/// a joint's transform times its inverse bind pose): `None` without joint
/// indices and weights.
pub fn skinned_positions(mesh: &Mesh, joints: &[Affine3A]) -> Option<Vec<Vec3>> {
    let (p, j, w) = skin_attributes(mesh)?;
    Some(
        p.iter()
            .zip(j.iter().zip(w))
            .map(|(p, (j, w))| {
                let mut m = Mat4::ZERO;
                for k in 0..4 {
                    if w[k] != 0.0
                        && let Some(joint) = joints.get(j[k] as usize)
                    {
                        m += Mat4::from(*joint) * w[k];
                    }
                }
                m.transform_point3(Vec3::from(*p))
            })
            .collect(),
    )
}

/// A mesh's positions, joint indices and joint weights, if it has all three
/// in the formats Bevy skins.
type SkinAttributes<'a> = (&'a [[f32; 3]], &'a [[u16; 4]], &'a [[f32; 4]]);

fn skin_attributes(mesh: &Mesh) -> Option<SkinAttributes<'_>> {
    match (
        mesh.attribute(Mesh::ATTRIBUTE_POSITION),
        mesh.attribute(Mesh::ATTRIBUTE_JOINT_INDEX),
        mesh.attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT),
    ) {
        (
            Some(VertexAttributeValues::Float32x3(p)),
            Some(VertexAttributeValues::Uint16x4(j)),
            Some(VertexAttributeValues::Float32x4(w)),
        ) => Some((p, j, w)),
        _ => None,
    }
}
