//! What a run measured, and whether its expectations held.
//!
//! Clearances are from the vehicle's centre (its body origin) to the exact
//! surface of the obstacle, the net, the seafloor or the sea surface, sampled
//! at every physics step: they are the quantities of the paper's Figs. 5, 7,
//! 15 and 18. Collisions are Rapier contacts between the vehicle's collider
//! and anything else.
//!
//! Everything here is a deterministic function of the world and the seed,
//! except [`Timing`] (wall-clock figures), which is kept apart so that
//! `seaband run --json` is byte-identical for the same inputs.

use serde::Serialize;

use crate::scenario::{ExpectEntry, Expectation};

/// One waypoint of the mission (all laps unrolled).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct WaypointMetric {
    /// Position in the mission order (0-based, laps unrolled).
    pub index: usize,
    /// Waypoint position (m, NED).
    pub position: [f64; 3],
    /// When the planner popped it (s), if it did.
    pub reached_at_s: Option<f64>,
    /// Closest the vehicle came (m).
    pub closest_m: f64,
}

/// The smallest clearance to one target.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClearanceMetric {
    /// Obstacle name, `net`, `seafloor` or `surface`.
    pub target: String,
    /// Smallest clearance over the run (m); negative means penetration.
    pub min_m: f64,
    /// When it happened (s).
    pub at_s: f64,
}

/// A contact between the vehicle and something.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CollisionRecord {
    /// When it started (s).
    pub time_s: f64,
    /// What the vehicle touched.
    pub other: String,
}

/// How the vehicle passed an obstacle vertically.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PassMetric {
    /// Obstacle name.
    pub obstacle: String,
    /// Horizontal radius (m) within which the pass is judged (footprint + margin).
    pub radius_m: f64,
    /// Whether the vehicle was ever within that radius.
    pub came_over_or_under: bool,
    /// Smallest `z_vehicle − z_obstacle` (m) while within the radius (positive = below).
    pub min_depth_offset_m: f64,
    /// Largest `z_vehicle − z_obstacle` (m) while within the radius.
    pub max_depth_offset_m: f64,
}

/// An expectation and what was measured for it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ExpectationResult {
    /// The expectation, in words.
    pub expectation: String,
    /// Whether the outcome is the one the world states: the expectation held, or, for a
    /// `known_failure`, it failed as documented. A known failure that starts to hold is
    /// *not* passed, so the world (and its docs) get updated.
    pub passed: bool,
    /// Whether the expectation itself held.
    pub held: bool,
    /// The measured value, in words with units.
    pub measured: String,
    /// The world's reason why this expectation is known to fail at the paper's setup.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub known_failure: Option<String>,
}

/// Planner statistics that are deterministic.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct PlannerStats {
    /// Band updates.
    pub updates: u64,
    /// Updates that reported `ok`.
    pub ok: u64,
    /// Updates that reported `degraded`.
    pub degraded: u64,
    /// Updates that reported `blocked`.
    pub blocked: u64,
    /// Largest bubble count.
    pub max_bubbles: usize,
    /// Total insertions.
    pub insertions: u64,
    /// Total removals.
    pub removals: u64,
}

/// Wall-clock figures (not deterministic; reported separately).
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Timing {
    /// Wall time of the run (s).
    pub wall_time_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Median planner update time (µs).
    pub planner_median_us: f64,
    /// Largest planner update time (µs).
    pub planner_max_us: f64,
}

/// Everything a run measured.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RunMetrics {
    /// World name.
    pub world: String,
    /// Seed used.
    pub seed: u64,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Whether every waypoint was reached.
    pub mission_complete: bool,
    /// When the last waypoint was reached (s).
    pub mission_time_s: Option<f64>,
    /// Waypoints.
    pub waypoints: Vec<WaypointMetric>,
    /// Smallest clearance to each target.
    pub clearances: Vec<ClearanceMetric>,
    /// Contacts.
    pub collisions: Vec<CollisionRecord>,
    /// Vertical passes of named obstacles.
    pub passes: Vec<PassMetric>,
    /// Distance travelled (m).
    pub path_length_m: f64,
    /// Planner statistics.
    pub planner: PlannerStats,
    /// Expectations and their measured values.
    pub expectations: Vec<ExpectationResult>,
    /// Whether every expectation held.
    pub passed: bool,
}

impl RunMetrics {
    /// The clearance record for `target`.
    pub fn clearance(&self, target: &str) -> Option<&ClearanceMetric> {
        self.clearances.iter().find(|c| c.target == target)
    }
}

