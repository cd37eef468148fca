//! Calibration of the world's unpublished parameters against the paper's column A, and only
//! against it (SPEC 12): columns C to F, the island-of-origin findings and the seeded runs stay
//! validation.
//!
//! # Method
//!
//! A candidate is a world: the default one with seven [default] parameters set (see
//! [`SPACE`] for them and their plausible ranges). Its score is the standard protocol's
//! column A over `runs` runs (the final best's per-position fitness over 100 fresh trials,
//! as in Table 1), every candidate with the same run seeds, so that candidates differ by
//! their worlds and not by their luck. The objective is the mean over the nine positions of
//! the squared distance from the paper's column A in units of the paper's column B (at least
//! [`SD_FLOOR`]); lower is better.
//!
//! The search has two stages, each a seeded, fixed sequence: `explore` candidates drawn
//! uniformly from the ranges (the first is the default world itself), then `refine`
//! candidates, each drawn uniformly within a quarter of every range around the best
//! candidate so far. The whole search is a pure function of its plan; every candidate's runs
//! go to a directory of their own, so an interrupted search resumes where it stopped.

use crate::experiment::{
    self, Experiment, ExperimentError, ExperimentProgress, Workers, read_results,
};
use crate::files::write_atomic;
use crate::khepera::WorldParams;
use crate::report::table::{PAPER_POSITIONS, Table1};
use crate::seed::Seed;
use crate::stats::spearman;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One parameter of the search, its key in a world file, its plausible range, and the step
/// its values are rounded to (so that a chosen world reads as it was tried).
#[derive(Clone, Copy, Debug)]
pub struct Dimension {
    pub key: &'static str,
    pub low: f64,
    pub high: f64,
    pub step: f64,
    /// Sets the parameter in a world.
    pub set: fn(&mut WorldParams, f64),
}

/// The parameters searched and their plausible ranges. [default: all of them]
/// - `slot_offset`: the left and right slots of robot and box alike (SPEC 6), from 20 to
///   70 mm off the centre line (at 70 the robot's body is 22.5 mm from the wall face).
///   Robot and box share their slots because the paper says that from 0, 4 and 8 "the path
///   the robot has to travel ... to the box is shortest" and "being able to run forward is
///   about the only requirement": the robot starts straight behind its box there;
/// - `start_gap`: box ahead of robot by 100 to 160 mm (touching is 47.5 mm at radius 20);
/// - `box_radius`: 15 to 30 mm, a box of a Khepera's size (55 mm across) or smaller;
/// - `left_wall.friction`, `right_wall.friction`: 0 to 0.9 of a sliding push lost;
/// - `tilt_deg`: the turn of both walls' rough bricks, 0 to 30 degrees (two of KSim's
///   15 degree steps); the layouts of turned bricks stay as committed;
/// - `box_grip`: the robot-box friction coefficient, 0 (SPEC's frictionless contact) to 2
///   (a grip that holds the box wherever the robot meets it at less than 63 degrees off its
///   line of motion).
pub const SPACE: [Dimension; 7] = [
    Dimension {
        key: "slot_offset",
        low: 20.0,
        high: 70.0,
        step: 1.0,
        set: |w, v| {
            w.robot_slot_offset = v;
            w.box_slot_offset = v;
        },
    },
    Dimension {
        key: "start_gap",
        low: 100.0,
        high: 160.0,
        step: 1.0,
        set: |w, v| w.start_gap = v,
    },
    Dimension {
        key: "box_radius",
        low: 15.0,
        high: 30.0,
        step: 0.5,
        set: |w, v| w.box_radius = v,
    },
    Dimension {
        key: "left_wall.friction",
        low: 0.0,
        high: 0.9,
        step: 0.01,
        set: |w, v| w.left_wall.friction = v,
    },
    Dimension {
        key: "right_wall.friction",
        low: 0.0,
        high: 0.9,
        step: 0.01,
        set: |w, v| w.right_wall.friction = v,
    },
    Dimension {
        key: "tilt_deg",
        low: 0.0,
        high: 30.0,
        step: 0.5,
        set: |w, v| {
            w.left_wall.tilt_deg = v;
            w.right_wall.tilt_deg = v;
        },
    },
    Dimension {
        key: "box_grip",
        low: 0.0,
        high: 2.0,
        step: 0.05,
        set: |w, v| w.box_grip = v,
    },
];

/// The objective's unit for a position: the paper's sd, but at least this, so that a
/// position the paper's eight runs happened to agree on does not dominate. [default]
pub const SD_FLOOR: f64 = 5.0;

/// The arm of `experiments/table1.toml` whose column A is fitted.
const STANDARD_ARM: &str = "standard";

/// How a search runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Standard runs per candidate (the issue asks for at least 16).
    pub runs: u32,
    /// Candidates drawn from the whole ranges, SPEC's guesses first.
    pub explore: u32,
    /// Candidates drawn around the best so far.
    pub refine: u32,
    /// The search's seed (candidates) and the runs' experiment seed.
    pub seed: u64,
}

