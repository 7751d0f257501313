//! Taking control of the vehicle (`driver/src/engage.rs`) against the real
//! binary: mode and arm requests with their acknowledgements, refusals,
//! bounded retries, and a pilot taking over.

mod common;

use std::time::Duration;

use common::*;
use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage, MavResult};

fn commands(v: &FakeVehicle, cmd: MavCmd) -> usize {
    v.commands
        .iter()
        .filter(|m| matches!(m, MavMessage::COMMAND_LONG(c) if c.command == cmd))
        .count()
}

fn phases(dir: &std::path::Path) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for l in cycle_log(dir) {
        let p = l["vehicle"]["phase"].as_str().unwrap().to_owned();
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    out
}

fn actions(dir: &std::path::Path) -> Vec<String> {
    cycle_log(dir)
        .iter()
        .map(|l| l["action"]["action"].as_str().unwrap().to_owned())
        .collect()
}

const REQUEST: &str = "set_mode = \"guided\"\narm = true\ncommand_retry_s = 0.3";

fn with_link(cfg: String, link: &str) -> String {
    cfg.replace("[link]", &format!("[link]\n{link}"))
}

#[test]
fn a_vehicle_that_denies_the_mode_is_never_commanded() {
    let dir = temp_dir("mode-denied");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    (v.mode, v.armed) = (MANUAL, false);
    v.on_mode = Answer::Refuse(MavResult::MAV_RESULT_DENIED);
    v.on_arm = Answer::Refuse(MavResult::MAV_RESULT_DENIED);
    let cfg = with_link(config(v.addr(), "[[8.0, 22.0, 3.0]]", ""), REQUEST);
    let child = spawn_driver(&dir, &cfg, 3.0);
    v.wait_for_driver(Duration::from_secs(20));
    let got = run_vehicle(&mut v, Duration::from_millis(2500), true, true);
    let (code, out) = finish(child, Duration::from_secs(15));
    assert_eq!(code, Some(2), "{out}");
    assert!(
        setpoints(&got).is_empty(),
        "motion setpoints sent to a vehicle that refused: {:?}",
        setpoints(&got)
    );
    assert!(
        !got.iter()
            .any(|(_, m)| matches!(m, MavMessage::MANUAL_CONTROL(_)))
    );
    // DENIED ends the requests at once; arming is never asked in the wrong mode.
    assert_eq!(
        commands(&v, MavCmd::MAV_CMD_DO_SET_MODE),
        1,
        "{:?}",
        v.commands
    );
    assert_eq!(commands(&v, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM), 0);
    assert!(out.contains("COMMAND_ACK mode GUIDED: DENIED"), "{out}");
    assert!(
        out.contains("refused: mode GUIDED DENIED after 1 request(s)"),
        "{out}"
    );
    assert!(out.contains("vehicle REFUSED MANUAL disarmed"), "{out}");
    assert_eq!(phases(&dir), ["wait_link", "engaging", "refused"]);
    assert!(!actions(&dir).iter().any(|a| a == "track" || a == "hold"));
}

#[test]
fn a_vehicle_that_denies_arming_is_never_commanded() {
    let dir = temp_dir("arm-denied");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    (v.mode, v.armed) = (MANUAL, false);
    v.on_arm = Answer::Refuse(MavResult::MAV_RESULT_DENIED);
    let cfg = with_link(config(v.addr(), "[[8.0, 22.0, 3.0]]", ""), REQUEST);
    let child = spawn_driver(&dir, &cfg, 3.0);
    v.wait_for_driver(Duration::from_secs(20));
    let got = run_vehicle(&mut v, Duration::from_millis(2500), true, true);
    let (_, out) = finish(child, Duration::from_secs(15));
    assert_eq!(v.mode, GUIDED, "the mode request was carried out");
    assert!(setpoints(&got).is_empty(), "{:?}", setpoints(&got));
    assert_eq!(commands(&v, MavCmd::MAV_CMD_DO_SET_MODE), 1);
    assert_eq!(commands(&v, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM), 1);
    assert!(out.contains("COMMAND_ACK arming: DENIED"), "{out}");
    assert!(out.contains("refused: arming DENIED"), "{out}");
    assert_eq!(phases(&dir), ["wait_link", "engaging", "refused"]);
}

