//! Cutting a surface that deforms (issue 12): the game gives the plugin the
//! surface's current shape (`DeformedSurface`), a blade placed against that
//! shape cuts where it meets it, and the rendered mesh shows the cut surface
//! deformed.

use bevy::mesh::VertexAttributeValues as V;
use bevy::prelude::*;
use bevy_incision::prelude::*;
use glam::DVec3;

mod common;
use common::app::*;

/// The bend: the flat grid (local (x, 0, −y)) wrapped around an axis along
/// z at height 1/κ, so that x = 8 has turned `8κ` radians (about 69°).
const KAPPA: f64 = 0.15;

fn bend(p: DVec3) -> DVec3 {
    let r = 1.0 / KAPPA;
    let theta = KAPPA * p.x;
    DVec3::new(r * theta.sin(), r * (1.0 - theta.cos()) + p.y, p.z)
}

/// The bent surface's unit normal above flat point `p`.
fn bent_normal(p: DVec3) -> DVec3 {
    let theta = KAPPA * p.x;
    DVec3::new(-theta.sin(), theta.cos(), 0.0)
}

fn positions(mesh: &Mesh) -> Vec<[f32; 3]> {
    match mesh.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(V::Float32x3(p)) => p.clone(),
        other => panic!("{other:?}"),
    }
}

/// A blade standing on the bent surface at flat point `p`, along its normal.
fn blade_at(p: DVec3) -> Transform {
    let q = bend(p);
    let n = bent_normal(p);
    Transform::from_translation((q + n * 0.5).as_vec3())
        .with_rotation(Quat::from_rotation_arc(Vec3::NEG_Y, (-n).as_vec3()))
}

