//! GSTA (Eq. 27–30, Sec. 5.1.1 gains) on the Argus Mini model of App. A,
//! integrated directly with the App. A thruster allocation, saturation and
//! rate limit. Acceptance of issue 4: surge step 0 → 0.25 m/s settles within
//! 2 % with < 10 % overshoot; a 90° heading step settles within 2°; the
//! vehicle holds with the current and waves of Sec. 5.1.1.

mod common;

use common::{ClosedLoop, Environment, Plant, step_metrics};
use nalgebra::Vector4;
use seaband_autopilot::{Controller, GstaParams, wrap_angle};
use seaband_vehicles::builtin;

fn surge_loop(rate_limit: Option<f64>) -> ClosedLoop {
    let model = builtin::argus_mini();
    let mut plant = Plant::new(model.clone(), 2.0, Environment::default());
    if rate_limit.is_some() {
        plant.set_rate_limit(rate_limit);
    }
    let c = Controller::gsta(GstaParams::simulation(), &model).unwrap();
    ClosedLoop::new(plant, c, 1.0 / 30.0)
}

#[test]
fn surge_step_settles_within_2_percent_without_overshoot() {
    let mut cl = surge_loop(None);
    let log = cl.run(40.0, |t| {
        Vector4::new(if t >= 1.0 { 0.25 } else { 0.0 }, 0.0, 0.0, 0.0)
    });
    let ts: Vec<f64> = log.iter().map(|s| s.t).collect();
    let us: Vec<f64> = log.iter().map(|s| s.nu[0]).collect();
    let m = step_metrics(&ts, &us, 1.0, 0.0, 0.25, 0.02 * 0.25, 5.0);
    println!("surge step, rate limit 176.25 N/s: {m:?}");
    assert!(m.overshoot_pct < 10.0, "{m:?}");
    assert!(m.settling_time < 15.0, "{m:?}");
    assert!(m.steady_error < 0.02 * 0.25, "{m:?}");
    // The other axes stay near zero.
    let max_v = log
        .iter()
        .map(|s| s.nu[1].abs().max(s.nu[2].abs()))
        .fold(0.0, f64::max);
    assert!(max_v < 0.01, "cross-coupling {max_v}");
}

#[test]
fn surge_step_with_literal_rate_limit_is_slow_but_settles() {
    // App. A's 1.5 read literally as N/s: ~17 s just to ramp the ~26 N per
    // thruster needed at 0.25 m/s.
    let mut cl = surge_loop(Some(1.5));
    let log = cl.run(80.0, |t| {
        Vector4::new(if t >= 1.0 { 0.25 } else { 0.0 }, 0.0, 0.0, 0.0)
    });
    let ts: Vec<f64> = log.iter().map(|s| s.t).collect();
    let us: Vec<f64> = log.iter().map(|s| s.nu[0]).collect();
    let m = step_metrics(&ts, &us, 1.0, 0.0, 0.25, 0.02 * 0.25, 5.0);
    println!("surge step, rate limit 1.5 N/s: {m:?}");
    assert!(m.overshoot_pct < 10.0, "{m:?}");
    assert!(
        m.rise_time > 8.0,
        "the literal rate limit must slow the rise: {m:?}"
    );
    assert!(m.settling_time < 40.0, "{m:?}");
}

#[test]
fn heading_step_of_90_degrees_settles_within_2_degrees() {
    let model = builtin::argus_mini();
    let plant = Plant::new(model.clone(), 2.0, Environment::default());
    let c = Controller::gsta(GstaParams::simulation(), &model).unwrap();
    let mut cl = ClosedLoop::new(plant, c, 1.0 / 30.0);
    let target = 90f64.to_radians();
    let log = cl.run(40.0, |t| {
        Vector4::new(0.0, 0.0, 0.0, if t >= 1.0 { target } else { 0.0 })
    });
    let ts: Vec<f64> = log.iter().map(|s| s.t).collect();
    let ps: Vec<f64> = log.iter().map(|s| s.eta[3].to_degrees()).collect();
    let m = step_metrics(&ts, &ps, 1.0, 0.0, 90.0, 2.0, 5.0);
    println!("heading step 90°: {m:?}");
    assert!(m.overshoot_pct < 10.0, "{m:?}");
    assert!(m.settling_time < 25.0, "{m:?}");
    assert!(m.steady_error < 2.0, "{m:?}");
}

