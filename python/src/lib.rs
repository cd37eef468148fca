//! `islands._islands`: the library's commands, its simulator a step at a time and its
//! controllers, for the Python package `islands` (whose `__init__.py` wraps these).
//!
//! Every long call releases the GIL and runs on a thread of its own, while the calling thread
//! checks for signals: Ctrl-C sets a flag that the work's progress callbacks turn into an
//! unwind (a [`Cancelled`] payload, caught here), and the call raises `KeyboardInterrupt`.
//! Results are written atomically by the library, so an interrupted run leaves only whole
//! files, and resumes.

use islands::commands::{self, CommandError, Driver, EvolveOptions};
use islands::controller::ControllerFile;
use islands::experiment::{self, Experiment, Local};
use islands::khepera::{Episode as Steps, Motors, SENSORS, StartPosition, World};
use islands::network::MirroredController;
use islands::seed::Seed;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// How often a long call looks for Ctrl-C. [default]
const POLL: Duration = Duration::from_millis(50);

/// The payload of the unwind that ends work interrupted by Ctrl-C.
struct Cancelled;

/// A command's error as the Python exception of its kind, with the command line's message:
/// `OSError` when the operating system refused a file or directory, else `ValueError`.
fn py_error(e: CommandError) -> PyErr {
    let message = commands::message(&e);
    if e.is_io() {
        PyOSError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

fn invalid(message: String) -> PyErr {
    PyValueError::new_err(message)
}

fn position(k: i64) -> PyResult<StartPosition> {
    usize::try_from(k)
        .ok()
        .and_then(StartPosition::new)
        .ok_or_else(|| invalid(format!("'{k}' is not a starting position (0 to 8)")))
}

fn world(path: Option<&Path>) -> PyResult<World> {
    commands::load_world(path).map_err(py_error)
}

/// Runs `work` on a thread of its own with the GIL released, checking for signals meanwhile.
/// `work` gets a check to call often: once a signal's handler has raised (Ctrl-C), the check
/// unwinds the work, and this returns the handler's exception.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&(dyn Fn() + Sync)) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let finished = (Mutex::new(false), Condvar::new());
    let check = || {
        if cancel.load(Ordering::Relaxed) {
            std::panic::resume_unwind(Box::new(Cancelled));
        }
    };
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&check)));
            *finished.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
            finished.1.notify_all();
            outcome
        });
        // Wait for the work with the GIL released, a poll at a time, and look for signals
        // between polls.
        let done = || {
            let flag = finished.0.lock().unwrap_or_else(|e| e.into_inner());
            let (flag, _) = finished
                .1
                .wait_timeout_while(flag, POLL, |done| !*done)
                .unwrap_or_else(|e| e.into_inner());
            *flag
        };
        let mut interrupted = None;
        while !py.detach(done) {
            if interrupted.is_none()
                && let Err(e) = py.check_signals()
            {
                cancel.store(true, Ordering::Relaxed);
                interrupted = Some(e);
            }
        }
        let outcome = worker.join().expect("the work's panics are caught");
        match (interrupted, outcome) {
            (Some(e), _) => Err(e),
            (None, Ok(value)) => Ok(value),
            (None, Err(panic)) => std::panic::resume_unwind(panic),
        }
    })
}

/// Trials of a constant drive or of a controller file, summarised: the JSON object that
/// `islands simulate --json` prints for the same arguments.
#[pyfunction]
#[pyo3(signature = (position, constant=None, controller=None, trials=100, seed=1, world=None))]
fn simulate_json(
    py: Python<'_>,
    position: i64,
    constant: Option<(i32, i32)>,
    controller: Option<PathBuf>,
    trials: u64,
    seed: u64,
    world: Option<PathBuf>,
) -> PyResult<String> {
    let position = self::position(position)?;
    let world = self::world(world.as_deref())?;
    let driver = match (constant, controller) {
        (Some((l, r)), None) => Driver::constant(l, r),
        (None, Some(path)) => Driver::load(&path),
        _ => {
            return Err(invalid(
                "give constant=(left, right) or controller=PATH, one of them".to_owned(),
            ));
        }
    }
    .map_err(py_error)?;
    let summary = interruptible(py, |check| {
        commands::simulate(&world, &driver, position, (trials, seed), check)
    })?
    .map_err(py_error)?;
    Ok(serde_json::to_string(&summary).expect("a summary serialises"))
}

