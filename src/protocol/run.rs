//! A run: [`run`] takes a [`Plan`], a seed and a task to a [`RunOutcome`]. It evolves as the
//! protocol says (the standard protocol and MAP-Elites here, the others by `islands`,
//! `seeded` and `probe`), then names the champion (`champion`) and evaluates it afresh on
//! every position.
//!
//! A run does no I/O, reads no clock and cannot fail once the task has the plan's number of
//! instances: it is a pure function of (task, plan, seed), for any number of threads.

use super::champion::choose_champion;
use super::islands::island_run;
use super::outcome::{Detail, IslandsOutcome, MapElitesOutcome, Phase, Progress, RunOutcome};
use super::plan::{Plan, VALIDATED};
use super::probe::probe;
use super::runner::Runner;
use super::seeded::seed_phase;
use super::seeds::{FINAL, STANDARD};
use super::setup::{Protocol, Setup};
use crate::evolve::map_elites::Archive;
use crate::evolve::{
    Chromosome, Individual, Population, Stop, Task, Termination, fitness::evaluate_fresh,
};
use crate::param::ParamError;
use crate::seed::Seed;

/// Runs `plan` with `seed` on `task`; refused only if the task has another number of
/// instances than the plan was checked for. `progress` sees the run's totals after every
/// birth (after every round of births in phase 1).
pub fn run<T: Task + ?Sized>(
    task: &T,
    plan: &Plan,
    seed: Seed,
    progress: &mut dyn FnMut(Progress),
) -> Result<RunOutcome, ParamError> {
    if task.instances() != plan.instances() {
        return Err(ParamError::new(
            "instances",
            task.instances(),
            format!(
                "the plan was checked for a task of {} instances",
                plan.instances()
            ),
        ));
    }
    Ok(run_plan(
        task,
        plan.setup(),
        plan.protocol(),
        seed,
        progress,
    ))
}

fn run_plan<T: Task + ?Sized>(
    task: &T,
    setup: &Setup,
    protocol: &Protocol,
    seed: Seed,
    progress: &mut dyn FnMut(Progress),
) -> RunOutcome {
    let mut runner = Runner {
        births: 0,
        episodes: 0,
        history: Vec::new(),
        progress,
    };
    let finished = |p: &Population<T>, termination, detail| Finish {
        ranked: p.ranked().into_iter().cloned().collect(),
        evolved_on: p.instances().to_vec(),
        termination,
        detail,
    };
    let end = match protocol {
        Protocol::Standard(e) => {
            let mut p = Population::random(
                task,
                &setup.ea,
                setup.network,
                &e.positions,
                e.population,
                0,
                seed.child(STANDARD),
            )
            .expect(VALIDATED);
            runner.start(Phase::Standard, 0, &p);
            let t = runner.evolve(
                Phase::Standard,
                &mut p,
                e.max_births,
                e.target,
                e.max_episodes,
            );
            finished(&p, t, Detail::Standard)
        }
        Protocol::Islands(islands) => {
            let (p, t, detail) = island_run(task, setup, islands, seed, &mut runner);
            finished(&p, t, Detail::Islands(detail))
        }
        Protocol::Adaptive(a) => {
            let probe = probe(task, setup, a, seed);
            runner.episodes += probe.episodes;
            runner.report();
            let islands = a.islands(&probe.chosen);
            let (p, t, detail) = island_run(task, setup, &islands, seed, &mut runner);
            let detail = IslandsOutcome {
                probe: Some(probe),
                ..detail
            };
            finished(&p, t, Detail::Islands(detail))
        }
        Protocol::Seeded(s) => {
            let (mut p, detail) = seed_phase(task, setup, s, seed, &mut runner);
            let t = runner.evolve(
                Phase::Standard,
                &mut p,
                s.standard.max_births,
                s.standard.target,
                s.standard.max_episodes,
            );
            finished(&p, t, Detail::Seeded(detail))
        }
        Protocol::MapElites(m) => {
            let mut a = Archive::random(
                task,
                &setup.ea,
                setup.network,
                &m.positions,
                m.initial,
                seed.child(STANDARD),
            )
            .expect(VALIDATED);
            runner.archive_row(&a);
            let stop = Stop {
                max_births: m.max_births,
                target: f64::INFINITY,
                max_episodes: m.max_episodes.unwrap_or(u64::MAX),
            };
            let t = a.run_until(stop, |a| runner.archive_row(a));
            let detail = MapElitesOutcome {
                elites: a.elites(),
                improvements: a.improvements(),
            };
            Finish {
                ranked: a.ranked().into_iter().cloned().collect(),
                evolved_on: a.instances().to_vec(),
                termination: t,
                detail: Detail::MapElites(detail),
            }
        }
    };
    finish(task, setup, protocol, seed, runner, end)
}

