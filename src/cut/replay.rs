//! Playing a [`Trajectory`] through a cutter and measuring the result: the
//! figures the `replay` and `paper_figures` examples print.

use super::trajectory::{Sample, Step, Trajectory};
use super::{Blade, BladeCutter, Cutter, IncisionRecord, ScalpelId, StepReport};
use crate::mesh::SurfaceMesh;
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
    /// How far the cut mesh strays from the mesh before cutting
    /// ([`metrics::max_surface_deviation`]), over h̄. Zero in the plane; on a
    /// curved surface flips change the shape, and this says by how much.
    pub max_surface_deviation_over_h: f64,
    /// Scalpel calls made (moves and lifts).
    pub steps: usize,
    /// How many incisions the run made (every scalpel's, each entry or
    /// start of an incision counted once).
    pub incisions: usize,
    /// Whether `validate()` held after every step (checked only when asked).
    pub valid: bool,
    /// The smallest and largest angle, degrees, of the triangles the cut
    /// created or changed ([`metrics::changed_angles_deg`]; `None` when it
    /// changed none): the cut's own quality, which the whole mesh's figures
    /// hide behind the untouched triangles.
    pub cut_angles_deg: Option<(f64, f64)>,
    /// [`ReplayStats::cut_angles_deg`] of the triangles farther than h̄/6 (the
    /// default `eps_entry`) from every incision's ends (its first and last
    /// realized points: entry, and exit or where it was lifted), and of those
    /// nearer ([`metrics::changed_angles_near_deg`]).
    pub cut_angles_away_deg: Option<(f64, f64)>,
    /// See [`ReplayStats::cut_angles_away_deg`].
    pub cut_angles_near_ends_deg: Option<(f64, f64)>,
    /// The first validation error, if any.
    pub invalid_reason: Option<String>,
    /// Median time of a scalpel call, microseconds.
    pub step_us_median: f64,
    /// Longest scalpel call, microseconds.
    pub step_us_max: f64,
    /// [`ReplayStats::hausdorff_over_h`] over the *local* h at each point
    /// ([`metrics::LocalScale`], issue 28 item 4) instead of h̄.
    pub hausdorff_over_local_h: Option<f64>,
    /// How far the cut falls short of the path (issue 28, item 2): the
    /// largest distance, over local h, from a point where the scalpel was in
    /// the mesh (a point sample inside it, a blade's crossing of it) to the
    /// nearest incision. `None` if the scalpel never was in the mesh,
    /// infinite if it was and nothing was cut.
    pub uncut_path_over_local_h: Option<f64>,
    /// With validation on: how many calls left a triangle they made or
    /// changed outside issue 28's per-step bound
    /// ([`metrics::first_quality_breach`], 5° to 170°, or the mesh's own
    /// extremes where they are worse), and the first of them (the call's
    /// number and the triangle).
    pub step_breaches: usize,
    /// See [`ReplayStats::step_breaches`].
    pub first_step_breach: Option<(usize, metrics::QualityBreach)>,
}

/// Plays `trajectory` (point samples) through `cutter`, lifting after each
/// stroke, calling `on_step` after every call. With `validate_each`, the mesh
/// is validated after every call (and that time is not counted in the step
/// timings). Several scalpels move frame by frame ([`Trajectory::frames`]),
/// scalpel `i` as [`ScalpelId`]`(i)`; a cutter that follows one scalpel
/// ([`Cutter::several_scalpels`] is false) is given the first scalpel's
/// steps only.
pub fn replay(
    cutter: &mut dyn Cutter,
    trajectory: &Trajectory,
    validate_each: bool,
    mut on_step: impl FnMut(&dyn Cutter, &StepReport),
) -> ReplayStats {
    let original = cutter.mesh().clone();
    let several = cutter.several_scalpels();
    let (times, check) = play(
        cutter,
        trajectory,
        several,
        validate_each,
        |c| c.mesh(),
        |c| c.take_mirror_changes(),
        |c, id, step| match step {
            Step::Move(Sample::Point(p)) => Some(c.move_scalpel_of(id, p)),
            Step::Move(Sample::Segment { .. }) => None,
            Step::Lift => Some(c.lift_scalpel(id)),
        },
        |c, r| on_step(c, r),
    );
    stats(
        &original,
        cutter.mesh(),
        cutter.incisions(),
        times,
        check,
        trajectory,
    )
}

