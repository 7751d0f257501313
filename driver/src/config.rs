//! The driver's configuration file (TOML), parsed as strictly as the world files.
//!
//! Every table is `deny_unknown_fields`; every number is checked (finite,
//! positive, in range) by [`DriverConfig::validate`] before anything runs, and
//! an error names the field it comes from. Relative paths (the URDF, the world
//! file for virtual obstacles) are resolved against the config file's folder.
//!
//! See `driver/examples/*.toml` for complete files and `driver/README.md` for a
//! field-by-field description.

use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};

use seaband_gnc::layout::{ParseTargetError, RerunTarget};
use serde::Deserialize;

use seaband_link::address::{AddressError, LinkAddress, parse_link_address};
use seaband_link::ardusub::SubMode;
use seaband_link::signing::KeyFormat;

/// Errors of loading or validating a config file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The config file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid TOML for this schema (unknown field, wrong type, ...).
    #[error("{path}: {message}")]
    Parse {
        /// The config file.
        path: PathBuf,
        /// toml's message (it carries line and column).
        message: String,
    },
    /// A value is out of range.
    #[error("{path}: `{field}`: {message}")]
    Invalid {
        /// The config file.
        path: PathBuf,
        /// Dotted field name, e.g. `loop.rate_hz`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

/// The whole config file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverConfig {
    /// The vehicle description.
    pub vehicle: VehicleSection,
    /// Elastic-band planner parameters.
    #[serde(default)]
    pub planner: PlannerSection,
    /// Guidance-law parameters (Sec. 4.1).
    #[serde(default)]
    pub guidance: GuidanceSection,
    /// The mission: waypoints and acceptance radius.
    pub mission: MissionSection,
    /// The MAVLink link to the autopilot (ArduSub).
    pub link: LinkSection,
    /// Optional external positioning feed (USBL or motion capture) over UDP.
    #[serde(default)]
    pub positioning: Option<PositioningSection>,
    /// Obstacles: a UDP feed and/or virtual obstacles from a world file.
    #[serde(default)]
    pub obstacles: ObstaclesSection,
    /// The loop rate and mode.
    #[serde(default, rename = "loop")]
    pub cycle: LoopSection,
    /// Failsafe timeouts.
    #[serde(default)]
    pub failsafe: FailsafeSection,
    /// Logging.
    #[serde(default)]
    pub log: LogSection,
    /// Folder of the config file (set by [`DriverConfig::load`]; relative paths resolve here).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// `[vehicle]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// Path of the vehicle file (URDF, gz SDF or uuv_simulator URDF; relative to the
    /// config file). The key is `model`, as in world files; `urdf` is its alias.
    #[serde(alias = "urdf")]
    pub model: PathBuf,
    /// Thrusters known to have failed (dead), as indexes in the vehicle file's thruster
    /// order from 0 (as `thruster` in a world's `[[faults]]`; not ArduSub's 1-based
    /// `MOTORn` numbering). The pilot then allocates over the others, and the guidance's
    /// `U_max` is capped to what they can hold (`seaband_gnc::faults`). Default none;
    /// duplicates are refused here, indexes beyond the vehicle's thrusters when the vehicle
    /// file is loaded.
    #[serde(default)]
    pub failed_motors: Vec<usize>,
    /// Take failed motors from the vehicle's `ESC_INFO` reports too (default false): an ESC
    /// with a non-zero `failure_flags` marks its thruster dead, and one reporting no
    /// failure again brings it back (the config's `failed_motors` stay failed). ESC `i`
    /// (`ESC_INFO.index` + offset) is thruster `i` of the vehicle file: keep the two orders
    /// the same.
    #[serde(default)]
    pub failed_motors_from_esc: bool,
}

/// A named parameter set of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// Field trials, Table 2 (the default).
    #[default]
    Field,
    /// Lab trials, Table 1a (Eq. 32 speed law, Eq. 33 repulsion, vertical-only deformation).
    Lab,
    /// Simulation study, Sec. 5.1.1.
    Simulation,
}

