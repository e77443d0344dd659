//! Closed-loop simulation of a generated plant under a `fxt-control` controller.
//!
//! ```text
//! plant:      H(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d(t)                     (1)
//! controller: τ = controller.torque(t, q, q̇, q_d(t), x),  ẋ = controller.state_derivative(…)
//! ```
//!
//! The simulator is generic over the plant `P: Dynamics<N>`, the controller
//! `C: Controller<N>`, the reference `R: Fn(t) -> Reference<N>` and the disturbance
//! `D: Fn(t) -> [f64; N]`, so everything is monomorphised; the inner step allocates
//! nothing (samples are pushed to a `Vec` only at the recording rate).
//!
//! # Modes
//!
//! * **Continuous** ([`ControlMode::Continuous`]): plant and controller states are one ODE
//!   `y = (q, q̇, x)`, integrated by fixed-step RK4 ([`Integrator::Rk4`]) or adaptive
//!   Dormand–Prince 5(4) ([`Integrator::Dopri5`]); the controller is evaluated at every
//!   stage and the observer gets the plant's `q̈` of that stage
//!   ([`AccelerationSource::Plant`]).
//! * **Sampled** ([`ControlMode::Sampled`]): at `t_k = k/rate` the controller computes
//!   `τ_k`, which is held (zero-order hold) while the plant alone is integrated over the
//!   sample (RK4 substeps of `dt`, which must divide the sample period, or DOPRI5, for
//!   which the held-torque plant is smooth); the controller state is advanced once per
//!   sample by [`Controller::euler_update`]. The observer's `q̈` is the plant's at `t_k`
//!   (`Plant`) or the output of an [`AccelerationEstimator`] fed with the sampled `q̇`
//!   (`Estimated { cutoff_hz }`).
//!
//! **Adaptive stepping and sliding modes.** The controllers contain `sgn(σ)` (FASMDOB
//! (10)) and, for Table 2, `sig^ν` with `ν < 1`, whose right-hand side is not Lipschitz at
//! the switching manifold, so DOPRI5's error estimate is not asymptotically correct there.
//! The integrator handles this by rejecting steps (PI controller, Hairer–Wanner β = 0.04);
//! a step that still fails at `h_min` is accepted and counted in [`RunStats::forced`], and
//! a trial step whose stages fail (non-finite values) is retried with a smaller step unless
//! already at `h_min`, so the run always progresses. Measured on Case 1 (continuous, Table 2,
//! `rtol = 1e-6`, `atol = 1e-9`): 46 198 accepted steps, 2 279 rejected, 0 forced, metrics
//! equal to RK4 at `dt = 1e-4` to three or four digits (`docs/paper-reproduction.md`). The adaptive
//! gain `χ̂` of (11) settles near `|σ|/k₁ ≈ 10⁻⁴`, so the discontinuous term is tiny in this
//! problem; with a large fixed switching gain (Fig. 7 baseline) expect many more rejections.
//! In sampled mode the held torque makes each sample interval smooth for DOPRI5.
//!
//! # The lumped disturbance `T`
//!
//! The estimation-error metrics compare `T̂` with the exact lumped disturbance of (7),
//! `T = H₀⁻¹(d − ΔH q̈ − ΔC q̇)`. With `ΔH = H − H₀`, `ΔC = C − C₀` and the plant's
//! `H q̈ + C q̇ = τ + d` this is identically `T = q̈ − H₀⁻¹(τ − C₀q̇ − g₀)`, which is what
//! is computed: the plant's `q̈` at the sample minus the nominal model's
//! `forward_dynamics(q, q̇, τ)` for the applied torque (test:
//! `lumped_disturbance_matches_definition`).
//!
//! # Divergence
//!
//! After every step (sample) the state must be finite and within [`DivergenceBounds`],
//! and the applied torque within its bound; controller failures (`ControlError`: singular
//! `H₀`, non-finite values), a singular plant inertia, or a singular nominal model stop
//! the run with a [`SimError`] carrying the time and the state. Nothing panics.

mod actuation;
mod coarse;
mod config;
pub mod error;
mod loops;
pub mod metrics;
mod monitor;
pub mod ode;
pub mod series;

pub use config::{
    Actuators, ControlMode, DivergenceBounds, Integrator, Sensors, SimConfig, MAX_STEPS,
};
pub use error::{SimError, StateReport};
pub use metrics::{
    CoarseGuard, MetricWindows, Metrics, MetricsAccumulator, ProbeConfig, ProbeResult, RateMeter,
    ScaleMeasure,
};
pub use ode::{Dopri5Options, OdeState};
pub use series::{Record, TimeSeries};

