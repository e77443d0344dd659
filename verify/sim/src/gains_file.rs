//! Gain files: a TOML file with one section per gain group of the paper.
//!
//! ```toml
//! [observer]   # FASMDOB (8)-(11)
//! omega_obs = 15.0            # a number: the same value for every coordinate
//! mu = [7.0, 4.0, 5.0]        # an array: one value per coordinate (length = model DOF)
//! ...
//! [surface]    # NFTSM surface (13)-(16)
//! [reaching]   # arctangent reaching law (18)-(19)
//! ```
//!
//! Keys are the paper's symbols ([`FIELDS`] lists each with its role and equation). The
//! paper reuses `ω` for the observer gain (8) and for the threshold of (14), and prints
//! `θ` for Table 2's `ϑ`: here they are `omega_obs`, `omega_e` and `vartheta`. The lower-case
//! `k1` (leakage of χ̂, (11)) is in `[observer]`, the upper-case `K1` (13) in `[surface]`.
//!
//! **Values.** A number is broadcast to every coordinate (Table 2 writes `15I₃ₓ₃`); an array
//! must have exactly as many entries as the model has coordinates. Integers are accepted as
//! numbers. Every value must be finite (TOML allows `nan` and `inf`; they are rejected).
//!
//! **Errors** ([`GainFileError`]) name the file, the section, the field and the offending
//! value (and the index for arrays): unknown or missing sections and fields, wrong types,
//! wrong lengths, non-finite values. Loading stops at the first error. Unknown keys are
//! rejected (the effect of serde's `deny_unknown_fields`), but by walking the parsed table
//! against [`FIELDS`] rather than by a derived struct, so that the error can quote the
//! unknown key's value and the list of expected keys; the same table drives
//! [`to_toml`], so reading and writing cannot drift apart.
//!
//! Range checks (the paper's conditions on gains) are *not* load errors: `verify check`
//! reports them all. A file is loadable if it is well formed.
//!
//! **Optional sections** (what `verify synthesize` writes next to the gains, and what
//! `verify check` and `verify certify` then use unless told otherwise):
//!
//! ```toml
//! [constants]     # the proof constants the bounds use
//! gamma0 = 0.5    # (27)-(29)
//! rho_v = 0.5     # (A12)-(A14)
//! eta_s = 0.5     # (42)-(43)
//! [premise]       # the disturbance bounds the regions assume (on the window t >= T_v + T_m)
//! t_max = [...]   # |T_i| <= t_max_i
//! t_rate_max = [...]  # rate of T_i at the time scale (bounds::PREMISE_TIME_SCALE)
//! t_jump = [...]      # jump of T_i within one cell of that scale (default 0)
//! time_scale = 0.1    # the time scale (s), in (0, 1] (default 0.01)
//! [requirement]   # what the gains were synthesised for
//! budget = 3.0    # s
//! accuracy = 1e-3 # rad or m, a number or one per coordinate
//! torque_limit = [...]  # optional
//! ```

use crate::assumptions::{DisturbanceBounds, ProofConstants};
use crate::source::{Loaded, Source};
use fxt_control::paper::PaperGains;
use std::fmt::Write as _;
use std::path::Path;

/// One key of a gain file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldSpec {
    /// Section: `observer`, `surface` or `reaching`.
    pub section: &'static str,
    /// TOML key (the paper's symbol).
    pub key: &'static str,
    /// Field name in the `fxt_control` gain struct.
    pub control: &'static str,
    /// Role and equation.
    pub doc: &'static str,
}

/// Sections in file order, with a one-line description.
pub const SECTIONS: [(&str, &str); 3] = [
    ("observer", "FASMDOB disturbance observer (8)-(11)"),
    ("surface", "NFTSM sliding surface (13)-(16)"),
    ("reaching", "arctangent reaching law (18)-(19)"),
];

macro_rules! fields {
    ($( $sec:ident . $fld:ident => $key:literal : $doc:literal ; )*) => {
        /// Every key of a gain file, in file order.
        pub const FIELDS: &[FieldSpec] = &[
            $( FieldSpec { section: stringify!($sec), key: $key, control: stringify!($fld), doc: $doc }, )*
        ];

        /// The gain array that `FIELDS[idx]` names.
        fn slot<const N: usize>(g: &PaperGains<N>, idx: usize) -> &[f64; N] {
            let mut k = 0usize;
            $( if idx == k { return &g.$sec.$fld; } k += 1; )*
            panic!("field index {idx} out of range ({k} fields)")
        }

        /// The gain array that `FIELDS[idx]` names, mutably.
        fn slot_mut<const N: usize>(g: &mut PaperGains<N>, idx: usize) -> &mut [f64; N] {
            let mut k = 0usize;
            $( if idx == k { return &mut g.$sec.$fld; } k += 1; )*
            panic!("field index {idx} out of range ({k} fields)")
        }
    };
}

