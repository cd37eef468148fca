//! The static world: a bitmap of 2 mm pixels, the bricks it is drawn from, and the corridor.
//!
//! Frame [ksim]: x to the right, y downwards, mm; a pixel is 2 mm square, pixel (i, j) covers
//! x in [2i, 2i + 2) and y in [2j, 2j + 2). Everything outside the world counts as wall.

use super::params::{ParamError, WallParams, WorldParams};
use super::robot::{Pose, probes_clear};
use super::{ROBOT_RADIUS, START_HEADING};
use crate::math::{hypot, sin_cos};

/// The world is a square of this side, mm. [ksim]
pub const WORLD_SIZE: f64 = 1000.0;
/// Side of one bitmap pixel, mm. [ksim]
pub const PIXEL: f64 = 2.0;
/// Pixels along each side of the bitmap: 500. [ksim]
pub const PIXELS: i32 = 500;
/// A KSim BRICK is a rectangle this thick, mm. [ksim]
pub const BRICK_THICKNESS: f64 = 20.0;
/// A KSim BRICK is a rectangle this long, mm. [ksim]
pub const BRICK_LENGTH: f64 = 50.0;

/// 64-bit words per bitmap row.
const WORDS_PER_ROW: usize = (PIXELS as usize).div_ceil(64);

/// A brick: a 20 x 50 mm rectangle with its centre and the angle of its long side, measured
/// counter-clockwise on screen from the x axis, in degrees. [ksim]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Brick {
    pub x: f64,
    pub y: f64,
    pub angle_deg: f64,
}

impl Brick {
    /// The four corners, in order around the rectangle.
    pub fn corners(&self) -> [(f64, f64); 4] {
        let (s, c) = sin_cos(self.angle_deg.to_radians());
        let (hl, ht) = (BRICK_LENGTH / 2.0, BRICK_THICKNESS / 2.0);
        // Along the long side: (c, -s) in the y-down frame; across it: (s, c).
        [(hl, ht), (-hl, ht), (-hl, -ht), (hl, -ht)]
            .map(|(u, v)| (self.x + u * c + v * s, self.y - u * s + v * c))
    }

    /// Whether a point lies inside the rectangle (its boundary included).
    fn contains(&self, px: f64, py: f64) -> bool {
        let (s, c) = sin_cos(self.angle_deg.to_radians());
        let (dx, dy) = (px - self.x, py - self.y);
        let u = dx * c - dy * s;
        let v = dx * s + dy * c;
        u.abs() <= BRICK_LENGTH / 2.0 && v.abs() <= BRICK_THICKNESS / 2.0
    }
}

/// Side of a block of the clearance map, in pixels.
const BLOCK: i32 = 4;
const BLOCKS: i32 = (PIXELS + BLOCK - 1) / BLOCK;

/// Clearances are counted up to this many pixels; anything farther is "far".
const CLEARANCE_CAP: u8 = 64;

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
}

impl Bitmap {
    fn empty() -> Self {
        Bitmap {
            // One word of padding after the last row, for `window`.
            bits: vec![0; WORDS_PER_ROW * PIXELS as usize + 1],
            clearance: vec![0; (BLOCKS * BLOCKS) as usize],
        }
    }

    /// Measure every pixel's clearance: the two-pass distance transform with the 3 x 3
    /// mask of ones, exact for the Chebyshev distance. Outside the world counts as wall.
    fn measure_clearance(&mut self) {
        let n = PIXELS;
        let at = |i: i32, j: i32| (j * n + i) as usize;
        let mut d: Vec<u8> = (0..n * n)
            .map(|k| {
                if self.occupied(k % n, k / n) {
                    0
                } else {
                    CLEARANCE_CAP
                }
            })
            .collect();
        // Outside the world is wall, one pixel beyond the edge.
        let get = |d: &[u8], i: i32, j: i32| {
            if i < 0 || j < 0 || i >= n || j >= n {
                0
            } else {
                d[at(i, j)]
            }
        };
        // Forward over the pixels with the neighbours already visited, then backward.
        let forward: Vec<(i32, i32)> = (0..n).flat_map(|j| (0..n).map(move |i| (i, j))).collect();
        let passes = [
            (forward.clone(), [(-1, -1), (0, -1), (1, -1), (-1, 0)]),
            (
                forward.into_iter().rev().collect(),
                [(1, 1), (0, 1), (-1, 1), (1, 0)],
            ),
        ];
        for (order, neighbours) in passes {
            for (i, j) in order {
                let m = neighbours
                    .iter()
                    .map(|&(di, dj)| get(&d, i + di, j + dj))
                    .min()
                    .unwrap_or(CLEARANCE_CAP);
                let k = at(i, j);
                d[k] = d[k].min(m.saturating_add(1));
            }
        }
        self.clearance = (0..BLOCKS * BLOCKS)
            .map(|b| {
                let (bi, bj) = (b % BLOCKS * BLOCK, b / BLOCKS * BLOCK);
                (bj..(bj + BLOCK).min(n))
                    .flat_map(|j| (bi..(bi + BLOCK).min(n)).map(move |i| (i, j)))
                    .map(|(i, j)| d[at(i, j)])
                    .min()
                    .unwrap_or(0)
            })
            .collect();
    }

