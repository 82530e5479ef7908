//! A headless app with the plugin, and the flat grid and scalpel helpers the
//! ECS tests share.

use bevy::asset::AssetPlugin;
use bevy::mesh::{Indices, MeshPlugin};
use bevy::prelude::*;
use bevy_incision::mesh::generate::grid;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use glam::DVec3;
use std::collections::HashMap;

pub fn app() -> App {
    app_with(IncisionPlugin::default())
}

pub fn app_with(plugin: IncisionPlugin) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, AssetPlugin::default(), MeshPlugin, plugin));
    // Messages live two frames (fewer when fixed updates run); the tests read
    // every one that was sent.
    app.init_resource::<Collected<IncisionStarted>>()
        .init_resource::<Collected<IncisionFinished>>()
        .init_resource::<Collected<CutRejected>>()
        .init_resource::<Collected<SurfaceRemeshed>>()
        .init_resource::<Collected<SurfaceRepaired>>()
        .add_systems(
            Last,
            (
                collect::<IncisionStarted>,
                collect::<IncisionFinished>,
                collect::<CutRejected>,
                collect::<SurfaceRemeshed>,
                collect::<SurfaceRepaired>,
            ),
        );
    app
}

/// Every message of one kind sent so far and not yet drained.
#[derive(Resource)]
pub struct Collected<M>(pub Vec<M>);

impl<M> Default for Collected<M> {
    fn default() -> Self {
        Self(Vec::new())
    }
}

pub fn collect<M: Message + Clone>(mut reader: MessageReader<M>, mut out: ResMut<Collected<M>>) {
    out.0.extend(reader.read().cloned());
}

/// The paper's `grid:5x5` laid in the xz-plane facing +y (as Bevy's planes
/// are): (x, y, 0) ↦ (x, 0, −y).
pub fn flat_grid_mesh(n: usize) -> Mesh {
    let mut g = grid(n, n);
    for v in g.vertices().collect::<Vec<_>>() {
        let p = g.position(v);
        g.set_position(v, DVec3::new(p.x, 0.0, -p.y));
    }
    bevy_mesh_from_surface(&g)
}

/// Grid coordinates (x, y) ↦ the world point above the flat grid.
pub fn above(x: f64, y: f64, offset: Vec3) -> Vec3 {
    Vec3::new(x as f32, 0.2, -(y as f32)) + offset
}

pub fn spawn_surface(app: &mut App, mesh: Mesh, at: Vec3) -> Entity {
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh);
    app.world_mut()
        .spawn((
            Mesh3d(handle),
            Transform::from_translation(at),
            CuttableSurface::default(),
        ))
        .id()
}

pub fn spawn_scalpel(app: &mut App, at: Vec3) -> Entity {
    app.world_mut()
        .spawn((Scalpel::default(), Transform::from_translation(at)))
        .id()
}

pub fn move_to(app: &mut App, scalpel: Entity, at: Vec3) {
    app.world_mut()
        .get_mut::<Transform>(scalpel)
        .unwrap()
        .translation = at;
    app.update();
}

pub fn drain<M: Message + Clone>(app: &mut App) -> Vec<M> {
    std::mem::take(&mut app.world_mut().resource_mut::<Collected<M>>().0)
}

/// The points of a stroke across the grid from left to right at height `y`.
pub fn stroke(y: f64) -> Vec<(f64, f64)> {
    (0..=60).map(|i| (-0.5 + 0.1 * i as f64, y)).collect()
}

/// The rendered mesh of `surface`: its own mesh asset, and those of its
/// chunks merged onto it when it is drawn in chunks.
pub fn mesh_of(app: &App, surface: Entity) -> Mesh {
    let handle = app.world().get::<Mesh3d>(surface).unwrap().0.clone();
    let meshes = app.world().resource::<Assets<Mesh>>();
    let mut mesh = meshes.get(&handle).unwrap().clone();
    if let Some(state) = app.world().get::<SurfaceCutState>(surface) {
        assert_eq!(state.chunk_meshes().next(), Some(&handle));
        for chunk in state.chunk_meshes().skip(1) {
            mesh.merge(meshes.get(chunk).unwrap()).unwrap();
        }
    }
    mesh
}

pub fn triangle_count(mesh: &Mesh) -> usize {
    mesh.indices().map_or(0, |i| i.len() / 3)
}

/// Edges of the rendered mesh used by one triangle only (by vertex index: the
/// two sides of a cut are separate vertices).
pub fn boundary_edges(mesh: &Mesh) -> Vec<[Vec3; 2]> {
    let ix: Vec<u32> = match mesh.indices() {
        Some(Indices::U32(ix)) => ix.clone(),
        Some(Indices::U16(ix)) => ix.iter().map(|&i| i as u32).collect(),
        None => panic!("indices"),
    };
    let Some(bevy::mesh::VertexAttributeValues::Float32x3(pos)) =
        mesh.attribute(Mesh::ATTRIBUTE_POSITION)
    else {
        panic!("positions")
    };
    let mut count: HashMap<(u32, u32), usize> = HashMap::new();
    for t in ix.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    count
        .into_iter()
        .filter(|(_, c)| *c == 1)
        .map(|((a, b), _)| [Vec3::from(pos[a as usize]), Vec3::from(pos[b as usize])])
        .collect()
}
