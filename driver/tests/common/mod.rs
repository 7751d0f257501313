//! A fake ArduSub vehicle on a UDP socket, and helpers to run the real
//! `seaband-driver` binary against it.

#![allow(dead_code)]
// REQUEST_DATA_STREAM and the *_INT global frames are superseded in MAVLink but still sent.
#![allow(deprecated)]

pub mod rng;

use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, COMMAND_ACK_DATA, HEARTBEAT_DATA, LOCAL_POSITION_NED_DATA, MavAutopilot, MavCmd,
    MavMessage, MavModeFlag, MavResult, MavState, MavType,
};
use mavlink::{MavHeader, MavlinkReader};

/// The driver's default identity (system 255 = ArduSub's MAV_GCS_SYSID default,
/// component 196 = MAV_COMP_ID_OBSTACLE_AVOIDANCE).
pub const DRIVER_ID: (u8, u8) = (255, 196);

/// ArduSub custom modes used in the tests.
pub const GUIDED: u32 = 4;
pub const MANUAL: u32 = 19;
pub const STABILIZE: u32 = 0;

/// How the fake vehicle answers a kind of command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Answer {
    /// Do it and acknowledge ACCEPTED.
    Accept,
    /// Acknowledge with this result and do nothing.
    Refuse(MavResult),
    /// Neither answer nor act.
    Ignore,
}

/// A fake ArduSub vehicle: system 1, component 1, by default in GUIDED and
/// armed, accepting every command.
pub struct FakeVehicle {
    pub socket: UdpSocket,
    pub driver: Option<SocketAddr>,
    pub position: [f64; 3],
    pub heading: f64,
    pub time_ms: u32,
    /// HEARTBEAT custom_mode.
    pub mode: u32,
    /// HEARTBEAT armed flag.
    pub armed: bool,
    /// Answers to MAV_CMD_DO_SET_MODE, MAV_CMD_COMPONENT_ARM_DISARM, MAV_CMD_SET_MESSAGE_INTERVAL.
    pub on_mode: Answer,
    pub on_arm: Answer,
    pub on_interval: Answer,
    /// The driver's ids (asserted on every frame).
    pub expect_id: (u8, u8),
    /// Every COMMAND_LONG and REQUEST_DATA_STREAM received, in order.
    pub commands: Vec<MavMessage>,
    seq: u8,
}

pub fn frame(sys: u8, comp: u8, seq: u8, m: &MavMessage) -> Vec<u8> {
    let mut out = Vec::new();
    let h = MavHeader {
        system_id: sys.into(),
        component_id: comp,
        sequence: seq,
    };
    mavlink::write_v2_msg(&mut out, h, m).unwrap();
    out
}

impl FakeVehicle {
    pub fn new(position: [f64; 3], heading: f64) -> Self {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        Self {
            socket,
            driver: None,
            position,
            heading,
            time_ms: 0,
            mode: GUIDED,
            armed: true,
            on_mode: Answer::Accept,
            on_arm: Answer::Accept,
            on_interval: Answer::Accept,
            expect_id: DRIVER_ID,
            commands: Vec::new(),
            seq: 0,
        }
    }

    pub fn addr(&self) -> SocketAddr {
        self.socket.local_addr().unwrap()
    }

    pub fn send_as(&mut self, sys: u8, comp: u8, msgs: &[MavMessage]) {
        let Some(to) = self.driver else { return };
        let mut bytes = Vec::new();
        for m in msgs {
            bytes.extend(frame(sys, comp, self.seq, m));
            self.seq = self.seq.wrapping_add(1);
        }
        self.socket.send_to(&bytes, to).unwrap();
    }

    pub fn heartbeat_message(&self) -> MavMessage {
        let mut base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
        if self.armed {
            base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
        }
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: self.mode,
            mavtype: MavType::MAV_TYPE_SUBMARINE,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            base_mode,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    pub fn heartbeat(&mut self) {
        let hb = self.heartbeat_message();
        self.send_as(1, 1, &[hb]);
    }

    /// Answers a command as the policy says (an ArduSub stand-in).
    fn answer(&mut self, m: &MavMessage) {
        let MavMessage::COMMAND_LONG(c) = m else {
            return;
        };
        let policy = match c.command {
            MavCmd::MAV_CMD_DO_SET_MODE => self.on_mode,
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => self.on_arm,
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => self.on_interval,
            _ => Answer::Refuse(MavResult::MAV_RESULT_UNSUPPORTED),
        };
        let result = match policy {
            Answer::Ignore => return,
            Answer::Refuse(r) => r,
            Answer::Accept => {
                match c.command {
                    MavCmd::MAV_CMD_DO_SET_MODE => self.mode = c.param2 as u32,
                    MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => self.armed = c.param1 > 0.5,
                    _ => {}
                }
                MavResult::MAV_RESULT_ACCEPTED
            }
        };
        let ack = MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command: c.command,
            result,
        });
        self.send_as(1, 1, &[ack]);
    }

    pub fn state_messages(&self, position: [f64; 3]) -> [MavMessage; 2] {
        [
            MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: self.time_ms,
                yaw: self.heading as f32,
                ..Default::default()
            }),
            MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                time_boot_ms: self.time_ms,
                x: position[0] as f32,
                y: position[1] as f32,
                z: position[2] as f32,
                ..Default::default()
            }),
        ]
    }

    pub fn publish_state(&mut self) {
        let msgs = self.state_messages(self.position);
        self.send_as(1, 1, &msgs);
    }

    /// Receives for up to `timeout`; learns the driver's address from its first packet.
    pub fn recv(&mut self, timeout: Duration) -> Vec<MavMessage> {
        self.socket
            .set_read_timeout(Some(timeout.max(Duration::from_micros(200))))
            .unwrap();
        let mut buf = [0u8; 4096];
        let Ok((n, from)) = self.socket.recv_from(&mut buf) else {
            return Vec::new();
        };
        self.driver.get_or_insert(from);
        let mut r = MavlinkReader::new(&buf[..n]);
        let mut out = Vec::new();
        while let Ok((h, m)) = r.read_any_message::<MavMessage>() {
            assert_eq!(
                (h.system_id, h.component_id),
                (u32::from(self.expect_id.0), self.expect_id.1),
                "driver ids"
            );
            if matches!(
                m,
                MavMessage::COMMAND_LONG(_) | MavMessage::REQUEST_DATA_STREAM(_)
            ) {
                self.commands.push(m.clone());
                self.answer(&m);
            }
            out.push(m);
        }
        out
    }

    /// Waits for the driver's first packet (its heartbeat).
    pub fn wait_for_driver(&mut self, timeout: Duration) {
        let start = Instant::now();
        while self.driver.is_none() && start.elapsed() < timeout {
            self.recv(Duration::from_millis(50));
        }
        assert!(self.driver.is_some(), "the driver never sent anything");
    }
}

