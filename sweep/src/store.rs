//! Shard result files and the journal that makes re-runs resume.
//!
//! A shard writes `DIR/shard-K-of-N.json`, once, atomically (written to a temporary
//! file in `DIR`, synced, renamed): a reader sees a whole file or none. Its first line
//! is the header (`format`, `shard`, the [`TableMeta`]), then one row per line, sorted
//! by case:
//!
//! ```text
//! {"format":"seaband-sweep-shard/1","shard":"0/4","meta":{…},"rows":[
//! [0,"fvo/current_speed=0.0/s0","fvo",…],
//! …
//! ]}
//! ```
//!
//! While it runs, each finished case is appended to `DIR/shard-K-of-N.partial.jsonl`.
//! A shard started again (after a crash, a time limit, a pre-emption) keeps the cases
//! its journal holds for the same spec and runs the rest; a shard whose file exists
//! for the same spec does nothing. Since every case is a pure function of the spec, a
//! re-run writes the same bytes as an uninterrupted run.

use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::SweepError;
use crate::shard::Shard;
use crate::table::{Cell, TableMeta};

/// Format tag of shard files.
pub const SHARD_FORMAT: &str = "seaband-sweep-shard/1";
const JOURNAL_FORMAT: &str = "seaband-sweep-journal/1";

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    shard: String,
    meta: TableMeta,
}

#[derive(Serialize, Deserialize)]
struct JournalHeader {
    format: String,
    shard: String,
    spec_hash: String,
}

#[derive(Deserialize)]
struct WholeFile {
    format: String,
    shard: String,
    meta: TableMeta,
    rows: Vec<Vec<serde_json::Value>>,
}