/// Accumulates metrics during a run.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    waypoints: Vec<WaypointMetric>,
    clearances: Vec<ClearanceMetric>,
    collisions: Vec<CollisionRecord>,
    passes: Vec<PassMetric>,
    last_position: Option<[f64; 3]>,
    path_length_m: f64,
    /// Planner statistics (updated by the loop).
    pub planner: PlannerStats,
    planner_times_us: Vec<f64>,
}

impl MetricsRecorder {
    /// A recorder for the unrolled mission `waypoints`, clearance `targets`
    /// and vertical-pass judgements `(obstacle, radius_m)`.
    pub fn new(waypoints: &[[f64; 3]], targets: &[String], passes: &[(String, f64)]) -> Self {
        Self {
            waypoints: waypoints
                .iter()
                .enumerate()
                .map(|(index, p)| WaypointMetric {
                    index,
                    position: *p,
                    reached_at_s: None,
                    closest_m: f64::INFINITY,
                })
                .collect(),
            clearances: targets
                .iter()
                .map(|t| ClearanceMetric {
                    target: t.clone(),
                    min_m: f64::INFINITY,
                    at_s: 0.0,
                })
                .collect(),
            collisions: Vec::new(),
            passes: passes
                .iter()
                .map(|(o, r)| PassMetric {
                    obstacle: o.clone(),
                    radius_m: *r,
                    came_over_or_under: false,
                    min_depth_offset_m: f64::INFINITY,
                    max_depth_offset_m: f64::NEG_INFINITY,
                })
                .collect(),
            last_position: None,
            path_length_m: 0.0,
            planner: PlannerStats::default(),
            planner_times_us: Vec::new(),
        }
    }

    /// Records the vehicle position at a physics step.
    pub fn vehicle_position(&mut self, p: [f64; 3]) {
        if let Some(q) = self.last_position {
            self.path_length_m += dist(p, q);
        }
        self.last_position = Some(p);
        for w in &mut self.waypoints {
            w.closest_m = w.closest_m.min(dist(p, w.position));
        }
    }

    /// Records the clearance to target index `i` (order of `targets` in [`Self::new`]).
    pub fn clearance(&mut self, i: usize, time_s: f64, clearance_m: f64) {
        if let Some(c) = self.clearances.get_mut(i)
            && clearance_m < c.min_m
        {
            c.min_m = clearance_m;
            c.at_s = time_s;
        }
    }

    /// Records the vehicle relative to pass-judged obstacle `i`: horizontal
    /// distance (m) and `z_vehicle − z_obstacle` (m).
    pub fn pass_sample(&mut self, i: usize, horizontal_m: f64, depth_offset_m: f64) {
        if let Some(p) = self.passes.get_mut(i)
            && horizontal_m <= p.radius_m
        {
            p.came_over_or_under = true;
            p.min_depth_offset_m = p.min_depth_offset_m.min(depth_offset_m);
            p.max_depth_offset_m = p.max_depth_offset_m.max(depth_offset_m);
        }
    }

    /// Records that mission waypoint `index` was reached at `time_s`.
    pub fn waypoint_reached(&mut self, index: usize, time_s: f64) {
        if let Some(w) = self.waypoints.get_mut(index)
            && w.reached_at_s.is_none()
        {
            w.reached_at_s = Some(time_s);
        }
    }

    /// Records that the next mission waypoint, `*reached`, was reached at `time_s`;
    /// advances `*reached` and returns the event text.
    pub fn mark_reached(
        &mut self,
        reached: &mut usize,
        mission: &[[f64; 3]],
        time_s: f64,
    ) -> String {
        let i = *reached;
        self.waypoint_reached(i, time_s);
        *reached += 1;
        format!(
            "waypoint {} of {} reached at {:?}",
            i + 1,
            mission.len(),
            mission.get(i).copied().unwrap_or_default()
        )
    }

    /// Records the start of a contact.
    pub fn collision(&mut self, time_s: f64, other: &str) {
        self.collisions.push(CollisionRecord {
            time_s,
            other: other.to_string(),
        });
    }

    /// Records one planner update's wall time (µs).
    pub fn planner_time(&mut self, us: f64) {
        self.planner_times_us.push(us);
    }

    /// Number of waypoints reached so far.
    pub fn reached(&self) -> usize {
        self.waypoints
            .iter()
            .filter(|w| w.reached_at_s.is_some())
            .count()
    }

