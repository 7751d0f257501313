//! `seaband run|test --band paper|default` (issue 10 §3): the flag replaces every world's band
//! and nothing else, and the band as printed reaches the paper's outcome in field case 6.2.2
//! (Eq. 35–36: below O1, above O2), which `discretization = "paper"` relaxed to convergence
//! in every update did not (it went around O2).

use std::path::{Path, PathBuf};
use std::process::Command;

/// This checkout's root (not `seaband_tests::workspace()`, which a shared target directory
/// may have compiled for another checkout).
fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_owned()
}

fn world(name: &str) -> PathBuf {
    repo().join("worlds").join(format!("{name}.toml"))
}

fn run_json(name: &str, band: &str) -> serde_json::Value {
    let bin = seaband_tests::binary("seaband-sim", "seaband");
    let out = Command::new(bin)
        .args(["run", "--json", "--rerun", "off", "--band", band])
        .arg(world(name))
        .output()
        .expect("seaband runs");
    assert!(
        out.status.code().is_some_and(|c| c == 0 || c == 1),
        "{name} --band {band}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON metrics")
}

fn expectation<'a>(m: &'a serde_json::Value, starts: &str) -> &'a serde_json::Value {
    m["metrics"]["expectations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["expectation"].as_str().unwrap().starts_with(starts))
        .unwrap_or_else(|| panic!("no expectation `{starts}`"))
}

#[test]
fn printed_band_passes_below_o1_and_above_o2() {
    let printed = run_json("field-virtual-obstacles", "paper");
    for e in ["passes below `O1`", "passes above `O2`", "no collision"] {
        let x = expectation(&printed, e);
        assert_eq!(x["passed"], true, "--band paper: {x}");
    }
    let ours = run_json("field-virtual-obstacles", "default");
    assert_eq!(ours["metrics"]["passed"], true, "--band default failed");
    // Two different bands: the runs differ.
    assert_ne!(
        printed["metrics"]["mission_time_s"], ours["metrics"]["mission_time_s"],
        "--band had no effect"
    );
}

#[test]
fn band_flag_is_checked_and_reported_by_test() {
    let bin = seaband_tests::binary("seaband-sim", "seaband");
    let bad = Command::new(&bin)
        .args(["run", "--band", "printed"])
        .arg(world("field-waypoints"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2), "an unknown band is bad input");
    let dir = std::env::temp_dir().join(format!("seaband-band-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(world("field-waypoints"))
        .unwrap()
        .replace(
            "\"../vehicles/",
            &format!("\"{}/vehicles/", repo().display()),
        );
    std::fs::write(dir.join("field-waypoints.toml"), text).unwrap();
    let out = Command::new(&bin)
        .args(["test", "--band", "paper"])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("band: paper"), "{stdout}");
    assert!(
        stdout.contains("field-waypoints") && stdout.contains("pass"),
        "{stdout}"
    );
    assert_eq!(out.status.code(), Some(0), "{stdout}");
}