fields! {
    observer.omega_obs => "omega_obs": "omega in (8): gain of sig^delta(e_hat) in phi_dot (printed omega; not the threshold omega_e of (14)); > 0";
    observer.zeta => "zeta": "zeta in (8): gain of sig^vartheta(e_hat); > 0";
    observer.delta => "delta": "delta in (8): exponent of the omega_obs term; > 0";
    observer.vartheta => "vartheta": "vartheta in (8) (printed theta): exponent of the zeta term; 0 < vartheta < 1";
    observer.k_a => "K_a": "K_a in (8): linear gain on e_hat; > 0";
    observer.alpha_s => "alpha_s": "alpha_s in (10): gain of sig^eta(sigma); > 0; T_v uses K_v1 = min(alpha_s 2^((eta+1)/2), 1) (A10)";
    observer.beta_s => "beta_s": "beta_s in (10): gain of sig^gamma(sigma); > 0; T_v uses K_v2 = min(beta_s 2^((gamma+1)/2), 1) (A10)";
    observer.eta => "eta": "eta in (10): high exponent; > 1";
    observer.gamma => "gamma": "gamma in (10): low exponent; 0 < gamma < 1";
    observer.k_s => "K_s": "K_s in (10): linear gain on sigma; > 0; T_v uses K_v3 = min(2 K_s, 2 k1) (A10)";
    observer.mu => "mu": "mu in (11): learning rate of the adaptive gain chi_hat; > 0";
    observer.k1 => "k1": "k1 in (11): leakage of chi_hat (lower-case k1, not the surface's K1); > 0";
    surface.k1 => "K1": "K1 in (13): linear gain on e; > 0; K1 + K3*H1 > 0 keeps e = 0 attracting inside |e| < omega_e";
    surface.k2 => "K2": "K2 in (13): gain of sig^b1(e); > 0";
    surface.k3 => "K3": "K3 in (13): gain of the piecewise Xi1(e) (14); > 0";
    surface.b1 => "b1": "b1 in (13): exponent of the fast term; > 1";
    surface.g1 => "g1": "g1 in (14): terminal exponent of Xi1 for |e| >= omega_e; 0.5 < g1 < 1";
    surface.g2 => "g2": "g2 in (14): exponent of the inner branch of Xi1 for |e| < omega_e; 1 < g2 < 2";
    surface.big_b1 => "B1": "B1 in Psi(e) = 1 + B1 cos(pi e/(2 omega_e)) (14); 0 <= B1 < 2(g2-1)/pi";
    surface.omega_e => "omega_e": "omega_e: threshold |e| < omega_e of the inner branch of (14) (printed omega_i; Table 2 omega_1..3); > 0";
    reaching.k4 => "K4": "K4 in (18): linear reaching gain; > 0; K5 = 2 K4 in (26)";
    reaching.l1 => "L1": "L1 in (18): weight of (L1/P(s)) sig^v1(s); > 0";
    reaching.l2 => "L2": "L2 in (18): weight of (L2/P(s)) sig^v2(s); > 0";
    reaching.v1 => "v1": "v1 in (18): low exponent; 0 < v1 < 1";
    reaching.v2 => "v2": "v2 in (18): high exponent; > 1";
    reaching.l3 => "L3": "L3 in P(s) = L3 (pi/2 - arctan(L4 |s|^v3)) (19); > 2/pi";
    reaching.l4 => "L4": "L4 in (19): inner gain of the arctangent; > 0";
    reaching.v3 => "v3": "v3 in (19): exponent inside the arctangent; 0 < v3 <= 1";
}

/// Index into [`FIELDS`] of key `key` in `section` (`None` if there is no such key).
pub fn field_index(section: &str, key: &str) -> Option<usize> {
    FIELDS
        .iter()
        .position(|f| f.section == section && f.key == key)
}

/// The keys of `section`, comma-separated (for error messages).
pub fn section_keys(section: &str) -> String {
    FIELDS
        .iter()
        .filter(|f| f.section == section)
        .map(|f| f.key)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The values of field `FIELDS[idx]`.
pub fn field<const N: usize>(g: &PaperGains<N>, idx: usize) -> [f64; N] {
    *slot(g, idx)
}

/// Sets field `FIELDS[idx]` to `values`.
pub fn set_field<const N: usize>(g: &mut PaperGains<N>, idx: usize, values: [f64; N]) {
    *slot_mut(g, idx) = values;
}

/// The TOML key of a `fxt_control` field (`("surface", "big_b1")` → `"B1"`).
pub fn key_of(section: &str, control: &str) -> Option<&'static str> {
    FIELDS
        .iter()
        .find(|f| f.section == section && f.control == control)
        .map(|f| f.key)
}

