//! Simulation scenarios: a TOML file (or flags) naming the model, controller, gains,
//! initial state, reference, disturbance, uncertainty, integrator and metrics.
//!
//! ```toml
//! name = "case1"
//! model = "paper_robot"
//! duration = 30.0
//!
//! [controller]
//! law = "nftsmc"              # nftsmc | ftc | fxtntsmc
//! observer = "fasmdob"        # fasmdob | fasmdob-fixed-gain | ftdob | none
//! observer_surface = "derivative"  # derivative | as-printed (FASMDOB (9))
//! acceleration = "plant"      # plant | estimated (q̈ fed to FASMDOB; estimated needs sampled mode)
//!
//! [gains]
//! file = "../gains/synthesized_60s.toml"   # optional gain file (relative to this file)
//! [gains.surface]             # overrides of the gain file, or of Table 2 without one
//! big_b1 = 0.1                # a number applies to every coordinate
//!
//! [initial]
//! e = [-0.3, 0.3, 0.3]        # or q = [...]; velocities: qd = [...] or ed = [...]
//! qd = [0.0, 0.0, 0.0]
//!
//! [reference]
//! kind = "paper"              # (44) | harmonic (offset + sin·sin(ωt) + cos·cos(ωt)) | hold
//! [disturbance]
//! kind = "paper"              # (45) | harmonic | none; `scale` multiplies it
//! [uncertainty]
//! nominal_factor = 0.8        # H0 = 0.8 H, C0 = 0.8 C
//! plant_params = { link1_mass = 4.4 }   # URDF numbers of the true plant
//! [simulation]
//! integrator = "rk4"          # rk4 | dopri5
//! dt = 1e-4
//! mode = "continuous"         # continuous | sampled (ZOH at rate_hz)
//! ```
//!
//! Every table rejects unknown keys; errors name the file, the field and the value.
//! `gains.file` is a gain file in the format of [`crate::gains_file`] (what `verify
//! synthesize` writes and `verify check` reads); a relative path is taken from the
//! scenario file's directory (from the working directory for `--gains` and `--set`), and
//! it is stored as an absolute path, so the scenario copy written next to the results
//! still names it. The `[gains.*]` tables then override single fields of that file.
//! Gains not given are Table 2 (observer, surface, reaching law) or the documented
//! defaults of the baselines ([`FtcGains::default_choice`],
//! [`FxtntsmcGains::paper_like`], [`DEFAULT_FTDOB_BOUND`]).

use crate::plot;
use crate::sim::{
    self, ClosedLoop, ControlMode, DivergenceBounds, Dopri5Options, InitialState, Integrator,
    MetricWindows, Metrics, RunStats, SimConfig, SimError, TimeSeries,
};
use fxt_control::nftsmc::{
    fasmdob_nftsmc, ftc, ftdob_nftsmc, fxtntsmc, nftsmc_fixed_gain, nftsmc_without_observer,
};
use fxt_control::paper::{self, PaperGains};
use fxt_control::{
    AccelerationSource, ArctanReachingGains, Controller, Dynamics, Fasmdob, FasmdobGains, FtcGains,
    Ftdob, FtdobGains, FxtntsmcGains, GainError, NftsmGains, NoObserver, ObserverSurface,
    Reference, Scaled,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------

/// A scenario that cannot be read or is invalid.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File name.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or type error (the message shows the line and the key).
    #[error("{file}: {message}")]
    Parse {
        /// File name.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// `gains.file` could not be loaded.
    #[error("{file}: gains.file: {source}")]
    GainFile {
        /// Scenario file name.
        file: String,
        /// Why the gain file was rejected (names the gain file, section, field, value).
        #[source]
        source: Box<crate::gains_file::GainFileError>,
    },
    /// A value is out of range or inconsistent.
    #[error("{file}: {field} = {value}: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// Dotted field path, e.g. `simulation.dt`.
        field: String,
        /// The offending value.
        value: String,
        /// What is wrong.
        message: String,
    },
}

impl ScenarioError {
    fn invalid(
        file: &str,
        field: impl Into<String>,
        value: impl fmt::Display,
        message: impl Into<String>,
    ) -> Self {
        ScenarioError::Invalid {
            file: file.to_string(),
            field: field.into(),
            value: value.to_string(),
            message: message.into(),
        }
    }

    /// The dotted field path for `Invalid` errors.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { field, .. } => Some(field),
            ScenarioError::GainFile { .. } => Some("gains.file"),
            _ => None,
        }
    }
}

/// A scenario run that failed: bad scenario or a simulation that stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Invalid scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The simulation stopped (divergence, singular inertia, controller error).
    #[error("{name}: simulation stopped: {source}")]
    Sim {
        /// Scenario name.
        name: String,
        /// Why.
        #[source]
        source: Box<SimError>,
    },
    /// Writing outputs failed.
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// What failed.
        message: String,
    },
}

// ---------------------------------------------------------------------------------------
// Per-coordinate values
// ---------------------------------------------------------------------------------------

/// A number (for every coordinate) or an array (one per coordinate).
#[derive(Clone, Debug, PartialEq)]
pub enum PerCoord {
    /// Same value for all coordinates.
    All(f64),
    /// One value per coordinate.
    Each(Vec<f64>),
}

impl PerCoord {
    /// As an array of the model's size; `field` names it in errors.
    pub fn to_array<const N: usize>(
        &self,
        file: &str,
        field: &str,
    ) -> Result<[f64; N], ScenarioError> {
        let a = match self {
            PerCoord::All(v) => [*v; N],
            PerCoord::Each(v) => {
                if v.len() != N {
                    return Err(ScenarioError::invalid(
                        file,
                        field,
                        format!("{v:?}"),
                        format!("has {} values; the model has {N} coordinates", v.len()),
                    ));
                }
                core::array::from_fn(|i| v[i])
            }
        };
        if let Some(x) = a.iter().find(|x| !x.is_finite()) {
            return Err(ScenarioError::invalid(file, field, x, "must be finite"));
        }
        Ok(a)
    }
}

