//! What a trial keeps of a robot's heading from step to step: [`Heading`], the heading's sine
//! and cosine and KSim's of each sensor's direction, each computed when a sensor first needs
//! it, and on x86-64 each direction's samples placed for the vector path ([`Placements`]).
//!
//! All of it is a function of the heading's bits alone: [`Heading::at`] keeps it while the
//! heading keeps its bits and forgets it when the heading turns.

use super::ksim::{POSES, SENSORS};
#[cfg(target_arch = "x86_64")]
use crate::khepera::bitmap::PIXEL;
use crate::khepera::robot::{Pose, wrap};
use crate::math::sin_cos;
#[cfg(test)]
use crate::seed::Rng;
#[cfg(test)]
use rand::RngExt;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// The cosine and sine of each sensor's direction relative to the robot's, for the
/// angle-sum identities of the shortcuts (which only bound where samples can land).
pub(super) const TURNS: [(f64, f64); SENSORS] = [
    (0.0, 1.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (1.0, 0.0),
    (1.0, 0.0),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (0.0, -1.0),
    (-1.0, 0.0),
    (-1.0, 0.0),
];

/// A robot's pose with the cosines and sines a step of the sensors needs: of the heading,
/// and KSim's of each sensor's direction (of the normalised angle `alpha + a_k`), each
/// computed when a sensor first needs it. Sensors 2 and 3 look along the heading itself;
/// 6 and 7 share one direction.
///
/// A trial keeps one from step to step ([`Heading::at`]): they are functions of the heading
/// alone, and a robot that drives straight keeps its heading bit for bit.
#[derive(Clone, Debug)]
pub(in crate::khepera) struct Heading {
    pub(super) pose: Pose,
    pub(super) sin_a: f64,
    pub(super) cos_a: f64,
    directions: [Option<(f64, f64)>; 5],
    /// Each direction's samples placed, for the vector path.
    #[cfg(target_arch = "x86_64")]
    pub(super) placements: Placements,
}

/// Which of [`Heading`]'s cached directions each sensor uses; `None`: the heading's own.
pub(super) const DIRECTION: [Option<usize>; SENSORS] = [
    Some(0),
    Some(1),
    None,
    None,
    Some(2),
    Some(3),
    Some(4),
    Some(4),
];

impl Heading {
    pub(in crate::khepera) fn new(pose: Pose) -> Self {
        let (sin_a, cos_a) = sin_cos(pose.alpha);
        Heading {
            pose,
            sin_a,
            cos_a,
            directions: [None; 5],
            #[cfg(target_arch = "x86_64")]
            placements: Placements::default(),
        }
    }

    /// The robot now at `pose`: its sines and cosines kept if its heading has the same bits,
    /// else worked out afresh.
    #[inline(always)]
    pub(in crate::khepera) fn at(&mut self, pose: Pose) {
        let turned = pose.alpha.to_bits() != self.pose.alpha.to_bits();
        self.pose = pose;
        if turned {
            (self.sin_a, self.cos_a) = sin_cos(pose.alpha);
            self.directions = [None; 5];
            #[cfg(target_arch = "x86_64")]
            self.placements.clear();
        }
    }

    /// The robot's pose.
    pub(in crate::khepera) fn pose(&self) -> Pose {
        self.pose
    }

    /// `sin_cos(angle)`: the heading's own when `angle` has its bits.
    #[inline(always)]
    pub(in crate::khepera) fn sin_cos(&self, angle: f64) -> (f64, f64) {
        if angle.to_bits() == self.pose.alpha.to_bits() {
            (self.sin_a, self.cos_a)
        } else {
            sin_cos(angle)
        }
    }

    /// (cosine, sine) of sensor `k`'s direction by the angle-sum identities ([`TURNS`]) from
    /// the heading's own: within about 3e-15 of KSim's (see `avx2::IDENTITY_MARGIN`), not
    /// always bit for bit.
    #[inline(always)]
    pub(super) fn turned(&self, k: usize) -> (f64, f64) {
        let (tc, ts) = TURNS[k];
        (
            self.cos_a * tc - self.sin_a * ts,
            self.sin_a * tc + self.cos_a * ts,
        )
    }

    /// (sine, cosine) of sensor `k`'s direction, exactly as KSim computes them.
    #[inline(always)]
    pub(super) fn direction(&mut self, k: usize) -> (f64, f64) {
        let alpha = self.pose.alpha;
        match DIRECTION[k] {
            // alpha + 0 is alpha itself, already normalised by the kinematics.
            None if (-PI..=PI).contains(&alpha) => (self.sin_a, self.cos_a),
            None => sin_cos(wrap(alpha)),
            Some(d) => *self.directions[d].get_or_insert_with(|| sin_cos(wrap(alpha + POSES[k].2))),
        }
    }
}

/// One direction's 16 samples (the 15, and the first again) placed as KSim places them,
/// relative to the sensor's pixel, for `avx2::hits`: each sample's offset (du, dv) is
/// [`Direction::sample_pixel`]'s, truncated toward zero.
///
/// [`Direction::sample_pixel`]: super::scalar::Direction::sample_pixel
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Placed {
    /// The sample pixel's centre relative to the sensor pixel's corner, mm:
    /// `(du + 0.5) * PIXEL` and `(dv + 0.5) * PIXEL`. Pixels are 2 mm, so these and
    /// the corner's `px * PIXEL` are whole numbers of mm and their sum is exact: it is
    /// the pixel's `(i + 0.5) * PIXEL`, bit for bit.
    pub(super) centre_x: [f64; 16],
    pub(super) centre_y: [f64; 16],
    /// The sample's bit in the framed bitmap relative to the sensor pixel's:
    /// `dv * FRAMED_BITS + du`.
    pub(super) bit: [i32; 16],
}

// [`Placed`]'s centres add exactly only for pixels of a power of two in mm.
#[cfg(target_arch = "x86_64")]
const _: () = assert!(PIXEL == 2.0);

/// The samples of each of a heading's 6 directions (sensors 2 and 3 look along the
/// heading; see [`DIRECTION`]), each placed when a sensor first needs it.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Debug, Default)]
pub(super) struct Placements {
    pub(super) slots: [Placed; 6],
    /// Bit `d`: slot `d` is placed.
    pub(super) ready: u8,
}

#[cfg(target_arch = "x86_64")]
impl Placements {
    /// Forget every placement (the heading has turned).
    pub(super) fn clear(&mut self) {
        self.ready = 0;
    }
}

/// The slot of [`Placements`] for sensor `k`'s direction.
#[cfg(target_arch = "x86_64")]
pub(super) const fn slot(k: usize) -> usize {
    match DIRECTION[k] {
        Some(d) => d,
        None => 5,
    }
}

/// Heading `n` of a test: any heading, and every fourth a multiple of pi/8, where samples'
/// offsets land on whole pixels and truncation is at its most delicate.
#[cfg(test)]
pub(super) fn test_heading(rng: &mut Rng, n: usize) -> f64 {
    if n.is_multiple_of(4) {
        f64::from(rng.random_range(-8..=8)) * PI / 8.0
    } else {
        rng.random_range(-PI..=PI)
    }
}
