//! Running one shard of a sweep into its result file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::runner::{CaseRunner, Progress, execute};
use crate::shard::Shard;
use crate::spec::Spec;
use crate::store::{Journal, ShardFile, shard_files};
use crate::{SweepError, Table};

/// How to run a shard.
#[derive(Debug, Clone)]
pub struct ShardOptions {
    /// Which shard.
    pub shard: Shard,
    /// The output directory (created if missing).
    pub out_dir: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Progress display.
    pub progress: Progress,
    /// Run again even if the shard's file exists, and ignore its journal.
    pub force: bool,
}

/// What running a shard did.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardSummary {
    /// The shard.
    pub shard: Shard,
    /// Its result file.
    pub file: PathBuf,
    /// Cases in the shard.
    pub cases: usize,
    /// Cases run now (the others were in the journal, or the file was complete).
    pub ran: usize,
    /// Cases taken from the journal of an interrupted run.
    pub resumed: usize,
    /// Cases that failed with an error.
    pub errors: usize,
    /// Cases whose world's expectations all held.
    pub passed: usize,
    /// Whether the shard's file was already complete (nothing ran).
    pub already_complete: bool,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// Sum over the cases run now of the run itself ([`crate::CaseMetrics::run_wall_s`]) (s).
    pub run_s: f64,
    /// Sum over the cases run now of everything the sweep did per case (s).
    pub case_s: f64,
}

/// Refuses `dir` if it holds shards of another spec (found before hours are spent,
/// not at the merge).
fn check_dir(dir: &Path, hash: &str) -> Result<(), SweepError> {
    for f in shard_files(dir)? {
        let (_, meta) = ShardFile::read_header(&f)?;
        if meta.spec_hash != hash {
            return Err(SweepError::ForeignShard {
                file: f,
                found: meta.spec_hash,
                expected: hash.to_string(),
            });
        }
    }
    Ok(())
}

/// Runs `options.shard` of `spec` with `runner` and writes its result file.
///
/// Idempotent: a shard whose file exists for this spec does nothing (unless `force`);
/// an interrupted one resumes from its journal; either way the file's bytes are those
/// of one uninterrupted run.
pub fn run_shard(
    spec: &Spec,
    runner: &dyn CaseRunner,
    options: &ShardOptions,
) -> Result<ShardSummary, SweepError> {
    let t0 = Instant::now();
    let dir = &options.out_dir;
    std::fs::create_dir_all(dir).map_err(|source| SweepError::Io {
        path: dir.clone(),
        source,
    })?;
    let meta = spec.table_meta();
    let path = ShardFile::path_in(dir, options.shard);
    if !options.force {
        check_dir(dir, &meta.spec_hash)?;
        if path.exists() {
            let f = ShardFile::read(&path)?;
            let table = Table {
                meta: f.meta.clone(),
                rows: f.rows.clone(),
            };
            return Ok(ShardSummary {
                shard: options.shard,
                file: path,
                cases: f.rows.len(),
                ran: 0,
                resumed: 0,
                errors: count_status(&table, "error"),
                passed: count_passed(&table),
                already_complete: true,
                wall_s: t0.elapsed().as_secs_f64(),
                run_s: 0.0,
                case_s: 0.0,
            });
        }
    }
    spec.preflight(runner)?;

    let (mut journal, mut rows) = if options.force {
        let _ = std::fs::remove_file(Journal::path_in(dir, options.shard));
        Journal::open(dir, options.shard, &meta)?
    } else {
        Journal::open(dir, options.shard, &meta)?
    };
    // Keep only journal rows that are this shard's cases as the spec defines them.
    rows.retain(|r| match (&r[0], &r[1]) {
        (crate::Cell::Int(i), crate::Cell::Text(id)) => {
            *i >= 0
                && options.shard.has(*i as u64)
                && spec.case(*i as u64).is_some_and(|c| &c.id == id)
        }
        _ => false,
    });
    rows.sort_by_key(|r| r[0].as_f64().map_or(i64::MAX, |x| x as i64));
    rows.dedup_by(|a, b| a[0] == b[0]);
    let resumed = rows.len();
    let done: std::collections::BTreeSet<i64> = rows
        .iter()
        .filter_map(|r| match r[0] {
            crate::Cell::Int(i) => Some(i),
            _ => None,
        })
        .collect();
    let todo: Vec<crate::Case> = (0..spec.case_count())
        .filter(|i| options.shard.has(*i) && !done.contains(&(*i as i64)))
        .filter_map(|i| spec.case(i))
        .collect();

    let mut journal_error = None;
    let (mut run_s, mut case_s) = (0.0, 0.0);
    execute(spec, &todo, runner, options.jobs, options.progress, |f| {
        run_s += f.timing.run_s;
        case_s += f.timing.total_s;
        if journal_error.is_none()
            && let Err(e) = journal.append(&f.row)
        {
            journal_error = Some(e);
        }
        rows.push(f.row.clone());
    });
    if let Some(e) = journal_error {
        return Err(e);
    }
    rows.sort_by_key(|r| r[0].as_f64().map_or(i64::MAX, |x| x as i64));
    let file = ShardFile {
        shard: options.shard,
        meta: meta.clone(),
        rows,
    };
    let written = file.write(dir)?;
    journal.remove()?;
    let table = Table {
        meta,
        rows: file.rows,
    };
    Ok(ShardSummary {
        shard: options.shard,
        file: written,
        cases: table.rows.len(),
        ran: todo.len(),
        resumed,
        errors: count_status(&table, "error"),
        passed: count_passed(&table),
        already_complete: false,
        wall_s: t0.elapsed().as_secs_f64(),
        run_s,
        case_s,
    })
}

fn count_status(t: &Table, status: &str) -> usize {
    t.column("status").map_or(0, |c| {
        c.iter().filter(|x| x.as_str() == Some(status)).count()
    })
}

fn count_passed(t: &Table) -> usize {
    t.column("passed").map_or(0, |c| {
        c.iter().filter(|x| x.as_bool() == Some(true)).count()
    })
}
