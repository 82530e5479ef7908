//! One scenario per mechanism of §5.2 on the paper's planar grids, with
//! `validate()` after every step and the area checked: in the plane a step
//! changes the total area only by the entry dent, the exit contraction and the
//! slight dilation of split nodes.

mod common;
use bevy_incision::cut::{
    CutEvent, CutParams, Cutter, DelaunayCutter, Phase, StepReport, SubdivisionCutter,
    ThresholdScale,
};
use bevy_incision::mesh::generate::{grid, random};
use bevy_incision::mesh::{SurfaceMesh, metrics};
use common::total_area;
use glam::{DVec2, DVec3};

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// Samples the polyline `pts` every `step`.
fn sampled(pts: &[DVec2], step: f64) -> Vec<DVec2> {
    let mut out = vec![pts[0]];
    for w in pts.windows(2) {
        let n = ((w[1] - w[0]).length() / step).ceil().max(1.0) as usize;
        for i in 1..=n {
            out.push(w[0].lerp(w[1], i as f64 / n as f64));
        }
    }
    out
}

/// What a run saw.
#[derive(Default)]
struct Run {
    events: Vec<CutEvent>,
    reports: Vec<StepReport>,
}

impl Run {
    fn count(&self, f: impl Fn(&CutEvent) -> bool) -> usize {
        self.events.iter().filter(|e| f(e)).count()
    }
}

/// Plays `strokes` (lifting after each), validating after every step and
/// checking the area: unchanged except by `dent`/exit/dilation allowances.
fn play(cutter: &mut impl Cutter, strokes: &[Vec<DVec2>], area_slack: f64) -> Run {
    let mut run = Run::default();
    let mut area = total_area(cutter.mesh());
    for stroke in strokes {
        for &p in stroke {
            let r = cutter.move_scalpel(p);
            check(cutter.mesh(), &r, &mut area, area_slack);
            run.events.extend(r.events.iter().cloned());
            run.reports.push(r);
        }
        let r = cutter.lift();
        check(cutter.mesh(), &r, &mut area, area_slack);
        run.events.extend(r.events.iter().cloned());
        run.reports.push(r);
    }
    run
}

fn check(mesh: &SurfaceMesh, r: &StepReport, area: &mut f64, slack: f64) {
    if let Err(e) = mesh.validate() {
        panic!("invalid after {:?}: {e}", r.events);
    }
    let now = total_area(mesh);
    let excused = r.has(|e| {
        matches!(
            e,
            CutEvent::Entered { .. }
                | CutEvent::Contracted(_)
                | CutEvent::EntryFixUp { .. }
                | CutEvent::ExitPredicted { .. }
        )
    });
    if !excused && !r.dent {
        assert!(
            (now - *area).abs() <= slack,
            "area {} -> {now} after {:?}",
            *area,
            r.events
        );
    }
    *area = now;
}

/// The grid:5x5 stroke of Figure 5.16's set-up: straight-ish, left to right.
fn across_5x5() -> Vec<DVec2> {
    sampled(&[v(-0.5, 2.3), v(5.5, 2.7)], 0.1)
}

fn delaunay_5x5() -> DelaunayCutter {
    DelaunayCutter::new(grid(5, 5), CutParams::default())
}

/// Slack for the dilation of split nodes: 2 δ per unit of cut length.
const DILATION_SLACK: f64 = 0.01;

#[test]
fn a_stroke_across_enters_fixes_up_splits_exits_and_contracts() {
    let mut c = delaunay_5x5();
    let run = play(&mut c, &[across_5x5()], DILATION_SLACK);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 1);
    assert!(run.count(|e| matches!(e, CutEvent::IncisionSplit { .. })) >= 3);
    assert_eq!(
        run.count(|e| matches!(e, CutEvent::ExitPredicted { .. })),
        1
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Contracted(2))), 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Finished)), 1);
    // The mesh is cut in two.
    assert_eq!(c.mesh().boundary_loops().len(), 2);
    let grown = c.mesh().face_count() as i64 - 50;
    assert!((4..=16).contains(&grown), "grew by {grown}");
    assert!(metrics::quality(c.mesh()).min_angle_deg > 10.0);
    let rec = &c.incisions()[0];
    assert!(rec.finished);
    assert!(
        (rec.realized[0].x - 0.0).abs() < 1e-12
            && (rec.realized.last().unwrap().x - 5.0).abs() < 1e-12
    );
    // Events come in the paper's order: entry, fix-up, splits, exit.
    let order: Vec<usize> = [
        run.events
            .iter()
            .position(|e| matches!(e, CutEvent::Entered { .. })),
        run.events
            .iter()
            .position(|e| matches!(e, CutEvent::EntryFixUp { .. })),
        run.events
            .iter()
            .position(|e| matches!(e, CutEvent::IncisionSplit { .. })),
        run.events
            .iter()
            .position(|e| matches!(e, CutEvent::ExitPredicted { .. })),
    ]
    .iter()
    .map(|x| x.unwrap())
    .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
}

#[test]
fn entry_snaps_to_a_boundary_node_within_eps_entry() {
    // h̄ ≈ 1.12 on grid:5x5, so eps_entry ≈ 0.19: entering 0.05 from (0, 2) snaps.
    let mut c = delaunay_5x5();
    let run = play(
        &mut c,
        &[vec![v(-0.5, 2.05), v(-0.1, 2.05), v(0.05, 2.05)]],
        DILATION_SLACK,
    );
    let snapped: Vec<bool> = run
        .events
        .iter()
        .filter_map(|e| {
            if let CutEvent::Entered { snapped, .. } = e {
                Some(*snapped)
            } else {
                None
            }
        })
        .collect();
    assert_eq!(snapped, vec![true]);
    assert_eq!(c.mesh().vertex_count(), 36, "no node inserted");
}

#[test]
fn entry_inserts_a_node_away_from_boundary_nodes() {
    let mut c = delaunay_5x5();
    let run = play(&mut c, &[vec![v(-0.5, 2.5), v(0.05, 2.5)]], DILATION_SLACK);
    assert!(run.events.contains(&CutEvent::Entered {
        node: run.reports[1].active.unwrap(),
        at: v(0.0, 2.5).extend(0.0),
        snapped: false
    }));
    assert_eq!(c.mesh().vertex_count(), 37);
}

