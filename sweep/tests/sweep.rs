//! End-to-end behaviour of the sweep crate on a stand-in runner: splits, merges,
//! re-runs, errors, reports.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use seaband_sweep::{
    CaseMetrics, CaseRunner, Cell, HtmlOptions, Progress, Shard, ShardOptions, Spec, SweepError,
    merge_dir, run_shard, write_table,
};

/// A fresh directory under the system's temp dir.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seaband-sweep-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const WORLD: &str = r#"
[world]
duration_s = 100

[planner]
preset = "field"

[environment]
current = { speed_m_s = 0.1, direction_deg = 90 }

[[obstacles]]
name = "O1"
position = [8.0, 19.0, 2.0]
"#;

const SPEC: &str = r#"
[sweep]
name = "demo"
worlds = ["w.toml"]
seeds = 3

[set]
"world.duration_s" = 50

[[axis]]
name = "speed"
path = "environment.current.speed_m_s"
values = [0.0, 0.1, 0.2, 0.3]

[[axis]]
name = "k_ext"
path = "planner.k_ext"
values = [2, 4, 8]

[[axis]]
name = "depth"
path = "obstacles[name=O1].position[2]"
uniform = [1.0, 3.0]

[sweep.extra]
"#;

fn spec_in(dir: &Path, text: &str) -> Result<Spec, SweepError> {
    std::fs::write(dir.join("w.toml"), WORLD).unwrap();
    std::fs::write(dir.join("spec.toml"), text).unwrap();
    Spec::load(&dir.join("spec.toml"))
}

/// The spec of the tests: 4 speeds × 3 gains × 2 draws × 3 seeds = 72 cases.
fn spec(dir: &Path) -> Spec {
    let text = SPEC
        .replace("[sweep.extra]\n", "")
        .replace("seeds = 3", "seeds = 3\ndraws = 2");
    spec_in(dir, &text).unwrap()
}

/// A stand-in simulator: a deterministic function of the world and the seed, which
/// fails with an error for speed 0.3 and k_ext 8, and panics for speed 0.2, k_ext 8,
/// seed index 0's seed. Counts its runs.
struct Fake {
    runs: AtomicUsize,
    panic_seed: Option<u64>,
}

impl Fake {
    fn new() -> Self {
        Self {
            runs: AtomicUsize::new(0),
            panic_seed: None,
        }
    }
}

fn num(v: &toml::Value) -> f64 {
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap()
}

/// The world format of the stand-in: the keys a real world may have here.
fn known(world: &toml::Table) -> Result<(), String> {
    let allowed: &[(&str, &[&str])] = &[
        ("world", &["duration_s", "seed", "name"]),
        ("planner", &["preset", "k_ext", "d_safe"]),
        ("environment", &["current", "waves"]),
        ("obstacles", &[]),
    ];
    for (k, v) in world {
        let Some((_, fields)) = allowed.iter().find(|(n, _)| n == k) else {
            return Err(format!("unknown section `{k}`"));
        };
        if let Some(t) = v.as_table() {
            for f in t.keys() {
                if !fields.contains(&f.as_str()) {
                    return Err(format!("unknown field `{f}` in `{k}`"));
                }
            }
        }
    }
    if let Some(c) = world.get("environment").and_then(|e| e.get("current")) {
        for f in ["speed_m_s", "direction_deg"] {
            if c.get(f).is_none() {
                return Err(format!("missing field `{f}` in `environment.current`"));
            }
        }
    }
    Ok(())
}

impl CaseRunner for Fake {
    fn run(&self, w: &toml::Table, _source: &Path, seed: u64) -> Result<CaseMetrics, String> {
        self.runs.fetch_add(1, Ordering::SeqCst);
        known(w)?;
        assert_eq!(w["world"]["seed"].as_integer(), Some(seed as i64));
        assert_eq!(w["world"]["duration_s"].as_integer(), Some(50));
        let speed = num(&w["environment"]["current"]["speed_m_s"]);
        let k = num(&w["planner"]["k_ext"]);
        let depth = num(&w["obstacles"][0]["position"][2]);
        if Some(seed) == self.panic_seed {
            panic!("boom at seed {seed}");
        }
        if speed == 0.3 && k == 8.0 {
            return Err("the band could not start: k_ext too stiff for this current".into());
        }
        let noise = (seed % 1000) as f64 / 1000.0;
        let clearance = 1.5 - speed * 3.0 + 0.1 * k.ln() - 0.2 * noise + 0.05 * depth;
        Ok(CaseMetrics {
            passed: clearance > 0.8,
            mission_complete: true,
            time_to_goal_s: Some(300.0 + 100.0 * speed + noise * 10.0),
            min_clearance_m: Some(clearance),
            clearances: vec![("O1".into(), clearance)],
            collisions: u64::from(clearance < 0.3),
            waypoints_reached: 4,
            path_length_m: 30.0 + speed,
            simulated_s: 320.0,
            planner_blocked: 0,
            planner_degraded: (seed % 3),
            failed_expectations: if clearance > 0.8 {
                vec![]
            } else {
                vec![format!("clearance to `O1` ≥ 0.80 m (min {clearance:.3} m)")]
            },
            run_wall_s: 0.0,
        })
    }

