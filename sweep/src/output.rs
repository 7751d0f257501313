//! The results table on disk: Parquet (through the `arrow`/`parquet` crates) or CSV,
//! chosen by the file's extension.
//!
//! Both are deterministic: the same table gives the same bytes. Parquet files are
//! written uncompressed in one row group, with `created_by = "seaband-sweep"` (not the
//! library version) and the [`TableMeta`] as JSON under the key-value metadata key
//! `seaband.sweep`. CSV (RFC 4180) has a header row; floats are written in Rust's
//! shortest round-trip form, nulls as empty fields.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::SweepError;
use crate::metric::Metric;
use crate::store::write_atomically;
use crate::table::{Cell, Column, ColumnType, Role, Table, TableMeta};

/// The key of the table metadata in a Parquet file.
pub const PARQUET_META_KEY: &str = "seaband.sweep";

/// The output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Apache Parquet.
    Parquet,
    /// Comma-separated values.
    Csv,
}

impl Format {
    /// The format of `path` by its extension.
    pub fn of(path: &Path) -> Result<Format, SweepError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("parquet") => Ok(Format::Parquet),
            Some("csv") => Ok(Format::Csv),
            _ => Err(SweepError::BadFile {
                path: path.to_path_buf(),
                message: "the results file must end in .parquet or .csv".into(),
            }),
        }
    }
}

