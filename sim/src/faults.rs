//! Faults injected into a run (issue 16): the world file's `[[faults]]`, each taking
//! effect at its `t_s`.
//!
//! [`FaultSchedule::apply_due`] is called at every physics step and applies the faults
//! that have come due to the parts of the simulation they break:
//!
//! * `thruster_dead`, `thruster_stuck`, `thruster_degraded` →
//!   [`ThrusterSystem::fail`]: the plant's thruster really fails, and the vehicle's
//!   allocator learns of it (as from ESC telemetry) and, with fault-tolerant allocation
//!   on, re-allocates over the working thrusters;
//! * `sensor_bias`, `sensor_frozen`, `usbl_outliers`, `dvl_loss` →
//!   [`SensorSuite::inject`] (no effect when the vehicle navigates on the truth);
//! * `current_step` → the physics' [`Environment`] current.
//!
//! Each applied fault returns one line of text, which the loop emits as a `fault` event
//! (the recording's log) and records in the metrics
//! ([`crate::metrics::RunMetrics::faults`]).

use seaband_autopilot::ThrusterHealth;

use crate::environment::Environment;
use crate::scenario::{Fault, FaultEntry};
use crate::sensors::{SensorChannel, SensorFault, SensorSuite};
use crate::thrusters::ThrusterSystem;

/// The world's faults, in time order, and which have been applied.
#[derive(Debug, Clone, Default)]
pub struct FaultSchedule {
    entries: Vec<FaultEntry>,
    next: usize,
}

/// One applied fault.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedFault {
    /// The fault's `kind` as written in the world file.
    pub kind: &'static str,
    /// What happened, for the event log and the metrics.
    pub text: String,
}

impl FaultSchedule {
    /// A schedule of `entries` (sorted by `t_s` here; equal times keep their order).
    pub fn new(entries: &[FaultEntry]) -> Self {
        let mut entries = entries.to_vec();
        entries.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Self { entries, next: 0 }
    }

    /// `true` when no fault is left to apply.
    pub fn is_done(&self) -> bool {
        self.next >= self.entries.len()
    }

    /// Applies every fault with `t_s ≤ t` (s) not applied yet and returns what each did.
    pub fn apply_due(
        &mut self,
        t: f64,
        thrusters: &mut ThrusterSystem,
        mut sensors: Option<&mut SensorSuite>,
        environment: &mut Environment,
    ) -> Vec<AppliedFault> {
        let mut out = Vec::new();
        while let Some(entry) = self.entries.get(self.next) {
            // Within a nanosecond: `t` is `k · dt` and need not hit `t_s` exactly.
            if entry.t_s > t + 1e-9 {
                break;
            }
            self.next += 1;
            let text = apply(
                &entry.fault,
                entry.t_s,
                thrusters,
                sensors.as_deref_mut(),
                environment,
            );
            out.push(AppliedFault {
                kind: entry.fault.kind(),
                text,
            });
        }
        out
    }
}

fn apply(
    fault: &Fault,
    t_s: f64,
    thrusters: &mut ThrusterSystem,
    sensors: Option<&mut SensorSuite>,
    environment: &mut Environment,
) -> String {
    let thruster = |thrusters: &mut ThrusterSystem, j: usize, health: ThrusterHealth, what| {
        let before = thrusters.envelope().copied();
        if let Err(e) = thrusters.fail(j, health) {
            return format!("thruster {j} fault not applied: {e}");
        }
        let alloc = if thrusters.fault_tolerant() {
            "fault-tolerant allocation over the working thrusters"
        } else {
            "fault-tolerant allocation off: still allocated as if healthy"
        };
        match (before, thrusters.envelope()) {
            (Some(b), Some(a)) => format!(
                "thruster {j} {what}; {alloc}; envelope X [{:.0}, {:.0}] → [{:.0}, {:.0}] N, \
                 Z [{:.0}, {:.0}] → [{:.0}, {:.0}] N{}",
                b.min[0],
                b.max[0],
                a.min[0],
                a.max[0],
                b.min[2],
                b.max[2],
                a.min[2],
                a.max[2],
                if a.hover_feasible {
                    ""
                } else {
                    "; τ = 0 is not achievable: the vehicle cannot hold still"
                }
            ),
            _ => format!("thruster {j} {what}; {alloc}"),
        }
    };
    let sensor = |sensors: Option<&mut SensorSuite>, f: SensorFault, what: String| match sensors {
        Some(s) => {
            s.inject(f);
            what
        }
        None => format!("{what} (no effect: the vehicle navigates on the truth)"),
    };
    let until = |d: Option<f64>| d.map_or(f64::INFINITY, |d| t_s + d);
    let for_how_long = |d: Option<f64>| match d {
        Some(d) => format!("for {d:.1} s"),
        None => "for the rest of the run".to_string(),
    };
    match fault {
        Fault::ThrusterDead { thruster: j } => {
            thruster(thrusters, *j, ThrusterHealth::Dead, "dead".to_string())
        }
        Fault::ThrusterStuck {
            thruster: j,
            force_n,
        } => thruster(
            thrusters,
            *j,
            ThrusterHealth::Stuck { force_n: *force_n },
            format!("stuck at {force_n:.2} N"),
        ),
        Fault::ThrusterDegraded {
            thruster: j,
            fraction,
        } => thruster(
            thrusters,
            *j,
            ThrusterHealth::Degraded {
                fraction: *fraction,
            },
            format!("degraded to {:.0} % of its limits", fraction * 100.0),
        ),
        Fault::SensorBias { sensor: name, bias } => {
            let Some(channel) = SensorChannel::from_name(name) else {
                return format!("unknown sensor `{name}`: fault not applied");
            };
            let mut b = [0.0; 3];
            for (k, v) in bias.iter().take(3).enumerate() {
                b[k] = if channel == SensorChannel::Compass {
                    v.to_radians()
                } else {
                    *v
                };
            }
            sensor(
                sensors,
                SensorFault::Bias { channel, bias: b },
                format!("{name} bias {bias:?}"),
            )
        }
        Fault::SensorFrozen {
            sensor: name,
            duration_s,
        } => {
            let Some(channel) = SensorChannel::from_name(name) else {
                return format!("unknown sensor `{name}`: fault not applied");
            };
            sensor(
                sensors,
                SensorFault::Frozen {
                    channel,
                    until_s: until(*duration_s),
                },
                format!("{name} output frozen {}", for_how_long(*duration_s)),
            )
        }
        Fault::UsblOutliers {
            duration_s,
            magnitude_m,
            probability,
        } => {
            let q = probability.unwrap_or(1.0);
            sensor(
                sensors,
                SensorFault::UsblOutliers {
                    until_s: t_s + duration_s,
                    magnitude_m: *magnitude_m,
                    probability: q,
                },
                format!(
                    "USBL outlier burst for {duration_s:.1} s ({magnitude_m:.1} m, p = {q:.2})"
                ),
            )
        }
        Fault::DvlLoss { duration_s } => sensor(
            sensors,
            SensorFault::DvlLoss {
                until_s: until(*duration_s),
            },
            format!("DVL lost {}", for_how_long(*duration_s)),
        ),
        Fault::CurrentStep {
            speed_m_s,
            direction_deg,
        } => {
            let c = &mut environment.current;
            let text = format!(
                "current {:.2} m/s towards {:.0}° → {speed_m_s:.2} m/s towards {direction_deg:.0}°",
                c.speed_m_s,
                c.direction_rad.to_degrees()
            );
            c.speed_m_s = *speed_m_s;
            c.direction_rad = direction_deg.to_radians();
            text
        }
    }
}
