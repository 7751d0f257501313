//! Ocean current (paper Sec. 2, App. A; Sec. 5.1.1: 0.1 m/s towards 90°).
//!
//! A uniform, constant current of speed `V_c` (m/s) flowing *towards* the
//! direction `β_c` (rad, from north, clockwise, i.e. NED azimuth):
//! `v_c = V_c [cos β_c, sin β_c, 0]` in the world frame. Two ways of putting
//! it into Eq. (1) are offered ([`CurrentModel`]):
//!
//! * [`CurrentModel::AppendixA`] (default): the paper's independent force
//!   `τ_c = C(ν_c) ν_c + D(ν_c) ν_c` with App. A's printed `C`, i.e.
//!   `−C_A(ν_c) ν_c + D(ν_c) ν_c` with the Fossen-signed `C` of the rest of seaband
//!   (see [`crate::hydro`], "Environment forces"), `ν_c` the current velocity in the
//!   body frame. On a vehicle at rest it is the relative-velocity force below. The vehicle's own `C(ν)ν + D(ν)ν` stays in terms of the
//!   absolute velocity, which is what the paper estimates and controls.
//! * [`CurrentModel::RelativeVelocity`]: Fossen's (2021, Ch. 10.3) relative-
//!   velocity form, `M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g
//!   = τ` with `ν_r = ν − ν_c`, written as the `τ_current` that turns Eq. (1)
//!   into it (see [`crate::hydro`]). Wave orbital velocity is part of `ν_c` there.
//!
//! Both give the same steady state for a vehicle with its heading held: it
//! drifts at the current's velocity.

use nalgebra::Vector3;
use serde::Deserialize;

use super::waves::WaveError;

/// How the current enters Eq. (1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurrentModel {
    /// `τ_c = C(ν_c)ν_c + D(ν_c)ν_c` (App. A, its printed `C`: `−C_A(ν_c)ν_c + D(ν_c)ν_c`
    /// with Fossen's). Default.
    #[default]
    AppendixA,
    /// Relative-velocity form `ν_r = ν − ν_c` (Fossen 2021, Ch. 10.3).
    RelativeVelocity,
}

/// A uniform, constant ocean current.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Current {
    /// Speed `V_c` (m/s, ≥ 0). Default 0 (no current); the paper's Sec. 5.1.1 uses 0.1.
    #[serde(default)]
    pub speed_m_s: f64,
    /// Direction the current flows *towards* (rad, from north, clockwise). Default 0
    /// (towards north); the paper's Sec. 5.1.1 uses 90° = π/2 (towards east).
    #[serde(default)]
    pub direction_rad: f64,
    /// How the current enters Eq. (1). Default [`CurrentModel::AppendixA`].
    #[serde(default)]
    pub model: CurrentModel,
}

impl Current {
    /// The paper's simulation current (Sec. 5.1.1): 0.1 m/s towards 90°.
    pub fn simulation() -> Self {
        Self {
            speed_m_s: 0.1,
            direction_rad: core::f64::consts::FRAC_PI_2,
            model: CurrentModel::AppendixA,
        }
    }

    /// Checks that speed and direction are finite and the speed ≥ 0.
    ///
    /// # Errors
    /// [`WaveError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), WaveError> {
        if !(self.speed_m_s.is_finite() && self.speed_m_s >= 0.0) {
            return Err(WaveError::Invalid {
                field: "current.speed_m_s",
                value: self.speed_m_s,
                expected: "a finite speed ≥ 0 m/s",
            });
        }
        if !self.direction_rad.is_finite() {
            return Err(WaveError::Invalid {
                field: "current.direction_rad",
                value: self.direction_rad,
                expected: "a finite angle (rad)",
            });
        }
        Ok(())
    }

    /// Current velocity in the world frame (m/s, NED); zero if invalid.
    pub fn velocity_world(&self) -> Vector3<f64> {
        if self.validate().is_err() {
            return Vector3::zeros();
        }
        let (s, c) = self.direction_rad.sin_cos();
        Vector3::new(self.speed_m_s * c, self.speed_m_s * s, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_documented() {
        let c = Current::default();
        assert_eq!(c.speed_m_s, 0.0);
        assert_eq!(c.direction_rad, 0.0);
        assert_eq!(c.model, CurrentModel::AppendixA);
        assert_eq!(c.velocity_world(), Vector3::zeros());
    }

    #[test]
    fn direction_is_towards_clockwise_from_north() {
        let v = Current::simulation().velocity_world();
        assert!(v.x.abs() < 1e-15 && (v.y - 0.1).abs() < 1e-15 && v.z == 0.0);
        let c: Current = toml::from_str(
            "speed_m_s = 0.5\ndirection_rad = 3.141592653589793\nmodel = \"relative_velocity\"",
        )
        .unwrap();
        assert!((c.velocity_world().x + 0.5).abs() < 1e-12);
        assert_eq!(c.model, CurrentModel::RelativeVelocity);
        assert!(toml::from_str::<Current>("speed = 1").is_err());
    }
}
