//! The paper's figures of merit, accumulated online at every integrator step (or every
//! control sample in sampled mode), so no peak is missed by decimated recording.
//!
//! Definitions (per coordinate `i`; windows are half-open `[start, end)`; each sample is
//! weighted by the length of the step that follows it, so means are time averages also
//! for adaptive steps):
//!
//! | metric | definition |
//! |---|---|
//! | `convergence_time` | last sample time with `\|eᵢ\| > error_threshold` (1e-3, Section 5.1); `0` if never |
//! | `mean_abs_error` | time average of `\|eᵢ\|` over `error` (10–30 s) |
//! | `max_abs_error` | max of `\|eᵢ\|` over `error` |
//! | `max_abs_torque` | max of `\|τᵢ\|` over the whole run (`peak_torque`: its signed value) |
//! | `mean_abs_torque` | time average of `\|τᵢ\|` over `torque` (5–30 s) |
//! | `observer_convergence_time` | last sample time with `\|Tᵢ − T̂ᵢ\| > estimation_threshold` |
//! | `mean_abs_estimation_error` | time average of `\|Tᵢ − T̂ᵢ\|` over `estimation` (10–30 s) |
//!
//! `T` is the exact lumped disturbance of (7) (see [`crate::sim`]).

use serde::{Deserialize, Serialize};

/// Windows and thresholds of the metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricWindows {
    /// Window of `mean_abs_error` / `max_abs_error` (s).
    pub error: (f64, f64),
    /// Window of `mean_abs_torque` (s).
    pub torque: (f64, f64),
    /// Window of `mean_abs_estimation_error` (s).
    pub estimation: (f64, f64),
    /// `|e|` threshold of `convergence_time` (rad).
    pub error_threshold: f64,
    /// `|T − T̂|` threshold of `observer_convergence_time` (rad/s²).
    pub estimation_threshold: f64,
}

impl Default for MetricWindows {
    /// The paper's windows (Section 5.1): errors and estimation errors over 10–30 s,
    /// torques over 5–30 s, convergence at `|e| ≤ 1e-3`; observer convergence at
    /// `|T − T̂| ≤ 0.05` (the paper states no threshold; see `docs/paper-reproduction.md`).
    fn default() -> Self {
        Self {
            error: (10.0, 30.0),
            torque: (5.0, 30.0),
            estimation: (10.0, 30.0),
            error_threshold: 1e-3,
            estimation_threshold: DEFAULT_ESTIMATION_THRESHOLD,
        }
    }
}

/// Default `|T − T̂|` threshold of `observer_convergence_time`.
pub const DEFAULT_ESTIMATION_THRESHOLD: f64 = 0.05;

#[inline]
fn in_window(t: f64, w: (f64, f64)) -> bool {
    t >= w.0 && t < w.1
}

/// What a certificate measures along a run, on top of the paper's metrics: the times the
/// bounds are about, and the premise (Assumptions 1–2) along the run.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeConfig {
    /// Accuracy `εᵢ`: `settling_time` is the last time `|eᵢ| > εᵢ`.
    pub accuracy: Vec<f64>,
    /// Observer region `σ̄ᵢ`: `observer_time` is the last time `|Tᵢ − T̂ᵢ| > σ̄ᵢ`.
    pub sigma_region: Vec<f64>,
    /// Reaching region `θᵢ`: `reaching_time` is the last time `|sᵢ| > θᵢ`.
    pub s_region: Vec<f64>,
    /// Start of each coordinate's premise window: `sup_t_rate[i]` is taken over
    /// `[window_start[i], end]`.
    pub window_start: Vec<f64>,
    /// The premise time scale `Δ` (s) of `sup_t_rate` and `t_jump`
    /// ([`crate::assumptions::DisturbanceBounds::time_scale`]).
    pub time_scale: f64,
    /// `[start, end)` of `steady_mean_abs_error` and `steady_max_abs_error`.
    pub steady_window: (f64, f64),
    /// Limits a coarse step must not be the one to cross (`None`: none).
    pub coarse_guard: Option<CoarseGuard>,
}

/// Limits that a coarse step ([`crate::sim::SimConfig::settled_dt`]) must not be the one
/// to cross. A coarse step after which a measurement crosses one counts as leaving the
/// regions: the run rolls back to where coarse steps began, re-runs that stretch at the
/// fine step and halves the coarse step if the fine steps do not cross too (the trial of
/// `CoarseStride` in `sim/mod.rs`). Once a limit is crossed at the fine step, the run
/// takes fine steps to its end. So every crossing — a violation the certificate counts — is measured at the fine
/// step, and the coarse step only ever integrates stretches that stay within them.
/// Decision and reason: on SPART's 7-DOF arm the chattering of the discretised sliding
/// mode at a coarse step of `10⁻³` s raised the measured rate of `T` above its bound in
/// about one run in ten, each of which the integrator check then re-ran at the fine step
/// over the whole horizon (ten sweep runs' worth of work per false alarm).
#[derive(Clone, Debug, PartialEq)]
pub struct CoarseGuard {
    /// Bound on the rate of `Tᵢ` at the premise time scale (`χᵢ`, Assumption 2).
    pub t_rate: Vec<f64>,
    /// Bound on the jump of `Tᵢ` at that scale (`δᵢ`).
    pub t_jump: Vec<f64>,
    /// `|eᵢ| ≤ εᵢ` from this time on: the settling bound, or the budget if smaller.
    pub settle_by: Vec<f64>,
}

