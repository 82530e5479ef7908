//! Cutting a deforming surface: the reference mapping that §5.5 of the paper
//! proposes for deformable meshes. The cutters keep working on the surface's
//! **reference shape** (its rest or bind pose); each frame the surface has a
//! **deformed shape** (posed by a skeleton, bent by a solver), triangle for
//! triangle the same mesh. A blade placed against the deformed shape is
//! mapped into the reference shape through the deformed triangle it meets:
//! the affine map that takes that triangle onto its reference triangle (and
//! its unit normal onto the reference unit normal), so the mapped blade
//! meets the reference triangle at the same barycentric point, at the same
//! angle to it. The cut made on the reference shape is then shown deformed
//! by the maps the other way.

use crate::geom::bvh::{Aabb, Bvh};
use crate::geom::{closest_point_on_triangle, segment_triangle_intersection};
use glam::{DAffine3, DMat3, DVec3};

/// The affine map taking triangle `from` onto triangle `to`: corners onto
/// corners, and the unit normal of `from` onto the unit normal of `to`
/// (`None` for a degenerate triangle).
pub fn triangle_map(from: [DVec3; 3], to: [DVec3; 3]) -> Option<DAffine3> {
    let (e1, e2) = (from[1] - from[0], from[2] - from[0]);
    let (f1, f2) = (to[1] - to[0], to[2] - to[0]);
    let n = e1.cross(e2).try_normalize()?;
    let m = f1.cross(f2).try_normalize()?;
    let source = DMat3::from_cols(e1, e2, n);
    if source.determinant().abs() < f64::MIN_POSITIVE {
        return None;
    }
    let linear = DMat3::from_cols(f1, f2, m) * source.inverse();
    Some(DAffine3::from_mat3_translation(
        linear,
        to[0] - linear * from[0],
    ))
}

/// A surface's reference and deformed shapes, triangle for triangle, with
/// the deformed triangles in a bounding-volume hierarchy.
#[derive(Debug)]
pub struct Deformation {
    reference: Vec<[DVec3; 3]>,
    deformed: Vec<[DVec3; 3]>,
    bvh: Bvh,
    size: f64,
}

impl Deformation {
    /// The deformation taking triangle `t` of `reference` to triangle `t`
    /// of `deformed` (the same length).
    pub fn new(reference: Vec<[DVec3; 3]>, deformed: Vec<[DVec3; 3]>) -> Self {
        assert_eq!(
            reference.len(),
            deformed.len(),
            "bevy_incision bug: a deformation of another mesh"
        );
        let items: Vec<(u32, Aabb)> = deformed
            .iter()
            .enumerate()
            .map(|(i, t)| (i as u32, Aabb::around(t)))
            .collect();
        let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
        for p in deformed.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        Self {
            bvh: Bvh::build(0.0, &items),
            size: (hi - lo).length().max(f64::MIN_POSITIVE),
            reference,
            deformed,
        }
    }

    /// How many triangles it has.
    pub fn len(&self) -> usize {
        self.deformed.len()
    }

    /// Whether it has none.
    pub fn is_empty(&self) -> bool {
        self.deformed.is_empty()
    }

    /// The map from the reference shape to the deformed one over triangle
    /// `t` (the identity for a degenerate triangle).
    pub fn forward(&self, t: usize) -> DAffine3 {
        triangle_map(self.reference[t], self.deformed[t]).unwrap_or(DAffine3::IDENTITY)
    }

    /// The map from the deformed shape back to the reference one over
    /// triangle `t`.
    pub fn backward(&self, t: usize) -> DAffine3 {
        triangle_map(self.deformed[t], self.reference[t]).unwrap_or(DAffine3::IDENTITY)
    }

