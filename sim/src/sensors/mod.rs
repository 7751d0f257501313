//! Simulated sensors with seeded noise, rates, latency and dropouts (paper
//! Sec. 6.1–6.2): USBL position (irregular 2–6 s fixes, outliers), pressure
//! depth, fluxgate compass, DVL velocity (long dropout periods), yaw-rate
//! gyro — producing the `y = [x_usbl, y_usbl, z_pressure, ψ_compass, u_dvl,
//! v_dvl, w_dvl, r_gyro]` of Sec. 6.1 as [`seaband_autopilot::Measurements`]
//! for the EKF — and the zero-order-hold USBL tracker of an obstacle vehicle
//! (Sec. 6.2.3).
//!
//! Latency (issue 10 §1.10): the loop records the truth at the physics rate
//! ([`SensorSuite::record_truth`]); [`SensorSuite::sample_timed`] returns each
//! group of samples with the time it was taken (`t − latency`, interpolated
//! between physics steps), and the loop fuses it at that time with
//! `Ekf::update_at`. [`SensorSuite::sample`] merges the groups for callers that
//! have no latency.
//!
//! All randomness comes from [`crate::rng::SimRng`] streams derived from the
//! run's seed, one per sensor, so a run's noise and dropouts are
//! bit-identical for a seed (tested in `sim/tests/sensors_determinism.rs`).
//!
//! ```
//! use nalgebra::Vector4;
//! use seaband_sim::sensors::{SensorSuite, SensorsConfig, TruthState};
//!
//! let mut suite = SensorSuite::new(&SensorsConfig::default(), 42).unwrap();
//! let truth = TruthState::new(Vector4::new(1.0, 2.0, 3.0, 0.1), Vector4::zeros());
//! let m = suite.sample(0.0, &truth);
//! assert!(m.depth.is_some()); // 10 Hz channels are due at t = 0
//! assert!(m.usbl_xy.is_none()); // the first USBL fix comes after 2–6 s
//! ```

mod config;
mod suite;
mod timing;
mod tracker;

use nalgebra::Vector4;

pub use config::{
    CompassConfig, DepthConfig, DvlConfig, GyroConfig, MAX_LATENCY_S, ObstacleTrackerConfig,
    SensorConfigError, SensorsConfig, UsblConfig,
};
pub use suite::{SensorChannel, SensorFault, SensorStats, SensorSuite, TimedMeasurements};
pub use tracker::{CvFilter, ObstacleTracker, TrackEstimate};

