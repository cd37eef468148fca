//! The island protocol's run ([`island_run`]), the adaptive protocol's too once its probe
//! has chosen the positions: phase 1, the islands evolving in rounds with newborns hopping
//! between them; the merge, each island's best re-evaluated together on phase 2's positions
//! (and measured again on copies for column D); phase 2, the merged population evolving.
//!
//! An island's budget counts the children it made, hoppers included. Without hopping each
//! island evolves exactly as it would alone. The merge keeps island order, each island's
//! best first; its check touches only copies, so phase 2 starts from the members as the
//! merge evaluated them.

use super::outcome::{
    IslandOutcome, IslandsOutcome, MERGE_CHECK_TRIALS, MergedMember, Phase, ranks,
};
use super::plan::VALIDATED;
use super::runner::Runner;
use super::seeds::{HOP, ISLAND, MERGED};
use super::setup::{Islands, Setup};
use crate::evolve::{
    Evaluation, Individual, IslandTag, Population, Task, Termination, fitness::top_up,
};
use crate::seed::Seed;
use rand::RngExt;
use rayon::prelude::*;

/// Phase 1, the merge and phase 2 of the island protocol.
pub(super) fn island_run<'a, T: Task + ?Sized>(
    task: &'a T,
    setup: &'a Setup,
    islands: &Islands,
    seed: Seed,
    runner: &mut Runner,
) -> (Population<'a, T>, Termination, IslandsOutcome) {
    let archipelago = phase1(task, setup, islands, seed, runner);
    let (mut p, detail) = merge(task, setup, islands, seed, archipelago);
    runner.start(Phase::Phase2, 0, &p);
    let t = runner.evolve(
        Phase::Phase2,
        &mut p,
        islands.phase2.max_births,
        islands.phase2.target,
        islands.phase2.max_episodes,
    );
    let detail = IslandsOutcome {
        phase2_births: p.births(),
        ..detail
    };
    (p, t, detail)
}

/// The islands at the end of phase 1, with their bookkeeping.
struct Archipelago<'a, T: Task + ?Sized> {
    islands: Vec<Population<'a, T>>,
    stopped: Vec<Termination>,
    emigrants: Vec<u64>,
    immigrants: Vec<u64>,
}

/// Phase 1: the islands evolve in rounds, one newborn per island still evolving per round,
/// until each stops on its own.
///
/// In a round every island still evolving makes a child (in parallel); the ones that stay
/// enter their own island (in parallel); then the hoppers enter their new islands in the
/// order of the islands they left. A hopper goes to one of the other islands still evolving,
/// chosen uniformly, and is evaluated afresh there before it enters; with none left, it
/// stays. Without hopping the islands never meet and this is each island evolving alone.
fn phase1<'a, T: Task + ?Sized>(
    task: &'a T,
    setup: &'a Setup,
    p: &Islands,
    seed: Seed,
    runner: &mut Runner,
) -> Archipelago<'a, T> {
    let n = p.islands.len();
    let mut islands: Vec<Population<T>> = p
        .islands
        .par_iter()
        .enumerate()
        .map(|(i, positions)| {
            Population::random(
                task,
                &setup.ea,
                setup.network,
                positions,
                p.size,
                i as IslandTag,
                seed.path(&[ISLAND, i as u64]),
            )
            .expect(VALIDATED)
        })
        .collect();
    for (i, island) in islands.iter().enumerate() {
        runner.start(Phase::Phase1, i, island);
    }
    let mut stopped: Vec<Option<Termination>> = vec![None; n];
    let (mut emigrants, mut immigrants) = (vec![0u64; n], vec![0u64; n]);
    loop {
        for (island, stop) in islands.iter().zip(stopped.iter_mut()) {
            if stop.is_none() {
                if island.best().fitness() > p.target {
                    *stop = Some(Termination::TargetReached);
                } else if island.children() >= p.max_births {
                    *stop = Some(Termination::BirthBudget);
                }
            }
        }
        let running: Vec<usize> = (0..n).filter(|&i| stopped[i].is_none()).collect();
        if running.is_empty() {
            break;
        }
        let before: u64 = islands.iter().map(Population::episodes).sum();
        // Each running island's newborn, and the island it goes to.
        let newborns: Vec<Option<(Individual, usize)>> = islands
            .par_iter_mut()
            .enumerate()
            .map(|(i, island)| {
                if stopped[i].is_some() {
                    return None;
                }
                let mut rng = seed.path(&[HOP, i as u64, island.children()]).rng();
                let child = island.make_child().individual;
                let mut to = i;
                if rng.random_bool(p.hop_probability) {
                    let others: Vec<usize> = running.iter().copied().filter(|&j| j != i).collect();
                    if !others.is_empty() {
                        to = others[rng.random_range(0..others.len())];
                    }
                }
                Some((child, to))
            })
            .collect();
        let mut hoppers = Vec::new();
        let mut stayers: Vec<Option<Individual>> = Vec::with_capacity(n);
        for (i, newborn) in newborns.into_iter().enumerate() {
            match newborn {
                Some((child, to)) if to != i => {
                    emigrants[i] += 1;
                    immigrants[to] += 1;
                    hoppers.push((child, to));
                    stayers.push(None);
                }
                Some((child, _)) => stayers.push(Some(child)),
                None => stayers.push(None),
            }
        }
        islands
            .par_iter_mut()
            .zip(stayers)
            .for_each(|(island, stayer)| {
                if let Some(child) = stayer {
                    island.insert(child).expect(VALIDATED);
                }
            });
        for (hopper, to) in hoppers {
            islands[to].insert(hopper).expect(VALIDATED);
        }
        let after: u64 = islands.iter().map(Population::episodes).sum();
        runner.episodes += after - before;
        runner.births += running.len() as u64;
        for &i in &running {
            runner.row(Phase::Phase1, i, &islands[i]);
        }
        runner.report();
    }
    Archipelago {
        islands,
        stopped: stopped
            .into_iter()
            .map(|s| s.expect("phase 1 ends when every island has stopped"))
            .collect(),
        emigrants,
        immigrants,
    }
}

