//! `seaband run WORLD`: run a world headless, print its summary, evaluate its expectations.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use seaband_sim::gnc::{RunOptions, RunOutput, SimRun};
use seaband_sim::telemetry::TelemetrySink;

/// Arguments of `seaband run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world file.
    world: PathBuf,
    /// Print the run's metrics as JSON (deterministic for a world and seed) instead of the summary.
    #[arg(long)]
    json: bool,
    /// With `--json`: add the wall-clock figures (real-time factor, planner times), which vary
    /// from run to run.
    #[arg(long)]
    timing: bool,
    /// Write the time series (one row per GNC step) as CSV to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Override the world's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override the band of every world (`[planner] discretization`, `step_rule`,
    /// `max_iterations`): `paper` for the band as printed (Eq. 10 and 18 per bubble, one
    /// pass of Algorithm 1 lines 10–14 per update), `default` for seaband's band.
    #[arg(long, value_enum, value_name = "BAND")]
    band: Option<crate::band::BandChoice>,
    /// Where the Rerun recording goes: `off`, `spawn`, `connect[=URL]` or `save=FILE`.
    /// Default: save to `runs/<world>.rrd`.
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "TARGET")]
    rerun: Option<seaband_sim::recording::RerunTarget>,
    /// Software in the loop: publish the simulated vehicle over MAVLink at this address
    /// (`udpin:HOST:PORT` or `udpout:HOST:PORT`) and follow the setpoints of a GCS such as
    /// `seaband-driver`, instead of running the simulator's own planner and guidance.
    #[arg(long, value_name = "ADDR")]
    mavlink: Option<String>,
    /// With `--mavlink`: stop publishing the vehicle state after this simulated time (s),
    /// to exercise the driver's stale-state failsafe.
    #[arg(long, value_name = "SECONDS", requires = "mavlink")]
    mavlink_stop_state_after: Option<f64>,
    /// With `--mavlink`: the ArduSub flight mode the simulated vehicle starts in (default
    /// GUIDED). A driver that flies `MANUAL_CONTROL` engages at once on a vehicle already
    /// in MANUAL, instead of first switching it over the link.
    #[arg(long, value_name = "MODE", requires = "mavlink", value_enum)]
    mavlink_mode: Option<SilMode>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// ArduSub flight modes the SIL vehicle can start in.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SilMode {
    /// GUIDED: velocity + yaw setpoints (`SET_POSITION_TARGET_LOCAL_NED`).
    Guided,
    /// MANUAL: `MANUAL_CONTROL` forces.
    Manual,
    /// STABILIZE: `MANUAL_CONTROL` forces (the SIL treats it as MANUAL).
    Stabilize,
    /// ALT_HOLD: `MANUAL_CONTROL` forces (the SIL treats it as MANUAL).
    AltHold,
}

impl SilMode {
    fn custom_mode(self) -> u32 {
        use seaband_sim::sil::{MODE_ALT_HOLD, MODE_GUIDED, MODE_MANUAL, MODE_STABILIZE};
        match self {
            Self::Guided => MODE_GUIDED,
            Self::Manual => MODE_MANUAL,
            Self::Stabilize => MODE_STABILIZE,
            Self::AltHold => MODE_ALT_HOLD,
        }
    }
}

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    let (world, mut built) = match seaband_sim::build::load(&args.world) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("{e}");
            return Ok(ExitCode::from(2));
        }
    };
    for w in world.warnings.iter().chain(&built.warnings) {
        eprint!("{w}");
    }
    crate::band::apply(args.band, &mut built);
    let options = RunOptions {
        seed: args.seed,
        collect_series: args.csv.is_some(),
        progress_every_s: Some(built.duration_s / 100.0),
    };

    // Recording.
    #[cfg(feature = "rerun")]
    let target = args.rerun.clone().unwrap_or_else(|| {
        seaband_sim::recording::save_under(std::path::Path::new("runs"), &built.name)
    });
    #[cfg(feature = "rerun")]
    let mut rerun_sink =
        seaband_sim::recording::RerunSink::new(target.clone(), "seaband", &built.name)
            .context("cannot open the Rerun recording")?;
    #[cfg(feature = "rerun")]
    let sink: Option<&mut dyn TelemetrySink> =
        rerun_sink.as_mut().map(|s| s as &mut dyn TelemetrySink);
    #[cfg(not(feature = "rerun"))]
    let sink: Option<&mut dyn TelemetrySink> = None;

    // Software in the loop.
    let mut sil = match &args.mavlink {
        Some(addr) => {
            let cfg = seaband_sim::sil::SilConfig {
                stop_state_after_s: args.mavlink_stop_state_after,
                initial_mode: args
                    .mavlink_mode
                    .map_or(seaband_sim::sil::MODE_GUIDED, SilMode::custom_mode),
                ..Default::default()
            };
            Some(
                seaband_sim::sil::MavlinkSil::open(addr, cfg)
                    .with_context(|| format!("cannot open the MAVLink link {addr}"))?,
            )
        }
        None => None,
    };
    let external = sil
        .as_mut()
        .map(|s| s as &mut dyn seaband_sim::external::ExternalCommand);

    let show_progress = !args.quiet && !args.json && std::io::stderr().is_terminal();
    let mut bar = |t: f64, total: f64| {
        let frac = (t / total).clamp(0.0, 1.0);
        let n = (frac * 30.0) as usize;
        eprint!(
            "\r  [{}{}] {:5.1} / {:.0} s",
            "#".repeat(n),
            " ".repeat(30 - n),
            t,
            total
        );
        let _ = std::io::stderr().flush();
    };
    let progress: Option<&mut dyn FnMut(f64, f64)> =
        if show_progress { Some(&mut bar) } else { None };
    let out = SimRun::new(&built, &options)
        .and_then(|run| {
            run.with_sink(sink)
                .with_external(external)
                .with_progress(progress)
                .run_to_end()
        })
        .with_context(|| format!("run of {} failed", args.world.display()))?;
    if show_progress {
        eprint!("\r{:60}\r", "");
    }
    #[cfg(feature = "rerun")]
    drop(rerun_sink);

    if let Some(path) = &args.csv {
        seaband_sim::report::write_csv(path, &out.series)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if args.json {
        let text = seaband_sim::report::json(&out, args.timing)?;
        crate::emit_stdout(&text);
    } else {
        print!("{}", seaband_sim::report::summary(&world, &built, &out));
        #[cfg(feature = "rerun")]
        match &target {
            seaband_sim::recording::RerunTarget::Save(p) => {
                println!("  recording    {} (view it: `rerun {}`)", p, p)
            }
            seaband_sim::recording::RerunTarget::Off => {}
            other => println!("  recording    streamed ({other})"),
        }
        if let Some(path) = &args.csv {
            println!("  time series  {}", path.display());
        }
        if let Some(s) = &sil {
            let c = s.counters;
            println!(
                "  mavlink      {} setpoints, {} lock-step timeouts; {} datagrams: {} accepted, \
                 {} malformed, {} unknown peer, {} wrong address, {} ignored",
                c.setpoints,
                c.lockstep_timeouts,
                c.datagrams,
                c.accepted,
                c.malformed,
                c.unknown_peer,
                c.wrong_address,
                c.ignored
            );
        }
        println!("{}", if out.metrics.passed { "PASS" } else { "FAIL" });
    }
    Ok(exit_code(&out))
}

fn exit_code(out: &RunOutput) -> ExitCode {
    if out.metrics.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
