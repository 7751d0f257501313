//! The global search: weighted Lazy Theta* on a sparse, lazily built 3D lattice with exact
//! clearance checks, resumable under a work budget.
//!
//! # Algorithm
//! Lazy Theta* (Nash, Koenig and Tovey, AAAI 2010, doi:10.1609/aaai.v24i1.7566) is A* on the
//! 18-connected lattice (faces and edges of a node's cube) where a node may take its parent's parent as its own parent when the
//! two see each other, so paths are not bound to lattice directions ("any-angle"). The *lazy*
//! variant assumes that line of sight when it generates a node and checks it once, when the
//! node is expanded; if the check fails the node takes the best expanded neighbour whose
//! lattice edge is clear. Here every parent link is checked exactly (segment–shape
//! distances, [`super::clearance`]), so every returned path is clear by construction.
//!
//! * **Lattice**: spacing `h`, origin at the start; a node is valid when its obstacle
//!   clearance, its depth (surface, `z = 0`) and its seafloor clearance are all ≥ the level's
//!   clearance `c`. Nodes are created only when generated (blocks of 8³ cells allocated on
//!   first use), inside the search
//!   region (the start–goal box grown by `search_margin_m`).
//! * **Lazy clearance**: obstacle distances are 1-Lipschitz, so a node expanded with exact
//!   clearance `d` certifies its neighbours at distance `δ` with `d − δ ≥ c` without a query,
//!   and a segment whose end clearances cover it ([`super::clearance::segment_certified`])
//!   needs no query either. In open water the search queries the geometry about once per
//!   expansion.
//! * **Start and goal** keep their own clearance when it is below `c` (a vehicle pressed
//!   against a wall must still be able to leave it): a link touching them that is at most two
//!   lattice diagonals long (`2√3 h`) needs only `min(c, clearance)`; longer links need `c`.
//!   A start *inside* an obstacle connects unchecked to valid nodes within two diagonals (its
//!   way out); a goal inside an obstacle has no path.
//! * **Weighted**: `f = g + w·h` with `w = heuristic_weight` (1.5): the first path is at most
//!   `w` times the lattice optimum, for far fewer expansions; the shortcut pass
//!   (string pulling, then vertex tightening) recovers most of the difference.
//! * **Levels** ([`FallbackParams::levels`]): `d_safe`, `d_safe/2`, then the minimum
//!   clearance at the coarse and the fine spacing. Each level is complete on its lattice:
//!   every node reachable from the start through clear lattice edges is eventually expanded
//!   (a node whose parent check fails and which has no clear expanded neighbour is put back
//!   unseen, so a later expansion can reach it). The first level with a path wins.
//! * **Resumable**: [`GlobalSearch::step`] does at most `budget` units of work — node
//!   expansions plus exact geometric queries (obstacle point distances and segment checks) —
//!   and returns; the next call continues. One expansion may overrun the budget by its own
//!   queries (at most 40). Work is counted, not timed, so the result is deterministic.
//!
//! The geometry is passed to every step: it may change between steps (moving obstacles); the
//! path is checked against the geometry of the step that finished it.

use alloc::collections::BinaryHeap;
use alloc::vec::Vec;
use core::cmp::Ordering;

use crate::Vec3;
use crate::numerics::is_finite_vec;
use crate::obstacle::ObstacleSet;
use crate::seafloor::Seafloor;

use super::clearance::{
    LocalObstacles, RegionObstacles, boundary_clearance, obstacle_clearance,
    segment_boundaries_clear, segment_certified, segment_obstacles_clear,
};
use super::lattice::{BlockGrid, COORD_LIMIT, NEIGHBOURS};
use super::params::{FallbackParams, Level};
use super::shortcut::Tightener;

/// Why a search found no path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NoPathReason {
    /// The start or the goal is not finite.
    InvalidInput,
    /// The goal is inside an obstacle, above the surface or below the seafloor.
    GoalInObstacle,
    /// Every level was searched to exhaustion (or to its node limit) without reaching the goal.
    Exhausted,
}

/// Where a search is.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SearchStatus {
    /// Still working: at level `level` (0-based) of `levels`.
    Searching {
        /// Current level (index into [`FallbackParams::levels`]).
        level: usize,
        /// Clearance of the current level \[m\].
        clearance_m: f64,
        /// Lattice spacing of the current level \[m\].
        resolution_m: f64,
        /// Lattice nodes created at this level.
        nodes: usize,
    },
    /// Found a path, tightening it.
    Tightening {
        /// Clearance the path keeps \[m\].
        clearance_m: f64,
    },
    /// Done: [`GlobalSearch::path`] holds the path.
    Found {
        /// Clearance every segment keeps (except next to a start or goal with less) \[m\].
        clearance_m: f64,
        /// Length of the path \[m\].
        length_m: f64,
    },
    /// Done without a path.
    NoPath(NoPathReason),
}

impl SearchStatus {
    /// `true` for `Found` and `NoPath`.
    pub fn is_done(&self) -> bool {
        matches!(self, SearchStatus::Found { .. } | SearchStatus::NoPath(_))
    }
}

