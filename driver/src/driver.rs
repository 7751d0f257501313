//! The driver loop (Sec. 6.1, Fig. 11: the topside GNC at 10 Hz; Sec. 5.2.1,
//! Fig. 8: commands to ArduSub over MAVLink).
//!
//! Each cycle:
//!
//! 1. drain the positioning and obstacle feeds, expire old obstacles;
//! 2. the link: lost or up; the mode/arm state machine ([`crate::engage`])
//!    and the stream requests ([`crate::streams`]) send what they need;
//! 3. if the driver is in control, the fix is fresh and waypoints remain: band
//!    update → guidance ([`Navigator::step`], timed for [`CycleStats`]);
//! 4. the failsafe decision ([`crate::failsafe::decide`]);
//! 5. send the setpoint (velocity + yaw, or `MANUAL_CONTROL` from a force), a
//!    hold, or nothing;
//! 6. one JSON log line (optional) and, every `log.status_period_s`, a status
//!    line on stdout. Events (link, mode and arming, streams, re-pins, the
//!    vehicle's `STATUSTEXT`) are printed when they happen.
//!
//! Between cycles the loop waits on the MAVLink socket and handles messages as
//! they come ([`crate::inbound`]). Cycles and heartbeats run on deadline
//! grids ([`crate::schedule::Deadline`]), so the loop keeps its rate. With
//! `loop.cycle_on_state`, a new position message starts a cycle at once
//! (lock-step with the SIL simulator) and restarts the timer, which then runs
//! a cycle only when no state arrives, so the stale-state failsafe acts even
//! when the vehicle falls silent.
//!
//! When the last waypoint is reached the driver carries out
//! `mission.end_action` (hold, or fly the band to the surface or back to the
//! first waypoint, then hold) and keeps sending heartbeats: falling silent would
//! trigger ArduSub's GCS failsafe. It exits only with `mission.exit_when_done`.

use std::fs::File;
use std::io::{LineWriter, Write};
use std::time::{Duration, Instant};

use nalgebra::Vector3;
use seaband_link::endpoint::{EndpointConfig, LinkCounters, MavEndpoint, Repin};
use seaband_link::signing::{KeyError, SigningConfig, SigningKey};

use crate::config::{CommandMode, DriverConfig, EndAction, StateSource};
use crate::cycle_stats::CycleStats;
use crate::engage::{EngageConfig, Engagement, Phase, Request, VehicleStatus};
use crate::failsafe::{
    Action, FailsafeInputs, FailsafeTimeouts, HoldReason, ProgressMonitor, decide,
};
use crate::feeds::{JsonLinesSocket, ObstacleTable, ObstacleUpdate};
use crate::geodetic::{GeodeticError, LocalFrame};
use crate::messages;
use crate::mission::MissionReceiver;
use crate::navigator::{NavOutput, NavStatus, Navigator};
use crate::schedule::Deadline;
use crate::state::VehicleState;
use crate::streams::{self, StreamRequest, StreamRequester};
use seaband_gnc::Target;

/// How long before a deadline the loop stops blocking on the socket (s).
const WAKE_SLACK_S: f64 = 0.005;

/// Errors that stop the driver.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// A socket could not be opened.
    #[error("cannot open {what}: {source}")]
    Socket {
        /// Which socket.
        what: &'static str,
        /// The error.
        source: std::io::Error,
    },
    /// `link.address` does not parse (the config's validation prevents this).
    #[error("link.address: {0}")]
    Address(#[from] seaband_link::address::AddressError),
    /// The signing key could not be read.
    #[error("link.signing: {0}")]
    Key(#[from] KeyError),
    /// `mission.origin` is not a valid geodetic position.
    #[error("mission.origin: {0}")]
    Origin(#[from] GeodeticError),
    /// The cycle log could not be written.
    #[error("cycle log: {0}")]
    Log(std::io::Error),
    /// The Rerun stream could not be opened.
    #[cfg(feature = "rerun")]
    #[error("{0}")]
    Live(crate::live::LiveError),
    /// `MANUAL_CONTROL` mode with a navigator that has no force controller.
    #[error("link.command = \"manual_control\" needs a force controller")]
    NoForceController,
}

/// Why [`Driver::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every waypoint was reached and the end action done (with `mission.exit_when_done`).
    MissionComplete,
    /// The stop condition asked to stop.
    Stopped,
}

/// Where the mission stands.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionState {
    /// Flying the waypoints (or waiting for some).
    #[default]
    Flying,
    /// All waypoints reached; flying the end action's leg (surface, return).
    EndLeg,
    /// All waypoints reached and the end action done: holding.
    Done,
}

