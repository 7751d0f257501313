//! Reference models (Fossen 2021, Ch. 12.1): smooth, rate-limited references
//! `v_d, v̇_d` and `ψ_d, ψ̇_d, ψ̈_d` for the controllers of Sec. 4.2, from the
//! step-like set-points of the guidance law (Eq. 23–26).
//!
//! * [`VelocityReference`]: per axis a mass–damper–spring
//!   `v̈_d + 2ζω v̇_d + ω² v_d = ω² v_r` with `|v̇_d| ≤ a_max`.
//! * [`HeadingReference`]: the third-order filter (Fossen Eq. 12.12)
//!   `ψ_d⁽³⁾ + (2ζ+1)ω ψ̈_d + (2ζ+1)ω² ψ̇_d + ω³ ψ_d = ω³ ψ_r` with
//!   `|ψ̇_d| ≤ r_max` and `|ψ̈_d| ≤ ṙ_max`. The target is unwrapped onto the
//!   branch of the current `ψ_d`, so a change 350° → 10° turns +20°.
//!
//! Both integrate with semi-implicit Euler sub-steps of at most
//! [`MAX_SUBSTEP_S`], so their behaviour does not depend on the caller's rate.

use nalgebra::Vector3;

use crate::angle::{unwrap_towards, wrap_angle};
use crate::error::{AutopilotError, check_dt, check_positive};
use crate::math;

/// Largest internal integration step of the reference models (s).
pub const MAX_SUBSTEP_S: f64 = 0.01;

/// Parameters of [`VelocityReference`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityReferenceParams {
    /// Natural frequency `ω` per axis `[u, v, w]` (rad/s). Default `[0.8, 0.8, 0.8]`.
    pub omega: Vector3<f64>,
    /// Relative damping `ζ` per axis (−). Default `[1, 1, 1]` (critically damped, no overshoot).
    pub zeta: Vector3<f64>,
    /// Acceleration limit `|v̇_d| ≤ a_max` per axis (m/s²). Default `[0.1, 0.1, 0.1]`.
    pub accel_max: Vector3<f64>,
    /// Speed limit `|v_d| ≤ v_max` per axis (m/s). Default `[1.0, 1.0, 1.0]`.
    pub speed_max: Vector3<f64>,
}

impl Default for VelocityReferenceParams {
    fn default() -> Self {
        Self {
            omega: Vector3::repeat(0.8),
            zeta: Vector3::repeat(1.0),
            accel_max: Vector3::repeat(0.1),
            speed_max: Vector3::repeat(1.0),
        }
    }
}

impl VelocityReferenceParams {
    /// Checks that all entries are finite and positive.
    pub fn validate(&self) -> Result<(), AutopilotError> {
        check_positive("VelocityReferenceParams.omega", self.omega.as_slice())?;
        check_positive("VelocityReferenceParams.zeta", self.zeta.as_slice())?;
        check_positive(
            "VelocityReferenceParams.accel_max",
            self.accel_max.as_slice(),
        )?;
        check_positive(
            "VelocityReferenceParams.speed_max",
            self.speed_max.as_slice(),
        )
    }
}

/// Second-order velocity reference filter with saturated acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityReference {
    params: VelocityReferenceParams,
    v_d: Vector3<f64>,
    a_d: Vector3<f64>,
}

