//! The adaptive protocol's probe ([`probe`]): random individuals, one fresh trial each on
//! every position, rate each position by the mean of their best there; the `hard` rated
//! lowest get the islands. What it found is kept in the run's outcome as a [`Probe`].
//!
//! Nothing tells it which positions are hard. Ties go to the lower position; its episodes
//! are the run's.

use super::plan::VALIDATED;
use super::seeds::PROBE;
use super::setup::{Adaptive, Setup};
use crate::evolve::{Chromosome, Task, fitness::evaluate_fresh_all};
use crate::seed::Seed;
use serde::{Deserialize, Serialize};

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

/// The adaptive protocol's probe (see [`Adaptive`]).
pub(super) fn probe<T: Task + ?Sized>(task: &T, setup: &Setup, a: &Adaptive, seed: Seed) -> Probe {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::testing::*;
    use crate::protocol::{Detail, Phase, Plan, Protocol};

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
}
