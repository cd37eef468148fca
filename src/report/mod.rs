//! Reports: figures (SVG) drawn from traces and records.

pub mod figure;
pub mod table;
