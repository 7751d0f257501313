//! The global fallback planner: what takes over when the paper's band is stuck, and the cheap
//! cold start of a new band.
//!
//! The elastic band of Sec. 3 is a local method; the paper's conclusion (Sec. 6–7) calls for a
//! global planner beside it. This module is that planner, on the band's own geometry (parry
//! shapes in an [`ObstacleSet`](crate::ObstacleSet), the seafloor `z_max(x, y)`, the surface
//! `z = 0`; obstacles already grown by the vehicle, Eq. 4):
//!
//! | file | what |
//! |---|---|
//! | [`params`] | [`FallbackParams`]: on/off, lattice spacing, clearance levels, budgets |
//! | [`clearance`] | exact point and segment clearance to obstacles, surface, seafloor |
//! | `lattice` | the sparse lattice's hash map and neighbour offsets |
//! | [`search`] | [`GlobalSearch`]: weighted Lazy Theta*, resumable under a work budget |
//! | `shortcut` | string pulling and tightening of the found path |
//! | [`cold_start()`] | a new band whose legs follow planned paths |
//! | [`fallback`] | [`Fallback`]: stuck detection → search → reseed, one step per GNC step |
//!
//! # In the GNC loop (what the Pilot calls)
//! ```
//! use seaband_planner::global::{cold_start, Fallback, FallbackParams};
//! use seaband_planner::{BandParams, Obstacle, ObstacleSet, Seafloor, Vec3};
//!
//! let mut obstacles = ObstacleSet::new();
//! obstacles.insert(Obstacle::cuboid(Vec3::new(10.0, 0.0, 10.0), Vec3::new(1.0, 6.0, 6.0), 0.0));
//! let (seafloor, params) = (Seafloor::None, FallbackParams::default());
//! let mut vehicle = Vec3::new(0.0, 0.0, 10.0);
//! let waypoints = [Vec3::new(20.0, 0.0, 10.0)];
//!
//! // Mission start: a band whose legs already go around the obstacles.
//! let start = cold_start(BandParams::field(), &params, vehicle, &waypoints, &obstacles, &seafloor)?;
//! let mut fallback = Fallback::new(params)?;
//! fallback.begin(&start); // a relapse right after the cold start is held on its path
//! let mut band = start.band;
//! for _ in 0..100 {
//!     // Every GNC step (dt_s = 0.1 s here): the paper's band, then the fallback.
//!     let report = band.update(vehicle, &obstacles, &seafloor);
//!     let fb = fallback.step(0.1, &mut band, &report, &obstacles, &seafloor);
//!     // fb.progress: Advancing / Stuck { reason } / Finished; fb.search: the running search;
//!     // fb.reseeded: the band was replaced by one along a global path in this step.
//!     assert!(!fb.progress.is_stuck() || fb.search.is_some() || fb.reseeded.is_some());
//!     // guidance(.., band.bubbles(), ..) as before; the vehicle moves:
//!     let next = band.bubbles().get(1).map_or(vehicle, |b| b.center);
//!     vehicle += (next - vehicle).cap_magnitude(0.05);
//! }
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```
//! * Feed [`Fallback::step`] the `dt_s` since the previous step, the band (mutably: a reseed
//!   replaces it), the report of this step's [`Band::update`](crate::Band::update) and the same
//!   geometry. It returns a [`FallbackReport`]. On a new mission call [`Fallback::begin`] with
//!   the cold start (or [`Fallback::reset`] for a band made otherwise).
//! * With [`FallbackParams::enabled`] `= false` the fallback only reports progress (the paper's
//!   band alone); create the band with [`Band::new`](crate::Band::new) then, not
//!   [`cold_start()`].
//! * Cost per step is bounded by [`FallbackParams::work_per_step`] (work units, not time).
//!
//! See `ARCHITECTURE.md`, "Global fallback planner", for why this algorithm.

pub mod clearance;
pub mod cold_start;
pub mod fallback;
mod lattice;
pub mod params;
pub mod search;
mod shortcut;

pub use cold_start::{ColdStart, LegStart, cold_start};
pub use fallback::{Fallback, FallbackReport};
pub use params::{FallbackParams, Level};
pub use search::{GlobalSearch, NoPathReason, SearchStats, SearchStatus};
