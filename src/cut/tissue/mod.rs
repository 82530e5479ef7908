//! Living tissue (ours, after §5.5): the skin gives under the blade, a cut
//! gapes, and the instrument feels it.
//!
//! The paper's discussion names what a static skin lacks: instruments
//! "exert force on the tissue that is cut", reaction forces "could be
//! relayed to a force-feedback device", and "surgical instruments must
//! overcome a threshold in force to puncture membranes". [`Tissue`] is an
//! extended position-based (XPBD) membrane on the cut mesh:
//!
//! 1. **Constraints** (`solver.rs`): a stretch constraint along every edge,
//!    its rest length the edge's length in the cut mesh (which lies on the
//!    surface before cutting) shortened by the **pre-tension**; a bending
//!    constraint across every interior edge (the distance between its two
//!    opposite nodes); a **tether** holding every vertex to its rest
//!    position on the body beneath. A cut edge is on the boundary: nothing
//!    holds its two sides together, so under pre-tension they part.
//! 2. **Kept in step with the cutter** ([`Tissue::sync`]): after a step, the
//!    vertices of the faces in the cutter's changed-face log keep their
//!    displacement from their (new) rest position; a node the step made
//!    starts with the mean displacement of its neighbours; the masses
//!    (`mass.rs`) are lumped from the faces' areas, only the changed faces
//!    looked at, and their total never changes.
//! 3. **Only where it matters** ([`Tissue::set_region`]): the model moves
//!    the vertices within a radius of the scalpels and the incisions; the
//!    rest of the skin stays at rest.
//! 4. **Contact and force** ([`Tissue::step`]): a scalpel's tip pressing on
//!    the skin pushes it (a ball whose lowest point is the tip), and the
//!    skin's reaction on the instrument is reported per tip
//!    ([`ContactForce`]): its normal and tangential parts, and whether the
//!    normal force has passed `puncture_force`.
//!
//! The model never moves the cut mesh itself: its positions are a deformed
//! copy, as a game's deformation is (`DeformedSurface`), and the cutter
//! keeps cutting the reference through the deformation mapping of §5.5.
//!
//! ```
//! use bevy_incision::cut::tissue::{Tissue, TipContact, TissueParams};
//! use bevy_incision::mesh::generate;
//! use glam::DVec3;
//!
//! let pad = generate::grid(8, 8);
//! let (mut tissue, warnings) = Tissue::new(&pad, TissueParams::default());
//! assert!(warnings.is_empty());
//! // A tip pressed 0.3 into the middle of the pad, from above.
//! let tip = TipContact { tip: DVec3::new(4.1, 3.9, -0.3), toward: DVec3::NEG_Z };
//! let mut force = Vec::new();
//! for _ in 0..100 {
//!     force = tissue.step(&pad, 1.0 / 60.0, &[tip]);
//! }
//! assert!(force[0].normal > 0.0, "the skin pushes the instrument back");
//! assert!((tissue.total_mass(&pad) - tissue.mass_given()).abs() < 1e-9);
//! ```

mod mass;
mod params;
mod solver;

pub use params::{TissueParams, TissueWarning};
pub use solver::{ContactForce, TipContact};

use crate::mesh::{FaceId, SurfaceMesh, VertexId, metrics};
use glam::DVec3;
use mass::Masses;

/// The tissue model of a cut mesh; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct Tissue {
    params: TissueParams,
    /// The mean edge length when the model was made (h̄).
    h: f64,
    masses: Masses,
    /// Per vertex slot: its rest position (where the cut mesh has it), its
    /// position in the model, and its velocity.
    rest: Vec<DVec3>,
    x: Vec<DVec3>,
    vel: Vec<DVec3>,
    /// Per vertex slot: whether the model has its state (a slot whose
    /// vertex was removed keeps it until a new vertex takes the slot).
    known: Vec<bool>,
    /// The vertices the model moves (`None`: all), as flags per slot and
    /// as a list (which may name vertices removed since).
    region: Option<(Vec<bool>, Vec<VertexId>)>,
    /// The constraints, made again when the mesh or the region changed.
    constraints: solver::Constraints,
}

impl Tissue {
    /// The model of `mesh` at rest, with `params` checked
    /// ([`TissueParams::checked`]: each unusable value replaced by its
    /// default, with a warning naming it).
    pub fn new(mesh: &SurfaceMesh, params: TissueParams) -> (Self, Vec<TissueWarning>) {
        let (params, warnings) = params.checked();
        let h = metrics::mean_edge_length(mesh);
        let h = if h.is_finite() && h > 0.0 { h } else { 1.0 };
        let area: f64 = mesh.faces().map(|f| mesh.face_area(f)).sum();
        let n = mesh.vertex_capacity();
        let mut rest = vec![DVec3::ZERO; n];
        let mut known = vec![false; n];
        for v in mesh.vertices() {
            rest[v.index()] = mesh.position(v);
            known[v.index()] = true;
        }
        let tissue = Self {
            params,
            h,
            masses: Masses::new(mesh, params.density * area),
            x: rest.clone(),
            vel: vec![DVec3::ZERO; n],
            rest,
            known,
            region: None,
            constraints: solver::Constraints::default(),
        };
        (tissue, warnings)
    }

    /// The parameters in use.
    pub fn params(&self) -> &TissueParams {
        &self.params
    }

    /// The mean edge length h̄ the parameters' lengths are multiples of.
    pub fn mean_edge_length(&self) -> f64 {
        self.h
    }

    /// Where vertex `v` is in the model (NaN for a vertex the model does
    /// not know: not in the mesh last synced).
    pub fn position(&self, v: VertexId) -> DVec3 {
        match self.x.get(v.index()) {
            Some(&p) if self.known[v.index()] => p,
            _ => DVec3::NAN,
        }
    }

