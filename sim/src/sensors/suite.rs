//! The vehicle's sensor suite: USBL, pressure depth, compass, DVL, gyro.

use nalgebra::Vector4;
use seaband_autopilot::{Measurements, wrap_angle};

use crate::rng::SimRng;

use super::TruthState;
use super::config::{SensorConfigError, SensorsConfig};
use super::timing::{Availability, Schedule, TruthBuffer};

/// Counters of what the suite produced (for tests and run summaries).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SensorStats {
    /// USBL fixes delivered (including outliers).
    pub usbl_fixes: u64,
    /// Delivered USBL fixes that were outliers.
    pub usbl_outliers: u64,
    /// USBL fixes lost (dropout or outage).
    pub usbl_lost: u64,
    /// Depth samples delivered / lost.
    pub depth: (u64, u64),
    /// Compass samples delivered / lost.
    pub compass: (u64, u64),
    /// DVL samples delivered / lost.
    pub dvl: (u64, u64),
    /// Gyro samples delivered / lost.
    pub gyro: (u64, u64),
}

#[derive(Debug, Clone)]
struct Channel {
    enabled: bool,
    schedule: Schedule,
    availability: Availability,
    rng: SimRng,
    latency: f64,
}

impl Channel {
    fn new(
        seed: u64,
        stream: &str,
        enabled: bool,
        schedule: Schedule,
        latency: f64,
        dropout: f64,
        outages: &[[f64; 2]],
        burst: Option<(f64, f64)>,
    ) -> Self {
        let mut rng = SimRng::derive(seed, stream);
        let availability = Availability::new(dropout, outages, burst, &mut rng);
        Self {
            enabled,
            schedule,
            availability,
            rng,
            latency,
        }
    }

    /// `Some(delivered)` if a sample is due at `t`.
    fn poll(&mut self, t: f64) -> Option<bool> {
        if !self.enabled || !self.schedule.due(t, &mut self.rng) {
            return None;
        }
        Some(self.availability.delivered(t, &mut self.rng))
    }
}

/// The simulated on-board sensors, each with its own seeded noise stream
/// (`SimRng::derive(seed, "usbl")`, `"depth"`, `"compass"`, `"dvl"`,
/// `"gyro"`), rate, latency and dropouts, as configured in the world file.
///
/// Call [`SensorSuite::sample`] at every GNC step with the true state; it
/// returns the channels due at that time (others `None`). Noise is drawn for
/// every due sample whether or not it is then lost, so changing a dropout
/// setting does not shift the noise of the samples that remain.
#[derive(Debug, Clone)]
pub struct SensorSuite {
    config: SensorsConfig,
    truth: TruthBuffer,
    usbl: Channel,
    depth: Channel,
    compass: Channel,
    dvl: Channel,
    gyro: Channel,
    stats: SensorStats,
    last_usbl_outlier: bool,
    seed: u64,
    faults: Faults,
}

/// A sensor of the suite, as a fault names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorChannel {
    /// USBL position fix `[x, y]`.
    Usbl,
    /// Pressure depth.
    Depth,
    /// Compass heading.
    Compass,
    /// DVL velocity `[u, v, w]`.
    Dvl,
    /// Yaw-rate gyro.
    Gyro,
}