    /// The deformed triangle a blade from `head` to `tip` meets nearest its
    /// tip, or else the deformed triangle nearest the tip.
    pub fn triangle_met(&self, head: DVec3, tip: DVec3) -> Option<usize> {
        if !(head.is_finite() && tip.is_finite()) || self.deformed.is_empty() {
            return None;
        }
        let mut best: Option<(f64, usize)> = None;
        self.bvh.query_hull(&[head, tip], |i| {
            let [a, b, c] = self.deformed[i as usize];
            if let Some(hit) = segment_triangle_intersection(head, tip, a, b, c) {
                // Nearest the tip: the largest parameter from the head.
                if best.is_none_or(|(t, _)| hit.t > t) {
                    best = Some((hit.t, i as usize));
                }
            }
        });
        if let Some((_, t)) = best {
            return Some(t);
        }
        let mut r = 1e-3 * self.size;
        loop {
            let mut nearest: Option<(f64, usize)> = None;
            self.bvh.query(Aabb::around(&[tip]).grown(r), |i| {
                let [a, b, c] = self.deformed[i as usize];
                let d = closest_point_on_triangle(tip, a, b, c).0.distance(tip);
                if nearest.is_none_or(|(e, _)| d < e) {
                    nearest = Some((d, i as usize));
                }
            });
            match nearest {
                Some((d, t)) if d <= r => return Some(t),
                // Far from the surface: the nearest of all.
                _ if r > 4.0 * self.size => {
                    return (0..self.deformed.len()).min_by(|&i, &j| {
                        let d = |t: usize| {
                            let [a, b, c] = self.deformed[t];
                            closest_point_on_triangle(tip, a, b, c).0.distance(tip)
                        };
                        d(i).total_cmp(&d(j))
                    });
                }
                _ => r *= 4.0,
            }
        }
    }

    /// A blade placed against the deformed shape, in the reference shape:
    /// both ends mapped back through the triangle it meets ([`Deformation::
    /// triangle_met`]); as it is if it meets none (an empty or unusable
    /// deformation, a non-finite blade).
    pub fn blade_to_reference(&self, head: DVec3, tip: DVec3) -> (DVec3, DVec3) {
        match self.triangle_met(head, tip) {
            Some(t) => {
                let back = self.backward(t);
                (back.transform_point3(head), back.transform_point3(tip))
            }
            None => (head, tip),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> [DVec3; 3] {
        [DVec3::ZERO, DVec3::X, DVec3::Y]
    }

    #[test]
    fn a_triangle_map_takes_corners_to_corners_and_normal_to_normal() {
        let to = [
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(1.0, 4.0, 3.0),
            DVec3::new(1.0, 2.0, 5.0),
        ];
        let m = triangle_map(tri(), to).unwrap();
        for (p, q) in tri().into_iter().zip(to) {
            assert!(m.transform_point3(p).distance(q) < 1e-12);
        }
        let n = m.transform_vector3(DVec3::Z);
        assert!((n - DVec3::X).length() < 1e-12, "{n}");
        assert!(triangle_map([DVec3::ZERO, DVec3::X, DVec3::X * 2.0], tri()).is_none());
    }

    #[test]
    fn a_blade_across_a_moved_triangle_maps_to_one_across_the_reference() {
        // The triangle lifted by 5 and turned a quarter about x.
        let turn = glam::DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let moved = tri().map(|p| turn * p + DVec3::Z * 5.0);
        let d = Deformation::new(vec![tri()], vec![moved]);
        let point = turn * DVec3::new(0.25, 0.25, 0.0) + DVec3::Z * 5.0;
        let normal = turn * DVec3::Z;
        let (h, t) = d.blade_to_reference(point + normal, point - normal * 0.5);
        assert!(h.distance(DVec3::new(0.25, 0.25, 1.0)) < 1e-12, "{h}");
        assert!(t.distance(DVec3::new(0.25, 0.25, -0.5)) < 1e-12, "{t}");
        // A blade beside it maps through the nearest triangle.
        assert_eq!(
            d.triangle_met(point + DVec3::X * 9.0, point + DVec3::X * 8.0),
            Some(0)
        );
        assert_eq!(d.triangle_met(DVec3::NAN, point), None);
    }
}
