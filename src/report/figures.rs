//! The figures of a results directory: `figure3.svg`, the nine starting positions with the
//! trajectories of a typical run's best controller (the paper's Figure 3), and
//! `fitness.svg`, the best fitness against births of every run, one panel per arm. With
//! several arms, also `episodes.svg`, each arm's median and quartiles of the best fitness
//! against the run's episodes, all arms on one axis, and `final.svg`, every run's final
//! fitness, arm by arm. For the paper's task, `positions.svg`: every run's final fitness on
//! each starting position, the arms side by side, to show where runs split. The best
//! fitness is the EA's own estimate, a mean over the best's 100 trials a position; of a
//! MAP-Elites archive, the mean of its elites' fitness, each on its own position (what a
//! switch between elites would score, not one controller's), so marked in the legend. Only
//! the final fitness compares every arm alike.

use super::chart::{Band, Curves, band_svg, fitness_svg, grouped_strip_svg, quantile, strip_svg};
use super::table::ReportError;
use super::trajectories::{Panel, trajectories_svg};
use crate::controller::ControllerFile;
use crate::evolve::PAPER_TARGET_FITNESS;
use crate::experiment::runner::{controller_path, history_path};
use crate::experiment::{ArmResults, Results};
use crate::files::read_text;
use crate::khepera::StartPosition;
use crate::network::MirroredController;
use crate::protocol::{Protocol, ProtocolKind};
use crate::seed::Seed;
use std::collections::BTreeMap;
use std::path::Path;

/// The file names of the figures.
pub const FIGURE3: &str = "figure3.svg";
pub const FITNESS: &str = "fitness.svg";
pub const EPISODES: &str = "episodes.svg";
pub const FINAL: &str = "final.svg";
pub const POSITIONS: &str = "positions.svg";

/// Points of an arm's band against episodes. \[default\]
const BAND_POINTS: usize = 100;

