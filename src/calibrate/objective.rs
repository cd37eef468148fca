//! The objective's two terms, lower better: column A's, [`objective`], the mean over the nine
//! positions of the squared distance from the paper's column A in units of the paper's sd (at
//! least [`SD_FLOOR`]); and column B's, [`objective_b`], the mean squared distance of log B
//! from the paper's in units of the sampling error of both logs ([`log_sd_variance`] of the
//! paper's [`PAPER_RUNS`] runs and of ours).
//!
//! Both are 0 at the paper's columns and finite for finite columns (B is taken as at least
//! [`B_FLOOR`]). Which terms a search adds up is its [`Method`]'s. The committed
//! records hold the objectives these computed, and their replay checks them exactly.
//!
//! [`Method`]: crate::calibrate::Method

use crate::report::table::PAPER_POSITIONS;

/// The objective's unit for a position: the paper's sd, but at least this, so that a
/// position the paper's eight runs happened to agree on does not dominate. \[default\]
pub const SD_FLOOR: f64 = 5.0;

/// Column B's floor, mm: an sd of runs that all ended alike is taken as at least this in
/// the log, so that its term stays finite. \[default\] well below the paper's smallest B
/// (5.6).
pub const B_FLOOR: f64 = 1.0;

/// Runs behind each of the paper's sds. \[paper: "eight evolution runs"\]
pub const PAPER_RUNS: u32 = 8;

/// The variance of the log of a sample sd of `n` normal values, about 1 / (2 (n - 1)) (the
/// delta method on the chi-squared law of the sample variance).
pub fn log_sd_variance(n: u32) -> f64 {
    1.0 / (2.0 * f64::from(n.max(2) - 1))
}

/// Column B's term: the mean over positions of the squared distance between the logs of our
/// B (at least [`B_FLOOR`]) and the paper's, in units of the standard error of their
/// difference (the paper's 8 runs and our `runs`, both sampled).
pub fn objective_b(column_b: &[f64], runs: u32) -> f64 {
    let unit = (log_sd_variance(PAPER_RUNS) + log_sd_variance(runs)).sqrt();
    column_b
        .iter()
        .zip(&PAPER_POSITIONS)
        .map(|(b, paper)| ((b.max(B_FLOOR).ln() - paper[1].ln()) / unit).powi(2))
        .sum::<f64>()
        / PAPER_POSITIONS.len() as f64
}

/// Column A's term (and the whole objective of [`Method::ColumnA`]): see the module docs.
///
/// [`Method::ColumnA`]: crate::calibrate::Method::ColumnA
pub fn objective(column_a: &[f64]) -> f64 {
    column_a
        .iter()
        .zip(&PAPER_POSITIONS)
        .map(|(a, paper)| ((a - paper[0]) / paper[1].max(SD_FLOOR)).powi(2))
        .sum::<f64>()
        / PAPER_POSITIONS.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_column_a_scores_zero_and_distance_counts_in_paper_sds() {
        let paper: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
        assert_eq!(objective(&paper), 0.0);
        let mut off = paper.clone();
        off[4] += 2.0 * PAPER_POSITIONS[4][1].max(SD_FLOOR);
        assert!((objective(&off) - 4.0 / 9.0).abs() < 1e-12);
    }

    #[test]
    fn column_bs_term_counts_log_distance_in_the_sampling_error_of_both_sds() {
        let paper: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[1]).collect();
        assert_eq!(objective_b(&paper, 16), 0.0);
        // Twice the paper's B everywhere, at 16 runs: (ln 2)^2 / (1/14 + 1/30).
        let twice: Vec<f64> = paper.iter().map(|b| 2.0 * b).collect();
        let want = 2f64.ln().powi(2) / (1.0 / 14.0 + 1.0 / 30.0);
        assert!((objective_b(&twice, 16) - want).abs() < 1e-12);
        // Half as far off counts the same on a log scale; more runs, a tighter unit.
        let half: Vec<f64> = paper.iter().map(|b| b / 2.0).collect();
        assert!((objective_b(&half, 16) - want).abs() < 1e-12);
        assert!(objective_b(&twice, 64) > objective_b(&twice, 16));
        // An sd of 0 is taken at the floor, not as minus infinity.
        assert!(objective_b(&[0.0; 9], 16).is_finite());
    }
}
