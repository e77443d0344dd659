//! `fxt.simulate`, `fxt.check`, `fxt.synthesize`, `fxt.certify`: the `verify` CLI's
//! subcommands as Python functions.
//!
//! Each fills the library's typed request from its keyword arguments, as the CLI fills it
//! from its flags (`budget=` is `--budget`; keyword arguments win over `overrides`, which
//! win over the scenario file), runs it, and returns what `--json` prints, parsed into
//! Python objects ([`crate::values`]). Defaults and validation are the library's: a
//! keyword argument left out takes the request's default. A report that is "not ok" (a
//! failing check or certificate, a synthesis that found nothing) is returned, not raised:
//! its `ok` is `False`.
//!
//! A gain set or template given as a dict goes in as TOML text, read once like a file
//! (errors, reports and certificates name it `gains (dict)`); pass a path to certify a
//! file that stays.

use crate::errors::{detached, library_error, value_error};
use crate::values::{self, json_to_py};
use fxt_certify::{self as certify_lib, CertifyRequest, Shard, SweepRequest};
use fxt_proof::check::{CheckOptions, CheckRequest, PremiseBounds};
use fxt_sim::request::{ScenarioPatch, ScenarioRequest, SimulateRequest, TorqueLimit};
use fxt_sim::scenario::RunError;
use fxt_sim::source::Source;
use fxt_synth::{self as synth, SynthOptions, SynthRequest};
use pyo3::exceptions::{PyAttributeError, PyKeyError, PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::Mutex;

/// Label of a scenario given as a dict (in messages and reports).
const SCENARIO_DICT: &str = "(scenario dict)";

/// Label of a scenario given only by keyword arguments.
const KEYWORDS: &str = "(keyword arguments)";

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Argument `name`: a path (`str` or `os.PathLike`) or a dict (labelled `label`).
fn source(v: Option<&Bound<'_, PyAny>>, name: &str, label: &str) -> PyResult<Option<Source>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Some(Source::Text {
            label: label.to_string(),
            text: values::to_toml_text(d, name)?,
        }));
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

/// The overrides of dict `d` as (field path, value).
fn overrides_of(d: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, toml::Value)>> {
    let mut out = Vec::new();
    if let Some(d) = d {
        values::overrides(d, "", &mut out)?;
    }
    Ok(out)
}

fn run_error(e: RunError) -> PyErr {
    match &e {
        RunError::Sim { .. } | RunError::NonFinite(_) => PyRuntimeError::new_err(e.to_string()),
        RunError::Output { .. } => PyOSError::new_err(e.to_string()),
        RunError::Scenario(_) | RunError::Request(_) => library_error(&e),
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
    let patch = ScenarioPatch {
        values: overrides_of(overrides)?,
        ..ScenarioPatch::default()
    };
    let request = SimulateRequest {
        record: true,
        ..SimulateRequest::new(
            source(scenario, "scenario", SCENARIO_DICT)?,
            patch,
            KEYWORDS,
        )
    };
    let (resolved, run) = detached(py, || request.run().map_err(run_error))?;
    let sc = resolved.scenario;
    let stats = json_to_py(py, &run.stats)?;
    let metrics = json_to_py(py, &run.metrics)?;
    let summary = json_to_py(py, &run.summary(&[]))?;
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
    flown: LoopArgs<'a, 'py>,
}

/// The flown loop's keyword arguments (the CLI's `--control-rate --quantization --noise-q
/// --noise-qd --initial-error --initial-rate --torque-rate-limit`), one value or one per
/// coordinate where the flag takes several.
#[derive(Default)]
struct LoopArgs<'a, 'py> {
    control_rate: Option<f64>,
    quantization: Option<&'a Bound<'py, PyAny>>,
    noise_q: Option<&'a Bound<'py, PyAny>>,
    noise_qd: Option<&'a Bound<'py, PyAny>>,
    initial_error: Option<&'a Bound<'py, PyAny>>,
    initial_rate: Option<&'a Bound<'py, PyAny>>,
    torque_rate_limit: Option<&'a Bound<'py, PyAny>>,
}

impl LoopArgs<'_, '_> {
    /// `patch` with these fields set.
    fn fill(&self, patch: &mut ScenarioPatch) -> PyResult<()> {
        let each = |v: Option<&Bound<'_, PyAny>>, name: &str| {
            v.map(|v| values::numbers(v, name)).transpose()
        };
        patch.control_rate = self.control_rate;
        patch.quantization = each(self.quantization, "quantization")?;
        patch.noise_q = each(self.noise_q, "noise_q")?;
        patch.noise_qd = each(self.noise_qd, "noise_qd")?;
        patch.initial_error = each(self.initial_error, "initial_error")?;
        patch.initial_rate = each(self.initial_rate, "initial_rate")?;
        patch.torque_rate_limit = each(self.torque_rate_limit, "torque_rate_limit")?;
        Ok(())
    }
}

