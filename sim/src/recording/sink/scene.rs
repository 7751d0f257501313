//! The static part of a recording: view coordinates, the vehicle's box, waypoints,
//! obstacle shapes, the sea surface and the seafloor, and the styles that never change.

use rerun::components::FillMode;
use rerun::{EntityPath, RecordingStream};

use super::stream::{color, put};
use super::{ObstacleEntry, RerunSink, camera};
use crate::recording::colors;
use crate::recording::geometry::{self, ShapeArchetype, p32};
use crate::recording::paths;
use crate::recording::rows::PoseRows;
use crate::telemetry::{Scene, SceneObstacle, ShapeGeometry};

impl RerunSink {
    /// Logs the static scene and prepares the plots and the camera.
    pub(super) fn log_scene(&mut self, scene: &Scene) {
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

        log_vehicle_shape(&rec, scene);
        log_waypoints(&rec, scene);
        self.obstacles = self.scene_obstacles(scene);
        log_water(&rec, scene, extent);
        self.log_styles(&rec);
        self.create_plots(scene);
        self.layout = Some(camera::layout(extent, self.depth_range, floor_depth, scene));
    }

    /// The obstacles and nets of the scene, their shapes logged.
    fn scene_obstacles(&self, scene: &Scene) -> Vec<ObstacleEntry> {
        // Obstacles and nets.
        let n_nets = scene.obstacles.iter().filter(|o| o.is_net).count();
        scene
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
            .collect()
    }

    /// Bubble, path, force and trajectory styles.
    fn log_styles(&self, rec: &RecordingStream) {
        // Bubble and path styles that never change.
        put(
            rec,
            paths::BUBBLES,
            &rerun::Ellipsoids3D::update_fields()
                .with_fill_mode(FillMode::MajorWireframe)
                .with_line_radii([0.012f32]),
            true,
        );
        put(
            rec,
            paths::BAND_PATH,
            &rerun::LineStrips3D::update_fields()
                .with_colors([color(colors::BAND_PATH)])
                .with_radii([0.03f32]),
            true,
        );
        for (kind, c) in paths::FORCE_KINDS.iter().zip(colors::FORCES) {
            put(
                rec,
                paths::join(paths::FORCES, &[kind]),
                &rerun::Arrows3D::update_fields()
                    .with_colors([color(c)])
                    .with_radii([0.015f32]),
                true,
            );
        }
        put(
            rec,
            paths::TRAJECTORY,
            &rerun::LineStrips3D::update_fields().with_radii([self.options.trajectory_radius()]),
            true,
        );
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
}

/// The vehicle: a box of its size with its body axes (FRD).
fn log_vehicle_shape(rec: &RecordingStream, scene: &Scene) {
    let size = scene
        .vehicle_size
        .map(|s| if s.is_finite() && s > 0.0 { s } else { 0.5 });
    put(
        rec,
        paths::VEHICLE,
        &rerun::Boxes3D::from_half_sizes([p32(&size.map(|s| s / 2.0))])
            .with_colors([color(colors::VEHICLE)])
            .with_fill_mode(FillMode::Solid),
        true,
    );
    put(
        rec,
        paths::VEHICLE,
        &rerun::TransformAxes3D::new(size.iter().copied().fold(0.0, f64::max) as f32),
        true,
    );
}

/// Waypoints and acceptance spheres.
fn log_waypoints(rec: &RecordingStream, scene: &Scene) {
    let wp: Vec<[f32; 3]> = scene.waypoints.iter().map(p32).collect();
    let labels: Vec<String> = (1..=wp.len()).map(|i| format!("w{i}")).collect();
    put(
        rec,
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
        rec,
        paths::WAYPOINTS,
        &rerun::Ellipsoids3D::from_centers_and_half_sizes(
            wp.iter().copied(),
            wp.iter().map(|_| [acc; 3]),
        )
        .with_colors([color(colors::ACCEPTANCE)])
        .with_fill_mode(FillMode::TransparentFillMajorWireframe),
        true,
    );
}

/// Sea surface and seafloor.
fn log_water(rec: &RecordingStream, scene: &Scene, extent: [f64; 4]) {
    put(
        rec,
        paths::SEA_SURFACE,
        &geometry::plane(extent, 0.0, colors::SEA_SURFACE),
        true,
    );
    if let Some(floor) = &scene.seafloor
        && let Some(mesh) = geometry::seafloor(floor, extent)
    {
        put(rec, paths::SEAFLOOR, &mesh, true);
    }
}

/// The default depth colour range `[shallow, deep]` (m): the waypoints' depths
/// widened by 2 m each way (not above the surface), `[0, 5]` without waypoints.
pub(super) fn mission_depth_range(waypoints: &[[f64; 3]]) -> [f64; 2] {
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
pub(super) fn scene_extent(scene: &Scene) -> [f64; 4] {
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
