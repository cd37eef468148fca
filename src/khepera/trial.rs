//! One trial: a controller drives the robot for 100 steps from a starting position.

use super::pushing::{aim, push, settle, slide};
#[cfg(target_arch = "x86_64")]
use super::robot::motion_noise_lanes;
use super::robot::{Motors, Pose, collide, kinematics_by, motion_noise};
use super::rules::{Fast, Rules};
#[cfg(target_arch = "x86_64")]
use super::sensors;
use super::sensors::{Disc, Heading, SENSORS};
use super::world::{StartPosition, World};
use crate::math::hypot;
#[cfg(target_arch = "x86_64")]
use crate::seed::lanes::Lanes;
use crate::seed::{Rng, Seed};
use std::ops::Deref;

/// Steps in one trial. \[paper\]
pub const STEPS: usize = 100;

/// Weight of the final robot-to-box distance in the "global-external" fitness. \[paper\]
const DISTANCE_WEIGHT: f64 = 0.5;

/// Anything that drives the robot: reads the 8 sensors, returns two motor commands in
/// -10..=10 (the simulator clamps anything outside).
pub trait Controller {
    /// Forget everything before a new trial (recurrent state starts at zero \[paper\]).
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
    /// The "global-external" fitness \[paper\]: box displacement minus half the final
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
    /// The robot's pose and the box's centre after one more step.
    pub(crate) fn record(&mut self, robot: Pose, the_box: (f64, f64)) {
        self.robot.push(robot);
        self.boxes.push(the_box);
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
    let mut episode = Episode::start::<R>(world, position, seed);
    controller.reset();
    if let Some(t) = trace.as_deref_mut() {
        t.record(episode.robot, episode.the_box);
    }
    while !episode.done() {
        let motors = controller.act(&episode.sensors);
        episode.advance::<R>(motors);
        if let Some(t) = trace.as_deref_mut() {
            t.record(episode.robot, episode.the_box);
        }
    }
    episode.outcome()
}

/// One trial a step at a time, for a controller outside the simulator (an agent of a
/// reinforcement-learning library, say): the very steps, draws and outcome of [`trial`] for
/// the same world, position and seed, whatever drives it.
///
/// Each step answers the sensor readings of [`Episode::sensors`] with two motor commands;
/// the trial ends after [`STEPS`] steps.
/// `W` is how the episode holds its world: `&World` borrowed, or an `Arc<World>` shared.
#[derive(Clone, Debug)]
pub struct Episode<W: Deref<Target = World>> {
    world: W,
    rng: Rng,
    robot: Pose,
    the_box: (f64, f64),
    start_box: (f64, f64),
    steps: usize,
    sensors: [u16; SENSORS],
    /// The robot's heading with its sines and cosines, kept from step to step.
    heading: Heading,
}

impl<W: Deref<Target = World>> Episode<W> {
    /// The trial from `position` whose noise is drawn from `seed`, before its first step.
    pub fn new(world: W, position: StartPosition, seed: Seed) -> Self {
        Episode::start::<Fast>(world, position, seed)
    }

    fn start<R: Rules>(world: W, position: StartPosition, seed: Seed) -> Self {
        let (robot, start_box) = world.start(position);
        let mut episode = Episode {
            world,
            rng: seed.rng(),
            robot,
            the_box: start_box,
            start_box,
            steps: 0,
            sensors: [0; SENSORS],
            heading: Heading::new(robot),
        };
        episode.sense::<R>(true);
        episode
    }

    /// The world the trial is in.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The readings, 0 to 1023 each, that the next step's motor commands answer (noise
    /// included). After the last step: the final pose's readings without noise, since no
    /// step follows that would draw it.
    pub fn sensors(&self) -> &[u16; SENSORS] {
        &self.sensors
    }

    /// Steps taken so far, 0 to [`STEPS`].
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Whether all [`STEPS`] steps are taken.
    pub fn done(&self) -> bool {
        self.steps == STEPS
    }

    /// The robot's pose now.
    pub fn robot(&self) -> Pose {
        self.robot
    }

    /// The box's centre now, mm.
    pub fn box_centre(&self) -> (f64, f64) {
        self.the_box
    }

