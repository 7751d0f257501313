//! Warm-started exact distances to triangle meshes and nets, and conservative skip bounds
//! (issue 13 §4): the cost of the band's distance queries where the geometry is rich.
//!
//! A bubble moves a few centimetres per update. [`MeshDistanceCache`] keeps, per (slot,
//! obstacle), the triangles that can still be closest while the point stays within
//! `refresh_m` of where they were gathered: if the mesh distance was `d₀` at `p₀`, the closest
//! triangle to any `p` with `‖p − p₀‖ ≤ δ` is at most `d₀ + δ` from `p` (the old closest
//! triangle is), hence at most `d₀ + 2δ` from `p₀`; so the triangles whose bounding box is
//! within `d₀ + 2δ` of `p₀` (one bounded BVH descent) contain it. Until the point has moved
//! `δ` (or the obstacle moved), a query is a scan of those candidates, nearest box first,
//! stopping once a box is farther than the best distance so far — no BVH walk — and exact: the same closest point and distance as [`Obstacle::query`] (tested against it), with
//! the side taken from the mesh's pseudo-normals at the closest feature as parry does.
//!
//! Measured (`benches/distance_cache.rs`, a 1 104-triangle net pen, 40 bubbles moving 2.5 cm
//! per update): see BENCHMARKS.md.
//!
//! [`SkipBound`] is the conservative bound that skips bubbles far from everything: a slot whose
//! last clearance was `c` at `p` has clearance at least `c − ‖p' − p‖ − moved` at `p'`, where
//! `moved` bounds how far any obstacle moved since (1-Lipschitz distances); when that exceeds
//! the influence range, the slot needs no query at all.
//!
//! **Status: not wired into the band yet.** `Band::update` and `Obstacle::query` belong to the
//! issue-10/12 work in progress; wiring means giving `Obstacle::query` an optional triangle hint
//! (so the normal and net-side logic stays in one place) and keeping one cache per band.

use alloc::vec::Vec;

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{PointQuery, PointQueryWithLocation};
use parry3d_f64::shape::TrianglePointLocation;

use crate::Vec3;
use crate::numerics::{from_glam, is_finite_vec, to_glam};
use crate::obstacle::{Obstacle, ObstacleId, ObstacleKind};

/// An exact projection onto a mesh obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshProjection {
    /// Distance from the point to the mesh \[m\], signed like [`Obstacle::query`]: negative
    /// inside a closed solid mesh, unsigned for open meshes and nets.
    pub distance: f64,
    /// Closest point on the mesh \[m\].
    pub closest: Vec3,
    /// Index of the closest triangle.
    pub triangle: u32,
    /// The point is behind the closest triangle's (pseudo-)normal (inside a closed mesh, on
    /// the inner side of a net).
    pub behind: bool,
}

#[derive(Debug, Clone)]
struct Entry {
    slot: u32,
    id: ObstacleId,
    /// Obstacle pose when gathered.
    pose: Pose,
    /// Local point where gathered.
    p0: parry3d_f64::math::Vector,
    /// Candidate triangles and their bounding-box distance to `p0`, nearest first.
    candidates: Vec<(f64, u32)>,
}

/// Warm-started mesh distances (module docs). Slots are the caller's (bubble indices); the
/// cache holds one candidate set per (slot, obstacle) it has seen.
#[derive(Debug, Clone)]
pub struct MeshDistanceCache {
    entries: Vec<Entry>,
    /// How far a point may move before its candidates are gathered again \[m\]. Default:
    /// 0.25 m (ten updates at 0.25 m/s and 10 Hz).
    pub refresh_m: f64,
    /// Queries answered from candidates (for benchmarks and reports).
    pub warm: u64,
    /// Queries that gathered candidates.
    pub cold: u64,
}

impl Default for MeshDistanceCache {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            refresh_m: 0.25,
            warm: 0,
            cold: 0,
        }
    }
}

