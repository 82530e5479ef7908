//! Storage that grows without moving what it holds: a vector whose first
//! elements live in one allocation reserved ahead (a table's size when it is
//! built, with room to grow), and whose elements past that room live in
//! fixed-size blocks, so that a push past the end allocates at most one new
//! block and never copies what is already stored. A `Vec` that outgrows its
//! capacity copies all of itself; on a mesh of a million triangles that is
//! tens of milliseconds inside one scalpel step, which a haptic loop at 1 kHz
//! cannot afford. The kernel's element tables, the bounding-volume
//! hierarchy's nodes and the rendered mirror's tables are kept this way.
//!
//! An index into the reserved part costs what an index into a `Vec` costs
//! (elements in blocks only behind a second lookup, which made the planar
//! step about a fifth slower when every table lived in blocks). The room is
//! address space: the pages of an allocation that large are touched only as
//! elements are pushed.

use std::ops::{Index, IndexMut};

/// log₂ of the elements per block.
const SHIFT: usize = 12;
/// Elements per block (4096).
const BLOCK: usize = 1 << SHIFT;
const MASK: usize = BLOCK - 1;

/// A vector kept in one reserved allocation and, past its room, in blocks
/// of 4096 elements.
#[derive(Debug)]
pub struct Blocks<T> {
    /// The first elements; a push never makes it reallocate once it holds
    /// `BLOCK` elements (only [`Blocks::reserve`] does, while `more` is
    /// empty).
    flat: Vec<T>,
    /// The elements past `flat`'s room, in blocks (all full but the last).
    more: Vec<Vec<T>>,
    /// How many elements `more` holds.
    more_len: usize,
}

impl<T> Default for Blocks<T> {
    fn default() -> Self {
        Self {
            flat: Vec::new(),
            more: Vec::new(),
            more_len: 0,
        }
    }
}

impl<T: Clone> Clone for Blocks<T> {
    /// A copy with the same room (a derived clone would give the reserved
    /// part no room, and every element pushed into the copy would go into
    /// blocks).
    fn clone(&self) -> Self {
        let mut flat = Vec::with_capacity(self.flat.capacity());
        flat.extend_from_slice(&self.flat);
        let more = self
            .more
            .iter()
            .map(|b| {
                let mut block = Vec::with_capacity(BLOCK);
                block.extend_from_slice(b);
                block
            })
            .collect();
        Self {
            flat,
            more,
            more_len: self.more_len,
        }
    }
}

impl<T> Blocks<T> {
    /// The number of elements.
    #[inline]
    pub fn len(&self) -> usize {
        self.flat.len() + self.more_len
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends `value`: into the reserved room while there is some (a small
    /// table, under one block, grows as a `Vec` does, copying at most a
    /// block), else into the blocks, where at most one new block is
    /// allocated and nothing stored moves.
    pub fn push(&mut self, value: T) {
        if self.more_len == 0 && (self.flat.len() < self.flat.capacity() || self.flat.len() < BLOCK)
        {
            self.flat.push(value);
            return;
        }
        let k = self.more_len >> SHIFT;
        if self.more_len & MASK == 0 && k == self.more.len() {
            self.more.push(Vec::with_capacity(BLOCK));
        }
        self.more[k].push(value);
        self.more_len += 1;
    }

    /// The element at `i`, if there is one.
    #[inline]
    pub fn get(&self, i: usize) -> Option<&T> {
        if i < self.flat.len() {
            return Some(&self.flat[i]);
        }
        let j = i - self.flat.len();
        (j < self.more_len).then(|| &self.more[j >> SHIFT][j & MASK])
    }

    /// The element at `i`, mutably, if there is one.
    #[inline]
    pub fn get_mut(&mut self, i: usize) -> Option<&mut T> {
        if i < self.flat.len() {
            return Some(&mut self.flat[i]);
        }
        let j = i - self.flat.len();
        (j < self.more_len).then(|| &mut self.more[j >> SHIFT][j & MASK])
    }

    /// Makes room in the reserved part for `additional` more elements, and
    /// half as many again as the table will hold (at least a block), so
    /// that the next pushes neither allocate nor go into blocks. This may
    /// copy the table once (and moves any elements in blocks into the
    /// reserved part): it is for setting up (a mesh being built, a cutter
    /// being made), not for a scalpel step.
    pub fn reserve(&mut self, additional: usize) {
        if self.more_len == 0 && self.flat.capacity() - self.flat.len() >= additional {
            return;
        }
        let total = self.len() + additional;
        let room = total + total / 2 + BLOCK - self.flat.len();
        self.flat.reserve_exact(room);
        for block in std::mem::take(&mut self.more) {
            self.flat.extend(block);
        }
        self.more_len = 0;
    }

    /// The elements in order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> + '_ {
        self.flat.iter().chain(self.more.iter().flatten())
    }

    /// The elements in order, mutably.
    pub fn iter_mut(&mut self) -> impl DoubleEndedIterator<Item = &mut T> + '_ {
        self.flat.iter_mut().chain(self.more.iter_mut().flatten())
    }

    /// Removes the last element.
    pub fn pop(&mut self) -> Option<T> {
        if self.more_len == 0 {
            return self.flat.pop();
        }
        self.more_len -= 1;
        self.more[self.more_len >> SHIFT].pop()
    }
}

