//! Scenario tests of the band: free space, the paper's field case 6.2.2 (Eq. 35–36, Table 2)
//! with balls and with other shapes, a cylindrical net (Eq. 31), the lab trials'
//! vertical-only deformation (Sec. 5.2.1), rebasing (Algorithm 1 lines 6–9), and degenerate
//! input.

use seaband_planner::{
    Band, BandParams, BandStatus, BlockedReason, Bubble, DegradedReason, NetSide, Obstacle,
    ObstacleSet, Seafloor, UpdateReport, Vec3,
};

/// Updates at a fixed vehicle position until the status is Ok (and stays so for one more
/// update) or `max` updates.
fn settle(band: &mut Band, vehicle: Vec3, obstacles: &ObstacleSet, max: usize) -> UpdateReport {
    let mut report = band.update(vehicle, obstacles, &Seafloor::None);
    for _ in 0..max {
        let next = band.update(vehicle, obstacles, &Seafloor::None);
        let done = next.status == BandStatus::Ok && report.status == BandStatus::Ok;
        report = next;
        if done {
            break;
        }
    }
    report
}

fn assert_overlap(bubbles: &[Bubble], d_ol: f64) {
    for w in bubbles.windows(2) {
        let d = (w[1].center - w[0].center).norm();
        assert!(
            w[0].radius + w[1].radius - d >= d_ol - 1e-12,
            "bubbles {:?} and {:?} overlap by {} < d_ol {}",
            w[0],
            w[1],
            w[0].radius + w[1].radius - d,
            d_ol
        );
    }
}

/// Minimum exact distance from the band polyline to one obstacle, by dense sampling
/// (independent of the planner's own clearance computation).
fn sampled_clearance(bubbles: &[Bubble], o: &Obstacle) -> f64 {
    let mut best = f64::INFINITY;
    for w in bubbles.windows(2) {
        for k in 0..=200 {
            let t = k as f64 / 200.0;
            let p = w[0].center * (1.0 - t) + w[1].center * t;
            best = best.min(o.distance(&p));
        }
    }
    best
}

/// The point of the polyline where `y` crosses `y0` between two fixed x-ranges (first hit).
fn crossing_at_y(bubbles: &[Bubble], y0: f64) -> Option<Vec3> {
    bubbles.windows(2).find_map(|w| {
        let (a, b) = (w[0].center, w[1].center);
        if (a.y - y0) * (b.y - y0) <= 0.0 && a.y != b.y {
            let t = (y0 - a.y) / (b.y - a.y);
            Some(a + (b - a) * t)
        } else {
            None
        }
    })
}

// Eq. (35) and (36).
fn w(i: usize) -> Vec3 {
    [
        Vec3::new(8.0, 15.0, 3.0),
        Vec3::new(8.0, 22.0, 3.0),
        Vec3::new(2.0, 20.0, 3.0),
        Vec3::new(4.0, 12.0, 3.0),
    ][i - 1]
}
const O1: [f64; 4] = [8.0, 19.0, 2.0, 1.0];
const O2: [f64; 4] = [3.0, 15.0, 4.0, 1.0];

fn ball(o: [f64; 4]) -> Obstacle {
    Obstacle::ball(Vec3::new(o[0], o[1], o[2]), o[3])
}

#[test]
fn free_space_band_is_the_straight_segment_with_r_max_bubbles() {
    // Deep water so the sea-surface force (Eq. 15) is below 1e-20.
    let params = BandParams::field();
    let start = Vec3::new(0.0, 0.0, 60.0);
    let goal = Vec3::new(23.0, -11.0, 70.0);
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let obstacles = ObstacleSet::new();
    let report = settle(&mut band, start, &obstacles, 20);
    assert_eq!(report.status, BandStatus::Ok);
    assert_eq!(report.min_clearance, f64::INFINITY);
    let b = band.bubbles();
    assert!(b.len() >= 3);
    assert!(
        (band.length() - (goal - start).norm()).abs() < 1e-9,
        "length {} vs distance {}",
        band.length(),
        (goal - start).norm()
    );
    assert_eq!(b[0].center, start);
    assert_eq!(b.last().unwrap().center, goal);
    for bubble in b {
        assert_eq!(bubble.radius, params.r_max);
    }
    assert_overlap(b, params.d_ol);
    // every bubble on the segment
    let dir = (goal - start).normalize();
    for bubble in b {
        let v = bubble.center - start;
        assert!((v - dir * v.dot(&dir)).norm() < 1e-9);
    }
}

