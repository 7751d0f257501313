//! `seaband test [DIR]`: run every world, print a pass/fail table, exit non-zero on any failure.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use seaband_sim::gnc::{RunOptions, run};

/// Arguments of `seaband test`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory of world files.
    #[arg(default_value = "worlds")]
    dir: PathBuf,
    /// Also write a JUnit XML report to this file.
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Override the band of every world (`[planner] discretization`, `step_rule`,
    /// `max_iterations`): `paper` for the band as printed (Eq. 10 and 18 per bubble, one
    /// pass of Algorithm 1 lines 10–14 per update), `default` for seaband's band.
    #[arg(long, value_enum, value_name = "BAND")]
    band: Option<crate::band::BandChoice>,
}

struct Outcome {
    name: String,
    passed: bool,
    sim_s: Option<f64>,
    seconds: f64,
    detail: String,
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    let files = seaband_sim::worlds_in(&args.dir)?;
    if files.is_empty() {
        eprintln!("no world files (*.toml) in {}", args.dir.display());
        return Ok(ExitCode::from(2));
    }
    let mut outcomes = Vec::new();
    if let Some(b) = args.band {
        println!("band: {} (overrides every world's band)", b.name());
    }
    println!(
        "{:<30} {:<6} {:>8} {:>9}  detail",
        "world", "result", "sim s", "wall s"
    );
    for path in files {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let started = std::time::Instant::now();
        let failed_to_load = |detail: String| Outcome {
            name: name.clone(),
            passed: false,
            sim_s: None,
            seconds: 0.0,
            detail,
        };
        let outcome = match seaband_sim::build::load(&path) {
            Err(e) => failed_to_load(e.to_string().lines().next().unwrap_or("invalid").into()),
            Ok((_world, mut built)) => {
                crate::band::apply(args.band, &mut built);
                match run(&built, &RunOptions::default()) {
                    Err(e) => Outcome {
                        seconds: started.elapsed().as_secs_f64(),
                        ..failed_to_load(e.to_string())
                    },
                    Ok(out) => {
                        let failed: Vec<String> = out
                            .metrics
                            .expectations
                            .iter()
                            .filter(|e| !e.passed)
                            .map(|e| format!("{}: {}", e.expectation, e.measured))
                            .collect();
                        Outcome {
                            name: out.metrics.world.clone(),
                            passed: out.metrics.passed,
                            sim_s: Some(out.metrics.duration_s),
                            seconds: started.elapsed().as_secs_f64(),
                            detail: if failed.is_empty() {
                                let all = out.metrics.expectations.len();
                                let known =
                                    out.metrics.expectations.iter().filter(|e| !e.held).count();
                                if known == 0 {
                                    format!("{all} expectations held")
                                } else {
                                    format!(
                                        "{} of {all} expectations held, {known} failed as known (xfail)",
                                        all - known
                                    )
                                }
                            } else {
                                failed.join("; ")
                            },
                        }
                    }
                }
            }
        };
        println!(
            "{:<30} {:<6} {:>8} {:>9.2}  {}",
            outcome.name,
            if outcome.passed { "pass" } else { "FAIL" },
            outcome.sim_s.map_or("-".to_string(), |s| format!("{s:.1}")),
            outcome.seconds,
            outcome.detail
        );
        outcomes.push(outcome);
    }
    let failed = outcomes.iter().filter(|o| !o.passed).count();
    println!("{} passed, {} failed", outcomes.len() - failed, failed);
    if let Some(path) = &args.junit {
        let mut x = String::new();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<testsuite name="seaband worlds" tests="{}" failures="{}">"#,
            outcomes.len(),
            failed
        );
        for o in &outcomes {
            let _ = write!(
                x,
                r#"  <testcase classname="worlds" name="{}" time="{:.3}">"#,
                xml_escape(&o.name),
                o.seconds
            );
            if !o.passed {
                let _ = write!(x, r#"<failure message="{}"/>"#, xml_escape(&o.detail));
            }
            let _ = writeln!(x, "</testcase>");
        }
        let _ = writeln!(x, "</testsuite>");
        std::fs::write(path, x)?;
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
