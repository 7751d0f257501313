//! Records a short synthetic run of the paper's Sec. 6.2.2 geometry (waypoints of
//! Eq. (35), obstacles of Eq. (36)) to an `.rrd` file, reads it back with Rerun's
//! own decoder (`re_log_encoding`) and checks the entity layout, the band over
//! time and the plot series.
#![cfg(feature = "rerun")]

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;
use std::path::{Path, PathBuf};

use rerun::ComponentIdentifier;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_log_types::{LogMsg, StoreKind};
use rerun::log::Chunk;
use seaband_sim::recording::{RecordingOptions, RerunSink, RerunTarget, paths};
use seaband_sim::telemetry::{
    BubbleForces, Estimate, Event, EventLevel, Pose, Scene, SceneObstacle, SeafloorGeometry,
    ShapeGeometry, Snapshot, TelemetrySink, Tracking,
};

const STEPS: usize = 25;
const DT: f64 = 0.1;
const THRUSTERS: [&str; 6] = ["fl", "fr", "rl", "rr", "vl", "vr"];
const EKF_STATES: [&str; 8] = ["x", "y", "z", "psi", "u", "v", "w", "r"];

/// The Sec. 6.2.2 scene, plus a small net pen and a seafloor so every entity kind
/// is exercised.
fn scene() -> Scene {
    let net_vertices = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.5, 0.5, 1.0],
    ];
    let net_triangles = vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
    Scene {
        world_name: "field-virtual-obstacles".into(),
        vehicle_name: "argus-mini".into(),
        vehicle_size: [0.9, 0.65, 0.5],
        // Eq. (35).
        waypoints: vec![
            [8.0, 15.0, 3.0],
            [8.0, 22.0, 3.0],
            [2.0, 20.0, 3.0],
            [4.0, 12.0, 3.0],
        ],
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
            SceneObstacle {
                name: "rope".into(),
                geometry: ShapeGeometry::Capsule {
                    half_height: 2.0,
                    radius: 0.1,
                },
                is_net: false,
            },
            SceneObstacle {
                name: "net".into(),
                geometry: ShapeGeometry::Mesh {
                    vertices: net_vertices,
                    triangles: net_triangles,
                },
                is_net: true,
            },
        ],
        seafloor: Some(SeafloorGeometry::Flat { depth: 8.0 }),
        extent: [0.0, 10.0, 10.0, 25.0],
        d_safe: 1.5,
        thruster_names: THRUSTERS.iter().map(|s| s.to_string()).collect(),
        bubble_radius_range: [1.0, 3.0],
    }
}

/// Number of bubbles at step `k`: varies so that "present at several times" is
/// checked against the right count, not just "some".
fn bubble_count(k: usize) -> usize {
    3 + k % 4
}

fn saturated(k: usize, i: usize) -> bool {
    (k + i).is_multiple_of(5)
}

fn snapshot(k: usize) -> Snapshot {
    let t = k as f64 * DT;
    let x = 4.0 + 0.2 * k as f64;
    let n = bubble_count(k);
    let bubbles: Vec<([f64; 3], f64)> = (0..n)
        .map(|i| ([x + i as f64, 15.0, 3.0], 1.0 + 0.5 * i as f64))
        .collect();
    Snapshot {
        time_s: t,
        vehicle: Some(Pose::at([x, 15.0, 3.0])),
        bubble_forces: vec![
            BubbleForces {
                internal: [1.0, 0.0, 0.0],
                obstacle: [0.0, -1.0, 0.0],
                ..BubbleForces::default()
            };
            n
        ],
        bubbles,
        // O1 and the rope stay, O2 moves north, the net stays (its vertices come below).
        obstacle_poses: vec![
            Pose::at([8.0, 19.0, 2.0]),
            Pose::at([3.0 + 0.1 * k as f64, 15.0, 4.0]),
            Pose::at([5.0, 12.0, 2.0]),
            Pose::at([0.0, 0.0, 0.0]),
        ],
        // The net deforms from step 10 on.
        net_vertices: (k >= 10)
            .then(|| {
                (
                    "net".to_string(),
                    vec![
                        [0.0, 0.0, 0.0],
                        [1.0, 0.0, 0.0],
                        [1.0, 1.0, 0.0],
                        [0.0, 1.0, 0.0],
                        // Changes every second step: repeats are not logged again.
                        [0.5, 0.5, 1.0 + 0.01 * (k / 2) as f64],
                    ],
                )
            })
            .into_iter()
            .collect(),
        u: Tracking {
            reference: 0.25,
            response: 0.2,
        },
        v: Tracking::default(),
        w: Tracking {
            reference: 0.05,
            response: 0.04,
        },
        psi: Tracking {
            reference: 1.57,
            response: 1.5,
        },
        clearances: vec![3.0 - 0.05 * k as f64, 2.0, 4.0, 6.0],
        seafloor_clearance: Some(5.0),
        thrusters: (0..THRUSTERS.len())
            .map(|i| (10.0 * i as f64, saturated(k, i)))
            .collect(),
        estimates: EKF_STATES
            .iter()
            .map(|&s| {
                (
                    s,
                    Estimate {
                        estimate: 1.0,
                        truth: 1.1,
                        sigma: 0.25,
                    },
                )
            })
            .collect(),
        planner_time_s: 0.002,
        bubble_count: n,
    }
}

