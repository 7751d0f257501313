//! Long-crested waves from a JONSWAP spectrum (paper Sec. 5.1.1; Fossen 2021,
//! Ch. 10.2; DNV-RP-C205 Sec. 3.5.5).
//!
//! **Spectrum.** With `ω_p = 2π/T_p`,
//!
//! ```text
//! S_PM(ω) = 5/16 H_s² ω_p⁴ ω⁻⁵ exp(−5/4 (ω/ω_p)⁻⁴)
//! S(ω)    = A_γ S_PM(ω) γ^{exp(−(ω − ω_p)² / (2 σ² ω_p²))},   A_γ = 1 − 0.287 ln γ,
//! σ = 0.07 for ω ≤ ω_p, 0.09 above
//! ```
//!
//! **Discretisation.** `components` frequencies (default 64) are placed one per
//! equal-width bin of `[0.5 ω_p, 4 ω_p]`, at a random position inside the bin
//! (so the record never repeats), with amplitude `a_i = √(2 S(ω_i) Δω)` and a
//! random phase `φ_i ∈ [0, 2π)`; all draws come from
//! `SimRng::derive(seed, "waves")`. The amplitudes are then scaled so that
//! `Σ a_i²/2 = m_0 = H_s²/16`, i.e. `4√m_0 = H_s` holds exactly for the
//! generated sea (the band holds > 99 % of the JONSWAP energy anyway).
//!
//! **Kinematics.** Linear deep-water waves travelling *towards* `β` (rad, from
//! north, clockwise), wave number `k_i = ω_i²/g`, depth `d = max(z, 0)`:
//!
//! ```text
//! θ_i   = k_i (x cos β + y sin β) − ω_i t + φ_i
//! ζ     = Σ a_i cos θ_i                                   (elevation, up)
//! u_h   = Σ a_i ω_i e^{−k_i d} cos θ_i                    (along β)
//! w     = −Σ a_i ω_i e^{−k_i d} sin θ_i                   (NED z, down)
//! ∂u_h/∂t =  Σ a_i ω_i² e^{−k_i d} sin θ_i
//! ∂w/∂t   =  Σ a_i ω_i² e^{−k_i d} cos θ_i
//! ```
//!
//! Above the mean surface (`z < 0`) the kinematics are those of `z = 0` (no
//! exponential growth).
//!
//! **Displacement.** A water particle whose mean position is the point moves by
//! the time integral of the orbital velocity (linear Airy waves, same decay):
//!
//! ```text
//! ξ_h = −Σ a_i e^{−k_i d} sin θ_i                         (along β)
//! ξ_z = −Σ a_i e^{−k_i d} cos θ_i                         (NED z; −ζ at the surface)
//! ```
//!
//! so that `∂ξ/∂t` is the velocity above ([`Waves::displacement`]; the net pen's
//! vertices follow it, [`crate::net_pen`]). The wave force is App. A's Morison form, applied in
//! [`crate::hydro`].

use nalgebra::Vector3;
use serde::Deserialize;

use crate::rng::SimRng;

/// Gravity for the dispersion relation (m/s²).
pub const G_M_S2: f64 = 9.81;

/// Invalid environment parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaveError {
    /// A parameter out of range.
    #[error("{field} = {value}: expected {expected}")]
    Invalid {
        /// Field name (as in the world file).
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
}

/// JONSWAP wave parameters, as written in a world file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WavesConfig {
    /// Significant wave height `H_s` (m, ≥ 0). Default 0.3 (Sec. 5.1.1).
    #[serde(default = "default_hs")]
    pub hs_m: f64,
    /// Peak period `T_p` (s, > 0). Default 4 (Sec. 5.1.1).
    #[serde(default = "default_tp")]
    pub tp_s: f64,
    /// Direction the waves travel towards (rad, from north, clockwise). Default π/2 (Sec. 5.1.1).
    #[serde(default = "default_direction")]
    pub direction_rad: f64,
    /// Peak-enhancement factor `γ` (1 ≤ γ ≤ 7). Default 3.3.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Number of harmonic components (1 ≤ n ≤ 4096). Default 64.
    #[serde(default = "default_components")]
    pub components: usize,
    /// Seed of the phases and frequencies. Default 0.
    #[serde(default)]
    pub seed: u64,
}

fn default_hs() -> f64 {
    0.3
}
fn default_tp() -> f64 {
    4.0
}
fn default_direction() -> f64 {
    core::f64::consts::FRAC_PI_2
}
fn default_gamma() -> f64 {
    3.3
}
fn default_components() -> usize {
    64
}