/// A running summary (for the status line, the exit report and tests).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Report {
    /// Cycles run.
    pub cycles: u64,
    /// Waypoints reached so far.
    pub waypoints_reached: usize,
    /// Waypoints in the current mission.
    pub waypoints_total: usize,
    /// The mission's state.
    pub mission: MissionState,
    /// The current target waypoint is judged unreachable (no progress).
    pub unreachable: bool,
    /// Times the link was lost.
    pub link_losses: u64,
    /// Cycles that held because the state was stale.
    pub stale_holds: u64,
    /// Cycles that held because the planner was blocked.
    pub blocked_holds: u64,
    /// Cycles without motion commands because the driver was not in control.
    pub standby_cycles: u64,
    /// Velocity or force setpoints sent.
    pub setpoints_sent: u64,
    /// Missions received over MAVLink.
    pub missions_uploaded: u64,
    /// Last action.
    pub last_action: Option<Action>,
}

/// The vehicle part of a cycle-log line.
#[derive(serde::Serialize)]
struct VehicleLog {
    phase: Phase,
    mode: Option<String>,
    armed: Option<bool>,
}

#[derive(serde::Serialize)]
struct LogLine<'a> {
    t: f64,
    cycle: u64,
    action: Action,
    vehicle: VehicleLog,
    mission: MissionState,
    position: [f64; 3],
    heading: f64,
    fix_age_s: Option<f64>,
    nav: Option<&'a NavOutput>,
    planner_ms: Option<f64>,
    command: [f64; 4],
    obstacles: usize,
    link: LinkCounters,
    unreachable: bool,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    events: Vec<String>,
}

/// The driver: links, state, mission, planner, failsafes.
pub struct Driver<N: Navigator> {
    pub(crate) cfg: DriverConfig,
    /// The MAVLink link.
    pub link: MavEndpoint,
    /// The positioning feed.
    pub positioning: Option<JsonLinesSocket>,
    /// The obstacle feed.
    pub obstacle_feed: Option<JsonLinesSocket>,
    /// Obstacles known now.
    pub obstacles: ObstacleTable,
    nav: N,
    /// Thrusters reported failed by the vehicle's `ESC_INFO` (with
    /// `vehicle.failed_motors_from_esc`).
    pub(crate) esc_failed: std::collections::BTreeSet<usize>,
    /// The vehicle state.
    pub state: VehicleState,
    pub(crate) mission: MissionReceiver,
    pub(crate) mission_uploader: (u8, u8),
    pub(crate) waypoints: Vec<Vector3<f64>>,
    pub(crate) mission_pending: bool,
    end_target: Option<Vector3<f64>>,
    progress: ProgressMonitor,
    clock: Instant,
    pub(crate) last_heartbeat_s: Option<f64>,
    /// The mode and arming state machine.
    pub engagement: Engagement,
    pub(crate) streams: StreamRequester,
    cycle_deadline: Deadline,
    heartbeat_deadline: Deadline,
    next_status_s: f64,
    /// The driver's time and the vehicle's `time_boot_ms` (with a fix) of the last cycle.
    last_control: Option<(f64, Option<u32>)>,
    pub(crate) new_state: bool,
    link_was_up: bool,
    repins_seen: u64,
    pub(crate) events: Vec<String>,
    /// Planner step durations.
    pub stats: CycleStats,
    /// Summary.
    pub report: Report,
    log: Option<LineWriter<File>>,
    #[cfg(feature = "rerun")]
    pub(crate) live: Option<crate::live::LiveBand>,
}

