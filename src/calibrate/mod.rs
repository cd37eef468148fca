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

/// The parameters the second calibration searched ([`Method::ColumnA`]) and their plausible
/// ranges. \[default: all of them\]
/// - `robot_slot`, `box_slot`: the side slots' offsets from the centre line (SPEC 6), as
///   shares of the widest offset at which every start still fits off the walls. At 1 the
///   robot's probes or the box touch the wall's jutting bricks;
/// - `start_gap`: box ahead of robot by 60 to 260 mm (touching is 57.5 mm at the largest
///   box), wider than the first search's 100 to 160, whose best sat at 158;
/// - `box_radius`: 15 to 30 mm, a box of a Khepera's size (55 mm across) or smaller;
/// - `box_grip`: the robot-box friction coefficient, 0 (SPEC's frictionless contact) to 2;
/// - `right_wall.tilt_deg`: the turn of the right wall's rough bricks, 0 to 45 degrees (three
///   of KSim's 15 degree steps);
/// - `right_wall.turned`: the share of the right wall's bricks that are turned
///   ([`rough_pattern`]), 0 to 1;
/// - `right_wall.friction`: 0 to 0.9 of a sliding push lost;
/// - `left_wall.tilt_share`, `left_wall.turned_share`, `left_wall.friction_share`: the left
///   wall's tilt, number of turned bricks and friction as shares of the right wall's.
pub const SPACE_A: [Dimension; 11] = [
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

/// Where the second calibration started: about the best world of the first search (the
/// two-stage random search over seven parameters, `calibration/random-search.json`,
/// candidate 32, objective 2.80), in these coordinates: its 24 mm slots are about 0.27 and
/// 0.26 of the widest that fit (89.75 and 93.75 mm in its world), 9 of the right wall's 18
/// bricks are turned and 4 of the left's, its left friction is 0.77 of the right's. It was
/// fitted to column A alone; it started from SPEC's guesses (slots 70 mm, gap 130, radius
/// 20, tilt 15, frictions 0.25 and 0.5, no grip). \[default\]
pub const START_A: [f64; 11] = [
    0.27, 0.26, 158.0, 26.0, 0.25, 24.0, 0.5, 0.13, 1.0, 0.44, 0.77,
];

/// The third calibration's space ([`Method::ColumnsAB`]): the second's, and `box_lift`, how
/// far a box sliding along a wall may be lifted past its juts a step, 0 to 10 mm in KSim's
/// quarter steps (10 lets it ride past a brick turned by 45 degrees; beyond that a rough
/// wall hardly holds a box). The diagnosis (docs/REPRODUCTION.md, section 2) found the
/// spread over runs of the hard positions moved by the box's size and grip, the start gap
/// and the robot's slots, and by lift only where boxes start near a wall, so the whole space
/// is kept. \[default\]
pub const SPACE_AB: [Dimension; 12] = [
    SPACE_A[0],
    SPACE_A[1],
    SPACE_A[2],
    SPACE_A[3],
    SPACE_A[4],
    SPACE_A[5],
    SPACE_A[6],
    SPACE_A[7],
    SPACE_A[8],
    SPACE_A[9],
    SPACE_A[10],
    dim("box_lift", 0.0, 10.0, 0.25),
];

/// Where the third calibration starts: the second's best world (candidate 119, today's
/// default world), its lift at the default 2 mm. \[default\]
pub const START_AB: [f64; 12] = [
    0.19, 0.28, 151.0, 25.0, 0.15, 27.5, 0.6, 0.14, 0.21, 0.26, 0.99, 2.0,
];

/// CMA-ES's initial step, a share of every range. \[default\] broad enough to reach across
/// half a range in two steps, as the ranges are only plausible, not known.
pub const SIGMA0: f64 = 0.25;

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

    fn start(self) -> &'static [f64] {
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

    /// The objective of a candidate's columns A and B over `runs` runs: see the module docs.
    pub fn objective(self, column_a: &[f64], column_b: &[f64], runs: u32) -> f64 {
        match self {
            Method::ColumnA => objective(column_a),
            Method::ColumnsAB => objective(column_a) + objective_b(column_b, runs),
        }
    }
}

