//! `fxt.simulate`, `fxt.check`, `fxt.synthesize`, `fxt.certify`: the `verify` CLI's
//! subcommands as Python functions.
//!
//! Each maps its keyword arguments onto the library's inputs as the CLI maps its flags
//! (`budget=` is `--budget`, i.e. the override `requirement.budget=…`; flags win over
//! `overrides`, which win over the scenario file), calls the same `fxt_verify` function,
//! and returns what `--json` prints, parsed into Python objects ([`crate::values`]).
//! A report that is "not ok" (a failing check or certificate, a synthesis that found
//! nothing) is returned, not raised: its `ok` is `False`.
//!
//! A gain set or template given as a dict is validated as a gain file (errors name it
//! `gains (dict)`), then written to a temporary file for the call — reports and
//! certificates name that file, which is removed afterwards; pass a path to certify a file
//! that stays.

use crate::errors::{detached, library_error, value_error};
use crate::values::{self, json_to_py, toml_f64, toml_list};
use fxt_verify::bounds::ProofConstants;
use fxt_verify::certify::{self as certify_lib, Horizon, SweepOptions};
use fxt_verify::check::{self as check_lib, CheckOptions};
use fxt_verify::gains_file;
use fxt_verify::scenario::{self, RunError, Scenario};
use fxt_verify::synth::{self, program::GAINS, SynthOptions};
use pyo3::exceptions::{PyAttributeError, PyKeyError, PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Where a scenario comes from.
enum Source {
    /// A scenario file.
    File(PathBuf),
    /// A dict, as TOML text.
    Text(String),
}

/// Label of a scenario given as a dict (in messages and reports).
const SCENARIO_DICT: &str = "(scenario dict)";

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Argument `name`: a path (`str` or `os.PathLike`) or a dict.
fn source(v: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Source>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Some(Source::Text(values::to_toml_text(d, name)?)));
    }
    v.extract::<PathBuf>()
        .map(|p| Some(Source::File(p)))
        .map_err(|_| {
            value_error(format!(
                "{name}: expected a path (str or os.PathLike) or a dict, got {}",
                type_name(v)
            ))
        })
}

/// The overrides of dict `d` as `--set` strings.
fn sets_of(d: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut sets = Vec::new();
    if let Some(d) = d {
        values::overrides(d, "", &mut sets)?;
    }
    Ok(sets)
}

fn run_error(e: RunError) -> PyErr {
    match &e {
        RunError::Sim { .. } => PyRuntimeError::new_err(e.to_string()),
        RunError::Output { .. } => PyOSError::new_err(e.to_string()),
        RunError::Scenario(_) => library_error(&e),
    }
}

/// One recorded signal.
struct Signal {
    name: String,
    description: String,
    data: Py<PyAny>,
}

/// The result of ``fxt.simulate``: the recorded time series as NumPy arrays and the
/// figures of merit.
///
/// ``t`` has shape ``(k,)``; every signal (``q``, ``qd``, ``q_ref``, ``e``, ``tau``,
/// ``T``, ``T_hat``, ``s``, … — ``signals`` lists those of the run) has shape ``(k, dof)``
/// and is an attribute (``r.e``) and an item (``r["T_hat"]``). ``metrics`` and ``stats``
/// are the dicts of ``verify simulate --json``; ``summary`` is that whole output.
#[pyclass(frozen, module = "fxt")]
pub struct Simulation {
    name: String,
    model: String,
    controller: String,
    coordinates: Vec<String>,
    specialized: bool,
    t: Py<PyAny>,
    signals: Vec<Signal>,
    metrics: Py<PyAny>,
    stats: Py<PyAny>,
    summary: Py<PyAny>,
}

impl Simulation {
    fn signal(&self, name: &str) -> Option<&Signal> {
        self.signals.iter().find(|s| s.name == name)
    }

