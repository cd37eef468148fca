//! What a run is asked to do, as plain data: the [`Setup`] every arm of an experiment shares,
//! each protocol's parameters ([`Protocol`]: standard, islands with or without hopping,
//! seeded, MAP-Elites, adaptive), and the paper's values with the protocols made of them.
//!
//! Nothing here is checked: the checks are in `plan`, and only a [`Plan`] has passed them.
//! The names of fields and variants are the experiment file's keys and values (unknown keys
//! refused), so renaming one changes the file format.
//!
//! [`Plan`]: crate::protocol::Plan

use super::champion::Champion;
use crate::evolve::EaParams;
use crate::network::Topology;
use serde::{Deserialize, Serialize};

/// The standard protocol's population. \[paper: 90\]
pub const STANDARD_POPULATION: usize = 90;
/// The standard protocol's birth budget. \[paper: 4,410, "a total of 4410 new individuals"\]
pub const STANDARD_BIRTHS: u64 = 4410;
/// Islands of phase 1: one per starting position. \[paper: 9\]
pub const ISLANDS: usize = 9;
/// Individuals per island. \[paper: 25\]
pub const ISLAND_SIZE: usize = 25;
/// An island stops after generating this many new individuals. \[paper: 475\]
pub const ISLAND_BIRTHS: u64 = 475;
/// The best of each island taken into the merged population. \[paper: 10\]
pub const MERGE_BEST: usize = 10;
/// Phase 2's birth budget. \[paper: 1,800\]
pub const PHASE2_BIRTHS: u64 = 1800;
/// Island hopping: the chance that a phase-1 newborn moves to another island. \[paper: 5%\]
pub const HOP_PROBABILITY: f64 = 0.05;
/// The seeded protocol's hard instance. \[paper: position 5, "the hardest"\]
pub const SEED_POSITION: usize = 5;
/// Runs of each protocol in Table 1. \[paper: 8\]
pub const PAPER_RUNS: u32 = 8;
/// Runs of the seeded protocol. \[paper: "five repetitions"\]
pub const SEEDED_RUNS: u32 = 5;
/// Fresh trials per position of a run's final best, for the reported figures.
/// \[paper: the fittest controller "is averaged over 100 trials"\]
pub const FINAL_TRIALS: u32 = 100;

/// The largest birth budget of a run, all its populations together (and so of each island,
/// phase or standard run): a row of the run's fitness history is kept per birth, so this
/// bounds its memory (about 5 GB), far beyond the paper's 4,410. \[default\]
pub const MAX_BIRTHS: u64 = 100_000_000;

/// What every arm of an experiment shares: the EA, the network, the final evaluation. Its
/// fields are named as the experiment file's top-level keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setup {
    pub ea: EaParams,
    pub network: Topology,
    /// Fresh trials per position of a run's final best (see [`FINAL_TRIALS`]), 1 to
    /// [`crate::evolve::MAX_TRIALS`].
    pub final_trials: u32,
    /// How a run's champion is chosen; none: the final population's best, as in the paper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub champion: Option<Champion>,
}

/// One population evolving on a set of positions until an individual exceeds `target` or
/// `max_births` births have been made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evolution {
    /// 2 to [`crate::evolve::MAX_POPULATION`] individuals.
    pub population: usize,
    /// Distinct positions, at least one.
    pub positions: Vec<usize>,
    /// 0 to [`MAX_BIRTHS`].
    pub max_births: u64,
    /// Any number (infinity: never stop early); not NaN.
    pub target: f64,
    /// The population stops before a birth once the run's episodes (every phase, every
    /// trial so far) reach this; none: no episode budget.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_episodes: Option<u64>,
}

/// Phase 2 of the island protocol: the merged population's positions and stop rules.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Phase2 {
    /// Distinct positions, at least one.
    pub positions: Vec<usize>,
    /// 0 to [`MAX_BIRTHS`].
    pub max_births: u64,
    /// Any number; not NaN.
    pub target: f64,
    /// Phase 2 stops before a birth once the run's episodes (phase 1 and the merge
    /// included) reach this; none: no episode budget.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_episodes: Option<u64>,
}

