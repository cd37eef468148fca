//! Parent selection: the paper's tournament, and the field's instance-aware methods, which
//! look at each instance (case) on its own.
//!
//! A member's fitness on a case is its mean over its trials there, as the EA keeps it. The
//! methods see the whole population as the candidates:
//! - [`Selection::Tournament`]: the fittest (overall) of `tournament_size` members drawn at
//!   random \[paper\].
//! - [`Selection::Lexicase`] (Spector 2012; Helmuth, Spector and Matheson 2015): the cases in
//!   a random order; on each in turn keep the candidates that are best on it, until one is
//!   left or the cases run out; then one of those left, at random.
//! - [`Selection::EpsilonLexicase`] (La Cava, Spector and Danai 2016), the *semi-dynamic*
//!   variant (La Cava, Helmuth, Spector and Moore 2019): on each case keep the candidates
//!   within `epsilon` of the best of those still in the pool, where `epsilon` is the median
//!   absolute deviation of the case's fitness over the whole population (computed afresh at
//!   every selection, as the population changes with every birth).
//! - [`Selection::DownSampledLexicase`] (Hernandez, Lalejini, Dolson and Ofria 2019; Helmuth
//!   and Spector 2021): every member is evaluated on a random subset of `cases` of the
//!   population's cases only, drawn when it is made, and lexicase selection uses what it has.
//!   The steady-state adaptation is ours \[default\]: a member not evaluated on a case leaves
//!   the pool at that case when some other candidate was evaluated on it, and a case none of
//!   the pool was evaluated on is passed over.
//! - [`Selection::FitnessSharing`], implicit fitness sharing over cases (Smith, Forrest and
//!   Perelson 1993; McKay 2001), adapted to continuous fitness \[default\]: on each case the
//!   members' fitness above the population's worst there is shared out, so a member's shared
//!   fitness is the sum over cases of its part of that case's total,
//!   `(f_ic - min_j f_jc) / sum_j (f_jc - min_j f_jc)` (nothing where the total is 0). A case
//!   that few do well on is worth as much as one that many do well on. Parents are then
//!   chosen by tournament (`tournament_size`) on the shared fitness.
//!
//! Replacement (crowding with elitism) and the population's best stay the paper's, by overall
//! fitness, whatever the selection (with down-sampling, by a standing that makes members
//! evaluated on different cases compare: see [`super::population`]).
//!
//! On this task the fitness is continuous and noisy, so plain lexicase rarely finds a tie:
//! it amounts to the best on one position drawn at random, and it favours a member lucky in
//! its one trial over the best with its 100. Fitness sharing shares out a whole unit on every
//! case, even where the differences are only noise.

use super::{Individual, ParamError};
use crate::seed::Rng;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// How parents are chosen. The default is the paper's tournament. A file writes it as
/// `{ method = "lexicase" }`, `{ method = "down-sampled-lexicase", cases = 3 }`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "SelectionFile", into = "SelectionFile")]
pub enum Selection {
    /// The fittest of `tournament_size` members drawn at random. \[paper\]
    #[default]
    Tournament,
    /// Lexicase selection over the cases.
    Lexicase,
    /// Semi-dynamic epsilon-lexicase, epsilon the median absolute deviation per case.
    EpsilonLexicase,
    /// Lexicase on a random subset of `cases` cases per member, which is evaluated on those
    /// alone: 1 or more (all the population's cases, if it has no more than that).
    DownSampledLexicase { cases: usize },
    /// Implicit fitness sharing over cases, then tournament on the shared fitness.
    FitnessSharing,
}

/// A selection as a file writes it: a method, and a number of cases for down-sampling alone.
#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SelectionFile {
    method: Method,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cases: Option<usize>,
}

#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Method {
    Tournament,
    Lexicase,
    EpsilonLexicase,
    DownSampledLexicase,
    FitnessSharing,
}

