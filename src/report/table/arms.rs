//! Every arm's own tables, its runs described rather than tested: final fitness per
//! position and overall (mean and sd over runs); how the runs ended, phase by phase (at the
//! target, on the birth budget, on the episode budget); and what they spent (births,
//! episodes of evolution, of the champion rule and of the final evaluation). Arms without
//! finished runs are left out, but for the spend, which lists every arm with its runs done
//! of those planned.

use super::cells::{decimals, final_at, mean, sd};
use super::table1::is_papers;
use crate::evolve::Termination;
use crate::experiment::RunRecord;
use crate::experiment::runner::{ArmResults, Results};
use crate::protocol::Protocol;
use std::fmt::Write as _;

/// Every arm's final overall fitness, births and episodes.
pub(super) fn arms_markdown(results: &Results) -> String {
    let mut s = String::from(
        "## All arms\n\nWhat each arm's runs spent, on average: births and episodes of \
         evolution, the champion rule's episodes (if the experiment has one) and the final \
         evaluation's.\n\n\
         | arm | protocol | runs | overall fitness, mean | sd | births, mean | episodes, mean \
         | champion episodes | final episodes |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for a in &results.arms {
        let of = |f: fn(&RunRecord) -> f64| a.records.iter().map(f).collect::<Vec<f64>>();
        let one = decimals;
        let runs = if a.missing.is_empty() {
            a.records.len().to_string()
        } else {
            format!("{} of {}", a.records.len(), a.arm.runs)
        };
        let champion = of(|r| r.champion.as_ref().map_or(0.0, |c| c.episodes as f64));
        let _ = writeln!(
            s,
            "| {} | {} | {runs} | {} | {} | {} | {} | {} | {} |",
            a.name,
            a.arm.protocol.name(),
            one(mean(&of(|r| r.final_fitness)), 1),
            one(sd(&of(|r| r.final_fitness)), 1),
            one(mean(&of(|r| r.births as f64)), 0),
            one(mean(&of(|r| r.episodes as f64)), 0),
            one(mean(&champion), 0),
            one(mean(&of(|r| r.final_episodes as f64)), 0)
        );
    }
    s
}

/// Every arm's final fitness (fresh trials, as Table 1), per position and overall: the mean
/// over runs and, below it, the sample sd; for two arms or more (for any arm if the task is
/// not the paper's, which has no Table 1).
pub(super) fn by_arm_markdown(results: &Results) -> Option<String> {
    let arms: Vec<&ArmResults> = results
        .arms
        .iter()
        .filter(|a| !a.records.is_empty())
        .collect();
    let fewest = if is_papers(results) { 2 } else { 1 };
    if arms.len() < fewest {
        return None;
    }
    let positions = results.experiment.instances();
    let mut s = format!(
        "## Final fitness by arm\n\nEach run's champion over fresh trials, per position and \
         overall: mean over runs (sd).\n\n| arm | runs | {} | overall |\n|---|---|{}---|\n",
        (0..positions)
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(positions)
    );
    let cell = |values: &[f64]| match (mean(values), sd(values)) {
        (Some(m), Some(d)) => format!("{m:.1} ({d:.1})"),
        (Some(m), None) => format!("{m:.1}"),
        _ => String::new(),
    };
    for a in arms {
        let at =
            |k: usize| -> Vec<f64> { a.records.iter().filter_map(|r| final_at(r, k)).collect() };
        let overall: Vec<f64> = a.records.iter().map(|r| r.final_fitness).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            a.name,
            a.records.len(),
            (0..positions)
                .map(|k| cell(&at(k)))
                .collect::<Vec<_>>()
                .join(" | "),
            cell(&overall)
        );
    }
    Some(s)
}

/// `target / budget`: how many of `terminations` stopped at the target and how many on the
/// birth budget; with `episodes`, `target / births / episodes`, the last on the episode
/// budget.
fn ended(terminations: impl Iterator<Item = Termination>, episodes: bool) -> String {
    let mut counts = [0; 3];
    for t in terminations {
        counts[match t {
            Termination::TargetReached => 0,
            Termination::BirthBudget => 1,
            Termination::EpisodeBudget => 2,
        }] += 1;
    }
    let [target, births, spent] = counts;
    if episodes {
        format!("{target} / {births} / {spent}")
    } else {
        format!("{target} / {births}")
    }
}

