//! Exact clearance checks in the configuration space of Eq. (3)–(4): obstacles (already grown
//! by the vehicle, Eq. 4), the sea surface `z = 0` and the seafloor `z_max(x, y)`.
//!
//! * Obstacle clearance of a point: the exact distance to the nearest obstacle surface
//!   ([`Obstacle::query`], signed for solids, unsigned for nets and open meshes), capped.
//! * Segments: parry's exact segment–shape distance (a ball takes the point–segment fast
//!   path); for shape pairs parry does not support (heightfield obstacles) a conservative
//!   sphere tracing with exact point distances. Segment distances to closed meshes and
//!   heightfields are distances to their *surface*; a segment with both ends outside cannot be
//!   inside without crossing the surface, and every caller checks the ends first.
//! * Surface: `z ≥ c` along a segment holds iff it holds at both ends.
//! * Seafloor: `z_max(x, y) − z ≥ c`, exactly for a flat floor and, for a grid, by splitting
//!   the segment at every grid line, where the bilinear `z_max` along the segment is a
//!   quadratic in the segment parameter (minimised in closed form).
//!
//! Obstacle distances are 1-Lipschitz in the point, so a point with obstacle clearance `c`
//! certifies that every point within `c − t` of it has clearance ≥ `t` without a query
//! ([`segment_certified`]). The seafloor's vertical clearance is not 1-Lipschitz on slopes and
//! is never certified this way.

use parry3d_f64::math::Pose;
use parry3d_f64::shape::Segment;

use crate::Vec3;
use crate::numerics::{from_glam, to_glam};
use crate::obstacle::{Bounded, Obstacle, ObstacleId, ObstacleSet};
use crate::seafloor::Seafloor;

/// Exact clearance of `p` to the nearest obstacle \[m\] (negative inside a solid), or `cap`
/// when nothing is closer than `cap`. A non-finite answer from an obstacle counts as 0
/// (conservative).
pub fn obstacle_clearance(obstacles: &ObstacleSet, p: &Vec3, cap: f64) -> f64 {
    let mut best = cap;
    obstacles.for_each_near(p, cap.max(0.0), |_, o| {
        let d = obstacle_distance_below(o, p, best);
        if d < best {
            best = d;
        }
    });
    best
}

/// Exact distance from `p` to `o` \[m\] (signed like [`Obstacle::query`]); 0 when the
/// obstacle gives no finite answer (conservative). Balls take a direct path.
#[inline]
pub fn obstacle_distance(o: &Obstacle, p: &Vec3) -> f64 {
    if let Some(ball) = o.shape.as_ball() {
        let d = (p - from_glam(o.pose.translation)).norm() - ball.radius;
        return if d.is_finite() { d } else { 0.0 };
    }
    o.query(p).map_or(0.0, |q| q.distance)
}

/// [`obstacle_distance`] when only a distance below `limit` \[m\] matters (a mesh's BVH
/// descent stops there, [`Obstacle::query_within`]): the same value whenever it is below
/// `limit`, else a value not below it (`f64::INFINITY`).
#[inline]
fn obstacle_distance_below(o: &Obstacle, p: &Vec3, limit: f64) -> f64 {
    if o.shape.as_ball().is_some() || limit >= f64::MAX || limit.is_nan() {
        return obstacle_distance(o, p);
    }
    match o.query_within(p, limit) {
        Bounded::Within(q) => q.distance,
        Bounded::Beyond => f64::INFINITY,
        Bounded::Invalid => 0.0,
    }
}

/// The obstacles around a point, gathered once (one BVH query) for many exact point
/// clearances nearby: balls are copied, other shapes kept by id.
///
/// For a point `p`, [`LocalObstacles::clearance`] returns
/// `min(min over gathered d(p), radius − ‖p − center‖)`: a lower bound of the true obstacle
/// clearance (an obstacle not gathered is farther than `radius` from the centre), and the
/// exact clearance whenever it is below `radius − ‖p − center‖`.
#[derive(Debug, Clone, Default)]
pub struct LocalObstacles {
    center: Vec3,
    radius: f64,
    balls: alloc::vec::Vec<(Vec3, f64)>,
    others: alloc::vec::Vec<ObstacleId>,
}

