//! Timing statistics in fixed memory, for runs of any length.
//!
//! The simulator's planner times and the driver's cycle times were kept as one sample per
//! update: 6.9 MB after a 24 h soak at 10 Hz, most of the resident-memory growth the soak
//! measured (`docs/reliability.md`). A [`DurationHistogram`] counts values in log-spaced
//! buckets instead: the median and other quantiles come out within half a bucket (0.5 %
//! relative), the count and the maximum exactly, in 33 KiB however long the run.

use alloc::vec;
use alloc::vec::Vec;

/// Smallest value told apart from zero (values below count in the first bucket).
const LOW: f64 = 1e-9;
/// Ratio between the edges of consecutive buckets: 1 % wide, so a bucket's geometric
/// centre is within 0.5 % of every value in it.
const RATIO: f64 = 1.01;
/// Buckets from `LOW` up to `LOW · RATIO^BUCKETS` ≈ 1.4e9 (values above go in the last).
const BUCKETS: usize = 4_200;

/// Counts of non-negative values (durations in any unit from 1e-9 to 1e9) in log-spaced
/// buckets, with the exact count and maximum.
#[derive(Debug, Clone, PartialEq)]
pub struct DurationHistogram {
    buckets: Vec<u64>,
    count: u64,
    max: f64,
}

impl Default for DurationHistogram {
    fn default() -> Self {
        Self::new()
    }
}

impl DurationHistogram {
    /// An empty histogram.
    pub fn new() -> Self {
        Self {
            buckets: vec![0; BUCKETS],
            count: 0,
            max: 0.0,
        }
    }

    /// Records one value; NaN, infinite and negative values are ignored.
    pub fn record(&mut self, value: f64) {
        if !value.is_finite() || value < 0.0 {
            return;
        }
        self.count += 1;
        self.max = self.max.max(value);
        self.buckets[bucket_of(value)] += 1;
    }

    /// Number of recorded values.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The largest recorded value, `None` before the first.
    pub fn max(&self) -> Option<f64> {
        (self.count > 0).then_some(self.max)
    }

    /// The value of rank `⌊q · count⌋` (0-based, `q` clamped to `[0, 1]`) to within 0.5 %:
    /// the geometric centre of its bucket, never above the maximum. `None` when empty.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        if self.count == 0 {
            return None;
        }
        let q = if q.is_nan() { 0.5 } else { q.clamp(0.0, 1.0) };
        let rank = ((q * self.count as f64) as u64).min(self.count - 1);
        let mut seen = 0;
        for (i, n) in self.buckets.iter().enumerate() {
            seen += n;
            if seen > rank {
                return Some(centre_of(i).min(self.max));
            }
        }
        Some(self.max)
    }

    /// The median (the value of rank `⌊count / 2⌋`), to within 0.5 %.
    pub fn median(&self) -> Option<f64> {
        self.quantile(0.5)
    }
}

fn bucket_of(value: f64) -> usize {
    if value < LOW {
        return 0;
    }
    let i = libm::floor(libm::log(value / LOW) / libm::log(RATIO));
    if i.is_finite() && i >= 0.0 {
        (i as usize).min(BUCKETS - 1)
    } else {
        0
    }
}

fn centre_of(i: usize) -> f64 {
    if i == 0 {
        return 0.0;
    }
    LOW * libm::pow(RATIO, i as f64 + 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_max_and_count_in_fixed_memory() {
        let mut h = DurationHistogram::new();
        assert_eq!(h.median(), None);
        assert_eq!(h.max(), None);
        for v in [3.0, 1.0, 2.0, f64::NAN, -1.0, f64::INFINITY] {
            h.record(v);
        }
        assert_eq!(h.count(), 3);
        assert_eq!(h.max(), Some(3.0));
        let m = h.median().unwrap();
        assert!((m / 2.0 - 1.0).abs() < 0.005, "{m}");
        // A million values later the memory is the same and the median still within 0.5 %.
        let before = h.buckets.len();
        for k in 0..1_000_000u32 {
            h.record(f64::from(k % 1000) * 1e-6 + 1e-6);
        }
        assert_eq!(h.buckets.len(), before);
        let m = h.median().unwrap();
        assert!((m / 500e-6 - 1.0).abs() < 0.01, "{m}");
        let p99 = h.quantile(0.99).unwrap();
        assert!((p99 / 990e-6 - 1.0).abs() < 0.01, "{p99}");
        assert_eq!(h.max(), Some(3.0));
    }

    #[test]
    fn extreme_values_go_to_the_end_buckets() {
        let mut h = DurationHistogram::new();
        h.record(0.0);
        h.record(1e-300);
        assert_eq!(h.median(), Some(0.0));
        h.record(1e30);
        h.record(1e30);
        h.record(1e30);
        assert!(h.median().unwrap() <= 1e30);
        assert_eq!(h.max(), Some(1e30));
    }
}