impl Default for WavesConfig {
    /// The paper's simulation sea (Sec. 5.1.1): `H_s = 0.3 m`, `T_p = 4 s`, towards 90°,
    /// `γ = 3.3`, 64 components, seed 0.
    fn default() -> Self {
        Self {
            hs_m: default_hs(),
            tp_s: default_tp(),
            direction_rad: default_direction(),
            gamma: default_gamma(),
            components: default_components(),
            seed: 0,
        }
    }
}

impl WavesConfig {
    /// Checks every field's range.
    ///
    /// # Errors
    /// [`WaveError::Invalid`] naming the first bad field.
    pub fn validate(&self) -> Result<(), WaveError> {
        let bad = |field, value, expected| {
            Err(WaveError::Invalid {
                field,
                value,
                expected,
            })
        };
        if !(self.hs_m.is_finite() && self.hs_m >= 0.0) {
            return bad("waves.hs_m", self.hs_m, "a finite height ≥ 0 m");
        }
        if !(self.tp_s.is_finite() && self.tp_s > 0.0) {
            return bad("waves.tp_s", self.tp_s, "a finite period > 0 s");
        }
        if !self.direction_rad.is_finite() {
            return bad(
                "waves.direction_rad",
                self.direction_rad,
                "a finite angle (rad)",
            );
        }
        if !(self.gamma.is_finite() && (1.0..=7.0).contains(&self.gamma)) {
            return bad("waves.gamma", self.gamma, "1 ≤ γ ≤ 7");
        }
        if !(1..=4096).contains(&self.components) {
            return bad(
                "waves.components",
                self.components as f64,
                "between 1 and 4096 components",
            );
        }
        Ok(())
    }
}

/// JONSWAP spectral density `S(ω)` (m²·s/rad) before the final normalisation.
pub fn jonswap(omega: f64, hs_m: f64, tp_s: f64, gamma: f64) -> f64 {
    if !(omega > 0.0 && tp_s > 0.0) {
        return 0.0;
    }
    let wp = core::f64::consts::TAU / tp_s;
    let r = omega / wp;
    let s_pm = 5.0 / 16.0 * hs_m * hs_m * wp.powi(4) * omega.powi(-5) * (-1.25 * r.powi(-4)).exp();
    let sigma = if omega <= wp { 0.07 } else { 0.09 };
    let peak = (-(omega - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
    (1.0 - 0.287 * gamma.ln()) * s_pm * gamma.powf(peak)
}

/// One harmonic wave component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveComponent {
    /// Amplitude `a_i` (m).
    pub amplitude_m: f64,
    /// Circular frequency `ω_i` (rad/s).
    pub omega_rad_s: f64,
    /// Wave number `k_i = ω_i²/g` (rad/m).
    pub wavenumber_rad_m: f64,
    /// Phase `φ_i` (rad).
    pub phase_rad: f64,
}

/// Wave kinematics at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveKinematics {
    /// Surface elevation (m, positive up).
    pub elevation: f64,
    /// Orbital velocity (m/s, world NED).
    pub velocity: Vector3<f64>,
    /// Local acceleration (m/s², world NED).
    pub acceleration: Vector3<f64>,
}

/// A generated JONSWAP sea: deterministic for its seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Waves {
    /// The parameters it was generated from.
    pub config: WavesConfig,
    components: Vec<WaveComponent>,
    cos_dir: f64,
    sin_dir: f64,
}

impl Waves {
    /// Generates the components of `config`.
    ///
    /// # Errors
    /// [`WaveError::Invalid`] for an out-of-range parameter.
    pub fn new(config: &WavesConfig) -> Result<Self, WaveError> {
        config.validate()?;
        let n = config.components;
        let wp = core::f64::consts::TAU / config.tp_s;
        let (w_lo, w_hi) = (0.5 * wp, 4.0 * wp);
        let dw = (w_hi - w_lo) / n as f64;
        let mut rng = SimRng::derive(config.seed, "waves");
        let mut components = Vec::with_capacity(n);
        let mut m0 = 0.0;
        for i in 0..n {
            let omega = w_lo + (i as f64 + rng.uniform()) * dw;
            let phase = rng.uniform_range(0.0, core::f64::consts::TAU);
            let s = jonswap(omega, config.hs_m, config.tp_s, config.gamma);
            let a = (2.0 * s * dw).sqrt();
            m0 += 0.5 * a * a;
            components.push(WaveComponent {
                amplitude_m: a,
                omega_rad_s: omega,
                wavenumber_rad_m: omega * omega / G_M_S2,
                phase_rad: phase,
            });
        }
        // Normalise: Σ a²/2 = H_s²/16.
        let target = config.hs_m * config.hs_m / 16.0;
        let scale = if m0 > 0.0 { (target / m0).sqrt() } else { 0.0 };
        for c in &mut components {
            c.amplitude_m *= scale;
        }
        let (sin_dir, cos_dir) = config.direction_rad.sin_cos();
        Ok(Self {
            config: *config,
            components,
            cos_dir,
            sin_dir,
        })
    }

