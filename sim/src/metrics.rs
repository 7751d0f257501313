//! What a run measured, and whether its expectations held.
//!
//! Clearances are from the vehicle's centre (its body origin) to the exact
//! surface of the obstacle, the net, the seafloor or the sea surface, sampled
//! at every physics step: they are the quantities of the paper's Figs. 5, 7,
//! 15 and 18. Collisions are Rapier contacts between the vehicle's collider
//! and anything else.
//!
//! Waypoints are judged on the **true** position (issue 10 §1.2). The vehicle
//! pops a waypoint when its own navigation (the EKF estimate in field worlds,
//! the truth elsewhere) is within the acceptance radius, as a real vehicle
//! must; a waypoint counts as *reached* only if the true position came within
//! the acceptance radius from when it became the vehicle's target until the
//! vehicle popped the *next* one (or the run ended): a vehicle that pops a
//! waypoint a little early on its estimate and passes it on the way to the next
//! one did visit it; one that turns away short of it did not. Both are
//! reported: [`WaypointMetric::reached_at_s`] (truth) and
//! [`WaypointMetric::popped_at_s`] (the vehicle's own decision), with the
//! estimation error at the pop.
//!
//! Moving obstacles (issue 12 §4) get three more measures, in [`DynamicMetrics`]: the
//! clearance relative to d_safe (Eq. 19) with the planner's growth of the obstacles by the
//! vehicle's bounding radius (Eq. 4) added back, the minimum time to collision, and the
//! episodes in which the band reported a predicted conflict it could not resolve
//! (`Degraded(PredictedConflict)`), from when it appeared to when it cleared.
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
    /// When the true position first came within the acceptance radius, from when
    /// this became the vehicle's target until the next waypoint was popped (s);
    /// `None` = not reached.
    pub reached_at_s: Option<f64>,
    /// When the vehicle popped it on its own navigation estimate (s), if it did.
    pub popped_at_s: Option<f64>,
    /// Distance from the true position to the waypoint when it was popped (m).
    pub true_distance_at_pop_m: Option<f64>,
    /// Distance from the navigation estimate to the true position when it was popped (m).
    pub estimate_error_at_pop_m: Option<f64>,
    /// Closest the vehicle (true position) came from when this became its target
    /// until the next waypoint was popped (m).
    pub closest_as_target_m: f64,
    /// Closest the vehicle (true position) came over the whole run (m).
    pub closest_m: f64,
}

/// Navigation error: the estimate the vehicle steered by against the truth,
/// sampled at every GNC step (all zeros when the truth is fed back).
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct EstimationMetric {
    /// GNC steps sampled.
    pub samples: u64,
    /// Mean horizontal error `|(x̂, ŷ) − (x, y)|` (m).
    pub mean_horizontal_m: f64,
    /// RMS horizontal error (m).
    pub rms_horizontal_m: f64,
    /// Largest horizontal error (m).
    pub max_horizontal_m: f64,
    /// Mean absolute depth error (m).
    pub mean_depth_m: f64,
}

/// How well the low-level controller tracked its reference (true velocity and
/// heading against the reference models' `ν_d`, `ψ_d`), at every GNC step of
/// closed-loop control.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct TrackingMetric {
    /// GNC steps sampled.
    pub samples: u64,
    /// RMS of `u − u_d` (m/s).
    pub u_rms_m_s: f64,
    /// RMS of `v − v_d` (m/s).
    pub v_rms_m_s: f64,
    /// RMS of `w − w_d` (m/s).
    pub w_rms_m_s: f64,
    /// RMS of `ψ − ψ_d`, wrapped (deg).
    pub psi_rms_deg: f64,
}

/// The smallest clearance to one target.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClearanceMetric {
    /// Obstacle name, net pen name (`net` for `[net_pen]`), `seafloor` or `surface`.
    pub target: String,
    /// Smallest clearance over the run (m); negative means penetration.
    pub min_m: f64,
    /// When it happened (s).
    pub at_s: f64,
}

/// One episode of `BandStatus::Degraded(DegradedReason::PredictedConflict)`: the
/// velocity-aware band saw a bubble inside d_safe of an obstacle's swept volume (or a
/// segment touching one) that its relaxation could not resolve.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConflictEpisode {
    /// The first planner update with the conflict (s).
    pub start_s: f64,
    /// The first later update without it (s); `None` if it lasted to the end of the run.
    pub end_s: Option<f64>,
}