/// Counts of what a search did (for reports and benchmarks).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SearchStats {
    /// Node expansions.
    pub expansions: u64,
    /// Exact obstacle clearance queries of points.
    pub point_queries: u64,
    /// Exact segment checks.
    pub segment_queries: u64,
    /// Segment checks settled by the clearance certificate without a query.
    pub certified_segments: u64,
}

/// The geometry and the work meter of one step.
pub(crate) struct Checker<'a> {
    pub obstacles: &'a ObstacleSet,
    pub seafloor: &'a Seafloor,
    /// Work done in this step (expansions + exact queries).
    pub work: u32,
    pub stats: SearchStats,
    /// The region's obstacles when they are few (see [`RegionObstacles`]).
    pub region: RegionObstacles,
}

impl Checker<'_> {
    /// Exact obstacle clearance of `p`, capped (one unit of work).
    pub fn obstacle(&mut self, p: &Vec3, cap: f64) -> f64 {
        self.work += 1;
        self.stats.point_queries += 1;
        if self.region.is_active() {
            self.region.clearance(self.obstacles, p, cap)
        } else {
            obstacle_clearance(self.obstacles, p, cap)
        }
    }

    /// Gathers the obstacles within `radius` of `center` (part of an expansion's unit).
    pub fn gather(&mut self, local: &mut LocalObstacles, center: &Vec3, radius: f64) {
        if self.region.is_active() {
            self.region.gather(local, center, radius);
        } else {
            local.gather(self.obstacles, center, radius);
        }
    }

    /// Exact obstacle clearance of `p` against gathered obstacles (one unit of work).
    pub fn local(&mut self, local: &LocalObstacles, p: &Vec3) -> f64 {
        self.work += 1;
        self.stats.point_queries += 1;
        local.clearance(self.obstacles, p)
    }

    /// Counts an expansion (one unit of work).
    pub fn expansion(&mut self) {
        self.work += 1;
        self.stats.expansions += 1;
    }

    /// `true` when `[a, b]` keeps `t` from everything. `lb_a`, `lb_b`: lower bounds of the
    /// ends' obstacle clearances (`-∞` when unknown). One unit of work unless certified.
    pub fn segment(&mut self, a: &Vec3, lb_a: f64, b: &Vec3, lb_b: f64, t: f64) -> bool {
        if !segment_boundaries_clear(self.seafloor, a, b, t) {
            return false;
        }
        if segment_certified(lb_a, lb_b, (b - a).norm(), t) {
            self.stats.certified_segments += 1;
            return true;
        }
        self.work += 1;
        self.stats.segment_queries += 1;
        if self.region.is_active() {
            self.region.segment_clear(self.obstacles, a, b, t)
        } else {
            segment_obstacles_clear(self.obstacles, a, b, t)
        }
    }
}

/// Longest link that may use a start's or goal's own (lower) clearance: two lattice
/// diagonals, `2√3 h` \[m\].
pub(crate) fn escape_m(resolution_m: f64) -> f64 {
    2.0 * 1.732_050_807_568_877_2 * resolution_m
}

const ROOT: u32 = 0;
const GOAL: u32 = 1;
const NONE: u32 = u32::MAX;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Unseen,
    Open,
    Closed,
    Invalid,
}

#[derive(Debug, Clone)]
struct Node {
    ijk: [i32; 3],
    pos: Vec3,
    g: f64,
    parent: u32,
    /// Lower bound of the obstacle clearance \[m\]; exact when `exact`.
    lb: f64,
    exact: bool,
    state: State,
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    f: f64,
    g: f64,
    seq: u64,
    idx: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    /// Max-heap order: smallest `f` first, then largest `g`, then oldest.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(self.g.total_cmp(&other.g))
            .then(other.seq.cmp(&self.seq))
    }
}

/// One level's lattice search.
#[derive(Debug, Clone)]
struct LevelSearch {
    level: Level,
    /// Radius of the obstacles gathered around an expanded node \[m\] (`c + 2h`).
    gather_m: f64,
    local: LocalObstacles,
    lo: [i32; 3],
    hi: [i32; 3],
    nodes: Vec<Node>,
    map: BlockGrid,
    open: BinaryHeap<Entry>,
    seq: u64,
    /// Clearance thresholds of segments touching the start / the goal \[m\].
    root_t: f64,
    goal_t: f64,
    /// Start inside an obstacle: its links are not checked (see module docs).
    root_inside: bool,
    scratch: Vec<(f64, u32)>,
}

/// Outcome of one level step.
enum LevelStep {
    Working,
    Found(Vec<Vec3>),
    Exhausted,
}