#[test]
fn free_space_multi_waypoint_band_visits_every_waypoint() {
    let params = BandParams::simulation();
    let start = Vec3::new(0.0, 0.0, 80.0);
    let wps = [
        Vec3::new(30.0, 0.0, 80.0),
        Vec3::new(30.0, 30.0, 90.0),
        Vec3::new(0.0, 30.0, 80.0),
    ];
    let mut band = Band::new(params.clone(), start, &wps).unwrap();
    let report = settle(&mut band, start, &ObstacleSet::new(), 20);
    assert_eq!(report.status, BandStatus::Ok);
    let expected: f64 =
        (wps[0] - start).norm() + (wps[1] - wps[0]).norm() + (wps[2] - wps[1]).norm();
    assert!((band.length() - expected).abs() < 1e-9);
    let fixed: Vec<Vec3> = band
        .bubbles()
        .iter()
        .filter(|b| b.is_waypoint)
        .map(|b| b.center)
        .collect();
    assert_eq!(fixed, wps.to_vec());
    assert_eq!(band.remaining_waypoints(), &wps);
    assert_overlap(band.bubbles(), params.d_ol);
}

fn field_case(obstacles: &ObstacleSet) -> (Band, UpdateReport) {
    let mut band = Band::new(BandParams::field(), w(1), &[w(2), w(3), w(4)]).unwrap();
    let report = settle(&mut band, w(1), obstacles, 60);
    (band, report)
}

#[test]
fn field_case_6_2_2_passes_below_o1_and_above_o2() {
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(ball(O1));
    obstacles.insert(ball(O2));
    let (band, report) = field_case(&obstacles);
    assert_eq!(report.status, BandStatus::Ok, "{report:?}");
    let b = band.bubbles();
    assert_overlap(b, 1.5);

    // Leg w1 → w2 (x = 8): where it crosses y = 19 it is below O1's bottom (z > 3).
    let k2 = b.iter().position(|x| x.is_waypoint).unwrap();
    let leg12 = &b[..=k2];
    let p = crossing_at_y(leg12, O1[1]).unwrap();
    assert!(p.z > O1[2] + O1[3], "leg w1-w2 at y=19: {p:?} not below O1");

    // Leg w3 → w4: at its closest horizontal approach to O2's centre it is above O2's top.
    let k3 = k2 + 1 + b[k2 + 1..].iter().position(|x| x.is_waypoint).unwrap();
    let leg34 = &b[k3..];
    let c = Vec3::new(O2[0], O2[1], O2[2]);
    let closest = leg34
        .iter()
        .min_by(|a, b| {
            let h = |p: &Vec3| ((p.x - c.x).powi(2) + (p.y - c.y).powi(2)).sqrt();
            h(&a.center).total_cmp(&h(&b.center))
        })
        .unwrap();
    assert!(
        closest.center.z < O2[2] - O2[3],
        "leg w3-w4 near O2: {closest:?} not above O2"
    );

    // The whole polyline is outside both spheres (independent dense check).
    for (_, o) in obstacles.iter() {
        assert!(sampled_clearance(b, o) > 0.0);
    }
    assert!(report.min_clearance > 0.0);
    // and the report's clearance is the exact polyline clearance
    let sampled = obstacles
        .iter()
        .map(|(_, o)| sampled_clearance(b, o))
        .fold(f64::INFINITY, f64::min);
    assert!(report.min_clearance <= sampled + 1e-9);
    assert!(report.min_clearance > sampled - 0.05);
}

