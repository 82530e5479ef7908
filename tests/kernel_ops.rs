//! Fixture tests for every topological operation: its success and each of its
//! refusals, with `validate()` after every mutation.

mod common;
use bevy_incision::mesh::delaunay::{self, is_delaunay};
use bevy_incision::mesh::generate::{grid, one_ring};
use bevy_incision::mesh::{
    CollapseRefusal, DissectRefusal, FlipRefusal, InsertRefusal, RemoveRefusal, SplitRefusal,
    SurfaceMesh,
};
use common::*;
use glam::{DVec2, DVec3};

// ----- flip -------------------------------------------------------------

#[test]
fn flip_swaps_the_diagonal_of_the_unit_square() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    assert_eq!(m.can_flip(e), Ok(()));
    let area = total_area(&m);
    m.flip(e);
    valid(&m);
    let [a, b] = m.edge_vertices(e);
    let mut ends = [m.position(a), m.position(b)].map(|q| (q.x, q.y));
    ends.sort_by(|x, y| x.partial_cmp(y).unwrap());
    assert_eq!(ends, [(0.0, 1.0), (1.0, 0.0)]);
    assert_eq!(m.face_count(), 2);
    assert!((total_area(&m) - area).abs() < 1e-15);
    // Texture coordinates follow the corners.
    for f in m.faces() {
        for h in m.face_halfedges(f) {
            let q = m.position(m.origin(h));
            assert_eq!(m.corner_uv(h), DVec2::new(q.x, q.y));
        }
    }
}

#[test]
fn flip_refuses_boundary_edges() {
    let m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    assert_eq!(m.can_flip(e), Err(FlipRefusal::Boundary));
}

#[test]
fn flip_refuses_locked_edges_until_unlocked() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    m.lock_edge(e);
    assert!(m.is_locked(e));
    assert_eq!(m.can_flip(e), Err(FlipRefusal::Locked));
    m.unlock_edge(e);
    assert_eq!(m.can_flip(e), Ok(()));
}

#[test]
fn flip_refuses_when_the_new_edge_exists_figure_5_9() {
    // A degree-3 node: flipping a spoke would make an outer edge twice.
    let m = one_ring(3);
    let centre = vertex_at(&m, p(0.0, 0.0));
    for h in m.outgoing(centre).collect::<Vec<_>>() {
        assert_eq!(m.can_flip(h.edge()), Err(FlipRefusal::NewEdgeExists));
    }
    // Every edge of the closed tetrahedron.
    let t = tetrahedron();
    for e in t.edges() {
        assert_eq!(t.can_flip(e), Err(FlipRefusal::NewEdgeExists));
    }
}

#[test]
fn flip_refuses_a_non_convex_quadrilateral() {
    let m = dart();
    let e = edge_between(&m, p(0.0, 0.0), p(2.0, 0.0));
    assert_eq!(m.can_flip(e), Err(FlipRefusal::WouldInvert));
}

#[test]
fn flip_refuses_texture_seams() {
    let m = seamed_square();
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    assert!(m.is_seam_edge(e));
    assert_eq!(m.can_flip(e), Err(FlipRefusal::UvSeam));
}

#[test]
fn flip_refuses_dead_edges() {
    let mut m = grid(2, 2);
    let h = halfedge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    let e = h.edge();
    m.collapse(h);
    valid(&m);
    assert!(!m.is_edge_alive(e));
    assert_eq!(m.can_flip(e), Err(FlipRefusal::Dead));
}

#[test]
#[should_panic(expected = "bevy_incision bug")]
fn flip_asserts_its_check() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    m.flip(e);
}

// ----- split an edge ----------------------------------------------------

#[test]
fn split_interior_edge_makes_four_triangles_and_interpolates_uvs() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    let area = total_area(&m);
    let v = m.split_edge(e, p(0.25, 0.25));
    valid(&m);
    assert_eq!(
        (m.face_count(), m.vertex_count(), m.edge_count()),
        (4, 5, 8)
    );
    assert_eq!(m.degree(v), 4);
    assert!(!m.is_boundary_vertex(v));
    assert!((m.vertex_uv(v) - DVec2::new(0.25, 0.25)).length() < 1e-15);
    assert!(!m.is_seam_vertex(v));
    assert!((total_area(&m) - area).abs() < 1e-15);
}

