//! The integration tests: one binary, a module per area.

mod cli;
mod experiment;
mod ksim;
mod sim;