/// `[planner]`: a preset and optional overrides of its Table 1/2 values.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    /// Parameter preset (default `field`, Table 2).
    #[serde(default)]
    pub preset: Preset,
    /// Override of `k_int`, the internal (contraction) gain of Eq. (10) (dimensionless).
    pub k_int: Option<f64>,
    /// Override of `k_ext`, the external (repulsion) gain of Eq. (13) (dimensionless).
    pub k_ext: Option<f64>,
    /// Override of `k_surface`, the sea-surface gain of Eq. (15) (dimensionless).
    pub k_surface: Option<f64>,
    /// Override of `k_seafloor`, the seafloor gain of Eq. (17) (dimensionless).
    pub k_seafloor: Option<f64>,
    /// Override of `r_min`, the smallest bubble radius (m).
    pub r_min: Option<f64>,
    /// Override of `r_max`, the largest bubble radius (m).
    pub r_max: Option<f64>,
    /// Override of `d_safe`, the safety distance to obstacles (m).
    pub d_safe: Option<f64>,
    /// Override of `d_ol`, the bubble overlap distance of Eq. (22) (m).
    pub d_ol: Option<f64>,
    /// How the band treats the obstacles' velocities (issue 12): `static` (default, the
    /// paper's band: every obstacle where it is now, the feed's `velocity` ignored) or
    /// `predict` (the velocity-aware band: each bubble sees the volume an obstacle sweeps at
    /// its fed `velocity` over the bubble's arrival-time window, timed by the guidance's speed
    /// law and `U_min`/`U_max`; `seaband_planner::ObstacleMotion::Predict`).
    #[serde(default)]
    pub obstacle_motion: ObstacleMotionChoice,
}

/// `[planner] obstacle_motion`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleMotionChoice {
    /// The paper's band: velocities ignored.
    #[default]
    Static,
    /// The velocity-aware band of issue 12: the feed's velocities predict where each bubble
    /// meets the obstacles.
    Predict,
}

/// `[guidance]`: the speed law of Eq. (26) (or Eq. (32) with the lab preset).
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct GuidanceSection {
    /// Parameter preset (default: the planner's preset).
    pub preset: Option<Preset>,
    /// Override of `U_min`, the smallest commanded speed (m/s).
    pub u_min: Option<f64>,
    /// Override of `U_max`, the largest commanded speed (m/s).
    pub u_max: Option<f64>,
    /// Override of `t_c`, the time constant of Eq. (32) (s; lab speed law only).
    pub t_c: Option<f64>,
}

/// Where the mission's waypoints come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WaypointSource {
    /// `mission.waypoints` of this file (the default).
    #[default]
    Config,
    /// Uploaded with the MAVLink mission protocol (`MISSION_COUNT` / `MISSION_ITEM_INT`);
    /// `mission.waypoints`, if given, are used until an upload completes.
    Mavlink,
}

/// `[mission]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSection {
    /// Waypoints `[x, y, z]` (m, world NED; z is depth).
    #[serde(default)]
    pub waypoints: Vec<[f64; 3]>,
    /// A waypoint counts as reached inside this radius (m). Default 1.0 (Sec. 6.2.1).
    #[serde(default = "default_acceptance")]
    pub acceptance_radius_m: f64,
    /// Where waypoints come from (default `config`).
    #[serde(default)]
    pub source: WaypointSource,
    /// A waypoint is reported unreachable when the vehicle has come no closer to
    /// it for this long (s). Default 120.
    #[serde(default = "default_no_progress")]
    pub no_progress_timeout_s: f64,
    /// What the vehicle does once the last waypoint is reached (default
    /// `hold`). Heartbeats go on in every case.
    #[serde(default)]
    pub end_action: EndAction,
    /// Exit the driver once the mission and its end action are done (default
    /// false). Exiting stops our heartbeats, so ArduSub's GCS failsafe
    /// (`FS_GCS_ENABLE`) acts after `FS_GCS_TIMEOUT`.
    #[serde(default)]
    pub exit_when_done: bool,
    /// The geodetic origin of the local NED frame: needed to accept mission
    /// items in global frames (lat/lon). Default: none (global items are refused).
    #[serde(default)]
    pub origin: Option<OriginSection>,
}

/// What to do after the last waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EndAction {
    /// Hold: zero velocity at the current heading (`MANUAL_CONTROL`: neutral sticks).
    #[default]
    Hold,
    /// Fly the band to the surface above the last waypoint (`z = 0`), then hold.
    Surface,
    /// Fly the band back to the first waypoint, then hold.
    Return,
}

/// `[mission.origin]`: the WGS-84 point of the local frame's origin (at the surface).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginSection {
    /// Latitude (degrees north, WGS-84).
    pub lat_deg: f64,
    /// Longitude (degrees east, WGS-84).
    pub lon_deg: f64,
    /// Altitude of the sea surface at the origin (m), in the datum of the
    /// mission's absolute altitudes (`MAV_FRAME_GLOBAL`: above mean sea level).
    /// Default 0.
    #[serde(default)]
    pub alt_m: f64,
}

fn default_acceptance() -> f64 {
    1.0
}
fn default_no_progress() -> f64 {
    120.0
}

