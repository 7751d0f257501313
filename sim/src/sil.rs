//! Software-in-the-loop over MAVLink: the simulated vehicle poses as an ArduSub
//! vehicle, so the real `seaband-driver` binary steers it over UDP.
//!
//! [`MavlinkSil`] implements [`ExternalCommand`]. On each GNC step
//! ([`ExternalCommand::exchange`]) it
//!
//! 1. reads every waiting datagram and keeps the latest setpoint from the
//!    configured GCS peer (`SET_POSITION_TARGET_LOCAL_NED` velocity + yaw in
//!    GUIDED mode, `MANUAL_CONTROL` in MANUAL/STABILIZE/ALT_HOLD), answers
//!    `COMMAND_LONG` arm/disarm and set-mode with `COMMAND_ACK`;
//! 2. sends a `HEARTBEAT` (about 1 Hz of simulated time: `MAV_TYPE_SUBMARINE`,
//!    `MAV_AUTOPILOT_ARDUPILOTMEGA`, the current mode and armed flag), and
//!    `ATTITUDE` + `LOCAL_POSITION_NED` (one datagram, in that order) with
//!    `time_boot_ms` = simulated time, as system 1, component 1;
//! 3. **lock-step**: if the peer is alive, it waits up to
//!    [`SilConfig::lockstep_timeout_s`] (wall time) for the answer to *this*
//!    state — a `SET_POSITION_TARGET_LOCAL_NED` whose `time_boot_ms` is at
//!    least the published one (the driver echoes the state's time), or any
//!    `MANUAL_CONTROL` received after publishing (it carries no time; the
//!    driver in lock-step, `loop.cycle_on_state`, sends one only in answer to a
//!    state while the state is fresh) — then returns the setpoint.
//!
//! So the simulator runs as fast as the driver answers, faster than real time
//! on loopback, and a run is reproducible step for step. Without an answer it
//! steps on (the vehicle does what the last setpoint said, until it is older
//! than [`SilConfig::setpoint_timeout_s`] of simulated time: then it holds, as
//! ArduSub's GUIDED velocity timeout does).
//!
//! Only the configured peer can steer: datagrams from another address than
//! the peer's (with `udpin:`, the address of the first accepted packet,
//! pinned), frames that are not CRC-valid MAVLink, and frames from another
//! `(system, component)` are counted in [`SilCounters`] and dropped.
//!
//! At the first exchange it waits up to [`SilConfig::wait_for_peer_s`] for the
//! peer's first packet, so the simulator can be started before the driver.

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use mavlink::MavHeader;
use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, COMMAND_ACK_DATA, HEARTBEAT_DATA, LOCAL_POSITION_NED_DATA, MavAutopilot, MavCmd,
    MavFrame, MavMessage, MavModeFlag, MavResult, MavState, MavType, PositionTargetTypemask,
};
use seaband_link::address::{LinkAddress, parse_link_address};
use seaband_link::codec;

use crate::external::{ExternalCommand, ExternalSetpoint, ExternalState};

/// ArduSub `custom_mode` of GUIDED.
pub const MODE_GUIDED: u32 = 4;
/// ArduSub `custom_mode` of MANUAL.
pub const MODE_MANUAL: u32 = 19;
/// ArduSub `custom_mode` of STABILIZE.
pub const MODE_STABILIZE: u32 = 0;
/// ArduSub `custom_mode` of ALT_HOLD.
pub const MODE_ALT_HOLD: u32 = 2;

