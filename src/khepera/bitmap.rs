//! The world as KSim sees it: a bitmap of 2 mm pixels, wall or free, with a map of each
//! block's clearance, and the tests of points and discs against it. A leaf: it knows nothing
//! of bricks, robots or the box.
//!
//! Frame \[ksim\]: x to the right, y downwards, mm; a pixel is 2 mm square, pixel (i, j) covers
//! x in [2i, 2i + 2) and y in [2j, 2j + 2). Everything outside the world counts as wall.

use crate::math::hypot;
use std::sync::OnceLock;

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
    /// The radius of the discs that [`DiscWalls`] serves (the box's), if any.
    disc_radius: Option<f64>,
    /// Each pixel's wall pixels for discs of `disc_radius` centred in it, made a block at a
    /// time, at the first disc centred there.
    disc_walls: OnceLock<DiscWalls>,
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
            disc_radius: None,
            disc_walls: OnceLock::new(),
        }
    }

    /// Let [`DiscWalls`] serve the wall tests of discs of radius `r` (the box's): once every
    /// wall pixel is set.
    pub(super) fn serve_discs(&mut self, r: f64) {
        self.disc_radius = (r > 0.0 && DiscWalls::rows(r).is_some()).then_some(r);
        self.disc_walls = OnceLock::new();
    }

    /// The wall pixels' centres (mm) that a disc of radius `r` centred at (x, y) may hold, a
    /// superset of those it holds, where [`DiscWalls`] serves it (`r` its radius, and the
    /// disc's pixel one it keeps candidates for).
    #[inline(always)]
    fn disc_candidates(&self, x: f64, y: f64, r: f64) -> Option<&[Run]> {
        if self.disc_radius?.to_bits() != r.to_bits() {
            return None;
        }
        let walls = self.disc_walls.get_or_init(|| DiscWalls::new(r));
        walls.at(self, r, disc_pixel(x, y))
    }

    /// Whether a disc of radius `r` centred at (x, y) would be tested by its pixel's
    /// candidates ([`DiscWalls`]), where it is not provably clear.
    #[cfg(test)]
    pub(super) fn serves_disc(&self, x: f64, y: f64, r: f64) -> bool {
        self.disc_candidates(x, y, r).is_some()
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
    /// inside the world and at most 64 pixels wide (as the box's are, where its candidates
    /// do not serve it: see [`DiscWalls`]), takes each row's pixels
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
    ///
    /// Inlined as far as the clearance test, as [`Bitmap::wall_normal`] is.
    #[inline(always)]
    pub fn disc_hits_wall(&self, x: f64, y: f64, r: f64) -> bool {
        !self.clear_of(x, y, r) && self.disc_near_hits_wall(x, y, r)
    }

    /// [`Bitmap::disc_hits_wall`] of a disc that the clearance does not prove clear.
    #[inline(never)]
    fn disc_near_hits_wall(&self, x: f64, y: f64, r: f64) -> bool {
        match self.disc_candidates(x, y, r) {
            Some(walls) => walls_inside(walls, (x, y, r)).0 > 0,
            None => self.visit_disc_walls((x, y, r), |_, _| true),
        }
    }

    /// Whether a disc is provably clear of wall: every pixel it can touch lies within
    /// r / 2 + 1 pixels of its centre's pixel along either axis, nearer than the nearest
    /// wall. (Truncation finds the centre's pixel wherever this can pass: inside the world,
    /// x and y > 0.)
    #[inline(always)]
    pub(super) fn clear_of(&self, x: f64, y: f64, r: f64) -> bool {
        let (ci, cj) = disc_pixel(x, y);
        f64::from(self.clearance(ci, cj)) > r / PIXEL + 1.0
    }

    /// The unit normal pointing from the wall pixels inside a disc to its centre (the
    /// direction away from the wall), or `None` if the disc is clear or the normal is undefined.
    ///
    /// Inlined as far as the clearance test, which turns most discs away; the rest is
    /// [`Bitmap::wall_normal_near`].
    #[inline(always)]
    pub(crate) fn wall_normal(&self, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
        if self.clear_of(x, y, r) {
            return None;
        }
        self.wall_normal_near(x, y, r)
    }

    /// [`Bitmap::wall_normal`] of a disc that the clearance does not prove clear.
    #[inline(never)]
    fn wall_normal_near(&self, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
        // Pixel centres are at 2i + 1 and 2j + 1 mm: their sums are exact in integers.
        let (n, sum_x, sum_y) = match self.disc_candidates(x, y, r) {
            Some(walls) => walls_inside(walls, (x, y, r)),
            None => {
                let (mut n, mut sum_x, mut sum_y) = (0i64, 0i64, 0i64);
                self.visit_disc_walls((x, y, r), |i, j| {
                    n += 1;
                    sum_x += 2 * i64::from(i) + 1;
                    sum_y += 2 * i64::from(j) + 1;
                    false
                });
                (n, sum_x, sum_y)
            }
        };
        if n == 0 {
            return None;
        }
        let n = n as f64;
        let (dx, dy) = (x - sum_x as f64 / n, y - sum_y as f64 / n);
        let len = hypot(dx, dy);
        (len > NORMAL_UNDEFINED).then(|| (dx / len, dy / len))
    }
}