#[test]
fn split_boundary_edge_makes_two_triangles_and_a_boundary_node() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    let v = m.split_edge(e, p(0.5, 0.0));
    valid(&m);
    assert_eq!((m.face_count(), m.vertex_count()), (3, 5));
    assert!(m.is_boundary_vertex(v));
    assert_eq!(m.boundary_loops().len(), 1);
    assert_eq!(m.boundary_loops()[0].len(), 5);
}

#[test]
fn split_keeps_a_locked_edge_locked_in_both_halves() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    m.lock_edge(e);
    let v = m.split_edge(e, p(0.5, 0.5));
    valid(&m);
    let locked: Vec<_> = m.outgoing(v).filter(|h| m.is_locked(h.edge())).collect();
    assert_eq!(locked.len(), 2);
}

#[test]
fn split_refuses_endpoints_non_finite_points_and_dead_edges() {
    let mut m = grid(1, 1);
    let e = edge_between(&m, p(0.0, 0.0), p(1.0, 1.0));
    assert_eq!(
        m.can_split_edge(e, p(0.0, 0.0)),
        Err(SplitRefusal::WouldInvert)
    );
    assert_eq!(
        m.can_split_edge(e, p(1.0, 1.0)),
        Err(SplitRefusal::WouldInvert)
    );
    // Far off the edge, beyond the opposite corner: a triangle would flip.
    assert_eq!(
        m.can_split_edge(e, p(2.0, -1.0)),
        Err(SplitRefusal::WouldInvert)
    );
    assert_eq!(
        m.can_split_edge(e, DVec3::new(f64::NAN, 0.0, 0.0)),
        Err(SplitRefusal::NotFinite)
    );
    let h = halfedge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    let dead = h.edge();
    m.collapse(h);
    assert_eq!(m.can_split_edge(dead, p(0.5, 0.0)), Err(SplitRefusal::Dead));
}

// ----- insert a point into a triangle ----------------------------------------

#[test]
fn insert_in_face_splits_it_in_three() {
    let mut m = single_triangle();
    let f = m.faces().next().unwrap();
    let v = m.insert_in_face(f, p(0.25, 0.25));
    valid(&m);
    assert_eq!(
        (m.face_count(), m.vertex_count(), m.edge_count()),
        (3, 4, 6)
    );
    assert_eq!(m.degree(v), 3);
    assert!((total_area(&m) - 0.5).abs() < 1e-15);
}

#[test]
fn insert_in_face_interpolates_corner_uvs() {
    let mut m = grid(1, 1);
    let f = m.faces().next().unwrap();
    let c = m.face_positions(f).iter().sum::<DVec3>() / 3.0;
    let v = m.insert_in_face(f, c);
    valid(&m);
    assert!((m.vertex_uv(v) - c.truncate()).length() < 1e-15);
}

#[test]
fn insert_in_face_refuses_points_on_edges_outside_and_non_finite() {
    let m = single_triangle();
    let f = m.faces().next().unwrap();
    assert_eq!(
        m.can_insert_in_face(f, p(0.5, 0.0)),
        Err(InsertRefusal::WouldInvert)
    );
    assert_eq!(
        m.can_insert_in_face(f, p(1.0, 1.0)),
        Err(InsertRefusal::WouldInvert)
    );
    assert_eq!(
        m.can_insert_in_face(f, DVec3::splat(f64::INFINITY)),
        Err(InsertRefusal::NotFinite)
    );
    let mut m = grid(1, 1);
    let dead = m.faces().next().unwrap();
    let h = m
        .face_halfedges(dead)
        .into_iter()
        .find(|&h| m.is_boundary_edge(h.edge()))
        .unwrap();
    m.collapse(h);
    valid(&m);
    assert!(!m.is_face_alive(dead));
    assert_eq!(
        m.can_insert_in_face(dead, p(0.2, 0.1)),
        Err(InsertRefusal::Dead)
    );
}

// ----- collapse -------------------------------------------------------------

#[test]
fn collapse_interior_edge_removes_two_triangles() {
    let mut m = grid(3, 3);
    let h = halfedge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    let area = total_area(&m);
    assert_eq!(m.can_collapse(h), Ok(()));
    let v = m.collapse(h);
    valid(&m);
    assert_eq!(m.position(v), p(2.0, 2.0));
    assert_eq!((m.face_count(), m.vertex_count()), (16, 15));
    assert!((total_area(&m) - area).abs() < 1e-12);
}

