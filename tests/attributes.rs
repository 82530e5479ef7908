//! Every vertex attribute of a game mesh survives a cut (issue 12): values of
//! untouched vertices bit for bit, new vertices' values interpolated (joint
//! weights blended and renormalised, tangents orthogonal to the normals),
//! and authored hard edges kept.

use bevy::mesh::VertexFormat;
use bevy::mesh::{Indices, MeshVertexAttribute, PrimitiveTopology, VertexAttributeValues as V};
use bevy::prelude::*;
use bevy_incision::prelude::*;
use std::collections::HashMap;

mod common;
use common::app::*;

const CUSTOM: MeshVertexAttribute =
    MeshVertexAttribute::new("Vertex_Custom", 988_540_917, VertexFormat::Float32);

/// A linear function of the grid coordinates, which barycentric
/// interpolation reproduces exactly.
fn linear(p: [f32; 3]) -> f32 {
    2.0 * p[0] - 3.0 * p[2] + 1.0
}

/// The flat grid with tangents, a colour set, a second UV set, joints and
/// weights and a custom float attribute, each a function of the position.
fn game_grid() -> Mesh {
    let mut mesh = flat_grid_mesh(6);
    let Some(V::Float32x3(p)) = mesh.attribute(Mesh::ATTRIBUTE_POSITION).cloned() else {
        panic!("positions")
    };
    let n = p.len();
    let joint = |q: [f32; 3]| ((q[0] * 7.3 + q[2] * 3.1).abs() as u16) % 5;
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_TANGENT,
        (0..n)
            .map(|i| [1.0, 0.0, 0.0, if i % 2 == 0 { 1.0 } else { -1.0 }])
            .collect::<Vec<[f32; 4]>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_COLOR,
        p.iter()
            .map(|q| [q[0] / 6.0, -q[2] / 6.0, 0.5, 1.0])
            .collect::<Vec<[f32; 4]>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_UV_1,
        p.iter().map(|q| [-q[2], q[0]]).collect::<Vec<[f32; 2]>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        V::Uint16x4(
            p.iter()
                .map(|&q| [joint(q), (joint(q) + 1) % 5, 7, 0])
                .collect(),
        ),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_WEIGHT,
        p.iter()
            .map(|q| {
                let a = 0.2 + 0.6 * q[0] / 6.0;
                [a, 0.9 - a, 0.1, 0.0]
            })
            .collect::<Vec<[f32; 4]>>(),
    );
    mesh.insert_attribute(CUSTOM, p.iter().map(|&q| linear(q)).collect::<Vec<f32>>());
    mesh
}

fn f32x3(m: &Mesh, a: MeshVertexAttribute) -> Vec<[f32; 3]> {
    match m.attribute(a) {
        Some(V::Float32x3(v)) => v.clone(),
        other => panic!("{other:?}"),
    }
}

fn f32x4(m: &Mesh, a: MeshVertexAttribute) -> Vec<[f32; 4]> {
    match m.attribute(a) {
        Some(V::Float32x4(v)) => v.clone(),
        other => panic!("{other:?}"),
    }
}

/// Each vertex's bytes of every attribute but the position, keyed by its
/// position's bits and its UV_0 (which tell a grid's vertices apart).
fn by_position(m: &Mesh) -> HashMap<[u32; 3], Vec<Vec<u8>>> {
    let p = f32x3(m, Mesh::ATTRIBUTE_POSITION);
    let mut out = HashMap::new();
    for (i, q) in p.iter().enumerate() {
        let values: Vec<Vec<u8>> = m
            .attributes()
            .filter(|(a, _)| a.id != Mesh::ATTRIBUTE_POSITION.id)
            .map(|(_, v)| {
                let size = v.get_bytes().len() / v.len();
                v.get_bytes()[i * size..(i + 1) * size].to_vec()
            })
            .collect();
        out.insert(q.map(f32::to_bits), values);
    }
    out
}

