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

pub mod error;
pub mod metrics;
pub mod ode;
pub mod series;

pub use error::{SimError, StateReport};
pub use metrics::{
    CoarseGuard, MetricWindows, Metrics, MetricsAccumulator, ProbeConfig, ProbeResult, RateMeter,
};
pub use ode::{Dopri5Options, OdeState};
pub use series::{Record, TimeSeries};

use fxt_control::{
    AccelerationEstimator, AccelerationSource, Controller, Dynamics, Measurement, NoState,
    Reference, StateVector,
};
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

/// How the ODE is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with a fixed step `dt` (s).
    Rk4 {
        /// Step (s).
        dt: f64,
    },
    /// Adaptive Dormand–Prince 5(4).
    Dopri5(Dopri5Options),
}

/// Continuous controller, or sampled with zero-order hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlMode {
    /// Controller evaluated at every integrator stage.
    Continuous,
    /// Controller at `rate_hz`, torque held between samples.
    Sampled {
        /// Control rate (Hz), e.g. 1000.
        rate_hz: f64,
    },
}

/// Limits beyond which a run is declared divergent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceBounds {
    /// Max `|qᵢ|` (rad or m).
    pub max_abs_q: f64,
    /// Max `|q̇ᵢ|` (rad/s or m/s).
    pub max_abs_qd: f64,
    /// Max `|τᵢ|` (N·m or N).
    pub max_abs_tau: f64,
}

impl Default for DivergenceBounds {
    /// `|q| ≤ 1e6`, `|q̇| ≤ 1e6`, `|τ| ≤ 1e12`: far beyond any motion a controller can
    /// mean, so only a genuinely unstable run trips them. (Fixed-time gains started from
    /// the far corners of a joint range legitimately command torques of 10⁶ N·m on the
    /// paper's robot; a torque limit is a requirement, not a divergence.)
    fn default() -> Self {
        Self {
            max_abs_q: 1e6,
            max_abs_qd: 1e6,
            max_abs_tau: 1e12,
        }
    }
}

/// Run settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfig {
    /// Simulated time (s).
    pub duration: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Continuous or sampled control.
    pub mode: ControlMode,
    /// Recording interval of the time series (s); `None` = metrics only.
    pub record_interval: Option<f64>,
    /// Metric windows and thresholds.
    pub windows: MetricWindows,
    /// Divergence limits.
    pub bounds: DivergenceBounds,
    /// What a certificate measures (off by default).
    pub probe: Option<ProbeConfig>,
    /// RK4 step once the probe has found every `|σᵢ|` and `|sᵢ|` in its region for ten
    /// such steps (continuous RK4 with a probe only; a coordinate that leaves its region
    /// during coarse steps, or a limit of the probe's [`CoarseGuard`] crossed, rolls the run
    /// back to where they began, to go on at `dt` or with half the step: `CoarseStride`;
    /// [`RunStats::coarse_from`] says whether the result kept coarse steps). Decision and
    /// reason: the step is set by the stiff reaching transient from far initial states
    /// (at the corners of the paper robot's joint range a step of `5·10⁻⁴` s diverges);
    /// in the regions the loop is slow and `10⁻³` s reproduces the measured times, which
    /// all fall in the fine part (`certify::sweep` documents the comparison).
    pub settled_dt: Option<f64>,
}

impl Default for SimConfig {
    /// The paper's Case 1 settings: 30 s, RK4 at `dt = 1e-4`, continuous, recording at 1 ms.
    fn default() -> Self {
        Self {
            duration: 30.0,
            integrator: Integrator::Rk4 { dt: 1e-4 },
            mode: ControlMode::Continuous,
            record_interval: Some(1e-3),
            windows: MetricWindows::default(),
            bounds: DivergenceBounds::default(),
            probe: None,
            settled_dt: None,
        }
    }
}

