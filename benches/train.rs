//! Training benchmarks: one training-scenario run (a fitness evaluation), one GA generation
//! of Approach 4 on the 100 scenarios of N = 16, and ANFIS inference per decision.
//! Run with `cargo bench --bench train`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use navrec::control::{Approach, Controller, ManualFlc, Observation};
use navrec::math::Vec2;
use navrec::train::fitness::{Evaluator, TrainingSet};
use navrec::train::ga::Genome;
use navrec::train::{anfis_genome, flc_genome};

fn observation(d: f64, a: f64) -> Observation {
    Observation {
        distance_m: d,
        angle_deg: a,
        robot: Vec2::new(5.0, 5.0),
        goal: Vec2::new(19.0, 19.0),
        obstacle: Vec2::new(6.0, 6.0),
        obstacle_radius: 0.4,
        robot_radius: 0.05,
    }
}

fn bench(c: &mut Criterion) {
    let set = TrainingSet::new(
        Approach::GaFlc,
        16,
        100,
        navrec::params::ModelParams::default(),
        navrec::train::FitnessKind::Eq20,
    )
    .expect("training set");
    let manual = Controller::Flc(Box::new(ManualFlc::manual()));
    let mut i = 0usize;
    c.bench_function("simulate one N=16 training run (manual FLC)", |b| {
        b.iter(|| {
            i = (i + 1) % 100;
            black_box(set.run(i, &manual))
        })
    });

    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let net = anfis_genome::controller(&Genome::random(anfis_genome::ANFIS_BITS, &mut rng));
    let inputs: Vec<Observation> = (0..1024)
        .map(|_| observation(rng.random_range(0.0..3.2), rng.random_range(-60.0..60.0)))
        .collect();
    let mut k = 0usize;
    c.bench_function("ANFIS inference per decision (outputs only)", |b| {
        b.iter(|| {
            k = (k + 1) % inputs.len();
            black_box(net.outputs(&inputs[k], 0.05))
        })
    });
    c.bench_function("ANFIS inference per decision (with recorded trace)", |b| {
        b.iter(|| {
            k = (k + 1) % inputs.len();
            black_box(net.plan(&inputs[k], 0.05))
        })
    });

    let mut group = c.benchmark_group("ga");
    group.sample_size(10);
    group.bench_function(
        "evaluate 60 fresh ga-flc strings on 100 N=16 scenarios",
        |b| {
            b.iter(|| {
                let mut ev = Evaluator::new(&set);
                let pop: Vec<Controller> = (0..60)
                    .map(|_| {
                        flc_genome::controller(
                            &Genome::random(flc_genome::FLC_BITS, &mut rng),
                            navrec::control::FlcShape::default(),
                        )
                    })
                    .collect();
                black_box(ev.evaluate(&pop))
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