/// Where the vehicle's position and heading come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StateSource {
    /// The autopilot's `LOCAL_POSITION_NED` + `ATTITUDE`, or `ODOMETRY` (the default).
    #[default]
    Mavlink,
    /// The `[positioning]` UDP feed (position; heading from it if it carries one,
    /// else from MAVLink `ATTITUDE`).
    Positioning,
}

/// How motion is commanded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CommandMode {
    /// `SET_POSITION_TARGET_LOCAL_NED` velocity + yaw (ArduSub GUIDED mode; the default).
    #[default]
    Velocity,
    /// `MANUAL_CONTROL` from a force `τ` computed on the topside (the lab trials' way).
    ManualControl,
}

/// `[link]`: the MAVLink link to the autopilot.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSection {
    /// `udpout:HOST:PORT` (send to the vehicle; it answers to our port) or
    /// `udpin:HOST:PORT` (bind and wait for the vehicle).
    pub address: String,
    /// With `udpin:`, accept the vehicle only from these source IPs (default: any;
    /// the first accepted sender is pinned either way). Re-pinning to a new
    /// source port needs this list. Ignored with `udpout:`.
    #[serde(default)]
    pub allowed_sources: Vec<IpAddr>,
    /// With `udpin:` and `allowed_sources`: when the pinned vehicle has been
    /// silent this long (s), its `HEARTBEAT` from a new address in
    /// `allowed_sources` re-pins the link (a companion router restarted).
    /// Default 1.0.
    #[serde(default = "one_f64")]
    pub repin_silence_s: f64,
    /// The vehicle's MAVLink system id (ArduSub default 1).
    #[serde(default = "one_u8")]
    pub vehicle_system_id: u8,
    /// The vehicle's MAVLink component id (autopilot: 1).
    #[serde(default = "one_u8")]
    pub vehicle_component_id: u8,
    /// Our own system id. Default 255: ArduSub's `MAV_GCS_SYSID` (formerly
    /// `SYSID_MYGCS`) default — ArduSub takes `MANUAL_CONTROL` and counts
    /// heartbeats for its GCS failsafe only from that system id.
    #[serde(default = "gcs_sys")]
    pub system_id: u8,
    /// Our own component id. Default 196 (`MAV_COMP_ID_OBSTACLE_AVOIDANCE`,
    /// "plans a collision free path between two points"): not QGroundControl's
    /// 190, so both can share the vehicle's link and system id 255 without
    /// being taken for each other (routing, command acknowledgements, signing
    /// streams).
    #[serde(default = "own_comp")]
    pub component_id: u8,
    /// Extra peers (`system_id`, `component_id`) allowed to upload missions
    /// (e.g. a ground station forwarding through the same port). Default none.
    #[serde(default)]
    pub mission_peers: Vec<[u8; 2]>,
    /// Our heartbeat rate (Hz). Default 1.
    #[serde(default = "one_f64")]
    pub heartbeat_hz: f64,
    /// Where the vehicle state comes from (default `mavlink`).
    #[serde(default)]
    pub state_source: StateSource,
    /// How motion is commanded (default `velocity`).
    #[serde(default)]
    pub command: CommandMode,
    /// Arm the vehicle at start (`MAV_CMD_COMPONENT_ARM_DISARM`). Default false:
    /// the driver waits for the pilot to arm.
    #[serde(default)]
    pub arm: bool,
    /// Switch ArduSub to this mode at start (`MAV_CMD_DO_SET_MODE`): `"guided"`
    /// with `command = "velocity"`; `"manual"`, `"stabilize"` or `"alt_hold"`
    /// (`"depth_hold"`) with `"manual_control"`. The driver then commands only
    /// while the vehicle is in exactly this mode. Default: none — the driver
    /// waits for a mode its command works in.
    #[serde(default)]
    pub set_mode: Option<ArduSubMode>,
    /// How often a mode, arm or stream request is sent before the driver gives
    /// up on it (with the last result reported). Default 3.
    #[serde(default = "default_attempts")]
    pub command_attempts: u32,
    /// Seconds between repeats of an unanswered request. Default 1.0.
    #[serde(default = "one_f64")]
    pub command_retry_s: f64,
    /// Ask the vehicle for the messages the driver needs at `loop.rate_hz`
    /// (`MAV_CMD_SET_MESSAGE_INTERVAL`, falling back to `REQUEST_DATA_STREAM`).
    /// Default true.
    #[serde(default = "yes")]
    pub request_streams: bool,
    /// MAVLink 2 signing. Default: none (unsigned; signed frames are accepted unchecked).
    #[serde(default)]
    pub signing: Option<SigningSection>,
    /// Per-axis force scale of `MANUAL_CONTROL` `[X, Y, Z, N]` (N, N, N, N·m):
    /// the force that maps to ±1000. Required with `command = "manual_control"`.
    #[serde(default)]
    pub manual_control_full_scale: Option<[f64; 4]>,
}

