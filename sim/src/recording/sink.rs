//! [`RerunSink`]: the telemetry sink that writes a Rerun recording.

use rerun::components::FillMode;
use rerun::{EntityPath, RecordingStream, RecordingStreamBuilder};

use super::blueprint::{self, LayoutInput};
use super::colors::{self, Rgba};
use super::geometry::{self, ShapeArchetype, p32};
use super::paths;
use super::rows::{BandRows, PoseRows, SegmentRows};
use super::series::{SeriesId, SeriesSet, line_style, re_log_warn};
use super::{RecordingError, RecordingOptions, RerunTarget};
use crate::telemetry::{
    Event, EventLevel, Pose, Scene, SceneObstacle, ShapeGeometry, Snapshot, TelemetrySink,
};

fn color(c: Rgba) -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

/// Log `arch` at `path` (static or at the current time), reporting but not
/// propagating failures: a recording never stops a run.
fn put(
    rec: &RecordingStream,
    path: impl Into<EntityPath>,
    arch: &dyn rerun::AsComponents,
    stat: bool,
) {
    let path = path.into();
    let result = if stat {
        rec.log_static(path, arch)
    } else {
        rec.log(path, arch)
    };
    if let Err(err) = result {
        re_log_warn(&err);
    }
}

/// How long [`RerunTarget::Connect`] waits for the viewer to accept the connection.
const CONNECT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

/// Wait until a viewer accepts a gRPC connection at `url`, at most `timeout`.
fn wait_for_viewer(url: &str, timeout: std::time::Duration) -> Result<(), RecordingError> {
    use rerun::external::re_uri::RedapUri;
    use rerun::sink::GrpcSinkConnectionState as State;
    let not_a_viewer = |source| RecordingError::Start {
        target: format!("connect={url}"),
        source,
        hint: " (a viewer's URL looks like rerun+http://HOST:PORT/proxy)",
    };
    let uri = match url.parse::<RedapUri>() {
        Ok(RedapUri::Proxy(uri)) => uri,
        Ok(_) => return Err(not_a_viewer(rerun::RecordingStreamError::NotAProxyEndpoint)),
        Err(e) => return Err(not_a_viewer(e.into())),
    };
    let probe = rerun::sink::GrpcSink::new(uri);
    let start = std::time::Instant::now();
    loop {
        match probe.status() {
            State::Connected => return Ok(()),
            State::Disconnected(_) => break,
            State::Connecting { .. } if start.elapsed() >= timeout => break,
            State::Connecting { .. } => std::thread::sleep(std::time::Duration::from_millis(50)),
        }
    }
    Err(RecordingError::NoViewer {
        url: url.to_owned(),
        waited_s: start.elapsed().as_secs_f64(),
    })
}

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

/// Unwraps an angle series (rad): adds the multiple of 2π that keeps each
/// sample within π of the previous one.
#[derive(Debug, Default, Clone, Copy)]
struct Unwrap {
    last: Option<f64>,
    offset: f64,
}

