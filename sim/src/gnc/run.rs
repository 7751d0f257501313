//! [`SimRun`]: one run of a built world, a physics step at a time.
//!
//! `new` sets up the physics, the planner's view of the world, the pilot, the thrusters,
//! the estimator and the metrics; `step` advances one physics step (and, every
//! `gnc_dt`, one GNC step: navigation → obstacles as the planner sees them → the pilot or
//! the external commander → control → telemetry); `finish` closes the recording and
//! judges the expectations. Everything comes from the [`BuiltWorld`]: a run never goes
//! back to the world file.

use std::time::Instant;

use nalgebra::{Vector3, Vector4};
use rapier3d_f64::prelude::{ColliderHandle, RigidBodyHandle};
use seaband_autopilot::{Ekf, EkfState, Measurements, ThrusterHealth, Vector12, wrap_angle};
use seaband_gnc::{
    NavState, ObstacleMirror, Pilot, PilotStatus, Plan, Target, Track, TrackedShape,
};
use seaband_planner::{
    Obstacle, ObstacleId, ObstacleSet, Seafloor, Vec3, pose_from_translation_yaw,
};

use super::scene::{scene_of, snapshot};
use super::watch::{PlannerWatch, SensorWatch};
use super::{
    NET_UPDATE_S, RunError, RunOptions, RunOutput, SeriesRow, arr, ekf_history, nominal_models,
    pilot_config, pilot_error, setup, v3,
};
use crate::build::{BuiltWorld, ControllerChoice, EstimatorChoice};
use crate::environment::Environment;
use crate::external::{ExternalCommand, ExternalSetpoint, ExternalState};
use crate::faults::FaultSchedule;
use crate::hydro::VehicleState;
use crate::metrics::MetricsRecorder;
use crate::physics::{BodyKind, PhysicsConfig, PhysicsWorld, VehicleId};
use crate::scenario::Expectation;
use crate::sensors::{ObstacleTracker, ObstacleTrackerConfig, SensorSuite, TruthState};
use crate::telemetry::{Event, EventLevel, TelemetrySink};
use crate::thrusters::ThrusterSystem;

/// An obstacle in a run: its Rapier body, its tracker, motion and pose now. The planner's
/// view of it is the run's [`ObstacleMirror`] entry under its index (none while a tracker
/// has not seen it, or when the planner does not see it).
pub(super) struct SimObstacle {
    pub(super) name: String,
    pub(super) body: Option<RigidBodyHandle>,
    pub(super) tracker: Option<ObstacleTracker>,
    pub(super) motion: crate::motion::Motion,
    pub(super) shape: seaband_planner::SharedShape,
    pub(super) planner_shape: seaband_planner::SharedShape,
    pub(super) placement: crate::motion::Placement,
}

impl SimObstacle {
    /// Exact signed distance (m) from `p` to the obstacle where it is now.
    pub(super) fn distance(&self, p: &Vec3) -> f64 {
        let pose = pose_from_translation_yaw(v3(self.placement.position), self.placement.yaw);
        signed_distance(&self.shape, &pose, p)
    }
}

/// A net pen in a run: its planner net, its Rapier collider, its last deformed vertices
/// (empty until the first update) and its index among the metrics' clearance targets.
pub(super) struct NetState {
    pub(super) id: Option<ObstacleId>,
    pub(super) collider: Option<ColliderHandle>,
    pub(super) vertices: Vec<[f64; 3]>,
    pub(super) target: usize,
}

impl NetState {
    /// Unsigned distance (m) from `p` to the net's collider as it is now (a net has no
    /// inside).
    pub(super) fn clearance(&self, physics: &PhysicsWorld, p: &Vec3) -> Option<f64> {
        let c = physics.rapier.colliders.get(self.collider?)?;
        Some(signed_distance(c.shared_shape(), c.position(), p).abs())
    }
}

/// Exact signed distance (m) from `p` to a shape at `pose` (negative inside solids).
fn signed_distance(
    shape: &seaband_planner::SharedShape,
    pose: &seaband_planner::Pose,
    p: &Vec3,
) -> f64 {
    let q = parry3d_f64::math::Vector::new(p.x, p.y, p.z);
    let proj = shape.project_point(pose, q, true);
    let d = (proj.point - q).length();
    if proj.is_inside { -d } else { d }
}

/// The run's event log: every event is kept and, with a sink, streamed.
struct EventLog<'a> {
    events: Vec<Event>,
    sink: Option<&'a mut dyn TelemetrySink>,
}

impl EventLog<'_> {
    fn emit(&mut self, time_s: f64, level: EventLevel, kind: &'static str, text: String) {
        let e = Event {
            time_s,
            level,
            kind,
            text,
        };
        if let Some(s) = self.sink.as_deref_mut() {
            s.event(&e);
        }
        self.events.push(e);
    }
}

/// The navigation solution of one GNC step: the EKF's, or the truth.
struct Navigation {
    eta: Vector4<f64>,
    nu: Vector4<f64>,
    /// The EKF's standard deviations (none when the truth is fed back).
    sigma: Option<Vector12>,
}

