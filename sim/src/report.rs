//! How a run is reported: the human summary, the JSON document and the CSV
//! time series.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::build::{BuiltWorld, ControllerChoice, EstimatorChoice};
use crate::gnc::{RunOutput, SeriesRow};
use crate::metrics::{RunMetrics, Timing};
use crate::scenario::LoadedWorld;

#[derive(Serialize)]
struct JsonReport<'a> {
    metrics: &'a RunMetrics,
    #[serde(skip_serializing_if = "Option::is_none")]
    timing: Option<&'a Timing>,
}

/// The run as a JSON document. Without `timing` it is a deterministic function of the
/// world and the seed (byte-identical across runs).
pub fn json(out: &RunOutput, timing: bool) -> Result<String, serde_json::Error> {
    serde_json::to_string_pretty(&JsonReport {
        metrics: &out.metrics,
        timing: timing.then_some(&out.timing),
    })
}

/// Writes the time series as CSV with a header row.
pub fn write_csv(path: &Path, rows: &[SeriesRow]) -> std::io::Result<()> {
    let mut s = String::from(
        "t_s,x,y,z,psi,u,v,w,r,u_d,v_d,w_d,psi_d,x_hat,y_hat,z_hat,clearance_m,bubbles\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.t_s,
            r.x,
            r.y,
            r.z,
            r.psi,
            r.u,
            r.v,
            r.w,
            r.r,
            r.u_d,
            r.v_d,
            r.w_d,
            r.psi_d,
            r.x_hat,
            r.y_hat,
            r.z_hat,
            r.clearance_m,
            r.bubbles
        );
    }
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(path, s)
}

fn fmt_m(x: f64) -> String {
    if x >= f64::MAX / 2.0 {
        "—".into()
    } else {
        format!("{x:.2} m")
    }
}

/// One line per waypoint: where it is, and when it was reached or why not.
fn write_waypoints(s: &mut String, m: &crate::metrics::RunMetrics) {
    for w in &m.waypoints {
        let _ = writeln!(
            s,
            "    #{:<2} [{:6.2}, {:6.2}, {:5.2}]  {}",
            w.index + 1,
            w.position[0],
            w.position[1],
            w.position[2],
            match (w.reached_at_s, w.popped_at_s) {
                (Some(t), _) => format!("reached at {t:7.1} s"),
                (None, Some(p)) => format!(
                    "not reached: popped on the estimate at {p:.1} s, truth {} away (closest {} before the next pop)",
                    fmt_m(w.true_distance_at_pop_m.unwrap_or(f64::MAX)),
                    fmt_m(w.closest_as_target_m)
                ),
                (None, None) => format!("not reached (closest {})", fmt_m(w.closest_m)),
            }
        );
    }
}

/// The human summary of a run.
pub fn summary(world: &LoadedWorld, built: &BuiltWorld, out: &RunOutput) -> String {
    let m = &out.metrics;
    let t = &out.timing;
    let mut s = String::new();
    let _ = writeln!(s, "seaband run {} (seed {})", m.world, m.seed);
    let description = world.file.world.description.trim();
    if !description.is_empty() {
        let _ = writeln!(s, "  {description}");
    }
    let controller = match &built.controller {
        ControllerChoice::Gsta(_) => "GSTA",
        ControllerChoice::PiSlidingMode(_) => "PI + sliding mode",
        ControllerChoice::OpenLoop(_) => "open loop (τ schedule)",
        ControllerChoice::OpenLoopThrusters(_) => "open loop (thruster schedule)",
    };
    let estimator = match &built.estimator {
        EstimatorChoice::Truth => "truth",
        EstimatorChoice::Ekf { .. } => "EKF",
    };
    let _ = writeln!(
        s,
        "  vehicle      {} ({} thrusters); controller {controller}; navigation {estimator}; planner {}",
        built.vehicle.name,
        built.vehicle.thrusters.len(),
        if built.planner_enabled { "on" } else { "off" }
    );
    let reached = m
        .waypoints
        .iter()
        .filter(|w| w.reached_at_s.is_some())
        .count();
    let _ = writeln!(
        s,
        "  mission      {reached}/{} waypoints{}; path {:.1} m; simulated {:.1} s",
        m.waypoints.len(),
        match m.mission_time_s {
            Some(t) => format!(" done at {t:.1} s"),
            None => String::new(),
        },
        m.path_length_m,
        m.duration_s
    );
    write_waypoints(&mut s, m);
    let _ = writeln!(
        s,
        "  clearance    (vehicle centre to surface; d_safe = {:.2} m)",
        built.band.d_safe
    );
    for c in &m.clearances {
        let _ = writeln!(
            s,
            "    {:<12} min {:>9} at {:7.1} s",
            c.target,
            fmt_m(c.min_m),
            c.at_s
        );
    }
    if let Some(line) = m.dynamic.summary_line() {
        let _ = writeln!(s, "  {line}");
    }
    if m.collisions.is_empty() {
        let _ = writeln!(s, "  collisions   none");
    } else {
        let _ = writeln!(s, "  collisions   {}", m.collisions.len());
        for c in m.collisions.iter().take(5) {
            let _ = writeln!(s, "    with `{}` at {:.2} s", c.other, c.time_s);
        }
    }
    if m.estimation.samples > 0 {
        let e = &m.estimation;
        let _ = writeln!(
            s,
            "  navigation   horizontal error mean {:.2} m, RMS {:.2} m, max {:.2} m; depth error mean {:.2} m",
            e.mean_horizontal_m, e.rms_horizontal_m, e.max_horizontal_m, e.mean_depth_m
        );
    }
    if m.tracking.samples > 0 {
        let k = &m.tracking;
        let _ = writeln!(
            s,
            "  tracking     RMS u {:.3}, v {:.3}, w {:.3} m/s, ψ {:.2}° (controller model error {:.0} %)",
            k.u_rms_m_s,
            k.v_rms_m_s,
            k.w_rms_m_s,
            k.psi_rms_deg,
            100.0 * built.controller_model_error
        );
    }
    let p = &m.planner;
    let _ = writeln!(
        s,
        "  planner      {} updates (ok {}, degraded {}, blocked {}), up to {} bubbles; {:.1} µs median, {:.1} µs max",
        p.updates,
        p.ok,
        p.degraded,
        p.blocked,
        p.max_bubbles,
        t.planner_median_us,
        t.planner_max_us
    );
    if p.stuck + p.reseeds + p.held > 0 {
        let _ = writeln!(
            s,
            "               fallback: stuck at {} updates, {} reseed(s) along a global path, held at {}",
            p.stuck, p.reseeds, p.held
        );
    }
    let _ = writeln!(
        s,
        "  speed        {:.3} s wall, {:.0}× real time",
        t.wall_time_s, t.real_time_factor
    );
    let _ = writeln!(s, "  expectations");
    for e in &m.expectations {
        let _ = writeln!(
            s,
            "    {} {} — {}",
            match (e.passed, &e.known_failure) {
                (true, None) => "pass",
                (true, Some(_)) => "xfail",
                (false, None) => "FAIL",
                (false, Some(_)) => "XPASS",
            },
            e.expectation,
            e.measured
        );
        if let Some(why) = &e.known_failure {
            let note = if e.held {
                "known to fail, but it held: update the world and its docs"
            } else {
                "known failure"
            };
            let _ = writeln!(s, "          {note}: {why}");
        }
    }
    s
}
