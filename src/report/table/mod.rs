//! Table 1 of the paper from a results directory, beside the paper's own values, and the
//! island-of-origin findings; as Markdown and CSV.
//!
//! Columns (SPEC 11), over the runs of an arm:
//! - A, B: mean and sample standard deviation of the standard protocol's final best's
//!   fitness on each position (a mean over fresh trials);
//! - C: per island, the mean of the island's best at the end of phase 1, on its own position;
//! - D: per island, the mean of the best overall fitness, after the merge's re-evaluation, of
//!   the individuals that island contributed;
//! - E, F: as A and B, for the island protocol.
//!
//! Row k of C and D is the island whose positions are exactly `[k]`; with no such island the
//! cells are empty. The overall row: A and E are the mean over runs of the overall fitness
//! (the 9-position mean); B and F are the standard deviation over all position x run values.
//! That is what the paper's 51.9 and 55.8 must be: from its own columns, the pooled sd over
//! positions and runs is 50.3 (A, B) and 54.8 (E, F), while the sd over runs of the overall
//! mean cannot exceed the mean of the per-position sds, 16.3 and 23.9. The Markdown gives the
//! sd over runs of the overall mean as well.

mod cells;

use crate::evolve::Termination;
use crate::experiment::runner::{ArmResults, Results};
use crate::experiment::{ExperimentError, RunRecord};
use crate::files::FileError;
use crate::protocol::{Protocol, ProtocolKind};
use crate::stats::{BIMODAL, Summary, bimodality, holm, mann_whitney, vargha_delaney};
use cells::{decimals, label, mean, runs, sd};
use std::fmt::Write as _;
use std::path::Path;

pub(crate) use cells::final_at;

/// Table 1 of the paper, positions 0 to 8, columns A to F. \[paper\]
pub const PAPER_POSITIONS: [[f64; 6]; 9] = [
    [351.0, 8.4, 351.7, 133.0, 357.1, 9.7],
    [335.1, 8.4, 332.7, 191.4, 346.0, 7.3],
    [250.0, 11.1, 213.4, 143.4, 244.8, 11.3],
    [308.0, 24.2, 256.9, 158.0, 294.2, 50.4],
    [374.8, 5.6, 354.8, 65.4, 367.4, 5.5],
    [231.2, 22.0, 236.4, 237.8, 253.5, 17.1],
    [284.3, 46.0, 196.0, 139.6, 268.5, 73.7],
    [339.2, 6.5, 324.5, 207.9, 344.0, 6.1],
    [348.2, 14.9, 356.2, 92.0, 338.2, 34.3],
];

/// Table 1 of the paper, the overall row: A, B, E and F; C and D have none. \[paper\]
pub const PAPER_OVERALL: [Option<f64>; 6] =
    [Some(313.5), Some(51.9), None, None, Some(312.6), Some(55.8)];

/// The header of `table.csv`.
pub const CSV_HEADER: &str = "position,A,B,C,D,E,F,paper_A,paper_B,paper_C,paper_D,paper_E,paper_F";

/// One row of Table 1: ours and the paper's, `None` where there is no value.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The position, `None` for the overall row.
    pub position: Option<usize>,
    pub ours: [Option<f64>; 6],
    pub paper: [Option<f64>; 6],
}

/// The arm that fills some of the columns, and its runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    pub arm: String,
    pub runs: usize,
}

/// Table 1: positions 0 to 8, then the overall row.
#[derive(Clone, Debug, PartialEq)]
pub struct Table1 {
    pub rows: Vec<Row>,
    /// The standard arm (A, B) and the island arm (C to F).
    pub standard: Option<Source>,
    pub islands: Option<Source>,
    /// The sd over runs of the overall fitness, standard and islands.
    pub overall_sd_over_runs: [Option<f64>; 2],
}

/// A report that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Results(#[from] ExperimentError),
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{dir}: no finished runs to report")]
    NoRuns { dir: String },
    #[error(transparent)]
    Controller(#[from] crate::controller::ControllerFileError),
    #[error("{path}: line {line}: {message}")]
    Malformed {
        path: String,
        line: usize,
        message: String,
    },
}

/// The arm of a kind that fills the table: the one named after the protocol, else the first
/// by name; only arms with finished runs.
fn pick(results: &Results, kind: ProtocolKind) -> Option<&ArmResults> {
    let candidates = || {
        results
            .arms
            .iter()
            .filter(move |a| a.arm.protocol.kind() == kind && !a.records.is_empty())
    };
    candidates()
        .find(|a| a.name == kind.name())
        .or_else(|| candidates().next())
}

