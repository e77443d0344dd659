//! Tracking laws: what error acceleration to command, before disturbance compensation.
//!
//! Every controller here has the computed-torque form of (17)+(20)=(21),
//!
//! ```text
//! τ = H₀ (q̈_d + u(e, ė, x) − T̂) + C₀ q̇ + g₀(q),
//! ```
//!
//! so that with the plant `q̈ = H₀⁻¹(τ − C₀q̇ − g₀) + T` (7) the error obeys
//! `ë = u + T − T̂`. A [`TrackingLaw`] supplies `u`; the disturbance observer supplies `T̂`
//! (see [`ObserverBasedController`](crate::ObserverBasedController)).
//!
//! The sliding-mode laws split further into a [`SlidingSurface`] `s(e, ė)` with
//! `ṡ = ë + D(e, ė)` and a [`ReachingLaw`] `ṡ = R(s)`; then `u = R(s) − D(e, ė)`, which
//! makes the closed loop `ṡ = R(s) + T − T̂` exactly.
//!
//! Files: [`nftsm_surface`] (the paper's surface (13)–(16) and its sliding equilibrium `e*`),
//! [`reaching_laws`] (the arctangent law (18)–(19) and a double-power law), [`ftc`] (the FTC
//! (46) baseline) and [`zuo_fxtntsmc`] (the FXTNTSMC \[37\] baseline in Zuo's form); the
//! traits and [`SlidingModeLaw`] are here.

pub mod ftc;
pub mod nftsm_surface;
pub mod reaching_laws;
pub mod zuo_fxtntsmc;

use crate::controller::state::{NoState, StateVector};
use crate::controller::{check_finite, ControlError, Diagnostics};

/// The error-acceleration command `u` of a computed-torque tracking law.
pub trait TrackingLaw<const N: usize> {
    /// Internal states of the law (e.g. `s₁(0)` of the FTC (46)).
    type State: StateVector;

    /// States at the start of a run, from the initial errors.
    fn initial_state(&self, e: &[f64; N], ed: &[f64; N]) -> Self::State;

    /// `u` such that the closed loop is `ë = u + T − T̂`.
    fn error_acceleration(
        &self,
        e: &[f64; N],
        ed: &[f64; N],
        x: &Self::State,
    ) -> Result<[f64; N], ControlError>;

    /// `dx/dt` of the law's own states (zero by default).
    fn state_derivative(&self, _e: &[f64; N], _ed: &[f64; N], _x: &Self::State) -> Self::State {
        Self::State::zero()
    }

    /// Fills the law's diagnostic fields (`s`, `s̃` …).
    fn diagnose(&self, e: &[f64; N], ed: &[f64; N], x: &Self::State, d: &mut Diagnostics<N>);

    /// The sliding variable alone (what a certificate's probe needs at every step); by
    /// default from [`Self::diagnose`].
    fn sliding_variable(&self, e: &[f64; N], ed: &[f64; N], x: &Self::State) -> Option<[f64; N]> {
        let mut d = Diagnostics::new(*e, *ed);
        self.diagnose(e, ed, x, &mut d);
        d.s
    }
}

/// A sliding variable `s(e, ė)` whose derivative is `ṡ = ë + D(e, ė)`.
pub trait SlidingSurface<const N: usize> {
    /// `(s, D)`.
    fn evaluate(&self, e: &[f64; N], ed: &[f64; N]) -> ([f64; N], [f64; N]);

    /// Fills surface diagnostics (at least `s`).
    fn diagnose(&self, e: &[f64; N], ed: &[f64; N], d: &mut Diagnostics<N>) {
        d.s = Some(self.evaluate(e, ed).0);
    }
}

/// A reaching law: the desired `ṡ = R(s)`.
pub trait ReachingLaw<const N: usize> {
    /// `R(s)`.
    fn rate(&self, s: &[f64; N]) -> [f64; N];

    /// Fills reaching-law diagnostics.
    fn diagnose(&self, _s: &[f64; N], _d: &mut Diagnostics<N>) {}
}

/// Surface + reaching law: `u = R(s) − D(e, ė)`, giving `ṡ = R(s) + T − T̂`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingModeLaw<S, R> {
    /// The sliding surface (e.g. NFTSM (13)).
    pub surface: S,
    /// The reaching law (e.g. arctan (18)).
    pub reaching: R,
}

impl<S, R> SlidingModeLaw<S, R> {
    /// Combines a surface and a reaching law.
    pub fn new(surface: S, reaching: R) -> Self {
        Self { surface, reaching }
    }
}

impl<const N: usize, S: SlidingSurface<N>, R: ReachingLaw<N>> TrackingLaw<N>
    for SlidingModeLaw<S, R>
{
    type State = NoState;

    fn initial_state(&self, _e: &[f64; N], _ed: &[f64; N]) -> NoState {
        NoState
    }

    #[inline]
    fn error_acceleration(
        &self,
        e: &[f64; N],
        ed: &[f64; N],
        _x: &NoState,
    ) -> Result<[f64; N], ControlError> {
        let (s, drift) = self.surface.evaluate(e, ed);
        check_finite("sliding variable s", &s)?;
        check_finite("surface drift D(e, ė)", &drift)?;
        let r = self.reaching.rate(&s);
        check_finite("reaching law R(s)", &r)?;
        let mut u = [0.0; N];
        for i in 0..N {
            u[i] = r[i] - drift[i];
        }
        Ok(u)
    }

    fn sliding_variable(&self, e: &[f64; N], ed: &[f64; N], _x: &NoState) -> Option<[f64; N]> {
        Some(self.surface.evaluate(e, ed).0)
    }

    fn diagnose(&self, e: &[f64; N], ed: &[f64; N], _x: &NoState, d: &mut Diagnostics<N>) {
        self.surface.diagnose(e, ed, d);
        let s = match d.s {
            Some(s) => s,
            None => self.surface.evaluate(e, ed).0,
        };
        self.reaching.diagnose(&s, d);
    }
}