impl LocalObstacles {
    /// Gathers the obstacles whose bounding box is within `radius` \[m\] of `center`.
    pub fn gather(&mut self, obstacles: &ObstacleSet, center: &Vec3, radius: f64) {
        self.center = *center;
        self.radius = radius.max(0.0);
        self.balls.clear();
        self.others.clear();
        obstacles.for_each_near(center, self.radius, |id, o| match o.shape.as_ball() {
            Some(b) => self.balls.push((from_glam(o.pose.translation), b.radius)),
            None => self.others.push(id),
        });
    }

    /// Lower bound of the obstacle clearance at `p` (type docs) \[m\].
    pub fn clearance(&self, obstacles: &ObstacleSet, p: &Vec3) -> f64 {
        let mut best = self.radius - (p - self.center).norm();
        for (c, r) in &self.balls {
            // ‖p − c‖ − r < best ⇔ ‖p − c‖² < (best + r)² (for best + r > 0): no root otherwise.
            let d2 = (p - c).norm_squared();
            let reach = best + r;
            if reach <= 0.0 || d2 < reach * reach {
                let d = libm::sqrt(d2) - r;
                if d < best {
                    best = d;
                }
            }
        }
        for id in &self.others {
            let d = obstacles
                .get(*id)
                .map_or(0.0, |o| obstacle_distance_below(o, p, best));
            if d < best {
                best = d;
            }
        }
        if best.is_nan() { 0.0 } else { best }
    }
}

/// The obstacles of a search region, copied once per search step when there are few of them
/// (at most [`RegionObstacles::MAX`]), so that point, gather and segment queries scan a short
/// list instead of walking the BVH. With more obstacles it stays inactive and the callers use
/// the [`ObstacleSet`]'s BVH.
#[derive(Debug, Clone, Default)]
pub struct RegionObstacles {
    entries: alloc::vec::Vec<RegionEntry>,
    active: bool,
}

#[derive(Debug, Clone, Copy)]
struct RegionEntry {
    lo: Vec3,
    hi: Vec3,
    ball: Option<(Vec3, f64)>,
    id: ObstacleId,
}

/// Distance from `p` to the box `[lo, hi]` (0 inside).
#[inline]
fn box_distance(p: &Vec3, lo: &Vec3, hi: &Vec3) -> f64 {
    let d = (lo - p).sup(&(p - hi)).sup(&Vec3::zeros());
    d.norm()
}

impl RegionObstacles {
    /// Largest number of obstacles kept in the list.
    pub const MAX: usize = 64;

    /// Collects the obstacles whose bounding box meets `[lo, hi]`; active when there are at
    /// most [`RegionObstacles::MAX`].
    pub fn build(&mut self, obstacles: &ObstacleSet, lo: &Vec3, hi: &Vec3) {
        self.entries.clear();
        let mut too_many = false;
        obstacles.for_each_in_box(lo, hi, |id, o| {
            if too_many {
                return;
            }
            if self.entries.len() >= Self::MAX {
                too_many = true;
                return;
            }
            let Some(aabb) = o.aabb() else {
                return;
            };
            self.entries.push(RegionEntry {
                lo: from_glam(aabb.mins),
                hi: from_glam(aabb.maxs),
                ball: o
                    .shape
                    .as_ball()
                    .map(|b| (from_glam(o.pose.translation), b.radius)),
                id,
            });
        });
        self.active = !too_many;
        if too_many {
            self.entries.clear();
        }
    }

    /// `true` when the list holds every obstacle of the region.
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// The distance from `p` to `e` when it is below `limit` \[m\] (else a value not below).
    fn distance(&self, obstacles: &ObstacleSet, e: &RegionEntry, p: &Vec3, limit: f64) -> f64 {
        match e.ball {
            Some((c, r)) => (p - c).norm() - r,
            None => obstacles
                .get(e.id)
                .map_or(0.0, |o| obstacle_distance_below(o, p, limit)),
        }
    }

