//! The lab-trial controller of Sec. 5.2.1: PI velocity control in surge,
//! sway and heave and a first-order sliding-mode heading controller
//! (Antonelli 2018, Ch. 7; Slotine & Li 1991, Ch. 7).
//!
//! Velocity, per axis `j ∈ {u, v, w}`, with `ṽ = v_d − v` (m/s):
//!
//! ```text
//! τ_j = k_p ṽ_j + k_i ∫ṽ_j dt (+ optional feedforward M̂ v̇_d + D̂(v_d) v_d + ĝ)
//! ```
//!
//! with the integral clamped so `|k_i ∫ṽ| ≤ τ_max` (anti-windup) and frozen
//! while the output saturates in the direction it would grow.
//!
//! Heading, with `ψ̃ = ψ − ψ_d` wrapped, `r̃ = r − ψ̇_d` and the sliding surface
//! `s = r̃ + λ ψ̃` (rad/s):
//!
//! ```text
//! τ_N = m̂_44 (ψ̈_d − λ r̃) + d̂(r) r − k_s sat(s / φ) − k_d s
//! ```
//!
//! (equivalent control from the yaw model plus a switching term smoothed by
//! the boundary layer `φ`, Slotine & Li Eq. 7.20). On `s = 0` the heading
//! error decays as `e^{−λt}`.
//!
//! The paper does not give its lab gains; [`PiSlidingModeParams::lab`] is our
//! choice for the BlueROV2 (App.-style model in `seaband_vehicles::builtin`):
//! surge mass `m + X_u̇ ≈ 17 kg` and linear damping `≈ 4 N·s/m` with PI gains
//! `k_p = 60 N·s/m`, `k_i = 30 N/m` give closed-loop poles near `−0.46` and
//! `−3.8 1/s` with the PI zero at `−0.5`, i.e. a nearly first-order response
//! of time constant `≈ 0.3 s` behind the reference filter. Sway and heave
//! (`≈ 24–26 kg`) use `k_p = 80`, `k_i = 40`. Heading: `λ = 1 1/s`,
//! `k_s = 0.5 N·m`, `φ = 0.1 rad/s`, `k_d = 2 N·m·s/rad`.

use nalgebra::{Vector3, Vector4};
use seaband_vehicles::VehicleModel;

use crate::angle::wrap_angle;
use crate::error::{AutopilotError, check_dt, check_non_negative, check_positive};
use crate::feedback::{ControlFeedback, ControlReference};
use crate::model::{axis_force_limits, check_model};

/// Gains of [`PiSlidingMode`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiSlidingModeParams {
    /// Proportional gains `[u, v, w]` (N·s/m). Lab: `[60, 80, 80]`.
    pub kp: Vector3<f64>,
    /// Integral gains `[u, v, w]` (N/m). Lab: `[30, 40, 40]`.
    pub ki: Vector3<f64>,
    /// Add the model feedforward `M̂ v̇_d + D̂(v_d) v_d + ĝ` to the PI (the lab
    /// trials used a plain PI). Lab: `false`.
    pub velocity_feedforward: bool,
    /// Sliding-surface slope `λ` (1/s). Lab: `1.0`.
    pub lambda: f64,
    /// Switching gain `k_s` (N·m). Lab: `0.5`.
    pub k_switch: f64,
    /// Boundary-layer width `φ` (rad/s). Lab: `0.1`.
    pub boundary_layer: f64,
    /// Linear gain on `s`, `k_d` (N·m·s/rad). Lab: `2.0`.
    pub k_d: f64,
    /// Per-axis output limit (N, N, N, N·m); `None` = from the thrusters. Lab: `None`.
    pub tau_max: Option<Vector4<f64>>,
}

impl PiSlidingModeParams {
    /// Our gains for the BlueROV2 (see the module docs for the reasoning).
    pub fn lab() -> Self {
        Self {
            kp: Vector3::new(60.0, 80.0, 80.0),
            ki: Vector3::new(30.0, 40.0, 40.0),
            velocity_feedforward: false,
            lambda: 1.0,
            k_switch: 0.5,
            boundary_layer: 0.1,
            k_d: 2.0,
            tau_max: None,
        }
    }

    /// Checks gains (finite; `λ, φ > 0`, others `≥ 0`).
    pub fn validate(&self) -> Result<(), AutopilotError> {
        check_non_negative("PiSlidingModeParams.kp", self.kp.as_slice())?;
        check_non_negative("PiSlidingModeParams.ki", self.ki.as_slice())?;
        check_positive(
            "PiSlidingModeParams.lambda/boundary_layer",
            &[self.lambda, self.boundary_layer],
        )?;
        check_non_negative(
            "PiSlidingModeParams.k_switch/k_d",
            &[self.k_switch, self.k_d],
        )?;
        if let Some(t) = self.tau_max {
            check_positive("PiSlidingModeParams.tau_max", t.as_slice())?;
        }
        Ok(())
    }
}

impl Default for PiSlidingModeParams {
    /// [`PiSlidingModeParams::lab`].
    fn default() -> Self {
        Self::lab()
    }
}

