//! The field case run on the host: what the firmware must reproduce, checked for itself.

use seaband_fieldcase::{DEFAULT_STEPS, WAYPOINTS, argus_mini, run};

/// The hand-written model the firmware flies is the URDF's, in everything the controller
/// reads.
#[test]
fn argus_mini_matches_the_urdf() {
    let urdf = seaband_vehicles::builtin::argus_mini();
    let ours = argus_mini();
    assert_eq!(ours.m_rb, urdf.m_rb);
    assert_eq!(ours.m_a, urdf.m_a);
    assert_eq!(ours.added_mass_coriolis, urdf.added_mass_coriolis);
    assert_eq!(ours.d_linear, urdf.d_linear);
    assert_eq!(ours.d_quadratic, urdf.d_quadratic);
    assert_eq!(ours.weight_n, urdf.weight_n);
    assert_eq!(ours.buoyancy_n, urdf.buoyancy_n);
    assert_eq!(ours.thrusters, urdf.thrusters);
}

/// The same run twice gives the same bits (the firmware's comparison rests on it), and the
/// kinematic vehicle flies the mission: every waypoint, no contact with O1 or O2.
#[test]
fn the_run_is_deterministic_and_flies_the_mission() {
    let a = run(DEFAULT_STEPS, |_, _| {}).unwrap();
    let b = run(DEFAULT_STEPS, |_, _| {}).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.lines(), b.lines());
    assert_eq!(a.waypoints_reached, WAYPOINTS.len(), "{:#?}", a);
    assert!(a.done_at.is_some_and(|k| k < DEFAULT_STEPS), "{a:#?}");
    assert!(a.min_clearance.iter().all(|&c| c > 0.0), "{a:#?}");
    assert!(
        a.tau_sum.iter().all(|t| t.is_finite() && *t != 0.0),
        "{a:#?}"
    );
}

/// The callback sees every step, in order.
#[test]
fn each_step_is_reported() {
    let mut seen = Vec::new();
    run(7, |k, _| seen.push(k)).unwrap();
    assert_eq!(seen, (0..7).collect::<Vec<_>>());
}

/// The recorded 6.2.2 input parses to 300 states, starts where the world starts, and the
/// replay is deterministic and finite; a malformed line is a clear error.
#[test]
fn the_recording_replays() {
    let states = seaband_fieldcase::parse_recording(seaband_fieldcase::RECORDED_NAV_CSV).unwrap();
    assert_eq!(states.len(), 300);
    assert_eq!(states[0].position(), nalgebra::Vector3::new(8.0, 13.0, 3.0));
    let a = seaband_fieldcase::replay(&states, |_, _| {}).unwrap();
    let b = seaband_fieldcase::replay(&states, |_, _| {}).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.outputs.len(), 300);
    assert_eq!(a.lines().len(), 302);
    assert!(a.waypoints_reached >= 1, "{}", a.waypoints_reached); // w1 is 2 m from the start
    assert!(a.outputs.iter().flatten().all(|x| x.is_finite()));
    assert_eq!(
        seaband_fieldcase::parse_recording("t_s,x\n0,1,2\n"),
        Err(seaband_fieldcase::ReplayError::BadLine { line: 2 })
    );
}
