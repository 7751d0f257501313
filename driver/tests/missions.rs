//! Whole missions with the real binary against a kinematic fake vehicle in
//! lock-step (`loop.cycle_on_state`): the vehicle publishes a state, waits for
//! the setpoint answering it, and moves by it for 0.1 s of its own time.

// REQUEST_DATA_STREAM and the *_INT global frames are superseded in MAVLink but still in use.
#![allow(deprecated)]

mod common;

use std::time::Duration;

use common::*;
use mavlink::dialects::ardupilotmega::{
    MISSION_COUNT_DATA, MISSION_ITEM_INT_DATA, MavCmd, MavFrame, MavMessage, MavMissionResult,
};
use std::time::Instant;

/// Flies until the driver stops answering; returns the trajectory.
fn fly(v: &mut FakeVehicle, max_steps: usize) -> Vec<[f64; 3]> {
    fly_until(v, max_steps, |_| false)
}

/// Flies in lock-step until the driver stops answering or `stop` says so
/// (given the setpoints so far); returns the trajectory.
fn fly_until(
    v: &mut FakeVehicle,
    max_steps: usize,
    stop: impl Fn(&[Setpoint]) -> bool,
) -> Vec<[f64; 3]> {
    let mut path = vec![v.position];
    let mut answers = Vec::new();
    for step in 0..max_steps {
        if stop(&answers) {
            break;
        }
        if step % 10 == 0 {
            v.heartbeat();
        }
        v.time_ms += 100;
        v.publish_state();
        let mut answer = None;
        for _ in 0..20 {
            for m in v.recv(Duration::from_millis(50)) {
                if let Some(s) = setpoint(&m)
                    && s.time_boot_ms == v.time_ms
                {
                    answer = Some(s);
                }
            }
            if answer.is_some() {
                break;
            }
        }
        let Some(s) = answer else { break };
        answers.push(s);
        for i in 0..3 {
            v.position[i] += 0.1 * s.v[i];
        }
        if speed(s.v) > 0.0 {
            v.heading = s.yaw;
        }
        path.push(v.position);
    }
    path
}

