//! The driver's own identity, what counts as "unexpected", and the loop rate —
//! against the real binary.

mod common;

use std::time::Duration;

use common::*;
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, GLOBAL_POSITION_INT_DATA, MavCmd, MavMessage, MavSeverity,
    PARAM_REQUEST_LIST_DATA, PARAM_VALUE_DATA, SERVO_OUTPUT_RAW_DATA, STATUSTEXT_DATA,
    SYS_STATUS_DATA, SYSTEM_TIME_DATA, VFR_HUD_DATA,
};

#[test]
fn the_drivers_own_ids_are_configurable() {
    let dir = temp_dir("ids");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    v.expect_id = (42, 7);
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", "")
        .replace("[link]", "[link]\nsystem_id = 42\ncomponent_id = 7");
    let child = spawn_driver(&dir, &cfg, 2.0);
    v.wait_for_driver(Duration::from_secs(20));
    // recv() asserts (42, 7) on every frame.
    let got = run_vehicle(&mut v, Duration::from_millis(1200), true, true);
    assert!(setpoints(&got).iter().any(|(_, s)| speed(s.v) > 0.04));
    finish(child, Duration::from_secs(15));
}

/// A burst of what ArduSub streams to a GCS besides what the driver uses.
fn ardusub_telemetry() -> Vec<MavMessage> {
    let mut text = [0u8; 50];
    text[..15].copy_from_slice(b"PreArm: testing");
    vec![
        MavMessage::SYS_STATUS(SYS_STATUS_DATA::default()),
        MavMessage::VFR_HUD(VFR_HUD_DATA::default()),
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA::default()),
        MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA::default()),
        MavMessage::PARAM_VALUE(PARAM_VALUE_DATA::default()),
        MavMessage::SYSTEM_TIME(SYSTEM_TIME_DATA::default()),
        MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity: MavSeverity::MAV_SEVERITY_WARNING,
            text: text.into(),
        }),
        // A command for QGroundControl (255/190) on the same link.
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            target_system: 255,
            target_component: 190,
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            ..Default::default()
        }),
    ]
}

#[test]
fn ordinary_telemetry_is_ignored_and_only_requests_to_us_are_unexpected() {
    let dir = temp_dir("unexpected");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", "");
    let child = spawn_driver(&dir, &cfg, 2.5);
    v.wait_for_driver(Duration::from_secs(20));
    let telemetry = ardusub_telemetry();
    for _ in 0..10 {
        v.send_as(1, 1, &telemetry);
        run_vehicle(&mut v, Duration::from_millis(100), true, true);
    }
    // Two requests addressed to us that the driver does not implement.
    let to_us = [
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            target_system: 255,
            target_component: 196,
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            ..Default::default()
        }),
        MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
            target_system: 255,
            target_component: 0,
        }),
    ];
    v.send_as(1, 1, &to_us);
    run_vehicle(&mut v, Duration::from_millis(500), true, true);
    let (_, out) = finish(child, Duration::from_secs(15));
    assert_eq!(summary_count(&out, "unexpected"), 2, "{out}");
    // 7 of the 8 telemetry messages, 10 times (STATUSTEXT is used: printed).
    assert!(summary_count(&out, "ignored") >= 70, "{out}");
    assert!(
        out.contains("vehicle says (MAV_SEVERITY_WARNING): PreArm: testing"),
        "{out}"
    );
}

#[test]
fn the_timer_loop_keeps_its_rate() {
    let dir = temp_dir("rate");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", "");
    let child = spawn_driver(&dir, &cfg, 4.0);
    v.wait_for_driver(Duration::from_secs(20));
    run_vehicle(&mut v, Duration::from_millis(3500), true, true);
    finish(child, Duration::from_secs(15));
    let t: Vec<f64> = cycle_log(&dir)
        .iter()
        .map(|l| l["t"].as_f64().unwrap())
        .collect();
    assert!(t.len() >= 30, "{}", t.len());
    // The driver's own clock, so no race with this test's: the cycles sit on the
    // grid t0 + k / rate_hz. Lateness does not accumulate (deadline scheduling);
    // the old "now + period" schedule drifted by each cycle's lateness (9.76 Hz
    // for 10 Hz).
    let behind: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(k, tk)| tk - 0.1 * k as f64)
        .collect();
    let worst = behind.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        worst < 0.03,
        "a cycle {worst:.4} s behind the grid (drift): {behind:?}"
    );
    let rate = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    assert!(
        (rate - 10.0).abs() < 0.1,
        "{rate:.4} Hz over {} cycles",
        t.len()
    );
}
