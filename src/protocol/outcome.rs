//! What a run reports and returns: its [`Progress`] as it goes, its fitness history
//! ([`HistoryRow`], by [`Phase`]), and at the end a [`RunOutcome`], whose [`Detail`] holds
//! what its protocol adds: phase 1 and the merge, the seed phase, or the archive.
//!
//! Plain data. The protocols' parts of an outcome, and the champion's, are written into
//! records as they are, so renaming a field changes the record format. [`ranks`] is the
//! order they record: by fitness, member order on ties.

use super::champion::ChampionOutcome;
use super::probe::Probe;
use crate::evolve::{Evaluation, Individual, InstanceFitness, Termination};
use serde::{Deserialize, Serialize};

/// A run's progress so far: births and episodes, every phase and island included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    pub births: u64,
    pub episodes: u64,
}

/// The phase a population evolves in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The standard protocol, or the seeded protocol after its seed phase.
    Standard,
    /// The seeded protocol's population on the hard position.
    Seed,
    /// The islands.
    Phase1,
    /// The merged population.
    Phase2,
    /// A MAP-Elites archive.
    MapElites,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Standard => "standard",
            Phase::Seed => "seed",
            Phase::Phase1 => "phase1",
            Phase::Phase2 => "phase2",
            Phase::MapElites => "map_elites",
        }
    }
}

/// One point of a run's fitness history: a population after a birth (or at its start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryRow {
    pub phase: Phase,
    /// The island in phase 1; 0 otherwise.
    pub population: usize,
    /// Births into this population so far.
    pub births: u64,
    /// Episodes of the whole run so far.
    pub episodes: u64,
    /// The population's best fitness (a mean over its `best_trials`); of a MAP-Elites
    /// archive, the mean of its elites' fitness, each on its own position.
    pub best_fitness: f64,
    /// The mean fitness of its members (of an archive, as `best_fitness`).
    pub mean_fitness: f64,
}

/// One island at the end of phase 1, and what it gave the merge. Records keep it as it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IslandOutcome {
    /// Its index among the arm's islands.
    pub island: usize,
    pub positions: Vec<usize>,
    pub termination: Termination,
    /// New individuals it generated (its budget counts these).
    pub children: u64,
    /// Individuals that entered it: its own newborns that stayed, and immigrants.
    pub births: u64,
    pub emigrants: u64,
    pub immigrants: u64,
    pub episodes: u64,
    /// Its best at the end of phase 1, on its own positions (a mean over `best_trials`;
    /// Table 1, column C), and on each of them (`best_per_position` before record version 4).
    pub best_fitness: f64,
    #[serde(alias = "best_per_position")]
    pub best_per_instance: Vec<InstanceFitness>,
    /// That same individual after the merge's re-evaluation on phase 2's positions.
    pub best_after_merge: f64,
    /// The best, after the merge's re-evaluation, of the individuals it contributed (column D).
    pub contributed_best: f64,
    /// The best rank, after the merge's re-evaluation, of the individuals it contributed.
    pub contributed_top_rank: usize,
    /// Column D with every merged member given at least [`MERGE_CHECK_TRIALS`] trials a
    /// position: the best of the individuals it contributed by that measure.
    pub contributed_best_checked: f64,
}

/// An individual of the merged population: where it came from, and how it fared when the
/// merge re-evaluated it on phase 2's positions. Records keep it as it is.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergedMember {
    /// The island it was taken from.
    pub island: usize,
    /// Its rank on that island, 0 the best.
    pub island_rank: usize,
    /// Its fitness there, on the island's positions.
    pub island_fitness: f64,
    /// Its fitness after the merge's re-evaluation.
    pub fitness: f64,
    /// Trials per position of that re-evaluation.
    pub trials: u32,
    /// Its rank in the merged population after re-evaluation, 0 the best.
    pub rank: usize,
    /// Its fitness on phase 2's positions with at least [`MERGE_CHECK_TRIALS`] trials on
    /// each, measured on a copy for the report (column D's second reading).
    pub fitness_checked: f64,
}

