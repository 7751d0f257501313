//! # seaband-autopilot
//!
//! Control and navigation that run on the vehicle's computer (paper Sec. 4.2,
//! 4.3, 5.2.1, 6.2): usable by the simulator (`seaband-sim`) and by the
//! hardware driver alike. It depends on `nalgebra`, `thiserror` and
//! `seaband-vehicles` only — no Rapier, no Rerun, no I/O.
//!
//! **`no_std`.** With `default-features = false` (no `std` feature) the crate
//! is `no_std` + `alloc` and builds for a microcontroller
//! (`--target thumbv7em-none-eabihf`); it then takes the vehicle model from
//! `seaband-vehicles` without its URDF loader. Square roots, `sin_cos`,
//! `ceil` and `powf` go through nalgebra's `ComplexField`: the standard
//! library's functions with `std` (bit-identical to the std-only crate it
//! was), libm's without.
//!
//! * [`Gsta`] — the generalised super-twisting sliding-mode controller of
//!   Eq. (27)–(30), presets [`GstaParams::simulation`] (Sec. 5.1.1) and
//!   [`GstaParams::field`] (Sec. 6.2).
//! * [`VelocityReference`], [`HeadingReference`] — Fossen Ch. 12 reference
//!   models giving `v_d, v̇_d` and `ψ_d, ψ̇_d, ψ̈_d` with saturated rates.
//! * [`PiSlidingMode`] — the lab-trial PI velocity + first-order
//!   sliding-mode heading controller of Sec. 5.2.1.
//! * [`Controller`] — either of the two, for the GNC loop to hold.
//! * [`Ekf`] — the 12-state EKF `[η, ν, b]` of Sec. 4.3 with the tuning of
//!   Sec. 6.2 ([`EkfParams::field`]), asynchronous [`Measurements`] fused
//!   at the time they were taken ([`Ekf::update_at`]: late ones by
//!   re-propagation from a bounded history, [`HistoryParams`]), innovation
//!   gating and a covariance kept symmetric positive definite.
//! * [`ModelPerturbation`] — the estimator's and the controllers' models are
//!   a nominal [`seaband_vehicles::VehicleModel`] given by their user, e.g.
//!   the simulator's with identification errors; they never see the plant.
//! * [`ThrustAllocator`] — fault-tolerant thrust allocation over the working
//!   thrusters (box-constrained least squares, active set), per-thruster
//!   [`ThrusterHealth`], the achievable [`TauEnvelope`] and the steady
//!   speeds it allows ([`SpeedEnvelope`]); the plain `f = Bᵀ(BBᵀ)⁻¹τ` with
//!   clipping as [`AllocationMode::PseudoInverse`].
//!
//! It is not the guidance law (that is `seaband_planner::guidance`) nor the
//! rate limiter of the thrusters (`seaband_vehicles::ThrusterLimiter`).
//!
//! ```
//! use nalgebra::{Matrix4, Vector3, Vector4};
//! use seaband_autopilot::{
//!     ControlFeedback, ControlReference, Gsta, GstaParams, HeadingReference,
//!     HeadingReferenceParams, VelocityReference, VelocityReferenceParams,
//! };
//! # let model = seaband_vehicles::VehicleModel {
//! #     name: "doc".into(),
//! #     m_rb: Matrix4::from_diagonal(&Vector4::new(90.0, 90.0, 90.0, 13.0)),
//! #     m_a: Matrix4::from_diagonal(&Vector4::new(54.0, 72.0, 360.0, 5.2)),
//! #     added_mass_coriolis: Default::default(),
//! #     d_linear: Vector4::new(250.0, 200.0, 175.0, 15.0),
//! #     d_quadratic: Vector4::new(350.0, 350.0, 400.0, 75.0),
//! #     weight_n: 882.9, buoyancy_n: 881.99, thrusters: vec![], collision: vec![],
//! # };
//! let mut vref = VelocityReference::new(VelocityReferenceParams::default()).unwrap();
//! let mut href = HeadingReference::new(HeadingReferenceParams::default(), 0.0).unwrap();
//! let params = GstaParams { tau_max: Some(Vector4::new(250.0, 190.0, 235.0, 60.0)), ..GstaParams::simulation() };
//! let mut gsta = Gsta::new(params, &model).unwrap();
//! let (v_d, v_dot_d) = vref.update(0.1, &Vector3::new(0.25, 0.0, 0.0)).unwrap();
//! let (psi_d, psi_dot_d, psi_ddot_d) = href.update(0.1, 0.5).unwrap();
//! let reference = ControlReference { v_d, v_dot_d, psi_d, psi_dot_d, psi_ddot_d };
//! let state = ControlFeedback::from_state(&Vector4::zeros(), &Vector4::zeros(), &Vector4::zeros());
//! let tau = gsta.update(0.1, &state, &reference).unwrap();
//! assert!(tau.iter().all(|t| t.is_finite()));
//! ```

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

mod allocation;
mod angle;
mod controller;
mod ekf;
mod error;
mod feedback;
mod gsta;
mod math;
mod model;
mod pi_smc;
mod reference;

pub use allocation::{
    Allocation, AllocationMode, AllocatorParams, MAX_THRUSTERS, SpeedEnvelope, TauEnvelope,
    ThrustAllocator, ThrusterHealth, steady_speed,
};
pub use angle::{unwrap_towards, wrap_angle};
pub use controller::Controller;
pub use ekf::{
    ChannelSet, Ekf, EkfParams, EkfState, GateParams, HistoryParams, Matrix12, Measurements,
    USBL_CONSENSUS_MAX_WINDOW, UpdateOutcome, UsblConsensus, Vector8, Vector12,
};
pub use error::AutopilotError;
pub use feedback::{ControlFeedback, ControlReference};
pub use gsta::{AccelerationSource, Gsta, GstaParams, GstaStatus, Phi2Form, phi1, phi2};
pub use model::{ModelPerturbation, axis_force_limits, check_model, nonlinear_terms};
pub use pi_smc::{PiSlidingMode, PiSlidingModeParams};
pub use reference::{
    HeadingReference, HeadingReferenceParams, MAX_SUBSTEP_S, VelocityReference,
    VelocityReferenceParams,
};
