//! The integration tests: one binary, a module per area.

mod cli;
mod contract;
mod experiment;
mod fuzz;
mod golden;
mod ksim;
mod sim;
mod snapshot;
mod tasks;