    fn check(&self, w: &toml::Table, _source: &Path) -> Result<(), String> {
        known(w)
    }
}

fn options(dir: &Path, shard: Shard, jobs: usize) -> ShardOptions {
    ShardOptions {
        shard,
        out_dir: dir.to_path_buf(),
        jobs,
        progress: Progress::Off,
        force: false,
    }
}

#[test]
fn expansion_gives_stable_ids_and_seeds() {
    let d = tmp("ids");
    let s = spec(&d);
    assert_eq!(s.case_count(), 72);
    let c = s.case(0).unwrap();
    assert_eq!(c.id, "w/speed=0.0/k_ext=2/d0/s0");
    let c = s.case(71).unwrap();
    assert_eq!(c.id, "w/speed=0.3/k_ext=8/d1/s2");
    assert!(s.case(72).is_none());
    // Ids are unique, and so are seeds.
    let mut ids: Vec<String> = s.cases().map(|c| c.id).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 72);
    let mut seeds: Vec<u64> = s.cases().map(|c| c.seed).collect();
    seeds.sort();
    seeds.dedup();
    assert_eq!(seeds.len(), 72);
    // Random draws are shared across grid points (common draws) and within bounds.
    let d0: Vec<f64> = s
        .cases()
        .filter(|c| c.draw == Some(0))
        .map(|c| c.values[2].as_float().unwrap())
        .collect();
    assert!(d0.iter().all(|x| *x == d0[0] && (1.0..3.0).contains(x)));
    // Adding an axis value keeps the other cases' ids and seeds.
    let text = SPEC
        .replace("[sweep.extra]\n", "")
        .replace("seeds = 3", "seeds = 3\ndraws = 2")
        .replace("[0.0, 0.1, 0.2, 0.3]", "[0.0, 0.05, 0.1, 0.2, 0.3]");
    let d2 = tmp("ids2");
    let s2 = spec_in(&d2, &text).unwrap();
    // The spec hash changed, so seeds changed too (another sweep), but ids are by value.
    assert_ne!(s2.hash(), s.hash());
    assert!(s2.case_by_id("w/speed=0.3/k_ext=8/d1/s2").is_some());
    // The case world carries the overrides and the seed.
    let c = s.case_by_id("w/speed=0.2/k_ext=4/d1/s1").unwrap();
    let w = s.case_world(&c).unwrap();
    assert_eq!(
        w["environment"]["current"]["speed_m_s"].as_float(),
        Some(0.2)
    );
    assert_eq!(w["planner"]["k_ext"].as_integer(), Some(4));
    assert_eq!(w["world"]["seed"].as_integer(), Some(c.seed as i64));
    assert_eq!(w["world"]["duration_s"].as_integer(), Some(50));
}

#[test]
fn the_spec_hash_covers_the_worlds_but_not_the_description() {
    let d = tmp("hash");
    let a = spec(&d);
    let text = SPEC
        .replace("[sweep.extra]\n", "")
        .replace("seeds = 3", "seeds = 3\ndraws = 2")
        .replace(
            "name = \"demo\"",
            "name = \"demo\"\ndescription = \"words\"",
        );
    std::fs::write(d.join("spec.toml"), &text).unwrap();
    let b = Spec::load(&d.join("spec.toml")).unwrap();
    assert_eq!(a.hash(), b.hash());
    std::fs::write(
        d.join("w.toml"),
        WORLD.replace("duration_s = 100", "duration_s = 101"),
    )
    .unwrap();
    let c = Spec::load(&d.join("spec.toml")).unwrap();
    assert_ne!(a.hash(), c.hash());
    assert_ne!(a.case(0).unwrap().seed, c.case(0).unwrap().seed);
}

