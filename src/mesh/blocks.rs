//! Storage that grows in blocks: a vector whose elements live in fixed-size
//! blocks, so that a push past the end allocates one new block and never
//! moves what is already stored. A `Vec` that outgrows its capacity copies
//! all of itself; on a mesh of a million triangles that is tens of
//! milliseconds inside one scalpel step, which a haptic loop at 1 kHz cannot
//! afford. The kernel's element tables, the bounding-volume hierarchy's
//! nodes and the rendered mirror's tables are kept in blocks.

use std::ops::{Index, IndexMut};

/// log₂ of the elements per block.
const SHIFT: usize = 12;
/// Elements per block (4096).
const BLOCK: usize = 1 << SHIFT;
const MASK: usize = BLOCK - 1;

/// A vector stored in blocks of 4096 elements.
#[derive(Clone, Debug)]
pub struct Blocks<T> {
    blocks: Vec<Vec<T>>,
    len: usize,
}

impl<T> Default for Blocks<T> {
    fn default() -> Self {
        Self {
            blocks: Vec::new(),
            len: 0,
        }
    }
}

impl<T> Blocks<T> {
    /// The number of elements.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends `value`: at most one new block is allocated, and nothing
    /// stored moves.
    pub fn push(&mut self, value: T) {
        if self.len & MASK == 0 && self.len >> SHIFT == self.blocks.len() {
            self.blocks.push(Vec::with_capacity(BLOCK));
        }
        self.blocks[self.len >> SHIFT].push(value);
        self.len += 1;
    }

    /// The element at `i`, if there is one.
    pub fn get(&self, i: usize) -> Option<&T> {
        (i < self.len).then(|| &self.blocks[i >> SHIFT][i & MASK])
    }

    /// The element at `i`, mutably, if there is one.
    pub fn get_mut(&mut self, i: usize) -> Option<&mut T> {
        (i < self.len).then(|| &mut self.blocks[i >> SHIFT][i & MASK])
    }

    /// Makes room for `additional` more elements without allocating later
    /// (whole blocks, allocated now).
    pub fn reserve(&mut self, additional: usize) {
        let want = (self.len + additional).div_ceil(BLOCK);
        while self.blocks.len() < want {
            self.blocks.push(Vec::with_capacity(BLOCK));
        }
    }

    /// The elements in order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> + '_ {
        self.blocks.iter().flatten()
    }

    /// The elements in order, mutably.
    pub fn iter_mut(&mut self) -> impl DoubleEndedIterator<Item = &mut T> + '_ {
        self.blocks.iter_mut().flatten()
    }

    /// Removes the last element.
    pub fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        self.blocks[self.len >> SHIFT].pop()
    }
}

impl<T: Clone> Blocks<T> {
    /// Grows to `len` elements, the new ones `value` (never shrinks).
    pub fn grow_to(&mut self, len: usize, value: T) {
        while self.len < len {
            self.push(value.clone());
        }
    }

    /// Sets every element to `value`.
    pub fn fill(&mut self, value: T) {
        for x in self.iter_mut() {
            *x = value.clone();
        }
    }
}

impl<T> Index<usize> for Blocks<T> {
    type Output = T;
    #[inline]
    fn index(&self, i: usize) -> &T {
        &self.blocks[i >> SHIFT][i & MASK]
    }
}

impl<T> IndexMut<usize> for Blocks<T> {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut T {
        &mut self.blocks[i >> SHIFT][i & MASK]
    }
}

impl<T> FromIterator<T> for Blocks<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let mut b = Self::default();
        for x in iter {
            b.push(x);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_hold_what_a_vec_holds_across_block_borders_and_never_move_an_element() {
        let mut b = Blocks::default();
        let mut v = Vec::new();
        let mut first_addr = None;
        for i in 0..3 * BLOCK + 17 {
            b.push(i as u64 * 3);
            v.push(i as u64 * 3);
            if i == 5 {
                first_addr = Some(&b[0] as *const u64);
            }
        }
        assert_eq!(first_addr, Some(&b[0] as *const u64), "element 0 moved");
        assert_eq!(b.len(), v.len());
        assert!(b.iter().eq(v.iter()));
        assert_eq!(b.get(v.len()), None);
        b[BLOCK] = 1;
        v[BLOCK] = 1;
        assert_eq!(b.pop(), v.pop());
        assert_eq!(b.pop(), v.pop());
        b.push(9);
        v.push(9);
        assert!(b.iter().eq(v.iter()));
        b.grow_to(4 * BLOCK + 1, 7);
        v.resize(4 * BLOCK + 1, 7);
        assert!(b.iter().rev().eq(v.iter().rev()));
        b.fill(2);
        assert!(b.iter().all(|&x| x == 2) && b.len() == 4 * BLOCK + 1);
    }

    #[test]
    fn reserved_blocks_are_used_in_order() {
        let mut b = Blocks::default();
        b.reserve(2 * BLOCK + 1);
        assert_eq!(b.blocks.len(), 3);
        for i in 0..2 * BLOCK + 1 {
            b.push(i);
        }
        assert_eq!(b.blocks.len(), 3);
        assert!(b.iter().copied().eq(0..2 * BLOCK + 1));
    }
}
