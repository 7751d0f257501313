//! The seafloor `z_max(x, y)` of the configuration space, Eq. (3), used by the seafloor
//! potential Eq. (16)–(17) and the radius rule Eq. (19).
//!
//! It is kept apart from the obstacles on purpose: the paper treats the seafloor as a bound of
//! `C_space`, with its own potential, not as an obstacle. (A seafloor mesh can *also* be added
//! as a heightfield obstacle, see [`crate::Obstacle::heightfield`].)

use alloc::vec::Vec;

use thiserror::Error;

use crate::Vec3;

/// A regular grid of seafloor depths, bilinearly interpolated.
///
/// **The grid convention of the whole planner** (also of [`crate::Obstacle::heightfield`]):
/// node `(i, j)` — index `i` along world `x` (north, `nx` nodes), index `j` along world `y`
/// (east, `ny` nodes) — is at `(x0 + i·dx, y0 + j·dy)` with depth `depths[j·nx + i]`
/// \[m, positive down\]: the depths are row-major with one row per `y`, `x` varying fastest.
/// Outside the grid the nearest edge value is used (the grid is clamped).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HeightGrid {
    x0: f64,
    y0: f64,
    dx: f64,
    dy: f64,
    nx: usize,
    ny: usize,
    depths: Vec<f64>,
}

/// Why a [`HeightGrid`] could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SeafloorError {
    /// Fewer than 2×2 nodes, or `depths.len() != nx·ny`.
    #[error("height grid needs at least 2x2 nodes and nx*ny depths (nx={nx}, ny={ny}, len={len})")]
    BadShape {
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
        /// Number of depths given.
        len: usize,
    },
    /// A spacing that is not finite and positive, or an origin that is not finite.
    #[error("height grid origin must be finite and spacing finite and positive")]
    BadSpacing,
    /// A depth that is not finite.
    #[error("height grid depth at index {index} is not finite")]
    NotFinite {
        /// Index into `depths` (`j·nx + i`).
        index: usize,
    },
    /// Rows of different lengths ([`HeightGrid::from_rows`]).
    #[error("row {row} has {len} depths, the first has {expected}")]
    Ragged {
        /// The first row whose length differs from the first row's.
        row: usize,
        /// Its length.
        len: usize,
        /// The first row's length.
        expected: usize,
    },
}

impl HeightGrid {
    /// A grid with origin `(x0, y0)` \[m\], spacing `(dx, dy)` \[m\], `nx × ny` nodes and
    /// row-major depths (`depths[j·nx + i]`) \[m\].
    pub fn new(
        origin: (f64, f64),
        spacing: (f64, f64),
        nx: usize,
        ny: usize,
        depths: Vec<f64>,
    ) -> Result<Self, SeafloorError> {
        if nx < 2 || ny < 2 || nx.checked_mul(ny) != Some(depths.len()) {
            return Err(SeafloorError::BadShape {
                nx,
                ny,
                len: depths.len(),
            });
        }
        let (x0, y0) = origin;
        let (dx, dy) = spacing;
        if !(x0.is_finite() && y0.is_finite() && dx.is_finite() && dy.is_finite())
            || dx <= 0.0
            || dy <= 0.0
        {
            return Err(SeafloorError::BadSpacing);
        }
        if let Some(index) = depths.iter().position(|d| !d.is_finite()) {
            return Err(SeafloorError::NotFinite { index });
        }
        Ok(Self {
            x0,
            y0,
            dx,
            dy,
            nx,
            ny,
            depths,
        })
    }