#[test]
fn a_scalpel_withdrawn_before_the_fix_up_leaves_the_dent() {
    let mut c = delaunay_5x5();
    let area = total_area(c.mesh());
    let run = play(&mut c, &[vec![v(-0.5, 2.5), v(0.1, 2.5)]], DILATION_SLACK);
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 0);
    assert_eq!(run.count(|e| matches!(e, CutEvent::DentLeft { .. })), 1);
    // The dent: the node stays 0.1 inside, and the area is smaller.
    let dented = c
        .mesh()
        .vertices()
        .find(|&x| c.mesh().position(x).truncate() == v(0.1, 2.5));
    assert!(dented.is_some());
    assert!(total_area(c.mesh()) < area - 1e-3);
    assert_eq!(c.mesh().boundary_loops().len(), 1);
    // Moving back out across the entry also leaves the dent.
    let mut c = delaunay_5x5();
    let run = play(
        &mut c,
        &[vec![v(-0.5, 1.5), v(0.1, 1.5), v(-0.3, 1.5)]],
        DILATION_SLACK,
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::DentLeft { .. })), 1);
    assert_eq!(*c.phase(), Phase::Outside);
}

#[test]
fn the_entry_fix_up_turns_the_dent_into_an_incision() {
    let mut c = delaunay_5x5();
    let area = total_area(c.mesh());
    let run = play(
        &mut c,
        &[vec![v(-0.5, 2.5), v(0.1, 2.5), v(0.4, 2.5)]],
        DILATION_SLACK,
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 1);
    // The boundary is restored (the area with it), and a slit runs in.
    assert!((total_area(c.mesh()) - area).abs() < 1e-12);
    let nodes_at_entry = c
        .mesh()
        .vertices()
        .filter(|&x| c.mesh().position(x).truncate() == v(0.0, 2.5))
        .count();
    assert_eq!(nodes_at_entry, 2);
}

#[test]
fn the_incision_split_inserts_nodes_on_the_path_behind_the_scalpel() {
    let mut c = delaunay_5x5();
    let path = sampled(&[v(-0.5, 2.5), v(3.0, 2.5)], 0.05);
    let run = play(&mut c, &[path], DILATION_SLACK);
    let splits: Vec<DVec2> = run
        .events
        .iter()
        .filter_map(|e| {
            if let CutEvent::IncisionSplit { at, .. } = e {
                Some(at.truncate())
            } else {
                None
            }
        })
        .collect();
    assert!(splits.len() >= 2, "{splits:?}");
    for s in &splits {
        assert!((s.y - 2.5).abs() < 1e-9, "split off the path: {s}");
        assert!(s.x > 0.0 && s.x < 3.0);
    }
    assert!(splits.windows(2).all(|w| w[0].x < w[1].x));
}

#[test]
fn internal_nodes_near_the_active_node_are_removed() {
    // A path 0.1 from the row of nodes at y = 2 passes within eps_edge ≈ 0.37 of each.
    let mut c = delaunay_5x5();
    let run = play(
        &mut c,
        &[sampled(&[v(-0.5, 2.1), v(5.5, 2.1)], 0.05)],
        DILATION_SLACK,
    );
    let removed: Vec<DVec2> = run
        .events
        .iter()
        .filter_map(|e| {
            if let CutEvent::NodeRemoved { at } = e {
                Some(at.truncate())
            } else {
                None
            }
        })
        .collect();
    assert!(removed.len() >= 3, "{removed:?}");
    for r in &removed {
        assert!((r.y - 2.0).abs() < 1e-12 && r.x > 0.0 && r.x < 5.0);
    }
    assert_eq!(c.mesh().boundary_loops().len(), 2);
}

#[test]
fn exit_is_predicted_before_the_boundary_and_the_short_edges_contracted() {
    let mut c = delaunay_5x5();
    // Stop 0.1 short of the far boundary: the exit is predicted there.
    let run = play(
        &mut c,
        &[sampled(&[v(-0.5, 2.5), v(4.9, 2.5)], 0.1)],
        DILATION_SLACK,
    );
    let exits: Vec<DVec2> = run
        .events
        .iter()
        .filter_map(|e| {
            if let CutEvent::ExitPredicted { at, .. } = e {
                Some(at.truncate())
            } else {
                None
            }
        })
        .collect();
    assert_eq!(exits.len(), 1);
    assert!((exits[0].x - 5.0).abs() < 1e-12);
    assert!(run.count(|e| matches!(e, CutEvent::Contracted(_))) == 1);
    // No node is left between the last split and the boundary closer than eps_exit.
    let eps = c.params().eps_exit * c.mean_edge_length();
    for e in c.mesh().edges() {
        if c.mesh().is_boundary_edge(e) {
            assert!(
                c.mesh().edge_length(e) > eps * 0.5,
                "short boundary edge {}",
                c.mesh().edge_length(e)
            );
        }
    }
}

#[test]
fn forbidden_edges_are_ignored_until_the_scalpel_is_far_from_the_exit() {
    let mut c = delaunay_5x5();
    let mut stroke = sampled(&[v(-0.5, 2.5), v(4.9, 2.5)], 0.1);
    for s in &stroke {
        c.move_scalpel(*s);
        c.mesh().validate().unwrap();
    }
    assert_eq!(*c.phase(), Phase::Outside);
    assert!(!c.forbidden_edges().is_empty());
    // The scalpel wobbles back across the new boundary edges: no new entry.
    stroke = vec![v(4.95, 2.52), v(4.92, 2.48), v(5.02, 2.5)];
    for s in &stroke {
        let r = c.move_scalpel(*s);
        assert!(!r.entered(), "entered through a forbidden edge");
        c.mesh().validate().unwrap();
    }
    // A move from near the exit to far away still ignores them (it starts
    // in the wound); once a move starts and ends far away, the edges are
    // eligible again.
    c.move_scalpel(v(6.0, 2.5));
    assert!(!c.forbidden_edges().is_empty());
    c.move_scalpel(v(6.1, 2.5));
    assert!(c.forbidden_edges().is_empty());
}

