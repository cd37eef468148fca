//! The controller: a layered recurrent network over connection genes, driving both wheels
//! through mirror symmetry (SPEC 8), and the canonical form of its genome (SPEC 9).
//!
//! This module knows nothing of the simulator or of evolution. A [`Genome`] is a flat array
//! of connection genes laid out by its [`Topology`]; a [`MirroredController`] compiles it into
//! dense weight arrays once and then turns 8 sensor readings into two motor commands per step
//! without allocating.
//!
//! # Exactness of the canonical form
//!
//! Negating or permuting hidden nodes must leave the motor commands *exactly* unchanged, not
//! just up to rounding, so that a canonical genome is the same controller. Two things make
//! that hold in floating point:
//!
//! - Every sum whose terms are indexed by hidden nodes (a hidden node's recurrent inputs, the
//!   output's inputs) is taken by `symmetric_sum`: the terms are sorted by value, then added
//!   pairwise from both ends. The result depends only on the multiset of terms, so permuting
//!   hidden nodes cannot change it; and negating every term negates it exactly, because the
//!   sorted order of the negated terms is the reverse of the original and the pairing is
//!   palindromic.
//! - Sums over inputs are taken in the fixed input order, which relabelling never changes.
//!
//! IEEE round-to-nearest is symmetric, so `fl(-a - b) = -fl(a + b)` and `(-a) * b = -(a * b)`
//! exactly. The only asymmetry is the sign of a zero sum (`x + -x` is `+0` either way); a
//! signed zero only ever reaches another sum, a product or the motor's steps (where `-0.0`
//! and `0.0` are one activation), none of which lets it change a non-zero value, so the motor
//! commands agree exactly.
//!
//! # Non-finite values
//!
//! Linear recurrent units can grow geometrically. The rule, applied at every step:
//!
//! - a hidden value is clamped to `[-HIDDEN_LIMIT, HIDDEN_LIMIT]` before it is used or stored
//!   as recurrent state, and a NaN hidden value (only possible when `inf - inf` arises from
//!   astronomically large weights) becomes 0, both as output and as state. So the recurrent
//!   state is always finite, and an absent connection (effective weight 0) contributes
//!   exactly nothing, never `0 * inf = NaN`;
//! - the output's sigmoid maps an activation of `+inf` to +10 and `-inf` to -10 (its limits),
//!   and a NaN activation drives the motor at 0.
//!
//! Both rules commute with negation, so they keep the canonical form exact.

mod canonical;
mod controller;
mod genome;
mod inputs;
mod lanes;
mod motor;
mod topology;

pub use canonical::{Relabelling, genotype_distance};
pub use controller::MirroredController;
pub use genome::{Gene, Genome, GenomeError};
pub use inputs::{MIRROR, SENSOR_MAX};
pub use lanes::{HIDDEN_LIMIT, LANES};
pub use motor::MOTOR_MAX;
pub use topology::{
    Connection, DEFAULT_HIDDEN, EDGE_PAIRS, MAX_HIDDEN, Node, SENSORS, Topology, TopologyError,
};