impl LevelSearch {
    #[allow(clippy::too_many_arguments)]
    fn new(
        level: Level,
        start: Vec3,
        goal: Vec3,
        region: (Vec3, Vec3),
        start_clearance: f64,
        goal_clearance: f64,
        max_nodes: usize,
        ck: &mut Checker<'_>,
    ) -> Option<Self> {
        let h = level.resolution_m;
        let c = level.clearance_m;
        let idx = |v: f64, o: f64, up: bool| -> Option<i32> {
            let t = (v - o) / h;
            let t = if up { libm::ceil(t) } else { libm::floor(t) };
            (t.is_finite() && t.abs() < (COORD_LIMIT - 2) as f64).then_some(t as i32)
        };
        let lo = [
            idx(region.0.x, start.x, false)?,
            idx(region.0.y, start.y, false)?,
            idx(region.0.z, start.z, false)?,
        ];
        let hi = [
            idx(region.1.x, start.x, true)?,
            idx(region.1.y, start.y, true)?,
            idx(region.1.z, start.z, true)?,
        ];
        let mut s = Self {
            level,
            gather_m: c + 2.0 * h,
            local: LocalObstacles::default(),
            lo,
            hi,
            nodes: Vec::with_capacity(4096.min(max_nodes)),
            map: BlockGrid::new(lo, hi)?,
            open: BinaryHeap::with_capacity(4096),
            seq: 0,
            root_t: c.min(start_clearance) - 1e-9,
            goal_t: c.min(goal_clearance) - 1e-9,
            root_inside: start_clearance <= 0.0,
            scratch: Vec::new(),
        };
        ck.gather(&mut s.local, &start, s.gather_m);
        let root_lb = ck.local(&s.local, &start);
        s.nodes.push(Node {
            ijk: [0, 0, 0],
            pos: start,
            g: 0.0,
            parent: ROOT,
            lb: root_lb,
            exact: true,
            state: State::Open,
        });
        s.map.insert([0, 0, 0], ROOT);
        s.nodes.push(Node {
            ijk: [i32::MIN; 3],
            pos: goal,
            g: f64::INFINITY,
            parent: NONE,
            lb: f64::NEG_INFINITY,
            exact: false,
            state: State::Unseen,
        });
        s.push(ROOT, (goal - start).norm());
        Some(s)
    }

    fn push(&mut self, idx: u32, h: f64) {
        let n = &self.nodes[idx as usize];
        self.seq += 1;
        self.open.push(Entry {
            f: n.g + h,
            g: n.g,
            seq: self.seq,
            idx,
        });
    }

    /// Threshold of a segment between nodes `a` and `b` of length `len` \[m\]: the level's
    /// clearance, relaxed to the start's (goal's) own for a short link touching it.
    fn threshold(&self, a: u32, b: u32, len: f64) -> f64 {
        let escape = escape_m(self.level.resolution_m);
        let mut t = self.level.clearance_m;
        if (a == ROOT || b == ROOT) && len <= escape {
            t = t.min(self.root_t);
        }
        if (a == GOAL || b == GOAL) && len <= escape {
            t = t.min(self.goal_t);
        }
        t
    }