/// PI velocity + first-order sliding-mode heading controller (Sec. 5.2.1).
#[derive(Debug, Clone)]
pub struct PiSlidingMode {
    params: PiSlidingModeParams,
    model: VehicleModel,
    tau_max: Vector4<f64>,
    integral: Vector3<f64>,
}

impl PiSlidingMode {
    /// Replaces the output limits (N, N, N, N·m), e.g. with
    /// [`crate::TauEnvelope::symmetric_limit`] after a thruster fault.
    ///
    /// # Errors
    /// A non-finite or non-positive entry; the limits are then unchanged.
    pub fn set_tau_max(&mut self, tau_max: &Vector4<f64>) -> Result<(), AutopilotError> {
        check_positive("PiSlidingMode.tau_max", tau_max.as_slice())?;
        self.tau_max = *tau_max;
        Ok(())
    }

    /// A controller for the nominal `model` (yaw equivalent control,
    /// feedforward, limits).
    ///
    /// `model` is the controller's **nominal** model `M̂, D̂(ν), Ĉ(ν), ĝ` and
    /// thruster layout, supplied by the caller: what the vehicle's designers
    /// believe, never the simulator's plant (issue 10 §1.7: a controller does
    /// not know the true plant). In simulation build it from the plant with
    /// [`crate::ModelPerturbation`], e.g. the estimator's model. The
    /// controller keeps its own copy; it never sees the plant.
    pub fn new(params: PiSlidingModeParams, model: &VehicleModel) -> Result<Self, AutopilotError> {
        params.validate()?;
        check_model(model)?;
        let tau_max = match params.tau_max {
            Some(t) => t,
            None => axis_force_limits(model)?,
        };
        Ok(Self {
            params,
            model: model.clone(),
            tau_max,
            integral: Vector3::zeros(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PiSlidingModeParams {
        &self.params
    }

    /// Clears the integrators.
    pub fn reset(&mut self) {
        self.integral = Vector3::zeros();
    }

    /// One step of `dt` (s); returns `τ = [X, Y, Z, N]` (N, N·m).
    pub fn update(
        &mut self,
        dt: f64,
        state: &ControlFeedback,
        reference: &ControlReference,
    ) -> Result<Vector4<f64>, AutopilotError> {
        check_dt(dt)?;
        if !state.is_finite() || !reference.is_finite() {
            return Err(AutopilotError::InvalidInput {
                field: "state/reference",
                reason: "non-finite input".into(),
            });
        }
        let p = self.params;
        let mut tau = Vector4::zeros();
        let ff = if p.velocity_feedforward {
            let vd4 = Vector4::new(reference.v_d.x, reference.v_d.y, reference.v_d.z, 0.0);
            let m = self.model.mass_matrix();
            let a4 = Vector4::new(
                reference.v_dot_d.x,
                reference.v_dot_d.y,
                reference.v_dot_d.z,
                0.0,
            );
            m * a4 + self.model.damping(&vd4) * vd4 + self.model.restoring()
        } else {
            Vector4::zeros()
        };
        for j in 0..3 {
            let e = reference.v_d[j] - state.nu[j];
            let lim = self.tau_max[j];
            let unsat = p.kp[j] * e + p.ki[j] * self.integral[j] + ff[j];
            // Conditional integration: do not grow the integral while saturated.
            let saturated_same_dir = unsat.abs() >= lim && unsat * e > 0.0;
            if !saturated_same_dir {
                self.integral[j] += dt * e;
            }
            if p.ki[j] > 0.0 {
                let imax = lim / p.ki[j];
                self.integral[j] = self.integral[j].clamp(-imax, imax);
            }
            tau[j] = (p.kp[j] * e + p.ki[j] * self.integral[j] + ff[j]).clamp(-lim, lim);
        }
        // Heading: first-order sliding mode with boundary layer.
        let e_psi = wrap_angle(state.psi - reference.psi_d);
        let e_r = state.r - reference.psi_dot_d;
        let s = e_r + p.lambda * e_psi;
        let m44 = self.model.mass_matrix()[(3, 3)];
        let d_r = self.model.d_linear[3] + self.model.d_quadratic[3] * state.r.abs();
        let sat = (s / p.boundary_layer).clamp(-1.0, 1.0);
        let n = m44 * (reference.psi_ddot_d - p.lambda * e_r) + d_r * state.r
            - p.k_switch * sat
            - p.k_d * s;
        tau[3] = n.clamp(-self.tau_max[3], self.tau_max[3]);
        for t in tau.iter_mut() {
            if !t.is_finite() {
                *t = 0.0;
            }
        }
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_preset_is_pinned() {
        let p = PiSlidingModeParams::default();
        assert_eq!(p, PiSlidingModeParams::lab());
        assert_eq!(p.kp, Vector3::new(60.0, 80.0, 80.0));
        assert_eq!(p.ki, Vector3::new(30.0, 40.0, 40.0));
        assert!(!p.velocity_feedforward);
        assert_eq!(
            (p.lambda, p.k_switch, p.boundary_layer, p.k_d),
            (1.0, 0.5, 0.1, 2.0)
        );
        assert_eq!(p.tau_max, None);
    }
}
