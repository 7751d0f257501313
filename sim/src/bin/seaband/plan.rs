//! `seaband plan WORLD`: the band for a world's geometry at t = 0, as JSON — a planning
//! query without simulation.

use std::path::PathBuf;
use std::process::ExitCode;

use seaband_planner::{Band, BandStatus, Obstacle, ObstacleSet, Vec3};
use serde::Serialize;

/// Arguments of `seaband plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world file.
    world: PathBuf,
    /// Band updates to relax the band (each is bounded work, as in a GNC step).
    #[arg(long, default_value_t = 50)]
    updates: usize,
}

#[derive(Serialize)]
struct BubbleOut {
    center: [f64; 3],
    radius: f64,
    is_waypoint: bool,
}

#[derive(Serialize)]
struct PlanOut {
    world: String,
    start: [f64; 3],
    waypoints: Vec<[f64; 3]>,
    status: String,
    updates: usize,
    bubbles: Vec<BubbleOut>,
    length_m: f64,
    min_clearance_m: Option<f64>,
    first_update_us: f64,
    median_update_us: f64,
    total_us: f64,
}

pub fn main(args: Args) -> anyhow::Result<ExitCode> {
    let (world, built) = match seaband_sim::build::load(&args.world) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("{e}");
            return Ok(ExitCode::from(2));
        }
    };
    for w in world.warnings.iter().chain(&built.warnings) {
        eprint!("{w}");
    }
    let mut obstacles = ObstacleSet::new();
    for o in built.obstacles.iter().filter(|o| o.avoid) {
        obstacles.insert(o.planner_obstacle.clone());
    }
    for pen in &built.net_pens {
        let v: Vec<Vec3> = pen
            .rest_vertices()
            .iter()
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        obstacles.insert(Obstacle::net(v, pen.triangles().to_vec())?);
    }
    let start = Vec3::new(built.start[0], built.start[1], built.start[2]);
    let waypoints: Vec<Vec3> = built
        .mission
        .iter()
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let mut band = Band::new(built.band.clone(), start, &waypoints)?;
    let mut times = Vec::new();
    let mut report = None;
    for _ in 0..args.updates.max(1) {
        let t0 = std::time::Instant::now();
        report = Some(band.update(start, &obstacles, &built.seafloor));
        times.push(t0.elapsed().as_secs_f64() * 1e6);
    }
    let total: f64 = times.iter().sum();
    let first = times[0];
    times.sort_by(f64::total_cmp);
    let report = report.expect("at least one update");
    let out = PlanOut {
        world: built.name.clone(),
        start: built.start,
        waypoints: built.mission.clone(),
        status: match &report.status {
            BandStatus::Ok => "ok".into(),
            other => format!("{other:?}"),
        },
        updates: args.updates.max(1),
        bubbles: band
            .bubbles()
            .iter()
            .map(|b| BubbleOut {
                center: [b.center.x, b.center.y, b.center.z],
                radius: b.radius,
                is_waypoint: b.is_waypoint,
            })
            .collect(),
        length_m: band.length(),
        min_clearance_m: report
            .min_clearance
            .is_finite()
            .then_some(report.min_clearance),
        first_update_us: first,
        median_update_us: times[times.len() / 2],
        total_us: total,
    };
    crate::emit_stdout(&serde_json::to_string_pretty(&out)?);
    Ok(ExitCode::SUCCESS)
}
