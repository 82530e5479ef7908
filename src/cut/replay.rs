//! Playing a [`Trajectory`] through a cutter and measuring the result: the
//! figures the `replay` and `paper_figures` examples print.

use super::trajectory::{Sample, Trajectory};
use super::{Cutter, StepReport};
use crate::mesh::metrics;
use std::time::Instant;

/// What a replay measured.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayStats {
    /// Triangles before the cut.
    pub start_triangles: usize,
    /// Triangles after it.
    pub end_triangles: usize,
    /// Smallest triangle angle after the cut, degrees.
    pub min_angle_deg: f64,
    /// Largest triangle angle after the cut, degrees.
    pub max_angle_deg: f64,
    /// The largest Hausdorff distance between a realized incision and the
    /// scalpel path inside the mesh, over the starting mesh's h̄ (`None` when
    /// nothing was cut).
    pub hausdorff_over_h: Option<f64>,
    /// Scalpel calls made (moves and lifts).
    pub steps: usize,
    /// Whether `validate()` held after every step (checked only when asked).
    pub valid: bool,
    /// The first validation error, if any.
    pub invalid_reason: Option<String>,
    /// Median time of a scalpel call, microseconds.
    pub step_us_median: f64,
    /// Longest scalpel call, microseconds.
    pub step_us_max: f64,
}

/// Plays `trajectory` (point samples) through `cutter`, lifting after each
/// stroke, calling `on_step` after every call. With `validate_each`, the mesh
/// is validated after every call (and that time is not counted in the step
/// timings).
pub fn replay(
    cutter: &mut dyn Cutter,
    trajectory: &Trajectory,
    validate_each: bool,
    mut on_step: impl FnMut(&dyn Cutter, &StepReport),
) -> ReplayStats {
    let start_triangles = cutter.mesh().face_count();
    let h = metrics::mean_edge_length(cutter.mesh());
    let mut times = Vec::new();
    let mut valid = true;
    let mut invalid_reason = None;
    let mut check = |c: &dyn Cutter, valid: &mut bool| {
        if validate_each
            && *valid
            && let Err(e) = c.mesh().validate()
        {
            *valid = false;
            invalid_reason = Some(e.to_string());
        }
    };
    for stroke in &trajectory.strokes {
        for s in stroke {
            let Sample::Point(p) = *s else { continue };
            let t0 = Instant::now();
            let r = cutter.move_scalpel(p);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            check(&*cutter, &mut valid);
            on_step(&*cutter, &r);
        }
        let t0 = Instant::now();
        let r = cutter.lift();
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        check(&*cutter, &mut valid);
        on_step(&*cutter, &r);
    }
    let q = metrics::quality(cutter.mesh());
    let hausdorff_over_h = cutter
        .incisions()
        .iter()
        .filter(|r| r.realized.len() >= 2 && r.scalpel.len() >= 2)
        .map(|r| {
            let a: Vec<_> = r.realized.clone();
            let b: Vec<_> = r.scalpel.clone();
            metrics::hausdorff_polylines(&a, &b) / h
        })
        .reduce(f64::max);
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    ReplayStats {
        start_triangles,
        end_triangles: q.triangles,
        min_angle_deg: q.min_angle_deg,
        max_angle_deg: q.max_angle_deg,
        hausdorff_over_h,
        steps: times.len(),
        valid,
        invalid_reason,
        step_us_median: sorted.get(sorted.len() / 2).copied().unwrap_or(0.0),
        step_us_max: sorted.last().copied().unwrap_or(0.0),
    }
}

impl ReplayStats {
    /// The stats as the fields of the replay JSON line (without braces), after
    /// the given leading fields.
    pub fn json_fields(&self) -> String {
        let opt = |x: Option<f64>| x.map_or("null".to_string(), |v| format!("{v:.4}"));
        format!(
            "\"start_triangles\": {}, \"end_triangles\": {}, \"min_angle_deg\": {:.3}, \"max_angle_deg\": {:.3}, \"hausdorff_over_h\": {}, \"steps\": {}, \"valid\": {}, \"step_us_median\": {:.2}, \"step_us_max\": {:.2}",
            self.start_triangles,
            self.end_triangles,
            self.min_angle_deg,
            self.max_angle_deg,
            opt(self.hausdorff_over_h),
            self.steps,
            self.valid,
            self.step_us_median,
            self.step_us_max
        )
    }
}
