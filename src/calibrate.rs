//! Calibration of the world's unpublished parameters against the paper's column A, and only
//! against it (SPEC 12): columns C to F, the island-of-origin findings and the seeded runs stay
//! validation.
//!
//! # Method
//!
//! A candidate is a world: the default one with the \[default\] parameters of [`SPACE`] set
//! (each over its plausible range). Its score is the standard protocol's column A over
//! `runs` runs (the final best's per-position fitness over 100 fresh trials, as in Table 1),
//! every candidate with the same run seeds (common random numbers), so that candidates
//! differ by their worlds and not by their luck. The objective is the mean over the nine
//! positions of the squared distance from the paper's column A in units of the paper's
//! column B (at least [`SD_FLOOR`]); lower is better.
//!
//! The search is CMA-ES (the `cmaes` crate, seeded, its default population for the
//! dimension) over coordinates in which every range is 0 to 1, folded back into the range
//! at its edges (a triangle wave), so that every point CMA-ES samples is a world. It starts
//! at the last search's best world ([`START`]) with a step of [`SIGMA0`] of every range.
//!
//! The paper's "the walls, especially the right one, are rough" is a constraint of the
//! search, not a fitted result: the left wall's tilt, share of turned bricks and friction
//! are searched as shares of the right wall's, so the right wall is at least as rough as the
//! left in every respect. The side slots of robot and box are searched as shares of the
//! widest slot at which the world still fits them (found by bisection), so a box can start
//! rubbing its wall.
//!
//! The whole search is a pure function of its plan. `calibration.json` is rewritten after
//! every candidate; a search started again in the same directory replays the candidates it
//! holds (checking that each is the point CMA-ES samples next) and goes on from there, for
//! as many generations as the new plan asks.

use crate::experiment::{
    self, Experiment, ExperimentError, ExperimentProgress, Workers, read_results,
};
use crate::files::{read_text, write_atomic};
use crate::khepera::{ParamError, World, WorldParams, rough_pattern};
use crate::report::table::{PAPER_POSITIONS, Table1};
use crate::stats::spearman;
use cmaes::{CMAESOptions, DVector};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One parameter of the search: its name, its plausible range, and the step its values are
/// rounded to (so that a chosen world reads as it was tried).
#[derive(Clone, Copy, Debug)]
pub struct Dimension {
    pub key: &'static str,
    pub low: f64,
    pub high: f64,
    pub step: f64,
}

const fn dim(key: &'static str, low: f64, high: f64, step: f64) -> Dimension {
    Dimension {
        key,
        low,
        high,
        step,
    }
}

/// The parameters searched and their plausible ranges. [default: all of them]
/// - `robot_slot`, `box_slot`: the side slots' offsets from the centre line (SPEC 6), as
///   shares of the widest offset at which every start still fits off the walls. At 1 the
///   robot's probes or the box touch the wall's jutting bricks;
/// - `start_gap`: box ahead of robot by 60 to 260 mm (touching is 57.5 mm at the largest
///   box), wider than the last search's 100 to 160, whose best sat at 158;
/// - `box_radius`: 15 to 30 mm, a box of a Khepera's size (55 mm across) or smaller;
/// - `box_grip`: the robot-box friction coefficient, 0 (SPEC's frictionless contact) to 2;
/// - `right_wall.tilt_deg`: the turn of the right wall's rough bricks, 0 to 45 degrees (three
///   of KSim's 15 degree steps);
/// - `right_wall.turned`: the share of the right wall's bricks that are turned
///   ([`rough_pattern`]), 0 to 1;
/// - `right_wall.friction`: 0 to 0.9 of a sliding push lost;
/// - `left_wall.tilt_share`, `left_wall.turned_share`, `left_wall.friction_share`: the left
///   wall's tilt, number of turned bricks and friction as shares of the right wall's.
pub const SPACE: [Dimension; 11] = [
    dim("robot_slot", 0.0, 1.0, 0.01),
    dim("box_slot", 0.0, 1.0, 0.01),
    dim("start_gap", 60.0, 260.0, 1.0),
    dim("box_radius", 15.0, 30.0, 0.5),
    dim("box_grip", 0.0, 2.0, 0.05),
    dim("right_wall.tilt_deg", 0.0, 45.0, 0.5),
    dim("right_wall.turned", 0.0, 1.0, 0.01),
    dim("right_wall.friction", 0.0, 0.9, 0.01),
    dim("left_wall.tilt_share", 0.0, 1.0, 0.01),
    dim("left_wall.turned_share", 0.0, 1.0, 0.01),
    dim("left_wall.friction_share", 0.0, 1.0, 0.01),
];

