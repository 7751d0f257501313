//! Reseeding: a band whose legs follow given paths (the global fallback's, or a cold start's)
//! instead of the straight lines of Algorithm 1 line 3.
//!
//! Bubbles are placed along each leg so that consecutive bubbles are connected (Eq. 22) by
//! construction, with one exact clearance query per bubble: from a bubble with clearance `c`
//! and radius `r = R(c)` (Eq. 19), the next one goes at the largest distance `s` for which the
//! 1-Lipschitz lower bound `c − s` of the clearance there still guarantees
//! `r + R(c − s) − d_ol ≥ s`, and every path vertex gets a bubble (so the band polyline *is*
//! the path, corners included). The clearance of a bubble is its exact distance to the nearest
//! obstacle (solids signed, nets unsigned) within the influence range (or `3 r_max − d_ol`,
//! beyond which the spacing is the free-space one) and the seafloor's `z_max − z`: the same
//! Eq. (19) clearance and radius as the update's evaluation. Any gap still open (a seafloor slope is not 1-Lipschitz) gets
//! the band's own midpoint insertion (Eq. 22), and the polyline clearance and status are
//! computed as in an update. Forces are not evaluated and nothing is relaxed: the next
//! [`Band::update`] does both, so [`Band::forces`] are zero until then and the status of a
//! reseed is at best [`DegradedReason::NotConverged`].

use alloc::vec::Vec;

use super::{Band, BandError, Bubble, BubbleForces, Ctx, Flags, UpdateReport};
use crate::Vec3;
use crate::forces::radius_from_clearance;
use crate::global::clearance::{RegionObstacles, obstacle_clearance};
use crate::numerics::is_finite_vec;
use crate::obstacle::ObstacleSet;
use crate::params::BandParams;
use crate::seafloor::Seafloor;

#[cfg(doc)]
use super::DegradedReason;

fn check_points(points: &[Vec3]) -> Result<(), BandError> {
    match points.iter().position(|p| !is_finite_vec(p)) {
        Some(i) => Err(BandError::NotFinite {
            what: "via point",
            index: Some(i),
        }),
        None => Ok(()),
    }
}