    /// Checks the segment between nodes `a` and `b`.
    fn link_clear(&self, a: u32, b: u32, ck: &mut Checker<'_>) -> bool {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        if self.root_inside && (a == ROOT || b == ROOT) {
            let other = if a == ROOT { nb } else { na };
            return (other.pos - na.pos).norm().max((other.pos - nb.pos).norm())
                <= escape_m(self.level.resolution_m);
        }
        let len = (nb.pos - na.pos).norm();
        ck.segment(&na.pos, na.lb, &nb.pos, nb.lb, self.threshold(a, b, len))
    }

    /// The node at `ijk`, created (with its validity) if new; `None` outside the region or
    /// past the node limit. `from`: the expanding node, whose clearance bound certifies.
    fn node_at(
        &mut self,
        ijk: [i32; 3],
        from: u32,
        origin: &Vec3,
        ck: &mut Checker<'_>,
    ) -> Option<u32> {
        if (0..3).any(|a| ijk[a] < self.lo[a] || ijk[a] > self.hi[a]) {
            return None;
        }
        if let Some(i) = self.map.get(ijk) {
            return Some(i);
        }
        let h = self.level.resolution_m;
        let c = self.level.clearance_m;
        let pos = origin + Vec3::new(ijk[0] as f64, ijk[1] as f64, ijk[2] as f64) * h;
        let f = &self.nodes[from as usize];
        let certified = f.lb - (pos - f.pos).norm();
        let valid_boundary = boundary_clearance(ck.seafloor, &pos) >= c;
        // `from` was just expanded and its obstacles gathered (see `step`).
        let (lb, exact) = if !valid_boundary || certified >= c {
            (certified, false)
        } else {
            (ck.local(&self.local, &pos), false)
        };
        let valid = valid_boundary && lb >= c;
        let i = self.nodes.len() as u32;
        self.nodes.push(Node {
            ijk,
            pos,
            g: f64::INFINITY,
            parent: NONE,
            lb,
            exact,
            state: if valid { State::Unseen } else { State::Invalid },
        });
        self.map.insert(ijk, i);
        Some(i)
    }

    fn near_goal(&self, p: &Vec3) -> bool {
        (p - self.nodes[GOAL as usize].pos).norm() <= self.level.resolution_m * 1.7321
    }

    /// Lazy Theta*'s "path 2" update: `n` takes the parent of `s`.
    fn update_vertex(&mut self, s: u32, n: u32, goal: &Vec3, w: f64) {
        let p = self.nodes[s as usize].parent;
        let (pp, pg) = (self.nodes[p as usize].pos, self.nodes[p as usize].g);
        let node = &mut self.nodes[n as usize];
        let g = pg + (node.pos - pp).norm();
        if g < node.g {
            node.g = g;
            node.parent = p;
            node.state = State::Open;
            let h = w * (node.pos - goal).norm();
            self.push(n, h);
        }
    }

    /// Lazy Theta*'s "SetVertex": checks the assumed link; on failure takes the best expanded
    /// neighbour with a clear lattice edge. `false` when there is none.
    fn set_vertex(&mut self, s: u32, origin: &Vec3, ck: &mut Checker<'_>) -> bool {
        let p = self.nodes[s as usize].parent;
        if p == s || self.link_clear(p, s, ck) {
            return true;
        }
        // Candidates: expanded lattice neighbours (for the goal: expanded nodes around it).
        let mut cands = core::mem::take(&mut self.scratch);
        cands.clear();
        let pos = self.nodes[s as usize].pos;
        let consider = |this: &Self, i: u32, cands: &mut Vec<(f64, u32)>| {
            let n = &this.nodes[i as usize];
            if n.state == State::Closed {
                cands.push((n.g + (n.pos - pos).norm(), i));
            }
        };
        if s == GOAL {
            let h = self.level.resolution_m;
            let u = (pos - origin) / h;
            let (fx, fy, fz) = (
                libm::floor(u.x) as i32,
                libm::floor(u.y) as i32,
                libm::floor(u.z) as i32,
            );
            for i in fx - 1..=fx + 2 {
                for j in fy - 1..=fy + 2 {
                    for k in fz - 1..=fz + 2 {
                        if let Some(idx) = self.map.get([i, j, k])
                            && self.near_goal(&self.nodes[idx as usize].pos)
                        {
                            consider(self, idx, &mut cands);
                        }
                    }
                }
            }
        } else {
            let ijk = self.nodes[s as usize].ijk;
            for o in NEIGHBOURS {
                if let Some(idx) = self.map.get([ijk[0] + o[0], ijk[1] + o[1], ijk[2] + o[2]]) {
                    consider(self, idx, &mut cands);
                }
            }
        }
        cands.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut found = None;
        for &(g, i) in cands.iter() {
            if self.link_clear(i, s, ck) {
                found = Some((g, i));
                break;
            }
        }
        self.scratch = cands;
        let node = &mut self.nodes[s as usize];
        match found {
            Some((g, i)) => {
                node.g = g;
                node.parent = i;
                true
            }
            None => {
                // Unreachable for now; a later expansion may reach it through another edge.
                node.g = f64::INFINITY;
                node.parent = NONE;
                node.state = State::Unseen;
                false
            }
        }
    }

    fn path(&self) -> Vec<Vec3> {
        let mut out = Vec::new();
        let mut i = GOAL;
        while i != ROOT && i != NONE && out.len() <= self.nodes.len() {
            out.push(self.nodes[i as usize].pos);
            i = self.nodes[i as usize].parent;
        }
        out.push(self.nodes[ROOT as usize].pos);
        out.reverse();
        out
    }

    fn step(
        &mut self,
        budget: u32,
        max_nodes: usize,
        w: f64,
        origin: &Vec3,
        ck: &mut Checker<'_>,
    ) -> LevelStep {
        let goal = self.nodes[GOAL as usize].pos;
        while ck.work < budget {
            if self.nodes.len() >= max_nodes {
                return LevelStep::Exhausted;
            }
            let Some(e) = self.open.pop() else {
                return LevelStep::Exhausted;
            };
            let s = e.idx;
            {
                let n = &self.nodes[s as usize];
                if n.state != State::Open || e.g != n.g {
                    continue; // stale entry
                }
            }
            ck.expansion();
            if !self.set_vertex(s, origin, ck) {
                continue;
            }
            if s == GOAL {
                return LevelStep::Found(self.path());
            }
            self.nodes[s as usize].state = State::Closed;
            // One BVH query per expansion: the obstacles that can matter for `s` and its
            // neighbours (within `c + 2h` of `s`; neighbours are within `h√3`).
            let p = self.nodes[s as usize].pos;
            let mut local = core::mem::take(&mut self.local);
            ck.gather(&mut local, &p, self.gather_m);
            self.local = local;
            if !self.nodes[s as usize].exact {
                let lb = ck.local(&self.local, &p);
                let n = &mut self.nodes[s as usize];
                n.lb = lb;
                n.exact = true;
            }
            let ijk = self.nodes[s as usize].ijk;
            for o in NEIGHBOURS {
                let Some(n) =
                    self.node_at([ijk[0] + o[0], ijk[1] + o[1], ijk[2] + o[2]], s, origin, ck)
                else {
                    continue;
                };
                let st = self.nodes[n as usize].state;
                if st == State::Invalid || st == State::Closed {
                    continue;
                }
                if s == ROOT && self.root_inside {
                    // escape links from a start inside an obstacle (module docs)
                    self.nodes[n as usize].parent = NONE;
                }
                self.update_vertex(s, n, &goal, w);
            }
            if self.nodes[GOAL as usize].state != State::Closed
                && self.near_goal(&self.nodes[s as usize].pos)
            {
                self.update_vertex(s, GOAL, &goal, w);
            }
        }
        LevelStep::Working
    }
}

