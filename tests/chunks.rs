//! A large surface is drawn in chunks (`CuttableSurface::chunk_triangles`):
//! spatial tiles, each its own mesh asset on a child entity, of which a
//! frame of a cut rewrites only those it touched. Together they show what one
//! mesh would show.

mod common;

use bevy::asset::AssetEvent;
use bevy::mesh::VertexAttributeValues;
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::prelude::*;
use bevy_incision::mesh::generate::bell;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use common::app::{app, mesh_of};

/// The mesh assets modified since the last call.
#[derive(Resource, Default)]
struct Modified(Vec<AssetId<Mesh>>);

fn collect_modified(mut events: MessageReader<AssetEvent<Mesh>>, mut out: ResMut<Modified>) {
    for e in events.read() {
        if let AssetEvent::Modified { id } = e
            && !out.0.contains(id)
        {
            out.0.push(*id);
        }
    }
}

/// A bell of 2·n² triangles, cut by a blade, drawn in chunks of about
/// `per_chunk` triangles (0: one mesh).
fn bell_app(n: usize, per_chunk: usize) -> (App, Entity, Entity) {
    let mut app = app();
    app.init_resource::<Modified>()
        .add_systems(Last, collect_modified);
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(bevy_mesh_from_surface(&bell(n)));
    let surface = app
        .world_mut()
        .spawn((
            Mesh3d(handle),
            CuttableSurface {
                chunk_triangles: per_chunk,
                ..default()
            },
        ))
        .id();
    let (scalpel, at) = Scalpel::between(Vec3::new(-1.5, -0.3, 2.0), Vec3::new(-1.5, -0.3, -0.5));
    let scalpel = app.world_mut().spawn((scalpel, at)).id();
    app.update();
    app.update();
    (app, surface, scalpel)
}

/// The blade's place at step `k` of a wavy stroke across the bell.
fn blade_at(k: usize) -> Vec3 {
    let x = -1.3 + 0.02 * k as f32;
    Vec3::new(x, -0.3 + 0.2 * (3.0 * x).sin(), 2.0)
}

/// The rendered triangles as sorted (position bits, texture coordinate
/// bits) corners, each triangle turned to start at its smallest corner.
fn triangles(mesh: &Mesh) -> Vec<[([u32; 3], [u32; 2]); 3]> {
    let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION) else {
        panic!("positions")
    };
    let Some(VertexAttributeValues::Float32x2(t)) = mesh.attribute(Mesh::ATTRIBUTE_UV_0) else {
        panic!("uvs")
    };
    let ix: Vec<usize> = mesh.indices().unwrap().iter().collect();
    let mut out: Vec<_> = ix
        .chunks_exact(3)
        .map(|tri| {
            let mut c =
                [0, 1, 2].map(|k| (p[tri[k]].map(f32::to_bits), t[tri[k]].map(f32::to_bits)));
            let first = (0..3).min_by_key(|&k| c[k]).unwrap();
            c.rotate_left(first);
            c
        })
        .collect();
    out.sort();
    out
}

