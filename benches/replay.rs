//! Replay throughput: recorded messages per second into an .rrd, for one 16-obstacle run
//! (read the MCAP, convert, write and close the .rrd) and for many recordings of several
//! scenarios (3 built-in approaches x 8 scenarios through `replay::replay_files`); and the
//! time to refuse a truncated recording.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use navrec::control::Approach;
use navrec::params::ModelParams;
use navrec::record::{McapSink, Recording};
use navrec::replay::{self, Target};
use navrec::world::Scenario;

fn record(path: &Path, approach: Approach, n: usize, seed: u64) {
    let model = ModelParams::default();
    let scenario = Scenario::generate(n, seed, &model).expect("scenario");
    let mut setup = navrec::sim::RunSetup::builtin(approach, scenario, Default::default(), model)
        .expect("setup");
    setup.cpu_timing = false;
    let mut sink = McapSink::create(path).expect("sink");
    navrec::sim::run(&setup, None, &mut sink, navrec::sim::RunMode::Recorded).expect("run");
    sink.finish().expect("finish");
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let mcap = dir.path().join("flc-n16.mcap");
    record(&mcap, Approach::Flc, 16, 1_000_001);
    let rec = Recording::read(&mcap).expect("read");
    let messages = rec.frames.len() as u64;
    let out = dir.path().join("out.rrd");
    let mut g = c.benchmark_group("replay");
    g.sample_size(20);
    g.throughput(Throughput::Elements(messages));
    g.bench_function("flc_n16_read_and_save_rrd", |b| {
        b.iter(|| {
            let r = Recording::read(&mcap).expect("read");
            black_box(replay::replay(&[r], &Target::Save(out.clone())).expect("replay"))
        })
    });
    g.bench_function("flc_n16_to_memory", |b| {
        b.iter(|| {
            let (stream, storage) = rerun::RecordingStreamBuilder::new("bench")
                .memory()
                .expect("memory");
            let s = replay::log_recordings(&stream, std::slice::from_ref(&rec)).expect("log");
            stream.flush_blocking().expect("flush");
            black_box((s, storage.take().len()))
        })
    });
    // Many files, several scenarios: the case `navrec replay` of an experiment meets.
    let mut files = Vec::new();
    // The approaches that need no knowledge base file.
    for approach in [Approach::Default, Approach::Flc, Approach::PotentialField] {
        for seed in 1_000_000..1_000_008 {
            let p = dir.path().join(format!("{approach}-n16-s{seed}.mcap"));
            record(&p, approach, 16, seed);
            files.push(p);
        }
    }
    let messages: u64 = files
        .iter()
        .map(|f| Recording::read(f).expect("read").frames.len() as u64)
        .sum();
    g.throughput(Throughput::Elements(messages));
    g.bench_function("24_files_replay_files_to_rrd", |b| {
        b.iter(|| black_box(replay::replay_files(&files, &out).expect("replay")))
    });
    // How fast bad input is refused (was a wall-clock assertion in tests/replay.rs).
    let bytes = std::fs::read(&mcap).expect("read");
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    g.throughput(Throughput::Elements(1));
    g.bench_function("refuse_truncated_recording", |b| {
        b.iter(|| black_box(Recording::read(&cut).is_err()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