    fn signal_names(&self) -> String {
        self.signals
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[pymethods]
impl Simulation {
    /// Scenario name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Model name.
    #[getter]
    fn model(&self) -> &str {
        &self.model
    }

    /// Controller (e.g. ``FASMDOB-NFTSMC``).
    #[getter]
    fn controller(&self) -> &str {
        &self.controller
    }

    /// Coordinate names.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.coordinates.clone()
    }

    /// Whether the plant and the nominal model ran the constant-folded ``Specialized`` code.
    #[getter]
    fn specialized(&self) -> bool {
        self.specialized
    }

    /// Sample times (s), shape ``(k,)``.
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyAny> {
        self.t.clone_ref(py)
    }

    /// Every recorded signal: name -> array of shape ``(k, dof)``.
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for s in &self.signals {
            d.set_item(&s.name, s.data.clone_ref(py))?;
        }
        Ok(d)
    }

    /// What each signal is, with its unit: name -> description.
    #[getter]
    fn descriptions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for s in &self.signals {
            d.set_item(&s.name, &s.description)?;
        }
        Ok(d)
    }

    /// Figures of merit (the ``metrics`` of ``verify simulate --json``).
    #[getter]
    fn metrics(&self, py: Python<'_>) -> Py<PyAny> {
        self.metrics.clone_ref(py)
    }

    /// Step counters and wall time (the ``stats`` of ``verify simulate --json``).
    #[getter]
    fn stats(&self, py: Python<'_>) -> Py<PyAny> {
        self.stats.clone_ref(py)
    }

    /// The whole ``verify simulate --json`` output (``files`` is empty: nothing is written).
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.signal(name)
            .map(|s| s.data.clone_ref(py))
            .ok_or_else(|| {
                PyAttributeError::new_err(format!(
                    "Simulation has no attribute or signal {name:?}; signals: {}",
                    self.signal_names()
                ))
            })
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.signal(name)
            .map(|s| s.data.clone_ref(py))
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no signal {name:?}; signals: {}",
                    self.signal_names()
                ))
            })
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let k = self
            .t
            .bind(py)
            .len()
            .map(|k| k.to_string())
            .unwrap_or_else(|_| "?".into());
        format!(
            "fxt.Simulation({:?}: {} on {}, {k} samples; signals {})",
            self.name,
            self.controller,
            self.model,
            self.signal_names()
        )
    }
}

