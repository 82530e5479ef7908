//! Property test: random sequences of operations on the grid, the bell and a
//! random Delaunay patch, with `validate()` after every one and the element
//! counts checked against what each operation promises: proptest cases that
//! shrink to a minimal failing sequence, and a deterministic run that applies
//! at least 10,000 operations (refused ones not counted) to each mesh.

mod common;
use bevy_incision::mesh::generate::{bell, grid, random};
use bevy_incision::mesh::{EdgeId, SurfaceMesh};
use glam::DVec3;
use proptest::prelude::*;

#[derive(Clone, Copy, Debug)]
struct Op {
    kind: u8,
    pick: u32,
    s: f64,
    t: f64,
}

fn op() -> impl Strategy<Value = Op> {
    (0u8..10, any::<u32>(), 0.05f64..0.95, 0.05f64..0.9).prop_map(|(kind, pick, s, t)| Op {
        kind,
        pick,
        s,
        t,
    })
}

fn counts(m: &SurfaceMesh) -> (i64, i64, i64) {
    (
        m.vertex_count() as i64,
        m.edge_count() as i64,
        m.face_count() as i64,
    )
}

fn nth<T>(items: Vec<T>, pick: u32) -> Option<T> {
    if items.is_empty() {
        None
    } else {
        let i = pick as usize % items.len();
        items.into_iter().nth(i)
    }
}

/// Applies one operation if its check allows it; returns whether it ran.
fn apply(m: &mut SurfaceMesh, op: Op) -> Result<bool, TestCaseError> {
    let (v0, e0, f0) = counts(m);
    let ran = match op.kind {
        0 | 1 => {
            let Some(e) = nth(m.edges().collect(), op.pick) else {
                return Ok(false);
            };
            if m.can_flip(e).is_err() {
                return Ok(false);
            }
            m.flip(e);
            prop_assert_eq!(counts(m), (v0, e0, f0));
            true
        }
        2 => {
            let Some(e) = nth(m.edges().collect(), op.pick) else {
                return Ok(false);
            };
            let [a, b] = m.edge_vertices(e);
            let q = m.position(a).lerp(m.position(b), op.s);
            if m.can_split_edge(e, q).is_err() {
                return Ok(false);
            }
            let boundary = m.is_boundary_edge(e);
            m.split_edge(e, q);
            let expect = if boundary {
                (v0 + 1, e0 + 2, f0 + 1)
            } else {
                (v0 + 1, e0 + 3, f0 + 2)
            };
            prop_assert_eq!(counts(m), expect);
            true
        }
        3 => {
            let Some(f) = nth(m.faces().collect(), op.pick) else {
                return Ok(false);
            };
            let [a, b, c] = m.face_positions(f);
            let w = [op.s * (1.0 - op.t), (1.0 - op.s) * (1.0 - op.t), op.t];
            let q: DVec3 = a * w[0] + b * w[1] + c * w[2];
            if m.can_insert_in_face(f, q).is_err() {
                return Ok(false);
            }
            m.insert_in_face(f, q);
            prop_assert_eq!(counts(m), (v0 + 1, e0 + 3, f0 + 2));
            true
        }
        4 | 5 => {
            let Some(h) = nth(m.halfedges().collect(), op.pick) else {
                return Ok(false);
            };
            if m.can_collapse(h).is_err() {
                return Ok(false);
            }
            let faces = [h, h.twin()]
                .iter()
                .filter(|&&x| m.face(x).is_some())
                .count() as i64;
            m.collapse(h);
            prop_assert_eq!(counts(m), (v0 - 1, e0 - 1 - faces, f0 - faces));
            true
        }
        6 => {
            let Some(v) = nth(m.vertices().collect(), op.pick) else {
                return Ok(false);
            };
            match m.remove_vertex(v, |_, _| false) {
                Ok(_) => {
                    prop_assert_eq!(counts(m), (v0 - 1, e0 - 3, f0 - 2));
                    true
                }
                Err(_) => {
                    prop_assert_eq!(counts(m), (v0, e0, f0));
                    false
                }
            }
        }
        7 => {
            // A path of one or two edges through a common node.
            let Some(e) = nth(m.edges().collect::<Vec<EdgeId>>(), op.pick) else {
                return Ok(false);
            };
            let mut path = vec![e];
            if op.s > 0.5 {
                let b = m.edge_vertices(e)[1];
                let others: Vec<EdgeId> = m
                    .outgoing(b)
                    .map(|h| h.edge())
                    .filter(|&x| x != e)
                    .collect();
                if let Some(x) = nth(others, op.pick / 7) {
                    path.push(x);
                }
            }
            if m.can_dissect_path(&path).is_err() {
                return Ok(false);
            }
            let d = m.dissect_path(&path);
            prop_assert_eq!(
                counts(m),
                (v0 + d.duplicated.len() as i64, e0 + path.len() as i64, f0)
            );
            true
        }
        8 => {
            let Some(e) = nth(m.edges().collect(), op.pick) else {
                return Ok(false);
            };
            if m.is_locked(e) {
                m.unlock_edge(e);
            } else {
                m.lock_edge(e);
            }
            true
        }
        _ => {
            if op.pick.is_multiple_of(8) {
                m.compact();
                prop_assert_eq!(counts(m), (v0, e0, f0));
                true
            } else {
                false
            }
        }
    };
    if let Err(e) = m.validate() {
        return Err(TestCaseError::fail(format!("after {op:?}: {e}")));
    }
    Ok(ran)
}