    /// The generated components.
    pub fn components(&self) -> &[WaveComponent] {
        &self.components
    }

    /// Zeroth spectral moment of the generated sea, `Σ a_i²/2` (m²).
    pub fn m0(&self) -> f64 {
        self.components
            .iter()
            .map(|c| 0.5 * c.amplitude_m * c.amplitude_m)
            .sum()
    }

    /// Surface elevation `ζ` (m, up) at horizontal position `(x, y)` (m, NED) and time `t_s`.
    pub fn elevation(&self, x: f64, y: f64, t_s: f64) -> f64 {
        let along = x * self.cos_dir + y * self.sin_dir;
        self.components
            .iter()
            .map(|c| {
                c.amplitude_m
                    * (c.wavenumber_rad_m * along - c.omega_rad_s * t_s + c.phase_rad).cos()
            })
            .sum()
    }

    /// Displacement (m, world NED) at `t_s` (s) of the water particle whose mean position is
    /// `p_world` (m, NED): the time integral of [`Self::kinematics`]' orbital velocity, with
    /// the same depth decay (module docs, "Displacement"). Zero for non-finite input.
    pub fn displacement(&self, p_world: &Vector3<f64>, t_s: f64) -> Vector3<f64> {
        let along = p_world.x * self.cos_dir + p_world.y * self.sin_dir;
        let depth = if p_world.z.is_finite() {
            p_world.z.max(0.0)
        } else {
            0.0
        };
        let (mut xh, mut xz) = (0.0, 0.0);
        for c in &self.components {
            let theta = c.wavenumber_rad_m * along - c.omega_rad_s * t_s + c.phase_rad;
            let (s, co) = theta.sin_cos();
            let a = c.amplitude_m * (-c.wavenumber_rad_m * depth).exp();
            xh -= a * s;
            xz -= a * co;
        }
        let d = Vector3::new(xh * self.cos_dir, xh * self.sin_dir, xz);
        if d.iter().all(|x| x.is_finite()) {
            d
        } else {
            Vector3::zeros()
        }
    }

