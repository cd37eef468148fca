//! The Khepera's 8 infrared proximity sensors, as KSim models them (SPEC 4).
//!
//! Each sensor casts 3 rays of 5 sample points; a ray is worth the value of its first
//! occupied sample, a reading is the sum of the 3 rays with KSim's noise on top. A sample is
//! occupied when its pixel is wall, or when the pixel's centre lies inside the box.
//!
//! The rule is written out once, every sample tested ([`plain_reading`]); a trial reads by
//! the scalar path or, on x86-64 with AVX2, by the vector path, which skip only samples that
//! provably cannot hit and give the rule's sums bit for bit.

#[cfg(target_arch = "x86_64")]
mod avx2;
mod heading;
mod ksim;
mod noise;
mod readings;
mod scalar;

pub(super) use heading::Heading;
pub use ksim::{Disc, MAX_READING, SENSORS, fan, plain_reading};
pub(super) use noise::noisy;
#[cfg(target_arch = "x86_64")]
pub(super) use noise::noisy_lanes;
pub(super) use readings::read_at;
#[cfg(target_arch = "x86_64")]
pub(super) use readings::sums_at;
pub use readings::{read, read_scalar};
