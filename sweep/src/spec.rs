//! The sweep spec: a TOML file naming worlds, fixed overrides, parameter axes, a seed
//! count and the metrics to collect.
//!
//! ```toml
//! [sweep]
//! name = "fvo-current"                      # default: the file stem
//! description = "Sec. 6.2.2 under currents"
//! worlds = ["../worlds/field-virtual-obstacles.toml"]   # relative to this file
//! seeds = 20                                # seeds per setting (default 1)
//! draws = 0                                 # random draws per setting (needed by `uniform` axes)
//! metrics = ["passed", "time_to_goal_s", "min_clearance_m", "clearance.O1"]  # default: all standard ones
//!
//! [set]                                     # fixed overrides of every case, by field path
//! "world.duration_s" = 400
//!
//! [[axis]]
//! name = "current_speed_m_s"                # column name (default: the path)
//! path = "environment.current.speed_m_s"    # see `crate::path` for the syntax
//! values = [0.0, 0.1, 0.2, 0.3]             # a grid axis
//!
//! [[axis]]
//! path = "obstacles[name=O1].position[2]"
//! uniform = [1.5, 2.5]                      # a random axis: one draw per `draws`
//!
//! [report]
//! heatmap = ["current_speed_m_s", "current_dir_deg"]   # default: the first two grid axes
//! worst = 10                                # worst cases listed (default 10)
//! ```
//!
//! Unknown fields are errors, and every error names the file, line, column and field.
//! Grid axes multiply (a full factorial design); random axes are drawn together, `draws`
//! times per grid point, from the spec hash (the same draws at every grid point and in
//! every world, so settings are compared on common draws); every setting runs `seeds`
//! times with a seed derived from the spec hash and the case id ([`crate::hash`]). The
//! sweep writes each case's seed into the world's `[world] seed`, so neither an axis nor
//! `[set]` may change `world.seed`.

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::diagnostic::{SpecDiagnostic, SpecErrors, spec_error};
use crate::hash::{SpecHash, spec_hash};
use crate::metric::Metric;
use crate::path::{FieldPath, PathError};
use crate::table::{Column, ColumnType, Role, TableMeta};
use crate::{CaseRunner, SweepError};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    sweep: SweepSection,
    #[serde(default)]
    set: BTreeMap<String, Spanned<toml::Value>>,
    #[serde(default)]
    axis: Vec<AxisSection>,
    #[serde(default)]
    report: ReportSection,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepSection {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: String,
    worlds: Spanned<Vec<Spanned<String>>>,
    #[serde(default)]
    seeds: Option<Spanned<i64>>,
    #[serde(default)]
    draws: Option<Spanned<i64>>,
    #[serde(default)]
    metrics: Option<Vec<Spanned<String>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisSection {
    path: Spanned<String>,
    #[serde(default)]
    name: Option<Spanned<String>>,
    #[serde(default)]
    values: Option<Spanned<Vec<toml::Value>>>,
    #[serde(default)]
    uniform: Option<Spanned<[f64; 2]>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReportSection {
    #[serde(default)]
    heatmap: Option<Spanned<[String; 2]>>,
    #[serde(default)]
    worst: Option<usize>,
}

/// The values an axis takes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisValues {
    /// Every value in turn (a grid axis).
    Grid(Vec<toml::Value>),
    /// A uniform draw in `[low, high)` per draw (a random axis).
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

/// One parameter axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Column name.
    pub name: String,
    /// The world field it changes.
    pub path: FieldPath,
    /// Its values.
    pub values: AxisValues,
    pub(crate) span: Range<usize>,
}

impl Axis {
    /// The column type of this axis in the results table.
    pub fn column_type(&self) -> ColumnType {
        match &self.values {
            AxisValues::Uniform { .. } => ColumnType::Float,
            AxisValues::Grid(vs) => {
                if vs
                    .iter()
                    .all(|v| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_)))
                {
                    ColumnType::Float
                } else if vs.iter().all(|v| matches!(v, toml::Value::Boolean(_))) {
                    ColumnType::Bool
                } else {
                    ColumnType::Text
                }
            }
        }
    }

    /// Number of grid values (1 for a random axis).
    pub fn grid_len(&self) -> usize {
        match &self.values {
            AxisValues::Grid(v) => v.len(),
            AxisValues::Uniform { .. } => 1,
        }
    }
}

