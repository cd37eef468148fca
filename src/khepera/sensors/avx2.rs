//! The sensors four at a time, with AVX2: the 8 sensors' pixels and shortcuts, and a
//! sensor's 15 samples.
//!
//! The same IEEE operations in the same order as the scalar path (no fused multiply-add), so
//! the same sums; a sensor whose samples may leave the framed bitmap is cast by the scalar
//! path. Its unsafe functions need AVX2, which the caller detects at run time.

use super::heading::{DIRECTION, Heading, Placed, TURNS, slot};
use super::ksim::{Disc, POSES, RAYS, SENSORS, plain_reading};
use super::scalar::{CENTRE_SLACK, Direction, FAN, WALL_REACH, raw_reading};
use crate::khepera::bitmap::{BLOCKS, Bitmap, FRAME, FRAMED_WORDS, PIXEL, PIXELS};
use std::arch::x86_64::*;
use std::f64::consts::PI;

/// The sum of the 3 rays' values from the set of a sensor's samples that hit (bit `5r + n`
/// for ray `r`'s `n`th sample): each ray is worth its nearest sample that hits.
///
/// By two lookups: the first two rays' sum for the low 10 bits, the last ray's value for
/// the 5 above (see [`FIRST_HITS`]).
#[inline(always)]
fn first_hits(hits: u32) -> u32 {
    let (low, high) = &FIRST_HITS;
    u32::from(low[(hits & 0x3ff) as usize]) + u32::from(high[(hits >> 10 & 0x1f) as usize])
}

/// A ray's value from the set of its 5 samples that hit (bit `n` for the `n`th, nearest
/// first): its nearest sample's value, or 0.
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

/// [`raw_reading`] of all 8 sensors, into `sums` (each sensor that sees nothing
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
            Some(p) => first_hits(unsafe { hits(bitmap, the_box, (px, py), p, walls, box_near) }),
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

/// Bits in a row of the framed bitmap.
const FRAMED_BITS: i32 = 64 * FRAMED_WORDS as i32;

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
/// The machine must have AVX2, and every pixel within [`WALL_REACH`] of the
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
    use super::*;
    use crate::khepera::robot::{Pose, wrap};
    use crate::khepera::sensors::heading::test_heading;
    use crate::khepera::sensors::ksim::sample_pixel;
    use crate::math::sin_cos;

    #[test]
    fn the_identities_place_samples_as_ksims_direction_does() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = crate::seed::Seed::new(14).rng();
        let (mut checked, mut delicate) = (0, 0);
        for n in 0..40_000 {
            let alpha = test_heading(&mut rng, n);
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
                    let (i, j) = sample_pixel(0, 0, exact_c, exact_s, f64::from(sx), f64::from(sy));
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
