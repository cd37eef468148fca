//! Simulator speed: robot-steps per second for whole trials, and the parts of a step.
//!
//! `cargo bench --bench sim`. Throughput is reported in robot-steps (elements) per second.
//! The evolved controller is `benches/fixtures/evolved.json`, a controller file.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use islands::controller::ControllerFile;
use islands::evolve::Task;
use islands::khepera::reference;
use islands::khepera::sensors::{Disc, read, read_scalar};
use islands::khepera::{
    Constant, Controller, Motors, Pose, SENSORS, STEPS, StartPosition, World, WorldParams, trial,
};
use islands::network::{Genome, LANES, MirroredController};
use islands::seed::Seed;
use islands::task::BoxPushing;
use std::hint::black_box;

/// The controller `islands evolve --positions 0-8 --seed 1` evolves at the paper's settings
/// (overall fitness 325.5): it runs along walls and pushes the box, as evolved ones do.
fn evolved() -> MirroredController {
    MirroredController::new(&evolved_genome())
}

fn evolved_genome() -> Genome {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/fixtures/evolved.json");
    ControllerFile::load(std::path::Path::new(path))
        .unwrap()
        .genome
}

/// A controller that reacts to its sensors like an early evolved one: it steers by the
/// difference between its left and right sensors and backs off from what is close ahead.
struct Reactive;

impl Controller for Reactive {
    fn reset(&mut self) {}
    fn act(&mut self, s: &[u16; SENSORS]) -> Motors {
        let left = i32::from(s[0]) + i32::from(s[1]) + i32::from(s[2]);
        let right = i32::from(s[3]) + i32::from(s[4]) + i32::from(s[5]);
        let turn = ((left - right) / 400).clamp(-6, 6);
        let ahead = i32::from(s[2].max(s[3]));
        let speed = if ahead > 900 { 4 } else { 10 };
        Motors::new(speed - turn.max(0), speed + turn.min(0))
    }
}

fn trials(c: &mut Criterion) {
    let world = World::new(&WorldParams::default()).unwrap();
    let positions: Vec<StartPosition> = StartPosition::all().collect();
    let mut group = c.benchmark_group("trial");
    group.throughput(Throughput::Elements((STEPS * positions.len()) as u64));
    let mut seed = 0u64;
    let mut bench = |name: &str, make: &dyn Fn() -> Box<dyn Controller>| {
        group.bench_function(name, |b| {
            let mut controller = make();
            b.iter(|| {
                seed += 1;
                for &p in &positions {
                    black_box(trial(&world, controller.as_mut(), p, Seed::new(seed)));
                }
            })
        });
    };
    // Straight ahead: pushes the box from 0, 4 and 8, drives into a wall from the others.
    bench("constant 10,10, all positions", &|| {
        Box::new(Constant(Motors::new(10, 10)))
    });
    // A gentle curve along the right wall.
    bench("constant 10,8, all positions", &|| {
        Box::new(Constant(Motors::new(10, 8)))
    });
    bench("reactive, all positions", &|| Box::new(Reactive));
    bench("evolved, all positions", &|| Box::new(evolved()));
    // The evolved controller's trials as evolution runs them (`Task::episodes`): LANES
    // trials of each position side by side, with one network stepping them all.
    let task = BoxPushing::new(world.clone());
    let genome = evolved_genome();
    group.throughput(Throughput::Elements(
        (STEPS * positions.len() * LANES) as u64,
    ));
    group.bench_function("evolved, all positions, 4 side by side", |b| {
        let mut fitness = vec![0.0; positions.len() * LANES];
        b.iter(|| {
            seed += 1;
            let root = Seed::new(seed);
            let jobs: Vec<(usize, Seed)> = positions
                .iter()
                .flat_map(|p| (0..LANES as u64).map(move |l| (p.index(), root.child(l))))
                .collect();
            task.episodes(&genome, &jobs, &mut fitness);
            black_box(&fitness);
        })
    });
    // The same trials by the plain rules (every ray cast, every pixel under the box tested,
    // every step recorded), the reference the fast path reproduces bit for bit.
    group.throughput(Throughput::Elements((STEPS * positions.len()) as u64));
    group.bench_function("evolved, all positions, reference rules", |b| {
        let mut controller = evolved();
        b.iter(|| {
            seed += 1;
            for &p in &positions {
                black_box(reference::trial(
                    &world,
                    &mut controller,
                    p,
                    Seed::new(seed),
                ));
            }
        })
    });
    group.finish();
}

fn parts(c: &mut Criterion) {
    let world = World::new(&WorldParams::default()).unwrap();
    let mut rng = Seed::new(1).rng();
    let open = Pose {
        x: 500.0,
        y: 500.0,
        alpha: 1.6,
    };
    let by_wall = Pose {
        x: 412.0,
        y: 500.0,
        alpha: 1.9,
    };
    let far_box = Disc {
        x: 500.0,
        y: 200.0,
        r: 20.0,
    };
    let near_box = Disc {
        x: 500.0,
        y: 452.5,
        r: 20.0,
    };
    let mut group = c.benchmark_group("sensors");
    group.throughput(Throughput::Elements(1));
    for (name, pose, the_box) in [
        ("open corridor", open, far_box),
        ("beside a wall", by_wall, far_box),
        ("pushing the box", open, near_box),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                read(
                    world.bitmap(),
                    black_box(&the_box),
                    black_box(pose),
                    Some(&mut rng),
                )
            })
        });
        group.bench_function(format!("{name}, noiseless"), |b| {
            b.iter(|| read(world.bitmap(), black_box(&the_box), black_box(pose), None))
        });
        // The scalar path, which machines without AVX2 take (the same readings).
        group.bench_function(format!("{name}, noiseless, scalar path"), |b| {
            b.iter(|| read_scalar(world.bitmap(), black_box(&the_box), black_box(pose), None))
        });
    }
    group.finish();
}

criterion_group!(benches, trials, parts);
criterion_main!(benches);
