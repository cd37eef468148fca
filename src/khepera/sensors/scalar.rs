//! The scalar path: one sensor's noiseless sum ([`raw_reading`]) with the shortcuts that skip
//! the samples that provably cannot hit (walls by the clearance map, the box by its distance
//! in the sample frame), and the bounds they rest on, which the vector path takes too; a
//! sample placed by a [`Direction`], KSim's truncation without the saturation of `as`.
//!
//! Its sums are the plain rule's ([`plain_reading`]) bit for bit.

use super::heading::Heading;
use super::ksim::{Disc, POSES, RAYS, plain_reading, sample_pixel};
use crate::khepera::bitmap::{Bitmap, PIXEL, pixel_of};

/// Each ray's bounding rectangle in the sample frame, pixels: (sx min, sx max, sy min, sy max).
const RAY_BOUNDS: [(f64, f64, f64, f64); 3] = [
    (-9.0, -2.0, 2.0, 20.0),
    (0.0, 0.0, 6.0, 29.0),
    (2.0, 9.0, 2.0, 20.0),
];

/// A sensor's direction as KSim places its samples by it: a cosine and a sine, each known to
/// be at most 1 in size (as every finite heading's are), so that a sample's offset, at most
/// 2 x 128 pixels for offsets of the table's type (`i8`), is far inside `i32`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Direction {
    pub(super) c: f64,
    pub(super) s: f64,
}

impl Direction {
    /// `None` for a cosine or sine beyond 1 in size, or NaN (which no finite heading gives).
    #[inline(always)]
    pub(super) fn new(c: f64, s: f64) -> Option<Self> {
        (c.abs() <= 1.0 && s.abs() <= 1.0).then_some(Direction { c, s })
    }

    /// [`sample_pixel`] of a table sample, the same pixel in fewer instructions: the offsets
    /// are in range, so they are truncated by the machine's conversion alone, without the
    /// saturation and the NaN test of Rust's `as` (which are a sixth of a robot-step's time
    /// in the sensors' samples).
    #[inline(always)]
    fn sample_pixel(self, px: i32, py: i32, sx: i8, sy: i8) -> (i32, i32) {
        let (sx, sy) = (f64::from(sx), f64::from(sy));
        let (u, v) = (sy * self.c + sx * self.s, sx * self.c - sy * self.s);
        // SAFETY: |c|, |s| <= 1 (`new`) and |sx|, |sy| <= 128 (i8), so u and v are finite and
        // at most 256 in size: representable in i32, which is all that
        // `to_int_unchecked` asks (it truncates toward zero, as `as` does).
        unsafe {
            (
                px.wrapping_add(u.to_int_unchecked::<i32>()),
                py.wrapping_add(v.to_int_unchecked::<i32>()),
            )
        }
    }
}

/// For each sample, the smallest clearance (see [`Bitmap::clearance`]) at which it cannot
/// land on a wall. From the sensor's pixel, the sample's pixel lies at most
/// floor(|(sx, sy)|) pixels away along either axis (rotation keeps the length, truncating
/// the offset toward zero only shortens it), so a wall that near must be at least that near.
const fn wall_free_at(sx: i8, sy: i8) -> u8 {
    // The floor of the Euclidean length, by integer search (const fn has no sqrt).
    let sq = (sx as i32) * (sx as i32) + (sy as i32) * (sy as i32);
    let mut n = 0;
    while (n + 1) * (n + 1) <= sq {
        n += 1;
    }
    (n + 1) as u8
}

const fn wall_free_table() -> [[u8; 5]; 3] {
    let mut t = [[0; 5]; 3];
    let mut r = 0;
    while r < 3 {
        let mut k = 0;
        while k < 5 {
            t[r][k] = wall_free_at(RAYS[r][k].0, RAYS[r][k].1);
            k += 1;
        }
        r += 1;
    }
    t
}

/// [`wall_free_at`] of every sample.
const WALL_FREE: [[u8; 5]; 3] = wall_free_table();

/// Each ray's samples lie within a radius of a centre point, in the sample frame, pixels:
/// (centre sx, centre sy, radius). A sample's pixel and the centre's (both found by
/// [`sample_pixel`]) each lie within one pixel of their exact points along either axis, so a
/// ray whose centre's pixel has a clearance of at least the radius plus two can meet no
/// wall: this is what skips the rays pointing away from a wall.
const RAY_FANS: [(f64, f64, f64); 3] = [(-5.5, 11.0, 9.7), (0.0, 17.5, 11.5), (5.5, 11.0, 9.7)];

/// The fan of samples in the sample frame: how far out from the sensor its centre lies, and
/// a radius that holds every sample, pixels. The farthest sample, (0, 29), lies 14.5 pixels
/// from (0, 14.5); every other lies nearer.
pub(super) const FAN: (f64, f64) = (14.5, 14.5);

/// From a sensor's pixel, every sample's pixel lies within 29 pixels along either axis (the
/// farthest sample is 29 pixels out; truncating its offset only shortens it), so a sensor
/// whose clearance (see [`Bitmap::clearance`]) is beyond this sees no wall.
pub(super) const WALL_REACH: u8 = 29;