    /// Elevation, orbital velocity and local acceleration at `p_world` (m, NED) and `t_s` (s).
    pub fn kinematics(&self, p_world: &Vector3<f64>, t_s: f64) -> WaveKinematics {
        let along = p_world.x * self.cos_dir + p_world.y * self.sin_dir;
        let depth = if p_world.z.is_finite() {
            p_world.z.max(0.0)
        } else {
            0.0
        };
        let (mut zeta, mut uh, mut w, mut duh, mut dw) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for c in &self.components {
            let theta = c.wavenumber_rad_m * along - c.omega_rad_s * t_s + c.phase_rad;
            let (s, co) = theta.sin_cos();
            let decay = (-c.wavenumber_rad_m * depth).exp();
            let aw = c.amplitude_m * c.omega_rad_s * decay;
            zeta += c.amplitude_m * co;
            uh += aw * co;
            w -= aw * s;
            duh += aw * c.omega_rad_s * s;
            dw += aw * c.omega_rad_s * co;
        }
        let k = WaveKinematics {
            elevation: zeta,
            velocity: Vector3::new(uh * self.cos_dir, uh * self.sin_dir, w),
            acceleration: Vector3::new(duh * self.cos_dir, duh * self.sin_dir, dw),
        };
        if k.elevation.is_finite()
            && k.velocity
                .iter()
                .chain(k.acceleration.iter())
                .all(|x| x.is_finite())
        {
            k
        } else {
            WaveKinematics {
                elevation: 0.0,
                velocity: Vector3::zeros(),
                acceleration: Vector3::zeros(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_paper_sea() {
        let c = WavesConfig::default();
        assert_eq!(
            (c.hs_m, c.tp_s, c.gamma, c.components, c.seed),
            (0.3, 4.0, 3.3, 64, 0)
        );
        assert_eq!(c.direction_rad, core::f64::consts::FRAC_PI_2);
        let parsed: WavesConfig = toml::from_str("").unwrap();
        assert_eq!(parsed, c);
        assert!(toml::from_str::<WavesConfig>("height = 1").is_err());
    }

    #[test]
    fn generated_sea_has_the_significant_height() {
        let w = Waves::new(&WavesConfig::default()).unwrap();
        assert!((4.0 * w.m0().sqrt() - 0.3).abs() < 1e-12);
        assert_eq!(w.components().len(), 64);
    }

    #[test]
    fn spectrum_peaks_at_the_peak_frequency() {
        let wp = core::f64::consts::TAU / 4.0;
        let s = |w| jonswap(w, 1.0, 4.0, 3.3);
        assert!(s(wp) > s(0.95 * wp) && s(wp) > s(1.05 * wp));
        assert_eq!(s(0.0), 0.0);
    }

    #[test]
    fn kinematics_decay_with_depth_and_are_consistent() {
        let w = Waves::new(&WavesConfig {
            hs_m: 1.0,
            ..WavesConfig::default()
        })
        .unwrap();
        let p0 = Vector3::new(0.0, 0.0, 0.0);
        let p5 = Vector3::new(0.0, 0.0, 5.0);
        let mut e0 = 0.0;
        let mut e5 = 0.0;
        for i in 0..2000 {
            let t = i as f64 * 0.1;
            e0 += w.kinematics(&p0, t).velocity.norm_squared();
            e5 += w.kinematics(&p5, t).velocity.norm_squared();
        }
        assert!(e5 < 0.5 * e0, "{e5} vs {e0}");
        // Acceleration is the time derivative of velocity (central difference).
        let (t, h) = (12.3, 1e-5);
        let p = Vector3::new(3.0, -2.0, 1.5);
        let fd = (w.kinematics(&p, t + h).velocity - w.kinematics(&p, t - h).velocity) / (2.0 * h);
        assert!((fd - w.kinematics(&p, t).acceleration).norm() < 1e-6);
        // At the surface the vertical velocity is ∂ζ/∂t (up), i.e. −w in NED.
        let dz = (w.elevation(0.0, 0.0, t + h) - w.elevation(0.0, 0.0, t - h)) / (2.0 * h);
        assert!((dz + w.kinematics(&p0, t).velocity.z).abs() < 1e-6);
        // Waves travel towards +y (90°): horizontal velocity has no x part.
        assert!(w.kinematics(&p, t).velocity.x.abs() < 1e-12);
    }

    #[test]
    fn displacement_is_the_integral_of_the_orbital_velocity() {
        // A multi-component sea (64 components by default, H_s = 1 m, towards 30°).
        let w = Waves::new(&WavesConfig {
            hs_m: 1.0,
            direction_rad: 30f64.to_radians(),
            seed: 7,
            ..WavesConfig::default()
        })
        .unwrap();
        assert!(w.components().len() > 1);
        let h = 1e-4;
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for p in [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(3.0, -2.0, 1.5),
            Vector3::new(-40.0, 25.0, 6.0),
            Vector3::new(12.0, 7.0, 14.0),
        ] {
            for i in 0..40 {
                let t = 0.37 * i as f64;
                let fd = (w.displacement(&p, t + h) - w.displacement(&p, t - h)) / (2.0 * h);
                let v = w.kinematics(&p, t).velocity;
                worst = worst.max((fd - v).norm());
                scale = scale.max(v.norm());
            }
        }
        // Central differences are O(h²ω³a) ≈ 1e-8 here; the old `velocity · T_p/2π` was
        // a quarter period off (an error of the order of the velocity itself).
        assert!(
            worst < 1e-6 * scale.max(1.0),
            "|dξ/dt − u| = {worst} (|u| up to {scale})"
        );
        // At the surface the vertical displacement is the elevation (NED: down = −ζ).
        let t = 4.2;
        let zeta = w.elevation(3.0, -2.0, t);
        let d = w.displacement(&Vector3::new(3.0, -2.0, 0.0), t);
        assert!((d.z + zeta).abs() < 1e-12, "{} vs {zeta}", d.z);
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        for bad in [
            WavesConfig {
                hs_m: -1.0,
                ..Default::default()
            },
            WavesConfig {
                tp_s: 0.0,
                ..Default::default()
            },
            WavesConfig {
                gamma: 0.5,
                ..Default::default()
            },
            WavesConfig {
                components: 0,
                ..Default::default()
            },
        ] {
            assert!(Waves::new(&bad).is_err());
        }
    }
}
