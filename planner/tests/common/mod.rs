//! Geometry and a kinematic GNC loop shared by the fallback tests (`fallback_scenarios.rs`,
//! `fallback_properties.rs`). Coordinates NED (z = depth), metres; all obstacles are in the
//! configuration space (already grown by the vehicle, Eq. 4), as the simulator gives them to
//! the planner. The simulator's stuck worlds are meant to be these same shapes in TOML.

#![allow(dead_code)]

use seaband_planner::global::{Fallback, FallbackParams, FallbackReport};
use seaband_planner::guidance::{GuidanceParams, guidance};
use seaband_planner::{
    Band, BandParams, BandStatus, Obstacle, ObstacleKind, ObstacleSet, Seafloor, UpdateReport, Vec3,
};

/// An axis-aligned slab (a wall) between two corners, rotated by `yaw` about `pivot`.
pub fn slab(lo: Vec3, hi: Vec3, yaw: f64, pivot: Vec3) -> Obstacle {
    let c = (lo + hi) * 0.5;
    let (s, co) = yaw.sin_cos();
    let d = c - pivot;
    let rc = pivot + Vec3::new(co * d.x - s * d.y, s * d.x + co * d.y, d.z);
    Obstacle::cuboid(rc, (hi - lo) * 0.5, yaw)
}

/// Rotates a point by `yaw` about `pivot` (about the z axis).
pub fn rotate(p: Vec3, yaw: f64, pivot: Vec3) -> Vec3 {
    let (s, co) = yaw.sin_cos();
    let d = p - pivot;
    pivot + Vec3::new(co * d.x - s * d.y, s * d.x + co * d.y, d.z)
}

/// A net pen: a cylinder wall of `radius` from the surface to `wall_m`, closed by a cone to
/// `tip_m` at the centre; triangles oriented outward (free side outside).
pub fn net_pen(
    center_xy: (f64, f64),
    radius: f64,
    wall_m: f64,
    tip_m: f64,
    segments: u32,
) -> Obstacle {
    let (cx, cy) = center_xy;
    let rows = 4;
    let mut v = Vec::new();
    for r in 0..=rows {
        let z = wall_m * r as f64 / rows as f64;
        for k in 0..segments {
            let a = std::f64::consts::TAU * k as f64 / segments as f64;
            v.push(Vec3::new(cx + radius * a.cos(), cy + radius * a.sin(), z));
        }
    }
    let tip = v.len() as u32;
    v.push(Vec3::new(cx, cy, tip_m));
    let mut idx = Vec::new();
    let at = |r: u32, k: u32| r * segments + (k % segments);
    for r in 0..rows {
        for k in 0..segments {
            // outward normals: (a, b, c) counter-clockwise seen from outside
            idx.push([at(r, k), at(r + 1, k), at(r, k + 1)]);
            idx.push([at(r, k + 1), at(r + 1, k), at(r + 1, k + 1)]);
        }
    }
    for k in 0..segments {
        idx.push([at(rows, k), tip, at(rows, k + 1)]);
    }
    Obstacle::net(v, idx).unwrap()
}

/// A world for the fallback: obstacles, seafloor, start and goal.
pub struct World {
    pub name: &'static str,
    pub obstacles: ObstacleSet,
    pub seafloor: Seafloor,
    pub start: Vec3,
    pub goal: Vec3,
}

/// Total clearance of a point to obstacles, surface and seafloor (brute force over every
/// obstacle, independent of the planner's BVH queries).
pub fn brute_clearance(w: &World, p: &Vec3) -> f64 {
    let mut c = p.z;
    if let Some(z) = w.seafloor.z_max(p.x, p.y) {
        c = c.min(z - p.z);
    }
    for (_, o) in w.obstacles.iter() {
        c = c.min(o.distance(p));
    }
    c
}

