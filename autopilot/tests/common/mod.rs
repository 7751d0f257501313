//! Test harness shared by the autopilot's integration tests and the
//! `step_responses` example: a direct integration of Eq. (1) for a
//! `VehicleModel` with the thruster allocation, saturation and rate limit of
//! App. A, and the current and wave disturbances of Sec. 5.1.1.
#![allow(dead_code)]

use nalgebra::{DVector, Vector3, Vector4};
use seaband_autopilot::{
    ControlFeedback, ControlReference, Controller, HeadingReference, HeadingReferenceParams,
    VelocityReference, VelocityReferenceParams,
};
use seaband_vehicles::{Allocator, ThrusterLimiter, VehicleModel};

/// Gravity (m/s²).
pub const G: f64 = 9.81;

/// Current of Sec. 5.1.1: 0.1 m/s towards 90° (east), constant.
#[derive(Debug, Clone, Copy)]
pub struct Current {
    /// Speed (m/s).
    pub speed: f64,
    /// Direction the water flows to, from north (rad).
    pub direction: f64,
}

/// A long-crested JONSWAP sea (Fossen 2021, Ch. 10.2) as a sum of
/// sinusoids, deep-water kinematics.
#[derive(Debug, Clone)]
pub struct Waves {
    omegas: Vec<f64>,
    amps: Vec<f64>,
    phases: Vec<f64>,
    direction: f64,
}

impl Waves {
    /// `hs` (m), `tp` (s), `direction` (rad), `n` components, seeded phases.
    pub fn jonswap(hs: f64, tp: f64, direction: f64, n: usize, seed: u64) -> Self {
        let wp = 2.0 * std::f64::consts::PI / tp;
        let (w_lo, w_hi) = (0.5 * wp, 3.0 * wp);
        let dw = (w_hi - w_lo) / n as f64;
        let gamma: f64 = 3.3;
        let shape = |w: f64| {
            let sigma = if w <= wp { 0.07 } else { 0.09 };
            let r = (-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
            w.powi(-5) * (-1.25 * (wp / w).powi(4)).exp() * gamma.powf(r)
        };
        let omegas: Vec<f64> = (0..n).map(|i| w_lo + (i as f64 + 0.5) * dw).collect();
        let s: Vec<f64> = omegas.iter().map(|&w| shape(w)).collect();
        let m0: f64 = s.iter().sum::<f64>() * dw;
        // Scale so that Hs = 4 √m0.
        let scale = (hs / 4.0).powi(2) / m0;
        let amps = s.iter().map(|&si| (2.0 * si * scale * dw).sqrt()).collect();
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let phases = (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * std::f64::consts::PI
            })
            .collect();
        Self {
            omegas,
            amps,
            phases,
            direction,
        }
    }

    /// Significant wave height of the discretised spectrum (m).
    pub fn hs(&self) -> f64 {
        4.0 * (self.amps.iter().map(|a| a * a / 2.0).sum::<f64>()).sqrt()
    }

    /// Water acceleration `[a_N, a_E, a_D]` (m/s², world NED) at `p` and time `t`.
    pub fn acceleration(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        let (sd, cd) = self.direction.sin_cos();
        let mut a_h = 0.0;
        let mut a_v = 0.0;
        for i in 0..self.omegas.len() {
            let w = self.omegas[i];
            let k = w * w / G;
            let x = p.x * cd + p.y * sd;
            let decay = (-k * p.z.max(0.0)).exp();
            let th = w * t - k * x + self.phases[i];
            a_h += w * w * self.amps[i] * decay * th.sin();
            a_v += w * w * self.amps[i] * decay * th.cos();
        }
        Vector3::new(a_h * cd, a_h * sd, a_v)
    }
}

/// Disturbances acting on the plant.
#[derive(Debug, Clone, Default)]
pub struct Environment {
    /// Constant current.
    pub current: Option<Current>,
    /// Waves.
    pub waves: Option<Waves>,
}

impl Environment {
    /// Sec. 5.1.1: current 0.1 m/s at 90°, JONSWAP Hs = 0.3 m, Tp = 4 s, 90°.
    pub fn section_5_1_1(seed: u64) -> Self {
        Self {
            current: Some(Current {
                speed: 0.1,
                direction: std::f64::consts::FRAC_PI_2,
            }),
            waves: Some(Waves::jonswap(
                0.3,
                4.0,
                std::f64::consts::FRAC_PI_2,
                40,
                seed,
            )),
        }
    }

