//! `seaband`: run, validate and test underwater-vehicle worlds; plan bands; inspect vehicles.
//!
//! One file per subcommand. Exit codes: `0` success, `1` a run finished but an
//! expectation failed (or a test world failed), `2` bad input (a world or URDF
//! that does not load, bad arguments).

mod band;
mod bench;
mod figures;
mod list;
mod plan;
mod run;
mod sweep;
mod test;
mod validate;
mod vehicle;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// seaband — elastic-band 3D path planning and obstacle avoidance for underwater vehicles.
#[derive(Debug, Parser)]
#[command(name = "seaband", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a world headless and print its summary; exits 1 if an expectation fails.
    Run(run::Args),
    /// Check world files without running them.
    Validate(validate::Args),
    /// List the worlds in a directory with their descriptions.
    List(list::Args),
    /// Run every world in a directory and print a pass/fail table.
    Test(test::Args),
    /// Plan the band for a world's geometry at t = 0 (no simulation), as JSON.
    Plan(plan::Args),
    /// Inspect vehicle descriptions.
    Vehicle(vehicle::Args),
    /// Planner and simulator benchmark figures, as JSON.
    Bench(bench::Args),
    /// Run the paper's six cases with both bands and draw the figures of docs/reproduction.md.
    Figures(figures::Args),
    /// Monte-Carlo sweeps: run (a shard of) a spec, merge shards, report, replay a case.
    Sweep(sweep::Args),
}

/// Writes `text` and a newline to stdout; a closed pipe (`seaband plan W | head`) is not
/// an error worth a panic.
pub(crate) fn emit_stdout(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}");
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => run::main(a),
        Command::Validate(a) => validate::main(a),
        Command::List(a) => list::main(a),
        Command::Test(a) => test::main(a),
        Command::Plan(a) => plan::main(a),
        Command::Vehicle(a) => vehicle::main(a),
        Command::Bench(a) => bench::main(a),
        Command::Figures(a) => figures::main(a),
        Command::Sweep(a) => sweep::main(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e:#}");
            ExitCode::from(2)
        }
    }
}
