//! Fuzzing of the driver's inputs (issue 16 §5), on stable Rust: a seeded mutation corpus
//! runner, no fuzzing engine. Two targets:
//!
//! * `mavlink` — one UDP datagram: random bytes, or valid MAVLink 1/2 frames of the messages
//!   the driver handles (and random others) from the vehicle, a mission peer or foreign
//!   system ids, with random payloads, then mutated (bit flips, overwritten bytes,
//!   truncation, concatenation, garbage around them). Each goes through
//!   `seaband_link::codec::decode_datagram` (also with signing on) and every frame through
//!   `Driver::handle`; every 32 inputs the driver runs a cycle (band, guidance, failsafes,
//!   send), so fuzzed states reach the pilot.
//! * `json` — one line of the positioning or obstacle feed: random bytes, or a valid line
//!   with its tokens replaced (extreme and non-finite numbers, wrong types, huge strings,
//!   deep nesting). Each goes through `parse_fix` / `parse_obstacle`, the obstacle table and,
//!   every 16 lines, a step of the velocity-aware band on the table.
//!
//! Pass: no panic, and no input taking over 5 s. The count per target is
//! `SEABAND_FUZZ_INPUTS` (default 3 000 here, a short run for `cargo test`); the seed is
//! `SEABAND_FUZZ_SEED` (default 1). The ≥ 10⁶ run and its figures are in docs/reliability.md:
//!
//! ```sh
//! SEABAND_FUZZ_INPUTS=1000000 cargo test -p seaband-driver --release --test fuzz -- --nocapture
//! ```

mod common;

use std::net::UdpSocket;
use std::path::Path;
use std::time::{Duration, Instant};

use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{MAVLinkV1MessageRaw, MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message};
use seaband_driver::band_nav::BandNavigator;
use seaband_driver::config::DriverConfig;
use seaband_driver::driver::Driver;
use seaband_driver::feeds::{ObstacleTable, parse_fix, parse_obstacle};
use seaband_driver::navigator::Navigator;
use seaband_gnc::NavState;
use seaband_link::codec::decode_datagram;
use seaband_link::signing::{LinkSigning, SigningConfig, SigningKey};

use common::rng::Rng;

