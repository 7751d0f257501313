//! # seaband-planner
//!
//! The elastic-band path planner of Amundsen et al., "Three-dimensional obstacle avoidance
//! and path planning for unmanned underwater vehicles using elastic bands" (Sec. 3, Algorithm
//! 1), its guidance law (Sec. 4.1), and the variants used in the paper's trials (net
//! repulsion Eq. 31, Eq. 32–33 and vertical-only deformation of the lab trials), on exact
//! distances to [parry](https://parry.rs) shapes indexed by parry's BVH.
//!
//! Beyond the paper: a velocity-aware (space-time) band for moving obstacles
//! ([`ObstacleMotion::Predict`], issue 12), where each bubble sees the volume an obstacle
//! sweeps over the bubble's arrival-time window; the paper's band is the default.
//!
//! It is pure computation: no I/O, no simulator, no viewer; `no_std` + `alloc` with the `std`
//! feature off. World frame NED (`z` = depth, positive down, surface at `z = 0`), SI units,
//! radians.
//!
//! | module | what | paper |
//! |---|---|---|
//! | [`params`] | [`BandParams`] and presets, [`ObstacleMotion`] | Sec. 5.1.1, Table 1a, Table 2 |
//! | [`forces`] | one function per equation | Eq. (10), (12)–(13), (15), (17), (19)–(22), (31), (33) |
//! | [`obstacle`] | [`Obstacle`], [`ObstacleSet`] (BVH) | Sec. 3.3 obstacles, generalised to shapes |
//! | [`seafloor`] | [`Seafloor`] `z_max(x, y)` | Eq. (3), (16)–(17) |
//! | [`band`] | [`Band`], [`Band::update`] | Sec. 3.2–3.5, Algorithm 1 |
//! | [`guidance`](mod@guidance) | velocity, course, elevation, speed | Eq. (23)–(26), (32) |
//! | [`progress`] | [`ProgressMonitor`]: is the band stuck? | Sec. 6 (local minima) |
//! | [`global`] | global fallback planner, cold start, reseeding | Sec. 7.1 (future work) |
//! | [`distance_cache`] | skip bounds for distance queries (not wired in yet) | — |
//!
//! ```
//! use seaband_planner::{Band, BandParams, BandStatus, Obstacle, ObstacleSet, Seafloor, Vec3};
//! use seaband_planner::guidance::{guidance, GuidanceParams};
//!
//! // Field case 6.2.2: from w1 to w2 with obstacle O1 (Eq. 35–36).
//! let mut obstacles = ObstacleSet::new();
//! obstacles.insert(Obstacle::ball(Vec3::new(8.0, 19.0, 2.0), 1.0));
//! let mut band = Band::new(BandParams::field(), Vec3::new(8.0, 15.0, 3.0),
//!                          &[Vec3::new(8.0, 22.0, 3.0)]).unwrap();
//! let mut report = band.update(Vec3::new(8.0, 15.0, 3.0), &obstacles, &Seafloor::None);
//! for _ in 0..20 {
//!     report = band.update(Vec3::new(8.0, 15.0, 3.0), &obstacles, &Seafloor::None);
//! }
//! assert!(report.min_clearance > 0.0);
//! assert!(!matches!(report.status, BandStatus::Blocked(_)));
//! let out = guidance(&GuidanceParams::field(), band.params(), band.bubbles(),
//!                    Vec3::new(8.0, 15.0, 3.0), 0.0);
//! assert!(out.speed > 0.0);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod band;
pub mod distance_cache;
pub mod forces;
pub mod global;
pub mod guidance;
pub mod numerics;
pub mod obstacle;
pub mod params;
pub mod progress;
pub mod seafloor;

/// A point or vector in the world frame (NED, `z` = depth, positive down) \[m\].
pub type Vec3 = nalgebra::Vector3<f64>;

pub use band::{
    Band, BandError, BandStatus, BlockedReason, Bubble, BubbleForces, DegradedReason, UpdateReport,
};
pub use guidance::{GuidanceOutput, GuidanceParams, SpeedLaw};
pub use obstacle::{
    NetSide, Obstacle, ObstacleError, ObstacleId, ObstacleKind, ObstacleSet, SurfaceQuery,
    pose_from_translation_yaw,
};
pub use params::{
    BandParams, Deformation, Discretization, ObstacleMotion, ParamsError, Prediction, Repulsion,
    StepRule,
};
/// parry's pose type (glam-based), re-exported so callers need not depend on parry directly.
pub use parry3d_f64::math::Pose;
/// parry's shared shape type.
pub use parry3d_f64::shape::SharedShape;
pub use progress::{Progress, ProgressMonitor, ProgressParams, StuckReason};
pub use seafloor::{HeightGrid, Seafloor, SeafloorError};
