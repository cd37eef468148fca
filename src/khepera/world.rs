//! The static world: the bricks of the corridor, drawn into the bitmap, and the starting
//! positions.

use super::bitmap::Bitmap;
use super::params::{BRICK_LENGTH, BRICK_THICKNESS, ParamError, WallParams, WorldParams};
use super::robot::{Pose, probes_clear};
use super::{ROBOT_RADIUS, START_HEADING};
use crate::math::sin_cos;

/// A brick: a 20 x 50 mm rectangle with its centre and the angle of its long side, measured
/// counter-clockwise on screen from the x axis, in degrees. \[ksim\]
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

/// Set every pixel whose centre lies inside the brick.
fn draw(bitmap: &mut Bitmap, brick: &Brick) {
    let corners = brick.corners();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in corners {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    bitmap.fill((x0, x1, y0, y1), |cx, cy| brick.contains(cx, cy));
}

/// Which side wall a contact belongs to, for its friction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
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
    /// The number of starting positions. \[paper\]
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
            draw(&mut bitmap, b);
        }
        bitmap.measure_clearance();
        bitmap.serve_discs(params.box_radius);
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
    pub(crate) fn side(&self, x: f64) -> Side {
        if x < 0.5 * (self.params.corridor_left + self.params.corridor_right) {
            Side::Left
        } else {
            Side::Right
        }
    }

    /// The wall's friction on that side.
    pub(crate) fn friction(&self, side: Side) -> f64 {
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
    let n = p.wall_bricks();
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
    use crate::khepera::bitmap::{BLOCK, CLEARANCE_CAP, PIXELS, ceil_i32, floor_i32};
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
        draw(
            &mut b,
            &Brick {
                x: 101.0,
                y: 101.0,
                angle_deg: 0.0,
            },
        );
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
            assert_same_normal(b, x, y, r);
            hits += usize::from(hit);
        }
        // Discs far off the world, where the spans saturate, are refused as the plain rule
        // refuses them, and in a moment.
        for x in [5e9, -5e9, 3e10] {
            assert_eq!(
                b.disc_hits_wall(x, 500.0, 20.0),
                reference::disc_hits_wall(b, x, 500.0, 20.0)
            );
            assert_eq!(
                b.disc_hits_wall(500.0, x, 20.0),
                reference::disc_hits_wall(b, 500.0, x, 20.0)
            );
            assert_same_normal(b, x, x, 20.0);
        }
        // Exact cases on pixel boundaries too, and centres on a pixel's edge or centre across
        // the rough walls, where a row's pixels split into those left and right of the centre.
        for x in [398.0, 398.5, 399.0, 401.0, 600.0, 601.0, 601.5, 602.0] {
            for y in [61.0, 80.0, 500.0, 919.0, 920.0] {
                assert_eq!(
                    b.disc_hits_wall(x, y, 20.0),
                    reference::disc_hits_wall(b, x, y, 20.0)
                );
                assert_same_normal(b, x, y, 20.0);
            }
        }
        let mut overlaps = 0;
        for step in 0..=240 {
            let x = 370.0 + 0.25 * f64::from(step);
            for y in (0..20).map(|k| 70.0 + 43.25 * f64::from(k)) {
                for r in [20.0, 25.0, 25.5] {
                    let (left, right) = (x, 1000.0 - x);
                    for x in [left, right] {
                        assert_same_normal(b, x, y, r);
                        let hit = reference::disc_hits_wall(b, x, y, r);
                        assert_eq!(b.disc_hits_wall(x, y, r), hit, "({x}, {y}), r = {r}");
                        overlaps += usize::from(hit);
                    }
                }
            }
        }
        assert!(overlaps > 10_000 && overlaps < 25_000, "{overlaps}");
        assert!(hits > 2_000 && hits < 18_000, "{hits}");
    }

    /// `Bitmap::wall_normal` of the disc is the plain rule's, bit for bit.
    fn assert_same_normal(b: &crate::khepera::bitmap::Bitmap, x: f64, y: f64, r: f64) {
        let bits = |n: Option<(f64, f64)>| n.map(|(nx, ny)| (nx.to_bits(), ny.to_bits()));
        let normal = reference::wall_normal(b, x, y, r);
        assert_eq!(
            bits(b.wall_normal(x, y, r)),
            bits(normal),
            "({x}, {y}), r = {r}"
        );
    }

    /// Discs tested by their pixels' candidates (the box's radius) find what the plain rule
    /// finds, at centres all along both walls and the corridor's ends, in the rough world and
    /// the smooth one, at random and on pixel edges and centres; a radius too large to serve
    /// takes the row walk.
    #[test]
    fn discs_tested_by_their_candidates_agree_with_the_pixel_by_pixel_rule() {
        use rand::RngExt;
        let worlds = [
            (WorldParams::default(), true),
            (WorldParams::default().with_smooth_walls(), true),
            (
                WorldParams {
                    box_radius: 40.0,
                    ..WorldParams::default()
                },
                true,
            ),
            (
                WorldParams {
                    box_radius: 60.0,
                    ..WorldParams::default()
                },
                false,
            ),
        ];
        let mut rng = crate::seed::Seed::new(5).rng();
        for (params, served) in worlds {
            let w = World::new(&params).unwrap();
            let (b, r) = (w.bitmap(), w.box_radius());
            let (mut asked, mut by_candidates, mut hits) = (0, 0, 0);
            for k in 0..15_000 {
                // Within reach of a wall: either side wall, or an end of the corridor.
                let (mut x, mut y): (f64, f64) = match k % 4 {
                    0 => (
                        rng.random_range(340.0..440.0),
                        rng.random_range(20.0..980.0),
                    ),
                    1 => (
                        rng.random_range(560.0..660.0),
                        rng.random_range(20.0..980.0),
                    ),
                    2 => (
                        rng.random_range(340.0..660.0),
                        rng.random_range(20.0..120.0),
                    ),
                    _ => (
                        rng.random_range(340.0..660.0),
                        rng.random_range(880.0..980.0),
                    ),
                };
                // A third on pixel edges and centres.
                if k % 3 == 0 {
                    (x, y) = ((x * 2.0).round() / 2.0, (y * 2.0).round() / 2.0);
                }
                let hit = reference::disc_hits_wall(b, x, y, r);
                assert_eq!(b.disc_hits_wall(x, y, r), hit, "({x}, {y}), r = {r}");
                assert_same_normal(b, x, y, r);
                if !b.clear_of(x, y, r) {
                    asked += 1;
                    by_candidates += usize::from(b.serves_disc(x, y, r));
                }
                hits += usize::from(hit);
            }
            assert!(hits > 2_500, "r = {r}: {hits} hits");
            // Both ways, where the radius is served: the candidates, and the row walk for
            // discs deep in a wall (their blocks hold more than a block keeps).
            if served {
                assert!(by_candidates > 1_500, "{by_candidates} of {asked}");
                assert!(asked - by_candidates > 1_000, "{by_candidates} of {asked}");
            } else {
                assert_eq!(by_candidates, 0);
            }
            // Centres off the world's edge, or NaN, which truncate to its first column or row.
            for v in [
                -1.9,
                -1e-300,
                -0.0,
                0.0,
                999.999,
                1000.0,
                1001.9,
                f64::NAN,
                1e300,
            ] {
                for (x, y) in [(v, 500.0), (400.0, v), (v, v)] {
                    let hit = reference::disc_hits_wall(b, x, y, r);
                    assert_eq!(b.disc_hits_wall(x, y, r), hit, "({x}, {y}), r = {r}");
                    assert_same_normal(b, x, y, r);
                }
            }
        }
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
