//! What the driver does with each accepted MAVLink frame, and with the feeds.
//!
//! From the vehicle `(vehicle_system_id, vehicle_component_id)`:
//!
//! * `HEARTBEAT` — the link is alive; its mode and armed flag drive
//!   [`crate::engage`]. The first one after none restarts the stream requests.
//! * `COMMAND_ACK` addressed to us (its MAVLink 2 target fields, or none
//!   filled in) — for mode and arming ([`crate::engage`]) and
//!   `SET_MESSAGE_INTERVAL` ([`crate::streams`]). Acknowledgements addressed
//!   to another GCS on the same link (QGroundControl) are not ours.
//! * `LOCAL_POSITION_NED`, `ATTITUDE`, `ODOMETRY` — the state
//!   ([`crate::state`]).
//! * `STATUSTEXT` — printed (ArduSub explains refusals there, e.g.
//!   "PreArm: …").
//!
//! From the vehicle or a mission peer, addressed to us: `MISSION_COUNT` and
//! `MISSION_ITEM_INT` ([`crate::mission`]) when `mission.source = "mavlink"`.
//!
//! Everything else is counted, in one of two counters:
//!
//! * `unexpected` — a message addressed to us (`target_system` = our system
//!   id, `target_component` = ours or 0) that the driver cannot act on: a
//!   command or request it does not implement, or a mission upload when it
//!   takes waypoints from its config. Someone expects an answer that will not
//!   come.
//! * `ignored` — everything else: ArduSub's ordinary telemetry (`SYS_STATUS`,
//!   `VFR_HUD`, `GLOBAL_POSITION_INT`, `PARAM_VALUE`, …), broadcasts, and
//!   traffic addressed to other components.

use mavlink::Message;
use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage};
use seaband_link::ardusub::is_armed;
use seaband_link::codec::Frame;

use crate::config::{StateSource, WaypointSource};
use crate::driver::Driver;
use crate::engage::VehicleStatus;
use crate::feeds::{parse_fix, parse_obstacle};
use crate::messages;
use crate::mission::{ItemIn, MissionError, MissionReply};
use crate::navigator::Navigator;

impl<N: Navigator> Driver<N> {
    fn addressed_to_us(&self, sys: u8, comp: u8) -> bool {
        sys == self.cfg.link.system_id && (comp == self.cfg.link.component_id || comp == 0)
    }