    /// A lower bound (within 3 pixels) on the Chebyshev distance in pixels from pixel (i, j)
    /// to the nearest wall pixel or the world's edge, capped at 64: every pixel nearer than
    /// this is free.
    #[inline(always)]
    pub fn clearance(&self, i: i32, j: i32) -> u8 {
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

    /// Set every pixel whose centre lies inside the brick.
    fn draw(&mut self, brick: &Brick) {
        let corners = brick.corners();
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (x, y) in corners {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let lo = |v: f64| ((v / PIXEL).floor() as i32).clamp(0, PIXELS - 1);
        for j in lo(y0)..=lo(y1) {
            for i in lo(x0)..=lo(x1) {
                let (cx, cy) = pixel_centre(i, j);
                if brick.contains(cx, cy) {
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

    /// Pixels `lo..lo + len` of row `j` (`len` from 1 to 64), bit k for pixel lo + k; pixels
    /// outside the world are wall.
    #[inline(always)]
    fn window(&self, j: i32, lo: i32, len: u32) -> u64 {
        let hi = lo + len as i32 - 1;
        if !(lo >= 0 && hi < PIXELS && (0..PIXELS).contains(&j)) {
            return (0..len)
                .filter(|&k| self.occupied(lo + k as i32, j))
                .fold(0, |w, k| w | 1 << k);
        }
        let at = j as usize * WORDS_PER_ROW + (lo as usize >> 6);
        let shift = lo as u32 & 63;
        // The next word fills the top bits: of this row, or (past the row's last pixel, so
        // masked off) the next row's first word or the padding word after the last row.
        let low = self.bits[at] >> shift;
        let high = (self.bits[at + 1] << 1) << (63 - shift);
        (low | high) & (u64::MAX >> (64 - len))
    }

    /// Visit the wall pixels whose centres lie strictly inside the disc, row by row, left to
    /// right: `visit(i, j)` for each until it returns true (and then so does this).
    ///
    /// Only the wall pixels across the disc's width are visited, a set bit at a time, and
    /// each is tested against the disc as the plain rule tests it; open pixels cost nothing.
    /// (Near a wall only a few of a row's pixels are wall, so this is cheaper than working
    /// out each row's chord, which takes a square root.)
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
        for j in j0..=j1 {
            let dy2 = (pixel_centre(0, j).1 - y).powi(2);
            let mut c = lo;
            while c <= hi {
                let mut bits = self.window(j, c, (hi - c + 1).min(64) as u32);
                while bits != 0 {
                    let i = c + bits.trailing_zeros() as i32;
                    bits &= bits - 1;
                    if (pixel_centre(i, 0).0 - x).powi(2) + dy2 < r * r && visit(i, j) {
                        return true;
                    }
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
    pub fn wall_normal(&self, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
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

/// A wall normal is undefined when the centroid of the wall pixels inside a disc lies this
/// near its centre, mm: the disc is then as much in the wall on every side. [default]
pub(super) const NORMAL_UNDEFINED: f64 = 1e-9;

/// `v.floor() as i32`, without a call to the C library (which baseline x86-64 makes for
/// `floor`): the same value for every input, NaN and the saturated ends included.
#[inline(always)]
fn floor_i32(v: f64) -> i32 {
    let t = v as i32;
    if f64::from(t) > v {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// `v.ceil() as i32`, as [`floor_i32`] is `floor`.
#[inline(always)]
fn ceil_i32(v: f64) -> i32 {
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

/// Which side wall a contact belongs to, for its friction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// One of the nine starting positions, 0 to 8.
///
/// Position k = 3 r + b, with r the robot's lateral slot and b the box's, each 0 = left,
/// 1 = centre, 2 = right. [inferred: Table 1 pairs up mirror-wise, k with 8 - k, and 0, 4 and
/// 8, with the robot straight behind the box, are the easy ones]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StartPosition(u8);

impl StartPosition {
    /// The number of starting positions. [paper]
    pub const COUNT: usize = 9;

    /// Position `k`, if it is one of 0 to 8.
    pub fn new(k: usize) -> Option<Self> {
        (k < Self::COUNT).then_some(StartPosition(k as u8))
    }

    /// All nine, in order.
    pub fn all() -> impl Iterator<Item = StartPosition> {
        (0..Self::COUNT as u8).map(StartPosition)
    }

    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The robot's slot (0 left, 1 centre, 2 right).
    pub fn robot_slot(self) -> usize {
        self.index() / 3
    }

    /// The box's slot.
    pub fn box_slot(self) -> usize {
        self.index() % 3
    }

    /// The mirror image about the corridor's centre line: 8 - k.
    pub fn mirror(self) -> Self {
        StartPosition(8 - self.0)
    }
}

impl std::fmt::Display for StartPosition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// The built world: the corridor's bitmap and everything derived from the parameters.
#[derive(Clone, Debug)]
pub struct World {
    params: WorldParams,
    bricks: Vec<Brick>,
    bitmap: Bitmap,
}

impl World {
    /// Build the corridor of SPEC 2 from validated parameters, and check that every starting
    /// pose is free of the walls.
    pub fn new(params: &WorldParams) -> Result<World, ParamError> {
        params.validate()?;
        let bricks = corridor_bricks(params);
        let mut bitmap = Bitmap::empty();
        for b in &bricks {
            bitmap.draw(b);
        }
        bitmap.measure_clearance();
        let world = World {
            params: params.clone(),
            bricks,
            bitmap,
        };
        for p in StartPosition::all() {
            world.check_start(p)?;
        }
        Ok(world)
    }

    /// Check that position `p`'s robot and box start inside the corridor and off its walls
    /// (no probe of the robot and no pixel of either on a wall), naming the key that puts
    /// them there: a side slot's offset when the centre slot at the same height is clear,
    /// else the robot's height (`robot_start_y`) or the box's distance ahead (`start_gap`).
    fn check_start(&self, p: StartPosition) -> Result<(), ParamError> {
        let params = &self.params;
        let (robot, (bx, by)) = self.start(p);
        let centre = 0.5 * (params.corridor_left + params.corridor_right);
        let inside = |x: f64, y: f64, r: f64| {
            let across = x - r >= params.corridor_left && x + r <= params.corridor_right;
            let along = y - r >= params.corridor_top && y + r <= params.corridor_bottom;
            (across, along)
        };
        // The side slot's offset is to blame when the start is in the corridor's length and
        // the centre slot at the same height is clear; else the height.
        let blame = |slot: usize, side_fault: bool, side: (&'static str, f64), ahead| {
            if slot != 1 && side_fault { side } else { ahead }
        };
        let robot_clear = |x: f64| {
            probes_clear(&self.bitmap, x, robot.y)
                && !self.bitmap.disc_hits_wall(x, robot.y, ROBOT_RADIUS)
        };
        let (across, along) = inside(robot.x, robot.y, ROBOT_RADIUS);
        let robot_keys = (
            ("robot_slot_offset", params.robot_slot_offset),
            ("robot_start_y", params.robot_start_y),
        );
        if !(across && along && robot_clear(robot.x)) {
            // (The robot fits across the centre: `validate` makes the corridor wide enough.)
            let centred = robot_clear(centre);
            let (key, value) = blame(p.robot_slot(), along && centred, robot_keys.0, robot_keys.1);
            return Err(ParamError::new(
                key,
                value,
                format!("puts the robot of position {p} outside the corridor or on a wall"),
            ));
        }
        let r = params.box_radius;
        if !inside(centre, by, r).0 {
            return Err(ParamError::new(
                "box_radius",
                r,
                "is too large for the corridor's width",
            ));
        }
        let box_clear = |x: f64| !self.bitmap.disc_hits_wall(x, by, r);
        let (across, along) = inside(bx, by, r);
        if !(across && along && box_clear(bx)) {
            let centred = box_clear(centre);
            let (key, value) = blame(
                p.box_slot(),
                along && centred,
                ("box_slot_offset", params.box_slot_offset),
                ("start_gap", params.start_gap),
            );
            return Err(ParamError::new(
                key,
                value,
                format!("puts the box of position {p} outside the corridor or on a wall"),
            ));
        }
        Ok(())
    }

    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    pub fn bricks(&self) -> &[Brick] {
        &self.bricks
    }

    pub fn bitmap(&self) -> &Bitmap {
        &self.bitmap
    }

    pub fn box_radius(&self) -> f64 {
        self.params.box_radius
    }

    pub fn box_grip(&self) -> f64 {
        self.params.box_grip
    }

    pub fn noise(&self) -> bool {
        self.params.noise
    }

    /// Whether a wall slide that leaves a probe on a wall is refused (not KSim's rule).
    pub fn refuse_blocked_slides(&self) -> bool {
        self.params.refuse_blocked_slides
    }

    /// The side wall nearest to a point, for the box's friction against it.
    pub fn side(&self, x: f64) -> Side {
        if x < 0.5 * (self.params.corridor_left + self.params.corridor_right) {
            Side::Left
        } else {
            Side::Right
        }
    }

    /// The wall's friction on that side.
    pub fn friction(&self, side: Side) -> f64 {
        match side {
            Side::Left => self.params.left_wall.friction,
            Side::Right => self.params.right_wall.friction,
        }
    }

    /// The robot's starting pose and the box's starting centre (SPEC 6).
    pub fn start(&self, position: StartPosition) -> (Pose, (f64, f64)) {
        let p = &self.params;
        let centre = 0.5 * (p.corridor_left + p.corridor_right);
        let slot = |s: usize, offset: f64| centre + (s as f64 - 1.0) * offset;
        let robot = Pose {
            x: slot(position.robot_slot(), p.robot_slot_offset),
            y: p.robot_start_y,
            alpha: START_HEADING,
        };
        let the_box = (
            slot(position.box_slot(), p.box_slot_offset),
            p.robot_start_y - p.start_gap,
        );
        (robot, the_box)
    }

    /// The distance between robot and box centres at which they touch.
    pub fn touching(&self) -> f64 {
        ROBOT_RADIUS + self.params.box_radius
    }
}

/// The bricks of the corridor: a wall of upright bricks on each side, turned as the wall's
/// pattern says, and a row of flat bricks closing each end.
fn corridor_bricks(p: &WorldParams) -> Vec<Brick> {
    let mut bricks = Vec::new();
    let length = p.corridor_bottom - p.corridor_top;
    let n = (length / BRICK_LENGTH).ceil() as usize;
    let half = BRICK_THICKNESS / 2.0;
    let side = |bricks: &mut Vec<Brick>, x: f64, wall: &WallParams| {
        let pattern: Vec<char> = wall.pattern.chars().collect();
        for k in 0..n {
            let turn = match pattern[k % pattern.len()] {
                '+' => wall.tilt_deg,
                '-' => -wall.tilt_deg,
                _ => 0.0,
            };
            bricks.push(Brick {
                x,
                y: p.corridor_top + BRICK_LENGTH * (k as f64 + 0.5),
                angle_deg: 90.0 + turn,
            });
        }
    };
    side(&mut bricks, p.corridor_left - half, &p.left_wall);
    side(&mut bricks, p.corridor_right + half, &p.right_wall);
    // The ends span the walls' full thickness so that no corner is left open.
    let (x0, x1) = (
        p.corridor_left - BRICK_THICKNESS,
        p.corridor_right + BRICK_THICKNESS,
    );
    let m = ((x1 - x0) / BRICK_LENGTH).ceil() as usize;
    for y in [p.corridor_top - half, p.corridor_bottom + half] {
        for k in 0..m {
            bricks.push(Brick {
                x: x0 + BRICK_LENGTH * (k as f64 + 0.5),
                y,
                angle_deg: 0.0,
            });
        }
    }
    bricks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::reference;

    fn smooth() -> World {
        World::new(&WorldParams::default().with_smooth_walls()).unwrap()
    }

    #[test]
    fn smooth_walls_have_their_faces_where_the_parameters_say() {
        let w = smooth();
        let b = w.bitmap();
        let row = 250;
        // Left wall: x in [360, 380] is pixels 180..=189; right: [620, 640] is 310..=319.
        assert!(!b.occupied(179, row) && b.occupied(180, row) && b.occupied(189, row));
        assert!(!b.occupied(190, row) && !b.occupied(309, row));
        assert!(b.occupied(310, row) && b.occupied(319, row) && !b.occupied(320, row));
        // Closed ends: y in [40, 60] and [940, 960].
        assert!(b.occupied(250, 29) && !b.occupied(250, 30));
        assert!(!b.occupied(250, 469) && b.occupied(250, 470) && b.occupied(250, 479));
        assert!(b.occupied(-1, 0) && b.occupied(0, PIXELS));
    }

    #[test]
    fn rough_bricks_jut_into_the_corridor_the_right_wall_more_often() {
        let mut p = WorldParams::default();
        p.left_wall.tilt_deg = 15.0;
        p.right_wall.tilt_deg = 15.0;
        let w = World::new(&p).unwrap();
        let b = w.bitmap();
        let jut_rows = |i: i32| (30..470).filter(|&j| b.occupied(i, j)).count();
        // Pixel 191 (x 382..384) lies inside the corridor of a smooth wall.
        let (left, right) = (jut_rows(191), jut_rows(308));
        assert!(
            left > 0 && right > left,
            "left {left} rows, right {right} rows"
        );
        // A 15 degree turn of a 20 x 50 brick juts under 7 mm, never 8.
        assert_eq!(jut_rows(194), 0);
        assert_eq!(jut_rows(305), 0);
    }

    #[test]
    fn a_brick_is_rasterised_by_pixel_centres() {
        let mut b = Bitmap::empty();
        b.draw(&Brick {
            x: 101.0,
            y: 101.0,
            angle_deg: 0.0,
        });
        // x in [76, 126], y in [91, 111]: centres x = 77..=125 (25) and y = 91..=111 (11).
        let count = (0..PIXELS)
            .flat_map(|j| (0..PIXELS).map(move |i| (i, j)))
            .filter(|&(i, j)| b.occupied(i, j))
            .count();
        assert_eq!(count, 25 * 11);
        assert!(b.occupied(38, 45) && !b.occupied(37, 45) && b.occupied(62, 55));
        assert!(!b.occupied(63, 55) && !b.occupied(50, 56) && !b.occupied(50, 44));
    }

    #[test]
    fn the_disc_test_skips_open_space_and_finds_walls() {
        let w = smooth();
        let b = w.bitmap();
        assert!(!b.disc_hits_wall(500.0, 500.0, 20.0));
        assert!(!b.disc_hits_wall(400.5, 500.0, 20.0));
        // The left wall's last pixel centre is x = 379: strictly inside only from x < 399.
        assert!(!b.disc_hits_wall(399.0, 500.0, 20.0));
        assert!(b.disc_hits_wall(398.5, 500.0, 20.0));
        let (nx, ny) = b.wall_normal(398.5, 500.0, 20.0).unwrap();
        assert!((nx - 1.0).abs() < 1e-9 && ny.abs() < 1e-9);
        let (nx, _) = b.wall_normal(601.5, 500.0, 20.0).unwrap();
        assert!((nx + 1.0).abs() < 1e-9);
        assert_eq!(b.wall_normal(500.0, 500.0, 20.0), None);
    }

    #[test]
    fn clearance_is_a_tight_lower_bound_on_the_distance_to_the_nearest_wall() {
        let w = World::new(&WorldParams::default()).unwrap();
        let b = w.bitmap();
        let distance = |i: i32, j: i32| {
            (0..=i32::from(CLEARANCE_CAP))
                .find(|&r| (j - r..=j + r).any(|y| (i - r..=i + r).any(|x| b.occupied(x, y))))
                .unwrap_or(i32::from(CLEARANCE_CAP))
        };
        // Brute force on a sample of pixels across the corridor and the walls.
        for j in (0..PIXELS).step_by(7) {
            for i in (150..350).step_by(3) {
                let (c, d) = (i32::from(b.clearance(i, j)), distance(i, j));
                assert!(c <= d && d < c + BLOCK, "pixel ({i}, {j}): {c} for {d}");
            }
        }
        assert_eq!(b.clearance(189, 250), 0);
        assert_eq!(b.clearance(-1, 250), 0);
        assert!(b.clearance(250, 250) > 50);
    }

    #[test]
    fn the_fast_disc_tests_agree_with_the_pixel_by_pixel_rule() {
        let w = World::new(&WorldParams::default()).unwrap();
        let b = w.bitmap();
        let mut rng = crate::seed::Seed::new(4).rng();
        let mut hits = 0;
        for _ in 0..20_000 {
            use rand::RngExt;
            // Mostly box-sized discs in the corridor; a tenth of them up to the largest box
            // (wider than a 64-pixel chunk) anywhere, off the world's edges too.
            let (x, y, r) = if rng.random_range(0..10) == 0 {
                (
                    rng.random_range(-120.0..1120.0),
                    rng.random_range(-120.0..1120.0),
                    rng.random_range(3.0..100.0),
                )
            } else {
                (
                    rng.random_range(330.0..670.0),
                    rng.random_range(10.0..990.0),
                    rng.random_range(3.0..40.0),
                )
            };
            let hit = reference::disc_hits_wall(b, x, y, r);
            assert_eq!(b.disc_hits_wall(x, y, r), hit, "({x}, {y}), r = {r}");
            let normal = reference::wall_normal(b, x, y, r);
            assert_eq!(b.wall_normal(x, y, r), normal, "({x}, {y}), r = {r}");
            hits += usize::from(hit);
        }
        // Exact cases on pixel boundaries too.
        for x in [398.0, 398.5, 399.0, 401.0, 600.0, 601.0, 601.5, 602.0] {
            for y in [61.0, 80.0, 500.0, 919.0, 920.0] {
                assert_eq!(
                    b.disc_hits_wall(x, y, 20.0),
                    reference::disc_hits_wall(b, x, y, 20.0)
                );
            }
        }
        assert!(hits > 2_000 && hits < 18_000, "{hits}");
    }

    #[test]
    fn starting_positions_follow_the_slots() {
        let params = WorldParams {
            robot_slot_offset: 70.0,
            box_slot_offset: 70.0,
            robot_start_y: 850.0,
            start_gap: 130.0,
            ..WorldParams::default()
        };
        let w = World::new(&params).unwrap();
        let p = |k| StartPosition::new(k).unwrap();
        let (r, b) = w.start(p(4));
        assert_eq!((r.x, r.y, b), (500.0, 850.0, (500.0, 720.0)));
        let (r, b) = w.start(p(5));
        assert_eq!((r.x, b.0), (500.0, 570.0));
        let (r, b) = w.start(p(6));
        assert_eq!((r.x, b.0), (570.0, 430.0));
        assert_eq!(p(2).mirror(), p(6));
        assert_eq!(StartPosition::new(9), None);
    }

    #[test]
    fn a_start_inside_a_wall_is_refused() {
        let p = WorldParams {
            robot_slot_offset: 100.0,
            ..WorldParams::default()
        };
        let e = World::new(&p).unwrap_err();
        assert_eq!(e.key, "robot_slot_offset");
        let p = WorldParams {
            box_slot_offset: 110.0,
            ..WorldParams::default()
        };
        let e = World::new(&p).unwrap_err();
        assert_eq!(e.key, "box_slot_offset");
    }

    #[test]
    fn the_fast_floor_and_ceil_are_the_library_ones() {
        let mut rng = crate::seed::Seed::new(4).rng();
        let specials = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.5,
            -2.5,
            1e-300,
            -1e-300,
            2147483647.5,
            -2147483648.5,
            1e20,
            -1e20,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        use rand::RngExt;
        let randoms = (0..100_000).map(|_| rng.random_range(-3000.0..3000.0));
        for v in specials.into_iter().chain(randoms) {
            assert_eq!(floor_i32(v), v.floor() as i32, "{v}");
            assert_eq!(ceil_i32(v), v.ceil() as i32, "{v}");
        }
    }

    #[test]
    fn a_start_outside_the_corridor_is_refused_naming_the_key_given() {
        let key = |edit: &dyn Fn(&mut WorldParams)| {
            let mut p = WorldParams::default();
            edit(&mut p);
            World::new(&p).unwrap_err().key
        };
        for big in [1e6, 1e10, 1e300] {
            assert_eq!(key(&|p| p.start_gap = big), "start_gap");
            assert_eq!(key(&|p| p.robot_slot_offset = big), "robot_slot_offset");
            assert_eq!(key(&|p| p.box_slot_offset = big), "box_slot_offset");
            assert_eq!(key(&|p| p.robot_start_y = big), "robot_start_y");
            assert_eq!(key(&|p| p.robot_start_y = -big), "robot_start_y");
        }
        // The robot's height puts it into the near end; the box's gap into the far end.
        assert_eq!(key(&|p| p.robot_start_y = 930.0), "robot_start_y");
        assert_eq!(key(&|p| p.start_gap = 800.0), "start_gap");
        // A robot that fits and a box that overhangs the far end by a millimetre.
        assert_eq!(
            key(&|p| p.start_gap = 850.0 - 60.0 - 25.5 + 1.0),
            "start_gap"
        );
        assert!(
            World::new(&WorldParams {
                start_gap: 700.0,
                ..WorldParams::default()
            })
            .is_ok()
        );
    }
}
