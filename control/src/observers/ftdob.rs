//! Finite-time disturbance observer (FTDOB) baseline: a super-twisting sliding-mode
//! observer on the velocity, optionally with the uniform (fixed-time) extension.
//!
//! The paper compares FASMDOB with an FTDOB \[40\] (Fig. 6) and a fixed-time DOB \[21\]
//! (Fig. 18) but gives neither form. This module implements the standard published one:
//! the super-twisting observer of Davila, Fridman & Levant, "Second-order sliding-mode
//! observer for mechanical systems", IEEE TAC 50(11):1785–1789, 2005, applied to the
//! velocity equation of (7), with the generalized ("uniform") super-twisting terms of
//! Cruz-Zavala, Moreno & Fridman, "Uniform robust exact differentiator", IEEE TAC
//! 56(11):2727–2733, 2011, enabled by `μ > 0`:
//!
//! ```text
//! ε = q̇ − v̂
//! dv̂/dt = f₀ + T̂ + k₁ φ₁(ε),       φ₁(ε) = sig^{1/2}(ε) + μ sig^{3/2}(ε)
//! dT̂/dt = k₂ φ₂(ε),                φ₂(ε) = sgn(ε) + 4μ ε + 3μ² sig²(ε)  (= 2φ₁'φ₁)
//! ```
//!
//! With `ξ = T − T̂` the error dynamics are the (generalized) super-twisting algorithm
//! `ε̇ = −k₁φ₁(ε) + ξ`, `ξ̇ = −k₂φ₂(ε) + Ṫ`. For `μ = 0` this is the classical STA, which
//! converges in finite time (initial-condition dependent) for `k₂ > L ≥ |Ṫ|` and `k₁` large
//! enough; the usual choice is `k₁ = 1.5√L`, `k₂ = 1.1L` (Levant, "Robust exact
//! differentiation via sliding mode technique", Automatica 34(3):379–384, 1998;
//! Lyapunov proof: Moreno & Osorio, IEEE TAC 57(4):1035–1040, 2012), see
//! [`FtdobGains::from_derivative_bound`]. For `μ > 0` the convergence time is bounded
//! uniformly in the initial error (Cruz-Zavala et al.). `φ₂` is scaled by 2 relative to
//! Cruz-Zavala's `φ₁'φ₁` so that `μ = 0` gives the classical STA with the same `k₂`.
//!
//! Unlike FASMDOB's derivative surface, this observer needs only `q̇` (no `q̈`).

use crate::controller::state::state_struct;
use crate::controller::{ControlError, Diagnostics, Measurement};
use crate::gains::{rule, GainError, GainSet, Rule};
use crate::math::{sgn, sqrt};
use crate::observers::{DisturbanceObserver, ObserverInput};

/// Gains of the (generalized) super-twisting disturbance observer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FtdobGains<const N: usize> {
    /// `k₁ᵢ > 0`, gain of `φ₁(ε)` in the velocity estimate.
    pub k1: [f64; N],
    /// `k₂ᵢ > 0`, gain of `φ₂(ε)` in `dT̂/dt` (`> sup|Ṫᵢ|`).
    pub k2: [f64; N],
    /// `μᵢ ≥ 0`; `0` = finite-time STA, `> 0` = uniform (fixed-time) extension.
    pub mu: [f64; N],
}

impl<const N: usize> FtdobGains<N> {
    /// Levant's choice `k₁ = 1.5√L`, `k₂ = 1.1L` for `|Ṫᵢ| ≤ Lᵢ`, with extension weight `μ`.
    pub fn from_derivative_bound(l: [f64; N], mu: f64) -> Self {
        Self {
            k1: core::array::from_fn(|i| 1.5 * sqrt(l[i])),
            k2: core::array::from_fn(|i| 1.1 * l[i]),
            mu: [mu; N],
        }
    }
}

impl<const N: usize> GainSet for FtdobGains<N> {
    const NAME: &'static str = "FtdobGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(k1, Advisory, "k1 > 0", |v| v > 0.0),
        rule!(k2, Advisory, "k2 > 0 (and > sup|dT/dt|)", |v| v > 0.0),
        rule!(mu, Advisory, "mu >= 0", |v| v >= 0.0),
    ];
}

state_struct! {
    /// FTDOB states.
    FtdobState {
        /// Velocity estimate `v̂`.
        v_hat,
        /// Disturbance estimate `T̂`.
        t_hat,
    }
}

/// The (generalized) super-twisting disturbance observer as a [`DisturbanceObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ftdob<const N: usize> {
    gains: FtdobGains<N>,
}

