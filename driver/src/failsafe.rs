//! The failsafes, as one pure decision per cycle (so each is unit-tested).
//!
//! | condition | action | why |
//! |---|---|---|
//! | no heartbeat from the vehicle for `failsafe.link_timeout_s` (or none yet) | [`Action::Silent`]: send no motion at all, report `link lost` | nobody is listening; ArduSub's own GCS/pilot-input failsafe takes over |
//! | the vehicle's heartbeat does not show a mode the command works in, armed ([`crate::engage`]) | [`Action::Standby`]: send no motion | the driver is not (or no longer) in control: waiting for mode and arming, refused, or a pilot took over |
//! | no vehicle fix (position and heading) for `failsafe.state_timeout_s` | [`Action::Hold`] (zero velocity) | the band and guidance would steer on a stale position |
//! | the planner reports `Blocked` | [`Action::Hold`] | there is no free path; do not push into an obstacle |
//! | the mission is complete (or there is none yet) | [`Action::Hold`] | nothing to do |
//! | otherwise | [`Action::Track`] the guidance output | |
//!
//! The checks are in that order: the first that applies wins. A waypoint the
//! vehicle makes no progress towards for `mission.no_progress_timeout_s` is
//! reported as unreachable by [`ProgressMonitor`] (it is never marked reached).

use nalgebra::Vector3;

/// Why the driver is not tracking the guidance output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HoldReason {
    /// No fresh vehicle state.
    StaleState,
    /// The planner found no free path.
    PlannerBlocked,
    /// No waypoints left (or none received yet).
    MissionComplete,
}

/// What to send this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "action", content = "reason")]
pub enum Action {
    /// Send the guidance output.
    Track,
    /// Command zero velocity at the current heading.
    Hold(HoldReason),
    /// Send no motion commands (heartbeats only): the link is lost.
    Silent,
    /// Send no motion commands: the vehicle is not in a mode the driver
    /// commands in, or not armed.
    Standby,
}

/// The inputs of one decision (times in s on the driver's clock).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailsafeInputs {
    /// Now.
    pub now_s: f64,
    /// When the last vehicle heartbeat arrived.
    pub last_heartbeat_s: Option<f64>,
    /// The vehicle is in a mode the driver commands in, and armed.
    pub engaged: bool,
    /// When the vehicle fix (older of position and heading) was last refreshed.
    pub last_fix_s: Option<f64>,
    /// The planner's status is `Blocked`.
    pub planner_blocked: bool,
    /// Waypoints remain.
    pub has_waypoints: bool,
}

/// Timeouts (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailsafeTimeouts {
    /// Stale-state timeout (s).
    pub state_s: f64,
    /// Link-lost timeout (s).
    pub link_s: f64,
}

/// The decision of the table in the [module docs](self).
pub fn decide(i: &FailsafeInputs, t: &FailsafeTimeouts) -> Action {
    let fresh = |last: Option<f64>, timeout: f64| last.is_some_and(|l| i.now_s - l <= timeout);
    if !fresh(i.last_heartbeat_s, t.link_s) {
        Action::Silent
    } else if !i.engaged {
        Action::Standby
    } else if !fresh(i.last_fix_s, t.state_s) {
        Action::Hold(HoldReason::StaleState)
    } else if i.planner_blocked {
        Action::Hold(HoldReason::PlannerBlocked)
    } else if !i.has_waypoints {
        Action::Hold(HoldReason::MissionComplete)
    } else {
        Action::Track
    }
}

/// Watches the distance to the current waypoint; reports it unreachable when it
/// has not shrunk by `min_progress_m` for `timeout_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgressMonitor {
    /// No-progress timeout (s).
    pub timeout_s: f64,
    /// Progress smaller than this does not count (m).
    pub min_progress_m: f64,
    target: Option<Vector3<f64>>,
    best_distance: f64,
    best_since_s: f64,
}

impl ProgressMonitor {
    /// A monitor with `timeout_s` and `min_progress_m`.
    pub fn new(timeout_s: f64, min_progress_m: f64) -> Self {
        Self {
            timeout_s,
            min_progress_m,
            target: None,
            best_distance: f64::INFINITY,
            best_since_s: 0.0,
        }
    }