/// After the merge, every merged member's fitness is also measured with at least this many
/// trials per position, so that column D compares like with like: the merge itself gives 1
/// trial a position, 10 above the re-trial threshold and 100 to the best, and the best of an
/// island's members by one lucky trial is not the best by ten. [default: the paper's 10
/// re-trials] The measure is taken on copies of the members' evaluations, for the report
/// only: phase 2 starts from the members as the merge evaluated them, as in the paper, and
/// its episodes are counted apart from the run's (a trial's seed is fixed by the individual,
/// position and trial number, so the run's own draws are untouched; the check's trials are
/// the ones the run would draw if it later gave that member more trials). The count is fixed,
/// not the EA's `retrials`: with more re-trials than this, some members have more trials than
/// the check gives the rest. D stays a maximum over noisy means.
pub const MERGE_CHECK_TRIALS: u32 = 10;

/// What the island protocol adds to an outcome: phase 1 and the merge. Records keep it as
/// it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IslandsOutcome {
    pub islands: Vec<IslandOutcome>,
    /// The merged population in member order: each island's best first, island by island.
    pub merged: Vec<MergedMember>,
    pub phase2_births: u64,
    /// Episodes of the merge's check ([`MERGE_CHECK_TRIALS`]), beside the run's own.
    pub check_episodes: u64,
    /// The adaptive protocol's probe, which chose the islands' positions (absent from the
    /// records of other protocols).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub probe: Option<Probe>,
}

/// What the seeded protocol adds to an outcome. Records keep it as it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeededOutcome {
    /// The positions the seed population evolved on.
    pub seed_positions: Vec<usize>,
    pub seed_termination: Termination,
    pub seed_births: u64,
    pub seed_episodes: u64,
    /// The seed population's best on its own positions.
    pub seed_fitness: f64,
    /// The same individual re-evaluated in the main population, and its rank there.
    pub seed_fitness_after_insertion: f64,
    pub seed_rank_after_insertion: usize,
}

/// What multi-task MAP-Elites adds to an outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapElitesOutcome {
    /// Each position's elite at the end, its fitness there.
    pub elites: Vec<InstanceFitness>,
    /// Births whose child replaced an elite.
    pub improvements: u64,
}

/// The protocol-specific part of an outcome.
#[derive(Clone, Debug, PartialEq)]
pub enum Detail {
    Standard,
    Islands(IslandsOutcome),
    Seeded(SeededOutcome),
    MapElites(MapElitesOutcome),
}

/// Everything a run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Why the last phase stopped.
    pub termination: Termination,
    /// Births of every phase and island.
    pub births: u64,
    /// Episodes of evolution, every phase and island, every trial included.
    pub episodes: u64,
    /// The run's champion, with the EA's evaluation of it: the final population's best, or
    /// the one chosen by the setup's [`Champion`] rule.
    ///
    /// [`Champion`]: crate::protocol::Champion
    pub best: Individual,
    /// How the champion was chosen, if by the setup's rule.
    pub champion: Option<ChampionOutcome>,
    /// The positions the final population evolved on.
    pub evolved_on: Vec<usize>,
    /// The best's fresh evaluation on every position of the task, `final_trials` each.
    pub final_evaluation: Evaluation,
    /// The share of the final population's genes from each source, by tag.
    pub gene_share: Vec<f64>,
    /// The share of the final best's genes from each source.
    pub best_gene_share: Vec<f64>,
    pub history: Vec<HistoryRow>,
    pub detail: Detail,
}

/// Each member's rank by fitness, 0 the fittest, member order on ties (as
/// [`Population::ranked`]).
///
/// [`Population::ranked`]: crate::evolve::Population::ranked
pub(super) fn ranks(members: &[Individual]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..members.len()).collect();
    order.sort_by(|&a, &b| members[b].fitness().total_cmp(&members[a].fitness()));
    let mut rank = vec![0; members.len()];
    for (r, i) in order.into_iter().enumerate() {
        rank[i] = r;
    }
    rank
}
