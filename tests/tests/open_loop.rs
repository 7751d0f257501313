//! Open-loop worlds (identification and step tests): a thruster-force schedule drives the
//! Rapier vehicle, and its steady surge speed is the thrust/drag balance of App. A.

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, run};
use seaband_sim::scenario::parse_world;

const WORLD: &str = r#"
[world]
duration_s = 60
[vehicle]
urdf = "argus_mini"
start = [0.0, 0.0, 10.0]
[planner]
enabled = false
[controller]
kind = "open-loop"
thruster_schedule = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 20.0, 20.0, 20.0, 20.0, 0.0, 0.0]]
[mission]
waypoints = [[1000.0, 0.0, 10.0]]
"#;

#[test]
fn thruster_schedule_reaches_the_drag_balance() {
    let path = seaband_tests::workspace().join("worlds/open-loop.toml");
    let world = parse_world(WORLD, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    let opts = RunOptions {
        collect_series: true,
        ..Default::default()
    };
    let out = run(&built, &opts).unwrap();
    let last = out.series.last().unwrap();
    // X = 4 · 20 N · cos 35° (App. A, B row 1); 250 u + 350 u² = X.
    let x = 4.0 * 20.0 * 35f64.to_radians().cos();
    let u = (-250.0 + (250.0f64.powi(2) + 4.0 * 350.0 * x).sqrt()) / 700.0;
    let speed = (last.u * last.u + last.v * last.v).sqrt();
    assert!(
        (speed - u).abs() / u < 0.01,
        "steady speed {speed} m/s, drag balance {u} m/s"
    );
    // The vertical thrusters are off: the Argus sinks slowly (B − W = −0.91 N).
    assert!(last.w > 0.0 && last.w < 0.01, "heave {}", last.w);
}

/// Depths (m) of the sloped floor's nodes along the slope, 5 m apart: shallowing from 25 m to
/// 6 m, unevenly, so that a floor read with the wrong node order or orientation shows.
const SLOPE: [f64; 9] = [25.0, 24.0, 22.5, 20.0, 17.0, 13.5, 10.5, 8.0, 6.0];
const SLOPE_CELL_M: f64 = 5.0;

/// Distance along the slope (m) where the file's grid (linear between nodes) puts `depth`.
fn along_slope_at_depth(depth: f64) -> f64 {
    for k in 0..SLOPE.len() - 1 {
        let (a, b) = (SLOPE[k], SLOPE[k + 1]);
        if (b..=a).contains(&depth) {
            return SLOPE_CELL_M * (k as f64 + (a - depth) / (a - b));
        }
    }
    panic!("depth {depth} m is not on the slope");
}

/// Issue 10 acceptance: "The floor in a grid world is where its file says, for Rapier and the
/// planner alike." An open-loop surge at 10 m depth into a grid floor shallowing from 25 m to
/// 6 m (once along x, heading north; once along y, heading east, so that a transposed grid
/// shows) hits it where the file's grid puts the hull's bottom, and the planner's seafloor
/// there is the depth Rapier's floor was touched at.
#[test]
fn a_sloped_grid_floor_is_hit_where_the_file_puts_it() {
    let row = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|d| format!("{d:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    for along_x in [true, false] {
        // The grid is 9 nodes along the slope and 3 across it (a non-square grid: rows along
        // x in the file). Along x: row i holds x = 5 i, its 3 columns y = −10, 0, 10.
        let (origin, cell, depths, heading, waypoint) = if along_x {
            let rows: Vec<String> = SLOPE.iter().map(|d| row(&[*d; 3])).collect();
            (
                "[0.0, -10.0]",
                "[5.0, 10.0]",
                rows.join(", "),
                0.0,
                "[1000.0, 0.0, 10.0]",
            )
        } else {
            let rows: Vec<String> = (0..3).map(|_| row(&SLOPE)).collect();
            (
                "[-10.0, 0.0]",
                "[10.0, 5.0]",
                rows.join(", "),
                90.0,
                "[0.0, 1000.0, 10.0]",
            )
        };
        let start = if along_x {
            "[2.0, 0.0, 10.0]"
        } else {
            "[0.0, 2.0, 10.0]"
        };
        // App. A's yaw lever arms: b1 + b2 = 0.404 sin 35°, b3 + b4 = −0.390 sin 35°, so the aft
        // pair pushes 0.404/0.390 times the forward pair's 50 N for no yaw moment (equal
        // forces turn the Argus by 0.4 N·m). The vertical pair cancels B − W = −0.91 N.
        let aft = 50.0 * 0.404 / 0.390;
        let text = format!(
            r#"
[world]
duration_s = 150
[vehicle]
urdf = "argus_mini"
start = {start}
heading_deg = {heading}
[planner]
enabled = false
[controller]
kind = "open-loop"
thruster_schedule = [[0.0, 50.0, 50.0, {aft}, {aft}, -0.455, -0.455]]
[mission]
waypoints = [{waypoint}]
[environment.seafloor]
origin = {origin}
cell_m = {cell}
depths_m = [{depths}]
"#
        );
        let path = seaband_tests::workspace().join("worlds/sloped-grid-floor.toml");
        let world = parse_world(&text, &path).unwrap_or_else(|e| panic!("{e}"));
        let built = build(&world).unwrap();
        let opts = RunOptions {
            collect_series: true,
            ..Default::default()
        };
        let out = run(&built, &opts).unwrap();
        let hit = out
            .metrics
            .collisions
            .iter()
            .find(|c| c.other == "seafloor")
            .unwrap_or_else(|| panic!("along_x {along_x}: no contact with the floor"));
        // The vehicle's state at the contact (series at the GNC rate, interpolated).
        let k = out
            .series
            .iter()
            .position(|r| r.t_s >= hit.time_s)
            .expect("a row after the contact");
        let (a, b) = (&out.series[k.max(1) - 1], &out.series[k.max(1)]);
        let s = ((hit.time_s - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
        let lerp = |p: f64, q: f64| p + s * (q - p);
        let (x, y, z) = (lerp(a.x, b.x), lerp(a.y, b.y), lerp(a.z, b.z));
        // The Argus hull is a 0.9 × 0.65 × 0.5 m box: its bow's bottom edge, 0.45 m ahead and
        // 0.25 m below the centre, touches first (roll and pitch are locked).
        let (along, across) = if along_x { (x, y) } else { (y, x) };
        let bottom = z + 0.25;
        let bow = along + 0.45;
        let expected = along_slope_at_depth(bottom);
        println!(
            "along_x {along_x}: contact at t = {:.2} s, centre ({x:.3}, {y:.3}, {z:.3}), bow {bow:.3} m \
             along the slope; the file puts the hull bottom's depth {bottom:.3} m at {expected:.3} m",
            hit.time_s
        );
        // Nearly straight (the floor does not change across the slope anyway).
        assert!(across.abs() < 0.5, "went straight: {across}");
        assert!(
            (bow - expected).abs() < 0.1,
            "along_x {along_x}: bow at {bow:.3} m, the file puts depth {bottom:.3} m at {expected:.3} m"
        );
        // At 10 m depth and heading along the slope, as intended.
        assert!((z - 10.0).abs() < 0.05, "depth {z}");
        // The planner's floor under the bow is the depth Rapier's floor was touched at.
        let (bx, by) = if along_x {
            (x + 0.45, y)
        } else {
            (x, y + 0.45)
        };
        let z_max = built
            .seafloor
            .z_max(bx, by)
            .expect("the planner has the floor");
        println!("along_x {along_x}: planner floor under the bow {z_max:.3} m");
        assert!(
            (z_max - bottom).abs() < 0.05,
            "along_x {along_x}: planner floor {z_max:.3} m, Rapier's touched at {bottom:.3} m"
        );
        // And the planner's floor is the file's everywhere along the track.
        for i in 0..=80 {
            let d = 0.5 * i as f64;
            let (px, py) = if along_x { (d, 3.0) } else { (-3.0, d) };
            let z = built.seafloor.z_max(px, py).unwrap();
            let k = ((d / SLOPE_CELL_M) as usize).min(SLOPE.len() - 2);
            let t = d / SLOPE_CELL_M - k as f64;
            let file = SLOPE[k] + t * (SLOPE[k + 1] - SLOPE[k]);
            assert!(
                (z - file).abs() < 1e-9,
                "({px}, {py}): planner {z}, file {file}"
            );
        }
    }
}