impl MeshDistanceCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets everything (a new band, or slots renumbered).
    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// Forgets the entries of slots `≥ slots` (the band got shorter).
    pub fn truncate_slots(&mut self, slots: usize) {
        self.entries.retain(|e| (e.slot as usize) < slots);
    }

    /// Exact projection of `point` \[m\] onto the mesh obstacle `o` (id `id`) for `slot`
    /// (module docs). `None` when `o` is not a triangle mesh or the point or pose is not
    /// finite.
    pub fn project(
        &mut self,
        slot: usize,
        id: ObstacleId,
        o: &Obstacle,
        point: &Vec3,
    ) -> Option<MeshProjection> {
        let mesh = o.shape.as_trimesh()?;
        if !is_finite_vec(point) || !o.pose.is_finite() {
            return None;
        }
        let slot32 = u32::try_from(slot).ok()?;
        let local = o.pose.inverse_transform_point(to_glam(point));
        let delta = if self.refresh_m.is_finite() {
            self.refresh_m.max(0.0)
        } else {
            0.0
        };
        let at = self
            .entries
            .iter()
            .position(|e| e.slot == slot32 && e.id == id);
        let fresh = at.filter(|&k| {
            let e = &self.entries[k];
            e.pose == o.pose && (local - e.p0).length() <= delta
        });
        let (triangle, proj_point, location) = match fresh {
            Some(k) => {
                self.warm += 1;
                let e = &self.entries[k];
                let moved = (local - e.p0).length();
                let mut best: Option<(f64, u32, parry3d_f64::math::Vector, TrianglePointLocation)> =
                    None;
                for &(a0, t) in &e.candidates {
                    // Its box is at least `a0 − moved` from the point: no closer triangle
                    // follows once that exceeds the best distance.
                    if best.is_some_and(|b| a0 - moved > b.0) {
                        break;
                    }
                    let (pr, loc) = mesh
                        .triangle(t)
                        .project_local_point_and_get_location(local, false);
                    let d = (local - pr.point).length();
                    if best.is_none_or(|b| d < b.0) {
                        best = Some((d, t, pr.point, loc));
                    }
                }
                let (_, t, pp, loc) = best?;
                (t, pp, loc)
            }
            None => {
                self.cold += 1;
                let (pr, (t, loc)) = mesh.project_local_point_and_get_location(local, false);
                let reach = (local - pr.point).length() + 2.0 * delta;
                let query = Aabb::new(local - Vector::splat(reach), local + Vector::splat(reach));
                let mut candidates: Vec<(f64, u32)> = mesh
                    .bvh()
                    .intersect_aabb(&query)
                    .map(|i| {
                        let a = mesh.triangle(i).local_aabb();
                        (a.distance_to_local_point(local, true), i)
                    })
                    .filter(|(a, _)| *a <= reach)
                    .collect();
                if !candidates.iter().any(|(_, i)| *i == t) {
                    candidates.push((0.0, t));
                }
                candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let entry = Entry {
                    slot: slot32,
                    id,
                    pose: o.pose,
                    p0: local,
                    candidates,
                };
                match at {
                    Some(k) => self.entries[k] = entry,
                    None => self.entries.push(entry),
                }
                (t, pr.point, loc)
            }
        };
        // Side of the closest feature, from the mesh's pseudo-normals (as parry does).
        let behind = mesh.pseudo_normals_if_oriented().and_then(|pn| {
            let n = match location {
                TrianglePointLocation::OnFace(..) | TrianglePointLocation::OnSolid => {
                    Some(mesh.triangle(triangle).scaled_normal())
                }
                TrianglePointLocation::OnEdge(i, _) => pn
                    .edges_pseudo_normal
                    .get(triangle as usize)
                    .map(|e| e[i as usize]),
                TrianglePointLocation::OnVertex(i) => pn
                    .vertices_pseudo_normal
                    .get(mesh.indices()[triangle as usize][i as usize] as usize)
                    .copied(),
            }?;
            Some((local - proj_point).dot(n) <= 0.0)
        });
        let behind = behind.unwrap_or(false);
        let closest = from_glam(o.pose.transform_point(proj_point));
        let d = (point - closest).norm();
        let distance = if behind && o.kind == ObstacleKind::Solid {
            -d
        } else {
            d
        };
        distance.is_finite().then_some(MeshProjection {
            distance,
            closest,
            triangle,
            behind,
        })
    }
}

/// Per-slot conservative clearance bounds (module docs).
#[derive(Debug, Clone, Default)]
pub struct SkipBound {
    last: Vec<Option<(Vec3, f64)>>,
}

impl SkipBound {
    /// No bounds.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records that `slot` at `point` \[m\] had clearance `clearance` \[m\] (`f64::INFINITY`
    /// when nothing was within range: then the range itself is recorded, which is what the
    /// query proved).
    pub fn record(&mut self, slot: usize, point: Vec3, clearance: f64, range: f64) {
        if self.last.len() <= slot {
            self.last.resize(slot + 1, None);
        }
        let c = if clearance.is_finite() {
            clearance
        } else {
            range
        };
        self.last[slot] = (is_finite_vec(&point) && !c.is_nan()).then_some((point, c));
    }

    /// `true` when `slot` at `point` \[m\] provably has nothing within `range` \[m\], given that
    /// no obstacle moved more than `moved_m` \[m\] since the slot's record.
    pub fn can_skip(&self, slot: usize, point: &Vec3, range: f64, moved_m: f64) -> bool {
        match self.last.get(slot).copied().flatten() {
            Some((p, c)) => c - (point - p).norm() - moved_m.max(0.0) > range,
            None => false,
        }
    }

