//! The sweep part of a certify request: what a front end states (`--samples`,
//! `--epsilon`, `--shard i/N`, …), its defaults and its validation, written once.

use crate::guarantee::{self, samples_for};
use crate::sweep::{Horizon, SweepOptions, CONFIDENCE, SETTLED_DT};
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
    /// Run as many samples as zero violations need to certify this violation probability.
    pub epsilon: Option<f64>,
    /// Seed of the sample generator.
    pub seed: u64,
    /// The shard of the sweep this process runs.
    pub shard: Shard,
    /// Run length.
    pub horizon: Horizon,
    /// RK4 step once every coordinate is in its regions (s); 0: the scenario's step.
    pub settled_dt: f64,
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
        }
    }
}

impl SweepRequest {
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
            (None, Some(e)) => samples_for(e, self.confidence),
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
        })
    }
}
