//! The scenario file's tables.

use super::{PerCoord, ScenarioError};
use fxt_control::{FtcGains, FtdobGains, FxtntsmcGains};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

// ---------------------------------------------------------------------------------------
// Scenario structure
// ---------------------------------------------------------------------------------------

/// A complete scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (output file stem); default: the file stem.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Generated model (`verify models`).
    #[serde(default = "default_model")]
    pub model: String,
    /// Simulated time (s).
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// Controller choice.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// Gain overrides.
    #[serde(default, skip_serializing_if = "GainsSpec::is_empty")]
    pub gains: GainsSpec,
    /// Initial state.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Reference trajectory.
    #[serde(default)]
    pub reference: SignalSpec,
    /// External disturbance.
    #[serde(default)]
    pub disturbance: DisturbanceSpec,
    /// Model uncertainty.
    #[serde(default)]
    pub uncertainty: UncertaintySpec,
    /// Integrator and control mode.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// Metric windows.
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// Outputs of `verify simulate`.
    #[serde(default)]
    pub output: OutputSpec,
    /// What the gains must achieve (`verify synthesize`, `check`, `certify`).
    #[serde(default, skip_serializing_if = "RequirementSpec::is_empty")]
    pub requirement: RequirementSpec,
    /// The initial states a certificate samples and the disturbance estimate covers.
    #[serde(default, skip_serializing_if = "InitialSetSpec::is_empty")]
    pub initial_set: InitialSetSpec,
    /// What the controller measures (sampled mode).
    #[serde(default, skip_serializing_if = "SensorSpec::is_empty")]
    pub sensors: SensorSpec,
}

/// `[sensors]`: the measurement model of the sampled loop (`verify/sim` `Sensors`):
/// encoder quantization of `q`, white Gaussian noise on `q` and `q̇`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Encoder step (rad or m; a number or one per coordinate), e.g. `2π/2²⁰`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantization: Option<PerCoord>,
    /// Standard deviation of the noise on `q` (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_q: Option<PerCoord>,
    /// Standard deviation of the noise on `q̇` (rad/s or m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_qd: Option<PerCoord>,
    /// Seed of the noise (default 0; a certificate gives each run its own stream).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl SensorSpec {
    /// `true` if nothing is set.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

fn default_model() -> String {
    "paper_robot".into()
}
fn default_duration() -> f64 {
    30.0
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: None,
            description: None,
            model: default_model(),
            duration: default_duration(),
            controller: ControllerSpec::default(),
            gains: GainsSpec::default(),
            initial: InitialSpec::default(),
            reference: SignalSpec::default(),
            disturbance: DisturbanceSpec::default(),
            uncertainty: UncertaintySpec::default(),
            simulation: SimulationSpec::default(),
            metrics: MetricsSpec::default(),
            output: OutputSpec::default(),
            requirement: RequirementSpec::default(),
            initial_set: InitialSetSpec::default(),
            sensors: SensorSpec::default(),
        }
    }
}

/// Tracking law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// NFTSM surface (13) + arctan reaching law (18): the paper's (21).
    #[default]
    Nftsmc,
    /// FTC (46) of ref. \[21\].
    Ftc,
    /// FXTNTSMC of ref. \[37\] (Zuo 2015 form).
    Fxtntsmc,
}

/// Disturbance observer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObserverKind {
    /// FASMDOB (8)–(11), adaptive `χ̂`.
    #[default]
    Fasmdob,
    /// FASMDOB with `χ̂ ≡ fixed_chi` (Fig. 7).
    FasmdobFixedGain,
    /// Super-twisting FTDOB (`mu = 0`) or its uniform FXTDOB extension (`mu > 0`).
    Ftdob,
    /// No observer, `T̂ ≡ 0` (Case 3).
    None,
}

/// Reading of FASMDOB's surface (9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceKind {
    /// `σ` with `dê/dt` (Appendix (A2)); needs `q̈`.
    #[default]
    Derivative,
    /// (9) as printed.
    AsPrinted,
}

