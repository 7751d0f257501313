//! USBL tracking of an obstacle vehicle (Sec. 6.2.3: the intercepting BlueROV2 carried a
//! second transponder and had no state estimator).
//!
//! The paper held the last fix until the next one (a zero-order hold on position). That
//! gives the planner no velocity, so the velocity-aware band of issue 12 could not predict
//! a tracked obstacle. Each tracker now runs a small **constant-velocity Kalman filter**
//! on its fixes ([`CvFilter`], one per axis): state `[p, v]`, white-noise acceleration of
//! spectral density `q` ([`ACCELERATION_PSD`]), measurement variance the fix noise `σ²`.
//! The fixes come at irregular intervals (2–6 s by default) and sometimes not at all; a
//! Kalman filter takes each interval as it comes, which fixed-gain alpha-beta filters do
//! not. Between fixes the planner sees the constant-velocity prediction from the last fix,
//! `p̂ + v̂ (t − t_fix)`, with the velocity `v̂` ([`ObstacleTracker::estimate`]). The held
//! fix itself stays available ([`ObstacleTracker::position`]).

use nalgebra::Vector3;

use crate::rng::SimRng;

use super::TruthState;
use super::config::{ObstacleTrackerConfig, SensorConfigError};
use super::timing::{Availability, Schedule, TruthBuffer};
use nalgebra::Vector4;

/// Spectral density of the obstacle's acceleration in the tracker's constant-velocity
/// model (m²/s³, per axis). 0.002 m²/s³ lets the velocity drift by about
/// √(0.002 · 4 s) ≈ 0.09 m/s between two fixes 4 s apart: a small ROV turning or
/// changing speed (the BlueROV2 of Sec. 6.2.3 moves at 0.1–0.2 m/s).
pub const ACCELERATION_PSD: f64 = 0.002;

/// Prior standard deviation of the velocity at the first fix (m/s): an obstacle vehicle
/// no faster than about 1 m/s.
pub const INITIAL_VELOCITY_STD: f64 = 0.5;

/// A constant-velocity Kalman filter of one coordinate: state `[p, v]`, covariance `P`.
///
/// Prediction over `dt`: `F = [[1, dt], [0, 1]]`, `Q = q [[dt³/3, dt²/2], [dt²/2, dt]]`
/// (white-noise acceleration); update with a position fix `z` of variance `r`:
/// `K = P Hᵀ / (H P Hᵀ + r)`, `H = [1, 0]`, Joseph-free form (scalar innovation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvFilter {
    /// Time of the state (s).
    pub t: f64,
    /// Position (m).
    pub p: f64,
    /// Velocity (m/s).
    pub v: f64,
    /// Covariance `[[P_pp, P_pv], [P_pv, P_vv]]`.
    pub cov: [[f64; 2]; 2],
}

impl CvFilter {
    /// The filter after its first fix `z` (variance `r`) at `t`: velocity 0 with
    /// variance `v0²`.
    pub fn new(t: f64, z: f64, r: f64, v0: f64) -> Self {
        Self {
            t,
            p: z,
            v: 0.0,
            cov: [[r, 0.0], [0.0, v0 * v0]],
        }
    }

    /// Propagates to `t` (no-op for `t ≤ self.t`) and fuses the fix `z` of variance `r`,
    /// with acceleration spectral density `q`.
    pub fn update(&mut self, t: f64, z: f64, r: f64, q: f64) {
        let dt = (t - self.t).max(0.0);
        let [[a, b], [_, d]] = self.cov;
        // P ← F P Fᵀ + Q.
        let pp = a + 2.0 * dt * b + dt * dt * d + q * dt.powi(3) / 3.0;
        let pv = b + dt * d + q * dt * dt / 2.0;
        let vv = d + q * dt;
        self.p += self.v * dt;
        self.t = t;
        // Scalar innovation.
        let s = pp + r;
        let (kp, kv) = (pp / s, pv / s);
        let e = z - self.p;
        self.p += kp * e;
        self.v += kv * e;
        self.cov = [
            [(1.0 - kp) * pp, (1.0 - kp) * pv],
            [(1.0 - kp) * pv, vv - kv * pv],
        ];
    }

    /// The constant-velocity prediction of the position at `t` (m).
    pub fn position_at(&self, t: f64) -> f64 {
        self.p + self.v * (t - self.t)
    }

