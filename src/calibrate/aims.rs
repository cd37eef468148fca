//! The calibration's aims: what a candidate's columns must show for the world to express the
//! paper's structure (the `AIM_` constants, and the positions of large and small spread,
//! [`HARD_SPREAD`] and [`EASY_SPREAD`]), and how a candidate stands against each, [`Aims`].
//!
//! The aims judge a search's result; the search minimises the objective, not them. A candidate
//! without a column B (the second search's records) misses column B's three aims.

use super::record::Candidate;
use crate::report::table::PAPER_POSITIONS;

/// The calibration's aims on column A (the project's, set when this world was asked to
/// express the paper's structure): at least this many positions within two of the paper's
/// sds of its column A. \[default\]
pub const AIM_WITHIN_TWO_SD: usize = 8;
/// The overall mean within this of the paper's 313.5. \[default\]
pub const AIM_OVERALL_GAP: f64 = 10.0;
/// Spearman's rank correlation with the paper's column A at least this. \[default\]
pub const AIM_RANK_CORRELATION: f64 = 0.9;
/// A4 above both A0 and A8 by at least this (the paper's: 24 and 27). \[default\]
pub const AIM_CENTRE_MARGIN: f64 = 10.0;
/// Position 5, the paper's hardest, among this many hardest. \[default\]
pub const AIM_FIVE_AMONG: usize = 3;
/// Column B's aims (the third calibration's): at least this many positions' B within a
/// factor of [`AIM_B_FACTOR`] of the paper's. \[default\]
pub const AIM_B_WITHIN: usize = 6;
/// The factor of that aim. \[default\]
pub const AIM_B_FACTOR: f64 = 2.0;
/// B on each of positions 3, 5 and 6 at least this. \[default\]
pub const AIM_B_HARD: f64 = 12.0;
/// The mean of B3, B5 and B6 at least this many times the mean of B0, B4 and B8 (the
/// paper's 3.2), so that spread alone cannot meet the aims. \[default\]
pub const AIM_B_SHAPE: f64 = 2.5;
/// The positions whose B the paper has large, and those it has small. \[paper: Table 1\]
pub const HARD_SPREAD: [usize; 3] = [3, 5, 6];
pub const EASY_SPREAD: [usize; 3] = [0, 4, 8];

/// How a candidate's columns stand against each aim.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aims {
    pub within_two_sd: usize,
    /// Our overall mean minus the paper's.
    pub overall_gap: f64,
    pub rank_correlation: Option<f64>,
    /// A4 minus the larger of A0 and A8.
    pub centre_margin: f64,
    /// Position 5's place from the hardest, 1 the hardest.
    pub five_place: usize,
    /// Column B's, if the candidate has one: positions within the factor, the least of B3,
    /// B5 and B6, and the ratio of their mean to that of B0, B4 and B8.
    pub b: Option<(usize, f64, f64)>,
}

impl Aims {
    pub fn of(c: &Candidate) -> Aims {
        let a = &c.column_a;
        let paper_overall = crate::report::table::PAPER_OVERALL[0].expect("the paper's A");
        let b = (c.column_b.len() == PAPER_POSITIONS.len()).then(|| {
            let b = &c.column_b;
            let within = b
                .iter()
                .zip(&PAPER_POSITIONS)
                .filter(|(b, p)| (**b / p[1]).max(p[1] / **b) <= AIM_B_FACTOR)
                .count();
            let hard = HARD_SPREAD.map(|k| b[k]);
            let mean = |k: [usize; 3]| k.iter().map(|&k| b[k]).sum::<f64>() / k.len() as f64;
            (
                within,
                hard.into_iter().fold(f64::INFINITY, f64::min),
                mean(HARD_SPREAD) / mean(EASY_SPREAD),
            )
        });
        Aims {
            within_two_sd: c.within_two_sd,
            overall_gap: c.overall - paper_overall,
            rank_correlation: c.rank_correlation,
            centre_margin: a[4] - a[0].max(a[8]),
            five_place: 1 + a.iter().filter(|&&v| v < a[5]).count(),
            b,
        }
    }

    /// Whether each aim is met, in the order of the fields, column B's three last (false
    /// without a column B).
    pub fn met(&self) -> [bool; 8] {
        let (within, hard, shape) = self.b.unwrap_or((0, 0.0, 0.0));
        [
            self.within_two_sd >= AIM_WITHIN_TWO_SD,
            self.overall_gap.abs() <= AIM_OVERALL_GAP,
            self.rank_correlation
                .is_some_and(|r| r >= AIM_RANK_CORRELATION),
            self.centre_margin >= AIM_CENTRE_MARGIN,
            self.five_place <= AIM_FIVE_AMONG,
            self.b.is_some() && within >= AIM_B_WITHIN,
            self.b.is_some() && hard >= AIM_B_HARD,
            self.b.is_some() && shape >= AIM_B_SHAPE,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::WorldParams;
    use crate::stats::spearman;

    fn candidate(column_a: Vec<f64>, column_b: Vec<f64>, overall: f64) -> Candidate {
        let paper: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
        Candidate {
            index: 0,
            generation: 0,
            coordinates: Vec::new(),
            point: Vec::new(),
            world: WorldParams::default(),
            within_two_sd: 9,
            rank_correlation: spearman(&column_a, &paper),
            column_a,
            column_b,
            overall,
            objective: 0.0,
        }
    }

    #[test]
    fn the_aims_are_measured_on_columns_a_and_b() {
        let paper: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
        let paper_b: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[1]).collect();
        let aims = Aims::of(&candidate(paper.clone(), paper_b.clone(), 313.5));
        assert_eq!(aims.met(), [true; 8]);
        assert!(
            (aims.centre_margin - (374.8 - 351.0)).abs() < 1e-9,
            "{aims:?}"
        );
        assert_eq!(aims.five_place, 1);
        let (within, hard, shape) = aims.b.unwrap();
        assert_eq!((within, hard), (9, 22.0));
        assert!((shape - (24.2 + 22.0 + 46.0) / (8.4 + 5.6 + 14.9)).abs() < 1e-12);
        // This world's old trouble: 0, 4 and 8 alike, 5 middling; B flat and small.
        let mut flat = paper.clone();
        (flat[0], flat[4], flat[8], flat[5]) = (364.0, 364.0, 364.0, 330.0);
        let today = vec![4.1, 13.4, 10.0, 7.7, 4.5, 8.9, 7.4, 8.6, 5.2];
        let aims = Aims::of(&candidate(flat, today, 330.0));
        assert_eq!(aims.met()[1..], [false; 7]);
        assert_eq!(aims.five_place, 4);
        // Within a factor of 2 of the paper's B: positions 1, 2, 4 and 7 only.
        assert_eq!(aims.b.map(|b| b.0), Some(4));
        // A record of the second search, without column B, meets none of B's aims.
        let aims = Aims::of(&candidate(paper, Vec::new(), 313.5));
        assert_eq!((aims.b, &aims.met()[5..]), (None, &[false; 3][..]));
    }
}
