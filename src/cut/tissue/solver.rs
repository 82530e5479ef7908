//! The XPBD step: the constraints of the region, substeps, the tips'
//! contact and the force the skin puts on each instrument.
//!
//! Each substep of length `h` predicts every free vertex from its velocity,
//! projects each constraint once (XPBD with small steps: the multiplier
//! starts at zero each substep, `Δλ = −C / (Σ w |∇C|² + α/h²)`), and takes
//! the velocity from the move, damped. The force a constraint puts on a
//! vertex is `λ ∇C / h²`; a tip's force is the sum of its contacts', with
//! the sign turned (what the skin does to the instrument), averaged over
//! the substeps.

use super::Tissue;
use crate::mesh::{SurfaceMesh, VertexId};
use glam::DVec3;

/// A scalpel's tip touching the skin: where it is and which way the
/// instrument points (from its handle toward the tip; need not be unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipContact {
    /// The tip.
    pub tip: DVec3,
    /// The direction the instrument points.
    pub toward: DVec3,
}

/// The skin's reaction on one instrument over a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// The force on the instrument.
    pub force: DVec3,
    /// Its part along the skin's outward normal at the contact: positive
    /// when the skin pushes the instrument back out.
    pub normal: f64,
    /// Its part in the skin's tangent plane.
    pub tangential: DVec3,
    /// How many vertices the tip pressed.
    pub pressed: usize,
    /// Whether `normal` passed `puncture_force`: the tip goes through
    /// (§5.5), and an incision may start there.
    pub punctured: bool,
}

/// How many substeps a step of `dt` takes: `per_sixtieth` in 1/60 s, in
/// proportion, at least one and at most 64.
pub(super) fn substeps(per_sixtieth: u32, dt: f64) -> u32 {
    // (Less a hair, so that 8 × (1/60) × 60 is 8, not 9.)
    ((per_sixtieth as f64 * dt * 60.0 - 1e-9).ceil() as u32).clamp(1, 64)
}

/// The constraints of the region, as vertex slots and rest values.
#[derive(Clone, Debug, Default)]
pub(super) struct Constraints {
    /// Whether they are the mesh's and the region's as they are now.
    valid: bool,
    /// The vertices moved, and each one's inverse mass (0: held).
    free: Vec<(u32, f64)>,
    /// Per vertex slot: its inverse mass in this step (0 outside the
    /// region, or held).
    w: Vec<f64>,
    stretch: Vec<(u32, u32, f64)>,
    bend: Vec<(u32, u32, f64)>,
}

impl Tissue {
    /// The constraints must be made again before the next step.
    pub(super) fn stale(&mut self) {
        self.constraints.valid = false;
    }

    /// Makes the constraints of the region of `mesh` again, from the rest
    /// positions, in the room of the old ones (only the old region's
    /// inverse masses are cleared: the cost is the region's, not the
    /// mesh's).
    fn make_constraints(&mut self, mesh: &SurfaceMesh) {
        let mut c = std::mem::take(&mut self.constraints);
        for &(i, _) in &c.free {
            if let Some(w) = c.w.get_mut(i as usize) {
                *w = 0.0;
            }
        }
        if c.w.len() < self.rest.len() {
            c.w.resize(self.rest.len(), 0.0);
        }
        c.free.clear();
        c.stretch.clear();
        c.bend.clear();
        let shorten = 1.0 - self.params.pretension;
        let region = self.region_vertices(mesh);
        for &v in &region {
            // Held: a vertex on the surface's own boundary (a boundary edge
            // that no incision opened), as a pad is clamped at its rim.
            let held = mesh.is_boundary_vertex(v)
                && mesh
                    .outgoing(v)
                    .any(|h| mesh.is_boundary_edge(h.edge()) && !mesh.is_cut_edge(h.edge()));
            let m = self.masses.mass(v);
            let w = if held || m.is_nan() || m <= 0.0 {
                0.0
            } else {
                1.0 / m
            };
            c.w[v.index()] = w;
            c.free.push((v.index() as u32, w));
        }
        for &v in &region {
            for h in mesh.outgoing(v) {
                let u = mesh.target(h);
                // Each edge once: from its smaller end, or from the end in
                // the region.
                if self.in_region(u) && u.index() < v.index() {
                    continue;
                }
                let rest = self.rest[v.index()].distance(self.rest[u.index()]);
                c.stretch
                    .push((v.index() as u32, u.index() as u32, rest * shorten));
                // Bending across the edge, once (from the half-edge whose
                // origin is the smaller end, both faces there).
                let t = h.twin();
                if let (Some(_), Some(_)) = (mesh.face(h), mesh.face(t)) {
                    let a = mesh.target(mesh.next(h));
                    let b = mesh.target(mesh.next(t));
                    let rest = self.rest[a.index()].distance(self.rest[b.index()]);
                    c.bend.push((a.index() as u32, b.index() as u32, rest));
                }
            }
        }
        c.valid = true;
        self.constraints = c;
    }

