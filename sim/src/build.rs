//! From a validated world file to the objects a run needs: the vehicle model,
//! resolved parameter presets, planner obstacles with their motions, the net
//! pen, the seafloor and the unrolled mission. Everything that can fail on
//! user input fails here, with the field it came from, before a run starts.

use std::path::Path;

use nalgebra::Vector4;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::shape::SharedShape;
use seaband_autopilot::{EkfParams, GstaParams, PiSlidingModeParams};
use seaband_planner::global::FallbackParams;
use seaband_planner::guidance::GuidanceParams;
use seaband_planner::{
    BandParams, HeightGrid, Obstacle, ObstacleKind, ObstacleMotion, Prediction, Seafloor, Vec3,
    pose_from_translation_yaw,
};
use seaband_vehicles::VehicleModel;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::motion::Motion;
use crate::net_pen::NetPen;
use crate::scenario::{
    Diagnostic, LoadedWorld, ScenarioError, SeafloorSection, Severity, ShapeSection,
};
use crate::telemetry::{SeafloorGeometry, ShapeGeometry};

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
    /// Net pen.
    pub net_pen: Option<NetPen>,
    /// Seafloor for the planner.
    pub seafloor: Seafloor,
    /// Seafloor for the recording.
    pub seafloor_geometry: Option<SeafloorGeometry>,
    /// Mission waypoints, laps unrolled and the return leg appended (m, NED).
    pub mission: Vec<[f64; 3]>,
    /// Acceptance radius (m).
    pub acceptance_radius: f64,
    /// Warnings found while building (e.g. a mesh that cannot be inflated).
    pub warnings: Vec<Diagnostic>,
    /// Faults injected during the run, in time order (issue 16; thruster indices
    /// checked against the vehicle).
    pub faults: Vec<crate::scenario::FaultEntry>,
    /// `[controller] fault_tolerant_allocation` (default `true`).
    pub fault_tolerant_allocation: bool,
}