impl ScenarioArgs<'_, '_> {
    /// The scenario request for `model` (the CLI's `--model --scenario --set --budget
    /// --accuracy --torque-limit`).
    fn request(&self, model: &str) -> PyResult<ScenarioRequest> {
        let accuracy = self
            .accuracy
            .map(|a| values::numbers(a, "accuracy"))
            .transpose()?;
        let mut patch = ScenarioPatch {
            values: overrides_of(self.overrides)?,
            budget: self.budget,
            accuracy,
            torque_limit: self.torque_limit.map(torque_limit).transpose()?,
            ..ScenarioPatch::default()
        };
        self.flown.fill(&mut patch)?;
        Ok(ScenarioRequest {
            source: source(self.scenario, "scenario", SCENARIO_DICT)?,
            model: Some(model.to_string()),
            patch,
            ..ScenarioRequest::default()
        })
    }
}

/// `torque_limit`: `"urdf"`, `"none"`, a number or a sequence of numbers.
fn torque_limit(t: &Bound<'_, PyAny>) -> PyResult<TorqueLimit> {
    match t.cast::<PyString>() {
        Ok(s) if s.to_cow()?.trim() == "urdf" => Ok(TorqueLimit::Urdf),
        Ok(s) if s.to_cow()?.trim() == "none" => Ok(TorqueLimit::None),
        Ok(s) => Err(value_error(format!(
            "torque_limit = {:?}: expected numbers, \"urdf\" or \"none\"",
            s.to_cow()?
        ))),
        Err(_) => Ok(TorqueLimit::Values(values::numbers(t, "torque_limit")?)),
    }
}

/// The proof-constant and premise arguments of `check` and `certify` (the CLI's
/// `--gamma0 --rho-v --eta-s --t-max --t-rate-max --t-jump`).
struct BoundArgs<'a, 'py> {
    gamma0: Option<f64>,
    rho_v: Option<f64>,
    eta_s: Option<f64>,
    t_max: Option<&'a Bound<'py, PyAny>>,
    t_rate_max: Option<&'a Bound<'py, PyAny>>,
    t_jump: Option<&'a Bound<'py, PyAny>>,
}

impl BoundArgs<'_, '_> {
    fn options(&self) -> PyResult<CheckOptions> {
        let list = |v: Option<&Bound<'_, PyAny>>, name: &str| {
            v.map(|v| values::numbers(v, name)).transpose()
        };
        let premise = PremiseBounds {
            t_max: list(self.t_max, "t_max")?,
            t_rate_max: list(self.t_rate_max, "t_rate_max")?,
            t_jump: list(self.t_jump, "t_jump")?,
        };
        CheckOptions::new(self.gamma0, self.rho_v, self.eta_s, premise)
            .map_err(|e| library_error(&e))
    }
}

