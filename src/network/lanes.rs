//! The network's step in lanes: a genome compiled into [`Weights`] (fixed arrays, one size per
//! number of hidden nodes), and a step of `L` copies of it side by side, the left and right
//! copies of one controller ([`Pair`]) or of [`LANES`] robots' controllers ([`Lanes`]); the
//! sums over hidden nodes by `symmetric_sum` and the hidden values made safe by `sanitise`
//! (the [network's docs](super) give both rules).
//!
//! Each lane computes what one copy alone would, operation for operation. On x86-64 with AVX2,
//! `Weights::step_avx2` takes the same IEEE operations in the same order as the portable step
//! (no fused multiply-add), so the same bits.

use super::genome::Genome;
use super::topology::{Connection, MAX_INPUTS};

/// Bound on a hidden value's magnitude (see the network's docs). Far beyond anything a controller
/// with weights of order 1 produces from inputs in [-1, 1], yet small enough that products
/// with any plausible evolved weight cannot overflow. \[default\]
pub const HIDDEN_LIMIT: f64 = 1e12;

/// A value of the left copy and of the right copy, side by side: the two copies run in
/// lockstep on the same weights, so each operation is one of two lanes.
pub(super) type Pair = [f64; 2];

/// One node's values in `N` copies of the network side by side: the left and right copies of
/// one controller ([`Pair`]), or of several robots' controllers, the left copies first and
/// then the right ones in the same order (`[left 0, left 1, ..., right 0, right 1, ...]`,
/// see [`MirroredController::step_lanes`]). So the right copies' inputs are the left copies'
/// inputs of the mirrored sensor, taken whole, and a copy's other side is `N / 2` lanes on.
///
/// [`MirroredController::step_lanes`]: super::MirroredController::step_lanes
pub(super) type Lanes<const N: usize> = [f64; N];

/// Robots whose controllers [`MirroredController::step_lanes`] steps side by side: so that
/// the additions of one robot's network, each waiting for the one before, run beside the
/// others'. \[default\]
///
/// [`MirroredController::step_lanes`]: super::MirroredController::step_lanes
pub const LANES: usize = 4;

/// Copies of the network in [`MirroredController::step_lanes`]: two a robot.
///
/// [`MirroredController::step_lanes`]: super::MirroredController::step_lanes
pub(super) const COPIES: usize = 2 * LANES;

/// `a` and `b` in increasing order. Only the sign of a zero can depend on which was which
/// (`-0.0` and `0.0` compare equal), and a term's zero sign can only change the sign of a
/// zero sum (see the network's docs). A NaN term (a non-finite weight, which `genes_mut` allows,
/// times a zero hidden value) may land anywhere, but it makes the sum NaN in every order, and
/// a NaN sum becomes 0 as a hidden value and stops the motor as an output.
#[inline(always)]
fn ordered(a: f64, b: f64) -> (f64, f64) {
    if b < a { (b, a) } else { (a, b) }
}

/// For each lane, the sum of `terms` as a function of their multiset alone, with
/// `sum(-t) = -sum(t)` exactly (up to the sign of a zero result; see the network's docs): the
/// terms sorted by value, then added pairwise from both ends. Sorts `terms` in place.
#[inline(always)]
fn symmetric_sum<const N: usize, const L: usize>(terms: &mut [Lanes<L>; N]) -> Lanes<L> {
    if N == 4 {
        // The paper's 4 hidden nodes: the sorting network without its last exchange, free of
        // data-dependent branches (a minimum and a maximum per exchange, both lanes at once).
        // It puts the least term first and the greatest last; the middle two may stay out of
        // order, but they are added to each other, which does not depend on their order.
        for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3)] {
            let [first, second] = [terms[i], terms[j]];
            for lane in 0..L {
                (terms[i][lane], terms[j][lane]) = ordered(first[lane], second[lane]);
            }
        }
    } else {
        // Insertion sort, a lane at a time: a network has few hidden nodes.
        for lane in 0..L {
            let mut column: [f64; N] = std::array::from_fn(|i| terms[i][lane]);
            for i in 1..N {
                let mut j = i;
                while j > 0 && column[j] < column[j - 1] {
                    column.swap(j - 1, j);
                    j -= 1;
                }
            }
            for (term, value) in terms.iter_mut().zip(column) {
                term[lane] = value;
            }
        }
    }
    let mut sum = [0.0; L];
    for lane in 0..L {
        for i in 0..N / 2 {
            sum[lane] += terms[i][lane] + terms[N - 1 - i][lane];
        }
        if N % 2 == 1 {
            sum[lane] += terms[N / 2][lane];
        }
    }
    sum
}