impl CoarseGuard {
    /// Whether the meters `rate` or the last time `|eᵢ| > εᵢ`, `last_e`, cross a limit
    /// (a bound of 0 is crossed by any positive measurement, as the judge counts it).
    fn crossed<const N: usize>(&self, rate: &[RateMeter; N], last_e: &[f64; N]) -> bool {
        (0..N).any(|i| {
            rate[i].rate > self.t_rate[i]
                || rate[i].jump > self.t_jump[i]
                || last_e[i] > self.settle_by[i]
        })
    }
}

impl ProbeConfig {
    /// `Err` naming the first invalid setting for a model with `n` coordinates.
    pub fn validate(&self, n: usize) -> Result<(), String> {
        per_coordinate("probe accuracy", &self.accuracy, n, true)?;
        per_coordinate("probe sigma_region", &self.sigma_region, n, true)?;
        per_coordinate("probe s_region", &self.s_region, n, true)?;
        per_coordinate("probe window_start", &self.window_start, n, false)?;
        let dt = self.time_scale;
        if !(dt > 0.0 && dt <= crate::assumptions::MAX_PREMISE_TIME_SCALE) {
            return Err(format!(
                "probe time_scale {dt} must be in (0, {}] s",
                crate::assumptions::MAX_PREMISE_TIME_SCALE
            ));
        }
        let (a, b) = self.steady_window;
        if !(a >= 0.0 && a <= b) {
            return Err(format!(
                "probe steady window [{a}, {b}) must have 0 <= start <= end"
            ));
        }
        if let Some(g) = &self.coarse_guard {
            per_coordinate("coarse guard t_rate", &g.t_rate, n, false)?;
            per_coordinate("coarse guard t_jump", &g.t_jump, n, false)?;
            per_coordinate("coarse guard settle_by", &g.settle_by, n, false)?;
        }
        Ok(())
    }
}

/// `Err` naming `name` unless `v` has `n` values, each `> 0` (`positive`) or `>= 0`.
fn per_coordinate(name: &str, v: &[f64], n: usize, positive: bool) -> Result<(), String> {
    if v.len() != n {
        return Err(format!("{name} has {} values for {n} coordinates", v.len()));
    }
    match v
        .iter()
        .find(|x| x.is_nan() || **x < 0.0 || (positive && **x == 0.0))
    {
        Some(x) => Err(format!(
            "{name} value {x} must be {}",
            if positive { "> 0" } else { ">= 0" }
        )),
        None => Ok(()),
    }
}

/// What the probe measured (per coordinate; `None` where the controller has no such
/// quantity, e.g. no observer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProbeResult {
    /// Last time `|eᵢ| > εᵢ` (0 if never).
    pub settling_time: Vec<f64>,
    /// Last time `|Tᵢ − T̂ᵢ| > σ̄ᵢ` (the last entry into the observer region).
    pub observer_time: Option<Vec<f64>>,
    /// Last time `|sᵢ| > θᵢ` (the last entry into the reaching region).
    pub reaching_time: Option<Vec<f64>>,
    /// `sup |Tᵢ|` over the premise window (Assumption 1).
    pub sup_t: Vec<f64>,
    /// The rate of `Tᵢ` at the premise time scale over the premise window (Assumption 2;
    /// [`RateMeter`]).
    pub sup_t_rate: Vec<f64>,
    /// The jump of `Tᵢ` at that scale ([`RateMeter`]).
    pub t_jump: Vec<f64>,
    /// `sup |Ṫᵢ|` by differences of consecutive samples (for comparison: it measures the
    /// integrator's step where `T` is not smooth).
    pub sup_t_rate_pointwise: Vec<f64>,
    /// The rate and jump of `Tᵢ` at each of [`crate::assumptions::PREMISE_SCALES`], for the
    /// synthesis to choose a time scale from.
    #[serde(default)]
    pub premise_by_scale: Vec<ScaleMeasure>,
    /// Mean `|eᵢ|` over the steady window.
    pub steady_mean_abs_error: Option<Vec<f64>>,
    /// Max `|eᵢ|` over the steady window.
    pub steady_max_abs_error: Option<Vec<f64>>,
    /// Mean `|τᵢ|` over the steady window.
    pub steady_mean_abs_torque: Option<Vec<f64>>,
}

