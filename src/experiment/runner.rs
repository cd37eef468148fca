//! Every run of an experiment, in parallel, into a results directory; and reading them back.

use super::config::{BOX_PUSHING, SYNTHETIC, builtin_instances};
use super::record::{self, Companions, RunId, RunRecord, digest};
use super::{Arm, Experiment, ExperimentError};
use crate::evolve::Task;
use crate::evolve::synthetic::Synthetic;
use crate::files::{
    DirLock, FileError, is_bookkeeping, lock_dir, read_text, sweep_temporaries, write_atomic,
};
use crate::param::ParamError;
use crate::protocol;
use crate::protocol::{Plan, Protocol};
use crate::task::BoxPushing;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The copy of the experiment in a results directory.
pub const EXPERIMENT_COPY: &str = "experiment.toml";

/// The runner's progress: what it has done of what it set out to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExperimentProgress {
    /// Runs finished, of the runs this call runs.
    pub runs_done: u64,
    pub runs_to_run: u64,
    /// Runs found finished in the directory, not run again.
    pub runs_reused: u64,
    /// Births so far, of the most the runs can make (a run that stops early at its target
    /// counts its whole budget as done).
    pub births: u64,
    pub max_births: u64,
    /// Episodes so far.
    pub episodes: u64,
}

/// What a call of [`run`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExperimentSummary {
    pub runs_run: u64,
    pub runs_reused: u64,
    /// Episodes of the runs run, their final evaluations included.
    pub episodes: u64,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + '_ {
    move |source| FileError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The record of run `run` of arm `arm`, and beside it `run-000.history.csv` and
/// `run-000.controller.json`.
pub fn record_path(dir: &Path, arm: &str, run: u32) -> PathBuf {
    dir.join(arm).join(format!("run-{run:03}.json"))
}

fn sibling(record: &Path, suffix: &str) -> PathBuf {
    record.with_extension(suffix)
}

/// The fitness history of run `run` of arm `arm` (CSV).
pub fn history_path(dir: &Path, arm: &str, run: u32) -> PathBuf {
    sibling(&record_path(dir, arm, run), "history.csv")
}

/// The best controller of run `run` of arm `arm`.
pub fn controller_path(dir: &Path, arm: &str, run: u32) -> PathBuf {
    sibling(&record_path(dir, arm, run), "controller.json")
}

fn run_id<'a>(experiment: &Experiment, arm: &'a str, run: u32) -> RunId<'a> {
    RunId {
        arm,
        run,
        experiment_seed: experiment.seed(),
        seed: experiment.run_seed(arm, run).value(),
    }
}

/// What a results directory holds of one run.
enum Found {
    /// No record: the run is still to run.
    Missing,
    /// A record whose companion file (named) is missing or not the one it describes.
    Damaged(PathBuf),
    Done(Box<RunRecord>),
}

/// What `dir` holds of run `run` of arm `arm` (which runs `protocol` on a task of
/// `instances` instances); a corrupt record is an error naming it.
fn find(
    dir: &Path,
    (arm, run): (&str, u32),
    id: RunId,
    protocol: &Protocol,
    instances: usize,
) -> Result<Found, ExperimentError> {
    let path = record_path(dir, arm, run);
    if !path.exists() {
        return Ok(Found::Missing);
    }
    let text = read_text(&path)?;
    let record = RunRecord::parse(&text, id, protocol, instances).map_err(|message| {
        ExperimentError::CorruptRecord {
            path: path.display().to_string(),
            message,
        }
    })?;
    for (companion, want) in [
        (history_path(dir, arm, run), &record.files.history),
        (controller_path(dir, arm, run), &record.files.controller),
    ] {
        if fs::read(&companion).map(|b| digest(&b)).ok().as_ref() != Some(want) {
            return Ok(Found::Damaged(companion));
        }
    }
    Ok(Found::Done(Box::new(record)))
}

/// The first line where two experiments' copies differ.
fn first_difference(theirs: &str, ours: &str) -> String {
    let (mut a, mut b) = (theirs.lines(), ours.lines());
    for line in 1.. {
        match (a.next(), b.next()) {
            (Some(x), Some(y)) if x == y => continue,
            (x, y) => {
                return format!(
                    "line {line}: `{}` there, `{}` here",
                    x.unwrap_or("end of file"),
                    y.unwrap_or("end of file")
                );
            }
        }
    }
    unreachable!("the copies differ")
}

