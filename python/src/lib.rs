//! `islands._islands`: the library's commands, its simulator a step at a time and its
//! controllers, for the Python package `islands` (whose `__init__.py` wraps these).
//!
//! Every long call releases the GIL and runs on a thread of its own, while the calling thread
//! checks for signals: Ctrl-C sets a flag that the work's progress callbacks turn into an
//! unwind (a [`Cancelled`] payload, caught here), and the call raises `KeyboardInterrupt`.
//! Results are written atomically by the library, so an interrupted run leaves only whole
//! files, and resumes.

mod arrays;
mod vector;

use arrays::Numbers;
use islands::commands::{self, CommandError, Driver, EvolveOptions};
use islands::controller::{ControllerFile, Origin};
use islands::experiment::{self, Experiment, Local};
use islands::khepera::{Episode as Steps, Motors, SENSORS, StartPosition, World};
use islands::network::{Connection, Gene, Genome, MirroredController, Topology};
use islands::report::frame::{FRAMES_PER_SECOND, Filmed};
use islands::seed::Seed;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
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
pub(crate) fn py_error(e: CommandError) -> PyErr {
    let message = commands::message(&e);
    if e.is_io() {
        PyOSError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

pub(crate) fn invalid(message: String) -> PyErr {
    PyValueError::new_err(message)
}

pub(crate) fn position(k: i64) -> PyResult<StartPosition> {
    usize::try_from(k)
        .ok()
        .and_then(StartPosition::new)
        .ok_or_else(|| invalid(format!("'{k}' is not a starting position (0 to 8)")))
}

/// A list of starting positions, at least one, its argument `name` and the bad entry named
/// in its errors.
pub(crate) fn positions(name: &str, list: &[i64]) -> PyResult<Vec<StartPosition>> {
    if list.is_empty() {
        return Err(invalid(format!(
            "{name} []: must hold at least one position"
        )));
    }
    list.iter()
        .enumerate()
        .map(|(i, &k)| {
            position(k).map_err(|_| {
                invalid(format!(
                    "{name}[{i}] = {k}: must be a starting position (0 to 8)"
                ))
            })
        })
        .collect()
}

/// The motor commands of an action, each -10 to 10, else an error naming it as `name`.
pub(crate) fn motors(name: &str, left: i64, right: i64) -> PyResult<Motors> {
    // Beyond i32, as far out as i32 goes: refused all the same.
    let narrow = |v: i64| i32::try_from(v).unwrap_or(if v < 0 { i32::MIN } else { i32::MAX });
    Motors::checked(narrow(left), narrow(right))
        .map_err(|e| invalid(format!("{name} ({left}, {right}): {e}")))
}

/// The trial that `simulate(position, ..., trials=1, seed=seed)` runs, before its first step:
/// trial i of `simulate` draws from the seed's child i, and this is its trial 0.
pub(crate) fn new_steps(
    world: Arc<World>,
    position: StartPosition,
    seed: u64,
) -> Steps<Arc<World>> {
    Steps::new(world, position, Seed::new(seed).child(0))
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
pub(crate) struct PyWorld {
    pub(crate) world: Arc<World>,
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
    filmed: Filmed<Arc<World>>,
}

#[pymethods]
impl Episode {
    #[new]
    fn new(world: &PyWorld, position: i64, seed: u64) -> PyResult<Self> {
        let position = self::position(position)?;
        Ok(Episode {
            filmed: Filmed::new(new_steps(world.world.clone(), position, seed)),
        })
    }

    /// The 8 readings the next step answers (after the last: the final pose's, noiseless).
    fn sensors(&self) -> [u16; SENSORS] {
        *self.filmed.episode().sensors()
    }

    /// One step with two motor commands, left then right, each -10 to 10 (else
    /// `ValueError`, and nothing done); false, and nothing done, once the trial is over.
    fn step(&mut self, left: i64, right: i64) -> PyResult<bool> {
        Ok(self.filmed.step(motors("action", left, right)?))
    }

    #[getter]
    fn steps(&self) -> usize {
        self.filmed.episode().steps()
    }

    #[getter]
    fn done(&self) -> bool {
        self.filmed.episode().done()
    }

    /// The paper's fitness as the trial stands: (fitness, box displacement, robot-to-box
    /// distance), mm.
    fn outcome(&self) -> (f64, f64, f64) {
        let o = self.filmed.episode().outcome();
        (o.fitness, o.box_displacement, o.final_distance)
    }

    /// The robot's pose: x and y (mm, y downwards) and heading (radians).
    fn robot(&self) -> (f64, f64, f64) {
        let p = self.filmed.episode().robot();
        (p.x, p.y, p.alpha)
    }

    /// The box's centre, mm.
    fn box_centre(&self) -> (f64, f64) {
        self.filmed.episode().box_centre()
    }

    /// The frame of the trial as it stands: the corridor, the robot with its sensors shaded
    /// by their readings, the box, and the paths of both so far; an array of height x width
    /// x 3 bytes (RGB), of one size for every episode of a world.
    fn frame<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let frame = self.filmed.frame();
        let shape = (frame.height() as usize, frame.width() as usize, 3);
        numpy::ndarray::Array3::from_shape_vec(shape, frame.into_rgb())
            .expect("3 bytes a pixel")
            .into_pyarray(py)
    }
}

/// A network of the paper's kind, to drive the robot from Python: from a controller file,
/// or from arrays of its genes.
#[pyclass(module = "islands._islands")]
struct Controller {
    genome: Genome,
    network: MirroredController,
}

impl Controller {
    fn new(genome: Genome) -> Self {
        Controller {
            network: MirroredController::new(&genome),
            genome,
        }
    }
}

/// A topology from a dict of any of its fields (`hidden`, `recurrent`, `edge_inputs`,
/// `split_hidden`), the rest the paper's; the paper's for `None`.
fn topology(topology: Option<&Bound<'_, PyDict>>) -> PyResult<Topology> {
    let Some(dict) = topology else {
        return Ok(Topology::default());
    };
    let bad = |why: String| invalid(format!("topology {}: {why}", arrays::short_repr(dict)));
    let mut fields = serde_json::to_value(Topology::default()).expect("a topology serialises");
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| bad("its keys are names".into()))?;
        let value = if let Ok(flag) = value.cast::<pyo3::types::PyBool>() {
            serde_json::Value::Bool(flag.is_true())
        } else if let Ok(n) = value.extract::<usize>() {
            serde_json::Value::from(n)
        } else {
            return Err(bad(format!("{key}: must be a number or a bool")));
        };
        fields[key] = value;
    }
    let topology: Topology = serde_json::from_value(fields).map_err(|e| bad(e.to_string()))?;
    topology.validate().map_err(|e| bad(e.to_string()))?;
    Ok(topology)
}

