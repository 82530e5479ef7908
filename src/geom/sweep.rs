//! Intersecting the sweep of a line scalpel with a mesh edge (§5.3,
//! Figure 5.15, Equation 5.1).
//!
//! The scalpel moves from the segment `ht` to `h′t′`, both ends at constant
//! velocity. In the paper's parameters, the blade at "time" `γ` runs from
//! `p = γh + (1 − γ)h′` to `q = γt + (1 − γ)t′` (so `γ = 1` is the old
//! position and `γ = 0` the new one), its point at `λ` is `λp + (1 − λ)q`, and
//! the edge's point at `μ` is `μa + (1 − μ)b`. A crossing solves
//!
//! ```text
//! λγ c + λ (h′ − t′) + γ (t − t′) + μ (b − a) = b − t′,    c = (h − t) − (h′ − t′)
//! ```
//!
//! a linear system `(c | A) x = b − t′` in `x = (λγ, λ, γ, μ)` (Equation 5.1).
//! With `A` invertible its solutions are `y + α k` with `k = (1, −A⁻¹c)` in the
//! kernel and `y = (0, A⁻¹(b − t′))`; requiring the first component to equal
//! the product of the next two gives a quadratic in `α`. Every root with
//! `λ, γ, μ ∈ [0, 1]` is a crossing.
//!
//! When `A` is singular (a blade end that does not move, a blade parallel to
//! the edge, …) the same crossings are found from the condition that the
//! blade's line at time `γ` meets the edge's line, a quadratic in `γ`, solved
//! directly. What has no finite answer is reported as a [`Degeneracy`].

use glam::DVec3;

/// A crossing of the scalpel's sweep with an edge, in the paper's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepHit {
    /// Along the blade: 1 at the head, 0 at the tail.
    pub lambda: f64,
    /// Along the move: 1 at the old position, 0 at the new one.
    pub gamma: f64,
    /// Along the edge: 1 at `a`, 0 at `b`.
    pub mu: f64,
    /// The crossing point.
    pub point: DVec3,
}

impl SweepHit {
    /// How far into the move the crossing happens, from 0 (old position) to 1
    /// (new position): `1 − γ`.
    pub fn time(&self) -> f64 {
        1.0 - self.gamma
    }
}

/// Why a sweep/edge configuration has no finite set of crossings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Degeneracy {
    /// The scalpel does not move (`h = h′`, `t = t′`): there is no sweep; test
    /// the blade against the edge as segments instead.
    ZeroLengthMove,
    /// The blade has zero length at some time during the move.
    ZeroLengthBlade,
    /// The edge has zero length.
    ZeroLengthEdge,
    /// The edge lies in the surface swept by the blade's line for the whole
    /// move (for example, the blade slides within the edge's plane): the
    /// crossings form a continuum.
    Coplanar,
}

/// The outcome of [`sweep_edge`].
#[derive(Clone, Debug, PartialEq)]
pub enum SweepOutcome {
    /// The crossings, in the order the moving blade meets them (increasing
    /// [`SweepHit::time`]); empty when the sweep misses the edge.
    Hits(Vec<SweepHit>),
    /// No finite answer; see the variant.
    Degenerate(Degeneracy),
}

impl SweepOutcome {
    /// The crossings, or none for a degenerate configuration.
    pub fn hits(&self) -> &[SweepHit] {
        match self {
            SweepOutcome::Hits(h) => h,
            SweepOutcome::Degenerate(_) => &[],
        }
    }
}

/// Relative tolerance on the parameters' range [0, 1] (crossings at an end of
/// the blade, the move or the edge count).
const RANGE_EPS: f64 = 1e-12;

/// The crossings of the sweep of blade `ht → h′t′` with edge `ab`
/// (Equation 5.1; see the [module docs](self)).
pub fn sweep_edge(h: DVec3, t: DVec3, h2: DVec3, t2: DVec3, a: DVec3, b: DVec3) -> SweepOutcome {
    let scale = [h, t, h2, t2, a, b]
        .iter()
        .map(|p| (*p - a).abs().max_element())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let tiny = 1e-12 * scale;
    if (b - a).length() <= tiny {
        return SweepOutcome::Degenerate(Degeneracy::ZeroLengthEdge);
    }
    if (h - h2).length() <= tiny && (t - t2).length() <= tiny {
        return SweepOutcome::Degenerate(Degeneracy::ZeroLengthMove);
    }
    let c = (h - t) - (h2 - t2);
    let d = h2 - t2;
    let e = t - t2;
    let f = b - a;
    let g = b - t2;
    // The blade's length at time γ is |d + γ c|; zero somewhere in [0, 1]?
    let cc = c.length_squared();
    let s = if cc > 0.0 {
        (-(d.dot(c)) / cc).clamp(0.0, 1.0)
    } else {
        0.0
    };
    if (d + c * s).length() <= tiny {
        return SweepOutcome::Degenerate(Degeneracy::ZeroLengthBlade);
    }
    let det = d.dot(e.cross(f));
    let conditioning = d.length() * e.length() * f.length();
    let mut hits = if conditioning > 0.0 && det.abs() > 1e-9 * conditioning {
        solve_by_kernel(d, e, f, c, g, det)
    } else {
        match solve_by_lines(h, t, h2, t2, a, b, tiny) {
            Some(h) => h,
            None => return SweepOutcome::Degenerate(Degeneracy::Coplanar),
        }
    };
    for hit in &mut hits {
        let pq = blade_point(h, t, h2, t2, hit.lambda, hit.gamma);
        hit.point = pq;
    }
    hits.retain(|x| in_range(x.lambda) && in_range(x.gamma) && in_range(x.mu));
    for x in &mut hits {
        x.lambda = x.lambda.clamp(0.0, 1.0);
        x.gamma = x.gamma.clamp(0.0, 1.0);
        x.mu = x.mu.clamp(0.0, 1.0);
    }
    hits.sort_by(|x, y| y.gamma.total_cmp(&x.gamma));
    hits.dedup_by(|x, y| (x.gamma - y.gamma).abs() < 1e-12 && (x.lambda - y.lambda).abs() < 1e-12);
    SweepOutcome::Hits(hits)
}

