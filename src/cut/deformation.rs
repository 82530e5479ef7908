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

/// Linear blend skinning of a surface's reference shape (its bind pose),
/// posed each frame by its joints, for the reference mapping of a skinned
/// surface without posing all of it: a static hierarchy over the reference
/// triangles keeps, per node, its bind-pose box and the joints that weigh on
/// its vertices. A posed vertex is a weighted mean of its rest position moved
/// by each of its joints, so it lies in the box that bounds the node's box
/// moved by each of the node's joints; a blade's candidate triangles are
/// found through those moved boxes, and only they are posed. A frame costs
/// what the blade is near, not the size of the mesh.
#[derive(Debug)]
pub struct Skin {
    rest: Vec<DVec3>,
    /// Per vertex: up to four (joint, weight), the weights summing to 1.
    influence: Vec<[(u16, f64); 4]>,
    triangles: Vec<[u32; 3]>,
    nodes: Vec<SkinNode>,
    /// The triangles in the order of the leaves.
    order: Vec<u32>,
    /// The nodes' joint lists, one after the other.
    lists: Vec<u16>,
    /// One more than the largest joint used.
    joints: usize,
}

#[derive(Clone, Copy, Debug)]
struct SkinNode {
    bind: Aabb,
    /// Its joints: `lists[joints.0..joints.1]`.
    joints: (u32, u32),
    /// Its children, or none for a leaf of `order[range.0..range.1]`.
    children: Option<(u32, u32)>,
    range: (u32, u32),
}

/// Triangles per leaf of a [`Skin`]'s hierarchy.
const SKIN_LEAF: usize = 4;

