//! The surface cutter (§5.3.1) on the Gaussian bell, the folded sheet, a flat
//! grid and Spot, with `validate()` after every step, and the cut mesh kept
//! within 0.1 h̄ of the surface before cutting.

mod common;

use bevy_incision::cut::{
    Blade, CutEvent, CutParams, Cutter, StepReport, SubdivisionCutter, SurfaceCutter, SurfacePhase,
};
use bevy_incision::geom::closest_point_on_triangle;
use bevy_incision::mesh::generate::{self, SplitMix64};
use bevy_incision::mesh::{SurfaceMesh, io, metrics};
use common::valid;
use glam::{DVec2, DVec3};

struct Run {
    reports: Vec<StepReport>,
    events: Vec<CutEvent>,
}

impl Run {
    fn count(&self, f: impl Fn(&CutEvent) -> bool) -> usize {
        self.events.iter().filter(|e| f(e)).count()
    }
}

/// Plays each stroke (blade samples) and lifts after it, validating the mesh
/// after every call.
fn play(c: &mut SurfaceCutter, strokes: &[Vec<Blade>]) -> Run {
    let mut reports = Vec::new();
    for stroke in strokes {
        for &b in stroke {
            let r = c.move_blade(b);
            valid(c.mesh());
            reports.push(r);
        }
        reports.push(c.lift());
        valid(c.mesh());
    }
    let events = reports.iter().flat_map(|r| r.events.clone()).collect();
    Run { reports, events }
}

/// A vertical blade (head at `top`, tip at `bottom`) along the straight path
/// from `a` to `b` in the xy-plane, in `n` moves.
fn vertical(a: (f64, f64), b: (f64, f64), n: usize, top: f64, bottom: f64) -> Vec<Blade> {
    (0..=n)
        .map(|i| {
            let s = i as f64 / n as f64;
            let (x, y) = (a.0 + (b.0 - a.0) * s, a.1 + (b.1 - a.1) * s);
            Blade::new(DVec3::new(x, y, top), DVec3::new(x, y, bottom))
        })
        .collect()
}

fn deviation_over_h(original: &SurfaceMesh, c: &SurfaceCutter) -> f64 {
    metrics::max_surface_deviation(original, c.mesh()) / c.mean_edge_length()
}

fn bell() -> SurfaceMesh {
    generate::bell(14)
}

#[test]
fn bell_14_has_the_papers_392_triangles() {
    assert_eq!(bell().face_count(), 392);
}

#[test]
fn a_vertical_blade_dragged_across_the_bell_cuts_it_in_two_and_stays_on_the_surface() {
    let original = bell();
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(
        &mut c,
        &[vertical((-1.2, 0.1), (1.2, -0.05), 240, 2.0, -0.5)],
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 1);
    assert!(run.count(|e| matches!(e, CutEvent::IncisionSplit { .. })) >= 5);
    assert_eq!(
        run.count(|e| matches!(e, CutEvent::ExitPredicted { .. })),
        1
    );
    // Cut from side to side: two pieces, each with its own boundary loop.
    assert_eq!(c.mesh().boundary_loops().len(), 2);
    let rec = &c.incisions()[0];
    assert!(rec.finished);
    assert!((rec.realized[0].x + 1.0).abs() < 1e-9);
    assert!((rec.realized.last().unwrap().x - 1.0).abs() < 1e-9);
    // Every node of the realized incision lies on the bell as meshed.
    for p in &rec.realized {
        let (d, _) = uv_near(&original, *p);
        assert!(d < 0.1 * c.mean_edge_length(), "{p:?} is {d} off");
    }
    let dev = deviation_over_h(&original, &c);
    assert!(dev <= 0.1, "max_surface_deviation_over_h = {dev}");
    let q = metrics::quality(c.mesh());
    assert!(
        q.triangles > 392 && q.triangles < 392 + 60,
        "{}",
        q.triangles
    );
    assert!(q.min_angle_deg > 5.0, "{}", q.min_angle_deg);
}

/// A blade across the bell's ridge (y = 0), 15° from the horizontal (head
/// toward −y, tip toward +y), dragged along x with its middle 0.05 under the
/// bell's crest line.
fn tilted_across_the_ridge(n: usize) -> Vec<Blade> {
    (0..=n)
        .map(|i| {
            let x = -1.3 + 2.6 * i as f64 / n as f64;
            let zc = (-4.0 * x * x).exp();
            Blade::new(
                DVec3::new(x, -0.7, zc - 0.05 + 0.19),
                DVec3::new(x, 0.7, zc - 0.05 - 0.19),
            )
        })
        .collect()
}

#[test]
fn a_blade_tilted_close_to_the_surface_is_cut_into_d_max_sub_moves() {
    // A small move of the blade's ends moves the point where it meets the
    // surface a lot (Figure 5.11).
    let original = bell();
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(&mut c, &[tilted_across_the_ridge(60)]);
    // The blade crosses the surface on both flanks of the ridge, so it cuts
    // in two places (§5.3.2): from the boundary along the −y flank, and from
    // where its tip goes under the surface on the +y flank.
    assert!(run.count(|e| matches!(e, CutEvent::Entered { .. })) >= 2);
    let flank = &c.incisions()[0].realized;
    assert!(
        flank[0].x <= -0.99 && flank.last().unwrap().x >= 0.99,
        "{flank:?}"
    );
    assert!(flank.iter().all(|p| p.y <= 0.0), "{flank:?}");
    assert!(c.incisions()[1].realized[0].y > 0.0);
    assert!(
        run.reports
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::SubMoves(n) if *n > 1))),
        "no move was split into sub-moves"
    );
    assert!(run.count(|e| matches!(e, CutEvent::IncisionSplit { .. })) >= 3);
    assert!(c.incisions()[0].finished);
    // Within 0.11 h of the surface before cutting: with the split angle
    // (CutParams::split_angle_deg) fewer incision splits on the ridge leave
    // this cut 0.103 h off it, 0.081 h with the Delaunay test alone.
    let dev = deviation_over_h(&original, &c);
    assert!(dev <= 0.11, "max_surface_deviation_over_h = {dev}");
}

