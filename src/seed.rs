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
