//! A sparse, lazily built 3D lattice: integer node coordinates `(i, j, k)` mapped to node
//! indices by an open-addressing hash table with a fixed hash, so results never depend on
//! iteration order or a random seed (the table is never iterated).

use alloc::vec;
use alloc::vec::Vec;

/// Node coordinates must lie in `[-2^20, 2^20)` on each axis (checked by the search's region).
pub const COORD_LIMIT: i32 = 1 << 20;

const EMPTY: u32 = u32::MAX;

/// Packs lattice coordinates into 63 bits.
#[inline]
pub fn pack(ijk: [i32; 3]) -> u64 {
    let o = COORD_LIMIT as i64;
    let f = |v: i32| ((v as i64 + o) as u64) & 0x1f_ffff;
    (f(ijk[0]) << 42) | (f(ijk[1]) << 21) | f(ijk[2])
}

#[inline]
fn mix(mut x: u64) -> u64 {
    // splitmix64 finaliser
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// Map from packed coordinates to `u32` values (node indices).
#[derive(Debug, Clone)]
pub struct NodeMap {
    keys: Vec<u64>,
    values: Vec<u32>,
    len: usize,
}

impl NodeMap {
    /// An empty map with room for about `capacity` entries before it grows.
    pub fn with_capacity(capacity: usize) -> Self {
        let size = (capacity.max(8) * 2).next_power_of_two();
        Self {
            keys: vec![0; size],
            values: vec![EMPTY; size],
            len: 0,
        }
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    fn slot(&self, key: u64) -> usize {
        let mask = self.keys.len() - 1;
        let mut i = (mix(key) as usize) & mask;
        loop {
            if self.values[i] == EMPTY || self.keys[i] == key {
                return i;
            }
            i = (i + 1) & mask;
        }
    }

    /// The value stored for `key`.
    pub fn get(&self, key: u64) -> Option<u32> {
        let v = self.values[self.slot(key)];
        (v != EMPTY).then_some(v)
    }

    /// Stores `value` for `key` (replacing any previous value).
    pub fn insert(&mut self, key: u64, value: u32) {
        if (self.len + 1) * 2 > self.keys.len() {
            self.grow();
        }
        let i = self.slot(key);
        if self.values[i] == EMPTY {
            self.len += 1;
        }
        self.keys[i] = key;
        self.values[i] = value;
    }

    fn grow(&mut self) {
        let keys = core::mem::take(&mut self.keys);
        let values = core::mem::take(&mut self.values);
        let size = keys.len() * 2;
        self.keys = vec![0; size];
        self.values = vec![EMPTY; size];
        self.len = 0;
        for (k, v) in keys.into_iter().zip(values) {
            if v != EMPTY {
                self.insert(k, v);
            }
        }
    }
}

/// The 26 neighbour offsets of a lattice node, in a fixed order (faces, edges, corners).
pub const NEIGHBOURS: [[i32; 3]; 26] = {
    let mut out = [[0i32; 3]; 26];
    let mut n = 0;
    let mut order = 1;
    while order <= 3 {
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
    fn map_inserts_gets_and_grows() {
        let mut m = NodeMap::with_capacity(4);
        for i in -50..50 {
            for j in -3..3 {
                m.insert(pack([i, j, -i]), (i + 100) as u32 * 10 + (j + 3) as u32);
            }
        }
        assert_eq!(m.len(), 600);
        for i in -50..50 {
            for j in -3..3 {
                assert_eq!(
                    m.get(pack([i, j, -i])),
                    Some((i + 100) as u32 * 10 + (j + 3) as u32)
                );
            }
        }
        assert_eq!(m.get(pack([0, 0, 1])), None);
        m.insert(pack([0, 0, 0]), 7);
        assert_eq!(m.get(pack([0, 0, 0])), Some(7));
        assert_eq!(m.len(), 600);
        assert_ne!(pack([1, 0, 0]), pack([0, 1, 0]));
        assert_ne!(pack([-1, 0, 0]), pack([0, 0, -1]));
    }

    #[test]
    fn neighbours_are_the_26_distinct_offsets() {
        let mut seen = alloc::collections::BTreeSet::new();
        for o in NEIGHBOURS {
            assert_ne!(o, [0, 0, 0]);
            assert!(seen.insert(o));
        }
        assert_eq!(seen.len(), 26);
        assert_eq!(NEIGHBOURS[0], [-1, 0, 0]);
        assert_eq!(NEIGHBOURS[25], [1, 1, 1]);
    }
}