/// A gain file that cannot be used. Every variant names the file; field errors name the
/// section, the field and the value.
#[derive(Debug, thiserror::Error)]
pub enum GainFileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// File.
        file: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML.
    #[error("{file}: not valid TOML: {message}")]
    Syntax {
        /// File.
        file: String,
        /// Parser message (with line and column).
        message: String,
    },
    /// A top-level key that is not a section of [`SECTIONS`].
    #[error("{file}: unknown section or key `{section}` = {value}; expected the sections [observer], [surface], [reaching] and optionally [constants], [premise], [requirement]")]
    UnknownSection {
        /// File.
        file: String,
        /// The key.
        section: String,
        /// Its value.
        value: String,
    },
    /// A section is missing.
    #[error("{file}: missing section [{section}]")]
    MissingSection {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
    },
    /// A key that is not in [`FIELDS`].
    #[error("{file}: [{section}] unknown field `{field}` = {value}; expected one of: {expected}")]
    UnknownField {
        /// File.
        file: String,
        /// Section.
        section: String,
        /// The unknown key.
        field: String,
        /// Its value.
        value: String,
        /// The keys of this section.
        expected: String,
    },
    /// A key of [`FIELDS`] is missing.
    #[error("{file}: [{section}] missing field `{field}` ({doc})")]
    MissingField {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// The missing key.
        field: &'static str,
        /// Its role.
        doc: &'static str,
    },
    /// Neither a number nor an array of numbers.
    #[error(
        "{file}: [{section}] {field} = {value}: expected a number or an array of {dof} numbers"
    )]
    WrongType {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// Key.
        field: &'static str,
        /// The value.
        value: String,
        /// Model DOF.
        dof: usize,
    },
    /// An array whose length is not the model's DOF.
    #[error("{file}: [{section}] {field} = {value} has {len} values; model `{model}` has {dof} coordinates")]
    WrongLength {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// Key.
        field: &'static str,
        /// The value.
        value: String,
        /// Its length.
        len: usize,
        /// Model name.
        model: String,
        /// Model DOF.
        dof: usize,
    },
    /// A negative value in an optional section (bounds, times, tolerances).
    #[error("{file}: [{section}] {field}[{index}] = {value} must be >= 0")]
    Negative {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// Key.
        field: &'static str,
        /// Coordinate.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A value outside its stated range.
    #[error("{file}: [{section}] {field} = {value} must be in {range}")]
    OutOfRange {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// Key.
        field: &'static str,
        /// The value.
        value: f64,
        /// The range, in words.
        range: String,
    },
    /// NaN or ±∞.
    #[error("{file}: [{section}] {field}[{index}] = {value} is not finite")]
    NonFinite {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// Key.
        field: &'static str,
        /// Coordinate.
        index: usize,
        /// The value.
        value: f64,
    },
}

impl GainFileError {
    /// The field the error is about, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::UnknownField { field, .. } => Some(field),
            Self::MissingField { field, .. }
            | Self::WrongType { field, .. }
            | Self::WrongLength { field, .. }
            | Self::Negative { field, .. }
            | Self::OutOfRange { field, .. }
            | Self::NonFinite { field, .. } => Some(field),
            Self::UnknownSection { section, .. } => Some(section),
            _ => None,
        }
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The optional sections (module docs).
pub const OPTIONAL_SECTIONS: [&str; 3] = ["constants", "premise", "requirement"];

/// What a synthesised gain set was made for (`[requirement]`): the requirement, and the
/// loop and initial set it was certified in, so that `verify certify --gains FILE` alone
/// re-runs that loop.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RequirementRecord {
    /// Settling budget (s).
    pub budget: Option<f64>,
    /// Accuracy per coordinate (rad or m).
    pub accuracy: Option<Vec<f64>>,
    /// Torque limit per coordinate.
    pub torque_limit: Option<Vec<f64>>,
    /// Actuator rate limit per coordinate (N·m/s).
    pub torque_rate_limit: Option<Vec<f64>>,
    /// Control rate (Hz) of the sampled loop; absent: the continuous-time ideal.
    pub control_rate: Option<f64>,
    /// Cutoff (Hz) of the `q̈` estimate fed to the observer; absent: the plant's `q̈`.
    pub acceleration_cutoff_hz: Option<f64>,
    /// Encoder quantization step per coordinate.
    pub quantization: Option<Vec<f64>>,
    /// Noise standard deviation on `q` per coordinate.
    pub noise_q: Option<Vec<f64>>,
    /// Noise standard deviation on `q̇` per coordinate.
    pub noise_qd: Option<Vec<f64>>,
    /// Half-widths of the initial box on `e(0)`; absent: the joint ranges.
    pub initial_error: Option<Vec<f64>>,
    /// Half-widths of the initial box on `q̇(0)`.
    pub initial_rate: Option<Vec<f64>>,
}

