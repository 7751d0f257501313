//! The UDP JSON-lines feeds: external positioning (USBL, motion capture) and obstacles.
//!
//! Each UDP datagram holds one or more JSON objects, one per line (`\n`).
//! Datagrams from a source IP not in the feed's `allowed_sources` are counted
//! and dropped; lines that are not valid messages are counted and dropped.
//! Nothing from these feeds is ever trusted to be finite or in range: every
//! number is checked before it reaches the planner.
//!
//! ## Position fix (`[positioning]` feed)
//!
//! ```json
//! {"t": 12.5, "position": [8.0, 15.0, 3.0], "heading": 1.57}
//! ```
//!
//! * `t` — the sender's timestamp (s); fixes older than the newest one seen are dropped.
//! * `position` — `[x, y, z]` (m, world NED, z is depth).
//! * `heading` — optional heading ψ (rad); USBL fixes usually have none (the
//!   heading then comes from MAVLink `ATTITUDE`), motion capture has one.
//!
//! ## Obstacle (`[obstacles]` feed)
//!
//! ```json
//! {"id": "O1", "t": 3.2, "shape": {"type": "ball", "radius": 1.0},
//!  "position": [8.0, 19.0, 2.0], "velocity": [0.0, 0.0, 0.0]}
//! {"id": "rope", "t": 3.2, "shape": {"type": "capsule", "radius": 0.05,
//!  "a": [0.0, 0.0, -4.0], "b": [0.0, 0.0, 4.0]}, "position": [5.0, 5.0, 4.0]}
//! {"id": "hull", "t": 3.2, "shape": {"type": "cuboid", "half_extents": [7.0, 2.0, 1.0]},
//!  "position": [20.0, 0.0, 1.0], "yaw": 0.5}
//! {"id": "O1", "t": 9.0, "remove": true}
//! ```
//!
//! * `id` — the sender's name for the obstacle (string); a later message with
//!   the same id moves or reshapes it.
//! * `t` — the sender's timestamp (s); messages older than the newest one seen
//!   for that id are dropped.
//! * `shape` — `ball { radius }`, `capsule { radius, a, b }` (the axis segment's
//!   ends relative to `position`), `cuboid { half_extents: [x, y, z] }` (m).
//! * `position` — the shape's origin `[x, y, z]` (m, world NED): the centre of a
//!   ball or cuboid, the reference point of a capsule's `a` and `b`.
//! * `yaw` — optional rotation about the world z axis (rad, default 0), the same
//!   as the world files' `yaw_deg` (the planner's obstacles carry translation + yaw).
//! * `velocity` — optional `[vx, vy, vz]` (m/s, world NED; default zero).
//!
//! Numbers must be finite and bounded: coordinates within [`FEED_MAX_COORDINATE_M`],
//! sizes within [`FEED_MAX_SIZE_M`], speeds within [`FEED_MAX_SPEED_M_S`]; a line
//! beyond is malformed (counted, dropped).
//! * `remove: true` — forget the obstacle (shape/position may be omitted).

use std::collections::HashMap;
use std::io::ErrorKind;
use std::net::{IpAddr, SocketAddr, UdpSocket};

use nalgebra::Vector3;
use serde::Deserialize;

/// Counters of one feed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct FeedCounters {
    /// Datagrams received.
    pub datagrams: u64,
    /// Datagrams dropped because their source IP is not allowed.
    pub rejected_source: u64,
    /// Lines that were not a valid message (bad JSON, bad numbers, bad UTF-8).
    pub malformed: u64,
    /// Valid messages dropped because they were older than one already seen.
    pub stale: u64,
    /// Messages accepted.
    pub accepted: u64,
}

/// A non-blocking UDP socket that yields JSON lines from allowed sources.
#[derive(Debug)]
pub struct JsonLinesSocket {
    socket: UdpSocket,
    allowed: Vec<IpAddr>,
    /// Counters.
    pub counters: FeedCounters,
    buf: Vec<u8>,
}

