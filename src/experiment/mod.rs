//! Experiments: a TOML file in, runs in parallel, records on disk.
//!
//! - [`config`]: the experiment file, validated whole before anything runs.
//! - [`record`]: what a run leaves on disk.
//! - [`runner`]: every run of an experiment into a directory, resuming what is missing.
//!
//! # A results directory
//!
//! ```text
//! DIR/experiment.toml             the experiment, every parameter stated
//! DIR/ARM/run-000.json            a run's record, written last: its presence means done
//! DIR/ARM/run-000.history.csv     its fitness history
//! DIR/ARM/run-000.controller.json its best controller
//! ```
//!
//! Every file is written atomically. A run is a pure function of (experiment, arm, run
//! index), so an interrupted experiment resumes to the same files as an uninterrupted one,
//! for any number of threads.

#[cfg(feature = "mpi")]
pub mod cluster;
pub mod config;
pub mod record;
pub mod runner;

pub use config::{Arm, Experiment};
pub use record::RunRecord;
pub use runner::{
    ArmResults, Batch, ExperimentProgress, ExperimentSummary, Job, Local, Results, RunFiles,
    Workers, builtin_task, read_results, run, run_builtins_on, run_many_on, run_on, run_task,
    run_task_on,
};

use crate::files::FileError;
use crate::protocol::ParamError;

/// An experiment that cannot be read, run or resumed. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error(transparent)]
    File(#[from] FileError),
    /// A file that is no TOML, or not an experiment's: `problem` is
    /// what is wrong, on one line: its line, the key and value written there, the parser's
    /// message.
    #[error("{file}: {problem}")]
    Syntax { file: String, problem: String },
    /// (`error` is not `source`: the message already holds it, and an error chain printed
    /// whole must not say it twice.)
    #[error("{file}: {error}")]
    Invalid { file: String, error: ParamError },
    #[error("{dir}: not empty and holds no experiment.toml: give a new or empty directory")]
    NotAnExperimentDir { dir: String },
    #[error(
        "{path}: holds a different experiment ({difference}): give another directory, or the same experiment to resume it"
    )]
    DifferentExperiment { path: String, difference: String },
    #[error("{path}: corrupt record: {message}; move it away to run that run again")]
    CorruptRecord { path: String, message: String },
    #[error(
        "{path}: damaged: it is not the file its run's record describes; run the experiment into this directory again to re-create it"
    )]
    DamagedFile { path: String },
    #[error(
        "{path}: holds {theirs} runs of arm {arm}: runs can be added to an experiment, not taken away; ask for {theirs} or more, or give another directory"
    )]
    FewerRuns {
        path: String,
        arm: String,
        theirs: u32,
    },
    /// A worker rank of an MPI job failed a run, or sent what no worker sends.
    #[error("MPI rank {rank}: {message}")]
    Worker { rank: i32, message: String },
}
