//! From a validated world file to the objects a run needs: the vehicle model,
//! resolved parameter presets, planner obstacles with their motions, the net
//! pen, the seafloor and the unrolled mission. Everything that can fail on
//! user input fails here, with the field it came from, before a run starts.
//!
//! | module | what |
//! |---|---|
//! | `vehicle` | the vehicle file (read once), its warnings, the faults checked against its thrusters |
//! | `presets` | band, guidance, controller, estimator and sensor presets with their overrides |
//! | `obstacles` | obstacle shapes (true and inflated, Eq. 4), recording geometry, net pens |
//! | `seafloor` | the seafloor: the planner's model and the recording's geometry |

use std::path::Path;

use seaband_autopilot::{EkfParams, GstaParams, PiSlidingModeParams};
use seaband_planner::global::FallbackParams;
use seaband_planner::guidance::GuidanceParams;
use seaband_planner::{BandParams, Obstacle, Seafloor};
use seaband_vehicles::VehicleModel;

use crate::environment::{Current, EnvironmentConfig, WavesConfig};
use crate::motion::Motion;
use crate::net_pen::NetPen;
use crate::scenario::{
    Diagnostic, EnvironmentSection, ExpectEntry, LoadedWorld, ScenarioError, Severity,
};
use crate::telemetry::ShapeGeometry;

mod obstacles;
mod presets;
mod seafloor;
mod vehicle;

pub use presets::with_overrides;
pub use vehicle::{VehicleFile, load_vehicle};

/// One obstacle, ready to run.
#[derive(Debug, Clone)]
pub struct BuiltObstacle {
    /// Name from the world file.
    pub name: String,
    /// The obstacle at t = 0 (true shape in its local frame + pose): physics and metrics.
    pub obstacle: Obstacle,
    /// The same obstacle as the planner sees it: inflated by the world's
    /// `clearance_radius_m` (configuration space, Eq. 4).
    pub planner_obstacle: Obstacle,
    /// How it moves.
    pub motion: Motion,
    /// Whether the planner sees it through the USBL tracker.
    pub tracked: bool,
    /// Whether the planner sees it at all.
    pub avoid: bool,
    /// Horizontal radius of its footprint (m), for below/above judgements.
    pub footprint_m: f64,
    /// Geometry for the recording.
    pub geometry: ShapeGeometry,
}

/// The low-level controller chosen by the world.
#[derive(Debug, Clone)]
pub enum ControllerChoice {
    /// GSTA, Sec. 4.2.
    Gsta(GstaParams),
    /// PI velocity + first-order sliding-mode heading, Sec. 5.2.1.
    PiSlidingMode(PiSlidingModeParams),
    /// A schedule of generalised forces `[t_s, X, Y, Z, N]`.
    OpenLoop(Vec<[f64; 5]>),
    /// A schedule of thruster forces `[t_s, f_1, ..., f_m]` (N).
    OpenLoopThrusters(Vec<Vec<f64>>),
}

/// How the controller and the planner see the vehicle.
#[derive(Debug, Clone)]
pub enum EstimatorChoice {
    /// True state (the paper's simulations; the lab's motion capture).
    Truth,
    /// The EKF of Sec. 4.3 on simulated sensors.
    Ekf {
        /// EKF parameters.
        params: Box<EkfParams>,
        /// Relative perturbation of its model (0 = the true model).
        model_error: f64,
    },
}