/// Two walls of a rectangular window: a wall perpendicular to `axis` (horizontal unit) through
/// `centre`, spanning ±`half_w` horizontally and depth [z0, z1], with a window
/// |u| < gap_w, gz0 < z < gz1. Open trimesh (a net panel used as a solid).
fn wall_with_gap(
    centre: Vec3,
    axis: Vec3,
    half_w: f64,
    (z0, z1): (f64, f64),
    gap_w: f64,
    (gz0, gz1): (f64, f64),
) -> Obstacle {
    let u = Vec3::new(-axis.y, axis.x, 0.0); // horizontal, in the wall
    let mut v = Vec::new();
    let mut idx = Vec::new();
    let mut rect = |ua: f64, ub: f64, za: f64, zb: f64| {
        let base = v.len() as u32;
        let p = |s: f64, z: f64| Vec3::new(centre.x + u.x * s, centre.y + u.y * s, z);
        v.extend([p(ua, za), p(ub, za), p(ub, zb), p(ua, zb)]);
        idx.push([base, base + 1, base + 2]);
        idx.push([base, base + 2, base + 3]);
    };
    rect(-half_w, half_w, z0, gz0); // above the window
    rect(-half_w, half_w, gz1, z1); // below the window
    rect(-half_w, -gap_w, gz0, gz1); // left
    rect(gap_w, half_w, gz0, gz1); // right
    Obstacle::trimesh(v, idx).unwrap()
}

#[test]
fn field_case_with_cuboid_capsule_and_wall_with_gap() {
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::cuboid(
        Vec3::new(O1[0], O1[1], O1[2]),
        Vec3::new(1.0, 1.0, 1.0),
        0.3,
    ));
    obstacles.insert(Obstacle::capsule(
        Vec3::new(2.0, 15.0, 4.0),
        Vec3::new(4.0, 15.0, 4.0),
        1.0,
    ));
    // Wall across leg w2 → w3 at its midpoint; the window is 1 m below the band's depth edge.
    let axis = (w(3) - w(2)).normalize();
    let mid = (w(2) + w(3)) * 0.5;
    obstacles.insert(wall_with_gap(mid, axis, 12.0, (0.0, 14.0), 3.0, (2.0, 6.5)));
    let (band, report) = field_case(&obstacles);
    assert!(
        !matches!(report.status, BandStatus::Blocked(_)),
        "{report:?}"
    );
    assert!(report.min_clearance > 0.0, "{report:?}");
    for (_, o) in obstacles.iter() {
        let c = sampled_clearance(band.bubbles(), o);
        assert!(c > 0.0, "polyline clearance {c} to {o:?}");
    }
    assert_overlap(band.bubbles(), 1.5);
}

/// A vertical cylinder wall of radius `r` around (0, 0), depth [0, depth], outward normals.
fn cylinder_net(r: f64, depth: f64, n: usize) -> Obstacle {
    let mut v = Vec::new();
    let mut idx = Vec::new();
    for k in 0..n {
        let a = k as f64 / n as f64 * std::f64::consts::TAU;
        v.push(Vec3::new(r * a.cos(), r * a.sin(), 0.0));
        v.push(Vec3::new(r * a.cos(), r * a.sin(), depth));
    }
    for k in 0..n as u32 {
        let (a0, a1) = (2 * k, 2 * k + 1);
        let (b0, b1) = (2 * ((k + 1) % n as u32), 2 * ((k + 1) % n as u32) + 1);
        // normals (b0 − a0) × (b1 − a0) point outward
        idx.push([a0, b0, b1]);
        idx.push([a0, b1, a1]);
    }
    Obstacle::net(v, idx).unwrap()
}