/// The link's signing from the config: the key file read and checked.
pub fn signing_config(cfg: &DriverConfig) -> Result<Option<SigningConfig>, KeyError> {
    let Some(s) = &cfg.link.signing else {
        return Ok(None);
    };
    let key = SigningKey::load(&cfg.resolve(&s.key_file), s.key_format)?;
    Ok(Some(SigningConfig {
        key,
        link_id: s.link_id,
        require_signed: s.require,
    }))
}

/// The geodetic frame of `mission.origin`, if any.
pub fn origin_frame(cfg: &DriverConfig) -> Result<Option<LocalFrame>, GeodeticError> {
    cfg.mission
        .origin
        .map(|o| LocalFrame::new(o.lat_deg, o.lon_deg, o.alt_m))
        .transpose()
}

impl<N: Navigator> Driver<N> {
    /// Opens the sockets and the log; with `MANUAL_CONTROL` the navigator must have a
    /// force controller ([`Navigator::has_controller`]).
    pub fn new(cfg: DriverConfig, nav: N) -> Result<Self, DriverError> {
        if cfg.link.command == CommandMode::ManualControl && !nav.has_controller() {
            return Err(DriverError::NoForceController);
        }
        let vehicle_id = (cfg.link.vehicle_system_id, cfg.link.vehicle_component_id);
        let mut peers = vec![vehicle_id];
        peers.extend(cfg.link.mission_peers.iter().map(|p| (p[0], p[1])));
        let endpoint = EndpointConfig {
            system_id: cfg.link.system_id,
            component_id: cfg.link.component_id,
            peers,
            allowed_ips: cfg.link.allowed_sources.clone(),
            repin: Some(Repin {
                id: vehicle_id,
                silence: Duration::from_secs_f64(cfg.link.repin_silence_s),
            }),
            signing: signing_config(&cfg)?,
        };
        let link = MavEndpoint::open(cfg.link_address()?, endpoint).map_err(|source| {
            DriverError::Socket {
                what: "the MAVLink link",
                source,
            }
        })?;
        let bind = |b, allowed: &Vec<_>, what| {
            JsonLinesSocket::bind(b, allowed.clone())
                .map_err(|source| DriverError::Socket { what, source })
        };
        let positioning = match &cfg.positioning {
            Some(p) => Some(bind(p.bind, &p.allowed_sources, "the positioning feed")?),
            None => None,
        };
        let obstacle_feed = match cfg.obstacles.bind {
            Some(b) => Some(bind(
                b,
                &cfg.obstacles.allowed_sources,
                "the obstacle feed",
            )?),
            None => None,
        };
        let log = match &cfg.log.cycle_log {
            Some(p) => Some(LineWriter::new(
                File::create(cfg.resolve(p)).map_err(DriverError::Log)?,
            )),
            None => None,
        };
        let waypoints: Vec<_> = cfg
            .mission
            .waypoints
            .iter()
            .map(|w| Vector3::from(*w))
            .collect();
        #[cfg(feature = "rerun")]
        let live = match &cfg.log.rerun {
            Some(text) => {
                use seaband_gnc::layout::RerunTarget;
                let target = text
                    .parse()
                    .map_err(|e| DriverError::Live(crate::live::LiveError::Parse(e)))?;
                let target = match target {
                    // A save= path is relative to the config file, like the cycle log.
                    RerunTarget::Save(p) => RerunTarget::Save(
                        cfg.resolve(std::path::Path::new(&p))
                            .to_string_lossy()
                            .into_owned(),
                    ),
                    other => other,
                };
                Some(crate::live::LiveBand::open(&target, &waypoints).map_err(DriverError::Live)?)
            }
            None => None,
        };
        let progress = ProgressMonitor::new(
            cfg.mission.no_progress_timeout_s,
            0.1 * cfg.mission.acceptance_radius_m,
        );
        let report = Report {
            waypoints_total: waypoints.len(),
            ..Report::default()
        };
        let engagement = Engagement::new(EngageConfig {
            modes: cfg.link.control_modes(),
            request_mode: cfg.link.set_mode.map(|m| m.sub_mode()),
            arm: cfg.link.arm,
            retry_s: cfg.link.command_retry_s,
            attempts: cfg.link.command_attempts,
        });
        let wanted = match (cfg.link.request_streams, cfg.link.state_source) {
            (false, _) => Vec::new(),
            (true, StateSource::Mavlink) => vec![streams::LOCAL_POSITION_NED, streams::ATTITUDE],
            (true, StateSource::Positioning) => vec![streams::ATTITUDE],
        };
        let streams = StreamRequester::new(
            wanted,
            cfg.cycle.rate_hz,
            cfg.link.command_retry_s,
            cfg.link.command_attempts,
        );
        Ok(Self {
            mission: MissionReceiver::new(origin_frame(&cfg)?),
            cycle_deadline: Deadline::new(1.0 / cfg.cycle.rate_hz, 0.0),
            heartbeat_deadline: Deadline::new(1.0 / cfg.link.heartbeat_hz, 0.0),
            mission_pending: !waypoints.is_empty(),
            waypoints,
            cfg,
            link,
            positioning,
            obstacle_feed,
            obstacles: ObstacleTable::default(),
            nav,
            esc_failed: std::collections::BTreeSet::new(),
            state: VehicleState::default(),
            mission_uploader: (0, 0),
            end_target: None,
            progress,
            clock: Instant::now(),
            last_heartbeat_s: None,
            engagement,
            streams,
            next_status_s: 0.0,
            last_control: None,
            new_state: false,
            link_was_up: false,
            repins_seen: 0,
            events: Vec::new(),
            stats: CycleStats::default(),
            report,
            log,
            #[cfg(feature = "rerun")]
            live,
        })
    }