/// Where the search starts: about the best world of the last search (the two-stage random
/// search over seven parameters, `calibration/random-search.json`, candidate 32, objective
/// 2.80), in these coordinates: its 24 mm slots are about 0.27 and 0.26 of the widest that
/// fit (89.75 and 93.75 mm in its world), 9 of the right wall's 18 bricks are turned and 4
/// of the left's, its left friction is 0.77 of the right's. It was fitted to column A
/// alone, as this search is; it started from SPEC's guesses (slots 70 mm, gap 130, radius
/// 20, tilt 15, frictions 0.25 and 0.5, no grip). \[default\]
pub const START: [f64; SPACE.len()] = [
    0.27, 0.26, 158.0, 26.0, 0.25, 24.0, 0.5, 0.13, 1.0, 0.44, 0.77,
];

/// CMA-ES's initial step, a share of every range. \[default\] broad enough to reach across
/// half a range in two steps, as the ranges are only plausible, not known.
pub const SIGMA0: f64 = 0.25;

/// The widest slot offsets are found to within this many mm; a slot's offset is rounded
/// down to a multiple of it. \[default\]
const SLOT_STEP: f64 = 0.25;

/// The objective's unit for a position: the paper's sd, but at least this, so that a
/// position the paper's eight runs happened to agree on does not dominate. \[default\]
pub const SD_FLOOR: f64 = 5.0;

/// The arm of `experiments/table1.toml` whose column A is fitted.
const STANDARD_ARM: &str = "standard";

/// How a search runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Standard runs per candidate (the issue asks for at least 16).
    pub runs: u32,
    /// CMA-ES generations, each of the default population for the dimension.
    pub generations: u32,
    /// The search's seed (CMA-ES's sampling) and the runs' experiment seed.
    pub seed: u64,
}

/// One candidate and how it scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    pub index: u32,
    pub generation: u32,
    /// CMA-ES's point: one coordinate per dimension of [`SPACE`], its range 0 to 1 before
    /// folding.
    pub coordinates: Vec<f64>,
    /// The searched parameters, in the order of [`SPACE`], folded and rounded.
    pub point: Vec<f64>,
    pub world: WorldParams,
    /// Column A, positions 0 to 8.
    pub column_a: Vec<f64>,
    /// The mean over runs of the 9-position mean.
    pub overall: f64,
    pub objective: f64,
    /// Positions within two of the paper's sds of its column A.
    pub within_two_sd: usize,
    /// Spearman's rank correlation of column A with the paper's.
    pub rank_correlation: Option<f64>,
}

/// A whole search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    pub method: String,
    pub plan: Plan,
    /// CMA-ES's population: candidates per generation.
    pub population: u32,
    pub candidates: Vec<Candidate>,
    /// The index of the best candidate.
    pub best: u32,
}

const METHOD: &str = "CMA-ES (cmaes crate, default population, seeded) over the ranges \
                      scaled to 0..1 and folded at their edges; the left wall's roughness \
                      as shares of the right's; side slots as shares of the widest that fits \
                      (see islands::calibrate)";

