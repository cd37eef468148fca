//! The sensors as KSim defines them: their poses on the robot, the 3 rays of 5 samples and
//! their values, the box as a disc, where a sample lands (`sample_pixel`), and a reading by
//! that rule written out with every sample tested ([`plain_reading`], the reference that the
//! fast paths must give bit for bit); and a sensor's fan, for drawing.
//!
//! Only KSim's numbers and rule: no shortcut, no cache, no noise.

use crate::khepera::bitmap::{Bitmap, PIXEL, pixel_centre, pixel_of};
use crate::khepera::robot::{Pose, wrap};
use crate::math::sin_cos;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The number of sensors. \[ksim\]
pub const SENSORS: usize = 8;

/// The largest reading. \[ksim\]
pub const MAX_READING: u16 = 1023;

/// Sensor poses in the robot frame (x forward, y to the robot's left), mm, and their
/// directions: +90, +45, 0, 0, -45, -90, 180, 180 degrees, as KSim writes them (`M_PI/2.0`,
/// `M_PI/4.0`, ...). \[ksim\]
pub(super) const POSES: [(f64, f64, f64); SENSORS] = [
    (9.5, 23.0, FRAC_PI_2),
    (18.0, 17.5, FRAC_PI_4),
    (24.5, 5.5, 0.0),
    (24.5, -5.5, 0.0),
    (18.0, -17.5, -FRAC_PI_4),
    (9.5, -23.0, -FRAC_PI_2),
    (-23.0, -9.5, PI),
    (-23.0, 9.5, PI),
];

/// The 3 rays of 5 samples: (sx, sy, value) in pixels relative to the sensor's pixel and
/// direction, nearest first. \[ksim\]
pub(super) const RAYS: [[(i8, i8, u16); 5]; 3] = [
    [
        (-2, 2, 1023),
        (-4, 4, 800),
        (-5, 8, 600),
        (-7, 13, 400),
        (-9, 20, 60),
    ],
    [
        (0, 6, 900),
        (0, 10, 750),
        (0, 16, 650),
        (0, 22, 160),
        (0, 29, 40),
    ],
    [
        (2, 2, 1023),
        (4, 4, 800),
        (5, 8, 600),
        (7, 13, 400),
        (9, 20, 60),
    ],
];

/// The movable box as the sensors see it: a disc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    pub x: f64,
    pub y: f64,
    pub r: f64,
}

impl Disc {
    #[inline(always)]
    pub(super) fn covers_pixel(&self, i: i32, j: i32) -> bool {
        let (cx, cy) = pixel_centre(i, j);
        (cx - self.x).powi(2) + (cy - self.y).powi(2) < self.r * self.r
    }
}

/// The pixel of sample (sx, sy) of a sensor on pixel (px, py) whose direction has cosine
/// `c` and sine `s`: KSim's `x + (short)(sy * cos a + sx * sin a)` and
/// `y + (short)(sx * cos a - sy * sin a)`. The offset is truncated toward zero, then added
/// to the sensor's pixel. \[ksim\] (Truncating the sum instead moves a negative offset by a
/// pixel and breaks the mirror symmetry of the sensors.)
#[inline(always)]
pub(super) fn sample_pixel(px: i32, py: i32, c: f64, s: f64, sx: f64, sy: f64) -> (i32, i32) {
    (px + (sy * c + sx * s) as i32, py + (sx * c - sy * s) as i32)
}

/// The noiseless sum of sensor `k`'s three rays, by KSim's rule (`InitSensors`,
/// `IRSensorDistanceValue`) written out: the sensor's position truncated to whole mm and
/// halved to a pixel; its direction `alpha + a_k` normalised and its cosine and sine taken;
/// each ray worth the value of its first sample (nearest first) whose pixel is wall or has its
/// centre inside the box, the sample's pixel being the sensor's plus the truncated offset.
pub fn plain_reading(bitmap: &Bitmap, the_box: &Disc, pose: Pose, k: usize) -> u32 {
    let ((x, y), (s, c)) = sensor_at(pose, k);
    let (px, py) = pixel_of(x, y);
    RAYS.iter()
        .map(|ray| {
            ray.iter()
                .find(|&&(sx, sy, _)| {
                    let (i, j) = sample_pixel(px, py, c, s, f64::from(sx), f64::from(sy));
                    bitmap.occupied(i, j) || the_box.covers_pixel(i, j)
                })
                .map_or(0, |&(_, _, v)| u32::from(v))
        })
        .sum()
}

/// Sensor `k` of a robot at `pose` as KSim places it: its point in the world, mm (before
/// it is truncated to a pixel), and the sine and cosine of its direction `alpha + a_k`,
/// normalised. \[ksim\]
fn sensor_at(pose: Pose, k: usize) -> ((f64, f64), (f64, f64)) {
    let (xi, yi, turn) = POSES[k];
    let (sin_a, cos_a) = sin_cos(pose.alpha);
    let point = (
        pose.x - yi * sin_a + xi * cos_a,
        pose.y - yi * cos_a - xi * sin_a,
    );
    (point, sin_cos(wrap(pose.alpha + turn)))
}

/// What sensor `k` of a robot at `pose` can see, for drawing it: its point and the
/// farthest sample of each of its 3 rays, in the world, mm, before KSim truncates them to
/// pixels. Its samples lie along the segments from the point to these.
pub fn fan(pose: Pose, k: usize) -> ((f64, f64), [(f64, f64); 3]) {
    let ((x, y), (s, c)) = sensor_at(pose, k);
    let ends = RAYS.map(|ray| {
        let (sx, sy, _) = ray[ray.len() - 1];
        let (sx, sy) = (f64::from(sx), f64::from(sy));
        (x + PIXEL * (sy * c + sx * s), y + PIXEL * (sx * c - sy * s))
    });
    ((x, y), ends)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fan_reaches_as_far_as_its_rays_samples() {
        // Facing east: sensor 2 sits 24.5 mm ahead and 5.5 mm left (up the page); its middle
        // ray's last sample is 29 pixels ahead, its side rays' 20 ahead and 9 aside.
        let pose = Pose {
            x: 500.0,
            y: 400.0,
            alpha: 0.0,
        };
        let (point, ends) = fan(pose, 2);
        assert_eq!(point, (524.5, 394.5));
        assert_eq!(ends, [(564.5, 376.5), (582.5, 394.5), (564.5, 412.5)]);
        // Sensors 0 and 5 are each other's mirror images across the heading.
        let (p0, e0) = fan(pose, 0);
        let (p5, e5) = fan(pose, 5);
        let mirrors = |(x, y): (f64, f64), (mx, my): (f64, f64)| {
            (x - mx).abs() < 1e-9 && (2.0 * pose.y - y - my).abs() < 1e-9
        };
        assert!(mirrors(p0, p5), "{p0:?} {p5:?}");
        for (r, end) in e0.into_iter().enumerate() {
            assert!(mirrors(end, e5[2 - r]), "ray {r}: {end:?} {e5:?}");
        }
    }
}
