//! `body:N`, a closed character-like mesh (see [`body`]): how it is built.
//!
//! Every part is a tube of rings; consecutive rings are joined by a zipper
//! that walks both by angle about the part's axis, so rings of different
//! counts join too, and every tube end is closed by a cap of shrinking rings
//! and a fan. Units are metres: the body stands 1.8 high with its feet at
//! z ≈ 0, facing +y.

use super::build;
use crate::mesh::{SurfaceMesh, TriangleSoup};
use glam::{DVec2, DVec3};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// A part's axis and frame: `origin` on the axis, `d` along it, `u` and
/// `v = d × u` across it (angles run counter-clockwise about `d`, from `u`).
#[derive(Clone, Copy)]
struct Frame {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
    d: DVec3,
}

impl Frame {
    fn new(origin: DVec3, d: DVec3, u_hint: DVec3) -> Self {
        let d = d.normalize();
        let u = (u_hint - d * u_hint.dot(d)).normalize();
        Self {
            origin,
            u,
            v: d.cross(u),
            d,
        }
    }

    fn point(&self, along: f64, a: f64, b: f64, angle: f64) -> DVec3 {
        self.origin + self.d * along + self.u * (a * angle.cos()) + self.v * (b * angle.sin())
    }

    fn angle(&self, p: DVec3) -> f64 {
        let q = p - self.origin;
        q.dot(self.v).atan2(q.dot(self.u))
    }
}

/// A keypoint of a part's profile: distance along the axis and the two
/// semi-axes of its section.
type Key = (f64, f64, f64);

/// The section at `s` along a profile, eased between keypoints.
fn section(keys: &[Key], s: f64) -> (f64, f64) {
    let i = keys.iter().rposition(|k| k.0 <= s).unwrap_or(0);
    let (k0, k1) = (keys[i], keys[(i + 1).min(keys.len() - 1)]);
    if k1.0 <= k0.0 {
        return (k0.1, k0.2);
    }
    let t = ((s - k0.0) / (k1.0 - k0.0)).clamp(0.0, 1.0);
    let t = t * t * (3.0 - 2.0 * t);
    (k0.1 + (k1.1 - k0.1) * t, k0.2 + (k1.2 - k0.2) * t)
}

/// An ellipse's perimeter (Ramanujan).
fn perimeter(a: f64, b: f64) -> f64 {
    let h = ((a - b) / (a + b)).powi(2);
    PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
}

/// Stations along a profile from its first keypoint to its last, one every
/// section perimeter / `count` of arc length (over the surface, not the
/// axis), so that each ring's triangles are about as long as they are wide.
fn stations(keys: &[Key], count: usize) -> Vec<f64> {
    let (s0, s1) = (keys[0].0, keys[keys.len() - 1].0);
    let steps = 4000;
    let mut out = vec![s0];
    let (mut arc, mut last_r) = (0.0, {
        let (a, b) = section(keys, s0);
        (a + b) / 2.0
    });
    for k in 1..=steps {
        let s = s0 + (s1 - s0) * k as f64 / steps as f64;
        let (a, b) = section(keys, s);
        let r = (a + b) / 2.0;
        arc += ((s1 - s0) / steps as f64).hypot(r - last_r);
        last_r = r;
        if arc >= perimeter(a, b) / count as f64 {
            out.push(s);
            arc = 0.0;
        }
    }
    // The last station is the profile's end, not a sliver before it.
    let (a, b) = section(keys, s1);
    if out.len() > 1 && arc < 0.5 * perimeter(a, b) / count as f64 {
        out.pop();
    }
    if out.last() != Some(&s1) {
        out.push(s1);
    }
    out
}

struct Builder {
    positions: Vec<DVec3>,
    /// Triangles with the chart they belong to.
    triangles: Vec<([u32; 3], usize)>,
    charts: Vec<Frame>,
}

impl Builder {
    fn vertex(&mut self, p: DVec3) -> u32 {
        self.positions.push(p);
        (self.positions.len() - 1) as u32
    }

    fn ring(
        &mut self,
        frame: &Frame,
        along: f64,
        a: f64,
        b: f64,
        count: usize,
        phase: f64,
    ) -> Vec<u32> {
        (0..count)
            .map(|i| {
                let angle = phase + TAU * i as f64 / count as f64;
                let p = frame.point(along, a, b, angle);
                self.vertex(p)
            })
            .collect()
    }

