//! The steady-state evolutionary algorithm of the paper (Elegance; SPEC 7 and 9). It knows
//! nothing of robots: it sees a problem through [`Task`], the fitness of one episode of a
//! genome on one instance.
//!
//! - [`operators`]: the six genetic operators on a [`Chromosome`] (a genome and the island each
//!   gene came from).
//! - [`fitness`]: evaluation with re-trials against noise, counted in episodes.
//! - [`population`]: a population you can step one birth at a time: tournament selection,
//!   one operator per birth, crowding replacement with elitism, and a driver loop ending with
//!   a [`Termination`].
//! - [`map_elites`]: multi-task MAP-Elites, an archive of one elite per instance.
//! - [`selection`]: parent selection, the paper's tournament and instance-aware methods.
//! - [`synthetic`]: a cheap task with easy and hard instances, for tests and benchmarks.
//!
//! Every random draw comes from a [`Seed`] derived from the population's
//! seed by position (birth number, individual, instance, trial), and parallel results are
//! collected before they are reduced in a fixed order, so a run is the same for any number
//! of threads.

pub mod fitness;
pub mod map_elites;
pub mod operators;
pub mod population;
pub mod selection;
pub mod synthetic;

pub use fitness::{Evaluation, InstanceFitness};
pub use operators::{Chromosome, Operator};
pub use population::{Individual, Offspring, Population, PopulationError, Stop, Termination};
pub use selection::Selection;

use crate::network::Genome;
use crate::seed::Seed;
use serde::{Deserialize, Serialize};

/// A problem the EA can learn: a set of instances, and the fitness of one episode.
pub trait Task: Sync {
    /// Number of instances; they are numbered `0..instances()`.
    fn instances(&self) -> usize;

    /// The fitness of one episode of `genome` on `instance`, higher is better. All its
    /// randomness must come from `seed`, and it must be finite.
    fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64;

    /// How many episodes of one genome [`Task::episodes`] runs side by side at best: the EA
    /// hands it up to this many at once. 1 by default.
    fn lanes(&self) -> usize {
        1
    }

    /// The fitnesses of several episodes of `genome`, `out[i]` for `(instance, seed) =
    /// episodes[i]`: each exactly what [`Task::episode`] gives. A task that runs episodes
    /// side by side (box pushing) does so here; by default they run one at a time.
    fn episodes(&self, genome: &Genome, episodes: &[(usize, Seed)], out: &mut [f64]) {
        for (fitness, &(instance, seed)) in out.iter_mut().zip(episodes) {
            *fitness = self.episode(genome, instance, seed);
        }
    }
}

/// The island a gene came from, carried along by crossovers for later analysis.
pub type IslandTag = u16;

/// The target fitness of the paper's runs: an island, or a population, stops when one of its
/// individuals exceeds it. \[paper\]
pub const PAPER_TARGET_FITNESS: f64 = 325.0;

/// The largest population the EA takes: far beyond the paper's 90 (and 25 an island), and
/// small enough for its members to fit in memory. \[default\]
pub const MAX_POPULATION: usize = 100_000;

/// The most trials of one individual per instance (re-trials, the best's, a final
/// evaluation): the paper's largest is 100. \[default\]
pub const MAX_TRIALS: u32 = 100_000;

/// The widest weight range, initial or of a mutation: the paper's are 1 and 0.3. A weight
/// moves by at most this per mutation, so weights stay finite in any run that fits in
/// time. \[default\]
pub const MAX_WEIGHT_RANGE: f64 = 1.0e6;

/// The largest relative frequency of an operator (their sum must fit the draw). \[default\]
pub const MAX_OPERATOR_WEIGHT: u32 = 1_000_000;

/// Relative frequencies of the six operators; one is drawn per birth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorWeights {
    /// [paper: 2, "selected twice as often as the others"]
    pub uniform_crossover: u32,
    /// [paper: 2]
    pub biased_weight_mutation: u32,
    /// [paper: 1]
    pub biased_nodes_mutation: u32,
    /// [paper: 1]
    pub nodes_crossover: u32,
    /// [paper: 1]
    pub node_existence_mutation: u32,
    /// [paper: 1]
    pub connectivity_mutation: u32,
}

