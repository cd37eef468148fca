//! The paper's protocols (SPEC 10): standard, islands (phase 1, merge, phase 2), island
//! hopping, and seeded ("start from the hard instance"); and beyond the paper, multi-task
//! MAP-Elites and adaptive islands (islands on the positions a probe finds hard).
//!
//! A protocol is plain data: [`Protocol`], checked once by [`Protocol::validate`]. After that,
//! [`run`] cannot fail: it does no I/O, reads no clock and prints nothing; it reports progress
//! through a callback and returns everything a record needs as a [`RunOutcome`]. A run is a
//! pure function of (task, setup, protocol, seed), for any number of threads.
//!
//! # Seeds
//!
//! From a run's seed `R`, by position:
//! - `R/0`: the standard population (also the seeded protocol's main population, and the
//!   MAP-Elites archive);
//! - `R/1/i`: island `i`;
//! - `R/2/i/c`: whether island `i`'s `c`-th newborn hops, and where to;
//! - `R/3`: the merged population of phase 2;
//! - `R/4`: the seeded protocol's seed population;
//! - `R/5/j`: the `j`-th random member of the seeded protocol's main population;
//! - `R/6`: the final fresh evaluation of the run's best;
//! - `R/7/c`: the fresh evaluation of the `c`-th candidate for champion (see [`Champion`]);
//! - `R/8/j`: the `j`-th member of the adaptive protocol's probe (genome `R/8/j/0`, trials
//!   `R/8/j/1`).
//!
//! # Island tags
//!
//! Every gene carries the source it came from, through crossovers: island `i` is tag `i`; the
//! seeded protocol tags the seed's genes 0 and the random members' genes 1; the standard
//! protocol has the one source 0.

use crate::evolve::map_elites::Archive;
use crate::evolve::population::first_max;
use crate::evolve::{
    Chromosome, EaParams, Evaluation, Individual, InstanceFitness, IslandTag, Population, Stop,
    Task, Termination,
    fitness::{evaluate_fresh, evaluate_fresh_all, top_up},
};
use crate::network::Topology;
use crate::seed::Seed;
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

const STANDARD: u64 = 0;
const ISLAND: u64 = 1;
const HOP: u64 = 2;
const MERGED: u64 = 3;
const SEED_PHASE: u64 = 4;
const RANDOM: u64 = 5;
const FINAL: u64 = 6;
const CHAMPION: u64 = 7;
const PROBE: u64 = 8;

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

/// The champion of a run chosen the same way whatever the method, for comparisons at equal
/// cost \[default\]: the final population's `candidates` fittest by the EA's own estimate
/// (a MAP-Elites archive's elites, up to `candidates` of them), each given `trials` fresh
/// trials on every position of the task; the best by that mean (the EA's fittest on ties)
/// is the champion, whose final evaluation is reported. Its episodes are counted in the
/// run's record beside evolution's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Champion {
    /// 1 to [`crate::evolve::MAX_POPULATION`].
    pub candidates: usize,
    /// 1 to [`crate::evolve::MAX_TRIALS`].
    pub trials: u32,
}

/// How a run's champion was chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChampionOutcome {
    /// Fresh trials per position of each candidate.
    pub trials: u32,
    /// Each candidate's fresh fitness, the EA's fittest first.
    pub candidates: Vec<f64>,
    /// The champion's place among the candidates (0: the EA's fittest).
    pub chosen: usize,
    /// Episodes of the choice.
    pub episodes: u64,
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
    fn islands(&self, positions: &[usize]) -> Islands {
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

/// The adaptive protocol's probe: each position's rating and the positions it chose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Each position's rating, position by position.
    pub ratings: Vec<f64>,
    /// The positions given islands, island by island (the lowest rated first).
    pub chosen: Vec<usize>,
    pub episodes: u64,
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

pub use crate::param::ParamError;

fn list(values: &[usize]) -> String {
    let items: Vec<String> = values.iter().map(usize::to_string).collect();
    format!("[{}]", items.join(", "))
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

    pub fn validate(&self) -> Result<(), ParamError> {
        self.ea.validate().map_err(|e| e.under("ea."))?;
        self.network.validate().map_err(|_| {
            ParamError::new("network.hidden", self.network.hidden, "must be 1 to 32")
        })?;
        let (trials, population) = (crate::evolve::MAX_TRIALS, crate::evolve::MAX_POPULATION);
        one_to("final_trials", self.final_trials, trials, trials)?;
        if let Some(c) = self.champion {
            one_to("champion.candidates", c.candidates, population, population)?;
            one_to("champion.trials", c.trials, trials, trials)?;
        }
        Ok(())
    }
}

/// `value` if it is 1 to `max`, or the error naming `key`: "must be 1 to `upto`", where
/// `upto` says what `max` is.
pub(crate) fn one_to<N: Copy + PartialOrd + From<u8> + std::fmt::Display>(
    key: impl Into<String>,
    value: N,
    max: N,
    upto: impl std::fmt::Display,
) -> Result<(), ParamError> {
    if value >= N::from(1) && value <= max {
        Ok(())
    } else {
        Err(ParamError::new(key, value, format!("must be 1 to {upto}")))
    }
}

/// Checks of one protocol's keys, written under `prefix` (`arms.islands.` in an experiment).
struct Checker<'a> {
    prefix: &'a str,
    setup: &'a Setup,
    instances: usize,
}

