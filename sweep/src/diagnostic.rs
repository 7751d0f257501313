//! Errors in a sweep spec, with the file, line, column and field they come from.
//!
//! Rendered like the world files' diagnostics (`error: FILE:LINE:COL: `field`: message`,
//! the offending line with a caret, then `= help:`): the rendering is
//! `seaband_scenario::Diagnostic`'s, and so is the type ([`SpecDiagnostic`] is an alias).

use std::fmt;
use std::ops::Range;
use std::path::Path;

use seaband_scenario::{Diagnostic, Severity};

/// One error in a spec (or in a world it names): the world files' own
/// [`Diagnostic`], of severity `Error`. One diagnostic type
/// for worlds and sweeps; the name stays for the sweep's users.
pub type SpecDiagnostic = Diagnostic;

/// An error at byte span `span` of `text` (unlocated when `None`) about spec field `field`
/// (empty when unknown): [`Diagnostic::at_offset`] at the span's start, with the field.
pub fn spec_error(
    file: &Path,
    text: &str,
    span: Option<Range<usize>>,
    field: impl Into<String>,
    message: impl Into<String>,
    help: Option<String>,
) -> SpecDiagnostic {
    Diagnostic {
        field: field.into(),
        ..Diagnostic::at_offset(
            Severity::Error,
            file,
            text,
            span.map(|s| s.start),
            message,
            help,
        )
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
        let d = spec_error(
            Path::new("s.toml"),
            text,
            Some(16..18),
            "sweep.seeds",
            "must be at least 1",
            Some("e.g. seeds = 20".into()),
        );
        assert_eq!((d.line, d.column), (2, 9));
        assert_eq!(d.severity, Severity::Error);
        assert_eq!(d.source_line, "seeds = -1");
        let s = d.to_string();
        assert!(
            s.starts_with("error: s.toml:2:9: `sweep.seeds`: must be at least 1\n"),
            "{s}"
        );
        assert!(s.contains("2 | seeds = -1\n  |         ^\n"), "{s}");
        assert!(s.contains("= help: e.g. seeds = 20"), "{s}");
    }
}