/// One candidate and how it scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub index: u32,
    /// `explore` or `refine`.
    pub stage: String,
    /// The searched parameters, in the order of [`SPACE`].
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
pub struct Calibration {
    pub method: String,
    pub plan: Plan,
    pub candidates: Vec<Candidate>,
    /// The index of the best candidate.
    pub best: u32,
}

/// The objective of a column A: see the module docs.
pub fn objective(column_a: &[f64]) -> f64 {
    column_a
        .iter()
        .zip(&PAPER_POSITIONS)
        .map(|(a, paper)| ((a - paper[0]) / paper[1].max(SD_FLOOR)).powi(2))
        .sum::<f64>()
        / PAPER_POSITIONS.len() as f64
}

/// The default world with the searched parameters set to `point`.
pub fn world_at(point: &[f64]) -> WorldParams {
    let mut w = WorldParams::default();
    for (d, &v) in SPACE.iter().zip(point) {
        (d.set)(&mut w, v);
    }
    w
}

/// SPEC's reasoned guesses for the searched parameters, where the search starts (so that it
/// does not depend on the default world, which it may have chosen). [default: SPEC 2, 5, 6]
pub const SPEC_GUESSES: [f64; SPACE.len()] = [70.0, 130.0, 20.0, 0.25, 0.5, 15.0, 0.0];

fn default_point() -> Vec<f64> {
    SPEC_GUESSES.to_vec()
}

/// The `index`-th candidate point of a stage, given the best point so far.
fn point(plan: &Plan, stage: u64, index: u64, best: &[f64]) -> Vec<f64> {
    if stage == 0 && index == 0 {
        return default_point();
    }
    let mut rng = Seed::new(plan.seed).child(stage).child(index).rng();
    SPACE
        .iter()
        .zip(best)
        .map(|(d, &centre)| {
            let span = d.high - d.low;
            let (lo, hi) = if stage == 0 {
                (d.low, d.high)
            } else {
                (
                    (centre - span / 8.0).max(d.low),
                    (centre + span / 8.0).min(d.high),
                )
            };
            let v: f64 = rng.random_range(lo..=hi);
            // Divided by the inverse step, so that 0.01 steps print as two decimals.
            ((v / d.step).round() / d.step.recip()).clamp(d.low, d.high)
        })
        .collect()
}

