//! A generation's candidates scored, `score`: each candidate's world made, all their standard
//! runs computed together as one pool of jobs for the workers, each candidate's into its own
//! directory (finished runs kept), and Table 1's columns A and B read back into its objective
//! and measures.
//!
//! A candidate whose runs leave no finite column A and B is an error, never scored as NaN.

use super::method::Method;
use super::record::Candidate;
use super::search::Ask;
use super::world::world_at;
use crate::experiment::{
    self, Experiment, ExperimentError, ExperimentProgress, Workers, read_results,
};
use crate::khepera::ParamError;
use crate::report::table::{PAPER_POSITIONS, Table1};
use crate::stats::spearman;
use std::path::{Path, PathBuf};

/// The directory of candidate `index`'s runs.
fn candidate_dir(dir: &Path, index: u32) -> PathBuf {
    dir.join(format!("candidate-{index:03}"))
}

/// A generation's candidates scored by their standard runs, all computed together by
/// `workers` into each candidate's directory (finished runs kept).
pub(super) fn score(
    method: Method,
    base: &Experiment,
    asks: Vec<Ask>,
    dir: &Path,
    progress: &(dyn Fn(u32, &ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<Vec<Candidate>, ExperimentError> {
    let generation = asks.first().map_or(0, |a| a.generation);
    let mut experiments = Vec::with_capacity(asks.len());
    for a in &asks {
        let world =
            world_at(method.space(), &a.point).map_err(|error| ExperimentError::Invalid {
                file: format!("calibration candidate {}", a.index),
                error,
            })?;
        let experiment = base.clone().with_world(world.clone())?;
        experiments.push((world, experiment, candidate_dir(dir, a.index)));
    }
    let jobs: Vec<(&Experiment, &Path)> = experiments
        .iter()
        .map(|(_, e, d)| (e, d.as_path()))
        .collect();
    experiment::run_builtins_on(&jobs, &|p| progress(generation, p), workers)?;
    let runs = base.arms().map(|(_, arm)| arm.runs).sum::<u32>();
    let paper_a: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
    asks.into_iter()
        .zip(experiments)
        .map(|(a, (world, _, cdir))| {
            let table = Table1::build(&read_results(&cdir)?);
            // Every run measures every position, and there are at least MIN_RUNS of them, so
            // A and B exist; a candidate without them is refused, not scored as NaN.
            let missing = || ExperimentError::Invalid {
                file: cdir.display().to_string(),
                error: ParamError::new("runs", runs, "left no column A and B to score"),
            };
            let column = |c: usize| -> Result<Vec<f64>, ExperimentError> {
                table.rows[..PAPER_POSITIONS.len()]
                    .iter()
                    .map(|r| r.ours[c].filter(|v| v.is_finite()).ok_or_else(missing))
                    .collect()
            };
            let (column_a, column_b) = (column(0)?, column(1)?);
            let overall = table.rows[PAPER_POSITIONS.len()].ours[0].ok_or_else(missing)?;
            Ok(Candidate {
                index: a.index,
                generation: a.generation,
                coordinates: a.coordinates,
                point: a.point,
                world,
                objective: method.objective(&column_a, &column_b, runs),
                within_two_sd: column_a
                    .iter()
                    .zip(&PAPER_POSITIONS)
                    .filter(|(a, p)| (*a - p[0]).abs() <= 2.0 * p[1])
                    .count(),
                rank_correlation: spearman(&column_a, &paper_a),
                column_a,
                column_b: match method {
                    Method::ColumnA => Vec::new(),
                    Method::ColumnsAB => column_b,
                },
                overall,
            })
        })
        .collect()
}
