//! A steady-state population on a set of instances (SPEC 9), stepped one birth at a time.
//!
//! A birth: one operator drawn by weight; parents by the EA's [`Selection`] (the paper's
//! tournament, or an instance-aware method); the child (the better of two
//! for a crossover) evaluated by the re-trial rule; then it replaces, by crowding, the most
//! similar of a few members drawn at random, never the best (by the EA's [`Replacement`]:
//! always, or only if fitter). After any change the best
//! member is topped up to `best_trials` trials, and if that costs it its place, the new best
//! is topped up too, until the best has all its trials: stop tests and reports read means
//! over the trials the paper prescribes.
//!
//! # Seeds
//!
//! From the population's seed `S`, by position:
//! - initial member `i`: genome from `S/0/i/0`, trials from `S/0/i/1`;
//! - the `c`-th child made: selection and operator from `S/1/c/0`, trials of its one or two
//!   children from `S/1/c/1` and `S/1/c/2`;
//! - the `b`-th birth (insertion): crowding draws from `S/2/b`;
//! - the `a`-th arrival (an individual evaluated afresh on this population's instances, at a
//!   merge or when inserted from elsewhere): trials from `S/3/a`;
//! - with down-sampled lexicase, the cases of initial member `i` from `S/4/0/i`, and of the
//!   `c`-th child made (both children of a crossover) from `S/4/1/c`.
//!
//! # Down-sampling
//!
//! With down-sampled lexicase, members are evaluated on different cases, and their means
//! over them do not compare: one sampled on an easy case looks fitter than one sampled on a
//! hard one. So the population ranks its members (for its best, and [`Population::ranked`])
//! by their *standing*: the mean over a member's cases of its fitness there less the
//! population's mean there, plus the mean of those case means \[default\]. For a member
//! evaluated on every case, its standing is its fitness. The best is topped up to
//! `best_trials` on its own cases, as the paper tops up its best. (Topping it up on every
//! case instead was tried, and dropped: a standing from one trial on one case is noisy, new
//! bests come often, and the top-ups took nearly the whole budget, 442 births in 120,000
//! episodes; see docs/COMPARISON.md.) Without down-sampling every member is evaluated on
//! every case and the standing is the fitness: nothing is computed.

use super::fitness::{self, Evaluation};
use super::operators::{Chromosome, Operator};
use super::selection::{CaseTable, Selection};
use super::{EaParams, IslandTag, ParamError, Replacement, Task};
use crate::network::{Genome, GenomeError, Topology};
use crate::seed::{Rng, Seed};
use rand::RngExt;
use serde::{Deserialize, Serialize};

const INITIAL: u64 = 0;
const CHILD: u64 = 1;
const REPLACEMENT: u64 = 2;
const ARRIVAL: u64 = 3;
const SAMPLE: u64 = 4;

/// A member of a population: a chromosome and its evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Individual {
    chromosome: Chromosome,
    evaluation: Evaluation,
}

impl Individual {
    /// An individual not evaluated yet; a population evaluates it when it is inserted.
    pub fn new(chromosome: Chromosome) -> Self {
        Individual {
            chromosome,
            evaluation: Evaluation::new(Seed::new(0), &[]),
        }
    }

    /// An individual with its evaluation (trials may be run on it later).
    pub(crate) fn evaluated(chromosome: Chromosome, evaluation: Evaluation) -> Self {
        Individual {
            chromosome,
            evaluation,
        }
    }

    /// Its genome, and its evaluation to run trials on.
    pub(crate) fn parts_mut(&mut self) -> (&Genome, &mut Evaluation) {
        (self.chromosome.genome(), &mut self.evaluation)
    }

    pub fn chromosome(&self) -> &Chromosome {
        &self.chromosome
    }

    pub fn genome(&self) -> &Genome {
        self.chromosome.genome()
    }

    pub fn evaluation(&self) -> &Evaluation {
        &self.evaluation
    }

    /// The overall fitness on the instances it was evaluated on.
    pub fn fitness(&self) -> f64 {
        self.evaluation.fitness()
    }

    pub fn into_chromosome(self) -> Chromosome {
        self.chromosome
    }
}

/// A child made and evaluated, not yet in the population.
#[derive(Clone, Debug)]
pub struct Offspring {
    pub individual: Individual,
    pub operator: Operator,
}

/// Why [`Population::run`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The best individual's fitness exceeds the target.
    TargetReached,
    /// The births allowed have been made.
    BirthBudget,
    /// The episodes allowed have been spent: the run stops before the first birth that would
    /// start at or past them, so it ends at most one birth's episodes past its budget.
    EpisodeBudget,
}

/// When [`Population::run_until`] stops: the first of these reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// Births made by this call.
    pub max_births: u64,
    /// The best individual's fitness exceeds this.
    pub target: f64,
    /// The population's episodes since it was made, its initial evaluation included.
    pub max_episodes: u64,
}

/// A population that cannot be built, or an individual it cannot take.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PopulationError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error(transparent)]
    Genome(#[from] GenomeError),
    #[error("population size = {0}: must be 2 to {max}", max = super::MAX_POPULATION)]
    Size(usize),
    #[error("instances = []: must name at least one instance")]
    NoInstances,
    #[error("instances: {instance}: the task has instances 0 to {}", .count.saturating_sub(1))]
    UnknownInstance { instance: usize, count: usize },
    #[error("instances: {0} appears twice")]
    DuplicateInstance(usize),
    #[error("topology {found:?} differs from the population's {expected:?}")]
    Topology { expected: Topology, found: Topology },
}

/// A population evolving on a set of the task's instances.
pub struct Population<'a, T: Task + ?Sized> {
    task: &'a T,
    params: &'a EaParams,
    topology: Topology,
    instances: Vec<usize>,
    members: Vec<Individual>,
    best: usize,
    seed: Seed,
    children: u64,
    births: u64,
    arrivals: u64,
    episodes: u64,
}