fn closest(path: &[[f64; 3]], c: [f64; 3]) -> ([f64; 3], f64) {
    path.iter()
        .map(|p| {
            let d = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
            (*p, d)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn field_case_6_2_2_with_virtual_obstacles_from_the_world_file() {
    let dir = temp_dir("field");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    let world = repo().join("worlds/field-virtual-obstacles.toml");
    let extra = format!(
        "[obstacles]\nworld = \"{}\"\n[loop]\ncycle_on_state = true\n",
        world.display()
    );
    // Eq. (35).
    let cfg = config(
        v.addr(),
        "[[8.0, 15.0, 3.0], [8.0, 22.0, 3.0], [2.0, 20.0, 3.0], [4.0, 12.0, 3.0]]",
        &extra,
    );
    let child = spawn_driver(&dir, &cfg, 120.0);
    v.wait_for_driver(Duration::from_secs(20));
    let path = fly(&mut v, 6000);
    let (code, out) = finish(child, Duration::from_secs(30));
    assert_eq!(code, Some(0), "mission not complete: {out}");
    assert!(out.contains("4/4 waypoints"), "{out}");
    for w in [
        [8.0, 15.0, 3.0],
        [8.0, 22.0, 3.0],
        [2.0, 20.0, 3.0],
        [4.0, 12.0, 3.0],
    ] {
        let (_, d) = closest(&path, w);
        assert!(d <= 1.0, "waypoint {w:?} missed by {d:.2} m");
    }
    // Eq. (36): below O1, above O2, never closer than 0.6 m to either surface.
    let (p1, d1) = closest(&path, [8.0, 19.0, 2.0]);
    assert!(p1[2] > 2.0 + 0.5, "should pass below O1: closest at {p1:?}");
    assert!(d1 - 1.0 >= 0.6, "clearance to O1 {:.2} m", d1 - 1.0);
    let (p2, d2) = closest(&path, [3.0, 15.0, 4.0]);
    assert!(p2[2] < 4.0 - 0.5, "should pass above O2: closest at {p2:?}");
    assert!(d2 - 1.0 >= 0.6, "clearance to O2 {:.2} m", d2 - 1.0);
    println!("{out}");
}

#[test]
fn waypoints_uploaded_with_the_mission_protocol() {
    let dir = temp_dir("mission");
    let mut v = FakeVehicle::new([0.0, 0.0, 2.0], 0.0);
    let extra = "[loop]\ncycle_on_state = true\n";
    let cfg = config(v.addr(), "[]", extra)
        .replace("[mission]", "[mission]\nsource = \"mavlink\"")
        .replace("[link]", "[link]\nmission_peers = [[250, 190]]");
    let child = spawn_driver(&dir, &cfg, 60.0);
    v.wait_for_driver(Duration::from_secs(20));
    v.heartbeat();
    v.publish_state();

    let item = |seq: u16, frame: MavFrame, x: f64, y: f64, z: f32| {
        MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            seq,
            frame,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            target_system: 255,
            target_component: 196,
            x: (x * 1e4) as i32,
            y: (y * 1e4) as i32,
            z,
            ..Default::default()
        })
    };
    let count = |n: u16| {
        MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: n,
            target_system: 255,
            target_component: 196,
        })
    };
    // Wait for a message matching `f` (answering heartbeats meanwhile).
    let expect = |v: &mut FakeVehicle, f: &dyn Fn(&MavMessage) -> bool| {
        for _ in 0..60 {
            v.heartbeat();
            v.publish_state();
            if v.recv(Duration::from_millis(50)).iter().any(f) {
                return;
            }
        }
        panic!("expected message did not come");
    };

    // A global-frame item is refused, and nothing is flown.
    v.send_as(250, 190, &[count(1)]);
    expect(
        &mut v,
        &|m| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == 0),
    );
    v.send_as(
        250,
        190,
        &[item(0, MavFrame::MAV_FRAME_GLOBAL, 63.0, 8.0, 5.0)],
    );
    expect(
        &mut v,
        &|m| matches!(m, MavMessage::MISSION_ACK(a) if a.mavtype == MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME),
    );
    // A valid two-item upload.
    v.send_as(250, 190, &[count(2)]);
    expect(
        &mut v,
        &|m| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == 0),
    );
    v.send_as(
        250,
        190,
        &[item(0, MavFrame::MAV_FRAME_LOCAL_NED, 3.0, 0.0, 2.0)],
    );
    expect(
        &mut v,
        &|m| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == 1),
    );
    v.send_as(
        250,
        190,
        &[item(1, MavFrame::MAV_FRAME_LOCAL_NED, 3.0, 3.0, 3.0)],
    );
    expect(
        &mut v,
        &|m| matches!(m, MavMessage::MISSION_ACK(a) if a.mavtype == MavMissionResult::MAV_MISSION_ACCEPTED),
    );
    let path = fly(&mut v, 3000);
    let (code, out) = finish(child, Duration::from_secs(30));
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("2/2 waypoints"), "{out}");
    assert!(closest(&path, [3.0, 3.0, 3.0]).1 <= 1.0);
    assert!(closest(&path, [3.0, 0.0, 2.0]).1 <= 1.0);
}

/// The last `n` setpoints were all zero velocity (a hold).
fn holding(n: usize) -> impl Fn(&[Setpoint]) -> bool {
    move |a: &[Setpoint]| a.len() > n && a[a.len() - n..].iter().all(|s| s.v == [0.0; 3])
}

#[test]
fn after_the_mission_the_driver_holds_and_keeps_its_heartbeats() {
    let dir = temp_dir("end-hold");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    let cfg = config(
        v.addr(),
        "[[8.0, 15.0, 3.0]]",
        "[loop]\ncycle_on_state = true\n",
    )
    .replace("exit_when_done = true", "exit_when_done = false");
    let child = spawn_driver(&dir, &cfg, 60.0);
    v.wait_for_driver(Duration::from_secs(20));
    let path = fly_until(&mut v, 2000, holding(10));
    assert!(closest(&path, [8.0, 15.0, 3.0]).1 <= 1.0);
    // The mission is over; the driver is still there: heartbeats at 1 Hz and
    // zero-velocity setpoints for as long as the vehicle talks to it.
    let start = Instant::now();
    let got = run_vehicle(&mut v, Duration::from_millis(2600), true, true);
    let heartbeats: Vec<f64> = got
        .iter()
        .filter(|(_, m)| matches!(m, MavMessage::HEARTBEAT(_)))
        .map(|(t, _)| *t)
        .collect();
    assert!(heartbeats.len() >= 2, "{heartbeats:?}");
    let sp = setpoints(&got);
    assert!(sp.len() >= 10);
    assert!(sp.iter().all(|(_, s)| s.v == [0.0; 3]), "{sp:?}");
    assert!(start.elapsed() >= Duration::from_millis(2600));
    let mut child = child;
    let _ = child.kill();
    let (_, out) = finish(child, Duration::from_secs(5));
    assert!(out.contains("mission complete: holding"), "{out}");
    let log = cycle_log(&dir);
    let done = log.iter().position(|l| l["mission"] == "done").unwrap();
    assert!(
        log[done..]
            .iter()
            .all(|l| l["action"]["reason"] == "mission_complete")
    );
}

