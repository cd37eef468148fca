//! The champion rule ([`Champion`]): a run's champion chosen the same way whatever the
//! method, by a fresh evaluation of the EA's fittest on every position ([`choose_champion`]),
//! and how it was chosen ([`ChampionOutcome`]).
//!
//! Without the rule the champion is the final population's best, as in the paper. The choice
//! draws from seeds of its own (`R/7/c`) after evolution has ended, so it changes nothing of
//! the evolution; ties go to the EA's fittest; its episodes are counted beside evolution's,
//! not in them.

use super::seeds::CHAMPION;
use crate::evolve::population::first_max;
use crate::evolve::{Evaluation, Individual, Task, fitness::evaluate_fresh_all};
use crate::seed::Seed;
use serde::{Deserialize, Serialize};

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

/// The champion of `candidates` (the fittest first) by the rule `c`, with how it was chosen.
pub(super) fn choose_champion<T: Task + ?Sized>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::synthetic::Synthetic;
    use crate::protocol::testing::*;
    use crate::protocol::{Detail, Plan, Setup, run};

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
}