/// The objective of a column A: see the module docs.
pub fn objective(column_a: &[f64]) -> f64 {
    column_a
        .iter()
        .zip(&PAPER_POSITIONS)
        .map(|(a, paper)| ((a - paper[0]) / paper[1].max(SD_FLOOR)).powi(2))
        .sum::<f64>()
        / PAPER_POSITIONS.len() as f64
}

/// A coordinate folded into 0..1: the identity inside, mirrored at each edge (a triangle
/// wave of period 2).
fn fold(x: f64) -> f64 {
    let y = x.rem_euclid(2.0);
    if y <= 1.0 { y } else { 2.0 - y }
}

/// CMA-ES's coordinates as the searched parameters: folded into their ranges and rounded
/// to their steps.
pub fn point_of(coordinates: &[f64]) -> Vec<f64> {
    SPACE
        .iter()
        .zip(coordinates)
        .map(|(d, &x)| {
            let v = d.low + fold(x) * (d.high - d.low);
            // Divided by the inverse step, so that 0.01 steps print as two decimals.
            ((v / d.step).round() / d.step.recip()).clamp(d.low, d.high)
        })
        .collect()
}

/// The coordinates of a point of the searched parameters (the inverse of [`point_of`]
/// inside the ranges).
fn coordinates_of(point: &[f64]) -> Vec<f64> {
    SPACE
        .iter()
        .zip(point)
        .map(|(d, &v)| (v - d.low) / (d.high - d.low))
        .collect()
}

/// The widest offset, to [`SLOT_STEP`], at which `set` still gives a world that fits every
/// start; 0 if only the centre line does. Feasibility is taken as monotone in the offset (a
/// start farther out is nearer its wall).
fn widest_slot(w: &WorldParams, set: fn(&mut WorldParams, f64)) -> f64 {
    let fits = |offset: f64| {
        let mut w = w.clone();
        set(&mut w, offset);
        World::new(&w).is_ok()
    };
    let (mut lo, mut hi) = (0.0, 0.5 * (w.corridor_right - w.corridor_left));
    while hi - lo > SLOT_STEP {
        let mid = 0.5 * (lo + hi);
        if fits(mid) { lo = mid } else { hi = mid }
    }
    slot_floor(lo)
}

/// `offset` rounded down to a multiple of [`SLOT_STEP`].
fn slot_floor(offset: f64) -> f64 {
    (offset / SLOT_STEP).floor() * SLOT_STEP
}

/// The default world with the searched parameters set to `point` (in the order of
/// [`SPACE`]), checked to be a world.
pub fn world_at(point: &[f64]) -> Result<WorldParams, ParamError> {
    let [
        robot,
        boxed,
        gap,
        radius,
        grip,
        tilt,
        turned,
        friction,
        tilt_l,
        turned_l,
        friction_l,
    ] = <[f64; SPACE.len()]>::try_from(point).expect("a point of every dimension");
    let mut w = WorldParams {
        start_gap: gap,
        box_radius: radius,
        box_grip: grip,
        robot_slot_offset: 0.0,
        box_slot_offset: 0.0,
        ..WorldParams::default()
    };
    let bricks = w.wall_bricks();
    let right_turned = (turned * bricks as f64).round() as usize;
    let left_turned = (turned_l * right_turned as f64).round() as usize;
    w.right_wall.tilt_deg = tilt;
    w.right_wall.pattern = rough_pattern(right_turned, bricks);
    w.right_wall.friction = friction;
    w.left_wall.tilt_deg = tilt_l * tilt;
    w.left_wall.pattern = rough_pattern(left_turned, bricks);
    w.left_wall.friction = friction_l * friction;
    let robot_widest = widest_slot(&w, |w, v| w.robot_slot_offset = v);
    let box_widest = widest_slot(&w, |w, v| w.box_slot_offset = v);
    w.robot_slot_offset = slot_floor(robot * robot_widest);
    w.box_slot_offset = slot_floor(boxed * box_widest);
    World::new(&w)?;
    Ok(w)
}