/// Writes `table` to `path` (format by extension), atomically.
pub fn write_table(table: &Table, path: &Path) -> Result<(), SweepError> {
    let bytes = match Format::of(path)? {
        Format::Parquet => parquet_bytes(table)?,
        Format::Csv => csv_text(table).into_bytes(),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| SweepError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    write_atomically(path, &bytes)
}

/// Reads a table written by [`write_table`] (format by extension). A CSV file carries
/// no metadata: its columns' roles and types are inferred from their names and values,
/// and its spec is unknown.
pub fn read_table(path: &Path) -> Result<Table, SweepError> {
    match Format::of(path)? {
        Format::Parquet => read_parquet(path),
        Format::Csv => {
            let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            read_csv(&text, path)
        }
    }
}

fn perr(e: impl std::fmt::Display) -> SweepError {
    SweepError::Parquet(e.to_string())
}

fn arrow_type(t: ColumnType) -> DataType {
    match t {
        ColumnType::Int => DataType::Int64,
        ColumnType::Float => DataType::Float64,
        ColumnType::Bool => DataType::Boolean,
        ColumnType::Text => DataType::Utf8,
    }
}

/// The table as Parquet bytes.
pub fn parquet_bytes(table: &Table) -> Result<Vec<u8>, SweepError> {
    let meta = &table.meta;
    let fields: Vec<Field> = meta
        .columns
        .iter()
        .map(|c| Field::new(&c.name, arrow_type(c.ty), true))
        .collect();
    let schema = Arc::new(Schema::new(fields));
    let arrays: Vec<ArrayRef> = meta
        .columns
        .iter()
        .enumerate()
        .map(|(i, c)| -> ArrayRef {
            let cells = table.rows.iter().map(|r| &r[i]);
            match c.ty {
                ColumnType::Int => Arc::new(Int64Array::from_iter(cells.map(|x| match x {
                    Cell::Int(v) => Some(*v),
                    _ => None,
                }))),
                ColumnType::Float => Arc::new(Float64Array::from_iter(cells.map(|x| match x {
                    Cell::Float(v) => Some(*v),
                    _ => None,
                }))),
                ColumnType::Bool => Arc::new(BooleanArray::from_iter(cells.map(Cell::as_bool))),
                ColumnType::Text => Arc::new(StringArray::from_iter(cells.map(Cell::as_str))),
            }
        })
        .collect();
    let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(perr)?;
    let meta_json = serde_json::to_string(meta).map_err(perr)?;
    let props = WriterProperties::builder()
        .set_created_by("seaband-sweep".into())
        .set_key_value_metadata(Some(vec![KeyValue::new(
            PARQUET_META_KEY.into(),
            meta_json,
        )]))
        .set_max_row_group_row_count(Some(table.rows.len().max(1)))
        .build();
    let mut out = Vec::new();
    let mut w = ArrowWriter::try_new(&mut out, schema, Some(props)).map_err(perr)?;
    w.write(&batch).map_err(perr)?;
    w.close().map_err(perr)?;
    Ok(out)
}

fn read_parquet(path: &Path) -> Result<Table, SweepError> {
    let file = std::fs::File::open(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(perr)?;
    let meta_json = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == PARQUET_META_KEY))
        .and_then(|k| k.value.clone())
        .ok_or_else(|| SweepError::BadFile {
            path: path.to_path_buf(),
            message: format!(
                "no `{PARQUET_META_KEY}` metadata: not written by `seaband sweep merge`"
            ),
        })?;
    let meta: TableMeta = serde_json::from_str(&meta_json).map_err(|e| SweepError::BadFile {
        path: path.to_path_buf(),
        message: format!("bad `{PARQUET_META_KEY}` metadata: {e}"),
    })?;
    let mut rows: Vec<Vec<Cell>> = Vec::new();
    for batch in builder.build().map_err(perr)? {
        let batch = batch.map_err(perr)?;
        if batch.num_columns() != meta.columns.len() {
            return Err(SweepError::BadFile {
                path: path.to_path_buf(),
                message: "the columns do not match the metadata".into(),
            });
        }
        let start = rows.len();
        rows.extend((0..batch.num_rows()).map(|_| Vec::with_capacity(meta.columns.len())));
        for (c, col) in meta.columns.iter().zip(batch.columns()) {
            let mismatch = || SweepError::BadFile {
                path: path.to_path_buf(),
                message: format!("column `{}` is not of type {:?}", c.name, c.ty),
            };
            for (j, row) in rows[start..].iter_mut().enumerate() {
                let cell = if col.is_null(j) {
                    Cell::Null
                } else {
                    match c.ty {
                        ColumnType::Int => Cell::Int(
                            col.as_any()
                                .downcast_ref::<Int64Array>()
                                .ok_or_else(mismatch)?
                                .value(j),
                        ),
                        ColumnType::Float => Cell::Float(
                            col.as_any()
                                .downcast_ref::<Float64Array>()
                                .ok_or_else(mismatch)?
                                .value(j),
                        ),
                        ColumnType::Bool => Cell::Bool(
                            col.as_any()
                                .downcast_ref::<BooleanArray>()
                                .ok_or_else(mismatch)?
                                .value(j),
                        ),
                        ColumnType::Text => Cell::Text(
                            col.as_any()
                                .downcast_ref::<StringArray>()
                                .ok_or_else(mismatch)?
                                .value(j)
                                .to_string(),
                        ),
                    }
                };
                row.push(cell);
            }
        }
    }
    Ok(Table { meta, rows })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The table as CSV text.
pub fn csv_text(table: &Table) -> String {
    let mut s = String::new();
    let header: Vec<String> = table
        .meta
        .columns
        .iter()
        .map(|c| csv_field(&c.name))
        .collect();
    s.push_str(&header.join(","));
    s.push('\n');
    for r in &table.rows {
        let cells: Vec<String> = r.iter().map(|c| csv_field(&c.label())).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// Splits CSV text into records of fields (RFC 4180 quoting).
fn csv_records(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut out = Vec::new();
    let mut rec = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' => quoted = true,
            ',' => rec.push(std::mem::take(&mut field)),
            '\r' => {}
            '\n' => {
                rec.push(std::mem::take(&mut field));
                out.push(std::mem::take(&mut rec));
                any = false;
            }
            _ => field.push(c),
        }
    }
    if quoted {
        return Err("a quoted field is not closed".into());
    }
    if any {
        rec.push(field);
        out.push(rec);
    }
    Ok(out)
}

fn read_csv(text: &str, path: &Path) -> Result<Table, SweepError> {
    let bad = |m: String| SweepError::BadFile {
        path: path.to_path_buf(),
        message: m,
    };
    let recs = csv_records(text).map_err(bad)?;
    let Some((head, body)) = recs.split_first() else {
        return Err(bad("empty file".into()));
    };
    if let Some(i) = body.iter().position(|r| r.len() != head.len()) {
        return Err(bad(format!(
            "row {} has {} fields for {} columns",
            i + 2,
            body[i].len(),
            head.len()
        )));
    }
    let key_types = [
        ("case", ColumnType::Int),
        ("case_id", ColumnType::Text),
        ("world", ColumnType::Text),
        ("draw", ColumnType::Int),
        ("seed_index", ColumnType::Int),
        ("seed", ColumnType::Int),
        ("status", ColumnType::Text),
        ("error", ColumnType::Text),
    ];
    let columns: Vec<Column> = head
        .iter()
        .enumerate()
        .map(|(i, name)| {
            if let Some((_, t)) = key_types.iter().find(|(n, _)| n == name) {
                return Column::key(name, *t);
            }
            if let Some(m) = Metric::from_name(name) {
                return Column {
                    name: name.clone(),
                    ty: m.column_type(),
                    role: Role::Metric,
                    path: None,
                };
            }
            let values = body.iter().map(|r| r[i].as_str()).filter(|s| !s.is_empty());
            let ty = if values
                .clone()
                .all(|s| s.parse::<f64>().is_ok_and(f64::is_finite))
            {
                ColumnType::Float
            } else if values.clone().all(|s| s == "true" || s == "false") {
                ColumnType::Bool
            } else {
                ColumnType::Text
            };
            Column {
                name: name.clone(),
                ty,
                role: Role::Axis,
                path: None,
            }
        })
        .collect();
    let mut rows = Vec::with_capacity(body.len());
    for (ri, r) in body.iter().enumerate() {
        let mut row = Vec::with_capacity(r.len());
        for (s, c) in r.iter().zip(&columns) {
            let bad_cell = || {
                bad(format!(
                    "row {}, column `{}`: `{s}` is not {:?}",
                    ri + 2,
                    c.name,
                    c.ty
                ))
            };
            row.push(if s.is_empty() && c.ty != ColumnType::Text {
                Cell::Null
            } else {
                match c.ty {
                    ColumnType::Int => Cell::Int(s.parse().map_err(|_| bad_cell())?),
                    ColumnType::Float => {
                        let x: f64 = s.parse().map_err(|_| bad_cell())?;
                        if !x.is_finite() {
                            return Err(bad_cell());
                        }
                        Cell::Float(x)
                    }
                    ColumnType::Bool => Cell::Bool(s.parse().map_err(|_| bad_cell())?),
                    ColumnType::Text if s.is_empty() => Cell::Null,
                    ColumnType::Text => Cell::Text(s.clone()),
                }
            });
        }
        rows.push(row);
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Table {
        meta: TableMeta {
            format: TableMeta::FORMAT.into(),
            sweep: name,
            description: String::new(),
            spec: String::new(),
            spec_hash: String::new(),
            cases_total: rows.len() as u64,
            columns,
            heatmap: None,
            worst: 10,
        },
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        let columns = vec![
            Column::key("case", ColumnType::Int),
            Column::key("case_id", ColumnType::Text),
            Column {
                name: "speed".into(),
                ty: ColumnType::Float,
                role: Role::Axis,
                path: Some("environment.current.speed_m_s".into()),
            },
            Column::key("status", ColumnType::Text),
            Column::key("error", ColumnType::Text),
            Column {
                name: "passed".into(),
                ty: ColumnType::Bool,
                role: Role::Metric,
                path: None,
            },
            Column {
                name: "min_clearance_m".into(),
                ty: ColumnType::Float,
                role: Role::Metric,
                path: None,
            },
        ];
        let rows = vec![
            vec![
                Cell::Int(0),
                Cell::Text("w/speed=0.1/s0".into()),
                Cell::Float(0.1),
                Cell::Text("ok".into()),
                Cell::Null,
                Cell::Bool(true),
                Cell::Float(1.0 / 3.0),
            ],
            vec![
                Cell::Int(1),
                Cell::Text("w/speed=0.2/s0".into()),
                Cell::Float(0.2),
                Cell::Text("error".into()),
                Cell::Text("line 1, \"quoted\"\nline 2".into()),
                Cell::Null,
                Cell::Null,
            ],
        ];
        Table {
            meta: TableMeta {
                format: TableMeta::FORMAT.into(),
                sweep: "t".into(),
                description: String::new(),
                spec: "s.toml".into(),
                spec_hash: "ab".into(),
                cases_total: 2,
                columns,
                heatmap: None,
                worst: 10,
            },
            rows,
        }
    }

    #[test]
    fn parquet_round_trips_and_is_deterministic() {
        let t = table();
        let a = parquet_bytes(&t).unwrap();
        let b = parquet_bytes(&t).unwrap();
        assert_eq!(a, b);
        assert!(a.starts_with(b"PAR1") && a.ends_with(b"PAR1"));
        let dir = std::env::temp_dir().join(format!("seaband-sweep-pq-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.parquet");
        write_table(&t, &p).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), a);
        let back = read_table(&p).unwrap();
        assert_eq!(back, t);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_round_trips_with_quoting() {
        let t = table();
        let text = csv_text(&t);
        assert!(text.starts_with("case,case_id,speed,status,error,passed,min_clearance_m\n"));
        assert!(text.contains("\"line 1, \"\"quoted\"\"\nline 2\""));
        let back = read_csv(&text, Path::new("t.csv")).unwrap();
        assert_eq!(back.rows, t.rows);
        assert_eq!(back.meta.columns[2].role, Role::Axis);
        assert_eq!(back.meta.columns[2].ty, ColumnType::Float);
        assert_eq!(back.meta.columns[5].role, Role::Metric);
        assert!(read_csv("a,b\n1\n", Path::new("x.csv")).is_err());
        assert!(Format::of(Path::new("x.json")).is_err());
    }
}
