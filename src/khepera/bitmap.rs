//! The world as KSim sees it: a bitmap of 2 mm pixels, wall or free, with a map of each
//! block's clearance, and the tests of points and discs against it. A leaf: it knows nothing
//! of bricks, robots or the box.
//!
//! Frame \[ksim\]: x to the right, y downwards, mm; a pixel is 2 mm square, pixel (i, j) covers
//! x in [2i, 2i + 2) and y in [2j, 2j + 2). Everything outside the world counts as wall.

use crate::math::hypot;

/// The world is a square of this side, mm. \[ksim\]
pub const WORLD_SIZE: f64 = 1000.0;
/// Side of one bitmap pixel, mm. \[ksim\]
pub const PIXEL: f64 = 2.0;
/// Pixels along each side of the bitmap: 500. \[ksim\]
pub const PIXELS: i32 = 500;

/// 64-bit words per bitmap row.
const WORDS_PER_ROW: usize = (PIXELS as usize).div_ceil(64);

/// Side of a block of the clearance map, in pixels.
pub(super) const BLOCK: i32 = 4;
pub(super) const BLOCKS: i32 = (PIXELS + BLOCK - 1) / BLOCK;

/// Zero bytes after the clearance map, so that a 32-bit load at any block's byte stays inside
/// it (the sensors' vector path gathers clearances four bytes at a time).
const CLEARANCE_PAD: usize = 3;

/// Clearances are counted up to this many pixels; anything farther is "far".
pub(super) const CLEARANCE_CAP: u8 = 64;

/// The bitmap of wall pixels, one bit each (about 31 KB), with a map that lets the hot paths
/// skip work that provably finds nothing, and changes no result:
/// for each block of 4 x 4 pixels its clearance, the least
/// Chebyshev distance in pixels from a pixel of the block to the nearest wall pixel or the
/// world's edge. (Blocks, not pixels, so that the map is 16 KB and stays in cache beside the
/// bitmap: a map per pixel is faster to consult only in theory.)
#[derive(Clone, Debug)]
pub struct Bitmap {
    bits: Vec<u64>,
    clearance: Vec<u8>,
    /// The wall pixels again, framed by [`FRAME`] pixels of wall on every side (outside the
    /// world everything is wall), so that the sensors' vector path looks its samples up
    /// without testing where they lie: row j + FRAME, bit i + FRAME for pixel (i, j).
    #[cfg(target_arch = "x86_64")]
    framed: Vec<u64>,
}

/// The frame of [`Bitmap::framed`], pixels: a word's width.
#[cfg(target_arch = "x86_64")]
pub(super) const FRAME: i32 = 64;
/// Pixels along each side of the framed bitmap, and 64-bit words per framed row.
#[cfg(target_arch = "x86_64")]
const FRAMED: i32 = PIXELS + 2 * FRAME;
#[cfg(target_arch = "x86_64")]
pub(super) const FRAMED_WORDS: usize = (FRAMED as usize).div_ceil(64);

impl Bitmap {
    pub(super) fn empty() -> Self {
        Bitmap {
            // A row of padding after the last, for `window` (a word) and the discs' rows
            // (`visit_disc_walls`: a row's worth from any word of the last row).
            bits: vec![0; WORDS_PER_ROW * (PIXELS as usize + 1)],
            clearance: vec![0; (BLOCKS * BLOCKS) as usize + CLEARANCE_PAD],
            #[cfg(target_arch = "x86_64")]
            framed: Vec::new(),
        }
    }

