//! The world file format (TOML), as serde types.
//!
//! Every table rejects unknown fields; every value is checked by
//! [`super::validate`] before anything runs. Positions are world NED (m,
//! `z` = depth, positive down); angles in files are degrees where the field
//! name says `_deg`.

use serde::{Deserialize, Serialize};

/// A 3-vector in a file (m or m/s, world NED).
pub type Vec3File = [f64; 3];

/// The whole world file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    /// Name, description and run settings.
    pub world: WorldSection,
    /// The vehicle.
    pub vehicle: VehicleSection,
    /// The elastic band (preset + overrides of `seaband_planner::BandParams`).
    #[serde(default)]
    pub planner: PlannerSection,
    /// The guidance law (preset + overrides of `seaband_planner::guidance::GuidanceParams`).
    #[serde(default)]
    pub guidance: PresetSection,
    /// The low-level controller.
    #[serde(default)]
    pub controller: ControllerSection,
    /// The navigation: truth or EKF.
    #[serde(default)]
    pub estimator: EstimatorSection,
    /// Simulated sensors (used by the EKF).
    #[serde(default)]
    pub sensors: Option<toml::Table>,
    /// Current, waves, seafloor.
    #[serde(default)]
    pub environment: EnvironmentSection,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSection>,
    /// The net pen, if any (`[net_pen]`, one pen named `net`).
    #[serde(default)]
    pub net_pen: Option<NetPenSection>,
    /// Several net pens (`[[net_pens]]`); not together with `[net_pen]`. See
    /// [`WorldFile::net_pens`] for their names.
    #[serde(default)]
    pub net_pens: Vec<NetPenSection>,
    /// Waypoints and how to visit them.
    pub mission: MissionSection,
    /// What must hold at the end of the run.
    #[serde(default)]
    pub expect: Vec<ExpectEntry>,
    /// Faults injected during the run (issue 16), each from its `t_s` on.
    #[serde(default)]
    pub faults: Vec<FaultEntry>,
}

impl WorldFile {
    /// Every net pen with its name and the field path of its table (`net_pen` or
    /// `net_pens[i]`), in file order: `[net_pen]` (if any) first, then `[[net_pens]]`.
    /// An unnamed pen is `net` if it is the first, else `net<k>` with `k` its 1-based
    /// position (`net2`, `net3`, …). A file with both tables is rejected by the checks.
    pub fn net_pens(&self) -> Vec<(String, String, &NetPenSection)> {
        self.net_pen
            .iter()
            .map(|n| ("net_pen".to_string(), n))
            .chain(
                self.net_pens
                    .iter()
                    .enumerate()
                    .map(|(i, n)| (format!("net_pens[{i}]"), n)),
            )
            .enumerate()
            .map(|(k, (field, n))| {
                let name = n.name.clone().unwrap_or_else(|| match k {
                    0 => "net".to_string(),
                    _ => format!("net{}", k + 1),
                });
                (name, field, n)
            })
            .collect()
    }
}

/// `[world]`: name and run settings.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// Short name (defaults to the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// One paragraph: what this world is and which paper case it reproduces.
    #[serde(default)]
    pub description: String,
    /// Seed of every random draw (waves, sensor noise, dropouts). Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Longest simulated time (s); the run stops earlier when the mission is done.
    pub duration_s: f64,
    /// Physics rate (Hz). Default 100.
    #[serde(default = "default_physics_rate")]
    pub physics_rate_hz: f64,
    /// GNC rate (Hz): 10 in the field trials, 30 in the paper's simulations. Default 10.
    #[serde(default = "default_gnc_rate")]
    pub gnc_rate_hz: f64,
    /// Simulated time to keep running after the last waypoint (s). Default 2.
    #[serde(default = "default_settle")]
    pub settle_s: f64,
}

fn default_seed() -> u64 {
    1
}
fn default_physics_rate() -> f64 {
    100.0
}
fn default_gnc_rate() -> f64 {
    10.0
}
fn default_settle() -> f64 {
    2.0
}

