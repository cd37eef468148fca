//! The Khepera's 8 infrared proximity sensors, as KSim models them (SPEC 4).
//!
//! Each sensor casts 3 rays of 5 sample points; a ray is worth the value of its first
//! occupied sample, a reading is the sum of the 3 rays with KSim's noise on top. A sample is
//! occupied when its pixel is wall, or when the pixel's centre lies inside the box.

use super::bitmap::{Bitmap, PIXEL, pixel_centre, pixel_of};
use super::robot::Pose;
use super::robot::{Noise, wrap};
use crate::math::sin_cos;
use crate::seed::Rng;
#[cfg(target_arch = "x86_64")]
use crate::seed::lanes::Lanes;
use rand::RngExt;
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, FRAC_PI_4, PI};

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

/// The cosine and sine of each sensor's direction relative to the robot's, for the
/// angle-sum identities of the shortcuts (which only bound where samples can land).
const TURNS: [(f64, f64); SENSORS] = [
    (0.0, 1.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (1.0, 0.0),
    (1.0, 0.0),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (0.0, -1.0),
    (-1.0, 0.0),
    (-1.0, 0.0),
];

/// The 3 rays of 5 samples: (sx, sy, value) in pixels relative to the sensor's pixel and
/// direction, nearest first. \[ksim\]
const RAYS: [[(i8, i8, u16); 5]; 3] = [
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

/// Below this sum a noisy reading is replaced by uniform background noise 0..=6. \[ksim\]
const NOISE_FLOOR: u32 = 7;
/// A noisy reading is scaled by `0.9 + k / 10000` with k uniform in 0..2000 (KSim's
/// `0.90 + Rnd(2000) / 10000.0`), then truncated. \[ksim\]
static READING_NOISE: Noise<2000> = Noise::new(0.9, 10000.0);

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

/// Each ray's bounding rectangle in the sample frame, pixels: (sx min, sx max, sy min, sy max).
const RAY_BOUNDS: [(f64, f64, f64, f64); 3] = [
    (-9.0, -2.0, 2.0, 20.0),
    (0.0, 0.0, 6.0, 29.0),
    (2.0, 9.0, 2.0, 20.0),
];

/// A robot's pose with the cosines and sines a step of the sensors needs: of the heading,
/// and KSim's of each sensor's direction (of the normalised angle `alpha + a_k`), each
/// computed when a sensor first needs it. Sensors 2 and 3 look along the heading itself;
/// 6 and 7 share one direction.
///
/// A trial keeps one from step to step ([`Heading::at`]): they are functions of the heading
/// alone, and a robot that drives straight keeps its heading bit for bit.
#[derive(Clone, Debug)]
pub(super) struct Heading {
    pose: Pose,
    sin_a: f64,
    cos_a: f64,
    directions: [Option<(f64, f64)>; 5],
    /// Each direction's samples placed, for the vector path.
    #[cfg(target_arch = "x86_64")]
    placements: avx2::Placements,
}

/// Which of [`Heading`]'s cached directions each sensor uses; `None`: the heading's own.
const DIRECTION: [Option<usize>; SENSORS] = [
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
    pub(super) fn new(pose: Pose) -> Self {
        let (sin_a, cos_a) = sin_cos(pose.alpha);
        Heading {
            pose,
            sin_a,
            cos_a,
            directions: [None; 5],
            #[cfg(target_arch = "x86_64")]
            placements: avx2::Placements::default(),
        }
    }

    /// The robot now at `pose`: its sines and cosines kept if its heading has the same bits,
    /// else worked out afresh.
    #[inline(always)]
    pub(super) fn at(&mut self, pose: Pose) {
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
    pub(super) fn pose(&self) -> Pose {
        self.pose
    }

    /// `sin_cos(angle)`: the heading's own when `angle` has its bits.
    #[inline(always)]
    pub(super) fn sin_cos(&self, angle: f64) -> (f64, f64) {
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
    fn turned(&self, k: usize) -> (f64, f64) {
        let (tc, ts) = TURNS[k];
        (
            self.cos_a * tc - self.sin_a * ts,
            self.sin_a * tc + self.cos_a * ts,
        )
    }

    /// (sine, cosine) of sensor `k`'s direction, exactly as KSim computes them.
    #[inline(always)]
    fn direction(&mut self, k: usize) -> (f64, f64) {
        let alpha = self.pose.alpha;
        match DIRECTION[k] {
            // alpha + 0 is alpha itself, already normalised by the kinematics.
            None if (-PI..=PI).contains(&alpha) => (self.sin_a, self.cos_a),
            None => sin_cos(wrap(alpha)),
            Some(d) => *self.directions[d].get_or_insert_with(|| sin_cos(wrap(alpha + POSES[k].2))),
        }
    }
}

/// The pixel of sample (sx, sy) of a sensor on pixel (px, py) whose direction has cosine
/// `c` and sine `s`: KSim's `x + (short)(sy * cos a + sx * sin a)` and
/// `y + (short)(sx * cos a - sy * sin a)`. The offset is truncated toward zero, then added
/// to the sensor's pixel. \[ksim\] (Truncating the sum instead moves a negative offset by a
/// pixel and breaks the mirror symmetry of the sensors.)
#[inline(always)]
fn sample_pixel(px: i32, py: i32, c: f64, s: f64, sx: f64, sy: f64) -> (i32, i32) {
    (px + (sy * c + sx * s) as i32, py + (sx * c - sy * s) as i32)
}

/// A sensor's direction as KSim places its samples by it: a cosine and a sine, each known to
/// be at most 1 in size (as every finite heading's are), so that a sample's offset, at most
/// 2 x 128 pixels for offsets of the table's type (`i8`), is far inside `i32`.
#[derive(Clone, Copy, Debug)]
struct Direction {
    c: f64,
    s: f64,
}

impl Direction {
    /// `None` for a cosine or sine beyond 1 in size, or NaN (which no finite heading gives).
    #[inline(always)]
    fn new(c: f64, s: f64) -> Option<Self> {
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
const FAN: (f64, f64) = (14.5, 14.5);

/// From a sensor's pixel, every sample's pixel lies within 29 pixels along either axis (the
/// farthest sample is 29 pixels out; truncating its offset only shortens it), so a sensor
/// whose clearance (see [`Bitmap::clearance`]) is beyond this sees no wall.
const WALL_REACH: u8 = 29;

/// A sample's pixel centre lies within this many pixels of the sample's exact point: along
/// either axis its pixel is the exact point truncated toward zero (within one pixel of it),
/// and the centre is half a pixel on, so within 1.5 pixels along each axis (plus a margin
/// for the shortcuts' direction, which the identities give within 1e-15 of KSim's). A sample
/// farther than the box's radius plus this from its centre cannot see the box.
const CENTRE_SLACK: f64 = 1.5 * std::f64::consts::SQRT_2 + 1e-9;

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
fn raw_reading(bitmap: &Bitmap, the_box: &Disc, heading: &mut Heading, k: usize) -> u32 {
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

/// The noiseless sums of all 8 sensors for a robot at `heading`'s pose: by `avx2::sums`
/// with `vector` (see [`vector_path`]) when the pose is one it takes, else by
/// [`raw_reading`] a sensor at a time. Either way the same sums.
#[inline(always)]
fn raw_readings(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
    vector: bool,
) -> [u32; SENSORS] {
    // `vector` is true only on x86-64 machines with AVX2 (`vector_path`).
    #[cfg(target_arch = "x86_64")]
    if vector && avx2::takes(heading) {
        let mut sums = [0; SENSORS];
        // SAFETY: the machine has AVX2, and `takes` holds.
        unsafe { avx2::sums(bitmap, the_box, heading, &mut sums) };
        return sums;
    }
    #[cfg(not(target_arch = "x86_64"))]
    debug_assert!(!vector, "the vector path is x86-64's");
    std::array::from_fn(|k| raw_reading(bitmap, the_box, heading, k))
}

/// Whether the sensors work four at a time: on x86-64 machines with AVX2 (found once, at
/// the first reading). Either way the readings are the same.
#[inline(always)]
fn vector_path() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The sum of the 3 rays' values from the set of a sensor's samples that hit (bit `5r + n`
/// for ray `r`'s `n`th sample): each ray is worth its nearest sample that hits.
///
/// By two lookups: the first two rays' sum for the low 10 bits, the last ray's value for
/// the 5 above (see [`FIRST_HITS`]).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn first_hits(hits: u32) -> u32 {
    let (low, high) = &FIRST_HITS;
    u32::from(low[(hits & 0x3ff) as usize]) + u32::from(high[(hits >> 10 & 0x1f) as usize])
}

/// A ray's value from the set of its 5 samples that hit (bit `n` for the `n`th, nearest
/// first): its nearest sample's value, or 0.
#[cfg(target_arch = "x86_64")]
const fn ray_value(ray: usize, hits: usize) -> u16 {
    let mut n = 0;
    while n < 5 {
        if hits >> n & 1 == 1 {
            return RAYS[ray][n].2;
        }
        n += 1;
    }
    0
}

/// [`first_hits`]'s tables, made at compile time: the sum of rays 0 and 1 for each set of
/// their 10 samples, and ray 2's value for each set of its 5.
#[cfg(target_arch = "x86_64")]
const FIRST_HITS: ([u16; 1 << 10], [u16; 1 << 5]) = {
    let (mut low, mut high) = ([0; 1 << 10], [0; 1 << 5]);
    let mut hits = 0;
    while hits < 1 << 10 {
        low[hits] = ray_value(0, hits & 0x1f) + ray_value(1, hits >> 5);
        if hits < 1 << 5 {
            high[hits] = ray_value(2, hits);
        }
        hits += 1;
    }
    (low, high)
};

/// The sensors four at a time, with AVX2: the 8 sensors' pixels and shortcuts, and a
/// sensor's 15 samples.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::bitmap::{BLOCKS, Bitmap, FRAME, FRAMED_WORDS, PIXELS};
    use super::{
        CENTRE_SLACK, DIRECTION, Direction, Disc, FAN, Heading, PIXEL, POSES, RAYS, SENSORS, TURNS,
        WALL_REACH, first_hits, plain_reading, raw_reading,
    };
    use std::arch::x86_64::*;
    use std::f64::consts::PI;

    /// Each sensor's position in the robot frame, x and y, and the cosine and sine of its
    /// turn ([`POSES`], [`TURNS`]), as columns.
    const COLUMNS_8: [[f64; SENSORS]; 4] = {
        let mut t = [[0.0; SENSORS]; 4];
        let mut k = 0;
        while k < SENSORS {
            t[0][k] = POSES[k].0;
            t[1][k] = POSES[k].1;
            t[2][k] = TURNS[k].0;
            t[3][k] = TURNS[k].1;
            k += 1;
        }
        t
    };

    /// Whether [`sums`] takes a robot at `heading`: a finite heading, and a position within
    /// 10^6 mm of the origin, so that every sensor's position truncates to an `i32` by the
    /// machine's conversion as by Rust's `as`.
    #[inline(always)]
    pub(super) fn takes(heading: &Heading) -> bool {
        let near = |v: f64| v.abs() < 1e6;
        near(heading.pose.x)
            && near(heading.pose.y)
            && heading.sin_a.is_finite()
            && heading.cos_a.is_finite()
    }

    /// [`super::raw_reading`] of all 8 sensors, into `sums` (each sensor that sees nothing
    /// left as it is: the caller gives zeros). The sensors' pixels, the box in each
    /// sensor's sample frame and the clearances are found four sensors at a time, by the
    /// same IEEE operations in the same order (no fused multiply-add); then each sensor that
    /// may see something casts its samples by [`hits`], or by the scalar path where its
    /// samples may leave the frame.
    ///
    /// The sums go straight to the caller's array, which reads them one by one: returned,
    /// they were stored one by one and then copied as a whole, and that copy's load waits
    /// on the eight stores it cannot take its bytes from (about 2% of a step's time).
    ///
    /// # Safety
    /// The machine must have AVX2, and [`takes`] must hold for `heading`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sums(
        bitmap: &Bitmap,
        the_box: &Disc,
        heading: &mut Heading,
        sums: &mut [u32; SENSORS],
    ) {
        let pose = heading.pose;
        let (sin_a, cos_a) = (_mm256_set1_pd(heading.sin_a), _mm256_set1_pd(heading.cos_a));
        let (x, y) = (_mm256_set1_pd(pose.x), _mm256_set1_pd(pose.y));
        let (bx, by) = (
            _mm256_set1_pd(the_box.x / PIXEL),
            _mm256_set1_pd(the_box.y / PIXEL),
        );
        let box_reach = the_box.r / PIXEL + CENTRE_SLACK;
        let fan_reach = _mm256_set1_pd((box_reach + FAN.1).powi(2));
        let fan_out = _mm256_set1_pd(FAN.0);
        let blocks = bitmap.clearance_blocks();
        let (mut pi, mut pj, mut clear) = ([0i32; SENSORS], [0i32; SENSORS], [0i32; SENSORS]);
        let mut fan_clear = [0i32; SENSORS];
        let mut near = 0u32;
        for half in 0..2 {
            let at = |column: usize| {
                // SAFETY: 4 half + 3 < SENSORS, each column's length.
                unsafe { _mm256_loadu_pd(COLUMNS_8[column].as_ptr().add(4 * half)) }
            };
            let (xi, yi, tc, ts) = (at(0), at(1), at(2), at(3));
            // pose.x - yi sin a + xi cos a, and pose.y - yi cos a - xi sin a.
            let xs = _mm256_add_pd(
                _mm256_sub_pd(x, _mm256_mul_pd(yi, sin_a)),
                _mm256_mul_pd(xi, cos_a),
            );
            let ys = _mm256_sub_pd(
                _mm256_sub_pd(y, _mm256_mul_pd(yi, cos_a)),
                _mm256_mul_pd(xi, sin_a),
            );
            // `pixel_of`: truncated toward zero (in range: `takes`), halved toward zero.
            let halve = |v: __m128i| _mm_srai_epi32::<1>(_mm_add_epi32(v, _mm_srli_epi32::<31>(v)));
            let (i, j) = (
                halve(_mm256_cvttpd_epi32(xs)),
                halve(_mm256_cvttpd_epi32(ys)),
            );
            // The turn by the angle-sum identities, and the box in the sample frame.
            let c = _mm256_sub_pd(_mm256_mul_pd(cos_a, tc), _mm256_mul_pd(sin_a, ts));
            let s = _mm256_add_pd(_mm256_mul_pd(sin_a, tc), _mm256_mul_pd(cos_a, ts));
            let (dx, dy) = (
                _mm256_sub_pd(bx, _mm256_cvtepi32_pd(i)),
                _mm256_sub_pd(by, _mm256_cvtepi32_pd(j)),
            );
            let box_sx = _mm256_add_pd(_mm256_mul_pd(dx, s), _mm256_mul_pd(dy, c));
            let box_sy = _mm256_sub_pd(_mm256_mul_pd(dx, c), _mm256_mul_pd(dy, s));
            let out = _mm256_sub_pd(box_sy, fan_out);
            let d2 = _mm256_add_pd(_mm256_mul_pd(box_sx, box_sx), _mm256_mul_pd(out, out));
            let fan = _mm256_cmp_pd::<_CMP_LT_OQ>(d2, fan_reach);
            near |= (_mm256_movemask_pd(fan) as u32) << (4 * half);
            // `Bitmap::clearance`: the block's byte inside the world, 0 outside.
            let clearance = |i: __m128i, j: __m128i| {
                let inside = |v: __m128i| {
                    _mm_and_si128(
                        _mm_cmpgt_epi32(v, _mm_set1_epi32(-1)),
                        _mm_cmplt_epi32(v, _mm_set1_epi32(PIXELS)),
                    )
                };
                let block = _mm_add_epi32(
                    _mm_mullo_epi32(_mm_srai_epi32::<2>(j), _mm_set1_epi32(BLOCKS)),
                    _mm_srai_epi32::<2>(i),
                );
                // SAFETY: lanes outside the world are masked off and read nothing; every
                // other lane's block is in the map, whose padding holds the 3 bytes after
                // the last.
                let bytes = unsafe {
                    _mm_mask_i32gather_epi32::<1>(
                        _mm_setzero_si128(),
                        blocks.as_ptr().cast(),
                        block,
                        _mm_and_si128(inside(i), inside(j)),
                    )
                };
                _mm_and_si128(bytes, _mm_set1_epi32(0xff))
            };
            // The fan's centre, FAN.0 out along the turn (placed as `sample_pixel` places
            // (0, FAN.0)): every sample's pixel lies within FAN.1 + 2 pixels of its pixel.
            let (fu, fv) = (
                _mm256_mul_pd(fan_out, c),
                _mm256_sub_pd(_mm256_setzero_pd(), _mm256_mul_pd(fan_out, s)),
            );
            let (fi, fj) = (
                _mm_add_epi32(i, _mm256_cvttpd_epi32(fu)),
                _mm_add_epi32(j, _mm256_cvttpd_epi32(fv)),
            );
            // SAFETY: each array holds 8 i32s, and 4 half + 3 < 8.
            unsafe {
                _mm_storeu_si128(pi.as_mut_ptr().add(4 * half).cast(), i);
                _mm_storeu_si128(pj.as_mut_ptr().add(4 * half).cast(), j);
                _mm_storeu_si128(clear.as_mut_ptr().add(4 * half).cast(), clearance(i, j));
                _mm_storeu_si128(
                    fan_clear.as_mut_ptr().add(4 * half).cast(),
                    clearance(fi, fj),
                );
            }
        }
        for (k, sum) in sums.iter_mut().enumerate() {
            let box_near = near >> k & 1 == 1;
            // Walls within reach of the sensor, and of its fan (as `raw_reading`'s rays).
            let walls = clear[k] <= i32::from(WALL_REACH) && f64::from(fan_clear[k]) < FAN.1 + 2.0;
            if !box_near && !walls {
                continue;
            }
            let (px, py) = (pi[k], pj[k]);
            if !bitmap.frames(px, py, i32::from(WALL_REACH)) {
                *sum = raw_reading(bitmap, the_box, heading, k);
                continue;
            }
            // SAFETY: the machine has AVX2.
            *sum = match unsafe { placed(heading, k) } {
                // SAFETY: the machine has AVX2, and the sensor's samples lie in the frame.
                Some(p) => {
                    first_hits(unsafe { hits(bitmap, the_box, (px, py), p, walls, box_near) })
                }
                None => plain_reading(bitmap, the_box, pose, k),
            };
        }
    }

    /// How far a sample's offset may lie from KSim's when its direction comes from the
    /// angle-sum identities ([`TURNS`]) rather than from KSim's sine and cosine of the
    /// normalised angle `alpha + a_k`, pixels. The two cosines (and the two sines) lie within
    /// about 3e-15 of the true one: the angle's sum and wrap are rounded (about 7e-16 each),
    /// the library's sine and cosine are within an ulp, and so are the identities' products
    /// and sums of the heading's own. An offset `sy c + sx s` with |sx|, |sy| <= 29 then
    /// moves by under 3e-13, rounding included; the margin is 300 times that.
    const IDENTITY_MARGIN: f64 = 1e-10;

    /// One direction's 16 samples (the 15, and the first again) placed as KSim places them,
    /// relative to the sensor's pixel, for [`hits`]: each sample's offset (du, dv) is
    /// [`Direction::sample_pixel`]'s, truncated toward zero.
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    struct Placed {
        /// The sample pixel's centre relative to the sensor pixel's corner, mm:
        /// `(du + 0.5) * PIXEL` and `(dv + 0.5) * PIXEL`. Pixels are 2 mm, so these and
        /// the corner's `px * PIXEL` are whole numbers of mm and their sum is exact: it is
        /// the pixel's `(i + 0.5) * PIXEL`, bit for bit.
        centre_x: [f64; 16],
        centre_y: [f64; 16],
        /// The sample's bit in the framed bitmap relative to the sensor pixel's:
        /// `dv * FRAMED_BITS + du`.
        bit: [i32; 16],
    }

    /// Bits in a row of the framed bitmap.
    const FRAMED_BITS: i32 = 64 * FRAMED_WORDS as i32;

    // [`Placed`]'s centres add exactly only for pixels of a power of two in mm.
    const _: () = assert!(PIXEL == 2.0);

    /// The samples of each of a heading's 6 directions (sensors 2 and 3 look along the
    /// heading; see [`DIRECTION`]), each placed when a sensor first needs it.
    #[derive(Clone, Debug, Default)]
    pub(super) struct Placements {
        slots: [Placed; 6],
        /// Bit `d`: slot `d` is placed.
        ready: u8,
    }

    impl Placements {
        /// Forget every placement (the heading has turned).
        pub(super) fn clear(&mut self) {
            self.ready = 0;
        }
    }

    /// The slot of [`Placements`] for sensor `k`'s direction.
    const fn slot(k: usize) -> usize {
        match DIRECTION[k] {
            Some(d) => d,
            None => 5,
        }
    }

    /// Sensor `k`'s samples placed for the robot at `heading`, as KSim places them: by the
    /// identities' direction where no offset lies near a whole pixel (see
    /// [`IDENTITY_MARGIN`]), else by KSim's own sine and cosine. `None` where KSim's
    /// direction is beyond 1 in size (which no finite heading gives).
    ///
    /// # Safety
    /// The machine must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn placed(heading: &mut Heading, k: usize) -> Option<&Placed> {
        let slot = slot(k);
        if heading.placements.ready >> slot & 1 == 0 {
            let mut placed = false;
            // The margin's bound holds for a heading already normalised, as every step's is
            // (`alpha + a_k` then wraps at most once); KSim's own rule serves any other.
            if DIRECTION[k].is_some() && (-PI..=PI).contains(&heading.pose.alpha) {
                let (c, s) = heading.turned(k);
                let slot = &mut heading.placements.slots[slot];
                // SAFETY: the machine has AVX2.
                placed = unsafe { place(c, s, true, slot) };
            }
            if !placed {
                let (exact_s, exact_c) = heading.direction(k);
                let d = Direction::new(exact_c, exact_s)?;
                let slot = &mut heading.placements.slots[slot];
                // SAFETY: the machine has AVX2.
                unsafe { place(d.c, d.s, false, slot) };
            }
            heading.placements.ready |= 1 << slot;
        }
        Some(&heading.placements.slots[slot])
    }

    /// The 16 samples placed along a direction of cosine `c` and sine `s` (each at most
    /// about 1 in size), into `placed`: the same IEEE operations in the same order as
    /// [`Direction::sample_pixel`], truncated toward zero. When `checked`, `false` (and
    /// `placed` to be placed again) if any offset lies within [`IDENTITY_MARGIN`] of a
    /// whole number other than 0, where a direction that close to KSim's could truncate
    /// otherwise (truncation toward zero steps at every whole number but 0).
    ///
    /// # Safety
    /// The machine must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn place(c: f64, s: f64, checked: bool, placed: &mut Placed) -> bool {
        let (xs, ys) = &COLUMNS;
        let (c, s) = (_mm256_set1_pd(c), _mm256_set1_pd(s));
        let (margin, sign) = (_mm256_set1_pd(IDENTITY_MARGIN), _mm256_set1_pd(-0.0));
        // Within the margin of the nearest whole number, and that number not 0.
        let near_step = |u: __m256d| {
            let whole = _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(u);
            let gap = _mm256_andnot_pd(sign, _mm256_sub_pd(u, whole));
            let off_zero = _mm256_cmp_pd::<_CMP_NEQ_UQ>(whole, _mm256_setzero_pd());
            _mm256_movemask_pd(_mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LE_OQ>(gap, margin),
                off_zero,
            ))
        };
        let mut near = 0;
        for q in 0..4 {
            // SAFETY: 4q + 3 < 16, the columns' length and the placement's.
            unsafe {
                let (sx, sy) = (
                    _mm256_loadu_pd(xs.as_ptr().add(4 * q)),
                    _mm256_loadu_pd(ys.as_ptr().add(4 * q)),
                );
                // sy * c + sx * s and sx * c - sy * s, as `Direction::sample_pixel`.
                let u = _mm256_add_pd(_mm256_mul_pd(sy, c), _mm256_mul_pd(sx, s));
                let v = _mm256_sub_pd(_mm256_mul_pd(sx, c), _mm256_mul_pd(sy, s));
                if checked {
                    near |= near_step(u) | near_step(v);
                }
                let (du, dv) = (_mm256_cvttpd_epi32(u), _mm256_cvttpd_epi32(v));
                let centre = |d: __m128i| {
                    _mm256_mul_pd(
                        _mm256_add_pd(_mm256_cvtepi32_pd(d), _mm256_set1_pd(0.5)),
                        _mm256_set1_pd(PIXEL),
                    )
                };
                _mm256_storeu_pd(placed.centre_x.as_mut_ptr().add(4 * q), centre(du));
                _mm256_storeu_pd(placed.centre_y.as_mut_ptr().add(4 * q), centre(dv));
                let bit = _mm_add_epi32(_mm_mullo_epi32(dv, _mm_set1_epi32(FRAMED_BITS)), du);
                _mm_storeu_si128(placed.bit.as_mut_ptr().add(4 * q).cast(), bit);
            }
        }
        near == 0
    }

    /// The 15 samples' offsets (sx, sy) in the sample frame, ray by ray and nearest first, as
    /// two columns of 16 (the last repeats the first, and its hit is dropped).
    const COLUMNS: ([f64; 16], [f64; 16]) = {
        let (mut xs, mut ys) = ([0.0; 16], [0.0; 16]);
        let mut n = 0;
        while n < 16 {
            let (r, m) = if n < 15 { (n / 5, n % 5) } else { (0, 0) };
            xs[n] = RAYS[r][m].0 as f64;
            ys[n] = RAYS[r][m].1 as f64;
            n += 1;
        }
        (xs, ys)
    };

    /// The set of the sensor's 15 samples that hit (bit `5r + n` for ray `r`'s `n`th), the
    /// samples `placed` from the sensor's pixel: on a wall pixel, when `walls`, or on a pixel
    /// whose centre is inside the box, when `box_near`. The tests are [`Bitmap::occupied`]'s
    /// and [`Disc::covers_pixel`]'s: the same IEEE operations on the same values.
    ///
    /// # Safety
    /// The machine must have AVX2, and every pixel within [`super::WALL_REACH`] of the
    /// sensor's pixel must lie in the frame ([`Bitmap::frames`]).
    #[target_feature(enable = "avx2")]
    unsafe fn hits(
        bitmap: &Bitmap,
        the_box: &Disc,
        (px, py): (i32, i32),
        placed: &Placed,
        walls: bool,
        box_near: bool,
    ) -> u32 {
        let words = bitmap.framed_words();
        // The sensor pixel's bit in the framed bitmap, and its corner, mm.
        let base = _mm_set1_epi32((py + FRAME) * FRAMED_BITS + px + FRAME);
        let (corner_x, corner_y) = (
            _mm256_set1_pd(f64::from(px) * PIXEL),
            _mm256_set1_pd(f64::from(py) * PIXEL),
        );
        let (bx, by) = (_mm256_set1_pd(the_box.x), _mm256_set1_pd(the_box.y));
        let r2 = _mm256_set1_pd(the_box.r * the_box.r);
        let mut hits = 0u32;
        for q in 0..4 {
            let mut found = 0;
            if walls {
                // SAFETY: 4q + 3 < 16, the placement's length.
                let bit = unsafe { _mm_loadu_si128(placed.bit.as_ptr().add(4 * q).cast()) };
                let bit = _mm_add_epi32(base, bit);
                let index = _mm_srli_epi32::<6>(bit);
                // SAFETY: every sample lies within WALL_REACH of the sensor's pixel, which the
                // caller checked is inside the frame: each index is in `words`.
                let word = unsafe { _mm256_i32gather_epi64::<8>(words.as_ptr().cast(), index) };
                let shift = _mm256_cvtepi32_epi64(_mm_and_si128(bit, _mm_set1_epi32(63)));
                let set = _mm256_and_si256(_mm256_srlv_epi64(word, shift), _mm256_set1_epi64x(1));
                let wall = _mm256_cmpeq_epi64(set, _mm256_set1_epi64x(1));
                found |= _mm256_movemask_pd(_mm256_castsi256_pd(wall));
            }
            if box_near {
                // The pixel's centre, (i + 0.5) * PIXEL as the corner plus the placed centre
                // (exact: see `Placed`), against the box as `covers_pixel` tests it.
                // SAFETY: 4q + 3 < 16, the placement's length.
                let (cx, cy) = unsafe {
                    (
                        _mm256_add_pd(
                            corner_x,
                            _mm256_loadu_pd(placed.centre_x.as_ptr().add(4 * q)),
                        ),
                        _mm256_add_pd(
                            corner_y,
                            _mm256_loadu_pd(placed.centre_y.as_ptr().add(4 * q)),
                        ),
                    )
                };
                let (dx, dy) = (_mm256_sub_pd(cx, bx), _mm256_sub_pd(cy, by));
                let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
                found |= _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, r2));
            }
            hits |= (found as u32) << (4 * q);
        }
        hits & 0x7fff
    }

    #[cfg(test)]
    mod tests {
        use super::super::{Pose, sample_pixel};
        use super::*;
        use crate::khepera::robot::wrap;
        use crate::math::sin_cos;

        #[test]
        fn the_identities_place_samples_as_ksims_direction_does() {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let mut rng = crate::seed::Seed::new(14).rng();
            let (mut checked, mut delicate) = (0, 0);
            for n in 0..40_000 {
                let alpha = super::super::test_heading(&mut rng, n);
                let heading = Heading::new(Pose {
                    x: 0.0,
                    y: 0.0,
                    alpha,
                });
                for k in (0..SENSORS).filter(|&k| DIRECTION[k].is_some()) {
                    let (c, s) = heading.turned(k);
                    let (exact_s, exact_c) = sin_cos(wrap(alpha + POSES[k].2));
                    let (mut by_identities, mut by_ksim) = (Placed::default(), Placed::default());
                    // SAFETY: the machine has AVX2.
                    let passed = unsafe {
                        place(exact_c, exact_s, false, &mut by_ksim);
                        place(c, s, true, &mut by_identities)
                    };
                    if passed {
                        assert_eq!(by_identities, by_ksim, "sensor {k} at {alpha}");
                        checked += 1;
                    } else {
                        delicate += 1;
                    }
                    // Each placed sample is the scalar rule's offset.
                    for (n, &(sx, sy, _)) in RAYS.iter().flatten().enumerate() {
                        let (i, j) =
                            sample_pixel(0, 0, exact_c, exact_s, f64::from(sx), f64::from(sy));
                        assert_eq!(
                            (by_ksim.centre_x[n], by_ksim.centre_y[n], by_ksim.bit[n]),
                            (
                                (f64::from(i) + 0.5) * PIXEL,
                                (f64::from(j) + 0.5) * PIXEL,
                                j * FRAMED_BITS + i
                            ),
                            "sensor {k} at {alpha}, sample {n}"
                        );
                    }
                }
            }
            // The check turns the whole-pixel headings over to KSim's direction, and few
            // others.
            assert!(
                checked > 200_000 && delicate > 10_000,
                "{checked}, {delicate}"
            );
        }
    }
}