#[derive(Debug, Clone)]
enum Phase {
    /// Not started: clearances of start and goal not yet known.
    Init,
    Level(usize, alloc::boxed::Box<LevelSearch>),
    Tighten(Tightener),
    Done,
}

/// A resumable global search from a start to a goal. See the [module docs](self).
///
/// ```
/// use seaband_planner::global::{FallbackParams, GlobalSearch, SearchStatus};
/// use seaband_planner::{Obstacle, ObstacleSet, Seafloor, Vec3};
///
/// let mut obstacles = ObstacleSet::new();
/// obstacles.insert(Obstacle::cuboid(Vec3::new(10.0, 0.0, 10.0), Vec3::new(1.0, 8.0, 8.0), 0.0));
/// let mut search = GlobalSearch::new(&FallbackParams::default(), 1.5,
///     Vec3::new(0.0, 0.0, 10.0), Vec3::new(20.0, 0.0, 10.0));
/// let mut status = search.step(2_000, &obstacles, &Seafloor::None);
/// while !status.is_done() {
///     status = search.step(2_000, &obstacles, &Seafloor::None); // one call per GNC step
/// }
/// assert!(matches!(status, SearchStatus::Found { .. }));
/// assert_eq!(search.path().first(), Some(&Vec3::new(0.0, 0.0, 10.0)));
/// ```
#[derive(Debug, Clone)]
pub struct GlobalSearch {
    start: Vec3,
    goal: Vec3,
    levels: Vec<Level>,
    region: (Vec3, Vec3),
    weight: f64,
    max_nodes: usize,
    sweeps: u32,
    rounds: u32,
    start_clearance: f64,
    goal_clearance: f64,
    phase: Phase,
    status: SearchStatus,
    path: Vec<Vec3>,
    work_total: u64,
    stats: SearchStats,
    region_cache: RegionObstacles,
    /// How far beyond the search region an obstacle can still matter \[m\].
    region_grow_m: f64,
}

impl GlobalSearch {
    /// A search from `start` to `goal` \[m\] with the levels of `params` for the band's
    /// `d_safe` \[m\]. Nothing is computed until [`GlobalSearch::step`].
    pub fn new(params: &FallbackParams, d_safe: f64, start: Vec3, goal: Vec3) -> Self {
        let m = Vec3::repeat(params.search_margin_m);
        let lo = start.inf(&goal) - m;
        let hi = start.sup(&goal) + m;
        let levels: Vec<Level> = params.levels(d_safe).collect();
        let first = levels.first().map_or(0.0, |l| l.clearance_m);
        let levels_max_clearance = levels.iter().fold(0.0, |m: f64, l| m.max(l.clearance_m));
        let invalid = !(is_finite_vec(&start) && is_finite_vec(&goal));
        Self {
            start,
            goal,
            levels,
            region: (Vec3::new(lo.x, lo.y, lo.z.max(0.0)), hi),
            weight: params.heuristic_weight,
            max_nodes: params.max_nodes,
            sweeps: params.tighten_sweeps,
            rounds: params.tighten_rounds,
            start_clearance: f64::NAN,
            goal_clearance: f64::NAN,
            phase: if invalid { Phase::Done } else { Phase::Init },
            status: if invalid {
                SearchStatus::NoPath(NoPathReason::InvalidInput)
            } else {
                SearchStatus::Searching {
                    level: 0,
                    clearance_m: first,
                    resolution_m: params.resolution_m,
                    nodes: 0,
                }
            },
            path: Vec::new(),
            work_total: 0,
            stats: SearchStats::default(),
            region_cache: RegionObstacles::default(),
            region_grow_m: levels_max_clearance + 2.0 * params.resolution_m + 1.0,
        }
    }

    /// The start \[m\].
    pub fn start(&self) -> Vec3 {
        self.start
    }

    /// The goal \[m\].
    pub fn goal(&self) -> Vec3 {
        self.goal
    }

    /// The last status.
    pub fn status(&self) -> SearchStatus {
        self.status
    }

    /// The path once [`SearchStatus::Found`]: the start, the via points and the goal.
    /// Empty before.
    pub fn path(&self) -> &[Vec3] {
        &self.path
    }

    /// What the search did so far.
    pub fn stats(&self) -> SearchStats {
        self.stats
    }

    /// Total work so far (expansions + exact queries).
    pub fn work(&self) -> u64 {
        self.work_total
    }

