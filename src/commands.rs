//! What the commands do, as library calls: the command line and the Python package both run
//! these, so that they give the same answers, and refuse the same input with the same
//! messages. Progress is reported to a callback; nothing here prints.

use crate::controller::{ControllerFile, ControllerFileError, Origin};
use crate::evolve::{EaParams, InstanceFitness, Population};
use crate::experiment::{self, Experiment, ExperimentError, Workers};
use crate::files::{FileError, read_text, toml_problem};
use crate::khepera::{
    Constant, Controller, Motors, Outcome, SENSORS, StartPosition, World, WorldParams,
};
use crate::network::{Genome, MirroredController, Topology};
use crate::report::ReportError;
use crate::seed::Seed;
use crate::stats::Running;
use crate::task::{BoxPushing, trials};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Why a command could not do what it was asked. Every message names the file, the
/// argument or the key, and its value.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error(transparent)]
    Controller(#[from] ControllerFileError),
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error("{}: cannot create the results directory", path.display())]
    CreateDir {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{}: both {first} and {second} would run into it", path.display())]
    SameDir {
        path: PathBuf,
        first: String,
        second: String,
    },
    #[error("cannot save the controller")]
    SaveController(#[source] FileError),
    /// An argument or a file that is refused: what and why, on one line.
    #[error("{0}")]
    Invalid(String),
}

impl CommandError {
    /// Whether the operating system refused something (a file, a directory): the rest is
    /// input that is wrong.
    pub fn is_io(&self) -> bool {
        let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(e) = cause {
            if e.is::<std::io::Error>() {
                return true;
            }
            cause = e.source();
        }
        false
    }
}

/// An error and its causes on one line, each said once: a cause whose message the line
/// already holds (an error that prints its source) is not repeated; line breaks and the
/// command line's usage hints are folded away.
pub fn message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut line = String::new();
    let mut cause = Some(e);
    while let Some(e) = cause {
        let said = one_line(&e.to_string());
        if !line.contains(&said) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&said);
        }
        cause = e.source();
    }
    line
}

/// A message folded onto one line, without the command line's usage hints.
pub fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The world to simulate: the default one, or a world file's, validated.
pub fn load_world(path: Option<&Path>) -> Result<World, CommandError> {
    let params = match path {
        None => WorldParams::default(),
        Some(path) => {
            let text = read_text(path)?;
            WorldParams::from_toml(&text).map_err(|e| {
                CommandError::Invalid(format!("{}: {}", path.display(), toml_problem(&text, &e)))
            })?
        }
    };
    World::new(&params).map_err(|e| {
        CommandError::Invalid(match path {
            Some(path) => format!("{}: {e}", path.display()),
            None => format!("the default world: {e}"),
        })
    })
}

/// What drives the robot: constant motor commands, or the network of a controller file.
#[derive(Clone, Debug)]
pub enum Driver {
    Constant(Constant),
    Network(Box<MirroredController>),
}

impl Driver {
    /// Constant commands, each in -10..=10.
    pub fn constant(left: i32, right: i32) -> Result<Self, CommandError> {
        let motors = Motors::checked(left, right).map_err(CommandError::Invalid)?;
        Ok(Driver::Constant(Constant(motors)))
    }

    /// The network of a controller file.
    pub fn load(path: &Path) -> Result<Self, CommandError> {
        let file = ControllerFile::load(path)?;
        Ok(Driver::Network(Box::new(MirroredController::new(
            &file.genome,
        ))))
    }

    /// Trials `range` from `position`, trial i drawing its noise from `root`'s child i, each
    /// outcome handed to `each` in order. A network runs them side by side in runs of
    /// [`LANES`](crate::network::LANES) ([`trials`]), the rest one at a time: the same
    /// outcomes either way.
    fn trials(
        &mut self,
        world: &World,
        position: StartPosition,
        root: Seed,
        range: std::ops::Range<u64>,
        mut each: impl FnMut(Outcome),
    ) {
        match self {
            Driver::Network(network) => {
                let numbers: Vec<u64> = range.collect();
                let job = |&i: &u64| (position, root.child(i));
                trials(world, network, &numbers, job, each);
            }
            Driver::Constant(_) => {
                for i in range {
                    each(crate::khepera::trial(world, self, position, root.child(i)));
                }
            }
        }
    }
}