    /// One step of `dt` (seconds) with the tips `contacts` pressing: the
    /// skin's reaction on each, in order. The mesh must be the one last
    /// synced ([`Tissue::sync`]).
    pub fn step(
        &mut self,
        mesh: &SurfaceMesh,
        dt: f64,
        contacts: &[TipContact],
    ) -> Vec<ContactForce> {
        let mut out = vec![ContactForce::default(); contacts.len()];
        if !(dt.is_finite() && dt > 0.0) {
            return out;
        }
        if !self.constraints.valid || self.constraints.w.len() < self.rest.len() {
            self.make_constraints(mesh);
        }
        let c = std::mem::take(&mut self.constraints);
        let p = self.params;
        let n = substeps(p.substeps, dt);
        let h = dt / n as f64;
        let inv_h2 = 1.0 / (h * h);
        let (a_stretch, a_bend, a_tether) = (
            p.stretch_compliance * inv_h2,
            p.bend_compliance * inv_h2,
            p.tether_compliance * inv_h2,
        );
        let radius = p.contact_radius * self.h;
        // The tips as balls: centre above the tip, against the way the
        // instrument points; the vertices each may press (within reach this
        // step), and the skin's outward normal there.
        let balls: Vec<(DVec3, Vec<u32>, DVec3)> = contacts
            .iter()
            .map(|t| {
                let dir = t.toward.normalize_or(DVec3::NEG_Z);
                let centre = t.tip - dir * radius;
                let reach = radius + p.max_move * self.h + radius;
                let near: Vec<u32> = c
                    .free
                    .iter()
                    .map(|&(i, _)| i)
                    .filter(|&i| self.rest[i as usize].distance(centre) <= reach)
                    .collect();
                let normal = self.normal_near(mesh, centre, &near).unwrap_or(-dir);
                (centre, near, normal)
            })
            .collect();
        let start: Vec<DVec3> = c.free.iter().map(|&(i, _)| self.x[i as usize]).collect();
        let mut prev = vec![DVec3::ZERO; c.free.len()];
        for _ in 0..n {
            for (k, &(i, w)) in c.free.iter().enumerate() {
                let i = i as usize;
                prev[k] = self.x[i];
                if w > 0.0 {
                    self.x[i] += self.vel[i] * h;
                }
            }
            for &(i, j, rest) in &c.stretch {
                self.distance(&c.w, i, j, rest, a_stretch);
            }
            for &(i, j, rest) in &c.bend {
                self.distance(&c.w, i, j, rest, a_bend);
            }
            for &(i, w) in &c.free {
                let i = i as usize;
                if w == 0.0 {
                    continue;
                }
                let d = self.x[i] - self.rest[i];
                let len = d.length();
                if len > 0.0 {
                    let dl = -len / (w + a_tether);
                    self.x[i] += d / len * (w * dl);
                }
            }
            for (k, (centre, near, _)) in balls.iter().enumerate() {
                for &i in near {
                    let i = i as usize;
                    let w = c.w[i];
                    if w == 0.0 {
                        continue;
                    }
                    let d = self.x[i] - *centre;
                    let len = d.length();
                    if len >= radius || len == 0.0 {
                        continue;
                    }
                    // C = |x − c| − r < 0, hard: Δλ = −C / w.
                    let lambda = (radius - len) / w;
                    let dir = d / len;
                    self.x[i] += dir * (w * lambda);
                    // The skin pushed by λ∇C/h²; the instrument the other way.
                    out[k].force -= dir * (lambda * inv_h2);
                    out[k].pressed += 1;
                }
            }
            for (k, &(i, w)) in c.free.iter().enumerate() {
                let i = i as usize;
                self.vel[i] = if w > 0.0 {
                    (self.x[i] - prev[k]) / h * (1.0 - p.damping)
                } else {
                    DVec3::ZERO
                };
            }
        }
        // Never allowed to explode: no vertex farther than `max_move` from
        // where it was, nor `max_displacement` from rest.
        let (step_max, rest_max) = (p.max_move * self.h, p.max_displacement * self.h);
        for (k, &(i, _)) in c.free.iter().enumerate() {
            let i = i as usize;
            let mut x = self.x[i];
            if !x.is_finite() {
                x = start[k];
                self.vel[i] = DVec3::ZERO;
            }
            let moved = x - start[k];
            if moved.length() > step_max {
                x = start[k] + moved * (step_max / moved.length());
                self.vel[i] = DVec3::ZERO;
            }
            let off = x - self.rest[i];
            if off.length() > rest_max {
                x = self.rest[i] + off * (rest_max / off.length());
                self.vel[i] = DVec3::ZERO;
            }
            self.x[i] = x;
        }
        for (k, (_, _, normal)) in balls.iter().enumerate() {
            let f = &mut out[k];
            f.force /= n as f64;
            f.pressed = f.pressed.div_ceil(n as usize);
            f.normal = f.force.dot(*normal);
            f.tangential = f.force - *normal * f.normal;
            f.punctured = f.normal > p.puncture_force;
        }
        self.constraints = c;
        out
    }

