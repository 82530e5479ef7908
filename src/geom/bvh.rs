//! A dynamic bounding-volume hierarchy (an AABB tree in the manner of Box2D's
//! dynamic tree): leaves are inserted, moved and removed one at a time, each
//! in O(log n) for a balanced tree, so a scalpel step that changes a few
//! triangles updates only those. Leaf boxes are stored *fattened* by a margin
//! so that small moves (the active node following the scalpel) usually need
//! no tree update at all; a leaf moved a little farther stays in its place if
//! an ancestor a few levels up still holds it, and the boxes above are
//! refitted only as far as they change, not up to the root.

use crate::util::blocks::Blocks;
use glam::DVec3;

/// How many levels above a moved leaf [`Bvh::update`] looks for a box that
/// still holds it (a subtree of up to 2⁴ leaves) before it takes the leaf out
/// and inserts it again from the root.
const NUDGE_LEVELS: usize = 4;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The low corner.
    pub min: DVec3,
    /// The high corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box around `points`.
    pub fn around(points: &[DVec3]) -> Self {
        let mut b = Aabb {
            min: DVec3::splat(f64::INFINITY),
            max: DVec3::splat(f64::NEG_INFINITY),
        };
        for &p in points {
            b.min = b.min.min(p);
            b.max = b.max.max(p);
        }
        b
    }

    /// The smallest box holding both.
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Whether the boxes overlap (touching counts).
    pub fn overlaps(self, o: Aabb) -> bool {
        self.min.cmple(o.max).all() && o.min.cmple(self.max).all()
    }

    /// Whether `o` lies inside this box.
    pub fn contains(self, o: Aabb) -> bool {
        self.min.cmple(o.min).all() && o.max.cmple(self.max).all()
    }

    /// The box grown by `margin` on every side.
    pub fn grown(self, margin: f64) -> Aabb {
        Aabb {
            min: self.min - DVec3::splat(margin),
            max: self.max + DVec3::splat(margin),
        }
    }

    /// Whether the box meets the convex hull of `points` (at most four; see
    /// [`Hull`]).
    pub fn meets_hull(self, points: &[DVec3]) -> bool {
        Hull::new(points).meets(self)
    }

    /// Half the surface area (the cost measure for building the tree).
    pub fn half_area(self) -> f64 {
        let d = (self.max - self.min).max(DVec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// The cosine above which two separating axes count as one (about 2.6°).
const NEAR_PARALLEL: f64 = 0.999;

/// The convex hull of at most four points (a point, a segment such as a
/// blade, or the four ends of a blade's sweep, whose bilinear patch lies
/// inside their hull), ready for separating-axis tests against boxes: the
/// box's axes (the hull's own box), the crossings of every pair of points
/// with them and the normal of every three points, with the hull's extent
/// along each, worked out once. Enough for every hull of up to four points,
/// degenerate or not; an axis within about 2.6° of one already kept
/// (a sweep's four face normals are nearly one when the blade moves a
/// little) is left out, so a box just off the hull may be called met, but
/// a box the hull meets never is called apart.
#[derive(Clone, Debug)]
pub struct Hull {
    aabb: Aabb,
    /// (axis, lowest and highest projection of the points): the first
    /// `count` of at most 4 + 18.
    axes: [(DVec3, f64, f64); 22],
    count: usize,
    /// The hull's size, for the rounding margin.
    scale: f64,
}

impl Hull {
    /// The hull of `points` (the first four).
    pub fn new(points: &[DVec3]) -> Self {
        let points = &points[..points.len().min(4)];
        let aabb = Aabb::around(points);
        let mut axes = [(DVec3::ZERO, 0.0, 0.0); 22];
        let mut count = 0;
        let mut add = |axis: DVec3| {
            let length = axis.length();
            if length.is_nan() || length <= f64::MIN_POSITIVE {
                return;
            }
            let axis = axis / length;
            // An axis within a few degrees of one already tested (or of the
            // box's, which the box test covers) would separate little more:
            // skipped, the test stays conservative (it may call a box near
            // the hull met, never one the hull meets apart).
            let close = |other: DVec3| axis.dot(other).abs() > NEAR_PARALLEL;
            if axis.abs().max_element() > NEAR_PARALLEL
                || axes[..count].iter().any(|&(other, _, _)| close(other))
            {
                return;
            }
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    let d = p.dot(axis);
                    (lo.min(d), hi.max(d))
                });
            axes[count] = (axis, lo, hi);
            count += 1;
        };
        let n = points.len();
        // The face normals first: a nearly flat sweep is told from most
        // boxes by its plane.
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    add((points[j] - points[i]).cross(points[k] - points[i]));
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let e = points[j] - points[i];
                for a in [DVec3::X, DVec3::Y, DVec3::Z] {
                    add(e.cross(a));
                }
            }
        }
        let scale = points
            .iter()
            .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
        Self {
            aabb,
            axes,
            count,
            scale,
        }
    }

    /// Whether box `b` meets the hull (touching counts, with a margin of
    /// rounding).
    pub fn meets(&self, b: Aabb) -> bool {
        if !b.overlaps(self.aabb) {
            return false;
        }
        let centre = (b.min + b.max) * 0.5;
        let half = (b.max - b.min) * 0.5;
        let tol = 1e-9 * (self.scale + centre.abs().max_element() + half.max_element());
        self.axes[..self.count].iter().all(|&(axis, lo, hi)| {
            let c = centre.dot(axis);
            let r = half.dot(axis.abs());
            hi >= c - r - tol && lo <= c + r + tol
        })
    }
}