/// The rate and jump of `T` at one premise time scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScaleMeasure {
    /// `Δ` (s).
    pub time_scale: f64,
    /// The rate of `Tᵢ` at `Δ` ([`RateMeter::rate`]).
    pub t_rate: Vec<f64>,
    /// The jump of `Tᵢ` at `Δ` ([`RateMeter::jump`]).
    pub t_jump: Vec<f64>,
}

impl ScaleMeasure {
    /// Per time scale, the per-coordinate maxima of `items` (those measured at each scale).
    pub fn max_over<'a>(items: impl IntoIterator<Item = &'a [ScaleMeasure]>) -> Vec<Self> {
        let mut out: Vec<Self> = Vec::new();
        for list in items {
            for m in list {
                match out.iter_mut().find(|o| o.time_scale == m.time_scale) {
                    Some(o) => {
                        let up = |a: &mut Vec<f64>, b: &[f64]| {
                            a.iter_mut().zip(b).for_each(|(a, b)| *a = a.max(*b))
                        };
                        up(&mut o.t_rate, &m.t_rate);
                        up(&mut o.t_jump, &m.t_jump);
                    }
                    None => out.push(m.clone()),
                }
            }
        }
        out
    }
}

/// The rate and the jump of a sampled signal at time scale `Δ`
/// ([`crate::assumptions::PREMISE_TIME_SCALE`]): over consecutive windows of at least `Δ` from
/// `start`, `rate = max |x(end) − x(begin)|/(t_end − t_begin)` (the slopes of the
/// interpolation of `x` on the window ends) and `jump = max(max x − min x)` within a window
/// (how far `x` strays from that interpolation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateMeter {
    scale: f64,
    start: f64,
    anchor: Option<(f64, f64)>,
    lo: f64,
    hi: f64,
    /// The rate so far.
    pub rate: f64,
    /// The jump so far (including the open window).
    pub jump: f64,
}

impl RateMeter {
    /// A meter at time scale `scale` from `start` on.
    pub fn new(scale: f64, start: f64) -> Self {
        Self {
            scale,
            start,
            anchor: None,
            lo: 0.0,
            hi: 0.0,
            rate: 0.0,
            jump: 0.0,
        }
    }

    /// Adds the sample `x(t)` (increasing `t`).
    #[inline]
    pub fn push(&mut self, t: f64, x: f64) {
        if t < self.start {
            return;
        }
        let Some((t0, x0)) = self.anchor else {
            self.anchor = Some((t, x));
            (self.lo, self.hi) = (x, x);
            return;
        };
        self.lo = self.lo.min(x);
        self.hi = self.hi.max(x);
        self.jump = self.jump.max(self.hi - self.lo);
        if t - t0 >= self.scale {
            self.rate = self.rate.max((x - x0).abs() / (t - t0));
            self.anchor = Some((t, x));
            (self.lo, self.hi) = (x, x);
        }
    }
}

/// Online accumulator of [`ProbeResult`].
#[derive(Clone, Debug)]
struct Probe<const N: usize> {
    cfg: ProbeConfig,
    last_e: [f64; N],
    last_sigma: [f64; N],
    last_s: [f64; N],
    has_sigma: bool,
    has_s: bool,
    inside: bool,
    crossed: bool,
    sup_t: [f64; N],
    rate: [RateMeter; N],
    by_scale: [[RateMeter; N]; crate::assumptions::PREMISE_SCALES.len()],
    sup_pointwise: [f64; N],
    prev: Option<(f64, [f64; N])>,
    sum_e: [f64; N],
    max_e: [f64; N],
    sum_tau: [f64; N],
    w_e: f64,
}

impl<const N: usize> Probe<N> {
    fn new(cfg: ProbeConfig) -> Self {
        let rate = core::array::from_fn(|i| RateMeter::new(cfg.time_scale, cfg.window_start[i]));
        let by_scale = crate::assumptions::PREMISE_SCALES
            .map(|dt| core::array::from_fn(|i| RateMeter::new(dt, cfg.window_start[i])));
        Self {
            cfg,
            last_e: [0.0; N],
            last_sigma: [0.0; N],
            last_s: [0.0; N],
            has_sigma: false,
            has_s: false,
            inside: false,
            crossed: false,
            sup_t: [0.0; N],
            rate,
            by_scale,
            sup_pointwise: [0.0; N],
            prev: None,
            sum_e: [0.0; N],
            max_e: [0.0; N],
            sum_tau: [0.0; N],
            w_e: 0.0,
        }
    }