/// A search's record: as far as it has gone.
impl Calibration {
    fn new(plan: &Plan, population: u32) -> Self {
        Calibration {
            method: METHOD.to_owned(),
            plan: *plan,
            population,
            candidates: Vec::new(),
            best: 0,
        }
    }

    /// Record a scored candidate, and whether it is the best so far.
    fn push(&mut self, candidate: Candidate) {
        let better = self
            .candidates
            .get(self.best as usize)
            .is_none_or(|b| candidate.objective < b.objective);
        if better {
            self.best = candidate.index;
        }
        self.candidates.push(candidate);
    }

    /// The best candidate so far.
    pub fn best(&self) -> Option<&Candidate> {
        self.candidates.get(self.best as usize)
    }
}

/// CMA-ES over [`SPACE`] for `plan.generations` generations (or as many as `previous`
/// holds, if more), each new candidate scored by `score` (given its index, generation,
/// coordinates and point) and then passed to `seen` with the record so far. The candidates
/// of `previous` (a record of this search, perhaps shorter) are replayed, not scored again;
/// `mismatch(index)` is the error of a record whose candidate `index` is not the point
/// CMA-ES samples. Returns the record and, if CMA-ES stopped on its own before the end, its
/// reasons.
fn search<E>(
    plan: &Plan,
    previous: &[Candidate],
    mut score: impl FnMut(u32, u32, Vec<f64>, Vec<f64>) -> Result<Candidate, E>,
    mut seen: impl FnMut(&Calibration) -> Result<(), E>,
    mismatch: impl Fn(u32) -> E,
) -> Result<(Calibration, Option<String>), E> {
    let mut record = Calibration::new(plan, POPULATION);
    let mut failure: Option<E> = None;
    let objective_fn = |x: &DVector<f64>| -> f64 {
        if failure.is_some() {
            return f64::NAN;
        }
        let index = record.candidates.len() as u32;
        let coordinates: Vec<f64> = x.iter().copied().collect();
        let candidate = match previous.get(index as usize) {
            Some(old) if same_point(&old.coordinates, &coordinates) => Ok(old.clone()),
            Some(_) => Err(mismatch(index)),
            None => score(
                index,
                index / POPULATION,
                point_of(&coordinates),
                coordinates,
            ),
        };
        let value = candidate.as_ref().ok().map(|c| c.objective);
        match candidate {
            Ok(c) => record.push(c),
            Err(e) => failure = Some(e),
        }
        if failure.is_none()
            && index as usize >= previous.len()
            && let Err(e) = seen(&record)
        {
            failure = Some(e);
        }
        match (value, &failure) {
            (Some(v), None) => v,
            _ => f64::NAN,
        }
    };
    let mut cma = CMAESOptions::new(coordinates_of(&START), SIGMA0)
        .population_size(POPULATION as usize)
        .seed(plan.seed)
        .build(objective_fn)
        .expect("the search's CMA-ES options are valid");
    let generations = plan
        .generations
        .max((previous.len() as u32).div_ceil(POPULATION));
    let mut stopped = None;
    for _ in 0..generations {
        if let Some(end) = cma.next() {
            stopped = Some(format!("{:?}", end.reasons));
            break;
        }
    }
    drop(cma);
    if let Some(e) = failure {
        return Err(e);
    }
    record.plan.generations = generations;
    Ok((record, stopped))
}

/// Whether a recorded point is the one CMA-ES samples now: equal to within a part in 10^9
/// of the coordinates' size. CMA-ES's own arithmetic (the `cmaes` crate, over `nalgebra` and
/// the platform's `exp`, `ln` and `sqrt`) may differ in the last bits on another platform;
/// the replay then goes on from the recorded point, which is what the record's runs used.
fn same_point(recorded: &[f64], sampled: &[f64]) -> bool {
    recorded.len() == sampled.len()
        && recorded
            .iter()
            .zip(sampled)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(1.0))
}

