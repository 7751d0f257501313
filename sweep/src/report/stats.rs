//! The numbers behind the report: success rates per axis value and per pair of axis
//! values, distributions, the worst cases.
//!
//! A case succeeds when it ran (`status = ok`) and every expectation of its world held
//! (`passed = true`); a case that failed with an error counts as a failure.

use crate::table::{Cell, ColumnType, Role, Table};

/// Axes with more distinct values than this are binned.
pub const MAX_GROUPS: usize = 12;
/// Bins of a binned axis.
pub const BINS: usize = 8;

/// Whether row `r` of `t` succeeded.
pub fn success(t: &Table, r: &[Cell]) -> bool {
    let ok = t
        .meta
        .column("status")
        .is_some_and(|i| r[i].as_str() == Some("ok"));
    let passed = t
        .meta
        .column("passed")
        .is_some_and(|i| r[i].as_bool() == Some(true));
    ok && passed
}

/// A count of successes with its Wilson score interval (95 %).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    /// Cases.
    pub n: usize,
    /// Successes.
    pub k: usize,
}

impl Rate {
    /// `k / n` (0 for no cases).
    pub fn value(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.k as f64 / self.n as f64
        }
    }

    /// The Wilson score interval at z = 1.96: `(p̂ + z²/2n ± z √(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n)`.
    pub fn wilson(&self) -> (f64, f64) {
        if self.n == 0 {
            return (0.0, 1.0);
        }
        let z = 1.96_f64;
        let n = self.n as f64;
        let p = self.value();
        let d = 1.0 + z * z / n;
        let c = p + z * z / (2.0 * n);
        let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
        (((c - h) / d).max(0.0), ((c + h) / d).min(1.0))
    }
}

/// How an axis's cases are grouped.
#[derive(Debug, Clone, PartialEq)]
pub struct Groups {
    /// Axis (column) name.
    pub axis: String,
    /// Label of each group, in order.
    pub labels: Vec<String>,
    /// Group of each row (`None` when the cell is null).
    pub of_row: Vec<Option<usize>>,
}

/// Groups the rows of `t` by the values of axis column `col`: one group per distinct
/// value (numbers in numeric order, others in order of first appearance), or [`BINS`]
/// equal-width bins when a numeric axis has more than [`MAX_GROUPS`] values.
pub fn groups(t: &Table, col: usize) -> Groups {
    let c = &t.meta.columns[col];
    let cells: Vec<&Cell> = t.rows.iter().map(|r| &r[col]).collect();
    let numeric = c.ty == ColumnType::Float || c.ty == ColumnType::Int;
    let mut labels: Vec<String> = Vec::new();
    let mut of_row = vec![None; cells.len()];
    if numeric {
        let mut xs: Vec<f64> = cells.iter().filter_map(|x| x.as_f64()).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        if xs.len() <= MAX_GROUPS {
            // Drawn values (long decimals) are shown to four decimals, unless that
            // makes two labels equal.
            let full: Vec<String> = xs.iter().map(|x| Cell::Float(*x).label()).collect();
            let brief: Vec<String> = xs
                .iter()
                .zip(&full)
                .map(|(x, f)| if f.len() > 8 { short4(*x) } else { f.clone() })
                .collect();
            let mut uniq = brief.clone();
            uniq.dedup();
            labels = if uniq.len() == brief.len() {
                brief
            } else {
                full
            };
            for (i, x) in cells.iter().enumerate() {
                of_row[i] = x.as_f64().and_then(|v| xs.iter().position(|y| *y == v));
            }
        } else {
            let (lo, hi) = (xs[0], xs[xs.len() - 1]);
            let w = (hi - lo) / BINS as f64;
            labels = (0..BINS)
                .map(|b| {
                    format!(
                        "{}–{}",
                        short(lo + w * b as f64),
                        short(lo + w * (b + 1) as f64)
                    )
                })
                .collect();
            for (i, x) in cells.iter().enumerate() {
                of_row[i] = x.as_f64().map(|v| (((v - lo) / w) as usize).min(BINS - 1));
            }
        }
    } else {
        for (i, x) in cells.iter().enumerate() {
            if matches!(x, Cell::Null) {
                continue;
            }
            let l = x.label();
            let g = match labels.iter().position(|y| *y == l) {
                Some(g) => g,
                None => {
                    labels.push(l);
                    labels.len() - 1
                }
            };
            of_row[i] = Some(g);
        }
    }
    Groups {
        axis: c.name.clone(),
        labels,
        of_row,
    }
}

