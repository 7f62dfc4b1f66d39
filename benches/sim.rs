//! Issue 2 benchmarks: manual FLC inference per decision, one 16-obstacle run end to end
//! (trajectory + simulation + MCAP writing), and the same run with recording off.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use navrec::control::{Approach, ManualFlc};
use navrec::frame::NullSink;
use navrec::params::ModelParams;
use navrec::record::McapSink;
use navrec::world::{test_seed, Scenario};

fn bench(c: &mut Criterion) {
    let flc = ManualFlc::manual();
    c.bench_function("flc_inference", |b| {
        b.iter(|| black_box(flc.infer(black_box(0.73), black_box(-22.0))))
    });

    let model = ModelParams::default();
    let sc = Scenario::generate(16, test_seed(0), &model).expect("scenario");
    let mut setup = navrec::sim::RunSetup::builtin(Approach::Flc, sc, Default::default(), model)
        .expect("setup");
    setup.cpu_timing = false;
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("bench.mcap");
    c.bench_function("run_n16_recorded_to_mcap", |b| {
        b.iter(|| {
            let mut sink = McapSink::create(&path).expect("sink");
            let r = navrec::sim::run(&setup, None, &mut sink, navrec::sim::RunMode::Recorded)
                .expect("run");
            sink.finish().expect("finish");
            black_box(r.summary.travel_time_s)
        })
    });
    c.bench_function("run_n16_not_recorded", |b| {
        b.iter(|| {
            black_box(
                navrec::sim::run(
                    &setup,
                    None,
                    &mut NullSink,
                    navrec::sim::RunMode::Unrecorded,
                )
                .expect("run")
                .summary
                .travel_time_s,
            )
        })
    });
    let traj = setup.trajectory();
    c.bench_function("run_n16_not_recorded_shared_trajectory", |b| {
        b.iter(|| {
            black_box(
                navrec::sim::run(
                    &setup,
                    Some(&traj),
                    &mut NullSink,
                    navrec::sim::RunMode::Unrecorded,
                )
                .expect("run")
                .summary
                .travel_time_s,
            )
        })
    });
    c.bench_function("obstacle_trajectory_n16", |b| {
        b.iter(|| black_box(setup.trajectory().horizon()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
