//! Every world in `worlds/` runs headless and meets its expectations — the same check as
//! `seaband test worlds/`, in-process.

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, SimRun, run};
use seaband_sim::scenario::load_world;

#[test]
fn every_world_meets_its_expectations() {
    let dir = seaband_tests::workspace().join("worlds");
    let files = seaband_sim::worlds_in(&dir).expect("worlds/ is readable");
    assert!(
        files.len() >= 8,
        "expected the paper's worlds and more, found {files:?}"
    );
    let mut failures = Vec::new();
    for path in &files {
        let world = load_world(path).unwrap_or_else(|e| panic!("{e}"));
        let built = build(&world).unwrap_or_else(|e| panic!("{e}"));
        let out = run(&built, &RunOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for e in out.metrics.expectations.iter().filter(|e| !e.passed) {
            failures.push(format!(
                "{}: {} — {}",
                world.name(),
                e.expectation,
                e.measured
            ));
        }
        assert!(
            !out.metrics.expectations.is_empty(),
            "{} states no expectations",
            world.name()
        );
    }
    assert!(
        failures.is_empty(),
        "failed expectations:\n{}",
        failures.join("\n")
    );
}

#[test]
fn paper_worlds_state_the_papers_outcomes() {
    use seaband_sim::scenario::Expectation;
    let dir = seaband_tests::workspace().join("worlds");
    let needs = |name: &str, check: &dyn Fn(&[Expectation]) -> bool| {
        let w = load_world(&dir.join(format!("{name}.toml"))).unwrap();
        let expect: Vec<Expectation> = w
            .file
            .expect
            .iter()
            .map(|e| e.expectation.clone())
            .collect();
        assert!(check(&expect), "{name} lacks a paper expectation");
    };
    let has = |e: &[Expectation], f: &dyn Fn(&Expectation) -> bool| e.iter().any(f);
    for name in [
        "sim-dynamic-obstacles",
        "sim-net-pen-docking",
        "lab-obstacle-course",
        "field-waypoints",
        "field-virtual-obstacles",
        "field-intercepting-vehicle",
    ] {
        needs(name, &|e| {
            has(e, &|x| matches!(x, Expectation::AllWaypointsReached {}))
                && has(e, &|x| matches!(x, Expectation::NoCollision {}))
        });
    }
    needs("field-virtual-obstacles", &|e| {
        has(
            e,
            &|x| matches!(x, Expectation::PassesBelow { obstacle, .. } if obstacle == "O1"),
        ) && has(
            e,
            &|x| matches!(x, Expectation::PassesAbove { obstacle, .. } if obstacle == "O2"),
        )
    });
    needs("field-intercepting-vehicle", &|e| {
        has(e, &|x| matches!(x, Expectation::PassesBelow { .. }))
    });
}

#[test]
fn avoidance_is_necessary_in_the_dynamic_obstacle_world() {
    // The same world with the band blind to obstacles must collide: the obstacles are
    // placed and timed so that a straight run hits them.
    let path = seaband_tests::workspace().join("worlds/sim-dynamic-obstacles.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[planner]\n"));
    let blind = text.replacen("[planner]\n", "[planner]\nenabled = false\n", 1);
    let world = seaband_sim::scenario::parse_world(&blind, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    let out = run(&built, &RunOptions::default()).unwrap();
    assert!(
        !out.metrics.collisions.is_empty(),
        "without avoidance the vehicle should hit an obstacle: {:?}",
        out.metrics.clearances
    );
    assert!(!out.metrics.passed);
}

/// One recorded instant: time, vehicle position, bubble centres, obstacle positions (in
/// the scene's obstacle order).
type BandSample = (f64, [f64; 3], Vec<[f64; 3]>, Vec<[f64; 3]>);

/// Records the band and the obstacles at every recorded instant.
#[derive(Default)]
struct BandProbe {
    obstacle_names: Vec<String>,
    samples: Vec<BandSample>,
}

impl seaband_sim::telemetry::TelemetrySink for BandProbe {
    fn begin(&mut self, scene: &seaband_sim::telemetry::Scene) {
        self.obstacle_names = scene.obstacles.iter().map(|o| o.name.clone()).collect();
    }
    fn record(&mut self, s: &seaband_sim::telemetry::Snapshot) {
        let Some(v) = s.vehicle else { return };
        self.samples.push((
            s.time_s,
            v.position,
            s.bubbles.iter().map(|b| b.0).collect(),
            s.obstacle_poses.iter().map(|p| p.position).collect(),
        ));
    }
    fn event(&mut self, _: &seaband_sim::telemetry::Event) {}
}

fn distance_to_polyline(p: &[f64; 3], line: &[[f64; 3]]) -> f64 {
    let d = |a: &[f64; 3], b: &[f64; 3]| -> [f64; 3] { [a[0] - b[0], a[1] - b[1], a[2] - b[2]] };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    line.windows(2)
        .map(|w| {
            let (ab, ap) = (d(&w[1], &w[0]), d(p, &w[0]));
            let t = (dot(ap, ab) / dot(ab, ab).max(1e-12)).clamp(0.0, 1.0);
            let q = [
                w[0][0] + t * ab[0],
                w[0][1] + t * ab[1],
                w[0][2] + t * ab[2],
            ];
            dot(d(p, &q), d(p, &q)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_docking_vessel_does_not_force_a_replan_a_known_failure() {
    // Issue 10 §2 asks that the vessel of sim-net-pen-docking really change the band, not
    // only pass by (the paper's Fig. 6). The same world without the vessel is the
    // reference: while the vessel is near the vehicle, how far does the band of the real
    // run depart from the reference band? At U_max = 0.5 m/s on every route we tried the
    // vessel passes 1 m or more over the band, which hugs the net 3-4 m deep, and the
    // band departs by centimetres (see worlds/sim-net-pen-docking.toml). This test states
    // that known failure: it fails when the vessel starts to force a replan (a departure
    // of 2 m or more), so that the world, its docs and this test get updated.
    let path = seaband_tests::workspace().join("worlds/sim-net-pen-docking.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text
        .find("[[obstacles]]\nname = \"vessel\"")
        .expect("the vessel entry");
    let end = start
        + text[start..]
            .find("\n[mission]")
            .expect("[mission] after the vessel");
    let vessel_clearance =
        "[[expect]]\nkind = \"min_clearance\"\ntarget = \"vessel\"\nat_least_m = 0.61\n";
    assert!(text.contains(vessel_clearance));
    let without = format!("{}{}", &text[..start], &text[end..]).replace(vessel_clearance, "");
    let run = |text: &str| {
        let world =
            seaband_sim::scenario::parse_world(text, &path).unwrap_or_else(|e| panic!("{e}"));
        let built = build(&world).unwrap();
        let mut probe = BandProbe::default();
        let out = SimRun::new(&built, &RunOptions::default())
            .unwrap()
            .with_sink(Some(&mut probe))
            .run_to_end()
            .unwrap();
        (out, probe)
    };
    let (with_out, with) = run(&text);
    let (_, reference) = run(&without);
    assert!(
        with_out.metrics.passed,
        "{:#?}",
        with_out.metrics.expectations
    );
    let vessel = with
        .obstacle_names
        .iter()
        .position(|n| n == "vessel")
        .unwrap();
    let mut near = 0;
    let mut largest_departure: f64 = 0.0;
    let mut early_departure: f64 = 0.0;
    for ((t, v, band, obstacles), (t_ref, _, band_ref, _)) in
        with.samples.iter().zip(&reference.samples)
    {
        assert_eq!(t, t_ref, "both runs record at the same instants");
        let o = obstacles[vessel];
        let gap = ((o[0] - v[0]).powi(2) + (o[1] - v[1]).powi(2)).sqrt();
        let departure = band
            .iter()
            .map(|b| distance_to_polyline(b, band_ref))
            .fold(0.0, f64::max);
        if gap < 20.0 {
            near += 1;
            largest_departure = largest_departure.max(departure);
        } else if *t < 10.0 {
            early_departure = early_departure.max(departure);
        }
    }
    assert!(near > 0, "the vessel never came within 20 m of the vehicle");
    assert!(
        early_departure < 0.05,
        "the bands differ before the vessel is near: {early_departure:.3} m"
    );
    assert!(
        largest_departure < 2.0,
        "the vessel now forces a replan (the band departs {largest_departure:.2} m from the vessel-free band, {near} samples within 20 m): drop the known failure in worlds/sim-net-pen-docking.toml and docs/reproduction.md, and assert the replan here"
    );
    // The world's default band is the velocity-aware one (the vessel's velocity is known):
    // it gives way 0.70 m (the paper's static band: 0.07 m), still no replan.
    assert!(
        (0.4..1.0).contains(&largest_departure),
        "the band departs {largest_departure:.2} m from the vessel-free band ({near} samples within 20 m); the world says 0.70 m: update worlds/sim-net-pen-docking.toml"
    );
}

#[test]
fn without_the_fallback_the_stuck_worlds_are_reported_and_never_ok() {
    // Issue 13 §5: each stuck world passes with the global fallback (the world test above);
    // its sibling with `fallback = false` (the paper's band alone) must be reported stuck
    // or blocked, never Ok, and must not reach the waypoint. 150 s is far beyond the stuck
    // detector's window; the full duration only repeats the same blocked updates.
    for name in [
        "stuck-u-trap",
        "stuck-rope-wall",
        "stuck-under-keel",
        "stuck-two-net-pens",
    ] {
        let path = seaband_tests::workspace().join(format!("worlds/{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("[planner]\n") && text.contains("\nduration_s = "));
        let duration = text
            .lines()
            .find(|l| l.starts_with("duration_s = "))
            .unwrap()
            .to_string();
        let alone = text
            .replacen("[planner]\n", "[planner]\nfallback = false\n", 1)
            .replacen(&duration, "duration_s = 150", 1);
        let world =
            seaband_sim::scenario::parse_world(&alone, &path).unwrap_or_else(|e| panic!("{e}"));
        let built = build(&world).unwrap();
        assert!(!built.fallback.enabled);
        let out = run(&built, &RunOptions::default()).unwrap();
        let p = &out.metrics.planner;
        assert_eq!(p.ok, 0, "{name}: the band alone must never be Ok: {p:?}");
        assert!(p.stuck > 0, "{name}: the stuck detector must report: {p:?}");
        assert_eq!(p.reseeds + p.held, 0, "{name}: nothing may reseed: {p:?}");
        assert!(
            !out.metrics.mission_complete,
            "{name}: the band alone should not reach the waypoint"
        );
    }
}

/// Least clearance of the vehicle centre to the world's obstacles (m), collisions, passed.
fn dynamic_world_outcome(obstacle_motion: &str) -> (f64, usize, bool) {
    let path = seaband_tests::workspace().join("worlds/sim-dynamic-obstacles.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[planner]\n"));
    let text = text.replacen(
        "[planner]\n",
        &format!("[planner]\nobstacle_motion = \"{obstacle_motion}\"\n"),
        1,
    );
    let world = seaband_sim::scenario::parse_world(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    let out = run(&built, &RunOptions::default()).unwrap();
    let least = out
        .metrics
        .clearances
        .iter()
        .filter(|c| c.target.starts_with('O'))
        .map(|c| c.min_m)
        .fold(f64::INFINITY, f64::min);
    (least, out.metrics.collisions.len(), out.metrics.passed)
}

/// Issue 12: the paper's band (`obstacle_motion = "static"`) in the restored dynamic world
/// does worse than the predicting band (the world's default): it comes closer to the
/// obstacles or hits them. Both outcomes are printed.
#[test]
fn paper_band_does_worse_in_the_dynamic_obstacle_world() {
    let (s_least, s_hits, s_passed) = dynamic_world_outcome("static");
    let (p_least, p_hits, p_passed) = dynamic_world_outcome("predict");
    println!(
        "static band: least clearance {s_least:.3} m, {s_hits} collisions, passed {s_passed}; \
         predicting band: least clearance {p_least:.3} m, {p_hits} collisions, passed {p_passed}"
    );
    assert!(p_hits <= s_hits, "the predicting band collided more");
    assert!(
        s_least < p_least,
        "the paper's band kept {s_least:.3} m, the predicting band {p_least:.3} m"
    );
}

/// `stuck-u-trap` edited: `[planner]` gets `extra` and the run lasts `duration_s`.
fn u_trap_run(extra: &str, duration_s: f64) -> seaband_sim::metrics::RunMetrics {
    let path = seaband_tests::workspace().join("worlds/stuck-u-trap.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let duration = text
        .lines()
        .find(|l| l.starts_with("duration_s = "))
        .unwrap()
        .to_string();
    let edited = text
        .replacen("[planner]\n", &format!("[planner]\n{extra}\n"), 1)
        .replacen(&duration, &format!("duration_s = {duration_s}"), 1);
    let world =
        seaband_sim::scenario::parse_world(&edited, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    run(&built, &RunOptions::default()).unwrap().metrics
}

#[test]
fn the_cold_start_starts_the_u_trap_on_a_clear_band() {
    // Issue 13 §3, `[planner] cold_start = true`: the band starts along the global path out
    // of the trap, so it is never Blocked and nothing has to be reseeded; from the straight
    // line (the default) the band is Blocked at the start and the fallback reseeds it.
    // 30 s covers the start (the straight band is stuck within 3 s).
    let cold = u_trap_run("cold_start = true", 30.0);
    let p = &cold.planner;
    assert_eq!(p.blocked, 0, "{p:?}");
    assert_eq!(p.stuck + p.reseeds + p.held, 0, "{p:?}");
    let straight = u_trap_run("", 30.0);
    let p = &straight.planner;
    assert!(p.blocked > 0 && p.reseeds >= 1, "{p:?}");
    // With the fallback off the rule keeps the paper's straight start, cold start or not.
    let alone = u_trap_run("fallback = false\ncold_start = true", 30.0);
    assert!(alone.planner.blocked > 0, "{:?}", alone.planner);
    assert_eq!(alone.planner.ok, 0, "{:?}", alone.planner);
}

#[test]
fn each_net_pen_is_its_own_target() {
    // Issue 13 §5 worlds format: `[[net_pens]]` named `west_pen` and `east_pen` each get a
    // clearance of their own, and no pen is called `net`.
    let path = seaband_tests::workspace().join("worlds/stuck-two-net-pens.toml");
    let text =
        std::fs::read_to_string(&path)
            .unwrap()
            .replacen("duration_s = 600", "duration_s = 20", 1);
    let world = seaband_sim::scenario::parse_world(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    let names: Vec<&str> = built.net_pens.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["west_pen", "east_pen"]);
    let out = run(&built, &RunOptions::default()).unwrap();
    let m = &out.metrics;
    let west = m.clearance("west_pen").expect("a clearance to west_pen");
    let east = m.clearance("east_pen").expect("a clearance to east_pen");
    assert!(m.clearance("net").is_none());
    // At the start the vehicle is 25 m west of the corner, about 17 m from either net; the
    // pens are mirror images about y = 0, so the two clearances agree to the current's
    // (eastward) sweep of the nets.
    assert!(west.min_m > 5.0 && east.min_m > 5.0, "{west:?} {east:?}");
    assert!((west.min_m - east.min_m).abs() < 1.0, "{west:?} {east:?}");
}
