//! The net pen of the paper's Sec. 5.1 (case 2): a flexible cylinder with a
//! conic bottom (50 m diameter is the standard Atlantic-salmon pen).
//!
//! The paper simulated the net with the structural model of Su et al. (2021)
//! in FhSim. seaband uses a documented **kinematic** stand-in that gives the
//! planner and the contacts a net that moves the way a pen does, at a cost
//! that keeps whole runs faster than 100× real time:
//!
//! * the floating collar (z = 0) stays put;
//! * every net vertex at depth `z` is swept horizontally with the current
//!   `U` by `δ(z) = c · |U| · U · (z / z_tip)^{3/2}` (drag grows with `U²`,
//!   the collar holds the top, the bottom weight is free to swing), with
//!   `c` the world's `deflection_m_per_m2s2`;
//! * the swept bottom lifts by `0.3 |δ(z)| (z / z_tip)^{1/2}` (the cone rises
//!   as it is dragged sideways);
//! * waves add the water-particle displacement at the vertex (decaying with
//!   depth) when a wave displacement function is given: in a run the Airy
//!   displacement of [`Waves::displacement`] (the time integral of the orbital
//!   velocity, decaying as `e^{−k_i z}` like the kinematics), skipped below half
//!   the peak wavelength ([`wave_cutoff_depth`], where it is < 5 % of the surface's).
//!
//! In a run the pen exists twice: as a fixed Rapier collider (contacts) and as a
//! net of the planner's `ObstacleSet` (the band's Eq. 31). [`NetPen::follow_water`]
//! deforms both once per update; the planner's net is replaced in place and keeps
//! its `ObstacleId`, so the band's remembered free side of the net survives the
//! update (a new id each second would reset it and grow the band's memory).
//!
//! The mesh is a wall of `rings` bands of `segments` quads down to the wall
//! depth, then a cone to the tip, with every triangle's normal pointing out
//! of the pen. It is open at the top (the collar), as a pen is.

use nalgebra::Vector3;
use rapier3d_f64::prelude::ColliderHandle;
use seaband_planner::{Obstacle, ObstacleId, ObstacleSet, Vec3};

use crate::environment::Waves;
use crate::physics::PhysicsWorld;

/// Depth (m) below which the net's vertices skip the wave displacement: half the peak
/// wavelength `λ_p/2 = g T_p²/(4π)`, where `e^{−k_p d} = e^{−π}` (4.3 % of the surface's).
pub fn wave_cutoff_depth(waves: &Waves) -> f64 {
    0.5 * crate::environment::waves::G_M_S2 * waves.config.tp_s.powi(2) / core::f64::consts::TAU
}

