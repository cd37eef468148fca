//! What the report's tables share: a run's final fitness on a position, the mean and the
//! sample sd of values (none for no values; the sd none for fewer than two), and how a cell
//! is written (to some decimals or a dash, a row's label, a count of runs). It knows no
//! table.

use crate::experiment::RunRecord;
use crate::stats::Summary;

/// A row's label: its position, or `overall`.
pub(super) fn label(position: Option<usize>) -> String {
    position.map_or_else(|| "overall".to_owned(), |k| k.to_string())
}

/// A value to `digits` decimals, or a dash for none.
pub(super) fn decimals(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".to_owned(), |v| format!("{v:.digits$}"))
}

/// "1 run", "8 runs".
pub(super) fn runs(n: usize) -> String {
    if n == 1 {
        "1 run".to_owned()
    } else {
        format!("{n} runs")
    }
}

pub(super) fn mean(values: &[f64]) -> Option<f64> {
    Summary::of(values).map(|s| s.mean)
}

/// The sample sd; none for fewer than two values.
pub(super) fn sd(values: &[f64]) -> Option<f64> {
    Summary::of(values).filter(|s| s.n > 1).map(|s| s.sd)
}

/// A run's final fitness on one position (instance), if it was measured there.
pub(crate) fn final_at(r: &RunRecord, position: usize) -> Option<f64> {
    r.final_per_instance
        .iter()
        .find(|p| p.instance == position)
        .map(|p| p.fitness)
}
