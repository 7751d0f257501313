//! The generalised super-twisting algorithm (GSTA) of Sec. 4.2, Eq. (27)–(30)
//! (Castillo et al. 2018; Haugaløkken et al. 2023).
//!
//! Sliding variable, Eq. (27), for the diagonal 4-DOF system:
//!
//! ```text
//! σ_j = (v_j − v_d,j) + (v̇_j − v̇_d,j)                 j ∈ {u, v, w}   (m/s)
//! σ_ψ = (ψ − ψ_d) + 2(ψ̇ − ψ̇_d) + (ψ̈ − ψ̈_d)                          (rad)
//! ```
//!
//! with `ψ − ψ_d` wrapped to `(−π, π]`. Control law, Eq. (28)–(30):
//!
//! ```text
//! τ = −K1 φ1(σ) + σ_int,   σ̇_int = −K2 φ2(σ)
//! φ1(σ) = |σ|^{1/2} sign σ + β σ
//! φ2(σ) = sign σ + (3/2)|σ|^{3/2} sign σ + β² σ                (as printed)
//! ```
//!
//! **How `‖σ‖` is read.** The paper writes `‖σ‖^{1/2} sign(σ)` with
//! diagonal gain matrices. We read every power **element-wise**,
//! `|σ_i|^p sign(σ_i)`: the axes are decoupled by the diagonal `K1, K2, β`,
//! and a vector norm would mix m/s with rad and couple the surge gain to the
//! heading error. Eq. (28) prints `+σ̇_int`; the GSTA adds the integral
//! state `σ_int` (Eq. 29 defines its derivative), which is what we do.
//!
//! **φ2 as printed vs. Moreno's.** The GSTA whose Lyapunov proof Castillo et
//! al. use has `φ2 = φ1′φ1 = ½ sign σ + (3/2)β|σ|^{1/2} sign σ + β²σ`; the
//! paper prints `sign σ + (3/2)|σ|^{3/2} sign σ + β²σ`. Both are available
//! ([`Phi2Form`]); the default is the paper's (what its gains were tuned with).
//!
//! **Where `v̇` and `ψ̈` come from.** Eq. (27) needs the accelerations. With
//! [`AccelerationSource::Model`] (default) they are
//! `ν̇ = M̂⁻¹(τ − Ĉ(ν)ν − D̂(ν)ν − ĝ) + d̂`, the model's acceleration
//! evaluated with the **τ being computed**, i.e. Eq. (28) is solved as the
//! implicit (algebraic) equation it is in continuous time, per axis by
//! bisection (the residual is strictly increasing in τ, so the root is
//! unique), plus `d̂`, a low-pass estimate (time constant
//! [`GstaParams::disturbance_time_constant_s`]) of the acceleration the model
//! does not explain, from consecutive feedback velocities:
//! `d̂ ← d̂ + α((ν_k − ν_{k−1})/Δt − M̂⁻¹(τ_{k−1} − n(ν_{k−1})) − d̂)`.
//! Without `d̂` a constant unmodelled force `F` (the current) leaves
//! `σ = 0` at a velocity error `e = −M̂⁻¹F` (0.135 m/s for the Sec. 5.1.1
//! current on the Argus: measured before `d̂` was added). Using the
//! previous step's τ in the model term instead of the implicit solve closes
//! a one-step-delay loop of gain `K1 β / M`, which is 1.65 for the heading
//! axis of the Argus (K1 = 2, β = 15, M = 18.2 kg·m²): the discrete loop then
//! flips the yaw torque's sign at nearly every step, bounded only by the
//! thruster limits (test `delayed_acceleration_feedback_destabilises_yaw_*`:
//! 863 sign flips in 900 steps). With
//! [`AccelerationSource::Feedback`] the caller's `nu_dot`, `r_dot` are used as
//! given (e.g. filtered differences or the EKF); the caller owns that risk.
//!
//! **Limits and anti-windup.** The output is clamped to the per-axis force
//! the thrusters can deliver ([`crate::axis_force_limits`]) and `σ_int` to the
//! same range. If the caller reports the force actually applied after
//! thruster saturation and rate limits ([`Gsta::report_applied`]), the
//! integrator stops integrating on an axis while the command is ahead of the
//! applied force in the direction it would integrate (conditional integration).

