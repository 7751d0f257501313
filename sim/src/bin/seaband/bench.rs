//! `seaband bench`: planner and simulator figures as JSON (the project's own bench command;
//! criterion benches live in `planner/benches` and `sim/benches`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use seaband_sim::gnc::{RunOptions, run};
use serde::Serialize;

/// Arguments of `seaband bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Worlds to run headless (default: every world in `worlds/`).
    worlds: Vec<PathBuf>,
    /// Runs per world (the best is reported).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
}

#[derive(Serialize)]
struct WorldBench {
    world: String,
    simulated_s: f64,
    best_wall_s: f64,
    real_time_factor: f64,
    planner_updates: u64,
    planner_median_us: f64,
    planner_max_us: f64,
    passed: bool,
}

#[derive(Serialize)]
struct BenchOut {
    machine: String,
    profile: &'static str,
    worlds: Vec<WorldBench>,
}

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    let files = if args.worlds.is_empty() {
        seaband_sim::worlds_in(std::path::Path::new("worlds"))?
    } else {
        args.worlds.clone()
    };
    let mut results = Vec::new();
    for path in files {
        let (_world, built) = match seaband_sim::build::load(&path) {
            Ok(x) => x,
            Err(e) => {
                eprintln!("{e}");
                return Ok(ExitCode::from(2));
            }
        };
        let mut best: Option<seaband_sim::gnc::RunOutput> = None;
        let mut best_wall = f64::INFINITY;
        for _ in 0..args.repeat.max(1) {
            let t0 = Instant::now();
            let out = run(&built, &RunOptions::default())?;
            let wall = t0.elapsed().as_secs_f64();
            if wall < best_wall {
                best_wall = wall;
                best = Some(out);
            }
        }
        let out = best.expect("at least one run");
        results.push(WorldBench {
            world: out.metrics.world.clone(),
            simulated_s: out.metrics.duration_s,
            best_wall_s: best_wall,
            real_time_factor: out.metrics.duration_s / best_wall,
            planner_updates: out.metrics.planner.updates,
            planner_median_us: out.timing.planner_median_us,
            planner_max_us: out.timing.planner_max_us,
            passed: out.metrics.passed,
        });
    }
    let machine = format!(
        "{} cores, {}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        std::env::consts::ARCH
    );
    let out = BenchOut {
        machine,
        profile: if cfg!(debug_assertions) {
            "dev (debug assertions on: use --release for figures)"
        } else {
            "release"
        },
        worlds: results,
    };
    crate::emit_stdout(&serde_json::to_string_pretty(&out)?);
    Ok(ExitCode::SUCCESS)
}