/// What parent selection reads of the population: nothing for the tournament, the case
/// table (and each case's epsilon) for lexicase, the shared fitness for fitness sharing.
enum Selector {
    Tournament,
    Lexicase { table: CaseTable, epsilon: Vec<f64> },
    Sharing(Vec<f64>),
}

/// `k` distinct indices below `n` (all of them if `k >= n`), by Floyd's algorithm.
/// Membership is looked up in the list for the paper's few draws, in a set beyond
/// `LIST_LOOKUP` (a tournament may be as large as the population); the draws are the same.
fn sample_distinct(n: usize, k: usize, rng: &mut Rng) -> Vec<usize> {
    const LIST_LOOKUP: usize = 32;
    let k = k.min(n);
    let mut chosen = Vec::with_capacity(k);
    let mut seen = std::collections::HashSet::new();
    for j in n - k..n {
        let t = rng.random_range(0..=j);
        let taken = if k <= LIST_LOOKUP {
            chosen.contains(&t)
        } else {
            !seen.insert(t)
        };
        let pick = if taken { j } else { t };
        if taken && k > LIST_LOOKUP {
            seen.insert(j);
        }
        chosen.push(pick);
    }
    chosen
}

/// The fittest of `candidates`, the first on ties; `None` if there are none.
fn fittest(members: &[Individual], candidates: impl Iterator<Item = usize>) -> Option<usize> {
    first_max_by(candidates, |&i| members[i].fitness())
}

/// Births by `step` until the first rule of `stop` is met, in its order: `best`'s value
/// above the target, the births made by this call, `episodes` reached; `observer` sees `s`
/// after each birth. The driver loop of populations and archives alike.
pub(crate) fn drive<S>(
    s: &mut S,
    stop: Stop,
    best: impl Fn(&S) -> f64,
    episodes: impl Fn(&S) -> u64,
    mut step: impl FnMut(&mut S),
    mut observer: impl FnMut(&S),
) -> Termination {
    let mut births = 0;
    loop {
        if best(s) > stop.target {
            return Termination::TargetReached;
        }
        if births >= stop.max_births {
            return Termination::BirthBudget;
        }
        if episodes(s) >= stop.max_episodes {
            return Termination::EpisodeBudget;
        }
        step(s);
        births += 1;
        observer(s);
    }
}

/// The first of `items` whose `key` is the largest (in the total order of `f64`); `None` if
/// there are none.
pub(crate) fn first_max_by<T>(
    items: impl Iterator<Item = T>,
    key: impl Fn(&T) -> f64,
) -> Option<T> {
    items.reduce(|best, x| {
        if key(&x).total_cmp(&key(&best)).is_gt() {
            x
        } else {
            best
        }
    })
}

/// The index of the largest of `values`, the first on ties; `None` if there are none.
pub(crate) fn first_max(values: impl Iterator<Item = f64>) -> Option<usize> {
    first_max_by(values.enumerate(), |&(_, v)| v).map(|(i, _)| i)
}

impl<'a, T: Task + ?Sized> Population<'a, T> {
    /// `size` random individuals, evaluated on `instances`, their genes tagged `tag`.
    pub fn random(
        task: &'a T,
        params: &'a EaParams,
        topology: Topology,
        instances: &[usize],
        size: usize,
        tag: IslandTag,
        seed: Seed,
    ) -> Result<Self, PopulationError> {
        params.validate()?;
        let instances = checked_instances(task, instances)?;
        if !(2..=super::MAX_POPULATION).contains(&size) {
            return Err(PopulationError::Size(size));
        }
        let members = (0..size as u64)
            .map(|i| {
                let place = seed.path(&[INITIAL, i]);
                let chromosome =
                    Chromosome::random(topology, params, tag, &mut place.child(0).rng())?;
                let cases = cases(params, &instances, seed.path(&[SAMPLE, INITIAL, i]));
                Ok(Individual {
                    chromosome,
                    evaluation: Evaluation::new(place.child(1), &cases),
                })
            })
            .collect::<Result<Vec<_>, GenomeError>>()?;
        Ok(Population::evaluated(
            task, params, topology, instances, members, seed, 0,
        ))
    }

    /// A population of `individuals`, all evaluated afresh on `instances`: the merge of the
    /// island protocol.
    pub fn from_individuals(
        task: &'a T,
        params: &'a EaParams,
        instances: &[usize],
        individuals: Vec<Individual>,
        seed: Seed,
    ) -> Result<Self, PopulationError> {
        params.validate()?;
        let instances = checked_instances(task, instances)?;
        let (Some(first), true) = (individuals.first(), individuals.len() >= 2) else {
            return Err(PopulationError::Size(individuals.len()));
        };
        let topology = *first.genome().topology();
        if let Some(other) = individuals
            .iter()
            .find(|i| i.genome().topology() != &topology)
        {
            return Err(PopulationError::Topology {
                expected: topology,
                found: *other.genome().topology(),
            });
        }
        let arrivals = individuals.len() as u64;
        let members = individuals
            .into_iter()
            .zip(0..)
            .map(|(i, a)| Individual {
                chromosome: i.chromosome,
                evaluation: Evaluation::new(seed.path(&[ARRIVAL, a]), &instances),
            })
            .collect();
        Ok(Population::evaluated(
            task, params, topology, instances, members, seed, arrivals,
        ))
    }

    fn evaluated(
        task: &'a T,
        params: &'a EaParams,
        topology: Topology,
        instances: Vec<usize>,
        mut members: Vec<Individual>,
        seed: Seed,
        arrivals: u64,
    ) -> Self {
        let mut batch: Vec<(&Genome, &mut Evaluation)> =
            members.iter_mut().map(Individual::parts_mut).collect();
        let episodes = fitness::evaluate(task, params, &mut batch);
        let mut population = Population {
            task,
            params,
            topology,
            instances,
            members,
            best: 0,
            seed,
            children: 0,
            births: 0,
            arrivals,
            episodes,
        };
        population.settle_best();
        population
    }