/// Builds every part of `world`; errors name the field they come from.
pub fn build(world: &LoadedWorld) -> Result<BuiltWorld, ScenarioError> {
    let mut errors = Vec::new();
    let f = &world.file;
    let err = |field: &str, msg: String, help: &str| -> Diagnostic {
        world.diagnostic(
            Severity::Error,
            field,
            msg,
            (!help.is_empty()).then(|| help.to_string()),
        )
    };

    // Vehicle.
    let mut world_warnings: Vec<Diagnostic> = Vec::new();
    let vehicle = match load_vehicle(&f.vehicle.model, &world.base_dir) {
        Ok(file) => {
            let mut v = file.model;
            for w in &file.warnings {
                world_warnings.push(world.diagnostic(
                    Severity::Warning,
                    "vehicle.model",
                    w.clone(),
                    None,
                ));
            }
            if let Some(c) = file.default_current_ned_m_s {
                world_warnings.push(world.diagnostic(
                    Severity::Warning,
                    "vehicle.model",
                    format!(
                        "the vehicle file sets a default current of [{:.3}, {:.3}, {:.3}] m/s (NED); seaband does not apply it",
                        c[0], c[1], c[2]
                    ),
                    Some("a world's current is set in [environment] current (see worlds/README.md)".into()),
                ));
            }
            if let Some(r) = f.vehicle.thruster_rate_limit_n_per_s {
                for t in &mut v.thrusters {
                    t.rate_limit_n_per_s = Some(r);
                }
            }
            Some(v)
        }
        Err(e) => {
            errors.push(err(
                "vehicle.model",
                e,
                "a URDF or SDF in the gz-sim Hydrodynamics/Thruster convention, or a uuv_simulator URDF (see vehicles/README.md)",
            ));
            None
        }
    };

    // Planner and guidance presets.
    let preset_name = f.planner.preset.clone().unwrap_or_else(|| "field".into());
    let band = match band_preset(&preset_name) {
        Some(p) => match with_overrides(p, &f.planner.overrides) {
            Ok(b) => match b.validate() {
                Ok(()) => Some(b),
                Err(e) => {
                    errors.push(err(
                        "planner",
                        format!("invalid planner parameters: {e}"),
                        "",
                    ));
                    None
                }
            },
            Err(e) => {
                errors.push(err(
                    "planner",
                    e,
                    "see the fields of seaband_planner::BandParams",
                ));
                None
            }
        },
        None => {
            errors.push(err(
                "planner.preset",
                format!("unknown planner preset `{preset_name}`"),
                "one of: simulation (Sec. 5.1.1), lab (Table 1a), field (Table 2)",
            ));
            None
        }
    };
    let g_name = f
        .guidance
        .preset
        .clone()
        .unwrap_or_else(|| preset_name.clone());
    let guidance = match guidance_preset(&g_name) {
        Some(p) => match with_overrides(p, &f.guidance.overrides) {
            Ok(g) => match g.validate() {
                Ok(()) => Some(g),
                Err(e) => {
                    errors.push(err(
                        "guidance",
                        format!("invalid guidance parameters: {e}"),
                        "",
                    ));
                    None
                }
            },
            Err(e) => {
                errors.push(err(
                    "guidance",
                    e,
                    "see seaband_planner::guidance::GuidanceParams",
                ));
                None
            }
        },
        None => {
            errors.push(err(
                "guidance.preset",
                format!("unknown guidance preset `{g_name}`"),
                "one of: simulation, lab, field",
            ));
            None
        }
    };

    // Controller.
    let controller = match build_controller(world) {
        Ok(c) => Some(c),
        Err(d) => {
            errors.push(*d);
            None
        }
    };

    // Estimator.
    let estimator = match f.estimator.kind.as_deref().unwrap_or("truth") {
        "truth" => Some(EstimatorChoice::Truth),
        "ekf" => {
            if !(0.0..0.9).contains(&f.estimator.model_error) {
                errors.push(err(
                    "estimator.model_error",
                    format!("{} is outside [0, 0.9)", f.estimator.model_error),
                    "a relative perturbation, e.g. 0.1 for ±10 %",
                ));
            }
            Some(EstimatorChoice::Ekf {
                params: Box::new(EkfParams::field()),
                model_error: f.estimator.model_error,
            })
        }
        other => {
            errors.push(err(
                "estimator.kind",
                format!("unknown estimator `{other}`"),
                "one of: truth, ekf",
            ));
            None
        }
    };
    let estimator_model_error = match &estimator {
        Some(EstimatorChoice::Ekf { model_error, .. }) => *model_error,
        _ => 0.0,
    };
    let controller_model_error = f.controller.model_error.unwrap_or(estimator_model_error);
    if !(0.0..0.9).contains(&controller_model_error) {
        errors.push(err(
            "controller.model_error",
            format!("{controller_model_error} is outside [0, 0.9)"),
            "a relative perturbation of the controller's model, e.g. 0.1 for ±10 %",
        ));
    }
    let track_obstacles_by_usbl = match f.estimator.obstacles.as_deref().unwrap_or("truth") {
        "truth" => false,
        "usbl" => true,
        other => {
            errors.push(err(
                "estimator.obstacles",
                format!("unknown obstacle source `{other}`"),
                "one of: truth, usbl",
            ));
            false
        }
    };

    // Sensors.
    let sensors = match &f.sensors {
        None => crate::sensors::SensorsConfig::default(),
        Some(t) => match t.clone().try_into::<crate::sensors::SensorsConfig>() {
            Ok(c) => {
                if let Err(e) = c.validate() {
                    errors.push(err("sensors", format!("invalid sensors: {e}"), ""));
                }
                c
            }
            Err(e) => {
                errors.push(err(
                    "sensors",
                    e.message().to_string(),
                    "sections: usbl, depth, compass, dvl, gyro (see sim/README.md)",
                ));
                crate::sensors::SensorsConfig::default()
            }
        },
    };

    // Obstacles.
    let mut obstacles = Vec::new();
    for (i, o) in f.obstacles.iter().enumerate() {
        let field = format!("obstacles[{i}].shape");
        match build_shape(&o.shape, &world.base_dir) {
            Ok((shape, geometry, footprint_m)) => {
                let yaw = o.yaw_deg.to_radians();
                let obstacle = Obstacle {
                    shape,
                    pose: pose_from_translation_yaw(v3(o.position), yaw),
                    velocity: Vec3::zeros(),
                    kind: ObstacleKind::Solid,
                };
                if let Err(e) = obstacle.validate() {
                    errors.push(err(
                        &field,
                        format!("invalid obstacle `{}`: {e}", o.name),
                        "",
                    ));
                }
                let inflate = f.vehicle.clearance_radius_m;
                let planner_obstacle = match inflated(&o.shape, inflate) {
                    Some(shape) => Obstacle {
                        shape,
                        ..obstacle.clone()
                    },
                    None => {
                        if inflate > 0.0 {
                            world_warnings.push(world.diagnostic(
                                Severity::Warning,
                                &field,
                                format!(
                                    "mesh `{}` cannot be inflated by clearance_radius_m; the planner sees it as written",
                                    o.name
                                ),
                                None,
                            ));
                        }
                        obstacle.clone()
                    }
                };
                obstacles.push(BuiltObstacle {
                    name: o.name.clone(),
                    obstacle,
                    planner_obstacle,
                    motion: Motion::new(o.position, yaw, o.motion.as_ref()),
                    tracked: o.tracked,
                    avoid: o.avoid,
                    footprint_m,
                    geometry,
                });
            }
            Err(e) => errors.push(err(&field, e, "")),
        }
    }

    let net_pen = f.net_pen.as_ref().map(|n| {
        NetPen::new(
            n.center,
            n.diameter_m,
            n.wall_depth_m,
            n.cone_tip_depth_m,
            n.segments.unwrap_or(48),
            n.rings.unwrap_or(8),
            n.deflection_m_per_m2s2.unwrap_or(50.0),
            n.deforming.unwrap_or(true),
        )
    });

    let (seafloor, seafloor_geometry) = match &f.environment.seafloor {
        None => (Seafloor::None, None),
        Some(s) => match build_seafloor(s) {
            Ok(x) => x,
            Err(e) => {
                errors.push(err("environment.seafloor", e, ""));
                (Seafloor::None, None)
            }
        },
    };

    // Mission.
    let laps = f.mission.laps.unwrap_or(1);
    let mut mission = Vec::new();
    for _ in 0..laps {
        mission.extend(f.mission.waypoints.iter().copied());
    }
    if f.mission.return_to_start {
        mission.push(f.vehicle.start);
    }
    let acceptance_radius = f
        .mission
        .acceptance_radius_m
        .or_else(|| band.as_ref().map(|b| b.acceptance_radius))
        .unwrap_or(1.0);

    // Faults: thruster indices and stuck forces against the vehicle's thrusters.
    if let Some(v) = &vehicle {
        for (i, entry) in f.faults.iter().enumerate() {
            let Some(j) = entry.fault.thruster() else {
                continue;
            };
            let n = v.thrusters.len();
            let Some(t) = v.thrusters.get(j) else {
                errors.push(err(
                    &format!("faults[{i}].thruster"),
                    format!("thruster index {j} is out of range: this vehicle has {n} thrusters"),
                    &format!(
                        "an index 0..{} in the vehicle file's thruster order (`seaband vehicle show` lists them)",
                        n.saturating_sub(1)
                    ),
                ));
                continue;
            };
            if let crate::scenario::Fault::ThrusterStuck { force_n, .. } = entry.fault
                && !(t.f_min..=t.f_max).contains(&force_n)
            {
                errors.push(err(
                    &format!("faults[{i}].force_n"),
                    format!(
                        "{force_n} N is outside thruster {j}'s limits [{}, {}] N",
                        t.f_min, t.f_max
                    ),
                    "a stuck thruster produces a force it could produce when healthy",
                ));
            }
        }
    }
    let mut faults = f.faults.clone();
    faults.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));

    if !errors.is_empty() {
        return Err(ScenarioError::Invalid(errors));
    }
    // All `Option`s are `Some` when no error was recorded.
    let (Some(vehicle), Some(mut band), Some(guidance), Some(controller), Some(estimator)) =
        (vehicle, band, guidance, controller, estimator)
    else {
        return Err(ScenarioError::Invalid(vec![err(
            "world",
            "internal: incomplete build".into(),
            "",
        )]));
    };
    band.acceptance_radius = acceptance_radius;
    // Issue 12: the band's obstacle motion. Velocities are known when the obstacles' true
    // states are fed to the planner (not through the USBL tracker, which gives positions).
    let velocities_known =
        !track_obstacles_by_usbl && obstacles.iter().any(|o| !o.motion.is_static());
    band.obstacle_motion = match f.planner.obstacle_motion.as_deref() {
        Some("static") => ObstacleMotion::Static,
        Some("predict") => ObstacleMotion::Predict(Prediction::from_guidance(&guidance)),
        None if velocities_known => ObstacleMotion::Predict(Prediction::from_guidance(&guidance)),
        None => ObstacleMotion::Static,
        Some(other) => {
            return Err(ScenarioError::Invalid(vec![err(
                "planner.obstacle_motion",
                format!("unknown obstacle motion `{other}`"),
                "one of: static (the paper's band), predict (the velocity-aware band of issue 12)",
            )]));
        }
    };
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
        guidance,
        controller,
        estimator,
        controller_model_error,
        sensors,
        track_obstacles_by_usbl,
        obstacles,
        net_pen,
        seafloor,
        seafloor_geometry,
        mission,
        acceptance_radius,
        warnings: world_warnings,
        faults,
        fault_tolerant_allocation: f.controller.fault_tolerant_allocation.unwrap_or(true),
    })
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