#[test]
fn band_inside_a_cylindrical_net_stays_inside() {
    let params = BandParams::simulation();
    let mut obstacles = ObstacleSet::new();
    let net = obstacles.insert(cylinder_net(10.0, 15.0, 48));
    // A solid ball on the chord pushes the band towards the net (+y).
    obstacles.insert(Obstacle::ball(Vec3::new(0.0, -1.5, 7.0), 2.5));
    let start = Vec3::new(-6.0, 0.0, 7.0);
    let goal = Vec3::new(6.0, 0.0, 7.0);
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let report = settle(&mut band, start, &obstacles, 60);
    assert!(
        report.min_clearance > 0.0,
        "{report:?} {:#?} {:#?}",
        band.bubbles(),
        band.forces()
    );
    assert_eq!(band.net_free_side(net), Some(NetSide::Inside));
    let mut max_y: f64 = 0.0;
    for b in band.bubbles() {
        let rho = (b.center.x.powi(2) + b.center.y.powi(2)).sqrt();
        assert!(
            rho + b.radius <= 10.0 + 1e-9,
            "bubble {b:?} pokes through the net"
        );
        max_y = max_y.max(b.center.y);
    }
    // the band really was deflected towards the net
    assert!(max_y > 1.0, "max y {max_y}");
    let o = obstacles.get(net).unwrap();
    assert!(sampled_clearance(band.bubbles(), o) > 0.0);
}

/// Issue 10 §1.3: a net whose mesh changes is replaced under its id and keeps the free side the
/// band remembers, even while the vehicle is seen on the other side; the entries of nets that
/// left the set are dropped, so the memory stays bounded when nets come and go.
#[test]
fn a_net_replaced_in_place_keeps_its_free_side_and_removed_nets_are_forgotten() {
    let params = BandParams::simulation();
    let mut obstacles = ObstacleSet::new();
    let mut net = obstacles.insert(cylinder_net(10.0, 15.0, 48));
    let inside = Vec3::new(8.0, 0.0, 7.0);
    let goal = Vec3::new(7.0, 3.0, 7.0);
    let mut band = Band::new(params, inside, &[goal]).unwrap();
    band.update(inside, &obstacles, &Seafloor::None);
    assert_eq!(band.net_free_side(net), Some(NetSide::Inside));
    // The vehicle is now seen outside (an estimate across the panel); the net deforms.
    let outside = Vec3::new(11.0, 0.0, 7.0);
    for k in 1..=50 {
        let old = obstacles
            .replace(net, cylinder_net(10.0 + 0.01 * k as f64, 15.0, 48))
            .unwrap();
        assert_eq!(old.kind, seaband_planner::ObstacleKind::Net);
        band.update(outside, &obstacles, &Seafloor::None);
        assert_eq!(band.net_free_side(net), Some(NetSide::Inside), "update {k}");
        assert_eq!(band.remembered_net_sides(), 1, "update {k}");
    }
    // The replaced mesh is what the set queries (radius 10.5 now).
    let d = obstacles
        .get(net)
        .unwrap()
        .distance(&Vec3::new(0.0, 0.0, 7.0));
    assert!((d - 10.5).abs() < 0.05, "{d}");
    // Removing and re-inserting (a new id each time) forgets the old entry: one per net.
    for k in 0..50 {
        obstacles.remove(net).unwrap();
        net = obstacles.insert(cylinder_net(10.0, 15.0, 48));
        band.update(outside, &obstacles, &Seafloor::None);
        assert_eq!(band.remembered_net_sides(), 1, "re-insertion {k}");
    }
    // ... and a new net's free side is the vehicle's side at first sight.
    assert_eq!(band.net_free_side(net), Some(NetSide::Outside));
    obstacles.remove(net).unwrap();
    band.update(outside, &obstacles, &Seafloor::None);
    assert_eq!(band.remembered_net_sides(), 0);
}

