//! The two-wheel controller, [`MirroredController`]: a genome's network compiled once, at the
//! size its topology says, and stepped for both wheels with each copy's recurrent state, for
//! one robot at a time or for [`LANES`] robots side by side (by the AVX2 path where the
//! machine has it, else by the portable one).
//!
//! A robot stepped among the lanes gets the commands it would get alone, bit for bit, and a
//! step allocates nothing.

use super::genome::Genome;
use super::inputs::fill_inputs;
#[cfg(target_arch = "x86_64")]
use super::inputs::fill_inputs_avx2;
use super::lanes::{COPIES, LANES, Lanes, Pair, Weights};
use super::motor::{MOTOR_MAX, MOTOR_STEPS, motor, motors};
use super::topology::{MAX_HIDDEN, MAX_INPUTS, SENSORS};

/// The two copies of a network with `H` hidden nodes and their recurrent states, left
/// and right side by side.
#[derive(Clone, Debug)]
struct Mirrored<const H: usize, const T: usize> {
    weights: Weights<H, T>,
    state: [Pair; H],
    /// The states of [`LANES`] robots' copies, for [`MirroredController::step_lanes`].
    lanes: [Lanes<COPIES>; H],
    /// Scratch for the lanes' inputs, every value written afresh each step (kept here so
    /// that no step clears an array first).
    inputs: [Lanes<COPIES>; MAX_INPUTS],
}

/// One step of [`LANES`] robots' networks ([`Weights::step`]), and their motor commands;
/// `inputs` is scratch.
#[inline(always)]
fn lane_step<const H: usize, const T: usize>(
    weights: &Weights<H, T>,
    sensors: &[[u16; SENSORS]; LANES],
    state: &mut [Lanes<COPIES>; H],
    inputs: &mut [Lanes<COPIES>; MAX_INPUTS],
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [(i32, i32); LANES] {
    fill_inputs(sensors, inputs);
    lane_motors(&weights.step(inputs, state), steps)
}

/// [`lane_step`]'s results with AVX2, whose 16 registers of four lanes hold the sums that
/// SSE2's of two spill: its inputs filled by [`fill_inputs_avx2`] and its hidden nodes'
/// input sums taken by [`Weights::step_avx2`], the rest of the step compiled for AVX2 from
/// the portable code. The same IEEE operations in the same order (no fused multiply-add),
/// so the same bits.
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lane_step_avx2<const H: usize, const T: usize>(
    weights: &Weights<H, T>,
    sensors: &[[u16; SENSORS]; LANES],
    state: &mut [Lanes<COPIES>; H],
    inputs: &mut [Lanes<COPIES>; MAX_INPUTS],
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [(i32, i32); LANES] {
    // SAFETY: the machine has AVX2.
    let activations = unsafe {
        fill_inputs_avx2(sensors, inputs);
        weights.step_avx2(inputs, state)
    };
    lane_motors(&activations, steps)
}

/// The motor commands of every lane ([`motors`]), robot by robot `(left, right)`.
#[inline(always)]
fn lane_motors(
    activations: &Lanes<COPIES>,
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [(i32, i32); LANES] {
    let commands = motors(activations, steps);
    let mut pairs = [(0, 0); LANES];
    for (robot, pair) in pairs.iter_mut().enumerate() {
        *pair = (commands[robot], commands[LANES + robot]);
    }
    pairs
}

/// What [`MirroredController`] needs of a [`Mirrored`] network of any size.
trait Copies: std::fmt::Debug + Send + Sync {
    fn reset(&mut self);
    fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64);
    fn lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES];
    #[cfg(test)]
    fn state(&self) -> (Vec<f64>, Vec<f64>);
    /// [`Copies::lane_motors`] by the portable step, whatever the machine: its path where
    /// the machine lacks AVX2.
    fn portable_lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES];
    fn boxed_clone(&self) -> Box<dyn Copies>;
}

impl<const H: usize, const T: usize> Copies for Mirrored<H, T> {
    fn reset(&mut self) {
        self.state = [[0.0; 2]; H];
        self.lanes = [[0.0; COPIES]; H];
    }

    fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64) {
        let mut inputs = [[0.0; 2]; MAX_INPUTS];
        fill_inputs(std::slice::from_ref(sensors), &mut inputs);
        let [left, right] = self.weights.step(&inputs, &mut self.state);
        (left, right)
    }

    fn lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the machine has AVX2.
            return unsafe {
                lane_step_avx2(
                    &self.weights,
                    sensors,
                    &mut self.lanes,
                    &mut self.inputs,
                    &MOTOR_STEPS,
                )
            };
        }
        self.portable_lane_motors(sensors)
    }

    fn portable_lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        let steps = &*MOTOR_STEPS;
        lane_step(
            &self.weights,
            sensors,
            &mut self.lanes,
            &mut self.inputs,
            steps,
        )
    }

    #[cfg(test)]
    fn state(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.state.iter().map(|s| s[0]).collect(),
            self.state.iter().map(|s| s[1]).collect(),
        )
    }

    fn boxed_clone(&self) -> Box<dyn Copies> {
        Box::new(self.clone())
    }
}

/// A [`Mirrored`] network for `genome`, of the size its topology says.
fn mirrored(genome: &Genome) -> Box<dyn Copies> {
    fn build<const H: usize, const T: usize>(genome: &Genome) -> Box<dyn Copies> {
        Box::new(Mirrored::<H, T> {
            weights: Weights::new(genome),
            state: [[0.0; 2]; H],
            lanes: [[0.0; COPIES]; H],
            inputs: [[0.0; COPIES]; MAX_INPUTS],
        })
    }
    macro_rules! by_size {
        ($($h:literal)+) => {
            match (genome.topology().hidden, genome.topology().split_hidden) {
                $(($h, false) => build::<$h, $h>(genome),)+
                $(($h, true) => build::<$h, { 2 * $h }>(genome),)+
                (h, _) => unreachable!("hidden = {h}: Topology::validate keeps it in 1..={MAX_HIDDEN}"),
            }
        };
    }
    by_size!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32)
}

/// The two-wheel controller \[paper\]: one genome; the left motor is the network fed the
/// sensors as they are, the right motor the same network fed the mirrored sensors (with split
/// hidden nodes, each side's nodes and output also take the other side's nodes). Each copy
/// keeps its own recurrent state, zero at construction and after [`MirroredController::reset`].
#[derive(Debug)]
pub struct MirroredController {
    copies: Box<dyn Copies>,
}

impl Clone for MirroredController {
    fn clone(&self) -> Self {
        MirroredController {
            copies: self.copies.boxed_clone(),
        }
    }
}

impl MirroredController {
    pub fn new(genome: &Genome) -> Self {
        MirroredController {
            copies: mirrored(genome),
        }
    }

    /// Zeroes the recurrent state of both copies, as at the start of a trial, and of every
    /// robot of [`MirroredController::step_lanes`].
    pub fn reset(&mut self) {
        self.copies.reset();
    }

    /// One step: sensor readings (0..=1023) to motor commands `(left, right)`, each in
    /// -10..=10.
    pub fn step(&mut self, sensors: &[u16; SENSORS]) -> (i32, i32) {
        let (left, right) = self.activations(sensors);
        (motor(left), motor(right))
    }

    /// One step of [`LANES`] robots side by side, each with its own recurrent state (apart
    /// from [`MirroredController::step`]'s): robot `i`'s motor commands are what a controller
    /// of its own, reset when these were and stepped by `step` with robot `i`'s readings
    /// alone, would give, bit for bit.
    pub fn step_lanes(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        self.copies.lane_motors(sensors)
    }