/// Whether `dir` holds something that is not a results directory: it exists, holds no
/// experiment copy, and holds more than this crate's bookkeeping files.
fn foreign(dir: &Path) -> Result<bool, ExperimentError> {
    if !dir.exists() || dir.join(EXPERIMENT_COPY).exists() {
        return Ok(false);
    }
    for entry in fs::read_dir(dir).map_err(io(dir))? {
        if !is_bookkeeping(&entry.map_err(io(dir))?.file_name()) {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Whether `dir` holds a copy of `experiment` with as many runs of every arm (true), or must
/// take a new copy (false): it is new or empty, or holds the same experiment with fewer runs
/// of some arm. A different experiment, or fewer runs than the directory holds, is refused;
/// [`run`] has refused a directory of other files ([`foreign`]) before it took the lock.
fn check_dir(experiment: &Experiment, dir: &Path) -> Result<bool, ExperimentError> {
    let copy = dir.join(EXPERIMENT_COPY);
    if !copy.exists() {
        return Ok(false);
    }
    let theirs = Experiment::load(&copy)?;
    if !theirs.same_but_runs(experiment) {
        return Err(ExperimentError::DifferentExperiment {
            path: copy.display().to_string(),
            difference: first_difference(&theirs.to_toml(), &experiment.to_toml()),
        });
    }
    for (name, arm) in theirs.arms() {
        let ours = experiment.arm(name).map_or(0, |a| a.runs);
        if ours < arm.runs {
            return Err(ExperimentError::FewerRuns {
                path: copy.display().to_string(),
                arm: name.to_owned(),
                theirs: arm.runs,
            });
        }
    }
    Ok(theirs.same_as(experiment))
}

/// Runs every run of `experiment` that `dir` does not hold yet, in parallel on the current
/// rayon pool, and writes each one's files as soon as it ends.
///
/// Before anything runs, it refuses a directory holding a different experiment (or other
/// files), fewer runs than the directory holds, and a corrupt record, by name; nothing
/// already there is changed. It holds the directory's lock ([`lock_dir`]) throughout, so a
/// second process is refused, and it removes the temporary files a killed run left. A run
/// whose history or controller is missing or damaged (its digest is not its record's) is run
/// again, which re-creates the same files. More runs of an arm than the directory holds
/// extend it, leaving the runs there untouched. `progress` is called from the worker
/// threads after every birth of every run.
pub fn run(
    experiment: &Experiment,
    dir: &Path,
    progress: &(dyn Fn(&ExperimentProgress) + Sync),
) -> Result<ExperimentSummary, ExperimentError> {
    run_on(experiment, dir, progress, &Local)
}

/// [`run`], with the runs computed by `workers`; this process alone reads and writes the
/// directory. `progress` sees births as `workers` stream them, and each run's whole budget
/// when it ends. The experiment's task must be a built-in one ([`builtin_task`]).
pub fn run_on(
    experiment: &Experiment,
    dir: &Path,
    progress: &(dyn Fn(&ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<ExperimentSummary, ExperimentError> {
    let summaries = run_builtins_on(&[(experiment, dir)], progress, workers)?;
    Ok(summaries[0])
}

/// [`run_on`] of several experiments, each into its own directory, their runs one pool
/// ([`run_many_on`]); their tasks must be built-in ones ([`builtin_task`]).
pub fn run_builtins_on(
    experiments: &[(&Experiment, &Path)],
    progress: &(dyn Fn(&ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<Vec<ExperimentSummary>, ExperimentError> {
    let tasks = experiments
        .iter()
        .map(|&(e, _)| builtin_task(e))
        .collect::<Result<Vec<_>, _>>()?;
    let jobs: Vec<(&Experiment, &dyn Task, &Path)> = experiments
        .iter()
        .zip(&tasks)
        .map(|(&(e, dir), task)| (e, &**task as &dyn Task, dir))
        .collect();
    run_many_on(&jobs, progress, workers)
}

/// [`run`] of an experiment on a task of one's own (the experiment file names it, with its
/// number of instances): the same directory, records, resumption and report as a built-in
/// task's, on this process's threads. An experiment of a built-in task is refused: its
/// directory and report would name a task that did not run.
pub fn run_task(
    experiment: &Experiment,
    task: &dyn Task,
    dir: &Path,
    progress: &(dyn Fn(&ExperimentProgress) + Sync),
) -> Result<ExperimentSummary, ExperimentError> {
    if builtin_instances(experiment.task()).is_some() {
        return Err(ExperimentError::Invalid {
            file: experiment.origin().to_owned(),
            error: ParamError::new(
                "task",
                format!("{:?}", experiment.task()),
                "is a built-in task: run it with experiment::run",
            ),
        });
    }
    run_task_on(experiment, task, dir, progress, &Local)
}

/// The experiment's task, if it is a built-in one: the box-pushing task in the experiment's
/// world, or the synthetic task.
pub fn builtin_task(
    experiment: &Experiment,
) -> Result<Box<dyn Task + Send + Sync>, ExperimentError> {
    require_builtin(experiment)?;
    Ok(match experiment.task() {
        BOX_PUSHING => Box::new(BoxPushing::new(experiment.world().clone())),
        SYNTHETIC => Box::new(Synthetic),
        name => unreachable!("{name}: require_builtin admits the built-in tasks only"),
    })
}

/// An error unless the experiment's task is a built-in one, without building it.
pub(crate) fn require_builtin(experiment: &Experiment) -> Result<(), ExperimentError> {
    match builtin_instances(experiment.task()) {
        Some(_) => Ok(()),
        None => Err(ExperimentError::Invalid {
            file: experiment.origin().to_owned(),
            error: ParamError::new(
                "task",
                format!("{:?}", experiment.task()),
                "is a task of your own: run it from your program, with experiment::run_task",
            ),
        }),
    }
}

/// [`run_task`] with the runs computed by `workers`.
pub fn run_task_on(
    experiment: &Experiment,
    task: &dyn Task,
    dir: &Path,
    progress: &(dyn Fn(&ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<ExperimentSummary, ExperimentError> {
    let summaries = run_many_on(&[(experiment, task, dir)], progress, workers)?;
    Ok(summaries[0])
}

/// Several experiments, each on its task into its own directory, their missing runs computed
/// by `workers` as one pool of jobs (so that few runs each still keep every worker busy),
/// each job with its own experiment; each directory as [`run_task_on`] leaves it, and held
/// locked until all are done. `progress` sees the totals over all of them. The summaries are
/// in the order of `experiments`.
pub fn run_many_on(
    experiments: &[(&Experiment, &dyn Task, &Path)],
    progress: &(dyn Fn(&ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<Vec<ExperimentSummary>, ExperimentError> {
    let mut prepared = Vec::with_capacity(experiments.len());
    for &(experiment, task, dir) in experiments {
        prepared.push(prepare(experiment, task, dir)?);
    }
    let runs_to_run: u64 = prepared.iter().map(|p| p.jobs.len() as u64).sum();
    let reused: u64 = prepared.iter().map(|p| p.reused).sum();
    let max_births = prepared
        .iter()
        .flat_map(|p| &p.jobs)
        .map(|j| j.plan.protocol().max_births())
        .sum();
    let (runs_done, births, episodes) = (AtomicU64::new(0), AtomicU64::new(0), AtomicU64::new(0));
    let spent: Vec<AtomicU64> = experiments.iter().map(|_| AtomicU64::new(0)).collect();
    let report = || {
        progress(&ExperimentProgress {
            runs_done: runs_done.load(Ordering::Relaxed),
            runs_to_run,
            runs_reused: reused,
            births: births.load(Ordering::Relaxed),
            max_births,
            episodes: episodes.load(Ordering::Relaxed),
        })
    };
    report();
    let streaming = |p: protocol::Progress| {
        births.fetch_add(p.births, Ordering::Relaxed);
        episodes.fetch_add(p.episodes, Ordering::Relaxed);
        report();
    };
    let done = |batch: usize, job: &Job, files: RunFiles, streamed: protocol::Progress| {
        let (experiment, _, dir) = experiments[batch];
        let Job { arm, plan, run } = *job;
        let path = record_path(dir, arm, run);
        // What a worker sent is checked as a record read from disk would be.
        let id = run_id(experiment, arm, run);
        let record = RunRecord::parse(&files.record, id, plan.protocol(), experiment.instances())
            .map_err(|message| ExperimentError::CorruptRecord {
            path: path.display().to_string(),
            message,
        })?;
        write_atomic(&history_path(dir, arm, run), files.history.as_bytes())?;
        write_atomic(&controller_path(dir, arm, run), files.controller.as_bytes())?;
        // Last: a record on disk means the run is done.
        write_atomic(&path, files.record.as_bytes())?;
        // A run that stopped early counts its whole birth budget as done.
        births.fetch_add(
            plan.protocol().max_births() - streamed.births,
            Ordering::Relaxed,
        );
        let check = record.islands.as_ref().map_or(0, |i| i.check_episodes);
        let champion = record.champion.as_ref().map_or(0, |c| c.episodes);
        let total = record.episodes + record.final_episodes + check + champion;
        episodes.fetch_add(total - streamed.episodes, Ordering::Relaxed);
        spent[batch].fetch_add(total, Ordering::Relaxed);
        runs_done.fetch_add(1, Ordering::Relaxed);
        report();
        Ok(())
    };
    let batches: Vec<Batch> = experiments
        .iter()
        .zip(&prepared)
        .map(|(&(experiment, task, _), p)| Batch {
            experiment,
            task,
            jobs: &p.jobs,
        })
        .collect();
    workers.compute(&batches, &streaming, &done)?;
    Ok(prepared
        .iter()
        .zip(spent)
        .map(|(p, spent)| ExperimentSummary {
            runs_run: p.jobs.len() as u64,
            runs_reused: p.reused,
            episodes: spent.into_inner(),
        })
        .collect())
}

/// A results directory made ready for an experiment's runs: locked, swept, its copy of the
/// experiment written, and the runs it lacks.
struct Prepared<'e> {
    _lock: DirLock,
    jobs: Vec<Job<'e>>,
    reused: u64,
}

fn prepare<'e>(
    experiment: &'e Experiment,
    task: &dyn Task,
    dir: &Path,
) -> Result<Prepared<'e>, ExperimentError> {
    if task.instances() != experiment.instances() {
        return Err(ExperimentError::Invalid {
            file: experiment.origin().to_owned(),
            error: ParamError::new(
                "instances",
                experiment.instances(),
                format!("but the task given has {}", task.instances()),
            ),
        });
    }
    if foreign(dir)? {
        return Err(ExperimentError::NotAnExperimentDir {
            dir: dir.display().to_string(),
        });
    }
    fs::create_dir_all(dir).map_err(io(dir))?;
    let lock = lock_dir(dir)?;
    sweep_temporaries(dir)?;
    for (name, _) in experiment.arms() {
        sweep_temporaries(&dir.join(name))?;
    }
    let up_to_date = check_dir(experiment, dir)?;
    let mut jobs: Vec<Job> = Vec::new();
    let mut reused = 0;
    for (name, arm, plan) in experiment.plans() {
        for run in 0..arm.runs {
            match find(
                dir,
                (name, run),
                run_id(experiment, name, run),
                plan.protocol(),
                experiment.instances(),
            )? {
                Found::Done(_) => reused += 1,
                Found::Missing | Found::Damaged(_) => jobs.push(Job {
                    arm: name,
                    plan,
                    run,
                }),
            }
        }
    }
    if !up_to_date {
        let text = format!(
            "# The experiment run into this directory (from {}), every parameter stated.\n\
             # Resuming into it takes the same experiment; keep this file as it is.\n\n{}",
            experiment.origin(),
            experiment.to_toml()
        );
        write_atomic(&dir.join(EXPERIMENT_COPY), text.as_bytes())?;
    }
    for (name, _) in experiment.arms() {
        let arm_dir = dir.join(name);
        fs::create_dir_all(&arm_dir).map_err(io(&arm_dir))?;
    }
    Ok(Prepared {
        _lock: lock,
        jobs,
        reused,
    })
}

/// One run to compute: its arm, the arm's checked plan and the run's index.
#[derive(Clone, Copy, Debug)]
pub struct Job<'e> {
    pub arm: &'e str,
    pub plan: &'e Plan,
    pub run: u32,
}

/// A finished run's files, as they are written: its history, its controller and its record.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFiles {
    pub history: String,
    pub controller: String,
    pub record: String,
}

/// Progress streamed while runs compute: births and episodes since the last call.
pub type Streaming<'a> = dyn Fn(protocol::Progress) + Sync + 'a;

/// What [`Workers`] hand each finished run to: its batch's index, the job, its files, and
/// the births and episodes already streamed for it.
pub type Done<'a> =
    dyn Fn(usize, &Job, RunFiles, protocol::Progress) -> Result<(), ExperimentError> + Sync + 'a;

/// One experiment's share of the work handed to [`Workers`]: the experiment, its task and the
/// runs of it to compute.
#[derive(Clone, Copy)]
pub struct Batch<'a> {
    pub experiment: &'a Experiment,
    pub task: &'a dyn Task,
    pub jobs: &'a [Job<'a>],
}

impl Batch<'_> {
    /// Every job of `batches`, with its batch's index, in order: the pool [`Workers`] compute.
    pub fn pool<'b>(batches: &'b [Batch<'b>]) -> Vec<(usize, &'b Job<'b>)> {
        batches
            .iter()
            .enumerate()
            .flat_map(|(b, batch)| batch.jobs.iter().map(move |j| (b, j)))
            .collect()
    }
}

/// Where the runs of experiments are computed: on this process's threads ([`Local`]), or
/// elsewhere (an MPI job's ranks). A run is a pure function of (experiment, arm, run index),
/// so where it runs changes no byte of its files.
pub trait Workers: Sync {
    /// Computes every job of every batch, each on its batch's experiment and task, as one
    /// pool, and hands each one's files to `done` with its batch's index, in any order; stops
    /// at the first error.
    fn compute(
        &self,
        batches: &[Batch],
        streaming: &Streaming,
        done: &Done,
    ) -> Result<(), ExperimentError>;
}

/// The runs in parallel on the current rayon pool, each streaming its births and episodes.
pub struct Local;

impl Workers for Local {
    fn compute(
        &self,
        batches: &[Batch],
        streaming: &Streaming,
        done: &Done,
    ) -> Result<(), ExperimentError> {
        Batch::pool(batches).par_iter().try_for_each(|&(b, job)| {
            let mut last = protocol::Progress {
                births: 0,
                episodes: 0,
            };
            let Batch {
                experiment, task, ..
            } = batches[b];
            let files = compute_run(experiment, task, job, &mut |p| {
                streaming(protocol::Progress {
                    births: p.births - last.births,
                    episodes: p.episodes - last.episodes,
                });
                last = p;
            })?;
            done(b, job, files, last)
        })
    }
}

/// Computes one run of `experiment` on `task` (the experiment's): its files, made from the
/// protocol's outcome. `progress` sees the run's totals after every birth.
pub fn compute_run(
    experiment: &Experiment,
    task: &dyn Task,
    job: &Job,
    progress: &mut dyn FnMut(protocol::Progress),
) -> Result<RunFiles, ExperimentError> {
    let Job { arm, plan, run } = *job;
    let id = run_id(experiment, arm, run);
    let outcome =
        protocol::run(task, plan, experiment.run_seed(arm, run), progress).map_err(|error| {
            ExperimentError::Invalid {
                file: experiment.origin().to_owned(),
                error,
            }
        })?;
    let history = record::history_csv(&outcome);
    let controller = record::controller(id, &outcome).to_json();
    let files = Companions {
        history: digest(history.as_bytes()),
        controller: digest(controller.as_bytes()),
    };
    let record = RunRecord::new(id, plan.protocol(), &outcome, files).to_json();
    Ok(RunFiles {
        history,
        controller,
        record,
    })
}

/// The finished runs of one arm of a results directory.
#[derive(Clone, Debug)]
pub struct ArmResults {
    pub name: String,
    pub arm: Arm,
    /// The records found, in run order.
    pub records: Vec<RunRecord>,
    /// The runs with no record yet.
    pub missing: Vec<u32>,
}

/// What a results directory holds: its experiment and the records of its finished runs.
#[derive(Clone, Debug)]
pub struct Results {
    pub experiment: Experiment,
    pub arms: Vec<ArmResults>,
}

/// Reads a results directory: its experiment copy and every record there is; a corrupt
/// record, and a damaged or missing companion file of a record, is an error naming it.
pub fn read_results(dir: &Path) -> Result<Results, ExperimentError> {
    let experiment = Experiment::load(&dir.join(EXPERIMENT_COPY))?;
    let mut arms = Vec::new();
    for (name, arm) in experiment.arms() {
        let mut records = Vec::new();
        let mut missing = Vec::new();
        for run in 0..arm.runs {
            match find(
                dir,
                (name, run),
                run_id(&experiment, name, run),
                &arm.protocol,
                experiment.instances(),
            )? {
                Found::Done(r) => records.push(*r),
                Found::Missing => missing.push(run),
                Found::Damaged(path) => {
                    return Err(ExperimentError::DamagedFile {
                        path: path.display().to_string(),
                    });
                }
            }
        }
        arms.push(ArmResults {
            name: name.to_owned(),
            arm: arm.clone(),
            records,
            missing,
        });
    }
    Ok(Results { experiment, arms })
}
