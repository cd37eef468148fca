//! Calibration of the world's unpublished parameters against the paper's standard arm,
//! columns A and B, and only against them (SPEC 12): columns C to F, the island-of-origin
//! findings and the seeded runs stay validation.
//!
//! # Method
//!
//! A candidate is a world: the default one with the \[default\] parameters of the search's
//! space set (each over its plausible range). It is scored by the standard protocol's runs
//! (`runs` of them; the final best's per-position fitness over 100 fresh trials, as in
//! Table 1), every candidate with the same run seeds (common random numbers), so that
//! candidates differ by their worlds and not by their luck. Lower is better.
//!
//! Two searches are defined ([`Method`]): the second calibration's ([`Method::ColumnA`],
//! `calibration/cmaes-search.json`), which fitted column A alone, kept so that its record
//! replays; and the third's ([`Method::ColumnsAB`]), which fits column B too, so that the
//! hard positions are hard the paper's way (runs that split between solving a position and
//! failing it), and adds `box_lift` to the space. Column A's term is the mean over the nine
//! positions of the squared distance from the paper's column A in units of the paper's
//! column B (at least [`SD_FLOOR`]); column B's is the mean of the squared distance of
//! log B from the paper's, in units of the standard error of the log of a sample sd from
//! the paper's 8 runs and our `runs` together ([`log_sd_variance`]).
//!
//! The search is CMA-ES (the `cmaes` crate, seeded, its default population for the
//! dimension) over coordinates in which every range is 0 to 1, folded back into the range
//! at its edges (a triangle wave), so that every point CMA-ES samples is a world.
//!
//! The paper's "the walls, especially the right one, are rough" is a constraint of the
//! search, not a fitted result: the left wall's tilt, share of turned bricks and friction
//! are searched as shares of the right wall's, so the right wall is at least as rough as the
//! left in every respect. The side slots of robot and box are searched as shares of the
//! widest slot at which the world still fits them (found by bisection), so a box can start
//! rubbing its wall.
//!
//! # A generation at a time
//!
//! The `cmaes` crate evaluates a generation's points one by one inside its step. A
//! generation's candidates are scored together instead, all their runs one pool of jobs for
//! the worker threads or MPI ranks ([`crate::experiment::run_many_on`]), by asking and
//! telling over the crate's step: CMA-ES is deterministic given its seed and the values it
//! was told, so the record replayed through a fresh CMA-ES brings it to the state after the
//! last whole generation, and one more step, told nothing that matters, yields the next
//! generation's points (which the values told cannot change: they are sampled first). Those
//! points are scored, recorded, and the next ask replays them in turn.
//!
//! The whole search is a pure function of its plan. `calibration.json` is rewritten after
//! every generation; a search started again in the same directory replays the candidates it
//! holds (checking that each is the point CMA-ES samples next) and goes on from there, for
//! as many generations as the new plan asks; a generation left half scored keeps the runs it
//! finished.
//!
//! # Files
//!
//! From the searched parameters up to the entry point; each uses only those above it:
//! - `space`: the parameters searched, their ranges and steps, the starts, the folding.
//! - `objective`: column A's and column B's terms.
//! - `world`: a point as a world.
//! - `method`: the two searches, [`Method`].
//! - `record`: the record, [`Calibration`], [`Candidate`] and [`Plan`].
//! - `aims`: the aims, and how a candidate stands against them, [`Aims`].
//! - `markdown`: the record as Markdown.
//! - `search`: ask and tell over the `cmaes` crate, a generation at a time.
//! - `score`: a generation's candidates scored as one pool of runs.
//! - this module: [`calibrate`], a search from its plan into a directory, resumed from the
//!   record there.

mod aims;
mod markdown;
mod method;
mod objective;
mod record;
mod score;
mod search;
mod space;
mod world;

pub use aims::{
    AIM_B_FACTOR, AIM_B_HARD, AIM_B_SHAPE, AIM_B_WITHIN, AIM_CENTRE_MARGIN, AIM_FIVE_AMONG,
    AIM_OVERALL_GAP, AIM_RANK_CORRELATION, AIM_WITHIN_TWO_SD, Aims, EASY_SPREAD, HARD_SPREAD,
};
pub use markdown::markdown;
pub use method::Method;
pub use objective::{B_FLOOR, PAPER_RUNS, SD_FLOOR, log_sd_variance, objective, objective_b};
pub use record::{Calibration, Candidate, Plan};
pub use search::{Ask, SIGMA0};
pub use space::{Dimension, SPACE_A, SPACE_AB, START_A, START_AB, point_of};
pub use world::world_at;