#[test]
fn a_path_crossing_an_earlier_incision_exits_into_it_and_enters_again() {
    let mut c = delaunay_5x5();
    let first = sampled(&[v(-0.5, 2.5), v(5.5, 2.5)], 0.1);
    let second = sampled(&[v(2.3, -0.5), v(2.3, 5.5)], 0.1);
    let run = play(&mut c, &[first, second], DILATION_SLACK);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 3);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Finished)), 3);
    // The mesh is in four pieces.
    assert_eq!(c.mesh().boundary_loops().len(), 4);
}

#[test]
fn a_second_stroke_after_the_first() {
    let mut c = delaunay_5x5();
    let run = play(
        &mut c,
        &[
            sampled(&[v(-0.5, 1.5), v(5.5, 1.5)], 0.1),
            sampled(&[v(-0.5, 3.5), v(5.5, 3.6)], 0.1),
        ],
        DILATION_SLACK,
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Finished)), 2);
    assert_eq!(c.mesh().boundary_loops().len(), 3);
    assert_eq!(c.incisions().len(), 2);
}

#[test]
fn a_single_huge_move_is_split_into_sub_moves() {
    let mut c = delaunay_5x5();
    let run = play(&mut c, &[vec![v(-1.0, 2.5), v(3.0, 2.5)]], DILATION_SLACK);
    assert!(run.count(|e| matches!(e, CutEvent::SubMoves(_))) >= 1);
    let a = c.incisions()[0].realized.last().copied().unwrap();
    assert!(
        (a.truncate() - v(3.0, 2.5)).length() < 1e-9,
        "the active node reached the scalpel: {a}"
    );
    assert!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })) == 1);
}

#[test]
fn paths_along_grid_lines_and_through_vertices_keep_the_mesh_valid() {
    for path in [
        sampled(&[v(-0.5, 2.0), v(5.5, 2.0)], 0.1), // along a grid line
        sampled(&[v(-0.5, -0.5), v(5.5, 5.5)], 0.1), // along the diagonals, through every node
        sampled(&[v(2.0, -0.5), v(2.0, 5.5)], 0.25), // vertical grid line, coarse steps
    ] {
        let mut c = delaunay_5x5();
        let run = play(&mut c, std::slice::from_ref(&path), DILATION_SLACK);
        assert!(run.count(|e| matches!(e, CutEvent::Finished)) >= 1);
        let mut s = SubdivisionCutter::new(grid(5, 5));
        play(&mut s, &[path], 1e-9);
        assert!(
            s.mesh().boundary_loops().len() >= 2,
            "subdivision cut through"
        );
    }
}

#[test]
fn subdivision_replaces_every_sliced_triangle_by_three_and_keeps_the_area() {
    let mut s = SubdivisionCutter::new(grid(5, 5));
    let run = play(&mut s, &[across_5x5()], 1e-9);
    let sliced = run.count(|e| matches!(e, CutEvent::TriangleSliced));
    assert!(sliced >= 8);
    assert_eq!(s.mesh().face_count(), 50 + 2 * sliced);
    assert_eq!(s.mesh().boundary_loops().len(), 2);
    assert!((total_area(s.mesh()) - 25.0).abs() < 1e-9);
}

#[test]
fn delaunay_adds_fewer_and_better_triangles_than_subdivision() {
    // A wavy stroke across grid:5x5 (y = 2.5 + sin(2πx / 2.5)), sampled every 0.02.
    let path: Vec<DVec2> = (0..=300)
        .map(|i| {
            let x = -0.5 + 6.0 * i as f64 / 300.0;
            v(x, 2.5 + (std::f64::consts::TAU * x / 2.5).sin())
        })
        .collect();
    // The paper's method (§5.4: about a sixth of subdivision's growth) and
    // ours, which follows the wave within h/4 and pays for it in nodes.
    let mut d = DelaunayCutter::new(grid(5, 5), CutParams::paper());
    play(&mut d, std::slice::from_ref(&path), DILATION_SLACK);
    let mut ours = delaunay_5x5();
    play(&mut ours, std::slice::from_ref(&path), DILATION_SLACK);
    let mut s = SubdivisionCutter::new(grid(5, 5));
    play(&mut s, &[path], 1e-9);
    let (qd, qs) = (metrics::quality(d.mesh()), metrics::quality(s.mesh()));
    let qo = metrics::quality(ours.mesh());
    let grown = |q: &metrics::MeshQuality| q.triangles as i64 - 50;
    assert!(grown(&qs) > 0);
    assert!(
        4 * grown(&qd) <= grown(&qs),
        "{} vs {}",
        qd.triangles,
        qs.triangles
    );
    assert!(
        2 * grown(&qo) <= grown(&qs),
        "{} vs {}",
        qo.triangles,
        qs.triangles
    );
    assert!(qd.min_angle_deg > qs.min_angle_deg);
    assert!(qo.min_angle_deg > qs.min_angle_deg);
}

#[test]
fn the_scale_independent_mode_cuts_a_non_uniform_mesh() {
    let mut c = DelaunayCutter::new(
        random(300, 5),
        CutParams {
            scale: ThresholdScale::Local,
            ..CutParams::default()
        },
    );
    let run = play(
        &mut c,
        &[sampled(&[v(-0.1, 0.47), v(1.1, 0.53)], 0.01)],
        DILATION_SLACK,
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Finished)), 1);
    assert_eq!(c.mesh().boundary_loops().len(), 2);
}

#[test]
fn lifting_mid_mesh_ends_the_incision_at_the_active_node() {
    let mut c = delaunay_5x5();
    let run = play(
        &mut c,
        &[sampled(&[v(-0.5, 2.5), v(2.5, 2.5)], 0.1)],
        DILATION_SLACK,
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Finished)), 1);
    assert_eq!(c.mesh().boundary_loops().len(), 1);
    let end = *c.incisions()[0].realized.last().unwrap();
    assert!((end.truncate() - v(2.5, 2.5)).length() < 1e-9);
}

// ----- several scalpels at once (§5.3.2) ------------------------------------

use bevy_incision::cut::{Refusal, ScalpelId, active_nodes_touch};

