//! Multi-task MAP-Elites (Mouret and Maguire 2020): an archive of one elite per instance,
//! each the best found on that instance alone.
//!
//! The paper's operators and evaluation rule, in an archive instead of a population
//! \[default, our adaptation of the method to this EA\]:
//! - `initial` random individuals, individual `j` evaluated on the archive's `j mod n`-th
//!   instance (of `n`), so that every instance gets candidates; each enters its instance's
//!   slot if it beats the elite there.
//! - A birth: an instance drawn uniformly; an operator drawn by weight; the first parent is
//!   that instance's elite (a random elite while its slot is empty), a crossover's second
//!   parent any elite drawn uniformly, so that what one instance learnt reaches the others;
//!   the child (the better of a crossover's two) is evaluated on the drawn instance alone by
//!   the re-trial rule, and replaces the elite there if it is fitter, once topped up to the
//!   EA's `best_trials` (each elite is the best on its instance, and the paper gives its best
//!   that many trials).
//!
//! Elites' fitnesses are each on their own instance and are not comparable with a
//! generalist's: a run's champion is chosen from the elites by a fresh evaluation on every
//! instance (see `protocol::Champion`).
//!
//! # Seeds
//!
//! From the archive's seed `S`: initial individual `j`: genome from `S/0/j/0`, trials from
//! `S/0/j/1`; the `b`-th birth: instance, operator and parents from `S/1/b/0`, trials of its
//! one or two children from `S/1/b/1` and `S/1/b/2`.

use super::fitness::{self, Evaluation};
use super::operators::{Chromosome, Operator};
use super::population::{Individual, PopulationError, Termination, better_child, drive};
use super::{EaParams, InstanceFitness, Stop, Task};
use crate::network::{Genome, Topology};
use crate::seed::{Rng, Seed};
use rand::RngExt;

const INITIAL: u64 = 0;
const BIRTH: u64 = 1;

/// One elite per instance, improved one birth at a time.
pub struct Archive<'a, T: Task + ?Sized> {
    task: &'a T,
    params: &'a EaParams,
    instances: Vec<usize>,
    elites: Vec<Option<Individual>>,
    seed: Seed,
    births: u64,
    improvements: u64,
    episodes: u64,
}

impl<'a, T: Task + ?Sized> Archive<'a, T> {
    /// An archive on `instances`, filled from `initial` random individuals.
    pub fn random(
        task: &'a T,
        params: &'a EaParams,
        topology: Topology,
        instances: &[usize],
        initial: usize,
        seed: Seed,
    ) -> Result<Self, PopulationError> {
        params.validate()?;
        let instances = super::population::checked_instances(task, instances)?;
        if !(1..=super::MAX_POPULATION).contains(&initial) {
            return Err(PopulationError::Size(initial));
        }
        let mut archive = Archive {
            task,
            params,
            elites: vec![None; instances.len()],
            instances,
            seed,
            births: 0,
            improvements: 0,
            episodes: 0,
        };
        let mut made = (0..initial as u64)
            .map(|j| {
                let place = seed.path(&[INITIAL, j]);
                let chromosome =
                    Chromosome::random(topology, params, 0, &mut place.child(0).rng())?;
                let slot = j as usize % archive.instances.len();
                let evaluation = Evaluation::new(place.child(1), &[archive.instances[slot]]);
                Ok((slot, Individual::evaluated(chromosome, evaluation)))
            })
            .collect::<Result<Vec<_>, crate::network::GenomeError>>()?;
        let mut batch: Vec<(&Genome, &mut Evaluation)> =
            made.iter_mut().map(|(_, i)| i.parts_mut()).collect();
        archive.episodes = fitness::evaluate(task, params, &mut batch);
        for (slot, individual) in made {
            archive.offer(slot, individual);
        }
        Ok(archive)
    }

    /// Puts `individual` in `slot` if it beats the elite there; whether it did. One that
    /// would is first topped up to `best_trials`, as the paper's best is, and enters only if
    /// it still beats the elite: an elite's fitness is a mean over `best_trials` trials.
    fn offer(&mut self, slot: usize, mut individual: Individual) -> bool {
        let beats = |elite: &Option<Individual>, i: &Individual| {
            elite.as_ref().is_none_or(|e| i.fitness() > e.fitness())
        };
        if !beats(&self.elites[slot], &individual) {
            return false;
        }
        let mut batch = [individual.parts_mut()];
        self.episodes += fitness::top_up(self.task, &mut batch, self.params.best_trials);
        let better = beats(&self.elites[slot], &individual);
        if better {
            self.elites[slot] = Some(individual);
        }
        better
    }

    /// A filled slot drawn uniformly.
    fn any_elite(&self, rng: &mut Rng) -> &Individual {
        let filled: Vec<&Individual> = self.elites.iter().flatten().collect();
        filled[rng.random_range(0..filled.len())]
    }

    /// One birth (see the module docs).
    pub fn step(&mut self) {
        let place = self.seed.path(&[BIRTH, self.births]);
        self.births += 1;
        let mut rng = place.child(0).rng();
        let slot = rng.random_range(0..self.instances.len());
        let operator = Operator::choose(&self.params.operator_weights, &mut rng);
        let first = match &self.elites[slot] {
            Some(e) => e,
            None => self.any_elite(&mut rng),
        };
        let second = |rng: &mut Rng| self.any_elite(rng).chromosome();
        let chromosomes = operator.breed(first.chromosome(), second, self.params, &mut rng);
        let instance = [self.instances[slot]];
        let (child, episodes) = better_child(self.task, self.params, chromosomes, place, &instance);
        self.episodes += episodes;
        if self.offer(slot, child) {
            self.improvements += 1;
        }
    }