/// The shape grown by `radius` (m) in every direction (a Minkowski sum with a ball),
/// for the primitives where parry has it exactly; `None` for meshes.
fn inflated(s: &ShapeSection, radius: f64) -> Option<SharedShape> {
    if radius <= 0.0 {
        return None;
    }
    Some(match s {
        ShapeSection::Ball { radius: r } => SharedShape::ball(r + radius),
        ShapeSection::Capsule { a, b, radius: r } => {
            SharedShape::capsule(pv(*a), pv(*b), r + radius)
        }
        ShapeSection::Cuboid { size } => {
            SharedShape::round_cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0, radius)
        }
        ShapeSection::Convex { points } => {
            let pts: Vec<PVec> = points.iter().map(|p| pv(*p)).collect();
            SharedShape::round_convex_hull(&pts, radius)?
        }
        ShapeSection::Mesh { .. } => return None,
    })
}

fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

fn pv(p: [f64; 3]) -> PVec {
    PVec::new(p[0], p[1], p[2])
}

/// A vehicle as read from a world's `vehicle.model`: the model plus what its file said
/// besides (see [`seaband_vehicles::LoadedVehicle`]).
#[derive(Debug, Clone)]
pub struct VehicleFile {
    /// The 4-DOF model.
    pub model: VehicleModel,
    /// `"built-in"`, `"URDF"` or `"SDF 1.x"`, and whose hydrodynamics plugin.
    pub format: String,
    /// gz-sim's `<default_current>` in NED (m/s). The simulator does not apply it: a
    /// world's current is its `[environment]`'s (the build warns when a file has one).
    pub default_current_ned_m_s: Option<[f64; 3]>,
    /// What the loader dropped, ignored or assumed, one line each.
    pub warnings: Vec<String>,
}

