//! A run in progress ([`Runner`]): its births and episodes so far, every phase and island
//! together, its fitness history, and the progress callback. Every population of a run
//! evolves through it, so that an episode budget counts the whole run and the callback
//! sees every birth.
//!
//! Its totals are those of every population started so far and of the probe; the merge's
//! check is counted apart, in its outcome. The callback is told them after every birth
//! (after every round in phase 1).

use super::outcome::{HistoryRow, Phase, Progress};
use crate::evolve::map_elites::Archive;
use crate::evolve::{Individual, Population, Stop, Task, Termination};

/// A run in progress: its totals so far, its history and its progress callback.
pub(super) struct Runner<'p> {
    pub(super) births: u64,
    pub(super) episodes: u64,
    pub(super) history: Vec<HistoryRow>,
    pub(super) progress: &'p mut dyn FnMut(Progress),
}

impl Runner<'_> {
    pub(super) fn row<T: Task + ?Sized>(&mut self, phase: Phase, index: usize, p: &Population<T>) {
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
    pub(super) fn archive_row<T: Task + ?Sized>(&mut self, a: &Archive<T>) {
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

    pub(super) fn report(&mut self) {
        (self.progress)(Progress {
            births: self.births,
            episodes: self.episodes,
        });
    }

    /// A population made (its initial evaluation spent) and about to evolve.
    pub(super) fn start<T: Task + ?Sized>(
        &mut self,
        phase: Phase,
        index: usize,
        p: &Population<T>,
    ) {
        self.episodes += p.episodes();
        self.row(phase, index, p);
        self.report();
    }

    /// Evolves `p` until an individual exceeds `target`, `max_births` births, or the run's
    /// episodes reach `max_episodes`.
    pub(super) fn evolve<T: Task + ?Sized>(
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

fn mean_fitness<T: Task + ?Sized>(p: &Population<T>) -> f64 {
    p.members().iter().map(Individual::fitness).sum::<f64>() / p.members().len() as f64
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::synthetic::Synthetic;
    use crate::protocol::testing::*;
    use crate::protocol::{Evolution, Plan, Protocol, run};
    use crate::seed::Seed;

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
}
