//! The fallback the GNC loop owns: stuck detection, the anytime global search, the reseed, and
//! holding the band on the global path where the paper's band cannot keep it.
//!
//! Each [`Fallback::step`] (once per GNC step, after [`Band::update`]):
//!
//! 1. feeds the stuck detector ([`ProgressMonitor`]);
//! 2. when the band is stuck (and no search ran out of options in the last `retry_s`), starts a
//!    [`GlobalSearch`] from the vehicle to the band's current waypoint, and continues it with
//!    at most `work_per_step` units of work per step;
//! 3. when the search finds a path and the band is still stuck, reseeds the band along it
//!    ([`Band::reseed`]) and restarts the stuck windows; the paper's band takes over from there;
//! 4. **relapse**: if the band is blocked again within `relapse_s` of a reseed for the same
//!    waypoint (its own forces pushed it back into collision: with Table 2's `k_seafloor = 0`
//!    nothing keeps a band out of the seafloor under a keel, for instance), the fallback *holds*
//!    the band on the global path: every step it reseeds the band along the part of the path
//!    still ahead of the vehicle, until the waypoint is reached (or the held path is itself
//!    blocked, which drops the hold and lets the detector and the search run again). The
//!    paper's band does not take over again on that leg. [`Band::update`] is still called
//!    every step (it moves the band to the vehicle and pops the waypoint when reached); its
//!    relaxation is overwritten by the held band. While held, [`FallbackReport::holding`] is `true` and
//!    [`FallbackReport::reseeded`] carries the band's status for the step.

use alloc::vec::Vec;

use crate::Vec3;
use crate::band::{Band, BandStatus, UpdateReport};
use crate::obstacle::ObstacleSet;
use crate::params::ParamsError;
use crate::progress::{Progress, ProgressMonitor};
use crate::seafloor::Seafloor;

use super::params::FallbackParams;
use super::search::{GlobalSearch, SearchStatus};

/// What one [`Fallback::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FallbackReport {
    /// The stuck detector's verdict for this update.
    pub progress: Progress,
    /// The search's status after this step; `None` when no search is running or finished in
    /// this step.
    pub search: Option<SearchStatus>,
    /// The band was replaced by one along a global path in this step (a reseed, or a held
    /// band): the report of that replacement (see [`Band::reseed`]), which supersedes the
    /// update's report for this step.
    pub reseeded: Option<UpdateReport>,
    /// The band is held on the global path (module docs, "relapse").
    pub holding: bool,
    /// Work done in this step (node expansions + exact queries), ≤ `work_per_step` plus one
    /// expansion's queries.
    pub work: u32,
}

/// A path the band was (re)seeded along, for the relapse rule.
#[derive(Debug, Clone)]
struct Reseeded {
    goal: Vec3,
    path: Vec<Vec3>,
    age_s: f64,
}

/// Stuck detector + global search + reseed. See [`crate::global`] for how a GNC loop uses it.
#[derive(Debug, Clone)]
pub struct Fallback {
    params: FallbackParams,
    monitor: ProgressMonitor,
    search: Option<GlobalSearch>,
    /// Time left before a new search may start after one that found nothing \[s\].
    retry_in_s: f64,
    reseeds: u32,
    /// The last reseed (for the relapse rule).
    last: Option<Reseeded>,
    /// The path the band is held on.
    held: Option<Reseeded>,
}