    /// Finds the best member and tops it up to `best_trials`, until the best has them all.
    /// Ends: each round tops up a different member, and a topped-up member stays so.
    fn settle_best(&mut self) {
        loop {
            let standing = self.standing();
            let best = match &standing {
                Some(s) => first_max(s.iter().copied()),
                None => fittest(&self.members, 0..self.members.len()),
            };
            let Some(best) = best else {
                return;
            };
            self.best = best;
            let m = &mut self.members[best];
            if m.evaluation.min_trials() >= self.params.best_trials {
                return;
            }
            let mut batch = [(m.chromosome.genome(), &mut m.evaluation)];
            self.episodes += fitness::top_up(self.task, &mut batch, self.params.best_trials);
        }
    }

    /// Every member's standing (see the module docs), when members may be evaluated on
    /// different cases; `None` when each is evaluated on every case.
    fn standing(&self) -> Option<Vec<f64>> {
        self.params.selection.sample(self.instances.len())?;
        Some(CaseTable::new(&self.members, &self.instances).standing())
    }

    /// Tournament selection: the fittest of `tournament_size` distinct members drawn at
    /// random, the first drawn on ties.
    fn tournament(&self, rng: &mut Rng) -> usize {
        let drawn = sample_distinct(self.members.len(), self.params.tournament_size, rng);
        fittest(&self.members, drawn.into_iter()).unwrap_or(self.best)
    }

    /// What parent selection reads of the population, found once for a child's parents.
    fn selector(&self) -> Selector {
        let table = || CaseTable::new(&self.members, &self.instances);
        match self.params.selection {
            Selection::Tournament => Selector::Tournament,
            Selection::Lexicase | Selection::DownSampledLexicase { .. } => Selector::Lexicase {
                table: table(),
                epsilon: vec![0.0; self.instances.len()],
            },
            Selection::EpsilonLexicase => {
                let table = table();
                let epsilon = table.mad();
                Selector::Lexicase { table, epsilon }
            }
            Selection::FitnessSharing => Selector::Sharing(table().shared()),
        }
    }

    /// A parent, by the EA's selection (see [`super::selection`]) as `selector` found it.
    fn pick(&self, selector: &Selector, rng: &mut Rng) -> usize {
        match selector {
            Selector::Tournament => self.tournament(rng),
            Selector::Lexicase { table, epsilon } => table.lexicase(epsilon, rng),
            Selector::Sharing(shared) => {
                let drawn = sample_distinct(self.members.len(), self.params.tournament_size, rng);
                first_max_by(drawn.into_iter(), |&i| shared[i]).unwrap_or(self.best)
            }
        }
    }

    /// A parent, by the EA's selection.
    #[cfg(test)]
    fn select(&self, rng: &mut Rng) -> usize {
        self.pick(&self.selector(), rng)
    }

    /// Makes and evaluates one child: an operator drawn by weight, parents by the EA's
    /// selection;
    /// of a crossover's two children, the better (the first on ties). The child is not
    /// inserted: see [`Population::insert`].
    pub fn make_child(&mut self) -> Offspring {
        let child = self.children;
        let place = self.seed.path(&[CHILD, child]);
        self.children += 1;
        let mut rng = place.child(0).rng();
        let operator = Operator::choose(&self.params.operator_weights, &mut rng);
        let selector = self.selector();
        let first = &self.members[self.pick(&selector, &mut rng)].chromosome;
        let second = |rng: &mut Rng| &self.members[self.pick(&selector, rng)].chromosome;
        let chromosomes = operator.breed(first, second, self.params, &mut rng);
        // A crossover's two children share their cases, so that the better of them is.
        let cases = cases(
            self.params,
            &self.instances,
            self.seed.path(&[SAMPLE, CHILD, child]),
        );
        let (individual, episodes) =
            better_child(self.task, self.params, chromosomes, place, &cases);
        self.episodes += episodes;
        Offspring {
            individual,
            operator,
        }
    }

    /// Inserts an individual by crowding: it replaces the member nearest to it by genotype
    /// distance among `crowding_factor` members drawn at random, the best excluded (with
    /// [`Replacement::IfFitter`], only if it is fitter than that member). One birth. An individual not evaluated on exactly this population's instances (from
    /// another island, or never evaluated) is first evaluated afresh on them.
    pub fn insert(&mut self, individual: Individual) -> Result<(), PopulationError> {
        let found = *individual.genome().topology();
        if found != self.topology {
            return Err(PopulationError::Topology {
                expected: self.topology,
                found,
            });
        }
        let mut individual = individual;
        if !individual.evaluation.covers(&self.instances) {
            let identity = self.seed.path(&[ARRIVAL, self.arrivals]);
            self.arrivals += 1;
            individual.evaluation = Evaluation::new(identity, &self.instances);
            let mut batch = [(individual.chromosome.genome(), &mut individual.evaluation)];
            self.episodes += fitness::evaluate(self.task, self.params, &mut batch);
        }
        self.replace(individual);
        Ok(())
    }

    fn replace(&mut self, newcomer: Individual) {
        let mut rng = self.seed.path(&[REPLACEMENT, self.births]).rng();
        let n = self.members.len();
        // Draw among the n - 1 others and skip over the best.
        let drawn = sample_distinct(n - 1, self.params.crowding_factor, &mut rng)
            .into_iter()
            .map(|i| if i >= self.best { i + 1 } else { i });
        let canonical = newcomer.genome().canonical();
        let distance = |i: usize| canonical.weight_distance(&self.members[i].genome().canonical());
        let victim = drawn
            .map(|i| (i, distance(i)))
            .reduce(|a, b| if b.1 < a.1 { b } else { a })
            .map_or(self.best, |(i, _)| i);
        self.births += 1;
        let enters = match self.params.replacement {
            Replacement::Always => true,
            Replacement::IfFitter => newcomer.fitness() > self.members[victim].fitness(),
        };
        if enters {
            self.members[victim] = newcomer;
            self.settle_best();
        }
    }

    /// One birth: [`Population::make_child`], then insertion. Returns the operator used.
    pub fn step(&mut self) -> Operator {
        let Offspring {
            individual,
            operator,
        } = self.make_child();
        self.replace(individual);
        operator
    }