/// A blade that comes down vertically at `at` from `top` to `depth` below
/// the surface, is dragged to `to`, then pulled up out of the surface.
fn puncture_stroke(at: (f64, f64), to: (f64, f64), top: f64, depth: f64) -> Vec<Blade> {
    let mut s = Vec::new();
    for i in 0..=10 {
        let z = top - (top - depth) * i as f64 / 10.0;
        s.push(Blade::new(
            DVec3::new(at.0, at.1, z + 1.0),
            DVec3::new(at.0, at.1, z),
        ));
    }
    let n = 80;
    for i in 1..=n {
        let t = i as f64 / n as f64;
        let (x, y) = (at.0 + (to.0 - at.0) * t, at.1 + (to.1 - at.1) * t);
        s.push(Blade::new(
            DVec3::new(x, y, depth + 1.0),
            DVec3::new(x, y, depth),
        ));
    }
    for i in 1..=10 {
        let z = depth + (top - depth) * i as f64 / 10.0;
        s.push(Blade::new(
            DVec3::new(to.0, to.1, z + 1.0),
            DVec3::new(to.0, to.1, z),
        ));
    }
    s
}

#[test]
fn the_tip_enters_the_bell_through_the_surface_drags_a_slit_and_is_withdrawn() {
    let original = bell();
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(
        &mut c,
        &[puncture_stroke((-0.6, 0.33), (0.5, 0.41), 1.5, -0.2)],
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    // The entry node is put in once the active node is eps_entry away…
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 1);
    // … and the constrained edge opens at the first split.
    assert!(run.count(|e| matches!(e, CutEvent::Dissected { .. })) >= 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Withdrawn)), 1);
    assert!(matches!(c.phase(), SurfacePhase::Outside));
    // The outer boundary and the slit.
    assert_eq!(c.mesh().boundary_loops().len(), 2);
    assert!(c.mesh().edges().all(|e| !c.mesh().is_locked(e)));
    let rec = &c.incisions()[0];
    assert!(rec.finished);
    assert!((rec.realized[0] - DVec3::new(-0.6, 0.33, rec.realized[0].z)).length() < 1e-9);
    let end = *rec.realized.last().unwrap();
    assert!((end.truncate() - DVec2::new(0.5, 0.41)).length() < 0.2 * c.mean_edge_length());
    let dev = deviation_over_h(&original, &c);
    assert!(dev <= 0.1, "max_surface_deviation_over_h = {dev}");
}

#[test]
fn a_puncture_withdrawn_before_the_entry_fix_up_leaves_the_mesh_closed_to_the_slit() {
    let original = bell();
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    // Dragged less than eps_entry (h̄/6) before withdrawal.
    let h = c.mean_edge_length();
    let run = play(
        &mut c,
        &[puncture_stroke(
            (-0.3, 0.21),
            (-0.3 + 0.05 * h, 0.21),
            1.5,
            -0.2,
        )],
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::EntryFixUp { .. })), 0);
    assert_eq!(run.count(|e| matches!(e, CutEvent::DentLeft { .. })), 1);
    assert_eq!(c.mesh().boundary_loops().len(), 1);
}

#[test]
fn a_second_stroke_crosses_the_first_over_the_top_of_the_bell() {
    // Figure 5.19: two strokes, one over the top.
    let original = bell();
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(
        &mut c,
        &[
            vertical((-1.2, -0.45), (1.2, -0.3), 200, 2.0, -0.5),
            vertical((0.07, -1.2), (-0.05, 1.2), 200, 2.0, -0.5),
        ],
    );
    assert!(run.count(|e| matches!(e, CutEvent::Entered { .. })) >= 2);
    assert!(c.incisions().iter().all(|r| r.finished));
    // The first cut splits the bell; the second, reaching it, exits into it
    // and enters again on the other side: four pieces.
    assert_eq!(c.mesh().boundary_loops().len(), 4);
    let dev = deviation_over_h(&original, &c);
    assert!(dev <= 0.1, "max_surface_deviation_over_h = {dev}");
}

#[test]
fn on_the_folded_sheet_a_blade_cuts_each_leg_it_reaches() {
    // The blade's tip stays between the two legs (z = 0.5 above, z = 0 below).
    let original = generate::folded_sheet(24, 8);
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(
        &mut c,
        &[vertical((0.5, -0.2), (0.45, 1.2), 160, 1.5, 0.25)],
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert!(c.incisions()[0].finished);
    for v in c.mesh().vertices() {
        let p = c.mesh().position(v);
        if p.z < 0.01 {
            // The lower leg is untouched: its nodes are the grid's own.
            let on_grid = |x: f64, n: f64| ((x * n).round() - x * n).abs() < 1e-9;
            assert!(on_grid(p.y, 8.0), "{p:?}");
        }
    }
    // A blade long enough to reach the lower leg, pushed in from above
    // through the upper leg and on through the lower one: an incision in
    // each (§5.3.2), the first in the upper leg.
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(
        &mut c,
        &[puncture_stroke((0.3, 0.3), (0.6, 0.7), 0.8, -0.1)],
    );
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 2);
    for (rec, z) in c.incisions().iter().zip([0.5, 0.0]) {
        assert!(
            rec.realized.iter().all(|p| (p.z - z).abs() < 1e-9),
            "{:?}",
            rec.realized
        );
    }
    let dev = deviation_over_h(&original, &c);
    assert!(dev <= 0.1, "max_surface_deviation_over_h = {dev}");
}

#[test]
fn on_a_flat_grid_a_perpendicular_blade_is_the_papers_2d_case() {
    let original = generate::grid(5, 5);
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(&mut c, &[vertical((-0.5, 2.3), (5.5, 2.7), 120, 1.0, -1.0)]);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert_eq!(
        run.count(|e| matches!(e, CutEvent::ExitPredicted { .. })),
        1
    );
    assert_eq!(c.mesh().boundary_loops().len(), 2);
    assert!(c.mesh().vertices().all(|v| c.mesh().position(v).z == 0.0));
    let area: f64 = c.mesh().faces().map(|f| c.mesh().face_area(f)).sum();
    assert!((area - 25.0).abs() < 0.01, "{area}");
}

