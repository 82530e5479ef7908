//! The line scalpel (§5.3) and the bound on its movement, `d_max` (Figure
//! 5.11).

use crate::geom;
use crate::mesh::{SurfaceMesh, VertexId};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The line scalpel: the segment from its head `h` (the end held) to its tip
/// `t` (the end that pierces a surface), the paper's `ht` (§5.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Blade {
    /// The head `h`.
    pub head: DVec3,
    /// The tip `t`.
    pub tip: DVec3,
}

impl Blade {
    /// The blade from `head` to `tip`.
    pub fn new(head: DVec3, tip: DVec3) -> Self {
        Self { head, tip }
    }

    /// The blade a fraction `s` of the way from `self` to `to` (both ends at
    /// constant velocity).
    pub fn lerp(self, to: Blade, s: f64) -> Blade {
        Blade {
            head: self.head.lerp(to.head, s),
            tip: self.tip.lerp(to.tip, s),
        }
    }

    /// How far the farther-moving end travels from `self` to `to`.
    pub fn movement(self, to: Blade) -> f64 {
        (to.head - self.head)
            .length()
            .max((to.tip - self.tip).length())
    }

    /// Whether both ends are finite.
    pub fn is_finite(self) -> bool {
        self.head.is_finite() && self.tip.is_finite()
    }

    /// The distance from `p` to the blade.
    pub fn distance_to(self, p: DVec3) -> f64 {
        geom::point_segment_distance(p, self.head, self.tip).0
    }
}

/// Figure 5.11: the smallest distance between the blade's line and the lines
/// of the edges opposite the active node `a`. If neither end of the blade
/// moves farther than this, the blade cannot reach any of those edges, so it
/// still meets the active triangles.
pub(super) fn d_max(mesh: &SurfaceMesh, a: VertexId, blade: Blade) -> f64 {
    let d1 = blade.tip - blade.head;
    let mut best = f64::INFINITY;
    for h in mesh.outgoing(a) {
        if mesh.face(h).is_none() {
            continue;
        }
        let l = mesh.next(h);
        let p = mesh.position(mesh.origin(l));
        let q = mesh.position(mesh.target(l));
        let d2 = q - p;
        let n = d1.cross(d2);
        let r = p - blade.head;
        let dist = if n.length_squared() > 1e-24 * d1.length_squared() * d2.length_squared() {
            r.dot(n).abs() / n.length()
        } else {
            r.cross(d1).length() / d1.length().max(f64::MIN_POSITIVE)
        };
        best = best.min(dist);
    }
    best
}