/// CMA-ES's default population for the dimension of [`SPACE`], 4 + floor(3 ln 11), stated
/// so that records say it.
pub const POPULATION: u32 = 11;

/// The directory of candidate `index`'s runs.
fn candidate_dir(dir: &Path, index: u32) -> PathBuf {
    dir.join(format!("candidate-{index:03}"))
}

/// A candidate scored by its standard runs, computed into `cdir` (finished runs kept).
fn score(
    base: &Experiment,
    (index, generation, point, coordinates): (u32, u32, Vec<f64>, Vec<f64>),
    cdir: &Path,
    progress: &(dyn Fn(u32, &ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<Candidate, ExperimentError> {
    let world = world_at(&point).map_err(|error| ExperimentError::Invalid {
        file: format!("calibration candidate {index}"),
        error,
    })?;
    let experiment = base.clone().with_world(world.clone())?;
    std::fs::create_dir_all(cdir).map_err(|source| {
        ExperimentError::File(crate::files::FileError::Io {
            path: cdir.to_owned(),
            source,
        })
    })?;
    experiment::run_on(&experiment, cdir, &|p| progress(index, p), workers)?;
    let table = Table1::build(&read_results(cdir)?);
    let column_a: Vec<f64> = table.rows[..PAPER_POSITIONS.len()]
        .iter()
        .map(|r| r.ours[0].unwrap_or(f64::NAN))
        .collect();
    let overall = table.rows[PAPER_POSITIONS.len()].ours[0].unwrap_or(f64::NAN);
    let paper_a: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
    Ok(Candidate {
        index,
        generation,
        coordinates,
        point,
        world,
        objective: objective(&column_a),
        within_two_sd: column_a
            .iter()
            .zip(&PAPER_POSITIONS)
            .filter(|(a, p)| (*a - p[0]).abs() <= 2.0 * p[1])
            .count(),
        rank_correlation: spearman(&column_a, &paper_a),
        column_a,
        overall,
    })
}

/// Run the search into `dir`: each candidate's runs in its own directory (finished runs are
/// kept), `calibration.json` rewritten after every candidate, `best-world.toml` at the end.
/// A `calibration.json` already in `dir` is this search's, begun: it is replayed and the
/// search goes on. The candidates' runs are computed by `workers` (this process's threads,
/// or MPI ranks). Returns the record and, if CMA-ES stopped on its own, why.
pub fn calibrate(
    plan: &Plan,
    dir: &Path,
    progress: &(dyn Fn(u32, &ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<(Calibration, Option<String>), ExperimentError> {
    let record_path = dir.join("calibration.json");
    let previous = if record_path.exists() {
        let text = read_text(&record_path)?;
        let old: Calibration =
            serde_json::from_str(&text).map_err(|e| ExperimentError::Syntax {
                file: record_path.display().to_string(),
                problem: format!("not a calibration record: {e}"),
            })?;
        let same = old.method == METHOD
            && old.population == POPULATION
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
        plan,
        &previous,
        |index, generation, point, coordinates| {
            let cdir = candidate_dir(dir, index);
            score(
                &base,
                (index, generation, point, coordinates),
                &cdir,
                progress,
                workers,
            )
        },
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

/// The calibration's aims, all on column A (the project's, set when this world was asked to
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

/// How a candidate's column A stands against each aim.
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
}

impl Aims {
    pub fn of(c: &Candidate) -> Aims {
        let a = &c.column_a;
        let paper_overall = crate::report::table::PAPER_OVERALL[0].expect("the paper's A");
        Aims {
            within_two_sd: c.within_two_sd,
            overall_gap: c.overall - paper_overall,
            rank_correlation: c.rank_correlation,
            centre_margin: a[4] - a[0].max(a[8]),
            five_place: 1 + a.iter().filter(|&&v| v < a[5]).count(),
        }
    }

    /// Whether each aim is met, in the order of the fields.
    pub fn met(&self) -> [bool; 5] {
        [
            self.within_two_sd >= AIM_WITHIN_TWO_SD,
            self.overall_gap.abs() <= AIM_OVERALL_GAP,
            self.rank_correlation
                .is_some_and(|r| r >= AIM_RANK_CORRELATION),
            self.centre_margin >= AIM_CENTRE_MARGIN,
            self.five_place <= AIM_FIVE_AMONG,
        ]
    }
}

/// The search as a Markdown table, best first, and its best candidate against the aims.
pub fn markdown(c: &Calibration) -> String {
    let mut s = format!(
        "# Calibration\n\n{}; {} runs per candidate, {} generations of {}, seed {}. \
         Objective: mean over positions of ((A - paper A) / max(paper B, {SD_FLOOR}))^2.\n\n",
        c.method, c.plan.runs, c.plan.generations, c.population, c.plan.seed
    );
    s.push_str("| candidate | generation | ");
    for d in &SPACE {
        s.push_str(&format!("{} | ", d.key));
    }
    s.push_str(
        "objective | overall | within 2 sd | rank corr. | A4 - max(A0, A8) | 5's place | aims met \
         | column A, positions 0-8 |\n|",
    );
    s.push_str(&"---|".repeat(SPACE.len() + 10));
    s.push('\n');
    let mut order: Vec<&Candidate> = c.candidates.iter().collect();
    order.sort_by(|a, b| a.objective.total_cmp(&b.objective));
    for k in order {
        s.push_str(&format!("| {} | {} | ", k.index, k.generation));
        for v in &k.point {
            s.push_str(&format!("{v:.2} | "));
        }
        let a: Vec<String> = k.column_a.iter().map(|v| format!("{v:.0}")).collect();
        let aims = Aims::of(k);
        s.push_str(&format!(
            "{:.2} | {:.1} | {} | {} | {:.0} | {} | {} | {} |\n",
            k.objective,
            k.overall,
            k.within_two_sd,
            k.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            aims.centre_margin,
            aims.five_place,
            aims.met().iter().filter(|&&m| m).count(),
            a.join(", ")
        ));
    }
    if let Some(best) = c.best() {
        let aims = Aims::of(best);
        let [within, overall, rank, centre, five] =
            aims.met().map(|m| if m { "met" } else { "missed" });
        s.push_str(&format!(
            "\n## The best candidate ({}) against the aims\n\n\
             - at least {AIM_WITHIN_TWO_SD} of 9 positions within two of the paper's sds: {} ({within});\n\
             - the overall mean within {AIM_OVERALL_GAP} of 313.5: {:+.1} ({overall});\n\
             - rank correlation at least {AIM_RANK_CORRELATION}: {} ({rank});\n\
             - A4 above both A0 and A8 by at least {AIM_CENTRE_MARGIN}: by {:.1} ({centre});\n\
             - position 5 among the {AIM_FIVE_AMONG} hardest: it is the {}{} hardest ({five}).\n",
            best.index,
            aims.within_two_sd,
            aims.overall_gap,
            aims.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            aims.centre_margin,
            aims.five_place,
            match aims.five_place {
                1 => "st",
                2 => "nd",
                3 => "rd",
                _ => "th",
            },
        ));
    }
    s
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
    fn the_aims_are_measured_on_column_a() {
        let paper: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
        let candidate = |column_a: Vec<f64>, overall| Candidate {
            index: 0,
            generation: 0,
            coordinates: Vec::new(),
            point: Vec::new(),
            world: WorldParams::default(),
            within_two_sd: 9,
            rank_correlation: spearman(&column_a, &paper),
            column_a,
            overall,
            objective: 0.0,
        };
        let aims = Aims::of(&candidate(paper.clone(), 313.5));
        assert_eq!(aims.met(), [true; 5]);
        assert!(
            (aims.centre_margin - (374.8 - 351.0)).abs() < 1e-9,
            "{aims:?}"
        );
        assert_eq!(aims.five_place, 1);
        // This world's old trouble: 0, 4 and 8 alike, 5 middling.
        let mut flat = paper.clone();
        (flat[0], flat[4], flat[8], flat[5]) = (364.0, 364.0, 364.0, 330.0);
        let aims = Aims::of(&candidate(flat, 330.0));
        assert_eq!(aims.met()[1..], [false, false, false, false]);
        assert_eq!(aims.five_place, 4);
    }

    #[test]
    fn folding_keeps_every_coordinate_in_range() {
        for (x, t) in [
            (0.3, 0.3),
            (1.2, 0.8),
            (-0.25, 0.25),
            (2.5, 0.5),
            (-1.5, 0.5),
        ] {
            assert!((fold(x) - t).abs() < 1e-12, "{x}");
        }
        let p = point_of(&[-3.7, 9.1, 0.5, 1.0, 0.0, 0.33, 1.5, -0.5, 2.0, 0.999, 0.001]);
        for (d, v) in SPACE.iter().zip(&p) {
            assert!((d.low..=d.high).contains(v), "{} = {v}", d.key);
        }
        assert_eq!(point_of(&coordinates_of(&START)), START);
    }

    #[test]
    fn every_point_is_a_world_and_the_right_wall_is_the_rougher() {
        let mut rng = crate::seed::Seed::new(5).rng();
        use rand::RngExt;
        // Every parameter at its low and its high edge, and a few points anywhere.
        let edges = [0.0, 1.0].map(|t| point_of(&[t; SPACE.len()]));
        let random = (0..4).map(|_| {
            let x: Vec<f64> = SPACE.iter().map(|_| rng.random_range(-0.5..1.5)).collect();
            point_of(&x)
        });
        for p in edges.into_iter().chain(random) {
            let w = world_at(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            let turned = |s: &str| s.chars().filter(|&c| c != '.').count();
            assert!(w.left_wall.tilt_deg <= w.right_wall.tilt_deg, "{p:?}");
            assert!(w.left_wall.friction <= w.right_wall.friction, "{p:?}");
            assert!(
                turned(&w.left_wall.pattern) <= turned(&w.right_wall.pattern),
                "{p:?}"
            );
            // A full slot is as wide as fits: half a mm more does not.
            if p[1] == 1.0 {
                let wider = WorldParams {
                    box_slot_offset: w.box_slot_offset + 2.0 * SLOT_STEP,
                    ..w.clone()
                };
                assert!(World::new(&wider).is_err(), "{p:?}");
            }
        }
    }

    /// A cheap stand-in for a candidate's runs: a smooth bowl in the coordinates.
    fn bowl(i: u32, g: u32, point: Vec<f64>, coordinates: Vec<f64>) -> Result<Candidate, String> {
        let objective = coordinates.iter().map(|x| (x - 0.3).powi(2)).sum();
        Ok(Candidate {
            index: i,
            generation: g,
            coordinates,
            point,
            world: WorldParams::default(),
            column_a: Vec::new(),
            overall: 0.0,
            objective,
            within_two_sd: 0,
            rank_correlation: None,
        })
    }

    #[test]
    fn a_search_is_a_pure_function_of_its_plan_and_resumes_where_it_stopped() {
        let plan = |generations| Plan {
            runs: 1,
            generations,
            seed: 9,
        };
        let mismatch = |i| format!("mismatch at {i}");
        let whole = search(&plan(6), &[], bowl, |_| Ok(()), mismatch).unwrap().0;
        assert_eq!(whole.candidates.len(), 6 * POPULATION as usize);
        assert!(whole.best().unwrap().objective < whole.candidates[0].objective);
        // Interrupted after 20 candidates (a failure while scoring the 21st), then resumed.
        let mut scored = 0;
        let mut last = None;
        let interrupted = search(
            &plan(6),
            &[],
            |i, g, p, c| {
                scored += 1;
                if i == 20 {
                    Err("killed".to_owned())
                } else {
                    bowl(i, g, p, c)
                }
            },
            |r| {
                last = Some(r.clone());
                Ok(())
            },
            mismatch,
        );
        assert_eq!(interrupted.unwrap_err(), "killed");
        let partial = last.unwrap();
        assert_eq!((partial.candidates.len(), scored), (20, 21));
        let mut rescored = 0;
        let resumed = search(
            &plan(6),
            &partial.candidates,
            |i, g, p, c| {
                rescored += 1;
                bowl(i, g, p, c)
            },
            |_| Ok(()),
            mismatch,
        )
        .unwrap()
        .0;
        assert_eq!(resumed, whole);
        assert_eq!(rescored, 6 * POPULATION - 20);
        // A shorter plan replays a longer record whole; a foreign record is refused.
        let replayed = search(&plan(2), &whole.candidates, bowl, |_| Ok(()), mismatch);
        assert_eq!(replayed.unwrap().0, whole);
        // A record from another platform, its points off in the last bits, replays; one of
        // another search does not.
        let mut nearly = whole.candidates.clone();
        nearly[3].coordinates[0] += 1e-13;
        let replayed = search(&plan(6), &nearly, bowl, |_| Ok(()), mismatch)
            .unwrap()
            .0;
        assert_eq!(replayed.candidates[3], nearly[3]);
        let mut foreign = whole.candidates.clone();
        foreign[3].coordinates[0] += 1e-6;
        let refused = search(&plan(6), &foreign, bowl, |_| Ok(()), mismatch);
        assert_eq!(refused.unwrap_err(), "mismatch at 3");
    }

    #[test]
    fn the_committed_cmaes_search_is_what_this_code_samples_and_scores() {
        let record: Calibration =
            serde_json::from_str(include_str!("../calibration/cmaes-search.json")).unwrap();
        assert_eq!(
            (record.method.as_str(), record.population),
            (METHOD, POPULATION)
        );
        for c in &record.candidates {
            assert_eq!(c.point, point_of(&c.coordinates), "candidate {}", c.index);
            assert_eq!(c.objective, objective(&c.column_a), "candidate {}", c.index);
            assert_eq!(c.generation, c.index / POPULATION);
        }
        // The worlds (a bisection each, slow in a debug build): the best, and a few.
        let best = record.best().unwrap();
        for c in record.candidates.iter().step_by(37).chain([best]) {
            assert_eq!(
                Ok(c.world.clone()),
                world_at(&c.point),
                "candidate {}",
                c.index
            );
        }
        let min = record
            .candidates
            .iter()
            .map(|c| c.objective)
            .reduce(f64::min);
        assert_eq!(Some(best.objective), min);
        // Replayed, CMA-ES samples every recorded point in turn; a candidate past the record
        // (a generation left unfinished) is scored by a stand-in.
        let (replay, _) = search(
            &record.plan,
            &record.candidates,
            |i, g, p, c| {
                let mut stand_in = bowl(i, g, p, c).unwrap();
                stand_in.objective = f64::MAX;
                Ok::<_, String>(stand_in)
            },
            |_| Ok(()),
            |i| format!("candidate {i} is not the point CMA-ES samples"),
        )
        .unwrap();
        assert_eq!(
            replay.candidates[..record.candidates.len()],
            record.candidates[..]
        );
    }

    #[test]
    fn the_last_random_search_is_kept_and_the_cmaes_searchs_best_is_the_default_world() {
        // The random search of an earlier version: its record, kept whole.
        let record: serde_json::Value =
            serde_json::from_str(include_str!("../calibration/random-search.json")).unwrap();
        assert_eq!(record["candidates"].as_array().map(Vec::len), Some(36));
        let cmaes: Calibration =
            serde_json::from_str(include_str!("../calibration/cmaes-search.json")).unwrap();
        assert_eq!(cmaes.best().unwrap().world, WorldParams::default());
    }
}