/// A gene's name: the connection it weighs, as `from -> to`. Inputs 0 to 7 are the scaled
/// sensors in KSim's order, 8 to 13 the edge detectors; `(t-1)` marks a hidden node's value
/// at the previous step, `other` the other wheel's copy (split hidden nodes only).
fn gene_name(connection: Connection) -> String {
    match connection {
        Connection::HiddenBias(k) => format!("bias -> hidden {k}"),
        Connection::InputToHidden { input, hidden } => format!("input {input} -> hidden {hidden}"),
        Connection::Recurrent { from, to } => format!("hidden {from} (t-1) -> hidden {to}"),
        Connection::CrossRecurrent { from, to } => {
            format!("other hidden {from} (t-1) -> hidden {to}")
        }
        Connection::OutputBias => "bias -> output".to_owned(),
        Connection::HiddenToOutput(k) => format!("hidden {k} -> output"),
        Connection::CrossToOutput(k) => format!("other hidden {k} -> output"),
    }
}

/// Refuses a weight that is NaN or infinite, naming it as `name[index]`.
fn finite(name: &str, weights: &[f64]) -> PyResult<()> {
    match weights.iter().position(|w| !w.is_finite()) {
        Some(i) => Err(invalid(format!(
            "{name}[{i}] = {}: must be finite",
            weights[i]
        ))),
        None => Ok(()),
    }
}