const NULL: u32 = u32::MAX;

/// A traversal stack of nodes kept on the call stack (a query allocates
/// nothing), spilling onto the heap only for a tree deeper than it holds.
struct Stack {
    top: [u32; 64],
    len: usize,
    spill: Vec<u32>,
}

impl Stack {
    fn new(root: u32) -> Self {
        let mut top = [NULL; 64];
        top[0] = root;
        Stack {
            top,
            len: 1,
            spill: Vec::new(),
        }
    }

    #[inline]
    fn push(&mut self, n: u32) {
        if self.len < self.top.len() {
            self.top[self.len] = n;
            self.len += 1;
        } else {
            self.spill.push(n);
        }
    }

    /// The last pushed (what spilled was pushed after the array filled).
    #[inline]
    fn pop(&mut self) -> Option<u32> {
        if let Some(n) = self.spill.pop() {
            return Some(n);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.top[self.len])
    }
}

#[derive(Clone, Debug)]
struct Node {
    aabb: Aabb,
    parent: u32,
    /// Children, or `[NULL, NULL]` for a leaf.
    child: [u32; 2],
    /// The leaf's payload (for example a face index).
    item: u32,
}

/// A dynamic AABB tree over items named by `u32` (face indices, say).
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    /// In blocks, so that growing never copies the tree (see
    /// [`Blocks`]).
    nodes: Blocks<Node>,
    free: Vec<u32>,
    root: u32,
    /// Leaf node of each item (`NULL` if absent).
    leaf_of: Blocks<u32>,
    margin: f64,
    len: usize,
}

impl Bvh {
    /// An empty tree whose leaves are fattened by `margin`.
    pub fn new(margin: f64) -> Self {
        Self {
            root: NULL,
            margin,
            ..Default::default()
        }
    }

    /// Reserves room for `items` more items (two nodes each), so that inserts
    /// do not allocate (a clone keeps the room).
    pub fn reserve(&mut self, items: usize) {
        self.nodes.reserve(2 * items);
        self.leaf_of.reserve(items);
    }

    /// The number of items.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the tree is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether `item` is in the tree.
    pub fn contains(&self, item: u32) -> bool {
        self.leaf_of.get(item as usize).is_some_and(|&l| l != NULL)
    }