impl Fallback {
    /// A fallback with validated parameters.
    pub fn new(params: FallbackParams) -> Result<Self, ParamsError> {
        params.validate()?;
        Ok(Self {
            monitor: ProgressMonitor::new(params.progress.clone())?,
            params,
            search: None,
            retry_in_s: 0.0,
            reseeds: 0,
            last: None,
            held: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &FallbackParams {
        &self.params
    }

    /// The running search, if any.
    pub fn search(&self) -> Option<&GlobalSearch> {
        self.search.as_ref()
    }

    /// How many times the band was reseeded from a search (held steps not counted).
    pub fn reseeds(&self) -> u32 {
        self.reseeds
    }

    /// `true` while the band is held on a global path (module docs).
    pub fn is_holding(&self) -> bool {
        self.held.is_some()
    }

    /// The global path the band is held on, if any (module docs).
    pub fn held_path(&self) -> Option<&[Vec3]> {
        self.held.as_ref().map(|h| &h.path[..])
    }

    /// Starts a mission whose band came from [`cold_start`](super::cold_start()): like
    /// [`Fallback::reset`], and the first leg's planned path counts as a reseed, so a band that
    /// the paper's relaxation pushes into collision right after the cold start is held on it
    /// (module docs, "relapse").
    pub fn begin(&mut self, cold: &super::ColdStart) {
        self.reset();
        if let Some(path) = cold.paths.first().filter(|p| p.len() > 2)
            && let Some(&goal) = path.last()
        {
            self.last = Some(Reseeded {
                goal,
                path: path.clone(),
                age_s: 0.0,
            });
        }
    }

    /// Forgets the search and any held path and restarts the stuck windows (call on a new
    /// mission).
    pub fn reset(&mut self) {
        self.monitor.reset();
        self.search = None;
        self.retry_in_s = 0.0;
        self.last = None;
        self.held = None;
    }

    /// One GNC step, right after `report = band.update(..)` with the same geometry; `dt_s`
    /// \[s\] since the previous step. Never panics; does at most
    /// [`FallbackParams::work_per_step`] units of work (plus one expansion's queries) besides
    /// at most one reseed.
    pub fn step(
        &mut self,
        dt_s: f64,
        band: &mut Band,
        report: &UpdateReport,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> FallbackReport {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        let mut out = FallbackReport {
            progress: Progress::Finished,
            search: None,
            reseeded: None,
            holding: false,
            work: 0,
        };
        if !self.params.enabled {
            out.progress = self.monitor.observe(dt, band, report);
            return out;
        }
        self.retry_in_s = (self.retry_in_s - dt).max(0.0);
        let (Some(vehicle), Some(&goal)) = (
            band.bubbles().first().map(|b| b.center),
            band.remaining_waypoints().first(),
        ) else {
            self.search = None;
            self.held = None;
            out.progress = self.monitor.observe(dt, band, report);
            return out;
        };
        if let Some(l) = self.last.as_mut() {
            l.age_s += dt;
        }
        // Relapse: blocked again soon after a reseed for this waypoint → hold the path.
        // (The last reseed is consumed by the first blocked update after it.)
        if self.held.is_none()
            && matches!(report.status, BandStatus::Blocked(_))
            && let Some(l) = self.last.take()
            && l.goal == goal
            && l.age_s <= self.params.relapse_s
        {
            self.held = Some(l);
        }
        if let Some(r) = self.hold(band, vehicle, goal, obstacles, seafloor) {
            // The band is the held path this step: the detector sees its status.
            out.progress = self.monitor.observe(dt, band, &r);
            out.reseeded = Some(r);
            out.holding = true;
            return out;
        }
        let progress = self.monitor.observe(dt, band, report);
        out.progress = progress;
        // A search for another waypoint (reached meanwhile, or a new mission) is dropped.
        if self.search.as_ref().is_some_and(|s| s.goal() != goal) {
            self.search = None;
        }
        if self.search.is_none() && progress.is_stuck() && self.retry_in_s <= 0.0 {
            self.search = Some(GlobalSearch::new(
                &self.params,
                band.params().d_safe,
                vehicle,
                goal,
            ));
        }
        let Some(search) = self.search.as_mut() else {
            return out;
        };
        let before = search.work();
        let status = search.step(self.params.work_per_step, obstacles, seafloor);
        out.work = (search.work() - before).min(u64::from(u32::MAX)) as u32;
        out.search = Some(status);
        match status {
            SearchStatus::Found { .. } => {
                let path = search.path().to_vec();
                self.search = None;
                if progress.is_stuck()
                    && let Some(r) = self.reseed_from(band, vehicle, &path, obstacles, seafloor)
                {
                    out.reseeded = Some(r);
                    self.last = Some(Reseeded {
                        goal,
                        path,
                        age_s: 0.0,
                    });
                }
            }
            SearchStatus::NoPath(_) => {
                self.search = None;
                self.retry_in_s = self.params.retry_s;
            }
            _ => {}
        }
        out
    }

    /// While held: reseeds the band along the rest of the held path. `None` (and the hold is
    /// dropped) when there is none, the waypoint changed (reached), or the held band would be
    /// blocked.
    fn hold(
        &mut self,
        band: &mut Band,
        vehicle: Vec3,
        goal: Vec3,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> Option<UpdateReport> {
        let held = self.held.as_ref()?;
        if held.goal != goal {
            self.held = None;
            return None;
        }
        // The segment of the path closest to the vehicle; the via points after it remain.
        let p = &held.path;
        if p.len() < 2 {
            self.held = None;
            return None;
        }
        let mut best = (f64::INFINITY, 0);
        for (k, w) in p.windows(2).enumerate() {
            let d = super::clearance::point_segment_distance(&vehicle, &w[0], &w[1]);
            if d < best.0 {
                best = (d, k);
            }
        }
        // Past the last via point the held band is the straight rest of the leg.
        let via = &p[(best.1 + 1).min(p.len())..p.len().saturating_sub(1)];
        let mut candidate = band.clone();
        let r = candidate.reseed(vehicle, via, obstacles, seafloor).ok()?;
        if matches!(r.status, BandStatus::Blocked(_)) {
            self.held = None;
            return None;
        }
        *band = candidate;
        Some(r)
    }

    /// Reseeds from `path` (which starts where the vehicle was when the search started):
    /// first straight from the vehicle to the path's second point, else through the path's
    /// start. Keeps the old band when both would be blocked.
    fn reseed_from(
        &mut self,
        band: &mut Band,
        vehicle: Vec3,
        path: &[Vec3],
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> Option<UpdateReport> {
        if path.len() < 2 {
            return None;
        }
        let inner = &path[1..path.len() - 1];
        let with_start = &path[..path.len().saturating_sub(1)];
        let mut tries: [&[Vec3]; 2] = [inner, with_start];
        if path.first() == Some(&vehicle) {
            tries[1] = inner;
        }
        for via in tries {
            let mut candidate = band.clone();
            let Ok(r) = candidate.reseed(vehicle, via, obstacles, seafloor) else {
                continue;
            };
            if !matches!(r.status, BandStatus::Blocked(_)) {
                *band = candidate;
                self.monitor.reset();
                self.reseeds += 1;
                return Some(r);
            }
        }
        None
    }
}