impl Controller for Driver {
    fn reset(&mut self) {
        match self {
            Driver::Constant(c) => c.reset(),
            Driver::Network(n) => Controller::reset(n.as_mut()),
        }
    }
    fn act(&mut self, sensors: &[u16; SENSORS]) -> Motors {
        match self {
            Driver::Constant(c) => c.act(sensors),
            Driver::Network(n) => n.act(sensors),
        }
    }
}

/// The most trials [`simulate`] runs: about four days of one core. \[default\]
pub const MAX_SIMULATED_TRIALS: u64 = 10_000_000_000;

/// Trials summarised per parallel task of [`simulate`], and tasks per round: the trials'
/// summaries merge in this fixed order, so the figures are the same for any number of
/// threads, in memory that does not grow with the trials.
const TRIALS_PER_TASK: u64 = 1024;
const TASKS_PER_ROUND: u64 = 256;

/// The fitness of many trials of one controller from one starting position.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Simulation {
    pub position: usize,
    pub trials: u64,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    pub box_displacement_mean: f64,
}

/// Runs `trials` trials of `driver` from `position` (trial i draws its noise from the seed's
/// child i) on the current rayon pool, and summarises their fitness. `progress` is called
/// from the worker threads after every thousand or so trials.
pub fn simulate(
    world: &World,
    driver: &Driver,
    position: StartPosition,
    (trials, seed): (u64, u64),
    progress: &(dyn Fn() + Sync),
) -> Result<Simulation, CommandError> {
    check_trials(trials)?;
    let root = Seed::new(seed);
    let (mut fitness, mut boxes) = (Running::default(), Running::default());
    let tasks = trials.div_ceil(TRIALS_PER_TASK);
    for round in (0..tasks).step_by(TASKS_PER_ROUND as usize) {
        let summaries: Vec<(Running, Running)> = (round..tasks.min(round + TASKS_PER_ROUND))
            .into_par_iter()
            .map_init(
                || driver.clone(),
                |d, task| {
                    let (mut f, mut b) = (Running::default(), Running::default());
                    let first = task * TRIALS_PER_TASK;
                    d.trials(
                        world,
                        position,
                        root,
                        first..trials.min(first + TRIALS_PER_TASK),
                        |o| {
                            f.push(o.fitness);
                            b.push(o.box_displacement);
                        },
                    );
                    progress();
                    (f, b)
                },
            )
            .collect();
        for (f, b) in &summaries {
            fitness.merge(f);
            boxes.merge(b);
        }
    }
    let (Some(f), Some(b)) = (fitness.summary(), boxes.summary()) else {
        unreachable!("at least one trial ran");
    };
    Ok(Simulation {
        position: position.index(),
        trials,
        mean: f.mean,
        sd: f.sd,
        min: f.min,
        max: f.max,
        box_displacement_mean: b.mean,
    })
}

/// Refuses a number of trials outside 1 to [`MAX_SIMULATED_TRIALS`].
fn check_trials(trials: u64) -> Result<(), CommandError> {
    if !(1..=MAX_SIMULATED_TRIALS).contains(&trials) {
        return Err(CommandError::Invalid(format!(
            "trials {trials}: must be 1 to {MAX_SIMULATED_TRIALS}"
        )));
    }
    Ok(())
}

/// The fitness of each genome on each position: row g, column p is the mean of [`simulate`]
/// of genome g's network from `positions[p]` with the same `(trials, seed)`, that is what
/// `islands simulate` gives for the genome saved to a controller file. The pairs run in
/// parallel on the current rayon pool, and the figures do not depend on its threads.
/// `progress` is [`simulate`]'s, called from the worker threads.
pub fn evaluate(
    world: &World,
    genomes: &[Genome],
    positions: &[StartPosition],
    (trials, seed): (u64, u64),
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<f64>, CommandError> {
    check_trials(trials)?;
    let pairs: Vec<(&Genome, StartPosition)> = genomes
        .iter()
        .flat_map(|g| positions.iter().map(move |&p| (g, p)))
        .collect();
    pairs
        .into_par_iter()
        .map(|(genome, position)| {
            let driver = Driver::Network(Box::new(MirroredController::new(genome)));
            simulate(world, &driver, position, (trials, seed), progress).map(|s| s.mean)
        })
        .collect()
}

/// Refuses, before any work, a file to write whose directory does not exist.
pub fn check_writable_dir_of(path: &Path) -> Result<(), CommandError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(CommandError::Invalid(format!(
            "{}: no such directory",
            dir.display()
        )));
    }
    Ok(())
}

