//! [`Pilot`]: the guidance → reference → controller path of Fig. 3 / Fig. 11, once.

use alloc::vec::Vec;

use nalgebra::{ComplexField, Vector3, Vector4};
use seaband_autopilot::{
    Allocation, AutopilotError, ControlFeedback, ControlReference, Controller, GstaParams,
    HeadingReference, HeadingReferenceParams, PiSlidingModeParams, SpeedEnvelope, TauEnvelope,
    ThrusterHealth, VelocityReference, VelocityReferenceParams, unwrap_towards, wrap_angle,
};
use seaband_planner::global::{Fallback, FallbackParams, FallbackReport, cold_start};
use seaband_planner::guidance::guidance;
use seaband_planner::{
    Band, BandError, BandParams, BandStatus, GuidanceOutput, GuidanceParams, ObstacleMotion,
    ObstacleSet, ParamsError, Seafloor, UpdateReport, Vec3,
};
use seaband_vehicles::VehicleModel;

use crate::faults::{DeratedSpeed, ThrusterFaults, derated_u_max};
use crate::frames::{course_velocity_world, world_to_body};

/// Horizontal distance (m) from the vehicle to the band's next bubble below which the course
/// χ_d of Eq. (24) is taken as undefined and the heading setpoint is held (a bubble nearly
/// straight above or below: `atan2` of two tiny numbers would swing ψ_d around).
pub const HEADING_HOLD_HORIZONTAL_M: f64 = 0.05;

/// The default pop fraction of a pilot that steers from a navigation *estimate*
/// ([`Pilot::set_pop_fraction`]): a waypoint is popped when the estimate is within half the
/// acceptance radius.
///
/// **Why.** Algorithm 1 (lines 6–9) pops the next waypoint the moment the vehicle is within
/// the acceptance radius `r_a`. On the truth that meets the requirement "the vehicle came
/// within `r_a`". On an estimate `p̂ = p + e` it pops where `‖p̂ − w‖` first reaches `r_a`,
/// on the sphere's rim, so the true distance there is `r_a` plus the error's component
/// along the approach, and the vehicle then turns to the next waypoint (or, at the last
/// one, stops): about half the waypoints whose path does not carry on through them are
/// missed on the truth, whatever the size of the error. Measured on field case 6.2.2
/// (`worlds/field-virtual-obstacles.toml`, EKF horizontal error mean 0.44 m, RMS 0.49 m,
/// `r_a` = 1 m), seeds 1–10: the last waypoint was missed on the truth in 6 of 10 runs,
/// each popped with the truth 1.08–1.61 m away and an estimate error of only 0.19–0.94 m
/// (no larger than usual). Popping at `0.5 r_a` leaves a margin of `0.5 r_a` = 0.5 m, about
/// the RMS error, for the error along the approach: 9 of 10 complete on the truth (the
/// fault-thruster-dead world 10 of 10), at 4 % more mission time. `r_a` itself (the
/// requirement, judged on the truth by the simulator's metrics) is unchanged.
pub const ESTIMATE_POP_FRACTION: f64 = 0.5;

/// How far (in acceptance radii, `∫ ‖(u, v)‖ dt` of the navigation velocity) a pilot
/// with a pop fraction below 1 lets the vehicle travel after its estimate first came within
/// the acceptance radius `r_a` of the next waypoint, before it gives up on the inner sphere
/// and pops the waypoint (Algorithm 1's own test, the estimate within `r_a`, was met).
///
/// 2 = the sphere's diameter: a vehicle that crossed the acceptance sphere without reaching
/// the inner one (it cannot turn or slow down enough, e.g. with a thruster stuck at a force
/// the pilot is not told of) pops it on the way out instead of circling back into whatever
/// lies around the waypoint (`worlds/fault-thruster-stuck.toml`: without this it circles
/// `w4` and hits O2); a vehicle creeping in at `U_min` = 0.05 m/s still has about 40 s.
pub const POP_TRAVEL_RADII: f64 = 2.0;

/// The low-level controller the pilot runs, built for the nominal model given to
/// [`Pilot::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerConfig {
    /// The GSTA of Eq. (27)–(30).
    Gsta(GstaParams),
    /// The lab PI velocity + sliding-mode heading controller of Sec. 5.2.1.
    PiSlidingMode(PiSlidingModeParams),
    /// No controller: [`Control::tau`] is `None` (the setpoints go to an autopilot that
    /// closes the loop itself, e.g. ArduSub's GUIDED mode, or to an open-loop schedule).
    None,
}

/// Everything a [`Pilot`] is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct PilotConfig {
    /// The elastic band (Sec. 3).
    pub band: BandParams,
    /// The guidance law (Eq. 23–26, or 32).
    pub guidance: GuidanceParams,
    /// The global fallback stepped after every band update (stuck detection, global search,
    /// reseed; with `enabled = false` only the stuck detector). `None`: no fallback at all
    /// (the simulator's `[planner] enabled = false`).
    pub fallback: Option<FallbackParams>,
    /// The low-level controller.
    pub controller: ControllerConfig,
    /// The velocity reference model (Fossen ch. 12).
    pub velocity_reference: VelocityReferenceParams,
    /// The heading reference model (Fossen ch. 12).
    pub heading_reference: HeadingReferenceParams,
}

/// The navigation state the pilot steers from: an estimate (the EKF's, or the truth in a
/// simulator world without one), never more than a real vehicle would have.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// `η = [x, y, z, ψ]` (m, world NED; rad).
    pub eta: Vector4<f64>,
    /// `ν = [u, v, w, r]` (m/s body FRD; rad/s).
    pub nu: Vector4<f64>,
}

impl NavState {
    /// The position (m, world NED).
    pub fn position(&self) -> Vec3 {
        Vec3::new(self.eta[0], self.eta[1], self.eta[2])
    }
}

/// What the reference models are asked to follow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Desired body velocity `[u, v, w]` (m/s, FRD), Eq. (23).
    pub velocity_body: Vector3<f64>,
    /// Desired heading ψ_d (rad, any branch: it is unwrapped towards the heading reference);
    /// `None` keeps the previous heading setpoint.
    pub heading: Option<f64>,
}

impl Target {
    /// Zero velocity, the heading setpoint kept.
    pub fn hold() -> Self {
        Self {
            velocity_body: Vector3::zeros(),
            heading: None,
        }
    }

