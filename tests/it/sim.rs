//! The simulator's contract, on the default world and on variants of it.

use islands::khepera::{
    Constant, Controller, Motors, OVERLAP_TOLERANCE, PROBES, SENSORS, StartPosition, World,
    WorldParams, pixel_of, traced_trial, trial,
};
use islands::seed::Seed;
use proptest::prelude::*;

fn default_world() -> World {
    World::new(&WorldParams::default()).unwrap()
}

fn position(k: usize) -> StartPosition {
    StartPosition::new(k).unwrap()
}

fn constant(left: i32, right: i32) -> Constant {
    Constant(Motors::new(left, right))
}

#[test]
fn full_speed_from_position_4_scores_about_390() {
    let w = default_world();
    let root = Seed::new(11);
    let n = 50;
    let mean = (0..n)
        .map(|i| trial(&w, &mut constant(10, 10), position(4), root.child(i)).fitness)
        .sum::<f64>()
        / n as f64;
    assert!((360.0..=420.0).contains(&mean), "mean {mean}");
}

#[test]
fn standing_still_scores_minus_half_the_starting_gap() {
    let w = default_world();
    for k in 0..9 {
        let p = position(k);
        let (robot, b) = w.start(p);
        let gap = (robot.x - b.0).hypot(robot.y - b.1);
        let o = trial(&w, &mut constant(0, 0), p, Seed::new(k as u64));
        assert_eq!(o.fitness, -0.5 * gap, "position {k}");
        assert_eq!(o.box_displacement, 0.0);
    }
}

#[test]
fn spinning_in_place_leaves_the_box_where_it_was() {
    let w = default_world();
    let (o, trace) = traced_trial(&w, &mut constant(10, -10), position(4), Seed::new(5));
    assert_eq!(o.box_displacement, 0.0);
    let start = trace.robot[0];
    for p in &trace.robot {
        assert!((p.x - start.x).abs() < 1e-9 && (p.y - start.y).abs() < 1e-9);
    }
    // About 0.2 rad a step, clockwise on screen: 100 steps turn about 20 rad.
    let turned: f64 = trace
        .robot
        .windows(2)
        .map(|w| islands::khepera::wrap_angle(w[1].alpha - w[0].alpha))
        .sum();
    assert!((-21.0..=-19.0).contains(&turned), "{turned}");
}

#[test]
fn a_trace_has_every_step_and_ends_at_the_outcome() {
    let w = default_world();
    let (o, t) = traced_trial(&w, &mut constant(10, 9), position(2), Seed::new(1));
    assert_eq!(t.robot.len(), islands::khepera::STEPS + 1);
    assert_eq!(t.boxes.len(), islands::khepera::STEPS + 1);
    let (r, b) = (t.robot[100], t.boxes[100]);
    assert_eq!(o.final_distance, islands::math::hypot(r.x - b.0, r.y - b.1));
    assert_eq!(
        o,
        trial(&w, &mut constant(10, 9), position(2), Seed::new(1))
    );
}

#[test]
fn the_same_seed_gives_the_same_trace_and_another_seed_another() {
    let w = default_world();
    let run = |s| traced_trial(&w, &mut constant(10, 7), position(5), Seed::new(s));
    let (a, b, c) = (run(3), run(3), run(4));
    let bits = |t: &islands::khepera::Trace| {
        t.robot
            .iter()
            .flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.alpha.to_bits()])
            .chain(t.boxes.iter().flat_map(|b| [b.0.to_bits(), b.1.to_bits()]))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a.1), bits(&b.1));
    assert_eq!(a.0.fitness.to_bits(), b.0.fitness.to_bits());
    assert_ne!(bits(&a.1), bits(&c.1));
}

/// How near a wall pixel the robot's centre may be for the next step to be free of wall
/// collisions: the probes sit 30 mm out, a step moves at most 5 mm, and a pixel's centre is
/// within 1.5 mm of any point of it.
const COLLISION_FREE: f64 = 30.0 + 5.0 + 1.5;

