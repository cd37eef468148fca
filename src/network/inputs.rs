//! The network's inputs from the sensor readings: each reading scaled to [0, 1] by a table,
//! the left copy's inputs as the sensors are and the right copy's through [`MIRROR`], and the
//! edge detectors, filled into lanes; on x86-64 with AVX2, the same four lanes at a time.
//!
//! `fill_inputs_avx2` writes the same bits as `fill_inputs`, and both write every input.

use super::lanes::Lanes;
#[cfg(target_arch = "x86_64")]
use super::lanes::{COPIES, LANES, store_halves};
use super::topology::{EDGE_PAIRS, MAX_INPUTS, SENSORS};

/// Largest sensor reading; readings are scaled by it into [0, 1]. Larger readings are treated
/// as this value. \[ksim\]
pub const SENSOR_MAX: u16 = 1023;

/// The mirror image of the robot's sensor ring: sensor `i` of the mirrored robot is sensor
/// `MIRROR[i]` of the real one (left and right swapped, front and back kept). [ksim layout,
/// paper: mirror symmetry]
pub const MIRROR: [usize; SENSORS] = [5, 4, 3, 2, 1, 0, 7, 6];

/// Every reading scaled to [0, 1]: `SCALED[s]` is `s / SENSOR_MAX`, the division done once
/// (at compile time, by the same IEEE rule), so that a step looks it up.
const SCALED: [f64; SENSOR_MAX as usize + 1] = {
    let mut t = [0.0; SENSOR_MAX as usize + 1];
    let mut s = 0;
    while s <= SENSOR_MAX as usize {
        t[s] = s as f64 / SENSOR_MAX as f64;
        s += 1;
    }
    t
};

/// The sensor readings scaled to [0, 1] (larger readings as [`SENSOR_MAX`]).
#[inline(always)]
pub(super) fn scale(sensors: &[u16; SENSORS]) -> [f64; SENSORS] {
    sensors.map(|s| SCALED[usize::from(s.min(SENSOR_MAX))])
}

/// The inputs of the copies of `L / 2` robots from their readings (see [`Lanes`]), into
/// `inputs` (every value written): each robot's left copy sees its readings as they are,
/// its right copy through [`MIRROR`]. The left halves are filled robot by robot; each
/// sensor's right half is then its mirror sensor's left half, and the edge detectors are
/// taken across all lanes at once. Written into the caller's array rather than returned,
/// which the compiler copied whole (a tenth of the lanes' step's instructions).
#[inline(always)]
pub(super) fn fill_inputs<const L: usize>(
    sensors: &[[u16; SENSORS]],
    inputs: &mut [Lanes<L>; MAX_INPUTS],
) {
    let robots = L / 2;
    debug_assert_eq!(sensors.len(), robots);
    for (robot, readings) in sensors.iter().enumerate() {
        for (input, scaled) in inputs.iter_mut().zip(scale(readings)) {
            input[robot] = scaled;
        }
    }
    for k in 0..SENSORS {
        let mirrored = inputs[MIRROR[k]];
        inputs[k][robots..].copy_from_slice(&mirrored[..robots]);
    }
    for (n, &(a, b)) in EDGE_PAIRS.iter().enumerate() {
        let (x, y) = (inputs[a], inputs[b]);
        for ((edge, x), y) in inputs[SENSORS + n].iter_mut().zip(x).zip(y) {
            *edge = x - y;
        }
    }
}

