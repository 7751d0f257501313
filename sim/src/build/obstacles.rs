//! Obstacles: the parry shape of each `[[obstacles]]` entry (true, and grown by the
//! vehicle's clearance radius for the planner: configuration space, Eq. 4), its geometry
//! for the recording, its footprint and motion; and the net pens.

use std::path::Path;

use parry3d_f64::math::Vector as PVec;
use parry3d_f64::shape::SharedShape;
use seaband_planner::{Obstacle, ObstacleKind, Vec3, pose_from_translation_yaw};

use super::{BuiltObstacle, Findings};
use crate::motion::Motion;
use crate::net_pen::NetPen;
use crate::scenario::{ShapeSection, WorldFile};
use crate::telemetry::ShapeGeometry;

/// The world's obstacles, in file order; errors and warnings name `obstacles[i].shape`.
pub(super) fn obstacles(found: &mut Findings<'_>) -> Vec<BuiltObstacle> {
    let world = found.world;
    let f = &world.file;
    let mut obstacles = Vec::new();
    for (i, o) in f.obstacles.iter().enumerate() {
        let field = format!("obstacles[{i}].shape");
        let (shape, geometry, footprint_m) = match build_shape(&o.shape, &world.base_dir) {
            Ok(x) => x,
            Err(e) => {
                found.error(&field, e, "");
                continue;
            }
        };
        let yaw = o.yaw_deg.to_radians();
        let obstacle = Obstacle {
            shape,
            pose: pose_from_translation_yaw(v3(o.position), yaw),
            velocity: Vec3::zeros(),
            kind: ObstacleKind::Solid,
        };
        if let Err(e) = obstacle.validate() {
            found.error(&field, format!("invalid obstacle `{}`: {e}", o.name), "");
        }
        let inflate = f.vehicle.clearance_radius_m;
        let planner_obstacle = match inflated(&o.shape, inflate) {
            Some(shape) => Obstacle {
                shape,
                ..obstacle.clone()
            },
            None => {
                if inflate > 0.0 {
                    found.warning(
                        &field,
                        format!(
                            "mesh `{}` cannot be inflated by clearance_radius_m; the planner sees it as written",
                            o.name
                        ),
                        None,
                    );
                }
                obstacle.clone()
            }
        };
        obstacles.push(BuiltObstacle {
            name: o.name.clone(),
            obstacle,
            planner_obstacle,
            motion: Motion::new(o.position, yaw, o.motion.as_ref()),
            tracked: o.tracked,
            avoid: o.avoid,
            footprint_m,
            geometry,
        });
    }
    obstacles
}

/// The net pens (`[net_pen]` or `[[net_pens]]`), in file order, each with its name.
pub(super) fn net_pens(f: &WorldFile) -> Vec<NetPen> {
    f.net_pens()
        .into_iter()
        .map(|(name, _, n)| {
            NetPen::new(
                n.center,
                n.diameter_m,
                n.wall_depth_m,
                n.cone_tip_depth_m,
                n.segments.unwrap_or(48),
                n.rings.unwrap_or(8),
                n.deflection_m_per_m2s2.unwrap_or(50.0),
                n.deforming.unwrap_or(true),
            )
            .named(name)
        })
        .collect()
}

fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

fn pv(p: [f64; 3]) -> PVec {
    PVec::new(p[0], p[1], p[2])
}

/// The shape grown by `radius` (m) in every direction (a Minkowski sum with a ball),
/// for the primitives where parry has it exactly; `None` for meshes.
fn inflated(s: &ShapeSection, radius: f64) -> Option<SharedShape> {
    if radius <= 0.0 {
        return None;
    }
    Some(match s {
        ShapeSection::Ball { radius: r } => SharedShape::ball(r + radius),
        ShapeSection::Capsule { a, b, radius: r } => {
            SharedShape::capsule(pv(*a), pv(*b), r + radius)
        }
        ShapeSection::Cuboid { size } => {
            SharedShape::round_cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0, radius)
        }
        ShapeSection::Convex { points } => {
            let pts: Vec<PVec> = points.iter().map(|p| pv(*p)).collect();
            SharedShape::round_convex_hull(&pts, radius)?
        }
        ShapeSection::Mesh { .. } => return None,
    })
}