    /// Finishes: evaluates the expectations and returns the metrics and the timing.
    pub fn finish(
        mut self,
        world: &str,
        seed: u64,
        duration_s: f64,
        expectations: &[ExpectEntry],
        wall_time_s: f64,
    ) -> (RunMetrics, Timing) {
        let mission_complete = self.waypoints.iter().all(|w| w.reached_at_s.is_some());
        let mission_time_s = if mission_complete {
            self.waypoints
                .iter()
                .filter_map(|w| w.reached_at_s)
                .reduce(f64::max)
        } else {
            None
        };
        for c in &mut self.clearances {
            if !c.min_m.is_finite() {
                c.min_m = f64::MAX;
            }
        }
        for w in &mut self.waypoints {
            if !w.closest_m.is_finite() {
                w.closest_m = f64::MAX;
            }
        }
        let mut m = RunMetrics {
            world: world.to_string(),
            seed,
            duration_s,
            mission_complete,
            mission_time_s,
            waypoints: self.waypoints,
            clearances: self.clearances,
            collisions: self.collisions,
            passes: self.passes,
            path_length_m: self.path_length_m,
            planner: self.planner,
            expectations: Vec::new(),
            passed: true,
        };
        m.expectations = expectations.iter().map(|e| evaluate(e, &m)).collect();
        m.passed = m.expectations.iter().all(|e| e.passed);
        let mut times = self.planner_times_us;
        times.sort_by(f64::total_cmp);
        let timing = Timing {
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                duration_s / wall_time_s
            } else {
                f64::INFINITY
            },
            planner_median_us: times.get(times.len() / 2).copied().unwrap_or(0.0),
            planner_max_us: times.last().copied().unwrap_or(0.0),
        };
        (m, timing)
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// What one expectation measured: the raw verdict, before a known failure is applied.
struct Verdict {
    expectation: String,
    passed: bool,
    measured: String,
}

/// Evaluates one `[[expect]]` entry against finished metrics: whether it held and, for a
/// `known_failure`, whether it failed as the world says it does (see [`ExpectationResult`]).
pub fn evaluate(entry: &ExpectEntry, m: &RunMetrics) -> ExpectationResult {
    let v = verdict(&entry.expectation, m);
    let known = entry.known_failure.clone();
    ExpectationResult {
        expectation: v.expectation,
        passed: v.passed != known.is_some(),
        held: v.passed,
        measured: v.measured,
        known_failure: known,
    }
}

/// Evaluates one expectation against finished metrics.
fn verdict(e: &Expectation, m: &RunMetrics) -> Verdict {
    match e {
        Expectation::AllWaypointsReached {} => {
            let reached = m
                .waypoints
                .iter()
                .filter(|w| w.reached_at_s.is_some())
                .count();
            let missed: Vec<String> = m
                .waypoints
                .iter()
                .filter(|w| w.reached_at_s.is_none())
                .map(|w| format!("#{} (closest {:.2} m)", w.index + 1, w.closest_m))
                .collect();
            Verdict {
                expectation: "all waypoints reached".into(),
                passed: reached == m.waypoints.len(),
                measured: if missed.is_empty() {
                    format!("{reached}/{} reached", m.waypoints.len())
                } else {
                    format!(
                        "{reached}/{} reached; missed {}",
                        m.waypoints.len(),
                        missed.join(", ")
                    )
                },
            }
        }
        Expectation::NoCollision {} => Verdict {
            expectation: "no collision".into(),
            passed: m.collisions.is_empty(),
            measured: match m.collisions.first() {
                None => "no contact".into(),
                Some(c) => format!(
                    "{} contact(s); first with `{}` at t = {:.2} s",
                    m.collisions.len(),
                    c.other,
                    c.time_s
                ),
            },
        },
        Expectation::MinClearance { target, at_least_m } => {
            let found: Vec<&ClearanceMetric> = if target == "any" {
                m.clearances
                    .iter()
                    .filter(|c| c.target != "seafloor" && c.target != "surface")
                    .collect()
            } else {
                m.clearances
                    .iter()
                    .filter(|c| &c.target == target)
                    .collect()
            };
            let worst = found.iter().min_by(|a, b| a.min_m.total_cmp(&b.min_m));
            match worst {
                Some(c) => Verdict {
                    expectation: format!("clearance to `{target}` ≥ {at_least_m:.2} m"),
                    passed: c.min_m >= *at_least_m,
                    measured: format!(
                        "min {:.3} m to `{}` at t = {:.2} s",
                        c.min_m, c.target, c.at_s
                    ),
                },
                None => Verdict {
                    expectation: format!("clearance to `{target}` ≥ {at_least_m:.2} m"),
                    passed: false,
                    measured: format!("`{target}` was not measured"),
                },
            }
        }
        Expectation::PassesBelow { obstacle, .. } => pass_result(m, obstacle, true),
        Expectation::PassesAbove { obstacle, .. } => pass_result(m, obstacle, false),
        Expectation::TimeLimit { at_most_s } => Verdict {
            expectation: format!("mission done within {at_most_s:.1} s"),
            passed: m.mission_time_s.is_some_and(|t| t <= *at_most_s),
            measured: match m.mission_time_s {
                Some(t) => format!("done at {t:.2} s"),
                None => format!("not done after {:.2} s", m.duration_s),
            },
        },
    }
}

fn pass_result(m: &RunMetrics, obstacle: &str, below: bool) -> Verdict {
    let word = if below { "below" } else { "above" };
    let expectation = format!("passes {word} `{obstacle}`");
    let Some(p) = m.passes.iter().find(|p| p.obstacle == obstacle) else {
        return Verdict {
            expectation,
            passed: false,
            measured: format!("`{obstacle}` was not tracked"),
        };
    };
    if !p.came_over_or_under {
        return Verdict {
            expectation,
            passed: false,
            measured: format!(
                "never within {:.2} m horizontally of `{obstacle}`",
                p.radius_m
            ),
        };
    }
    if below {
        Verdict {
            expectation,
            passed: p.min_depth_offset_m > 0.0,
            measured: format!(
                "while within {:.2} m horizontally, the vehicle was {:.2} m to {:.2} m below its centre",
                p.radius_m, p.min_depth_offset_m, p.max_depth_offset_m
            ),
        }
    } else {
        Verdict {
            expectation,
            passed: p.max_depth_offset_m < 0.0,
            measured: format!(
                "while within {:.2} m horizontally, the vehicle was {:.2} m to {:.2} m above its centre",
                p.radius_m, -p.max_depth_offset_m, -p.min_depth_offset_m
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expectations_report_measured_values() {
        let mut r = MetricsRecorder::new(
            &[[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            &["O1".to_string()],
            &[("O1".to_string(), 2.0)],
        );
        r.vehicle_position([0.0, 0.0, 0.0]);
        r.vehicle_position([1.0, 0.0, 0.0]);
        r.waypoint_reached(0, 3.0);
        r.clearance(0, 1.0, 0.7);
        r.clearance(0, 2.0, 0.4);
        r.pass_sample(0, 1.0, 0.5);
        r.pass_sample(0, 3.0, -5.0); // outside the radius: ignored
        let exps = vec![
            Expectation::AllWaypointsReached {},
            Expectation::MinClearance {
                target: "O1".into(),
                at_least_m: 0.5,
            },
            Expectation::PassesBelow {
                obstacle: "O1".into(),
                margin_m: None,
            },
            Expectation::NoCollision {},
        ];
        let exps: Vec<ExpectEntry> = exps.into_iter().map(ExpectEntry::from).collect();
        let (m, _) = r.finish("w", 1, 10.0, &exps, 0.1);
        assert_eq!(m.path_length_m, 1.0);
        assert!(!m.expectations[0].passed);
        assert!(m.expectations[0].measured.contains("missed #2"));
        assert!(!m.expectations[1].passed);
        assert!(m.expectations[1].measured.contains("0.400"));
        assert!(m.expectations[2].passed);
        assert!(m.expectations[3].passed);
        assert!(!m.passed);
    }

    #[test]
    fn a_known_failure_passes_only_while_it_fails() {
        let mut r = MetricsRecorder::new(&[[1.0, 0.0, 0.0]], &["O1".to_string()], &[]);
        r.clearance(0, 1.0, 0.4);
        let entry = |at_least_m: f64| ExpectEntry {
            known_failure: Some("documented".into()),
            expectation: Expectation::MinClearance {
                target: "O1".into(),
                at_least_m,
            },
        };
        // Fails as documented: the world's outcome is as stated.
        let (m, _) = r.clone().finish("w", 1, 1.0, &[entry(0.5)], 0.1);
        let e = &m.expectations[0];
        assert!(!e.held && e.passed && m.passed, "{e:?}");
        // Starts to hold: flagged, so the world and its docs get updated.
        let (m, _) = r.finish("w", 1, 1.0, &[entry(0.3)], 0.1);
        let e = &m.expectations[0];
        assert!(e.held && !e.passed && !m.passed, "{e:?}");
    }
}