impl Default for OperatorWeights {
    fn default() -> Self {
        OperatorWeights {
            uniform_crossover: 2,
            biased_weight_mutation: 2,
            biased_nodes_mutation: 1,
            nodes_crossover: 1,
            node_existence_mutation: 1,
            connectivity_mutation: 1,
        }
    }
}

/// The EA's parameters. The default is the paper's settings, field by field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EaParams {
    /// Relative frequencies of the operators, each 0 to [`MAX_OPERATOR_WEIGHT`], one at
    /// least positive. [paper: 2:2:1:1:1:1]
    pub operator_weights: OperatorWeights,
    /// Biased weight mutation: probability that each weight changes. [paper: 0.1]
    pub weight_mutation_probability: f64,
    /// Biased weight and nodes mutation: a weight changes by uniform(-r, r), r in
    /// (0, [`MAX_WEIGHT_RANGE`]]. [paper: 0.3]
    pub weight_mutation_range: f64,
    /// Node existence mutation: probability of removing the node rather than activating it
    /// fully. [paper: 0.95]
    pub node_removal_probability: f64,
    /// Connectivity mutation: probability that each presence bit flips. [paper: 0.1]
    pub connectivity_flip_probability: f64,
    /// Initial individuals: probability that a gene is present. [paper: 0.5]
    pub initial_presence_probability: f64,
    /// Initial individuals: weights are uniform(-r, r), r in (0, [`MAX_WEIGHT_RANGE`]].
    /// [paper: 1]
    pub initial_weight_range: f64,
    /// Parents are the fittest of this many members drawn at random: 1 to the population.
    /// [paper: 2]
    pub tournament_size: usize,
    /// A newborn replaces the most similar of this many members drawn at random, never the
    /// best: 1 to the population less one. [paper: 3]
    pub crowding_factor: usize,
    /// Whether the newborn always takes the most similar member's place. [unpublished: the
    /// paper says only "crowding with a factor of 3"] A file may leave it out: it is then
    /// [`Replacement::Always`], and a record written with it does not name it.
    #[serde(default, skip_serializing_if = "Replacement::is_always")]
    pub replacement: Replacement,
    /// An individual whose first-trial fitness exceeds this is re-evaluated over
    /// `retrials` trials per instance. [paper: 250]
    pub retrial_threshold: f64,
    /// Trials per instance above the threshold: 1 to [`MAX_TRIALS`]. [paper: 10]
    pub retrials: u32,
    /// Trials per instance of the population's best individual: 1 to [`MAX_TRIALS`].
    /// [paper: 100]
    pub best_trials: u32,
    /// How parents are chosen. [paper: tournament, of `tournament_size`] A file may leave it
    /// out: it is then the paper's tournament.
    #[serde(default)]
    pub selection: Selection,
}

impl Default for EaParams {
    fn default() -> Self {
        EaParams {
            operator_weights: OperatorWeights::default(),
            weight_mutation_probability: 0.1,
            weight_mutation_range: 0.3,
            node_removal_probability: 0.95,
            connectivity_flip_probability: 0.1,
            initial_presence_probability: 0.5,
            initial_weight_range: 1.0,
            tournament_size: 2,
            crowding_factor: 3,
            replacement: Replacement::Always,
            retrial_threshold: 250.0,
            retrials: 10,
            best_trials: 100,
            selection: Selection::Tournament,
        }
    }
}

/// How crowding treats the member it picks, the most similar of those drawn: two readings of
/// the paper's "crowding with a factor of 3", which does not say.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Replacement {
    /// The newborn takes its place, whatever their fitness (De Jong's crowding, 1975).
    /// \[default\]
    #[default]
    Always,
    /// The newborn takes its place only if it is fitter; otherwise the newborn is dropped,
    /// and its birth still counts (the replacement rule of Mahfoud's deterministic crowding,
    /// 1992). It compares overall fitness, so it refuses down-sampled lexicase, whose members
    /// are evaluated on different cases.
    IfFitter,
}