    /// Projects the distance constraint between slots `i` and `j`.
    #[inline]
    fn distance(&mut self, w: &[f64], i: u32, j: u32, rest: f64, alpha: f64) {
        let (i, j) = (i as usize, j as usize);
        let (wi, wj) = (w[i], w[j]);
        let sum = wi + wj + alpha;
        if wi + wj == 0.0 {
            return;
        }
        let d = self.x[i] - self.x[j];
        let len = d.length();
        if len == 0.0 {
            return;
        }
        let n = d / len;
        let dl = -(len - rest) / sum;
        self.x[i] += n * (wi * dl);
        self.x[j] -= n * (wj * dl);
    }

    /// The skin's outward normal at rest round the vertex of `near` closest
    /// to `p`.
    fn normal_near(&self, mesh: &SurfaceMesh, p: DVec3, near: &[u32]) -> Option<DVec3> {
        let v = near
            .iter()
            .min_by(|&&a, &&b| {
                self.rest[a as usize]
                    .distance(p)
                    .total_cmp(&self.rest[b as usize].distance(p))
            })
            .map(|&i| VertexId::from_index(i as usize))?;
        let n = mesh
            .outgoing(v)
            .filter_map(|h| mesh.face(h))
            .map(|f| {
                let [a, b, c] = mesh.face_vertices(f).map(|u| self.rest[u.index()]);
                (b - a).cross(c - a)
            })
            .sum::<DVec3>();
        (n.length() > 0.0).then(|| n.normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::substeps;

    #[test]
    fn a_substep_lasts_about_as_long_at_any_rate() {
        assert_eq!(substeps(8, 1.0 / 60.0), 8);
        assert_eq!(substeps(8, 1.0 / 30.0), 16);
        assert_eq!(substeps(8, 1.0 / 1000.0), 1);
        assert_eq!(substeps(8, 1.0), 64);
        assert_eq!(substeps(1, 1.0 / 120.0), 1);
    }
}