/// The keys of `[requirement]`.
pub const REQUIREMENT_KEYS: [&str; 11] = [
    "budget",
    "accuracy",
    "torque_limit",
    "torque_rate_limit",
    "control_rate",
    "acceleration_cutoff_hz",
    "quantization",
    "noise_q",
    "noise_qd",
    "initial_error",
    "initial_rate",
];

/// A gain file with its optional sections.
#[derive(Clone, Debug, PartialEq)]
pub struct GainFile<const N: usize> {
    /// The gains.
    pub gains: PaperGains<N>,
    /// `[constants]`.
    pub constants: Option<ProofConstants>,
    /// `[premise]`.
    pub premise: Option<DisturbanceBounds>,
    /// `[requirement]`.
    pub requirement: Option<RequirementRecord>,
}

/// The loop and initial set of experiment `x` as a `[requirement]` record (the
/// requirement's own budget, accuracy and torque limit left unset): what a synthesised
/// gain file records so that a certificate re-runs the same loop.
pub fn flown_loop_record<const N: usize>(
    experiment: &crate::scenario::Experiment<N>,
) -> RequirementRecord {
    use crate::scenario::AccelKind;
    use crate::sim::ControlMode;
    let sc = &experiment.scenario;
    let nonzero = |v: &Vec<f64>| (!v.is_empty() && v.iter().any(|x| *x != 0.0)).then(|| v.clone());
    let box_set = sc.initial_set.limits == Some(false);
    RequirementRecord {
        torque_rate_limit: experiment.requirement.torque_rate_limit.clone(),
        control_rate: match experiment.config.mode {
            ControlMode::Sampled { rate_hz } => Some(rate_hz),
            ControlMode::Continuous => None,
        },
        acceleration_cutoff_hz: (sc.controller.acceleration == AccelKind::Estimated)
            .then_some(sc.controller.acceleration_cutoff_hz),
        quantization: nonzero(&experiment.config.sensors.quantization),
        noise_q: nonzero(&experiment.config.sensors.noise_q),
        noise_qd: nonzero(&experiment.config.sensors.noise_qd),
        initial_error: box_set.then(|| {
            experiment
                .requirement
                .initial_error
                .iter()
                .map(|r| r[1])
                .collect()
        }),
        initial_rate: (!sc.initial_set.is_empty())
            .then(|| experiment.requirement.initial_velocity.clone()),
        ..RequirementRecord::default()
    }
}

/// Parses gain-file text for a model with `N` coordinates. `file` and `model` are used in
/// error messages only.
pub fn parse<const N: usize>(
    text: &str,
    file: &str,
    model: &str,
) -> Result<PaperGains<N>, GainFileError> {
    parse_file(text, file, model).map(|f| f.gains)
}

