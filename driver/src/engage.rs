//! Taking control of the vehicle: the mode and arming state machine.
//!
//! ArduSub moves on the driver's commands only in some modes — GUIDED for
//! `SET_POSITION_TARGET_LOCAL_NED`, the pilot-input modes for
//! `MANUAL_CONTROL` ([`crate::config::CommandMode::modes`]) — and only when
//! armed. Its `HEARTBEAT` says both (`custom_mode`, and
//! `MAV_MODE_FLAG_SAFETY_ARMED` in `base_mode`; see
//! [`seaband_link::ardusub`]). So the driver commands motion only while the
//! latest vehicle heartbeat shows a control mode and armed:
//!
//! ```text
//!            first heartbeat          heartbeat: control mode + armed
//! WaitLink ──────────────────▶ Engaging ───────────────────────────▶ Engaged ◀─┐
//!    ▲                            │  mode request (set_mode), then             │ link back, still
//!    │ link lost                  │  arm request (arm), each sent at most      │ in the mode, armed
//!    └────────────────────────────┤  `attempts` times, `retry_s` apart         │
//!                                 ▼                                            │
//!                 Refused: DENIED / UNSUPPORTED, or no success     Engaged ── heartbeat: other mode
//!                 after the last attempt (the result is reported)      │       or disarmed
//!                                                                      ▼       (a pilot took over,
//!                                                                 Overridden   or a failsafe)
//! ```
//!
//! * **Engaging** asks for the mode first (`MAV_CMD_DO_SET_MODE`, only with
//!   `link.set_mode`; otherwise it waits for the pilot to select a control
//!   mode) and then for arming (`MAV_CMD_COMPONENT_ARM_DISARM`, only with
//!   `link.arm`; otherwise it waits for the pilot to arm). Success is judged
//!   by the heartbeat, never by the `COMMAND_ACK` alone. A `COMMAND_ACK` of
//!   `DENIED` or `UNSUPPORTED` ends the attempts at once; `FAILED`,
//!   `TEMPORARILY_REJECTED` (arming checks not passed yet) or no answer lead to
//!   a repeat, until `attempts` requests are spent.
//! * **Refused** sends nothing more; it is left only if the vehicle gets into a
//!   control mode, armed, by other means (the operator sets it up).
//! * **Overridden**: once engaged, a heartbeat in another mode or disarmed
//!   means someone else took control (a pilot, or one of ArduSub's failsafes).
//!   The driver stops commanding at once, reports it, and does not take
//!   control back: no mode or arm request is ever sent again; restart the
//!   driver to hand control back to it.
//! * A lost link (no heartbeat for `failsafe.link_timeout_s`) is **WaitLink**
//!   again: back in control only if the vehicle is still in the mode and armed
//!   when its heartbeats return; otherwise Overridden (after having been
//!   engaged) or Engaging (before).

use mavlink::dialects::ardupilotmega::{MavCmd, MavResult};
use seaband_link::ardusub::{SubMode, mode_name};

/// Where the driver stands with the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// No vehicle heartbeat (yet, or for the link timeout).
    WaitLink,
    /// Getting the vehicle into a control mode and armed.
    Engaging,
    /// In a control mode and armed: the driver commands.
    Engaged,
    /// A request was refused, or never succeeded: the driver does not command.
    Refused,
    /// The vehicle left the control mode, or was disarmed, after being engaged.
    Overridden,
}

impl Phase {
    /// The name in the status line.
    pub fn label(self) -> &'static str {
        match self {
            Self::WaitLink => "WAIT_LINK",
            Self::Engaging => "ENGAGING",
            Self::Engaged => "ENGAGED",
            Self::Refused => "REFUSED",
            Self::Overridden => "OVERRIDDEN",
        }
    }
}

/// What the state machine needs.
#[derive(Debug, Clone, PartialEq)]
pub struct EngageConfig {
    /// The modes the driver commands in (non-empty).
    pub modes: Vec<SubMode>,
    /// Request this mode (one of `modes`) when the vehicle is in another.
    pub request_mode: Option<SubMode>,
    /// Request arming when the vehicle is disarmed.
    pub arm: bool,
    /// Seconds between repeats of an unsuccessful request.
    pub retry_s: f64,
    /// Requests sent before giving up (≥ 1).
    pub attempts: u32,
}

/// The vehicle as its last heartbeat showed it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct VehicleStatus {
    /// `HEARTBEAT.custom_mode` (ArduSub's mode number).
    pub custom_mode: u32,
    /// `MAV_MODE_FLAG_SAFETY_ARMED`.
    pub armed: bool,
}

impl VehicleStatus {
    /// `GUIDED armed` / `MANUAL disarmed`.
    pub fn describe(&self) -> String {
        format!(
            "{} {}",
            mode_name(self.custom_mode),
            if self.armed { "armed" } else { "disarmed" }
        )
    }
}