fn temp_rrd(name: &str) -> PathBuf {
    std::env::temp_dir()
        .join(format!("seaband-recording-test-{}", std::process::id()))
        .join(name)
}

/// Record the synthetic run to `path`.
fn record(path: &Path, options: RecordingOptions) {
    let mut sink = RerunSink::with_options(
        RerunTarget::Save(path.to_string_lossy().into_owned()),
        "seaband",
        "field-virtual-obstacles",
        options,
    )
    .expect("the sink opens")
    .expect("save= gives a sink");
    sink.begin(&scene());
    for k in 0..STEPS {
        sink.record(&snapshot(k));
        if k == 12 {
            sink.event(&Event {
                time_s: k as f64 * DT,
                level: EventLevel::Info,
                kind: "waypoint",
                text: "reached w1".into(),
            });
        }
    }
    sink.event(&Event {
        time_s: 2.4,
        level: EventLevel::Warn,
        kind: "sensor",
        text: "usbl dropout".into(),
    });
    sink.finish();
}

/// What the file holds, per entity of the data store.
#[derive(Default, Debug)]
struct Entity {
    static_components: BTreeSet<String>,
    /// (time in ns on `sim_time`, component, number of instances) per temporal row.
    rows: Vec<(i64, String, usize)>,
    /// Scalar values with their times (ns), for `Scalars:scalars`.
    scalars: Vec<(i64, f64)>,
    timelines: BTreeSet<String>,
}

struct Decoded {
    entities: BTreeMap<String, Entity>,
    has_blueprint: bool,
}

fn decode(path: &Path) -> Decoded {
    let file = std::fs::File::open(path).expect("the .rrd exists");
    let mut entities: BTreeMap<String, Entity> = BTreeMap::new();
    let mut has_blueprint = false;
    let scalars_id: ComponentIdentifier = rerun::Scalars::descriptor_scalars().component;
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        let msg = msg.expect("every message decodes");
        let (store_id, arrow) = match msg {
            LogMsg::ArrowMsg(store_id, arrow) => (store_id, arrow),
            LogMsg::SetStoreInfo(info) => {
                has_blueprint |= info.info.store_id.kind() == StoreKind::Blueprint;
                continue;
            }
            LogMsg::BlueprintActivationCommand(_) => continue,
        };
        if store_id.kind() != StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("every chunk decodes");
        let entity = entities.entry(chunk.entity_path().to_string()).or_default();
        let components: Vec<ComponentIdentifier> = chunk.components_identifiers().collect();
        if chunk.is_static() {
            for c in components {
                entity.static_components.insert(c.to_string());
            }
            continue;
        }
        entity
            .timelines
            .extend(chunk.timelines().keys().map(|t| t.to_string()));
        let times: Vec<i64> = chunk
            .timelines()
            .iter()
            .find(|(name, _)| name.as_str() == paths::TIMELINE)
            .map(|(_, col)| col.times_raw().to_vec())
            .unwrap_or_default();
        for c in components {
            let offsets: Vec<usize> = chunk.iter_component_offsets(c).map(|s| s.len).collect();
            // Rows where this component is null are skipped by the iterator; here
            // every logged component is present in its rows.
            for (row, len) in offsets.iter().enumerate() {
                entity
                    .rows
                    .push((times.get(row).copied().unwrap_or(-1), c.to_string(), *len));
            }
            if c == scalars_id {
                for (row, values) in chunk.iter_slices::<f64>(c).enumerate() {
                    for v in values {
                        entity.scalars.push((times[row], *v));
                    }
                }
            }
        }
    }
    for e in entities.values_mut() {
        e.rows.sort();
        e.scalars.sort_by_key(|s| s.0);
    }
    Decoded {
        entities,
        has_blueprint,
    }
}

