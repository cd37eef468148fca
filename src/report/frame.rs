//! A trial's frames as pixels, for watching a controller: the corridor with its bricks, the
//! robot with its heading and its 8 sensors' fans shaded by their readings, the box, and the
//! paths of both so far. Drawn by tiny-skia from the geometry and the colours of the SVG
//! drawing ([`super::trajectories`]); the frames of trials, one a step, as an animated GIF.
//!
//! A frame is a pure function of (world, episode, path so far), and a world's frames are all
//! of one size ([`frame_size`]).

use super::trajectories::{
    BOX_COLOUR, Colour, FLOOR_COLOUR, OUTLINE_WIDTH, PATH_WIDTH, ROBOT_COLOUR, WALL_COLOUR,
    heading_tip, region, trial_seed,
};
use crate::khepera::sensors::{self, MAX_READING};
use crate::khepera::{
    Controller, Episode, Motors, Pose, ROBOT_RADIUS, SENSORS, StartPosition, Trace, World,
};
use crate::seed::Seed;
use std::ops::Deref;
use tiny_skia::{FillRule, LineCap, LineJoin, Paint, Path, PathBuilder, Pixmap, Stroke, Transform};

/// Pixels per mm: the default world's region (the corridor and a 40 mm margin, 320 x 960 mm)
/// is 192 x 576 pixels. \[default\]
const SCALE: f64 = 0.6;
/// A frame's sides are whole multiples of this many pixels: the blocks that video encoders
/// work in (which need even sides at least). The region is centred in the frame. \[default\]
const SIDE_STEP: u32 = 16;
/// Frames a second of an animation or a video: a trial in 4 s. \[default\] A common video
/// rate, a whole number of a GIF's hundredths of a second a frame, and one at which moviepy
/// (which writes Gymnasium's `RecordVideo`) keeps every frame of a trial's 101: it sums the
/// frames' durations of 1/rate, which at 10 or 20 frames a second fall short of the last.
pub const FRAMES_PER_SECOND: u16 = 25;
/// The colour of a sensor's fan, shaded by its reading. \[default\]
const FAN_COLOUR: Colour = Colour(0xd6, 0x27, 0x28);
/// A fan's opacity at the largest reading (the box still shows through); at 0 it is clear
/// but for its outline. \[default\]
const FAN_OPACITY: f64 = 0.6;
/// The opacity of a fan's outline, whatever its reading. \[default\]
const FAN_EDGE_OPACITY: f64 = 0.4;
/// The width of a fan's outline, mm. \[default\]
const FAN_EDGE_WIDTH: f64 = 0.8;
/// The opacity of the robot's and the box's colour over the floor inside them. \[default\]
const BODY_OPACITY: f64 = 0.3;
/// NeuQuant's sampling for a GIF frame's palette, 1 (finest) to 30: the gif crate's "good
/// compromise between speed and quality". \[default\]
const QUANTISE_SPEED: i32 = 10;

/// A frame: RGB pixels, row by row from the top, 3 bytes a pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Frame {
    /// Its width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Its height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Its pixels: `height` rows of `width` pixels, each red, green and blue.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// Its pixels, taken.
    pub fn into_rgb(self) -> Vec<u8> {
        self.rgb
    }

    /// The pixel in column `x` of row `y`, if the frame has it.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let at = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.rgb[at], self.rgb[at + 1], self.rgb[at + 2]])
    }
}

/// The size of every frame of `world`, (width, height) in pixels: its region (the corridor
/// and a margin) at 0.6 pixels a mm, each side rounded up to a multiple of 16. (The default
/// world's: 192 x 576.)
pub fn frame_size(world: &World) -> (u32, u32) {
    let (_, _, w, h) = region(world);
    let side = |mm: f64| (mm * SCALE / f64::from(SIDE_STEP)).ceil() as u32 * SIDE_STEP;
    (side(w), side(h))
}

/// From the world's mm to a frame's pixels: the region scaled by [`SCALE`] and centred.
fn to_frame(world: &World) -> Transform {
    let (x0, y0, w, h) = region(world);
    let (width, height) = frame_size(world);
    let pad = |side: u32, mm: f64| 0.5 * (f64::from(side) - mm * SCALE);
    Transform::from_row(
        SCALE as f32,
        0.0,
        0.0,
        SCALE as f32,
        (pad(width, w) - x0 * SCALE) as f32,
        (pad(height, h) - y0 * SCALE) as f32,
    )
}

