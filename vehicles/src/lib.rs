//! Vehicle descriptions for seaband: the URDF and SDF files Gazebo and
//! uuv_simulator users already write (gz-sim `Hydrodynamics`/`Thruster`
//! systems, uuv_simulator `UnderwaterObjectPlugin`/`ThrusterPlugin`), loaded
//! into the 4-DOF maneuvering model of the paper (Sec. 2, Eq. (1)–(2), App. A),
//! with thrust allocation, saturation and rate limit.
//!
//! What this crate is: the model (`M_RB`, `M_A`, `C(ν)`, `D(ν)`, `g`), the
//! thrusters and their allocation `f = Bᵀ(BBᵀ)⁻¹τ`, and the loaders
//! ([`load_vehicle`] recognises the format by content: [`urdf`], [`sdf`], with
//! the plugins of [`gz`] or [`uuv`], reduced to 4-DOF by [`reduce`]). What it
//! is not: a simulator — integration, environment forces and contacts live in
//! `seaband-sim`; this crate has no Rapier and no I/O beyond reading a file,
//! and it prints nothing (warnings are returned, [`LoadWarning`]).
//!
//! Frames: the model is in body FRD / world NED; Gazebo files are REP 103
//! (FLU) and are converted once, in [`frames`]. The formats, the conventions,
//! what is dropped and the seaband extension elements are described in
//! `vehicles/README.md`.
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
//! Any supported file, with what the loader had to drop or assume:
//!
//! ```
//! use seaband_vehicles::{VehicleFormat, parse_vehicle};
//!
//! let sdf = r#"<sdf version="1.9"><model name="rov">
//!   <link name="hull"><inertial><mass>10</mass></inertial></link>
//!   <link name="prop"><pose>-0.3 0 0 0 0 0</pose><inertial><mass>0.01</mass></inertial></link>
//!   <joint name="prop_joint" type="revolute">
//!     <parent>hull</parent><child>prop</child><axis><xyz>1 0 0</xyz></axis>
//!   </joint>
//!   <plugin filename="gz-sim-hydrodynamics-system" name="gz::sim::systems::Hydrodynamics">
//!     <link_name>hull</link_name><xUabsU>-20</xUabsU><xV>-0.1</xV><nR>-4</nR>
//!   </plugin>
//!   <plugin filename="gz-sim-thruster-system" name="gz::sim::systems::Thruster">
//!     <joint_name>prop_joint</joint_name><max_thrust_cmd>40</max_thrust_cmd>
//!   </plugin>
//! </model></sdf>"#;
//! let v = parse_vehicle(sdf, "rov.sdf")?;
//! assert_eq!(v.format, VehicleFormat::Sdf { version: "1.9".into() });
//! assert_eq!(v.model.d_quadratic[0], 20.0); // Fossen's −20 → positive damping
//! assert_eq!(v.model.thrusters[0].f_max, 40.0);
//! // xV (sway velocity → surge force) cannot be carried by the diagonal
//! // damping; with no sway damping at all it is large, hence a warning.
//! assert_eq!(v.warnings[0].element, "xV");
//! # Ok::<(), seaband_vehicles::VehicleError>(())
//! ```
//!
//! Features: `std` and `urdf` (the URDF and SDF loaders and [`builtin`]) are on by
//! default. With `default-features = false` the crate is `no_std` + `alloc`
//! and keeps the model, the thrusters, [`Allocator`] and [`ThrusterLimiter`].

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod allocation;
#[cfg(feature = "urdf")]
mod assemble;
#[cfg(feature = "urdf")]
mod body;
#[cfg(feature = "urdf")]
pub mod builtin;
pub mod error;
pub mod frames;
#[cfg(feature = "urdf")]
pub mod gz;
pub mod limiter;
#[cfg(feature = "urdf")]
pub mod load;
pub mod model;
#[cfg(feature = "urdf")]
mod plugins;
#[cfg(feature = "urdf")]
pub mod reduce;
#[cfg(feature = "urdf")]
pub mod sdf;
#[cfg(feature = "urdf")]
pub mod thrust_command;
pub mod thruster;
#[cfg(feature = "urdf")]
pub mod urdf;
#[cfg(feature = "urdf")]
pub mod uuv;
#[cfg(feature = "urdf")]
pub mod warning;
#[cfg(feature = "urdf")]
mod xml;

pub use allocation::Allocator;
#[cfg(feature = "urdf")]
pub use assemble::GRAVITY_M_S2;
pub use error::VehicleError;
#[cfg(feature = "urdf")]
pub use gz::{GZ_DEFAULT_MAX_THRUST_N, GZ_DEFAULT_MIN_THRUST_N};
pub use limiter::{LimitedThrust, ThrusterLimiter};
#[cfg(feature = "urdf")]
pub use load::{LoadedVehicle, SUPPORTED_FORMATS, VehicleFormat, load_vehicle, parse_vehicle};
pub use model::{AddedMassCoriolis, CollisionShape, Vector4f, VehicleModel};
#[cfg(feature = "urdf")]
pub use plugins::HydrodynamicsSource;
#[cfg(feature = "urdf")]
pub use thrust_command::{ThrustCommand, ThrustConversion};
pub use thruster::Thruster;
#[cfg(feature = "urdf")]
pub use urdf::{load_urdf, parse_urdf};
#[cfg(feature = "urdf")]
pub use warning::{LARGE_DROPPED_TERM_RATIO, LoadWarning, WarningKind};
