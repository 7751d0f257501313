//! Issue 12 §5: seeded random crossings, the paper's band (`obstacle_motion = "static"`)
//! against the velocity-aware band (`"predict"`), through the full simulator.
//!
//! The ≥ 200-scenario evidence is the sweep `sweeps/static-vs-predicted.toml` (400 runs,
//! about 5 min on two cores; command and results in docs/sweeps.md). To keep CI cheap this
//! test flies a seeded subset of the same kind of scenario: 32 crossings drawn here by our
//! own generator (SplitMix64, fixed seed) over the sweep's ranges, each in both modes,
//! 64 runs of about 1 s of CPU each, on two threads (33 s measured on two cores, 63 s loaded). The
//! full simulator is used rather than a planner-level loop: the clearance is the vehicle's,
//! in the closed loop. (The sweep's d_safe violations, 31 of 200, turned out to be the
//! band's: it came to rest inside d_safe of the ball's swept volume; see the `band` module
//! docs of seaband-planner and docs/sweeps.md.)
//!
//! Each scenario is `sweeps/worlds/random-crossing.toml` (the Argus Mini, simulation preset
//! of Sec. 5.1.1, U_max = 0.5 m/s, d_safe = 0.3 m, 60 m straight at 5 m depth) with the
//! 1.5 m ball's start drawn in x ∈ [15, 45) m, y ∈ [−20, −10) m, its end in x ∈ [15, 45),
//! y ∈ [10, 20) m (so it crosses the route, at 45–135° to it), its speed in [0.2, 0.5) m/s
//! (≤ U_max, the paper's bound of Sec. 3) and its start time in [0, 45) s.

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, run};

/// Scenarios per mode.
const SCENARIOS: usize = 32;
/// Seed of the scenario generator.
const SEED: u64 = 0x5ea_ba4d_0012;
/// d_safe at the vehicle centre from the ball's real surface: the planner's growth by
/// the Argus's corner radius (Eq. 4) plus the preset's d_safe = 0.3 m (Eq. 19).
const D_SAFE_FROM_SURFACE_M: f64 = 0.61 + 0.3;

/// SplitMix64 (Steele, Lea and Flood 2014): a small seeded generator of uniform draws.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One crossing: ball start, end, speed, start time.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    from: [f64; 2],
    to: [f64; 2],
    speed_m_s: f64,
    start_s: f64,
}

fn crossings() -> Vec<Crossing> {
    let mut rng = SplitMix(SEED);
    (0..SCENARIOS)
        .map(|_| Crossing {
            from: [rng.uniform(15.0, 45.0), rng.uniform(-20.0, -10.0)],
            to: [rng.uniform(15.0, 45.0), rng.uniform(10.0, 20.0)],
            speed_m_s: rng.uniform(0.2, 0.5),
            start_s: rng.uniform(0.0, 45.0),
        })
        .collect()
}

/// Outcome of one run: least clearance to the ball (m), contacts.
fn fly(c: &Crossing, motion: &str) -> (f64, usize) {
    let path = seaband_tests::workspace().join("sweeps/worlds/random-crossing.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let old_position = "position = [30.0, -15.0, 5.0]\n";
    let old_motion = "motion = { kind = \"path\", points = [[30.0, 15.0, 5.0]], speed_m_s = 0.35, start_s = 30.0 }\n";
    assert!(
        text.contains(old_position) && text.contains(old_motion) && text.contains("[planner]\n")
    );
    let text = text
        .replacen(
            old_position,
            &format!("position = [{}, {}, 5.0]\n", c.from[0], c.from[1]),
            1,
        )
        .replacen(
            old_motion,
            &format!(
                "motion = {{ kind = \"path\", points = [[{}, {}, 5.0]], speed_m_s = {}, start_s = {} }}\n",
                c.to[0], c.to[1], c.speed_m_s, c.start_s
            ),
            1,
        )
        .replacen(
            "[planner]\n",
            &format!("[planner]\nobstacle_motion = \"{motion}\"\n"),
            1,
        );
    let world = seaband_sim::scenario::parse_world(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let built = build(&world).unwrap();
    let m = run(&built, &RunOptions::default()).unwrap().metrics;
    let least = m.clearance("ball").expect("clearance to the ball").min_m;
    (least, m.collisions.len())
}

#[test]
fn the_velocity_aware_band_never_collides_on_random_crossings() {
    let all = crossings();
    // Every drawn ball crosses the route segment (x from 0 to 60 m at y = 0).
    for c in &all {
        let s = -c.from[1] / (c.to[1] - c.from[1]);
        let x = c.from[0] + s * (c.to[0] - c.from[0]);
        assert!((0.0..=60.0).contains(&x), "{c:?} crosses at x = {x}");
        assert!(c.speed_m_s <= 0.5);
    }
    let jobs: Vec<(usize, &str)> = (0..all.len())
        .flat_map(|i| [(i, "static"), (i, "predict")])
        .collect();
    let results: Vec<(usize, &str, f64, usize)> = std::thread::scope(|scope| {
        let halves: Vec<_> = jobs
            .chunks(jobs.len().div_ceil(2))
            .map(|chunk| {
                let all = &all;
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(i, m)| {
                            let (c, hits) = fly(&all[i], m);
                            (i, m, c, hits)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let rates = |mode: &str| {
        let runs: Vec<_> = results.iter().filter(|r| r.1 == mode).collect();
        let collided = runs.iter().filter(|r| r.3 > 0).count();
        let violated = runs.iter().filter(|r| r.2 < D_SAFE_FROM_SURFACE_M).count();
        (runs.len(), collided, violated)
    };
    let (n_s, col_s, vio_s) = rates("static");
    let (n_p, col_p, vio_p) = rates("predict");
    println!(
        "static: {col_s}/{n_s} collided, d_safe broken in {vio_s}/{n_s}; \
         predict: {col_p}/{n_p} collided, d_safe broken in {vio_p}/{n_p}"
    );
    for r in results
        .iter()
        .filter(|r| r.1 == "predict" && r.2 < D_SAFE_FROM_SURFACE_M)
    {
        println!("  predict broke d_safe: {:?}, {:.3} m", all[r.0], r.2);
    }
    assert_eq!(col_p, 0, "the velocity-aware band collided");
    assert!(
        col_s > 0,
        "the paper's band no longer collides: update docs/sweeps.md"
    );
    assert!(
        vio_p < vio_s,
        "predict broke d_safe {vio_p} times, static {vio_s}"
    );
    // Issue 12's acceptance: d_safe broken in ≤ 2 % of the scenarios (the sweep of 200:
    // 0 of 200 since bubbles near a moving solid keep more of their repulsion; 31 of 200
    // before, docs/sweeps.md).
    assert!(
        vio_p as f64 <= 0.02 * n_p as f64,
        "the velocity-aware band broke d_safe in {vio_p} of {n_p} crossings (≤ 2 % asked)"
    );
}
