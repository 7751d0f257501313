//! Acceptance: contacts are detected by Rapier and reported with time and names.

use nalgebra::Vector4;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::prelude::SharedShape;
use seaband_planner::{HeightGrid, Seafloor};
use seaband_sim::physics::{BodyKind, PhysicsConfig, PhysicsWorld};
use seaband_vehicles::builtin;

#[test]
fn vehicle_driven_into_a_fixed_obstacle_reports_a_contact() {
    let mut w = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
    let id = w
        .add_vehicle(
            "argus",
            builtin::argus_mini(),
            &Vector4::new(0.0, 0.0, 5.0, 0.0),
        )
        .unwrap();
    // A wall whose face is 3 m ahead (the hull's bow is at x = 0.45 m).
    w.add_body(
        "wall",
        SharedShape::cuboid(0.5, 5.0, 5.0),
        Pose::from_translation(Vector::new(3.5, 0.0, 5.0)),
        BodyKind::Fixed,
    )
    .unwrap();
    let mut events = Vec::new();
    let mut max_speed: f64 = 0.0;
    for _ in 0..3000 {
        w.set_vehicle_thrust(id, &Vector4::new(380.0, 0.0, 0.0, 0.0));
        w.step();
        events.extend(w.drain_contact_events());
        let s = w.vehicle_state(id).unwrap();
        assert!(
            s.eta.iter().chain(s.nu.iter()).all(|x| x.is_finite()),
            "NaN: {s:?}"
        );
        max_speed = max_speed.max(s.nu.fixed_rows::<3>(0).norm());
        // Never through the wall (bow at x + 0.45 against the face at x = 3).
        assert!(s.eta[0] + 0.45 < 3.0 + 0.05, "x = {}", s.eta[0]);
    }
    let first = events.iter().find(|e| e.started).expect("a contact event");
    println!(
        "first contact {first:?}, {} events, max speed {max_speed:.3} m/s",
        events.len()
    );
    assert_eq!(
        (first.body_a.as_str(), first.body_b.as_str()),
        ("argus", "wall")
    );
    // 2.55 m at up to 0.77 m/s: a few seconds.
    assert!(
        first.time_s > 3.0 && first.time_s < 10.0,
        "t = {}",
        first.time_s
    );
    assert!(max_speed < 1.0, "no explosion: {max_speed}");
    // Pressed against the wall, the vehicle stays there, nearly at rest.
    let s = w.vehicle_state(id).unwrap();
    assert!(s.nu[0].abs() < 0.05, "{}", s.nu[0]);
}

#[test]
fn sinking_onto_the_seafloor_reports_a_contact() {
    let mut w = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
    let id = w
        .add_vehicle(
            "argus",
            builtin::argus_mini(),
            &Vector4::new(0.0, 0.0, 2.0, 0.0),
        )
        .unwrap();
    w.add_seafloor(&Seafloor::Flat { depth: 3.0 }).unwrap();
    let mut events = Vec::new();
    for _ in 0..2000 {
        w.set_vehicle_thrust(id, &Vector4::new(0.0, 0.0, 150.0, 0.0));
        w.step();
        events.extend(w.drain_contact_events());
    }
    let e = events
        .iter()
        .find(|e| e.started)
        .expect("a contact with the seafloor");
    assert_eq!(
        (e.body_a.as_str(), e.body_b.as_str()),
        ("argus", "seafloor")
    );
    let z = w.vehicle_state(id).unwrap().eta[2];
    assert!(z + 0.25 < 3.05, "hull bottom at {} m", z + 0.25);
}

#[test]
fn a_kinematic_vessel_hitting_the_vehicle_reports_a_contact() {
    let mut w = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
    let id = w
        .add_vehicle(
            "argus",
            builtin::argus_mini(),
            &Vector4::new(0.0, 0.0, 1.0, 0.0),
        )
        .unwrap();
    let vessel = w
        .add_body(
            "vessel",
            SharedShape::cuboid(5.0, 2.0, 1.0),
            Pose::from_translation(Vector::new(0.0, 10.0, 1.0)),
            BodyKind::Kinematic,
        )
        .unwrap();
    let mut events = Vec::new();
    for k in 0..1500 {
        let y = 10.0 - 1.0 * (k + 1) as f64 * w.dt_s();
        w.set_kinematic_pose(vessel, Pose::from_translation(Vector::new(0.0, y, 1.0)));
        w.step();
        events.extend(w.drain_contact_events());
        let s = w.vehicle_state(id).unwrap();
        assert!(s.eta.iter().chain(s.nu.iter()).all(|x| x.is_finite()));
    }
    let e = events.iter().find(|e| e.started).expect("contact");
    assert_eq!((e.body_a.as_str(), e.body_b.as_str()), ("argus", "vessel"));
    // Vessel face reaches the hull side (y = 0.325) after (10 − 2 − 0.325) s.
    assert!((e.time_s - 7.675).abs() < 0.2, "t = {}", e.time_s);
    // The vehicle is pushed away (towards −y).
    assert!(w.vehicle_state(id).unwrap().eta[1] < -1.0);
}

#[test]
fn duplicate_names_are_rejected() {
    let mut w = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
    w.add_vehicle("a", builtin::argus_mini(), &Vector4::zeros())
        .unwrap();
    assert!(
        w.add_body(
            "a",
            SharedShape::ball(1.0),
            Pose::identity(),
            BodyKind::Fixed
        )
        .is_err()
    );
}

