//! The four stuck cases of issue 13 §5 at planner level, with the field preset (Table 2) and a
//! kinematic vehicle (`common::run`): a U trap, two net pens moored close with the waypoint
//! beyond the corner between them, a wall of hanging ropes with one gap, and the waypoint
//! under a hull's keel. Obstacles are in the configuration space (grown by a 1 m vehicle).
//!
//! * With the fallback (`FallbackParams::default()`), the stuck band is detected, the global
//!   search finds a way (over several GNC steps in the U trap), the band is reseeded along it
//!   and the vehicle reaches the waypoint (under the keel the reseeded band relapses and is
//!   held on the global path); no update is ever `Ok` while the band polyline is in collision
//!   (checked by sampling exact distances every 0.1 m).
//! * With `enabled = false` (the paper's band alone), the same world is reported stuck, the
//!   waypoint is not reached, and no update is `Ok`.
//! * The cold start gives a valid band in each world at once.

mod common;
#[path = "../benches/worlds/mod.rs"]
mod worlds;

use common::{World, net_pen, rotate, run, sampled_clearance, slab};
use seaband_planner::global::{FallbackParams, cold_start};
use seaband_planner::{
    BandParams, BandStatus, DegradedReason, Obstacle, ObstacleSet, Seafloor, Vec3,
};

const FLOOR_M: f64 = 30.0;

/// Three walls from the surface to the seafloor, open towards the vehicle; the waypoint behind
/// the back wall.
fn u_trap() -> World {
    let mut set = ObstacleSet::new();
    let o = Vec3::zeros();
    set.insert(slab(
        Vec3::new(20.0, -8.0, -1.0),
        Vec3::new(21.0, 8.0, 31.0),
        0.0,
        o,
    ));
    set.insert(slab(
        Vec3::new(8.0, -9.0, -1.0),
        Vec3::new(21.0, -8.0, 31.0),
        0.0,
        o,
    ));
    set.insert(slab(
        Vec3::new(8.0, 8.0, -1.0),
        Vec3::new(21.0, 9.0, 31.0),
        0.0,
        o,
    ));
    World {
        name: "u-trap",
        obstacles: set,
        seafloor: Seafloor::Flat { depth: FLOOR_M },
        start: Vec3::new(4.0, 0.0, 10.0),
        goal: Vec3::new(30.0, 0.0, 10.0),
    }
}

/// Two net pens (radius 8 m, wall to 12 m, cone to 16 m) whose configuration-space nets
/// overlap between them; the waypoint is beyond the corner they form.
fn net_pens() -> World {
    let mut set = ObstacleSet::new();
    set.insert(net_pen((0.0, -7.5), 8.0, 12.0, 16.0, 32));
    set.insert(net_pen((0.0, 7.5), 8.0, 12.0, 16.0, 32));
    World {
        name: "net-pens",
        obstacles: set,
        seafloor: Seafloor::Flat { depth: FLOOR_M },
        start: Vec3::new(-20.0, 0.0, 5.0),
        goal: Vec3::new(14.0, 0.0, 5.0),
    }
}

/// Ropes from the surface to the seafloor at x = 15, 1.5 m apart from y = −30 to 30 (capsules
/// of radius 1 m in the configuration space, so they overlap), with one gap at y ≈ 12 where
/// three ropes are missing.
fn rope_wall() -> World {
    let mut set = ObstacleSet::new();
    let mut y = -30.0;
    while y <= 30.0 {
        if !(10.0..=14.0).contains(&y) {
            set.insert(Obstacle::capsule(
                Vec3::new(15.0, y, 0.0),
                Vec3::new(15.0, y, FLOOR_M),
                1.0,
            ));
        }
        y += 1.5;
    }
    World {
        name: "rope-wall",
        obstacles: set,
        seafloor: Seafloor::Flat { depth: FLOOR_M },
        start: Vec3::new(0.0, 0.0, 10.0),
        goal: Vec3::new(30.0, 0.0, 10.0),
    }
}

/// A hull at the surface in shallow water (30 m × 12 m, yawed 0.3 rad; keel at 6 m, seafloor
/// at 8 m, both in the configuration space); the waypoint under the keel amidships, the
/// vehicle off the bow. Table 2's `k_seafloor = 0` leaves nothing to keep the band out of the
/// seafloor when the hull pushes it down, so the paper's band is blocked, and after a reseed
/// it is pushed back into the floor: the fallback holds it on the global path (relapse rule).
///
/// A box hull in deep water is *not* a stuck case for the paper's band: see
/// `a_box_hull_in_deep_water_does_not_trap_the_band`.
fn under_keel() -> World {
    let mut set = ObstacleSet::new();
    let c = Vec3::new(15.0, 0.0, 2.0);
    set.insert(slab(
        Vec3::new(0.0, -6.0, -2.0),
        Vec3::new(30.0, 6.0, 6.0),
        0.3,
        c,
    ));
    World {
        name: "under-keel",
        obstacles: set,
        seafloor: Seafloor::Flat { depth: 8.0 },
        start: rotate(Vec3::new(-8.0, 0.0, 2.0), 0.3, c),
        goal: rotate(Vec3::new(12.0, 0.0, 7.0), 0.3, c),
    }
}

fn worlds() -> Vec<World> {
    vec![u_trap(), net_pens(), rope_wall(), under_keel()]
}

