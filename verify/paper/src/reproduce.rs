//! `verify reproduce`: the paper's Cases 1–4 next to the figures it reports.
//!
//! Every run is one of the shipped scenario files in `verify/scenarios/` (embedded here with
//! `include_str!`, so the command and the files cannot drift apart). Rows compare one run's
//! [`Metrics`] with the paper's numbers from Section 5; a row may reuse a run (Case 3's
//! "with FASMDOB" and Case 4's "NFTSMC" rows are the Case 1 run, whose initial state
//! `q(0) = 0` they share) or aggregate several (Case 2's peak torques are the maxima over
//! its three initial states, as the paper quotes one set of maxima for Fig. 11).
//!
//! The runs are on [`REPRODUCE_MODEL`] (`paper_robot_l0`, joint 1 at Table 1's `L₀`) unless
//! the request names another model ([`ReproduceRequest::model`], `--model paper_robot`).
//!
//! Acceptance (issue 4): with Table 2 gains, the Case 1 and Case 3 mean tracking errors and
//! the Case 1 mean estimation errors are within ±25 % of the paper's values.

use fxt_control::paper::PaperGains;
use fxt_control::NftsmSurface;
use fxt_sim::model::ModelHandle;
use fxt_sim::request::{RequestError, ScenarioPatch};
use fxt_sim::scenario::requirement::scenario_torque_limit;
use fxt_sim::scenario::{self, RunError, Scenario, ScenarioRun};
use fxt_sim::sim::Metrics;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// The shipped scenarios the cases are built from: `(id, TOML)`.
pub const RUNS: &[(&str, &str)] = &[
    ("case1", include_str!("../../scenarios/case1.toml")),
    (
        "case1_ftdob",
        include_str!("../../scenarios/case1_ftdob.toml"),
    ),
    (
        "case1_fixed_gain",
        include_str!("../../scenarios/case1_fixed_gain.toml"),
    ),
    (
        "case1_b1_in_bound",
        include_str!("../../scenarios/case1_b1_in_bound.toml"),
    ),
    (
        "case2_q0_m02",
        include_str!("../../scenarios/case2_q0_m02.toml"),
    ),
    (
        "case2_q0_m05",
        include_str!("../../scenarios/case2_q0_m05.toml"),
    ),
    (
        "case3_no_observer",
        include_str!("../../scenarios/case3_no_observer.toml"),
    ),
    ("case4_ftc", include_str!("../../scenarios/case4_ftc.toml")),
    (
        "case4_fxtntsmc",
        include_str!("../../scenarios/case4_fxtntsmc.toml"),
    ),
    (
        "case4_fxtdob",
        include_str!("../../scenarios/case4_fxtdob.toml"),
    ),
];

/// The metric keys of the comparison, in print order: `(key, unit)`.
pub const METRICS: &[(&str, &str)] = &[
    ("convergence_time", "s"),
    ("mean_abs_error", "rad"),
    ("max_abs_torque", "N m"),
    ("peak_torque", "N m"),
    ("mean_abs_torque", "N m"),
    ("observer_convergence_time", "s"),
    ("mean_abs_estimation_error", "rad/s^2"),
];

/// The paper's reported figures for one row (`None`: not reported).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PaperFigures {
    /// Last time `|e| > 1e-3` (s).
    pub convergence_time: Option<[f64; 3]>,
    /// Mean `|e|` over 10–30 s.
    pub mean_abs_error: Option<[f64; 3]>,
    /// Max `|τ|`.
    pub max_abs_torque: Option<[f64; 3]>,
    /// Signed peak torque, as printed.
    pub peak_torque: Option<[f64; 3]>,
    /// Mean `|τ|` over 5–30 s.
    pub mean_abs_torque: Option<[f64; 3]>,
    /// Observer convergence time (s).
    pub observer_convergence_time: Option<[f64; 3]>,
    /// Mean `|T − T̂|` over 10–30 s.
    pub mean_abs_estimation_error: Option<[f64; 3]>,
}

