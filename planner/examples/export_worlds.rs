//! Writes the 15-sphere benchmark worlds of `benches/worlds` as JSON (one array) for
//! `scripts/ompl_compare.py`, and with `--ours <d_safe>` also this crate's cold-start path of
//! each world (the default fallback parameters, first level at `d_safe`).
//!
//! `cargo run --release -p seaband-planner --example export_worlds -- 20 [--ours 1.5] > worlds.json`

#[path = "../benches/worlds/mod.rs"]
mod worlds;

use seaband_planner::global::{FallbackParams, GlobalSearch, SearchStatus};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let count: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let ours: Option<f64> = args
        .iter()
        .position(|a| a == "--ours")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok());
    let mut out = Vec::new();
    for seed in 0..count {
        let w = worlds::sphere_world(seed);
        let mut json = w.to_json();
        if let Some(d_safe) = ours {
            let (set, floor) = (w.obstacles(), w.seafloor());
            let mut s = GlobalSearch::new(&FallbackParams::default(), d_safe, w.start, w.goal);
            let status = s.step(u32::MAX, &set, &floor);
            if let SearchStatus::Found { clearance_m, .. } = status {
                let pts: Vec<String> = s
                    .path()
                    .iter()
                    .map(|p| format!("[{}, {}, {}]", p.x, p.y, p.z))
                    .collect();
                json.pop();
                json.push_str(&format!(
                    ", \"ours\": {{\"clearance_m\": {clearance_m}, \"path\": [{}]}}}}",
                    pts.join(", ")
                ));
            }
        }
        out.push(json);
    }
    println!("[{}]", out.join(",\n"));
}
