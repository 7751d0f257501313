//! Errors in a sweep spec, with the file, line, column and field they come from.
//!
//! Rendered like the world files' diagnostics (`error: FILE:LINE:COL: `field`: message`,
//! the offending line with a caret, then `= help:`).

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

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

/// Line and column (1-based, columns in characters) of byte `offset` of `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while offset > 0 && !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

impl fmt::Display for SpecDiagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "error: {}", self.file.display())?;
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