    /// Whether every pixel within `reach` pixels of pixel (i, j) along either axis lies in
    /// the frame of [`Bitmap::framed`], so that it may be looked up there.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) fn frames(&self, i: i32, j: i32, reach: i32) -> bool {
        let inside = |v: i32| v >= reach - FRAME && v < PIXELS + FRAME - reach;
        inside(i) && inside(j)
    }

    /// The framed bitmap's words: pixel (i, j) in the frame (see [`Bitmap::frames`]) is bit
    /// (i + FRAME) % 64 of word (j + FRAME) * FRAMED_WORDS + (i + FRAME) / 64.
    #[cfg(target_arch = "x86_64")]
    pub(super) fn framed_words(&self) -> &[u64] {
        &self.framed
    }

    /// Once every wall pixel is set: measure every pixel's clearance (the two-pass distance
    /// transform with the 3 x 3 mask of ones, exact for the Chebyshev distance; outside the
    /// world counts as wall) and, for the sensors' vector path, frame the wall pixels.
    pub(super) fn measure_clearance(&mut self) {
        #[cfg(target_arch = "x86_64")]
        {
            self.framed = vec![0; FRAMED_WORDS * FRAMED as usize];
            for j in -FRAME..PIXELS + FRAME {
                for i in -FRAME..PIXELS + FRAME {
                    if self.occupied(i, j) {
                        let (c, r) = ((i + FRAME) as usize, (j + FRAME) as usize);
                        self.framed[r * FRAMED_WORDS + (c >> 6)] |= 1 << (c & 63);
                    }
                }
            }
        }
        // The pixels with a border of wall one pixel wide (outside the world is wall), row
        // by row: pixel (i, j) at (j + 1) * w + i + 1.
        let (n, w) = (PIXELS as usize, PIXELS as usize + 2);
        let mut d = vec![0u8; w * w];
        for j in 0..n {
            for i in 0..n {
                if !self.occupied(i as i32, j as i32) {
                    d[(j + 1) * w + i + 1] = CLEARANCE_CAP;
                }
            }
        }
        // Forward over the pixels with the neighbours already visited, then backward.
        for j in 1..=n {
            for p in j * w + 1..=j * w + n {
                let m = d[p - w - 1].min(d[p - w]).min(d[p - w + 1]).min(d[p - 1]);
                d[p] = d[p].min(m.saturating_add(1));
            }
        }
        for j in (1..=n).rev() {
            for p in (j * w + 1..=j * w + n).rev() {
                let m = d[p + w + 1].min(d[p + w]).min(d[p + w - 1]).min(d[p + 1]);
                d[p] = d[p].min(m.saturating_add(1));
            }
        }
        let at = |i: i32, j: i32| (j as usize + 1) * w + i as usize + 1;
        self.clearance = (0..BLOCKS * BLOCKS)
            .map(|b| {
                let (bi, bj) = (b % BLOCKS * BLOCK, b / BLOCKS * BLOCK);
                let rows = bj..(bj + BLOCK).min(PIXELS);
                rows.flat_map(|j| (bi..(bi + BLOCK).min(PIXELS)).map(move |i| (i, j)))
                    .map(|(i, j)| d[at(i, j)])
                    .min()
                    .unwrap_or(0)
            })
            .chain([0; CLEARANCE_PAD])
            .collect();
    }

    /// The clearance map: block (bi, bj) at byte bj * BLOCKS + bi, then [`CLEARANCE_PAD`]
    /// bytes of padding.
    #[cfg(target_arch = "x86_64")]
    pub(super) fn clearance_blocks(&self) -> &[u8] {
        &self.clearance
    }

    /// A lower bound (within 3 pixels) on the Chebyshev distance in pixels from pixel (i, j)
    /// to the nearest wall pixel or the world's edge, capped at 64: every pixel nearer than
    /// this is free.
    #[inline(always)]
    pub(crate) fn clearance(&self, i: i32, j: i32) -> u8 {
        if (i as u32) < PIXELS as u32 && (j as u32) < PIXELS as u32 {
            self.clearance[((j / BLOCK) * BLOCKS + i / BLOCK) as usize]
        } else {
            0
        }
    }

    /// A digest of the wall pixels (FNV-1a of the bitmap's words), to tell whether two
    /// bitmaps are the same.
    pub fn digest(&self) -> u64 {
        crate::seed::fnv1a(
            self.bits[..WORDS_PER_ROW * PIXELS as usize]
                .iter()
                .flat_map(|w| w.to_le_bytes()),
        )
    }

    /// Set every pixel whose centre is `inside`, of those whose centres lie in the rectangle
    /// x0..x1, y0..y1 (mm), clipped to the world.
    pub(super) fn fill(
        &mut self,
        (x0, x1, y0, y1): (f64, f64, f64, f64),
        inside: impl Fn(f64, f64) -> bool,
    ) {
        let lo = |v: f64| ((v / PIXEL).floor() as i32).clamp(0, PIXELS - 1);
        for j in lo(y0)..=lo(y1) {
            for i in lo(x0)..=lo(x1) {
                let (cx, cy) = pixel_centre(i, j);
                if inside(cx, cy) {
                    self.set(i, j);
                }
            }
        }
    }

    fn set(&mut self, i: i32, j: i32) {
        self.bits[j as usize * WORDS_PER_ROW + (i as usize >> 6)] |= 1 << (i & 63);
    }

    /// Whether pixel (i, j) is wall; outside the world everything is.
    #[inline(always)]
    pub fn occupied(&self, i: i32, j: i32) -> bool {
        if (i as u32) >= PIXELS as u32 || (j as u32) >= PIXELS as u32 {
            return true;
        }
        let word = self.bits[j as usize * WORDS_PER_ROW + (i as usize >> 6)];
        (word >> (i & 63)) & 1 == 1
    }

    /// Pixels `lo..lo + len` of row `j` (`len` from 1 to 64, and `lo + len - 1` an `i32`), bit
    /// k for pixel lo + k; pixels outside the world are wall.
    #[inline(always)]
    fn window(&self, j: i32, lo: i32, len: u32) -> u64 {
        let hi = lo + (len as i32 - 1);
        if !(lo >= 0 && hi < PIXELS && (0..PIXELS).contains(&j)) {
            return (0..len)
                .filter(|&k| self.occupied(lo + k as i32, j))
                .fold(0, |w, k| w | 1 << k);
        }
        let at = j as usize * WORDS_PER_ROW + (lo as usize >> 6);
        joined([self.bits[at], self.bits[at + 1]], lo as u32 & 63) & (u64::MAX >> (64 - len))
    }

    /// Visit the wall pixels whose centres lie strictly inside the disc, each once and row by
    /// row (within a row in no set order): `visit(i, j)` for each until it returns true (and
    /// then so does this).
    ///
    /// Only the wall pixels across the disc's width are visited, a set bit at a time, and
    /// each is tested against the disc as the plain rule tests it; open pixels cost nothing.
    /// (Near a wall only a few of a row's pixels are wall, so this is cheaper than working
    /// out each row's chord, which takes a square root: measured, docs/SPEED.md.) A disc
    /// inside the world and at most 64 pixels wide, the box's case, takes each row's pixels
    /// by the same two words and shift, without a bounds test, and tests on each side of the
    /// centre only the wall pixels inside and the first outside (see [`centre_split`]).
    #[inline(always)]
    fn visit_disc_walls(
        &self,
        (x, y, r): (f64, f64, f64),
        mut visit: impl FnMut(i32, i32) -> bool,
    ) -> bool {
        let (j0, j1) = (floor_i32((y - r) / PIXEL), floor_i32((y + r) / PIXEL));
        let (lo, hi) = (
            floor_i32((x - r) / PIXEL - 0.5),
            ceil_i32((x + r) / PIXEL - 0.5),
        );
        let r2 = r * r;
        // The wall pixels of row j from lo to hi, tested as the plain rule tests them.
        let mut visit_row = |j: i32, c: i32, mut bits: u64| {
            let dy2 = (pixel_centre(0, j).1 - y).powi(2);
            while bits != 0 {
                let i = c + bits.trailing_zeros() as i32;
                bits &= bits - 1;
                if (pixel_centre(i, 0).0 - x).powi(2) + dy2 < r2 && visit(i, j) {
                    return true;
                }
            }
            false
        };
        if lo >= 0 && hi < PIXELS && hi - lo < 64 && j0 >= 0 && j1 < PIXELS {
            // The common case, a disc inside the world at most 64 pixels wide: every row's
            // window has the same words and shift, and no row needs a bounds test.
            let (shift, mask) = (lo as u32 & 63, u64::MAX >> (63 - (hi - lo) as u32));
            let first = j0 as usize * WORDS_PER_ROW + (lo as usize >> 6);
            // A row's worth of words from the one holding lo, row by row (the padding row
            // completes the last): that word and the next, joined as `window` joins them.
            let rows = self.bits[first..].chunks_exact(WORDS_PER_ROW);
            // Rows j0..=j1 (none if j1 < j0), counted without `RangeInclusive`'s end flag.
            let count = (j1 - j0 + 1).max(0) as usize;
            debug_assert!(rows.len() >= count, "a row for each of j0..=j1");
            let rows = rows.take(count).zip(j0..);
            // Bit k of a row for pixel lo + k: below `split`, the pixels whose centres lie
            // left of the disc's (see `centre_split`).
            let split = (centre_split(x) - lo).clamp(0, 64) as u32;
            let left_of = u64::MAX.checked_shr(64 - split).unwrap_or(0);
            for (row, j) in rows {
                let bits = joined([row[0], row[1]], shift) & mask;
                if bits == 0 {
                    continue;
                }
                let dy2 = (pixel_centre(0, j).1 - y).powi(2);
                let inside = |i: i32| (pixel_centre(i, 0).0 - x).powi(2) + dy2 < r2;
                // A side's pixels from the one nearest the centre (`nearest` finds its bit)
                // outwards, up to the first outside the disc: the pixels beyond it are
                // outside too (`centre_split`). True once `visit` is.
                let mut walk = |mut side: u64, nearest: fn(u64) -> u32| {
                    while side != 0 {
                        let k = nearest(side);
                        let i = lo + k as i32;
                        if !inside(i) {
                            return false;
                        }
                        if visit(i, j) {
                            return true;
                        }
                        side &= !(1 << k);
                    }
                    false
                };
                if walk(bits & left_of, |b| 63 - b.leading_zeros())
                    || walk(bits & !left_of, u64::trailing_zeros)
                {
                    return true;
                }
            }
            return false;
        }
        for j in j0..=j1 {
            // Windows of up to 64 pixels from lo to hi; counted in i64, since a disc far off
            // the world has its span saturated at the ends of i32.
            let mut c = lo;
            loop {
                let left = i64::from(hi) - i64::from(c);
                let bits = self.window(j, c, (left + 1).min(64) as u32);
                if visit_row(j, c, bits) {
                    return true;
                }
                if left < 64 {
                    break;
                }
                c += 64;
            }
        }
        false
    }

    /// Whether a disc overlaps wall: some wall pixel's centre lies strictly inside it.
    pub fn disc_hits_wall(&self, x: f64, y: f64, r: f64) -> bool {
        !self.clear_of(x, y, r) && self.visit_disc_walls((x, y, r), |_, _| true)
    }

    /// Whether a disc is provably clear of wall: every pixel it can touch lies within
    /// r / 2 + 1 pixels of its centre's pixel along either axis, nearer than the nearest
    /// wall. (Truncation finds the centre's pixel wherever this can pass: inside the world,
    /// x and y > 0.)
    fn clear_of(&self, x: f64, y: f64, r: f64) -> bool {
        let (ci, cj) = ((x / PIXEL) as i32, (y / PIXEL) as i32);
        f64::from(self.clearance(ci, cj)) > r / PIXEL + 1.0
    }

    /// The unit normal pointing from the wall pixels inside a disc to its centre (the
    /// direction away from the wall), or `None` if the disc is clear or the normal is undefined.
    pub(crate) fn wall_normal(&self, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
        if self.clear_of(x, y, r) {
            return None;
        }
        let (mut n, mut sum_i, mut sum_j) = (0i64, 0i64, 0i64);
        self.visit_disc_walls((x, y, r), |i, j| {
            n += 1;
            sum_i += i64::from(i);
            sum_j += i64::from(j);
            false
        });
        if n == 0 {
            return None;
        }
        // Pixel centres are at 2i + 1 and 2j + 1 mm: their sums are exact in integers.
        let n = n as f64;
        let (sx, sy) = ((2 * sum_i) as f64 + n, (2 * sum_j) as f64 + n);
        let (dx, dy) = (x - sx / n, y - sy / n);
        let len = hypot(dx, dy);
        (len > NORMAL_UNDEFINED).then(|| (dx / len, dy / len))
    }
}