impl SimConfig {
    /// `Err` naming the first invalid setting.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |s: String| Err(SimError::Config(s));
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad(format!(
                "duration = {} must be finite and > 0",
                self.duration
            ));
        }
        match self.integrator {
            Integrator::Rk4 { dt } => {
                if !(dt.is_finite() && dt > 0.0 && dt <= self.duration) {
                    return bad(format!("dt = {dt} must be finite, > 0 and <= duration"));
                }
            }
            Integrator::Dopri5(o) => o.validate().map_err(SimError::Config)?,
        }
        if let ControlMode::Sampled { rate_hz } = self.mode {
            if !(rate_hz.is_finite() && rate_hz > 0.0) {
                return bad(format!("rate_hz = {rate_hz} must be finite and > 0"));
            }
            let ts = 1.0 / rate_hz;
            if ts > self.duration {
                return bad(format!(
                    "sample period 1/rate_hz = {ts} exceeds duration {}",
                    self.duration
                ));
            }
            if let Integrator::Rk4 { dt } = self.integrator {
                let n = (ts / dt).round();
                if n < 1.0 || ((n * dt - ts) / ts).abs() > 1e-9 {
                    return bad(format!(
                        "dt = {dt} must divide the sample period 1/rate_hz = {ts}"
                    ));
                }
            }
        }
        if let Some(r) = self.record_interval {
            if !(r.is_finite() && r > 0.0) {
                return bad(format!("record_interval = {r} must be finite and > 0"));
            }
        }
        if let (Some(h), Integrator::Rk4 { dt }) = (self.settled_dt, self.integrator) {
            if !(h.is_finite() && h >= dt) {
                return bad(format!("settled_dt = {h} must be finite and >= dt = {dt}"));
            }
        }

        let b = &self.bounds;
        for (name, v) in [
            ("max_abs_q", b.max_abs_q),
            ("max_abs_qd", b.max_abs_qd),
            ("max_abs_tau", b.max_abs_tau),
        ] {
            if v.is_nan() || v <= 0.0 {
                return bad(format!("{name} = {v} must be > 0"));
            }
        }
        Ok(())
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
    tau: [f64; N],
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

/// The settled-phase step of [`SimConfig::settled_dt`], in fine steps `dt`.
///
/// Coarse steps start once every coordinate has stayed inside its observer and reaching
/// regions for [`Self::DWELL`] coarse steps' worth of time: right at the entry the
/// transient may still be too fast for the coarse step. A coordinate that leaves a region
/// during coarse steps (or a [`CoarseGuard`] limit crossed) rolls the run back to where
/// they began, and the coarse step is put on trial: the stretch up to the exit is re-run at
/// `dt`. If the fine steps leave the regions too, the exit was the transient's, not the
/// coarse step's, and the step stays; if they do not, the step is halved for the rest of
/// the run, down to `dt`. A stretch longer than [`Self::TRIAL`] coarse steps is not
/// re-run on trial (that would cost up to a fine run): the step is halved at once.
///
/// Decisions and reasons. (1) The trial: on SPART's 7-DOF arm with synthesized gains, the
/// exits all came 0.1–0.3 s into the run at the same time whatever the step, i.e. from the
/// transient; halving on every exit left two runs in three at half the step or less and
/// one in fourteen at `dt` for the whole horizon. (2) The step does not grow back after it
/// was halved: regrowth re-tried an unstable step every 0.1 s and each try's transient
/// raised the premise's measured rate (64 runs: 19 false premise violations instead of 5,
/// and 70 % more time).
#[derive(Clone, Copy, Debug)]
struct CoarseStride {
    /// `settled_dt / dt`.
    max: usize,
    /// The coarse step now (1: fine steps).
    current: usize,
    /// Fine steps taken inside every region since the last exit or rollback.
    calm: usize,
    /// On trial after a rollback: the fine-grid index of the exit being re-run at `dt`.
    trial_until: Option<usize>,
}

impl CoarseStride {
    /// The stride of a fixed-step run on grid `dt`: `settled_dt / dt` fine steps per
    /// coarse step (1 without coarse stepping).
    fn for_grid(cfg: &SimConfig, dt: f64) -> Self {
        Self::new(
            cfg.settled_dt
                .map_or(1, |h| ((h / dt).round() as usize).max(1)),
        )
    }