/// How every arm's runs ended, phase by phase: at the target or on the birth budget (or the
/// episode budget, when some run has one). A run that stops at the target spends less than
/// its budget, so arms that end differently did not spend the same; read their comparison
/// with this beside it.
pub(super) fn endings_markdown(results: &Results) -> String {
    let episodes = results.arms.iter().any(|a| {
        a.records
            .iter()
            .any(|r| r.termination == Termination::EpisodeBudget)
    });
    let cell = if episodes {
        "at the target / on the birth budget / on the episode budget"
    } else {
        "at the target / on the birth budget"
    };
    let mut s = format!(
        "## How the runs ended\n\nEach cell: {cell}.\n\n\
         | arm | protocol | runs | last phase | phase 1, islands of all runs | seed phase |\n\
         |---|---|---|---|---|---|\n",
    );
    let ended = |t: &mut dyn Iterator<Item = Termination>| ended(t, episodes);
    for a in results.arms.iter().filter(|a| !a.records.is_empty()) {
        let last = ended(&mut a.records.iter().map(|r| r.termination));
        let islands = a.records.iter().filter_map(|r| r.islands.as_ref());
        let phase1 = match a.arm.protocol {
            Protocol::Islands(_) | Protocol::Adaptive(_) => {
                ended(&mut islands.flat_map(|i| i.islands.iter().map(|k| k.termination)))
            }
            _ => "-".to_owned(),
        };
        let seed = match a.arm.protocol {
            Protocol::Seeded(_) => ended(
                &mut a
                    .records
                    .iter()
                    .filter_map(|r| r.seeded.as_ref())
                    .map(|d| d.seed_termination),
            ),
            _ => "-".to_owned(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {last} | {phase1} | {seed} |",
            a.name,
            a.arm.protocol.name(),
            a.records.len()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::testing::{island_run, record, results};
    use super::*;
    use crate::experiment::Experiment;

    #[test]
    fn every_arm_gets_its_final_fitness_per_position_and_its_spend() {
        let experiment = Experiment::table1();
        let arm = |name: &str, k: f64| ArmResults {
            name: name.into(),
            arm: experiment.arm("standard").unwrap().clone(),
            missing: vec![],
            records: [0.0, 10.0]
                .into_iter()
                .enumerate()
                .map(|(run, d)| {
                    let mut per = [k; 9];
                    per[4] = k + d;
                    let mut r = record(name, "standard", run as u32, per);
                    r.champion = Some(crate::protocol::ChampionOutcome {
                        trials: 10,
                        candidates: vec![1.0, 2.0],
                        chosen: 1,
                        episodes: 180 * (run as u64 + 1),
                    });
                    r
                })
                .collect(),
        };
        let mut r = results(vec![], vec![]);
        assert_eq!(by_arm_markdown(&r), None);
        r.arms = vec![arm("lexicase", 300.0), arm("tournament", 200.0)];
        let s = by_arm_markdown(&r).unwrap();
        let row = s.lines().find(|l| l.starts_with("| lexicase |")).unwrap();
        let cells: Vec<&str> = row.split(" | ").collect();
        // Position 4: 300 and 310, sd 7.07; overall 300 and 301.1.
        assert_eq!(cells[1], "2");
        assert_eq!(cells[2], "300.0 (0.0)");
        assert_eq!(cells[6], "305.0 (7.1)");
        assert_eq!(cells[11], "300.6 (0.8) |");
        let spend = arms_markdown(&r);
        let row = spend
            .lines()
            .find(|l| l.starts_with("| tournament |"))
            .unwrap();
        assert!(row.ends_with("| 270 | 900 |"), "{row}");
    }

    #[test]
    fn the_endings_count_each_phase_at_the_target_and_on_the_budget() {
        let mut standard: Vec<RunRecord> = (0..3)
            .map(|k| record("standard", "standard", k, [300.0; 9]))
            .collect();
        standard[1].termination = Termination::TargetReached;
        let mut islands: Vec<RunRecord> = (0..2).map(|k| island_run(k, 300.0, 310.0, 0)).collect();
        if let Some(i) = islands[0].islands.as_mut() {
            i.islands[4].termination = Termination::BirthBudget;
        }
        let s = endings_markdown(&results(standard, islands));
        assert!(
            s.contains("budget.\n\n| arm | protocol | runs | last phase |"),
            "{s}"
        );
        assert!(
            s.contains("| islands | islands | 2 | 0 / 2 | 17 / 1 | - |"),
            "{s}"
        );
        assert!(
            s.contains("| standard | standard | 3 | 1 / 2 | - | - |"),
            "{s}"
        );
    }
}