#[test]
fn heading_step_across_north_turns_the_short_way() {
    let model = builtin::argus_mini();
    let mut plant = Plant::new(model.clone(), 2.0, Environment::default());
    plant.eta[3] = 350f64.to_radians();
    let c = Controller::gsta(GstaParams::simulation(), &model).unwrap();
    let mut cl = ClosedLoop::new(plant, c, 1.0 / 30.0);
    let log = cl.run(30.0, |_| Vector4::new(0.0, 0.0, 0.0, 10f64.to_radians()));
    let min_r = log.iter().map(|s| s.nu[3]).fold(f64::INFINITY, f64::min);
    assert!(min_r > -0.01, "turned the long way (r = {min_r})");
    let last = log.last().unwrap();
    assert!(wrap_angle(last.eta[3] - 10f64.to_radians()).abs() < 2f64.to_radians());
}

#[test]
fn holds_speed_and_heading_in_waves_and_current_of_section_5_1_1() {
    let model = builtin::argus_mini();
    let plant = Plant::new(model.clone(), 2.0, Environment::section_5_1_1(7));
    let c = Controller::gsta(GstaParams::simulation(), &model).unwrap();
    let mut cl = ClosedLoop::new(plant, c, 1.0 / 30.0);
    let psi_d = 45f64.to_radians();
    let log = cl.run(120.0, |_| Vector4::new(0.25, 0.0, 0.0, psi_d));
    let tail: Vec<_> = log.iter().filter(|s| s.t >= 40.0).collect();
    let n = tail.len() as f64;
    let mean = |f: &dyn Fn(&common::Sample) -> f64| tail.iter().map(|s| f(s)).sum::<f64>() / n;
    let mean_u = mean(&|s| s.nu[0] - 0.25);
    let mean_v = mean(&|s| s.nu[1]);
    let mean_w = mean(&|s| s.nu[2]);
    let max_psi = tail
        .iter()
        .map(|s| wrap_angle(s.eta[3] - psi_d).abs().to_degrees())
        .fold(0.0, f64::max);
    println!(
        "hold: mean err u {mean_u:.4} v {mean_v:.4} w {mean_w:.4} m/s; max |ψ err| {max_psi:.3}°"
    );
    // The waves make the vehicle oscillate with the water (Morison inertia
    // force ≈ M ν̇_w); the current's mean force must be rejected.
    assert!(mean_u.abs() < 0.01 && mean_v.abs() < 0.01 && mean_w.abs() < 0.01);
    assert!(max_psi < 2.0, "heading error {max_psi}°");
}

#[test]
fn delayed_acceleration_feedback_destabilises_yaw_but_the_implicit_solve_does_not() {
    // The module docs claim: feeding σ with the plant's acceleration from the
    // previous step (a one-step delay) closes a loop of gain K1 β / M = 1.65
    // in yaw for the Argus, which oscillates; the implicit solve does not.
    let model = builtin::argus_mini();
    let target = 30f64.to_radians();
    let sign_changes = |source| {
        let plant = Plant::new(model.clone(), 2.0, Environment::default());
        let params = GstaParams {
            acceleration: source,
            ..GstaParams::simulation()
        };
        let c = Controller::gsta(params, &model).unwrap();
        let mut cl = ClosedLoop::new(plant, c, 1.0 / 30.0);
        let log = cl.run(30.0, |_| Vector4::new(0.0, 0.0, 0.0, target));
        let flips = log
            .windows(2)
            .filter(|w| w[0].tau[3] * w[1].tau[3] < 0.0 && w[1].tau[3].abs() > 1.0)
            .count();
        let final_err = wrap_angle(log.last().unwrap().eta[3] - target)
            .abs()
            .to_degrees();
        (flips, final_err)
    };
    let (flips_delayed, err_delayed) =
        sign_changes(seaband_autopilot::AccelerationSource::Feedback);
    let (flips_implicit, err_implicit) = sign_changes(seaband_autopilot::AccelerationSource::Model);
    println!(
        "yaw torque sign flips > 1 N·m: delayed {flips_delayed} (final err {err_delayed:.2}°), \
         implicit {flips_implicit} (final err {err_implicit:.2}°)"
    );
    assert!(
        flips_delayed > 50,
        "expected chattering/oscillation, got {flips_delayed} flips"
    );
    assert!(flips_implicit < 5 && err_implicit < 2.0);
}