/// Where FASMDOB's `q̈` comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AccelKind {
    /// The plant's acceleration.
    #[default]
    Plant,
    /// Low-passed backward difference of sampled `q̇` (sampled mode only).
    Estimated,
}

/// `[controller]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Tracking law.
    #[serde(default)]
    pub law: LawKind,
    /// Observer.
    #[serde(default)]
    pub observer: ObserverKind,
    /// FASMDOB surface reading.
    #[serde(default)]
    pub observer_surface: SurfaceKind,
    /// FASMDOB acceleration source.
    #[serde(default)]
    pub acceleration: AccelKind,
    /// Cutoff of the acceleration estimator (Hz); `inf` = raw difference.
    #[serde(default = "default_cutoff")]
    pub acceleration_cutoff_hz: f64,
    /// Fixed switching gain of `fasmdob-fixed-gain` (default [`DEFAULT_FIXED_CHI`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed_chi: Option<PerCoord>,
}

fn default_cutoff() -> f64 {
    100.0
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self {
            law: LawKind::default(),
            observer: ObserverKind::default(),
            observer_surface: SurfaceKind::default(),
            acceleration: AccelKind::default(),
            acceleration_cutoff_hz: default_cutoff(),
            fixed_chi: None,
        }
    }
}

/// Fixed `χ̂` of the Fig. 7 baseline when the scenario gives none. The paper does not
/// state its value; 1 (rad/s³) is above the steady-state `|Ṫᵢ|` of Case 1 (at most 0.17,
/// 0.27, 0.88 over 5–30 s), the condition for the sliding mode of (10) to exist.
pub const DEFAULT_FIXED_CHI: f64 = 1.0;

/// FTDOB derivative bound `L` (k₁ = 1.5√L, k₂ = 1.1L) when the scenario gives none. The
/// paper gives no FTDOB gains; `L = 5` exceeds the steady-state `|Ṫᵢ|` of Case 1 (at most
/// 0.88) by a factor of about six (see `docs/paper-reproduction.md`).
pub const DEFAULT_FTDOB_BOUND: f64 = 5.0;

macro_rules! overrides {
    (
        $(#[$meta:meta])*
        $name:ident => $target:ident, $section:literal {
            $( $field:ident ),* $(,)?
        }
        $( scalars { $( $sf:ident : $sty:ty ),* $(,)? } )?
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $(
                #[allow(missing_docs)]
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $field: Option<PerCoord>,
            )*
            $( $(
                #[allow(missing_docs)]
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $sf: Option<$sty>,
            )* )?
        }

        impl $name {
            /// Writes the given fields into `g`.
            pub fn apply<const N: usize>(&self, file: &str, g: &mut $target<N>) -> Result<(), ScenarioError> {
                $(
                    if let Some(v) = &self.$field {
                        g.$field = v.to_array::<N>(file, concat!("gains.", $section, ".", stringify!($field)))?;
                    }
                )*
                $( $(
                    if let Some(v) = self.$sf {
                        g.$sf = v;
                    }
                )* )?
                Ok(())
            }

            /// `true` if nothing is overridden.
            pub fn is_empty(&self) -> bool {
                *self == Self::default()
            }
        }
    };
}

/// `[gains.observer]`, `[gains.surface]`, `[gains.reaching]`: single fields of the gain
/// file (or of the default gains), keyed exactly as in gain files
/// ([`crate::gains_file::FIELDS`]: `B1`, `K_a`, `omega_e`, …), a number or one per coordinate.
pub type GainOverrides = BTreeMap<String, PerCoord>;