    /// How far vertex `v` is from its rest position.
    pub fn displacement(&self, v: VertexId) -> f64 {
        self.position(v).distance(self.rest[v.index()])
    }

    /// The mass of vertex `v`.
    pub fn mass(&self, v: VertexId) -> f64 {
        self.masses.mass(v)
    }

    /// The total mass the model was given (density × the mesh's area when
    /// it was made); [`Tissue::total_mass`] stays this after every step.
    pub fn mass_given(&self) -> f64 {
        self.masses.total()
    }

    /// The sum of the masses of `mesh`'s vertices (the mesh last synced).
    pub fn total_mass(&self, mesh: &SurfaceMesh) -> f64 {
        mesh.vertices().map(|v| self.masses.mass(v)).sum()
    }

    /// Keeps the model in step with a cutter's step that changed the faces
    /// `changed` (its changed-face log, `take_mirror_changes`): see the
    /// [module docs](self), item 2.
    pub fn sync(&mut self, mesh: &SurfaceMesh, changed: &[FaceId]) {
        if changed.is_empty() {
            return;
        }
        let n = mesh.vertex_capacity();
        if self.rest.len() < n {
            self.rest.resize(n, DVec3::ZERO);
            self.x.resize(n, DVec3::ZERO);
            self.vel.resize(n, DVec3::ZERO);
            self.known.resize(n, false);
            if let Some((r, _)) = &mut self.region {
                r.resize(n, false);
            }
        }
        self.masses.update(mesh, changed);
        let mut touched: Vec<VertexId> = changed
            .iter()
            .filter(|&&f| mesh.is_face_alive(f))
            .flat_map(|&f| mesh.face_vertices(f))
            .collect();
        touched.sort_unstable();
        touched.dedup();
        // A slot whose vertex the step removed and made again (the kernel
        // reuses slots) is a new node: a node is known only if it was alive
        // before and its rest position is where it was or it moved.
        let mut fresh = Vec::new();
        for &v in &touched {
            let i = v.index();
            let p = mesh.position(v);
            if self.known[i] {
                let d = self.x[i] - self.rest[i];
                self.rest[i] = p;
                self.x[i] = p + d;
            } else {
                self.rest[i] = p;
                fresh.push(v);
            }
        }
        for &v in &fresh {
            let (sum, count) = mesh
                .neighbours(v)
                .filter(|w| self.known[w.index()])
                .fold((DVec3::ZERO, 0usize), |(s, c), w| {
                    (s + self.x[w.index()] - self.rest[w.index()], c + 1)
                });
            let d = if count > 0 {
                sum / count as f64
            } else {
                DVec3::ZERO
            };
            let i = v.index();
            self.x[i] = self.rest[i] + d;
            self.vel[i] = DVec3::ZERO;
        }
        for &v in &fresh {
            self.known[v.index()] = true;
        }
        // A node made next to the region is in it.
        if let Some((inside, list)) = &mut self.region {
            for &v in &touched {
                if !inside[v.index()] && mesh.neighbours(v).any(|w| inside[w.index()]) {
                    inside[v.index()] = true;
                    list.push(v);
                }
            }
        }
        self.stale();
    }

    /// Lets the model move only the vertices within `radius` h̄ of a vertex
    /// of `seeds` (along the mesh: reached through vertices that are within
    /// it too): the scalpels' nearest vertices and the incisions' nodes.
    /// The others go back to rest. Without a call, the model moves every
    /// vertex.
    pub fn set_region(&mut self, mesh: &SurfaceMesh, seeds: &[VertexId], radius: f64) {
        let reach = radius.max(0.0) * self.h;
        // The old region's flags cleared (its vertices back at rest once
        // they are not in the new one), the whole mesh's only the first time.
        let (mut inside, before) = match self.region.take() {
            Some((mut flags, list)) => {
                for &v in &list {
                    flags[v.index()] = false;
                }
                (flags, list)
            }
            None => (vec![false; self.rest.len()], mesh.vertices().collect()),
        };
        if inside.len() < mesh.vertex_capacity() {
            inside.resize(mesh.vertex_capacity(), false);
        }
        let mut list = Vec::new();
        let mut queue: Vec<(VertexId, DVec3)> = Vec::new();
        for &v in seeds {
            if mesh.is_vertex_alive(v) && !inside[v.index()] {
                inside[v.index()] = true;
                list.push(v);
                queue.push((v, mesh.position(v)));
            }
        }
        while let Some((v, from)) = queue.pop() {
            for w in mesh.neighbours(v) {
                if !inside[w.index()] && mesh.position(w).distance(from) <= reach {
                    inside[w.index()] = true;
                    list.push(w);
                    queue.push((w, from));
                }
            }
        }
        for v in before {
            let i = v.index();
            if i < inside.len() && !inside[i] && self.known.get(i) == Some(&true) {
                self.x[i] = self.rest[i];
                self.vel[i] = DVec3::ZERO;
            }
        }
        self.region = Some((inside, list));
        self.stale();
    }

    /// Whether the model moves vertex `v`.
    pub fn in_region(&self, v: VertexId) -> bool {
        self.known.get(v.index()) == Some(&true)
            && self
                .region
                .as_ref()
                .is_none_or(|(r, _)| r.get(v.index()) == Some(&true))
    }

    /// The live vertices the model moves.
    fn region_vertices(&self, mesh: &SurfaceMesh) -> Vec<VertexId> {
        match &self.region {
            Some((_, list)) => list
                .iter()
                .copied()
                .filter(|&v| mesh.is_vertex_alive(v) && self.in_region(v))
                .collect(),
            None => mesh.vertices().filter(|&v| self.in_region(v)).collect(),
        }
    }
}