/// Everything a run needs, resolved from a world file.
#[derive(Debug, Clone)]
pub struct BuiltWorld {
    /// World name.
    pub name: String,
    /// Seed.
    pub seed: u64,
    /// Physics step (s).
    pub physics_dt: f64,
    /// GNC step (s).
    pub gnc_dt: f64,
    /// Longest simulated time (s).
    pub duration_s: f64,
    /// Time kept after the mission is done (s).
    pub settle_s: f64,
    /// The vehicle model.
    pub vehicle: VehicleModel,
    /// Start position (m, NED).
    pub start: [f64; 3],
    /// Start heading (rad).
    pub start_heading: f64,
    /// Whether the band runs (otherwise guidance steers straight at the next waypoint).
    pub planner_enabled: bool,
    /// Band parameters.
    pub band: BandParams,
    /// The global fallback (`[planner] fallback`; `enabled = false` keeps the paper's band
    /// alone, with the stuck detector still reporting).
    pub fallback: FallbackParams,
    /// Whether the band starts from the cold start of issue 13 §3 (`[planner] cold_start`;
    /// used only with the fallback enabled, see `seaband_gnc::Pilot::set_mission_cold`).
    pub cold_start: bool,
    /// Guidance parameters.
    pub guidance: GuidanceParams,
    /// Controller.
    pub controller: ControllerChoice,
    /// Estimator.
    pub estimator: EstimatorChoice,
    /// Relative error of the controller's nominal model (`[controller] model_error`;
    /// default the estimator's, see [`crate::gnc::nominal_model`]).
    pub controller_model_error: f64,
    /// Simulated sensors (used by the EKF).
    pub sensors: crate::sensors::SensorsConfig,
    /// Whether obstacles are seen through USBL tracking.
    pub track_obstacles_by_usbl: bool,
    /// Obstacles.
    pub obstacles: Vec<BuiltObstacle>,
    /// Net pens (`[net_pen]` or `[[net_pens]]`), in file order, each with its name
    /// ([`NetPen::name`]).
    pub net_pens: Vec<NetPen>,
    /// The seafloor: the planner's `z_max(x, y)` (Eq. 3), the physics' collider and the
    /// recording's geometry ([`crate::telemetry::SeafloorGeometry::of`]) alike.
    pub seafloor: Seafloor,
    /// Mission waypoints, laps unrolled and the return leg appended (m, NED).
    pub mission: Vec<[f64; 3]>,
    /// Acceptance radius (m).
    pub acceptance_radius: f64,
    /// The vehicle's clearance radius (m): how much the planner's obstacles are grown
    /// (`vehicle.clearance_radius_m`).
    pub clearance_radius: f64,
    /// Warnings found while building (e.g. a mesh that cannot be inflated).
    pub warnings: Vec<Diagnostic>,
    /// Faults injected during the run, in time order (issue 16; thruster indices
    /// checked against the vehicle).
    pub faults: Vec<crate::scenario::FaultEntry>,
    /// `[controller] fault_tolerant_allocation` (default `true`).
    pub fault_tolerant_allocation: bool,
    /// The water: `[environment]` current and waves (the waves' seed is the world's; a
    /// run with another seed redraws them with its own).
    pub environment: EnvironmentConfig,
    /// `[[expect]]`: what must hold at the end of the run.
    pub expectations: Vec<ExpectEntry>,
}

/// What building found: errors (the world cannot run) and warnings, in the order found.
struct Findings<'w> {
    world: &'w LoadedWorld,
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
}

impl Findings<'_> {
    /// An error at `field` (`help` empty for none).
    fn error(&mut self, field: &str, message: String, help: &str) {
        let d = self.diagnostic(field, message, help);
        self.errors.push(d);
    }

    /// The error diagnostic at `field`, not recorded.
    fn diagnostic(&self, field: &str, message: String, help: &str) -> Diagnostic {
        self.world.diagnostic(
            Severity::Error,
            field,
            message,
            (!help.is_empty()).then(|| help.to_string()),
        )
    }

    /// A warning at `field`.
    fn warning(&mut self, field: &str, message: String, help: Option<String>) {
        let d = self
            .world
            .diagnostic(Severity::Warning, field, message, help);
        self.warnings.push(d);
    }
}

