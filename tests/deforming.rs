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
use common::tube::*;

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

/// The positions of the vertices the triangles use: a vertex the cut no
/// longer uses keeps its slot in the buffer (and its last position) until
/// another takes it, but is not drawn.
fn drawn_positions(mesh: &Mesh) -> Vec<[f32; 3]> {
    let all = positions(mesh);
    let mut used = vec![false; all.len()];
    for i in mesh.indices().expect("indices").iter() {
        used[i] = true;
    }
    all.into_iter()
        .zip(used)
        .filter_map(|(p, u)| u.then_some(p))
        .collect()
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
    let drawn = drawn_positions(&mesh_of(&app, surface));
    assert!(drawn.len() > 25, "{}", drawn.len());
    assert!(drawn.iter().all(|p| (p[1] - 3.0).abs() < 1e-4), "{drawn:?}");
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
#[test]
fn a_skinned_tube_bent_by_its_joint_is_cut_where_the_blade_meets_the_posed_skin() {
    let mut app = app();
    let angle = 60f32.to_radians();
    let (surface, j1) = spawn_skinned(&mut app, skinned_tube(40, 16), angle);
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
        app.world().get::<DeformedSurface>(surface).is_none(),
        "the plugin posed the skin itself, only where the blade is"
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

#[test]
fn a_skin_whose_weights_are_no_mean_is_posed_whole_and_still_cut_where_the_blade_meets_it() {
    let mut app = app();
    let angle = 30f32.to_radians();
    // Weights summing to 0.4 nowhere near the elbow's joint: no weighted
    // mean, so no Skin; the plugin poses every vertex as the GPU would.
    let mut mesh = skinned_tube(40, 16);
    if let Some(V::Float32x4(w)) = mesh.attribute_mut(Mesh::ATTRIBUTE_JOINT_WEIGHT) {
        w[0] = [0.2, 0.2, 0.0, 0.0];
    }
    let (surface, _) = spawn_skinned(&mut app, mesh, angle);
    let top = |x: f32| Vec3::new(x, 0.5, 0.02);
    let scalpel = app
        .world_mut()
        .spawn((
            Scalpel { length: 0.8 },
            blade_on_posed_tube(top(2.4), angle),
        ))
        .id();
    app.update();
    app.update();
    for k in 0..=10 {
        let x = 2.4 + 0.1 * k as f32;
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() =
            blade_on_posed_tube(top(x), angle);
        app.update();
    }
    // Lifted out, the incision ends where the blade last met the skin (while
    // it runs, its record holds only the points behind the active node).
    let out = blade_on_posed_tube(top(3.4), angle).with_translation(Vec3::Y * 5.0);
    *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = out;
    app.update();
    assert!(
        app.world()
            .get::<DeformedSurface>(surface)
            .is_some_and(|d| !d.render),
        "posed whole, for the sweep only"
    );
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    state.mesh().validate().unwrap();
    let h = bevy_incision::mesh::metrics::mean_edge_length(state.mesh());
    let path: Vec<DVec3> = (0..=10)
        .map(|k| posed(top(2.4 + 0.1 * k as f32), angle).as_dvec3())
        .collect();
    let mut points = 0;
    for r in state.incisions() {
        for &p in &r.realized {
            let q = posed(state.to_local(p).as_vec3(), angle).as_dvec3();
            let d = bevy_incision::mesh::metrics::point_polyline_distance(q, &path);
            assert!(d <= h / 4.0, "{q} is {d} from the blade's path");
            points += 1;
        }
    }
    assert!(points > 3, "the blade cut the posed skin");
}
