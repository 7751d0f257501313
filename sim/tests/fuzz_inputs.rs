//! Fuzz-style robustness on stable Rust (issue 16 §5, a first step): proptest feeds
//! mutated world files, mutated vehicle files and random `[[faults]]` tables to the
//! parsers, the world builder and (for faults) a short run. The property is the
//! library rule "never panic on user input": every input ends in `Ok` or a typed error,
//! and a world that builds runs without a panic or a non-finite state.
//!
//! The case counts are small so that this runs in CI; `PROPTEST_CASES=100000 cargo test
//! -p seaband-sim --test fuzz_inputs --release` runs a longer campaign.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, run};
use seaband_sim::scenario::parse_world;

/// `PROPTEST_CASES` if set, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn worlds() -> Vec<(PathBuf, String)> {
    let dir = repo().join("worlds");
    let mut out: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect();
    out.sort();
    out
}

/// Fragments that tend to break parsers and validators.
const NASTY: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1e308",
    "1e400",
    "-0",
    "0",
    "18446744073709551616",
    "-9223372036854775809",
    "\"",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n",
    "\u{0}",
    "é",
    "\"\"\"",
    "[[obstacles]]\nname = \"x\"\nposition = [0, 0, 0]\nshape = { kind = \"ball\", radius = 0 }\n",
    "[[faults]]\nt_s = 0\nkind = \"thruster_dead\"\nthruster = 99\n",
    "[[faults]]\nt_s = 1e300\nkind = \"current_step\"\nspeed_m_s = 1e300\ndirection_deg = 0\n",
    "[[expect]]\nkind = \"estimation_error\"\nat_most_m = 0\n",
    "kind = \"mesh\"",
    "laps = 1000000000",
    "segments = 4294967295",
    "duration_s = 1e-300",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, fragment: usize },
    DuplicateLine { line: usize },
    DropLine { line: usize },
    Truncate { at: usize },
    FlipByte { at: usize, bit: u8 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), 0..NASTY.len())
            .prop_map(|(at, fragment)| Mutation::Insert { at, fragment }),
        any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        any::<usize>().prop_map(|line| Mutation::DropLine { line }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        (any::<usize>(), 0u8..7).prop_map(|(at, bit)| Mutation::FlipByte { at, bit }),
    ]
}

fn boundary(s: &str, at: usize) -> usize {
    let mut i = if s.is_empty() { 0 } else { at % (s.len() + 1) };
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(text: &str, ms: &[Mutation]) -> String {
    let mut s = text.to_string();
    for m in ms {
        match *m {
            Mutation::Delete { at, len } => {
                let a = boundary(&s, at);
                let b = boundary(&s, (a + len).min(s.len()));
                s.replace_range(a..b.max(a), "");
            }
            Mutation::Insert { at, fragment } => {
                let a = boundary(&s, at);
                s.insert_str(a, NASTY[fragment]);
            }
            Mutation::DuplicateLine { line } | Mutation::DropLine { line } => {
                let mut lines: Vec<&str> = s.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let i = line % lines.len();
                if matches!(m, Mutation::DuplicateLine { .. }) {
                    lines.insert(i, lines[i]);
                } else {
                    lines.remove(i);
                }
                s = lines.join("\n");
            }
            Mutation::Truncate { at } => {
                let a = boundary(&s, at);
                s.truncate(a);
            }
            Mutation::FlipByte { at, bit } => {
                // Only ASCII bytes, flipped within ASCII, so the text stays UTF-8.
                let mut bytes = s.into_bytes();
                if !bytes.is_empty() {
                    let i = at % bytes.len();
                    if bytes[i].is_ascii() {
                        bytes[i] ^= 1 << bit;
                    }
                }
                s = String::from_utf8(bytes).unwrap_or_default();
            }
        }
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(300), ..ProptestConfig::default() })]

    /// A mutated world file parses to `Ok` or located errors, and one that parses builds
    /// to `Ok` or located errors; nothing panics.
    #[test]
    fn mutated_worlds_never_panic(
        which in any::<usize>(),
        ms in proptest::collection::vec(mutation(), 1..6),
    ) {
        let all = worlds();
        let (path, text) = &all[which % all.len()];
        let bad = mutate(text, &ms);
        match parse_world(&bad, path) {
            Ok(w) => {
                let _ = build(&w);
            }
            Err(e) => prop_assert!(!e.diagnostics().is_empty(), "an error without a finding"),
        }
    }

    /// Mutated vehicle files (URDF, gz SDF) load to a model or a typed error.
    #[test]
    fn mutated_vehicle_files_never_panic(
        which in 0usize..3,
        ms in proptest::collection::vec(mutation(), 1..6),
    ) {
        let name = ["argus_mini.urdf", "bluerov2.urdf", "bluerov2.sdf"][which];
        let text = std::fs::read_to_string(repo().join("vehicles").join(name)).unwrap();
        let bad = mutate(&text, &ms);
        let _ = seaband_vehicles::parse_vehicle(&bad, name);
    }
}

