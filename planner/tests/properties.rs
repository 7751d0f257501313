//! Property tests over random worlds of balls, capsules and boxes: after every update no NaN
//! leaves the band, the endpoints are the vehicle and the last waypoint, consecutive bubbles
//! overlap by `d_ol` (unless the status says the band is disconnected; with the literal
//! `Discretization::Paper` also when it is blocked), and the status is
//! honest: never `Ok` when the band polyline touches an obstacle (checked independently by
//! dense sampling of exact distances).

use proptest::prelude::*;
use seaband_planner::{
    Band, BandParams, BandStatus, BlockedReason, DegradedReason, Obstacle, ObstacleSet, Seafloor,
    Vec3,
};

#[derive(Debug, Clone)]
enum Shape {
    Ball { c: Vec3, r: f64 },
    Capsule { a: Vec3, b: Vec3, r: f64 },
    Cuboid { c: Vec3, h: Vec3, yaw: f64 },
}

impl Shape {
    fn obstacle(&self) -> Obstacle {
        match self {
            Shape::Ball { c, r } => Obstacle::ball(*c, *r),
            Shape::Capsule { a, b, r } => Obstacle::capsule(*a, *b, *r),
            Shape::Cuboid { c, h, yaw } => Obstacle::cuboid(*c, *h, *yaw),
        }
    }
}

fn point() -> impl Strategy<Value = Vec3> {
    (0.0..30.0f64, -6.0..6.0f64, 12.0..28.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Points on or near the start–goal line (z = 20, y = 0).
fn near_line() -> impl Strategy<Value = Vec3> {
    (0.0..30.0f64, -1.0..1.0f64, 19.0..21.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (point(), 0.3..2.5f64).prop_map(|(c, r)| Shape::Ball { c, r }),
        // large obstacles across the line: the band often cannot get out within the run,
        // which exercises the honest-status check
        (near_line(), 2.0..7.0f64).prop_map(|(c, r)| Shape::Ball { c, r }),
        (
            near_line(),
            (2.0..6.0f64, 4.0..9.0f64, 4.0..9.0f64),
            -0.3..0.3f64
        )
            .prop_map(|(c, (hx, hy, hz), yaw)| Shape::Cuboid {
                c,
                h: Vec3::new(hx, hy, hz),
                yaw
            }),
        (point(), point(), 0.2..1.0f64).prop_map(|(a, d, r)| Shape::Capsule {
            a,
            b: a + (d - a) * 0.2,
            r
        }),
        (
            point(),
            (0.3..2.0f64, 0.3..2.0f64, 0.3..2.0f64),
            -3.2..3.2f64
        )
            .prop_map(|(c, (hx, hy, hz), yaw)| Shape::Cuboid {
                c,
                h: Vec3::new(hx, hy, hz),
                yaw
            }),
    ]
}

fn polyline_touches(band: &Band, obstacles: &ObstacleSet) -> bool {
    let b = band.bubbles();
    b.windows(2).any(|w| {
        (0..=64).any(|k| {
            let t = k as f64 / 64.0;
            let p = w[0].center * (1.0 - t) + w[1].center * t;
            obstacles.iter().any(|(_, o)| o.distance(&p) <= 0.0)
        })
    })
}

fn check(band: &Band, vehicle: Vec3, goal: Vec3, status: BandStatus, params: &BandParams) {
    let d_ol = params.d_ol;
    let b = band.bubbles();
    for x in b {
        assert!(x.center.iter().all(|v| v.is_finite()), "{x:?}");
        assert!(x.radius.is_finite() && x.radius > 0.0, "{x:?}");
    }
    for f in band.forces() {
        assert!(f.total.iter().all(|v| v.is_finite()), "{f:?}");
    }
    assert_eq!(b[0].center, vehicle);
    if !band.is_finished() {
        assert_eq!(b.last().unwrap().center, goal);
        assert!(b.last().unwrap().is_waypoint);
    }
    // A band whose vehicle or waypoint is inside a solid is not joined (no insertion can
    // join it; the band stays bounded instead) and says so: Blocked with that reason.
    let disconnected = matches!(
        status,
        BandStatus::Degraded(DegradedReason::Disconnected | DegradedReason::BubbleLimit)
            | BandStatus::Blocked(
                BlockedReason::VehicleInObstacle | BlockedReason::WaypointInObstacle { .. }
            )
    );
    // The literal `Discretization::Paper` mode is known not to settle (see its docs): when it
    // is blocked its band may also be disconnected, so only its other invariants are checked.
    let paper_blocked = params.discretization == seaband_planner::Discretization::Paper
        && matches!(status, BandStatus::Blocked(_));
    if !disconnected && !paper_blocked {
        for w in b.windows(2) {
            let overlap = w[0].radius + w[1].radius - (w[1].center - w[0].center).norm();
            assert!(
                overlap >= d_ol - 1e-9,
                "overlap {overlap} < {d_ol} between {:?} and {:?} ({status:?})",
                w[0],
                w[1]
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_worlds_keep_the_invariants(
        shapes in prop::collection::vec(shape(), 0..7),
        preset in 0usize..4,
        steps in 1usize..4,
    ) {
        let params = match preset {
            0 => BandParams::field(),
            1 => BandParams::simulation(),
            2 => BandParams {
                discretization: seaband_planner::Discretization::Paper,
                ..BandParams::field()
            },
            _ => BandParams { deformation: seaband_planner::Deformation::Free, ..BandParams::lab() },
        };
        let start = Vec3::new(-2.0, 0.0, 20.0);
        let goal = Vec3::new(32.0, 0.0, 20.0);
        let mut obstacles = ObstacleSet::new();
        for s in &shapes {
            obstacles.insert(s.obstacle());
        }
        let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
        let mut vehicle = start;
        for k in 0..12 {
            let r = band.update(vehicle, &obstacles, &Seafloor::None);
            prop_assert!(!r.min_clearance.is_nan());
            check(&band, vehicle, goal, r.status, &params);
            if polyline_touches(&band, &obstacles) {
                prop_assert!(r.status != BandStatus::Ok, "Ok although the polyline touches an obstacle: {r:?}");
                prop_assert!(r.min_clearance <= 1e-9, "{r:?}");
            }
            if r.status == BandStatus::Ok {
                prop_assert!(r.min_clearance > 0.0);
            }
            // move the vehicle a little along the band every `steps` updates
            if k % steps == 0 && band.bubbles().len() > 1 {
                let d = band.bubbles()[1].center - vehicle;
                vehicle += if d.norm() > 0.5 { d.normalize() * 0.5 } else { d };
            }
        }
    }
}