impl SensorChannel {
    /// The channel called `name` in a world file (`usbl`, `depth`, `compass`, `dvl`, `gyro`).
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "usbl" => Self::Usbl,
            "depth" => Self::Depth,
            "compass" => Self::Compass,
            "dvl" => Self::Dvl,
            "gyro" => Self::Gyro,
            _ => return None,
        })
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// A sensor fault (issue 16), injected with [`SensorSuite::inject`] at the time it
/// takes effect. Times are absolute (simulated s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorFault {
    /// From now on, `bias` is added to the channel's output (replacing an earlier
    /// bias fault): USBL `[x, y]` (m), depth `[z]` (m), compass `[ψ]` (rad), DVL
    /// `[u, v, w]` (m/s), gyro `[r]` (rad/s); unused components are ignored.
    Bias {
        /// The sensor.
        channel: SensorChannel,
        /// The bias, per component.
        bias: [f64; 3],
    },
    /// Until `until_s`, the channel keeps delivering (at its rate, with its dropouts)
    /// the last value it delivered before the fault.
    Frozen {
        /// The sensor.
        channel: SensorChannel,
        /// End of the freeze (s; `f64::INFINITY` for the rest of the run).
        until_s: f64,
    },
    /// Until `until_s`, each delivered USBL fix is an outlier of `magnitude_m` (m, in
    /// the direction the fix's own draw gives) with probability `probability`, drawn
    /// from a separate stream so that the noise of the other fixes does not shift.
    UsblOutliers {
        /// End of the burst (s).
        until_s: f64,
        /// Horizontal offset of an outlier (m).
        magnitude_m: f64,
        /// Chance that a fix in the burst is an outlier, in `[0, 1]`.
        probability: f64,
    },
    /// Until `until_s`, the DVL delivers nothing (its samples count as lost).
    DvlLoss {
        /// End of the loss (s; `f64::INFINITY` for the rest of the run).
        until_s: f64,
    },
}

/// The faults in effect, per channel.
#[derive(Debug, Clone)]
struct Faults {
    bias: [[f64; 3]; 5],
    frozen_until: [f64; 5],
    /// Last delivered output per channel (the value a freeze holds).
    last: [Option<[f64; 3]>; 5],
    /// A freeze holds this value (set when the freeze starts).
    held: [Option<[f64; 3]>; 5],
    usbl_burst: Option<(f64, f64, f64)>,
    burst_rng: SimRng,
    dvl_lost_until: f64,
}

impl Faults {
    fn new(seed: u64) -> Self {
        Self {
            bias: [[0.0; 3]; 5],
            frozen_until: [f64::NEG_INFINITY; 5],
            last: [None; 5],
            held: [None; 5],
            usbl_burst: None,
            burst_rng: SimRng::derive(seed, "usbl-outlier-burst"),
            dvl_lost_until: f64::NEG_INFINITY,
        }
    }

    /// The output of `channel` at `t` for the fault-free value `v`: biased, or the
    /// held value while frozen.
    fn output(&mut self, channel: SensorChannel, t: f64, v: [f64; 3]) -> [f64; 3] {
        let i = channel.index();
        let b = self.bias[i];
        let biased = [v[0] + b[0], v[1] + b[1], v[2] + b[2]];
        if t < self.frozen_until[i]
            && let Some(h) = self.held[i]
        {
            return h;
        }
        self.last[i] = Some(biased);
        biased
    }
}

impl SensorSuite {
    /// A suite for `config` (validated) and the run's `seed`.
    pub fn new(config: &SensorsConfig, seed: u64) -> Result<Self, SensorConfigError> {
        config.validate()?;
        let c = config;
        let burst = match (c.dvl.mean_available_s, c.dvl.mean_dropout_s) {
            (Some(a), Some(d)) => Some((a, d)),
            _ => None,
        };
        Ok(Self {
            truth: TruthBuffer::new(c.max_latency_s()),
            usbl: Channel::new(
                seed,
                "usbl",
                c.usbl.enabled,
                Schedule::irregular(c.usbl.interval_min_s, c.usbl.interval_max_s),
                c.usbl.latency_s,
                c.usbl.dropout_probability,
                &c.usbl.outages,
                None,
            ),
            depth: Channel::new(
                seed,
                "depth",
                c.depth.enabled,
                Schedule::periodic(c.depth.rate_hz),
                c.depth.latency_s,
                c.depth.dropout_probability,
                &c.depth.outages,
                None,
            ),
            compass: Channel::new(
                seed,
                "compass",
                c.compass.enabled,
                Schedule::periodic(c.compass.rate_hz),
                c.compass.latency_s,
                c.compass.dropout_probability,
                &c.compass.outages,
                None,
            ),
            dvl: Channel::new(
                seed,
                "dvl",
                c.dvl.enabled,
                Schedule::periodic(c.dvl.rate_hz),
                c.dvl.latency_s,
                c.dvl.dropout_probability,
                &c.dvl.outages,
                burst,
            ),
            gyro: Channel::new(
                seed,
                "gyro",
                c.gyro.enabled,
                Schedule::periodic(c.gyro.rate_hz),
                c.gyro.latency_s,
                c.gyro.dropout_probability,
                &c.gyro.outages,
                None,
            ),
            config: config.clone(),
            stats: SensorStats::default(),
            last_usbl_outlier: false,
            seed,
            faults: Faults::new(seed),
        })
    }