/// A shard's results.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardFile {
    /// Which shard.
    pub shard: Shard,
    /// The sweep's table metadata.
    pub meta: TableMeta,
    /// Its rows, sorted by case.
    pub rows: Vec<Vec<Cell>>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn bad(path: &Path, message: impl Into<String>) -> SweepError {
    SweepError::BadFile {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn row_json(row: &[Cell]) -> String {
    let v: Vec<serde_json::Value> = row.iter().map(Cell::to_json).collect();
    serde_json::Value::Array(v).to_string()
}

fn row_from_json(meta: &TableMeta, v: &[serde_json::Value]) -> Result<Vec<Cell>, String> {
    if v.len() != meta.columns.len() {
        return Err(format!(
            "a row has {} cells for {} columns",
            v.len(),
            meta.columns.len()
        ));
    }
    v.iter()
        .zip(&meta.columns)
        .map(|(x, c)| Cell::from_json(x, c.ty).map_err(|e| format!("column `{}`: {e}", c.name)))
        .collect()
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, synced,
/// then renamed over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let result = (|| {
        let mut f = File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
        fs::rename(&tmp, path).map_err(io(path))?;
        // Make the rename durable; not every filesystem lets a directory be synced.
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

impl ShardFile {
    /// The file's path in `dir`.
    pub fn path_in(dir: &Path, shard: Shard) -> PathBuf {
        dir.join(shard.file_name())
    }

    /// Serialises the file: header line, one row per line.
    pub fn to_text(&self) -> Result<String, SweepError> {
        let header = serde_json::to_string(&Header {
            format: SHARD_FORMAT.into(),
            shard: self.shard.to_string(),
            meta: self.meta.clone(),
        })
        .map_err(|e| SweepError::Internal(e.to_string()))?;
        let mut s = String::new();
        // The header object, left open for its `rows`.
        s.push_str(header.strip_suffix('}').unwrap_or(&header));
        s.push_str(",\"rows\":[\n");
        for (i, r) in self.rows.iter().enumerate() {
            s.push_str(&row_json(r));
            s.push_str(if i + 1 < self.rows.len() { ",\n" } else { "\n" });
        }
        s.push_str("]}\n");
        Ok(s)
    }

    /// Writes the file into `dir` atomically.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, SweepError> {
        let path = Self::path_in(dir, self.shard);
        write_atomically(&path, self.to_text()?.as_bytes())?;
        Ok(path)
    }

    /// Reads a shard file.
    pub fn read(path: &Path) -> Result<ShardFile, SweepError> {
        let text = fs::read_to_string(path).map_err(io(path))?;
        let whole: WholeFile = serde_json::from_str(&text)
            .map_err(|e| bad(path, format!("not a seaband sweep shard file: {e}")))?;
        if whole.format != SHARD_FORMAT {
            return Err(bad(
                path,
                format!("format `{}`, expected `{SHARD_FORMAT}`", whole.format),
            ));
        }
        let shard: Shard = whole.shard.parse().map_err(|e| bad(path, format!("{e}")))?;
        let rows = whole
            .rows
            .iter()
            .map(|r| row_from_json(&whole.meta, r))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| bad(path, e))?;
        Ok(ShardFile {
            shard,
            meta: whole.meta,
            rows,
        })
    }

    /// Reads only the header of a shard file (its first line): shard and metadata.
    pub fn read_header(path: &Path) -> Result<(Shard, TableMeta), SweepError> {
        let f = File::open(path).map_err(io(path))?;
        let mut line = String::new();
        BufReader::new(f).read_line(&mut line).map_err(io(path))?;
        let head = line
            .trim_end()
            .strip_suffix("\"rows\":[")
            .unwrap_or(line.trim_end());
        let head = format!("{}}}", head.trim_end_matches(','));
        let h: Header = serde_json::from_str(&head)
            .map_err(|e| bad(path, format!("not a seaband sweep shard file: {e}")))?;
        if h.format != SHARD_FORMAT {
            return Err(bad(
                path,
                format!("format `{}`, expected `{SHARD_FORMAT}`", h.format),
            ));
        }
        let shard = h.shard.parse().map_err(|e| bad(path, format!("{e}")))?;
        Ok((shard, h.meta))
    }
}

/// The shard files (`shard-*.json`) in `dir`, sorted by name.
pub fn shard_files(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let mut out = Vec::new();
    for e in fs::read_dir(dir).map_err(io(dir))? {
        let p = e.map_err(io(dir))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with("shard-") && name.ends_with(".json") {
            out.push(p);
        }
    }
    out.sort();
    Ok(out)
}

/// The journal of a running shard: finished rows, appended one per line.
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// The journal's path in `dir`.
    pub fn path_in(dir: &Path, shard: Shard) -> PathBuf {
        let name = shard.file_name();
        dir.join(format!("{}.partial.jsonl", name.trim_end_matches(".json")))
    }

    /// Opens the journal of `shard` for `meta`'s spec, returning the rows it already
    /// holds. A journal of another spec is started afresh; a torn last line (the
    /// process was killed while writing it) is dropped.
    pub fn open(
        dir: &Path,
        shard: Shard,
        meta: &TableMeta,
    ) -> Result<(Journal, Vec<Vec<Cell>>), SweepError> {
        let path = Self::path_in(dir, shard);
        let mut rows = Vec::new();
        let mut keep = false;
        if let Ok(f) = File::open(&path) {
            let mut lines = BufReader::new(f).lines();
            if let Some(Ok(first)) = lines.next()
                && let Ok(h) = serde_json::from_str::<JournalHeader>(&first)
                && h.format == JOURNAL_FORMAT
                && h.spec_hash == meta.spec_hash
                && h.shard == shard.to_string()
            {
                keep = true;
                for line in lines {
                    let Ok(line) = line else { break };
                    let Ok(v) = serde_json::from_str::<Vec<serde_json::Value>>(&line) else {
                        break;
                    };
                    let Ok(row) = row_from_json(meta, &v) else {
                        break;
                    };
                    rows.push(row);
                }
            }
        }
        let file = if keep {
            // Rewrite what was readable, so a torn tail does not stay in the file.
            let mut text = journal_header(shard, meta)?;
            for r in &rows {
                text.push_str(&row_json(r));
                text.push('\n');
            }
            write_atomically(&path, text.as_bytes())?;
            OpenOptions::new()
                .append(true)
                .open(&path)
                .map_err(io(&path))?
        } else {
            let mut f = File::create(&path).map_err(io(&path))?;
            f.write_all(journal_header(shard, meta)?.as_bytes())
                .map_err(io(&path))?;
            f
        };
        Ok((Journal { path, file }, rows))
    }

    /// Appends a finished row.
    pub fn append(&mut self, row: &[Cell]) -> Result<(), SweepError> {
        let mut line = row_json(row);
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .map_err(io(&self.path))?;
        self.file.flush().map_err(io(&self.path))
    }

    /// Removes the journal (the shard file is written).
    pub fn remove(self) -> Result<(), SweepError> {
        drop(self.file);
        fs::remove_file(&self.path).map_err(io(&self.path))
    }
}

fn journal_header(shard: Shard, meta: &TableMeta) -> Result<String, SweepError> {
    let mut s = serde_json::to_string(&JournalHeader {
        format: JOURNAL_FORMAT.into(),
        shard: shard.to_string(),
        spec_hash: meta.spec_hash.clone(),
    })
    .map_err(|e| SweepError::Internal(e.to_string()))?;
    s.push('\n');
    Ok(s)
}