/// The pixel whose candidates serve a disc centred at (x, y), and whose clearance
/// [`Bitmap::clear_of`] consults: (x, y) truncated to whole pixels.
#[inline(always)]
fn disc_pixel(x: f64, y: f64) -> (i32, i32) {
    ((x / PIXEL) as i32, (y / PIXEL) as i32)
}

/// The most wall pixels a block of [`DiscWalls`] gathers for its pixels. A block with more
/// (one deep in a wall) leaves its discs to the row walk (`Bitmap::visit_disc_walls`).
/// \[default\]
const BLOCK_CANDIDATES: usize = 255;

/// Each pixel's candidates are tested this many at a time: its list is padded to a
/// multiple of it with [`FAR`].
const CANDIDATE_RUN: usize = 4;

/// A run of candidates' centres (see [`DiscWalls`]), mm.
type Run = [(i16, i16); CANDIDATE_RUN];

/// The padding of a pixel's candidates: a centre no disc of the world reaches.
const FAR: (i16, i16) = (i16::MIN, i16::MIN);

/// How far, mm, from a pixel's centre a wall pixel's centre may lie and still be inside a
/// disc of radius `r` centred anywhere in the pixel: `r` and the pixel's half-diagonal, and
/// half a millimetre more, far beyond the rounding of the plain rule's test.
///
/// A centre at x, y >= 0 truncates to its pixel, so lies within it. A centre with x or y
/// in (-2, 0), or NaN, truncates to column or row 0 without lying in that pixel: it is safe
/// only because no block at the world's edge keeps candidates (see [`DiscWalls::block`]).
fn pixel_reach(r: f64) -> f64 {
    r + std::f64::consts::SQRT_2 * PIXEL / 2.0 + 0.5
}

/// How far, mm, from a block's centre a wall pixel's centre may lie and be within
/// [`pixel_reach`] of one of the block's pixels' centres: that reach and the farthest
/// pixel centre's distance from the block's, and half a millimetre more.
fn block_reach(r: f64) -> f64 {
    pixel_reach(r) + std::f64::consts::SQRT_2 * f64::from(BLOCK - 1) * PIXEL / 2.0 + 0.5
}

/// For discs of one radius (the box's): each pixel's candidates, the wall pixels whose
/// centres lie within [`pixel_reach`] of the pixel's centre. Every wall pixel inside a disc
/// centred in the pixel is among them, so the plain rule's test of each finds the same set
/// as the row walk does.
///
/// Made a block of the clearance map at a time (its 16 pixels from the wall pixels within
/// [`block_reach`] of the block's centre), when a disc centred in it first asks. A block
/// near the world's edge (outside it everything is wall) or with more than
/// [`BLOCK_CANDIDATES`] leaves its discs to the row walk, and so do discs of radii above
/// about 53 mm, whose blocks' rows would not fit a window ([`DiscWalls::rows`]).
#[derive(Clone)]
struct DiscWalls {
    /// Per block, at `bj * BLOCKS + bi`.
    blocks: Vec<OnceLock<Option<Box<BlockWalls>>>>,
    /// Row `dj` (from a block's first, `-rows..BLOCK + rows`) of the pixels within
    /// [`block_reach`] of the block's centre: from `spans[dj + rows].0` to `.1` pixels
    /// right of the block's first (none where the first is greater).
    spans: Vec<(i32, i32)>,
    rows: i32,
}

