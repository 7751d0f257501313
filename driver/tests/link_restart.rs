//! A vehicle behind `udpin:` that comes back from another source port (its
//! companion router restarted) is re-pinned — only from an address in
//! `allowed_sources` and only by the vehicle's own heartbeat.

mod common;

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use common::*;
use mavlink::dialects::ardupilotmega::MavMessage;

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A fake vehicle sending to the driver's `udpin:` port from `bind`.
fn vehicle_at(bind: &str, driver_port: u16) -> FakeVehicle {
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    v.socket = UdpSocket::bind(bind).unwrap();
    v.driver = Some(format!("127.0.0.1:{driver_port}").parse().unwrap());
    v
}

/// Runs `v` until a moving setpoint arrives (true) or `timeout` passes.
fn until_tracking(v: &mut FakeVehicle, timeout: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        let got = run_vehicle(v, Duration::from_millis(250), true, true);
        if setpoints(&got).iter().any(|(_, s)| speed(s.v) > 0.04) {
            return true;
        }
    }
    false
}

#[test]
fn the_vehicle_is_re_pinned_from_a_new_port_but_nobody_else_is() {
    let dir = temp_dir("repin");
    let port = free_port();
    let cfg = config("127.0.0.1:9".parse().unwrap(), "[[8.0, 22.0, 3.0]]", "")
        .replace(
            "address = \"udpout:127.0.0.1:9\"",
            &format!(
                "address = \"udpin:127.0.0.1:{port}\"\nallowed_sources = [\"127.0.0.1\"]\nrepin_silence_s = 0.5"
            ),
        );
    assert!(cfg.contains("udpin"), "{cfg}");
    let child = spawn_driver(&dir, &cfg, 7.0);
    // The vehicle's first router port.
    let mut old = vehicle_at("127.0.0.1:0", port);
    assert!(
        until_tracking(&mut old, Duration::from_secs(20)),
        "never tracked on the first port"
    );
    // The router restarts: the old port falls silent. Meanwhile an intruder on
    // 127.0.0.2 (not in allowed_sources) and another system on an allowed
    // address send heartbeats; neither takes the link.
    let mut intruder = vehicle_at("127.0.0.2:0", port);
    let mut other_system = vehicle_at("127.0.0.1:0", port);
    let start = Instant::now();
    let mut stolen = 0;
    while start.elapsed() < Duration::from_millis(1500) {
        intruder.heartbeat();
        intruder.publish_state();
        let hb = other_system.heartbeat_message();
        other_system.send_as(42, 1, &[hb]);
        for v in [&mut intruder, &mut other_system] {
            stolen += v
                .recv(Duration::from_millis(50))
                .iter()
                .filter(|m| matches!(m, MavMessage::SET_POSITION_TARGET_LOCAL_NED(_)))
                .count();
        }
    }
    assert_eq!(stolen, 0, "setpoints went to an intruder");
    // The vehicle is back from a new port: re-pinned, tracking resumes there.
    let mut new = vehicle_at("127.0.0.1:0", port);
    // Its clock is recognisable in the setpoints (they echo the state's time).
    new.time_ms = 1_000_000;
    assert!(
        until_tracking(&mut new, Duration::from_secs(10)),
        "not re-pinned to the vehicle's new port"
    );
    // The old port got nothing meant for the new one (what it holds was sent
    // before the re-pin).
    run_vehicle(&mut new, Duration::from_millis(500), true, true);
    loop {
        let queued = old.recv(Duration::from_millis(100));
        if queued.is_empty() {
            break;
        }
        for m in &queued {
            if let Some(s) = setpoint(m) {
                assert!(s.time_boot_ms < 1_000_000, "sent to the old port: {s:?}");
            }
        }
    }
    let (_, out) = {
        drop(new);
        finish(child, Duration::from_secs(20))
    };
    assert_eq!(summary_count(&out, "re-pins"), 1, "{out}");
    assert!(summary_count(&out, "wrong address") >= 10, "{out}");
    assert!(
        out.contains("link re-pinned to the vehicle at 127.0.0.1:"),
        "{out}"
    );
}
