//! Stream requests (`driver/src/streams.rs`) against the real binary: the
//! driver asks for `LOCAL_POSITION_NED` and `ATTITUDE` at its loop rate with
//! `MAV_CMD_SET_MESSAGE_INTERVAL`, one at a time, and falls back to
//! `REQUEST_DATA_STREAM` when the vehicle refuses or does not answer.

// REQUEST_DATA_STREAM and the *_INT global frames are superseded in MAVLink but still in use.
#![allow(deprecated)]

mod common;

use std::time::Duration;

use common::*;
use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage, MavResult};

/// The stream requests received: `I(id, µs)` or `D(group, Hz)`.
fn requests(v: &FakeVehicle) -> Vec<String> {
    v.commands
        .iter()
        .filter_map(|m| match m {
            MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => {
                assert_eq!((c.target_system, c.target_component), (1, 1));
                Some(format!("I({}, {})", c.param1, c.param2))
            }
            MavMessage::REQUEST_DATA_STREAM(r) => {
                assert_eq!(r.start_stop, 1);
                Some(format!(
                    "D({}, {})",
                    r.req_stream_id as u8, r.req_message_rate
                ))
            }
            _ => None,
        })
        .collect()
}

fn run(v: &mut FakeVehicle, name: &str, extra: &str, seconds: f64) -> String {
    let dir = temp_dir(name);
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", extra)
        .replace("[link]", "[link]\ncommand_retry_s = 0.3");
    let child = spawn_driver(&dir, &cfg, seconds);
    v.wait_for_driver(Duration::from_secs(20));
    run_vehicle(v, Duration::from_secs_f64(seconds - 0.5), true, true);
    finish(child, Duration::from_secs(15)).1
}

#[test]
fn accepted_intervals_at_the_loop_rate() {
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let out = run(&mut v, "streams-ok", "[loop]\nrate_hz = 5.0\n", 2.0);
    assert_eq!(requests(&v), ["I(32, 200000)", "I(30, 200000)"], "{out}");
    assert!(
        out.contains("stream ATTITUDE every 200000 µs: ACCEPTED"),
        "{out}"
    );
}

#[test]
fn refused_or_unanswered_intervals_fall_back_to_data_streams() {
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    v.on_interval = Answer::Refuse(MavResult::MAV_RESULT_UNSUPPORTED);
    let out = run(&mut v, "streams-unsupported", "", 2.0);
    // POSITION = 6, EXTRA1 = 10, at the loop's 10 Hz.
    assert_eq!(
        requests(&v),
        ["I(32, 100000)", "D(6, 10)", "I(30, 100000)", "D(10, 10)"],
        "{out}"
    );
    // No answer at all: three attempts each (command_attempts), 0.3 s apart,
    // one message at a time.
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    v.on_interval = Answer::Ignore;
    let out = run(&mut v, "streams-silent", "", 3.5);
    assert_eq!(
        requests(&v),
        [
            "I(32, 100000)",
            "I(32, 100000)",
            "I(32, 100000)",
            "D(6, 10)",
            "I(30, 100000)",
            "I(30, 100000)",
            "I(30, 100000)",
            "D(10, 10)"
        ],
        "{out}"
    );
    assert!(
        out.contains("stream LOCAL_POSITION_NED: SET_MESSAGE_INTERVAL unanswered"),
        "{out}"
    );
}

#[test]
fn streams_are_requested_again_after_a_lost_link() {
    let dir = temp_dir("streams-relink");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let cfg = config(
        v.addr(),
        "[[8.0, 22.0, 3.0]]",
        "[failsafe]\nlink_timeout_s = 0.5\n",
    );
    let child = spawn_driver(&dir, &cfg, 4.0);
    v.wait_for_driver(Duration::from_secs(20));
    run_vehicle(&mut v, Duration::from_millis(1000), true, true);
    assert_eq!(requests(&v).len(), 2);
    // Silent for a second (the link is lost), then back.
    run_vehicle(&mut v, Duration::from_millis(1000), false, false);
    run_vehicle(&mut v, Duration::from_millis(1000), true, true);
    let (_, out) = finish(child, Duration::from_secs(15));
    assert_eq!(
        requests(&v),
        [
            "I(32, 100000)",
            "I(30, 100000)",
            "I(32, 100000)",
            "I(30, 100000)"
        ],
        "{out}"
    );
    // And with request_streams = false, none at all.
    let dir = temp_dir("streams-off");
    let mut v = FakeVehicle::new([8.0, 13.0, 3.0], 0.0);
    let cfg = config(v.addr(), "[[8.0, 22.0, 3.0]]", "")
        .replace("[link]", "[link]\nrequest_streams = false");
    let child = spawn_driver(&dir, &cfg, 1.5);
    v.wait_for_driver(Duration::from_secs(20));
    run_vehicle(&mut v, Duration::from_millis(1000), true, true);
    finish(child, Duration::from_secs(15));
    assert!(requests(&v).is_empty());
}