impl JsonLinesSocket {
    /// Binds `bind` (non-blocking) accepting datagrams only from `allowed` source IPs.
    pub fn bind(bind: SocketAddr, allowed: Vec<IpAddr>) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(bind)?;
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            allowed,
            counters: FeedCounters::default(),
            buf: vec![0; 65536],
        })
    }

    /// The bound local address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Reads every waiting datagram and calls `line` on each non-empty line of
    /// the allowed ones. `line` returns `Ok(true)` if it accepted the message,
    /// `Ok(false)` if it was valid but stale, `Err(())` if malformed.
    pub fn drain(&mut self, mut line: impl FnMut(&str) -> Result<bool, ()>) {
        loop {
            match self.socket.recv_from(&mut self.buf) {
                Ok((n, from)) => {
                    self.counters.datagrams += 1;
                    if !self.allowed.contains(&from.ip()) {
                        self.counters.rejected_source += 1;
                        continue;
                    }
                    let Ok(text) = std::str::from_utf8(&self.buf[..n]) else {
                        self.counters.malformed += 1;
                        continue;
                    };
                    for l in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
                        match line(l) {
                            Ok(true) => self.counters.accepted += 1,
                            Ok(false) => self.counters.stale += 1,
                            Err(()) => self.counters.malformed += 1,
                        }
                    }
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                // ICMP port-unreachable and similar: nothing to read now.
                Err(_) => break,
            }
        }
    }
}

/// Largest coordinate a feed may give (m): 1000 km from the origin. Beyond, the line is
/// malformed: a planner fed 1e308 m lets its geometry overflow (found by `tests/fuzz.rs`).
pub const FEED_MAX_COORDINATE_M: f64 = 1e6;
/// Largest obstacle dimension a feed may give (m): a radius, half extent or capsule end.
pub const FEED_MAX_SIZE_M: f64 = 1e4;
/// Largest obstacle speed component a feed may give (m/s). The velocity-aware band sweeps
/// the obstacle over its prediction horizon, so a huge velocity is a huge swept volume
/// (found by `tests/fuzz.rs`: 1e308 m/s overflowed the planner's distance query).
pub const FEED_MAX_SPEED_M_S: f64 = 100.0;

fn bounded3(v: [f64; 3], bound: f64) -> Option<Vector3<f64>> {
    v.iter()
        .all(|c| c.is_finite() && c.abs() <= bound)
        .then(|| Vector3::from(v))
}

fn finite3(v: [f64; 3]) -> Option<Vector3<f64>> {
    bounded3(v, FEED_MAX_COORDINATE_M)
}

/// A position fix from the external positioning feed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFix {
    /// Sender timestamp (s).
    pub t: f64,
    /// Position (m, world NED).
    pub position: Vector3<f64>,
    /// Heading ψ (rad), if the source measures it.
    pub heading: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FixMsg {
    t: f64,
    position: [f64; 3],
    heading: Option<f64>,
}

/// Parses one position-fix line; `None` if malformed or non-finite.
pub fn parse_fix(line: &str) -> Option<PositionFix> {
    let m: FixMsg = serde_json::from_str(line).ok()?;
    if !m.t.is_finite() || m.heading.is_some_and(|h| !h.is_finite()) {
        return None;
    }
    Some(PositionFix {
        t: m.t,
        position: finite3(m.position)?,
        heading: m.heading,
    })
}

/// An obstacle's shape (m).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeMsg {
    /// A sphere (the paper's obstacles).
    Ball {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule around the segment `a`–`b` (relative to the position, before yaw).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// First end of the axis (m, relative).
        a: [f64; 3],
        /// Second end of the axis (m, relative).
        b: [f64; 3],
    },
    /// A box.
    Cuboid {
        /// Half side lengths (m).
        half_extents: [f64; 3],
    },
}

impl ShapeMsg {
    fn is_valid(&self) -> bool {
        let pos = |v: f64| v.is_finite() && v > 0.0 && v <= FEED_MAX_SIZE_M;
        match *self {
            Self::Ball { radius } => pos(radius),
            Self::Capsule { radius, a, b } => {
                pos(radius)
                    && a.iter()
                        .chain(b.iter())
                        .all(|v| v.is_finite() && v.abs() <= FEED_MAX_SIZE_M)
            }
            Self::Cuboid { half_extents } => half_extents.iter().all(|v| pos(*v)),
        }
    }
}

/// A tracked obstacle, as the driver knows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedObstacle {
    /// Shape.
    pub shape: ShapeMsg,
    /// Origin of the shape (m, world NED).
    pub position: Vector3<f64>,
    /// Rotation about the world z axis (rad).
    pub yaw: f64,
    /// Velocity (m/s, world NED).
    pub velocity: Vector3<f64>,
    /// Sender timestamp of the last update (s).
    pub sender_t: f64,
    /// Driver clock at the last update (s); `f64::INFINITY` for virtual obstacles (never expire).
    pub received_s: f64,
    /// Virtual obstacles (from the world file) are never expired nor removed by the feed.
    pub is_virtual: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleMsg {
    id: String,
    t: f64,
    shape: Option<ShapeMsg>,
    position: Option<[f64; 3]>,
    yaw: Option<f64>,
    velocity: Option<[f64; 3]>,
    #[serde(default)]
    remove: bool,
}

