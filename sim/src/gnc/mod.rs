//! The guidance, navigation and control loop of the paper's Fig. 3 / Fig. 11,
//! closed around the Rapier-backed vehicle:
//!
//! ```text
//! every physics step (world rate, default 100 Hz):
//!     truth → sensors' latency history →
//!     obstacles and the net pen move → thrusters (saturation, rate limit) →
//!     hydrodynamics (Eq. 1) → Rapier step → contacts → metrics (on the truth)
//! every GNC step (10 Hz field, 30 Hz simulation):
//!     sensors → EKF (each sample fused at the time it was taken) or truth →
//!     seaband_gnc::Pilot: band update (Sec. 3, Algorithm 1; waypoints popped on
//!     the estimate) → global fallback → guidance (Eq. 23–26 / 32) → reference
//!     models → GSTA or PI/SMC → thrusters
//! ```
//!
//! The pilot is the driver's too ([`pilot_config`] builds it from the world); this
//! loop adds the physics, the sensors, the metrics and the recording around it.
//!
//! The vehicle follows the band whatever its status, as in the paper: a
//! `blocked` band (its polyline crosses an obstacle somewhere, often on a later
//! leg) is reported as an event and counted in the metrics, not acted on. (The
//! hardware driver, which must be conservative, holds instead.)
//!
//! A run is a [`SimRun`]: `SimRun::new(&built, &options)`, then `step` until it returns
//! `false`, then `finish` (or [`run`] for all of it at once). Everything a run needs is in
//! the [`BuiltWorld`]; the world file is not read again.
//!
//! With an [`crate::external::ExternalCommand`] (software-in-the-loop) the planner, guidance and
//! estimator are replaced by whatever the external program sends; the pilot's
//! reference models and controller still track velocity setpoints
//! ([`seaband_gnc::Pilot::control`]), as ArduSub's GUIDED mode would.
//!
//! The loop is a pure function of the built world (seeded randomness only):
//! the same world and seed give bit-identical trajectories and metrics.

use nalgebra::Vector4;
use seaband_autopilot::{
    AutopilotError, HeadingReferenceParams, HistoryParams, ModelPerturbation,
    VelocityReferenceParams,
};
use seaband_gnc::{ControllerConfig, PilotConfig, PilotError};
use seaband_planner::Vec3;
use seaband_vehicles::VehicleModel;

use crate::build::{BuiltWorld, ControllerChoice, EstimatorChoice};
use crate::metrics::{RunMetrics, Timing};
use crate::telemetry::{Event, TelemetrySink};

mod run;
mod scene;
mod watch;

pub use run::SimRun;
pub use scene::scene_of;

/// How often the net pen's mesh follows the current and the waves (simulated s).
pub const NET_UPDATE_S: f64 = 1.0;

/// Why a run could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Building the physics world failed.
    #[error("cannot build the physics world: {0}")]
    Physics(String),
    /// Building the planner, controller or estimator failed.
    #[error("cannot set up {what}: {message}")]
    Setup {
        /// Which part.
        what: &'static str,
        /// Why.
        message: String,
    },
}

fn setup(what: &'static str) -> impl Fn(String) -> RunError {
    move |message| RunError::Setup { what, message }
}

/// Options of one run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Overrides the world's seed.
    pub seed: Option<u64>,
    /// Keep a time series (one row per GNC step) for `--csv`.
    pub collect_series: bool,
    /// Called with the simulated time now and then (for a progress bar).
    pub progress_every_s: Option<f64>,
}

/// One row of the time series (per GNC step).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SeriesRow {
    /// Time (s).
    pub t_s: f64,
    /// True position (m) and heading (rad).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
    /// ψ (rad).
    pub psi: f64,
    /// True body velocity (m/s).
    pub u: f64,
    /// v (m/s).
    pub v: f64,
    /// w (m/s).
    pub w: f64,
    /// r (rad/s).
    pub r: f64,
    /// References.
    pub u_d: f64,
    /// v_d.
    pub v_d: f64,
    /// w_d.
    pub w_d: f64,
    /// ψ_d.
    pub psi_d: f64,
    /// Estimated position (m) (= truth when truth is fed back).
    pub x_hat: f64,
    /// ŷ.
    pub y_hat: f64,
    /// ẑ.
    pub z_hat: f64,
    /// Smallest clearance to any obstacle now (m).
    pub clearance_m: f64,
    /// Bubbles in the band.
    pub bubbles: usize,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Deterministic metrics and expectation results.
    pub metrics: RunMetrics,
    /// Wall-clock figures.
    pub timing: Timing,
    /// Text events (waypoints, collisions, planner status changes).
    pub events: Vec<Event>,
    /// Time series, if asked for.
    pub series: Vec<SeriesRow>,
}

pub(crate) fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