#[test]
fn collapse_boundary_edge_removes_one_triangle() {
    let mut m = grid(2, 1);
    let h = halfedge_between(&m, p(1.0, 0.0), p(2.0, 0.0));
    assert_eq!(m.can_collapse(h), Ok(()));
    m.collapse(h);
    valid(&m);
    assert_eq!((m.face_count(), m.vertex_count()), (3, 5));
}

#[test]
fn collapse_refuses_locked_edges() {
    let mut m = grid(3, 3);
    let h = halfedge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    m.lock_edge(h.edge());
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::Locked));
}

#[test]
fn collapse_refuses_to_pinch_the_boundary() {
    let m = grid(2, 1);
    let h = halfedge_between(&m, p(1.0, 0.0), p(1.0, 1.0));
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::PinchesBoundary));
}

#[test]
fn collapse_refuses_to_leave_a_dangling_edge() {
    let m = single_triangle();
    let h = halfedge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::DanglingEdge));
}

#[test]
fn collapse_refuses_when_the_link_condition_fails() {
    // In a one-ring of 3, the rim nodes share the centre and the third rim node.
    let m = one_ring(3);
    let rim: Vec<_> = m.vertices().filter(|&v| m.is_boundary_vertex(v)).collect();
    let h = m.find_halfedge(rim[0], rim[1]).unwrap();
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::LinkCondition));
}

#[test]
fn collapse_refuses_to_duplicate_a_face() {
    let m = tetrahedron();
    let h = m.halfedges().next().unwrap();
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::DuplicateFace));
}

#[test]
fn collapse_refuses_to_mix_texture_charts() {
    let m = seamed_square();
    let h = halfedge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::UvSeam));
}

#[test]
fn collapse_refuses_to_invert_a_triangle() {
    let m = concave_fan();
    let h = halfedge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::WouldInvert));
    // The other way round is fine: the rim node moves onto the centre.
    let back = halfedge_between(&m, p(1.0, 0.0), p(0.0, 0.0));
    assert_eq!(m.can_collapse(back), Ok(()));
    let mut m = m;
    m.collapse(back);
    valid(&m);
}

#[test]
fn collapse_refuses_dead_edges() {
    let mut m = grid(3, 3);
    let h = halfedge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    m.collapse(h);
    assert_eq!(m.can_collapse(h), Err(CollapseRefusal::Dead));
}

// ----- dissect -------------------------------------------------------------

#[test]
fn dissect_an_interior_path_opens_a_hole_and_duplicates_its_middle_node() {
    let mut m = grid(4, 4);
    let path = [
        edge_between(&m, p(1.0, 1.0), p(2.0, 2.0)),
        edge_between(&m, p(2.0, 2.0), p(3.0, 3.0)),
    ];
    let (faces, verts) = (m.face_count(), m.vertex_count());
    let d = m.dissect_path(&path);
    valid(&m);
    assert_eq!(d.duplicated.len(), 1);
    assert_eq!(m.position(d.duplicated[0]), p(2.0, 2.0));
    assert_eq!((m.face_count(), m.vertex_count()), (faces, verts + 1));
    let loops = m.boundary_loops();
    assert_eq!(loops.len(), 2);
    assert!(loops.iter().any(|l| l.len() == 4));
    for pair in &d.edges {
        for &e in pair {
            assert!(m.is_boundary_edge(e));
        }
    }
}

#[test]
fn dissect_refuses_a_closed_slit() {
    let m = grid(4, 4);
    let e = edge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    assert_eq!(m.can_dissect(e), Err(DissectRefusal::ClosedSlit));
    assert_eq!(m.can_dissect_path(&[e, e]), Err(DissectRefusal::Repeated));
}

#[test]
fn dissect_from_the_boundary_duplicates_the_boundary_node() {
    let mut m = grid(4, 4);
    let e = edge_between(&m, p(1.0, 0.0), p(1.0, 1.0));
    let d = m.dissect(e);
    valid(&m);
    assert_eq!(d.duplicated.len(), 1);
    assert_eq!(m.position(d.duplicated[0]), p(1.0, 0.0));
    assert_eq!(m.boundary_loops().len(), 1);
    assert_eq!(m.vertex_count(), 26);
    // The duplicated node keeps its texture coordinate.
    assert_eq!(m.vertex_uv(d.duplicated[0]), DVec2::new(0.25, 0.0));
}