    /// Standard deviation of the velocity (m/s).
    pub fn velocity_std(&self) -> f64 {
        self.cov[1][1].max(0.0).sqrt()
    }
}

/// What a tracker estimates of its obstacle at some time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackEstimate {
    /// Position predicted to the asked time (m, NED).
    pub position: Vector3<f64>,
    /// Velocity (m/s, NED).
    pub velocity: Vector3<f64>,
    /// Largest standard deviation of the velocity over the three axes (m/s).
    pub velocity_std: f64,
}

/// USBL tracker of one obstacle: irregular noisy fixes, a constant-velocity filter.
#[derive(Debug, Clone)]
pub struct ObstacleTracker {
    config: ObstacleTrackerConfig,
    rng: SimRng,
    schedule: Schedule,
    availability: Availability,
    truth: TruthBuffer,
    held: Option<(f64, Vector3<f64>)>,
    filter: Option<[CvFilter; 3]>,
}

impl ObstacleTracker {
    /// A tracker; its noise stream is `SimRng::derive(seed, "obstacle_usbl/<name>")`.
    pub fn new(
        config: &ObstacleTrackerConfig,
        seed: u64,
        name: &str,
    ) -> Result<Self, SensorConfigError> {
        config.validate()?;
        let mut rng = SimRng::derive(seed, &format!("obstacle_usbl/{name}"));
        let availability =
            Availability::new(config.dropout_probability, &config.outages, None, &mut rng);
        Ok(Self {
            schedule: Schedule::irregular(config.interval_min_s, config.interval_max_s),
            truth: TruthBuffer::new(config.latency_s),
            config: config.clone(),
            rng,
            availability,
            held: None,
            filter: None,
        })
    }

    /// Feeds the obstacle's true position (m, NED) at time `t` (s); returns
    /// the new fix if one arrived now (and fuses it into the filter).
    pub fn update(&mut self, t: f64, true_position: &Vector3<f64>) -> Option<Vector3<f64>> {
        let p4 = Vector4::new(true_position.x, true_position.y, true_position.z, 0.0);
        self.truth.push(t, TruthState::new(p4, Vector4::zeros()));
        if !self.schedule.due(t, &mut self.rng) {
            return None;
        }
        let delivered = self.availability.delivered(t, &mut self.rng);
        let sd = self.config.noise_std_m;
        let n = Vector3::new(
            sd * self.rng.normal(),
            sd * self.rng.normal(),
            sd * self.rng.normal(),
        );
        if !delivered {
            return None;
        }
        let s = self.truth.at(t, self.config.latency_s)?;
        let fix = Vector3::new(s.eta[0], s.eta[1], s.eta[2]) + n;
        self.held = Some((t, fix));
        self.fuse(t - self.config.latency_s, &fix);
        Some(fix)
    }

    /// Fuses a fix describing time `t_fix` into the filter.
    fn fuse(&mut self, t_fix: f64, fix: &Vector3<f64>) {
        // A zero noise still needs a positive variance for the first fix's covariance.
        let r = self.config.noise_std_m.powi(2).max(1e-12);
        match &mut self.filter {
            None => {
                self.filter = Some(core::array::from_fn(|i| {
                    CvFilter::new(t_fix, fix[i], r, INITIAL_VELOCITY_STD)
                }));
            }
            Some(f) => {
                for (i, axis) in f.iter_mut().enumerate() {
                    axis.update(t_fix, fix[i], r, ACCELERATION_PSD);
                }
            }
        }
    }

    /// The held position (m, NED): the last fix, or `None` before the first.
    pub fn position(&self) -> Option<Vector3<f64>> {
        self.held.map(|(_, p)| p)
    }

    /// The filter's estimate at `t`: position predicted at constant velocity from the last
    /// fix, velocity and its uncertainty. `None` before the first fix. After only one fix
    /// the velocity is 0 (its prior), with standard deviation `INITIAL_VELOCITY_STD` (0.5 m/s).
    pub fn estimate(&self, t: f64) -> Option<TrackEstimate> {
        let f = self.filter.as_ref()?;
        Some(TrackEstimate {
            position: Vector3::from_fn(|i, _| f[i].position_at(t)),
            velocity: Vector3::from_fn(|i, _| f[i].v),
            velocity_std: f.iter().map(CvFilter::velocity_std).fold(0.0, f64::max),
        })
    }

