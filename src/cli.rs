//! The command line: arguments parsed into checked types, and each command run.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use islands::calibrate::{self as calibration, Plan};
use islands::commands::{self, Driver, EvolveOptions, MAX_SIMULATED_TRIALS, on_threads};
use islands::evolve::PAPER_TARGET_FITNESS;
use islands::experiment::{self, Experiment, Workers};
use islands::files::write_atomic;
use islands::khepera::{Motors, StartPosition, World};
use islands::report::frame::animation;
use islands::report::trajectories::{Panel, trajectories_svg};
use islands::report::write_report;
use islands::seed::Seed;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Standard output was closed by its reader (`islands ... | head -1`): the program ends
/// quietly, with success, as other command-line tools do.
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed")]
pub struct ClosedPipe;

/// Write data to standard output. A closed pipe is [`ClosedPipe`]; any other failure (a full
/// disk) is an error naming standard output.
fn emit(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(ClosedPipe.into()),
        Err(e) => Err(anyhow::anyhow!("standard output: {e}")),
    }
}

/// A note for the person at the terminal, on standard error; lost if that is closed.
fn note(text: std::fmt::Arguments) {
    let _ = writeln!(std::io::stderr(), "{text}");
}

/// The most generations of a calibration. \[default\]
const MAX_GENERATIONS: i64 = 1_000;

#[derive(Parser)]
#[command(
    name = "islands",
    version,
    about = "Island-based evolutionary learning of neural controllers for a simulated Khepera robot"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run trials of a controller from one starting position and summarise their fitness.
    Simulate(SimulateArgs),
    /// Draw the corridor and a controller's trajectories from starting positions, as SVG, or
    /// their trials a step a frame, as an animated GIF.
    Draw(DrawArgs),
    /// Evolve a controller on starting positions with the paper's algorithm.
    Evolve(EvolveArgs),
    /// Run every run of an experiment file into a results directory, then report.
    Run(RunArgs),
    /// Report a results directory: Table 1 beside the paper's, and the figures.
    Report(ReportArgs),
    /// Run the paper's two protocols (standard and islands) and report Table 1.
    Reproduce(ReproduceArgs),
    /// Search the world's unpublished parameters to fit the paper's columns A and B (the standard arm).
    Calibrate(CalibrateArgs),
}

#[derive(Args)]
struct CalibrateArgs {
    /// Standard runs per candidate world, at least 16 (to estimate column B).
    #[arg(long, value_name = "N", default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..))]
    runs: u32,
    /// CMA-ES generations of 11 candidates each (its default population for 12 parameters), each generation's runs computed together, at most 1000. A search begun in --out is
    /// replayed and goes on to this many.
    #[arg(long, value_name = "N", default_value_t = 12, value_parser = clap::value_parser!(u32).range(1..=MAX_GENERATIONS))]
    generations: u32,
    /// The search's seed, and its runs'.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// The search's directory; finished candidates in it are kept.
    #[arg(long, value_name = "DIR", default_value = "results/calibration")]
    out: PathBuf,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// How an experiment runs.
#[derive(Args)]
struct RunOptions {
    /// Runs of each arm, in place of the file's.
    #[arg(long, value_name = "N")]
    runs: Option<u32>,
    /// The experiment's seed, in place of the file's.
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct RunArgs {
    /// The experiment file (TOML), such as experiments/table1.toml; several files run as one
    /// pool of runs, each into its own directory.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// The results directory (default: results/ and the file's name). Finished runs in it
    /// are kept, and only the missing ones run. With several files, the directory that holds
    /// each one's, named after the file.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    options: RunOptions,
}

#[derive(Args)]
struct ReportArgs {
    /// A results directory written by `run` or `reproduce`.
    dir: PathBuf,
}

#[derive(Args)]
struct ReproduceArgs {
    /// The results directory.
    #[arg(long, value_name = "DIR", default_value = "results/table1")]
    out: PathBuf,
    #[command(flatten)]
    options: RunOptions,
}

#[derive(Args)]
struct WorldArg {
    /// A world file (TOML) to use in place of the default world.
    #[arg(long, value_name = "FILE")]
    world: Option<PathBuf>,
}

/// What drives the robot: constant speeds or a controller file.
#[derive(Args)]
struct DriverArgs {
    /// Drive at constant motor commands LEFT,RIGHT, each in -10..10.
    #[arg(long, value_name = "L,R", value_parser = parse_motors, allow_hyphen_values = true)]
    constant: Option<Motors>,
    /// Drive with the network of a controller file (from `evolve` or `run`).
    #[arg(long, value_name = "FILE", conflicts_with = "constant")]
    controller: Option<PathBuf>,
}

#[derive(Args)]
struct SimulateArgs {
    /// The starting position, 0 to 8.
    #[arg(long, value_name = "K", value_parser = parse_position)]
    position: StartPosition,
    #[command(flatten)]
    driver: DriverArgs,
    /// The number of trials, 1 to 10^10 (summarised as they run, in constant memory).
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=MAX_SIMULATED_TRIALS))]
    trials: u64,
    /// The seed of the simulator's noise.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    world: WorldArg,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
