//! The seeded protocol's first part ([`seed_phase`]): a seed population evolves on its
//! positions alone (the hard one in the paper), and its best joins random individuals in the
//! main population, which then evolves as the standard protocol does.
//!
//! The seed's genes are tagged 0 and the random members' 1. The main population draws from
//! `R/0`, as the standard protocol's does, and every member, the seed's best first, is
//! evaluated afresh on the main population's positions before it evolves.

use super::outcome::{Phase, SeededOutcome, ranks};
use super::plan::VALIDATED;
use super::runner::Runner;
use super::seeds::{RANDOM, SEED_PHASE, STANDARD};
use super::setup::{Seeded, Setup};
use crate::evolve::{Chromosome, Individual, Population, Task};
use crate::seed::Seed;

/// The seeded protocol's first part: the seed population evolved alone, and the main
/// population of its best and random individuals, evaluated and ready to evolve.
pub(super) fn seed_phase<'a, T: Task + ?Sized>(
    task: &'a T,
    setup: &'a Setup,
    s: &Seeded,
    seed: Seed,
    runner: &mut Runner,
) -> (Population<'a, T>, SeededOutcome) {
    let mut seeds = Population::random(
        task,
        &setup.ea,
        setup.network,
        &s.seed.positions,
        s.seed.population,
        0,
        seed.child(SEED_PHASE),
    )
    .expect(VALIDATED);
    runner.start(Phase::Seed, 0, &seeds);
    let seed_termination = runner.evolve(
        Phase::Seed,
        &mut seeds,
        s.seed.max_births,
        s.seed.target,
        s.seed.max_episodes,
    );
    let best = seeds.best().clone();
    let mut members = vec![best.clone()];
    members.extend((0..s.standard.population as u64 - 1).map(|j| {
        let mut rng = seed.path(&[RANDOM, j]).rng();
        Individual::new(Chromosome::random(setup.network, &setup.ea, 1, &mut rng).expect(VALIDATED))
    }));
    let main = Population::from_individuals(
        task,
        &setup.ea,
        &s.standard.positions,
        members,
        seed.child(STANDARD),
    )
    .expect(VALIDATED);
    runner.start(Phase::Standard, 0, &main);
    let detail = SeededOutcome {
        seed_positions: s.seed.positions.clone(),
        seed_termination,
        seed_births: seeds.births(),
        seed_episodes: seeds.episodes(),
        seed_fitness: best.fitness(),
        seed_fitness_after_insertion: main.members()[0].fitness(),
        seed_rank_after_insertion: ranks(main.members())[0],
    };
    (main, detail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::Termination;
    use crate::evolve::synthetic::Synthetic;
    use crate::protocol::testing::*;
    use crate::protocol::{Evolution, Protocol};

    #[test]
    fn the_seeded_protocol_inserts_the_seeds_best_into_a_random_population() {
        let setup = setup();
        let s = Seeded {
            seed: Evolution {
                population: 10,
                positions: vec![2],
                max_births: 40,
                target: f64::INFINITY,
                max_episodes: None,
            },
            standard: Evolution {
                population: 12,
                positions: ALL.to_vec(),
                max_births: 20,
                target: f64::INFINITY,
                max_episodes: None,
            },
        };
        let seed = Seed::new(8);
        let mut alone = Population::random(
            &Synthetic,
            &setup.ea,
            setup.network,
            &[2],
            10,
            0,
            seed.child(SEED_PHASE),
        )
        .unwrap();
        alone.run(40, f64::INFINITY, |_| {});
        let (main, d) = seed_phase(&Synthetic, &setup, &s, seed, &mut quiet());
        assert_eq!(main.members().len(), 12);
        assert_eq!(main.members()[0].chromosome(), alone.best().chromosome());
        assert_eq!(
            main.members()[0]
                .evaluation()
                .instances()
                .collect::<Vec<_>>(),
            ALL
        );
        assert!(
            main.members()[1..]
                .iter()
                .all(|m| m.chromosome().tags().iter().all(|&t| t == 1))
        );
        assert_eq!(d.seed_fitness, alone.best().fitness());
        assert_eq!(d.seed_fitness_after_insertion, main.members()[0].fitness());
        assert_eq!(
            (d.seed_births, d.seed_termination),
            (40, Termination::BirthBudget)
        );
        let o = run_quietly(&Protocol::Seeded(s), 8);
        assert_eq!(o.births, 40 + 20);
        assert_eq!(o.gene_share.len(), 2);
        assert!((o.gene_share.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