#[test]
fn unanswered_requests_are_repeated_a_bounded_number_of_times() {
    let dir = temp_dir("mode-unanswered");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    (v.mode, v.armed) = (MANUAL, true);
    v.on_mode = Answer::Ignore;
    let cfg = with_link(config(v.addr(), "[[8.0, 22.0, 3.0]]", ""), REQUEST);
    let child = spawn_driver(&dir, &cfg, 3.0);
    v.wait_for_driver(Duration::from_secs(20));
    let got = run_vehicle(&mut v, Duration::from_millis(2500), true, true);
    let (_, out) = finish(child, Duration::from_secs(15));
    assert!(setpoints(&got).is_empty());
    // command_attempts = 3 (default), 0.3 s apart: all spent well within 2.5 s.
    assert_eq!(
        commands(&v, MavCmd::MAV_CMD_DO_SET_MODE),
        3,
        "{:?}",
        v.commands
    );
    assert!(
        out.contains("refused: mode GUIDED unanswered after 3 request(s)"),
        "{out}"
    );
}

#[test]
fn mode_then_arm_then_track_until_a_pilot_takes_over() {
    let dir = temp_dir("takeover");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    (v.mode, v.armed) = (MANUAL, false);
    let cfg = with_link(
        config(v.addr(), "[[8.0, 22.0, 3.0]]", "")
            .replace("status_period_s = 0", "status_period_s = 0.2"),
        REQUEST,
    );
    let child = spawn_driver(&dir, &cfg, 6.0);
    v.wait_for_driver(Duration::from_secs(20));
    let engaged = run_vehicle(&mut v, Duration::from_millis(2000), true, true);
    assert_eq!((v.mode, v.armed), (GUIDED, true));
    let moving = setpoints(&engaged)
        .iter()
        .filter(|(_, s)| speed(s.v) > 0.04)
        .count();
    assert!(moving >= 5, "tracking once GUIDED and armed: {moving}");
    // The pilot switches to MANUAL (still armed): the driver stops at once.
    v.mode = MANUAL;
    let after = run_vehicle(&mut v, Duration::from_millis(1500), true, true);
    let late: Vec<_> = setpoints(&after)
        .into_iter()
        .filter(|(t, _)| *t > 0.5)
        .collect();
    assert!(
        late.is_empty(),
        "commanding after the pilot took over: {late:?}"
    );
    let (_, out) = finish(child, Duration::from_secs(15));
    assert!(
        out.contains("vehicle left the driver's control: now MANUAL armed"),
        "{out}"
    );
    // No attempt to take control back.
    assert_eq!(commands(&v, MavCmd::MAV_CMD_DO_SET_MODE), 1);
    assert_eq!(commands(&v, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM), 1);
    assert!(out.contains("[ENGAGED GUIDED armed]"), "status line: {out}");
    assert!(
        out.contains("[OVERRIDDEN MANUAL armed]"),
        "status line: {out}"
    );
    assert_eq!(
        phases(&dir),
        ["wait_link", "engaging", "engaged", "overridden"]
    );
    let log = cycle_log(&dir);
    let engaged_line = log
        .iter()
        .find(|l| l["vehicle"]["phase"] == "engaged")
        .unwrap();
    assert_eq!(engaged_line["vehicle"]["mode"], "GUIDED");
    assert_eq!(engaged_line["vehicle"]["armed"], true);
    let acts = actions(&dir);
    let first_track = acts.iter().position(|a| a == "track").unwrap();
    assert!(
        acts[..first_track]
            .iter()
            .all(|a| a == "silent" || a == "standby")
    );
    assert!(matches!(
        acts.last().unwrap().as_str(),
        "standby" | "silent"
    ));
}