#[group(id = "drawn", required = true, multiple = true, args = ["out", "gif"])]
struct DrawArgs {
    /// The SVG file to write.
    #[arg(long, value_name = "FILE.svg")]
    out: Option<PathBuf>,
    /// An animated GIF to write: each position's trial, one after another, a frame a step.
    #[arg(long, value_name = "FILE.gif")]
    gif: Option<PathBuf>,
    /// What drives the robot; constant 10,10 if neither is given.
    #[command(flatten)]
    driver: DriverArgs,
    /// The starting positions to draw, comma-separated.
    #[arg(long, value_name = "LIST", value_parser = parse_position, value_delimiter = ',', default_value = "0,1,2,3,4,5,6,7,8")]
    positions: Vec<StartPosition>,
    /// The seed of the simulator's noise.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    world: WorldArg,
}

#[derive(Args)]
struct EvolveArgs {
    /// The starting positions to evolve on: a list and ranges, such as 5, 2,5,6 or 0-8.
    #[arg(long, value_name = "LIST", value_parser = parse_position_list, default_value = "0-8")]
    positions: PositionList,
    /// Individuals in the population. [paper: 90]
    #[arg(long, value_name = "N", default_value_t = 90)]
    population: usize,
    /// Births before the run stops, at most 10^8. [paper: 4410]
    #[arg(long, value_name = "N", default_value_t = 4410, value_parser = clap::value_parser!(u64).range(..=islands::protocol::MAX_BIRTHS))]
    births: u64,
    /// The run stops once its best individual's fitness exceeds this. [paper: 325]
    #[arg(long, value_name = "F", default_value_t = PAPER_TARGET_FITNESS)]
    target: f64,
    /// The run's seed.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Where to save the best controller (a controller file, JSON).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    #[command(flatten)]
    world: WorldArg,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Starting positions, as given (`commands::evolve` counts each once).
#[derive(Clone, Debug)]
struct PositionList(Vec<usize>);

fn parse_position_list(s: &str) -> Result<PositionList, String> {
    let mut positions = Vec::new();
    for part in s.split(',') {
        let part = part.trim();
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (parse_position(a)?, parse_position(b)?),
            None => {
                let p = parse_position(part)?;
                (p, p)
            }
        };
        if a > b {
            return Err(format!("'{part}' is an empty range"));
        }
        positions.extend(a.index()..=b.index());
    }
    Ok(PositionList(positions))
}

fn parse_position(s: &str) -> Result<StartPosition, String> {
    s.trim()
        .parse::<usize>()
        .ok()
        .and_then(StartPosition::new)
        .ok_or_else(|| format!("'{s}' is not a starting position (0 to 8)"))
}

fn parse_motors(s: &str) -> Result<Motors, String> {
    let speeds: Vec<&str> = s.split(',').collect();
    let [l, r] = speeds[..] else {
        return Err(format!("'{s}' is not LEFT,RIGHT"));
    };
    let speed = |v: &str| -> Result<i32, String> {
        v.trim()
            .parse()
            .map_err(|_| format!("'{v}' is not a whole number"))
    };
    Motors::checked(speed(l)?, speed(r)?)
}

