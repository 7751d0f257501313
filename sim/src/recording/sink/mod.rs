//! [`RerunSink`]: the telemetry sink that writes a Rerun recording.
//!
//! | module | what |
//! |---|---|
//! | `stream` | opening the Rerun stream at its target; logging that never stops a run |
//! | `scene` | the static scene: vehicle box, waypoints, obstacle shapes, surface, seafloor |
//! | `camera` | the 3D view's eye and target; the blueprint |
//! | `plots` | the time series (velocities, heading, clearances, thrusters, EKF) |
//! | `frame` | one step: vehicle, trajectory, band, moving obstacles, the net; batching |

use rerun::{EntityPath, RecordingStream, RecordingStreamBuilder};

use super::blueprint::LayoutInput;
use super::paths;
use super::rows::{BandRows, PoseRows, SegmentRows};
use super::series::{SeriesSet, re_log_warn};
use super::{RecordingError, RecordingOptions, RerunTarget};
use crate::telemetry::{Event, EventLevel, Pose, Scene, Snapshot, TelemetrySink};

mod camera;
mod frame;
mod plots;
mod scene;
mod stream;

use plots::{Plots, Unwrap};
use stream::put;

/// One obstacle of the scene as recorded.
#[derive(Debug)]
struct ObstacleEntry {
    path: EntityPath,
    name: String,
    is_net: bool,
    /// The pose last logged, to log transforms only when an obstacle moves.
    last_pose: Option<Pose>,
    /// Whether the net's vertices now come in world coordinates (it deforms).
    world_vertices: bool,
    /// Triangles of a mesh (for the normals of a deforming net).
    triangles: Vec<[u32; 3]>,
    /// Poses not yet sent.
    poses: PoseRows,
    /// The net's vertices last logged (world frame), to log only changes.
    last_vertices: Vec<[f32; 3]>,
}

/// A [`TelemetrySink`] that records a run with Rerun: to a viewer it spawns or
/// connects to, or to an `.rrd` file. Entity layout: [`super::paths`].
///
/// Static things (view coordinates, waypoints, obstacle shapes, sea surface,
/// seafloor, plot styles) are logged once, static; the vehicle, the band, moving
/// obstacles, the deforming net and one trajectory segment are logged per step;
/// plot samples are batched ([`RecordingOptions::batch_steps`]). Logging
/// failures are reported once on stderr and never stop the run.
pub struct RerunSink {
    rec: RecordingStream,
    app_id: rerun::ApplicationId,
    target: RerunTarget,
    options: RecordingOptions,
    begun: bool,
    obstacles: Vec<ObstacleEntry>,
    /// Index in `obstacles` of each net, by name (few nets: a linear search).
    depth_range: [f64; 2],
    radius_range: Option<[f64; 2]>,
    d_safe: f64,
    thruster_names: Vec<String>,
    layout: Option<LayoutInput>,
    blueprint_sent: bool,
    series: SeriesSet,
    plots: Plots,
    steps_in_batch: usize,
    last_flush: std::time::Instant,
    previous_position: Option<[f32; 3]>,
    forces_shown: bool,
    band_rows: BandRows,
    psi_unwrap: [Unwrap; 2],
    vehicle_rows: PoseRows,
    trajectory_rows: SegmentRows,
    finished: bool,
}

impl std::fmt::Debug for RerunSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunSink")
            .field("app_id", &self.app_id)
            .field("target", &self.target)
            .finish_non_exhaustive()
    }
}

impl RerunSink {
    /// Open a recording of application `application_id` named `recording_name`
    /// (e.g. the world's name) at `target`, with default [`RecordingOptions`].
    ///
    /// Returns `Ok(None)` for [`RerunTarget::Off`]: no sink, nothing to pay.
    pub fn new(
        target: RerunTarget,
        application_id: &str,
        recording_name: &str,
    ) -> Result<Option<Self>, RecordingError> {
        Self::with_options(
            target,
            application_id,
            recording_name,
            RecordingOptions::default(),
        )
    }

