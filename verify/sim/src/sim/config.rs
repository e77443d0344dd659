//! Run settings: integrator, control mode, divergence bounds.

use super::*;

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

/// The actuators: the plant applies `sat(τ)` per coordinate, optionally rate-limited.
///
/// Decision (docs/bounds.md, "Actuator limits"): the observer and the law's state are
/// fed the *applied* torque, not the commanded one. FASMDOB then estimates the physical
/// lumped disturbance `T` of (7) and nothing else, so `T̂` and the adaptive gain `χ̂` of
/// (11) do not wind up while an actuator is saturated; the saturation excess acts on the
/// sliding variable only while it lasts, and the fixed-time chain is applied from the last
/// saturation instant (a certificate's `after_saturation` proof).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Actuators {
    /// `τ̄ᵢ` (N·m or N), one per coordinate, `+∞` for an unlimited one; empty: no limit.
    pub torque_limit: Vec<f64>,
    /// `|τᵢ(t_k) − τᵢ(t_{k−1})| ≤ rᵢ·T_s` (N·m/s), sampled mode only, from `τ = 0` before
    /// the first sample; empty: no rate limit.
    pub rate_limit: Vec<f64>,
}

/// What the controller measures in sampled mode: `q` quantized by the encoder step after
/// white Gaussian noise is added, `q̇` with white Gaussian noise. Empty vectors (or zeros)
/// mean exact measurements.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensors {
    /// Encoder step `Δᵢ` (rad or m): `q̃ᵢ = Δᵢ·round((qᵢ + nᵢ)/Δᵢ)`.
    pub quantization: Vec<f64>,
    /// Standard deviation of the noise on `q` (rad or m).
    pub noise_q: Vec<f64>,
    /// Standard deviation of the noise on `q̇` (rad/s or m/s).
    pub noise_qd: Vec<f64>,
    /// Seed of the noise (a certificate gives every run its own stream).
    pub seed: u64,
}

impl Sensors {
    /// Whether the measurements are exact.
    pub fn is_exact(&self) -> bool {
        [&self.quantization, &self.noise_q, &self.noise_qd]
            .iter()
            .all(|v| v.iter().all(|x| *x == 0.0))
    }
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
    /// Actuator saturation and rate limit.
    pub actuators: Actuators,
    /// Measurement model (sampled mode).
    pub sensors: Sensors,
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
            actuators: Actuators::default(),
            sensors: Sensors::default(),
        }
    }
}

/// The most fixed steps (RK4) or control samples a run may take: a step or a rate that
/// needs more (`dt = 1e-300`, `rate_hz = 1e308`) is refused before the run, not left to
/// run for years. At about a microsecond a step, 10⁹ steps are already a quarter of an
/// hour; the paper's runs take 3·10⁵.
pub const MAX_STEPS: f64 = 1e9;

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
                if self.duration / dt > MAX_STEPS {
                    return bad(format!(
                        "dt = {dt} gives more than MAX_STEPS = {MAX_STEPS:e} steps"
                    ));
                }
            }
            Integrator::Dopri5(o) => o.validate().map_err(SimError::Config)?,
        }
        if let ControlMode::Sampled { rate_hz } = self.mode {
            if !(rate_hz.is_finite() && rate_hz > 0.0) {
                return bad(format!("rate_hz = {rate_hz} must be finite and > 0"));
            }
            if self.duration * rate_hz > MAX_STEPS {
                return bad(format!(
                    "rate_hz = {rate_hz} gives more than MAX_STEPS = {MAX_STEPS:e} samples"
                ));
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
        self.validate_loop()?;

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

/// A setting's name, its values, the test each must pass, and why.
type LoopCheck<'a> = (&'a str, &'a [f64], fn(f64) -> bool, &'a str);

impl SimConfig {
    /// Checks the actuator and sensor settings that do not depend on `N`.
    fn validate_loop(&self) -> Result<(), SimError> {
        let a = &self.actuators;
        let z = &self.sensors;
        let checks: [LoopCheck<'_>; 5] = [
            (
                "torque_limit",
                &a.torque_limit,
                |v| v > 0.0,
                "must be > 0 (inf: no limit)",
            ),
            (
                "torque_rate_limit",
                &a.rate_limit,
                |v| v.is_finite() && v > 0.0,
                "must be finite and > 0",
            ),
            (
                "quantization",
                &z.quantization,
                |v| v.is_finite() && v >= 0.0,
                "must be finite and >= 0",
            ),
            (
                "noise_q",
                &z.noise_q,
                |v| v.is_finite() && v >= 0.0,
                "must be finite and >= 0",
            ),
            (
                "noise_qd",
                &z.noise_qd,
                |v| v.is_finite() && v >= 0.0,
                "must be finite and >= 0",
            ),
        ];
        for (name, v, ok, why) in checks {
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !ok(**x)) {
                return Err(SimError::Config(format!("{name}[{i}] = {x}: {why}")));
            }
        }
        let sampled = matches!(self.mode, ControlMode::Sampled { .. });
        if !sampled && !a.rate_limit.is_empty() {
            return Err(SimError::Config(
                "a torque rate limit needs sampled mode (the rate is applied between control samples)".into(),
            ));
        }
        if !sampled && !z.is_exact() {
            return Err(SimError::Config(
                "quantization and measurement noise need sampled mode (the controller measures at its samples)".into(),
            ));
        }
        Ok(())
    }
}