/// Runs a scenario (``verify simulate``) and returns its time series and metrics.
///
/// ``scenario`` is a scenario file (path), a dict with the same tables, or ``None`` for the
/// defaults (the paper's Case 1 on ``paper_robot``). Keyword arguments override fields as
/// ``verify simulate --set`` does: ``duration=5.0``, ``**{"simulation.dt": 5e-4}``, or
/// nested, ``simulation={"dt": 5e-4}``. Nothing is written to disk.
///
/// Raises ``ValueError`` for an invalid scenario, ``RuntimeError`` if the simulation
/// stopped (divergence, singular inertia), ``OSError`` for a file that cannot be read.
#[pyfunction]
#[pyo3(signature = (scenario = None, **overrides))]
pub fn simulate(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Simulation> {
    let sets = sets_of(overrides)?;
    let (sc, file) = match source(scenario, "scenario")? {
        Some(Source::File(p)) => (
            Scenario::load_with(&p, &sets).map_err(|e| library_error(&e))?,
            p.display().to_string(),
        ),
        other => {
            let (text, file) = match other {
                Some(Source::Text(t)) => (t, SCENARIO_DICT),
                _ => (String::new(), "(keyword arguments)"),
            };
            let mut sc =
                Scenario::from_toml_with(&text, file, &sets).map_err(|e| library_error(&e))?;
            sc.name.get_or_insert_with(|| "simulation".into());
            (sc, file.to_string())
        }
    };
    let run = detached(py, || scenario::run(&sc, &file, true).map_err(run_error))?;
    let stats = json_to_py(py, &run.stats)?;
    let metrics = json_to_py(py, &run.metrics)?;
    let summary = json_to_py(
        py,
        &serde_json::json!({
            "scenario": sc.name(),
            "controller": run.controller,
            "coordinates": run.coordinates,
            "metrics": run.metrics,
            "stats": run.stats,
            "files": Vec::<String>::new(),
        }),
    )?;
    let n = run.coordinates.len();
    let (t, signals) = match run.series {
        Some(s) => {
            let k = s.t.len();
            let t = numpy::PyArray1::from_vec(py, s.t).into_any().unbind();
            let mut out = Vec::new();
            for sig in s.signals {
                let a = numpy::ndarray::Array2::from_shape_vec((k, n), sig.data).map_err(|e| {
                    PyRuntimeError::new_err(format!(
                        "internal error in fxt: signal {}: {e}",
                        sig.name
                    ))
                })?;
                out.push(Signal {
                    name: sig.name.to_string(),
                    description: sig.description.to_string(),
                    data: numpy::IntoPyArray::into_pyarray(a, py).into_any().unbind(),
                });
            }
            (t, out)
        }
        None => (
            numpy::PyArray1::<f64>::from_vec(py, vec![])
                .into_any()
                .unbind(),
            vec![],
        ),
    };
    Ok(Simulation {
        name: sc.name().to_string(),
        model: sc.model.clone(),
        controller: run.controller,
        coordinates: run.coordinates,
        specialized: run.specialized,
        t,
        signals,
        metrics: metrics.unbind(),
        stats: stats.unbind(),
        summary: summary.unbind(),
    })
}

/// The scenario arguments shared by `check`, `synthesize` and `certify` (the CLI's
/// `--model --scenario --set --budget --accuracy --torque-limit`).
struct ScenarioArgs<'a, 'py> {
    scenario: Option<&'a Bound<'py, PyAny>>,
    overrides: Option<&'a Bound<'py, PyDict>>,
    budget: Option<f64>,
    accuracy: Option<&'a Bound<'py, PyAny>>,
    torque_limit: Option<&'a Bound<'py, PyAny>>,
}

impl ScenarioArgs<'_, '_> {
    /// The scenario for `model`, with `extra` overrides after `overrides` and before the
    /// requirement arguments (the CLI's order).
    fn scenario(&self, model: &str, extra: &[String]) -> PyResult<(Scenario, String)> {
        let mut sets = sets_of(self.overrides)?;
        sets.extend_from_slice(extra);
        if let Some(b) = self.budget {
            sets.push(format!("requirement.budget={}", toml_f64(b)));
        }
        if let Some(a) = self.accuracy {
            sets.push(format!(
                "requirement.accuracy={}",
                toml_list(&values::numbers(a, "accuracy")?)
            ));
        }
        if let Some(t) = self.torque_limit {
            match t.cast::<PyString>() {
                Ok(s) if s.to_cow()?.trim() == "urdf" => {
                    sets.push("requirement.torque_limit=\"urdf\"".into())
                }
                Ok(s) => {
                    return Err(value_error(format!(
                        "torque_limit = {:?}: expected numbers or \"urdf\"",
                        s.to_cow()?
                    )))
                }
                Err(_) => sets.push(format!(
                    "requirement.torque_limit={}",
                    toml_list(&values::numbers(t, "torque_limit")?)
                )),
            }
        }
        match source(self.scenario, "scenario")? {
            Some(Source::File(p)) => check_lib::scenario_for(Some(model), Some(&p), &sets),
            Some(Source::Text(text)) => {
                check_lib::model_agrees(&text, SCENARIO_DICT, model)
                    .map_err(|e| library_error(&e))?;
                let mut all = vec![format!("model={}", toml::Value::String(model.into()))];
                all.extend(sets);
                Scenario::from_toml_with(&text, SCENARIO_DICT, &all)
                    .map(|sc| (sc, SCENARIO_DICT.to_string()))
                    .map_err(Into::into)
            }
            None => check_lib::scenario_for(Some(model), None, &sets),
        }
        .map_err(|e| library_error(&e))
    }
}

/// The proof-constant and premise arguments of `check` and `certify` (the CLI's
/// `--gamma0 --rho-v --eta-s --t-bound --t-rate-bound --t-jump-bound`).
struct BoundArgs<'a, 'py> {
    gamma0: Option<f64>,
    rho_v: Option<f64>,
    eta_s: Option<f64>,
    t_bound: Option<&'a Bound<'py, PyAny>>,
    t_rate_bound: Option<&'a Bound<'py, PyAny>>,
    t_jump_bound: Option<&'a Bound<'py, PyAny>>,
}

impl BoundArgs<'_, '_> {
    fn options(&self) -> PyResult<CheckOptions> {
        let constants = ProofConstants::overridden(self.gamma0, self.rho_v, self.eta_s)
            .map_err(|c| value_error(format!("{} = {}: {}", c.name, c.value, c.requirement)))?;
        let list = |v: Option<&Bound<'_, PyAny>>, name: &str| {
            v.map(|v| values::numbers(v, name)).transpose()
        };
        Ok(CheckOptions {
            constants,
            t_bound: list(self.t_bound, "t_bound")?,
            t_rate_bound: list(self.t_rate_bound, "t_rate_bound")?,
            t_jump_bound: list(self.t_jump_bound, "t_jump_bound")?,
        })
    }
}