impl DriverArgs {
    /// The driver and a label for it; `fallback` when neither option is given.
    fn load(&self, fallback: Option<Motors>) -> Result<(Driver, String)> {
        if let Some(path) = &self.controller {
            let label = format!("controller {}", path.display());
            return Ok((Driver::load(path)?, label));
        }
        let Some(m) = self.constant.or(fallback) else {
            bail!("give --constant L,R or --controller FILE");
        };
        let label = format!("constant ({}, {})", m.left, m.right);
        Ok((Driver::constant(m.left, m.right)?, label))
    }
}

impl WorldArg {
    /// The world to simulate: the default, or the file's, validated.
    fn load(&self) -> Result<World> {
        Ok(commands::load_world(self.world.as_deref())?)
    }
}

impl Cli {
    /// Worker threads the command asks for, if it takes `--threads`: what a worker rank of
    /// an MPI job runs on.
    #[cfg(feature = "mpi")]
    pub fn threads(&self) -> Option<u16> {
        match &self.command {
            Command::Run(a) => a.options.threads,
            Command::Reproduce(a) => a.options.threads,
            Command::Calibrate(a) => a.threads,
            Command::Evolve(a) => a.threads,
            Command::Simulate(_) | Command::Draw(_) | Command::Report(_) => None,
        }
    }

    /// Runs the command; experiments' runs are computed by `workers`.
    pub fn run(self, workers: &dyn Workers) -> Result<()> {
        match self.command {
            Command::Simulate(a) => simulate(a),
            Command::Draw(a) => draw(a),
            Command::Evolve(a) => evolve(a),
            Command::Run(a) => {
                let mut experiments = Vec::with_capacity(a.files.len());
                for file in &a.files {
                    let named = || Path::new(file.file_stem().unwrap_or_default()).to_owned();
                    let out = match &a.out {
                        Some(dir) if a.files.len() == 1 => dir.clone(),
                        Some(dir) => dir.join(named()),
                        None => Path::new("results").join(named()),
                    };
                    experiments.push((Experiment::load(file)?, out));
                }
                run_experiments(experiments, &a.options, workers)
            }
            Command::Report(a) => report(&a.dir),
            Command::Reproduce(a) => {
                run_experiments(vec![(Experiment::table1(), a.out)], &a.options, workers)
            }
            Command::Calibrate(a) => calibrate(a, workers),
        }
    }
}

fn simulate(a: SimulateArgs) -> Result<()> {
    let world = a.world.load()?;
    let (driver, label) = a.driver.load(None)?;
    let report = commands::simulate(&world, &driver, a.position, (a.trials, a.seed), &|| {})?;
    if a.json {
        emit(&format!("{}\n", serde_json::to_string(&report)?))
    } else {
        emit(&format!(
            "position {}, {} trials of {label}: fitness mean {:.2}, sd {:.2}, min {:.2}, max {:.2}; box displacement mean {:.2} mm\n",
            report.position,
            report.trials,
            report.mean,
            report.sd,
            report.min,
            report.max,
            report.box_displacement_mean
        ))
    }
}

fn draw(a: DrawArgs) -> Result<()> {
    let world = a.world.load()?;
    if a.out.is_some() && a.out == a.gif {
        bail!("--out and --gif name the same file");
    }
    for path in a.out.iter().chain(&a.gif) {
        commands::check_writable_dir_of(path)?;
    }
    let (mut driver, label) = a.driver.load(Some(Motors::new(10, 10)))?;
    let seed = Seed::new(a.seed);
    // Both made before either is written.
    let mut files = Vec::new();
    if let Some(out) = &a.out {
        let panels = Panel::traced(&world, &mut driver, a.positions.iter().copied(), seed);
        let title = format!("{label}, seed {}", a.seed);
        let svg = trajectories_svg(&world, &title, &panels);
        files.push((out, svg.into_bytes(), "the drawing"));
    }
    if let Some(gif) = &a.gif {
        let frames = animation(&world, &mut driver, a.positions.iter().copied(), seed)
            .context("cannot encode the animation")?;
        files.push((gif, frames, "the animation"));
    }
    for (path, bytes, what) in files {
        write_atomic(path, &bytes).with_context(|| format!("cannot write {what}"))?;
        note(format_args!("wrote {}", path.display()));
    }
    Ok(())
}