/// Closeness to the obstacles in time and relative to d_safe (issue 12 §4).
///
/// Over the world's obstacles only (not the net, the seafloor or the surface), from the
/// true vehicle centre to each obstacle's exact surface at every physics step:
///
/// * the *margin to d_safe* is `clearance − growth − d_safe`, where `growth` is
///   `[vehicle] clearance_radius_m` (the planner's configuration-space growth, Eq. 4) and
///   `d_safe` the band's (Eq. 19): what the band promises to keep, measured on the truth;
///   negative means d_safe was broken;
/// * the *time to collision* is the first-order τ = d / (−ḋ) while the clearance `d` to
///   an obstacle shrinks (ḋ the backward difference over one physics step; 0 once `d ≤ 0`):
///   how soon the vehicle would touch it if both kept their current closing speed. It
///   holds for every shape, since `d` is the exact distance.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DynamicMetrics {
    /// The band's d_safe (m, Eq. 19).
    pub d_safe_m: f64,
    /// The planner's growth of every obstacle (m, `clearance_radius_m`, Eq. 4).
    pub growth_m: f64,
    /// Smallest `clearance − growth − d_safe` over the obstacles (m); `None` without
    /// obstacles.
    pub min_margin_to_d_safe_m: Option<f64>,
    /// The obstacle and the time of that smallest margin.
    pub min_margin_target: Option<String>,
    /// When it happened (s).
    pub min_margin_at_s: Option<f64>,
    /// Simulated time during which some obstacle was inside d_safe (s).
    pub time_inside_d_safe_s: f64,
    /// Smallest time to collision over the obstacles while closing (s); `None` if the
    /// vehicle never closed on one.
    pub min_time_to_collision_s: Option<f64>,
    /// The obstacle of that smallest time to collision.
    pub min_time_to_collision_target: Option<String>,
    /// When it happened (s).
    pub min_time_to_collision_at_s: Option<f64>,
    /// Predicted-conflict episodes, in time order.
    pub predicted_conflicts: Vec<ConflictEpisode>,
}

impl DynamicMetrics {
    /// One line for `seaband run`'s summary (`None` in a world without obstacles).
    pub fn summary_line(&self) -> Option<String> {
        let margin = self.min_margin_to_d_safe_m?;
        let ttc = match (
            self.min_time_to_collision_s,
            &self.min_time_to_collision_target,
        ) {
            (Some(t), Some(o)) => format!("{t:.1} s (`{o}`)"),
            _ => "never closing".into(),
        };
        let open = self
            .predicted_conflicts
            .iter()
            .filter(|e| e.end_s.is_none())
            .count();
        Some(format!(
            "d_safe       margin min {margin:+.2} m (`{}` at {:.1} s), inside d_safe {:.1} s; \
             time to collision min {ttc}; predicted conflicts {}{}",
            self.min_margin_target.as_deref().unwrap_or(""),
            self.min_margin_at_s.unwrap_or(0.0),
            self.time_inside_d_safe_s,
            self.predicted_conflicts.len(),
            if open > 0 { " (open at the end)" } else { "" }
        ))
    }
}

/// A contact between the vehicle and something.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CollisionRecord {
    /// When it started (s).
    pub time_s: f64,
    /// What the vehicle touched.
    pub other: String,
}