/// Which clearance target of the metrics is which.
struct Targets {
    /// Per obstacle, its index among the `passes_below`/`passes_above` judgements.
    pass_index: Vec<Option<usize>>,
    seafloor: Option<usize>,
    surface: usize,
}

/// One run of a [`BuiltWorld`]: [`SimRun::new`], then [`SimRun::step`] until it returns
/// `false` (or [`SimRun::run_to_end`]), then [`SimRun::finish`].
///
/// A telemetry sink, an external commander (software in the loop) and a progress
/// callback are attached with [`SimRun::with_sink`], [`SimRun::with_external`] and
/// [`SimRun::with_progress`] before the first step. The run is a pure function of the
/// built world and the seed: the same ones give bit-identical trajectories and metrics.
/// (`'w` is the built world's borrow, `'a` the attachments'.)
pub struct SimRun<'w, 'a> {
    built: &'w BuiltWorld,
    options: RunOptions,
    external: Option<&'a mut dyn ExternalCommand>,
    progress: Option<&'a mut dyn FnMut(f64, f64)>,
    log: EventLog<'a>,
    wall_start: Instant,
    seed: u64,
    dt: f64,
    physics: PhysicsWorld,
    vid: VehicleId,
    /// The planner's obstacles: the world's obstacles by index (tracked and moving ones
    /// moved in place), the net pens added beside them.
    mirror: ObstacleMirror<usize>,
    /// What the pilot is given with the planner off.
    no_obstacles: ObstacleSet,
    obstacles: Vec<SimObstacle>,
    nets: Vec<NetState>,
    pilot: Pilot,
    thrusters: ThrusterSystem,
    faults: FaultSchedule,
    ekf: Option<Ekf>,
    sensors: Option<SensorSuite>,
    metrics: MetricsRecorder,
    targets: Targets,
    series: Vec<SeriesRow>,
    sensor_watch: SensorWatch,
    planner_watch: PlannerWatch,
    n_steps: u64,
    gnc_every: u64,
    tau_cmd: Vector4<f64>,
    tau_hat: Vector4<f64>,
    reached: usize,
    done_at: Option<f64>,
    next_progress: f64,
    sim_time: f64,
    k: u64,
    ended: bool,
}

impl<'w, 'a> SimRun<'w, 'a> {
    /// Sets up a run of `built` (physics, planner view, pilot, thrusters, estimator,
    /// metrics).
    pub fn new(built: &'w BuiltWorld, options: &RunOptions) -> Result<Self, RunError> {
        let wall_start = Instant::now();
        let seed = options.seed.unwrap_or(built.seed);
        let dt = built.physics_dt;
        let (mut physics, vid) = physics_of(built, seed)?;
        let mut mirror = ObstacleMirror::new();
        let obstacles = obstacles_of(built, seed, &mut physics, &mut mirror)?;
        let mut nets = nets_of(built, &mut physics, mirror.set_mut())?;
        let models = nominal_models(built)?;
        let pilot = pilot_of(built, &models.controller, mirror.set())?;
        let mut thrusters = ThrusterSystem::new(&built.vehicle)
            .map_err(|e| setup("the thrusters")(e.to_string()))?;
        thrusters.set_fault_tolerant(built.fault_tolerant_allocation);
        let faults = FaultSchedule::new(&built.faults);
        let (ekf, sensors) = match (&built.estimator, &models.estimator) {
            (EstimatorChoice::Ekf { params, .. }, Some(nominal)) => {
                let (ekf, suite) = estimator_of(built, params, nominal, seed)?;
                (Some(ekf), Some(suite))
            }
            _ => (None, None),
        };
        let (metrics, targets) = metrics_of(built, &obstacles, &mut nets);
        Ok(Self {
            built,
            options: options.clone(),
            external: None,
            progress: None,
            log: EventLog {
                events: Vec::new(),
                sink: None,
            },
            wall_start,
            seed,
            dt,
            physics,
            vid,
            mirror,
            no_obstacles: ObstacleSet::new(),
            obstacles,
            nets,
            pilot,
            thrusters,
            faults,
            ekf,
            sensors,
            metrics,
            targets,
            series: Vec::new(),
            sensor_watch: SensorWatch::default(),
            planner_watch: PlannerWatch::default(),
            n_steps: (built.duration_s / dt).ceil() as u64,
            gnc_every: (built.gnc_dt / dt).round().max(1.0) as u64,
            tau_cmd: Vector4::zeros(),
            tau_hat: Vector4::zeros(),
            reached: 0,
            done_at: None,
            next_progress: 0.0,
            sim_time: 0.0,
            k: 0,
            ended: false,
        })
    }

    /// Streams the run to `sink` (the scene is sent now; attach before the first step).
    pub fn with_sink(mut self, sink: Option<&'a mut dyn TelemetrySink>) -> Self {
        self.log.sink = sink;
        if let Some(s) = self.log.sink.as_deref_mut() {
            s.begin(&scene_of(self.built));
        }
        self
    }

