//! The plugin-frame set-ups shared by `benches/plugin_frame.rs` (criterion
//! means) and `examples/frame_cost.rs` (a reporting example: percentiles
//! over many frames): a cut in progress through the plugin on a Gaussian
//! bell, with or without a game mesh's attributes; the surface cutter alone
//! on the same steps (the baseline); a cut on a skinned tube whose elbow
//! keeps swinging. The including file declares `mod tube` (the skinned
//! tube of `tests/common/tube.rs`) beside this module.

#![allow(dead_code)]

use super::tube;
use bevy::asset::AssetPlugin;
use bevy::mesh::{MeshPlugin, MeshVertexAttribute, VertexAttributeValues, VertexFormat};
use bevy::prelude::*;
use bevy_incision::cut::{Blade, CutParams, SurfaceCutter};
use bevy_incision::mesh::generate::bell;
use bevy_incision::plugin::convert::bevy_mesh_from_surface;
use bevy_incision::prelude::*;
use glam::DVec3;
use std::f32::consts::FRAC_PI_2;

/// Where the blade crosses the bell.
pub const Y: f64 = 0.3;

/// A cut in progress through the plugin: the app, its scalpel, where the
/// blade is and how far a step moves it.
pub struct Cut {
    pub app: App,
    pub scalpel: Entity,
    pub x: f64,
    pub step: f64,
}

/// `mesh` with the attributes of a game's skin, each a function of the
/// position.
pub fn game_mesh(mut mesh: Mesh) -> Mesh {
    let Some(VertexAttributeValues::Float32x3(p)) =
        mesh.attribute(Mesh::ATTRIBUTE_POSITION).cloned()
    else {
        panic!("positions")
    };
    const CUSTOM: MeshVertexAttribute =
        MeshVertexAttribute::new("Vertex_Custom", 988_540_917, VertexFormat::Float32);
    let each = |f: &dyn Fn([f32; 3]) -> [f32; 4]| p.iter().map(|&q| f(q)).collect::<Vec<_>>();
    mesh.insert_attribute(Mesh::ATTRIBUTE_TANGENT, each(&|_| [1.0, 0.0, 0.0, 1.0]));
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, each(&|q| [q[0], q[1], q[2], 1.0]));
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_UV_1,
        p.iter().map(|q| [q[1], q[0]]).collect::<Vec<[f32; 2]>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        VertexAttributeValues::Uint16x4(p.iter().map(|q| [(q[0] > 0.0) as u16, 2, 3, 0]).collect()),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_WEIGHT,
        each(&|q| [0.5 + 0.4 * q[0], 0.4 - 0.4 * q[0], 0.1, 0.0]),
    );
    mesh.insert_attribute(CUSTOM, p.iter().map(|q| q[0] * q[1]).collect::<Vec<f32>>());
    mesh
}

impl Cut {
    /// A cut on `bell(n)` (with a game mesh's `attributes`), its wound walls
    /// drawn (the default).
    pub fn new(n: usize, attributes: bool) -> Self {
        Self::with_walls(n, attributes, true)
    }

    /// [`Cut::new`], with wound walls on or off.
    pub fn with_walls(n: usize, attributes: bool, walls: bool) -> Self {
        let mesh = bell(n);
        let h = SurfaceCutter::new(mesh.clone(), CutParams::default()).mean_edge_length();
        let mut app = headless_app();
        let handle = app
            .world_mut()
            .resource_mut::<Assets<Mesh>>()
            .add(if attributes {
                game_mesh(bevy_mesh_from_surface(&mesh))
            } else {
                bevy_mesh_from_surface(&mesh)
            });
        app.world_mut().spawn((
            Mesh3d(handle),
            CuttableSurface {
                walls,
                // The sides parted, as the scenes draw them.
                opening: 0.15,
                ..default()
            },
        ));
        // The blade, from its origin to -Y * length, turned to point down -Z.
        let scalpel = app
            .world_mut()
            .spawn((
                Scalpel { length: 2.5 },
                Transform::from_xyz(-1.1, Y as f32, 2.0)
                    .with_rotation(Quat::from_rotation_x(FRAC_PI_2)),
            ))
            .id();
        app.update();
        let mut cut = Cut {
            app,
            scalpel,
            x: -1.1,
            step: 0.5 * h,
        };
        while cut.x < -0.5 {
            cut.advance();
        }
        cut.step = 0.25 * h;
        cut
    }

    pub fn advance(&mut self) {
        self.x += self.step;
        self.app
            .world_mut()
            .get_mut::<Transform>(self.scalpel)
            .unwrap()
            .translation
            .x = self.x as f32;
        self.app.update();
    }
}

pub fn blade(x: f64) -> Blade {
    Blade::new(DVec3::new(x, Y, 2.0), DVec3::new(x, Y, -0.5))
}

/// The surface cutter alone, in the same cut: the baseline.
pub struct Alone {
    pub cutter: SurfaceCutter,
    pub x: f64,
    pub step: f64,
}

impl Alone {
    pub fn new(n: usize) -> Self {
        let mut cutter = SurfaceCutter::new(bell(n), CutParams::default());
        let h = cutter.mean_edge_length();
        let mut x = -1.1;
        cutter.move_blade(blade(x));
        while x < -0.5 {
            x += 0.5 * h;
            cutter.move_blade(blade(x));
        }
        Alone {
            cutter,
            x,
            step: 0.25 * h,
        }
    }
}

/// A headless app with the plugin.
pub fn headless_app() -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        MeshPlugin,
        IncisionPlugin::default(),
    ));
    app
}

/// A cut in progress on a skinned tube whose elbow keeps swinging.
pub struct SkinnedCut {
    pub app: App,
    pub scalpel: Entity,
    pub elbow: Entity,
    pub x: f32,
    pub step: f32,
    pub frame: usize,
}

impl SkinnedCut {
    pub fn new(rings: usize, around: usize) -> Self {
        let mut app = headless_app();
        let (_, elbow) =
            tube::spawn_skinned(&mut app, tube::skinned_tube(rings, around), Self::angle(0));
        let scalpel = app
            .world_mut()
            .spawn((Scalpel { length: 0.8 }, Transform::default()))
            .id();
        let h = (4.0 / rings as f32).max(std::f32::consts::PI / around as f32);
        let mut cut = SkinnedCut {
            app,
            scalpel,
            elbow,
            x: 0.3,
            step: 0.5 * h,
            frame: 0,
        };
        while cut.x < 0.8 {
            cut.advance();
        }
        cut.step = 0.25 * h;
        cut
    }

    pub fn angle(frame: usize) -> f32 {
        (45.0 + 15.0 * (frame as f32 * 0.05).sin()).to_radians()
    }

    pub fn advance(&mut self) {
        self.frame += 1;
        self.x += self.step;
        let a = Self::angle(self.frame);
        let world = self.app.world_mut();
        *world.get_mut::<Transform>(self.elbow).unwrap() = tube::joint_1(a);
        *world.get_mut::<Transform>(self.scalpel).unwrap() =
            tube::blade_on_posed_tube(Vec3::new(self.x, 0.5, 0.02), a);
        self.app.update();
    }
}
