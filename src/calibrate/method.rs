//! The two searches, [`Method`]: what each fits (column A alone, or columns A and B), over
//! which space, from which start, with which population, and the name its records carry.
//!
//! A record names its search by [`Method::name`]'s text, so that text is part of the record
//! format: changed, it leaves the committed records without a search ([`Method::named`] finds
//! none) and their replay fails. Both searches are kept so that both records replay.

use super::objective::{objective, objective_b};
use super::space::{Dimension, SPACE_A, SPACE_AB, START_A, START_AB};

/// A search: what it fits, over which space, from where. The records name it by
/// [`Method::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The second calibration: column A alone, over [`SPACE_A`] from [`START_A`].
    ColumnA,
    /// The third: columns A and B, over [`SPACE_AB`] from [`START_AB`].
    ColumnsAB,
}

impl Method {
    /// The method a search begun now uses.
    pub const CURRENT: Method = Method::ColumnsAB;

    /// The searched parameters.
    pub fn space(self) -> &'static [Dimension] {
        match self {
            Method::ColumnA => &SPACE_A,
            Method::ColumnsAB => &SPACE_AB,
        }
    }

    pub(super) fn start(self) -> &'static [f64] {
        match self {
            Method::ColumnA => &START_A,
            Method::ColumnsAB => &START_AB,
        }
    }

    /// CMA-ES's default population for the dimension n, 4 + floor(3 ln n) (11 for both
    /// searches), which records state.
    pub fn population(self) -> u32 {
        4 + (3.0 * (self.space().len() as f64).ln()).floor() as u32
    }

    /// The description a record holds.
    pub fn name(self) -> &'static str {
        match self {
            Method::ColumnA => METHOD_A,
            Method::ColumnsAB => METHOD_AB,
        }
    }

    /// The method a record names, if any.
    pub fn named(name: &str) -> Option<Method> {
        [Method::ColumnA, Method::ColumnsAB]
            .into_iter()
            .find(|m| m.name() == name)
    }

    /// The objective of a candidate's columns A and B over `runs` runs: column A's term,
    /// [`objective`], and for the third search column B's, [`objective_b`], added.
    pub fn objective(self, column_a: &[f64], column_b: &[f64], runs: u32) -> f64 {
        match self {
            Method::ColumnA => objective(column_a),
            Method::ColumnsAB => objective(column_a) + objective_b(column_b, runs),
        }
    }
}

const METHOD_A: &str = "CMA-ES (cmaes crate, default population, seeded) over the ranges \
                        scaled to 0..1 and folded at their edges; the left wall's roughness \
                        as shares of the right's; side slots as shares of the widest that fits \
                        (see islands::calibrate)";

const METHOD_AB: &str = "columns A and B: CMA-ES (cmaes crate, default population, seeded; a \
                         generation's candidates scored together) over the ranges scaled to \
                         0..1 and folded at their edges, box_lift included; the left wall's \
                         roughness as shares of the right's; side slots as shares of the \
                         widest that fits (see islands::calibrate)";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::point_of;
    use crate::calibrate::space::coordinates_of;
    use crate::report::table::PAPER_POSITIONS;

    #[test]
    fn the_third_searchs_objective_is_both_terms_and_the_seconds_column_as_alone() {
        let paper: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[1]).collect();
        let twice: Vec<f64> = paper.iter().map(|b| 2.0 * b).collect();
        let want = objective_b(&twice, 16);
        let a: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0] + 5.0).collect();
        let both = Method::ColumnsAB.objective(&a, &twice, 16);
        assert!((both - objective(&a) - want).abs() < 1e-12);
        assert_eq!(Method::ColumnA.objective(&a, &twice, 16), objective(&a));
    }

    #[test]
    fn each_search_starts_at_a_point_of_its_space_and_its_record_names_it() {
        for m in [Method::ColumnA, Method::ColumnsAB] {
            let (space, start) = (m.space(), m.start());
            assert_eq!(point_of(space, &coordinates_of(space, start)), start);
            // The default population for 11 and 12 dimensions, as the records say.
            assert_eq!(m.population(), 11);
            assert_eq!(Method::named(m.name()), Some(m));
        }
    }
}
