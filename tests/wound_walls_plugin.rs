//! Issue 30 through the plugin: a surface cut by a scalpel gets a child
//! entity that draws its wound walls ([`WoundWall`]), the state gives skin
//! and walls as one closed mesh, and the walls can be turned off, given a
//! bad depth, and are emptied by a reset.

mod common;

use bevy::mesh::{Indices, VertexAttributeValues};
use bevy::prelude::*;
use bevy_incision::cut::walls::WoundWalls;
use bevy_incision::mesh::generate::{bell, body};
use bevy_incision::mesh::{BuildOptions, SurfaceMesh};
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use common::app::*;

fn vertical_scalpel(x: f64, y: f64, z: f32) -> Transform {
    Transform::from_translation(Vec3::new(x as f32, y as f32, z))
        .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2))
}

/// The bell (or another mesh) as a cuttable surface with `settings`, cut by
/// a vertical scalpel along y ≈ 0.1 from x = −1.3 to 1.3 and pulled out.
fn cut(mesh: Mesh, settings: CuttableSurface, top: f32, length: f32) -> (App, Entity) {
    let mut app = app();
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh);
    let surface = app
        .world_mut()
        .spawn((Mesh3d(handle), Transform::default(), settings))
        .id();
    let scalpel = app
        .world_mut()
        .spawn((Scalpel { length }, vertical_scalpel(-1.3, 0.1, top)))
        .id();
    app.update();
    for i in 0..=130 {
        let (x, y) = (-1.3 + 0.02 * i as f64, 0.1 - 0.001 * i as f64);
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = vertical_scalpel(x, y, top);
        app.update();
    }
    *app.world_mut().get_mut::<Transform>(scalpel).unwrap() =
        vertical_scalpel(1.4, 0.0, top + 10.0);
    app.update();
    (app, surface)
}

fn walls_entity(app: &mut App, surface: Entity) -> Option<(Entity, Mesh)> {
    let mut q = app.world_mut().query::<(Entity, &WoundWall, &Mesh3d)>();
    let found: Vec<(Entity, Handle<Mesh>)> = q
        .iter(app.world())
        .filter(|(_, w, _)| w.surface == surface)
        .map(|(e, _, m)| (e, m.0.clone()))
        .collect();
    assert!(found.len() <= 1, "one walls entity per surface");
    let (e, h) = found.into_iter().next()?;
    let mesh = app.world().resource::<Assets<Mesh>>().get(&h)?.clone();
    Some((e, mesh))
}

/// The triangles a walls mesh draws: those not folded to a point (a slot
/// the walls emptied).
fn drawn_triangles(mesh: &Mesh) -> usize {
    let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION) else {
        return 0;
    };
    let Some(Indices::U32(ix)) = mesh.indices() else {
        return 0;
    };
    ix.chunks(3)
        .filter(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| p[t[k] as usize]);
            !(a == b && b == c)
        })
        .count()
}

fn opened() -> CuttableSurface {
    CuttableSurface {
        opening: 0.15,
        walls: true,
        ..default()
    }
}

#[test]
fn a_cut_surface_draws_its_walls_on_a_child_and_gives_a_closed_mesh() {
    let (mut app, surface) = cut(bevy_mesh_from_surface(&bell(14)), opened(), 2.0, 2.5);
    let (entity, mesh) = walls_entity(&mut app, surface).expect("a walls entity");
    assert_eq!(
        app.world().get::<ChildOf>(entity).map(|c| c.parent()),
        Some(surface)
    );
    let drawn = drawn_triangles(&mesh);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert_eq!(state.wound_wall_entity(), Some(entity));
    assert!(drawn > 0);
    assert_eq!(drawn, state.wound_walls().triangle_count());
    // Every wall vertex has a normal and a texture coordinate.
    let n = mesh.count_vertices();
    assert!(
        mesh.attribute(Mesh::ATTRIBUTE_NORMAL)
            .is_some_and(|a| a.len() == n)
    );
    assert!(
        mesh.attribute(Mesh::ATTRIBUTE_UV_0)
            .is_some_and(|a| a.len() == n)
    );
    // Skin and walls as one mesh: valid, the cut closed (the bell's own rim
    // stays open: two boundary loops, one per piece).
    let soup = state.closed_mesh();
    let closed = SurfaceMesh::from_soup(
        &soup,
        BuildOptions {
            weld_by_position: false,
        },
    )
    .expect("one manifold surface");
    closed.validate().unwrap();
    assert_eq!(soup.triangles.len(), state.mesh().face_count() + drawn);
    let walls = WoundWalls::build(state.mesh(), &Default::default(), None);
    assert!(!walls.is_empty());
}

#[test]
fn a_closed_body_cut_through_the_plugin_stays_closed() {
    // body:24 is closed; a blade pushed into its front and swept across.
    let mesh = bevy_mesh_from_surface(&body(24));
    let (app, surface) = cut(mesh, opened(), 1.6, 0.7);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(!state.mesh().is_closed(), "the blade cut the body");
    let closed = SurfaceMesh::from_soup(
        &state.closed_mesh(),
        BuildOptions {
            weld_by_position: false,
        },
    )
    .expect("one manifold surface");
    closed.validate().unwrap();
    assert!(closed.is_closed(), "skin and walls are closed");
}