use actuation::Actuation;
use coarse::{Checkpoint, CoarseStride};
use fxt_control::{
    AccelerationEstimator, AccelerationSource, Controller, Dynamics, Measurement, NoState,
    Reference, StateVector,
};
use monitor::Monitor;
use ode::{dopri5_trial, next_step, rk4_step, Dopri5Stats};
use std::cell::Cell;
use std::time::{Duration, Instant};

/// Plant and controller states integrated together (continuous mode).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimState<const N: usize, X> {
    /// Positions `q`.
    pub q: [f64; N],
    /// Velocities `q̇`.
    pub qd: [f64; N],
    /// Controller states.
    pub x: X,
}

impl<const N: usize, X: StateVector> OdeState for SimState<N, X> {
    #[inline]
    fn axpy(&mut self, a: f64, o: &Self) {
        for i in 0..N {
            self.q[i] += a * o.q[i];
            self.qd[i] += a * o.qd[i];
        }
        self.x.axpy(a, &o.x);
    }
    fn dim(&self) -> usize {
        2 * N + X::LEN
    }
    fn component(&self, i: usize) -> f64 {
        if i < N {
            self.q[i]
        } else if i < 2 * N {
            self.qd[i - N]
        } else {
            self.x.get(i - 2 * N)
        }
    }
}

/// The closed loop: plant, the nominal model used to evaluate `T`, controller, reference
/// and disturbance.
pub struct ClosedLoop<'a, P, NM, C, R, D> {
    /// True model (integrated).
    pub plant: &'a P,
    /// Nominal model `H₀`, `C₀` (the controller's); only used to evaluate the exact `T`.
    pub nominal: &'a NM,
    /// The controller.
    pub controller: &'a C,
    /// Reference trajectory `t ↦ (q_d, q̇_d, q̈_d)`.
    pub reference: &'a R,
    /// External disturbance `t ↦ d(t)` added to the torque (1).
    pub disturbance: &'a D,
}

/// Counters and wall time of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RunStats {
    /// Accepted integrator steps (plant substeps in sampled mode).
    pub steps: usize,
    /// Rejected trial steps (DOPRI5).
    pub rejected: usize,
    /// Steps accepted at `h_min` above tolerance (DOPRI5).
    pub forced: usize,
    /// Right-hand-side evaluations (controller+plant in continuous mode, plant only in
    /// sampled mode).
    pub rhs_evaluations: usize,
    /// Controller samples (sampled mode).
    pub control_samples: usize,
    /// Time from which the result kept coarse steps ([`SimConfig::settled_dt`]; `None`:
    /// every step of the result is the fine step, as without `settled_dt`).
    pub coarse_from: Option<f64>,
    /// Wall-clock time of the run.
    #[serde(serialize_with = "ser_secs")]
    pub wall_time: Duration,
}

fn ser_secs<S: serde::Serializer>(d: &Duration, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(d.as_secs_f64())
}

/// What a run produces.
#[derive(Clone, Debug)]
pub struct SimOutput<const N: usize> {
    /// Recorded samples (empty if `record_interval` is `None`).
    pub records: Vec<Record<N>>,
    /// Figures of merit.
    pub metrics: Metrics,
    /// Counters.
    pub stats: RunStats,
    /// Final `(q, q̇)`.
    pub final_state: ([f64; N], [f64; N]),
}

/// Initial plant state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialState<const N: usize> {
    /// `q(0)`.
    pub q: [f64; N],
    /// `q̇(0)`.
    pub qd: [f64; N],
}

/// Indices of `T̂ᵢ` in the controller state (elements labelled `t_hat`), if it has them.
fn t_hat_indices<const N: usize, X: StateVector>() -> Option<[usize; N]> {
    let mut idx = [usize::MAX; N];
    for i in 0..X::LEN {
        let l = X::label(i);
        if l.name == "t_hat" && l.index < N {
            idx[l.index] = i;
        }
    }
    idx.iter().all(|&i| i != usize::MAX).then_some(idx)
}

struct Stage<const N: usize> {
    reference: Reference<N>,
    /// Applied torque `sat(τ)` (what the plant and the observer get).
    tau: [f64; N],
    /// The law's commanded torque `τ`.
    tau_cmd: [f64; N],
    qdd: [f64; N],
}

/// Reference and disturbance at the last two distinct times: RK4 evaluates stages 2 and 3
/// at the same `t + h/2`, and stage 4 at the next step's `t` (the step is computed as
/// `t_next − t`, exact by Sterbenz's lemma, so the times agree bit for bit).
struct Signals<const N: usize> {
    slots: [(f64, Reference<N>, [f64; N]); 2],
    next: usize,
}

