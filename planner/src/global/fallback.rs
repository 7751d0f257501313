//! The fallback the GNC loop owns: stuck detection, the anytime global search and the reseed,
//! one bounded [`Fallback::step`] per GNC step.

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
    /// The band was reseeded from a global path in this step: the reseed's report (see
    /// [`Band::reseed`]).
    pub reseeded: Option<UpdateReport>,
    /// Work done in this step (node expansions + exact queries), ≤ `work_per_step` plus one
    /// expansion's queries.
    pub work: u32,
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

    /// How many times the band was reseeded.
    pub fn reseeds(&self) -> u32 {
        self.reseeds
    }

    /// Forgets the search and restarts the stuck windows (call on a new mission).
    pub fn reset(&mut self) {
        self.monitor.reset();
        self.search = None;
        self.retry_in_s = 0.0;
    }

    /// One GNC step, right after `report = band.update(..)` with the same geometry; `dt_s`
    /// \[s\] since the previous step. Never panics; does at most
    /// [`FallbackParams::work_per_step`] units of work (plus one expansion's queries).
    pub fn step(
        &mut self,
        dt_s: f64,
        band: &mut Band,
        report: &UpdateReport,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> FallbackReport {
        let progress = self.monitor.observe(dt_s, band, report);
        let mut out = FallbackReport {
            progress,
            search: None,
            reseeded: None,
            work: 0,
        };
        if !self.params.enabled {
            return out;
        }
        if dt_s.is_finite() && dt_s > 0.0 {
            self.retry_in_s = (self.retry_in_s - dt_s).max(0.0);
        }
        let (Some(vehicle), Some(&goal)) = (
            band.bubbles().first().map(|b| b.center),
            band.remaining_waypoints().first(),
        ) else {
            self.search = None;
            return out;
        };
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
        let inner = &path[1.min(path.len())..path.len().saturating_sub(1)];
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
