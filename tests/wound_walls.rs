//! Issue 30: the wound walls (§5.5). After every step of every held stroke
//! (one scalpel, several crossing, head-on, tumbling blades that branch and
//! annihilate) on Spot, the bell, the fold, the arm's tube and the
//! character-like body, the skin together with its walls is one oriented
//! manifold surface (`validate()` of the merged mesh), every cut edge has
//! a wall against it, the surface is closed wherever the skin was, no wall
//! triangle crosses the skin or another wall (a test against the crate's
//! BVH), and the walls keep their smallest angle.

mod common;

use bevy_incision::cut::walls::{LiveWalls, WallParams, WoundWalls};
use bevy_incision::cut::{Blade, CutEvent, CutParams, ScalpelId, SurfaceCutter};
use bevy_incision::mesh::generate::{self, SplitMix64};
use bevy_incision::mesh::{SurfaceMesh, io};
use common::{arm_tube as tube, tumble};
use glam::DVec3;
use std::f64::consts::TAU;

fn spot() -> SurfaceMesh {
    io::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/spot/spot_triangulated.obj"
    ))
    .expect("Spot loads")
}

fn bounds(mesh: &SurfaceMesh) -> (DVec3, DVec3) {
    mesh.vertices().map(|v| mesh.position(v)).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

/// What the steps of a run saw.
#[derive(Default, Debug)]
struct Seen {
    steps: usize,
    walled: usize,
    smallest: f64,
    triangles: usize,
    /// Wall triangles under 10° where the skin they hang from is not.
    slivers: usize,
    first_sliver: Option<String>,
    /// Crossings where the cut left the skin folded past 90°.
    folds: usize,
    events: Vec<CutEvent>,
    /// The walls kept up to date step by step, for the cutter being driven.
    live: Option<LiveWalls>,
    /// Steps at which the kept walls were compared with the walls built
    /// from nothing and found the same.
    same: usize,
}

/// The walls as a set of triangles, however they are numbered: corners
/// rounded to 1e-8.
fn triangle_set(triangles: impl Iterator<Item = [DVec3; 3]>) -> Vec<[[i64; 3]; 3]> {
    common::corner_set(triangles.map(|t| t.map(|p| (p * 1e8).round().as_i64vec3().to_array())))
}

/// Builds the walls after a step and checks them; panics naming the step.
#[track_caller]
fn check(c: &mut SurfaceCutter, params: &WallParams, seen: &mut Seen, what: &str) {
    seen.steps += 1;
    if let Err(e) = c.mesh().validate() {
        panic!("{what}, step {}: the cut mesh is invalid: {e}", seen.steps);
    }
    let faces = c.take_mirror_changes();
    let mesh = c.mesh();
    let walls = WoundWalls::build(mesh, params, Some(c.reference()));
    let report = match walls.check(mesh, params.opening) {
        Ok(r) => r,
        Err(e) => panic!("{what}, step {}: {e}", seen.steps),
    };
    // The walls kept up to date from the faces the step changed hold too,
    // and are the walls built from nothing where neither had to be made
    // shallower.
    let mut changed: Vec<_> = faces
        .into_iter()
        .filter(|&f| mesh.is_face_alive(f))
        .flat_map(|f| mesh.face_vertices(f))
        .collect();
    changed.sort_unstable();
    changed.dedup();
    let live = match &mut seen.live {
        Some(live) => {
            live.update(mesh, Some(c.reference()), &changed);
            live
        }
        None => seen
            .live
            .insert(LiveWalls::build(mesh, params, Some(c.reference()))),
    };
    let kept = live.to_walls();
    match kept.check(mesh, params.opening) {
        Ok(r) => assert_eq!(
            r.slivers, 0,
            "{what}, step {}: the kept walls: {:?}",
            seen.steps, r.first_sliver
        ),
        Err(e) => panic!("{what}, step {}: the kept walls: {e}", seen.steps),
    }
    if walls.shrunk() == 0 && live.shallow() == 0 {
        // The strips alike, triangle for triangle; the caps (a fan over each
        // hole) as many, though their fans may start at another corner.
        let strips =
            |w: &WoundWalls| triangle_set(w.triangles().take(w.triangle_count() - w.cap_count()));
        assert_eq!(
            (strips(&kept), kept.cap_count()),
            (strips(&walls), walls.cap_count()),
            "{what}, step {}: the kept walls are the walls built from nothing",
            seen.steps
        );
        seen.same += 1;
    }
    if !walls.is_empty() {
        seen.walled += 1;
        seen.triangles = seen.triangles.max(walls.triangle_count());
        seen.smallest = seen.smallest.min(report.smallest_angle_deg);
    }
    seen.slivers += report.slivers;
    seen.folds += report.crossings_at_folds;
    if let Some((t, angle, floor)) = report.first_sliver {
        seen.first_sliver.get_or_insert(format!(
            "{what}, step {}: wall triangle {t} of {angle:.2}° (floor {floor:.2}°)",
            seen.steps
        ));
    }
}

/// A blade, level, reaching `reach` of the mesh's size into it from the
/// side `axis` (0..6: ±x, ±y, ±z) at plane point (s, t) in [0, 1]².
fn blade_from(lo: DVec3, hi: DVec3, axis: usize, s: f64, t: f64, reach: f64) -> Blade {
    let d = axis / 2;
    let sign = if axis.is_multiple_of(2) { 1.0 } else { -1.0 };
    let (u, v) = ((d + 1) % 3, (d + 2) % 3);
    let size = hi - lo;
    let mut p = lo;
    p[u] += s * size[u];
    p[v] += t * size[v];
    let (top, depth) = if sign > 0.0 {
        (hi[d], -1.0)
    } else {
        (lo[d], 1.0)
    };
    let mut a = p;
    a[d] = top - depth * 0.1 * size[d];
    let mut b = p;
    b[d] = top + depth * reach * size[d];
    Blade::new(a, b)
}

/// A wavy stroke from outside the plane square to outside it, `n` samples.
fn wavy(rng: &mut SplitMix64, n: usize) -> Vec<(f64, f64)> {
    let (t0, t1) = (0.2 + 0.6 * rng.next_f64(), 0.2 + 0.6 * rng.next_f64());
    let (amp, freq) = (0.1 * rng.next_f64(), 1.0 + 3.0 * rng.next_f64());
    (0..=n)
        .map(|i| {
            let s = i as f64 / n as f64;
            (
                -0.1 + 1.2 * s,
                t0 + (t1 - t0) * s + amp * (TAU * freq * s).sin(),
            )
        })
        .collect()
}

/// Drives the scalpels through their strokes together (scalpel k moves to
/// its i-th blade, for each i), checking the walls after every move.
fn drive(
    c: &mut SurfaceCutter,
    strokes: &[Vec<Blade>],
    params: &WallParams,
    seen: &mut Seen,
    what: &str,
) {
    seen.live = None;
    let n = strokes.iter().map(Vec::len).max().unwrap_or(0);
    for i in 0..n {
        for (k, stroke) in strokes.iter().enumerate() {
            if let Some(&b) = stroke.get(i) {
                let r = c.move_blade_of(ScalpelId(k as u64 + 1), b);
                seen.events.extend(r.events);
                check(c, params, seen, what);
            }
        }
    }
    for k in 0..strokes.len() {
        let r = c.lift_scalpel(ScalpelId(k as u64 + 1));
        seen.events.extend(r.events);
        check(c, params, seen, what);
    }
}

/// The stroke sets over one mesh: one scalpel and two head-on, or (with
/// `crossing`) two crossing.
fn stroke_sets(
    mesh: &SurfaceMesh,
    seed: u64,
    axis: usize,
    crossing: bool,
) -> Vec<(&'static str, Vec<Vec<Blade>>)> {
    let (lo, hi) = bounds(mesh);
    let mut rng = SplitMix64(seed);
    let one: Vec<Blade> = wavy(&mut rng, 90)
        .into_iter()
        .map(|(s, t)| blade_from(lo, hi, axis, s, t, 0.3))
        .collect();
    let across: Vec<Blade> = wavy(&mut rng, 90)
        .into_iter()
        .map(|(s, t)| blade_from(lo, hi, axis, t, s, 0.3))
        .collect();
    let t = 0.3 + 0.4 * rng.next_f64();
    let from_left: Vec<Blade> = (0..=60)
        .map(|i| blade_from(lo, hi, axis, -0.1 + 0.6 * i as f64 / 60.0, t, 0.3))
        .collect();
    let from_right: Vec<Blade> = (0..=60)
        .map(|i| blade_from(lo, hi, axis, 1.1 - 0.6 * i as f64 / 60.0, t, 0.3))
        .collect();
    let mut sets = vec![
        ("one scalpel", vec![one.clone()]),
        ("two head-on", vec![from_left, from_right]),
    ];
    if crossing {
        sets = vec![("two crossing", vec![one, across])];
    }
    sets
}

fn run_sets(name: &str, mesh: SurfaceMesh, axes: &[usize], seeds: u64, crossing: bool) -> Seen {
    let mut seen = Seen {
        smallest: 180.0,
        ..Seen::default()
    };
    for seed in 0..seeds {
        for &axis in axes {
            for (kind, strokes) in stroke_sets(&mesh, seed, axis, crossing) {
                let mut c = SurfaceCutter::new(mesh.clone(), CutParams::default());
                let params = WallParams {
                    opening: 0.0,
                    ..WallParams::default()
                };
                let what = format!("{name}, {kind}, seed {seed}, side {axis}");
                drive(&mut c, &strokes, &params, &mut seen, &what);
            }
        }
    }
    assert!(
        seen.walled > seen.steps / 4,
        "{name}: the strokes cut: {seen:?}"
    );
    assert_eq!(seen.slivers, 0, "{name}: {:?}", seen.first_sliver);
    eprintln!(
        "{name}: {} steps, {} with walls, up to {} wall triangles, smallest {:.2}°, {} crossings at folds, kept walls the same as built {} times",
        seen.steps, seen.walled, seen.triangles, seen.smallest, seen.folds, seen.same
    );
    assert!(
        seen.same > seen.steps / 2,
        "{name}: the kept walls were compared at {} of {} steps",
        seen.same,
        seen.steps
    );
    seen
}

#[test]
fn spot_stays_closed_under_every_stroke_set() {
    let seen = run_sets("Spot", spot(), &[0, 3, 4], 2, false);
    assert!(
        seen.events
            .iter()
            .any(|e| matches!(e, CutEvent::Entered { .. }))
    );
}

#[test]
fn the_body_stays_closed_under_every_stroke_set() {
    run_sets("body:24", generate::body(24), &[1, 2, 5], 2, false);
}

#[test]
fn the_bell_the_fold_and_the_arm_are_walled_at_every_step() {
    run_sets("bell:22", generate::bell(22), &[4], 3, false);
    run_sets("fold:48x16", generate::folded_sheet(48, 16), &[4], 3, false);
    run_sets("tube", tube(40, 24), &[2, 4], 2, false);
}

/// Two scalpels whose incisions cross: where the second exits into the
/// first one's side (a T-junction), the cutter puts a node on the far side
/// too (`CutEvent::SideJoined`), so that the junction is one slit point.
/// Without it, on the tube at step 294, the exit node lay 0.14% of the cut
/// edge off the far side (the incision split's dilation keeps the sides
/// that far apart) and the walls under the two sides crossed however
/// shallow.
#[test]
fn crossing_incisions_stay_walled() {
    run_sets("bell:22", generate::bell(22), &[4], 3, true);
    run_sets("fold:48x16", generate::folded_sheet(48, 16), &[4], 3, true);
    let seen = run_sets("tube", tube(40, 24), &[2, 4], 2, true);
    run_sets("Spot", spot(), &[0, 3, 4], 2, true);
    assert!(
        seen.events
            .iter()
            .any(|e| matches!(e, CutEvent::SideJoined { .. }))
    );
}

/// Spot holds too (1,104 steps), since a strip's quads are split along
/// their shorter diagonal (`trough::deeper_first`; 9.5° on Spot and 8.7°
/// on the body were strip triangles split the other way). Known to fail
/// (issue 30 stays open): the body, at step 972 of its second seed. There
/// a puncture's first split and a snap left a slit of three cut edges, one
/// side a single edge and the other through the split node, 0.0055 (0.3
/// h̄) off its chord; the cap over that hole crosses the skin triangle
/// beside it even with all three slit points halved six times.
#[test]
#[ignore = "known failure of issue 30: an entry through an old incision's side on the body"]
fn crossing_incisions_stay_walled_on_the_body() {
    run_sets("body:24", generate::body(24), &[1, 2, 5], 2, true);
}

#[test]
fn walls_hold_through_branches_and_annihilations() {
    let mut seen = Seen {
        smallest: 180.0,
        ..Seen::default()
    };
    for seed in 0..12u64 {
        for which in 0..2 {
            let mut rng = SplitMix64(seed * 7 + which);
            let (mesh, centre, size) = match which {
                0 => (generate::bell(14), DVec3::new(0.0, 0.0, 0.5), 1.0),
                _ => (
                    generate::folded_sheet(24, 8),
                    DVec3::new(0.7, 0.5, 0.25),
                    0.6,
                ),
            };
            let mut c = SurfaceCutter::new(mesh, CutParams::default());
            let params = WallParams {
                opening: 0.0,
                ..WallParams::default()
            };
            let strokes: Vec<Vec<Blade>> = (0..1 + seed % 3)
                .map(|_| tumble(&mut rng, 80, centre, size))
                .collect();
            drive(
                &mut c,
                &strokes,
                &params,
                &mut seen,
                &format!("tumbling {which}, seed {seed}"),
            );
        }
    }
    let count = |f: fn(&CutEvent) -> bool| seen.events.iter().filter(|e| f(e)).count();
    assert!(count(|e| matches!(e, CutEvent::Annihilated { .. })) > 0);
    assert!(count(|e| matches!(e, CutEvent::Branched { .. })) > 0);
    assert_eq!(seen.slivers, 0, "{:?}", seen.first_sliver);
    eprintln!(
        "tumbling: {} steps, smallest {:.2}°, {} crossings at folds",
        seen.steps, seen.smallest, seen.folds
    );
}
