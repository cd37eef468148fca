//! Seeds: a tree of 64-bit seeds and the one named PRNG every random draw comes from.
//!
//! A run never shares a generator between threads. Each unit of work (a run, an island, a
//! birth, an instance, a trial) gets its own [`Seed`], derived from its parent by its index,
//! so that results depend only on *where* a draw happens, never on the order threads run in.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The project's one pseudo-random generator: xoshiro256++ (Blackman and Vigna), portable and
/// fully specified, so the same seed gives the same stream on every platform.
pub type Rng = Xoshiro256PlusPlus;

/// What draws from an [`Rng`] (`random_range`, `random_bool`, ...): `rand`'s, re-exported so
/// that a task can draw from its episode's seed without depending on `rand` itself.
pub use rand::RngExt;

/// A node in the tree of seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Seed(u64);

/// The SplitMix64 finaliser (Steele, Lea and Flood 2014): a bijective 64-bit mix.
const fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// SplitMix64's increment, the golden ratio in 64 bits.
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

impl Seed {
    /// The root of a tree, from a user's seed.
    pub const fn new(seed: u64) -> Self {
        Seed(mix(seed ^ GOLDEN))
    }

    /// The seed of this node's `index`-th child. Children of one parent, and of different
    /// parents, are independent for all practical purposes.
    pub const fn child(self, index: u64) -> Self {
        Seed(mix(self.0.wrapping_add(mix(index
            .wrapping_add(1)
            .wrapping_mul(GOLDEN)))))
    }

    /// The seed of the child at a path of indices (`seed.path(&[run, island, birth])`).
    pub fn path(self, indices: &[u64]) -> Self {
        indices.iter().fold(self, |s, &i| s.child(i))
    }

    /// A generator for this node.
    pub fn rng(self) -> Rng {
        Rng::seed_from_u64(self.0)
    }

    /// The raw value, for records.
    pub const fn value(self) -> u64 {
        self.0
    }
}

/// FNV-1a (Fowler, Noll and Vo), 64 bits: a stable digest of bytes, for names in the seed
/// tree and for the digests that tests pin down.
pub fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Four generators drawn side by side with AVX2, each the very stream it is alone: the
/// lanes of episodes run in lockstep draw their noise together.
#[cfg(target_arch = "x86_64")]
pub(crate) mod lanes {
    use super::Rng;
    use rand::SeedableRng;
    use std::arch::x86_64::*;