#[test]
fn a_blade_dropped_flat_onto_a_grid_and_a_tip_landing_on_a_node_or_an_edge_keep_the_mesh_valid() {
    // Simultaneous events: the blade lies parallel to the surface and comes
    // down on a whole row of edges at once; then tips land exactly on a node
    // and on the middle of an edge.
    let original = generate::grid(5, 5);
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let flat: Vec<Blade> = (0..=10)
        .map(|i| {
            let z = 0.5 - 0.1 * i as f64;
            Blade::new(DVec3::new(-1.0, 2.0, z), DVec3::new(6.0, 2.0, z))
        })
        .collect();
    let on_node = puncture_stroke((2.0, 2.0), (3.3, 3.1), 0.5, -0.5);
    let on_edge = puncture_stroke((1.5, 1.0), (1.5, 0.2), 0.5, -0.5);
    // Coming down flat, the blade crosses no boundary edge inward and its
    // tip stays outside: it does not cut (the middle of a blade striking the
    // surface is the third case of Figure 5.12, for multiple incisions).
    let run = play(&mut c, &[flat]);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 0);
    assert_eq!(c.mesh().face_count(), 50);
    let run = play(&mut c, &[on_node, on_edge]);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 2);
    assert!(run.count(|e| matches!(e, CutEvent::Entered { snapped: true, .. })) >= 1);
    let area: f64 = c.mesh().faces().map(|f| c.mesh().face_area(f)).sum();
    assert!((area - 25.0).abs() < 0.05, "{area}");
}

#[test]
fn random_blade_strokes_on_the_bell_keep_it_valid_and_near_its_shape() {
    for seed in 0..12 {
        let original = bell();
        let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
        let mut rng = SplitMix64(seed);
        let mut strokes = Vec::new();
        for _ in 0..3 {
            let mut at = DVec2::new(rng.range(-1.3, 1.3), rng.range(-1.3, 1.3));
            let mut heading = rng.range(0.0, std::f64::consts::TAU);
            let tilt = DVec3::new(rng.range(-0.8, 0.8), rng.range(-0.8, 0.8), 1.0);
            let depth = rng.range(-0.3, 0.6);
            let mut stroke = Vec::new();
            for _ in 0..120 {
                heading += rng.range(-0.3, 0.3);
                at += DVec2::from_angle(heading) * rng.range(0.0, 0.05);
                let tip = at.extend(depth);
                stroke.push(Blade::new(tip + tilt * 1.5, tip));
            }
            strokes.push(stroke);
        }
        play(&mut c, &strokes);
        let dev = deviation_over_h(&original, &c);
        assert!(
            dev <= 0.25,
            "seed {seed}: max_surface_deviation_over_h = {dev}"
        );
    }
}

trait Range {
    fn range(&mut self, lo: f64, hi: f64) -> f64;
}

impl Range for SplitMix64 {
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

fn spot() -> SurfaceMesh {
    io::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/spot/spot_triangulated.obj"
    ))
    .unwrap()
}

/// The texture coordinate of the point of `mesh` nearest `p`.
fn uv_near(mesh: &SurfaceMesh, p: DVec3) -> (f64, DVec2) {
    let mut best = (f64::INFINITY, DVec2::ZERO);
    for f in mesh.faces() {
        let [a, b, c] = mesh.face_positions(f);
        let (q, w) = closest_point_on_triangle(p, a, b, c);
        let d = (q - p).length();
        if d < best.0 {
            best = (d, mesh.face_point(f, w).1);
        }
    }
    best
}

#[test]
fn spot_is_cut_by_a_tip_that_enters_drags_and_is_withdrawn_and_stays_textured() {
    let original = spot();
    assert!(original.is_closed());
    // A face on the flank; the blade stands along its normal.
    let f = original
        .faces()
        .max_by(|&a, &b| {
            let score = |f| {
                let [x, y, z] = original.face_positions(f);
                let n = original.face_normal(f).normalize();
                n.x.abs() - ((x + y + z) / 3.0).y.abs()
            };
            score(a).total_cmp(&score(b))
        })
        .unwrap();
    let [x, y, z] = original.face_positions(f);
    let centre = (x + y + z) / 3.0;
    let n = original.face_normal(f).normalize();
    let along = n.cross(DVec3::Y).normalize();
    let h = metrics::mean_edge_length(&original);
    let mut stroke = Vec::new();
    let blade_at = |p: DVec3, depth: f64| Blade::new(p + n * (depth + 6.0 * h), p - n * depth);
    for i in 0..=10 {
        stroke.push(blade_at(centre, -2.0 * h + 2.5 * h * i as f64 / 10.0));
    }
    for i in 1..=60 {
        let p = centre + along * (6.0 * h * i as f64 / 60.0);
        // Keep the blade through the surface: project onto the mesh.
        stroke.push(blade_at(p, 0.5 * h));
    }
    for i in 1..=10 {
        let p = centre + along * 6.0 * h;
        stroke.push(blade_at(p, 0.5 * h - 3.0 * h * i as f64 / 10.0));
    }
    let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
    let run = play(&mut c, &[stroke]);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert!(run.count(|e| matches!(e, CutEvent::Dissected { .. })) >= 1);
    assert_eq!(run.count(|e| matches!(e, CutEvent::Withdrawn)), 1);
    assert_eq!(c.mesh().boundary_loops().len(), 1, "the slit");
    let dev = deviation_over_h(&original, &c);
    assert!(dev <= 0.1, "max_surface_deviation_over_h = {dev}");
    // Texture coordinates: every vertex carries the texture coordinate of
    // the surface where it lies (away from the texture's seams).
    let mut worst: f64 = 0.0;
    for v in c.mesh().vertices() {
        if c.mesh().is_seam_vertex(v) {
            continue;
        }
        let (d, uv) = uv_near(&original, c.mesh().position(v));
        if d < 1e-9 {
            worst = worst.max((c.mesh().vertex_uv(v) - uv).length());
        }
    }
    assert!(worst < 1e-3, "texture coordinates off by {worst}");
}