    /// Injects a sensor fault that takes effect from now on (issue 16).
    pub fn inject(&mut self, fault: SensorFault) {
        let f = &mut self.faults;
        match fault {
            SensorFault::Bias { channel, bias } => f.bias[channel.index()] = bias,
            SensorFault::Frozen { channel, until_s } => {
                let i = channel.index();
                f.frozen_until[i] = until_s;
                f.held[i] = f.last[i];
            }
            SensorFault::UsblOutliers {
                until_s,
                magnitude_m,
                probability,
            } => f.usbl_burst = Some((until_s, magnitude_m, probability)),
            SensorFault::DvlLoss { until_s } => f.dvl_lost_until = until_s,
        }
    }

    /// The run's seed the suite was made with.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The configuration.
    pub fn config(&self) -> &SensorsConfig {
        &self.config
    }

    /// Counters so far.
    pub fn stats(&self) -> &SensorStats {
        &self.stats
    }

    /// `true` if the last delivered USBL fix was an outlier.
    pub fn last_usbl_was_outlier(&self) -> bool {
        self.last_usbl_outlier
    }

    /// Records the true state at time `t` (s) for the latency history. Call it
    /// at the physics rate (every step), with non-decreasing `t`, so that a
    /// latency is resolved to the physics step (and interpolated within it)
    /// rather than rounded up to a GNC step.
    pub fn record_truth(&mut self, t: f64, truth: &TruthState) {
        self.truth.push(t, *truth);
    }