fn in_range(x: f64) -> bool {
    (-RANGE_EPS..=1.0 + RANGE_EPS).contains(&x)
}

/// The blade's point at `λ` at time `γ`.
pub fn blade_point(h: DVec3, t: DVec3, h2: DVec3, t2: DVec3, lambda: f64, gamma: f64) -> DVec3 {
    let p = h * gamma + h2 * (1.0 - gamma);
    let q = t * gamma + t2 * (1.0 - gamma);
    p * lambda + q * (1.0 - lambda)
}

/// Solves `A (λ, γ, μ) = g − α c` with `A = (d | e | f)` by Cramer's rule, then
/// the quadratic in `α = λγ` (the paper's route).
fn solve_by_kernel(d: DVec3, e: DVec3, f: DVec3, c: DVec3, g: DVec3, det: f64) -> Vec<SweepHit> {
    let solve = |r: DVec3| {
        DVec3::new(
            r.dot(e.cross(f)) / det,
            d.dot(r.cross(f)) / det,
            d.dot(e.cross(r)) / det,
        )
    };
    let y = solve(g); // particular solution (λ, γ, μ) for α = 0
    let k = solve(c); // (λ, γ, μ) = y − α k
    // α = λγ = (y0 − α k0)(y1 − α k1)
    let qa = k.x * k.y;
    let qb = -(y.x * k.y + y.y * k.x + 1.0);
    let qc = y.x * y.y;
    quadratic_roots(qa, qb, qc)
        .into_iter()
        .map(|alpha| SweepHit {
            lambda: y.x - alpha * k.x,
            gamma: y.y - alpha * k.y,
            mu: y.z - alpha * k.z,
            point: DVec3::ZERO,
        })
        .collect()
}

/// The crossings from the condition that the blade's line at time `γ` meets
/// the edge's line: `det(p(γ) − a, q(γ) − a, b − a) = 0`, a quadratic in `γ`.
/// `None` when it vanishes identically (coplanar throughout).
fn solve_by_lines(
    h: DVec3,
    t: DVec3,
    h2: DVec3,
    t2: DVec3,
    a: DVec3,
    b: DVec3,
    tiny: f64,
) -> Option<Vec<SweepHit>> {
    let f = b - a;
    // p(γ) − a = P0 + γ P1, q(γ) − a = Q0 + γ Q1.
    let (p0, p1) = (h2 - a, h - h2);
    let (q0, q1) = (t2 - a, t - t2);
    let trip = |u: DVec3, v: DVec3| u.dot(v.cross(f));
    let k0 = trip(p0, q0);
    let k1 = trip(p0, q1) + trip(p1, q0);
    let k2 = trip(p1, q1);
    let size = (p0.length() + p1.length()) * (q0.length() + q1.length()) * f.length();
    if k0.abs() <= 1e-12 * size && k1.abs() <= 1e-12 * size && k2.abs() <= 1e-12 * size {
        return None;
    }
    let mut hits = Vec::new();
    for gamma in quadratic_roots(k2, k1, k0) {
        if !in_range(gamma) {
            continue;
        }
        let p = h * gamma + h2 * (1.0 - gamma);
        let q = t * gamma + t2 * (1.0 - gamma);
        // The lines meet: solve q + λ (p − q) = b + μ (a − b) by least squares
        // on (λ, μ) (exact for meeting lines).
        let u = p - q;
        let w = a - b;
        let r = b - q;
        let (uu, uw, ww) = (u.dot(u), u.dot(w), w.dot(w));
        let (ur, wr) = (u.dot(r), w.dot(r));
        let den = uu * ww - uw * uw;
        if den.abs() <= 1e-12 * uu * ww {
            // Parallel lines at this time: the blade lies along the edge's line.
            if (u.cross(r)).length() <= tiny * u.length() {
                return None;
            }
            continue;
        }
        let lambda = (ur * ww - uw * wr) / den;
        let mu = (uw * ur - uu * wr) / den;
        hits.push(SweepHit {
            lambda,
            gamma,
            mu,
            point: DVec3::ZERO,
        });
    }
    Some(hits)
}

/// Real roots of `a x² + b x + c = 0` (degree dropping when `a` or `a, b`
/// vanish), computed stably.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return Vec::new();
    }
    if a.abs() <= 1e-14 * scale {
        if b.abs() <= 1e-14 * scale {
            return Vec::new();
        }
        return vec![-c / b];
    }
    let disc = b * b - 4.0 * a * c;
    // A slightly negative discriminant is a tangency lost to rounding.
    if disc < -1e-12 * (b * b).max((4.0 * a * c).abs()) {
        return Vec::new();
    }
    let sq = disc.max(0.0).sqrt();
    let sign = if b >= 0.0 { 1.0 } else { -1.0 };
    let q = -0.5 * (b + sign * sq);
    let mut roots = Vec::with_capacity(2);
    if q != 0.0 {
        roots.push(q / a);
        roots.push(c / q);
    } else {
        roots.push(0.0);
    }
    roots
}