impl Checker<'_> {
    fn key(&self, key: &str) -> String {
        format!("{}{key}", self.prefix)
    }

    fn positions(&self, key: &str, positions: &[usize]) -> Result<(), ParamError> {
        let bad = |expected: String| Err(ParamError::new(self.key(key), list(positions), expected));
        if positions.is_empty() {
            return bad("must name at least one position".into());
        }
        if self.instances == 0 {
            return bad("the task has no instances".into());
        }
        if let Some(p) = positions.iter().find(|&&p| p >= self.instances) {
            return bad(format!(
                "position {p}: positions are 0 to {}",
                self.instances - 1
            ));
        }
        let mut sorted = positions.to_vec();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return bad(format!("position {} appears twice", w[0]));
        }
        Ok(())
    }

    /// A population of `size`: at least 2, at most the EA's largest, and large enough for
    /// the EA's tournament and crowding.
    fn population(&self, key: &str, size: usize) -> Result<(), ParamError> {
        if size < 2 {
            return Err(ParamError::new(self.key(key), size, "must be at least 2"));
        }
        if size > crate::evolve::MAX_POPULATION {
            return Err(ParamError::new(
                self.key(key),
                size,
                format!("must be at most {}", crate::evolve::MAX_POPULATION),
            ));
        }
        self.fits(&format!("{} = {size}", self.key(key)), size)
    }

    fn births(&self, key: &str, births: u64) -> Result<(), ParamError> {
        if births > MAX_BIRTHS {
            return Err(ParamError::new(
                self.key(key),
                births,
                format!("must be at most {MAX_BIRTHS}"),
            ));
        }
        Ok(())
    }

    /// A population of `size`, `what` in messages, large enough for a tournament and for
    /// crowding, which never draws the best.
    fn fits(&self, what: &str, size: usize) -> Result<(), ParamError> {
        let ea = &self.setup.ea;
        if ea.tournament_size > size {
            return Err(ParamError::new(
                "ea.tournament_size",
                ea.tournament_size,
                format!("must not exceed the population, {what}"),
            ));
        }
        if ea.crowding_factor >= size {
            return Err(ParamError::new(
                "ea.crowding_factor",
                ea.crowding_factor,
                format!("must be less than the population, {what}, whose best is never drawn"),
            ));
        }
        Ok(())
    }

    fn target(&self, key: &str, target: f64) -> Result<(), ParamError> {
        if target.is_nan() {
            return Err(ParamError::new(self.key(key), target, "must be a number"));
        }
        Ok(())
    }

    fn evolution(&self, at: &str, e: &Evolution) -> Result<(), ParamError> {
        self.population(&format!("{at}population"), e.population)?;
        self.births(&format!("{at}max_births"), e.max_births)?;
        self.positions(&format!("{at}positions"), &e.positions)?;
        self.target(&format!("{at}target"), e.target)
    }

    fn map_elites(&self, m: &MapElites) -> Result<(), ParamError> {
        self.positions("positions", &m.positions)?;
        let most = crate::evolve::MAX_POPULATION;
        one_to(self.key("initial"), m.initial, most, most)?;
        self.births("max_births", m.max_births)?;
        if self.setup.champion.is_none() {
            return Err(ParamError::new(
                self.key("protocol"),
                "map_elites",
                "needs the experiment's champion rule (champion = { candidates, trials }): \
                 its elites are each fit on one position",
            ));
        }
        Ok(())
    }

    fn adaptive(&self, a: &Adaptive) -> Result<(), ParamError> {
        let most = crate::evolve::MAX_POPULATION;
        one_to(self.key("probe"), a.probe, most, most)?;
        let probe = format!("the probe, {}", a.probe);
        one_to(self.key("probe_top"), a.probe_top, a.probe, probe)?;
        let positions = format!("the task's {} positions", self.instances);
        one_to(self.key("hard"), a.hard, self.instances, positions)?;
        // Any `hard` positions stand for the ones the probe will choose.
        let some: Vec<usize> = (0..a.hard).collect();
        self.islands(&a.islands(&some))
    }

    fn islands(&self, p: &Islands) -> Result<(), ParamError> {
        let count = p.islands.len();
        if count == 0 || count > usize::from(IslandTag::MAX) + 1 {
            return Err(ParamError::new(
                self.key("islands"),
                format!("{count} islands"),
                format!("must hold 1 to {} islands", usize::from(IslandTag::MAX) + 1),
            ));
        }
        for (i, positions) in p.islands.iter().enumerate() {
            self.positions(&format!("islands[{i}]"), positions)?;
        }
        self.population("size", p.size)?;
        if count.saturating_mul(p.size) > crate::evolve::MAX_POPULATION {
            return Err(ParamError::new(
                self.key("size"),
                p.size,
                format!(
                    "{count} islands of it exceed {} individuals",
                    crate::evolve::MAX_POPULATION
                ),
            ));
        }
        self.births("max_births", p.max_births)?;
        self.births("phase2.max_births", p.phase2.max_births)?;
        self.target("target", p.target)?;
        if !(0.0..=1.0).contains(&p.hop_probability) {
            return Err(ParamError::new(
                self.key("hop_probability"),
                p.hop_probability,
                "must be a probability in [0, 1]",
            ));
        }
        if p.hop_probability > 0.0 && count < 2 {
            return Err(ParamError::new(
                self.key("hop_probability"),
                p.hop_probability,
                "must be 0 with a single island: there is nowhere to hop to",
            ));
        }
        let size = format!("the island size, {}", p.size);
        one_to(self.key("merge_best"), p.merge_best, p.size, size)?;
        let merged = count * p.merge_best;
        if merged < 2 {
            return Err(ParamError::new(
                self.key("merge_best"),
                p.merge_best,
                "must be at least 2 with a single island: a population needs 2 members",
            ));
        }
        self.fits(
            &format!("{merged} after the merge ({count} islands x merge_best)"),
            merged,
        )?;
        self.positions("phase2.positions", &p.phase2.positions)?;
        self.target("phase2.target", p.phase2.target)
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

    /// Checks every parameter against the setup and a task of `instances` positions, so that
    /// [`run`] cannot fail. Keys are written under `prefix`; the setup's as they are.
    pub fn validate(
        &self,
        setup: &Setup,
        instances: usize,
        prefix: &str,
    ) -> Result<(), ParamError> {
        let check = Checker {
            prefix,
            setup,
            instances,
        };
        let down_sampled = matches!(
            setup.ea.selection,
            crate::evolve::Selection::DownSampledLexicase { .. }
        );
        if down_sampled && !matches!(self, Protocol::Standard(_)) {
            // Islands, merges and seeds evaluate newcomers afresh on every position, which
            // would undo the sample; an archive evaluates each birth on one position anyway.
            return Err(ParamError::new(
                "ea.selection",
                setup.ea.selection.name(),
                format!(
                    "down-sampling is for the standard protocol, not {}",
                    self.name()
                ),
            ));
        }
        match self {
            Protocol::Standard(e) => check.evolution("", e),
            Protocol::Islands(p) => check.islands(p),
            Protocol::Seeded(s) => {
                check.evolution("seed.", &s.seed)?;
                check.evolution("standard.", &s.standard)
            }
            Protocol::MapElites(m) => check.map_elites(m),
            Protocol::Adaptive(a) => check.adaptive(a),
        }?;
        // A run keeps a row of history per birth of every population it runs.
        let key = match self {
            Protocol::Seeded(_) => "standard.max_births",
            Protocol::Standard(_)
            | Protocol::Islands(_)
            | Protocol::MapElites(_)
            | Protocol::Adaptive(_) => "max_births",
        };
        if self.max_births() > MAX_BIRTHS {
            return Err(ParamError::new(
                check.key(key),
                self.max_births(),
                format!("is the run's total of births, which must be at most {MAX_BIRTHS}"),
            ));
        }
        Ok(())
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

/// Each member's rank by fitness, 0 the fittest, member order on ties (as
/// [`Population::ranked`]).
fn ranks(members: &[Individual]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..members.len()).collect();
    order.sort_by(|&a, &b| members[b].fitness().total_cmp(&members[a].fitness()));
    let mut rank = vec![0; members.len()];
    for (r, i) in order.into_iter().enumerate() {
        rank[i] = r;
    }
    rank
}

fn mean_fitness<T: Task + ?Sized>(p: &Population<T>) -> f64 {
    p.members().iter().map(Individual::fitness).sum::<f64>() / p.members().len() as f64
}

const VALIDATED: &str = "a Plan holds a validated protocol";

/// A protocol checked against a setup and against the number of instances of the task it
/// will run on: what [`run`] takes, so that nothing in a run can fail. Only [`Plan::new`]
/// makes one.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    setup: Setup,
    protocol: Protocol,
    instances: usize,
}