#[test]
fn raw_surge_step_without_reference_model_and_sway_heave_steps() {
    let model = builtin::argus_mini();
    let mut cl = surge_loop(None);
    cl.vref = None;
    let log = cl.run(30.0, |t| {
        Vector4::new(if t >= 1.0 { 0.25 } else { 0.0 }, 0.0, 0.0, 0.0)
    });
    let ts: Vec<f64> = log.iter().map(|s| s.t).collect();
    let us: Vec<f64> = log.iter().map(|s| s.nu[0]).collect();
    let m = step_metrics(&ts, &us, 1.0, 0.0, 0.25, 0.005, 5.0);
    println!("raw surge step: {m:?}");
    assert!(m.overshoot_pct < 10.0 && m.settling_time < 10.0, "{m:?}");
    for axis in [1usize, 2] {
        let plant = Plant::new(model.clone(), 2.0, Environment::default());
        let c = Controller::gsta(GstaParams::simulation(), &model).unwrap();
        let mut cl = ClosedLoop::new(plant, c, 1.0 / 30.0);
        let log = cl.run(30.0, |t| {
            let mut sp = Vector4::zeros();
            sp[axis] = if t >= 1.0 { 0.2 } else { 0.0 };
            sp
        });
        let ts: Vec<f64> = log.iter().map(|s| s.t).collect();
        let ys: Vec<f64> = log.iter().map(|s| s.nu[axis]).collect();
        let m = step_metrics(&ts, &ys, 1.0, 0.0, 0.2, 0.004, 5.0);
        println!("axis {axis} step: {m:?}");
        assert!(
            m.overshoot_pct < 10.0 && m.settling_time < 15.0,
            "axis {axis}: {m:?}"
        );
    }
}

/// Issue 10 §1.7: the controller gets a nominal model, not the plant. With
/// the GSTA's model wrong by `ModelPerturbation::typical()` (added mass
/// +20 %, linear damping −15 %, quadratic +10 %, buoyancy +0.5 N) the true
/// Argus still tracks: the disturbance estimate `d̂` absorbs the model
/// error. The figures of both runs are printed (`--nocapture`).
#[test]
fn a_wrong_nominal_model_still_tracks_in_waves_and_current() {
    let plant_model = builtin::argus_mini();
    let nominal = seaband_autopilot::ModelPerturbation::typical()
        .apply(&plant_model)
        .unwrap();
    assert_ne!(nominal, plant_model);
    let psi_d = 45f64.to_radians();
    let mut results = Vec::new();
    for (name, ctrl_model) in [
        ("true model", &plant_model),
        ("nominal (typical error)", &nominal),
    ] {
        let plant = Plant::new(plant_model.clone(), 2.0, Environment::section_5_1_1(7));
        let c = Controller::gsta(GstaParams::simulation(), ctrl_model).unwrap();
        let mut cl = ClosedLoop::new(plant, c, 1.0 / 30.0);
        let log = cl.run(120.0, |t| {
            Vector4::new(if t >= 1.0 { 0.25 } else { 0.0 }, 0.0, 0.0, psi_d)
        });
        let tail: Vec<_> = log.iter().filter(|s| s.t >= 40.0).collect();
        let n = tail.len() as f64;
        let mean_u = tail.iter().map(|s| s.nu[0] - 0.25).sum::<f64>() / n;
        let rms_u = (tail.iter().map(|s| (s.nu[0] - 0.25).powi(2)).sum::<f64>() / n).sqrt();
        let max_psi = tail
            .iter()
            .map(|s| wrap_angle(s.eta[3] - psi_d).abs().to_degrees())
            .fold(0.0, f64::max);
        println!(
            "GSTA with the {name}: mean u error {mean_u:.4} m/s, RMS {rms_u:.4} m/s, \
             max |ψ error| {max_psi:.3}°"
        );
        results.push((mean_u, rms_u, max_psi));
    }
    let (mean_u, rms_u, max_psi) = results[1];
    assert!(mean_u.abs() < 0.01, "{mean_u}");
    assert!(max_psi < 2.0, "{max_psi}");
    // Tracking is not much worse than with the true model.
    assert!(
        rms_u < 1.5 * results[0].1 + 0.005,
        "{rms_u} vs {}",
        results[0].1
    );
}