impl Band {
    /// A band from `vehicle` through `waypoints` \[m\] whose leg `i` (to waypoint `i`) passes
    /// through the via points `vias[i]` \[m\] (a missing or empty entry is a straight leg),
    /// evaluated once on the given geometry as [`Band::reseed`] does for one leg.
    pub fn from_paths(
        params: BandParams,
        vehicle: Vec3,
        waypoints: &[Vec3],
        vias: &[Vec<Vec3>],
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> Result<(Band, UpdateReport), BandError> {
        for v in vias {
            check_points(v)?;
        }
        let mut band = Band::new(params, vehicle, waypoints)?;
        let params = band.params.clone();
        let ctx = Ctx::new(&params, obstacles, seafloor, vehicle);
        band.bubbles.clear();
        band.clearance.clear();
        let all = core::iter::once(&vehicle)
            .chain(waypoints.iter())
            .chain(vias.iter().flatten());
        let near = region_near(&ctx, all);
        let mut c = band.place(&ctx, &near, vehicle, false);
        let mut last = vehicle;
        for (i, w) in waypoints.iter().enumerate() {
            let via = vias.get(i).map_or(&[][..], |v| &v[..]);
            c = band.place_leg(&ctx, &near, c, last, via, *w);
            last = *w;
        }
        let report = band.finish_reseed(&ctx);
        Ok((band, report))
    }

    /// Replaces the first leg (vehicle → first remaining waypoint) by bubbles along
    /// `vehicle → via → waypoint` \[m\] and keeps the rest of the band, then evaluates it once.
    /// Remembered net sides are kept. On a finished band (no waypoint left) only the vehicle
    /// bubble remains.
    ///
    /// Bubbles are placed so that consecutive ones are connected (Eq. 22) by construction, with
    /// one exact clearance query each: from a bubble with clearance `c` and radius `r = R(c)`
    /// (Eq. 19), the next goes at the largest distance `s` for which the 1-Lipschitz bound
    /// `c − s` of the clearance there still guarantees `r + R(c − s) − d_ol ≥ s`; every path
    /// vertex gets a bubble, so the band polyline *is* the path. A bubble's clearance is the
    /// update's Eq. (19) clearance (obstacles within the influence range, solids signed, nets
    /// unsigned; the seafloor's `z_max − z`). A gap still open (a seafloor slope is not
    /// 1-Lipschitz) gets the band's midpoint insertion (Eq. 22); the polyline clearance and the
    /// status are computed as in an update. Forces are not evaluated and nothing is relaxed:
    /// the next [`Band::update`] does both, so [`Band::forces`] are zero until then and the
    /// status is at best [`DegradedReason::NotConverged`].
    pub fn reseed(
        &mut self,
        vehicle: Vec3,
        via: &[Vec3],
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> Result<UpdateReport, BandError> {
        if !is_finite_vec(&vehicle) {
            return Err(BandError::NotFinite {
                what: "vehicle",
                index: None,
            });
        }
        check_points(via)?;
        // A new path: gaps found unjoinable on the old one may be joinable on it.
        self.tried.clear();
        self.unjoinable.clear();
        let params = self.params.clone();
        let ctx = Ctx::new(&params, obstacles, seafloor, vehicle);
        let rest: Vec<Bubble> = match self.bubbles.iter().position(|b| b.is_waypoint) {
            Some(k) => self.bubbles[k + 1..].to_vec(),
            None => Vec::new(),
        };
        let rest_clearance: Vec<f64> = match self.bubbles.iter().position(|b| b.is_waypoint) {
            Some(k) => self
                .clearance
                .get(k + 1..)
                .map_or(Vec::new(), <[f64]>::to_vec),
            None => Vec::new(),
        };
        let first = self.waypoints.first().copied();
        self.bubbles.clear();
        self.clearance.clear();
        let ends = [vehicle, first.unwrap_or(vehicle)];
        let near = region_near(&ctx, ends.iter().chain(via.iter()));
        let c = self.place(&ctx, &near, vehicle, false);
        if let Some(w) = first {
            self.place_leg(&ctx, &near, c, vehicle, via, w);
            let missing = rest.len().saturating_sub(rest_clearance.len());
            self.clearance.extend_from_slice(&rest_clearance);
            self.clearance
                .extend(core::iter::repeat_n(f64::INFINITY, missing));
            self.bubbles.extend(rest);
        }
        Ok(self.finish_reseed(&ctx))
    }

    /// Pushes a bubble at `p` with the Eq. (19) radius from its obstacle clearance (exact up to
    /// the larger of the influence range and [`placement_cap`], a lower bound beyond) and the
    /// seafloor; returns the clearance used \[m\]. The stored clearance is, as in an update,
    /// `∞` beyond the influence range.
    fn place(&mut self, ctx: &Ctx<'_>, near: &RegionObstacles, p: Vec3, is_waypoint: bool) -> f64 {
        let cap = placement_cap(ctx.params).max(ctx.range);
        let obstacles = if near.is_active() {
            near.clearance(ctx.obstacles, &p, cap)
        } else {
            obstacle_clearance(ctx.obstacles, &p, cap)
        };
        let floor = ctx
            .seafloor
            .z_max(p.x, p.y)
            .map_or(f64::INFINITY, |z| z - p.z);
        let c = obstacles.min(floor);
        self.bubbles.push(Bubble {
            center: p,
            radius: radius_from_clearance(c, ctx.params),
            is_waypoint,
        });
        self.clearance.push(if obstacles >= ctx.range {
            f64::INFINITY
        } else {
            obstacles
        });
        c
    }

    /// Appends bubbles along `from → via → to`; the bubble at `from` (clearance `c` \[m\]) is
    /// already the last one. Returns the clearance of the bubble at `to`.
    fn place_leg(
        &mut self,
        ctx: &Ctx<'_>,
        near: &RegionObstacles,
        mut c: f64,
        from: Vec3,
        via: &[Vec3],
        to: Vec3,
    ) -> f64 {
        let p = ctx.params;
        let mut here = from;
        let corners = via.iter().copied().chain(core::iter::once(to));
        let count = via.len() + 1;
        for (k, corner) in corners.enumerate() {
            let is_waypoint = k + 1 == count;
            loop {
                let r = radius_from_clearance(c, p);
                // 1 µm inside the limit, so rounding cannot make Eq. (22) fail.
                let s = next_spacing(c, r, p) - 1e-6;
                let to_corner = (corner - here).norm();
                if to_corner <= s || self.bubbles.len() + 2 >= p.max_bubbles {
                    c = self.place(ctx, near, corner, is_waypoint);
                    here = corner;
                    break;
                }
                here += (corner - here) * (s / to_corner);
                c = self.place(ctx, near, here, false);
            }
        }
        c
    }

    /// Midpoint insertion, clearance and status (module docs).
    fn finish_reseed(&mut self, ctx: &Ctx<'_>) -> UpdateReport {
        let n = self.bubbles.len();
        self.forces.clear();
        self.forces.resize(n, BubbleForces::default());
        self.clearance.resize(n, f64::INFINITY);
        let mut flags = Flags::default();
        self.freeze_springs();
        let insertions = self.insert_disconnected(ctx, &mut flags);
        flags.not_converged = true;
        let (min_clearance, status) = self.judge(ctx, flags);
        UpdateReport {
            status,
            iterations: 0,
            bubbles: self.bubbles.len(),
            insertions,
            removals: 0,
            min_clearance,
            waypoints_reached: 0,
        }
    }
}

/// The obstacles around the points to place bubbles along (a short list when there are few;
/// see [`RegionObstacles`]).
fn region_near<'a>(ctx: &Ctx<'_>, points: impl Iterator<Item = &'a Vec3>) -> RegionObstacles {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let mut near = RegionObstacles::default();
    if is_finite_vec(&lo) && is_finite_vec(&hi) {
        let m = Vec3::repeat(placement_cap(ctx.params).max(ctx.range));
        near.build(ctx.obstacles, &(lo - m), &(hi + m));
    }
    near
}

/// Clearance beyond which the placement needs no more precision \[m\]: from `3 r_max − d_ol`
/// on, the next bubble can be a full `2 r_max − d_ol` away with radius `r_max`.
fn placement_cap(p: &BandParams) -> f64 {
    3.0 * p.r_max - p.d_ol + 1e-3
}

/// The largest distance to the next bubble that keeps it connected (Eq. 22) to a bubble of
/// radius `r` \[m\] and clearance `c` \[m\], using only the lower bound `c − s` of the
/// clearance there (module docs). At least `2 r_min − d_ol > 0`.
fn next_spacing(c: f64, r: f64, p: &BandParams) -> f64 {
    let mut best = r + p.r_min - p.d_ol;
    // Next radius r_max: needs c − s > r_max.
    let s1 = r + p.r_max - p.d_ol;
    if c - s1 > p.r_max {
        best = best.max(s1);
    }
    // Next radius c − s − d_safe (Eq. 19's middle branch): s = (r + c − d_safe − d_ol) / 2.
    let s2 = 0.5 * (r + c - p.d_safe - p.d_ol);
    let c2 = c - s2;
    if c2 >= p.r_min + p.d_safe && c2 <= p.r_max {
        best = best.max(s2);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::band::{BandStatus, DegradedReason};
    use crate::forces::is_disconnected;
    use crate::obstacle::Obstacle;

    #[test]
    fn spacing_keeps_the_next_bubble_connected() {
        let p = BandParams::field(); // r_min 1, r_max 3, d_safe 1.5, d_ol 1.5
        for k in 0..400 {
            let c = -1.0 + k as f64 * 0.05;
            let r = radius_from_clearance(c, &p);
            let s = next_spacing(c, r, &p);
            assert!(s >= 2.0 * p.r_min - p.d_ol);
            let r_next = radius_from_clearance(c - s, &p);
            assert!(
                r + r_next - p.d_ol >= s - 1e-12,
                "c {c}: s {s}, r {r}, r' {r_next}"
            );
        }
        // Free space: bubbles of r_max at 2 r_max − d_ol = 4.5 m.
        assert_eq!(next_spacing(f64::INFINITY, 3.0, &p), 4.5);
    }

    #[test]
    fn reseed_follows_the_path_and_keeps_the_rest() {
        let mut set = ObstacleSet::new();
        set.insert(Obstacle::cuboid(
            Vec3::new(10.0, 0.0, 10.0),
            Vec3::new(1.0, 6.0, 6.0),
            0.0,
        ));
        let start = Vec3::new(0.0, 0.0, 10.0);
        let w1 = Vec3::new(20.0, 0.0, 10.0);
        let w2 = Vec3::new(20.0, 20.0, 10.0);
        let mut band = Band::new(BandParams::field(), start, &[w1, w2]).unwrap();
        let r = band.update(start, &set, &Seafloor::None);
        assert!(matches!(r.status, BandStatus::Blocked(_)));
        let tail: Vec<Vec3> = band
            .bubbles()
            .iter()
            .skip_while(|b| b.center != w1)
            .map(|b| b.center)
            .collect();
        // Around the plate's edge at y = 6 + 3 m.
        let via = [Vec3::new(8.0, 9.0, 10.0), Vec3::new(12.0, 9.0, 10.0)];
        let r = band.reseed(start, &via, &set, &Seafloor::None).unwrap();
        assert_eq!(r.status, BandStatus::Degraded(DegradedReason::NotConverged));
        assert!(r.min_clearance > 1.9, "{}", r.min_clearance);
        assert_eq!(r.insertions, 0, "placement is connected by construction");
        let b = band.bubbles();
        assert_eq!(b[0].center, start);
        for v in via {
            assert!(b.iter().any(|x| x.center == v), "corner {v} has a bubble");
        }
        let after: Vec<Vec3> = b
            .iter()
            .skip_while(|x| x.center != w1)
            .map(|x| x.center)
            .collect();
        assert_eq!(after, tail);
        assert_eq!(b.iter().filter(|x| x.is_waypoint).count(), 2);
        for w in b.windows(2) {
            assert!(!is_disconnected(
                &w[0].center,
                w[0].radius,
                &w[1].center,
                w[1].radius,
                1.5
            ));
        }
        // The paper's band takes over from here and stays clear.
        for _ in 0..50 {
            let r = band.update(start, &set, &Seafloor::None);
            assert!(!matches!(r.status, BandStatus::Blocked(_)), "{r:?}");
        }
        // Non-finite via points are refused.
        assert!(
            band.reseed(
                start,
                &[Vec3::new(f64::NAN, 0.0, 0.0)],
                &set,
                &Seafloor::None
            )
            .is_err()
        );
    }

    #[test]
    fn from_paths_builds_every_leg() {
        let set = ObstacleSet::new();
        let start = Vec3::new(0.0, 0.0, 10.0);
        let wps = [Vec3::new(30.0, 0.0, 10.0), Vec3::new(30.0, 30.0, 10.0)];
        let vias = alloc::vec![alloc::vec![Vec3::new(15.0, 5.0, 10.0)]];
        let (band, r) = Band::from_paths(
            BandParams::field(),
            start,
            &wps,
            &vias,
            &set,
            &Seafloor::None,
        )
        .unwrap();
        assert_eq!(r.status, BandStatus::Degraded(DegradedReason::NotConverged));
        assert_eq!(r.min_clearance, f64::INFINITY);
        let b = band.bubbles();
        assert!(b.iter().any(|x| x.center == Vec3::new(15.0, 5.0, 10.0)));
        assert_eq!(b.last().unwrap().center, wps[1]);
        // Free space: spacing 4.5 m, so ceil(15.8/4.5) + ceil(15.8/4.5) + ceil(30/4.5) + 1
        assert_eq!(b.len(), 4 + 4 + 7 + 1);
        assert_eq!(band.remaining_waypoints(), &wps);
    }
}