#[test]
fn a_heightfield_seafloor_is_hit_where_it_is_shallow() {
    let mut w = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
    // A slope: 4 m deep at x = −10, 2 m deep at x = +10.
    let floor = Seafloor::Heightfield(
        HeightGrid::new(
            (-10.0, -10.0),
            (10.0, 10.0),
            3,
            3,
            vec![4.0, 3.0, 2.0, 4.0, 3.0, 2.0, 4.0, 3.0, 2.0],
        )
        .unwrap(),
    );
    assert_eq!(floor.z_max(5.0, 0.0), Some(2.5));
    w.add_seafloor(&floor).unwrap();
    let id = w
        .add_vehicle(
            "argus",
            builtin::argus_mini(),
            &Vector4::new(5.0, 0.0, 1.0, 0.0),
        )
        .unwrap();
    let mut events = Vec::new();
    for _ in 0..2000 {
        w.set_vehicle_thrust(id, &Vector4::new(0.0, 0.0, 150.0, 0.0));
        w.step();
        events.extend(w.drain_contact_events());
        let s = w.vehicle_state(id).unwrap();
        assert!(s.eta.iter().chain(s.nu.iter()).all(|x| x.is_finite()));
    }
    let e = events
        .iter()
        .find(|e| e.started)
        .expect("contact with the heightfield");
    assert_eq!(e.body_b, "seafloor");
    // Resting on the slope: the hull bottom (z + 0.25 m) near the local depth.
    let s = w.vehicle_state(id).unwrap();
    let d = floor.z_max(s.eta[0], s.eta[1]).unwrap();
    assert!(
        s.eta[2] + 0.25 < d + 0.1,
        "hull bottom {} vs floor {d}",
        s.eta[2] + 0.25
    );
    assert!(s.eta[2] > 1.5, "it did sink: z = {}", s.eta[2]);
    let invalid = Seafloor::Flat { depth: f64::NAN };
    assert!(w.add_seafloor(&invalid).is_err());
}

/// Issue 10 §1.12: Rapier's contact solver knows the vehicle's rigid-body mass `m` of `M_RB`
/// (isotropic, 90 kg for the Argus), not `M = M_RB + M_A` (144 kg in surge). Pinned here: the
/// body's mass and inertia, and the consequence for a collision with a free body.
#[test]
fn contacts_see_the_rigid_body_mass_not_the_added_mass() {
    let mut model = builtin::argus_mini();
    let m11 = model.mass_matrix()[(0, 0)];
    assert_eq!((model.mass_kg(), m11), (90.0, 144.0));
    // No damping and neutral buoyancy: between contacts the vehicle coasts, so its speed after
    // the hit is the one the contact gave it.
    model.d_linear = Vector4::zeros();
    model.d_quadratic = Vector4::zeros();
    model.buoyancy_n = model.weight_n;
    let mut w = PhysicsWorld::new(PhysicsConfig::default()).unwrap();
    let id = w
        .add_vehicle("argus", model, &Vector4::new(0.0, 0.0, 5.0, 0.0))
        .unwrap();
    // A 90 kg ball (no hydrodynamics) at 1 m/s hits the bow head-on along −x.
    let radius: f64 = 0.2;
    let density = 90.0 / (4.0 / 3.0 * core::f64::consts::PI * radius.powi(3));
    let ball = w
        .add_body(
            "ball",
            SharedShape::ball(radius),
            Pose::from_translation(Vector::new(1.5, 0.0, 5.0)),
            BodyKind::Dynamic { density },
        )
        .unwrap();
    // Rapier computes the bodies' mass properties in its first step.
    w.step();
    let rb = &w.rapier.bodies[w.vehicle_body(id).unwrap()];
    assert!((rb.mass() - 90.0).abs() < 1e-9, "Rapier mass {}", rb.mass());
    let iz = rb.mass_properties().local_mprops.principal_inertia().z;
    assert!((iz - 13.0).abs() < 1e-9, "Rapier I_z {iz}");
    let m_ball = w.rapier.bodies[ball].mass();
    assert!((m_ball - 90.0).abs() < 1e-6, "{m_ball}");
    w.rapier.bodies[ball].set_linvel(Vector::new(-1.0, 0.0, 0.0), true);
    let mut events = Vec::new();
    for _ in 0..300 {
        w.step();
        events.extend(w.drain_contact_events());
    }
    assert!(
        events.iter().any(|e| e.started && e.body_b == "ball"),
        "{events:?}"
    );
    let u = w.vehicle_state(id).unwrap().nu[0];
    let u_ball = w.rapier.bodies[ball].linvel().x;
    // An inelastic hit (Rapier's default restitution 0) shares the momentum with the masses
    // Rapier knows: u = m_b v0 / (m_b + m) = −0.5 m/s. With the surge added mass the water would
    // allow only m_b v0 / (m_b + M11) = −0.385 m/s.
    let with_rapier_mass = -m_ball / (m_ball + 90.0);
    let with_added_mass = -m_ball / (m_ball + m11);
    println!(
        "vehicle u = {u:.4} m/s, ball {u_ball:.4} m/s; m: {with_rapier_mass:.4}, M11: {with_added_mass:.4}"
    );
    assert!((u - with_rapier_mass).abs() < 0.02, "u = {u}");
    assert!((u - with_added_mass).abs() > 0.1, "u = {u}");
    // Momentum is conserved with Rapier's masses.
    let p = 90.0 * u + m_ball * u_ball;
    assert!((p + m_ball).abs() < 0.02 * m_ball, "momentum {p}");
}
