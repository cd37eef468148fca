//! The search as ask and tell over the `cmaes` crate: the next generation's points (`ask`), and
//! a plan's search a generation at a time (`search`), each generation's new candidates scored
//! together by the caller, the candidates of a record replayed rather than scored again.
//!
//! The crate evaluates a generation's points one by one inside its step. `ask` instead replays
//! the record through a fresh CMA-ES seeded by the plan, told each whole generation's recorded
//! objectives, and steps it once more to collect the next points, told values that do not
//! matter (a generation's points are sampled before any is evaluated). So the search is a pure
//! function of its plan and the values it is told; a recorded candidate must be the point
//! CMA-ES samples (to within `SAME_POINT`, as the arithmetic may differ in the last bits on
//! another platform), or the record is another search's.

use super::method::Method;
use super::record::{Calibration, Candidate, Plan};
use super::space::{coordinates_of, point_of};
use cmaes::{CMAESOptions, DVector};

/// CMA-ES's initial step, a share of every range. \[default\] broad enough to reach across
/// half a range in two steps, as the ranges are only plausible, not known.
pub const SIGMA0: f64 = 0.25;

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
pub(super) fn search<E>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::world_at;
    use crate::khepera::WorldParams;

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
}
