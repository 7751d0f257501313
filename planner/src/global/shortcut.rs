//! Path shortening after the lattice search: greedy string pulling, then rounds of
//!
//! 1. a midpoint in every segment longer than two lattice spacings (so the path can bend
//!    around round obstacles, and a corner held back by a contact in the middle of one of its
//!    segments can move),
//! 2. sweeps that move every vertex towards the closest point of the segment between its
//!    neighbours, as far as both of its segments stay clear (bisection, to 1/16 of the move),
//! 3. a pass that removes every vertex whose neighbours see each other.
//!
//! Repeated, the vertices slide along the obstacles until the path is taut.
//!
//! Every accepted change is checked exactly at the level's clearance (segments touching the
//! start or goal at their own, possibly lower, thresholds), so the path stays clear; each
//! change makes it shorter (the triangle inequality), so the sweeps terminate. Resumable
//! under a work budget like the search.

use alloc::vec::Vec;

use crate::Vec3;

use super::search::Checker;

/// Bisection steps of a vertex move (the move is found to 1/2⁴ of its length).
const BISECTIONS: usize = 4;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// Greedy string pulling: `anchor` (index into the input), probing `probe`.
    Pull { anchor: usize, probe: usize },
    /// Sweep over vertex `i` of `path` (moves only).
    Sweep { i: usize },
    /// End of a round: removes vertex `i` when its neighbours see each other.
    Prune { i: usize },
}

/// The resumable shortener.
#[derive(Debug, Clone)]
pub(crate) struct Tightener {
    input: Vec<Vec3>,
    path: Vec<Vec3>,
    clearance: f64,
    start_t: f64,
    goal_t: f64,
    sweeps_left: u32,
    sweeps_per_round: u32,
    rounds_left: u32,
    /// Segments longer than this get a midpoint before the sweeps \[m\].
    subdivide_m: f64,
    /// Longest segment touching the start or goal that may use their own clearance \[m\].
    escape_m: f64,
    /// The first link is an escape from inside an obstacle: keep it as is.
    fixed_first: bool,
    stage: Stage,
}

impl Tightener {
    pub(crate) fn new(
        input: Vec<Vec3>,
        clearance: f64,
        start_t: f64,
        goal_t: f64,
        sweeps: u32,
        rounds: u32,
        fixed_first: bool,
        subdivide_m: f64,
        escape_m: f64,
    ) -> Self {
        let first = if fixed_first { 1 } else { 0 };
        let mut path = Vec::with_capacity(input.len());
        path.extend_from_slice(&input[..=first.min(input.len() - 1)]);
        Self {
            input,
            path,
            clearance,
            start_t,
            goal_t,
            sweeps_left: sweeps.max(1),
            sweeps_per_round: sweeps.max(1),
            rounds_left: rounds,
            subdivide_m,
            escape_m,
            fixed_first,
            stage: Stage::Pull {
                anchor: first,
                probe: first + 2,
            },
        }
    }

    /// Threshold of a segment of length `len` \[m\] from vertex `i` to vertex `j` of a path of
    /// `n` vertices (relaxed to the start's or goal's own clearance only for a short segment,
    /// as in the search).
    fn threshold(&self, i: usize, j: usize, n: usize, len: f64) -> f64 {
        let mut t = self.clearance;
        if (i == 0 || j == 0) && len <= self.escape_m {
            t = t.min(self.start_t);
        }
        if (i + 1 == n || j + 1 == n) && len <= self.escape_m {
            t = t.min(self.goal_t);
        }
        t
    }

