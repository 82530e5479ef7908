//! Issue 31: the tissue model. A tip pressed into a pad meets a force that
//! rises with depth until it punctures; a straight cut gapes, more with more
//! pre-tension; while blades cut the bell, Spot, the body and the arm's
//! tube (one and two scalpels), every step keeps the mass, and
//! no vertex strays past its bound; bad parameters are replaced with a
//! warning naming them.

use bevy_incision::cut::tissue::{TipContact, Tissue, TissueParams};
use bevy_incision::cut::{Blade, CutParams, Cutter, DelaunayCutter, ScalpelId, SurfaceCutter};
use bevy_incision::mesh::{SurfaceMesh, VertexId, generate, io};

mod common;
use glam::{DVec2, DVec3};

const DT: f64 = 1.0 / 60.0;

/// Runs `steps` steps with `contacts`, returning the last forces.
fn settle(
    tissue: &mut Tissue,
    mesh: &SurfaceMesh,
    steps: usize,
    contacts: &[TipContact],
) -> Vec<bevy_incision::cut::tissue::ContactForce> {
    let mut out = Vec::new();
    for _ in 0..steps {
        out = tissue.step(mesh, DT, contacts);
    }
    out
}

#[test]
fn pressing_the_tip_raises_the_normal_force_until_it_punctures() {
    let pad = generate::grid(12, 12);
    let (mut tissue, warnings) = Tissue::new(&pad, TissueParams::default());
    assert!(warnings.is_empty());
    let h = tissue.mean_edge_length();
    let mut last = 0.0;
    let mut punctured_at = None;
    let mut presses = 0;
    for k in 1..=40 {
        let depth = 0.05 * h * k as f64;
        let tip = TipContact {
            tip: DVec3::new(6.2, 5.9, -depth),
            toward: DVec3::NEG_Z,
        };
        let f = settle(&mut tissue, &pad, 60, &[tip])[0];
        assert!(f.force.is_finite());
        if f.punctured {
            punctured_at = Some(depth);
            break;
        }
        if f.pressed == 0 && presses == 0 {
            // Not touching yet: the tip ball's lowest point is off the
            // nodes.
            assert_eq!(f.normal, 0.0);
            continue;
        }
        assert!(
            f.normal > last,
            "at depth {depth:.3}: normal force {} after {last}",
            f.normal
        );
        assert!(f.normal < tissue.params().puncture_force);
        last = f.normal;
        presses += 1;
    }
    let depth = punctured_at.expect("the tip goes through before 2 h̄");
    assert!(presses >= 3, "the force rose over {presses} depths");
    eprintln!(
        "press: {presses} depths, last normal force {last:.3}, punctured at {:.2} h̄",
        depth / h
    );
}

/// The gap in the middle of a cut from (5, 10.3) to (15, 10.3) of
/// `grid:20x20` once the tissue has settled: the largest distance between
/// the two copies of a node of the incision within 2 of the middle.
fn gap_after_a_straight_cut(pretension: f64) -> (f64, f64) {
    let mut cutter = DelaunayCutter::new(generate::grid(20, 20), CutParams::default());
    cutter.take_mirror_changes();
    let (mut tissue, _) = Tissue::new(
        cutter.mesh(),
        TissueParams {
            pretension,
            ..TissueParams::default()
        },
    );
    let h = tissue.mean_edge_length();
    for i in 0..=40 {
        let x = 5.0 + 10.0 * i as f64 / 40.0;
        cutter.move_scalpel_of(ScalpelId::DEFAULT, DVec2::new(x, 10.3));
        let changed = cutter.take_mirror_changes();
        tissue.sync(cutter.mesh(), &changed);
        tissue.step(cutter.mesh(), DT, &[]);
    }
    cutter.lift_scalpel(ScalpelId::DEFAULT);
    let changed = cutter.take_mirror_changes();
    tissue.sync(cutter.mesh(), &changed);
    let mesh = cutter.mesh();
    assert!(mesh.validate().is_ok());
    settle(&mut tissue, mesh, 300, &[]);
    let cut: Vec<VertexId> = mesh.vertices().filter(|&v| mesh.is_cut_vertex(v)).collect();
    assert!(cut.len() > 10, "the cut is made: {} nodes", cut.len());
    let mut gap: f64 = 0.0;
    for &a in &cut {
        let pa = mesh.position(a);
        if (pa.x - 10.0).abs() > 2.0 {
            continue;
        }
        for &b in &cut {
            if a != b && mesh.position(b).distance(pa) < 0.05 * h {
                gap = gap.max(tissue.position(a).distance(tissue.position(b)));
            }
        }
    }
    (gap, h)
}

