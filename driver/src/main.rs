//! `seaband-driver`: the elastic-band planner on a real vehicle over MAVLink.
//!
//! ```text
//! seaband-driver run CONFIG.toml        # fly the mission
//! seaband-driver validate CONFIG.toml   # check the config (and the vehicle, world) and exit
//! ```
//!
//! Exit codes: 0 — mission complete (every waypoint reached and the end action
//! done, with `mission.exit_when_done`; or stopped by `--max-time-s` after
//! that); 1 — error (config, sockets, key); 2 — stopped by `--max-time-s`
//! before the mission was complete; 3 — stopped so while the current waypoint
//! was judged unreachable. SIGINT/SIGTERM end the process at once: heartbeats
//! stop, and ArduSub's own GCS failsafe takes over.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use seaband_driver::config::DriverConfig;
use seaband_driver::driver::{MissionState, Outcome};

#[derive(Parser)]
#[command(
    name = "seaband-driver",
    version,
    about = "The seaband elastic-band planner on an ArduSub vehicle over MAVLink"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the driver with CONFIG until the mission is complete.
    Run {
        /// The driver config (TOML; see driver/examples/).
        config: PathBuf,
        /// Stop after this many seconds of wall time.
        #[arg(long)]
        max_time_s: Option<f64>,
    },
    /// Check CONFIG (and the vehicle URDF and world file it names) and exit.
    Validate {
        /// The driver config.
        config: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("seaband-driver: error: {}", describe(e.as_ref()));
            ExitCode::from(1)
        }
    }
}

/// The error and its causes, each cause once: the library's errors already put their cause
/// in their message (`obstacles.world: FILE: No such file or directory`), so a cause whose
/// text is already there is not repeated (anyhow's `{:#}` printed it three times).
fn describe(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let t = c.to_string();
        if !text.contains(&t) {
            text = format!("{text}: {t}");
        }
        cause = c.source();
    }
    text
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Validate { config } => {
            let cfg = DriverConfig::load(&config)?;
            let check = seaband_driver::check_config(&cfg)?;
            println!(
                "{}: ok ({} waypoints, {} virtual obstacles, link {})",
                config.display(),
                cfg.mission.waypoints.len(),
                check.virtual_obstacles,
                cfg.link.address
            );
            if let Some(line) = check.faults {
                println!("{line}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { config, max_time_s } => {
            let cfg = DriverConfig::load(&config)?;
            let started = std::time::Instant::now();
            let summary = seaband_driver::run_from_config(cfg, |_| {
                max_time_s.is_some_and(|t| started.elapsed().as_secs_f64() >= t)
            })?;
            let r = &summary.report;
            let l = &summary.link;
            let ms = |s: Option<f64>| s.map_or("-".into(), |s| format!("{:.3}", s * 1e3));
            let vehicle = summary
                .vehicle
                .map_or("no heartbeat".to_owned(), |v| v.describe());
            println!(
                "seaband-driver: {:?}: {}/{} waypoints, {} cycles; vehicle {} {vehicle}; \
                 planner cycle time median {} ms, max {} ms; \
                 stale-state holds {}, blocked holds {}, standby cycles {}, link losses {}; \
                 link: {} accepted, {} malformed, {} unknown system/component, {} wrong address, \
                 {} unexpected, {} ignored, {} re-pins; signing: {} unsigned, {} bad signature, \
                 {} replayed, {} stale stream",
                summary.outcome,
                r.waypoints_reached,
                r.waypoints_total,
                r.cycles,
                summary.phase.label(),
                ms(summary.planner_median_s),
                ms(summary.planner_max_s),
                r.stale_holds,
                r.blocked_holds,
                r.standby_cycles,
                r.link_losses,
                l.accepted,
                l.malformed,
                l.unknown_peer,
                l.wrong_address,
                l.unexpected,
                l.ignored,
                l.repins,
                l.unsigned,
                l.bad_signature,
                l.replayed,
                l.stale_stream,
            );
            let complete = r.mission == MissionState::Done;
            Ok(match summary.outcome {
                Outcome::MissionComplete => ExitCode::SUCCESS,
                Outcome::Stopped if complete => ExitCode::SUCCESS,
                Outcome::Stopped if r.unreachable => ExitCode::from(3),
                Outcome::Stopped => ExitCode::from(2),
            })
        }
    }
}