    /// The paper's fitness of the trial as it stands: after the last step, the trial's
    /// [`Outcome`].
    pub fn outcome(&self) -> Outcome {
        let (robot, the_box) = (self.robot, self.the_box);
        let box_displacement = hypot(the_box.0 - self.start_box.0, the_box.1 - self.start_box.1);
        let final_distance = hypot(robot.x - the_box.0, robot.y - the_box.1);
        Outcome {
            fitness: box_displacement - DISTANCE_WEIGHT * final_distance,
            box_displacement,
            final_distance,
        }
    }

    /// One step with `motors` (each clamped to -10..=10). `false`, and nothing done, once the
    /// trial is over.
    pub fn step(&mut self, motors: Motors) -> bool {
        if self.done() {
            return false;
        }
        self.advance::<Fast>(motors);
        if self.done() {
            self.sense::<Fast>(false);
        }
        true
    }

    /// The box as the sensors see it.
    fn disc(&self) -> Disc {
        Disc {
            x: self.the_box.0,
            y: self.the_box.1,
            r: self.world.box_radius(),
        }
    }

    /// The readings for the pose now, noisy when the world is and `noisy` asks.
    fn sense<R: Rules>(&mut self, noisy: bool) {
        let disc = self.disc();
        let rng = (noisy && self.world.noise()).then_some(&mut self.rng);
        self.heading.at(self.robot);
        self.sensors = R::read(self.world.bitmap(), &disc, &mut self.heading, rng);
    }

    /// The noiseless sums of the readings for the pose now (by the fast rules), for
    /// episodes side by side that draw their noise together: the first half of
    /// [`sense`](Self::sense).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn sums(&mut self) -> [u32; SENSORS] {
        let disc = self.disc();
        self.heading.at(self.robot);
        sensors::sums_at(self.world.bitmap(), &disc, &mut self.heading)
    }

    /// A step by the rules `R`: motion, collisions and the box, then (unless it was the last)
    /// the next step's readings.
    #[inline(always)]
    fn advance<R: Rules>(&mut self, motors: Motors) {
        let moved = self.moved::<R>(motors);
        self.push_to::<R>(moved);
        self.sense_next::<R>();
    }

    /// The first part of a step: where the robot's motion with `motors` and its wall
    /// collisions take it (the motor noise drawn).
    #[inline(always)]
    fn moved<R: Rules>(&mut self, motors: Motors) -> Pose {
        let noise = self.motion_noise();
        self.moved_by::<R>(motors, noise)
    }

    /// A step's motor noise ([`motion_noise`]), drawn when the world has noise.
    #[inline(always)]
    fn motion_noise(&mut self) -> (f64, f64, f64) {
        motion_noise(self.world.noise().then_some(&mut self.rng))
    }

    /// [`moved`](Self::moved) with the motor noise's factors drawn already
    /// ([`motion_noise`]).
    #[inline(always)]
    fn moved_by<R: Rules>(&self, motors: Motors, noise: (f64, f64, f64)) -> Pose {
        let world = &*self.world;
        let heading = &self.heading;
        let moved = kinematics_by(self.robot, motors.clamped(), noise, |a| {
            R::sin_cos(heading, a)
        });
        collide(
            world.bitmap(),
            self.robot,
            moved,
            world.refuse_blocked_slides(),
        )
    }

    /// The second part: the robot at `moved` and the box resolved, and the step counted.
    #[inline(always)]
    fn push_to<R: Rules>(&mut self, moved: Pose) {
        let settled = push::<R>(&self.world, self.robot, self.the_box, moved);
        self.settled(settled);
    }

    /// The robot and the box where a step's push left them, and the step counted.
    #[inline(always)]
    fn settled(&mut self, (robot, the_box): (Pose, (f64, f64))) {
        (self.robot, self.the_box) = (robot, the_box);
        self.steps += 1;
    }

    /// The last part: unless the step was the last, the next step's readings.
    #[inline(always)]
    fn sense_next<R: Rules>(&mut self) {
        if !self.done() {
            self.sense::<R>(true);
        }
    }
}

