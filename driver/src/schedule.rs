//! Deadlines on a fixed grid, so a periodic task keeps its rate.
//!
//! Scheduling the next run at "now + period" adds every run's lateness (the
//! cycle's own time, the wake-up latency) to the period: a 10 Hz loop ran at
//! 9.76 Hz that way. A [`Deadline`] instead advances on the grid
//! `start + k·period`: lateness does not accumulate, and when a run is later
//! than a whole period the missed slots are skipped rather than run in a
//! burst.

/// A periodic deadline (times in s on one clock).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deadline {
    period_s: f64,
    next_s: f64,
}

impl Deadline {
    /// First due at `start_s`, then every `period_s` (> 0).
    pub fn new(period_s: f64, start_s: f64) -> Self {
        Self {
            period_s,
            next_s: start_s,
        }
    }

    /// The next deadline.
    pub fn next_s(&self) -> f64 {
        self.next_s
    }

    /// Whether the deadline has come at `now_s`.
    pub fn due(&self, now_s: f64) -> bool {
        now_s >= self.next_s
    }

    /// After a run at `now_s`: the next grid slot after `now_s`.
    pub fn advance(&mut self, now_s: f64) {
        self.next_s += self.period_s;
        if self.next_s <= now_s {
            let missed = ((now_s - self.next_s) / self.period_s).floor() + 1.0;
            self.next_s += missed * self.period_s;
        }
    }

    /// Restarts the grid one period after `now_s` (a run triggered by an
    /// event, e.g. a new state in lock-step: the timer is then a watchdog).
    pub fn restart_after(&mut self, now_s: f64) {
        self.next_s = now_s + self.period_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn late_runs_do_not_drift() {
        let mut d = Deadline::new(0.1, 0.0);
        // Every run 2.4 ms late (the old loop's drift per cycle).
        let mut runs = Vec::new();
        let mut now = 0.0;
        for _ in 0..100 {
            while !d.due(now) {
                now += 0.0001;
            }
            now += 0.0024;
            runs.push(now);
            d.advance(now);
        }
        let rate = (runs.len() - 1) as f64 / (runs[runs.len() - 1] - runs[0]);
        assert!((rate - 10.0).abs() < 0.02, "{rate} Hz");
        assert!((d.next_s() - 10.0).abs() < 1e-9, "{}", d.next_s());
    }

    #[test]
    fn an_overrun_skips_missed_slots() {
        let mut d = Deadline::new(0.1, 0.0);
        d.advance(0.35); // a run that took 3.5 periods
        assert!((d.next_s() - 0.4).abs() < 1e-12);
        d.advance(0.4);
        assert!((d.next_s() - 0.5).abs() < 1e-12);
        d.restart_after(0.52);
        assert!((d.next_s() - 0.62).abs() < 1e-12);
        assert!(!d.due(0.61) && d.due(0.62));
    }
}