    /// The measurements that arrive at time `t` (s), each group with the time
    /// it was taken (`t − latency`, the truth it describes), oldest first;
    /// channels with the same latency share a group. The truth comes from
    /// [`Self::record_truth`], which must have been called at `t` already.
    /// Call with non-decreasing `t`.
    pub fn sample_timed(&mut self, t: f64) -> Vec<TimedMeasurements> {
        let mut out: Vec<TimedMeasurements> = Vec::new();
        let mut put = |taken_s: f64, f: &mut dyn FnMut(&mut Measurements)| {
            let k = match out.iter().position(|g| g.taken_s == taken_s) {
                Some(k) => k,
                None => {
                    out.push(TimedMeasurements {
                        taken_s,
                        measurements: Measurements::default(),
                    });
                    out.len() - 1
                }
            };
            f(&mut out[k].measurements);
        };
        let cfg = &self.config;

        if let Some(delivered) = self.usbl.poll(t) {
            let s = self.truth.sample(t, self.usbl.latency);
            let rng = &mut self.usbl.rng;
            let nx = cfg.usbl.noise_std_m * rng.normal();
            let ny = cfg.usbl.noise_std_m * rng.normal();
            let mut outlier = rng.chance(cfg.usbl.outlier_probability);
            let dir = rng.uniform_range(0.0, core::f64::consts::TAU);
            let mut magnitude = cfg.usbl.outlier_magnitude_m;
            match s {
                Some((taken, s)) if delivered => {
                    let faults = &mut self.faults;
                    if let Some((until, mag, q)) = faults.usbl_burst
                        && t < until
                        && faults.burst_rng.chance(q)
                    {
                        outlier = true;
                        magnitude = mag;
                    }
                    let (mut x, mut y) = (s.eta[0] + nx, s.eta[1] + ny);
                    if outlier {
                        x += magnitude * dir.cos();
                        y += magnitude * dir.sin();
                        self.stats.usbl_outliers += 1;
                    }
                    self.last_usbl_outlier = outlier;
                    let [x, y, _] = faults.output(SensorChannel::Usbl, t, [x, y, 0.0]);
                    put(taken, &mut |m| m.usbl_xy = Some([x, y]));
                    self.stats.usbl_fixes += 1;
                }
                _ => self.stats.usbl_lost += 1,
            }
        }
        if let Some(delivered) = self.depth.poll(t) {
            let s = self.truth.sample(t, self.depth.latency);
            let n = cfg.depth.noise_std_m * self.depth.rng.normal();
            let delivered = delivered && s.is_some();
            count(&mut self.stats.depth, delivered);
            if let (true, Some((taken, s))) = (delivered, s) {
                let [z, ..] = self
                    .faults
                    .output(SensorChannel::Depth, t, [s.eta[2] + n, 0.0, 0.0]);
                put(taken, &mut |m| m.depth = Some(z));
            }
        }
        if let Some(delivered) = self.compass.poll(t) {
            let s = self.truth.sample(t, self.compass.latency);
            let n = cfg.compass.noise_std_deg.to_radians() * self.compass.rng.normal();
            let delivered = delivered && s.is_some();
            count(&mut self.stats.compass, delivered);
            if let (true, Some((taken, s))) = (delivered, s) {
                let [psi, ..] =
                    self.faults
                        .output(SensorChannel::Compass, t, [s.eta[3] + n, 0.0, 0.0]);
                put(taken, &mut |m| m.heading = Some(wrap_angle(psi)));
            }
        }
        if let Some(delivered) = self.dvl.poll(t) {
            let s = self.truth.sample(t, self.dvl.latency);
            let sd = cfg.dvl.noise_std_m_s;
            let rng = &mut self.dvl.rng;
            let n = [sd * rng.normal(), sd * rng.normal(), sd * rng.normal()];
            let delivered = delivered && s.is_some() && t >= self.faults.dvl_lost_until;
            count(&mut self.stats.dvl, delivered);
            if let (true, Some((taken, s))) = (delivered, s) {
                let uvw = self.faults.output(
                    SensorChannel::Dvl,
                    t,
                    [s.nu[0] + n[0], s.nu[1] + n[1], s.nu[2] + n[2]],
                );
                put(taken, &mut |m| m.dvl_uvw = Some(uvw));
            }
        }
        if let Some(delivered) = self.gyro.poll(t) {
            let s = self.truth.sample(t, self.gyro.latency);
            let n = cfg.gyro.noise_std_rad_s * self.gyro.rng.normal();
            let delivered = delivered && s.is_some();
            count(&mut self.stats.gyro, delivered);
            if let (true, Some((taken, s))) = (delivered, s) {
                let [r, ..] = self.faults.output(
                    SensorChannel::Gyro,
                    t,
                    [s.nu[3] + cfg.gyro.bias_rad_s + n, 0.0, 0.0],
                );
                put(taken, &mut |m| m.gyro_r = Some(r));
            }
        }
        out.sort_by(|a, b| a.taken_s.total_cmp(&b.taken_s));
        out
    }

    /// The measurements due at time `t` (s) for the true state `truth`, all
    /// channels in one group whatever their latency: [`Self::record_truth`]
    /// then [`Self::sample_timed`], without the times. A filter that fuses
    /// this as current treats late samples as if they were fresh; for
    /// latency use [`Self::sample_timed`] and fuse each group at its time.
    /// Call with non-decreasing `t`.
    pub fn sample(&mut self, t: f64, truth: &TruthState) -> Measurements {
        self.record_truth(t, truth);
        self.sample_timed(t)
            .iter()
            .fold(Measurements::default(), |m, g| m.or(g.measurements))
    }
}

/// Measurements all taken at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedMeasurements {
    /// When the measured truth held (s): the arrival time minus the latency.
    pub taken_s: f64,
    /// The channels taken then.
    pub measurements: Measurements,
}

fn count(c: &mut (u64, u64), delivered: bool) {
    if delivered {
        c.0 += 1;
    } else {
        c.1 += 1;
    }
}

impl TruthState {
    /// A state from `η` and `ν`.
    pub fn new(eta: Vector4<f64>, nu: Vector4<f64>) -> Self {
        Self { eta, nu }
    }
}