use nalgebra::{Matrix4, Vector4};
use seaband_vehicles::VehicleModel;

use crate::angle::wrap_angle;
use crate::error::{AutopilotError, check_dt, check_non_negative, check_positive};
use crate::feedback::{ControlFeedback, ControlReference};
use crate::math;
use crate::model::{axis_force_limits, check_model, nonlinear_terms};

/// Form of `φ2` in Eq. (30).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Phi2Form {
    /// As printed in the paper: `sign σ + (3/2)|σ|^{3/2} sign σ + β²σ`.
    #[default]
    Paper,
    /// Moreno's `φ2 = φ1′ φ1 = ½ sign σ + (3/2) β |σ|^{1/2} sign σ + β²σ`.
    Moreno,
}

/// Where the accelerations `v̇`, `ψ̈` of Eq. (27) come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AccelerationSource {
    /// The model's acceleration under the τ being computed (implicit
    /// solve), plus the observed unmodelled acceleration `d̂`.
    #[default]
    Model,
    /// The feedback's `nu_dot` and `r_dot`, as given.
    Feedback,
}

/// Gains and options of [`Gsta`]. Order of all vectors: `[u, v, w, ψ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GstaParams {
    /// `K1` diagonal (N/(m/s)^{1/2} for u, v, w; N·m/rad^{1/2} for ψ).
    pub k1: Vector4<f64>,
    /// `K2` diagonal (N/s per unit of `φ2`).
    pub k2: Vector4<f64>,
    /// `β` diagonal (1/√unit of σ).
    pub beta: Vector4<f64>,
    /// Form of `φ2`. Default [`Phi2Form::Paper`].
    pub phi2: Phi2Form,
    /// Source of `v̇`, `ψ̈`. Default [`AccelerationSource::Model`].
    pub acceleration: AccelerationSource,
    /// Per-axis output limit (N, N, N, N·m); `None` = derived from the
    /// model's thrusters with [`crate::axis_force_limits`]. Default `None`.
    pub tau_max: Option<Vector4<f64>>,
    /// Gap between commanded and reported applied force (N, N·m) above
    /// which the integrator is conditioned. Default `0.5`.
    pub windup_tolerance: f64,
    /// Time constant of the unmodelled-acceleration estimate `d̂` used with
    /// [`AccelerationSource::Model`] (s). Default `1.0`.
    pub disturbance_time_constant_s: f64,
}

impl GstaParams {
    /// Gains of the simulations, Sec. 5.1.1: `K1 = diag(1, 1, 1, 2)`,
    /// `K2 = diag(5, 5, 10, 0.008)`, `β = diag(10, 10, 15, 15)`.
    pub fn simulation() -> Self {
        Self {
            k1: Vector4::new(1.0, 1.0, 1.0, 2.0),
            k2: Vector4::new(5.0, 5.0, 10.0, 0.008),
            beta: Vector4::new(10.0, 10.0, 15.0, 15.0),
            ..Self::field()
        }
    }

    /// Gains of the field trials, Sec. 6.2: `K1 = diag(0.5, 1, 1, 2)`,
    /// `K2 = diag(5, 1, 1, 0.008)`, `β = diag(5, 10, 10, 15)`.
    pub fn field() -> Self {
        Self {
            k1: Vector4::new(0.5, 1.0, 1.0, 2.0),
            k2: Vector4::new(5.0, 1.0, 1.0, 0.008),
            beta: Vector4::new(5.0, 10.0, 10.0, 15.0),
            phi2: Phi2Form::Paper,
            acceleration: AccelerationSource::Model,
            tau_max: None,
            windup_tolerance: 0.5,
            disturbance_time_constant_s: 1.0,
        }
    }