/// The island protocol, with or without hopping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Islands {
    /// Each island's positions: any non-empty set, one position each in the paper; at least
    /// one island (and, with `size`, at most [`crate::evolve::MAX_POPULATION`] individuals).
    pub islands: Vec<Vec<usize>>,
    /// Individuals per island: at least 2, and all islands together at most
    /// [`crate::evolve::MAX_POPULATION`].
    pub size: usize,
    /// An island stops once it has generated this many new individuals: 0 to
    /// [`MAX_BIRTHS`].
    pub max_births: u64,
    /// An island stops once one of its individuals exceeds this fitness; not NaN.
    pub target: f64,
    /// The chance that a newborn moves to another island still evolving (0: no hopping).
    pub hop_probability: f64,
    /// The best of each island taken into the merged population: 1 to the island size.
    pub merge_best: usize,
    pub phase2: Phase2,
}

/// The seeded protocol: a population evolved on `seed.positions` alone, whose best joins
/// `standard.population - 1` random individuals; then the standard protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seeded {
    pub seed: Evolution,
    pub standard: Evolution,
}

/// Multi-task MAP-Elites (see [`crate::evolve::map_elites`]): an archive of one elite per
/// position, filled from `initial` random individuals. Its elites are each fit on one
/// position, so it needs the setup's [`Champion`] rule to name a run's champion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapElites {
    /// Distinct positions, at least one: one elite each.
    pub positions: Vec<usize>,
    /// Random individuals to start from, each evaluated on one position in turn: 1 to
    /// [`crate::evolve::MAX_POPULATION`].
    pub initial: usize,
    /// 0 to [`MAX_BIRTHS`].
    pub max_births: u64,
    /// The archive stops before a birth once the run's episodes reach this; none: no
    /// episode budget.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_episodes: Option<u64>,
}

/// Adaptive islands, the paper's future work ("detecting the hard instances automatically")
/// \[default: the design is ours\]. A probe rates the positions: `probe` random individuals,
/// each given one trial on every position; a position's rating is the mean fitness there of
/// the probe's `probe_top` best on it (how well the best of random search does). Islands
/// then go to the `hard` positions rated lowest, one each (ties to the lower position), and
/// the run goes on as the island protocol: each island of `size` evolves on its position
/// alone until `max_births` or `target`; the best `merge_best` of each are merged and evolve
/// on `phase2`'s positions. Nothing tells it which positions are hard; its cost is the
/// probe's episodes, counted in the run's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Adaptive {
    /// Random individuals of the probe: 1 to [`crate::evolve::MAX_POPULATION`].
    pub probe: usize,
    /// How many of the probe's best on a position rate it: 1 to `probe`.
    pub probe_top: usize,
    /// Islands, on the positions rated lowest: 1 to the positions of the task.
    pub hard: usize,
    /// As [`Islands`]: individuals per island, an island's birth budget and target, the best
    /// of each merged, and phase 2.
    pub size: usize,
    pub max_births: u64,
    pub target: f64,
    pub merge_best: usize,
    pub phase2: Phase2,
}

impl Adaptive {
    /// The island protocol it runs once the probe has chosen `positions`.
    pub(super) fn islands(&self, positions: &[usize]) -> Islands {
        Islands {
            islands: positions.iter().map(|&k| vec![k]).collect(),
            size: self.size,
            max_births: self.max_births,
            target: self.target,
            hop_probability: 0.0,
            merge_best: self.merge_best,
            phase2: self.phase2.clone(),
        }
    }
}

/// A protocol, as an experiment file names it (`protocol = "islands"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "protocol", rename_all = "snake_case")]
pub enum Protocol {
    Standard(Evolution),
    Islands(Islands),
    Seeded(Seeded),
    MapElites(MapElites),
    Adaptive(Adaptive),
}

/// Which protocol a run follows, named as experiment files and records name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProtocolKind {
    Standard,
    Islands,
    Seeded,
    MapElites,
    Adaptive,
}

impl ProtocolKind {
    /// The name an experiment file writes (`protocol = "islands"`).
    pub fn name(self) -> &'static str {
        match self {
            ProtocolKind::Standard => "standard",
            ProtocolKind::Islands => "islands",
            ProtocolKind::Seeded => "seeded",
            ProtocolKind::MapElites => "map_elites",
            ProtocolKind::Adaptive => "adaptive",
        }
    }
}