/// Builds a shape: the parry shape, its geometry for the recording, and its horizontal
/// footprint radius (m).
fn build_shape(
    s: &ShapeSection,
    base_dir: &Path,
) -> Result<(SharedShape, ShapeGeometry, f64), String> {
    Ok(match s {
        ShapeSection::Ball { radius } => (
            SharedShape::ball(*radius),
            ShapeGeometry::Ball { radius: *radius },
            *radius,
        ),
        ShapeSection::Capsule { a, b, radius } => {
            // The capsule is posed at the obstacle's position; its ends stay where written.
            let shape = SharedShape::capsule(pv(*a), pv(*b), *radius);
            let half = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2))
                .sqrt()
                / 2.0;
            let horizontal = (a[0].hypot(a[1])).max(b[0].hypot(b[1]));
            let vertices = capsule_preview(*a, *b, *radius);
            (
                shape,
                if half > 0.0 {
                    vertices
                } else {
                    ShapeGeometry::Ball { radius: *radius }
                },
                horizontal + radius,
            )
        }
        ShapeSection::Cuboid { size } => {
            let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
            (
                SharedShape::cuboid(h[0], h[1], h[2]),
                ShapeGeometry::Cuboid { half_extents: h },
                h[0].hypot(h[1]),
            )
        }
        ShapeSection::Convex { points } => {
            let pts: Vec<PVec> = points.iter().map(|p| pv(*p)).collect();
            let shape = SharedShape::convex_hull(&pts)
                .ok_or_else(|| "the points do not span a volume (degenerate hull)".to_string())?;
            let (vertices, triangles) = match shape.as_convex_polyhedron() {
                Some(c) => {
                    let (v, t) = c.to_trimesh();
                    (
                        v.iter().map(|p| [p.x, p.y, p.z]).collect(),
                        t.iter().map(|t| [t[0], t[1], t[2]]).collect(),
                    )
                }
                None => (Vec::new(), Vec::new()),
            };
            let footprint = points.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
            (
                shape,
                ShapeGeometry::Mesh {
                    vertices,
                    triangles,
                },
                footprint,
            )
        }
        ShapeSection::Mesh {
            file,
            scale,
            vertices,
            triangles,
        } => {
            let (verts, tris) = match file {
                Some(f) => {
                    let text = std::fs::read_to_string(base_dir.join(f))
                        .map_err(|e| format!("cannot read mesh `{f}`: {e}"))?;
                    crate::obj::parse_obj(&text).map_err(|e| format!("mesh `{f}`: {e}"))?
                }
                None => (vertices.clone(), triangles.clone()),
            };
            let k = scale.unwrap_or(1.0);
            let verts: Vec<[f64; 3]> = verts
                .iter()
                .map(|v| [v[0] * k, v[1] * k, v[2] * k])
                .collect();
            let o = Obstacle::trimesh(verts.iter().map(|v| v3(*v)).collect(), tris.clone())
                .map_err(|e| e.to_string())?;
            let footprint = verts.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
            (
                o.shape,
                ShapeGeometry::Mesh {
                    vertices: verts,
                    triangles: tris,
                },
                footprint,
            )
        }
    })
}

/// A capsule's geometry for the recording: a 12-sided tube between its ends (the round
/// caps are left out; at rope radii they are invisible).
fn capsule_preview(a: [f64; 3], b: [f64; 3], radius: f64) -> ShapeGeometry {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let axis = [d[0] / len, d[1] / len, d[2] / len];
    // Two unit vectors orthogonal to the axis.
    let helper = if axis[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let e1 = {
        let c = cross(axis, helper);
        let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        [c[0] / n, c[1] / n, c[2] / n]
    };
    let e2 = cross(axis, e1);
    let n = 12;
    let mut vertices = Vec::new();
    for end in [a, b] {
        for j in 0..n {
            let t = core::f64::consts::TAU * j as f64 / n as f64;
            let (s, c) = t.sin_cos();
            vertices.push([
                end[0] + radius * (c * e1[0] + s * e2[0]),
                end[1] + radius * (c * e1[1] + s * e2[1]),
                end[2] + radius * (c * e1[2] + s * e2[2]),
            ]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n as u32 {
        let k = (j + 1) % n as u32;
        triangles.push([j, k, j + n as u32]);
        triangles.push([k, k + n as u32, j + n as u32]);
    }
    ShapeGeometry::Mesh {
        vertices,
        triangles,
    }
}