/// [`parse`] with the optional sections.
pub fn parse_file<const N: usize>(
    text: &str,
    file: &str,
    model: &str,
) -> Result<GainFile<N>, GainFileError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| GainFileError::Syntax {
            file: file.into(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
    check_sections(&table, file)?;
    let mut g = PaperGains::<N> {
        observer: zero_observer(),
        surface: zero_surface(),
        reaching: zero_reaching(),
    };
    for (section, _) in SECTIONS {
        let Some(sec) = table.get(section).and_then(|v| v.as_table()) else {
            return Err(GainFileError::MissingSection {
                file: file.into(),
                section,
            });
        };
        read_section(&mut g, sec, section, file, model)?;
    }
    let opt = Optional {
        table: &table,
        file,
        model,
    };
    Ok(GainFile {
        gains: g,
        constants: opt.constants()?,
        premise: opt.premise::<N>()?,
        requirement: opt.requirement::<N>()?,
    })
}

/// Checks that every top-level entry is a known section and a table.
fn check_sections(table: &toml::Table, file: &str) -> Result<(), GainFileError> {
    for (k, v) in table {
        let known = SECTIONS.iter().any(|(s, _)| s == k) || OPTIONAL_SECTIONS.contains(&k.as_str());
        if !known || !v.is_table() {
            return Err(GainFileError::UnknownSection {
                file: file.into(),
                section: k.clone(),
                value: v.to_string(),
            });
        }
    }
    Ok(())
}

/// Reads gain section `section` (table `sec`) into `g`: no unknown field, every field
/// present, each a number or `N` numbers, all finite.
fn read_section<const N: usize>(
    g: &mut PaperGains<N>,
    sec: &toml::Table,
    section: &'static str,
    file: &str,
    model: &str,
) -> Result<(), GainFileError> {
    let keys: Vec<&str> = FIELDS
        .iter()
        .filter(|f| f.section == section)
        .map(|f| f.key)
        .collect();
    if let Some((k, v)) = sec.iter().find(|(k, _)| !keys.contains(&k.as_str())) {
        return Err(GainFileError::UnknownField {
            file: file.into(),
            section: section.into(),
            field: k.clone(),
            value: v.to_string(),
            expected: keys.join(", "),
        });
    }
    for (idx, f) in FIELDS
        .iter()
        .enumerate()
        .filter(|(_, f)| f.section == section)
    {
        let Some(v) = sec.get(f.key) else {
            return Err(GainFileError::MissingField {
                file: file.into(),
                section,
                field: f.key,
                doc: f.doc,
            });
        };
        let values = field_values::<N>(v, f, section, file, model)?;
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(GainFileError::NonFinite {
                file: file.into(),
                section,
                field: f.key,
                index,
                value,
            });
        }
        slot_mut(g, idx).copy_from_slice(&values);
    }
    Ok(())
}

/// The `N` values of field `f`: an array of `N` numbers, or one number for all.
fn field_values<const N: usize>(
    v: &toml::Value,
    f: &FieldSpec,
    section: &'static str,
    file: &str,
    model: &str,
) -> Result<Vec<f64>, GainFileError> {
    let wrong_type = || GainFileError::WrongType {
        file: file.into(),
        section,
        field: f.key,
        value: v.to_string(),
        dof: N,
    };
    Ok(match v {
        toml::Value::Array(a) => {
            if a.len() != N {
                return Err(GainFileError::WrongLength {
                    file: file.into(),
                    section,
                    field: f.key,
                    value: v.to_string(),
                    len: a.len(),
                    model: model.into(),
                    dof: N,
                });
            }
            a.iter()
                .map(number)
                .collect::<Option<_>>()
                .ok_or_else(wrong_type)?
        }
        other => vec![number(other).ok_or_else(wrong_type)?; N],
    })
}

/// Reader of the optional sections.
struct Optional<'a> {
    table: &'a toml::Table,
    file: &'a str,
    model: &'a str,
}

