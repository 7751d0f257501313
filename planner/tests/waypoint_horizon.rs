//! A mission longer than the band's bubble budget (issue 16 §4: a 24 h soak is ~1 000
//! waypoints; a survey may have thousands): the band holds `waypoint_horizon` waypoints
//! and the others join its end as waypoints are popped.

use seaband_planner::{Band, BandParams, ObstacleSet, Seafloor, Vec3};

/// A lawnmower survey: `n` waypoints on 10 m legs at 5 m depth.
fn survey(n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|k| {
            let row = (k / 2) as f64;
            let east = if (k / 2) % 2 == 0 { k % 2 } else { 1 - k % 2 } as f64;
            Vec3::new(row * 4.0, east * 10.0, 5.0)
        })
        .collect()
}

fn held(band: &Band) -> usize {
    band.bubbles().iter().filter(|b| b.is_waypoint).count()
}

#[test]
fn a_mission_of_1600_waypoints_is_flown_within_the_bubble_budget() {
    let params = BandParams::field();
    let (horizon, max_bubbles) = (params.waypoint_horizon, params.max_bubbles);
    let waypoints = survey(1600);
    let start = Vec3::new(-5.0, 0.0, 5.0);
    // Before the horizon, `Band::new` refused this mission (TooManyWaypoints).
    let mut band = Band::new(params, start, &waypoints).expect("a long mission is accepted");
    assert_eq!(band.remaining_waypoints().len(), 1600);
    assert_eq!(held(&band), horizon);
    assert_eq!(
        band.bubbles().last().unwrap().center,
        waypoints[horizon - 1]
    );

    let (obstacles, floor) = (ObstacleSet::new(), Seafloor::Flat { depth: 40.0 });
    let mut vehicle = start;
    let mut reached = 0;
    let mut updates = 0;
    while !band.is_finished() {
        let report = band.update(vehicle, &obstacles, &floor);
        reached += report.waypoints_reached;
        updates += 1;
        assert!(report.bubbles <= max_bubbles);
        let left = band.remaining_waypoints().len();
        assert_eq!(left, 1600 - reached);
        assert_eq!(held(&band), left.min(horizon), "after {reached} waypoints");
        // The band's last waypoint bubble is the horizon's last waypoint, in mission order.
        if left > 0 {
            let last = band.bubbles().iter().rev().find(|b| b.is_waypoint).unwrap();
            assert_eq!(
                last.center,
                band.remaining_waypoints()[left.min(horizon) - 1]
            );
            // The vehicle jumps onto the next waypoint: the next update pops it.
            vehicle = band.remaining_waypoints()[0];
        }
        assert!(updates <= 1700, "the mission does not progress");
    }
    assert_eq!(reached, 1600);
}

#[test]
fn a_short_mission_is_held_whole_and_the_horizon_is_validated() {
    let waypoints = survey(12);
    let band = Band::new(BandParams::field(), Vec3::new(-5.0, 0.0, 5.0), &waypoints).unwrap();
    assert_eq!(held(&band), 12);
    let one = BandParams {
        waypoint_horizon: 1,
        ..BandParams::field()
    };
    let band = Band::new(one, Vec3::new(-5.0, 0.0, 5.0), &waypoints).unwrap();
    assert_eq!(held(&band), 1);
    assert_eq!(band.remaining_waypoints().len(), 12);
    let zero = BandParams {
        waypoint_horizon: 0,
        ..BandParams::field()
    };
    assert!(Band::new(zero, Vec3::new(-5.0, 0.0, 5.0), &waypoints).is_err());
}
