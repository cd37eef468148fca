//! The motor command of an output activation: the output's sigmoid rounded to a whole
//! command in `-MOTOR_MAX..=MOTOR_MAX`, found as a count of the sigmoid's 20 steps (each
//! found once, by bisection) without computing `e^-a`.
//!
//! `motor` gives `sigmoid_motor`'s command for every activation, infinities included, and 0
//! for NaN.

use crate::math::exp;

/// Largest motor command in absolute value; the output sigmoid maps onto [-10, +10]. \[paper\]
pub const MOTOR_MAX: i32 = 10;

/// The motor command for an output activation by the output's sigmoid \[paper\]:
/// `round(20 / (1 + e^-a) - 10)`, and 0 for NaN. This is the rule; [`motor`] gives the same
/// commands without computing `e^-a`.
fn sigmoid_motor(activation: f64) -> i32 {
    if activation.is_nan() {
        0
    } else {
        let span = f64::from(2 * MOTOR_MAX);
        (span / (1.0 + exp(-activation)) - f64::from(MOTOR_MAX)).round() as i32
    }
}

/// A key whose integer order is the order of the doubles (for non-NaN values), and back.
fn order_key(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ ((((bits >> 63) as u64) >> 1) as i64)
}

fn from_order_key(key: i64) -> f64 {
    f64::from_bits((key ^ ((((key >> 63) as u64) >> 1) as i64)) as u64)
}

/// Activations at which [`sigmoid_motor`] is -10 and +10, beyond which it stays there: the
/// bisection's ends. \[default\] Any ends beyond +-ln 39 (about 3.66, where the sigmoid's 20
/// steps end) would do.
const MOTOR_SATURATED: (f64, f64) = (-40.0, 40.0);

/// The least activation at which [`sigmoid_motor`] gives `command` or more, by bisection over
/// the doubles in order between the saturated ends.
fn first_activation_for(command: i32) -> f64 {
    // Invariant: sigmoid_motor(lo) < command <= sigmoid_motor(hi).
    let (mut lo, mut hi) = (order_key(MOTOR_SATURATED.0), order_key(MOTOR_SATURATED.1));
    while i128::from(hi) - i128::from(lo) > 1 {
        let mid = ((i128::from(lo) + i128::from(hi)) / 2) as i64;
        if sigmoid_motor(from_order_key(mid)) >= command {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    from_order_key(hi)
}

/// The steps of the motor command: the least activation at which [`sigmoid_motor`] gives
/// -9, -8, ..., +10, found once.
pub(super) static MOTOR_STEPS: std::sync::LazyLock<[f64; 2 * MOTOR_MAX as usize]> =
    std::sync::LazyLock::new(|| {
        std::array::from_fn(|k| first_activation_for(k as i32 + 1 - MOTOR_MAX))
    });

/// The motor command for an output activation: [`sigmoid_motor`]'s, as -10 plus the number of
/// its steps at or below the activation, and 0 for NaN.
///
/// This gives the sigmoid's command for every activation if the rule never steps back as the
/// activation grows. Every operation of it but `exp` is monotone under round-to-nearest, and
/// `exp` is within an ulp of the truth, so a step back could only lie within a few ulps of a
/// step: the test checks every double within 100,000 of each step exactly, and doubles across
/// the whole range at random (farther from a step, the sigmoid is at least 1e-11 away from a
/// half-integer, far beyond what `exp`'s error can move).
#[inline(always)]
pub(super) fn motor(activation: f64) -> i32 {
    motors(&[activation], &MOTOR_STEPS)[0]
}

/// [`motor`] of each of `N` activations, by the steps `steps` (which must be
/// [`MOTOR_STEPS`]): each step compared with all the activations at once. The counts are
/// 64-bit, as wide as the activations, so that a comparison's mask is counted as it is;
/// with 32-bit counts the compiler took each activation against all the steps instead,
/// and twice the instructions.
#[inline(always)]
pub(super) fn motors<const N: usize>(
    activations: &[f64; N],
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [i32; N] {
    let mut reached = [0i64; N];
    for &t in steps {
        for (count, &a) in reached.iter_mut().zip(activations) {
            *count += i64::from(a >= t);
        }
    }
    let mut commands = [0; N];
    for ((command, &count), &a) in commands.iter_mut().zip(&reached).zip(activations) {
        // At most 20 steps: the count fits.
        *command = if a.is_nan() {
            0
        } else {
            count as i32 - MOTOR_MAX
        };
    }
    commands
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn the_motor_steps_give_the_sigmoids_command_for_every_activation() {
        // Around every step, where rounding decides, every double within 100,000 of it.
        for &t in MOTOR_STEPS.iter() {
            let k = order_key(t);
            for a in (k - 100_000..=k + 100_000).map(from_order_key) {
                assert_eq!(motor(a), sigmoid_motor(a), "{a:e}");
            }
        }
        // Everywhere else, at random, the saturated ends and the special values included.
        let mut rng = crate::seed::Seed::new(4).rng();
        for _ in 0..1_000_000 {
            let a = match rng.random_range(0..4) {
                0 => rng.random_range(-12.0..12.0),
                1 => rng.random_range(-60.0..60.0),
                2 => from_order_key(rng.random_range(order_key(f64::MIN)..=order_key(f64::MAX))),
                _ => f64::from(rng.random_range(-80..=80)) / 4.0,
            };
            assert_eq!(motor(a), sigmoid_motor(a), "{a:e}");
        }
        for a in [
            0.0,
            -0.0,
            f64::MIN,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert_eq!(motor(a), sigmoid_motor(a), "{a:e}");
        }
        assert_eq!(sigmoid_motor(MOTOR_SATURATED.0), -MOTOR_MAX);
        assert_eq!(sigmoid_motor(MOTOR_SATURATED.1), MOTOR_MAX);
        // The steps lie between the saturated ends, in order, about the sigmoid's own.
        assert!(MOTOR_STEPS.windows(2).all(|w| w[0] < w[1]));
        assert!(MOTOR_STEPS[0] > MOTOR_SATURATED.0 && MOTOR_STEPS[19] < MOTOR_SATURATED.1);
        // Command 1 from 20 / (1 + e^-a) - 10 = 0.5 on.
        assert!((MOTOR_STEPS[10] - (10.5f64 / 9.5).ln()).abs() < 1e-9);
    }
}