#[test]
fn constant_drives_mirror_each_other_between_k_and_8_minus_k_until_a_wall_collision() {
    // KSim's wall collisions are not mirror-symmetric (its undoing probes' index runs the
    // other way round from the heading), so the trajectories are compared until the robot
    // comes near enough to a wall to touch it; the sensors, the motors and the box are.
    let mut p = WorldParams::default().with_smooth_walls();
    p.noise = false;
    let w = World::new(&p).unwrap();
    let centre = 0.5 * (p.corridor_left + p.corridor_right);
    let pixel = islands::khepera::PIXEL;
    let drives = [(10, 10), (10, 8), (6, 10), (10, 3), (-4, 9), (10, -2)];
    let (mut compared, mut all) = (0, 0);
    for k in 0..9 {
        for &(l, r) in &drives {
            let (_, a) = traced_trial(&w, &mut constant(l, r), position(k), Seed::new(0));
            let (_, b) = traced_trial(&w, &mut constant(r, l), position(8 - k), Seed::new(0));
            all += a.robot.len();
            for step in 0..a.robot.len() {
                let (ra, rb) = (a.robot[step], b.robot[step]);
                let (ba, bb) = (a.boxes[step], b.boxes[step]);
                let what = format!("position {k}, ({l}, {r}), step {step}");
                assert!(
                    (ra.x - (2.0 * centre - rb.x)).abs() <= pixel,
                    "robot x: {what}"
                );
                assert!((ra.y - rb.y).abs() <= pixel, "robot y: {what}");
                assert!(
                    (ba.0 - (2.0 * centre - bb.0)).abs() <= pixel,
                    "box x: {what}"
                );
                assert!((ba.1 - bb.1).abs() <= pixel, "box y: {what}");
                compared += 1;
                let near =
                    |q: islands::khepera::Pose| w.bitmap().disc_hits_wall(q.x, q.y, COLLISION_FREE);
                if near(ra) || near(rb) {
                    break;
                }
            }
        }
    }
    assert!(
        compared * 2 > all,
        "only {compared} of {all} steps compared"
    );
}

#[test]
fn the_sensors_mirror_each_other_exactly_across_the_corridor() {
    // Sensor k of a robot at (x, y) facing alpha reads what the mirrored sensor reads at
    // (1000 - x, y) facing pi - alpha, on smooth walls (KSim truncates each sample's offset
    // toward zero, and -offset truncates to minus the same pixel count).
    use islands::khepera::sensors::{Disc, read};
    use rand::RngExt;
    const MIRROR: [usize; SENSORS] = [5, 4, 3, 2, 1, 0, 7, 6];
    let p = WorldParams::default().with_smooth_walls();
    let w = World::new(&p).unwrap();
    let size = 2.0 * 0.5 * (p.corridor_left + p.corridor_right);
    let mut rng = Seed::new(21).rng();
    let (mut readings, mut differ, mut seen) = (0, 0, 0);
    while readings < 80_000 {
        let pose = islands::khepera::Pose {
            x: rng.random_range(390.0..610.0),
            y: rng.random_range(70.0..930.0),
            alpha: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        };
        if w.bitmap().disc_hits_wall(pose.x, pose.y, 27.5) {
            continue;
        }
        let mirrored = islands::khepera::Pose {
            x: size - pose.x,
            alpha: islands::khepera::wrap_angle(std::f64::consts::PI - pose.alpha),
            ..pose
        };
        let far = |q: islands::khepera::Pose| Disc {
            x: q.x,
            y: q.y + 2000.0,
            r: 1.0,
        };
        let a = read(w.bitmap(), &far(pose), pose, None);
        let b = read(w.bitmap(), &far(mirrored), mirrored, None);
        for k in 0..SENSORS {
            readings += 1;
            differ += usize::from(a[k] != b[MIRROR[k]]);
            seen += usize::from(a[k] > 0);
        }
    }
    // Rounding in cos(pi - alpha) may move a sample that lies within 1e-15 of a pixel's
    // edge: allow one reading in ten thousand.
    assert!(differ * 10_000 <= readings, "{differ} of {readings} differ");
    assert!(seen * 10 > readings, "only {seen} readings saw a wall");
}

/// A controller that replays a fixed sequence of commands, each held for some steps.
struct Replay {
    commands: Vec<Motors>,
    step: usize,
}

impl Controller for Replay {
    fn reset(&mut self) {
        self.step = 0;
    }
    fn act(&mut self, _: &[u16; SENSORS]) -> Motors {
        let m = self.commands[self.step.min(self.commands.len() - 1)];
        self.step += 1;
        m
    }
}