impl Unwrap {
    fn next(&mut self, raw: f64) -> f64 {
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
struct Plots {
    u: [SeriesId; 2],
    v: [SeriesId; 2],
    w: [SeriesId; 2],
    psi: [SeriesId; 2],
    clearance: Vec<SeriesId>,
    d_safe: SeriesId,
    seafloor: Option<SeriesId>,
    thrusters: Vec<[SeriesId; 2]>,
    ekf: Vec<(&'static str, [SeriesId; 4])>,
    update_time: SeriesId,
    bubbles: SeriesId,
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
        let mut builder = RecordingStreamBuilder::new(app_id.clone())
            .recording_name(recording_name)
            // A run is a pure function of its inputs; the viewer may be off.
            .default_enabled(true)
            .enabled(true);
        let start_err = |source, hint| RecordingError::Start {
            target: target.to_string(),
            source,
            hint,
        };
        let rec = match &target {
            RerunTarget::Off => return Ok(None),
            // Rerun's own error says how to install the viewer.
            RerunTarget::Spawn => builder.spawn().map_err(|e| start_err(e, ""))?,
            RerunTarget::Connect(url) => {
                let url = url
                    .clone()
                    .unwrap_or_else(|| rerun::DEFAULT_CONNECT_URL.to_owned());
                // Rerun's gRPC sink blocks the logging thread while it has no
                // viewer to send to: refuse to start rather than hang the run.
                wait_for_viewer(&url, CONNECT_TIMEOUT)?;
                builder.connect_grpc_opts(url).map_err(|e| {
                    start_err(
                        e,
                        " (a viewer's URL looks like rerun+http://HOST:PORT/proxy)",
                    )
                })?
            }
            RerunTarget::Save(path) => {
                // A file is read as a whole later: batch rows into few, large
                // chunks (the viewer loads a few hundred chunks much faster than
                // thousands of small ones).
                builder = builder.batcher_config(rerun::log::ChunkBatcherConfig {
                    flush_tick: std::time::Duration::from_secs(2),
                    flush_num_bytes: 8 * 1024 * 1024,
                    ..rerun::log::ChunkBatcherConfig::DEFAULT
                });
                if let Some(dir) = path.parent()
                    && !dir.as_os_str().is_empty()
                {
                    std::fs::create_dir_all(dir).map_err(|source| RecordingError::CreateDir {
                        path: dir.to_path_buf(),
                        source,
                    })?;
                }
                builder.save(path).map_err(|e| start_err(e, ""))?
            }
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

    fn log_scene(&mut self, scene: &Scene) {
        let rec = self.rec.clone();
        put(&rec, paths::WORLD, &rerun::ViewCoordinates::FRD(), true);

        // The depth colour range (the mission's depths) and the horizontal extent.
        let floor_depth = scene
            .seafloor
            .as_ref()
            .and_then(geometry::seafloor_max_depth);
        self.depth_range = self
            .options
            .depth_colour_range_m
            .filter(|r| r.iter().all(|v| v.is_finite()) && r[1] > r[0])
            .unwrap_or_else(|| mission_depth_range(&scene.waypoints));
        let extent = scene_extent(scene);
        let [r_min, r_max] = scene.bubble_radius_range;
        self.radius_range =
            (r_min.is_finite() && r_max.is_finite() && r_max > r_min).then_some([r_min, r_max]);
        self.d_safe = scene.d_safe;

        // The vehicle: a box of its size with its body axes (FRD).
        let size = scene
            .vehicle_size
            .map(|s| if s.is_finite() && s > 0.0 { s } else { 0.5 });
        put(
            &rec,
            paths::VEHICLE,
            &rerun::Boxes3D::from_half_sizes([p32(&size.map(|s| s / 2.0))])
                .with_colors([color(colors::VEHICLE)])
                .with_fill_mode(FillMode::Solid),
            true,
        );
        put(
            &rec,
            paths::VEHICLE,
            &rerun::TransformAxes3D::new(size.iter().copied().fold(0.0, f64::max) as f32),
            true,
        );

        // Waypoints and acceptance spheres.
        let wp: Vec<[f32; 3]> = scene.waypoints.iter().map(p32).collect();
        let labels: Vec<String> = (1..=wp.len()).map(|i| format!("w{i}")).collect();
        put(
            &rec,
            paths::WAYPOINTS,
            &rerun::Points3D::new(wp.iter().copied())
                .with_radii([0.08f32])
                .with_colors([color(colors::WAYPOINT)])
                .with_labels(labels),
            true,
        );
        let acc = if scene.acceptance_radius.is_finite() && scene.acceptance_radius > 0.0 {
            scene.acceptance_radius as f32
        } else {
            0.0
        };
        put(
            &rec,
            paths::WAYPOINTS,
            &rerun::Ellipsoids3D::from_centers_and_half_sizes(
                wp.iter().copied(),
                wp.iter().map(|_| [acc; 3]),
            )
            .with_colors([color(colors::ACCEPTANCE)])
            .with_fill_mode(FillMode::TransparentFillMajorWireframe),
            true,
        );

        // Obstacles and nets.
        let n_nets = scene.obstacles.iter().filter(|o| o.is_net).count();
        self.obstacles = scene
            .obstacles
            .iter()
            .map(|o| {
                let path = if o.is_net {
                    if n_nets == 1 {
                        EntityPath::from(paths::NET_PEN)
                    } else {
                        paths::join(paths::NET_PEN, &[o.name.as_str()])
                    }
                } else {
                    paths::obstacle(&o.name)
                };
                self.log_obstacle_shape(&path, o);
                ObstacleEntry {
                    path,
                    name: o.name.clone(),
                    is_net: o.is_net,
                    last_pose: None,
                    world_vertices: false,
                    triangles: match &o.geometry {
                        ShapeGeometry::Mesh { triangles, .. } => triangles.clone(),
                        _ => Vec::new(),
                    },
                    poses: PoseRows::default(),
                    last_vertices: Vec::new(),
                }
            })
            .collect();

        // Sea surface and seafloor.
        put(
            &rec,
            paths::SEA_SURFACE,
            &geometry::plane(extent, 0.0, colors::SEA_SURFACE),
            true,
        );
        if let Some(floor) = &scene.seafloor
            && let Some(mesh) = geometry::seafloor(floor, extent)
        {
            put(&rec, paths::SEAFLOOR, &mesh, true);
        }

        // Bubble and path styles that never change.
        put(
            &rec,
            paths::BUBBLES,
            &rerun::Ellipsoids3D::update_fields()
                .with_fill_mode(FillMode::MajorWireframe)
                .with_line_radii([0.012f32]),
            true,
        );
        put(
            &rec,
            paths::BAND_PATH,
            &rerun::LineStrips3D::update_fields()
                .with_colors([color(colors::BAND_PATH)])
                .with_radii([0.03f32]),
            true,
        );
        for (kind, c) in paths::FORCE_KINDS.iter().zip(colors::FORCES) {
            put(
                &rec,
                paths::join(paths::FORCES, &[kind]),
                &rerun::Arrows3D::update_fields()
                    .with_colors([color(c)])
                    .with_radii([0.015f32]),
                true,
            );
        }
        put(
            &rec,
            paths::TRAJECTORY,
            &rerun::LineStrips3D::update_fields().with_radii([self.options.trajectory_radius()]),
            true,
        );

        self.create_plots(scene);

        // The camera: from the south-west, above the surface, looking north-east
        // and down at the middle of the scene, far enough to see all of it.
        let centre = [
            (extent[0] + extent[1]) / 2.0,
            (extent[2] + extent[3]) / 2.0,
            (self.depth_range[0] + self.depth_range[1]) / 2.0,
        ];
        let span = (extent[1] - extent[0])
            .max(extent[3] - extent[2])
            .max(self.depth_range[1] - self.depth_range[0]);
        let dir = [-0.80, -0.40, -0.45];
        let eye = [0, 1, 2].map(|k| centre[k] + 0.9 * span * dir[k]);
        self.layout = Some(LayoutInput {
            eye_position: p32(&eye),
            look_target: p32(&centre),
            grid_spacing_m: if span < 50.0 {
                1.0
            } else if span < 250.0 {
                5.0
            } else {
                10.0
            },
            // The grid is the floor: the seafloor if there is one, else the
            // bottom of the mission's depths.
            grid_depth_m: floor_depth.unwrap_or(self.depth_range[1]) as f32,
            thrusters: scene.thruster_names.clone(),
            ekf_states: Vec::new(),
        });
    }

    fn log_obstacle_shape(&self, path: &EntityPath, o: &SceneObstacle) {
        let rec = &self.rec;
        if o.is_net
            && let ShapeGeometry::Mesh {
                vertices,
                triangles,
            } = &o.geometry
        {
            // Triangles and colour are static; vertices are temporal so a
            // deforming net can replace them (static data would shadow them).
            let v: Vec<[f32; 3]> = vertices.iter().map(p32).collect();
            let tri = geometry::valid_triangles(v.len(), triangles);
            put(
                rec,
                path.clone(),
                &rerun::Mesh3D::update_fields()
                    .with_triangle_indices(tri.clone())
                    .with_albedo_factor(rerun::Rgba32::from_unmultiplied_rgba(
                        colors::NET[0],
                        colors::NET[1],
                        colors::NET[2],
                        colors::NET[3],
                    )),
                true,
            );
            self.set_time(0.0);
            put(
                rec,
                path.clone(),
                &rerun::Mesh3D::update_fields()
                    .with_vertex_positions(v.iter().copied())
                    .with_vertex_normals(geometry::vertex_normals(&v, &tri)),
                false,
            );
            return;
        }
        let colour = if o.is_net {
            colors::NET
        } else {
            colors::OBSTACLE
        };
        match geometry::shape(&o.geometry, colour) {
            ShapeArchetype::Ellipsoid(a) => put(rec, path.clone(), &a, true),
            ShapeArchetype::Capsule(a) => put(rec, path.clone(), &a, true),
            ShapeArchetype::Box(a) => put(rec, path.clone(), &a, true),
            ShapeArchetype::Mesh(a) => put(rec, path.clone(), &a, true),
        }
    }

    fn create_plots(&mut self, scene: &Scene) {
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
    fn thruster_series(&mut self, i: usize) -> [SeriesId; 2] {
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
    fn ekf_series(&mut self, state: &'static str) -> [SeriesId; 4] {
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

    fn send_blueprint(&mut self) {
        if self.blueprint_sent {
            return;
        }
        self.blueprint_sent = true;
        let mut layout = self.layout.clone().unwrap_or_else(|| LayoutInput {
            eye_position: [-10.0, -10.0, -8.0],
            look_target: [0.0; 3],
            grid_spacing_m: 1.0,
            grid_depth_m: 5.0,
            thrusters: Vec::new(),
            ekf_states: Vec::new(),
        });
        layout.ekf_states = self
            .plots
            .ekf
            .iter()
            .map(|(s, _)| (*s).to_owned())
            .collect();
        if let Err(err) = blueprint::send(&self.rec, &self.app_id, &layout) {
            re_log_warn(&err);
        }
    }

    fn log_band(&mut self, snap: &Snapshot) {
        let range = self.radius_range.unwrap_or_else(|| {
            let (lo, hi) = snap
                .bubbles
                .iter()
                .map(|b| b.1)
                .filter(|r| r.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                    (lo.min(r), hi.max(r))
                });
            [lo, hi]
        });
        let radius = |r: f64| {
            if r.is_finite() && r > 0.0 {
                r as f32
            } else {
                0.0
            }
        };
        let rows = &mut self.band_rows;
        rows.begin_step(snap.time_s);
        for (c, r) in &snap.bubbles {
            rows.bubble(p32(c), radius(*r), color(colors::bubble_colour(*r, range)));
        }

        let with_forces =
            !snap.bubble_forces.is_empty() && snap.bubble_forces.len() == snap.bubbles.len();
        if with_forces || self.forces_shown {
            // A step without forces after steps with them clears the arrows.
            rows.begin_forces(snap.time_s);
            if with_forces {
                let scale = self.options.arrow_scale();
                let s = |v: &[f64; 3]| {
                    let p = p32(v);
                    [p[0] * scale, p[1] * scale, p[2] * scale]
                };
                for ((c, _), f) in snap.bubbles.iter().zip(&snap.bubble_forces) {
                    rows.force(
                        p32(c),
                        [
                            s(&f.internal),
                            s(&f.obstacle),
                            s(&f.surface),
                            s(&f.seafloor),
                            s(&f.net),
                        ],
                    );
                }
            }
            self.forces_shown = with_forces;
        }
    }

    fn log_obstacles(&mut self, snap: &Snapshot) {
        let rec = self.rec.clone();
        for (name, vertices) in &snap.net_vertices {
            let Some(entry) = self
                .obstacles
                .iter_mut()
                .find(|o| o.is_net && o.name == *name)
            else {
                continue;
            };
            if !entry.world_vertices {
                // From now on the vertices are world coordinates: no pose.
                put(
                    &rec,
                    entry.path.clone(),
                    &rerun::Transform3D::IDENTITY,
                    false,
                );
                entry.world_vertices = true;
            }
            let v: Vec<[f32; 3]> = vertices.iter().map(p32).collect();
            // The loop may hand the same vertices every step between net updates.
            if v != entry.last_vertices {
                let normals = geometry::vertex_normals(&v, &entry.triangles);
                put(
                    &rec,
                    entry.path.clone(),
                    &rerun::Mesh3D::update_fields()
                        .with_vertex_positions(v.iter().copied())
                        .with_vertex_normals(normals),
                    false,
                );
                entry.last_vertices = v;
            }
        }
        for (entry, pose) in self.obstacles.iter_mut().zip(&snap.obstacle_poses) {
            if entry.world_vertices || entry.last_pose.as_ref() == Some(pose) {
                continue;
            }
            let (translation, rotation) = geometry::pose_parts(pose);
            entry.poses.push(snap.time_s, translation, rotation);
            entry.last_pose = Some(*pose);
        }
    }

    fn log_vehicle(&mut self, snap: &Snapshot) {
        let Some(pose) = &snap.vehicle else { return };
        let (here, rotation) = geometry::pose_parts(pose);
        self.vehicle_rows.push(snap.time_s, here, rotation);
        if let Some(prev) = self.previous_position {
            let depth = (prev[2] as f64 + here[2] as f64) / 2.0;
            self.trajectory_rows.push(
                snap.time_s,
                prev,
                here,
                color(colors::depth_colour(depth, self.depth_range)),
            );
        }
        self.previous_position = Some(here);
    }

    /// Send everything buffered: plots, band, poses, trajectory.
    fn flush_batch(&mut self) {
        self.series.flush(&self.rec);
        self.band_rows.flush(&self.rec);
        self.vehicle_rows
            .flush(&self.rec, &EntityPath::from(paths::VEHICLE));
        self.trajectory_rows
            .flush(&self.rec, &EntityPath::from(paths::TRAJECTORY));
        for o in &mut self.obstacles {
            o.poses.flush(&self.rec, &o.path);
        }
        self.steps_in_batch = 0;
        self.last_flush = std::time::Instant::now();
    }

    fn push_plots(&mut self, snap: &Snapshot) {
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

/// The default depth colour range `[shallow, deep]` (m): the waypoints' depths
/// widened by 2 m each way (not above the surface), `[0, 5]` without waypoints.
fn mission_depth_range(waypoints: &[[f64; 3]]) -> [f64; 2] {
    let (lo, hi) = waypoints
        .iter()
        .map(|w| w[2])
        .filter(|z| z.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
            (lo.min(z), hi.max(z))
        });
    if lo.is_finite() {
        [(lo - 2.0).max(0.0), hi.max(0.0) + 2.0]
    } else {
        [0.0, 5.0]
    }
}

/// The scene's horizontal extent `[x_min, x_max, y_min, y_max]` (m): the given one
/// if it has an area, else the waypoints' bounding box grown by 5 m.
fn scene_extent(scene: &Scene) -> [f64; 4] {
    let e = scene.extent;
    if e.iter().all(|v| v.is_finite()) && e[1] > e[0] && e[3] > e[2] {
        return e;
    }
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for w in scene
        .waypoints
        .iter()
        .filter(|w| w.iter().all(|v| v.is_finite()))
    {
        b = [
            b[0].min(w[0]),
            b[1].max(w[0]),
            b[2].min(w[1]),
            b[3].max(w[1]),
        ];
    }
    if b[0].is_finite() {
        [b[0] - 5.0, b[1] + 5.0, b[2] - 5.0, b[3] + 5.0]
    } else {
        [-10.0, 10.0, -10.0, 10.0]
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
