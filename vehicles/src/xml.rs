//! Small strict readers over roxmltree nodes: numbers, vectors, booleans, each
//! error naming the source, the line, the element and the offending text.

use nalgebra::Vector3;
use roxmltree::{Document, Node};

use crate::VehicleError;

/// A parsed document and the name used in its errors.
pub(crate) struct Xml<'a, 'input> {
    pub doc: &'a Document<'input>,
    pub source_name: &'a str,
}

impl<'a, 'input> Xml<'a, 'input> {
    /// 1-based line of a node.
    pub fn line(&self, node: Node) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }

    /// Trimmed text content of an element (empty when it has none).
    pub fn text(node: Node) -> String {
        node.text().unwrap_or("").trim().to_string()
    }

    /// The first child element with local name `name`.
    pub fn child<'b>(node: Node<'b, 'input>, name: &str) -> Option<Node<'b, 'input>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == name)
    }

    /// All child elements, in order.
    pub fn elements<'b>(node: Node<'b, 'input>) -> impl Iterator<Item = Node<'b, 'input>> {
        node.children().filter(|c| c.is_element())
    }

    /// A [`VehicleError::BadValue`] for `node` with `reason`.
    pub fn bad(&self, node: Node, value: &str, reason: &str) -> VehicleError {
        VehicleError::BadValue {
            source_name: self.source_name.into(),
            line: self.line(node),
            element: node.tag_name().name().into(),
            value: value.into(),
            reason: reason.into(),
        }
    }

    /// A [`VehicleError::Invalid`] located at `node`.
    pub fn invalid(&self, node: Node, element: &str, reason: impl Into<String>) -> VehicleError {
        VehicleError::Invalid {
            source_name: self.source_name.into(),
            element: format!("line {}: {element}", self.line(node)),
            reason: reason.into(),
        }
    }

    /// A [`VehicleError::Unsupported`] located at `node`.
    pub fn unsupported(&self, node: Node, reason: impl Into<String>) -> VehicleError {
        VehicleError::Unsupported {
            source_name: self.source_name.into(),
            line: self.line(node),
            element: node.tag_name().name().into(),
            reason: reason.into(),
        }
    }

    /// The element's text as one finite number.
    pub fn number(&self, node: Node) -> Result<f64, VehicleError> {
        let t = Self::text(node);
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.bad(node, &t, "expected a finite number")),
        }
    }

    /// The element's text as whitespace-separated finite numbers; `counts`
    /// lists the accepted lengths (empty = any length ≥ 1).
    pub fn numbers(&self, node: Node, counts: &[usize]) -> Result<Vec<f64>, VehicleError> {
        let t = Self::text(node);
        self.numbers_in(node, &t, counts)
    }

    /// Whitespace-separated finite numbers in `text` (an element's text or
    /// attribute), reported at `node`.
    pub fn numbers_in(
        &self,
        node: Node,
        text: &str,
        counts: &[usize],
    ) -> Result<Vec<f64>, VehicleError> {
        let mut out = Vec::new();
        for word in text.split_whitespace() {
            match word.parse::<f64>() {
                Ok(v) if v.is_finite() => out.push(v),
                _ => {
                    return Err(self.bad(node, text, &format!("{word:?} is not a finite number")));
                }
            }
        }
        let ok = if counts.is_empty() {
            !out.is_empty()
        } else {
            counts.contains(&out.len())
        };
        if !ok {
            let want = if counts.is_empty() {
                "at least 1".to_string()
            } else {
                counts
                    .iter()
                    .map(|c| c.to_string())
                    .collect::<Vec<_>>()
                    .join(" or ")
            };
            return Err(self.bad(
                node,
                text,
                &format!("expected {want} numbers, found {}", out.len()),
            ));
        }
        Ok(out)
    }

    /// The element's text as three finite numbers.
    pub fn vector3(&self, node: Node) -> Result<Vector3<f64>, VehicleError> {
        let v = self.numbers(node, &[3])?;
        Ok(Vector3::new(v[0], v[1], v[2]))
    }

    /// The element's text as a boolean the way sdformat reads one: `true`,
    /// `false`, `1` or `0`, case-insensitive.
    pub fn boolean(&self, node: Node) -> Result<bool, VehicleError> {
        let t = Self::text(node);
        match t.to_ascii_lowercase().as_str() {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            _ => Err(self.bad(node, &t, "expected a boolean (true, false, 1 or 0)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with<R>(xml: &str, f: impl FnOnce(&Xml, Node) -> R) -> R {
        let doc = Document::parse(xml).unwrap();
        let x = Xml {
            doc: &doc,
            source_name: "t.xml",
        };
        f(&x, doc.root_element())
    }

    #[test]
    fn booleans_read_like_sdformat() {
        for (t, v) in [
            ("true", true),
            ("False", false),
            ("1", true),
            (" 0 ", false),
        ] {
            assert_eq!(
                with(&format!("<a>{t}</a>"), |x, n| x.boolean(n).unwrap()),
                v
            );
        }
        let msg = with("<a>yes</a>", |x, n| x.boolean(n).unwrap_err().to_string());
        assert!(msg.contains("t.xml:1") && msg.contains("yes"), "{msg}");
    }

    #[test]
    fn number_lists_check_their_length_and_finiteness() {
        let v = with("<a> 1 2\n 3 </a>", |x, n| x.numbers(n, &[3]).unwrap());
        assert_eq!(v, vec![1.0, 2.0, 3.0]);
        let msg = with("<a>1 2</a>", |x, n| {
            x.numbers(n, &[6, 36]).unwrap_err().to_string()
        });
        assert!(msg.contains("expected 6 or 36 numbers, found 2"), "{msg}");
        let msg = with("<a>1 nan 3</a>", |x, n| {
            x.numbers(n, &[3]).unwrap_err().to_string()
        });
        assert!(msg.contains("\"nan\""), "{msg}");
    }
}