/// Heading `n` of a test: any heading, and every fourth a multiple of pi/8, where samples'
/// offsets land on whole pixels and truncation is at its most delicate.
#[cfg(test)]
fn test_heading(rng: &mut Rng, n: usize) -> f64 {
    if n.is_multiple_of(4) {
        f64::from(rng.random_range(-8..=8)) * PI / 8.0
    } else {
        rng.random_range(-PI..=PI)
    }
}

/// The noiseless sum of sensor `k`'s three rays, by KSim's rule (`InitSensors`,
/// `IRSensorDistanceValue`) written out: the sensor's position truncated to whole mm and
/// halved to a pixel; its direction `alpha + a_k` normalised and its cosine and sine taken;
/// each ray worth the value of its first sample (nearest first) whose pixel is wall or has its
/// centre inside the box, the sample's pixel being the sensor's plus the truncated offset.
pub fn plain_reading(bitmap: &Bitmap, the_box: &Disc, pose: Pose, k: usize) -> u32 {
    let ((x, y), (s, c)) = placed(pose, k);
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
fn placed(pose: Pose, k: usize) -> ((f64, f64), (f64, f64)) {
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
    let ((x, y), (s, c)) = placed(pose, k);
    let ends = RAYS.map(|ray| {
        let (sx, sy, _) = ray[ray.len() - 1];
        let (sx, sy) = (f64::from(sx), f64::from(sy));
        (x + PIXEL * (sy * c + sx * s), y + PIXEL * (sx * c - sy * s))
    });
    ((x, y), ends)
}

/// KSim's noise on a sum of rays: background noise below 7, saturation above 1022, a
/// multiplicative factor in between. Without a generator the sum is only capped.
#[inline(always)]
pub(super) fn noisy(sum: u32, rng: Option<&mut Rng>) -> u16 {
    let cap = u32::from(MAX_READING);
    let Some(rng) = rng else {
        return sum.min(cap) as u16;
    };
    if sum < NOISE_FLOOR {
        rng.random_range(0..NOISE_FLOOR) as u16
    } else if sum >= cap {
        MAX_READING
    } else {
        ((f64::from(sum) * READING_NOISE.draw(rng)) as u32).min(cap) as u16
    }
}

/// [`noisy`] of the sums of 4 robots (`sums[l]`, robot `l`'s), each with its generator in
/// `lanes`, sensor by sensor as [`read`] draws them: each robot's readings and draws are
/// those it gets alone. A sensor's 4 sums are taken side by side: the ones below
/// [`NOISE_FLOOR`] draw their background noise, those below the cap a factor, and the rest
/// draw nothing and read the cap.
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn noisy_lanes(sums: &[[u32; SENSORS]; 4], lanes: &mut Lanes) -> [[u16; SENSORS]; 4] {
    use std::arch::x86_64::*;
    const _: () = assert!(SENSORS == 8);
    let cap = i32::from(MAX_READING);
    // Each sensor's 4 readings, one a 64-bit lane, packed 4 sensors to a lane's word: word
    // 0 holds sensors 0 to 3 of each robot, word 1 sensors 4 to 7, 16 bits each.
    let mut words = [_mm256_setzero_si256(); 2];
    let ones = _mm256_set1_epi64x(-1);
    for k in 0..SENSORS {
        // Taken value by value: the sums were just stored one by one, and a wider load
        // would wait for them all to reach the cache.
        let sum = _mm_set_epi32(
            sums[3][k] as i32,
            sums[2][k] as i32,
            sums[1][k] as i32,
            sums[0][k] as i32,
        );
        let wide = _mm256_cvtepu32_epi64(sum);
        let background = _mm256_cmpgt_epi64(_mm256_set1_epi64x(i64::from(NOISE_FLOOR)), wide);
        let capped = _mm256_cmpgt_epi64(wide, _mm256_set1_epi64x(i64::from(cap) - 1));
        let range = _mm256_blendv_epi8(
            _mm256_set1_epi64x(READING_NOISE.len() as i64),
            _mm256_set1_epi64x(i64::from(NOISE_FLOOR)),
            background,
        );
        let drawn = lanes.below(range, _mm256_xor_si256(capped, ones));
        let mut reading = _mm256_blendv_epi8(drawn, _mm256_set1_epi64x(i64::from(cap)), capped);
        // Between the floor and the cap: (sum * factor) truncated and capped, where any lane
        // is (in about a third of the sensors' sets of 4).
        let middle = _mm256_andnot_si256(_mm256_or_si256(background, capped), ones);
        if _mm256_testz_si256(middle, middle) == 0 {
            // SAFETY: every index in `drawn` is below the table's length (a capped lane's
            // is 0).
            let factor = unsafe { READING_NOISE.at_lanes(drawn) };
            let scaled = _mm_min_epi32(
                _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_cvtepi32_pd(sum), factor)),
                _mm_set1_epi32(cap),
            );
            reading = _mm256_blendv_epi8(reading, _mm256_cvtepi32_epi64(scaled), middle);
        }
        let shift = _mm_cvtsi32_si128(16 * (k as i32 % 4));
        words[k / 4] = _mm256_or_si256(words[k / 4], _mm256_sll_epi64(reading, shift));
    }
    // Robot l's readings are word 0 then word 1 of lane l.
    let (even, odd) = (
        _mm256_unpacklo_epi64(words[0], words[1]),
        _mm256_unpackhi_epi64(words[0], words[1]),
    );
    let mut readings = [[0; SENSORS]; 4];
    for (robot, half) in readings.iter_mut().zip([
        _mm256_castsi256_si128(even),
        _mm256_castsi256_si128(odd),
        _mm256_extracti128_si256::<1>(even),
        _mm256_extracti128_si256::<1>(odd),
    ]) {
        // SAFETY: a robot's readings are 8 u16s, 16 bytes.
        unsafe { _mm_storeu_si128(robot.as_mut_ptr().cast(), half) };
    }
    readings
}