impl PaperFigures {
    fn get(&self, key: &str) -> Option<[f64; 3]> {
        match key {
            "convergence_time" => self.convergence_time,
            "mean_abs_error" => self.mean_abs_error,
            "max_abs_torque" => self.max_abs_torque,
            "peak_torque" => self.peak_torque,
            "mean_abs_torque" => self.mean_abs_torque,
            "observer_convergence_time" => self.observer_convergence_time,
            "mean_abs_estimation_error" => self.mean_abs_estimation_error,
            _ => None,
        }
    }
}

/// Where a row's figures come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// One run.
    Run(&'static str),
    /// Peak torques: the largest `|τᵢ|` over several runs (other metrics absent).
    MaxTorqueOver(&'static [&'static str]),
}

/// One comparison row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Paper case (1–4).
    pub case: u8,
    /// Row id.
    pub id: &'static str,
    /// What the row is.
    pub label: &'static str,
    /// Where our figures come from.
    pub source: Source,
    /// The paper's figures.
    pub paper: PaperFigures,
    /// Remarks on the paper's figures.
    pub note: &'static str,
}

const CASE1_FASMDOB_EST: [f64; 3] = [4.3e-4, 5.1e-4, 2.8e-3];
const CASE1_FASMDOB_CONV: [f64; 3] = [0.05, 0.1, 0.12];
const CASE1_MEAN_E: [f64; 3] = [5.59e-5, 5.63e-5, 6.44e-5];

