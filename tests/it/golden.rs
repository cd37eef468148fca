//! Golden digests: the exact results of fixed trials and of a tiny experiment, so that any
//! change of results is a visible, deliberate commit (update the digests in the same commit,
//! and say why). The world is `tests/fixtures/golden-world.toml`, fixed.

use crate::experiment::tiny;
use crate::snapshot::snapshot;
use islands::evolve::{Chromosome, EaParams};
use islands::khepera::{Constant, Motors, StartPosition, Trace, World, WorldParams, traced_trial};
use islands::network::{MirroredController, Topology};
use islands::seed::{Seed, fnv1a};

fn golden_world() -> WorldParams {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/golden-world.toml"
    );
    WorldParams::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every number of a trace and its outcome, bit for bit.
fn trace_digest(fitness: f64, t: &Trace) -> u64 {
    let bits = t
        .robot
        .iter()
        .flat_map(|p| [p.x, p.y, p.alpha])
        .chain(t.boxes.iter().flat_map(|b| [b.0, b.1]))
        .chain([fitness])
        .flat_map(|v| v.to_bits().to_le_bytes());
    fnv1a(bits)
}

/// The digests of one trial from each position (seed 100 + k) with a random network (a
/// fixed genome drawn from seed 5) and with constant (10, 9).
fn trial_digests() -> Vec<(u64, u64)> {
    let world = World::new(&golden_world()).unwrap();
    let mut rng = Seed::new(5).rng();
    let genome = Chromosome::random(Topology::default(), &EaParams::default(), 0, &mut rng)
        .unwrap()
        .genome()
        .clone();
    StartPosition::all()
        .map(|p| {
            let seed = Seed::new(100 + p.index() as u64);
            let (o, t) = traced_trial(&world, &mut MirroredController::new(&genome), p, seed);
            let (c, u) = traced_trial(&world, &mut Constant(Motors::new(10, 9)), p, seed);
            (trace_digest(o.fitness, &t), trace_digest(c.fitness, &u))
        })
        .collect()
}

#[test]
fn trials_are_the_golden_ones() {
    let golden: [(u64, u64); 9] = GOLDEN_TRIALS;
    let got = trial_digests();
    assert_eq!(got, golden, "results moved: {got:#x?}");
}

#[test]
fn a_tiny_experiment_is_the_golden_one() {
    let dir = tempfile::tempdir().unwrap();
    let experiment = tiny().with_world(golden_world()).unwrap();
    islands::experiment::run(&experiment, dir.path(), &|_| {}).unwrap();
    let files = snapshot(dir.path());
    let digest = fnv1a(files.iter().flat_map(|(name, bytes)| {
        name.bytes()
            .chain(bytes.iter().copied())
            .collect::<Vec<_>>()
    }));
    assert_eq!(files.len(), 16);
    assert_eq!(digest, GOLDEN_EXPERIMENT, "results moved: {digest:#x}");
}

const GOLDEN_TRIALS: [(u64, u64); 9] = [
    (0xa193b72133794261, 0xdf1945607ed07c83),
    (0xf20d5edb0109c7f2, 0xfce48a477627ea26),
    (0xeddfad3c214dbee2, 0x69cb60f7f4b149ea),
    (0x16ab85485c3dd017, 0xe683e408e5526c36),
    (0x9b2b2f5d10870f06, 0x375daa33ad32ca12),
    (0x171e4dd883cf335f, 0x4994f47382ddd9f9),
    (0x8616e0e16c26fcf0, 0x46c7f5fd82d86b0c),
    (0x5777a161b18172bb, 0x695f1c46e549b253),
    (0x90f3f9404c83aeab, 0x73db5787cea2bb7f),
];
const GOLDEN_EXPERIMENT: u64 = 0xc085_fa62_5a33_77c1;
