//! Experiments' runs spread over the ranks of an MPI job (`--features mpi`).
//!
//! Rank 0 is the runner: it alone reads and writes the results directory, and hands runs out
//! one at a time as workers' threads come free (runs differ in length). Every other rank is a
//! worker: it computes the runs it is given on its own threads, as many at once as it has
//! threads, and sends back the bytes of each run's record, history and controller. A run is
//! a pure function of (experiment, arm, run index), so the directory is byte for byte the one
//! a single process writes, for any number of ranks; resuming with another number of ranks
//! (or without MPI) finishes the same bytes.
//!
//! # Messages
//!
//! Workers never block rank 0 and rank 0 never blocks a worker that is sending: rank 0's
//! messages to a worker that may be busy (a job: its experiment's number, an arm and a run
//! index) are a few dozen bytes, below every MPI library's eager limit, so they complete
//! without a matching receive; the experiments themselves (kilobytes each) are sent at the
//! start of a call, every one of the call's batches to every worker, when no worker has
//! anything in flight, so that each is waiting for them. A worker keeps the experiments of
//! the current call, so that any job of any of them may go to any free thread. Results (up
//! to megabytes) go from a worker to rank 0, which is always receiving. Everyone waits by
//! probing and sleeping, not in a busy receive, so an idle rank leaves its core to the
//! others.
//!
//! # Faults
//!
//! A run that fails or panics on a worker is sent to rank 0 as a failure, which rank 0
//! prints and then aborts the job. Any other panic, on any rank, calls `MPI_Abort`, which
//! ends every rank (a panic would otherwise leave the others waiting). A rank that dies ends the job through the launcher. Files are
//! written atomically by rank 0 alone, so nothing is left half-written, and a rerun resumes.

use super::runner::{
    Batch, Done, Job, RunFiles, Streaming, Workers, builtin_task, compute_run, require_builtin,
};
use super::{Experiment, ExperimentError};
use crate::evolve::Task;
use mpi::point_to_point::MatchedReceiveVec;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, VecDeque};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Tags of the messages: a worker's threads (once), an experiment, a job, a result, stop.
const HELLO: i32 = 1;
const EXPERIMENT: i32 = 2;
const JOB: i32 = 3;
const RESULT: i32 = 4;
const STOP: i32 = 5;

/// How long a rank with nothing to receive sleeps before it probes again: a run takes
/// seconds, and probing more often costs the computing threads more than it saves (at 2 ms,
/// the two ranks of a 2-core job spent 4% of a core in the kernel). \[default\]
const IDLE: Duration = Duration::from_millis(20);

/// Environment variables through which launchers tell a process how many processes they
/// started: Open MPI's, and the PMI's of MPICH, Intel MPI and Slurm.
const LAUNCHER_SIZES: [&str; 3] = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"];

#[derive(Serialize, Deserialize)]
struct JobMessage {
    /// The experiment's number, in the order rank 0 sent them.
    experiment: u64,
    arm: String,
    run: u32,
}

#[derive(Serialize, Deserialize)]
enum Reply {
    Files {
        /// The job's experiment's number.
        experiment: u64,
        arm: String,
        run: u32,
        files: RunFiles,
    },
    Failed {
        message: String,
    },
}

/// What rank 0 knows of its workers: their free threads, and how many experiments it has
/// numbered.
struct Pool {
    free: BTreeMap<i32, usize>,
    experiments: u64,
}

/// This process's part in an MPI job of more than one rank.
pub struct Cluster {
    _universe: mpi::environment::Universe,
    rank: i32,
    size: i32,
    /// Rank 0's bookkeeping; also what serialises MPI calls (MPI_THREAD_SERIALIZED).
    pool: Mutex<Pool>,
}

fn world() -> SimpleCommunicator {
    SimpleCommunicator::world()
}

/// Waits, probing and sleeping, for a message with `tag` from `source` (any, if `None`).
fn wait_for(source: Option<i32>, tag: i32) -> (Vec<u8>, i32) {
    let w = world();
    loop {
        let probe = match source {
            Some(r) => w.process_at_rank(r).immediate_matched_probe_with_tag(tag),
            None => w.any_process().immediate_matched_probe_with_tag(tag),
        };
        if let Some(probed) = probe {
            let (bytes, status) = probed.matched_receive_vec::<u8>();
            return (bytes, status.source_rank());
        }
        std::thread::sleep(IDLE);
    }
}

/// The experiments a worker holds, by number, with their tasks.
type Held = BTreeMap<u64, Arc<(Experiment, Box<dyn Task + Send + Sync>)>>;

/// An EXPERIMENT message: the experiment's number, the number of the first experiment of the
/// call it belongs to, where it came from (its file, for errors), and the experiment as TOML.
type ExperimentMessage = (u64, u64, String, String);