#[test]
fn spec_errors_are_located() {
    let d = tmp("errors");
    // An unknown field.
    let e = spec_in(&d, SPEC).unwrap_err().to_string();
    assert!(e.contains("spec.toml:25:"), "{e}");
    assert!(e.contains("extra"), "{e}");
    // A random axis without draws.
    let e = spec_in(&d, &SPEC.replace("[sweep.extra]\n", ""))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`sweep.draws`") && e.contains("need `draws`"),
        "{e}"
    );
    // The seed is the sweep's.
    let text = SPEC
        .replace("[sweep.extra]\n", "")
        .replace("planner.k_ext", "world.seed");
    let e = spec_in(&d, &text.replace("seeds = 3", "seeds = 3\ndraws = 1"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("spec.toml:18:") && e.contains("sets `world.seed` itself"),
        "{e}"
    );
    // A malformed path, a duplicated value, an unknown metric, a missing world.
    let text = SPEC
        .replace("[sweep.extra]\n", "")
        .replace(
            "seeds = 3",
            "seeds = 0\ndraws = 1\nmetrics = [\"passed\", \"clearance\"]",
        )
        .replace("obstacles[name=O1]", "obstacles[name=O1")
        .replace("[2, 4, 8]", "[2, 4, 4]")
        .replace("\"w.toml\"", "\"w.toml\", \"nope.toml\"");
    let e = spec_in(&d, &text).unwrap_err().to_string();
    for want in [
        "`sweep.seeds`: must be between 1",
        "unknown metric `clearance`",
        "a `[` without its `]`",
        "the value 4 is listed twice",
        "cannot read world",
        "5 errors in sweep spec",
    ] {
        assert!(e.contains(want), "missing {want:?} in:\n{e}");
    }
}

#[test]
fn preflight_refuses_paths_the_world_does_not_have() {
    let d = tmp("preflight");
    let base = SPEC
        .replace("[sweep.extra]\n", "")
        .replace("seeds = 3", "seeds = 3\ndraws = 2");
    let fake = Fake::new();
    assert!(spec_in(&d, &base).unwrap().preflight(&fake).is_ok());
    // A typo: created, and the world format refuses it.
    let s = spec_in(&d, &base.replace("planner.k_ext", "planner.k_exy")).unwrap();
    let e = s.preflight(&fake).unwrap_err().to_string();
    assert!(
        e.contains("spec.toml:18:") && e.contains("has no `planner.k_exy`"),
        "{e}"
    );
    assert!(e.contains("unknown field `k_exy` in `planner`"), "{e}");
    // An obstacle that is not there, with the names that are.
    let s = spec_in(&d, &base.replace("name=O1", "name=O7")).unwrap();
    let e = s.preflight(&fake).unwrap_err().to_string();
    assert!(
        e.contains("no element of `obstacles` has name = \"O7\"; there are: O1"),
        "{e}"
    );
    // A field of a table the world does not have, half written.
    let s = spec_in(
        &d,
        &base.replace("environment.current.speed_m_s", "environment.waves.hs_m"),
    )
    .unwrap();
    assert!(
        s.preflight(&fake).is_ok(),
        "waves is a known section of the stand-in"
    );
    let text = base.replace(
        "\"world.duration_s\" = 50",
        "\"world.duration_s\" = 50\n\"environment.current\" = { speed_m_s = 0.1 }",
    );
    let s = spec_in(
        &d,
        &text.replace("environment.current.speed_m_s", "environment.waves.hs_m"),
    )
    .unwrap();
    let e = s.preflight(&fake).unwrap_err().to_string();
    assert!(e.contains("missing field `direction_deg`"), "{e}");
}

