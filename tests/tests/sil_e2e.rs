//! Software in the loop, end to end: `seaband run WORLD --mavlink …` and
//! `seaband-driver` as two processes on 127.0.0.1 (issue 7).
//!
//! The simulator binds `udpin:127.0.0.1:PORT` and stands in for the ArduSub
//! vehicle; the driver sends to it (`udpout:`), runs the band and the guidance
//! on the published state and answers each state with a velocity + yaw setpoint
//! (lock-step, `loop.cycle_on_state`). The simulator's own expectations for the
//! world (every waypoint reached, below O1, above O2, clearances) must hold, as
//! when the GNC runs inside the simulator.
//!
//! Both binaries are built (if needed) by `cargo build` from this test, with the
//! simulator's `rerun` feature off.

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_owned()
}

/// `seaband` and `seaband-driver` as `cargo test --workspace` built them (with the default
/// features: building them here with others would overwrite `target/<profile>/seaband`
/// with a binary that lacks Rerun, the README's main job's recording).
fn binaries() -> (PathBuf, PathBuf) {
    (
        seaband_tests::seaband(),
        seaband_tests::binary("seaband-driver", "seaband-driver"),
    )
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seaband-sil-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The driver config for `worlds/field-virtual-obstacles.toml`: the same
/// waypoints (Eq. 35), acceptance radius and Table 2 presets, the world's
/// obstacles as virtual obstacles (Sec. 6.2.2).
fn driver_config(port: u16, link_extra: &str, extra: &str) -> String {
    let r = repo();
    format!(
        r#"
[vehicle]
urdf = "{urdf}"

[planner]
preset = "field"

[mission]
waypoints = [[8.0, 15.0, 3.0], [8.0, 22.0, 3.0], [2.0, 20.0, 3.0], [4.0, 12.0, 3.0]]
acceptance_radius_m = 1.0
exit_when_done = true

[link]
address = "udpout:127.0.0.1:{port}"
# The simulator's SIL vehicle accepts its GCS as 255/190 (sim/src/sil.rs, SilConfig).
system_id = 255
component_id = 190
{link_extra}

[obstacles]
world = "{world}"

[loop]
rate_hz = 10.0
cycle_on_state = true

[log]
cycle_log = "cycles.jsonl"
status_period_s = 0
{extra}
"#,
        urdf = r.join("vehicles/argus_mini.urdf").display(),
        world = r.join("worlds/field-virtual-obstacles.toml").display(),
    )
}

fn spawn(cmd: &mut Command) -> Child {
    cmd.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits up to `timeout` for `child`, killing it after that.
fn wait(mut child: Child, timeout: Duration) -> (Output, bool) {
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return (child.wait_with_output().unwrap(), false);
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            return (child.wait_with_output().unwrap(), true);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn the_driver_steers_the_simulated_vehicle_through_field_case_6_2_2() {
    let (sim_bin, driver_bin) = binaries();
    let dir = temp_dir("field");
    let port = free_udp_port();
    let cfg = dir.join("driver.toml");
    std::fs::write(&cfg, driver_config(port, "", "")).unwrap();

    let start = Instant::now();
    let sim = spawn(
        Command::new(sim_bin)
            .current_dir(&dir)
            .arg("run")
            .arg(repo().join("worlds/field-virtual-obstacles.toml"))
            .arg("--mavlink")
            .arg(format!("udpin:127.0.0.1:{port}"))
            .args(["--rerun", "off", "--quiet"]),
    );
    let driver = spawn(
        Command::new(driver_bin)
            .arg("run")
            .arg(&cfg)
            .args(["--max-time-s", "50"]),
    );
    // Generous hang guards (wall time), not speed checks: a loaded 2-core CI runner is slow.
    let (sim_out, sim_killed) = wait(sim, Duration::from_secs(600));
    let (drv_out, _) = wait(driver, Duration::from_secs(60));
    let wall = start.elapsed();
    let sim_text = text(&sim_out);
    let drv_text = text(&drv_out);
    println!("--- simulator ---\n{sim_text}\n--- driver ---\n{drv_text}\nwall {wall:?}");
    assert!(!sim_killed, "the simulator did not finish in time");
    // The simulator's own expectations: all waypoints, below O1, above O2,
    // clearances >= 0.6 m, no collision, within the time limit.
    assert!(sim_out.status.success(), "the world's expectations failed");
    for expectation in [
        "pass all waypoints reached",
        "pass passes below `O1`",
        "pass passes above `O2`",
        "pass no collision",
    ] {
        assert!(sim_text.contains(expectation), "missing `{expectation}`");
    }
    // The driver completed its mission (exit code 0) and nothing was dropped.
    assert_eq!(drv_out.status.code(), Some(0));
    assert!(drv_text.contains("MissionComplete: 4/4 waypoints"));
    assert!(drv_text.contains(" 0 malformed, 0 unknown system/component, 0 wrong address"));
}

#[test]
fn the_driver_holds_within_two_cycles_when_the_simulator_stops_publishing_state() {
    let (sim_bin, driver_bin) = binaries();
    let dir = temp_dir("stale");
    let port = free_udp_port();
    let cfg = dir.join("driver.toml");
    // Stale after one cycle (0.1 s) without a fix.
    std::fs::write(
        &cfg,
        driver_config(port, "", "[failsafe]\nstate_timeout_s = 0.1\n"),
    )
    .unwrap();
    let sim = spawn(
        Command::new(sim_bin)
            .current_dir(&dir)
            .arg("run")
            .arg(repo().join("worlds/field-virtual-obstacles.toml"))
            .arg("--mavlink")
            .arg(format!("udpin:127.0.0.1:{port}"))
            .args([
                "--mavlink-stop-state-after",
                "30",
                "--rerun",
                "off",
                "--quiet",
            ]),
    );
    let driver = spawn(
        Command::new(driver_bin)
            .arg("run")
            .arg(&cfg)
            .args(["--max-time-s", "8"]),
    );
    let (drv_out, _) = wait(driver, Duration::from_secs(120));
    let (_sim_out, _) = wait(sim, Duration::from_secs(120));
    let drv_text = text(&drv_out);
    let log: Vec<serde_json::Value> = std::fs::read_to_string(dir.join("cycles.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // The last cycle run on a fresh state (the lock-step answers it at once: age ~0).
    let last_fresh = log
        .iter()
        .rposition(|l| l["fix_age_s"].as_f64().is_some_and(|a| a < 0.01))
        .expect("no fresh cycle");
    let after = &log[last_fresh + 1..];
    assert!(after.len() >= 10, "the driver kept cycling: {drv_text}");
    let first_hold = after
        .iter()
        .position(|l| l["action"]["reason"] == "stale_state")
        .expect("never held");
    assert!(
        first_hold <= 1,
        "held only at cycle {} after the last state",
        first_hold + 1
    );
    // From then on: zero velocity (stale state), or no motion at all once the
    // simulator has finished and its heartbeats stop (link lost).
    for l in &after[first_hold..] {
        let holding = l["action"]["reason"] == "stale_state";
        let silent = l["action"]["action"] == "silent";
        assert!(holding || silent, "{l}");
        let c = &l["command"];
        assert_eq!([&c[0], &c[1], &c[2]].map(|v| v.as_f64().unwrap()), [0.0; 3]);
    }
    assert!(drv_text.contains("stale-state holds"), "{drv_text}");
}

/// The lab trials' way (Sec. 5.2.1): forces from a topside controller as
/// `MANUAL_CONTROL`. The driver switches the simulated ArduSub to MANUAL, runs
/// the GSTA (Eq. 27-30) on the published state and sends sticks; the SIL maps
/// them back to forces with the same full scale.
#[test]
fn manual_control_forces_from_the_driver_steer_the_simulated_vehicle() {
    let (sim_bin, driver_bin) = binaries();
    let dir = temp_dir("manual");
    let port = free_udp_port();
    let cfg = dir.join("driver.toml");
    // The SIL's default full scale (sim/src/sil.rs, SilConfig).
    let link = "command = \"manual_control\"\nmanual_control_full_scale = [332.0, 332.0, 235.0, 80.0]\nset_mode = \"manual\"";
    std::fs::write(&cfg, driver_config(port, link, "")).unwrap();
    let sim = spawn(
        Command::new(sim_bin)
            .current_dir(&dir)
            .arg("run")
            .arg(repo().join("worlds/field-virtual-obstacles.toml"))
            .arg("--mavlink")
            .arg(format!("udpin:127.0.0.1:{port}"))
            .args(["--rerun", "off", "--quiet"]),
    );
    let driver = spawn(
        Command::new(driver_bin)
            .arg("run")
            .arg(&cfg)
            .args(["--max-time-s", "50"]),
    );
    let (sim_out, sim_killed) = wait(sim, Duration::from_secs(600));
    let (drv_out, _) = wait(driver, Duration::from_secs(60));
    let sim_text = text(&sim_out);
    let drv_text = text(&drv_out);
    println!("--- simulator ---\n{sim_text}\n--- driver ---\n{drv_text}");
    assert!(!sim_killed);
    assert!(sim_out.status.success(), "the world's expectations failed");
    assert_eq!(drv_out.status.code(), Some(0));
    assert!(drv_text.contains("MissionComplete: 4/4 waypoints"));
}

/// The position columns `t_s, x, y, z` of a `seaband run --csv` time series (one row per
/// GNC step, true position).
fn trajectory(path: &Path) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, x, y, z) = (col("t_s"), col("x"), col("y"), col("z"));
    lines
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            [f[t], f[x], f[y], f[z]]
        })
        .collect()
}

/// Issue 11: the same code flies in SIL. 6.2.2 (EKF on USBL + DVL, currents, waves) run
/// twice with the same world and seed: once with the simulator's own pilot, once with
/// `seaband-driver` flying the same `seaband_gnc::Pilot` topside in `MANUAL_CONTROL`
/// (the lab trials' way: the GSTA runs in the driver, forces go down the link) against
/// the SIL vehicle, which publishes the same navigation estimate the internal pilot
/// flies on. The SIL vehicle starts in MANUAL, so the driver engages at the first
/// state and both runs command from t = 0, step for step (lock-step).
///
/// **1 mm does not hold at every step, and cannot over this protocol**: the two loops
/// differ only by what MAVLink carries. `MANUAL_CONTROL` sticks are integers in
/// ±1000 (0.33 N of the 332 N full scale per count) and `LOCAL_POSITION_NED` /
/// `ATTITUDE` are `f32` (about 1e-6 m at 20 m). Each step's rounding is a force error
/// of up to 0.17 N, which the two closed loops then carry apart. The lock-step runs are
/// bit-identical run to run (`two_sil_runs_with_the_same_seed_fly_the_same_trajectory_to_the_bit`),
/// so these are single deterministic figures. Measured (`cargo test -p seaband-tests --test
/// sil_e2e -- --nocapture the_same_pilot`): 0.40 mm after 1 s, 22.1 mm by 60 s (the largest
/// near t = 10 s, while the vehicle speeds up; 17.4 mm from 20 to 60 s), 2.7 cm by 150 s,
/// 0.36 m at the end; the bounds below pin that at about 1.3× the measurement. (Until the
/// driver's first force step took the loop period as its `dt`, it took the wall-clock gap
/// since its last cycle before the first state, and the runs were not bit-identical:
/// 1.1–1.3 mm after 1 s, 13.6–14.2 mm by 60 s, 3.2 cm by 150 s, 0.37 m at the end, the 60 s
/// figure of those runs below the deterministic one. Before the pilot popped on half the
/// acceptance radius, `seaband_gnc::ESTIMATE_POP_FRACTION`, the driver with the band's k_ext
/// at 3.9 instead of 4 differed by 16.3 mm by 60 s, beyond the bound of then. Now that
/// variant differs by 0.40 mm, 22.1 mm, 2.6 cm and 0.35 m, no further from the internal run
/// than k_ext 4 at any point, so this test does not tell a 2.5 % gain change apart: the
/// rounding dominates. The repeat test below does, to the bit, between two SIL runs.)
/// apart.) tests/tests/pilot_equivalence.rs pins the pilot itself to the bit.
#[test]
fn the_same_pilot_flies_6_2_2_in_sil_as_in_the_simulator() {
    let (sim_bin, driver_bin) = binaries();
    let dir = temp_dir("same-pilot");
    let world = repo().join("worlds/field-virtual-obstacles.toml");

    let internal = Command::new(&sim_bin)
        .current_dir(&dir)
        .arg("run")
        .arg(&world)
        .args(["--rerun", "off", "--quiet", "--csv", "internal.csv"])
        .output()
        .unwrap();
    assert!(internal.status.success(), "{}", text(&internal));

    let port = free_udp_port();
    let cfg = dir.join("driver.toml");
    let link = "command = \"manual_control\"\nmanual_control_full_scale = [332.0, 332.0, 235.0, 80.0]\nset_mode = \"manual\"";
    std::fs::write(&cfg, driver_config(port, link, "")).unwrap();
    let (mut sim_cmd, mut driver_cmd) =
        sil_manual_commands(&sim_bin, &driver_bin, &dir, &world, &cfg, port);
    let sim = spawn(&mut sim_cmd);
    let driver = spawn(&mut driver_cmd);
    let (sim_out, sim_killed) = wait(sim, Duration::from_secs(600));
    let (drv_out, _) = wait(driver, Duration::from_secs(60));
    let drv_text = text(&drv_out);
    assert!(!sim_killed, "the simulator did not finish");
    assert!(sim_out.status.success(), "{}", text(&sim_out));
    assert!(
        drv_text.contains("MissionComplete: 4/4 waypoints"),
        "{drv_text}"
    );
    // Engaged at the first state: no cycle spent switching modes. (The simulator's
    // `mavlink` line counts one lock-step timeout after the driver has left at the
    // mission's end, while the world settles; one during the mission would show below
    // as a jump in the difference.)
    assert!(drv_text.contains("standby cycles 0"), "{drv_text}");
    let sim_text = text(&sim_out);
    println!("{sim_text}");

    let a = trajectory(&dir.join("internal.csv"));
    let b = trajectory(&dir.join("sil.csv"));
    assert!(
        a.len() > 3000 && b.len() > 3000,
        "{} / {} rows",
        a.len(),
        b.len()
    );
    let mut worst = [0.0f64; 4]; // up to 1 s, 60 s, 150 s, the end
    let limits = [1.0, 60.0, 150.0, f64::INFINITY];
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(ra[0], rb[0], "the two runs step on different clocks");
        let d =
            ((ra[1] - rb[1]).powi(2) + (ra[2] - rb[2]).powi(2) + (ra[3] - rb[3]).powi(2)).sqrt();
        for (w, lim) in worst.iter_mut().zip(limits) {
            if ra[0] <= lim {
                *w = w.max(d);
            }
        }
    }
    println!(
        "SIL vs simulator, largest position difference: {:.4} mm to 1 s, {:.2} mm to 60 s, \
         {:.1} mm to 150 s, {:.3} m to the end",
        worst[0] * 1e3,
        worst[1] * 1e3,
        worst[2] * 1e3,
        worst[3]
    );
    assert!(worst[0] <= 0.00053, "{worst:?}");
    // 1.3x the deterministic 22.1 mm (reached near t = 10 s); the former 19 mm was pinned
    // on the non-deterministic runs (13.6-14.2 mm), see the doc comment.
    assert!(worst[1] <= 0.029, "{worst:?}");
    assert!(worst[2] <= 0.036, "{worst:?}");
    assert!(worst[3] <= 0.47, "{worst:?}");
}