    /// As [`obstacle_clearance`], from the list.
    pub fn clearance(&self, obstacles: &ObstacleSet, p: &Vec3, cap: f64) -> f64 {
        let mut best = cap;
        for e in &self.entries {
            if box_distance(p, &e.lo, &e.hi) < best {
                best = best.min(self.distance(obstacles, e, p, best));
            }
        }
        if best.is_nan() { 0.0 } else { best }
    }

    /// As [`LocalObstacles::gather`], from the list.
    pub fn gather(&self, local: &mut LocalObstacles, center: &Vec3, radius: f64) {
        local.center = *center;
        local.radius = radius.max(0.0);
        local.balls.clear();
        local.others.clear();
        for e in &self.entries {
            if box_distance(center, &e.lo, &e.hi) <= local.radius {
                match e.ball {
                    Some(b) => local.balls.push(b),
                    None => local.others.push(e.id),
                }
            }
        }
    }

    /// As [`segment_obstacles_clear`], from the list.
    pub fn segment_clear(&self, obstacles: &ObstacleSet, a: &Vec3, b: &Vec3, t: f64) -> bool {
        let m = Vec3::repeat(t.max(0.0));
        let lo = a.inf(b) - m;
        let hi = a.sup(b) + m;
        for e in &self.entries {
            if e.lo.x > hi.x
                || e.lo.y > hi.y
                || e.lo.z > hi.z
                || e.hi.x < lo.x
                || e.hi.y < lo.y
                || e.hi.z < lo.z
            {
                continue;
            }
            let clear = match e.ball {
                Some((c, r)) => point_segment_distance(&c, a, b) - r >= t,
                None => match obstacles.get(e.id) {
                    Some(o) => segment_obstacle_clear(o, a, b, t),
                    None => true,
                },
            };
            if !clear {
                return false;
            }
        }
        true
    }
}

/// Vertical clearance to the surface (`z`) and the seafloor (`z_max − z`) at `p` \[m\].
pub fn boundary_clearance(seafloor: &Seafloor, p: &Vec3) -> f64 {
    let floor = seafloor.z_max(p.x, p.y).map_or(f64::INFINITY, |z| z - p.z);
    p.z.min(floor)
}

/// Distance from `p` to the segment `[a, b]` \[m\].
pub fn point_segment_distance(p: &Vec3, a: &Vec3, b: &Vec3) -> f64 {
    (p - crate::obstacle::closest_on_segment(p, a, b)).norm()
}

/// Exact distance from the segment `[a, b]` to obstacle `o` \[m\] (0 when they touch or
/// overlap; for meshes and heightfields the distance to the surface), or `None` when parry
/// does not support the pair.
fn segment_obstacle_distance(o: &Obstacle, a: &Vec3, b: &Vec3) -> Option<f64> {
    if let Some(ball) = o.shape.as_ball() {
        let c = from_glam(o.pose.translation);
        return Some((point_segment_distance(&c, a, b) - ball.radius).max(0.0));
    }
    let seg = Segment::new(to_glam(a), to_glam(b));
    parry3d_f64::query::distance(&Pose::IDENTITY, &seg, &o.pose, &*o.shape)
        .ok()
        .map(|d| d.distance)
        .filter(|d| d.is_finite())
}

/// Conservative sphere tracing: `true` only if every point of `[a, b]` is at least `t` from
/// `o` (exact point distances; steps of `d − t`, giving up below 1 mm).
fn traced_clear(o: &Obstacle, a: &Vec3, b: &Vec3, t: f64) -> bool {
    let len = (b - a).norm();
    let mut s = 0.0;
    for _ in 0..10_000 {
        let p = a + (b - a) * if len > 0.0 { s / len } else { 0.0 };
        let d = obstacle_distance(o, &p);
        if d - t < 1e-3 {
            return false;
        }
        if s >= len {
            return true;
        }
        s = (s + d - t).min(len);
    }
    false
}