fn one_u8() -> u8 {
    1
}
fn gcs_sys() -> u8 {
    255
}
fn own_comp() -> u8 {
    196
}
fn default_attempts() -> u32 {
    3
}
fn yes() -> bool {
    true
}

/// `[link.signing]`: MAVLink 2 signing with a shared key.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SigningSection {
    /// The key file (relative to the config file).
    pub key_file: PathBuf,
    /// How the key file is written: `"hex"` (64 hex digits; default), `"raw"`
    /// (32 bytes) or `"passphrase"` (one line; the key is its SHA-256, as
    /// MAVProxy's `signing setup`).
    #[serde(default)]
    pub key_format: KeyFormat,
    /// Our link id in the signatures we send. Default 0.
    #[serde(default)]
    pub link_id: u8,
    /// Reject unsigned frames. Default true (false: accept them unchecked;
    /// badly signed and replayed frames are refused either way).
    #[serde(default = "yes")]
    pub require: bool,
}
fn one_f64() -> f64 {
    1.0
}

/// ArduSub flight modes the driver may request: those its commands work in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArduSubMode {
    /// GUIDED (custom mode 4): follows `SET_POSITION_TARGET_LOCAL_NED`.
    Guided,
    /// MANUAL (custom mode 19): `MANUAL_CONTROL` straight to the thrusters —
    /// the mode the topside force mapping is exact in.
    Manual,
    /// STABILIZE (custom mode 0): `MANUAL_CONTROL` translation as in MANUAL,
    /// attitude stabilised, the yaw stick a rate demand.
    Stabilize,
    /// ALT_HOLD, QGroundControl's "Depth Hold" (custom mode 2): as STABILIZE,
    /// the throttle a climb-rate demand around a held depth.
    #[serde(alias = "depth_hold")]
    AltHold,
}

impl ArduSubMode {
    /// The ArduSub mode.
    pub fn sub_mode(self) -> SubMode {
        match self {
            Self::Guided => SubMode::Guided,
            Self::Manual => SubMode::Manual,
            Self::Stabilize => SubMode::Stabilize,
            Self::AltHold => SubMode::AltHold,
        }
    }

    /// ArduSub's `custom_mode` number.
    pub fn custom_mode(self) -> u32 {
        self.sub_mode().custom_mode()
    }
}

impl CommandMode {
    /// The ArduSub modes in which this command moves the vehicle: GUIDED for
    /// velocity setpoints (ArduSub ignores `SET_POSITION_TARGET_LOCAL_NED`
    /// elsewhere); MANUAL, STABILIZE and ALT_HOLD for `MANUAL_CONTROL` (the
    /// pilot-input modes; in the autopilot modes ArduSub flies itself).
    pub fn modes(self) -> &'static [SubMode] {
        match self {
            Self::Velocity => &[SubMode::Guided],
            Self::ManualControl => &[SubMode::Manual, SubMode::Stabilize, SubMode::AltHold],
        }
    }
}

impl LinkSection {
    /// The modes the driver commands in: `set_mode` alone if given, else every
    /// mode `command` works in ([`CommandMode::modes`]).
    pub fn control_modes(&self) -> Vec<SubMode> {
        match self.set_mode {
            Some(m) => vec![m.sub_mode()],
            None => self.command.modes().to_vec(),
        }
    }
}

/// `[positioning]`: an external positioning feed (USBL, motion capture) as JSON lines over UDP.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositioningSection {
    /// Local address to bind, e.g. `"0.0.0.0:15000"`.
    pub bind: SocketAddr,
    /// Source IP addresses accepted (others are counted and dropped). Required, non-empty.
    pub allowed_sources: Vec<IpAddr>,
}

/// `[obstacles]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesSection {
    /// Local address for the obstacle feed (JSON lines over UDP). Default: no feed.
    pub bind: Option<SocketAddr>,
    /// Source IP addresses accepted on the obstacle feed.
    #[serde(default)]
    pub allowed_sources: Vec<IpAddr>,
    /// An obstacle not updated for this long is dropped (s). Default 10; 0 keeps them forever.
    #[serde(default = "default_obstacle_timeout")]
    pub timeout_s: f64,
    /// A world file whose obstacles are loaded as static virtual obstacles (Sec. 6.2.2).
    pub world: Option<PathBuf>,
}

fn default_obstacle_timeout() -> f64 {
    10.0
}