#[test]
fn end_action_return_flies_back_to_the_first_waypoint() {
    let dir = temp_dir("end-return");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    let cfg = config(
        v.addr(),
        "[[8.0, 15.0, 3.0], [8.0, 18.0, 3.0]]",
        "[loop]\ncycle_on_state = true\n",
    )
    .replace("[mission]", "[mission]\nend_action = \"return\"");
    let child = spawn_driver(&dir, &cfg, 120.0);
    v.wait_for_driver(Duration::from_secs(20));
    let path = fly(&mut v, 6000);
    let (code, out) = finish(child, Duration::from_secs(30));
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("2/2 waypoints"), "{out}");
    let far = path
        .iter()
        .position(|p| (p[1] - 18.0).abs() <= 1.01)
        .unwrap_or_else(|| {
            panic!(
                "never reached the last waypoint: {:?}",
                &path[path.len().saturating_sub(5)..]
            )
        });
    let back = path[far..]
        .iter()
        .map(|p| ((p[0] - 8.0).powi(2) + (p[1] - 15.0).powi(2) + (p[2] - 3.0).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min);
    // The acceptance radius (1 m), as the band judges it.
    assert!(
        back <= 1.01,
        "did not return: {back:.2} m from the first waypoint"
    );
    assert!(
        out.contains("mission complete: Return to [8.00, 15.00, 3.00]"),
        "{out}"
    );
    assert!(out.contains("end action Return done: holding"), "{out}");
    let states: Vec<String> = cycle_log(&dir)
        .iter()
        .map(|l| l["mission"].as_str().unwrap().to_owned())
        .collect();
    let first_leg = states.iter().position(|s| s == "end_leg").unwrap();
    assert!(states[..first_leg].iter().all(|s| s == "flying"));
    assert_eq!(states.last().unwrap(), "done");
}

#[test]
fn end_action_surface_rises_to_the_surface() {
    let dir = temp_dir("end-surface");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], std::f64::consts::FRAC_PI_2);
    let cfg = config(
        v.addr(),
        "[[8.0, 15.0, 3.0]]",
        "[loop]\ncycle_on_state = true\n",
    )
    .replace("[mission]", "[mission]\nend_action = \"surface\"");
    let child = spawn_driver(&dir, &cfg, 120.0);
    v.wait_for_driver(Duration::from_secs(20));
    let path = fly(&mut v, 6000);
    let (code, out) = finish(child, Duration::from_secs(30));
    assert_eq!(code, Some(0), "{out}");
    let last = path.last().unwrap();
    assert!(last[2] <= 1.0, "ended at depth {:.2} m", last[2]);
    assert!(
        ((last[0] - 8.0).powi(2) + (last[1] - 15.0).powi(2)).sqrt() <= 1.0,
        "{last:?}"
    );
    assert!(out.contains("end action Surface done"), "{out}");
}

/// The meridian and prime-vertical radii of WGS-84 (published formulas,
/// `M = a(1−e²)/(1−e² sin²φ)^{3/2}`, `N = a/(1−e² sin²φ)^{1/2}`): over a few
/// metres `north = M Δφ`, `east = N cos φ Δλ` to micrometres — an independent
/// check of the driver's exact conversion.
fn small_offset_ned(lat0: f64, dlat_e7: i32, dlon_e7: i32) -> [f64; 2] {
    let (a, f) = (6_378_137.0f64, 1.0 / 298.257_223_563);
    let e2 = f * (2.0 - f);
    let s2 = lat0.to_radians().sin().powi(2);
    let m = a * (1.0 - e2) / (1.0 - e2 * s2).powf(1.5);
    let n = a / (1.0 - e2 * s2).sqrt();
    [
        m * (f64::from(dlat_e7) * 1e-7).to_radians(),
        n * lat0.to_radians().cos() * (f64::from(dlon_e7) * 1e-7).to_radians(),
    ]
}