/// A fault that took effect during the run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FaultRecord {
    /// When it took effect (s).
    pub time_s: f64,
    /// Its `kind` in the world file.
    pub kind: String,
    /// What happened.
    pub text: String,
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
    /// Updates the stuck detector flagged (issue 13 §1).
    pub stuck: u64,
    /// Reseeds of the band along a global path (issue 13 §2).
    pub reseeds: u64,
    /// Updates with the band held on a global path (the fallback's relapse rule).
    pub held: u64,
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
    /// Whether every waypoint was reached (true position).
    pub mission_complete: bool,
    /// When the last waypoint was reached (s, true position).
    pub mission_time_s: Option<f64>,
    /// Waypoints the vehicle popped on its own estimate.
    pub waypoints_popped: usize,
    /// Waypoints.
    pub waypoints: Vec<WaypointMetric>,
    /// Smallest clearance to each target.
    pub clearances: Vec<ClearanceMetric>,
    /// Contacts.
    pub collisions: Vec<CollisionRecord>,
    /// Faults that took effect (world `[[faults]]`, issue 16).
    pub faults: Vec<FaultRecord>,
    /// Vertical passes of named obstacles.
    pub passes: Vec<PassMetric>,
    /// Distance travelled (m).
    pub path_length_m: f64,
    /// Planner statistics.
    pub planner: PlannerStats,
    /// Navigation error of the estimate the vehicle steered by.
    pub estimation: EstimationMetric,
    /// Velocity and heading tracking of the low-level controller.
    pub tracking: TrackingMetric,
    /// Time to collision, clearance relative to d_safe, predicted conflicts (issue 12 §4).
    pub dynamic: DynamicMetrics,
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
    acceptance_radius: f64,
    /// The vehicle's current target (waypoints popped so far).
    target: usize,
    /// Sums for [`EstimationMetric`]: n, Σe_h, Σe_h², max e_h, Σ|e_z|.
    est: (u64, f64, f64, f64, f64),
    /// Sums for [`TrackingMetric`]: n, Σe² for u, v, w, ψ.
    trk: (u64, [f64; 4]),
    clearances: Vec<ClearanceMetric>,
    collisions: Vec<CollisionRecord>,
    faults: Vec<FaultRecord>,
    passes: Vec<PassMetric>,
    last_position: Option<[f64; 3]>,
    path_length_m: f64,
    /// Planner statistics (updated by the loop).
    pub planner: PlannerStats,
    /// Planner update wall times (µs), in fixed memory (a 24 h soak makes 864 000).
    planner_times_us: seaband_gnc::DurationHistogram,
    /// Time to collision, margins to d_safe and conflicts, being accumulated.
    dynamic: DynamicMetrics,
    /// How many of the first clearance targets are obstacles (see [`Self::d_safe_reference`]).
    obstacle_targets: usize,
    /// The previous clearance sample of each obstacle target: `(t, d)`.
    last_obstacle_sample: Vec<Option<(f64, f64)>>,
    /// The last physics instant at which some obstacle was inside d_safe (counted once).
    inside_d_safe_at: Option<f64>,
}

