//! Running cases: the [`CaseRunner`] trait the simulator implements, and the parallel
//! executor with its progress display.

use std::io::IsTerminal;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::case::Case;
use crate::metric::CaseMetrics;
use crate::spec::Spec;
use crate::table::Cell;

/// Runs one world. The simulator implements it (`seaband sweep`); this crate knows no
/// simulator.
pub trait CaseRunner: Sync {
    /// Runs `world` (a world file as a table, with the case's overrides and
    /// `[world] seed = seed` applied; relative paths in it resolve against `source`'s
    /// directory) and returns what it measured, or why it could not run.
    fn run(&self, world: &toml::Table, source: &Path, seed: u64) -> Result<CaseMetrics, String>;

    /// Checks that `world` is a valid world without running it (the preflight of
    /// [`Spec::preflight`]): the world format decides which created fields exist.
    /// The default accepts everything.
    fn check(&self, world: &toml::Table, source: &Path) -> Result<(), String> {
        let _ = (world, source);
        Ok(())
    }
}

/// How progress is shown on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A progress bar with ETA (indicatif) when stderr is a terminal, else a line
    /// every 5 % of the cases (for batch logs).
    Auto,
    /// Nothing.
    Off,
}

/// Wall-clock figures of one case (not deterministic; never in the results).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseTiming {
    /// Everything the sweep did for the case: overrides, the runner, the row (s).
    pub total_s: f64,
    /// The run itself as the runner measured it ([`CaseMetrics::run_wall_s`]) (s).
    pub run_s: f64,
}

/// One finished case.
#[derive(Debug, Clone)]
pub struct Finished {
    /// Case number.
    pub case: u64,
    /// Its table row.
    pub row: Vec<Cell>,
    /// Whether it failed with an error.
    pub error: bool,
    /// Timing.
    pub timing: CaseTiming,
}

impl Spec {
    /// The table row of `case` with outcome `result`.
    pub fn row(&self, case: &Case, result: &Result<CaseMetrics, String>) -> Vec<Cell> {
        let mut r = vec![
            Cell::Int(case.index as i64),
            Cell::Text(case.id.clone()),
            Cell::Text(self.worlds[case.world].key.clone()),
        ];
        for (a, v) in self.axes.iter().zip(&case.values) {
            r.push(axis_cell(a.column_type(), v));
        }
        r.push(case.draw.map_or(Cell::Null, |d| Cell::Int(i64::from(d))));
        r.push(Cell::Int(i64::from(case.seed_index)));
        r.push(Cell::Int(i64::try_from(case.seed).unwrap_or(i64::MAX)));
        match result {
            Ok(m) => {
                r.push(Cell::Text("ok".into()));
                r.push(Cell::Null);
                r.extend(self.metrics.iter().map(|x| x.cell(m)));
            }
            Err(e) => {
                r.push(Cell::Text("error".into()));
                r.push(Cell::Text(e.clone()));
                r.extend(self.metrics.iter().map(|_| Cell::Null));
            }
        }
        r
    }

    /// Runs one case: its world, the runner, its row. A panic in the runner is caught
    /// and recorded as the case's error.
    pub fn run_case(&self, case: &Case, runner: &dyn CaseRunner) -> Finished {
        let t0 = Instant::now();
        let result = match self.case_world(case) {
            Ok(world) => {
                let source = &self.worlds[case.world].path;
                catch_unwind(AssertUnwindSafe(|| runner.run(&world, source, case.seed)))
                    .unwrap_or_else(|p| Err(format!("the run panicked: {}", panic_text(&p))))
            }
            Err(e) => Err(e.to_string()),
        };
        let row = self.row(case, &result);
        Finished {
            case: case.index,
            row,
            error: result.is_err(),
            timing: CaseTiming {
                total_s: t0.elapsed().as_secs_f64(),
                run_s: result.as_ref().map_or(0.0, |m| m.run_wall_s),
            },
        }
    }
}

fn axis_cell(ty: crate::table::ColumnType, v: &toml::Value) -> Cell {
    use crate::table::ColumnType as T;
    match (ty, v) {
        (T::Float, toml::Value::Float(x)) => Cell::Float(*x),
        (T::Float, toml::Value::Integer(i)) => Cell::Float(*i as f64),
        (T::Bool, toml::Value::Boolean(b)) => Cell::Bool(*b),
        (_, toml::Value::String(s)) => Cell::Text(s.clone()),
        (_, other) => Cell::Text(other.to_string()),
    }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".into()
    }
}

/// The number of worker threads to use: `SLURM_CPUS_PER_TASK` inside a Slurm job (the
/// CPUs the job was given), else the machine's available parallelism.
pub fn default_jobs() -> usize {
    std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|s| s.trim().parse::<usize>().ok())
        .filter(|n| *n > 0)
        .or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()))
        .unwrap_or(1)
}

/// Runs `cases` on `jobs` threads and calls `done` on the calling thread as each
/// finishes (in completion order, which varies; the rows do not).
pub fn execute(
    spec: &Spec,
    cases: &[Case],
    runner: &dyn CaseRunner,
    jobs: usize,
    progress: Progress,
    mut done: impl FnMut(&Finished),
) {
    let jobs = jobs.clamp(1, cases.len().max(1));
    let next = AtomicUsize::new(0);
    let mut display = ProgressDisplay::new(cases.len(), progress);
    let (tx, rx) = mpsc::channel::<Finished>();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let next = &next;
            s.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(i) else { break };
                    if tx.send(spec.run_case(case, runner)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for f in rx {
            display.tick(f.error);
            done(&f);
        }
    });
    display.finish();
}

enum Display {
    Bar(indicatif::ProgressBar),
    Lines { every: usize, start: Instant },
    Off,
}

struct ProgressDisplay {
    display: Display,
    total: usize,
    done: usize,
    errors: usize,
}

impl ProgressDisplay {
    fn new(total: usize, mode: Progress) -> Self {
        let display = match mode {
            Progress::Off => Display::Off,
            Progress::Auto if std::io::stderr().is_terminal() => {
                let bar = indicatif::ProgressBar::new(total as u64);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "  {bar:30} {pos}/{len} cases  {elapsed_precise} elapsed, ETA {eta_precise}  {msg}",
                    )
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                bar.enable_steady_tick(Duration::from_millis(500));
                Display::Bar(bar)
            }
            Progress::Auto => Display::Lines {
                every: (total / 20).max(1),
                start: Instant::now(),
            },
        };
        Self {
            display,
            total,
            done: 0,
            errors: 0,
        }
    }

    fn tick(&mut self, error: bool) {
        self.done += 1;
        self.errors += usize::from(error);
        match &self.display {
            Display::Bar(b) => {
                b.inc(1);
                if error {
                    b.set_message(format!("{} failed with an error", self.errors));
                }
            }
            Display::Lines { every, start } => {
                if self.done.is_multiple_of(*every) || self.done == self.total {
                    let el = start.elapsed().as_secs_f64();
                    let eta = el / self.done as f64 * (self.total - self.done) as f64;
                    eprintln!(
                        "  {}/{} cases, {} errors, {:.0} s elapsed, ETA {:.0} s",
                        self.done, self.total, self.errors, el, eta
                    );
                }
            }
            Display::Off => {}
        }
    }

    fn finish(&self) {
        if let Display::Bar(b) = &self.display {
            b.finish_and_clear();
        }
    }
}