#[test]
fn a_qgroundcontrol_mission_in_a_global_frame_is_flown_in_the_local_frame() {
    let dir = temp_dir("mission-global");
    let mut v = FakeVehicle::new([0.0, 0.0, 2.0], 0.0);
    let (lat0, lon0) = (634_400_000i32, 104_000_000i32);
    let cfg = config(
        v.addr(),
        "[]",
        "[loop]\ncycle_on_state = true\n[mission.origin]\nlat_deg = 63.44\nlon_deg = 10.40\n",
    )
    .replace("[mission]", "[mission]\nsource = \"mavlink\"")
    .replace("[link]", "[link]\nmission_peers = [[250, 190]]");
    let child = spawn_driver(&dir, &cfg, 60.0);
    v.wait_for_driver(Duration::from_secs(20));
    v.heartbeat();
    v.publish_state();
    let item = |seq: u16, frame: MavFrame, dlat: i32, dlon: i32, alt: f32| {
        MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            seq,
            frame,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            target_system: 255,
            target_component: 196,
            x: lat0 + dlat,
            y: lon0 + dlon,
            z: alt,
            ..Default::default()
        })
    };
    let count = |n: u16| {
        MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: n,
            target_system: 255,
            target_component: 196,
        })
    };
    let expect = |v: &mut FakeVehicle, f: &dyn Fn(&MavMessage) -> bool| {
        for _ in 0..60 {
            v.heartbeat();
            v.publish_state();
            if v.recv(Duration::from_millis(50)).iter().any(f) {
                return;
            }
        }
        panic!("expected message did not come");
    };
    let ack = |r: MavMissionResult| move |m: &MavMessage| matches!(m, MavMessage::MISSION_ACK(a) if a.mavtype == r);
    let request = |seq: u16| move |m: &MavMessage| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == seq);
    // Refused, each with its own result: a terrain frame, a latitude beyond
    // 90°, a waypoint above the surface, and a fence upload (mission_type 1).
    for (bad, result) in [
        (
            item(0, MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT_INT, 0, 0, -1.0),
            MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME,
        ),
        (
            item(
                0,
                MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                300_000_000,
                0,
                -1.0,
            ),
            MavMissionResult::MAV_MISSION_INVALID_PARAM5_X,
        ),
        (
            item(0, MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 0, 0, 2.0),
            MavMissionResult::MAV_MISSION_INVALID_PARAM7,
        ),
    ] {
        v.send_as(250, 190, &[count(1)]);
        expect(&mut v, &request(0));
        v.send_as(250, 190, &[bad]);
        expect(&mut v, &ack(result));
    }
    // MISSION_COUNT{count 2, target 255/196, mission_type 1 = fence}.
    let fence = frame_with_payload(250, 190, 44, &[2, 0, 255, 196, 1]);
    v.socket.send_to(&fence, v.driver.unwrap()).unwrap();
    expect(&mut v, &ack(MavMissionResult::MAV_MISSION_UNSUPPORTED));
    // QGroundControl's frame: lat/lon × 1e7, altitude relative to home, up.
    // 3 m north at 3 m depth, then 3 m north and 3 m east at 4 m depth.
    let (dlat, dlon) = (269, 601);
    v.send_as(250, 190, &[count(2)]);
    expect(&mut v, &request(0));
    v.send_as(
        250,
        190,
        &[item(
            0,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            dlat,
            0,
            -3.0,
        )],
    );
    expect(&mut v, &request(1));
    v.send_as(
        250,
        190,
        &[item(
            1,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            dlat,
            dlon,
            -4.0,
        )],
    );
    expect(&mut v, &ack(MavMissionResult::MAV_MISSION_ACCEPTED));
    let path = fly(&mut v, 3000);
    let (code, out) = finish(child, Duration::from_secs(30));
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("2/2 waypoints"), "{out}");
    let w0 = small_offset_ned(63.44, dlat, 0);
    let w1 = small_offset_ned(63.44, dlat, dlon);
    assert!(
        (w0[0] - 3.0).abs() < 0.05 && w1[1] > 2.9 && w1[1] < 3.1,
        "{w0:?} {w1:?}"
    );
    // The waypoints the band steered for: within 1 cm of the reference.
    let mut targets: Vec<[f64; 3]> = Vec::new();
    for l in cycle_log(&dir) {
        if let Some(t) = l["nav"]["target_waypoint"].as_array() {
            let t = [0, 1, 2].map(|i| t[i].as_f64().unwrap());
            if targets.last() != Some(&t) {
                targets.push(t);
            }
        }
    }
    assert_eq!(targets.len(), 2, "{targets:?}");
    for (got, (w, depth)) in targets.iter().zip([(w0, 3.0), (w1, 4.0)]) {
        let err = ((got[0] - w[0]).powi(2) + (got[1] - w[1]).powi(2)).sqrt();
        assert!(err <= 0.01, "{got:?} vs {w:?}: {err} m");
        assert_eq!(got[2], depth);
    }
    assert!(closest(&path, [w1[0], w1[1], 4.0]).1 <= 1.0);
}