overrides! {
    /// `[gains.ftc]`: FTC (46).
    FtcOverrides => FtcGains, "ftc" { a, n_gain, h_s1, h_s2, h_s3 }
    scalars { p: u32, q: u32, rho_s: f64, sigma_s: f64, s1_0_min: f64, kappa_max: f64 }
}
overrides! {
    /// `[gains.fxtntsmc]`: FXTNTSMC.
    FxtntsmcOverrides => FxtntsmcGains, "fxtntsmc" {
        alpha1, beta1, r1, r, mu, alpha2, beta2, r2, r3, k_sw,
    }
}
overrides! {
    /// `[gains.ftdob]`: explicit super-twisting gains (after `bound`).
    FtdobOverrides => FtdobGains, "ftdob" { k1, k2, mu }
    scalars { }
}

/// `[gains]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// Gain file for the observer, surface and reaching law (module docs); the tables
    /// below override its fields.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// FASMDOB (8)–(11).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub observer: GainOverrides,
    /// NFTSM surface (13)–(16).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub surface: GainOverrides,
    /// Arctan reaching law (18)–(19).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub reaching: GainOverrides,
    /// FTC (46).
    #[serde(default, skip_serializing_if = "FtcOverrides::is_empty")]
    pub ftc: FtcOverrides,
    /// FXTNTSMC.
    #[serde(default, skip_serializing_if = "FxtntsmcOverrides::is_empty")]
    pub fxtntsmc: FxtntsmcOverrides,
    /// FTDOB: `bound` sets `k₁ = 1.5√L`, `k₂ = 1.1L`; then explicit `k1`, `k2`, `mu`.
    #[serde(default, skip_serializing_if = "FtdobSpec::is_empty")]
    pub ftdob: FtdobSpec,
}

impl GainsSpec {
    /// `true` if nothing is overridden.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// `[gains.ftdob]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FtdobSpec {
    /// Derivative bound `L` (default [`DEFAULT_FTDOB_BOUND`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bound: Option<PerCoord>,
    /// Explicit `k₁`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k1: Option<PerCoord>,
    /// Explicit `k₂`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k2: Option<PerCoord>,
    /// Uniform-extension weight `μ` (0 = finite-time STA, > 0 = FXTDOB).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<PerCoord>,
}

impl FtdobSpec {
    /// `true` if nothing is overridden.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// `[initial]`: `q` or `e = q − q_d(0)`; `qd` or `ed = q̇ − q̇_d(0)`. Default `q = q̇ = 0`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// `q(0)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<PerCoord>,
    /// `e(0)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e: Option<PerCoord>,
    /// `q̇(0)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<PerCoord>,
    /// `ė(0)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ed: Option<PerCoord>,
}

/// Kind of a time signal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SignalKind {
    /// The model's documented default ([`super::signals`]): the paper's (44)/(45) for
    /// `paper_robot`, per-coordinate harmonics sized from the model otherwise.
    #[default]
    Model,
    /// The paper's (44) (reference) or (45) (disturbance); 3-coordinate models only.
    Paper,
    /// `offset + sin·sin(ωt) + cos·cos(ωt)`.
    Harmonic,
    /// Constant `offset` (reference: a set-point).
    Hold,
    /// Zero (disturbance only).
    None,
}

/// `[reference]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalSpec {
    /// Kind.
    #[serde(default)]
    pub kind: SignalKind,
    /// Constant part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<PerCoord>,
    /// Amplitude of `sin(ωt)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sin: Option<PerCoord>,
    /// Amplitude of `cos(ωt)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cos: Option<PerCoord>,
    /// `ω` (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
}

/// `[disturbance]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Kind.
    #[serde(default)]
    pub kind: SignalKind,
    /// Constant part (N·m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<PerCoord>,
    /// Amplitude of `sin(ωt)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sin: Option<PerCoord>,
    /// Amplitude of `cos(ωt)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cos: Option<PerCoord>,
    /// `ω` (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Factor applied to the whole disturbance (its amplitude).
    #[serde(default = "one")]
    pub scale: f64,
    /// Factor applied to its frequency (`ω → speed·ω`).
    #[serde(default = "one")]
    pub speed: f64,
    /// Certificates sample the disturbance's amplitude factor from this range.
    #[serde(default = "default_amplitude_range")]
    pub amplitude_range: [f64; 2],
    /// Certificates sample its frequency factor from this range.
    #[serde(default = "default_frequency_range")]
    pub frequency_range: [f64; 2],
}

