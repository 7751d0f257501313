//! An optional live Rerun stream of the driver's band (feature `rerun`, off by
//! default; `[log] rerun = "save=FILE" | "connect" | "connect=URL"`).
//!
//! It logs to the simulator's entity layout, the one in `seaband_gnc::layout` (the
//! simulator's `recording::paths` re-exports it), so a field run and a simulated one
//! look the same in the viewer:
//! `world` (view coordinates FRD, i.e. NED), `world/vehicle` (transform per
//! cycle + box), `world/band/bubbles` (spheres of the bubble radii, Eq. 19),
//! `world/band/path` (the polyline through the bubble centres),
//! `world/waypoints`, `world/obstacles/<id>` (re-logged when the obstacle table
//! changes), `world/trajectory` (one segment per cycle). The one timeline is
//! `vehicle_time`: the vehicle's `time_boot_ms` in seconds (the simulator's is
//! `sim_time`).

use nalgebra::{UnitQuaternion, Vector3};
use rerun::{EntityPath, EntityPathPart, RecordingStream, RecordingStreamBuilder};
use seaband_gnc::layout::{self, ParseTargetError, RerunTarget};

use crate::feeds::{ObstacleTable, ShapeMsg};
use crate::navigator::NavOutput;

/// The timeline: the vehicle's clock (s).
pub const TIMELINE: &str = layout::VEHICLE_TIMELINE;

/// `world/obstacles/<id>`, the id one path part whatever it contains (as the simulator's).
fn obstacle_path(id: &str) -> EntityPath {
    EntityPath::new(
        layout::obstacle(id)
            .into_iter()
            .map(EntityPathPart::new)
            .collect(),
    )
}

/// Errors opening the stream.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// Not `save=FILE`, `connect` or `connect=URL` (the driver neither spawns a
    /// viewer nor takes `off`).
    #[error("`{0}`: {forms}", forms = crate::config::RERUN_FORMS)]
    Target(RerunTarget),
    /// Not a Rerun target at all (the config's validation prevents this).
    #[error("{0}")]
    Parse(#[from] ParseTargetError),
    /// Rerun refused.
    #[error("rerun: {0}")]
    Rerun(String),
}

