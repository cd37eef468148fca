//! Table 1 of the paper from a results directory, beside the paper's own values, as Markdown
//! and CSV; and per position, the spread of the runs of its two arms.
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
//!
//! Columns A and B come from one standard arm, C to F from one island arm: of the arms of
//! each protocol with finished runs, the one named after it, else the first by name
//! ([`pick`], which the comparisons use too). Table 1 is the paper's task's alone
//! ([`is_papers`]).

use super::cells::{decimals, final_at, label, mean, runs, sd};
use crate::experiment::runner::{ArmResults, Results};
use crate::protocol::ProtocolKind;
use crate::stats::{BIMODAL, Summary, bimodality};
use std::fmt::Write as _;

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

/// The arm of a kind that fills the table: the one named after the protocol, else the first
/// by name; only arms with finished runs.
pub(super) fn pick(results: &Results, kind: ProtocolKind) -> Option<&ArmResults> {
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

/// Whether `results` are of the paper's task, the one Table 1 and Figure 3 are about.
pub(crate) fn is_papers(results: &Results) -> bool {
    results.experiment.task() == crate::experiment::config::BOX_PUSHING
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

/// Per position, how the runs of Table 1's two arms spread: each arm's sd over runs (B and
/// F, beside the paper's), the bimodality coefficient and the range of its runs' final
/// fitness. A hard position in the paper's sense is one some runs solve and others fail:
/// a large sd from two groups of runs, which the coefficient tells from an even spread.
/// `None` without either arm's runs.
pub(super) fn spread_markdown(results: &Results) -> Option<String> {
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

#[cfg(test)]
mod tests {
    use super::super::testing::{island_run, record, results};
    use super::*;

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
}