/// Runs `f` on a pool of `threads` workers, or on the current pool.
pub fn on_threads<R: Send>(
    threads: Option<u16>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, CommandError> {
    match threads {
        None => Ok(f()),
        Some(n) => Ok(thread_pool(n)?.install(f)),
    }
}

/// A pool of `threads` workers (at least 1).
pub fn thread_pool(threads: u16) -> Result<rayon::ThreadPool, CommandError> {
    if threads == 0 {
        return Err(CommandError::Invalid(
            "threads 0: must be at least 1".into(),
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(usize::from(threads))
        .build()
        .map_err(|e| CommandError::Invalid(format!("cannot start the worker threads: {e}")))
}

/// One population evolved on starting positions with the paper's algorithm.
#[derive(Clone, Debug)]
pub struct EvolveOptions {
    /// The starting positions, in any order; each counts once.
    pub positions: Vec<usize>,
    /// [paper: 90]
    pub population: usize,
    /// Births before the run stops, at most [`crate::protocol::MAX_BIRTHS`]. [paper: 4410]
    pub births: u64,
    /// The run stops once its best exceeds this. [paper: 325]
    pub target: f64,
    pub seed: u64,
}

/// What [`evolve`] achieved: its best individual's fitness overall and on each position.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Evolved {
    pub births: u64,
    pub episodes: u64,
    pub overall: f64,
    pub per_instance: Vec<InstanceFitness>,
}

/// Evolves a population in `world` on the current rayon pool and saves its best controller
/// to `out` (atomically); `progress` sees the births so far and the best fitness after
/// every birth.
pub fn evolve(
    world: World,
    o: &EvolveOptions,
    out: &Path,
    progress: &mut dyn FnMut(u64, f64),
) -> Result<Evolved, CommandError> {
    check_writable_dir_of(out)?;
    if !o.target.is_finite() {
        return Err(CommandError::Invalid(format!(
            "target {}: must be a finite number",
            o.target
        )));
    }
    if o.births > crate::protocol::MAX_BIRTHS {
        return Err(CommandError::Invalid(format!(
            "births {}: must be at most {}",
            o.births,
            crate::protocol::MAX_BIRTHS
        )));
    }
    let mut positions = o.positions.clone();
    positions.sort_unstable();
    positions.dedup();
    let task = BoxPushing::new(world);
    let params = EaParams::default();
    let mut population = Population::random(
        &task,
        &params,
        Topology::default(),
        &positions,
        o.population,
        0,
        Seed::new(o.seed),
    )
    .map_err(|e| CommandError::Invalid(e.to_string()))?;
    population.run(o.births, o.target, |p| {
        progress(p.births(), p.best().fitness());
    });
    let best = population.best();
    let per_instance: Vec<InstanceFitness> = best.evaluation().per_instance().collect();
    let origin = Origin {
        source: "evolve".to_owned(),
        seed: o.seed,
        positions,
        births: population.births(),
        fitness: best.fitness(),
        per_instance: per_instance.clone(),
    };
    ControllerFile::new(origin, best.genome().clone())
        .save(out)
        .map_err(CommandError::SaveController)?;
    Ok(Evolved {
        births: population.births(),
        episodes: population.episodes(),
        overall: best.fitness(),
        per_instance,
    })
}

/// Runs `experiment` into `out` on the current rayon pool (its runs computed by `workers`),
/// with `runs` of each arm and `seed` in place of the file's if given; `progress` is
/// [`experiment::run_on`]'s.
pub fn run_experiment(
    experiment: Experiment,
    out: &Path,
    runs: Option<u32>,
    seed: Option<u64>,
    progress: &(dyn Fn(&experiment::ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<experiment::ExperimentSummary, CommandError> {
    let mut summaries = run_experiments(
        vec![(experiment, out.to_owned())],
        runs,
        seed,
        progress,
        workers,
    )?;
    Ok(summaries.remove(0))
}

/// [`run_experiment`] of several experiments, each into its own directory, their runs one
/// pool of jobs for `workers` ([`experiment::run_builtins_on`]); `progress` sees the totals over
/// all of them. Two experiments into one directory are refused before anything runs (the
/// directories made by then stay, empty).
pub fn run_experiments(
    experiments: Vec<(Experiment, PathBuf)>,
    runs: Option<u32>,
    seed: Option<u64>,
    progress: &(dyn Fn(&experiment::ExperimentProgress) + Sync),
    workers: &dyn Workers,
) -> Result<Vec<experiment::ExperimentSummary>, CommandError> {
    let mut ready: Vec<(Experiment, PathBuf)> = Vec::with_capacity(experiments.len());
    for (mut experiment, out) in experiments {
        if let Some(runs) = runs {
            experiment = experiment.with_runs(runs)?;
        }
        if let Some(seed) = seed {
            experiment = experiment.with_seed(seed);
        }
        ready.push((experiment, out));
    }
    // Directories are told apart as the file system sees them (a link, `a/../b`), so each
    // is made first; nothing runs until all are made and found distinct.
    let mut seen: Vec<(PathBuf, &str)> = Vec::with_capacity(ready.len());
    for (experiment, out) in &ready {
        let unmade = |source| CommandError::CreateDir {
            path: out.clone(),
            source,
        };
        std::fs::create_dir_all(out).map_err(unmade)?;
        let real = std::fs::canonicalize(out).map_err(unmade)?;
        if let Some((_, first)) = seen.iter().find(|(r, _)| *r == real) {
            return Err(CommandError::SameDir {
                path: out.clone(),
                first: (*first).to_owned(),
                second: experiment.origin().to_owned(),
            });
        }
        seen.push((real, experiment.origin()));
    }
    let jobs: Vec<(&Experiment, &Path)> = ready.iter().map(|(e, o)| (e, o.as_path())).collect();
    Ok(experiment::run_builtins_on(&jobs, progress, workers)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_network_simulated_side_by_side_gives_its_trials_one_at_a_time() {
        let world = World::new(&WorldParams::default()).unwrap();
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/fixtures/evolved.json");
        let network = Driver::load(Path::new(path)).unwrap();
        let constant = Driver::constant(10, 8).unwrap();
        let root = Seed::new(7);
        for driver in [network, constant] {
            for (k, range) in [(2, 0..1), (5, 0..3), (2, 0..4), (8, 5..14), (0, 1000..1030)] {
                let position = StartPosition::new(k).unwrap();
                let mut got = Vec::new();
                driver
                    .clone()
                    .trials(&world, position, root, range.clone(), |o| got.push(o));
                let mut alone = driver.clone();
                let want: Vec<Outcome> = range
                    .map(|i| crate::khepera::trial(&world, &mut alone, position, root.child(i)))
                    .collect();
                assert_eq!(got, want, "position {k}");
            }
        }
    }

    #[test]
    fn evaluate_gives_simulates_means_on_any_number_of_threads() {
        let world = World::new(&WorldParams::default()).unwrap();
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/fixtures/evolved.json");
        let evolved = ControllerFile::load(Path::new(path)).unwrap().genome;
        let mut other = evolved.clone();
        other.genes_mut()[3].weight += 0.5;
        let genomes = [evolved, other];
        let positions: Vec<StartPosition> =
            [7, 0, 4].map(|k| StartPosition::new(k).unwrap()).into();
        let (trials, seed) = (6, 11);
        let one = on_threads(Some(1), || {
            evaluate(&world, &genomes, &positions, (trials, seed), &|| {})
        });
        let two = on_threads(Some(2), || {
            evaluate(&world, &genomes, &positions, (trials, seed), &|| {})
        });
        let (one, two) = (one.unwrap().unwrap(), two.unwrap().unwrap());
        assert_eq!(one.len(), 6);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&one), bits(&two));
        for (g, genome) in genomes.iter().enumerate() {
            let driver = Driver::Network(Box::new(MirroredController::new(genome)));
            for (p, &position) in positions.iter().enumerate() {
                let s = simulate(&world, &driver, position, (trials, seed), &|| {}).unwrap();
                assert_eq!(
                    one[g * 3 + p].to_bits(),
                    s.mean.to_bits(),
                    "genome {g}, position {p}"
                );
            }
        }
        assert_ne!(one[0], one[3], "the changed weight changed the fitness");
        assert!(evaluate(&world, &genomes, &positions, (0, seed), &|| {}).is_err());
    }
}