/// The end of a run's evolution: its final members, the fittest first by the EA's estimate.
struct Finish {
    ranked: Vec<Individual>,
    evolved_on: Vec<usize>,
    termination: Termination,
    detail: Detail,
}

fn finish<T: Task + ?Sized>(
    task: &T,
    setup: &Setup,
    protocol: &Protocol,
    seed: Seed,
    runner: Runner,
    end: Finish,
) -> RunOutcome {
    let (chosen, champion) = match setup.champion {
        Some(c) => {
            let (chosen, outcome) = choose_champion(task, c, &end.ranked, seed);
            (chosen, Some(outcome))
        }
        None => (0, None),
    };
    let best = end.ranked[chosen].clone();
    let all: Vec<usize> = (0..task.instances()).collect();
    let final_evaluation = evaluate_fresh(
        task,
        best.genome(),
        &all,
        setup.final_trials,
        seed.child(FINAL),
    );
    let sources = protocol.sources();
    RunOutcome {
        termination: end.termination,
        births: runner.births,
        episodes: runner.episodes,
        gene_share: gene_share(sources, end.ranked.iter().map(Individual::chromosome)),
        best_gene_share: gene_share(sources, std::iter::once(best.chromosome())),
        best,
        champion,
        evolved_on: end.evolved_on,
        final_evaluation,
        history: runner.history,
        detail: end.detail,
    }
}

