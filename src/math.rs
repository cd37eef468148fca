//! The simulator's transcendental functions, from one portable implementation: the `libm`
//! crate (a port of musl's), pinned to one version in `Cargo.toml`.
//!
//! The platform's C library computes `sin`, `cos`, `exp` and `hypot` its own way (glibc and
//! libm differ in the last bit of about 3% of sines and 3% of cosines), and a sensor
//! sample's pixel is a truncation of such a value, so a trial's bits would depend on the
//! machine it ran on.
//! Everything the simulator and the controller compute goes through here instead; what
//! remains is IEEE arithmetic and square roots, which are the same everywhere. The KSim
//! fixtures are answered by KSim's own code linked against these same functions (see
//! `tools/ksim-fixtures`).

/// The sine and cosine of `x`: the same bits as `libm::sin(x)` and `libm::cos(x)`, in one
/// range reduction (tested).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `e^x`.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `sqrt(x^2 + y^2)` without undue overflow or underflow.
#[inline(always)]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::Seed;
    use rand::RngExt;

    #[test]
    fn sin_cos_is_libms_sine_and_cosine() {
        let mut rng = Seed::new(3).rng();
        for _ in 0..200_000 {
            let x: f64 = rng.random_range(-7.0..7.0);
            let (s, c) = sin_cos(x);
            assert_eq!(s.to_bits(), libm::sin(x).to_bits(), "{x}");
            assert_eq!(c.to_bits(), libm::cos(x).to_bits(), "{x}");
        }
    }

    /// A few values pinned to the bit, so that a different version of the implementation
    /// (one that rounds some value differently) fails here first, not in the golden digests.
    #[test]
    fn the_values_are_pinned() {
        let got: Vec<u64> = [0.3, 1.9, -2.7, std::f64::consts::PI]
            .iter()
            .flat_map(|&x| {
                let (s, c) = sin_cos(x);
                [
                    s.to_bits(),
                    c.to_bits(),
                    exp(x).to_bits(),
                    hypot(x, 0.7).to_bits(),
                ]
            })
            .collect();
        assert_eq!(
            crate::seed::fnv1a(got.iter().flat_map(|b| b.to_le_bytes())),
            0x3c3e_5f4a_b885_c6cd
        );
    }
}
