//! Issue 12 §3: the moving-obstacle worlds `head-on`, `overtaking` and `surface-crossing`
//! run with the paper's band (`[planner] obstacle_motion = "static"`: obstacles where they
//! are now, Sec. 3) beside the velocity-aware band the worlds use by default. The worlds'
//! own expectations (checked by `worlds.rs`) state the velocity-aware outcome; these tests
//! state, measured, what the paper's band does in the same world with the same seed.
//!
//! `sim-dynamic-obstacles` with the static band is `worlds.rs`'s
//! `paper_band_does_worse_in_the_dynamic_obstacle_world`.

use seaband_sim::build::build;
use seaband_sim::gnc::RunOptions;
use seaband_sim::metrics::RunMetrics;

/// Runs `worlds/<name>.toml` with `[planner] obstacle_motion` set to `motion`.
fn run(name: &str, motion: &str) -> RunMetrics {
    let path = seaband_tests::workspace().join(format!("worlds/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[planner]\n"), "{name} has no [planner]");
    let text = text.replacen(
        "[planner]\n",
        &format!("[planner]\nobstacle_motion = \"{motion}\"\n"),
        1,
    );
    let world = seaband_sim::scenario::parse_world(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    seaband_sim::gnc::run(&built, &RunOptions::default())
        .unwrap()
        .metrics
}

/// Least centre-to-surface clearance to `target` (m).
fn clearance(m: &RunMetrics, target: &str) -> f64 {
    m.clearance(target)
        .unwrap_or_else(|| panic!("no clearance to {target}"))
        .min_m
}

/// d_safe at the vehicle centre from the real surface: the Argus's corner radius (the
/// planner's growth, Eq. 4) plus the simulation preset's d_safe = 0.3 m.
const D_SAFE_FROM_SURFACE_M: f64 = 0.61 + 0.3;

/// Head-on at 0.4 m/s: the paper's band keeps less clearance than the velocity-aware band
/// and breaks d_safe (measured 0.518 m against 1.356 m, seed 1; neither touches).
#[test]
fn head_on_the_paper_band_comes_closer() {
    let s = run("head-on", "static");
    let p = run("head-on", "predict");
    let (cs, cp) = (clearance(&s, "ball"), clearance(&p, "ball"));
    println!(
        "head-on: static {cs:.3} m, {} contacts; predict {cp:.3} m, {} contacts",
        s.collisions.len(),
        p.collisions.len()
    );
    assert!(
        p.collisions.is_empty(),
        "the predicting band touched the ball"
    );
    assert!(
        cs < D_SAFE_FROM_SURFACE_M,
        "the paper's band kept d_safe ({cs:.3} m)"
    );
    assert!(cs < cp, "static {cs:.3} m, predict {cp:.3} m");
}

/// Overtaking a ball at 0.2 m/s: neither band overtakes (the world's `time_limit` is a
/// known failure); the paper's band too rides alongside and arrives after 200 s.
#[test]
fn overtaking_neither_band_overtakes() {
    let s = run("overtaking", "static");
    let t = s
        .mission_time_s
        .expect("the paper's band reaches the waypoint");
    println!(
        "overtaking: static done at {t:.1} s, clearance {:.3} m",
        clearance(&s, "ball")
    );
    assert!(s.collisions.is_empty());
    assert!(t > 200.0, "the paper's band overtook: done at {t:.1} s");
}

/// A vessel crossing above the ascent at U_max: the paper's band dips inside d_safe under
/// the keel (measured 0.618 m, seed 1), the velocity-aware band keeps it (1.253 m).
#[test]
fn surface_crossing_the_paper_band_breaks_d_safe() {
    let s = run("surface-crossing", "static");
    let p = run("surface-crossing", "predict");
    let (cs, cp) = (clearance(&s, "vessel"), clearance(&p, "vessel"));
    println!("surface-crossing: static {cs:.3} m, predict {cp:.3} m");
    assert!(
        cs < D_SAFE_FROM_SURFACE_M,
        "the paper's band kept d_safe ({cs:.3} m)"
    );
    assert!(
        cp >= D_SAFE_FROM_SURFACE_M,
        "the predicting band broke d_safe ({cp:.3} m)"
    );
}

/// Issue 12 §2: in `field-intercepting-vehicle` (Sec. 6.2.3) the planner sees the
/// BlueROV2 through the USBL tracker. With its constant-velocity filter the planner gets
/// the position predicted from the last fix instead of the fix held (the zero-order hold
/// of the paper): the static band keeps 0.946 m from it, against 0.679 m with the hold
/// (measured, seed 1). The velocity-aware band (the default for a tracked obstacle) gets
/// the filter's velocity and its standard deviation, and sweeps the ROV grown by σ_v t:
/// 3.089 m, no contact (1.357 m without σ; before bubbles near a moving solid kept more of
/// their repulsion it collided with the ROV hovering at [0, 12.5] from 35 s to 110 s).
/// Both are asserted so that a change shows here.
#[test]
fn the_tracker_filter_in_the_intercepting_vehicle_world() {
    let s = run("field-intercepting-vehicle", "static");
    let p = run("field-intercepting-vehicle", "predict");
    let (cs, cp) = (clearance(&s, "bluerov2"), clearance(&p, "bluerov2"));
    println!(
        "field-intercepting-vehicle: static {cs:.3} m, {} contacts; predict {cp:.3} m, {} contacts",
        s.collisions.len(),
        p.collisions.len()
    );
    assert!(s.collisions.is_empty());
    assert!(
        cs > 0.8,
        "static band with the filter: {cs:.3} m (0.679 m with the hold)"
    );
    assert!(
        p.collisions.is_empty(),
        "the predicting band collides with the tracked ROV again ({cp:.3} m)"
    );
    assert!(cp > cs, "predict {cp:.3} m, static {cs:.3} m");
    // The tracker's σ_v reaches the band: without it the predicting band kept 1.357 m.
    assert!(
        cp > 2.0,
        "predict {cp:.3} m: the velocity uncertainty is not used"
    );
}
