//! The autopilot's view of the vehicle model: the estimator's and the
//! controllers' `M̂, D̂(ν), Ĉ(ν), ĝ` are a **nominal**
//! [`seaband_vehicles::VehicleModel`] that their user supplies. In
//! simulation it is made from the simulator's model (Sec. 6.2: "chosen
//! similar to the simulation model parameters") with the errors of
//! [`ModelPerturbation`], since neither a real EKF nor a real controller has
//! the true plant (issue 10 §1.7). Which perturbation a run uses is decided
//! by the crate that builds the GNC loop, not here.

use nalgebra::{DMatrix, Vector4};
use seaband_vehicles::VehicleModel;

use crate::error::{AutopilotError, check_positive};

/// Multiplicative errors applied to a model (all `1.0` = the true model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelPerturbation {
    /// Scale of the added-mass diagonal `M_A` per DOF `[u, v, w, r]` (−). Default `1`.
    pub added_mass_scale: Vector4<f64>,
    /// Scale of the linear damping per DOF (−). Default `1`.
    pub linear_damping_scale: Vector4<f64>,
    /// Scale of the quadratic damping per DOF (−). Default `1`.
    pub quadratic_damping_scale: Vector4<f64>,
    /// Error added to the buoyancy `B` (N). Default `0`.
    pub buoyancy_offset_n: f64,
}

impl Default for ModelPerturbation {
    fn default() -> Self {
        Self {
            added_mass_scale: Vector4::repeat(1.0),
            linear_damping_scale: Vector4::repeat(1.0),
            quadratic_damping_scale: Vector4::repeat(1.0),
            buoyancy_offset_n: 0.0,
        }
    }
}

impl ModelPerturbation {
    /// A typical identification error: added mass +20 %, linear damping −15 %,
    /// quadratic damping +10 %, buoyancy +0.5 N.
    pub fn typical() -> Self {
        Self {
            added_mass_scale: Vector4::repeat(1.2),
            linear_damping_scale: Vector4::repeat(0.85),
            quadratic_damping_scale: Vector4::repeat(1.1),
            buoyancy_offset_n: 0.5,
        }
    }

    /// Returns a copy of `model` with these errors applied.
    pub fn apply(&self, model: &VehicleModel) -> Result<VehicleModel, AutopilotError> {
        check_positive(
            "ModelPerturbation.added_mass_scale",
            self.added_mass_scale.as_slice(),
        )?;
        check_positive(
            "ModelPerturbation.linear_damping_scale",
            self.linear_damping_scale.as_slice(),
        )?;
        check_positive(
            "ModelPerturbation.quadratic_damping_scale",
            self.quadratic_damping_scale.as_slice(),
        )?;
        if !self.buoyancy_offset_n.is_finite() {
            return Err(AutopilotError::InvalidParameter {
                field: "ModelPerturbation.buoyancy_offset_n",
                reason: "must be finite".into(),
            });
        }
        let mut m = model.clone();
        for i in 0..4 {
            m.m_a[(i, i)] *= self.added_mass_scale[i];
        }
        m.d_linear = m.d_linear.component_mul(&self.linear_damping_scale);
        m.d_quadratic = m.d_quadratic.component_mul(&self.quadratic_damping_scale);
        m.buoyancy_n += self.buoyancy_offset_n;
        Ok(m)
    }
}

/// Checks that `model` is usable: finite entries, `M` symmetric positive definite.
pub fn check_model(model: &VehicleModel) -> Result<(), AutopilotError> {
    let m = model.mass_matrix();
    let finite = m.iter().all(|x| x.is_finite())
        && model.d_linear.iter().all(|x| x.is_finite() && *x >= 0.0)
        && model.d_quadratic.iter().all(|x| x.is_finite() && *x >= 0.0)
        && model.weight_n.is_finite()
        && model.buoyancy_n.is_finite();
    if !finite {
        return Err(AutopilotError::Model(
            "non-finite or negative model entries".into(),
        ));
    }
    if m.cholesky().is_none() {
        return Err(AutopilotError::Model(
            "mass matrix M = M_RB + M_A is not positive definite".into(),
        ));
    }
    Ok(())
}

