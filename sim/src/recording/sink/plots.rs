//! The time-series plots: velocities and heading (reference and response), clearances,
//! thrusters, planner timing and band size, and the EKF's estimates with ±2σ.

use rerun::EntityPath;

use super::RerunSink;
use crate::recording::colors::{self, Rgba};
use crate::recording::paths;
use crate::recording::series::{SeriesId, SeriesSet, line_style};
use crate::telemetry::{Scene, Snapshot};

/// Unwraps an angle series (rad): adds the multiple of 2π that keeps each
/// sample within π of the previous one.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct Unwrap {
    last: Option<f64>,
    offset: f64,
}

impl Unwrap {
    pub(super) fn next(&mut self, raw: f64) -> f64 {
        if !raw.is_finite() {
            return raw;
        }
        if let Some(last) = self.last {
            let d = raw - last;
            if d > std::f64::consts::PI {
                self.offset -= std::f64::consts::TAU;
            } else if d < -std::f64::consts::PI {
                self.offset += std::f64::consts::TAU;
            }
        }
        self.last = Some(raw);
        raw + self.offset
    }
}

/// Series ids of the plots of item 3 of the issue.
#[derive(Debug, Default)]
pub(super) struct Plots {
    u: [SeriesId; 2],
    v: [SeriesId; 2],
    w: [SeriesId; 2],
    psi: [SeriesId; 2],
    clearance: Vec<SeriesId>,
    d_safe: SeriesId,
    seafloor: Option<SeriesId>,
    thrusters: Vec<[SeriesId; 2]>,
    pub(super) ekf: Vec<(&'static str, [SeriesId; 4])>,
    update_time: SeriesId,
    bubbles: SeriesId,
}

impl RerunSink {
    pub(super) fn create_plots(&mut self, scene: &Scene) {
        let rec = self.rec.clone();
        let s = &mut self.series;
        let pair = |s: &mut SeriesSet, base: EntityPath| -> [SeriesId; 2] {
            [
                s.add(
                    &rec,
                    base.join(&EntityPath::from("reference")),
                    &line_style("reference", colors::REFERENCE, 1.5),
                ),
                s.add(
                    &rec,
                    base.join(&EntityPath::from("response")),
                    &line_style("response", colors::RESPONSE, 1.5),
                ),
            ]
        };
        self.plots.u = pair(s, paths::join(paths::VELOCITY, &["u"]));
        self.plots.v = pair(s, paths::join(paths::VELOCITY, &["v"]));
        self.plots.w = pair(s, paths::join(paths::VELOCITY, &["w"]));
        self.plots.psi = pair(s, EntityPath::from(paths::HEADING));
        self.plots.clearance = scene
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                s.add(
                    &rec,
                    paths::clearance(&o.name),
                    &line_style(&o.name, colors::palette(i), 1.5),
                )
            })
            .collect();
        self.plots.d_safe = s.add(
            &rec,
            paths::clearance("d_safe"),
            &line_style("d_safe", colors::D_SAFE, 1.0),
        );
        self.thruster_names = scene.thruster_names.clone();
        self.plots.update_time = s.add(
            &rec,
            paths::join(paths::PLANNER, &["update_time_ms"]),
            &line_style("update time (ms)", colors::RESPONSE, 1.0),
        );
        self.plots.bubbles = s.add(
            &rec,
            paths::join(paths::PLANNER, &["bubbles"]),
            &line_style("bubbles", colors::BAND_PATH, 1.0),
        );
    }

    /// The thruster series `i`, created on first use (named after the scene's
    /// thruster `i`, or `thruster<i>` beyond the scene's list).
    pub(super) fn thruster_series(&mut self, i: usize) -> [SeriesId; 2] {
        while self.plots.thrusters.len() <= i {
            let k = self.plots.thrusters.len();
            let name = self
                .thruster_names
                .get(k)
                .cloned()
                .unwrap_or_else(|| format!("thruster{k}"));
            let rec = self.rec.clone();
            let force = self.series.add(
                &rec,
                paths::thruster(&name, "force"),
                &line_style(&name, colors::palette(k), 1.5),
            );
            let sat = self.series.add(
                &rec,
                paths::thruster(&name, "saturated"),
                &line_style(&name, colors::palette(k), 1.5)
                    .with_interpolation_mode(rerun::components::InterpolationMode::StepAfter),
            );
            self.plots.thrusters.push([force, sat]);
        }
        self.plots.thrusters[i]
    }

    /// The EKF series of `state`, created on first use.
    pub(super) fn ekf_series(&mut self, state: &'static str) -> [SeriesId; 4] {
        if let Some((_, ids)) = self.plots.ekf.iter().find(|(s, _)| *s == state) {
            return *ids;
        }
        let rec = self.rec.clone();
        let mut add = |field: &str, name: &str, c: Rgba, w: f32| {
            self.series
                .add(&rec, paths::ekf(state, field), &line_style(name, c, w))
        };
        let ids = [
            add("estimate", "estimate", colors::RESPONSE, 1.5),
            add("truth", "truth", colors::TRUTH, 1.5),
            add("plus_2sigma", "+2σ", colors::SIGMA, 1.0),
            add("minus_2sigma", "−2σ", colors::SIGMA, 1.0),
        ];
        self.plots.ekf.push((state, ids));
        ids
    }

    pub(super) fn push_plots(&mut self, snap: &Snapshot) {
        let t = snap.time_s;
        let s = &mut self.series;
        for (ids, tr) in [
            (self.plots.u, snap.u),
            (self.plots.v, snap.v),
            (self.plots.w, snap.w),
        ] {
            s.push(ids[0], t, tr.reference);
            s.push(ids[1], t, tr.response);
        }
        // Heading, unwrapped so that a turn through ±π is a continuous curve.
        s.push(
            self.plots.psi[0],
            t,
            self.psi_unwrap[0].next(snap.psi.reference),
        );
        s.push(
            self.plots.psi[1],
            t,
            self.psi_unwrap[1].next(snap.psi.response),
        );
        for (&id, &c) in self.plots.clearance.iter().zip(&snap.clearances) {
            s.push(id, t, c);
        }
        s.push(self.plots.d_safe, t, self.d_safe);
        if let Some(c) = snap.seafloor_clearance {
            let id = match self.plots.seafloor {
                Some(id) => id,
                None => {
                    let id = s.add(
                        &self.rec,
                        paths::clearance("seafloor"),
                        &line_style("seafloor", colors::SEAFLOOR, 1.5),
                    );
                    self.plots.seafloor = Some(id);
                    id
                }
            };
            s.push(id, t, c);
        }
        s.push(self.plots.update_time, t, snap.planner_time_s * 1e3);
        s.push(self.plots.bubbles, t, snap.bubble_count as f64);
        for (i, &(force, saturated)) in snap.thrusters.iter().enumerate() {
            let [f_id, s_id] = self.thruster_series(i);
            self.series.push(f_id, t, force);
            self.series.push(s_id, t, if saturated { 1.0 } else { 0.0 });
        }
        for &(state, e) in &snap.estimates {
            let ids = self.ekf_series(state);
            let two_sigma = 2.0 * e.sigma.abs();
            for (id, value) in ids.into_iter().zip([
                e.estimate,
                e.truth,
                e.estimate + two_sigma,
                e.estimate - two_sigma,
            ]) {
                self.series.push(id, t, value);
            }
        }
    }
}
