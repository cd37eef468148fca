//! Glue: box pushing as an [`evolve::Task`](crate::evolve::Task). The only module that sees
//! both the simulator and the networks and the EA.

use crate::evolve::Task;
use crate::khepera::{Controller, Motors, SENSORS, StartPosition, World, trial};
use crate::network::{Genome, MirroredController};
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

impl Task for BoxPushing {
    fn instances(&self) -> usize {
        StartPosition::COUNT
    }

    fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64 {
        let position =
            StartPosition::new(instance).expect("the EA asks only for instances below instances()");
        let mut controller = MirroredController::new(genome);
        trial(&self.world, &mut controller, position, seed).fitness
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
