//! # islands
//!
//! Island-based evolutionary learning of neural robot controllers, after Spronck,
//! Sprinkhuizen-Kuyper and Postma, "Island-based evolutionary learning".
//!
//! The principal types:
//!
//! - [`seed::Seed`]: the tree of seeds every random draw is derived from.
//! - [`khepera::World`]: the simulated Khepera robot, its corridor and the movable box,
//!   built from validated [`khepera::WorldParams`].
//! - [`khepera::Controller`]: anything that turns 8 sensor readings into two motor commands.
//! - [`khepera::trial`]: one episode of 100 steps from a starting position, giving an
//!   [`khepera::Outcome`] (its fitness) and, on request, a [`khepera::Trace`];
//!   [`khepera::Episode`], the same trial a step at a time.
//! - [`evolve::Task`]: what the evolutionary algorithm learns; the box-pushing task
//!   ([`task::BoxPushing`]) is one.
//! - [`commands`]: what the command line's commands do, as library calls.
//!
//! # Your own task
//!
//! The EA knows nothing of robots: anything with instances and a fitness per episode will
//! do. Here a network's output bias should be near 1 on one instance and near 0.5 on the
//! other, seen through noise drawn from the episode's seed:
//!
//! ```
//! use islands::evolve::{EaParams, Population, Task};
//! use islands::network::{Connection, Genome, Topology};
//! use islands::seed::{RngExt, Seed};
//!
//! struct Bias;
//!
//! impl Task for Bias {
//!     fn instances(&self) -> usize {
//!         2
//!     }
//!     fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64 {
//!         let gene = genome.topology().gene(Connection::OutputBias).unwrap();
//!         let noise: f64 = seed.rng().random_range(-0.01..0.01);
//!         let want = [1.0, 0.5][instance];
//!         -(genome.genes()[gene].effective() + noise - want).abs()
//!     }
//! }
//!
//! let params = EaParams::default();
//! let mut population =
//!     Population::random(&Bias, &params, Topology::default(), &[0, 1], 20, 0, Seed::new(1))
//!         .unwrap();
//! let before = population.best().fitness();
//! population.run(300, f64::INFINITY, |_| {});
//! assert!(population.best().fitness() > before);
//! ```
//!
//! To run whole experiments on it (arms, protocols, a results directory that resumes, a
//! report), name it in the experiment file (`task = "bias"`, `instances = 2`) and run it with
//! [`experiment::run_task`].

pub mod calibrate;
pub mod commands;
pub mod controller;
pub mod evolve;
pub mod experiment;
pub mod files;
pub mod khepera;
pub mod math;
pub mod network;
pub mod param;
pub mod protocol;
pub mod report;
pub mod seed;
pub mod stats;
pub mod task;