#[test]
fn without_requests_the_driver_waits_for_the_pilot() {
    let dir = temp_dir("pilot-setup");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    (v.mode, v.armed) = (GUIDED, true);
    // manual_control: GUIDED is not a mode MANUAL_CONTROL flies in.
    let cfg = with_link(
        config(v.addr(), "[[8.0, 22.0, 3.0]]", ""),
        "command = \"manual_control\"\nmanual_control_full_scale = [100.0, 100.0, 100.0, 30.0]",
    );
    let child = spawn_driver(&dir, &cfg, 5.0);
    v.wait_for_driver(Duration::from_secs(20));
    let wrong_mode = run_vehicle(&mut v, Duration::from_millis(1200), true, true);
    assert!(
        !wrong_mode
            .iter()
            .any(|(_, m)| matches!(m, MavMessage::MANUAL_CONTROL(_))),
        "sticks sent in GUIDED"
    );
    // The pilot selects STABILIZE but has not armed: still nothing.
    (v.mode, v.armed) = (STABILIZE, false);
    let disarmed = run_vehicle(&mut v, Duration::from_millis(800), true, true);
    assert!(
        !disarmed
            .iter()
            .any(|(_, m)| matches!(m, MavMessage::MANUAL_CONTROL(_)))
    );
    // Armed: sticks.
    v.armed = true;
    let flying = run_vehicle(&mut v, Duration::from_millis(1200), true, true);
    let sticks = flying
        .iter()
        .filter(|(_, m)| matches!(m, MavMessage::MANUAL_CONTROL(_)))
        .count();
    assert!(sticks >= 5, "{sticks}");
    let (_, out) = finish(child, Duration::from_secs(15));
    // The driver asked for neither mode nor arming.
    assert_eq!(commands(&v, MavCmd::MAV_CMD_DO_SET_MODE), 0);
    assert_eq!(commands(&v, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM), 0);
    assert!(out.contains("engaged: STABILIZE armed"), "{out}");
}

#[test]
fn acknowledgements_for_another_ground_station_are_not_ours() {
    let dir = temp_dir("foreign-ack");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    (v.mode, v.armed) = (GUIDED, false);
    // Our first arm request goes unanswered ...
    v.on_arm = Answer::Ignore;
    let cfg = with_link(
        config(v.addr(), "[[8.0, 22.0, 3.0]]", ""),
        "arm = true\ncommand_retry_s = 0.5",
    );
    let child = spawn_driver(&dir, &cfg, 4.0);
    v.wait_for_driver(Duration::from_secs(20));
    // ... while the vehicle tells QGroundControl (255/190) that *its* arm
    // request was DENIED: COMMAND_ACK{command 400, result 2, progress 0,
    // result_param2 0, target 255/190} with the MAVLink 2 target extension.
    let foreign = frame_with_payload(1, 1, 77, &[0x90, 0x01, 2, 0, 0, 0, 0, 0, 255, 190]);
    let to = v.driver.unwrap();
    for _ in 0..4 {
        v.socket.send_to(&foreign, to).unwrap();
        run_vehicle(&mut v, Duration::from_millis(100), true, true);
    }
    // From now on arming works: the driver's next attempt succeeds.
    v.on_arm = Answer::Accept;
    let got = run_vehicle(&mut v, Duration::from_millis(2000), true, true);
    let (_, out) = finish(child, Duration::from_secs(15));
    assert!(
        !out.contains("refused"),
        "a foreign DENIED was taken for ours: {out}"
    );
    assert!(v.armed);
    assert!(
        setpoints(&got).iter().any(|(_, s)| speed(s.v) > 0.04),
        "{out}"
    );
    assert!(commands(&v, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM) >= 2);
}
