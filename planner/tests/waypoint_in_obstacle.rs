//! Regression: a waypoint swallowed by an obstacle (an obstacle appearing on top of a bubble)
//! made every update insert hundreds of bubbles (Eq. 22 bisecting towards a gap that no
//! bubble can close) until the band hit `max_bubbles` — 1 000 bubbles and 40–350 ms per
//! update instead of tens of µs. The band must stay bounded and say why it is blocked.

use seaband_planner::{
    Band, BandParams, BandStatus, BlockedReason, Obstacle, ObstacleSet, Seafloor, Vec3,
};

#[test]
fn a_waypoint_inside_an_obstacle_does_not_grow_the_band() {
    let start = Vec3::new(8.0, 13.0, 3.0);
    let goal = Vec3::new(8.0, 22.0, 3.0);
    let mut band = Band::new(BandParams::field(), start, &[goal]).unwrap();
    let mut obstacles = ObstacleSet::new();
    for _ in 0..20 {
        band.update(start, &obstacles, &Seafloor::None);
    }
    let settled = band.bubbles().len();
    obstacles.insert(Obstacle::ball(goal, 2.0));
    for k in 0..10 {
        let r = band.update(start, &obstacles, &Seafloor::None);
        assert_eq!(
            r.status,
            BandStatus::Blocked(BlockedReason::WaypointInObstacle { index: 0 }),
            "update {k}: {r:?}"
        );
        assert_eq!(r.insertions, 0, "update {k}: {r:?}");
        assert!(
            r.bubbles <= settled,
            "update {k}: {} bubbles, {settled} before",
            r.bubbles
        );
    }
}

#[test]
fn a_vehicle_inside_an_obstacle_does_not_grow_the_band() {
    let start = Vec3::new(0.0, 0.0, 5.0);
    let goal = Vec3::new(0.0, 30.0, 5.0);
    let mut band = Band::new(BandParams::field(), start, &[goal]).unwrap();
    let mut obstacles = ObstacleSet::new();
    band.update(start, &obstacles, &Seafloor::None);
    let settled = band.bubbles().len();
    obstacles.insert(Obstacle::ball(start, 2.0));
    for k in 0..10 {
        let r = band.update(start, &obstacles, &Seafloor::None);
        assert_eq!(
            r.status,
            BandStatus::Blocked(BlockedReason::VehicleInObstacle),
            "update {k}: {r:?}"
        );
        assert!(
            r.bubbles <= settled,
            "update {k}: {} bubbles, {settled} before",
            r.bubbles
        );
    }
}
