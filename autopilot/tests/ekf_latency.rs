//! Out-of-sequence measurements (issue 10 §1.10): a USBL fix that arrives
//! 1.0 s late is fused at the time it was taken (`Ekf::update_at`), and the
//! estimate is then as good as with no latency. Fusing it as if current (what
//! the EKF did before) is not.
//!
//! Truth: the Argus Mini of App. A, Eq. (1) integrated with RK4 at 100 Hz,
//! with a constant world-frame force (a current) that the filter's bias
//! states must learn, driven by a thrust profile held over each 0.1 s GNC
//! step that makes it move at about 0.4 m/s and turn. The filter runs at
//! 10 Hz with `τ̂ = τ` (its model is the truth's structural model, as in
//! `sim/tests/ekf_acceptance.rs`, so the comparison isolates the latency).
//! Sensors, seeded: USBL σ 0.5 m every 2.03 s (off the GNC ticks, so the
//! replay splits a prediction step), depth σ 0.02 m, compass σ 1°, gyro
//! σ 0.005 rad/s at 10 Hz, DVL σ 0.02 m/s at 5 Hz; all but the USBL without
//! latency. The noise is drawn in the same order in every run, so the runs
//! with the same seed differ only in when the USBL fixes are fused.
//!
//! `cargo test -p seaband-autopilot --test ekf_latency -- --nocapture` prints
//! the figures.

use nalgebra::Vector4;
use seaband_autopilot::{Ekf, EkfParams, EkfState, Measurements, Vector8, nonlinear_terms};
use seaband_vehicles::{VehicleModel, builtin};

/// xorshift64* with Box–Muller normals.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Fusion {
    /// The fix is fused at its own time as soon as it arrives.
    AtMeasurementTime,
    /// The fix is fused when it arrives, as if taken then (the old EKF).
    AsIfCurrent,
}

const USBL_SIGMA_M: f64 = 0.5;
const USBL_PERIOD_S: f64 = 2.03;

/// Filter tuning matched to the sensors: `R` = their variances, a small `Q`.
fn matched() -> EkfParams {
    let mut p = EkfParams::field();
    p.r_diag = Vector8::from_column_slice(&[
        USBL_SIGMA_M * USBL_SIGMA_M,
        USBL_SIGMA_M * USBL_SIGMA_M,
        0.02 * 0.02,
        1f64.to_radians().powi(2),
        0.02 * 0.02,
        0.02 * 0.02,
        0.02 * 0.02,
        0.005 * 0.005,
    ]);
    for i in 0..4 {
        p.q_diag[i] = 1e-4;
        p.q_diag[4 + i] = 1e-3;
        p.q_diag[8 + i] = 1e-2;
    }
    p.e_diag = nalgebra::SVector::<f64, 12>::repeat(1.0);
    p.initial_std = nalgebra::SVector::<f64, 12>::from_column_slice(&[
        0.5, 0.5, 0.05, 0.05, 0.05, 0.05, 0.05, 0.02, 10.0, 10.0, 10.0, 2.0,
    ]);
    p
}

/// `[η, ν]` derivative of the truth (Eq. 1–2) with the world-frame force `b`.
fn truth_rate(
    model: &VehicleModel,
    m_inv: &nalgebra::Matrix4<f64>,
    s: &[f64; 8],
    tau: &Vector4<f64>,
    b: &Vector4<f64>,
) -> [f64; 8] {
    let (sn, c) = s[3].sin_cos();
    let nu = Vector4::new(s[4], s[5], s[6], s[7]);
    let b_body = Vector4::new(c * b[0] + sn * b[1], -sn * b[0] + c * b[1], b[2], b[3]);
    let a = m_inv * (tau + b_body - nonlinear_terms(model, &nu));
    [
        c * nu[0] - sn * nu[1],
        sn * nu[0] + c * nu[1],
        nu[2],
        nu[3],
        a[0],
        a[1],
        a[2],
        a[3],
    ]
}