impl Default for ObstaclesSection {
    fn default() -> Self {
        Self {
            bind: None,
            allowed_sources: Vec::new(),
            timeout_s: default_obstacle_timeout(),
            world: None,
        }
    }
}

/// `[loop]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopSection {
    /// Cycle rate (Hz). Default 10 (Sec. 6.1).
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Run a cycle as soon as a new vehicle state arrives (lock-step with a
    /// simulator, see `sim/src/sil.rs`), and on the timer only when none
    /// arrives. Default false.
    #[serde(default)]
    pub cycle_on_state: bool,
}

impl Default for LoopSection {
    fn default() -> Self {
        Self {
            rate_hz: default_rate(),
            cycle_on_state: false,
        }
    }
}

fn default_rate() -> f64 {
    10.0
}

/// `[failsafe]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailsafeSection {
    /// No vehicle fix for this long → hold (zero velocity) (s). Default 1.0.
    #[serde(default = "default_state_timeout")]
    pub state_timeout_s: f64,
    /// No heartbeat from the vehicle for this long → link lost: stop sending motion (s). Default 3.0.
    #[serde(default = "default_link_timeout")]
    pub link_timeout_s: f64,
}

impl Default for FailsafeSection {
    fn default() -> Self {
        Self {
            state_timeout_s: default_state_timeout(),
            link_timeout_s: default_link_timeout(),
        }
    }
}

fn default_state_timeout() -> f64 {
    1.0
}
fn default_link_timeout() -> f64 {
    3.0
}

/// The forms of `[log] rerun` the driver takes (of [`RerunTarget`]'s).
pub(crate) const RERUN_FORMS: &str = "expected save=FILE, connect or connect=URL";

/// `[log]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSection {
    /// Write one JSON line per cycle to this file. Default: none.
    pub cycle_log: Option<PathBuf>,
    /// Print a status line on stdout every this many seconds (0 = never). Default 1.
    #[serde(default = "one_f64")]
    pub status_period_s: f64,
    /// Stream the live band to Rerun: `save=FILE`, `connect` or `connect=URL`
    /// (needs the `rerun` feature). Default: off.
    #[serde(default)]
    pub rerun: Option<String>,
}

impl Default for LogSection {
    fn default() -> Self {
        Self {
            cycle_log: None,
            status_period_s: 1.0,
            rerun: None,
        }
    }
}

