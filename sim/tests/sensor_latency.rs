//! Issue 10 §1.10: a late sensor sample is fused at the time it was taken, and the
//! truth it describes is sampled at the physics rate.

use std::path::Path;

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, run};
use seaband_sim::scenario::load_world;

/// Mean horizontal estimation error (m) over a run's GNC steps, with the USBL
/// fixes `latency_s` late.
fn mean_horizontal_error(latency_s: f64) -> f64 {
    // Field case 6.2.2 (worlds/README.md): two virtual obstacles, EKF on USBL/DVL.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/field-virtual-obstacles.toml");
    let w = load_world(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut built = build(&w).unwrap();
    built.sensors.usbl.latency_s = latency_s;
    let options = RunOptions {
        collect_series: true,
        ..RunOptions::default()
    };
    let out = run(&built, &options).unwrap();
    let s = &out.series;
    assert!(s.len() > 1000, "{} steps", s.len());
    s.iter()
        .map(|r| (r.x_hat - r.x).hypot(r.y_hat - r.y))
        .sum::<f64>()
        / s.len() as f64
}

/// The test: 6.2.2 with USBL fixes 1 s late estimates the horizontal
/// position within 1.2× as well as with fixes on time (same seed). Measured:
/// 1.000× (fused as if current, before the fix: 1.043×, which also passed).
#[test]
fn field_6_2_2_with_a_one_second_usbl_latency_estimates_as_well() {
    let on_time = mean_horizontal_error(0.0);
    let late = mean_horizontal_error(1.0);
    eprintln!(
        "mean horizontal error: on time {on_time:.4} m, 1 s late {late:.4} m, ratio {:.3}",
        late / on_time
    );
    assert!(
        late <= 1.2 * on_time,
        "USBL 1 s late: mean horizontal error {late:.3} m vs {on_time:.3} m on time (ratio {:.2})",
        late / on_time
    );
}

/// The regression test: at 0.25 m/s a 1 s latency moves a fix by 0.25 m, which the
/// paper's pessimistic USBL variance (3 m²) nearly hides — fused as if current the
/// ratio was 1.04, inside the 1.2×. A 5 s latency (the sensors accept up
/// to 10 s) is 1.25 m of track: fused as if current it was 1.38× the on-time
/// error; fused at its time, as on time.
#[test]
fn field_6_2_2_with_a_five_second_usbl_latency_estimates_as_well() {
    let on_time = mean_horizontal_error(0.0);
    let late = mean_horizontal_error(5.0);
    eprintln!(
        "mean horizontal error: on time {on_time:.4} m, 5 s late {late:.4} m, ratio {:.3}",
        late / on_time
    );
    assert!(
        late <= 1.2 * on_time,
        "USBL 5 s late: mean horizontal error {late:.3} m vs {on_time:.3} m on time (ratio {:.2})",
        late / on_time
    );
}