/// A request the driver should send now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// `MAV_CMD_DO_SET_MODE` to this mode.
    Mode(SubMode),
    /// `MAV_CMD_COMPONENT_ARM_DISARM`, arm.
    Arm,
}

/// Something worth telling the operator (printed and logged by the driver).
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The first heartbeat after none.
    LinkUp(VehicleStatus),
    /// No heartbeat for the link timeout.
    LinkLost,
    /// A request went out.
    Requested {
        /// What.
        request: Request,
        /// Which attempt (1-based).
        attempt: u32,
        /// Of how many.
        of: u32,
    },
    /// The vehicle answered a request.
    Acknowledged {
        /// Which request (`Arm`, or `Mode` with the mode asked for).
        request: Request,
        /// `MAV_RESULT`.
        result: MavResult,
    },
    /// The driver is in control.
    Engaged(VehicleStatus),
    /// The driver gave up on a request.
    Refused {
        /// Which request.
        request: Request,
        /// The last `COMMAND_ACK` result, if any came.
        result: Option<MavResult>,
        /// Requests sent.
        attempts: u32,
    },
    /// The vehicle left the control mode or was disarmed while engaged.
    Overridden(VehicleStatus),
}

/// `ACCEPTED`, `DENIED`, …: the `MAV_RESULT_` name.
pub fn result_name(r: MavResult) -> String {
    let s = format!("{r:?}");
    s.strip_prefix("MAV_RESULT_").unwrap_or(&s).to_owned()
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let req = |r: &Request| match r {
            Request::Mode(m) => format!("mode {m}"),
            Request::Arm => "arming".to_owned(),
        };
        match self {
            Self::LinkUp(v) => write!(f, "link up: {}", v.describe()),
            Self::LinkLost => write!(f, "link lost: no heartbeat, no motion sent"),
            Self::Requested {
                request,
                attempt,
                of,
            } => write!(f, "requesting {} (attempt {attempt}/{of})", req(request)),
            Self::Acknowledged { request, result } => {
                write!(f, "COMMAND_ACK {}: {}", req(request), result_name(*result))
            }
            Self::Engaged(v) => write!(f, "engaged: {}", v.describe()),
            Self::Refused {
                request,
                result,
                attempts,
            } => write!(
                f,
                "refused: {} {} after {attempts} request(s); not commanding",
                req(request),
                result.map_or("unanswered".to_owned(), result_name)
            ),
            Self::Overridden(v) => write!(
                f,
                "vehicle left the driver's control: now {}; stopped commanding",
                v.describe()
            ),
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Attempts {
    sent: u32,
    last_sent_s: Option<f64>,
    last_result: Option<MavResult>,
    /// DENIED / UNSUPPORTED came back: do not repeat.
    final_no: bool,
}

/// The state machine of the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct Engagement {
    cfg: EngageConfig,
    phase: Phase,
    vehicle: Option<VehicleStatus>,
    was_engaged: bool,
    mode: Attempts,
    arm: Attempts,
    events: Vec<Event>,
}

impl Engagement {
    /// Waiting for the link.
    pub fn new(cfg: EngageConfig) -> Self {
        Self {
            cfg,
            phase: Phase::WaitLink,
            vehicle: None,
            was_engaged: false,
            mode: Attempts::default(),
            arm: Attempts::default(),
            events: Vec::new(),
        }
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The driver may command motion.
    pub fn engaged(&self) -> bool {
        self.phase == Phase::Engaged
    }

    /// The vehicle's last heartbeat (cleared when the link is lost).
    pub fn vehicle(&self) -> Option<VehicleStatus> {
        self.vehicle
    }

    /// The events since the last call.
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    fn in_control_mode(&self, v: &VehicleStatus) -> bool {
        self.cfg
            .modes
            .iter()
            .any(|m| m.custom_mode() == v.custom_mode)
    }

    /// A vehicle heartbeat.
    pub fn on_heartbeat(&mut self, status: VehicleStatus) {
        let first = self.vehicle.is_none();
        self.vehicle = Some(status);
        if first {
            self.events.push(Event::LinkUp(status));
        }
        let ok = self.in_control_mode(&status) && status.armed;
        let next = match (self.phase, ok) {
            // Once someone else took control, the driver never takes it back.
            (Phase::Overridden, _) => Phase::Overridden,
            (_, true) => Phase::Engaged,
            (Phase::Engaged, false) => Phase::Overridden,
            (Phase::WaitLink, false) if self.was_engaged => Phase::Overridden,
            (Phase::WaitLink, false) => Phase::Engaging,
            (p, false) => p,
        };
        if next != self.phase {
            match next {
                Phase::Engaged => self.events.push(Event::Engaged(status)),
                Phase::Overridden => self.events.push(Event::Overridden(status)),
                _ => {}
            }
            self.phase = next;
        }
        if next == Phase::Engaged {
            self.was_engaged = true;
        }
    }

    /// A `COMMAND_ACK` for us.
    pub fn on_ack(&mut self, command: MavCmd, result: MavResult) {
        let (request, attempts) = match command {
            MavCmd::MAV_CMD_DO_SET_MODE => match self.cfg.request_mode {
                Some(m) => (Request::Mode(m), &mut self.mode),
                None => return,
            },
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => (Request::Arm, &mut self.arm),
            _ => return,
        };
        if attempts.sent == 0 {
            return; // not ours
        }
        attempts.last_result = Some(result);
        if matches!(
            result,
            MavResult::MAV_RESULT_DENIED | MavResult::MAV_RESULT_UNSUPPORTED
        ) {
            attempts.final_no = true;
        }
        self.events.push(Event::Acknowledged { request, result });
    }

    /// No heartbeat for the link timeout.
    pub fn on_link_lost(&mut self) {
        if self.vehicle.take().is_some() {
            self.events.push(Event::LinkLost);
        }
        if matches!(self.phase, Phase::Engaging | Phase::Engaged) {
            self.phase = Phase::WaitLink;
        }
    }

    /// The request to send at `now` (s), if any; gives up (Refused) when a
    /// request is spent.
    pub fn poll(&mut self, now_s: f64) -> Option<Request> {
        if self.phase != Phase::Engaging {
            return None;
        }
        let v = self.vehicle?;
        let (request, attempts) = if !self.in_control_mode(&v) {
            (Request::Mode(self.cfg.request_mode?), &mut self.mode)
        } else if !v.armed && self.cfg.arm {
            (Request::Arm, &mut self.arm)
        } else {
            return None; // waiting for the pilot
        };
        let spent = attempts.final_no || attempts.sent >= self.cfg.attempts;
        let waiting = attempts
            .last_sent_s
            .is_some_and(|t| now_s - t < self.cfg.retry_s);
        if spent && (attempts.final_no || !waiting) {
            self.phase = Phase::Refused;
            self.events.push(Event::Refused {
                request,
                result: attempts.last_result,
                attempts: attempts.sent,
            });
            return None;
        }
        if waiting {
            return None;
        }
        attempts.sent += 1;
        attempts.last_sent_s = Some(now_s);
        let attempt = attempts.sent;
        self.events.push(Event::Requested {
            request,
            attempt,
            of: self.cfg.attempts,
        });
        Some(request)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(request_mode: Option<SubMode>, arm: bool) -> EngageConfig {
        EngageConfig {
            modes: vec![SubMode::Guided],
            request_mode,
            arm,
            retry_s: 1.0,
            attempts: 3,
        }
    }

    fn hb(mode: SubMode, armed: bool) -> VehicleStatus {
        VehicleStatus {
            custom_mode: mode.custom_mode(),
            armed,
        }
    }

    #[test]
    fn mode_then_arm_then_engaged() {
        let mut e = Engagement::new(cfg(Some(SubMode::Guided), true));
        assert_eq!(e.phase(), Phase::WaitLink);
        assert_eq!(e.poll(0.0), None);
        e.on_heartbeat(hb(SubMode::Manual, false));
        assert_eq!(e.phase(), Phase::Engaging);
        assert_eq!(e.poll(0.0), Some(Request::Mode(SubMode::Guided)));
        // Not again before the retry time, even with an ACCEPTED.
        e.on_ack(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED);
        assert_eq!(e.poll(0.5), None);
        e.on_heartbeat(hb(SubMode::Guided, false));
        assert_eq!(e.poll(0.6), Some(Request::Arm));
        assert!(!e.engaged());
        e.on_heartbeat(hb(SubMode::Guided, true));
        assert!(e.engaged());
        assert_eq!(e.poll(5.0), None);
        let events: Vec<String> = e.take_events().iter().map(ToString::to_string).collect();
        assert_eq!(
            events,
            [
                "link up: MANUAL disarmed",
                "requesting mode GUIDED (attempt 1/3)",
                "COMMAND_ACK mode GUIDED: ACCEPTED",
                "requesting arming (attempt 1/3)",
                "engaged: GUIDED armed"
            ]
        );
    }

    #[test]
    fn denied_stops_at_once_and_is_reported() {
        let mut e = Engagement::new(cfg(Some(SubMode::Guided), true));
        e.on_heartbeat(hb(SubMode::Manual, false));
        assert_eq!(e.poll(0.0), Some(Request::Mode(SubMode::Guided)));
        e.on_ack(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_DENIED);
        assert_eq!(e.poll(0.1), None);
        assert_eq!(e.phase(), Phase::Refused);
        let last = e.take_events().pop().unwrap();
        assert_eq!(
            last.to_string(),
            "refused: mode GUIDED DENIED after 1 request(s); not commanding"
        );
        // Nothing more is sent, whatever the heartbeats say ...
        e.on_heartbeat(hb(SubMode::Manual, true));
        assert_eq!(e.poll(10.0), None);
        assert!(!e.engaged());
        // ... unless the operator puts the vehicle into GUIDED, armed.
        e.on_heartbeat(hb(SubMode::Guided, true));
        assert!(e.engaged());
    }

    #[test]
    fn failed_or_unanswered_requests_are_bounded() {
        let mut e = Engagement::new(cfg(Some(SubMode::Guided), true));
        e.on_heartbeat(hb(SubMode::Guided, false));
        let mut sent = Vec::new();
        for k in 0..100 {
            let t = 0.25 * f64::from(k);
            if let Some(r) = e.poll(t) {
                sent.push((t, r));
                e.on_ack(
                    MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                    MavResult::MAV_RESULT_FAILED,
                );
            }
        }
        assert_eq!(
            sent,
            [
                (0.0, Request::Arm),
                (1.0, Request::Arm),
                (2.0, Request::Arm)
            ]
        );
        assert_eq!(e.phase(), Phase::Refused);
        let refused = e.take_events().pop().unwrap();
        assert!(
            refused.to_string().contains("arming FAILED after 3"),
            "{refused}"
        );
        // Without any answer, the same bound.
        let mut e = Engagement::new(cfg(Some(SubMode::Guided), false));
        e.on_heartbeat(hb(SubMode::Manual, true));
        let n = (0..100)
            .filter(|k| e.poll(0.25 * f64::from(*k)).is_some())
            .count();
        assert_eq!(n, 3);
        assert!(
            e.take_events()
                .pop()
                .unwrap()
                .to_string()
                .contains("unanswered")
        );
    }

    #[test]
    fn without_requests_it_waits_for_the_pilot() {
        let mut e = Engagement::new(cfg(None, false));
        e.on_heartbeat(hb(SubMode::Manual, false));
        for k in 0..50 {
            assert_eq!(e.poll(f64::from(k)), None);
        }
        assert_eq!(e.phase(), Phase::Engaging);
        e.on_heartbeat(hb(SubMode::Guided, false));
        assert_eq!(e.poll(60.0), None);
        e.on_heartbeat(hb(SubMode::Guided, true));
        assert!(e.engaged());
    }

    #[test]
    fn a_pilot_taking_over_is_final_but_a_link_gap_is_not() {
        let mut e = Engagement::new(cfg(Some(SubMode::Guided), true));
        e.on_heartbeat(hb(SubMode::Guided, true));
        assert!(e.engaged());
        // A link gap with the vehicle still in GUIDED, armed: engaged again.
        e.on_link_lost();
        assert_eq!(e.phase(), Phase::WaitLink);
        e.on_heartbeat(hb(SubMode::Guided, true));
        assert!(e.engaged());
        // The pilot switches to MANUAL: overridden; no request is ever sent again.
        e.on_heartbeat(hb(SubMode::Manual, true));
        assert_eq!(e.phase(), Phase::Overridden);
        assert_eq!(e.poll(100.0), None);
        e.on_heartbeat(hb(SubMode::Guided, true));
        assert_eq!(e.phase(), Phase::Overridden, "control is not taken back");
        // A failsafe during a link gap (disarmed when the link returns): overridden too.
        let mut e = Engagement::new(cfg(None, false));
        e.on_heartbeat(hb(SubMode::Guided, true));
        e.on_link_lost();
        e.on_heartbeat(hb(SubMode::AltHold, true));
        assert_eq!(e.phase(), Phase::Overridden);
        let texts: Vec<String> = e.take_events().iter().map(ToString::to_string).collect();
        assert_eq!(
            texts.last().unwrap(),
            "vehicle left the driver's control: now ALT_HOLD armed; stopped commanding"
        );
    }

    #[test]
    fn acks_for_requests_never_sent_are_ignored() {
        let mut e = Engagement::new(cfg(Some(SubMode::Guided), true));
        e.on_heartbeat(hb(SubMode::Manual, false));
        e.on_ack(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            MavResult::MAV_RESULT_DENIED,
        );
        assert_eq!(e.poll(0.0), Some(Request::Mode(SubMode::Guided)));
        e.on_heartbeat(hb(SubMode::Guided, false));
        assert_eq!(
            e.poll(0.1),
            Some(Request::Arm),
            "the foreign DENIED did not count"
        );
    }
}