/// Evolves a controller, saves it to `out` and returns what `islands evolve` prints (JSON).
#[pyfunction]
#[pyo3(signature = (out, positions, population, births, target, seed, threads, world, quiet))]
#[allow(clippy::too_many_arguments)]
fn evolve_json(
    py: Python<'_>,
    out: PathBuf,
    positions: Vec<i64>,
    population: usize,
    births: u64,
    target: f64,
    seed: u64,
    threads: Option<u16>,
    world: Option<PathBuf>,
    quiet: bool,
) -> PyResult<String> {
    let positions = positions
        .iter()
        .map(|&k| self::position(k).map(StartPosition::index))
        .collect::<PyResult<Vec<usize>>>()?;
    let world = self::world(world.as_deref())?;
    let options = EvolveOptions {
        positions,
        population,
        births,
        target,
        seed,
    };
    let evolved = interruptible(py, |check| {
        commands::on_threads(threads, || {
            commands::evolve(world, &options, &out, &mut |done, best| {
                check();
                if !quiet && done.is_multiple_of(100) {
                    eprint!("\r{done}/{births} births, best {best:.1}   ");
                }
            })
        })
    });
    if !quiet {
        eprintln!();
    }
    let evolved = evolved?.and_then(|e| e).map_err(py_error)?;
    Ok(serde_json::to_string(&evolved).expect("a summary serialises"))
}

/// Runs an experiment file into `out` (finished runs kept), reports it, and returns the
/// report's Markdown.
#[pyfunction]
#[pyo3(signature = (experiment, out, runs, seed, threads, quiet))]
fn run(
    py: Python<'_>,
    experiment: Option<PathBuf>,
    out: PathBuf,
    runs: Option<u32>,
    seed: Option<u64>,
    threads: Option<u16>,
    quiet: bool,
) -> PyResult<String> {
    let experiment = match experiment {
        Some(path) => Experiment::load(&path).map_err(|e| py_error(e.into()))?,
        None => Experiment::table1(),
    };
    let summary = interruptible(py, |check| {
        commands::on_threads(threads, || {
            let progress = |p: &experiment::ExperimentProgress| {
                check();
                if !quiet && p.births.is_multiple_of(500) {
                    eprint!(
                        "\rruns {}/{} ({} reused), {}/{} births   ",
                        p.runs_done, p.runs_to_run, p.runs_reused, p.births, p.max_births
                    );
                }
            };
            commands::run_experiment(experiment, &out, runs, seed, &progress, &Local)
        })
    });
    if !quiet {
        eprintln!();
    }
    summary?.and_then(|s| s).map_err(py_error)?;
    report(py, out)
}

/// Writes a results directory's report (its tables and figures) and returns its Markdown.
#[pyfunction]
fn report(py: Python<'_>, dir: PathBuf) -> PyResult<String> {
    let report = py
        .detach(|| islands::report::write_report(&dir))
        .map_err(|e| py_error(e.into()))?;
    Ok(report.markdown)
}

/// One row per (arm, run, position) of a results directory's finished runs: (arm, run,
/// position, fitness, trials, protocol, births, episodes, final episodes).
type Row = (String, u32, usize, f64, u32, String, u64, u64, u64);

/// The final fitness of every finished run on every position.
#[pyfunction]
fn results(py: Python<'_>, dir: PathBuf) -> PyResult<Vec<Row>> {
    let results = py
        .detach(|| experiment::read_results(&dir))
        .map_err(|e| py_error(e.into()))?;
    let mut rows = Vec::new();
    for arm in &results.arms {
        for r in &arm.records {
            for p in &r.final_per_instance {
                rows.push((
                    arm.name.clone(),
                    r.run,
                    p.instance,
                    p.fitness,
                    p.trials,
                    r.protocol.name().to_owned(),
                    r.births,
                    r.episodes,
                    r.final_episodes,
                ));
            }
        }
    }
    Ok(rows)
}