    /// Software in the loop: the planner, guidance and estimator are replaced by what
    /// `external` sends (see the module docs of [`crate::gnc`]).
    pub fn with_external(mut self, external: Option<&'a mut dyn ExternalCommand>) -> Self {
        self.external = external;
        self
    }

    /// Calls `progress(t, duration)` every [`RunOptions::progress_every_s`] simulated s.
    pub fn with_progress(mut self, progress: Option<&'a mut dyn FnMut(f64, f64)>) -> Self {
        self.progress = progress;
        self
    }

    /// Simulated time now (s).
    pub fn time_s(&self) -> f64 {
        self.sim_time
    }

    /// Steps to the end of the run, then [`SimRun::finish`].
    pub fn run_to_end(mut self) -> Result<RunOutput, RunError> {
        while self.step()? {}
        Ok(self.finish())
    }

    /// One physics step (and a GNC step when one is due). Returns whether the run goes
    /// on: `false` after the world's duration, or `settle_s` after the mission is done.
    pub fn step(&mut self) -> Result<bool, RunError> {
        if self.ended || self.k >= self.n_steps {
            self.ended = true;
            return Ok(false);
        }
        let k = self.k;
        let t = k as f64 * self.dt;
        let Some(truth) = self.physics.vehicle_state(self.vid) else {
            return Err(RunError::Physics("the vehicle body disappeared".into()));
        };
        // The sensors' truth history is kept at the physics rate, so a latency is
        // not rounded up to a GNC step (issue 10 §1.10).
        if let Some(suite) = self.sensors.as_mut() {
            suite.record_truth(
                t,
                &TruthState {
                    eta: truth.eta,
                    nu: truth.nu,
                },
            );
        }
        // Faults due now (issue 16): the plant breaks, the allocator is told.
        for f in self.faults.apply_due(
            t,
            &mut self.thrusters,
            self.sensors.as_mut(),
            &mut self.physics.environment,
        ) {
            self.metrics.fault(t, f.kind, &f.text);
            self.log.emit(t, EventLevel::Warn, "fault", f.text);
            // The pilot learns of dead thrusters, what a vehicle reports (the driver's
            // `failed_motors`, ESC_INFO failure flags): its U_max follows the envelope of
            // the working thrusters (seaband_gnc::faults::derated_u_max). A stuck or
            // weakened thruster is not reported: the pilot flies on as before.
            if self.thrusters.fault_tolerant() {
                for (j, h) in self.thrusters.health().to_vec().into_iter().enumerate() {
                    if h == ThrusterHealth::Dead {
                        let _ = self.pilot.set_thruster_health(j, h);
                    }
                }
            }
        }
        if k.is_multiple_of(self.gnc_every) {
            self.gnc_step(k, t, &truth);
        }
        self.physics_step(k, t)?;
        let t_after = t + self.dt;
        if let Some(cb) = self.progress.as_deref_mut()
            && let Some(every) = self.options.progress_every_s
            && t >= self.next_progress
        {
            cb(t, self.built.duration_s);
            self.next_progress = t + every;
        }
        self.sim_time = t_after;
        self.k += 1;
        // With SIL, the GCS pops waypoints on the published estimate and may still be
        // flying the last leg when the truth has reached it: the run waits for it to go
        // quiet (or for the world's duration).
        if let Some(d) = self.done_at
            && t_after >= d + self.built.settle_s
            && !self.external.as_deref().is_some_and(|e| e.still_steering())
        {
            self.ended = true;
        }
        if self.k >= self.n_steps {
            self.ended = true;
        }
        Ok(!self.ended)
    }

    /// Ends the run: closes the recording and judges the expectations.
    pub fn finish(mut self) -> RunOutput {
        if let Some(s) = self.log.sink.as_mut() {
            s.finish();
        }
        let wall = self.wall_start.elapsed().as_secs_f64();
        let built = self.built;
        let (metrics, timing) = self.metrics.finish(
            &built.name,
            self.seed,
            self.sim_time,
            &built.expectations,
            wall,
        );
        let mut events = self.log.events;
        for e in metrics.expectations.iter().filter(|e| !e.passed) {
            events.push(Event {
                time_s: self.sim_time,
                level: EventLevel::Error,
                kind: "expectation",
                text: format!("expectation failed: {} — {}", e.expectation, e.measured),
            });
        }
        RunOutput {
            metrics,
            timing,
            events,
            series: self.series,
        }
    }