impl Plan {
    /// Checks `setup` ([`Setup::validate`]) and `protocol` ([`Protocol::validate`]) for a
    /// task of `instances` instances; the protocol's keys are written under `prefix`.
    pub fn new(
        setup: &Setup,
        protocol: &Protocol,
        instances: usize,
        prefix: &str,
    ) -> Result<Plan, ParamError> {
        setup.validate()?;
        protocol.validate(setup, instances, prefix)?;
        Ok(Plan {
            setup: setup.clone(),
            protocol: protocol.clone(),
            instances,
        })
    }

    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    pub fn protocol(&self) -> &Protocol {
        &self.protocol
    }
}

/// A run in progress: its totals so far, its history and its progress callback.
struct Runner<'p> {
    births: u64,
    episodes: u64,
    history: Vec<HistoryRow>,
    progress: &'p mut dyn FnMut(Progress),
}

impl Runner<'_> {
    fn row<T: Task + ?Sized>(&mut self, phase: Phase, index: usize, p: &Population<T>) {
        self.history.push(HistoryRow {
            phase,
            population: index,
            births: p.births(),
            episodes: self.episodes,
            best_fitness: p.best().fitness(),
            mean_fitness: mean_fitness(p),
        });
    }

    /// A row of a MAP-Elites archive, whose episodes are the run's.
    fn archive_row<T: Task + ?Sized>(&mut self, a: &Archive<T>) {
        (self.births, self.episodes) = (a.births(), a.episodes());
        let elites = a.mean_elite_fitness();
        self.history.push(HistoryRow {
            phase: Phase::MapElites,
            population: 0,
            births: a.births(),
            episodes: self.episodes,
            best_fitness: elites,
            mean_fitness: elites,
        });
        self.report();
    }

    fn report(&mut self) {
        (self.progress)(Progress {
            births: self.births,
            episodes: self.episodes,
        });
    }

    /// A population made (its initial evaluation spent) and about to evolve.
    fn start<T: Task + ?Sized>(&mut self, phase: Phase, index: usize, p: &Population<T>) {
        self.episodes += p.episodes();
        self.row(phase, index, p);
        self.report();
    }

    /// Evolves `p` until an individual exceeds `target`, `max_births` births, or the run's
    /// episodes reach `max_episodes`.
    fn evolve<T: Task + ?Sized>(
        &mut self,
        phase: Phase,
        p: &mut Population<T>,
        max_births: u64,
        target: f64,
        max_episodes: Option<u64>,
    ) -> Termination {
        let (births, episodes) = (self.births, self.episodes - p.episodes());
        let stop = Stop {
            max_births,
            target,
            max_episodes: max_episodes.map_or(u64::MAX, |m| m.saturating_sub(episodes)),
        };
        p.run_until(stop, |p| {
            self.births = births + p.births();
            self.episodes = episodes + p.episodes();
            self.row(phase, 0, p);
            self.report();
        })
    }
}

