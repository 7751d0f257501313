//! Criterion benchmark of the warm-started mesh distance (issue 13 §4): 40 bubbles near a net
//! pen of 1 104 triangles (48 × 11 wall quads and a 48-triangle cone, like
//! `sim-net-pen-docking`'s), each moving 2.5 cm per update (0.25 m/s at 10 Hz).
//!
//! * `net_pen/cold`: `Obstacle::query` for the 40 bubbles (what the band does today).
//! * `net_pen/warm`: `MeshDistanceCache::project` for the same points (identical answers).
//!
//! Run: `cargo bench -p seaband-planner --bench distance_cache`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use seaband_planner::distance_cache::MeshDistanceCache;
use seaband_planner::{Obstacle, ObstacleSet, Vec3};

fn pen(segments: u32, rows: u32) -> Obstacle {
    let (r, wall, tip) = (10.0, 12.0, 16.0);
    let mut v = Vec::new();
    for k in 0..=rows {
        let z = wall * k as f64 / rows as f64;
        for s in 0..segments {
            let a = std::f64::consts::TAU * s as f64 / segments as f64;
            v.push(Vec3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let tip_i = v.len() as u32;
    v.push(Vec3::new(0.0, 0.0, tip));
    let at = |k: u32, s: u32| k * segments + (s % segments);
    let mut idx = Vec::new();
    for k in 0..rows {
        for s in 0..segments {
            idx.push([at(k, s), at(k + 1, s), at(k, s + 1)]);
            idx.push([at(k, s + 1), at(k + 1, s), at(k + 1, s + 1)]);
        }
    }
    for s in 0..segments {
        idx.push([at(rows, s), tip_i, at(rows, s + 1)]);
    }
    Obstacle::net(v, idx).unwrap()
}

/// Bubble `slot` at update `k`: along a line past the pen at 2 – 6 m from the net.
fn bubble(slot: usize, k: usize) -> Vec3 {
    let s = slot as f64 * 1.5 + k as f64 * 0.025;
    Vec3::new(
        -30.0 + s % 60.0,
        13.0 + 3.0 * (0.1 * s).sin(),
        5.0 + 0.05 * slot as f64,
    )
}

fn bench(c: &mut Criterion) {
    let mut set = ObstacleSet::new();
    let id = set.insert(pen(48, 11));
    let o = set.get(id).unwrap().clone();
    let mut group = c.benchmark_group("net_pen");
    let mut k = 0;
    group.bench_function("cold", |b| {
        b.iter(|| {
            k += 1;
            for slot in 0..40 {
                black_box(o.query(&bubble(slot, k)));
            }
        })
    });
    let mut cache = MeshDistanceCache::new();
    let mut k = 0;
    group.bench_function("warm", |b| {
        b.iter(|| {
            k += 1;
            for slot in 0..40 {
                black_box(cache.project(slot, id, &o, &bubble(slot, k)));
            }
        })
    });
    group.finish();
    eprintln!(
        "net_pen/warm: {} warm, {} cold queries",
        cache.warm, cache.cold
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
