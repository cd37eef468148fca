//! The report's tables: `table.md`, the whole report in Markdown, and for the paper's task
//! `table.csv`, Table 1 alone; and [`ReportError`], the error of any part of the report,
//! figures included. Every section is computed from the results read whole and returned as
//! text; nothing here reads or writes a file.
//!
//! The report, in order: Table 1 beside the paper's and the spread of its two arms' runs
//! (the paper's task only; another task gets a heading that names it); islands against
//! standard; each arm's sections of its own protocol; final fitness by arm; the island arm
//! against every other; every pair of arms; how the runs ended; what each arm spent. A
//! section that lacks its arms is left out.
//!
//! - `table1`: Table 1 (columns A to F), its CSV, the spread of its two arms' runs, and
//!   which arm of a protocol fills it;
//! - `protocols`: island of origin, column D measured alike, the seeded runs, the adaptive
//!   probe, one arm at a time;
//! - `compare`: the statistical comparisons of arms (Mann-Whitney U, Holm, A12);
//! - `arms`: every arm's final fitness, endings and spend, described;
//! - `cells`: what their cells share.
//!
//! All use `cells`; `compare` and `arms` use `table1` as well (which arm fills Table 1,
//! whether the task is the paper's); none uses this module. Their tests share the records
//! of `testing`.

mod arms;
mod cells;
mod compare;
mod protocols;
mod table1;
#[cfg(test)]
mod testing;

use crate::experiment::ExperimentError;
use crate::experiment::runner::Results;
use crate::files::FileError;
use crate::protocol::Protocol;
use arms::{arms_markdown, by_arm_markdown, endings_markdown};
use compare::{comparison_markdown, islands_against_markdown, pairwise_markdown};
use protocols::{checked_d_markdown, origins_markdown, probe_markdown, seeded_markdown};
use std::path::Path;
use table1::spread_markdown;

pub(crate) use cells::final_at;
pub(crate) use table1::is_papers;
pub use table1::{CSV_HEADER, PAPER_OVERALL, PAPER_POSITIONS, Row, Source, Table1};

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

/// The whole report of `results` as Markdown, its sections in the order the module's doc
/// gives.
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
    use super::testing::{island_run, results};
    use super::*;

    #[test]
    fn the_report_holds_an_island_arms_sections_and_every_arms_totals() {
        let islands = (0..3).map(|k| island_run(k, 300.0, 100.0, 5)).collect();
        let all = report_markdown(&results(vec![], islands));
        assert!(
            all.contains("## Island of origin: arm `islands` (3 runs)"),
            "{all}"
        );
        assert!(all.contains("### Column D measured alike"), "{all}");
        assert!(all.contains("| islands | islands | 3 of 8 |"), "{all}");
        assert!(
            all.contains("| standard | standard | 0 of 8 | – |"),
            "{all}"
        );
    }
}
