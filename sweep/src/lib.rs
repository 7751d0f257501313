//! Monte-Carlo sweeps of seaband worlds, sharded over a cluster, merged into one table
//! and one report.
//!
//! A sweep is a TOML spec ([`spec`]) naming worlds, parameter axes over any world field
//! addressed by a path ([`path`]), a seed count and the metrics to collect. It expands
//! into cases with stable ids and seeds derived from the spec hash and the case id
//! ([`case`], [`hash`]), so a case's result does not depend on how the sweep is split.
//! Shards ([`shard`]: `K/N`, from Slurm job arrays or Kubernetes Indexed Jobs by default)
//! run their cases in parallel ([`runner`]) into one result file each, written atomically
//! and resumable ([`store`]); [`merge`] joins them into one table, refusing shards of
//! another spec and reporting missing or duplicated cases; [`output`] writes it as
//! Parquet or CSV; [`report`] draws one self-contained HTML page.
//!
//! This crate runs no simulation: the caller supplies a [`CaseRunner`] (the `seaband`
//! binary's `sweep` subcommand implements it on `seaband-sim`).
//!
//! ```
//! use seaband_sweep::{CaseMetrics, CaseRunner, Progress, Shard, ShardOptions, Spec};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let dir = std::env::temp_dir().join(format!("seaband-sweep-doc-{}", std::process::id()));
//! # std::fs::create_dir_all(&dir)?;
//! std::fs::write(dir.join("w.toml"), "[world]\nduration_s = 10\n[planner]\npreset = \"field\"\n")?;
//! let spec_text = r#"
//! [sweep]
//! worlds = ["w.toml"]
//! seeds = 3
//! [[axis]]
//! name = "k_ext"
//! path = "planner.k_ext"
//! values = [2.0, 4.0]
//! "#;
//! let spec = Spec::parse(spec_text, &dir.join("demo.toml"))?;
//! assert_eq!(spec.case_count(), 6);
//!
//! /// A stand-in for the simulator: passes when k_ext ≥ 3.
//! struct Fake;
//! impl CaseRunner for Fake {
//!     fn run(&self, w: &toml::Table, _: &std::path::Path, _seed: u64) -> Result<CaseMetrics, String> {
//!         let k = w["planner"]["k_ext"].as_float().ok_or("no k_ext")?;
//!         Ok(CaseMetrics { passed: k >= 3.0, ..CaseMetrics::default() })
//!     }
//! }
//! let out = dir.join("out");
//! let options = ShardOptions { shard: Shard::WHOLE, out_dir: out.clone(), jobs: 2, progress: Progress::Off, force: false };
//! let summary = seaband_sweep::run_shard(&spec, &Fake, &options)?;
//! assert_eq!((summary.cases, summary.passed), (6, 3));
//! let merged = seaband_sweep::merge_dir(&out)?;
//! assert!(merged.missing.is_empty());
//! seaband_sweep::write_table(&merged.table, &dir.join("results.parquet"))?;
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok(()) }
//! ```

pub mod case;
pub mod diagnostic;
pub mod hash;
pub mod merge;
pub mod metric;
pub mod output;
pub mod path;
pub mod report;
pub mod runner;
pub mod shard;
pub mod shard_run;
pub mod spec;
pub mod store;
pub mod table;

use std::path::PathBuf;

pub use case::Case;
pub use diagnostic::{SpecDiagnostic, SpecErrors, spec_error};
pub use hash::SpecHash;
pub use merge::{Merged, merge_dir};
pub use metric::{CaseMetrics, Metric};
pub use output::{Format, read_table, write_table};
pub use path::{FieldPath, PathError};
pub use report::{ReportOptions as HtmlOptions, write_report};
pub use runner::{CaseRunner, Progress, default_jobs, execute};
pub use shard::{Shard, ShardError};
pub use shard_run::{ShardOptions, ShardSummary, run_shard};
pub use spec::{Axis, AxisValues, Spec, SpecWorld};
pub use table::{Cell, Column, ColumnType, Role, Table, TableMeta};

/// Why a sweep operation failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The spec (or a world it names) is invalid.
    #[error("{0}")]
    Spec(SpecErrors),
    /// A file is not what it should be.
    #[error("{}: {message}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The output directory holds a shard of another spec.
    #[error(
        "{} belongs to another sweep (spec hash {}…, this spec is {}…): use another --out directory, or remove the old results",
        file.display(), &found[..found.len().min(12)], &expected[..expected.len().min(12)]
    )]
    ForeignShard {
        /// The shard file.
        file: PathBuf,
        /// Its spec hash.
        found: String,
        /// The spec hash being run.
        expected: String,
    },
    /// A directory holds shards of more than one spec.
    #[error("{} holds shards of more than one sweep spec ({groups}); merge one sweep at a time", dir.display())]
    MixedSpecs {
        /// The directory.
        dir: PathBuf,
        /// The files of each spec.
        groups: String,
    },
    /// Two shard files hold different results for the same case.
    #[error(
        "case {case} has different results in {} and {}: they come from different builds or inputs",
        first.display(), second.display()
    )]
    ConflictingCase {
        /// The case.
        case: u64,
        /// One file.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// The Parquet writer or reader failed.
    #[error("parquet: {0}")]
    Parquet(String),
    /// The report could not be drawn.
    #[error("report: {0}")]
    Report(String),
    /// A bug: something that cannot happen did.
    #[error("internal error: {0}")]
    Internal(String),
}