    /// Forgets every bound.
    pub fn clear(&mut self) {
        self.last.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::ObstacleSet;
    use alloc::vec;

    /// A net pen like the simulator's: cylinder wall of `segments × rows` quads and a cone.
    fn pen(segments: u32, rows: u32) -> Obstacle {
        let (r, wall, tip) = (10.0, 12.0, 16.0);
        let mut v = Vec::new();
        for k in 0..=rows {
            let z = wall * k as f64 / rows as f64;
            for s in 0..segments {
                let a = core::f64::consts::TAU * s as f64 / segments as f64;
                v.push(Vec3::new(r * libm::cos(a), r * libm::sin(a), z));
            }
        }
        let tip_i = v.len() as u32;
        v.push(Vec3::new(0.0, 0.0, tip));
        let at = |k: u32, s: u32| k * segments + (s % segments);
        let mut idx = Vec::new();
        for k in 0..rows {
            for s in 0..segments {
                idx.push([at(k, s), at(k + 1, s), at(k, s + 1)]);
                idx.push([at(k, s + 1), at(k + 1, s), at(k + 1, s + 1)]);
            }
        }
        for s in 0..segments {
            idx.push([at(rows, s), tip_i, at(rows, s + 1)]);
        }
        Obstacle::net(v, idx).unwrap()
    }

    #[test]
    fn warm_answers_equal_cold_ones_for_a_net_and_a_closed_mesh() {
        let mut set = ObstacleSet::new();
        let net = set.insert(pen(48, 11));
        let cube = set.insert(
            Obstacle::trimesh(
                vec![
                    Vec3::new(20.0, 0.0, 0.0),
                    Vec3::new(24.0, 0.0, 0.0),
                    Vec3::new(24.0, 4.0, 0.0),
                    Vec3::new(20.0, 4.0, 0.0),
                    Vec3::new(20.0, 0.0, 4.0),
                    Vec3::new(24.0, 0.0, 4.0),
                    Vec3::new(24.0, 4.0, 4.0),
                    Vec3::new(20.0, 4.0, 4.0),
                ],
                vec![
                    [0, 2, 1],
                    [0, 3, 2],
                    [4, 5, 6],
                    [4, 6, 7],
                    [0, 1, 5],
                    [0, 5, 4],
                    [1, 2, 6],
                    [1, 6, 5],
                    [2, 3, 7],
                    [2, 7, 6],
                    [3, 0, 4],
                    [3, 4, 7],
                ],
            )
            .unwrap(),
        );
        let mut cache = MeshDistanceCache::new();
        // 40 "bubbles" drifting on a spiral through, around and inside both meshes.
        for step in 0..200 {
            for slot in 0..40usize {
                let t = slot as f64 * 0.7 + step as f64 * 0.004;
                let p = Vec3::new(
                    12.0 * libm::cos(t) + 4.0,
                    9.0 * libm::sin(1.3 * t),
                    8.0 + 7.0 * libm::sin(0.4 * t),
                );
                for id in [net, cube] {
                    let o = set.get(id).unwrap();
                    let warm = cache.project(slot, id, o, &p).unwrap();
                    let exact = o.query(&p).unwrap();
                    assert!(
                        (warm.distance - exact.distance).abs() < 1e-12,
                        "{p}: {} vs {}",
                        warm.distance,
                        exact.distance
                    );
                    assert!((warm.closest - exact.closest).norm() < 1e-9);
                    if o.kind == ObstacleKind::Net {
                        let side = if warm.behind {
                            crate::obstacle::NetSide::Inside
                        } else {
                            crate::obstacle::NetSide::Outside
                        };
                        // The side is ambiguous exactly on the panel; elsewhere it matches.
                        if exact.distance > 1e-9 {
                            assert_eq!(Some(side), exact.net_side);
                        }
                    }
                }
            }
        }
        assert!(
            cache.warm > 3 * cache.cold,
            "warm {} cold {}",
            cache.warm,
            cache.cold
        );
        // Not a mesh: no answer.
        let ball = set.insert(Obstacle::ball(Vec3::zeros(), 1.0));
        assert!(
            cache
                .project(0, ball, set.get(ball).unwrap(), &Vec3::x())
                .is_none()
        );
        cache.truncate_slots(10);
        assert!(cache.entries.iter().all(|e| e.slot < 10));
    }

    #[test]
    fn skip_bound_is_conservative() {
        let mut b = SkipBound::new();
        let range = 10.8;
        assert!(!b.can_skip(0, &Vec3::zeros(), range, 0.0));
        b.record(3, Vec3::zeros(), 20.0, range);
        assert!(b.can_skip(3, &Vec3::new(5.0, 0.0, 0.0), range, 0.0));
        // 5 m moved + 4.3 m of obstacle motion: 20 − 9.3 = 10.7 < range
        assert!(!b.can_skip(3, &Vec3::new(5.0, 0.0, 0.0), range, 4.3));
        assert!(!b.can_skip(3, &Vec3::new(9.3, 0.0, 0.0), range, 0.0));
        // nothing in range: the range itself is the proven bound, so no skip after any motion
        b.record(1, Vec3::zeros(), f64::INFINITY, range);
        assert!(!b.can_skip(1, &Vec3::new(0.01, 0.0, 0.0), range, 0.0));
        // non-finite input records nothing
        b.record(2, Vec3::new(f64::NAN, 0.0, 0.0), 50.0, range);
        assert!(!b.can_skip(2, &Vec3::zeros(), range, 0.0));
        b.clear();
        assert!(!b.can_skip(3, &Vec3::zeros(), range, 0.0));
    }
}