    /// Updates with the current target waypoint and vehicle position; returns
    /// `true` while the waypoint is judged unreachable.
    pub fn update(&mut self, now_s: f64, target: Option<Vector3<f64>>, p: &Vector3<f64>) -> bool {
        let Some(target) = target else {
            self.target = None;
            return false;
        };
        if self.target != Some(target) {
            self.target = Some(target);
            self.best_distance = f64::INFINITY;
        }
        let d = (target - p).norm();
        if d < self.best_distance - self.min_progress_m || !self.best_distance.is_finite() {
            self.best_distance = d;
            self.best_since_s = now_s;
        }
        now_s - self.best_since_s > self.timeout_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: FailsafeTimeouts = FailsafeTimeouts {
        state_s: 0.5,
        link_s: 3.0,
    };

    fn ok(now: f64) -> FailsafeInputs {
        FailsafeInputs {
            now_s: now,
            last_heartbeat_s: Some(now - 0.1),
            engaged: true,
            last_fix_s: Some(now - 0.1),
            planner_blocked: false,
            has_waypoints: true,
        }
    }

    #[test]
    fn the_table_in_order() {
        assert_eq!(decide(&ok(10.0), &T), Action::Track);
        let stale = FailsafeInputs {
            last_fix_s: Some(9.4),
            ..ok(10.0)
        };
        assert_eq!(decide(&stale, &T), Action::Hold(HoldReason::StaleState));
        let exactly = FailsafeInputs {
            last_fix_s: Some(9.5),
            ..ok(10.0)
        };
        assert_eq!(
            decide(&exactly, &T),
            Action::Track,
            "the timeout is inclusive"
        );
        let never = FailsafeInputs {
            last_fix_s: None,
            ..ok(10.0)
        };
        assert_eq!(decide(&never, &T), Action::Hold(HoldReason::StaleState));
        let blocked = FailsafeInputs {
            planner_blocked: true,
            ..ok(10.0)
        };
        assert_eq!(
            decide(&blocked, &T),
            Action::Hold(HoldReason::PlannerBlocked)
        );
        let done = FailsafeInputs {
            has_waypoints: false,
            ..ok(10.0)
        };
        assert_eq!(decide(&done, &T), Action::Hold(HoldReason::MissionComplete));
        // Link loss wins over everything.
        let lost = FailsafeInputs {
            last_heartbeat_s: Some(6.9),
            planner_blocked: true,
            last_fix_s: None,
            ..ok(10.0)
        };
        assert_eq!(decide(&lost, &T), Action::Silent);
        let no_hb = FailsafeInputs {
            last_heartbeat_s: None,
            ..ok(10.0)
        };
        assert_eq!(decide(&no_hb, &T), Action::Silent);
        // Not engaged (wrong mode, disarmed): no motion, before any hold.
        let standby = FailsafeInputs {
            engaged: false,
            last_fix_s: None,
            planner_blocked: true,
            ..ok(10.0)
        };
        assert_eq!(decide(&standby, &T), Action::Standby);
        let lost_and_standby = FailsafeInputs {
            last_heartbeat_s: None,
            ..standby
        };
        assert_eq!(decide(&lost_and_standby, &T), Action::Silent);
    }

    #[test]
    fn progress_monitor_reports_only_without_progress() {
        // 0.05 m of progress per second counts (> 0.04 m) at every step.
        let mut m = ProgressMonitor::new(10.0, 0.04);
        let w = Some(Vector3::new(10.0, 0.0, 0.0));
        // Approaching: never unreachable.
        for k in 0..100 {
            let t = k as f64;
            assert!(!m.update(t, w, &Vector3::new(0.05 * t, 0.0, 0.0)));
        }
        // Pushed back to x = 4.9 and stuck there (no closer than the best,
        // d = 5.05 m at t = 99): unreachable after 10 s, not before.
        let p = Vector3::new(4.9, 0.0, 0.0);
        assert!(!m.update(105.0, w, &p));
        assert!(!m.update(109.0, w, &p));
        assert!(m.update(110.5, w, &p));
        // A new target restarts the clock.
        assert!(!m.update(111.0, Some(Vector3::zeros()), &p));
        assert!(!m.update(111.0, None, &p));
    }
}