/// No sample of any sensor can land farther from the robot's pixel than this many pixels
/// along either axis: sensors sit within 25.2 mm of the centre, samples within 58 mm of
/// their sensor, and truncation adds 2.5 pixels.
const ROBOT_SENSE_REACH: u8 = 45;
/// No sample's pixel centre can lie farther than this from the robot's centre, mm, so a box
/// farther than this plus its radius is seen by none: sensors sit within 25.2 mm of the
/// centre, samples within 58 mm of their sensor, and the truncations of the sensor's and the
/// sample's position and the step to the pixel's centre add under 5 mm along each axis.
const ROBOT_SENSE_RADIUS: f64 = 25.2 + 58.0 + 7.1;

/// All 8 readings for a robot at `pose`, with noise when a generator is given.
///
/// When no wall is within reach of the robot and the box is far from it, no sensor can see
/// anything: all read 0 before noise, as their rays would, without casting them.
#[inline]
pub fn read(bitmap: &Bitmap, the_box: &Disc, pose: Pose, rng: Option<&mut Rng>) -> [u16; SENSORS] {
    read_by(bitmap, the_box, &mut Heading::new(pose), rng, vector_path())
}

/// [`read`] for a robot at `heading`'s pose, whose sines and cosines it keeps.
#[inline(always)]
pub(super) fn read_at(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
    rng: Option<&mut Rng>,
) -> [u16; SENSORS] {
    read_by(bitmap, the_box, heading, rng, vector_path())
}

