//! Typed requests: what a front end (the `verify` binary, the Python package) asks for,
//! with its defaults and its validation written once, here.
//!
//! A scenario request names where the scenario comes from ([`Source`] or the defaults), the
//! model it must be about, and a typed [`ScenarioPatch`]: the command-line flags and
//! keyword arguments that change scenario fields (`--duration`, `--budget`, …), and the
//! free `key.path=value` overrides (`--set`), parsed in one place
//! ([`crate::scenario::apply_set`]). A patch is applied to the scenario's TOML table before
//! it is parsed, so every value is checked exactly like the file's own; the order is the
//! file, then the free overrides, then the typed fields.

use crate::model::{ModelHandle, UnknownModel, DEFAULT_MODEL};
use crate::scenario::{apply_set, set_value, RunError, Scenario, ScenarioError, ScenarioRun};
use crate::source::Source;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// A torque limit as a front end states it: `urdf` (the URDF's `<limit effort>`),
/// `none`, or numbers (one, or one per coordinate).
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueLimit {
    /// The URDF's effort limits.
    Urdf,
    /// No actuator limit.
    None,
    /// N·m or N: one value for every coordinate, or one per coordinate.
    Values(Vec<f64>),
}

impl TorqueLimit {
    /// From the items of a comma-separated flag: `["urdf"]` or numbers.
    pub fn from_items(items: &[String]) -> Result<Self, String> {
        match items {
            [x] if x.trim() == "urdf" => return Ok(Self::Urdf),
            [x] if x.trim() == "none" => return Ok(Self::None),
            _ => {}
        }
        items
            .iter()
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<Vec<_>, _>>()
            .map(Self::Values)
            .map_err(|_| {
                format!(
                    "--torque-limit {}: expected numbers, `urdf` or `none`",
                    items.join(",")
                )
            })
    }

    fn value(&self) -> toml::Value {
        match self {
            Self::Urdf => toml::Value::String("urdf".into()),
            Self::None => toml::Value::String("none".into()),
            Self::Values(v) => per_coordinate_value(v),
        }
    }
}

impl FromStr for TorqueLimit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let items: Vec<String> = s.split(',').map(str::to_string).collect();
        Self::from_items(&items)
    }
}

/// One value as a TOML number (it applies to every coordinate), several as an array.
fn per_coordinate_value(v: &[f64]) -> toml::Value {
    match v {
        [x] => toml::Value::Float(*x),
        _ => array_value(v),
    }
}

/// Values as a TOML array.
fn array_value(v: &[f64]) -> toml::Value {
    toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())
}

/// Typed changes to a scenario: every field a flag or keyword argument sets, plus free
/// `key.path=value` overrides. `None` leaves the scenario's value.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScenarioPatch {
    /// Free overrides as text, `key.path=value` (`--set`).
    pub sets: Vec<String>,
    /// Free overrides as values (a Python `overrides` dict), after [`Self::sets`].
    pub values: Vec<(String, toml::Value)>,
    /// `name`.
    pub name: Option<String>,
    /// `model` (replaces the file's: `verify simulate --model`).
    pub model: Option<String>,
    /// `gains.file`.
    pub gains_file: Option<PathBuf>,
    /// `controller.law`.
    pub law: Option<String>,
    /// `controller.observer`.
    pub observer: Option<String>,
    /// `duration` (s).
    pub duration: Option<f64>,
    /// `simulation.integrator`.
    pub integrator: Option<String>,
    /// `simulation.dt` (s).
    pub dt: Option<f64>,
    /// `simulation.mode`.
    pub mode: Option<String>,
    /// `simulation.rate_hz`.
    pub rate_hz: Option<f64>,
    /// `initial.q`.
    pub q0: Option<Vec<f64>>,
    /// `initial.e`.
    pub e0: Option<Vec<f64>>,
    /// `initial.qd`.
    pub qd0: Option<Vec<f64>>,
    /// `disturbance.kind`.
    pub disturbance: Option<String>,
    /// `uncertainty.nominal_factor`.
    pub nominal_factor: Option<f64>,
    /// `requirement.budget` (s).
    pub budget: Option<f64>,
    /// `requirement.accuracy`: one value or one per coordinate.
    pub accuracy: Option<Vec<f64>>,
    /// `requirement.torque_limit`.
    pub torque_limit: Option<TorqueLimit>,
    /// `requirement.torque_rate_limit` (N·m/s): one value or one per coordinate.
    pub torque_rate_limit: Option<Vec<f64>>,
    /// The control rate (Hz): `simulation.mode = "sampled"` at `simulation.rate_hz`.
    pub control_rate: Option<f64>,
    /// `sensors.quantization` (rad or m): one value or one per coordinate.
    pub quantization: Option<Vec<f64>>,
    /// `sensors.noise_q` (rad or m).
    pub noise_q: Option<Vec<f64>>,
    /// `sensors.noise_qd` (rad/s or m/s).
    pub noise_qd: Option<Vec<f64>>,
    /// Half-widths of the initial error box: `initial_set.e_box`, with
    /// `initial_set.limits = false` (the box replaces the joint ranges).
    pub initial_error: Option<Vec<f64>>,
    /// Half-widths of the initial velocity box: `initial_set.qd_box`.
    pub initial_rate: Option<Vec<f64>>,
}

