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
//! - [`synthetic`]: a cheap task with easy and hard instances, for tests and benchmarks.
//!
//! Every random draw comes from a [`Seed`] derived from the population's
//! seed by position (birth number, individual, instance, trial), and parallel results are
//! collected before they are reduced in a fixed order, so a run is the same for any number
//! of threads.

pub mod fitness;
pub mod operators;
pub mod population;
pub mod synthetic;

pub use fitness::{Evaluation, InstanceFitness};
pub use operators::{Chromosome, Operator};
pub use population::{Individual, Offspring, Population, PopulationError, Termination};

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
}

/// The island a gene came from, carried along by crossovers for later analysis.
pub type IslandTag = u16;

/// The target fitness of the paper's runs: an island, or a population, stops when one of its
/// individuals exceeds it. \[paper\]
pub const PAPER_TARGET_FITNESS: f64 = 325.0;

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
    /// Relative frequencies of the operators. [paper: 2:2:1:1:1:1]
    pub operator_weights: OperatorWeights,
    /// Biased weight mutation: probability that each weight changes. [paper: 0.1]
    pub weight_mutation_probability: f64,
    /// Biased weight and nodes mutation: a weight changes by uniform(-r, r). [paper: 0.3]
    pub weight_mutation_range: f64,
    /// Node existence mutation: probability of removing the node rather than activating it
    /// fully. [paper: 0.95]
    pub node_removal_probability: f64,
    /// Connectivity mutation: probability that each presence bit flips. [paper: 0.1]
    pub connectivity_flip_probability: f64,
    /// Initial individuals: probability that a gene is present. [paper: 0.5]
    pub initial_presence_probability: f64,
    /// Initial individuals: weights are uniform(-r, r). [paper: 1]
    pub initial_weight_range: f64,
    /// Parents are the fittest of this many members drawn at random. [paper: 2]
    pub tournament_size: usize,
    /// A newborn replaces the most similar of this many members drawn at random, never the
    /// best. [paper: 3]
    pub crowding_factor: usize,
    /// An individual whose first-trial fitness exceeds this is re-evaluated over
    /// `retrials` trials per instance. [paper: 250]
    pub retrial_threshold: f64,
    /// Trials per instance above the threshold. [paper: 10]
    pub retrials: u32,
    /// Trials per instance of the population's best individual. [paper: 100]
    pub best_trials: u32,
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
            retrial_threshold: 250.0,
            retrials: 10,
            best_trials: 100,
        }
    }
}

/// A parameter out of range: its key, its value and what it must be.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{key} = {value}: {expected}")]
pub struct ParamError {
    pub key: &'static str,
    pub value: String,
    pub expected: &'static str,
}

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
                value.is_finite() && value > 0.0,
                "must be a positive finite number",
            )
        };
        let at_least_one = |key, value: u64| check(key, value, value >= 1, "must be at least 1");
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
        at_least_one("tournament_size", self.tournament_size as u64)?;
        at_least_one("crowding_factor", self.crowding_factor as u64)?;
        check(
            "retrial_threshold",
            self.retrial_threshold,
            !self.retrial_threshold.is_nan(),
            "must be a number",
        )?;
        at_least_one("retrials", self.retrials.into())?;
        at_least_one("best_trials", self.best_trials.into())
    }
}

fn check(
    key: &'static str,
    value: impl ToString,
    ok: bool,
    expected: &'static str,
) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError {
            key,
            value: value.to_string(),
            expected,
        })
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
            "weight_mutation_range = 0: must be a positive finite number"
        );
        assert_eq!(
            bad(|p| p.crowding_factor = 0),
            "crowding_factor = 0: must be at least 1"
        );
        assert_eq!(
            bad(|p| p.best_trials = 0),
            "best_trials = 0: must be at least 1"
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
}