/// Argument `name`: a gain file path or a dict of gain-file sections.
fn gains_source(v: &Bound<'_, PyAny>, name: &str) -> PyResult<Source> {
    source(Some(v), name, &format!("{name} (dict)"))?
        .ok_or_else(|| value_error(format!("{name}: expected a gain file path or a dict")))
}

/// Checks a gain set (``verify check --json``): every condition of the paper, the
/// fixed-time bounds, the convergence regions and the requirement.
///
/// ``gains`` is a gain file path or a dict with the sections ``observer``, ``surface``,
/// ``reaching`` (and optionally ``constants``, ``premise``, ``requirement``), keys as in
/// gain files. Keyword arguments are the CLI's flags: ``scenario`` (path or dict),
/// ``overrides`` (dict of ``--set`` fields), ``budget``, ``accuracy``, ``torque_limit``
/// (numbers or ``"urdf"``), ``gamma0``, ``rho_v``, ``eta_s``, ``t_max``,
/// ``t_rate_max``, ``t_jump``, and the flown loop's ``control_rate`` (Hz),
/// ``quantization``, ``noise_q``, ``noise_qd``, ``initial_error``, ``initial_rate``,
/// ``torque_rate_limit``. Returns the report as a dict; ``report["ok"]`` is
/// False when a check fails (nothing is raised for that).
#[pyfunction]
#[pyo3(signature = (
    model, gains, *, scenario = None, overrides = None, budget = None, accuracy = None,
    torque_limit = None, gamma0 = None, rho_v = None, eta_s = None, t_max = None,
    t_rate_max = None, t_jump = None, control_rate = None, quantization = None, noise_q = None, noise_qd = None,
    initial_error = None, initial_rate = None, torque_rate_limit = None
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
    t_max: Option<&Bound<'py, PyAny>>,
    t_rate_max: Option<&Bound<'py, PyAny>>,
    t_jump: Option<&Bound<'py, PyAny>>,
    control_rate: Option<f64>,
    quantization: Option<&Bound<'py, PyAny>>,
    noise_q: Option<&Bound<'py, PyAny>>,
    noise_qd: Option<&Bound<'py, PyAny>>,
    initial_error: Option<&Bound<'py, PyAny>>,
    initial_rate: Option<&Bound<'py, PyAny>>,
    torque_rate_limit: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let request = CheckRequest {
        scenario: ScenarioArgs {
            scenario,
            overrides,
            budget,
            accuracy,
            torque_limit,
            flown: LoopArgs {
                control_rate,
                quantization,
                noise_q,
                noise_qd,
                initial_error,
                initial_rate,
                torque_rate_limit,
            },
        }
        .request(model)?,
        gains: gains_source(gains, "gains")?,
        options: BoundArgs {
            gamma0,
            rho_v,
            eta_s,
            t_max,
            t_rate_max,
            t_jump,
        }
        .options()?,
    };
    let r = detached(py, || request.run().map_err(|e| library_error(&e)))?;
    json_to_py(py, &r)
}

