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

pub mod allocation;
mod assemble;
mod body;
pub mod builtin;
pub mod error;
pub mod frames;
pub mod gz;
pub mod limiter;
pub mod load;
pub mod model;
mod plugins;
pub mod reduce;
pub mod sdf;
pub mod thrust_command;
pub mod thruster;
pub mod urdf;
pub mod uuv;
pub mod warning;
mod xml;

pub use allocation::Allocator;
pub use assemble::GRAVITY_M_S2;
pub use error::VehicleError;
pub use gz::{GZ_DEFAULT_MAX_THRUST_N, GZ_DEFAULT_MIN_THRUST_N};
pub use limiter::{LimitedThrust, ThrusterLimiter};
pub use load::{LoadedVehicle, SUPPORTED_FORMATS, VehicleFormat, load_vehicle, parse_vehicle};
pub use model::{AddedMassCoriolis, CollisionShape, Vector4f, VehicleModel};
pub use plugins::HydrodynamicsSource;
pub use thrust_command::{ThrustCommand, ThrustConversion};
pub use thruster::Thruster;
pub use urdf::{load_urdf, parse_urdf};
pub use warning::{LARGE_DROPPED_TERM_RATIO, LoadWarning, WarningKind};