/// Largest generalised force per axis `[X, Y, Z, N]` (N, N·m) that the
/// thrusters can produce alone on that axis, in both directions, through the
/// pseudo-inverse allocation `f = Bᵀ(BBᵀ)⁻¹τ` of App. A with the thrusters'
/// saturation limits `f_min, f_max`. For the Argus Mini this is
/// about `4 cos 35° · 85 N ≈ 278 N` in surge (tested).
///
/// Returns `f64::INFINITY` for an axis whose thrusters are unlimited and an
/// error if there are no thrusters or `BBᵀ` is singular (an axis not actuated).
pub fn axis_force_limits(model: &VehicleModel) -> Result<Vector4<f64>, AutopilotError> {
    if model.thrusters.is_empty() {
        return Err(AutopilotError::Model("no thrusters".into()));
    }
    let b: DMatrix<f64> = model.allocation_matrix();
    let bbt = &b * b.transpose();
    let inv = bbt
        .try_inverse()
        .ok_or_else(|| AutopilotError::Model("B Bᵀ is singular (under-actuated)".into()))?;
    let pinv = b.transpose() * inv;
    let mut out = Vector4::zeros();
    for axis in 0..4 {
        let mut s_max = f64::INFINITY;
        for (j, t) in model.thrusters.iter().enumerate() {
            let fj = pinv[(j, axis)];
            if fj.abs() < 1e-12 {
                continue;
            }
            // +s along the axis needs f_j = fj s; −s needs −fj s.
            for dir in [1.0, -1.0] {
                let f = fj * dir;
                let lim = if f > 0.0 { t.f_max / f } else { t.f_min / f };
                if lim.is_finite() && lim >= 0.0 {
                    s_max = s_max.min(lim);
                }
            }
        }
        out[axis] = s_max;
    }
    Ok(out)
}

/// `n(ν) = C(ν)ν + D(ν)ν + g`: everything of Eq. (1) except `M ν̇` and the forces.
pub fn nonlinear_terms(model: &VehicleModel, nu: &Vector4<f64>) -> Vector4<f64> {
    model.coriolis(nu) * nu + model.damping(nu) * nu + model.restoring()
}

#[cfg(test)]
mod tests {
    use super::*;
    use seaband_vehicles::{Allocator, builtin};

    #[test]
    fn perturbation_default_is_identity_and_typical_is_pinned() {
        let d = ModelPerturbation::default();
        assert_eq!(d.added_mass_scale, Vector4::repeat(1.0));
        assert_eq!(d.linear_damping_scale, Vector4::repeat(1.0));
        assert_eq!(d.quadratic_damping_scale, Vector4::repeat(1.0));
        assert_eq!(d.buoyancy_offset_n, 0.0);
        let m = builtin::argus_mini();
        assert_eq!(d.apply(&m).unwrap(), m);
        let t = ModelPerturbation::typical().apply(&m).unwrap();
        assert!((t.m_a[(0, 0)] - 54.0 * 1.2).abs() < 1e-9);
        assert!((t.d_linear[0] - 250.0 * 0.85).abs() < 1e-9);
        assert!((t.d_quadratic[3] - 75.0 * 1.1).abs() < 1e-9);
        assert!((t.buoyancy_n - m.buoyancy_n - 0.5).abs() < 1e-12);
        let bad = ModelPerturbation {
            added_mass_scale: Vector4::new(1.0, 0.0, 1.0, 1.0),
            ..Default::default()
        };
        assert!(bad.apply(&m).is_err());
    }

    #[test]
    fn axis_limits_are_tight_for_both_vehicles() {
        for m in [builtin::argus_mini(), builtin::bluerov2()] {
            let lim = axis_force_limits(&m).unwrap();
            let alloc = Allocator::new(&m).unwrap();
            for axis in 0..4 {
                assert!(lim[axis].is_finite() && lim[axis] > 0.0);
                for dir in [1.0, -1.0] {
                    let mut tau = Vector4::zeros();
                    tau[axis] = dir * lim[axis];
                    let f = alloc.allocate(&tau);
                    let mut at_bound = false;
                    for (j, t) in m.thrusters.iter().enumerate() {
                        assert!(f[j] <= t.f_max + 1e-9 && f[j] >= t.f_min - 1e-9);
                        at_bound |= (f[j] - t.f_max).abs() < 1e-6 || (f[j] - t.f_min).abs() < 1e-6;
                    }
                    // Tight in at least one of the two directions.
                    if dir < 0.0 {
                        let mut tau_p = Vector4::zeros();
                        tau_p[axis] = lim[axis];
                        let fp = alloc.allocate(&tau_p);
                        let at_bound_p = m.thrusters.iter().enumerate().any(|(j, t)| {
                            (fp[j] - t.f_max).abs() < 1e-6 || (fp[j] - t.f_min).abs() < 1e-6
                        });
                        assert!(at_bound || at_bound_p, "{}: axis {axis} not tight", m.name);
                    }
                }
            }
        }
        // Argus surge: the four horizontal thrusters at 35° share the force and
        // reverse thrust (−85 N) binds: ≈ 4 · cos 35° · 85 N.
        let argus = axis_force_limits(&builtin::argus_mini()).unwrap();
        let hand = 4.0 * 35f64.to_radians().cos() * 85.0;
        assert!(
            (argus[0] - hand).abs() / hand < 0.05,
            "{} vs {hand}",
            argus[0]
        );
    }
}
