//! Prints one benchmark world's global path with the clearance of every vertex and segment.
//! `cargo run --release -p seaband-planner --example debug_path -- <seed> [res] [w] [sweeps]`

#[path = "../benches/worlds/mod.rs"]
mod worlds;

use seaband_planner::global::clearance::polyline_clearance;
use seaband_planner::global::{FallbackParams, GlobalSearch};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let res: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let w: f64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.1);
    let sweeps: u32 = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(2);
    let fb = FallbackParams {
        resolution_m: res,
        fine_resolution_m: res / 4.0,
        heuristic_weight: w,
        tighten_sweeps: sweeps,
        ..FallbackParams::default()
    };
    let wd = worlds::sphere_world(seed);
    let (set, floor) = (wd.obstacles(), wd.seafloor());
    let mut s = GlobalSearch::new(&fb, 1.5, wd.start, wd.goal);
    let st = s.step(u32::MAX, &set, &floor);
    println!("{st:?} {:?}", s.stats());
    let p = s.path();
    for (i, v) in p.iter().enumerate() {
        let c = polyline_clearance(&set, &floor, &[*v], 20.0);
        let sc = p
            .get(i + 1)
            .map(|n| polyline_clearance(&set, &floor, &[*v, *n], 20.0));
        println!(
            "{i:2} {:7.3} {:7.3} {:7.3}  vertex {c:6.3}  next segment {sc:?}",
            v.x, v.y, v.z
        );
    }
}