    /// The states of 4 xoshiro256++ generators, word by word: `s[w]` holds word `w` of each
    /// generator, generator `l` in 64-bit lane `l`.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Lanes {
        s: [__m256i; 4],
    }

    /// A 4 x 4 matrix of 64-bit words transposed: rows to columns.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn transpose([a, b, c, d]: [__m256i; 4]) -> [__m256i; 4] {
        let (ab_lo, ab_hi) = (_mm256_unpacklo_epi64(a, b), _mm256_unpackhi_epi64(a, b));
        let (cd_lo, cd_hi) = (_mm256_unpacklo_epi64(c, d), _mm256_unpackhi_epi64(c, d));
        [
            _mm256_permute2x128_si256::<0x20>(ab_lo, cd_lo),
            _mm256_permute2x128_si256::<0x20>(ab_hi, cd_hi),
            _mm256_permute2x128_si256::<0x31>(ab_lo, cd_lo),
            _mm256_permute2x128_si256::<0x31>(ab_hi, cd_hi),
        ]
    }

    /// Each 64-bit lane rotated left by `K` bits (`K` and `R` = 64 - `K`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn rotl<const K: i32, const R: i32>(x: __m256i) -> __m256i {
        const { assert!(K + R == 64) };
        _mm256_or_si256(_mm256_slli_epi64::<K>(x), _mm256_srli_epi64::<R>(x))
    }

    impl Lanes {
        /// The 4 generators' states, side by side.
        ///
        /// # Safety
        /// The machine must have AVX2.
        #[target_feature(enable = "avx2")]
        pub(crate) fn load(rngs: [&Rng; 4]) -> Self {
            // `state` is the 4 words, little-endian, as `from_seed` takes them back.
            let rows = rngs.map(|rng| {
                let bytes = rng.state();
                // SAFETY: `bytes` holds 32 bytes.
                unsafe { _mm256_loadu_si256(bytes.as_ptr().cast()) }
            });
            Lanes { s: transpose(rows) }
        }

        /// The generators put back, each where it has got to.
        ///
        /// # Safety
        /// The machine must have AVX2.
        #[target_feature(enable = "avx2")]
        pub(crate) fn store(self, rngs: [&mut Rng; 4]) {
            for (rng, row) in rngs.into_iter().zip(transpose(self.s)) {
                let mut bytes = [0; 32];
                // SAFETY: `bytes` holds 32 bytes.
                unsafe { _mm256_storeu_si256(bytes.as_mut_ptr().cast(), row) };
                // A state read from a generator is never all zeros (xoshiro never reaches
                // it), so `from_seed` takes it as it is.
                *rng = Rng::from_seed(bytes);
            }
        }

        /// Each lane's next output, as xoshiro256++'s `next_u64`, the lanes in `active`
        /// (all ones in a lane) stepped on and the others left as they are.
        #[target_feature(enable = "avx2")]
        fn next_u64(&mut self, active: __m256i) -> __m256i {
            let [s0, s1, s2, s3] = self.s;
            let out = _mm256_add_epi64(rotl::<23, 41>(_mm256_add_epi64(s0, s3)), s0);
            let t = _mm256_slli_epi64::<17>(s1);
            let s2 = _mm256_xor_si256(s2, s0);
            let s3 = _mm256_xor_si256(s3, s1);
            let s1 = _mm256_xor_si256(s1, s2);
            let s0 = _mm256_xor_si256(s0, s3);
            let s2 = _mm256_xor_si256(s2, t);
            let s3 = rotl::<45, 19>(s3);
            for (word, new) in self.s.iter_mut().zip([s0, s1, s2, s3]) {
                *word = _mm256_blendv_epi8(*word, new, active);
            }
            out
        }

        /// Each active lane's `rng.random_range(0..range)` for its range (a `u32` range, 1
        /// or more, in each 64-bit lane), as `rand` draws it: the top 32 bits of an output
        /// times the range, its top half the result; where the product's bottom half lies
        /// above `range.wrapping_neg()`, one more output's product's top half is added to it
        /// and its carry to the result (Canon's method, `rand`'s `sample_single_inclusive`:
        /// its default, biased variant; `rand`'s `unbiased` feature, which this crate does
        /// not enable, would draw again where that sum is `u32::MAX`). The lanes not in
        /// `active` draw nothing and give 0; every result lies below its range (a top half
        /// of range - 1 leaves a bottom half of at most 2^32 - range, so no second draw).
        #[target_feature(enable = "avx2")]
        pub(crate) fn below(&mut self, range: __m256i, active: __m256i) -> __m256i {
            let low32 = _mm256_set1_epi64x(0xffff_ffff);
            let product = |lanes: &mut Self, active| {
                let word = _mm256_srli_epi64::<32>(lanes.next_u64(active));
                _mm256_mul_epu32(word, range)
            };
            let first = product(self, active);
            let mut result = _mm256_and_si256(_mm256_srli_epi64::<32>(first), active);
            let low = _mm256_and_si256(first, low32);
            // low > 2^32 - range, that is low + range > 2^32 (both below 2^33 here).
            let biased = _mm256_and_si256(
                active,
                _mm256_cmpgt_epi64(_mm256_add_epi64(low, range), _mm256_set1_epi64x(1 << 32)),
            );
            if _mm256_testz_si256(biased, biased) == 0 {
                let high = _mm256_srli_epi64::<32>(product(self, biased));
                let carry = _mm256_srli_epi64::<32>(_mm256_add_epi64(low, high));
                result = _mm256_add_epi64(result, _mm256_and_si256(carry, biased));
            }
            result
        }
    }

    #[cfg(test)]
    mod tests {
        use super::super::Seed;
        use super::*;
        use rand::RngExt;

        /// A generator whose next `next_u64` is `out`: xoshiro256++'s output is
        /// rotl(s0 + s3, 23) + s0, so s3 follows from s0 and the output wanted.
        fn about_to_give(out: u64, s0: u64) -> Rng {
            let s3 = out.wrapping_sub(s0).rotate_right(23).wrapping_sub(s0);
            let words = [s0, 0x0123_4567_89ab_cdef, 0xfedc_ba98_7654_3210, s3];
            let mut bytes = [0; 32];
            for (chunk, word) in bytes.chunks_exact_mut(8).zip(words) {
                chunk.copy_from_slice(&word.to_le_bytes());
            }
            Rng::from_seed(bytes)
        }

        #[test]
        fn lanes_draw_what_each_generator_draws_alone() {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let mut pick = Seed::new(11).rng();
            let ranges = [1, 2, 7, 100, 200, 2000, 3_000_000_000, u32::MAX];
            for round in 0..2_000u64 {
                let mut alone: [Rng; 4] =
                    std::array::from_fn(|l| Seed::new(round).child(l as u64).rng());
                let mut side = alone.clone();
                // SAFETY: the machine has AVX2.
                let mut lanes = unsafe { Lanes::load(side.each_ref()) };
                for _ in 0..12 {
                    let range: [u32; 4] = std::array::from_fn(|_| ranges[pick.random_range(0..8)]);
                    let active: [bool; 4] = std::array::from_fn(|_| pick.random_bool(0.7));
                    let expected: [u64; 4] = std::array::from_fn(|l| {
                        if active[l] {
                            u64::from(alone[l].random_range(0..range[l]))
                        } else {
                            0
                        }
                    });
                    let mut got = [0u64; 4];
                    // SAFETY: the machine has AVX2.
                    unsafe {
                        let r = _mm256_loadu_si256(range.map(u64::from).as_ptr().cast());
                        let a = _mm256_loadu_si256(
                            active.map(|a| if a { -1i64 } else { 0 }).as_ptr().cast(),
                        );
                        _mm256_storeu_si256(got.as_mut_ptr().cast(), lanes.below(r, a));
                    }
                    assert_eq!(got, expected, "round {round}, ranges {range:?}");
                }
                // SAFETY: the machine has AVX2.
                unsafe { lanes.store(side.each_mut()) };
                assert_eq!(side, alone, "round {round}: the generators put back");
            }
        }

        /// The second draw of Canon's method, which a range of 2000 takes once in about
        /// 2 million draws: generators made to give a product's bottom half above the
        /// bound, and just below it.
        #[test]
        fn lanes_take_the_second_draw_where_rand_does() {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let range = 2000u32;
            // The top 32 bits x of an output give a bottom half x * range mod 2^32; the
            // largest bottom halves come from x just below a multiple of 2^32 / range, and
            // x = m 2^28 - 1 gives exactly the bound, 2^32 - 2000 (not above it: one draw).
            let near: Vec<u64> = (1..40u64)
                .flat_map(|m| {
                    let x = (m << 32) / u64::from(range);
                    [x - 1, x, x + 1]
                })
                .chain((1..16u64).map(|m| (m << 28) - 1))
                .filter(|&x| x < 1 << 32)
                .collect();
            let mut seen_biased = 0;
            for (n, &x) in near.iter().enumerate() {
                let low = (x * u64::from(range)) & 0xffff_ffff;
                seen_biased += usize::from(low > u64::from(range.wrapping_neg()));
                let mut alone: [Rng; 4] = std::array::from_fn(|l| {
                    about_to_give(x << 32 | 77, n as u64 * 4 + l as u64 + 1)
                });
                let mut side = alone.clone();
                // SAFETY: the machine has AVX2.
                let mut lanes = unsafe { Lanes::load(side.each_ref()) };
                let mut got = [0u64; 4];
                // SAFETY: the machine has AVX2, and `got` holds 4 u64s.
                unsafe {
                    let drawn =
                        lanes.below(_mm256_set1_epi64x(i64::from(range)), _mm256_set1_epi64x(-1));
                    _mm256_storeu_si256(got.as_mut_ptr().cast(), drawn);
                }
                let expected = alone
                    .each_mut()
                    .map(|r| u64::from(r.random_range(0..range)));
                assert_eq!(got, expected, "x = {x}");
                // SAFETY: the machine has AVX2.
                unsafe { lanes.store(side.each_mut()) };
                assert_eq!(side, alone, "x = {x}: the generators put back");
            }
            assert!(seen_biased > 20, "only {seen_biased} biased first draws");
            assert!(
                near.iter()
                    .any(|&x| (x * u64::from(range)) & 0xffff_ffff
                        == u64::from(range.wrapping_neg())),
                "no first draw on the bound itself"
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn children_differ_from_each_other_and_from_the_parent() {
        let root = Seed::new(7);
        let mut seen = std::collections::HashSet::new();
        seen.insert(root);
        for i in 0..1000 {
            assert!(seen.insert(root.child(i)), "child {i} repeats a seed");
        }
        assert_ne!(root.child(0).child(1), root.child(1).child(0));
    }

    #[test]
    fn the_same_seed_gives_the_same_stream() {
        let draws = |seed: u64| {
            let mut r = Seed::new(seed).rng();
            (0..8).map(|_| r.random::<u64>()).collect::<Vec<_>>()
        };
        let (a, b, c) = (draws(42), draws(42), draws(43));
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn path_is_repeated_child() {
        let s = Seed::new(1);
        assert_eq!(s.path(&[3, 4]), s.child(3).child(4));
        assert_eq!(s.path(&[]), s);
    }

    /// A golden value: the tree must not change silently between versions, since records
    /// store seeds and reruns must reproduce them.
    #[test]
    fn the_tree_is_stable() {
        let mut r = Seed::new(2001).child(5).rng();
        let v: u64 = r.random();
        assert_eq!(v, GOLDEN_FIRST_DRAW);
    }
    const GOLDEN_FIRST_DRAW: u64 = 16_515_586_383_405_218_326;
}