    /// One GNC step at physics step `k` (time `t`).
    fn gnc_step(&mut self, k: u64, t: f64, truth: &VehicleState) {
        let gdt = self.dt * self.gnc_every as f64;
        let nav_fix = self.navigate(k, t, truth);
        let nav_p = Vec3::new(nav_fix.eta[0], nav_fix.eta[1], nav_fix.eta[2]);
        if self.ekf.is_some() {
            self.metrics
                .estimate_sample(arr(&nav_p), [truth.eta[0], truth.eta[1], truth.eta[2]]);
        }
        self.mirror_obstacles(t);

        // External setpoints (SIL) or our own planner and guidance.
        let mut planner_us = 0.0;
        let mut target = Target::hold();
        let mut force_override = None;
        let nav = NavState {
            eta: nav_fix.eta,
            nu: nav_fix.nu,
        };
        if let Some(ext) = self.external.take() {
            (target, force_override) = self.follow_external(&mut *ext, t, truth, &nav);
            self.external = Some(ext);
        } else if self.done_at.is_none() {
            let wall = Instant::now();
            // Band update, fallback (issue 13; only with the planner on) and guidance.
            let plan = if self.built.planner_enabled {
                self.pilot
                    .plan(gdt, &nav, self.mirror.set(), &self.built.seafloor)
            } else {
                self.pilot
                    .plan(gdt, &nav, &self.no_obstacles, &Seafloor::None)
            };
            if let Some(us) = self.account_plan(t, &plan, wall) {
                planner_us = us;
            }
            self.pop_waypoints(t, &plan, &nav_p, truth);
            if plan.status == PilotStatus::Done || self.reached >= self.built.mission.len() {
                self.done_at = Some(t);
            } else {
                // ψ_d = χ_d, held while the course is undefined (the pilot's rule).
                target = plan.target;
            }
        }
        if self.done_at.is_some() && self.external.is_none() {
            target = Target::hold();
        }
        let reference = self.control(gdt, t, truth, &nav, &target, force_override);
        self.record(t, truth, &nav_fix, &reference, planner_us);
    }

    /// The navigation solution: the EKF fed with the sensors (each group fused at the
    /// time it was taken), or the truth.
    fn navigate(&mut self, k: u64, t: f64, truth: &VehicleState) -> Navigation {
        let (Some(ekf), Some(suite)) = (&mut self.ekf, &mut self.sensors) else {
            return Navigation {
                eta: truth.eta,
                nu: truth.nu,
                sigma: None,
            };
        };
        // To the loop's clock `t = k·dt`, not by `gdt`: a sum of `gdt`s drifts ahead of
        // `t` (by > 1 ns after ~5100 s at 10 Hz) and the EKF would then drop every sample,
        // stamped with `t`, as older than itself.
        if k > 0
            && let Err(e) = ekf.predict_to(t, &self.tau_hat)
        {
            self.log.emit(
                t,
                EventLevel::Error,
                "estimator",
                format!("EKF prediction skipped: {e}"),
            );
        }
        // Each group is fused at the time it was taken, oldest first.
        let groups = suite.sample_timed(t);
        let arrived = groups
            .iter()
            .fold(Measurements::default(), |m, g| m.or(g.measurements));
        let log = &mut self.log;
        self.sensor_watch.observe(t, &arrived, &mut |level, text| {
            log.emit(t, level, "sensor", text)
        });
        for g in groups.iter().filter(|g| !g.measurements.is_empty()) {
            let outcome = ekf.update_at(g.taken_s, &g.measurements);
            if outcome.too_old.usbl {
                self.log.emit(
                    t,
                    EventLevel::Warn,
                    "sensor",
                    format!(
                        "USBL fix taken at {:.2} s is older than the EKF history",
                        g.taken_s
                    ),
                );
            }
            if outcome.gated.usbl {
                self.log.emit(
                    t,
                    EventLevel::Warn,
                    "sensor",
                    format!(
                        "USBL fix rejected by the EKF gate (NIS {:.1})",
                        outcome.nis[0].unwrap_or(f64::NAN)
                    ),
                );
            }
        }
        let s = ekf.state();
        Navigation {
            eta: s.eta,
            nu: s.nu,
            sigma: Some(ekf.std_dev()),
        }
    }

    /// Obstacles as the planner sees them, through the mirror: tracked ones where their
    /// tracker puts them (inserted at the first fix, held between fixes), moving ones
    /// where they are.
    fn mirror_obstacles(&mut self, t: f64) {
        for (i, o) in self.obstacles.iter_mut().enumerate() {
            let p = o.placement;
            let track = |position: Vec3, velocity: Vec3, velocity_std: f64| Track {
                shape: TrackedShape::Rigid(o.planner_shape.clone()),
                position,
                yaw: p.yaw,
                velocity,
                velocity_std,
            };
            if let Some(tr) = &mut o.tracker {
                tr.update(t, &v3(p.position));
                // The tracker's constant-velocity filter (issue 12 §2): position
                // predicted from the last fix, the velocity and its standard deviation
                // for the band.
                if let Some(e) = tr.estimate(t) {
                    self.mirror
                        .update(&i, &track(e.position, e.velocity, e.velocity_std));
                }
            } else if self.mirror.id(&i).is_some() && !o.motion.is_static() {
                self.mirror
                    .update(&i, &track(v3(p.position), v3(p.velocity), 0.0));
            }
        }
    }