impl Skin {
    /// The skin of the reference shape with vertices `rest`, each with up to
    /// four `joints` and their `weights`, and `triangles` (vertex indices).
    /// `None` if the lengths differ, a triangle names a missing vertex, or a
    /// vertex's weights are negative, not finite or sum to less than ½ (such
    /// a skin is not a weighted mean; the caller poses it whole instead).
    /// Weights are normalised to sum to 1.
    pub fn new(
        rest: Vec<DVec3>,
        joints: &[[u16; 4]],
        weights: &[[f32; 4]],
        triangles: Vec<[u32; 3]>,
    ) -> Option<Self> {
        let n = rest.len();
        if joints.len() != n || weights.len() != n {
            return None;
        }
        if triangles.iter().flatten().any(|&i| i as usize >= n) {
            return None;
        }
        let mut influence = Vec::with_capacity(n);
        let mut most = 0usize;
        for (j, w) in joints.iter().zip(weights) {
            if w.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return None;
            }
            let sum: f64 = w.iter().map(|&x| x as f64).sum();
            if sum < 0.5 {
                return None;
            }
            let mut out = [(0u16, 0.0f64); 4];
            for k in 0..4 {
                out[k] = (j[k], w[k] as f64 / sum);
                if w[k] > 0.0 {
                    most = most.max(j[k] as usize + 1);
                }
            }
            influence.push(out);
        }
        let mut skin = Skin {
            rest,
            influence,
            triangles,
            nodes: Vec::new(),
            order: Vec::new(),
            lists: Vec::new(),
            joints: most,
        };
        skin.order = (0..skin.triangles.len() as u32).collect();
        if !skin.order.is_empty() {
            let mut order = std::mem::take(&mut skin.order);
            skin.build(&mut order, 0);
            skin.order = order;
        }
        Some(skin)
    }

    /// Builds the node over `order[..]` (which starts at `start` in the
    /// whole order) and returns its number; children come after it.
    fn build(&mut self, order: &mut [u32], start: usize) -> u32 {
        let me = self.nodes.len() as u32;
        let range = (start as u32, (start + order.len()) as u32);
        let corners = |t: u32| self.triangles[t as usize].map(|i| self.rest[i as usize]);
        let bind = order
            .iter()
            .fold(None::<Aabb>, |b, &t| {
                let tb = Aabb::around(&corners(t));
                Some(b.map_or(tb, |b| b.union(tb)))
            })
            .expect("a node has triangles");
        self.nodes.push(SkinNode {
            bind,
            joints: (0, 0),
            children: None,
            range,
        });
        let joints = if order.len() <= SKIN_LEAF {
            let mut js: Vec<u16> = order
                .iter()
                .flat_map(|&t| self.triangles[t as usize])
                .flat_map(|v| self.influence[v as usize])
                .filter(|&(_, w)| w > 0.0)
                .map(|(j, _)| j)
                .collect();
            js.sort_unstable();
            js.dedup();
            js
        } else {
            // Split at the median centroid along the widest axis.
            let centroid = |t: u32| {
                let [a, b, c] = corners(t);
                (a + b + c) / 3.0
            };
            let cb = Aabb::around(&order.iter().map(|&t| centroid(t)).collect::<Vec<_>>());
            let d = cb.max - cb.min;
            let axis = if d.x >= d.y && d.x >= d.z {
                0
            } else if d.y >= d.z {
                1
            } else {
                2
            };
            let mid = order.len() / 2;
            order.select_nth_unstable_by(mid, |&a, &b| {
                centroid(a)[axis].total_cmp(&centroid(b)[axis])
            });
            let (lo, hi) = order.split_at_mut(mid);
            let l = self.build(lo, start);
            let r = self.build(hi, start + mid);
            self.nodes[me as usize].children = Some((l, r));
            let (a, b) = (self.nodes[l as usize].joints, self.nodes[r as usize].joints);
            let mut js: Vec<u16> = self.lists[a.0 as usize..a.1 as usize]
                .iter()
                .chain(&self.lists[b.0 as usize..b.1 as usize])
                .copied()
                .collect();
            js.sort_unstable();
            js.dedup();
            js
        };
        let from = self.lists.len() as u32;
        self.lists.extend(joints);
        self.nodes[me as usize].joints = (from, self.lists.len() as u32);
        me
    }

    /// How many triangles it has.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether it has none.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Whether `pose` (one transform per joint: the joint's pose times its
    /// inverse bind pose) poses every joint the skin uses.
    pub fn poses_all(&self, pose: &[DAffine3]) -> bool {
        pose.len() >= self.joints && pose.iter().all(|m| m.is_finite())
    }

    /// Vertex `v` posed.
    pub fn posed_vertex(&self, pose: &[DAffine3], v: u32) -> DVec3 {
        let p = self.rest[v as usize];
        self.influence[v as usize]
            .iter()
            .filter(|&&(_, w)| w > 0.0)
            .map(|&(j, w)| pose[j as usize].transform_point3(p) * w)
            .sum()
    }

    /// Triangle `t` posed.
    pub fn posed_triangle(&self, pose: &[DAffine3], t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|v| self.posed_vertex(pose, v))
    }

    /// Triangle `t` in the reference shape.
    pub fn reference_triangle(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|v| self.rest[v as usize])
    }

    /// A box holding node `n` posed: its bind box moved by each of its
    /// joints.
    fn posed_box(&self, pose: &[DAffine3], n: &SkinNode) -> Aabb {
        let centre = (n.bind.min + n.bind.max) * 0.5;
        let half = (n.bind.max - n.bind.min) * 0.5;
        let mut out: Option<Aabb> = None;
        for &j in &self.lists[n.joints.0 as usize..n.joints.1 as usize] {
            let m = pose[j as usize];
            let c = m.transform_point3(centre);
            let a = m.matrix3;
            let abs = glam::DMat3::from_cols(a.x_axis.abs(), a.y_axis.abs(), a.z_axis.abs());
            let h = abs * half;
            let b = Aabb {
                min: c - h,
                max: c + h,
            };
            out = Some(out.map_or(b, |o| o.union(b)));
        }
        out.unwrap_or(n.bind)
    }

    /// The posed triangle a blade from `head` to `tip` meets nearest its tip,
    /// or else the posed triangle nearest the tip (`None` for an empty skin,
    /// a pose that misses a joint, or a non-finite blade).
    pub fn triangle_met(&self, pose: &[DAffine3], head: DVec3, tip: DVec3) -> Option<usize> {
        if self.nodes.is_empty() || !self.poses_all(pose) || !(head.is_finite() && tip.is_finite())
        {
            return None;
        }
        let hull = crate::geom::bvh::Hull::new(&[head, tip]);
        let mut best: Option<(f64, usize)> = None;
        let mut stack = vec![0u32];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if !hull.meets(self.posed_box(pose, n)) {
                continue;
            }
            match n.children {
                Some((l, r)) => stack.extend([l, r]),
                None => {
                    for &t in &self.order[n.range.0 as usize..n.range.1 as usize] {
                        let [a, b, c] = self.posed_triangle(pose, t as usize);
                        if let Some(hit) = segment_triangle_intersection(head, tip, a, b, c)
                            && best.is_none_or(|(bt, _)| hit.t > bt)
                        {
                            best = Some((hit.t, t as usize));
                        }
                    }
                }
            }
        }
        if let Some((_, t)) = best {
            return Some(t);
        }
        // The nearest posed triangle: best first, by the distance to each
        // node's posed box.
        let mut heap = std::collections::BinaryHeap::new();
        let key = |d: f64| std::cmp::Reverse(d.to_bits());
        heap.push((key(0.0), 0u32));
        let mut nearest: Option<(f64, usize)> = None;
        while let Some((std::cmp::Reverse(bits), i)) = heap.pop() {
            let bound = f64::from_bits(bits);
            if nearest.is_some_and(|(d, _)| d <= bound) {
                break;
            }
            let n = &self.nodes[i as usize];
            match n.children {
                Some((l, r)) => {
                    for k in [l, r] {
                        let b = self.posed_box(pose, &self.nodes[k as usize]);
                        let d = (b.min - tip).max(tip - b.max).max(DVec3::ZERO).length();
                        heap.push((key(d), k));
                    }
                }
                None => {
                    for &t in &self.order[n.range.0 as usize..n.range.1 as usize] {
                        let [a, b, c] = self.posed_triangle(pose, t as usize);
                        let d = closest_point_on_triangle(tip, a, b, c).0.distance(tip);
                        if nearest.is_none_or(|(e, _)| d < e) {
                            nearest = Some((d, t as usize));
                        }
                    }
                }
            }
        }
        nearest.map(|(_, t)| t)
    }

    /// A blade placed against the posed skin, in the reference shape: both
    /// ends mapped back through the posed triangle it meets
    /// ([`Skin::triangle_met`]); as it is if there is none.
    pub fn blade_to_reference(&self, pose: &[DAffine3], head: DVec3, tip: DVec3) -> (DVec3, DVec3) {
        match self.triangle_met(pose, head, tip) {
            Some(t) => {
                let back = triangle_map(self.posed_triangle(pose, t), self.reference_triangle(t))
                    .unwrap_or(DAffine3::IDENTITY);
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

    /// A strip of quads along x from 0 to 4, skinned to two joints: joint 1's
    /// weight rises from 0 at x = 1.5 to 1 at x = 2.5.
    /// Rest positions, joints, weights and triangles.
    type Strip = (Vec<DVec3>, Vec<[u16; 4]>, Vec<[f32; 4]>, Vec<[u32; 3]>);

    fn strip() -> Strip {
        let (nx, ny) = (80, 6);
        let mut rest = Vec::new();
        let mut joints = Vec::new();
        let mut weights = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let x = 4.0 * i as f64 / nx as f64;
                rest.push(DVec3::new(x, j as f64 / ny as f64, 0.0));
                let w1 = ((x - 1.5) / 1.0).clamp(0.0, 1.0) as f32;
                joints.push([0, 1, 0, 0]);
                weights.push([1.0 - w1, w1, 0.0, 0.0]);
            }
        }
        let mut triangles = Vec::new();
        let at = |i: u32, j: u32| j * (nx + 1) + i;
        for j in 0..ny {
            for i in 0..nx {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        (rest, joints, weights, triangles)
    }

    #[test]
    fn a_skin_finds_the_posed_triangle_a_blade_meets_as_posing_every_triangle_would() {
        let (rest, joints, weights, triangles) = strip();
        let skin = Skin::new(rest, &joints, &weights, triangles).unwrap();
        let mut rng = crate::mesh::generate::SplitMix64(5);
        for round in 0..60 {
            // Joint 1 turned about the y axis at x = 2 by up to ±80°, and
            // the whole lifted.
            let angle = (rng.next_f64() - 0.5) * 2.8;
            let lift = DAffine3::from_translation(DVec3::new(0.0, 0.0, rng.next_f64()));
            let elbow = DAffine3::from_translation(DVec3::X * 2.0)
                * DAffine3::from_rotation_y(angle)
                * DAffine3::from_translation(-DVec3::X * 2.0);
            let pose = [lift, lift * elbow];
            let p = skin.posed_vertex(&pose, (rng.next_u64() % skin.rest.len() as u64) as u32);
            let dir = DVec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, 1.0).normalize();
            let (head, tip) = if round % 5 == 4 {
                // Beside the skin: the nearest triangle.
                (p + DVec3::new(0.0, 3.0, 1.0), p + DVec3::new(0.0, 2.5, 0.5))
            } else {
                (p + dir * 0.3, p - dir * 0.3)
            };
            let got = skin.triangle_met(&pose, head, tip);
            // The same, every triangle posed.
            let posed: Vec<[DVec3; 3]> = (0..skin.len())
                .map(|t| skin.posed_triangle(&pose, t))
                .collect();
            let reference: Vec<[DVec3; 3]> = (0..skin.len())
                .map(|t| skin.reference_triangle(t))
                .collect();
            let whole = Deformation::new(reference, posed.clone());
            let want = whole.triangle_met(head, tip);
            let (g, w) = (got.unwrap(), want.unwrap());
            if g != w {
                // A tie (a blade through an edge or a node): as near.
                let d = |t: usize| {
                    let [a, b, c] = posed[t];
                    closest_point_on_triangle(tip, a, b, c).0.distance(tip)
                };
                let hit = |t: usize| {
                    let [a, b, c] = posed[t];
                    segment_triangle_intersection(head, tip, a, b, c).map(|h| h.t)
                };
                match (hit(g), hit(w)) {
                    (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "round {round}"),
                    (None, None) => assert!((d(g) - d(w)).abs() < 1e-9, "round {round}"),
                    other => panic!("round {round}: {other:?}"),
                }
            }
            let (h, t) = skin.blade_to_reference(&pose, head, tip);
            let (wh, wt) = whole.blade_to_reference(head, tip);
            if g == w {
                assert!(
                    h.distance(wh) < 1e-9 && t.distance(wt) < 1e-9,
                    "round {round}"
                );
            }
        }
    }

    #[test]
    fn a_skin_refuses_weights_that_are_no_mean_and_a_pose_that_misses_a_joint() {
        let (rest, joints, mut weights, triangles) = strip();
        let skin = Skin::new(rest.clone(), &joints, &weights, triangles.clone()).unwrap();
        let p = DVec3::new(3.0, 0.5, 0.0);
        assert_eq!(
            skin.triangle_met(&[DAffine3::IDENTITY], p + DVec3::Z, p - DVec3::Z),
            None,
            "joint 1 is not posed"
        );
        assert!(
            skin.triangle_met(&[DAffine3::IDENTITY; 2], p + DVec3::Z, p - DVec3::Z)
                .is_some()
        );
        weights[7] = [0.1, 0.1, 0.0, 0.0];
        assert!(Skin::new(rest.clone(), &joints, &weights, triangles.clone()).is_none());
        weights[7] = [-0.5, 1.5, 0.0, 0.0];
        assert!(Skin::new(rest, &joints, &weights, triangles).is_none());
    }
}