fn p32(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn q32(q: &UnitQuaternion<f64>) -> rerun::Quaternion {
    let c = q.coords; // [i, j, k, w]
    rerun::Quaternion::from_xyzw([c.x as f32, c.y as f32, c.z as f32, c.w as f32])
}

/// The live stream.
pub struct LiveBand {
    rec: RecordingStream,
    obstacles_revision: Option<u64>,
    logged_obstacles: Vec<String>,
    previous: Option<[f32; 3]>,
}

impl LiveBand {
    /// Opens `target` and logs the static scene (waypoints).
    pub fn open(target: &RerunTarget, waypoints: &[Vector3<f64>]) -> Result<Self, LiveError> {
        let builder = RecordingStreamBuilder::new("seaband-driver");
        let rec = match target {
            RerunTarget::Save(path) => builder.save(path),
            RerunTarget::Connect(None) => builder.connect_grpc(),
            RerunTarget::Connect(Some(url)) => builder.connect_grpc_opts(url.clone()),
            RerunTarget::Off | RerunTarget::Spawn => {
                return Err(LiveError::Target(target.clone()));
            }
        }
        .map_err(|e| LiveError::Rerun(e.to_string()))?;
        let live = Self {
            rec,
            obstacles_revision: None,
            logged_obstacles: Vec::new(),
            previous: None,
        };
        live.set_mission(waypoints);
        let _ = live
            .rec
            .log_static(layout::WORLD, &rerun::ViewCoordinates::FRD());
        let _ = live.rec.log_static(
            layout::VEHICLE,
            &rerun::Boxes3D::from_half_sizes([[0.45f32, 0.33, 0.25]]),
        );
        Ok(live)
    }

    /// Logs the waypoints (static).
    pub fn set_mission(&self, waypoints: &[Vector3<f64>]) {
        let labels: Vec<String> = (1..=waypoints.len()).map(|i| format!("w{i}")).collect();
        let _ = self.rec.log_static(
            layout::WAYPOINTS,
            &rerun::Points3D::new(waypoints.iter().map(p32))
                .with_radii([0.08f32])
                .with_labels(labels),
        );
    }

    /// Logs one cycle at vehicle time `time_s`.
    pub fn cycle(
        &mut self,
        time_s: f64,
        position: &Vector3<f64>,
        heading: f64,
        nav: Option<&NavOutput>,
        obstacles: &ObstacleTable,
    ) {
        let rec = &self.rec;
        rec.set_duration_secs(TIMELINE, if time_s.is_finite() { time_s } else { 0.0 });
        let here = p32(position);
        let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading);
        let _ = rec.log(
            layout::VEHICLE,
            &rerun::Transform3D::from_translation(here).with_quaternion(q32(&yaw)),
        );
        if let Some(prev) = self.previous {
            let _ = rec.log(
                layout::TRAJECTORY,
                &rerun::LineStrips3D::new([[prev, here]]),
            );
        }
        self.previous = Some(here);
        if let Some(n) = nav {
            let centres: Vec<[f32; 3]> = n
                .band
                .iter()
                .map(|b| [b[0] as f32, b[1] as f32, b[2] as f32])
                .collect();
            let radii: Vec<[f32; 3]> = n.band.iter().map(|b| [b[3] as f32; 3]).collect();
            let _ = rec.log(
                layout::BUBBLES,
                &rerun::Ellipsoids3D::from_centers_and_half_sizes(centres.clone(), radii),
            );
            let _ = rec.log(layout::BAND_PATH, &rerun::LineStrips3D::new([centres]));
        }
        if self.obstacles_revision != Some(obstacles.revision) {
            self.obstacles_revision = Some(obstacles.revision);
            for gone in self
                .logged_obstacles
                .iter()
                .filter(|id| !obstacles.obstacles.contains_key(*id))
            {
                let _ = rec.log(obstacle_path(gone), &rerun::Clear::recursive());
            }
            self.logged_obstacles = obstacles.obstacles.keys().cloned().collect();
            for (id, o) in &obstacles.obstacles {
                let path = obstacle_path(id);
                let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), o.yaw);
                let _ = match o.shape {
                    ShapeMsg::Ball { radius } => rec.log(
                        path,
                        &rerun::Ellipsoids3D::from_centers_and_half_sizes(
                            [p32(&o.position)],
                            [[radius as f32; 3]],
                        ),
                    ),
                    ShapeMsg::Cuboid { half_extents } => rec.log(
                        path,
                        &rerun::Boxes3D::from_centers_and_half_sizes(
                            [p32(&o.position)],
                            [half_extents.map(|h| h as f32)],
                        )
                        .with_quaternions([q32(&rot)]),
                    ),
                    ShapeMsg::Capsule { radius, a, b } => {
                        let a = o.position + rot * Vector3::from(a);
                        let b = o.position + rot * Vector3::from(b);
                        let axis = b - a;
                        let q = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
                            .unwrap_or_else(UnitQuaternion::identity);
                        rec.log(
                            path,
                            &rerun::Capsules3D::from_lengths_and_radii(
                                [axis.norm() as f32],
                                [radius as f32],
                            )
                            .with_translations([p32(&a)])
                            .with_quaternions([q32(&q)]),
                        )
                    }
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recording_is_written() {
        let dir = std::env::temp_dir().join(format!("seaband-live-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("band.rrd");
        let target = RerunTarget::Save(file.to_string_lossy().into_owned());
        let mut live = LiveBand::open(&target, &[Vector3::new(8.0, 22.0, 3.0)]).unwrap();
        let mut table = ObstacleTable::default();
        table.apply(crate::feeds::ObstacleUpdate::Upsert(
            "O1".into(),
            crate::feeds::TrackedObstacle {
                shape: ShapeMsg::Ball { radius: 1.0 },
                position: Vector3::new(8.0, 19.0, 2.0),
                yaw: 0.0,
                velocity: Vector3::zeros(),
                sender_t: 0.0,
                received_s: 0.0,
                is_virtual: true,
            },
        ));
        for k in 0..5 {
            live.cycle(
                0.1 * k as f64,
                &Vector3::new(8.0, 15.0 + 0.1 * k as f64, 3.0),
                1.5,
                None,
                &table,
            );
        }
        drop(live);
        let len = std::fs::metadata(&file).unwrap().len();
        assert!(len > 100, "{len} bytes");
        assert!(matches!(
            LiveBand::open(&RerunTarget::Spawn, &[]),
            Err(LiveError::Target(RerunTarget::Spawn))
        ));
    }
}