/// `[vehicle]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// Vehicle file (URDF, gz SDF or uuv_simulator URDF, recognised by content), relative
    /// to the world file, or a built-in name (`argus_mini`, `bluerov2`). The key is `model`;
    /// `urdf` is accepted as its alias (the name used before SDF files were read).
    #[serde(alias = "urdf")]
    pub model: String,
    /// Start position (m, NED).
    pub start: Vec3File,
    /// Start heading (deg, from north, clockwise). Default 0.
    #[serde(default)]
    pub heading_deg: f64,
    /// Thruster rate limit override (N/s) for every thruster; e.g. 1.5 for the literal
    /// reading of App. A.
    #[serde(default)]
    pub thruster_rate_limit_n_per_s: Option<f64>,
    /// Radius (m) by which the planner inflates every obstacle: the configuration-space
    /// obstacle of Eq. (4), where the vehicle's volume is folded into the obstacles so the
    /// band can treat the vehicle as a point. Default 0: obstacles as written (the paper's
    /// obstacle radii already include a margin). Typically the vehicle's bounding radius.
    #[serde(default)]
    pub clearance_radius_m: f64,
}

/// `[planner]`: `preset` plus any `BandParams` field to override, or `enabled = false`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
pub struct PlannerSection {
    /// `simulation` (Sec. 5.1.1), `lab` (Table 1a) or `field` (Table 2). Default `field`.
    #[serde(default)]
    pub preset: Option<String>,
    /// `false` turns the band off: the guidance then steers straight at the next
    /// waypoint (for open-loop and avoidance-disabled runs). Default `true`.
    #[serde(default)]
    pub enabled: Option<bool>,
    /// The global fallback of issue 13: stuck detection, a global search on the same
    /// geometry, and a reseed of the band along the path it finds. `false` keeps the
    /// paper's band alone (the stuck detector still reports). Default `true`.
    #[serde(default)]
    pub fallback: Option<bool>,
    /// Issue 12: `"static"` (the paper's band: obstacles where they are now) or `"predict"`
    /// (the velocity-aware band: each bubble sees the volume the obstacles sweep at their
    /// velocity over its arrival-time window, timed by the guidance law's speed law and
    /// `U_min`/`U_max`). Default `predict` when an obstacle moves and its velocity is known
    /// (true obstacle states; the USBL tracker gives none), else `static`.
    #[serde(default)]
    pub obstacle_motion: Option<String>,
    /// Start the band from the cold start of issue 13 §3 (a global path per leg, with
    /// bubbles along it) instead of the straight line; only with the fallback on. See
    /// `seaband_gnc::Pilot::set_mission_cold`. Default [`COLD_START_DEFAULT`].
    #[serde(default)]
    pub cold_start: Option<bool>,
    /// Field overrides of the preset.
    #[serde(flatten)]
    pub overrides: toml::Table,
}

/// `[planner] cold_start` when the file does not say: off. Turned on in every shipped
/// world it made one fail (`fault-thruster-dead`) and three slower, against three faster
/// (ARCHITECTURE.md, "Pilot API").
pub const COLD_START_DEFAULT: bool = false;

/// A section made of a `preset` name plus overrides of its fields.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
pub struct PresetSection {
    /// Preset name.
    #[serde(default)]
    pub preset: Option<String>,
    /// Field overrides of the preset.
    #[serde(flatten)]
    pub overrides: toml::Table,
}