impl Replacement {
    fn is_always(&self) -> bool {
        *self == Replacement::Always
    }

    /// The name a file writes.
    pub fn name(&self) -> &'static str {
        match self {
            Replacement::Always => "always",
            Replacement::IfFitter => "if-fitter",
        }
    }
}

pub use crate::param::ParamError;

impl EaParams {
    /// Checks every parameter, so that nothing in the EA can fail or panic afterwards.
    pub fn validate(&self) -> Result<(), ParamError> {
        let probability = |key, value: f64| {
            check(
                key,
                value,
                (0.0..=1.0).contains(&value),
                "must be a probability in [0, 1]",
            )
        };
        let range = |key, value: f64| {
            check(
                key,
                value,
                value > 0.0 && value <= MAX_WEIGHT_RANGE,
                format!("must be more than 0 and at most {MAX_WEIGHT_RANGE:e}"),
            )
        };
        let at_least_one = |key, value: u64| check(key, value, value >= 1, "must be at least 1");
        let trials = |key, value: u32| {
            check(
                key,
                value,
                (1..=MAX_TRIALS).contains(&value),
                format!("must be 1 to {MAX_TRIALS}"),
            )
        };
        let w = &self.operator_weights;
        let weights = [
            w.uniform_crossover,
            w.biased_weight_mutation,
            w.biased_nodes_mutation,
            w.nodes_crossover,
            w.node_existence_mutation,
            w.connectivity_mutation,
        ];
        check(
            "operator_weights",
            weights.map(|w| w.to_string()).join(":"),
            weights.iter().any(|&w| w > 0),
            "at least one weight must be positive",
        )?;
        check(
            "operator_weights",
            weights.map(|w| w.to_string()).join(":"),
            weights.iter().all(|&w| w <= MAX_OPERATOR_WEIGHT),
            format!("each weight must be at most {MAX_OPERATOR_WEIGHT}"),
        )?;
        probability(
            "weight_mutation_probability",
            self.weight_mutation_probability,
        )?;
        range("weight_mutation_range", self.weight_mutation_range)?;
        probability("node_removal_probability", self.node_removal_probability)?;
        probability(
            "connectivity_flip_probability",
            self.connectivity_flip_probability,
        )?;
        probability(
            "initial_presence_probability",
            self.initial_presence_probability,
        )?;
        range("initial_weight_range", self.initial_weight_range)?;
        for (key, size) in [
            ("tournament_size", self.tournament_size),
            ("crowding_factor", self.crowding_factor),
        ] {
            at_least_one(key, size as u64)?;
            check(
                key,
                size,
                size <= MAX_POPULATION,
                format!("must be at most {MAX_POPULATION}, the largest population"),
            )?;
        }
        check(
            "retrial_threshold",
            self.retrial_threshold,
            !self.retrial_threshold.is_nan(),
            "must be a number",
        )?;
        trials("retrials", self.retrials)?;
        trials("best_trials", self.best_trials)?;
        if self.replacement == Replacement::IfFitter {
            check(
                "replacement",
                self.replacement.name(),
                !matches!(self.selection, Selection::DownSampledLexicase { .. }),
                "compares overall fitness, which down-sampled lexicase's members do not share",
            )?;
        }
        self.selection.validate()
    }
}