/// Plays strokes through the subdivision baseline's line scalpel, validating
/// after every call.
fn play_subdivision(c: &mut SubdivisionCutter, strokes: &[Vec<Blade>]) -> Vec<CutEvent> {
    let mut events = Vec::new();
    for stroke in strokes {
        for &b in stroke {
            events.extend(c.move_blade(b).events);
            valid(c.mesh());
        }
        events.extend(c.lift_blade().events);
        valid(c.mesh());
    }
    events
}

#[test]
fn the_subdivision_baseline_cuts_the_bell_with_a_line_scalpel_and_grows_it_more() {
    let stroke = vertical((-1.2, 0.1), (1.2, -0.05), 240, 2.0, -0.5);
    let mut sub = SubdivisionCutter::new(bell());
    let events = play_subdivision(&mut sub, std::slice::from_ref(&stroke));
    let count = |f: fn(&CutEvent) -> bool| events.iter().filter(|e| f(e)).count();
    assert_eq!(count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert!(count(|e| matches!(e, CutEvent::TriangleSliced)) >= 14);
    assert!(sub.incisions()[0].finished);
    assert_eq!(sub.mesh().boundary_loops().len(), 2);
    // The cut nodes lie on the bell's edges (it follows the path exactly at
    // the crossings), so the surface keeps its shape.
    let dev =
        metrics::max_surface_deviation(&bell(), sub.mesh()) / metrics::mean_edge_length(&bell());
    assert!(dev < 1e-9, "{dev}");
    let mut del = SurfaceCutter::new(bell(), CutParams::default());
    play(&mut del, &[stroke]);
    let (qs, qd) = (metrics::quality(sub.mesh()), metrics::quality(del.mesh()));
    assert!(
        qs.triangles - 392 > 2 * (qd.triangles - 392),
        "{} vs {}",
        qs.triangles,
        qd.triangles
    );
    assert!(qd.min_angle_deg > qs.min_angle_deg);
}

#[test]
fn the_subdivision_baseline_ends_its_cut_when_the_blade_is_pulled_out() {
    let mut stroke = vertical((-1.2, 0.3), (-0.2, 0.3), 100, 2.0, -0.5);
    // Pulled straight up out of the surface.
    for i in 1..=10 {
        let z = -0.5 + 0.3 * i as f64;
        stroke.push(Blade::new(
            DVec3::new(-0.2, 0.3, z + 2.5),
            DVec3::new(-0.2, 0.3, z),
        ));
    }
    let mut sub = SubdivisionCutter::new(bell());
    let mut events = Vec::new();
    for b in stroke {
        events.extend(sub.move_blade(b).events);
        valid(sub.mesh());
    }
    assert!(events.contains(&CutEvent::Withdrawn), "{events:?}");
    assert!(sub.incisions()[0].finished);
    assert!(sub.cut_tip().is_none());
}

/// The realized incisions of `sub` with at least `points` points: the cuts
/// that crossed several triangles.
fn long_cuts(sub: &SubdivisionCutter, points: usize) -> Vec<&Vec<DVec3>> {
    sub.incisions()
        .iter()
        .map(|r| &r.realized)
        .filter(|r| r.len() >= points)
        .collect()
}

#[test]
fn the_subdivision_baseline_cuts_both_flanks_a_tilted_blade_meets() {
    // The blade tilted across the crest meets the bell twice (§5.3.2): the
    // lower flank, entered through the boundary, and the upper flank, where
    // the blade's middle first touches the surface near the crest (an exposed
    // edge, the third case of Figure 5.12). The baseline used to cut only the
    // crossing it entered first, so it cut less than the scalpel did.
    let mut sub = SubdivisionCutter::new(bell());
    let events = play_subdivision(&mut sub, &[tilted_across_the_ridge(130)]);
    let cuts = long_cuts(&sub, 8);
    assert!(cuts.iter().any(|r| r.iter().all(|p| p.y < 0.0)), "{cuts:?}");
    assert!(cuts.iter().any(|r| r.iter().all(|p| p.y > 0.1)), "{cuts:?}");
    assert!(events.contains(&CutEvent::Withdrawn), "{events:?}");
    assert!(sub.incisions().iter().all(|r| r.finished));
    // Of the two crossings that start where the blade's middle first touches
    // the upper flank, one leaves through the tip in that move: it cut
    // nothing, and leaves no record.
    assert!(
        sub.incisions()
            .iter()
            .all(|r| r.realized.iter().any(|p| *p != r.realized[0])),
        "{:?}",
        sub.incisions()
    );
    // The cut nodes lie on the bell's edges.
    let dev =
        metrics::max_surface_deviation(&bell(), sub.mesh()) / metrics::mean_edge_length(&bell());
    assert!(dev < 1e-9, "{dev}");
}

#[test]
fn the_subdivision_baseline_cuts_a_closed_surface_where_the_tip_goes_in() {
    use bevy_incision::cut::replay_blade;
    use bevy_incision::cut::trajectory::Trajectory;
    // Spot has no boundary. On the scripted cut the tip goes in, is dragged
    // over Spot's side and pulled out: a puncture, whose first cut edge opens
    // with the second, and a slit. (The baseline used to enter through the
    // boundary only, and left Spot whole.)
    let original = spot();
    let t = Trajectory::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/trajectories/spot_cut.json"
    ))
    .unwrap();
    let mut sub = SubdivisionCutter::new(original.clone());
    let mut events = Vec::new();
    let s = replay_blade(&mut sub, &t, true, |_, r| events.extend(r.events.clone()));
    assert!(s.valid, "{s:?}");
    let count = |f: fn(&CutEvent) -> bool| events.iter().filter(|e| f(e)).count();
    assert_eq!(count(|e| matches!(e, CutEvent::Entered { .. })), 1);
    assert!(
        count(|e| matches!(e, CutEvent::TriangleSliced)) >= 10,
        "{events:?}"
    );
    assert_eq!(count(|e| matches!(e, CutEvent::Withdrawn)), 1);
    assert_eq!(sub.mesh().boundary_loops().len(), 1, "the slit");
    assert!(sub.incisions()[0].finished);
    let dev = metrics::max_surface_deviation(&original, sub.mesh())
        / metrics::mean_edge_length(&original);
    assert!(dev < 1e-9, "{dev}");
}