/// Loads a built-in vehicle (`argus_mini`, `bluerov2`) or a vehicle file (URDF, gz SDF,
/// uuv_simulator URDF) relative to `base_dir`.
pub fn load_vehicle(model: &str, base_dir: &Path) -> Result<VehicleFile, String> {
    let builtin = |model| VehicleFile {
        model,
        format: "built-in".into(),
        default_current_ned_m_s: None,
        warnings: Vec::new(),
    };
    match model {
        "argus_mini" => Ok(builtin(seaband_vehicles::builtin::argus_mini())),
        "bluerov2" => Ok(builtin(seaband_vehicles::builtin::bluerov2())),
        path => {
            let v =
                seaband_vehicles::load_vehicle(base_dir.join(path)).map_err(|e| e.to_string())?;
            let format = match &v.format {
                seaband_vehicles::VehicleFormat::Urdf => "URDF".to_string(),
                seaband_vehicles::VehicleFormat::Sdf { version } => format!("SDF {version}"),
            };
            Ok(VehicleFile {
                model: v.model,
                format: format!("{format}, {:?} hydrodynamics", v.hydrodynamics),
                default_current_ned_m_s: v.default_current_ned_m_s.map(|c| [c.x, c.y, c.z]),
                warnings: v.warnings.iter().map(ToString::to_string).collect(),
            })
        }
    }
}

