//! The driver under load on loopback (issue 16 §6): not a CI test (`#[ignore]`, 65 s of wall
//! time, timing figures). Run it with
//!
//! ```sh
//! cargo test -p seaband-driver --release --test load -- --ignored --nocapture
//! ```
//!
//! The real binary flies a mission against a fake ArduSub (GUIDED, armed, state at 10 Hz)
//! for `SEABAND_LOAD_S` seconds (default 60) while
//! * a flood thread sends ≥ 20 000 datagrams/s into the driver's MAVLink socket from the
//!   vehicle's own address: random garbage, and valid MAVLink 2 frames from foreign system
//!   ids (heartbeats, positions, status texts, commands addressed to the driver);
//! * an obstacle thread sends 10 000 obstacle-feed lines/s (ten balls moving, with
//!   velocities, under the velocity-aware band).
//!
//! Checked from the driver's cycle log: the cycle period's jitter |T_k − 0.1 s| at p99
//! ≤ 5 ms, every cycle a `track` (no stale-state hold, no link loss), and the vehicle
//! received a setpoint for every tracked cycle. Figures go to docs/reliability.md and
//! BENCHMARKS.md.

mod common;

use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use common::rng::Rng;
use common::*;
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, LOCAL_POSITION_NED_DATA, MavCmd, MavMessage, STATUSTEXT_DATA,
};

fn foreign_frame(rng: &mut Rng, k: u64) -> Vec<u8> {
    let sys = 2 + (rng.next() % 200) as u8; // never the vehicle (1) nor the driver (255)
    let m = match k % 4 {
        0 => MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()),
        1 => MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            x: 1000.0,
            y: -1000.0,
            z: 50.0,
            ..Default::default()
        }),
        2 => MavMessage::STATUSTEXT(STATUSTEXT_DATA::default()),
        _ => MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            target_system: 255,
            target_component: 196,
            command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            ..Default::default()
        }),
    };
    frame(sys, 1, k as u8, &m)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

