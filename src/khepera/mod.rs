//! The simulator: a Khepera robot, as the Khepera Simulator 2.0 (O. Michel, 1996) models it,
//! pushing a movable circular box up a corridor between two rough walls.
//!
//! It knows nothing of networks or evolution: a [`Controller`] is anything that turns 8
//! sensor readings into two motor commands, and a [`trial`] is a pure function of (world,
//! controller, starting position, seed).

mod bitmap;
mod params;
mod pushing;
pub mod reference;
pub mod robot;
mod rules;
pub mod sensors;
mod trial;
mod world;

pub use bitmap::{Bitmap, PIXEL, pixel_of};
pub use params::{ParamError, WallParams, WorldParams, rough_pattern};
pub use pushing::OVERLAP_TOLERANCE;
pub use robot::{Motors, PROBES, Pose, wrap as wrap_angle};
pub use sensors::SENSORS;
pub(crate) use trial::Lockstep;
pub use trial::{Constant, Controller, Episode, Outcome, STEPS, Trace, traced_trial, trial};
pub use world::{Brick, StartPosition, World};

/// The Khepera's radius: half its 55 mm diameter. \[ksim\]
pub const ROBOT_RADIUS: f64 = 27.5;

/// The robot starts facing up the corridor (towards small y). \[default\]
pub const START_HEADING: f64 = std::f64::consts::FRAC_PI_2;