fn band_preset(name: &str) -> Option<BandParams> {
    match name {
        "simulation" => Some(BandParams::simulation()),
        "lab" => Some(BandParams::lab()),
        "field" => Some(BandParams::field()),
        _ => None,
    }
}

fn guidance_preset(name: &str) -> Option<GuidanceParams> {
    match name {
        "simulation" => Some(GuidanceParams::simulation()),
        "lab" => Some(GuidanceParams::lab()),
        "field" => Some(GuidanceParams::field()),
        _ => None,
    }
}

/// `preset` with the fields of `overrides` replaced; unknown fields are errors.
pub fn with_overrides<T: Serialize + DeserializeOwned>(
    preset: T,
    overrides: &toml::Table,
) -> Result<T, String> {
    if overrides.is_empty() {
        return Ok(preset);
    }
    let mut table = toml::Table::try_from(&preset).map_err(|e| e.to_string())?;
    for (k, v) in overrides {
        table.insert(k.clone(), v.clone());
    }
    table
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())
}

fn vec4_override(
    world: &LoadedWorld,
    key: &str,
    table: &toml::Table,
) -> Result<Option<Vector4<f64>>, Box<Diagnostic>> {
    let Some(v) = table.get(key) else {
        return Ok(None);
    };
    let parsed: Option<Vec<f64>> = v.as_array().and_then(|a| {
        a.iter()
            .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
            .collect()
    });
    match parsed {
        Some(x) if x.len() == 4 && x.iter().all(|g| g.is_finite() && *g > 0.0) => {
            Ok(Some(Vector4::new(x[0], x[1], x[2], x[3])))
        }
        _ => Err(Box::new(world.diagnostic(
            Severity::Error,
            &format!("controller.{key}"),
            format!("`{key}` must be four positive numbers [u, v, w, ψ]"),
            Some("e.g. k1 = [1, 1, 1, 2]".into()),
        ))),
    }
}

fn world_thruster_count(world: &LoadedWorld) -> Option<usize> {
    load_vehicle(&world.file.vehicle.model, &world.base_dir)
        .ok()
        .map(|v| v.model.thrusters.len())
}

fn build_controller(world: &LoadedWorld) -> Result<ControllerChoice, Box<Diagnostic>> {
    let c = &world.file.controller;
    let bad = |field: &str, msg: String, help: &str| {
        Box::new(world.diagnostic(Severity::Error, field, msg, Some(help.to_string())))
    };
    let kind = c.kind.as_deref().unwrap_or("gsta");
    let allowed: &[&str] = match kind {
        "gsta" => &["k1", "k2", "beta"],
        "pi-smc" | "open-loop" => &[],
        other => {
            return Err(bad(
                "controller.kind",
                format!("unknown controller `{other}`"),
                "one of: gsta (Sec. 4.2), pi-smc (Sec. 5.2.1), open-loop",
            ));
        }
    };
    if let Some(k) = c.overrides.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(bad(
            &format!("controller.{k}"),
            format!("unknown field `{k}` for controller `{kind}`"),
            &if allowed.is_empty() {
                "this controller takes no gain overrides".to_string()
            } else {
                format!("allowed: kind, preset, {}", allowed.join(", "))
            },
        ));
    }
    match kind {
        "gsta" => {
            let mut p = match c.preset.as_deref().unwrap_or("simulation") {
                "simulation" => GstaParams::simulation(),
                "field" => GstaParams::field(),
                other => {
                    return Err(bad(
                        "controller.preset",
                        format!("unknown GSTA preset `{other}`"),
                        "one of: simulation (Sec. 5.1.1), field (Sec. 6.2)",
                    ));
                }
            };
            if let Some(k) = vec4_override(world, "k1", &c.overrides)? {
                p.k1 = k;
            }
            if let Some(k) = vec4_override(world, "k2", &c.overrides)? {
                p.k2 = k;
            }
            if let Some(k) = vec4_override(world, "beta", &c.overrides)? {
                p.beta = k;
            }
            Ok(ControllerChoice::Gsta(p))
        }
        "pi-smc" => match c.preset.as_deref().unwrap_or("lab") {
            "lab" => Ok(ControllerChoice::PiSlidingMode(PiSlidingModeParams::lab())),
            other => Err(bad(
                "controller.preset",
                format!("unknown PI/sliding-mode preset `{other}`"),
                "one of: lab",
            )),
        },
        _ => {
            if !c.thruster_schedule.is_empty() {
                let m = world_thruster_count(world);
                if let Some((i, row)) = c
                    .thruster_schedule
                    .iter()
                    .enumerate()
                    .find(|(_, r)| m.is_some_and(|m| r.len() != m + 1))
                {
                    return Err(bad(
                        &format!("controller.thruster_schedule[{i}]"),
                        format!(
                            "row has {} numbers; this vehicle has {} thrusters",
                            row.len(),
                            m.unwrap_or(0)
                        ),
                        "each row is [t_s, f_1, ..., f_m]",
                    ));
                }
                if c.thruster_schedule.windows(2).any(|w| w[1][0] < w[0][0]) {
                    return Err(bad(
                        "controller.thruster_schedule",
                        "schedule times must not decrease".into(),
                        "",
                    ));
                }
                return Ok(ControllerChoice::OpenLoopThrusters(
                    c.thruster_schedule.clone(),
                ));
            }
            if c.schedule.is_empty() {
                return Err(bad(
                    "controller.schedule",
                    "an open-loop controller needs a schedule".into(),
                    "schedule = [[t_s, X, Y, Z, N], ...] or thruster_schedule = [[t_s, f_1, ...], ...]",
                ));
            }
            if c.schedule.windows(2).any(|w| w[1][0] < w[0][0]) {
                return Err(bad(
                    "controller.schedule",
                    "schedule times must not decrease".into(),
                    "",
                ));
            }
            Ok(ControllerChoice::OpenLoop(c.schedule.clone()))
        }
    }
}