    /// Joins ring `a` to ring `b`, the next along `frame.d`, both given in any
    /// cyclic order: each is turned counter-clockwise about the axis and
    /// walked by angle, one triangle per step (Figure: a zipper).
    fn zip(&mut self, a: &[u32], b: &[u32], frame: &Frame, chart: usize) {
        let a = self.counter_clockwise(a, frame);
        let b = self.counter_clockwise(b, frame);
        // Angles about the axis, from `first` (the first vertex's, unwrapped)
        // increasing round the ring, and the first again one turn on.
        let unwrap = |ids: &[u32], first: f64| -> Vec<f64> {
            let mut out = vec![first];
            for &i in &ids[1..] {
                let prev = out[out.len() - 1];
                let t = frame.angle(self.positions[i as usize]);
                out.push(t + TAU * ((prev - t) / TAU).ceil().max(0.0));
            }
            out.push(first + TAU);
            out
        };
        let angle_near = |i: u32, near: f64| {
            let t = frame.angle(self.positions[i as usize]);
            near + (t - near + PI).rem_euclid(TAU) - PI
        };
        // Start `b` at its vertex nearest in angle to `a`'s first.
        let a0 = frame.angle(self.positions[a[0] as usize]);
        let off = (0..b.len())
            .min_by(|&i, &j| {
                (angle_near(b[i], a0) - a0)
                    .abs()
                    .total_cmp(&(angle_near(b[j], a0) - a0).abs())
            })
            .unwrap_or(0);
        let b: Vec<u32> = (0..b.len()).map(|k| b[(k + off) % b.len()]).collect();
        let ta = unwrap(&a, a0);
        let tb = unwrap(&b, angle_near(b[0], a0));
        let (na, nb) = (a.len(), b.len());
        let (mut i, mut j) = (0, 0);
        while i < na || j < nb {
            let advance_a = j == nb || (i < na && ta[i + 1] <= tb[j + 1]);
            let t = if advance_a {
                i += 1;
                [a[i - 1], a[i % na], b[j % nb]]
            } else {
                j += 1;
                [a[i % na], b[j % nb], b[j - 1]]
            };
            self.triangles.push((t, chart));
        }
    }

    /// `ids` reordered to run counter-clockwise about `frame.d`.
    fn counter_clockwise(&self, ids: &[u32], frame: &Frame) -> Vec<u32> {
        let mut turn = 0.0;
        for k in 0..ids.len() {
            let t0 = frame.angle(self.positions[ids[k] as usize]);
            let t1 = frame.angle(self.positions[ids[(k + 1) % ids.len()] as usize]);
            turn += (t1 - t0 + PI).rem_euclid(TAU) - PI;
        }
        let mut out = ids.to_vec();
        if turn < 0.0 {
            out.reverse();
        }
        out
    }

    /// A tube along `frame` through the stations of `keys`, starting from
    /// ring `start` (already in place, at the profile's first keypoint), with
    /// `count` vertices around; a new chart. Returns the last ring.
    fn tube(&mut self, start: &[u32], frame: &Frame, keys: &[Key], count: usize) -> Vec<u32> {
        let chart = self.chart(*frame);
        let mut last = start.to_vec();
        let st = stations(keys, count);
        for (k, &s) in st.iter().enumerate().skip(1) {
            let (a, b) = section(keys, s);
            // Alternate rings are turned half a step, so the zipper makes
            // near-equilateral triangles.
            let phase = if k % 2 == 1 { PI / count as f64 } else { 0.0 };
            let ring = self.ring(frame, s, a, b, count, phase);
            self.zip(&last, &ring, frame, chart);
            last = ring;
        }
        last
    }

    /// A new part along `frame`, from the loop `from`: its first ring at the
    /// first keypoint of `keys`, joined to `from` in a chart of its own, and
    /// a tube through the rest. Returns the last ring.
    fn branch(&mut self, from: &[u32], frame: &Frame, keys: &[Key], count: usize) -> Vec<u32> {
        let (s, a, b) = keys[0];
        let ring = self.ring(frame, s, a, b, count, 0.0);
        let chart = self.chart(*frame);
        self.zip(from, &ring, frame, chart);
        self.tube(&ring, frame, keys, count)
    }