/// A setpoint the driver sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    pub time_boot_ms: u32,
    pub v: [f64; 3],
    pub yaw: f64,
}

pub fn setpoint(m: &MavMessage) -> Option<Setpoint> {
    match m {
        MavMessage::SET_POSITION_TARGET_LOCAL_NED(s) => Some(Setpoint {
            time_boot_ms: s.time_boot_ms,
            v: [s.vx.into(), s.vy.into(), s.vz.into()],
            yaw: s.yaw.into(),
        }),
        _ => None,
    }
}

pub fn speed(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_owned()
}

/// A fresh temp dir for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seaband-driver-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `config` to `dir/driver.toml` and starts the real binary on it.
pub fn spawn_driver(dir: &Path, config: &str, max_time_s: f64) -> Child {
    let path = dir.join("driver.toml");
    std::fs::write(&path, config).unwrap();
    Command::new(env!("CARGO_BIN_EXE_seaband-driver"))
        .arg("run")
        .arg(&path)
        .arg("--max-time-s")
        .arg(max_time_s.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// A config for the fake vehicle at `vehicle` with extra TOML appended.
pub fn config(vehicle: SocketAddr, waypoints: &str, extra: &str) -> String {
    let urdf = repo().join("vehicles/argus_mini.urdf");
    format!(
        r#"
[vehicle]
urdf = "{}"

[mission]
waypoints = {waypoints}
exit_when_done = true

[link]
address = "udpout:{vehicle}"

[log]
cycle_log = "cycles.jsonl"
status_period_s = 0
{extra}
"#,
        urdf.display()
    )
}

/// Waits for the child to end (killing it after `timeout`); returns (exit code, stdout).
pub fn finish(mut child: Child, timeout: Duration) -> (Option<i32>, String) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let out = child.wait_with_output().unwrap();
            let _ = status;
            return (
                out.status.code(),
                String::from_utf8_lossy(&out.stdout).into_owned()
                    + &String::from_utf8_lossy(&out.stderr),
            );
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The cycle log's lines as JSON.
pub fn cycle_log(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("cycles.jsonl"))
        .unwrap_or_default()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// A MAVLink 2 frame with an arbitrary payload (for extension fields the
/// dialect is built without): header, payload, CRC with the message's CRC_EXTRA.
pub fn frame_with_payload(sys: u8, comp: u8, id: u32, payload: &[u8]) -> Vec<u8> {
    use mavlink::Message;
    let mut f = vec![0xfd, payload.len() as u8, 0, 0, 0, sys, comp];
    f.extend(&id.to_le_bytes()[..3]);
    f.extend(payload);
    let crc = mavlink::calculate_crc(&f[1..], MavMessage::extra_crc(id));
    f.extend(crc.to_le_bytes());
    f
}

/// Runs the fake vehicle for `duration`: heartbeats every 0.25 s if `heartbeats`,
/// state every 50 ms if `state`; returns every message received, with the time
/// since the start of this phase.
pub fn run_vehicle(
    v: &mut FakeVehicle,
    duration: Duration,
    heartbeats: bool,
    state: bool,
) -> Vec<(f64, MavMessage)> {
    let start = Instant::now();
    let mut next_hb = start;
    let mut next_state = start;
    let mut out = Vec::new();
    while start.elapsed() < duration {
        let now = Instant::now();
        if heartbeats && now >= next_hb {
            v.heartbeat();
            next_hb += Duration::from_millis(250);
        }
        if state && now >= next_state {
            v.time_ms += 50;
            v.publish_state();
            next_state += Duration::from_millis(50);
        }
        let until = next_hb.min(next_state).min(start + duration);
        for m in v.recv(until.saturating_duration_since(Instant::now())) {
            out.push((start.elapsed().as_secs_f64(), m));
        }
    }
    out
}

/// The setpoints among `msgs`.
pub fn setpoints(msgs: &[(f64, MavMessage)]) -> Vec<(f64, Setpoint)> {
    msgs.iter()
        .filter_map(|(t, m)| setpoint(m).map(|s| (*t, s)))
        .collect()
}

/// The number printed before `what` in the driver's final summary line.
pub fn summary_count(out: &str, what: &str) -> u64 {
    let line = out
        .lines()
        .rev()
        .find(|l| l.contains(" cycles;"))
        .unwrap_or_else(|| panic!("no summary line in: {out}"));
    let i = line
        .find(what)
        .unwrap_or_else(|| panic!("`{what}` not in: {line}"));
    line[..i]
        .trim_end()
        .rsplit(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|_| panic!("no number before `{what}` in: {line}"))
}