impl<const N: usize> Signals<N> {
    fn new() -> Self {
        let r = Reference {
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        };
        Self {
            slots: [(f64::NAN, r, [0.0; N]); 2],
            next: 0,
        }
    }

    #[inline]
    fn at<R, D>(&mut self, t: f64, reference: &R, disturbance: &D) -> (Reference<N>, [f64; N])
    where
        R: Fn(f64) -> Reference<N>,
        D: Fn(f64) -> [f64; N],
    {
        for s in &self.slots {
            if s.0 == t {
                return (s.1, s.2);
            }
        }
        let (r, d) = (reference(t), disturbance(t));
        self.slots[self.next] = (t, r, d);
        self.next ^= 1;
        (r, d)
    }
}

/// Simulates the closed loop from `init` under `cfg`.
pub fn simulate<const N: usize, P, NM, C, R, D>(
    cl: &ClosedLoop<'_, P, NM, C, R, D>,
    init: &InitialState<N>,
    cfg: &SimConfig,
) -> Result<SimOutput<N>, SimError>
where
    P: Dynamics<N>,
    NM: Dynamics<N>,
    C: Controller<N>,
    R: Fn(f64) -> Reference<N>,
    D: Fn(f64) -> [f64; N],
{
    cfg.validate()?;
    if let Some(p) = &cfg.probe {
        p.validate(N).map_err(SimError::Config)?;
    }
    if let Some((i, v)) = init
        .q
        .iter()
        .chain(init.qd.iter())
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(SimError::Config(format!(
            "initial state element {i} is not finite ({v})"
        )));
    }
    let start = Instant::now();
    let mut out = match cfg.mode {
        ControlMode::Continuous => {
            if let Some(AccelerationSource::Estimated { .. }) = cl.controller.acceleration_source()
            {
                return Err(SimError::Config(
                    "the controller's observer asks for an estimated acceleration, which needs \
                     sampled mode (mode = \"sampled\"); continuous mode supplies the plant's q̈"
                        .into(),
                ));
            }
            match cfg.integrator {
                Integrator::Rk4 { dt } => cl.continuous_rk4(init, cfg, dt)?,
                Integrator::Dopri5(o) => cl.continuous_dopri5(init, cfg, &o)?,
            }
        }
        ControlMode::Sampled { rate_hz } => cl.sampled(init, cfg, rate_hz)?,
    };
    out.stats.wall_time = start.elapsed();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::CoarseStride;

    /// Steps `s` on the fine grid from `k` to `to`, inside the regions or not.
    fn fine(s: &mut CoarseStride, k: &mut usize, to: usize, inside: bool) {
        while *k < to {
            *k += 1;
            s.advanced(1, *k, inside);
        }
    }

    /// Coarse steps wait for the dwell, and an exit that the fine re-run repeats (the
    /// transient's) keeps the step.
    #[test]
    fn an_exit_the_fine_steps_repeat_keeps_the_step() {
        let mut s = CoarseStride::new(10);
        let mut k = 0;
        fine(&mut s, &mut k, 99, true);
        assert!(!s.coarse(), "dwell of 10 coarse steps = 100 fine steps");
        fine(&mut s, &mut k, 100, true);
        assert!(s.coarse());
        // Coarse from 100, exit seen at 140: back to 100 on trial, no coarse step meanwhile.
        s.rolled_back(100, 140);
        assert!(!s.coarse());
        k = 100;
        fine(&mut s, &mut k, 130, true);
        fine(&mut s, &mut k, 131, false); // the fine steps leave too
        assert_eq!(s.current(), 10);
        fine(&mut s, &mut k, 231, true);
        assert!(s.coarse());
    }

    /// An exit that the fine re-run does not repeat halves the step, down to dt; a long
    /// coarse stretch is halved at once without a trial.
    #[test]
    fn an_exit_the_fine_steps_do_not_repeat_halves_the_step() {
        let mut s = CoarseStride::new(10);
        let mut k = 100;
        s.calm = 100;
        s.rolled_back(100, 140);
        fine(&mut s, &mut k, 140, true);
        assert_eq!(s.current(), 5);
        assert!(!s.coarse(), "a new dwell after the trial");
        s.rolled_back(200, 200 + 5 * CoarseStride::TRIAL + 1);
        assert_eq!(s.current(), 2);
        for _ in 0..3 {
            s.rolled_back(0, 1);
            let mut k = 0;
            fine(&mut s, &mut k, 1, true);
        }
        assert_eq!(s.current(), 1);
        s.calm = 1000;
        assert!(!s.coarse(), "stride 1 never steps coarse");
    }
}
