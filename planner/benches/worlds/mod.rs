//! Seeded random worlds of issue 13's cold-start measurement: 15 spheres of radius 0.5–2 m in
//! a 40 m corridor, a vehicle of radius 1 m folded into the obstacles (configuration space,
//! Eq. 4), so each sphere is an obstacle ball of radius `r + 1` m.
//!
//! * Start `(0, 0, 10)`, goal `(40, 0, 10)` (NED, metres; depth 10 m).
//! * Sphere centres uniform in `x ∈ [5, 35]`, `y ∈ [−4, 4]`, `z ∈ [6, 14]` (so the straight
//!   line is usually blocked); spheres closer than 3 m + their radius to the start or the goal
//!   are redrawn.
//! * Surface at `z = 0`, flat seafloor at 20 m; the comparison planners (OMPL) search the box
//!   `x ∈ [−5, 45]`, `y ∈ [−12, 12]`, `z ∈ [0, 20]` with the same clearance to spheres,
//!   surface and seafloor.
//!
//! Shared by `benches/cold_start.rs` and `examples/export_worlds.rs` (which writes them as JSON
//! for `scripts/ompl_compare.py`).

#![allow(dead_code)]

use seaband_planner::{Obstacle, ObstacleSet, Seafloor, Vec3};

/// Vehicle radius folded into every sphere \[m\].
pub const VEHICLE_RADIUS_M: f64 = 1.0;
/// Seafloor depth \[m\].
pub const SEAFLOOR_M: f64 = 20.0;
/// The comparison planners' box (min, max) \[m\].
pub const BOX: ([f64; 3], [f64; 3]) = ([-5.0, -12.0, 0.0], [45.0, 12.0, 20.0]);

/// A generated world.
#[derive(Debug, Clone)]
pub struct SphereWorld {
    /// Generator seed.
    pub seed: u64,
    /// Start \[m\].
    pub start: Vec3,
    /// Goal \[m\].
    pub goal: Vec3,
    /// Configuration-space spheres: centre and radius (obstacle radius + vehicle radius) \[m\].
    pub spheres: Vec<(Vec3, f64)>,
}

/// xorshift64* (deterministic, no dependency).
pub struct Rng(pub u64);
impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// World number `seed`.
pub fn sphere_world(seed: u64) -> SphereWorld {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ seed.wrapping_mul(0x2545_f491_4f6c_dd1d) | 1);
    let start = Vec3::new(0.0, 0.0, 10.0);
    let goal = Vec3::new(40.0, 0.0, 10.0);
    let mut spheres = Vec::new();
    while spheres.len() < 15 {
        let c = Vec3::new(
            rng.range(5.0, 35.0),
            rng.range(-4.0, 4.0),
            rng.range(6.0, 14.0),
        );
        let r = rng.range(0.5, 2.0) + VEHICLE_RADIUS_M;
        if (c - start).norm() < r + 3.0 || (c - goal).norm() < r + 3.0 {
            continue;
        }
        spheres.push((c, r));
    }
    SphereWorld {
        seed,
        start,
        goal,
        spheres,
    }
}

impl SphereWorld {
    /// The obstacles.
    pub fn obstacles(&self) -> ObstacleSet {
        let mut set = ObstacleSet::new();
        for (c, r) in &self.spheres {
            set.insert(Obstacle::ball(*c, *r));
        }
        set
    }

    /// The seafloor.
    pub fn seafloor(&self) -> Seafloor {
        Seafloor::Flat { depth: SEAFLOOR_M }
    }

    /// JSON for `scripts/ompl_compare.py`.
    pub fn to_json(&self) -> String {
        let v = |p: &Vec3| format!("[{}, {}, {}]", p.x, p.y, p.z);
        let spheres: Vec<String> = self
            .spheres
            .iter()
            .map(|(c, r)| format!("{{\"center\": {}, \"radius\": {}}}", v(c), r))
            .collect();
        format!(
            "{{\"seed\": {}, \"start\": {}, \"goal\": {}, \"seafloor_m\": {}, \"box\": [[{}, {}, {}], [{}, {}, {}]], \"spheres\": [{}]}}",
            self.seed,
            v(&self.start),
            v(&self.goal),
            SEAFLOOR_M,
            BOX.0[0],
            BOX.0[1],
            BOX.0[2],
            BOX.1[0],
            BOX.1[1],
            BOX.1[2],
            spheres.join(", ")
        )
    }
}