    /// Continues the search with at most `budget` units of work (module docs) on the current
    /// geometry, and returns the status.
    pub fn step(
        &mut self,
        budget: u32,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> SearchStatus {
        let mut region = core::mem::take(&mut self.region_cache);
        if !self.status.is_done() {
            // Obstacles may have moved since the last step: rebuild the list every step.
            let grow = Vec3::repeat(self.region_grow_m);
            region.build(obstacles, &(self.region.0 - grow), &(self.region.1 + grow));
        }
        let mut ck = Checker {
            obstacles,
            seafloor,
            work: 0,
            stats: self.stats,
            region,
        };
        while ck.work < budget && !self.status.is_done() {
            self.advance(budget, &mut ck);
        }
        self.work_total += u64::from(ck.work);
        self.stats = ck.stats;
        self.region_cache = ck.region;
        self.status
    }

    fn advance(&mut self, budget: u32, ck: &mut Checker<'_>) {
        let phase = core::mem::replace(&mut self.phase, Phase::Done);
        self.phase = match phase {
            Phase::Init => self.init(ck),
            Phase::Level(i, mut ls) => {
                match ls.step(budget, self.max_nodes, self.weight, &self.start, ck) {
                    LevelStep::Working => {
                        self.status = SearchStatus::Searching {
                            level: i,
                            clearance_m: ls.level.clearance_m,
                            resolution_m: ls.level.resolution_m,
                            nodes: ls.nodes.len(),
                        };
                        Phase::Level(i, ls)
                    }
                    LevelStep::Found(path) => {
                        let c = ls.level.clearance_m;
                        self.status = SearchStatus::Tightening { clearance_m: c };
                        Phase::Tighten(Tightener::new(
                            path,
                            c,
                            ls.root_t,
                            ls.goal_t,
                            self.sweeps,
                            self.rounds,
                            ls.root_inside,
                            ls.level.resolution_m,
                            escape_m(ls.level.resolution_m),
                        ))
                    }
                    LevelStep::Exhausted => self.next_level(i + 1, ck),
                }
            }
            Phase::Tighten(mut t) => {
                if t.step(budget, ck) {
                    self.path = t.into_path();
                    let length_m = self.path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
                    if let SearchStatus::Tightening { clearance_m } = self.status {
                        self.status = SearchStatus::Found {
                            clearance_m,
                            length_m,
                        };
                    }
                    Phase::Done
                } else {
                    Phase::Tighten(t)
                }
            }
            Phase::Done => Phase::Done,
        };
    }

    fn init(&mut self, ck: &mut Checker<'_>) -> Phase {
        let cap = self.levels.first().map_or(1.0, |l| l.clearance_m) + 1.0;
        let clear = |ck: &mut Checker<'_>, p: &Vec3| {
            ck.obstacle(p, cap).min(boundary_clearance(ck.seafloor, p))
        };
        self.start_clearance = clear(ck, &self.start);
        self.goal_clearance = clear(ck, &self.goal);
        if self.goal_clearance <= 0.0 {
            self.status = SearchStatus::NoPath(NoPathReason::GoalInObstacle);
            return Phase::Done;
        }
        // The straight line first, at the first level's clearance (relaxed to the ends' own
        // only when it is as short as an escape link).
        if let Some(l) = self.levels.first().copied() {
            let len = (self.goal - self.start).norm();
            let t = if len <= escape_m(l.resolution_m) {
                l.clearance_m
                    .min(self.start_clearance)
                    .min(self.goal_clearance)
                    - 1e-9
            } else {
                l.clearance_m
            };
            if self.start_clearance > 0.0
                && ck.segment(
                    &self.start,
                    f64::NEG_INFINITY,
                    &self.goal,
                    f64::NEG_INFINITY,
                    t,
                )
            {
                self.path = alloc::vec![self.start, self.goal];
                self.status = SearchStatus::Found {
                    clearance_m: t.max(0.0),
                    length_m: len,
                };
                return Phase::Done;
            }
        }
        self.next_level(0, ck)
    }

