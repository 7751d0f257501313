//! Property test over random trap worlds (issue 13 acceptance): U traps, walls with a hole,
//! corners (sometimes closed around the goal) and goals under a hull's keel, with random sizes,
//! positions and yaw, in the configuration space.
//!
//! For every world:
//! * **completeness**: a brute-force 6-connected grid search in this test (spacing `g` = 1 m,
//!   a cell is free when its centre's clearance to every obstacle, the surface and the seafloor
//!   — by brute force over all obstacles — is at least `min_clearance + g/2 + √3 h_f` with
//!   `h_f` the fallback's finest lattice spacing) finds a path ⇒ the fallback's search finds
//!   one. (A 6-connected path through such cells lies in a tube of clearance
//!   `min_clearance + √3 h_f`; every lattice cube it crosses has its corners in the tube, and
//!   they are joined by the lattice's face and edge moves, so the finest level reaches the goal.)
//!   Checked to fail: with a 6 m lattice instead of the default 2 m → 0.5 m levels, it finds a
//!   wall whose 3.2 m × 5.0 m hole the search misses. Of 150 cases about 100 have a
//!   brute-force path (U traps with the vehicle inside, holes, corners, keels); closed corners
//!   and small holes give the cases without.
//! * every path the search returns keeps `min_clearance` (sampled every 5 cm);
//! * **honest status**: the paper's band started straight, and the band reseeded along the
//!   found path, are updated a few times; no update reports `Ok` while the polyline is in
//!   collision with an obstacle or below the seafloor (sampled every 5 cm), nor while it is
//!   above the surface (`the_status_is_never_ok_above_the_surface`, issue 10 §1.4).

mod common;

use std::collections::VecDeque;

use common::{World, brute_clearance, polyline, rotate, sampled_clearance, slab};
use proptest::prelude::*;
use seaband_planner::global::{FallbackParams, GlobalSearch, SearchStatus};
use seaband_planner::{Band, BandParams, BandStatus, ObstacleSet, Seafloor, Vec3};

const G: f64 = 1.0;

fn fallback() -> FallbackParams {
    FallbackParams {
        search_margin_m: 10.0,
        ..FallbackParams::default()
    }
}

/// Clearance a brute-force cell centre needs (module docs).
fn cell_clearance() -> f64 {
    let p = fallback();
    p.min_clearance_m + 0.5 * G + 3f64.sqrt() * p.fine_resolution_m + 0.05
}

#[derive(Debug, Clone)]
enum Kind {
    /// Back-wall x fraction, half width, depth, under-gap (0: walls to the seafloor), yaw.
    U(f64, f64, f64, f64, f64),
    /// Hole centre (y, z), hole size (w, h).
    WallHole(f64, f64, f64, f64),
    /// Corner: wall end y, return length, closed around the goal.
    Corner(f64, f64, bool),
    /// Hull half length, half beam, draft, yaw.
    Keel(f64, f64, f64, f64),
}

#[derive(Debug, Clone)]
struct Spec {
    kind: Kind,
    length: f64,
    floor: f64,
    start_z: f64,
    goal_y: f64,
    goal_z: f64,
}

fn spec() -> impl Strategy<Value = Spec> {
    let kind = prop_oneof![
        (
            0.5..0.8f64,
            4.0..9.0f64,
            4.0..10.0f64,
            prop_oneof![Just(0.0), 1.0..5.0f64],
            -0.5..0.5f64
        )
            .prop_map(|(a, b, c, d, e)| Kind::U(a, b, c, d, e)),
        (-6.0..6.0f64, 3.0..12.0f64, 1.5..7.0f64, 1.5..7.0f64)
            .prop_map(|(a, b, c, d)| Kind::WallHole(a, b, c, d)),
        (-4.0..6.0f64, 3.0..8.0f64, prop::bool::weighted(0.3))
            .prop_map(|(a, b, c)| Kind::Corner(a, b, c)),
        (3.0..8.0f64, 3.0..7.0f64, 2.0..6.0f64, -0.6..0.6f64)
            .prop_map(|(a, b, c, d)| Kind::Keel(a, b, c, d)),
    ];
    (
        kind,
        14.0..22.0f64,
        14.0..22.0f64,
        0.0..1.0f64,
        -3.0..3.0f64,
        0.0..1.0f64,
    )
        .prop_map(|(kind, length, floor, sz, goal_y, gz)| Spec {
            kind,
            length,
            floor,
            start_z: 3.0 + sz * (floor - 6.0),
            goal_y,
            goal_z: 3.0 + gz * (floor - 6.0),
        })
}