/// Builds every part of `world`; errors name the field they come from.
pub fn build(world: &LoadedWorld) -> Result<BuiltWorld, ScenarioError> {
    let f = &world.file;
    let mut found = Findings {
        world,
        errors: Vec::new(),
        warnings: Vec::new(),
    };
    let vehicle = vehicle::vehicle(&mut found);
    let preset_name = f.planner.preset.clone().unwrap_or_else(|| "field".into());
    let band = presets::band(&mut found, &preset_name);
    let guidance = presets::guidance(&mut found, &preset_name);
    let controller = match presets::controller(world, vehicle.as_ref().map(|v| v.thrusters.len())) {
        Ok(c) => Some(c),
        Err(d) => {
            found.errors.push(*d);
            None
        }
    };
    let estimator = presets::estimator(&mut found);
    let estimator_model_error = match &estimator {
        Some(EstimatorChoice::Ekf { model_error, .. }) => *model_error,
        _ => 0.0,
    };
    let controller_model_error = f.controller.model_error.unwrap_or(estimator_model_error);
    if !(0.0..0.9).contains(&controller_model_error) {
        found.error(
            "controller.model_error",
            format!("{controller_model_error} is outside [0, 0.9)"),
            "a relative perturbation of the controller's model, e.g. 0.1 for ±10 %",
        );
    }
    let track_obstacles_by_usbl = presets::obstacle_source(&mut found);
    let sensors = presets::sensors(&mut found);
    let obstacles = obstacles::obstacles(&mut found);
    let net_pens = obstacles::net_pens(f);
    let seafloor = match &f.environment.seafloor {
        None => Seafloor::None,
        Some(s) => seafloor::seafloor(s).unwrap_or_else(|e| {
            found.error("environment.seafloor", e, "");
            Seafloor::None
        }),
    };
    let mission = mission(world);
    let acceptance_radius = f
        .mission
        .acceptance_radius_m
        .or_else(|| band.as_ref().map(|b| b.acceptance_radius))
        .unwrap_or(1.0);
    if let Some(v) = &vehicle {
        vehicle::check_faults(&mut found, v);
    }
    let mut faults = f.faults.clone();
    faults.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));

    if !found.errors.is_empty() {
        return Err(ScenarioError::Invalid(found.errors));
    }
    // All `Option`s are `Some` when no error was recorded.
    let (Some(vehicle), Some(mut band), Some(guidance), Some(controller), Some(estimator)) =
        (vehicle, band, guidance, controller, estimator)
    else {
        return Err(ScenarioError::Invalid(vec![found.diagnostic(
            "world",
            "internal: incomplete build".into(),
            "",
        )]));
    };
    band.acceptance_radius = acceptance_radius;
    band.obstacle_motion =
        presets::obstacle_motion(&found, &guidance, track_obstacles_by_usbl, &obstacles)?;
    Ok(BuiltWorld {
        name: world.name(),
        seed: f.world.seed,
        physics_dt: 1.0 / f.world.physics_rate_hz,
        gnc_dt: 1.0 / f.world.gnc_rate_hz,
        duration_s: f.world.duration_s,
        settle_s: f.world.settle_s,
        vehicle,
        start: f.vehicle.start,
        start_heading: f.vehicle.heading_deg.to_radians(),
        planner_enabled: f.planner.enabled.unwrap_or(true),
        band,
        fallback: FallbackParams {
            enabled: f.planner.fallback.unwrap_or(true),
            ..FallbackParams::default()
        },
        cold_start: f
            .planner
            .cold_start
            .unwrap_or(crate::scenario::COLD_START_DEFAULT),
        guidance,
        controller,
        estimator,
        controller_model_error,
        sensors,
        track_obstacles_by_usbl,
        obstacles,
        net_pens,
        seafloor,
        mission,
        acceptance_radius,
        clearance_radius: f.vehicle.clearance_radius_m,
        warnings: found.warnings,
        faults,
        fault_tolerant_allocation: f.controller.fault_tolerant_allocation.unwrap_or(true),
        environment: environment_of(&f.environment, f.world.seed),
        expectations: f.expect.clone(),
    })
}

/// The mission's waypoints: laps unrolled, the return leg appended.
fn mission(world: &LoadedWorld) -> Vec<[f64; 3]> {
    let f = &world.file;
    let laps = f.mission.laps.unwrap_or(1);
    let mut mission = Vec::new();
    for _ in 0..laps {
        mission.extend(f.mission.waypoints.iter().copied());
    }
    if f.mission.return_to_start {
        mission.push(f.vehicle.start);
    }
    mission
}

/// The world's current and waves as the configuration of the physics' environment
/// (waves drawn with `seed`).
fn environment_of(env: &EnvironmentSection, seed: u64) -> EnvironmentConfig {
    let mut cfg = EnvironmentConfig::default();
    if let Some(c) = &env.current {
        cfg.current = Current {
            speed_m_s: c.speed_m_s,
            direction_rad: c.direction_deg.to_radians(),
            ..Current::default()
        };
    }
    if let Some(w) = &env.waves {
        let mut wc = WavesConfig {
            hs_m: w.hs_m,
            tp_s: w.tp_s,
            direction_rad: w.direction_deg.to_radians(),
            seed,
            ..WavesConfig::default()
        };
        if let Some(g) = w.gamma {
            wc.gamma = g;
        }
        if let Some(n) = w.components {
            wc.components = n;
        }
        cfg.waves = Some(wc);
    }
    cfg
}

/// Reads, validates and builds the world file at `path` in one go.
pub fn load(path: &Path) -> Result<(LoadedWorld, BuiltWorld), ScenarioError> {
    let world = crate::scenario::load_world(path)?;
    let built = build(&world)?;
    Ok((world, built))
}

/// Builds without keeping the result: what `seaband validate` checks beyond the format.
pub fn check(world: &LoadedWorld) -> Result<(), ScenarioError> {
    build(world).map(|_| ())
}