/// Plays `trajectory` (segment samples: blades) through a line-scalpel
/// cutter, as [`replay`] does for point samples. Several scalpels move frame
/// by frame ([`Trajectory::frames`]), scalpel `i` as [`ScalpelId`]`(i)`; a
/// cutter that follows one scalpel ([`BladeCutter::several_scalpels`] is
/// false) is given the first scalpel's steps only.
pub fn replay_blade(
    cutter: &mut dyn BladeCutter,
    trajectory: &Trajectory,
    validate_each: bool,
    mut on_step: impl FnMut(&dyn BladeCutter, &StepReport),
) -> ReplayStats {
    let original = cutter.mesh().clone();
    let several = cutter.several_scalpels();
    let (times, check) = play(
        cutter,
        trajectory,
        several,
        validate_each,
        |c| c.mesh(),
        |c| c.take_mirror_changes(),
        |c, id, step| match step {
            Step::Move(Sample::Segment { head, tail }) => {
                Some(c.move_blade_of(id, Blade::new(head, tail)))
            }
            Step::Move(Sample::Point(_)) => None,
            Step::Lift => Some(c.lift_scalpel(id)),
        },
        |c, r| on_step(c, r),
    );
    stats(
        &original,
        cutter.mesh(),
        cutter.incisions(),
        times,
        check,
        trajectory,
    )
}

/// Plays the frames of `trajectory` through `cutter` (`step` makes one call
/// of one scalpel, `None` for a sample of the other kind), timing each call
/// and, when asked, validating the mesh after it and checking the triangles
/// it changed (`changed` takes them from the cutter's change log); with
/// `several` false, only the first scalpel's steps.
#[allow(clippy::too_many_arguments)]
fn play<C: ?Sized>(
    cutter: &mut C,
    trajectory: &Trajectory,
    several: bool,
    validate_each: bool,
    mesh: impl Fn(&C) -> &SurfaceMesh,
    mut changed: impl FnMut(&mut C) -> Vec<crate::mesh::FaceId>,
    mut step: impl FnMut(&mut C, ScalpelId, Step) -> Option<StepReport>,
    mut on_step: impl FnMut(&C, &StepReport),
) -> (Vec<f64>, Checker) {
    let mut times = Vec::new();
    let mut check = Checker::new(validate_each);
    if validate_each {
        let own = metrics::quality(mesh(cutter));
        check.bound = (
            own.min_angle_deg.min(metrics::STEP_MIN_ANGLE_DEG),
            own.max_angle_deg.max(metrics::STEP_MAX_ANGLE_DEG),
        );
        changed(cutter);
    }
    for frame in trajectory.frames() {
        for (i, s) in frame {
            if i > 0 && !several {
                continue;
            }
            let t0 = Instant::now();
            let Some(r) = step(cutter, ScalpelId(i as u64), s) else {
                continue;
            };
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            check.mesh(mesh(cutter));
            if validate_each {
                let faces = changed(cutter);
                let breach = metrics::first_quality_breach(
                    mesh(cutter),
                    faces,
                    check.bound.0,
                    check.bound.1,
                );
                if let Some(b) = breach {
                    check.breaches += 1;
                    check.first_breach.get_or_insert((times.len() - 1, b));
                }
            }
            on_step(cutter, &r);
        }
    }
    (times, check)
}

struct Checker {
    on: bool,
    valid: bool,
    reason: Option<String>,
    /// The per-step bound (smallest, largest angle) and the calls that broke it.
    bound: (f64, f64),
    breaches: usize,
    first_breach: Option<(usize, metrics::QualityBreach)>,
}

impl Checker {
    fn new(on: bool) -> Self {
        Self {
            on,
            valid: true,
            reason: None,
            bound: (0.0, 180.0),
            breaches: 0,
            first_breach: None,
        }
    }

    fn mesh(&mut self, mesh: &SurfaceMesh) {
        if self.on
            && self.valid
            && let Err(e) = mesh.validate()
        {
            self.valid = false;
            self.reason = Some(e.to_string());
        }
    }
}

