//! `seaband sweep` on the real simulator: a sweep split into two shards merges into the
//! very bytes of the unsharded run (Parquet and CSV); bad specs are refused with located
//! errors before anything runs; a case can be listed and its world printed for replay.
//!
//! Runs `sweeps/ci-smoke.toml` (8 cases of field case 6.2.2) through the binary that
//! `cargo test --workspace` builds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_owned()
}

/// `seaband` as `cargo test --workspace` built it (see `seaband_tests::binary`).
fn seaband() -> PathBuf {
    seaband_tests::seaband()
}

fn sweep(args: &[&str]) -> Output {
    Command::new(seaband())
        .current_dir(repo())
        .arg("sweep")
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> String {
    let out = sweep(args);
    assert!(
        out.status.success(),
        "seaband sweep {args:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seaband-sweep-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn two_shards_merge_into_the_bytes_of_one_run() {
    let d = tmp("split");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (whole, split) = (d.join("whole"), d.join("split"));
    ok(&[
        "sweeps/ci-smoke.toml",
        "--shard",
        "0/1",
        "--out",
        &s(&whole),
        "-q",
        "-j",
        "2",
    ]);
    ok(&[
        "sweeps/ci-smoke.toml",
        "--shard",
        "1/2",
        "--out",
        &s(&split),
        "-q",
        "-j",
        "1",
    ]);
    ok(&[
        "sweeps/ci-smoke.toml",
        "--shard",
        "0/2",
        "--out",
        &s(&split),
        "-q",
        "-j",
        "2",
    ]);
    for ext in ["parquet", "csv"] {
        let a = d.join(format!("whole.{ext}"));
        let b = d.join(format!("split.{ext}"));
        ok(&["merge", &s(&whole), "-o", &s(&a)]);
        let msg = ok(&["merge", &s(&split), "-o", &s(&b)]);
        assert!(
            msg.contains("merged 2 shard file(s): 8 of 8 cases"),
            "{msg}"
        );
        let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert!(x.len() > 100);
        assert_eq!(x, y, "{ext}: 0/2 + 1/2 differs from 0/1");
    }
    // The table holds real runs: the world's own setting (0 and 0.25 m/s) passes in
    // still water.
    let csv = std::fs::read_to_string(d.join("whole.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 8);
    assert!(rows.iter().all(|r| r[col("status")] == "ok"));
    let still: Vec<&Vec<&str>> = rows
        .iter()
        .filter(|r| r[col("current_speed_m_s")] == "0")
        .collect();
    assert_eq!(still.len(), 4);
    // Waypoints are judged on the true position (issue 10 §1.2): with the USBL's noise some
    // seeds pop a waypoint on the estimate while the truth is just outside the acceptance
    // radius, so not every seed passes; still water must pass at least once, and a row
    // that fails names what failed.
    assert!(still.iter().any(|r| r[col("passed")] == "true"), "{csv}");
    assert!(
        rows.iter()
            .all(|r| (r[col("passed")] == "true") == r[col("failed_expectations")].is_empty()),
        "{csv}"
    );
    // Seeds differ between the two seed numbers of a setting.
    assert_ne!(rows[0][col("seed")], rows[1][col("seed")]);
    // A second run of a shard does nothing and keeps the file.
    let before = std::fs::read(whole.join("shard-0-of-1.json")).unwrap();
    let again = ok(&[
        "sweeps/ci-smoke.toml",
        "--shard",
        "0/1",
        "--out",
        &s(&whole),
        "-q",
    ]);
    assert!(again.contains("already complete"), "{again}");
    assert_eq!(
        std::fs::read(whole.join("shard-0-of-1.json")).unwrap(),
        before
    );
    // Half the shards: the merge names the missing cases and fails.
    let half = d.join("half");
    ok(&[
        "sweeps/ci-smoke.toml",
        "--shard",
        "1/2",
        "--out",
        &s(&half),
        "-q",
    ]);
    let out = sweep(&["merge", &s(&half), "-o", &s(&d.join("half.csv"))]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("4 of 8 cases are missing: 0, 2, 4, 6"),
        "{err}"
    );
}

#[test]
fn a_bad_axis_is_refused_at_its_line_before_anything_runs() {
    let d = tmp("bad");
    let spec = d.join("bad.toml");
    let world = repo().join("worlds/field-virtual-obstacles.toml");
    std::fs::write(
        &spec,
        format!(
            "[sweep]\nworlds = [{:?}]\n\n[[axis]]\npath = \"planner.k_exy\"\nvalues = [1.0, 2.0]\n",
            world.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = sweep(&[
        spec.to_str().unwrap(),
        "--out",
        d.join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:5:8: `axis[0].path`"), "{err}");
    assert!(err.contains("has no `planner.k_exy`"), "{err}");
    assert!(err.contains("k_exy"), "{err}");
    assert!(!d.join("o").join("shard-0-of-1.json").exists());
}

#[test]
fn cases_are_listed_and_replayable() {
    let n = ok(&["list", "sweeps/ci-smoke.toml", "--count"]);
    assert_eq!(n.trim(), "8");
    let list = ok(&["list", "sweeps/ci-smoke.toml"]);
    let line = list.lines().find(|l| l.starts_with("5\t")).unwrap();
    let fields: Vec<&str> = line.split('\t').collect();
    let (seed, id) = (fields[1], fields[2]);
    assert_eq!(
        id,
        "field-virtual-obstacles/current_speed_m_s=0.25/current_dir_deg=0/s1"
    );
    let world = ok(&["replay", "sweeps/ci-smoke.toml", id, "--print-world"]);
    assert!(world.contains(&format!("seed = {seed}")), "{world}");
    assert!(world.contains("speed_m_s = 0.25"), "{world}");
    let out = sweep(&[
        "replay",
        "sweeps/ci-smoke.toml",
        id,
        "--hash",
        "000000000000",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("changed since the sweep ran"));
}
