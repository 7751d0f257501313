//! The cheap cold start: a new band whose legs already follow clear paths.
//!
//! For each leg (vehicle → waypoint 1 → waypoint 2 …) a [`GlobalSearch`] runs with at most
//! [`FallbackParams::cold_start_work`] units of work: the straight leg when it keeps the first
//! level's clearance (one exact segment query), otherwise a lattice search and tightening.
//! A leg whose search runs out of work or finds nothing stays straight (the paper's start,
//! Algorithm 1 line 3), and the fallback can take over later. The band is then built with
//! [`Band::from_paths`]: bubbles along the paths, one evaluation pass, no relaxation.

use alloc::vec::Vec;

use crate::Vec3;
use crate::band::{Band, BandError, UpdateReport};
use crate::obstacle::ObstacleSet;
use crate::params::BandParams;
use crate::seafloor::Seafloor;

use super::params::FallbackParams;
use super::search::{GlobalSearch, NoPathReason, SearchStatus};

/// What the cold start did for one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum LegStart {
    /// The straight leg keeps the first level's clearance.
    Straight,
    /// A searched path with this many via points, keeping `clearance_m`.
    Planned {
        /// Via points between the leg's ends.
        vias: usize,
        /// Clearance the path keeps \[m\].
        clearance_m: f64,
    },
    /// The search used up its work: the leg starts straight.
    OutOfWork,
    /// No path: the leg starts straight.
    NoPath(NoPathReason),
}

/// A cold-started band.
#[derive(Debug, Clone)]
pub struct ColdStart {
    /// The band, evaluated once.
    pub band: Band,
    /// Its status after the evaluation (see [`Band::from_paths`]).
    pub report: UpdateReport,
    /// One entry per leg.
    pub legs: Vec<LegStart>,
    /// Each leg's path, from its start to its waypoint (two points for a straight leg).
    pub paths: Vec<Vec<Vec3>>,
    /// Work spent on the searches (expansions + exact queries).
    pub work: u64,
}

/// Plans every leg and builds the band (module docs).
pub fn cold_start(
    band_params: BandParams,
    params: &FallbackParams,
    vehicle: Vec3,
    waypoints: &[Vec3],
    obstacles: &ObstacleSet,
    seafloor: &Seafloor,
) -> Result<ColdStart, BandError> {
    band_params.validate()?;
    let mut vias = Vec::with_capacity(waypoints.len());
    let mut legs = Vec::with_capacity(waypoints.len());
    let mut paths = Vec::with_capacity(waypoints.len());
    let mut work = 0;
    let mut from = vehicle;
    for w in waypoints {
        let mut search = GlobalSearch::new(params, band_params.d_safe, from, *w);
        let status = search.step(params.cold_start_work, obstacles, seafloor);
        work += search.work();
        let (leg, via) = match status {
            SearchStatus::Found { clearance_m, .. } => {
                let p = search.path();
                let via = if p.len() > 2 {
                    p[1..p.len() - 1].to_vec()
                } else {
                    Vec::new()
                };
                let leg = if via.is_empty() {
                    LegStart::Straight
                } else {
                    LegStart::Planned {
                        vias: via.len(),
                        clearance_m,
                    }
                };
                (leg, via)
            }
            SearchStatus::NoPath(r) => (LegStart::NoPath(r), Vec::new()),
            _ => (LegStart::OutOfWork, Vec::new()),
        };
        legs.push(leg);
        let mut path = Vec::with_capacity(via.len() + 2);
        path.push(from);
        path.extend_from_slice(&via);
        path.push(*w);
        paths.push(path);
        vias.push(via);
        from = *w;
    }
    let (band, report) =
        Band::from_paths(band_params, vehicle, waypoints, &vias, obstacles, seafloor)?;
    Ok(ColdStart {
        band,
        report,
        legs,
        paths,
        work,
    })
}