    /// Births until the best individual's fitness exceeds `target` or `max_births` births
    /// have been made by this call; `observer` sees the population after each birth.
    pub fn run(
        &mut self,
        max_births: u64,
        target: f64,
        observer: impl FnMut(&Self),
    ) -> Termination {
        let stop = Stop {
            max_births,
            target,
            max_episodes: u64::MAX,
        };
        self.run_until(stop, observer)
    }

    /// Births until the first rule of `stop` is met; `observer` sees the population after
    /// each birth.
    pub fn run_until(&mut self, stop: Stop, observer: impl FnMut(&Self)) -> Termination {
        drive(
            self,
            stop,
            |p| p.best().fitness(),
            |p| p.episodes,
            |p| {
                p.step();
            },
            observer,
        )
    }

    /// The best member, with its `best_trials` trials.
    pub fn best(&self) -> &Individual {
        &self.members[self.best]
    }

    pub fn members(&self) -> &[Individual] {
        &self.members
    }

    /// The members from the fittest down (by standing, with down-sampling), in member order
    /// on ties.
    pub fn ranked(&self) -> Vec<&Individual> {
        let Some(standing) = self.standing() else {
            let mut ranked: Vec<&Individual> = self.members.iter().collect();
            ranked.sort_by(|a, b| b.fitness().total_cmp(&a.fitness()));
            return ranked;
        };
        let mut order: Vec<usize> = (0..self.members.len()).collect();
        order.sort_by(|&a, &b| standing[b].total_cmp(&standing[a]));
        order.into_iter().map(|i| &self.members[i]).collect()
    }

    /// The instances this population is evaluated on, in increasing order.
    pub fn instances(&self) -> &[usize] {
        &self.instances
    }

    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Children made here by [`Population::make_child`], whether they entered this
    /// population, another one, or none.
    pub fn children(&self) -> u64 {
        self.children
    }

    /// Individuals that entered the population since it was made.
    pub fn births(&self) -> u64 {
        self.births
    }

    /// Episodes run by this population, every trial of every evaluation included.
    pub fn episodes(&self) -> u64 {
        self.episodes
    }
}

/// Of `chromosomes` (a mutation's child, or a crossover's two), each evaluated on `cases` by
/// the re-trial rule, the `i`-th's trials seeded from `place/i` (from 1): the better, the
/// first on ties, and the episodes run.
pub(crate) fn better_child<T: Task + ?Sized>(
    task: &T,
    params: &EaParams,
    chromosomes: Vec<Chromosome>,
    place: Seed,
    cases: &[usize],
) -> (Individual, u64) {
    let mut children: Vec<Individual> = chromosomes
        .into_iter()
        .zip(1..)
        .map(|(chromosome, i)| Individual {
            chromosome,
            evaluation: Evaluation::new(place.child(i), cases),
        })
        .collect();
    let mut batch: Vec<(&Genome, &mut Evaluation)> =
        children.iter_mut().map(Individual::parts_mut).collect();
    let episodes = fitness::evaluate(task, params, &mut batch);
    let pick = fittest(&children, 0..children.len()).unwrap_or(0);
    (children.swap_remove(pick), episodes)
}

/// The cases a new member is evaluated on: all of `instances`, or a down-sample drawn from
/// `sample` (in increasing order).
fn cases(params: &EaParams, instances: &[usize], sample: Seed) -> Vec<usize> {
    match params.selection.sample(instances.len()) {
        Some(k) => {
            let mut picked = sample_distinct(instances.len(), k, &mut sample.rng());
            picked.sort_unstable();
            picked.into_iter().map(|i| instances[i]).collect()
        }
        None => instances.to_vec(),
    }
}

