//! Merging shard files into one table.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::SweepError;
use crate::store::{ShardFile, shard_files};
use crate::table::{Cell, Table, TableMeta};

/// The merged table and what the merge found.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The table: one row per case found, sorted by case.
    pub table: Table,
    /// The shard files read, in name order.
    pub files: Vec<PathBuf>,
    /// Case numbers no shard holds.
    pub missing: Vec<u64>,
    /// Cases held by more than one shard file (with identical rows), with the files.
    pub duplicates: Vec<(u64, Vec<PathBuf>)>,
    /// Journals of shards that were interrupted or are still running.
    pub unfinished: Vec<PathBuf>,
}

/// Merges every shard file in `dir`.
///
/// Refuses shards of different specs (different spec hashes) and cases whose rows
/// differ between two files; reports missing and duplicated cases for the caller to
/// decide on.
pub fn merge_dir(dir: &Path) -> Result<Merged, SweepError> {
    let files = shard_files(dir)?;
    if files.is_empty() {
        return Err(SweepError::BadFile {
            path: dir.to_path_buf(),
            message: "no shard files (shard-K-of-N.json) here".into(),
        });
    }
    // Every header first: refuse a mix of specs before reading rows.
    let mut specs: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for f in &files {
        let (_, meta) = ShardFile::read_header(f)?;
        specs.entry(meta.spec_hash).or_default().push(f.clone());
    }
    if specs.len() > 1 {
        let groups = specs
            .iter()
            .map(|(h, fs)| {
                format!(
                    "spec {}: {}",
                    &h[..h.len().min(12)],
                    fs.iter()
                        .map(|p| p
                            .file_name()
                            .unwrap_or_default()
                            .to_string_lossy()
                            .into_owned())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        return Err(SweepError::MixedSpecs {
            dir: dir.to_path_buf(),
            groups,
        });
    }
    let mut meta: Option<TableMeta> = None;
    let mut rows: BTreeMap<u64, (Vec<Cell>, Vec<PathBuf>)> = BTreeMap::new();
    for f in &files {
        let sf = ShardFile::read(f)?;
        match &meta {
            None => meta = Some(sf.meta.clone()),
            Some(m) => {
                let mut other = sf.meta.clone();
                other.spec = m.spec.clone();
                if &other != m {
                    return Err(SweepError::BadFile {
                        path: f.clone(),
                        message:
                            "same spec hash but other columns or settings than the first shard file"
                                .into(),
                    });
                }
            }
        }
        for r in sf.rows {
            let Cell::Int(case) = r[0] else {
                return Err(SweepError::BadFile {
                    path: f.clone(),
                    message: "a row without its case number".into(),
                });
            };
            let case = case as u64;
            match rows.get_mut(&case) {
                Some((old, paths)) => {
                    if *old != r {
                        return Err(SweepError::ConflictingCase {
                            case,
                            first: paths[0].clone(),
                            second: f.clone(),
                        });
                    }
                    paths.push(f.clone());
                }
                None => {
                    rows.insert(case, (r, vec![f.clone()]));
                }
            }
        }
    }
    let meta = meta.ok_or_else(|| SweepError::Internal("no metadata".into()))?;
    let missing: Vec<u64> = (0..meta.cases_total)
        .filter(|c| !rows.contains_key(c))
        .collect();
    let duplicates = rows
        .iter()
        .filter(|(_, (_, p))| p.len() > 1)
        .map(|(c, (_, p))| (*c, p.clone()))
        .collect();
    let mut unfinished: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| SweepError::Io {
            path: dir.to_path_buf(),
            source,
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".partial.jsonl"))
        .collect();
    unfinished.sort();
    Ok(Merged {
        table: Table {
            meta,
            rows: rows.into_values().map(|(r, _)| r).collect(),
        },
        files,
        missing,
        duplicates,
        unfinished,
    })
}

/// Case numbers as short ranges for messages: `0-3, 7, 9-12`.
pub fn ranges(cases: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < cases.len() {
        let start = cases[i];
        let mut end = start;
        while i + 1 < cases.len() && cases[i + 1] == end + 1 {
            i += 1;
            end = cases[i];
        }
        out.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    out.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_compact() {
        assert_eq!(ranges(&[0, 1, 2, 3, 7, 9, 10]), "0-3, 7, 9-10");
        assert_eq!(ranges(&[]), "");
    }
}