    /// Checks gains (finite, `> 0`) and limits.
    pub fn validate(&self) -> Result<(), AutopilotError> {
        check_positive("GstaParams.k1", self.k1.as_slice())?;
        check_positive("GstaParams.k2", self.k2.as_slice())?;
        check_positive("GstaParams.beta", self.beta.as_slice())?;
        if let Some(t) = self.tau_max {
            check_positive("GstaParams.tau_max", t.as_slice())?;
        }
        check_non_negative("GstaParams.windup_tolerance", &[self.windup_tolerance])?;
        check_positive(
            "GstaParams.disturbance_time_constant_s",
            &[self.disturbance_time_constant_s],
        )
    }
}

impl Default for GstaParams {
    /// The field preset, [`GstaParams::field`].
    fn default() -> Self {
        Self::field()
    }
}

/// `|x|^p sign(x)`, with `0` at `0`.
fn spow(x: f64, p: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        math::powf(x.abs(), p) * x.signum()
    }
}

/// `φ1` of Eq. (30), one axis.
pub fn phi1(sigma: f64, beta: f64) -> f64 {
    spow(sigma, 0.5) + beta * sigma
}

/// `φ2` of Eq. (30), one axis.
pub fn phi2(sigma: f64, beta: f64, form: Phi2Form) -> f64 {
    let sign = if sigma == 0.0 { 0.0 } else { sigma.signum() };
    match form {
        Phi2Form::Paper => sign + 1.5 * spow(sigma, 1.5) + beta * beta * sigma,
        Phi2Form::Moreno => 0.5 * sign + 1.5 * beta * spow(sigma, 0.5) + beta * beta * sigma,
    }
}

/// Diagnostics of the last [`Gsta::update`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GstaStatus {
    /// Sliding variable `σ` of Eq. (27) `[u, v, w, ψ]`.
    pub sigma: Vector4<f64>,
    /// Integral state `σ_int` (N, N·m).
    pub sigma_int: Vector4<f64>,
    /// Axes whose output hit `tau_max`.
    pub saturated: [bool; 4],
    /// Axes whose integrator was frozen (anti-windup) this step.
    pub integrator_frozen: [bool; 4],
    /// Unmodelled-acceleration estimate `d̂` (m/s², rad/s²).
    pub disturbance: Vector4<f64>,
}

/// The GSTA controller (Eq. 27–30). See the module docs.
#[derive(Debug, Clone)]
pub struct Gsta {
    params: GstaParams,
    m_inv: Matrix4<f64>,
    model: VehicleModel,
    tau_max: Vector4<f64>,
    sigma_int: Vector4<f64>,
    last_tau: Vector4<f64>,
    applied_gap: Vector4<f64>,
    /// Force applied over the last step (reported, else commanded).
    last_applied: Vector4<f64>,
    prev_nu: Option<Vector4<f64>>,
    d_hat: Vector4<f64>,
    status: GstaStatus,
}