    fn alloc(&mut self, node: Node) -> u32 {
        if let Some(i) = self.free.pop() {
            self.nodes[i as usize] = node;
            i
        } else {
            self.nodes.push(node);
            (self.nodes.len() - 1) as u32
        }
    }

    /// A tree over `items` built top-down (median splits along the longest
    /// axis): balanced, O(n log n). Later changes go through
    /// [`Bvh::insert`], [`Bvh::update`] and [`Bvh::remove`].
    pub fn build(margin: f64, items: &[(u32, Aabb)]) -> Self {
        let mut t = Self::new(margin);
        if items.is_empty() {
            return t;
        }
        t.nodes.reserve(2 * items.len());
        let max_item = items.iter().map(|&(i, _)| i).max().unwrap_or(0);
        t.leaf_of.grow_to(max_item as usize + 1, NULL);
        let mut work: Vec<(u32, Aabb, DVec3)> = items
            .iter()
            .map(|&(i, b)| (i, b.grown(margin), (b.min + b.max) * 0.5))
            .collect();
        t.len = work.len();
        t.root = t.build_range(&mut work, NULL);
        t
    }

    fn build_range(&mut self, work: &mut [(u32, Aabb, DVec3)], parent: u32) -> u32 {
        if work.len() == 1 {
            let (item, aabb, _) = work[0];
            let leaf = self.alloc(Node {
                aabb,
                parent,
                child: [NULL, NULL],
                item,
            });
            self.leaf_of[item as usize] = leaf;
            return leaf;
        }
        let centres = Aabb::around(&work.iter().map(|w| w.2).collect::<Vec<_>>());
        let ext = centres.max - centres.min;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = work.len() / 2;
        work.select_nth_unstable_by(mid, |a, b| a.2[axis].total_cmp(&b.2[axis]));
        let node = self.alloc(Node {
            aabb: work[0].1,
            parent,
            child: [NULL, NULL],
            item: NULL,
        });
        let (lo, hi) = work.split_at_mut(mid);
        let c0 = self.build_range(lo, node);
        let c1 = self.build_range(hi, node);
        let aabb = self.nodes[c0 as usize]
            .aabb
            .union(self.nodes[c1 as usize].aabb);
        let n = &mut self.nodes[node as usize];
        n.child = [c0, c1];
        n.aabb = aabb;
        node
    }

    /// Inserts `item` with box `aabb`, or moves it there if present.
    pub fn insert(&mut self, item: u32, aabb: Aabb) {
        if self.contains(item) {
            self.update(item, aabb);
            return;
        }
        if self.leaf_of.len() <= item as usize {
            self.leaf_of.grow_to(item as usize + 1, NULL);
        }
        let leaf = self.alloc(Node {
            aabb: aabb.grown(self.margin),
            parent: NULL,
            child: [NULL, NULL],
            item,
        });
        self.leaf_of[item as usize] = leaf;
        self.len += 1;
        self.insert_leaf(leaf);
    }

    /// Moves `item` to box `aabb`; nothing changes while it stays inside its
    /// fattened box. Inserts it if absent.
    pub fn update(&mut self, item: u32, aabb: Aabb) {
        if !self.contains(item) {
            self.insert(item, aabb);
            return;
        }
        let leaf = self.leaf_of[item as usize];
        if self.nodes[leaf as usize].aabb.contains(aabb) {
            return;
        }
        let fat = aabb.grown(self.margin);
        // A box nudged within the region of a near ancestor (a face whose
        // corner moved a little) stays where it is in the tree: only the
        // boxes below that ancestor are refitted, instead of a removal and a
        // descent from the root.
        let parent = self.nodes[leaf as usize].parent;
        let mut n = parent;
        for _ in 0..NUDGE_LEVELS {
            if n == NULL {
                break;
            }
            if self.nodes[n as usize].aabb.contains(fat) {
                self.nodes[leaf as usize].aabb = fat;
                self.refit(parent);
                return;
            }
            n = self.nodes[n as usize].parent;
        }
        self.remove_leaf(leaf);
        self.nodes[leaf as usize].aabb = fat;
        self.insert_leaf(leaf);
    }

