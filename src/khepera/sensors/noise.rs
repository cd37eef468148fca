//! KSim's noise on a sensor's sum: background noise below the floor, the cap at
//! [`MAX_READING`], a multiplicative factor in between ([`noisy`]); on x86-64 with AVX2, the
//! same for 4 robots side by side from their generators' lanes (`noisy_lanes`).
//!
//! Each robot's readings and draws side by side are those it gets alone: the same values, and
//! its generator left where its own draws leave it.

use super::ksim::{MAX_READING, SENSORS};
use crate::khepera::robot::Noise;
use crate::seed::Rng;
#[cfg(target_arch = "x86_64")]
use crate::seed::lanes::Lanes;
use rand::RngExt;

/// Below this sum a noisy reading is replaced by uniform background noise 0..=6. \[ksim\]
const NOISE_FLOOR: u32 = 7;
/// A noisy reading is scaled by `0.9 + k / 10000` with k uniform in 0..2000 (KSim's
/// `0.90 + Rnd(2000) / 10000.0`), then truncated. \[ksim\]
static READING_NOISE: Noise<2000> = Noise::new(0.9, 10000.0);

/// KSim's noise on a sum of rays: background noise below 7, saturation above 1022, a
/// multiplicative factor in between. Without a generator the sum is only capped.
#[inline(always)]
pub(in crate::khepera) fn noisy(sum: u32, rng: Option<&mut Rng>) -> u16 {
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
/// [`read`]: super::read
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(in crate::khepera) fn noisy_lanes(
    sums: &[[u32; SENSORS]; 4],
    lanes: &mut Lanes,
) -> [[u16; SENSORS]; 4] {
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

#[cfg(test)]
mod tests {
    use super::*;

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
