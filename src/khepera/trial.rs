//! One trial: a controller drives the robot for 100 steps from a starting position.

use super::pushing::push;
use super::robot::{Motors, Pose, collide, kinematics};
use super::sensors::{self, Disc, SENSORS};
use super::world::{Bitmap, StartPosition, World};
use crate::math::hypot;
use crate::seed::{Rng, Seed};

/// Steps in one trial. [paper]
pub const STEPS: usize = 100;

/// Weight of the final robot-to-box distance in the "global-external" fitness. [paper]
const DISTANCE_WEIGHT: f64 = 0.5;

/// Anything that drives the robot: reads the 8 sensors, returns two motor commands in
/// -10..=10 (the simulator clamps anything outside).
pub trait Controller {
    /// Forget everything before a new trial (recurrent state starts at zero [paper]).
    fn reset(&mut self);
    /// One step's motor commands from one step's sensor readings, 0 to 1023 each.
    fn act(&mut self, sensors: &[u16; SENSORS]) -> Motors;
}

/// A controller that ignores its sensors and drives at constant speeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Constant(pub Motors);

impl Controller for Constant {
    fn reset(&mut self) {}
    fn act(&mut self, _: &[u16; SENSORS]) -> Motors {
        self.0
    }
}

/// What a trial achieved.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// The "global-external" fitness [paper]: box displacement minus half the final
    /// robot-to-box distance, mm.
    pub fitness: f64,
    /// How far the box's centre ended from where it started, mm.
    pub box_displacement: f64,
    /// The final distance between robot and box centres, mm.
    pub final_distance: f64,
}

/// The robot's pose and the box's centre before the first step and after every step.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Trace {
    pub robot: Vec<Pose>,
    pub boxes: Vec<(f64, f64)>,
}

impl Trace {
    fn record(&mut self, robot: Pose, the_box: (f64, f64)) {
        self.robot.push(robot);
        self.boxes.push(the_box);
    }
}

/// The rules of a trial that have a fast implementation, with shortcuts that provably change
/// no result, and a plain one to check it against ([`super::reference`]): the 8 readings and
/// the box's tests against the walls. Everything else a trial does is shared.
pub(crate) trait Rules {
    fn read(b: &Bitmap, the_box: &Disc, pose: Pose, rng: Option<&mut Rng>) -> [u16; SENSORS];
    fn wall_normal(b: &Bitmap, x: f64, y: f64, r: f64) -> Option<(f64, f64)>;
    fn disc_hits_wall(b: &Bitmap, x: f64, y: f64, r: f64) -> bool;
}

/// The fast rules: what [`trial`] runs.
pub(crate) struct Fast;

impl Rules for Fast {
    #[inline(always)]
    fn read(b: &Bitmap, the_box: &Disc, pose: Pose, rng: Option<&mut Rng>) -> [u16; SENSORS] {
        sensors::read(b, the_box, pose, rng)
    }
    #[inline(always)]
    fn wall_normal(b: &Bitmap, x: f64, y: f64, r: f64) -> Option<(f64, f64)> {
        b.wall_normal(x, y, r)
    }
    #[inline(always)]
    fn disc_hits_wall(b: &Bitmap, x: f64, y: f64, r: f64) -> bool {
        b.disc_hits_wall(x, y, r)
    }
}

/// Run one trial. A pure function of (world, controller, position, seed): the only
/// randomness is the simulator's noise, drawn from `seed` in a fixed order.
pub fn trial<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    position: StartPosition,
    seed: Seed,
) -> Outcome {
    run::<C, Fast>(world, controller, position, seed, None)
}

/// Run one trial and record every step.
pub fn traced_trial<C: Controller + ?Sized>(
    world: &World,
    controller: &mut C,
    position: StartPosition,
    seed: Seed,
) -> (Outcome, Trace) {
    let mut trace = Trace {
        robot: Vec::with_capacity(STEPS + 1),
        boxes: Vec::with_capacity(STEPS + 1),
    };
    let outcome = run::<C, Fast>(world, controller, position, seed, Some(&mut trace));
    (outcome, trace)
}

/// A trial by the rules `R`, recorded in `trace` if one is given.
pub(super) fn run<C: Controller + ?Sized, R: Rules>(
    world: &World,
    controller: &mut C,
    position: StartPosition,
    seed: Seed,
    mut trace: Option<&mut Trace>,
) -> Outcome {
    let mut rng = seed.rng();
    let noise = world.noise();
    let bitmap = world.bitmap();
    let r = world.box_radius();
    let (mut robot, start_box) = world.start(position);
    let mut the_box = start_box;
    controller.reset();
    if let Some(t) = trace.as_deref_mut() {
        t.record(robot, the_box);
    }
    for _ in 0..STEPS {
        let disc = Disc {
            x: the_box.0,
            y: the_box.1,
            r,
        };
        let readings = R::read(bitmap, &disc, robot, noise.then_some(&mut rng));
        let motors = controller.act(&readings).clamped();
        let moved = kinematics(robot, motors, noise.then_some(&mut rng));
        let moved = collide(bitmap, robot, moved, world.refuse_blocked_slides());
        (robot, the_box) = push::<R>(world, robot, the_box, moved);
        if let Some(t) = trace.as_deref_mut() {
            t.record(robot, the_box);
        }
    }
    let box_displacement = hypot(the_box.0 - start_box.0, the_box.1 - start_box.1);
    let final_distance = hypot(robot.x - the_box.0, robot.y - the_box.1);
    Outcome {
        fitness: box_displacement - DISTANCE_WEIGHT * final_distance,
        box_displacement,
        final_distance,
    }
}