#[test]
fn a_band_that_crossed_the_net_is_pulled_back() {
    let params = BandParams::simulation();
    let mut obstacles = ObstacleSet::new();
    let net = obstacles.insert(cylinder_net(10.0, 15.0, 48));
    let start = Vec3::new(-5.0, 0.0, 7.0);
    let goal = Vec3::new(5.0, 0.0, 7.0);
    let mut band = Band::new(params, start, &[goal]).unwrap();
    band.set_net_free_side(net, NetSide::Inside);
    band.update(start, &obstacles, &Seafloor::None);
    // The force on a bubble outside the net points back inside (towards the axis).
    let o = obstacles.get(net).unwrap();
    let q = o.query(&Vec3::new(10.5, 0.0, 7.0)).unwrap();
    assert_eq!(q.net_side, Some(NetSide::Outside));
    let f = seaband_planner::forces::net_force(q.distance, &-q.normal, true, 20.0, 0.9);
    assert!(f.x < 0.0);
}

#[test]
fn vertical_only_moves_bubbles_along_z_only() {
    // Lab trials, Table 1: w1 → w2 with o2 under the path.
    let params = BandParams::lab();
    let w1 = Vec3::new(-2.0, -0.8, 0.25);
    let w2 = Vec3::new(1.6, -0.8, 0.25);
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::ball(Vec3::new(0.64, -0.87, 0.55), 0.2));
    let mut band = Band::new(params.clone(), w1, &[w2]).unwrap();
    let mut moved = 0.0_f64;
    for _ in 0..30 {
        band.update(w1, &obstacles, &Seafloor::None);
        for b in band.bubbles() {
            // horizontal projection stays on the segment w1–w2 (y = −0.8, x in range)
            assert!((b.center.y + 0.8).abs() < 1e-12, "{b:?}");
            assert!(b.center.x >= -2.0 - 1e-12 && b.center.x <= 1.6 + 1e-12);
            moved = moved.max((b.center.z - 0.25).abs());
        }
        for f in band.forces() {
            assert_eq!((f.total.x, f.total.y), (0.0, 0.0));
        }
    }
    assert!(moved > 0.01, "the band did not deform vertically ({moved})");

    // The same world with free deformation moves bubbles sideways: the check above can fail.
    let free = BandParams {
        deformation: seaband_planner::Deformation::Free,
        ..params
    };
    let mut band = Band::new(free, w1, &[w2]).unwrap();
    for _ in 0..30 {
        band.update(w1, &obstacles, &Seafloor::None);
    }
    assert!(
        band.bubbles()
            .iter()
            .any(|b| (b.center.y + 0.8).abs() > 1e-6)
    );
}

#[test]
fn rebasing_follows_the_vehicle_and_pops_waypoints() {
    let params = BandParams::field();
    let start = Vec3::new(0.0, 0.0, 30.0);
    let wps = [
        Vec3::new(12.0, 0.0, 30.0),
        Vec3::new(12.0, 9.0, 33.0),
        Vec3::new(0.0, 9.0, 30.0),
    ];
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::ball(Vec3::new(6.0, 0.5, 30.0), 1.0));
    let mut band = Band::new(params.clone(), start, &wps).unwrap();
    band.update(start, &obstacles, &Seafloor::None);
    let mut vehicle = start;
    let mut popped = 0;
    let mut steps = 0;
    while !band.is_finished() && steps < 2000 {
        steps += 1;
        let before = band.bubbles().len();
        let remaining_before = band.remaining_waypoints().len();
        // move 0.3 m towards the next bubble
        let target = band.bubbles()[1].center;
        let d = target - vehicle;
        vehicle += if d.norm() > 0.3 {
            d.normalize() * 0.3
        } else {
            d
        };
        let r = band.update(vehicle, &obstacles, &Seafloor::None);
        popped += r.waypoints_reached;
        assert_eq!(
            band.remaining_waypoints().len(),
            remaining_before - r.waypoints_reached
        );
        // the band always starts at the vehicle
        assert_eq!(band.bubbles()[0].center, vehicle);
        // no remaining waypoint is within the acceptance radius
        if let Some(w) = band.remaining_waypoints().first() {
            assert!((w - vehicle).norm() > params.acceptance_radius);
        }
        // the band ends at the last waypoint
        if !band.is_finished() {
            assert_eq!(band.bubbles().last().unwrap().center, wps[2]);
            assert!(band.bubbles().len() <= before + r.insertions);
        }
        assert!(r.min_clearance > 0.0, "{r:?}");
    }
    assert!(band.is_finished(), "not finished after {steps} steps");
    assert_eq!(popped, 3);
    assert_eq!(band.bubbles().len(), 1);
    // reached bubbles were dropped as the vehicle moved: far fewer steps than bubbles×...
    let r = band.update(vehicle, &obstacles, &Seafloor::None);
    assert_eq!(r.status, BandStatus::Ok);
}

