//! Issue 10 §1.2: in EKF worlds the vehicle pops waypoints on its own estimate,
//! but "waypoint reached" and `all_waypoints_reached` judge the true position.

use std::path::Path;

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, run};
use seaband_sim::scenario::load_world;

fn world(name: &str) -> seaband_sim::scenario::LoadedWorld {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../worlds")
        .join(format!("{name}.toml"));
    load_world(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// `field-waypoints` with the USBL and the DVL switched off: the EKF dead-reckons
/// on its 10 % wrong model in the 0.1 m/s current and drifts by metres, so the
/// vehicle pops waypoints where it only believes it is. A waypoint counted as
/// reached must have had the true position within the acceptance radius by then
/// (checked on the truth of the time series, to 3 cm: the series is at the GNC
/// rate, the judgement at the physics rate).
#[test]
fn a_waypoint_counts_only_where_the_true_position_reached_it() {
    let w = world("field-waypoints");
    let mut built = build(&w).unwrap();
    built.sensors.usbl.enabled = false;
    built.sensors.dvl.enabled = false;
    let radius = built.acceptance_radius;
    let options = RunOptions {
        collect_series: true,
        ..RunOptions::default()
    };
    let out = run(&built, &options).unwrap();
    let m = &out.metrics;
    let drift = out
        .series
        .iter()
        .map(|r| (r.x_hat - r.x).hypot(r.y_hat - r.y))
        .fold(0.0, f64::max);
    assert!(
        drift > 2.0,
        "the dead-reckoned estimate drifts ({drift:.2} m)"
    );
    let mut missed = 0;
    for wp in &m.waypoints {
        let p = wp.position;
        let closest_by = |t_end: f64| {
            out.series
                .iter()
                .filter(|r| r.t_s <= t_end + 1e-9)
                .map(|r| {
                    ((r.x - p[0]).powi(2) + (r.y - p[1]).powi(2) + (r.z - p[2]).powi(2)).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        };
        match wp.reached_at_s {
            Some(t) => {
                let d = closest_by(t);
                assert!(
                    d <= radius + 0.03,
                    "waypoint #{} counted reached at {t:.1} s, but the true position was never \
                     closer than {d:.2} m (acceptance {radius} m)",
                    wp.index + 1
                );
            }
            None => missed += 1,
        }
    }
    let all = m
        .expectations
        .iter()
        .find(|e| e.expectation.starts_with("all waypoints reached"))
        .expect("the world expects every waypoint");
    assert_eq!(all.passed, missed == 0, "{all:?}");
    assert_eq!(m.mission_complete, missed == 0);
}

/// Both judgements are reported: what the vehicle popped on its estimate, what
/// the truth reached, and the estimation error at each pop. With the truth fed
/// back (a paper simulation world) the two agree.
#[test]
fn both_the_estimate_and_the_truth_are_reported() {
    let w = world("field-waypoints");
    let mut built = build(&w).unwrap();
    built.sensors.usbl.enabled = false;
    built.sensors.dvl.enabled = false;
    let out = run(&built, &RunOptions::default()).unwrap();
    let m = &out.metrics;
    assert!(m.waypoints_popped > 0);
    assert!(m.estimation.samples > 0);
    assert!(m.estimation.max_horizontal_m > 2.0, "{:?}", m.estimation);
    let reached = m
        .waypoints
        .iter()
        .filter(|w| w.reached_at_s.is_some())
        .count();
    assert!(
        reached < m.waypoints_popped,
        "with a drifting estimate some pops are not visits: {reached} reached, {} popped",
        m.waypoints_popped
    );
    for wp in m.waypoints.iter().filter(|w| w.popped_at_s.is_some()) {
        let d = wp.true_distance_at_pop_m.unwrap();
        let e = wp.estimate_error_at_pop_m.unwrap();
        // The estimate was within the radius when it popped: the truth is at most
        // the estimation error further.
        assert!(d <= built.acceptance_radius + e + 1e-9, "{wp:?}");
        if wp.reached_at_s.is_none() {
            assert!(wp.closest_as_target_m > built.acceptance_radius, "{wp:?}");
        }
    }

    let w = world("sim-dynamic-obstacles");
    let built = build(&w).unwrap();
    let out = run(&built, &RunOptions::default()).unwrap();
    let m = &out.metrics;
    assert_eq!(m.estimation.samples, 0, "truth fed back: no estimator");
    for wp in &m.waypoints {
        assert_eq!(
            wp.popped_at_s.is_some(),
            wp.reached_at_s.is_some(),
            "{wp:?}"
        );
        if let (Some(p), Some(r)) = (wp.popped_at_s, wp.reached_at_s) {
            assert!(r <= p + 1e-9 && p - r < built.gnc_dt + 1e-9, "{wp:?}");
            assert_eq!(wp.estimate_error_at_pop_m, Some(0.0));
        }
    }
}