fn default_amplitude_range() -> [f64; 2] {
    [0.5, 1.5]
}
fn default_frequency_range() -> [f64; 2] {
    [0.5, 2.0]
}

fn one() -> f64 {
    1.0
}

impl Default for DisturbanceSpec {
    fn default() -> Self {
        Self {
            kind: SignalKind::Model,
            offset: None,
            sin: None,
            cos: None,
            omega: None,
            scale: 1.0,
            speed: 1.0,
            amplitude_range: default_amplitude_range(),
            frequency_range: default_frequency_range(),
        }
    }
}

/// `[uncertainty]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySpec {
    /// `H₀ = k·H(nominal_params)`, `C₀ = k·C` (paper: 0.8).
    #[serde(default = "default_factor")]
    pub nominal_factor: f64,
    /// URDF numbers of the true plant that differ from the URDF (`Params` field names).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub plant_params: BTreeMap<String, f64>,
    /// URDF numbers of the nominal model before scaling.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub nominal_params: BTreeMap<String, f64>,
    /// Certificates sample `nominal_factor` from this range (the uncertainty class).
    #[serde(default = "default_factor_range")]
    pub nominal_factor_range: [f64; 2],
}

fn default_factor_range() -> [f64; 2] {
    [0.7, 1.0]
}

fn default_factor() -> f64 {
    fxt_control::paper::NOMINAL_FACTOR
}

impl Default for UncertaintySpec {
    fn default() -> Self {
        Self {
            nominal_factor: default_factor(),
            plant_params: BTreeMap::new(),
            nominal_params: BTreeMap::new(),
            nominal_factor_range: default_factor_range(),
        }
    }
}

/// Integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Fixed-step RK4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
}

/// Control mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModeKind {
    /// Controller at every integrator stage.
    #[default]
    Continuous,
    /// Controller at `rate_hz` with zero-order hold.
    Sampled,
}

/// `[simulation]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Integrator; `None`: [`SimulationSpec::integrator_kind`]'s default for the mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<IntegratorKind>,
    /// RK4 step (s).
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// DOPRI5 relative tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// DOPRI5 absolute tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// DOPRI5 first step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h_init: Option<f64>,
    /// DOPRI5 smallest step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h_min: Option<f64>,
    /// DOPRI5 largest step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h_max: Option<f64>,
    /// Continuous or sampled.
    #[serde(default)]
    pub mode: ModeKind,
    /// Control rate of the sampled mode (Hz).
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Recording interval of the time series (s).
    #[serde(default = "default_record")]
    pub record_interval: f64,
    /// Divergence bound on `|q|`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_abs_q: Option<f64>,
    /// Divergence bound on `|q̇|`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_abs_qd: Option<f64>,
    /// Divergence bound on `|τ|`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_abs_tau: Option<f64>,
}

impl SimulationSpec {
    /// The integrator: the one named, else RK4 at `dt` for the continuous-time loop and
    /// adaptive DOPRI5 for the sampled loop.
    ///
    /// **Decision: DOPRI5 holds the plant between control samples by default.** In the
    /// sampled loop the torque is constant over a sample, so the plant's ODE is smooth
    /// there and an error-controlled step covers it in a few steps where RK4 at `dt` takes
    /// `1/(rate·dt)` (10 at 1 kHz and 1e-4 s). On the paper robot's flown loop the
    /// certificate of 256 runs is the same with either (same verdicts, failures and
    /// instants, margins within 4.7e-8 relative) and the sweep 2.9× faster
    /// (`the_dopri5_hold_certifies_the_flown_loop_as_rk4_at_1e_4_does`, docs/benchmarks.md).
    /// A certificate re-runs its runs closest to each limit with RK4 at `dt` throughout, and
    /// reports the change. The continuous-time loop keeps RK4: there the controller is
    /// evaluated at every stage, and the adaptive step would change the closed loop it
    /// samples.
    pub fn integrator_kind(&self) -> IntegratorKind {
        self.integrator.unwrap_or(match self.mode {
            ModeKind::Continuous => IntegratorKind::Rk4,
            ModeKind::Sampled => IntegratorKind::Dopri5,
        })
    }
}