    /// Closes ring `last` (at `along` on `frame`, semi-axes `a`, `b`) by a
    /// cap of shrinking rings, halving their count as they shrink, and a
    /// fan to the tip.
    fn cap(&mut self, last: &[u32], frame: &Frame, along: f64, a: f64, b: f64) {
        let chart = self.chart(*frame);
        let depth = (a + b) / 2.0;
        let spacing = perimeter(a, b) / last.len() as f64;
        let steps = ((PI / 2.0 * depth) / spacing).round().max(1.0) as usize;
        let mut ring = last.to_vec();
        let mut count = last.len();
        for k in 1..steps {
            let phi = PI / 2.0 * k as f64 / steps as f64;
            let (ca, cb) = (a * phi.cos(), b * phi.cos());
            while count > 6
                && count.is_multiple_of(2)
                && perimeter(ca, cb) / count as f64 <= 0.6 * spacing
            {
                count /= 2;
            }
            let phase = if k % 2 == 1 { PI / count as f64 } else { 0.0 };
            let next = self.ring(frame, along + depth * phi.sin(), ca, cb, count, phase);
            self.zip(&ring, &next, frame, chart);
            ring = next;
        }
        let tip = self.vertex(frame.point(along + depth, 0.0, 0.0, 0.0));
        let ring = self.counter_clockwise(&ring, frame);
        for k in 0..ring.len() {
            self.triangles
                .push(([ring[k], ring[(k + 1) % ring.len()], tip], chart));
        }
    }

    fn chart(&mut self, frame: Frame) -> usize {
        self.charts.push(frame);
        self.charts.len() - 1
    }

    /// The triangle soup, with a texture chart per part (u around, v along;
    /// each chart a band of the texture) and the vertices split where charts
    /// meet or a chart wraps round, as an exporter writes them.
    fn soup(self) -> (TriangleSoup, Vec<usize>) {
        let bands = self.charts.len() as f64;
        let mut split: HashMap<(u32, [u64; 2]), u32> = HashMap::new();
        let mut positions = Vec::new();
        let mut triangles = Vec::with_capacity(self.triangles.len());
        let mut corner_uvs = Vec::with_capacity(self.triangles.len());
        for (t, chart) in &self.triangles {
            let frame = &self.charts[*chart];
            let ps = t.map(|i| self.positions[i as usize]);
            let on_axis = ps.map(|p| {
                let q = p - frame.origin;
                (q - frame.d * q.dot(frame.d)).length() < 1e-12
            });
            let mut u = ps.map(|p| frame.angle(p) / TAU + 0.5);
            let lo = (0..3)
                .filter(|&k| !on_axis[k])
                .map(|k| u[k])
                .fold(1.0, f64::min);
            let hi = (0..3)
                .filter(|&k| !on_axis[k])
                .map(|k| u[k])
                .fold(0.0, f64::max);
            if hi - lo > 0.5 {
                for (k, uk) in u.iter_mut().enumerate() {
                    if !on_axis[k] && *uk < 0.5 {
                        *uk += 1.0;
                    }
                }
            }
            let off: Vec<f64> = (0..3).filter(|&k| !on_axis[k]).map(|k| u[k]).collect();
            let mean = off.iter().sum::<f64>() / off.len().max(1) as f64;
            let uv: [DVec2; 3] = std::array::from_fn(|k| {
                let along = (ps[k] - frame.origin).dot(frame.d);
                let uk = if on_axis[k] { mean } else { u[k] };
                DVec2::new(
                    uk / 2.0,
                    (*chart as f64 + (along / 2.0).fract().abs()) / bands,
                )
            });
            let tri: [u32; 3] = std::array::from_fn(|k| {
                let key = (t[k], uv[k].to_array().map(f64::to_bits));
                *split.entry(key).or_insert_with(|| {
                    positions.push(ps[k]);
                    (positions.len() - 1) as u32
                })
            });
            triangles.push(tri);
            corner_uvs.push(uv);
        }
        let charts = self.triangles.iter().map(|&(_, c)| c).collect();
        (
            TriangleSoup {
                positions,
                triangles,
                corner_uvs: Some(corner_uvs),
            },
            charts,
        )
    }
}