    /// Births until `stop.max_births` by this call or `stop.max_episodes` episodes of the
    /// archive's (the target is not used: an elite's fitness is on one instance);
    /// `observer` sees the archive after each birth.
    pub fn run_until(&mut self, stop: Stop, observer: impl FnMut(&Self)) -> Termination {
        let untargeted = Stop {
            target: f64::INFINITY,
            ..stop
        };
        drive(
            self,
            untargeted,
            |_| f64::NEG_INFINITY,
            |a| a.episodes,
            Archive::step,
            observer,
        )
    }

    /// The elites, the fittest first by their own fitness (slot order on ties).
    pub fn ranked(&self) -> Vec<&Individual> {
        let mut ranked: Vec<&Individual> = self.elites.iter().flatten().collect();
        ranked.sort_by(|a, b| b.fitness().total_cmp(&a.fitness()));
        ranked
    }

    /// Each instance's elite's fitness there (slots not filled yet are left out).
    pub fn elites(&self) -> Vec<InstanceFitness> {
        self.elites
            .iter()
            .flatten()
            .flat_map(|e| e.evaluation().per_instance())
            .collect()
    }

    /// The mean over filled slots of their elites' fitness: what a controller that switched
    /// to each instance's elite would score, not one controller's fitness.
    pub fn mean_elite_fitness(&self) -> f64 {
        let elites = self.elites();
        elites.iter().map(|f| f.fitness).sum::<f64>() / elites.len().max(1) as f64
    }

    pub fn instances(&self) -> &[usize] {
        &self.instances
    }

    pub fn births(&self) -> u64 {
        self.births
    }

    /// Births whose child replaced an elite (or filled an empty slot).
    pub fn improvements(&self) -> u64 {
        self.improvements
    }

    /// Episodes run by the archive, its initial evaluation included.
    pub fn episodes(&self) -> u64 {
        self.episodes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::synthetic::Synthetic;

    fn archive(params: &EaParams, initial: usize, seed: u64) -> Archive<'_, Synthetic> {
        let t = Topology::default();
        Archive::random(
            &Synthetic,
            params,
            t,
            &[0, 1, 2, 3],
            initial,
            Seed::new(seed),
        )
        .unwrap()
    }

    fn fingerprint(a: &Archive<Synthetic>) -> String {
        format!("{:?} {} {}", a.elites, a.births, a.episodes)
    }

    #[test]
    fn the_archive_keeps_the_best_found_on_each_task() {
        let params = EaParams::default();
        let mut a = archive(&params, 12, 1);
        assert_eq!(a.elites().len(), 4, "every task gets an elite at the start");
        let mut previous = a.elites();
        let mut improved = 0;
        for _ in 0..300 {
            let before = a.improvements();
            a.step();
            let now = a.elites();
            for (p, n) in previous.iter().zip(&now) {
                assert_eq!(p.instance, n.instance);
                assert!(
                    n.fitness >= p.fitness,
                    "an elite was replaced by a worse one"
                );
            }
            improved += usize::from(now != previous);
            assert_eq!(a.improvements() - before, u64::from(now != previous));
            previous = now;
        }
        assert!(improved > 5, "{improved}");
        // Each elite was evaluated on its task alone, with the best's trials.
        for (slot, e) in a.elites.iter().enumerate() {
            let e = e.as_ref().unwrap();
            assert_eq!(e.evaluation().instances().collect::<Vec<_>>(), [slot]);
            assert_eq!(e.evaluation().min_trials(), params.best_trials);
        }
        // The ranking is by the elites' own fitness.
        let ranked: Vec<f64> = a.ranked().iter().map(|e| e.fitness()).collect();
        assert!(ranked.windows(2).all(|w| w[0] >= w[1]), "{ranked:?}");
    }

    #[test]
    fn the_archive_is_a_function_of_its_seed_for_any_thread_count() {
        let params = EaParams::default();
        let run = |threads: usize, seed: u64| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut a = archive(&params, 8, seed);
                    for _ in 0..60 {
                        a.step();
                    }
                    fingerprint(&a)
                })
        };
        assert_eq!(run(1, 3), run(4, 3));
        assert_ne!(run(1, 3), run(1, 4));
    }

    #[test]
    fn the_archive_stops_on_its_budgets_and_counts_every_episode() {
        let params = EaParams::default();
        let mut a = archive(&params, 4, 2);
        let made = a.episodes();
        assert!(made >= 4, "{made}");
        let mut seen = Vec::new();
        let stop = Stop {
            max_births: 1000,
            target: f64::NEG_INFINITY,
            max_episodes: made + 200,
        };
        assert_eq!(
            a.run_until(stop, |a| seen.push(a.episodes())),
            Termination::EpisodeBudget
        );
        assert!(a.episodes() >= made + 200 && seen[seen.len() - 2] < made + 200);
        let stop = Stop {
            max_births: 5,
            target: f64::NEG_INFINITY,
            max_episodes: u64::MAX,
        };
        let births = a.births();
        assert_eq!(a.run_until(stop, |_| {}), Termination::BirthBudget);
        assert_eq!(a.births(), births + 5);
        // A slot left empty at the start is filled by the first birth drawn there.
        let mut sparse = archive(&params, 1, 5);
        assert_eq!(sparse.elites().len(), 1);
        for _ in 0..40 {
            sparse.step();
        }
        assert_eq!(sparse.elites().len(), 4);
    }
}
