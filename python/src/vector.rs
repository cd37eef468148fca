//! The native vector environment's episodes: many trials stepped in one call, in parallel on
//! the worker threads and with the GIL released, numpy arrays in and out. Each episode is
//! the one [`Episode`](crate::Episode) of the same position and seed would be, whatever the
//! threads: its randomness is its own generator's.

use crate::arrays::{self, Numbers};
use crate::{PyWorld, invalid, motors, new_steps, py_error};
use islands::commands;
use islands::khepera::{Episode as Steps, Motors, Outcome, Pose, SENSORS, StartPosition, World};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::Arc;

/// Episodes a worker thread takes at a time: about 5 microseconds of steps, so that handing
/// work out costs little beside it. \[default\]
const EPISODES_PER_TASK: usize = 16;

/// Fewer episodes than this are stepped on the calling thread: waking the worker threads
/// and waiting for them costs 10 to 30 microseconds, some 50 episodes' steps on a second
/// core (measured on 2 cores). \[default\]
const PARALLEL_EPISODES: usize = 128;

/// What one call does to an episode.
#[derive(Clone, Copy)]
enum Move {
    /// Nothing.
    Stay,
    /// Start it afresh, its noise drawn from this seed (as `Episode(world, position, seed)`).
    Start(u64),
    /// A step with these motor commands.
    Step(Motors),
}

/// One episode's state after a call.
struct Row {
    sensors: [u16; SENSORS],
    reward: f64,
    done: bool,
    outcome: Outcome,
    robot: Pose,
    the_box: (f64, f64),
    steps: usize,
}

/// Every episode's state after a call, as numpy arrays: the 8 readings (float32, N x 8),
/// the step's reward, whether the episode is over, the paper's fitness, the box's
/// displacement, the robot-to-box distance, the robot's pose (N x 3), the box's centre
/// (N x 2) and the steps taken.
type State<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i64>>,
);

/// Many trials, each from its own starting position, stepped together.
#[pyclass(module = "islands._islands")]
pub struct Episodes {
    world: Arc<World>,
    positions: Vec<StartPosition>,
    episodes: Vec<Steps<Arc<World>>>,
    /// Each episode's fitness before its next step, counted from 0 at its start: the base of
    /// the step's reward.
    fitness: Vec<f64>,
    /// The worker threads, if not the global pool's.
    pool: Option<rayon::ThreadPool>,
}

#[pymethods]
impl Episodes {
    /// One episode per starting position (0 to 8), each at seed 0 until reset; `threads`
    /// worker threads (default: the global pool's, one per core).
    #[new]
    #[pyo3(signature = (world, positions, threads=None))]
    fn new(world: &PyWorld, positions: Vec<i64>, threads: Option<u16>) -> PyResult<Self> {
        let positions = crate::positions("position", &positions)?;
        let pool = threads
            .map(commands::thread_pool)
            .transpose()
            .map_err(py_error)?;
        let world = world.world.clone();
        let episodes = positions
            .iter()
            .map(|&p| new_steps(world.clone(), p, 0))
            .collect();
        Ok(Episodes {
            fitness: vec![0.0; positions.len()],
            world,
            positions,
            episodes,
            pool,
        })
    }

    fn __len__(&self) -> usize {
        self.episodes.len()
    }

    /// The threads the steps run on: the calling thread alone below
    /// [`PARALLEL_EPISODES`] episodes, else the worker threads.
    #[getter]
    fn threads(&self) -> usize {
        match &self.pool {
            _ if self.episodes.len() < PARALLEL_EPISODES => 1,
            Some(pool) => pool.current_num_threads(),
            None => rayon::current_num_threads(),
        }
    }

    /// Starts the episodes `starts` names afresh, each (index, seed) as
    /// `Episode(world, position, seed)`, the others left as they are; returns every
    /// episode's state.
    fn reset<'py>(&mut self, py: Python<'py>, starts: Vec<(usize, u64)>) -> PyResult<State<'py>> {
        let moves = self.moves(vec![Move::Stay; self.episodes.len()], &starts)?;
        Ok(self.run(py, &moves))
    }

    /// A step of every episode with its row of `actions` (N x 2 integers: left, right,
    /// each -10 to 10), but the episodes `starts` names, which start afresh instead (as in
    /// `reset`, for Gymnasium's next-step autoreset); returns every episode's state. Nothing
    /// is done unless every action is good.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        starts: Vec<(usize, u64)>,
    ) -> PyResult<State<'py>> {
        let n = self.episodes.len();
        let actions = arrays::array::<i64>("actions", actions, Numbers::Whole, 2)?;
        let actions = actions.as_array();
        if actions.shape() != [n, 2] {
            return Err(arrays::wrong_shape(
                "actions",
                actions.shape(),
                &format!("({n}, 2): a row (left, right) an environment"),
            ));
        }
        let moves = actions
            .rows()
            .into_iter()
            .enumerate()
            .map(|(i, row)| motors(&format!("actions[{i}]"), row[0], row[1]).map(Move::Step))
            .collect::<PyResult<Vec<Move>>>()?;
        let moves = self.moves(moves, &starts)?;
        Ok(self.run(py, &moves))
    }
}

