//! Parameters of the global fallback planner.

use crate::params::ParamsError;
use crate::progress::ProgressParams;

/// Parameters of the global fallback (the search, the cold start and when to run them).
///
/// A search runs through a fixed sequence of *levels*, each a complete search of the region at
/// one required clearance and one lattice spacing (see [`FallbackParams::levels`]): the
/// paper's `d_safe` first, then `d_safe / 2`, then [`FallbackParams::min_clearance_m`] at
/// [`FallbackParams::resolution_m`] and at half that spacing, down to
/// [`FallbackParams::fine_resolution_m`]. The first level that finds a path wins.
///
/// The defaults were chosen on the cold-start benchmark (`benches/cold_start.rs`, 20 worlds of
/// 15 spheres): a 2 m lattice with weight 1.1 and two tightening rounds give paths within
/// 2.3 % of a 10 s RRT* run in every world at about a third of the work of weight 1.0 (see
/// BENCHMARKS.md).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FallbackParams {
    /// Run the global fallback when the band is stuck (the world file's
    /// `[planner] fallback`). `false` keeps the paper's band alone: the stuck detector still
    /// reports, nothing searches or reseeds. Default: `true`.
    pub enabled: bool,
    /// Lattice spacing of the first levels \[m\]. > 0. Default: 2 m.
    pub resolution_m: f64,
    /// Lattice spacing of the last level \[m\]: the minimum-clearance level is repeated at
    /// half the spacing down to this (at most four halvings). In `(0, resolution_m]`.
    /// Default: 0.5 m.
    pub fine_resolution_m: f64,
    /// Smallest clearance a global path may keep to obstacles, the surface and the seafloor
    /// \[m\] (configuration space, Eq. 4: obstacles already include the vehicle). > 0.
    /// Default: 0.1 m.
    pub min_clearance_m: f64,
    /// The search region is the bounding box of start and goal grown by this much \[m\]
    /// (clipped to the surface, and to the seafloor where there is one). > 0. Default: 20 m.
    pub search_margin_m: f64,
    /// Weight `w ≥ 1` of the heuristic in `f = g + w·h` (weighted A*: paths at most `w` times
    /// the lattice optimum, far fewer expansions; the tightening afterwards recovers most of
    /// the difference). Default: 1.1.
    pub heuristic_weight: f64,
    /// Lattice nodes one level may create before it gives up (bounds memory: about 100 bytes
    /// per node, plus 2 KiB per touched 8³ block of cells and a directory of 4 bytes per block
    /// of the region, at most 16 MiB; a region needing more is skipped). ≥ 1000.
    /// Default: 200 000.
    pub max_nodes: usize,
    /// Work per GNC step in [`crate::global::Fallback::step`]: node expansions plus exact
    /// geometric queries (points and segments). ≥ 1. Default: 2 000 (≈ 0.3–0.6 ms on the
    /// benchmark machine; see BENCHMARKS.md).
    pub work_per_step: u32,
    /// Work allowed for one leg of a cold start ([`crate::global::cold_start()`]) before that leg
    /// falls back to the straight line. ≥ 1. Default: 20 000.
    pub cold_start_work: u32,
    /// Rounds of path tightening after a search (each: subdivide long segments, sweep, prune;
    /// see [`crate::global::GlobalSearch`]); 0 keeps the string-pulled lattice path.
    /// Default: 2.
    pub tighten_rounds: u32,
    /// Sweeps per tightening round (each moves every vertex towards the segment between its
    /// neighbours as far as the clearance allows). ≥ 1. Default: 2.
    pub tighten_sweeps: u32,
    /// After a search that found nothing, wait this long before searching again \[s\]. ≥ 0.
    /// Default: 10 s.
    pub retry_s: f64,
    /// A band blocked again within this time after a reseed for the same waypoint is held on
    /// the global path until the vehicle is past it (see [`crate::global::fallback`]) \[s\]. ≥ 0;
    /// 0 never holds. Default: 3 s (the stuck detector's `blocked_s`).
    pub relapse_s: f64,
    /// When the band counts as stuck.
    pub progress: ProgressParams,
}

impl Default for FallbackParams {
    fn default() -> Self {
        Self {
            enabled: true,
            resolution_m: 2.0,
            fine_resolution_m: 0.5,
            min_clearance_m: 0.1,
            search_margin_m: 20.0,
            heuristic_weight: 1.1,
            max_nodes: 200_000,
            work_per_step: 2_000,
            cold_start_work: 20_000,
            tighten_rounds: 2,
            tighten_sweeps: 2,
            retry_s: 10.0,
            relapse_s: 3.0,
            progress: ProgressParams::default(),
        }
    }
}

/// One level of a search: a required clearance and a lattice spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// Clearance every point of the path keeps to obstacles, surface and seafloor \[m\]
    /// (relaxed only next to a start or goal that has less).
    pub clearance_m: f64,
    /// Lattice spacing \[m\].
    pub resolution_m: f64,
}

