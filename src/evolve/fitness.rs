//! Evaluation against noise: per-instance trials, the re-trial rule (SPEC 7), episode counts.
//!
//! An [`Evaluation`] has an identity seed; trial `t` on instance `k` is the episode with seed
//! `identity.path(&[k, t])`. Topping up an evaluation continues its trial numbering, so ten
//! trials are the same ten whether they were run at once or one, then nine. Episodes run in
//! parallel; their results are collected in job order, then added up trial by trial, so the
//! sums do not depend on the thread count.

use super::{EaParams, Task};
use crate::network::Genome;
use crate::seed::Seed;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq)]
struct Trials {
    instance: usize,
    count: u32,
    sum: f64,
}

/// The trials of one genome on a set of instances.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    identity: Seed,
    trials: Vec<Trials>,
}

/// One instance's share of an [`Evaluation`]: what records, controller files and reports
/// say of an individual's fitness on one instance (a starting position, for box pushing).
///
/// Files before record version 4 and controller file version 2 named the fields otherwise
/// (`position` and, in MAP-Elites' elites, `mean`); those names are read as these.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceFitness {
    #[serde(alias = "position")]
    pub instance: usize,
    /// Mean fitness over the trials.
    #[serde(alias = "mean")]
    pub fitness: f64,
    pub trials: u32,
}

impl Evaluation {
    /// No trials yet on `instances`. Its fitness is `-inf` until every instance has a trial.
    pub(crate) fn new(identity: Seed, instances: &[usize]) -> Self {
        Evaluation {
            identity,
            trials: instances
                .iter()
                .map(|&instance| Trials {
                    instance,
                    count: 0,
                    sum: 0.0,
                })
                .collect(),
        }
    }

    /// The overall fitness: the mean over instances of the per-instance mean fitness
    /// \[paper\]; `-inf` for an instance without trials, or no instances.
    pub fn fitness(&self) -> f64 {
        if self.trials.is_empty() || self.min_trials() == 0 {
            return f64::NEG_INFINITY;
        }
        let total: f64 = self.trials.iter().map(|t| t.sum / f64::from(t.count)).sum();
        total / self.trials.len() as f64
    }

    /// The instances evaluated on, in order.
    pub fn instances(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.trials.iter().map(|t| t.instance)
    }

    pub(crate) fn covers(&self, instances: &[usize]) -> bool {
        self.instances().eq(instances.iter().copied())
    }

    pub fn per_instance(&self) -> impl ExactSizeIterator<Item = InstanceFitness> + '_ {
        self.trials.iter().map(|t| InstanceFitness {
            instance: t.instance,
            fitness: t.sum / f64::from(t.count),
            trials: t.count,
        })
    }

    /// The fewest trials on any instance.
    pub fn min_trials(&self) -> u32 {
        self.trials.iter().map(|t| t.count).min().unwrap_or(0)
    }

    /// The seed all its trials derive from.
    pub fn identity(&self) -> Seed {
        self.identity
    }
}

/// Brings every evaluation in `batch` to at least `trials` trials on each of its instances,
/// running all the missing episodes in parallel, a member's in runs of up to
/// [`Task::lanes`] (which the task may run side by side). Returns the number of episodes run.
pub(crate) fn top_up<T: Task + ?Sized>(
    task: &T,
    batch: &mut [(&Genome, &mut Evaluation)],
    trials: u32,
) -> u64 {
    // (member of the batch, instance slot, trial number), in the order the sums are taken.
    let jobs: Vec<(usize, usize, u32)> = batch
        .iter()
        .enumerate()
        .flat_map(|(who, (_, e))| {
            e.trials.iter().enumerate().flat_map(move |(slot, t)| {
                (t.count..trials.max(t.count)).map(move |trial| (who, slot, trial))
            })
        })
        .collect();
    // Runs of up to `lanes` consecutive jobs of one member.
    let lanes = task.lanes().max(1);
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for (n, &(who, _, _)) in jobs.iter().enumerate() {
        match runs.last_mut() {
            Some(run) if run.len() < lanes && jobs[run.start].0 == who => run.end = n + 1,
            _ => runs.push(n..n + 1),
        }
    }
    let shared = &*batch;
    let results: Vec<f64> = runs
        .par_iter()
        .flat_map_iter(|run| {
            let (genome, e) = &shared[jobs[run.start].0];
            let episodes: Vec<(usize, Seed)> = jobs[run.clone()]
                .iter()
                .map(|&(_, slot, trial)| {
                    let instance = e.trials[slot].instance;
                    (
                        instance,
                        e.identity.path(&[instance as u64, u64::from(trial)]),
                    )
                })
                .collect();
            let mut fitness = vec![0.0; episodes.len()];
            task.episodes(genome, &episodes, &mut fitness);
            fitness
        })
        .collect();
    for (&(who, slot, _), fitness) in jobs.iter().zip(results) {
        let t = &mut batch[who].1.trials[slot];
        t.sum += fitness;
        t.count += 1;
    }
    jobs.len() as u64
}

