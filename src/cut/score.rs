//! How closely a cut follows a **planned incision**: the figures a training
//! game scores a trainee's attempt with. This goes beyond the paper, which
//! measures the realized incision against the scalpel's own path (the
//! Hausdorff distance of Figure 5.16's caption); here the reference is a line
//! drawn on the skin before the cut.
//!
//! The plan is a polyline with a **tolerance** `w`: the band of points within
//! `w` of it is where the incision should run. Both the plan and each
//! realized incision (entry, split points, exit: [`IncisionRecord::realized`])
//! are measured by sampling them into pieces no longer than `w / 4`, each
//! piece standing for its length at its midpoint:
//!
//! - **coverage** = (length of the plan that pieces of incision within `w`
//!   of it cover, each piece projected onto the plan: the stretch between
//!   the closest points of the plan to its two ends) / (length of the
//!   plan), in `[0, 1]`. An incision along the first half of the plan
//!   covers a half; one that crosses the plan covers about nothing;
//! - **largest distance** = the greatest distance from a point of an
//!   incision to the plan; **mean distance** = that distance averaged over
//!   the incisions' length;
//! - **outside length** = the length of incision farther than `w` from the
//!   plan (cut where no cut was planned);
//! - **incision length** = the total length of the incisions.
//!
//! [`IncisionRecord::realized`]: super::IncisionRecord::realized

use crate::geom::point_segment_distance;
use crate::mesh::metrics::point_polyline_distance;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How a cut fits a planned incision (see the [module docs](self) for each
/// figure's formula). Distances and lengths are in the plan's units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanFit {
    /// The fraction of the plan's length within the tolerance of an
    /// incision, in `[0, 1]`.
    pub coverage: f64,
    /// The greatest distance from an incision to the plan (0 with no
    /// incision).
    pub max_distance: f64,
    /// The distance from the incisions to the plan, averaged over their
    /// length (0 with no incision).
    pub mean_distance: f64,
    /// The length of incision farther than the tolerance from the plan.
    pub outside_length: f64,
    /// The total length of the incisions.
    pub incision_length: f64,
}

/// Pieces of `line` no longer than `step`: each piece's two ends.
fn pieces(line: &[DVec3], step: f64) -> impl Iterator<Item = (DVec3, DVec3)> + '_ {
    line.windows(2).flat_map(move |w| {
        let (a, b) = (w[0], w[1]);
        let n = ((a.distance(b) / step).ceil() as usize).clamp(1, 1 << 16);
        (0..n).map(move |k| {
            (
                a.lerp(b, k as f64 / n as f64),
                a.lerp(b, (k + 1) as f64 / n as f64),
            )
        })
    })
}

/// The arc length along `line` of its closest point to `p`.
fn arc_length_of_closest(p: DVec3, line: &[DVec3]) -> f64 {
    let (mut best, mut at, mut run) = (f64::INFINITY, 0.0, 0.0);
    for w in line.windows(2) {
        let (d, t) = point_segment_distance(p, w[0], w[1]);
        let len = w[0].distance(w[1]);
        if d < best {
            best = d;
            at = run + t * len;
        }
        run += len;
    }
    at
}

/// How the incisions `realized` fit the planned incision `plan` with
/// tolerance `tolerance` (> 0). A plan of fewer than two points, or of no
/// length, has coverage 0.
pub fn fit_to_plan(plan: &[DVec3], tolerance: f64, realized: &[&[DVec3]]) -> PlanFit {
    let step = (tolerance / 4.0).max(f64::MIN_POSITIVE);
    let plan_length: f64 = plan.windows(2).map(|w| w[0].distance(w[1])).sum();
    let mut fit = PlanFit::default();
    if plan.is_empty() {
        return fit;
    }
    let mut covered: Vec<(f64, f64)> = Vec::new();
    let mut weighted = 0.0;
    for r in realized {
        for (a, b) in pieces(r, step) {
            let len = a.distance(b);
            let d = point_polyline_distance(a.lerp(b, 0.5), plan);
            fit.incision_length += len;
            weighted += d * len;
            fit.max_distance = fit.max_distance.max(d);
            if d > tolerance {
                fit.outside_length += len;
            } else if plan_length > 0.0 {
                let (s, t) = (
                    arc_length_of_closest(a, plan),
                    arc_length_of_closest(b, plan),
                );
                covered.push((s.min(t), s.max(t)));
            }
        }
        // The ends themselves (an entry or exit point beside the plan).
        for &p in r.first().into_iter().chain(r.last()) {
            fit.max_distance = fit.max_distance.max(point_polyline_distance(p, plan));
        }
    }
    if fit.incision_length > 0.0 {
        fit.mean_distance = weighted / fit.incision_length;
    }
    // The union of the covered stretches of the plan.
    covered.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut union, mut reach) = (0.0, f64::NEG_INFINITY);
    for (s, t) in covered {
        if t > reach {
            union += t - s.max(reach);
            reach = t;
        }
    }
    if plan_length > 0.0 {
        fit.coverage = (union / plan_length).clamp(0.0, 1.0);
    }
    fit
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(y: f64, x0: f64, x1: f64) -> Vec<DVec3> {
        vec![DVec3::new(x0, y, 0.0), DVec3::new(x1, y, 0.0)]
    }

    #[test]
    fn an_incision_on_the_plan_covers_it_and_lies_at_distance_zero() {
        let plan = line(0.0, 0.0, 4.0);
        let cut = line(0.0, -1.0, 5.0);
        let fit = fit_to_plan(&plan, 0.25, &[&cut]);
        assert_eq!(fit.coverage, 1.0);
        assert_eq!(fit.max_distance, 1.0, "the overcut beyond the ends");
        assert!((fit.outside_length - 1.5).abs() < 0.07, "{fit:?}");
        assert!((fit.incision_length - 6.0).abs() < 1e-9);
    }

    #[test]
    fn half_an_incision_covers_half_and_one_beside_covers_nothing() {
        let plan = line(0.0, 0.0, 4.0);
        let half = line(0.1, 0.0, 2.0);
        let fit = fit_to_plan(&plan, 0.25, &[&half]);
        assert!((fit.coverage - 0.5).abs() < 1e-9, "{fit:?}");
        assert!((fit.max_distance - 0.1).abs() < 1e-9);
        assert_eq!(fit.outside_length, 0.0);
        let across = vec![DVec3::new(2.0, -1.0, 0.0), DVec3::new(2.0, 1.0, 0.0)];
        let fit = fit_to_plan(&plan, 0.25, &[&across]);
        assert!(fit.coverage < 0.01, "a crossing covers nothing: {fit:?}");
        let both = fit_to_plan(&plan, 0.25, &[&half, &line(0.0, 1.0, 3.0)]);
        assert!(
            (both.coverage - 0.75).abs() < 1e-9,
            "overlaps count once: {both:?}"
        );
        let beside = line(1.0, 0.0, 4.0);
        let fit = fit_to_plan(&plan, 0.25, &[&beside]);
        assert_eq!(fit.coverage, 0.0);
        assert!((fit.mean_distance - 1.0).abs() < 1e-9);
        assert!((fit.outside_length - 4.0).abs() < 1e-9);
    }

    #[test]
    fn no_incision_covers_nothing_and_a_pointlike_plan_is_not_covered() {
        let plan = line(0.0, 0.0, 4.0);
        assert_eq!(fit_to_plan(&plan, 0.25, &[]), PlanFit::default());
        let dot = vec![DVec3::ZERO];
        assert_eq!(fit_to_plan(&dot, 0.25, &[&plan]).coverage, 0.0);
    }
}
