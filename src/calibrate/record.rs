//! A search's record, as `calibration.json` holds it: the [`Plan`] it ran by, every
//! [`Candidate`] with the columns it scored, and the [`Calibration`] that holds them and
//! names the best.
//!
//! Plain data, written as it is: renaming a field changes the record format, and the
//! committed records (`calibration/*.json`) must still read (unknown fields are refused). A
//! record's candidates are in the order of their index, generation after generation; its
//! `best` is the first candidate of the least objective.

use super::method::Method;
use crate::khepera::WorldParams;
use serde::{Deserialize, Serialize};

/// How a search runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Standard runs per candidate (at least 16, to estimate column B).
    pub runs: u32,
    /// CMA-ES generations, each of the default population for the dimension.
    pub generations: u32,
    /// The search's seed (CMA-ES's sampling) and the runs' experiment seed.
    pub seed: u64,
}

/// One candidate and how it scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    pub index: u32,
    pub generation: u32,
    /// CMA-ES's point: one coordinate per dimension of the method's space, its range 0 to 1
    /// before folding.
    pub coordinates: Vec<f64>,
    /// The searched parameters, in the order of the method's space, folded and rounded.
    pub point: Vec<f64>,
    pub world: WorldParams,
    /// Column A, positions 0 to 8.
    pub column_a: Vec<f64>,
    /// Column B, positions 0 to 8 (not kept by the second calibration's records).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub column_b: Vec<f64>,
    /// The mean over runs of the 9-position mean.
    pub overall: f64,
    pub objective: f64,
    /// Positions within two of the paper's sds of its column A.
    pub within_two_sd: usize,
    /// Spearman's rank correlation of column A with the paper's.
    pub rank_correlation: Option<f64>,
}

/// A whole search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    pub method: String,
    pub plan: Plan,
    /// CMA-ES's population: candidates per generation.
    pub population: u32,
    pub candidates: Vec<Candidate>,
    /// The index of the best candidate.
    pub best: u32,
}

/// A search's record: as far as it has gone.
impl Calibration {
    pub(super) fn new(method: Method, plan: &Plan) -> Self {
        Calibration {
            method: method.name().to_owned(),
            plan: *plan,
            population: method.population(),
            candidates: Vec::new(),
            best: 0,
        }
    }

    /// Record a scored candidate, and whether it is the best so far.
    pub(super) fn push(&mut self, candidate: Candidate) {
        let better = self
            .candidates
            .get(self.best as usize)
            .is_none_or(|b| candidate.objective < b.objective);
        if better {
            self.best = candidate.index;
        }
        self.candidates.push(candidate);
    }

    /// The best candidate so far.
    pub fn best(&self) -> Option<&Candidate> {
        self.candidates.get(self.best as usize)
    }

    /// The search the record is of, if this build knows it.
    pub fn method(&self) -> Option<Method> {
        Method::named(&self.method)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_random_search_is_kept_and_the_cmaes_searchs_best_is_the_default_world() {
        // The random search of an earlier version: its record, kept whole.
        let record: serde_json::Value =
            serde_json::from_str(include_str!("../../calibration/random-search.json")).unwrap();
        assert_eq!(record["candidates"].as_array().map(Vec::len), Some(36));
        let cmaes: Calibration =
            serde_json::from_str(include_str!("../../calibration/cmaes-search.json")).unwrap();
        assert_eq!(cmaes.best().unwrap().world, WorldParams::default());
    }
}