/// Takes in the experiment of an EXPERIMENT message, beside the others of its call; those of
/// earlier calls are dropped (a call's experiments come only once the last call's runs are
/// all done).
fn install(experiments: &mut Held, bytes: &[u8]) {
    let (number, first, origin, text): ExperimentMessage =
        serde_json::from_slice(bytes).expect("rank 0 sends an experiment as JSON");
    let experiment =
        Experiment::parse(&origin, &text).expect("rank 0 sends a validated experiment");
    let task = builtin_task(&experiment).expect("rank 0 sends experiments of built-in tasks");
    experiments.retain(|&n, _| n >= first);
    experiments.insert(number, Arc::new((experiment, task)));
}

/// What a failed job's message starts with: its experiment's file, arm and run.
fn failed(experiment: &Experiment, job: &JobMessage, why: impl std::fmt::Display) -> Reply {
    Reply::Failed {
        message: format!(
            "{}: arm {} run {}: {why}",
            experiment.origin(),
            job.arm,
            job.run
        ),
    }
}

/// A worker's reply for `job`: its run's files, or why there are none.
fn compute(experiment: &Experiment, task: &dyn Task, job: &JobMessage) -> Reply {
    let Some((arm, _, plan)) = experiment.plans().find(|(name, _, _)| *name == job.arm) else {
        return failed(experiment, job, "no such arm");
    };
    let run = Job {
        arm,
        plan,
        run: job.run,
    };
    match compute_run(experiment, task, &run, &mut |_| {}) {
        Ok(files) => Reply::Files {
            experiment: job.experiment,
            arm: arm.to_owned(),
            run: job.run,
            files,
        },
        Err(e) => failed(experiment, job, e),
    }
}

fn send(to: i32, tag: i32, bytes: &[u8]) {
    world().process_at_rank(to).send_with_tag(bytes, tag);
}

impl Cluster {
    /// Joins the MPI job. `Ok(None)`: a world of one process, to run as without MPI. An error
    /// if a launcher started several processes but each sees a world of one (the launcher
    /// is not of the MPI library this program was built with).
    pub fn start() -> Result<Option<Cluster>, String> {
        // Rank 0's calls come from a pool thread, one at a time; a panic's abort may come
        // from any thread.
        let (universe, granted) = mpi::initialize_with_threading(mpi::Threading::Multiple)
            .ok_or("MPI cannot be initialised twice")?;
        if granted < mpi::Threading::Serialized {
            return Err(format!(
                "the MPI library grants threading level {granted:?}; islands needs Serialized \
                 or Multiple"
            ));
        }
        let w = universe.world();
        let (rank, size) = (w.rank(), w.size());
        if size == 1 {
            let launched = LAUNCHER_SIZES
                .iter()
                .filter_map(|v| std::env::var(v).ok()?.parse::<u64>().ok())
                .max()
                .unwrap_or(1);
            if launched > 1 {
                return Err(format!(
                    "the launcher started {launched} processes, but MPI sees a world of 1: \
                     it is not the launcher of the MPI library this program was built with"
                ));
            }
            return Ok(None);
        }
        // A panic anywhere ends the whole job instead of leaving the other ranks waiting.
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            previous(info);
            world().abort(101);
        }));
        Ok(Some(Cluster {
            _universe: universe,
            rank,
            size,
            pool: Mutex::new(Pool {
                free: BTreeMap::new(),
                experiments: 0,
            }),
        }))
    }

    /// Whether this is rank 0, the runner; the others serve ([`Cluster::serve`]).
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    /// Ends the job with `code` on every rank.
    pub fn abort(&self, code: i32) -> ! {
        let _held = self.pool.lock();
        world().abort(code)
    }

    /// Rank 0, when all is done: takes in the greetings of workers it never gave work, and
    /// tells every worker to stop.
    pub fn finish(self) {
        let mut pool = self.pool.lock().unwrap_or_else(|e| e.into_inner());
        self.greet(&mut pool);
        for r in 1..self.size {
            send(r, STOP, &[]);
        }
    }

    /// Rank 0: every worker's number of threads, once.
    fn greet(&self, pool: &mut Pool) {
        while pool.free.len() < self.size as usize - 1 {
            let (bytes, from) = wait_for(None, HELLO);
            let threads = u64::from_le_bytes(bytes.try_into().unwrap_or([1, 0, 0, 0, 0, 0, 0, 0]));
            pool.free.insert(from, threads.max(1) as usize);
        }
    }

    /// A worker: computes the runs rank 0 sends, on a pool of `threads` threads (one per
    /// core by default), as many runs at once as it has threads, until told to stop. This
    /// thread does the MPI calls; the pool computes.
    pub fn serve(&self, threads: Option<u16>) -> Result<(), String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.map_or(0, usize::from))
            .build()
            .map_err(|e| format!("cannot start the worker threads: {e}"))?;
        let threads = pool.current_num_threads().max(1);
        send(0, HELLO, &(threads as u64).to_le_bytes());
        let mut experiments = Held::new();
        let (tx, rx) = mpsc::channel::<Reply>();
        let mut running = 0usize;
        loop {
            let w = world();
            let from = w.process_at_rank(0);
            let mut busy = false;
            if from.immediate_probe_with_tag(STOP).is_some() && running == 0 {
                let _ = from.receive_vec_with_tag::<u8>(STOP);
                return Ok(());
            }
            // A call's experiments come to a worker with nothing in flight, before their
            // jobs; take each at once, so that rank 0's send of it (kilobytes, beyond the
            // eager limit) ends.
            if let Some(probed) = from.immediate_matched_probe_with_tag(EXPERIMENT) {
                let (bytes, _) = probed.matched_receive_vec::<u8>();
                install(&mut experiments, &bytes);
                busy = true;
            }
            if let Some(probed) = from.immediate_matched_probe_with_tag(JOB) {
                let (bytes, _) = probed.matched_receive_vec::<u8>();
                let job: JobMessage =
                    serde_json::from_slice(&bytes).expect("rank 0 sends a job as JSON");
                // Rank 0 sent the job's experiment before it; messages of two tags may be
                // seen in either order, so wait for it here if it is not in yet.
                while !experiments.contains_key(&job.experiment) {
                    let (bytes, _) = wait_for(Some(0), EXPERIMENT);
                    install(&mut experiments, &bytes);
                }
                let held = experiments[&job.experiment].clone();
                let tx = tx.clone();
                running += 1;
                pool.spawn(move || {
                    let (experiment, task) = &*held;
                    // A panic in a run comes back as a failure, for rank 0 to report and end
                    // the job: this thread makes no MPI call.
                    let computed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        compute(experiment, &**task, &job)
                    }));
                    let reply = computed.unwrap_or_else(|panic| {
                        let why = panic
                            .downcast_ref::<String>()
                            .map(String::as_str)
                            .or_else(|| panic.downcast_ref::<&str>().copied())
                            .unwrap_or("no message");
                        failed(experiment, &job, format!("the run panicked: {why}"))
                    });
                    let _ = tx.send(reply);
                });
                busy = true;
            }
            while let Ok(reply) = rx.try_recv() {
                running -= 1;
                let bytes = serde_json::to_vec(&reply).expect("a reply always serialises");
                send(0, RESULT, &bytes);
                busy = true;
            }
            if !busy {
                std::thread::sleep(IDLE);
            }
        }
    }
}