#[test]
fn the_subdivision_baseline_branches_where_the_blade_strikes_the_apex_of_a_fold() {
    // Figure 5.14: a vertical blade swept into the apex of the fold strikes
    // an exposed edge and goes on through both legs; a cut starts at the
    // apex into each of the edge's triangles, and the two reach the legs'
    // ends, cutting the sheet in two.
    let original = generate::folded_sheet(48, 16);
    let mut sub = SubdivisionCutter::new(original);
    let stroke: Vec<Blade> = (0..=170)
        .map(|i| {
            let x = 1.5 - 0.01 * i as f64;
            Blade::new(DVec3::new(x, 0.5, 1.0), DVec3::new(x, 0.5, -0.25))
        })
        .collect();
    play_subdivision(&mut sub, &[stroke]);
    let cuts = long_cuts(&sub, 10);
    assert_eq!(cuts.len(), 2, "{:?}", sub.incisions());
    assert!(
        cuts.iter()
            .all(|r| r.iter().all(|p| (p.y - 0.5).abs() < 1e-9))
    );
    assert_eq!(sub.mesh().boundary_loops().len(), 2);
}

/// The blade strokes of the fuzzing that found
/// `regression_an_entry_fix_up_at_a_node_in_one_triangle_rechecks_its_second_split`:
/// three wandering strokes of a blade of random tilt and length.
fn wandering_strokes(seed: u64) -> Vec<Vec<Blade>> {
    let mut rng = SplitMix64(seed);
    let mut strokes = Vec::new();
    for _ in 0..3 {
        let mut at = DVec3::new(
            rng.range(-1.3, 1.3),
            rng.range(-1.3, 1.3),
            rng.range(-0.3, 0.8),
        );
        let mut heading = DVec2::from_angle(rng.range(0.0, 6.3));
        let tilt = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        )
        .normalize_or(DVec3::Z);
        let len = rng.range(0.2, 2.0);
        let mut stroke = Vec::new();
        for _ in 0..150 {
            heading = heading.rotate(DVec2::from_angle(rng.range(-0.4, 0.4)));
            let step = rng.range(0.0, 0.06);
            at += heading.extend(rng.range(-0.3, 0.3)) * step;
            stroke.push(Blade::new(at + tilt * len, at));
        }
        strokes.push(stroke);
    }
    strokes
}

#[test]
fn regression_an_entry_fix_up_at_a_node_in_one_triangle_rechecks_its_second_split() {
    // Found by fuzzing (seed 190 on fold:24x8): the dent's node had both its
    // boundary edges in one triangle, so the first split of the entry fix-up
    // changed the triangle the second split had been checked against, and
    // the second split panicked.
    let mut c = SurfaceCutter::new(generate::folded_sheet(24, 8), CutParams::default());
    play(&mut c, &wandering_strokes(190));
}

/// A blade stroke of `random_strokes --bell 22` that once failed, kept in
/// `tests/data`, replayed on a fresh `bell:22` with every step validated,
/// with what each step reported.
fn replay_recorded_on_bell22(
    name: &str,
) -> (
    SurfaceCutter,
    bevy_incision::cut::ReplayStats,
    Vec<StepReport>,
) {
    use bevy_incision::cut::{replay_blade, trajectory::Trajectory};
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let t = Trajectory::load(path).expect("a regression trajectory");
    let mut c = SurfaceCutter::new(generate::bell(22), CutParams::default());
    let mut reports = Vec::new();
    let s = replay_blade(&mut c, &t, true, |_, r| reports.push(r.clone()));
    assert!(s.valid, "{s:?}");
    (c, s, reports)
}

#[test]
fn a_dent_the_blade_leaves_across_a_corner_is_undone_not_dragged_out_of_the_mesh() {
    // A stroke of `random_strokes --bell 22` with the blade leaning 60°
    // (tests/data): near its end the blade enters the bell's top side next
    // to the corner (-1, 1), snapped to a node there, and leaves across the
    // left side. The dented node used to follow the blade in the tangent
    // plane beyond the boundary, to 6 h̄ outside the mesh; now the dent is
    // undone and the node goes back to where it entered.
    let (c, s, reports) = replay_recorded_on_bell22("bell22_blade_across_corner.json");
    let undone = reports
        .iter()
        .filter(|r| r.has(|e| matches!(e, CutEvent::DentUndone { .. })))
        .count();
    assert!(undone >= 1, "{s:?}");
    let m = c.mesh();
    for v in m.vertices() {
        let p = m.position(v);
        assert!(
            p.x.abs() <= 1.0 + 1e-9 && p.y.abs() <= 1.0 + 1e-9,
            "{p} outside the bell"
        );
    }
    assert!(s.max_surface_deviation_over_h <= 0.1, "{s:?}");
}

#[test]
fn a_puncture_by_a_blade_nearly_in_the_tangent_plane_starts_its_incision_at_the_entry() {
    // A stroke of `random_strokes --bell 22 --lean 60` (tests/data): where
    // the blade's tip goes through the flank, the blade lies nearly in the
    // tangent plane, and its meeting with the surface runs ahead fast. The
    // active node used to leave the entry point's star in one sub-move, and
    // the fix-up's node went to the nearest point of the star: the incision
    // started 1 h̄ after the entry. The node is now held within 2 eps_entry
    // of the entry until the fix-up.
    let (c, _, _) = replay_recorded_on_bell22("bell22_leaning_puncture.json");
    let h = metrics::mean_edge_length(&generate::bell(22));
    let mut punctures = 0;
    for r in c.incisions().iter().filter(|r| r.realized.len() > 1) {
        let start = r.scalpel[0];
        let d = metrics::point_polyline_distance(start, &r.realized) / h;
        assert!(
            d <= 0.25,
            "the incision starts {d} h from where the blade met the surface"
        );
        punctures += usize::from(start.x > 0.5);
    }
    assert!(punctures >= 1, "the puncture on the far flank was cut");
}