/// All rows, Cases 1–4 and the B₁ finding.
pub fn rows() -> Vec<Row> {
    let none = PaperFigures::default();
    vec![
        Row {
            case: 1,
            id: "case1",
            label: "FASMDOB-NFTSMC, Table 2, e(0) = [-0.3, 0.3, 0.3], qd(0) = 0 (Figs. 3-8)",
            source: Source::Run("case1"),
            paper: PaperFigures {
                convergence_time: Some([3.49, 2.81, 2.79]),
                mean_abs_error: Some(CASE1_MEAN_E),
                max_abs_torque: Some([149.716, 58.6195, 25.1937]),
                peak_torque: Some([-149.716, -58.6195, -25.1937]),
                mean_abs_torque: Some([10.1044, 8.0811, 8.0071]),
                observer_convergence_time: Some(CASE1_FASMDOB_CONV),
                mean_abs_estimation_error: Some(CASE1_FASMDOB_EST),
            },
            note: "",
        },
        Row {
            case: 1,
            id: "case1_ftdob",
            label: "NFTSMC + FTDOB (Fig. 6)",
            source: Source::Run("case1_ftdob"),
            paper: PaperFigures {
                observer_convergence_time: Some([2.25, 3.72, 1.89]),
                mean_abs_estimation_error: Some([5.7e-3, 5.6e-3, 2.4e-2]),
                ..none
            },
            note: "FTDOB form and gains not given in the paper (super-twisting, L = 5)",
        },
        Row {
            case: 1,
            id: "case1_fixed_gain",
            label: "FASMDOB without adaptive gain (Fig. 7)",
            source: Source::Run("case1_fixed_gain"),
            paper: PaperFigures {
                mean_abs_estimation_error: Some([2.9e-3, 2.9e-3, 2.3e-3]),
                ..none
            },
            note: "fixed chi_hat not given in the paper (1.0 used)",
        },
        Row {
            case: 1,
            id: "b1_in_bound",
            label: "finding: Case 1 with B1 = 0.1 (inside the paper's bound B1 < 0.191)",
            source: Source::Run("case1_b1_in_bound"),
            paper: none,
            note: "not in the paper",
        },
        Row {
            case: 2,
            id: "case2_q0_0",
            label: "q(0) = 0 (same run as Case 1)",
            source: Source::Run("case1"),
            paper: none,
            note: "",
        },
        Row {
            case: 2,
            id: "case2_q0_m02",
            label: "q(0) = [-0.2, 0.2, 0.2]",
            source: Source::Run("case2_q0_m02"),
            paper: none,
            note: "",
        },
        Row {
            case: 2,
            id: "case2_q0_m05",
            label: "q(0) = [-0.5, 0.5, 0.5]",
            source: Source::Run("case2_q0_m05"),
            paper: none,
            note: "",
        },
        Row {
            case: 2,
            id: "case2_max_torque",
            label: "largest torques over the three initial states (Fig. 11)",
            source: Source::MaxTorqueOver(&["case1", "case2_q0_m02", "case2_q0_m05"]),
            paper: PaperFigures {
                max_abs_torque: Some([272.475, 99.497, 50.331]),
                peak_torque: Some([-272.475, -99.497, -50.331]),
                ..none
            },
            note: "",
        },
        Row {
            case: 3,
            id: "case3",
            label: "NFTSMC without FASMDOB (Figs. 12-13)",
            source: Source::Run("case3_no_observer"),
            paper: PaperFigures {
                mean_abs_error: Some([1.36e-2, 3.78e-2, 2.89e-1]),
                ..none
            },
            note: "",
        },
        Row {
            case: 3,
            id: "case3_with_fasmdob",
            label: "FASMDOB-NFTSMC (same run as Case 1)",
            source: Source::Run("case1"),
            paper: PaperFigures {
                mean_abs_error: Some(CASE1_MEAN_E),
                ..none
            },
            note: "",
        },
        Row {
            case: 4,
            id: "case4_ftc",
            label: "FTC (46) + FASMDOB, q(0) = 0 (Figs. 14-15)",
            source: Source::Run("case4_ftc"),
            paper: PaperFigures {
                convergence_time: Some([3.22, 1.75, 1.99]),
                mean_abs_error: Some([1e-3, 1e-3, 1e-3]),
                ..none
            },
            note: "paper: FTC mean error 'only achieves 1e-3' (order of magnitude); FTC gains not given",
        },
        Row {
            case: 4,
            id: "case4_nftsmc",
            label: "FASMDOB-NFTSMC, q(0) = 0 (same run as Case 1; Figs. 14-15)",
            source: Source::Run("case1"),
            paper: PaperFigures {
                convergence_time: Some([1.65, 1.35, 1.37]),
                mean_abs_error: Some([1e-5, 1e-5, 1e-5]),
                ..none
            },
            note: "same initial state as Case 1, yet the paper's Case 1 times are 3.49, 2.81, 2.79 s; \
                   mean error 'reaches 1e-5' (order of magnitude)",
        },
        Row {
            case: 4,
            id: "case4_fxtntsmc",
            label: "FXTNTSMC + FASMDOB, e(0) = [-0.3, 0.3, 0.3] (Figs. 16-17)",
            source: Source::Run("case4_fxtntsmc"),
            paper: PaperFigures {
                convergence_time: Some([5.41, 5.34, 5.26]),
                mean_abs_error: Some([4.48e-4, 4.43e-4, 4.84e-4]),
                ..none
            },
            note: "FXTNTSMC law and gains of [37] not given in the paper (Zuo 2015 form, Table 2 counterparts)",
        },
        Row {
            case: 4,
            id: "case4_fxtdob",
            label: "NFTSMC + FXTDOB (Fig. 18)",
            source: Source::Run("case4_fxtdob"),
            paper: PaperFigures {
                observer_convergence_time: Some([1.45, 1.3, 0.6]),
                mean_abs_estimation_error: Some([9.2e-3, 5.7e-3, 2.4e-2]),
                ..none
            },
            note: "FXTDOB form and gains not given in the paper (uniform super-twisting, L = 5, mu = 1)",
        },
    ]
}

/// The acceptance checks: `(row id, metric)`.
pub const ACCEPTANCE: &[(&str, &str)] = &[
    ("case1", "mean_abs_error"),
    ("case1", "mean_abs_estimation_error"),
    ("case3", "mean_abs_error"),
];

/// Tolerance of the acceptance checks (relative).
pub const ACCEPTANCE_TOLERANCE: f64 = 0.25;

/// The scenario of run `id` with `patch` applied (its `model`, if set, replaces the file's).
pub fn scenario(id: &str, patch: &ScenarioPatch) -> Result<Scenario, RunError> {
    let (_, text) = RUNS
        .iter()
        .find(|(r, _)| *r == id)
        .ok_or_else(|| RunError::Output {
            path: id.to_string(),
            message: "no such run".into(),
        })?;
    let file = format!("verify/scenarios/{id}.toml");
    let mut sc = Scenario::from_toml_patched(text, &file, patch)?;
    if sc.name.is_none() {
        sc.name = Some(id.to_string());
    }
    Ok(sc)
}