impl Optional<'_> {
    fn section(
        &self,
        name: &'static str,
        keys: &[&'static str],
    ) -> Result<Option<&toml::Table>, GainFileError> {
        let Some(sec) = self.table.get(name).and_then(|v| v.as_table()) else {
            return Ok(None);
        };
        if let Some((k, v)) = sec.iter().find(|(k, _)| !keys.contains(&k.as_str())) {
            return Err(GainFileError::UnknownField {
                file: self.file.into(),
                section: name.into(),
                field: k.clone(),
                value: v.to_string(),
                expected: keys.join(", "),
            });
        }
        Ok(Some(sec))
    }

    /// `key` of `sec` as one number per coordinate (`None` if absent).
    fn values<const N: usize>(
        &self,
        sec: &toml::Table,
        section: &'static str,
        key: &'static str,
    ) -> Result<Option<Vec<f64>>, GainFileError> {
        let Some(v) = sec.get(key) else {
            return Ok(None);
        };
        let wrong_type = || GainFileError::WrongType {
            file: self.file.into(),
            section,
            field: key,
            value: v.to_string(),
            dof: N,
        };
        let values: Vec<f64> = match v {
            toml::Value::Array(a) => {
                if a.len() != N {
                    return Err(GainFileError::WrongLength {
                        file: self.file.into(),
                        section,
                        field: key,
                        value: v.to_string(),
                        len: a.len(),
                        model: self.model.into(),
                        dof: N,
                    });
                }
                a.iter()
                    .map(number)
                    .collect::<Option<_>>()
                    .ok_or_else(wrong_type)?
            }
            other => vec![number(other).ok_or_else(wrong_type)?; N],
        };
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(GainFileError::NonFinite {
                file: self.file.into(),
                section,
                field: key,
                index,
                value,
            });
        }
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, x)| **x < 0.0) {
            return Err(GainFileError::Negative {
                file: self.file.into(),
                section,
                field: key,
                index,
                value,
            });
        }
        Ok(Some(values))
    }

    fn constants(&self) -> Result<Option<ProofConstants>, GainFileError> {
        const KEYS: [&str; 3] = ["gamma0", "rho_v", "eta_s"];
        let Some(sec) = self.section("constants", &KEYS)? else {
            return Ok(None);
        };
        let mut k = ProofConstants::default();
        for key in KEYS {
            if let Some(v) = self.values::<1>(sec, "constants", key)? {
                match key {
                    "gamma0" => k.gamma0 = v[0],
                    "rho_v" => k.rho_v = v[0],
                    _ => k.eta_s = v[0],
                }
            }
        }
        Ok(Some(k))
    }

    fn premise<const N: usize>(&self) -> Result<Option<DisturbanceBounds>, GainFileError> {
        let keys = ["t_max", "t_rate_max", "t_jump", "time_scale"];
        let Some(sec) = self.section("premise", &keys)? else {
            return Ok(None);
        };
        let missing = |field: &'static str| GainFileError::MissingField {
            file: self.file.into(),
            section: "premise",
            field,
            doc: "disturbance bound of the premise",
        };
        Ok(Some(DisturbanceBounds {
            t_max: self
                .values::<N>(sec, "premise", "t_max")?
                .ok_or_else(|| missing("t_max"))?,
            t_rate_max: self
                .values::<N>(sec, "premise", "t_rate_max")?
                .ok_or_else(|| missing("t_rate_max"))?,
            t_jump: self
                .values::<N>(sec, "premise", "t_jump")?
                .unwrap_or_else(|| vec![0.0; N]),
            time_scale: self.premise_time_scale(sec)?,
        }))
    }

    /// `[premise] time_scale` (s), in `(0, MAX_PREMISE_TIME_SCALE]`; the default where absent.
    fn premise_time_scale(&self, sec: &toml::Table) -> Result<f64, GainFileError> {
        let Some(v) = self.values::<1>(sec, "premise", "time_scale")? else {
            return Ok(crate::assumptions::PREMISE_TIME_SCALE);
        };
        let max = crate::assumptions::MAX_PREMISE_TIME_SCALE;
        if v[0] > 0.0 && v[0] <= max {
            return Ok(v[0]);
        }
        Err(GainFileError::OutOfRange {
            file: self.file.into(),
            section: "premise",
            field: "time_scale",
            value: v[0],
            range: format!("(0, {max}] s"),
        })
    }

    fn requirement<const N: usize>(&self) -> Result<Option<RequirementRecord>, GainFileError> {
        let Some(sec) = self.section("requirement", &REQUIREMENT_KEYS)? else {
            return Ok(None);
        };
        let one = |key| -> Result<Option<f64>, GainFileError> {
            Ok(self.values::<1>(sec, "requirement", key)?.map(|v| v[0]))
        };
        let each = |key| self.values::<N>(sec, "requirement", key);
        Ok(Some(RequirementRecord {
            budget: one("budget")?,
            accuracy: each("accuracy")?,
            torque_limit: each("torque_limit")?,
            torque_rate_limit: each("torque_rate_limit")?,
            control_rate: one("control_rate")?,
            acceleration_cutoff_hz: one("acceleration_cutoff_hz")?,
            quantization: each("quantization")?,
            noise_q: each("noise_q")?,
            noise_qd: each("noise_qd")?,
            initial_error: each("initial_error")?,
            initial_rate: each("initial_rate")?,
        }))
    }
}

fn zero_observer<const N: usize>() -> fxt_control::FasmdobGains<N> {
    let z = [0.0; N];
    fxt_control::FasmdobGains {
        omega_obs: z,
        zeta: z,
        delta: z,
        vartheta: z,
        k_a: z,
        alpha_s: z,
        beta_s: z,
        eta: z,
        gamma: z,
        k_s: z,
        mu: z,
        k1: z,
    }
}

fn zero_surface<const N: usize>() -> fxt_control::NftsmGains<N> {
    fxt_control::NftsmGains {
        k1: [0.0; N],
        k2: [0.0; N],
        k3: [0.0; N],
        b1: [0.0; N],
        g1: [0.0; N],
        g2: [0.0; N],
        big_b1: [0.0; N],
        omega_e: [0.0; N],
    }
}

fn zero_reaching<const N: usize>() -> fxt_control::ArctanReachingGains<N> {
    fxt_control::ArctanReachingGains {
        k4: [0.0; N],
        l1: [0.0; N],
        l2: [0.0; N],
        v1: [0.0; N],
        v2: [0.0; N],
        l3: [0.0; N],
        l4: [0.0; N],
        v3: [0.0; N],
    }
}