impl<T: Clone> Blocks<T> {
    /// Grows to `len` elements, the new ones `value` (never shrinks). A
    /// table at least doubled at once (one being filled) is reserved first,
    /// a copy that costs no more than the growth itself; one growing by a
    /// little (a table kept in step with a mesh, a frame at a time) only
    /// pushes, and never copies itself.
    pub fn grow_to(&mut self, len: usize, value: T) {
        let growth = len.saturating_sub(self.len());
        if growth >= self.len().max(BLOCK) {
            self.reserve(growth);
        }
        while self.len() < len {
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
    /// The element at `i`; panics past the end, as a `Vec` does.
    #[inline]
    fn index(&self, i: usize) -> &T {
        if i < self.flat.len() {
            return &self.flat[i];
        }
        self.past_room(i)
    }
}

impl<T> IndexMut<usize> for Blocks<T> {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut T {
        if i < self.flat.len() {
            return &mut self.flat[i];
        }
        self.past_room_mut(i)
    }
}

impl<T> Blocks<T> {
    /// The element at `i`, in the blocks.
    #[cold]
    fn past_room(&self, i: usize) -> &T {
        let j = i - self.flat.len();
        assert!(
            j < self.more_len,
            "index {i} past the {} elements",
            self.len()
        );
        &self.more[j >> SHIFT][j & MASK]
    }

    #[cold]
    fn past_room_mut(&mut self, i: usize) -> &mut T {
        let j = i - self.flat.len();
        assert!(
            j < self.more_len,
            "index {i} past the {} elements",
            self.len()
        );
        &mut self.more[j >> SHIFT][j & MASK]
    }
}

impl<T> FromIterator<T> for Blocks<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let iter = iter.into_iter();
        let mut b = Self::default();
        b.reserve(iter.size_hint().0);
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
    fn blocks_hold_what_a_vec_holds_across_the_room_and_block_borders() {
        let mut b = Blocks::default();
        let mut v = Vec::new();
        let mut first_addr = None;
        for i in 0..3 * BLOCK + 17 {
            b.push(i as u64 * 3);
            v.push(i as u64 * 3);
            if i == BLOCK {
                // The reserved part is full: nothing in it moves from now on.
                first_addr = Some(&b[0] as *const u64);
                assert_eq!(b.more_len, 1, "the push past a full room went into a block");
            }
        }
        assert_eq!(first_addr, Some(&b[0] as *const u64), "element 0 moved");
        assert_eq!(b.len(), v.len());
        assert!(b.iter().eq(v.iter()));
        assert!((0..v.len()).all(|i| b[i] == v[i] && b.get(i) == Some(&v[i])));
        assert_eq!(b.get(v.len()), None);
        b[BLOCK] = 1;
        v[BLOCK] = 1;
        b[3] = 4;
        v[3] = 4;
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
        while b.pop().is_some() {}
        assert!(b.is_empty());
    }

    #[test]
    fn growing_a_large_table_by_a_little_never_copies_it() {
        let mut b: Blocks<u32> = Blocks::default();
        b.grow_to(3 * BLOCK, 1);
        assert_eq!(b.more_len, 0, "a table filled at once is reserved");
        while b.more_len == 0 {
            b.push(2);
        }
        let addr = b.flat.as_ptr();
        let len = b.len();
        b.grow_to(len + 10, 3);
        assert_eq!(
            (b.flat.as_ptr(), b.more_len),
            (addr, 11),
            "the growth went into the blocks"
        );
        assert_eq!(b[len + 9], 3);
    }

    #[test]
    #[should_panic(expected = "past the")]
    fn an_index_past_the_end_panics() {
        let mut b = Blocks::default();
        for i in 0..BLOCK + 3 {
            b.push(i);
        }
        let _ = b[BLOCK + 3];
    }

    #[test]
    fn reserved_room_takes_every_push_without_moving_anything() {
        let mut b = Blocks::default();
        b.reserve(3 * BLOCK);
        let addr = b.flat.as_ptr();
        for i in 0..3 * BLOCK {
            b.push(i);
        }
        assert_eq!((b.flat.as_ptr(), b.more_len), (addr, 0));
        // A copy keeps the room.
        let mut c = b.clone();
        let addr = c.flat.as_ptr();
        for i in 0..BLOCK {
            c.push(i);
        }
        assert_eq!((c.flat.as_ptr(), c.more_len), (addr, 0));
        assert!(c.iter().copied().eq((0..3 * BLOCK).chain(0..BLOCK)));
        // Past the room, pushes go into blocks; reserving takes them back
        // into the reserved part, in order, with room again.
        let mut v: Vec<usize> = b.iter().copied().collect();
        while b.more_len < BLOCK + 5 {
            b.push(v.len());
            v.push(v.len());
        }
        b.reserve(2 * BLOCK);
        assert_eq!(b.more_len, 0);
        assert!(b.iter().copied().eq(v.iter().copied()));
        let addr = b.flat.as_ptr();
        for i in 0..2 * BLOCK {
            b.push(i);
        }
        assert_eq!((b.flat.as_ptr(), b.more_len), (addr, 0));
    }
}
