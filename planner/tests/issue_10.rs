//! Regression tests of issue 10 §1 (planner side), each named after the bug it pins. Each
//! failed on the code before its fix (checked by reverting the fix).
//!
//! * §1.1 the transposed heightfield: `planner/src/obstacle.rs` tests
//!   `heightfield_is_not_transposed`, `heightfield_cell_diagonal_is_documented_one`.
//! * §1.4 the band status misses floor and surface: `status_sees_a_segment_under_a_ridge`,
//!   `status_sees_the_surface`.
//! * §1.5 the vertical-only band leaks: `vertical_only_does_not_leak_horizontal_repulsion`.
//! * §1.6 band bookkeeping: `forces_describe_the_band_after_a_last_insertion`,
//!   `initial_band_respects_max_bubbles`.

use seaband_planner::forces::spring_force;
use seaband_planner::{
    Band, BandError, BandParams, BandStatus, BlockedReason, Deformation, Discretization,
    HeightGrid, Obstacle, ObstacleSet, Seafloor, Vec3,
};

/// A flat 30 m floor with a one-node ridge at x = 10 m rising to 5 m, across the whole grid.
fn ridge_floor() -> Seafloor {
    let (nx, ny) = (41, 3);
    let mut depths = Vec::new();
    for _row in 0..ny {
        for i in 0..nx {
            depths.push(if i == 20 { 5.0 } else { 30.0 });
        }
    }
    Seafloor::Heightfield(HeightGrid::new((0.0, -5.0), (0.5, 5.0), nx, ny, depths).unwrap())
}

#[test]
fn status_sees_a_segment_under_a_ridge() {
    let floor = ridge_floor();
    let vehicle = Vec3::new(0.0, 0.0, 8.0);
    let goal = Vec3::new(20.0, 0.0, 8.0);
    let mut band = Band::new(BandParams::field(), vehicle, &[goal]).unwrap();
    let mut report = band.update(vehicle, &ObstacleSet::new(), &floor);
    for _ in 0..20 {
        report = band.update(vehicle, &ObstacleSet::new(), &floor);
    }
    // No bubble centre is over the ridge (so a check at the centres sees 22 m of water) ...
    for b in band.bubbles() {
        let z_max = floor.z_max(b.center.x, b.center.y).unwrap();
        assert!(z_max - b.center.z > 20.0, "bubble {b:?} is over the ridge");
    }
    // ... but the segment across x = 10 passes 3 m under its crest.
    assert!(
        (report.min_clearance + 3.0).abs() < 1e-9,
        "min clearance {}",
        report.min_clearance
    );
    assert_eq!(report.status, BandStatus::Blocked(BlockedReason::Collision));

    // Over a flat floor the clearance is the deepest end's.
    let flat = Seafloor::Flat { depth: 10.0 };
    let mut band = Band::new(BandParams::field(), vehicle, &[Vec3::new(20.0, 0.0, 9.5)]).unwrap();
    let r = band.update(vehicle, &ObstacleSet::new(), &flat);
    assert!((r.min_clearance - 0.5).abs() < 1e-12, "{}", r.min_clearance);
}

#[test]
fn status_sees_the_surface() {
    // A waypoint above the sea surface is outside C_space (Eq. 3).
    let vehicle = Vec3::new(0.0, 0.0, 3.0);
    let mut band = Band::new(BandParams::field(), vehicle, &[Vec3::new(10.0, 0.0, -1.0)]).unwrap();
    let r = band.update(vehicle, &ObstacleSet::new(), &Seafloor::None);
    assert_eq!(r.status, BandStatus::Blocked(BlockedReason::AboveSurface));
    // A waypoint at the surface is in C_space, and so is a vehicle reading a slightly
    // negative depth at the surface.
    let vehicle = Vec3::new(0.0, 0.0, -0.01);
    let mut band = Band::new(BandParams::field(), vehicle, &[Vec3::new(10.0, 0.0, 0.0)]).unwrap();
    let mut r = band.update(vehicle, &ObstacleSet::new(), &Seafloor::None);
    for _ in 0..10 {
        r = band.update(vehicle, &ObstacleSet::new(), &Seafloor::None);
    }
    assert!(band.bubbles().iter().skip(1).all(|b| b.center.z >= 0.0));
    assert_eq!(r.status, BandStatus::Ok);
}