impl Gsta {
    /// A controller for the nominal `model` (used for `ν̇` and the output
    /// limits).
    ///
    /// `model` is the controller's **nominal** model `M̂, D̂(ν), Ĉ(ν), ĝ` and
    /// thruster layout, supplied by the caller: what the vehicle's designers
    /// believe, never the simulator's plant (issue 10 §1.7: a controller does
    /// not know the true plant). In simulation build it from the plant with
    /// [`crate::ModelPerturbation`], e.g. the estimator's model. The
    /// controller keeps its own copy; it never sees the plant.
    pub fn new(params: GstaParams, model: &VehicleModel) -> Result<Self, AutopilotError> {
        params.validate()?;
        check_model(model)?;
        let m_inv = model
            .mass_matrix()
            .try_inverse()
            .ok_or_else(|| AutopilotError::Model("singular mass matrix".into()))?;
        let tau_max = match params.tau_max {
            Some(t) => t,
            None => axis_force_limits(model)?,
        };
        Ok(Self {
            params,
            m_inv,
            model: model.clone(),
            tau_max,
            sigma_int: Vector4::zeros(),
            last_tau: Vector4::zeros(),
            applied_gap: Vector4::zeros(),
            last_applied: Vector4::zeros(),
            prev_nu: None,
            d_hat: Vector4::zeros(),
            status: GstaStatus::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &GstaParams {
        &self.params
    }

    /// Output limits in use (N, N, N, N·m).
    pub fn tau_max(&self) -> Vector4<f64> {
        self.tau_max
    }

    /// Replaces the output limits (N, N, N, N·m), e.g. with
    /// [`crate::TauEnvelope::symmetric_limit`] after a thruster fault; the
    /// integral state is clamped to the new range.
    ///
    /// # Errors
    /// A non-finite or non-positive entry; the limits are then unchanged.
    pub fn set_tau_max(&mut self, tau_max: &Vector4<f64>) -> Result<(), AutopilotError> {
        check_positive("Gsta.tau_max", tau_max.as_slice())?;
        self.tau_max = *tau_max;
        for i in 0..4 {
            self.sigma_int[i] = self.sigma_int[i].clamp(-tau_max[i], tau_max[i]);
        }
        Ok(())
    }

    /// Diagnostics of the last update.
    pub fn status(&self) -> &GstaStatus {
        &self.status
    }

    /// Clears the integral state and the remembered output.
    pub fn reset(&mut self) {
        self.sigma_int = Vector4::zeros();
        self.last_tau = Vector4::zeros();
        self.applied_gap = Vector4::zeros();
        self.last_applied = Vector4::zeros();
        self.prev_nu = None;
        self.d_hat = Vector4::zeros();
        self.status = GstaStatus::default();
    }

    /// Reports the generalised force actually applied after allocation,
    /// thruster saturation and rate limits (N, N·m), for anti-windup.
    /// Non-finite entries are ignored.
    pub fn report_applied(&mut self, tau_applied: &Vector4<f64>) {
        for i in 0..4 {
            if tau_applied[i].is_finite() {
                self.applied_gap[i] = self.last_tau[i] - tau_applied[i];
                self.last_applied[i] = tau_applied[i];
            } else {
                self.applied_gap[i] = 0.0;
            }
        }
    }

    /// One control step of `dt` (s): returns `τ = [X, Y, Z, N]` (N, N·m).
    ///
    /// Non-finite feedback or reference, or a bad `dt`, is an error and leaves
    /// the controller unchanged (the caller should hold the last output).
    pub fn update(
        &mut self,
        dt: f64,
        state: &ControlFeedback,
        reference: &ControlReference,
    ) -> Result<Vector4<f64>, AutopilotError> {
        check_dt(dt)?;
        if !state.is_finite() {
            return Err(AutopilotError::InvalidInput {
                field: "state",
                reason: "non-finite feedback".into(),
            });
        }
        if !reference.is_finite() {
            return Err(AutopilotError::InvalidInput {
                field: "reference",
                reason: "non-finite reference".into(),
            });
        }
        let p = self.params;
        let nu = state.nu4();
        // Error terms without the acceleration, Eq. (27).
        let e_psi = wrap_angle(state.psi - reference.psi_d);
        let e_r = state.r - reference.psi_dot_d;
        let mut s0 = Vector4::new(
            state.nu.x - reference.v_d.x - reference.v_dot_d.x,
            state.nu.y - reference.v_d.y - reference.v_dot_d.y,
            state.nu.z - reference.v_d.z - reference.v_dot_d.z,
            e_psi + 2.0 * e_r - reference.psi_ddot_d,
        );
        let mut tau = Vector4::zeros();
        let mut sigma = Vector4::zeros();
        match p.acceleration {
            AccelerationSource::Feedback => {
                s0 += Vector4::new(state.nu_dot.x, state.nu_dot.y, state.nu_dot.z, state.r_dot);
                sigma = s0;
                for i in 0..4 {
                    tau[i] = -p.k1[i] * phi1(sigma[i], p.beta[i]) + self.sigma_int[i];
                }
            }
            AccelerationSource::Model => {
                // ν̇ = M⁻¹(τ − n(ν)): σ_i = s0_i + (M⁻¹(τ − n))_i. The diagonal of
                // M⁻¹ is solved implicitly; off-diagonal couplings (zero for the
                // paper's vehicles) use the previous output.
                let n = nonlinear_terms(&self.model, &nu);
                if let Some(prev) = self.prev_nu {
                    let measured = (nu - prev) / dt;
                    let n_prev = nonlinear_terms(&self.model, &prev);
                    let predicted = self.m_inv * (self.last_applied - n_prev);
                    let alpha = dt / (p.disturbance_time_constant_s + dt);
                    let innovation = measured - predicted - self.d_hat;
                    if innovation.iter().all(|x| x.is_finite()) {
                        self.d_hat += innovation * alpha;
                    }
                }
                self.prev_nu = Some(nu);
                let base = -(self.m_inv * n) + self.d_hat;
                for i in 0..4 {
                    let c = self.m_inv[(i, i)];
                    let mut coupling = 0.0;
                    for j in 0..4 {
                        if j != i {
                            coupling += self.m_inv[(i, j)] * self.last_tau[j];
                        }
                    }
                    let s_fixed = s0[i] + base[i] + coupling;
                    let (k1, beta, si) = (p.k1[i], p.beta[i], self.sigma_int[i]);
                    let residual = |t: f64| t + k1 * phi1(s_fixed + c * t, beta) - si;
                    let t0 = si;
                    let g0 = residual(t0);
                    let t_other = si - k1 * phi1(s_fixed + c * si, beta);
                    let (mut lo, mut hi) = if g0 > 0.0 {
                        (t_other, t0)
                    } else {
                        (t0, t_other)
                    };
                    for _ in 0..80 {
                        let mid = 0.5 * (lo + hi);
                        if residual(mid) > 0.0 {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                        if (hi - lo).abs() <= 1e-12 * (1.0 + hi.abs()) {
                            break;
                        }
                    }
                    tau[i] = 0.5 * (lo + hi);
                    sigma[i] = s_fixed + c * tau[i];
                }
            }
        }
        // Integrator, Eq. (29), with conditional integration and clamping.
        let mut status = GstaStatus {
            sigma,
            ..GstaStatus::default()
        };
        for i in 0..4 {
            let d_int = -p.k2[i] * phi2(sigma[i], p.beta[i], p.phi2);
            let gap = self.applied_gap[i];
            let frozen = gap.abs() > p.windup_tolerance && d_int * gap > 0.0;
            if !frozen {
                self.sigma_int[i] += dt * d_int;
            }
            status.integrator_frozen[i] = frozen;
            let lim = self.tau_max[i];
            self.sigma_int[i] = self.sigma_int[i].clamp(-lim, lim);
            if tau[i].abs() >= lim {
                status.saturated[i] = true;
                tau[i] = tau[i].clamp(-lim, lim);
            }
            if !tau[i].is_finite() {
                tau[i] = 0.0;
            }
        }
        status.sigma_int = self.sigma_int;
        status.disturbance = self.d_hat;
        self.status = status;
        self.last_tau = tau;
        self.last_applied = tau;
        self.applied_gap = Vector4::zeros();
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_the_papers_gains() {
        let s = GstaParams::simulation();
        assert_eq!(s.k1, Vector4::new(1.0, 1.0, 1.0, 2.0));
        assert_eq!(s.k2, Vector4::new(5.0, 5.0, 10.0, 0.008));
        assert_eq!(s.beta, Vector4::new(10.0, 10.0, 15.0, 15.0));
        let f = GstaParams::default();
        assert_eq!(f, GstaParams::field());
        assert_eq!(f.k1, Vector4::new(0.5, 1.0, 1.0, 2.0));
        assert_eq!(f.k2, Vector4::new(5.0, 1.0, 1.0, 0.008));
        assert_eq!(f.beta, Vector4::new(5.0, 10.0, 10.0, 15.0));
        assert_eq!(f.phi2, Phi2Form::Paper);
        assert_eq!(f.acceleration, AccelerationSource::Model);
        assert_eq!(f.tau_max, None);
        assert_eq!(f.windup_tolerance, 0.5);
        assert_eq!(f.disturbance_time_constant_s, 1.0);
    }

    #[test]
    fn implicit_solve_satisfies_eq_28_with_the_model_acceleration() {
        let model = seaband_vehicles::builtin::argus_mini();
        let mut g = Gsta::new(GstaParams::simulation(), &model).unwrap();
        let fb = ControlFeedback::from_state(
            &Vector4::new(0.0, 0.0, 2.0, 0.3),
            &Vector4::new(0.1, -0.05, 0.02, 0.01),
            &Vector4::zeros(),
        );
        let r = ControlReference::constant(nalgebra::Vector3::new(0.25, 0.0, 0.0), 0.8);
        let tau = g.update(0.1, &fb, &r).unwrap();
        // Recompute σ with ν̇ = M⁻¹(τ − n(ν)) and check τ = −K1 φ1(σ) (σ_int was 0).
        let nu = fb.nu4();
        let a = model.mass_matrix().try_inverse().unwrap() * (tau - nonlinear_terms(&model, &nu));
        let p = GstaParams::simulation();
        let sigma = Vector4::new(
            0.1 - 0.25 + a[0],
            -0.05 + a[1],
            0.02 + a[2],
            wrap_angle(0.3 - 0.8) + 2.0 * 0.01 + a[3],
        );
        for i in 0..4 {
            let expected = -p.k1[i] * phi1(sigma[i], p.beta[i]);
            assert!(
                (tau[i] - expected).abs() < 1e-8,
                "axis {i}: {} vs {expected}",
                tau[i]
            );
            assert!((g.status().sigma[i] - sigma[i]).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_non_finite_input_and_keeps_state() {
        let model = seaband_vehicles::builtin::argus_mini();
        let mut g = Gsta::new(GstaParams::field(), &model).unwrap();
        let mut fb =
            ControlFeedback::from_state(&Vector4::zeros(), &Vector4::zeros(), &Vector4::zeros());
        fb.r = f64::NAN;
        let r = ControlReference::default();
        assert!(g.update(0.1, &fb, &r).is_err());
        assert!(g.update(-1.0, &fb, &r).is_err());
        assert_eq!(g.status().sigma_int, Vector4::zeros());
    }

    #[test]
    fn phi_functions_match_hand_values() {
        // σ = 0.25, β = 10: φ1 = 0.5 + 2.5 = 3.0
        assert!((phi1(0.25, 10.0) - 3.0).abs() < 1e-12);
        assert!((phi1(-0.25, 10.0) + 3.0).abs() < 1e-12);
        // paper φ2 = 1 + 1.5·0.125 + 100·0.25 = 26.1875
        assert!((phi2(0.25, 10.0, Phi2Form::Paper) - 26.1875).abs() < 1e-12);
        // Moreno φ2 = 0.5 + 1.5·10·0.5 + 25 = 33.0
        assert!((phi2(0.25, 10.0, Phi2Form::Moreno) - 33.0).abs() < 1e-12);
        assert_eq!(phi1(0.0, 3.0), 0.0);
        assert_eq!(phi2(0.0, 3.0, Phi2Form::Paper), 0.0);
    }

    #[test]
    fn output_limits_can_shrink_after_a_fault() {
        let model = seaband_vehicles::builtin::argus_mini();
        let mut g = Gsta::new(GstaParams::simulation(), &model).unwrap();
        let fb =
            ControlFeedback::from_state(&Vector4::zeros(), &Vector4::zeros(), &Vector4::zeros());
        let r = ControlReference::constant(nalgebra::Vector3::new(1.0, 0.0, 0.0), 0.0);
        for _ in 0..200 {
            g.update(0.1, &fb, &r).unwrap();
        }
        let lim = Vector4::new(80.0, 40.0, 100.0, 14.0);
        assert!(g.set_tau_max(&Vector4::new(80.0, 0.0, 1.0, 1.0)).is_err());
        assert!(
            g.set_tau_max(&Vector4::new(f64::NAN, 1.0, 1.0, 1.0))
                .is_err()
        );
        assert_ne!(g.tau_max(), lim);
        g.set_tau_max(&lim).unwrap();
        assert_eq!(g.tau_max(), lim);
        let tau = g.update(0.1, &fb, &r).unwrap();
        assert!((0..4).all(|i| tau[i].abs() <= lim[i]), "{tau}");
        assert!(tau[0] == 80.0 && g.status().sigma_int[0] <= 80.0);
    }
}