fn ns(t: f64) -> i64 {
    (t * 1e9).round() as i64
}

fn rows_of<'a>(e: &'a Entity, component: &str) -> Vec<&'a (i64, String, usize)> {
    e.rows.iter().filter(|r| r.1 == component).collect()
}

#[test]
fn a_short_run_reads_back_with_the_documented_layout() {
    let path = temp_rrd("layout.rrd");
    record(&path, RecordingOptions::default());
    let d = decode(&path);
    let e = &d.entities;

    // Entity paths of items 2, 3 and 5 of the issue.
    let mut expected: Vec<String> = [
        "/world",
        "/world/vehicle",
        "/world/band/bubbles",
        "/world/band/path",
        "/world/waypoints",
        "/world/obstacles/O1",
        "/world/obstacles/O2",
        "/world/obstacles/rope",
        "/world/net_pen",
        "/world/sea_surface",
        "/world/seafloor",
        "/world/trajectory",
        "/plots/heading/reference",
        "/plots/heading/response",
        "/plots/clearance/O1",
        "/plots/clearance/O2",
        "/plots/clearance/rope",
        "/plots/clearance/net",
        "/plots/clearance/d_safe",
        "/plots/clearance/seafloor",
        "/plots/planner/update_time_ms",
        "/plots/planner/bubbles",
        "/events",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for kind in paths::FORCE_KINDS {
        expected.push(format!("/world/band/forces/{kind}"));
    }
    for axis in ["u", "v", "w"] {
        for f in ["reference", "response"] {
            expected.push(format!("/plots/velocity/{axis}/{f}"));
        }
    }
    for t in THRUSTERS {
        for f in ["force", "saturated"] {
            expected.push(format!("/plots/thrusters/{t}/{f}"));
        }
    }
    for s in EKF_STATES {
        for f in ["estimate", "truth", "plus_2sigma", "minus_2sigma"] {
            expected.push(format!("/plots/ekf/{s}/{f}"));
        }
    }
    let missing: Vec<&String> = expected.iter().filter(|p| !e.contains_key(*p)).collect();
    assert!(
        missing.is_empty(),
        "missing entities {missing:?}; have {:?}",
        e.keys()
    );
    assert!(d.has_blueprint, "the recording carries its blueprint");

    // The world's view coordinates are static.
    assert!(
        e["/world"]
            .static_components
            .iter()
            .any(|c| c.contains("ViewCoordinates")),
        "{:?}",
        e["/world"].static_components
    );

    // One timeline only: simulated seconds.
    for (path, entity) in e {
        for t in &entity.timelines {
            assert_eq!(t, paths::TIMELINE, "{path} has timeline {t}");
        }
    }

    // The band: bubbles at every step, with that step's count.
    let centres = rows_of(&e["/world/band/bubbles"], "Ellipsoids3D:centers");
    assert_eq!(centres.len(), STEPS);
    for (k, row) in centres.iter().enumerate() {
        assert_eq!(row.0, ns(k as f64 * DT));
        assert_eq!(row.2, bubble_count(k), "bubbles at step {k}");
    }
    let strips = rows_of(&e["/world/band/path"], "LineStrips3D:strips");
    assert_eq!(strips.len(), STEPS);
    let arrows = rows_of(&e["/world/band/forces/obstacle"], "Arrows3D:vectors");
    assert_eq!(arrows.len(), STEPS);
    assert_eq!(arrows[3].2, bubble_count(3));

    // The vehicle moves every step; the trajectory grows one segment per step.
    assert_eq!(
        rows_of(&e["/world/vehicle"], "Transform3D:translation").len(),
        STEPS
    );
    assert_eq!(
        rows_of(&e["/world/trajectory"], "LineStrips3D:strips").len(),
        STEPS - 1
    );

    // Transforms only when an obstacle moves: O1 once, O2 every step.
    assert_eq!(
        rows_of(&e["/world/obstacles/O1"], "Transform3D:translation").len(),
        1
    );
    assert_eq!(
        rows_of(&e["/world/obstacles/O2"], "Transform3D:translation").len(),
        STEPS
    );
    // The net: initial vertices at t = 0, then one set per change (k / 2 takes the
    // values 5..=12 over the deformed steps 10..25).
    let net_vertices = rows_of(&e["/world/net_pen"], "Mesh3D:vertex_positions");
    assert_eq!(net_vertices.len(), 1 + 8);
    assert!(net_vertices.iter().all(|r| r.2 == 5));

    // Plot series: one sample per step, at the step's time, with its value.
    for path in [
        "/plots/velocity/u/reference",
        "/plots/heading/response",
        "/plots/clearance/O1",
        "/plots/clearance/d_safe",
        "/plots/thrusters/rl/force",
        "/plots/thrusters/vr/saturated",
        "/plots/ekf/psi/plus_2sigma",
        "/plots/planner/bubbles",
    ] {
        let s = &e[path].scalars;
        assert_eq!(s.len(), STEPS, "{path}");
        for (k, (t, _)) in s.iter().enumerate() {
            assert_eq!(*t, ns(k as f64 * DT), "{path} sample {k}");
        }
    }
    let values = |p: &str| -> Vec<f64> { e[p].scalars.iter().map(|s| s.1).collect() };
    assert!(values("/plots/clearance/d_safe").iter().all(|&v| v == 1.5));
    assert_eq!(values("/plots/clearance/O1")[10], 3.0 - 0.05 * 10.0);
    assert!(
        values("/plots/velocity/u/reference")
            .iter()
            .all(|&v| v == 0.25)
    );
    assert!(
        values("/plots/planner/update_time_ms")
            .iter()
            .all(|&v| (v - 2.0).abs() < 1e-12)
    );
    let sat: Vec<f64> = (0..STEPS)
        .map(|k| if saturated(k, 5) { 1.0 } else { 0.0 })
        .collect();
    assert_eq!(values("/plots/thrusters/vr/saturated"), sat);
    // ±2σ around the estimate (σ = 0.25).
    assert!(
        values("/plots/ekf/x/plus_2sigma")
            .iter()
            .all(|&v| (v - 1.5).abs() < 1e-12)
    );
    assert!(
        values("/plots/ekf/x/minus_2sigma")
            .iter()
            .all(|&v| (v - 0.5).abs() < 1e-12)
    );
    let bubbles: Vec<f64> = (0..STEPS).map(|k| bubble_count(k) as f64).collect();
    assert_eq!(values("/plots/planner/bubbles"), bubbles);

    // Events: two text entries at their times.
    let texts = rows_of(&e["/events"], "TextLog:text");
    assert_eq!(texts.len(), 2);
    assert_eq!(texts[0].0, ns(1.2));
    assert_eq!(texts[1].0, ns(2.4));

    std::fs::remove_file(&path).ok();
}

#[test]
fn batching_does_not_change_what_is_recorded() {
    // Sending every step (batch 1) and in batches of 7 (not a divisor of 25)
    // gives the same rows: same entities, times, instance counts and values.
    let one = temp_rrd("batch1.rrd");
    let seven = temp_rrd("batch7.rrd");
    record(
        &one,
        RecordingOptions {
            batch_steps: Some(1),
            ..RecordingOptions::default()
        },
    );
    record(
        &seven,
        RecordingOptions {
            batch_steps: Some(7),
            ..RecordingOptions::default()
        },
    );
    let (a, b) = (decode(&one), decode(&seven));
    assert_eq!(
        a.entities.keys().collect::<Vec<_>>(),
        b.entities.keys().collect::<Vec<_>>()
    );
    for (path, entity) in &a.entities {
        assert_eq!(entity.scalars, b.entities[path].scalars, "{path}");
        assert_eq!(entity.rows, b.entities[path].rows, "{path}");
        assert_eq!(
            entity.static_components, b.entities[path].static_components,
            "{path}"
        );
    }
    std::fs::remove_file(&one).ok();
    std::fs::remove_file(&seven).ok();
}

#[test]
fn off_records_nothing_and_bad_ids_are_errors() {
    assert!(
        RerunSink::new(RerunTarget::Off, "seaband", "x")
            .expect("off is fine")
            .is_none()
    );
    let err = RerunSink::new(
        RerunTarget::Save(temp_rrd("never.rrd").to_string_lossy().into_owned()),
        "",
        "x",
    )
    .unwrap_err();
    assert!(err.to_string().contains("application id"), "{err}");
}

#[test]
fn connect_without_a_viewer_is_an_error_not_a_hang() {
    // A port nobody listens on: bind one, note it, free it.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let err = RerunSink::new(RerunTarget::Connect(Some(url.clone())), "seaband", "x").unwrap_err();
    assert!(
        matches!(&err, seaband_sim::recording::RecordingError::NoViewer { url: u, .. } if *u == url),
        "{err}"
    );
    // A URL that is not a viewer's is refused at once.
    let err = RerunSink::new(
        RerunTarget::Connect(Some("http://example.com".into())),
        "seaband",
        "x",
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("rerun+http://HOST:PORT/proxy"),
        "{err}"
    );
}