#[test]
fn a_surface_in_chunks_shows_frame_by_frame_what_one_mesh_shows_and_each_frame_rewrites_few_chunks()
{
    let (mut whole, w_surface, w_scalpel) = bell_app(40, 0);
    let (mut tiled, t_surface, t_scalpel) = bell_app(40, 256);
    let state = tiled.world().get::<SurfaceCutState>(t_surface).unwrap();
    let chunks: Vec<Handle<Mesh>> = state.chunk_meshes().cloned().collect();
    let children: Vec<Entity> = state.chunk_entities().collect();
    assert!(
        chunks.len() > 8,
        "3200 triangles in chunks of 256: {}",
        chunks.len()
    );
    assert_eq!(children.len(), chunks.len() - 1);
    for (k, &child) in children.iter().enumerate() {
        let world = tiled.world();
        assert_eq!(
            world.get::<SurfaceChunk>(child),
            Some(&SurfaceChunk {
                surface: t_surface,
                index: k + 1
            })
        );
        assert_eq!(
            world.get::<ChildOf>(child).map(|c| c.parent()),
            Some(t_surface)
        );
        assert_eq!(
            world.get::<Mesh3d>(child).map(|m| &m.0),
            Some(&chunks[k + 1])
        );
    }
    let one = whole.world().get::<SurfaceCutState>(w_surface).unwrap();
    assert_eq!(one.chunk_meshes().count(), 1, "0: one mesh");
    assert_eq!(
        triangles(&mesh_of(&whole, w_surface)),
        triangles(&mesh_of(&tiled, t_surface))
    );
    tiled.world_mut().resource_mut::<Modified>().0.clear();
    let mut cutting_frames = 0;
    let mut rewritten = 0;
    for k in 0..140 {
        for (app, scalpel) in [(&mut whole, w_scalpel), (&mut tiled, t_scalpel)] {
            app.world_mut()
                .get_mut::<Transform>(scalpel)
                .unwrap()
                .translation = blade_at(k);
            app.update();
        }
        let mut modified = std::mem::take(&mut tiled.world_mut().resource_mut::<Modified>().0);
        // The wound walls' own mesh is written too, whole, at each cut.
        let walls: Vec<_> = tiled
            .world_mut()
            .query_filtered::<&Mesh3d, With<WoundWall>>()
            .iter(tiled.world())
            .map(|m| m.0.id())
            .collect();
        modified.retain(|id| !walls.contains(id));
        if !modified.is_empty() {
            cutting_frames += 1;
            rewritten += modified.len();
        }
        for id in &modified {
            assert!(
                chunks.iter().any(|h| h.id() == *id),
                "only chunk meshes are written"
            );
        }
        tiled
            .world()
            .get::<SurfaceCutState>(t_surface)
            .unwrap()
            .mesh()
            .validate()
            .unwrap();
        assert_eq!(
            triangles(&mesh_of(&whole, w_surface)),
            triangles(&mesh_of(&tiled, t_surface)),
            "frame {k}"
        );
    }
    let state = tiled.world().get::<SurfaceCutState>(t_surface).unwrap();
    assert!(state.mesh().boundary_loops().len() > 1, "the bell was cut");
    assert!(cutting_frames > 50, "{cutting_frames} frames wrote a chunk");
    let per_frame = rewritten as f64 / cutting_frames as f64;
    assert!(
        per_frame <= 4.0,
        "{per_frame} chunks rewritten per frame of the cut, of {}",
        chunks.len()
    );
}

#[test]
fn removing_the_cuttable_surface_of_a_chunked_surface_draws_its_cut_whole_in_its_own_mesh() {
    let (mut app, surface, scalpel) = bell_app(30, 200);
    for k in 0..120 {
        app.world_mut()
            .get_mut::<Transform>(scalpel)
            .unwrap()
            .translation = blade_at(k);
        app.update();
    }
    let shown = triangles(&mesh_of(&app, surface));
    let children: Vec<Entity> = app
        .world()
        .get::<SurfaceCutState>(surface)
        .unwrap()
        .chunk_entities()
        .collect();
    assert!(children.len() > 4);
    app.world_mut()
        .entity_mut(surface)
        .remove::<CuttableSurface>();
    app.update();
    assert!(app.world().get::<SurfaceCutState>(surface).is_none());
    for child in children {
        assert!(
            app.world().get_entity(child).is_err(),
            "chunk {child} despawned"
        );
    }
    assert_eq!(triangles(&mesh_of(&app, surface)), shown);
}

#[test]
fn chunks_of_a_skinned_surface_are_skinned_by_the_same_joints() {
    let mut app = app();
    let joint = app.world_mut().spawn(Transform::default()).id();
    let poses = app
        .world_mut()
        .resource_mut::<Assets<SkinnedMeshInverseBindposes>>()
        .add(SkinnedMeshInverseBindposes::from(vec![Mat4::IDENTITY]));
    let mut mesh = bevy_mesh_from_surface(&bell(30));
    let n = mesh.count_vertices();
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        VertexAttributeValues::Uint16x4(vec![[0; 4]; n]),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_WEIGHT,
        vec![[1.0f32, 0.0, 0.0, 0.0]; n],
    );
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh);
    let skin = SkinnedMesh {
        inverse_bindposes: poses,
        joints: vec![joint],
    };
    let surface = app
        .world_mut()
        .spawn((
            Mesh3d(handle),
            skin.clone(),
            CuttableSurface {
                chunk_triangles: 300,
                ..default()
            },
        ))
        .id();
    app.update();
    app.update();
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let children: Vec<Entity> = state.chunk_entities().collect();
    assert!(children.len() > 3);
    for child in children {
        let got = app
            .world()
            .get::<SkinnedMesh>(child)
            .expect("skinned chunk");
        assert_eq!(got.joints, skin.joints);
        assert_eq!(got.inverse_bindposes, skin.inverse_bindposes);
        let chunk = app.world().get::<Mesh3d>(child).unwrap().0.clone();
        let meshes = app.world().resource::<Assets<Mesh>>();
        assert!(
            meshes
                .get(&chunk)
                .unwrap()
                .attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT)
                .is_some()
        );
    }
}
