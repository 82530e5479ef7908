//! The sweep solve of Equation 5.1 against brute force, on 100,000 planted
//! crossings and 100,000 random configurations, and its degenerate cases.

use bevy_incision::geom::closest_points_segments;
use bevy_incision::geom::sweep::{Degeneracy, SweepOutcome, blade_point, sweep_edge};
use bevy_incision::mesh::generate::SplitMix64;
use glam::DVec3;

fn rand3(rng: &mut SplitMix64) -> DVec3 {
    DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 2.0 - 1.0
}

fn unit(rng: &mut SplitMix64) -> DVec3 {
    loop {
        let v = rand3(rng);
        if v.length() > 0.2 && v.length() <= 1.0 {
            return v.normalize();
        }
    }
}

/// Every reported crossing really is one: the blade point equals the edge point.
fn assert_sound(out: &SweepOutcome, cfg: [DVec3; 6]) {
    let [h, t, h2, t2, a, b] = cfg;
    for hit in out.hits() {
        let on_blade = blade_point(h, t, h2, t2, hit.lambda, hit.gamma);
        let on_edge = a * hit.mu + b * (1.0 - hit.mu);
        assert!(
            (on_blade - on_edge).length() < 1e-7,
            "residual {} at {hit:?} for {cfg:?}",
            (on_blade - on_edge).length()
        );
        assert!(
            (0.0..=1.0).contains(&hit.lambda)
                && (0.0..=1.0).contains(&hit.gamma)
                && (0.0..=1.0).contains(&hit.mu)
        );
    }
}

#[test]
fn planted_crossings_are_found() {
    let mut rng = SplitMix64(42);
    let (mut checked, mut skipped) = (0, 0);
    for _ in 0..100_000 {
        let (h, t, h2, t2) = (
            rand3(&mut rng),
            rand3(&mut rng),
            rand3(&mut rng),
            rand3(&mut rng),
        );
        let (lambda, gamma, mu) = (
            0.02 + 0.96 * rng.next_f64(),
            0.02 + 0.96 * rng.next_f64(),
            0.02 + 0.96 * rng.next_f64(),
        );
        let x = blade_point(h, t, h2, t2, lambda, gamma);
        let u = unit(&mut rng);
        let len = 0.1 + 1.9 * rng.next_f64();
        let a = x + u * (1.0 - mu) * len;
        let b = x - u * mu * len;
        // Skip ill-conditioned crossings, where the parameters are sensitive:
        // the edge nearly along the blade, or nearly tangent to the sweep.
        let blade = (blade_point(h, t, h2, t2, 1.0, gamma) - blade_point(h, t, h2, t2, 0.0, gamma))
            .normalize();
        let velocity =
            blade_point(h, t, h2, t2, lambda, 0.0) - blade_point(h, t, h2, t2, lambda, 1.0);
        let normal = blade.cross(velocity).normalize_or_zero();
        if blade.cross(u).length() < 0.05 || normal.dot(u).abs() < 0.05 || velocity.length() < 0.05
        {
            skipped += 1;
            continue;
        }
        checked += 1;
        let out = sweep_edge(h, t, h2, t2, a, b);
        let cfg = [h, t, h2, t2, a, b];
        assert_sound(&out, cfg);
        let found = out.hits().iter().any(|hit| {
            (hit.lambda - lambda).abs() < 1e-6
                && (hit.gamma - gamma).abs() < 1e-6
                && (hit.mu - mu).abs() < 1e-6
        });
        assert!(
            found,
            "planted ({lambda}, {gamma}, {mu}) not found in {out:?} for {cfg:?}"
        );
    }
    assert!(checked >= 90_000, "{checked} checked, {skipped} skipped");
}

#[test]
fn random_configurations_agree_with_a_brute_force_search() {
    let mut rng = SplitMix64(7);
    let (mut hits, mut certified_misses) = (0, 0);
    for _ in 0..100_000 {
        let cfg = [0; 6].map(|_| rand3(&mut rng));
        let [h, t, h2, t2, a, b] = cfg;
        let out = sweep_edge(h, t, h2, t2, a, b);
        assert!(matches!(out, SweepOutcome::Hits(_)), "{out:?}");
        assert_sound(&out, cfg);
        hits += out.hits().len();
        // Brute force: sample the move; if the blade stays farther from the
        // edge than it can travel between samples, there is no crossing.
        let n = 400;
        let speed = (h - h2).length().max((t - t2).length());
        let min_gap = (0..=n)
            .map(|i| {
                let g = i as f64 / n as f64;
                let p = h * g + h2 * (1.0 - g);
                let q = t * g + t2 * (1.0 - g);
                closest_points_segments(p, q, a, b).distance
            })
            .fold(f64::INFINITY, f64::min);
        if min_gap > speed / n as f64 {
            certified_misses += 1;
            assert!(
                out.hits().is_empty(),
                "a crossing where brute force proves none: {out:?} {cfg:?}"
            );
        } else if min_gap < 1e-3 * speed / n as f64 {
            assert!(
                !out.hits().is_empty(),
                "brute force touches the edge but no crossing found: {cfg:?}"
            );
        }
    }
    assert!(
        hits > 10_000 && certified_misses > 10_000,
        "{hits} hits, {certified_misses} certified misses"
    );
}

