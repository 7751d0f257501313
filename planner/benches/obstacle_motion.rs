//! Criterion benchmark of one band update with moving obstacles, the paper's band
//! (`ObstacleMotion::Static`) against the velocity-aware one (`ObstacleMotion::Predict`), on
//! the same world (issue 12: the predicting update may cost at most twice the static one).
//!
//! The world: the simulation preset (Sec. 5.1.1) on a 45 m straight band, the vehicle held at
//! its start, and six obstacles (four balls, a capsule and a box, 1–1.5 m) sweeping back and
//! forth across the band at up to 0.4 m/s (`c(t) = c₀ + A sin(ωt) ŷ`). Each iteration advances
//! the world by 0.1 s (a 10 Hz loop), moves the obstacles in the set (with their velocities)
//! and updates the band; both modes see the same sequence of obstacle states.
//!
//! * `obstacle_motion/static`, `obstacle_motion/predict`.
//!
//! Run: `cargo bench -p seaband-planner --bench obstacle_motion`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use seaband_planner::guidance::GuidanceParams;
use seaband_planner::{
    Band, BandParams, Obstacle, ObstacleId, ObstacleMotion, ObstacleSet, Prediction, Seafloor, Vec3,
};

const START: [f64; 3] = [0.0, 0.0, 5.0];
const GOAL: [f64; 3] = [45.0, 0.0, 5.0];

/// (base centre, sweep amplitude along y \[m\], angular rate \[rad/s\]).
const SWEEPS: [([f64; 3], f64, f64); 6] = [
    ([10.0, 0.5, 5.0], 6.0, 0.06),
    ([16.0, -0.5, 5.5], 5.0, 0.08),
    ([22.0, 0.0, 4.5], 8.0, 0.05),
    ([28.0, 1.0, 5.0], 6.0, 0.065),
    ([34.0, -1.0, 5.0], 5.0, 0.07),
    ([40.0, 0.0, 5.0], 7.0, 0.045),
];

fn v(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn world() -> (ObstacleSet, Vec<ObstacleId>) {
    let mut set = ObstacleSet::new();
    let mut ids = Vec::new();
    for (k, (c, _, _)) in SWEEPS.iter().enumerate() {
        let c = v(*c);
        let o = match k {
            4 => Obstacle::capsule(
                c - Vec3::new(0.0, 0.0, 1.0),
                c + Vec3::new(0.0, 0.0, 1.0),
                0.8,
            ),
            5 => Obstacle::cuboid(c, Vec3::new(1.0, 1.2, 1.0), 0.3),
            _ => Obstacle::ball(c, 1.5),
        };
        ids.push(set.insert(o));
    }
    (set, ids)
}

fn advance(set: &mut ObstacleSet, ids: &[ObstacleId], t: f64) {
    for (id, (c, a, w)) in ids.iter().zip(SWEEPS.iter()) {
        let y = Vec3::y();
        let pos = v(*c) + y * (a * (w * t).sin());
        let vel = y * (a * w * (w * t).cos());
        set.set_translation_yaw(*id, pos, 0.0, vel).unwrap();
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("obstacle_motion");
    let g = GuidanceParams::simulation();
    for (name, motion) in [
        ("static", ObstacleMotion::Static),
        (
            "predict",
            ObstacleMotion::Predict(Prediction::from_guidance(&g)),
        ),
    ] {
        let params = BandParams {
            obstacle_motion: motion,
            ..BandParams::simulation()
        };
        let (mut set, ids) = world();
        let mut band = Band::new(params, v(START), &[v(GOAL)]).unwrap();
        let mut t = 0.0;
        // Warm up over 30 s of the world.
        for _ in 0..300 {
            t += 0.1;
            advance(&mut set, &ids, t);
            band.update(v(START), &set, &Seafloor::None);
        }
        let r = band.update(v(START), &set, &Seafloor::None);
        eprintln!(
            "obstacle_motion/{name}: {} bubbles, {} iterations, status {:?}, min clearance {:.2} m",
            r.bubbles, r.iterations, r.status, r.min_clearance
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                t += 0.1;
                advance(&mut set, &ids, t);
                black_box(band.update(black_box(v(START)), &set, &Seafloor::None))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
