//! Why a simulation stopped early: a typed error carrying the time and the state.

use fxt_control::{ControlError, SingularInertia};
use std::fmt;

/// Time and plant state where a run stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct StateReport {
    /// Simulated time (s) of the step or stage that failed.
    pub t: f64,
    /// Positions `q`.
    pub q: Vec<f64>,
    /// Velocities `q̇`.
    pub qd: Vec<f64>,
    /// Torque applied (or being computed) at that instant, if known.
    pub tau: Option<Vec<f64>>,
}

impl StateReport {
    /// Boxed report for arrays of the model's size (boxed to keep `SimError` small).
    pub fn boxed<const N: usize>(
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        tau: Option<&[f64; N]>,
    ) -> Box<Self> {
        Box::new(Self::new(t, q, qd, tau))
    }

    /// Report for arrays of the model's size.
    pub fn new<const N: usize>(
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        tau: Option<&[f64; N]>,
    ) -> Self {
        Self {
            t,
            q: q.to_vec(),
            qd: qd.to_vec(),
            tau: tau.map(|v| v.to_vec()),
        }
    }
}

fn vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.6e}")).collect();
    format!("[{}]", parts.join(", "))
}

impl fmt::Display for StateReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "t = {:.6} s, q = {}, qd = {}",
            self.t,
            vec(&self.q),
            vec(&self.qd)
        )?;
        if let Some(tau) = &self.tau {
            write!(f, ", tau = {}", vec(tau))?;
        }
        Ok(())
    }
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The controller could not produce a torque or a state derivative (singular `H₀`,
    /// a non-finite quantity, an undefined gain).
    #[error("controller failed at {at}: {source}")]
    Control {
        /// Where.
        at: Box<StateReport>,
        /// The controller's error.
        #[source]
        source: ControlError,
    },
    /// The plant's inertia `H(q)` is not positive definite.
    #[error("plant inertia is singular at {at}: {source}")]
    PlantSingular {
        /// Where.
        at: Box<StateReport>,
        /// The factorisation failure.
        #[source]
        source: SingularInertia,
    },
    /// The nominal model failed while evaluating the true lumped disturbance `T` (7).
    #[error("nominal model H0 is singular at {at}: {source}")]
    NominalSingular {
        /// Where.
        at: Box<StateReport>,
        /// The factorisation failure.
        #[source]
        source: SingularInertia,
    },
    /// The state left the allowed region or became NaN/∞, or the torque did: the run
    /// stops at the step where it happened, reporting the last state that passed the
    /// checks (all finite), not the one that failed.
    #[error("diverged at t = {failed_at:.6} s: {reason}; last finite state: {at}")]
    Diverged {
        /// The last state that passed the checks: the start of the failing step (for a
        /// torque out of bounds, the state the torque was computed at).
        at: Box<StateReport>,
        /// Simulated time (s) at which the bound was crossed (the end of the failing
        /// step; `at.t` for a torque).
        failed_at: f64,
        /// Which bound was violated, with the coordinate and its value.
        reason: String,
    },
    /// Invalid simulation settings (detected before the run starts).
    #[error("invalid simulation settings: {0}")]
    Config(String),
}

impl SimError {
    /// The time at which the run stopped (`None` for configuration errors).
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::Diverged { failed_at, .. } => Some(*failed_at),
            SimError::Control { at, .. }
            | SimError::PlantSingular { at, .. }
            | SimError::NominalSingular { at, .. } => Some(at.t),
            SimError::Config(_) => None,
        }
    }

    /// The state report, if the run had started (for [`SimError::Diverged`], the last
    /// finite state).
    pub fn report(&self) -> Option<&StateReport> {
        match self {
            SimError::Control { at, .. }
            | SimError::PlantSingular { at, .. }
            | SimError::NominalSingular { at, .. }
            | SimError::Diverged { at, .. } => Some(at.as_ref()),
            SimError::Config(_) => None,
        }
    }
}

impl StateReport {
    /// `true` when the time and every value are finite.
    pub fn is_finite(&self) -> bool {
        let tau = self.tau.iter().flatten();
        self.t.is_finite()
            && self
                .q
                .iter()
                .chain(&self.qd)
                .chain(tau)
                .all(|x| x.is_finite())
    }
}

impl SimError {
    /// `self`, failed inside the step from state `before` (finite, at its own time): if
    /// the failure's own state is not finite, the run reports it as
    /// [`SimError::Diverged`] from `before`, so that no report shows a non-finite state.
    pub fn within_step(self, before: StateReport) -> SimError {
        match self.report() {
            Some(r) if !r.is_finite() => SimError::Diverged {
                failed_at: r.t,
                reason: format!(
                    "a stage of the step from t = {:.6} s failed: {self}",
                    before.t
                ),
                at: Box::new(before),
            },
            _ => self,
        }
    }
}
