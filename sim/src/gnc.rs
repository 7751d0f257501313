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
//! With an [`ExternalCommand`] (software-in-the-loop) the planner, guidance and
//! estimator are replaced by whatever the external program sends; the pilot's
//! reference models and controller still track velocity setpoints
//! ([`Pilot::control`]), as ArduSub's GUIDED mode would.
//!
//! The loop is a pure function of the built world (seeded randomness only):
//! the same world and seed give bit-identical trajectories and metrics.

use std::time::Instant;

use nalgebra::{Vector3, Vector4};
use rapier3d_f64::prelude::RigidBodyHandle;
use seaband_autopilot::{
    AutopilotError, ControlReference, Ekf, EkfState, HeadingReferenceParams, HistoryParams,
    Measurements, ModelPerturbation, VelocityReferenceParams, wrap_angle,
};
use seaband_gnc::{
    ControllerConfig, NavState, Pilot, PilotConfig, PilotError, PilotStatus, Target,
};
use seaband_planner::{
    Band, BandStatus, Obstacle, ObstacleId, ObstacleSet, Progress, Seafloor, Vec3,
    pose_from_translation_yaw,
};
use seaband_vehicles::VehicleModel;

use crate::build::{BuiltWorld, ControllerChoice, EstimatorChoice};
use crate::environment::{Current, Environment, EnvironmentConfig};
use crate::external::{ExternalCommand, ExternalSetpoint, ExternalState};
use crate::metrics::{MetricsRecorder, RunMetrics, Timing};
use crate::physics::{BodyKind, PhysicsConfig, PhysicsWorld, VehicleId};
use crate::scenario::{ExpectEntry, Expectation, LoadedWorld};
use crate::sensors::{ObstacleTracker, ObstacleTrackerConfig, SensorSuite, TruthState};
use crate::telemetry::{
    BubbleForces as TBubbleForces, Estimate, Event, EventLevel, Pose as TPose, Scene,
    SceneObstacle, ShapeGeometry, Snapshot, TelemetrySink, Tracking,
};
use crate::thrusters::ThrusterSystem;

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

struct SimObstacle {
    name: String,
    body: Option<RigidBodyHandle>,
    planner_id: Option<ObstacleId>,
    tracker: Option<ObstacleTracker>,
    motion: crate::motion::Motion,
    shape: seaband_planner::SharedShape,
    planner_shape: seaband_planner::SharedShape,
    placement: crate::motion::Placement,
}

/// The world's current and waves as the environment of the physics.
fn environment_of(world: &LoadedWorld, seed: u64) -> Result<Environment, RunError> {
    let env = &world.file.environment;
    let mut cfg = EnvironmentConfig::default();
    if let Some(c) = &env.current {
        cfg.current = Current {
            speed_m_s: c.speed_m_s,
            direction_rad: c.direction_deg.to_radians(),
            ..Current::default()
        };
    }
    if let Some(w) = &env.waves {
        let mut wc = crate::environment::waves::WavesConfig {
            hs_m: w.hs_m,
            tp_s: w.tp_s,
            direction_rad: w.direction_deg.to_radians(),
            seed,
            ..crate::environment::waves::WavesConfig::default()
        };
        if let Some(g) = w.gamma {
            wc.gamma = g;
        }
        if let Some(n) = w.components {
            wc.components = n;
        }
        cfg.waves = Some(wc);
    }
    Environment::from_config(&cfg).map_err(|e| setup("the environment")(e.to_string()))
}

fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