/// The merge: the best `merge_best` of each island, island by island, re-evaluated afresh
/// on phase 2's positions.
fn merge<'a, T: Task + ?Sized>(
    task: &'a T,
    setup: &'a Setup,
    p: &Islands,
    seed: Seed,
    archipelago: Archipelago<'a, T>,
) -> (Population<'a, T>, IslandsOutcome) {
    let mut origins = Vec::with_capacity(p.islands.len() * p.merge_best);
    let mut members = Vec::with_capacity(p.islands.len() * p.merge_best);
    for (i, island) in archipelago.islands.iter().enumerate() {
        for (rank, m) in island.ranked().into_iter().take(p.merge_best).enumerate() {
            origins.push((i, rank, m.fitness()));
            members.push(m.clone());
        }
    }
    let population = Population::from_individuals(
        task,
        &setup.ea,
        &p.phase2.positions,
        members,
        seed.child(MERGED),
    )
    .expect(VALIDATED);
    let mut checked: Vec<Evaluation> = population
        .members()
        .iter()
        .map(|m| m.evaluation().clone())
        .collect();
    let mut batch: Vec<_> = population
        .members()
        .iter()
        .map(Individual::genome)
        .zip(checked.iter_mut())
        .collect();
    let check_episodes = top_up(task, &mut batch, MERGE_CHECK_TRIALS);
    let merged = origins
        .into_iter()
        .zip(population.members())
        .zip(ranks(population.members()))
        .zip(&checked)
        .map(
            |((((island, island_rank, island_fitness), m), rank), c)| MergedMember {
                island,
                island_rank,
                island_fitness,
                fitness: m.fitness(),
                trials: m.evaluation().min_trials(),
                rank,
                fitness_checked: c.fitness(),
            },
        )
        .collect::<Vec<MergedMember>>();
    let Archipelago {
        islands,
        stopped,
        emigrants,
        immigrants,
    } = archipelago;
    const CONTRIBUTES: &str = "every island contributes at least its best to the merge";
    let islands = islands
        .iter()
        .enumerate()
        .map(|(i, island)| {
            let mine = || merged.iter().filter(move |m| m.island == i);
            // The best of its contributions by one measure of fitness.
            let best = |fitness: fn(&MergedMember) -> f64| {
                mine().map(fitness).reduce(f64::max).expect(CONTRIBUTES)
            };
            IslandOutcome {
                island: i,
                positions: island.instances().to_vec(),
                termination: stopped[i],
                children: island.children(),
                births: island.births(),
                emigrants: emigrants[i],
                immigrants: immigrants[i],
                episodes: island.episodes(),
                best_fitness: island.best().fitness(),
                best_per_instance: island.best().evaluation().per_instance().collect(),
                best_after_merge: mine()
                    .find(|m| m.island_rank == 0)
                    .expect(CONTRIBUTES)
                    .fitness,
                contributed_best: best(|m| m.fitness),
                contributed_top_rank: mine().map(|m| m.rank).min().expect(CONTRIBUTES),
                contributed_best_checked: best(|m| m.fitness_checked),
            }
        })
        .collect();
    let detail = IslandsOutcome {
        islands,
        merged,
        phase2_births: 0,
        check_episodes,
        probe: None,
    };
    (population, detail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::Chromosome;
    use crate::evolve::synthetic::Synthetic;
    use crate::protocol::testing::*;
    use crate::protocol::{Detail, Phase2, Protocol};

    #[test]
    fn each_island_stops_at_its_own_target_or_budget_and_phase_2_at_its_budget() {
        // Full speed ahead scores 400 on instances 0 and 1 but 250 on 2 and 3.
        let p = islands(8, 40, 325.0, 0.0);
        let o = run_quietly(&Protocol::Islands(p.clone()), 3);
        let Detail::Islands(d) = &o.detail else {
            panic!("an island outcome")
        };
        let mut kinds = Vec::new();
        for (i, island) in d.islands.iter().enumerate() {
            assert_eq!(island.positions, [i]);
            assert_eq!(island.children, island.births, "no hopping");
            match island.termination {
                Termination::TargetReached => {
                    assert!(island.best_fitness > 325.0 && island.children <= 40)
                }
                Termination::BirthBudget => {
                    assert!(island.best_fitness <= 325.0 && island.children == 40)
                }
                Termination::EpisodeBudget => panic!("islands have no episode budget"),
            }
            kinds.push(island.termination);
        }
        assert!(kinds.contains(&Termination::TargetReached), "{kinds:?}");
        assert!(kinds.contains(&Termination::BirthBudget), "{kinds:?}");
        assert_eq!(
            (o.termination, d.phase2_births),
            (Termination::BirthBudget, 30)
        );
        let phase1: u64 = d.islands.iter().map(|i| i.births).sum();
        assert_eq!(o.births, phase1 + 30);
        let episodes: u64 = d.islands.iter().map(|i| i.episodes).sum::<u64>();
        assert!(o.episodes > episodes);
        assert_eq!(o.history.last().unwrap().episodes, o.episodes);

        // Phase 2 stops as soon as an individual exceeds its target.
        let mut p = p;
        p.phase2 = Phase2 {
            max_births: 5000,
            target: 330.0,
            max_episodes: None,
            ..p.phase2
        };
        let o = run_quietly(&Protocol::Islands(p), 3);
        let Detail::Islands(d) = &o.detail else {
            panic!("an island outcome")
        };
        assert_eq!(o.termination, Termination::TargetReached);
        assert!(o.best.fitness() > 330.0 && d.phase2_births < 5000);
    }

    #[test]
    fn without_hopping_each_island_evolves_as_if_alone() {
        let setup = setup();
        let p = islands(8, 25, 325.0, 0.0);
        let seed = Seed::new(4);
        let archipelago = phase1(&Synthetic, &setup, &p, seed, &mut quiet());
        for (i, island) in archipelago.islands.iter().enumerate() {
            let mut alone = Population::random(
                &Synthetic,
                &setup.ea,
                setup.network,
                &[i],
                8,
                i as IslandTag,
                seed.path(&[ISLAND, i as u64]),
            )
            .unwrap();
            let t = alone.run(25, 325.0, |_| {});
            assert_eq!(alone.members(), island.members(), "island {i}");
            assert_eq!(t, archipelago.stopped[i]);
            assert_eq!(archipelago.emigrants[i] + archipelago.immigrants[i], 0);
        }
    }

    #[test]
    fn the_merge_takes_each_islands_best_and_re_evaluates_them_on_all_positions() {
        let setup = setup();
        let p = islands(8, 20, f64::INFINITY, 0.0);
        let seed = Seed::new(5);
        let archipelago = phase1(&Synthetic, &setup, &p, seed, &mut quiet());
        let best: Vec<Vec<Chromosome>> = archipelago
            .islands
            .iter()
            .map(|island| {
                let ranked = island.ranked().into_iter().take(4);
                ranked.map(|m| m.chromosome().clone()).collect()
            })
            .collect();
        let island_best: Vec<f64> = archipelago
            .islands
            .iter()
            .map(|i| i.best().fitness())
            .collect();
        let (merged, d) = merge(&Synthetic, &setup, &p, seed, archipelago);
        assert_eq!(merged.members().len(), 16);
        for (j, (m, entry)) in merged.members().iter().zip(&d.merged).enumerate() {
            let (i, r) = (j / 4, j % 4);
            assert_eq!((entry.island, entry.island_rank), (i, r));
            assert_eq!(m.chromosome(), &best[i][r]);
            assert!(m.chromosome().tags().iter().all(|&t| usize::from(t) == i));
            assert_eq!(m.evaluation().instances().collect::<Vec<_>>(), ALL);
            assert_eq!(
                (entry.fitness, entry.trials),
                (m.fitness(), m.evaluation().min_trials())
            );
            if r == 0 {
                assert_eq!(entry.island_fitness, island_best[i]);
            }
        }
        // Ranks after the re-evaluation: a permutation, in order of fitness.
        let mut by_rank = d.merged.clone();
        by_rank.sort_by_key(|m| m.rank);
        assert!(by_rank.iter().enumerate().all(|(r, m)| m.rank == r));
        assert!(by_rank.windows(2).all(|w| w[0].fitness >= w[1].fitness));
        assert_eq!(by_rank[0].trials, setup.ea.best_trials);
        assert_eq!(merged.best().fitness(), by_rank[0].fitness);
        // The check: each member brought to at least 10 trials a position on a copy, the
        // members themselves untouched; a member that had 10 or more keeps its fitness.
        let mut spent = 0;
        for (m, entry) in merged.members().iter().zip(&d.merged) {
            let mut copy = m.evaluation().clone();
            let e = top_up(
                &Synthetic,
                &mut [(m.genome(), &mut copy)],
                MERGE_CHECK_TRIALS,
            );
            spent += e;
            assert_eq!(entry.fitness_checked, copy.fitness());
            assert!(copy.min_trials() >= MERGE_CHECK_TRIALS);
            assert_eq!(m.evaluation().min_trials(), entry.trials);
            if entry.trials >= MERGE_CHECK_TRIALS {
                assert_eq!((e, entry.fitness_checked), (0, entry.fitness));
            }
        }
        assert_eq!(d.check_episodes, spent);
        assert!(spent > 0 && d.merged.iter().any(|m| m.fitness_checked != m.fitness));
    }

    #[test]
    fn hopping_moves_about_5_percent_of_newborns_and_evaluates_them_where_they_land() {
        let setup = setup();
        let p = islands(10, 300, f64::INFINITY, 0.05);
        let a = phase1(&Synthetic, &setup, &p, Seed::new(6), &mut quiet());
        let newborns: u64 = a.islands.iter().map(Population::children).sum();
        let hops: u64 = a.emigrants.iter().sum();
        assert_eq!(newborns, 4 * 300);
        assert_eq!(hops, a.immigrants.iter().sum::<u64>());
        // 60 expected; 3 standard deviations either side.
        assert!((37..=83).contains(&hops), "{hops} hops");
        let mut foreign = 0;
        for (i, island) in a.islands.iter().enumerate() {
            assert_eq!(island.births(), 300 - a.emigrants[i] + a.immigrants[i]);
            for m in island.members() {
                assert_eq!(m.evaluation().instances().collect::<Vec<_>>(), [i]);
                foreign += m
                    .chromosome()
                    .tags()
                    .iter()
                    .filter(|&&t| usize::from(t) != i)
                    .count();
            }
        }
        assert!(foreign > 0, "hoppers brought their genes");
        // With every newborn hopping, each island's members are all evaluated at home.
        let p = islands(6, 30, f64::INFINITY, 1.0);
        let a = phase1(&Synthetic, &setup, &p, Seed::new(7), &mut quiet());
        assert_eq!(a.emigrants, [30; 4]);
        for (i, island) in a.islands.iter().enumerate() {
            for m in island.members() {
                assert_eq!(m.evaluation().instances().collect::<Vec<_>>(), [i]);
            }
        }
    }
}