/// The widest slot offsets are found to within this many mm; a slot's offset is rounded
/// down to a multiple of it. \[default\]
const SLOT_STEP: f64 = 0.25;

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

/// The arm of `experiments/table1.toml` whose columns A and B are fitted.
const STANDARD_ARM: &str = "standard";

/// How a search runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Standard runs per candidate (at least 16, to estimate column B).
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
    /// CMA-ES's point: one coordinate per dimension of the method's space, its range 0 to 1
    /// before folding.
    pub coordinates: Vec<f64>,
    /// The searched parameters, in the order of the method's space, folded and rounded.
    pub point: Vec<f64>,
    pub world: WorldParams,
    /// Column A, positions 0 to 8.
    pub column_a: Vec<f64>,
    /// Column B, positions 0 to 8 (not kept by the second calibration's records).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub column_b: Vec<f64>,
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

const METHOD_A: &str = "CMA-ES (cmaes crate, default population, seeded) over the ranges \
                        scaled to 0..1 and folded at their edges; the left wall's roughness \
                        as shares of the right's; side slots as shares of the widest that fits \
                        (see islands::calibrate)";

const METHOD_AB: &str = "columns A and B: CMA-ES (cmaes crate, default population, seeded; a \
                         generation's candidates scored together) over the ranges scaled to \
                         0..1 and folded at their edges, box_lift included; the left wall's \
                         roughness as shares of the right's; side slots as shares of the \
                         widest that fits (see islands::calibrate)";

/// Column A's term (and the whole objective of [`Method::ColumnA`]): see the module docs.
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