impl TryFrom<SelectionFile> for Selection {
    type Error = String;
    fn try_from(file: SelectionFile) -> Result<Self, String> {
        let plain = |s: Selection| match file.cases {
            None => Ok(s),
            Some(_) => Err(format!(
                "cases: only down-sampled-lexicase takes it, not {}",
                s.name()
            )),
        };
        match file.method {
            Method::Tournament => plain(Selection::Tournament),
            Method::Lexicase => plain(Selection::Lexicase),
            Method::EpsilonLexicase => plain(Selection::EpsilonLexicase),
            Method::FitnessSharing => plain(Selection::FitnessSharing),
            Method::DownSampledLexicase => match file.cases {
                Some(cases) => Ok(Selection::DownSampledLexicase { cases }),
                None => Err("down-sampled-lexicase needs cases, the sample's size".into()),
            },
        }
    }
}

impl From<Selection> for SelectionFile {
    fn from(s: Selection) -> Self {
        let (method, cases) = match s {
            Selection::Tournament => (Method::Tournament, None),
            Selection::Lexicase => (Method::Lexicase, None),
            Selection::EpsilonLexicase => (Method::EpsilonLexicase, None),
            Selection::DownSampledLexicase { cases } => (Method::DownSampledLexicase, Some(cases)),
            Selection::FitnessSharing => (Method::FitnessSharing, None),
        };
        SelectionFile { method, cases }
    }
}

impl Selection {
    /// The method's name as an experiment file writes it.
    pub fn name(&self) -> &'static str {
        match self {
            Selection::Tournament => "tournament",
            Selection::Lexicase => "lexicase",
            Selection::EpsilonLexicase => "epsilon-lexicase",
            Selection::DownSampledLexicase { .. } => "down-sampled-lexicase",
            Selection::FitnessSharing => "fitness-sharing",
        }
    }

    pub(crate) fn validate(&self) -> Result<(), ParamError> {
        match *self {
            Selection::DownSampledLexicase { cases: 0 } => {
                Err(ParamError::new("selection.cases", 0, "must be at least 1"))
            }
            _ => Ok(()),
        }
    }

    /// The cases a member is evaluated on, out of `n`: all of them, or a down-sample.
    pub(crate) fn sample(&self, n: usize) -> Option<usize> {
        match *self {
            Selection::DownSampledLexicase { cases } if cases < n => Some(cases),
            _ => None,
        }
    }
}

/// Every member's fitness on each of the population's cases (`None` where it has no trial).
pub(crate) struct CaseTable {
    cases: usize,
    values: Vec<Option<f64>>,
}

impl CaseTable {
    /// The table of `members` on `instances` (the population's, in order).
    pub(crate) fn new(members: &[Individual], instances: &[usize]) -> Self {
        let mut values = vec![None; members.len() * instances.len()];
        for (row, m) in values.chunks_mut(instances.len()).zip(members) {
            for f in m.evaluation().per_instance().filter(|f| f.trials > 0) {
                if let Ok(c) = instances.binary_search(&f.instance) {
                    row[c] = Some(f.fitness);
                }
            }
        }
        CaseTable {
            cases: instances.len(),
            values,
        }
    }

    fn members(&self) -> usize {
        self.values.len() / self.cases.max(1)
    }

    fn get(&self, member: usize, case: usize) -> Option<f64> {
        self.values[member * self.cases + case]
    }