/// Mean horizontal error (m) over 60–600 s with the USBL `latency_s` late.
fn run(params: EkfParams, latency_s: f64, fusion: Fusion, seed: u64) -> f64 {
    let model = builtin::argus_mini();
    let m_inv = model.mass_matrix().try_inverse().unwrap();
    let b_world = Vector4::new(6.0, -4.0, 0.0, 0.0);
    let mut rng = Rng(seed);
    let mut s = [0.0, 0.0, 5.0, 0.3, 0.0, 0.0, 0.0, 0.0];
    let mut ekf = Ekf::new(&model, params).unwrap();
    ekf.reset_at(
        0.0,
        &EkfState {
            eta: Vector4::new(s[0] + 0.4, s[1] - 0.3, s[2], s[3]),
            nu: Vector4::zeros(),
            bias: Vector4::zeros(),
        },
    )
    .unwrap();
    let (dt, gnc_every, duration_s) = (0.01, 10, 600.0);
    let n = (duration_s / dt) as usize;
    let mut tau = Vector4::zeros();
    let mut next_usbl_s = USBL_PERIOD_S;
    // Fixes taken but not yet arrived: (taken at, value).
    let mut in_flight: Vec<(f64, [f64; 2])> = Vec::new();
    let (mut err_sum, mut err_n) = (0.0, 0usize);
    for k in 0..n {
        let t = k as f64 * dt;
        if k % gnc_every == 0 {
            if k > 0 {
                ekf.predict(dt * gnc_every as f64, &tau).unwrap();
            }
            // Sensors sampled at the tick, drawn in a fixed order.
            let mut m = Measurements {
                depth: Some(s[2] + 0.02 * rng.normal()),
                heading: Some(s[3] + 1f64.to_radians() * rng.normal()),
                gyro_r: Some(s[7] + 0.005 * rng.normal()),
                ..Default::default()
            };
            let dvl = [
                s[4] + 0.02 * rng.normal(),
                s[5] + 0.02 * rng.normal(),
                s[6] + 0.02 * rng.normal(),
            ];
            if (k / gnc_every) % 2 == 0 {
                m.dvl_uvw = Some(dvl);
            }
            ekf.update(&m);
            // USBL fixes whose arrival time has come.
            while let Some(&(taken, xy)) = in_flight.first() {
                if taken + latency_s > t + 1e-9 {
                    break;
                }
                in_flight.remove(0);
                let fix = Measurements {
                    usbl_xy: Some(xy),
                    ..Default::default()
                };
                match fusion {
                    Fusion::AtMeasurementTime => {
                        let out = ekf.update_at(taken, &fix);
                        assert!(out.too_old.is_empty(), "fix at {taken} dropped at {t}");
                        assert!(out.used.usbl || out.gated.usbl);
                    }
                    Fusion::AsIfCurrent => {
                        ekf.update(&fix);
                    }
                }
            }
            let e = ekf.state();
            assert!(e.eta.iter().chain(e.nu.iter()).all(|x| x.is_finite()));
            if t >= 60.0 {
                err_sum += ((e.eta[0] - s[0]).powi(2) + (e.eta[1] - s[1]).powi(2)).sqrt();
                err_n += 1;
            }
            // Thrust for the next step (held 0.1 s, known to the filter).
            let tt = t + 0.1;
            tau = Vector4::new(
                110.0 + 40.0 * (0.02 * tt).sin(),
                25.0 * (0.05 * tt).sin(),
                0.91 + 12.0 * (0.03 * tt).sin(),
                6.0 * (0.04 * tt).sin(),
            );
        }
        // A USBL fix taken at this physics step (off the GNC ticks).
        if t + 1e-9 >= next_usbl_s {
            in_flight.push((
                t,
                [
                    s[0] + USBL_SIGMA_M * rng.normal(),
                    s[1] + USBL_SIGMA_M * rng.normal(),
                ],
            ));
            next_usbl_s += USBL_PERIOD_S;
        }
        // Truth: RK4 over dt.
        let f = |x: &[f64; 8]| truth_rate(&model, &m_inv, x, &tau, &b_world);
        let add = |a: &[f64; 8], d: &[f64; 8], h: f64| {
            let mut o = *a;
            for i in 0..8 {
                o[i] += h * d[i];
            }
            o
        };
        let k1 = f(&s);
        let k2 = f(&add(&s, &k1, dt / 2.0));
        let k3 = f(&add(&s, &k2, dt / 2.0));
        let k4 = f(&add(&s, &k3, dt));
        for i in 0..8 {
            s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    err_sum / err_n as f64
}

#[test]
fn a_usbl_fix_one_second_late_is_fused_at_its_own_time() {
    // Three seeds with the matched tuning, one with the paper's (CI time).
    for (name, params, seeds) in [
        ("matched", matched(), &[1u64, 2, 3][..]),
        ("field (Sec. 6.2)", EkfParams::field(), &[1u64][..]),
    ] {
        for &seed in seeds {
            let zero = run(params, 0.0, Fusion::AtMeasurementTime, seed);
            let late = run(params, 1.0, Fusion::AtMeasurementTime, seed);
            let old = run(params, 1.0, Fusion::AsIfCurrent, seed);
            println!(
                "{name}, seed {seed}: mean horizontal error, latency 0: {zero:.3} m; 1.0 s, fused \
                 at its time: {late:.3} m ({:.2}×); 1.0 s, as if current (old): {old:.3} m \
                 ({:.2}×)",
                late / zero,
                old / zero
            );
            // Issue 10 §1.10: within 1.2× of the zero-latency run, same seed.
            assert!(late <= 1.2 * zero, "{name} seed {seed}: {late} vs {zero}");
            if name == "matched" {
                // The old fusion fails the same criterion.
                assert!(old > 1.2 * zero, "{name} seed {seed}: {old} vs {zero}");
            }
        }
    }
}
