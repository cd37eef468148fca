//! Glue: box pushing as an [`evolve::Task`](crate::evolve::Task). The only module that sees
//! both the simulator and the networks and the EA.

use crate::evolve::Task;
use crate::khepera::{
    Controller, Episode, Lockstep, Motors, Outcome, SENSORS, StartPosition, World, trial,
};
use crate::network::{Genome, LANES, MirroredController};
use crate::seed::Seed;

/// A network drives the Khepera: its left and right outputs are the left and right motors.
impl Controller for MirroredController {
    fn reset(&mut self) {
        MirroredController::reset(self);
    }

    fn act(&mut self, sensors: &[u16; SENSORS]) -> Motors {
        let (left, right) = self.step(sensors);
        Motors::new(left, right)
    }
}

/// The paper's task: push the box up the corridor. Instance k is starting position k, and
/// an episode's fitness is one trial's "global-external" fitness.
pub struct BoxPushing {
    world: World,
}

impl BoxPushing {
    pub fn new(world: World) -> Self {
        BoxPushing { world }
    }

    pub fn world(&self) -> &World {
        &self.world
    }
}

/// The trials `jobs` of one controller (`job` gives each one's starting position and seed),
/// each outcome handed to `each` in order: runs of [`LANES`] side by side, in lockstep
/// with one network stepping them all, the rest one at a time. Each outcome is [`trial`]'s.
pub fn trials<J>(
    world: &World,
    controller: &mut MirroredController,
    jobs: &[J],
    job: impl Fn(&J) -> (StartPosition, Seed),
    mut each: impl FnMut(Outcome),
) {
    let mut runs = jobs.chunks_exact(LANES);
    for run in &mut runs {
        let run: [(StartPosition, Seed); LANES] = std::array::from_fn(|k| job(&run[k]));
        side_by_side(world, controller, &run)
            .into_iter()
            .for_each(&mut each);
    }
    for j in runs.remainder() {
        let (position, seed) = job(j);
        each(trial(world, controller, position, seed));
    }
}

/// [`LANES`] trials of one controller side by side, in lockstep: each is the trial it
/// would be alone (its own episode, noise and recurrent state; the same [`Outcome`] as
/// [`trial`]'s), and all share the network's steps.
fn side_by_side(
    world: &World,
    controller: &mut MirroredController,
    jobs: &[(StartPosition, Seed); LANES],
) -> [Outcome; LANES] {
    let mut episodes = jobs.map(|(position, seed)| Episode::new(world, position, seed));
    let mut run = Lockstep::new(&mut episodes);
    controller.reset();
    while !run.episodes()[0].done() {
        let mut sensors = [[0; SENSORS]; LANES];
        for (readings, episode) in sensors.iter_mut().zip(run.episodes()) {
            *readings = *episode.sensors();
        }
        let motors = controller
            .step_lanes(&sensors)
            .map(|(left, right)| Motors::new(left, right));
        run.advance(motors);
    }
    run.finish();
    episodes.each_ref().map(|e| e.outcome())
}

/// Starting position `instance`.
fn position(instance: usize) -> StartPosition {
    StartPosition::new(instance).expect("the EA asks only for instances below instances()")
}

impl Task for BoxPushing {
    fn instances(&self) -> usize {
        StartPosition::COUNT
    }

    fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64 {
        let mut controller = MirroredController::new(genome);
        trial(&self.world, &mut controller, position(instance), seed).fitness
    }

    fn lanes(&self) -> usize {
        LANES
    }

    /// Runs of [`LANES`] episodes side by side, the rest one at a time ([`trials`]), all
    /// with one controller built once.
    fn episodes(&self, genome: &Genome, episodes: &[(usize, Seed)], out: &mut [f64]) {
        debug_assert_eq!(episodes.len(), out.len());
        let mut controller = MirroredController::new(genome);
        let mut fitness = out.iter_mut();
        let job = |&(instance, seed): &(usize, Seed)| (position(instance), seed);
        trials(&self.world, &mut controller, episodes, job, |o| {
            if let Some(f) = fitness.next() {
                *f = o.fitness;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::WorldParams;
    use crate::network::{Connection, Topology};

    /// A network with only the output bias: both motors at round(20 / (1 + e^-b) - 10).
    fn bias_only(bias: f64) -> Genome {
        Genome::from_connections(Topology::default(), &[(Connection::OutputBias, bias)]).unwrap()
    }

    #[test]
    fn episodes_side_by_side_are_each_the_episode_alone() {
        let task = BoxPushing::new(World::new(&WorldParams::default()).unwrap());
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/fixtures/evolved.json");
        let evolved = crate::controller::ControllerFile::load(std::path::Path::new(path))
            .unwrap()
            .genome;
        let mut rng = Seed::new(5).rng();
        let random = crate::evolve::Chromosome::random(
            Topology::default(),
            &crate::evolve::EaParams::default(),
            0,
            &mut rng,
        )
        .unwrap()
        .genome()
        .clone();
        let mut pushed = 0;
        for g in [&evolved, &random, &bias_only(20.0)] {
            // Runs of LANES side by side, and the rest one at a time.
            for n in [1, 3, LANES, LANES + 1, 9, 2 * LANES + 3] {
                let jobs: Vec<(usize, Seed)> = (0..n)
                    .map(|i| (i * 5 % 9, Seed::new(1000 + i as u64)))
                    .collect();
                let mut out = vec![f64::NAN; n];
                task.episodes(g, &jobs, &mut out);
                for (&(k, seed), &fitness) in jobs.iter().zip(&out) {
                    let alone = task.episode(g, k, seed);
                    assert_eq!(fitness.to_bits(), alone.to_bits(), "position {k}, {n} jobs");
                    pushed += usize::from(fitness > 100.0);
                }
            }
        }
        assert!(pushed > 20, "{pushed}");
    }

    #[test]
    fn a_network_drives_like_the_constant_controller_it_amounts_to() {
        let world = World::new(&WorldParams::default()).unwrap();
        let task = BoxPushing::new(world.clone());
        // A large bias saturates the sigmoid: both motors at +10.
        let g = bias_only(20.0);
        for k in 0..9 {
            let seed = Seed::new(k as u64);
            let want = trial(
                &world,
                &mut crate::khepera::Constant(Motors::new(10, 10)),
                StartPosition::new(k).unwrap(),
                seed,
            )
            .fitness;
            assert_eq!(task.episode(&g, k, seed), want, "position {k}");
        }
        // A zero bias: motors at 0, standing still, half the starting gap lost.
        let still = task.episode(&bias_only(0.0), 4, Seed::new(1));
        assert_eq!(still, -0.5 * world.params().start_gap);
    }
}
