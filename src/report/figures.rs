//! The figures of a results directory: `figure3.svg`, the nine starting positions with the
//! trajectories of a typical run's best controller (the paper's Figure 3), and
//! `fitness.svg`, the best fitness against births of every run, one panel per arm.

use super::chart::{Curves, fitness_svg};
use super::figure::{Panel, trajectories_svg};
use super::table::ReportError;
use crate::controller::ControllerFile;
use crate::evolve::PAPER_TARGET_FITNESS;
use crate::experiment::runner::{controller_path, history_path};
use crate::experiment::{ArmResults, Results};
use crate::files::read_text;
use crate::khepera::StartPosition;
use crate::network::MirroredController;
use crate::seed::Seed;
use std::collections::BTreeMap;
use std::path::Path;

/// The file names of the figures.
pub const FIGURE3: &str = "figure3.svg";
pub const FITNESS: &str = "fitness.svg";

/// Both figures of the results in `dir`, by file name (Figure 3 only when a run has a
/// controller to draw).
pub fn figures(dir: &Path, results: &Results) -> Result<Vec<(&'static str, String)>, ReportError> {
    let mut made = Vec::new();
    if let Some(svg) = figure3(dir, results)? {
        made.push((FIGURE3, svg));
    }
    let panels = results
        .arms
        .iter()
        .filter(|a| !a.records.is_empty())
        .map(|a| curves(dir, a))
        .collect::<Result<Vec<_>, _>>()?;
    let svg = fitness_svg(
        "Best fitness against births, every run",
        &panels,
        Some(PAPER_TARGET_FITNESS),
    );
    made.push((FITNESS, svg));
    Ok(made)
}

/// The arm Figure 3 shows: the standard protocol's if there is one (the paper's figure shows
/// "typical trajectories of the experiments"), else the first arm with runs.
fn figure_arm(results: &Results) -> Option<&ArmResults> {
    let with_runs = || results.arms.iter().filter(|a| !a.records.is_empty());
    with_runs()
        .find(|a| a.records[0].protocol == "standard")
        .or_else(|| with_runs().next())
}

/// Figure 3 from the arm's typical run: the one with the median final fitness.
fn figure3(dir: &Path, results: &Results) -> Result<Option<String>, ReportError> {
    let Some(arm) = figure_arm(results) else {
        return Ok(None);
    };
    let mut runs: Vec<_> = arm.records.iter().collect();
    runs.sort_by(|a, b| a.final_fitness.total_cmp(&b.final_fitness));
    let typical = runs[runs.len() / 2];
    let file = ControllerFile::load(&controller_path(dir, &arm.name, typical.run))?;
    let world = results.experiment.world();
    let mut controller = MirroredController::new(&file.genome);
    let seed = Seed::new(results.experiment.seed()).child(u64::from(typical.run));
    let panels = Panel::traced(world, &mut controller, StartPosition::all(), seed);
    let title = format!(
        "{}: run {} (median of {} runs), final fitness {:.1}",
        arm.name,
        typical.run,
        runs.len(),
        typical.final_fitness
    );
    Ok(Some(trajectories_svg(world, &title, &panels)))
}

/// One arm's curves: for every run, the best fitness of its last phase's population against
/// the run's births. Births of earlier phases (islands, the seed's population) come first,
/// so an island run's phase 2 starts at the births its islands made.
fn curves(dir: &Path, arm: &ArmResults) -> Result<Curves, ReportError> {
    let runs = arm
        .records
        .iter()
        .map(|r| history(&history_path(dir, &arm.name, r.run)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Curves {
        name: format!("{} ({})", arm.name, arm.records[0].protocol),
        runs,
    })
}

/// The curve of one history file.
fn history(path: &Path) -> Result<Vec<(f64, f64)>, ReportError> {
    let text = read_text(path)?;
    let malformed = |line: usize, message: String| ReportError::Malformed {
        path: path.display().to_string(),
        line,
        message,
    };
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let [phase, population, births, _, best, _] = f[..] else {
            return Err(malformed(
                n + 1,
                format!("expected 6 fields, found {}", f.len()),
            ));
        };
        let number = |v: &str, what: &str| {
            v.parse::<f64>()
                .map_err(|_| malformed(n + 1, format!("{what} = {v:?}: not a number")))
        };
        rows.push((
            phase.to_owned(),
            number(population, "population")?,
            number(births, "births")?,
            number(best, "best_fitness")?,
        ));
    }
    let Some(last) = rows.last().map(|r| r.0.clone()) else {
        return Err(malformed(1, "no rows".to_owned()));
    };
    // The births each earlier population made: its largest count.
    let mut earlier: BTreeMap<(String, u64), f64> = BTreeMap::new();
    for (phase, population, births, _) in rows.iter().filter(|r| r.0 != last) {
        let e = earlier
            .entry((phase.clone(), *population as u64))
            .or_default();
        *e = e.max(*births);
    }
    let offset: f64 = earlier.values().sum();
    let curve: Vec<(f64, f64)> = rows
        .into_iter()
        .filter(|r| r.0 == last)
        .map(|(_, _, births, best)| (offset + births, best))
        .collect();
    // Of each stretch of equal fitness, its first and last point draw the same steps.
    Ok(curve
        .iter()
        .enumerate()
        .filter(|&(k, p)| {
            let same = |q: Option<&(f64, f64)>| q.is_some_and(|q| q.1 == p.1);
            !(k > 0 && same(curve.get(k - 1)) && same(curve.get(k + 1)))
        })
        .map(|(_, &p)| p)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_history_curve_starts_after_the_earlier_phases() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("h.csv");
        let csv = "phase,population,births,episodes,best_fitness,mean_fitness\n\
                   phase1,0,0,10,5,1\nphase1,1,0,20,6,1\nphase1,0,3,30,7,1\nphase1,1,2,40,8,1\n\
                   phase2,0,0,50,9,1\nphase2,0,1,60,10,1\nphase2,0,2,70,10,1\n\
                   phase2,0,3,80,10,1\nphase2,0,4,90,12,1\n";
        std::fs::write(&p, csv).unwrap();
        // Phase 2 starts after the islands' 3 + 2 births; the middle of a flat stretch goes.
        let want = [(5.0, 9.0), (6.0, 10.0), (8.0, 10.0), (9.0, 12.0)];
        assert_eq!(history(&p).unwrap(), want);
        std::fs::write(&p, "header\nstandard,0,x,1,2,3\n").unwrap();
        let e = history(&p).unwrap_err().to_string();
        assert!(e.contains("h.csv: line 2: births = \"x\""), "{e}");
        std::fs::write(&p, "header\nstandard,0,1\n").unwrap();
        assert!(history(&p).unwrap_err().to_string().contains("6 fields"));
    }
}