/// `[controller]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
pub struct ControllerSection {
    /// `gsta` (Sec. 4.2, default), `pi-smc` (Sec. 5.2.1) or `open-loop`.
    #[serde(default)]
    pub kind: Option<String>,
    /// Gain preset: `simulation` or `field` for GSTA, `lab` for PI/SMC.
    #[serde(default)]
    pub preset: Option<String>,
    /// Open-loop schedule of generalised forces: `[[t_s, X, Y, Z, N], ...]`, held from
    /// each time on (allocated to the thrusters, saturated and rate-limited).
    #[serde(default)]
    pub schedule: Vec<[f64; 5]>,
    /// Open-loop schedule of thruster forces instead: `[[t_s, f_1, ..., f_m], ...]` (N),
    /// one force per thruster in URDF order, held from each time on.
    #[serde(default)]
    pub thruster_schedule: Vec<Vec<f64>>,
    /// Relative error of the controller's nominal model `M̂, D̂, Ĉ, ĝ` (0.1 = ±10 %, the
    /// same perturbation as the estimator's `model_error`; issue 10 §1.7): a controller
    /// never knows the true plant. Default: the estimator's `model_error` when
    /// `[estimator] kind = "ekf"`, else 0 (the exact model).
    #[serde(default)]
    pub model_error: Option<f64>,
    /// Re-allocate over the working thrusters once the allocator knows of a thruster
    /// fault (`seaband_autopilot::ThrustAllocator`, issue 16). Default `true`; `false`
    /// keeps App. A's pseudo-inverse over all thrusters, unaware of faults.
    #[serde(default)]
    pub fault_tolerant_allocation: Option<bool>,
    /// Gain overrides.
    #[serde(flatten)]
    pub overrides: toml::Table,
}

/// `[estimator]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSection {
    /// `truth` (the paper's simulations, default) or `ekf` (the field trials).
    #[serde(default)]
    pub kind: Option<String>,
    /// Relative perturbation of the EKF's model parameters (0.1 = ±10 %). Default 0.
    #[serde(default)]
    pub model_error: f64,
    /// How the planner sees obstacles: `truth` (default) or `usbl` (zero-order-hold
    /// USBL tracking as in Sec. 6.2.3; only obstacles with `tracked = true`).
    #[serde(default)]
    pub obstacles: Option<String>,
}

/// `[environment]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSection {
    /// Ocean current.
    #[serde(default)]
    pub current: Option<CurrentSection>,
    /// JONSWAP waves.
    #[serde(default)]
    pub waves: Option<WavesSection>,
    /// Seafloor.
    #[serde(default)]
    pub seafloor: Option<SeafloorSection>,
}

/// `[environment.current]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentSection {
    /// Speed (m/s).
    pub speed_m_s: f64,
    /// Direction the water flows towards (deg, from north, clockwise).
    pub direction_deg: f64,
}

/// `[environment.waves]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WavesSection {
    /// Significant wave height `H_s` (m).
    pub hs_m: f64,
    /// Peak period `T_p` (s).
    pub tp_s: f64,
    /// Direction the waves travel towards (deg, from north, clockwise).
    pub direction_deg: f64,
    /// JONSWAP peak-enhancement factor γ. Default 3.3.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Number of harmonic components. Default set by the wave model.
    #[serde(default)]
    pub components: Option<usize>,
}

/// `[environment.seafloor]`: `depth_m` for a flat floor, or a grid.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SeafloorSection {
    /// Flat depth (m).
    #[serde(default)]
    pub depth_m: Option<f64>,
    /// Grid origin `[x0, y0]` (m).
    #[serde(default)]
    pub origin: Option<[f64; 2]>,
    /// Grid cell `[dx, dy]` (m).
    #[serde(default)]
    pub cell_m: Option<[f64; 2]>,
    /// Grid depths, rows along x (m).
    #[serde(default)]
    pub depths_m: Option<Vec<Vec<f64>>>,
    /// A plane instead of a grid: depth at `origin` plus slope along x and y (m/m).
    #[serde(default)]
    pub slope: Option<[f64; 2]>,
    /// Extent of a sloping floor `[x_min, x_max, y_min, y_max]` (m).
    #[serde(default)]
    pub extent: Option<[f64; 4]>,
}