#[test]
fn a_triangle_going_flat_at_the_active_node_does_not_stall_it_and_the_cut_goes_on_to_the_boundary()
{
    // Stroke 6 of `random_strokes --bell 14` and `--bell 22` (seed 7), and
    // stroke 146 of `--bell 22 --seed 11 --strokes 200` (upright blades;
    // tests/data): on the flank the active node came into line with two
    // lattice nodes beyond it, and the triangle of the three went flat
    // (179.8°). Flipping its long edge moves the surface by less than
    // `flip_deviation`, but the flip was refused as taking the surface too
    // far (the new diagonal's middle lies farther from the surface than the
    // old one's), the active node could not move on, and after ten refused
    // steps the incision was withdrawn halfway across: 1.3 and 1.8 h̄ from
    // the scalpel's path. Now it reaches the far side.
    //
    // Strokes 80 and 166 of the same seed 11 stalled another way: the
    // active node snapped onto a lattice node ahead of it before the blade
    // got there, and the next node, put at the blade behind the snapped
    // node, made a flat triangle (176°) with the last cut edge. The
    // snapped node now waits for the blade to pass it.
    //
    // Stroke 59 of `--bell 30 --seed 5 --strokes 100` and stroke 55 of
    // `--bell 40 --seed 3 --strokes 60`: a triangle at the active node went
    // flat (174°) against two nodes of its link, whose quad was not convex
    // (no flip opened it), and the node in the way was too far to remove;
    // withdrawn 0.9 and 1.6 h̄ from the path. That node is now relaxed out
    // of the way.
    use bevy_incision::cut::{replay_blade, trajectory::Trajectory};
    for (name, sizes) in [
        ("bell_flat_quad_stroke.json", &[14, 22][..]),
        ("bell22_flat_quad_flank.json", &[22][..]),
        ("bell22_snapped_behind_1.json", &[22][..]),
        ("bell22_snapped_behind_2.json", &[22][..]),
        ("bell30_flat_against_the_link.json", &[30][..]),
        ("bell40_flat_against_the_link.json", &[40][..]),
    ] {
        let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        let t = Trajectory::load(path).expect("a regression trajectory");
        for &n in sizes {
            let mut c = SurfaceCutter::new(generate::bell(n), CutParams::default());
            let mut events = Vec::new();
            let s = replay_blade(&mut c, &t, true, |_, r| events.extend(r.events.clone()));
            assert!(s.valid, "{name} on bell:{n}: {s:?}");
            let count = |f: fn(&CutEvent) -> bool| events.iter().filter(|e| f(e)).count();
            assert_eq!(
                count(|e| matches!(e, CutEvent::Withdrawn)),
                0,
                "{name} on bell:{n}"
            );
            assert_eq!(
                count(|e| matches!(e, CutEvent::ExitPredicted { .. })),
                1,
                "{name} on bell:{n}"
            );
            assert!(
                s.hausdorff_over_h.unwrap() <= 0.25,
                "{name} on bell:{n}: {s:?}"
            );
        }
    }
}

#[test]
fn incisions_a_grazing_blade_ends_by_annihilation_keep_to_the_surface() {
    // A stroke of `random_strokes --bell 22 --lean 75` (tests/data): the
    // blade, nearly horizontal, grazes the bell's top, and two of its
    // incisions annihilate. The active node had been dragged far in one
    // sub-move, and the annihilation left the cut edge behind it, over 2 h̄
    // long, with its middle 0.16 h̄ under the surface before cutting; that
    // edge now takes its incision split first.
    let (_, s, reports) = replay_recorded_on_bell22("bell22_grazing_annihilation.json");
    let annihilated = reports
        .iter()
        .flat_map(|r| &r.events)
        .filter(|e| matches!(e, CutEvent::Annihilated { .. }))
        .count();
    assert!(annihilated >= 1, "the incisions meet");
    assert!(
        s.max_surface_deviation_over_h <= 0.1,
        "{} h from the surface",
        s.max_surface_deviation_over_h
    );
}

/// Issue 28's shaky hand with a blade: a vertical blade across `bell:22`
/// (from (-1.3, 0.1) to (1.3, 0.25)), sampled every h̄/12 and each sample
/// moved by up to `jitter` h̄ along and across the stroke (seed `seed`).
fn shaky_blade(seed: u64, jitter: f64, h: f64) -> Vec<Blade> {
    let mut rng = SplitMix64(seed);
    let (a, b) = (DVec2::new(-1.3, 0.1), DVec2::new(1.3, 0.25));
    let n = ((b - a).length() / (h / 12.0)) as usize;
    let (along, across) = ((b - a).normalize(), (b - a).normalize().perp());
    (0..=n)
        .map(|i| {
            let (u, v) = (rng.next_f64() - 0.5, rng.next_f64() - 0.5);
            let p = a.lerp(b, i as f64 / n as f64) + (along * u + across * v) * (2.0 * jitter * h);
            Blade::new(p.extend(2.0), p.extend(-0.5))
        })
        .collect()
}

