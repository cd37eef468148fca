//! A cheap task with easy and hard instances, for tests and benchmarks: no simulator, just the
//! mirrored controller fed fixed sensor scenes with noise, scored against target motor
//! commands on the box-pushing task's scale (0 to 400).
//!
//! - Instances 0 and 1 (easy): nothing close, or something far ahead; the target is full
//!   speed ahead, (10, 10), which any network with a positive output bias achieves.
//! - Instances 2 and 3 (hard): an obstacle close on the left (2) or on the right (3) for the
//!   first three quarters of the episode, to be turned away from at full speed ((10, -10),
//!   or (-10, 10)), then open space, full speed ahead. The network must read its sensors:
//!   going straight ahead scores 250 here, and 325 overall, the paper's target, not above.
//!
//! Instances 2 and 3 are mirror images, so mirror symmetry solves both at once, as it pairs
//! the box-pushing positions k and 8 - k.

use super::Task;
use crate::network::{Genome, MOTOR_MAX, MirroredController, SENSOR_MAX, SENSORS};
use crate::seed::Seed;
use rand::RngExt;

/// Controller steps per episode.
pub const FRAMES: usize = 20;

/// The best possible fitness of an episode, as on the box-pushing task (about 400).
pub const MAX_FITNESS: f64 = 400.0;

/// The synthetic task.
#[derive(Clone, Copy, Debug, Default)]
pub struct Synthetic;

impl Synthetic {
    /// The sensor scene and the target `(left, right)` commands of a frame.
    fn frame(instance: usize, frame: usize) -> ([u16; SENSORS], (i32, i32)) {
        let ahead = (MOTOR_MAX, MOTOR_MAX);
        let obstacle = frame < 3 * FRAMES / 4;
        match instance {
            1 => ([0, 0, 150, 150, 0, 0, 0, 0], ahead),
            2 if obstacle => ([900, 700, 100, 0, 0, 0, 0, 0], (MOTOR_MAX, -MOTOR_MAX)),
            3 if obstacle => ([0, 0, 0, 100, 700, 900, 0, 0], (-MOTOR_MAX, MOTOR_MAX)),
            _ => ([0; SENSORS], ahead),
        }
    }
}

impl Task for Synthetic {
    fn instances(&self) -> usize {
        4
    }

    fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64 {
        let mut rng = seed.rng();
        let mut controller = MirroredController::new(genome);
        let mut error = 0;
        for frame in 0..FRAMES {
            let (scene, (left, right)) = Synthetic::frame(instance, frame);
            // Noise in the manner of the Khepera's sensors: +-10%, and a little background.
            let sensors = scene.map(|r| {
                let noisy = f64::from(r) * rng.random_range(0.9..1.1) + rng.random_range(0.0..7.0);
                noisy.min(f64::from(SENSOR_MAX)) as u16
            });
            let (l, r) = controller.step(&sensors);
            error += (l - left).abs() + (r - right).abs();
        }
        let worst = f64::from(4 * MOTOR_MAX) * FRAMES as f64;
        MAX_FITNESS * (1.0 - f64::from(error) / worst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{Connection, Topology};

    fn genome(set: &[(Connection, f64)]) -> Genome {
        Genome::from_connections(Topology::default(), set).unwrap()
    }

    #[test]
    fn forward_solves_the_easy_instances_only_and_a_reactive_network_solves_all() {
        let task = Synthetic;
        let seed = Seed::new(3);
        let forward = genome(&[(Connection::OutputBias, 10.0)]);
        let fitness = |g: &Genome, k| task.episode(g, k, seed.child(k as u64));
        assert_eq!(fitness(&forward, 0), MAX_FITNESS);
        assert_eq!(fitness(&forward, 1), MAX_FITNESS);
        assert_eq!(fitness(&forward, 2), 250.0);
        assert_eq!(fitness(&forward, 3), 250.0);
        // Full speed unless something is close on the right: then reverse this wheel.
        let reactive = genome(&[
            (Connection::OutputBias, 5.0),
            (
                Connection::InputToHidden {
                    input: 4,
                    hidden: 0,
                },
                -1.0,
            ),
            (
                Connection::InputToHidden {
                    input: 5,
                    hidden: 0,
                },
                -1.0,
            ),
            (Connection::HiddenToOutput(0), 20.0),
        ]);
        for k in 0..4 {
            assert_eq!(fitness(&reactive, k), MAX_FITNESS, "instance {k}");
        }
    }

    #[test]
    fn episodes_are_noisy_but_seeded() {
        let g = genome(&[
            (
                Connection::InputToHidden {
                    input: 0,
                    hidden: 0,
                },
                3.0,
            ),
            (Connection::HiddenToOutput(0), 1.0),
            (Connection::OutputBias, -1.0),
        ]);
        let values: Vec<f64> = (0..20)
            .map(|s| Synthetic.episode(&g, 2, Seed::new(s)))
            .collect();
        assert!(values.iter().any(|&v| v != values[0]), "{values:?}");
        assert_eq!(values[4], Synthetic.episode(&g, 2, Seed::new(4)));
    }
}