/// `[[obstacles]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSection {
    /// Unique name (used in expectations and the recording).
    pub name: String,
    /// Geometry.
    pub shape: ShapeSection,
    /// Position of the shape's origin at t = 0 (m, NED).
    pub position: Vec3File,
    /// Yaw of the shape (deg). Default 0.
    #[serde(default)]
    pub yaw_deg: f64,
    /// How it moves. Default static.
    #[serde(default)]
    pub motion: Option<MotionSection>,
    /// Whether the planner sees it through a USBL tracker (when `[estimator] obstacles = "usbl"`).
    #[serde(default)]
    pub tracked: bool,
    /// Whether the planner sees it at all. Default `true` (set `false` to break a world on purpose).
    #[serde(default = "default_true")]
    pub avoid: bool,
}

fn default_true() -> bool {
    true
}

/// Obstacle geometry: `shape = { kind = "ball", radius = 1.0 }`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", deny_unknown_fields, rename_all = "snake_case")]
pub enum ShapeSection {
    /// A sphere.
    Ball {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule (rope, pipe) between two points relative to `position`.
    Capsule {
        /// First end (m, relative).
        a: Vec3File,
        /// Second end (m, relative).
        b: Vec3File,
        /// Radius (m).
        radius: f64,
    },
    /// A box.
    Cuboid {
        /// Full size along x, y, z (m).
        size: Vec3File,
    },
    /// The convex hull of points (m, relative).
    Convex {
        /// Points.
        points: Vec<Vec3File>,
    },
    /// A triangle mesh, inline or from an OBJ file relative to the world file.
    Mesh {
        /// OBJ file.
        #[serde(default)]
        file: Option<String>,
        /// Scale applied to the file's vertices. Default 1.
        #[serde(default)]
        scale: Option<f64>,
        /// Inline vertices (m, relative).
        #[serde(default)]
        vertices: Vec<Vec3File>,
        /// Inline triangles.
        #[serde(default)]
        triangles: Vec<[u32; 3]>,
    },
}

/// How an obstacle moves: `motion = { kind = "keyframes", keys = [[0, 1, 2, 3]] }`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", deny_unknown_fields, rename_all = "snake_case")]
pub enum MotionSection {
    /// Does not move.
    Static {},
    /// Constant velocity (m/s, NED).
    ConstantVelocity {
        /// Velocity.
        velocity: Vec3File,
    },
    /// Along waypoints at a speed, optionally looping.
    Path {
        /// Points to visit after the start position (m, NED).
        points: Vec<Vec3File>,
        /// Speed (m/s).
        speed_m_s: f64,
        /// Go back to the start and repeat. Default false.
        #[serde(default)]
        looped: bool,
        /// Wait before moving (s). Default 0.
        #[serde(default)]
        start_s: f64,
    },
    /// Scripted keyframes `[t_s, x, y, z]`, linearly interpolated, held after the last.
    Keyframes {
        /// Keyframes.
        keys: Vec<[f64; 4]>,
    },
    /// A 3-DOF surface vessel steering to a goal (line-of-sight heading, first-order speed).
    Vessel {
        /// Goal position (m, NED; z ignored).
        goal: Vec3File,
        /// Points to pass on the way (m, NED; z ignored). Default none.
        #[serde(default)]
        via: Vec<Vec3File>,
        /// Cruise speed (m/s).
        speed_m_s: f64,
        /// Largest turn rate (deg/s). Default 3.
        #[serde(default)]
        max_turn_rate_deg_s: Option<f64>,
        /// Distance at which it starts slowing down (m). Default 10.
        #[serde(default)]
        slowdown_m: Option<f64>,
        /// Wait before moving (s). Default 0.
        #[serde(default)]
        start_s: f64,
    },
}

/// `[net_pen]` or one of `[[net_pens]]`: a flexible cylinder with a conic bottom
/// (Sec. 5.1.1).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NetPenSection {
    /// Name in expectations, metrics and recordings. Default `net` for `[net_pen]` and
    /// the first of `[[net_pens]]`, then `net2`, `net3`, … by position.
    #[serde(default)]
    pub name: Option<String>,
    /// Centre of the pen at the surface `[x, y]` (m).
    pub center: [f64; 2],
    /// Diameter (m). The paper's pen is 50 m.
    pub diameter_m: f64,
    /// Depth of the cylindrical wall (m).
    pub wall_depth_m: f64,
    /// Depth of the cone's tip (m), below the wall.
    pub cone_tip_depth_m: f64,
    /// Panels around. Default 48.
    #[serde(default)]
    pub segments: Option<usize>,
    /// Rings down the wall. Default 8.
    #[serde(default)]
    pub rings: Option<usize>,
    /// Deflection of the net per (m/s)² of current at the bottom (m). Default 8.
    #[serde(default)]
    pub deflection_m_per_m2s2: Option<f64>,
    /// Whether the net deforms with current and waves. Default true.
    #[serde(default)]
    pub deforming: Option<bool>,
}