fn check(
    key: &str,
    value: impl std::fmt::Display,
    ok: bool,
    expected: impl Into<String>,
) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(key, value, expected))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_settings_are_valid_and_bad_ones_are_named() {
        assert_eq!(EaParams::default().validate(), Ok(()));
        let bad = |edit: fn(&mut EaParams)| {
            let mut p = EaParams::default();
            edit(&mut p);
            p.validate().unwrap_err().to_string()
        };
        assert_eq!(
            bad(|p| p.weight_mutation_probability = 1.5),
            "weight_mutation_probability = 1.5: must be a probability in [0, 1]"
        );
        assert_eq!(
            bad(|p| p.node_removal_probability = f64::NAN),
            "node_removal_probability = NaN: must be a probability in [0, 1]"
        );
        assert_eq!(
            bad(|p| p.weight_mutation_range = 0.0),
            "weight_mutation_range = 0: must be more than 0 and at most 1e6"
        );
        // Ranges the operators could not draw from, or that would let weights overflow.
        for huge in [1.0e7, f64::MAX, f64::INFINITY, f64::NAN] {
            let p = EaParams {
                initial_weight_range: huge,
                ..EaParams::default()
            };
            assert_eq!(p.validate().unwrap_err().key, "initial_weight_range");
        }
        assert!(bad(|p| p.weight_mutation_range = f64::MAX).starts_with("weight_mutation_range"));
        assert_eq!(
            bad(|p| p.retrials = 1_000_000_000),
            "retrials = 1000000000: must be 1 to 100000"
        );
        assert!(bad(|p| p.tournament_size = usize::MAX).starts_with("tournament_size"));
        assert!(bad(|p| p.operator_weights.nodes_crossover = u32::MAX).contains("at most 1000000"));
        assert_eq!(
            bad(|p| p.crowding_factor = 0),
            "crowding_factor = 0: must be at least 1"
        );
        assert_eq!(
            bad(|p| p.best_trials = 0),
            "best_trials = 0: must be 1 to 100000"
        );
        assert_eq!(
            bad(|p| p.operator_weights = OperatorWeights {
                uniform_crossover: 0,
                biased_weight_mutation: 0,
                biased_nodes_mutation: 0,
                nodes_crossover: 0,
                node_existence_mutation: 0,
                connectivity_mutation: 0,
            }),
            "operator_weights = 0:0:0:0:0:0: at least one weight must be positive"
        );
        assert!(
            EaParams {
                retrial_threshold: f64::INFINITY,
                ..EaParams::default()
            }
            .validate()
            .is_ok()
        );
    }

    #[test]
    fn params_round_trip_and_a_misspelt_key_is_refused() {
        let p = EaParams::default();
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<EaParams>(&json).unwrap(), p);
        let misspelt = json.replace("crowding_factor", "crowding_factr");
        let err = serde_json::from_str::<EaParams>(&misspelt)
            .unwrap_err()
            .to_string();
        assert!(err.contains("crowding_factr"), "{err}");
        let missing = json.replace("\"retrials\":10,", "");
        assert!(serde_json::from_str::<EaParams>(&missing).is_err());
    }

    #[test]
    fn the_replacement_reading_is_named_only_when_it_is_not_the_default() {
        let json = serde_json::to_string(&EaParams::default()).unwrap();
        assert!(!json.contains("replacement"), "{json}");
        let if_fitter = json.replacen('{', "{\"replacement\":\"if-fitter\",", 1);
        let p = serde_json::from_str::<EaParams>(&if_fitter).unwrap();
        assert_eq!(p.replacement, Replacement::IfFitter);
        assert!(
            serde_json::to_string(&p)
                .unwrap()
                .contains("\"replacement\":\"if-fitter\"")
        );
        let unknown = json.replacen('{', "{\"replacement\":\"sometimes\",", 1);
        let err = serde_json::from_str::<EaParams>(&unknown)
            .unwrap_err()
            .to_string();
        assert!(err.contains("sometimes"), "{err}");
        let down_sampled = EaParams {
            replacement: Replacement::IfFitter,
            selection: Selection::DownSampledLexicase { cases: 3 },
            ..EaParams::default()
        };
        assert_eq!(
            down_sampled.validate().unwrap_err().to_string(),
            "replacement = if-fitter: compares overall fitness, which down-sampled lexicase's \
             members do not share"
        );
    }
}