    /// Software in the loop: the navigation state out (the estimate in worlds with an
    /// estimator, as ArduSub publishes its EKF's: the state our own pilot flies on), the
    /// external setpoint in. Waypoints are counted on the true position here (the
    /// external program pops its own).
    fn follow_external(
        &mut self,
        ext: &mut dyn ExternalCommand,
        t: f64,
        truth: &VehicleState,
        nav: &NavState,
    ) -> (Target, Option<Vector4<f64>>) {
        let built = self.built;
        let st = ExternalState {
            time_s: t,
            position: [nav.eta[0], nav.eta[1], nav.eta[2]],
            heading: nav.eta[3],
            velocity_body: [nav.nu[0], nav.nu[1], nav.nu[2]],
            yaw_rate: nav.nu[3],
        };
        // Waypoint bookkeeping follows the true position.
        let true_position = [truth.eta[0], truth.eta[1], truth.eta[2]];
        while self.reached < built.mission.len() {
            let wp = v3(built.mission[self.reached]);
            if (wp - v3(true_position)).norm() <= built.acceptance_radius {
                let text = self.metrics.mark_reached(
                    &mut self.reached,
                    &built.mission,
                    t,
                    st.position,
                    true_position,
                );
                self.log.emit(t, EventLevel::Info, "waypoint", text);
            } else {
                break;
            }
        }
        // The world's mission is done: the run ends `settle_s` later, as without SIL.
        if self.reached >= built.mission.len() && self.done_at.is_none() {
            self.done_at = Some(t);
        }
        match ext.exchange(&st).unwrap_or(ExternalSetpoint::Hold) {
            ExternalSetpoint::Velocity {
                velocity_world,
                heading,
            } => (
                Target::from_world(&Vector3::from(velocity_world), heading, nav.eta[3]),
                None,
            ),
            ExternalSetpoint::Force { tau } => (Target::hold(), Some(Vector4::from(tau))),
            ExternalSetpoint::Hold => (Target::hold(), None),
        }
    }

    /// The planner statistics and events of one plan; the planner's wall time (µs) when
    /// the band was updated.
    fn account_plan(&mut self, t: f64, plan: &Plan, wall: Instant) -> Option<f64> {
        let report = plan.report.as_ref()?;
        if let Some(fb) = &plan.fallback {
            for (level, text) in self.planner_watch.fallback(fb, &mut self.metrics.planner) {
                self.log.emit(t, level, "planner", text);
            }
        }
        let planner_us = wall.elapsed().as_secs_f64() * 1e6;
        self.metrics.planner_time(planner_us);
        let stats = &mut self.metrics.planner;
        stats.updates += 1;
        stats.insertions += report.insertions as u64;
        stats.removals += report.removals as u64;
        stats.max_bubbles = stats.max_bubbles.max(report.bubbles);
        if let Some(text) = self.metrics.planner_status(t, &report.status) {
            self.log.emit(t, EventLevel::Warn, "planner", text);
        }
        let stats = &mut self.metrics.planner;
        if let Some((level, text)) = self.planner_watch.status(&report.status, stats) {
            self.log.emit(t, level, "planner", text);
        }
        Some(planner_us)
    }

    /// The vehicle pops waypoints on its own navigation estimate; the metrics judge them
    /// on the truth (issue 10 §1.2).
    fn pop_waypoints(&mut self, t: f64, plan: &Plan, nav_p: &Vec3, truth: &VehicleState) {
        for _ in 0..plan.waypoints_reached {
            if self.reached < self.built.mission.len() {
                let text = self.metrics.mark_reached(
                    &mut self.reached,
                    &self.built.mission,
                    t,
                    arr(nav_p),
                    [truth.eta[0], truth.eta[1], truth.eta[2]],
                );
                self.log.emit(t, EventLevel::Info, "waypoint", text);
            }
        }
    }

    /// Low-level control: the pilot's reference models, then its controller unless the
    /// force comes from elsewhere (SIL force setpoints, open-loop schedules). Sets the
    /// commanded τ and returns the reference.
    fn control(
        &mut self,
        gdt: f64,
        t: f64,
        truth: &VehicleState,
        nav: &NavState,
        target: &Target,
        force_override: Option<Vector4<f64>>,
    ) -> seaband_autopilot::ControlReference {
        let (reference, pilot_tau) = if force_override.is_some() {
            (self.pilot.reference_step(gdt, nav, target).0, None)
        } else {
            let c = self.pilot.control(gdt, nav, target);
            (c.reference, c.tau)
        };
        self.tau_cmd = if let Some(tau) = force_override {
            tau
        } else if let ControllerChoice::OpenLoop(schedule) = &self.built.controller {
            let row = schedule.iter().rev().find(|r| r[0] <= t).copied();
            row.map_or(Vector4::zeros(), |r| Vector4::new(r[1], r[2], r[3], r[4]))
        } else if let Some(tau) = pilot_tau {
            self.metrics.tracking_sample([
                truth.nu[0] - reference.v_d.x,
                truth.nu[1] - reference.v_d.y,
                truth.nu[2] - reference.v_d.z,
                wrap_angle(truth.eta[3] - reference.psi_d),
            ]);
            tau
        } else {
            Vector4::zeros()
        };
        reference
    }