impl MetricsRecorder {
    /// A recorder for the unrolled mission `waypoints` with the acceptance
    /// radius `acceptance_radius` (m), clearance `targets` and vertical-pass
    /// judgements `(obstacle, radius_m)`.
    pub fn new(
        waypoints: &[[f64; 3]],
        acceptance_radius: f64,
        targets: &[String],
        passes: &[(String, f64)],
    ) -> Self {
        Self {
            acceptance_radius,
            target: 0,
            est: (0, 0.0, 0.0, 0.0, 0.0),
            trk: (0, [0.0; 4]),
            waypoints: waypoints
                .iter()
                .enumerate()
                .map(|(index, p)| WaypointMetric {
                    index,
                    position: *p,
                    reached_at_s: None,
                    popped_at_s: None,
                    true_distance_at_pop_m: None,
                    estimate_error_at_pop_m: None,
                    closest_as_target_m: f64::INFINITY,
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
            faults: Vec::new(),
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
            planner_times_us: seaband_gnc::DurationHistogram::new(),
            dynamic: DynamicMetrics {
                d_safe_m: 0.0,
                growth_m: 0.0,
                min_margin_to_d_safe_m: None,
                min_margin_target: None,
                min_margin_at_s: None,
                time_inside_d_safe_s: 0.0,
                min_time_to_collision_s: None,
                min_time_to_collision_target: None,
                min_time_to_collision_at_s: None,
                predicted_conflicts: Vec::new(),
            },
            obstacle_targets: 0,
            last_obstacle_sample: Vec::new(),
            inside_d_safe_at: None,
        }
    }

    /// Says that the first `obstacle_targets` clearance targets (of `targets` in
    /// [`Self::new`]) are obstacles the band keeps `d_safe_m` from (Eq. 19) after growing
    /// them by `growth_m` (Eq. 4): their clearances then also feed the time to collision
    /// and the margin to d_safe of [`DynamicMetrics`]. Without this call those stay empty.
    pub fn d_safe_reference(&mut self, d_safe_m: f64, growth_m: f64, obstacle_targets: usize) {
        self.dynamic.d_safe_m = d_safe_m;
        self.dynamic.growth_m = growth_m;
        self.obstacle_targets = obstacle_targets.min(self.clearances.len());
        self.last_obstacle_sample = vec![None; self.obstacle_targets];
    }

    /// Records one planner update's status at `time_s`; returns the event text when a
    /// predicted conflict (`Degraded(PredictedConflict)`) appears or clears.
    pub fn planner_status(
        &mut self,
        time_s: f64,
        status: &seaband_planner::BandStatus,
    ) -> Option<String> {
        use seaband_planner::{BandStatus, DegradedReason};
        let conflict = matches!(
            status,
            BandStatus::Degraded(DegradedReason::PredictedConflict)
        );
        let episodes = &mut self.dynamic.predicted_conflicts;
        let open = episodes.last().is_some_and(|e| e.end_s.is_none());
        match (conflict, open) {
            (true, false) => {
                episodes.push(ConflictEpisode {
                    start_s: time_s,
                    end_s: None,
                });
                Some("predicted conflict: the band cannot keep d_safe from a moving obstacle's swept volume".into())
            }
            (false, true) => {
                let e = episodes.last_mut()?;
                e.end_s = Some(time_s);
                Some(format!(
                    "predicted conflict cleared after {:.2} s",
                    time_s - e.start_s
                ))
            }
            _ => None,
        }
    }

    /// Records the true vehicle position at time `time_s` (every physics step).
    /// The current target counts as reached the first time this position is
    /// within the acceptance radius.
    pub fn vehicle_position(&mut self, time_s: f64, p: [f64; 3]) {
        if let Some(q) = self.last_position {
            self.path_length_m += dist(p, q);
        }
        self.last_position = Some(p);
        for w in &mut self.waypoints {
            w.closest_m = w.closest_m.min(dist(p, w.position));
        }
        let r = self.acceptance_radius;
        // The current target and the one popped last (until the next pop).
        for i in self.target.saturating_sub(1)..=self.target {
            if let Some(w) = self.waypoints.get_mut(i) {
                let d = dist(p, w.position);
                w.closest_as_target_m = w.closest_as_target_m.min(d);
                if d <= r && w.reached_at_s.is_none() {
                    w.reached_at_s = Some(time_s);
                }
            }
        }
    }

    /// Records the navigation estimate `estimate` against the true position
    /// `truth` (m, NED) at a GNC step.
    pub fn estimate_sample(&mut self, estimate: [f64; 3], truth: [f64; 3]) {
        let eh = (estimate[0] - truth[0]).hypot(estimate[1] - truth[1]);
        let e = &mut self.est;
        e.0 += 1;
        e.1 += eh;
        e.2 += eh * eh;
        e.3 = e.3.max(eh);
        e.4 += (estimate[2] - truth[2]).abs();
    }

    /// Records one GNC step's tracking errors `[u − u_d, v − v_d, w − w_d, ψ − ψ_d]`
    /// (m/s ×3, rad, the heading error wrapped).
    pub fn tracking_sample(&mut self, error: [f64; 4]) {
        self.trk.0 += 1;
        for (s, e) in self.trk.1.iter_mut().zip(error) {
            *s += e * e;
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
        if i < self.obstacle_targets {
            self.obstacle_sample(i, time_s, clearance_m);
        }
    }

    /// The [`DynamicMetrics`] part of a clearance sample of obstacle target `i`.
    fn obstacle_sample(&mut self, i: usize, time_s: f64, d: f64) {
        let name = &self.clearances[i].target;
        let dm = &mut self.dynamic;
        let margin = d - dm.growth_m - dm.d_safe_m;
        if dm.min_margin_to_d_safe_m.is_none_or(|m| margin < m) {
            dm.min_margin_to_d_safe_m = Some(margin);
            dm.min_margin_target = Some(name.clone());
            dm.min_margin_at_s = Some(time_s);
        }
        let previous = self.last_obstacle_sample[i].replace((time_s, d));
        let Some((t0, d0)) = previous else { return };
        let dt = time_s - t0;
        if margin < 0.0 && dt > 0.0 && self.inside_d_safe_at != Some(time_s) {
            dm.time_inside_d_safe_s += dt;
            self.inside_d_safe_at = Some(time_s);
        }
        // τ = d / (−ḋ) while closing; 0 once touching.
        let ttc = if d <= 0.0 {
            Some(0.0)
        } else if dt > 0.0 && d < d0 {
            Some(d * dt / (d0 - d))
        } else {
            None
        };
        if let Some(ttc) = ttc
            && dm.min_time_to_collision_s.is_none_or(|m| ttc < m)
        {
            dm.min_time_to_collision_s = Some(ttc);
            dm.min_time_to_collision_target = Some(name.clone());
            dm.min_time_to_collision_at_s = Some(time_s);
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

    /// Records that the vehicle popped mission waypoint `index` at `time_s`
    /// with its navigation estimate at `estimate` and the truth at `truth`
    /// (m, NED); the next waypoint becomes its target.
    pub fn waypoint_popped(
        &mut self,
        index: usize,
        time_s: f64,
        estimate: [f64; 3],
        truth: [f64; 3],
    ) {
        if let Some(w) = self.waypoints.get_mut(index)
            && w.popped_at_s.is_none()
        {
            w.popped_at_s = Some(time_s);
            w.true_distance_at_pop_m = Some(dist(truth, w.position));
            w.estimate_error_at_pop_m = Some(dist(estimate, truth));
        }
        self.target = self.target.max(index + 1);
    }

    /// Records that the vehicle popped the next mission waypoint, `*reached`,
    /// at `time_s` (navigation estimate `estimate`, truth `truth`); advances
    /// `*reached` and returns the event text.
    pub fn mark_reached(
        &mut self,
        reached: &mut usize,
        mission: &[[f64; 3]],
        time_s: f64,
        estimate: [f64; 3],
        truth: [f64; 3],
    ) -> String {
        let i = *reached;
        self.waypoint_popped(i, time_s, estimate, truth);
        *reached += 1;
        let w = &self.waypoints[i.min(self.waypoints.len().saturating_sub(1))];
        let truth_word = match (w.reached_at_s, w.true_distance_at_pop_m) {
            (Some(_), _) => "truth reached it".to_string(),
            (None, Some(d)) => format!("truth not reached: {d:.2} m away"),
            (None, None) => String::new(),
        };
        format!(
            "waypoint {} of {} popped at {:?} ({truth_word})",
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

    /// Records a fault that took effect (issue 16).
    pub fn fault(&mut self, time_s: f64, kind: &str, text: &str) {
        self.faults.push(FaultRecord {
            time_s,
            kind: kind.to_string(),
            text: text.to_string(),
        });
    }

    /// Records one planner update's wall time (µs).
    pub fn planner_time(&mut self, us: f64) {
        self.planner_times_us.record(us);
    }

    /// Number of waypoints reached so far (true position).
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
            if !w.closest_as_target_m.is_finite() {
                w.closest_as_target_m = f64::MAX;
            }
        }
        let waypoints_popped = self
            .waypoints
            .iter()
            .filter(|w| w.popped_at_s.is_some())
            .count();
        let (n, sum, sum2, max, sum_z) = self.est;
        let estimation = if n > 0 {
            let k = n as f64;
            EstimationMetric {
                samples: n,
                mean_horizontal_m: sum / k,
                rms_horizontal_m: (sum2 / k).sqrt(),
                max_horizontal_m: max,
                mean_depth_m: sum_z / k,
            }
        } else {
            EstimationMetric::default()
        };
        let (n, s2) = self.trk;
        let tracking = if n > 0 {
            let rms = |i: usize| (s2[i] / n as f64).sqrt();
            TrackingMetric {
                samples: n,
                u_rms_m_s: rms(0),
                v_rms_m_s: rms(1),
                w_rms_m_s: rms(2),
                psi_rms_deg: rms(3).to_degrees(),
            }
        } else {
            TrackingMetric::default()
        };
        let mut m = RunMetrics {
            world: world.to_string(),
            seed,
            duration_s,
            mission_complete,
            mission_time_s,
            waypoints_popped,
            waypoints: self.waypoints,
            clearances: self.clearances,
            collisions: self.collisions,
            faults: self.faults,
            passes: self.passes,
            path_length_m: self.path_length_m,
            planner: self.planner,
            estimation,
            tracking,
            dynamic: self.dynamic,
            expectations: Vec::new(),
            passed: true,
        };
        m.expectations = expectations.iter().map(|e| evaluate(e, &m)).collect();
        m.passed = m.expectations.iter().all(|e| e.passed);
        let times = &self.planner_times_us;
        let timing = Timing {
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                duration_s / wall_time_s
            } else {
                f64::INFINITY
            },
            // Within 0.5 % (a log-bucket histogram); the maximum is exact.
            planner_median_us: times.median().unwrap_or(0.0),
            planner_max_us: times.max().unwrap_or(0.0),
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
                .map(|w| {
                    let popped = match w.popped_at_s {
                        Some(t) => format!(", popped on the estimate at {t:.1} s"),
                        None => String::new(),
                    };
                    if w.closest_as_target_m < f64::MAX {
                        format!(
                            "#{} (closest {:.2} m before the next pop{popped})",
                            w.index + 1,
                            w.closest_as_target_m
                        )
                    } else {
                        format!("#{} (never the target)", w.index + 1)
                    }
                })
                .collect();
            let popped = format!(
                "{}/{} popped on the estimate",
                m.waypoints_popped,
                m.waypoints.len()
            );
            Verdict {
                expectation: "all waypoints reached (true position)".into(),
                passed: reached == m.waypoints.len(),
                measured: if missed.is_empty() {
                    format!("{reached}/{} reached; {popped}", m.waypoints.len())
                } else {
                    format!(
                        "{reached}/{} reached; {popped}; missed {}",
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
        Expectation::EstimationError { at_most_m } => Verdict {
            expectation: format!("horizontal estimation error ≤ {at_most_m:.2} m"),
            passed: m.estimation.samples > 0 && m.estimation.max_horizontal_m <= *at_most_m,
            measured: if m.estimation.samples == 0 {
                "no estimate was made (no EKF)".into()
            } else {
                format!(
                    "max {:.3} m, rms {:.3} m over {} samples",
                    m.estimation.max_horizontal_m,
                    m.estimation.rms_horizontal_m,
                    m.estimation.samples
                )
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
            0.5,
            &["O1".to_string()],
            &[("O1".to_string(), 2.0)],
        );
        r.vehicle_position(0.0, [0.0, 0.0, 0.0]);
        r.vehicle_position(1.0, [1.0, 0.0, 0.0]);
        r.waypoint_popped(0, 1.0, [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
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
        assert_eq!(m.waypoints[0].reached_at_s, Some(1.0));
    }

    /// Issue 10 §1.2: a waypoint the vehicle popped on a wrong estimate is not
    /// reached unless the true position came within the acceptance radius before
    /// the next waypoint was popped; passing it later does not count.
    #[test]
    fn waypoints_are_judged_on_the_true_position() {
        let wps = [[10.0, 0.0, 0.0], [20.0, 0.0, 0.0], [30.0, 0.0, 0.0]];
        let mut r = MetricsRecorder::new(&wps, 1.0, &[], &[]);
        // The estimate says 10 m, the truth is at 8 m: popped, not reached.
        r.vehicle_position(1.0, [8.0, 0.0, 0.0]);
        r.waypoint_popped(0, 1.0, [10.0, 0.0, 0.0], [8.0, 0.0, 0.0]);
        // The truth turns away, then the next waypoint is popped (truth 0.5 m off).
        r.vehicle_position(2.0, [8.0, 5.0, 0.0]);
        r.vehicle_position(3.0, [19.5, 0.0, 0.0]);
        r.waypoint_popped(1, 3.0, [20.0, 0.0, 0.0], [19.5, 0.0, 0.0]);
        // Back through waypoint 1 after that: too late for it.
        r.vehicle_position(4.0, [10.0, 0.0, 0.0]);
        // Waypoint 3 is popped early; the truth passes through it afterwards,
        // before any further pop: reached.
        r.vehicle_position(5.0, [29.0, 0.5, 0.0]);
        r.waypoint_popped(2, 5.0, [30.0, 0.4, 0.0], [29.0, 0.5, 0.0]);
        r.vehicle_position(6.0, [30.0, 0.5, 0.0]);
        let (m, _) = r.finish(
            "w",
            1,
            3.0,
            &[
                Expectation::AllWaypointsReached {}.into(),
                Expectation::TimeLimit { at_most_s: 10.0 }.into(),
            ],
            0.0,
        );
        let w0 = &m.waypoints[0];
        assert_eq!(w0.popped_at_s, Some(1.0));
        assert_eq!(w0.reached_at_s, None);
        assert_eq!(w0.true_distance_at_pop_m, Some(2.0));
        assert_eq!(w0.estimate_error_at_pop_m, Some(2.0));
        assert_eq!(w0.closest_as_target_m, 2.0);
        assert_eq!(w0.closest_m, 0.0);
        assert_eq!(m.waypoints[1].reached_at_s, Some(3.0));
        assert!(m.waypoints[2].true_distance_at_pop_m.unwrap() > 1.0);
        assert_eq!(m.waypoints[2].reached_at_s, Some(6.0));
        assert_eq!(m.waypoints_popped, 3);
        assert!(!m.mission_complete);
        assert!(!m.expectations[0].passed, "{:?}", m.expectations[0]);
        assert!(
            m.expectations[0]
                .measured
                .contains("2/3 reached; 3/3 popped")
        );
        assert!(
            !m.expectations[1].passed,
            "the mission is not done on the truth"
        );
    }

    #[test]
    fn a_known_failure_passes_only_while_it_fails() {
        let mut r = MetricsRecorder::new(&[[1.0, 0.0, 0.0]], 1.0, &["O1".to_string()], &[]);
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

    /// Issue 12 §4: a vehicle closing at 0.5 m/s on an obstacle 3 m away, then backing
    /// off: τ = d / (−ḋ) at its smallest, the margin to d_safe with the growth added back,
    /// the time spent inside d_safe; the net and the surface do not count.
    #[test]
    fn time_to_collision_and_margin_to_d_safe() {
        let targets = ["O1".to_string(), "surface".to_string()];
        let mut r = MetricsRecorder::new(&[[9.0, 0.0, 0.0]], 1.0, &targets, &[]);
        r.d_safe_reference(0.3, 0.6, 1);
        let dt = 0.01;
        // Closing from 3 m to 0.7 m (0.2 m inside d_safe + growth = 0.9 m), then opening.
        let mut t = 0.0;
        let mut d = 3.0;
        while d > 0.7 + 1e-9 {
            r.clearance(0, t, d);
            r.clearance(1, t, 0.01); // the surface: no time to collision from it
            t += dt;
            d -= 0.5 * dt;
        }
        let turn = t;
        for _ in 0..100 {
            r.clearance(0, t, d);
            t += dt;
            d += 0.5 * dt;
        }
        let (m, _) = r.finish("w", 1, t, &[], 0.1);
        let dm = &m.dynamic;
        // Smallest τ is at the last closing sample, d = 0.7 m: 0.7 / 0.5 s.
        let ttc = dm.min_time_to_collision_s.unwrap();
        assert!((ttc - 0.7 / 0.5).abs() < 1e-6, "τ = {ttc}");
        assert_eq!(dm.min_time_to_collision_target.as_deref(), Some("O1"));
        let margin = dm.min_margin_to_d_safe_m.unwrap();
        assert!((margin - (0.7 - 0.9)).abs() < 0.006, "margin {margin}");
        assert!((dm.min_margin_at_s.unwrap() - turn).abs() < 0.011);
        // Inside 0.9 m from d = 0.9 down to 0.7 and back: 0.8 m at 0.5 m/s = 0.8 s.
        assert!(
            (dm.time_inside_d_safe_s - 0.8).abs() < 0.03,
            "{}",
            dm.time_inside_d_safe_s
        );
    }

    /// Conflict episodes open on `Degraded(PredictedConflict)` and close on any other
    /// status, with one event text each way; an episode open at the end stays open.
    #[test]
    fn predicted_conflict_episodes() {
        use seaband_planner::{BandStatus, DegradedReason};
        let mut r = MetricsRecorder::new(&[[9.0, 0.0, 0.0]], 1.0, &[], &[]);
        let conflict = BandStatus::Degraded(DegradedReason::PredictedConflict);
        let other = BandStatus::Degraded(DegradedReason::NotConverged);
        assert!(r.planner_status(0.0, &BandStatus::Ok).is_none());
        assert!(r.planner_status(1.0, &conflict).is_some());
        assert!(r.planner_status(1.1, &conflict).is_none());
        let cleared = r.planner_status(2.5, &other).unwrap();
        assert!(cleared.contains("1.50 s"), "{cleared}");
        assert!(r.planner_status(3.0, &conflict).is_some());
        let (m, _) = r.finish("w", 1, 4.0, &[], 0.1);
        let e = &m.dynamic.predicted_conflicts;
        assert_eq!(
            e,
            &vec![
                ConflictEpisode {
                    start_s: 1.0,
                    end_s: Some(2.5)
                },
                ConflictEpisode {
                    start_s: 3.0,
                    end_s: None
                },
            ]
        );
        assert!(m.dynamic.min_time_to_collision_s.is_none());
    }
}