    #[inline]
    fn push(&mut self, t: f64, x: &ProbeSample<'_, N>, w: f64) {
        let c = &self.cfg;
        let steady = in_window(t, c.steady_window);
        for i in 0..N {
            let ae = x.e[i].abs();
            if ae > c.accuracy[i] {
                self.last_e[i] = t;
            }
            if steady {
                self.sum_e[i] += w * ae;
                self.max_e[i] = self.max_e[i].max(ae);
                self.sum_tau[i] += w * x.tau[i].abs();
            }
            if t >= c.window_start[i] {
                self.sup_t[i] = self.sup_t[i].max(x.t_true[i].abs());
            }
            self.rate[i].push(t, x.t_true[i]);
            for meters in &mut self.by_scale {
                meters[i].push(t, x.t_true[i]);
            }
        }
        if steady {
            self.w_e += w;
        }
        let within = |v: Option<&[f64; N]>, r: &[f64]| {
            v.is_some_and(|v| v.iter().zip(r).all(|(x, r)| x.abs() <= *r))
        };
        self.inside = within(x.est_err, &c.sigma_region) && within(x.s, &c.s_region);
        if let Some(sigma) = x.est_err {
            self.has_sigma = true;
            for ((last, x), r) in self.last_sigma.iter_mut().zip(sigma).zip(&c.sigma_region) {
                if x.abs() > *r {
                    *last = t;
                }
            }
        }
        if let Some(s) = x.s {
            self.has_s = true;
            for ((last, x), r) in self.last_s.iter_mut().zip(s).zip(&c.s_region) {
                if x.abs() > *r {
                    *last = t;
                }
            }
        }
        if let Some((t0, t_prev)) = &self.prev {
            if t > *t0 {
                let pairs = x.t_true.iter().zip(t_prev).zip(&c.window_start);
                for (sup, ((now, prev), start)) in self.sup_pointwise.iter_mut().zip(pairs) {
                    if *t0 >= *start {
                        *sup = sup.max(((now - prev) / (t - t0)).abs());
                    }
                }
            }
        }
        self.prev = Some((t, *x.t_true));
        if let (false, Some(g)) = (self.crossed, &c.coarse_guard) {
            self.crossed = g.crossed(&self.rate, &self.last_e);
        }
    }

    fn finish(&self) -> ProbeResult {
        let mean =
            |v: &[f64; N]| (self.w_e > 0.0).then(|| v.iter().map(|s| s / self.w_e).collect());
        let steady = mean(&self.sum_e);
        ProbeResult {
            settling_time: self.last_e.to_vec(),
            observer_time: self.has_sigma.then(|| self.last_sigma.to_vec()),
            reaching_time: self.has_s.then(|| self.last_s.to_vec()),
            sup_t: self.sup_t.to_vec(),
            sup_t_rate: self.rate.iter().map(|m| m.rate).collect(),
            t_jump: self.rate.iter().map(|m| m.jump).collect(),
            sup_t_rate_pointwise: self.sup_pointwise.to_vec(),
            premise_by_scale: self
                .by_scale
                .iter()
                .zip(crate::assumptions::PREMISE_SCALES)
                .map(|(m, time_scale)| ScaleMeasure {
                    time_scale,
                    t_rate: m.iter().map(|m| m.rate).collect(),
                    t_jump: m.iter().map(|m| m.jump).collect(),
                })
                .collect(),
            steady_mean_abs_error: steady,
            steady_max_abs_error: (self.w_e > 0.0).then(|| self.max_e.to_vec()),
            steady_mean_abs_torque: mean(&self.sum_tau),
        }
    }
}

/// One sample as the probe sees it.
pub(crate) struct ProbeSample<'a, const N: usize> {
    /// Tracking error `e`.
    pub e: &'a [f64; N],
    /// Applied torque `τ`.
    pub tau: &'a [f64; N],
    /// Exact lumped disturbance `T`.
    pub t_true: &'a [f64; N],
    /// `T − T̂`, if the controller has an observer.
    pub est_err: Option<&'a [f64; N]>,
    /// Sliding variable `s`, if the controller has one.
    pub s: Option<&'a [f64; N]>,
}

/// Online accumulator of [`Metrics`].
#[derive(Clone, Debug)]
pub struct MetricsAccumulator<const N: usize> {
    windows: MetricWindows,
    last_e_above: [Option<f64>; N],
    last_est_above: [Option<f64>; N],
    max_tau: [f64; N],
    peak_tau: [f64; N],
    peak_tau_t: [f64; N],
    sum_e: [f64; N],
    max_e: [f64; N],
    w_e: f64,
    sum_tau: [f64; N],
    w_tau: f64,
    sum_est: [f64; N],
    w_est: f64,
    has_estimate: bool,
    t_last: f64,
    samples: usize,
    probe: Option<Probe<N>>,
    sat_time: [f64; N],
    last_sat: [f64; N],
    w_all: f64,
}

impl<const N: usize> MetricsAccumulator<N> {
    /// Empty accumulator.
    pub fn new(windows: MetricWindows) -> Self {
        Self::with_probe(windows, None)
    }

