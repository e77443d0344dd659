//! The statistical statement of a certificate: an exact (Clopper–Pearson) upper bound on
//! the probability that a run drawn from the sweep's distribution violates the
//! certificate's per-run conditions ([`crate::certificate::Judge`]).
//!
//! With `N` independent samples and `k` violations, the one-sided upper bound `p_u` at
//! confidence `1 − β` is the `p` for which `P(X ≤ k) = β` when `X ~ Binomial(N, p)`
//! (equivalently the `1 − β` quantile of `Beta(k + 1, N − k)`; `p_u = 1` when `k = N`).
//! For `k = 0` it is `1 − β^{1/N}`, so `N = ⌈ln β / ln(1 − ε)⌉` samples without a violation
//! certify `p ≤ ε` ([`samples_for`]).
//!
//! Only random draws are independent samples of that distribution: samples
//! `0..DETERMINISTIC_SAMPLES` (the scenario's start and two corners of the initial set,
//! [`crate::sweep::sample`]) are run, judged and reported, and a violation among them fails
//! the certificate, but they are not counted in `N` or `k` (`random_draws`). A sweep sized
//! for `ε` therefore runs `samples_for(ε) + DETERMINISTIC_SAMPLES` samples
//! ([`crate::SweepRequest::samples_for_epsilon`]).

use crate::sweep::is_random_draw;
use serde::{Deserialize, Serialize};

/// `guarantee` in a certificate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Guarantee {
    /// Runs in the sweep (random draws and deterministic samples).
    pub samples: usize,
    /// The random draws, the independent samples `N` the bound uses.
    #[serde(default)]
    pub random_draws: usize,
    /// Random draws that violated a per-run condition, `k`.
    pub violations: usize,
    /// Deterministic samples (not counted in the bound) that violated a per-run condition.
    #[serde(default)]
    pub deterministic_violations: Vec<usize>,
    /// Confidence `1 − β`.
    pub confidence: f64,
    /// Clopper–Pearson upper bound on the probability that a sample violates a per-run
    /// condition, at `confidence`.
    pub violation_probability_bound: f64,
    /// The target `ε` the sample count was chosen for (`--epsilon`), if any.
    pub epsilon: Option<f64>,
    /// The first violating random draws (at most [`LISTED_VIOLATIONS`]).
    pub violating_samples: Vec<usize>,
}

/// How many violating sample indices a certificate lists.
pub const LISTED_VIOLATIONS: usize = 20;

/// `ln P(X ≤ k)` for `X ~ Binomial(n, p)`, `0 < p < 1`, summed in log space from the
/// term `j = k` downwards (terms ratio `P(j−1)/P(j) = j(1−p) / ((n−j+1)p)`).
fn ln_binomial_cdf(k: usize, n: usize, p: f64) -> f64 {
    let (lp, lq) = (p.ln(), (-p).ln_1p());
    // ln C(n, k) by a sum of logs (n is a sample count: at most a few million).
    let ln_choose: f64 = (0..k)
        .map(|j| ((n - j) as f64).ln() - ((j + 1) as f64).ln())
        .sum();
    let top = ln_choose + k as f64 * lp + (n - k) as f64 * lq;
    let (mut term, mut sum) = (0.0f64, 1.0f64); // relative to `top`
    for j in (1..=k).rev() {
        term += (j as f64).ln() + lq - ((n - j + 1) as f64).ln() - lp;
        let t = term.exp();
        sum += t;
        if t < 1e-18 * sum {
            break;
        }
    }
    top + sum.ln()
}