/// CMA-ES's coordinates as the searched parameters of `space`: folded into their ranges and
/// rounded to their steps.
pub fn point_of(space: &[Dimension], coordinates: &[f64]) -> Vec<f64> {
    space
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
fn coordinates_of(space: &[Dimension], point: &[f64]) -> Vec<f64> {
    space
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

/// The default world with the searched parameters of `space` set to `point` (in its order;
/// a parameter the space lacks keeps the default world's value), checked to be a world.
pub fn world_at(space: &[Dimension], point: &[f64]) -> Result<WorldParams, ParamError> {
    assert_eq!(space.len(), point.len(), "a point of every dimension");
    let get = |key: &str| {
        space
            .iter()
            .zip(point)
            .find(|(d, _)| d.key == key)
            .map(|(_, &v)| v)
    };
    let value = |key: &str| get(key).expect("every space has the second calibration's keys");
    let defaults = WorldParams::default();
    let mut w = WorldParams {
        start_gap: value("start_gap"),
        box_radius: value("box_radius"),
        box_grip: value("box_grip"),
        box_lift: get("box_lift").unwrap_or(defaults.box_lift),
        robot_slot_offset: 0.0,
        box_slot_offset: 0.0,
        ..defaults
    };
    let bricks = w.wall_bricks();
    let right_turned = (value("right_wall.turned") * bricks as f64).round() as usize;
    let left_turned = (value("left_wall.turned_share") * right_turned as f64).round() as usize;
    let tilt = value("right_wall.tilt_deg");
    let friction = value("right_wall.friction");
    w.right_wall.tilt_deg = tilt;
    w.right_wall.pattern = rough_pattern(right_turned, bricks);
    w.right_wall.friction = friction;
    w.left_wall.tilt_deg = value("left_wall.tilt_share") * tilt;
    w.left_wall.pattern = rough_pattern(left_turned, bricks);
    w.left_wall.friction = value("left_wall.friction_share") * friction;
    let robot_widest = widest_slot(&w, |w, v| w.robot_slot_offset = v);
    let box_widest = widest_slot(&w, |w, v| w.box_slot_offset = v);
    w.robot_slot_offset = slot_floor(value("robot_slot") * robot_widest);
    w.box_slot_offset = slot_floor(value("box_slot") * box_widest);
    World::new(&w)?;
    Ok(w)
}

/// A search's record: as far as it has gone.
impl Calibration {
    fn new(method: Method, plan: &Plan) -> Self {
        Calibration {
            method: method.name().to_owned(),
            plan: *plan,
            population: method.population(),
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

    /// The search the record is of, if this build knows it.
    pub fn method(&self) -> Option<Method> {
        Method::named(&self.method)
    }
}

/// What a candidate to score is: its index, generation, CMA-ES's coordinates and the point
/// they stand for.
#[derive(Clone, Debug, PartialEq)]
pub struct Ask {
    pub index: u32,
    pub generation: u32,
    pub coordinates: Vec<f64>,
    pub point: Vec<f64>,
}

/// The next generation's points: a fresh CMA-ES of `method` seeded by `plan`, told the
/// objectives of `record`'s whole generations (each candidate checked to be the point
/// CMA-ES samples), then stepped once more with the points collected. `Ok(Err(reasons))`
/// if CMA-ES stops on its own before then; `Err(index)` if the record's candidate `index`
/// is not the point CMA-ES samples.
fn ask(
    method: Method,
    plan: &Plan,
    record: &[Candidate],
) -> Result<Result<Vec<Vec<f64>>, String>, u32> {
    let population = method.population() as usize;
    let whole = record.len() / population;
    let mut told = 0usize;
    let mut asked: Vec<Vec<f64>> = Vec::new();
    let mut mismatch = None;
    let objective_fn = |x: &DVector<f64>| -> f64 {
        let coordinates: Vec<f64> = x.iter().copied().collect();
        if told < whole * population {
            let old = &record[told];
            told += 1;
            if mismatch.is_none() && !same_point(&old.coordinates, &coordinates) {
                mismatch = Some(old.index);
            }
            old.objective
        } else {
            asked.push(coordinates);
            // Told nothing that matters: this CMA-ES is dropped once the points are out.
            0.0
        }
    };
    let mut cma = CMAESOptions::new(coordinates_of(method.space(), method.start()), SIGMA0)
        .population_size(population)
        .seed(plan.seed)
        .build(objective_fn)
        .expect("the search's CMA-ES options are valid");
    let mut stopped = None;
    for _ in 0..=whole {
        if let Some(end) = cma.next() {
            stopped = Some(format!("{:?}", end.reasons));
            break;
        }
    }
    drop(cma);
    if let Some(index) = mismatch {
        return Err(index);
    }
    // A stop in the collecting step came after its points were sampled; one in the
    // replay ends the search.
    match stopped {
        Some(reasons) if asked.len() < population => Ok(Err(reasons)),
        _ => Ok(Ok(asked)),
    }
}

/// CMA-ES of `method` for `plan.generations` generations (or as many as `previous` holds,
/// if more), a generation's new candidates scored together by `score` (given what to score)
/// and then passed to `seen` with the record so far. The candidates of `previous` (a record
/// of this search, perhaps shorter, perhaps ending in part of a generation) are replayed,
/// not scored again; `mismatch(index)` is the error of a record whose candidate `index` is
/// not the point CMA-ES samples. Returns the record and, if CMA-ES stopped on its own
/// before the end, its reasons.
fn search<E>(
    method: Method,
    plan: &Plan,
    previous: &[Candidate],
    mut score: impl FnMut(Vec<Ask>) -> Result<Vec<Candidate>, E>,
    mut seen: impl FnMut(&Calibration) -> Result<(), E>,
    mismatch: impl Fn(u32) -> E,
) -> Result<(Calibration, Option<String>), E> {
    let population = method.population();
    let mut record = Calibration::new(method, plan);
    let generations = plan
        .generations
        .max((previous.len() as u32).div_ceil(population));
    let mut stopped = None;
    for generation in 0..generations {
        let points = match ask(method, plan, &record.candidates).map_err(&mismatch)? {
            Ok(points) => points,
            Err(reasons) => {
                stopped = Some(reasons);
                break;
            }
        };
        let first = generation * population;
        let mut fresh = Vec::new();
        let mut kept = Vec::new();
        for (k, coordinates) in points.into_iter().enumerate() {
            let index = first + k as u32;
            match previous.get(index as usize) {
                Some(old) if same_point(&old.coordinates, &coordinates) => kept.push(old.clone()),
                Some(_) => return Err(mismatch(index)),
                None => fresh.push(Ask {
                    index,
                    generation,
                    point: point_of(method.space(), &coordinates),
                    coordinates,
                }),
            }
        }
        let scored = if fresh.is_empty() {
            Vec::new()
        } else {
            score(fresh)?
        };
        let any_new = !scored.is_empty();
        for c in kept.into_iter().chain(scored) {
            record.push(c);
        }
        if any_new {
            seen(&record)?;
        }
    }
    // The generations done, fewer than planned if CMA-ES stopped.
    record.plan.generations = (record.candidates.len() as u32).div_ceil(population);
    Ok((record, stopped))
}

/// How near a recorded point must be to the one CMA-ES samples now, a share of the
/// coordinates' size. \[default\] far above the last bits, far below a step of any range.
const SAME_POINT: f64 = 1e-9;

/// Whether a recorded point is the one CMA-ES samples now: equal to within [`SAME_POINT`].
/// CMA-ES's own arithmetic (the `cmaes` crate, over `nalgebra` and the platform's `exp`, `ln`
/// and `sqrt`) may differ in the last bits on another platform; CMA-ES then goes on from its
/// own sample, told the recorded value, and the record keeps the recorded point, which is
/// what the record's runs used.
fn same_point(recorded: &[f64], sampled: &[f64]) -> bool {
    recorded.len() == sampled.len()
        && recorded
            .iter()
            .zip(sampled)
            .all(|(a, b)| (a - b).abs() <= SAME_POINT * a.abs().max(1.0))
}

/// The directory of candidate `index`'s runs.
fn candidate_dir(dir: &Path, index: u32) -> PathBuf {
    dir.join(format!("candidate-{index:03}"))
}

/// A generation's candidates scored by their standard runs, all computed together by
/// `workers` into each candidate's directory (finished runs kept).
fn score(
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

/// "1st", "2nd", "3rd", "4th".
fn ordinal(n: usize) -> String {
    let suffix = match n {
        1 => "st",
        2 => "nd",
        3 => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// The search as a Markdown table, best first, and its best candidate against the aims.
pub fn markdown(c: &Calibration) -> String {
    let method = c.method().unwrap_or(Method::CURRENT);
    let space = method.space();
    let objective = match method {
        Method::ColumnA => {
            format!("mean over positions of ((A - paper A) / max(paper B, {SD_FLOOR}))^2")
        }
        Method::ColumnsAB => format!(
            "mean over positions of ((A - paper A) / max(paper B, {SD_FLOOR}))^2, plus the mean \
             over positions of ((ln max(B, {B_FLOOR}) - ln paper B) / s)^2 with s^2 = \
             1/(2 ({PAPER_RUNS} - 1)) + 1/(2 ({} - 1)), the sampling variance of the log of \
             an sd of the paper's {PAPER_RUNS} runs and of ours",
            c.plan.runs
        ),
    };
    let mut s = format!(
        "# Calibration\n\n{}; {} runs per candidate, {} generations of {}, seed {}. \
         Objective: {objective}.\n\n",
        c.method, c.plan.runs, c.plan.generations, c.population, c.plan.seed
    );
    s.push_str("| candidate | generation | ");
    for d in space {
        s.push_str(&format!("{} | ", d.key));
    }
    s.push_str(
        "objective | overall | within 2 sd | rank corr. | A4 - max(A0, A8) | 5's place | aims met \
         | column A, positions 0-8 | column B, positions 0-8 |\n|",
    );
    s.push_str(&"---|".repeat(space.len() + 11));
    s.push('\n');
    let mut order: Vec<&Candidate> = c.candidates.iter().collect();
    order.sort_by(|a, b| a.objective.total_cmp(&b.objective));
    let list = |v: &[f64]| {
        let v: Vec<String> = v.iter().map(|v| format!("{v:.0}")).collect();
        if v.is_empty() {
            "–".to_owned()
        } else {
            v.join(", ")
        }
    };
    for k in order {
        s.push_str(&format!("| {} | {} | ", k.index, k.generation));
        for v in &k.point {
            s.push_str(&format!("{v:.2} | "));
        }
        let aims = Aims::of(k);
        s.push_str(&format!(
            "{:.2} | {:.1} | {} | {} | {:.0} | {} | {} | {} | {} |\n",
            k.objective,
            k.overall,
            k.within_two_sd,
            k.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            aims.centre_margin,
            aims.five_place,
            aims.met().iter().filter(|&&m| m).count(),
            list(&k.column_a),
            list(&k.column_b),
        ));
    }
    if let Some(best) = c.best() {
        let aims = Aims::of(best);
        let [
            within,
            overall,
            rank,
            centre,
            five,
            b_within,
            b_hard,
            b_shape,
        ] = aims.met().map(|m| if m { "met" } else { "missed" });
        s.push_str(&format!(
            "\n## The best candidate ({}) against the aims\n\n\
             - at least {AIM_WITHIN_TWO_SD} of 9 positions within two of the paper's sds: {} ({within});\n\
             - the overall mean within {AIM_OVERALL_GAP} of 313.5: {:+.1} ({overall});\n\
             - rank correlation at least {AIM_RANK_CORRELATION}: {} ({rank});\n\
             - A4 above both A0 and A8 by at least {AIM_CENTRE_MARGIN}: by {:.1} ({centre});\n\
             - position 5 among the {AIM_FIVE_AMONG} hardest: it is the {} hardest ({five}).\n",
            best.index,
            aims.within_two_sd,
            aims.overall_gap,
            aims.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            aims.centre_margin,
            ordinal(aims.five_place),
        ));
        if let Some((within_b, hard, shape)) = aims.b {
            s.push_str(&format!(
                "- at least {AIM_B_WITHIN} of 9 positions' B within a factor of {AIM_B_FACTOR} of the paper's: {within_b} ({b_within});\n\
                 - B on positions 3, 5 and 6 each at least {AIM_B_HARD}: the least is {hard:.1} ({b_hard});\n\
                 - the mean of B3, B5 and B6 at least {AIM_B_SHAPE} times that of B0, B4 and B8: {shape:.2} times ({b_shape}).\n"
            ));
        }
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
        let p = point_of(
            &SPACE_AB,
            &[
                -3.7, 9.1, 0.5, 1.0, 0.0, 0.33, 1.5, -0.5, 2.0, 0.999, 0.001, 7.3,
            ],
        );
        for (d, v) in SPACE_AB.iter().zip(&p) {
            assert!((d.low..=d.high).contains(v), "{} = {v}", d.key);
        }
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

    #[test]
    fn the_third_search_starts_at_the_default_world() {
        assert_eq!(world_at(&SPACE_AB, &START_AB), Ok(WorldParams::default()));
    }

    #[test]
    fn every_point_is_a_world_and_the_right_wall_is_the_rougher() {
        let mut rng = crate::seed::Seed::new(5).rng();
        use rand::RngExt;
        // Every parameter at its low and its high edge, and a few points anywhere.
        let edges = [0.0, 1.0].map(|t| point_of(&SPACE_AB, &[t; SPACE_AB.len()]));
        let random = (0..4).map(|_| {
            let x: Vec<f64> = SPACE_AB
                .iter()
                .map(|_| rng.random_range(-0.5..1.5))
                .collect();
            point_of(&SPACE_AB, &x)
        });
        for p in edges.into_iter().chain(random) {
            let w = world_at(&SPACE_AB, &p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            let turned = |s: &str| s.chars().filter(|&c| c != '.').count();
            assert!(w.left_wall.tilt_deg <= w.right_wall.tilt_deg, "{p:?}");
            assert!(w.left_wall.friction <= w.right_wall.friction, "{p:?}");
            assert!(
                turned(&w.left_wall.pattern) <= turned(&w.right_wall.pattern),
                "{p:?}"
            );
            assert_eq!(w.box_lift, p[11]);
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
    fn bowl(a: Ask) -> Candidate {
        let objective = a.coordinates.iter().map(|x| (x - 0.3).powi(2)).sum();
        Candidate {
            index: a.index,
            generation: a.generation,
            coordinates: a.coordinates,
            point: a.point,
            world: WorldParams::default(),
            column_a: Vec::new(),
            column_b: Vec::new(),
            overall: 0.0,
            objective,
            within_two_sd: 0,
            rank_correlation: None,
        }
    }

    fn bowls(asks: Vec<Ask>) -> Result<Vec<Candidate>, String> {
        Ok(asks.into_iter().map(bowl).collect())
    }

    #[test]
    fn a_search_is_a_pure_function_of_its_plan_and_resumes_where_it_stopped() {
        let m = Method::ColumnsAB;
        let pop = m.population();
        let plan = |generations| Plan {
            runs: 16,
            generations,
            seed: 9,
        };
        let mismatch = |i| format!("mismatch at {i}");
        let mut sizes = Vec::new();
        let whole = search(
            m,
            &plan(6),
            &[],
            |asks| {
                sizes.push(asks.len());
                bowls(asks)
            },
            |_| Ok(()),
            mismatch,
        )
        .unwrap()
        .0;
        // A generation is scored at once, whole.
        assert_eq!(sizes, vec![pop as usize; 6]);
        assert_eq!(whole.candidates.len(), 6 * pop as usize);
        assert!(whole.best().unwrap().objective < whole.candidates[0].objective);
        for (k, c) in whole.candidates.iter().enumerate() {
            assert_eq!((c.index, c.generation), (k as u32, k as u32 / pop));
        }
        // Interrupted in its third generation (a failure while scoring it), then resumed.
        let mut last = None;
        let interrupted = search(
            m,
            &plan(6),
            &[],
            |asks| {
                if asks[0].generation == 2 {
                    Err("killed".to_owned())
                } else {
                    bowls(asks)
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
        assert_eq!(partial.candidates.len(), 2 * pop as usize);
        let mut rescored = 0;
        let resumed = search(
            m,
            &plan(6),
            &partial.candidates,
            |asks| {
                rescored += asks.len() as u32;
                bowls(asks)
            },
            |_| Ok(()),
            mismatch,
        )
        .unwrap()
        .0;
        assert_eq!(resumed, whole);
        assert_eq!(rescored, 4 * pop);
        // A record that ends inside a generation (another program's, or an older build's)
        // keeps the candidates it has and scores only the rest of it.
        let cut = 2 * pop as usize + 3;
        let mut scored = Vec::new();
        let resumed = search(
            m,
            &plan(6),
            &whole.candidates[..cut],
            |asks| {
                scored.push(asks.len());
                bowls(asks)
            },
            |_| Ok(()),
            mismatch,
        )
        .unwrap()
        .0;
        assert_eq!(resumed, whole);
        assert_eq!(
            scored,
            [pop as usize - 3, pop as usize, pop as usize, pop as usize]
        );
        // A shorter plan replays a longer record whole; a foreign record is refused.
        let replayed = search(m, &plan(2), &whole.candidates, bowls, |_| Ok(()), mismatch);
        assert_eq!(replayed.unwrap().0, whole);
        // A record from another platform, its points off in the last bits, replays; one of
        // another search does not.
        let mut nearly = whole.candidates.clone();
        nearly[3].coordinates[0] += 1e-13;
        let replayed = search(m, &plan(6), &nearly, bowls, |_| Ok(()), mismatch)
            .unwrap()
            .0;
        assert_eq!(replayed.candidates[3], nearly[3]);
        let mut foreign = whole.candidates.clone();
        foreign[3].coordinates[0] += 1e-6;
        let refused = search(m, &plan(6), &foreign, bowls, |_| Ok(()), mismatch);
        assert_eq!(refused.unwrap_err(), "mismatch at 3");
        // Told other values, CMA-ES samples other points from the second generation on.
        let other = search(
            m,
            &plan(2),
            &[],
            |asks| {
                Ok(asks
                    .into_iter()
                    .map(|a| Candidate {
                        objective: -a.coordinates[0],
                        ..bowl(a)
                    })
                    .collect())
            },
            |_| Ok(()),
            mismatch,
        )
        .unwrap()
        .0;
        assert_eq!(
            other.candidates[0].coordinates,
            whole.candidates[0].coordinates
        );
        assert_ne!(
            other.candidates[pop as usize].coordinates,
            whole.candidates[pop as usize].coordinates
        );
    }

    /// A committed record is what this code samples and scores: every point, objective and
    /// generation; the worlds of the best and a few others (a bisection each, slow in a
    /// debug build); and, replayed a generation at a time, CMA-ES samples every recorded
    /// point in turn (a candidate past the record is scored by a stand-in).
    fn replays(record: &Calibration, m: Method) {
        assert_eq!(record.method(), Some(m));
        assert_eq!(record.population, m.population());
        for c in &record.candidates {
            assert_eq!(
                c.point,
                point_of(m.space(), &c.coordinates),
                "candidate {}",
                c.index
            );
            let objective = m.objective(&c.column_a, &c.column_b, record.plan.runs);
            assert_eq!(c.objective, objective, "candidate {}", c.index);
            assert_eq!(c.generation, c.index / m.population());
        }
        let best = record.best().unwrap();
        for c in record.candidates.iter().step_by(37).chain([best]) {
            assert_eq!(
                Ok(c.world.clone()),
                world_at(m.space(), &c.point),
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
        let (replay, _) = search(
            m,
            &record.plan,
            &record.candidates,
            |asks| {
                Ok::<_, String>(
                    asks.into_iter()
                        .map(|a| Candidate {
                            objective: f64::MAX,
                            ..bowl(a)
                        })
                        .collect(),
                )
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
    fn the_committed_cmaes_search_is_what_this_code_samples_and_scores() {
        let record: Calibration =
            serde_json::from_str(include_str!("../../calibration/cmaes-search.json")).unwrap();
        replays(&record, Method::ColumnA);
    }

    #[test]
    fn the_committed_search_of_columns_a_and_b_is_what_this_code_samples_and_scores() {
        let record: Calibration =
            serde_json::from_str(include_str!("../../calibration/ab-search.json")).unwrap();
        replays(&record, Method::ColumnsAB);
        assert_eq!((record.plan.runs, record.plan.seed), (16, 3));
        assert!(record.candidates.iter().all(|c| c.column_b.len() == 9));
    }

    #[test]
    fn the_last_random_search_is_kept_and_the_cmaes_searchs_best_is_the_default_world() {
        // The random search of an earlier version: its record, kept whole.
        let record: serde_json::Value =
            serde_json::from_str(include_str!("../../calibration/random-search.json")).unwrap();
        assert_eq!(record["candidates"].as_array().map(Vec::len), Some(36));
        let cmaes: Calibration =
            serde_json::from_str(include_str!("../../calibration/cmaes-search.json")).unwrap();
        assert_eq!(cmaes.best().unwrap().world, WorldParams::default());
    }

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