/// Builds a shape: the parry shape, its geometry for the recording, and its horizontal
/// footprint radius (m).
fn build_shape(
    s: &ShapeSection,
    base_dir: &Path,
) -> Result<(SharedShape, ShapeGeometry, f64), String> {
    Ok(match s {
        ShapeSection::Ball { radius } => (
            SharedShape::ball(*radius),
            ShapeGeometry::Ball { radius: *radius },
            *radius,
        ),
        ShapeSection::Capsule { a, b, radius } => {
            // The capsule is posed at the obstacle's position; its ends stay where written.
            let shape = SharedShape::capsule(pv(*a), pv(*b), *radius);
            let half = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2))
                .sqrt()
                / 2.0;
            let horizontal = (a[0].hypot(a[1])).max(b[0].hypot(b[1]));
            let vertices = capsule_preview(*a, *b, *radius);
            (
                shape,
                if half > 0.0 {
                    vertices
                } else {
                    ShapeGeometry::Ball { radius: *radius }
                },
                horizontal + radius,
            )
        }
        ShapeSection::Cuboid { size } => {
            let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
            (
                SharedShape::cuboid(h[0], h[1], h[2]),
                ShapeGeometry::Cuboid { half_extents: h },
                h[0].hypot(h[1]),
            )
        }
        ShapeSection::Convex { points } => {
            let pts: Vec<PVec> = points.iter().map(|p| pv(*p)).collect();
            let shape = SharedShape::convex_hull(&pts)
                .ok_or_else(|| "the points do not span a volume (degenerate hull)".to_string())?;
            let (vertices, triangles) = match shape.as_convex_polyhedron() {
                Some(c) => {
                    let (v, t) = c.to_trimesh();
                    (
                        v.iter().map(|p| [p.x, p.y, p.z]).collect(),
                        t.iter().map(|t| [t[0], t[1], t[2]]).collect(),
                    )
                }
                None => (Vec::new(), Vec::new()),
            };
            let footprint = points.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
            (
                shape,
                ShapeGeometry::Mesh {
                    vertices,
                    triangles,
                },
                footprint,
            )
        }
        ShapeSection::Mesh {
            file,
            scale,
            vertices,
            triangles,
        } => {
            let (verts, tris) = match file {
                Some(f) => {
                    let text = std::fs::read_to_string(base_dir.join(f))
                        .map_err(|e| format!("cannot read mesh `{f}`: {e}"))?;
                    crate::obj::parse_obj(&text).map_err(|e| format!("mesh `{f}`: {e}"))?
                }
                None => (vertices.clone(), triangles.clone()),
            };
            let k = scale.unwrap_or(1.0);
            let verts: Vec<[f64; 3]> = verts
                .iter()
                .map(|v| [v[0] * k, v[1] * k, v[2] * k])
                .collect();
            let o = Obstacle::trimesh(verts.iter().map(|v| v3(*v)).collect(), tris.clone())
                .map_err(|e| e.to_string())?;
            let footprint = verts.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
            (
                o.shape,
                ShapeGeometry::Mesh {
                    vertices: verts,
                    triangles: tris,
                },
                footprint,
            )
        }
    })
}