/// A hidden value made safe to use and store (see the network's docs): clamped as
/// `f64::clamp` clamps, and 0 for NaN. Written as selects, without `clamp`'s branch on NaN,
/// so that the lanes' step takes all its lanes at once (compare, select), where it took
/// them one by one.
#[inline(always)]
pub(super) fn sanitise(value: f64) -> f64 {
    let low = if value < -HIDDEN_LIMIT {
        -HIDDEN_LIMIT
    } else {
        value
    };
    let clamped = if low > HIDDEN_LIMIT {
        HIDDEN_LIMIT
    } else {
        low
    };
    if value.is_nan() { 0.0 } else { clamped }
}

/// The effective weights (absent genes as 0) of a network with `H` hidden nodes, in fixed
/// arrays so that a step runs in registers, without bounds checks or allocation. `T` is the
/// number of hidden nodes feeding each hidden-indexed sum: `H` for two separate copies, `2H`
/// for split hidden nodes (this side's, then the other side's).
#[derive(Clone, Debug)]
pub(super) struct Weights<const H: usize, const T: usize> {
    inputs: usize,
    recurrent: bool,
    bias: [f64; H],
    /// `input[i][k]`: input `i` into hidden node `k`. Input-major, so that a step accumulates
    /// all hidden nodes side by side: independent chains of additions, each in input order.
    input: [[f64; H]; MAX_INPUTS],
    /// `recurrent_weights[to][from]`: from this side's node `from` for `from < H`, from the
    /// other side's node `from - H` beyond.
    recurrent_weights: [[f64; T]; H],
    output_bias: f64,
    /// From this side's nodes, then the other side's.
    output: [f64; T],
}

impl<const H: usize, const T: usize> Weights<H, T> {
    pub(super) fn new(genome: &Genome) -> Self {
        debug_assert_eq!(T, genome.topology().feeding());
        let t = *genome.topology();
        let get = |c| genome.effective(c);
        let n = t.inputs();
        Weights {
            inputs: n,
            recurrent: t.recurrent,
            bias: std::array::from_fn(|k| get(Connection::HiddenBias(k))),
            input: std::array::from_fn(|input| {
                std::array::from_fn(|hidden| {
                    if input < n {
                        get(Connection::InputToHidden { input, hidden })
                    } else {
                        0.0
                    }
                })
            }),
            recurrent_weights: std::array::from_fn(|to| {
                std::array::from_fn(|from| {
                    if from < H {
                        get(Connection::Recurrent { from, to })
                    } else {
                        get(Connection::CrossRecurrent { from: from - H, to })
                    }
                })
            }),
            output_bias: get(Connection::OutputBias),
            output: std::array::from_fn(|k| {
                if k < H {
                    get(Connection::HiddenToOutput(k))
                } else {
                    get(Connection::CrossToOutput(k - H))
                }
            }),
        }
    }

    /// Node `j` of the `T` feeding a sum, in every lane: this side's node for `j < H`, else
    /// the other side's node `j - H` (the left and right halves of the lanes swapped).
    #[inline(always)]
    fn feeder<const L: usize>(state: &[Lanes<L>; H], j: usize) -> Lanes<L> {
        if j < H {
            state[j]
        } else {
            let other = state[j - H];
            std::array::from_fn(|lane| other[(lane + L / 2) % L])
        }
    }

    /// One step of `L` copies (laid out as [`Lanes`] says): updates their
    /// hidden `state` (the previous step's values) from their `inputs` and returns their
    /// output activations. Each lane computes what one copy alone would, operation for
    /// operation.
    #[inline(always)]
    pub(super) fn step<const L: usize>(
        &self,
        inputs: &[Lanes<L>; MAX_INPUTS],
        state: &mut [Lanes<L>; H],
    ) -> Lanes<L> {
        let mut next: [Lanes<L>; H] = self.bias.map(|b| [b; L]);
        for (row, x) in self.input[..self.inputs].iter().zip(inputs) {
            for k in 0..H {
                for lane in 0..L {
                    next[k][lane] += row[k] * x[lane];
                }
            }
        }
        self.step_from(next, state)
    }