impl<const N: usize> Ftdob<N> {
    /// Builds the observer (`v̂(0) = q̇(0)`, `T̂(0) = 0`).
    pub fn new(gains: FtdobGains<N>) -> Result<Self, GainError> {
        gains.check_defined()?;
        Ok(Self { gains })
    }

    /// The gains.
    pub fn gains(&self) -> &FtdobGains<N> {
        &self.gains
    }
}

impl<const N: usize> DisturbanceObserver<N> for Ftdob<N> {
    type State = FtdobState<N>;

    fn name(&self) -> &'static str {
        if self.gains.mu.iter().all(|&m| m == 0.0) {
            "FTDOB (super-twisting)"
        } else {
            "FXTDOB (uniform super-twisting)"
        }
    }

    fn initial_state(&self, m: &Measurement<N>) -> FtdobState<N> {
        FtdobState {
            v_hat: m.qd,
            t_hat: [0.0; N],
        }
    }

    #[inline]
    fn estimate(&self, x: &FtdobState<N>) -> [f64; N] {
        x.t_hat
    }

    fn derivative(
        &self,
        input: &ObserverInput<'_, N>,
        x: &FtdobState<N>,
    ) -> Result<FtdobState<N>, ControlError> {
        let g = &self.gains;
        let mut dx = FtdobState {
            v_hat: [0.0; N],
            t_hat: [0.0; N],
        };
        for i in 0..N {
            let eps = input.qd[i] - x.v_hat[i];
            let a = eps.abs();
            let sg = sgn(eps);
            let r = sqrt(a);
            let mu = g.mu[i];
            let phi1 = (r + mu * a * r) * sg;
            let phi2 = sg + 4.0 * mu * eps + 3.0 * mu * mu * a * eps;
            dx.v_hat[i] = input.nominal_acceleration[i] + x.t_hat[i] + g.k1[i] * phi1;
            dx.t_hat[i] = g.k2[i] * phi2;
        }
        Ok(dx)
    }

    fn diagnose(&self, m: &Measurement<N>, x: &FtdobState<N>, d: &mut Diagnostics<N>) {
        d.t_hat = Some(x.t_hat);
        d.e_hat = Some(core::array::from_fn(|i| m.qd[i] - x.v_hat[i]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observers::test_support::rk4_toy_step;

    /// Observer on `ẋ₂ = f₀(t) + T(t)`, RK4; returns `(T̂ − T)` at the end.
    fn run(obs: &Ftdob<1>, f0: fn(f64) -> f64, tt: fn(f64) -> f64, t_end: f64) -> f64 {
        let dt = 1e-4;
        let m0 = Measurement {
            t: 0.0,
            q: [0.0],
            qd: [0.0],
        };
        let mut x2 = 0.0;
        let mut x = obs.initial_state(&m0);
        let d = |t: f64, x2: f64, x: &FtdobState<1>| {
            let inp = ObserverInput {
                qd: &[x2],
                nominal_acceleration: &[f0(t)],
                qdd: &[0.0],
            };
            (f0(t) + tt(t), obs.derivative(&inp, x).unwrap())
        };
        let mut t = 0.0;
        let steps = (t_end / dt).round() as usize;
        for _ in 0..steps {
            rk4_toy_step(&d, t, dt, &mut x2, &mut x);
            t += dt;
        }
        x.t_hat[0] - tt(t)
    }

    #[test]
    fn super_twisting_observer_converges() {
        let f0: fn(f64) -> f64 = |t| libm::sin(3.0 * t);
        let tt: fn(f64) -> f64 = |t| 2.0 + 0.5 * libm::sin(t);
        // |Ṫ| ≤ 0.5; choose L = 4 for a faster transient.
        let sta = Ftdob::new(FtdobGains::from_derivative_bound([4.0], 0.0)).unwrap();
        let err = run(&sta, f0, tt, 6.0);
        assert!(err.abs() < 5e-3, "STA error {err}");
        let gsta = Ftdob::new(FtdobGains::from_derivative_bound([4.0], 1.0)).unwrap();
        let err = run(&gsta, f0, tt, 6.0);
        assert!(err.abs() < 5e-3, "GSTA error {err}");
    }

    #[test]
    fn gains_from_bound() {
        let g = FtdobGains::from_derivative_bound([4.0, 9.0], 0.5);
        assert_eq!(g.k1, [3.0, 4.5]);
        assert!((g.k2[1] - 9.9).abs() < 1e-12);
        assert!(g.validate().is_ok());
    }
}