fn build(s: &Spec) -> World {
    let mut set = ObstacleSet::new();
    let (l, f) = (s.length, s.floor);
    let mut goal = Vec3::new(l, s.goal_y, s.goal_z);
    let mut start = Vec3::new(0.0, 0.0, s.start_z);
    let o = Vec3::zeros();
    match s.kind {
        Kind::U(xf, w, d, gap, yaw) => {
            let xb = l * xf;
            let pivot = Vec3::new(xb, 0.0, 0.0);
            let bottom = f + 1.0 - gap;
            set.insert(slab(
                Vec3::new(xb, -w, -1.0),
                Vec3::new(xb + 1.0, w, bottom),
                yaw,
                pivot,
            ));
            set.insert(slab(
                Vec3::new(xb - d, -w - 1.0, -1.0),
                Vec3::new(xb + 1.0, -w, bottom),
                yaw,
                pivot,
            ));
            set.insert(slab(
                Vec3::new(xb - d, w, -1.0),
                Vec3::new(xb + 1.0, w + 1.0, bottom),
                yaw,
                pivot,
            ));
            // The vehicle already inside the trap, 3 m from the back wall.
            start = rotate(Vec3::new(xb - 3.0, 0.0, s.start_z), yaw, pivot);
        }
        Kind::WallHole(yc, zc, hw, hh) => {
            let x = 0.5 * l;
            let (y0, y1) = (yc - 0.5 * hw, yc + 0.5 * hw);
            let (z0, z1) = ((zc - 0.5 * hh).max(0.0), (zc + 0.5 * hh).min(f));
            set.insert(slab(
                Vec3::new(x, -14.0, -1.0),
                Vec3::new(x + 1.0, y0, f + 1.0),
                0.0,
                o,
            ));
            set.insert(slab(
                Vec3::new(x, y1, -1.0),
                Vec3::new(x + 1.0, 14.0, f + 1.0),
                0.0,
                o,
            ));
            set.insert(slab(
                Vec3::new(x, y0, -1.0),
                Vec3::new(x + 1.0, y1, z0),
                0.0,
                o,
            ));
            set.insert(slab(
                Vec3::new(x, y0, z1),
                Vec3::new(x + 1.0, y1, f + 1.0),
                0.0,
                o,
            ));
        }
        Kind::Corner(ye, ret, closed) => {
            let x = 0.5 * l;
            set.insert(slab(
                Vec3::new(x, -14.0, -1.0),
                Vec3::new(x + 1.0, ye, f + 1.0),
                0.0,
                o,
            ));
            set.insert(slab(
                Vec3::new(x - ret, ye, -1.0),
                Vec3::new(x + 1.0, ye + 1.0, f + 1.0),
                0.0,
                o,
            ));
            if closed {
                // a box of plates around the goal: no way in
                let c = goal;
                for axis in 0..3 {
                    for sign in [-1.0, 1.0] {
                        let mut off = Vec3::zeros();
                        off[axis] = sign * 3.5;
                        let mut half = Vec3::repeat(4.0);
                        half[axis] = 0.5;
                        set.insert(seaband_planner::Obstacle::cuboid(c + off, half, 0.0));
                    }
                }
            }
        }
        Kind::Keel(hl, hb, draft, yaw) => {
            let c = Vec3::new(0.5 * l + 2.0, 0.0, 0.0);
            set.insert(slab(
                Vec3::new(c.x - hl, -hb, -2.0),
                Vec3::new(c.x + hl, hb, draft),
                yaw,
                c,
            ));
            goal = rotate(
                Vec3::new(
                    c.x,
                    s.goal_y.clamp(-hb, hb) * 0.5,
                    draft + 2.6 + 0.4 * s.goal_z / f,
                ),
                yaw,
                c,
            );
        }
    }
    World {
        name: "trap",
        obstacles: set,
        seafloor: Seafloor::Flat { depth: f },
        start,
        goal,
    }
}