#[test]
fn reached_bubbles_are_removed() {
    let params = BandParams::field();
    let start = Vec3::new(0.0, 0.0, 40.0);
    let goal = Vec3::new(30.0, 0.0, 40.0);
    let mut band = Band::new(params, start, &[goal]).unwrap();
    let obstacles = ObstacleSet::new();
    settle(&mut band, start, &obstacles, 10);
    let old = band.bubbles().to_vec();
    assert!(old.len() >= 5);
    // Put the vehicle inside bubbles 1 and 2 (Algorithm 1 lines 7–8 drop both).
    let vehicle = old[1].center + (old[2].center - old[1].center) * 0.6;
    assert!((vehicle - old[1].center).norm() <= old[1].radius);
    assert!((vehicle - old[2].center).norm() <= old[2].radius);
    band.update(vehicle, &obstacles, &Seafloor::None);
    let new = band.bubbles();
    assert_eq!(new[0].center, vehicle);
    // no bubble behind or at the reached ones remains
    for b in &new[1..] {
        assert!(b.center.x > old[2].center.x - 1e-9, "{b:?} was reached");
    }
}

#[test]
fn degenerate_inputs_have_defined_results() {
    let params = BandParams::field();
    let start = Vec3::new(0.0, 0.0, 20.0);
    let goal = Vec3::new(20.0, 0.0, 20.0);

    // An obstacle centred exactly on a bubble.
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let on_bubble = band.bubbles()[2].center;
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::ball(on_bubble, 0.5));
    let r = band.update(start, &obstacles, &Seafloor::None);
    assert!(r.min_clearance.is_finite());
    assert!(matches!(
        r.status,
        BandStatus::Blocked(_) | BandStatus::Degraded(_)
    ));
    for _ in 0..40 {
        let r = band.update(start, &obstacles, &Seafloor::None);
        for b in band.bubbles() {
            assert!(b.center.iter().all(|v| v.is_finite()) && b.radius.is_finite());
        }
        assert!(!r.min_clearance.is_nan());
    }
    let r = band.update(start, &obstacles, &Seafloor::None);
    assert!(r.min_clearance > 0.0, "the band escaped the ball: {r:?}");

    // Coincident bubbles: vehicle at the waypoint of a two-waypoint mission.
    let mut band = Band::new(params.clone(), goal, &[goal, goal, start]).unwrap();
    let r = band.update(goal, &ObstacleSet::new(), &Seafloor::None);
    assert_eq!(r.waypoints_reached, 2);
    assert_eq!(band.remaining_waypoints(), &[start]);

    // Waypoint inside an obstacle: blocked, with the waypoint's index.
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::cuboid(goal, Vec3::new(1.0, 1.0, 1.0), 0.0));
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let r = band.update(start, &obstacles, &Seafloor::None);
    assert_eq!(
        r.status,
        BandStatus::Blocked(BlockedReason::WaypointInObstacle { index: 0 })
    );

    // Vehicle inside an obstacle.
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::ball(start, 2.0));
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let r = band.update(start, &obstacles, &Seafloor::None);
    assert_eq!(
        r.status,
        BandStatus::Blocked(BlockedReason::VehicleInObstacle)
    );

    // Non-finite vehicle: blocked, band unchanged.
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let before = band.bubbles().to_vec();
    let r = band.update(
        Vec3::new(f64::NAN, 0.0, 0.0),
        &ObstacleSet::new(),
        &Seafloor::None,
    );
    assert_eq!(r.status, BandStatus::Blocked(BlockedReason::InvalidVehicle));
    assert_eq!(band.bubbles(), &before[..]);

    // No waypoints: finished, a single bubble.
    let mut band = Band::new(params.clone(), start, &[]).unwrap();
    assert!(band.is_finished());
    let r = band.update(start, &ObstacleSet::new(), &Seafloor::None);
    assert_eq!(r.status, BandStatus::Ok);
    assert_eq!(band.bubbles().len(), 1);

    // An invalid obstacle is ignored by queries.
    let mut obstacles = ObstacleSet::new();
    obstacles.insert(Obstacle::ball(Vec3::new(f64::NAN, 0.0, 0.0), 1.0));
    let mut band = Band::new(params, start, &[goal]).unwrap();
    let r = settle(&mut band, start, &obstacles, 5);
    assert_eq!(r.status, BandStatus::Ok);
    let _ = DegradedReason::NotConverged;
}