/// The simulator (MANUAL_CONTROL SIL on `port`, writing `sil.csv` in `dir`) and the
/// driver (`cfg`) commands of a lock-step SIL run of `world`.
fn sil_manual_commands(
    sim_bin: &Path,
    driver_bin: &Path,
    dir: &Path,
    world: &Path,
    cfg: &Path,
    port: u16,
) -> (Command, Command) {
    let mut sim = Command::new(sim_bin);
    sim.current_dir(dir)
        .arg("run")
        .arg(world)
        .arg("--mavlink")
        .arg(format!("udpin:127.0.0.1:{port}"))
        .args(["--mavlink-mode", "manual"])
        .args(["--rerun", "off", "--quiet", "--csv", "sil.csv"]);
    let mut driver = Command::new(driver_bin);
    driver.arg("run").arg(cfg).args(["--max-time-s", "600"]);
    (sim, driver)
}

/// One SIL run of 6.2.2 as in [`the_same_pilot_flies_6_2_2_in_sil_as_in_the_simulator`]
/// (the driver in `MANUAL_CONTROL`, the vehicle starting in MANUAL); returns the
/// simulator's time series. With `driver_first`, the driver starts `driver_first`
/// before the simulator, and `hogs` threads spin on the CPU meanwhile.
fn sil_manual_run(name: &str, driver_first: Option<Duration>, hogs: usize) -> String {
    let (sim_bin, driver_bin) = binaries();
    let dir = temp_dir(name);
    let world = repo().join("worlds/field-virtual-obstacles.toml");
    let port = free_udp_port();
    let cfg = dir.join("driver.toml");
    // Heartbeats at 3 Hz, off the 10 Hz cycle grid: the simulator, waiting for its peer,
    // publishes its first state on the driver's first heartbeat it hears, so the wall
    // time since the driver's last cycle differs with the start order (0 or 33-67 ms).
    let link = "command = \"manual_control\"\nmanual_control_full_scale = [332.0, 332.0, 235.0, 80.0]\nset_mode = \"manual\"\nheartbeat_hz = 3.0";
    std::fs::write(&cfg, driver_config(port, link, "")).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let spinners: Vec<_> = (0..hogs)
        .map(|_| {
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut x = 0u64;
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
                }
            })
        })
        .collect();
    let (mut sim_cmd, mut driver_cmd) =
        sil_manual_commands(&sim_bin, &driver_bin, &dir, &world, &cfg, port);
    let (sim, driver) = match driver_first {
        Some(lead) => {
            let driver = spawn(&mut driver_cmd);
            std::thread::sleep(lead);
            (spawn(&mut sim_cmd), driver)
        }
        None => {
            let sim = spawn(&mut sim_cmd);
            (sim, spawn(&mut driver_cmd))
        }
    };
    let (sim_out, sim_killed) = wait(sim, Duration::from_secs(600));
    let (drv_out, _) = wait(driver, Duration::from_secs(60));
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    for s in spinners {
        s.join().unwrap();
    }
    assert!(!sim_killed, "the simulator did not finish");
    assert!(sim_out.status.success(), "{}", text(&sim_out));
    let drv_text = text(&drv_out);
    assert!(
        drv_text.contains("MissionComplete: 4/4 waypoints"),
        "{drv_text}"
    );
    std::fs::read_to_string(dir.join("sil.csv")).unwrap()
}

/// Lock-step SIL is deterministic: the same world and seed give the same trajectory
/// to the bit, whoever starts first and however loaded the machine is. The driver's
/// controller steps on the simulator's clock (`time_boot_ms`), never on the wall
/// clock, and answers each state exactly once; the simulator waits for that answer.
/// (Before, the driver's first force step took the wall-clock gap since its last
/// cycle waiting for the vehicle as its `dt`, so the run depended on the start order
/// and the load: the trajectories parted at t = 0.2 s.)
#[test]
fn two_sil_runs_with_the_same_seed_fly_the_same_trajectory_to_the_bit() {
    let a = sil_manual_run("repeat-a", None, 0);
    let b = sil_manual_run("repeat-b", Some(Duration::from_millis(350)), 2);
    assert!(a.lines().count() > 3000, "{} rows", a.lines().count());
    if let Some((i, (la, lb))) = a
        .lines()
        .zip(b.lines())
        .enumerate()
        .find(|(_, (x, y))| x != y)
    {
        panic!("the runs part at row {i}:\n{la}\n{lb}");
    }
    assert_eq!(a.lines().count(), b.lines().count());
}