impl Episodes {
    /// `moves` with the episodes `starts` names started afresh instead.
    fn moves(&self, mut moves: Vec<Move>, starts: &[(usize, u64)]) -> PyResult<Vec<Move>> {
        for &(i, seed) in starts {
            let slot = moves.get_mut(i).ok_or_else(|| {
                invalid(format!(
                    "episode {i}: there are {} episodes",
                    self.episodes.len()
                ))
            })?;
            *slot = Move::Start(seed);
        }
        Ok(moves)
    }

    /// Does `moves` to the episodes, in parallel with the GIL released, and returns their
    /// states.
    fn run<'py>(&mut self, py: Python<'py>, moves: &[Move]) -> State<'py> {
        let Episodes {
            world,
            positions,
            episodes,
            fitness,
            pool,
        } = self;
        let rows: Vec<Row> = py.detach(|| {
            if episodes.len() < PARALLEL_EPISODES {
                return episodes
                    .iter_mut()
                    .zip(fitness.iter_mut())
                    .zip(positions.iter().zip(moves))
                    .map(|((e, f), (&p, &m))| advance(world, e, f, p, m))
                    .collect();
            }
            let mut work = || {
                episodes
                    .par_iter_mut()
                    .zip(fitness.par_iter_mut())
                    .zip(positions.par_iter().zip(moves.par_iter()))
                    .with_min_len(EPISODES_PER_TASK)
                    .map(|((e, f), (&p, &m))| advance(world, e, f, p, m))
                    .collect()
            };
            match pool {
                Some(pool) => pool.install(work),
                None => work(),
            }
        });
        state(py, &rows)
    }
}

/// Does `m` to an episode from `position`, whose fitness before its next step is `fitness`,
/// and returns its state.
fn advance(
    world: &Arc<World>,
    episode: &mut Steps<Arc<World>>,
    fitness: &mut f64,
    position: StartPosition,
    m: Move,
) -> Row {
    let mut reward = 0.0;
    match m {
        Move::Stay => {}
        Move::Start(seed) => {
            *episode = new_steps(world.clone(), position, seed);
            *fitness = 0.0;
        }
        Move::Step(motors) => {
            if episode.step(motors) {
                let now = episode.outcome().fitness;
                reward = now - *fitness;
                *fitness = now;
            }
        }
    }
    Row {
        sensors: *episode.sensors(),
        reward,
        done: episode.done(),
        outcome: episode.outcome(),
        robot: episode.robot(),
        the_box: episode.box_centre(),
        steps: episode.steps(),
    }
}

/// The rows as numpy arrays.
fn state<'py>(py: Python<'py>, rows: &[Row]) -> State<'py> {
    let n = rows.len();
    let column = |f: fn(&Row) -> f64| rows.iter().map(f).collect::<Array1<f64>>();
    let table = |width: usize, values: Vec<f64>| {
        Array2::from_shape_vec((n, width), values).expect("a row of `width` values each")
    };
    let sensors: Vec<f32> = rows.iter().flat_map(|r| r.sensors.map(f32::from)).collect();
    let sensors = Array2::from_shape_vec((n, SENSORS), sensors).expect("8 readings each");
    (
        sensors.into_pyarray(py),
        column(|r| r.reward).into_pyarray(py),
        rows.iter()
            .map(|r| r.done)
            .collect::<Array1<bool>>()
            .into_pyarray(py),
        column(|r| r.outcome.fitness).into_pyarray(py),
        column(|r| r.outcome.box_displacement).into_pyarray(py),
        column(|r| r.outcome.final_distance).into_pyarray(py),
        table(
            3,
            rows.iter()
                .flat_map(|r| [r.robot.x, r.robot.y, r.robot.alpha])
                .collect(),
        )
        .into_pyarray(py),
        table(
            2,
            rows.iter()
                .flat_map(|r| [r.the_box.0, r.the_box.1])
                .collect(),
        )
        .into_pyarray(py),
        rows.iter()
            .map(|r| r.steps as i64)
            .collect::<Array1<i64>>()
            .into_pyarray(py),
    )
}