#[test]
#[ignore = "load test: 65 s of wall time, timing figures (see the module docs)"]
fn flooded_link_and_obstacle_feed() {
    let seconds: f64 = std::env::var("SEABAND_LOAD_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let per_ms = |name: &str, default: u64| {
        std::env::var(name)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    // Datagrams and feed lines per millisecond (the baseline run sets both to 0).
    let (flood_per_ms, feed_per_ms) = (
        per_ms("SEABAND_LOAD_FLOOD_PER_MS", 25),
        per_ms("SEABAND_LOAD_FEED_PER_MS", 10),
    );
    let dir = temp_dir("load");
    let mut v = FakeVehicle::new([0.0, 0.0, 3.0], 0.0);
    let feed_port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let cfg = config(
        v.addr(),
        "[[400.0, 0.0, 3.0]]",
        &format!(
            "[planner]\nobstacle_motion = \"predict\"\n\
             [obstacles]\nbind = \"127.0.0.1:{feed_port}\"\nallowed_sources = [\"127.0.0.1\"]\ntimeout_s = 5.0\n"
        ),
    );
    let child = spawn_driver(&dir, &cfg, seconds + 4.0);
    v.wait_for_driver(Duration::from_secs(30));
    let driver_addr = v.driver.unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let (flooded, fed) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));

    // The flood: 25 datagrams every millisecond (25 000/s), half garbage.
    let flood = {
        let socket = v.socket.try_clone().unwrap();
        let (stop, count) = (stop.clone(), flooded.clone());
        std::thread::spawn(move || {
            let mut rng = Rng(7);
            let mut k = 0u64;
            let start = Instant::now();
            while !stop.load(Ordering::Relaxed) {
                if flood_per_ms == 0 {
                    std::thread::sleep(Duration::from_millis(10));
                    continue;
                }
                for _ in 0..flood_per_ms {
                    let d = if k.is_multiple_of(2) {
                        let n = 8 + (rng.next() % 200) as usize;
                        (0..n).map(|_| rng.next() as u8).collect()
                    } else {
                        foreign_frame(&mut rng, k / 2)
                    };
                    if socket.send_to(&d, driver_addr).is_ok() {
                        count.fetch_add(1, Ordering::Relaxed);
                    }
                    k += 1;
                }
                let due = Duration::from_micros(k / flood_per_ms * 1000);
                if let Some(wait) = due.checked_sub(start.elapsed()) {
                    std::thread::sleep(wait);
                }
            }
        })
    };
    // The obstacle feed: 10 lines every millisecond (10 000/s), ten moving balls.
    let feed = {
        let (stop, count) = (stop.clone(), fed.clone());
        std::thread::spawn(move || {
            let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
            let to = format!("127.0.0.1:{feed_port}");
            let start = Instant::now();
            let mut k = 0u64;
            while !stop.load(Ordering::Relaxed) {
                if feed_per_ms == 0 {
                    std::thread::sleep(Duration::from_millis(10));
                    continue;
                }
                for _ in 0..feed_per_ms {
                    let t = start.elapsed().as_secs_f64();
                    let id = k % 10;
                    let line = format!(
                        r#"{{"id": "O{id}", "t": {t}, "shape": {{"type": "ball", "radius": 1.0}}, "position": [{}, {}, 3.0], "velocity": [0.0, 0.3, 0.0]}}"#,
                        20.0 + 10.0 * id as f64,
                        -15.0 + 0.3 * (t % 100.0)
                    );
                    if socket.send_to(line.as_bytes(), &to).is_ok() {
                        count.fetch_add(1, Ordering::Relaxed);
                    }
                    k += 1;
                }
                let due = Duration::from_micros(k / feed_per_ms * 1000);
                if let Some(wait) = due.checked_sub(start.elapsed()) {
                    std::thread::sleep(wait);
                }
            }
        })
    };

    // The vehicle: heartbeat at 1 Hz, state at 10 Hz, setpoints counted.
    let start = Instant::now();
    let (mut next_state, mut next_hb, mut setpoints) = (start, start, 0u64);
    while start.elapsed().as_secs_f64() < seconds {
        let now = Instant::now();
        if now >= next_hb {
            v.heartbeat();
            next_hb += Duration::from_secs(1);
        }
        if now >= next_state {
            v.time_ms = start.elapsed().as_millis() as u32;
            v.publish_state();
            next_state += Duration::from_millis(100);
        }
        for m in v.recv(Duration::from_millis(5)) {
            setpoints += u64::from(setpoint(&m).is_some());
        }
    }
    stop.store(true, Ordering::Relaxed);
    let wall = start.elapsed().as_secs_f64();
    flood.join().unwrap();
    feed.join().unwrap();
    let (_, out) = finish(child, Duration::from_secs(20));

    let log = cycle_log(&dir);
    let t: Vec<f64> = log.iter().map(|l| l["t"].as_f64().unwrap()).collect();
    let action = |l: &serde_json::Value| {
        l["action"]["action"]
            .as_str()
            .or(l["action"].as_str())
            .unwrap_or("?")
            .to_owned()
    };
    // The cycles while the flood ran, after the driver engaged.
    let first_track = log.iter().position(|l| action(l) == "track").unwrap();
    let tracked: Vec<&serde_json::Value> = log[first_track..]
        .iter()
        .filter(|l| l["t"].as_f64().unwrap() <= t[first_track] + seconds - 2.0)
        .collect();
    let not_track = tracked.iter().filter(|l| action(l) != "track").count();
    let mut jitter: Vec<f64> = tracked
        .windows(2)
        .map(|w| (w[1]["t"].as_f64().unwrap() - w[0]["t"].as_f64().unwrap() - 0.1).abs())
        .collect();
    jitter.sort_by(f64::total_cmp);
    let (p50, p99, max) = (
        percentile(&jitter, 0.5),
        percentile(&jitter, 0.99),
        *jitter.last().unwrap(),
    );
    let flood_rate = flooded.load(Ordering::Relaxed) as f64 / wall;
    let feed_rate = fed.load(Ordering::Relaxed) as f64 / wall;
    let summary = out
        .lines()
        .filter(|l| l.contains("link:") || l.contains("cycles"))
        .collect::<Vec<_>>()
        .join("\n");
    println!(
        "load: {wall:.1} s; flood {flood_rate:.0} datagrams/s, obstacle feed {feed_rate:.0} lines/s; \
         {} cycles tracked, {not_track} not tracked; cycle-period jitter p50 {:.3} ms, p99 {:.3} ms, \
         max {:.3} ms; {setpoints} setpoints received for {} cycles in the log\n{summary}",
        tracked.len(),
        p50 * 1e3,
        p99 * 1e3,
        max * 1e3,
        log.len()
    );
    assert!(
        flood_rate >= 0.8 * 1000.0 * flood_per_ms as f64,
        "{flood_rate}"
    );
    assert!(
        feed_rate >= 0.98 * 1000.0 * feed_per_ms as f64,
        "{feed_rate}"
    );
    assert_eq!(not_track, 0);
    assert!(p99 <= 0.005, "p99 jitter {p99}");
    // Every tracked cycle sent a setpoint the vehicle got (the log runs a little past
    // the vehicle's loop, hence ≤ rather than =).
    let track_cycles = log.iter().filter(|l| action(l) == "track").count() as u64;
    assert!(
        setpoints + 15 >= track_cycles,
        "{setpoints} setpoints for {track_cycles} tracked cycles"
    );
}