    /// As [`RerunSink::new`], with `options`.
    pub fn with_options(
        target: RerunTarget,
        application_id: &str,
        recording_name: &str,
        options: RecordingOptions,
    ) -> Result<Option<Self>, RecordingError> {
        if target.is_off() {
            return Ok(None);
        }
        let app_id = rerun::ApplicationId::try_new(application_id)
            .map_err(|_| RecordingError::EmptyApplicationId)?;
        let builder = RecordingStreamBuilder::new(app_id.clone())
            .recording_name(recording_name)
            // A run is a pure function of its inputs; the viewer may be off.
            .default_enabled(true)
            .enabled(true);
        let Some(rec) = stream::open(&target, builder)? else {
            return Ok(None);
        };
        // One timeline: simulated seconds (no wall-clock `log_time`, no `log_tick`).
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Ok(Some(Self {
            rec,
            app_id,
            target,
            options,
            begun: false,
            obstacles: Vec::new(),
            depth_range: [0.0, 1.0],
            radius_range: None,
            d_safe: 0.0,
            thruster_names: Vec::new(),
            layout: None,
            blueprint_sent: false,
            series: SeriesSet::default(),
            plots: Plots::default(),
            steps_in_batch: 0,
            last_flush: std::time::Instant::now(),
            previous_position: None,
            forces_shown: false,
            band_rows: BandRows::default(),
            psi_unwrap: Default::default(),
            vehicle_rows: PoseRows::default(),
            trajectory_rows: SegmentRows::default(),
            finished: false,
        }))
    }

    /// Where this sink records.
    pub fn target(&self) -> &RerunTarget {
        &self.target
    }

    /// The underlying Rerun stream, to log extra data into the same recording.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    fn set_time(&self, time_s: f64) {
        let t = if time_s.is_finite() { time_s } else { 0.0 };
        self.rec.set_duration_secs(paths::TIMELINE, t);
    }
}

impl TelemetrySink for RerunSink {
    /// Logs the scene. A sink records one run: a second call is ignored.
    fn begin(&mut self, scene: &Scene) {
        if self.begun {
            return;
        }
        self.begun = true;
        self.log_scene(scene);
    }

    fn record(&mut self, snapshot: &Snapshot) {
        if !self.begun {
            self.begin(&Scene::default());
        }
        self.set_time(snapshot.time_s);
        self.log_vehicle(snapshot);
        self.log_band(snapshot);
        self.log_obstacles(snapshot);
        self.push_plots(snapshot);
        if !self.blueprint_sent {
            self.send_blueprint();
        }
        self.steps_in_batch += 1;
        let to_file = matches!(self.target, RerunTarget::Save(_));
        if self
            .options
            .batch_due(to_file, self.steps_in_batch, self.last_flush.elapsed())
        {
            self.flush_batch();
        }
    }

    fn event(&mut self, event: &Event) {
        self.set_time(event.time_s);
        let level = match event.level {
            EventLevel::Info => rerun::TextLogLevel::INFO,
            EventLevel::Warn => rerun::TextLogLevel::WARN,
            EventLevel::Error => rerun::TextLogLevel::ERROR,
        };
        put(
            &self.rec,
            paths::EVENTS,
            &rerun::TextLog::new(format!("[{}] {}", event.kind, event.text)).with_level(level),
            false,
        );
    }

    fn finish(&mut self) {
        if self.finished {
            return;
        }
        self.finished = true;
        self.send_blueprint();
        self.flush_batch();
        // A file flushes to disk; a viewer gets a minute to take the rest.
        let flushed = if matches!(self.target, RerunTarget::Save(_)) {
            self.rec.flush_blocking()
        } else {
            self.rec
                .flush_with_timeout(std::time::Duration::from_secs(60))
        };
        if let Err(err) = flushed {
            re_log_warn(&err);
        }
        if matches!(self.target, RerunTarget::Save(_)) {
            // Write the file's footer now, so the file is complete when `finish` returns.
            self.rec.finalize_deferred_sinks();
        }
    }
}

impl Drop for RerunSink {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::scene::mission_depth_range;
    use super::*;

    #[test]
    fn heading_unwraps_through_pi() {
        let mut u = Unwrap::default();
        let pi = std::f64::consts::PI;
        assert_eq!(u.next(3.0), 3.0);
        // 3.1 → −3.1 is a +0.083 rad turn through π, not a −6.2 rad one.
        assert!((u.next(-3.1) - (2.0 * pi - 3.1)).abs() < 1e-12);
        assert!((u.next(-3.0) - (2.0 * pi - 3.0)).abs() < 1e-12);
        // And back.
        assert!((u.next(3.1) - 3.1).abs() < 1e-12);
        assert!(u.next(f64::NAN).is_nan());
        assert!((u.next(3.0) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn mission_depths_give_the_colour_range() {
        // Sec. 6.2.2: every waypoint at 3 m.
        assert_eq!(
            mission_depth_range(&[[8.0, 15.0, 3.0], [2.0, 20.0, 3.0]]),
            [1.0, 5.0]
        );
        // Near the surface the range stops at 0.
        assert_eq!(
            mission_depth_range(&[[0.0, 0.0, 1.0], [0.0, 0.0, 6.0]]),
            [0.0, 8.0]
        );
        assert_eq!(mission_depth_range(&[]), [0.0, 5.0]);
    }
}
