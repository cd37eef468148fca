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
//!   [`khepera::Outcome`] (its fitness) and, on request, a [`khepera::Trace`].

pub mod calibrate;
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
