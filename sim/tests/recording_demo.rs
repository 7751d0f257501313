//! A demo recording of the Sec. 6.2.2 geometry for looking at the viewer layout
//! before the GNC loop exists: a kinematic vehicle flies a hand-made path that
//! dives below O1 and rises above O2 (Eqs. 35–36), with a band of bubbles ahead
//! of it whose forces follow Eqs. (10), (13) and (15) with Table 2's gains.
//!
//! It is not a simulation and proves nothing about the planner; it only feeds the
//! recorder realistic shapes. Run it with
//! `cargo test -p seaband-sim --test recording_demo -- --ignored`; it writes
//! `target/recording-demo/field-virtual-obstacles-demo.rrd` (or `$SEABAND_DEMO_RRD`).
#![cfg(feature = "rerun")]

use seaband_sim::recording::{RerunSink, RerunTarget};
use seaband_sim::telemetry::{
    BubbleForces, Estimate, Event, EventLevel, Pose, Scene, SceneObstacle, ShapeGeometry, Snapshot,
    TelemetrySink, Tracking,
};

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn norm(a: V) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

const OBSTACLES: [(V, f64); 2] = [([8.0, 19.0, 2.0], 1.0), ([3.0, 15.0, 4.0], 1.0)];
const D_SAFE: f64 = 1.5;
const R_MIN: f64 = 1.0;
const R_MAX: f64 = 3.0;

/// The hand-made path: start, w1, under O1, w2, w3, over O2, w4 (Eq. 35).
fn path() -> Vec<V> {
    vec![
        [4.0, 11.0, 1.0],
        [8.0, 15.0, 3.0],
        [8.0, 17.5, 4.4],
        [8.0, 19.0, 4.7],
        [8.0, 20.5, 4.4],
        [8.0, 22.0, 3.0],
        [2.0, 20.0, 3.0],
        [2.6, 17.0, 2.0],
        [3.0, 15.0, 1.4],
        [3.5, 13.5, 2.0],
        [4.0, 12.0, 3.0],
    ]
}

/// Point at arc length `s` (m) along the polyline, and the direction there.
fn along(path: &[V], mut s: f64) -> (V, V) {
    for w in path.windows(2) {
        let d = sub(w[1], w[0]);
        let l = norm(d);
        if s <= l || std::ptr::eq(w, path.windows(2).last().unwrap()) {
            let f = (s / l).clamp(0.0, 1.0);
            return (add(w[0], scale(d, f)), scale(d, 1.0 / l));
        }
        s -= l;
    }
    (path[path.len() - 1], [1.0, 0.0, 0.0])
}

fn length(path: &[V]) -> f64 {
    path.windows(2).map(|w| norm(sub(w[1], w[0]))).sum()
}

fn clearance(p: V, (c, r): (V, f64)) -> f64 {
    norm(sub(p, c)) - r
}

