//! The controller's step and the EA's births on the synthetic task (no simulator): what the
//! network and the EA cost per episode, to set beside the simulator's own cost.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use islands::evolve::synthetic::Synthetic;
use islands::evolve::{Chromosome, EaParams, Population};
use islands::network::{MirroredController, SENSOR_MAX, Topology};
use islands::seed::Seed;
use rand::RngExt;
use std::hint::black_box;

fn controller(c: &mut Criterion) {
    let params = EaParams::default();
    let mut rng = Seed::new(1).rng();
    let chromosome = Chromosome::random(Topology::default(), &params, 0, &mut rng).unwrap();
    let mut controller = MirroredController::new(chromosome.genome());
    let sensors: Vec<[u16; 8]> = (0..100)
        .map(|_| std::array::from_fn(|_| rng.random_range(0..=SENSOR_MAX)))
        .collect();
    let mut group = c.benchmark_group("controller");
    group.throughput(Throughput::Elements(sensors.len() as u64));
    group.bench_function("an episode of 100 mirrored steps", |b| {
        b.iter(|| {
            controller.reset();
            for s in &sensors {
                black_box(controller.step(black_box(s)));
            }
        })
    });
    group.finish();
}

fn births(c: &mut Criterion) {
    let params = EaParams::default();
    let mut group = c.benchmark_group("synthetic task");
    group.sample_size(10);
    group.throughput(Throughput::Elements(100));
    group.bench_function("100 births, population 90, 4 instances", |b| {
        b.iter_batched(
            || {
                let t = Topology::default();
                Population::random(&Synthetic, &params, t, &[0, 1, 2, 3], 90, 0, Seed::new(2))
                    .unwrap()
            },
            |mut p| {
                p.run(100, f64::INFINITY, |_| {});
                p.episodes()
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group!(benches, controller, births);
criterion_main!(benches);