/// Moves each scalpel one sample per frame (all strokes the same length),
/// then lifts them; after every call the mesh is valid and no edge joins two
/// active nodes.
fn play_together(c: &mut DelaunayCutter, strokes: &[Vec<DVec2>]) -> Vec<CutEvent> {
    let mut events = Vec::new();
    let steps = strokes.iter().map(Vec::len).max().unwrap_or(0);
    for i in 0..steps {
        for (k, s) in strokes.iter().enumerate() {
            if let Some(&p) = s.get(i) {
                events.extend(c.move_scalpel_of(ScalpelId(k as u64 + 1), p).events);
                c.mesh().validate().unwrap();
                assert!(
                    !active_nodes_touch(c.mesh(), &c.active_nodes()),
                    "two active nodes share a triangle: {:?}",
                    c.active_nodes()
                );
            }
        }
    }
    for k in 0..strokes.len() {
        events.extend(c.lift_scalpel(ScalpelId(k as u64 + 1)).events);
        c.mesh().validate().unwrap();
    }
    events
}

/// How many pieces (connected sets of triangles) the mesh is in.
fn pieces(mesh: &SurfaceMesh) -> usize {
    mesh.boundary_loops().len()
}

#[test]
fn two_scalpels_cut_the_plane_at_once_each_along_its_own_path() {
    let mut c = DelaunayCutter::new(grid(19, 19), CutParams::default());
    let a = sampled(&[v(-1.0, 5.3), v(20.0, 5.6)], 0.1);
    let b = sampled(&[v(20.0, 13.4), v(-1.0, 12.8)], 0.1);
    let events = play_together(&mut c, &[a, b]);
    assert_eq!(
        events
            .iter()
            .filter(|e| matches!(e, CutEvent::Entered { .. }))
            .count(),
        2
    );
    let recs = c.incisions();
    assert_eq!(recs.len(), 2);
    for (rec, (owner, y)) in recs
        .iter()
        .zip([(ScalpelId(1), 5.45), (ScalpelId(2), 13.1)])
    {
        assert_eq!(rec.owner, owner);
        assert!(rec.finished);
        assert!(
            rec.realized.iter().all(|p| (p.y - y).abs() < 1.0),
            "{:?}",
            rec.realized
        );
    }
    // Both cut through: three pieces.
    assert_eq!(pieces(c.mesh()), 3);
}

#[test]
fn two_scalpels_meeting_head_on_in_the_plane_annihilate_into_one_cut() {
    let mut c = DelaunayCutter::new(grid(19, 19), CutParams::default());
    let a = sampled(&[v(-1.0, 9.3), v(9.45, 9.3)], 0.1);
    let b = sampled(&[v(20.0, 9.3), v(9.55, 9.3)], 0.1);
    let events = play_together(&mut c, &[a, b]);
    assert_eq!(
        events
            .iter()
            .filter(|e| matches!(e, CutEvent::Annihilated { incisions: 2, .. }))
            .count(),
        1,
        "{events:?}"
    );
    let recs = c.incisions();
    assert_eq!(recs.len(), 2);
    assert!(recs.iter().all(|r| r.finished));
    assert_eq!(recs[0].realized.last(), recs[1].realized.last());
    // One cut from side to side: the grid is in two.
    assert_eq!(pieces(c.mesh()), 2);
    // The scalpel that waited for the other was not pressed onto the
    // restricted edge in front of it (that left a 0.000° sliver).
    let q = metrics::quality(c.mesh());
    assert!(q.min_angle_deg > 4.0, "{}", q.min_angle_deg);
}

#[test]
fn an_entry_next_to_another_scalpels_active_node_is_refused() {
    // Scalpel 1 enters at y = 5 and stays just inside; scalpel 2 crosses the
    // same boundary edge next to it.
    let mut c = DelaunayCutter::new(grid(19, 19), CutParams::default());
    let one = ScalpelId(1);
    let two = ScalpelId(2);
    c.move_scalpel_of(one, v(-0.5, 5.2));
    c.move_scalpel_of(one, v(0.3, 5.2));
    assert!(c.active_node_of(one).is_some());
    c.move_scalpel_of(two, v(-0.5, 5.5));
    let r = c.move_scalpel_of(two, v(0.3, 5.5));
    assert!(
        r.has(|e| matches!(e, CutEvent::Refused(Refusal::AlreadyActive))),
        "{:?}",
        r.events
    );
    assert_eq!(c.active_node_of(two), None);
    assert!(!active_nodes_touch(c.mesh(), &c.active_nodes()));
    c.mesh().validate().unwrap();
}

#[test]
fn wandering_scalpels_in_the_plane_keep_every_restriction_and_the_baseline_follows_them_too() {
    let (mut cut, mut sub_cut) = (0, 0);
    for seed in 0..20u64 {
        let mut rng = bevy_incision::mesh::generate::SplitMix64(seed);
        let mesh = if seed % 2 == 0 {
            grid(19, 19)
        } else {
            random(300, seed)
        };
        let scale = if seed % 2 == 0 { 19.0 } else { 1.0 };
        let mut c = DelaunayCutter::new(mesh.clone(), CutParams::default());
        let strokes: Vec<Vec<DVec2>> = (0..2 + seed % 2)
            .map(|_| {
                let mut p = v(rng.next_f64(), rng.next_f64()) * scale;
                let mut heading = rng.next_f64() * std::f64::consts::TAU;
                (0..200)
                    .map(|_| {
                        heading += (rng.next_f64() - 0.5) * 0.8;
                        p += v(heading.cos(), heading.sin()) * 0.012 * scale;
                        p
                    })
                    .collect()
            })
            .collect();
        play_together(&mut c, &strokes);
        cut += c.incisions().len();
        // The subdivision baseline on the same strokes, scalpel by scalpel.
        let mut sub = SubdivisionCutter::new(mesh);
        for i in 0..200 {
            for (k, s) in strokes.iter().enumerate() {
                sub.move_scalpel_of(ScalpelId(k as u64 + 1), s[i]);
                sub.mesh().validate().unwrap();
            }
        }
        sub_cut += sub.incisions().len();
    }
    assert!(cut >= 10, "the scalpels cut: {cut} incisions");
    assert!(sub_cut >= 10, "the baseline cut: {sub_cut} incisions");
}