fn inputs() -> u64 {
    std::env::var("SEABAND_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3_000)
}

fn seed() -> u64 {
    std::env::var("SEABAND_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
        .max(1)
}

const HANG: Duration = Duration::from_secs(5);

/// The longest single input, checked against [`HANG`].
#[derive(Default)]
struct Timing {
    max: Duration,
    total: Duration,
    n: u64,
}

impl Timing {
    fn time<T>(&mut self, what: &dyn Fn() -> String, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let out = f();
        let dt = t0.elapsed();
        assert!(dt < HANG, "hang: {} took {dt:?}", what());
        self.max = self.max.max(dt);
        self.total += dt;
        self.n += 1;
        out
    }
}

/// Message ids the driver acts on, and a few it only counts.
const IDS: &[u32] = &[
    0,   // HEARTBEAT
    77,  // COMMAND_ACK
    32,  // LOCAL_POSITION_NED
    30,  // ATTITUDE
    331, // ODOMETRY
    253, // STATUSTEXT
    44,  // MISSION_COUNT
    73,  // MISSION_ITEM_INT
    76,  // COMMAND_LONG
    39,  // MISSION_ITEM
    1,   // SYS_STATUS
    74,  // VFR_HUD
    22,  // PARAM_VALUE
    69,  // MANUAL_CONTROL
    290, // ESC_INFO
];

/// A message of id `id` with a random payload, if the dialect parses it.
fn random_message(rng: &mut Rng) -> Option<MavMessage> {
    let id = if rng.chance(8) {
        rng.below(400) as u32
    } else {
        IDS[rng.below(IDS.len())]
    };
    let len = rng.below(256);
    let mut payload = rng.bytes(len);
    // Plausible numbers half of the time: small floats, so states are not all NaN.
    if rng.chance(2) {
        for chunk in payload.chunks_mut(4) {
            if chunk.len() == 4 && rng.chance(2) {
                let x = (rng.below(4000) as f32 - 2000.0) / 100.0;
                chunk.copy_from_slice(&x.to_le_bytes());
            }
        }
    }
    MavMessage::parse(MavlinkVersion::V2, id, &payload).ok()
}

fn header(rng: &mut Rng) -> MavHeader {
    let (system_id, component_id): (u8, u8) = match rng.below(5) {
        0 | 1 => (1, 1), // the vehicle
        2 => (200, 190), // a mission peer
        3 => (255, 196), // ourselves (spoofed)
        _ => (rng.byte(), rng.byte()),
    };
    MavHeader {
        system_id: system_id.into(),
        component_id,
        sequence: rng.byte(),
    }
}

fn frame(rng: &mut Rng, signing: Option<&mut LinkSigning>) -> Vec<u8> {
    let Some(msg) = random_message(rng) else {
        let n = rng.below(40);
        return rng.bytes(n);
    };
    let h = header(rng);
    // MAVLink 1 carries message ids below 256 only.
    if msg.message_id() < 256 && rng.chance(6) {
        let mut raw = MAVLinkV1MessageRaw::new();
        raw.serialize_message(h, &msg);
        return raw.raw_bytes().to_vec();
    }
    let mut raw = MAVLinkV2MessageRaw::new();
    match signing {
        Some(s) if rng.chance(2) => {
            raw.serialize_message_for_signing(h, &msg);
            s.sign(&mut raw, seaband_link::signing::timestamp_now());
        }
        _ => raw.serialize_message(h, &msg),
    }
    raw.raw_bytes().to_vec()
}

fn mutate(rng: &mut Rng, mut d: Vec<u8>) -> Vec<u8> {
    for _ in 0..rng.below(4) {
        match rng.below(6) {
            0 if !d.is_empty() => {
                let i = rng.below(d.len());
                d[i] ^= 1 << rng.below(8);
            }
            1 if !d.is_empty() => {
                let i = rng.below(d.len());
                d[i] = rng.byte();
            }
            2 if !d.is_empty() => {
                let n = rng.below(d.len());
                d.truncate(n);
            }
            3 => {
                let n = rng.below(16);
                let g = rng.bytes(n);
                let at = rng.below(d.len() + 1);
                d.splice(at..at, g);
            }
            4 => d.extend_from_slice(&[0xFD, rng.byte(), 0, 0]),
            _ => {}
        }
    }
    d
}

fn datagram(rng: &mut Rng, mut signing: Option<&mut LinkSigning>) -> Vec<u8> {
    if rng.chance(5) {
        let n = rng.below(300);
        return rng.bytes(n);
    }
    let mut d = Vec::new();
    for _ in 0..1 + rng.below(3) {
        d.extend(frame(rng, signing.as_deref_mut()));
    }
    if rng.chance(2) { mutate(rng, d) } else { d }
}

fn driver_config(extra: &str) -> DriverConfig {
    let text = format!(
        r#"
        [vehicle]
        model = "unused.urdf"
        failed_motors_from_esc = true
        [planner]
        obstacle_motion = "predict"
        [mission]
        waypoints = [[8.0, 15.0, 3.0], [8.0, 22.0, 3.0]]
        source = "mavlink"
        [link]
        address = "udpout:127.0.0.1:{port}"
        mission_peers = [[200, 190]]
        {extra}
        "#,
        // A port bound by nobody after this: what the driver sends goes nowhere.
        port = UdpSocket::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port()
    );
    DriverConfig::parse(&text, Path::new("fuzz.toml"), Path::new(".")).unwrap()
}

fn navigator(cfg: &DriverConfig) -> BandNavigator {
    BandNavigator::from_config(cfg, &seaband_vehicles::builtin::argus_mini()).unwrap()
}

#[test]
fn mavlink_input_path() {
    let (n, mut rng) = (inputs(), Rng(seed()));
    let cfg = driver_config("");
    let nav = navigator(&cfg);
    let mut driver = Driver::new(cfg, nav).unwrap();
    let key = SigningKey::from_passphrase("fuzz");
    let mut signing = LinkSigning::new(SigningConfig {
        key: key.clone(),
        link_id: 0,
        require_signed: true,
    });
    let mut verifier = LinkSigning::new(SigningConfig {
        key,
        link_id: 0,
        require_signed: false,
    });
    let (mut timing, mut frames, mut malformed) = (Timing::default(), 0u64, 0u64);
    let t0 = Instant::now();
    for i in 0..n {
        let d = datagram(&mut rng, Some(&mut signing));
        let describe = || format!("input {i}: {d:02x?}");
        timing.time(&describe, || {
            let decoded = if i % 4 == 0 {
                decode_datagram(
                    &d,
                    Some((&mut verifier, seaband_link::signing::timestamp_now())),
                )
            } else {
                decode_datagram(&d, None)
            };
            malformed += u64::from(decoded.malformed);
            for f in decoded.frames {
                frames += 1;
                driver.handle(f);
            }
            if i % 32 == 31 {
                driver.cycle(driver.now_s()).unwrap();
            }
        });
    }
    println!(
        "fuzz mavlink: {n} inputs (seed {}), {frames} frames handled, {malformed} malformed, \
         {:.1} s, max {:.3} ms per input, mean {:.1} µs",
        seed(),
        t0.elapsed().as_secs_f64(),
        timing.max.as_secs_f64() * 1e3,
        timing.total.as_secs_f64() * 1e6 / timing.n.max(1) as f64
    );
}

/// Numbers a feed may carry, the nasty ones first.
fn number(rng: &mut Rng) -> String {
    const NASTY: &[&str] = &[
        "1e308",
        "-1e308",
        "1e309",
        "-0.0",
        "5e-324",
        "NaN",
        "Infinity",
        "null",
        "\"1\"",
        "true",
        "[]",
        "{}",
        "1e400",
        "18446744073709551616",
        "-9223372036854775809",
        "0.1e-999999",
        "1e100",
        "-1e100",
        "1e15",
        "3.0",
    ];
    if rng.chance(2) {
        NASTY[rng.below(NASTY.len())].to_string()
    } else {
        format!("{}", (rng.below(60_000) as f64 - 30_000.0) / 1000.0)
    }
}

fn vec3(rng: &mut Rng) -> String {
    match rng.below(8) {
        0 => format!("[{}, {}]", number(rng), number(rng)),
        1 => format!(
            "[{}, {}, {}, {}]",
            number(rng),
            number(rng),
            number(rng),
            number(rng)
        ),
        2 => number(rng),
        _ => format!("[{}, {}, {}]", number(rng), number(rng), number(rng)),
    }
}

fn shape(rng: &mut Rng) -> String {
    match rng.below(5) {
        0 => format!(r#"{{"type": "ball", "radius": {}}}"#, number(rng)),
        1 => format!(r#"{{"type": "cuboid", "half_extents": {}}}"#, vec3(rng)),
        2 => format!(
            r#"{{"type": "capsule", "radius": {}, "a": {}, "b": {}}}"#,
            number(rng),
            vec3(rng),
            vec3(rng)
        ),
        3 => format!(
            r#"{{"type": "{}", "radius": 1}}"#,
            "x".repeat(rng.below(40))
        ),
        _ => r#"{"type": "ball", "radius": 1.0}"#.to_string(),
    }
}

fn json_line(rng: &mut Rng) -> String {
    match rng.below(10) {
        0 => {
            let n = rng.below(200);
            String::from_utf8_lossy(&rng.bytes(n)).into_owned()
        }
        1 => format!(
            "{}{}",
            "[".repeat(rng.below(5000)),
            "]".repeat(rng.below(5000))
        ),
        2 => format!(
            r#"{{"t": {}, "position": {}, "heading": {}}}"#,
            number(rng),
            vec3(rng),
            number(rng)
        ),
        3 => format!(
            r#"{{"id": "{}", "t": {}, "remove": true}}"#,
            rng.below(8),
            number(rng)
        ),
        4 => format!(
            r#"{{"id": "{}", "t": 1, "shape": {{"type": "ball", "radius": 1.0}}, "position": [6, -6, 5], "velocity": {}}}"#,
            "k".repeat(rng.below(3000)),
            vec3(rng)
        ),
        _ => {
            let mut line = format!(
                r#"{{"id": "O{}", "t": {}, "shape": {}, "position": {}, "yaw": {}, "velocity": {}}}"#,
                rng.below(6),
                number(rng),
                shape(rng),
                vec3(rng),
                number(rng),
                vec3(rng)
            );
            if rng.chance(4) {
                let mut b = line.into_bytes();
                let i = rng.below(b.len());
                b[i] = rng.byte();
                line = String::from_utf8_lossy(&b).into_owned();
            }
            line
        }
    }
}

#[test]
fn json_feeds() {
    let (n, mut rng) = (inputs(), Rng(seed()));
    let cfg = driver_config("");
    let mut nav = navigator(&cfg);
    let start = nalgebra::Vector3::new(0.0, 0.0, 5.0);
    nav.set_mission(start, 0.0, &[nalgebra::Vector3::new(20.0, 0.0, 5.0)]);
    let mut table = ObstacleTable::default();
    let (mut timing, mut fixes, mut updates) = (Timing::default(), 0u64, 0u64);
    let t0 = Instant::now();
    for i in 0..n {
        let line = json_line(&mut rng);
        let describe = || format!("input {i}: {line:?}");
        timing.time(&describe, || {
            let now = i as f64 * 0.01;
            fixes += u64::from(parse_fix(&line).is_some());
            if let Some(u) = parse_obstacle(&line, now) {
                updates += 1;
                table.apply(u);
            }
            table.expire(now, 5.0);
            if i % 16 == 15 {
                let nav_state = NavState {
                    eta: nalgebra::Vector4::new(start.x, start.y, start.z, 0.0),
                    nu: nalgebra::Vector4::zeros(),
                };
                let out = nav.step(0.1, &nav_state, &table);
                assert!(
                    out.velocity_world.iter().all(|v| v.is_finite()),
                    "non-finite setpoint after {line:?}: {out:?}"
                );
            }
        });
    }
    println!(
        "fuzz json: {n} inputs (seed {}), {fixes} fixes, {updates} obstacle updates, {:.1} s, \
         max {:.3} ms per input, mean {:.1} µs",
        seed(),
        t0.elapsed().as_secs_f64(),
        timing.max.as_secs_f64() * 1e3,
        timing.total.as_secs_f64() * 1e6 / timing.n.max(1) as f64
    );
}

/// The fuzzer's finding (json, seed 1): a finite but huge velocity (or position, or size)
/// in an obstacle line reached the velocity-aware band, whose swept-volume distance query
/// then overflowed (parry's GJK asserted `min_bound.is_finite()`: a panic in the driver's
/// cycle). Such lines are malformed now.
#[test]
fn regression_huge_feed_numbers_do_not_reach_the_band() {
    let cfg = driver_config("");
    let mut nav = navigator(&cfg);
    let start = nalgebra::Vector3::new(0.0, 0.0, 5.0);
    nav.set_mission(start, 0.0, &[nalgebra::Vector3::new(20.0, 0.0, 5.0)]);
    let nav_state = NavState {
        eta: nalgebra::Vector4::new(start.x, start.y, start.z, 0.0),
        nu: nalgebra::Vector4::zeros(),
    };
    let ball = r#""shape": {"type": "ball", "radius": 1.0}"#;
    let lines = [
        format!(r#"{{"id": "v", "t": 1, {ball}, "position": [6, -6, 5], "velocity": [1e308, 0, 0]}}"#),
        format!(r#"{{"id": "p", "t": 1, {ball}, "position": [1e308, -6, 5]}}"#),
        r#"{"id": "r", "t": 1, "shape": {"type": "ball", "radius": 1e308}, "position": [6, -6, 5]}"#.to_string(),
        r#"{"id": "c", "t": 1, "shape": {"type": "capsule", "radius": 1, "a": [0, 0, -1e300], "b": [0, 0, 1e300]}, "position": [6, -6, 5]}"#.to_string(),
    ];
    let mut table = ObstacleTable::default();
    for line in &lines {
        if let Some(u) = parse_obstacle(line, 0.0) {
            table.apply(u);
        }
        let out = nav.step(0.1, &nav_state, &table);
        assert!(out.velocity_world.iter().all(|v| v.is_finite()), "{line}");
    }
    assert!(table.obstacles.is_empty(), "{:?}", table.obstacles.keys());
    // A fast but sane obstacle still passes.
    let ok = format!(
        r#"{{"id": "ok", "t": 1, {ball}, "position": [6, -6, 5], "velocity": [0, 2.5, 0]}}"#
    );
    assert!(parse_obstacle(&ok, 0.0).is_some());
}
