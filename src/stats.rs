//! Summary statistics of samples.

use serde::Serialize;

/// Count, mean, sample standard deviation, minimum and maximum of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    /// The sample standard deviation (divisor n - 1); 0 for fewer than two values.
    pub sd: f64,
    pub min: f64,
    pub max: f64,
}

impl Summary {
    /// The summary of `values`, summed in their order (so the same values in the same order
    /// give the same bits). `None` for an empty sample.
    pub fn of(values: &[f64]) -> Option<Summary> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let ss: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        let sd = if n > 1 {
            (ss / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(Summary {
            n,
            mean,
            sd,
            min,
            max,
        })
    }
}

/// A summary kept while values stream in, in constant memory: Welford's running mean and
/// sum of squared deviations, merged by Chan, Golub and LeVeque's rule. The same values
/// pushed and merged in the same order give the same bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Running {
    n: u64,
    mean: f64,
    m2: f64,
    min: f64,
    max: f64,
}

impl Default for Running {
    fn default() -> Self {
        Running {
            n: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Running {
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    /// Take in the values `other` summarises, as if pushed after these.
    pub fn merge(&mut self, other: &Running) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let n = self.n + other.n;
        let d = other.mean - self.mean;
        let (a, b) = (self.n as f64, other.n as f64);
        self.mean += d * b / n as f64;
        self.m2 += other.m2 + d * d * a * b / n as f64;
        self.n = n;
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }

    /// The summary so far; `None` before the first value.
    pub fn summary(&self) -> Option<Summary> {
        (self.n > 0).then(|| Summary {
            n: usize::try_from(self.n).unwrap_or(usize::MAX),
            mean: self.mean,
            sd: if self.n > 1 {
                (self.m2 / (self.n - 1) as f64).sqrt()
            } else {
                0.0
            },
            min: self.min,
            max: self.max,
        })
    }
}

/// The bimodality coefficient of a sample, (g1^2 + 1) / (g2 + 3), with g1 and g2 the
/// sample's own skewness and excess kurtosis (its moments about its mean, divided by n):
/// Sarle's coefficient without the small-sample corrections (Pfister et al. 2013, "Good
/// things peak in pairs"). 1/3 for a normal distribution, 5/9 ([`BIMODAL`]) for a uniform
/// one, 1 for two equal groups of equal values; above 5/9 suggests two modes, or one mode
/// and a long tail. The corrected form (G1 and G2, as SAS computes it) is not used: at the
/// paper's 8 runs it keeps even a clean 4 and 4 split at 0.48, below 5/9, and an even spread
/// at 0.27, so that 5/9 would mean nothing there; uncorrected, 8 evenly spaced values give
/// 0.57 and a 4 and 4 split 1.0. `None` for fewer than four values or a constant sample.
pub fn bimodality(values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 4 {
        return None;
    }
    let nf = n as f64;
    let mean = values.iter().sum::<f64>() / nf;
    let moment = |p: i32| values.iter().map(|v| (v - mean).powi(p)).sum::<f64>() / nf;
    let (m2, m3, m4) = (moment(2), moment(3), moment(4));
    if m2 <= 0.0 {
        return None;
    }
    let skew = m3 / m2.powf(1.5);
    let kurtosis = m4 / (m2 * m2) - 3.0;
    let bc = (skew * skew + 1.0) / (kurtosis + 3.0);
    bc.is_finite().then_some(bc)
}

/// The bimodality coefficient of a uniform distribution: Sarle's threshold, above which a
/// sample's shape suggests two modes. \[default: the usual reading of the coefficient\]
pub const BIMODAL: f64 = 5.0 / 9.0;

/// Holm's step-down correction of a family of p-values (Holm 1979): the adjusted p-values,
/// in the order given. The k-th smallest of m is multiplied by m - k + 1 (k from 1), kept
/// at least as large as the adjusted one before it, and capped at 1; rejecting where the
/// adjusted value is below alpha holds the family-wise error rate at alpha.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

/// Ranks of `values`, 1-based, ties given the mean of the ranks they span.
fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // Positions start..end share the mean of ranks start + 1 ..= end.
        let rank = (start + end + 1) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        start = end;
    }
    ranks
}

/// Spearman's rank correlation of paired samples: Pearson's correlation of their ranks.
/// `None` for fewer than two pairs, samples of different lengths, or a constant sample.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let mean = (x.len() as f64 + 1.0) / 2.0;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mean) * (b - mean);
        sxx += (a - mean).powi(2);
        syy += (b - mean).powi(2);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// The Vargha-Delaney effect size A12: the probability that a value drawn from `x` exceeds
/// one drawn from `y`, ties counting half. 0.5 is no effect. `None` for an empty sample.
pub fn vargha_delaney(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let wins: f64 = x
        .iter()
        .flat_map(|a| y.iter().map(move |b| (a, b)))
        .map(|(a, b)| match a.total_cmp(b) {
            std::cmp::Ordering::Greater => 1.0,
            std::cmp::Ordering::Equal => 0.5,
            std::cmp::Ordering::Less => 0.0,
        })
        .sum();
    Some(wins / (x.len() * y.len()) as f64)
}

