use super::*;
use crate::mesh::generate::grid;

/// grid:4x4 with its middle node pulled to `to`.
fn grid_with_middle_at(to: DVec3) -> (SurfaceMesh, VertexId) {
    let mut m = grid(4, 4);
    let v = m
        .vertices()
        .find(|&v| m.position(v) == DVec3::new(2.0, 2.0, 0.0))
        .unwrap();
    m.set_position(v, to);
    (m, v)
}

#[test]
fn a_node_pulled_aside_is_moved_back_to_improve_its_star() {
    let (mut m, v) = grid_with_middle_at(DVec3::new(2.7, 2.1, 0.0));
    let before = star_quality(&m, v, m.position(v));
    assert!(relax_node(&mut m, v, None));
    let after = star_quality(&m, v, m.position(v));
    assert!(after > before, "{before} -> {after}");
    m.validate().unwrap();
    // The node lands nearer its lattice place, and has no reason to move
    // on from a star that is already at its best.
    assert!((m.position(v) - DVec3::new(2.0, 2.0, 0.0)).length() < 0.7);
    let mut moves = 0;
    while moves < 50 && relax_node(&mut m, v, None) {
        moves += 1;
    }
    assert!(moves < 50, "relaxation does not settle");
}

/// A surface on which a node may only move along the lines of its edges
/// (as on a bell's crest, where straight moves leave the surface).
struct AlongEdgesOnly {
    from: DVec3,
    to: Vec<DVec3>,
}

impl AlongEdgesOnly {
    fn on_an_edge_line(&self, p: DVec3) -> bool {
        self.to.iter().any(|&b| {
            let d = (b - self.from).normalize();
            let off = p - self.from;
            (off - d * off.dot(d)).length() < 1e-9
        })
    }
}

impl Surface for AlongEdgesOnly {
    fn onto(&self, p: DVec3) -> DVec3 {
        p
    }
    fn stray(&self, _: &SurfaceMesh, _: VertexId, p: DVec3) -> f64 {
        if self.on_an_edge_line(p) { 0.0 } else { 1.0 }
    }
    fn keeps_to(&self, _: &SurfaceMesh, _: VertexId, p: DVec3) -> bool {
        self.on_an_edge_line(p)
    }
}

#[test]
fn a_node_the_straight_moves_may_not_take_slides_along_an_edge() {
    let (mut m, v) = grid_with_middle_at(DVec3::new(2.45, 2.2, 0.0));
    let here = m.position(v);
    let surface = AlongEdgesOnly {
        from: here,
        to: m.neighbours(v).map(|n| m.position(n)).collect(),
    };
    // The move toward the optimal-Delaunay position is not along an edge.
    let straight = {
        let mut probe = m.clone();
        assert!(relax_node(&mut probe, v, None));
        probe.position(v)
    };
    assert!(!surface.on_an_edge_line(straight), "{straight}");
    let before = star_quality(&m, v, here);
    assert!(relax_node(&mut m, v, Some(&surface)));
    let p = m.position(v);
    assert!(surface.on_an_edge_line(p) && p != here, "{here} -> {p}");
    let longest = surface
        .to
        .iter()
        .map(|&b| (b - here).length())
        .fold(0.0, f64::max);
    assert!((p - here).length() <= SLIDE_LIMIT * longest + 1e-12);
    assert!(star_quality(&m, v, p) > before);
    m.validate().unwrap();
}