/// A capsule's geometry for the recording: a 12-sided tube between its ends (the round
/// caps are left out; at rope radii they are invisible).
fn capsule_preview(a: [f64; 3], b: [f64; 3], radius: f64) -> ShapeGeometry {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let axis = [d[0] / len, d[1] / len, d[2] / len];
    // Two unit vectors orthogonal to the axis.
    let helper = if axis[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let e1 = {
        let c = cross(axis, helper);
        let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        [c[0] / n, c[1] / n, c[2] / n]
    };
    let e2 = cross(axis, e1);
    let n = 12;
    let mut vertices = Vec::new();
    for end in [a, b] {
        for j in 0..n {
            let t = core::f64::consts::TAU * j as f64 / n as f64;
            let (s, c) = t.sin_cos();
            vertices.push([
                end[0] + radius * (c * e1[0] + s * e2[0]),
                end[1] + radius * (c * e1[1] + s * e2[1]),
                end[2] + radius * (c * e1[2] + s * e2[2]),
            ]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n as u32 {
        let k = (j + 1) % n as u32;
        triangles.push([j, k, j + n as u32]);
        triangles.push([k, k + n as u32, j + n as u32]);
    }
    ShapeGeometry::Mesh {
        vertices,
        triangles,
    }
}

fn build_seafloor(s: &SeafloorSection) -> Result<(Seafloor, Option<SeafloorGeometry>), String> {
    if let (Some(d), None, None) = (s.depth_m, &s.depths_m, s.slope) {
        return Ok((
            Seafloor::Flat { depth: d },
            Some(SeafloorGeometry::Flat { depth: d }),
        ));
    }
    // Grid rows along x, columns along y.
    let (origin, cell, rows): ([f64; 2], [f64; 2], Vec<Vec<f64>>) = match (
        s.depth_m,
        &s.depths_m,
        s.slope,
        s.origin,
        s.extent,
        s.cell_m,
    ) {
        (Some(d0), None, Some(slope), Some(o), Some(e), _) => {
            // A plane is exactly a bilinear 2 × 2 grid over the extent.
            let depth = |x: f64, y: f64| d0 + slope[0] * (x - o[0]) + slope[1] * (y - o[1]);
            let (x0, x1, y0, y1) = (e[0], e[1], e[2], e[3]);
            if !(x1 > x0 && y1 > y0) {
                return Err("extent must be [x_min, x_max, y_min, y_max] with max > min".into());
            }
            (
                [x0, y0],
                [x1 - x0, y1 - y0],
                vec![
                    vec![depth(x0, y0), depth(x0, y1)],
                    vec![depth(x1, y0), depth(x1, y1)],
                ],
            )
        }
        (None, Some(rows), None, Some(o), _, Some(c)) => (o, c, rows.clone()),
        _ => return Err("incomplete seafloor".into()),
    };
    let nrows = rows.len();
    let ncols = rows.first().map_or(0, Vec::len);
    if rows.iter().flatten().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err("seafloor depths must be positive (m below the surface)".into());
    }
    // Planner grid: depths[j * nx + i] with i along x.
    let mut depths = vec![0.0; nrows * ncols];
    for (i, row) in rows.iter().enumerate() {
        for (j, d) in row.iter().enumerate() {
            depths[j * nrows + i] = *d;
        }
    }
    let grid = HeightGrid::new(
        (origin[0], origin[1]),
        (cell[0], cell[1]),
        nrows,
        ncols,
        depths,
    )
    .map_err(|e| e.to_string())?;
    Ok((
        Seafloor::Heightfield(grid),
        Some(SeafloorGeometry::Grid {
            origin,
            cell,
            nrows,
            ncols,
            depths: rows.into_iter().flatten().collect(),
        }),
    ))
}
