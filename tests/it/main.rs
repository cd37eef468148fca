//! The integration tests: one binary, a module per area.

mod experiment;
mod sim;
