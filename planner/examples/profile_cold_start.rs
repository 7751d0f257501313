//! Runs the cold start on the benchmark worlds in a loop, for a profiler:
//! `perf record target/release/examples/profile_cold_start [reps] [all|search|band]`.

#[path = "../benches/worlds/mod.rs"]
mod worlds;

use seaband_planner::global::{FallbackParams, GlobalSearch, cold_start};
use seaband_planner::{Band, BandParams};

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    let mode = std::env::args().nth(2).unwrap_or_else(|| "all".into());
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let fb = FallbackParams {
        resolution_m: env("SB_RES", 2.0),
        fine_resolution_m: env("SB_RES", 2.0) * 0.25,
        heuristic_weight: env("SB_W", 1.1),
        tighten_sweeps: env("SB_SWEEPS", 2.0) as u32,
        tighten_rounds: env("SB_ROUNDS", 2.0) as u32,
        ..FallbackParams::default()
    };
    let bp = BandParams::field();
    let ws: Vec<_> = (0..20).map(worlds::sphere_world).collect();
    let geo: Vec<_> = ws.iter().map(|w| (w.obstacles(), w.seafloor())).collect();
    let paths: Vec<Vec<_>> = ws
        .iter()
        .zip(&geo)
        .map(|(w, (set, floor))| {
            let mut s = GlobalSearch::new(&fb, bp.d_safe, w.start, w.goal);
            s.step(u32::MAX, set, floor);
            let p = s.path();
            p[1..p.len() - 1].to_vec()
        })
        .collect();
    let (mut len, mut work, mut exp, mut seg, mut pts) = (0.0, 0, 0, 0, 0);
    let reference: Vec<f64> = std::env::var("SB_REF")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or_default();
    let mut ratios = Vec::new();
    for (i, (w, (set, floor))) in ws.iter().zip(&geo).enumerate() {
        let mut s = GlobalSearch::new(&fb, bp.d_safe, w.start, w.goal);
        s.step(u32::MAX, set, floor);
        let l = s
            .path()
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum::<f64>();
        if let Some(r) = reference.get(i) {
            ratios.push(l / r);
        }
        len += l;
        if std::env::var("SB_PRINT").is_ok() {
            eprint!("{l:.2} ");
        }
        work += s.work();
        let st = s.stats();
        exp += st.expansions;
        seg += st.segment_queries;
        pts += st.point_queries;
    }
    if !ratios.is_empty() {
        let max = ratios.iter().cloned().fold(0.0, f64::max);
        let over = ratios.iter().filter(|r| **r > 1.03).count();
        eprintln!(
            "ratio mean {:.4} max {max:.4} over 1.03: {over}",
            ratios.iter().sum::<f64>() / ratios.len() as f64
        );
    }
    eprintln!(
        "mean length {:.3}, work {}, expansions {}, points {}, segments {}",
        len / 20.0,
        work / 20,
        exp / 20,
        pts / 20,
        seg / 20
    );
    let mut total = 0.0;
    for _ in 0..reps {
        for ((w, (set, floor)), via) in ws.iter().zip(&geo).zip(&paths) {
            total += match mode.as_str() {
                "search" => {
                    let mut s = GlobalSearch::new(&fb, bp.d_safe, w.start, w.goal);
                    s.step(u32::MAX, set, floor);
                    s.path().len() as f64
                }
                "band" => Band::from_paths(
                    bp.clone(),
                    w.start,
                    &[w.goal],
                    std::slice::from_ref(via),
                    set,
                    floor,
                )
                .unwrap()
                .0
                .length(),
                _ => cold_start(bp.clone(), &fb, w.start, &[w.goal], set, floor)
                    .unwrap()
                    .band
                    .length(),
            };
        }
    }
    println!("{total}");
}
