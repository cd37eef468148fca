//! The controller's step, the EA's births on the synthetic task (no simulator), and births on
//! the box-pushing task with the paper's settings: what the network and the EA cost, to set
//! beside the simulator's own cost (`benches/sim.rs`).

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use islands::evolve::synthetic::Synthetic;
use islands::evolve::{Chromosome, EaParams, Population};
use islands::khepera::{World, WorldParams};
use islands::network::{MirroredController, SENSOR_MAX, Topology};
use islands::seed::Seed;
use islands::task::BoxPushing;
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

/// Births on the paper's task with the paper's settings: a population of 90 on all nine
/// starting positions, from a random start (so early births, the cheapest: few newborns
/// exceed the re-trial threshold yet).
fn box_pushing_births(c: &mut Criterion) {
    let params = EaParams::default();
    let task = BoxPushing::new(World::new(&WorldParams::default()).unwrap());
    let positions: Vec<usize> = (0..9).collect();
    let mut group = c.benchmark_group("box pushing");
    group.sample_size(10);
    group.throughput(Throughput::Elements(50));
    group.bench_function("50 births, population 90, 9 positions", |b| {
        b.iter_batched(
            || {
                let t = Topology::default();
                Population::random(&task, &params, t, &positions, 90, 0, Seed::new(3)).unwrap()
            },
            |mut p| {
                p.run(50, f64::INFINITY, |_| {});
                p.episodes()
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group!(benches, controller, births, box_pushing_births);
criterion_main!(benches);
