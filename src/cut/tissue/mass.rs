//! The tissue's masses: lumped from the triangles' areas and kept, step by
//! step, so that the total never changes.
//!
//! Each triangle gives a third of its area to each of its corners. A
//! vertex's mass is its share of the total mass `M`, in proportion to its
//! lumped area: `m_v = M a_v / A`, where `A` is the sum of the areas. After
//! a step, only the faces in the cutter's changed-face log are looked at:
//! the area each gave before (kept with the corners it gave it to, since a
//! removed face can no longer be asked) is taken back and its area now is
//! given. `Σ a_v` stays `A`, so `Σ m_v` stays `M` to rounding, whatever
//! the cut did (nodes inserted, removed, moved; a curved surface whose
//! area changes a little under a flip).

use crate::mesh::{FaceId, SurfaceMesh, VertexId};

/// The lumped areas of the vertices and what each face gave them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Masses {
    total_mass: f64,
    area: f64,
    /// Per vertex slot: its lumped area.
    lumped: Vec<f64>,
    /// Per face slot: the corners it gave a third of `given` to.
    given: Vec<Option<([VertexId; 3], f64)>>,
}

impl Masses {
    /// Masses of `mesh` with `total_mass` in all.
    pub fn new(mesh: &SurfaceMesh, total_mass: f64) -> Self {
        let mut m = Self {
            total_mass,
            area: 0.0,
            lumped: vec![0.0; mesh.vertex_capacity()],
            given: vec![None; mesh.face_capacity()],
        };
        let faces: Vec<FaceId> = mesh.faces().collect();
        m.update(mesh, &faces);
        m
    }

    /// Takes back what the faces `changed` gave and gives what they give now.
    pub fn update(&mut self, mesh: &SurfaceMesh, changed: &[FaceId]) {
        if self.lumped.len() < mesh.vertex_capacity() {
            self.lumped.resize(mesh.vertex_capacity(), 0.0);
        }
        if self.given.len() < mesh.face_capacity() {
            self.given.resize(mesh.face_capacity(), None);
        }
        for &f in changed {
            let Some(slot) = self.given.get_mut(f.index()) else {
                continue;
            };
            if let Some((corners, a)) = slot.take() {
                for v in corners {
                    self.lumped[v.index()] -= a / 3.0;
                }
                self.area -= a;
            }
            if mesh.is_face_alive(f) {
                let a = mesh.face_area(f);
                let corners = mesh.face_vertices(f);
                for v in corners {
                    self.lumped[v.index()] += a / 3.0;
                }
                self.area += a;
                self.given[f.index()] = Some((corners, a));
            }
        }
    }

    /// The mass of vertex `v`.
    pub fn mass(&self, v: VertexId) -> f64 {
        if self.area > 0.0 {
            self.total_mass * self.lumped.get(v.index()).copied().unwrap_or(0.0) / self.area
        } else {
            0.0
        }
    }

    /// The total mass, as the model was given it.
    pub fn total(&self) -> f64 {
        self.total_mass
    }
}