/// The effort weights of a synthesis from dict `w` (decision gain -> weight; the CLI's
/// `--weights K4=2,K_s=0.1`).
fn weights(w: Option<&Bound<'_, PyDict>>) -> PyResult<[f64; 9]> {
    let mut items = Vec::new();
    for (k, v) in w.into_iter().flat_map(|d| d.iter()) {
        let key: String = k
            .extract()
            .map_err(|_| value_error("weights: keys must be decision gain names (str)"))?;
        let value = v
            .extract()
            .map_err(|_| value_error(format!("weights[{key:?}]: expected a number")))?;
        items.push((key, value));
    }
    synth::weights(&items).map_err(|e| library_error(&e))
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
/// gain set for ``certify``), and the flown loop's ``control_rate``, ``quantization``,
/// ``noise_q``, ``noise_qd``, ``initial_error``, ``initial_rate``, ``torque_rate_limit``.
/// Returns the report as a dict; ``report["ok"]`` is False when
/// no certified gain set was found.
#[pyfunction]
#[pyo3(signature = (
    model, *, budget = None, accuracy = None, torque_limit = None, scenario = None,
    overrides = None, template = None, weights = None, min_gain = None, max_gain = None,
    samples = None, confirm = true, seed = None, search = true, rounds = None, out = None, control_rate = None, quantization = None, noise_q = None, noise_qd = None,
    initial_error = None, initial_rate = None, torque_rate_limit = None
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
    min_gain: Option<f64>,
    max_gain: Option<f64>,
    samples: Option<usize>,
    confirm: bool,
    seed: Option<u64>,
    search: bool,
    rounds: Option<usize>,
    out: Option<PathBuf>,
    control_rate: Option<f64>,
    quantization: Option<&Bound<'py, PyAny>>,
    noise_q: Option<&Bound<'py, PyAny>>,
    noise_qd: Option<&Bound<'py, PyAny>>,
    initial_error: Option<&Bound<'py, PyAny>>,
    initial_rate: Option<&Bound<'py, PyAny>>,
    torque_rate_limit: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let d = SynthOptions::default();
    let options = SynthOptions {
        weights: self::weights(weights)?,
        gain_box: [
            min_gain.unwrap_or(d.gain_box[0]),
            max_gain.unwrap_or(d.gain_box[1]),
        ],
        search_exponents: search,
        search_constants: search,
        rounds: rounds.unwrap_or(d.rounds),
        samples: if confirm {
            samples.unwrap_or(d.samples)
        } else {
            0
        },
        seed: seed.unwrap_or(d.seed),
        ..d
    };
    let request = SynthRequest {
        scenario: ScenarioArgs {
            scenario,
            overrides,
            budget,
            accuracy,
            torque_limit,
            flown: LoopArgs {
                control_rate,
                quantization,
                noise_q,
                noise_qd,
                initial_error,
                initial_rate,
                torque_rate_limit,
            },
        }
        .request(model)?,
        template: template
            .filter(|t| !t.is_none())
            .map(|t| gains_source(t, "template"))
            .transpose()?,
        options,
        out,
    };
    let r = detached(py, || {
        let _one = SYNTHESIS.lock().unwrap_or_else(|p| p.into_inner());
        request
            .run(&certify_lib::Silent)
            .map_err(|e| library_error(&e))
    })?;
    json_to_py(py, &r)
}