    /// A grid from rows along `x`: `rows[i][j]` is the depth \[m\] at
    /// `(x0 + i·dx, y0 + j·dy)` (a world file's `depths_m`, one row per `x`), transposed into
    /// the planner's convention. The one validation of a grid: every check of
    /// [`HeightGrid::new`], and rows of one length ([`SeafloorError::Ragged`]).
    pub fn from_rows(
        origin: (f64, f64),
        spacing: (f64, f64),
        rows: &[Vec<f64>],
    ) -> Result<Self, SeafloorError> {
        let nx = rows.len();
        let ny = rows.first().map_or(0, Vec::len);
        if let Some((row, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != ny) {
            return Err(SeafloorError::Ragged {
                row,
                len: r.len(),
                expected: ny,
            });
        }
        let mut depths = alloc::vec![0.0; nx * ny];
        for (i, row) in rows.iter().enumerate() {
            for (j, d) in row.iter().enumerate() {
                depths[j * nx + i] = *d;
            }
        }
        Self::new(origin, spacing, nx, ny, depths)
    }

    /// Nodes along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Position of node (0, 0) \[m\].
    pub fn origin(&self) -> (f64, f64) {
        (self.x0, self.y0)
    }

    /// Node spacing along x and y \[m\].
    pub fn spacing(&self) -> (f64, f64) {
        (self.dx, self.dy)
    }

    /// Row-major depths (`depths[j·nx + i]`) \[m\].
    pub fn depths(&self) -> &[f64] {
        &self.depths
    }

    /// Bilinear depth at `(x, y)` \[m\], clamped to the grid.
    pub fn depth_at(&self, x: f64, y: f64) -> f64 {
        let locate = |v: f64, v0: f64, d: f64, n: usize| -> (usize, f64) {
            let t = ((v - v0) / d).clamp(0.0, (n - 1) as f64);
            let t = if t.is_nan() { 0.0 } else { t };
            let i = (t as usize).min(n - 2);
            (i, t - i as f64)
        };
        let (i, fx) = locate(x, self.x0, self.dx, self.nx);
        let (j, fy) = locate(y, self.y0, self.dy, self.ny);
        let d = |i: usize, j: usize| self.depths[j * self.nx + i];
        let a = d(i, j) * (1.0 - fx) + d(i + 1, j) * fx;
        let b = d(i, j + 1) * (1.0 - fx) + d(i + 1, j + 1) * fx;
        a * (1.0 - fy) + b * fy
    }
}

impl HeightGrid {
    /// Exact minimum of the vertical clearance `depth_at(x, y) − z` along the segment `a`–`b`
    /// \[m\] (negative where the segment is below the floor).
    ///
    /// The segment is cut where it crosses a grid line (and the grid's edges, beyond which the
    /// clamped depth is constant along that axis). On each piece both fractional cell
    /// coordinates are affine in the segment parameter, so the bilinear depth, and with it the
    /// clearance, is a quadratic in it: fitted through the piece's ends and midpoint and
    /// minimised in closed form. Work is linear in the number of cells crossed.
    pub fn min_clearance_on_segment(&self, a: &Vec3, b: &Vec3) -> f64 {
        let clearance = |t: f64| {
            let p = a + (b - a) * t;
            self.depth_at(p.x, p.y) - p.z
        };
        let mut best = clearance(0.0).min(clearance(1.0));
        let xs = Crossings::new(a.x, b.x, self.x0, self.dx, self.nx);
        let ys = Crossings::new(a.y, b.y, self.y0, self.dy, self.ny);
        let (mut xs, mut ys) = (xs.peekable(), ys.peekable());
        let mut t0 = 0.0;
        let mut c0 = clearance(0.0);
        loop {
            let next = match (xs.peek(), ys.peek()) {
                (Some(&tx), Some(&ty)) if tx <= ty => xs.next(),
                (Some(_), Some(_)) => ys.next(),
                (Some(_), None) => xs.next(),
                (None, Some(_)) => ys.next(),
                (None, None) => None,
            };
            let t1 = next.unwrap_or(1.0);
            if t1 > t0 {
                let c1 = clearance(t1);
                let cm = clearance(0.5 * (t0 + t1));
                // c(s) = A s² + B s + c0 on s ∈ [0, 1].
                let a2 = 2.0 * c1 - 4.0 * cm + 2.0 * c0;
                let b1 = c1 - c0 - a2;
                best = best.min(c1);
                if a2 > 0.0 {
                    let s = -b1 / (2.0 * a2);
                    if s > 0.0 && s < 1.0 {
                        best = best.min(a2 * s * s + b1 * s + c0);
                    }
                }
                t0 = t1;
                c0 = c1;
            }
            if next.is_none() {
                break;
            }
        }
        best
    }
}

/// Segment parameters `t ∈ (0, 1)`, increasing, where a coordinate going from `from` to `to`
/// crosses the grid lines `origin + k·spacing`, `k = 0 … n − 1`.
struct Crossings {
    from: f64,
    delta: f64,
    origin: f64,
    spacing: f64,
    k: i64,
    end: i64,
    step: i64,
}

impl Crossings {
    fn new(from: f64, to: f64, origin: f64, spacing: f64, n: usize) -> Self {
        let delta = to - from;
        let (lo, hi) = (from.min(to), from.max(to));
        let k_lo = libm::ceil((lo - origin) / spacing).max(0.0);
        let k_hi = libm::floor((hi - origin) / spacing).min((n - 1) as f64);
        let (k, end, step) =
            if !(delta != 0.0 && k_lo.is_finite() && k_hi.is_finite()) || k_lo > k_hi {
                (0, 0, 1) // no crossing
            } else if delta > 0.0 {
                (k_lo as i64, k_hi as i64 + 1, 1)
            } else {
                (k_hi as i64, k_lo as i64 - 1, -1)
            };
        Self {
            from,
            delta,
            origin,
            spacing,
            k,
            end,
            step,
        }
    }
}

impl Iterator for Crossings {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        while self.k != self.end {
            let t = (self.origin + self.k as f64 * self.spacing - self.from) / self.delta;
            self.k += self.step;
            if t > 0.0 && t < 1.0 {
                return Some(t);
            }
        }
        None
    }
}