#[test]
fn seafloor_limits_the_radius_and_pushes_up() {
    let params = BandParams {
        k_seafloor: 4.0,
        ..BandParams::field()
    };
    let start = Vec3::new(0.0, 0.0, 18.0);
    let goal = Vec3::new(20.0, 0.0, 18.0);
    let seafloor = Seafloor::Flat { depth: 20.0 };
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    for _ in 0..30 {
        band.update(start, &ObstacleSet::new(), &seafloor);
    }
    let b = band.bubbles();
    // interior bubbles moved up (smaller z); radii follow Eq. (19) with the seafloor clearance
    for x in &b[1..b.len() - 1] {
        assert!(x.center.z < 18.0);
        let expected = seaband_planner::forces::radius_from_clearance(20.0 - x.center.z, &params);
        assert!((x.radius - expected).abs() < 1e-9, "{x:?} vs {expected}");
    }
    // endpoints: clearance 2 < r_min + d_safe → r_min
    assert_eq!(b[0].radius, params.r_min);
}

#[test]
fn ball_forces_and_radii_in_the_band_are_eqs_12_13_19() {
    for discretization in [
        seaband_planner::Discretization::Paper,
        seaband_planner::Discretization::LengthWeighted,
    ] {
        let params = BandParams {
            discretization,
            ..BandParams::field()
        };
        let c = Vec3::new(8.0, 19.0, 2.0);
        let mut obstacles = ObstacleSet::new();
        obstacles.insert(Obstacle::ball(c, 1.0));
        let mut band = Band::new(params.clone(), w(1), &[w(2)]).unwrap();
        for _ in 0..3 {
            band.update(w(1), &obstacles, &Seafloor::None);
        }
        for (b, f) in band.bubbles().iter().zip(band.forces()) {
            let dist = (b.center - c).norm();
            // Eq. (12)–(13) by hand
            let d_aff = dist - params.r_min - 1.0 - params.d_safe;
            let expected = (b.center - c) / dist * (params.k_ext * (-d_aff).exp());
            let range = params.influence_range();
            if dist - 1.0 <= range {
                assert!(
                    (f.obstacle - expected).norm() < 1e-12,
                    "{f:?} vs {expected:?}"
                );
            }
            // Eq. (19) by hand (no seafloor): clearance ‖p − p_o‖ − r_o
            let clearance = dist - 1.0;
            let r = if clearance > params.r_max {
                params.r_max
            } else if clearance < params.r_min + params.d_safe {
                params.r_min
            } else {
                clearance - params.d_safe
            };
            assert!((b.radius - r).abs() < 1e-12, "{b:?} vs {r}");
        }
    }
}