fn arr(v: &[f64]) -> Value {
    json!(v)
}

fn ours(key: &str, m: &Metrics) -> Option<Vec<f64>> {
    match key {
        "convergence_time" => Some(m.convergence_time.clone()),
        "mean_abs_error" => m.mean_abs_error.clone(),
        "max_abs_torque" => Some(m.max_abs_torque.clone()),
        "peak_torque" => Some(m.peak_torque.clone()),
        "mean_abs_torque" => m.mean_abs_torque.clone(),
        "observer_convergence_time" => m.observer_convergence_time.clone(),
        "mean_abs_estimation_error" => m.mean_abs_estimation_error.clone(),
        _ => None,
    }
}

/// Our figures for a row, by metric key.
fn row_figures(
    row: &Row,
    runs: &BTreeMap<&str, ScenarioRun>,
) -> BTreeMap<&'static str, Option<Vec<f64>>> {
    let mut out = BTreeMap::new();
    match row.source {
        Source::Run(id) => {
            let m = &runs[id].metrics;
            for (k, _) in METRICS {
                out.insert(*k, ours(k, m));
            }
        }
        Source::MaxTorqueOver(ids) => {
            let n = runs[ids[0]].metrics.max_abs_torque.len();
            let mut max = vec![0.0f64; n];
            let mut peak = vec![0.0f64; n];
            for id in ids {
                let m = &runs[id].metrics;
                for i in 0..n {
                    if m.max_abs_torque[i] > max[i] {
                        max[i] = m.max_abs_torque[i];
                        peak[i] = m.peak_torque[i];
                    }
                }
            }
            for (k, _) in METRICS {
                out.insert(
                    *k,
                    match *k {
                        "max_abs_torque" => Some(max.clone()),
                        "peak_torque" => Some(peak.clone()),
                        _ => None,
                    },
                );
            }
        }
    }
    out
}

/// `e*` of Table 2's surface: the positive root of `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`
/// in `(0, ω_e)` where the origin is repelling (`None` where it is attracting), by
/// [`NftsmSurface::sliding_equilibrium`].
pub fn table2_e_star() -> ([f64; 3], [Option<f64>; 3]) {
    let g = PaperGains::paper_table2();
    let surf = match NftsmSurface::new(g.surface) {
        Ok(s) => s,
        Err(_) => return ([f64::NAN; 3], [None; 3]),
    };
    let slope = surf.origin_slope();
    let roots = core::array::from_fn(|i| surf.sliding_equilibrium(i));
    (slope, roots)
}

/// The model `verify reproduce` runs when the request names none: the paper's robot with
/// joint 1 at Table 1's `L₀ = 1.0 m` from the base centre of mass, the reading whose steady
/// mean torques match the paper's (10.08 / 8.079 / 8.004 against 10.104 / 8.081 / 8.007 N·m;
/// `paper_robot`, with `d₀ = 0.5 m`, gives 8.82 for the base). The shipped scenarios, and
/// every other command, keep `paper_robot` (docs/paper-reproduction.md, "The paper robot's
/// geometry").
pub const REPRODUCE_MODEL: &str = "paper_robot_l0";

/// What `verify reproduce` is asked to run; the command line fills it (`ReproduceArgs`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReproduceRequest {
    /// Only this case (1–4); `None`: all.
    pub case: Option<u8>,
    /// The model of every run (`--model`), replacing the scenarios' `paper_robot`;
    /// `None`: [`REPRODUCE_MODEL`], unless the patch sets `model` itself.
    pub model: Option<String>,
    /// Changes to every run's scenario (`--set`); a `model` there is replaced by
    /// [`Self::model`] when both are given.
    pub patch: ScenarioPatch,
    /// Keep each run's time series (for CSV and figures).
    pub record: bool,
    /// Run the simulations one after another (default: in parallel).
    pub sequential: bool,
}

