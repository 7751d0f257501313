//! Stuck detection: is the band making progress towards its current waypoint?
//!
//! An elastic band is a local method (the paper, Sec. 6: "prone to getting stuck in local
//! minima"). A band is **stuck** when
//!
//! * **no progress**: the distance from the vehicle to the current waypoint *along the band*
//!   ([`distance_to_waypoint_along_band`]) has not decreased by at least
//!   [`ProgressParams::min_progress_m`] for [`ProgressParams::window_s`] seconds, or
//! * **blocked**: every update for the last [`ProgressParams::blocked_s`] seconds reported
//!   [`BandStatus::Blocked`] (the band is not collision-free and cannot get free by itself).
//!
//! The window is kept in O(1) memory: the monitor remembers the best (smallest) distance seen
//! since the window started and when it was last improved by `min_progress_m`; "no decrease
//! by `min_progress_m` within `window_s`" is exactly `t − t_best ≥ window_s`. Reaching a
//! waypoint, a new mission and a reseeded band restart the window ([`ProgressMonitor::reset`]).
//!
//! Time is whatever the caller feeds in `dt_s` (simulated seconds in the simulator), so the
//! result is deterministic. At 10 Hz the defaults are 300 updates (no progress) and 30
//! updates (blocked).

use crate::band::{Band, BandStatus, UpdateReport};
use crate::params::ParamsError;

/// Window lengths and tolerance of the stuck detector.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ProgressParams {
    /// Length of the no-progress window \[s\]. > 0. Default: 30 s (300 updates at 10 Hz; at
    /// the field preset's slowest commanded speed, 0.05 m/s, the vehicle covers 1.5 m in it).
    /// 10 s flagged the paper's field case 6.2.2 as stuck ten times in the simulator (the
    /// vehicle diving under O1 against the current makes little along-band progress for
    /// 10-20 s), and each false alarm replaced the paper's band by a global path.
    pub window_s: f64,
    /// Decrease of the along-band distance to the waypoint that counts as progress \[m\]. > 0.
    /// Default: 0.25 m.
    pub min_progress_m: f64,
    /// How long the band must stay [`BandStatus::Blocked`] to be stuck \[s\]. > 0. Default: 3 s
    /// (30 updates at 10 Hz: long enough for a band started through an obstacle to push itself
    /// out, short enough that a vehicle following a blocked band at 0.5 m/s covers 1.5 m).
    pub blocked_s: f64,
}

impl Default for ProgressParams {
    fn default() -> Self {
        Self {
            window_s: 30.0,
            min_progress_m: 0.25,
            blocked_s: 3.0,
        }
    }
}

impl ProgressParams {
    /// Checks that every value is finite and positive.
    pub fn validate(&self) -> Result<(), ParamsError> {
        for (field, value) in [
            ("window_s", self.window_s),
            ("min_progress_m", self.min_progress_m),
            ("blocked_s", self.blocked_s),
        ] {
            if !value.is_finite() {
                return Err(ParamsError::NotFinite { field, value });
            }
            if value <= 0.0 {
                return Err(ParamsError::NotPositive { field, value });
            }
        }
        Ok(())
    }
}

/// Why a band is stuck.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum StuckReason {
    /// The along-band distance to the waypoint did not decrease by `min_progress_m` within
    /// `window_s`.
    NoProgress,
    /// Every update for `blocked_s` was [`BandStatus::Blocked`].
    Blocked,
}

/// The stuck detector's verdict after an update.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Progress {
    /// No waypoint left: nothing to make progress towards.
    Finished,
    /// Progressing (or not yet long enough without progress to tell).
    Advancing {
        /// Along-band distance to the current waypoint \[m\].
        distance_m: f64,
        /// Time since the distance last decreased by `min_progress_m` \[s\].
        stalled_s: f64,
    },
    /// Stuck (see the [module docs](self)).
    Stuck {
        /// Why.
        reason: StuckReason,
        /// Along-band distance to the current waypoint \[m\].
        distance_m: f64,
    },
}

impl Progress {
    /// `true` for [`Progress::Stuck`].
    pub fn is_stuck(&self) -> bool {
        matches!(self, Progress::Stuck { .. })
    }
}

/// Length of the band from the vehicle (bubble 0) to the first waypoint bubble \[m\]; `None`
/// when the band holds no waypoint (mission finished).
pub fn distance_to_waypoint_along_band(band: &Band) -> Option<f64> {
    let bubbles = band.bubbles();
    let k = bubbles.iter().position(|b| b.is_waypoint)?;
    Some(
        bubbles[..=k]
            .windows(2)
            .map(|w| (w[1].center - w[0].center).norm())
            .sum(),
    )
}