impl ScenarioPatch {
    /// The typed fields that are set, as (key path, value).
    fn typed(&self) -> Vec<(&'static str, toml::Value)> {
        let text = |v: &Option<String>| v.clone().map(toml::Value::String);
        let float = |v: Option<f64>| v.map(toml::Value::Float);
        let array = |v: &Option<Vec<f64>>| v.as_deref().map(array_value);
        let gains = self
            .gains_file
            .as_ref()
            .map(|p| toml::Value::String(crate::scenario::absolute(p).display().to_string()));
        [
            ("name", text(&self.name)),
            ("model", text(&self.model)),
            ("gains.file", gains),
            ("controller.law", text(&self.law)),
            ("controller.observer", text(&self.observer)),
            ("duration", float(self.duration)),
            ("simulation.integrator", text(&self.integrator)),
            ("simulation.dt", float(self.dt)),
            ("simulation.mode", text(&self.mode)),
            ("simulation.rate_hz", float(self.rate_hz)),
            ("initial.q", array(&self.q0)),
            ("initial.e", array(&self.e0)),
            ("initial.qd", array(&self.qd0)),
            ("disturbance.kind", text(&self.disturbance)),
            ("uncertainty.nominal_factor", float(self.nominal_factor)),
            ("requirement.budget", float(self.budget)),
            (
                "requirement.accuracy",
                self.accuracy.as_deref().map(per_coordinate_value),
            ),
            (
                "requirement.torque_limit",
                self.torque_limit.as_ref().map(TorqueLimit::value),
            ),
        ]
        .into_iter()
        .chain(self.loop_fields())
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }

    /// The flown loop's fields: control rate, sensors, rate limit, initial set.
    fn loop_fields(&self) -> Vec<(&'static str, Option<toml::Value>)> {
        let per = |v: &Option<Vec<f64>>| v.as_deref().map(per_coordinate_value);
        let sampled = self
            .control_rate
            .map(|_| toml::Value::String("sampled".into()));
        let no_limits = self
            .initial_error
            .as_ref()
            .map(|_| toml::Value::Boolean(false));
        vec![
            ("simulation.mode", sampled),
            (
                "simulation.rate_hz",
                self.control_rate.map(toml::Value::Float),
            ),
            ("sensors.quantization", per(&self.quantization)),
            ("sensors.noise_q", per(&self.noise_q)),
            ("sensors.noise_qd", per(&self.noise_qd)),
            (
                "requirement.torque_rate_limit",
                per(&self.torque_rate_limit),
            ),
            ("initial_set.limits", no_limits),
            ("initial_set.e_box", per(&self.initial_error)),
            ("initial_set.qd_box", per(&self.initial_rate)),
        ]
    }

    /// `true` when the patch changes nothing.
    pub fn is_empty(&self) -> bool {
        self.sets.is_empty() && self.values.is_empty() && self.typed().is_empty()
    }

    /// Applies the patch to a scenario's TOML table (`file` names it in errors).
    pub fn apply(&self, table: &mut toml::Table, file: &str) -> Result<(), ScenarioError> {
        for s in &self.sets {
            apply_set(table, s, file)?;
        }
        for (k, v) in &self.values {
            set_value(table, k, v.clone(), file)?;
        }
        for (k, v) in self.typed() {
            set_value(table, k, v, file)?;
        }
        Ok(())
    }
}

/// Where a command's scenario comes from, the model it is about, and the changes to it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScenarioRequest {
    /// A scenario file or text; `None`: the default scenario of the model.
    pub source: Option<Source>,
    /// The model the command is about (`--model`): it must agree with the scenario's own
    /// `model`, and is the default scenario's model (default [`DEFAULT_MODEL`]).
    pub model: Option<String>,
    /// Changes to the scenario.
    pub patch: ScenarioPatch,
    /// How the default scenario is named in messages (default `(default scenario of M)`).
    pub defaults_label: Option<String>,
    /// The default scenario's name (default `M_default`).
    pub defaults_name: Option<String>,
}

/// A scenario resolved from a [`ScenarioRequest`]: the scenario, its label, its model.
#[derive(Clone, Debug)]
pub struct ResolvedScenario {
    /// The scenario, patched and validated.
    pub scenario: Scenario,
    /// How messages and reports name it (its file, or a label).
    pub label: String,
    /// Its model, resolved once.
    pub model: ModelHandle,
}

/// Why a request could not be resolved.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// No generated model of that name.
    #[error(transparent)]
    UnknownModel(#[from] UnknownModel),
    /// The scenario is bad (unreadable, not TOML, a bad field, a bad override).
    #[error(transparent)]
    Scenario(#[from] Box<ScenarioError>),
    /// A request value is out of range or contradicts another.
    #[error("{0}")]
    Option(String),
}

impl From<ScenarioError> for RequestError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(Box::new(e))
    }
}