    /// Empty accumulator that also runs the certificate probe `probe` (validated by the
    /// caller, [`ProbeConfig::validate`]).
    pub fn with_probe(windows: MetricWindows, probe: Option<ProbeConfig>) -> Self {
        Self {
            probe: probe.map(Probe::new),
            windows,
            last_e_above: [None; N],
            last_est_above: [None; N],
            max_tau: [0.0; N],
            peak_tau: [0.0; N],
            peak_tau_t: [0.0; N],
            sum_e: [0.0; N],
            max_e: [0.0; N],
            w_e: 0.0,
            sum_tau: [0.0; N],
            w_tau: 0.0,
            sum_est: [0.0; N],
            w_est: 0.0,
            has_estimate: false,
            t_last: 0.0,
            samples: 0,
            sat_time: [0.0; N],
            last_sat: [0.0; N],
            w_all: 0.0,
        }
    }

    /// Saturation bookkeeping of one sample weighted by `w`: coordinate `i` is saturated
    /// over the step when the applied torque differs from the commanded one.
    #[inline]
    pub fn push_saturation(&mut self, t: f64, commanded: &[f64; N], applied: &[f64; N], w: f64) {
        for i in 0..N {
            if commanded[i] != applied[i] {
                self.sat_time[i] += w;
                self.last_sat[i] = t + w;
            }
        }
        self.w_all += w;
    }

    /// One sample at time `t`, weighted by `w` (the step that follows it).
    /// `est_err = T − T̂` if the controller has an observer.
    #[inline]
    pub fn push(
        &mut self,
        t: f64,
        e: &[f64; N],
        tau: &[f64; N],
        est_err: Option<&[f64; N]>,
        w: f64,
    ) {
        let win = &self.windows;
        let (in_e, in_tau, in_est) = (
            in_window(t, win.error),
            in_window(t, win.torque),
            in_window(t, win.estimation),
        );
        for i in 0..N {
            let ae = e[i].abs();
            if ae > win.error_threshold {
                self.last_e_above[i] = Some(t);
            }
            let at = tau[i].abs();
            if at > self.max_tau[i] {
                self.max_tau[i] = at;
                self.peak_tau[i] = tau[i];
                self.peak_tau_t[i] = t;
            }
            if in_e {
                self.sum_e[i] += w * ae;
                self.max_e[i] = self.max_e[i].max(ae);
            }
            if in_tau {
                self.sum_tau[i] += w * at;
            }
        }
        if in_e {
            self.w_e += w;
        }
        if in_tau {
            self.w_tau += w;
        }
        if let Some(est) = est_err {
            self.has_estimate = true;
            for (i, x) in est.iter().enumerate() {
                let a = x.abs();
                if a > win.estimation_threshold {
                    self.last_est_above[i] = Some(t);
                }
                if in_est {
                    self.sum_est[i] += w * a;
                }
            }
            if in_est {
                self.w_est += w;
            }
        }
        self.t_last = t;
        self.samples += 1;
    }

    /// Whether the probe is on and needs the sliding variable.
    pub(crate) fn probe_wants_s(&self) -> bool {
        self.probe.is_some()
    }

    /// Whether coarse steps may go on ([`crate::sim::SimConfig::settled_dt`]): the last
    /// probe sample had every `|σᵢ|` and `|sᵢ|` inside its region (the transient over) and
    /// no limit of the [`CoarseGuard`] has been crossed.
    pub(crate) fn probe_coarse_ok(&self) -> bool {
        self.probe.as_ref().is_some_and(|p| p.inside && !p.crossed)
    }

    /// Marks the last probe sample as outside the regions (a coarse step that failed).
    pub(crate) fn mark_outside(&mut self) {
        if let Some(p) = &mut self.probe {
            p.inside = false;
        }
    }

    /// One probe sample (no-op without a probe), weighted like [`Self::push`].
    #[inline]
    pub(crate) fn push_probe(&mut self, t: f64, x: &ProbeSample<'_, N>, w: f64) {
        if let Some(p) = &mut self.probe {
            p.push(t, x, w);
        }
    }