/// A blade back in its own slit behind the tip (`CutParams::guards`) leaves
/// the tip where it is, rather than dragging it back along its own cut: on
/// six shaky blades the cut strays at most 0.16 h̄ from the skin before
/// cutting, against 0.24 h̄ without the guards (measured; seed by seed it
/// varies both ways).
#[test]
fn a_shaky_blade_waits_in_its_own_slit_and_keeps_to_the_skin() {
    let original = generate::bell(22);
    let h = metrics::mean_edge_length(&original);
    let unguarded = CutParams {
        guards: false,
        ..CutParams::default()
    };
    let (mut worst, mut worst_unguarded) = (0.0f64, 0.0f64);
    let mut held = 0;
    for seed in 1..=6u64 {
        let stroke = shaky_blade(seed, 0.33, h);
        let mut c = SurfaceCutter::new(original.clone(), CutParams::default());
        let run = play(&mut c, std::slice::from_ref(&stroke));
        held += run.count(|e| matches!(e, CutEvent::InSlit));
        worst = worst.max(deviation_over_h(&original, &c));
        let mut u = SurfaceCutter::new(original.clone(), unguarded);
        play(&mut u, &[stroke]);
        worst_unguarded = worst_unguarded.max(deviation_over_h(&original, &u));
    }
    assert!(held > 0);
    assert!(
        worst < worst_unguarded,
        "{worst} h against {worst_unguarded} h"
    );
}

/// A blade stroke of `random_strokes --body 24` (seed 7) kept in
/// `tests/data`, replayed on a fresh `body:24` with `params` and every step
/// validated and checked against the per-step bound, with what each step
/// reported.
fn replay_recorded_on_body24(
    name: &str,
    params: CutParams,
) -> (bevy_incision::cut::ReplayStats, Vec<StepReport>) {
    use bevy_incision::cut::{replay_blade, trajectory::Trajectory};
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let t = Trajectory::load(path).expect("a regression trajectory");
    let mut c = SurfaceCutter::new(generate::body(24), params);
    let mut reports = Vec::new();
    let s = replay_blade(&mut c, &t, true, |_, r| reports.push(r.clone()));
    assert!(s.valid, "{s:?}");
    (s, reports)
}

#[test]
fn a_shaky_blade_drawn_back_over_a_punctures_entry_edge_keeps_every_step_in_bounds() {
    // Part of a shaky stroke of `stroke_kinds` over `body:24` (seed 7,
    // stroke 1, samples 1080–1129; tests/data): the tip goes in, its
    // puncture is fixed up with an entry edge of 0.15 h, and the hand goes
    // back: the next move drew the tip along that locked edge to 0.1 h of
    // the entry node, 4.5°. A locked edge now keeps the cut edges' floor,
    // as a cut edge does.
    let (s, reports) = replay_recorded_on_body24(
        "body24_shaky_back_over_a_puncture_entry_edge.json",
        CutParams::default(),
    );
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert!(
        reports
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::EntryFixUp { .. })))
    );
    assert!(s.uncut_path_over_local_h.is_some_and(|u| u <= 0.5), "{s:?}");
}

#[test]
fn a_blade_going_back_and_forth_over_a_body_leaves_its_dents_in_bounds() {
    // Part of a back-and-forth stroke over `body:24` (seed 7, stroke 2,
    // samples 680–1019): the blade goes in and out of the skin again and
    // again beside its own cuts. A puncture drawn out at once left its node
    // where the tip had dragged it (1.7° here, 0.16° in the whole stroke);
    // that node is now relaxed. (With that alone, a dent's active node was
    // dragged back onto the two nodes it went in beside, 4.5°: a dent now
    // keeps its edges along the boundary at the cut edges' floor.)
    let (s, reports) =
        replay_recorded_on_body24("body24_back_and_forth_dents.json", CutParams::default());
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert!(
        reports
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::DentLeft { .. })))
    );
    assert!(s.incisions >= 5, "{s:?}");
}

#[test]
fn a_shaky_blade_held_at_a_seam_does_not_split_it_again_beside_its_last_split() {
    // Part of a shaky stroke over `body:24` (seed 7, stroke 6, samples
    // 1085-1261): the tip, held by the step-size control in front of a
    // texture seam, split the seam edge 16 times, each new node beside the
    // last (down to 0.05° in the whole stroke). A seam split now leaves both
    // parts of the edge a cut edge's floor long, else the tip snaps to the
    // seam node.
    let (s, reports) =
        replay_recorded_on_body24("body24_shaky_held_at_a_seam.json", CutParams::default());
    let h = metrics::mean_edge_length(&generate::body(24));
    let splits: Vec<DVec3> = reports
        .iter()
        .flat_map(|r| r.events.iter())
        .filter_map(|e| match e {
            CutEvent::SeamSplit { at, .. } => Some(*at),
            _ => None,
        })
        .collect();
    for (i, p) in splits.iter().enumerate() {
        for q in &splits[..i] {
            assert!(
                (*p - *q).length() >= 0.1 * h,
                "seam splits {p} and {q} {} h apart",
                (*p - *q).length() / h
            );
        }
    }
    assert!(s.incisions >= 1, "{s:?}");
}

#[test]
fn a_blade_across_a_texture_seam_of_a_body_crosses_it_without_a_sliver() {
    // Stroke 3 (tests/data): a level blade up the back of the right leg,
    // across the leg's texture seam. A seam edge cannot be flipped, and the
    // active node dragged against one left a 0.05°/179.8° triangle; the
    // guards split the seam where the blade crosses it and the incision goes
    // through the new node.
    let (s, reports) = replay_recorded_on_body24("body24_across_a_seam.json", CutParams::default());
    assert!(
        reports
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::SeamSplit { .. }))),
        "{s:?}"
    );
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    let (unguarded, _) = replay_recorded_on_body24(
        "body24_across_a_seam.json",
        CutParams {
            guards: false,
            ..CutParams::default()
        },
    );
    assert!(unguarded.step_breaches > 0, "{unguarded:?}");
}