impl fmt::Display for PerCoord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PerCoord::All(v) => write!(f, "{v}"),
            PerCoord::Each(v) => write!(f, "{v:?}"),
        }
    }
}

impl Serialize for PerCoord {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PerCoord::All(v) => s.serialize_f64(*v),
            PerCoord::Each(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for PerCoord {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PerCoord;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an array of numbers (one per coordinate)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<PerCoord, E> {
                Ok(PerCoord::All(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<PerCoord, E> {
                Ok(PerCoord::All(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<PerCoord, E> {
                Ok(PerCoord::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<PerCoord, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<Num>()? {
                    out.push(x.0);
                }
                Ok(PerCoord::Each(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// A number written as TOML integer or float.
struct Num(f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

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
/// 0.88) by a factor of about six (see `SIMULATION.md`).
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

overrides! {
    /// `[gains.observer]`: FASMDOB (8)–(11).
    ObserverOverrides => FasmdobGains, "observer" {
        omega_obs, zeta, delta, vartheta, k_a, alpha_s, beta_s, eta, gamma, k_s, mu, k1,
    }
}
overrides! {
    /// `[gains.surface]`: NFTSM surface (13)–(16).
    SurfaceOverrides => NftsmGains, "surface" { k1, k2, k3, b1, g1, g2, big_b1, omega_e }
}
overrides! {
    /// `[gains.reaching]`: arctan reaching law (18)–(19).
    ReachingOverrides => ArctanReachingGains, "reaching" { k4, l1, l2, v1, v2, l3, l4, v3 }
}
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
    /// FASMDOB.
    #[serde(default, skip_serializing_if = "ObserverOverrides::is_empty")]
    pub observer: ObserverOverrides,
    /// NFTSM surface.
    #[serde(default, skip_serializing_if = "SurfaceOverrides::is_empty")]
    pub surface: SurfaceOverrides,
    /// Reaching law.
    #[serde(default, skip_serializing_if = "ReachingOverrides::is_empty")]
    pub reaching: ReachingOverrides,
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
    /// The paper's (44) (reference) or (45) (disturbance).
    #[default]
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
    /// Factor applied to the whole disturbance.
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for DisturbanceSpec {
    fn default() -> Self {
        Self {
            kind: SignalKind::Paper,
            offset: None,
            sin: None,
            cos: None,
            omega: None,
            scale: 1.0,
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
}

fn default_factor() -> f64 {
    paper::NOMINAL_FACTOR
}

impl Default for UncertaintySpec {
    fn default() -> Self {
        Self {
            nominal_factor: default_factor(),
            plant_params: BTreeMap::new(),
            nominal_params: BTreeMap::new(),
        }
    }
}

/// Integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Fixed-step RK4.
    #[default]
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
    /// Integrator.
    #[serde(default)]
    pub integrator: IntegratorKind,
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
            integrator: IntegratorKind::Rk4,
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

/// `[metrics]` (defaults: [`MetricWindows::default`]).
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

// ---------------------------------------------------------------------------------------
// Loading, overriding, validating
// ---------------------------------------------------------------------------------------

impl Scenario {
    /// Parses TOML text; `file` names the source in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let sc: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        sc.validate(file)?;
        Ok(sc)
    }

    /// Reads and parses a scenario file; the name defaults to the file stem.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::load_with(path, &[])
    }

    /// Reads a scenario file and applies `key.path=value` overrides (`--set`) before
    /// parsing, so overrides are checked exactly like file contents.
    pub fn load_with(path: &Path, sets: &[String]) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
        let mut sc = Self::from_toml_with(&text, &file, sets)?;
        if sc.name.is_none() {
            sc.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        if let Some(g) = &sc.gains.file {
            // Relative to the scenario file; `--gains` paths arrive absolute already.
            let dir = path.parent().unwrap_or(Path::new(""));
            sc.gains.file = Some(absolute(&dir.join(g)));
        }
        Ok(sc)
    }

    /// Parses TOML text with `key.path=value` overrides.
    pub fn from_toml_with(text: &str, file: &str, sets: &[String]) -> Result<Self, ScenarioError> {
        if sets.is_empty() {
            return Self::from_toml_str(text, file);
        }
        let mut table: toml::Table = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        for s in sets {
            apply_set(&mut table, s, file)?;
        }
        let merged = toml::to_string(&table).map_err(|e| ScenarioError::Parse {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        // Errors name the file and say that flags changed it (an error in an override
        // names its own key); with no file text, everything came from the command line.
        let label = if text.trim().is_empty() {
            file.to_string()
        } else {
            format!("{file} (with command-line overrides)")
        };
        Self::from_toml_str(&merged, &label)
    }

    /// As TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise scenario: {e}\n"))
    }

    /// The scenario's name (default `"scenario"`).
    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("scenario")
    }

    /// Checks every value that does not depend on the model size.
    pub fn validate(&self, file: &str) -> Result<(), ScenarioError> {
        let inv = |field: &str, value: &dyn fmt::Display, msg: &str| {
            Err(ScenarioError::invalid(file, field, value, msg))
        };
        let pos = |field: &str, v: f64| -> Result<(), ScenarioError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                inv(field, &v, "must be finite and > 0")
            }
        };
        if fxt_generated::MODELS.iter().all(|m| m.name != self.model) {
            let names: Vec<&str> = fxt_generated::MODELS.iter().map(|m| m.name).collect();
            return inv(
                "model",
                &format!("{:?}", self.model),
                &format!("unknown model; generated models: {}", names.join(", ")),
            );
        }
        pos("duration", self.duration)?;
        let s = &self.simulation;
        pos("simulation.dt", s.dt)?;
        if s.dt > self.duration {
            return inv("simulation.dt", &s.dt, "must not exceed duration");
        }
        pos("simulation.rate_hz", s.rate_hz)?;
        pos("simulation.record_interval", s.record_interval)?;
        for (f, v) in [
            ("simulation.rtol", s.rtol),
            ("simulation.atol", s.atol),
            ("simulation.h_init", s.h_init),
            ("simulation.h_min", s.h_min),
            ("simulation.h_max", s.h_max),
            ("simulation.max_abs_q", s.max_abs_q),
            ("simulation.max_abs_qd", s.max_abs_qd),
            ("simulation.max_abs_tau", s.max_abs_tau),
        ] {
            if let Some(v) = v {
                pos(f, v)?;
            }
        }
        if s.mode == ModeKind::Sampled && s.integrator == IntegratorKind::Rk4 {
            let n = (1.0 / (s.rate_hz * s.dt)).round();
            if n < 1.0 || (n * s.dt * s.rate_hz - 1.0).abs() > 1e-9 {
                return inv(
                    "simulation.dt",
                    &s.dt,
                    &format!(
                        "must divide the sample period 1/rate_hz = {} in sampled mode",
                        1.0 / s.rate_hz
                    ),
                );
            }
        }
        let c = &self.controller;
        if c.acceleration == AccelKind::Estimated {
            if s.mode != ModeKind::Sampled {
                return inv(
                    "controller.acceleration",
                    &"\"estimated\"",
                    "needs simulation.mode = \"sampled\" (the estimator runs at the control rate)",
                );
            }
            if c.acceleration_cutoff_hz.is_nan() || c.acceleration_cutoff_hz <= 0.0 {
                return inv(
                    "controller.acceleration_cutoff_hz",
                    &c.acceleration_cutoff_hz,
                    "must be > 0 (inf = no filtering)",
                );
            }
        }
        let u = &self.uncertainty;
        pos("uncertainty.nominal_factor", u.nominal_factor)?;
        for (w, f) in [
            (self.metrics.error_window, "metrics.error_window"),
            (self.metrics.torque_window, "metrics.torque_window"),
            (self.metrics.estimation_window, "metrics.estimation_window"),
        ] {
            if let Some([a, b]) = w {
                if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
                    return inv(
                        f,
                        &format!("[{a}, {b}]"),
                        "must be [start, end] with 0 <= start < end",
                    );
                }
            }
        }
        for (f, v) in [
            ("metrics.error_threshold", self.metrics.error_threshold),
            (
                "metrics.estimation_threshold",
                self.metrics.estimation_threshold,
            ),
        ] {
            if let Some(v) = v {
                pos(f, v)?;
            }
        }
        if !(self.disturbance.scale.is_finite()) {
            return inv(
                "disturbance.scale",
                &self.disturbance.scale,
                "must be finite",
            );
        }
        if self.reference.kind == SignalKind::None {
            return inv(
                "reference.kind",
                &"\"none\"",
                "a reference needs paper, harmonic or hold",
            );
        }
        for (name, spec) in [
            ("reference", &self.reference),
            ("disturbance", &self.disturbance.as_signal()),
        ] {
            if let Some(w) = spec.omega {
                if !w.is_finite() {
                    return inv(&format!("{name}.omega"), &w, "must be finite");
                }
            }
            let extra = match spec.kind {
                SignalKind::Paper | SignalKind::None => [
                    ("offset", spec.offset.is_some()),
                    ("sin", spec.sin.is_some()),
                    ("cos", spec.cos.is_some()),
                    ("omega", spec.omega.is_some()),
                ]
                .into_iter()
                .find(|(_, set)| *set),
                SignalKind::Hold => [
                    ("sin", spec.sin.is_some()),
                    ("cos", spec.cos.is_some()),
                    ("omega", spec.omega.is_some()),
                ]
                .into_iter()
                .find(|(_, set)| *set),
                SignalKind::Harmonic => None,
            };
            if let Some((f, _)) = extra {
                return inv(
                    &format!("{name}.{f}"),
                    &"(set)",
                    &format!("not used by {name}.kind = {:?}", kind_name(spec.kind)),
                );
            }
        }
        let i = &self.initial;
        if i.q.is_some() && i.e.is_some() {
            return inv(
                "initial.e",
                &i.e.as_ref().map(|v| v.to_string()).unwrap_or_default(),
                "give either initial.q or initial.e, not both",
            );
        }
        if i.qd.is_some() && i.ed.is_some() {
            return inv(
                "initial.ed",
                &i.ed.as_ref().map(|v| v.to_string()).unwrap_or_default(),
                "give either initial.qd or initial.ed, not both",
            );
        }
        Ok(())
    }

    /// The simulator settings.
    pub fn sim_config(&self, record: bool) -> SimConfig {
        let s = &self.simulation;
        let d = Dopri5Options::default();
        let integrator = match s.integrator {
            IntegratorKind::Rk4 => Integrator::Rk4 { dt: s.dt },
            IntegratorKind::Dopri5 => Integrator::Dopri5(Dopri5Options {
                rtol: s.rtol.unwrap_or(d.rtol),
                atol: s.atol.unwrap_or(d.atol),
                h_init: s.h_init.unwrap_or(d.h_init),
                h_min: s.h_min.unwrap_or(d.h_min),
                h_max: s.h_max.unwrap_or(d.h_max),
            }),
        };
        let mode = match s.mode {
            ModeKind::Continuous => ControlMode::Continuous,
            ModeKind::Sampled => ControlMode::Sampled { rate_hz: s.rate_hz },
        };
        let w = MetricWindows::default();
        let m = &self.metrics;
        let b = DivergenceBounds::default();
        SimConfig {
            duration: self.duration,
            integrator,
            mode,
            record_interval: record.then_some(s.record_interval),
            windows: MetricWindows {
                error: m.error_window.map(|[a, b]| (a, b)).unwrap_or(w.error),
                torque: m.torque_window.map(|[a, b]| (a, b)).unwrap_or(w.torque),
                estimation: m
                    .estimation_window
                    .map(|[a, b]| (a, b))
                    .unwrap_or(w.estimation),
                error_threshold: m.error_threshold.unwrap_or(w.error_threshold),
                estimation_threshold: m.estimation_threshold.unwrap_or(w.estimation_threshold),
            },
            bounds: DivergenceBounds {
                max_abs_q: s.max_abs_q.unwrap_or(b.max_abs_q),
                max_abs_qd: s.max_abs_qd.unwrap_or(b.max_abs_qd),
                max_abs_tau: s.max_abs_tau.unwrap_or(b.max_abs_tau),
            },
        }
    }
}

impl DisturbanceSpec {
    fn as_signal(&self) -> SignalSpec {
        SignalSpec {
            kind: self.kind,
            offset: self.offset.clone(),
            sin: self.sin.clone(),
            cos: self.cos.clone(),
            omega: self.omega,
        }
    }
}

fn kind_name(k: SignalKind) -> &'static str {
    match k {
        SignalKind::Paper => "paper",
        SignalKind::Harmonic => "harmonic",
        SignalKind::Hold => "hold",
        SignalKind::None => "none",
    }
}

/// Applies one `a.b.c=value` override to a TOML table. The value is parsed as TOML
/// (`1e-4`, `[0.1, 0.2, 0.3]`, `"sampled"`, `true`); anything that is not valid TOML is
/// taken as a string.
pub fn apply_set(table: &mut toml::Table, set: &str, file: &str) -> Result<(), ScenarioError> {
    let Some((key, raw)) = set.split_once('=') else {
        return Err(ScenarioError::invalid(
            file,
            "--set",
            set,
            "expected key.path=value",
        ));
    };
    let key = key.trim();
    let raw = raw.trim();
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(ScenarioError::invalid(
            file,
            "--set",
            set,
            "empty key segment",
        ));
    }
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(ScenarioError::invalid(
                    file,
                    key,
                    raw,
                    format!("`{p}` is not a table"),
                ))
            }
        };
    }
    t.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Resolved settings for a model of size N
// ---------------------------------------------------------------------------------------

/// Table 2 value of coordinate `i` for a model with `N` coordinates (coordinates past the
/// third repeat the third).
fn widen<const N: usize>(a: [f64; 3]) -> [f64; N] {
    core::array::from_fn(|i| a[i.min(2)])
}

macro_rules! widen_struct {
    ($src:expr, $ty:ident { $($f:ident),* } $( keep { $($k:ident),* } )?) => {{
        let s = $src;
        $ty { $( $f: widen(s.$f), )* $( $( $k: s.$k, )* )? }
    }};
}

/// Table 2 (and the baselines' defaults) for a model with `N` coordinates.
pub fn default_gains<const N: usize>() -> PaperGains<N> {
    let t = PaperGains::paper_table2();
    PaperGains {
        observer: widen_struct!(
            t.observer,
            FasmdobGains {
                omega_obs,
                zeta,
                delta,
                vartheta,
                k_a,
                alpha_s,
                beta_s,
                eta,
                gamma,
                k_s,
                mu,
                k1
            }
        ),
        surface: widen_struct!(
            t.surface,
            NftsmGains {
                k1,
                k2,
                k3,
                b1,
                g1,
                g2,
                big_b1,
                omega_e
            }
        ),
        reaching: widen_struct!(
            t.reaching,
            ArctanReachingGains {
                k4,
                l1,
                l2,
                v1,
                v2,
                l3,
                l4,
                v3
            }
        ),
    }
}

fn default_fxtntsmc<const N: usize>() -> FxtntsmcGains<N> {
    widen_struct!(
        FxtntsmcGains::paper_like(),
        FxtntsmcGains {
            alpha1,
            beta1,
            r1,
            r,
            mu,
            alpha2,
            beta2,
            r2,
            r3,
            k_sw
        }
    )
}

/// All gains of a scenario, resolved for `N` coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolvedGains<const N: usize> {
    /// Observer, surface and reaching law.
    pub paper: PaperGains<N>,
    /// FTDOB.
    pub ftdob: FtdobGains<N>,
    /// FTC (46).
    pub ftc: FtcGains<N>,
    /// FXTNTSMC.
    pub fxtntsmc: FxtntsmcGains<N>,
    /// Fixed `χ̂` (Fig. 7).
    pub fixed_chi: [f64; N],
}

impl<const N: usize> ResolvedGains<N> {
    /// Defaults with the scenario's overrides.
    pub fn resolve(sc: &Scenario, file: &str) -> Result<Self, ScenarioError> {
        let g = &sc.gains;
        let mut paper = match &g.file {
            Some(path) => crate::gains_file::load::<N>(path, &sc.model).map_err(|source| {
                ScenarioError::GainFile {
                    file: file.to_string(),
                    source: Box::new(source),
                }
            })?,
            None => default_gains::<N>(),
        };
        g.observer.apply(file, &mut paper.observer)?;
        g.surface.apply(file, &mut paper.surface)?;
        g.reaching.apply(file, &mut paper.reaching)?;
        let mut ftc = FtcGains::<N>::default_choice();
        g.ftc.apply(file, &mut ftc)?;
        let mut fxt = default_fxtntsmc::<N>();
        g.fxtntsmc.apply(file, &mut fxt)?;
        let bound = match &g.ftdob.bound {
            Some(b) => b.to_array::<N>(file, "gains.ftdob.bound")?,
            None => [DEFAULT_FTDOB_BOUND; N],
        };
        let mut ftdob = FtdobGains::from_derivative_bound(bound, 0.0);
        let explicit = FtdobOverrides {
            k1: g.ftdob.k1.clone(),
            k2: g.ftdob.k2.clone(),
            mu: g.ftdob.mu.clone(),
        };
        explicit.apply(file, &mut ftdob)?;
        let fixed_chi = match &sc.controller.fixed_chi {
            Some(c) => c.to_array::<N>(file, "controller.fixed_chi")?,
            None => [DEFAULT_FIXED_CHI; N],
        };
        Ok(Self {
            paper,
            ftdob,
            ftc,
            fxtntsmc: fxt,
            fixed_chi,
        })
    }
}

/// `offset + a_sin·sin(ωt) + a_cos·cos(ωt)` with its derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic<const N: usize> {
    /// Constant part.
    pub offset: [f64; N],
    /// Amplitude of `sin(ωt)`.
    pub a_sin: [f64; N],
    /// Amplitude of `cos(ωt)`.
    pub a_cos: [f64; N],
    /// `ω` (rad/s).
    pub omega: f64,
}

impl<const N: usize> Harmonic<N> {
    /// Value, first and second derivative at `t`.
    #[inline]
    pub fn reference(&self, t: f64) -> Reference<N> {
        let (s, c) = fxt_control::math::sin_cos(self.omega * t);
        let w = self.omega;
        let mut r = Reference {
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        };
        for i in 0..N {
            r.q[i] = self.offset[i] + self.a_sin[i] * s + self.a_cos[i] * c;
            r.qd[i] = w * (self.a_sin[i] * c - self.a_cos[i] * s);
            r.qdd[i] = -w * w * (self.a_sin[i] * s + self.a_cos[i] * c);
        }
        r
    }

    /// Value at `t`.
    #[inline]
    pub fn value(&self, t: f64) -> [f64; N] {
        let (s, c) = fxt_control::math::sin_cos(self.omega * t);
        core::array::from_fn(|i| self.offset[i] + self.a_sin[i] * s + self.a_cos[i] * c)
    }

    /// Every coefficient multiplied by `k`.
    pub fn scaled(mut self, k: f64) -> Self {
        for i in 0..N {
            self.offset[i] *= k;
            self.a_sin[i] *= k;
            self.a_cos[i] *= k;
        }
        self
    }
}

/// The paper's reference (44) as a [`Harmonic`] (`ω = 1`).
pub fn paper_reference<const N: usize>() -> Harmonic<N> {
    Harmonic {
        offset: widen([0.0, -0.3, 0.0]),
        a_sin: widen([0.1, 0.1, 0.1]),
        a_cos: widen([0.3, 0.0, -0.3]),
        omega: 1.0,
    }
}

/// The paper's disturbance (45) as a [`Harmonic`] (`ω = 0.25`).
pub fn paper_disturbance<const N: usize>() -> Harmonic<N> {
    Harmonic {
        offset: [8.0; N],
        a_sin: widen([3.0, 0.0, 0.0]),
        a_cos: widen([0.0, 3.0, 3.0]),
        omega: 0.25,
    }
}

fn harmonic<const N: usize>(
    spec: &SignalSpec,
    file: &str,
    section: &str,
    paper: Harmonic<N>,
) -> Result<Harmonic<N>, ScenarioError> {
    let arr = |v: &Option<PerCoord>, f: &str| -> Result<[f64; N], ScenarioError> {
        match v {
            Some(v) => v.to_array::<N>(file, &format!("{section}.{f}")),
            None => Ok([0.0; N]),
        }
    };
    Ok(match spec.kind {
        SignalKind::Paper => paper,
        SignalKind::None => Harmonic {
            offset: [0.0; N],
            a_sin: [0.0; N],
            a_cos: [0.0; N],
            omega: 0.0,
        },
        SignalKind::Hold => Harmonic {
            offset: arr(&spec.offset, "offset")?,
            a_sin: [0.0; N],
            a_cos: [0.0; N],
            omega: 0.0,
        },
        SignalKind::Harmonic => Harmonic {
            offset: arr(&spec.offset, "offset")?,
            a_sin: arr(&spec.sin, "sin")?,
            a_cos: arr(&spec.cos, "cos")?,
            omega: spec.omega.unwrap_or(1.0),
        },
    })
}

fn params_with<const P: usize>(
    base: [f64; P],
    names: &[&str; P],
    overrides: &BTreeMap<String, f64>,
    file: &str,
    section: &str,
) -> Result<[f64; P], ScenarioError> {
    let mut a = base;
    for (k, v) in overrides {
        let field = format!("uncertainty.{section}.{k}");
        let Some(i) = names.iter().position(|n| n == k) else {
            return Err(ScenarioError::invalid(
                file,
                field,
                v,
                format!(
                    "unknown parameter; the model's parameters are: {}",
                    names.join(", ")
                ),
            ));
        };
        if !v.is_finite() {
            return Err(ScenarioError::invalid(file, field, v, "must be finite"));
        }
        a[i] = *v;
    }
    Ok(a)
}

fn gain_err(file: &str, e: GainError) -> ScenarioError {
    ScenarioError::invalid(
        file,
        format!("gains ({}.{}[{}])", e.gains, e.field, e.index),
        e.value,
        e.to_string(),
    )
}

// ---------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------

/// What a scenario run produced (model size erased).
#[derive(Clone, Debug)]
pub struct ScenarioRun {
    /// Scenario name.
    pub name: String,
    /// Controller name (e.g. `FASMDOB-NFTSMC`).
    pub controller: String,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Figures of merit.
    pub metrics: Metrics,
    /// Counters and wall time.
    pub stats: RunStats,
    /// Recorded time series (if requested).
    pub series: Option<TimeSeries>,
    /// Whether the plant and nominal model were the constant-folded `Specialized` code.
    pub specialized: bool,
}

/// Runs a scenario; `record` keeps the time series.
pub fn run(sc: &Scenario, file: &str, record: bool) -> Result<ScenarioRun, RunError> {
    sc.validate(file)?;
    let model = sc.model.as_str();
    fxt_generated::with_model!(model, m => {
        const N: usize = m::DOF;
        let u = &sc.uncertainty;
        let urdf = m::Params::default().to_array();
        let pp = params_with(urdf, &m::Params::FIELD_NAMES, &u.plant_params, file, "plant_params")?;
        let np = params_with(urdf, &m::Params::FIELD_NAMES, &u.nominal_params, file, "nominal_params")?;
        let coords: Vec<String> = m::COORDINATES.iter().map(|s| s.to_string()).collect();
        if pp == urdf && np == urdf {
            // Constant-folded code for both (the common case; ~35 % faster dynamics).
            let nominal = Scaled::new(m::Specialized, u.nominal_factor).map_err(|e| gain_err(file, e))?;
            run_models::<N, _, _>(sc, file, record, &m::Specialized, &nominal, coords, true)
        } else {
            let plant = m::Model::new(m::Params::from_array(pp));
            let nominal = m::Model::new(m::Params::from_array(np).with_inertia_scaled(u.nominal_factor));
            run_models::<N, _, _>(sc, file, record, &plant, &nominal, coords, false)
        }
    })
    .unwrap_or_else(|| {
        Err(ScenarioError::invalid(file, "model", &sc.model, "unknown model").into())
    })
}

#[allow(clippy::too_many_arguments)]
fn run_models<const N: usize, P, NM>(
    sc: &Scenario,
    file: &str,
    record: bool,
    plant: &P,
    nominal: &NM,
    coordinates: Vec<String>,
    specialized: bool,
) -> Result<ScenarioRun, RunError>
where
    P: Dynamics<N>,
    NM: Dynamics<N> + Clone,
{
    let g = ResolvedGains::<N>::resolve(sc, file)?;
    let ge = |e: GainError| RunError::from(gain_err(file, e));
    let reference = harmonic::<N>(&sc.reference, file, "reference", paper_reference())?;
    let dist = harmonic::<N>(
        &sc.disturbance.as_signal(),
        file,
        "disturbance",
        paper_disturbance(),
    )?
    .scaled(sc.disturbance.scale);
    let c = &sc.controller;
    let surface = match c.observer_surface {
        SurfaceKind::Derivative => ObserverSurface::Derivative,
        SurfaceKind::AsPrinted => ObserverSurface::AsPrinted,
    };
    let accel = match c.acceleration {
        AccelKind::Plant => AccelerationSource::Plant,
        AccelKind::Estimated => AccelerationSource::Estimated {
            cutoff_hz: c.acceleration_cutoff_hz,
        },
    };
    let fasmdob = Fasmdob::new(g.paper.observer)
        .map_err(ge)?
        .with_surface(surface)
        .with_acceleration(accel);
    let fixed = Fasmdob::fixed_gain(g.paper.observer, g.fixed_chi)
        .map_err(ge)?
        .with_surface(surface)
        .with_acceleration(accel);
    let ftdob = Ftdob::new(g.ftdob).map_err(ge)?;
    let init = initial_state::<N>(sc, file, &reference.reference(0.0))?;
    let cfg = sc.sim_config(record);
    let env = Env {
        sc,
        plant,
        nominal,
        reference: &reference,
        disturbance: &dist,
        init,
        cfg,
        coordinates,
        specialized,
    };
    let nom = || nominal.clone();
    let p = &g.paper;
    use LawKind as L;
    use ObserverKind as O;
    match (c.law, c.observer) {
        (L::Nftsmc, O::Fasmdob) => {
            env.execute(&fasmdob_nftsmc(nom(), p).map_err(ge)?.with_observer(fasmdob))
        }
        (L::Nftsmc, O::FasmdobFixedGain) => env.execute(
            &nftsmc_fixed_gain(nom(), p, g.fixed_chi)
                .map_err(ge)?
                .with_observer(fixed),
        ),
        (L::Nftsmc, O::Ftdob) => {
            env.execute(&ftdob_nftsmc(nom(), &g.ftdob, &p.surface, &p.reaching).map_err(ge)?)
        }
        (L::Nftsmc, O::None) => {
            env.execute(&nftsmc_without_observer(nom(), &p.surface, &p.reaching).map_err(ge)?)
        }
        (L::Ftc, O::Fasmdob) => env.execute(&ftc(nom(), &g.ftc, fasmdob).map_err(ge)?),
        (L::Ftc, O::FasmdobFixedGain) => env.execute(&ftc(nom(), &g.ftc, fixed).map_err(ge)?),
        (L::Ftc, O::Ftdob) => env.execute(&ftc(nom(), &g.ftc, ftdob).map_err(ge)?),
        (L::Ftc, O::None) => env.execute(&ftc(nom(), &g.ftc, NoObserver).map_err(ge)?),
        (L::Fxtntsmc, O::Fasmdob) => {
            env.execute(&fxtntsmc(nom(), &g.fxtntsmc, fasmdob).map_err(ge)?)
        }
        (L::Fxtntsmc, O::FasmdobFixedGain) => {
            env.execute(&fxtntsmc(nom(), &g.fxtntsmc, fixed).map_err(ge)?)
        }
        (L::Fxtntsmc, O::Ftdob) => env.execute(&fxtntsmc(nom(), &g.fxtntsmc, ftdob).map_err(ge)?),
        (L::Fxtntsmc, O::None) => {
            env.execute(&fxtntsmc(nom(), &g.fxtntsmc, NoObserver).map_err(ge)?)
        }
    }
}

fn initial_state<const N: usize>(
    sc: &Scenario,
    file: &str,
    r0: &Reference<N>,
) -> Result<InitialState<N>, ScenarioError> {
    let i = &sc.initial;
    let q = match (&i.q, &i.e) {
        (Some(q), _) => q.to_array::<N>(file, "initial.q")?,
        (None, Some(e)) => {
            let e = e.to_array::<N>(file, "initial.e")?;
            core::array::from_fn(|k| r0.q[k] + e[k])
        }
        (None, None) => [0.0; N],
    };
    let qd = match (&i.qd, &i.ed) {
        (Some(v), _) => v.to_array::<N>(file, "initial.qd")?,
        (None, Some(e)) => {
            let e = e.to_array::<N>(file, "initial.ed")?;
            core::array::from_fn(|k| r0.qd[k] + e[k])
        }
        (None, None) => [0.0; N],
    };
    Ok(InitialState { q, qd })
}

struct Env<'a, const N: usize, P, NM> {
    sc: &'a Scenario,
    plant: &'a P,
    nominal: &'a NM,
    reference: &'a Harmonic<N>,
    disturbance: &'a Harmonic<N>,
    init: InitialState<N>,
    cfg: SimConfig,
    coordinates: Vec<String>,
    specialized: bool,
}

impl<const N: usize, P: Dynamics<N>, NM: Dynamics<N>> Env<'_, N, P, NM> {
    fn execute<C: Controller<N>>(self, ctrl: &C) -> Result<ScenarioRun, RunError> {
        let reference = |t: f64| self.reference.reference(t);
        let disturbance = |t: f64| self.disturbance.value(t);
        let cl = ClosedLoop {
            plant: self.plant,
            nominal: self.nominal,
            controller: ctrl,
            reference: &reference,
            disturbance: &disturbance,
        };
        let out = sim::simulate(&cl, &self.init, &self.cfg).map_err(|source| RunError::Sim {
            name: self.sc.name().to_string(),
            source: Box::new(source),
        })?;
        let coords: Vec<&str> = self.coordinates.iter().map(|s| s.as_str()).collect();
        let series =
            (!out.records.is_empty()).then(|| TimeSeries::from_records(&out.records, &coords));
        Ok(ScenarioRun {
            name: self.sc.name().to_string(),
            controller: ctrl.name().to_string(),
            coordinates: self.coordinates,
            metrics: out.metrics,
            stats: out.stats,
            series,
            specialized: self.specialized,
        })
    }
}

// ---------------------------------------------------------------------------------------
// `verify simulate`
// ---------------------------------------------------------------------------------------

/// Arguments of `verify simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); without it, the paper's Case 1 defaults.
    pub scenario: Option<PathBuf>,
    /// Override any scenario field: `--set simulation.dt=5e-5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Scenario name (output file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Gain file (observer, surface, reaching law), e.g. from `verify synthesize`.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Model.
    #[arg(long)]
    pub model: Option<String>,
    /// Tracking law: nftsmc | ftc | fxtntsmc.
    #[arg(long)]
    pub law: Option<String>,
    /// Observer: fasmdob | fasmdob-fixed-gain | ftdob | none.
    #[arg(long)]
    pub observer: Option<String>,
    /// Simulated time (s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Integrator: rk4 | dopri5.
    #[arg(long)]
    pub integrator: Option<String>,
    /// RK4 step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// continuous | sampled.
    #[arg(long)]
    pub mode: Option<String>,
    /// Control rate of the sampled mode (Hz).
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Initial positions, comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q0: Option<Vec<f64>>,
    /// Initial tracking errors, comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub e0: Option<Vec<f64>>,
    /// Initial velocities, comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd0: Option<Vec<f64>>,
    /// Disturbance: paper | none.
    #[arg(long)]
    pub disturbance: Option<String>,
    /// Nominal model factor (H0 = k H).
    #[arg(long)]
    pub nominal_factor: Option<f64>,
    /// Output directory (default `out/<name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Skip the PNG/SVG figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Skip the CSV.
    #[arg(long)]
    pub no_csv: bool,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `p` made absolute against the working directory (unchanged if that fails, e.g. for an
/// empty path; loading then reports the path as given).
fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// A flag's number as a TOML float (`nan`, `inf` included, so that validation, not the
/// TOML parser, reports them).
fn toml_f64(x: f64) -> String {
    toml::Value::Float(x).to_string()
}

fn toml_list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| toml_f64(x)).collect();
    format!("[{}]", parts.join(", "))
}

impl SimulateArgs {
    /// The flags as `--set` overrides (flags win over `--set`, which wins over the file).
    fn sets(&self) -> Vec<String> {
        let mut s = self.set.clone();
        let q = |v: &str| toml::Value::String(v.to_string()).to_string();
        if let Some(v) = &self.name {
            s.push(format!("name={}", q(v)));
        }
        if let Some(v) = &self.model {
            s.push(format!("model={}", q(v)));
        }
        if let Some(p) = &self.gains {
            let p = absolute(p).display().to_string();
            s.push(format!("gains.file={}", toml::Value::String(p)));
        }
        if let Some(v) = &self.law {
            s.push(format!("controller.law={}", q(v)));
        }
        if let Some(v) = &self.observer {
            s.push(format!("controller.observer={}", q(v)));
        }
        if let Some(v) = self.duration {
            s.push(format!("duration={}", toml_f64(v)));
        }
        if let Some(v) = &self.integrator {
            s.push(format!("simulation.integrator={}", q(v)));
        }
        if let Some(v) = self.dt {
            s.push(format!("simulation.dt={}", toml_f64(v)));
        }
        if let Some(v) = &self.mode {
            s.push(format!("simulation.mode={}", q(v)));
        }
        if let Some(v) = self.rate_hz {
            s.push(format!("simulation.rate_hz={}", toml_f64(v)));
        }
        if let Some(v) = &self.q0 {
            s.push(format!("initial.q={}", toml_list(v)));
        }
        if let Some(v) = &self.e0 {
            s.push(format!("initial.e={}", toml_list(v)));
        }
        if let Some(v) = &self.qd0 {
            s.push(format!("initial.qd={}", toml_list(v)));
        }
        if let Some(v) = &self.disturbance {
            s.push(format!("disturbance.kind={}", q(v)));
        }
        if let Some(v) = self.nominal_factor {
            s.push(format!("uncertainty.nominal_factor={}", toml_f64(v)));
        }
        s
    }

    /// The scenario these arguments describe.
    pub fn scenario(&self) -> Result<(Scenario, String), ScenarioError> {
        let sets = self.sets();
        match &self.scenario {
            Some(p) => Ok((Scenario::load_with(p, &sets)?, p.display().to_string())),
            None => {
                let file = "(command line)";
                let mut sc = Scenario::from_toml_with("", file, &sets)?;
                if sc.name.is_none() {
                    sc.name = Some("simulation".into());
                }
                Ok((sc, file.to_string()))
            }
        }
    }
}

fn fmt_vec(v: &[f64], prec: usize) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:>11.prec$e}")).collect();
    parts.join(" ")
}