    /// The metrics of the samples pushed so far.
    pub fn finish(&self) -> Metrics {
        let mean = |sum: &[f64; N], w: f64| (w > 0.0).then(|| sum.iter().map(|s| s / w).collect());
        let conv = |last: &[Option<f64>; N]| -> (Vec<f64>, Vec<bool>) {
            last.iter()
                .map(|l| match l {
                    None => (0.0, true),
                    Some(t) => (*t, *t < self.t_last),
                })
                .unzip()
        };
        let (convergence_time, converged) = conv(&self.last_e_above);
        let (oc, ocd) = conv(&self.last_est_above);
        Metrics {
            convergence_time,
            converged,
            mean_abs_error: mean(&self.sum_e, self.w_e),
            max_abs_error: (self.w_e > 0.0).then(|| self.max_e.to_vec()),
            max_abs_torque: self.max_tau.to_vec(),
            peak_torque: self.peak_tau.to_vec(),
            peak_torque_time: self.peak_tau_t.to_vec(),
            mean_abs_torque: mean(&self.sum_tau, self.w_tau),
            observer_convergence_time: self.has_estimate.then_some(oc),
            observer_converged: self.has_estimate.then_some(ocd),
            mean_abs_estimation_error: if self.has_estimate {
                mean(&self.sum_est, self.w_est)
            } else {
                None
            },
            t_end: self.t_last,
            samples: self.samples,
            probe: self.probe.as_ref().map(Probe::finish),
            saturated_fraction: self
                .sat_time
                .iter()
                .map(|s| {
                    if self.w_all > 0.0 {
                        s / self.w_all
                    } else {
                        0.0
                    }
                })
                .collect(),
            last_saturation: self.last_sat.to_vec(),
        }
    }
}

/// Figures of merit of one run (per coordinate; `None` where not applicable, e.g. no
/// observer, or a run shorter than the window).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Last time `|eᵢ| > error_threshold` (s).
    pub convergence_time: Vec<f64>,
    /// `false` if `|eᵢ|` was still above the threshold at the end of the run.
    pub converged: Vec<bool>,
    /// Mean `|eᵢ|` over the error window (rad).
    pub mean_abs_error: Option<Vec<f64>>,
    /// Max `|eᵢ|` over the error window (rad).
    pub max_abs_error: Option<Vec<f64>>,
    /// Max of the commanded `|τᵢ|` over the run (N·m): what the law asks of the
    /// actuators (the applied torque is `sat(τ)`, equal to it where
    /// [`Self::saturated_fraction`] is 0).
    pub max_abs_torque: Vec<f64>,
    /// Signed `τᵢ` at the max (the paper quotes signed peaks).
    pub peak_torque: Vec<f64>,
    /// When the peak occurred (s).
    pub peak_torque_time: Vec<f64>,
    /// Mean `|τᵢ|` over the torque window (N·m).
    pub mean_abs_torque: Option<Vec<f64>>,
    /// Last time `|Tᵢ − T̂ᵢ| > estimation_threshold` (s).
    pub observer_convergence_time: Option<Vec<f64>>,
    /// `false` if still above the threshold at the end.
    pub observer_converged: Option<Vec<bool>>,
    /// Mean `|Tᵢ − T̂ᵢ|` over the estimation window.
    pub mean_abs_estimation_error: Option<Vec<f64>>,
    /// Time of the last sample (s).
    pub t_end: f64,
    /// Number of samples.
    pub samples: usize,
    /// The certificate probe's measurements, if it ran.
    pub probe: Option<ProbeResult>,
    /// Fraction of the run's time with coordinate `i` saturated (applied ≠ commanded).
    pub saturated_fraction: Vec<f64>,
    /// End of the last step with coordinate `i` saturated (s); 0 if it never was.
    pub last_saturation: Vec<f64>,
}