/// A gain file for one call: the caller's, or a temporary one written from a dict (and
/// removed when this is dropped).
struct GainsPath {
    path: PathBuf,
    temporary: bool,
}

impl Drop for GainsPath {
    fn drop(&mut self) {
        if self.temporary {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Argument `name` (a path or a dict of gain-file sections) as a gain file for `model`.
fn gains_path(v: &Bound<'_, PyAny>, model: &str, name: &str) -> PyResult<GainsPath> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    match source(Some(v), name)? {
        Some(Source::File(path)) => Ok(GainsPath {
            path,
            temporary: false,
        }),
        Some(Source::Text(text)) => {
            let label = format!("{name} (dict)");
            // An unknown model is left to the library, which names it like the CLI.
            if let Some(Err(e)) = fxt_generated::with_model!(model, m => {
                gains_file::parse_file::<{ m::DOF }>(&text, &label, model).map(|_| ())
            }) {
                return Err(library_error(&e));
            }
            let path = std::env::temp_dir().join(format!(
                "fxt-{name}-{}-{}.toml",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::write(&path, text)
                .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
            Ok(GainsPath {
                path,
                temporary: true,
            })
        }
        None => Err(value_error(format!(
            "{name}: expected a gain file path or a dict"
        ))),
    }
}

/// Checks a gain set (``verify check --json``): every condition of the paper, the
/// fixed-time bounds, the convergence regions and the requirement.
///
/// ``gains`` is a gain file path or a dict with the sections ``observer``, ``surface``,
/// ``reaching`` (and optionally ``constants``, ``premise``, ``requirement``), keys as in
/// gain files. Keyword arguments are the CLI's flags: ``scenario`` (path or dict),
/// ``overrides`` (dict of ``--set`` fields), ``budget``, ``accuracy``, ``torque_limit``
/// (numbers or ``"urdf"``), ``gamma0``, ``rho_v``, ``eta_s``, ``t_bound``,
/// ``t_rate_bound``, ``t_jump_bound``. Returns the report as a dict; ``report["ok"]`` is
/// False when a check fails (nothing is raised for that).
#[pyfunction]
#[pyo3(signature = (
    model, gains, *, scenario = None, overrides = None, budget = None, accuracy = None,
    torque_limit = None, gamma0 = None, rho_v = None, eta_s = None, t_bound = None,
    t_rate_bound = None, t_jump_bound = None
))]
#[allow(clippy::too_many_arguments)]
pub fn check<'py>(
    py: Python<'py>,
    model: &str,
    gains: &Bound<'py, PyAny>,
    scenario: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
    budget: Option<f64>,
    accuracy: Option<&Bound<'py, PyAny>>,
    torque_limit: Option<&Bound<'py, PyAny>>,
    gamma0: Option<f64>,
    rho_v: Option<f64>,
    eta_s: Option<f64>,
    t_bound: Option<&Bound<'py, PyAny>>,
    t_rate_bound: Option<&Bound<'py, PyAny>>,
    t_jump_bound: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let o = BoundArgs {
        gamma0,
        rho_v,
        eta_s,
        t_bound,
        t_rate_bound,
        t_jump_bound,
    }
    .options()?;
    let (sc, label) = ScenarioArgs {
        scenario,
        overrides,
        budget,
        accuracy,
        torque_limit,
    }
    .scenario(model, &[])?;
    let g = gains_path(gains, model, "gains")?;
    let r = detached(py, || {
        check_lib::check_file(&sc, &label, &g.path, &o).map_err(|e| library_error(&e))
    })?;
    json_to_py(py, &r)
}