fn stats(
    original: &SurfaceMesh,
    mesh: &SurfaceMesh,
    incisions: &[IncisionRecord],
    times: Vec<f64>,
    check: Checker,
    trajectory: &Trajectory,
) -> ReplayStats {
    let h = metrics::mean_edge_length(original);
    let local = metrics::LocalScale::new(original);
    let hausdorff_over_local_h = incisions
        .iter()
        .filter(|r| r.realized.len() >= 2 && r.scalpel.len() >= 2)
        .map(|r| {
            local
                .directed_over_local_h(&r.realized, std::slice::from_ref(&r.scalpel))
                .max(local.directed_over_local_h(&r.scalpel, std::slice::from_ref(&r.realized)))
        })
        .reduce(f64::max);
    let cut: Vec<Vec<glam::DVec3>> = incisions.iter().map(|r| r.realized.clone()).collect();
    let mut inside: Vec<glam::DVec3> = Vec::new();
    for stroke in trajectory.scalpels().flatten() {
        let mut last: Option<glam::DVec3> = None;
        for s in stroke {
            match *s {
                Sample::Point(p) => {
                    let p = p.extend(0.0);
                    let on = local.nearest_face(p).is_some_and(|(_, d)| d <= 1e-9 * h);
                    // Between two samples inside, three more points.
                    if on && let Some(q) = last {
                        inside.extend((1..4).map(|i| q.lerp(p, i as f64 / 4.0)));
                    }
                    if on {
                        inside.push(p);
                    }
                    last = on.then_some(p);
                }
                Sample::Segment { head, tail } => inside.extend(local.crossings(head, tail)),
            }
        }
    }
    let uncut_path_over_local_h = (!inside.is_empty()).then(|| {
        if cut.is_empty() {
            f64::INFINITY
        } else {
            inside
                .iter()
                .map(|&p| local.directed_over_local_h(&[p], &cut))
                .fold(0.0, f64::max)
        }
    });
    let q = metrics::quality(mesh);
    let hausdorff_over_h = incisions
        .iter()
        .filter(|r| r.realized.len() >= 2 && r.scalpel.len() >= 2)
        .map(|r| metrics::hausdorff_polylines(&r.realized, &r.scalpel) / h)
        .reduce(f64::max);
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let ends: Vec<glam::DVec3> = incisions
        .iter()
        .flat_map(|r| r.realized.first().into_iter().chain(r.realized.last()))
        .copied()
        .collect();
    let [away, near] = metrics::changed_angles_near_deg(
        original,
        mesh,
        &ends,
        super::CutParams::default().eps_entry * h,
    );
    ReplayStats {
        cut_angles_away_deg: away,
        cut_angles_near_ends_deg: near,
        start_triangles: original.face_count(),
        end_triangles: q.triangles,
        min_angle_deg: q.min_angle_deg,
        max_angle_deg: q.max_angle_deg,
        hausdorff_over_h,
        max_surface_deviation_over_h: metrics::max_surface_deviation(original, mesh) / h,
        steps: times.len(),
        incisions: incisions.len(),
        valid: check.valid,
        cut_angles_deg: metrics::changed_angles_deg(original, mesh),
        invalid_reason: check.reason,
        step_us_median: sorted.get(sorted.len() / 2).copied().unwrap_or(0.0),
        step_us_max: sorted.last().copied().unwrap_or(0.0),
        hausdorff_over_local_h,
        uncut_path_over_local_h,
        step_breaches: check.breaches,
        first_step_breach: check.first_breach,
    }
}

impl ReplayStats {
    /// The stats as the fields of the replay JSON line (without braces), after
    /// the given leading fields.
    pub fn json_fields(&self) -> String {
        let opt = |x: Option<f64>| x.map_or("null".to_string(), |v| format!("{v:.4}"));
        let angle = |x: Option<f64>| x.map_or("null".to_string(), |v| format!("{v:.3}"));
        format!(
            "\"start_triangles\": {}, \"end_triangles\": {}, \"min_angle_deg\": {:.3}, \"max_angle_deg\": {:.3}, \"hausdorff_over_h\": {}, \"max_surface_deviation_over_h\": {:.4}, \"incisions\": {}, \"steps\": {}, \"valid\": {}, \"cut_min_angle_deg\": {}, \"cut_max_angle_deg\": {}, \"cut_min_angle_away_deg\": {}, \"cut_max_angle_away_deg\": {}, \"cut_min_angle_near_ends_deg\": {}, \"step_us_median\": {:.2}, \"step_us_max\": {:.2}, \"hausdorff_over_local_h\": {}, \"uncut_path_over_local_h\": {}, \"step_breaches\": {}, \"first_step_breach\": {}",
            self.start_triangles,
            self.end_triangles,
            self.min_angle_deg,
            self.max_angle_deg,
            opt(self.hausdorff_over_h),
            self.max_surface_deviation_over_h,
            self.incisions,
            self.steps,
            self.valid,
            angle(self.cut_angles_deg.map(|a| a.0)),
            angle(self.cut_angles_deg.map(|a| a.1)),
            angle(self.cut_angles_away_deg.map(|a| a.0)),
            angle(self.cut_angles_away_deg.map(|a| a.1)),
            angle(self.cut_angles_near_ends_deg.map(|a| a.0)),
            self.step_us_median,
            self.step_us_max,
            opt(self.hausdorff_over_local_h),
            // No incision at all where the scalpel was in the mesh: 1e9.
            opt(self.uncut_path_over_local_h.map(|x| x.min(1e9))),
            self.step_breaches,
            self.first_step_breach
                .as_ref()
                .map_or("null".to_string(), |(k, b)| format!(
                    "{{\"call\": {k}, \"min_angle_deg\": {:.3}, \"max_angle_deg\": {:.3}}}",
                    b.min_angle_deg, b.max_angle_deg
                )),
        )
    }
}