/// [`read`] by the scalar path whatever the machine: the same readings, for benchmarks to
/// set beside the vector path.
pub fn read_scalar(
    bitmap: &Bitmap,
    the_box: &Disc,
    pose: Pose,
    rng: Option<&mut Rng>,
) -> [u16; SENSORS] {
    read_by(bitmap, the_box, &mut Heading::new(pose), rng, false)
}

/// The noiseless sums of all 8 sensors for a robot at `heading`'s pose, on the vector
/// path (see [`vector_path`]) or not. When no wall is within reach of the robot and the
/// box is far from it, all are 0 without a ray cast.
#[inline(always)]
fn sums_by(bitmap: &Bitmap, the_box: &Disc, heading: &mut Heading, vector: bool) -> [u32; SENSORS] {
    let pose = heading.pose;
    let (ri, rj) = pixel_of(pose.x, pose.y);
    let walls = bitmap.clearance(ri, rj) <= ROBOT_SENSE_REACH;
    let (dx, dy) = (the_box.x - pose.x, the_box.y - pose.y);
    let sees_box = dx * dx + dy * dy < (ROBOT_SENSE_RADIUS + the_box.r).powi(2);
    if walls || sees_box {
        raw_readings(bitmap, the_box, heading, vector)
    } else {
        [0; SENSORS]
    }
}