#[test]
fn dissect_a_path_across_the_mesh_cuts_it_in_two() {
    let mut m = grid(4, 4);
    let path: Vec<_> = (0..4)
        .map(|j| edge_between(&m, p(2.0, j as f64), p(2.0, j as f64 + 1.0)))
        .collect();
    let ds = m.dissect_path(&path);
    valid(&m);
    assert_eq!(ds.edges.len(), 4);
    // 5 nodes on x = 2 are duplicated.
    assert_eq!(m.vertex_count(), 25 + 5);
    assert_eq!(m.boundary_loops().len(), 2);
    // Two pieces of 16 triangles: every face reachable from the left one is left of x = 2.
    let left = m
        .faces()
        .filter(|&f| m.face_positions(f).iter().all(|q| q.x <= 2.0))
        .count();
    assert_eq!(left, 16);
}

#[test]
fn dissect_refuses_boundary_and_dead_edges() {
    let mut m = grid(2, 2);
    let b = edge_between(&m, p(0.0, 0.0), p(1.0, 0.0));
    assert_eq!(m.can_dissect(b), Err(DissectRefusal::Boundary));
    let e = edge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    m.dissect(e);
    assert_eq!(m.can_dissect(e), Err(DissectRefusal::Boundary));
    let mut m = grid(3, 3);
    let h = halfedge_between(&m, p(1.0, 1.0), p(2.0, 2.0));
    m.collapse(h);
    valid(&m);
    assert_eq!(m.can_dissect(h.edge()), Err(DissectRefusal::Dead));
}

// ----- remove a vertex -------------------------------------------------------

#[test]
fn remove_vertex_by_ear_flips_figure_5_10() {
    let mut m = grid(4, 4);
    let v = vertex_at(&m, p(2.0, 2.0));
    let area = total_area(&m);
    assert_eq!(m.degree(v), 6);
    let r = m.remove_vertex(v, |_, _| false).expect("removable");
    valid(&m);
    assert_eq!(r.ear_flips, 2);
    assert!(!m.is_vertex_alive(v));
    assert_eq!((m.face_count(), m.vertex_count()), (30, 24));
    assert!((total_area(&m) - area).abs() < 1e-12);
    for e in m.edges() {
        assert!(
            is_delaunay(&m, e) || m.can_flip(e).is_err(),
            "{e:?} left illegal"
        );
    }
}

#[test]
fn remove_vertex_refuses_boundary_and_dead_vertices() {
    let mut m = grid(2, 2);
    let b = vertex_at(&m, p(1.0, 0.0));
    assert_eq!(
        m.remove_vertex(b, |_, _| false),
        Err(RemoveRefusal::Boundary)
    );
    let v = vertex_at(&m, p(1.0, 1.0));
    m.remove_vertex(v, |_, _| false).unwrap();
    valid(&m);
    assert_eq!(m.remove_vertex(v, |_, _| false), Err(RemoveRefusal::Dead));
}

#[test]
fn remove_vertex_undoes_itself_when_no_ear_can_flip() {
    let mut m = grid(2, 2);
    let v = vertex_at(&m, p(1.0, 1.0));
    for h in m.outgoing(v).collect::<Vec<_>>() {
        m.lock_edge(h.edge());
    }
    let before = triangle_set(&m);
    assert_eq!(
        m.remove_vertex(v, |_, _| false),
        Err(RemoveRefusal::NoFlippableEar)
    );
    valid(&m);
    assert_eq!(triangle_set(&m), before);
}

#[test]
fn remove_vertex_refuses_when_the_last_triangle_exists() {
    let mut m = tetrahedron();
    let v = m.vertices().next().unwrap();
    let before = triangle_set(&m);
    assert_eq!(
        m.remove_vertex(v, |_, _| false),
        Err(RemoveRefusal::FinalTriangle)
    );
    valid(&m);
    assert_eq!(triangle_set(&m), before);
}

// ----- Delaunay repair --------------------------------------------------------