    /// Time inside the regions before coarse steps start, in units of `settled_dt`.
    const DWELL: usize = 10;
    /// The longest coarse stretch re-run at `dt` on trial, in coarse steps.
    const TRIAL: usize = 100;

    fn new(max: usize) -> Self {
        Self {
            max,
            current: max,
            calm: 0,
            trial_until: None,
        }
    }

    fn current(&self) -> usize {
        self.current
    }

    /// Whether the next step may be coarse (the caller adds: every coordinate inside).
    fn coarse(&self) -> bool {
        self.current > 1 && self.trial_until.is_none() && self.calm >= Self::DWELL * self.max
    }

    /// Records `n` fine steps taken, reaching fine-grid index `k` inside every region (and
    /// within the guard) or not.
    fn advanced(&mut self, n: usize, k: usize, inside: bool) {
        self.calm = if inside { self.calm + n } else { 0 };
        match self.trial_until {
            // The fine steps left too: the exit was the transient's; the step stays.
            Some(_) if !inside => self.trial_until = None,
            // The fine steps passed the exit inside: the coarse step caused it.
            Some(until) if k >= until => {
                self.trial_until = None;
                self.halve();
            }
            _ => {}
        }
    }

    /// After a rollback from fine-grid index `exit` to `from`: the trial, or half the step.
    fn rolled_back(&mut self, from: usize, exit: usize) {
        self.calm = 0;
        if exit - from <= Self::TRIAL * self.current {
            self.trial_until = Some(exit);
        } else {
            self.halve();
        }
    }

    fn halve(&mut self) {
        self.current = (self.current / 2).max(1);
    }
}

/// Where coarse stepping began ([`SimConfig::settled_dt`]): the fine-grid index, the
/// state and the monitor's bookkeeping.
struct Checkpoint<const N: usize, X> {
    k: usize,
    y: SimState<N, X>,
    acc: MetricsAccumulator<N>,
    records: usize,
    next_record: f64,
}

/// The run's bookkeeping: metrics, recording, and the checks that stop it.
struct Monitor<'c, 'a, const N: usize, P, NM, C: Controller<N>, R, D> {
    cl: &'c ClosedLoop<'a, P, NM, C, R, D>,
    cfg: &'c SimConfig,
    acc: MetricsAccumulator<N>,
    records: Vec<Record<N>>,
    next_record: f64,
    t_hat_idx: Option<[usize; N]>,
}