    /// The navigator.
    pub fn navigator(&self) -> &N {
        &self.nav
    }

    /// The navigator, mutably.
    pub(crate) fn navigator_mut(&mut self) -> &mut N {
        &mut self.nav
    }

    /// The config.
    pub fn config(&self) -> &DriverConfig {
        &self.cfg
    }

    /// Seconds since the driver started.
    pub fn now_s(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    fn period_s(&self) -> f64 {
        1.0 / self.cfg.cycle.rate_hz
    }

    pub(crate) fn vehicle_target(&self) -> (u8, u8) {
        (
            self.cfg.link.vehicle_system_id,
            self.cfg.link.vehicle_component_id,
        )
    }

    /// Runs until the mission and its end action are done (with
    /// `mission.exit_when_done`) or `stop` returns true (checked every loop turn).
    pub fn run(&mut self, mut stop: impl FnMut(&Self) -> bool) -> Result<Outcome, DriverError> {
        loop {
            if stop(self) {
                self.finish()?;
                return Ok(Outcome::Stopped);
            }
            let now = self.now_s();
            if self.heartbeat_deadline.due(now) {
                self.link.send(&messages::gcs_heartbeat());
                self.heartbeat_deadline.advance(now);
            }
            let on_state = self.cfg.cycle.cycle_on_state && self.new_state;
            if !on_state && self.cfg.cycle.cycle_on_state && self.cycle_deadline.due(now) {
                // Lock-step: the timer is only the watchdog of a silent vehicle. While
                // the last state is fresh the driver waits for the next one, so the
                // planner and the force loop step on the vehicle's clock alone and no
                // unasked setpoint reaches the simulator: a SIL run is the same
                // whatever the machine's load.
                let fresh = self
                    .state
                    .fix_s()
                    .is_some_and(|t| now - t <= self.cfg.failsafe.state_timeout_s);
                if fresh {
                    self.cycle_deadline.advance(now);
                    continue;
                }
            }
            if on_state || self.cycle_deadline.due(now) {
                self.new_state = false;
                self.cycle(now)?;
                if on_state {
                    self.cycle_deadline.restart_after(now);
                } else {
                    self.cycle_deadline.advance(now);
                }
                if self.cfg.mission.exit_when_done && self.report.mission == MissionState::Done {
                    self.finish()?;
                    return Ok(Outcome::MissionComplete);
                }
                continue;
            }
            // Wait for MAVLink input until the next deadline; poll the feeds
            // often. A socket read timeout wakes up late by up to a kernel tick
            // (4 ms at 250 Hz), so it is used only until `WAKE_SLACK_S` before
            // the deadline; the rest is polled with short sleeps.
            let deadline = self
                .cycle_deadline
                .next_s()
                .min(self.heartbeat_deadline.next_s());
            let left = deadline - self.now_s();
            let feeds = self.positioning.is_some() || self.obstacle_feed.is_some();
            let received = if left > WAKE_SLACK_S {
                let mut wait = (left - WAKE_SLACK_S).min(0.1);
                if feeds {
                    wait = wait.min(WAKE_SLACK_S);
                }
                self.link.recv(Some(Duration::from_secs_f64(wait)))
            } else {
                let r = self.link.recv(None);
                if matches!(r, Ok(None)) {
                    std::thread::sleep(Duration::from_secs_f64(left.clamp(0.0, 0.001)));
                }
                r
            };
            match received {
                Ok(Some(frames)) => {
                    for f in frames {
                        self.handle(f);
                    }
                }
                Ok(None) => {}
                Err(_) => std::thread::sleep(Duration::from_millis(1)),
            }
            if self.link.counters.repins > self.repins_seen {
                self.repins_seen = self.link.counters.repins;
                let to = self.link.peer().map_or("-".to_owned(), |p| p.to_string());
                self.event(format!("link re-pinned to the vehicle at {to}"));
                self.streams.restart();
            }
            self.drain_feeds();
        }
    }

    fn finish(&mut self) -> Result<(), DriverError> {
        self.flush_events();
        if let Some(log) = self.log.as_mut() {
            log.flush().map_err(DriverError::Log)?;
        }
        Ok(())
    }

    /// Records an event: printed now, and logged with the next cycle.
    pub(crate) fn event(&mut self, text: String) {
        println!("seaband-driver: {text}");
        self.events.push(text);
    }

    /// Prints and queues the state machines' events.
    fn flush_events(&mut self) {
        let mut texts: Vec<String> = self
            .engagement
            .take_events()
            .iter()
            .map(ToString::to_string)
            .collect();
        texts.extend(self.streams.take_reports());
        for t in texts {
            self.event(t);
        }
    }

    /// Adds an obstacle that never expires (a virtual obstacle, Sec. 6.2.2).
    pub fn add_virtual_obstacle(&mut self, id: String, mut o: crate::feeds::TrackedObstacle) {
        o.is_virtual = true;
        o.received_s = f64::INFINITY;
        self.obstacles.apply(ObstacleUpdate::Upsert(id.clone(), o));
        if let Some(x) = self.obstacles.obstacles.get_mut(&id) {
            x.is_virtual = true;
        }
    }

    pub(crate) fn link_up(&self, now: f64) -> bool {
        self.last_heartbeat_s
            .is_some_and(|t| now - t <= self.cfg.failsafe.link_timeout_s)
    }

    /// The link's state, and the requests of the mode/arm and stream state machines.
    fn service_link(&mut self, now: f64) {
        let link_up = self.link_up(now);
        if self.link_was_up && !link_up {
            self.report.link_losses += 1;
            self.engagement.on_link_lost();
        }
        self.link_was_up = link_up;
        let target = self.vehicle_target();
        if let Some(r) = self.engagement.poll(now) {
            let msg = match r {
                Request::Mode(m) => messages::set_mode(target, m.custom_mode()),
                Request::Arm => messages::arm(target),
            };
            self.link.send(&msg);
        }
        if link_up && let Some(r) = self.streams.poll(now) {
            let msg = match r {
                StreamRequest::Interval {
                    message_id,
                    interval_us,
                } => messages::set_message_interval(target, message_id, interval_us),
                StreamRequest::DataStream { group, rate_hz } => {
                    messages::request_data_stream(target, group, rate_hz)
                }
            };
            self.link.send(&msg);
        }
        self.flush_events();
    }

    /// The time step of the force loop (s): the vehicle's clock (`time_boot_ms`
    /// of the states) when it advanced since the last cycle — so a simulator in
    /// lock-step, faster than real time, is controlled in its own time — else the
    /// driver's clock; the loop's period at the first cycle with a fix (the cycles
    /// before it, waiting for the vehicle, do not count: their wall-clock gap made
    /// the first SIL step depend on when the simulator started); clamped to
    /// `[1 ms, 1 s]`.
    fn control_dt(&mut self, now: f64) -> f64 {
        let vehicle_ms = self.state.fix_s().map(|_| self.state.vehicle_time_ms);
        let dt = match (self.last_control, vehicle_ms) {
            (Some((_, Some(ms))), Some(v)) if v > ms => f64::from(v - ms) / 1000.0,
            (Some((t, Some(_))), _) => now - t,
            _ => self.period_s(),
        };
        self.last_control = Some((now, vehicle_ms));
        dt.clamp(1e-3, 1.0)
    }

    /// The mission's progress after a planner step: every waypoint reached →
    /// the end action's leg (or done); the leg flown → done.
    fn advance_mission(&mut self, nav: Option<&NavOutput>) {
        let all_reached = self.report.waypoints_total > 0
            && self.report.waypoints_reached >= self.report.waypoints_total;
        match self.report.mission {
            MissionState::Flying if all_reached && !self.mission_pending => {
                let target = match self.cfg.mission.end_action {
                    EndAction::Hold => None,
                    EndAction::Surface => {
                        self.waypoints.last().map(|w| Vector3::new(w.x, w.y, 0.0))
                    }
                    EndAction::Return => self.waypoints.first().copied(),
                };
                match target {
                    Some(t) => {
                        self.nav
                            .set_mission(self.state.position, self.state.heading, &[t]);
                        self.end_target = Some(t);
                        self.report.mission = MissionState::EndLeg;
                        self.event(format!(
                            "mission complete: {:?} to [{:.2}, {:.2}, {:.2}]",
                            self.cfg.mission.end_action, t.x, t.y, t.z
                        ));
                    }
                    None => {
                        self.report.mission = MissionState::Done;
                        self.event("mission complete: holding".into());
                    }
                }
            }
            MissionState::EndLeg
                if nav
                    .is_some_and(|n| n.remaining_waypoints == 0 || n.status == NavStatus::Done) =>
            {
                self.report.mission = MissionState::Done;
                self.event(format!(
                    "end action {:?} done: holding",
                    self.cfg.mission.end_action
                ));
            }
            _ => {}
        }
    }

    /// One cycle at driver time `now` (s).
    pub fn cycle(&mut self, now: f64) -> Result<(), DriverError> {
        self.drain_feeds();
        self.obstacles.expire(now, self.cfg.obstacles.timeout_s);
        let r = self.mission.on_tick(now);
        self.mission_reply(r);
        self.service_link(now);
        self.report.cycles += 1;

        let fix_s = self.state.fix_s();
        let fresh = fix_s.is_some_and(|t| now - t <= self.cfg.failsafe.state_timeout_s);
        if self.mission_pending && fresh {
            self.nav
                .set_mission(self.state.position, self.state.heading, &self.waypoints);
            self.mission_pending = false;
            self.report.waypoints_reached = 0;
            self.report.mission = MissionState::Flying;
            self.end_target = None;
        }
        let engaged = self.engagement.engaged();
        let flying = !self.mission_pending
            && match self.report.mission {
                MissionState::Flying => {
                    self.report.waypoints_total > 0
                        && self.report.waypoints_reached < self.report.waypoints_total
                }
                MissionState::EndLeg => true,
                MissionState::Done => false,
            };
        let mut planner_ms = None;
        let mut nav = None;
        let dt = self.control_dt(now);
        if fresh && flying && engaged {
            let t0 = Instant::now();
            let out = self.nav.step(dt, &self.state.nav_state(), &self.obstacles);
            let dt = t0.elapsed().as_secs_f64();
            self.stats.record(dt);
            planner_ms = Some(dt * 1e3);
            if self.report.mission == MissionState::Flying {
                self.report.waypoints_reached = self
                    .report
                    .waypoints_total
                    .saturating_sub(out.remaining_waypoints);
            }
            nav = Some(out);
        }
        self.advance_mission(nav.as_ref());
        let blocked = nav
            .as_ref()
            .is_some_and(|n| matches!(n.status, NavStatus::Blocked(_)));
        let has_waypoints = self.report.mission != MissionState::Done
            && flying
            && !nav
                .as_ref()
                .is_some_and(|n| n.status == NavStatus::Done || n.remaining_waypoints == 0);
        let action = decide(
            &FailsafeInputs {
                now_s: now,
                last_heartbeat_s: self.last_heartbeat_s,
                engaged,
                last_fix_s: fix_s,
                planner_blocked: blocked,
                has_waypoints,
            },
            &FailsafeTimeouts {
                state_s: self.cfg.failsafe.state_timeout_s,
                link_s: self.cfg.failsafe.link_timeout_s,
            },
        );
        match action {
            Action::Hold(HoldReason::StaleState) => self.report.stale_holds += 1,
            Action::Hold(HoldReason::PlannerBlocked) => self.report.blocked_holds += 1,
            Action::Standby => self.report.standby_cycles += 1,
            _ => {}
        }
        if matches!(action, Action::Silent | Action::Standby) {
            // Not steering: no-progress is not the waypoint's fault.
            self.progress.update(now, None, &self.state.position);
        } else if fresh {
            let target = nav
                .as_ref()
                .and_then(|n| n.target_waypoint)
                .map(Vector3::from);
            self.report.unreachable = self.progress.update(now, target, &self.state.position);
        }
        let command = self.send_command(action, nav.as_ref(), fresh, dt);
        self.report.last_action = Some(action);
        self.write_log(now, action, nav.as_ref(), planner_ms, command)?;
        #[cfg(feature = "rerun")]
        if let Some(live) = self.live.as_mut() {
            live.cycle(
                f64::from(self.state.vehicle_time_ms) / 1000.0,
                &self.state.position,
                self.state.heading,
                nav.as_ref(),
                &self.obstacles,
            );
        }
        if self.cfg.log.status_period_s > 0.0 && now >= self.next_status_s {
            self.next_status_s = now + self.cfg.log.status_period_s;
            println!("{}", self.status_line(now));
        }
        Ok(())
    }

    /// Sends this cycle's motion command (none when silent or in standby);
    /// returns what the log shows as the command (`[vx, vy, vz, ψ]` or `τ`).
    fn send_command(
        &mut self,
        action: Action,
        nav: Option<&NavOutput>,
        fresh: bool,
        dt: f64,
    ) -> [f64; 4] {
        let (v_d, psi_d, setpoint) = match (action, nav) {
            (Action::Track, Some(n)) => (n.velocity_world, n.heading, n.target),
            _ => (
                [0.0; 3],
                self.state.heading,
                Target {
                    velocity_body: Vector3::zeros(),
                    heading: Some(self.state.heading),
                },
            ),
        };
        let mut command = [v_d[0], v_d[1], v_d[2], psi_d];
        if matches!(action, Action::Silent | Action::Standby) {
            return command;
        }
        let target = self.vehicle_target();
        let msg = match self.cfg.link.command {
            CommandMode::Velocity => {
                messages::velocity_setpoint(target, self.state.vehicle_time_ms, v_d, psi_d)
            }
            CommandMode::ManualControl => {
                let scale = self.cfg.link.manual_control_full_scale.unwrap_or([1.0; 4]);
                // Without a fresh state the force loop cannot be closed: neutral sticks.
                let tau = if fresh {
                    let nav = self.state.nav_state();
                    self.nav.force(dt, &nav, &setpoint).unwrap_or([0.0; 4])
                } else {
                    [0.0; 4]
                };
                command = tau;
                messages::manual_control(target.0, tau, scale)
            }
        };
        if self.link.send(&msg) {
            self.report.setpoints_sent += 1;
        }
        command
    }

    fn write_log(
        &mut self,
        now: f64,
        action: Action,
        nav: Option<&NavOutput>,
        planner_ms: Option<f64>,
        command: [f64; 4],
    ) -> Result<(), DriverError> {
        let events = std::mem::take(&mut self.events);
        let Some(log) = self.log.as_mut() else {
            return Ok(());
        };
        let v = self.engagement.vehicle();
        let line = LogLine {
            t: now,
            cycle: self.report.cycles,
            action,
            vehicle: VehicleLog {
                phase: self.engagement.phase(),
                mode: v.map(|v| seaband_link::ardusub::mode_name(v.custom_mode)),
                armed: v.map(|v| v.armed),
            },
            mission: self.report.mission,
            position: self.state.position.into(),
            heading: self.state.heading,
            fix_age_s: self.state.fix_s().map(|t| now - t),
            nav,
            planner_ms,
            command,
            obstacles: self.obstacles.obstacles.len(),
            link: self.link.counters,
            unreachable: self.report.unreachable,
            events,
        };
        serde_json::to_writer(&mut *log, &line).map_err(|e| DriverError::Log(e.into()))?;
        log.write_all(b"\n").map_err(DriverError::Log)
    }

    /// The vehicle's mode and arm state as the last heartbeat showed them.
    pub fn vehicle(&self) -> Option<VehicleStatus> {
        self.engagement.vehicle()
    }

    /// The one-line status printed on stdout.
    pub fn status_line(&self, now: f64) -> String {
        let r = &self.report;
        let p = self.state.position;
        let action = match r.last_action {
            Some(Action::Track) => "TRACK".to_owned(),
            Some(Action::Hold(why)) => format!("HOLD({why:?})"),
            Some(Action::Silent) => "LINK LOST (no motion sent)".to_owned(),
            Some(Action::Standby) => "STANDBY (no motion sent)".to_owned(),
            None => "-".to_owned(),
        };
        let vehicle = match self.engagement.vehicle() {
            Some(v) => v.describe(),
            None => "no heartbeat".to_owned(),
        };
        let mission = match r.mission {
            MissionState::Flying => String::new(),
            MissionState::EndLeg => format!(" END({:?})", self.cfg.mission.end_action),
            MissionState::Done => " DONE".to_owned(),
        };
        let c = &self.link.counters;
        format!(
            "t={now:7.1}s {action} [{} {vehicle}] wp {}/{}{}{mission} pos=[{:.2},{:.2},{:.2}] psi={:.2} obst={} \
             planner med/max={}/{} ms link ok={} bad={} unknown={} wrong_addr={} unsigned={} badsig={} replayed={}",
            self.engagement.phase().label(),
            r.waypoints_reached,
            r.waypoints_total,
            if r.unreachable { " UNREACHABLE" } else { "" },
            p.x,
            p.y,
            p.z,
            self.state.heading,
            self.obstacles.obstacles.len(),
            fmt_ms(self.stats.median_s()),
            fmt_ms(self.stats.max_s()),
            c.accepted,
            c.malformed,
            c.unknown_peer,
            c.wrong_address,
            c.unsigned,
            c.bad_signature,
            c.replayed + c.stale_stream,
        )
    }
}

fn fmt_ms(s: Option<f64>) -> String {
    s.map_or("-".into(), |s| format!("{:.3}", s * 1e3))
}
