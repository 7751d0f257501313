//! `seaband sweep`: Monte-Carlo sweeps of worlds (the `seaband-sweep` crate) run on this
//! simulator, sharded over Slurm job arrays or Kubernetes Indexed Jobs.
//!
//! ```text
//! seaband sweep SPEC [--shard K/N] [--out DIR]      run (a shard of) a sweep
//! seaband sweep merge DIR -o results.parquet        join the shards (.parquet or .csv)
//! seaband sweep report results.parquet -o report.html
//! seaband sweep replay SPEC CASE_ID --rerun spawn   watch one case in the viewer
//! seaband sweep list SPEC                           the cases, their ids and seeds
//! seaband sweep bench SPEC                          throughput and per-case overhead
//! ```
//!
//! The simulator is reached through one function, [`simulate`]; everything else is the
//! sweep crate's.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use seaband_sweep::{CaseMetrics, CaseRunner, Progress, Shard, ShardOptions, Spec};

/// Arguments of `seaband sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Merge the shard files of a directory into one table (`.parquet` or `.csv`).
    Merge(MergeArgs),
    /// Write the HTML report of a results table (or of a directory of shards).
    Report(ReportArgs),
    /// Run one case of a sweep again, with a recording (e.g. `--rerun spawn`).
    Replay(ReplayArgs),
    /// List the cases of a spec: number, id, seed.
    List(ListArgs),
    /// Measure throughput (1 thread against all) and the sweep's per-case overhead.
    Bench(BenchArgs),
}

/// `seaband sweep SPEC`.
#[derive(Debug, clap::Args)]
struct RunArgs {
    /// The sweep spec (TOML; see `sweeps/` and the README).
    #[arg(required = true)]
    spec: Option<PathBuf>,
    /// Run shard K of N (cases with number mod N = K). Default: from
    /// SLURM_ARRAY_TASK_ID/_MIN/_STEP/_COUNT, or JOB_COMPLETION_INDEX with --shards or
    /// SEABAND_SHARD_COUNT, else 0/1.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// The shard count for a Kubernetes Indexed Job (K comes from JOB_COMPLETION_INDEX).
    #[arg(long, value_name = "N")]
    shards: Option<u32>,
    /// Output directory of the shard files. Default: `runs/sweeps/<sweep name>`.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads. Default: SLURM_CPUS_PER_TASK, else the machine's cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Run the shard again even if its file exists (and drop its journal).
    #[arg(long)]
    force: bool,
    /// No progress display.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Debug, clap::Args)]
struct MergeArgs {
    /// The directory with the shard files.
    dir: PathBuf,
    /// The table to write: `.parquet` or `.csv`.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// Write the table even if cases are missing (exit code 1 all the same).
    #[arg(long)]
    allow_missing: bool,
}

#[derive(Debug, clap::Args)]
struct ReportArgs {
    /// A merged table (`.parquet`, `.csv`) or a directory of shard files.
    results: PathBuf,
    /// The page to write.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// The spec path to put in replay commands (default: the one the table records;
    /// needed for a CSV table).
    #[arg(long, value_name = "SPEC")]
    spec: Option<String>,
    /// Worst cases to list (default: the spec's `[report] worst`, 10).
    #[arg(long)]
    worst: Option<usize>,
    /// Also write each plot as an SVG file here.
    #[arg(long, value_name = "DIR")]
    svg_dir: Option<PathBuf>,
    /// Also write the summary tables as Markdown here.
    #[arg(long, value_name = "FILE")]
    markdown: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
struct ReplayArgs {
    /// The sweep spec.
    spec: PathBuf,
    /// The case id (as in the table's `case_id` column) or case number.
    case: String,
    /// Refuse to replay unless the spec hash starts with this (as the report prints it):
    /// the spec or its worlds changed since the sweep ran otherwise.
    #[arg(long, value_name = "HEX")]
    hash: Option<String>,
    /// Print the case's world (TOML, overrides and seed applied) instead of running it.
    #[arg(long)]
    print_world: bool,
    /// Where the recording goes: `off`, `spawn`, `connect[=URL]` or `save=FILE`.
    /// Default: save to `runs/<world>.rrd`.
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "TARGET")]
    rerun: Option<seaband_sim::recording::RerunTarget>,
}

#[derive(Debug, clap::Args)]
struct ListArgs {
    /// The sweep spec.
    spec: PathBuf,
    /// Print only the number of cases.
    #[arg(long)]
    count: bool,
}

#[derive(Debug, clap::Args)]
struct BenchArgs {
    /// The sweep spec (every case is run once per thread count).
    spec: PathBuf,
    /// Thread counts to measure, e.g. `1,2`. Default: 1 and the machine's cores.
    #[arg(long, value_delimiter = ',')]
    jobs: Vec<usize>,
}