/// The true vehicle state the sensors measure.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TruthState {
    /// `η = [x, y, z, ψ]` (m, rad; world NED).
    pub eta: Vector4<f64>,
    /// `ν = [u, v, w, r]` (m/s, rad/s; body FRD).
    pub nu: Vector4<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_pinned() {
        let c = SensorsConfig::default();
        let u = &c.usbl;
        assert!(u.enabled);
        assert_eq!(
            (
                u.interval_min_s,
                u.interval_max_s,
                u.noise_std_m,
                u.latency_s
            ),
            (2.0, 6.0, 0.5, 0.0)
        );
        assert_eq!(
            (
                u.dropout_probability,
                u.outlier_probability,
                u.outlier_magnitude_m
            ),
            (0.0, 0.0, 20.0)
        );
        assert!(u.outages.is_empty());
        assert_eq!((c.depth.rate_hz, c.depth.noise_std_m), (10.0, 0.02));
        assert_eq!((c.compass.rate_hz, c.compass.noise_std_deg), (10.0, 1.0));
        assert_eq!((c.dvl.rate_hz, c.dvl.noise_std_m_s), (5.0, 0.02));
        assert_eq!((c.dvl.mean_available_s, c.dvl.mean_dropout_s), (None, None));
        assert_eq!(
            (c.gyro.rate_hz, c.gyro.noise_std_rad_s, c.gyro.bias_rad_s),
            (10.0, 0.005, 0.0)
        );
        let o = ObstacleTrackerConfig::default();
        assert_eq!(
            (o.interval_min_s, o.interval_max_s, o.noise_std_m),
            (2.0, 6.0, 0.5)
        );
        assert!(c.validate().is_ok());
    }

    #[test]
    fn parses_toml_and_rejects_unknown_fields_and_bad_values() {
        let c: SensorsConfig = toml::from_str(
            r#"
            [usbl]
            noise_std_m = 1.0
            outages = [[10.0, 70.0]]
            [dvl]
            mean_available_s = 60.0
            mean_dropout_s = 30.0
            "#,
        )
        .unwrap();
        assert_eq!(c.usbl.noise_std_m, 1.0);
        assert_eq!(c.usbl.outages, vec![[10.0, 70.0]]);
        assert_eq!(c.dvl.rate_hz, 5.0);
        assert!(c.validate().is_ok());
        assert!(toml::from_str::<SensorsConfig>("[usbl]\nnoise = 1.0").is_err());
        let bad: SensorsConfig = toml::from_str("[gyro]\nrate_hz = -1.0").unwrap();
        let e = bad.validate().unwrap_err();
        assert_eq!(e.field, "sensors.gyro.rate_hz");
        let bad: SensorsConfig = toml::from_str("[dvl]\nmean_dropout_s = 3.0").unwrap();
        assert!(bad.validate().is_err());
        let bad: SensorsConfig = toml::from_str("[usbl]\noutages = [[5.0, 1.0]]").unwrap();
        assert!(bad.validate().is_err());
    }

    #[test]
    fn rates_latency_and_outages_behave() {
        let mut cfg = SensorsConfig::default();
        cfg.depth.latency_s = 0.5;
        cfg.dvl.outages = vec![[2.0, 4.0]];
        let mut s = SensorSuite::new(&cfg, 1).unwrap();
        let mut depth_n = 0;
        let mut dvl_times = Vec::new();
        let mut usbl_times = Vec::new();
        for k in 0..=600 {
            let t = k as f64 * 0.01;
            // z grows 1 m/s: the latency shows as a 0.5 m lag.
            let truth = TruthState::new(Vector4::new(0.0, 0.0, t, 0.0), Vector4::zeros());
            let m = s.sample(t, &truth);
            if let Some(z) = m.depth {
                depth_n += 1;
                if t >= 1.0 {
                    assert!((z - (t - 0.5)).abs() < 0.1, "latency: z {z} at t {t}");
                }
            }
            if m.dvl_uvw.is_some() {
                dvl_times.push(t);
            }
            if m.usbl_xy.is_some() {
                usbl_times.push(t);
            }
        }
        assert_eq!(depth_n, 61, "10 Hz over 6 s, both ends");
        assert!(dvl_times.iter().all(|t| !(2.0..4.0).contains(t)));
        assert_eq!(dvl_times.len(), 31 - 10);
        for w in usbl_times.windows(2) {
            let dt = w[1] - w[0];
            assert!(
                (2.0 - 0.011..=6.0 + 0.011).contains(&dt),
                "USBL interval {dt}"
            );
        }
        assert_eq!(s.stats().dvl, (21, 10));
    }

    /// Issue 10 §1.10: with the truth recorded at the physics rate (100 Hz) and
    /// samples read at the GNC rate (10 Hz), a 0.25 s latency is 0.25 s — the
    /// sample describes the truth of 0.25 s ago and says so — not rounded up to
    /// the 0.3 s of the GNC tick before, which is what the loop's truth history,
    /// kept only at GNC ticks, gave before the fix.
    #[test]
    fn latency_is_resolved_at_the_physics_rate() {
        let mut cfg = SensorsConfig::default();
        cfg.depth.latency_s = 0.25;
        cfg.depth.noise_std_m = 0.0;
        cfg.usbl.enabled = false;
        let z_at = |t: f64| 2.0 + 0.5 * t;
        let truth =
            |t: f64| TruthState::new(Vector4::new(0.0, 0.0, z_at(t), 0.0), Vector4::zeros());
        let mut fine = SensorSuite::new(&cfg, 1).unwrap();
        let mut checked = 0;
        for k in 0..=300u32 {
            let t = f64::from(k) * 0.01;
            fine.record_truth(t, &truth(t));
            if k % 10 != 0 {
                continue;
            }
            let groups = fine.sample_timed(t);
            if t < 0.5 {
                continue;
            }
            let depth: Vec<_> = groups
                .iter()
                .filter_map(|g| g.measurements.depth.map(|z| (g.taken_s, z)))
                .collect();
            assert_eq!(depth.len(), 1, "one depth sample at t = {t}");
            let (taken, z) = depth[0];
            assert!(
                (taken - (t - 0.25)).abs() < 1e-9,
                "taken at {taken}, t = {t}"
            );
            assert!((z - z_at(t - 0.25)).abs() < 1e-9, "z {z} at t = {t}");
            // The other channels have no latency: a separate group taken now.
            assert!(
                groups
                    .iter()
                    .any(|g| g.taken_s == t && g.measurements.heading.is_some())
            );
            checked += 1;
        }
        assert_eq!(checked, 26);
    }

    #[test]
    fn tracker_holds_the_last_fix() {
        let mut tr = ObstacleTracker::new(&ObstacleTrackerConfig::default(), 3, "o1").unwrap();
        let mut fixes = 0;
        let mut last = None;
        for k in 0..3000 {
            let t = k as f64 * 0.01;
            let p = nalgebra::Vector3::new(t, 0.0, 2.0);
            if let Some(f) = tr.update(t, &p) {
                fixes += 1;
                last = Some(f);
            }
            assert_eq!(tr.position(), last);
        }
        assert!((5..=15).contains(&fixes), "{fixes} fixes in 30 s at 2–6 s");
        assert!(tr.age(30.0).unwrap() <= 6.0 + 1e-9);
    }
}