/// `true` when every point of `[a, b]` has obstacle clearance ≥ `t` \[m\], assuming both ends
/// are outside every solid (callers check the ends with [`obstacle_clearance`]). Exact.
pub fn segment_obstacles_clear(obstacles: &ObstacleSet, a: &Vec3, b: &Vec3, t: f64) -> bool {
    let m = Vec3::repeat(t.max(0.0));
    let lo = a.inf(b) - m;
    let hi = a.sup(b) + m;
    let mut clear = true;
    obstacles.for_each_in_box(&lo, &hi, |_, o| {
        if !clear {
            return;
        }
        clear = segment_obstacle_clear(o, a, b, t);
    });
    clear
}

/// `true` when the segment `[a, b]` is at least `t` \[m\] from `o`: parry's exact segment
/// distance `d ≥ t` (for a mesh, a BVH descent cut at `t`, which decides `d < t` exactly,
/// [`Obstacle::segment_distance_below`]), or sphere tracing for pairs parry does not support.
fn segment_obstacle_clear(o: &Obstacle, a: &Vec3, b: &Vec3, t: f64) -> bool {
    if o.shape.as_trimesh().is_some() && t.is_finite() {
        let seg = Segment::new(to_glam(a), to_glam(b));
        match o.segment_distance_below(&seg, t) {
            // Below `t` (finite, as `segment_obstacle_distance` requires) or not.
            Some(Some(d)) if d.is_finite() => return d >= t,
            Some(Some(_)) => {}
            Some(None) => return true,
            None => {}
        }
    }
    match segment_obstacle_distance(o, a, b) {
        Some(d) => d >= t,
        None => traced_clear(o, a, b, t),
    }
}

/// `true` when the obstacle clearance bounds `c_a`, `c_b` \[m\] at the ends of a segment of
/// length `len` \[m\] prove that all of it has clearance ≥ `t`: the balls of radius `c − t`
/// around the ends cover the segment (1-Lipschitz distances).
pub fn segment_certified(c_a: f64, c_b: f64, len: f64, t: f64) -> bool {
    c_a >= t && c_b >= t && (c_a - t) + (c_b - t) >= len
}

/// Minimum over the segment `[a, b]` of the seafloor clearance `z_max(x, y) − z` \[m\];
/// `f64::INFINITY` without a seafloor. Exact for a flat floor and for a bilinear grid.
pub fn seafloor_segment_clearance(seafloor: &Seafloor, a: &Vec3, b: &Vec3) -> f64 {
    let end = (|| {
        let za = seafloor.z_max(a.x, a.y)?;
        let zb = seafloor.z_max(b.x, b.y)?;
        Some((za - a.z).min(zb - b.z))
    })()
    .unwrap_or(f64::INFINITY);
    let Seafloor::Heightfield(grid) = seafloor else {
        return end;
    };
    // Split [0, 1] at every grid line crossed (and the grid's edges, where clamping starts).
    let (nx, ny) = grid.dims();
    let (x0, y0) = grid.origin();
    let (dx, dy) = grid.spacing();
    let mut cuts: alloc::vec::Vec<f64> = alloc::vec![0.0, 1.0];
    let mut add_lines = |pa: f64, pb: f64, v0: f64, dv: f64, n: usize| {
        if pa == pb {
            return;
        }
        let (lo, hi) = (pa.min(pb), pa.max(pb));
        let first = libm::ceil((lo - v0) / dv).max(0.0);
        let last = libm::floor((hi - v0) / dv).min((n - 1) as f64);
        let mut k = first;
        // bounded: a segment crossing more lines than the grid has is impossible
        while k <= last && cuts.len() < 2 * (nx + ny) + 4 {
            let t = (v0 + k * dv - pa) / (pb - pa);
            if t > 0.0 && t < 1.0 {
                cuts.push(t);
            }
            k += 1.0;
        }
    };
    add_lines(a.x, b.x, x0, dx, nx);
    add_lines(a.y, b.y, y0, dy, ny);
    cuts.sort_by(f64::total_cmp);
    let q = |t: f64| {
        let p = a + (b - a) * t;
        grid.depth_at(p.x, p.y) - p.z
    };
    let mut best = end;
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        if t1 <= t0 {
            continue;
        }
        // Within a piece the clearance is a quadratic in t: fit it through three points.
        let tm = 0.5 * (t0 + t1);
        let (q0, qm, q1) = (q(t0), q(tm), q(t1));
        best = best.min(q0).min(q1);
        let h = 0.5 * (t1 - t0);
        let c2 = (q0 - 2.0 * qm + q1) / (2.0 * h * h);
        if c2 > 0.0 {
            let c1 = (q1 - q0) / (2.0 * h);
            let s = -c1 / (2.0 * c2); // offset from tm
            if s.abs() < h {
                best = best.min(qm + c1 * s + c2 * s * s);
            }
        }
    }
    best
}