#[test]
fn legalize_flips_a_long_diagonal_and_respects_locks() {
    let mk = || {
        SurfaceMesh::from_triangles(
            &[p(0.0, 0.0), p(4.0, 0.0), p(2.0, 0.3), p(2.0, -0.3)],
            &[[0, 1, 2], [1, 0, 3]],
        )
        .unwrap()
    };
    let mut m = mk();
    let e = edge_between(&m, p(0.0, 0.0), p(4.0, 0.0));
    assert!(!is_delaunay(&m, e));
    let r = delaunay::legalize(&mut m, [e], |_, _| false);
    valid(&m);
    assert_eq!(r.flips, 1);
    assert!(is_delaunay(&m, e));
    let mut m = mk();
    m.lock_edge(e);
    let r = delaunay::legalize(&mut m, [e], |_, _| false);
    assert_eq!(r.flips, 0);
    let mut m = mk();
    let r = delaunay::legalize(&mut m, [e], |_, x| x == e);
    assert_eq!(r.flips, 0);
}

// ----- compaction -------------------------------------------------------------

#[test]
fn compact_squeezes_out_dead_slots_and_keeps_the_mesh() {
    let mut m = grid(4, 4);
    let v = vertex_at(&m, p(2.0, 2.0));
    m.remove_vertex(v, |_, _| false).unwrap();
    let before = triangle_set(&m);
    let map = m.compact();
    valid(&m);
    assert_eq!(triangle_set(&m), before);
    assert_eq!(m.vertex_capacity(), m.vertex_count());
    assert_eq!(m.face_capacity(), m.face_count());
    assert!(map.vertices[v.index()].is_none());
}

#[test]
fn freed_slots_are_reused() {
    let mut m = grid(4, 4);
    let cap = m.vertex_capacity();
    let v = vertex_at(&m, p(2.0, 2.0));
    m.remove_vertex(v, |_, _| false).unwrap();
    let f = m.faces().next().unwrap();
    let c = m.face_positions(f).iter().sum::<DVec3>() / 3.0;
    let w = m.insert_in_face(f, c);
    valid(&m);
    assert_eq!(w, v);
    assert_eq!(m.vertex_capacity(), cap);
}

/// Issue 28's per-step check: `metrics::first_quality_breach` finds, among
/// the faces a change made, the one that breaks the bound, and nothing on a
/// mesh that keeps it.
#[test]
fn the_per_step_quality_check_names_the_triangle_that_breaks_the_bound() {
    use bevy_incision::mesh::metrics::{
        STEP_MAX_ANGLE_DEG, STEP_MIN_ANGLE_DEG, first_quality_breach,
    };
    let mut m = bevy_incision::mesh::generate::grid(4, 4);
    let all: Vec<_> = m.faces().collect();
    assert_eq!(
        first_quality_breach(
            &m,
            all.iter().copied(),
            STEP_MIN_ANGLE_DEG,
            STEP_MAX_ANGLE_DEG
        ),
        None
    );
    // Node (1, 1) moved to (1, 0.02), next to the bottom side: the
    // triangles it shares with that side go nearly flat.
    let v = m
        .vertices()
        .find(|&v| m.position(v) == glam::DVec3::new(1.0, 1.0, 0.0))
        .unwrap();
    let star: Vec<_> = m.outgoing(v).filter_map(|h| m.face(h)).collect();
    m.set_position(v, glam::DVec3::new(1.0, 0.02, 0.0));
    let b = first_quality_breach(
        &m,
        star.iter().copied(),
        STEP_MIN_ANGLE_DEG,
        STEP_MAX_ANGLE_DEG,
    )
    .expect("a flat triangle at the moved node");
    assert!(star.contains(&b.face));
    assert!(b.min_angle_deg < STEP_MIN_ANGLE_DEG || b.max_angle_deg > STEP_MAX_ANGLE_DEG);
    // A looser bound lets it pass; faces elsewhere are not looked at.
    assert_eq!(
        first_quality_breach(&m, star.iter().copied(), 0.0, 180.0),
        None
    );
    let far: Vec<_> = all.into_iter().filter(|f| !star.contains(f)).collect();
    let far_ok = far
        .iter()
        .all(|&f| m.face_vertices(f).iter().all(|&u| u != v));
    assert!(far_ok);
    assert_eq!(
        first_quality_breach(&m, far, STEP_MIN_ANGLE_DEG, STEP_MAX_ANGLE_DEG),
        None
    );
}