/// A world of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecWorld {
    /// Its key in case ids and the `world` column: the file stem.
    pub key: String,
    /// The file (relative paths in it resolve against its directory).
    pub path: PathBuf,
    /// Its contents.
    pub table: toml::Table,
}

/// Report settings of a spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// The two axes of the heatmap (default: the first two axes with more than one value).
    pub heatmap: Option<[String; 2]>,
    /// How many worst cases to list. Default 10.
    pub worst: usize,
}

/// A loaded, checked sweep spec.
#[derive(Debug, Clone)]
pub struct Spec {
    /// Name (default: the file stem).
    pub name: String,
    /// One paragraph.
    pub description: String,
    /// The spec file, as given.
    pub path: PathBuf,
    /// The worlds.
    pub worlds: Vec<SpecWorld>,
    /// Fixed overrides, in path order.
    pub set: Vec<(FieldPath, toml::Value)>,
    /// The axes, in file order.
    pub axes: Vec<Axis>,
    /// Seeds per setting (≥ 1).
    pub seeds: u32,
    /// Random draws per grid point (0 without random axes).
    pub draws: u32,
    /// Metric columns, in order.
    pub metrics: Vec<Metric>,
    /// Report settings.
    pub report: ReportOptions,
    hash: SpecHash,
    text: String,
    set_spans: Vec<Range<usize>>,
}

/// Names of the key columns; no axis may take one.
pub const KEY_COLUMNS: [&str; 8] = [
    "case",
    "case_id",
    "world",
    "draw",
    "seed_index",
    "seed",
    "status",
    "error",
];

#[derive(Serialize)]
struct Canonical<'a> {
    worlds: Vec<&'a str>,
    set: Vec<(&'a str, &'a toml::Value)>,
    axes: Vec<(&'a str, &'a str, &'a AxisValues)>,
    seeds: u32,
    draws: u32,
    metrics: Vec<String>,
}

