//! One frame of a recording (per GNC step): the vehicle's pose and trajectory segment,
//! the band's bubbles and forces, moving obstacles and the deforming net; and sending the
//! batched rows.

use rerun::EntityPath;

use super::RerunSink;
use super::stream::{color, put};
use crate::recording::colors;
use crate::recording::geometry::{self, p32};
use crate::recording::paths;
use crate::telemetry::Snapshot;

impl RerunSink {
    pub(super) fn log_band(&mut self, snap: &Snapshot) {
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

    pub(super) fn log_obstacles(&mut self, snap: &Snapshot) {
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

    pub(super) fn log_vehicle(&mut self, snap: &Snapshot) {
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
    pub(super) fn flush_batch(&mut self) {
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
}