/// How near a wall pixel's centre the robot's centre may come, mm. KSim's collision rule
/// keeps a wall slide even when it leaves a probe (30 mm out) on a wall, and a turned brick's
/// corner can come between two probes; over every constant drive and 20,000 random drives
/// the robot's centre came no nearer than 18.4 mm to a wall pixel in the rough default world.
const ROBOT_WALL_CLEARANCE: f64 = 15.0;

/// Check the contact invariants after every step of a trace; say whether the box came
/// within a pixel of a wall (so that callers can tell the walls were really tested). On
/// smooth walls no probe of the robot ever ends a step on a wall; on rough ones the robot's
/// centre keeps [`ROBOT_WALL_CLEARANCE`].
fn check_invariants(w: &World, trace: &islands::khepera::Trace) -> Result<bool, String> {
    let r = w.box_radius();
    let smooth = w.params().left_wall.pattern == "." && w.params().right_wall.pattern == ".";
    let mut touched = false;
    for (step, (p, b)) in trace.robot.iter().zip(&trace.boxes).enumerate() {
        let (i, j) = pixel_of(p.x, p.y);
        if w.bitmap().disc_hits_wall(p.x, p.y, ROBOT_WALL_CLEARANCE) {
            return Err(format!(
                "robot centre within {ROBOT_WALL_CLEARANCE} mm of a wall at step {step}"
            ));
        }
        if smooth
            && PROBES
                .iter()
                .any(|&(dx, dy)| w.bitmap().occupied(i + dx, j + dy))
        {
            return Err(format!(
                "a probe of the robot in a smooth wall at step {step}"
            ));
        }
        if w.bitmap().disc_hits_wall(b.0, b.1, r) {
            return Err(format!("box in a wall at step {step}: {b:?}"));
        }
        let gap = (p.x - b.0).hypot(p.y - b.1);
        if gap < w.touching() - OVERLAP_TOLERANCE - 1e-9 {
            return Err(format!(
                "robot overlaps the box by {} mm at step {step}",
                w.touching() - gap
            ));
        }
        touched |= w
            .bitmap()
            .disc_hits_wall(b.0, b.1, r + islands::khepera::PIXEL);
    }
    Ok(touched)
}

#[test]
fn every_constant_drive_keeps_robot_and_box_off_the_walls() {
    // Slots near the walls, so that constant drives press the box against them.
    let w = World::new(&WorldParams {
        robot_slot_offset: 70.0,
        box_slot_offset: 70.0,
        ..WorldParams::default()
    })
    .unwrap();
    let mut touched = 0;
    for k in 0..9 {
        for l in -10..=10 {
            for r in -10..=10 {
                let seed = Seed::new((k * 441 + (l + 10) * 21 + r + 10) as u64);
                let (_, trace) = traced_trial(&w, &mut constant(l, r), position(k as usize), seed);
                touched += usize::from(
                    check_invariants(&w, &trace)
                        .unwrap_or_else(|e| panic!("position {k}, ({l}, {r}): {e}")),
                );
            }
        }
    }
    // The sweep must really press the box against the walls for the check to mean much.
    assert!(
        touched >= 20,
        "the box touched a wall in only {touched} trials"
    );
}

fn segments() -> impl Strategy<Value = Vec<Motors>> {
    let motors = (-10..=10i32, -10..=10i32).prop_map(|(l, r)| Motors::new(l, r));
    prop::collection::vec((motors, 1..40usize), 1..8).prop_map(|segs| {
        segs.into_iter()
            .flat_map(|(m, n)| std::iter::repeat_n(m, n))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn random_drives_keep_the_robot_off_the_walls_and_push_no_box_into_one(
        commands in segments(),
        k in 0..9usize,
        seed in any::<u64>(),
        rough in any::<bool>(),
    ) {
        let mut p = WorldParams::default();
        if !rough {
            p = p.with_smooth_walls();
        }
        let w = World::new(&p).unwrap();
        let mut c = Replay { commands, step: 0 };
        let (_, trace) = traced_trial(&w, &mut c, position(k), Seed::new(seed));
        if let Err(e) = check_invariants(&w, &trace) {
            return Err(TestCaseError::fail(e));
        }
    }
}

/// A controller that keeps every reading it is given.
struct Recording<'a> {
    inner: &'a mut dyn Controller,
    readings: Vec<[u16; SENSORS]>,
}

impl Controller for Recording<'_> {
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn act(&mut self, sensors: &[u16; SENSORS]) -> Motors {
        self.readings.push(*sensors);
        self.inner.act(sensors)
    }
}

