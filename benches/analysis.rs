//! Analysis speed: diff of two 16-obstacle recordings (FLC, 14 steps, vs potential field, 19
//! steps with two stalls and a deadlock, on scenario N=16 seed 83) and explain of one (target: under 10 ms each), with and without reading the files.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use navrec::analysis::{diff, explain, DiffOptions};
use navrec::control::Approach;
use navrec::frame::FrameSink;
use navrec::params::ModelParams;
use navrec::record::{McapSink, Recording};

use navrec::sim;
use navrec::world::Scenario;

fn record(approach: Approach, seed: u64, path: &Path) {
    let model = ModelParams::default();
    let scenario = Scenario::generate(16, seed, &model).expect("scenario");
    let mut setup = navrec::sim::RunSetup::builtin(approach, scenario, Default::default(), model)
        .expect("setup");
    setup.cpu_timing = false;
    let mut frames = Vec::new();
    sim::run(&setup, None, &mut frames, sim::RunMode::Recorded).expect("run");
    let mut sink = McapSink::create(path).expect("sink");
    for f in frames {
        sink.emit(f).expect("emit");
    }
    sink.finish().expect("finish");
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("navrec-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let (pa, pb) = (dir.join("a.mcap"), dir.join("b.mcap"));
    record(Approach::Flc, 83, &pa);
    record(Approach::PotentialField, 83, &pb);
    let a = Recording::read(&pa).expect("read a");
    let b = Recording::read(&pb).expect("read b");
    eprintln!(
        "recordings: {} and {} decisions, {} and {} messages",
        a.decisions.len(),
        b.decisions.len(),
        a.frames.len(),
        b.frames.len()
    );
    let opts = DiffOptions::default();
    c.bench_function("diff_16_obstacles", |bch| {
        bch.iter(|| diff(&a, &b, &opts).expect("diff"))
    });
    c.bench_function("explain_16_obstacles", |bch| {
        bch.iter(|| explain(&b, None).expect("explain"))
    });
    c.bench_function("diff_16_obstacles_with_reading", |bch| {
        bch.iter(|| {
            let a = Recording::read(&pa).expect("read a");
            let b = Recording::read(&pb).expect("read b");
            diff(&a, &b, &opts).expect("diff")
        })
    });
    c.bench_function("explain_16_obstacles_with_reading", |bch| {
        bch.iter(|| explain(&Recording::read(&pb).expect("read"), None).expect("explain"))
    });
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