#[test]
fn degenerate_configurations_say_so() {
    let (h, t) = (DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, -1.0));
    let (a, b) = (DVec3::new(1.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 0.0));
    assert_eq!(
        sweep_edge(h, t, h, t, a, b),
        SweepOutcome::Degenerate(Degeneracy::ZeroLengthMove)
    );
    assert_eq!(
        sweep_edge(h, t, h + DVec3::X, t + DVec3::X, a, a),
        SweepOutcome::Degenerate(Degeneracy::ZeroLengthEdge)
    );
    assert_eq!(
        sweep_edge(h, h, h + DVec3::X, h + DVec3::X, a, b),
        SweepOutcome::Degenerate(Degeneracy::ZeroLengthBlade)
    );
    // Blade, move and edge all in the plane y = 0: a continuum of crossings.
    let (a, b) = (DVec3::new(1.0, 0.0, -0.5), DVec3::new(1.0, 0.0, 0.5));
    assert_eq!(
        sweep_edge(h, t, h + DVec3::X * 2.0, t + DVec3::X * 2.0, a, b),
        SweepOutcome::Degenerate(Degeneracy::Coplanar)
    );
}

#[test]
fn a_vertical_blade_dragged_across_an_edge_meets_it_once_midway() {
    let (h, t) = (DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, -1.0));
    let (h2, t2) = (h + DVec3::X * 2.0, t + DVec3::X * 2.0);
    let (a, b) = (DVec3::new(1.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 0.0));
    let out = sweep_edge(h, t, h2, t2, a, b);
    let hits = out.hits();
    assert_eq!(hits.len(), 1, "{out:?}");
    assert!((hits[0].time() - 0.5).abs() < 1e-12);
    assert!((hits[0].lambda - 0.5).abs() < 1e-12 && (hits[0].mu - 0.5).abs() < 1e-12);
    assert!((hits[0].point - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
}

#[test]
fn a_blade_parallel_to_the_edge_and_a_resting_tail_are_solved() {
    // The blade along y, the edge along y too: it crosses when the blade's
    // line passes through the edge's line, over the edge.
    let (h, t) = (DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, -1.0, 0.0));
    let (a, b) = (DVec3::new(1.0, 0.5, 0.0), DVec3::new(1.0, -0.5, 0.0));
    let out = sweep_edge(h, t, h + DVec3::X * 2.0, t + DVec3::X * 2.0, a, b);
    // The blade's line contains the edge at time 1/2: a continuum of (λ, μ).
    assert_eq!(out, SweepOutcome::Degenerate(Degeneracy::Coplanar));
    // A blade turning about its resting tail (t = t′) across an edge.
    let t = DVec3::new(0.0, 0.0, -1.0);
    let (h, h2) = (DVec3::new(-1.0, 0.0, 1.0), DVec3::new(1.0, 0.0, 1.0));
    let (a, b) = (DVec3::new(0.0, -1.0, 0.5), DVec3::new(0.0, 1.0, 0.5));
    let out = sweep_edge(h, t, h2, t, a, b);
    assert_sound(&out, [h, t, h2, t, a, b]);
    assert_eq!(out.hits().len(), 1, "{out:?}");
    assert!((out.hits()[0].point - DVec3::new(0.0, 0.0, 0.5)).length() < 1e-12);
}

#[test]
fn a_near_tangent_sweep_is_answered_consistently() {
    // A blade end grazing an edge: the tip passes within 1e-9 of it, or just
    // touches it; either way every reported crossing is a real one.
    for off in [-1e-9, 0.0, 1e-9] {
        let (h, t) = (DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, off));
        let (h2, t2) = (h + DVec3::X * 2.0, t + DVec3::X * 2.0);
        let (a, b) = (DVec3::new(1.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 0.0));
        let out = sweep_edge(h, t, h2, t2, a, b);
        assert_sound(&out, [h, t, h2, t2, a, b]);
        assert_eq!(out.hits().is_empty(), off > 0.0, "{off}: {out:?}");
    }
}