    /// Handles one accepted MAVLink frame (see the [module docs](self)).
    pub fn handle(&mut self, f: Frame) {
        let now = self.now_s();
        let h = f.header;
        let from = (u8::try_from(h.system_id).unwrap_or(0), h.component_id);
        let from_vehicle = from == self.vehicle_target();
        let mavlink_state = self.cfg.link.state_source == StateSource::Mavlink;
        let ack_for_us = f
            .command_ack_target()
            .is_none_or(|(s, c)| self.addressed_to_us(s, c));
        let mission_type = f.mission_type();
        match f.message {
            MavMessage::HEARTBEAT(hb) if from_vehicle => {
                if !self.link_up(now) {
                    self.streams.restart();
                }
                self.last_heartbeat_s = Some(now);
                self.engagement.on_heartbeat(VehicleStatus {
                    custom_mode: hb.custom_mode,
                    armed: is_armed(hb.base_mode.bits()),
                });
            }
            MavMessage::COMMAND_ACK(a) if from_vehicle && ack_for_us => match a.command {
                MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => self.streams.on_ack(a.result),
                MavCmd::MAV_CMD_DO_SET_MODE | MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                    self.engagement.on_ack(a.command, a.result)
                }
                _ => self.link.counters.ignored += 1,
            },
            MavMessage::LOCAL_POSITION_NED(p) if from_vehicle && mavlink_state => {
                if self.state.on_local_position(
                    now,
                    p.time_boot_ms,
                    [p.x, p.y, p.z],
                    [p.vx, p.vy, p.vz],
                ) {
                    self.new_state = true;
                }
            }
            MavMessage::ATTITUDE(a) if from_vehicle => {
                // With the positioning feed the heading still comes from ATTITUDE
                // unless the feed carries one (it then overwrites this).
                self.state.on_attitude(now, a.yaw, a.yawspeed);
            }
            MavMessage::ODOMETRY(o) if from_vehicle && mavlink_state => {
                let ok = self.state.on_odometry(
                    now,
                    (o.time_usec / 1000) as u32,
                    o.frame_id as u32 as u8,
                    o.child_frame_id as u32 as u8,
                    [o.x, o.y, o.z],
                    o.q,
                    [o.vx, o.vy, o.vz],
                    o.yawspeed,
                );
                if ok {
                    self.new_state = true;
                }
            }
            MavMessage::ESC_INFO(e) if from_vehicle && self.cfg.vehicle.failed_motors_from_esc => {
                self.on_esc_info(e.index, e.count, e.failure_flags);
            }
            MavMessage::STATUSTEXT(t) if from_vehicle => {
                let end = t.text.iter().position(|b| *b == 0).unwrap_or(t.text.len());
                let text = String::from_utf8_lossy(&t.text[..end]).trim().to_owned();
                self.event(format!("vehicle says ({:?}): {text}", t.severity));
            }
            MavMessage::MISSION_COUNT(c)
                if self.addressed_to_us(c.target_system, c.target_component) =>
            {
                if self.cfg.mission.source != WaypointSource::Mavlink {
                    self.link.counters.unexpected += 1;
                    return;
                }
                self.mission_uploader = from;
                let r = if mission_type != Some(0) {
                    // A fence or rally upload: not waypoints.
                    MissionReply::Rejected(MissionError::Unsupported)
                } else {
                    self.mission.on_count(now, c.count)
                };
                self.mission_reply(r);
            }
            MavMessage::MISSION_ITEM_INT(i)
                if self.addressed_to_us(i.target_system, i.target_component) =>
            {
                if self.cfg.mission.source != WaypointSource::Mavlink
                    || from != self.mission_uploader
                {
                    self.link.counters.unexpected += 1;
                    return;
                }
                let r = self.mission.on_item(
                    now,
                    ItemIn {
                        seq: i.seq,
                        frame: i.frame as u32 as u8,
                        command: i.command as u32 as u16,
                        x: i.x,
                        y: i.y,
                        z: i.z,
                    },
                );
                self.mission_reply(r);
            }
            m => {
                let for_us = match (m.target_system_id(), m.target_component_id()) {
                    (Some(s), c) => s != 0 && self.addressed_to_us(s, c.unwrap_or(0)),
                    (None, _) => false,
                };
                if for_us {
                    self.link.counters.unexpected += 1;
                } else {
                    self.link.counters.ignored += 1;
                }
            }
        }
    }

    /// `ESC_INFO` from the vehicle: ESCs `index .. index + 4` (those below `count`), each
    /// failed when its `failure_flags` is non-zero. On a change the navigator gets the union
    /// with the config's `failed_motors` (issue 16 §2), and an event says what it costs.
    fn on_esc_info(&mut self, index: u8, count: u8, flags: [u16; 4]) {
        let mut changed = false;
        for (k, f) in flags.iter().enumerate() {
            let esc = usize::from(index) + k;
            if esc >= usize::from(count) {
                break;
            }
            changed |= if *f != 0 {
                self.esc_failed.insert(esc)
            } else {
                self.esc_failed.remove(&esc)
            };
        }
        if !changed {
            return;
        }
        let mut failed: Vec<usize> = self.cfg.vehicle.failed_motors.clone();
        failed.extend(self.esc_failed.iter().copied());
        failed.sort_unstable();
        failed.dedup();
        let text = match self.navigator_mut().set_failed_thrusters(&failed) {
            Ok(Some(line)) => format!("ESC_INFO: {line}"),
            Ok(None) => format!("ESC_INFO: failed motors {failed:?}; all thrusters healthy"),
            Err(e) => format!("ESC_INFO: failed motors {failed:?} refused: {e}"),
        };
        self.event(text);
    }

    pub(crate) fn mission_reply(&mut self, r: MissionReply) {
        let to = self.mission_uploader;
        match r {
            MissionReply::None => {}
            MissionReply::Request(seq) => {
                self.link.send(&messages::mission_request(to, seq));
            }
            MissionReply::Accepted(w) => {
                self.link.send(&messages::mission_ack(to, None));
                self.report.missions_uploaded += 1;
                self.report.waypoints_total = w.len();
                self.report.waypoints_reached = 0;
                self.event(format!(
                    "mission of {} waypoint(s) accepted from {}/{}",
                    w.len(),
                    to.0,
                    to.1
                ));
                #[cfg(feature = "rerun")]
                if let Some(live) = &self.live {
                    live.set_mission(&w);
                }
                self.waypoints = w;
                self.mission_pending = true;
            }
            MissionReply::Rejected(e) => {
                self.link.send(&messages::mission_ack(to, Some(e)));
                self.event(format!(
                    "mission upload from {}/{} refused: {e:?}",
                    to.0, to.1
                ));
            }
        }
    }

    /// Reads the positioning and obstacle feeds.
    pub(crate) fn drain_feeds(&mut self) {
        let now = self.now_s();
        if let Some(feed) = self.positioning.as_mut() {
            let mut newest: Option<crate::feeds::PositionFix> = None;
            let mut last_t = f64::NEG_INFINITY;
            feed.drain(|l| match parse_fix(l) {
                Some(f) if f.t > last_t => {
                    last_t = f.t;
                    newest = Some(f);
                    Ok(true)
                }
                Some(_) => Ok(false),
                None => Err(()),
            });
            if let Some(f) = newest
                && self.cfg.link.state_source == StateSource::Positioning
            {
                self.state.on_fix(now, f.position, f.heading);
                self.new_state = true;
            }
        }
        if let Some(feed) = self.obstacle_feed.as_mut() {
            let table = &mut self.obstacles;
            feed.drain(|l| match parse_obstacle(l, now) {
                Some(u) => Ok(table.apply(u)),
                None => Err(()),
            });
        }
    }
}