/// `true` when the whole segment keeps at least `t` \[m\] from the surface and the seafloor.
pub fn segment_boundaries_clear(seafloor: &Seafloor, a: &Vec3, b: &Vec3, t: f64) -> bool {
    a.z >= t && b.z >= t && seafloor_segment_clearance(seafloor, a, b) >= t
}

/// Exact minimum clearance of a polyline to obstacles (solids and nets), the surface and the
/// seafloor \[m\]: the minimum of the vertices' signed point distances, the segments' exact
/// distances (parry; traced, to about 1 mm, for unsupported pairs), `z`
/// and the seafloor clearance. Obstacles farther than `cap` \[m\] are not looked at (`cap` is
/// returned when nothing is closer). For tests, benchmarks and reports.
pub fn polyline_clearance(
    obstacles: &ObstacleSet,
    seafloor: &Seafloor,
    path: &[Vec3],
    cap: f64,
) -> f64 {
    let mut best = cap;
    for p in path {
        best = best
            .min(obstacle_clearance(obstacles, p, cap))
            .min(boundary_clearance(seafloor, p));
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        best = best.min(seafloor_segment_clearance(seafloor, &a, &b));
        let m = Vec3::repeat(cap.max(0.0));
        obstacles.for_each_in_box(&(a.inf(&b) - m), &(a.sup(&b) + m), |_, o| {
            let d = match segment_obstacle_distance(o, &a, &b) {
                Some(d) => d,
                None => {
                    // Unsupported pair: bisect the traced check on the threshold.
                    let (mut lo, mut hi) = (0.0, best.max(0.0));
                    if traced_clear(o, &a, &b, hi) {
                        return;
                    }
                    for _ in 0..20 {
                        let mid = 0.5 * (lo + hi);
                        if traced_clear(o, &a, &b, mid) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    lo
                }
            };
            best = best.min(d);
        });
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seafloor::HeightGrid;
    use alloc::vec;

    #[test]
    fn ball_segment_by_hand() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::ball(Vec3::new(5.0, 3.0, 10.0), 1.0));
        let a = Vec3::new(0.0, 0.0, 10.0);
        let b = Vec3::new(10.0, 0.0, 10.0);
        // distance 3 − 1 = 2 from the segment
        assert!(segment_obstacles_clear(&set, &a, &b, 1.99));
        assert!(!segment_obstacles_clear(&set, &a, &b, 2.01));
        assert!((obstacle_clearance(&set, &Vec3::new(5.0, 0.0, 10.0), 10.0) - 2.0).abs() < 1e-12);
        assert_eq!(
            obstacle_clearance(&set, &Vec3::new(50.0, 0.0, 10.0), 10.0),
            10.0
        );
        assert!((polyline_clearance(&set, &Seafloor::None, &[a, b], 100.0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn cuboid_and_capsule_segments_match_sampling() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::cuboid(
            Vec3::new(5.0, 2.0, 10.0),
            Vec3::new(1.0, 0.5, 2.0),
            0.4,
        ));
        set.insert(Obstacle::capsule(
            Vec3::new(2.0, -3.0, 8.0),
            Vec3::new(2.0, -3.0, 14.0),
            0.3,
        ));
        let a = Vec3::new(0.0, 0.0, 10.0);
        let b = Vec3::new(10.0, 0.5, 11.0);
        let sampled = (0..=20_000)
            .map(|k| {
                let p = a + (b - a) * (k as f64 / 20_000.0);
                set.iter()
                    .map(|(_, o)| o.distance(&p))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min);
        let exact = polyline_clearance(&set, &Seafloor::None, &[a, b], 100.0);
        assert!(
            exact <= sampled + 1e-9 && sampled - exact < 1e-3,
            "{exact} {sampled}"
        );
        assert!(segment_obstacles_clear(&set, &a, &b, exact - 1e-6));
        assert!(!segment_obstacles_clear(&set, &a, &b, exact + 1e-6));
    }

    #[test]
    fn heightfield_obstacle_uses_tracing() {
        let g = HeightGrid::new((0.0, 0.0), (1.0, 1.0), 11, 11, vec![20.0; 121]).unwrap();
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::heightfield(&g).unwrap());
        let a = Vec3::new(1.0, 1.0, 15.0);
        let b = Vec3::new(9.0, 9.0, 18.0);
        assert!(segment_obstacles_clear(&set, &a, &b, 1.9));
        assert!(!segment_obstacles_clear(&set, &a, &b, 2.1));
        let c = polyline_clearance(&set, &Seafloor::None, &[a, b], 100.0);
        assert!((c - 2.0).abs() < 2e-3, "{c}");
    }

    #[test]
    fn certificate_is_the_covering_balls() {
        assert!(segment_certified(3.0, 3.0, 4.0, 1.0));
        assert!(!segment_certified(3.0, 3.0, 4.1, 1.0));
        assert!(!segment_certified(0.5, 10.0, 1.0, 1.0));
    }

    #[test]
    fn seafloor_segment_exact_on_a_ridge() {
        // A ridge along y at x = 5 (depth 10), 20 m elsewhere: a segment at 12 m crossing it.
        let mut depths = vec![20.0; 11 * 3];
        for j in 0..3 {
            depths[j * 11 + 5] = 10.0;
        }
        let g = HeightGrid::new((0.0, 0.0), (1.0, 1.0), 11, 3, depths).unwrap();
        let floor = Seafloor::Heightfield(g);
        let a = Vec3::new(0.0, 1.0, 12.0);
        let b = Vec3::new(10.0, 1.0, 12.0);
        // Centre clearances are 8 m at both ends, the ridge is −2 m at x = 5.
        assert!((seafloor_segment_clearance(&floor, &a, &b) + 2.0).abs() < 1e-12);
        assert!(!segment_boundaries_clear(&floor, &a, &b, 0.0));
        // Diagonal across a bilinear cell: 14 − 8t + 8t², minimum 12 − 5 = 7 m at t = 0.5.
        let g =
            HeightGrid::new((0.0, 0.0), (4.0, 4.0), 2, 2, vec![14.0, 10.0, 10.0, 14.0]).unwrap();
        let floor = Seafloor::Heightfield(g);
        let a = Vec3::new(0.0, 0.0, 5.0);
        let b = Vec3::new(4.0, 4.0, 5.0);
        let sampled = (0..=10_000)
            .map(|k| {
                let p = a + (b - a) * (k as f64 / 10_000.0);
                floor.z_max(p.x, p.y).unwrap() - p.z
            })
            .fold(f64::INFINITY, f64::min);
        let exact = seafloor_segment_clearance(&floor, &a, &b);
        assert!((exact - sampled).abs() < 1e-6, "{exact} {sampled}");
        assert!((exact - 7.0).abs() < 1e-12, "{exact}");
        assert!(
            (seafloor_segment_clearance(&Seafloor::Flat { depth: 20.0 }, &a, &b) - 15.0).abs()
                < 1e-12
        );
        assert_eq!(
            seafloor_segment_clearance(&Seafloor::None, &a, &b),
            f64::INFINITY
        );
    }
}
