//! The band as printed (`BandParams::as_printed`: Eq. 10 and 18 per bubble, Algorithm 1's one
//! Gauss–Seidel pass per update) on the last leg of field case 6.2.2 (w3 → w4 past O2,
//! Eq. 35–36), the vehicle held at w3: it goes above O2 as the paper reports, and one pass per
//! update still converges over updates (issue 10 §3, `docs/reproduction.md`).

use seaband_planner::{Band, BandParams, Obstacle, ObstacleSet, Seafloor, StepRule, Vec3};

const W3: [f64; 3] = [2.0, 20.0, 3.0];
const W4: [f64; 3] = [4.0, 12.0, 3.0];
const O2: [f64; 3] = [3.0, 15.0, 4.0];

fn v(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// Runs `updates` updates with the vehicle held at w3.
fn run(params: BandParams, updates: usize) -> Band {
    let mut set = ObstacleSet::new();
    set.insert(Obstacle::ball(v(O2), 1.0));
    let mut band = Band::new(params, v(W3), &[v(W4)]).unwrap();
    for _ in 0..updates {
        let r = band.update(v(W3), &set, &Seafloor::None);
        assert!(!r.min_clearance.is_nan());
    }
    band
}

#[test]
fn printed_band_goes_above_o2() {
    let printed = BandParams::field().as_printed();
    assert_eq!(printed.step_rule, StepRule::PerBubble);
    let band = run(printed, 600);
    // Where the band polyline is within O2's footprint + 1 m horizontally (the worlds'
    // `passes_above` margin), it is above O2's top, not beside it.
    let mut over = 0;
    for w in band.bubbles().windows(2) {
        for k in 0..=20 {
            let p = w[0].center + (w[1].center - w[0].center) * (k as f64 / 20.0);
            if (p.x - O2[0]).hypot(p.y - O2[1]) < 2.0 {
                over += 1;
                assert!(p.z < O2[2] - 1.0, "band point {p:?} is not above O2");
            }
        }
    }
    assert!(over > 0, "the band does not come over O2's footprint");
}

#[test]
fn printed_band_returns_to_the_straight_line_once_the_obstacle_is_gone() {
    // One pass per update still converges, over updates: after O2 is removed the band
    // relaxes back onto the straight leg.
    let mut set = ObstacleSet::new();
    let id = set.insert(Obstacle::ball(v(O2), 1.0));
    let mut band = Band::new(BandParams::field().as_printed(), v(W3), &[v(W4)]).unwrap();
    for _ in 0..200 {
        band.update(v(W3), &set, &Seafloor::None);
    }
    let bent = band
        .bubbles()
        .iter()
        .map(|b| distance_to_leg(b.center))
        .fold(0.0, f64::max);
    assert!(bent > 0.5, "O2 did not bend the band ({bent} m)");
    set.remove(id);
    for _ in 0..2000 {
        band.update(v(W3), &set, &Seafloor::None);
    }
    let left = band
        .bubbles()
        .iter()
        .map(|b| distance_to_leg(b.center))
        .fold(0.0, f64::max);
    assert!(left < 0.05, "still {left} m off the leg (was {bent} m)");
}

fn distance_to_leg(p: Vec3) -> f64 {
    let (a, b) = (v(W3), v(W4));
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}
