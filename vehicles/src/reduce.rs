//! From 6-DOF hydrodynamic coefficients to the 4-DOF model `[u, v, w, r]`
//! (paper Sec. 2: roll and pitch are passively stable and locked), with a
//! warning for every large coefficient that the model cannot carry.
//!
//! Every format reader turns its coefficients into terms first: body FRD,
//! SI units, in the model's sign convention (positive = added inertia or
//! dissipation). Then, with `i, j ∈ {u, v, w, r}`:
//!
//! * added mass `M_A` row `i`, column `j` (all 16 entries) → `VehicleModel::m_a`;
//! * linear damping, diagonal → `d_linear`;
//! * quadratic damping `ν_i abs(ν_i)`, diagonal → `d_quadratic`.
//!
//! Everything else is dropped:
//! * roll and pitch rows and columns (`k, m`; `p, q`): the DOFs are locked. A
//!   roll/pitch *diagonal* term goes with its DOF, silently; a *coupling*
//!   between `[u, v, w, r]` and `[p, q]` is exact to drop under the lock, but a
//!   large one says the lock changes the dynamics, so it is reported;
//! * off-diagonal damping within `[u, v, w, r]` (linear `xV`, quadratic
//!   `xUabsV`, `nVabsR`, ...): the model's damping is diagonal;
//! * signed quadratic damping `ν_j ν_k` (gz-sim's deprecated `xUU` form) and
//!   uuv_simulator's forward-speed damping `u · ν_j`: not in the model.
//!
//! **The rule for "large".** A dropped coefficient `c` relating force DOF `i`
//! to velocity DOF `j` is reported when
//!
//! ```text
//! |c| > 0.1 · √(a_ii · a_jj)
//! ```
//!
//! where `a` is the diagonal of its family, 6-DOF, as the file gives it: for
//! added mass `a_ii = M_RB,ii + M_A,ii` (mass or inertia about the body origin
//! plus added mass), for damping `a_ii = D_lin,ii + D_quad,ii · 1` (the
//! damping at a unit speed, 1 m/s or 1 rad/s; every damping coefficient is
//! evaluated at unit speeds, forward-speed damping at `u` = 1 m/s). The
//! geometric mean makes the ratio dimensionless (`c² / (a_ii a_jj)` is a ratio
//! of powers for `i ≠ j`). When the scale is 0, any non-zero `c` is reported.
//! The 10 % is [`crate::LARGE_DROPPED_TERM_RATIO`].
//!
//! Off-diagonal `M_A` entries within `[u, v, w, r]` are kept in `M`, but
//! `C_A(ν)` is built from the diagonal only (as `VehicleModel::coriolis` says,
//! and as gz-sim's Hydrodynamics system builds it).

use nalgebra::{Matrix4, Vector4};

use crate::warning::{LARGE_DROPPED_TERM_RATIO, LoadWarning, WarningKind};

/// 6-DOF index → index in the 4-DOF model `[u, v, w, r]`.
pub(crate) fn dof4(i: usize) -> Option<usize> {
    match i {
        0 => Some(0),
        1 => Some(1),
        2 => Some(2),
        5 => Some(3),
        _ => None,
    }
}

/// What a [`Term`] multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TermKind {
    /// Force `−c ν̇_j`.
    AddedMass,
    /// Force `−c ν_j`.
    Linear,
    /// Force `−c ν_j |ν_k|` (gz-sim `xUabsV` is `(i, j, k) = (x, U, V)`).
    QuadraticAbs(usize),
    /// Force `−c ν_j ν_k` (gz-sim's deprecated `xUU` form).
    QuadraticSigned(usize),
    /// Force `−c u ν_j` (uuv_simulator `linear_damping_forward_speed`).
    ForwardSpeed,
}

/// One 6-DOF coefficient, body FRD, in the model's sign convention.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Term {
    /// What it multiplies.
    pub kind: TermKind,
    /// Force DOF `0..6` (`x y z k m n`).
    pub row: usize,
    /// Velocity DOF `0..6` (`u v w p q r`).
    pub col: usize,
    /// Value (kg, N·s/m, ... ; positive = inertia / dissipation).
    pub value: f64,
    /// The element it came from, for warnings (`xV`, `added_mass[1][5]`).
    pub element: String,
    /// Its line.
    pub line: u32,
    /// Appended to the drop reason (e.g. "uuv_simulator ignores it too").
    pub note: Option<&'static str>,
}

/// The 4-DOF hydrodynamic part of a [`crate::VehicleModel`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Reduced {
    /// `M_A` (kg, kg·m²).
    pub m_a: Matrix4<f64>,
    /// Linear damping (positive).
    pub d_linear: Vector4<f64>,
    /// Quadratic damping (positive).
    pub d_quadratic: Vector4<f64>,
}

