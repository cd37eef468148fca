//! The statistical comparisons of arms by their runs' final fitness (the champion over fresh
//! trials, as Table 1): islands against standard per position and overall, the two arms
//! that fill Table 1; the island arm against every other arm, cell by cell; every pair of
//! arms by overall fitness. Each cell is a two-sided Mann-Whitney U test and the
//! Vargha-Delaney A12, the probability that a run of the first arm beats one of the second.
//! The p-values of one table are corrected together by Holm's method: every cell of the
//! island arm's table, every pair, and of islands against standard the positions only (its
//! overall test is a single one). A comparison without its arms is `None`.

use super::cells::{decimals, final_at, label, mean};
use super::table1::pick;
use crate::experiment::runner::{ArmResults, Results};
use crate::protocol::ProtocolKind;
use crate::stats::{holm, mann_whitney, vargha_delaney};
use std::fmt::Write as _;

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
pub(super) fn islands_against_markdown(results: &Results) -> Option<String> {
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

/// Per position and overall, the island protocol against the standard: a Mann-Whitney U
/// test of the runs' final fitness and the Vargha-Delaney A12 (the probability that an
/// island run beats a standard run; 0.5 is no difference). The paper did no test. `None`
/// without both protocols' runs.
pub(super) fn comparison_markdown(results: &Results) -> Option<String> {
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
pub(super) fn pairwise_markdown(results: &Results) -> Option<String> {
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

#[cfg(test)]
mod tests {
    use super::super::testing::{record, results};
    use super::*;
    use crate::experiment::Experiment;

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
        let islands = r.arms.remove(0);
        assert_eq!(islands_against_markdown(&r), None, "no island arm");
        r.arms.insert(0, islands);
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
}
