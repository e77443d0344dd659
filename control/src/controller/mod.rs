//! The interface between controllers and simulators.
//!
//! A [`Controller`] maps a [`Measurement`] `(t, q, q̇)`, a [`Reference`] `(q_d, q̇_d, q̈_d)` and
//! its internal state `x` to a torque, and gives `ẋ` so that a simulator can
//!
//! * **continuous mode:** integrate `x` together with the plant by RK4, calling
//!   [`Controller::torque`] and [`Controller::state_derivative`] at every stage, or
//! * **sampled mode (zero-order hold):** evaluate the torque at the sample instants, hold it,
//!   and advance `x` once per sample, e.g. by [`Controller::euler_update`].
//!
//! `state_derivative` receives the torque actually applied (after saturation, delay, ZOH …)
//! and the joint acceleration `q̈` seen by the observer (see [`AccelerationSource`]).
//!
//! Files: [`observer_based`] ([`ObserverBasedController`](crate::ObserverBasedController),
//! a tracking law plus a disturbance observer on a nominal model), [`presets`] (the paper's
//! controller and its baselines, ready-made) and [`state`] (controller states a simulator
//! integrates); the [`Controller`] trait and its inputs and outputs are here.

pub mod observer_based;
pub mod presets;
pub mod state;

use crate::controller::state::StateVector;
use crate::gains::GainError;
use crate::model::dynamics::SingularInertia;

/// Desired trajectory at one instant: `q_d`, `q̇_d`, `q̈_d` (paper (12), (17)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<const N: usize> {
    /// Desired position `q_d`.
    pub q: [f64; N],
    /// Desired velocity `q̇_d`.
    pub qd: [f64; N],
    /// Desired acceleration `q̈_d` (feed-forward in (17)).
    pub qdd: [f64; N],
}

impl<const N: usize> Reference<N> {
    /// A constant set-point `q_d` (zero velocity and acceleration).
    pub fn hold(q: [f64; N]) -> Self {
        Self {
            q,
            qd: [0.0; N],
            qdd: [0.0; N],
        }
    }
}

/// What the controller measures: time `t`, positions `q = x₁`, velocities `q̇ = x₂` (7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const N: usize> {
    /// Time `t` in seconds.
    pub t: f64,
    /// Joint (and base) positions `q`.
    pub q: [f64; N],
    /// Velocities `q̇`.
    pub qd: [f64; N],
}

/// Where the `q̈` passed to [`Controller::state_derivative`] should come from.
///
/// Only observers whose surface contains `dê/dt` need it — FASMDOB with
/// [`ObserverSurface::Derivative`](crate::observers::fasmdob::ObserverSurface::Derivative), the
/// reading of (9) under which Appendix (A2) `σ = T̂ − T` holds. The simulator reads
/// [`Controller::acceleration_source`] and supplies `q̈` accordingly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AccelerationSource {
    /// The plant's true acceleration at the same instant (what the paper's simulation must
    /// have used: (A2) needs `q̈` exactly). Not available on hardware.
    Plant,
    /// An estimate from measured velocities at the control rate: the simulator runs an
    /// [`AccelerationEstimator`](crate::observers::acceleration_estimator::AccelerationEstimator) with this cutoff on
    /// the sampled `q̇` and passes its output.
    Estimated {
        /// Cutoff frequency of the first-order low-pass, Hz (`∞` = raw difference).
        cutoff_hz: f64,
    },
}

/// Per-instant signals for plots; `None` where the controller has no such quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<const N: usize> {
    /// Tracking error `e = q − q_d` (12).
    pub e: [f64; N],
    /// Velocity error `ė = q̇ − q̇_d` (12).
    pub ed: [f64; N],
    /// Sliding variable: `s` of the NFTSM surface (13), or `s₁` of the FTC (46).
    pub s: Option<[f64; N]>,
    /// Conventional surface `s̃ = ė + K₁e + K₂sig^{b₁}(e) + K₃sig^{g₁}(e)` (after (14)).
    pub s_tilde: Option<[f64; N]>,
    /// `true` where `Ξ₁ᵢ` (14) uses its inner branch `H₁e + H₂Ψ sig^{g₂}(e)`.
    pub inner_branch: Option<[bool; N]>,
    /// Gain amplification `1/P(s)` of the arctan reaching law (18)–(19).
    pub reaching_gain: Option<[f64; N]>,
    /// Disturbance estimate `T̂` (10), or the FTDOB's estimate.
    pub t_hat: Option<[f64; N]>,
    /// Adaptive switching gain `χ̂` (11).
    pub chi_hat: Option<[f64; N]>,
    /// Observer velocity error `ê = φ − q̇` (8) (FTDOB: `q̇ − v̂`).
    pub e_hat: Option<[f64; N]>,
}

