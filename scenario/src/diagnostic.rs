//! Errors and warnings about a world file, with the place they come from.

use std::fmt;
use std::path::{Path, PathBuf};

use super::location::{line_col, line_text, span_of};

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The world runs, but probably not as meant (e.g. a waypoint inside an obstacle).
    Warning,
    /// The world cannot run.
    Error,
}

/// One finding about a world file (or a sweep spec: `seaband_sweep::SpecDiagnostic` is this
/// type).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The file.
    pub file: PathBuf,
    /// 1-based line (0 when unknown).
    pub line: usize,
    /// 1-based column (0 when unknown).
    pub column: usize,
    /// Dotted field path, e.g. `obstacles[2].shape.radius` (empty when unknown).
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// What would be valid.
    pub help: Option<String>,
    /// The offending line of the file.
    pub source_line: String,
}

impl Diagnostic {
    /// A finding at `field` of `text` (located by path).
    pub fn at_field(
        severity: Severity,
        file: &Path,
        text: &str,
        field: &str,
        message: impl Into<String>,
        help: Option<String>,
    ) -> Self {
        let offset = span_of(text, &spelled_as_in(text, field)).map(|span| span.start);
        Self {
            field: field.to_string(),
            ..Self::at_offset(severity, file, text, offset, message, help)
        }
    }

    /// A finding at a byte offset of `text`.
    pub fn at_offset(
        severity: Severity,
        file: &Path,
        text: &str,
        offset: Option<usize>,
        message: impl Into<String>,
        help: Option<String>,
    ) -> Self {
        let (line, column, source_line) = match offset {
            Some(o) => {
                let lc = line_col(text, o);
                (lc.line, lc.column, line_text(text, lc.line).to_string())
            }
            None => (0, 0, String::new()),
        };
        Self {
            severity,
            file: file.to_path_buf(),
            line,
            column,
            field: String::new(),
            message: message.into(),
            help,
            source_line,
        }
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{kind}: {}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        if !self.field.is_empty() {
            write!(f, ": `{}`", self.field)?;
        }
        writeln!(f, ": {}", self.message)?;
        if self.line > 0 && !self.source_line.is_empty() {
            let gutter = self.line.to_string().len();
            writeln!(f, "{:gutter$} |", "")?;
            writeln!(f, "{} | {}", self.line, self.source_line)?;
            let pad: String = self
                .source_line
                .chars()
                .take(self.column.saturating_sub(1))
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            writeln!(f, "{:gutter$} | {pad}^", "")?;
        }
        if let Some(help) = &self.help {
            writeln!(f, "  = help: {help}")?;
        }
        Ok(())
    }
}

/// Why a world file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("error: cannot read world file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid: syntax, unknown fields, or values out of range.
    #[error("{}", render(.0))]
    Invalid(Vec<Diagnostic>),
}

impl ScenarioError {
    /// The findings, if the file was read.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            Self::Io { .. } => &[],
            Self::Invalid(d) => d,
        }
    }
}

fn render(diagnostics: &[Diagnostic]) -> String {
    let mut s = String::new();
    for d in diagnostics {
        s.push_str(&d.to_string());
    }
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    s.push_str(&format!(
        "{errors} error{} in world file",
        if errors == 1 { "" } else { "s" }
    ));
    s
}

/// Field paths whose key has an alias in the world format: (canonical, alias).
const ALIASES: &[(&str, &str)] = &[("vehicle.model", "vehicle.urdf")];

/// `field`, spelled with the alias key when the file uses the alias, so a finding
/// points at the line the user wrote.
fn spelled_as_in(text: &str, field: &str) -> String {
    for (canonical, alias) in ALIASES {
        if let Some(rest) = field.strip_prefix(canonical) {
            let (table, key) = alias.split_once('.').unwrap_or(("", alias));
            let uses_alias = text
                .parse::<toml::Table>()
                .ok()
                .and_then(|t| t.get(table)?.as_table()?.get(key).cloned())
                .is_some();
            if uses_alias {
                return format!("{alias}{rest}");
            }
        }
    }
    field.to_string()
}
