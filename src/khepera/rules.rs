//! The rules of a trial that have a fast implementation, behind one trait: the fast path
//! ([`Fast`], what a trial runs) and the plain rules it must reproduce bit for bit
//! ([`super::reference`]). Everything else a trial does is shared.

use super::bitmap::Bitmap;
use super::sensors::{self, Disc, Heading, SENSORS};
use crate::seed::Rng;

/// The rules with shortcuts that provably change no result: the 8 readings, the sine and
/// cosine of the kinematics, and the box's tests against the walls.
pub(crate) trait Rules {
    /// The readings for a robot at `heading`'s pose (whose sines and cosines the fast rules
    /// keep from step to step).
    fn read(
        b: &Bitmap,
        the_box: &Disc,
        heading: &mut Heading,
        rng: Option<&mut Rng>,
    ) -> [u16; SENSORS];
    /// `sin_cos(angle)` for the kinematics of a robot at `heading`'s pose.
    fn sin_cos(heading: &Heading, angle: f64) -> (f64, f64);
    fn wall_normal(b: &Bitmap, x: f64, y: f64, r: f64) -> Option<(f64, f64)>;
    fn disc_hits_wall(b: &Bitmap, x: f64, y: f64, r: f64) -> bool;
}

/// The fast rules: what [`super::trial()`] runs.
pub(crate) struct Fast;

impl Rules for Fast {
    #[inline(always)]
    fn read(
        b: &Bitmap,
        the_box: &Disc,
        heading: &mut Heading,
        rng: Option<&mut Rng>,
    ) -> [u16; SENSORS] {
        sensors::read_at(b, the_box, heading, rng)
    }
    #[inline(always)]
    fn sin_cos(heading: &Heading, angle: f64) -> (f64, f64) {
        heading.sin_cos(angle)
    }
    #[inline(always)]
    fn wall_normal(b: &Bitmap, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
        b.wall_normal(x, y, r)
    }
    #[inline(always)]
    fn disc_hits_wall(b: &Bitmap, x: f64, y: f64, r: f64) -> bool {
        b.disc_hits_wall(x, y, r)
    }
}
