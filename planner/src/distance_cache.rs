//! Conservative skip bounds for distance queries (issue 13 §4): bubbles far from everything
//! need no query.
//!
//! [`SkipBound`]: a slot (a bubble) whose last clearance was `c` at `p` has clearance at least
//! `c − ‖p' − p‖ − moved` at `p'`, where `moved` bounds how far any obstacle moved since
//! (1-Lipschitz distances); when that exceeds the influence range, the slot needs no BVH query
//! at all.
//!
//! **Warm-started mesh queries were tried and dropped.** Two exact warm starts for triangle
//! meshes and nets were implemented and measured on a 1 104-triangle net pen (40 bubbles moving
//! 2.5 cm per update): a BVH descent bounded by the previous closest triangle's distance, and a
//! per-bubble candidate set (the triangles whose boxes are within `d₀ + 2δ` of the point, valid
//! while it moves less than `δ`, scanned nearest box first). Neither was faster than parry's
//! cold best-first descent (182 µs cold vs 186 µs and 210 µs warm for the 40 queries, criterion,
//! machine loaded): the cost is the number of triangles whose bounding boxes are closer than
//! the true distance, which every exact method has to look at and a warm start cannot reduce
//! on a curved net. See BENCHMARKS.md.
//!
//! **What is wired instead** (issue 13 §4): queries *bounded by what matters*. A bubble needs
//! a mesh's or net's surface only within the influence range, the band's polyline clearance
//! a segment distance only below its running minimum, the global search a segment distance
//! only below its threshold; parry's best-first descent is started with that bound instead of
//! `∞` (`Obstacle::query_within`, `Obstacle::segment_distance_below`), which visits the same
//! boxes in the same order, keeps the same candidates below the bound and so returns the same
//! answer bit for bit whenever it matters. Unlike a warm start this does shrink the work: the
//! triangles between the true distance and infinity are never looked at.
//!
//! **`SkipBound` is still not wired into the band**: wiring means one `SkipBound` per band,
//! fed from each bubble's clearance, with `moved` from the obstacles' velocities (or 0 for a
//! static set).

use alloc::vec::Vec;

use crate::Vec3;
use crate::numerics::is_finite_vec;

/// Per-slot conservative clearance bounds (module docs).
#[derive(Debug, Clone, Default)]
pub struct SkipBound {
    last: Vec<Option<(Vec3, f64)>>,
}

impl SkipBound {
    /// No bounds.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records that `slot` at `point` \[m\] had clearance `clearance` \[m\] (`f64::INFINITY`
    /// when nothing was within range: then the range itself is recorded, which is what the
    /// query proved).
    pub fn record(&mut self, slot: usize, point: Vec3, clearance: f64, range: f64) {
        if self.last.len() <= slot {
            self.last.resize(slot + 1, None);
        }
        let c = if clearance.is_finite() {
            clearance
        } else {
            range
        };
        self.last[slot] = (is_finite_vec(&point) && !c.is_nan()).then_some((point, c));
    }

    /// `true` when `slot` at `point` \[m\] provably has nothing within `range` \[m\], given that
    /// no obstacle moved more than `moved_m` \[m\] since the slot's record.
    pub fn can_skip(&self, slot: usize, point: &Vec3, range: f64, moved_m: f64) -> bool {
        match self.last.get(slot).copied().flatten() {
            Some((p, c)) => c - (point - p).norm() - moved_m.max(0.0) > range,
            None => false,
        }
    }

    /// Forgets every bound.
    pub fn clear(&mut self) {
        self.last.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skip_bound_is_conservative() {
        let mut b = SkipBound::new();
        let range = 10.8;
        assert!(!b.can_skip(0, &Vec3::zeros(), range, 0.0));
        b.record(3, Vec3::zeros(), 20.0, range);
        assert!(b.can_skip(3, &Vec3::new(5.0, 0.0, 0.0), range, 0.0));
        // 5 m moved + 4.3 m of obstacle motion: 20 − 9.3 = 10.7 < range
        assert!(!b.can_skip(3, &Vec3::new(5.0, 0.0, 0.0), range, 4.3));
        assert!(!b.can_skip(3, &Vec3::new(9.3, 0.0, 0.0), range, 0.0));
        // nothing in range: the range itself is the proven bound, so no skip after any motion
        b.record(1, Vec3::zeros(), f64::INFINITY, range);
        assert!(!b.can_skip(1, &Vec3::new(0.01, 0.0, 0.0), range, 0.0));
        // non-finite input records nothing
        b.record(2, Vec3::new(f64::NAN, 0.0, 0.0), 50.0, range);
        assert!(!b.can_skip(2, &Vec3::zeros(), range, 0.0));
        b.clear();
        assert!(!b.can_skip(3, &Vec3::zeros(), range, 0.0));
    }
}