/// `shard`: `"i/N"` or `(i, N)`.
fn shard(v: Option<&Bound<'_, PyAny>>) -> PyResult<Shard> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(Shard::WHOLE);
    };
    let shard = if let Ok(s) = v.cast::<PyString>() {
        s.to_cow()?.parse::<Shard>()
    } else {
        let (i, n) = v.extract::<(usize, usize)>().map_err(|_| {
            value_error(format!(
                "shard = {}: expected \"i/N\" or (i, N) with 0 <= i < N",
                v.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        Shard::new(i, n)
    };
    shard.map_err(|e| library_error(&e))
}

/// The sweep keywords of ``certify``, as given.
struct SweepArgs<'a, 'py> {
    samples: Option<usize>,
    confidence: Option<f64>,
    epsilon: Option<f64>,
    seed: Option<u64>,
    shard: Option<&'a Bound<'py, PyAny>>,
    horizon: Option<&'a str>,
    settled_dt: Option<f64>,
    allow_simulation_only: bool,
}

impl SweepArgs<'_, '_> {
    /// The [`SweepRequest`] they fill; the library's defaults where a keyword is absent.
    fn request(self) -> PyResult<SweepRequest> {
        let d = SweepRequest::default();
        Ok(SweepRequest {
            samples: self.samples,
            confidence: self.confidence.unwrap_or(d.confidence),
            epsilon: self.epsilon,
            seed: self.seed.unwrap_or(d.seed),
            shard: shard(self.shard)?,
            horizon: match self.horizon {
                Some(h) => h.parse().map_err(|e| library_error(&e))?,
                None => d.horizon,
            },
            settled_dt: self.settled_dt.unwrap_or(d.settled_dt),
            allow_simulation_only: self.allow_simulation_only,
        })
    }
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
/// throughout), ``allow_simulation_only`` (a set-up outside the proof, such as the
/// as-printed observer surface, gives a report of ``kind`` ``"simulation_only"`` instead of
/// raising), ``out`` (also write the certificate there, atomically), and those of
/// ``check`` (with the flown loop's). Returns the certificate as a dict; ``certificate["ok"]`` is False when it
/// fails or is simulation-only (nothing is raised for that). ``epsilon`` sizes the sweep
/// so that its random draws (``certificate["guarantee"]["random_draws"]``, all samples but
/// the three fixed ones) reach it.
#[pyfunction]
#[pyo3(signature = (
    model, gains, *, samples = None, confidence = None, epsilon = None,
    seed = None, shard = None, duration = None, dt = None,
    horizon = None, settled_dt = None, allow_simulation_only = false, out = None,
    scenario = None, overrides = None, budget = None, accuracy = None, torque_limit = None,
    gamma0 = None, rho_v = None, eta_s = None, t_max = None, t_rate_max = None,
    t_jump = None, control_rate = None, quantization = None, noise_q = None, noise_qd = None,
    initial_error = None, initial_rate = None, torque_rate_limit = None
))]
#[allow(clippy::too_many_arguments)]
pub fn certify<'py>(
    py: Python<'py>,
    model: &str,
    gains: &Bound<'py, PyAny>,
    samples: Option<usize>,
    confidence: Option<f64>,
    epsilon: Option<f64>,
    seed: Option<u64>,
    shard: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    dt: Option<f64>,
    horizon: Option<&str>,
    settled_dt: Option<f64>,
    allow_simulation_only: bool,
    out: Option<PathBuf>,
    scenario: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
    budget: Option<f64>,
    accuracy: Option<&Bound<'py, PyAny>>,
    torque_limit: Option<&Bound<'py, PyAny>>,
    gamma0: Option<f64>,
    rho_v: Option<f64>,
    eta_s: Option<f64>,
    t_max: Option<&Bound<'py, PyAny>>,
    t_rate_max: Option<&Bound<'py, PyAny>>,
    t_jump: Option<&Bound<'py, PyAny>>,
    control_rate: Option<f64>,
    quantization: Option<&Bound<'py, PyAny>>,
    noise_q: Option<&Bound<'py, PyAny>>,
    noise_qd: Option<&Bound<'py, PyAny>>,
    initial_error: Option<&Bound<'py, PyAny>>,
    initial_rate: Option<&Bound<'py, PyAny>>,
    torque_rate_limit: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let sweep = SweepArgs {
        samples,
        confidence,
        epsilon,
        seed,
        shard,
        horizon,
        settled_dt,
        allow_simulation_only,
    }
    .request()?;
    let mut scenario = ScenarioArgs {
        scenario,
        overrides,
        budget,
        accuracy,
        torque_limit,
        flown: LoopArgs {
            control_rate,
            quantization,
            noise_q,
            noise_qd,
            initial_error,
            initial_rate,
            torque_rate_limit,
        },
    }
    .request(model)?;
    scenario.patch.duration = duration;
    scenario.patch.dt = dt;
    let request = CertifyRequest {
        scenario,
        gains: gains_source(gains, "gains")?,
        check: BoundArgs {
            gamma0,
            rho_v,
            eta_s,
            t_max,
            t_rate_max,
            t_jump,
        }
        .options()?,
        sweep,
    };
    let c = detached(py, || {
        let c = request
            .run(&certify_lib::Silent)
            .map_err(|e| library_error(&e))?;
        if let Some(out) = &out {
            certify_lib::write_atomic(out, &c).map_err(|e| library_error(&e))?;
        }
        Ok(c)
    })?;
    json_to_py(py, &c)
}
