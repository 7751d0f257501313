//! Errors in a sweep spec, with the file, line, column and field they come from.
//!
//! Rendered like the world files' diagnostics (`error: FILE:LINE:COL: `field`: message`,
//! the offending line with a caret, then `= help:`): the rendering is
//! `seaband_scenario::Diagnostic`'s, one copy for both.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use seaband_scenario::{Diagnostic, Severity};

/// One error in a spec (or in a world it names).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecDiagnostic {
    /// The file.
    pub file: PathBuf,
    /// 1-based line (0 when unknown).
    pub line: usize,
    /// 1-based column (0 when unknown).
    pub column: usize,
    /// The spec field, e.g. `axis[1].path` (empty when unknown).
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// What would be valid.
    pub help: Option<String>,
    /// The offending line of the file.
    pub source_line: String,
}

impl SpecDiagnostic {
    /// An error at byte span `span` of `text` (unlocated when `None`).
    pub fn at(
        file: &Path,
        text: &str,
        span: Option<Range<usize>>,
        field: impl Into<String>,
        message: impl Into<String>,
        help: Option<String>,
    ) -> Self {
        let (line, column, source_line) = match span {
            Some(s) => {
                let (line, column) = line_col(text, s.start);
                let source_line = text.lines().nth(line - 1).unwrap_or("").to_string();
                (line, column, source_line)
            }
            None => (0, 0, String::new()),
        };
        Self {
            file: file.to_path_buf(),
            line,
            column,
            field: field.into(),
            message: message.into(),
            help,
            source_line,
        }
    }
}

/// Line and column (1-based, columns in characters) of byte `offset` of `text`
/// (`seaband_scenario::line_col`, the world files' own).
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let lc = seaband_scenario::line_col(text, offset);
    (lc.line, lc.column)
}

impl fmt::Display for SpecDiagnostic {
    /// The world files' rendering (`seaband_scenario::Diagnostic`), as an error.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = Diagnostic {
            severity: Severity::Error,
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            field: self.field.clone(),
            message: self.message.clone(),
            help: self.help.clone(),
            source_line: self.source_line.clone(),
        };
        write!(f, "{d}")
    }
}

/// Every error found in a spec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecErrors(pub Vec<SpecDiagnostic>);

impl fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.0 {
            write!(f, "{d}")?;
        }
        let n = self.0.len();
        write!(
            f,
            "{n} error{} in sweep spec",
            if n == 1 { "" } else { "s" }
        )
    }
}

impl std::error::Error for SpecErrors {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_place_line_and_caret() {
        let text = "[sweep]\nseeds = -1\n";
        let d = SpecDiagnostic::at(
            Path::new("s.toml"),
            text,
            Some(16..18),
            "sweep.seeds",
            "must be at least 1",
            Some("e.g. seeds = 20".into()),
        );
        assert_eq!((d.line, d.column), (2, 9));
        let s = d.to_string();
        assert!(
            s.starts_with("error: s.toml:2:9: `sweep.seeds`: must be at least 1\n"),
            "{s}"
        );
        assert!(s.contains("2 | seeds = -1\n  |         ^\n"), "{s}");
        assert!(s.contains("= help: e.g. seeds = 20"), "{s}");
    }
}
