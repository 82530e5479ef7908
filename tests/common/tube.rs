//! The skinned tube the deformation tests and the frame benchmark cut: an
//! open tube along x, skinned to a shoulder joint and an elbow joint at
//! x = 2, and a blade standing on its posed surface.

use bevy::mesh::VertexAttributeValues as V;
use bevy::prelude::*;

/// Joint 1's weight at x (a smooth step from 1.5 to 2.5).
pub fn weight_of_joint_1(x: f32) -> f32 {
    let t = ((x - 1.5) / 1.0).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// An open tube along x from 0 to 4, radius 0.5, of `rings` × `around`
/// quads (two triangles each), skinned to two joints: joint 1's weight rises
/// smoothly from x = 1.5 to x = 2.5 ([`weight_of_joint_1`]).
pub fn skinned_tube(rings: usize, around: usize) -> Mesh {
    use bevy::mesh::{Indices, PrimitiveTopology};
    let (mut p, mut n, mut j, mut w, mut ix) = (vec![], vec![], vec![], vec![], vec![]);
    for i in 0..=rings {
        let x = 4.0 * i as f32 / rings as f32;
        for k in 0..around {
            let a = std::f32::consts::TAU * k as f32 / around as f32;
            p.push([x, 0.5 * a.cos(), 0.5 * a.sin()]);
            n.push([0.0, a.cos(), a.sin()]);
            let w1 = weight_of_joint_1(x);
            j.push([0u16, 1, 0, 0]);
            w.push([1.0 - w1, w1, 0.0, 0.0]);
        }
    }
    for i in 0..rings {
        for k in 0..around {
            let at = |i: usize, k: usize| (i * around + k % around) as u32;
            let (a, b, c, d) = (at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k + 1));
            // Counter-clockwise seen from outside.
            ix.extend([a, c, b, a, d, c]);
        }
    }
    Mesh::new(PrimitiveTopology::TriangleList, default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, p)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, n)
        .with_inserted_attribute(Mesh::ATTRIBUTE_JOINT_INDEX, V::Uint16x4(j))
        .with_inserted_attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT, w)
        .with_inserted_indices(Indices::U32(ix))
}

/// Joint 1 turned by `angle` about z around x = 2: the matrix that takes a
/// bind-pose point of the joint to its posed place.
pub fn joint_1(angle: f32) -> Transform {
    Transform::from_xyz(2.0, 0.0, 0.0).with_rotation(Quat::from_rotation_z(angle))
}

/// A bind-pose point skinned with the tube's weights.
pub fn posed(p: Vec3, angle: f32) -> Vec3 {
    let w1 = weight_of_joint_1(p.x);
    let m1 = joint_1(angle).to_matrix() * Mat4::from_translation(Vec3::new(-2.0, 0.0, 0.0));
    let m = Mat4::IDENTITY * (1.0 - w1) + m1 * w1;
    m.transform_point3(p)
}

/// A blade standing on the posed tube above bind-pose point `p` of its top.
pub fn blade_on_posed_tube(p: Vec3, angle: f32) -> Transform {
    let q = posed(p, angle);
    let n = (posed(p + Vec3::Y * 0.01, angle) - q).normalize();
    let head = q + n * 0.6;
    Transform::from_translation(head).with_rotation(Quat::from_rotation_arc(Vec3::NEG_Y, -n))
}

/// Spawns `mesh` (a tube from [`skinned_tube`]) as a cuttable surface
/// skinned to a shoulder at the origin and an elbow at x = 2 turned by
/// `angle`: the surface and the elbow joint.
pub fn spawn_skinned(app: &mut App, mesh: Mesh, angle: f32) -> (Entity, Entity) {
    use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
    use bevy_incision::prelude::CuttableSurface;
    let shoulder = app.world_mut().spawn(Transform::default()).id();
    let elbow = app.world_mut().spawn(joint_1(angle)).id();
    let inverse = app
        .world_mut()
        .resource_mut::<Assets<SkinnedMeshInverseBindposes>>()
        .add(SkinnedMeshInverseBindposes::from(vec![
            Mat4::IDENTITY,
            Mat4::from_translation(Vec3::new(-2.0, 0.0, 0.0)),
        ]));
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh);
    let surface = app
        .world_mut()
        .spawn((
            Mesh3d(handle),
            Transform::default(),
            CuttableSurface::default(),
            SkinnedMesh {
                inverse_bindposes: inverse,
                joints: vec![shoulder, elbow],
            },
        ))
        .id();
    (surface, elbow)
}