/// A Mann-Whitney U test of two independent samples.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MannWhitney {
    /// U of the first sample: the pairs it wins, ties counting half.
    pub u: f64,
    /// The two-sided p-value.
    pub p: f64,
    /// Whether `p` is exact (no ties, and samples small enough to count every arrangement)
    /// or from the normal approximation with tie and continuity corrections.
    pub exact: bool,
}

/// Samples up to this size (each) get the exact distribution of U.
const EXACT_LIMIT: usize = 50;

/// The Mann-Whitney U test of `x` against `y`; `None` if either is empty.
pub fn mann_whitney(x: &[f64], y: &[f64]) -> Option<MannWhitney> {
    let (n, m) = (x.len(), y.len());
    let a12 = vargha_delaney(x, y)?;
    let u = a12 * (n * m) as f64;
    let mut all: Vec<f64> = x.iter().chain(y).copied().collect();
    all.sort_by(f64::total_cmp);
    let ties = all.windows(2).any(|w| w[0] == w[1]);
    if !ties && n <= EXACT_LIMIT && m <= EXACT_LIMIT {
        // counts[k][u]: arrangements of k of the first sample among the smallest values
        // giving U = u, built up one value at a time (the classic recursion).
        let max = n * m;
        let mut counts = vec![vec![0.0f64; max + 1]; n + 1];
        counts[0][0] = 1.0;
        for placed in 0..n + m {
            let mut next = vec![vec![0.0f64; max + 1]; n + 1];
            for k in 0..=n.min(placed) {
                let others = placed - k;
                if others > m {
                    continue;
                }
                for (v, &c) in counts[k].iter().enumerate() {
                    if c == 0.0 {
                        continue;
                    }
                    // The next value is from the first sample: it beats the others so far.
                    if k < n {
                        next[k + 1][v + others] += c;
                    }
                    if others < m {
                        next[k][v] += c;
                    }
                }
            }
            counts = next;
        }
        let total: f64 = counts[n].iter().sum();
        let u_int = u.round() as usize;
        let low: f64 = counts[n][..=u_int.min(max)].iter().sum::<f64>() / total;
        let high: f64 = counts[n][u_int.min(max)..].iter().sum::<f64>() / total;
        let p = (2.0 * low.min(high)).min(1.0);
        return Some(MannWhitney { u, p, exact: true });
    }
    // Normal approximation, with the variance corrected for ties.
    let (nf, mf) = (n as f64, m as f64);
    let total = nf + mf;
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < all.len() {
        let mut j = i + 1;
        while j < all.len() && all[j] == all[i] {
            j += 1;
        }
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    let variance = nf * mf / 12.0 * ((total + 1.0) - tie_term / (total * (total - 1.0)));
    let mean = nf * mf / 2.0;
    let p = if variance <= 0.0 {
        1.0
    } else {
        let z = ((u - mean).abs() - 0.5).max(0.0) / variance.sqrt();
        (2.0 * normal_upper_tail(z)).min(1.0)
    };
    Some(MannWhitney { u, p, exact: false })
}

/// P(Z > z) for a standard normal Z, from the complementary error function by the
/// Chebyshev approximation of Numerical Recipes' `erfcc` (fractional error under 1.2e-7).
fn normal_upper_tail(z: f64) -> f64 {
    let x = z / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * x.abs());
    let poly = -x * x - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    let erfc = if x >= 0.0 { erfc } else { 2.0 - erfc };
    erfc / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bimodality_coefficient_tells_two_groups_from_one_spread() {
        // Two tight groups far apart, at the paper's 8 runs (4 and 4): near 1.
        let split: Vec<f64> = (0..8)
            .map(|i| if i < 4 { 100.0 } else { 200.0 } + f64::from(i % 4) * 0.5)
            .collect();
        let two = bimodality(&split).unwrap();
        assert!(two > 0.99, "{two}");
        // Evenly spaced: about the uniform's 5/9, at 8 values and at 1000.
        let even = |n: u32| bimodality(&(0..n).map(f64::from).collect::<Vec<_>>()).unwrap();
        assert!((even(1000) - BIMODAL).abs() < 1e-5, "{}", even(1000));
        assert!((even(8) - 0.56757).abs() < 1e-4, "{}", even(8));
        // A normal-looking sample (normal quantiles): below the threshold.
        let normal = [-1.53, -0.89, -0.49, -0.16, 0.16, 0.49, 0.89, 1.53];
        let one = bimodality(&normal).unwrap();
        assert!((one - 0.46838).abs() < 1e-4, "{one}");
        // By hand, for 1, 2, 3, 10 (one long tail): g1 = 1.0182, g2 = -0.7696,
        // (g1^2 + 1) / (g2 + 3).
        let hand = bimodality(&[1.0, 2.0, 3.0, 10.0]).unwrap();
        assert!((hand - 0.91320).abs() < 1e-4, "{hand}");
        assert_eq!(bimodality(&[1.0, 2.0, 3.0]), None);
        assert_eq!(bimodality(&[4.0; 6]), None);
    }

    #[test]
    fn holm_adjusts_step_down_and_keeps_the_order() {
        // Sorted 0.01, 0.02, 0.03, 0.5 of four: 0.04, 0.06, 0.06 (kept monotone), 0.5.
        let adjusted = holm(&[0.03, 0.5, 0.01, 0.02]);
        let want = [0.06, 0.5, 0.04, 0.06];
        for (a, w) in adjusted.iter().zip(want) {
            assert!((a - w).abs() < 1e-12, "{adjusted:?}");
        }
        assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
        assert_eq!(holm(&[]), Vec::<f64>::new());
    }

    #[test]
    fn a_running_summary_agrees_with_the_whole_sample_and_merges() {
        let values: Vec<f64> = (0..1000)
            .map(|i| f64::from(i).sin() * 100.0 + 3.0)
            .collect();
        let whole = Summary::of(&values).unwrap();
        let mut run = Running::default();
        values.iter().for_each(|&v| run.push(v));
        let mut halves = Running::default();
        let mut second = Running::default();
        values[..400].iter().for_each(|&v| halves.push(v));
        values[400..].iter().for_each(|&v| second.push(v));
        halves.merge(&second);
        for s in [run.summary().unwrap(), halves.summary().unwrap()] {
            assert_eq!((s.n, s.min, s.max), (whole.n, whole.min, whole.max));
            assert!((s.mean - whole.mean).abs() < 1e-9 && (s.sd - whole.sd).abs() < 1e-9);
        }
        assert_eq!(Running::default().summary(), None);
        let mut one = Running::default();
        one.push(2.5);
        assert_eq!(one.summary().unwrap().sd, 0.0);
    }

    #[test]
    fn summary_of_a_small_sample() {
        let s = Summary::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!((s.n, s.mean, s.min, s.max), (8, 5.0, 2.0, 9.0));
        assert!((s.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(Summary::of(&[3.0]).unwrap().sd, 0.0);
        assert_eq!(Summary::of(&[]), None);
    }

    #[test]
    fn spearman_of_monotone_and_reversed_samples() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(spearman(&x, &[10.0, 20.0, 30.0, 40.0, 50.0]), Some(1.0));
        assert_eq!(spearman(&x, &[5.0, 4.0, 3.0, 2.0, 1.0]), Some(-1.0));
        // Ties get mean ranks: 1, 2.5, 2.5, 4 against 1, 2, 3, 4.
        let r = spearman(&[1.0, 2.0, 2.0, 3.0], &[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert!((r - 0.948_683_298).abs() < 1e-6, "{r}");
        assert_eq!(spearman(&[1.0, 1.0], &[1.0, 2.0]), None);
        assert_eq!(ranks(&[3.0, 1.0, 3.0]), [2.5, 1.0, 2.5]);
    }

    #[test]
    fn vargha_delaney_counts_wins_and_half_ties() {
        assert_eq!(vargha_delaney(&[3.0, 4.0], &[1.0, 2.0]), Some(1.0));
        assert_eq!(vargha_delaney(&[1.0], &[1.0]), Some(0.5));
        assert_eq!(vargha_delaney(&[2.0, 0.0], &[1.0, 1.0]), Some(0.5));
        assert_eq!(vargha_delaney(&[], &[1.0]), None);
    }

    #[test]
    fn mann_whitney_matches_known_values() {
        // Complete separation of 8 and 8: exact two-sided p = 2 / C(16, 8) = 2 / 12870.
        let x: Vec<f64> = (0..8).map(f64::from).collect();
        let y: Vec<f64> = (8..16).map(f64::from).collect();
        let t = mann_whitney(&x, &y).unwrap();
        assert!(t.exact);
        assert_eq!(t.u, 0.0);
        assert!((t.p - 2.0 / 12870.0).abs() < 1e-12, "{}", t.p);
        // Interleaved samples: no evidence at all.
        let a = [1.0, 3.0, 5.0, 7.0];
        let b = [2.0, 4.0, 6.0, 8.0];
        let t = mann_whitney(&a, &b).unwrap();
        assert_eq!(t.u, 6.0);
        // Exact P(U <= 6) for 4 and 4 is 0.3429; two-sided 0.6857.
        assert!((t.p - 0.685_714).abs() < 1e-4, "{}", t.p);
        // With ties, the normal approximation; symmetric in its two samples.
        let c = [1.0, 2.0, 2.0, 3.0, 9.0];
        let d = [2.0, 4.0, 5.0, 6.0, 7.0];
        let (s, t) = (mann_whitney(&c, &d).unwrap(), mann_whitney(&d, &c).unwrap());
        assert!(!s.exact && (s.p - t.p).abs() < 1e-12);
        assert!((0.0..=1.0).contains(&s.p));
        assert!((normal_upper_tail(1.959_964) - 0.025).abs() < 1e-6);
        assert_eq!(mann_whitney(&[], &[1.0]), None);
    }
}