    /// τ_current + τ_wave in the body frame (App. A).
    pub fn force(&self, model: &VehicleModel, eta: &Vector4<f64>, t: f64) -> Vector4<f64> {
        let (s, c) = eta[3].sin_cos();
        let to_body = |n: f64, e: f64| (c * n + s * e, -s * n + c * e);
        let mut tau = Vector4::zeros();
        if let Some(cur) = self.current {
            let (n, e) = (
                cur.speed * cur.direction.cos(),
                cur.speed * cur.direction.sin(),
            );
            let (u, v) = to_body(n, e);
            let nu_c = Vector4::new(u, v, 0.0, 0.0);
            // App. A's printed C(ν_c)ν_c is −C_A(ν_c)ν_c with Fossen's C (seaband-sim's
            // `hydro` module docs, issue 10 §1.8): the Munk moment on a vehicle at rest.
            tau += -(model.coriolis_added_mass(&nu_c) * nu_c) + model.damping(&nu_c) * nu_c;
        }
        if let Some(w) = &self.waves {
            let a = w.acceleration(&eta.fixed_rows::<3>(0).into_owned(), t);
            let (u, v) = to_body(a.x, a.y);
            let nu_w_dot = Vector4::new(u, v, a.z, 0.0);
            let m_w = model.m_rb * (model.buoyancy_n / model.weight_n) + model.m_a;
            tau += m_w * nu_w_dot;
        }
        tau
    }
}

/// The simulated vehicle: Eq. (1) integrated with RK4, thrusters of App. A.
pub struct Plant {
    /// The model.
    pub model: VehicleModel,
    /// `η` (m, rad).
    pub eta: Vector4<f64>,
    /// `ν` (m/s, rad/s).
    pub nu: Vector4<f64>,
    /// Last body acceleration (m/s², rad/s²).
    pub nu_dot: Vector4<f64>,
    /// Simulated time (s).
    pub t: f64,
    allocator: Allocator,
    limiter: ThrusterLimiter,
    /// Disturbances.
    pub env: Environment,
    /// Integration step (s).
    pub h: f64,
}

impl Plant {
    /// A plant at rest at depth `z0` (m).
    pub fn new(model: VehicleModel, z0: f64, env: Environment) -> Self {
        let allocator = Allocator::new(&model).expect("allocatable");
        let limiter = ThrusterLimiter::new(&model);
        Self {
            model,
            eta: Vector4::new(0.0, 0.0, z0, 0.0),
            nu: Vector4::zeros(),
            nu_dot: Vector4::zeros(),
            t: 0.0,
            allocator,
            limiter,
            env,
            h: 0.005,
        }
    }

    /// Overrides every thruster's rate limit (N/s).
    pub fn set_rate_limit(&mut self, r: Option<f64>) {
        self.limiter.set_rate_limit(r);
    }

    fn deriv(
        &self,
        eta: &Vector4<f64>,
        nu: &Vector4<f64>,
        tau: &Vector4<f64>,
        t: f64,
    ) -> (Vector4<f64>, Vector4<f64>) {
        let (s, c) = eta[3].sin_cos();
        let eta_dot = Vector4::new(c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2], nu[3]);
        let total = tau + self.env.force(&self.model, eta, t);
        (eta_dot, self.model.acceleration(nu, &total))
    }

    /// Advances by `dt` (s) with the commanded generalised force `tau_cmd`
    /// held; returns the mean applied generalised force (after allocation,
    /// saturation and rate limit).
    pub fn step(&mut self, dt: f64, tau_cmd: &Vector4<f64>) -> Vector4<f64> {
        let f_cmd: DVector<f64> = self.allocator.allocate(tau_cmd);
        let n = (dt / self.h).round().max(1.0) as usize;
        let h = dt / n as f64;
        let mut applied_sum = Vector4::zeros();
        for _ in 0..n {
            let lim = self.limiter.apply(&f_cmd, h);
            let tau = self.allocator.generalized_force(&lim.forces);
            applied_sum += tau;
            let (e0, n0) = (self.eta, self.nu);
            let t = self.t;
            let (k1e, k1n) = self.deriv(&e0, &n0, &tau, t);
            let (k2e, k2n) = self.deriv(
                &(e0 + k1e * (h / 2.0)),
                &(n0 + k1n * (h / 2.0)),
                &tau,
                t + h / 2.0,
            );
            let (k3e, k3n) = self.deriv(
                &(e0 + k2e * (h / 2.0)),
                &(n0 + k2n * (h / 2.0)),
                &tau,
                t + h / 2.0,
            );
            let (k4e, k4n) = self.deriv(&(e0 + k3e * h), &(n0 + k3n * h), &tau, t + h);
            self.eta = e0 + (k1e + k2e * 2.0 + k3e * 2.0 + k4e) * (h / 6.0);
            self.nu = n0 + (k1n + k2n * 2.0 + k3n * 2.0 + k4n) * (h / 6.0);
            self.nu_dot = k1n;
            self.t += h;
        }
        applied_sum / n as f64
    }

    /// Truth feedback for the controller (the paper's simulations, Sec. 5.1.1).
    pub fn feedback(&self) -> ControlFeedback {
        ControlFeedback::from_state(&self.eta, &self.nu, &self.nu_dot)
    }
}

