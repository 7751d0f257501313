//! The results table: typed columns, cells, and the metadata that travels with it (in
//! shard files, Parquet key-value metadata and the report).
//!
//! One row per case, sorted by case number. Columns, in order:
//!
//! | column | type | meaning |
//! |---|---|---|
//! | `case` | int | case number in the whole sweep (0-based) |
//! | `case_id` | text | stable id, e.g. `field-virtual-obstacles/current_speed=0.1/s3` |
//! | `world` | text | the world's key (file stem) |
//! | one per axis | float, bool or text | the axis value of this case |
//! | `draw` | int | random draw number (null without random axes) |
//! | `seed_index` | int | seed number within the setting (0-based) |
//! | `seed` | int | the world seed the case ran with |
//! | `status` | text | `ok` or `error` |
//! | `error` | text | why the case could not run (null when `ok`) |
//! | the spec's metrics | see [`crate::Metric`] | null when the case failed with an error |

use serde::{Deserialize, Serialize};

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnType {
    /// 64-bit signed integer.
    Int,
    /// 64-bit float, always finite.
    Float,
    /// Boolean.
    Bool,
    /// UTF-8 text.
    Text,
}

/// What a column is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Identifies the case (`case`, `case_id`, `world`, `draw`, `seed_index`, `seed`,
    /// `status`, `error`).
    Key,
    /// An axis value.
    Axis,
    /// A measurement.
    Metric,
}

/// A column of the results table.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    /// Name.
    pub name: String,
    /// Type.
    #[serde(rename = "type")]
    pub ty: ColumnType,
    /// Role.
    pub role: Role,
    /// For an axis: the world field it changes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
}

impl Column {
    pub(crate) fn key(name: &str, ty: ColumnType) -> Self {
        Self {
            name: name.to_string(),
            ty,
            role: Role::Key,
            path: None,
        }
    }
}

/// One value of the table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// No value.
    Null,
    /// An integer.
    Int(i64),
    /// A finite float.
    Float(f64),
    /// A boolean.
    Bool(bool),
    /// Text.
    Text(String),
}

impl Cell {
    /// The number, for `Int` and `Float` cells.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Cell::Int(i) => Some(*i as f64),
            Cell::Float(x) => Some(*x),
            _ => None,
        }
    }

    /// The text, for `Text` cells.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Cell::Text(s) => Some(s),
            _ => None,
        }
    }

    /// The boolean, for `Bool` cells.
    pub fn as_bool(&self) -> Option<bool> {
        match self {
            Cell::Bool(b) => Some(*b),
            _ => None,
        }
    }

    /// The cell as text for labels and CSV: floats in Rust's shortest round-trip form,
    /// null as the empty string.
    pub fn label(&self) -> String {
        match self {
            Cell::Null => String::new(),
            Cell::Int(i) => i.to_string(),
            Cell::Float(x) => x.to_string(),
            Cell::Bool(b) => b.to_string(),
            Cell::Text(s) => s.clone(),
        }
    }

    /// JSON for shard files: floats are written as decimal strings (Rust's shortest
    /// round-trip form) so that reading them back is exact.
    pub(crate) fn to_json(&self) -> serde_json::Value {
        match self {
            Cell::Null => serde_json::Value::Null,
            Cell::Int(i) => serde_json::Value::from(*i),
            Cell::Float(x) => serde_json::Value::String(x.to_string()),
            Cell::Bool(b) => serde_json::Value::Bool(*b),
            Cell::Text(s) => serde_json::Value::String(s.clone()),
        }
    }

    /// Reads a cell written by [`Cell::to_json`] for a column of type `ty`.
    pub(crate) fn from_json(v: &serde_json::Value, ty: ColumnType) -> Result<Cell, String> {
        use serde_json::Value as J;
        Ok(match (v, ty) {
            (J::Null, _) => Cell::Null,
            (J::Number(n), ColumnType::Int) => {
                Cell::Int(n.as_i64().ok_or_else(|| format!("{n} is not an integer"))?)
            }
            (J::String(s), ColumnType::Float) => {
                let x: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
                if !x.is_finite() {
                    return Err(format!("`{s}` is not finite"));
                }
                Cell::Float(x)
            }
            (J::Bool(b), ColumnType::Bool) => Cell::Bool(*b),
            (J::String(s), ColumnType::Text) => Cell::Text(s.clone()),
            (other, ty) => return Err(format!("{other} is not a {ty:?} cell")),
        })
    }
}

/// What travels with a results table: which sweep it is and what its columns are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableMeta {
    /// Format tag, [`TableMeta::FORMAT`].
    pub format: String,
    /// The sweep's name.
    pub sweep: String,
    /// Its description.
    #[serde(default)]
    pub description: String,
    /// The spec file, as given on the command line.
    pub spec: String,
    /// The spec hash (hex): spec and world files.
    pub spec_hash: String,
    /// Cases in the whole sweep.
    pub cases_total: u64,
    /// The columns.
    pub columns: Vec<Column>,
    /// The two axes of the report's heatmap, if the spec chose them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heatmap: Option<[String; 2]>,
    /// How many worst cases the report lists.
    pub worst: usize,
}

impl TableMeta {
    /// The format tag of this version.
    pub const FORMAT: &'static str = "seaband-sweep/1";

    /// Index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }
}

/// A results table in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Metadata and columns.
    pub meta: TableMeta,
    /// Rows, sorted by case number; each has one cell per column.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// The cells of column `name`, if it exists.
    pub fn column(&self, name: &str) -> Option<Vec<&Cell>> {
        let i = self.meta.column(name)?;
        Some(self.rows.iter().map(|r| &r[i]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_cells_round_trip_exactly() {
        let hard = [
            0.1,
            1.0 / 3.0,
            f64::MIN_POSITIVE,
            5e-324,
            1.7976931348623157e308,
            -0.0,
            123456.789e-7,
        ];
        for x in hard {
            let c = Cell::Float(x);
            let back = Cell::from_json(&c.to_json(), ColumnType::Float).unwrap();
            let Cell::Float(y) = back else { panic!() };
            assert_eq!(x.to_bits(), y.to_bits(), "{x}");
        }
        assert_eq!(
            Cell::from_json(&Cell::Int(-7).to_json(), ColumnType::Int),
            Ok(Cell::Int(-7))
        );
        assert!(Cell::from_json(&serde_json::json!("NaN"), ColumnType::Float).is_err());
        assert!(Cell::from_json(&serde_json::json!(1.5), ColumnType::Float).is_err());
        assert!(Cell::from_json(&serde_json::json!("x"), ColumnType::Bool).is_err());
    }
}