/// The instances sorted, or why they cannot be used.
pub(super) fn checked_instances<T: Task + ?Sized>(
    task: &T,
    instances: &[usize],
) -> Result<Vec<usize>, PopulationError> {
    let mut sorted = instances.to_vec();
    sorted.sort_unstable();
    if sorted.is_empty() {
        return Err(PopulationError::NoInstances);
    }
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(PopulationError::DuplicateInstance(w[0]));
    }
    let count = task.instances();
    match sorted.iter().find(|&&k| k >= count) {
        Some(&instance) => Err(PopulationError::UnknownInstance { instance, count }),
        None => Ok(sorted),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::operators::Mutation;
    use crate::evolve::synthetic::Synthetic;
    use std::sync::atomic::{AtomicU64, Ordering};

    const ALL: [usize; 4] = [0, 1, 2, 3];

    fn population<'a>(
        params: &'a EaParams,
        instances: &[usize],
        size: usize,
        tag: IslandTag,
        seed: u64,
    ) -> Population<'a, Synthetic> {
        Population::random(
            &Synthetic,
            params,
            Topology::default(),
            instances,
            size,
            tag,
            Seed::new(seed),
        )
        .unwrap()
    }

    fn mean_fitness<T: Task>(p: &Population<T>) -> f64 {
        p.members().iter().map(Individual::fitness).sum::<f64>() / p.members().len() as f64
    }

    /// Everything a run produced, bit for bit (`Debug` prints `f64`s exactly).
    fn fingerprint<T: Task>(p: &Population<T>, history: &[(u64, f64)]) -> String {
        format!(
            "{:?} {} {} {} {history:?}",
            p.members(),
            p.best,
            p.births(),
            p.episodes()
        )
    }

    fn evolve(seed: u64, births: u64) -> String {
        evolve_selecting(Selection::Tournament, seed, births)
    }

    fn evolve_selecting(selection: Selection, seed: u64, births: u64) -> String {
        let params = EaParams {
            selection,
            ..EaParams::default()
        };
        let mut p = population(&params, &ALL, 20, 0, seed);
        let mut history = Vec::new();
        p.run(births, f64::INFINITY, |p| {
            history.push((p.births(), p.best().fitness()))
        });
        fingerprint(&p, &history)
    }

    #[test]
    fn the_ea_improves_fitness_well_beyond_the_initial_population() {
        let params = EaParams::default();
        let mut p = population(&params, &ALL, 30, 0, 11);
        let (best, mean) = (p.best().fitness(), mean_fitness(&p));
        let termination = p.run(400, f64::INFINITY, |_| {});
        assert_eq!(termination, Termination::BirthBudget);
        assert_eq!(p.births(), 400);
        // Going straight ahead, which the easy instances reward, scores 325.
        assert!(
            p.best().fitness() > 350.0,
            "{best} -> {}",
            p.best().fitness()
        );
        assert!(
            p.best().fitness() > best + 30.0,
            "{best} -> {}",
            p.best().fitness()
        );
        assert!(
            mean_fitness(&p) > mean + 80.0,
            "{mean} -> {}",
            mean_fitness(&p)
        );
    }

    #[test]
    fn a_run_is_a_function_of_its_seed() {
        assert_eq!(evolve(5, 60), evolve(5, 60));
        assert_ne!(evolve(5, 60), evolve(6, 60));
    }

    /// A golden run: records name seeds and must stay reproducible, so any change to the
    /// seed paths, the operators or the generator shows here.
    #[test]
    fn a_fixed_run_is_stable_across_versions() {
        let params = EaParams::default();
        let mut p = population(&params, &ALL, 12, 0, 2001);
        p.run(40, f64::INFINITY, |_| {});
        let digest = (p.best().fitness().to_bits(), p.episodes());
        assert_eq!(digest, GOLDEN_RUN);
    }
    /// The best fitness's bits (312.0325) and the episodes: IEEE arithmetic only (the motor
    /// commands' steps were found once, with [`crate::math`]'s `exp`), the same bits on every
    /// platform.
    const GOLDEN_RUN: (u64, u64) = (4_644_196_949_983_515_116, 1880);

    const SELECTIONS: [Selection; 6] = [
        Selection::Tournament,
        Selection::Lexicase,
        Selection::EpsilonLexicase,
        Selection::DownSampledLexicase { cases: 1 },
        Selection::DownSampledLexicase { cases: 3 },
        Selection::FitnessSharing,
    ];

    #[test]
    fn one_and_four_threads_give_identical_runs() {
        for selection in SELECTIONS {
            let run = |threads| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| evolve_selecting(selection, 8, 120))
            };
            assert_eq!(run(1), run(4), "{selection:?}");
        }
    }

    #[test]
    fn every_selection_learns_the_synthetic_task() {
        for selection in SELECTIONS {
            let params = EaParams {
                selection,
                ..EaParams::default()
            };
            let mut p = population(&params, &ALL, 30, 0, 11);
            let before = mean_fitness(&p);
            p.run(400, f64::INFINITY, |_| {});
            assert!(
                mean_fitness(&p) > before + 40.0,
                "{selection:?}: {before} -> {}",
                mean_fitness(&p)
            );
        }
    }

    /// Every ordering of the cases, as permutations of `0..n`.
    fn orderings(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![vec![]];
        }
        let mut all = Vec::new();
        for rest in orderings(n - 1) {
            for at in 0..=rest.len() {
                let mut o = rest.clone();
                o.insert(at, n - 1);
                all.push(o);
            }
        }
        all
    }

    #[test]
    fn lexicase_with_every_case_ordering_picks_the_specialist_of_the_first_case() {
        let params = EaParams {
            selection: Selection::Lexicase,
            ..EaParams::default()
        };
        let p = population(&params, &ALL, 40, 0, 21);
        let table = CaseTable::new(&p.members, &p.instances);
        let specialist = |case: usize| {
            (0..p.members.len())
                .max_by(|&a, &b| {
                    let on = |m: usize| p.members[m].evaluation().per_instance().nth(case);
                    on(a).unwrap().fitness.total_cmp(&on(b).unwrap().fitness)
                })
                .unwrap()
        };
        let orders = orderings(4);
        assert_eq!(orders.len(), 24);
        for order in &orders {
            let pool = table.lexicase_in_order(order, &[0.0; 4]);
            assert_eq!(pool, vec![specialist(order[0])], "{order:?}");
        }
        // Drawn at random, each case comes first a quarter of the time (a member may be the
        // specialist of more than one: the mirrored network pairs cases 2 and 3).
        let mut wins = std::collections::BTreeMap::new();
        let mut rng = Seed::new(5).rng();
        for _ in 0..4000 {
            *wins.entry(p.select(&mut rng)).or_insert(0u32) += 1;
        }
        let mut expected = std::collections::BTreeMap::new();
        for c in 0..4 {
            *expected.entry(specialist(c)).or_insert(0u32) += 1000;
        }
        assert_eq!(
            wins.keys().collect::<Vec<_>>(),
            expected.keys().collect::<Vec<_>>()
        );
        for (m, w) in &wins {
            assert!(w.abs_diff(expected[m]) < 150, "{wins:?} {expected:?}");
        }
    }

    #[test]
    fn epsilon_lexicase_with_epsilon_zero_is_lexicase_and_its_epsilon_widens_the_pool() {
        let lexicase = EaParams {
            selection: Selection::Lexicase,
            ..EaParams::default()
        };
        let epsilon = EaParams {
            selection: Selection::EpsilonLexicase,
            ..EaParams::default()
        };
        let mut p = population(&lexicase, &ALL, 40, 0, 22);
        let table = CaseTable::new(&p.members, &p.instances);
        let picks = |p: &Population<Synthetic>, f: &dyn Fn(&mut Rng) -> usize| {
            let _ = p;
            (0..300)
                .map(|s| f(&mut Seed::new(s).rng()))
                .collect::<Vec<_>>()
        };
        let plain = picks(&p, &|rng| p.select(rng));
        assert_eq!(plain, picks(&p, &|rng| table.lexicase(&[0.0; 4], rng)));
        let mad = table.mad();
        assert!(mad.iter().all(|&e| e > 0.0), "{mad:?}");
        p.params = &epsilon;
        let widened = picks(&p, &|rng| p.select(rng));
        assert_eq!(widened, picks(&p, &|rng| table.lexicase(&mad, rng)));
        assert_ne!(plain, widened);
    }

    #[test]
    fn down_sampling_all_cases_is_lexicase_and_fewer_cases_cost_fewer_episodes() {
        let all = Selection::DownSampledLexicase { cases: 4 };
        assert_eq!(
            evolve_selecting(all, 3, 80),
            evolve_selecting(Selection::Lexicase, 3, 80)
        );
        let spend = |selection| {
            let params = EaParams {
                selection,
                retrial_threshold: f64::INFINITY,
                best_trials: 2,
                ..EaParams::default()
            };
            let mut p = population(&params, &ALL, 20, 0, 3);
            let made = p.episodes();
            p.run(50, f64::INFINITY, |p| {
                // The best has the best's trials on its cases, and ranks first by standing.
                assert!(p.best().evaluation().min_trials() >= 2);
                assert!(std::ptr::eq(p.ranked()[0], p.best()));
            });
            let sampled: std::collections::BTreeSet<Vec<usize>> = p
                .members()
                .iter()
                .map(|m| m.evaluation().instances().collect())
                .collect();
            (p.episodes() - made, sampled)
        };
        let (two, samples) = spend(Selection::DownSampledLexicase { cases: 2 });
        let (four, all) = spend(Selection::Lexicase);
        assert!(samples.len() > 3, "the samples vary: {samples:?}");
        assert!(samples.iter().all(|c| c.len() == 2), "{samples:?}");
        assert_eq!(all.into_iter().collect::<Vec<_>>(), [ALL.to_vec()]);
        assert!(two < four, "{two} episodes on 2 cases, {four} on 4");
    }

    #[test]
    fn fitness_sharing_picks_by_the_shared_fitness() {
        let params = EaParams {
            selection: Selection::FitnessSharing,
            ..EaParams::default()
        };
        let p = population(&params, &ALL, 30, 0, 23);
        let shared = CaseTable::new(&p.members, &p.instances).shared();
        let total: f64 = shared.iter().sum();
        assert!(
            (total - 4.0).abs() < 1e-9,
            "each case shares out 1: {total}"
        );
        // A tournament of 2 on the shared fitness: in a pair, the fitter by sharing always
        // wins, though by raw fitness the other may be.
        let mut disagree = 0;
        for seed in 24..60 {
            let pair = population(&params, &ALL, 2, 0, seed);
            let shared = CaseTable::new(&pair.members, &pair.instances).shared();
            let winner = usize::from(shared[1] > shared[0]);
            let raw = usize::from(pair.members[1].fitness() > pair.members[0].fitness());
            disagree += usize::from(winner != raw);
            for s in 0..20 {
                assert_eq!(pair.select(&mut Seed::new(s).rng()), winner);
            }
        }
        assert!(disagree > 0, "sharing differs from raw fitness somewhere");
    }

    #[test]
    fn the_re_trial_rule_holds_after_every_birth() {
        let params = EaParams {
            retrial_threshold: 300.0,
            ..EaParams::default()
        };
        let mut p = population(&params, &ALL, 20, 0, 3);
        let (mut single, mut retried) = (0, 0);
        for _ in 0..150 {
            p.step();
            let best = p.best();
            assert!(best.evaluation().min_trials() >= 100);
            for m in p.members() {
                assert!(m.fitness() <= best.fitness());
                let trials: Vec<u32> = m.evaluation().per_instance().map(|f| f.trials).collect();
                assert!(trials.iter().all(|&t| t == trials[0]), "{trials:?}");
                match trials[0] {
                    1 => {
                        assert!(m.fitness() <= 300.0);
                        single += 1;
                    }
                    10 | 100 => retried += 1,
                    t => panic!("{t} trials"),
                }
            }
        }
        assert!(single > 0 && retried > 0, "{single} {retried}");
    }

    /// The synthetic task, counting its episodes.
    #[derive(Default)]
    struct Counting(AtomicU64);

    impl Task for Counting {
        fn instances(&self) -> usize {
            Synthetic.instances()
        }
        fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64 {
            self.0.fetch_add(1, Ordering::Relaxed);
            Synthetic.episode(genome, instance, seed)
        }
    }

    #[test]
    fn every_episode_is_counted() {
        let task = Counting::default();
        let params = EaParams::default();
        let t = Topology::default();
        let mut a = Population::random(&task, &params, t, &[1, 2], 10, 0, Seed::new(1)).unwrap();
        assert!(a.episodes() >= 10 * 2 + 99 * 2);
        let mut b = Population::random(&task, &params, t, &[0], 10, 1, Seed::new(2)).unwrap();
        a.run(30, f64::INFINITY, |_| {});
        let hopper = b.make_child().individual;
        a.insert(hopper).unwrap();
        let total = task.0.load(Ordering::Relaxed);
        assert_eq!(a.episodes() + b.episodes(), total);
        assert_eq!((a.births(), b.births()), (31, 0));
    }

    #[test]
    fn run_stops_at_the_target_or_the_budget() {
        let params = EaParams::default();
        let mut p = population(&params, &ALL, 10, 0, 4);
        let mut seen = Vec::new();
        assert_eq!(
            p.run(25, f64::INFINITY, |p| seen.push(p.births())),
            Termination::BirthBudget
        );
        assert_eq!(seen, (1..=25).collect::<Vec<_>>());
        let best = p.best().fitness();
        assert_eq!(p.run(25, best - 1.0, |_| {}), Termination::TargetReached);
        assert_eq!(p.births(), 25);
        // Reached as soon as the best exceeds it, which is before a budget runs out.
        let mut q = population(&params, &ALL, 10, 0, 4);
        let initial = q.best().fitness();
        assert_eq!(
            q.run(1000, initial + 5.0, |_| {}),
            Termination::TargetReached
        );
        assert!(q.best().fitness() > initial + 5.0 && q.births() < 1000);
    }

    #[test]
    fn the_episode_budget_stops_within_one_birth_of_it() {
        let params = EaParams::default();
        for budget in [0, 500, 1234, 5000] {
            let mut p = population(&params, &ALL, 10, 0, 4);
            let made = p.episodes();
            let mut seen = vec![made];
            let stop = Stop {
                max_births: 10_000,
                target: f64::INFINITY,
                max_episodes: budget,
            };
            let end = p.run_until(stop, |p| seen.push(p.episodes()));
            assert_eq!(end, Termination::EpisodeBudget, "{budget}");
            if budget <= made {
                assert_eq!(seen, [made], "no birth once the budget is spent");
                continue;
            }
            // Every birth started below the budget, and the last ended at or past it, by
            // at most one birth: two children on 4 instances re-tried, the best's top-ups.
            let last = seen.len() - 1;
            assert!(
                seen[..last].iter().all(|&e| e < budget),
                "{budget}: {seen:?}"
            );
            assert!(seen[last] >= budget, "{budget}: {seen:?}");
            assert!(seen[last] - budget <= 2 * 4 * 10 + 4 * 100 * 3, "{seen:?}");
        }
    }

    #[test]
    fn tournament_picks_the_fitter_of_two() {
        let params = EaParams::default();
        let pair = population(&params, &ALL, 2, 0, 1);
        let fitter = usize::from(pair.members[1].fitness() > pair.members[0].fitness());
        assert_ne!(pair.members[0].fitness(), pair.members[1].fitness());
        for s in 0..100 {
            assert_eq!(pair.tournament(&mut Seed::new(s).rng()), fitter);
        }
        // Among 10, the member with r worse ones wins r of the 45 possible pairs.
        let p = population(&params, &ALL, 10, 0, 2);
        let mut worse = vec![0usize; 10];
        for (i, m) in p.members().iter().enumerate() {
            worse[i] = p
                .members()
                .iter()
                .filter(|o| o.fitness() < m.fitness())
                .count();
        }
        let mut sorted = worse.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..10).collect::<Vec<_>>(), "distinct fitnesses");
        let mut wins = vec![0usize; 10];
        let mut rng = Seed::new(3).rng();
        for _ in 0..45_000 {
            wins[p.tournament(&mut rng)] += 1;
        }
        for (i, &w) in wins.iter().enumerate() {
            let expected = worse[i] * 1000;
            assert!(
                w.abs_diff(expected) <= 100 + expected / 10,
                "{wins:?} {worse:?}"
            );
        }
    }

    #[test]
    fn crowding_never_replaces_the_best() {
        let params = EaParams {
            crowding_factor: 9,
            ..EaParams::default()
        };
        let mut p = population(&params, &ALL, 10, 0, 6);
        for s in 0..40 {
            // Newcomers identical to the best: the nearest member, but never the one replaced.
            let best = p.best().clone();
            let mut twin = best.chromosome().clone();
            if s % 2 == 0 {
                Mutation::BiasedWeight.apply(twin.genome_mut(), &params, &mut Seed::new(s).rng());
            }
            p.insert(Individual::new(twin)).unwrap();
            assert!(p.members().contains(&best), "birth {s} replaced the best");
        }
        assert_eq!(p.births(), 40);
    }

    #[test]
    fn crowding_replaces_the_nearest_member_drawn() {
        let params = EaParams {
            crowding_factor: 9,
            ..EaParams::default()
        };
        let mut p = population(&params, &ALL, 10, 0, 7);
        let best = p.best;
        for j in (0..10).filter(|&j| j != best) {
            let twin = twin_of(&p.members[j]);
            let before = p.members.clone();
            p.insert(twin.clone()).unwrap();
            for (i, (old, new)) in before.iter().zip(&p.members).enumerate() {
                if i == j {
                    assert_eq!(new.genome(), twin.genome());
                } else {
                    assert_eq!(old.genome(), new.genome(), "member {i} replaced, not {j}");
                }
            }
        }
    }

    /// A copy of `member`, its evaluation too, differing only in an absent gene's weight: at
    /// distance 0 from it, and another genome.
    fn twin_of(member: &Individual) -> Individual {
        let mut twin = member.clone();
        let absent = twin
            .genome()
            .genes()
            .iter()
            .position(|g| !g.present)
            .unwrap();
        twin.chromosome.genome_mut().genes_mut()[absent].weight += 1.0;
        twin
    }

    #[test]
    fn crowding_if_fitter_drops_a_newborn_no_fitter_than_the_nearest() {
        let params = EaParams {
            crowding_factor: 9,
            replacement: Replacement::IfFitter,
            ..EaParams::default()
        };
        let mut p = population(&params, &ALL, 10, 0, 7);
        let fitness = |p: &Population<Synthetic>, i: usize| p.members[i].fitness();
        let weakest = (0..10)
            .min_by(|&a, &b| fitness(&p, a).total_cmp(&fitness(&p, b)))
            .unwrap();
        assert!(fitness(&p, weakest) < fitness(&p, p.best));
        let before = p.members.clone();
        // As fit as the member it is nearest: dropped, and its birth counted.
        let mut twin = twin_of(&p.members[weakest]);
        p.insert(twin.clone()).unwrap();
        assert_eq!(p.members, before);
        assert_eq!(p.births(), 1);
        // As fit as the best: it takes the weakest's place, and nothing else changes.
        twin.evaluation = p.members[p.best].evaluation.clone();
        p.insert(twin.clone()).unwrap();
        assert_eq!(p.births(), 2);
        for (i, (old, new)) in before.iter().zip(&p.members).enumerate() {
            if i == weakest {
                assert_eq!(new.genome(), twin.genome());
            } else {
                assert_eq!(old, new, "member {i} changed");
            }
        }
    }

    #[test]
    fn births_follow_the_operator_mix() {
        let params = EaParams::default();
        let mut p = population(&params, &ALL, 10, 0, 9);
        let mut counts = [0u32; 6];
        for _ in 0..800 {
            let o = p.step();
            counts[Operator::ALL.iter().position(|&x| x == o).unwrap()] += 1;
        }
        for (&count, expected) in counts.iter().zip([2.0, 2.0, 1.0, 1.0, 1.0, 1.0]) {
            let share = f64::from(count) / 800.0;
            assert!((share - expected / 8.0).abs() < 0.05, "{counts:?}");
        }
    }

    #[test]
    fn newcomers_from_elsewhere_are_evaluated_afresh_on_this_populations_instances() {
        let params = EaParams::default();
        let mut island = population(&params, &[2], 10, 2, 1);
        let mut main = population(&params, &ALL, 10, 9, 2);
        assert_eq!(
            island.best().evaluation().instances().collect::<Vec<_>>(),
            [2]
        );
        let hopper = island.make_child().individual;
        main.insert(hopper.clone()).unwrap();
        let arrived = main
            .members()
            .iter()
            .find(|m| m.chromosome() == hopper.chromosome())
            .expect("the hopper entered");
        assert_eq!(arrived.evaluation().instances().collect::<Vec<_>>(), ALL);
        assert!(arrived.chromosome().tags().iter().all(|&t| t == 2));
        assert_eq!((island.births(), island.children()), (0, 1));
        let other = Topology {
            hidden: 3,
            ..Topology::default()
        };
        let stranger = Chromosome::random(other, &params, 0, &mut Seed::new(1).rng()).unwrap();
        assert!(matches!(
            main.insert(Individual::new(stranger)),
            Err(PopulationError::Topology { .. })
        ));
    }

    #[test]
    fn a_merged_population_is_re_evaluated_and_mixes_the_islands_genes() {
        let params = EaParams::default();
        let islands: Vec<_> = (0..4u16)
            .map(|k| {
                let mut p = population(&params, &[usize::from(k)], 8, k, u64::from(k));
                p.run(20, f64::INFINITY, |_| {});
                p
            })
            .collect();
        let best: Vec<Individual> = islands
            .iter()
            .flat_map(|p| p.ranked().into_iter().take(4).cloned())
            .collect();
        let mut merged =
            Population::from_individuals(&Synthetic, &params, &ALL, best.clone(), Seed::new(10))
                .unwrap();
        for (m, old) in merged.members().iter().zip(&best) {
            assert_eq!(m.chromosome(), old.chromosome());
            assert_eq!(m.evaluation().instances().collect::<Vec<_>>(), ALL);
            assert_ne!(m.evaluation().identity(), old.evaluation().identity());
        }
        merged.run(150, f64::INFINITY, |_| {});
        let mixed = merged
            .members()
            .iter()
            .filter(|m| {
                m.chromosome()
                    .tags()
                    .iter()
                    .any(|&t| t != m.chromosome().tags()[0])
            })
            .count();
        assert!(mixed > 0, "crossovers pass island tags along");
    }

    #[test]
    fn bad_populations_are_refused_by_name() {
        let params = EaParams::default();
        let t = Topology::default();
        let make = |instances: &[usize], size| {
            Population::random(&Synthetic, &params, t, instances, size, 0, Seed::new(0))
                .err()
                .map(|e| e.to_string())
        };
        assert_eq!(
            make(&ALL, 1).unwrap(),
            "population size = 1: must be 2 to 100000"
        );
        assert_eq!(
            make(&ALL, 3_000_000_000).unwrap(),
            "population size = 3000000000: must be 2 to 100000"
        );
        assert_eq!(
            make(&[], 5).unwrap(),
            "instances = []: must name at least one instance"
        );
        assert_eq!(
            make(&[1, 4], 5).unwrap(),
            "instances: 4: the task has instances 0 to 3"
        );
        assert_eq!(make(&[2, 1, 2], 5).unwrap(), "instances: 2 appears twice");
        assert_eq!(make(&[3, 1], 5), None);
        let bad = EaParams {
            tournament_size: 0,
            ..EaParams::default()
        };
        let err = Population::random(&Synthetic, &bad, t, &ALL, 5, 0, Seed::new(0)).err();
        assert_eq!(
            err.unwrap().to_string(),
            "tournament_size = 0: must be at least 1"
        );
        let huge = Topology {
            hidden: 1 << 40,
            ..t
        };
        let err = Population::random(&Synthetic, &params, huge, &ALL, 5, 0, Seed::new(0)).err();
        assert_eq!(
            err.unwrap().to_string(),
            "topology: hidden = 1099511627776: must be between 1 and 32"
        );
        let none = Population::from_individuals(&Synthetic, &params, &ALL, vec![], Seed::new(0));
        assert_eq!(none.err(), Some(PopulationError::Size(0)));
    }

    #[test]
    fn sample_distinct_draws_distinct_indices_uniformly() {
        // Large draws (a set for lookups) are distinct and cover everything when k = n.
        let mut all = sample_distinct(5000, 5000, &mut Seed::new(2).rng());
        all.sort_unstable();
        assert_eq!(all, (0..5000).collect::<Vec<_>>());
        let some = sample_distinct(5000, 100, &mut Seed::new(3).rng());
        let distinct: std::collections::HashSet<_> = some.iter().collect();
        assert_eq!(distinct.len(), 100);
        // The set gives the draws of Floyd's algorithm with a list, exactly.
        let by_list = |n: usize, k: usize, rng: &mut Rng| {
            let mut chosen: Vec<usize> = Vec::new();
            for j in n - k..n {
                let t = rng.random_range(0..=j);
                chosen.push(if chosen.contains(&t) { j } else { t });
            }
            chosen
        };
        for (n, k, seed) in [(5000, 100, 3), (200, 200, 4), (90, 40, 5)] {
            let set = sample_distinct(n, k, &mut Seed::new(seed).rng());
            assert_eq!(set, by_list(n, k, &mut Seed::new(seed).rng()), "{n} {k}");
        }
        let mut rng = Seed::new(1).rng();
        let mut counts = [0u32; 6];
        for _ in 0..6000 {
            let s = sample_distinct(6, 3, &mut rng);
            assert_eq!(s.len(), 3);
            assert!(s.iter().all(|&i| i < 6));
            assert!(s[0] != s[1] && s[1] != s[2] && s[0] != s[2]);
            s.iter().for_each(|&i| counts[i] += 1);
        }
        assert!(
            counts.iter().all(|&c| (2800..3200).contains(&c)),
            "{counts:?}"
        );
        assert_eq!(sample_distinct(2, 5, &mut rng).len(), 2);
    }
}
