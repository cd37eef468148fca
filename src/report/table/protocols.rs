//! The sections of the protocols beyond the standard, one arm at a time, from what only
//! their records hold: for an island arm, which islands top the merged population and
//! whose genes fill the final one, and column D as the merge measured it beside every
//! merged member's check; for a seeded arm, each run's seed; for an adaptive arm, the
//! positions its probe rated hard. A record without its protocol's part is passed over.
//! The paper's own findings are quoted beside ours for the paper's task only (`papers`).

use super::cells::{decimals, mean, runs};
use crate::experiment::runner::ArmResults;
use crate::protocol::Protocol;
use std::fmt::Write as _;

fn percent(share: f64) -> String {
    format!("{:.0}%", 100.0 * share)
}

fn positions(p: &[usize]) -> String {
    let items: Vec<String> = p.iter().map(usize::to_string).collect();
    items.join(", ")
}

/// What the probes of an adaptive arm found: per position, its mean rating over the runs
/// and how often it was given an island.
pub(super) fn probe_markdown(arm: &ArmResults) -> String {
    let probes: Vec<_> = arm
        .records
        .iter()
        .filter_map(|r| r.islands.as_ref()?.probe.as_ref())
        .collect();
    let n = probes.first().map_or(0, |p| p.ratings.len());
    let mut s = format!(
        "## {}: the positions its probe found hard\n\n{} runs. A position's rating: the mean \
         fitness there of the probe's best; the lowest rated get islands.\n\n| | {} |\n|---|{}\n",
        arm.name,
        probes.len(),
        (0..n)
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(n)
    );
    let rating = |k: usize| mean(&probes.iter().map(|p| p.ratings[k]).collect::<Vec<_>>());
    let chosen = |k: usize| probes.iter().filter(|p| p.chosen.contains(&k)).count();
    let row = |cells: Vec<String>| cells.join(" | ");
    let _ = writeln!(
        s,
        "| mean rating | {} |\n| runs with an island | {} |",
        row((0..n).map(|k| decimals(rating(k), 1)).collect()),
        row((0..n).map(|k| chosen(k).to_string()).collect())
    );
    s
}

/// Which islands top the merged population, and whose genes fill the final population, over
/// the runs of an island arm.
pub(super) fn origins_markdown(arm: &ArmResults, papers: bool) -> String {
    let Protocol::Islands(p) = &arm.arm.protocol else {
        return String::new();
    };
    let done: Vec<_> = arm
        .records
        .iter()
        .filter_map(|r| r.islands.as_ref().map(|i| (r, i)))
        .collect();
    let n = p.islands.len();
    let (mut top, mut top5, mut largest) = (vec![0; n], vec![0; n], vec![0; n]);
    let (mut share, mut best_share) = (vec![0.0; n], vec![0.0; n]);
    for (r, islands) in &done {
        for m in &islands.merged {
            if m.rank == 0 {
                top[m.island] += 1;
            }
        }
        for (i, island) in islands.islands.iter().enumerate() {
            if island.contributed_top_rank < 5 {
                top5[i] += 1;
            }
        }
        let sources = &r.gene_sources;
        for (i, g) in sources.iter().enumerate() {
            share[i] += g.population / done.len() as f64;
            best_share[i] += g.best / done.len() as f64;
        }
        let biggest = (0..sources.len())
            .reduce(|a, b| {
                if sources[b].population > sources[a].population {
                    b
                } else {
                    a
                }
            })
            .expect("an island run has island sources");
        largest[biggest] += 1;
    }
    let mut s = format!(
        "## Island of origin: arm `{}` ({})\n\n",
        arm.name,
        runs(done.len())
    );
    s.push_str(
        "| island | positions | top of the merged population | in its top 5 | share of the final population's genes | largest source | share of the final best's genes |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for i in 0..n {
        let _ = writeln!(
            s,
            "| {i} | {} | {} | {} | {} | {} | {} |",
            positions(&p.islands[i]),
            top[i],
            top5[i],
            percent(share[i]),
            largest[i],
            percent(best_share[i])
        );
    }
    let mut by_top: Vec<usize> = (0..n).collect();
    by_top.sort_by_key(|&i| std::cmp::Reverse(top[i]));
    let mut by_share: Vec<usize> = (0..n).collect();
    by_share.sort_by(|&a, &b| share[b].total_cmp(&share[a]));
    let leaders: Vec<String> = by_top
        .iter()
        .take_while(|&&i| top[i] > 0)
        .take(3)
        .map(|&i| {
            format!(
                "island {i} (positions {}) in {}",
                positions(&p.islands[i]),
                top[i]
            )
        })
        .collect();
    let genes: Vec<String> = by_share
        .iter()
        .take(3)
        .map(|&i| format!("island {i} ({})", percent(share[i])))
        .collect();
    let _ = write!(
        s,
        "\nCounts are runs. Top of the merged population, just after the merge: {} of {} runs. \
         The final population's genes came mostly from {}.",
        leaders.join(", "),
        done.len(),
        genes.join(", ")
    );
    if papers {
        s.push_str(
            " (The paper: island 5 at the top in 4 of 8 runs; islands 1, 5 and 7 the major \
             source of the final population's genes.)",
        );
    }
    s.push('\n');
    s
}

