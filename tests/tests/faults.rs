//! Issue 16: the fault worlds. A dead horizontal thruster on paper case 6.2.2 slows the
//! mission (the pilot derates its U_max) without collision; with fault-tolerant allocation off the same fault makes it
//! fail (honestly: measured, not asserted by fiat). Thruster indices are checked against
//! the vehicle.

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, RunOutput};
use seaband_sim::scenario::{LoadedWorld, load_world, parse_world};

fn run(world: &LoadedWorld) -> RunOutput {
    let built = build(world).unwrap_or_else(|e| panic!("{e}"));
    seaband_sim::gnc::run(&built, &RunOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", world.name()))
}

fn world(name: &str) -> LoadedWorld {
    let path = seaband_tests::workspace().join(format!("worlds/{name}.toml"));
    load_world(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The world `name` with `[controller] fault_tolerant_allocation = false`.
fn without_fault_tolerance(name: &str) -> LoadedWorld {
    let path = seaband_tests::workspace().join(format!("worlds/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[controller]\n"));
    let off = text.replacen(
        "[controller]\n",
        "[controller]\nfault_tolerant_allocation = false\n",
        1,
    );
    let w = parse_world(&off, &path).unwrap_or_else(|e| panic!("{e}"));
    assert!(!build(&w).unwrap().fault_tolerant_allocation);
    w
}

/// When the vehicle pops its last waypoint (on its own estimate).
fn last_pop_s(out: &RunOutput) -> f64 {
    let w = &out.metrics.waypoints;
    assert_eq!(
        out.metrics.waypoints_popped,
        w.len(),
        "not every waypoint popped"
    );
    w.last().and_then(|w| w.popped_at_s).unwrap()
}

#[test]
fn a_dead_thruster_slows_the_mission_without_collision_and_the_fault_is_recorded() {
    let healthy = run(&world("field-virtual-obstacles"));
    let dead = run(&world("fault-thruster-dead"));
    // Both complete on the truth (with the pilot popping on half the acceptance radius;
    // popping on the rim, w4 was missed on the truth at seed 1, see the world file).
    assert!(healthy.metrics.passed && dead.metrics.passed);
    assert!(healthy.metrics.mission_complete && dead.metrics.mission_complete);
    assert!(dead.metrics.collisions.is_empty());
    let (t0, t1) = (last_pop_s(&healthy), last_pop_s(&dead));
    assert!(
        t1 > t0 + 5.0,
        "dead thruster {t1:.1} s vs healthy {t0:.1} s"
    );
    let (d0, d1) = (
        healthy.metrics.mission_time_s.unwrap(),
        dead.metrics.mission_time_s.unwrap(),
    );
    assert!(
        d1 > d0 + 5.0,
        "done on the truth: dead {d1:.1} s vs healthy {d0:.1} s"
    );
    let f = &dead.metrics.faults;
    assert_eq!(f.len(), 1, "{f:?}");
    assert_eq!((f[0].time_s, f[0].kind.as_str()), (60.0, "thruster_dead"));
    assert!(healthy.metrics.faults.is_empty());
    // The event log carries it too (the recording gets the same events).
    assert!(
        dead.events
            .iter()
            .any(|e| e.kind == "fault" && e.time_s == 60.0 && e.text.contains("thruster 0 dead"))
    );
    println!(
        "last pop: healthy {t0:.1} s, thruster 0 dead at 60 s {t1:.1} s; done on the truth {d0:.1} s, {d1:.1} s"
    );
}

#[test]
fn without_fault_tolerant_allocation_the_dead_thruster_world_fails() {
    let out = run(&without_fault_tolerance("fault-thruster-dead"));
    let m = &out.metrics;
    assert!(
        !m.mission_complete,
        "the pseudo-inverse over a dead thruster should not complete 6.2.2: {:?}",
        m.mission_time_s
    );
    let reached = m
        .waypoints
        .iter()
        .filter(|w| w.reached_at_s.is_some())
        .count();
    assert!(reached < m.waypoints.len());
    // Not the estimate-vs-truth miss of the fault-tolerant run (which pops all four on
    // its estimate): the vehicle never gets there, even by its own reckoning.
    assert!(
        m.waypoints_popped < m.waypoints.len(),
        "{} popped",
        m.waypoints_popped
    );
    // The world's own expectations catch it: the world fails.
    assert!(!m.passed, "{:?}", m.expectations);
    println!("fault-tolerant allocation off: {reached}/4 waypoints");
}

#[test]
fn without_fault_tolerant_allocation_a_stuck_thruster_collides() {
    let on = run(&world("fault-thruster-stuck"));
    let off = run(&without_fault_tolerance("fault-thruster-stuck"));
    assert!(
        on.metrics.passed,
        "the stuck world states its known failures"
    );
    assert!(on.metrics.collisions.is_empty());
    assert!(
        !off.metrics.collisions.is_empty(),
        "without fault tolerance the stuck thruster drives the vehicle into an obstacle"
    );
    let reached = |o: &RunOutput| {
        o.metrics
            .waypoints
            .iter()
            .filter(|w| w.reached_at_s.is_some())
            .count()
    };
    assert!(reached(&on) > reached(&off));
}

#[test]
fn a_thruster_index_beyond_the_vehicle_is_an_error() {
    let path = seaband_tests::workspace().join("worlds/fault-thruster-dead.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let bad = text.replacen("thruster = 0\n", "thruster = 6\n", 1);
    let w = parse_world(&bad, &path).unwrap();
    let err = build(&w).unwrap_err();
    let d = &err.diagnostics()[0];
    assert_eq!(d.field, "faults[0].thruster", "{err}");
    assert!(d.message.contains("this vehicle has 6 thrusters"), "{err}");
    let line = bad.lines().position(|l| l == "thruster = 6").unwrap() + 1;
    assert_eq!(d.line, line, "{err}");
    let stuck = text.replacen(
        "kind = \"thruster_dead\"\nthruster = 0\n",
        "kind = \"thruster_stuck\"\nthruster = 0\nforce_n = 500\n",
        1,
    );
    let err = build(&parse_world(&stuck, &path).unwrap()).unwrap_err();
    assert!(
        err.to_string().contains("outside thruster 0's limits"),
        "{err}"
    );
}

#[test]
fn a_fault_world_is_deterministic() {
    let w = world("fault-dvl-usbl");
    let (a, b) = (run(&w), run(&w));
    assert_eq!(a.metrics, b.metrics);
    assert_eq!(a.metrics.faults.len(), 2);
    assert!(
        a.metrics.estimation.max_horizontal_m > 1.5,
        "the burst must show"
    );
}