/// Runs `plan` with `seed` on `task`; refused only if the task has another number of
/// instances than the plan was checked for. `progress` sees the run's totals after every
/// birth (after every round of births in phase 1).
pub fn run<T: Task + ?Sized>(
    task: &T,
    plan: &Plan,
    seed: Seed,
    progress: &mut dyn FnMut(Progress),
) -> Result<RunOutcome, ParamError> {
    if task.instances() != plan.instances {
        return Err(ParamError::new(
            "instances",
            task.instances(),
            format!(
                "the plan was checked for a task of {} instances",
                plan.instances
            ),
        ));
    }
    Ok(run_plan(task, &plan.setup, &plan.protocol, seed, progress))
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

/// Phase 1, the merge and phase 2 of the island protocol.
fn island_run<'a, T: Task + ?Sized>(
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

/// The adaptive protocol's probe (see [`Adaptive`]).
fn probe<T: Task + ?Sized>(task: &T, setup: &Setup, a: &Adaptive, seed: Seed) -> Probe {
    let all: Vec<usize> = (0..task.instances()).collect();
    let members: Vec<Chromosome> = (0..a.probe as u64)
        .map(|j| {
            let mut rng = seed.path(&[PROBE, j, 0]).rng();
            Chromosome::random(setup.network, &setup.ea, 0, &mut rng).expect(VALIDATED)
        })
        .collect();
    let (trials, episodes) =
        evaluate_fresh_all(task, members.iter().map(Chromosome::genome), &all, 1, |j| {
            seed.path(&[PROBE, j, 1])
        });
    let ratings: Vec<f64> = (0..all.len())
        .map(|k| {
            let mut on: Vec<f64> = trials
                .iter()
                .map(|e| {
                    e.per_instance()
                        .nth(k)
                        .map_or(f64::NEG_INFINITY, |f| f.fitness)
                })
                .collect();
            on.sort_by(|x, y| y.total_cmp(x));
            on[..a.probe_top].iter().sum::<f64>() / a.probe_top as f64
        })
        .collect();
    let mut order: Vec<usize> = all.clone();
    order.sort_by(|&x, &y| ratings[x].total_cmp(&ratings[y]));
    order.truncate(a.hard);
    Probe {
        ratings,
        chosen: order,
        episodes,
    }
}

/// The end of a run's evolution: its final members, the fittest first by the EA's estimate.
struct Finish {
    ranked: Vec<Individual>,
    evolved_on: Vec<usize>,
    termination: Termination,
    detail: Detail,
}

/// The champion of `candidates` (the fittest first) by the rule `c`, with how it was chosen.
fn choose_champion<T: Task + ?Sized>(
    task: &T,
    c: Champion,
    candidates: &[Individual],
    seed: Seed,
) -> (usize, ChampionOutcome) {
    let all: Vec<usize> = (0..task.instances()).collect();
    let candidates = &candidates[..c.candidates.min(candidates.len())];
    let (fresh, episodes) = evaluate_fresh_all(
        task,
        candidates.iter().map(Individual::genome),
        &all,
        c.trials,
        |i| seed.path(&[CHAMPION, i]),
    );
    let fitness: Vec<f64> = fresh.iter().map(Evaluation::fitness).collect();
    let chosen = first_max(fitness.iter().copied()).unwrap_or(0);
    let outcome = ChampionOutcome {
        trials: c.trials,
        candidates: fitness,
        chosen,
        episodes,
    };
    (chosen, outcome)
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

/// The seeded protocol's first part: the seed population evolved alone, and the main
/// population of its best and random individuals, evaluated and ready to evolve.
fn seed_phase<'a, T: Task + ?Sized>(
    task: &'a T,
    setup: &'a Setup,
    s: &Seeded,
    seed: Seed,
    runner: &mut Runner,
) -> (Population<'a, T>, SeededOutcome) {
    let mut seeds = Population::random(
        task,
        &setup.ea,
        setup.network,
        &s.seed.positions,
        s.seed.population,
        0,
        seed.child(SEED_PHASE),
    )
    .expect(VALIDATED);
    runner.start(Phase::Seed, 0, &seeds);
    let seed_termination = runner.evolve(
        Phase::Seed,
        &mut seeds,
        s.seed.max_births,
        s.seed.target,
        s.seed.max_episodes,
    );
    let best = seeds.best().clone();
    let mut members = vec![best.clone()];
    members.extend((0..s.standard.population as u64 - 1).map(|j| {
        let mut rng = seed.path(&[RANDOM, j]).rng();
        Individual::new(Chromosome::random(setup.network, &setup.ea, 1, &mut rng).expect(VALIDATED))
    }));
    let main = Population::from_individuals(
        task,
        &setup.ea,
        &s.standard.positions,
        members,
        seed.child(STANDARD),
    )
    .expect(VALIDATED);
    runner.start(Phase::Standard, 0, &main);
    let detail = SeededOutcome {
        seed_positions: s.seed.positions.clone(),
        seed_termination,
        seed_births: seeds.births(),
        seed_episodes: seeds.episodes(),
        seed_fitness: best.fitness(),
        seed_fitness_after_insertion: main.members()[0].fitness(),
        seed_rank_after_insertion: ranks(main.members())[0],
    };
    (main, detail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::synthetic::Synthetic;

    const ALL: [usize; 4] = [0, 1, 2, 3];

    /// The paper's EA and network, with few final trials to keep tests quick.
    fn setup() -> Setup {
        Setup {
            final_trials: 5,
            ..Setup::paper()
        }
    }

    fn standard(population: usize, max_births: u64, target: f64) -> Protocol {
        Protocol::Standard(Evolution {
            population,
            positions: ALL.to_vec(),
            max_births,
            target,
            max_episodes: None,
        })
    }

    /// One island per synthetic instance.
    fn islands(size: usize, max_births: u64, target: f64, hop_probability: f64) -> Islands {
        Islands {
            islands: ALL.iter().map(|&k| vec![k]).collect(),
            size,
            max_births,
            target,
            hop_probability,
            merge_best: 4,
            phase2: Phase2 {
                positions: ALL.to_vec(),
                max_births: 30,
                target: f64::INFINITY,
                max_episodes: None,
            },
        }
    }

    fn run_quietly(protocol: &Protocol, seed: u64) -> RunOutcome {
        let plan = Plan::new(&setup(), protocol, 4, "").unwrap();
        run(&Synthetic, &plan, Seed::new(seed), &mut |_| {}).unwrap()
    }

    /// A runner that reports to no one (the closure is zero-sized: leaking it allocates nothing).
    fn quiet() -> Runner<'static> {
        Runner {
            births: 0,
            episodes: 0,
            history: Vec::new(),
            progress: Box::leak(Box::new(|_| {})),
        }
    }

    #[test]
    fn an_episode_budget_counts_the_whole_run_and_stops_within_one_birth() {
        let budget = 6000;
        let Protocol::Standard(e) = standard(10, 100_000, f64::INFINITY) else {
            unreachable!()
        };
        let capped = Protocol::Standard(Evolution {
            max_episodes: Some(budget),
            ..e
        });
        let o = run_quietly(&capped, 1);
        assert_eq!(o.termination, Termination::EpisodeBudget);
        let last = o.history.len() - 1;
        assert!(o.episodes >= budget, "{}", o.episodes);
        assert!(o.history[last - 1].episodes < budget);
        // Islands: phase 1 and the merge count towards phase 2's budget.
        let mut p = islands(6, 20, f64::INFINITY, 0.0);
        p.phase2.max_births = 0;
        let spent = run_quietly(&Protocol::Islands(p.clone()), 2).episodes;
        p.phase2.max_births = 100_000;
        p.phase2.max_episodes = Some(spent + 3000);
        let o = run_quietly(&Protocol::Islands(p), 2);
        assert_eq!(o.termination, Termination::EpisodeBudget);
        let phase2: Vec<u64> = o
            .history
            .iter()
            .filter(|r| r.phase == Phase::Phase2)
            .map(|r| r.episodes)
            .collect();
        assert_eq!(
            phase2[0], spent,
            "phase 2 starts where the merge left the run"
        );
        assert!(phase2[phase2.len() - 2] < spent + 3000 && o.episodes >= spent + 3000);
    }

    #[test]
    fn the_champion_is_the_best_candidate_by_a_fresh_evaluation_and_its_cost_is_counted() {
        let champion = Champion {
            candidates: 6,
            trials: 3,
        };
        let with_rule = Setup {
            champion: Some(champion),
            ..setup()
        };
        let protocol = standard(12, 40, f64::INFINITY);
        let plan = Plan::new(&with_rule, &protocol, 4, "").unwrap();
        let o = run(&Synthetic, &plan, Seed::new(9), &mut |_| {}).unwrap();
        let c = o.champion.clone().expect("a champion rule");
        assert_eq!(
            (c.trials, c.candidates.len(), c.episodes),
            (3, 6, 6 * 4 * 3)
        );
        let best = c
            .candidates
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(c.candidates[c.chosen], best);
        // The same evolution as without the rule; only the champion may differ.
        let plain = run_quietly(&protocol, 9);
        assert_eq!((plain.episodes, plain.births), (o.episodes, o.births));
        assert_eq!(plain.champion, None);
        let Detail::Standard = o.detail else {
            panic!("a standard outcome")
        };
        // The chosen candidate is the EA's `chosen`-th fittest of the final population.
        let (a, b) = (o.best.genome(), plain.best.genome());
        assert_eq!(a == b, c.chosen == 0);
        assert!(
            Setup {
                champion: Some(Champion {
                    candidates: 0,
                    trials: 1
                }),
                ..setup()
            }
            .validate()
            .is_err()
        );
    }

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

    #[test]
    fn the_seeded_protocol_inserts_the_seeds_best_into_a_random_population() {
        let setup = setup();
        let s = Seeded {
            seed: Evolution {
                population: 10,
                positions: vec![2],
                max_births: 40,
                target: f64::INFINITY,
                max_episodes: None,
            },
            standard: Evolution {
                population: 12,
                positions: ALL.to_vec(),
                max_births: 20,
                target: f64::INFINITY,
                max_episodes: None,
            },
        };
        let seed = Seed::new(8);
        let mut alone = Population::random(
            &Synthetic,
            &setup.ea,
            setup.network,
            &[2],
            10,
            0,
            seed.child(SEED_PHASE),
        )
        .unwrap();
        alone.run(40, f64::INFINITY, |_| {});
        let (main, d) = seed_phase(&Synthetic, &setup, &s, seed, &mut quiet());
        assert_eq!(main.members().len(), 12);
        assert_eq!(main.members()[0].chromosome(), alone.best().chromosome());
        assert_eq!(
            main.members()[0]
                .evaluation()
                .instances()
                .collect::<Vec<_>>(),
            ALL
        );
        assert!(
            main.members()[1..]
                .iter()
                .all(|m| m.chromosome().tags().iter().all(|&t| t == 1))
        );
        assert_eq!(d.seed_fitness, alone.best().fitness());
        assert_eq!(d.seed_fitness_after_insertion, main.members()[0].fitness());
        assert_eq!(
            (d.seed_births, d.seed_termination),
            (40, Termination::BirthBudget)
        );
        let o = run_quietly(&Protocol::Seeded(s), 8);
        assert_eq!(o.births, 40 + 20);
        assert_eq!(o.gene_share.len(), 2);
        assert!((o.gene_share.iter().sum::<f64>() - 1.0).abs() < 1e-12);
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
    fn adaptive_islands_find_the_hard_instances_and_count_the_probe() {
        let mut phase2 = islands(6, 10, f64::INFINITY, 0.0).phase2;
        phase2.max_births = 20;
        let a = Protocol::Adaptive(Adaptive {
            probe: 40,
            probe_top: 5,
            hard: 2,
            size: 10,
            max_births: 15,
            target: f64::INFINITY,
            merge_best: 5,
            phase2,
        });
        let o = run_quietly(&a, 6);
        let Detail::Islands(d) = &o.detail else {
            panic!("an island outcome")
        };
        let probe = d.probe.as_ref().expect("a probe");
        // Instances 2 and 3 are the synthetic task's hard ones (an obstacle to turn from).
        let mut chosen = probe.chosen.clone();
        chosen.sort_unstable();
        assert_eq!(chosen, [2, 3], "{probe:?}");
        assert!(probe.ratings[2].max(probe.ratings[3]) < probe.ratings[0].min(probe.ratings[1]));
        assert_eq!(probe.episodes, 40 * 4);
        assert_eq!(d.islands.len(), 2);
        for (island, &k) in d.islands.iter().zip(&probe.chosen) {
            assert_eq!(island.positions, [k]);
        }
        let phase1: u64 = d.islands.iter().map(|i| i.episodes).sum();
        let phase2 = o.history.iter().find(|r| r.phase == Phase::Phase2).unwrap();
        assert!(
            phase2.episodes > phase1 + probe.episodes,
            "the probe and merge count too"
        );
        assert_eq!(o.gene_share.len(), 2);
        let bad = Protocol::Adaptive(Adaptive {
            hard: 5,
            ..match a {
                Protocol::Adaptive(a) => a,
                _ => unreachable!(),
            }
        });
        let err = Plan::new(&setup(), &bad, 4, "arms.a.")
            .unwrap_err()
            .to_string();
        assert_eq!(err, "arms.a.hard = 5: must be 1 to the task's 4 positions");
    }

    #[test]
    fn progress_counts_every_birth_and_episode() {
        let p = Protocol::Islands(islands(6, 12, f64::INFINITY, 0.1));
        let plan = Plan::new(&setup(), &p, 4, "").unwrap();
        let mut seen = Vec::new();
        let o = run(&Synthetic, &plan, Seed::new(12), &mut |g| seen.push(g)).unwrap();
        assert!(seen.windows(2).all(|w| w[0].births <= w[1].births));
        assert!(seen.windows(2).all(|w| w[0].episodes <= w[1].episodes));
        let last = seen.last().unwrap();
        assert_eq!((last.births, last.episodes), (o.births, o.episodes));
        assert_eq!(o.births, 4 * 12 + 30);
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

    #[test]
    fn bad_protocols_are_refused_by_key_and_value() {
        let setup = setup();
        let refused = |p: Protocol| p.validate(&setup, 4, "arms.x.").unwrap_err().to_string();
        let with = |edit: fn(&mut Islands)| {
            let mut p = islands(8, 10, 325.0, 0.0);
            edit(&mut p);
            refused(Protocol::Islands(p))
        };
        assert_eq!(with(|p| p.size = 1), "arms.x.size = 1: must be at least 2");
        assert_eq!(
            with(|p| p.hop_probability = 1.5),
            "arms.x.hop_probability = 1.5: must be a probability in [0, 1]"
        );
        assert_eq!(
            with(|p| p.islands[2] = vec![1, 4]),
            "arms.x.islands[2] = [1, 4]: position 4: positions are 0 to 3"
        );
        assert_eq!(
            with(|p| p.phase2.positions = vec![0, 0]),
            "arms.x.phase2.positions = [0, 0]: position 0 appears twice"
        );
        assert_eq!(
            with(|p| p.merge_best = 9),
            "arms.x.merge_best = 9: must be 1 to the island size, 8"
        );
        assert_eq!(
            with(|p| p.islands.clear()),
            "arms.x.islands = 0 islands: must hold 1 to 65536 islands"
        );
        assert_eq!(
            with(|p| p.target = f64::NAN),
            "arms.x.target = NaN: must be a number"
        );
        assert_eq!(
            refused(standard(1, 10, 325.0)),
            "arms.x.population = 1: must be at least 2"
        );
        let big_tournament = Setup {
            ea: EaParams {
                tournament_size: 30,
                ..EaParams::default()
            },
            ..setup.clone()
        };
        let e = Protocol::Islands(islands(25, 10, 325.0, 0.0))
            .validate(&big_tournament, 4, "arms.x.")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "ea.tournament_size = 30: must not exceed the population, arms.x.size = 25"
        );
        let e = standard(3, 10, 325.0).validate(&setup, 4, "").unwrap_err();
        assert_eq!(e.key, "ea.crowding_factor");
        let seeded = Protocol::Seeded(Seeded {
            seed: Evolution {
                population: 10,
                positions: vec![],
                max_births: 1,
                target: 1.0,
                max_episodes: None,
            },
            standard: Evolution {
                population: 10,
                positions: ALL.to_vec(),
                max_births: 1,
                target: 1.0,
                max_episodes: None,
            },
        });
        assert_eq!(
            refused(seeded),
            "arms.x.seed.positions = []: must name at least one position"
        );
        let bad_setup = Setup {
            final_trials: 0,
            ..setup.clone()
        };
        assert_eq!(
            bad_setup.validate().unwrap_err().to_string(),
            "final_trials = 0: must be 1 to 100000"
        );
        // Sizes that would not fit in memory are refused before anything runs.
        let huge = Setup {
            final_trials: 3_000_000_000,
            ..setup.clone()
        };
        assert_eq!(huge.validate().unwrap_err().key, "final_trials");
        assert_eq!(
            refused(standard(3_000_000_000, 10, 325.0)),
            "arms.x.population = 3000000000: must be at most 100000"
        );
        assert_eq!(
            refused(standard(10, u64::MAX, 325.0)),
            "arms.x.max_births = 18446744073709551615: must be at most 100000000"
        );
        let many = Protocol::Islands(Islands {
            islands: (0..5000).map(|k| vec![k % 4]).collect(),
            ..islands(25, 10, 325.0, 0.0)
        });
        assert!(refused(many).contains("5000 islands of it exceed 100000"));
        let long = Protocol::Islands(Islands {
            max_births: MAX_BIRTHS,
            ..islands(8, 10, 325.0, 0.0)
        });
        let e = refused(long);
        assert!(e.contains("the run's total of births"), "{e}");
        let bad_ea = Setup {
            ea: EaParams {
                connectivity_flip_probability: 1.5,
                ..EaParams::default()
            },
            ..setup
        };
        assert_eq!(
            bad_ea.validate().unwrap_err().to_string(),
            "ea.connectivity_flip_probability = 1.5: must be a probability in [0, 1]"
        );
    }
}