/// Loads `world` (a world file as a table, relative paths against `source`), builds it and
/// runs it, with `sink` recording if given. The one place `seaband sweep` calls the
/// simulator (`scenario::parse_world`, `build::build`, `gnc::run_with_sink`).
fn simulate(
    world: &toml::Table,
    source: &Path,
    sink: Option<&mut dyn seaband_sim::telemetry::TelemetrySink>,
    run: bool,
) -> Result<Option<Simulated>, String> {
    let text = toml::to_string(world).map_err(|e| format!("cannot write the case world: {e}"))?;
    let context = "in the case's world (overrides applied; lines refer to it, see `seaband sweep replay --print-world`)";
    let loaded =
        seaband_sim::scenario::parse_world(&text, source).map_err(|e| format!("{e}\n{context}"))?;
    let built = seaband_sim::build::build(&loaded).map_err(|e| format!("{e}\n{context}"))?;
    if !run {
        return Ok(None);
    }
    let options = seaband_sim::gnc::RunOptions::default();
    let out = seaband_sim::gnc::run_with_sink(&built, &options, sink).map_err(|e| e.to_string())?;
    Ok(Some(Simulated { loaded, built, out }))
}

struct Simulated {
    loaded: seaband_sim::scenario::LoadedWorld,
    built: seaband_sim::build::BuiltWorld,
    out: seaband_sim::gnc::RunOutput,
}

/// The sweep's metrics of a finished run.
fn metrics_of(out: &seaband_sim::gnc::RunOutput) -> CaseMetrics {
    let m = &out.metrics;
    CaseMetrics {
        passed: m.passed,
        mission_complete: m.mission_complete,
        time_to_goal_s: m.mission_time_s,
        // As the `min_clearance` expectation's `any`: every obstacle and the net.
        min_clearance_m: m
            .clearances
            .iter()
            .filter(|c| c.target != "seafloor" && c.target != "surface")
            .map(|c| c.min_m)
            .min_by(f64::total_cmp),
        clearances: m
            .clearances
            .iter()
            .map(|c| (c.target.clone(), c.min_m))
            .collect(),
        collisions: m.collisions.len() as u64,
        waypoints_reached: m
            .waypoints
            .iter()
            .filter(|w| w.reached_at_s.is_some())
            .count() as u64,
        path_length_m: m.path_length_m,
        simulated_s: m.duration_s,
        planner_blocked: m.planner.blocked,
        planner_degraded: m.planner.degraded,
        failed_expectations: m
            .expectations
            .iter()
            .filter(|e| !e.passed)
            .map(|e| format!("{} ({})", e.expectation, e.measured))
            .collect(),
        run_wall_s: out.timing.wall_time_s,
    }
}

/// The simulator as the sweep's case runner.
struct Simulator;

impl CaseRunner for Simulator {
    fn run(&self, world: &toml::Table, source: &Path, _seed: u64) -> Result<CaseMetrics, String> {
        // The seed is already the world's `[world] seed`.
        let s = simulate(world, source, None, true)?.ok_or("no run")?;
        Ok(metrics_of(&s.out))
    }

    fn check(&self, world: &toml::Table, source: &Path) -> Result<(), String> {
        simulate(world, source, None, false).map(|_| ())
    }
}

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Some(Command::Merge(a)) => merge(a),
        Some(Command::Report(a)) => report(a),
        Some(Command::Replay(a)) => replay(a),
        Some(Command::List(a)) => list(a),
        Some(Command::Bench(a)) => bench(a),
        None => run(args.run),
    }
}

/// Loads a spec; bad specs print their located errors and give exit code 2.
fn load_spec(path: &Path) -> Result<Spec, ExitCode> {
    Spec::load(path).map_err(|e| {
        eprintln!("{e}");
        ExitCode::from(2)
    })
}