/// The frame of `episode` as it stands, the robot's and the box's paths so far being
/// `path` (as [`Filmed::path`] keeps them).
pub fn frame<W: Deref<Target = World>>(episode: &Episode<W>, path: &Trace) -> Frame {
    draw(
        episode.world(),
        episode.robot(),
        episode.box_centre(),
        episode.sensors(),
        path,
    )
}

/// Paint of `colour` at `opacity` (0 to 1), anti-aliased.
fn paint(colour: Colour, opacity: f64) -> Paint<'static> {
    let mut paint = Paint::default();
    let alpha = (255.0 * opacity.clamp(0.0, 1.0)).round() as u8;
    paint.set_color_rgba8(colour.0, colour.1, colour.2, alpha);
    paint
}

/// A stroke `width` mm wide, with round ends and joins.
fn stroke(width: f64) -> Stroke {
    Stroke {
        width: width as f32,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    }
}

/// The path through `points` in order, closed when `closed` asks; none for fewer than 2.
fn through(points: impl IntoIterator<Item = (f64, f64)>, closed: bool) -> Option<Path> {
    let mut builder = PathBuilder::new();
    for (n, (x, y)) in points.into_iter().enumerate() {
        if n == 0 {
            builder.move_to(x as f32, y as f32);
        } else {
            builder.line_to(x as f32, y as f32);
        }
    }
    if closed {
        builder.close();
    }
    builder.finish()
}

/// A frame of `world` with the robot at `robot`, the box at `the_box`, the readings
/// `readings` and the paths so far `path`: the floor, the bricks, the paths, the box, the
/// sensors' fans, and the robot over them.
fn draw(
    world: &World,
    robot: Pose,
    the_box: (f64, f64),
    readings: &[u16; SENSORS],
    path: &Trace,
) -> Frame {
    let (width, height) = frame_size(world);
    let mut pixmap = Pixmap::new(width, height)
        .expect("a frame's sides are at least a block and at most 1040 mm at 0.6 pixels a mm");
    let floor = FLOOR_COLOUR;
    pixmap.fill(tiny_skia::Color::from_rgba8(floor.0, floor.1, floor.2, 255));
    let to = to_frame(world);
    let walls = paint(WALL_COLOUR, 1.0);
    for brick in world.bricks() {
        if let Some(p) = through(brick.corners(), true) {
            pixmap.fill_path(&p, &walls, FillRule::Winding, to, None);
        }
    }
    let robot_path = path.robot.iter().map(|p| (p.x, p.y));
    let trails = [
        (through(path.boxes.iter().copied(), false), BOX_COLOUR),
        (through(robot_path, false), ROBOT_COLOUR),
    ];
    for (trail, colour) in trails {
        if let Some(p) = trail {
            pixmap.stroke_path(&p, &paint(colour, 1.0), &stroke(PATH_WIDTH), to, None);
        }
    }
    let body = |pixmap: &mut Pixmap, (x, y): (f64, f64), r: f64, colour: Colour| {
        if let Some(disc) = PathBuilder::from_circle(x as f32, y as f32, r as f32) {
            pixmap.fill_path(&disc, &paint(floor, 1.0), FillRule::Winding, to, None);
            let tint = paint(colour, BODY_OPACITY);
            pixmap.fill_path(&disc, &tint, FillRule::Winding, to, None);
            let edge = stroke(OUTLINE_WIDTH);
            pixmap.stroke_path(&disc, &paint(colour, 1.0), &edge, to, None);
        }
    };
    body(&mut pixmap, the_box, world.box_radius(), BOX_COLOUR);
    for (k, &reading) in readings.iter().enumerate() {
        let (point, ends) = sensors::fan(robot, k);
        if let Some(p) = through(std::iter::once(point).chain(ends), true) {
            let shade = FAN_OPACITY * f64::from(reading) / f64::from(MAX_READING);
            pixmap.fill_path(&p, &paint(FAN_COLOUR, shade), FillRule::Winding, to, None);
            let edge = paint(FAN_COLOUR, FAN_EDGE_OPACITY);
            pixmap.stroke_path(&p, &edge, &stroke(FAN_EDGE_WIDTH), to, None);
        }
    }
    body(&mut pixmap, (robot.x, robot.y), ROBOT_RADIUS, ROBOT_COLOUR);
    if let Some(heading) = through([(robot.x, robot.y), heading_tip(robot)], false) {
        let line = stroke(OUTLINE_WIDTH);
        pixmap.stroke_path(&heading, &paint(ROBOT_COLOUR, 1.0), &line, to, None);
    }
    // Every pixel is opaque (the floor is), so the premultiplied colours are the colours.
    let rgb = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    Frame { width, height, rgb }
}