/// A block's pixels' candidates: pixel `(u, v)` of the block (`p = v * BLOCK + u`) has the
/// runs `runs[starts[p]..starts[p + 1]]`.
#[derive(Clone, Debug)]
struct BlockWalls {
    starts: [u16; (BLOCK * BLOCK) as usize + 1],
    runs: Vec<Run>,
}

/// The blocks made so far, rather than all 15,625 of them.
impl std::fmt::Debug for DiscWalls {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let made = self.blocks.iter().filter(|b| b.get().is_some()).count();
        f.debug_struct("DiscWalls")
            .field("blocks_made", &made)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

impl DiscWalls {
    /// The rows a block's candidates span either side of it, for discs of radius `r`; `None`
    /// where they would not fit a window of 64 pixels.
    fn rows(r: f64) -> Option<i32> {
        let rows = (block_reach(r) / PIXEL).ceil();
        (2.0 * rows + f64::from(BLOCK) <= 64.0).then_some(rows as i32)
    }

    fn new(r: f64) -> Self {
        let rows = Self::rows(r).expect("served only for radii whose rows fit");
        let reach = block_reach(r);
        let offsets = -rows..BLOCK + rows;
        // The block's centre lies 4 mm right of and below its first pixel's corner: pixel
        // dk's centre lies 2 dk + 1 - 4 mm from it along either axis.
        let spans = offsets
            .clone()
            .map(|dj| {
                let within = |di: i32| {
                    let (dx, dy) = (f64::from(2 * di - 3), f64::from(2 * dj - 3));
                    dx * dx + dy * dy <= reach * reach
                };
                let row: Vec<i32> = offsets.clone().filter(|&di| within(di)).collect();
                match (row.first(), row.last()) {
                    (Some(&first), Some(&last)) => (first, last),
                    _ => (1, 0),
                }
            })
            .collect();
        DiscWalls {
            blocks: (0..BLOCKS * BLOCKS).map(|_| OnceLock::new()).collect(),
            spans,
            rows,
        }
    }

    /// The candidates of pixel (i, j), if its block keeps them (made now if it is the
    /// block's first disc).
    #[inline(always)]
    fn at(&self, bitmap: &Bitmap, r: f64, (i, j): (i32, i32)) -> Option<&[Run]> {
        if !((0..PIXELS).contains(&i) && (0..PIXELS).contains(&j)) {
            return None;
        }
        let (bi, bj) = (i / BLOCK, j / BLOCK);
        let block = self.blocks[(bj * BLOCKS + bi) as usize]
            .get_or_init(|| self.block(bitmap, r, bi, bj))
            .as_ref()?;
        let p = ((j % BLOCK) * BLOCK + i % BLOCK) as usize;
        let (start, end) = (block.starts[p], block.starts[p + 1]);
        Some(&block.runs[usize::from(start)..usize::from(end)])
    }