/// The stuck detector. Feed it every update ([`ProgressMonitor::observe`]).
#[derive(Debug, Clone)]
pub struct ProgressMonitor {
    params: ProgressParams,
    /// Time since the window started \[s\].
    t_s: f64,
    /// Smallest along-band distance seen that improved on the previous best by
    /// `min_progress_m` \[m\], and when.
    best_m: f64,
    best_t_s: f64,
    /// Consecutive time the band has been blocked \[s\].
    blocked_for_s: f64,
    /// Remaining waypoints at the last observation (a change restarts the window).
    waypoints_left: usize,
}

impl ProgressMonitor {
    /// A monitor with validated parameters.
    pub fn new(params: ProgressParams) -> Result<Self, ParamsError> {
        params.validate()?;
        Ok(Self {
            params,
            t_s: 0.0,
            best_m: f64::INFINITY,
            best_t_s: 0.0,
            blocked_for_s: 0.0,
            waypoints_left: usize::MAX,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ProgressParams {
        &self.params
    }

    /// Restarts both windows (new mission, reseeded band).
    pub fn reset(&mut self) {
        self.t_s = 0.0;
        self.best_m = f64::INFINITY;
        self.best_t_s = 0.0;
        self.blocked_for_s = 0.0;
    }

    /// Records one update that took `dt_s` \[s\] since the previous one (a non-finite or
    /// negative `dt_s` counts as 0) and returns the verdict.
    pub fn observe(&mut self, dt_s: f64, band: &Band, report: &UpdateReport) -> Progress {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        let left = band.remaining_waypoints().len();
        if left != self.waypoints_left || report.waypoints_reached > 0 {
            self.waypoints_left = left;
            self.reset();
        }
        let Some(distance_m) = distance_to_waypoint_along_band(band) else {
            return Progress::Finished;
        };
        self.t_s += dt;
        if matches!(report.status, BandStatus::Blocked(_)) {
            self.blocked_for_s += dt;
        } else {
            self.blocked_for_s = 0.0;
        }
        if distance_m <= self.best_m - self.params.min_progress_m || !self.best_m.is_finite() {
            self.best_m = distance_m;
            self.best_t_s = self.t_s;
        }
        let stalled_s = self.t_s - self.best_t_s;
        if self.blocked_for_s >= self.params.blocked_s {
            Progress::Stuck {
                reason: StuckReason::Blocked,
                distance_m,
            }
        } else if stalled_s >= self.params.window_s {
            Progress::Stuck {
                reason: StuckReason::NoProgress,
                distance_m,
            }
        } else {
            Progress::Advancing {
                distance_m,
                stalled_s,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use crate::band::BlockedReason;
    use crate::obstacle::{Obstacle, ObstacleSet};
    use crate::params::BandParams;
    use crate::seafloor::Seafloor;

    fn report(status: BandStatus) -> UpdateReport {
        UpdateReport {
            status,
            iterations: 1,
            bubbles: 2,
            insertions: 0,
            removals: 0,
            min_clearance: f64::INFINITY,
            waypoints_reached: 0,
        }
    }

    #[test]
    fn defaults_are_documented() {
        let p = ProgressParams::default();
        assert_eq!(
            (p.window_s, p.min_progress_m, p.blocked_s),
            (30.0, 0.25, 3.0)
        );
        assert!(p.validate().is_ok());
        assert!(
            ProgressParams {
                window_s: 0.0,
                ..p.clone()
            }
            .validate()
            .is_err()
        );
        assert!(
            ProgressParams {
                blocked_s: f64::NAN,
                ..p
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn along_band_distance() {
        let band = Band::new(
            BandParams::field(),
            Vec3::zeros(),
            &[Vec3::new(3.0, 4.0, 0.0), Vec3::new(3.0, 4.0, 10.0)],
        )
        .unwrap();
        assert!((distance_to_waypoint_along_band(&band).unwrap() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn no_progress_fires_after_the_window_and_not_before() {
        let goal = Vec3::new(20.0, 0.0, 5.0);
        let mut band = Band::new(BandParams::field(), Vec3::new(0.0, 0.0, 5.0), &[goal]).unwrap();
        let params = ProgressParams {
            window_s: 10.0,
            ..ProgressParams::default()
        };
        let mut m = ProgressMonitor::new(params).unwrap();
        let set = ObstacleSet::new();
        // Advancing 0.1 m per 0.1 s: never stuck.
        let mut x = 0.0;
        for _ in 0..150 {
            x += 0.1;
            let r = band.update(Vec3::new(x, 0.0, 5.0), &set, &Seafloor::None);
            assert!(!m.observe(0.1, &band, &r).is_stuck());
        }
        // Holding still: stuck once 10 s have passed since the last 0.25 m of progress.
        let mut stuck_at = None;
        for k in 1..=120 {
            let r = band.update(Vec3::new(x, 0.0, 5.0), &set, &Seafloor::None);
            if m.observe(0.1, &band, &r).is_stuck() {
                stuck_at = Some(k);
                break;
            }
        }
        // The best was set at most 0.25 m (2.5 updates) before holding started.
        let k = stuck_at.expect("holding still must be detected");
        assert!((97..=101).contains(&k), "stuck after {k} updates");
        let r = band.update(Vec3::new(x, 0.0, 5.0), &set, &Seafloor::None);
        assert!(matches!(
            m.observe(0.1, &band, &r),
            Progress::Stuck {
                reason: StuckReason::NoProgress,
                ..
            }
        ));
        // Crawling below tolerance (0.2 m per 10 s) is still stuck after a reset.
        m.reset();
        let mut stuck = false;
        for _ in 0..110 {
            x += 0.002;
            let r = band.update(Vec3::new(x, 0.0, 5.0), &set, &Seafloor::None);
            stuck |= m.observe(0.1, &band, &r).is_stuck();
        }
        assert!(stuck);
    }

    #[test]
    fn blocked_fires_after_blocked_s_and_clears() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::ball(Vec3::new(10.0, 0.0, 5.0), 3.0));
        let band = Band::new(
            BandParams::field(),
            Vec3::new(0.0, 0.0, 5.0),
            &[Vec3::new(20.0, 0.0, 5.0)],
        )
        .unwrap();
        let mut m = ProgressMonitor::new(ProgressParams::default()).unwrap();
        let blocked = report(BandStatus::Blocked(BlockedReason::Collision));
        for _ in 0..29 {
            assert!(!m.observe(0.1, &band, &blocked).is_stuck());
        }
        assert_eq!(
            m.observe(0.1, &band, &blocked),
            Progress::Stuck {
                reason: StuckReason::Blocked,
                distance_m: 20.0
            }
        );
        // One unblocked update clears the blocked window (no-progress has 7 s left).
        assert!(!m.observe(0.1, &band, &report(BandStatus::Ok)).is_stuck());
        // NaN and negative dt count as 0.
        for _ in 0..1000 {
            assert!(!m.observe(f64::NAN, &band, &blocked).is_stuck());
            assert!(!m.observe(-1.0, &band, &blocked).is_stuck());
        }
    }

    #[test]
    fn reaching_a_waypoint_restarts_the_window() {
        let set = ObstacleSet::new();
        let w1 = Vec3::new(5.0, 0.0, 5.0);
        let mut band = Band::new(
            BandParams::field(),
            Vec3::new(0.0, 0.0, 5.0),
            &[w1, Vec3::new(5.0, 30.0, 5.0)],
        )
        .unwrap();
        let mut m = ProgressMonitor::new(ProgressParams::default()).unwrap();
        let r = band.update(Vec3::new(0.0, 0.0, 5.0), &set, &Seafloor::None);
        m.observe(0.1, &band, &r);
        for _ in 0..95 {
            let r = band.update(Vec3::new(0.0, 0.0, 5.0), &set, &Seafloor::None);
            assert!(!m.observe(0.1, &band, &r).is_stuck());
        }
        // Pop w1: the window restarts, so 5 more seconds are not enough.
        let r = band.update(w1, &set, &Seafloor::None);
        assert_eq!(r.waypoints_reached, 1);
        assert!(!m.observe(0.1, &band, &r).is_stuck());
        for _ in 0..50 {
            let r = band.update(w1, &set, &Seafloor::None);
            assert!(!m.observe(0.1, &band, &r).is_stuck());
        }
        // Finished missions are never stuck.
        let r = band.update(Vec3::new(5.0, 30.0, 5.0), &set, &Seafloor::None);
        assert_eq!(m.observe(0.1, &band, &r), Progress::Finished);
    }
}