impl DriverConfig {
    /// Reads, parses and validates `path`.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_owned(),
            source,
        })?;
        let base = path.parent().map(Path::to_owned).unwrap_or_default();
        Self::parse(&text, path, &base)
    }

    /// Parses and validates `text`; `path` names it in errors, `base_dir` resolves relative paths.
    pub fn parse(text: &str, path: &Path, base_dir: &Path) -> Result<Self, ConfigError> {
        let mut cfg: DriverConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        cfg.base_dir = base_dir.to_owned();
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// `p` resolved against the config file's folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_owned()
        } else {
            self.base_dir.join(p)
        }
    }

    /// The parsed `link.address`.
    pub fn link_address(&self) -> Result<LinkAddress, AddressError> {
        parse_link_address(&self.link.address)
    }

    /// Checks every value; the error names the first bad field.
    pub fn validate(&self, path: &Path) -> Result<(), ConfigError> {
        let bad = |field: &str, message: String| ConfigError::Invalid {
            path: path.to_owned(),
            field: field.to_owned(),
            message,
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be finite and > 0, got {v}")))
            }
        };
        let failed = &self.vehicle.failed_motors;
        if let Some((k, j)) = failed
            .iter()
            .enumerate()
            .find(|(k, j)| failed[..*k].contains(j))
        {
            return Err(bad(
                "vehicle.failed_motors",
                format!(
                    "motor {j} is listed twice (entries {} and {k})",
                    failed.iter().position(|x| x == j).unwrap_or(0)
                ),
            ));
        }
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be finite and >= 0, got {v}")))
            }
        };
        for (i, w) in self.mission.waypoints.iter().enumerate() {
            if w.iter().any(|c| !c.is_finite()) {
                return Err(bad(
                    &format!("mission.waypoints[{i}]"),
                    "coordinates must be finite".into(),
                ));
            }
            if w[2] < 0.0 {
                return Err(bad(
                    &format!("mission.waypoints[{i}]"),
                    format!(
                        "depth z = {} is above the surface (z >= 0 is required, NED)",
                        w[2]
                    ),
                ));
            }
        }
        if self.mission.source == WaypointSource::Config && self.mission.waypoints.is_empty() {
            return Err(bad(
                "mission.waypoints",
                "no waypoints (give some, or set mission.source = \"mavlink\")".into(),
            ));
        }
        positive(
            "mission.acceptance_radius_m",
            self.mission.acceptance_radius_m,
        )?;
        positive(
            "mission.no_progress_timeout_s",
            self.mission.no_progress_timeout_s,
        )?;
        // The planner's and the guidance's own validators are the only ones (issue 11): the
        // overrides go onto the preset and `GuidanceParams::validate` /
        // `BandParams::validate` judge them, as the navigator will.
        let params_field = |section: &str, e: &seaband_planner::ParamsError| {
            use seaband_planner::ParamsError as E;
            match e {
                E::NotFinite { field, .. }
                | E::Negative { field, .. }
                | E::NotPositive { field, .. } => {
                    format!("{section}.{field}")
                }
                // Each of these messages starts with the field it is about.
                E::Inconsistent(msg) => match msg.split_whitespace().next() {
                    Some(field) => format!("{section}.{field}"),
                    None => section.to_owned(),
                },
            }
        };
        if let Err(e) = crate::band_nav::guidance_params(self) {
            return Err(bad(&params_field("guidance", &e), e.to_string()));
        }
        if let Err(e) = crate::band_nav::band_params(self) {
            return Err(bad(&params_field("planner", &e), e.to_string()));
        }
        if let Err(e) = parse_link_address(&self.link.address) {
            return Err(bad("link.address", e.to_string()));
        }
        positive("link.heartbeat_hz", self.link.heartbeat_hz)?;
        positive("link.repin_silence_s", self.link.repin_silence_s)?;
        positive("link.command_retry_s", self.link.command_retry_s)?;
        if self.link.command_attempts == 0 {
            return Err(bad("link.command_attempts", "must be at least 1".into()));
        }
        if let Some(m) = self.link.set_mode
            && !self.link.command.modes().contains(&m.sub_mode())
        {
            return Err(bad(
                "link.set_mode",
                format!(
                    "ArduSub does not follow {:?} commands in {}; use one of {}",
                    self.link.command,
                    m.sub_mode(),
                    self.link
                        .command
                        .modes()
                        .iter()
                        .map(|m| m.name().to_lowercase())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        if let Some(o) = &self.mission.origin {
            if !(o.lat_deg.is_finite() && o.lat_deg.abs() <= 90.0) {
                return Err(bad(
                    "mission.origin.lat_deg",
                    format!("must be in [-90, 90], got {}", o.lat_deg),
                ));
            }
            if !(o.lon_deg.is_finite() && o.lon_deg.abs() <= 180.0) {
                return Err(bad(
                    "mission.origin.lon_deg",
                    format!("must be in [-180, 180], got {}", o.lon_deg),
                ));
            }
            if !o.alt_m.is_finite() {
                return Err(bad("mission.origin.alt_m", "must be finite".into()));
            }
        }
        if self.link.command == CommandMode::ManualControl {
            match self.link.manual_control_full_scale {
                None => {
                    return Err(bad(
                        "link.manual_control_full_scale",
                        "required with link.command = \"manual_control\"".into(),
                    ));
                }
                Some(s) => {
                    for (i, v) in s.iter().enumerate() {
                        positive(&format!("link.manual_control_full_scale[{i}]"), *v)?;
                    }
                }
            }
        }
        if self.link.state_source == StateSource::Positioning && self.positioning.is_none() {
            return Err(bad(
                "link.state_source",
                "\"positioning\" needs a [positioning] table".into(),
            ));
        }
        if let Some(pos) = &self.positioning
            && pos.allowed_sources.is_empty()
        {
            return Err(bad(
                "positioning.allowed_sources",
                "must name at least one source address".into(),
            ));
        }
        if self.obstacles.bind.is_some() && self.obstacles.allowed_sources.is_empty() {
            return Err(bad(
                "obstacles.allowed_sources",
                "must name at least one source address when obstacles.bind is set".into(),
            ));
        }
        non_negative("obstacles.timeout_s", self.obstacles.timeout_s)?;
        positive("loop.rate_hz", self.cycle.rate_hz)?;
        if self.cycle.rate_hz > 1000.0 {
            return Err(bad(
                "loop.rate_hz",
                format!("{} Hz is above 1000 Hz", self.cycle.rate_hz),
            ));
        }
        positive("failsafe.state_timeout_s", self.failsafe.state_timeout_s)?;
        positive("failsafe.link_timeout_s", self.failsafe.link_timeout_s)?;
        non_negative("log.status_period_s", self.log.status_period_s)?;
        if let Some(r) = &self.log.rerun {
            if !cfg!(feature = "rerun") {
                return Err(bad(
                    "log.rerun",
                    "this seaband-driver was built without the `rerun` feature".into(),
                ));
            }
            // The one parser (`seaband_gnc::layout`); the driver streams or saves, it
            // neither spawns a viewer nor takes `off` (leave the key out instead).
            match r.parse::<RerunTarget>() {
                Ok(RerunTarget::Save(_) | RerunTarget::Connect(_)) => {}
                Ok(RerunTarget::Off | RerunTarget::Spawn) | Err(ParseTargetError::Unknown(_)) => {
                    return Err(bad("log.rerun", format!("`{r}`: {RERUN_FORMS}")));
                }
                Err(e) => return Err(bad("log.rerun", format!("`{r}`: {e}"))),
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
        [vehicle]
        urdf = "argus.urdf"
        [mission]
        waypoints = [[8.0, 15.0, 3.0]]
        [link]
        address = "udpout:127.0.0.1:14550"
    "#;

    fn parse(text: &str) -> Result<DriverConfig, ConfigError> {
        DriverConfig::parse(text, Path::new("t.toml"), Path::new("/base"))
    }

    #[test]
    fn documented_defaults_hold() {
        let c = parse(MINIMAL).unwrap();
        assert_eq!(c.cycle.rate_hz, 10.0);
        assert!(!c.cycle.cycle_on_state);
        assert_eq!(c.failsafe.state_timeout_s, 1.0);
        assert_eq!(c.failsafe.link_timeout_s, 3.0);
        assert_eq!(c.mission.acceptance_radius_m, 1.0);
        assert_eq!(c.mission.no_progress_timeout_s, 120.0);
        assert!(!c.mission.exit_when_done);
        assert_eq!(c.mission.end_action, EndAction::Hold);
        assert_eq!(c.mission.origin, None);
        assert_eq!(c.mission.source, WaypointSource::Config);
        assert_eq!(c.link.vehicle_system_id, 1);
        assert_eq!(c.link.vehicle_component_id, 1);
        assert_eq!(c.link.system_id, 255);
        assert_eq!(c.link.component_id, 196);
        assert_eq!(c.link.heartbeat_hz, 1.0);
        assert_eq!(c.link.repin_silence_s, 1.0);
        assert_eq!(c.link.command, CommandMode::Velocity);
        assert_eq!(c.link.state_source, StateSource::Mavlink);
        assert!(!c.link.arm);
        assert_eq!(c.link.set_mode, None);
        assert_eq!(c.link.command_attempts, 3);
        assert_eq!(c.link.command_retry_s, 1.0);
        assert!(c.link.request_streams);
        assert_eq!(c.link.signing, None);
        assert_eq!(c.link.control_modes(), [SubMode::Guided]);
        assert_eq!(c.planner.preset, Preset::Field);
        assert_eq!(c.obstacles.timeout_s, 10.0);
        assert_eq!(c.log.status_period_s, 1.0);
        assert_eq!(c.log.rerun, None);
        assert_eq!(
            c.resolve(Path::new("argus.urdf")),
            PathBuf::from("/base/argus.urdf")
        );
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let text = MINIMAL.replace("[link]", "[link]\nspeed = 3");
        let e = parse(&text).unwrap_err();
        assert!(e.to_string().contains("speed"), "{e}");
    }

    #[test]
    fn bad_values_name_their_field() {
        let cases = [
            (
                "waypoints = [[8.0, 15.0, 3.0]]",
                "waypoints = [[8.0, 15.0, -1.0]]",
                "mission.waypoints[0]",
            ),
            (
                "waypoints = [[8.0, 15.0, 3.0]]",
                "waypoints = []",
                "mission.waypoints",
            ),
            ("[link]", "[loop]\nrate_hz = 0.0\n[link]", "loop.rate_hz"),
            (
                "udpout:127.0.0.1:14550",
                "tcp:127.0.0.1:14550",
                "link.address",
            ),
            (
                "[link]",
                "[failsafe]\nstate_timeout_s = -1.0\n[link]",
                "failsafe.state_timeout_s",
            ),
            (
                "[link]",
                "[planner]\nr_min = 3.0\nr_max = 1.0\n[link]",
                "planner.r_max",
            ),
            // The planner's own validator: k_int = 0 and r_min == r_max are refused here
            // as in the planner (the driver's copy accepted both).
            ("[link]", "[planner]\nk_int = 0.0\n[link]", "planner.k_int"),
            (
                "[link]",
                "[planner]\nr_min = 2.0\nr_max = 2.0\n[link]",
                "planner.r_max",
            ),
            (
                "[link]",
                "[guidance]\nu_max = 0.0\n[link]",
                "guidance.u_max",
            ),
            (
                "[link]",
                "[obstacles]\nbind = \"127.0.0.1:1\"\n[link]",
                "obstacles.allowed_sources",
            ),
            (
                "urdf = \"argus.urdf\"",
                "urdf = \"argus.urdf\"\nfailed_motors = [2, 0, 2]",
                "vehicle.failed_motors",
            ),
        ];
        for (from, to, field) in cases {
            let e = parse(&MINIMAL.replace(from, to)).unwrap_err();
            match e {
                ConfigError::Invalid { field: f, .. } => assert_eq!(f, field),
                other => panic!("{field}: expected Invalid, got {other}"),
            }
        }
        let e = parse(&format!("{MINIMAL}\ncommand = \"manual_control\"")).unwrap_err();
        assert!(e.to_string().contains("manual_control_full_scale"), "{e}");
    }

    #[test]
    fn rerun_target_is_checked() {
        let with =
            |v: &str| parse(&MINIMAL.replace("[link]", &format!("[log]\nrerun = \"{v}\"\n[link]")));
        if cfg!(feature = "rerun") {
            assert!(with("save=band.rrd").is_ok());
            assert!(with("connect").is_ok());
            assert!(with("spawn").is_err());
            assert!(with("save=").is_err());
            assert!(with("off").is_err());
            // The shared parser: an empty URL is refused here, not when connecting.
            let e = with("connect=").unwrap_err().to_string();
            assert!(e.contains("log.rerun") && e.contains("needs a URL"), "{e}");
            let e = with("viewer").unwrap_err().to_string();
            assert!(
                e.contains("expected save=FILE, connect or connect=URL"),
                "{e}"
            );
        } else {
            let e = with("save=band.rrd").unwrap_err().to_string();
            assert!(e.contains("log.rerun") && e.contains("feature"), "{e}");
        }
    }

    #[test]
    fn ardusub_mode_numbers() {
        assert_eq!(ArduSubMode::Guided.custom_mode(), 4);
        assert_eq!(ArduSubMode::Manual.custom_mode(), 19);
        assert_eq!(ArduSubMode::AltHold.custom_mode(), 2);
        assert_eq!(ArduSubMode::Stabilize.custom_mode(), 0);
    }

    #[test]
    fn modes_must_suit_the_command() {
        let with = |link: &str| parse(&MINIMAL.replace("[link]", &format!("[link]\n{link}")));
        let e = with("set_mode = \"manual\"").unwrap_err().to_string();
        assert!(e.contains("link.set_mode") && e.contains("guided"), "{e}");
        let c = with("set_mode = \"guided\"").unwrap();
        assert_eq!(c.link.control_modes(), [SubMode::Guided]);
        let mc = "command = \"manual_control\"\nmanual_control_full_scale = [1.0, 1.0, 1.0, 1.0]";
        let c = with(mc).unwrap();
        assert_eq!(
            c.link.control_modes(),
            [SubMode::Manual, SubMode::Stabilize, SubMode::AltHold]
        );
        let c = with(&format!("{mc}\nset_mode = \"depth_hold\"")).unwrap();
        assert_eq!(c.link.control_modes(), [SubMode::AltHold]);
        assert!(with(&format!("{mc}\nset_mode = \"guided\"")).is_err());
        assert!(with("set_mode = \"pos_hold\"").is_err());
    }

    #[test]
    fn signing_and_origin_tables() {
        let c = parse(&format!(
            "{MINIMAL}\n[link.signing]\nkey_file = \"sub.key\"\n[mission.origin]\nlat_deg = 63.4\nlon_deg = 10.4\n"
        ))
        .unwrap();
        let s = c.link.signing.unwrap();
        assert_eq!(s.key_file, PathBuf::from("sub.key"));
        assert_eq!(s.key_format, KeyFormat::Hex);
        assert_eq!(s.link_id, 0);
        assert!(s.require);
        assert_eq!(
            c.mission.origin,
            Some(OriginSection {
                lat_deg: 63.4,
                lon_deg: 10.4,
                alt_m: 0.0
            })
        );
        let e = parse(&format!(
            "{MINIMAL}\n[mission.origin]\nlat_deg = 91.0\nlon_deg = 0.0\n"
        ))
        .unwrap_err();
        assert!(e.to_string().contains("mission.origin.lat_deg"), "{e}");
        let e = parse(&format!(
            "{MINIMAL}\n[link.signing]\nkey_file = \"k\"\nkey_format = \"base64\"\n"
        ))
        .unwrap_err();
        assert!(e.to_string().contains("key_format"), "{e}");
    }
}