    /// Block (bi, bj)'s pixels' candidates, for discs of radius `r`.
    fn block(&self, bitmap: &Bitmap, r: f64, bi: i32, bj: i32) -> Option<Box<BlockWalls>> {
        let (i0, j0) = (bi * BLOCK, bj * BLOCK);
        let rows = self.rows;
        if i0 < rows || j0 < rows || i0 + BLOCK + rows > PIXELS || j0 + BLOCK + rows > PIXELS {
            return None;
        }
        let mut near = Vec::new();
        for (dj, &(lo, hi)) in (-rows..).zip(&self.spans) {
            if lo > hi {
                continue;
            }
            let mut bits = bitmap.window(j0 + dj, i0 + lo, (hi - lo + 1) as u32);
            while bits != 0 {
                let i = i0 + lo + bits.trailing_zeros() as i32;
                bits &= bits - 1;
                near.push((2 * i + 1, 2 * (j0 + dj) + 1));
            }
            if near.len() > BLOCK_CANDIDATES {
                return None;
            }
        }
        let reach = pixel_reach(r);
        let mut starts = [0; (BLOCK * BLOCK) as usize + 1];
        let mut runs: Vec<Run> = Vec::new();
        for p in 0..BLOCK * BLOCK {
            let (cx, cy) = (2 * (i0 + p % BLOCK) + 1, 2 * (j0 + p / BLOCK) + 1);
            let mine: Vec<(i16, i16)> = near
                .iter()
                .filter(|&&(x, y)| {
                    let (dx, dy) = (f64::from(x - cx), f64::from(y - cy));
                    dx * dx + dy * dy <= reach * reach
                })
                // Centres inside the world are below 2 PIXELS mm, far inside i16.
                .map(|&(x, y)| (x as i16, y as i16))
                .collect();
            for chunk in mine.chunks(CANDIDATE_RUN) {
                let mut run = [FAR; CANDIDATE_RUN];
                run[..chunk.len()].copy_from_slice(chunk);
                runs.push(run);
            }
            // At most 16 x 64 runs (BLOCK_CANDIDATES / CANDIDATE_RUN rounded up, a pixel).
            starts[p as usize + 1] = runs.len() as u16;
        }
        Some(Box::new(BlockWalls { starts, runs }))
    }
}

/// Of the wall pixels' centres `walls` (mm, [`FAR`] for none), those strictly inside the
/// disc, each tested as the plain rule tests it: their count and the sums of their
/// coordinates. Without a branch on the test (the candidates inside are few, and where they
/// lie is hard to predict), a run at a time, which the compiler makes vector operations.
#[inline(always)]
fn walls_inside(walls: &[Run], disc: (f64, f64, f64)) -> (i64, i64, i64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the machine has AVX2.
        return unsafe { walls_inside_avx2(walls, disc) };
    }
    walls_inside_portably(walls, disc)
}

/// [`walls_inside`] compiled for AVX2: the same operations, four candidates to a register.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn walls_inside_avx2(walls: &[Run], disc: (f64, f64, f64)) -> (i64, i64, i64) {
    walls_inside_portably(walls, disc)
}

#[inline(always)]
fn walls_inside_portably(walls: &[Run], (x, y, r): (f64, f64, f64)) -> (i64, i64, i64) {
    let r2 = r * r;
    let (mut n, mut sum_x, mut sum_y) = (0i64, 0i64, 0i64);
    for run in walls {
        for &(cx, cy) in run {
            let (dx, dy) = (f64::from(cx) - x, f64::from(cy) - y);
            let inside = i64::from(dx * dx + dy * dy < r2);
            n += inside;
            sum_x += inside * i64::from(cx);
            sum_y += inside * i64::from(cy);
        }
    }
    (n, sum_x, sum_y)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The candidates' test compiled for AVX2 counts and sums as the portable one does.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn candidates_are_counted_alike_with_and_without_avx2() {
        use rand::RngExt;
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = crate::seed::Seed::new(12).rng();
        for _ in 0..2_000 {
            let runs: Vec<Run> = (0..rng.random_range(0..6))
                .map(|_| {
                    std::array::from_fn(|_| match rng.random_range(0..5) {
                        0 => FAR,
                        _ => (rng.random_range(-50..1050), rng.random_range(-50..1050)),
                    })
                })
                .collect();
            let disc = (
                rng.random_range(0.0..1000.0),
                rng.random_range(0.0..1000.0),
                rng.random_range(2.0..400.0),
            );
            // SAFETY: the machine has AVX2.
            let fast = unsafe { walls_inside_avx2(&runs, disc) };
            assert_eq!(fast, walls_inside_portably(&runs, disc), "{disc:?}");
        }
    }
}