fn evolve(a: EvolveArgs) -> Result<()> {
    let world = a.world.load()?;
    let options = EvolveOptions {
        positions: a.positions.0,
        population: a.population,
        births: a.births,
        target: a.target,
        seed: a.seed,
    };
    let bar = progress_bar(a.quiet, a.births, "{pos}/{len} births, eta {eta} {msg}");
    let evolved = on_threads(a.threads, || {
        commands::evolve(world, &options, &a.out, &mut |births, best| {
            bar.set_position(births);
            bar.set_message(format!("best {best:.1}"));
        })
    })??;
    bar.finish_and_clear();
    emit(&format!("{}\n", serde_json::to_string(&evolved)?))
}

/// A progress bar on stderr drawn by `template` after `{elapsed_precise} [{bar:40}] `, hidden
/// with `quiet` (and by indicatif when stderr is no terminal).
fn progress_bar(quiet: bool, length: u64, template: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(length);
    bar.set_style(
        ProgressStyle::with_template(&format!("{{elapsed_precise}} [{{bar:40}}] {template}"))
            .expect("the templates are valid")
            .progress_chars("=> "),
    );
    bar
}

fn calibrate(a: CalibrateArgs, workers: &dyn Workers) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create the directory", a.out.display()))?;
    let plan = Plan {
        runs: a.runs,
        generations: a.generations,
        seed: a.seed,
    };
    let bar = progress_bar(
        a.quiet,
        u64::from(a.generations),
        "{pos}/{len} generations, eta {eta} {msg}",
    );
    let started = Instant::now();
    let (result, stopped) = on_threads(a.threads, || {
        let progress = |generation, p: &experiment::ExperimentProgress| {
            bar.set_position(u64::from(generation));
            bar.set_message(format!(
                "generation {generation}: runs {}/{}, {}/{} births",
                p.runs_done, p.runs_to_run, p.births, p.max_births
            ));
        };
        calibration::calibrate(&plan, &a.out, &progress, workers)
    })??;
    bar.finish_and_clear();
    let markdown = calibration::markdown(&result);
    write_atomic(&a.out.join("calibration.md"), markdown.as_bytes())?;
    if let Some(reasons) = stopped {
        note(format_args!("CMA-ES stopped early: {reasons}"));
    }
    note(format_args!(
        "{} candidates in {:.1} s; the best world is {}",
        result.candidates.len(),
        started.elapsed().as_secs_f64(),
        a.out.join("best-world.toml").display()
    ));
    emit(&markdown)
}

/// Run experiments, each into its directory and all their runs as one pool, with the
/// command line's overrides, then report each.
fn run_experiments(
    experiments: Vec<(Experiment, PathBuf)>,
    o: &RunOptions,
    workers: &dyn Workers,
) -> Result<()> {
    let dirs: Vec<PathBuf> = experiments.iter().map(|(_, d)| d.clone()).collect();
    let bar = progress_bar(o.quiet, 1, "{percent}% of births, eta {eta} {msg}");
    let started = Instant::now();
    let summaries = on_threads(o.threads, || {
        let progress = |p: &experiment::ExperimentProgress| {
            bar.set_length(p.max_births.max(1));
            bar.set_position(p.births);
            bar.set_message(format!(
                "runs {}/{} ({} reused), {} episodes",
                p.runs_done, p.runs_to_run, p.runs_reused, p.episodes
            ));
        };
        commands::run_experiments(experiments, o.runs, o.seed, &progress, workers)
    })??;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let (run, reused, episodes) = summaries.iter().fold((0, 0, 0), |t, s| {
        (t.0 + s.runs_run, t.1 + s.runs_reused, t.2 + s.episodes)
    });
    note(format_args!(
        "{run} runs run, {reused} reused: {episodes} episodes in {seconds:.1} s, {:.0} episodes/s",
        episodes as f64 / seconds.max(1e-9)
    ));
    for dir in &dirs {
        report(dir)?;
    }
    Ok(())
}

/// Table 1 and the figures of a results directory: files in it, the table on stdout.
fn report(dir: &Path) -> Result<()> {
    let report = write_report(dir)?;
    for path in &report.written {
        note(format_args!("wrote {}", path.display()));
    }
    emit(&report.markdown)
}