impl Calibration {
    /// The next candidate's stage and point, given the candidates so far; `None` once the
    /// plan is done. Explore candidates come first, then refine ones around the best so far.
    fn next(&self) -> Option<(&'static str, Vec<f64>)> {
        let done = self.candidates.len() as u32;
        let (stage, name, k) = if done < self.plan.explore {
            (0, "explore", done)
        } else if done < self.plan.explore + self.plan.refine {
            (1, "refine", done - self.plan.explore)
        } else {
            return None;
        };
        let best = self
            .candidates
            .get(self.best as usize)
            .map_or_else(default_point, |c| c.point.clone());
        Some((name, point(&self.plan, stage, u64::from(k), &best)))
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
}

/// The directory of candidate `index`'s runs.
pub fn candidate_dir(dir: &Path, index: u32) -> PathBuf {
    dir.join(format!("candidate-{index:03}"))
}

/// Run the search into `dir`: each candidate's runs in its own directory (finished runs are
/// kept), `calibration.json` rewritten after every candidate, `best-world.toml` at the end.
/// The candidates' runs are computed by `workers` (this process's threads, or MPI ranks).
pub fn calibrate(
    plan: &Plan,
    dir: &Path,
    progress: &(dyn Fn(u32, &ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<Calibration, ExperimentError> {
    let method = "two-stage random search: uniform over the ranges, then within a quarter of \
                  each range around the best so far (see islands::calibrate)"
        .to_owned();
    let base = Experiment::table1()
        .only_arm(STANDARD_ARM)
        .expect("table1.toml has a standard arm")
        .with_seed(plan.seed)
        .with_runs(plan.runs)?;
    let mut calibration = Calibration {
        method,
        plan: *plan,
        candidates: Vec::new(),
        best: 0,
    };
    while let Some((stage, point)) = calibration.next() {
        let index = calibration.candidates.len() as u32;
        let world = world_at(&point);
        let experiment = base.clone().with_world(world.clone())?;
        let cdir = candidate_dir(dir, index);
        std::fs::create_dir_all(&cdir).map_err(|source| {
            ExperimentError::File(crate::files::FileError::Io {
                path: cdir.clone(),
                source,
            })
        })?;
        experiment::run_on(&experiment, &cdir, &|p| progress(index, p), workers)?;
        let results = read_results(&cdir)?;
        let table = Table1::build(&results);
        let column_a: Vec<f64> = table.rows[..PAPER_POSITIONS.len()]
            .iter()
            .map(|r| r.ours[0].unwrap_or(f64::NAN))
            .collect();
        let overall = table.rows[PAPER_POSITIONS.len()].ours[0].unwrap_or(f64::NAN);
        let paper_a: Vec<f64> = PAPER_POSITIONS.iter().map(|p| p[0]).collect();
        calibration.push(Candidate {
            index,
            stage: stage.to_owned(),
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
        });
        let json =
            serde_json::to_string_pretty(&calibration).expect("a calibration always serialises");
        write_atomic(&dir.join("calibration.json"), json.as_bytes())?;
    }
    if let Some(best) = calibration.candidates.get(calibration.best as usize) {
        write_atomic(
            &dir.join("best-world.toml"),
            best.world.to_toml().as_bytes(),
        )?;
    }
    Ok(calibration)
}

/// The search as a Markdown table, best first.
pub fn markdown(c: &Calibration) -> String {
    let mut s = format!(
        "# Calibration\n\n{}; {} runs per candidate, seed {}. Objective: mean over positions \
         of ((A - paper A) / max(paper B, {SD_FLOOR}))^2.\n\n",
        c.method, c.plan.runs, c.plan.seed
    );
    s.push_str("| candidate | stage | ");
    for d in &SPACE {
        s.push_str(&format!("{} | ", d.key));
    }
    s.push_str("objective | overall | within 2 sd | rank corr. | column A, positions 0-8 |\n|");
    s.push_str(&"---|".repeat(SPACE.len() + 7));
    s.push('\n');
    let mut order: Vec<&Candidate> = c.candidates.iter().collect();
    order.sort_by(|a, b| a.objective.total_cmp(&b.objective));
    for k in order {
        s.push_str(&format!("| {} | {} | ", k.index, k.stage));
        for v in &k.point {
            s.push_str(&format!("{v:.2} | "));
        }
        let a: Vec<String> = k.column_a.iter().map(|v| format!("{v:.0}")).collect();
        s.push_str(&format!(
            "{:.2} | {:.1} | {} | {} | {} |\n",
            k.objective,
            k.overall,
            k.within_two_sd,
            k.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            a.join(", ")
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
    fn candidates_start_at_the_default_and_stay_in_range() {
        let plan = Plan {
            runs: 1,
            explore: 5,
            refine: 5,
            seed: 3,
        };
        let first = world_at(&point(&plan, 0, 0, &[]));
        assert_eq!(
            (first.robot_slot_offset, first.box_slot_offset),
            (70.0, 70.0)
        );
        assert_eq!((first.start_gap, first.box_radius), (130.0, 20.0));
        assert_eq!(first.box_grip, 0.0);
        assert_eq!(
            (first.left_wall.friction, first.right_wall.friction),
            (0.25, 0.5)
        );
        assert_eq!(first.left_wall.tilt_deg, 15.0);
        let best = point(&plan, 0, 1, &[]);
        for k in 1..12 {
            for stage in 0..2 {
                let p = point(&plan, stage, k, &best);
                for (d, (&v, &b)) in SPACE.iter().zip(p.iter().zip(&best)) {
                    assert!((d.low..=d.high).contains(&v), "{} = {v}", d.key);
                    if stage == 1 {
                        assert!((v - b).abs() <= (d.high - d.low) / 8.0 + 1e-9);
                    }
                }
                assert!(crate::khepera::World::new(&world_at(&p)).is_ok(), "{p:?}");
            }
        }
        assert_eq!(point(&plan, 1, 7, &best), point(&plan, 1, 7, &best));
    }

    #[test]
    fn the_committed_record_is_this_search_and_its_best_is_the_default_world() {
        let record: Calibration =
            serde_json::from_str(include_str!("../calibration/calibration.json")).unwrap();
        // Replay the search: every candidate is the one this code draws next.
        let mut replay = Calibration {
            candidates: Vec::new(),
            best: 0,
            ..record.clone()
        };
        for (k, c) in record.candidates.iter().enumerate() {
            let (stage, point) = replay.next().expect("no more candidates than the plan's");
            assert_eq!(
                (stage, &point),
                (c.stage.as_str(), &c.point),
                "candidate {k}"
            );
            assert_eq!(c.index as usize, k);
            assert_eq!(c.world, world_at(&c.point), "candidate {k}");
            assert_eq!(c.objective, objective(&c.column_a), "candidate {k}");
            replay.push(c.clone());
        }
        assert_eq!(replay.next(), None, "a finished search");
        assert_eq!(replay.best, record.best);
        let best = &record.candidates[record.best as usize];
        assert_eq!(best.world, WorldParams::default());
    }

    #[test]
    fn every_corner_of_the_space_is_a_world() {
        for corner in 0..1u32 << SPACE.len() {
            let p: Vec<f64> = SPACE
                .iter()
                .enumerate()
                .map(|(i, d)| if corner >> i & 1 == 1 { d.high } else { d.low })
                .collect();
            let w = world_at(&p);
            assert!(crate::khepera::World::new(&w).is_ok(), "{p:?}");
        }
    }
}
