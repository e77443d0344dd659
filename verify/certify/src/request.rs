//! The sweep part of a certify request: what a front end states (`--samples`,
//! `--epsilon`, `--shard i/N`, …), its defaults and its validation, written once.

use crate::guarantee::{self, samples_for};
use crate::sweep::{Horizon, SweepOptions, CONFIDENCE, DETERMINISTIC_SAMPLES, SETTLED_DT};
use crate::CertifyError;
use std::str::FromStr;

/// Runs in a sweep when neither `--samples` nor `--epsilon` is given.
pub const DEFAULT_SAMPLES: usize = 64;

/// Shard `i` of `n` (0-based): the samples `k ≡ i (mod n)` of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole sweep (shard 0 of 1).
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; `0 <= index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, CertifyError> {
        if count == 0 || index >= count {
            return Err(CertifyError::Option(format!(
                "--shard {index}/{count}: expected i/N with 0 <= i < N"
            )));
        }
        Ok(Self { index, count })
    }

    /// `(i, N)`.
    pub fn pair(self) -> (usize, usize) {
        (self.index, self.count)
    }
}

impl Default for Shard {
    fn default() -> Self {
        Self::WHOLE
    }
}

impl FromStr for Shard {
    type Err = CertifyError;
    /// `i/N`.
    fn from_str(s: &str) -> Result<Self, CertifyError> {
        let bad = || CertifyError::Option(format!("--shard {s:?}: expected i/N with 0 <= i < N"));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Self::new(i, n).map_err(|_| bad())
    }
}

impl FromStr for Horizon {
    type Err = CertifyError;
    /// `bound` or `scenario`.
    fn from_str(s: &str) -> Result<Self, CertifyError> {
        match s {
            "bound" => Ok(Horizon::Bound),
            "scenario" => Ok(Horizon::Scenario),
            _ => Err(CertifyError::Option(format!(
                "--horizon {s:?}: expected \"bound\" or \"scenario\""
            ))),
        }
    }
}

/// The sweep a certify request asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRequest {
    /// Runs in the whole sweep (default [`DEFAULT_SAMPLES`], or the count `epsilon` needs;
    /// not with `epsilon`).
    pub samples: Option<usize>,
    /// Confidence `1 − β` of the guarantee.
    pub confidence: f64,
    /// Run as many samples as zero violations among the random draws need to certify this
    /// violation probability ([`Self::samples_for_epsilon`]).
    pub epsilon: Option<f64>,
    /// Seed of the sample generator.
    pub seed: u64,
    /// The shard of the sweep this process runs.
    pub shard: Shard,
    /// Run length.
    pub horizon: Horizon,
    /// RK4 step once every coordinate is in its regions (s); 0: the scenario's step.
    pub settled_dt: f64,
    /// Issue a `simulation_only` report for a set-up outside the proof instead of refusing
    /// it ([`crate::coverage`]).
    pub allow_simulation_only: bool,
}

impl Default for SweepRequest {
    fn default() -> Self {
        Self {
            samples: None,
            confidence: CONFIDENCE,
            epsilon: None,
            seed: 1,
            shard: Shard::WHOLE,
            horizon: Horizon::Bound,
            settled_dt: SETTLED_DT,
            allow_simulation_only: false,
        }
    }
}

impl SweepRequest {
    /// The sweep size for `--epsilon epsilon` at `confidence`: the random draws that zero
    /// violations need to bound the violation probability by `epsilon`
    /// ([`samples_for`]), plus the [`DETERMINISTIC_SAMPLES`] that the guarantee does not
    /// count. 0.05 at 95 %: 59 draws, 62 runs; 3e-4: 9 985 draws, 9 988 runs.
    pub fn samples_for_epsilon(epsilon: f64, confidence: f64) -> usize {
        samples_for(epsilon, confidence) + DETERMINISTIC_SAMPLES
    }

    /// The validated sweep settings.
    pub fn options(&self) -> Result<SweepOptions, CertifyError> {
        if !(self.settled_dt.is_finite() && self.settled_dt >= 0.0) {
            return Err(CertifyError::Option(format!(
                "--settled-dt {} must be finite and >= 0",
                self.settled_dt
            )));
        }
        guarantee::validate(self.confidence, self.epsilon).map_err(CertifyError::Option)?;
        let samples = match (self.samples, self.epsilon) {
            (Some(_), Some(_)) => {
                return Err(CertifyError::Option(
                    "--samples and --epsilon: give one (--epsilon chooses the sample count)".into(),
                ))
            }
            (Some(n), None) => n,
            (None, Some(e)) => Self::samples_for_epsilon(e, self.confidence),
            (None, None) => DEFAULT_SAMPLES,
        };
        Ok(SweepOptions {
            samples,
            confidence: self.confidence,
            epsilon: self.epsilon,
            seed: self.seed,
            shard: self.shard.pair(),
            horizon: self.horizon,
            settled_dt: (self.settled_dt > 0.0).then_some(self.settled_dt),
            allow_simulation_only: self.allow_simulation_only,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guarantee::guarantee;

    /// `--epsilon` sizes the sweep so that the random draws alone reach the target.
    fn bound_of_epsilon_sweep(e: f64) -> (usize, f64, f64) {
        let o = SweepRequest {
            epsilon: Some(e),
            ..SweepRequest::default()
        }
        .options()
        .unwrap();
        let all: Vec<usize> = (0..o.samples).collect();
        let g = guarantee(&all, &[], o.confidence, o.epsilon);
        let short = guarantee(&all[..o.samples - 1], &[], o.confidence, o.epsilon);
        (
            o.samples,
            g.violation_probability_bound,
            short.violation_probability_bound,
        )
    }

    #[test]
    fn epsilon_counts_random_draws_only() {
        // 0.05 at 95 %: 59 draws, so 62 runs (the old rule ran 59, bound 0.0521 from its
        // 56 draws); one run fewer misses the target.
        let (n, bound, short) = bound_of_epsilon_sweep(0.05);
        assert_eq!(n, 62);
        assert!(bound <= 0.05 && short > 0.05, "{bound} {short}");
        // 3e-4 at 95 %: 9 985 draws, 9 988 runs.
        let (n, bound, short) = bound_of_epsilon_sweep(3e-4);
        assert_eq!(n, 9_988);
        assert!(bound <= 3e-4 && short > 3e-4, "{bound} {short}");
        assert_eq!(SweepRequest::samples_for_epsilon(0.05, 0.95), 62);
    }
}
