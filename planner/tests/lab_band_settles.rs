//! Regression: in the lab preset (Table 1a, vertical-only deformation, Eq. 33 repulsion) a
//! band held at a fixed vehicle position never settled. Below each waypoint next to a ball
//! the relaxation could not keep the gap to the waypoint connected (Eq. 22) however many
//! bubbles were inserted: every insertion slid the stack of bubbles below the waypoint one
//! place down and Eq. (21) removed the surplus at its foot, ~45 insertions, ~45 removals and
//! 72 iterations at every update, forever (94 ↔ 96 bubbles). The insertion step now records
//! such a gap as unjoinable (module docs of `band`, "Insertions the relaxation undoes").
//!
//! The setup is the lab world `worlds/lab-obstacle-course.toml` written out here: its three
//! balls (`o_d` at its start height), its floor with the world's `k_seafloor = 2.5`, three
//! laps of its four waypoints and the return to the start.

use seaband_planner::forces::is_disconnected;
use seaband_planner::{Band, BandParams, BandStatus, Obstacle, ObstacleSet, Seafloor, Vec3};

fn lab_course() -> (BandParams, ObstacleSet, Seafloor, Vec3, Vec<Vec3>) {
    let params = BandParams {
        k_seafloor: 2.5,
        ..BandParams::lab()
    };
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::ball(Vec3::new(-1.52, -0.69, 0.24), 0.2));
    obstacles.insert(Obstacle::ball(Vec3::new(0.64, -0.87, 0.7), 0.2));
    obstacles.insert(Obstacle::ball(Vec3::new(-0.2, 1.2, -0.6), 0.2));
    let lap = [
        Vec3::new(-2.0, -0.8, 0.25),
        Vec3::new(1.6, -0.8, 0.25),
        Vec3::new(1.6, 1.2, 0.25),
        Vec3::new(-2.0, 1.2, 0.25),
    ];
    let start = Vec3::new(0.2, 0.27, 1.0);
    let mut waypoints: Vec<Vec3> = (0..3).flat_map(|_| lap).collect();
    waypoints.push(start);
    (
        params,
        obstacles,
        Seafloor::Flat { depth: 1.5 },
        start,
        waypoints,
    )
}

#[test]
fn a_vertical_only_band_at_a_fixed_vehicle_settles() {
    let (params, obstacles, floor, start, waypoints) = lab_course();
    let d_ol = params.d_ol;
    let mut band = Band::new(params, start, &waypoints).unwrap();
    for _ in 0..5 {
        band.update(start, &obstacles, &floor);
    }
    for k in 0..20 {
        let r = band.update(start, &obstacles, &floor);
        assert_eq!(r.insertions, 0, "update {k}: {r:?}");
        assert_eq!(r.removals, 0, "update {k}: {r:?}");
        assert!(r.iterations <= 3, "update {k}: {r:?}");
        assert!(
            !matches!(r.status, BandStatus::Blocked(_)),
            "update {k}: {r:?}"
        );
        assert!(r.min_clearance > 0.0, "update {k}: {r:?}");
    }
    // What is left disconnected is a gap next to a waypoint whose bubbles still intersect:
    // short of the d_ol overlap only.
    for w in band.bubbles().windows(2) {
        let (a, b) = (w[0], w[1]);
        if is_disconnected(&a.center, a.radius, &b.center, b.radius, d_ol) {
            assert!(a.is_waypoint || b.is_waypoint, "{a:?} {b:?}");
            assert!(
                (b.center - a.center).norm() < a.radius + b.radius,
                "{a:?} {b:?}"
            );
        }
    }
}
