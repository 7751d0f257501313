//! When a sensor produces a sample and whether it is lost: sampling
//! schedules (periodic or irregular), dropouts (per sample, scheduled
//! outages, Markov bursts), and a short truth history for latency.

use std::collections::VecDeque;

use seaband_autopilot::wrap_angle;

use crate::rng::SimRng;

use super::TruthState;

/// When samples are due.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Schedule {
    /// Every `period` seconds from `t = 0`.
    Periodic { period: f64, next: f64 },
    /// Intervals uniform in `[min, max]` seconds, first fix after one interval.
    Irregular {
        min: f64,
        max: f64,
        next: Option<f64>,
    },
}

impl Schedule {
    pub(crate) fn periodic(rate_hz: f64) -> Self {
        Self::Periodic {
            period: 1.0 / rate_hz,
            next: 0.0,
        }
    }

    pub(crate) fn irregular(min: f64, max: f64) -> Self {
        Self::Irregular {
            min,
            max,
            next: None,
        }
    }

    /// `true` if a sample is due at `t` (and schedules the next one).
    /// Irregular intervals are drawn from `rng`.
    pub(crate) fn due(&mut self, t: f64, rng: &mut SimRng) -> bool {
        match self {
            Self::Periodic { period, next } => {
                // Tolerance for float accumulation of periods.
                if t + 1e-9 < *next {
                    return false;
                }
                while *next <= t + 1e-9 {
                    *next += *period;
                }
                true
            }
            Self::Irregular { min, max, next } => {
                let n = match next {
                    Some(n) => *n,
                    None => {
                        let first = t + rng.uniform_range(*min, *max);
                        *next = Some(first);
                        first
                    }
                };
                if t + 1e-9 < n {
                    return false;
                }
                let mut m = n;
                while m <= t + 1e-9 {
                    m += rng.uniform_range(*min, *max);
                }
                *next = Some(m);
                true
            }
        }
    }
}

/// Whether a due sample is delivered.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Availability {
    dropout_probability: f64,
    outages: Vec<[f64; 2]>,
    /// Burst model: (mean available s, mean dropout s, currently available, next switch time).
    burst: Option<(f64, f64, bool, f64)>,
}

impl Availability {
    pub(crate) fn new(
        dropout_probability: f64,
        outages: &[[f64; 2]],
        burst: Option<(f64, f64)>,
        rng: &mut SimRng,
    ) -> Self {
        let burst = burst.map(|(up, down)| {
            let first = exponential(rng, up);
            (up, down, true, first)
        });
        Self {
            dropout_probability,
            outages: outages.to_vec(),
            burst,
        }
    }

    /// `true` if the sample due at `t` is delivered. Always draws exactly
    /// one uniform (plus burst switches), so streams stay aligned.
    pub(crate) fn delivered(&mut self, t: f64, rng: &mut SimRng) -> bool {
        let lost_random = rng.chance(self.dropout_probability);
        let in_outage = self.outages.iter().any(|[a, b]| t >= *a && t < *b);
        let burst_ok = match &mut self.burst {
            None => true,
            Some((up, down, available, next_switch)) => {
                while t >= *next_switch {
                    *available = !*available;
                    let mean = if *available { *up } else { *down };
                    *next_switch += exponential(rng, mean);
                }
                *available
            }
        };
        !lost_random && !in_outage && burst_ok
    }
}

fn exponential(rng: &mut SimRng, mean: f64) -> f64 {
    // 1 − u ∈ (0, 1]: the log is finite.
    -mean * (1.0 - rng.uniform()).ln()
}

/// A short history of the truth, for latency. The simulator feeds it at the
/// physics rate (issue 10 §1.10), so a latency is not rounded up to a GNC step;
/// between two entries the truth is interpolated linearly (the heading along
/// the shorter arc).
#[derive(Debug, Clone, Default)]
pub(crate) struct TruthBuffer {
    buf: VecDeque<(f64, TruthState)>,
    horizon: f64,
}

impl TruthBuffer {
    pub(crate) fn new(max_latency_s: f64) -> Self {
        Self {
            buf: VecDeque::new(),
            horizon: max_latency_s,
        }
    }

    pub(crate) fn push(&mut self, t: f64, s: TruthState) {
        // Time going backwards (a restarted run) clears the history; the same
        // time again replaces the entry.
        if let Some(&(last, _)) = self.buf.back() {
            if t < last {
                self.buf.clear();
            } else if t == last {
                self.buf.pop_back();
            }
        }
        self.buf.push_back((t, s));
        // Keep one entry at or before t − horizon.
        while self.buf.len() > 1 && self.buf[1].0 <= t - self.horizon {
            self.buf.pop_front();
        }
    }

    /// The truth at `t − latency` and the time it describes: interpolated
    /// between the entries around that time, the oldest entry if the history
    /// is shorter, the newest if `t − latency` is later than it.
    pub(crate) fn sample(&self, t: f64, latency: f64) -> Option<(f64, TruthState)> {
        let target = t - latency;
        let (t0, s0) = *self.buf.front()?;
        if target <= t0 + 1e-12 {
            return Some((t0, s0));
        }
        // The first entry later than the target (entries are in time order).
        let k = self.buf.partition_point(|(ti, _)| *ti <= target + 1e-12);
        if k == self.buf.len() {
            let (tn, sn) = self.buf[k - 1];
            return Some((
                if (tn - target).abs() <= 1e-12 {
                    target
                } else {
                    tn
                },
                sn,
            ));
        }
        let (ta, a) = self.buf[k - 1];
        let (tb, b) = self.buf[k];
        if (target - ta).abs() <= 1e-12 {
            return Some((target, a));
        }
        let w = (target - ta) / (tb - ta);
        let mut eta = a.eta + (b.eta - a.eta) * w;
        eta[3] = wrap_angle(a.eta[3] + wrap_angle(b.eta[3] - a.eta[3]) * w);
        let nu = a.nu + (b.nu - a.nu) * w;
        Some((target, TruthState { eta, nu }))
    }

    /// The truth at `t − latency` ([`Self::sample`] without the time).
    pub(crate) fn at(&self, t: f64, latency: f64) -> Option<TruthState> {
        self.sample(t, latency).map(|(_, s)| s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;

    fn state(x: f64) -> TruthState {
        TruthState::new(Vector4::new(x, 0.0, 0.0, 0.0), Vector4::zeros())
    }

    #[test]
    fn truth_history_interpolates_between_entries() {
        let mut b = TruthBuffer::new(0.5);
        for k in 0..=100 {
            let t = k as f64 * 0.01;
            b.push(t, state(t));
        }
        // 0.333 s ago lies between two 10 ms entries: interpolated, not rounded.
        let (t, s) = b.sample(1.0, 0.333).unwrap();
        assert!((t - 0.667).abs() < 1e-12);
        assert!((s.eta[0] - 0.667).abs() < 1e-9, "{}", s.eta[0]);
        // Older than the horizon kept: the oldest entry, at its own time.
        let (t, _) = b.sample(1.0, 2.0).unwrap();
        assert!((0.49 - 1e-9..=0.5 + 1e-9).contains(&t), "{t}");
        // Zero latency: the newest entry exactly.
        assert_eq!(b.sample(1.0, 0.0).unwrap().1, state(1.0));
    }
}