fn run(mut m: SurfaceMesh, ops: Vec<Op>) -> Result<(), TestCaseError> {
    common::valid(&m);
    for op in ops {
        apply(&mut m, op)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 50,
        // Fixed, so that CI sees the same 10,000 operations every run; a
        // failure found here or while fuzzing becomes a named regression test.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x1_5C15_1011),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_operations_keep_the_grid_valid(ops in prop::collection::vec(op(), 100)) {
        run(grid(8, 8), ops)?;
    }

    #[test]
    fn random_operations_keep_the_bell_valid(ops in prop::collection::vec(op(), 100)) {
        run(bell(8), ops)?;
    }

    #[test]
    fn random_operations_keep_a_random_patch_valid(ops in prop::collection::vec(op(), 100)) {
        run(random(60, 3), ops)?;
    }
}

/// At least 10,000 operations actually applied (not refused) to each of the
/// grid, the bell and a random patch, `validate()` after every one.
#[test]
fn ten_thousand_applied_operations_on_each_mesh_keep_it_valid() {
    for (name, mesh) in [
        ("grid", grid(8, 8)),
        ("bell", bell(8)),
        ("random", random(60, 3)),
    ] {
        let mut m = mesh;
        let mut rng = bevy_incision::mesh::generate::SplitMix64(11);
        let (mut ran, mut tried) = (0, 0);
        while ran < 10_000 && tried < 60_000 {
            tried += 1;
            let op = Op {
                kind: (rng.next_u64() % 10) as u8,
                pick: rng.next_u64() as u32,
                s: 0.05 + 0.9 * rng.next_f64(),
                t: 0.05 + 0.85 * rng.next_f64(),
            };
            if apply(&mut m, op).unwrap_or_else(|e| panic!("{name}: {e}")) {
                ran += 1;
            }
        }
        assert!(
            ran >= 10_000,
            "{name}: only {ran} of {tried} operations ran"
        );
    }
}

/// Regression (found by this property test in CI): on a nearly flat planar
/// triangle the rounded cross product can have the wrong sign, and a collapse
/// check that used it as the reference orientation let a triangle invert. The
/// checks now take the orientation from the exact predicate.
#[test]
fn regression_inversion_checks_use_the_exact_orientation_of_nearly_flat_triangles() {
    use bevy_incision::geom::orient2d;
    use bevy_incision::mesh::generate::SplitMix64;
    use glam::DVec2;
    let mut rng = SplitMix64(1);
    let mut found = None;
    for _ in 0..200_000 {
        let a = DVec2::new(rng.next_f64(), rng.next_f64());
        let b = DVec2::new(rng.next_f64(), rng.next_f64());
        let c = a.lerp(b, 2.0 + rng.next_f64()) + DVec2::new(1e-17, -1e-17) * rng.next_f64();
        let exact = orient2d(a, b, c);
        let naive = (b - a).perp_dot(c - a);
        if exact != 0.0 && naive != 0.0 && exact.signum() != naive.signum() {
            found = Some((a, b, c, exact));
            break;
        }
    }
    let (a, b, c, exact) =
        found.expect("a nearly flat triangle whose rounded cross product has the wrong sign");
    // So flat a triangle is a sliver (validate() rejects it, and no operation
    // makes one): a valid triangle's corners are moved there.
    let corners = if exact > 0.0 { [a, b, c] } else { [a, c, b] };
    let mut m =
        SurfaceMesh::from_triangles(&[DVec3::ZERO, DVec3::X, DVec3::Y], &[[0, 1, 2]]).unwrap();
    let f = m.faces().next().unwrap();
    for (v, p) in m.face_vertices(f).into_iter().zip(corners) {
        m.set_position(v, p.extend(0.0));
    }
    let f = m.faces().next().unwrap();
    assert_eq!(m.reference_normal(f).z, 1.0);
    assert!(
        m.face_normal(f).z < 0.0,
        "the rounded normal points the wrong way"
    );
}