/// `[mission]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSection {
    /// Waypoints (m, NED), in order.
    pub waypoints: Vec<Vec3File>,
    /// Acceptance radius (m); default from the planner preset.
    #[serde(default)]
    pub acceptance_radius_m: Option<f64>,
    /// Number of laps of the waypoint list. Default 1.
    #[serde(default)]
    pub laps: Option<usize>,
    /// Return to the start position at the end. Default false.
    #[serde(default)]
    pub return_to_start: bool,
}

/// One `[[expect]]` entry: an expectation and, where our method is known to fall short
/// of it at the paper's setup, the reason (`known_failure = "..."`). A world never eases
/// its setup to pass; it states the failure instead, and the run checks that the
/// failure is still the one stated (see `metrics::ExpectationResult::passed`).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
pub struct ExpectEntry {
    /// Why this expectation fails today, with the measured value; `None` for one that
    /// must hold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub known_failure: Option<String>,
    /// What is expected.
    #[serde(flatten)]
    pub expectation: Expectation,
}

impl From<Expectation> for ExpectEntry {
    fn from(expectation: Expectation) -> Self {
        Self {
            known_failure: None,
            expectation,
        }
    }
}

/// `[[expect]]`: one thing that must hold.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Expectation {
    /// Every waypoint (all laps) reached within the acceptance radius.
    AllWaypointsReached {},
    /// No contact between the vehicle and anything.
    NoCollision {},
    /// The vehicle's clearance to `target` (an obstacle name, `net`, `seafloor`, `surface`,
    /// or `any` = every obstacle and the net) never drops below `at_least_m`.
    MinClearance {
        /// Obstacle name or `net` / `seafloor` / `surface` / `any`.
        target: String,
        /// Smallest allowed clearance (m).
        at_least_m: f64,
    },
    /// The vehicle passes below the obstacle (deeper than its centre while within its
    /// horizontal footprint plus `margin_m`).
    PassesBelow {
        /// Obstacle name.
        obstacle: String,
        /// Horizontal margin (m). Default 1.
        #[serde(default)]
        margin_m: Option<f64>,
    },
    /// The vehicle passes above the obstacle.
    PassesAbove {
        /// Obstacle name.
        obstacle: String,
        /// Horizontal margin (m). Default 1.
        #[serde(default)]
        margin_m: Option<f64>,
    },
    /// The mission finishes within `at_most_s` simulated seconds.
    TimeLimit {
        /// Time limit (s).
        at_most_s: f64,
    },
    /// The horizontal error of the navigation estimate the vehicle steered by never
    /// exceeds `at_most_m` (needs `[estimator] kind = "ekf"`).
    EstimationError {
        /// Largest allowed horizontal error (m).
        at_most_m: f64,
    },
}

/// One `[[faults]]` entry: a fault that takes effect at `t_s` (issue 16).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
pub struct FaultEntry {
    /// When the fault takes effect (simulated s, ≥ 0).
    pub t_s: f64,
    /// What fails.
    #[serde(flatten)]
    pub fault: Fault,
}