/// The seeded arm's runs, beside the paper's "all between 319 and 326" for the paper's task.
pub(super) fn seeded_markdown(arm: &ArmResults, papers: bool) -> String {
    let mut s = format!(
        "## Seeded: arm `{}` ({})\n\n\
         | run | seed on its positions | seed after insertion | its rank | final overall | seed's share of the final genes |\n\
         |---|---|---|---|---|---|\n",
        arm.name,
        runs(arm.records.len())
    );
    for r in &arm.records {
        let Some(seeded) = &r.seeded else { continue };
        let seed_share = r.gene_sources.first().map_or(0.0, |g| g.population);
        let _ = writeln!(
            s,
            "| {} | {:.1} | {:.1} | {} | {:.1} | {} |",
            r.run,
            seeded.seed_fitness,
            seeded.seed_fitness_after_insertion,
            seeded.seed_rank_after_insertion,
            r.final_fitness,
            percent(seed_share)
        );
    }
    if papers {
        s.push_str("\nThe paper: five runs, final fitness \"all between 319 and 326\".\n");
    }
    s
}

/// Column D two ways, island by island: as Table 1 has it (the merge's re-evaluation: 1
/// trial a position, 10 above the re-trial threshold, 100 for the best) and with every merged
/// member given at least [`crate::protocol::MERGE_CHECK_TRIALS`] trials a position.
pub(super) fn checked_d_markdown(arm: &ArmResults) -> String {
    let runs: Vec<_> = arm
        .records
        .iter()
        .filter_map(|r| r.islands.as_ref())
        .collect();
    let mut s = format!(
        "### Column D measured alike: arm `{}` ({} runs)\n\nD: the best, after the merge, of \
         the individuals an island contributed, on all of phase 2's positions; as the merge \
         measured them (Table 1), and with every merged member given at least {trials} trials \
         a position. The check cost {} episodes a run, apart from the run's.\n\n\
         | island | positions | D | D, at least {trials} trials |\n|---|---|---|---|\n",
        arm.name,
        runs.len(),
        decimals(
            mean(
                &runs
                    .iter()
                    .map(|r| r.check_episodes as f64)
                    .collect::<Vec<_>>()
            ),
            0
        ),
        trials = crate::protocol::MERGE_CHECK_TRIALS,
    );
    let islands = runs.first().map_or(0, |r| r.islands.len());
    for k in 0..islands {
        let own: Vec<_> = runs.iter().filter_map(|r| r.islands.get(k)).collect();
        let d: Vec<f64> = own.iter().map(|i| i.contributed_best).collect();
        let checked: Vec<f64> = own.iter().map(|i| i.contributed_best_checked).collect();
        let _ = writeln!(
            s,
            "| {k} | {} | {} | {} |",
            own.first()
                .map_or_else(String::new, |i| positions(&i.positions)),
            decimals(mean(&d), 1),
            decimals(mean(&checked), 1)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::testing::{island_run, results};
    use super::*;
    use crate::experiment::RunRecord;

    #[test]
    fn column_d_is_shown_both_ways_island_by_island() {
        let islands: Vec<RunRecord> = (0..2).map(|k| island_run(k, 300.0, 310.0, 0)).collect();
        let r = results(vec![], islands);
        let s = checked_d_markdown(&r.arms[0]);
        assert!(
            s.contains("(2 runs)") && s.contains("cost 700 episodes"),
            "{s}"
        );
        assert!(s.contains("| 0 | 0 | 310.0 | 290.0 |"), "{s}");
        assert!(s.contains("| 8 | 8 | 318.0 | 298.0 |"), "{s}");
    }

    #[test]
    fn origins_count_the_top_of_the_merge_and_the_gene_sources() {
        let islands = vec![
            island_run(0, 300.0, 100.0, 5),
            island_run(1, 300.0, 100.0, 5),
            island_run(2, 300.0, 100.0, 7),
        ];
        let r = results(vec![], islands);
        let md = origins_markdown(&r.arms[0], true);
        assert!(md.contains("| 5 | 5 | 2 | 2 | 42% | 2 | 67% |"), "{md}");
        assert!(md.contains("| 7 | 7 | 1 | 1 | 23% | 1 | 33% |"), "{md}");
        assert!(md.contains("| 0 | 0 | 0 | 0 | 5% | 0 | 0% |"), "{md}");
        assert!(
            md.contains("island 5 (positions 5) in 2, island 7 (positions 7) in 1 of 3 runs"),
            "{md}"
        );
    }
}
