//! The paper's protocols (SPEC 10): standard, islands (phase 1, merge, phase 2), island
//! hopping, and seeded ("start from the hard instance"); and beyond the paper, multi-task
//! MAP-Elites and adaptive islands (islands on the positions a probe finds hard).
//!
//! A protocol is plain data: [`Protocol`], checked once by [`Protocol::validate`]. After that,
//! [`run`] cannot fail: it does no I/O, reads no clock and prints nothing; it reports progress
//! through a callback and returns everything a record needs as a [`RunOutcome`]. A run is a
//! pure function of (task, setup, protocol, seed), for any number of threads.
//!
//! [`run`]: fn@run
//!
//! # Files
//!
//! From what a run is asked to do up to the run itself; each uses only those above it:
//! - `seeds`: the numbers of the seed tree below.
//! - `champion`: the champion rule, [`Champion`], and how a run's champion was chosen.
//! - `setup`: the [`Setup`] and each protocol's parameters, as plain data; the paper's values.
//! - `plan`: the checks, and the [`Plan`] only they make.
//! - `probe`: the adaptive protocol's probe, which chooses the islands' positions.
//! - `outcome`: what a run reports and returns, [`Progress`], its history and [`RunOutcome`].
//! - `runner`: a run in progress, through which every population evolves.
//! - `islands`: phase 1 with hopping, the merge and phase 2.
//! - `seeded`: the seeded protocol's seed phase.
//! - `run`: [`run`], from a plan and a seed to an outcome.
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

mod champion;
mod islands;
mod outcome;
mod plan;
mod probe;
mod run;
mod runner;
mod seeded;
mod seeds;
mod setup;

pub use crate::param::ParamError;
pub use champion::{Champion, ChampionOutcome};
pub use outcome::{
    Detail, HistoryRow, IslandOutcome, IslandsOutcome, MERGE_CHECK_TRIALS, MapElitesOutcome,
    MergedMember, Phase, Progress, RunOutcome, SeededOutcome,
};
pub use plan::Plan;
pub(crate) use plan::one_to;
pub use probe::Probe;
pub use run::run;
pub use setup::{
    Adaptive, Evolution, FINAL_TRIALS, HOP_PROBABILITY, ISLAND_BIRTHS, ISLAND_SIZE, ISLANDS,
    Islands, MAX_BIRTHS, MERGE_BEST, MapElites, PAPER_RUNS, PHASE2_BIRTHS, Phase2, Protocol,
    ProtocolKind, SEED_POSITION, SEEDED_RUNS, STANDARD_BIRTHS, STANDARD_POPULATION, Seeded, Setup,
};

#[cfg(test)]
mod testing {
    use super::runner::Runner;
    use super::*;
    use crate::evolve::synthetic::Synthetic;
    use crate::seed::Seed;

    pub(super) const ALL: [usize; 4] = [0, 1, 2, 3];

    /// The paper's EA and network, with few final trials to keep tests quick.
    pub(super) fn setup() -> Setup {
        Setup {
            final_trials: 5,
            ..Setup::paper()
        }
    }

    pub(super) fn standard(population: usize, max_births: u64, target: f64) -> Protocol {
        Protocol::Standard(Evolution {
            population,
            positions: ALL.to_vec(),
            max_births,
            target,
            max_episodes: None,
        })
    }

    /// One island per synthetic instance.
    pub(super) fn islands(
        size: usize,
        max_births: u64,
        target: f64,
        hop_probability: f64,
    ) -> Islands {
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

    pub(super) fn run_quietly(protocol: &Protocol, seed: u64) -> RunOutcome {
        let plan = Plan::new(&setup(), protocol, 4, "").unwrap();
        run(&Synthetic, &plan, Seed::new(seed), &mut |_| {}).unwrap()
    }

    /// A runner that reports to no one (the closure is zero-sized: leaking it allocates nothing).
    pub(super) fn quiet() -> Runner<'static> {
        Runner {
            births: 0,
            episodes: 0,
            history: Vec::new(),
            progress: Box::leak(Box::new(|_| {})),
        }
    }
}