/// A sample's pixel centre lies within this many pixels of the sample's exact point: along
/// either axis its pixel is the exact point truncated toward zero (within one pixel of it),
/// and the centre is half a pixel on, so within 1.5 pixels along each axis (plus a margin
/// for the shortcuts' direction, which the identities give within 1e-15 of KSim's). A sample
/// farther than the box's radius plus this from its centre cannot see the box.
pub(super) const CENTRE_SLACK: f64 = 1.5 * std::f64::consts::SQRT_2 + 1e-9;

/// The noiseless sum of sensor `k`'s three rays, for a robot at `heading`'s pose.
///
/// The result is exactly KSim's rule (`InitSensors`, `IRSensorDistanceValue`): the sensor's
/// position truncated to whole mm and halved to a pixel, its direction `alpha + a_k`
/// normalised and its cosine and sine taken of that angle, each sample placed by
/// [`sample_pixel`]. The tests in it only skip samples that provably cannot hit: samples
/// nearer to the sensor than the walls' clearance test no wall pixel, and samples far from
/// the box (measured in the sample frame, where the table's offsets are exact) test no box.
///
/// This is the scalar path; `avx2::sums` does the same for all 8 sensors at once.
#[inline(always)]
pub(super) fn raw_reading(bitmap: &Bitmap, the_box: &Disc, heading: &mut Heading, k: usize) -> u32 {
    let (pose, sin_a, cos_a) = (heading.pose, heading.sin_a, heading.cos_a);
    let (xi, yi, _) = POSES[k];
    let xs = pose.x - yi * sin_a + xi * cos_a;
    let ys = pose.y - yi * cos_a - xi * sin_a;
    let (px, py) = pixel_of(xs, ys);
    // The sensor's direction by the angle-sum identities, for the shortcuts' bounds only.
    let (c, s) = heading.turned(k);
    let (fx, fy) = (f64::from(px), f64::from(py));
    // The box's centre in the sample frame, pixels: the inverse of the sample rotation.
    let (dx, dy) = (the_box.x / PIXEL - fx, the_box.y / PIXEL - fy);
    let (box_sx, box_sy) = (dx * s + dy * c, dx * c - dy * s);
    let box_reach = the_box.r / PIXEL + CENTRE_SLACK;
    let clearance = bitmap.clearance(px, py);
    let box_near_fan = box_sx.powi(2) + (box_sy - FAN.0).powi(2) < (box_reach + FAN.1).powi(2);
    if !box_near_fan && clearance > WALL_REACH {
        return 0;
    }
    // KSim's direction, for the samples: cosine and sine of the normalised angle.
    let (exact_s, exact_c) = heading.direction(k);
    let Some(direction) = Direction::new(exact_c, exact_s) else {
        // A NaN heading (which no step makes): the plain rule, which `as` handles.
        return plain_reading(bitmap, the_box, heading.pose, k);
    };
    let mut sum = 0;
    for (r, ray) in RAYS.iter().enumerate() {
        let (x0, x1, y0, y1) = RAY_BOUNDS[r];
        let box_near_ray = box_near_fan
            && box_sx + box_reach > x0
            && box_sx - box_reach < x1
            && box_sy + box_reach > y0
            && box_sy - box_reach < y1;
        // A ray's last sample is its farthest.
        let mut walls_near_ray = clearance < WALL_FREE[r][4];
        if walls_near_ray {
            let (cx, cy, radius) = RAY_FANS[r];
            let (ci, cj) = sample_pixel(px, py, c, s, cx, cy);
            walls_near_ray = f64::from(bitmap.clearance(ci, cj)) < radius + 2.0;
        }
        if !walls_near_ray && !box_near_ray {
            continue;
        }
        for (&(sx, sy, value), &free) in ray.iter().zip(&WALL_FREE[r]) {
            let walls = walls_near_ray && clearance < free;
            let (fx, fy) = (f64::from(sx), f64::from(sy));
            let box_near = box_near_ray
                && (fx - box_sx).powi(2) + (fy - box_sy).powi(2) < box_reach * box_reach;
            if !walls && !box_near {
                continue;
            }
            let (i, j) = direction.sample_pixel(px, py, sx, sy);
            if (walls && bitmap.occupied(i, j)) || (box_near && the_box.covers_pixel(i, j)) {
                sum += u32::from(value);
                break;
            }
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::sensors::heading::test_heading;
    use crate::math::sin_cos;

    #[test]
    fn a_direction_places_samples_as_the_plain_rule_does() {
        use rand::RngExt;
        let mut rng = crate::seed::Seed::new(8).rng();
        for n in 0..20_000 {
            let alpha = test_heading(&mut rng, n);
            let (s, c) = sin_cos(alpha);
            let d = Direction::new(c, s).unwrap();
            let (px, py) = (rng.random_range(-5..505), rng.random_range(-5..505));
            for &(sx, sy, _) in RAYS.iter().flatten() {
                let plain = sample_pixel(px, py, c, s, f64::from(sx), f64::from(sy));
                assert_eq!(
                    d.sample_pixel(px, py, sx, sy),
                    plain,
                    "{alpha} ({sx}, {sy})"
                );
            }
        }
        for bad in [f64::NAN, 1.0 + 1e-15, -2.0, f64::INFINITY] {
            assert!(Direction::new(bad, 0.0).is_none() && Direction::new(0.0, bad).is_none());
        }
    }
}