/// The effort weights of a synthesis from dict `w` (decision gain -> weight; the CLI's
/// `--weights K4=2,K_s=0.1`).
fn weights(w: Option<&Bound<'_, PyDict>>) -> PyResult<[f64; 9]> {
    let mut out = [1.0; 9];
    let keys: Vec<&str> = GAINS.iter().map(|(_, k)| *k).collect();
    for (k, v) in w.into_iter().flat_map(|d| d.iter()) {
        let key: String = k
            .extract()
            .map_err(|_| value_error("weights: keys must be decision gain names (str)"))?;
        let j = keys.iter().position(|x| *x == key).ok_or_else(|| {
            value_error(format!(
                "weights: unknown gain `{key}`; decision gains: {}",
                keys.join(", ")
            ))
        })?;
        out[j] = v
            .extract()
            .map_err(|_| value_error(format!("weights[{key:?}]: expected a number")))?;
    }
    Ok(out)
}

/// `synthesize_file` writes its candidate gain file to a name made from the process id
/// when there is no `out`: one synthesis at a time in this process.
static SYNTHESIS: Mutex<()> = Mutex::new(());

/// Synthesises gains for a settling budget and an accuracy (``verify synthesize --json``),
/// confirmed by a certificate of ``samples`` runs.
///
/// Keyword arguments are the CLI's flags: ``budget`` (s), ``accuracy`` (one value or one
/// per coordinate), ``torque_limit``, ``scenario``, ``overrides``, ``template`` (gain
/// file path or dict), ``weights`` (dict gain -> weight), ``min_gain``, ``max_gain``,
/// ``samples``, ``confirm`` (False: no certificate), ``seed``, ``search`` (False: keep the
/// template's exponents and the default constants), ``rounds``, ``out`` (write the gain
/// file there, and its certificate next to it, if it passes — the way to keep the full
/// gain set for ``certify``). Returns the report as a dict; ``report["ok"]`` is False when
/// no certified gain set was found.
#[pyfunction]
#[pyo3(signature = (
    model, *, budget = None, accuracy = None, torque_limit = None, scenario = None,
    overrides = None, template = None, weights = None, min_gain = 1e-3, max_gain = 1e5,
    samples = 64, confirm = true, seed = 1, search = true, rounds = 6, out = None
))]
#[allow(clippy::too_many_arguments)]
pub fn synthesize<'py>(
    py: Python<'py>,
    model: &str,
    budget: Option<f64>,
    accuracy: Option<&Bound<'py, PyAny>>,
    torque_limit: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
    template: Option<&Bound<'py, PyAny>>,
    weights: Option<&Bound<'py, PyDict>>,
    min_gain: f64,
    max_gain: f64,
    samples: usize,
    confirm: bool,
    seed: u64,
    search: bool,
    rounds: usize,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let (sc, label) = ScenarioArgs {
        scenario,
        overrides,
        budget,
        accuracy,
        torque_limit,
    }
    .scenario(model, &[])?;
    let o = SynthOptions {
        weights: self::weights(weights)?,
        gain_box: [min_gain, max_gain],
        search_exponents: search,
        search_constants: search,
        rounds,
        samples: if confirm { samples } else { 0 },
        seed,
        ..SynthOptions::default()
    };
    let template = template
        .filter(|t| !t.is_none())
        .map(|t| gains_path(t, model, "template"))
        .transpose()?;
    let r = detached(py, || {
        let _one = SYNTHESIS.lock().unwrap_or_else(|p| p.into_inner());
        synth::synthesize_file(
            &sc,
            &label,
            template.as_ref().map(|t| t.path.as_path()),
            &o,
            out.as_deref(),
            &certify_lib::Silent,
        )
        .map_err(|e| library_error(&e))
    })?;
    json_to_py(py, &r)
}