/// Every number of a trial, bit for bit, and every reading.
fn bits(o: &islands::khepera::Outcome, t: &islands::khepera::Trace, r: &Recording) -> Vec<u64> {
    let poses = t.robot.iter().flat_map(|p| [p.x, p.y, p.alpha]);
    let boxes = t.boxes.iter().flat_map(|b| [b.0, b.1]);
    let outcome = [o.fitness, o.box_displacement, o.final_distance];
    let numbers = poses.chain(boxes).chain(outcome).map(f64::to_bits);
    let readings = r.readings.iter().flatten().map(|&v| u64::from(v));
    numbers.chain(readings).collect()
}

/// The fast path (sensors' and the box's shortcuts) against the plain rules, over random
/// networks, the evolved controller of the benchmarks and constant drives, from every
/// position, in the default, a smooth and a rough world, with and without noise.
#[test]
fn the_fast_path_is_the_reference_bit_for_bit() {
    use islands::evolve::{Chromosome, EaParams};
    use islands::khepera::reference;
    use islands::network::{MirroredController, Topology};
    let mut rough = WorldParams::default();
    rough.left_wall.tilt_deg = 40.0;
    rough.right_wall.tilt_deg = 40.0;
    let quiet = WorldParams {
        noise: false,
        ..WorldParams::default()
    };
    let worlds = [
        WorldParams::default(),
        WorldParams::default().with_smooth_walls(),
        rough,
        quiet,
    ];
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/fixtures/evolved.json");
    let evolved = islands::controller::ControllerFile::load(std::path::Path::new(path))
        .unwrap()
        .genome;
    let mut rng = Seed::new(31).rng();
    let mut genomes = vec![evolved];
    for _ in 0..6 {
        let c = Chromosome::random(Topology::default(), &EaParams::default(), 0, &mut rng);
        genomes.push(c.unwrap().genome().clone());
    }
    let (mut pushed, mut rubbing, mut seen) = (0, 0, 0);
    for (w, params) in worlds.iter().enumerate() {
        let world = World::new(params).unwrap();
        for p in StartPosition::all() {
            let seed = Seed::new(1000 + 10 * w as u64 + p.index() as u64);
            let mut drivers: Vec<Box<dyn Controller>> = genomes
                .iter()
                .map(|g| Box::new(MirroredController::new(g)) as Box<dyn Controller>)
                .collect();
            drivers.push(Box::new(constant(10, 10)));
            // Curves that take robot and box into the walls.
            drivers.push(Box::new(constant(10, 7)));
            drivers.push(Box::new(constant(7, 10)));
            drivers.push(Box::new(constant(-3, 10)));
            for (d, driver) in drivers.iter_mut().enumerate() {
                let mut fast = Recording {
                    inner: driver.as_mut(),
                    readings: Vec::new(),
                };
                let (o, t) = traced_trial(&world, &mut fast, p, seed);
                let fast_bits = bits(&o, &t, &fast);
                let mut plain = Recording {
                    inner: driver.as_mut(),
                    readings: Vec::new(),
                };
                let (ro, rt) = reference::trial(&world, &mut plain, p, seed);
                assert_eq!(
                    fast_bits,
                    bits(&ro, &rt, &plain),
                    "world {w}, position {p}, driver {d}"
                );
                pushed += usize::from(o.box_displacement > 1.0);
                // Steps with the box within half a millimetre of a wall, where the box's
                // wall tests decide.
                let r = world.box_radius() + 0.5;
                rubbing += t
                    .boxes
                    .iter()
                    .filter(|b| reference::disc_hits_wall(world.bitmap(), b.0, b.1, r))
                    .count();
                seen += plain
                    .readings
                    .iter()
                    .flatten()
                    .filter(|&&v| v > 100)
                    .count();
            }
        }
    }
    // The trials push the box and miss it, rub it along walls and see walls and box. The
    // evolved controller is the one that takes the box along a wall (constant drives lose it
    // first); the box's wall tests are also checked one by one against the plain rule in
    // `khepera::world`'s tests.
    assert!(
        pushed > 100 && pushed < 360,
        "{pushed} trials pushed the box"
    );
    assert!(rubbing > 300, "{rubbing} steps with the box against a wall");
    assert!(seen > 50_000, "{seen} readings above 100");
}