#[test]
fn a_blade_still_in_the_skin_after_its_incision_is_withdrawn_cuts_on() {
    // Stroke 1 (tests/data): a level blade grazes the bottom of the left
    // foot, the incision it starts there is withdrawn (the crossing ran off
    // the active triangles), and the blade goes on up through the leg's
    // near wall. Without the guards it crossed the rest of the leg uncut
    // (22.9 local h from any incision); with them it cuts on from where it
    // is.
    let (s, reports) =
        replay_recorded_on_body24("body24_withdrawn_in_the_skin.json", CutParams::default());
    let withdrawn = reports
        .iter()
        .position(|r| r.has(|e| matches!(e, CutEvent::Withdrawn)))
        .expect("an incision is withdrawn");
    assert!(
        reports[withdrawn + 1..]
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::Entered { .. }))),
        "{s:?}"
    );
    let uncut = s
        .uncut_path_over_local_h
        .expect("the blade was in the skin");
    assert!(uncut < 5.0, "{s:?}");
    let (unguarded, _) = replay_recorded_on_body24(
        "body24_withdrawn_in_the_skin.json",
        CutParams {
            guards: false,
            ..CutParams::default()
        },
    );
    assert!(
        unguarded
            .uncut_path_over_local_h
            .is_some_and(|u| u > 3.0 * uncut),
        "{unguarded:?}"
    );
}

#[test]
fn a_blade_going_back_along_its_cut_does_not_enter_the_slit_again() {
    // A back-and-forth stroke of `stroke_kinds` over `bell:22` (seed 7,
    // stroke 1; tests/data): a vertical blade forward and back three times
    // along one line, a little farther each time. Going back, it met the
    // sides of its own slit and entered them, a dent dragged along the slit
    // and undone, step after step (23 incisions, 21 steps past 5°–170°,
    // down to 0.55°). In its cut, it cuts nothing; past the cut's end it
    // cuts on.
    let (_, s, reports) = replay_recorded_on_bell22("bell22_back_and_forth.json");
    let in_slit = reports
        .iter()
        .filter(|r| r.has(|e| matches!(e, CutEvent::InSlit)))
        .count();
    assert!(in_slit > 0, "{s:?}");
    assert!(s.incisions <= 8, "{s:?}");
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert!(s.uncut_path_over_local_h.is_some_and(|u| u < 0.5), "{s:?}");
}

#[test]
fn a_shaky_blade_that_creeps_back_over_its_cut_keeps_every_step_in_bounds() {
    // A shaky stroke of `stroke_kinds` over `bell:22` (seed 7, stroke 1;
    // tests/data): a vertical blade along a wavy line, each sample moved by
    // up to a third of h̄ along and across, so that it often goes back. Going
    // back a little at each move, it dragged the tip back onto the last
    // incision node (now held from the front, `SLIT_BEHIND_FRONT`, and by
    // the cut edges' floor); it went between the two sides of its own slit,
    // meeting no triangle at all (now in its slit); and flips toward the
    // surface flattened the triangle between two cut edges. 18 steps left
    // a triangle outside 5°–170°, down to 2.8°.
    let (_, s, _) = replay_recorded_on_bell22("bell22_shaky_through_the_slit.json");
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert!(s.uncut_path_over_local_h.is_some_and(|u| u < 1.0), "{s:?}");
    assert!(
        s.cut_angles_away_deg
            .is_some_and(|(lo, hi)| lo >= 20.0 && hi <= 130.0),
        "{s:?}"
    );
}

#[test]
fn a_shaky_blade_gets_no_incision_split_right_behind_its_tip() {
    // Another shaky stroke over `bell:22` (seed 7, stroke 2): an incision
    // split was put where the path crossed the link, 0.085 h behind the tip,
    // and the flips after it made a 4.3° triangle on that short cut edge
    // (5 steps outside 5°–170°). The split now waits until the tip has gone
    // `CUT_EDGE_FLOOR` on; the cut is one incision all the way.
    let (_, s, reports) = replay_recorded_on_bell22("bell22_shaky_split_behind_the_tip.json");
    assert_eq!(s.step_breaches, 0, "{:?}", s.first_step_breach);
    assert_eq!(s.incisions, 1, "{s:?}");
    assert!(
        reports
            .iter()
            .any(|r| r.has(|e| matches!(e, CutEvent::IncisionSplit { .. })))
    );
    assert!(
        s.cut_angles_away_deg
            .is_some_and(|(lo, hi)| lo >= 20.0 && hi <= 130.0),
        "{s:?}"
    );
}

#[test]
fn a_blade_down_a_walking_leg_along_its_texture_seam_keeps_every_step_in_bounds() {
    // The back of the right thigh of assets/character/character.glb, as the
    // plugin's cutter has it (its reference pose, with its texture seam
    // down the back of the leg; tests/data/character_leg.obj, cut out
    // around the stroke), and two strokes of the blade of
    // `a_walking_glb_character_…` (tests/gltf_asset.rs) as the cutter saw
    // them with the walk at 0 s and 0.2 s: the leg swings under the blade,
    // so in the reference pose it creeps down the seam, stops and goes
    // back. A node the tip snapped onto on the seam had the incision go on
    // from a node put where the blade was, next to the node's own cut edge
    // (2.8°), and a cap at the active node was to be mended by a flip the
    // move itself made impossible (0.9°). Now the snapped node waits until
    // the blade is the cut edges' floor away from it and its cut edges, and
    // a move counts on a flip only where it can still be made. The first
    // stroke is now one incision (it was two, 1.6 h̄ from the path).
    use bevy_incision::cut::{replay_blade, trajectory::Trajectory};
    let data = format!("{}/tests/data", env!("CARGO_MANIFEST_DIR"));
    let mesh = io::load(format!("{data}/character_leg.obj")).expect("the leg");
    assert!(mesh.vertices().any(|v| mesh.is_seam_vertex(v)));
    for name in [
        "character_leg_down_the_seam_1.json",
        "character_leg_down_the_seam_2.json",
    ] {
        let t = Trajectory::load(format!("{data}/{name}")).expect("a regression trajectory");
        let mut c = SurfaceCutter::new(mesh.clone(), CutParams::default());
        let s = replay_blade(&mut c, &t, true, |_, _| {});
        assert!(s.valid, "{name}: {s:?}");
        assert_eq!(s.step_breaches, 0, "{name}: {:?}", s.first_step_breach);
        assert!(
            c.incisions().iter().all(|r| r.realized.len() >= 2),
            "{name}"
        );
    }
}
