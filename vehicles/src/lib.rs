//! Vehicle descriptions for seaband: URDF files with the Gazebo extension tags
//! that Gazebo users already write, loaded into the 4-DOF maneuvering model of
//! the paper (Sec. 2, Eq. (1)–(2), App. A), with thrust allocation, saturation
//! and rate limit.
//!
//! What this crate is: the model (`M_RB`, `M_A`, `C(ν)`, `D(ν)`, `g`), the
//! thrusters and their allocation `f = Bᵀ(BBᵀ)⁻¹τ`, and the URDF loader. What
//! it is not: a simulator — integration, environment forces and contacts live
//! in `seaband-sim`; this crate has no Rapier and no I/O beyond reading a file.
//!
//! Frames: the model is in body FRD / world NED; URDF files are REP 103 (FLU)
//! and are converted once, in [`frames`]. The file format and the seaband
//! extension elements are described in `vehicles/README.md`.
//!
//! ```
//! use nalgebra::Vector4;
//! use seaband_vehicles::{Allocator, ThrusterLimiter, builtin};
//!
//! let argus = builtin::argus_mini();
//! assert_eq!(argus.mass_matrix()[(2, 2)], 450.0); // 90 + 360 kg (App. A)
//! let alloc = Allocator::new(&argus)?;
//! let f = alloc.allocate(&Vector4::new(100.0, 0.0, 0.0, 0.0));
//! let mut limiter = ThrusterLimiter::new(&argus);
//! let out = limiter.apply(&f, 0.01);
//! assert!(out.rate_limited.iter().any(|&r| r)); // 176.25 N/s from rest
//! # Ok::<(), seaband_vehicles::VehicleError>(())
//! ```
//!
//! Features: `std` and `urdf` (the URDF loader and [`builtin`]) are on by
//! default. With `default-features = false` the crate is `no_std` + `alloc`
//! and keeps the model, the thrusters, [`Allocator`] and [`ThrusterLimiter`].

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod allocation;
#[cfg(feature = "urdf")]
pub mod builtin;
pub mod error;
pub mod frames;
pub mod limiter;
pub mod model;
pub mod thruster;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use allocation::Allocator;
pub use error::VehicleError;
pub use limiter::{LimitedThrust, ThrusterLimiter};
pub use model::{CollisionShape, Vector4f, VehicleModel};
pub use thruster::Thruster;
#[cfg(feature = "urdf")]
pub use urdf::{load_urdf, parse_urdf};