    /// The time-series row and the telemetry snapshot of a GNC step.
    fn record(
        &mut self,
        t: f64,
        truth: &VehicleState,
        nav: &Navigation,
        reference: &seaband_autopilot::ControlReference,
        planner_us: f64,
    ) {
        if self.options.collect_series {
            let clearance_m = self.clearance_now();
            self.series.push(SeriesRow {
                t_s: t,
                x: truth.eta[0],
                y: truth.eta[1],
                z: truth.eta[2],
                psi: truth.eta[3],
                u: truth.nu[0],
                v: truth.nu[1],
                w: truth.nu[2],
                r: truth.nu[3],
                u_d: reference.v_d.x,
                v_d: reference.v_d.y,
                w_d: reference.v_d.z,
                psi_d: wrap_angle(reference.psi_d),
                x_hat: nav.eta[0],
                y_hat: nav.eta[1],
                z_hat: nav.eta[2],
                clearance_m,
                bubbles: self.pilot.band().map_or(0, |b| b.bubbles().len()),
            });
        }
        if let Some(s) = self.log.sink.as_deref_mut() {
            let snap = snapshot(
                t,
                truth,
                self.pilot.band(),
                &self.obstacles,
                reference,
                self.thrusters.last(),
                nav.sigma.map(|sd| (nav.eta, nav.nu, sd)),
                planner_us,
                &self.nets,
                &self.physics,
                self.built,
            );
            s.record(&snap);
        }
    }

