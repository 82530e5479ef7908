//! The trajectory format and replaying it.

use bevy_incision::cut::trajectory::{Sample, ScalpelKind, Trajectory, TrajectoryError};
use bevy_incision::cut::{CutParams, DelaunayCutter, SubdivisionCutter, replay};
use bevy_incision::mesh::generate::grid;
use glam::{DVec2, DVec3};

#[test]
fn point_and_segment_trajectories_parse_and_round_trip() {
    let t = Trajectory::parse(r#"{"kind": "point", "strokes": [[[0, 1], [2.5, 3]], [[4, 5]]]}"#)
        .unwrap();
    assert_eq!(t.kind, ScalpelKind::Point);
    assert_eq!(t.strokes.len(), 2);
    assert_eq!(t.strokes[0][1], Sample::Point(DVec2::new(2.5, 3.0)));
    assert_eq!(Trajectory::parse(&t.to_json()).unwrap(), t);
    let s =
        Trajectory::parse(r#"{"kind": "segment", "strokes": [[[0, 0, 1, 0, 0, -1]]]}"#).unwrap();
    assert_eq!(
        s.strokes[0][0],
        Sample::Segment {
            head: DVec3::new(0.0, 0.0, 1.0),
            tail: DVec3::new(0.0, 0.0, -1.0)
        }
    );
}

#[test]
fn malformed_trajectories_name_the_line_or_the_sample() {
    match Trajectory::parse("{\"kind\": \"point\",\n \"strokes\": [[[0, 1]]\n") {
        Err(TrajectoryError::Json { line, .. }) => assert!(line >= 2),
        other => panic!("{other:?}"),
    }
    let e =
        Trajectory::parse(r#"{"kind": "point", "strokes": [[[0, 1], [2, 3, 4]]]}"#).unwrap_err();
    assert!(
        matches!(
            e,
            TrajectoryError::Sample {
                stroke: 0,
                sample: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("stroke 0, sample 1"));
    let e = Trajectory::parse(r#"{"kind": "point", "strokes": [[[0, "x"]]]}"#).unwrap_err();
    assert!(
        matches!(
            e,
            TrajectoryError::Sample {
                stroke: 0,
                sample: 0,
                ..
            }
        ),
        "{e}"
    );
    let e = Trajectory::parse(r#"{"kind": "laser", "strokes": []}"#).unwrap_err();
    assert!(e.to_string().contains("laser"));
    assert!(matches!(
        Trajectory::parse(r#"{"kind": "point"}"#),
        Err(TrajectoryError::Shape(_))
    ));
    assert!(matches!(
        Trajectory::load("/nonexistent.json"),
        Err(TrajectoryError::Io(_))
    ));
}

#[test]
fn replay_reports_growth_quality_and_closeness_to_the_path() {
    let t = Trajectory::points(vec![
        (0..=60)
            .map(|i| DVec2::new(-0.5 + 0.1 * i as f64, 2.5))
            .collect(),
    ]);
    let mut d = DelaunayCutter::new(grid(5, 5), CutParams::default());
    let mut steps = 0;
    let sd = replay(&mut d, &t, true, |_, _| steps += 1);
    assert!(sd.valid);
    assert_eq!(sd.steps, 62);
    assert_eq!(steps, 62);
    assert_eq!(sd.start_triangles, 50);
    assert!(sd.end_triangles > 50);
    // A straight path through the middle of the squares is followed closely.
    assert!(
        sd.hausdorff_over_h.unwrap() < 0.1,
        "{:?}",
        sd.hausdorff_over_h
    );
    let mut s = SubdivisionCutter::new(grid(5, 5));
    let ss = replay(&mut s, &t, true, |_, _| {});
    assert!(ss.valid);
    assert!(ss.end_triangles > sd.end_triangles);
    assert!(ss.hausdorff_over_h.unwrap() < 1e-9);
    assert!(ss.json_fields().contains("\"valid\": true"));
}

#[test]
fn several_scalpels_parse_round_trip_and_play_frame_by_frame() {
    use bevy_incision::cut::trajectory::Step;
    let text = r#"{"kind": "segment", "scalpels": [
        [[[0, 0, 1, 0, 0, -1], [1, 0, 1, 1, 0, -1]]],
        [[[5, 0, 1, 5, 0, -1]], [[6, 0, 1, 6, 0, -1]]]
    ]}"#;
    let t = Trajectory::parse(text).unwrap();
    assert_eq!(t.scalpel_count(), 2);
    assert_eq!(t.strokes.len(), 1);
    assert_eq!(t.others[0].len(), 2);
    assert_eq!(Trajectory::parse(&t.to_json()).unwrap(), t);
    // Scalpel 0: move, move, lift; scalpel 1: move, lift, move, lift.
    let frames = t.frames();
    assert_eq!(frames.len(), 4);
    let shape: Vec<Vec<(usize, bool)>> = frames
        .iter()
        .map(|f| f.iter().map(|(i, s)| (*i, *s == Step::Lift)).collect())
        .collect();
    assert_eq!(
        shape,
        vec![
            vec![(0, false), (1, false)],
            vec![(0, false), (1, true)],
            vec![(0, true), (1, false)],
            vec![(1, true)],
        ]
    );
    // One scalpel: its samples and lifts in order.
    let one = Trajectory::blades(vec![vec![(DVec3::Z, -DVec3::Z); 3]]);
    assert_eq!(one.frames().len(), 4);
    assert!(one.frames().iter().all(|f| f.len() == 1 && f[0].0 == 0));
    assert!(!one.to_json().contains("scalpels"));
}

#[test]
fn a_trajectory_of_several_scalpels_says_what_is_wrong() {
    let both = r#"{"kind": "segment", "strokes": [], "scalpels": [[]]}"#;
    assert!(
        Trajectory::parse(both)
            .unwrap_err()
            .to_string()
            .contains("give one")
    );
    // Several point scalpels (the planar cutter follows each) round-trip.
    let points =
        Trajectory::parse(r#"{"kind": "point", "scalpels": [[[[0, 0]]], [[[1, 1]]]]}"#).unwrap();
    assert_eq!(points.scalpel_count(), 2);
    assert_eq!(Trajectory::parse(&points.to_json()).unwrap(), points);
    // Strokes are numbered across scalpels.
    let bad = r#"{"kind": "segment", "scalpels": [[[[0, 0, 1, 0, 0, -1]]], [[[1, 2, 3]]]]}"#;
    assert!(matches!(
        Trajectory::parse(bad).unwrap_err(),
        TrajectoryError::Sample {
            stroke: 1,
            sample: 0,
            ..
        }
    ));
}

#[test]
fn replaying_two_blades_through_both_legs_of_a_fold_counts_their_incisions() {
    use bevy_incision::cut::{SurfaceCutter, replay_blade};
    use bevy_incision::mesh::generate::folded_sheet;
    // Two vertical blades across the fold at x = 0.3 and x = 0.7, each
    // through both legs: four incisions.
    let across = |x: f64| -> Vec<(DVec3, DVec3)> {
        (0..=140)
            .map(|i| {
                let y = -0.2 + 0.01 * i as f64;
                (DVec3::new(x, y, 1.0), DVec3::new(x, y, -0.25))
            })
            .collect()
    };
    let t = Trajectory::several_blades(vec![vec![across(0.3)], vec![across(0.7)]]);
    let mut c = SurfaceCutter::new(folded_sheet(48, 16), CutParams::default());
    let stats = replay_blade(&mut c, &t, true, |_, _| {});
    assert!(stats.valid, "{:?}", stats.invalid_reason);
    assert_eq!(stats.incisions, 4);
    assert_eq!(stats.steps, 2 * 142);
    assert!(stats.json_fields().contains("\"incisions\": 4"));
    // Both legs cut twice, side to side: five pieces.
    assert_eq!(c.mesh().boundary_loops().len(), 5);
}

#[test]
fn a_held_scalpel_keeps_its_last_stroke_open_and_numbers_read_back_bit_for_bit() {
    use bevy_incision::cut::trajectory::Step;
    // Awkward values (f32 blades widened to f64, thirds, tiny and huge).
    let xs = [
        0.1f32 as f64,
        1.0 / 3.0,
        1e-300,
        123456.789e10,
        -0.0,
        5e-324,
    ];
    let strokes: Vec<(DVec3, DVec3)> = xs
        .windows(2)
        .map(|w| (DVec3::new(w[0], w[1], 1.0), DVec3::new(w[1], w[0], -1.0)))
        .collect();
    let mut t = Trajectory::several_blades(vec![vec![vec![], strokes.clone()], vec![strokes]]);
    t.held = vec![0];
    let back = Trajectory::parse(&t.to_json()).unwrap();
    assert_eq!(back, t);
    let bits = |t: &Trajectory| -> Vec<u64> {
        t.polylines()
            .iter()
            .flatten()
            .flat_map(|p| p.to_array().map(f64::to_bits))
            .collect()
    };
    assert_eq!(bits(&back), bits(&t));
    // Scalpel 0 waits a frame (its empty stroke), then moves five times and
    // is not lifted; scalpel 1 moves five times and is lifted.
    let frames = back.frames();
    assert_eq!(frames.len(), 6);
    assert_eq!(frames[0][0], (0, Step::Lift));
    assert!(
        frames
            .last()
            .unwrap()
            .iter()
            .all(|&(i, s)| (i == 0) != (s == Step::Lift))
    );
    // A held index past the scalpels is refused.
    let bad = r#"{"kind": "segment", "strokes": [], "held": [1]}"#;
    assert!(
        Trajectory::parse(bad)
            .unwrap_err()
            .to_string()
            .contains("\"held\"")
    );
}