impl<'c, 'a, const N: usize, P, NM, C, R, D> Monitor<'c, 'a, N, P, NM, C, R, D>
where
    P: Dynamics<N>,
    NM: Dynamics<N>,
    C: Controller<N>,
    R: Fn(f64) -> Reference<N>,
    D: Fn(f64) -> [f64; N],
{
    /// A checkpoint at fine-grid index `k` and state `y`, to roll coarse steps back to.
    fn checkpoint(&self, k: usize, y: SimState<N, C::State>) -> Checkpoint<N, C::State> {
        Checkpoint {
            k,
            y,
            acc: self.acc.clone(),
            records: self.records.len(),
            next_record: self.next_record,
        }
    }

    /// Rolls the bookkeeping back to checkpoint `c`; returns its grid index and state.
    fn restore(&mut self, c: Checkpoint<N, C::State>) -> (usize, SimState<N, C::State>) {
        (self.acc, self.next_record) = (c.acc, c.next_record);
        self.records.truncate(c.records);
        (c.k, c.y)
    }

    fn new(cl: &'c ClosedLoop<'a, P, NM, C, R, D>, cfg: &'c SimConfig) -> Self {
        let cap = cfg
            .record_interval
            .map(|r| {
                ((cfg.duration / r) as usize)
                    .saturating_add(2)
                    .min(10_000_000)
            })
            .unwrap_or(0);
        Self {
            cl,
            cfg,
            acc: MetricsAccumulator::with_probe(cfg.windows, cfg.probe.clone()),
            records: Vec::with_capacity(cap),
            next_record: 0.0,
            t_hat_idx: t_hat_indices::<N, C::State>(),
        }
    }

    /// The run's output, ending in state `y`.
    fn finish<X>(self, stats: RunStats, y: &SimState<N, X>) -> SimOutput<N> {
        SimOutput {
            metrics: self.acc.finish(),
            records: self.records,
            stats,
            final_state: (y.q, y.qd),
        }
    }

    /// Observes the sample `(t, q, q̇, x)` with applied torque `τ` and plant `q̈`,
    /// weighted by the following step `w`.
    #[inline]
    fn sample(
        &mut self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        x: &C::State,
        st: &Stage<N>,
        w: f64,
    ) -> Result<(), SimError> {
        let tau = &st.tau;
        if let Some((i, v)) = tau
            .iter()
            .enumerate()
            .find(|(_, v)| v.is_nan() || v.abs() > self.cfg.bounds.max_abs_tau)
        {
            return Err(SimError::Diverged {
                at: StateReport::boxed(t, q, qd, Some(tau)),
                reason: format!(
                    "|tau[{i}]| = {v:e} exceeds max_abs_tau = {:e}",
                    self.cfg.bounds.max_abs_tau
                ),
            });
        }
        let f0 = self
            .cl
            .nominal
            .forward_dynamics(q, qd, tau)
            .map_err(|source| SimError::NominalSingular {
                at: StateReport::boxed(t, q, qd, Some(tau)),
                source,
            })?;
        let mut t_true = [0.0; N];
        for i in 0..N {
            t_true[i] = st.qdd[i] - f0[i];
        }
        let r = st.reference;
        let mut e = [0.0; N];
        for i in 0..N {
            e[i] = q[i] - r.q[i];
        }
        let est = self.t_hat_idx.map(|idx| {
            let mut v = [0.0; N];
            for i in 0..N {
                v[i] = t_true[i] - x.get(idx[i]);
            }
            v
        });
        self.acc.push(t, &e, tau, est.as_ref(), w);
        if self.acc.probe_wants_s() {
            let m = Measurement { t, q: *q, qd: *qd };
            let s = self.cl.controller.sliding_variable(&m, &r, x);
            let sample = metrics::ProbeSample {
                e: &e,
                tau,
                t_true: &t_true,
                est_err: est.as_ref(),
                s: s.as_ref(),
            };
            self.acc.push_probe(t, &sample, w);
        }
        if let Some(interval) = self.cfg.record_interval {
            if t >= self.next_record - 1e-9 * interval {
                let m = Measurement { t, q: *q, qd: *qd };
                self.records.push(Record {
                    t,
                    q: *q,
                    qd: *qd,
                    reference: r,
                    tau: *tau,
                    d: (self.cl.disturbance)(t),
                    qdd: st.qdd,
                    t_true,
                    diag: self.cl.controller.diagnostics(&m, &r, x),
                });
                self.next_record = ((t / interval + 1e-9).floor() + 1.0) * interval;
            }
        }
        Ok(())
    }

    /// The state after a step must be finite and bounded.
    #[inline]
    fn check(
        &self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        x: Option<&C::State>,
    ) -> Result<(), SimError> {
        let b = &self.cfg.bounds;
        let fail = |reason: String| {
            Err(SimError::Diverged {
                at: StateReport::boxed(t, q, qd, None),
                reason,
            })
        };
        for i in 0..N {
            if q[i].is_nan() || q[i].abs() > b.max_abs_q {
                return fail(format!(
                    "|q[{i}]| = {:e} exceeds max_abs_q = {:e} (or is NaN)",
                    q[i], b.max_abs_q
                ));
            }
            if qd[i].is_nan() || qd[i].abs() > b.max_abs_qd {
                return fail(format!(
                    "|qd[{i}]| = {:e} exceeds max_abs_qd = {:e} (or is NaN)",
                    qd[i], b.max_abs_qd
                ));
            }
        }
        if let Some(x) = x {
            if !x.is_finite() {
                if let Some((i, v)) = x.first_non_finite() {
                    let l = C::State::label(i);
                    return fail(format!(
                        "controller state {}[{}] is not finite ({v})",
                        l.name, l.index
                    ));
                }
            }
        }
        Ok(())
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

/// The integration loops, with the bounds of [`simulate`] stated once.
impl<const N: usize, P, NM, C, R, D> ClosedLoop<'_, P, NM, C, R, D>
where
    P: Dynamics<N>,
    NM: Dynamics<N>,
    C: Controller<N>,
    R: Fn(f64) -> Reference<N>,
    D: Fn(f64) -> [f64; N],
{
    /// The controller's torque at `m` (a failure is reported with the state).
    #[inline]
    fn torque(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &C::State,
    ) -> Result<[f64; N], SimError> {
        self.controller
            .torque(m, r, x)
            .map_err(|source| SimError::Control {
                at: StateReport::boxed(m.t, &m.q, &m.qd, None),
                source,
            })
    }

    /// The plant's `q̈` under `τ + d` (a singular plant is reported with the state).
    #[inline]
    fn plant_acceleration(
        &self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        d: &[f64; N],
    ) -> Result<[f64; N], SimError> {
        let u: [f64; N] = core::array::from_fn(|i| tau[i] + d[i]);
        self.plant
            .forward_dynamics(q, qd, &u)
            .map_err(|source| SimError::PlantSingular {
                at: StateReport::boxed(t, q, qd, Some(tau)),
                source,
            })
    }

    /// Controller torque, plant acceleration and controller-state derivative at `(t, y)`.
    #[inline]
    fn rhs(
        &self,
        sig: &mut Signals<N>,
        t: f64,
        y: &SimState<N, C::State>,
    ) -> Result<(SimState<N, C::State>, Stage<N>), SimError> {
        let m = Measurement {
            t,
            q: y.q,
            qd: y.qd,
        };
        let (r, d) = sig.at(t, self.reference, self.disturbance);
        let tau = self.torque(&m, &r, &y.x)?;
        let qdd = self.plant_acceleration(t, &y.q, &y.qd, &tau, &d)?;
        let dx = self
            .controller
            .state_derivative(&m, &r, &y.x, &tau, &qdd)
            .map_err(|source| SimError::Control {
                at: StateReport::boxed(t, &y.q, &y.qd, Some(&tau)),
                source,
            })?;
        Ok((
            SimState {
                q: y.qd,
                qd: qdd,
                x: dx,
            },
            Stage {
                reference: r,
                tau,
                qdd,
            },
        ))
    }

    fn continuous_rk4(
        &self,
        init: &InitialState<N>,
        cfg: &SimConfig,
        dt: f64,
    ) -> Result<SimOutput<N>, SimError> {
        let mut mon = Monitor::new(self, cfg);
        let mut y = initial_sim_state(self.controller, init, &(self.reference)(0.0));
        let fine_steps = (cfg.duration / dt).round().max(1.0) as usize;
        let mut evals = 0usize;
        let mut steps = 0usize;
        let mut sig = Signals::new();
        let mut k = 0usize; // position on the fine grid t = k·dt
        let mut stride = CoarseStride::for_grid(cfg, dt);
        let mut checkpoint: Option<Checkpoint<N, C::State>> = None;
        loop {
            let t = k as f64 * dt;
            if k >= fine_steps {
                // The end state, sampled here so that a limit it crosses still rolls the
                // coarse steps back.
                let (_, st) = self.rhs(&mut sig, t, &y)?;
                mon.sample(t, &y.q, &y.qd, &y.x, &st, 0.0)?;
            }
            let coarse_ok = mon.acc.probe_coarse_ok();
            if !coarse_ok {
                if let Some(c) = checkpoint.take() {
                    stride.rolled_back(c.k, k);
                    (k, y) = mon.restore(c);
                    continue;
                }
            }
            if k >= fine_steps {
                break;
            }
            let coarse = coarse_ok && stride.coarse();
            if coarse && checkpoint.is_none() {
                checkpoint = Some(mon.checkpoint(k, y));
            }
            // Coarse steps are whole multiples of dt, so the grid stays k·dt and stage 4
            // lands on the next grid time exactly (h = t_next − t). They go on to the first
            // coarse grid time at or after the horizon (less than `settled_dt` past it): a
            // shorter last step changes the discretised sliding mode's chattering, which
            // shows as a jump of `T` at the end of every run ([`CoarseStride`]).
            let n = if coarse { stride.current() } else { 1 };
            let t_next = (k + n) as f64 * dt;
            let h = t_next - t;
            let (k1, st) = self.rhs(&mut sig, t, &y)?;
            mon.sample(t, &y.q, &y.qd, &y.x, &st, h)?;
            let mut f = |t: f64, y: &SimState<N, C::State>| {
                evals += 1;
                self.rhs(&mut sig, t, y).map(|(dy, _)| dy)
            };
            y = match rk4_step(&mut f, t, &y, &k1, h) {
                Ok(y) => y,
                // A coarse step that fails (non-finite state) is rolled back like an exit.
                Err(_) if coarse => {
                    mon.acc.mark_outside();
                    continue;
                }
                Err(e) => return Err(e),
            };
            match mon.check(t_next, &y.q, &y.qd, Some(&y.x)) {
                Err(_) if coarse => {
                    mon.acc.mark_outside();
                    continue;
                }
                r => r?,
            }
            k += n;
            steps += 1;
            stride.advanced(n, k, mon.acc.probe_coarse_ok());
        }
        Ok(mon.finish(
            RunStats {
                steps,
                rhs_evaluations: evals + steps + 1,
                coarse_from: checkpoint.map(|c| c.k as f64 * dt),
                ..RunStats::default()
            },
            &y,
        ))
    }

    fn continuous_dopri5(
        &self,
        init: &InitialState<N>,
        cfg: &SimConfig,
        o: &Dopri5Options,
    ) -> Result<SimOutput<N>, SimError> {
        let mut mon = Monitor::new(self, cfg);
        let mut y = initial_sim_state(self.controller, init, &(self.reference)(0.0));
        let t_end = cfg.duration;
        let evals = Cell::new(0usize);
        // Side outputs (reference, τ, q̈) of the most recent right-hand-side evaluation:
        // after a trial step that is the FSAL stage at (t + h, y₅).
        let last: Cell<Option<Stage<N>>> = Cell::new(None);
        let mut sig = Signals::new();
        let (mut k1, mut st) = self.rhs(&mut sig, 0.0, &y)?;
        let mut f = |t: f64, y: &SimState<N, C::State>| {
            evals.set(evals.get() + 1);
            self.rhs(&mut sig, t, y).map(|(dy, st)| {
                last.set(Some(st));
                dy
            })
        };
        let mut t = 0.0;
        let mut h = o.h_init.min(o.h_max);
        let mut err_prev = 1.0;
        let mut stats = Dopri5Stats::default();
        while t < t_end * (1.0 - 1e-12) {
            let remaining = t_end - t;
            let at_min = h <= o.h_min;
            let step = if h >= remaining {
                remaining
            } else {
                h.max(o.h_min).min(remaining)
            };
            match dopri5_trial(&mut f, t, &y, &k1, step, o) {
                Ok(trial) if trial.err <= 1.0 || step <= o.h_min || remaining <= o.h_min => {
                    if trial.err > 1.0 {
                        stats.forced += 1;
                    }
                    mon.sample(t, &y.q, &y.qd, &y.x, &st, step)?;
                    let Some(next) = last.take() else {
                        return Err(SimError::Config("internal: FSAL stage missing".into()));
                    };
                    t = if step == remaining { t_end } else { t + step };
                    y = trial.y;
                    k1 = trial.k7;
                    st = next;
                    mon.check(t, &y.q, &y.qd, Some(&y.x))?;
                    stats.accepted += 1;
                    h = next_step(step, trial.err.clamp(1e-10, 1.0), err_prev, true).min(o.h_max);
                    if trial.err > 1.0 {
                        h = o.h_min;
                    }
                    err_prev = trial.err.max(1e-4);
                }
                Ok(trial) => {
                    stats.rejected += 1;
                    h = next_step(step, trial.err, err_prev, false).max(o.h_min);
                }
                // A failing stage inside a trial step: retry smaller unless already at h_min.
                Err(e) if !at_min && step > o.h_min && matches!(e, SimError::Control { .. }) => {
                    stats.rejected += 1;
                    h = (0.2 * step).max(o.h_min);
                }
                Err(e) => return Err(e),
            }
        }
        mon.sample(t, &y.q, &y.qd, &y.x, &st, 0.0)?;
        Ok(mon.finish(
            RunStats {
                steps: stats.accepted,
                rejected: stats.rejected,
                forced: stats.forced,
                rhs_evaluations: evals.get() + 1,
                ..RunStats::default()
            },
            &y,
        ))
    }

    fn sampled(
        &self,
        init: &InitialState<N>,
        cfg: &SimConfig,
        rate_hz: f64,
    ) -> Result<SimOutput<N>, SimError> {
        let ctrl = self.controller;
        let mut mon = Monitor::new(self, cfg);
        let ts = 1.0 / rate_hz;
        let samples = (cfg.duration * rate_hz).round().max(1.0) as usize;
        let source = ctrl.acceleration_source();
        let mut estimator = acceleration_estimator::<N>(source)?;
        let mut y = initial_sim_state(ctrl, init, &(self.reference)(0.0));
        let mut hold = PlantHold {
            evals: 0,
            stats: RunStats::default(),
            dopri: Dopri5Stats::default(),
            h_adapt: match cfg.integrator {
                Integrator::Dopri5(o) => o.h_init.min(o.h_max),
                Integrator::Rk4 { dt } => dt,
            },
        };
        for k in 0..=samples {
            let t = k as f64 * ts;
            let m = Measurement {
                t,
                q: y.q,
                qd: y.qd,
            };
            let r = (self.reference)(t);
            let d = (self.disturbance)(t);
            let tau = self.torque(&m, &r, &y.x)?;
            let qdd_plant = self.plant_acceleration(t, &y.q, &y.qd, &tau, &d)?;
            let st = Stage {
                reference: r,
                tau,
                qdd: qdd_plant,
            };
            let w = if k == samples { 0.0 } else { ts };
            mon.sample(t, &y.q, &y.qd, &y.x, &st, w)?;
            if k == samples {
                break;
            }
            let qdd_obs = match (&mut estimator, source) {
                (Some(est), _) => est.update(&y.qd, ts),
                (None, Some(AccelerationSource::Plant)) => qdd_plant,
                _ => [0.0; N],
            };
            ctrl.euler_update(&m, &r, &mut y.x, &tau, &qdd_obs, ts)
                .map_err(|source| SimError::Control {
                    at: StateReport::boxed(t, &y.q, &y.qd, Some(&tau)),
                    source,
                })?;
            // Plant alone over [t, t + ts] with τ held.
            let p = SimState {
                q: y.q,
                qd: y.qd,
                x: NoState,
            };
            let p = match cfg.integrator {
                Integrator::Rk4 { dt } => self.hold_rk4(&mut hold, p, &tau, t, ts, dt)?,
                Integrator::Dopri5(o) => {
                    self.hold_dopri5(&mut hold, p, &tau, t, (k + 1) as f64 * ts, ts, &o)?
                }
            };
            y.q = p.q;
            y.qd = p.qd;
            mon.check((k + 1) as f64 * ts, &y.q, &y.qd, Some(&y.x))?;
            hold.stats.control_samples += 1;
        }
        let mut stats = hold.stats;
        stats.rejected = hold.dopri.rejected;
        stats.forced = hold.dopri.forced;
        stats.rhs_evaluations = hold.evals;
        Ok(mon.finish(stats, &y))
    }

    /// The plant's state derivative with `tau` held (no controller state).
    #[inline]
    fn held_plant(
        &self,
        t: f64,
        p: &SimState<N, NoState>,
        tau: &[f64; N],
    ) -> Result<SimState<N, NoState>, SimError> {
        let d = (self.disturbance)(t);
        self.plant_acceleration(t, &p.q, &p.qd, tau, &d)
            .map(|qdd| SimState {
                q: p.qd,
                qd: qdd,
                x: NoState,
            })
    }

    /// The plant alone over `[t, t + ts]` with `tau` held, in fixed RK4 steps `dt`.
    fn hold_rk4(
        &self,
        hold: &mut PlantHold,
        mut p: SimState<N, NoState>,
        tau: &[f64; N],
        t: f64,
        ts: f64,
        dt: f64,
    ) -> Result<SimState<N, NoState>, SimError> {
        let mut f = |t: f64, p: &SimState<N, NoState>| {
            hold.evals += 1;
            self.held_plant(t, p, tau)
        };
        let n = (ts / dt).round() as usize;
        for j in 0..n {
            let tj = t + j as f64 * dt;
            let k1 = f(tj, &p)?;
            p = rk4_step(&mut f, tj, &p, &k1, dt)?;
            hold.stats.steps += 1;
        }
        Ok(p)
    }

    /// The plant alone over `[t, t1]` with `tau` held, by adaptive Dormand–Prince steps
    /// whose size carries over between sample intervals (`hold.h_adapt`).
    #[allow(clippy::too_many_arguments)]
    fn hold_dopri5(
        &self,
        hold: &mut PlantHold,
        mut p: SimState<N, NoState>,
        tau: &[f64; N],
        t: f64,
        t1: f64,
        ts: f64,
        o: &Dopri5Options,
    ) -> Result<SimState<N, NoState>, SimError> {
        let mut f = |t: f64, p: &SimState<N, NoState>| {
            hold.evals += 1;
            self.held_plant(t, p, tau)
        };
        let mut tt = t;
        let mut k1 = f(tt, &p)?;
        let mut err_prev = 1.0;
        while tt < t1 - 1e-12 * ts {
            let step = hold.h_adapt.max(o.h_min).min(t1 - tt);
            let trial = dopri5_trial(&mut f, tt, &p, &k1, step, o)?;
            if trial.err <= 1.0 || step <= o.h_min {
                if trial.err > 1.0 {
                    hold.dopri.forced += 1;
                }
                tt = if step >= t1 - tt { t1 } else { tt + step };
                p = trial.y;
                k1 = trial.k7;
                hold.dopri.accepted += 1;
                // Keep the controller's step for the next interval unless the
                // interval end truncated it.
                if step == hold.h_adapt.max(o.h_min) || trial.err > 0.5 {
                    hold.h_adapt =
                        next_step(step, trial.err.max(1e-10), err_prev, true).min(o.h_max);
                }
                err_prev = trial.err.max(1e-4);
            } else {
                hold.dopri.rejected += 1;
                hold.h_adapt = next_step(step, trial.err, err_prev, false).max(o.h_min);
            }
        }
        hold.stats.steps = hold.dopri.accepted;
        Ok(p)
    }
}

/// Counters and carried step size of a sampled run's plant integration.
struct PlantHold {
    /// Right-hand-side evaluations.
    evals: usize,
    /// The run's counters (steps, control samples).
    stats: RunStats,
    /// Adaptive-step counters.
    dopri: Dopri5Stats,
    /// The adaptive step carried to the next sample interval.
    h_adapt: f64,
}

/// The acceleration estimator a controller asks for, if any.
fn acceleration_estimator<const N: usize>(
    source: Option<AccelerationSource>,
) -> Result<Option<AccelerationEstimator<N>>, SimError> {
    Ok(match source {
        Some(AccelerationSource::Estimated { cutoff_hz }) => Some(
            AccelerationEstimator::<N>::new(cutoff_hz)
                .map_err(|e| SimError::Config(format!("acceleration estimator: {e}")))?,
        ),
        _ => None,
    })
}

fn initial_sim_state<const N: usize, C: Controller<N>>(
    ctrl: &C,
    init: &InitialState<N>,
    r0: &Reference<N>,
) -> SimState<N, C::State> {
    let m0 = Measurement {
        t: 0.0,
        q: init.q,
        qd: init.qd,
    };
    SimState {
        q: init.q,
        qd: init.qd,
        x: ctrl.initial_state(&m0, r0),
    }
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