/// Human-readable metrics table.
pub fn format_metrics(m: &Metrics) -> String {
    let mut s = String::new();
    let mut row = |name: &str, v: Option<&Vec<f64>>, unit: &str| {
        let cells = v.map(|v| fmt_vec(v, 3)).unwrap_or_else(|| "—".into());
        s.push_str(&format!("  {name:<34} {cells}  {unit}\n"));
    };
    row(
        "convergence time (|e| <= thr)",
        Some(&m.convergence_time),
        "s",
    );
    row("mean |e| (error window)", m.mean_abs_error.as_ref(), "rad");
    row("max |e| (error window)", m.max_abs_error.as_ref(), "rad");
    row("peak torque (signed)", Some(&m.peak_torque), "N m");
    row(
        "mean |tau| (torque window)",
        m.mean_abs_torque.as_ref(),
        "N m",
    );
    row(
        "observer convergence time",
        m.observer_convergence_time.as_ref(),
        "s",
    );
    row(
        "mean |T - T_hat| (est. window)",
        m.mean_abs_estimation_error.as_ref(),
        "rad/s^2",
    );
    if m.converged.iter().any(|c| !c) {
        s.push_str("  (some coordinates had |e| above the threshold at the end of the run)\n");
    }
    s
}

/// `verify simulate`: runs the scenario, writes CSV and figures, prints the metrics.
pub fn simulate_command(args: &SimulateArgs) -> Result<(), RunError> {
    let (sc, file) = args.scenario()?;
    let want_csv = sc.output.csv && !args.no_csv;
    let want_plots = sc.output.plots && !args.no_plots;
    let run = run(&sc, &file, want_csv || want_plots)?;
    let dir = args
        .out
        .clone()
        .or_else(|| sc.output.dir.clone())
        .unwrap_or_else(|| PathBuf::from("out").join(sc.name()));
    let mut written: Vec<PathBuf> = Vec::new();
    if want_csv || want_plots {
        std::fs::create_dir_all(&dir).map_err(|e| RunError::Output {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
        let toml_path = dir.join(format!("{}.scenario.toml", sc.name()));
        std::fs::write(&toml_path, sc.to_toml()).map_err(|e| RunError::Output {
            path: toml_path.display().to_string(),
            message: e.to_string(),
        })?;
        written.push(toml_path);
    }
    if let Some(series) = &run.series {
        if want_csv {
            let p = dir.join(format!("{}.csv", sc.name()));
            let f = std::fs::File::create(&p).map_err(|e| RunError::Output {
                path: p.display().to_string(),
                message: e.to_string(),
            })?;
            series
                .write_csv(std::io::BufWriter::new(f))
                .map_err(|e| RunError::Output {
                    path: p.display().to_string(),
                    message: e.to_string(),
                })?;
            written.push(p);
        }
        if want_plots {
            let title = format!("{} ({})", sc.name(), run.controller);
            let files =
                plot::figures(series, &dir, sc.name(), &title).map_err(|e| RunError::Output {
                    path: dir.display().to_string(),
                    message: e.to_string(),
                })?;
            written.extend(files);
        }
    }
    if args.json {
        let v = serde_json::json!({
            "scenario": sc.name(),
            "controller": run.controller,
            "coordinates": run.coordinates,
            "metrics": run.metrics,
            "stats": run.stats,
            "files": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        println!(
            "{}: {} on {}, {} s, {:?} / {:?}",
            sc.name(),
            run.controller,
            sc.model,
            sc.duration,
            run_mode_label(&sc),
            sc.simulation.integrator
        );
        println!("  coordinates: {}", run.coordinates.join(", "));
        print!("{}", format_metrics(&run.metrics));
        println!(
            "  {} steps ({} rejected, {} forced), {} rhs evaluations, wall time {:.3} s",
            run.stats.steps,
            run.stats.rejected,
            run.stats.forced,
            run.stats.rhs_evaluations,
            run.stats.wall_time.as_secs_f64()
        );
        for p in &written {
            println!("  wrote {}", p.display());
        }
    }
    Ok(())
}

fn run_mode_label(sc: &Scenario) -> String {
    match sc.simulation.mode {
        ModeKind::Continuous => "continuous".into(),
        ModeKind::Sampled => format!("sampled at {} Hz", sc.simulation.rate_hz),
    }
}
