//! Criterion benchmarks of the cold start (issue 13 §3) on the seeded 15-sphere worlds of
//! `benches/worlds` (40 m corridor, spheres of radius 0.5–2 m grown by a 1 m vehicle):
//!
//! * `cold_start/<preset>/w<seed>`: [`cold_start`] — the global search (straight line if it is
//!   clear, else lattice search and tightening) plus [`Band::from_paths`]: a band whose
//!   polyline is clear and connected, from nothing. Target ≤ 0.15 ms.
//! * `straight_first_update/<preset>`: the paper's start for comparison — [`Band::new`] and
//!   its first [`Band::update`], over all 20 worlds per iteration.
//! * `first_update_after_cold_start/<preset>`: the first update of the cold-started band (the
//!   paper's band taking over), over all 20 worlds per iteration.
//!
//! Before measuring, each world's outcome is printed (validity, length, clearance, work).
//! Lengths are compared with OMPL in `scripts/ompl_compare.py` (see BENCHMARKS.md).
//!
//! Run: `cargo bench -p seaband-planner --bench cold_start`.

#[path = "worlds/mod.rs"]
mod worlds;

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use seaband_planner::global::{FallbackParams, cold_start};
use seaband_planner::{Band, BandParams, BandStatus, DegradedReason};

const WORLDS: u64 = 20;

fn valid(s: BandStatus) -> bool {
    !matches!(
        s,
        BandStatus::Blocked(_) | BandStatus::Degraded(DegradedReason::Disconnected)
    )
}

fn bench_cold_start(c: &mut Criterion) {
    let fb = FallbackParams::default();
    for (name, params) in [
        ("field", BandParams::field()),
        ("simulation", BandParams::simulation()),
    ] {
        let ws: Vec<_> = (0..WORLDS).map(worlds::sphere_world).collect();
        let geo: Vec<_> = ws.iter().map(|w| (w.obstacles(), w.seafloor())).collect();
        let mut group = c.benchmark_group(format!("cold_start/{name}"));
        group
            .sample_size(30)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1));
        for (w, (set, floor)) in ws.iter().zip(&geo) {
            let cs = cold_start(params.clone(), &fb, w.start, &[w.goal], set, floor).unwrap();
            eprintln!(
                "cold_start/{name}/w{}: valid {} ({:?}), length {:.3} m, min clearance {:.3} m, {} bubbles, legs {:?}, work {}",
                w.seed,
                valid(cs.report.status),
                cs.report.status,
                cs.band.length(),
                cs.report.min_clearance,
                cs.band.bubbles().len(),
                cs.legs,
                cs.work
            );
            group.bench_function(format!("w{}", w.seed), |b| {
                b.iter(|| {
                    black_box(
                        cold_start(params.clone(), &fb, w.start, &[w.goal], set, floor).unwrap(),
                    )
                })
            });
        }
        group.finish();

        let mut group = c.benchmark_group(format!("straight_first_update/{name}"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(3));
        let mut valid_after = 0;
        for (w, (set, floor)) in ws.iter().zip(&geo) {
            let mut band = Band::new(params.clone(), w.start, &[w.goal]).unwrap();
            valid_after += usize::from(valid(band.update(w.start, set, floor).status));
        }
        eprintln!(
            "straight_first_update/{name}: valid after the first update in {valid_after} of {WORLDS} worlds"
        );
        group.bench_function("all_20_worlds", |b| {
            b.iter(|| {
                for (w, (set, floor)) in ws.iter().zip(&geo) {
                    let mut band = Band::new(params.clone(), w.start, &[w.goal]).unwrap();
                    black_box(band.update(w.start, set, floor));
                }
            })
        });
        group.finish();

        let mut group = c.benchmark_group(format!("first_update_after_cold_start/{name}"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(3));
        let started: Vec<Band> = ws
            .iter()
            .zip(&geo)
            .map(|(w, (set, floor))| {
                cold_start(params.clone(), &fb, w.start, &[w.goal], set, floor)
                    .unwrap()
                    .band
            })
            .collect();
        let mut valid_after = 0;
        for ((w, (set, floor)), band) in ws.iter().zip(&geo).zip(&started) {
            let mut band = band.clone();
            valid_after += usize::from(valid(band.update(w.start, set, floor).status));
        }
        eprintln!(
            "first_update_after_cold_start/{name}: valid after it in {valid_after} of {WORLDS} worlds"
        );
        group.bench_function("all_20_worlds", |b| {
            b.iter(|| {
                for ((w, (set, floor)), band) in ws.iter().zip(&geo).zip(&started) {
                    let mut band = band.clone();
                    black_box(band.update(w.start, set, floor));
                }
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench_cold_start);
criterion_main!(benches);