impl Workers for Cluster {
    /// The ranks build the experiments' tasks themselves, so they must be built-in ones (a
    /// task of one's own is refused here, before any rank is sent work).
    fn compute(
        &self,
        batches: &[Batch],
        _streaming: &Streaming,
        done: &Done,
    ) -> Result<(), ExperimentError> {
        for b in batches {
            require_builtin(b.experiment)?;
        }
        let mut pool = self.pool.lock().unwrap_or_else(|e| e.into_inner());
        self.greet(&mut pool);
        let first = pool.experiments + 1;
        pool.experiments += batches.len() as u64;
        // Every worker is idle between calls: each is sent every experiment of this one.
        let workers: Vec<i32> = pool.free.keys().copied().collect();
        for (b, batch) in batches.iter().enumerate() {
            let message: ExperimentMessage = (
                first + b as u64,
                first,
                batch.experiment.origin().to_owned(),
                batch.experiment.to_toml(),
            );
            let text = serde_json::to_vec(&message).expect("an experiment always serialises");
            for &r in &workers {
                send(r, EXPERIMENT, &text);
            }
        }
        let mut queue: VecDeque<(usize, &Job)> = Batch::pool(batches).into();
        let mut in_flight = 0usize;
        loop {
            for &r in &workers {
                while pool.free[&r] > 0 {
                    let Some((b, job)) = queue.pop_front() else {
                        break;
                    };
                    let message = JobMessage {
                        experiment: first + b as u64,
                        arm: job.arm.to_owned(),
                        run: job.run,
                    };
                    send(
                        r,
                        JOB,
                        &serde_json::to_vec(&message).expect("a job serialises"),
                    );
                    *pool.free.get_mut(&r).expect("a known worker") -= 1;
                    in_flight += 1;
                }
            }
            if in_flight == 0 {
                return Ok(());
            }
            let (bytes, from) = wait_for(None, RESULT);
            in_flight -= 1;
            *pool.free.entry(from).or_default() += 1;
            let reply: Reply =
                serde_json::from_slice(&bytes).map_err(|e| ExperimentError::Worker {
                    rank: from,
                    message: format!("a reply that is not one: {e}"),
                })?;
            match reply {
                Reply::Files {
                    experiment,
                    arm,
                    run,
                    files,
                } => {
                    let b = experiment
                        .checked_sub(first)
                        .map(|b| b as usize)
                        .filter(|&b| b < batches.len());
                    let job = b.and_then(|b| {
                        batches[b]
                            .jobs
                            .iter()
                            .find(|j| j.arm == arm && j.run == run)
                            .map(|j| (b, j))
                    });
                    let (b, job) = job.ok_or_else(|| ExperimentError::Worker {
                        rank: from,
                        message: format!(
                            "a run not asked for: experiment {experiment} arm {arm} run {run}"
                        ),
                    })?;
                    let nothing = crate::protocol::Progress {
                        births: 0,
                        episodes: 0,
                    };
                    done(b, job, files, nothing)?;
                }
                Reply::Failed { message } => {
                    return Err(ExperimentError::Worker {
                        rank: from,
                        message,
                    });
                }
            }
        }
    }
}