#[test]
fn an_incision_node_pushed_close_to_the_next_slides_back_along_the_cut() {
    use crate::cut::{CutEvent, Cutter, DelaunayCutter};
    // A straight cut across grid:6x6 between two rows of nodes.
    let mut c = DelaunayCutter::new(grid(6, 6), crate::cut::CutParams::default());
    let mut splits = Vec::new();
    for k in 0..=70 {
        let r = c.move_scalpel(glam::DVec2::new(-0.5 + 0.1 * k as f64, 2.5));
        for e in r.events {
            if let CutEvent::IncisionSplit { nodes, .. } = e {
                splits.push(nodes);
            }
        }
    }
    c.lift();
    let mut m = c.mesh().clone();
    m.validate().unwrap();
    // A split whose copies each still have two boundary neighbours, both
    // copies pushed 60% of the way to the next node along their side.
    let (copies, ends) = splits
        .iter()
        .find_map(|&[u, w]| {
            let (eu, ew) = (boundary_ends(&m, u)?, boundary_ends(&m, w)?);
            let near = |a: VertexId, b: VertexId| (m.position(a) - m.position(b)).length();
            let ew = if near(eu[0], ew[0]) < near(eu[0], ew[1]) {
                ew
            } else {
                [ew[1], ew[0]]
            };
            Some(([u, w], [eu, ew]))
        })
        .expect("an incision node between two others");
    let pushed = [0, 1].map(|i| {
        let (v, e) = (copies[i], ends[i][1]);
        m.position(v).lerp(m.position(e), 0.6)
    });
    for i in 0..2 {
        assert!(m.can_move_vertex(copies[i], pushed[i]));
        m.set_position(copies[i], pushed[i]);
    }
    m.validate().unwrap();
    let worst = |m: &SurfaceMesh| {
        copies
            .iter()
            .map(|&v| star_quality(m, v, m.position(v)))
            .fold(f64::INFINITY, f64::min)
    };
    let before = worst(&m);
    let (from, to) = slide_incision_node(&mut m, copies, &[], 0.05, None).expect("a slide");
    m.validate().unwrap();
    assert!(worst(&m) > before, "{before} -> {}", worst(&m));
    assert!((from - 0.5 * (pushed[0] + pushed[1])).length() < 1e-12);
    assert!((to - 0.5 * (m.position(copies[0]) + m.position(copies[1]))).length() < 1e-12);
    for i in 0..2 {
        // Back toward the node before, along the cut (y stays 2.5 within
        // the split's dilation), by the same fraction on both sides.
        let (p, back) = (m.position(copies[i]), m.position(ends[i][0]));
        let along = (pushed[i] - p).length() / (pushed[i] - back).length();
        assert!((0.05..=0.31).contains(&along), "{along}");
        assert!((p.y - 2.5).abs() < 1e-2 && p.z == 0.0, "{p}");
        assert!(
            (p - pushed[i])
                .normalize()
                .dot((back - pushed[i]).normalize())
                > 1.0 - 1e-9
        );
    }
    // Where the old node would lie farther than the corner allows from
    // the new incision, nothing moves: the cut bent at the node (both
    // copies lifted off the line), the same slide allowed with a loose
    // corner is refused with a tight one.
    let mut bent = m.clone();
    for v in copies {
        let p = bent.position(v) + glam::DVec3::new(0.0, 0.2, 0.0);
        assert!(bent.can_move_vertex(v, p));
        bent.set_position(v, p);
    }
    assert!(slide_incision_node(&mut bent.clone(), copies, &[], 1.0, None).is_some());
    let at = copies.map(|v| bent.position(v));
    assert!(slide_incision_node(&mut bent, copies, &[], 1e-3, None).is_none());
    assert_eq!(copies.map(|v| bent.position(v)), at);
    // Nor next to an active node.
    let frozen = [ends[0][0]];
    let mut near = m.clone();
    assert!(slide_incision_node(&mut near, copies, &frozen, 0.05, None).is_none());
}

#[test]
fn boundary_seam_and_frozen_nodes_are_not_free() {
    let m = grid(3, 3);
    let centre = m
        .vertices()
        .find(|&v| m.position(v) == DVec3::new(1.0, 1.0, 0.0))
        .unwrap();
    let corner = m
        .vertices()
        .find(|&v| m.position(v) == DVec3::ZERO)
        .unwrap();
    let free = free_nodes_around(&m, &[corner], &[]);
    assert!(
        free.contains(&centre) && !free.contains(&corner),
        "{free:?}"
    );
    assert!(free_nodes_around(&m, &[corner], &[centre]).is_empty());
}