/// `g` with `N` coordinates: coordinate `i` takes coordinate `min(i, M−1)` of `g` (so
/// Table 2 on a model with `N > 3` coordinates repeats its third column).
pub fn resize<const M: usize, const N: usize>(g: &PaperGains<M>) -> PaperGains<N> {
    let mut out = PaperGains::<N> {
        observer: zero_observer(),
        surface: zero_surface(),
        reaching: zero_reaching(),
    };
    for idx in 0..FIELDS.len() {
        let src = slot(g, idx);
        let dst = slot_mut(&mut out, idx);
        for (i, d) in dst.iter_mut().enumerate() {
            *d = src[i.min(M - 1)];
        }
    }
    out
}

/// Copies coordinate `i` of `src` into coordinate `j` of `dst` (every field).
pub fn copy_coordinate<const M: usize, const N: usize>(
    src: &PaperGains<M>,
    i: usize,
    dst: &mut PaperGains<N>,
    j: usize,
) {
    for idx in 0..FIELDS.len() {
        slot_mut(dst, idx)[j] = slot(src, idx)[i];
    }
}

/// Reads and parses a gain file for a model with `N` coordinates named `model`.
pub fn load<const N: usize>(path: &Path, model: &str) -> Result<PaperGains<N>, GainFileError> {
    load_file(path, model).map(|f| f.gains)
}

/// [`load`] with the optional sections.
pub fn load_file<const N: usize>(path: &Path, model: &str) -> Result<GainFile<N>, GainFileError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| GainFileError::Read {
        file: file.clone(),
        source,
    })?;
    parse_file(&text, &file, model)
}

/// Reads gain file `source` once and parses it for a model with `N` coordinates named
/// `model`: the result keeps the text, its SHA-256 and its label with the parsed file.
pub fn load_source<const N: usize>(
    source: &Source,
    model: &str,
) -> Result<Loaded<GainFile<N>>, GainFileError> {
    let read = source.read().map_err(|e| GainFileError::Read {
        file: source.label(),
        source: e,
    })?;
    read.parse(|text, label| parse_file(text, label, model))
}

/// `{:?}` of an `f64` is the shortest round-trip form and always has a `.` or an exponent
/// (`15.0`, `0.1`, `1e-5`), i.e. a TOML float.
fn fmt_number(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) || !x.is_finite() {
        s
    } else {
        format!("{s}.0")
    }
}

fn fmt_values(v: &[f64]) -> String {
    if v.iter().all(|x| x.to_bits() == v[0].to_bits()) {
        fmt_number(v[0])
    } else {
        let parts: Vec<String> = v.iter().map(|&x| fmt_number(x)).collect();
        format!("[{}]", parts.join(", "))
    }
}

/// [`to_toml`] of `f.gains` followed by the optional sections `f` has.
pub fn file_to_toml<const N: usize>(f: &GainFile<N>, header: &[String]) -> String {
    let mut s = to_toml(&f.gains, header);
    if let Some(k) = &f.constants {
        let _ = writeln!(
            s,
            "\n[constants]  # proof constants of the bounds: (27)-(29), (A12)-(A14), (42)-(43)"
        );
        for (key, v) in [("gamma0", k.gamma0), ("rho_v", k.rho_v), ("eta_s", k.eta_s)] {
            let _ = writeln!(s, "{key} = {}", fmt_number(v));
        }
    }
    if let Some(p) = &f.premise {
        let _ = writeln!(s, "\n[premise]  # on t >= T_v + T_m: |T_i| <= t_max_i; at the time scale time_scale (s; 0.01 if absent) T_i changes at most at rate t_rate_max_i and jumps at most t_jump_i (Assumptions 1-2)");
        let _ = writeln!(
            s,
            "t_max = {}\nt_rate_max = {}",
            fmt_values(&p.t_max),
            fmt_values(&p.t_rate_max)
        );
        if !p.t_jump.is_empty() {
            let _ = writeln!(s, "t_jump = {}", fmt_values(&p.t_jump));
        }
        if p.time_scale != crate::assumptions::PREMISE_TIME_SCALE {
            let _ = writeln!(s, "time_scale = {}", fmt_number(p.time_scale));
        }
    }
    if let Some(r) = &f.requirement {
        let _ = writeln!(
            s,
            "\n[requirement]  # what these gains were synthesised for"
        );
        let numbers = [
            ("budget", r.budget),
            ("control_rate", r.control_rate),
            ("acceleration_cutoff_hz", r.acceleration_cutoff_hz),
        ];
        for (k, v) in numbers {
            if let Some(v) = v {
                let _ = writeln!(s, "{k} = {}", fmt_number(v));
            }
        }
        let vectors = [
            ("accuracy", &r.accuracy),
            ("torque_limit", &r.torque_limit),
            ("torque_rate_limit", &r.torque_rate_limit),
            ("quantization", &r.quantization),
            ("noise_q", &r.noise_q),
            ("noise_qd", &r.noise_qd),
            ("initial_error", &r.initial_error),
            ("initial_rate", &r.initial_rate),
        ];
        for (k, v) in vectors {
            if let Some(v) = v {
                let _ = writeln!(s, "{k} = {}", fmt_values(v));
            }
        }
    }
    s
}