#[test]
fn with_the_fallback_every_stuck_world_reaches_its_waypoint() {
    for w in worlds() {
        let r = run(&w, BandParams::field(), FallbackParams::default(), 9000);
        eprintln!("{}: {r:?}", w.name);
        assert!(r.ok_in_collision.is_none(), "{:?}", r.ok_in_collision);
        assert!(
            r.stuck_seen,
            "{}: the paper's band was not stuck here",
            w.name
        );
        assert!(r.reseeds >= 1, "{}: never reseeded", w.name);
        assert!(r.reached, "{}: waypoint not reached ({r:?})", w.name);
        assert!(r.track_clearance > 0.0, "{}", w.name);
        // Bounded per GNC step: the work budget plus at most one expansion's queries.
        assert!(
            r.max_work <= FallbackParams::default().work_per_step + 40,
            "{r:?}"
        );
        if w.name == "u-trap" {
            assert!(r.searching_seen, "the U-trap search spans several steps");
        }
        if w.name == "under-keel" {
            assert!(
                r.held_steps > 0,
                "the band relapses under the keel and is held"
            );
        }
    }
}

#[test]
fn without_the_fallback_the_band_is_stuck_and_never_ok() {
    for w in worlds() {
        let off = FallbackParams {
            enabled: false,
            ..FallbackParams::default()
        };
        let r = run(&w, BandParams::field(), off, 600);
        eprintln!("{}: {r:?}", w.name);
        assert!(r.ok_in_collision.is_none(), "{:?}", r.ok_in_collision);
        assert_eq!(r.ok_updates, 0, "{}: the band alone reported Ok", w.name);
        assert!(r.stuck_seen, "{}: not reported stuck", w.name);
        assert!(!r.reached, "{}", w.name);
        assert_eq!(r.reseeds, 0);
    }
}

#[test]
fn the_cold_start_is_valid_in_every_stuck_world() {
    for w in worlds() {
        let cs = cold_start(
            BandParams::field(),
            &FallbackParams::default(),
            w.start,
            &[w.goal],
            &w.obstacles,
            &w.seafloor,
        )
        .unwrap();
        eprintln!(
            "{}: {:?} {:?} work {}",
            w.name, cs.legs, cs.report.status, cs.work
        );
        assert!(
            !matches!(
                cs.report.status,
                BandStatus::Blocked(_) | BandStatus::Degraded(DegradedReason::Disconnected)
            ),
            "{}: {:?}",
            w.name,
            cs.report
        );
        let pts = common::polyline(&cs.band);
        assert!(sampled_clearance(&w, &pts, 0.05) > 0.0, "{}", w.name);
        assert_eq!(pts.last(), Some(&w.goal));
    }
}

/// Tried as a user would: a single box hull at the surface with the waypoint under its keel in
/// deep water. The paper's band alone dives under it (the nearest-face normals lead it down),
/// so this is not one of the stuck worlds; the shallow-water hull above is.
#[test]
fn a_box_hull_in_deep_water_does_not_trap_the_band() {
    let mut set = ObstacleSet::new();
    set.insert(slab(
        Vec3::new(0.0, -6.0, -2.0),
        Vec3::new(30.0, 6.0, 5.0),
        0.0,
        Vec3::zeros(),
    ));
    let w = World {
        name: "deep-keel",
        obstacles: set,
        seafloor: Seafloor::Flat { depth: FLOOR_M },
        start: Vec3::new(-2.0, 0.0, 2.0),
        goal: Vec3::new(15.0, 0.0, 6.5),
    };
    let off = FallbackParams {
        enabled: false,
        ..FallbackParams::default()
    };
    let r = run(&w, BandParams::field(), off, 300);
    assert!(r.ok_in_collision.is_none(), "{:?}", r.ok_in_collision);
    assert!(!r.stuck_seen, "{r:?}");
    assert!(r.ok_updates > 250, "{r:?}");
}

/// The simulation preset's band, relaxing from a valid cold start in one of the benchmark's
/// sphere worlds, pushes its polyline into a sphere on its first update; with
/// `Fallback::begin` the band is held on the cold-start path and stays clear.
#[test]
fn a_relapse_right_after_the_cold_start_is_held() {
    use seaband_planner::global::Fallback;
    // World 1 of the cold-start benchmark (`benches/worlds`).
    let b = worlds::sphere_world(1);
    let w = World {
        name: "sphere-world-1",
        obstacles: b.obstacles(),
        seafloor: b.seafloor(),
        start: b.start,
        goal: b.goal,
    };
    let params = BandParams::simulation();
    let cs = cold_start(
        params.clone(),
        &FallbackParams::default(),
        w.start,
        &[w.goal],
        &w.obstacles,
        &w.seafloor,
    )
    .unwrap();
    let mut band = cs.band.clone();
    let first = band.update(w.start, &w.obstacles, &w.seafloor);
    assert!(
        matches!(first.status, BandStatus::Blocked(_)),
        "the relapse this test is about: {first:?}"
    );
    let mut band = cs.band.clone();
    let mut fb = Fallback::new(FallbackParams::default()).unwrap();
    fb.begin(&cs);
    for _ in 0..20 {
        let r = band.update(w.start, &w.obstacles, &w.seafloor);
        let f = fb.step(0.1, &mut band, &r, &w.obstacles, &w.seafloor);
        assert!(f.holding, "{f:?}");
        let held = f.reseeded.unwrap();
        assert!(!matches!(held.status, BandStatus::Blocked(_)), "{held:?}");
        assert!(sampled_clearance(&w, &common::polyline(&band), 0.05) > 0.0);
    }
}