/// The 64 bits from bit `shift` of `words[0]` on: the word holding a window's first pixel and
/// the next one, which fills the top bits (of the same row, or, past the row's last pixel and
/// so masked off by the caller, the next row's first word or the padding row after the last).
/// Bits `shift..shift + 64` of the two words as one 128-bit number, by one double shift.
#[inline(always)]
fn joined(words: [u64; 2], shift: u32) -> u64 {
    ((u128::from(words[1]) << 64 | u128::from(words[0])) >> shift) as u64
}

/// The first pixel whose centre lies at or right of `x`, so that the plain rule's test of a
/// pixel against a disc centred at `x` grows or stays from there on along a row, and shrinks
/// or stays up to there: left of `x`, `cx - x` is negative and grows with `cx`, so its
/// rounded square and the rounded sum with the row's term shrink or stay (rounding is
/// monotone); right of it they grow or stay. So on each side the wall pixels inside the disc
/// are those nearest the centre, up to the first outside. (`x / PIXEL` is exact, so its floor
/// is the pixel holding `x`, whose centre lies within half a pixel of it.)
#[inline(always)]
fn centre_split(x: f64) -> i32 {
    let holding = floor_i32(x / PIXEL);
    holding + i32::from(pixel_centre(holding, 0).0 < x)
}