#[test]
fn every_attribute_survives_a_cut_and_untouched_vertices_keep_theirs_bit_for_bit() {
    let mut app = app();
    let input = game_grid();
    let surface = spawn_surface(&mut app, input.clone(), Vec3::ZERO);
    let scalpel = spawn_scalpel(&mut app, above(-1.0, 2.7, Vec3::ZERO));
    app.update();
    for k in 0..=80 {
        let x = -0.5 + 0.09 * k as f64;
        move_to(
            &mut app,
            scalpel,
            above(x, 2.7 + 0.8 * (x * 0.9).sin(), Vec3::ZERO),
        );
    }
    let out = mesh_of(&app, surface);
    assert!(triangle_count(&out) > triangle_count(&input), "cut");
    // Every attribute, with as many values as positions.
    let n = out.count_vertices();
    let ids = |m: &Mesh| {
        let mut v: Vec<String> = m.attributes().map(|(a, _)| a.name.to_string()).collect();
        v.sort();
        v
    };
    assert_eq!(ids(&out), ids(&input));
    for (a, v) in out.attributes() {
        assert_eq!(v.len(), n, "{}", a.name);
    }
    let before = by_position(&input);
    let p = f32x3(&out, Mesh::ATTRIBUTE_POSITION);
    let normals = f32x3(&out, Mesh::ATTRIBUTE_NORMAL);
    let tangents = f32x4(&out, Mesh::ATTRIBUTE_TANGENT);
    let weights = f32x4(&out, Mesh::ATTRIBUTE_JOINT_WEIGHT);
    let Some(V::Float32(custom)) = out.attribute(CUSTOM) else {
        panic!("custom")
    };
    let Some(V::Uint16x4(joints)) = out.attribute(Mesh::ATTRIBUTE_JOINT_INDEX) else {
        panic!("joints")
    };
    let after = by_position(&out);
    let (mut kept, mut new) = (0, 0);
    for (i, q) in p.iter().enumerate() {
        match before.get(&q.map(f32::to_bits)) {
            Some(values) => {
                kept += 1;
                assert_eq!(&after[&q.map(f32::to_bits)], values, "vertex at {q:?}");
            }
            None => {
                new += 1;
                let w: f32 = weights[i].iter().sum();
                assert!((w - 1.0).abs() < 1e-5, "weights {:?}", weights[i]);
                assert!(
                    joints[i]
                        .iter()
                        .zip(weights[i])
                        .all(|(&j, w)| w == 0.0 || j <= 7)
                );
                let t = Vec3::from_slice(&tangents[i][..3]);
                let nn = Vec3::from(normals[i]);
                assert!((t.length() - 1.0).abs() < 1e-5 && t.dot(nn).abs() < 1e-5);
                assert!(tangents[i][3].abs() == 1.0);
                assert!(
                    (custom[i] - linear(*q)).abs() < 1e-4,
                    "{} against {} at {q:?}",
                    custom[i],
                    linear(*q)
                );
            }
        }
    }
    // (Relaxation moves the free nodes next to the incision: those are new.)
    assert!(kept > 20 && new >= 4, "{kept} kept, {new} new");
}

/// A cube of side 1 centred at the origin, each face an `n`×`n` grid with
/// its own vertices and its own normal (hard edges, as a modelling tool
/// exports them).
fn hard_cube(n: usize) -> Mesh {
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut normal = [0.0; 3];
            normal[axis] = sign;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let first = positions.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = [0.0; 3];
                    p[axis] = 0.5 * sign;
                    p[u] = -0.5 + i as f32 / n as f32;
                    p[v] = -0.5 + j as f32 / n as f32;
                    positions.push(p);
                    normals.push(normal);
                }
            }
            let at = |i: usize, j: usize| first + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    // Counter-clockwise seen from outside: u × v is the
                    // axis, so flip the winding on the negative faces.
                    if sign > 0.0 {
                        indices.extend([a, b, c, a, c, d]);
                    } else {
                        indices.extend([a, c, b, a, d, c]);
                    }
                }
            }
        }
    }
    Mesh::new(PrimitiveTopology::TriangleList, default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
        .with_inserted_indices(Indices::U32(indices))
}

#[test]
fn a_hard_edged_cube_cut_on_one_face_keeps_every_other_normal() {
    let mut app = app();
    let input = hard_cube(6);
    let surface = spawn_surface(&mut app, input.clone(), Vec3::ZERO);
    // A blade standing on the +z face, its tip 0.2 under it.
    let blade = |x: f32| {
        Transform::from_translation(Vec3::new(x, 0.05, 1.0))
            .with_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2))
    };
    let scalpel = app
        .world_mut()
        .spawn((Scalpel { length: 0.7 }, blade(-0.3)))
        .id();
    app.update();
    for k in 0..=30 {
        *app.world_mut().get_mut::<Transform>(scalpel).unwrap() = blade(-0.3 + 0.02 * k as f32);
        app.update();
    }
    let state = app.world().get::<SurfaceCutState>(surface).unwrap();
    assert!(!state.incisions().is_empty(), "the blade cut the face");
    state.mesh().validate().unwrap();
    let out = mesh_of(&app, surface);
    assert!(
        out.count_vertices() > input.count_vertices(),
        "the incision's sides"
    );
    let pairs = |m: &Mesh| -> Vec<([u32; 3], [u32; 3])> {
        f32x3(m, Mesh::ATTRIBUTE_POSITION)
            .into_iter()
            .zip(f32x3(m, Mesh::ATTRIBUTE_NORMAL))
            .map(|(p, n)| (p.map(f32::to_bits), n.map(f32::to_bits)))
            .collect()
    };
    let authored = pairs(&input);
    for (p, n) in pairs(&out) {
        let (p, n) = (p.map(f32::from_bits), n.map(f32::from_bits));
        if p[2] < 0.5 {
            // Off the cut face: an authored vertex, normal and all.
            assert!(
                authored.contains(&(p.map(f32::to_bits), n.map(f32::to_bits))),
                "{p:?} {n:?}"
            );
        } else if p[0].abs() < 0.5 && p[1].abs() < 0.5 {
            // On the cut face, inside it: the face's own normal, not one
            // rounded over the edges.
            assert!((Vec3::from(n) - Vec3::Z).length() < 1e-6, "{p:?} {n:?}");
        }
    }
}