    /// The output activations before the sigmoid, `(left, right)`.
    pub(super) fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64) {
        self.copies.activations(sensors)
    }

    /// The recurrent states of the left and right copies.
    #[cfg(test)]
    fn state(&self) -> (Vec<f64>, Vec<f64>) {
        self.copies.state()
    }

    /// [`MirroredController::step_lanes`] by the portable step, whatever the machine.
    #[cfg(test)]
    fn step_lanes_portably(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        self.copies.portable_lane_motors(sensors)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::network::genome::Gene;
    use crate::network::genome::tests::{genome, genome_with};
    use crate::network::inputs::{MIRROR, scale};
    use crate::network::lanes::{HIDDEN_LIMIT, sanitise};
    use crate::network::topology::tests::{all_topologies, paper};
    use crate::network::topology::{Connection, EDGE_PAIRS, Topology};
    use proptest::prelude::*;

    #[test]
    fn the_output_is_the_rounded_sigmoid() {
        for (a, m) in [
            (0.0, 0),
            (0.2, 1),
            (-0.2, -1),
            (0.05, 0),
            (3.0, 9),
            (5.0, 10),
            (-5.0, -10),
        ] {
            let g = genome_with(paper(), &[(Connection::OutputBias, a)]);
            let mut c = MirroredController::new(&g);
            assert_eq!(c.step(&[0; 8]), (m, m), "bias {a}");
        }
        assert_eq!(motor(f64::INFINITY), 10);
        assert_eq!(motor(f64::NEG_INFINITY), -10);
        assert_eq!(motor(f64::NAN), 0);
    }

    #[test]
    fn hidden_nodes_are_linear_and_recurrence_uses_the_previous_step() {
        // h0 = 0.5 + 2 * s2 + 0.5 * h0(t-1); h1 = edge s0-s1 + h0(t-1); a = h0 - h1.
        let edge01 = SENSORS;
        let g = genome_with(
            paper(),
            &[
                (Connection::HiddenBias(0), 0.5),
                (
                    Connection::InputToHidden {
                        input: 2,
                        hidden: 0,
                    },
                    2.0,
                ),
                (Connection::Recurrent { from: 0, to: 0 }, 0.5),
                (
                    Connection::InputToHidden {
                        input: edge01,
                        hidden: 1,
                    },
                    1.0,
                ),
                (Connection::Recurrent { from: 0, to: 1 }, 1.0),
                (Connection::HiddenToOutput(0), 1.0),
                (Connection::HiddenToOutput(1), -1.0),
            ],
        );
        let mut c = MirroredController::new(&g);
        let sensors = [1023, 0, 1023, 0, 0, 0, 0, 0];
        let mut h0 = 0.0;
        for _ in 0..5 {
            let h1 = 1.0 + h0;
            h0 = 0.5 + 2.0 + 0.5 * h0;
            let (left, _) = c.activations(&sensors);
            assert_eq!(left, h0 - h1);
        }
        // The right copy sees the mirror image: s2 becomes s3 = 0, s0 - s1 becomes s5 - s4.
        let mut c = MirroredController::new(&g);
        let (_, right) = c.activations(&sensors);
        assert_eq!(right, 0.5);
    }

    #[test]
    fn an_exploding_recurrent_node_saturates_and_never_reaches_a_motor_as_non_finite() {
        let g = genome_with(
            paper(),
            &[
                (Connection::HiddenBias(0), 1.0),
                (Connection::Recurrent { from: 0, to: 0 }, 10.0),
                (Connection::HiddenToOutput(0), -1e-12),
            ],
        );
        let mut c = MirroredController::new(&g);
        for _ in 0..100 {
            let (l, r) = c.step(&[0; 8]);
            assert!((-10..=10).contains(&l) && (-10..=10).contains(&r));
        }
        assert_eq!(c.state().0[0], HIDDEN_LIMIT);
        assert_eq!(c.activations(&[0; 8]).0, -1.0);
        assert_eq!(c.step(&[0; 8]), (-5, -5));
    }

    #[test]
    fn a_nan_hidden_value_becomes_zero_and_a_nan_activation_stops_the_motor() {
        // Node 1 saturates at -HIDDEN_LIMIT; at the next step node 0's inputs overflow to
        // +inf and its recurrent link from node 1 to -inf: their sum is NaN.
        let t = paper();
        let g = genome_with(
            t,
            &[
                (Connection::HiddenBias(0), f64::MAX),
                (
                    Connection::InputToHidden {
                        input: 0,
                        hidden: 0,
                    },
                    f64::MAX,
                ),
                (Connection::HiddenBias(1), -1e13),
                (Connection::Recurrent { from: 1, to: 0 }, 1e300),
                (Connection::HiddenToOutput(0), 1.0),
                (Connection::OutputBias, 0.5),
            ],
        );
        let mut c = MirroredController::new(&g);
        let sensors = [1023, 0, 0, 0, 0, 0, 0, 0];
        let (a, _) = c.activations(&sensors);
        assert_eq!(
            (c.state().0[0], c.state().0[1], a),
            (HIDDEN_LIMIT, -HIDDEN_LIMIT, 1e12 + 0.5)
        );
        let (a, _) = c.activations(&sensors);
        assert_eq!((c.state().0[0], a), (0.0, 0.5));
        // Two hidden nodes at the limit, weighted to overflow in opposite directions.
        let g = genome_with(
            t,
            &[
                (Connection::HiddenBias(0), 1e13),
                (Connection::HiddenBias(1), 1e13),
                (Connection::HiddenToOutput(0), 1e300),
                (Connection::HiddenToOutput(1), -1e300),
            ],
        );
        let mut c = MirroredController::new(&g);
        assert!(c.activations(&[0; 8]).0.is_nan());
        assert_eq!(c.step(&[0; 8]), (0, 0));
        assert!(c.state().0.iter().all(|h| h.is_finite()));
    }

    #[test]
    fn reset_zeroes_both_copies() {
        let g = genome_with(
            paper(),
            &[
                (
                    Connection::InputToHidden {
                        input: 0,
                        hidden: 0,
                    },
                    1.0,
                ),
                (Connection::Recurrent { from: 0, to: 0 }, 0.9),
                (Connection::HiddenToOutput(0), 2.0),
            ],
        );
        let sensors = [900, 0, 0, 0, 0, 300, 0, 0];
        let mut fresh = MirroredController::new(&g);
        let first = fresh.activations(&sensors);
        let mut used = MirroredController::new(&g);
        for _ in 0..10 {
            used.activations(&sensors);
        }
        assert_ne!(used.activations(&sensors), first);
        used.reset();
        assert_eq!(used.activations(&sensors), first);
    }

    pub(in crate::network) fn sensors() -> impl Strategy<Value = Vec<[u16; SENSORS]>> {
        let reading = prop_oneof![4 => 0u16..=1023, 1 => Just(0u16), 1 => Just(1023u16)];
        prop::collection::vec(prop::array::uniform8(reading), 1..40)
    }

    /// The network one copy at a time, written out from the genome's connections: the
    /// reference the two-lane step must reproduce. Sums over hidden nodes sort their terms by
    /// `total_cmp` and add them pairwise from both ends; sums over inputs go in input order.
    struct Reference {
        genome: Genome,
        left: Vec<f64>,
        right: Vec<f64>,
    }

    impl Reference {
        fn new(genome: &Genome) -> Self {
            let h = genome.topology().hidden;
            Reference {
                genome: genome.clone(),
                left: vec![0.0; h],
                right: vec![0.0; h],
            }
        }

        fn sum(mut terms: Vec<f64>) -> f64 {
            terms.sort_by(f64::total_cmp);
            let n = terms.len();
            let mut sum = 0.0;
            for i in 0..n / 2 {
                sum += terms[i] + terms[n - 1 - i];
            }
            if n % 2 == 1 {
                sum += terms[n / 2];
            }
            sum
        }

        /// One side's next hidden values, from its inputs and both sides' previous values
        /// (the other side's only with split hidden nodes).
        fn side(genome: &Genome, inputs: &[f64], own: &[f64], other: &[f64]) -> Vec<f64> {
            let t = *genome.topology();
            let w = |c| genome.effective(c);
            (0..t.hidden)
                .map(|k| {
                    let mut v = w(Connection::HiddenBias(k));
                    for (input, &x) in inputs.iter().enumerate().take(t.inputs()) {
                        v += w(Connection::InputToHidden { input, hidden: k }) * x;
                    }
                    if t.recurrent {
                        let mut terms: Vec<f64> = (0..t.hidden)
                            .map(|from| w(Connection::Recurrent { from, to: k }) * own[from])
                            .collect();
                        if t.split_hidden {
                            terms.extend((0..t.hidden).map(|from| {
                                w(Connection::CrossRecurrent { from, to: k }) * other[from]
                            }));
                        }
                        v += Self::sum(terms);
                    }
                    sanitise(v)
                })
                .collect()
        }

        /// One side's output activation from both sides' new hidden values.
        fn output(genome: &Genome, own: &[f64], other: &[f64]) -> f64 {
            let t = *genome.topology();
            let w = |c| genome.effective(c);
            let mut terms: Vec<f64> = (0..t.hidden)
                .map(|k| w(Connection::HiddenToOutput(k)) * own[k])
                .collect();
            if t.split_hidden {
                terms.extend((0..t.hidden).map(|k| w(Connection::CrossToOutput(k)) * other[k]));
            }
            w(Connection::OutputBias) + Self::sum(terms)
        }

        fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64) {
            let scaled = scale(sensors);
            let inputs = |view: [usize; SENSORS]| -> Vec<f64> {
                let seen: Vec<f64> = view.iter().map(|&k| scaled[k]).collect();
                let edges = EDGE_PAIRS.iter().map(|&(a, b)| seen[a] - seen[b]);
                seen.iter().copied().chain(edges).collect()
            };
            let (l, r) = (inputs(std::array::from_fn(|k| k)), inputs(MIRROR));
            let g = &self.genome;
            let left = Self::side(g, &l, &self.left, &self.right);
            let right = Self::side(g, &r, &self.right, &self.left);
            (self.left, self.right) = (left, right);
            (
                Self::output(g, &self.left, &self.right),
                Self::output(g, &self.right, &self.left),
            )
        }
    }

    #[test]
    fn the_lanes_motor_commands_are_the_motors() {
        let steps = &*MOTOR_STEPS;
        let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 1e300];
        for &t in steps.iter() {
            values.extend([
                t,
                f64::from_bits(t.to_bits() - 1),
                f64::from_bits(t.to_bits() + 1),
            ]);
        }
        for chunk in values.chunks(COPIES) {
            let mut a = [0.25; COPIES];
            a[..chunk.len()].copy_from_slice(chunk);
            let got = lane_motors(&a, steps);
            for (robot, &(left, right)) in got.iter().enumerate() {
                assert_eq!((left, right), (motor(a[robot]), motor(a[LANES + robot])));
            }
        }
    }

    #[test]
    fn robots_stepped_side_by_side_move_as_each_alone() {
        use rand::RngExt;
        let mut rng = crate::seed::Seed::new(77).rng();
        let mut turned = 0;
        for topology in all_topologies() {
            for _ in 0..4 {
                let genes = (0..topology.gene_count())
                    .map(|_| Gene {
                        present: rng.random_range(0..10) < 7,
                        weight: rng.random_range(-3.0..3.0),
                    })
                    .collect();
                let g = Genome::new(topology, genes).unwrap();
                let mut side = MirroredController::new(&g);
                let mut portable = MirroredController::new(&g);
                let mut alone: Vec<_> = (0..LANES).map(|_| MirroredController::new(&g)).collect();
                let mut single = MirroredController::new(&g);
                for step in 0..60 {
                    if step == 40 {
                        side.reset();
                        portable.reset();
                        alone.iter_mut().for_each(MirroredController::reset);
                        single.reset();
                    }
                    let sensors: [[u16; SENSORS]; LANES] = std::array::from_fn(|_| {
                        std::array::from_fn(|_| {
                            if rng.random_range(0..3) == 0 {
                                0
                            } else {
                                rng.random_range(0..1100)
                            }
                        })
                    });
                    let want: [(i32, i32); LANES] =
                        std::array::from_fn(|i| alone[i].step(&sensors[i]));
                    assert_eq!(side.step_lanes(&sensors), want, "{topology:?}, step {step}");
                    // The portable lanes' step too, which an AVX2 machine does not take.
                    assert_eq!(
                        portable.step_lanes_portably(&sensors),
                        want,
                        "{topology:?}, step {step}"
                    );
                    // Its own single robot is apart from the lanes.
                    assert_eq!(side.step(&sensors[1]), single.step(&sensors[1]));
                    turned += want.iter().filter(|(l, r)| l != r).count();
                }
            }
        }
        // The robots do not all drive alike: the lanes are checked on varied commands.
        assert!(turned > 1000, "{turned}");
    }

    #[test]
    fn split_hidden_nodes_see_the_other_sides_copies() {
        let t = Topology {
            hidden: 2,
            split_hidden: true,
            ..paper()
        };
        // Node 0 reads sensor 0; the right side's node 0 reads its mirror image, sensor 5.
        // Each output takes only the other side's node 0.
        let g = genome_with(
            t,
            &[
                (
                    Connection::InputToHidden {
                        input: 0,
                        hidden: 0,
                    },
                    1.0,
                ),
                (Connection::CrossToOutput(0), 2.0),
                (Connection::CrossRecurrent { from: 0, to: 1 }, 3.0),
                (Connection::HiddenToOutput(1), 5.0),
            ],
        );
        let mut c = MirroredController::new(&g);
        let mut sensors = [0; SENSORS];
        sensors[5] = 1023;
        // Step 1: right node 0 = 1 (sensor 5); the left output takes it, twice.
        assert_eq!(c.activations(&sensors), (2.0, 0.0));
        // Step 2: left node 1 = 3 x right node 0 of step 1; the left output adds 5 x that.
        assert_eq!(c.activations(&[0; SENSORS]), (15.0, 0.0));
        assert_eq!(c.state(), (vec![0.0, 3.0], vec![0.0, 0.0]));
        // Without the split the same connections are refused.
        assert!(paper().gene(Connection::CrossToOutput(0)).is_none());
        assert!(
            paper()
                .gene(Connection::CrossRecurrent { from: 0, to: 0 })
                .is_none()
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn the_two_lane_step_is_the_reference_network(g in genome(), sequence in sensors()) {
            // Bit for bit, NaN aside: no sum of either ever comes out as -0.0, since each
            // starts from a bias that is never -0.0, or from +0.0.
            let bits = |a: f64, b: f64| a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan();
            let (mut fast, mut reference) = (MirroredController::new(&g), Reference::new(&g));
            for (t, s) in sequence.iter().enumerate() {
                let (l, r) = fast.activations(s);
                let (rl, rr) = reference.activations(s);
                prop_assert!(
                    bits(l, rl) && bits(r, rr),
                    "step {}: ({}, {}) != ({}, {})", t, l, r, rl, rr
                );
                let (left, right) = fast.state();
                prop_assert!(left.iter().zip(&reference.left).all(|(&a, &b)| bits(a, b)));
                prop_assert!(right.iter().zip(&reference.right).all(|(&a, &b)| bits(a, b)));
            }
        }

        #[test]
        fn mirrored_sensors_swap_the_motors(g in genome(), sequence in sensors()) {
            let mut straight = MirroredController::new(&g);
            let mut mirrored = MirroredController::new(&g);
            for s in &sequence {
                let m: [u16; SENSORS] = std::array::from_fn(|i| s[MIRROR[i]]);
                let (l, r) = straight.step(s);
                prop_assert_eq!(mirrored.step(&m), (r, l));
            }
        }

        #[test]
        fn motors_stay_in_range(g in genome(), sequence in sensors()) {
            let mut c = MirroredController::new(&g);
            for s in &sequence {
                let (l, r) = c.step(s);
                prop_assert!((-MOTOR_MAX..=MOTOR_MAX).contains(&l));
                prop_assert!((-MOTOR_MAX..=MOTOR_MAX).contains(&r));
                prop_assert!(c.state().0.iter().chain(&c.state().1).all(|h| h.is_finite()));
            }
        }
    }
}