#[test]
fn walls_off_by_default_are_not_drawn_but_the_closed_mesh_has_them() {
    let settings = CuttableSurface {
        opening: 0.15,
        ..default()
    };
    assert!(!settings.walls);
    let (mut app, surface) = cut(bevy_mesh_from_surface(&bell(14)), settings, 2.0, 2.5);
    assert!(walls_entity(&mut app, surface).is_none());
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(state.wound_walls().is_empty());
    let soup = state.closed_mesh();
    assert!(soup.triangles.len() > state.mesh().face_count());
    SurfaceMesh::from_soup(
        &soup,
        BuildOptions {
            weld_by_position: false,
        },
    )
    .expect("one manifold surface")
    .validate()
    .unwrap();
}

#[test]
fn a_bad_wound_depth_is_replaced_and_the_cut_goes_on() {
    for depth in [f64::NAN, -1.0, 0.0, 1e9] {
        let settings = CuttableSurface {
            wound_depth: depth,
            ..opened()
        };
        let (mut app, surface) = cut(bevy_mesh_from_surface(&bell(14)), settings, 2.0, 2.5);
        let (_, mesh) = walls_entity(&mut app, surface).expect("walls");
        let Some(bevy::mesh::VertexAttributeValues::Float32x3(p)) =
            mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            panic!("positions");
        };
        assert!(p.iter().flatten().all(|x| x.is_finite()), "depth {depth}");
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
}

#[test]
fn a_reset_empties_the_walls() {
    let (mut app, surface) = cut(bevy_mesh_from_surface(&bell(14)), opened(), 2.0, 2.5);
    let (entity, mesh) = walls_entity(&mut app, surface).unwrap();
    assert!(drawn_triangles(&mesh) > 0);
    app.world_mut().entity_mut(surface).insert(ResetCut);
    app.update();
    app.update();
    let (again, mesh) = walls_entity(&mut app, surface).unwrap();
    assert_eq!(again, entity, "the same entity");
    assert_eq!(drawn_triangles(&mesh), 0);
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(state.wound_walls().is_empty());
}

/// The triangles a mesh draws, each as its corners rounded to 1e-4 from the
/// least, as a sorted list (folded slots left out).
fn drawn_set(
    positions: &[[f32; 3]],
    triangles: impl Iterator<Item = [u32; 3]>,
) -> Vec<[[i32; 3]; 3]> {
    common::corner_set(
        triangles
            .map(|t| t.map(|k| positions[k as usize].map(|x| (x * 1e4).round() as i32)))
            .filter(|[a, b, c]| !(a == b && b == c)),
    )
}

#[test]
fn the_walls_written_in_place_are_the_walls_at_every_frame() {
    // A shaky stroke that goes back over itself, then a second scalpel
    // across it: the walls' mesh is written only where a frame changed the
    // walls, and must draw exactly the walls after every frame.
    let mut app = app();
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(bevy_mesh_from_surface(&bell(14)));
    let surface = app
        .world_mut()
        .spawn((Mesh3d(handle), Transform::default(), opened()))
        .id();
    let first = app
        .world_mut()
        .spawn((Scalpel { length: 2.5 }, vertical_scalpel(-1.3, 0.1, 2.0)))
        .id();
    app.update();
    let mut compared = 0;
    for i in 0..=220 {
        let s = i as f64 / 220.0;
        // Forward, back a little, forward again, with a jitter across.
        let along = -1.3 + 2.6 * (s + 0.08 * (9.0 * s).sin());
        let across = 0.1 + 0.03 * (37.0 * s).sin();
        *app.world_mut().get_mut::<Transform>(first).unwrap() =
            vertical_scalpel(along, across, 2.0);
        if i == 120 {
            app.world_mut()
                .spawn((Scalpel { length: 2.5 }, vertical_scalpel(0.2, -1.3, 2.0)));
        }
        if i > 120 {
            let mut q = app
                .world_mut()
                .query::<(Entity, &mut Transform, &Scalpel)>();
            for (e, mut t, _) in q.iter_mut(app.world_mut()) {
                if e != first {
                    *t = vertical_scalpel(
                        0.2 + 0.02 * (i - 120) as f64 * 0.1,
                        -1.3 + 0.026 * (i - 120) as f64,
                        2.0,
                    );
                }
            }
        }
        app.update();
        let Some((_, mesh)) = walls_entity(&mut app, surface) else {
            continue;
        };
        let Some(VertexAttributeValues::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            panic!("the walls' mesh has positions");
        };
        let Some(Indices::U32(ix)) = mesh.indices() else {
            panic!("the walls' mesh has indices");
        };
        let n = mesh.count_vertices();
        for id in [Mesh::ATTRIBUTE_NORMAL, Mesh::ATTRIBUTE_UV_0] {
            assert_eq!(mesh.attribute(id).map(|a| a.len()), Some(n), "frame {i}");
        }
        let drawn = drawn_set(p, ix.chunks(3).map(|t| [t[0], t[1], t[2]]));
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        let soup = state.closed_mesh();
        let skin = state.mesh().face_count();
        let positions: Vec<[f32; 3]> = soup
            .positions
            .iter()
            .map(|q| q.as_vec3().to_array())
            .collect();
        let walls = drawn_set(&positions, soup.triangles[skin..].iter().copied());
        assert_eq!(drawn, walls, "frame {i}: the mesh draws the walls");
        compared += usize::from(!walls.is_empty());
    }
    assert!(
        compared > 100,
        "the walls were compared at {compared} frames"
    );
}