/// Smallest brute clearance along a polyline, sampled every `step` metres.
pub fn sampled_clearance(w: &World, pts: &[Vec3], step: f64) -> f64 {
    let mut best = f64::INFINITY;
    for s in pts.windows(2) {
        let n = ((s[1] - s[0]).norm() / step).ceil().max(1.0) as usize;
        for k in 0..=n {
            let p = s[0] + (s[1] - s[0]) * (k as f64 / n as f64);
            best = best.min(brute_clearance(w, &p));
        }
    }
    best
}

/// The band's polyline.
pub fn polyline(band: &Band) -> Vec<Vec3> {
    band.bubbles().iter().map(|b| b.center).collect()
}

/// What a kinematic run did.
#[derive(Debug, Default)]
pub struct Run {
    pub steps: usize,
    pub reached: bool,
    pub ok_updates: usize,
    pub blocked_updates: usize,
    pub stuck_seen: bool,
    pub searching_seen: bool,
    pub reseeds: u32,
    /// Steps with the band held on the global path.
    pub held_steps: usize,
    /// An update reported Ok while the polyline was in collision (must never happen).
    pub ok_in_collision: Option<String>,
    /// Status of the last update.
    pub last: Option<UpdateReport>,
    /// Largest work of one fallback step.
    pub max_work: u32,
    /// Smallest true clearance of the vehicle along its track.
    pub track_clearance: f64,
}

/// The GNC loop of the fallback's docs at 10 Hz with a kinematic vehicle: it moves at the
/// guidance law's speed (Eq. 26, field preset) towards the band's second bubble, and stops
/// where that would take it into an obstacle (a wall stops it).
pub fn run(w: &World, params: BandParams, fallback: FallbackParams, max_steps: usize) -> Run {
    let dt = 0.1;
    let gp = GuidanceParams::field();
    let mut band = Band::new(params, w.start, &[w.goal]).unwrap();
    let mut fb = Fallback::new(fallback).unwrap();
    let mut vehicle = w.start;
    let mut out = Run {
        track_clearance: f64::INFINITY,
        ..Run::default()
    };
    for step in 0..max_steps {
        out.steps = step + 1;
        let report = band.update(vehicle, &w.obstacles, &w.seafloor);
        check_status(w, &band, &report, &mut out);
        let f: FallbackReport = fb.step(dt, &mut band, &report, &w.obstacles, &w.seafloor);
        out.stuck_seen |= f.progress.is_stuck();
        out.max_work = out.max_work.max(f.work);
        if let Some(seaband_planner::global::SearchStatus::Searching { .. }) = f.search {
            out.searching_seen = true;
        }
        if f.holding {
            out.held_steps += 1;
        }
        if let Some(r) = f.reseeded {
            check_status(w, &band, &r, &mut out);
        }
        out.reseeds = fb.reseeds();
        out.last = Some(report);
        if band.is_finished() {
            out.reached = true;
            break;
        }
        let g = guidance(&gp, band.params(), band.bubbles(), vehicle, 0.0);
        if let Some(next) = band.bubbles().get(1) {
            let d = next.center - vehicle;
            let step_m = (g.speed * dt).min(d.norm());
            if step_m > 0.0 {
                let candidate = vehicle + d.normalize() * step_m;
                if brute_clearance(w, &candidate) > 0.0 {
                    vehicle = candidate;
                }
            }
        }
        out.track_clearance = out.track_clearance.min(brute_clearance(w, &vehicle));
    }
    out
}

fn check_status(w: &World, band: &Band, r: &UpdateReport, out: &mut Run) {
    match r.status {
        BandStatus::Ok => {
            out.ok_updates += 1;
            let c = sampled_clearance(w, &polyline(band), 0.1);
            if c <= 0.0 && out.ok_in_collision.is_none() {
                out.ok_in_collision = Some(format!(
                    "{}: Ok with sampled clearance {c} (report {r:?})",
                    w.name
                ));
            }
        }
        BandStatus::Blocked(_) => out.blocked_updates += 1,
        BandStatus::Degraded(_) => {}
    }
}

/// Nets of a world (for tests that need them).
pub fn is_net(o: &Obstacle) -> bool {
    o.kind == ObstacleKind::Net
}