impl std::fmt::Display for ProtocolKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Setup {
    /// The paper's setup: its EA, its network, 100 final trials.
    pub fn paper() -> Self {
        Setup {
            ea: EaParams::default(),
            network: Topology::default(),
            final_trials: FINAL_TRIALS,
            champion: None,
        }
    }
}

impl Protocol {
    /// The paper's standard protocol: 90 individuals on all 9 positions, until 4,410 births
    /// or an individual above 325.
    pub fn paper_standard() -> Self {
        Protocol::Standard(Evolution {
            population: STANDARD_POPULATION,
            positions: (0..ISLANDS).collect(),
            max_births: STANDARD_BIRTHS,
            target: crate::evolve::PAPER_TARGET_FITNESS,
            max_episodes: None,
        })
    }

    /// The paper's island protocol, with hopping at `hop_probability` (0 for none).
    pub fn paper_islands(hop_probability: f64) -> Self {
        Protocol::Islands(Islands {
            islands: (0..ISLANDS).map(|k| vec![k]).collect(),
            size: ISLAND_SIZE,
            max_births: ISLAND_BIRTHS,
            target: crate::evolve::PAPER_TARGET_FITNESS,
            hop_probability,
            merge_best: MERGE_BEST,
            phase2: Phase2 {
                positions: (0..ISLANDS).collect(),
                max_births: PHASE2_BIRTHS,
                target: crate::evolve::PAPER_TARGET_FITNESS,
                max_episodes: None,
            },
        })
    }

    /// The seeded protocol: a population of 90 evolved on position 5 alone for the standard
    /// budget, with no target \[inferred: the paper "permitted a very large number of runs"\],
    /// then the standard protocol.
    pub fn paper_seeded() -> Self {
        let Protocol::Standard(standard) = Protocol::paper_standard() else {
            unreachable!("paper_standard is the standard protocol")
        };
        Protocol::Seeded(Seeded {
            seed: Evolution {
                positions: vec![SEED_POSITION],
                target: f64::INFINITY,
                ..standard.clone()
            },
            standard,
        })
    }

    /// Which protocol this is.
    pub fn kind(&self) -> ProtocolKind {
        match self {
            Protocol::Standard(_) => ProtocolKind::Standard,
            Protocol::Islands(_) => ProtocolKind::Islands,
            Protocol::Seeded(_) => ProtocolKind::Seeded,
            Protocol::MapElites(_) => ProtocolKind::MapElites,
            Protocol::Adaptive(_) => ProtocolKind::Adaptive,
        }
    }

    /// The protocol's name as an experiment file writes it (`protocol = "islands"`).
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// The most births a run can make: the sum of its budgets.
    pub fn max_births(&self) -> u64 {
        match self {
            Protocol::Standard(e) => e.max_births,
            Protocol::Islands(p) => p
                .max_births
                .saturating_mul(p.islands.len() as u64)
                .saturating_add(p.phase2.max_births),
            Protocol::Seeded(s) => s.seed.max_births.saturating_add(s.standard.max_births),
            Protocol::MapElites(m) => m.max_births,
            Protocol::Adaptive(a) => a
                .max_births
                .saturating_mul(a.hard as u64)
                .saturating_add(a.phase2.max_births),
        }
    }

    /// The sources a run's genes are tagged with (see the module docs).
    pub fn sources(&self) -> usize {
        match self {
            Protocol::Standard(_) | Protocol::MapElites(_) => 1,
            Protocol::Islands(p) => p.islands.len(),
            Protocol::Adaptive(a) => a.hard,
            Protocol::Seeded(_) => 2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_protocols_are_valid() {
        let setup = Setup::paper();
        assert_eq!(setup.validate(), Ok(()));
        for p in [
            Protocol::paper_standard(),
            Protocol::paper_islands(0.0),
            Protocol::paper_islands(HOP_PROBABILITY),
            Protocol::paper_seeded(),
        ] {
            assert_eq!(p.validate(&setup, 9, ""), Ok(()), "{p:?}");
        }
        assert_eq!(Protocol::paper_islands(0.0).max_births(), 9 * 475 + 1800);
    }
}