impl FallbackParams {
    /// Checks that every value is finite and in range.
    pub fn validate(&self) -> Result<(), ParamsError> {
        for (field, value) in [
            ("resolution_m", self.resolution_m),
            ("fine_resolution_m", self.fine_resolution_m),
            ("min_clearance_m", self.min_clearance_m),
            ("search_margin_m", self.search_margin_m),
            ("heuristic_weight", self.heuristic_weight),
            ("retry_s", self.retry_s),
            ("relapse_s", self.relapse_s),
        ] {
            if !value.is_finite() {
                return Err(ParamsError::NotFinite { field, value });
            }
            if value < 0.0 {
                return Err(ParamsError::Negative { field, value });
            }
        }
        for (field, value) in [
            ("resolution_m", self.resolution_m),
            ("fine_resolution_m", self.fine_resolution_m),
            ("min_clearance_m", self.min_clearance_m),
            ("search_margin_m", self.search_margin_m),
        ] {
            if value <= 0.0 {
                return Err(ParamsError::NotPositive { field, value });
            }
        }
        if self.fine_resolution_m > self.resolution_m {
            return Err(ParamsError::Inconsistent(
                "fine_resolution_m must not exceed resolution_m",
            ));
        }
        if self.heuristic_weight < 1.0 {
            return Err(ParamsError::Inconsistent(
                "heuristic_weight must be at least 1",
            ));
        }
        if self.max_nodes < 1000 {
            return Err(ParamsError::Inconsistent("max_nodes must be at least 1000"));
        }
        if self.tighten_sweeps == 0 {
            return Err(ParamsError::Inconsistent(
                "tighten_sweeps must be at least 1",
            ));
        }
        if self.work_per_step == 0 || self.cold_start_work == 0 {
            return Err(ParamsError::Inconsistent(
                "work_per_step and cold_start_work must be at least 1",
            ));
        }
        self.progress.validate()
    }

    /// The levels of a search with the band's `d_safe` \[m\], in order: `(d_safe, resolution)`,
    /// `(d_safe/2, resolution)`, then `min_clearance` at `resolution`, `resolution/2`, … down to
    /// `fine_resolution` (at most four halvings; the last level is exactly `fine_resolution`).
    /// The `d_safe` levels are dropped when their clearance is not above `min_clearance`, so
    /// with `d_safe ≤ min_clearance_m` only the minimum-clearance levels remain.
    pub fn levels(&self, d_safe: f64) -> impl Iterator<Item = Level> + '_ {
        let min = self.min_clearance_m;
        let d = if d_safe.is_finite() { d_safe } else { 0.0 };
        let safe = [d, 0.5 * d]
            .into_iter()
            .filter(move |c| *c > min)
            .map(move |c| Level {
                clearance_m: c,
                resolution_m: self.resolution_m,
            });
        let mut h = self.resolution_m;
        let mut fine = alloc::vec::Vec::with_capacity(5);
        for _ in 0..5 {
            fine.push(Level {
                clearance_m: min,
                resolution_m: h,
            });
            if h <= self.fine_resolution_m {
                break;
            }
            h = (0.5 * h).max(self.fine_resolution_m);
        }
        safe.chain(fine)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

    #[test]
    fn defaults_are_documented() {
        let p = FallbackParams::default();
        assert!(p.enabled);
        assert_eq!(p.resolution_m, 2.0);
        assert_eq!(p.fine_resolution_m, 0.5);
        assert_eq!(p.min_clearance_m, 0.1);
        assert_eq!(p.search_margin_m, 20.0);
        assert_eq!(p.heuristic_weight, 1.1);
        assert_eq!(p.max_nodes, 200_000);
        assert_eq!(p.work_per_step, 2_000);
        assert_eq!(p.cold_start_work, 20_000);
        assert_eq!(p.tighten_rounds, 2);
        assert_eq!(p.tighten_sweeps, 2);
        assert_eq!(p.retry_s, 10.0);
        assert_eq!(p.relapse_s, 3.0);
        assert_eq!(p.progress, ProgressParams::default());
        assert!(p.validate().is_ok());
    }

    #[test]
    fn levels_by_hand() {
        let p = FallbackParams::default();
        let l: Vec<_> = p
            .levels(1.5)
            .map(|l| (l.clearance_m, l.resolution_m))
            .collect();
        assert_eq!(
            l,
            [(1.5, 2.0), (0.75, 2.0), (0.1, 2.0), (0.1, 1.0), (0.1, 0.5)]
        );
        // Table 1a's d_safe = 0.05 < min_clearance: only the minimum levels.
        let l: Vec<_> = p
            .levels(0.05)
            .map(|l| (l.clearance_m, l.resolution_m))
            .collect();
        assert_eq!(l, [(0.1, 2.0), (0.1, 1.0), (0.1, 0.5)]);
        let same = FallbackParams {
            fine_resolution_m: 2.0,
            ..p.clone()
        };
        assert_eq!(same.levels(0.3).count(), 3);
        // not a power of two: the last level is the fine resolution itself
        let odd = FallbackParams {
            fine_resolution_m: 0.7,
            ..p
        };
        let l: Vec<_> = odd.levels(0.0).map(|l| l.resolution_m).collect();
        assert_eq!(l, [2.0, 1.0, 0.7]);
    }

    #[test]
    fn validate_rejects_bad_values() {
        let ok = FallbackParams::default();
        for bad in [
            FallbackParams {
                resolution_m: 0.0,
                ..ok.clone()
            },
            FallbackParams {
                fine_resolution_m: 3.0,
                ..ok.clone()
            },
            FallbackParams {
                tighten_sweeps: 0,
                ..ok.clone()
            },
            FallbackParams {
                heuristic_weight: 0.5,
                ..ok.clone()
            },
            FallbackParams {
                min_clearance_m: f64::NAN,
                ..ok.clone()
            },
            FallbackParams {
                max_nodes: 10,
                ..ok.clone()
            },
            FallbackParams {
                work_per_step: 0,
                ..ok.clone()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