impl Table1 {
    pub fn build(results: &Results) -> Table1 {
        let standard = pick(results, ProtocolKind::Standard);
        let islands = pick(results, ProtocolKind::Islands);
        let mut rows: Vec<Row> = (0..PAPER_POSITIONS.len())
            .map(|k| Row {
                position: Some(k),
                ours: [None; 6],
                paper: PAPER_POSITIONS[k].map(Some),
            })
            .chain(std::iter::once(Row {
                position: None,
                ours: [None; 6],
                paper: PAPER_OVERALL,
            }))
            .collect();
        let mut overall_sd_over_runs = [None; 2];
        for (slot, (arm, column)) in [(standard, 0), (islands, 4)].into_iter().enumerate() {
            let Some(arm) = arm else { continue };
            let mut pooled = Vec::new();
            for (k, row) in rows.iter_mut().take(PAPER_POSITIONS.len()).enumerate() {
                let values: Vec<f64> = arm.records.iter().filter_map(|r| final_at(r, k)).collect();
                row.ours[column] = mean(&values);
                row.ours[column + 1] = sd(&values);
                pooled.extend(values);
            }
            let overall: Vec<f64> = arm.records.iter().map(|r| r.final_fitness).collect();
            let last = rows.last_mut().expect("the overall row");
            last.ours[column] = mean(&overall);
            last.ours[column + 1] = sd(&pooled);
            overall_sd_over_runs[slot] = sd(&overall);
        }
        if let Some(arm) = islands {
            for (k, row) in rows.iter_mut().take(PAPER_POSITIONS.len()).enumerate() {
                let own: Vec<_> = arm
                    .records
                    .iter()
                    .filter_map(|r| r.islands.as_ref())
                    .filter_map(|i| i.islands.iter().find(|i| i.positions == [k]))
                    .collect();
                let c: Vec<f64> = own.iter().map(|i| i.best_fitness).collect();
                let d: Vec<f64> = own.iter().map(|i| i.contributed_best).collect();
                row.ours[2] = mean(&c);
                row.ours[3] = mean(&d);
            }
        }
        let source = |a: &ArmResults| Source {
            arm: a.name.clone(),
            runs: a.records.len(),
        };
        Table1 {
            rows,
            standard: standard.map(source),
            islands: islands.map(source),
            overall_sd_over_runs,
        }
    }

    /// The table as CSV: [`CSV_HEADER`], positions 0 to 8, then `overall`; empty cells where
    /// there is no value.
    pub fn to_csv(&self) -> String {
        let cell = |v: Option<f64>| v.map(|v| format!("{v:.2}")).unwrap_or_default();
        let mut s = format!("{CSV_HEADER}\n");
        for row in &self.rows {
            let label = label(row.position);
            let cells: Vec<String> = row
                .ours
                .iter()
                .chain(&row.paper)
                .map(|&v| cell(v))
                .collect();
            let _ = writeln!(s, "{label},{}", cells.join(","));
        }
        s
    }

    /// The table as Markdown, each cell ours with the paper's in parentheses.
    pub fn to_markdown(&self) -> String {
        let one = |v: Option<f64>| decimals(v, 1);
        let source = |s: &Option<Source>| {
            s.as_ref().map_or_else(
                || "no finished runs".to_owned(),
                |s| format!("arm `{}`, {}", s.arm, runs(s.runs)),
            )
        };
        let mut s = String::from("# Table 1\n\n");
        let _ = writeln!(
            s,
            "Columns A and B: {}; C to F: {}. Each cell: ours (the paper's).\n",
            source(&self.standard),
            source(&self.islands)
        );
        s.push_str("| position | A | B | C | D | E | F |\n|---|---|---|---|---|---|---|\n");
        for row in &self.rows {
            let label = label(row.position);
            let cells: Vec<String> = row
                .ours
                .iter()
                .zip(&row.paper)
                .map(|(&o, &p)| match (o, p) {
                    (None, None) => String::new(),
                    _ => format!("{} ({})", one(o), one(p)),
                })
                .collect();
            let _ = writeln!(s, "| {label} | {} |", cells.join(" | "));
        }
        let _ = write!(
            s,
            "\nA, B: mean and sd over runs of the final best's fitness on each position, a mean \
             over fresh trials. C: each island's best at the end of phase 1, on its own \
             position. D: the best, after the merge's re-evaluation on all positions, of the \
             individuals that island contributed. E, F: as A, B, with islands. Overall: A and \
             E are the mean over runs of the 9-position mean; B and F the sd over all \
             position x run values, as the paper's appear to be; the sd over runs of the \
             9-position mean is {} (A) and {} (E).\n",
            one(self.overall_sd_over_runs[0]),
            one(self.overall_sd_over_runs[1])
        );
        s
    }
}

