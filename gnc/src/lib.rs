//! # seaband-gnc
//!
//! The pilot that every seaband vehicle flies: the simulator (`seaband-sim`), the hardware
//! driver (`seaband-driver`) and, being `no_std` + `alloc` without its default `std` feature,
//! a microcontroller (`--target thumbv7em-none-eabihf`). No I/O, no Rapier: it depends on
//! `seaband-planner`, `seaband-vehicles` (the model only) and `seaband-autopilot`.
//!
//! * [`Pilot`] owns the elastic band (Sec. 3, Algorithm 1) and its global fallback
//!   (`seaband_planner::global::Fallback`, stepped after every band update), the guidance law
//!   (Eq. 23–26, or 32), both reference models (Fossen ch. 12) and the low-level controller
//!   (the GSTA of Eq. 27–30 or the lab PI/sliding mode of Sec. 5.2.1).
//!   [`Pilot::step`]`(dt, &NavState, &ObstacleSet, &Seafloor) -> PilotOutput` does one GNC
//!   step: [`Pilot::plan`] (band, fallback, guidance, the heading rule) then
//!   [`Pilot::control`] (reference models, controller). A vehicle with a failsafe between
//!   the two (the driver holds on a stale fix or a blocked band) calls the halves itself.
//!   A mission starts with [`Pilot::set_mission`] (the band from the straight line,
//!   Algorithm 1 line 3) or [`Pilot::set_mission_cold`] (the band along the global paths of
//!   `seaband_planner::global::cold_start`, issue 13 §3, when the fallback is enabled).
//! * The rules the simulator and the driver used to decide separately are decided in
//!   [`Pilot`], once: the heading hold ([`HEADING_HOLD_HORIZONTAL_M`]), where ν̇ comes from
//!   (the vehicle's own velocity estimates), what a controller fault gives (zero force).
//! * [`ObstacleMirror`]: tracked obstacles kept as the planner's `ObstacleSet` under stable
//!   ids, incrementally (the driver's obstacle table and the simulator's world obstacles go
//!   through it).
//! * [`faults`]: failed thrusters (issue 16 §2): [`Pilot::set_thruster_health`] /
//!   [`Pilot::mark_thrusters_failed`] → allocation over the working thrusters
//!   ([`Pilot::allocate`]), the τ envelope ([`Pilot::envelope`]) and the guidance's `U_max`
//!   capped to it ([`faults::derated_u_max`]).
//! * [`frames`]: world ↔ body rotations and Eq. (23) in the world frame.
//! * [`layout`]: the Rerun entity paths of a recording, as plain `&str` (no Rerun here), the
//!   one layout that the simulator's recording and the driver's live stream both log to.
//!
//! ```
//! use nalgebra::Vector4;
//! use seaband_autopilot::{GstaParams, HeadingReferenceParams, VelocityReferenceParams};
//! use seaband_gnc::{ControllerConfig, NavState, Pilot, PilotConfig, PilotStatus};
//! use seaband_planner::global::FallbackParams;
//! use seaband_planner::{BandParams, GuidanceParams, Obstacle, ObstacleSet, Seafloor, Vec3};
//!
//! let model = seaband_vehicles::builtin::argus_mini();
//! let config = PilotConfig {
//!     band: BandParams::field(),
//!     guidance: GuidanceParams::field(),
//!     fallback: Some(FallbackParams::default()),
//!     controller: ControllerConfig::Gsta(GstaParams::field()),
//!     velocity_reference: VelocityReferenceParams::default(),
//!     heading_reference: HeadingReferenceParams::default(),
//! };
//! let mut pilot = Pilot::new(config, &model)?;
//! let start = Vec3::new(8.0, 15.0, 3.0);
//! pilot.set_mission(start, 0.0, &[Vec3::new(8.0, 22.0, 3.0)])?;
//! let mut obstacles = ObstacleSet::new();
//! obstacles.insert(Obstacle::ball(Vec3::new(8.0, 19.0, 2.0), 1.0));
//! let nav = NavState { eta: Vector4::new(8.0, 15.0, 3.0, 0.0), nu: Vector4::zeros() };
//! let out = pilot.step(0.1, &nav, &obstacles, &Seafloor::None);
//! assert!(matches!(out.plan.status, PilotStatus::Band(_)));
//! assert!(out.plan.velocity_setpoint_world.y > 0.0); // east, towards the waypoint
//! assert!(out.control.tau.is_some_and(|t| t.iter().all(|x| x.is_finite())));
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod faults;
pub mod frames;
pub mod layout;
pub mod mirror;
mod pilot;
pub mod stats;

pub use frames::{body_to_world, course_velocity_world, world_to_body};
pub use mirror::{ObstacleMirror, Track, TrackedShape};
pub use pilot::{
    Control, ControllerConfig, ESTIMATE_POP_FRACTION, HEADING_HOLD_HORIZONTAL_M, NavState,
    POP_TRAVEL_RADII, Pilot, PilotConfig, PilotError, PilotOutput, PilotStatus, Plan,
    THRUSTER_FAULT, Target,
};
pub use seaband_autopilot::{unwrap_towards, wrap_angle};
pub use stats::DurationHistogram;