/// Settings of the SIL link.
#[derive(Debug, Clone, PartialEq)]
pub struct SilConfig {
    /// Our (the vehicle's) system id. Default 1 (ArduSub).
    pub system_id: u8,
    /// Our component id. Default 1 (autopilot).
    pub component_id: u8,
    /// The GCS peer's system id (the driver). Default 255.
    pub gcs_system_id: u8,
    /// The GCS peer's component id. Default 190.
    pub gcs_component_id: u8,
    /// Wall time to wait for the answer to each published state (s). Default 3, the
    /// peer timeout: on a loaded machine the driver may answer late, and a step
    /// taken without its answer would make the run depend on the load.
    pub lockstep_timeout_s: f64,
    /// Wall time to wait for the peer at the first exchange (s). Default 30.
    pub wait_for_peer_s: f64,
    /// No packet from the peer for this long (wall time) → lost: stop waiting (s). Default 3.
    pub peer_timeout_s: f64,
    /// A setpoint older than this (simulated time) is dropped → hold (s). Default 3.
    pub setpoint_timeout_s: f64,
    /// Heartbeat period (simulated time, s). Default 1.
    pub heartbeat_period_s: f64,
    /// Force of a full `MANUAL_CONTROL` deflection `[X, Y, Z, N]` (N, N·m). Default
    /// `[332, 332, 235, 80]`: four 117.5 N horizontal thrusters at 45° and two
    /// vertical ones of the Argus Mini (Sec. 6.1, App. A); yaw assumed.
    pub manual_control_full_scale: [f64; 4],
    /// The mode at start. Default GUIDED ([`MODE_GUIDED`]).
    pub initial_mode: u32,
    /// Armed at start. Default true.
    pub initially_armed: bool,
    /// Stop publishing state (position, attitude) after this simulated time (s),
    /// heartbeats continue: a fault injection for the driver's stale-state failsafe.
    /// Default `None`.
    pub stop_state_after_s: Option<f64>,
}

impl Default for SilConfig {
    fn default() -> Self {
        Self {
            system_id: 1,
            component_id: 1,
            gcs_system_id: 255,
            gcs_component_id: 190,
            lockstep_timeout_s: 3.0,
            wait_for_peer_s: 30.0,
            peer_timeout_s: 3.0,
            setpoint_timeout_s: 3.0,
            heartbeat_period_s: 1.0,
            manual_control_full_scale: [332.0, 332.0, 235.0, 80.0],
            initial_mode: MODE_GUIDED,
            initially_armed: true,
            stop_state_after_s: None,
        }
    }
}

/// Errors opening the link.
#[derive(Debug, thiserror::Error)]
pub enum SilError {
    /// Not `udpin:HOST:PORT` / `udpout:HOST:PORT`.
    #[error("`{0}`: expected udpin:HOST:PORT or udpout:HOST:PORT")]
    Address(String),
    /// The socket could not be opened.
    #[error("{address}: {source}")]
    Socket {
        /// The address.
        address: String,
        /// The error.
        source: std::io::Error,
    },
}

/// Counters of the SIL link.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SilCounters {
    /// Datagrams received.
    pub datagrams: u64,
    /// Messages accepted from the peer.
    pub accepted: u64,
    /// Datagrams without a valid MAVLink frame.
    pub malformed: u64,
    /// Frames from an unknown system/component.
    pub unknown_peer: u64,
    /// Datagrams from an address other than the peer's.
    pub wrong_address: u64,
    /// Accepted messages not used (other types, unsupported frames or masks,
    /// non-finite values, wrong mode).
    pub ignored: u64,
    /// Setpoints applied.
    pub setpoints: u64,
    /// Exchanges that waited the full lock-step timeout without an answer.
    pub lockstep_timeouts: u64,
    /// Messages sent.
    pub sent: u64,
}

/// The simulator's MAVLink side (see the [module docs](self)).
#[derive(Debug)]
pub struct MavlinkSil {
    socket: UdpSocket,
    peer: Option<SocketAddr>,
    fixed_peer: bool,
    cfg: SilConfig,
    /// Counters.
    pub counters: SilCounters,
    sequence: u8,
    setpoint: Option<(f64, ExternalSetpoint)>,
    answered: bool,
    published_ms: u32,
    last_peer_rx: Option<Instant>,
    next_heartbeat_s: f64,
    first_exchange: bool,
    mode: u32,
    armed: bool,
    now_s: f64,
    buf: Vec<u8>,
}

impl MavlinkSil {
    /// Opens `address` (`udpin:HOST:PORT` binds and waits for the driver,
    /// `udpout:HOST:PORT` sends to it).
    pub fn open(address: &str, cfg: SilConfig) -> Result<Self, SilError> {
        // One address notation for the driver and the SIL: seaband-link's.
        let (is_in, addr) = match parse_link_address(address) {
            Ok(LinkAddress::UdpIn(a)) => (true, a),
            Ok(LinkAddress::UdpOut(a)) => (false, a),
            Err(_) => return Err(SilError::Address(address.to_owned())),
        };
        let sock_err = |source| SilError::Socket {
            address: address.to_owned(),
            source,
        };
        let (socket, peer) = if is_in {
            (UdpSocket::bind(addr).map_err(sock_err)?, None)
        } else {
            let local = if addr.is_ipv4() {
                "0.0.0.0:0"
            } else {
                "[::]:0"
            };
            (UdpSocket::bind(local).map_err(sock_err)?, Some(addr))
        };
        Ok(Self {
            socket,
            peer,
            fixed_peer: !is_in,
            mode: cfg.initial_mode,
            armed: cfg.initially_armed,
            cfg,
            counters: SilCounters::default(),
            sequence: 0,
            setpoint: None,
            answered: false,
            published_ms: 0,
            last_peer_rx: None,
            next_heartbeat_s: 0.0,
            first_exchange: true,
            now_s: 0.0,
            buf: vec![0; 65536],
        })
    }

