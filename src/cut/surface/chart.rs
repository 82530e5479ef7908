//! The tangent plane of a node: the chart in which the surface cutter takes
//! the planar decisions of §5.2 (§5.3.1: "the incident triangles are
//! unfolded to be coplanar, and then the two-dimensional criterion is used").

use crate::cut::remesh::Chart;
use crate::mesh::{SurfaceMesh, VertexId};
use glam::{DVec2, DVec3};

/// The tangent plane of a node, as a 2D frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct TangentChart {
    pub(super) o: DVec3,
    u: DVec3,
    v: DVec3,
}

impl TangentChart {
    /// The plane through `o` with normal `n`, oriented so that a triangle
    /// facing `n` is counter-clockwise.
    pub(super) fn new(o: DVec3, n: DVec3) -> Self {
        let n = n.normalize_or(DVec3::Z);
        let a = n.abs();
        let axis = if (a.z >= a.x && a.z >= a.y) || a.y < a.x {
            DVec3::Y
        } else {
            DVec3::X
        };
        let u = axis.cross(n).normalize();
        let v = n.cross(u);
        Self { o, u, v }
    }

    /// The tangent plane of node `v`.
    pub(super) fn at(mesh: &SurfaceMesh, v: VertexId) -> Self {
        Self::new(mesh.position(v), vertex_normal(mesh, v))
    }

    /// The 3D direction of chart direction `d`.
    pub(super) fn dir3(&self, d: DVec2) -> DVec3 {
        self.u * d.x + self.v * d.y
    }
}

impl Chart for TangentChart {
    fn p2(&self, x: DVec3) -> DVec2 {
        let d = x - self.o;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }

    fn on_edge(&self, y: DVec2, u: DVec2, w: DVec2, u3: DVec3, w3: DVec3) -> DVec3 {
        let s = ((y - u).length() / (w - u).length().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
        u3.lerp(w3, s)
    }
}

/// The (area-weighted) normal of node `v`: the sum of its faces' normals.
pub(super) fn vertex_normal(mesh: &SurfaceMesh, v: VertexId) -> DVec3 {
    mesh.vertex_faces(v)
        .map(|f| mesh.face_normal(f))
        .sum::<DVec3>()
}