#[test]
#[ignore = "writes a demo recording; run on demand"]
fn writes_a_demo_recording() {
    let out = std::env::var("SEABAND_DEMO_RRD").unwrap_or_else(|_| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../target/recording-demo/field-virtual-obstacles-demo.rrd"
        )
        .to_owned()
    });
    let mut sink = RerunSink::new(
        RerunTarget::Save(out.clone()),
        "seaband",
        "field-virtual-obstacles (demo)",
    )
    .unwrap()
    .unwrap();
    let thrusters: Vec<String> = ["fl", "fr", "rl", "rr", "vl", "vr"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let waypoints = vec![
        [8.0, 15.0, 3.0],
        [8.0, 22.0, 3.0],
        [2.0, 20.0, 3.0],
        [4.0, 12.0, 3.0],
    ];
    sink.begin(&Scene {
        world_name: "field-virtual-obstacles".into(),
        vehicle_name: "argus-mini".into(),
        vehicle_size: [0.9, 0.65, 0.5],
        waypoints: waypoints.clone(),
        acceptance_radius: 1.0,
        obstacles: vec![
            SceneObstacle {
                name: "O1".into(),
                geometry: ShapeGeometry::Ball { radius: 1.0 },
                is_net: false,
            },
            SceneObstacle {
                name: "O2".into(),
                geometry: ShapeGeometry::Ball { radius: 1.0 },
                is_net: false,
            },
        ],
        seafloor: None,
        extent: [0.0, 10.0, 10.0, 25.0],
        d_safe: D_SAFE,
        thruster_names: thrusters.clone(),
        bubble_radius_range: [R_MIN, R_MAX],
    });

    let path = path();
    let total = length(&path);
    let speed = 0.2; // m/s, between U_min and U_max of Table 2.
    let dt = 0.1; // 10 Hz GNC, Sec. 6.1.
    let seconds: f64 = std::env::var("SEABAND_DEMO_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(total / speed);
    let steps = (seconds / dt) as usize;
    let mut next_wp = 0;
    let mut prev_heading = 0.0;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let s = (speed * t).min(total);
        let (p, dir) = along(&path, s);
        let heading = dir[1].atan2(dir[0]);
        // The band: bubbles every ~1 m ahead up to the end, radius from clearance.
        let mut bubbles = Vec::new();
        let mut sb = s;
        while sb < total + 1e-9 {
            let (c, _) = along(&path, sb);
            let free = OBSTACLES
                .iter()
                .map(|&o| clearance(c, o) - D_SAFE)
                .chain([c[2]])
                .fold(f64::INFINITY, f64::min);
            let r = free.clamp(R_MIN, R_MAX);
            bubbles.push((c, r));
            sb += r.min(1.5);
        }
        if bubbles.last().map(|b| b.0) != Some(path[path.len() - 1]) {
            bubbles.push((path[path.len() - 1], R_MIN));
        }
        // Forces: Eq. (10) internal, Eq. (13) obstacles, Eq. (15) surface (Table 2 gains).
        let (k_int, k_ext, k_surf) = (4.0, 4.0, 0.3);
        let forces: Vec<BubbleForces> = (0..bubbles.len())
            .map(|i| {
                let c = bubbles[i].0;
                let mut internal = [0.0; 3];
                for j in [i.wrapping_sub(1), i + 1] {
                    if let Some(&(n, _)) = bubbles.get(j) {
                        let d = sub(n, c);
                        let l = norm(d);
                        if l > 1e-9 {
                            internal = add(internal, scale(d, k_int * (l - R_MIN) / l));
                        }
                    }
                }
                let mut obstacle = [0.0; 3];
                for &(o, r) in &OBSTACLES {
                    let d = sub(c, o);
                    let l = norm(d);
                    let d_aff = l - R_MIN - r - D_SAFE;
                    obstacle = add(obstacle, scale(d, k_ext * (-d_aff).exp() / l.max(1e-9)));
                }
                let surface = [0.0, 0.0, k_surf * (-c[2]).exp()];
                BubbleForces {
                    internal,
                    obstacle,
                    surface,
                    ..BubbleForces::default()
                }
            })
            .collect();
        let n_bubbles = bubbles.len();
        let wobble = (t * 0.7).sin() * 0.02;
        let u_ref = if s < total { speed } else { 0.0 };
        let w_ref = dir[2] * speed;
        let clearances: Vec<f64> = OBSTACLES.iter().map(|&o| clearance(p, o)).collect();
        let ekf = [
            ("x", p[0], 0.3),
            ("y", p[1], 0.3),
            ("z", p[2], 0.1),
            ("psi", heading, 0.05),
            ("u", u_ref, 0.03),
            ("v", 0.0, 0.03),
            ("w", w_ref, 0.02),
            ("r", (heading - prev_heading) / dt, 0.02),
        ];
        prev_heading = heading;
        let thrust = |i: usize| {
            let f = 40.0 * (t * 0.3 + i as f64).sin() + if i >= 4 { 60.0 * dir[2] } else { 0.0 };
            (f.clamp(-117.5, 117.5), f.abs() >= 117.5)
        };
        sink.record(&Snapshot {
            time_s: t,
            vehicle: Some(Pose {
                position: p,
                rotation_xyzw: [0.0, 0.0, (heading / 2.0).sin(), (heading / 2.0).cos()],
            }),
            bubbles,
            bubble_forces: forces,
            obstacle_poses: OBSTACLES.iter().map(|&(c, _)| Pose::at(c)).collect(),
            net_vertices: Vec::new(),
            u: Tracking {
                reference: u_ref,
                response: u_ref + wobble,
            },
            v: Tracking {
                reference: 0.0,
                response: wobble / 2.0,
            },
            w: Tracking {
                reference: w_ref,
                response: w_ref - wobble,
            },
            psi: Tracking {
                reference: heading,
                response: heading + wobble,
            },
            clearances,
            seafloor_clearance: None,
            thrusters: (0..thrusters.len()).map(thrust).collect(),
            estimates: ekf
                .iter()
                .map(|&(name, truth, sigma)| {
                    (
                        name,
                        Estimate {
                            estimate: truth + sigma * (t * 1.3 + truth).sin() * 0.5,
                            truth,
                            sigma,
                        },
                    )
                })
                .collect(),
            planner_time_s: 0.0008 + 0.0002 * (t * 2.0).sin().abs(),
            bubble_count: n_bubbles,
        });
        if next_wp < waypoints.len() && norm(sub(p, waypoints[next_wp])) < 1.0 {
            sink.event(&Event {
                time_s: t,
                level: EventLevel::Info,
                kind: "waypoint",
                text: format!("reached w{}", next_wp + 1),
            });
            next_wp += 1;
        }
        if k % 40 == 0 {
            sink.event(&Event {
                time_s: t,
                level: EventLevel::Info,
                kind: "sensor",
                text: "usbl fix".into(),
            });
        }
    }
    sink.finish();
    println!("wrote {out}");
}