#[test]
fn obstacles_added_moved_and_removed_between_updates() {
    let params = BandParams::field();
    let start = Vec3::new(0.0, 0.0, 20.0);
    let goal = Vec3::new(30.0, 0.0, 20.0);
    let mut obstacles = ObstacleSet::new();
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    settle(&mut band, start, &obstacles, 10);
    let straight = band.length();
    // A ball approaches the band from the side, 0.2 m per update (slower than U_max · 10 Hz
    // would allow it to be for the vehicle; the band only has to keep up).
    let id = obstacles.insert(
        Obstacle::ball(Vec3::new(15.0, 8.0, 20.0), 1.5).with_velocity(Vec3::new(0.0, -2.0, 0.0)),
    );
    for k in 0..40 {
        let y = 8.0 - 0.2 * k as f64;
        obstacles
            .set_translation_yaw(id, Vec3::new(15.0, y, 20.0), 0.0, Vec3::new(0.0, -2.0, 0.0))
            .unwrap();
        let r = band.update(start, &obstacles, &Seafloor::None);
        assert!(!r.min_clearance.is_nan());
        for b in band.bubbles() {
            assert!(b.center.iter().all(|v| v.is_finite()));
        }
    }
    let r = settle(&mut band, start, &obstacles, 20);
    assert!(r.min_clearance > 0.0, "{r:?}");
    assert!(
        band.length() > straight + 0.1,
        "the band did not move around the ball"
    );
    assert_eq!(
        obstacles.get(id).unwrap().velocity,
        Vec3::new(0.0, -2.0, 0.0)
    );
    // Removed: the band straightens again.
    obstacles.remove(id).unwrap();
    let r = settle(&mut band, start, &obstacles, 60);
    assert_eq!(r.status, BandStatus::Ok);
    assert!(
        (band.length() - straight).abs() < 1e-3,
        "{} vs {straight}",
        band.length()
    );
}

#[test]
fn heightfield_seafloor_radii_follow_eq_19() {
    use seaband_planner::HeightGrid;
    let params = BandParams {
        k_seafloor: 2.0,
        ..BandParams::field()
    };
    // A ramp: 24 m deep at x = 0, 22 m at x = 40 (bilinear in x, constant in y).
    let grid = HeightGrid::new(
        (0.0, -10.0),
        (40.0, 20.0),
        2,
        2,
        vec![24.0, 22.0, 24.0, 22.0],
    )
    .unwrap();
    let seafloor = Seafloor::Heightfield(grid);
    assert_eq!(seafloor.z_max(20.0, 0.0), Some(23.0));
    let start = Vec3::new(2.0, 0.0, 19.0);
    let goal = Vec3::new(38.0, 0.0, 19.0);
    let mut band = Band::new(params.clone(), start, &[goal]).unwrap();
    let mut r = band.update(start, &ObstacleSet::new(), &seafloor);
    for _ in 0..30 {
        r = band.update(start, &ObstacleSet::new(), &seafloor);
    }
    assert!(
        r.min_clearance > 0.0 && r.min_clearance.is_finite(),
        "{r:?}"
    );
    for b in band.bubbles() {
        let z_max = 24.0 - 2.0 * b.center.x / 40.0;
        let expected = seaband_planner::forces::radius_from_clearance(z_max - b.center.z, &params);
        assert!((b.radius - expected).abs() < 1e-9, "{b:?} vs {expected}");
    }
    // the seafloor force pushed the interior up where the floor is shallower
    let mid = band.bubbles()[band.bubbles().len() / 2];
    assert!(mid.center.z < 19.0);
}