/// Brute-force 6-connected grid search (module docs) inside the fallback's search region,
/// shrunk so the lattice cubes around any grid path lie inside it.
fn brute_force_path_exists(w: &World) -> bool {
    let p = fallback();
    let shrink = 3f64.sqrt() * p.fine_resolution_m + G;
    let m = Vec3::repeat(p.search_margin_m - shrink);
    let lo = w.start.inf(&w.goal) - m;
    let lo = Vec3::new(lo.x, lo.y, lo.z.max(0.0));
    let hi = w.start.sup(&w.goal) + m;
    let n = |a: usize| (((hi[a] - lo[a]) / G).floor() as i64).max(1) as usize;
    let (nx, ny, nz) = (n(0), n(1), n(2));
    let centre = |i: usize, j: usize, k: usize| {
        lo + Vec3::new(
            (i as f64 + 0.5) * G,
            (j as f64 + 0.5) * G,
            (k as f64 + 0.5) * G,
        )
    };
    let cell = |q: &Vec3| {
        let i = ((q - lo) / G).map(|v| v.floor());
        (0..3)
            .all(|a| i[a] >= 0.0 && (i[a] as usize) < [nx, ny, nz][a])
            .then(|| (i.x as usize, i.y as usize, i.z as usize))
    };
    let (Some(s), Some(g)) = (cell(&w.start), cell(&w.goal)) else {
        return false;
    };
    let need = cell_clearance();
    let idx = |(i, j, k): (usize, usize, usize)| (k * ny + j) * nx + i;
    let mut state = vec![0u8; nx * ny * nz]; // 0 unknown, 1 free, 2 blocked, 3 visited
    let free = |c: (usize, usize, usize), state: &mut Vec<u8>| {
        let i = idx(c);
        if state[i] == 0 {
            state[i] = if brute_clearance(w, &centre(c.0, c.1, c.2)) >= need {
                1
            } else {
                2
            };
        }
        state[i] == 1
    };
    if !free(s, &mut state) || !free(g, &mut state) {
        return false;
    }
    let mut queue = VecDeque::from([s]);
    state[idx(s)] = 3;
    while let Some(c) = queue.pop_front() {
        if c == g {
            return true;
        }
        let (i, j, k) = (c.0 as i64, c.1 as i64, c.2 as i64);
        for (di, dj, dk) in [
            (1, 0, 0),
            (-1, 0, 0),
            (0, 1, 0),
            (0, -1, 0),
            (0, 0, 1),
            (0, 0, -1),
        ] {
            let (a, b, cc) = (i + di, j + dj, k + dk);
            if a < 0 || b < 0 || cc < 0 || a >= nx as i64 || b >= ny as i64 || cc >= nz as i64 {
                continue;
            }
            let nb = (a as usize, b as usize, cc as usize);
            if free(nb, &mut state) {
                state[idx(nb)] = 3;
                queue.push_back(nb);
            }
        }
    }
    false
}