/// What a valid obstacle line says.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleUpdate {
    /// Insert or update `id`.
    Upsert(String, TrackedObstacle),
    /// Remove `id` (sender time `t`).
    Remove(String, f64),
}

/// Parses one obstacle line; `None` if malformed, non-finite or out of range.
pub fn parse_obstacle(line: &str, now_s: f64) -> Option<ObstacleUpdate> {
    let m: ObstacleMsg = serde_json::from_str(line).ok()?;
    if !m.t.is_finite() || m.id.is_empty() {
        return None;
    }
    if m.remove {
        return Some(ObstacleUpdate::Remove(m.id, m.t));
    }
    let shape = m.shape?;
    if !shape.is_valid() {
        return None;
    }
    let position = finite3(m.position?)?;
    let velocity = match m.velocity {
        Some(v) => bounded3(v, FEED_MAX_SPEED_M_S)?,
        None => Vector3::zeros(),
    };
    let yaw = m.yaw.unwrap_or(0.0);
    if !yaw.is_finite() {
        return None;
    }
    Some(ObstacleUpdate::Upsert(
        m.id,
        TrackedObstacle {
            shape,
            position,
            yaw,
            velocity,
            sender_t: m.t,
            received_s: now_s,
            is_virtual: false,
        },
    ))
}

/// The driver's table of obstacles: virtual ones (world file) plus the feed's.
#[derive(Debug, Clone, Default)]
pub struct ObstacleTable {
    /// Obstacles by id.
    pub obstacles: HashMap<String, TrackedObstacle>,
    /// Incremented on every change (insert, move, remove), so a planner can skip rebuilding.
    pub revision: u64,
}

impl ObstacleTable {
    /// Applies one update. Returns `false` (stale) if it is older than what is known
    /// or tries to change a virtual obstacle.
    pub fn apply(&mut self, update: ObstacleUpdate) -> bool {
        match update {
            ObstacleUpdate::Upsert(id, ob) => {
                if let Some(old) = self.obstacles.get(&id)
                    && (old.is_virtual || old.sender_t > ob.sender_t)
                {
                    return false;
                }
                self.obstacles.insert(id, ob);
            }
            ObstacleUpdate::Remove(id, t) => match self.obstacles.get(&id) {
                Some(old) if !old.is_virtual && old.sender_t <= t => {
                    self.obstacles.remove(&id);
                }
                _ => return false,
            },
        }
        self.revision += 1;
        true
    }

