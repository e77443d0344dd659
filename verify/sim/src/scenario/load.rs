//! Loading, overriding (`--set`) and validating scenarios.

use super::*;
use crate::sim::{
    ControlMode, DivergenceBounds, Dopri5Options, Integrator, MetricWindows, SimConfig,
};
use std::fmt;
use std::path::{Path, PathBuf};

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
        let patch = crate::request::ScenarioPatch {
            sets: sets.to_vec(),
            ..Default::default()
        };
        Self::from_toml_patched(text, file, &patch)
    }

    /// Parses TOML text with a patch applied to its table first, so that every patched
    /// value is checked exactly like the file's own.
    pub fn from_toml_patched(
        text: &str,
        file: &str,
        patch: &crate::request::ScenarioPatch,
    ) -> Result<Self, ScenarioError> {
        if patch.is_empty() {
            return Self::from_toml_str(text, file);
        }
        let mut table: toml::Table = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        patch.apply(&mut table, file)?;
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

    /// Checks every value that does not depend on the model size, and that the model is
    /// one of `fxt-generated`'s.
    pub fn validate(&self, file: &str) -> Result<(), ScenarioError> {
        crate::model::ModelHandle::resolve(&self.model)
            .map_err(|e| super::run::unknown_model(file, e))?;
        self.validate_settings(file)
    }

    /// [`Self::validate_settings`], and that the scenario names model `model`.
    pub fn validate_for(&self, file: &str, model: &str) -> Result<(), ScenarioError> {
        if self.model != model {
            return Err(ScenarioError::invalid(
                file,
                "model",
                format!("{:?}", self.model),
                format!("the scenario is run on model {model:?}"),
            ));
        }
        self.validate_settings(file)
    }

    /// Checks every value that does not depend on the model.
    pub fn validate_settings(&self, file: &str) -> Result<(), ScenarioError> {
        positive(file, "duration", self.duration)?;
        validate_simulation(file, &self.simulation, self.duration)?;
        validate_controller(file, &self.controller, &self.simulation)?;
        positive(
            file,
            "uncertainty.nominal_factor",
            self.uncertainty.nominal_factor,
        )?;
        validate_metrics(file, &self.metrics)?;
        validate_signals(file, &self.reference, &self.disturbance)?;
        validate_initial(file, &self.initial)
    }

    /// The simulator settings.
    pub fn sim_config(&self, record: bool) -> SimConfig {
        let s = &self.simulation;
        let d = Dopri5Options::default();
        let integrator = match s.integrator_kind() {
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
            probe: None,
            settled_dt: None,
            actuators: Default::default(),
            sensors: Default::default(),
        }
    }
}

/// An invalid-value error for `field` of scenario `file`.
fn invalid(
    file: &str,
    field: &str,
    value: &dyn fmt::Display,
    msg: &str,
) -> Result<(), ScenarioError> {
    Err(ScenarioError::invalid(file, field, value, msg))
}

/// Checks that `v` is finite and > 0.
fn positive(file: &str, field: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        invalid(file, field, &v, "must be finite and > 0")
    }
}

/// Checks `[simulation]`: step, rate, tolerances, divergence bounds, and that the RK4 step
/// `dt` divides the sample period in sampled mode (the DOPRI5 hold's reference step).
fn validate_simulation(file: &str, s: &SimulationSpec, duration: f64) -> Result<(), ScenarioError> {
    positive(file, "simulation.dt", s.dt)?;
    if s.dt > duration {
        return invalid(file, "simulation.dt", &s.dt, "must not exceed duration");
    }
    positive(file, "simulation.rate_hz", s.rate_hz)?;
    let steps = crate::sim::MAX_STEPS;
    if s.integrator_kind() == IntegratorKind::Rk4 && duration / s.dt > steps {
        let why = format!(
            "gives {:e} steps over duration = {duration} s; at most {steps:e} (sim::MAX_STEPS)",
            duration / s.dt
        );
        return invalid(file, "simulation.dt", &s.dt, &why);
    }
    if s.mode == ModeKind::Sampled && duration * s.rate_hz > steps {
        let why = format!("gives {:e} control samples over duration = {duration} s; at most {steps:e} (sim::MAX_STEPS)", duration * s.rate_hz);
        return invalid(file, "simulation.rate_hz", &s.rate_hz, &why);
    }
    positive(file, "simulation.record_interval", s.record_interval)?;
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
            positive(file, f, v)?;
        }
    }
    // Also under the DOPRI5 hold: a certificate re-runs its nearest runs with RK4 at `dt`.
    if s.mode == ModeKind::Sampled {
        let n = (1.0 / (s.rate_hz * s.dt)).round();
        if n < 1.0 || (n * s.dt * s.rate_hz - 1.0).abs() > 1e-9 {
            return invalid(
                file,
                "simulation.dt",
                &s.dt,
                &format!(
                    "must divide the sample period 1/rate_hz = {} in sampled mode",
                    1.0 / s.rate_hz
                ),
            );
        }
    }
    Ok(())
}

/// Checks `[controller]`: an estimated acceleration needs sampled mode and a cutoff > 0.
fn validate_controller(
    file: &str,
    c: &ControllerSpec,
    s: &SimulationSpec,
) -> Result<(), ScenarioError> {
    if c.acceleration == AccelKind::Estimated {
        if s.mode != ModeKind::Sampled {
            return invalid(
                file,
                "controller.acceleration",
                &"\"estimated\"",
                "needs simulation.mode = \"sampled\" (the estimator runs at the control rate)",
            );
        }
        if c.acceleration_cutoff_hz.is_nan() || c.acceleration_cutoff_hz <= 0.0 {
            return invalid(
                file,
                "controller.acceleration_cutoff_hz",
                &c.acceleration_cutoff_hz,
                "must be > 0 (inf = no filtering)",
            );
        }
    }
    Ok(())
}