impl VelocityReference {
    /// A filter at rest at `v_d = 0`.
    pub fn new(params: VelocityReferenceParams) -> Result<Self, AutopilotError> {
        params.validate()?;
        Ok(Self {
            params,
            v_d: Vector3::zeros(),
            a_d: Vector3::zeros(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &VelocityReferenceParams {
        &self.params
    }

    /// Restarts the filter at `v_d = v0` (m/s) with zero acceleration
    /// (e.g. at the measured velocity when the controller is engaged).
    pub fn reset(&mut self, v0: Vector3<f64>) {
        self.v_d = v0.map(|x| if x.is_finite() { x } else { 0.0 });
        self.a_d = Vector3::zeros();
    }

    /// Current `(v_d, v̇_d)` (m/s, m/s²).
    pub fn output(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.v_d, self.a_d)
    }

    /// Advances by `dt` (s) towards the set-point `target` (m/s) and returns
    /// `(v_d, v̇_d)`. Non-finite target entries hold the previous reference.
    pub fn update(
        &mut self,
        dt: f64,
        target: &Vector3<f64>,
    ) -> Result<(Vector3<f64>, Vector3<f64>), AutopilotError> {
        check_dt(dt)?;
        let p = &self.params;
        let n = math::ceil(dt / MAX_SUBSTEP_S).max(1.0);
        let h = dt / n;
        for _ in 0..(n as usize) {
            for i in 0..3 {
                let vmax = p.speed_max[i];
                let r = if target[i].is_finite() {
                    target[i].clamp(-vmax, vmax)
                } else {
                    self.v_d[i]
                };
                let w = p.omega[i];
                let jerk = w * w * (r - self.v_d[i]) - 2.0 * p.zeta[i] * w * self.a_d[i];
                let amax = p.accel_max[i];
                self.a_d[i] = (self.a_d[i] + h * jerk).clamp(-amax, amax);
                self.v_d[i] = (self.v_d[i] + h * self.a_d[i]).clamp(-vmax, vmax);
                if self.v_d[i].abs() >= vmax && self.a_d[i] * self.v_d[i] > 0.0 {
                    self.a_d[i] = 0.0;
                }
            }
        }
        Ok(self.output())
    }
}

/// Parameters of [`HeadingReference`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingReferenceParams {
    /// Natural frequency `ω` (rad/s). Default `0.5`.
    pub omega: f64,
    /// Relative damping `ζ` (−). Default `1.0`.
    pub zeta: f64,
    /// Yaw-rate limit `|ψ̇_d| ≤ r_max` (rad/s). Default `0.2` (≈ 11.5°/s).
    pub rate_max: f64,
    /// Yaw-acceleration limit `|ψ̈_d| ≤ ṙ_max` (rad/s²). Default `0.1`.
    pub accel_max: f64,
}

impl Default for HeadingReferenceParams {
    fn default() -> Self {
        Self {
            omega: 0.5,
            zeta: 1.0,
            rate_max: 0.2,
            accel_max: 0.1,
        }
    }
}

impl HeadingReferenceParams {
    /// Checks that all entries are finite and positive.
    pub fn validate(&self) -> Result<(), AutopilotError> {
        check_positive(
            "HeadingReferenceParams",
            &[self.omega, self.zeta, self.rate_max, self.accel_max],
        )
    }
}

/// Third-order heading reference filter with saturated rate and acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingReference {
    params: HeadingReferenceParams,
    /// ψ_d on a continuous (unwrapped) branch.
    psi: f64,
    rate: f64,
    accel: f64,
}

impl HeadingReference {
    /// A filter at rest at `ψ_d = psi0` (rad).
    pub fn new(params: HeadingReferenceParams, psi0: f64) -> Result<Self, AutopilotError> {
        params.validate()?;
        Ok(Self {
            params,
            psi: wrap_angle(psi0),
            rate: 0.0,
            accel: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &HeadingReferenceParams {
        &self.params
    }

    /// Restarts at `ψ_d = psi0` (rad) at rest.
    pub fn reset(&mut self, psi0: f64) {
        self.psi = wrap_angle(psi0);
        self.rate = 0.0;
        self.accel = 0.0;
    }

    /// Current `(ψ_d, ψ̇_d, ψ̈_d)`, with `ψ_d` wrapped to `(−π, π]`.
    pub fn output(&self) -> (f64, f64, f64) {
        (wrap_angle(self.psi), self.rate, self.accel)
    }

    /// Advances by `dt` (s) towards the heading set-point `target` (rad, any
    /// branch; the shortest turn is taken) and returns `(ψ_d, ψ̇_d, ψ̈_d)`.
    /// A non-finite target holds the current reference.
    pub fn update(&mut self, dt: f64, target: f64) -> Result<(f64, f64, f64), AutopilotError> {
        check_dt(dt)?;
        let p = self.params;
        let n = math::ceil(dt / MAX_SUBSTEP_S).max(1.0);
        let h = dt / n;
        let w = p.omega;
        let k = 2.0 * p.zeta + 1.0;
        for _ in 0..(n as usize) {
            let r = if target.is_finite() {
                unwrap_towards(self.psi, target)
            } else {
                self.psi
            };
            let jerk = w * w * w * (r - self.psi) - k * w * self.accel - k * w * w * self.rate;
            self.accel = (self.accel + h * jerk).clamp(-p.accel_max, p.accel_max);
            self.rate += h * self.accel;
            if self.rate.abs() >= p.rate_max {
                self.rate = self.rate.clamp(-p.rate_max, p.rate_max);
                if self.accel * self.rate > 0.0 {
                    self.accel = 0.0;
                }
            }
            self.psi += h * self.rate;
        }
        // Keep the internal branch bounded without changing the output.
        if self.psi.abs() > 4.0 * core::f64::consts::PI {
            self.psi = wrap_angle(self.psi);
        }
        Ok(self.output())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_pinned() {
        let v = VelocityReferenceParams::default();
        assert_eq!(v.omega, Vector3::repeat(0.8));
        assert_eq!(v.zeta, Vector3::repeat(1.0));
        assert_eq!(v.accel_max, Vector3::repeat(0.1));
        assert_eq!(v.speed_max, Vector3::repeat(1.0));
        let h = HeadingReferenceParams::default();
        assert_eq!(
            (h.omega, h.zeta, h.rate_max, h.accel_max),
            (0.5, 1.0, 0.2, 0.1)
        );
    }

    #[test]
    fn velocity_reference_converges_without_overshoot_and_respects_accel_limit() {
        let mut f = VelocityReference::new(VelocityReferenceParams::default()).unwrap();
        let target = Vector3::new(0.25, -0.1, 0.0);
        let mut max_u: f64 = 0.0;
        for _ in 0..300 {
            let (v, a) = f.update(0.1, &target).unwrap();
            assert!(a.abs().max() <= 0.1 + 1e-12);
            max_u = max_u.max(v.x);
        }
        let (v, a) = f.output();
        assert!((v - target).norm() < 1e-4, "{v}");
        assert!(a.norm() < 1e-4);
        assert!(
            max_u <= 0.25 + 1e-9,
            "critically damped: no overshoot, got {max_u}"
        );
    }

    #[test]
    fn velocity_reference_linear_response_matches_closed_form() {
        // Small step (accel limit inactive): v_d(t) = r (1 − (1 + ωt) e^{−ωt}).
        let mut f = VelocityReference::new(VelocityReferenceParams::default()).unwrap();
        let r = 0.01;
        for _ in 0..20 {
            f.update(0.1, &Vector3::new(r, 0.0, 0.0)).unwrap();
        }
        let t: f64 = 2.0;
        let w = 0.8;
        let expected = r * (1.0 - (1.0 + w * t) * (-w * t).exp());
        let (v, _) = f.output();
        assert!(
            (v.x - expected).abs() < 2e-4 * r / 0.01,
            "{} vs {expected}",
            v.x
        );
    }

    #[test]
    fn heading_reference_takes_short_way_and_respects_rate_limit() {
        let mut f =
            HeadingReference::new(HeadingReferenceParams::default(), 350f64.to_radians()).unwrap();
        let mut min_rate: f64 = 0.0;
        for _ in 0..600 {
            let (_, rate, acc) = f.update(0.05, 10f64.to_radians()).unwrap();
            assert!(rate.abs() <= 0.2 + 1e-12 && acc.abs() <= 0.1 + 1e-12);
            min_rate = min_rate.min(rate);
        }
        let (psi, rate, _) = f.output();
        assert!(
            min_rate >= -1e-9,
            "turned the long way: min rate {min_rate}"
        );
        assert!((wrap_angle(psi - 10f64.to_radians())).abs() < 1e-3, "{psi}");
        assert!(rate.abs() < 1e-4);
    }

    #[test]
    fn rejects_bad_params_and_dt() {
        let p = VelocityReferenceParams {
            omega: Vector3::new(1.0, f64::NAN, 1.0),
            ..Default::default()
        };
        assert!(VelocityReference::new(p).is_err());
        let mut f = HeadingReference::new(HeadingReferenceParams::default(), 0.0).unwrap();
        assert!(f.update(0.0, 1.0).is_err());
        assert!(f.update(f64::NAN, 1.0).is_err());
        let (psi, _, _) = f.update(0.1, f64::NAN).unwrap();
        assert_eq!(psi, 0.0);
    }
}