fn run(a: RunArgs) -> anyhow::Result<ExitCode> {
    let Some(spec_path) = a.spec else {
        anyhow::bail!("give a sweep spec: seaband sweep SPEC.toml");
    };
    let spec = match load_spec(&spec_path) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    let shard = match a.shard {
        Some(s) => s,
        None => Shard::from_env(|k| std::env::var(k).ok(), a.shards)?,
    };
    let out_dir = a
        .out
        .unwrap_or_else(|| Path::new("runs").join("sweeps").join(&spec.name));
    let options = ShardOptions {
        shard,
        out_dir: out_dir.clone(),
        jobs: a.jobs.unwrap_or_else(seaband_sweep::default_jobs),
        progress: if a.quiet {
            Progress::Off
        } else {
            Progress::Auto
        },
        force: a.force,
    };
    if !a.quiet {
        eprintln!(
            "sweep {} (spec {}): shard {shard} of {} cases, {} thread{}",
            spec.name,
            spec.hash().short(),
            spec.case_count(),
            options.jobs,
            if options.jobs == 1 { "" } else { "s" }
        );
    }
    let s = match seaband_sweep::run_shard(&spec, &Simulator, &options) {
        Ok(s) => s,
        Err(e @ seaband_sweep::SweepError::Spec(_)) => {
            eprintln!("{e}");
            return Ok(ExitCode::from(2));
        }
        Err(e) => return Err(e.into()),
    };
    if s.already_complete {
        println!(
            "shard {} is already complete: {} ({} cases); --force runs it again",
            s.shard,
            s.file.display(),
            s.cases
        );
    } else {
        println!(
            "shard {}: {} cases ({} run now, {} resumed from the journal): {} passed, {} failed, {} errors; {:.1} s",
            s.shard,
            s.cases,
            s.ran,
            s.resumed,
            s.passed,
            s.cases - s.passed - s.errors,
            s.errors,
            s.wall_s
        );
        println!("  results  {}", s.file.display());
    }
    if shard.count == 1 {
        println!(
            "  next     seaband sweep merge {} -o {}/results.parquet",
            out_dir.display(),
            out_dir.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn merge(a: MergeArgs) -> anyhow::Result<ExitCode> {
    seaband_sweep::Format::of(&a.output)?;
    let m = seaband_sweep::merge_dir(&a.dir)?;
    for j in &m.unfinished {
        eprintln!(
            "warning: {} is the journal of a shard that was interrupted or is still running",
            j.display()
        );
    }
    if !m.duplicates.is_empty() {
        let cases: Vec<u64> = m.duplicates.iter().map(|d| d.0).collect();
        eprintln!(
            "warning: {} case(s) are in more than one shard file, with identical results (shards of different N in one directory?): {}",
            cases.len(),
            seaband_sweep::merge::ranges(&cases)
        );
    }
    let total = m.table.meta.cases_total;
    if !m.missing.is_empty() {
        eprintln!(
            "error: {} of {total} cases are missing: {}",
            m.missing.len(),
            seaband_sweep::merge::ranges(&m.missing)
        );
        if !a.allow_missing {
            eprintln!("  run the shards that hold them again (or merge with --allow-missing)");
            return Ok(ExitCode::from(1));
        }
    }
    seaband_sweep::write_table(&m.table, &a.output)?;
    println!(
        "merged {} shard file(s): {} of {total} cases -> {}",
        m.files.len(),
        m.table.rows.len(),
        a.output.display()
    );
    Ok(if m.missing.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn report(a: ReportArgs) -> anyhow::Result<ExitCode> {
    let table = if a.results.is_dir() {
        let m = seaband_sweep::merge_dir(&a.results)?;
        if !m.missing.is_empty() {
            eprintln!(
                "warning: {} cases are missing; the report covers the {} present",
                m.missing.len(),
                m.table.rows.len()
            );
        }
        m.table
    } else {
        seaband_sweep::read_table(&a.results)?
    };
    if table.meta.spec.is_empty() && a.spec.is_none() {
        eprintln!(
            "note: a CSV table does not record its spec; give --spec SPEC for the replay commands"
        );
    }
    let options = seaband_sweep::HtmlOptions {
        spec: a.spec,
        worst: a.worst,
        svg_dir: a.svg_dir,
    };
    let r = seaband_sweep::write_report(&table, &a.output, &options)?;
    if let Some(md) = &a.markdown {
        std::fs::write(md, &r.markdown)
            .with_context(|| format!("cannot write {}", md.display()))?;
    }
    println!(
        "report of {} cases with {} plots -> {}",
        table.rows.len(),
        r.plots.len(),
        a.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn replay(a: ReplayArgs) -> anyhow::Result<ExitCode> {
    let spec = match load_spec(&a.spec) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    if let Some(h) = &a.hash
        && !spec.hash().hex().starts_with(&h.to_ascii_lowercase())
    {
        eprintln!(
            "error: the spec hash is {}, not {h}…: {} or one of its worlds changed since the sweep ran, so this case would not be the one in the report",
            spec.hash().short(),
            a.spec.display()
        );
        return Ok(ExitCode::from(2));
    }
    let case = match a.case.parse::<u64>() {
        Ok(i) => spec.case(i),
        Err(_) => spec.case_by_id(&a.case),
    };
    let Some(case) = case else {
        eprintln!(
            "error: {} has no case `{}` (see `seaband sweep list {}`)",
            a.spec.display(),
            a.case,
            a.spec.display()
        );
        return Ok(ExitCode::from(2));
    };
    let world = spec.case_world(&case)?;
    let source = spec.worlds[case.world].path.clone();
    if a.print_world {
        let text = toml::to_string(&world)?;
        crate::emit_stdout(&format!(
            "# case {} `{}` of sweep {} (spec {}); relative paths are relative to {}\n{text}",
            case.index,
            case.id,
            spec.name,
            spec.hash().short(),
            source.display()
        ));
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!(
        "replaying case {} `{}` (seed {})",
        case.index, case.id, case.seed
    );

    #[cfg(feature = "rerun")]
    let target = a.rerun.clone().unwrap_or_else(|| {
        seaband_sim::recording::save_under(Path::new("runs"), &spec.worlds[case.world].key)
    });
    #[cfg(feature = "rerun")]
    let mut rerun_sink =
        seaband_sim::recording::RerunSink::new(target.clone(), "seaband", &case.id)
            .context("cannot open the Rerun recording")?;
    #[cfg(feature = "rerun")]
    let sink: Option<&mut dyn seaband_sim::telemetry::TelemetrySink> = rerun_sink
        .as_mut()
        .map(|s| s as &mut dyn seaband_sim::telemetry::TelemetrySink);
    #[cfg(not(feature = "rerun"))]
    let sink: Option<&mut dyn seaband_sim::telemetry::TelemetrySink> = None;

    let s = simulate(&world, &source, sink, true)
        .map_err(|e| anyhow::anyhow!(e))?
        .ok_or_else(|| anyhow::anyhow!("no run"))?;
    #[cfg(feature = "rerun")]
    drop(rerun_sink);
    print!(
        "{}",
        seaband_sim::report::summary(&s.loaded, &s.built, &s.out)
    );
    #[cfg(feature = "rerun")]
    if let seaband_sim::recording::RerunTarget::Save(p) = &target {
        println!("  recording    {} (view it: `rerun {}`)", p, p);
    }
    println!("{}", if s.out.metrics.passed { "PASS" } else { "FAIL" });
    Ok(if s.out.metrics.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn list(a: ListArgs) -> anyhow::Result<ExitCode> {
    let spec = match load_spec(&a.spec) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    if a.count {
        crate::emit_stdout(&spec.case_count().to_string());
        return Ok(ExitCode::SUCCESS);
    }
    let mut s = format!(
        "# sweep {} (spec {}): {} cases\n# case\tseed\tid\n",
        spec.name,
        spec.hash().hex(),
        spec.case_count()
    );
    for c in spec.cases() {
        s.push_str(&format!("{}\t{}\t{}\n", c.index, c.seed, c.id));
    }
    crate::emit_stdout(s.trim_end());
    Ok(ExitCode::SUCCESS)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn bench(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let spec = match load_spec(&a.spec) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = if a.jobs.is_empty() {
        vec![1, cores]
    } else {
        a.jobs.clone()
    };
    let cases = spec.case_count() as f64;
    let tmp = std::env::temp_dir().join(format!("seaband-sweep-bench-{}", std::process::id()));
    let load_before = load_average();
    let mut rows = Vec::new();
    let mut one_thread_wall = None;
    let mut reference: Option<Vec<u8>> = None;
    for &j in &jobs {
        let dir = tmp.join(format!("jobs-{j}"));
        let options = ShardOptions {
            shard: Shard::WHOLE,
            out_dir: dir.clone(),
            jobs: j,
            progress: Progress::Off,
            force: true,
        };
        let t0 = Instant::now();
        let s = seaband_sweep::run_shard(&spec, &Simulator, &options)?;
        let wall = t0.elapsed().as_secs_f64();
        // The thread count must not change a byte of the results.
        let bytes = std::fs::read(&s.file)?;
        match &reference {
            None => reference = Some(bytes),
            Some(r) => anyhow::ensure!(
                *r == bytes,
                "the results with {j} threads differ from the first run's"
            ),
        }
        if j == 1 {
            one_thread_wall = Some(wall);
        }
        rows.push(serde_json::json!({
            "jobs": j,
            "wall_s": wall,
            "cases_per_s": cases / wall,
            "sum_run_s": s.run_s,
            "speedup_vs_1_thread": one_thread_wall.map(|w| w / wall),
            // Everything but the runs themselves (preflight, overrides, loading and
            // building each case world, rows, journal, result file), per case; with one
            // thread this is wall time, with more it is spread over the threads.
            "overhead_per_case_ms": (wall * j as f64 - s.run_s).max(0.0) / cases * 1e3,
            "sweep_side_per_case_ms": (s.case_s - s.run_s).max(0.0) / cases * 1e3,
        }));
    }
    let _ = std::fs::remove_dir_all(&tmp);
    let out = serde_json::json!({
        "spec": a.spec.display().to_string(),
        "cases": spec.case_count(),
        "machine": format!("{cores} cores, {}", std::env::consts::ARCH),
        "profile": if cfg!(debug_assertions) { "dev (use --release for figures)" } else { "release" },
        "load_average_before": load_before,
        "load_average_after": load_average(),
        "runs": rows,
    });
    crate::emit_stdout(&serde_json::to_string_pretty(&out)?);
    Ok(ExitCode::SUCCESS)
}