impl Spec {
    /// Reads and checks the spec at `path` and reads its worlds.
    pub fn load(path: &Path) -> Result<Spec, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Spec::parse(&text, path)
    }

    /// Checks spec `text` as if read from `path`, and reads its worlds (relative to `path`).
    pub fn parse(text: &str, path: &Path) -> Result<Spec, SweepError> {
        let mut errs: Vec<SpecDiagnostic> = Vec::new();
        let at = |span: Option<Range<usize>>, field: &str, msg: String, help: Option<&str>| {
            spec_error(path, text, span, field, msg, help.map(str::to_string))
        };
        let file: SpecFile = toml::from_str(text).map_err(|e| {
            SweepError::Spec(SpecErrors(vec![at(
                e.span(),
                "",
                e.message().trim().to_string(),
                Some("see `seaband sweep --help` and the specs in `sweeps/` for the format"),
            )]))
        })?;

        // Worlds.
        let base = path.parent().unwrap_or(Path::new("."));
        let mut worlds = Vec::new();
        let mut world_bytes: Vec<Vec<u8>> = Vec::new();
        if file.sweep.worlds.get_ref().is_empty() {
            errs.push(at(
                Some(file.sweep.worlds.span()),
                "sweep.worlds",
                "no worlds".into(),
                Some("e.g. worlds = [\"../worlds/field-virtual-obstacles.toml\"]"),
            ));
        }
        for (i, w) in file.sweep.worlds.get_ref().iter().enumerate() {
            let field = format!("sweep.worlds[{i}]");
            let wpath = base.join(w.get_ref());
            let key = wpath
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            if worlds.iter().any(|x: &SpecWorld| x.key == key) {
                errs.push(at(
                    Some(w.span()),
                    &field,
                    format!("two worlds have the key `{key}` (the file stem)"),
                    Some("rename one of the files"),
                ));
                continue;
            }
            let bytes = match std::fs::read(&wpath) {
                Ok(b) => b,
                Err(e) => {
                    errs.push(at(
                        Some(w.span()),
                        &field,
                        format!("cannot read world {}: {e}", wpath.display()),
                        Some("world paths are relative to the spec file"),
                    ));
                    continue;
                }
            };
            let wtext = String::from_utf8_lossy(&bytes).into_owned();
            match wtext.parse::<toml::Table>() {
                Ok(table) => {
                    worlds.push(SpecWorld {
                        key,
                        path: wpath,
                        table,
                    });
                    world_bytes.push(bytes);
                }
                Err(e) => errs.push(spec_error(
                    &wpath,
                    &wtext,
                    e.span(),
                    "",
                    e.message().trim().to_string(),
                    Some("the world file is not valid TOML".into()),
                )),
            }
        }

        // Seeds and draws.
        let count = |v: &Option<Spanned<i64>>, min: i64, default: i64| match v {
            None => Ok(default as u32),
            Some(s) if *s.get_ref() >= min && *s.get_ref() <= u32::MAX as i64 => {
                Ok(*s.get_ref() as u32)
            }
            Some(s) => Err(s.span()),
        };
        let range = |min: i64| format!("must be between {min} and {}", u32::MAX);
        let seeds = count(&file.sweep.seeds, 1, 1).unwrap_or_else(|span| {
            errs.push(at(Some(span), "sweep.seeds", range(1), None));
            1
        });
        let draws = count(&file.sweep.draws, 0, 0).unwrap_or_else(|span| {
            errs.push(at(Some(span), "sweep.draws", range(0), None));
            0
        });

        // Fixed overrides.
        let mut set = Vec::new();
        let mut set_spans = Vec::new();
        for (p, v) in &file.set {
            let field = format!("set.\"{p}\"");
            match FieldPath::parse(p) {
                Ok(fp) if fp.is_keys(&["world", "seed"]) => errs.push(at(
                    Some(v.span()),
                    &field,
                    "the sweep sets `world.seed` itself (one seed per case)".into(),
                    Some("use `[sweep] seeds = N`"),
                )),
                Ok(fp) => {
                    if let Err(m) = check_finite(v.get_ref()) {
                        errs.push(at(Some(v.span()), &field, m, None));
                    }
                    set.push((fp, v.get_ref().clone()));
                    set_spans.push(v.span());
                }
                Err(e) => errs.push(at(Some(v.span()), &field, e.to_string(), None)),
            }
        }

        // Axes.
        let mut axes: Vec<Axis> = Vec::new();
        for (i, a) in file.axis.iter().enumerate() {
            let field = format!("axis[{i}]");
            let fp = match FieldPath::parse(a.path.get_ref()) {
                Ok(fp) => fp,
                Err(e) => {
                    errs.push(at(
                        Some(a.path.span()),
                        &format!("{field}.path"),
                        e.to_string(),
                        None,
                    ));
                    continue;
                }
            };
            if fp.is_keys(&["world", "seed"]) {
                errs.push(at(
                    Some(a.path.span()),
                    &format!("{field}.path"),
                    "the sweep sets `world.seed` itself (one seed per case)".into(),
                    Some("use `[sweep] seeds = N`"),
                ));
            }
            if let Some((other, _)) = set.iter().find(|(s, _)| overlaps(s, &fp)) {
                errs.push(at(
                    Some(a.path.span()),
                    &format!("{field}.path"),
                    format!("`[set]` already changes `{other}`"),
                    None,
                ));
            }
            if let Some(other) = axes.iter().find(|b| overlaps(&b.path, &fp)) {
                errs.push(at(
                    Some(a.path.span()),
                    &format!("{field}.path"),
                    format!("axis `{}` already changes `{}`", other.name, other.path),
                    None,
                ));
            }
            let (name, name_span) = match &a.name {
                Some(n) => (n.get_ref().clone(), n.span()),
                None => (fp.as_str().to_string(), a.path.span()),
            };
            if name.is_empty()
                || KEY_COLUMNS.contains(&name.as_str())
                || Metric::from_name(&name).is_some()
            {
                errs.push(at(
                    Some(name_span.clone()),
                    &format!("{field}.name"),
                    format!("`{name}` cannot name an axis: it is empty or names another column"),
                    Some("choose another `name`"),
                ));
            }
            if axes.iter().any(|b| b.name == name) {
                errs.push(at(
                    Some(name_span),
                    &format!("{field}.name"),
                    format!("two axes are named `{name}`"),
                    None,
                ));
            }
            let values = match (&a.values, &a.uniform) {
                (Some(v), None) => {
                    let vs = v.get_ref();
                    if vs.is_empty() {
                        errs.push(at(
                            Some(v.span()),
                            &format!("{field}.values"),
                            "no values".into(),
                            None,
                        ));
                    }
                    let mut seen = BTreeSet::new();
                    for x in vs {
                        if let Err(m) = check_finite(x) {
                            errs.push(at(Some(v.span()), &format!("{field}.values"), m, None));
                        }
                        if !seen.insert(value_label(x)) {
                            errs.push(at(
                                Some(v.span()),
                                &format!("{field}.values"),
                                format!("the value {} is listed twice", value_label(x)),
                                None,
                            ));
                        }
                    }
                    AxisValues::Grid(vs.clone())
                }
                (None, Some(u)) => {
                    let [low, high] = *u.get_ref();
                    if !(low.is_finite() && high.is_finite() && low < high) {
                        errs.push(at(
                            Some(u.span()),
                            &format!("{field}.uniform"),
                            "needs finite bounds [low, high] with low < high".into(),
                            None,
                        ));
                    }
                    AxisValues::Uniform { low, high }
                }
                _ => {
                    errs.push(at(
                        Some(a.path.span()),
                        &field,
                        "an axis has either `values` (a grid) or `uniform = [low, high]` (random draws)".into(),
                        None,
                    ));
                    continue;
                }
            };
            axes.push(Axis {
                name,
                path: fp,
                values,
                span: a.path.span(),
            });
        }
        let random = file.axis.iter().any(|a| a.uniform.is_some());
        if random && draws == 0 {
            errs.push(at(
                file.sweep.draws.as_ref().map(|d| d.span()).or(Some(0..0)),
                "sweep.draws",
                "random (`uniform`) axes need `draws` ≥ 1".into(),
                Some("e.g. draws = 50"),
            ));
        }
        if !random && draws > 0 {
            errs.push(at(
                file.sweep.draws.as_ref().map(|d| d.span()),
                "sweep.draws",
                "`draws` without a random (`uniform`) axis".into(),
                Some("remove `draws`, or give an axis `uniform = [low, high]`"),
            ));
        }

        // Metrics.
        let metrics = match &file.sweep.metrics {
            None => Metric::STANDARD.to_vec(),
            Some(list) => {
                let mut out: Vec<Metric> = Vec::new();
                for (i, m) in list.iter().enumerate() {
                    match Metric::from_name(m.get_ref()) {
                        Some(x) if out.contains(&x) => errs.push(at(
                            Some(m.span()),
                            &format!("sweep.metrics[{i}]"),
                            format!("`{}` is listed twice", m.get_ref()),
                            None,
                        )),
                        Some(x) => out.push(x),
                        None => errs.push(at(
                            Some(m.span()),
                            &format!("sweep.metrics[{i}]"),
                            format!("unknown metric `{}`", m.get_ref()),
                            Some(&format!(
                                "one of {}, or clearance.TARGET (an obstacle name, net, seafloor, surface)",
                                Metric::STANDARD.map(|m| m.name()).join(", ")
                            )),
                        )),
                    }
                }
                out
            }
        };

        // Report.
        let heatmap = match &file.report.heatmap {
            Some(h) => {
                for n in h.get_ref() {
                    if !axes.iter().any(|a| &a.name == n) {
                        errs.push(at(
                            Some(h.span()),
                            "report.heatmap",
                            format!("no axis is named `{n}`"),
                            Some(&format!(
                                "the axes are: {}",
                                axes.iter()
                                    .map(|a| a.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )),
                        ));
                    }
                }
                Some(h.get_ref().clone())
            }
            None => None,
        };

        if !errs.is_empty() {
            return Err(SweepError::Spec(SpecErrors(errs)));
        }
        let name = file.sweep.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "sweep".into())
        });
        let canonical = Canonical {
            worlds: file
                .sweep
                .worlds
                .get_ref()
                .iter()
                .map(|w| w.get_ref().as_str())
                .collect(),
            set: set.iter().map(|(p, v)| (p.as_str(), v)).collect(),
            axes: axes
                .iter()
                .map(|a| (a.name.as_str(), a.path.as_str(), &a.values))
                .collect(),
            seeds,
            draws,
            metrics: metrics.iter().map(Metric::name).collect(),
        };
        let canonical = serde_json::to_string(&canonical)
            .map_err(|e| SweepError::Spec(SpecErrors(vec![at(None, "", e.to_string(), None)])))?;
        let keyed: Vec<(&str, &[u8])> = worlds
            .iter()
            .zip(&world_bytes)
            .map(|(w, b)| (w.key.as_str(), b.as_slice()))
            .collect();
        let hash = spec_hash(&canonical, &keyed);
        Ok(Spec {
            name,
            description: file.sweep.description,
            path: path.to_path_buf(),
            worlds,
            set,
            axes,
            seeds,
            draws,
            metrics,
            report: ReportOptions {
                heatmap,
                worst: file.report.worst.unwrap_or(10),
            },
            hash,
            text: text.to_string(),
            set_spans,
        })
    }

    /// The spec hash: the spec's content (worlds as written, `[set]`, axes, seeds,
    /// draws, metrics; not its name, description or report settings) and the bytes of
    /// every world file. Editing a world makes another sweep: other seeds, and shards
    /// that do not merge with the old ones.
    pub fn hash(&self) -> SpecHash {
        self.hash
    }

    /// Checks that every axis value and fixed override applies to every world before
    /// anything runs: each path must exist in the world, or be created into a field the
    /// world format accepts (its documented defaults), as `runner` checks it.
    pub fn preflight(&self, runner: &dyn CaseRunner) -> Result<(), SweepError> {
        let mut errs = Vec::new();
        for (wi, w) in self.worlds.iter().enumerate() {
            // The base: every override at its first value (random axes at `low`).
            let first: Vec<toml::Value> = self.axes.iter().map(first_value).collect();
            let mut base = w.table.clone();
            let mut created: Vec<(String, Range<usize>, String)> = Vec::new();
            let mut bad = false;
            for ((p, v), span) in self.set.iter().zip(&self.set_spans) {
                match p.set(&mut base, v.clone()) {
                    Ok(Some(c)) => created.push((c, span.clone(), format!("set.\"{p}\""))),
                    Ok(None) => {}
                    Err(e) => {
                        errs.push(self.world_error(span.clone(), &format!("set.\"{p}\""), wi, &e));
                        bad = true;
                    }
                }
            }
            for (i, (a, v)) in self.axes.iter().zip(&first).enumerate() {
                match a.path.set(&mut base, v.clone()) {
                    Ok(Some(c)) => created.push((c, a.span.clone(), format!("axis[{i}].path"))),
                    Ok(None) => {}
                    Err(e) => {
                        errs.push(self.world_error(
                            a.span.clone(),
                            &format!("axis[{i}].path"),
                            wi,
                            &e,
                        ));
                        bad = true;
                    }
                }
            }
            if bad {
                continue;
            }
            set_seed(&mut base, 0);
            if let Err(m) = runner.check(&base, &w.path) {
                let (span, field, msg) = match created.first() {
                    Some((c, span, field)) => (
                        Some(span.clone()),
                        field.clone(),
                        format!(
                            "world `{}` ({}) has no `{c}`, and the world format does not accept it as set here: {m}",
                            w.key,
                            w.path.display()
                        ),
                    ),
                    None => (
                        None,
                        String::new(),
                        format!(
                            "world `{}` ({}) does not accept the first value of every axis: {m}",
                            w.key,
                            w.path.display()
                        ),
                    ),
                };
                errs.push(spec_error(
                    &self.path,
                    &self.text,
                    span,
                    field,
                    msg,
                    Some("a path must exist in the world or be a field of its format with a documented default (worlds/README.md)".into()),
                ));
                continue;
            }
            // Every other value of every axis, the others at their first value.
            for (i, a) in self.axes.iter().enumerate() {
                let others: Vec<toml::Value> = match &a.values {
                    AxisValues::Grid(vs) => vs.iter().skip(1).cloned().collect(),
                    AxisValues::Uniform { high, .. } => vec![toml::Value::Float(*high)],
                };
                for v in others {
                    let mut t = base.clone();
                    if let Err(e) = a.path.set(&mut t, v.clone()) {
                        errs.push(self.world_error(
                            a.span.clone(),
                            &format!("axis[{i}].path"),
                            wi,
                            &e,
                        ));
                        break;
                    }
                    if let Err(m) = runner.check(&t, &w.path) {
                        errs.push(spec_error(
                            &self.path,
                            &self.text,
                            Some(a.span.clone()),
                            format!("axis[{i}]"),
                            format!(
                                "world `{}` does not accept {} = {}: {m}",
                                w.key,
                                a.path,
                                value_label(&v)
                            ),
                            None,
                        ));
                    }
                }
            }
        }
        if errs.is_empty() {
            Ok(())
        } else {
            Err(SweepError::Spec(SpecErrors(errs)))
        }
    }

    fn world_error(
        &self,
        span: Range<usize>,
        field: &str,
        world: usize,
        e: &PathError,
    ) -> SpecDiagnostic {
        let w = &self.worlds[world];
        spec_error(
            &self.path,
            &self.text,
            Some(span),
            field,
            format!("in world `{}` ({}): {e}", w.key, w.path.display()),
            None,
        )
    }

    /// The columns of this sweep's results table.
    pub fn columns(&self) -> Vec<Column> {
        let mut c = vec![
            Column::key("case", ColumnType::Int),
            Column::key("case_id", ColumnType::Text),
            Column::key("world", ColumnType::Text),
        ];
        for a in &self.axes {
            c.push(Column {
                name: a.name.clone(),
                ty: a.column_type(),
                role: Role::Axis,
                path: Some(a.path.as_str().to_string()),
            });
        }
        for (n, t) in [
            ("draw", ColumnType::Int),
            ("seed_index", ColumnType::Int),
            ("seed", ColumnType::Int),
            ("status", ColumnType::Text),
            ("error", ColumnType::Text),
        ] {
            c.push(Column::key(n, t));
        }
        for m in &self.metrics {
            c.push(Column {
                name: m.name(),
                ty: m.column_type(),
                role: Role::Metric,
                path: None,
            });
        }
        c
    }

    /// The table metadata of this sweep.
    pub fn table_meta(&self) -> TableMeta {
        TableMeta {
            format: TableMeta::FORMAT.to_string(),
            sweep: self.name.clone(),
            description: self.description.clone(),
            spec: self.path.to_string_lossy().into_owned(),
            spec_hash: self.hash.hex(),
            cases_total: self.case_count(),
            columns: self.columns(),
            heatmap: self.report.heatmap.clone(),
            worst: self.report.worst,
        }
    }
}

/// The first value of an axis (its `low` for a random axis).
fn first_value(a: &Axis) -> toml::Value {
    match &a.values {
        AxisValues::Grid(vs) => vs[0].clone(),
        AxisValues::Uniform { low, .. } => toml::Value::Float(*low),
    }
}

/// Writes `seed` as the world's `[world] seed`.
pub(crate) fn set_seed(world: &mut toml::Table, seed: u64) {
    let section = world
        .entry("world")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(t) = section {
        t.insert(
            "seed".into(),
            toml::Value::Integer(i64::try_from(seed).unwrap_or(i64::MAX)),
        );
    }
}

/// Whether one path is a prefix of the other (they change the same value).
fn overlaps(a: &FieldPath, b: &FieldPath) -> bool {
    let (x, y) = (a.steps(), b.steps());
    let n = x.len().min(y.len());
    x[..n] == y[..n]
}

/// A value as it appears in case ids: strings bare, everything else as TOML.
pub fn value_label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn check_finite(v: &toml::Value) -> Result<(), String> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => Err(format!("{x} is not a finite number")),
        toml::Value::Array(a) => a.iter().try_for_each(check_finite),
        toml::Value::Table(t) => t.values().try_for_each(check_finite),
        _ => Ok(()),
    }
}
