//! `seaband-driver`: the elastic-band planner and guidance law on a real
//! vehicle, talking MAVLink 2 (`ardupilotmega` dialect) to ArduSub.
//!
//! The paper ran its planner topside at 10 Hz (Sec. 6.1, Fig. 11), fed by USBL
//! (field) or motion capture (lab, Sec. 5.2.1, Fig. 8), and sent commands to
//! the vehicle. This crate is that topside program as a library plus the
//! `seaband-driver` binary:
//!
//! * [`config`] — the TOML config file (strict, validated);
//! * the MAVLink link itself is [`seaband_link`] (address, codec, signing,
//!   peer filter with re-pinning);
//! * [`engage`] — the mode and arming state machine: the driver commands only
//!   while the vehicle is in a mode its command works in, armed;
//! * [`streams`] — asking the vehicle for the messages the driver needs;
//! * [`feeds`] — the positioning and obstacle JSON-lines UDP feeds;
//! * [`state`] — the vehicle state from `LOCAL_POSITION_NED`/`ATTITUDE`/`ODOMETRY` or the feed;
//! * [`mission`] — the MAVLink mission upload (`MISSION_ITEM_INT`, local and
//!   global frames; [`geodetic`] for WGS-84 → local NED);
//! * [`failsafe`] — the failsafe table, one pure decision per cycle;
//! * [`navigator`] — the planning and force steps behind a trait; [`band_nav`] the real
//!   one, a thin wrapper around [`seaband_gnc::Pilot`] (the pilot the simulator flies:
//!   band + global fallback, guidance, reference models, the GSTA for `MANUAL_CONTROL`);
//! * [`messages`] — the setpoints and commands sent to ArduSub;
//! * [`driver`] — the loop, on the deadlines of [`schedule`]; [`inbound`] what
//!   it does with each message.
//!
//! It never depends on Rapier (checked with `cargo tree -p seaband-driver`).
//! Library errors are typed ([`RunError`]); only the binary uses `anyhow`.
//!
//! ```no_run
//! use seaband_driver::{config::DriverConfig, run_from_config};
//! let cfg = DriverConfig::load("driver/examples/bluerov2-guided-mocap.toml".as_ref()).unwrap();
//! let summary = run_from_config(cfg, |_| false).unwrap();
//! println!("{summary:?}");
//! ```

pub mod band_nav;
pub mod config;
pub mod cycle_stats;
pub mod driver;
pub mod engage;
pub mod failsafe;
pub mod feeds;
pub mod geodetic;
pub mod inbound;
#[cfg(feature = "rerun")]
pub mod live;
pub mod messages;
pub mod mission;
pub mod navigator;
pub mod schedule;
pub mod state;
pub mod streams;
pub mod world_obstacles;

use config::DriverConfig;
use driver::{Driver, DriverError, Outcome, Report};
use engage::{Phase, VehicleStatus};
use seaband_link::endpoint::LinkCounters;

/// Why a run could not start or go on.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The vehicle description.
    #[error("vehicle: {0}")]
    Vehicle(#[from] seaband_vehicles::VehicleError),
    /// Planner or guidance parameters.
    #[error(transparent)]
    Navigator(#[from] band_nav::NavConfigError),
    /// The world file of the virtual obstacles.
    #[error("obstacles.world: {0}")]
    World(#[from] world_obstacles::WorldObstacleError),
    /// Sockets, keys, the log.
    #[error(transparent)]
    Driver(#[from] DriverError),
}

/// What a run ended with.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Why it ended.
    pub outcome: Outcome,
    /// The final report.
    pub report: Report,
    /// Where the driver stood with the vehicle at the end.
    pub phase: Phase,
    /// The vehicle's last heartbeat (mode, armed), if the link was up.
    pub vehicle: Option<VehicleStatus>,
    /// Planner cycle-time median (s).
    pub planner_median_s: Option<f64>,
    /// Planner cycle-time max (s).
    pub planner_max_s: Option<f64>,
    /// Link counters at the end.
    pub link: LinkCounters,
}

/// What [`check_config`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigCheck {
    /// The number of virtual obstacles.
    pub virtual_obstacles: usize,
    /// The failed motors and what they cost ([`band_nav::BandNavigator::fault_summary`]),
    /// `None` while all are healthy.
    pub faults: Option<String>,
}

/// Checks everything `cfg` names (the vehicle URDF, its failed motors, the planner
/// parameters, the world file, the signing key, the geodetic origin) without opening
/// sockets.
pub fn check_config(cfg: &DriverConfig) -> Result<ConfigCheck, RunError> {
    let model = seaband_vehicles::load_urdf(cfg.resolve(&cfg.vehicle.model))?;
    let nav = band_nav::BandNavigator::from_config(cfg, &model)?;
    driver::signing_config(cfg).map_err(DriverError::Key)?;
    driver::origin_frame(cfg).map_err(DriverError::Origin)?;
    Ok(ConfigCheck {
        virtual_obstacles: match &cfg.obstacles.world {
            Some(w) => world_obstacles::load(&cfg.resolve(w))?.len(),
            None => 0,
        },
        faults: nav.fault_summary(),
    })
}

/// Builds the real navigator (the pilot, with its force controller for `MANUAL_CONTROL`) from `cfg` and runs the driver
/// until the mission is complete or `stop` says so.
pub fn run_from_config(
    cfg: DriverConfig,
    stop: impl FnMut(&Driver<band_nav::BandNavigator>) -> bool,
) -> Result<RunSummary, RunError> {
    let vehicle = seaband_vehicles::load_urdf(cfg.resolve(&cfg.vehicle.model))?;
    let nav = band_nav::BandNavigator::from_config(&cfg, &vehicle)?;
    if let Some(line) = nav.fault_summary() {
        println!("seaband-driver: {line}");
    }
    let virtual_obstacles = match &cfg.obstacles.world {
        Some(w) => world_obstacles::load(&cfg.resolve(w))?,
        None => Vec::new(),
    };
    let mut d = Driver::new(cfg, nav)?;
    for (id, o) in virtual_obstacles {
        d.add_virtual_obstacle(id, o);
    }
    let outcome = d.run(stop)?;
    Ok(RunSummary {
        outcome,
        report: d.report.clone(),
        phase: d.engagement.phase(),
        vehicle: d.vehicle(),
        planner_median_s: d.stats.median_s(),
        planner_max_s: d.stats.max_s(),
        link: d.link.counters,
    })
}