fn default_dt() -> f64 {
    1e-4
}
fn default_rate() -> f64 {
    1000.0
}
fn default_record() -> f64 {
    1e-3
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            integrator: None,
            dt: default_dt(),
            rtol: None,
            atol: None,
            h_init: None,
            h_min: None,
            h_max: None,
            mode: ModeKind::Continuous,
            rate_hz: default_rate(),
            record_interval: default_record(),
            max_abs_q: None,
            max_abs_qd: None,
            max_abs_tau: None,
        }
    }
}

/// `[metrics]` (defaults: [`crate::sim::MetricWindows::default`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    /// `[start, end]` of the tracking-error means (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_window: Option<[f64; 2]>,
    /// `[start, end]` of the torque mean (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_window: Option<[f64; 2]>,
    /// `[start, end]` of the estimation-error mean (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimation_window: Option<[f64; 2]>,
    /// `|e|` threshold of the convergence time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_threshold: Option<f64>,
    /// `|T − T̂|` threshold of the observer convergence time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimation_threshold: Option<f64>,
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output directory (default `out/<name>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dir: Option<PathBuf>,
    /// Write `<name>.csv`.
    #[serde(default = "yes")]
    pub csv: bool,
    /// Write PNG and SVG figures.
    #[serde(default = "yes")]
    pub plots: bool,
}

fn yes() -> bool {
    true
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            dir: None,
            csv: true,
            plots: true,
        }
    }
}

/// `[requirement]`: what the gains must achieve.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementSpec {
    /// Settling budget `T` (s): `|eᵢ| ≤ εᵢ` from `T` on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<f64>,
    /// Accuracy `ε` (rad or m, per coordinate; default [`DEFAULT_ACCURACY`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<PerCoord>,
    /// Actuator limit `|τᵢ| ≤ τ̄ᵢ` (N·m or N) that the plant applies as `sat(τ)`: a
    /// number, one per coordinate, `"urdf"` for the model's `<limit effort>` (and the
    /// manifest's `[effort]`; every coordinate must have one), or `"none"`. Default: the
    /// model's limits when every coordinate has one, else none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<TorqueLimitSpec>,
    /// Actuator rate limit (N·m/s or N/s; sampled mode), a number or one per coordinate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_rate_limit: Option<PerCoord>,
}

impl RequirementSpec {
    /// `true` if nothing is set.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// Default accuracy target `ε` (rad or m): the paper's convergence criterion (Section 5.1).
pub const DEFAULT_ACCURACY: f64 = 1e-3;

/// A torque limit: numbers, or a keyword.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TorqueLimitSpec {
    /// `"urdf"` or `"none"`.
    Urdf(UrdfKeyword),
    /// A number or one per coordinate.
    Values(PerCoord),
}

/// The keywords of a torque limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UrdfKeyword {
    /// The model's `<limit effort>` of each coordinate (all must state one).
    Urdf,
    /// No actuator limit (the paper's simulations).
    None,
}

/// `[initial_set]`: the initial states a certificate samples (and the disturbance
/// estimate covers). `q(0)` lies within the URDF's joint limits where it states them
/// (`limits = true`, the default), else `|e(0)| ≤ e_box`; `|q̇(0)| ≤ qd_box`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSetSpec {
    /// Use the URDF's joint limits where stated (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<bool>,
    /// `|e(0)|` box where no limit applies (default 1 rad, 0.1 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e_box: Option<PerCoord>,
    /// `|q̇(0)|` box (default 0.1 rad/s, 0.01 m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd_box: Option<PerCoord>,
}

impl InitialSetSpec {
    /// `true` if nothing is set.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}
