//! The failsafes of `seaband-driver`, each against the real binary and a fake
//! ArduSub vehicle on loopback (see `driver/README.md`, "Failsafes").

mod common;

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use common::*;
use mavlink::dialects::ardupilotmega::{LOCAL_POSITION_NED_DATA, MavMessage};

/// Runs the fake vehicle for `duration`: heartbeats every 0.25 s if `heartbeats`,
/// state every 50 ms if `state`; returns the setpoints received, with the time
/// since the start of this phase.
fn phase(
    v: &mut FakeVehicle,
    duration: Duration,
    heartbeats: bool,
    state: bool,
) -> Vec<(f64, Setpoint)> {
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
            if let Some(s) = setpoint(&m) {
                out.push((start.elapsed().as_secs_f64(), s));
            }
        }
    }
    out
}

#[test]
fn stale_state_commands_zero_velocity_within_two_cycles() {
    let dir = temp_dir("stale");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    // 10 Hz loop, stale after 0.1 s (one cycle) without a fix.
    let cfg = config(
        v.addr(),
        "[[8.0, 22.0, 3.0]]",
        "[failsafe]\nstate_timeout_s = 0.1\n",
    );
    let child = spawn_driver(&dir, &cfg, 8.0);
    v.wait_for_driver(Duration::from_secs(20));

    let tracking = phase(&mut v, Duration::from_millis(1500), true, true);
    let moving: Vec<_> = tracking.iter().filter(|(_, s)| speed(s.v) > 0.04).collect();
    assert!(
        moving.len() >= 8,
        "the driver should track while the state is fresh: {tracking:?}"
    );
    // Eastward towards w = (8, 22, 3), from (8, 13, 3).
    let (_, last) = moving.last().unwrap();
    assert!(last.v[1] > 0.04 && last.v[0].abs() < 0.05, "{last:?}");

    // The vehicle stops publishing state; heartbeats go on.
    let after = phase(&mut v, Duration::from_millis(1000), true, false);
    let first_zero = after
        .iter()
        .position(|(_, s)| speed(s.v) == 0.0)
        .expect("no zero-velocity setpoint after the state stopped");
    assert!(
        first_zero <= 1,
        "zero velocity came at cycle {} (> 2): {after:?}",
        first_zero + 1
    );
    // And it stays zero, at the last known heading.
    for (_, s) in &after[first_zero..] {
        assert_eq!(s.v, [0.0; 3]);
        assert!((s.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    }
    assert!(
        after.len() >= 8,
        "setpoints keep coming at 10 Hz: {}",
        after.len()
    );
    let (code, out) = finish(child, Duration::from_secs(15));
    assert_eq!(
        code,
        Some(2),
        "stopped by --max-time-s before the mission was done: {out}"
    );
    let log = cycle_log(&dir);
    assert!(
        log.iter()
            .any(|l| l["action"]["action"] == "hold" && l["action"]["reason"] == "stale_state"),
        "the log names the reason"
    );
}

#[test]
fn garbage_unknown_systems_and_other_addresses_are_ignored_and_counted() {
    let dir = temp_dir("intruders");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let cfg = config(
        v.addr(),
        "[[8.0, 22.0, 3.0]]",
        "[failsafe]\nstate_timeout_s = 0.3\n",
    );
    let child = spawn_driver(&dir, &cfg, 5.0);
    v.wait_for_driver(Duration::from_secs(20));
    let driver = v.driver.unwrap();
    let intruder = UdpSocket::bind("127.0.0.1:0").unwrap();
    let spoof = MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: 1,
        x: 100.0,
        y: 100.0,
        z: 10.0,
        ..Default::default()
    });
    let start = Instant::now();
    let mut sent = 0;
    let mut setpoints = Vec::new();
    while start.elapsed() < Duration::from_millis(2500) {
        v.heartbeat();
        // The real state only for the first second.
        if start.elapsed() < Duration::from_secs(1) {
            v.time_ms += 100;
            v.publish_state();
        }
        // Garbage, a frame from system 42 on the vehicle's own address, and a
        // correctly-addressed frame from another socket.
        v.socket
            .send_to(b"\xfd\x1c\x00\x00garbage that looks like a frame", driver)
            .unwrap();
        v.socket.send_to(&frame(42, 1, 0, &spoof), driver).unwrap();
        intruder.send_to(&frame(1, 1, 0, &spoof), driver).unwrap();
        sent += 1;
        for m in v.recv(Duration::from_millis(100)) {
            if let Some(s) = setpoint(&m) {
                setpoints.push((start.elapsed().as_secs_f64(), s));
            }
        }
    }
    let (code, out) = finish(child, Duration::from_secs(15));
    assert_eq!(code, Some(2), "{out}");
    // The summary line counts every kind.
    let count = |what: &str| -> u64 {
        let i = out
            .find(what)
            .unwrap_or_else(|| panic!("`{what}` not in: {out}"));
        out[..i]
            .trim_end()
            .rsplit(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(count("malformed") >= sent - 2, "{out}");
    assert!(count("unknown system/component") >= sent - 2, "{out}");
    assert!(count("wrong address") >= sent - 2, "{out}");
    // The spoofed position never reached the planner ...
    let log = cycle_log(&dir);
    assert!(!log.is_empty());
    for l in &log {
        assert!(
            l["position"][0].as_f64().unwrap() < 50.0,
            "spoofed position accepted: {l}"
        );
    }
    // ... nor kept the state fresh: once the real state stopped, the driver held.
    let late: Vec<_> = setpoints.iter().filter(|(t, _)| *t > 1.6).collect();
    assert!(!late.is_empty());
    assert!(late.iter().all(|(_, s)| s.v == [0.0; 3]), "{late:?}");
}

#[test]
fn a_blocked_planner_holds_and_resumes() {
    let dir = temp_dir("blocked");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let feed = UdpSocket::bind("127.0.0.1:0").unwrap();
    let feed_port = {
        let probe = UdpSocket::bind("127.0.0.1:0").unwrap();
        probe.local_addr().unwrap().port()
    };
    let extra = format!(
        "[obstacles]\nbind = \"127.0.0.1:{feed_port}\"\nallowed_sources = [\"127.0.0.1\"]\ntimeout_s = 0\n"
    );
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", &extra);
    let child = spawn_driver(&dir, &cfg, 6.0);
    v.wait_for_driver(Duration::from_secs(20));
    let feed_addr: std::net::SocketAddr = format!("127.0.0.1:{feed_port}").parse().unwrap();

    let before = phase(&mut v, Duration::from_millis(1000), true, true);
    assert!(
        before.iter().rev().take(3).all(|(_, s)| speed(s.v) > 0.04),
        "{before:?}"
    );
    // A ball of radius 2 m around the waypoint: no free path to it.
    feed.send_to(
        br#"{"id":"rock","t":1,"shape":{"type":"ball","radius":2.0},"position":[8,22,3]}"#,
        feed_addr,
    )
    .unwrap();
    let during = phase(&mut v, Duration::from_millis(1000), true, true);
    let held: Vec<_> = during.iter().filter(|(t, _)| *t > 0.3).collect();
    assert!(held.len() >= 5, "{during:?}");
    assert!(held.iter().all(|(_, s)| s.v == [0.0; 3]), "{during:?}");
    // The obstacle is gone: tracking resumes.
    feed.send_to(br#"{"id":"rock","t":2,"remove":true}"#, feed_addr)
        .unwrap();
    let after = phase(&mut v, Duration::from_millis(1000), true, true);
    assert!(
        after.iter().rev().take(3).all(|(_, s)| speed(s.v) > 0.04),
        "{after:?}"
    );
    let _ = finish(child, Duration::from_secs(15));
    let log = cycle_log(&dir);
    let blocked: Vec<_> = log
        .iter()
        .filter(|l| l["action"]["reason"] == "planner_blocked")
        .collect();
    assert!(!blocked.is_empty());
    assert_eq!(blocked[0]["nav"]["status"]["status"], "blocked");
}

#[test]
fn link_loss_stops_motion_commands_until_the_vehicle_is_back() {
    let dir = temp_dir("link");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let cfg = config(
        v.addr(),
        "[[8.0, 22.0, 3.0]]",
        "[failsafe]\nstate_timeout_s = 0.3\nlink_timeout_s = 0.6\n",
    );
    let child = spawn_driver(&dir, &cfg, 5.0);
    v.wait_for_driver(Duration::from_secs(20));
    let up = phase(&mut v, Duration::from_millis(800), true, true);
    assert!(up.iter().filter(|(_, s)| speed(s.v) > 0.04).count() >= 4);
    // Silence from the vehicle: after 0.6 s no more setpoints at all.
    let start = Instant::now();
    let mut heartbeats = 0;
    let mut late_setpoints = Vec::new();
    while start.elapsed() < Duration::from_millis(1500) {
        for m in v.recv(Duration::from_millis(50)) {
            match m {
                MavMessage::HEARTBEAT(_) => heartbeats += 1,
                m => {
                    if let Some(s) = setpoint(&m)
                        && start.elapsed() > Duration::from_millis(800)
                    {
                        late_setpoints.push(s);
                    }
                }
            }
        }
    }
    assert!(
        late_setpoints.is_empty(),
        "motion sent with the link lost: {late_setpoints:?}"
    );
    assert!(heartbeats >= 1, "our heartbeats go on");
    // The vehicle is back.
    let back = phase(&mut v, Duration::from_millis(800), true, true);
    assert!(
        back.iter().filter(|(_, s)| speed(s.v) > 0.04).count() >= 3,
        "{back:?}"
    );
    let (_, out) = finish(child, Duration::from_secs(15));
    // Lost once in the silence, and once more after the test stops (the driver
    // runs on to --max-time-s).
    assert!(out.contains("link losses 2"), "{out}");
    let actions: Vec<String> = cycle_log(&dir)
        .iter()
        .map(|l| l["action"]["action"].as_str().unwrap().to_owned())
        .collect();
    // Silent before the vehicle's first heartbeat, then tracking, then silent ...
    let first_track = actions.iter().position(|a| a == "track").unwrap();
    let first_silent = first_track
        + actions[first_track..]
            .iter()
            .position(|a| a == "silent")
            .unwrap();
    assert!(
        actions[first_silent..].iter().any(|a| a == "track"),
        "tracking resumed"
    );
}

#[test]
fn a_waypoint_without_progress_is_reported_unreachable_not_reached() {
    let dir = temp_dir("unreachable");
    // The vehicle never moves (thrusters dead, say): it ignores every setpoint.
    let mut v = FakeVehicle::new([0.0, 0.0, 2.0], 0.0);
    let cfg = config(v.addr(), "[[10.0, 0.0, 2.0]]", "")
        .replace("[mission]", "[mission]\nno_progress_timeout_s = 1.0");
    let child = spawn_driver(&dir, &cfg, 3.0);
    v.wait_for_driver(Duration::from_secs(20));
    let sent = phase(&mut v, Duration::from_millis(2500), true, true);
    assert!(
        sent.iter().any(|(_, s)| speed(s.v) > 0.04),
        "it keeps trying"
    );
    let (code, out) = finish(child, Duration::from_secs(15));
    assert_eq!(
        code,
        Some(3),
        "exit code 3 = stopped with the waypoint unreachable: {out}"
    );
    assert!(out.contains("0/1 waypoints"), "{out}");
    let log = cycle_log(&dir);
    let first = log
        .iter()
        .position(|l| l["unreachable"] == true)
        .expect("never reported");
    // Not before the timeout: the first second of tracking is not flagged.
    let track = log
        .iter()
        .position(|l| l["action"]["action"] == "track")
        .unwrap();
    assert!(log[first]["t"].as_f64().unwrap() - log[track]["t"].as_f64().unwrap() > 1.0);
    assert!(log[first..].iter().all(|l| l["unreachable"] == true));
}

#[test]
fn manual_control_mode_sends_sticks_and_neutral_when_the_state_is_stale() {
    let dir = temp_dir("manual");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    // MANUAL_CONTROL moves ArduSub only in the pilot-input modes.
    v.mode = MANUAL;
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", "[failsafe]\nstate_timeout_s = 0.2\n").replace(
        "[link]",
        "[link]\ncommand = \"manual_control\"\nmanual_control_full_scale = [100.0, 100.0, 100.0, 30.0]",
    );
    let child = spawn_driver(&dir, &cfg, 5.0);
    v.wait_for_driver(Duration::from_secs(20));
    let sticks = |v: &mut FakeVehicle, d: Duration, state: bool| {
        let start = Instant::now();
        let mut out = Vec::new();
        let mut next = start;
        while start.elapsed() < d {
            if Instant::now() >= next {
                v.heartbeat();
                if state {
                    v.time_ms += 100;
                    v.publish_state();
                }
                next += Duration::from_millis(100);
            }
            for m in v.recv(Duration::from_millis(20)) {
                if let MavMessage::MANUAL_CONTROL(mc) = m {
                    assert_eq!(mc.target, 1);
                    out.push((mc.x, mc.y, mc.z, mc.r));
                }
            }
        }
        out
    };
    let tracking = sticks(&mut v, Duration::from_millis(2000), true);
    assert!(tracking.len() >= 10, "{tracking:?}");
    // At rest and heading east towards an eastern waypoint: forward thrust.
    assert!(
        tracking.iter().rev().take(5).all(|s| s.0 > 0),
        "{tracking:?}"
    );
    assert!(
        tracking
            .iter()
            .all(|s| (-1000..=1000).contains(&s.0) && (0..=1000).contains(&s.2))
    );
    let stale = sticks(&mut v, Duration::from_millis(1000), false);
    assert!(stale.len() >= 5);
    assert!(
        stale.iter().skip(3).all(|s| *s == (0, 0, 500, 0)),
        "neutral sticks: {stale:?}"
    );
    let _ = finish(child, Duration::from_secs(15));
}
