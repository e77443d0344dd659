//! Disturbance observers: components that estimate the lumped disturbance `T` of (7).
//!
//! The plant in the observer's coordinates is (7):
//!
//! ```text
//! ẋ₁ = x₂,   ẋ₂ = H₀⁻¹(τ − C₀q̇ − g₀) + T,   T = H₀⁻¹(d − ΔH q̈ − ΔC q̇)
//! ```
//!
//! The nominal part `f₀ = H₀⁻¹(τ − C₀q̇ − g₀)` is the nominal model's
//! [`forward_dynamics`](crate::Dynamics::forward_dynamics)`(q, q̇, τ)`; the composed controller
//! computes it once and hands it to the observer in [`ObserverInput`].
//!
//! Implementations: [`Fasmdob`](crate::observers::fasmdob::Fasmdob) (paper (8)–(11), adaptive or fixed
//! `χ̂`), [`Ftdob`](crate::observers::ftdob::Ftdob) (super-twisting / uniform differentiator observer) and
//! [`NoObserver`] (`T̂ ≡ 0`, the paper's Case 3 "NFTSMC without FASMDOB").
//!
//! Files: [`fasmdob`] (the paper's observer), [`ftdob`] (the FTDOB / FXTDOB baseline),
//! [`acceleration_estimator`] (the filtered `q̈` FASMDOB's derivative surface can use instead
//! of the plant's); the trait [`DisturbanceObserver`] and [`NoObserver`] are here.

pub mod acceleration_estimator;
pub mod fasmdob;
pub mod ftdob;

use crate::controller::state::{NoState, StateVector};
use crate::controller::{AccelerationSource, ControlError, Diagnostics, Measurement};

/// What an observer sees at one instant.
#[derive(Clone, Copy, Debug)]
pub struct ObserverInput<'a, const N: usize> {
    /// Measured velocity `q̇ = x₂`.
    pub qd: &'a [f64; N],
    /// Nominal acceleration `f₀ = H₀⁻¹(τ − C₀q̇ − g₀)` for the applied torque (zeros if the
    /// observer declared [`DisturbanceObserver::NEEDS_NOMINAL`] `= false`).
    pub nominal_acceleration: &'a [f64; N],
    /// Joint acceleration `q̈` from the simulator (meaningful only if
    /// [`DisturbanceObserver::acceleration_source`] is `Some`).
    pub qdd: &'a [f64; N],
}

/// An estimator of the lumped disturbance `T` (7).
pub trait DisturbanceObserver<const N: usize> {
    /// Observer states.
    type State: StateVector;

    /// Whether [`ObserverInput::nominal_acceleration`] is needed (costs one forward-dynamics
    /// solve of the nominal model per derivative evaluation).
    const NEEDS_NOMINAL: bool = true;

    /// Short name for plots.
    fn name(&self) -> &'static str;

    /// States at the start of a run.
    fn initial_state(&self, m: &Measurement<N>) -> Self::State;

    /// The estimate `T̂` carried by the state.
    fn estimate(&self, x: &Self::State) -> [f64; N];

    /// `dx/dt`.
    fn derivative(
        &self,
        input: &ObserverInput<'_, N>,
        x: &Self::State,
    ) -> Result<Self::State, ControlError>;

    /// `Some` if [`ObserverInput::qdd`] is used, with where it should come from.
    fn acceleration_source(&self) -> Option<AccelerationSource> {
        None
    }

    /// Fills the observer's diagnostic fields (`T̂`, `χ̂`, `ê` …).
    fn diagnose(&self, m: &Measurement<N>, x: &Self::State, d: &mut Diagnostics<N>);
}

/// No observer: `T̂ ≡ 0` (paper Case 3, "NFTSMC" without FASMDOB, Figs. 12–13).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoObserver;

impl<const N: usize> DisturbanceObserver<N> for NoObserver {
    type State = NoState;
    const NEEDS_NOMINAL: bool = false;

    fn name(&self) -> &'static str {
        "none"
    }
    fn initial_state(&self, _m: &Measurement<N>) -> NoState {
        NoState
    }
    #[inline]
    fn estimate(&self, _x: &NoState) -> [f64; N] {
        [0.0; N]
    }
    #[inline]
    fn derivative(
        &self,
        _input: &ObserverInput<'_, N>,
        _x: &NoState,
    ) -> Result<NoState, ControlError> {
        Ok(NoState)
    }
    fn diagnose(&self, _m: &Measurement<N>, _x: &NoState, _d: &mut Diagnostics<N>) {}
}

/// Test support shared by the observer modules.
#[cfg(test)]
pub(crate) mod test_support {
    use crate::controller::state::StateVector;

    /// One classical RK4 step of a 1-D toy plant `ẋ₂ = a(t, x₂, x)` together with an
    /// observer state `ẋ = k(t, x₂, x)`; `deriv` returns `(a, k)`.
    pub(crate) fn rk4_toy_step<X: StateVector>(
        deriv: &impl Fn(f64, f64, &X) -> (f64, X),
        t: f64,
        dt: f64,
        x2: &mut f64,
        x: &mut X,
    ) {
        let (a1, k1) = deriv(t, *x2, x);
        let mut s = *x;
        s.axpy(0.5 * dt, &k1);
        let (a2, k2) = deriv(t + 0.5 * dt, *x2 + 0.5 * dt * a1, &s);
        let mut s = *x;
        s.axpy(0.5 * dt, &k2);
        let (a3, k3) = deriv(t + 0.5 * dt, *x2 + 0.5 * dt * a2, &s);
        let mut s = *x;
        s.axpy(dt, &k3);
        let (a4, k4) = deriv(t + dt, *x2 + dt * a3, &s);
        *x2 += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        x.axpy(dt / 6.0, &k1);
        x.axpy(dt / 3.0, &k2);
        x.axpy(dt / 3.0, &k3);
        x.axpy(dt / 6.0, &k4);
    }
}