/// Writes `g` as a gain file: `header` lines as comments, every field with its doc line,
/// a number if all coordinates agree, else an array. [`parse`] reads it back exactly.
pub fn to_toml<const N: usize>(g: &PaperGains<N>, header: &[String]) -> String {
    let mut s = String::new();
    for h in header {
        let _ = writeln!(s, "# {h}");
    }
    for (section, about) in SECTIONS {
        let _ = writeln!(s, "\n[{section}]  # {about}");
        for (idx, f) in FIELDS
            .iter()
            .enumerate()
            .filter(|(_, f)| f.section == section)
        {
            let _ = writeln!(s, "# {}\n{} = {}", f.doc, f.key, fmt_values(slot(g, idx)));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_control_field_has_exactly_one_key() {
        // 12 observer + 8 surface + 8 reaching fields; keys unique within a section.
        assert_eq!(FIELDS.len(), 28);
        for (i, a) in FIELDS.iter().enumerate() {
            for b in &FIELDS[i + 1..] {
                assert!(!(a.section == b.section && (a.key == b.key || a.control == b.control)));
            }
        }
        let g = PaperGains::paper_table2();
        let text = to_toml(&g, &[]);
        assert_eq!(parse::<3>(&text, "x", "m").unwrap(), g);
    }

    #[test]
    fn optional_sections_round_trip_and_are_checked() {
        let f = GainFile::<3> {
            gains: PaperGains::paper_table2(),
            constants: Some(ProofConstants {
                gamma0: 0.3,
                rho_v: 0.7,
                eta_s: 0.6,
            }),
            premise: Some(DisturbanceBounds {
                t_max: vec![1.0, 2.0, 3.0],
                t_rate_max: vec![0.5; 3],
                t_jump: vec![0.01; 3],
                time_scale: 0.1,
            }),
            requirement: Some(RequirementRecord {
                budget: Some(3.0),
                accuracy: Some(vec![1e-3; 3]),
                control_rate: Some(1000.0),
                quantization: Some(vec![6e-6; 3]),
                initial_error: Some(vec![0.5, 0.5, 0.25]),
                ..RequirementRecord::default()
            }),
        };
        let text = file_to_toml(&f, &[]);
        assert_eq!(parse_file::<3>(&text, "x", "m").unwrap(), f);
        // The premise time scale: written where it is not the default, in (0, 1] s.
        assert!(text.contains("time_scale = 0.1"));
        for (bad, says) in [("0", "(0, 1] s"), ("2", "(0, 1] s"), ("-0.1", ">= 0")] {
            let t = text.replace("time_scale = 0.1", &format!("time_scale = {bad}"));
            let e = parse_file::<3>(&t, "g.toml", "m").unwrap_err().to_string();
            assert!(
                e.contains("g.toml") && e.contains("[premise] time_scale") && e.contains(says),
                "{e}"
            );
        }
        let default = text.replace("time_scale = 0.1\n", "");
        let p = parse_file::<3>(&default, "x", "m")
            .unwrap()
            .premise
            .unwrap();
        assert_eq!(p.time_scale, crate::assumptions::PREMISE_TIME_SCALE);
        let bad = text.replace("t_rate_max = 0.5", "t_rate_max = [0.5, 0.5]");
        let e = parse_file::<3>(&bad, "g.toml", "m")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("g.toml")
                && e.contains("[premise]")
                && e.contains("t_rate_max")
                && e.contains("has 2 values"),
            "{e}"
        );
        let bad = text.replace("gamma0 = 0.3", "gamma = 0.3");
        let e = parse_file::<3>(&bad, "g.toml", "m")
            .unwrap_err()
            .to_string();
        assert!(e.contains("[constants] unknown field `gamma`"), "{e}");
    }

    #[test]
    fn round_trip_of_awkward_numbers() {
        let mut g = PaperGains::paper_table2();
        g.observer.mu = [1e-300, 0.1 + 0.2, 7.0];
        g.surface.k1 = [123456789.0; 3];
        let back: PaperGains<3> = parse(&to_toml(&g, &["h".into()]), "x", "m").unwrap();
        assert_eq!(back, g);
    }
}