impl ScenarioRequest {
    /// The scenario in file `path`, with `patch`.
    pub fn file(path: impl Into<PathBuf>, patch: ScenarioPatch) -> Self {
        Self {
            source: Some(Source::File(path.into())),
            patch,
            ..Self::default()
        }
    }

    /// Reads, patches and validates the scenario and resolves its model.
    pub fn resolve(&self) -> Result<ResolvedScenario, RequestError> {
        let (scenario, label) = match &self.source {
            Some(src) => self.read_source(src)?,
            None => self.defaults()?,
        };
        let model = ModelHandle::resolve(&scenario.model)?;
        Ok(ResolvedScenario {
            scenario,
            label,
            model,
        })
    }

    fn read_source(&self, src: &Source) -> Result<(Scenario, String), RequestError> {
        let label = src.label();
        let text = src
            .read()
            .map_err(|source| ScenarioError::Io {
                file: label.clone(),
                source,
            })?
            .text;
        let mut patch = self.patch.clone();
        if let Some(m) = &self.model {
            model_agrees(&text, &label, m)?;
            patch.values.insert(0, ("model".into(), m.clone().into()));
        }
        let mut sc = Scenario::from_toml_patched(&text, &label, &patch)?;
        match src {
            Source::File(path) => {
                sc.name = sc.name.or_else(|| stem(path));
                resolve_gains_file(&mut sc, path);
            }
            Source::Text { .. } => {
                if let Some(n) = &self.defaults_name {
                    sc.name.get_or_insert_with(|| n.clone());
                }
            }
        }
        Ok((sc, label))
    }

    fn defaults(&self) -> Result<(Scenario, String), RequestError> {
        let model = self.model.as_deref().unwrap_or(DEFAULT_MODEL);
        let label = self
            .defaults_label
            .clone()
            .unwrap_or_else(|| format!("(default scenario of {model})"));
        let mut patch = self.patch.clone();
        if self.model.is_some() || self.patch.model.is_none() {
            patch.values.insert(0, ("model".into(), model.into()));
        }
        let mut sc = Scenario::from_toml_patched("", &label, &patch)?;
        let name = self
            .defaults_name
            .clone()
            .unwrap_or_else(|| format!("{model}_default"));
        sc.name.get_or_insert(name);
        Ok((sc, label))
    }
}

fn stem(path: &Path) -> Option<String> {
    path.file_stem().map(|s| s.to_string_lossy().into_owned())
}

/// A scenario file's `gains.file` is relative to the scenario file (a patched one arrives
/// absolute already).
fn resolve_gains_file(sc: &mut Scenario, path: &Path) {
    if let Some(g) = &sc.gains.file {
        let dir = path.parent().unwrap_or(Path::new(""));
        sc.gains.file = Some(crate::scenario::absolute(&dir.join(g)));
    }
}

/// `Err` when scenario text `text` (from `label`) has a `model` other than `model`. Text
/// that does not parse passes: loading it reports why.
pub fn model_agrees(text: &str, label: &str, model: &str) -> Result<(), RequestError> {
    let table = text.parse::<toml::Table>().ok();
    match table
        .as_ref()
        .and_then(|t| t.get("model"))
        .and_then(|v| v.as_str())
    {
        Some(named) if named != model => Err(RequestError::Option(format!(
            "--model {model} contradicts {label}, which has model = \"{named}\"; give one of them"
        ))),
        _ => Ok(()),
    }
}

/// `verify simulate`: one closed-loop run of a scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulateRequest {
    /// The scenario (its `model` is the one to run: a `patch.model` replaces it).
    pub scenario: ScenarioRequest,
    /// Keep the time series.
    pub record: bool,
}

impl SimulateRequest {
    /// How a scenario given only by flags is named in messages, and its name.
    pub const FLAGS_LABEL: &'static str = "(command line)";
    /// The name of a scenario that names none.
    pub const DEFAULT_NAME: &'static str = "simulation";

    /// The scenario (`source`, or the defaults) with `patch`; named
    /// [`Self::DEFAULT_NAME`] when it names nothing else, and labelled `defaults_label`
    /// when it comes from no file.
    pub fn new(source: Option<Source>, patch: ScenarioPatch, defaults_label: &str) -> Self {
        Self {
            scenario: ScenarioRequest {
                source,
                model: None,
                patch,
                defaults_label: Some(defaults_label.to_string()),
                defaults_name: Some(Self::DEFAULT_NAME.to_string()),
            },
            record: false,
        }
    }

    /// Resolves the scenario and runs it.
    pub fn run(&self) -> Result<(ResolvedScenario, ScenarioRun), RunError> {
        let r = self.scenario.resolve()?;
        let run = crate::scenario::run(&r.scenario, &r.label, self.record)?;
        Ok((r, run))
    }
}