/// Episodes stepped side by side, in lockstep ([`Lockstep::advance`]): each the very episode
/// it is alone (the same draws from its own generator, in its own order; the same
/// outcome), only the interleaving of their work differs.
///
/// Four episodes with noise, at the same step, on a machine with AVX2, draw their noise
/// together: their generators are taken side by side when the lockstep begins ([`Lanes`]),
/// drawn from there, and put back into the episodes by [`Lockstep::finish`].
pub(crate) struct Lockstep<'a, W: Deref<Target = World>, const N: usize> {
    episodes: &'a mut [Episode<W>; N],
    /// The 4 episodes' generators side by side, when they draw together; the episodes' own
    /// are behind them until `finish` puts them back.
    #[cfg(target_arch = "x86_64")]
    lanes: Option<Lanes>,
}

impl<'a, W: Deref<Target = World>, const N: usize> Lockstep<'a, W, N> {
    /// The episodes, to be stepped together.
    pub(crate) fn new(episodes: &'a mut [Episode<W>; N]) -> Self {
        #[cfg(target_arch = "x86_64")]
        let lanes = <&[Episode<W>; 4]>::try_from(&episodes[..])
            .ok()
            .filter(|four| draw_together(four))
            // SAFETY: `draw_together` holds, so the machine has AVX2.
            .map(|four| unsafe { Lanes::load(four.each_ref().map(|e| &e.rng)) });
        Lockstep {
            episodes,
            #[cfg(target_arch = "x86_64")]
            lanes,
        }
    }

    /// The episodes as they stand: their readings, their steps, their outcomes. Not their
    /// generators, which stay behind until [`finish`](Self::finish) while the episodes draw
    /// together (so an episode cloned from here must not be stepped).
    pub(crate) fn episodes(&self) -> &[Episode<W>; N] {
        self.episodes
    }

    /// A step of every episode with its motors, part by part across them: every episode's
    /// motion and collisions, then every one's push (its aim, then its slide, then the
    /// robot settled against the box: `pushing::push`'s parts), then every one's readings.
    /// So the episodes' independent chains of operations (square roots, divisions) overlap
    /// in the machine. No episode may be over.
    #[inline(always)]
    pub(crate) fn advance(&mut self, motors: [Motors; N]) {
        let episodes = &mut *self.episodes;
        debug_assert!(episodes.iter().all(|e| !e.done()));
        #[cfg(target_arch = "x86_64")]
        if let (Some(lanes), Ok(four), Ok(motors)) = (
            self.lanes.as_mut(),
            <&mut [Episode<W>; 4]>::try_from(&mut episodes[..]),
            <[Motors; 4]>::try_from(&motors[..]),
        ) {
            // SAFETY: the lanes are taken only where `draw_together` holds.
            unsafe { advance_four(four, motors, lanes) };
            return;
        }
        let mut noise = [(1.0, 1.0, 1.0); N];
        for (factors, e) in noise.iter_mut().zip(episodes.iter_mut()) {
            *factors = e.motion_noise();
        }
        move_and_push(episodes, motors, noise);
        for episode in episodes.iter_mut() {
            episode.sense_next::<Fast>();
        }
    }

    /// The end of the lockstep: the generators drawn side by side put back into their
    /// episodes.
    pub(crate) fn finish(self) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(lanes), Ok(four)) = (
            self.lanes,
            <&mut [Episode<W>; 4]>::try_from(&mut self.episodes[..]),
        ) {
            // SAFETY: the lanes are taken only where the machine has AVX2.
            unsafe { lanes.store(four.each_mut().map(|e| &mut e.rng)) };
        }
    }
}

/// Whether 4 episodes draw their noise together: the machine has AVX2, their worlds have
/// noise, and all are at the same step (so that all read their sensors after each step, or
/// none).
#[cfg(target_arch = "x86_64")]
fn draw_together<W: Deref<Target = World>>(episodes: &[Episode<W>; 4]) -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && episodes
            .iter()
            .all(|e| e.world.noise() && e.steps == episodes[0].steps)
}

