//! Scenario errors and per-coordinate values.

use crate::sim::SimError;
use serde::{Deserialize, Serialize};
use std::fmt;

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
    pub(crate) fn invalid(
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
    /// A run that passed every check produced a non-finite figure of merit or recorded
    /// value: the output is refused rather than written as `NaN`, `inf` or `null`.
    #[error(transparent)]
    NonFinite(Box<NonFiniteOutput>),
    /// The request could not be resolved (a model that contradicts the scenario's).
    #[error(transparent)]
    Request(Box<crate::request::RequestError>),
    /// Writing outputs failed.
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// What failed.
        message: String,
    },
}

/// What [`RunError::NonFinite`] reports: the scenario, the model, the value and the run's
/// last state.
#[derive(Debug, thiserror::Error)]
#[error("{name}: model {model}: {what} = {value} is not finite (the run ended at t = {t:.6} s, q = {q:?}, qd = {qd:?}); the output is withheld")]
pub struct NonFiniteOutput {
    /// Scenario name.
    pub name: String,
    /// Model name.
    pub model: String,
    /// The value, e.g. `metrics.peak_torque[1]` or `series.T_hat[t = 0.25, 2]`.
    pub what: String,
    /// Its value.
    pub value: f64,
    /// Time of the run's last state.
    pub t: f64,
    /// The run's last state: positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
}

impl From<crate::request::RequestError> for RunError {
    fn from(e: crate::request::RequestError) -> Self {
        match e {
            crate::request::RequestError::Scenario(e) => RunError::Scenario(*e),
            other => RunError::Request(Box::new(other)),
        }
    }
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