#[pymethods]
impl Controller {
    /// The network of a controller file (from `evolve` or a run).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let file = ControllerFile::load(&path).map_err(|e| py_error(e.into()))?;
        Ok(Controller::new(file.genome))
    }

    /// The network of genes in the topology's order (`gene_names`): `weights`, one a gene
    /// (finite), and `present`, whether each gene is switched on (default: all).
    #[staticmethod]
    #[pyo3(signature = (weights, present=None, topology=None))]
    fn from_arrays(
        weights: &Bound<'_, PyAny>,
        present: Option<&Bound<'_, PyAny>>,
        topology: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let topology = self::topology(topology)?;
        let n = topology.gene_count();
        let want = format!("({n},): one a gene of the topology");
        let weights = arrays::array::<f64>("weights", weights, Numbers::Real, 1)?;
        let weights = weights.as_slice()?;
        if weights.len() != n {
            return Err(arrays::wrong_shape("weights", &[weights.len()], &want));
        }
        finite("weights", weights)?;
        let present = match present {
            None => vec![true; n],
            Some(p) => {
                let p = arrays::array::<bool>("present", p, Numbers::Truth, 1)?;
                if p.len()? != n {
                    return Err(arrays::wrong_shape("present", &[p.len()?], &want));
                }
                p.as_slice()?.to_vec()
            }
        };
        let genes = weights
            .iter()
            .zip(present)
            .map(|(&weight, present)| Gene { present, weight })
            .collect();
        let genome = Genome::new(topology, genes).map_err(|e| invalid(e.to_string()))?;
        Ok(Controller::new(genome))
    }

    /// The names of a topology's genes (the paper's by default), in the order of `weights`
    /// and `present`: each hidden node's bias, each hidden node's input weights (inputs 0 to
    /// 7 the sensors, 8 to 13 the edge detectors), each hidden node's recurrent weights,
    /// then the output's bias and its weights from the hidden nodes. One network drives
    /// both wheels: the right wheel's copy is fed the mirrored sensors.
    #[staticmethod]
    #[pyo3(signature = (topology=None))]
    fn gene_names(topology: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
        let topology = self::topology(topology)?;
        Ok((0..topology.gene_count())
            .map(|g| gene_name(topology.connection(g).expect("a gene of the topology")))
            .collect())
    }

    /// Every gene's weight, in the order of `gene_names` (an absent gene keeps its weight).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let weights: Vec<f64> = self.genome.genes().iter().map(|g| g.weight).collect();
        weights.into_pyarray(py)
    }

    /// Whether each gene is present, in the order of `gene_names`.
    #[getter]
    fn present<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let present: Vec<bool> = self.genome.genes().iter().map(|g| g.present).collect();
        present.into_pyarray(py)
    }

    /// The topology's fields (`hidden`, `recurrent`, `edge_inputs`, `split_hidden`).
    #[getter]
    fn topology<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.genome.topology();
        let dict = PyDict::new(py);
        dict.set_item("hidden", t.hidden)?;
        dict.set_item("recurrent", t.recurrent)?;
        dict.set_item("edge_inputs", t.edge_inputs)?;
        dict.set_item("split_hidden", t.split_hidden)?;
        Ok(dict)
    }

    /// Saves the network to a controller file (atomically), for `simulate`, `islands
    /// simulate` and `load`. Its origin says it was made in Python, with no run behind it.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        commands::check_writable_dir_of(&path).map_err(py_error)?;
        let origin = Origin {
            source: PYTHON_SOURCE.to_owned(),
            seed: 0,
            positions: Vec::new(),
            births: 0,
            fitness: 0.0,
            per_instance: Vec::new(),
        };
        ControllerFile::new(origin, self.genome.clone())
            .save(&path)
            .map_err(|e| py_error(CommandError::SaveController(e)))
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