/// Both figures of the results in `dir`, by file name (Figure 3 only when a run has a
/// controller to draw).
pub fn figures(dir: &Path, results: &Results) -> Result<Vec<(&'static str, String)>, ReportError> {
    let mut made = Vec::new();
    if let Some(svg) = figure3(dir, results)? {
        made.push((FIGURE3, svg));
    }
    let arms: Vec<&ArmResults> = results
        .arms
        .iter()
        .filter(|a| !a.records.is_empty())
        .collect();
    let histories = arms
        .iter()
        .map(|a| {
            a.records
                .iter()
                .map(|r| history(&history_path(dir, &a.name, r.run)))
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let panels: Vec<Curves> = arms
        .iter()
        .zip(&histories)
        .map(|(a, runs)| Curves {
            name: format!("{} ({})", a.name, a.records[0].protocol),
            runs: runs.iter().map(|h| births_curve(h)).collect(),
        })
        .collect();
    let svg = fitness_svg(
        "Best fitness against births, every run",
        &panels,
        // The paper's target, on the paper's task only.
        super::table::is_papers(results).then_some(PAPER_TARGET_FITNESS),
    );
    made.push((FITNESS, svg));
    if super::table::is_papers(results) {
        made.push((POSITIONS, positions_svg(&arms)));
    }
    if arms.len() >= 2 {
        let curves: Vec<Vec<Vec<(f64, f64)>>> = histories
            .iter()
            .map(|runs| runs.iter().map(|h| episodes_curve(h)).collect())
            .collect();
        let end = curves
            .iter()
            .flatten()
            .filter_map(|c| c.last().map(|p| p.0))
            .fold(0.0, f64::max);
        let bands: Vec<Band> = arms
            .iter()
            .zip(&curves)
            .map(|(a, runs)| Band {
                name: match a.arm.protocol {
                    Protocol::MapElites(_) => format!("{} (mean of elites)", a.name),
                    _ => a.name.clone(),
                },
                points: band(runs, end),
            })
            .collect();
        made.push((
            EPISODES,
            band_svg(
                "Best fitness against episodes: median and quartiles over runs",
                "episodes (every phase)",
                &bands,
            ),
        ));
        let finals: Vec<(String, Vec<f64>)> = arms
            .iter()
            .map(|a| {
                let values = a.records.iter().map(|r| r.final_fitness).collect();
                (a.name.clone(), values)
            })
            .collect();
        made.push((
            FINAL,
            strip_svg(
                "Final fitness of every run (fresh trials), median barred",
                "final fitness",
                &finals,
            ),
        ));
    }
    Ok(made)
}

/// Every run's final fitness (fresh trials) on each starting position, the arms side by
/// side: where some runs solve a position and others fail it, its column splits.
fn positions_svg(arms: &[&ArmResults]) -> String {
    let groups: Vec<String> = StartPosition::all()
        .map(|p| p.index().to_string())
        .collect();
    let series: Vec<(String, Vec<Vec<f64>>)> = arms
        .iter()
        .map(|a| {
            let per_position = StartPosition::all()
                .map(|p| {
                    a.records
                        .iter()
                        .filter_map(|r| super::table::final_at(r, p.index()))
                        .collect()
                })
                .collect();
            (a.name.clone(), per_position)
        })
        .collect();
    grouped_strip_svg(
        "Final fitness of every run on each position (fresh trials), median barred",
        "final fitness, by starting position",
        &groups,
        &series,
    )
}

/// The quartiles and median over `runs` (each a curve of (episodes, best fitness), episodes
/// increasing) at `BAND_POINTS` points from 0 to `end`: a run's value at x is its latest
/// point at or before x (a finished run keeps its last); x where some run has no point yet
/// is left out.
fn band(runs: &[Vec<(f64, f64)>], end: f64) -> Vec<(f64, f64, f64, f64)> {
    (0..=BAND_POINTS)
        .filter_map(|i| {
            let x = end * i as f64 / BAND_POINTS as f64;
            let mut at: Vec<f64> = runs
                .iter()
                .map(|c| c.iter().take_while(|p| p.0 <= x).last().map(|p| p.1))
                .collect::<Option<Vec<f64>>>()?;
            at.sort_by(f64::total_cmp);
            Some((
                x,
                quantile(&at, 0.25)?,
                quantile(&at, 0.5)?,
                quantile(&at, 0.75)?,
            ))
        })
        .collect()
}

/// The arm Figure 3 shows: the standard protocol's if there is one (the paper's figure shows
/// "typical trajectories of the experiments"), else the first arm with runs.
fn figure_arm(results: &Results) -> Option<&ArmResults> {
    let with_runs = || results.arms.iter().filter(|a| !a.records.is_empty());
    with_runs()
        .find(|a| a.records[0].protocol == ProtocolKind::Standard)
        .or_else(|| with_runs().next())
}

/// Figure 3 from the arm's typical run: the one with the median final fitness; none for a
/// task other than the paper's (it has no corridor to draw).
fn figure3(dir: &Path, results: &Results) -> Result<Option<String>, ReportError> {
    let Some(arm) = figure_arm(results).filter(|_| super::table::is_papers(results)) else {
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

/// One row of a history file (the columns of [`crate::experiment::record::HISTORY_HEADER`]
/// in order; the mean fitness is not drawn).
#[derive(serde::Deserialize)]
struct HistoryRow {
    phase: String,
    population: u64,
    births: f64,
    episodes: f64,
    best: f64,
    _mean: f64,
}

/// The rows of one history file, at least one.
fn history(path: &Path) -> Result<Vec<HistoryRow>, ReportError> {
    let text = read_text(path)?;
    let malformed = |line: u64, message: String| ReportError::Malformed {
        path: path.display().to_string(),
        line: line as usize,
        message,
    };
    let columns: Vec<&str> = crate::experiment::record::HISTORY_HEADER
        .split(',')
        .collect();
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(1, |p| p.line());
            malformed(line, e.to_string())
        })?;
        let line = record.position().map_or(1, |p| p.line());
        if record.len() != columns.len() {
            return Err(malformed(
                line,
                format!("expected {} fields, found {}", columns.len(), record.len()),
            ));
        }
        let row = record.deserialize::<HistoryRow>(None).map_err(|e| {
            let field = match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => err.field(),
                _ => None,
            };
            match field {
                Some(k) => malformed(
                    line,
                    format!(
                        "{} = {:?}: not a number",
                        columns[k as usize],
                        record.get(k as usize).unwrap_or_default()
                    ),
                ),
                None => malformed(line, e.to_string()),
            }
        })?;
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(malformed(1, "no rows".to_owned()));
    }
    Ok(rows)
}