/// The seafloor bound `z_max(x, y)` of Eq. (3).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Seafloor {
    /// No seafloor (deep water): no seafloor force, no seafloor term in Eq. (19).
    #[default]
    None,
    /// A flat seafloor at `depth` \[m\].
    Flat {
        /// Depth of the seafloor \[m, positive down\].
        depth: f64,
    },
    /// A gridded, bilinearly interpolated seafloor.
    Heightfield(HeightGrid),
}

impl Seafloor {
    /// `z_max(x, y)` \[m\], or `None` when there is no seafloor (or a non-finite flat depth).
    pub fn z_max(&self, x: f64, y: f64) -> Option<f64> {
        match self {
            Seafloor::None => None,
            Seafloor::Flat { depth } => depth.is_finite().then_some(*depth),
            Seafloor::Heightfield(grid) => Some(grid.depth_at(x, y)),
        }
    }

    /// Exact minimum vertical clearance `z_max(x, y) − z` along the segment `a`–`b` \[m\]
    /// (negative below the floor), or `None` without a seafloor. A flat floor's clearance is
    /// linear along the segment (its minimum is at an end); a grid's is piecewise quadratic,
    /// see [`HeightGrid::min_clearance_on_segment`].
    pub fn min_clearance_on_segment(&self, a: &Vec3, b: &Vec3) -> Option<f64> {
        match self {
            Seafloor::None => None,
            Seafloor::Flat { depth } => depth.is_finite().then(|| (depth - a.z).min(depth - b.z)),
            Seafloor::Heightfield(grid) => Some(grid.min_clearance_on_segment(a, b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn bilinear_by_hand() {
        // 2x2 grid: depths 10 at (0,0), 20 at (2,0), 30 at (0,4), 40 at (2,4).
        let g =
            HeightGrid::new((0.0, 0.0), (2.0, 4.0), 2, 2, vec![10.0, 20.0, 30.0, 40.0]).unwrap();
        assert_eq!(g.depth_at(0.0, 0.0), 10.0);
        assert_eq!(g.depth_at(2.0, 4.0), 40.0);
        // (1, 1): fx = 0.5, fy = 0.25 → a = 15, b = 35 → 15·0.75 + 35·0.25 = 20
        assert!((g.depth_at(1.0, 1.0) - 20.0).abs() < 1e-12);
        // clamped outside
        assert_eq!(g.depth_at(-5.0, -5.0), 10.0);
        assert_eq!(g.depth_at(50.0, 50.0), 40.0);
        assert!(g.depth_at(f64::NAN, 0.0).is_finite());
    }

    #[test]
    fn segment_clearance_is_exact_against_sampling() {
        // A 4 × 3 grid with a ridge; segments inside, across and beyond the grid.
        let depths = vec![
            20.0, 12.0, 18.0, 25.0, //
            22.0, 8.0, 15.0, 24.0, //
            21.0, 14.0, 9.0, 23.0,
        ];
        let g = HeightGrid::new((-3.0, 2.0), (2.0, 3.0), 4, 3, depths).unwrap();
        let segments = [
            (Vec3::new(-3.0, 2.0, 10.0), Vec3::new(3.0, 8.0, 10.0)),
            (Vec3::new(-10.0, 5.0, 5.0), Vec3::new(10.0, 4.0, 14.0)),
            (Vec3::new(-1.2, 9.0, 7.0), Vec3::new(-0.4, -4.0, 9.5)),
            (Vec3::new(0.5, 4.0, 2.0), Vec3::new(0.5, 4.0, 2.0)),
            (Vec3::new(1.0, 3.5, 0.0), Vec3::new(1.0, 7.5, 0.0)),
        ];
        for (a, b) in segments {
            let exact = g.min_clearance_on_segment(&a, &b);
            let mut sampled = f64::INFINITY;
            for k in 0..=200_000 {
                let p = a + (b - a) * (k as f64 / 200_000.0);
                sampled = sampled.min(g.depth_at(p.x, p.y) - p.z);
            }
            assert!(exact <= sampled + 1e-12, "{exact} > sampled {sampled}");
            // Sampling every 0.1 mm finds the minimum to its slope × 0.1 mm.
            assert!(sampled - exact < 1e-3, "{exact} vs sampled {sampled}");
        }
        // Flat: the deeper end.
        let f = Seafloor::Flat { depth: 30.0 };
        let c = f.min_clearance_on_segment(&Vec3::new(0.0, 0.0, 4.0), &Vec3::new(5.0, 0.0, 26.0));
        assert_eq!(c, Some(4.0));
        assert_eq!(
            Seafloor::None.min_clearance_on_segment(&Vec3::zeros(), &Vec3::x()),
            None
        );
    }

    #[test]
    fn rejects_bad_grids() {
        assert!(HeightGrid::new((0.0, 0.0), (1.0, 1.0), 1, 2, vec![1.0, 2.0]).is_err());
        // Rows along x, transposed; ragged rows and the checks of `new`.
        let g = HeightGrid::from_rows(
            (1.0, 2.0),
            (2.0, 5.0),
            &[vec![3.0, 4.0, 5.0], vec![6.0, 7.0, 8.0]],
        )
        .unwrap();
        assert_eq!(g.dims(), (2, 3));
        assert_eq!(g.depths(), &[3.0, 6.0, 4.0, 7.0, 5.0, 8.0]);
        assert_eq!(g.depth_at(3.0, 7.0), 7.0);
        assert_eq!(
            HeightGrid::from_rows((0.0, 0.0), (1.0, 1.0), &[vec![1.0, 2.0], vec![1.0]]),
            Err(SeafloorError::Ragged {
                row: 1,
                len: 1,
                expected: 2
            })
        );
        assert_eq!(
            HeightGrid::from_rows((0.0, 0.0), (1.0, -1.0), &[vec![1.0; 2], vec![1.0; 2]]),
            Err(SeafloorError::BadSpacing)
        );
        assert!(matches!(
            HeightGrid::from_rows((0.0, 0.0), (1.0, 1.0), &[vec![1.0; 2]]),
            Err(SeafloorError::BadShape { .. })
        ));
        assert_eq!(
            HeightGrid::from_rows((0.0, 0.0), (1.0, 1.0), &[vec![1.0; 2], vec![1.0, f64::NAN]]),
            Err(SeafloorError::NotFinite { index: 3 })
        );
        assert!(HeightGrid::new((0.0, 0.0), (0.0, 1.0), 2, 2, vec![1.0; 4]).is_err());
        assert!(
            HeightGrid::new((0.0, 0.0), (1.0, 1.0), 2, 2, vec![1.0, f64::NAN, 1.0, 1.0]).is_err()
        );
        assert_eq!(Seafloor::Flat { depth: 30.0 }.z_max(1.0, 2.0), Some(30.0));
        assert_eq!(Seafloor::None.z_max(1.0, 2.0), None);
    }
}