#[test]
fn a_blade_against_the_bent_surface_cuts_where_it_meets_it_and_the_cut_is_shown_bent() {
    let mut app = app();
    let input = flat_grid_mesh(8);
    let flat = positions(&input);
    let surface = spawn_surface(&mut app, input, Vec3::ZERO);
    let bent: Vec<Vec3> = flat
        .iter()
        .map(|p| bend(Vec3::from(*p).as_dvec3()).as_vec3())
        .collect();
    app.world_mut().entity_mut(surface).insert(DeformedSurface {
        positions: bent,
        render: true,
    });
    let start = DVec3::new(-0.6, 0.0, -3.4);
    let scalpel = app
        .world_mut()
        .spawn((Scalpel { length: 0.8 }, blade_at(start)))
        .id();
    app.update();
    // The path on the flat sheet: a gentle wave across it; the blade follows
    // it on the bent one.
    let path: Vec<DVec3> = (0..=90)
        .map(|k| {
            let x = -0.6 + 0.1 * k as f64;
            DVec3::new(x, 0.0, -3.4 - 0.6 * (0.5 * x).sin())
        })
        .collect();
    for &p in &path {
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = blade_at(p);
        app.update();
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let h = bevy_incision::mesh::metrics::mean_edge_length(state.mesh());
    let records = state.incisions();
    assert!(!records.is_empty(), "the blade cut");
    // The incision, bent again, lies along the blade's path on the bent
    // surface (within h/4).
    let bent_path: Vec<DVec3> = path.iter().map(|&p| bend(p)).collect();
    let mut length = 0.0;
    for r in records {
        let line: Vec<DVec3> = r
            .realized
            .iter()
            .map(|&p| bend(state.to_local(p)))
            .collect();
        for w in line.windows(2) {
            length += w[0].distance(w[1]);
        }
        for &q in &line {
            let d = bevy_incision::mesh::metrics::point_polyline_distance(q, &bent_path);
            assert!(
                d <= h / 4.0,
                "incision point {q} is {d} from the path (h = {h})"
            );
        }
    }
    assert!(length > 6.0, "the incision runs across the sheet: {length}");
    // The rendered mesh is the cut surface bent: every vertex where the bend
    // puts its flat position (within rounding), and not flat.
    let out = mesh_of(&app, surface);
    let kernel = state.mesh();
    let mut rendered = positions(&out);
    rendered.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut expected: Vec<[f32; 3]> = kernel
        .vertices()
        .map(|v| {
            bend(state.to_local(kernel.position(v)))
                .as_vec3()
                .to_array()
        })
        .collect();
    expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for p in &rendered {
        let near = expected
            .iter()
            .map(|q| Vec3::from(*q).distance(Vec3::from(*p)))
            .fold(f32::INFINITY, f32::min);
        assert!(
            near < 2e-2 * h as f32,
            "rendered {p:?} is {near} from the bent cut mesh"
        );
    }
    assert!(
        rendered.iter().any(|p| p[1] > 1.0),
        "the rendered mesh is bent"
    );
    // Normals are turned with the bend.
    let Some(V::Float32x3(normals)) = out.attribute(Mesh::ATTRIBUTE_NORMAL) else {
        panic!("normals")
    };
    let far = positions(&out)
        .iter()
        .position(|p| p[0] > 6.0)
        .expect("a vertex far along the bend");
    assert!(Vec3::from(normals[far]).x < -0.5, "{:?}", normals[far]);
}

#[test]
fn a_deformation_of_the_wrong_size_is_ignored_with_a_warning_and_removing_it_unbends() {
    let mut app = app();
    let input = flat_grid_mesh(4);
    let flat = positions(&input);
    let surface = spawn_surface(&mut app, input, Vec3::ZERO);
    app.update();
    app.world_mut().entity_mut(surface).insert(DeformedSurface {
        positions: vec![Vec3::ZERO; 3],
        render: true,
    });
    app.update();
    let scalpel = spawn_scalpel(&mut app, above(-0.5, 1.5, Vec3::ZERO));
    for k in 0..=50 {
        move_to(
            &mut app,
            scalpel,
            above(-0.5 + 0.1 * k as f64, 1.5, Vec3::ZERO),
        );
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert_eq!(state.incisions().len(), 1, "cut as an undeformed surface");
    // A right one bends it; taking it away unbends it.
    let lifted: Vec<Vec3> = flat
        .iter()
        .map(|p| Vec3::from(*p) + Vec3::Y * 3.0)
        .collect();
    app.world_mut().entity_mut(surface).insert(DeformedSurface {
        positions: lifted,
        render: true,
    });
    app.update();
    assert!(
        positions(&mesh_of(&app, surface))
            .iter()
            .all(|p| (p[1] - 3.0).abs() < 1e-4)
    );
    app.world_mut()
        .entity_mut(surface)
        .remove::<DeformedSurface>();
    app.update();
    assert!(
        positions(&mesh_of(&app, surface))
            .iter()
            .all(|p| p[1].abs() < 1e-4)
    );
}

/// The joints' weights along the tube: joint 1's share rises smoothly from
/// x = 1.5 to x = 2.5.
fn weight_of_joint_1(x: f32) -> f32 {
    let t = ((x - 1.5) / 1.0).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// An open tube along x from 0 to 4, radius 0.5, skinned to two joints.
fn skinned_tube() -> Mesh {
    use bevy::mesh::{Indices, PrimitiveTopology};
    let (rings, around) = (40usize, 16usize);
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
fn joint_1(angle: f32) -> Transform {
    Transform::from_xyz(2.0, 0.0, 0.0).with_rotation(Quat::from_rotation_z(angle))
}

/// A bind-pose point skinned with the tube's weights.
fn posed(p: Vec3, angle: f32) -> Vec3 {
    let w1 = weight_of_joint_1(p.x);
    let m1 = joint_1(angle).to_matrix() * Mat4::from_translation(Vec3::new(-2.0, 0.0, 0.0));
    let m = Mat4::IDENTITY * (1.0 - w1) + m1 * w1;
    m.transform_point3(p)
}

/// A blade standing on the posed tube above bind-pose point `p` of its top.
fn blade_on_posed_tube(p: Vec3, angle: f32) -> Transform {
    let q = posed(p, angle);
    let n = (posed(p + Vec3::Y * 0.01, angle) - q).normalize();
    let head = q + n * 0.6;
    Transform::from_translation(head).with_rotation(Quat::from_rotation_arc(Vec3::NEG_Y, -n))
}

#[test]
fn a_skinned_tube_bent_by_its_joint_is_cut_where_the_blade_meets_the_posed_skin() {
    use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
    let mut app = app();
    let angle = 60f32.to_radians();
    let j0 = app.world_mut().spawn(Transform::default()).id();
    let j1 = app.world_mut().spawn(joint_1(angle)).id();
    let inverse = app
        .world_mut()
        .resource_mut::<Assets<SkinnedMeshInverseBindposes>>()
        .add(SkinnedMeshInverseBindposes::from(vec![
            Mat4::IDENTITY,
            Mat4::from_translation(Vec3::new(-2.0, 0.0, 0.0)),
        ]));
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(skinned_tube());
    let surface = app
        .world_mut()
        .spawn((
            Mesh3d(handle),
            Transform::default(),
            CuttableSurface::default(),
            SkinnedMesh {
                inverse_bindposes: inverse,
                joints: vec![j0, j1],
            },
        ))
        .id();
    let top = |x: f32| Vec3::new(x, 0.5, 0.02);
    let scalpel = app
        .world_mut()
        .spawn((
            Scalpel { length: 0.8 },
            blade_on_posed_tube(top(0.4), angle),
        ))
        .id();
    app.update();
    app.update();
    let xs: Vec<f32> = (0..=30).map(|k| 0.4 + 0.1 * k as f32).collect();
    for &x in &xs {
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() =
            blade_on_posed_tube(top(x), angle);
        app.update();
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
    assert!(
        app.world()
            .get::<DeformedSurface>(surface)
            .is_some_and(|d| !d.render),
        "the plugin posed the skin itself, for the sweep only"
    );
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    let h = bevy_incision::mesh::metrics::mean_edge_length(state.mesh());
    let path: Vec<DVec3> = xs
        .iter()
        .map(|&x| posed(top(x), angle).as_dvec3())
        .collect();
    let mut length = 0.0;
    for r in state.incisions() {
        let line: Vec<DVec3> = r
            .realized
            .iter()
            .map(|&p| posed(state.to_local(p).as_vec3(), angle).as_dvec3())
            .collect();
        for w in line.windows(2) {
            length += w[0].distance(w[1]);
        }
        for &q in &line {
            let d = bevy_incision::mesh::metrics::point_polyline_distance(q, &path);
            assert!(
                d <= h / 4.0,
                "skinned again, {q} is {d} from the blade's path (h = {h})"
            );
        }
    }
    assert!(length > 2.0, "the cut runs along the posed tube: {length}");
    // Every vertex of the rendered cut mesh carries the weights the tube has
    // where it is, so the GPU skins the cut as the CPU posed it.
    let out = mesh_of(&app, surface);
    let (Some(V::Float32x3(p)), Some(V::Float32x4(w)), Some(V::Uint16x4(j))) = (
        out.attribute(Mesh::ATTRIBUTE_POSITION),
        out.attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT),
        out.attribute(Mesh::ATTRIBUTE_JOINT_INDEX),
    ) else {
        panic!("skinning attributes")
    };
    for i in 0..p.len() {
        let on_1: f32 = (0..4).filter(|&k| j[i][k] == 1).map(|k| w[i][k]).sum();
        let want = weight_of_joint_1(p[i][0]);
        assert!(
            (on_1 - want).abs() < 0.1,
            "vertex at {:?}: weight {on_1} on the elbow, the tube has {want} there ({:?} {:?})",
            p[i],
            j[i],
            w[i]
        );
    }
    // Pulled out, then a second stroke while the joint keeps moving: a
    // valid mesh after every step.
    let out = blade_on_posed_tube(top(3.4), angle).with_translation(Vec3::Y * 5.0);
    *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = out;
    app.update();
    let beside = |x: f32| Vec3::new(x, 0.45, -0.2);
    for k in 0..=40 {
        let a = (45.0 + 15.0 * (k as f32 * 0.4).sin()).to_radians();
        *app.world_mut().get_mut::<Transform>(j1).unwrap() = joint_1(a);
        let x = 0.4 + 0.08 * k as f32;
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = blade_on_posed_tube(beside(x), a);
        app.update();
        let state = app.world().get::<SurfaceCutState>(surface).unwrap();
        state.mesh().validate().unwrap();
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(state.incisions().len() >= 2, "the second stroke cut too");
}
