//! Typed warnings returned with a loaded vehicle: what the loader dropped or
//! assumed that a user should know about. The library never prints them.

use std::fmt;

/// Share of the diagonal scale above which a dropped coefficient is reported
/// (0.1 = 10 %); the rule is [`crate::reduce`]'s and `vehicles/README.md`'s.
pub const LARGE_DROPPED_TERM_RATIO: f64 = 0.1;

/// One thing the loader dropped, ignored or assumed.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadWarning {
    /// 1-based line of the element in the file (0 when unknown).
    pub line: u32,
    /// The element (e.g. `xV`, `added_mass[1][5]`, `lookup_current_x`).
    pub element: String,
    /// What happened.
    pub kind: WarningKind,
}

/// What a [`LoadWarning`] is about.
#[derive(Debug, Clone, PartialEq)]
pub enum WarningKind {
    /// A coefficient the 4-DOF model cannot carry was dropped, and it is large:
    /// `|value| > 10 % × scale` (see [`crate::reduce`] for the scale).
    LargeDroppedTerm {
        /// The coefficient, in the model's sign convention (positive = added
        /// inertia or dissipation), FRD, SI units.
        value: f64,
        /// The diagonal scale it is compared with, `√(a_ii a_jj)`.
        scale: f64,
        /// `|value| / scale` (`f64::INFINITY` when the scale is 0).
        ratio: f64,
        /// Why the model cannot carry it.
        reason: String,
    },
    /// An element was read but does not enter the model.
    Ignored {
        /// Why, and what the simulator does instead.
        reason: String,
    },
    /// A default was applied that changes the model.
    Assumed {
        /// Which default, and why.
        reason: String,
    },
}

impl fmt::Display for LoadWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: <{}>: ", self.line, self.element)?;
        match &self.kind {
            WarningKind::LargeDroppedTerm {
                value,
                scale,
                ratio,
                reason,
            } => {
                write!(f, "{value} dropped ({reason}); ")?;
                if ratio.is_finite() {
                    write!(
                        f,
                        "it is {:.0} % of the diagonal scale {scale:.4}",
                        100.0 * ratio
                    )
                } else {
                    write!(f, "the diagonal scale is 0")
                }
            }
            WarningKind::Ignored { reason } => write!(f, "ignored: {reason}"),
            WarningKind::Assumed { reason } => write!(f, "assumed: {reason}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_print_line_element_and_ratio() {
        let w = LoadWarning {
            line: 12,
            element: "xV".into(),
            kind: WarningKind::LargeDroppedTerm {
                value: 5.0,
                scale: 10.0,
                ratio: 0.5,
                reason: "damping is diagonal in the 4-DOF model".into(),
            },
        };
        let s = w.to_string();
        assert!(s.starts_with("line 12: <xV>: 5 dropped"), "{s}");
        assert!(s.contains("50 % of the diagonal scale 10.0000"), "{s}");
    }
}