    /// The local socket address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The current ArduSub mode and armed flag.
    pub fn mode(&self) -> (u32, bool) {
        (self.mode, self.armed)
    }

    fn peer_alive(&self) -> bool {
        self.last_peer_rx
            .is_some_and(|t| t.elapsed().as_secs_f64() <= self.cfg.peer_timeout_s)
    }

    fn send(&mut self, msgs: &[MavMessage]) {
        let Some(peer) = self.peer else { return };
        let mut out = Vec::with_capacity(128 * msgs.len());
        for m in msgs {
            let header = MavHeader {
                system_id: self.cfg.system_id.into(),
                component_id: self.cfg.component_id,
                sequence: self.sequence,
            };
            self.sequence = self.sequence.wrapping_add(1);
            out.extend_from_slice(&codec::encode(header, m, None));
        }
        if self.socket.send_to(&out, peer).is_ok() {
            self.counters.sent += msgs.len() as u64;
        }
    }

    fn heartbeat(&self) -> MavMessage {
        let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
        if self.armed {
            base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
        }
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: self.mode,
            mavtype: MavType::MAV_TYPE_SUBMARINE,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            base_mode: base,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    /// Receives one datagram (waiting up to `timeout`, `None` = not at all) and
    /// handles it. Returns `false` when nothing was waiting.
    fn receive(&mut self, timeout: Option<Duration>) -> bool {
        let ok = match timeout {
            None => self.socket.set_nonblocking(true),
            Some(t) => self.socket.set_nonblocking(false).and_then(|_| {
                self.socket
                    .set_read_timeout(Some(t.max(Duration::from_micros(100))))
            }),
        };
        if ok.is_err() {
            return false;
        }
        let (n, from) = match self.socket.recv_from(&mut self.buf) {
            Ok(x) => x,
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => return true,
            Err(_) => return false,
        };
        self.counters.datagrams += 1;
        if let Some(p) = self.peer
            && p != from
        {
            self.counters.wrong_address += 1;
            return true;
        }
        // The driver's decoder (seaband-link): every CRC-valid frame of the datagram.
        let decoded = codec::decode_datagram(&self.buf[..n], None);
        if decoded.frames.is_empty() || decoded.malformed {
            self.counters.malformed += 1;
        }
        for frame in decoded.frames {
            let (h, m) = (frame.header, frame.message);
            let from_gcs = h.system_id == u32::from(self.cfg.gcs_system_id)
                && h.component_id == self.cfg.gcs_component_id;
            if !from_gcs {
                self.counters.unknown_peer += 1;
                continue;
            }
            self.counters.accepted += 1;
            self.last_peer_rx = Some(Instant::now());
            if self.peer.is_none() && !self.fixed_peer {
                self.peer = Some(from);
            }
            self.handle(m);
        }
        true
    }

    fn handle(&mut self, m: MavMessage) {
        match m {
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(s) => {
                if s.time_boot_ms >= self.published_ms {
                    self.answered = true;
                }
                let mask = s.type_mask;
                let velocity_used = !mask.intersects(
                    PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VX_IGNORE
                        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VY_IGNORE
                        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VZ_IGNORE,
                );
                let yaw_used =
                    !mask.contains(PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE);
                let v = [f64::from(s.vx), f64::from(s.vy), f64::from(s.vz)];
                let yaw = f64::from(s.yaw);
                let finite = v.iter().all(|x| x.is_finite()) && yaw.is_finite();
                if s.target_system != self.cfg.system_id
                    || s.coordinate_frame != MavFrame::MAV_FRAME_LOCAL_NED
                    || !velocity_used
                    || !yaw_used
                    || !finite
                    || !self.armed
                    || self.mode != MODE_GUIDED
                {
                    self.counters.ignored += 1;
                    return;
                }
                self.counters.setpoints += 1;
                self.setpoint = Some((
                    self.now_s,
                    ExternalSetpoint::Velocity {
                        velocity_world: v,
                        heading: yaw,
                    },
                ));
            }
            MavMessage::MANUAL_CONTROL(mc) => {
                self.answered = true;
                let manual_mode = matches!(self.mode, MODE_MANUAL | MODE_STABILIZE | MODE_ALT_HOLD);
                if mc.target != self.cfg.system_id || !self.armed || !manual_mode {
                    self.counters.ignored += 1;
                    return;
                }
                let s = self.cfg.manual_control_full_scale;
                let axis = |v: i16, scale: f64| (f64::from(v) / 1000.0).clamp(-1.0, 1.0) * scale;
                // ArduSub throttle: 500 neutral, 1000 full up (−Z in FRD).
                let tau = [
                    axis(mc.x, s[0]),
                    axis(mc.y, s[1]),
                    ((500.0 - f64::from(mc.z)) / 500.0).clamp(-1.0, 1.0) * s[2],
                    axis(mc.r, s[3]),
                ];
                self.counters.setpoints += 1;
                self.setpoint = Some((self.now_s, ExternalSetpoint::Force { tau }));
            }
            MavMessage::COMMAND_LONG(c) if c.target_system == self.cfg.system_id => {
                let result = match c.command {
                    MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                        self.armed = c.param1 > 0.5;
                        MavResult::MAV_RESULT_ACCEPTED
                    }
                    MavCmd::MAV_CMD_DO_SET_MODE => {
                        let mode = c.param2;
                        if mode.is_finite()
                            && [MODE_GUIDED, MODE_MANUAL, MODE_STABILIZE, MODE_ALT_HOLD]
                                .contains(&(mode as u32))
                        {
                            self.mode = mode as u32;
                            MavResult::MAV_RESULT_ACCEPTED
                        } else {
                            MavResult::MAV_RESULT_UNSUPPORTED
                        }
                    }
                    _ => MavResult::MAV_RESULT_UNSUPPORTED,
                };
                let ack = MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                    command: c.command,
                    result,
                });
                self.send(&[ack]);
            }
            MavMessage::HEARTBEAT(_) => {}
            _ => self.counters.ignored += 1,
        }
    }
}

