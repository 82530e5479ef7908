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