/// The net pen's geometry and deformation.
#[derive(Debug, Clone, PartialEq)]
pub struct NetPen {
    /// Name in expectations, metrics and recordings (`net` unless the world names it).
    pub name: String,
    /// Centre at the surface `[x, y]` (m).
    pub center: [f64; 2],
    /// Radius of the wall (m).
    pub radius: f64,
    /// Depth of the cylindrical wall (m).
    pub wall_depth: f64,
    /// Depth of the cone's tip (m).
    pub tip_depth: f64,
    /// Deflection coefficient `c` (m per (m/s)²).
    pub deflection: f64,
    /// Whether it deforms.
    pub deforming: bool,
    rest: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl NetPen {
    /// A pen centred at `center` (m) with `diameter`, wall depth and tip depth (m),
    /// `segments` around and `rings` down the wall.
    pub fn new(
        center: [f64; 2],
        diameter: f64,
        wall_depth: f64,
        tip_depth: f64,
        segments: usize,
        rings: usize,
        deflection: f64,
        deforming: bool,
    ) -> Self {
        let radius = diameter / 2.0;
        let segments = segments.max(8);
        let rings = rings.max(1);
        let cone_rings = (rings / 2).max(2);
        let mut rest = Vec::new();
        // Wall rings k = 0..=rings, then cone rings, then the tip.
        let mut ring_count = 0;
        for k in 0..=rings {
            let z = wall_depth * k as f64 / rings as f64;
            push_ring(&mut rest, center, radius, z, segments);
            ring_count += 1;
        }
        for k in 1..cone_rings {
            let s = k as f64 / cone_rings as f64;
            let z = wall_depth + (tip_depth - wall_depth) * s;
            push_ring(&mut rest, center, radius * (1.0 - s), z, segments);
            ring_count += 1;
        }
        let tip = rest.len() as u32;
        rest.push([center[0], center[1], tip_depth]);
        let n = segments as u32;
        let mut triangles = Vec::new();
        for r in 0..(ring_count - 1) as u32 {
            for j in 0..n {
                let a = r * n + j;
                let b = r * n + (j + 1) % n;
                let c = (r + 1) * n + j;
                let d = (r + 1) * n + (j + 1) % n;
                // Outward normals (right-hand rule in NED); pinned by the test
                // `orientation_is_outward`.
                triangles.push([a, b, c]);
                triangles.push([b, d, c]);
            }
        }
        let last = (ring_count as u32 - 1) * n;
        for j in 0..n {
            triangles.push([last + j, last + (j + 1) % n, tip]);
        }
        Self {
            name: "net".to_string(),
            center,
            radius,
            wall_depth,
            tip_depth,
            deflection,
            deforming,
            rest,
            triangles,
        }
    }

    /// The same pen named `name`.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Triangles (indices into the vertices), normals pointing out of the pen.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Vertices at rest (m, NED).
    pub fn rest_vertices(&self) -> &[[f64; 3]] {
        &self.rest
    }

    /// Deformed vertices for a current velocity `current` (m/s, NED horizontal) and an
    /// optional wave displacement at a point, written into `out`.
    pub fn deform_into(
        &self,
        current: [f64; 2],
        wave_displacement: Option<&dyn Fn([f64; 3]) -> [f64; 3]>,
        out: &mut Vec<[f64; 3]>,
    ) {
        out.clear();
        if !self.deforming {
            out.extend_from_slice(&self.rest);
            return;
        }
        let speed = (current[0] * current[0] + current[1] * current[1]).sqrt();
        for p in &self.rest {
            let s = (p[2] / self.tip_depth).clamp(0.0, 1.0);
            let k = self.deflection * speed * s.powf(1.5);
            let (dx, dy) = (k * current[0], k * current[1]);
            let lift = 0.3 * (dx * dx + dy * dy).sqrt() * s.sqrt();
            let mut q = [p[0] + dx, p[1] + dy, p[2] - lift];
            if let Some(w) = wave_displacement
                && p[2] > 0.0
            {
                let d = w(*p);
                q[0] += d[0];
                q[1] += d[1];
                q[2] += d[2];
            }
            out.push(q);
        }
    }

    /// Deforms the pen for the water of `physics` at time `t_s` (s): the current and the
    /// waves' Airy displacement (module docs), written into `vertices`; then gives the new
    /// mesh to the Rapier collider `collider` and to the planner's net `planner` (set and
    /// id), which is replaced in place under the same id ([`ObstacleSet::replace`]).
    /// A mesh parry rejects (never for a finite pen) leaves both as they were.
    pub fn follow_water(
        &self,
        physics: &mut PhysicsWorld,
        collider: Option<ColliderHandle>,
        planner: Option<(&mut ObstacleSet, ObstacleId)>,
        t_s: f64,
        vertices: &mut Vec<[f64; 3]>,
    ) {
        let cur = physics.environment.current.velocity_world();
        let waves = physics.environment.waves.as_ref();
        let cutoff = waves.map_or(0.0, wave_cutoff_depth);
        let wave_fn = |p: [f64; 3]| -> [f64; 3] {
            match waves {
                Some(w) if p[2] < cutoff => {
                    let d = w.displacement(&Vector3::new(p[0], p[1], p[2]), t_s);
                    [d.x, d.y, d.z]
                }
                _ => [0.0; 3],
            }
        };
        self.deform_into([cur.x, cur.y], Some(&wave_fn), vertices);
        let vs: Vec<Vec3> = vertices
            .iter()
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let Ok(net) = Obstacle::net(vs, self.triangles.clone()) else {
            return;
        };
        if let Some(c) = collider.and_then(|c| physics.rapier.colliders.get_mut(c)) {
            c.set_shape(net.shape.clone());
        }
        if let Some((set, id)) = planner {
            let _ = set.replace(id, net);
        }
    }

    /// Whether a point is inside the pen at rest (within the wall radius and above the cone).
    pub fn contains_at_rest(&self, p: [f64; 3]) -> bool {
        let r = ((p[0] - self.center[0]).powi(2) + (p[1] - self.center[1]).powi(2)).sqrt();
        if p[2] < 0.0 || p[2] > self.tip_depth {
            return false;
        }
        let r_allowed = if p[2] <= self.wall_depth {
            self.radius
        } else {
            self.radius * (self.tip_depth - p[2]) / (self.tip_depth - self.wall_depth)
        };
        r < r_allowed
    }
}

fn push_ring(out: &mut Vec<[f64; 3]>, center: [f64; 2], radius: f64, z: f64, segments: usize) {
    for j in 0..segments {
        let a = core::f64::consts::TAU * j as f64 / segments as f64;
        out.push([
            center[0] + radius * a.cos(),
            center[1] + radius * a.sin(),
            z,
        ]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pen() -> NetPen {
        NetPen::new([0.0, 0.0], 50.0, 15.0, 25.0, 48, 8, 50.0, true)
    }

    #[test]
    fn orientation_is_outward() {
        let pen = pen();
        let v = pen.rest_vertices();
        for t in pen.triangles() {
            let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            let centroid = [
                (a[0] + b[0] + c[0]) / 3.0,
                (a[1] + b[1] + c[1]) / 3.0,
                (a[2] + b[2] + c[2]) / 3.0,
            ];
            // Outward: away from the pen's axis, or downward on the cone.
            let out = [centroid[0], centroid[1], centroid[2] - 15.0];
            let dot = n[0] * out[0] + n[1] * out[1] + n[2] * out[2].max(0.0);
            assert!(dot > 0.0, "triangle {t:?} points inward");
        }
    }

    /// Issue 10 §1.3: a run deforms the net once per simulated second; the planner's net keeps
    /// its id, the band remembers one free side for it, and that side survives the updates.
    #[test]
    fn following_the_water_keeps_the_planners_net_and_the_bands_side() {
        use crate::environment::{Current, CurrentModel, Environment, Waves, WavesConfig};
        use crate::physics::{BodyKind, PhysicsConfig};
        use seaband_planner::{Band, BandParams, NetSide, Seafloor};

        let pen = pen();
        let mut physics = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
        physics.environment = Environment {
            current: Current {
                speed_m_s: 0.2,
                direction_rad: core::f64::consts::FRAC_PI_2,
                model: CurrentModel::AppendixA,
            },
            waves: Some(Waves::new(&WavesConfig::default()).unwrap()),
        };
        let rest: Vec<Vec3> = pen
            .rest_vertices()
            .iter()
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let net = Obstacle::net(rest, pen.triangles().to_vec()).unwrap();
        let body = physics
            .add_body("net", net.shape.clone(), net.pose, BodyKind::Fixed)
            .unwrap();
        let collider = physics.rapier.bodies[body].colliders().first().copied();
        let mut set = ObstacleSet::new();
        let id = set.insert(net);
        // The vehicle inside the pen, 2 m from the wall: the inside is the free side.
        let inside = Vec3::new(0.0, 23.0, 8.0);
        let mut band = Band::new(
            BandParams::simulation(),
            inside,
            &[Vec3::new(4.0, 22.0, 8.0)],
        )
        .unwrap();
        band.update(inside, &set, &Seafloor::None);
        assert_eq!(band.net_free_side(id), Some(NetSide::Inside));
        // Then 60 simulated seconds in which the vehicle is seen 2 m outside (a band that
        // crossed, an estimate across the panel): the side must not reset to "outside".
        let outside = Vec3::new(0.0, 27.0, 8.0);
        let probe = Vec3::new(0.0, 24.0, 8.0);
        let d_rest = set.get(id).unwrap().distance(&probe);
        let mut verts = Vec::new();
        for second in 1..=60 {
            let t = second as f64;
            pen.follow_water(&mut physics, collider, Some((&mut set, id)), t, &mut verts);
            band.update(outside, &set, &Seafloor::None);
            assert_eq!(set.len(), 1, "t = {t}");
            assert!(set.get(id).is_some(), "t = {t}: the net's id changed");
            assert_eq!(band.remembered_net_sides(), 1, "t = {t}");
            assert_eq!(band.net_free_side(id), Some(NetSide::Inside), "t = {t}");
        }
        // Both copies did follow the current: the east wall, 1 m east of the probe at rest,
        // is swept east by c |U| U (8/25)^{3/2} = 0.36 m at 8 m depth.
        let d_planner = set.get(id).unwrap().distance(&probe);
        let c = &physics.rapier.colliders[collider.unwrap()];
        let q = parry3d_f64::math::Vector::new(probe.x, probe.y, probe.z);
        let d_rapier = (c.shared_shape().project_point(c.position(), q, true).point - q).length();
        assert!(
            d_planner > d_rest + 0.2,
            "planner net {d_planner} vs rest {d_rest}"
        );
        assert!(
            (d_rapier - d_planner).abs() < 1e-9,
            "Rapier {d_rapier}, planner {d_planner}"
        );
    }

    #[test]
    fn current_sweeps_the_bottom_not_the_collar() {
        let pen = pen();
        let mut out = Vec::new();
        pen.deform_into([0.0, 0.2], None, &mut out);
        let rest = pen.rest_vertices();
        // Collar ring (z = 0) unchanged.
        for j in 0..48 {
            assert_eq!(out[j], rest[j]);
        }
        // Tip swept east by c |U| U = 50 · 0.2 · 0.2 = 2 m and lifted.
        let tip = out.last().unwrap();
        assert!((tip[1] - 2.0).abs() < 1e-12, "{tip:?}");
        assert!(tip[2] < 25.0);
        assert!(pen.contains_at_rest([0.0, 0.0, 10.0]));
        assert!(!pen.contains_at_rest([30.0, 0.0, 10.0]));
        assert!(!pen.contains_at_rest([20.0, 0.0, 24.0]));
    }
}