/// `[[faults]] kind = ...`: what fails.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// Thruster `thruster` (index in the vehicle file's thruster order) produces nothing.
    ThrusterDead {
        /// Thruster index (0-based).
        thruster: usize,
    },
    /// Thruster `thruster` produces `force_n` whatever it is commanded.
    ThrusterStuck {
        /// Thruster index (0-based).
        thruster: usize,
        /// The force it is stuck at (N), within its `[f_min, f_max]`.
        force_n: f64,
    },
    /// Thruster `thruster` keeps only `fraction` of its limits.
    ThrusterDegraded {
        /// Thruster index (0-based).
        thruster: usize,
        /// Remaining fraction of `[f_min, f_max]` (−), in `[0, 1]`.
        fraction: f64,
    },
    /// A bias jump added to a sensor's output from `t_s` on.
    SensorBias {
        /// `usbl`, `depth`, `compass`, `dvl` or `gyro`.
        sensor: String,
        /// Bias per component: usbl `[north, east]` (m), depth `[m]`, compass `[deg]`,
        /// dvl `[u, v, w]` (m/s), gyro `[rad/s]`.
        bias: Vec<f64>,
    },
    /// A sensor keeps delivering its last output (at its rate) for `duration_s`.
    SensorFrozen {
        /// `usbl`, `depth`, `compass`, `dvl` or `gyro`.
        sensor: String,
        /// How long (s); omitted: for the rest of the run.
        #[serde(default)]
        duration_s: Option<f64>,
    },
    /// A burst of USBL outliers: for `duration_s`, each delivered fix is an outlier of
    /// `magnitude_m` with probability `probability` (default 1).
    UsblOutliers {
        /// Length of the burst (s).
        duration_s: f64,
        /// Horizontal offset of an outlier (m).
        magnitude_m: f64,
        /// Chance that a fix in the burst is an outlier (−), in `[0, 1]`. Default 1.
        #[serde(default)]
        probability: Option<f64>,
    },
    /// The DVL delivers nothing for `duration_s` (omitted: for the rest of the run).
    DvlLoss {
        /// How long (s); omitted: for the rest of the run.
        #[serde(default)]
        duration_s: Option<f64>,
    },
    /// The current steps to a new speed and direction.
    CurrentStep {
        /// New speed (m/s, ≥ 0).
        speed_m_s: f64,
        /// Direction the water flows towards (deg, from north, clockwise).
        direction_deg: f64,
    },
}

impl Fault {
    /// The thruster the fault is about, if any.
    pub fn thruster(&self) -> Option<usize> {
        match *self {
            Self::ThrusterDead { thruster }
            | Self::ThrusterStuck { thruster, .. }
            | Self::ThrusterDegraded { thruster, .. } => Some(thruster),
            _ => None,
        }
    }

    /// The `kind` name as written in a world file.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::ThrusterDead { .. } => "thruster_dead",
            Self::ThrusterStuck { .. } => "thruster_stuck",
            Self::ThrusterDegraded { .. } => "thruster_degraded",
            Self::SensorBias { .. } => "sensor_bias",
            Self::SensorFrozen { .. } => "sensor_frozen",
            Self::UsblOutliers { .. } => "usbl_outliers",
            Self::DvlLoss { .. } => "dvl_loss",
            Self::CurrentStep { .. } => "current_step",
        }
    }
}

/// Sensor names a fault can name.
pub const FAULT_SENSORS: [&str; 5] = ["usbl", "depth", "compass", "dvl", "gyro"];

/// Number of bias components of `sensor` (see [`Fault::SensorBias`]).
pub fn sensor_bias_len(sensor: &str) -> Option<usize> {
    match sensor {
        "usbl" => Some(2),
        "depth" | "compass" | "gyro" => Some(1),
        "dvl" => Some(3),
        _ => None,
    }
}