fn percent(share: f64) -> String {
    format!("{:.0}%", 100.0 * share)
}

fn positions(p: &[usize]) -> String {
    let items: Vec<String> = p.iter().map(usize::to_string).collect();
    items.join(", ")
}

/// What the probes of an adaptive arm found: per position, its mean rating over the runs
/// and how often it was given an island.
fn probe_markdown(arm: &ArmResults) -> String {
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
fn origins_markdown(arm: &ArmResults, papers: bool) -> String {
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
fn seeded_markdown(arm: &ArmResults, papers: bool) -> String {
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

/// Every arm's final overall fitness, births and episodes.
fn arms_markdown(results: &Results) -> String {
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

/// An arm's runs' final fitness on position `k`, or overall (`None`).
fn finals(a: &ArmResults, k: Option<usize>) -> Vec<f64> {
    a.records
        .iter()
        .map(|r| match k {
            Some(k) => final_at(r, k).unwrap_or(f64::NAN),
            None => r.final_fitness,
        })
        .collect()
}

/// The island arm against every other arm, position by position and overall: A12 (the
/// probability that an island run beats a run of the other arm) and a two-sided
/// Mann-Whitney U test, Holm-corrected over every cell of the table; for an island arm
/// beside two other arms or more.
fn islands_against_markdown(results: &Results) -> Option<String> {
    let islands = pick(results, ProtocolKind::Islands)?;
    let others: Vec<&ArmResults> = results
        .arms
        .iter()
        .filter(|a| a.name != islands.name && !a.records.is_empty())
        .collect();
    if others.len() < 2 {
        return None;
    }
    let positions = results.experiment.instances();
    let cells: Vec<Option<usize>> = (0..positions).map(Some).chain([None]).collect();
    let tests: Vec<Vec<Option<(f64, f64)>>> = others
        .iter()
        .map(|o| {
            cells
                .iter()
                .map(|&k| {
                    let (x, y) = (finals(islands, k), finals(o, k));
                    Some((mann_whitney(&x, &y)?.p, vargha_delaney(&x, &y)?))
                })
                .collect()
        })
        .collect();
    let ps: Vec<f64> = tests.iter().flatten().flatten().map(|t| t.0).collect();
    let mut corrected = holm(&ps).into_iter();
    let mut s = format!(
        "## Islands against every other arm\n\nArm `{}` against each arm, per position and \
         overall: A12, the probability that an island run's final fitness beats the other \
         arm's (below 0.5: the other arm does better), from {} runs of each; * where a \
         two-sided Mann-Whitney U test is significant at 0.05 after Holm's correction over \
         all {} cells.\n\n| against | {} | overall |\n|---|{}---|\n",
        islands.name,
        islands.records.len(),
        ps.len(),
        (0..positions)
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(positions)
    );
    for (o, row) in others.iter().zip(tests) {
        let row: Vec<String> = row
            .into_iter()
            .map(|t| match t {
                Some((_, a12)) => {
                    let p = corrected.next().unwrap_or(1.0);
                    format!("{a12:.2}{}", if p < 0.05 { "*" } else { "" })
                }
                None => String::new(),
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} ({}) | {} |",
            o.name,
            o.records.len(),
            row.join(" | ")
        );
    }
    Some(s)
}

/// Every arm's final fitness (fresh trials, as Table 1), per position and overall: the mean
/// over runs and, below it, the sample sd; for two arms or more (for any arm if the task is
/// not the paper's, which has no Table 1).
fn by_arm_markdown(results: &Results) -> Option<String> {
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

/// Column D two ways, island by island: as Table 1 has it (the merge's re-evaluation: 1
/// trial a position, 10 above the re-trial threshold, 100 for the best) and with every merged
/// member given at least [`crate::protocol::MERGE_CHECK_TRIALS`] trials a position.
fn checked_d_markdown(arm: &ArmResults) -> String {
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
fn endings_markdown(results: &Results) -> String {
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

/// Whether `results` are of the paper's task, the one Table 1 and Figure 3 are about.
pub(crate) fn is_papers(results: &Results) -> bool {
    results.experiment.task() == crate::experiment::config::BOX_PUSHING
}

/// The whole report of `results` as Markdown: Table 1 (the paper's task only), then each island arm's origins, each
/// seeded arm's runs, every pair of arms compared (three arms or more), how every arm's runs
/// ended, and every arm's totals.
pub fn report_markdown(results: &Results) -> String {
    let mut s = if is_papers(results) {
        Table1::build(results).to_markdown()
    } else {
        format!(
            "# Results\n\nTask `{}`, {} instances (the positions below): not the paper's \
             task, so no Table 1 beside the paper's.\n",
            results.experiment.task(),
            results.experiment.instances()
        )
    };
    for part in [
        is_papers(results)
            .then(|| spread_markdown(results))
            .flatten(),
        comparison_markdown(results),
    ]
    .into_iter()
    .flatten()
    {
        s.push('\n');
        s.push_str(&part);
    }
    for a in results.arms.iter().filter(|a| !a.records.is_empty()) {
        let part = match a.arm.protocol {
            Protocol::Islands(_) => {
                origins_markdown(a, is_papers(results)) + "\n" + &checked_d_markdown(a)
            }
            Protocol::Seeded(_) => seeded_markdown(a, is_papers(results)),
            Protocol::Adaptive(_) => probe_markdown(a),
            Protocol::Standard(_) | Protocol::MapElites(_) => continue,
        };
        s.push('\n');
        s.push_str(&part);
    }
    for part in [
        by_arm_markdown(results),
        islands_against_markdown(results),
        pairwise_markdown(results),
    ]
    .into_iter()
    .flatten()
    {
        s.push('\n');
        s.push_str(&part);
    }
    s.push('\n');
    s.push_str(&endings_markdown(results));
    s.push('\n');
    s.push_str(&arms_markdown(results));
    s
}

/// Per position, how the runs of Table 1's two arms spread: each arm's sd over runs (B and
/// F, beside the paper's), the bimodality coefficient and the range of its runs' final
/// fitness. A hard position in the paper's sense is one some runs solve and others fail:
/// a large sd from two groups of runs, which the coefficient tells from an even spread.
/// `None` without either arm's runs.
fn spread_markdown(results: &Results) -> Option<String> {
    // Each arm with the column of its sd in the paper's table.
    let present: Vec<(&ArmResults, usize, &str)> = [
        (pick(results, ProtocolKind::Standard), 1, "B"),
        (pick(results, ProtocolKind::Islands), 5, "F"),
    ]
    .into_iter()
    .filter_map(|(a, c, n)| a.map(|a| (a, c, n)))
    .collect();
    if present.is_empty() {
        return None;
    }
    let mut s = String::from(
        "## Spread over runs\n\nPer position, the runs' final fitness: the sd over runs (ours \
         (the paper's)), the bimodality coefficient BC ((g1^2 + 1) / (g2 + 3) of the runs' \
         values: 1/3 for a normal spread, 5/9 for an even one, 1 for two equal groups; above ",
    );
    let _ = write!(
        s,
        "{BIMODAL:.3} suggests two groups of runs, a position some runs solve and others fail, \
         or one long tail), and the range.\n\n| position |"
    );
    for (arm, _, name) in &present {
        let _ = write!(s, " `{}`: {name} | BC | range |", arm.name);
    }
    s.push_str("\n|---|");
    s.push_str(&"---|---|---|".repeat(present.len()));
    s.push('\n');
    for (k, paper) in PAPER_POSITIONS.iter().enumerate() {
        let _ = write!(s, "| {k} |");
        for (arm, column, _) in &present {
            let values: Vec<f64> = arm.records.iter().filter_map(|r| final_at(r, k)).collect();
            let range = Summary::of(&values).map_or_else(
                || "–".to_owned(),
                |v| format!("{:.0} to {:.0}", v.min, v.max),
            );
            let _ = write!(
                s,
                " {} ({:.1}) | {} | {range} |",
                decimals(sd(&values), 1),
                paper[*column],
                decimals(bimodality(&values), 2)
            );
        }
        s.push('\n');
    }
    Some(s)
}

/// Per position and overall, the island protocol against the standard: a Mann-Whitney U
/// test of the runs' final fitness and the Vargha-Delaney A12 (the probability that an
/// island run beats a standard run; 0.5 is no difference). The paper did no test. `None`
/// without both protocols' runs.
fn comparison_markdown(results: &Results) -> Option<String> {
    let (standard, islands) = (
        pick(results, ProtocolKind::Standard)?,
        pick(results, ProtocolKind::Islands)?,
    );
    let at = finals;
    let mut s = format!(
        "## Islands against standard\n\nArm `{}` ({} runs) against arm `{}` ({} runs), per \
         position and overall: the runs' final fitness compared by a two-sided Mann-Whitney U \
         test, and A12, the probability that an island run beats a standard run (0.5: no \
         difference; 0.71 or more, or 0.29 or less, is a large effect by Vargha and \
         Delaney's thresholds). p (Holm): the per-position p-values corrected together \
         by Holm's step-down method; the overall test is a single one.\n\n| position | A \
         (standard) | E (islands) | U | p | p (Holm) | A12 |\n|---|---|---|---|---|---|---|\n",
        islands.name,
        islands.records.len(),
        standard.name,
        standard.records.len()
    );
    let rows: Vec<_> = (0..results.experiment.instances())
        .map(Some)
        .chain([None])
        .filter_map(|k| {
            let (e, a) = (at(islands, k), at(standard, k));
            let tests = (mann_whitney(&e, &a), vargha_delaney(&e, &a));
            let (Some(test), Some(a12)) = tests else {
                return None;
            };
            Some((k, mean(&a), mean(&e), test, a12))
        })
        .collect();
    let positions: Vec<f64> = rows
        .iter()
        .filter(|r| r.0.is_some())
        .map(|r| r.3.p)
        .collect();
    let mut corrected = holm(&positions).into_iter();
    for (k, a, e, test, a12) in rows {
        let holm = match k {
            Some(_) => corrected
                .next()
                .map_or_else(String::new, |p| format!("{p:.3}")),
            None => "–".to_owned(),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {:.1} | {:.3}{} | {holm} | {a12:.2} |\n",
            label(k),
            decimals(a, 1),
            decimals(e, 1),
            test.u,
            test.p,
            if test.exact { "" } else { " (normal approx.)" }
        ));
    }
    Some(s)
}

/// Every pair of arms, by their runs' final overall fitness (the 9-position mean over fresh
/// trials): a two-sided Mann-Whitney U test, the p-values of all pairs corrected together by
/// Holm's method, and A12 (the probability that a run of the first arm beats a run of the
/// second). `None` with fewer than three arms with runs (two are compared position by
/// position by [`comparison_markdown`] where they are islands and standard).
fn pairwise_markdown(results: &Results) -> Option<String> {
    let arms: Vec<&ArmResults> = results
        .arms
        .iter()
        .filter(|a| !a.records.is_empty())
        .collect();
    if arms.len() < 3 {
        return None;
    }
    let overall =
        |a: &ArmResults| -> Vec<f64> { a.records.iter().map(|r| r.final_fitness).collect() };
    let pairs: Vec<_> = arms
        .iter()
        .enumerate()
        .flat_map(|(i, a)| arms[i + 1..].iter().map(move |b| (*a, *b)))
        .filter_map(|(a, b)| {
            let (x, y) = (overall(a), overall(b));
            Some((
                a,
                b,
                mean(&x)?,
                mean(&y)?,
                mann_whitney(&x, &y)?,
                vargha_delaney(&x, &y)?,
            ))
        })
        .collect();
    let corrected = holm(&pairs.iter().map(|p| p.4.p).collect::<Vec<_>>());
    let mut s = format!(
        "## Every pair of arms\n\nThe runs' final overall fitness, arm against arm: a two-sided \
         Mann-Whitney U test, p (Holm) corrected over all {} pairs, and A12, the probability \
         that a run of the first arm beats a run of the second (0.5: no difference).\n\n\
         | first | second | mean (first) | mean (second) | U | p | p (Holm) | A12 |\n\
         |---|---|---|---|---|---|---|---|\n",
        pairs.len()
    );
    for ((a, b, ma, mb, test, a12), holm) in pairs.iter().zip(corrected) {
        let _ = writeln!(
            s,
            "| {} ({}) | {} ({}) | {ma:.1} | {mb:.1} | {:.1} | {:.3}{} | {holm:.3} | {a12:.2} |",
            a.name,
            a.records.len(),
            b.name,
            b.records.len(),
            test.u,
            test.p,
            if test.exact { "" } else { " (normal approx.)" }
        );
    }
    Some(s)
}

/// The file names of the tables.
pub const TABLE_MD: &str = "table.md";
pub const TABLE_CSV: &str = "table.csv";

/// The tables of `results` found in `dir`: `table.md` (the whole report in Markdown) and,
/// for the paper's task, `table.csv` (Table 1), by file name; an error if no run is
/// finished.
pub fn tables(dir: &Path, results: &Results) -> Result<Vec<(&'static str, String)>, ReportError> {
    if results.arms.iter().all(|a| a.records.is_empty()) {
        return Err(ReportError::NoRuns {
            dir: dir.display().to_string(),
        });
    }
    let mut tables = vec![(TABLE_MD, report_markdown(results))];
    if is_papers(results) {
        tables.push((TABLE_CSV, Table1::build(results).to_csv()));
    }
    Ok(tables)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::InstanceFitness;
    use crate::evolve::Termination;
    use crate::experiment::Experiment;
    use crate::experiment::record::GeneSource;
    use crate::protocol::{IslandOutcome, IslandsOutcome};

    /// A record whose final best scores `per_position`.
    fn record(arm: &str, protocol: &str, run: u32, per_position: [f64; 9]) -> RunRecord {
        RunRecord {
            format: "islands-run".into(),
            version: crate::experiment::record::VERSION,
            arm: arm.into(),
            protocol: serde_json::from_value(serde_json::json!(protocol)).unwrap(),
            run,
            experiment_seed: 1,
            seed: 2,
            termination: Termination::BirthBudget,
            births: 10,
            episodes: 100,
            final_episodes: 900,
            evolved_on: (0..9).collect(),
            best_fitness: 300.0,
            final_fitness: per_position.iter().sum::<f64>() / 9.0,
            final_per_instance: per_position
                .iter()
                .enumerate()
                .map(|(instance, &fitness)| InstanceFitness {
                    instance,
                    fitness,
                    trials: 100,
                })
                .collect(),
            gene_sources: vec![],
            islands: None,
            seeded: None,
            map_elites: None,
            champion: None,
            files: crate::experiment::record::Companions {
                history: String::new(),
                controller: String::new(),
            },
        }
    }

    /// An island run: island k scores `c + k` at home and contributes `d + k` at best; the
    /// top of the merged population comes from island `top`, whose genes fill it.
    fn island_run(run: u32, c: f64, d: f64, top: usize) -> RunRecord {
        let mut r = record("islands", "islands", run, [200.0 + f64::from(run); 9]);
        let islands = (0..9)
            .map(|k| IslandOutcome {
                island: k,
                positions: vec![k],
                termination: Termination::TargetReached,
                children: 5,
                births: 5,
                emigrants: 0,
                immigrants: 0,
                episodes: 50,
                best_fitness: c + k as f64,
                best_per_instance: vec![],
                best_after_merge: d + k as f64 - 1.0,
                contributed_best: d + k as f64,
                contributed_top_rank: if k == top { 0 } else { 5 + k },
                contributed_best_checked: d + k as f64 - 20.0,
            })
            .collect();
        let merged = (0..9)
            .map(|k| crate::protocol::MergedMember {
                island: k,
                island_rank: 0,
                island_fitness: c + k as f64,
                fitness: d + k as f64,
                trials: 10,
                rank: if k == top { 0 } else { 5 + k },
                fitness_checked: d + k as f64 - 20.0,
            })
            .collect();
        r.islands = Some(IslandsOutcome {
            islands,
            merged,
            phase2_births: 3,
            check_episodes: 700,
            probe: None,
        });
        r.gene_sources = (0..9)
            .map(|k| GeneSource {
                source: format!("island {k}"),
                population: if k == top { 0.6 } else { 0.05 },
                best: if k == top { 1.0 } else { 0.0 },
            })
            .collect();
        r
    }

    fn results(standard: Vec<RunRecord>, islands: Vec<RunRecord>) -> Results {
        let experiment = Experiment::table1();
        let arm = |name: &str, records: Vec<RunRecord>| ArmResults {
            name: name.into(),
            arm: experiment.arm(name).unwrap().clone(),
            missing: (records.len() as u32..8).collect(),
            records,
        };
        Results {
            arms: vec![arm("islands", islands), arm("standard", standard)],
            experiment,
        }
    }

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() < 1e-9)
    }

    #[test]
    fn the_columns_are_the_means_and_sds_over_runs() {
        let a = [
            300.0, 310.0, 250.0, 280.0, 370.0, 230.0, 270.0, 330.0, 350.0,
        ];
        let b = a.map(|v| v + 10.0);
        let standard = vec![
            record("standard", "standard", 0, a),
            record("standard", "standard", 1, b),
        ];
        let islands = vec![
            island_run(0, 300.0, 100.0, 5),
            island_run(1, 310.0, 120.0, 5),
        ];
        let t = Table1::build(&results(standard, islands));
        assert_eq!(t.rows.len(), 10);
        let sd2 = (50.0f64).sqrt(); // two values 10 apart
        for k in 0..9 {
            let row = &t.rows[k];
            assert_eq!(row.position, Some(k));
            assert!(close(row.ours[0], a[k] + 5.0), "{row:?}");
            assert!(close(row.ours[1], sd2), "{row:?}");
            assert!(close(row.ours[2], 305.0 + k as f64), "{row:?}");
            assert!(close(row.ours[3], 110.0 + k as f64), "{row:?}");
            assert!(close(row.ours[4], 200.5), "{row:?}");
            assert!(close(row.ours[5], 0.5f64.sqrt()), "{row:?}");
            assert_eq!(row.paper[0], Some(PAPER_POSITIONS[k][0]));
        }
        let overall = &t.rows[9];
        assert_eq!(overall.position, None);
        let mean_a = a.iter().sum::<f64>() / 9.0 + 5.0;
        assert!(close(overall.ours[0], mean_a));
        let pooled: Vec<f64> = a.iter().chain(&b).copied().collect();
        assert!(close(overall.ours[1], Summary::of(&pooled).unwrap().sd));
        assert_eq!((overall.ours[2], overall.ours[3]), (None, None));
        assert!(close(t.overall_sd_over_runs[0], sd2));
        assert_eq!(
            t.standard,
            Some(Source {
                arm: "standard".into(),
                runs: 2
            })
        );
    }

    #[test]
    fn islands_and_standard_are_compared_by_mann_whitney_and_a12() {
        let standard = (0..4)
            .map(|r| record("standard", "standard", r, [100.0 + f64::from(r); 9]))
            .collect();
        let islands = (0..4)
            .map(|r| record("islands", "islands", r, [200.0 + f64::from(r); 9]))
            .collect();
        let md = comparison_markdown(&results(standard, islands)).unwrap();
        // Complete separation of 4 and 4: exact p = 2 / C(8, 4) = 0.029; A12 = 1. Nine
        // such positions, corrected by Holm's method: 9 x 0.029 = 0.257 for every one.
        assert!(
            md.contains("| 0 | 101.5 | 201.5 | 16.0 | 0.029 | 0.257 | 1.00 |"),
            "{md}"
        );
        assert!(
            md.contains("| overall | 101.5 | 201.5 | 16.0 | 0.029 | – | 1.00 |"),
            "{md}"
        );
        assert_eq!(comparison_markdown(&results(vec![], vec![])), None);
    }

    #[test]
    fn the_csv_has_the_fixed_header_ten_rows_and_empty_cells_where_nothing_is_known() {
        let standard = vec![record("standard", "standard", 0, [300.0; 9])];
        let csv = Table1::build(&results(standard, vec![])).to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 11);
        assert_eq!(lines[0], CSV_HEADER);
        // One run: a mean but no sd; no island arm: no C to F.
        assert_eq!(
            lines[1],
            "0,300.00,,,,,,351.00,8.40,351.70,133.00,357.10,9.70"
        );
        assert_eq!(
            lines[10],
            "overall,300.00,0.00,,,,,313.50,51.90,,,312.60,55.80"
        );
        let md = Table1::build(&results(vec![], vec![])).to_markdown();
        assert!(md.contains("Columns A and B: no finished runs"), "{md}");
        assert!(
            md.contains("| overall | – (313.5) | – (51.9) |  |  | – (312.6) | – (55.8) |"),
            "{md}"
        );
    }

    #[test]
    fn the_papers_overall_sd_is_the_pooled_sd_over_positions_and_runs() {
        // Rebuild the pooled sd of 8 runs x 9 positions from the paper's own per-position
        // means and sds: close to its 51.9 and 55.8, which the sd over runs of the overall
        // mean could not reach.
        let pooled = |mean: usize, sd: usize| {
            let grand = PAPER_POSITIONS.iter().map(|r| r[mean]).sum::<f64>() / 9.0;
            let between: f64 = PAPER_POSITIONS
                .iter()
                .map(|r| 8.0 * (r[mean] - grand).powi(2))
                .sum();
            let within: f64 = PAPER_POSITIONS.iter().map(|r| 7.0 * r[sd].powi(2)).sum();
            (grand, ((between + within) / 71.0).sqrt())
        };
        let bound = |sd: usize| PAPER_POSITIONS.iter().map(|r| r[sd]).sum::<f64>() / 9.0;
        let (grand, sd) = pooled(0, 1);
        assert!(
            (grand - 313.5).abs() < 0.05 && (sd - 50.3).abs() < 0.05,
            "{grand} {sd}"
        );
        assert!(bound(1) < 16.4);
        let (grand, sd) = pooled(4, 5);
        assert!(
            (grand - 312.6).abs() < 0.05 && (sd - 54.8).abs() < 0.05,
            "{grand} {sd}"
        );
        assert!(bound(5) < 24.0);
    }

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
        assert_eq!(islands_against_markdown(&r), None, "no island arm");
        let spend = arms_markdown(&r);
        let row = spend
            .lines()
            .find(|l| l.starts_with("| tournament |"))
            .unwrap();
        assert!(row.ends_with("| 270 | 900 |"), "{row}");
    }

    #[test]
    fn the_island_arm_is_set_against_every_other_arm_cell_by_cell() {
        let experiment = Experiment::table1();
        let arm = |name: &str, kind: &str, base: f64| ArmResults {
            name: name.into(),
            arm: experiment.arm(kind).unwrap().clone(),
            missing: vec![],
            records: (0..8)
                .map(|k| record(name, kind, k, [base + f64::from(k); 9]))
                .collect(),
        };
        let mut r = results(vec![], vec![]);
        r.arms = vec![
            arm("islands", "islands", 300.0),
            arm("worse", "standard", 200.0),
            arm("same", "standard", 300.0),
        ];
        let s = islands_against_markdown(&r).unwrap();
        assert!(s.contains("all 20 cells"), "{s}");
        let row = |name: &str| {
            s.lines()
                .find(|l| l.starts_with(&format!("| {name} (8) |")))
                .unwrap()
                .to_owned()
        };
        // Every island run beats every run of `worse`: A12 1, p about 0.0002 even x 20.
        assert_eq!(row("worse").matches("1.00*").count(), 10, "{s}");
        assert_eq!(row("same").matches("0.50").count(), 10, "{s}");
        assert!(!row("same").contains('*'));
        r.arms.truncate(2);
        assert_eq!(islands_against_markdown(&r), None, "one other arm");
    }

    #[test]
    fn every_pair_of_three_arms_is_tested_and_corrected_together() {
        let experiment = Experiment::table1();
        let arm = |name: &str, base: f64| ArmResults {
            name: name.into(),
            arm: experiment.arm("standard").unwrap().clone(),
            missing: vec![],
            records: (0..8)
                .map(|k| record(name, "standard", k, [base + f64::from(k); 9]))
                .collect(),
        };
        let mut r = results(vec![], vec![]);
        assert_eq!(pairwise_markdown(&r), None, "two arms without runs");
        // b is a shifted by 3, overlapping it; c is a again.
        r.arms = vec![arm("a", 300.0), arm("b", 303.0), arm("c", 300.0)];
        let s = pairwise_markdown(&r).unwrap();
        assert!(s.contains("over all 3 pairs"), "{s}");
        let a: Vec<f64> = (0..8).map(|k| 300.0 + f64::from(k)).collect();
        let b: Vec<f64> = a.iter().map(|x| x + 3.0).collect();
        let p = mann_whitney(&a, &b).unwrap().p;
        assert!(p > 0.01 && p < 0.3, "{p}: the test needs a p that shows");
        // Holm over (p, p, 1): the two small ones tripled, the last one 1.
        let row = |first: &str, second: &str| {
            s.lines()
                .find(|l| l.starts_with(&format!("| {first} (8) | {second} (8) |")))
                .unwrap_or_else(|| panic!("no row {first}-{second} in {s}"))
                .to_owned()
        };
        let cells = |l: String| l.split(" | ").map(str::to_owned).collect::<Vec<_>>();
        let (ab, bc, ac) = (
            cells(row("a", "b")),
            cells(row("b", "c")),
            cells(row("a", "c")),
        );
        // a beats b in 10 of the 64 pairs of runs and ties 5: U = 12.5, A12 = 12.5 / 64.
        assert_eq!(ab[2..5], ["303.5", "306.5", "12.5"]);
        assert!(ab[5].starts_with(&format!("{p:.3}")), "{ab:?}");
        assert_eq!(ab[6], format!("{:.3}", 3.0 * p));
        assert_eq!(bc[6], format!("{:.3}", 3.0 * p));
        assert_eq!((ac[6].as_str(), ac[7].as_str()), ("1.000", "0.50 |"));
        assert!(
            ab[7].starts_with("0.20") && bc[7].starts_with("0.80"),
            "{ab:?} {bc:?}"
        );
        // Two arms only are left to the position-by-position comparison.
        r.arms.truncate(2);
        assert_eq!(pairwise_markdown(&r), None);
    }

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
        assert!(report_markdown(&r).contains("### Column D measured alike"));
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
        let all = report_markdown(&r);
        assert!(all.contains("| islands | islands | 3 of 8 |"), "{all}");
        assert!(
            all.contains("| standard | standard | 0 of 8 | – |"),
            "{all}"
        );
    }
}