    fn next_level(&mut self, i: usize, ck: &mut Checker<'_>) -> Phase {
        let Some(level) = self.levels.get(i).copied() else {
            self.status = SearchStatus::NoPath(NoPathReason::Exhausted);
            return Phase::Done;
        };
        self.status = SearchStatus::Searching {
            level: i,
            clearance_m: level.clearance_m,
            resolution_m: level.resolution_m,
            nodes: 0,
        };
        match LevelSearch::new(
            level,
            self.start,
            self.goal,
            self.region,
            self.start_clearance,
            self.goal_clearance,
            self.max_nodes,
            ck,
        ) {
            Some(ls) => Phase::Level(i, alloc::boxed::Box::new(ls)),
            None => self.next_level(i + 1, ck),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::global::clearance::polyline_clearance;
    use crate::obstacle::Obstacle;
    use alloc::vec;

    fn run(
        search: &mut GlobalSearch,
        budget: u32,
        set: &ObstacleSet,
        floor: &Seafloor,
    ) -> SearchStatus {
        let mut status = search.status();
        for _ in 0..1_000_000 {
            status = search.step(budget, set, floor);
            if status.is_done() {
                break;
            }
        }
        status
    }

    /// A wall across y at x = 10 (|y| ≤ 15, 0 ≤ z ≤ 30) with a square hole at y ∈ [6, 10],
    /// z ∈ [8, 12].
    fn wall_with_hole() -> ObstacleSet {
        let mut set = ObstacleSet::new();
        let slab = |set: &mut ObstacleSet, y0: f64, y1: f64, z0: f64, z1: f64| {
            set.insert(Obstacle::cuboid(
                Vec3::new(10.0, 0.5 * (y0 + y1), 0.5 * (z0 + z1)),
                Vec3::new(0.5, 0.5 * (y1 - y0), 0.5 * (z1 - z0)),
                0.0,
            ));
        };
        slab(&mut set, -15.0, 6.0, 0.0, 30.0);
        slab(&mut set, 10.0, 15.0, 0.0, 30.0);
        slab(&mut set, 6.0, 10.0, 0.0, 8.0);
        slab(&mut set, 6.0, 10.0, 12.0, 30.0);
        set
    }

    #[test]
    fn finds_the_hole_in_a_wall_and_the_path_is_clear() {
        let set = wall_with_hole();
        let floor = Seafloor::Flat { depth: 30.0 };
        let (a, b) = (Vec3::new(0.0, 0.0, 10.0), Vec3::new(20.0, 0.0, 10.0));
        let mut s = GlobalSearch::new(
            &FallbackParams {
                search_margin_m: 12.0,
                ..FallbackParams::default()
            },
            1.5,
            a,
            b,
        );
        let status = run(&mut s, 500, &set, &floor);
        let SearchStatus::Found {
            clearance_m,
            length_m,
        } = status
        else {
            panic!("{status:?}");
        };
        // The hole is 4 m wide: d_safe = 1.5 leaves 1 m, so the first level finds it.
        assert_eq!(clearance_m, 1.5);
        let p = s.path();
        assert_eq!((p[0], *p.last().unwrap()), (a, b));
        let c = polyline_clearance(&set, &floor, p, 10.0);
        assert!(c >= 1.5 - 1e-6, "clearance {c}");
        // Through the hole: some point of the path at x = 10 has y in [7.5, 8.5].
        assert!(p.windows(2).any(|w| {
            let (u, v) = (w[0], w[1]);
            if (u.x - 10.0) * (v.x - 10.0) > 0.0 || u.x == v.x {
                return false;
            }
            let q = u + (v - u) * ((10.0 - u.x) / (v.x - u.x));
            (7.5..=8.5).contains(&q.y) && (9.5..=10.5).contains(&q.z)
        }));
        // Near the shortest: via the hole centre (10, 8, 10) it is 2·√(100 + 64) = 25.6 m.
        assert!(length_m < 25.6 * 1.05, "{length_m}");
    }

    #[test]
    fn the_budget_split_does_not_change_the_result() {
        let set = wall_with_hole();
        let floor = Seafloor::Flat { depth: 30.0 };
        let (a, b) = (Vec3::new(0.0, 0.0, 10.0), Vec3::new(20.0, 0.0, 10.0));
        let p = FallbackParams {
            search_margin_m: 12.0,
            ..FallbackParams::default()
        };
        let mut one = GlobalSearch::new(&p, 1.5, a, b);
        let s1 = run(&mut one, u32::MAX, &set, &floor);
        let mut many = GlobalSearch::new(&p, 1.5, a, b);
        let mut steps = 0;
        let mut s2 = many.status();
        while !s2.is_done() {
            s2 = many.step(7, &set, &floor);
            steps += 1;
            if let SearchStatus::Searching { .. } | SearchStatus::Tightening { .. } = s2 {
                // reported meanwhile
            }
        }
        assert!(steps > 10, "{steps}");
        assert_eq!(s1, s2);
        assert_eq!(one.path(), many.path());
        assert_eq!(one.work(), many.work());
    }

    #[test]
    fn straight_line_when_clear() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::ball(Vec3::new(10.0, 5.0, 10.0), 1.0));
        let (a, b) = (Vec3::new(0.0, 0.0, 10.0), Vec3::new(20.0, 0.0, 10.0));
        let mut s = GlobalSearch::new(&FallbackParams::default(), 1.5, a, b);
        let st = s.step(10, &set, &Seafloor::None);
        assert_eq!(
            st,
            SearchStatus::Found {
                clearance_m: 1.5,
                length_m: 20.0
            }
        );
        assert_eq!(s.path(), &[a, b]);
        assert!(s.work() <= 3);
    }