/// `body:N`: a closed, character-like mesh of the kind an exporter leaves
/// (issue 28, item 4). A torso of elliptic section, a neck and a head, two
/// arms ending in flat hands, two legs; N vertices around the torso (a
/// multiple of 4, from 12). The head and the hands have twice the vertices
/// around that the neck and the wrists have, so their triangles are several
/// times smaller than the torso's (about a tenfold range of areas), and the
/// hands are thin (two walls a few edge lengths apart). Each part has its own
/// texture chart with a seam along its length, and the file's vertices are
/// split at every seam as an exporter splits them; [`SurfaceMesh::from_soup`]
/// welds them again.
///
/// ```text
///          ( )        head: 2N around
///           |         neck: N
///    =====[   ]=====  arms from windows in the torso's sides, flat hands
///         [   ]       torso: N around, elliptic
///         /   \       legs from the torso's bottom ring, split by a crotch
///        /     \      chain ("pants")
/// ```
///
/// `n` is rounded up to a multiple of 4, at least 12.
pub fn body(n: usize) -> SurfaceMesh {
    build(body_soup(n))
}

/// The triangles of [`body`] as a file would hold them: vertices split at
/// every texture seam, texture coordinates per corner.
pub fn body_soup(n: usize) -> TriangleSoup {
    body_soup_with_parts(n).0
}

