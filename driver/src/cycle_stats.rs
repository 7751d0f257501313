//! Planner cycle-time statistics (median, max), logged at exit and in `BENCHMARKS.md`.

/// Durations of the planning step (band update + guidance), in seconds, in fixed memory
/// ([`seaband_gnc::DurationHistogram`]: the median within 0.5 %, the count and the max
/// exact), however long the driver runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CycleStats {
    times: seaband_gnc::DurationHistogram,
}

impl CycleStats {
    /// Records one duration (s); non-finite or negative values are ignored.
    pub fn record(&mut self, seconds: f64) {
        self.times.record(seconds);
    }

    /// Number of recorded cycles.
    pub fn count(&self) -> u64 {
        self.times.count()
    }

    /// Median (s), to within 0.5 %; `None` before the first sample.
    pub fn median_s(&self) -> Option<f64> {
        self.times.median()
    }

    /// Maximum (s), `None` before the first sample.
    pub fn max_s(&self) -> Option<f64> {
        self.times.max()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_max() {
        let mut s = CycleStats::default();
        assert_eq!(s.median_s(), None);
        assert_eq!(s.max_s(), None);
        for v in [3.0, 1.0, 2.0, f64::NAN, -1.0] {
            s.record(v);
        }
        assert_eq!(s.count(), 3);
        let near = |a: Option<f64>, b: f64| (a.unwrap() / b - 1.0).abs() < 0.005;
        assert!(near(s.median_s(), 2.0), "{:?}", s.median_s());
        assert_eq!(s.max_s(), Some(3.0));
        s.record(10.0);
        // The value of rank ⌊4 / 2⌋ of [1, 2, 3, 10].
        assert!(near(s.median_s(), 3.0), "{:?}", s.median_s());
    }
}