/// The share of each of `sources` tags among the genes of `chromosomes`.
fn gene_share<'c>(sources: usize, chromosomes: impl Iterator<Item = &'c Chromosome>) -> Vec<f64> {
    let mut counts = vec![0u64; sources];
    let mut total = 0u64;
    for c in chromosomes {
        for &t in c.tags() {
            counts[usize::from(t)] += 1;
            total += 1;
        }
    }
    counts
        .into_iter()
        .map(|n| n as f64 / total.max(1) as f64)
        .collect()
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::EaParams;
    use crate::evolve::synthetic::Synthetic;
    use crate::protocol::testing::*;
    use crate::protocol::{Champion, MapElites};

    #[test]
    fn standard_stops_at_its_budget_or_its_target() {
        let o = run_quietly(&standard(10, 30, f64::INFINITY), 1);
        assert_eq!((o.termination, o.births), (Termination::BirthBudget, 30));
        assert_eq!(o.history.len(), 31);
        assert!(o.history.iter().all(|r| r.phase == Phase::Standard));
        assert_eq!(o.history.last().unwrap().episodes, o.episodes);
        assert_eq!(o.best_gene_share, [1.0]);
        assert_eq!(o.gene_share, [1.0]);
        let finals: Vec<(usize, u32)> = o
            .final_evaluation
            .per_instance()
            .map(|f| (f.instance, f.trials))
            .collect();
        assert_eq!(finals, [(0, 5), (1, 5), (2, 5), (3, 5)]);

        // A target above the initial best, reached before the budget runs out.
        let target = o.history[0].best_fitness + 10.0;
        let o = run_quietly(&standard(10, 1000, target), 1);
        assert_eq!(o.termination, Termination::TargetReached);
        assert!(o.births < 1000 && o.best.fitness() > target);
        let before_last = o.history[o.history.len() - 2].best_fitness;
        assert!(before_last <= target, "it stopped at the first birth above");
    }

    #[test]
    fn gene_shares_count_tags_over_all_genes() {
        let setup = setup();
        let genome = |tag| {
            let mut rng = Seed::new(u64::from(tag)).rng();
            Chromosome::random(setup.network, &setup.ea, tag, &mut rng).unwrap()
        };
        let (a, b) = (genome(0), genome(2));
        let [child, _] =
            crate::evolve::operators::Crossover::Uniform.apply(&a, &b, &mut Seed::new(1).rng());
        let from_b = child.tags().iter().filter(|&&t| t == 2).count() as f64 / 81.0;
        assert!(from_b > 0.0 && from_b < 1.0);
        let share = gene_share(3, [&a, &a, &child].into_iter());
        assert_eq!(share, [(2.0 + 1.0 - from_b) / 3.0, 0.0, from_b / 3.0]);
        let o = run_quietly(&Protocol::Islands(islands(6, 10, f64::INFINITY, 0.0)), 9);
        assert_eq!(o.gene_share.len(), 4);
        assert!((o.gene_share.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((o.best_gene_share.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_run_is_a_function_of_its_seed_for_any_thread_count() {
        let p = Protocol::Islands(islands(6, 15, 325.0, 0.2));
        let run = |threads, seed| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run_quietly(&p, seed))
        };
        let one = run(1, 10);
        assert_eq!(one, run(4, 10));
        assert_ne!(one, run(1, 11));
    }

    fn map_elites(max_episodes: Option<u64>) -> Protocol {
        Protocol::MapElites(MapElites {
            positions: ALL.to_vec(),
            initial: 8,
            max_births: 10_000,
            max_episodes,
        })
    }

    fn with_champion() -> Setup {
        Setup {
            champion: Some(Champion {
                candidates: 10,
                trials: 2,
            }),
            ..setup()
        }
    }

    #[test]
    fn map_elites_runs_to_its_episode_budget_and_its_champion_is_one_of_its_elites() {
        let p = map_elites(Some(3000));
        let plan = Plan::new(&with_champion(), &p, 4, "").unwrap();
        let go = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run(&Synthetic, &plan, Seed::new(4), &mut |_| {}).unwrap())
        };
        let o = go(1);
        assert_eq!(o, go(4), "the same for any thread count");
        assert_eq!(o.termination, Termination::EpisodeBudget);
        assert!(o.episodes >= 3000 && o.history[o.history.len() - 2].episodes < 3000);
        let Detail::MapElites(d) = &o.detail else {
            panic!("a MAP-Elites outcome")
        };
        assert_eq!(d.elites.iter().map(|e| e.instance).collect::<Vec<_>>(), ALL);
        assert!(d.improvements > 0 && o.births > d.improvements);
        let c = o.champion.as_ref().unwrap();
        assert_eq!((c.candidates.len(), c.episodes), (4, 4 * 4 * 2));
        // The champion is an elite: evaluated by the EA on one position alone.
        assert_eq!(o.best.evaluation().instances().count(), 1);
        assert!(o.history.iter().all(|r| r.phase == Phase::MapElites));
        // Down-sampling is for the standard protocol.
        let ds = Setup {
            ea: EaParams {
                selection: crate::evolve::Selection::DownSampledLexicase { cases: 2 },
                ..EaParams::default()
            },
            ..with_champion()
        };
        let err = Plan::new(&ds, &p, 4, "").unwrap_err().to_string();
        assert!(
            err.contains("for the standard protocol, not map_elites"),
            "{err}"
        );
        assert!(Plan::new(&ds, &standard(10, 5, 325.0), 4, "").is_ok());
        // Without a champion rule an archive has no champion to name.
        let err = Plan::new(&setup(), &p, 4, "arms.me.")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("arms.me.protocol = map_elites: needs"),
            "{err}"
        );
    }

    #[test]
    fn a_plan_runs_only_on_a_task_of_the_instances_it_was_checked_for() {
        let p = standard(10, 5, 325.0);
        let plan = Plan::new(&setup(), &p, 9, "").unwrap();
        assert_eq!(Synthetic.instances(), 4);
        let e = run(&Synthetic, &plan, Seed::new(1), &mut |_| {}).unwrap_err();
        assert_eq!(e.key, "instances");
        let bad = Setup {
            final_trials: 0,
            ..setup()
        };
        assert_eq!(Plan::new(&bad, &p, 4, "").unwrap_err().key, "final_trials");
    }
}