/// The rows of a run's last phase (the population whose best is the run's).
fn last_phase(rows: &[HistoryRow]) -> impl Iterator<Item = &HistoryRow> {
    let last = rows.last().map(|r| r.phase.as_str()).unwrap_or_default();
    rows.iter().filter(move |r| r.phase == last)
}

/// Of each stretch of equal fitness, its first and last point draw the same steps.
fn thinned(curve: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    curve
        .iter()
        .enumerate()
        .filter(|&(k, p)| {
            let same = |q: Option<&(f64, f64)>| q.is_some_and(|q| q.1 == p.1);
            !(k > 0 && same(curve.get(k - 1)) && same(curve.get(k + 1)))
        })
        .map(|(_, &p)| p)
        .collect()
}

/// A run's curve against births: the best fitness of its last phase's population against
/// the run's births. Births of earlier phases (islands, the seed's population) come first,
/// so an island run's phase 2 starts at the births its islands made.
fn births_curve(rows: &[HistoryRow]) -> Vec<(f64, f64)> {
    let last = rows.last().map(|r| r.phase.as_str()).unwrap_or_default();
    // The births each earlier population made: its largest count.
    let mut earlier: BTreeMap<(&str, u64), f64> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.phase != last) {
        let e = earlier.entry((&r.phase, r.population)).or_default();
        *e = e.max(r.births);
    }
    let offset: f64 = earlier.values().sum();
    thinned(
        last_phase(rows)
            .map(|r| (offset + r.births, r.best))
            .collect(),
    )
}

/// A run's curve against episodes: the best fitness of its last phase's population against
/// the run's episodes (every phase's).
fn episodes_curve(rows: &[HistoryRow]) -> Vec<(f64, f64)> {
    thinned(last_phase(rows).map(|r| (r.episodes, r.best)).collect())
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
        assert_eq!(births_curve(&history(&p).unwrap()), want);
        let by_episodes = [(50.0, 9.0), (60.0, 10.0), (80.0, 10.0), (90.0, 12.0)];
        assert_eq!(episodes_curve(&history(&p).unwrap()), by_episodes);
        std::fs::write(&p, "header\nstandard,0,x,1,2,3\n").unwrap();
        let e = history(&p).err().unwrap().to_string();
        assert!(e.contains("h.csv: line 2: births = \"x\""), "{e}");
        std::fs::write(&p, "header\nstandard,0,1\n").unwrap();
        assert!(history(&p).err().unwrap().to_string().contains("6 fields"));
    }

    #[test]
    fn a_band_holds_each_runs_latest_value_and_starts_when_every_run_has_one() {
        let runs = vec![
            vec![(0.0, 1.0), (50.0, 3.0)],
            vec![(20.0, 2.0), (60.0, 4.0), (90.0, 8.0)],
            vec![(10.0, 5.0)],
        ];
        let b = band(&runs, 100.0);
        // From x = 20 every run has a value; at 100 they are 3, 8 and 5.
        assert_eq!(b[0], (20.0, 1.5, 2.0, 3.5));
        assert_eq!(b.len(), 81);
        assert_eq!(*b.last().unwrap(), (100.0, 4.0, 5.0, 6.5));
    }
}