fn short4(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Success rate of each group.
pub fn rates(t: &Table, g: &Groups) -> Vec<Rate> {
    let mut out = vec![Rate { n: 0, k: 0 }; g.labels.len()];
    for (r, grp) in t.rows.iter().zip(&g.of_row) {
        if let Some(i) = grp {
            out[*i].n += 1;
            out[*i].k += usize::from(success(t, r));
        }
    }
    out
}

/// Success rate of each pair of groups: `[x][y]`.
pub fn rates2(t: &Table, gx: &Groups, gy: &Groups) -> Vec<Vec<Rate>> {
    let mut out = vec![vec![Rate { n: 0, k: 0 }; gy.labels.len()]; gx.labels.len()];
    for (i, r) in t.rows.iter().enumerate() {
        if let (Some(x), Some(y)) = (gx.of_row[i], gy.of_row[i]) {
            out[x][y].n += 1;
            out[x][y].k += usize::from(success(t, r));
        }
    }
    out
}

/// Axis columns with more than one group, in column order.
pub fn varying_axes(t: &Table) -> Vec<usize> {
    (0..t.meta.columns.len())
        .filter(|&i| t.meta.columns[i].role == Role::Axis && groups(t, i).labels.len() > 1)
        .collect()
}

/// The two axes of the heatmap: the spec's choice, else the first two varying axes.
pub fn heatmap_axes(t: &Table) -> Option<(usize, usize)> {
    if let Some([a, b]) = &t.meta.heatmap
        && let (Some(i), Some(j)) = (t.meta.column(a), t.meta.column(b))
    {
        return Some((i, j));
    }
    let v = varying_axes(t);
    (v.len() >= 2).then(|| (v[0], v[1]))
}

/// Values of numeric column `name` on successful and failed rows.
pub fn split_values(t: &Table, name: &str) -> Option<(Vec<f64>, Vec<f64>)> {
    let i = t.meta.column(name)?;
    let (mut ok, mut bad) = (Vec::new(), Vec::new());
    for r in &t.rows {
        if let Some(x) = r[i].as_f64() {
            if success(t, r) {
                ok.push(x)
            } else {
                bad.push(x)
            }
        }
    }
    Some((ok, bad))
}

/// Row indices of the worst `n` cases: errors first, then failures, then successes;
/// within each, smallest clearance first (unknown clearance after known), then longest
/// time to goal (never reaching it is longest), then case number.
pub fn worst(t: &Table, n: usize) -> Vec<usize> {
    let status = t.meta.column("status");
    let clear = t.meta.column("min_clearance_m");
    let time = t.meta.column("time_to_goal_s");
    let mut idx: Vec<usize> = (0..t.rows.len()).collect();
    let key = |i: usize| {
        let r = &t.rows[i];
        let class = if status.is_some_and(|s| r[s].as_str() == Some("error")) {
            0
        } else if !success(t, r) {
            1
        } else {
            2
        };
        let c = clear.and_then(|c| r[c].as_f64()).unwrap_or(f64::INFINITY);
        let tg = time.and_then(|c| r[c].as_f64()).unwrap_or(f64::INFINITY);
        (class, c, -tg, i)
    };
    idx.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(ka.3.cmp(&kb.3))
    });
    idx.truncate(n);
    idx
}

/// Quantile `q ∈ [0, 1]` of sorted `xs` (linear interpolation), `None` if empty.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos - pos.floor());
    let next = sorted[(i + 1).min(sorted.len() - 1)];
    Some(sorted[i] + f * (next - sorted[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_hand_values() {
        // 8 of 10 at z = 1.96: (0.4902, 0.9433) (Wilson 1927; Newcombe 1998, Table I).
        let (lo, hi) = Rate { n: 10, k: 8 }.wilson();
        assert!((lo - 0.4902).abs() < 1e-4, "{lo}");
        assert!((hi - 0.9433).abs() < 1e-4, "{hi}");
        let (lo, hi) = Rate { n: 20, k: 0 }.wilson();
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 1e-4, "{hi}");
        assert_eq!(Rate { n: 0, k: 0 }.wilson(), (0.0, 1.0));
    }

    #[test]
    fn quantiles_interpolate() {
        let xs = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&xs, 0.0), Some(1.0));
        assert_eq!(quantile(&xs, 0.5), Some(2.5));
        assert_eq!(quantile(&xs, 1.0), Some(4.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
