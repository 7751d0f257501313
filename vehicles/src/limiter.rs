//! Per-thruster saturation and rate limit (App. A).
//!
//! For thruster `i` at step `k` (time `t_k`), the commanded force `f_i` is first
//! saturated
//!
//! ```text
//! f̄_i = max(f_min, min(f_i, f_max))          (App. A: f_min = −85 N, f_max = 117.5 N)
//! ```
//!
//! then rate limited with `R` (N/s) and `Δt = t_k − t_{k−1}`:
//!
//! ```text
//!         ⎧ y_{k−1} + R Δt   if (f̄_k − y_{k−1})/Δt ≥  R
//! y_k  =  ⎨ y_{k−1} − R Δt   if (f̄_k − y_{k−1})/Δt ≤ −R
//!         ⎩ f̄_k              otherwise
//! ```
//!
//! **Unit of the rate limit.** App. A prints `1.5`. Read literally as 1.5 N/s a
//! thruster would need 78 s to reach 117.5 N, which contradicts the tracking of
//! the paper's Figs. 5, 13 and 15. seaband reads it as **1.5 full scale per
//! second**, `R = 1.5 × 117.5 N/s = 176.25 N/s`, written as an explicit N/s value
//! in `argus_mini.urdf`; [`Thruster::rate_limit_n_per_s`] is always in N/s, so a
//! world can restore the literal reading by setting 1.5.
//!
//! [`Thruster::rate_limit_n_per_s`]: crate::Thruster::rate_limit_n_per_s

use alloc::{vec, vec::Vec};
use nalgebra::DVector;

use crate::VehicleModel;

/// Output of one [`ThrusterLimiter::apply`].
#[derive(Debug, Clone, PartialEq)]
pub struct LimitedThrust {
    /// Forces actually produced, `y_k` (N), one per thruster.
    pub forces: DVector<f64>,
    /// `true` where the command was outside `[f_min, f_max]` and was clipped.
    pub saturated: Vec<bool>,
    /// `true` where the rate limit changed the (saturated) command.
    pub rate_limited: Vec<bool>,
}

impl LimitedThrust {
    /// `true` if any thruster was saturated or rate limited.
    pub fn any_limited(&self) -> bool {
        self.saturated.iter().chain(&self.rate_limited).any(|&b| b)
    }
}

/// Saturation and rate limit of every thruster, with the state `y_{k−1}`.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterLimiter {
    f_min: Vec<f64>,
    f_max: Vec<f64>,
    rate: Vec<Option<f64>>,
    previous: DVector<f64>,
}

impl ThrusterLimiter {
    /// A limiter for the thrusters of `model`, starting from zero force.
    pub fn new(model: &VehicleModel) -> Self {
        let n = model.thrusters.len();
        Self {
            f_min: model.thrusters.iter().map(|t| t.f_min).collect(),
            f_max: model.thrusters.iter().map(|t| t.f_max).collect(),
            rate: model
                .thrusters
                .iter()
                .map(|t| t.rate_limit_n_per_s)
                .collect(),
            previous: DVector::zeros(n),
        }
    }

    /// Overrides every thruster's rate limit (N/s; `None` = unlimited), e.g. the
    /// literal App. A reading `Some(1.5)`.
    pub fn set_rate_limit(&mut self, rate_limit_n_per_s: Option<f64>) {
        for r in &mut self.rate {
            *r = rate_limit_n_per_s;
        }
    }

    /// Number of thrusters.
    pub fn thruster_count(&self) -> usize {
        self.previous.len()
    }

    /// The last output `y_{k−1}` (N).
    pub fn previous(&self) -> &DVector<f64> {
        &self.previous
    }

    /// Resets the state `y_{k−1}` to `forces` (N), clipped to the limits; a
    /// vector of the wrong length resets to zero.
    pub fn reset(&mut self, forces: &DVector<f64>) {
        if forces.len() != self.previous.len() {
            self.previous.fill(0.0);
            return;
        }
        for i in 0..forces.len() {
            let f = if forces[i].is_finite() {
                forces[i]
            } else {
                0.0
            };
            self.previous[i] = f.clamp(self.f_min[i], self.f_max[i]);
        }
    }

    /// Saturates and rate limits `commanded` (N) over a step of `dt` (s).
    ///
    /// A missing entry (shorter vector) or a non-finite one is treated as 0 N.
    /// With `dt ≤ 0` (or non-finite) the output stays at `y_{k−1}` for
    /// rate-limited thrusters.
    pub fn apply(&mut self, commanded: &DVector<f64>, dt: f64) -> LimitedThrust {
        let n = self.previous.len();
        let mut forces = DVector::zeros(n);
        let mut saturated = vec![false; n];
        let mut rate_limited = vec![false; n];
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.0 };
        for i in 0..n {
            let f = commanded
                .get(i)
                .copied()
                .filter(|x| x.is_finite())
                .unwrap_or(0.0);
            let f_bar = f.max(self.f_min[i]).min(self.f_max[i]);
            saturated[i] = f_bar != f;
            let y_prev = self.previous[i];
            let y = match self.rate[i] {
                Some(r) => {
                    let step = r * dt;
                    if f_bar - y_prev >= step && f_bar != y_prev {
                        y_prev + step
                    } else if f_bar - y_prev <= -step && f_bar != y_prev {
                        y_prev - step
                    } else {
                        f_bar
                    }
                }
                None => f_bar,
            };
            rate_limited[i] = y != f_bar;
            forces[i] = y;
        }
        self.previous.copy_from(&forces);
        LimitedThrust {
            forces,
            saturated,
            rate_limited,
        }
    }
}
