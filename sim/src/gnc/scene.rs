//! What the recording sees of a run: the fixed scene and one snapshot per GNC step.

use nalgebra::Vector4;
use seaband_autopilot::{ControlReference, wrap_angle};
use seaband_planner::{Band, Vec3};

use super::run::{NetState, SimObstacle};
use super::{arr, yaw_quat};
use crate::build::BuiltWorld;
use crate::physics::PhysicsWorld;
use crate::telemetry::{
    BubbleForces as TBubbleForces, Estimate, Pose as TPose, Scene, SceneObstacle, SeafloorGeometry,
    ShapeGeometry, Snapshot, Tracking,
};

/// The fixed part of the scene for telemetry.
pub fn scene_of(built: &BuiltWorld) -> Scene {
    let size = vehicle_box(&built.vehicle);
    let mut obstacles: Vec<SceneObstacle> = built
        .obstacles
        .iter()
        .map(|o| SceneObstacle {
            name: o.name.clone(),
            geometry: o.geometry.clone(),
            is_net: false,
        })
        .collect();
    for pen in &built.net_pens {
        obstacles.push(SceneObstacle {
            name: pen.name.clone(),
            geometry: ShapeGeometry::Mesh {
                vertices: pen.rest_vertices().to_vec(),
                triangles: pen.triangles().to_vec(),
            },
            is_net: true,
        });
    }
    let mut xs: Vec<f64> = built.mission.iter().map(|p| p[0]).collect();
    let mut ys: Vec<f64> = built.mission.iter().map(|p| p[1]).collect();
    xs.push(built.start[0]);
    ys.push(built.start[1]);
    for o in &built.obstacles {
        let p = o.motion.at(0.0).position;
        xs.push(p[0]);
        ys.push(p[1]);
    }
    for pen in &built.net_pens {
        xs.extend([pen.center[0] - pen.radius, pen.center[0] + pen.radius]);
        ys.extend([pen.center[1] - pen.radius, pen.center[1] + pen.radius]);
    }
    let (x0, x1) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    let (y0, y1) = ys
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(*y), b.max(*y)));
    let pad = 0.15 * (x1 - x0).max(y1 - y0).max(4.0);
    Scene {
        world_name: built.name.clone(),
        vehicle_name: built.vehicle.name.clone(),
        vehicle_size: size,
        waypoints: built.mission.clone(),
        acceptance_radius: built.acceptance_radius,
        obstacles,
        seafloor: SeafloorGeometry::of(&built.seafloor),
        extent: [x0 - pad, x1 + pad, y0 - pad, y1 + pad],
        d_safe: built.band.d_safe,
        thruster_names: built
            .vehicle
            .thrusters
            .iter()
            .map(|t| t.name.clone())
            .collect(),
        bubble_radius_range: [built.band.r_min, built.band.r_max],
    }
}

fn vehicle_box(model: &seaband_vehicles::VehicleModel) -> [f64; 3] {
    for c in &model.collision {
        if let seaband_vehicles::CollisionShape::Box { size, .. } = c {
            return [size.x, size.y, size.z];
        }
    }
    [0.6, 0.45, 0.35]
}

#[allow(clippy::too_many_arguments)]
pub(super) fn snapshot(
    t: f64,
    truth: &crate::hydro::VehicleState,
    band: Option<&Band>,
    obstacles: &[SimObstacle],
    reference: &ControlReference,
    thrust: &crate::thrusters::ThrustReport,
    estimate: Option<(Vector4<f64>, Vector4<f64>, seaband_autopilot::Vector12)>,
    planner_us: f64,
    nets: &[NetState],
    physics: &PhysicsWorld,
    built: &BuiltWorld,
) -> Snapshot {
    let p = Vec3::new(truth.eta[0], truth.eta[1], truth.eta[2]);
    let mut clearances: Vec<f64> = obstacles.iter().map(|o| o.distance(&p)).collect();
    clearances.extend(nets.iter().filter_map(|n| n.clearance(physics, &p)));
    let forces = band
        .map_or(&[][..], |b| b.forces())
        .iter()
        .map(|f| TBubbleForces {
            internal: arr(&f.internal),
            obstacle: arr(&f.obstacle),
            surface: arr(&f.surface),
            seafloor: arr(&f.seafloor),
            net: arr(&f.net),
        })
        .collect();
    let names = ["x", "y", "z", "psi", "u", "v", "w", "r"];
    let estimates = match estimate {
        Some((eta, nu, sd)) => (0..8)
            .map(|i| {
                let (e, tr) = if i < 4 {
                    (eta[i], truth.eta[i])
                } else {
                    (nu[i - 4], truth.nu[i - 4])
                };
                (
                    names[i],
                    Estimate {
                        estimate: e,
                        truth: tr,
                        sigma: sd[i],
                    },
                )
            })
            .collect(),
        None => Vec::new(),
    };
    Snapshot {
        time_s: t,
        vehicle: Some(TPose {
            position: arr(&p),
            rotation_xyzw: yaw_quat(truth.eta[3]),
        }),
        bubbles: band
            .map_or(&[][..], |b| b.bubbles())
            .iter()
            .map(|b| (arr(&b.center), b.radius))
            .collect(),
        bubble_forces: forces,
        obstacle_poses: obstacles
            .iter()
            .map(|o| TPose {
                position: o.placement.position,
                rotation_xyzw: yaw_quat(o.placement.yaw),
            })
            .chain(built.net_pens.iter().map(|_| TPose::at([0.0; 3])))
            .collect(),
        net_vertices: built
            .net_pens
            .iter()
            .zip(nets)
            .filter(|(_, n)| !n.vertices.is_empty())
            .map(|(pen, n)| (pen.name.clone(), n.vertices.clone()))
            .collect(),
        u: Tracking {
            reference: reference.v_d.x,
            response: truth.nu[0],
        },
        v: Tracking {
            reference: reference.v_d.y,
            response: truth.nu[1],
        },
        w: Tracking {
            reference: reference.v_d.z,
            response: truth.nu[2],
        },
        psi: Tracking {
            reference: wrap_angle(reference.psi_d),
            response: truth.eta[3],
        },
        clearances,
        seafloor_clearance: built.seafloor.z_max(p.x, p.y).map(|z| z - p.z),
        thrusters: thrust
            .forces
            .iter()
            .zip(thrust.saturated.iter())
            .map(|(f, s)| (*f, *s))
            .collect(),
        estimates,
        planner_time_s: planner_us * 1e-6,
        bubble_count: band.map_or(0, |b| b.bubbles().len()),
    }
}