#[test]
fn a_straight_cut_gapes_more_with_more_pretension() {
    let (none, h) = gap_after_a_straight_cut(0.0);
    let (low, _) = gap_after_a_straight_cut(0.05);
    let (default, _) = gap_after_a_straight_cut(TissueParams::default().pretension);
    let (high, _) = gap_after_a_straight_cut(0.2);
    eprintln!(
        "gap over h̄: none {:.3}, 0.05 {:.3}, default {:.3}, 0.2 {:.3}",
        none / h,
        low / h,
        default / h,
        high / h
    );
    assert!(none < 0.05 * h, "no tension, no gap: {}", none / h);
    assert!(low < default && default < high);
    assert!(default >= 0.3 * h, "{} h̄", default / h);
}

/// Drives `blades` (each a stroke of one scalpel, moved together) over
/// `mesh` with the tissue synced and stepped after every move, its region
/// round the active nodes and each tip pressing; checks every step.
fn cut_with_tissue(name: &str, mesh: SurfaceMesh, blades: &[Vec<Blade>]) -> usize {
    let mut cutter = SurfaceCutter::new(mesh, CutParams::default());
    cutter.take_mirror_changes();
    let (mut tissue, _) = Tissue::new(cutter.mesh(), TissueParams::default());
    let given = tissue.mass_given();
    let bound = tissue.params().max_displacement * tissue.mean_edge_length();
    let mut steps = 0;
    let n = blades.iter().map(Vec::len).max().unwrap_or(0);
    for i in 0..n {
        for (k, stroke) in blades.iter().enumerate() {
            let Some(&b) = stroke.get(i) else { continue };
            cutter.move_blade_of(ScalpelId(k as u64 + 1), b);
            let changed = cutter.take_mirror_changes();
            let mesh = cutter.mesh();
            assert!(mesh.validate().is_ok(), "{name}, step {steps}");
            tissue.sync(mesh, &changed);
            let active = cutter.active_nodes();
            if !active.is_empty() {
                tissue.set_region(mesh, &active, 8.0);
            }
            let tips: Vec<TipContact> = active
                .iter()
                .map(|&v| TipContact {
                    tip: mesh.position(v),
                    toward: b.tip - b.head,
                })
                .collect();
            let forces = tissue.step(mesh, DT, &tips);
            assert!(
                forces.iter().all(|f| f.force.is_finite()),
                "{name}, step {steps}"
            );
            let total = tissue.total_mass(mesh);
            assert!(
                (total - given).abs() <= 1e-9 * given,
                "{name}, step {steps}: mass {total} of {given}"
            );
            for v in mesh.vertices() {
                let d = tissue.displacement(v);
                assert!(
                    d.is_finite() && d <= bound * (1.0 + 1e-9),
                    "{name}, step {steps}: {v:?} {d}"
                );
            }
            steps += 1;
        }
    }
    assert!(!cutter.incisions().is_empty(), "{name}: the blades cut");
    let moved = cutter
        .mesh()
        .vertices()
        .filter(|&v| tissue.displacement(v) > 0.01 * tissue.mean_edge_length())
        .count();
    assert!(
        moved > 5,
        "{name}: the wounds opened: {moved} vertices moved"
    );
    steps
}

/// A level blade from the side `-y`, reaching `reach` of the mesh's depth,
/// wobbling along x from one end to the other.
fn level_strokes(mesh: &SurfaceMesh, reach: f64, phase: f64) -> Vec<Blade> {
    let (lo, hi) = mesh.vertices().map(|v| mesh.position(v)).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    let size = hi - lo;
    (0..=80)
        .map(|i| {
            let s = -0.1 + 1.2 * i as f64 / 80.0;
            let x = lo.x + s * size.x;
            let z = lo.z + size.z * (0.5 + 0.15 * (7.0 * s + phase).sin());
            Blade::new(
                DVec3::new(x, lo.y - 0.1 * size.y, z),
                DVec3::new(x, lo.y + reach * size.y, z),
            )
        })
        .collect()
}