/// Updates the band a few times; panics if an `Ok` update is in collision (with the surface
/// too when `surface`).
fn assert_honest(w: &World, mut band: Band, what: &str, surface: bool) {
    for _ in 0..6 {
        let r = band.update(w.start, &w.obstacles, &w.seafloor);
        if r.status == BandStatus::Ok {
            let pts = polyline(&band);
            let c = sampled_clearance(w, &pts, 0.05);
            let top = pts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            let below_surface = pts.iter().all(|p| p.z >= 0.0);
            if surface || below_surface {
                assert!(
                    c > 0.0,
                    "{what}: Ok with sampled clearance {c} (shallowest bubble z = {top}): {r:?}"
                );
            } else {
                // Known: the band's status does not check the surface (issue 10 §1.4); the
                // obstacles and the seafloor are still checked.
                let under = sampled_clearance_below_surface(w, &pts);
                assert!(
                    under > 0.0,
                    "{what}: Ok with obstacle/seafloor clearance {under}: {r:?}"
                );
            }
        }
    }
}

/// Sampled clearance to obstacles and the seafloor only (not the surface).
fn sampled_clearance_below_surface(w: &World, pts: &[Vec3]) -> f64 {
    let mut best = f64::INFINITY;
    for s in pts.windows(2) {
        let n = ((s[1] - s[0]).norm() / 0.05).ceil().max(1.0) as usize;
        for k in 0..=n {
            let p = s[0] + (s[1] - s[0]) * (k as f64 / n as f64);
            let mut c = w
                .seafloor
                .z_max(p.x, p.y)
                .map_or(f64::INFINITY, |z| z - p.z);
            for (_, o) in w.obstacles.iter() {
                c = c.min(o.distance(&p));
            }
            best = best.min(c);
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, max_global_rejects: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn the_fallback_finds_a_path_whenever_a_brute_force_grid_search_does(s in spec()) {
        let w = build(&s);
        // Start and goal must stand in free brute-force cells with room to reach their centres.
        prop_assume!(brute_clearance(&w, &w.start) >= cell_clearance() + G);
        prop_assume!(brute_clearance(&w, &w.goal) >= cell_clearance() + G);
        let exists = brute_force_path_exists(&w);
        let params = fallback();
        let band_params = BandParams::field();
        let mut search = GlobalSearch::new(&params, band_params.d_safe, w.start, w.goal);
        let mut status = search.status();
        while !status.is_done() {
            status = search.step(1_000_000, &w.obstacles, &w.seafloor);
        }
        if exists {
            prop_assert!(matches!(status, SearchStatus::Found { .. }), "{s:?}: brute force found a path, the fallback {status:?}");
        }
        if let SearchStatus::Found { .. } = status {
            let path = search.path();
            prop_assert_eq!(path[0], w.start);
            prop_assert_eq!(*path.last().unwrap(), w.goal);
            let c = sampled_clearance(&w, path, 0.05);
            prop_assert!(c >= params.min_clearance_m - 1e-6, "{s:?}: path clearance {c}");
            let mut band = Band::new(band_params.clone(), w.start, &[w.goal]).unwrap();
            let r = band.reseed(w.start, &path[1..path.len() - 1], &w.obstacles, &w.seafloor).unwrap();
            prop_assert!(!matches!(r.status, BandStatus::Blocked(_)), "{s:?}: {r:?}");
            assert_honest(&w, band, "reseeded band", false);
        }
        assert_honest(&w, Band::new(band_params, w.start, &[w.goal]).unwrap(), "straight band", false);
    }

    /// The paper's band over the same worlds, with the surface in the collision check: a band
    /// that climbs over walls and hulls through the air (z < 0) must not report `Ok` (the
    /// band's status checks the surface, issue 10 §1.4; this failed before that fix).
    #[test]
    fn the_status_is_never_ok_above_the_surface(s in spec()) {
        let w = build(&s);
        prop_assume!(brute_clearance(&w, &w.start) >= cell_clearance() + G);
        prop_assume!(brute_clearance(&w, &w.goal) >= cell_clearance() + G);
        assert_honest(&w, Band::new(BandParams::field(), w.start, &[w.goal]).unwrap(), "straight band", true);
    }
}