    /// Removes `item` if present.
    pub fn remove(&mut self, item: u32) {
        if !self.contains(item) {
            return;
        }
        let leaf = self.leaf_of[item as usize];
        self.remove_leaf(leaf);
        self.free.push(leaf);
        self.leaf_of[item as usize] = NULL;
        self.len -= 1;
    }

    /// Calls `f` with every item whose (fattened) box overlaps `aabb`.
    pub fn query(&self, aabb: Aabb, mut f: impl FnMut(u32)) {
        self.any(aabb, |i| {
            f(i);
            false
        });
    }

    /// Whether `f` holds for some item whose (fattened) box overlaps `aabb`,
    /// asked of them in [`Bvh::query`]'s order (the tree's, depth first)
    /// until one does.
    pub fn any(&self, aabb: Aabb, mut f: impl FnMut(u32) -> bool) -> bool {
        if self.root == NULL {
            return false;
        }
        let mut stack = Stack::new(self.root);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !node.aabb.overlaps(aabb) {
                continue;
            }
            if node.child[0] == NULL {
                if f(node.item) {
                    return true;
                }
            } else {
                stack.push(node.child[0]);
                stack.push(node.child[1]);
            }
        }
        false
    }

    /// Calls `f` with every item whose (fattened) box meets the convex hull
    /// of `points` ([`Aabb::meets_hull`]): for a long blade or a long sweep,
    /// far fewer than the items whose boxes meet the hull's box, so that a
    /// scalpel jumping across a large mesh costs what it passes near, not the
    /// area of its bounding box.
    pub fn query_hull(&self, points: &[DVec3], mut f: impl FnMut(u32)) {
        if self.root == NULL {
            return;
        }
        let hull = Hull::new(points);
        let mut stack = Stack::new(self.root);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !hull.meets(node.aabb) {
                continue;
            }
            if node.child[0] == NULL {
                f(node.item);
            } else {
                stack.push(node.child[0]);
                stack.push(node.child[1]);
            }
        }
    }

    /// The tree's height (0 for a single leaf), for tests of its balance.
    pub fn height(&self) -> usize {
        fn h(t: &Bvh, n: u32) -> usize {
            let node = &t.nodes[n as usize];
            if node.child[0] == NULL {
                0
            } else {
                1 + h(t, node.child[0]).max(h(t, node.child[1]))
            }
        }
        if self.root == NULL {
            0
        } else {
            h(self, self.root)
        }
    }

    fn insert_leaf(&mut self, leaf: u32) {
        if self.root == NULL {
            self.root = leaf;
            self.nodes[leaf as usize].parent = NULL;
            return;
        }
        // Descend toward the sibling that grows the least (surface-area heuristic).
        let b = self.nodes[leaf as usize].aabb;
        let mut n = self.root;
        while self.nodes[n as usize].child[0] != NULL {
            let node = &self.nodes[n as usize];
            let area = node.aabb.half_area();
            let combined = node.aabb.union(b).half_area();
            let cost_here = 2.0 * combined;
            let inherit = 2.0 * (combined - area);
            let cost = |c: u32| {
                let cb = self.nodes[c as usize].aabb;
                let grown = cb.union(b).half_area();
                if self.nodes[c as usize].child[0] == NULL {
                    grown + inherit
                } else {
                    grown - cb.half_area() + inherit
                }
            };
            let (c0, c1) = (node.child[0], node.child[1]);
            let (k0, k1) = (cost(c0), cost(c1));
            if cost_here < k0 && cost_here < k1 {
                break;
            }
            n = if k0 <= k1 { c0 } else { c1 };
        }
        let sibling = n;
        let old_parent = self.nodes[sibling as usize].parent;
        let parent = self.alloc(Node {
            aabb: self.nodes[sibling as usize].aabb.union(b),
            parent: old_parent,
            child: [sibling, leaf],
            item: NULL,
        });
        self.nodes[sibling as usize].parent = parent;
        self.nodes[leaf as usize].parent = parent;
        if old_parent == NULL {
            self.root = parent;
        } else {
            let p = &mut self.nodes[old_parent as usize];
            if p.child[0] == sibling {
                p.child[0] = parent;
            } else {
                p.child[1] = parent;
            }
        }
        // The new parent's box is the union of its children already.
        self.refit(old_parent);
    }

    fn remove_leaf(&mut self, leaf: u32) {
        if leaf == self.root {
            self.root = NULL;
            return;
        }
        let parent = self.nodes[leaf as usize].parent;
        let grand = self.nodes[parent as usize].parent;
        let [c0, c1] = self.nodes[parent as usize].child;
        let sibling = if c0 == leaf { c1 } else { c0 };
        if grand == NULL {
            self.root = sibling;
            self.nodes[sibling as usize].parent = NULL;
        } else {
            let g = &mut self.nodes[grand as usize];
            if g.child[0] == parent {
                g.child[0] = sibling;
            } else {
                g.child[1] = sibling;
            }
            self.nodes[sibling as usize].parent = grand;
            self.refit(grand);
        }
        self.free.push(parent);
    }

    /// Makes the boxes of `n` and its ancestors the unions of their
    /// children's again, stopping at the first that does not change (every
    /// box above it is then a union of unchanged boxes): a leaf moved or
    /// added deep in a large tree touches the few levels whose boxes it
    /// changes, not all of them up to the root.
    fn refit(&mut self, mut n: u32) {
        while n != NULL {
            let [c0, c1] = self.nodes[n as usize].child;
            let b = self.nodes[c0 as usize]
                .aabb
                .union(self.nodes[c1 as usize].aabb);
            if self.nodes[n as usize].aabb == b {
                return;
            }
            self.nodes[n as usize].aabb = b;
            n = self.nodes[n as usize].parent;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::SplitMix64;

    fn random_box(rng: &mut SplitMix64) -> Aabb {
        let c = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 10.0;
        let h = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 0.3;
        Aabb {
            min: c - h,
            max: c + h,
        }
    }

    fn brute(boxes: &[Option<Aabb>], q: Aabb) -> Vec<u32> {
        (0..boxes.len() as u32)
            .filter(|&i| boxes[i as usize].is_some_and(|b| b.overlaps(q)))
            .collect()
    }

    /// `n` random boxes, numbered in order, and a tree over them (margin
    /// 0.05), with the generator that made them.
    fn random_tree(seed: u64, n: usize) -> (Vec<Option<Aabb>>, Bvh, SplitMix64) {
        let mut rng = SplitMix64(seed);
        let boxes: Vec<Option<Aabb>> = (0..n).map(|_| Some(random_box(&mut rng))).collect();
        let items: Vec<(u32, Aabb)> = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, b.unwrap()))
            .collect();
        (boxes, Bvh::build(0.05, &items), rng)
    }

    #[test]
    fn queries_find_every_overlapping_item_through_inserts_moves_and_removals() {
        let (mut boxes, mut t, mut rng) = random_tree(3, 500);
        for round in 0..3000 {
            let i = (rng.next_u64() % 600) as usize;
            if i >= boxes.len() {
                boxes.resize(i + 1, None);
            }
            match rng.next_u64() % 3 {
                0 => {
                    t.remove(i as u32);
                    boxes[i] = None;
                }
                _ => {
                    let b = random_box(&mut rng);
                    t.insert(i as u32, b);
                    boxes[i] = Some(b);
                }
            }
            if round % 10 == 0 {
                let q = random_box(&mut rng).grown(1.0);
                let mut got = Vec::new();
                t.query(q, |x| got.push(x));
                got.sort();
                // The tree may also report items whose fattened box overlaps.
                for want in brute(&boxes, q) {
                    assert!(got.binary_search(&want).is_ok(), "missed {want}");
                }
                for g in &got {
                    assert!(
                        boxes[*g as usize].is_some_and(|b| b.grown(0.05).overlaps(q)),
                        "stale {g}"
                    );
                }
            }
        }
        assert_eq!(t.len(), boxes.iter().filter(|b| b.is_some()).count());
    }

    /// Every internal box is exactly the union of its children's (what
    /// [`Bvh::refit`]'s early stop relies on), and every leaf holds its
    /// item's box.
    fn assert_tight(t: &Bvh, boxes: &[Option<Aabb>]) {
        let mut stack = vec![t.root];
        while let Some(n) = stack.pop() {
            if n == NULL {
                continue;
            }
            let node = &t.nodes[n as usize];
            if node.child[0] == NULL {
                let b = boxes[node.item as usize].expect("a leaf of a live item");
                assert!(node.aabb.contains(b), "leaf {} misses its box", node.item);
                continue;
            }
            let [c0, c1] = node.child;
            assert_eq!(t.nodes[c0 as usize].parent, n);
            assert_eq!(t.nodes[c1 as usize].parent, n);
            let union = t.nodes[c0 as usize].aabb.union(t.nodes[c1 as usize].aabb);
            assert_eq!(
                node.aabb, union,
                "node {n} is not the union of its children"
            );
            stack.extend([c0, c1]);
        }
    }

    /// Small moves (a box nudged past its margin, as a relaxed node's
    /// triangles are) and large ones, mixed with removals: the boxes stay the
    /// exact unions of their children and queries find every item.
    #[test]
    fn moved_boxes_keep_every_internal_box_the_union_of_its_children() {
        let (mut boxes, mut t, mut rng) = random_tree(11, 400);
        assert_tight(&t, &boxes);
        for round in 0..4000 {
            let i = (rng.next_u64() % 400) as usize;
            match (rng.next_u64() % 10, boxes[i]) {
                (0, _) => {
                    t.remove(i as u32);
                    boxes[i] = None;
                }
                (1, _) | (_, None) => {
                    let b = random_box(&mut rng);
                    t.update(i as u32, b);
                    boxes[i] = Some(b);
                }
                (_, Some(b)) => {
                    let d = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) - 0.5;
                    let moved = Aabb {
                        min: b.min + d * 0.2,
                        max: b.max + d * 0.2,
                    };
                    t.update(i as u32, moved);
                    boxes[i] = Some(moved);
                }
            }
            if round % 50 == 0 {
                assert_tight(&t, &boxes);
                let q = random_box(&mut rng).grown(0.5);
                let mut got = Vec::new();
                t.query(q, |x| got.push(x));
                got.sort();
                assert_eq!(
                    brute(&boxes, q)
                        .into_iter()
                        .filter(|w| got.binary_search(w).is_err())
                        .count(),
                    0,
                    "a query missed an item"
                );
            }
        }
        assert_tight(&t, &boxes);
    }

    #[test]
    fn any_holds_exactly_when_some_item_a_query_reports_passes() {
        let mut rng = SplitMix64(5);
        let items: Vec<(u32, Aabb)> = (0..300).map(|i| (i, random_box(&mut rng))).collect();
        let t = Bvh::build(0.0, &items);
        let mut held = 0;
        for _ in 0..200 {
            let q = random_box(&mut rng).grown(2.0);
            let cut = rng.next_u64() % 300;
            let mut want = false;
            t.query(q, |i| want |= u64::from(i) % 300 > cut && i % 3 == 0);
            let mut asked = 0;
            let got = t.any(q, |i| {
                asked += 1;
                u64::from(i) % 300 > cut && i % 3 == 0
            });
            assert_eq!(got, want);
            held += usize::from(got);
            let mut reported = 0;
            t.query(q, |_| reported += 1);
            assert!(asked <= reported);
        }
        assert!(held > 0 && held < 200, "both answers are tested: {held}");
    }

    #[test]
    fn a_traversal_stack_deeper_than_its_array_pops_in_last_in_first_out_order() {
        let mut s = Stack::new(0);
        for n in 1..200 {
            s.push(n);
        }
        for n in (0..200).rev() {
            assert_eq!(s.pop(), Some(n));
        }
        assert_eq!(s.pop(), None);
    }

    /// Whether the hull of `points` meets the box, by sampling: a point of
    /// the hull (a random convex combination) inside the box.
    fn sampled_meet(points: &[DVec3], b: Aabb, rng: &mut SplitMix64) -> bool {
        (0..4000).any(|_| {
            let w: Vec<f64> = points.iter().map(|_| rng.next_f64().powi(3)).collect();
            let sum: f64 = w.iter().sum();
            let p = points
                .iter()
                .zip(&w)
                .fold(DVec3::ZERO, |acc, (p, w)| acc + *p * (*w / sum));
            b.contains(Aabb { min: p, max: p })
        })
    }

    #[test]
    fn a_hull_query_finds_every_box_a_point_of_the_hull_lies_in_and_skips_far_ones() {
        let mut rng = SplitMix64(17);
        let boxes: Vec<Aabb> = (0..400).map(|_| random_box(&mut rng)).collect();
        let items: Vec<(u32, Aabb)> = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, *b))
            .collect();
        let t = Bvh::build(0.0, &items);
        let mut pruned = 0;
        for round in 0..300 {
            let n = 1 + round % 4;
            let mut points: Vec<DVec3> = (0..n)
                .map(|_| DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 10.0)
                .collect();
            if round % 7 == 0 && n == 4 {
                // A flat sweep: the four points in one plane.
                points[3] =
                    points[0] + (points[1] - points[0]) * 0.7 + (points[2] - points[0]) * 0.4;
            }
            let mut got = Vec::new();
            t.query_hull(&points, |x| got.push(x));
            got.sort();
            let mut near = Vec::new();
            t.query(Aabb::around(&points), |x| near.push(x));
            pruned += near.len() - got.len();
            for (i, b) in boxes.iter().enumerate() {
                if sampled_meet(&points, *b, &mut rng) {
                    assert!(
                        got.binary_search(&(i as u32)).is_ok(),
                        "round {round}: missed {i}"
                    );
                }
            }
            for &g in &got {
                assert!(boxes[g as usize].overlaps(Aabb::around(&points)));
            }
        }
        assert!(
            pruned > 1000,
            "the hull test prunes boxes its box holds: {pruned}"
        );
    }

    #[test]
    fn a_box_far_off_a_long_diagonal_blade_is_not_met_though_the_blades_box_holds_it() {
        let blade = [DVec3::ZERO, DVec3::splat(10.0)];
        let corner = Aabb {
            min: DVec3::new(8.0, 0.0, 0.0),
            max: DVec3::new(9.0, 1.0, 1.0),
        };
        let on = Aabb {
            min: DVec3::splat(4.0),
            max: DVec3::splat(4.5),
        };
        assert!(!corner.meets_hull(&blade));
        assert!(on.meets_hull(&blade));
        // Touching counts.
        let touching = Aabb {
            min: DVec3::splat(10.0),
            max: DVec3::splat(11.0),
        };
        assert!(touching.meets_hull(&blade));
    }

    #[test]
    fn a_bulk_built_tree_is_balanced() {
        let items: Vec<(u32, Aabb)> = (0..100_000u32)
            .map(|i| {
                let c = DVec3::new((i % 317) as f64, (i / 317) as f64, 0.0);
                (
                    i,
                    Aabb {
                        min: c,
                        max: c + DVec3::ONE,
                    },
                )
            })
            .collect();
        let t = Bvh::build(0.0, &items);
        // log2(100,000) ≈ 17.
        assert!(t.height() <= 18, "height {}", t.height());
    }
}