/// Checks `[metrics]`: windows are `[start, end]` with `0 <= start < end`, thresholds > 0.
fn validate_metrics(file: &str, m: &MetricsSpec) -> Result<(), ScenarioError> {
    for (w, f) in [
        (m.error_window, "metrics.error_window"),
        (m.torque_window, "metrics.torque_window"),
        (m.estimation_window, "metrics.estimation_window"),
    ] {
        if let Some([a, b]) = w {
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
                return invalid(
                    file,
                    f,
                    &format!("[{a}, {b}]"),
                    "must be [start, end] with 0 <= start < end",
                );
            }
        }
    }
    for (f, v) in [
        ("metrics.error_threshold", m.error_threshold),
        ("metrics.estimation_threshold", m.estimation_threshold),
    ] {
        if let Some(v) = v {
            positive(file, f, v)?;
        }
    }
    Ok(())
}

/// Checks the reference and the disturbance: scale and speed, a real reference kind,
/// finite frequencies, and no field the signal's kind does not use.
fn validate_signals(
    file: &str,
    reference: &SignalSpec,
    disturbance: &DisturbanceSpec,
) -> Result<(), ScenarioError> {
    if !(disturbance.scale.is_finite()) {
        return invalid(
            file,
            "disturbance.scale",
            &disturbance.scale,
            "must be finite",
        );
    }
    positive(file, "disturbance.speed", disturbance.speed)?;
    if reference.kind == SignalKind::None {
        return invalid(
            file,
            "reference.kind",
            &"\"none\"",
            "a reference needs paper, harmonic or hold",
        );
    }
    for (name, spec) in [
        ("reference", reference),
        ("disturbance", &disturbance.as_signal()),
    ] {
        validate_signal_fields(file, name, spec)?;
    }
    Ok(())
}

/// Checks signal `name`: a finite `omega`, and no field its kind does not use.
fn validate_signal_fields(file: &str, name: &str, spec: &SignalSpec) -> Result<(), ScenarioError> {
    if let Some(w) = spec.omega {
        if !w.is_finite() {
            return invalid(file, &format!("{name}.omega"), &w, "must be finite");
        }
    }
    let extra = match spec.kind {
        SignalKind::Model | SignalKind::Paper | SignalKind::None => [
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
        return invalid(
            file,
            &format!("{name}.{f}"),
            &"(set)",
            &format!("not used by {name}.kind = {:?}", kind_name(spec.kind)),
        );
    }
    Ok(())
}

/// Checks `[initial]`: a start is given as `q` or `e` (and `qd` or `ed`), not both.
fn validate_initial(file: &str, i: &InitialSpec) -> Result<(), ScenarioError> {
    if i.q.is_some() && i.e.is_some() {
        return invalid(
            file,
            "initial.e",
            &i.e.as_ref().map(|v| v.to_string()).unwrap_or_default(),
            "give either initial.q or initial.e, not both",
        );
    }
    if i.qd.is_some() && i.ed.is_some() {
        return invalid(
            file,
            "initial.ed",
            &i.ed.as_ref().map(|v| v.to_string()).unwrap_or_default(),
            "give either initial.qd or initial.ed, not both",
        );
    }
    Ok(())
}

impl DisturbanceSpec {
    pub(crate) fn as_signal(&self) -> SignalSpec {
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
        SignalKind::Model => "model",
        SignalKind::Paper => "paper",
        SignalKind::Harmonic => "harmonic",
        SignalKind::Hold => "hold",
        SignalKind::None => "none",
    }
}

/// Applies one `a.b.c=value` override to a TOML table: the one parser of `--set` text. The
/// value is parsed as TOML (`1e-4`, `[0.1, 0.2, 0.3]`, `"sampled"`, `true`); anything that
/// is not valid TOML is taken as a string.
pub fn apply_set(table: &mut toml::Table, set: &str, file: &str) -> Result<(), ScenarioError> {
    let Some((key, raw)) = set.split_once('=') else {
        return Err(ScenarioError::invalid(
            file,
            "--set",
            set,
            "expected key.path=value",
        ));
    };
    let (key, raw) = (key.trim(), raw.trim());
    if key.split('.').any(str::is_empty) {
        return Err(ScenarioError::invalid(
            file,
            "--set",
            set,
            "empty key segment",
        ));
    }
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    insert_at(table, key, value, raw, file)
}

/// Sets field `key` (a dotted path, `simulation.dt`) of a TOML table to `value`, creating
/// the tables on the way.
pub fn set_value(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
    file: &str,
) -> Result<(), ScenarioError> {
    if key.split('.').any(str::is_empty) {
        return Err(ScenarioError::invalid(
            file,
            key,
            &value,
            "empty key segment",
        ));
    }
    let shown = value.to_string();
    insert_at(table, key, value, &shown, file)
}

fn insert_at(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
    shown: &str,
    file: &str,
) -> Result<(), ScenarioError> {
    let parts: Vec<&str> = key.split('.').collect();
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
                    shown,
                    format!("`{p}` is not a table"),
                ))
            }
        };
    }
    t.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

/// `p` made absolute against the working directory (unchanged if that fails, e.g. for an
/// empty path; loading then reports the path as given).
pub fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}