    /// Drops feed obstacles not updated within `timeout_s` (0 = never) of `now_s`.
    pub fn expire(&mut self, now_s: f64, timeout_s: f64) {
        if timeout_s <= 0.0 {
            return;
        }
        let before = self.obstacles.len();
        self.obstacles
            .retain(|_, o| o.is_virtual || now_s - o.received_s <= timeout_s);
        if self.obstacles.len() != before {
            self.revision += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fix_lines_parse_and_reject_garbage() {
        let f = parse_fix(r#"{"t": 1.5, "position": [1, 2, 3], "heading": 0.5}"#).unwrap();
        assert_eq!(f.position, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(f.heading, Some(0.5));
        assert_eq!(
            parse_fix(r#"{"t": 1.5, "position": [1, 2, 3]}"#)
                .unwrap()
                .heading,
            None
        );
        assert!(parse_fix("not json").is_none());
        assert!(parse_fix(r#"{"t": 1.5, "position": [1, 2]}"#).is_none());
        assert!(parse_fix(r#"{"t": 1.5, "position": [1, 2, 3], "extra": 1}"#).is_none());
        // JSON has no NaN literal; huge numbers overflow to inf and are rejected.
        assert!(parse_fix(r#"{"t": 1.5, "position": [1e999, 2, 3]}"#).is_none());
    }

    #[test]
    fn obstacle_lines_parse_and_validate() {
        let u = parse_obstacle(
            r#"{"id":"O1","t":1,"shape":{"type":"ball","radius":1},"position":[8,19,2]}"#,
            5.0,
        )
        .unwrap();
        let ObstacleUpdate::Upsert(id, o) = u else {
            panic!()
        };
        assert_eq!(id, "O1");
        assert_eq!(o.shape, ShapeMsg::Ball { radius: 1.0 });
        assert_eq!(o.velocity, Vector3::zeros());
        assert_eq!(o.received_s, 5.0);
        let u = parse_obstacle(
            r#"{"id":"b","t":1,"shape":{"type":"capsule","radius":0.1,"a":[0,0,-1],"b":[0,0,1]},"position":[0,0,0],"yaw":0.5}"#,
            0.0,
        )
        .unwrap();
        let ObstacleUpdate::Upsert(_, o) = u else {
            panic!()
        };
        assert_eq!(o.yaw, 0.5);
        for bad in [
            r#"{"id":"O1","t":1,"shape":{"type":"ball","radius":-1},"position":[8,19,2]}"#,
            r#"{"id":"O1","t":1,"shape":{"type":"ball","radius":1}}"#,
            r#"{"id":"O1","t":1,"shape":{"type":"torus","radius":1},"position":[0,0,0]}"#,
            r#"{"id":"","t":1,"shape":{"type":"ball","radius":1},"position":[0,0,0]}"#,
            r#"{"id":"q","t":1,"shape":{"type":"ball","radius":1},"position":[0,0,0],"orientation":[1,0,0,0]}"#,
        ] {
            assert!(parse_obstacle(bad, 0.0).is_none(), "{bad}");
        }
        assert_eq!(
            parse_obstacle(r#"{"id":"O1","t":2,"remove":true}"#, 0.0),
            Some(ObstacleUpdate::Remove("O1".into(), 2.0))
        );
    }

    fn ball(t: f64, received: f64) -> TrackedObstacle {
        TrackedObstacle {
            shape: ShapeMsg::Ball { radius: 1.0 },
            position: Vector3::zeros(),
            yaw: 0.0,
            velocity: Vector3::zeros(),
            sender_t: t,
            received_s: received,
            is_virtual: false,
        }
    }

    #[test]
    fn table_orders_by_sender_time_and_expires() {
        let mut t = ObstacleTable::default();
        assert!(t.apply(ObstacleUpdate::Upsert("a".into(), ball(2.0, 0.0))));
        assert!(
            !t.apply(ObstacleUpdate::Upsert("a".into(), ball(1.0, 0.0))),
            "older is stale"
        );
        assert!(
            !t.apply(ObstacleUpdate::Remove("a".into(), 1.0)),
            "older remove is stale"
        );
        assert!(t.apply(ObstacleUpdate::Upsert("b".into(), ball(0.0, 10.0))));
        let mut v = ball(0.0, 0.0);
        v.is_virtual = true;
        t.obstacles.insert("v".into(), v);
        assert!(
            !t.apply(ObstacleUpdate::Remove("v".into(), 100.0)),
            "virtual stays"
        );
        t.expire(12.0, 5.0);
        let mut ids: Vec<_> = t.obstacles.keys().cloned().collect();
        ids.sort();
        assert_eq!(ids, ["b", "v"]);
        assert!(t.apply(ObstacleUpdate::Remove("b".into(), 1.0)));
        assert_eq!(t.obstacles.len(), 1);
    }

    #[test]
    fn socket_filters_sources_and_counts() {
        let mut feed = JsonLinesSocket::bind(
            "127.0.0.1:0".parse().unwrap(),
            vec!["127.0.0.1".parse().unwrap()],
        )
        .unwrap();
        let addr = feed.local_addr().unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        tx.send_to(b"{\"t\":1,\"position\":[1,2,3]}\ngarbage\n", addr)
            .unwrap();
        tx.send_to(&[0xff, 0xfe, 0x00], addr).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(50));
        let mut fixes = Vec::new();
        feed.drain(|l| match parse_fix(l) {
            Some(f) => {
                fixes.push(f);
                Ok(true)
            }
            None => Err(()),
        });
        assert_eq!(fixes.len(), 1);
        assert_eq!(feed.counters.datagrams, 2);
        assert_eq!(feed.counters.accepted, 1);
        assert_eq!(feed.counters.malformed, 2);

        let mut strict = JsonLinesSocket::bind(
            "127.0.0.1:0".parse().unwrap(),
            vec!["10.9.9.9".parse().unwrap()],
        )
        .unwrap();
        tx.send_to(
            b"{\"t\":1,\"position\":[1,2,3]}",
            strict.local_addr().unwrap(),
        )
        .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(50));
        strict.drain(|_| Ok(true));
        assert_eq!(strict.counters.rejected_source, 1);
        assert_eq!(strict.counters.accepted, 0);
    }
}