    /// A world-frame velocity (m/s, NED) and a heading, for a vehicle heading `psi` (rad):
    /// `v_body = R_z(ψ)ᵀ v_world`.
    pub fn from_world(velocity_world: &Vector3<f64>, heading: f64, psi: f64) -> Self {
        Self {
            velocity_body: world_to_body(psi, velocity_world),
            heading: Some(heading),
        }
    }
}

/// Where the pilot stands after a planning step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PilotStatus {
    /// No mission, or none could be built: the pilot holds.
    Idle,
    /// Flying the band: its status after this step's update (and the fallback's reseed).
    /// The pilot follows the band whatever the status (the paper's rule); a vehicle that must
    /// be conservative holds on `Blocked` itself.
    Band(BandStatus),
    /// Every waypoint reached: the pilot holds (zero velocity, heading kept) and no longer
    /// updates the band.
    Done,
}

/// The planning half of a step ([`Pilot::plan`]): band, fallback and guidance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Where the mission stands.
    pub status: PilotStatus,
    /// Waypoints popped in this step (on the navigation estimate).
    pub waypoints_reached: usize,
    /// Desired velocity (m/s, world NED), Eq. (23); zero when holding.
    pub velocity_setpoint_world: Vector3<f64>,
    /// Desired heading ψ_d = χ_d (rad, wrapped), Sec. 4.1; the held one when the next bubble
    /// is nearly straight above or below ([`HEADING_HOLD_HORIZONTAL_M`]) or when holding.
    pub heading: f64,
    /// The same setpoint for the reference models.
    pub target: Target,
    /// The band update of this step (after a reseed, the reseed's, with this update's popped
    /// waypoints); `None` when idle or done.
    pub report: Option<UpdateReport>,
    /// The fallback's step, if the pilot has a fallback and updated the band.
    pub fallback: Option<FallbackReport>,
    /// The guidance law's output (Eq. 23–26), when it ran.
    pub guidance: Option<GuidanceOutput>,
}

/// The control half of a step ([`Pilot::control`]): reference models and controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Control {
    /// The reference models' output.
    pub reference: ControlReference,
    /// `τ = [X, Y, Z, N]` (N, N·m, body FRD); `None` without a controller. A controller
    /// error gives zero force (neutral) and sets [`Control::fault`].
    pub tau: Option<Vector4<f64>>,
    /// A reference model or the controller refused this step's input.
    pub fault: Option<AutopilotError>,
}

/// One [`Pilot::step`]: both halves.
#[derive(Debug, Clone, PartialEq)]
pub struct PilotOutput {
    /// Band, fallback and guidance (status, waypoints reached, velocity and heading setpoints).
    pub plan: Plan,
    /// Reference models and controller (reference, τ).
    pub control: Control,
}

/// Why a pilot or a mission could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PilotError {
    /// The band's parameters or the mission.
    #[error("the band: {0}")]
    Band(#[from] BandError),
    /// The guidance or fallback parameters.
    #[error("{what}: {source}")]
    Params {
        /// Which part.
        what: &'static str,
        /// Why.
        source: ParamsError,
    },
    /// A reference model or the controller.
    #[error("{what}: {source}")]
    Autopilot {
        /// Which part.
        what: &'static str,
        /// Why.
        source: AutopilotError,
    },
}

/// A thruster fault the pilot cannot take (an index out of range, invalid numbers, or a
/// vehicle without a fault-tolerant allocator, e.g. more than
/// [`seaband_autopilot::MAX_THRUSTERS`] thrusters): [`PilotError::Autopilot`] with `what` =
/// this.
pub const THRUSTER_FAULT: &str = "thruster fault";

fn thruster_error(source: AutopilotError) -> PilotError {
    PilotError::Autopilot {
        what: THRUSTER_FAULT,
        source,
    }
}

fn autopilot(what: &'static str) -> impl Fn(AutopilotError) -> PilotError {
    move |source| PilotError::Autopilot { what, source }
}

/// The pilot: the elastic band and its fallback, the guidance law, both reference models and
/// the low-level controller, stepped at the GNC rate from a navigation estimate.
///
/// Decided here, once, for every vehicle that flies it:
/// * **Heading.** ψ_d = χ_d (Sec. 4.1), unwrapped towards the heading reference so the
///   shortest turn is taken; held when the next bubble is within
///   [`HEADING_HOLD_HORIZONTAL_M`] horizontally (course undefined) and while holding.
/// * **ν̇.** The controller's feedback carries the backward difference of consecutive
///   navigation velocities (zero at the first step): an estimate, as on a real vehicle,
///   never the true acceleration. (The GSTA's default `AccelerationSource::Model` does not
///   read it; `AccelerationSource::Feedback` does.)
/// * **Faults.** A controller error gives zero force for that step (neutral), not the last
///   force.
/// * **Failed thrusters** (issue 16 §2; [`crate::faults`]). Told of a failure
///   ([`Pilot::set_thruster_health`]), the pilot allocates over the working thrusters
///   ([`Pilot::allocate`]), reports the τ envelope they leave ([`Pilot::envelope`]) and
///   flies the guidance with `U_max` capped to it ([`crate::faults::derated_u_max`]:
///   `min(U_max, 0.8 · s_min)`, never below `U_min`).
#[derive(Debug, Clone)]
pub struct Pilot {
    config: PilotConfig,
    /// The guidance parameters flown: `config.guidance` with `U_max` derated after a
    /// thruster failure.
    guidance: GuidanceParams,
    /// `None` for a vehicle the fault-tolerant allocator cannot handle.
    thrusters: Option<ThrusterFaults>,
    band: Option<Band>,
    fallback: Option<Fallback>,
    done: bool,
    velocity_reference: VelocityReference,
    heading_reference: Option<HeadingReference>,
    /// The heading setpoint ψ_d given to the heading reference (unwrapped).
    psi_target: Option<f64>,
    controller: Option<Controller>,
    last_nu: Option<Vector4<f64>>,
    /// The band pops a waypoint within `pop_fraction · acceptance_radius`
    /// ([`Pilot::set_pop_fraction`]).
    pop_fraction: f64,
    /// Travel (m, `∫ ‖(u, v)‖ dt` of the navigation velocity) since the estimate first came within the
    /// acceptance radius of the next waypoint; `None` before.
    pop_travel: Option<f64>,
}

