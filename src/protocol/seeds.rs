//! The children of a run's seed, by number: each population and each fresh evaluation of a
//! run draws from its own (the module's docs list them, `R/0` to `R/8`).
//!
//! A number names one use for good: renumbering one changes every run it seeds, and the
//! golden digests with them.

pub(super) const STANDARD: u64 = 0;
pub(super) const ISLAND: u64 = 1;
pub(super) const HOP: u64 = 2;
pub(super) const MERGED: u64 = 3;
pub(super) const SEED_PHASE: u64 = 4;
pub(super) const RANDOM: u64 = 5;
pub(super) const FINAL: u64 = 6;
pub(super) const CHAMPION: u64 = 7;
pub(super) const PROBE: u64 = 8;
