//! MAVLink 2 signing against an independent implementation: pymavlink plays a
//! signed ArduSub (`tests/pymavlink_vehicle.py`). Both directions are checked:
//! the driver verifies pymavlink's signatures (it accepts the signed state and
//! tracks), pymavlink verifies the driver's (every frame it sends), and the
//! driver refuses unsigned, badly signed, replayed and stale-stream frames.
//!
//! Needs `python3` with `pymavlink`: the test installs pymavlink with pip if it
//! is missing (`.ci/run` installs it up front). Without `python3` at all the
//! tests are skipped with a message.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;

fn python() -> Option<&'static str> {
    let ok = |cmd: &str| {
        Command::new(cmd)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    let py = ["python3", "python"].into_iter().find(|p| ok(p))?;
    let has = |py: &str| {
        Command::new(py)
            .args(["-c", "import pymavlink.dialects.v20.ardupilotmega"])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if !has(py) {
        let status = Command::new(py)
            .args(["-m", "pip", "install", "--quiet", "pymavlink"])
            .status()
            .expect("cannot run pip");
        assert!(
            status.success() && has(py),
            "pymavlink is not installed and `{py} -m pip install pymavlink` failed"
        );
    }
    Some(py)
}

struct Outcome {
    script: serde_json::Value,
    driver_out: String,
    log: Vec<serde_json::Value>,
}

/// Runs the pymavlink vehicle and the driver against each other.
fn run(name: &str, key_args: &[&str], key_file: &str, key_format: &str) -> Option<Outcome> {
    let Some(py) = python() else {
        eprintln!("SKIPPED: python3 not found; the pymavlink signing test needs it");
        return None;
    };
    let dir = temp_dir(name);
    std::fs::write(dir.join("vehicle.key"), key_file).unwrap();
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/pymavlink_vehicle.py");
    let out_json = dir.join("pymavlink.json");
    let mut vehicle = Command::new(py)
        .arg(&script)
        .args(key_args)
        .args(["--duration", "4.0", "--attack-at", "1.5", "--attacks", "5"])
        .arg("--out")
        .arg(&out_json)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut port = String::new();
    BufReader::new(vehicle.stdout.take().unwrap())
        .read_line(&mut port)
        .unwrap();
    let port: u16 = port.trim().parse().expect("the script prints its port");
    let addr = format!("127.0.0.1:{port}").parse().unwrap();
    let cfg = config(
        addr,
        "[[8.0, 22.0, 3.0]]",
        &format!(
            "[link.signing]\nkey_file = \"vehicle.key\"\nkey_format = \"{key_format}\"\nlink_id = 7\n"
        ),
    );
    let driver = spawn_driver(&dir, &cfg, 4.5);
    let status = vehicle.wait().unwrap();
    assert!(status.success(), "the pymavlink vehicle failed");
    let (_, driver_out) = finish(driver, Duration::from_secs(15));
    let script = serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    Some(Outcome {
        script,
        driver_out,
        log: cycle_log(&dir),
    })
}

fn check(o: &Outcome) {
    let s = &o.script;
    let out = &o.driver_out;
    let n = |k: &str| s[k].as_u64().unwrap();
    // Driver → pymavlink: everything the driver sent is signed and verifies.
    assert!(n("driver_frames") >= 20, "{s} {out}");
    assert_eq!(n("driver_unsigned"), 0, "{s}");
    assert_eq!(n("driver_rejected"), 0, "{s}");
    assert_eq!(n("badsig"), 0, "{s}");
    assert_eq!(n("goodsig"), n("driver_frames"), "{s}");
    assert_eq!(s["link_ids"], serde_json::json!([7]), "{s}");
    assert_eq!(s["timestamps_increasing"], true, "{s}");
    assert!(n("heartbeats") >= 3, "{s}");
    // pymavlink → driver: the signed state was accepted, so the driver tracked.
    assert!(n("moving_setpoints") >= 10, "{s} {out}");
    assert!(out.contains("vehicle ENGAGED GUIDED armed"), "{out}");
    // Refused, each of the 5 attacks: unsigned, bad signature, replay, stale stream.
    assert_eq!(n("attacks_sent"), 5);
    for what in ["unsigned", "bad signature", "replayed", "stale stream"] {
        assert_eq!(summary_count(out, what), 5, "{what}: {out}");
    }
    // None of the spoofed positions (x = 100 m) reached the driver's state.
    assert!(!o.log.is_empty());
    for l in &o.log {
        assert!(l["position"][0].as_f64().unwrap() < 50.0, "{l}");
    }
    // The stale stream's heartbeat (STABILIZE, disarmed) never took control away.
    assert!(!o.log.iter().any(|l| l["vehicle"]["phase"] == "overridden"));
}

#[test]
fn hex_key_both_directions_and_refusals() {
    let key = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
    if let Some(o) = run(
        "signing-hex",
        &["--key-hex", key],
        &format!("{key}\n"),
        "hex",
    ) {
        check(&o);
    }
}

#[test]
fn passphrase_key_is_mavproxys_convention() {
    // pymavlink computes SHA-256 of the passphrase itself (MAVProxy's `signing setup`).
    if let Some(o) = run(
        "signing-passphrase",
        &["--passphrase", "seaband under the ice"],
        "seaband under the ice\n",
        "passphrase",
    ) {
        check(&o);
    }
}

#[test]
fn a_driver_with_another_key_accepts_nothing_and_commands_nothing() {
    let key = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
    let other = "fedcba9876543210fedcba9876543210fedcba9876543210fedcba9876543210";
    let Some(o) = run("signing-wrong-key", &["--key-hex", key], other, "hex") else {
        return;
    };
    let s = &o.script;
    assert_eq!(s["setpoints"], 0, "{s}");
    assert_eq!(s["goodsig"], 0, "{s}");
    assert!(s["badsig"].as_u64().unwrap() >= 3, "{s}");
    assert_eq!(
        summary_count(&o.driver_out, "accepted"),
        0,
        "{}",
        o.driver_out
    );
    assert!(
        summary_count(&o.driver_out, "bad signature") >= 20,
        "{}",
        o.driver_out
    );
    assert!(
        o.driver_out.contains("vehicle WAIT_LINK no heartbeat"),
        "{}",
        o.driver_out
    );
}