#[test]
fn the_replay_reports_the_angles_of_the_triangles_the_cut_made_or_changed() {
    use bevy_incision::cut::{replay, trajectory::Trajectory};
    let untouched = grid(5, 5);
    assert_eq!(metrics::changed_angles_deg(&untouched, &untouched), None);
    let stroke = Trajectory::points(vec![sampled(&[v(-0.5, 2.3), v(5.5, 2.7)], 0.05)]);
    let mut c = SubdivisionCutter::new(grid(5, 5));
    let s = replay(&mut c, &stroke, true, |_, _| {});
    let (lo, hi) = s.cut_angles_deg.expect("the cut changed triangles");
    // The whole mesh's extremes are the cut's here (the grid's own are 45°
    // and 90°), and the cut's lie within the whole mesh's.
    assert!(lo >= s.min_angle_deg - 1e-9 && hi <= s.max_angle_deg + 1e-9);
    assert!(lo < 45.0 && hi > 90.0, "{lo} {hi}");
    assert!(s.json_fields().contains("\"cut_min_angle_deg\": "));
    // A move that never enters changes nothing.
    let outside = Trajectory::points(vec![vec![v(-2.0, 1.0), v(-1.0, 4.0)]]);
    let mut d = DelaunayCutter::new(grid(5, 5), CutParams::default());
    let s = replay(&mut d, &outside, true, |_, _| {});
    assert_eq!(s.cut_angles_deg, None);
    assert!(s.json_fields().contains("\"cut_min_angle_deg\": null"));
}

/// A stroke of `random_strokes --grid N` (seed 7) that once failed, kept in
/// `tests/data` as a trajectory, with what a replay of it saw at each step.
fn replay_recorded(
    n: usize,
    name: &str,
    params: CutParams,
) -> (
    DelaunayCutter,
    bevy_incision::cut::ReplayStats,
    Vec<StepReport>,
) {
    use bevy_incision::cut::{replay, trajectory::Trajectory};
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let t = Trajectory::load(path).expect("a regression trajectory");
    let mut c = DelaunayCutter::new(grid(n, n), params);
    let mut reports = Vec::new();
    let s = replay(&mut c, &t, true, |_, r| reports.push(r.clone()));
    assert!(s.valid, "{s:?}");
    (c, s, reports)
}

/// The first step with an event `f` accepts, if any.
fn first_step(reports: &[StepReport], f: impl Fn(&CutEvent) -> bool) -> Option<usize> {
    reports.iter().position(|r| r.has(&f))
}

#[test]
fn a_dent_dragged_past_the_next_boundary_node_is_fixed_up_by_sliding_that_node() {
    // The scalpel enters grid:19x19's right side between (19, 10) and
    // (19, 11) and heads down and left, past (19, 10): the triangle on the
    // dent's lower edge then has its third corner at (19, 9), on the side,
    // and a node put in that edge at the entry point would make it flat. The
    // node at (19, 10) slides up the side to the entry point instead
    // (`remesh::fix_up_dent`). Before, the fix-up waited at every step; the
    // dent dragged a 0.001° triangle until the node could go no farther, and
    // the rest of the stroke cut nothing.
    let (c, s, reports) = replay_recorded(19, "grid19_side_entry.json", CutParams::default());
    let entered = first_step(&reports, |e| matches!(e, CutEvent::Entered { .. })).unwrap();
    let fixed = first_step(&reports, |e| matches!(e, CutEvent::EntryFixUp { .. }))
        .expect("the dent became an incision");
    assert!(
        fixed - entered <= 3,
        "fixed up {} steps after entry",
        fixed - entered
    );
    let Some(CutEvent::EntryFixUp { nodes }) = reports[fixed]
        .events
        .iter()
        .find(|e| matches!(e, CutEvent::EntryFixUp { .. }))
    else {
        unreachable!()
    };
    // One of the two nodes is the grid's node that was at (19, 10).
    assert!(nodes.iter().any(|n| n.index() < 20 * 20), "{nodes:?}");
    assert!(c.incisions()[0].finished);
    assert!(s.hausdorff_over_h.unwrap() <= 0.25, "{s:?}");
    let (lo, hi) = s.cut_angles_deg.unwrap();
    assert!(lo >= 20.0 && hi <= 130.0, "{s:?}");
    // In the paper's method the fix-up keeps waiting.
    let mut paper = CutParams::paper();
    paper.boundary_slide = None;
    let (_, _, reports) = replay_recorded(19, "grid19_side_entry.json", paper);
    assert!(first_step(&reports, |e| matches!(e, CutEvent::EntryFixUp { .. })).is_none());
}

#[test]
fn a_move_away_from_a_predicted_exit_does_not_enter_the_wound_again() {
    // On grid:40x40 the exit is predicted while the scalpel is still inside,
    // just behind the left side; its next move, out of the mesh, crosses the
    // line of the last cut edge 0.0013 before the exit node. The forbidden
    // edges used to be cleared first (the move ends 2 eps_exit away), so it
    // entered through the wound there and dragged that node 10 h̄ out of the
    // mesh. They now stay for a move that starts near the exit.
    let (c, s, reports) = replay_recorded(40, "grid40_exit_then_wound.json", CutParams::default());
    let exit = first_step(&reports, |e| matches!(e, CutEvent::ExitPredicted { .. })).unwrap();
    assert!(
        first_step(&reports[exit + 1..], |e| matches!(
            e,
            CutEvent::Entered { .. }
        ))
        .is_none(),
        "entered again after the exit"
    );
    // Within rounding of the square (a node slid along its left side lands
    // at x = -1.4e-17 since the guards of issue 28), not 10 h̄ out of it.
    let m = c.mesh();
    let square = -1e-12..=40.0 + 1e-12;
    for v in m.vertices() {
        let p = m.position(v);
        assert!(square.contains(&p.x) && square.contains(&p.y), "{p}");
    }
    assert!(s.max_surface_deviation_over_h < 1e-9, "{s:?}");
}

#[test]
fn a_dent_the_scalpel_leaves_across_a_corner_is_undone() {
    // Into grid:5x5 at (5, 0.08), snapped to the corner (5, 0), and out
    // through the bottom side a little to the left: the corner node slides
    // along the bottom and cannot follow the scalpel out. The dent is undone
    // (the node goes back to the corner) and the scalpel is outside, free to
    // enter again where it comes back. Before, the dent stayed for the rest
    // of the stroke, the scalpel stuck in it, with a 0.002° triangle at the
    // corner.
    let (c, s, reports) = replay_recorded(5, "grid5_corner_dent.json", CutParams::default());
    let undone = first_step(&reports, |e| matches!(e, CutEvent::DentUndone { .. }))
        .expect("the dent was undone");
    let m = c.mesh();
    assert!(
        m.vertices()
            .any(|v| m.position(v) == glam::DVec3::new(5.0, 0.0, 0.0)),
        "the corner is back"
    );
    assert!(
        first_step(&reports[undone + 1..], |e| matches!(
            e,
            CutEvent::Entered { .. }
        ))
        .is_some(),
        "it entered again"
    );
    assert!(s.min_angle_deg >= 20.0, "{s:?}");
}