fn arr(p: &Vec3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn yaw_quat(yaw: f64) -> [f64; 4] {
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
/// oldest sample at its own time ([`Ekf::update_at`]), off without latency.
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

/// The [`Pilot`] configuration of `built`: its band, guidance and controller, the global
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

/// Runs a world to the end and evaluates its expectations.
pub fn run_world(
    world: &LoadedWorld,
    built: &BuiltWorld,
    options: &RunOptions,
    mut sink: Option<&mut dyn TelemetrySink>,
    mut external: Option<&mut dyn ExternalCommand>,
    mut progress: Option<&mut dyn FnMut(f64, f64)>,
) -> Result<RunOutput, RunError> {
    let wall_start = Instant::now();
    let seed = options.seed.unwrap_or(built.seed);
    let dt = built.physics_dt;

    // Physics.
    let mut physics = PhysicsWorld::new(PhysicsConfig { dt_s: dt })
        .map_err(|e| RunError::Physics(e.to_string()))?;
    physics.environment = environment_of(world, seed)?;
    let eta0 = Vector4::new(
        built.start[0],
        built.start[1],
        built.start[2],
        built.start_heading,
    );
    let vid: VehicleId = physics
        .add_vehicle("vehicle", built.vehicle.clone(), &eta0)
        .map_err(|e| RunError::Physics(e.to_string()))?;
    match &built.seafloor {
        Seafloor::None => {}
        Seafloor::Flat { depth } => {
            physics
                .add_seafloor(&crate::environment::Seafloor::Flat { depth_m: *depth })
                .map_err(|e| RunError::Physics(e.to_string()))?;
        }
        Seafloor::Heightfield(grid) => {
            let o = Obstacle::heightfield(grid).map_err(|e| RunError::Physics(e.to_string()))?;
            physics
                .add_body("seafloor", o.shape, o.pose, BodyKind::Fixed)
                .map_err(|e| RunError::Physics(e.to_string()))?;
        }
    }

    // Planner view of the world.
    let mut planner_obstacles = ObstacleSet::new();
    let mut obstacles: Vec<SimObstacle> = Vec::new();
    for o in &built.obstacles {
        let kind = if o.motion.is_static() {
            BodyKind::Fixed
        } else {
            BodyKind::Kinematic
        };
        let body = physics
            .add_body(&o.name, o.obstacle.shape.clone(), o.obstacle.pose, kind)
            .map_err(|e| RunError::Physics(e.to_string()))?;
        let uses_tracker = built.track_obstacles_by_usbl && o.tracked;
        let planner_id = (o.avoid && built.planner_enabled && !uses_tracker)
            .then(|| planner_obstacles.insert(o.planner_obstacle.clone()));
        let tracker = if uses_tracker && o.avoid && built.planner_enabled {
            Some(
                ObstacleTracker::new(&ObstacleTrackerConfig::default(), seed, &o.name)
                    .map_err(|e| setup("an obstacle tracker")(e.to_string()))?,
            )
        } else {
            None
        };
        obstacles.push(SimObstacle {
            name: o.name.clone(),
            body: Some(body),
            planner_id,
            tracker,
            motion: o.motion.clone(),
            shape: o.obstacle.shape.clone(),
            planner_shape: o.planner_obstacle.shape.clone(),
            placement: o.motion.at(0.0),
        });
    }
    // Net pens, in file order: each a fixed collider (rebuilt as it deforms) and a
    // planner net.
    let mut nets: Vec<NetState> = Vec::with_capacity(built.net_pens.len());
    for pen in &built.net_pens {
        let verts: Vec<Vec3> = pen.rest_vertices().iter().map(|p| v3(*p)).collect();
        let tris = pen.triangles().to_vec();
        let net = Obstacle::net(verts, tris)
            .map_err(|e| setup("the net pen")(format!("`{}`: {e}", pen.name)))?;
        let body = physics
            .add_body(&pen.name, net.shape.clone(), net.pose, BodyKind::Fixed)
            .map_err(|e| RunError::Physics(e.to_string()))?;
        let collider = physics
            .rapier
            .bodies
            .get(body)
            .and_then(|b| b.colliders().first().copied());
        let id = built.planner_enabled.then(|| planner_obstacles.insert(net));
        nets.push(NetState {
            id,
            collider,
            vertices: Vec::new(),
            target: 0,
        });
    }

    // Band, guidance, control: the pilot (seaband-gnc), the same one the driver flies.
    // Neither the controller nor the EKF is given the plant (issue 10 §1.7).
    let models = nominal_models(built)?;
    let mut pilot = Pilot::new(pilot_config(built), &models.controller).map_err(pilot_error)?;
    let waypoints: Vec<Vec3> = built.mission.iter().map(|p| v3(*p)).collect();
    if built.cold_start {
        // Issue 13 §3: the band starts along global paths on the geometry the planner
        // sees now (the rule is the pilot's: only with an enabled fallback, which the
        // loop gives it only with the planner on).
        pilot
            .set_mission_cold(
                v3(built.start),
                built.start_heading,
                &waypoints,
                &planner_obstacles,
                &built.seafloor,
            )
            .map_err(pilot_error)?;
    } else {
        pilot
            .set_mission(v3(built.start), built.start_heading, &waypoints)
            .map_err(pilot_error)?;
    }
    let open_loop = match &built.controller {
        ControllerChoice::OpenLoop(s) => Some(s),
        _ => None,
    };
    let open_loop_thrusters = match &built.controller {
        ControllerChoice::OpenLoopThrusters(s) => Some(s),
        _ => None,
    };
    let mut was_stuck = false;
    let mut was_holding = false;
    let empty = ObstacleSet::new();
    let no_floor = Seafloor::None;
    let mut thrusters =
        ThrusterSystem::new(&built.vehicle).map_err(|e| setup("the thrusters")(e.to_string()))?;
    thrusters.set_fault_tolerant(built.fault_tolerant_allocation);
    let mut faults = crate::faults::FaultSchedule::new(&built.faults);
    let (mut ekf, mut sensors) = match (&built.estimator, &models.estimator) {
        (EstimatorChoice::Ekf { params, .. }, Some(nominal)) => {
            // Late samples are fused at the time they were taken (issue 10 §1.10):
            // the history covers the largest latency of the world's sensors.
            let mut params = **params;
            params.history = ekf_history(built.sensors.max_latency_s(), built.gnc_dt);
            let mut ekf = Ekf::new(nominal, params).map_err(|e| setup("the EKF")(e.to_string()))?;
            ekf.reset_at(
                0.0,
                &EkfState {
                    eta: eta0,
                    nu: Vector4::zeros(),
                    bias: Vector4::zeros(),
                },
            )
            .map_err(|e| setup("the EKF")(e.to_string()))?;
            let suite = SensorSuite::new(&built.sensors, seed)
                .map_err(|e| setup("the sensors")(e.to_string()))?;
            (Some(ekf), Some(suite))
        }
        _ => (None, None),
    };

    // Metrics.
    let mut targets: Vec<String> = built.obstacles.iter().map(|o| o.name.clone()).collect();
    for (net, pen) in nets.iter_mut().zip(&built.net_pens) {
        targets.push(pen.name.clone());
        net.target = targets.len() - 1;
    }
    let seafloor_target = (!matches!(built.seafloor, Seafloor::None)).then(|| {
        targets.push("seafloor".into());
        targets.len() - 1
    });
    targets.push("surface".into());
    let surface_target = targets.len() - 1;
    let expectations: &[ExpectEntry] = &world.file.expect;
    let passes: Vec<(String, f64)> = expectations
        .iter()
        .filter_map(|e| match &e.expectation {
            Expectation::PassesBelow { obstacle, margin_m }
            | Expectation::PassesAbove { obstacle, margin_m } => {
                let o = built.obstacles.iter().find(|o| &o.name == obstacle)?;
                Some((obstacle.clone(), o.footprint_m + margin_m.unwrap_or(1.0)))
            }
            _ => None,
        })
        .collect();
    let mut metrics =
        MetricsRecorder::new(&built.mission, built.acceptance_radius, &targets, &passes);
    metrics.d_safe_reference(
        built.band.d_safe,
        world.file.vehicle.clearance_radius_m,
        built.obstacles.len(),
    );
    let pass_index: Vec<Option<usize>> = obstacles
        .iter()
        .map(|o| passes.iter().position(|(n, _)| n == &o.name))
        .collect();
    let mut events: Vec<Event> = Vec::new();
    let mut series = Vec::new();

    // Telemetry scene.
    if let Some(s) = sink.as_deref_mut() {
        s.begin(&scene_of(built));
    }

    let emit = |events: &mut Vec<Event>,
                sink: &mut Option<&mut dyn TelemetrySink>,
                time_s: f64,
                level: EventLevel,
                kind: &'static str,
                text: String| {
        let e = Event {
            time_s,
            level,
            kind,
            text,
        };
        if let Some(s) = sink.as_deref_mut() {
            s.event(&e);
        }
        events.push(e);
    };

    let mut sensor_watch = SensorWatch::default();
    let n_steps = (built.duration_s / dt).ceil() as u64;
    let gnc_every = (built.gnc_dt / dt).round().max(1.0) as u64;
    let mut tau_cmd = Vector4::zeros();
    let mut tau_hat = Vector4::zeros();
    let mut reached = 0usize;
    let mut done_at: Option<f64> = None;
    let mut last_status = "ok";
    let mut next_progress = 0.0;
    let mut sim_time = 0.0;

    for k in 0..n_steps {
        let t = k as f64 * dt;
        let Some(truth) = physics.vehicle_state(vid) else {
            return Err(RunError::Physics("the vehicle body disappeared".into()));
        };
        // The sensors' truth history is kept at the physics rate, so a latency is
        // not rounded up to a GNC step (issue 10 §1.10).
        if let Some(suite) = sensors.as_mut() {
            suite.record_truth(
                t,
                &TruthState {
                    eta: truth.eta,
                    nu: truth.nu,
                },
            );
        }

        // Faults due now (issue 16): the plant breaks, the allocator is told.
        for f in faults.apply_due(
            t,
            &mut thrusters,
            sensors.as_mut(),
            &mut physics.environment,
        ) {
            metrics.fault(t, f.kind, &f.text);
            emit(&mut events, &mut sink, t, EventLevel::Warn, "fault", f.text);
        }

        // ---- GNC step -------------------------------------------------------------------
        if k % gnc_every == 0 {
            let gdt = dt * gnc_every as f64;
            // Navigation.
            let (nav_eta, nav_nu, nav_sigma) = match (&mut ekf, &mut sensors) {
                (Some(ekf), Some(suite)) => {
                    // To the loop's clock `t = k·dt`, not by `gdt`: a sum of `gdt`s drifts
                    // ahead of `t` (by > 1 ns after ~5100 s at 10 Hz) and the EKF would then
                    // drop every sample, stamped with `t`, as older than itself.
                    if k > 0
                        && let Err(e) = ekf.predict_to(t, &tau_hat)
                    {
                        emit(
                            &mut events,
                            &mut sink,
                            t,
                            EventLevel::Error,
                            "estimator",
                            format!("EKF prediction skipped: {e}"),
                        );
                    }
                    // Each group is fused at the time it was taken, oldest first.
                    let groups = suite.sample_timed(t);
                    let arrived = groups
                        .iter()
                        .fold(Measurements::default(), |m, g| m.or(g.measurements));
                    sensor_watch.observe(t, &arrived, &mut |level, text| {
                        emit(&mut events, &mut sink, t, level, "sensor", text)
                    });
                    for g in groups.iter().filter(|g| !g.measurements.is_empty()) {
                        let outcome = ekf.update_at(g.taken_s, &g.measurements);
                        if outcome.too_old.usbl {
                            emit(
                                &mut events,
                                &mut sink,
                                t,
                                EventLevel::Warn,
                                "sensor",
                                format!(
                                    "USBL fix taken at {:.2} s is older than the EKF history",
                                    g.taken_s
                                ),
                            );
                        }
                        if outcome.gated.usbl {
                            emit(
                                &mut events,
                                &mut sink,
                                t,
                                EventLevel::Warn,
                                "sensor",
                                format!(
                                    "USBL fix rejected by the EKF gate (NIS {:.1})",
                                    outcome.nis[0].unwrap_or(f64::NAN)
                                ),
                            );
                        }
                    }
                    let s = ekf.state();
                    (s.eta, s.nu, Some(ekf.std_dev()))
                }
                _ => (truth.eta, truth.nu, None),
            };
            let nav_p = Vec3::new(nav_eta[0], nav_eta[1], nav_eta[2]);
            if ekf.is_some() {
                metrics.estimate_sample(arr(&nav_p), [truth.eta[0], truth.eta[1], truth.eta[2]]);
            }

            // Obstacles as the planner sees them.
            for o in &mut obstacles {
                let p = o.placement;
                if let Some(tr) = &mut o.tracker {
                    tr.update(
                        t,
                        &Vector3::new(p.position[0], p.position[1], p.position[2]),
                    );
                    // The tracker's constant-velocity filter (issue 12 §2): position
                    // predicted from the last fix, and the velocity for the band.
                    match (tr.estimate(t), o.planner_id) {
                        (Some(e), None) => {
                            let ob = Obstacle {
                                shape: o.planner_shape.clone(),
                                pose: pose_from_translation_yaw(e.position, p.yaw),
                                velocity: e.velocity,
                                kind: seaband_planner::ObstacleKind::Solid,
                            };
                            o.planner_id = Some(planner_obstacles.insert(ob));
                        }
                        (Some(e), Some(id)) => {
                            let _ = planner_obstacles
                                .set_translation_yaw(id, e.position, p.yaw, e.velocity);
                        }
                        _ => {}
                    }
                } else if let Some(id) = o.planner_id
                    && !o.motion.is_static()
                {
                    let _ = planner_obstacles.set_translation_yaw(
                        id,
                        v3(p.position),
                        p.yaw,
                        v3(p.velocity),
                    );
                }
            }

            // External setpoints (SIL) or our own planner and guidance.
            let mut planner_us = 0.0;
            let mut target = Target::hold();
            let mut force_override = None;
            let nav = NavState {
                eta: nav_eta,
                nu: nav_nu,
            };
            if let Some(ext) = external.as_deref_mut() {
                // The vehicle publishes its navigation estimate (as ArduSub publishes its
                // EKF's), the state our own pilot flies on: the truth only in truth worlds.
                let st = ExternalState {
                    time_s: t,
                    position: [nav_eta[0], nav_eta[1], nav_eta[2]],
                    heading: nav_eta[3],
                    velocity_body: [nav_nu[0], nav_nu[1], nav_nu[2]],
                    yaw_rate: nav_nu[3],
                };
                // Waypoint bookkeeping follows the true position.
                let true_position = Vector3::new(truth.eta[0], truth.eta[1], truth.eta[2]);
                while reached < built.mission.len() {
                    let wp = v3(built.mission[reached]);
                    if (wp - true_position).norm() <= built.acceptance_radius {
                        let text = metrics.mark_reached(
                            &mut reached,
                            &built.mission,
                            t,
                            st.position,
                            [true_position.x, true_position.y, true_position.z],
                        );
                        emit(
                            &mut events,
                            &mut sink,
                            t,
                            EventLevel::Info,
                            "waypoint",
                            text,
                        );
                    } else {
                        break;
                    }
                }
                // The world's mission is done: the run ends `settle_s` later, as without SIL.
                if reached >= built.mission.len() && done_at.is_none() {
                    done_at = Some(t);
                }
                match ext.exchange(&st).unwrap_or(ExternalSetpoint::Hold) {
                    ExternalSetpoint::Velocity {
                        velocity_world,
                        heading,
                    } => {
                        target =
                            Target::from_world(&Vector3::from(velocity_world), heading, nav_eta[3]);
                    }
                    ExternalSetpoint::Force { tau } => force_override = Some(Vector4::from(tau)),
                    ExternalSetpoint::Hold => {}
                }
            } else if done_at.is_none() {
                let wall = Instant::now();
                // Band update, fallback (issue 13; only with the planner on) and guidance.
                let plan = if built.planner_enabled {
                    pilot.plan(gdt, &nav, &planner_obstacles, &built.seafloor)
                } else {
                    pilot.plan(gdt, &nav, &empty, &no_floor)
                };
                if let Some(report) = plan.report {
                    if let Some(fb) = plan.fallback {
                        let stuck = matches!(fb.progress, Progress::Stuck { .. });
                        metrics.planner.stuck += u64::from(stuck);
                        if stuck && !was_stuck {
                            let msg = format!("planner stuck: {:?}", fb.progress);
                            emit(&mut events, &mut sink, t, EventLevel::Warn, "planner", msg);
                        }
                        was_stuck = stuck;
                        if let Some(r) = fb.reseeded {
                            // (The pilot's report is the reseed's, with the update's popped
                            // waypoints.)
                            if !fb.holding {
                                metrics.planner.reseeds += 1;
                                let msg = format!(
                                    "band reseeded along a global path ({} bubbles)",
                                    r.bubbles
                                );
                                emit(&mut events, &mut sink, t, EventLevel::Info, "planner", msg);
                            }
                        }
                        metrics.planner.held += u64::from(fb.holding);
                        if fb.holding != was_holding {
                            let msg = if fb.holding {
                                "band held on the global path (the paper's band relapsed)"
                            } else {
                                "band released from the global path"
                            };
                            emit(
                                &mut events,
                                &mut sink,
                                t,
                                EventLevel::Warn,
                                "planner",
                                msg.into(),
                            );
                        }
                        was_holding = fb.holding;
                    }
                    planner_us = wall.elapsed().as_secs_f64() * 1e6;
                    metrics.planner_time(planner_us);
                    metrics.planner.updates += 1;
                    metrics.planner.insertions += report.insertions as u64;
                    metrics.planner.removals += report.removals as u64;
                    metrics.planner.max_bubbles = metrics.planner.max_bubbles.max(report.bubbles);
                    let status = match &report.status {
                        BandStatus::Ok => {
                            metrics.planner.ok += 1;
                            "ok"
                        }
                        BandStatus::Degraded(_) => {
                            metrics.planner.degraded += 1;
                            "degraded"
                        }
                        BandStatus::Blocked(_) => {
                            metrics.planner.blocked += 1;
                            "blocked"
                        }
                    };
                    if let Some(text) = metrics.planner_status(t, &report.status) {
                        emit(&mut events, &mut sink, t, EventLevel::Warn, "planner", text);
                    }
                    if status != last_status {
                        let level = match status {
                            "ok" => EventLevel::Info,
                            "degraded" => EventLevel::Warn,
                            _ => EventLevel::Error,
                        };
                        emit(
                            &mut events,
                            &mut sink,
                            t,
                            level,
                            "planner",
                            format!("planner {status}: {:?}", report.status),
                        );
                        last_status = status;
                    }
                }
                // The vehicle pops waypoints on its own navigation estimate; the
                // metrics judge them on the truth (issue 10 §1.2).
                for _ in 0..plan.waypoints_reached {
                    if reached < built.mission.len() {
                        let text = metrics.mark_reached(
                            &mut reached,
                            &built.mission,
                            t,
                            arr(&nav_p),
                            [truth.eta[0], truth.eta[1], truth.eta[2]],
                        );
                        emit(
                            &mut events,
                            &mut sink,
                            t,
                            EventLevel::Info,
                            "waypoint",
                            text,
                        );
                    }
                }
                if plan.status == PilotStatus::Done || reached >= built.mission.len() {
                    done_at = Some(t);
                } else {
                    // ψ_d = χ_d, held while the course is undefined (the pilot's rule).
                    target = plan.target;
                }
            }
            if done_at.is_some() && external.is_none() {
                target = Target::hold();
            }

            // Low-level control: the pilot's reference models, then its controller unless
            // the force comes from elsewhere (SIL force setpoints, open-loop schedules).
            let (reference, pilot_tau) = if force_override.is_some() {
                (pilot.reference_step(gdt, &nav, &target).0, None)
            } else {
                let c = pilot.control(gdt, &nav, &target);
                (c.reference, c.tau)
            };
            tau_cmd = if let Some(tau) = force_override {
                tau
            } else if let Some(schedule) = &open_loop {
                let row = schedule.iter().rev().find(|r| r[0] <= t).copied();
                row.map_or(Vector4::zeros(), |r| Vector4::new(r[1], r[2], r[3], r[4]))
            } else if let Some(tau) = pilot_tau {
                metrics.tracking_sample([
                    truth.nu[0] - reference.v_d.x,
                    truth.nu[1] - reference.v_d.y,
                    truth.nu[2] - reference.v_d.z,
                    wrap_angle(truth.eta[3] - reference.psi_d),
                ]);
                tau
            } else {
                Vector4::zeros()
            };

            // Telemetry.
            if options.collect_series {
                series.push(SeriesRow {
                    t_s: t,
                    x: truth.eta[0],
                    y: truth.eta[1],
                    z: truth.eta[2],
                    psi: truth.eta[3],
                    u: truth.nu[0],
                    v: truth.nu[1],
                    w: truth.nu[2],
                    r: truth.nu[3],
                    u_d: reference.v_d.x,
                    v_d: reference.v_d.y,
                    w_d: reference.v_d.z,
                    psi_d: wrap_angle(reference.psi_d),
                    x_hat: nav_eta[0],
                    y_hat: nav_eta[1],
                    z_hat: nav_eta[2],
                    clearance_m: metrics_clearance_now(&physics, vid, &obstacles),
                    bubbles: pilot.band().map_or(0, |b| b.bubbles().len()),
                });
            }
            if let Some(s) = sink.as_deref_mut() {
                let snap = snapshot(
                    t,
                    &truth,
                    pilot.band(),
                    &obstacles,
                    &reference,
                    thrusters.last(),
                    nav_sigma.map(|sd| (nav_eta, nav_nu, sd)),
                    planner_us,
                    &nets,
                    &physics,
                    built,
                );
                s.record(&snap);
            }
        }

        // ---- Physics step ---------------------------------------------------------------
        let report = match &open_loop_thrusters {
            Some(schedule) => {
                let n = built.vehicle.thrusters.len();
                let row = schedule.iter().rev().find(|r| r[0] <= t);
                let f = nalgebra::DVector::from_iterator(
                    n,
                    (0..n).map(|i| row.map_or(0.0, |r| r[i + 1])),
                );
                thrusters.command_forces(&f, dt)
            }
            None => thrusters.command(&tau_cmd, dt),
        };
        let achieved = report.achieved_tau;
        tau_hat = achieved;
        pilot.report_applied(&achieved);
        physics.set_vehicle_thrust(vid, &achieved);
        for o in &mut obstacles {
            if o.motion.is_static() {
                continue;
            }
            o.motion.advance(t, dt);
            o.placement = o.motion.at(t + dt);
            if let Some(b) = o.body {
                physics.set_kinematic_pose(
                    b,
                    pose_from_translation_yaw(v3(o.placement.position), o.placement.yaw),
                );
            }
        }
        // The net deforms slowly next to the vehicle's time scales: its mesh is updated
        // once per simulated second (NET_UPDATE_S).
        if k % ((NET_UPDATE_S / dt).round().max(1.0) as u64) == 0 {
            for (pen, net) in built.net_pens.iter().zip(nets.iter_mut()) {
                if !pen.deforming {
                    continue;
                }
                // The planner's net is replaced in place: its id, and the band's memory
                // of its free side, stay (issue 10 §1.3).
                let planner = net.id.map(|id| (&mut planner_obstacles, id));
                pen.follow_water(&mut physics, net.collider, planner, t, &mut net.vertices);
            }
        }
        physics.step();
        for c in physics.drain_contact_events() {
            if c.started {
                let other = if c.body_a == "vehicle" {
                    c.body_b
                } else {
                    c.body_a
                };
                metrics.collision(c.time_s, &other);
                emit(
                    &mut events,
                    &mut sink,
                    c.time_s,
                    EventLevel::Error,
                    "collision",
                    format!("collision with `{other}`"),
                );
            }
        }
        let Some(after) = physics.vehicle_state(vid) else {
            return Err(RunError::Physics("the vehicle body disappeared".into()));
        };
        let p = Vec3::new(after.eta[0], after.eta[1], after.eta[2]);
        if !p.iter().all(|x| x.is_finite()) {
            return Err(RunError::Physics(format!(
                "the vehicle state became non-finite at t = {t:.3} s"
            )));
        }
        let t_after = t + dt;
        metrics.vehicle_position(t_after, arr(&p));
        for (i, o) in obstacles.iter().enumerate() {
            let pose = pose_from_translation_yaw(v3(o.placement.position), o.placement.yaw);
            let d = signed_distance(&o.shape, &pose, &p);
            metrics.clearance(i, t_after, d);
            if let Some(pi) = pass_index[i] {
                let q = o.placement.position;
                let horizontal = (p.x - q[0]).hypot(p.y - q[1]);
                metrics.pass_sample(pi, horizontal, p.z - q[2]);
            }
        }
        // The net is a large mesh: its clearance is sampled at the GNC rate.
        if k % gnc_every == 0 {
            for net in &nets {
                if let Some(d) = net.clearance(&physics, &p) {
                    metrics.clearance(net.target, t_after, d);
                }
            }
        }
        if let Some(ti) = seafloor_target
            && let Some(z_max) = built.seafloor.z_max(p.x, p.y)
        {
            metrics.clearance(ti, t_after, z_max - p.z);
        }
        metrics.clearance(surface_target, t_after, p.z);

        if let Some(cb) = progress.as_deref_mut()
            && let Some(every) = options.progress_every_s
            && t >= next_progress
        {
            cb(t, built.duration_s);
            next_progress = t + every;
        }
        // With SIL, the GCS pops waypoints on the published estimate and may still be
        // flying the last leg when the truth has reached it: the run waits for it to go
        // quiet (or for the world's duration).
        if let Some(d) = done_at
            && t_after >= d + built.settle_s
            && !external.as_deref().is_some_and(|e| e.still_steering())
        {
            sim_time = t_after;
            break;
        }
        sim_time = t_after;
    }
    if let Some(s) = sink.as_mut() {
        s.finish();
    }
    let wall = wall_start.elapsed().as_secs_f64();
    let (metrics, timing) = metrics.finish(&built.name, seed, sim_time, expectations, wall);
    for e in metrics.expectations.iter().filter(|e| !e.passed) {
        emit(
            &mut events,
            &mut None,
            sim_time,
            EventLevel::Error,
            "expectation",
            format!("expectation failed: {} — {}", e.expectation, e.measured),
        );
    }
    Ok(RunOutput {
        metrics,
        timing,
        events,
        series,
    })
}

/// Turns sensor arrivals into events: a channel that has been silent for longer than
/// its dropout threshold is reported once as dropped, and again when it returns.
#[derive(Debug, Default)]
struct SensorWatch {
    last: [Option<f64>; 5],
    dropped: [bool; 5],
}

impl SensorWatch {
    /// Silence (s) after which a channel counts as dropped: USBL, depth, compass, DVL, gyro.
    const THRESHOLD_S: [f64; 5] = [8.0, 2.0, 2.0, 2.0, 2.0];
    const NAMES: [&'static str; 5] = ["USBL", "depth", "compass", "DVL", "gyro"];

    fn observe(&mut self, t: f64, m: &Measurements, emit: &mut dyn FnMut(EventLevel, String)) {
        let arrived = [
            m.usbl_xy.is_some(),
            m.depth.is_some(),
            m.heading.is_some(),
            m.dvl_uvw.is_some(),
            m.gyro_r.is_some(),
        ];
        for (i, &came) in arrived.iter().enumerate() {
            if came {
                if self.dropped[i] {
                    let gap = self.last[i].map_or(t, |l| t - l);
                    emit(
                        EventLevel::Info,
                        format!("{} back after {gap:.1} s", Self::NAMES[i]),
                    );
                    self.dropped[i] = false;
                } else if let (0, Some(xy)) = (i, m.usbl_xy) {
                    emit(
                        EventLevel::Info,
                        format!("USBL fix [{:.2}, {:.2}]", xy[0], xy[1]),
                    );
                }
                self.last[i] = Some(t);
            } else if !self.dropped[i] && t - self.last[i].unwrap_or(0.0) > Self::THRESHOLD_S[i] {
                emit(
                    EventLevel::Warn,
                    format!(
                        "{} dropout: nothing for {:.0} s",
                        Self::NAMES[i],
                        Self::THRESHOLD_S[i]
                    ),
                );
                self.dropped[i] = true;
            }
        }
    }
}

/// Exact signed distance (m) from `p` to a shape at `pose` (negative inside solids).
fn signed_distance(
    shape: &seaband_planner::SharedShape,
    pose: &seaband_planner::Pose,
    p: &Vec3,
) -> f64 {
    let q = parry3d_f64::math::Vector::new(p.x, p.y, p.z);
    let proj = shape.project_point(pose, q, true);
    let d = (proj.point - q).length();
    if proj.is_inside { -d } else { d }
}

fn metrics_clearance_now(physics: &PhysicsWorld, vid: VehicleId, obstacles: &[SimObstacle]) -> f64 {
    let Some(s) = physics.vehicle_state(vid) else {
        return f64::INFINITY;
    };
    let p = Vec3::new(s.eta[0], s.eta[1], s.eta[2]);
    obstacles
        .iter()
        .map(|o| {
            let pose = pose_from_translation_yaw(v3(o.placement.position), o.placement.yaw);
            signed_distance(&o.shape, &pose, &p)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A net pen in a run: its planner net, its Rapier collider, its last deformed vertices
/// (empty until the first update) and its index among the metrics' clearance targets.
struct NetState {
    id: Option<ObstacleId>,
    collider: Option<rapier3d_f64::prelude::ColliderHandle>,
    vertices: Vec<[f64; 3]>,
    target: usize,
}

impl NetState {
    /// Unsigned distance (m) from `p` to the net's collider as it is now (a net has no
    /// inside).
    fn clearance(&self, physics: &PhysicsWorld, p: &Vec3) -> Option<f64> {
        let c = physics.rapier.colliders.get(self.collider?)?;
        Some(signed_distance(c.shared_shape(), c.position(), p).abs())
    }
}

/// The fixed part of the scene for telemetry.
pub fn scene_of(built: &BuiltWorld) -> Scene {
    let size = vehicle_box(&built.vehicle);
    let mut obstacles: Vec<SceneObstacle> = built
        .obstacles
        .iter()
        .map(|o| SceneObstacle {
            name: o.name.clone(),
            geometry: o.geometry.clone(),
            is_net: false,
        })
        .collect();
    for pen in &built.net_pens {
        obstacles.push(SceneObstacle {
            name: pen.name.clone(),
            geometry: ShapeGeometry::Mesh {
                vertices: pen.rest_vertices().to_vec(),
                triangles: pen.triangles().to_vec(),
            },
            is_net: true,
        });
    }
    let mut xs: Vec<f64> = built.mission.iter().map(|p| p[0]).collect();
    let mut ys: Vec<f64> = built.mission.iter().map(|p| p[1]).collect();
    xs.push(built.start[0]);
    ys.push(built.start[1]);
    for o in &built.obstacles {
        let p = o.motion.at(0.0).position;
        xs.push(p[0]);
        ys.push(p[1]);
    }
    for pen in &built.net_pens {
        xs.extend([pen.center[0] - pen.radius, pen.center[0] + pen.radius]);
        ys.extend([pen.center[1] - pen.radius, pen.center[1] + pen.radius]);
    }
    let (x0, x1) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    let (y0, y1) = ys
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(*y), b.max(*y)));
    let pad = 0.15 * (x1 - x0).max(y1 - y0).max(4.0);
    Scene {
        world_name: built.name.clone(),
        vehicle_name: built.vehicle.name.clone(),
        vehicle_size: size,
        waypoints: built.mission.clone(),
        acceptance_radius: built.acceptance_radius,
        obstacles,
        seafloor: built.seafloor_geometry.clone(),
        extent: [x0 - pad, x1 + pad, y0 - pad, y1 + pad],
        d_safe: built.band.d_safe,
        thruster_names: built
            .vehicle
            .thrusters
            .iter()
            .map(|t| t.name.clone())
            .collect(),
        bubble_radius_range: [built.band.r_min, built.band.r_max],
    }
}

fn vehicle_box(model: &seaband_vehicles::VehicleModel) -> [f64; 3] {
    for c in &model.collision {
        if let seaband_vehicles::CollisionShape::Box { size, .. } = c {
            return [size.x, size.y, size.z];
        }
    }
    [0.6, 0.45, 0.35]
}

#[allow(clippy::too_many_arguments)]
fn snapshot(
    t: f64,
    truth: &crate::hydro::VehicleState,
    band: Option<&Band>,
    obstacles: &[SimObstacle],
    reference: &ControlReference,
    thrust: &crate::thrusters::ThrustReport,
    estimate: Option<(Vector4<f64>, Vector4<f64>, seaband_autopilot::Vector12)>,
    planner_us: f64,
    nets: &[NetState],
    physics: &PhysicsWorld,
    built: &BuiltWorld,
) -> Snapshot {
    let p = Vec3::new(truth.eta[0], truth.eta[1], truth.eta[2]);
    let mut clearances: Vec<f64> = obstacles
        .iter()
        .map(|o| {
            let pose = pose_from_translation_yaw(v3(o.placement.position), o.placement.yaw);
            signed_distance(&o.shape, &pose, &p)
        })
        .collect();
    clearances.extend(nets.iter().filter_map(|n| n.clearance(physics, &p)));
    let forces = band
        .map_or(&[][..], |b| b.forces())
        .iter()
        .map(|f| TBubbleForces {
            internal: arr(&f.internal),
            obstacle: arr(&f.obstacle),
            surface: arr(&f.surface),
            seafloor: arr(&f.seafloor),
            net: arr(&f.net),
        })
        .collect();
    let names = ["x", "y", "z", "psi", "u", "v", "w", "r"];
    let estimates = match estimate {
        Some((eta, nu, sd)) => (0..8)
            .map(|i| {
                let (e, tr) = if i < 4 {
                    (eta[i], truth.eta[i])
                } else {
                    (nu[i - 4], truth.nu[i - 4])
                };
                (
                    names[i],
                    Estimate {
                        estimate: e,
                        truth: tr,
                        sigma: sd[i],
                    },
                )
            })
            .collect(),
        None => Vec::new(),
    };
    Snapshot {
        time_s: t,
        vehicle: Some(TPose {
            position: arr(&p),
            rotation_xyzw: yaw_quat(truth.eta[3]),
        }),
        bubbles: band
            .map_or(&[][..], |b| b.bubbles())
            .iter()
            .map(|b| (arr(&b.center), b.radius))
            .collect(),
        bubble_forces: forces,
        obstacle_poses: obstacles
            .iter()
            .map(|o| TPose {
                position: o.placement.position,
                rotation_xyzw: yaw_quat(o.placement.yaw),
            })
            .chain(built.net_pens.iter().map(|_| TPose::at([0.0; 3])))
            .collect(),
        net_vertices: built
            .net_pens
            .iter()
            .zip(nets)
            .filter(|(_, n)| !n.vertices.is_empty())
            .map(|(pen, n)| (pen.name.clone(), n.vertices.clone()))
            .collect(),
        u: Tracking {
            reference: reference.v_d.x,
            response: truth.nu[0],
        },
        v: Tracking {
            reference: reference.v_d.y,
            response: truth.nu[1],
        },
        w: Tracking {
            reference: reference.v_d.z,
            response: truth.nu[2],
        },
        psi: Tracking {
            reference: wrap_angle(reference.psi_d),
            response: truth.eta[3],
        },
        clearances,
        seafloor_clearance: built.seafloor.z_max(p.x, p.y).map(|z| z - p.z),
        thrusters: thrust
            .forces
            .iter()
            .zip(thrust.saturated.iter())
            .map(|(f, s)| (*f, *s))
            .collect(),
        estimates,
        planner_time_s: planner_us * 1e-6,
        bubble_count: band.map_or(0, |b| b.bubbles().len()),
    }
}