/// A wall normal is undefined when the centroid of the wall pixels inside a disc lies this
/// near its centre, mm: the disc is then as much in the wall on every side. \[default\]
pub(super) const NORMAL_UNDEFINED: f64 = 1e-9;

/// `v.floor() as i32`, without a call to the C library (which baseline x86-64 makes for
/// `floor`): the same value for every input, NaN and the saturated ends included.
#[inline(always)]
pub(super) fn floor_i32(v: f64) -> i32 {
    let t = v as i32;
    if f64::from(t) > v {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// `v.ceil() as i32`, as [`floor_i32`] is `floor`.
#[inline(always)]
pub(super) fn ceil_i32(v: f64) -> i32 {
    let t = v as i32;
    if f64::from(t) < v {
        t.saturating_add(1)
    } else {
        t
    }
}

/// The centre of pixel (i, j), mm.
#[inline(always)]
pub fn pixel_centre(i: i32, j: i32) -> (f64, f64) {
    ((i as f64 + 0.5) * PIXEL, (j as f64 + 0.5) * PIXEL)
}

/// The pixel a point lies in, as KSim finds it: truncate to whole mm, then halve.
#[inline(always)]
pub fn pixel_of(x: f64, y: f64) -> (i32, i32) {
    ((x as i32) / 2, (y as i32) / 2)
}