    #[test]
    fn goal_inside_and_enclosed_goal_have_no_path() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::ball(Vec3::new(20.0, 0.0, 10.0), 2.0));
        let (a, b) = (Vec3::new(0.0, 0.0, 10.0), Vec3::new(20.0, 0.0, 10.0));
        let p = FallbackParams {
            search_margin_m: 4.0,
            ..FallbackParams::default()
        };
        let mut s = GlobalSearch::new(&p, 1.5, a, b);
        assert_eq!(
            run(&mut s, 1000, &set, &Seafloor::None),
            SearchStatus::NoPath(NoPathReason::GoalInObstacle)
        );
        // A closed box around the goal (a hollow cube of six plates).
        let mut set = ObstacleSet::new();
        let c = Vec3::new(20.0, 0.0, 10.0);
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut off = Vec3::zeros();
                off[axis] = sign * 3.0;
                let mut half = Vec3::repeat(3.5);
                half[axis] = 0.5;
                set.insert(Obstacle::cuboid(c + off, half, 0.0));
            }
        }
        let mut s = GlobalSearch::new(&p, 1.5, a, b);
        assert_eq!(
            run(&mut s, 5000, &set, &Seafloor::None),
            SearchStatus::NoPath(NoPathReason::Exhausted)
        );
        // Non-finite input.
        let mut s = GlobalSearch::new(&p, 1.5, a, Vec3::new(f64::NAN, 0.0, 0.0));
        assert_eq!(
            s.step(10, &set, &Seafloor::None),
            SearchStatus::NoPath(NoPathReason::InvalidInput)
        );
    }

    #[test]
    fn narrow_gap_falls_to_a_lower_level() {
        // Two plates leave a 1.6 m slot at y ∈ [-0.8, 0.8]: too narrow for 1.5 or 0.75 of
        // clearance, passable at 0.1.
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::cuboid(
            Vec3::new(10.0, -10.8, 10.0),
            Vec3::new(0.5, 10.0, 10.0),
            0.0,
        ));
        set.insert(Obstacle::cuboid(
            Vec3::new(10.0, 10.8, 10.0),
            Vec3::new(0.5, 10.0, 10.0),
            0.0,
        ));
        let floor = Seafloor::Flat { depth: 20.0 };
        let (a, b) = (Vec3::new(0.0, 0.3, 10.0), Vec3::new(20.0, -0.4, 10.0));
        let p = FallbackParams {
            search_margin_m: 3.0,
            ..FallbackParams::default()
        };
        let mut s = GlobalSearch::new(&p, 1.5, a, b);
        let st = run(&mut s, 2000, &set, &floor);
        assert!(
            matches!(st, SearchStatus::Found { clearance_m, .. } if clearance_m == 0.1),
            "{st:?}"
        );
        assert!(polyline_clearance(&set, &floor, s.path(), 5.0) >= 0.1 - 1e-6);
        let _ = vec![0];
    }

    #[test]
    fn start_against_a_wall_and_start_inside() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::cuboid(
            Vec3::new(10.0, 0.0, 10.0),
            Vec3::new(0.5, 5.0, 5.0),
            0.0,
        ));
        let floor = Seafloor::None;
        let b = Vec3::new(20.0, 0.0, 10.0);
        let p = FallbackParams {
            search_margin_m: 8.0,
            ..FallbackParams::default()
        };
        for a in [Vec3::new(9.3, 0.0, 10.0), Vec3::new(9.8, 1.0, 10.0)] {
            let mut s = GlobalSearch::new(&p, 1.5, a, b);
            let st = run(&mut s, 2000, &set, &floor);
            assert!(matches!(st, SearchStatus::Found { .. }), "{a}: {st:?}");
            let path = s.path();
            assert_eq!(path[0], a);
            // Beyond the first link, the path is clear by the level's clearance.
            assert!(polyline_clearance(&set, &floor, &path[1..], 5.0) >= 0.1 - 1e-6);
        }
    }

    /// A start and a goal 0.5 m from a long wall: only the links next to them may keep less
    /// than the level's clearance, not the whole straight line along the wall.
    #[test]
    fn low_clearance_ends_do_not_relax_the_whole_path() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::cuboid(
            Vec3::new(15.0, -1.0, 10.0),
            Vec3::new(20.0, 0.5, 6.0),
            0.0,
        ));
        let (a, b) = (Vec3::new(0.0, 0.0, 10.0), Vec3::new(30.0, 0.0, 10.0));
        let p = FallbackParams::default();
        let mut s = GlobalSearch::new(&p, 1.5, a, b);
        let st = run(&mut s, 5000, &set, &Seafloor::None);
        assert!(
            matches!(st, SearchStatus::Found { clearance_m, .. } if clearance_m == 1.5),
            "{st:?}"
        );
        let path = s.path();
        assert!(
            path.len() > 2,
            "not the straight line along the wall: {path:?}"
        );
        // Beyond the escape links (≤ 2√3 h from the ends) the path keeps 1.5 m.
        let escape = escape_m(p.resolution_m);
        for w in path.windows(2) {
            for k in 0..=200 {
                let q = w[0] + (w[1] - w[0]) * (k as f64 / 200.0);
                if (q - a).norm() > escape && (q - b).norm() > escape {
                    let c = polyline_clearance(&set, &Seafloor::None, &[q], 10.0);
                    assert!(c >= 1.5 - 1e-6, "{q}: {c}");
                }
            }
        }
    }
}