#[test]
fn point_scalpels_head_on_meet_midway_between_their_active_nodes() {
    // Figure 5.13 in the plane: two scalpels head-on along y = 9.3 on
    // grid:19x19. Their active nodes stop apart, with an edge between them
    // that may not be flipped; a node is put where the moving one's
    // extrapolated movement crosses it, and the incisions end there. That
    // node lay next to the other active node, beyond its scalpel's end (a
    // 5° triangle, each incision 0.62 h̄ from its path); ours moves it
    // toward the midpoint of the active nodes first, as far as keeps every
    // angle at it 20° or more (annihilation's MEETING_FLOOR_DEG).
    use bevy_incision::cut::ScalpelId;
    let mesh = grid(19, 19);
    let h = metrics::mean_edge_length(&mesh);
    let mut c = DelaunayCutter::new(mesh, CutParams::default());
    let mut met = Vec::new();
    for i in 0..=104 {
        let s = 0.1 * i as f64;
        for (id, x) in [(ScalpelId(1), -1.0 + s), (ScalpelId(2), 20.0 - s)] {
            let r = c.move_scalpel_of(id, v(x, 9.3));
            common::valid(c.mesh());
            met.extend(r.events.into_iter().filter_map(|e| match e {
                CutEvent::Annihilated { at, .. } => Some(at),
                _ => None,
            }));
        }
    }
    assert_eq!(met.len(), 1, "{met:?}");
    let recs = c.incisions();
    assert_eq!(recs.len(), 2);
    // The scalpels had not met yet; the incisions end between the ends of
    // their paths, not beyond either.
    let (e1, e2) = (
        *recs[0].scalpel.last().unwrap(),
        *recs[1].scalpel.last().unwrap(),
    );
    let (lo, hi) = (e1.x.min(e2.x), e1.x.max(e2.x));
    assert!(lo <= met[0].x && met[0].x <= hi, "{met:?}, {e1:?}, {e2:?}");
    for r in recs {
        assert!(r.finished && *r.realized.last().unwrap() == met[0]);
        let off = metrics::hausdorff_polylines(&r.realized, &r.scalpel) / h;
        assert!(off <= 0.4, "{off} h from its path");
    }
    let least = metrics::smallest_angle_deg(c.mesh());
    assert!(least >= 20.0, "{least}");
}

/// How many boundary edges `mesh` has.
fn boundary_length(mesh: &SurfaceMesh) -> usize {
    mesh.boundary_loops().iter().map(Vec::len).sum()
}

/// Issue 28: a point scalpel that goes down inside the mesh, away from its
/// boundary (the practice pad pierced in its middle), punctures it: an
/// active node at the entry, a node put at the entry point once it is
/// `eps_entry` away, joined to it by a constrained edge that the first split
/// opens into an incision (§5.3.2, given the planar cutter too).
#[test]
fn a_point_scalpel_that_goes_down_inside_the_mesh_cuts_from_there() {
    let mut c = DelaunayCutter::new(grid(12, 12), CutParams::default());
    let boundary_before = boundary_length(c.mesh());
    let stroke = sampled(&[v(3.3, 6.2), v(8.3, 6.2)], 0.1);
    // Slack for the dilation of split nodes (Figure 5.5).
    let run = play(&mut c, &[stroke], DILATION_SLACK);
    assert!(run.reports[0].entered(), "{:?}", run.reports[0].events);
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 1);
    assert!(run.count(|e| matches!(e, CutEvent::Dissected { .. })) >= 1);
    assert_eq!(c.incisions().len(), 1);
    let r = &c.incisions()[0];
    assert!(r.finished);
    assert!(
        r.realized.iter().all(|p| (p.y - 6.2).abs() < 0.3),
        "{:?}",
        r.realized
    );
    let (lo, hi) = r.realized.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        (lo.min(p.x), hi.max(p.x))
    });
    assert!(lo < 3.5 && hi > 8.1, "from 3.3 to 8.3: {lo}..{hi}");
    assert!(
        boundary_length(c.mesh()) >= boundary_before + 4,
        "the slit's two sides are boundary"
    );
    assert!(metrics::smallest_angle_deg(c.mesh()) > 10.0);
}

/// A puncture lifted before the active node is `eps_entry` from where it went
/// down leaves the node where it was dragged, as a dent does, and no cut.
#[test]
fn a_puncture_lifted_at_once_leaves_no_cut() {
    let mut c = DelaunayCutter::new(grid(12, 12), CutParams::default());
    let stroke = vec![v(3.3, 6.2), v(3.32, 6.2)];
    let run = play(&mut c, &[stroke], 1e-9);
    assert_eq!(run.count(|e| matches!(e, CutEvent::DentLeft { .. })), 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Dissected { .. })), 0);
    assert_eq!(boundary_length(c.mesh()), 48);
}