/// An episode and the paths its robot and box have taken so far: what its frames show.
/// Stepped as the episode is, it is the very same trial.
#[derive(Clone, Debug)]
pub struct Filmed<W: Deref<Target = World>> {
    episode: Episode<W>,
    path: Trace,
}

impl<W: Deref<Target = World>> Filmed<W> {
    /// `episode`, its path starting where it stands.
    pub fn new(episode: Episode<W>) -> Self {
        let mut path = Trace::default();
        path.record(episode.robot(), episode.box_centre());
        Filmed { episode, path }
    }

    /// The episode as it stands.
    pub fn episode(&self) -> &Episode<W> {
        &self.episode
    }

    /// The robot's poses and the box's centres, from the start to now.
    pub fn path(&self) -> &Trace {
        &self.path
    }

    /// [`Episode::step`], the path extended by where it leads.
    pub fn step(&mut self, motors: Motors) -> bool {
        let stepped = self.episode.step(motors);
        if stepped {
            let e = &self.episode;
            self.path.record(e.robot(), e.box_centre());
        }
        stepped
    }

    /// The frame of the episode as it stands.
    pub fn frame(&self) -> Frame {
        frame(&self.episode, &self.path)
    }
}

/// The frames of a trial of `controller` from each of `positions`, one trial after another,
/// one frame a step from the start to the end, as an animated GIF that loops: the trials
/// that [`super::trajectories::Panel::traced`] draws from the same `seed`, each frame
/// quantised to a palette of its own. The GIF is made in memory, for the caller to write.
pub fn animation<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    positions: impl IntoIterator<Item = StartPosition>,
    seed: Seed,
) -> Result<Vec<u8>, gif::EncodingError> {
    let (width, height) = frame_size(world);
    // The corridor's faces lie within 20 to 980 mm, so a region's side is at most 1040 mm.
    let side = |s: u32| u16::try_from(s).expect("a side of at most 1040 mm at 0.6 pixels a mm");
    let (w, h) = (side(width), side(height));
    let mut encoder = gif::Encoder::new(Vec::new(), w, h, &[])?;
    encoder.set_repeat(gif::Repeat::Infinite)?;
    // A GIF counts a frame's delay in hundredths of a second.
    let delay = 100 / FRAMES_PER_SECOND;
    for position in positions {
        let mut filmed = Filmed::new(Episode::new(world, position, trial_seed(seed, position)));
        controller.reset();
        loop {
            let mut image = gif::Frame::from_rgb_speed(w, h, filmed.frame().rgb(), QUANTISE_SPEED);
            image.delay = delay;
            encoder.write_frame(&image)?;
            if filmed.episode().done() {
                break;
            }
            let motors = controller.act(filmed.episode().sensors());
            filmed.step(motors);
        }
    }
    encoder.into_inner()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::{Constant, STEPS, WorldParams, traced_trial};
    use tiny_skia::Point;

    fn world() -> World {
        World::new(&WorldParams::default()).unwrap()
    }

    /// The pixel of `frame` that the world's point `(x, y)` falls in.
    fn at(world: &World, frame: &Frame, (x, y): (f64, f64)) -> [u8; 3] {
        let mut p = [Point::from_xy(x as f32, y as f32)];
        to_frame(world).map_points(&mut p);
        frame.pixel(p[0].x as u32, p[0].y as u32).unwrap()
    }

    /// The pixels of `frame` around the one that `(x, y)` falls in (a line's middle may lie
    /// on the edge between two pixels, each then partly covered).
    fn around(world: &World, frame: &Frame, (x, y): (f64, f64)) -> Vec<[u8; 3]> {
        let mut p = [Point::from_xy(x as f32, y as f32)];
        to_frame(world).map_points(&mut p);
        let (i, j) = (p[0].x as u32, p[0].y as u32);
        (i - 1..=i + 1)
            .flat_map(|i| (j - 1..=j + 1).map(move |j| (i, j)))
            .filter_map(|(i, j)| frame.pixel(i, j))
            .collect()
    }

    /// A colour's channels each within `tolerance` of `colour`'s.
    fn near(pixel: [u8; 3], colour: Colour, tolerance: u8) -> bool {
        let want = [colour.0, colour.1, colour.2];
        pixel
            .iter()
            .zip(want)
            .all(|(&p, w)| p.abs_diff(w) <= tolerance)
    }

    /// A pixel at least half of `colour` over the floor, as a line partly covering it is.
    fn mostly(pixel: [u8; 3], colour: Colour) -> bool {
        let (want, floor) = ([colour.0, colour.1, colour.2], FLOOR_COLOUR);
        let floor = [floor.0, floor.1, floor.2];
        (0..3).all(|c| pixel[c].abs_diff(want[c]) <= floor[c].abs_diff(want[c]) / 2 + 3)
    }

    /// `colour` over the floor at `opacity`, as the robot's and the box's insides are.
    fn tint(colour: Colour, opacity: f64) -> Colour {
        let mix = |c: u8, f: u8| (opacity * f64::from(c) + (1.0 - opacity) * f64::from(f)) as u8;
        let f = FLOOR_COLOUR;
        Colour(mix(colour.0, f.0), mix(colour.1, f.1), mix(colour.2, f.2))
    }

    #[test]
    fn a_frame_has_its_worlds_size_in_whole_blocks() {
        let w = world();
        assert_eq!(frame_size(&w), (192, 576));
        let filmed = Filmed::new(Episode::new(
            &w,
            StartPosition::new(4).unwrap(),
            Seed::new(1),
        ));
        let f = filmed.frame();
        assert_eq!((f.width(), f.height()), (192, 576));
        assert_eq!(f.rgb().len(), 192 * 576 * 3);
        assert_eq!(f.pixel(192, 0), None);
        // A narrower, shorter corridor: its own size, still whole blocks.
        let small = World::new(&WorldParams {
            corridor_bottom: 600.0,
            robot_start_y: 520.0,
            ..WorldParams::default()
        })
        .unwrap();
        assert_eq!(frame_size(&small), (192, 384));
        assert_eq!(frame_size(&small).1 % SIDE_STEP, 0);
    }

    #[test]
    fn the_robot_the_box_the_bricks_and_the_path_are_where_the_state_puts_them() {
        let w = world();
        let robot = Pose {
            x: 470.0,
            y: 600.0,
            alpha: 0.0,
        };
        let the_box = (550.0, 400.0);
        let path = Trace {
            robot: vec![
                Pose {
                    x: 470.0,
                    y: 800.0,
                    alpha: 0.0,
                },
                robot,
            ],
            boxes: vec![(550.0, 500.0), the_box],
        };
        let f = draw(&w, robot, the_box, &[0; SENSORS], &path);
        // A fill: the pixel of a point; a line: some pixel around it.
        let fill = |point, colour| near(at(&w, &f, point), colour, 3);
        let line = |point, colour| around(&w, &f, point).iter().any(|&p| mostly(p, colour));
        // Inside the robot, off its heading line (which points east, to +x): its tint.
        let inside = tint(ROBOT_COLOUR, BODY_OPACITY);
        assert!(fill((470.0, 615.0), inside) && fill((458.0, 600.0), inside));
        // Its heading, from the centre to the rim, and its outline.
        assert!(line((485.0, 600.0), ROBOT_COLOUR));
        assert!(line((470.0, 600.0 - ROBOT_RADIUS), ROBOT_COLOUR));
        // The box's inside, and the paths behind the box and the robot.
        assert!(fill((550.0, 400.0), tint(BOX_COLOUR, BODY_OPACITY)));
        assert!(line((550.0, 470.0), BOX_COLOUR) && !line((550.0, 470.0), ROBOT_COLOUR));
        assert!(line((470.0, 700.0), ROBOT_COLOUR) && !line((470.0, 700.0), BOX_COLOUR));
        // The floor elsewhere, and every brick's centre.
        assert!(near(at(&w, &f, (420.0, 700.0)), FLOOR_COLOUR, 0));
        for brick in w.bricks() {
            assert!(
                near(at(&w, &f, (brick.x, brick.y)), WALL_COLOUR, 0),
                "{brick:?}"
            );
        }
    }

    #[test]
    fn a_fan_is_shaded_by_its_reading_alone() {
        let w = world();
        let robot = Pose {
            x: 500.0,
            y: 600.0,
            alpha: std::f64::consts::FRAC_PI_2,
        };
        let path = Trace::default();
        let quiet = draw(&w, robot, (500.0, 300.0), &[0; SENSORS], &path);
        let mut readings = [0; SENSORS];
        readings[2] = MAX_READING;
        let loud = draw(&w, robot, (500.0, 300.0), &readings, &path);
        // Between sensor 2's point and its middle ray's end, past the robot's rim.
        let (point, ends) = sensors::fan(robot, 2);
        let inside = (
            0.3 * point.0 + 0.7 * ends[1].0,
            0.3 * point.1 + 0.7 * ends[1].1,
        );
        assert!(near(at(&w, &quiet, inside), FLOOR_COLOUR, 0));
        let shaded = tint(FAN_COLOUR, FAN_OPACITY);
        assert!(
            near(at(&w, &loud, inside), shaded, 3),
            "{:?}",
            at(&w, &loud, inside)
        );
        // Sensor 5's fan, on the robot's right, is the same in both.
        let (point, ends) = sensors::fan(robot, 5);
        let other = (
            0.3 * point.0 + 0.7 * ends[1].0,
            0.3 * point.1 + 0.7 * ends[1].1,
        );
        assert_eq!(at(&w, &quiet, other), at(&w, &loud, other));
        assert_ne!(quiet, loud);
    }

    #[test]
    fn frames_are_a_pure_function_of_the_episode_and_its_path() {
        let w = world();
        let start = |seed| Episode::new(&w, StartPosition::new(2).unwrap(), Seed::new(seed));
        let (mut a, mut b) = (Filmed::new(start(5)), Filmed::new(start(5)));
        let mut other = Filmed::new(start(6));
        let mut differ = 0;
        while !a.episode().done() {
            let frame = a.frame();
            assert_eq!(frame, b.frame(), "step {}", a.episode().steps());
            differ += usize::from(frame != other.frame());
            for f in [&mut a, &mut b, &mut other] {
                assert!(f.step(Motors::new(8, 10)));
            }
        }
        assert_eq!(a.frame(), b.frame());
        assert!(!a.step(Motors::new(8, 10)));
        assert_eq!(a.path().robot.len(), STEPS + 1);
        // Another seed's noise takes another path.
        assert!(differ > STEPS / 2, "{differ}");
        // The path kept is the trial's.
        let (_, trace) = traced_trial(
            &w,
            &mut Constant(Motors::new(8, 10)),
            StartPosition::new(2).unwrap(),
            Seed::new(5),
        );
        assert_eq!(a.path(), &trace);
    }

    #[test]
    fn an_animation_has_a_frame_a_step_of_every_trial_and_decodes() {
        let w = world();
        let positions = [1, 7].map(|k| StartPosition::new(k).unwrap());
        let mut driver = Constant(Motors::new(10, 9));
        let gif = animation(&w, &mut driver, positions, Seed::new(3)).unwrap();
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options.read_info(&gif[..]).unwrap();
        assert_eq!((decoder.width(), decoder.height()), (192, 576));
        // The first frame of position 7's trial, as the frame function draws it.
        let seven = Filmed::new(Episode::new(
            &w,
            positions[1],
            trial_seed(Seed::new(3), positions[1]),
        ));
        let want = seven.frame();
        let mut frames = 0;
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            assert_eq!(frame.delay, 100 / FRAMES_PER_SECOND);
            assert_eq!((frame.width, frame.height), (192, 576));
            if frames == STEPS + 1 {
                // Quantised to a palette: within a unit on average, mostly exact.
                let got: Vec<u8> = frame
                    .buffer
                    .chunks_exact(4)
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect();
                let off: Vec<u8> = got
                    .iter()
                    .zip(want.rgb())
                    .map(|(a, b)| a.abs_diff(*b))
                    .collect();
                let total: usize = off.iter().map(|&d| usize::from(d)).sum();
                assert!(total < off.len(), "{} on average", total / off.len());
                let exact = off.iter().filter(|&&d| d == 0).count();
                assert!(exact > off.len() * 9 / 10, "{exact} of {}", off.len());
            }
            frames += 1;
        }
        assert_eq!(frames, 2 * (STEPS + 1));
    }
}