/// [`fill_inputs`] of [`LANES`] robots with AVX2: the same values, each the same table
/// entry or the same IEEE difference, in whole vectors of four lanes. The compiler made
/// [`fill_inputs`] one value at a time, each reading extracted, looked up and stored alone,
/// and the network's first loads of four then waited on those single stores.
///
/// The readings are turned sensor by sensor (all four robots' readings of a sensor side by
/// side), each sensor's four scaled readings gathered from [`SCALED`]: the left copies'
/// inputs. A right copy's input is its mirror sensor's left one.
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn fill_inputs_avx2(
    sensors: &[[u16; SENSORS]; LANES],
    inputs: &mut [Lanes<COPIES>; MAX_INPUTS],
) {
    use std::arch::x86_64::*;
    const _: () = assert!(LANES == 4 && SENSORS == 8);
    let cap = _mm_set1_epi16(SENSOR_MAX as i16);
    // SAFETY: each robot's 8 readings are 16 bytes.
    let robot =
        |r: usize| _mm_min_epu16(unsafe { _mm_loadu_si128(sensors[r].as_ptr().cast()) }, cap);
    let (r0, r1, r2, r3) = (robot(0), robot(1), robot(2), robot(3));
    // Sensors 0 to 3, then 4 to 7: each 32-bit unit holds one sensor of two robots.
    let (a, b) = (_mm_unpacklo_epi16(r0, r1), _mm_unpacklo_epi16(r2, r3));
    let (c, d) = (_mm_unpackhi_epi16(r0, r1), _mm_unpackhi_epi16(r2, r3));
    // Each holds two sensors, the four robots' readings of each in 64 bits.
    let pairs = [
        _mm_unpacklo_epi32(a, b),
        _mm_unpackhi_epi32(a, b),
        _mm_unpacklo_epi32(c, d),
        _mm_unpackhi_epi32(c, d),
    ];
    let mut left = [_mm256_setzero_pd(); SENSORS];
    for (p, &pair) in pairs.iter().enumerate() {
        let (low, high) = (
            _mm_cvtepu16_epi32(pair),
            _mm_cvtepu16_epi32(_mm_unpackhi_epi64(pair, pair)),
        );
        // SAFETY: every index is a reading capped at SENSOR_MAX, inside SCALED.
        unsafe {
            left[2 * p] = _mm256_i32gather_pd::<8>(SCALED.as_ptr(), low);
            left[2 * p + 1] = _mm256_i32gather_pd::<8>(SCALED.as_ptr(), high);
        }
    }
    for (k, input) in inputs[..SENSORS].iter_mut().enumerate() {
        store_halves(input, left[k], left[MIRROR[k]]);
    }
    for (input, &(a, b)) in inputs[SENSORS..].iter_mut().zip(&EDGE_PAIRS) {
        store_halves(
            input,
            _mm256_sub_pd(left[a], left[b]),
            _mm256_sub_pd(left[MIRROR[a]], left[MIRROR[b]]),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::lanes::Pair;

    #[test]
    fn the_scaled_readings_are_the_divisions() {
        for s in 0..=SENSOR_MAX {
            let want = f64::from(s) / f64::from(SENSOR_MAX);
            assert_eq!(SCALED[usize::from(s)].to_bits(), want.to_bits(), "{s}");
        }
        assert_eq!(scale(&[5000, 1023, 0, 1, 2, 3, 4, 65535])[0], 1.0);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_lanes_inputs_with_avx2_are_the_portable_ones() {
        use rand::RngExt;
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = crate::seed::Seed::new(9).rng();
        for _ in 0..2_000 {
            let sensors: [[u16; SENSORS]; LANES] = std::array::from_fn(|_| {
                std::array::from_fn(|_| match rng.random_range(0..10) {
                    0 => u16::MAX,
                    1 => rng.random_range(SENSOR_MAX..u16::MAX),
                    _ => rng.random_range(0..=SENSOR_MAX),
                })
            });
            let (mut want, mut got) = (
                [[f64::NAN; COPIES]; MAX_INPUTS],
                [[0.0; COPIES]; MAX_INPUTS],
            );
            fill_inputs(&sensors, &mut want);
            // SAFETY: the machine has AVX2.
            unsafe { fill_inputs_avx2(&sensors, &mut got) };
            let bits =
                |inputs: &[Lanes<COPIES>; MAX_INPUTS]| inputs.map(|lanes| lanes.map(f64::to_bits));
            assert_eq!(bits(&got), bits(&want), "{sensors:?}");
        }
    }

    #[test]
    fn edge_detectors_are_differences_of_neighbours_and_readings_saturate() {
        let sensors = [1023, 0, 512, 100, 2000, 7, 300, 1];
        let mut both: [Pair; MAX_INPUTS] = [[f64::NAN; 2]; MAX_INPUTS];
        fill_inputs(&[sensors], &mut both);
        let (inputs, mirrored): (Vec<f64>, Vec<f64>) = both.iter().map(|&[l, r]| (l, r)).unzip();
        let s = |i: usize| f64::from(sensors[i].min(1023)) / 1023.0;
        assert_eq!(inputs[4], 1.0);
        for (e, &(a, b)) in EDGE_PAIRS.iter().enumerate() {
            assert_eq!(inputs[SENSORS + e], s(a) - s(b));
        }
        assert_eq!(
            &mirrored[..SENSORS],
            &[s(5), s(4), s(3), s(2), s(1), s(0), s(7), s(6)]
        );
        assert_eq!(mirrored[SENSORS], s(5) - s(4));
        assert_eq!(mirrored[SENSORS + 5], s(7) - s(6));
    }
}