impl<const N: usize> Diagnostics<N> {
    /// Diagnostics with only the tracking errors filled in.
    pub fn new(e: [f64; N], ed: [f64; N]) -> Self {
        Self {
            e,
            ed,
            s: None,
            s_tilde: None,
            inner_branch: None,
            reaching_gain: None,
            t_hat: None,
            chi_hat: None,
            e_hat: None,
        }
    }
}

/// Why a controller could not produce a torque or a state derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlError {
    /// The nominal model's inertia `H₀` is not positive definite (forward dynamics in (8)).
    SingularInertia(SingularInertia),
    /// A computed quantity is NaN or infinite.
    NonFinite {
        /// Which quantity (e.g. `"torque"`, `"sliding variable s"`, `"t_hat"`).
        quantity: &'static str,
        /// Coordinate (or state element) index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A gain makes the law undefined.
    Gain(GainError),
}

impl From<SingularInertia> for ControlError {
    fn from(e: SingularInertia) -> Self {
        ControlError::SingularInertia(e)
    }
}

impl From<GainError> for ControlError {
    fn from(e: GainError) -> Self {
        ControlError::Gain(e)
    }
}

impl core::fmt::Display for ControlError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControlError::SingularInertia(e) => write!(f, "nominal model: {e}"),
            ControlError::NonFinite {
                quantity,
                index,
                value,
            } => write!(f, "{quantity}[{index}] is not finite ({value})"),
            ControlError::Gain(e) => write!(f, "{e}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ControlError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ControlError::SingularInertia(e) => Some(e),
            ControlError::Gain(e) => Some(e),
            ControlError::NonFinite { .. } => None,
        }
    }
}

/// `Err(NonFinite)` naming the first non-finite element of `v`.
#[inline]
pub(crate) fn check_finite<const N: usize>(
    quantity: &'static str,
    v: &[f64; N],
) -> Result<(), ControlError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(ControlError::NonFinite {
            quantity,
            index,
            value: v[index],
        }),
    }
}

/// Tracking errors `e = q − q_d`, `ė = q̇ − q̇_d` (12).
#[inline]
pub fn tracking_errors<const N: usize>(
    m: &Measurement<N>,
    r: &Reference<N>,
) -> ([f64; N], [f64; N]) {
    let mut e = [0.0; N];
    let mut ed = [0.0; N];
    for i in 0..N {
        e[i] = m.q[i] - r.q[i];
        ed[i] = m.qd[i] - r.qd[i];
    }
    (e, ed)
}

/// A torque controller with internal states, for a model with `N` coordinates.
pub trait Controller<const N: usize> {
    /// Internal states (observer states `φ`, `T̂`, `χ̂` …); [`NoState`](crate::NoState) if none.
    type State: StateVector;

    /// Short name for plots and logs.
    fn name(&self) -> &'static str {
        "controller"
    }

    /// States at the start of a run (e.g. `φ(0) = q̇(0)`, `T̂(0) = 0`, `s₁(0)` of (46)).
    fn initial_state(&self, m: &Measurement<N>, r: &Reference<N>) -> Self::State;

    /// Joint torque `τ` for the current measurement, reference and state.
    fn torque(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &Self::State,
    ) -> Result<[f64; N], ControlError>;

    /// `dx/dt`, given the torque actually applied and the joint acceleration seen by the
    /// observer (ignored unless [`Self::acceleration_source`] is `Some`).
    fn state_derivative(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &Self::State,
        tau: &[f64; N],
        qdd: &[f64; N],
    ) -> Result<Self::State, ControlError>;

    /// Signals for plots (`s`, `T̂`, `χ̂` …).
    fn diagnostics(&self, m: &Measurement<N>, r: &Reference<N>, x: &Self::State) -> Diagnostics<N>;

    /// The sliding variable alone (`Diagnostics::s`), for per-step monitoring; controllers
    /// that can compute it cheaper than all diagnostics override this.
    fn sliding_variable(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &Self::State,
    ) -> Option<[f64; N]> {
        self.diagnostics(m, r, x).s
    }

    /// Whether `state_derivative` uses its `qdd` argument, and where it should come from.
    fn acceleration_source(&self) -> Option<AccelerationSource> {
        None
    }

    /// Sampled mode: `x ← x + Δt · ẋ` with the held torque (explicit Euler over one sample).
    fn euler_update(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &mut Self::State,
        tau: &[f64; N],
        qdd: &[f64; N],
        dt: f64,
    ) -> Result<(), ControlError> {
        let dx = self.state_derivative(m, r, x, tau, qdd)?;
        x.axpy(dt, &dx);
        Ok(())
    }
}