/// A world, built once (its bitmap and clearance map take milliseconds) for many episodes.
#[pyclass(module = "islands._islands", name = "World", frozen)]
struct PyWorld {
    world: Arc<World>,
}

#[pymethods]
impl PyWorld {
    /// The default world, or a world file's (TOML).
    #[new]
    #[pyo3(signature = (path=None))]
    fn new(path: Option<PathBuf>) -> PyResult<Self> {
        Ok(PyWorld {
            world: Arc::new(self::world(path.as_deref())?),
        })
    }
}

/// A trial a step at a time: the very trial that `simulate(position, ..., trials=1,
/// seed=seed)` runs, driven from Python.
#[pyclass(module = "islands._islands")]
struct Episode {
    steps: Steps<Arc<World>>,
}

#[pymethods]
impl Episode {
    #[new]
    fn new(world: &PyWorld, position: i64, seed: u64) -> PyResult<Self> {
        let position = self::position(position)?;
        // Trial i of `simulate` draws from the seed's child i; this is its trial 0.
        let steps = Steps::new(world.world.clone(), position, Seed::new(seed).child(0));
        Ok(Episode { steps })
    }

    /// The 8 readings the next step answers (after the last: the final pose's, noiseless).
    fn sensors(&self) -> [u16; SENSORS] {
        *self.steps.sensors()
    }

    /// One step with two motor commands, left then right, each held to -10..10; false, and
    /// nothing done, once the trial is over.
    fn step(&mut self, left: i32, right: i32) -> bool {
        self.steps.step(Motors::new(left, right))
    }

    #[getter]
    fn steps(&self) -> usize {
        self.steps.steps()
    }

    #[getter]
    fn done(&self) -> bool {
        self.steps.done()
    }

    /// The paper's fitness as the trial stands: (fitness, box displacement, robot-to-box
    /// distance), mm.
    fn outcome(&self) -> (f64, f64, f64) {
        let o = self.steps.outcome();
        (o.fitness, o.box_displacement, o.final_distance)
    }

    /// The robot's pose: x and y (mm, y downwards) and heading (radians).
    fn robot(&self) -> (f64, f64, f64) {
        let p = self.steps.robot();
        (p.x, p.y, p.alpha)
    }

    /// The box's centre, mm.
    fn box_centre(&self) -> (f64, f64) {
        self.steps.box_centre()
    }
}

/// An evolved network, to drive the robot from Python.
#[pyclass(module = "islands._islands")]
struct Controller {
    network: MirroredController,
}

#[pymethods]
impl Controller {
    /// The network of a controller file (from `evolve` or a run).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let file = ControllerFile::load(&path).map_err(|e| py_error(e.into()))?;
        Ok(Controller {
            network: MirroredController::new(&file.genome),
        })
    }

    /// Forget the recurrent state, before a new trial.
    fn reset(&mut self) {
        self.network.reset();
    }

    /// The motor commands (left, right) for 8 sensor readings, each held to 0..1023.
    fn act(&mut self, observation: Vec<f64>) -> PyResult<(i32, i32)> {
        let readings: [f64; SENSORS] = observation.try_into().map_err(|o: Vec<f64>| {
            invalid(format!("an observation has 8 readings, not {}", o.len()))
        })?;
        if let Some(bad) = readings.iter().find(|v| !v.is_finite()) {
            return Err(invalid(format!("a reading of {bad} is not a number")));
        }
        let sensors = readings.map(|v| v.clamp(0.0, 1023.0) as u16);
        Ok(self.network.step(&sensors))
    }
}

#[pymodule]
fn _islands(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate_json, m)?)?;
    m.add_function(wrap_pyfunction!(evolve_json, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(results, m)?)?;
    m.add_class::<PyWorld>()?;
    m.add_class::<Episode>()?;
    m.add_class::<Controller>()?;
    Ok(())
}