/// [`Lockstep::advance`] of 4 episodes drawing their noise together from `lanes`: the
/// motor noise of all 4 ([`motion_noise_lanes`]), their steps, and, unless the step was
/// the last, the readings' noise of all 4 ([`sensors::noisy_lanes`]).
///
/// # Safety
/// [`draw_together`] must hold.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn advance_four<W: Deref<Target = World>>(
    episodes: &mut [Episode<W>; 4],
    motors: [Motors; 4],
    lanes: &mut Lanes,
) {
    // SAFETY: the machine has AVX2.
    let noise = unsafe { motion_noise_lanes(lanes) };
    move_and_push(episodes, motors, noise);
    // All 4 are at the same step.
    if !episodes[0].done() {
        let mut sums = [[0; SENSORS]; 4];
        for (sums, episode) in sums.iter_mut().zip(episodes.iter_mut()) {
            *sums = episode.sums();
        }
        // SAFETY: the machine has AVX2.
        let readings = unsafe { sensors::noisy_lanes(&sums, lanes) };
        for (episode, readings) in episodes.iter_mut().zip(readings) {
            episode.sensors = readings;
        }
    }
}

/// The parts of a step of every episode before its readings: every episode's motion with
/// its motor noise's factors `noise`, and its collisions, then every one's push.
#[inline(always)]
fn move_and_push<W: Deref<Target = World>, const N: usize>(
    episodes: &mut [Episode<W>; N],
    motors: [Motors; N],
    noise: [(f64, f64, f64); N],
) {
    // Loops, not `array::from_fn`, whose closures the compiler leaves out of line: their
    // results then go through memory, and `perf` found the step waiting on those loads.
    let mut moved = [Pose::default(); N];
    for (((pose, episode), motors), noise) in
        moved.iter_mut().zip(episodes.iter()).zip(motors).zip(noise)
    {
        *pose = episode.moved_by::<Fast>(motors, noise);
    }
    let mut aims = [None; N];
    for ((target, e), &pose) in aims.iter_mut().zip(episodes.iter()).zip(&moved) {
        *target = aim(&e.world, e.robot, e.the_box, pose);
    }
    let mut slid = [None; N];
    for ((the_box, e), target) in slid.iter_mut().zip(episodes.iter()).zip(aims) {
        *the_box = target.map(|to| slide::<Fast>(&e.world, e.the_box, to));
    }
    for ((episode, moved), slid) in episodes.iter_mut().zip(moved).zip(slid) {
        let settled = settle(&episode.world, episode.robot, episode.the_box, moved, slid);
        episode.settled(settled);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::{WorldParams, sensors};

    /// Steers away from whichever side reads more: its path depends on every reading.
    struct Steering;

    impl Controller for Steering {
        fn reset(&mut self) {}
        fn act(&mut self, s: &[u16; SENSORS]) -> Motors {
            let left = i32::from(s[0]) + i32::from(s[1]) + i32::from(s[2]);
            let right = i32::from(s[3]) + i32::from(s[4]) + i32::from(s[5]);
            let turn = ((left - right) / 300).clamp(-5, 5);
            Motors::new(10 - turn.max(0), 10 + turn.min(0))
        }
    }

    /// Episodes made by `start` (each twice alike), `ahead` of them stepped once alone
    /// first, then stepped in lockstep for `together` steps and each alone to its end, are
    /// the same episodes stepped alone all the way: the same readings and poses at every
    /// step, the generators put back where their own draws leave them, the same outcomes.
    /// (After the last step no step reads the sensors: a trial leaves the last readings,
    /// [`Episode::step`] the final pose's without noise.)
    fn lockstep_is_each_alone<const N: usize>(
        start: impl Fn(usize) -> Episode<&'static World>,
        ahead: usize,
        together: usize,
    ) {
        let mut alone: [Episode<&World>; N] = std::array::from_fn(&start);
        let mut paired: [Episode<&World>; N] = std::array::from_fn(&start);
        let same = |a: &Episode<&World>, b: &Episode<&World>| {
            if !a.done() {
                assert_eq!(a.sensors, b.sensors, "step {}", a.steps);
            }
            assert_eq!((a.robot, a.the_box, a.steps), (b.robot, b.the_box, b.steps));
        };
        for (a, b) in alone.iter_mut().zip(paired.iter_mut()).take(ahead) {
            a.step(Steering.act(&a.sensors.clone()));
            b.step(Steering.act(&b.sensors.clone()));
        }
        let mut lockstep = Lockstep::new(&mut paired);
        for _ in 0..together {
            let motors = lockstep
                .episodes()
                .each_ref()
                .map(|e| Steering.act(e.sensors()));
            lockstep.advance(motors);
            for (a, b) in alone.iter_mut().zip(lockstep.episodes()) {
                a.step(Steering.act(&a.sensors.clone()));
                same(a, b);
            }
        }
        lockstep.finish();
        for (a, b) in alone.iter_mut().zip(paired.iter_mut()) {
            assert_eq!(a.rng, b.rng, "the generators put back at step {}", a.steps);
            while !a.done() {
                a.step(Steering.act(&a.sensors.clone()));
                b.step(Steering.act(&b.sensors.clone()));
                same(a, b);
            }
            assert_eq!(a.outcome(), b.outcome());
        }
    }

    /// A world that lives as long as the tests.
    fn leaked(params: WorldParams) -> &'static World {
        Box::leak(Box::new(World::new(&params).unwrap()))
    }

    /// The episode from `positions[l]` with seed `run`'s `l`-th child.
    fn starting<const N: usize>(
        world: &'static World,
        positions: [usize; N],
        run: u64,
    ) -> impl Fn(usize) -> Episode<&'static World> {
        move |l| {
            let position = StartPosition::new(positions[l]).unwrap();
            Episode::new(world, position, Seed::new(run).child(l as u64))
        }
    }

    /// Four episodes with noise at the same step draw it together (on AVX2): for half a
    /// trial and for a whole one (whose last step reads no sensors and draws nothing).
    #[test]
    fn episodes_in_lockstep_are_each_the_episode_alone() {
        let world = leaked(WorldParams::default());
        for (run, positions) in [[0, 3, 6, 8], [2, 2, 5, 7], [1, 4, 4, 0]]
            .into_iter()
            .enumerate()
        {
            lockstep_is_each_alone::<4>(starting(world, positions, 70 + run as u64), 0, STEPS / 2);
            lockstep_is_each_alone::<4>(starting(world, positions, 80 + run as u64), 0, STEPS);
        }
    }

    /// Where the episodes do not draw together (not all at the same step, no noise, other
    /// than 4 of them), the lockstep steps each by its own generator, as alone.
    #[test]
    fn episodes_in_lockstep_that_draw_apart_are_each_the_episode_alone() {
        let noisy = leaked(WorldParams::default());
        let quiet = leaked(WorldParams {
            noise: false,
            ..WorldParams::default()
        });
        // The first one step ahead, to its last step.
        lockstep_is_each_alone::<4>(starting(noisy, [0, 3, 6, 8], 90), 1, STEPS - 1);
        lockstep_is_each_alone::<4>(starting(quiet, [0, 3, 6, 8], 91), 0, STEPS / 2);
        lockstep_is_each_alone::<3>(starting(noisy, [2, 5, 7], 92), 0, STEPS / 2);
    }

    #[test]
    fn an_episode_stepped_from_outside_is_the_trial() {
        let world = World::new(&WorldParams::default()).unwrap();
        for position in StartPosition::all() {
            let seed = Seed::new(40 + position.index() as u64);
            let mut episode = Episode::new(&world, position, seed);
            let mut path = vec![(episode.robot(), episode.box_centre())];
            while !episode.done() {
                let sensors = *episode.sensors();
                assert!(episode.step(Steering.act(&sensors)));
                path.push((episode.robot(), episode.box_centre()));
            }
            let (outcome, trace) = traced_trial(&world, &mut Steering, position, seed);
            assert_eq!(episode.outcome(), outcome, "position {position}");
            assert_eq!(episode.steps(), STEPS);
            let traced: Vec<_> = trace.robot.into_iter().zip(trace.boxes).collect();
            assert_eq!(path, traced, "position {position}");
            // Over: no more steps, and the final readings are the final pose's, noiseless.
            assert!(!episode.step(Motors::new(10, 10)));
            assert_eq!(episode.outcome(), outcome);
            let (x, y) = episode.box_centre();
            let disc = Disc {
                x,
                y,
                r: world.box_radius(),
            };
            let still = sensors::read(world.bitmap(), &disc, episode.robot(), None);
            assert_eq!(*episode.sensors(), still);
        }
    }
}