    /// [`Weights::step`] of [`COPIES`] lanes with AVX2: the hidden nodes' input sums in
    /// whole vectors of four lanes, each node's bias and then each input's product added in
    /// input order, as [`Weights::step`] adds them; then the rest of its step. The compiler
    /// had taken the portable loop's sums across nodes and lanes at once, with shuffles
    /// between.
    ///
    /// # Safety
    /// The machine must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn step_avx2(
        &self,
        inputs: &[Lanes<COPIES>; MAX_INPUTS],
        state: &mut [Lanes<COPIES>; H],
    ) -> Lanes<COPIES> {
        use std::arch::x86_64::*;
        const _: () = assert!(COPIES == 8);
        let mut sums = self.bias.map(|b| [_mm256_set1_pd(b); 2]);
        for (row, x) in self.input[..self.inputs].iter().zip(inputs) {
            // SAFETY: a lane array holds 8 doubles: 4 from its start and 4 from its middle.
            let x = unsafe {
                [
                    _mm256_loadu_pd(x.as_ptr()),
                    _mm256_loadu_pd(x.as_ptr().add(4)),
                ]
            };
            for (sum, &w) in sums.iter_mut().zip(row) {
                let w = _mm256_set1_pd(w);
                for (half, x) in sum.iter_mut().zip(x) {
                    *half = _mm256_add_pd(*half, _mm256_mul_pd(w, x));
                }
            }
        }
        let mut next = [[0.0; COPIES]; H];
        for (value, [left, right]) in next.iter_mut().zip(sums) {
            store_halves(value, left, right);
        }
        self.step_from(next, state)
    }

    /// The rest of [`Weights::step`] from the hidden nodes' input sums `next` (bias and
    /// inputs): their recurrent inputs, the state kept, and the output.
    #[inline(always)]
    fn step_from<const L: usize>(
        &self,
        mut next: [Lanes<L>; H],
        state: &mut [Lanes<L>; H],
    ) -> Lanes<L> {
        if self.recurrent {
            for (value, weights) in next.iter_mut().zip(&self.recurrent_weights) {
                let mut terms: [Lanes<L>; T] =
                    std::array::from_fn(|j| Self::feeder(state, j).map(|h| weights[j] * h));
                let sum = symmetric_sum(&mut terms);
                for lane in 0..L {
                    value[lane] += sum[lane];
                }
            }
        }
        // Loops, not `array::map`, whose closures the compiler may leave out of line.
        for (kept, value) in state.iter_mut().zip(&next) {
            for (kept, &value) in kept.iter_mut().zip(value) {
                *kept = sanitise(value);
            }
        }
        let mut terms: [Lanes<L>; T] =
            std::array::from_fn(|j| Self::feeder(state, j).map(|h| self.output[j] * h));
        symmetric_sum(&mut terms).map(|sum| self.output_bias + sum)
    }
}

/// `left` into the first 4 lanes of `to` and `right` into the other 4: the left and the
/// right copies (see [`Lanes`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn store_halves(
    to: &mut Lanes<COPIES>,
    left: std::arch::x86_64::__m256d,
    right: std::arch::x86_64::__m256d,
) {
    use std::arch::x86_64::_mm256_storeu_pd;
    const _: () = assert!(COPIES == 2 * LANES && LANES == 4);
    // SAFETY: a lane array holds 8 doubles: 4 from its start and 4 from its middle.
    unsafe {
        _mm256_storeu_pd(to.as_mut_ptr(), left);
        _mm256_storeu_pd(to.as_mut_ptr().add(LANES), right);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_sum_has_teeth() {
        // Left to right, these terms give 0 or 1 depending on their order.
        let naive = |t: &[f64]| t.iter().fold(0.0, |s, x| s + x);
        assert_ne!(naive(&[1e16, 1.0, -1e16]), naive(&[1e16, -1e16, 1.0]));
        // Both lanes, and the general sort (5 terms) beside the network (4).
        let mut a = [[1e16, 1e16], [1.0, 1.0], [-1e16, -1e16], [3.5, 3.5]];
        let mut b = [[3.5, -1e16], [-1e16, 1.0], [1.0, 3.5], [1e16, 1e16]];
        let mut neg = [[-1e16, 1e16], [-1.0, -1.0], [1e16, -1e16], [-3.5, -3.5]];
        let s = symmetric_sum(&mut a);
        assert_eq!(s, symmetric_sum(&mut b));
        assert_eq!(s.map(|x| -x), symmetric_sum(&mut neg));
        let mut five = [
            [1e16, 0.25],
            [1.0, 1e16],
            [-1e16, 3.5],
            [3.5, -1e16],
            [0.25, 1.0],
        ];
        let mut again = [
            [0.25, 1.0],
            [3.5, -1e16],
            [1e16, 0.25],
            [-1e16, 3.5],
            [1.0, 1e16],
        ];
        let s5 = symmetric_sum(&mut five);
        assert_eq!(s5, symmetric_sum(&mut again));
        assert_eq!(s5[0], s5[1]);
    }
}