/// The Clopper–Pearson one-sided upper bound on a binomial proportion: `k` successes in
/// `n` trials, confidence `confidence` (`0 < confidence < 1`). Bisection on the binomial
/// distribution function, which decreases in `p`, to 1e-15.
pub fn clopper_pearson_upper(k: usize, n: usize, confidence: f64) -> f64 {
    if n == 0 || k >= n {
        return 1.0;
    }
    let beta = 1.0 - confidence;
    if k == 0 {
        return -(beta.ln() / n as f64).exp_m1();
    }
    let target = beta.ln();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while hi - lo > 1e-15 {
        let mid = 0.5 * (lo + hi);
        if ln_binomial_cdf(k, n, mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The number of samples for which zero violations certify a violation probability of at
/// most `epsilon` at `confidence`: `⌈ln β / ln(1 − ε)⌉`.
pub fn samples_for(epsilon: f64, confidence: f64) -> usize {
    let n = ((1.0 - confidence).ln() / (-epsilon).ln_1p()).ceil();
    // Guard the rounding of the logarithms: the smallest n whose bound is ≤ ε.
    let mut n = n.max(1.0) as usize;
    while n > 1 && clopper_pearson_upper(0, n - 1, confidence) <= epsilon {
        n -= 1;
    }
    while clopper_pearson_upper(0, n, confidence) > epsilon {
        n += 1;
    }
    n
}

/// Checks `--confidence` and `--epsilon`.
pub fn validate(confidence: f64, epsilon: Option<f64>) -> Result<(), String> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(format!(
            "--confidence {confidence}: must lie strictly between 0 and 1"
        ));
    }
    if let Some(e) = epsilon {
        if !(e > 0.0 && e < 1.0) {
            return Err(format!("--epsilon {e}: must lie strictly between 0 and 1"));
        }
        let n = samples_for(e, confidence);
        if n > MAX_SAMPLES {
            return Err(format!(
                "--epsilon {e} at confidence {confidence} needs {n} samples, more than {MAX_SAMPLES}"
            ));
        }
    }
    Ok(())
}

/// The largest sweep `--epsilon` may ask for.
pub const MAX_SAMPLES: usize = 100_000_000;

/// The guarantee of the runs of sample indices `samples`, of which those in `violating`
/// (sorted) violated: the bound counts the random draws only
/// ([`crate::sweep::is_random_draw`]).
pub fn guarantee(
    samples: &[usize],
    violating: &[usize],
    confidence: f64,
    epsilon: Option<f64>,
) -> Guarantee {
    let random = |k: &&usize| is_random_draw(**k);
    let n = samples.iter().filter(random).count();
    let bad: Vec<usize> = violating.iter().filter(random).copied().collect();
    Guarantee {
        samples: samples.len(),
        random_draws: n,
        violations: bad.len(),
        deterministic_violations: violating
            .iter()
            .filter(|k| !is_random_draw(**k))
            .copied()
            .collect(),
        confidence,
        violation_probability_bound: clopper_pearson_upper(bad.len(), n, confidence),
        epsilon,
        violating_samples: bad.into_iter().take(LISTED_VIOLATIONS).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// `P(X ≤ k)` by direct summation of `C(n, j) p^j (1−p)^{n−j}` (small n only).
    fn cdf_direct(k: usize, n: usize, p: f64) -> f64 {
        let mut c = 1.0f64;
        let mut s = 0.0;
        for j in 0..=k {
            if j > 0 {
                c *= (n - j + 1) as f64 / j as f64;
            }
            s += c * p.powi(j as i32) * (1.0 - p).powi((n - j) as i32);
        }
        s
    }

    #[test]
    fn log_cdf_matches_direct_summation() {
        for (k, n, p) in [(1, 10, 0.3), (3, 20, 0.05), (7, 30, 0.4), (0, 5, 0.9)] {
            assert_relative_eq!(
                ln_binomial_cdf(k, n, p).exp(),
                cdf_direct(k, n, p),
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn zero_violations_has_the_closed_form() {
        // 1 − 0.05^{1/n}; n = 59 is the classic "59 runs for 5 % at 95 %".
        assert_relative_eq!(
            clopper_pearson_upper(0, 59, 0.95),
            1.0 - 0.05f64.powf(1.0 / 59.0),
            max_relative = 1e-14
        );
        assert!(clopper_pearson_upper(0, 59, 0.95) < 0.05);
        assert!(clopper_pearson_upper(0, 58, 0.95) > 0.05);
    }

    #[test]
    fn bound_solves_the_defining_equation() {
        // One-sided 95 % upper bound for 1 of 10: 0.3942 (textbook value); the bound makes
        // P(X ≤ k) = β exactly.
        let p = clopper_pearson_upper(1, 10, 0.95);
        assert!((p - 0.3942).abs() < 5e-5, "{p}");
        for (k, n, c) in [(1, 10, 0.95), (5, 1000, 0.99), (40, 10_000, 0.95)] {
            let p = clopper_pearson_upper(k, n, c);
            assert_relative_eq!(ln_binomial_cdf(k, n, p).exp(), 1.0 - c, max_relative = 1e-9);
        }
    }

    #[test]
    fn bound_is_monotone_and_exceeds_the_point_estimate() {
        let mut last = 0.0;
        for k in 0..=20 {
            let p = clopper_pearson_upper(k, 100, 0.95);
            assert!(p > last && p > k as f64 / 100.0);
            last = p;
        }
        assert_eq!(clopper_pearson_upper(100, 100, 0.95), 1.0);
    }

    #[test]
    fn samples_for_is_the_smallest_sufficient_count() {
        assert_eq!(samples_for(0.05, 0.95), 59);
        assert_eq!(samples_for(0.01, 0.95), 299);
        assert_eq!(samples_for(0.001, 0.99), 4603);
        for (e, c) in [(0.02, 0.9), (3e-4, 0.95)] {
            let n = samples_for(e, c);
            assert!(clopper_pearson_upper(0, n, c) <= e);
            assert!(clopper_pearson_upper(0, n - 1, c) > e);
        }
    }

    #[test]
    fn deterministic_samples_are_not_counted() {
        // 64 runs: samples 0, 1, 2 are fixed, 61 random draws; the numbers.
        let all: Vec<usize> = (0..64).collect();
        let g = guarantee(&all, &[], 0.95, None);
        assert_eq!((g.samples, g.random_draws), (64, 61));
        assert!(
            (g.violation_probability_bound - 0.0479).abs() < 5e-5,
            "{g:?}"
        );
        assert!((clopper_pearson_upper(0, 64, 0.95) - 0.0457).abs() < 5e-5);
        // A violation in a deterministic run is reported but not counted; one in a draw is.
        let g = guarantee(&all, &[1, 7], 0.95, None);
        assert_eq!(g.violations, 1);
        assert_eq!(g.deterministic_violations, vec![1]);
        assert_eq!(g.violating_samples, vec![7]);
        assert_eq!(
            g.violation_probability_bound,
            clopper_pearson_upper(1, 61, 0.95)
        );
        // A shard's draws: only its indices >= 3.
        let shard: Vec<usize> = (0..64).filter(|k| k % 4 == 1).collect();
        assert_eq!(guarantee(&shard, &[], 0.95, None).random_draws, 15);
        // Fewer runs than the deterministic samples: no draw, no bound.
        assert_eq!(
            guarantee(&[0, 1], &[], 0.95, None).violation_probability_bound,
            1.0
        );
    }

    #[test]
    fn out_of_range_options_are_refused() {
        assert!(validate(1.0, None).is_err());
        assert!(validate(0.95, Some(0.0)).is_err());
        assert!(validate(0.95, Some(1e-12)).is_err());
        assert!(validate(0.95, Some(0.01)).is_ok());
    }
}