#[test]
fn vertical_only_does_not_leak_horizontal_repulsion() {
    // A band sloping at 45° past a vertical pole: the pole's repulsion is horizontal, so its
    // ∂/∂z is zero (Sec. 5.2.1); only the springs may move bubbles vertically.
    let params = BandParams {
        deformation: Deformation::VerticalOnly,
        k_surface: 0.0,
        ..BandParams::field()
    };
    let mut set = ObstacleSet::new();
    set.insert(Obstacle::capsule(
        Vec3::new(10.0, 3.0, 0.0),
        Vec3::new(10.0, 3.0, 40.0),
        0.5,
    ));
    let vehicle = Vec3::new(0.0, 0.0, 5.0);
    for discretization in [Discretization::LengthWeighted, Discretization::Paper] {
        let params = BandParams {
            discretization,
            ..params.clone()
        };
        let mut band = Band::new(params, vehicle, &[Vec3::new(20.0, 0.0, 25.0)]).unwrap();
        for _ in 0..5 {
            band.update(vehicle, &set, &Seafloor::None);
        }
        let mut seen = 0;
        let n = band.bubbles().len();
        for (i, f) in band.forces().iter().enumerate().take(n - 1).skip(1) {
            if f.obstacle.norm() > 0.5 && f.obstacle.x.abs() > 0.1 {
                seen += 1;
            }
            assert!(
                f.total.x == 0.0 && f.total.y == 0.0,
                "{discretization:?} bubble {i}: {:?}",
                f.total
            );
            assert!(
                (f.total.z - f.internal.z).abs() < 1e-9,
                "{discretization:?} bubble {i}: total z {} but springs give {} \
                 (obstacle force {:?})",
                f.total.z,
                f.internal.z,
                f.obstacle
            );
        }
        assert!(seen > 0, "no bubble feels the pole along the band");
    }
}

/// Stiffness and rest length of a spring between bubbles of radii `ra`, `rb`, as documented
/// for each discretisation (`Band` module docs, "springs").
fn spring_parameters(p: &BandParams, ra: f64, rb: f64) -> (f64, f64) {
    match p.discretization {
        Discretization::Paper => (p.k_int, p.r_min),
        Discretization::LengthWeighted => {
            let s_ref = 2.0 * p.r_max - p.d_ol;
            let lo = (ra - rb).abs();
            let width = (ra + rb - p.d_ol - lo).max(2.0 * p.r_min - p.d_ol);
            (p.k_int * s_ref / width, lo)
        }
    }
}

#[test]
fn forces_describe_the_band_after_a_last_insertion() {
    // Field case 6.2.2 (Eq. 35–36), first update from the straight line with no insertion
    // round left after the first: the inserted bubbles are not relaxed.
    let w = [
        Vec3::new(8.0, 15.0, 3.0),
        Vec3::new(8.0, 22.0, 3.0),
        Vec3::new(2.0, 20.0, 3.0),
        Vec3::new(4.0, 12.0, 3.0),
    ];
    let mut set = ObstacleSet::new();
    set.insert(Obstacle::ball(Vec3::new(8.0, 19.0, 2.0), 1.0));
    set.insert(Obstacle::ball(Vec3::new(3.0, 15.0, 4.0), 1.0));
    for discretization in [Discretization::LengthWeighted, Discretization::Paper] {
        let params = BandParams {
            discretization,
            max_insertion_rounds: 0,
            ..BandParams::field()
        };
        let mut band = Band::new(params.clone(), w[0], &w[1..]).unwrap();
        let r = band.update(w[0], &set, &Seafloor::None);
        assert!(r.insertions > 0, "the test needs an insertion");
        let b = band.bubbles();
        assert_eq!(band.forces().len(), b.len());
        for i in 1..b.len() - 1 {
            let (kl, ll) = spring_parameters(&params, b[i - 1].radius, b[i].radius);
            let (kr, lr) = spring_parameters(&params, b[i].radius, b[i + 1].radius);
            let expected = spring_force(&b[i].center, &b[i - 1].center, kl, ll)
                + spring_force(&b[i].center, &b[i + 1].center, kr, lr);
            let got = band.forces()[i].internal;
            assert!(
                (got - expected).norm() < 1e-9,
                "{discretization:?} bubble {i} of {}: internal force {got:?}, \
                 its springs give {expected:?}",
                b.len()
            );
        }
    }
}

#[test]
fn initial_band_respects_max_bubbles() {
    // Three legs of ~40 m: 9 segments each with Table 2 (spacing 4.5 m), 28 bubbles wanted.
    let vehicle = Vec3::new(0.0, 0.0, 10.0);
    let wps = [
        Vec3::new(40.0, 0.0, 10.0),
        Vec3::new(40.0, 40.0, 10.0),
        Vec3::new(0.0, 40.0, 10.0),
    ];
    let params = BandParams {
        max_bubbles: 10,
        ..BandParams::field()
    };
    let mut band = Band::new(params.clone(), vehicle, &wps).unwrap();
    assert!(
        band.bubbles().len() <= 10,
        "{} bubbles",
        band.bubbles().len()
    );
    assert_eq!(band.bubbles().iter().filter(|b| b.is_waypoint).count(), 3);
    let r = band.update(vehicle, &ObstacleSet::new(), &Seafloor::None);
    assert!(r.bubbles <= 10);
    assert!(
        matches!(r.status, BandStatus::Degraded(_)),
        "{:?}",
        r.status
    );
    // Enough room: the full subdivision.
    let band = Band::new(BandParams::field(), vehicle, &wps).unwrap();
    assert_eq!(band.bubbles().len(), 28);
    // Fewer bubbles than the vehicle and the waypoints need.
    let params = BandParams {
        max_bubbles: 3,
        ..BandParams::field()
    };
    assert!(matches!(
        Band::new(params, vehicle, &wps),
        Err(BandError::TooManyWaypoints {
            waypoints: 3,
            max_bubbles: 3
        })
    ));
}