#[test]
fn shards_merged_equal_the_whole_sweep_byte_for_byte() {
    let d = tmp("split");
    let s = spec(&d);
    let fake = Fake::new();
    let whole = d.join("whole");
    let split = d.join("split");
    run_shard(&s, &fake, &options(&whole, Shard::WHOLE, 3)).unwrap();
    for (k, jobs) in [(1, 1), (0, 2)] {
        run_shard(&s, &fake, &options(&split, Shard::new(k, 2).unwrap(), jobs)).unwrap();
    }
    let a = merge_dir(&whole).unwrap();
    let b = merge_dir(&split).unwrap();
    assert!(a.missing.is_empty() && b.missing.is_empty());
    assert!(a.duplicates.is_empty() && b.duplicates.is_empty());
    assert_eq!(a.table.rows.len(), 72);
    for ext in ["parquet", "csv"] {
        let (pa, pb) = (d.join(format!("a.{ext}")), d.join(format!("b.{ext}")));
        write_table(&a.table, &pa).unwrap();
        write_table(&b.table, &pb).unwrap();
        let (ba, bb) = (std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
        assert!(!ba.is_empty());
        assert_eq!(ba, bb, "{ext} differs between 0/1 and 0/2 + 1/2");
        // And reading the table back gives the same rows.
        assert_eq!(seaband_sweep::read_table(&pa).unwrap().rows, a.table.rows);
    }
    // Errors are recorded, with their message, and the others ran.
    let status = a.table.column("status").unwrap();
    let errors = status
        .iter()
        .filter(|c| c.as_str() == Some("error"))
        .count();
    assert_eq!(errors, 6, "speed 0.3 × k_ext 8 × 2 draws × 3 seeds");
    let err = a.table.column("error").unwrap();
    assert!(
        err.iter()
            .any(|c| c.as_str().is_some_and(|s| s.contains("too stiff")))
    );
}

#[test]
fn reruns_are_idempotent_and_resume_from_the_journal() {
    let d = tmp("rerun");
    let s = spec(&d);
    let out = d.join("out");
    let shard = Shard::new(1, 3).unwrap();
    let fake = Fake::new();
    let first = run_shard(&s, &fake, &options(&out, shard, 2)).unwrap();
    assert_eq!((first.cases, first.ran), (24, 24));
    let file = first.file.clone();
    let bytes = std::fs::read(&file).unwrap();
    // Again: nothing runs, nothing changes.
    let again = run_shard(&s, &fake, &options(&out, shard, 2)).unwrap();
    assert!(again.already_complete);
    assert_eq!(fake.runs.load(Ordering::SeqCst), 24);
    assert_eq!(std::fs::read(&file).unwrap(), bytes);
    // Forced: runs all again, same bytes.
    let mut o = options(&out, shard, 1);
    o.force = true;
    run_shard(&s, &fake, &o).unwrap();
    assert_eq!(std::fs::read(&file).unwrap(), bytes);
    // Interrupted: the file was never written, the journal holds 10 rows and a torn line.
    std::fs::remove_file(&file).unwrap();
    let text = String::from_utf8(bytes.clone()).unwrap();
    let journal = seaband_sweep::store::Journal::path_in(&out, shard);
    let mut j = format!(
        "{{\"format\":\"seaband-sweep-journal/1\",\"shard\":\"1/3\",\"spec_hash\":\"{}\"}}\n",
        s.hash().hex()
    );
    for line in text.lines().skip(1).take(10) {
        j.push_str(line.trim_end_matches(','));
        j.push('\n');
    }
    j.push_str("[13,\"w/sp");
    std::fs::write(&journal, j).unwrap();
    let fake2 = Fake::new();
    let resumed = run_shard(&s, &fake2, &options(&out, shard, 2)).unwrap();
    assert_eq!((resumed.resumed, resumed.ran), (10, 14));
    assert_eq!(fake2.runs.load(Ordering::SeqCst), 14);
    assert_eq!(std::fs::read(&file).unwrap(), bytes);
    assert!(!journal.exists());
}

#[test]
fn a_panicking_case_is_recorded_and_the_sweep_goes_on() {
    let d = tmp("panic");
    let s = spec(&d);
    let victim = s.case(5).unwrap();
    let fake = Fake {
        runs: AtomicUsize::new(0),
        panic_seed: Some(victim.seed),
    };
    let out = d.join("out");
    let sum = run_shard(&s, &fake, &options(&out, Shard::WHOLE, 2)).unwrap();
    assert_eq!(sum.cases, 72);
    assert_eq!(sum.errors, 7);
    let m = merge_dir(&out).unwrap();
    let row = &m.table.rows[5];
    let e = m.table.meta.column("error").unwrap();
    assert!(
        row[e].as_str().unwrap().contains("panicked: boom"),
        "{:?}",
        row[e]
    );
}

#[test]
fn merge_refuses_other_specs_and_reports_gaps_and_duplicates() {
    let d = tmp("merge");
    let s = spec(&d);
    let fake = Fake::new();
    let out = d.join("out");
    run_shard(&s, &fake, &options(&out, Shard::new(0, 2).unwrap(), 2)).unwrap();
    // Half the sweep: the other half is missing.
    let m = merge_dir(&out).unwrap();
    assert_eq!(m.missing.len(), 36);
    assert_eq!(m.missing[0], 1);
    // Shards of another split in the same directory: duplicates, identical.
    run_shard(&s, &fake, &options(&out, Shard::new(0, 3).unwrap(), 2)).unwrap();
    let m = merge_dir(&out).unwrap();
    assert_eq!(m.duplicates.len(), 12, "cases 0, 6, 12, …: in 0/2 and 0/3");
    assert_eq!(m.duplicates[0].0, 0);
    // A shard of another spec: refused, at the run and at the merge.
    let other = tmp("merge-other");
    std::fs::write(other.join("w.toml"), WORLD).unwrap();
    std::fs::write(
        other.join("spec.toml"),
        SPEC.replace("[sweep.extra]\n", "")
            .replace("seeds = 3", "seeds = 4\ndraws = 2"),
    )
    .unwrap();
    let s2 = Spec::load(&other.join("spec.toml")).unwrap();
    let e = run_shard(&s2, &fake, &options(&out, Shard::new(1, 2).unwrap(), 2)).unwrap_err();
    assert!(matches!(e, SweepError::ForeignShard { .. }), "{e}");
    let mut o = options(&out, Shard::new(1, 2).unwrap(), 2);
    o.force = true;
    run_shard(&s2, &fake, &o).unwrap();
    let e = merge_dir(&out).unwrap_err();
    assert!(matches!(e, SweepError::MixedSpecs { .. }), "{e}");
    assert!(e.to_string().contains("more than one sweep spec"), "{e}");
    // A shard file whose rows were altered: a conflict, not a silent pick.
    let out3 = d.join("out3");
    run_shard(&s, &fake, &options(&out3, Shard::new(0, 2).unwrap(), 2)).unwrap();
    run_shard(&s, &fake, &options(&out3, Shard::new(0, 4).unwrap(), 2)).unwrap();
    let f = out3.join(Shard::new(0, 4).unwrap().file_name());
    let text = std::fs::read_to_string(&f).unwrap();
    // Flip case 0's `passed` cell (the first boolean of its row).
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[1] = if lines[1].contains("true") {
        lines[1].replacen("true", "false", 1)
    } else {
        lines[1].replacen("false", "true", 1)
    };
    std::fs::write(&f, lines.join("\n")).unwrap();
    let e = merge_dir(&out3).unwrap_err();
    assert!(
        matches!(e, SweepError::ConflictingCase { case: 0, .. }),
        "{e}"
    );
}

#[test]
fn the_report_has_every_plot_and_replay_lines() {
    let d = tmp("report");
    let s = spec(&d);
    let out = d.join("out");
    run_shard(&s, &Fake::new(), &options(&out, Shard::WHOLE, 2)).unwrap();
    let m = merge_dir(&out).unwrap();
    let page = d.join("report.html");
    let svgs = d.join("svg");
    let r = seaband_sweep::write_report(
        &m.table,
        &page,
        &HtmlOptions {
            spec: Some("sweeps/demo.toml".into()),
            worst: Some(5),
            svg_dir: Some(svgs.clone()),
        },
    )
    .unwrap();
    // 3 axes, 1 heatmap, 2 distributions.
    assert_eq!(r.plots.len(), 6);
    let html = std::fs::read_to_string(&page).unwrap();
    assert_eq!(html.matches("<svg").count(), 6);
    assert!(html.contains("data-plots-expected=\"6\""));
    assert!(!html.contains("src=\"http"), "self-contained");
    assert!(html.contains("success rate over speed × k_ext"));
    // Errors come first among the worst cases, each with its replay line.
    let first = html.find("<table class=\"worst\">").unwrap();
    let worst = &html[first..];
    assert_eq!(
        worst
            .matches("seaband sweep replay sweeps/demo.toml")
            .count(),
        5
    );
    assert!(worst.contains("error: the band could not start"));
    assert!(worst.contains(&format!("--hash {}", &s.hash().hex()[..12])));
    assert!(svgs.join("heatmap.svg").exists());
    // The numbers: speed 0.3 × k_ext 8 are errors; count their cell in the Markdown.
    assert!(r.markdown.contains("| k_ext \\ speed |"), "{}", r.markdown);
    assert!(r.markdown.contains("0 % (0/6)"), "{}", r.markdown);
    // A row that failed carries its failed expectation.
    let i = m.table.meta.column("failed_expectations").unwrap();
    assert!(
        m.table
            .rows
            .iter()
            .any(|r| matches!(&r[i], Cell::Text(t) if t.contains("clearance")))
    );
}
