//! Path shortening after the lattice search: greedy string pulling, then sweeps that remove a
//! vertex whose neighbours see each other and otherwise move it towards the segment between
//! its neighbours as far as the clearance allows (tries the full move, half and a quarter).
//!
//! Every accepted change is checked exactly at the level's clearance (segments touching the
//! start or goal at their own, possibly lower, thresholds), so the path stays clear; each
//! change makes it shorter (the triangle inequality), so the sweeps terminate. Resumable
//! under a work budget like the search.

use alloc::vec::Vec;

use crate::Vec3;

use super::search::Checker;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// Greedy string pulling: `anchor` (index into the input), probing `probe`.
    Pull { anchor: usize, probe: usize },
    /// Sweep over vertex `i` of `path`.
    Sweep { i: usize },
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
        fixed_first: bool,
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
            sweeps_left: sweeps,
            fixed_first,
            stage: Stage::Pull {
                anchor: first,
                probe: first + 2,
            },
        }
    }

    /// Threshold of a segment from vertex `i` to vertex `j` of a path of `n` vertices.
    fn threshold(&self, i: usize, j: usize, n: usize) -> f64 {
        let mut t = self.clearance;
        if i == 0 || j == 0 {
            t = t.min(self.start_t);
        }
        if i + 1 == n || j + 1 == n {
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
                        self.stage = Stage::Sweep {
                            i: self.first_free(),
                        };
                        continue;
                    }
                    let t = self.threshold(anchor, probe, n);
                    let (a, b) = (self.input[anchor], self.input[probe]);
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
                    let n = self.path.len();
                    if i + 1 >= n {
                        if self.sweeps_left <= 1 {
                            return true;
                        }
                        self.sweeps_left -= 1;
                        self.stage = Stage::Sweep {
                            i: self.first_free(),
                        };
                        continue;
                    }
                    self.relax_vertex(i, ck);
                }
            }
        }
        false
    }

    fn first_free(&self) -> usize {
        if self.fixed_first { 2 } else { 1 }
    }

    /// One sweep step at vertex `i`.
    fn relax_vertex(&mut self, i: usize, ck: &mut Checker<'_>) {
        let n = self.path.len();
        let (a, v, b) = (self.path[i - 1], self.path[i], self.path[i + 1]);
        let free = f64::NEG_INFINITY;
        if ck.segment(&a, free, &b, free, self.threshold(i - 1, i + 1, n)) {
            self.path.remove(i);
            self.stage = Stage::Sweep { i };
            return;
        }
        // Closest point to v on [a, b].
        let ab = b - a;
        let len2 = ab.norm_squared();
        let s = if len2 > 0.0 {
            ((v - a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let target = a + ab * s;
        let (ta, tb) = (self.threshold(i - 1, i, n), self.threshold(i, i + 1, n));
        for frac in [1.0, 0.5, 0.25] {
            let x = v + (target - v) * frac;
            if (x - v).norm() < 1e-4 {
                break;
            }
            if ck.segment(&a, free, &x, free, ta) && ck.segment(&x, free, &b, free, tb) {
                self.path[i] = x;
                break;
            }
        }
        self.stage = Stage::Sweep { i: i + 1 };
    }

    pub(crate) fn into_path(self) -> Vec<Vec3> {
        self.path
    }
}