/// [`body_soup`], and the texture chart of each triangle: 0 is the torso
/// with the neck, then the head and its cap, each arm, hand and its cap,
/// each leg and its cap (a game would give the torso a shirt's material).
pub fn body_soup_with_parts(n: usize) -> (TriangleSoup, Vec<usize>) {
    let n = n.max(12).div_ceil(4) * 4;
    let mut bld = Builder {
        positions: Vec::new(),
        triangles: Vec::new(),
        charts: Vec::new(),
    };
    // The torso, neck and head along +z, facing +y.
    let torso_frame = Frame::new(DVec3::ZERO, DVec3::Z, DVec3::X);
    let torso: [Key; 6] = [
        (0.90, 0.17, 0.11),
        (1.05, 0.15, 0.10),
        (1.30, 0.18, 0.12),
        (1.42, 0.19, 0.11),
        (1.47, 0.09, 0.075),
        (1.55, 0.055, 0.055),
    ];
    let torso_chart = bld.chart(torso_frame);
    let rows: Vec<Vec<u32>> = stations(&torso, n)
        .iter()
        .map(|&z| {
            let (a, b) = section(&torso, z);
            bld.ring(&torso_frame, z, a, b, n, 0.0)
        })
        .collect();
    let z_of = |k: usize| bld.positions[rows[k][0] as usize].z;
    // The arms' windows: w × w quads of the torso's sides at the chest.
    let w = (n / 12).max(2);
    let k_arm = (0..rows.len())
        .min_by(|&i, &j| (z_of(i) - 1.34).abs().total_cmp(&(z_of(j) - 1.34).abs()))
        .unwrap_or(0)
        .min(rows.len().saturating_sub(w - w / 2 + 2))
        .max(w / 2 + 1);
    let (k0, k1) = (k_arm - w / 2, k_arm - w / 2 + w);
    // The first column of each side's window (+x, then −x).
    let window = |side: usize| (if side == 0 { 0 } else { n / 2 } + n - w / 2) % n;
    let in_window = |k: usize, i: usize| {
        (k0..k1).contains(&k) && (0..2).any(|side| (i + n - window(side)) % n < w)
    };
    for k in 0..rows.len() - 1 {
        for i in 0..n {
            if in_window(k, i) {
                continue;
            }
            let (a0, a1) = (rows[k][i], rows[k][(i + 1) % n]);
            let (b0, b1) = (rows[k + 1][i], rows[k + 1][(i + 1) % n]);
            bld.triangles.push(([a0, a1, b1], torso_chart));
            bld.triangles.push(([a0, b1, b0], torso_chart));
        }
    }
    // The head: twice the vertices around the neck's.
    let neck = rows.last().cloned().unwrap_or_default();
    let head: [Key; 5] = [
        (1.55, 0.055, 0.055),
        (1.58, 0.075, 0.085),
        (1.67, 0.095, 0.11),
        (1.75, 0.09, 0.10),
        (1.79, 0.075, 0.085),
    ];
    let (a, b) = section(&head, head[0].0 + 1e-3);
    let s0 = head[0].0 + perimeter(a, b) / (2 * n) as f64;
    let (a, b) = section(&head, s0);
    let mut head_keys = vec![(s0, a, b)];
    head_keys.extend(head.iter().copied().filter(|k| k.0 > s0 + 1e-6));
    let crown = bld.branch(&neck, &torso_frame, &head_keys, 2 * n);
    let (a, b) = section(&head, 1.79);
    bld.cap(&crown, &torso_frame, 1.79, a, b);

    // The arms, from each window's boundary loop, out along ±x; flat hands.
    for side in 0..2 {
        let i0 = window(side);
        let mut lp = Vec::new();
        lp.extend((0..=w).map(|d| rows[k0][(i0 + d) % n]));
        lp.extend((k0 + 1..=k1).map(|k| rows[k][(i0 + w) % n]));
        lp.extend((0..w).rev().map(|d| rows[k1][(i0 + d) % n]));
        lp.extend((k0 + 1..k1).rev().map(|k| rows[k][i0]));
        let centre = lp.iter().map(|&i| bld.positions[i as usize]).sum::<DVec3>() / lp.len() as f64;
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let frame = Frame::new(centre, DVec3::new(sign, 0.0, -0.1), DVec3::Y);
        let count = lp.len();
        let spacing = perimeter(0.05, 0.05) / count as f64;
        let arm: [Key; 4] = [
            (spacing, 0.05, 0.05),
            (0.15, 0.045, 0.045),
            (0.32, 0.034, 0.034),
            (0.55, 0.028, 0.028),
        ];
        let wrist = bld.branch(&lp, &frame, &arm, count);
        // The hand: twice the wrist's count, flat (thin across v).
        let hand: [Key; 4] = [
            (0.55, 0.028, 0.028),
            (0.60, 0.045, 0.018),
            (0.68, 0.048, 0.016),
            (0.72, 0.04, 0.014),
        ];
        let s = 0.55 + perimeter(0.03, 0.025) / (2 * count) as f64;
        let (a, b) = section(&hand, s);
        let mut hand_keys = vec![(s, a, b)];
        hand_keys.extend(hand.iter().copied().filter(|k| k.0 > s + 1e-6));
        let tips = bld.branch(&wrist, &frame, &hand_keys, 2 * count);
        bld.cap(&tips, &frame, 0.72, 0.04, 0.014);
    }

    // The legs, from the torso's bottom ring split by a crotch chain along y.
    let bottom = &rows[0];
    let (ab, bb) = section(&torso, torso[0].0);
    let spacing = perimeter(ab, bb) / n as f64;
    let c = ((2.0 * bb / spacing).round() as usize)
        .saturating_sub(1)
        .max(1);
    let z0 = torso[0].0;
    let chain: Vec<u32> = (1..=c)
        .map(|j| {
            let y = bb - 2.0 * bb * j as f64 / (c + 1) as f64;
            let dip = 0.3 * spacing * (1.0 - (y / bb).powi(2));
            bld.vertex(DVec3::new(0.0, y, z0 - dip))
        })
        .collect();
    for side in 0..2 {
        // Left (x < 0): the ring from the front (n/4) round by −x to the back
        // (3n/4), then the chain from back to front; right: the other half.
        let mut lp: Vec<u32> = Vec::new();
        if side == 0 {
            lp.extend((n / 4..=3 * n / 4).map(|i| bottom[i]));
            lp.extend(chain.iter().rev());
        } else {
            lp.extend((3 * n / 4..=n + n / 4).map(|i| bottom[i % n]));
            lp.extend(chain.iter());
        }
        let sign = if side == 0 { -1.0 } else { 1.0 };
        let frame = Frame::new(
            DVec3::new(sign * 0.09, 0.0, z0),
            DVec3::new(sign * 0.06, 0.0, -1.0),
            DVec3::Y,
        );
        let count = lp.len();
        let spacing = perimeter(0.075, 0.075) / count as f64;
        let leg: [Key; 5] = [
            (spacing, 0.075, 0.075),
            (0.30, 0.07, 0.07),
            (0.45, 0.05, 0.05),
            (0.58, 0.055, 0.055),
            (0.84, 0.036, 0.036),
        ];
        let ankle = bld.branch(&lp, &frame, &leg, count);
        bld.cap(&ankle, &frame, 0.84, 0.036, 0.036);
    }
    bld.soup()
}