    /// Smallest signed distance (m) from the vehicle to any obstacle now.
    fn clearance_now(&self) -> f64 {
        let Some(s) = self.physics.vehicle_state(self.vid) else {
            return f64::INFINITY;
        };
        let p = Vec3::new(s.eta[0], s.eta[1], s.eta[2]);
        self.obstacles
            .iter()
            .map(|o| o.distance(&p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The physics step from `t`: thrusters, obstacle motions, the net pens, Rapier,
    /// contacts, then the metrics on the new true state.
    fn physics_step(&mut self, k: u64, t: f64) -> Result<(), RunError> {
        let dt = self.dt;
        let report = match &self.built.controller {
            ControllerChoice::OpenLoopThrusters(schedule) => {
                let n = self.built.vehicle.thrusters.len();
                let row = schedule.iter().rev().find(|r| r[0] <= t);
                let f = nalgebra::DVector::from_iterator(
                    n,
                    (0..n).map(|i| row.map_or(0.0, |r| r[i + 1])),
                );
                self.thrusters.command_forces(&f, dt)
            }
            _ => self.thrusters.command(&self.tau_cmd, dt),
        };
        let achieved = report.achieved_tau;
        self.tau_hat = achieved;
        self.pilot.report_applied(&achieved);
        self.physics.set_vehicle_thrust(self.vid, &achieved);
        for o in &mut self.obstacles {
            if o.motion.is_static() {
                continue;
            }
            o.motion.advance(t, dt);
            o.placement = o.motion.at(t + dt);
            if let Some(b) = o.body {
                self.physics.set_kinematic_pose(
                    b,
                    pose_from_translation_yaw(v3(o.placement.position), o.placement.yaw),
                );
            }
        }
        // The net deforms slowly next to the vehicle's time scales: its mesh is updated
        // once per simulated second (NET_UPDATE_S).
        if k.is_multiple_of((NET_UPDATE_S / dt).round().max(1.0) as u64) {
            for (pen, net) in self.built.net_pens.iter().zip(self.nets.iter_mut()) {
                if !pen.deforming {
                    continue;
                }
                // The planner's net is replaced in place: its id, and the band's memory
                // of its free side, stay (issue 10 §1.3).
                let planner = net.id.map(|id| (self.mirror.set_mut(), id));
                pen.follow_water(
                    &mut self.physics,
                    net.collider,
                    planner,
                    t,
                    &mut net.vertices,
                );
            }
        }
        self.physics.step();
        for c in self.physics.drain_contact_events() {
            if c.started {
                let other = if c.body_a == "vehicle" {
                    c.body_b
                } else {
                    c.body_a
                };
                self.metrics.collision(c.time_s, &other);
                self.log.emit(
                    c.time_s,
                    EventLevel::Error,
                    "collision",
                    format!("collision with `{other}`"),
                );
            }
        }
        self.measure(k, t)
    }

    /// The metrics of the true state after the physics step from `t`.
    fn measure(&mut self, k: u64, t: f64) -> Result<(), RunError> {
        let Some(after) = self.physics.vehicle_state(self.vid) else {
            return Err(RunError::Physics("the vehicle body disappeared".into()));
        };
        let p = Vec3::new(after.eta[0], after.eta[1], after.eta[2]);
        if !p.iter().all(|x| x.is_finite()) {
            return Err(RunError::Physics(format!(
                "the vehicle state became non-finite at t = {t:.3} s"
            )));
        }
        let t_after = t + self.dt;
        self.metrics.vehicle_position(t_after, arr(&p));
        for (i, o) in self.obstacles.iter().enumerate() {
            self.metrics.clearance(i, t_after, o.distance(&p));
            if let Some(pi) = self.targets.pass_index[i] {
                let q = o.placement.position;
                let horizontal = (p.x - q[0]).hypot(p.y - q[1]);
                self.metrics.pass_sample(pi, horizontal, p.z - q[2]);
            }
        }
        // The net is a large mesh: its clearance is sampled at the GNC rate.
        if k.is_multiple_of(self.gnc_every) {
            for net in &self.nets {
                if let Some(d) = net.clearance(&self.physics, &p) {
                    self.metrics.clearance(net.target, t_after, d);
                }
            }
        }
        if let Some(ti) = self.targets.seafloor
            && let Some(z_max) = self.built.seafloor.z_max(p.x, p.y)
        {
            self.metrics.clearance(ti, t_after, z_max - p.z);
        }
        self.metrics.clearance(self.targets.surface, t_after, p.z);
        Ok(())
    }
}

/// The Rapier world of a run: the environment, the vehicle at its start and the
/// seafloor's collider.
fn physics_of(built: &BuiltWorld, seed: u64) -> Result<(PhysicsWorld, VehicleId), RunError> {
    let mut physics = PhysicsWorld::new(PhysicsConfig {
        dt_s: built.physics_dt,
    })
    .map_err(|e| RunError::Physics(e.to_string()))?;
    // The waves are drawn with the run's seed (a `--seed` override redraws them).
    let mut environment = built.environment.clone();
    if let Some(w) = &mut environment.waves {
        w.seed = seed;
    }
    physics.environment = Environment::from_config(&environment)
        .map_err(|e| setup("the environment")(e.to_string()))?;
    let eta0 = start_eta(built);
    let vid: VehicleId = physics
        .add_vehicle("vehicle", built.vehicle.clone(), &eta0)
        .map_err(|e| RunError::Physics(e.to_string()))?;
    // The planner's seafloor is the collider too (one model, Eq. 3).
    physics
        .add_seafloor(&built.seafloor)
        .map_err(|e| RunError::Physics(e.to_string()))?;
    Ok((physics, vid))
}

/// `η = [x, y, z, ψ]` at the start.
fn start_eta(built: &BuiltWorld) -> Vector4<f64> {
    Vector4::new(
        built.start[0],
        built.start[1],
        built.start[2],
        built.start_heading,
    )
}

/// The obstacles' Rapier bodies, and the planner's view of them (directly, or through a
/// USBL tracker that inserts them at their first fix).
fn obstacles_of(
    built: &BuiltWorld,
    seed: u64,
    physics: &mut PhysicsWorld,
    mirror: &mut ObstacleMirror<usize>,
) -> Result<Vec<SimObstacle>, RunError> {
    let mut obstacles = Vec::with_capacity(built.obstacles.len());
    for (i, o) in built.obstacles.iter().enumerate() {
        let kind = if o.motion.is_static() {
            BodyKind::Fixed
        } else {
            BodyKind::Kinematic
        };
        let body = physics
            .add_body(&o.name, o.obstacle.shape.clone(), o.obstacle.pose, kind)
            .map_err(|e| RunError::Physics(e.to_string()))?;
        let uses_tracker = built.track_obstacles_by_usbl && o.tracked;
        if o.avoid && built.planner_enabled && !uses_tracker {
            let (position, yaw) = o.motion.start();
            let track = Track {
                shape: TrackedShape::Rigid(o.planner_obstacle.shape.clone()),
                position: v3(position),
                yaw,
                velocity: o.planner_obstacle.velocity,
                velocity_std: 0.0,
            };
            mirror.update(&i, &track);
        }
        let tracker = if uses_tracker && o.avoid && built.planner_enabled {
            Some(
                ObstacleTracker::new(&ObstacleTrackerConfig::default(), seed, &o.name)
                    .map_err(|e| setup("an obstacle tracker")(e.to_string()))?,
            )
        } else {
            None
        };
        obstacles.push(SimObstacle {
            name: o.name.clone(),
            body: Some(body),
            tracker,
            motion: o.motion.clone(),
            shape: o.obstacle.shape.clone(),
            planner_shape: o.planner_obstacle.shape.clone(),
            placement: o.motion.at(0.0),
        });
    }
    Ok(obstacles)
}

/// Net pens, in file order: each a fixed collider (rebuilt as it deforms) and a planner
/// net.
fn nets_of(
    built: &BuiltWorld,
    physics: &mut PhysicsWorld,
    planner_obstacles: &mut ObstacleSet,
) -> Result<Vec<NetState>, RunError> {
    let mut nets: Vec<NetState> = Vec::with_capacity(built.net_pens.len());
    for pen in &built.net_pens {
        let verts: Vec<Vec3> = pen.rest_vertices().iter().map(|p| v3(*p)).collect();
        let tris = pen.triangles().to_vec();
        let net = Obstacle::net(verts, tris)
            .map_err(|e| setup("the net pen")(format!("`{}`: {e}", pen.name)))?;
        let body = physics
            .add_body(&pen.name, net.shape.clone(), net.pose, BodyKind::Fixed)
            .map_err(|e| RunError::Physics(e.to_string()))?;
        let collider = physics
            .rapier
            .bodies
            .get(body)
            .and_then(|b| b.colliders().first().copied());
        let id = built.planner_enabled.then(|| planner_obstacles.insert(net));
        nets.push(NetState {
            id,
            collider,
            vertices: Vec::new(),
            target: 0,
        });
    }
    Ok(nets)
}

/// Band, guidance, control: the pilot (seaband-gnc), the same one the driver flies, with
/// its mission set. Neither the controller nor the EKF is given the plant (issue 10 §1.7).
fn pilot_of(
    built: &BuiltWorld,
    controller_model: &seaband_vehicles::VehicleModel,
    planner_obstacles: &ObstacleSet,
) -> Result<Pilot, RunError> {
    let mut pilot = Pilot::new(pilot_config(built), controller_model).map_err(pilot_error)?;
    if !matches!(built.estimator, EstimatorChoice::Ekf { .. }) {
        // Steering from the true position: pop on the acceptance radius itself (Algorithm 1
        // as printed); the pilot's default pop fraction is for an estimate.
        pilot.set_pop_fraction(1.0).map_err(pilot_error)?;
    }
    let waypoints: Vec<Vec3> = built.mission.iter().map(|p| v3(*p)).collect();
    if built.cold_start {
        // Issue 13 §3: the band starts along global paths on the geometry the planner
        // sees now (the rule is the pilot's: only with an enabled fallback, which the
        // loop gives it only with the planner on).
        pilot
            .set_mission_cold(
                v3(built.start),
                built.start_heading,
                &waypoints,
                planner_obstacles,
                &built.seafloor,
            )
            .map_err(pilot_error)?;
    } else {
        pilot
            .set_mission(v3(built.start), built.start_heading, &waypoints)
            .map_err(pilot_error)?;
    }
    Ok(pilot)
}

/// The EKF (at the start state) and the sensors it is fed with.
fn estimator_of(
    built: &BuiltWorld,
    params: &seaband_autopilot::EkfParams,
    nominal: &seaband_vehicles::VehicleModel,
    seed: u64,
) -> Result<(Ekf, SensorSuite), RunError> {
    // Late samples are fused at the time they were taken (issue 10 §1.10): the history
    // covers the largest latency of the world's sensors.
    let mut params = *params;
    params.history = ekf_history(built.sensors.max_latency_s(), built.gnc_dt);
    let mut ekf = Ekf::new(nominal, params).map_err(|e| setup("the EKF")(e.to_string()))?;
    ekf.reset_at(
        0.0,
        &EkfState {
            eta: start_eta(built),
            nu: Vector4::zeros(),
            bias: Vector4::zeros(),
        },
    )
    .map_err(|e| setup("the EKF")(e.to_string()))?;
    let suite =
        SensorSuite::new(&built.sensors, seed).map_err(|e| setup("the sensors")(e.to_string()))?;
    Ok((ekf, suite))
}

/// The metrics recorder with its clearance targets: the obstacles, the net pens, the
/// seafloor (if any) and the surface, in that order; and the below/above judgements.
fn metrics_of(
    built: &BuiltWorld,
    obstacles: &[SimObstacle],
    nets: &mut [NetState],
) -> (MetricsRecorder, Targets) {
    let mut targets: Vec<String> = built.obstacles.iter().map(|o| o.name.clone()).collect();
    for (net, pen) in nets.iter_mut().zip(&built.net_pens) {
        targets.push(pen.name.clone());
        net.target = targets.len() - 1;
    }
    let seafloor = (!matches!(built.seafloor, Seafloor::None)).then(|| {
        targets.push("seafloor".into());
        targets.len() - 1
    });
    targets.push("surface".into());
    let surface = targets.len() - 1;
    let passes: Vec<(String, f64)> = built
        .expectations
        .iter()
        .filter_map(|e| match &e.expectation {
            Expectation::PassesBelow { obstacle, margin_m }
            | Expectation::PassesAbove { obstacle, margin_m } => {
                let o = built.obstacles.iter().find(|o| &o.name == obstacle)?;
                Some((obstacle.clone(), o.footprint_m + margin_m.unwrap_or(1.0)))
            }
            _ => None,
        })
        .collect();
    let mut metrics =
        MetricsRecorder::new(&built.mission, built.acceptance_radius, &targets, &passes);
    metrics.d_safe_reference(
        built.band.d_safe,
        built.clearance_radius,
        built.obstacles.len(),
    );
    let pass_index = obstacles
        .iter()
        .map(|o| passes.iter().position(|(n, _)| n == &o.name))
        .collect();
    (
        metrics,
        Targets {
            pass_index,
            seafloor,
            surface,
        },
    )
}
