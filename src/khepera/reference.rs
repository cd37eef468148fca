//! The simulator's plain rules, without any of the shortcuts that make the fast path fast:
//! the reference the fast path must reproduce bit for bit, for tests and benchmarks (slow by
//! design).
//!
//! Only the rules that have shortcuts have a plain version here: the 8 readings (every sample
//! of every ray, in KSim's order), the kinematics' sine and cosine (computed every step) and
//! the box's tests against the walls (every pixel under the disc). Kinematics, the robot's
//! collisions and the pushing rule are shared: a trial here runs the same code as
//! [`super::trial()`], with these rules in place of the fast ones.

use super::bitmap::{Bitmap, NORMAL_UNDEFINED, PIXEL, pixel_centre};
use super::robot::Pose;
use super::rules::Rules;
use super::sensors::{Disc, Heading, SENSORS, noisy};
use super::trial::{Controller, Outcome, Trace, run};
use super::world::{StartPosition, World};
use crate::math::hypot;
use crate::seed::{Rng, Seed};

/// The noiseless sum of sensor `k`'s three rays by KSim's rule written out, every sample of
/// every ray tested: [`super::sensors::plain_reading`].
pub use super::sensors::plain_reading as reading;

/// All 8 readings, every ray cast, with KSim's noise when a generator is given (drawn in the
/// same order as the fast path draws it).
pub fn read(
    bitmap: &Bitmap,
    the_box: &Disc,
    pose: Pose,
    mut rng: Option<&mut Rng>,
) -> [u16; SENSORS] {
    std::array::from_fn(|k| noisy(reading(bitmap, the_box, pose, k), rng.as_deref_mut()))
}

/// The wall pixels whose centres lie strictly inside the disc, pixel by pixel (outside the
/// world everything is wall): their count and the sums of their centres' coordinates, mm.
fn wall_pixels(bitmap: &Bitmap, x: f64, y: f64, r: f64) -> (u32, f64, f64) {
    let span = |v: f64| {
        (
            ((v - r) / PIXEL).floor() as i32,
            ((v + r) / PIXEL).floor() as i32,
        )
    };
    let ((i0, i1), (j0, j1)) = (span(x), span(y));
    let (mut n, mut sx, mut sy) = (0, 0.0, 0.0);
    for j in j0..=j1 {
        for i in i0..=i1 {
            let (cx, cy) = pixel_centre(i, j);
            if (cx - x).powi(2) + (cy - y).powi(2) < r * r && bitmap.occupied(i, j) {
                (n, sx, sy) = (n + 1, sx + cx, sy + cy);
            }
        }
    }
    (n, sx, sy)
}

/// Whether some wall pixel's centre lies strictly inside the disc.
pub fn disc_hits_wall(bitmap: &Bitmap, x: f64, y: f64, r: f64) -> bool {
    wall_pixels(bitmap, x, y, r).0 > 0
}

/// The unit vector from the centroid of the wall pixels inside the disc to its centre, or
/// `None` if there are none or the centroid is the centre.
pub fn wall_normal(bitmap: &Bitmap, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
    let (n, sx, sy) = wall_pixels(bitmap, x, y, r);
    if n == 0 {
        return None;
    }
    let (dx, dy) = (x - sx / f64::from(n), y - sy / f64::from(n));
    let len = hypot(dx, dy);
    (len > NORMAL_UNDEFINED).then(|| (dx / len, dy / len))
}

/// The plain rules, for [`run`].
pub(super) struct Plain;

impl Rules for Plain {
    fn read(
        b: &Bitmap,
        the_box: &Disc,
        heading: &mut Heading,
        rng: Option<&mut Rng>,
    ) -> [u16; SENSORS] {
        read(b, the_box, heading.pose(), rng)
    }
    fn sin_cos(_: &Heading, angle: f64) -> (f64, f64) {
        crate::math::sin_cos(angle)
    }
    fn wall_normal(b: &Bitmap, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
        wall_normal(b, x, y, r)
    }
    fn disc_hits_wall(b: &Bitmap, x: f64, y: f64, r: f64) -> bool {
        disc_hits_wall(b, x, y, r)
    }
}

/// One trial by the plain rules, every step recorded: what [`super::traced_trial`] gives, bit
/// for bit, for the same arguments.
pub fn trial<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    position: StartPosition,
    seed: Seed,
) -> (Outcome, Trace) {
    let mut trace = Trace::default();
    let outcome = run::<C, Plain>(world, controller, position, seed, Some(&mut trace));
    (outcome, trace)
}