pub(crate) fn arr(p: &Vec3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

pub(crate) fn yaw_quat(yaw: f64) -> [f64; 4] {
    let (s, c) = (yaw / 2.0).sin_cos();
    [0.0, 0.0, s, c]
}

/// The nominal model a controller or the estimator is given instead of the
/// plant (issue 10 §1.7): `plant` with a relative error `model_error` = e on
/// every DOF — added mass × (1 + e), linear damping × (1 − e), quadratic
/// damping × (1 + e) — the perturbation the EKF has always used
/// ([`ModelPerturbation`]). `e = 0` is the plant itself.
pub fn nominal_model(
    plant: &VehicleModel,
    model_error: f64,
) -> Result<VehicleModel, AutopilotError> {
    ModelPerturbation {
        added_mass_scale: Vector4::repeat(1.0 + model_error),
        linear_damping_scale: Vector4::repeat(1.0 - model_error),
        quadratic_damping_scale: Vector4::repeat(1.0 + model_error),
        buoyancy_offset_n: 0.0,
    }
    .apply(plant)
}

/// The models a run gives its controller and its estimator: neither is the
/// plant unless its model error is 0. By default the controller's is the
/// estimator's ([`BuiltWorld::controller_model_error`]).
#[derive(Debug, Clone)]
pub struct NominalModels {
    /// The low-level controller's `M̂, D̂, Ĉ, ĝ`.
    pub controller: VehicleModel,
    /// The EKF's, if the world runs one.
    pub estimator: Option<VehicleModel>,
}

/// The [`NominalModels`] of `built`.
pub fn nominal_models(built: &BuiltWorld) -> Result<NominalModels, RunError> {
    let controller = nominal_model(&built.vehicle, built.controller_model_error)
        .map_err(|e| setup("the controller's model")(e.to_string()))?;
    let estimator = match &built.estimator {
        EstimatorChoice::Truth => None,
        EstimatorChoice::Ekf { model_error, .. } => Some(
            nominal_model(&built.vehicle, *model_error)
                .map_err(|e| setup("the EKF model")(e.to_string()))?,
        ),
    };
    Ok(NominalModels {
        controller,
        estimator,
    })
}

/// The EKF's out-of-sequence history for sensors whose largest latency is
/// `max_latency_s` (s), at GNC step `gnc_dt` (s): long enough to fuse the
/// oldest sample at its own time ([`seaband_autopilot::Ekf::update_at`]), off without latency.
pub fn ekf_history(max_latency_s: f64, gnc_dt: f64) -> HistoryParams {
    if max_latency_s <= 0.0 {
        return HistoryParams::disabled();
    }
    HistoryParams {
        // One GNC step of margin: a sample is `max_latency_s` old when it arrives.
        max_latency_s: max_latency_s + gnc_dt,
        max_steps: (max_latency_s / gnc_dt).ceil() as usize + 3,
        ..HistoryParams::default()
    }
}

/// The [`seaband_gnc::Pilot`] configuration of `built`: its band, guidance and controller, the global
/// fallback only with the planner on, the default reference models. An open-loop world
/// (`OpenLoop`, `OpenLoopThrusters`) gets no controller: its schedule is the force.
pub fn pilot_config(built: &BuiltWorld) -> PilotConfig {
    PilotConfig {
        band: built.band.clone(),
        guidance: built.guidance.clone(),
        // Issue 13: stuck detection + global search + reseed, after every band update. With
        // `[planner] fallback = false` only the stuck detector runs (the paper's band alone).
        fallback: built.planner_enabled.then(|| built.fallback.clone()),
        controller: match &built.controller {
            ControllerChoice::Gsta(p) => ControllerConfig::Gsta(*p),
            ControllerChoice::PiSlidingMode(p) => ControllerConfig::PiSlidingMode(*p),
            ControllerChoice::OpenLoop(_) | ControllerChoice::OpenLoopThrusters(_) => {
                ControllerConfig::None
            }
        },
        velocity_reference: VelocityReferenceParams::default(),
        heading_reference: HeadingReferenceParams::default(),
    }
}

fn pilot_error(e: PilotError) -> RunError {
    let (what, message) = match e {
        PilotError::Band(e) => ("the band", e.to_string()),
        PilotError::Params { what, source } => (what, source.to_string()),
        PilotError::Autopilot { what, source } => (what, source.to_string()),
    };
    RunError::Setup { what, message }
}

/// Runs `built` to the end with `options` and evaluates its expectations: [`SimRun`]
/// without a sink, an external commander or progress.
pub fn run(built: &BuiltWorld, options: &RunOptions) -> Result<RunOutput, RunError> {
    SimRun::new(built, options)?.run_to_end()
}

/// [`run`] streaming to `sink` (if any).
pub fn run_with_sink(
    built: &BuiltWorld,
    options: &RunOptions,
    sink: Option<&mut dyn TelemetrySink>,
) -> Result<RunOutput, RunError> {
    SimRun::new(built, options)?.with_sink(sink).run_to_end()
}