impl ExternalCommand for MavlinkSil {
    fn exchange(&mut self, state: &ExternalState) -> Option<ExternalSetpoint> {
        self.now_s = state.time_s;
        if self.first_exchange {
            self.first_exchange = false;
            let start = Instant::now();
            let mut next_hb = start;
            while !self.peer_alive() && start.elapsed().as_secs_f64() < self.cfg.wait_for_peer_s {
                if self.fixed_peer && Instant::now() >= next_hb {
                    let hb = self.heartbeat();
                    self.send(&[hb]);
                    next_hb += Duration::from_secs(1);
                }
                self.receive(Some(Duration::from_millis(50)));
            }
        }
        while self.receive(None) {}

        if state.time_s >= self.next_heartbeat_s {
            let hb = self.heartbeat();
            self.send(&[hb]);
            self.next_heartbeat_s = state.time_s + self.cfg.heartbeat_period_s;
        }
        let publish = self
            .cfg
            .stop_state_after_s
            .is_none_or(|t| state.time_s <= t);
        if publish {
            let ms = (state.time_s.max(0.0) * 1000.0)
                .round()
                .min(f64::from(u32::MAX)) as u32;
            self.published_ms = ms;
            let (s, c) = state.heading.sin_cos();
            let [u, v, w] = state.velocity_body;
            let attitude = MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: ms,
                yaw: state.heading as f32,
                yawspeed: state.yaw_rate as f32,
                ..Default::default()
            });
            let position = MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                time_boot_ms: ms,
                x: state.position[0] as f32,
                y: state.position[1] as f32,
                z: state.position[2] as f32,
                vx: (c * u - s * v) as f32,
                vy: (s * u + c * v) as f32,
                vz: w as f32,
            });
            self.answered = false;
            self.send(&[attitude, position]);
            if self.peer_alive() {
                let deadline =
                    Instant::now() + Duration::from_secs_f64(self.cfg.lockstep_timeout_s);
                while !self.answered {
                    let left = deadline.saturating_duration_since(Instant::now());
                    if left.is_zero() {
                        self.counters.lockstep_timeouts += 1;
                        break;
                    }
                    self.receive(Some(left));
                }
            }
        }
        match self.setpoint {
            Some((t, sp)) if state.time_s - t <= self.cfg.setpoint_timeout_s => Some(sp),
            Some(_) => Some(ExternalSetpoint::Hold),
            None => None,
        }
    }

    /// The peer is alive (a packet within [`SilConfig::peer_timeout_s`] of wall time).
    fn still_steering(&self) -> bool {
        self.peer_alive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::MavlinkReader;
    use mavlink::dialects::ardupilotmega::{
        MANUAL_CONTROL_DATA, SET_POSITION_TARGET_LOCAL_NED_DATA,
    };

    fn frame(sys: u8, comp: u8, m: &MavMessage) -> Vec<u8> {
        let mut out = Vec::new();
        let h = MavHeader {
            system_id: sys.into(),
            component_id: comp,
            sequence: 0,
        };
        mavlink::write_v2_msg(&mut out, h, m).unwrap();
        out
    }

    fn velocity(ms: u32, vx: f32) -> MavMessage {
        MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
            time_boot_ms: ms,
            target_system: 1,
            target_component: 1,
            coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
            type_mask: PositionTargetTypemask::from_bits_truncate(0b1001_1100_0111),
            vx,
            yaw: 0.5,
            ..Default::default()
        })
    }

    fn recv_all(sock: &UdpSocket) -> Vec<MavMessage> {
        let mut buf = [0u8; 2048];
        let mut out = Vec::new();
        while let Ok((n, _)) = sock.recv_from(&mut buf) {
            let mut r = MavlinkReader::new(&buf[..n]);
            while let Ok((_, m)) = r.read_any_message::<MavMessage>() {
                out.push(m);
            }
        }
        out
    }

    #[test]
    fn documented_defaults_hold() {
        let c = SilConfig::default();
        assert_eq!((c.system_id, c.component_id), (1, 1));
        assert_eq!((c.gcs_system_id, c.gcs_component_id), (255, 190));
        assert_eq!(c.lockstep_timeout_s, 3.0);
        assert_eq!(c.wait_for_peer_s, 30.0);
        assert_eq!(c.peer_timeout_s, 3.0);
        assert_eq!(c.setpoint_timeout_s, 3.0);
        assert_eq!(c.heartbeat_period_s, 1.0);
        assert_eq!(c.manual_control_full_scale, [332.0, 332.0, 235.0, 80.0]);
        assert_eq!(c.initial_mode, MODE_GUIDED);
        assert!(c.initially_armed);
        assert_eq!(c.stop_state_after_s, None);
        assert!(matches!(
            MavlinkSil::open("tcp:1.2.3.4:5", c),
            Err(SilError::Address(_))
        ));
    }

    /// A driver stand-in on a thread: answers each LOCAL_POSITION_NED with a
    /// velocity setpoint echoing its time; an intruder sends garbage and a
    /// frame from system 42.
    #[test]
    fn lockstep_exchange_with_a_peer_and_intruders() {
        let cfg = SilConfig {
            wait_for_peer_s: 5.0,
            ..SilConfig::default()
        };
        let mut sil = MavlinkSil::open("udpin:127.0.0.1:0", cfg).unwrap();
        let addr = sil.local_addr().unwrap();
        let gcs = UdpSocket::bind("127.0.0.1:0").unwrap();
        gcs.set_read_timeout(Some(Duration::from_millis(200)))
            .unwrap();
        let intruder = UdpSocket::bind("127.0.0.1:0").unwrap();
        intruder.send_to(b"\xfd\x10 not mavlink", addr).unwrap();
        intruder
            .send_to(&frame(42, 1, &velocity(u32::MAX, 9.0)), addr)
            .unwrap();
        let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA::default());
        gcs.send_to(&frame(255, 190, &hb), addr).unwrap();
        let g = gcs.try_clone().unwrap();
        let answerer = std::thread::spawn(move || {
            let mut buf = [0u8; 2048];
            let mut answered = 0;
            while answered < 3 {
                let Ok((n, from)) = g.recv_from(&mut buf) else {
                    break;
                };
                let mut r = MavlinkReader::new(&buf[..n]);
                while let Ok((_, m)) = r.read_any_message::<MavMessage>() {
                    if let MavMessage::LOCAL_POSITION_NED(p) = m {
                        let vx = p.time_boot_ms as f32 / 1000.0;
                        g.send_to(&frame(255, 190, &velocity(p.time_boot_ms, vx)), from)
                            .unwrap();
                        answered += 1;
                    }
                }
            }
            answered
        });
        for k in 1..=3 {
            let t = 0.1 * f64::from(k);
            let sp = sil.exchange(&ExternalState {
                time_s: t,
                position: [1.0, 2.0, 3.0],
                ..ExternalState::default()
            });
            // Lock-step: the answer to *this* state (vx = t) is applied, not an older one.
            match sp {
                Some(ExternalSetpoint::Velocity {
                    velocity_world,
                    heading,
                }) => {
                    assert!(
                        (velocity_world[0] - t).abs() < 1e-6,
                        "step {k}: {velocity_world:?}"
                    );
                    assert!((heading - 0.5).abs() < 1e-6);
                }
                other => panic!("step {k}: {other:?}"),
            }
        }
        assert_eq!(answerer.join().unwrap(), 3);
        // Intruder packets may still be queued behind the answers; drain them.
        while sil.receive(None) {}
        assert_eq!(sil.counters.malformed, 1);
        assert_eq!(sil.counters.unknown_peer, 1);
        assert_eq!(sil.counters.setpoints, 3);
        assert_eq!(sil.counters.lockstep_timeouts, 0);
        // Now a packet from another address is refused even with the right ids.
        intruder
            .send_to(&frame(255, 190, &velocity(u32::MAX, 9.0)), addr)
            .unwrap();
        std::thread::sleep(Duration::from_millis(50));
        while sil.receive(None) {}
        assert_eq!(sil.counters.wrong_address, 1);
    }

    #[test]
    fn commands_modes_and_stale_setpoints() {
        let cfg = SilConfig {
            wait_for_peer_s: 0.0,
            lockstep_timeout_s: 0.05,
            ..SilConfig::default()
        };
        let mut sil = MavlinkSil::open("udpin:127.0.0.1:0", cfg).unwrap();
        let addr = sil.local_addr().unwrap();
        let gcs = UdpSocket::bind("127.0.0.1:0").unwrap();
        gcs.set_read_timeout(Some(Duration::from_millis(100)))
            .unwrap();
        let st = |t: f64| ExternalState {
            time_s: t,
            ..ExternalState::default()
        };
        // Nothing yet → None.
        assert_eq!(sil.exchange(&st(0.0)), None);
        // MANUAL_CONTROL is ignored in GUIDED.
        let mc = MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
            target: 1,
            x: 500,
            z: 250,
            ..Default::default()
        });
        gcs.send_to(&frame(255, 190, &mc), addr).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(sil.exchange(&st(0.1)), None);
        assert_eq!(sil.counters.ignored, 1);
        // Switch to MANUAL with COMMAND_LONG: acknowledged.
        let set_manual =
            MavMessage::COMMAND_LONG(mavlink::dialects::ardupilotmega::COMMAND_LONG_DATA {
                target_system: 1,
                target_component: 1,
                command: MavCmd::MAV_CMD_DO_SET_MODE,
                param1: 1.0,
                param2: MODE_MANUAL as f32,
                ..Default::default()
            });
        gcs.send_to(&frame(255, 190, &set_manual), addr).unwrap();
        gcs.send_to(&frame(255, 190, &mc), addr).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        let sp = sil.exchange(&st(0.2));
        assert_eq!(sil.mode(), (MODE_MANUAL, true));
        // x = 500 → half of 332 N; z = 250 → a quarter of full throttle *down* (+Z).
        assert_eq!(
            sp,
            Some(ExternalSetpoint::Force {
                tau: [166.0, 0.0, 117.5, 0.0]
            })
        );
        let acks: Vec<_> = recv_all(&gcs)
            .into_iter()
            .filter_map(|m| match m {
                MavMessage::COMMAND_ACK(a) => Some(a.result),
                _ => None,
            })
            .collect();
        assert_eq!(acks, vec![MavResult::MAV_RESULT_ACCEPTED]);
        // 3 s of simulated time later without a new setpoint: hold.
        assert_eq!(sil.exchange(&st(3.3)), Some(ExternalSetpoint::Hold));
    }
}