/// `shard`: `"i/N"` or `(i, N)`.
fn shard(v: Option<&Bound<'_, PyAny>>) -> PyResult<(usize, usize)> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok((0, 1));
    };
    let bad = || {
        value_error(format!(
            "shard = {}: expected \"i/N\" or (i, N) with 0 <= i < N",
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    };
    let (i, n) = if let Ok(s) = v.cast::<PyString>() {
        let s = s.to_cow()?;
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        )
    } else {
        v.extract::<(usize, usize)>().map_err(|_| bad())?
    };
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Certifies a gain set (``verify certify --json``): the check, confirmed by a sweep of
/// ``samples`` closed-loop runs under sampled perturbations (seeded by ``seed``).
///
/// ``gains`` is a gain file path or a dict (as for ``check``). Keyword arguments are the
/// CLI's flags: ``samples`` (default 64, or the count ``epsilon`` needs), ``confidence``
/// (of the Clopper–Pearson guarantee, default 0.95), ``epsilon`` (run as many samples as
/// zero violations need to certify this violation probability; not with ``samples``),
/// ``seed``, ``shard`` (``"i/N"``), ``duration``, ``dt``,
/// ``horizon`` (``"bound"`` or ``"scenario"``), ``settled_dt`` (0: the scenario's step
/// throughout), ``out`` (also write the certificate there, atomically), and those of
/// ``check``. Returns the certificate as a dict; ``certificate["ok"]`` is False when it
/// fails (nothing is raised for that).
#[pyfunction]
#[pyo3(signature = (
    model, gains, *, samples = None, confidence = certify_lib::CONFIDENCE, epsilon = None,
    seed = 1, shard = None, duration = None, dt = None,
    horizon = "bound", settled_dt = certify_lib::SETTLED_DT, out = None, scenario = None,
    overrides = None, budget = None, accuracy = None, torque_limit = None, gamma0 = None,
    rho_v = None, eta_s = None, t_bound = None, t_rate_bound = None, t_jump_bound = None
))]
#[allow(clippy::too_many_arguments)]
pub fn certify<'py>(
    py: Python<'py>,
    model: &str,
    gains: &Bound<'py, PyAny>,
    samples: Option<usize>,
    confidence: f64,
    epsilon: Option<f64>,
    seed: u64,
    shard: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    dt: Option<f64>,
    horizon: &str,
    settled_dt: f64,
    out: Option<PathBuf>,
    scenario: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
    budget: Option<f64>,
    accuracy: Option<&Bound<'py, PyAny>>,
    torque_limit: Option<&Bound<'py, PyAny>>,
    gamma0: Option<f64>,
    rho_v: Option<f64>,
    eta_s: Option<f64>,
    t_bound: Option<&Bound<'py, PyAny>>,
    t_rate_bound: Option<&Bound<'py, PyAny>>,
    t_jump_bound: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    if !(settled_dt.is_finite() && settled_dt >= 0.0) {
        return Err(value_error(format!(
            "settled_dt = {settled_dt}: must be finite and >= 0"
        )));
    }
    certify_lib::guarantee::validate(confidence, epsilon).map_err(value_error)?;
    let samples = match (samples, epsilon) {
        (Some(_), Some(_)) => {
            return Err(value_error(
                "samples and epsilon: give one (epsilon chooses the sample count)",
            ))
        }
        (Some(n), None) => n,
        (None, Some(e)) => certify_lib::samples_for(e, confidence),
        (None, None) => 64,
    };
    let sweep = SweepOptions {
        samples,
        confidence,
        epsilon,
        seed,
        shard: self::shard(shard)?,
        horizon: match horizon {
            "bound" => Horizon::Bound,
            "scenario" => Horizon::Scenario,
            h => {
                return Err(value_error(format!(
                    "horizon = {h:?}: expected \"bound\" or \"scenario\""
                )))
            }
        },
        settled_dt: (settled_dt > 0.0).then_some(settled_dt),
    };
    let co = BoundArgs {
        gamma0,
        rho_v,
        eta_s,
        t_bound,
        t_rate_bound,
        t_jump_bound,
    }
    .options()?;
    let mut extra = Vec::new();
    if let Some(d) = duration {
        extra.push(format!("duration={}", toml_f64(d)));
    }
    if let Some(dt) = dt {
        extra.push(format!("simulation.dt={}", toml_f64(dt)));
    }
    let (sc, label) = ScenarioArgs {
        scenario,
        overrides,
        budget,
        accuracy,
        torque_limit,
    }
    .scenario(model, &extra)?;
    let g = gains_path(gains, model, "gains")?;
    let c = detached(py, || {
        let c = certify_lib::certify(&sc, &label, &g.path, &sweep, &co, &certify_lib::Silent)
            .map_err(|e| library_error(&e))?;
        if let Some(out) = &out {
            certify_lib::write_atomic(out, &c).map_err(|e| library_error(&e))?;
        }
        Ok(c)
    })?;
    json_to_py(py, &c)
}
