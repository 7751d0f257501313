//! Whole-run benchmarks: a paper world simulated headless, end to end (physics, sensors,
//! EKF, band, guidance, control), without recording. `cargo bench -p seaband-sim --bench
//! worlds`; the real-time factor is simulated seconds over the measured time.

use criterion::{Criterion, criterion_group, criterion_main};
use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, run};
use seaband_sim::scenario::load_world;

fn world_run(c: &mut Criterion, name: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../worlds")
        .join(format!("{name}.toml"));
    let world = load_world(&path).expect("world loads");
    let built = build(&world).expect("world builds");
    let probe = run(&built, &RunOptions::default()).expect("world runs");
    let simulated = probe.metrics.duration_s;
    let mut group = c.benchmark_group("world");
    group.sample_size(10);
    group.bench_function(format!("{name} ({simulated:.0} s simulated)"), |b| {
        b.iter(|| run(&built, &RunOptions::default()).expect("world runs"))
    });
    group.finish();
}

fn worlds(c: &mut Criterion) {
    world_run(c, "field-virtual-obstacles");
    world_run(c, "sim-net-pen-docking");
}

criterion_group!(benches, worlds);
criterion_main!(benches);
