//! The command line: arguments parsed into checked types, and each command run.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use islands::files::{read_text, write_atomic};
use islands::khepera::{Constant, Motors, StartPosition, World, WorldParams, traced_trial, trial};
use islands::report::figure::{Panel, trajectories_svg};
use islands::seed::Seed;
use islands::stats::Summary;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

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
    /// Draw the corridor and a controller's trajectories from starting positions, as SVG.
    Draw(DrawArgs),
}

#[derive(Args)]
struct WorldArg {
    /// A world file (TOML) to use in place of the default world.
    #[arg(long, value_name = "FILE")]
    world: Option<PathBuf>,
}

#[derive(Args)]
struct SimulateArgs {
    /// The starting position, 0 to 8.
    #[arg(long, value_name = "K", value_parser = parse_position)]
    position: StartPosition,
    /// Drive at constant motor commands LEFT,RIGHT, each in -10..10.
    #[arg(long, value_name = "L,R", value_parser = parse_motors, allow_hyphen_values = true)]
    constant: Motors,
    /// The number of trials.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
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
struct DrawArgs {
    /// The SVG file to write.
    #[arg(long, value_name = "FILE.svg")]
    out: PathBuf,
    /// Drive at constant motor commands LEFT,RIGHT, each in -10..10.
    #[arg(long, value_name = "L,R", value_parser = parse_motors, allow_hyphen_values = true, default_value = "10,10")]
    constant: Motors,
    /// The starting positions to draw, comma-separated.
    #[arg(long, value_name = "LIST", value_parser = parse_position, value_delimiter = ',', default_value = "0,1,2,3,4,5,6,7,8")]
    positions: Vec<StartPosition>,
    /// The seed of the simulator's noise.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    world: WorldArg,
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
        let n: i32 = v
            .trim()
            .parse()
            .map_err(|_| format!("'{v}' is not a whole number"))?;
        if n.abs() > Motors::MAX {
            return Err(format!("speed {n} is outside -10..10"));
        }
        Ok(n)
    };
    Ok(Motors::new(speed(l)?, speed(r)?))
}

impl WorldArg {
    /// The world to simulate: the default, or the file's, validated.
    fn load(&self) -> Result<World> {
        let params = match &self.world {
            None => WorldParams::default(),
            Some(path) => load_world_params(path)?,
        };
        let world = World::new(&params).map_err(|e| match &self.world {
            Some(path) => anyhow::anyhow!("{}: {e}", path.display()),
            None => anyhow::anyhow!("the default world: {e}"),
        })?;
        Ok(world)
    }
}

fn load_world_params(path: &Path) -> Result<WorldParams> {
    let text = read_text(path)?;
    WorldParams::from_toml(&text).map_err(|e| toml_error(path, &text, &e))
}

/// A TOML error on one line: the file, the line and what is wrong.
fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> anyhow::Error {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    let message = e.message().replace('\n', " ");
    match line {
        Some(n) => anyhow::anyhow!("{}: line {n}: {}", path.display(), message.trim()),
        None => anyhow::anyhow!("{}: {}", path.display(), message.trim()),
    }
}

impl Cli {
    pub fn run(self) -> Result<()> {
        match self.command {
            Command::Simulate(a) => simulate(a),
            Command::Draw(a) => draw(a),
        }
    }
}

#[derive(serde::Serialize)]
struct SimulateReport {
    position: usize,
    trials: u64,
    mean: f64,
    sd: f64,
    min: f64,
    max: f64,
    box_displacement_mean: f64,
}

fn simulate(a: SimulateArgs) -> Result<()> {
    let world = a.world.load()?;
    let root = Seed::new(a.seed);
    let outcomes: Vec<_> = (0..a.trials)
        .into_par_iter()
        .map(|i| trial(&world, &mut Constant(a.constant), a.position, root.child(i)))
        .collect();
    let fitness: Vec<f64> = outcomes.iter().map(|o| o.fitness).collect();
    let boxes: Vec<f64> = outcomes.iter().map(|o| o.box_displacement).collect();
    let (Some(f), Some(b)) = (Summary::of(&fitness), Summary::of(&boxes)) else {
        bail!("no trials were run");
    };
    let report = SimulateReport {
        position: a.position.index(),
        trials: a.trials,
        mean: f.mean,
        sd: f.sd,
        min: f.min,
        max: f.max,
        box_displacement_mean: b.mean,
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "position {}, {} trials of ({}, {}): fitness mean {:.2}, sd {:.2}, min {:.2}, max {:.2}; box displacement mean {:.2} mm",
            report.position,
            report.trials,
            a.constant.left,
            a.constant.right,
            report.mean,
            report.sd,
            report.min,
            report.max,
            report.box_displacement_mean
        );
    }
    Ok(())
}

fn draw(a: DrawArgs) -> Result<()> {
    let world = a.world.load()?;
    let root = Seed::new(a.seed);
    let panels: Vec<Panel> = a
        .positions
        .iter()
        .map(|&position| {
            let mut c = Constant(a.constant);
            let (outcome, trace) = traced_trial(
                &world,
                &mut c,
                position,
                root.child(position.index() as u64),
            );
            Panel {
                position,
                outcome,
                trace,
            }
        })
        .collect();
    let title = format!(
        "constant ({}, {}), seed {}",
        a.constant.left, a.constant.right, a.seed
    );
    let svg = trajectories_svg(&world, &title, &panels);
    write_atomic(&a.out, svg.as_bytes()).context("cannot write the drawing")?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