/// One logged sample of a closed-loop run.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Reference after the reference model.
    pub reference: ControlReference,
    /// Set-point before the reference model (u, v, w, ψ).
    pub setpoint: Vector4<f64>,
    /// `η`.
    pub eta: Vector4<f64>,
    /// `ν`.
    pub nu: Vector4<f64>,
    /// Commanded τ.
    pub tau: Vector4<f64>,
}

/// A closed loop: reference models + controller + plant.
pub struct ClosedLoop {
    /// The plant.
    pub plant: Plant,
    /// The controller.
    pub controller: Controller,
    /// Velocity reference model; `None` = raw set-point steps.
    pub vref: Option<VelocityReference>,
    /// Heading reference model; `None` = raw set-point steps.
    pub href: Option<HeadingReference>,
    /// Controller period (s).
    pub dt: f64,
    /// Report the applied τ to the controller (anti-windup).
    pub report_applied: bool,
}

impl ClosedLoop {
    /// With default reference models.
    pub fn new(plant: Plant, controller: Controller, dt: f64) -> Self {
        Self {
            vref: Some(VelocityReference::new(VelocityReferenceParams::default()).unwrap()),
            href: Some(
                HeadingReference::new(HeadingReferenceParams::default(), plant.eta[3]).unwrap(),
            ),
            plant,
            controller,
            dt,
            report_applied: true,
        }
    }

    /// Runs for `duration` (s) with `setpoint(t) = [u, v, w, ψ]`.
    pub fn run(&mut self, duration: f64, setpoint: impl Fn(f64) -> Vector4<f64>) -> Vec<Sample> {
        let steps = (duration / self.dt).round() as usize;
        let mut log = Vec::with_capacity(steps);
        for _ in 0..steps {
            let t = self.plant.t;
            let sp = setpoint(t);
            let target_v = Vector3::new(sp[0], sp[1], sp[2]);
            let (v_d, v_dot_d) = match &mut self.vref {
                Some(f) => f.update(self.dt, &target_v).unwrap(),
                None => (target_v, Vector3::zeros()),
            };
            let (psi_d, psi_dot_d, psi_ddot_d) = match &mut self.href {
                Some(f) => f.update(self.dt, sp[3]).unwrap(),
                None => (sp[3], 0.0, 0.0),
            };
            let reference = ControlReference {
                v_d,
                v_dot_d,
                psi_d,
                psi_dot_d,
                psi_ddot_d,
            };
            let fb = self.plant.feedback();
            let tau = self.controller.update(self.dt, &fb, &reference).unwrap();
            assert!(tau.iter().all(|x| x.is_finite()));
            log.push(Sample {
                t,
                reference,
                setpoint: sp,
                eta: self.plant.eta,
                nu: self.plant.nu,
                tau,
            });
            let applied = self.plant.step(self.dt, &tau);
            if self.report_applied {
                self.controller.report_applied(&applied);
            }
        }
        log
    }
}

/// Step-response numbers.
#[derive(Debug, Clone, Copy)]
pub struct StepMetrics {
    /// 10–90 % rise time (s), from the step.
    pub rise_time: f64,
    /// Overshoot (% of the step).
    pub overshoot_pct: f64,
    /// Time after which the response stays within ±band of the final value (s).
    pub settling_time: f64,
    /// Mean absolute error over the last `tail` seconds (units of y).
    pub steady_error: f64,
}

/// Metrics of `y(t)` for a step from `y0` to `y1` at `t0`; `band` is the
/// settling band (absolute, units of y), `tail` the averaging window (s).
pub fn step_metrics(
    ts: &[f64],
    ys: &[f64],
    t0: f64,
    y0: f64,
    y1: f64,
    band: f64,
    tail: f64,
) -> StepMetrics {
    let step = y1 - y0;
    let frac = |y: f64| (y - y0) / step;
    let mut t10 = f64::NAN;
    let mut t90 = f64::NAN;
    let mut peak = f64::NEG_INFINITY;
    let mut settle = t0;
    for (&t, &y) in ts.iter().zip(ys) {
        if t < t0 {
            continue;
        }
        let f = frac(y);
        if t10.is_nan() && f >= 0.1 {
            t10 = t;
        }
        if t90.is_nan() && f >= 0.9 {
            t90 = t;
        }
        peak = peak.max(f);
        if (y - y1).abs() > band {
            settle = t;
        }
    }
    let t_end = *ts.last().unwrap();
    let tail_vals: Vec<f64> = ts
        .iter()
        .zip(ys)
        .filter(|(t, _)| **t >= t_end - tail)
        .map(|(_, y)| (y - y1).abs())
        .collect();
    StepMetrics {
        rise_time: t90 - t10,
        overshoot_pct: ((peak - 1.0) * 100.0).max(0.0),
        settling_time: settle - t0,
        steady_error: tail_vals.iter().sum::<f64>() / tail_vals.len() as f64,
    }
}