use crate::experiment::{Experiment, ExperimentError, ExperimentProgress, Workers};
use crate::files::{read_text, write_atomic};
use crate::khepera::ParamError;
use score::score;
use search::search;
use std::path::Path;

/// The arm of `experiments/table1.toml` whose columns A and B are fitted.
const STANDARD_ARM: &str = "standard";

/// The least runs a candidate of a search of column B takes: fewer give too rough an
/// estimate of an sd. \[default\]
pub const MIN_RUNS: u32 = 16;

/// Run the search into `dir`: each candidate's runs in its own directory (finished runs are
/// kept), a generation's runs all together, `calibration.json` rewritten after every
/// generation, `best-world.toml` at the end. A `calibration.json` already in `dir` is this
/// search's, begun: it is replayed and the search goes on. The candidates' runs are computed
/// by `workers` (this process's threads, or MPI ranks). `progress` sees the generation and
/// its runs' progress. Returns the record and, if CMA-ES stopped on its own, why.
pub fn calibrate(
    plan: &Plan,
    dir: &Path,
    progress: &(dyn Fn(u32, &ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<(Calibration, Option<String>), ExperimentError> {
    let method = Method::CURRENT;
    if plan.runs < MIN_RUNS {
        return Err(ExperimentError::Invalid {
            file: "calibrate".to_owned(),
            error: ParamError::new(
                "runs",
                plan.runs,
                format!("must be at least {MIN_RUNS} to estimate column B"),
            ),
        });
    }
    let record_path = dir.join("calibration.json");
    let previous = if record_path.exists() {
        let text = read_text(&record_path)?;
        let old: Calibration =
            serde_json::from_str(&text).map_err(|e| ExperimentError::Syntax {
                file: record_path.display().to_string(),
                problem: format!("not a calibration record: {e}"),
            })?;
        let same = old.method() == Some(method)
            && old.population == method.population()
            && (old.plan.runs, old.plan.seed) == (plan.runs, plan.seed);
        if !same {
            return Err(ExperimentError::DifferentExperiment {
                path: record_path.display().to_string(),
                difference: format!(
                    "a search of {} runs per candidate, seed {}, by {}",
                    old.plan.runs, old.plan.seed, old.method
                ),
            });
        }
        old.candidates
    } else {
        Vec::new()
    };
    let base = Experiment::table1()
        .only_arm(STANDARD_ARM)
        .expect("table1.toml has a standard arm")
        .with_seed(plan.seed)
        .with_runs(plan.runs)?;
    let (calibration, stopped) = search(
        method,
        plan,
        &previous,
        |asks| score(method, &base, asks, dir, progress, workers),
        |record| {
            let json =
                serde_json::to_string_pretty(record).expect("a calibration always serialises");
            Ok(write_atomic(&record_path, json.as_bytes())?)
        },
        |index| ExperimentError::DifferentExperiment {
            path: record_path.display().to_string(),
            difference: format!("its candidate {index} is not the point this search samples"),
        },
    )?;
    let json = serde_json::to_string_pretty(&calibration).expect("a calibration always serialises");
    write_atomic(&record_path, json.as_bytes())?;
    if let Some(best) = calibration.best() {
        write_atomic(
            &dir.join("best-world.toml"),
            best.world.to_toml().as_bytes(),
        )?;
    }
    Ok((calibration, stopped))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment;

    #[test]
    fn a_search_of_too_few_runs_is_refused_before_anything_runs() {
        let dir = tempfile::tempdir().unwrap();
        let plan = Plan {
            runs: MIN_RUNS - 1,
            generations: 1,
            seed: 1,
        };
        let e = calibrate(&plan, dir.path(), &|_, _| {}, &experiment::Local)
            .unwrap_err()
            .to_string();
        assert!(e.contains("runs = 15") && e.contains("at least 16"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