    fn column(&self, case: usize) -> impl Iterator<Item = f64> + '_ {
        (0..self.members()).filter_map(move |m| self.get(m, case))
    }

    /// Each case's median absolute deviation over the members evaluated on it (0 if none).
    pub(crate) fn mad(&self) -> Vec<f64> {
        (0..self.cases)
            .map(|c| {
                let values: Vec<f64> = self.column(c).collect();
                let m = median(values.clone());
                median(values.into_iter().map(|v| (v - m).abs()).collect())
            })
            .collect()
    }

    /// Each member's standing: the mean over its cases of its fitness less the case's mean
    /// over the members, plus the mean of the case means; its fitness if it has every case.
    pub(crate) fn standing(&self) -> Vec<f64> {
        let means: Vec<f64> = (0..self.cases)
            .map(|c| {
                let (sum, n) = self.column(c).fold((0.0, 0), |(s, n), v| (s + v, n + 1));
                if n > 0 { sum / f64::from(n) } else { 0.0 }
            })
            .collect();
        let level = means.iter().sum::<f64>() / self.cases.max(1) as f64;
        (0..self.members())
            .map(|m| {
                let (sum, n) = (0..self.cases)
                    .filter_map(|c| Some(self.get(m, c)? - means[c]))
                    .fold((0.0, 0), |(s, n), d| (s + d, n + 1));
                if n > 0 {
                    level + sum / f64::from(n)
                } else {
                    f64::NEG_INFINITY
                }
            })
            .collect()
    }

    /// Each member's shared fitness (see the module docs).
    pub(crate) fn shared(&self) -> Vec<f64> {
        let mut shared = vec![0.0; self.members()];
        for c in 0..self.cases {
            let worst = self.column(c).fold(f64::INFINITY, f64::min);
            let total: f64 = self.column(c).map(|v| v - worst).sum();
            if total > 0.0 {
                for (m, s) in shared.iter_mut().enumerate() {
                    if let Some(v) = self.get(m, c) {
                        *s += (v - worst) / total;
                    }
                }
            }
        }
        shared
    }

    /// Lexicase selection with the cases in a random order: `epsilon` per case (all 0 for
    /// plain lexicase).
    pub(crate) fn lexicase(&self, epsilon: &[f64], rng: &mut Rng) -> usize {
        let mut order: Vec<usize> = (0..self.cases).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        let pool = self.lexicase_in_order(&order, epsilon);
        pool[rng.random_range(0..pool.len())]
    }

    /// The candidates left after filtering on the cases in `order`; never empty.
    pub(crate) fn lexicase_in_order(&self, order: &[usize], epsilon: &[f64]) -> Vec<usize> {
        let mut pool: Vec<usize> = (0..self.members()).collect();
        for &c in order {
            if pool.len() <= 1 {
                break;
            }
            let best = pool
                .iter()
                .filter_map(|&m| self.get(m, c))
                .max_by(f64::total_cmp);
            if let Some(best) = best {
                let threshold = best - epsilon[c];
                let kept: Vec<usize> = pool
                    .iter()
                    .copied()
                    .filter(|&m| self.get(m, c).is_some_and(|v| v >= threshold))
                    .collect();
                // Only a fitness that is not a number could leave no one; keep the pool then.
                if !kept.is_empty() {
                    pool = kept;
                }
            }
        }
        pool
    }
}

