//! Where the recording's 3D view looks from, and the blueprint that lays the views out.

use super::super::blueprint::{self, LayoutInput};
use super::super::geometry::p32;
use super::super::series::re_log_warn;
use super::RerunSink;
use crate::telemetry::Scene;

/// The layout of a scene spanning `extent` (m, `[x_min, x_max, y_min, y_max]`) and
/// `depth_range` (m), with its floor at `floor_depth` (m) if it has one.
pub(super) fn layout(
    extent: [f64; 4],
    depth_range: [f64; 2],
    floor_depth: Option<f64>,
    scene: &Scene,
) -> LayoutInput {
    // The camera: from the south-west, above the surface, looking north-east
    // and down at the middle of the scene, far enough to see all of it.
    let centre = [
        (extent[0] + extent[1]) / 2.0,
        (extent[2] + extent[3]) / 2.0,
        (depth_range[0] + depth_range[1]) / 2.0,
    ];
    let span = (extent[1] - extent[0])
        .max(extent[3] - extent[2])
        .max(depth_range[1] - depth_range[0]);
    let dir = [-0.80, -0.40, -0.45];
    let eye = [0, 1, 2].map(|k| centre[k] + 0.9 * span * dir[k]);
    LayoutInput {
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
        grid_depth_m: floor_depth.unwrap_or(depth_range[1]) as f32,
        thrusters: scene.thruster_names.clone(),
        ekf_states: Vec::new(),
    }
}

impl RerunSink {
    /// Sends the blueprint once (the EKF plots known by then included).
    pub(super) fn send_blueprint(&mut self) {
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
}