/// The noiseless sums of [`read_at`]'s readings, for episodes that draw their noise
/// together ([`noisy_lanes`]).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn sums_at(bitmap: &Bitmap, the_box: &Disc, heading: &mut Heading) -> [u32; SENSORS] {
    sums_by(bitmap, the_box, heading, vector_path())
}

/// [`read`] for a robot at `heading`'s pose, on the vector path (see [`vector_path`]) or not.
#[inline(always)]
fn read_by(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
    rng: Option<&mut Rng>,
    vector: bool,
) -> [u16; SENSORS] {
    let sums = sums_by(bitmap, the_box, heading, vector);
    // The noise in sensor order, as KSim draws it (no sum draws anything). A loop, not
    // `array::map`, whose closure the compiler left out of line (this closure, called
    // once either way, is inlined). The draws are from a copy of the generator, put back
    // after: the copy's state stays in registers, where the episode's went to memory and
    // back at every draw.
    let noise = |mut rng: Option<&mut Rng>| {
        let mut readings = [0; SENSORS];
        for (reading, &sum) in readings.iter_mut().zip(&sums) {
            *reading = noisy(sum, rng.as_deref_mut());
        }
        readings
    };
    match rng {
        Some(rng) => {
            let mut local = rng.clone();
            let readings = noise(Some(&mut local));
            *rng = local;
            readings
        }
        None => noise(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::{World, WorldParams};
    use std::f64::consts::PI;

    fn smooth() -> World {
        World::new(&WorldParams::default().with_smooth_walls()).unwrap()
    }

    const FAR_BOX: Disc = Disc {
        x: 500.0,
        y: 150.0,
        r: 20.0,
    };

    /// The reading the table gives for a sensor facing a wall head on: along direction 0 a
    /// sample (sx, sy) lands on pixel column px + sy, so each ray takes the value of its
    /// first sample with px + sy at or beyond the wall's first pixel column.
    fn expected_from_table(sensor_px: i32, wall_px: i32) -> u32 {
        RAYS.iter()
            .map(|ray| {
                ray.iter()
                    .find(|&&(_, sy, _)| sensor_px + i32::from(sy) >= wall_px)
                    .map_or(0, |&(_, _, v)| u32::from(v))
            })
            .sum()
    }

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

    #[test]
    fn a_sensor_facing_a_flat_wall_reads_what_the_table_gives() {
        let w = smooth();
        // The right wall's first pixel column is 310 (x = 620 mm). Sensor 2 faces forward,
        // 24.5 mm ahead of the centre; the robot faces east (alpha = 0).
        let mut seen = std::collections::BTreeSet::new();
        for tenth in 0..700 {
            let gap = f64::from(tenth) / 10.0; // mm from the sensor to the wall face
            let x = 620.0 - gap - 24.5;
            let pose = Pose {
                x,
                y: 500.0,
                alpha: 0.0,
            };
            for k in [2, 3] {
                let (xi, _, _) = POSES[k];
                let (px, _) = pixel_of(x + xi, 500.0);
                let want = expected_from_table(px, 310);
                for vector in [false, vector_path()] {
                    let got =
                        raw_readings(w.bitmap(), &FAR_BOX, &mut Heading::new(pose), vector)[k];
                    assert_eq!(got, want, "sensor {k} at gap {gap} mm, vector {vector}");
                    seen.insert(got);
                }
            }
        }
        // The sweep runs through every step of the table, from contact to out of range.
        assert!(seen.contains(&2946) && seen.contains(&0), "{seen:?}");
        assert!(seen.len() >= 10, "{seen:?}");
    }

    #[test]
    fn a_sensor_turned_away_from_the_wall_reads_nothing() {
        let w = smooth();
        let pose = Pose {
            x: 590.0,
            y: 500.0,
            alpha: PI,
        };
        let r = read(w.bitmap(), &FAR_BOX, pose, None);
        // The back sensors 6 and 7 face the right wall at 30.5 mm: both see it.
        assert_eq!(r[..6], [0; 6]);
        assert!(r[6] > 0 && r[6] == r[7]);
    }

    #[test]
    fn the_box_is_visible() {
        let w = smooth();
        let pose = Pose {
            x: 500.0,
            y: 500.0,
            alpha: PI / 2.0,
        };
        let near = Disc {
            x: 500.0,
            y: 450.0,
            r: 20.0,
        };
        let r = read(w.bitmap(), &near, pose, None);
        assert!(r[2] > 0 && r[3] > 0, "{r:?}");
        assert_eq!([r[0], r[5], r[6], r[7]], [0; 4]);
        let none = read(w.bitmap(), &FAR_BOX, pose, None);
        assert_eq!(none, [0; 8]);
    }

    #[test]
    fn the_shortcuts_change_no_reading() {
        use rand::RngExt;
        let w = World::new(&WorldParams::default()).unwrap();
        let mut rng = crate::seed::Seed::new(12).rng();
        let mut seen = 0;
        for _ in 0..20_000 {
            // Robots anywhere in the corridor and beyond its walls' faces, the box near them.
            // A quarter of them on whole or half mm, facing a multiple of pi/8, where
            // offsets land on whole pixels and truncation is at its most delicate.
            let grid = rng.random_range(0..4) == 0;
            let pose = if grid {
                Pose {
                    x: f64::from(rng.random_range(660..1340)) / 2.0,
                    y: f64::from(rng.random_range(40..1960)) / 2.0,
                    alpha: f64::from(rng.random_range(-7..=8)) * PI / 8.0,
                }
            } else {
                Pose {
                    x: rng.random_range(330.0..670.0),
                    y: rng.random_range(20.0..980.0),
                    alpha: rng.random_range(-PI..PI),
                }
            };
            let (d, a): (f64, f64) = (rng.random_range(20.0..110.0), rng.random_range(-PI..PI));
            let the_box = Disc {
                x: pose.x + d * a.cos(),
                y: pose.y + d * a.sin(),
                r: rng.random_range(10.0..35.0),
            };
            let fast = read(w.bitmap(), &the_box, pose, None);
            assert_eq!(read_scalar(w.bitmap(), &the_box, pose, None), fast);
            // Both paths: the vector one (where this machine has it) and the scalar one.
            let paths = [false, vector_path()]
                .map(|v| raw_readings(w.bitmap(), &the_box, &mut Heading::new(pose), v));
            for (k, &reading) in fast.iter().enumerate() {
                let plain = crate::khepera::reference::reading(w.bitmap(), &the_box, pose, k);
                for (sums, vector) in paths.iter().zip([false, vector_path()]) {
                    assert_eq!(
                        sums[k], plain,
                        "sensor {k} at {pose:?}, box {the_box:?}, vector {vector}"
                    );
                }
                assert_eq!(
                    u32::from(reading),
                    plain.min(1023),
                    "sensor {k} at {pose:?}"
                );
                seen += usize::from(plain > 0);
            }
        }
        assert!(seen > 20_000, "only {seen} readings saw anything");
    }

    #[test]
    fn a_kept_heading_reads_as_the_plain_rule_says() {
        use rand::RngExt;
        let w = World::new(&WorldParams::default()).unwrap();
        let mut rng = crate::seed::Seed::new(15).rng();
        let start = Pose {
            x: 500.0,
            y: 500.0,
            alpha: 0.0,
        };
        let mut kept = Heading::new(start);
        for n in 0..4_000 {
            // A heading kept over several moves, then a turn, as a trial keeps it.
            let alpha = test_heading(&mut rng, n);
            for _ in 0..6 {
                let pose = Pose {
                    x: rng.random_range(330.0..670.0),
                    y: rng.random_range(20.0..980.0),
                    alpha,
                };
                let (d, a): (f64, f64) = (rng.random_range(20.0..90.0), rng.random_range(-PI..PI));
                let the_box = Disc {
                    x: pose.x + d * a.cos(),
                    y: pose.y + d * a.sin(),
                    r: 20.0,
                };
                kept.at(pose);
                let plain: [u32; SENSORS] = std::array::from_fn(|k| {
                    crate::khepera::reference::reading(w.bitmap(), &the_box, pose, k)
                });
                for vector in [false, vector_path()] {
                    let sums = raw_readings(w.bitmap(), &the_box, &mut kept, vector);
                    assert_eq!(sums, plain, "{pose:?}, box {the_box:?}, vector {vector}");
                }
            }
        }
    }

    #[test]
    fn poses_off_the_frame_read_as_the_plain_rule_says() {
        let w = World::new(&WorldParams::default()).unwrap();
        let the_box = Disc {
            x: -40.0,
            y: 480.0,
            r: 20.0,
        };
        // Beyond the world's edge, where samples leave the vector path's frame and the
        // scalar path casts them; far off the world, which the vector path does not take;
        // and headings no step makes.
        let poses = [
            (-60.0, 500.0, 0.3),
            (1050.0, 20.0, 2.0),
            (-75.0, -75.0, -2.5),
            (3e6, 500.0, 0.3),
            (-2e9, 7e9, 1.0),
            (500.0, 500.0, f64::NAN),
            // Headings no step makes, far from normalised.
            (480.0, 500.0, 1000.5),
            (520.0, 400.0, -777.0),
        ];
        for pose in poses {
            let pose = Pose {
                x: pose.0,
                y: pose.1,
                alpha: pose.2,
            };
            let plain: [u32; SENSORS] = std::array::from_fn(|k| {
                crate::khepera::reference::reading(w.bitmap(), &the_box, pose, k)
            });
            for vector in [false, vector_path()] {
                let sums = raw_readings(w.bitmap(), &the_box, &mut Heading::new(pose), vector);
                assert_eq!(sums, plain, "{pose:?}, vector {vector}");
            }
        }
    }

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

    #[test]
    fn noise_follows_ksim() {
        let mut rng = crate::seed::Seed::new(9).rng();
        for _ in 0..2000 {
            assert!(noisy(0, Some(&mut rng)) < 7);
            assert!(noisy(6, Some(&mut rng)) < 7);
            assert_eq!(noisy(1023, Some(&mut rng)), 1023);
            assert_eq!(noisy(3069, Some(&mut rng)), 1023);
            let v = noisy(500, Some(&mut rng));
            assert!((450..550).contains(&v), "{v}");
            assert!(noisy(1000, Some(&mut rng)) <= 1023);
        }
        assert_eq!(noisy(3, None), 3);
        assert_eq!(noisy(2046, None), 1023);
    }

    /// The noise of 4 robots' readings drawn side by side is each robot's alone: the same
    /// readings, and each generator left where its own draws leave it. The sums include
    /// every edge of the rule (0, the noise floor, the cap) and the largest a sensor gives.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn noise_drawn_side_by_side_is_each_robots_alone() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let edges = [0, 1, 6, 7, 8, 500, 1021, 1022, 1023, 1024, 1900, 2946, 3069];
        let mut pick = crate::seed::Seed::new(21).rng();
        for round in 0..3000u64 {
            let sums: [[u32; SENSORS]; 4] = std::array::from_fn(|_| {
                std::array::from_fn(|_| {
                    if pick.random_bool(0.5) {
                        edges[pick.random_range(0..edges.len())]
                    } else {
                        pick.random_range(0..3070)
                    }
                })
            });
            let mut alone: [Rng; 4] =
                std::array::from_fn(|l| crate::seed::Seed::new(round).child(l as u64).rng());
            let mut side = alone.clone();
            let expected: [[u16; SENSORS]; 4] = std::array::from_fn(|l| {
                std::array::from_fn(|k| noisy(sums[l][k], Some(&mut alone[l])))
            });
            // SAFETY: the machine has AVX2.
            let got = unsafe {
                let mut lanes = Lanes::load(side.each_ref());
                let got = noisy_lanes(&sums, &mut lanes);
                lanes.store(side.each_mut());
                got
            };
            assert_eq!(got, expected, "round {round}, sums {sums:?}");
            assert_eq!(side, alone, "round {round}: the generators");
        }
    }
}
