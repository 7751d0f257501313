//! Cold start on the 15-sphere worlds of `benches/worlds`, one line per world (a quick look;
//! the speed figures come from `cargo bench -p seaband-planner --bench cold_start`).
//!
//! `cargo run --release -p seaband-planner --example cold_start_worlds -- [count] [field|simulation] [first-level clearance]`

#[path = "../benches/worlds/mod.rs"]
mod worlds;

use std::time::Instant;

use seaband_planner::global::{FallbackParams, GlobalSearch, clearance::polyline_clearance};
use seaband_planner::{Band, BandParams, BandStatus, DegradedReason};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let count: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let band_params = match args.get(2).map(String::as_str) {
        Some("simulation") => BandParams::simulation(),
        _ => BandParams::field(),
    };
    let first: f64 = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(band_params.d_safe);
    let fb = FallbackParams::default();
    let reps = 20;
    for seed in 0..count {
        let w = worlds::sphere_world(seed);
        let (set, floor) = (w.obstacles(), w.seafloor());
        let t = Instant::now();
        let mut s = GlobalSearch::new(&fb, first, w.start, w.goal);
        for _ in 0..reps {
            s = GlobalSearch::new(&fb, first, w.start, w.goal);
            s.step(fb.cold_start_work, &set, &floor);
        }
        let search_us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
        let path = s.path().to_vec();
        let via = if path.len() > 2 {
            path[1..path.len() - 1].to_vec()
        } else {
            vec![]
        };
        let t = Instant::now();
        let mut built = None;
        for _ in 0..reps {
            built = Some(
                Band::from_paths(
                    band_params.clone(),
                    w.start,
                    &[w.goal],
                    std::slice::from_ref(&via),
                    &set,
                    &floor,
                )
                .unwrap(),
            );
        }
        let band_us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
        let (mut band, report) = built.unwrap();
        let valid = !matches!(
            report.status,
            BandStatus::Blocked(_) | BandStatus::Degraded(DegradedReason::Disconnected)
        );
        let pts: Vec<_> = band.bubbles().iter().map(|b| b.center).collect();
        let c = polyline_clearance(&set, &floor, &pts, 10.0);
        let len = band.length();
        let n = band.bubbles().len();
        let t = Instant::now();
        let r = band.update(w.start, &set, &floor);
        let up_us = t.elapsed().as_secs_f64() * 1e6;
        let mut settle = 0;
        for k in 0..300 {
            let r = band.update(w.start, &set, &floor);
            settle = k;
            if r.iterations <= 1 && r.status == BandStatus::Ok {
                break;
            }
        }
        println!(
            "seed {seed:3}: search {search_us:7.1} us band {band_us:6.1} us | {:?} {:?} | valid {valid} len {len:.3} clear {c:.3} bubbles {n} | 1st update {up_us:8.1} us it {} {:?} | settled after {settle}: len {:.3}",
            s.status(),
            s.stats(),
            r.iterations,
            r.status,
            band.length()
        );
    }
}
