//! Joint-acceleration estimate from sampled velocities, for FASMDOB's derivative surface.
//!
//! FASMDOB with [`ObserverSurface::Derivative`](crate::ObserverSurface::Derivative) needs
//! `q̈` (decision "observer surface" in [`crate::observers::fasmdob`]). On hardware only `q`, `q̇` are
//! measured, so the simulator (or firmware) runs this estimator at the control rate:
//!
//! ```text
//! a_k = (q̇_k − q̇_{k−1}) / Δt_k                 (backward difference)
//! y_k = y_{k−1} + λ_k (a_k − y_{k−1}),   λ_k = 1 − exp(−2π f_c Δt_k)
//! ```
//!
//! i.e. a first-order low-pass with cutoff `f_c`, discretised exactly for a piecewise-constant
//! input (so it is stable for any `Δt` and handles non-uniform sampling). `f_c = ∞` gives the
//! raw difference. The estimate lags the true `q̈` by about `Δt/2 + 1/(2πf_c)` seconds, and
//! differentiating quantised velocities amplifies noise by `1/Δt` — both degrade `T̂`
//! compared with the plant-acceleration setting the paper's simulation implies.

use crate::gains::{GainError, Severity};
use crate::math::exp;
use core::f64::consts::PI;

/// First-order low-pass of the backward difference of sampled velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelerationEstimator<const N: usize> {
    cutoff_hz: f64,
    previous: Option<[f64; N]>,
    estimate: [f64; N],
}

impl<const N: usize> AccelerationEstimator<N> {
    /// New estimator with cutoff `cutoff_hz > 0` (`f64::INFINITY` = no filtering).
    pub fn new(cutoff_hz: f64) -> Result<Self, GainError> {
        // NaN fails the comparison.
        if cutoff_hz > 0.0 {
            Ok(Self {
                cutoff_hz,
                previous: None,
                estimate: [0.0; N],
            })
        } else {
            Err(GainError {
                gains: "AccelerationEstimator",
                field: "cutoff_hz",
                index: 0,
                value: cutoff_hz,
                requirement: "cutoff_hz > 0",
                severity: Severity::Fatal,
            })
        }
    }

    /// The cutoff frequency in Hz.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Forgets the previous sample; the estimate restarts from `qdd0`.
    pub fn reset(&mut self, qdd0: [f64; N]) {
        self.previous = None;
        self.estimate = qdd0;
    }

    /// Feeds the velocity sample `q̇_k` taken `dt` seconds after the previous one; returns
    /// the new estimate. The first sample (or `dt ≤ 0`) only records `q̇` and returns the
    /// current estimate unchanged.
    pub fn update(&mut self, qd: &[f64; N], dt: f64) -> [f64; N] {
        match self.previous {
            Some(prev) if dt > 0.0 => {
                let lambda = if self.cutoff_hz.is_infinite() {
                    1.0
                } else {
                    1.0 - exp(-2.0 * PI * self.cutoff_hz * dt)
                };
                for i in 0..N {
                    let raw = (qd[i] - prev[i]) / dt;
                    self.estimate[i] += lambda * (raw - self.estimate[i]);
                }
            }
            _ => {}
        }
        self.previous = Some(*qd);
        self.estimate
    }

    /// The current estimate.
    pub fn estimate(&self) -> &[f64; N] {
        &self.estimate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_acceleration_is_recovered_exactly() {
        let mut est = AccelerationEstimator::<2>::new(20.0).unwrap();
        let dt = 1e-3;
        let mut y = [0.0; 2];
        for k in 0..2000 {
            let t = k as f64 * dt;
            y = est.update(&[3.0 * t, -1.5 * t + 0.2], dt);
        }
        assert!(
            (y[0] - 3.0).abs() < 1e-9 && (y[1] + 1.5).abs() < 1e-9,
            "{y:?}"
        );
    }

    #[test]
    fn sinusoid_lags_by_filter_and_half_sample() {
        // q̇ = sin(ωt) → q̈ = ω cos(ωt); first-order lag at f_c: phase ≈ atan(ω/(2πf_c)).
        let (w, fc, dt) = (2.0, 50.0, 1e-3);
        let mut est = AccelerationEstimator::<1>::new(fc).unwrap();
        let mut worst = 0.0f64;
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let y = est.update(&[libm::sin(w * t)], dt)[0];
            if t > 1.0 {
                let lag = dt / 2.0 + 1.0 / (2.0 * PI * fc);
                let expected = w * libm::cos(w * (t - lag));
                worst = worst.max((y - expected).abs());
            }
        }
        assert!(worst < 2e-3 * w, "worst {worst}");
    }

    #[test]
    fn raw_difference_and_bad_cutoff() {
        let mut est = AccelerationEstimator::<1>::new(f64::INFINITY).unwrap();
        assert_eq!(est.update(&[1.0], 0.1), [0.0]);
        let y = est.update(&[1.5], 0.1)[0];
        assert!((y - 5.0).abs() < 1e-12);
        assert!(AccelerationEstimator::<1>::new(0.0).is_err());
        assert!(AccelerationEstimator::<1>::new(f64::NAN).is_err());
    }
}
