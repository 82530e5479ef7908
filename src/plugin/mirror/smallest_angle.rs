//! The smallest angle over every face of the rendered surface, kept in
//! groups of face slots, for [`SurfaceRemeshed`](crate::plugin::SurfaceRemeshed).

use crate::util::blocks::Blocks;

/// Face slots per group of [`SmallestAngle`], and groups per group above.
pub(super) const GROUP: usize = 64;

/// The smallest of the faces' smallest angles, kept over groups of face
/// slots: a face whose angle changes marks its group, and an update takes
/// the smallest again over the marked groups (64 slots each), then over their
/// groups (64 groups each), then over those few. (A search tree keyed by
/// angle, which this replaces, cost a few cache misses for each changed face
/// on a mesh of a million triangles.)
#[derive(Debug)]
pub(super) struct SmallestAngle {
    /// Per face slot: its angle (NaN for none).
    pub(super) face: Blocks<f64>,
    /// The smallest per 64 slots, and per 64 of those (NaN for none).
    pub(super) low: Blocks<f64>,
    pub(super) high: Vec<f64>,
    /// Low groups marked since the last update.
    pub(super) marked: Vec<u32>,
    /// The smallest of all, as of the last update (∞ for none).
    pub(super) smallest: f64,
}

impl Default for SmallestAngle {
    fn default() -> Self {
        Self {
            face: Blocks::default(),
            low: Blocks::default(),
            high: Vec::new(),
            marked: Vec::new(),
            smallest: f64::INFINITY,
        }
    }
}

impl SmallestAngle {
    pub(super) fn grow_to(&mut self, faces: usize) {
        self.face.grow_to(faces, f64::NAN);
        self.low.grow_to(faces.div_ceil(GROUP), f64::NAN);
        let high = self.low.len().div_ceil(GROUP);
        if self.high.len() < high {
            self.high.resize(high, f64::NAN);
        }
    }

    /// Face slot `i` (within the length grown to) has angle `a` (NaN: none).
    pub(super) fn set(&mut self, i: usize, a: f64) {
        if self.face[i].to_bits() != a.to_bits() {
            self.face[i] = a;
            self.marked.push((i / GROUP) as u32);
        }
    }

    /// The smallest of `n` slots from `start` (`f64::min` passes over NaN).
    pub(super) fn least(values: impl Fn(usize) -> f64, start: usize, n: usize) -> f64 {
        (start..start + n).map(values).fold(f64::NAN, f64::min)
    }

    pub(super) fn update(&mut self) {
        if self.marked.is_empty() {
            return;
        }
        self.marked.sort_unstable();
        self.marked.dedup();
        let mut highs: Vec<usize> = Vec::new();
        for &g in &self.marked {
            let g = g as usize;
            let n = GROUP.min(self.face.len() - g * GROUP);
            self.low[g] = Self::least(|i| self.face[i], g * GROUP, n);
            if highs.last() != Some(&(g / GROUP)) {
                highs.push(g / GROUP);
            }
        }
        self.marked.clear();
        for h in highs {
            let n = GROUP.min(self.low.len() - h * GROUP);
            self.high[h] = Self::least(|i| self.low[i], h * GROUP, n);
        }
        let least = self.high.iter().copied().fold(f64::NAN, f64::min);
        self.smallest = if least.is_nan() { f64::INFINITY } else { least };
    }
}