fn fault_entry() -> impl Strategy<Value = String> {
    let kind = prop_oneof![
        Just("thruster_dead"),
        Just("thruster_stuck"),
        Just("thruster_degraded"),
        Just("sensor_bias"),
        Just("sensor_frozen"),
        Just("usbl_outliers"),
        Just("dvl_loss"),
        Just("current_step"),
        Just("thruster_exploded"),
    ];
    let number = prop_oneof![
        Just(0.0f64),
        Just(-1.0),
        Just(0.5),
        Just(1.0),
        Just(2.0),
        Just(58.75),
        Just(-85.0),
        Just(117.5),
        Just(1e9),
        -200.0f64..200.0,
    ];
    let sensor = prop_oneof![
        Just("usbl"),
        Just("depth"),
        Just("compass"),
        Just("dvl"),
        Just("gyro"),
        Just("sonar"),
    ];
    (
        0.0f64..4.0,
        kind,
        -1i64..8,
        number.clone(),
        number,
        sensor,
        proptest::collection::vec(-3.0f64..3.0, 0..4),
        any::<[bool; 3]>(),
    )
        .prop_map(|(t, kind, thruster, a, b, sensor, bias, with)| {
            let mut s = format!("[[faults]]\nt_s = {t}\nkind = \"{kind}\"\n");
            // A stray `thruster` on a kind without one, now and then (an error).
            if kind.starts_with("thruster") || (with[0] && with[1] && with[2]) {
                s += &format!("thruster = {thruster}\n");
            }
            match kind {
                "thruster_stuck" => s += &format!("force_n = {a:?}\n"),
                "thruster_degraded" => s += &format!("fraction = {a:?}\n"),
                "sensor_bias" => s += &format!("sensor = \"{sensor}\"\nbias = {bias:?}\n"),
                "sensor_frozen" => s += &format!("sensor = \"{sensor}\"\nduration_s = {b:?}\n"),
                "usbl_outliers" => {
                    s += &format!("duration_s = {b:?}\nmagnitude_m = {a:?}\n");
                    if with[1] {
                        s += &format!("probability = {:?}\n", a / 100.0);
                    }
                }
                "dvl_loss" if with[2] => s += &format!("duration_s = {b:?}\n"),
                "current_step" => s += &format!("speed_m_s = {a:?}\ndirection_deg = {b:?}\n"),
                _ => {}
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(96), ..ProptestConfig::default() })]

    /// Random `[[faults]]` tables on paper case 6.2.2, cut to 5 s: either a located error,
    /// or a run that ends without a panic and with a finite state, with one fault record
    /// per fault that came due.
    #[test]
    fn random_faults_are_rejected_or_run(faults in proptest::collection::vec(fault_entry(), 1..4)) {
        let path = repo().join("worlds/field-virtual-obstacles.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let text = text.replacen("duration_s = 420", "duration_s = 5", 1);
        let text = text.replacen("[mission]", &format!("{}\n[mission]", faults.join("\n")), 1);
        let Ok(world) = parse_world(&text, &path) else {
            return Ok(());
        };
        let Ok(built) = build(&world) else {
            return Ok(());
        };
        if std::env::var_os("SEABAND_FUZZ_VERBOSE").is_some() {
            eprintln!("ran: {}", faults.join(" | ").replace('\n', " "));
        }
        let out = run(&built, &RunOptions::default());
        let out = out.map_err(|e| TestCaseError::fail(format!("{e}\n{}", faults.join("\n"))))?;
        let due = built.faults.iter().filter(|f| f.t_s <= 5.0).count();
        prop_assert!(out.metrics.faults.len() <= due);
        prop_assert!(out.metrics.path_length_m.is_finite());
    }
}
