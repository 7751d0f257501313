//! Where a field is in a world file: from a dotted path such as
//! `obstacles[2].shape.radius` to a line and column, so validation errors
//! point at the text the user wrote.

use toml::de::{DeTable, DeValue};

/// A line and column in a file, both 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineCol {
    /// Line (1-based).
    pub line: usize,
    /// Column (1-based, in characters).
    pub column: usize,
}

/// Line and column of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> LineCol {
    let offset = offset.min(text.len());
    let before = &text[..floor_char_boundary(text, offset)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    LineCol { line, column }
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The text of line `line` (1-based), without its newline.
pub fn line_text(text: &str, line: usize) -> &str {
    text.lines().nth(line.saturating_sub(1)).unwrap_or("")
}

/// One step of a field path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn parse_path(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            out.push(Segment::Key(key));
        }
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            if let Ok(i) = idx.trim_end_matches(']').parse() {
                out.push(Segment::Index(i));
            }
        }
    }
    out
}

/// Byte span of the value at `path` (or of the deepest prefix of it that exists).
pub fn span_of(text: &str, path: &str) -> Option<core::ops::Range<usize>> {
    let root = DeTable::parse(text).ok()?;
    let segments = parse_path(path);
    let mut span = root.span();
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    let mut value: Option<&DeValue<'_>> = None;
    for seg in segments {
        match seg {
            Segment::Key(k) => {
                let t = match (table, value) {
                    (Some(t), _) => t,
                    (None, Some(DeValue::Table(t))) => t,
                    _ => break,
                };
                let Some((key, v)) = t.iter().find(|(key, _)| key.get_ref() == k) else {
                    break;
                };
                // Point at the key for tables (a whole table's span is large), at the value otherwise.
                span = match v.get_ref() {
                    DeValue::Table(_) | DeValue::Array(_) => key.span(),
                    _ => v.span(),
                };
                table = None;
                value = Some(v.get_ref());
            }
            Segment::Index(i) => {
                let Some(DeValue::Array(a)) = value else {
                    break;
                };
                let Some(v) = a.get(i) else { break };
                span = v.span();
                table = None;
                value = Some(v.get_ref());
            }
        }
    }
    Some(span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_fields() {
        let text = "[world]\nduration_s = 10\n\n[[obstacles]]\nname = \"a\"\nshape = { kind = \"ball\", radius = -1 }\n";
        let span = span_of(text, "obstacles[0].shape.radius").unwrap();
        let lc = line_col(text, span.start);
        assert_eq!(lc.line, 6);
        assert_eq!(&text[span], "-1");
        let span = span_of(text, "world.duration_s").unwrap();
        assert_eq!(
            line_col(text, span.start),
            LineCol {
                line: 2,
                column: 14
            }
        );
    }
}