/// The median of `values` (0 if there are none).
fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table straight from rows of values.
    fn table(rows: &[&[Option<f64>]]) -> CaseTable {
        CaseTable {
            cases: rows[0].len(),
            values: rows.iter().flat_map(|r| r.iter().copied()).collect(),
        }
    }

    #[test]
    fn the_median_absolute_deviation_and_shares_are_the_textbook_ones() {
        let t = table(&[
            &[Some(1.0), Some(10.0)],
            &[Some(2.0), Some(10.0)],
            &[Some(4.0), Some(10.0)],
            &[Some(9.0), None],
        ]);
        // Case 0: median 3, deviations 2, 1, 1, 6: MAD 1.5. Case 1: all equal: 0.
        assert_eq!(t.mad(), vec![1.5, 0.0]);
        // Case 0: above the worst (1): 0, 1, 3, 8 of 12. Case 1: nothing to share.
        assert_eq!(t.shared(), vec![0.0, 1.0 / 12.0, 3.0 / 12.0, 8.0 / 12.0]);
        assert_eq!(median(vec![]), 0.0);
    }

    #[test]
    fn sharing_rewards_the_one_member_good_on_a_case_no_other_is() {
        // Three do well on case 0; only the fourth scores on case 1, and less.
        let t = table(&[
            &[Some(10.0), Some(0.0)],
            &[Some(10.0), Some(0.0)],
            &[Some(10.0), Some(0.0)],
            &[Some(0.0), Some(5.0)],
        ]);
        let shared = t.shared();
        assert_eq!(shared, vec![1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 1.0]);
    }

    #[test]
    fn a_standing_compares_members_evaluated_on_different_cases() {
        // Case means: 20 and 300; their mean 160. The full member's standing is its fitness.
        let t = table(&[
            &[Some(10.0), Some(290.0)],
            &[Some(30.0), None],
            &[None, Some(310.0)],
        ]);
        let s = t.standing();
        assert_eq!(s[0], 150.0);
        assert_eq!(s[1], 170.0, "10 above the hard case's mean");
        assert_eq!(s[2], 170.0, "10 above the easy case's mean, not 310");
        assert_eq!(table(&[&[None, None]]).standing(), vec![f64::NEG_INFINITY]);
    }

    #[test]
    fn lexicase_filters_case_by_case_and_epsilon_widens_the_filter() {
        let t = table(&[
            &[Some(5.0), Some(1.0), Some(0.0)],
            &[Some(5.0), Some(2.0), Some(0.0)],
            &[Some(4.9), Some(9.0), Some(0.0)],
            &[Some(1.0), Some(0.0), Some(7.0)],
        ]);
        let zero = [0.0; 3];
        assert_eq!(t.lexicase_in_order(&[0, 1, 2], &zero), vec![1]);
        assert_eq!(t.lexicase_in_order(&[1, 0, 2], &zero), vec![2]);
        assert_eq!(t.lexicase_in_order(&[2, 0, 1], &zero), vec![3]);
        // Ties all the way: everyone tied is left.
        assert_eq!(t.lexicase_in_order(&[], &zero), vec![0, 1, 2, 3]);
        // Within 0.2 of the best on case 0, member 2 stays and wins case 1.
        assert_eq!(t.lexicase_in_order(&[0, 1, 2], &[0.2, 0.0, 0.0]), vec![2]);
    }

    #[test]
    fn a_case_without_values_is_passed_over_and_members_without_one_leave_the_pool() {
        let t = table(&[
            &[None, Some(3.0)],
            &[Some(1.0), None],
            &[Some(2.0), Some(1.0)],
        ]);
        assert_eq!(t.lexicase_in_order(&[0, 1], &[0.0; 2]), vec![2]);
        assert_eq!(t.lexicase_in_order(&[1, 0], &[0.0; 2]), vec![0]);
        let lone = table(&[&[None, Some(1.0)], &[None, Some(1.0)]]);
        assert_eq!(lone.lexicase_in_order(&[0, 1], &[0.0; 2]), vec![0, 1]);
    }

    #[test]
    fn selections_read_and_check_as_an_experiment_writes_them() {
        #[derive(Deserialize)]
        struct File {
            selection: Selection,
        }
        let read = |text: &str| toml::from_str::<File>(text).map(|f| f.selection);
        assert_eq!(
            read("selection = { method = \"lexicase\" }").unwrap(),
            Selection::Lexicase
        );
        let ds = read("selection = { method = \"down-sampled-lexicase\", cases = 3 }").unwrap();
        assert_eq!(ds, Selection::DownSampledLexicase { cases: 3 });
        assert_eq!(
            (ds.sample(9), ds.sample(3), ds.sample(2)),
            (Some(3), None, None)
        );
        assert!(read("selection = { method = \"roulette\" }").is_err());
        let err = read("selection = { method = \"lexicase\", cases = 3 }").unwrap_err();
        assert!(
            err.to_string().contains("only down-sampled-lexicase"),
            "{err}"
        );
        assert!(read("selection = { method = \"down-sampled-lexicase\" }").is_err());
        assert!(read("selection = { method = \"lexicase\", size = 3 }").is_err());
        assert_eq!(
            Selection::DownSampledLexicase { cases: 0 }
                .validate()
                .unwrap_err()
                .to_string(),
            "selection.cases = 0: must be at least 1"
        );
        for s in [
            Selection::Tournament,
            Selection::Lexicase,
            Selection::EpsilonLexicase,
            ds,
            Selection::FitnessSharing,
        ] {
            let text =
                toml::to_string(&std::collections::BTreeMap::from([("selection", s)])).unwrap();
            assert_eq!(read(&text).unwrap(), s, "{text}");
            assert!(text.contains(s.name()), "{text}");
        }
    }
}