#[cfg(test)]
mod fault_tests {
    use super::*;

    fn run(suite: &mut SensorSuite, from: f64, to: f64) -> Vec<(f64, Measurements)> {
        let mut out = Vec::new();
        let mut k = (from * 10.0).round() as u64;
        while (k as f64) / 10.0 < to {
            let t = k as f64 / 10.0;
            let truth = TruthState::new(
                Vector4::new(t * 0.1, 2.0, 3.0 + 0.01 * t, 0.2),
                Vector4::new(0.1, 0.0, 0.01, 0.0),
            );
            out.push((t, suite.sample(t, &truth)));
            k += 1;
        }
        out
    }

    #[test]
    fn dvl_loss_bias_and_freeze_act_from_their_time_only() {
        let cfg = SensorsConfig::default();
        let mut clean = SensorSuite::new(&cfg, 7).unwrap();
        let mut faulty = SensorSuite::new(&cfg, 7).unwrap();
        let a = run(&mut clean, 0.0, 10.0);
        let b = run(&mut faulty, 0.0, 10.0);
        assert_eq!(a, b, "no fault injected: identical");
        faulty.inject(SensorFault::DvlLoss { until_s: 20.0 });
        faulty.inject(SensorFault::Bias {
            channel: SensorChannel::Depth,
            bias: [0.5, 0.0, 0.0],
        });
        faulty.inject(SensorFault::Frozen {
            channel: SensorChannel::Compass,
            until_s: f64::INFINITY,
        });
        let a = run(&mut clean, 10.0, 30.0);
        let b = run(&mut faulty, 10.0, 30.0);
        let frozen = b.iter().find_map(|(_, m)| m.heading).unwrap();
        let mut moved = false;
        for ((t, ma), (_, mb)) in a.iter().zip(&b) {
            if *t < 20.0 {
                assert!(mb.dvl_uvw.is_none(), "DVL lost at {t}");
            } else {
                assert_eq!(ma.dvl_uvw, mb.dvl_uvw, "DVL back at {t}");
            }
            if let (Some(za), Some(zb)) = (ma.depth, mb.depth) {
                assert!((zb - za - 0.5).abs() < 1e-12, "depth bias at {t}");
            }
            if let Some(h) = mb.heading {
                assert_eq!(h, frozen, "compass frozen at {t}");
                moved |= ma.heading != Some(h);
            }
        }
        assert!(moved, "the clean compass is noisy, the frozen one is not");
        assert!(a.iter().any(|(_, m)| m.usbl_xy.is_some()));
        // The other channels' noise is untouched by the faults.
        for ((_, ma), (_, mb)) in a.iter().zip(&b) {
            assert_eq!(ma.usbl_xy, mb.usbl_xy);
            assert_eq!(ma.gyro_r, mb.gyro_r);
        }
    }

    #[test]
    fn a_usbl_outlier_burst_offsets_every_fix_inside_it() {
        let cfg = SensorsConfig::default();
        let mut clean = SensorSuite::new(&cfg, 3).unwrap();
        let mut faulty = SensorSuite::new(&cfg, 3).unwrap();
        faulty.inject(SensorFault::UsblOutliers {
            until_s: 60.0,
            magnitude_m: 5.0,
            probability: 1.0,
        });
        let a = run(&mut clean, 0.0, 90.0);
        let b = run(&mut faulty, 0.0, 90.0);
        let mut inside = 0;
        for ((t, ma), (_, mb)) in a.iter().zip(&b) {
            if let (Some(pa), Some(pb)) = (ma.usbl_xy, mb.usbl_xy) {
                let d = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
                if *t < 60.0 {
                    inside += 1;
                    // 5 m off the clean fix, or |5 − m₀| when the clean fix was itself
                    // an outlier of magnitude m₀ (same direction draw).
                    assert!(d > 0.0, "fix at {t} not offset");
                } else if *t >= 60.0 {
                    assert_eq!(d, 0.0, "fix at {t} after the burst");
                }
            }
        }
        assert!(inside >= 5, "{inside} fixes in the burst");
        assert!(faulty.stats().usbl_outliers >= inside);
    }
}