/// Issue 28's shaky hand: a point scalpel crossing `grid:19x19` diagonally
/// in steps of h̄/12, each sample jittered by up to h̄/3 along and across
/// the stroke (seed `seed`), so that it often goes back.
fn shaky_stroke(seed: u64) -> Vec<DVec2> {
    let mut rng = bevy_incision::mesh::generate::SplitMix64(seed);
    let (a, b) = (v(-1.0, -0.5), v(20.0, 19.5));
    let n = ((b - a).length() / 0.08) as usize;
    let (dir, side) = ((b - a).normalize(), (b - a).normalize().perp());
    (0..=n)
        .map(|i| {
            let j = v(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * (2.0 / 3.0);
            a.lerp(b, i as f64 / n as f64) + dir * j.x + side * j.y
        })
        .collect()
}

/// Plays `stroke` over a fresh `grid:19x19` (every step validated) and
/// returns how far (over h̄) the sample inside the mesh farthest from every
/// incision is, and the mesh's smallest angle after the stroke.
fn cut_shaky(stroke: &[DVec2], params: CutParams) -> (f64, f64) {
    let mut c = DelaunayCutter::new(grid(19, 19), params);
    let h = c.mean_edge_length();
    play(&mut c, &[stroke.to_vec()], DILATION_SLACK);
    assert!(c.incisions().iter().all(|r| r.finished));
    let far = stroke
        .iter()
        .filter(|p| p.cmpgt(v(0.0, 0.0)).all() && p.cmplt(v(19.0, 19.0)).all())
        .map(|p| {
            c.incisions()
                .iter()
                .map(|r| match r.realized.as_slice() {
                    [q] => (*q - p.extend(0.0)).length(),
                    line => metrics::point_polyline_distance(p.extend(0.0), line),
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    (far / h, metrics::smallest_angle_deg(c.mesh()))
}

/// The paper's tip was dragged back into its own cut and exited there after
/// about h̄, leaving the rest of the 27 h̄ diagonal uncut (before issue 28,
/// on every one of seeds 1-6). In its own slit the tip now waits, and the
/// incision goes on from it; a scalpel whose incision ended early anyway
/// (an exit predicted that it did not take) punctures the mesh again
/// further on: every sample inside the mesh is within 3h̄/4 of an
/// incision. The guards (`CutParams::guards`: splits that keep their shape,
/// moves that do not flatten a triangle no flip can mend) leave a triangle
/// under 5° on a third as many of the strokes as without them (2 of 16
/// against 6 when measured).
#[test]
fn a_shaky_reversing_stroke_is_cut_all_the_way_across() {
    let unguarded = CutParams {
        guards: false,
        ..CutParams::default()
    };
    let (mut slivers, mut slivers_unguarded) = (0, 0);
    for seed in 1..=16u64 {
        let stroke = shaky_stroke(seed);
        let (far, angle) = cut_shaky(&stroke, CutParams::default());
        assert!(
            far < 0.75,
            "seed {seed}: a sample {far} h from every incision"
        );
        slivers += (angle < 5.0) as usize;
        slivers_unguarded += (cut_shaky(&stroke, unguarded).1 < 5.0) as usize;
    }
    assert!(
        2 * slivers <= slivers_unguarded,
        "strokes leaving a triangle under 5 degrees: {slivers} with the guards, {slivers_unguarded} without"
    );
}

#[test]
fn a_dent_that_cannot_leave_its_entry_gives_way_to_a_puncture() {
    // Stroke 12 of `random_strokes --random 400` (tests/data), on the
    // random mesh it was cut on: it enters the top side where a triangle of
    // the mesh's own is 3.6° against the boundary, which every move of the
    // entry node made thinner, so the guards held the dent at its entry and
    // the scalpel crossed the mesh uncut (107 local h from the incision).
    // Now the dent is given up once the scalpel is inside, and the scalpel
    // punctures the mesh there.
    use bevy_incision::cut::{replay, trajectory::Trajectory};
    let path = format!(
        "{}/tests/data/random400_dent_stuck_at_entry.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let t = Trajectory::load(path).expect("a regression trajectory");
    let mesh = bevy_incision::mesh::generate::random(400, 7 * 1_000_003 + 12);
    let mut c = DelaunayCutter::new(mesh, CutParams::default());
    let mut undone = false;
    let s = replay(&mut c, &t, true, |_, r| {
        undone |= r.has(|e| matches!(e, CutEvent::DentUndone { .. }));
    });
    assert!(s.valid, "{s:?}");
    assert!(undone, "{s:?}");
    assert!(s.uncut_path_over_local_h.is_some_and(|u| u < 0.5), "{s:?}");
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
}

#[test]
fn a_tip_that_meets_the_start_of_an_old_cut_end_on_exits_there() {
    // Stroke 1 of `stroke_kinds --seed 12 --kinds back-and-forth --meshes
    // random` (tests/data), on `random:400:13`. The incision starts as a
    // puncture just inside the boundary; the scalpel goes back over the cut,
    // on out of the mesh, and forward again along the same line. Coming in,
    // it cuts a new incision that runs into the start of the old one end-on:
    // no boundary edge lies across its way there, only the old cut's first
    // node, so no exit was predicted and the active node was driven onto
    // that node (0.001°; 244 steps past the per-step bound, and the tip
    // stuck there while the scalpel went on: 13.6 local h uncut). Now the
    // exit is predicted at the node, the scalpel runs along the old cut and
    // goes on cutting from its tip.
    use bevy_incision::cut::{replay, trajectory::Trajectory};
    let path = format!(
        "{}/tests/data/random400_back_past_a_puncture.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let t = Trajectory::load(path).expect("a regression trajectory");
    let mesh = bevy_incision::mesh::generate::from_spec("random:400:13").expect("a mesh spec");
    let mut c = DelaunayCutter::new(mesh, CutParams::default());
    let mut exits = 0;
    let s = replay(&mut c, &t, true, |_, r| {
        exits += usize::from(r.has(|e| matches!(e, CutEvent::ExitPredicted { .. })));
    });
    assert!(s.valid, "{s:?}");
    assert!(exits > 0, "{s:?}");
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert!(s.uncut_path_over_local_h.is_some_and(|u| u < 0.5), "{s:?}");
}

/// Plays one of the `stroke_kinds` back-and-forth strokes over `grid:19x19`
/// (tests/data), with or without the guards, and gives the replay's figures
/// and how many steps reported `InSlit`.
fn grid19_back_and_forth(file: &str, guards: bool) -> (bevy_incision::cut::ReplayStats, usize) {
    use bevy_incision::cut::{replay, trajectory::Trajectory};
    let path = format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
    let t = Trajectory::load(path).expect("a regression trajectory");
    let params = CutParams {
        guards,
        ..CutParams::default()
    };
    let mut c = DelaunayCutter::new(grid(19, 19), params);
    let mut in_slit = 0;
    let s = replay(&mut c, &t, true, |_, r| {
        in_slit += usize::from(r.has(|e| matches!(e, CutEvent::InSlit)));
    });
    assert!(s.valid, "{s:?}");
    (s, in_slit)
}

#[test]
fn a_stroke_gone_back_over_its_cut_and_out_of_the_mesh_leaves_the_tip_where_it_was() {
    // Back and forth along one line: back over the cut, the scalpel jumps
    // out of the mesh behind the entry, to where the stroke began. The tip
    // was dragged back along its own cut edges after it (0.08°, 134 steps
    // past the per-step bound over 8 such strokes); now it waits, out of
    // the mesh, and the incision goes on from it when the scalpel comes
    // back in the same way: one incision, within h/2 of the path.
    let (s, in_slit) = grid19_back_and_forth("grid19_back_over_the_cut_and_out.json", true);
    assert_eq!(s.incisions, 1, "{s:?}");
    assert!(in_slit > 0);
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert!(s.uncut_path_over_local_h.is_some_and(|u| u < 0.5), "{s:?}");
    let (unguarded, _) = grid19_back_and_forth("grid19_back_over_the_cut_and_out.json", false);
    assert!(unguarded.step_breaches > 0, "{unguarded:?}");
}

#[test]
fn a_scalpel_that_runs_along_a_cut_already_made_does_not_enter_it_again() {
    // The incision went through the grid and exited; the stroke comes back
    // along it from the far side. Entering there, the scalpel dented a
    // side of the slit that it never got eps_entry away from, and dragged
    // the node along it (2.4°, three incisions). In the old cut, it cuts
    // nothing.
    let (s, in_slit) = grid19_back_and_forth("grid19_back_along_an_ended_cut.json", true);
    assert_eq!(s.incisions, 1, "{s:?}");
    assert!(in_slit > 0);
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    let (unguarded, _) = grid19_back_and_forth("grid19_back_along_an_ended_cut.json", false);
    assert!(unguarded.incisions > 1, "{unguarded:?}");
}

#[test]
fn a_flip_that_did_not_clear_the_way_is_followed_by_the_next_in_the_same_step() {
    // Near the exit the node's move was blocked; the flip made to clear the
    // way put the node on the line of its new link edge (0.002°/179.99°),
    // and the move was refused all the same, the cap left for a step. The
    // next link edge in front is flipped in the same step, and the node
    // moves.
    let (s, _) = grid19_back_and_forth("grid19_way_cleared_into_a_cap.json", true);
    assert_eq!(s.incisions, 1, "{s:?}");
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
}

#[test]
fn a_puncture_through_a_coarse_mesh_is_an_incision_when_the_scalpel_lifts() {
    // A crate's lid: a square of two triangles, h = 0.44. A scalpel pushed
    // in at one side, dragged 0.26 across and lifted: the puncture's
    // constrained edge never fails the empty-circle test on so coarse a
    // mesh, so the puncture stayed a dent and the cut vanished when the
    // scalpel was lifted. Now the fixed-up puncture is opened.
    let p = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.4, 0.0, 0.0),
        DVec3::new(0.4, 0.4, 0.0),
        DVec3::new(0.0, 0.4, 0.0),
    ];
    let lid = SurfaceMesh::from_triangles(&p, &[[0, 1, 2], [0, 2, 3]]).unwrap();
    let mut c = DelaunayCutter::new(lid, CutParams::default());
    for k in 0..=26 {
        c.move_scalpel(DVec2::new(0.07 + 0.01 * f64::from(k), 0.2));
        c.mesh().validate().unwrap();
    }
    let r = c.lift();
    c.mesh().validate().unwrap();
    assert!(r.has(|e| matches!(e, CutEvent::Dissected { .. })), "{r:?}");
    let line = &c.incisions()[0].realized;
    assert!(line.len() >= 2, "{line:?}");
    let reach = line.first().unwrap().distance(*line.last().unwrap());
    assert!(reach > 0.25, "{line:?}");
    // A slit: the mesh has boundary edges inside the square now.
    let inner = c
        .mesh()
        .edges()
        .filter(|&e| c.mesh().is_boundary_edge(e))
        .filter(|&e| {
            let [a, b] = c.mesh().edge_vertices(e);
            let m = (c.mesh().position(a) + c.mesh().position(b)) * 0.5;
            m.x > 0.01 && m.x < 0.39 && m.y > 0.01 && m.y < 0.39
        })
        .count();
    assert!(inner >= 4, "{inner}");
}

#[test]
fn a_point_scalpel_pushed_in_next_to_an_edge_leaves_no_sliver_for_a_step() {
    // A push of `stroke_kinds` over `grid:19x19` (seed 1, stroke 2;
    // tests/data): the scalpel goes down in the middle of the grid, 0.014 h
    // from a cell's diagonal. The puncture node was put there and its triangles made
    // Delaunay only at the next move: for one step a 0.95°/175.2° triangle
    // (`stroke_kinds --assert` named it). They are made Delaunay at once,
    // as on surfaces.
    let (c, s, reports) =
        replay_recorded(19, "grid19_push_next_to_an_edge.json", CutParams::default());
    assert!(
        reports[0].has(|e| matches!(e, CutEvent::Entered { snapped: false, .. })),
        "{:?}",
        reports[0]
    );
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert_eq!(c.incisions().len(), 1);
}

#[test]
fn a_dent_beside_a_short_boundary_edge_is_fixed_up_where_the_entry_point_is_off_by_rounding() {
    // Scale-independent thresholds on `random:400:7`: the scalpel enters its
    // side x = 0 at a point the crossing put at x = -1.7e-18, next to a
    // boundary edge 0.0014 long. The dent's fix-up needs the boundary node
    // beside it slid to the entry point, and an exact test of the boundary's
    // straightness found it bent there: the dent stayed at the boundary and
    // the scalpel crossed the mesh uncut (20.9 local h; `stroke_kinds
    // --scale local`).
    use bevy_incision::cut::{replay, trajectory::Trajectory};
    let path = format!(
        "{}/tests/data/random400_7_entry_beside_a_short_boundary_edge.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let t = Trajectory::load(path).expect("a regression trajectory");
    let params = CutParams {
        scale: ThresholdScale::Local,
        ..CutParams::default()
    };
    let mut c = DelaunayCutter::new(random(400, 7), params);
    let mut reports = Vec::new();
    let s = replay(&mut c, &t, true, |_, r| reports.push(r.clone()));
    assert!(s.valid, "{s:?}");
    assert!(
        reports
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::EntryFixUp { .. }))),
        "the dent was never fixed up"
    );
    assert!(
        s.uncut_path_over_local_h.is_some_and(|d| d < 0.5),
        "{:?}",
        s.uncut_path_over_local_h
    );
    assert_eq!(c.incisions().len(), 1);
}