    /// Age of the held fix at time `t` (s).
    pub fn age(&self, t: f64) -> Option<f64> {
        self.held.map(|(t0, _)| t - t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noise-free fixes of a target at constant velocity, at irregular intervals: the
    /// filter's velocity converges on the target's and its prediction between fixes is
    /// the target's position.
    #[test]
    fn converges_on_a_constant_velocity_target() {
        let (p0, v) = (3.0, -0.3);
        let mut f = CvFilter::new(0.0, p0, 0.25, INITIAL_VELOCITY_STD);
        let mut t = 0.0;
        for k in 0..60 {
            t += 2.0 + (k % 5) as f64; // 2-6 s
            f.update(t, p0 + v * t, 0.25, ACCELERATION_PSD);
        }
        assert!((f.v - v).abs() < 1e-3, "v̂ = {}", f.v);
        assert!((f.position_at(t + 3.0) - (p0 + v * (t + 3.0))).abs() < 5e-3);
        // Steady state with σ = 0.5 m fixes every 2-6 s and q = 0.002 m²/s³: σ_v ≈ 0.1 m/s.
        assert!(f.velocity_std() < 0.15, "σ_v = {}", f.velocity_std());
    }

    /// The whole tracker on a target crossing at 0.2 m/s with the default 0.5 m fix noise:
    /// after 120 s its velocity error is within a few of its own standard deviations,
    /// and far below the 0.2 m/s a zero-order hold implies (velocity 0).
    #[test]
    fn the_tracker_estimates_the_velocity_of_a_crossing_target() {
        let cfg = ObstacleTrackerConfig::default();
        let mut tr = ObstacleTracker::new(&cfg, 7, "o").unwrap();
        let v = Vector3::new(0.2, -0.1, 0.0);
        let mut t = 0.0;
        while t < 120.0 {
            tr.update(t, &(Vector3::new(1.0, 2.0, 3.0) + v * t));
            t += 0.1;
        }
        let e = tr.estimate(t).unwrap();
        let err = (e.velocity - v).norm();
        assert!(
            err < 0.08,
            "velocity error {err} m/s, σ_v {}",
            e.velocity_std
        );
        assert!(
            err < 4.0 * e.velocity_std * 3f64.sqrt(),
            "{err} vs σ_v {}",
            e.velocity_std
        );
        let p_err = (e.position - (Vector3::new(1.0, 2.0, 3.0) + v * t)).norm();
        assert!(p_err < 1.0, "position error {p_err} m");
    }

    /// A still target under noise (σ = 0.5 m, fixes every 2-6 s, 2 h): the velocity
    /// estimate stays bounded (never beyond 0.3 m/s, its RMS a few cm/s) and the
    /// covariance stays positive and bounded.
    #[test]
    fn bounded_under_noise() {
        let cfg = ObstacleTrackerConfig::default();
        let mut tr = ObstacleTracker::new(&cfg, 11, "still").unwrap();
        let p = Vector3::new(5.0, -4.0, 2.0);
        let (mut t, mut worst, mut sum2, mut n) = (0.0, 0.0_f64, 0.0, 0u32);
        while t < 7200.0 {
            if tr.update(t, &p).is_some() {
                let e = tr.estimate(t).unwrap();
                if t > 60.0 {
                    worst = worst.max(e.velocity.norm());
                    sum2 += e.velocity.norm_squared();
                    n += 1;
                }
                assert!(e.velocity_std.is_finite() && e.velocity_std > 0.0);
                assert!(e.velocity_std <= INITIAL_VELOCITY_STD);
            }
            t += 0.1;
        }
        let rms = (sum2 / n as f64).sqrt();
        assert!(n > 1000, "{n} fixes");
        assert!(worst < 0.3, "largest |v̂| {worst} m/s");
        assert!(rms < 0.1, "RMS |v̂| {rms} m/s");
        let f = tr.filter.unwrap();
        for a in f {
            let [[pp, pv], [_, vv]] = a.cov;
            assert!(
                pp > 0.0 && vv > 0.0 && pp * vv - pv * pv > 0.0,
                "{:?}",
                a.cov
            );
            assert!(pp < 0.25, "P_pp {pp} above the fix variance");
        }
    }
}