impl Pilot {
    /// A pilot without a mission; `model` is the controller's nominal model (not the plant).
    pub fn new(config: PilotConfig, model: &VehicleModel) -> Result<Self, PilotError> {
        config
            .band
            .validate()
            .map_err(|source| PilotError::Params {
                what: "the band",
                source,
            })?;
        config
            .guidance
            .validate()
            .map_err(|source| PilotError::Params {
                what: "the guidance",
                source,
            })?;
        if let Some(f) = &config.fallback {
            Fallback::new(f.clone()).map_err(|source| PilotError::Params {
                what: "the global fallback",
                source,
            })?;
        }
        let controller = match config.controller {
            ControllerConfig::Gsta(p) => {
                Some(Controller::gsta(p, model).map_err(autopilot("the GSTA"))?)
            }
            ControllerConfig::PiSlidingMode(p) => Some(
                Controller::pi_sliding_mode(p, model)
                    .map_err(autopilot("the PI/sliding-mode controller"))?,
            ),
            ControllerConfig::None => None,
        };
        let velocity_reference = VelocityReference::new(config.velocity_reference)
            .map_err(autopilot("the velocity reference"))?;
        // Checked now, built at the first heading (the mission's or the first control step's).
        HeadingReference::new(config.heading_reference, 0.0)
            .map_err(autopilot("the heading reference"))?;
        Ok(Self {
            guidance: config.guidance.clone(),
            thrusters: ThrusterFaults::new(model).ok(),
            config,
            band: None,
            fallback: None,
            done: false,
            velocity_reference,
            heading_reference: None,
            psi_target: None,
            controller,
            last_nu: None,
            pop_fraction: ESTIMATE_POP_FRACTION,
            pop_travel: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PilotConfig {
        &self.config
    }

    /// The guidance parameters flown: the configuration's, with `U_max` derated while a
    /// thruster has failed ([`crate::faults::derated_u_max`]).
    pub fn guidance_params(&self) -> &GuidanceParams {
        &self.guidance
    }

    /// Sets the health of thruster `thruster` (index in the vehicle file's order): the
    /// allocation, the envelope and the guidance's `U_max` follow at once.
    ///
    /// # Errors
    /// [`PilotError::Autopilot`] with `what` = [`THRUSTER_FAULT`]: an index out of range, invalid numbers (a non-finite stuck
    /// force, a fraction outside `[0, 1]`), or no fault-tolerant allocator for this vehicle.
    /// Nothing changes then.
    pub fn set_thruster_health(
        &mut self,
        thruster: usize,
        health: ThrusterHealth,
    ) -> Result<(), PilotError> {
        let t = self.thrusters.as_mut().ok_or_else(|| {
            thruster_error(AutopilotError::Model(
                "this vehicle has no fault-tolerant allocator (1 to 12 thrusters, every DOF)"
                    .into(),
            ))
        })?;
        t.set_health(thruster, health).map_err(thruster_error)?;
        self.guidance = t.guidance(&self.config.guidance);
        self.retime_band();
        Ok(())
    }

    /// The band's parameters as flown: the configuration's, with the velocity-aware band's
    /// arrival-time model ([`seaband_planner::Prediction`], issue 12) at the derated `U_max`
    /// while a thruster has failed, so the band times its bubbles at the speed the guidance
    /// will really ask for, and the acceptance radius at which the band pops a waypoint
    /// scaled by the pop fraction ([`Pilot::set_pop_fraction`]).
    pub fn band_params(&self) -> BandParams {
        let mut b = self.config.band.clone();
        b.acceptance_radius *= self.pop_fraction;
        if let ObstacleMotion::Predict(p) = &mut b.obstacle_motion {
            p.u_max = p.u_max.min(self.guidance.u_max).max(p.u_min);
        }
        b
    }

    fn retime_band(&mut self) {
        let params = self.band_params();
        if let Some(band) = self.band.as_mut()
            && band.params() != &params
        {
            // Valid: the configuration's, with U_max lowered inside [U_min, U_max].
            let _ = band.set_params(params);
        }
    }

    /// Sets the pop fraction `f` ∈ (0, 1]: the band pops a waypoint when the navigation
    /// position is within `f · r_a` of it (`r_a` = the configuration's
    /// `band.acceptance_radius`, the mission's requirement). A new pilot has
    /// [`ESTIMATE_POP_FRACTION`] (0.5: it steers from an estimate, and the rim of the
    /// estimate's acceptance sphere is on average outside the true one, see there); a pilot
    /// that steers from the true position (a simulator world without an estimator) sets 1,
    /// Algorithm 1 as printed. Takes effect on the band at once.
    ///
    /// # Errors
    /// [`PilotError::Params`] (`what` = `"the pop fraction"`) for `f` not finite or outside
    /// (0, 1]; nothing changes then.
    pub fn set_pop_fraction(&mut self, f: f64) -> Result<(), PilotError> {
        let bad = |source| PilotError::Params {
            what: "the pop fraction",
            source,
        };
        if !f.is_finite() {
            return Err(bad(ParamsError::NotFinite {
                field: "pop_fraction",
                value: f,
            }));
        }
        if f <= 0.0 {
            return Err(bad(ParamsError::NotPositive {
                field: "pop_fraction",
                value: f,
            }));
        }
        if f > 1.0 {
            return Err(bad(ParamsError::Inconsistent(
                "pop_fraction must be at most 1 (the acceptance radius is the requirement)",
            )));
        }
        self.pop_fraction = f;
        self.retime_band();
        Ok(())
    }

    /// The pop fraction ([`Pilot::set_pop_fraction`]).
    pub fn pop_fraction(&self) -> f64 {
        self.pop_fraction
    }

    /// The radius (m) within which the band pops the next waypoint now, with the vehicle at
    /// `p`: `f · r_a` ([`Pilot::set_pop_fraction`]; with `f` = 1, `r_a`, Algorithm 1 as
    /// printed), or, once the vehicle has travelled [`POP_TRAVEL_RADII`] `· r_a` since its
    /// estimate came within `r_a`, wide enough to pop it at once.
    pub fn pop_radius(&self, p: Vec3) -> f64 {
        let r_a = self.config.band.acceptance_radius;
        match (self.pop_travel, self.remaining_waypoints().first()) {
            (Some(s), Some(w)) if self.pop_fraction < 1.0 && s >= POP_TRAVEL_RADII * r_a => {
                (w - p).norm() + r_a
            }
            _ => self.pop_fraction * r_a,
        }
    }

    /// Before a band update at `p`: starts the travel count when the estimate first comes
    /// within `r_a` of the next waypoint, and gives the band the pop radius of now.
    fn watch_pop(&mut self, p: Vec3) {
        if self.pop_fraction >= 1.0 || self.pop_travel.is_some() {
            // Nothing to watch, or already counting.
        } else if let Some(w) = self.remaining_waypoints().first()
            && (w - p).norm() <= self.config.band.acceptance_radius
        {
            self.pop_travel = Some(0.0);
        }
        let r = self.pop_radius(p);
        if let Some(band) = self.band.as_mut()
            && band.params().acceptance_radius != r
        {
            let mut params = band.params().clone();
            params.acceptance_radius = r;
            // Valid: a positive multiple of the validated acceptance radius.
            let _ = band.set_params(params);
        }
    }

    /// Marks the thrusters `failed` dead (indexes in the vehicle file's order), the others
    /// healthy. All indexes are checked first: on an error nothing changes.
    ///
    /// # Errors
    /// [`PilotError::Autopilot`] with `what` = [`THRUSTER_FAULT`], as [`Pilot::set_thruster_health`].
    pub fn mark_thrusters_failed(&mut self, failed: &[usize]) -> Result<(), PilotError> {
        let m = self.thruster_health().len();
        if let Some(&j) = failed.iter().find(|&&j| j >= m) {
            return Err(thruster_error(AutopilotError::InvalidInput {
                field: "thruster",
                reason: alloc::format!("thruster index {j} out of range ({m} thrusters)"),
            }));
        }
        if let Some(t) = self.thrusters.as_mut() {
            t.reset();
        }
        for &j in failed {
            self.set_thruster_health(j, ThrusterHealth::Dead)?;
        }
        if failed.is_empty() {
            self.guidance = self.config.guidance.clone();
            self.retime_band();
        }
        Ok(())
    }

    /// The health of every thruster as the pilot knows it (empty without a fault-tolerant
    /// allocator).
    pub fn thruster_health(&self) -> &[ThrusterHealth] {
        self.thrusters
            .as_ref()
            .map_or(&[], |t| t.allocator().health())
    }

    /// The achievable τ per axis with the thrusters' health.
    pub fn envelope(&self) -> Option<&TauEnvelope> {
        self.thrusters.as_ref().map(ThrusterFaults::envelope)
    }

    /// The steady speeds the working thrusters allow under the nominal model's damping.
    pub fn speed_envelope(&self) -> Option<&SpeedEnvelope> {
        self.thrusters.as_ref().map(ThrusterFaults::speeds)
    }

    /// How `U_max` is derated now ([`crate::faults::derated_u_max`]); `None` while every
    /// thruster is healthy (or without an allocator).
    pub fn derated_speed(&self) -> Option<DeratedSpeed> {
        self.thrusters
            .as_ref()
            .filter(|t| t.any_fault())
            .map(|t| derated_u_max(&self.config.guidance, t.speeds()))
    }

    /// Allocates `tau` (N, N·m) over the working thrusters: their forces and the τ they
    /// produce (box-constrained least squares, [`seaband_autopilot::ThrustAllocator`]);
    /// `None` without an allocator.
    pub fn allocate(&self, tau: &Vector4<f64>) -> Option<Allocation> {
        self.thrusters.as_ref().map(|t| t.allocator().allocate(tau))
    }

    /// A new mission from the vehicle at `position` (m, NED) with heading `heading` (rad): a
    /// new band and a fresh fallback. The reference models and the controller keep their
    /// state (the vehicle is moving); the first mission also starts the heading reference.
    pub fn set_mission(
        &mut self,
        position: Vec3,
        heading: f64,
        waypoints: &[Vec3],
    ) -> Result<(), PilotError> {
        self.band = None;
        self.done = false;
        self.pop_travel = None;
        let band = Band::new(self.band_params(), position, waypoints)?;
        self.fallback = match &self.config.fallback {
            Some(p) => Some(
                Fallback::new(p.clone()).map_err(|source| PilotError::Params {
                    what: "the global fallback",
                    source,
                })?,
            ),
            None => None,
        };
        self.band = Some(band);
        self.start_heading(heading);
        Ok(())
    }

    /// Like [`Pilot::set_mission`], but the band starts from the cold start of issue 13 §3
    /// ([`cold_start()`]) on the obstacles and seafloor given, when the rule allows it.
    ///
    /// **Rule.** The cold start is used only when the pilot has a fallback and it is
    /// enabled (`FallbackParams::enabled`; a pilot configured for the paper's band alone
    /// keeps Algorithm 1's straight start, line 3). Each leg then starts from a path the
    /// global search found within `cold_start_work` (or straight, when the straight leg
    /// clears or the search gives up), with bubbles along it ([`Band::from_paths`]), and
    /// the fallback begins with the first leg's path as its last reseed
    /// ([`Fallback::begin`]), so a band that the paper's relaxation pushes back into
    /// collision right away is held on it. Returns whether the cold start was used.
    pub fn set_mission_cold(
        &mut self,
        position: Vec3,
        heading: f64,
        waypoints: &[Vec3],
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> Result<bool, PilotError> {
        let Some(params) = self.config.fallback.clone().filter(|p| p.enabled) else {
            self.set_mission(position, heading, waypoints)?;
            return Ok(false);
        };
        self.band = None;
        self.done = false;
        self.pop_travel = None;
        let mut fallback = Fallback::new(params.clone()).map_err(|source| PilotError::Params {
            what: "the global fallback",
            source,
        })?;
        let cold = cold_start(
            self.band_params(),
            &params,
            position,
            waypoints,
            obstacles,
            seafloor,
        )?;
        fallback.begin(&cold);
        self.fallback = Some(fallback);
        self.band = Some(cold.band);
        self.start_heading(heading);
        Ok(true)
    }

    fn start_heading(&mut self, heading: f64) {
        if self.heading_reference.is_none() {
            self.heading_reference =
                HeadingReference::new(self.config.heading_reference, heading).ok();
        }
        if self.psi_target.is_none() {
            self.psi_target = Some(heading);
        }
    }

    /// The band, once a mission is set.
    pub fn band(&self) -> Option<&Band> {
        self.band.as_ref()
    }

    /// The fallback, once a mission is set.
    pub fn fallback(&self) -> Option<&Fallback> {
        self.fallback.as_ref()
    }

    /// The waypoints not yet reached (empty without a mission).
    pub fn remaining_waypoints(&self) -> &[Vec3] {
        self.band.as_ref().map_or(&[], Band::remaining_waypoints)
    }

    /// Every waypoint of the mission reached.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The heading setpoint now (rad, wrapped), if any.
    pub fn heading_setpoint(&self) -> Option<f64> {
        self.psi_target.map(wrap_angle)
    }

    /// One GNC step of `dt` (s) from `nav`, with the obstacles and the seafloor as the
    /// vehicle sees them: [`Pilot::plan`], then [`Pilot::control`] of its target.
    pub fn step(
        &mut self,
        dt: f64,
        nav: &NavState,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> PilotOutput {
        let plan = self.plan(dt, nav, obstacles, seafloor);
        let control = self.control(dt, nav, &plan.target);
        PilotOutput { plan, control }
    }

    /// The planning half: band update (Sec. 3, Algorithm 1; waypoints popped on `nav`), the
    /// fallback's step, and the guidance law (Eq. 23–26 / 32) with the heading rule. A vehicle
    /// with a failsafe between planning and control (the driver) calls the halves itself.
    pub fn plan(
        &mut self,
        dt: f64,
        nav: &NavState,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> Plan {
        let held = self.heading_setpoint().unwrap_or(nav.eta[3]);
        let hold = |status| Plan {
            status,
            waypoints_reached: 0,
            velocity_setpoint_world: Vector3::zeros(),
            heading: held,
            target: Target::hold(),
            report: None,
            fallback: None,
            guidance: None,
        };
        if self.band.is_none() {
            return hold(PilotStatus::Idle);
        }
        if self.done {
            return hold(PilotStatus::Done);
        }
        let p = nav.position();
        self.watch_pop(p);
        let Some(band) = self.band.as_mut() else {
            return hold(PilotStatus::Idle);
        };
        let mut report = band.update(p, obstacles, seafloor);
        if report.waypoints_reached > 0 {
            self.pop_travel = None;
        }
        let mut fallback = None;
        if let Some(f) = self.fallback.as_mut() {
            let fb = f.step(dt, band, &report, obstacles, seafloor);
            if let Some(r) = fb.reseeded {
                // The reseed's report supersedes the update's; the waypoints the update
                // popped stay popped.
                report = UpdateReport {
                    waypoints_reached: report.waypoints_reached,
                    ..r
                };
            }
            fallback = Some(fb);
        }
        if band.is_finished() || band.remaining_waypoints().is_empty() {
            self.done = true;
            return Plan {
                waypoints_reached: report.waypoints_reached,
                report: Some(report),
                fallback,
                ..hold(PilotStatus::Done)
            };
        }
        let g = guidance(&self.guidance, band.params(), band.bubbles(), p, nav.eta[3]);
        if let Some(s) = self.pop_travel.as_mut() {
            *s += <f64 as ComplexField>::hypot(nav.nu[0], nav.nu[1]) * dt;
        }
        // ψ_d = χ_d (Sec. 4.1); the course is undefined with the next bubble straight above
        // or below: keep the last heading then.
        let next = band.bubbles().get(1).map(|b| b.center - p);
        let heading = next
            .is_some_and(|d| <f64 as ComplexField>::hypot(d.x, d.y) > HEADING_HOLD_HORIZONTAL_M)
            .then_some(g.heading);
        Plan {
            status: PilotStatus::Band(report.status),
            waypoints_reached: report.waypoints_reached,
            velocity_setpoint_world: course_velocity_world(g.course, g.elevation, g.speed),
            heading: heading.map_or(held, wrap_angle),
            target: Target {
                velocity_body: g.v_d_body,
                heading,
            },
            report: Some(report),
            fallback,
            guidance: Some(g),
        }
    }

    /// The reference models alone, one step of `dt` (s) towards `target` (for a vehicle whose
    /// force comes from elsewhere this step; [`Pilot::control`] calls it).
    pub fn reference_step(
        &mut self,
        dt: f64,
        nav: &NavState,
        target: &Target,
    ) -> (ControlReference, Option<AutopilotError>) {
        self.start_heading(nav.eta[3]);
        let mut fault = None;
        let current = self.heading_reference.as_ref().map(|h| h.output().0);
        if let (Some(h), Some(c)) = (target.heading, current) {
            self.psi_target = Some(unwrap_towards(c, h));
        }
        let psi_target = self.psi_target.unwrap_or(nav.eta[3]);
        let (v_d, v_dot_d) = self
            .velocity_reference
            .update(dt, &target.velocity_body)
            .unwrap_or_else(|e| {
                fault = Some(e);
                (Vector3::zeros(), Vector3::zeros())
            });
        let (psi_d, psi_dot_d, psi_ddot_d) = match self.heading_reference.as_mut() {
            Some(h) => h.update(dt, psi_target).unwrap_or_else(|e| {
                fault = Some(e);
                (psi_target, 0.0, 0.0)
            }),
            None => (psi_target, 0.0, 0.0),
        };
        let reference = ControlReference {
            v_d,
            v_dot_d,
            psi_d,
            psi_dot_d,
            psi_ddot_d,
        };
        (reference, fault)
    }

    /// The control half: the reference models one step of `dt` (s) towards `target`, then the
    /// controller on `nav`.
    pub fn control(&mut self, dt: f64, nav: &NavState, target: &Target) -> Control {
        let (reference, mut fault) = self.reference_step(dt, nav, target);
        // ν̇ as a real vehicle has it: from its own velocity estimates.
        let nu_dot = match self.last_nu {
            Some(prev) if dt > 0.0 => (nav.nu - prev) / dt,
            _ => Vector4::zeros(),
        };
        self.last_nu = Some(nav.nu);
        let feedback = ControlFeedback::from_state(&nav.eta, &nav.nu, &nu_dot);
        let tau = self.controller.as_mut().map(|c| {
            c.update(dt, &feedback, &reference).unwrap_or_else(|e| {
                fault = Some(e);
                Vector4::zeros()
            })
        });
        Control {
            reference,
            tau,
            fault,
        }
    }

    /// Reports the force actually applied after thruster saturation and rate limits (the
    /// GSTA's anti-windup).
    pub fn report_applied(&mut self, tau_applied: &Vector4<f64>) {
        if let Some(c) = self.controller.as_mut() {
            c.report_applied(tau_applied);
        }
    }

    /// The band's bubbles as `[x, y, z, r]` (m), for logs and viewers.
    pub fn band_xyzr(&self) -> Vec<[f64; 4]> {
        self.band.as_ref().map_or_else(Vec::new, |b| {
            b.bubbles()
                .iter()
                .map(|b| [b.center.x, b.center.y, b.center.z, b.radius])
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use seaband_autopilot::{AccelerationSource, GstaParams};
    use seaband_planner::Obstacle;

    fn config(controller: ControllerConfig) -> PilotConfig {
        PilotConfig {
            band: BandParams::field(),
            guidance: GuidanceParams::field(),
            fallback: Some(FallbackParams::default()),
            controller,
            velocity_reference: VelocityReferenceParams::default(),
            heading_reference: HeadingReferenceParams::default(),
        }
    }

    fn pilot(controller: ControllerConfig) -> Pilot {
        Pilot::new(config(controller), &seaband_vehicles::builtin::argus_mini()).unwrap()
    }

    fn nav(p: Vec3, psi: f64) -> NavState {
        NavState {
            eta: Vector4::new(p.x, p.y, p.z, psi),
            nu: Vector4::zeros(),
        }
    }

    /// A wall across the route, from the surface to the seafloor, with the way round at one
    /// end: the straight start is in collision, the cold start is not; and the paper's band
    /// alone (`enabled = false`) keeps the straight start.
    #[test]
    fn the_cold_start_is_used_only_with_an_enabled_fallback() {
        let start = Vec3::new(0.0, 0.0, 5.0);
        let goal = Vec3::new(20.0, 0.0, 5.0);
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::cuboid(
            Vec3::new(10.0, 2.0, 10.0),
            Vec3::new(0.5, 6.0, 10.0),
            0.0,
        ));
        let floor = Seafloor::Flat { depth: 20.0 };
        let mut cold = pilot(ControllerConfig::None);
        assert!(
            cold.set_mission_cold(start, 0.0, &[goal], &set, &floor)
                .unwrap()
        );
        let band = cold.band().unwrap();
        let clear = band
            .bubbles()
            .iter()
            .all(|b| set.iter().all(|(_, o)| o.distance(&b.center) > 0.0));
        assert!(clear, "the cold-started band must go round the wall");
        // Round its southern end (the wall spans y ∈ [−4, 8] m, surface to seafloor).
        assert!(band.bubbles().iter().any(|b| b.center.y < -4.0));
        assert_eq!(band.remaining_waypoints(), &[goal]);

        let mut straight = pilot(ControllerConfig::None);
        straight.set_mission(start, 0.0, &[goal]).unwrap();
        let mut alone_config = config(ControllerConfig::None);
        alone_config.fallback.as_mut().unwrap().enabled = false;
        let mut alone = Pilot::new(alone_config, &seaband_vehicles::builtin::argus_mini()).unwrap();
        assert!(
            !alone
                .set_mission_cold(start, 0.0, &[goal], &set, &floor)
                .unwrap()
        );
        let centres = |p: &Pilot| -> Vec<Vec3> {
            p.band()
                .unwrap()
                .bubbles()
                .iter()
                .map(|b| b.center)
                .collect()
        };
        assert_eq!(centres(&alone), centres(&straight));
        // The straight leg crosses the wall (at x = 10 m); the cold start's does not.
        assert!(
            set.iter()
                .all(|(_, o)| o.distance(&Vec3::new(10.0, 0.0, 5.0)) <= 0.0)
        );
        assert_ne!(centres(&cold), centres(&straight));
    }

    #[test]
    fn idle_without_a_mission() {
        let mut pilot = pilot(ControllerConfig::Gsta(GstaParams::field()));
        let out = pilot.step(
            0.1,
            &nav(Vec3::zeros(), 0.4),
            &ObstacleSet::new(),
            &Seafloor::None,
        );
        assert_eq!(out.plan.status, PilotStatus::Idle);
        assert_eq!(out.plan.velocity_setpoint_world, Vector3::zeros());
        assert_eq!(out.plan.heading, 0.4);
        assert!(
            out.control
                .tau
                .is_some_and(|t| t.iter().all(|x| x.is_finite()))
        );
    }

    #[test]
    fn heading_follows_the_course_and_velocity_is_eq_23() {
        let mut pilot = pilot(ControllerConfig::None);
        let p = Vec3::new(0.0, 0.0, 5.0);
        pilot
            .set_mission(p, 0.0, &[Vec3::new(0.0, 20.0, 5.0)])
            .unwrap();
        let out = pilot.step(0.1, &nav(p, 0.0), &ObstacleSet::new(), &Seafloor::None);
        let g = out.plan.guidance.unwrap();
        assert!((out.plan.heading - core::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert_eq!(out.plan.target.heading, Some(g.heading));
        // The world setpoint rotated into the body is the guidance's body velocity.
        let body = world_to_body(0.0, &out.plan.velocity_setpoint_world);
        assert!(
            (body - g.v_d_body).norm() < 1e-12,
            "{body:?} vs {:?}",
            g.v_d_body
        );
        assert!(out.control.tau.is_none());
    }

    #[test]
    fn heading_is_held_when_the_next_bubble_is_straight_below() {
        // A dive: the course of Eq. (24) is undefined, the heading setpoint stays at 0.7 rad.
        let mut pilot = pilot(ControllerConfig::Gsta(GstaParams::field()));
        let p = Vec3::new(8.0, 15.0, 3.0);
        pilot
            .set_mission(p, 0.7, &[Vec3::new(8.0, 15.0, 12.0)])
            .unwrap();
        for _ in 0..20 {
            let out = pilot.step(0.1, &nav(p, 0.7), &ObstacleSet::new(), &Seafloor::None);
            assert!(matches!(out.plan.status, PilotStatus::Band(_)));
            assert_eq!(out.plan.target.heading, None);
            assert_eq!(out.plan.heading, 0.7);
            assert!(out.plan.velocity_setpoint_world.z > 0.0);
            assert!((out.control.reference.psi_d - 0.7).abs() < 1e-12);
        }
    }

    #[test]
    fn heading_turns_the_short_way_across_pi() {
        // Heading 3.0 rad, course −3.0 rad (just past south-west of west): the reference turns
        // +0.28 rad through π, not −6 rad through 0.
        let mut pilot = pilot(ControllerConfig::None);
        let p = Vec3::new(0.0, 0.0, 5.0);
        let wp = p + Vec3::new((-3.0f64).cos(), (-3.0f64).sin(), 0.0) * 20.0;
        pilot.set_mission(p, 3.0, &[wp]).unwrap();
        let mut psi_d = 3.0;
        for _ in 0..50 {
            let out = pilot.step(0.1, &nav(p, 3.0), &ObstacleSet::new(), &Seafloor::None);
            assert!(out.control.reference.psi_d >= psi_d - 1e-12);
            psi_d = out.control.reference.psi_d;
        }
        assert!(psi_d > 3.0 && psi_d < 3.0 + 0.3, "ψ_d = {psi_d}");
    }

    #[test]
    fn done_holds_and_stops_updating_the_band() {
        let mut pilot = pilot(ControllerConfig::Gsta(GstaParams::field()));
        let p = Vec3::new(0.0, 0.0, 5.0);
        pilot
            .set_mission(p, 0.2, &[Vec3::new(0.1, 0.0, 5.0)])
            .unwrap();
        let out = pilot.step(0.1, &nav(p, 0.2), &ObstacleSet::new(), &Seafloor::None);
        assert_eq!(out.plan.status, PilotStatus::Done);
        assert_eq!(out.plan.waypoints_reached, 1);
        assert_eq!(out.plan.velocity_setpoint_world, Vector3::zeros());
        assert!(pilot.is_done());
        let again = pilot.step(0.1, &nav(p, 0.2), &ObstacleSet::new(), &Seafloor::None);
        assert_eq!(again.plan.status, PilotStatus::Done);
        assert_eq!(again.plan.report, None);
        assert_eq!(again.plan.waypoints_reached, 0);
        // A new mission flies again.
        pilot
            .set_mission(p, 0.2, &[Vec3::new(10.0, 0.0, 5.0)])
            .unwrap();
        let out = pilot.step(0.1, &nav(p, 0.2), &ObstacleSet::new(), &Seafloor::None);
        assert!(matches!(out.plan.status, PilotStatus::Band(_)));
    }

    /// The estimate-vs-truth miss of 6.2.2: on an estimate the pilot pops within half the
    /// acceptance radius (1 m, field preset), on the truth within the radius itself.
    #[test]
    fn on_an_estimate_a_waypoint_pops_within_half_the_acceptance_radius() {
        let w = Vec3::new(10.0, 0.0, 5.0);
        let step = |pilot: &mut Pilot, x: f64| {
            pilot
                .step(
                    0.1,
                    &nav(Vec3::new(x, 0.0, 5.0), 0.0),
                    &ObstacleSet::new(),
                    &Seafloor::None,
                )
                .plan
                .waypoints_reached
        };
        let mut estimate = pilot(ControllerConfig::None);
        assert_eq!(estimate.pop_fraction(), ESTIMATE_POP_FRACTION);
        estimate
            .set_mission(Vec3::new(0.0, 0.0, 5.0), 0.0, &[w])
            .unwrap();
        assert_eq!(
            step(&mut estimate, 9.2),
            0,
            "0.8 m: inside r_a, outside 0.5 r_a"
        );
        assert_eq!(step(&mut estimate, 9.6), 1, "0.4 m");

        let mut truth = pilot(ControllerConfig::None);
        truth.set_pop_fraction(1.0).unwrap();
        truth
            .set_mission(Vec3::new(0.0, 0.0, 5.0), 0.0, &[w])
            .unwrap();
        assert_eq!(
            step(&mut truth, 9.2),
            1,
            "Algorithm 1 as printed pops at 0.8 m"
        );
        // The configured acceptance radius (the requirement) is untouched.
        assert_eq!(estimate.config().band.acceptance_radius, 1.0);
    }

    /// A vehicle that crosses the acceptance sphere without reaching the inner one pops
    /// the waypoint after `POP_TRAVEL_RADII · r_a` of travel, rather than circling back.
    #[test]
    fn a_vehicle_that_crosses_the_sphere_pops_on_its_way_out() {
        let w = Vec3::new(10.0, 0.0, 5.0);
        let mut pilot = pilot(ControllerConfig::None);
        pilot
            .set_mission(
                Vec3::new(0.0, -0.8, 5.0),
                0.0,
                &[w, Vec3::new(20.0, 0.0, 5.0)],
            )
            .unwrap();
        // At 0.25 m/s along y = −0.8 m: inside r_a (|x − 10| ≤ 0.6 m) for 4.8 s, 1.2 m;
        // the 2 m of travel are used up 8 s after entering, 1.4 m past the sphere.
        let (u, dt) = (0.25, 0.1);
        let mut popped_at = None;
        for k in 0..=400 {
            let x = 8.0 + u * dt * f64::from(k);
            let mut at = nav(Vec3::new(x, -0.8, 5.0), 0.0);
            at.nu[0] = u;
            let out = pilot.step(dt, &at, &ObstacleSet::new(), &Seafloor::None);
            if out.plan.waypoints_reached > 0 {
                popped_at = Some(x);
                break;
            }
        }
        let x = popped_at.expect("never popped");
        // Entered at x = 9.4 m; 2 m of travel later (within a step).
        assert!((x - 11.4).abs() <= u * dt + 1e-9, "popped at x = {x}");
        assert_eq!(pilot.remaining_waypoints(), &[Vec3::new(20.0, 0.0, 5.0)]);
        // The next waypoint starts with the inner radius again.
        assert_eq!(pilot.pop_radius(Vec3::new(x, -0.8, 5.0)), 0.5);
    }

    #[test]
    fn a_pop_fraction_outside_zero_to_one_is_refused_and_changes_nothing() {
        let mut pilot = pilot(ControllerConfig::None);
        for f in [0.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
            assert!(pilot.set_pop_fraction(f).is_err(), "{f}");
            assert_eq!(pilot.pop_fraction(), ESTIMATE_POP_FRACTION);
        }
        pilot.set_pop_fraction(1.0).unwrap();
        assert_eq!(pilot.pop_fraction(), 1.0);
    }

    #[test]
    fn acceleration_feedback_is_the_difference_of_the_estimates() {
        // With AccelerationSource::Feedback the GSTA reads ν̇ from the feedback: the pilot
        // gives it (ν_k − ν_{k−1})/Δt. Two pilots see the same velocity now but different
        // previous velocities, so their forces differ; with the same history they agree.
        let gsta = GstaParams {
            acceleration: AccelerationSource::Feedback,
            ..GstaParams::field()
        };
        let p = Vec3::new(0.0, 0.0, 5.0);
        let now = NavState {
            nu: Vector4::new(0.2, 0.0, 0.0, 0.0),
            ..nav(p, 0.0)
        };
        let tau_after = |before: Vector4<f64>| {
            let mut pilot = pilot(ControllerConfig::Gsta(gsta));
            pilot
                .set_mission(p, 0.0, &[Vec3::new(20.0, 0.0, 5.0)])
                .unwrap();
            let first = NavState { nu: before, ..now };
            pilot.control(0.1, &first, &Target::hold());
            pilot.control(0.1, &now, &Target::hold()).tau.unwrap()
        };
        let steady = tau_after(now.nu);
        let accelerating = tau_after(Vector4::zeros());
        assert_eq!(steady, tau_after(now.nu));
        assert!(
            (steady[0] - accelerating[0]).abs() > 1e-6,
            "{steady:?} vs {accelerating:?}"
        );
    }

    #[test]
    fn a_failed_thruster_lowers_u_max_and_the_allocation_avoids_it() {
        let mut cfg = config(ControllerConfig::Gsta(GstaParams::field()));
        cfg.guidance = GuidanceParams::simulation(); // U_max 0.5 m/s
        let model = seaband_vehicles::builtin::argus_mini();
        let mut healthy = Pilot::new(cfg.clone(), &model).unwrap();
        let mut broken = Pilot::new(cfg, &model).unwrap();
        assert_eq!(broken.derated_speed(), None);
        assert_eq!(broken.guidance_params(), &broken.config().guidance);
        let before = *broken.envelope().unwrap();
        broken.mark_thrusters_failed(&[0]).unwrap();
        assert_eq!(broken.thruster_health()[0], ThrusterHealth::Dead);
        let after = *broken.envelope().unwrap();
        assert!(after.max[0] < before.max[0]);
        let d = broken.derated_speed().unwrap();
        assert!(d.u_max < 0.5 && d.u_max >= 0.1, "{d:?}");
        assert_eq!(broken.guidance_params().u_max, d.u_max);
        assert_eq!(broken.config().guidance.u_max, 0.5);

        // Far from the waypoint in open water Eq. (26) asks for U_max: the healthy pilot
        // 0.5 m/s, the broken one the derated U_max.
        let p = Vec3::new(0.0, 0.0, 5.0);
        let goal = [Vec3::new(40.0, 0.0, 5.0)];
        healthy.set_mission(p, 0.0, &goal).unwrap();
        broken.set_mission(p, 0.0, &goal).unwrap();
        let free = ObstacleSet::new();
        let h = healthy.step(0.1, &nav(p, 0.0), &free, &Seafloor::None);
        let b = broken.step(0.1, &nav(p, 0.0), &free, &Seafloor::None);
        let (hs, bs) = (
            h.plan.guidance.unwrap().speed,
            b.plan.guidance.unwrap().speed,
        );
        assert!((hs - 0.5).abs() < 1e-12, "{hs}");
        assert!((bs - d.u_max).abs() < 1e-12, "{bs} vs {d:?}");

        // The allocation leaves the dead thruster at 0 N and gives what the others can.
        let tau = b.control.tau.unwrap();
        let a = broken.allocate(&tau).unwrap();
        assert_eq!(a.produced[0], 0.0);
        assert!(a.tau.iter().all(|x| x.is_finite()));

        // Back to healthy: the configuration's U_max again.
        broken.mark_thrusters_failed(&[]).unwrap();
        assert_eq!(broken.derated_speed(), None);
        assert_eq!(broken.guidance_params().u_max, 0.5);
    }

    #[test]
    fn a_thruster_index_out_of_range_is_refused_and_changes_nothing() {
        let mut pilot = pilot(ControllerConfig::None);
        pilot.mark_thrusters_failed(&[1]).unwrap();
        let err = pilot.mark_thrusters_failed(&[0, 6]).unwrap_err();
        assert!(alloc::format!("{err}").contains("6"), "{err}");
        assert_eq!(pilot.thruster_health()[1], ThrusterHealth::Dead);
        assert_eq!(pilot.thruster_health()[0], ThrusterHealth::Healthy);
        assert!(
            pilot
                .set_thruster_health(2, ThrusterHealth::Degraded { fraction: 1.5 })
                .is_err()
        );
        assert_eq!(pilot.thruster_health()[2], ThrusterHealth::Healthy);
    }

    /// The velocity-aware band times its bubbles at the U_max the guidance flies: derated
    /// after a thruster failure, also for a band already flying.
    #[test]
    fn the_predicting_band_is_retimed_to_the_derated_u_max() {
        let mut cfg = config(ControllerConfig::None);
        cfg.guidance = GuidanceParams::simulation();
        cfg.band.obstacle_motion =
            ObstacleMotion::Predict(seaband_planner::Prediction::from_guidance(&cfg.guidance));
        let mut pilot = Pilot::new(cfg, &seaband_vehicles::builtin::argus_mini()).unwrap();
        let p = Vec3::new(0.0, 0.0, 5.0);
        pilot
            .set_mission(p, 0.0, &[Vec3::new(30.0, 0.0, 5.0)])
            .unwrap();
        let u_max = |pilot: &Pilot| match pilot.band().unwrap().params().obstacle_motion {
            ObstacleMotion::Predict(pr) => pr.u_max,
            ObstacleMotion::Static => panic!("static"),
        };
        assert_eq!(u_max(&pilot), 0.5);
        pilot.mark_thrusters_failed(&[3]).unwrap();
        let derated = pilot.guidance_params().u_max;
        assert!(derated < 0.5);
        assert_eq!(u_max(&pilot), derated);
        pilot
            .set_mission(p, 0.0, &[Vec3::new(30.0, 0.0, 5.0)])
            .unwrap();
        assert_eq!(u_max(&pilot), derated);
        pilot.mark_thrusters_failed(&[]).unwrap();
        assert_eq!(u_max(&pilot), 0.5);
    }
}