    /// Continues; `true` when done.
    pub(crate) fn step(&mut self, budget: u32, ck: &mut Checker<'_>) -> bool {
        while ck.work < budget {
            match self.stage {
                Stage::Pull { anchor, probe } => {
                    let n = self.input.len();
                    if probe >= n {
                        if self.path.last() != self.input.last() {
                            self.path.push(self.input[n - 1]);
                        }
                        if self.rounds_left == 0 {
                            return true;
                        }
                        self.subdivide();
                        self.stage = Stage::Sweep {
                            i: self.first_free(),
                        };
                        continue;
                    }
                    let (a, b) = (self.input[anchor], self.input[probe]);
                    let t = self.threshold(anchor, probe, n, (b - a).norm());
                    if ck.segment(&a, f64::NEG_INFINITY, &b, f64::NEG_INFINITY, t) {
                        self.stage = Stage::Pull {
                            anchor,
                            probe: probe + 1,
                        };
                    } else {
                        self.path.push(self.input[probe - 1]);
                        self.stage = Stage::Pull {
                            anchor: probe - 1,
                            probe: probe + 1,
                        };
                    }
                }
                Stage::Sweep { i } => {
                    if i + 1 < self.path.len() {
                        self.relax_vertex(i, ck);
                    } else if self.sweeps_left > 1 {
                        self.sweeps_left -= 1;
                        self.stage = Stage::Sweep {
                            i: self.first_free(),
                        };
                    } else {
                        self.stage = Stage::Prune {
                            i: self.first_free(),
                        };
                    }
                }
                Stage::Prune { i } => {
                    if i + 1 < self.path.len() {
                        self.prune_vertex(i, ck);
                    } else if self.rounds_left > 1 {
                        self.rounds_left -= 1;
                        self.sweeps_left = self.sweeps_per_round;
                        self.subdivide();
                        self.stage = Stage::Sweep {
                            i: self.first_free(),
                        };
                    } else {
                        return true;
                    }
                }
            }
        }
        false
    }

    fn subdivide(&mut self) {
        let mut out = Vec::with_capacity(2 * self.path.len());
        for (k, w) in self.path.windows(2).enumerate() {
            out.push(w[0]);
            let fixed = self.fixed_first && k == 0;
            if !fixed && (w[1] - w[0]).norm() > 2.0 * self.subdivide_m {
                out.push((w[0] + w[1]) * 0.5);
            }
        }
        if let Some(last) = self.path.last() {
            out.push(*last);
        }
        self.path = out;
    }

    fn first_free(&self) -> usize {
        if self.fixed_first { 2 } else { 1 }
    }

    /// Removes vertex `i` if its neighbours see each other.
    fn prune_vertex(&mut self, i: usize, ck: &mut Checker<'_>) {
        let n = self.path.len();
        let (a, b) = (self.path[i - 1], self.path[i + 1]);
        let free = f64::NEG_INFINITY;
        if ck.segment(
            &a,
            free,
            &b,
            free,
            self.threshold(i - 1, i + 1, n, (b - a).norm()),
        ) {
            self.path.remove(i);
            self.stage = Stage::Prune { i };
        } else {
            self.stage = Stage::Prune { i: i + 1 };
        }
    }

    /// One sweep step at vertex `i`.
    fn relax_vertex(&mut self, i: usize, ck: &mut Checker<'_>) {
        let n = self.path.len();
        let (a, v, b) = (self.path[i - 1], self.path[i], self.path[i + 1]);
        let free = f64::NEG_INFINITY;
        // Closest point to v on [a, b].
        let ab = b - a;
        let len2 = ab.norm_squared();
        let s = if len2 > 0.0 {
            ((v - a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let target = a + ab * s;
        // The largest clear fraction of the move towards the chord, by bisection.
        let (mut lo, mut hi) = (0.0, 1.0);
        let try_at = |this: &Self, ck: &mut Checker<'_>, f: f64| {
            let x = v + (target - v) * f;
            let ta = this.threshold(i - 1, i, n, (x - a).norm());
            let tb = this.threshold(i, i + 1, n, (b - x).norm());
            ck.segment(&a, free, &x, free, ta) && ck.segment(&x, free, &b, free, tb)
        };
        if (target - v).norm() > 1e-3 {
            if try_at(self, ck, 1.0) {
                lo = 1.0;
            } else {
                for _ in 0..BISECTIONS {
                    let mid = 0.5 * (lo + hi);
                    if try_at(self, ck, mid) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
            }
        }
        if lo > 0.0 {
            self.path[i] = v + (target - v) * lo;
        }
        self.stage = Stage::Sweep { i: i + 1 };
    }

    pub(crate) fn into_path(self) -> Vec<Vec3> {
        self.path
    }
}