/// Evaluates newcomers by the re-trial rule \[paper\]: one trial per instance, then, for those
/// whose fitness exceeds the threshold, the mean of `retrials` trials per instance. (The
/// population's best gets its `best_trials` from the population.) Returns the episodes run.
pub(crate) fn evaluate<T: Task + ?Sized>(
    task: &T,
    params: &EaParams,
    batch: &mut [(&Genome, &mut Evaluation)],
) -> u64 {
    let mut episodes = top_up(task, batch, 1);
    let mut fit: Vec<(&Genome, &mut Evaluation)> = batch
        .iter_mut()
        .filter(|(_, e)| e.fitness() > params.retrial_threshold)
        .map(|(g, e)| (*g, &mut **e))
        .collect();
    episodes += top_up(task, &mut fit, params.retrials);
    episodes
}

/// A fresh evaluation of `genome`: `trials` trials on each of `instances`, with trial seeds
/// derived from `identity`; for final reports. Costs `trials * instances.len()` episodes.
pub fn evaluate_fresh<T: Task + ?Sized>(
    task: &T,
    genome: &Genome,
    instances: &[usize],
    trials: u32,
    identity: Seed,
) -> Evaluation {
    let (mut fresh, _) = evaluate_fresh_all(task, [genome], instances, trials, |_| identity);
    fresh.swap_remove(0)
}

/// Fresh evaluations of `genomes`, all their episodes in parallel: the `i`-th gets `trials`
/// trials on each of `instances`, seeded from `identity(i)`. Returns them, in order, and the
/// episodes run.
pub(crate) fn evaluate_fresh_all<'g, T: Task + ?Sized>(
    task: &T,
    genomes: impl IntoIterator<Item = &'g Genome>,
    instances: &[usize],
    trials: u32,
    identity: impl Fn(u64) -> Seed,
) -> (Vec<Evaluation>, u64) {
    let genomes: Vec<&Genome> = genomes.into_iter().collect();
    let mut fresh: Vec<Evaluation> = (0..genomes.len() as u64)
        .map(|i| Evaluation::new(identity(i), instances))
        .collect();
    let mut batch: Vec<_> = genomes.into_iter().zip(fresh.iter_mut()).collect();
    let episodes = top_up(task, &mut batch, trials);
    (fresh, episodes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{Gene, Topology};
    use rand::RngExt;

    /// Fitness: instance * 100 plus noise in [0, 1) from the seed.
    struct Noisy;

    impl Task for Noisy {
        fn instances(&self) -> usize {
            3
        }
        fn episode(&self, _: &Genome, instance: usize, seed: Seed) -> f64 {
            instance as f64 * 100.0 + seed.rng().random::<f64>()
        }
    }

    fn genome() -> Genome {
        let t = Topology::default();
        let gene = Gene {
            present: false,
            weight: 0.0,
        };
        Genome::new(t, vec![gene; t.gene_count()]).unwrap()
    }

    #[test]
    fn fitness_is_the_mean_of_per_instance_means_and_trials_are_seeded_by_place() {
        let g = genome();
        let id = Seed::new(5);
        let e = evaluate_fresh(&Noisy, &g, &[0, 2], 4, id);
        let trial = |k: u64, t: u64| k as f64 * 100.0 + id.path(&[k, t]).rng().random::<f64>();
        let mean = |k| (0..4).map(|t| trial(k, t)).sum::<f64>() / 4.0;
        let per: Vec<InstanceFitness> = e.per_instance().collect();
        assert_eq!(per.len(), 2);
        assert_eq!(
            (per[0].instance, per[0].trials, per[0].fitness),
            (0, 4, mean(0))
        );
        assert_eq!(
            (per[1].instance, per[1].trials, per[1].fitness),
            (2, 4, mean(2))
        );
        assert_eq!(e.fitness(), (mean(0) + mean(2)) / 2.0);
        assert_eq!(e.min_trials(), 4);
    }

    #[test]
    fn topping_up_continues_the_same_trials() {
        let g = genome();
        let id = Seed::new(9);
        let mut stepwise = Evaluation::new(id, &[1, 2]);
        assert_eq!(stepwise.fitness(), f64::NEG_INFINITY);
        assert_eq!(top_up(&Noisy, &mut [(&g, &mut stepwise)], 1), 2);
        assert_eq!(top_up(&Noisy, &mut [(&g, &mut stepwise)], 10), 18);
        assert_eq!(top_up(&Noisy, &mut [(&g, &mut stepwise)], 3), 0);
        let at_once = evaluate_fresh(&Noisy, &g, &[1, 2], 10, id);
        assert_eq!(stepwise, at_once);
    }

    #[test]
    fn only_newcomers_above_the_threshold_get_re_trials() {
        let g = genome();
        let params = EaParams {
            retrial_threshold: 150.0,
            ..EaParams::default()
        };
        let mut low = Evaluation::new(Seed::new(1), &[0, 1]);
        let mut high = Evaluation::new(Seed::new(2), &[2]);
        let episodes = evaluate(&Noisy, &params, &mut [(&g, &mut low), (&g, &mut high)]);
        assert_eq!((low.min_trials(), high.min_trials()), (1, 10));
        assert_eq!(episodes, 2 + 10);
        assert!(low.fitness() < 150.0 && high.fitness() > 150.0);
    }
}