/// Reduces `terms` to the 4-DOF model. `rigid_diag` is the 6-DOF rigid-body
/// diagonal `[m, m, m, I_x, I_y, I_z]` about the body origin (kg, kg·m²),
/// for the added-mass scale of the rule.
pub(crate) fn reduce(terms: &[Term], rigid_diag: &[f64; 6]) -> (Reduced, Vec<LoadWarning>) {
    let mut am_diag = *rigid_diag;
    let mut damp_diag = [0.0; 6];
    for t in terms.iter().filter(|t| t.row == t.col) {
        match t.kind {
            TermKind::AddedMass => am_diag[t.row] += t.value,
            TermKind::Linear => damp_diag[t.row] += t.value,
            TermKind::QuadraticAbs(k) if k == t.row => damp_diag[t.row] += t.value,
            _ => {}
        }
    }

    let mut out = Reduced {
        m_a: Matrix4::zeros(),
        d_linear: Vector4::zeros(),
        d_quadratic: Vector4::zeros(),
    };
    let mut warnings = Vec::new();
    for t in terms {
        let (i4, j4) = (dof4(t.row), dof4(t.col));
        let diagonal = t.row == t.col
            && match t.kind {
                TermKind::QuadraticAbs(k) | TermKind::QuadraticSigned(k) => k == t.row,
                _ => true,
            };
        match (t.kind, i4, j4) {
            (TermKind::AddedMass, Some(i), Some(j)) => {
                out.m_a[(i, j)] = t.value;
                continue;
            }
            (TermKind::Linear, Some(i), Some(_)) if diagonal => {
                out.d_linear[i] = t.value;
                continue;
            }
            (TermKind::QuadraticAbs(_), Some(i), Some(_)) if diagonal => {
                out.d_quadratic[i] = t.value;
                continue;
            }
            _ => {}
        }
        // Dropped.
        if t.value == 0.0 || (diagonal && i4.is_none()) {
            continue; // nothing, or a roll/pitch term that goes with its DOF
        }
        let reason = if i4.is_none() || j4.is_none() {
            "couples to roll or pitch, which the 4-DOF model locks"
        } else {
            match t.kind {
                // Kept above: added mass within [u, v, w, r] never gets here.
                TermKind::AddedMass => "added mass",
                TermKind::Linear => "the 4-DOF model's linear damping is diagonal",
                TermKind::QuadraticAbs(_) => {
                    "the 4-DOF model's quadratic damping is diagonal (only ν_i |ν_i|)"
                }
                TermKind::QuadraticSigned(_) => {
                    "signed quadratic damping ν_j ν_k is not in the model (gz-sim suggests the \
                     abs form, e.g. xUabsU for xUU)"
                }
                TermKind::ForwardSpeed => "forward-speed damping u·ν_j is not in the model",
            }
        };
        let diag = if t.kind == TermKind::AddedMass {
            &am_diag
        } else {
            &damp_diag
        };
        let scale = (diag[t.row] * diag[t.col]).abs().sqrt();
        let ratio = if scale > 0.0 {
            t.value.abs() / scale
        } else {
            f64::INFINITY
        };
        if ratio > LARGE_DROPPED_TERM_RATIO {
            let reason = match t.note {
                Some(note) => format!("{reason}; {note}"),
                None => reason.to_string(),
            };
            warnings.push(LoadWarning {
                line: t.line,
                element: t.element.clone(),
                kind: WarningKind::LargeDroppedTerm {
                    value: t.value,
                    scale,
                    ratio,
                    reason,
                },
            });
        }
    }
    (out, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn term(kind: TermKind, row: usize, col: usize, value: f64) -> Term {
        Term {
            kind,
            row,
            col,
            value,
            element: format!("{kind:?}[{row}][{col}]"),
            line: 1,
            note: None,
        }
    }

    #[test]
    fn keeps_the_4dof_blocks_and_drops_the_rest() {
        use TermKind::*;
        let terms = vec![
            term(AddedMass, 0, 0, 5.0),
            term(AddedMass, 1, 5, 0.5), // yDotR: kept off-diagonal
            term(AddedMass, 3, 3, 1.0), // roll diagonal: silent
            term(Linear, 5, 5, 2.0),
            term(QuadraticAbs(2), 2, 2, 7.0),
            term(QuadraticAbs(3), 3, 3, 9.0), // roll: silent
        ];
        let (r, w) = reduce(&terms, &[10.0, 10.0, 10.0, 1.0, 1.0, 2.0]);
        assert_eq!(r.m_a[(0, 0)], 5.0);
        assert_eq!(r.m_a[(1, 3)], 0.5);
        assert_eq!(r.d_linear, Vector4::new(0.0, 0.0, 0.0, 2.0));
        assert_eq!(r.d_quadratic, Vector4::new(0.0, 0.0, 7.0, 0.0));
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn the_ten_percent_rule_uses_the_geometric_mean_of_the_diagonals() {
        use TermKind::*;
        // Damping at unit speed: a_uu = 4 + 16 = 20, a_rr = 1 + 4 = 5 → scale 10.
        let base = vec![
            term(Linear, 0, 0, 4.0),
            term(QuadraticAbs(0), 0, 0, 16.0),
            term(Linear, 5, 5, 1.0),
            term(QuadraticAbs(5), 5, 5, 4.0),
        ];
        let with = |extra: Term| {
            let mut t = base.clone();
            t.push(extra);
            reduce(&t, &[0.0; 6]).1
        };
        assert!(with(term(Linear, 0, 5, 1.0)).is_empty()); // 10 %: not above
        let w = with(term(Linear, 0, 5, -1.5)); // 15 %
        assert_eq!(w.len(), 1);
        match &w[0].kind {
            WarningKind::LargeDroppedTerm { scale, ratio, .. } => {
                assert_eq!(*scale, 10.0);
                assert!((ratio - 0.15).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        // Zero scale (no sway damping): any non-zero coupling is large.
        let w = with(term(Linear, 1, 0, 1e-6));
        assert!(matches!(
            w[0].kind,
            WarningKind::LargeDroppedTerm { ratio, .. } if ratio.is_infinite()
        ));
        // Added mass compares with M_RB + M_A: 30 kg sway and 3 kg·m² roll → √90.
        let (_, w) = reduce(
            &[term(AddedMass, 1, 3, 0.9)],
            &[20.0, 30.0, 30.0, 3.0, 3.0, 3.0],
        );
        assert!(w.is_empty(), "0.9 < 0.1·√90 = 0.95: {w:?}");
        let (_, w) = reduce(
            &[term(AddedMass, 1, 3, 1.0)],
            &[20.0, 30.0, 30.0, 3.0, 3.0, 3.0],
        );
        assert_eq!(w.len(), 1);
    }
}