#[test]
fn while_blades_cut_the_mass_stays_and_no_vertex_strays() {
    // Two wobbly blades crossing the bell, one along x and one along y.
    let along = |f: &dyn Fn(f64, f64) -> Blade| -> Vec<Blade> {
        (0..=80)
            .map(|i| {
                let s = -1.1 + 2.2 * i as f64 / 80.0;
                f(s, 0.1 * (7.0 * s).sin())
            })
            .collect()
    };
    let bell = [
        along(&|s, w| Blade::new(DVec3::new(s, 0.15 + w, 2.0), DVec3::new(s, 0.15 + w, -0.5))),
        along(&|s, w| Blade::new(DVec3::new(-0.2 + w, s, 2.0), DVec3::new(-0.2 + w, s, -0.5))),
    ];
    let mut steps = cut_with_tissue("bell:22", generate::bell(22), &bell);
    let spot = io::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/spot/spot_triangulated.obj"
    ))
    .expect("Spot loads");
    let on_spot = [
        level_strokes(&spot, 0.3, 0.0),
        level_strokes(&spot, 0.3, 2.0),
    ];
    steps += cut_with_tissue("Spot", spot, &on_spot);
    let body = generate::body(24);
    let on_body = [level_strokes(&body, 0.3, 1.0)];
    steps += cut_with_tissue("body:24", body, &on_body);
    let arm = common::arm_tube(40, 24);
    let on_arm = [level_strokes(&arm, 0.3, 0.5), level_strokes(&arm, 0.3, 3.0)];
    steps += cut_with_tissue("the arm's tube", arm, &on_arm);
    eprintln!("tissue over the cuts: {steps} steps");
}

#[test]
fn a_region_keeps_the_rest_of_the_skin_at_rest() {
    let pad = generate::grid(16, 16);
    let (mut tissue, _) = Tissue::new(&pad, TissueParams::default());
    let centre = pad
        .vertices()
        .find(|&v| pad.position(v) == DVec3::new(8.0, 8.0, 0.0))
        .expect("a grid node");
    tissue.set_region(&pad, &[centre], 3.0);
    let tip = TipContact {
        tip: DVec3::new(8.1, 8.0, -0.4),
        toward: DVec3::NEG_Z,
    };
    settle(&mut tissue, &pad, 60, &[tip]);
    let h = tissue.mean_edge_length();
    let mut inside = 0;
    for v in pad.vertices() {
        let far = pad.position(v).distance(pad.position(centre)) > 3.0 * h;
        if far {
            assert_eq!(
                tissue.displacement(v),
                0.0,
                "{v:?} outside the region moved"
            );
        } else if tissue.displacement(v) > 0.0 {
            inside += 1;
        }
    }
    assert!(inside > 3, "the skin gave under the tip: {inside} vertices");
}

#[test]
fn bad_parameters_are_replaced_with_a_warning_naming_them() {
    let pad = generate::grid(4, 4);
    let bad = TissueParams {
        stretch_compliance: 0.0,
        tether_compliance: f64::NAN,
        pretension: -0.1,
        puncture_force: -1.0,
        substeps: 0,
        ..TissueParams::default()
    };
    let (tissue, warnings) = Tissue::new(&pad, bad);
    let fields: Vec<&str> = warnings.iter().map(|w| w.field).collect();
    assert_eq!(
        fields,
        [
            "stretch_compliance",
            "tether_compliance",
            "pretension",
            "puncture_force",
            "substeps"
        ]
    );
    assert!(warnings[0].to_string().contains("stretch_compliance"));
    let d = TissueParams::default();
    assert_eq!(tissue.params().stretch_compliance, d.stretch_compliance);
    assert_eq!(tissue.params().substeps, d.substeps);
    // A step of a bad length does nothing.
    let mut t = tissue.clone();
    t.step(&pad, f64::NAN, &[]);
    assert!(pad.vertices().all(|v| t.displacement(v) == 0.0));
}
