//! A sparse, lazily built 3D lattice: integer node coordinates `(i, j, k)` inside a box mapped
//! to node indices.
//!
//! [`BlockGrid`] splits the box into blocks of 8×8×8 cells and allocates a block's 512 slots
//! the first time a node in it is created: lookups are two array reads (the block directory,
//! then the slot), and memory grows with the part of the box the search touches (plus 4 bytes
//! per block of the box for the directory). It is never iterated, so results never depend on
//! an iteration order.

use alloc::vec;
use alloc::vec::Vec;

/// Node coordinates must lie in `[-2^20, 2^20)` on each axis (checked by the search's region).
pub const COORD_LIMIT: i32 = 1 << 20;

const EMPTY: u32 = u32::MAX;

/// Blocks of 8×8×8 cells over a box, allocated on first use (module docs).
#[derive(Debug, Clone)]
pub struct BlockGrid {
    lo: [i32; 3],
    hi: [i32; 3],
    blocks: [usize; 3],
    directory: Vec<u32>,
    slots: Vec<u32>,
}

/// Largest block directory [`BlockGrid::new`] accepts (entries; 4 bytes each).
pub const MAX_BLOCKS: usize = 1 << 22;

impl BlockGrid {
    /// A grid over the cells `lo ..= hi`; `None` when the box needs more than [`MAX_BLOCKS`]
    /// blocks.
    pub fn new(lo: [i32; 3], hi: [i32; 3]) -> Option<Self> {
        let mut blocks = [0usize; 3];
        for a in 0..3 {
            let n = i64::from(hi[a]) - i64::from(lo[a]) + 1;
            if n <= 0 {
                return None;
            }
            blocks[a] = usize::try_from((n + 7) / 8).ok()?;
        }
        let count = blocks[0].checked_mul(blocks[1])?.checked_mul(blocks[2])?;
        if count > MAX_BLOCKS {
            return None;
        }
        Some(Self {
            lo,
            hi,
            blocks,
            directory: vec![EMPTY; count],
            slots: Vec::with_capacity(32 * 512),
        })
    }

    #[inline]
    fn locate(&self, ijk: [i32; 3]) -> Option<(usize, usize)> {
        // Offsets from `lo`, as unsigned: a coordinate below `lo` wraps to a huge value.
        let d = |a: usize| ijk[a].wrapping_sub(self.lo[a]) as u32 as usize;
        let (dx, dy, dz) = (d(0), d(1), d(2));
        let span = |a: usize| self.hi[a].wrapping_sub(self.lo[a]) as u32 as usize;
        if dx > span(0) || dy > span(1) || dz > span(2) {
            return None;
        }
        let block = ((dz >> 3) * self.blocks[1] + (dy >> 3)) * self.blocks[0] + (dx >> 3);
        let cell = ((dz & 7) << 6) | ((dy & 7) << 3) | (dx & 7);
        Some((block, cell))
    }

    /// The value stored for `ijk` (outside the box: `None`).
    #[inline]
    pub fn get(&self, ijk: [i32; 3]) -> Option<u32> {
        let (block, cell) = self.locate(ijk)?;
        let base = self.directory[block];
        if base == EMPTY {
            return None;
        }
        let v = self.slots[base as usize * 512 + cell];
        (v != EMPTY).then_some(v)
    }

    /// Stores `value` for `ijk`; `false` outside the box.
    pub fn insert(&mut self, ijk: [i32; 3], value: u32) -> bool {
        let Some((block, cell)) = self.locate(ijk) else {
            return false;
        };
        if self.directory[block] == EMPTY {
            self.directory[block] = (self.slots.len() / 512) as u32;
            self.slots.resize(self.slots.len() + 512, EMPTY);
        }
        let base = self.directory[block] as usize;
        self.slots[base * 512 + cell] = value;
        true
    }
}

/// The 18 neighbour offsets of a lattice node (the 6 faces and 12 edges of its cube, faces
/// first) in a fixed order. Corner moves are two of these; the search's line-of-sight parents
/// make its paths any-angle regardless, and 18 instead of 26 saves about 15 % of the work for
/// the same path lengths (measured on the cold-start benchmark worlds).
pub const NEIGHBOURS: [[i32; 3]; 18] = {
    let mut out = [[0i32; 3]; 18];
    let mut n = 0;
    let mut order = 1;
    while order <= 2 {
        let mut i = -1;
        while i <= 1 {
            let mut j = -1;
            while j <= 1 {
                let mut k = -1;
                while k <= 1 {
                    let nz = (i != 0) as i32 + (j != 0) as i32 + (k != 0) as i32;
                    if nz == order {
                        out[n] = [i, j, k];
                        n += 1;
                    }
                    k += 1;
                }
                j += 1;
            }
            i += 1;
        }
        order += 1;
    }
    out
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_grid_inserts_gets_and_stays_in_its_box() {
        let mut g = BlockGrid::new([-20, -3, 0], [20, 3, 9]).unwrap();
        for i in -20..=20 {
            for k in 0..10 {
                assert!(g.insert([i, 1, k], (i + 100) as u32 * 100 + k as u32));
            }
        }
        for i in -20..=20 {
            for k in 0..10 {
                assert_eq!(g.get([i, 1, k]), Some((i + 100) as u32 * 100 + k as u32));
                assert_eq!(g.get([i, 2, k]), None);
            }
        }
        assert!(!g.insert([21, 0, 0], 1));
        assert!(!g.insert([0, -4, 0], 1));
        assert_eq!(g.get([0, 0, 10]), None);
        assert_eq!(g.get([i32::MIN, 0, 0]), None);
        // 6 × 1 × 2 blocks, all touched
        assert_eq!((g.directory.len(), g.slots.len()), (12, 12 * 512));
        assert!(BlockGrid::new([0, 0, 0], [1 << 20, 1 << 20, 1 << 20]).is_none());
    }

    #[test]
    fn neighbours_are_the_18_face_and_edge_offsets() {
        let mut seen = alloc::collections::BTreeSet::new();
        for o in NEIGHBOURS {
            let nz = o.iter().filter(|v| **v != 0).count();
            assert!(nz == 1 || nz == 2, "{o:?}");
            assert!(o.iter().all(|v| v.abs() <= 1));
            assert!(seen.insert(o));
        }
        assert_eq!(seen.len(), 18);
        assert_eq!(NEIGHBOURS[0], [-1, 0, 0]);
        assert_eq!(NEIGHBOURS[17], [1, 1, 0]);
    }
}