impl ReproduceRequest {
    /// The patch of every run: [`Self::patch`] with [`Self::model`], checked to be a
    /// generated model (an unknown name is one error listing the models there are).
    fn run_patch(&self) -> Result<ScenarioPatch, RunError> {
        let mut patch = self.patch.clone();
        let patched = patch.model.is_some()
            || patch
                .sets
                .iter()
                .any(|s| s.split('=').next().map(str::trim) == Some("model"))
            || patch.values.iter().any(|(k, _)| k == "model");
        let model = match &self.model {
            Some(m) => Some(m.as_str()),
            None if patched => None,
            None => Some(REPRODUCE_MODEL),
        };
        if let Some(m) = model {
            ModelHandle::resolve(m).map_err(RequestError::from)?;
            patch.model = Some(m.to_string());
        }
        Ok(patch)
    }
}

/// Everything `verify reproduce` computes.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The rows compared.
    pub rows: Vec<Row>,
    /// The runs, by id.
    pub runs: BTreeMap<&'static str, ScenarioRun>,
    /// The scenarios that ran, by id.
    pub scenarios: BTreeMap<&'static str, Scenario>,
}

/// Runs the scenarios the selected rows need.
pub fn reproduce(req: &ReproduceRequest) -> Result<Reproduction, RunError> {
    let case = req.case;
    let patch = req.run_patch()?;
    let rows: Vec<Row> = rows()
        .into_iter()
        .filter(|r| case.is_none() || case == Some(r.case))
        .collect();
    let mut ids: Vec<&'static str> = Vec::new();
    for r in &rows {
        let need: Vec<&'static str> = match r.source {
            Source::Run(id) => vec![id],
            Source::MaxTorqueOver(v) => v.to_vec(),
        };
        for id in need {
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
    }
    let scenarios: Vec<(&'static str, Scenario)> = ids
        .iter()
        .map(|id| scenario(id, &patch).map(|s| (*id, s)))
        .collect::<Result<_, _>>()?;
    let one = |(id, sc): &(&'static str, Scenario)| {
        scenario::run(sc, &format!("verify/scenarios/{id}.toml"), req.record).map(|r| (*id, r))
    };
    let results: Vec<Result<(&'static str, ScenarioRun), RunError>> = if !req.sequential {
        scenarios.par_iter().map(one).collect()
    } else {
        scenarios.iter().map(one).collect()
    };
    let mut runs = BTreeMap::new();
    for r in results {
        let (id, run) = r?;
        runs.insert(id, run);
    }
    Ok(Reproduction {
        rows,
        runs,
        scenarios: scenarios.into_iter().collect(),
    })
}

fn ratio(ours: &Option<Vec<f64>>, paper: Option<[f64; 3]>) -> Option<Vec<f64>> {
    match (ours, paper) {
        (Some(o), Some(p)) if o.len() == 3 => Some((0..3).map(|i| o[i] / p[i]).collect()),
        _ => None,
    }
}

impl Reproduction {
    /// The model the runs were on (the first run's; every run has the same).
    pub fn model(&self) -> &str {
        self.scenarios
            .values()
            .next()
            .map_or(fxt_sim::model::DEFAULT_MODEL, |s| s.model.as_str())
    }

    /// The torque limit run `id`'s scenario states (`requirement.torque_limit`), for its
    /// figures.
    pub fn torque_limit(&self, id: &str) -> Result<Option<Vec<f64>>, RunError> {
        match self.scenarios.get(id) {
            Some(sc) => Ok(scenario_torque_limit(
                sc,
                &format!("verify/scenarios/{id}.toml"),
            )?),
            None => Ok(None),
        }
    }

    /// The acceptance checks that apply to the selected rows: `(row, metric, ratios, pass)`.
    pub fn acceptance(&self) -> Vec<(&'static str, &'static str, Vec<f64>, bool)> {
        let mut out = Vec::new();
        for (rid, key) in ACCEPTANCE {
            let Some(row) = self.rows.iter().find(|r| r.id == *rid) else {
                continue;
            };
            let figs = row_figures(row, &self.runs);
            let r = ratio(&figs[key], row.paper.get(key)).unwrap_or_default();
            let pass = r.len() == 3 && r.iter().all(|x| (x - 1.0).abs() <= ACCEPTANCE_TOLERANCE);
            out.push((*rid, *key, r, pass));
        }
        out
    }

    /// The JSON document of `verify reproduce --json`.
    pub fn to_json(&self) -> Value {
        let mut cases: BTreeMap<u8, Vec<Value>> = BTreeMap::new();
        for row in &self.rows {
            cases.entry(row.case).or_default().push(self.row_json(row));
        }
        let acceptance: Vec<Value> = self
            .acceptance()
            .into_iter()
            .map(|(row, metric, r, pass)| json!({"row": row, "metric": metric, "ratio": r, "pass": pass}))
            .collect();
        let all_pass = acceptance.iter().all(|a| a["pass"] == json!(true));
        let (slope, e_star) = table2_e_star();
        json!({
            "settings": self.settings_json(),
            "cases": cases.into_iter().map(|(c, rows)| json!({"case": c, "rows": rows})).collect::<Vec<_>>(),
            "acceptance": {
                "criterion": "Case 1 and Case 3 mean tracking errors and Case 1 mean estimation errors within +-25 % of the paper (Table 2 gains)",
                "checks": acceptance,
                "pass": all_pass,
            },
            "finding_b1": {
                "big_b1": 0.3,
                "bound": 2.0 * (1.3 - 1.0) / std::f64::consts::PI,
                "origin_slope": slope,
                "e_star": e_star,
            },
            "runs": self.runs_json(),
        })
    }

    /// One row of the JSON document: ours, the paper's and their ratio per metric.
    fn row_json(&self, row: &Row) -> Value {
        let figs = row_figures(row, &self.runs);
        let mut o = serde_json::Map::new();
        let mut p = serde_json::Map::new();
        let mut q = serde_json::Map::new();
        for (k, _) in METRICS {
            o.insert(
                k.to_string(),
                figs[k].as_deref().map(arr).unwrap_or(Value::Null),
            );
            p.insert(
                k.to_string(),
                row.paper.get(k).map(|v| arr(&v)).unwrap_or(Value::Null),
            );
            q.insert(
                k.to_string(),
                ratio(&figs[k], row.paper.get(k))
                    .map(|v| arr(&v))
                    .unwrap_or(Value::Null),
            );
        }
        let (controller, runs) = match row.source {
            Source::Run(id) => (json!(self.runs[id].controller), json!([id])),
            Source::MaxTorqueOver(ids) => (json!(self.runs[ids[0]].controller), json!(ids)),
        };
        json!({
            "id": row.id,
            "label": row.label,
            "controller": controller,
            "runs": runs,
            "note": row.note,
            "ours": o,
            "paper": p,
            "ratio": q,
        })
    }

    /// The runs of the JSON document: controller, convergence and counters per run.
    fn runs_json(&self) -> BTreeMap<&str, Value> {
        self.runs
            .iter()
            .map(|(id, r)| {
                (
                    *id,
                    json!({
                        "controller": r.controller,
                        "converged": r.metrics.converged,
                        "stats": r.stats,
                        "specialized_models": r.specialized,
                    }),
                )
            })
            .collect()
    }

    /// The settings of the JSON document: integrator, model and metric definitions.
    fn settings_json(&self) -> Value {
        let any = self.runs.values().next();
        json!({
                "integrator": "rk4 (unless overridden)",
                "model": self.model(),
                "coordinates": any.map(|r| r.coordinates.clone()).unwrap_or_default(),
                "metric_definitions": {
                    "convergence_time": "last time |e_i| > 1e-3 (s)",
                    "mean_abs_error": "time average of |e_i| over 10-30 s (rad)",
                    "max_abs_torque": "max |tau_i| over the run (N m)",
                    "peak_torque": "signed tau_i at that maximum (N m)",
                    "mean_abs_torque": "time average of |tau_i| over 5-30 s (N m)",
                    "observer_convergence_time": format!(
                        "last time |T_i - T_hat_i| > {} (s)",
                        fxt_sim::sim::metrics::DEFAULT_ESTIMATION_THRESHOLD
                    ),
                    "mean_abs_estimation_error": "time average of |T_i - T_hat_i| over 10-30 s; T = qdd - H0^-1(tau - C0 qd) exactly (7)",
                },
        })
    }

    /// The side-by-side text table.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let titles = [
            "",
            "Case 1 (Section 5.1): proposed controller and observers",
            "Case 2 (Section 5.2): different initial states",
            "Case 3 (Section 5.3): without FASMDOB",
            "Case 4 (Section 5.4): FTC (46), FXTNTSMC, FXTDOB",
        ];
        let mut last_case = 0;
        for row in &self.rows {
            if row.case != last_case {
                s.push_str(&format!("\n{}\n", titles[row.case as usize]));
                last_case = row.case;
            }
            self.write_row_text(&mut s, row);
        }
        self.write_acceptance_text(&mut s);
        if self.rows.iter().any(|r| r.case == 1) {
            write_finding_b1_text(&mut s);
        }
        let wall: f64 = self
            .runs
            .values()
            .map(|r| r.stats.wall_time.as_secs_f64())
            .sum();
        s.push_str(&format!(
            "\n{} runs on model {}, {:.2} s of simulation wall time in total (metric definitions: `verify reproduce --json`).\n",
            self.runs.len(),
            self.model(),
            wall
        ));
        s
    }

    /// One row of the text table: its label, note, and ours/paper/ratio per metric.
    fn write_row_text(&self, s: &mut String, row: &Row) {
        let f = |v: f64| format!("{v:>10.3e}");
        let figs = row_figures(row, &self.runs);
        let ctrl = match row.source {
            Source::Run(id) => self.runs[id].controller.clone(),
            Source::MaxTorqueOver(_) => "FASMDOB-NFTSMC".into(),
        };
        s.push_str(&format!("  [{}] {} ({ctrl})\n", row.id, row.label));
        if !row.note.is_empty() {
            s.push_str(&format!("      note: {}\n", row.note));
        }
        s.push_str(&format!(
            "      {:<38} {:^32}   {:^32}   {}\n",
            "metric (coordinates 1, 2, 3)", "ours", "paper", "ours/paper"
        ));
        for (k, unit) in METRICS {
            let o = &figs[k];
            let p = row.paper.get(k);
            if o.is_none() && p.is_none() {
                continue;
            }
            if *k == "peak_torque" && p.is_none() {
                continue;
            }
            let cells = |v: Option<Vec<f64>>| match v {
                Some(v) => v.iter().map(|x| f(*x)).collect::<Vec<_>>().join(" "),
                None => format!("{:^32}", "—"),
            };
            let r = ratio(o, p)
                .map(|r| {
                    r.iter()
                        .map(|x| format!("{x:5.2}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .unwrap_or_default();
            s.push_str(&format!(
                "      {:<38} {}   {}   {}\n",
                format!("{k} ({unit})"),
                cells(o.clone()),
                cells(p.map(|v| v.to_vec())),
                r
            ));
        }
    }

    /// The acceptance checks, if any row has one.
    fn write_acceptance_text(&self, s: &mut String) {
        let acc = self.acceptance();
        if !acc.is_empty() {
            s.push_str("\nAcceptance (Table 2 gains, within +-25 % of the paper):\n");
            for (row, metric, r, pass) in &acc {
                let rr: Vec<String> = r.iter().map(|x| format!("{x:.3}")).collect();
                s.push_str(&format!(
                    "  {:<6} {row}.{metric}: ours/paper = [{}]\n",
                    if *pass { "PASS" } else { "FAIL" },
                    rr.join(", ")
                ));
            }
        }
    }
}

/// The B₁ finding: Table 2's `B₁` exceeds the paper's bound, and the sliding motion's
/// equilibria `±e*`.
fn write_finding_b1_text(s: &mut String) {
    let (slope, e_star) = table2_e_star();
    s.push_str(&format!(
        "\nFinding (B1): Table 2's B1 = 0.3 exceeds the paper's bound 2(g2-1)/pi = {:.4}; the \
         sliding motion's slope at e = 0 is K1 + K3 H1 = [{:.3}, {:.3}, {:.3}] < 0 (repelling),\n\
         its stable equilibria are +-e* = [{}] rad. With B1 = 0.1 (row b1_in_bound) e -> 0.\n",
        2.0 * 0.3 / std::f64::consts::PI,
        slope[0],
        slope[1],
        slope[2],
        e_star
            .iter()
            .map(|e| e
                .map(|v| format!("{v:.4e}"))
                .unwrap_or_else(|| "none".into()))
            .collect::<Vec<_>>()
            .join(", ")
    ));
}