impl Metrics {
    /// The first non-finite value, as `(field[index], value)`: every figure of merit of a
    /// run that passed the monitor's checks is finite, so one that is not is a bug or an
    /// overflow that the run's output must not carry ([`crate::scenario::RunError::NonFinite`]).
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        let p = self.probe.as_ref();
        let fields: [(&str, Option<&Vec<f64>>); 16] = [
            ("convergence_time", Some(&self.convergence_time)),
            ("mean_abs_error", self.mean_abs_error.as_ref()),
            ("max_abs_error", self.max_abs_error.as_ref()),
            ("max_abs_torque", Some(&self.max_abs_torque)),
            ("peak_torque", Some(&self.peak_torque)),
            ("peak_torque_time", Some(&self.peak_torque_time)),
            ("mean_abs_torque", self.mean_abs_torque.as_ref()),
            (
                "observer_convergence_time",
                self.observer_convergence_time.as_ref(),
            ),
            (
                "mean_abs_estimation_error",
                self.mean_abs_estimation_error.as_ref(),
            ),
            ("probe.settling_time", p.map(|p| &p.settling_time)),
            (
                "probe.observer_time",
                p.and_then(|p| p.observer_time.as_ref()),
            ),
            (
                "probe.reaching_time",
                p.and_then(|p| p.reaching_time.as_ref()),
            ),
            ("probe.sup_t", p.map(|p| &p.sup_t)),
            ("probe.sup_t_rate", p.map(|p| &p.sup_t_rate)),
            ("probe.t_jump", p.map(|p| &p.t_jump)),
            (
                "probe.sup_t_rate_pointwise",
                p.map(|p| &p.sup_t_rate_pointwise),
            ),
        ];
        let steady = p.into_iter().flat_map(|p| {
            [
                (
                    "probe.steady_mean_abs_error",
                    p.steady_mean_abs_error.as_ref(),
                ),
                (
                    "probe.steady_max_abs_error",
                    p.steady_max_abs_error.as_ref(),
                ),
                (
                    "probe.steady_mean_abs_torque",
                    p.steady_mean_abs_torque.as_ref(),
                ),
            ]
        });
        let t_end = [("t_end", vec![self.t_end])];
        fields
            .into_iter()
            .chain(steady)
            .filter_map(|(k, v)| v.map(|v| (k, v.as_slice())))
            .chain(t_end.iter().map(|(k, v)| (*k, v.as_slice())))
            .find_map(|(k, v)| {
                let (i, x) = v.iter().enumerate().find(|(_, x)| !x.is_finite())?;
                Some((format!("{k}[{i}]"), *x))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_weights_and_last_exceedance() {
        let mut acc = MetricsAccumulator::<1>::new(MetricWindows {
            error: (1.0, 3.0),
            torque: (0.0, 3.0),
            estimation: (1.0, 3.0),
            error_threshold: 0.5,
            estimation_threshold: 0.1,
        });
        // e = 1 until t = 2, then 0.25; τ = −2 at t = 0.5.
        let h = 0.5;
        for k in 0..=6 {
            let t = k as f64 * h;
            let e = if t < 2.0 { 1.0 } else { 0.25 };
            let tau = if k == 1 { -2.0 } else { 1.0 };
            acc.push(
                t,
                &[e],
                &[tau],
                Some(&[0.2 * e]),
                if k == 6 { 0.0 } else { h },
            );
        }
        let m = acc.finish();
        assert_eq!(m.convergence_time, vec![1.5]);
        assert_eq!(m.converged, vec![true]);
        // [1, 3): samples 1.0, 1.5 (e = 1), 2.0, 2.5 (e = 0.25), each weight 0.5.
        assert!((m.mean_abs_error.unwrap()[0] - 0.625).abs() < 1e-12);
        assert_eq!(m.peak_torque, vec![-2.0]);
        assert_eq!(m.max_abs_torque, vec![2.0]);
        assert_eq!(m.observer_convergence_time, Some(vec![1.5]));
        assert!((m.mean_abs_estimation_error.unwrap()[0] - 0.125).abs() < 1e-12);
    }

    /// The output guard names the first non-finite figure of merit, with its index.
    #[test]
    fn first_non_finite_names_the_field_and_index() {
        let windows = MetricWindows {
            error: (0.0, 1.0),
            torque: (0.0, 1.0),
            estimation: (0.0, 1.0),
            error_threshold: 0.5,
            estimation_threshold: 0.1,
        };
        let mut acc = MetricsAccumulator::<2>::new(windows);
        acc.push(0.0, &[1.0, 0.0], &[2.0, -1.0], None, 0.5);
        acc.push(0.5, &[0.0, 0.0], &[1.0, 1.0], None, 0.0);
        let mut m = acc.finish();
        assert_eq!(m.first_non_finite(), None);
        m.peak_torque[1] = f64::INFINITY;
        assert_eq!(
            m.first_non_finite(),
            Some(("peak_torque[1]".to_string(), f64::INFINITY))
        );
        m.convergence_time[0] = f64::NAN;
        let (field, v) = m.first_non_finite().unwrap();
        assert_eq!(field, "convergence_time[0]");
        assert!(v.is_nan());
    }

    /// The guard is crossed by the first sample that takes the rate or the jump of `T`
    /// above its bound (a bound of 0 by any jump) or `|e| > ε` after `settle_by`, and stays
    /// crossed; coarse steps are allowed only inside the regions and before that.
    #[test]
    fn coarse_guard_is_crossed_by_the_limits_the_judge_counts() {
        let probe = |t_rate: f64, t_jump: f64, settle_by: f64| ProbeConfig {
            accuracy: vec![0.1],
            sigma_region: vec![1.0],
            s_region: vec![1.0],
            window_start: vec![0.0],
            time_scale: crate::assumptions::PREMISE_TIME_SCALE,
            steady_window: (0.0, 1.0),
            coarse_guard: Some(CoarseGuard {
                t_rate: vec![t_rate],
                t_jump: vec![t_jump],
                settle_by: vec![settle_by],
            }),
        };
        // T rises at 10 per second; e = 0.2 (above ε) at t = 0.5 only.
        let run = |cfg: ProbeConfig| -> Vec<bool> {
            let mut acc = MetricsAccumulator::<1>::with_probe(MetricWindows::default(), Some(cfg));
            (0..=100)
                .map(|k| {
                    let t = k as f64 * 0.01;
                    let e = if k == 50 { 0.2 } else { 0.0 };
                    let x = ProbeSample {
                        e: &[e],
                        tau: &[0.0],
                        t_true: &[10.0 * t],
                        est_err: Some(&[0.0]),
                        s: Some(&[0.0]),
                    };
                    acc.push_probe(t, &x, 0.01);
                    acc.probe_coarse_ok()
                })
                .collect()
        };
        let first_crossing = |v: Vec<bool>| v.iter().position(|ok| !ok);
        assert_eq!(first_crossing(run(probe(11.0, 1.0, 1.0))), None);
        // Rate 10 > 9 once the first window of 10 ms closes.
        assert_eq!(first_crossing(run(probe(9.0, 1.0, 1.0))), Some(1));
        // A jump of 0.1 within a window against a bound of 0.
        assert_eq!(first_crossing(run(probe(11.0, 0.0, 1.0))), Some(1));
        // |e| > ε at 0.5 s, after settle_by = 0.4 s (and not after 0.5 s).
        assert_eq!(first_crossing(run(probe(11.0, 1.0, 0.4))), Some(50));
        assert_eq!(first_crossing(run(probe(11.0, 1.0, 0.5))), None);
        let crossed = run(probe(11.0, 1.0, 0.4));
        assert!(crossed[50..].iter().all(|ok| !ok), "stays crossed");
        let mut bad = probe(1.0, 1.0, 1.0);
        bad.coarse_guard.as_mut().unwrap().t_jump = vec![f64::NAN];
        assert!(bad.validate(1).unwrap_err().contains("t_jump"));
    }

    /// The decision of `PREMISE_TIME_SCALE`: a chatter of amplitude `a` at 1 kHz on a slow
    /// ramp counts at 10 ms as a rate of about `2a/Δ` and at 0.3 s as little more than the
    /// ramp's, while its jump stays about `2a` plus the ramp over one cell. The probe
    /// measures every scale of `PREMISE_SCALES`, and at its own scale as the meters do.
    #[test]
    fn chatter_moves_from_rate_to_jump_at_a_larger_time_scale() {
        let (ramp, a) = (0.5, 0.05);
        let cfg = ProbeConfig {
            accuracy: vec![1.0],
            sigma_region: vec![1.0],
            s_region: vec![1.0],
            window_start: vec![0.0],
            time_scale: 0.1,
            steady_window: (0.0, 1.0),
            coarse_guard: None,
        };
        let mut acc = MetricsAccumulator::<1>::with_probe(MetricWindows::default(), Some(cfg));
        for k in 0..=3000 {
            let t = k as f64 * 1e-3;
            // A square wave whose period (7.3 samples) the windows do not divide.
            let chatter = a * (std::f64::consts::TAU * k as f64 / 7.3).sin().signum();
            let x = ProbeSample {
                e: &[0.0],
                tau: &[0.0],
                t_true: &[ramp * t + chatter],
                est_err: Some(&[0.0]),
                s: Some(&[0.0]),
            };
            acc.push_probe(t, &x, 1e-3);
        }
        let p = acc.finish().probe.unwrap();
        let at = |dt: f64| {
            let m = p.premise_by_scale.iter().find(|m| m.time_scale == dt);
            let m = m.expect("every premise scale is measured");
            (m.t_rate[0], m.t_jump[0])
        };
        let scales: Vec<f64> = p.premise_by_scale.iter().map(|m| m.time_scale).collect();
        assert_eq!(scales, crate::assumptions::PREMISE_SCALES.to_vec());
        let (rate_fine, jump_fine) = at(0.01);
        let (rate_coarse, jump_coarse) = at(0.3);
        // Rate: the chatter over Δ at 10 ms (2a/Δ = 10, plus the ramp), at most
        // 2a/Δ + ramp = 0.83 at 0.3 s. A window may be one sample longer than Δ.
        assert!(rate_fine > 0.9 * 2.0 * a / 0.011, "{rate_fine}");
        assert!(rate_coarse <= 2.0 * a / 0.3 + ramp, "{rate_coarse}");
        // Jump: the chatter's 2a plus the ramp over one window.
        for (jump, dt) in [(jump_fine, 0.01), (jump_coarse, 0.3)] {
            assert!(
                jump >= 2.0 * a && jump <= 2.0 * a + ramp * (dt + 1e-3) + 1e-12,
                "{jump} at {dt}"
            );
        }
        // The probe's own scale (0.1 s) is what sup_t_rate and t_jump report.
        assert_eq!((p.sup_t_rate[0], p.t_jump[0]), at(0.1));
    }

    #[test]
    fn no_observer_and_short_runs_give_none() {
        let mut acc = MetricsAccumulator::<2>::new(MetricWindows::default());
        acc.push(0.0, &[0.1, 0.0], &[0.0; 2], None, 0.1);
        acc.push(0.1, &[0.1, 0.0], &[0.0; 2], None, 0.0);
        let m = acc.finish();
        assert!(m.mean_abs_error.is_none() && m.observer_convergence_time.is_none());
        assert_eq!(m.converged, vec![false, true]);
        assert_eq!(m.convergence_time, vec![0.1, 0.0]);
    }
}