/// The `source` of a controller file saved from Python. \[default\]
const PYTHON_SOURCE: &str = "python";

/// The genomes of `evaluate`: Controllers, or the rows of a 2-D array of the paper's
/// network's weights, every gene present.
fn genomes(genomes: &Bound<'_, PyAny>) -> PyResult<Vec<Genome>> {
    if let Ok(controllers) = genomes.extract::<Vec<PyRef<'_, Controller>>>() {
        return Ok(controllers.iter().map(|c| c.genome.clone()).collect());
    }
    let topology = Topology::default();
    let n = topology.gene_count();
    let weights = arrays::array::<f64>("genomes", genomes, Numbers::Real, 2).map_err(|e| {
        if e.is_instance_of::<PyTypeError>(genomes.py()) {
            PyTypeError::new_err(format!(
                "genomes {}: must be Controllers or an array of weights (genomes x {n})",
                arrays::short_repr(genomes)
            ))
        } else {
            e
        }
    })?;
    let weights = weights.as_array();
    if weights.shape()[1] != n {
        return Err(arrays::wrong_shape(
            "genomes",
            weights.shape(),
            &format!("(genomes, {n}): a row of weights a genome"),
        ));
    }
    weights
        .rows()
        .into_iter()
        .enumerate()
        .map(|(g, row)| {
            let row = row.to_vec();
            finite(&format!("genomes[{g}]"), &row)?;
            let genes = row
                .into_iter()
                .map(|weight| Gene {
                    present: true,
                    weight,
                })
                .collect();
            Genome::new(topology, genes).map_err(|e| invalid(e.to_string()))
        })
        .collect()
}

/// The fitness of every genome on every position (genomes x positions): each the mean of
/// `simulate` of the genome saved to a controller file, with the same trials and seed, in
/// the default world, a `World` or a world file's.
#[pyfunction]
#[pyo3(signature = (genomes, positions, trials, seed, world, threads))]
fn evaluate<'py>(
    py: Python<'py>,
    genomes: &Bound<'py, PyAny>,
    positions: Vec<i64>,
    trials: u64,
    seed: u64,
    world: Option<&Bound<'py, PyAny>>,
    threads: Option<u16>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let genomes = self::genomes(genomes)?;
    let positions = self::positions("positions", &positions)?;
    // A World as it is (built once, it saves the milliseconds of building one a call), or
    // a world file.
    let world = match world {
        None => Arc::new(self::world(None)?),
        Some(w) => match w.cast::<PyWorld>() {
            Ok(built) => built.get().world.clone(),
            Err(_) => Arc::new(self::world(Some(&w.extract::<PathBuf>()?))?),
        },
    };
    let fitness = interruptible(py, |check| {
        commands::on_threads(threads, || {
            commands::evaluate(&world, &genomes, &positions, (trials, seed), check)
        })
    })?
    .and_then(|f| f)
    .map_err(py_error)?;
    let shape = (genomes.len(), positions.len());
    Ok(numpy::ndarray::Array2::from_shape_vec(shape, fitness)
        .expect("a fitness a pair")
        .into_pyarray(py))
}

#[pymodule]
fn _islands(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FRAMES_PER_SECOND", FRAMES_PER_SECOND)?;
    m.add_function(wrap_pyfunction!(simulate_json, m)?)?;
    m.add_function(wrap_pyfunction!(evolve_json, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(results, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_class::<PyWorld>()?;
    m.add_class::<Episode>()?;
    m.add_class::<Controller>()?;
    m.add_class::<vector::Episodes>()?;
    Ok(())
}
