//! `verify check`: every condition the paper states on the gains, the fixed-time bounds
//! (as printed / corrected / tightest / exact), the convergence regions, and whether the
//! gains meet a requirement (settling budget, accuracy) under a stated premise.
//!
//! **Constraints** ([`constraints`]) come from their single homes: the paper's ranges are
//! the `fxt_control` rule tables ([`PaperGains::checks`], including `B₁ < 2(g₂−1)/π`,
//! `L₃ > 2/π` and the non-zero denominator of `H₁`, `H₂`); the derived `K₁ + K₃H₁ > 0` is
//! [`NftsmGains::derived_checks`](fxt_control::NftsmGains::derived_checks); the proof
//! constants are [`ProofConstants::checks`]. Each is reported with its value and verdict.
//!
//! **Requirement.** The accuracy chain ([`crate::bounds::chain`]) gives the settling bound
//! to the accuracy `ε` and the regions under the premise (the disturbance bounds of
//! Assumptions 1–2 on the window `t ≥ T_v + T_m`): given on the command line, stored in
//! the gain file's `[premise]`, or estimated ([`crate::premise`]). `ok` is false when a
//! constraint fails, when a region misses the accuracy target, or when the settling bound
//! exceeds the budget.
//!
//! **Consequence of a violated `B₁` bound** ([`SlidingEquilibrium`]): with `H₁ < 0` the
//! origin of the sliding motion `ė = −F(e)`, `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`, is
//! repelling when `K₁ + K₃H₁ < 0`, and the error settles at the root `e*` of `F` in
//! `(0, ω_e)`. `e*` is computed (bisection), and the sliding motion is simulated from
//! `e(0) = 0.3` (RK4, 40 s) to show it ends at `e*`, not 0.
//!
//! **JSON** ([`CheckReport`]): `ok`, `failures`, `constraints` (`{name, ok, value, detail,
//! …}`), `bounds` (per phase `as_printed`, `corrected`, `tightest`, `exact` per
//! coordinate in seconds), `settling`, `chain`, `regions`, `premise`, `requirement`,
//! `sliding_equilibria`, `misprints`.

// Negated comparisons (`!(x > 0.0)`) are deliberate throughout: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::bounds::{self, Bounds, Chain, DisturbanceBounds, ProofConstants, Regions, Settling};
use crate::gains_file::{self, GainFile, GainFileError};
use crate::premise::{self, PremiseEstimate};
use crate::scenario::{Experiment, Requirement, Scenario, ScenarioError};
use fxt_control::paper::PaperGains;
use fxt_control::{GainCheck, GeneratedModel, NftsmSurface, Severity};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One checked condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Constraint {
    /// `section.key[i]: requirement`.
    pub name: String,
    /// Verdict.
    pub ok: bool,
    /// The value checked.
    pub value: f64,
    /// Requirement, with the consequence when it fails.
    pub detail: String,
    /// `observer`, `surface`, `reaching` or `constants`.
    pub group: &'static str,
    /// Gain-file key (or derived quantity / constant name).
    pub field: String,
    /// Coordinate (0 for scalars).
    pub index: usize,
    /// `paper range` (advisory: proofs void), `undefined` (law undefined), `derived`,
    /// `proof constant`.
    pub kind: &'static str,
}

/// Which coordinates have a spurious sliding equilibrium, and where.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlidingEquilibrium {
    /// Coordinate.
    pub index: usize,
    /// `B₁`.
    pub b1: f64,
    /// `2(g₂−1)/π`.
    pub b1_limit: f64,
    /// `H₁` (after (14)).
    pub h1: f64,
    /// `H₂`.
    pub h2: f64,
    /// `K₁ + K₃H₁`: slope of `F` at 0.
    pub origin_slope: f64,
    /// Root of `F` in `(0, ω_e)`, if the origin is repelling.
    pub e_star: Option<f64>,
    /// `e(40 s)` of the sliding motion `ė = −F(e)` from `e(0) = 0.3`.
    pub e_after_40s: f64,
    /// Plain-words consequence.
    pub explanation: String,
    /// Commands reproducing the effect.
    pub reproduce: Vec<String>,
}

/// Where the premise comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PremiseReport {
    /// `given` (command line), `gain file` (its `[premise]`), `estimated`, or a mix.
    pub source: String,
    /// The bounds used.
    pub bounds: DisturbanceBounds,
    /// The a-priori estimate, if one was made.
    pub estimate: Option<PremiseEstimate>,
}

/// Everything `verify check` reports.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    /// Every constraint holds, every region meets its accuracy target, and the settling
    /// bound meets the budget (if one is required).
    pub ok: bool,
    /// Why `ok` is false (empty if it is true).
    pub failures: Vec<String>,
    /// Model name.
    pub model: String,
    /// Model DOF.
    pub dof: usize,
    /// Gain file.
    pub gains_file: String,
    /// Scenario (file, or the model's default).
    pub scenario: String,
    /// `γ₀`, `ρ_v`, `η_s`.
    pub constants: ProofConstants,
    /// Where the constants come from.
    pub constants_source: &'static str,
    /// The requirement.
    pub requirement: Requirement,
    /// Every check.
    pub constraints: Vec<Constraint>,
    /// Fixed-time bounds per phase and coordinate.
    pub bounds: Bounds,
    /// `T_v + T_m + max(T_e1, T_e2)` (the paper's composition).
    pub settling: Settling,
    /// The settling bound to the accuracy target, and the regions it rests on.
    pub chain: Chain,
    /// Convergence regions.
    pub regions: Regions,
    /// The premise (disturbance bounds) the regions use.
    pub premise: PremiseReport,
    /// Settling bound within the budget, per coordinate (`None` without a budget).
    pub budget_met: Option<Vec<bool>>,
    /// Coordinates whose sliding origin is repelling.
    pub sliding_equilibria: Vec<SlidingEquilibrium>,
    /// The misprints the corrected bounds fix.
    pub misprints: &'static [bounds::Misprint],
}

/// Options of `verify check` beyond the scenario and the gain file.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct CheckOptions {
    /// Proof constants instead of the gain file's (or the default 0.5).
    pub constants: Option<ProofConstants>,
    /// `|T|` bounds instead of the gain file's or the estimate (one value or one per
    /// coordinate).
    pub t_bound: Option<Vec<f64>>,
    /// `|Ṫ|` bounds (at the premise time scale), likewise.
    pub t_rate_bound: Option<Vec<f64>>,
    /// Jump bounds of `T` at the premise time scale, likewise (default: the gain file's or
    /// the estimate's).
    pub t_jump_bound: Option<Vec<f64>>,
}

fn section_of(gains: &str) -> &'static str {
    match gains {
        "FasmdobGains" => "observer",
        "NftsmGains" => "surface",
        "ArctanReachingGains" => "reaching",
        _ => "other",
    }
}

/// The sliding motion's `F` and the root/simulation for coordinate `i`.
fn sliding_equilibrium<const N: usize>(g: &PaperGains<N>, i: usize) -> Option<SlidingEquilibrium> {
    let s = &g.surface;
    let srf = NftsmSurface::new(*s).ok()?;
    let x = srf.xi(i);
    let slope = s.origin_slope()[i];
    let limit = bounds::b1_limit(s.g2[i]);
    let in_range = s.big_b1[i] >= 0.0 && s.big_b1[i] < limit;
    if in_range && slope > 0.0 {
        return None;
    }
    let f = |e: f64| srf.position_part(i, e);
    let e_star = srf.sliding_equilibrium(i);
    let (mut e, dt) = (0.3, 1e-3);
    for _ in 0..40_000 {
        let k1 = -f(e);
        let k2 = -f(e + 0.5 * dt * k1);
        let k3 = -f(e + 0.5 * dt * k2);
        let k4 = -f(e + dt * k3);
        e += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    let explanation = match e_star {
        Some(es) => format!(
            "B1 = {} {} 2(g2-1)/pi = {:.5} gives H1 = {:.4} (H2 = {:.4}); on s = 0 inside |e| < omega_e the error obeys \
             e' = -F(e) with F'(0) = K1 + K3*H1 = {:.4} < 0, so e = 0 is repelling and the error settles at \
             +-e* = {:.4e} rad (root of F), not at 0; the sliding motion from e(0) = 0.3 is at {:.4e} after 40 s. \
             The fixed-time bounds T_e1, T_e2 only bring e to |e| < omega_e; inside, convergence to 0 needs K1 + K3*H1 > 0.",
            s.big_b1[i],
            if in_range { "<" } else { ">=" },
            limit,
            x.h1,
            x.h2,
            slope,
            es,
            e
        ),
        None => format!(
            "B1 = {} outside [0, 2(g2-1)/pi = {:.5}): H1 = {:.4}, H2 = {:.4}; K1 + K3*H1 = {:.4}{}",
            s.big_b1[i],
            limit,
            x.h1,
            x.h2,
            slope,
            if slope > 0.0 {
                " > 0, so e = 0 is still attracting (K1 compensates), but the paper's proof does not cover it"
            } else {
                " <= 0: e = 0 is not asymptotically stable on s = 0"
            }
        ),
    };
    Some(SlidingEquilibrium {
        index: i,
        b1: s.big_b1[i],
        b1_limit: limit,
        h1: x.h1,
        h2: x.h2,
        origin_slope: slope,
        e_star,
        e_after_40s: e,
        explanation,
        reproduce: vec![
            "verify simulate verify/scenarios/case1.toml (paper robot, Table 2: mean |e| in the error window ~5.6e-5 rad, the size of e*)"
                .into(),
            "verify simulate verify/scenarios/case1_b1_in_bound.toml (same with B1 = 0.1: mean |e| ~1e-7 rad)".into(),
            "cargo test -p fxt-control --test closed_loop_sim paper_setup_table2_fasmdob_nftsmc -- --nocapture \
             (closed loop on a toy 3-DOF plant: Table 2 keeps the mean late error >= 0.5 e*, B1 = 0.1 makes it 10x smaller)"
                .into(),
            "cargo test -p fxt-control --lib table2_sliding_motion_has_spurious_equilibrium (ideal sliding motion)".into(),
        ],
    })
}

/// Every condition on the gains and proof constants, with value and verdict.
pub fn constraints<const N: usize>(g: &PaperGains<N>, k: &ProofConstants) -> Vec<Constraint> {
    let mut out = Vec::new();
    let mut add = |c: GainCheck, kind: &'static str| {
        let group = section_of(c.gains);
        let field = gains_file::key_of(group, c.field)
            .map(str::to_string)
            .unwrap_or_else(|| match c.field {
                "k1+k3*h1" => "K1+K3*H1".to_string(),
                f => f.to_string(),
            });
        let kind = match (kind, c.severity) {
            ("derived", _) => "derived",
            (_, Severity::Fatal) => "undefined",
            _ => kind,
        };
        let mut detail = format!(
            "{} {}: {}",
            c.requirement,
            if c.ok { "holds" } else { "VIOLATED" },
            match kind {
                "undefined" => "the control law is undefined otherwise",
                "derived" => "follows from the paper's ranges",
                _ => "range stated by the paper (its proofs need it)",
            }
        );
        if group == "surface" && c.field == "big_b1" && c.requirement.starts_with("0 <=") {
            let _ = write!(
                detail,
                "; 2(g2-1)/pi = {:.6}",
                bounds::b1_limit(g.surface.g2[c.index])
            );
            if !c.ok {
                if let Some(eq) = sliding_equilibrium(g, c.index) {
                    let _ = write!(detail, "; consequence: {}", eq.explanation);
                }
            }
        }
        if group == "reaching" && c.field == "l3" && c.severity == Severity::Advisory {
            let _ = write!(detail, "; 2/pi = {:.6}", std::f64::consts::FRAC_2_PI);
        }
        out.push(Constraint {
            name: format!("{group}.{field}[{}]: {}", c.index, c.requirement),
            ok: c.ok,
            value: c.value,
            detail,
            group,
            field,
            index: c.index,
            kind,
        });
    };
    for c in g.checks() {
        add(c, "paper range");
    }
    for c in g.surface.derived_checks() {
        add(c, "derived");
    }
    for c in k.checks() {
        out.push(Constraint {
            name: format!("constants.{}: {}", c.name, c.requirement),
            ok: c.ok,
            value: c.value,
            detail: format!(
                "{} {}",
                c.requirement,
                if c.ok { "holds" } else { "VIOLATED" }
            ),
            group: "constants",
            field: c.name.into(),
            index: 0,
            kind: "proof constant",
        });
    }
    out
}

/// The proof constants, their source, and the premise of gain file `f` under options
/// `o` for experiment `x` on model `G`.
fn premise_of<G: GeneratedModel<N>, const N: usize>(
    x: &Experiment<N>,
    f: &GainFile<N>,
    k: &ProofConstants,
    o: &CheckOptions,
) -> Result<PremiseReport, CheckError> {
    let flags = |name: &str, v: &Option<Vec<f64>>| -> Result<Option<Vec<f64>>, CheckError> {
        v.as_ref().map(|v| per_coordinate(name, v, N)).transpose()
    };
    let (t_flag, r_flag) = (
        flags("--t-bound", &o.t_bound)?,
        flags("--t-rate-bound", &o.t_rate_bound)?,
    );
    let j_flag = flags("--t-jump-bound", &o.t_jump_bound)?;
    let from_file = f.premise.clone();
    let need_estimate = (t_flag.is_none() || r_flag.is_none()) && from_file.is_none();
    let estimate = need_estimate.then(|| {
        let b = bounds::bounds(&f.gains, k);
        let window = (0..N)
            .map(|i| b.observer.tightest[i] + b.reaching.tightest[i])
            .fold(0.0, f64::max);
        let settle = (0..N)
            .map(|i| window + b.settling_of(bounds::Variant::Tightest)[i])
            .fold(0.0, f64::max);
        let t_end = x.scenario.duration.min(2.0 * settle + 1.0).max(window);
        premise::estimate(&G::specialized(), x, &f.gains, window, t_end)
    });
    let base = from_file
        .clone()
        .or_else(|| estimate.as_ref().map(|e| e.bounds.clone()))
        .unwrap_or(DisturbanceBounds {
            t_max: vec![0.0; N],
            t_rate_max: vec![0.0; N],
            t_jump: vec![0.0; N],
        });
    let base_source = if from_file.is_some() {
        "gain file"
    } else {
        "estimated"
    };
    let source = match (&t_flag, &r_flag) {
        (Some(_), Some(_)) => "given".to_string(),
        (None, None) => base_source.to_string(),
        _ => format!("given and {base_source}"),
    };
    Ok(PremiseReport {
        source,
        bounds: DisturbanceBounds {
            t_max: t_flag.unwrap_or(base.t_max),
            t_rate_max: r_flag.unwrap_or(base.t_rate_max),
            t_jump: j_flag.unwrap_or(base.t_jump),
        },
        estimate,
    })
}

/// Runs every check for gain file `f` (read from `gains_file`) on experiment `x` of
/// model `G`.
pub fn check_experiment<G: GeneratedModel<N>, const N: usize>(
    x: &Experiment<N>,
    gains_file: &str,
    f: &GainFile<N>,
    o: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    let (constants, constants_source) = match (o.constants, f.constants) {
        (Some(k), _) => (k, "given"),
        (None, Some(k)) => (k, "gain file"),
        (None, None) => (ProofConstants::default(), "default"),
    };
    let g = &f.gains;
    let constraints = constraints(g, &constants);
    let premise = premise_of::<G, N>(x, f, &constants, o)?;
    let req = &x.requirement;
    let (chain, bounds, regions) =
        bounds::accuracy_chain(g, &constants, &premise.bounds, &req.accuracy);
    let budget_met = req.budget.map(|b| {
        chain
            .coordinates
            .iter()
            .map(|c| c.settling_bound <= b)
            .collect::<Vec<_>>()
    });
    let mut failures: Vec<String> = constraints
        .iter()
        .filter(|c| !c.ok)
        .map(|c| format!("constraint {} (value {})", c.name, c.value))
        .collect();
    for (i, c) in chain.coordinates.iter().enumerate() {
        if !c.meets_accuracy {
            failures.push(format!(
                "coordinate {i} ({}): region |e| <= {:.3e} misses the accuracy target {:.3e}",
                x.coordinates[i], c.sliding_region, c.accuracy
            ));
        }
        if let (Some(b), Some(met)) = (req.budget, &budget_met) {
            if !met[i] {
                failures.push(format!(
                    "coordinate {i} ({}): settling bound {:.4} s exceeds the budget {b} s",
                    x.coordinates[i], c.settling_bound
                ));
            }
        }
    }
    Ok(CheckReport {
        ok: failures.is_empty(),
        failures,
        model: G::NAME.into(),
        dof: N,
        gains_file: gains_file.into(),
        scenario: x.file.clone(),
        constants,
        constants_source,
        requirement: req.clone(),
        constraints,
        settling: bounds.settling(),
        bounds,
        chain,
        regions,
        premise,
        budget_met,
        sliding_equilibria: (0..N).filter_map(|i| sliding_equilibrium(g, i)).collect(),
        misprints: bounds::MISPRINTS,
    })
}

/// Why `verify check` could not run.
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// No generated model of that name.
    #[error("unknown model \"{0}\"; generated models: {1}")]
    UnknownModel(String, String),
    /// The gain file is bad (the run stops). Boxed: the error is large.
    #[error(transparent)]
    GainFile(Box<GainFileError>),
    /// The scenario is bad.
    #[error(transparent)]
    Scenario(Box<ScenarioError>),
    /// A command-line value is out of range.
    #[error("{0}")]
    Option(String),
}

impl From<GainFileError> for CheckError {
    fn from(e: GainFileError) -> Self {
        Self::GainFile(Box::new(e))
    }
}

impl From<ScenarioError> for CheckError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(Box::new(e))
    }
}

/// Names of the generated models, comma-separated.
pub fn model_names() -> String {
    fxt_generated::MODELS
        .iter()
        .map(|m| m.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The model a command runs on when neither a flag nor a scenario file names one.
pub const DEFAULT_MODEL: &str = "paper_robot";

/// The scenario a command runs on: `file` (with `--set` overrides `sets`) or the default
/// scenario of `model` (else of [`DEFAULT_MODEL`]). Returns it with its label. A `model`
/// that contradicts the file's own `model` is an error, never a silent replacement.
pub fn scenario_for(
    model: Option<&str>,
    file: Option<&Path>,
    sets: &[String],
) -> Result<(Scenario, String), CheckError> {
    let model_set = |m: &str| format!("model={}", toml::Value::String(m.to_string()));
    match file {
        Some(p) => {
            let label = p.display().to_string();
            let mut all = Vec::new();
            if let Some(m) = model {
                // An unreadable file is reported by the load below.
                if let Ok(text) = std::fs::read_to_string(p) {
                    model_agrees(&text, &label, m)?;
                }
                all.push(model_set(m));
            }
            all.extend(sets.iter().cloned());
            Ok((Scenario::load_with(p, &all)?, label))
        }
        None => {
            let model = model.unwrap_or(DEFAULT_MODEL);
            let label = format!("(default scenario of {model})");
            let mut all = vec![model_set(model)];
            all.extend(sets.iter().cloned());
            let mut sc = Scenario::from_toml_with("", &label, &all)?;
            sc.name.get_or_insert_with(|| format!("{model}_default"));
            Ok((sc, label))
        }
    }
}

/// `Err` when scenario text `text` (from `label`) has a `model` other than `model`. Text
/// that does not parse passes: loading it reports why.
pub fn model_agrees(text: &str, label: &str, model: &str) -> Result<(), CheckError> {
    let table = text.parse::<toml::Table>().ok();
    match table
        .as_ref()
        .and_then(|t| t.get("model"))
        .and_then(|v| v.as_str())
    {
        Some(named) if named != model => Err(CheckError::Option(format!(
            "--model {model} contradicts {label}, which has model = \"{named}\"; give one of them"
        ))),
        _ => Ok(()),
    }
}

/// The gain file's `[requirement]` fills what the scenario leaves unset.
pub fn merge_requirement<const N: usize>(sc: &mut Scenario, f: &GainFile<N>) {
    use crate::scenario::{PerCoord, TorqueLimitSpec};
    let Some(r) = &f.requirement else { return };
    let req = &mut sc.requirement;
    if req.budget.is_none() {
        req.budget = r.budget;
    }
    if req.accuracy.is_none() {
        req.accuracy = r.accuracy.clone().map(PerCoord::Each);
    }
    if req.torque_limit.is_none() {
        req.torque_limit = r
            .torque_limit
            .clone()
            .map(|t| TorqueLimitSpec::Values(PerCoord::Each(t)));
    }
}

/// Loads gain file `path` for model `G` and checks it on scenario `sc` (`label`).
pub fn check_model<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    label: &str,
    path: &Path,
    o: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    let f = gains_file::load_file::<N>(path, G::NAME)?;
    let mut sc = sc.clone();
    merge_requirement(&mut sc, &f);
    let x = Experiment::<N>::new::<G>(&sc, label)?;
    check_experiment::<G, N>(&x, &path.display().to_string(), &f, o)
}

/// [`check_model`] for the generated model `sc.model`.
pub fn check_file(
    sc: &Scenario,
    label: &str,
    path: &Path,
    o: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    fxt_generated::with_model!(sc.model.as_str(), m => check_model::<m::Generated, { m::DOF }>(sc, label, path, o))
        .ok_or_else(|| CheckError::UnknownModel(sc.model.clone(), model_names()))?
}

/// The values of flag `name` for `n` coordinates: one value is repeated, `n` are kept,
/// any other count is an error naming the flag; values must be finite and `>= 0`.
pub fn per_coordinate(name: &str, v: &[f64], n: usize) -> Result<Vec<f64>, CheckError> {
    if let Some((i, x)) = v
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
    {
        return Err(CheckError::Option(format!(
            "{name}: value {} is {x}; it must be finite and >= 0",
            i + 1
        )));
    }
    match v.len() {
        1 => Ok(vec![v[0]; n]),
        l if l == n => Ok(v.to_vec()),
        l => Err(CheckError::Option(format!(
            "{name} has {l} values; the model has {n} coordinates"
        ))),
    }
}

/// `x` with at most 6 decimals, trailing zeros trimmed.
fn short(x: f64) -> String {
    let s = format!("{x:.6}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn fmt_row(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:>12.5}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Human-readable report.
pub fn render_text(r: &CheckReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "verify check: model {} ({} DOF), gains {}, scenario {}\nconstants ({}): gamma0 = {}, rho_v = {}, eta_s = {}\n",
        r.model, r.dof, r.gains_file, r.scenario, r.constants_source, r.constants.gamma0, r.constants.rho_v, r.constants.eta_s
    );
    render_constraints(&mut s, r);
    render_bounds(&mut s, r);
    render_chain(&mut s, r);
    render_equilibria(&mut s, r);
    let _ = writeln!(s, "\nMisprints corrected (docs/bounds.md):");
    for m in r.misprints {
        let _ = writeln!(s, "  {}: {} -> {}", m.location, m.printed, m.corrected);
    }
    if r.ok {
        let _ = writeln!(
            s,
            "\nok: every constraint holds, every region meets its accuracy target{}",
            if r.budget_met.is_some() {
                " and the settling bound meets the budget"
            } else {
                ""
            }
        );
    } else {
        let _ = writeln!(s, "\nNOT ok:");
        for f in &r.failures {
            let _ = writeln!(s, "  - {f}");
        }
    }
    s
}

fn render_constraints(s: &mut String, r: &CheckReport) {
    let failed = r.constraints.iter().filter(|c| !c.ok).count();
    let _ = writeln!(
        s,
        "Constraints ({} checked, {failed} violated; values per coordinate):",
        r.constraints.len()
    );
    // One line per (group, field, requirement), values of all coordinates.
    let mut groups: Vec<(&str, &str, Vec<&Constraint>)> = Vec::new();
    for c in &r.constraints {
        let req = c.name.split_once(": ").map_or("", |x| x.1);
        match groups.last_mut() {
            Some((k, q, v)) if *k == c.field && *q == req && v[0].group == c.group => v.push(c),
            _ => groups.push((&c.field, req, vec![c])),
        }
    }
    for (field, req, cs) in &groups {
        let ok = cs.iter().all(|c| c.ok);
        let vals: Vec<String> = cs.iter().map(|c| short(c.value)).collect();
        let _ = writeln!(
            s,
            "  [{}] {:<22} {:<66} {}",
            if ok { " ok " } else { "FAIL" },
            format!("{}.{}", cs[0].group, field),
            req,
            vals.join(", ")
        );
    }
    for (field, _, cs) in groups.iter().filter(|g| g.2.iter().any(|c| !c.ok)) {
        let bad: Vec<String> = cs
            .iter()
            .filter(|c| !c.ok)
            .map(|c| c.index.to_string())
            .collect();
        let _ = writeln!(
            s,
            "\n  FAIL {}.{} (coordinates {}):\n    {}",
            cs[0].group,
            field,
            bad.join(", "),
            cs.iter().find(|c| !c.ok).map_or("", |c| c.detail.as_str())
        );
    }
}

fn render_bounds(s: &mut String, r: &CheckReport) {
    let _ = writeln!(
        s,
        "\nFixed-time bounds (s), per coordinate: as printed / corrected / tightest / exact T*"
    );
    for (name, p) in [
        ("observer T_v (A17)", &r.bounds.observer),
        (
            "observer T_v on (A11)'s own V3",
            &r.bounds.observer_paper_system,
        ),
        ("reaching T_m (33)", &r.bounds.reaching),
        ("sliding T_e1 (39)", &r.bounds.sliding_e1),
        ("sliding T_e2 (43)", &r.bounds.sliding_e2),
    ] {
        let _ = writeln!(s, "  {name}  [{}]", p.equations);
        for v in bounds::Variant::ALL {
            let _ = writeln!(s, "    {:<10} {}", variant_name(v), fmt_row(p.variant(v)));
        }
    }
    let _ = writeln!(s, "  settling = {}", r.settling.definition);
    for (n, v) in [
        ("corrected", &r.settling.corrected),
        ("tightest", &r.settling.tightest),
        ("exact", &r.settling.exact),
    ] {
        let _ = writeln!(s, "    {n:<10} {}", fmt_row(v));
    }
}

fn variant_name(v: bounds::Variant) -> &'static str {
    match v {
        bounds::Variant::AsPrinted => "as printed",
        bounds::Variant::Corrected => "corrected",
        bounds::Variant::Tightest => "tightest",
        bounds::Variant::Exact => "exact",
    }
}

fn render_chain(s: &mut String, r: &CheckReport) {
    let q = &r.requirement;
    let _ = writeln!(
        s,
        "\nRequirement: budget {}, accuracy {}",
        q.budget.map_or("none".to_string(), |b| format!("{b} s")),
        fmt_row(&q.accuracy)
    );
    let p = &r.premise;
    let _ = writeln!(s, "Premise ({}), on the window t >= T_v + T_m:", p.source);
    let _ = writeln!(s, "  |T|    <= {}", fmt_row(&p.bounds.t_max));
    let _ = writeln!(
        s,
        "  |T'|   <= {}  (rate at the 10 ms time scale)",
        fmt_row(&p.bounds.t_rate_max)
    );
    let _ = writeln!(s, "  jump   <= {}", fmt_row(&p.bounds.t_jump));
    if let Some(e) = &p.estimate {
        let _ = writeln!(
            s,
            "  estimate: {} samples, safety factor {}; {}",
            e.samples, e.safety_factor, e.method
        );
    }
    let c = &r.chain;
    let col = |f: &dyn Fn(&bounds::ChainCoordinate) -> f64| -> Vec<f64> {
        c.coordinates.iter().map(f).collect()
    };
    let _ = writeln!(s, "Settling to the accuracy target: {}", c.definition);
    for (label, v) in [
        ("window start t_w (s)", col(&|x| x.window_start)),
        ("T_v (s)", col(&|x| x.observer_time[0])),
        ("T_m (s)", col(&|x| x.reaching_time[0])),
        ("T_e to accuracy (s)", col(&|x| x.sliding_time[0])),
        ("settling bound (s)", col(&|x| x.settling_bound)),
        ("  with exact T* (s)", col(&|x| x.settling_bound_exact)),
        ("|sigma| <= ", col(&|x| x.observer_region)),
        ("|s| <=", col(&|x| x.reaching_region)),
        ("|e| <=", col(&|x| x.sliding_region)),
    ] {
        let _ = writeln!(s, "  {label:<22} {}", fmt_row(&v));
    }
    let g = &r.regions;
    let _ = writeln!(s, "Convergence regions, other forms:");
    for (label, v) in [
        ("(A18) |sigma| <= (V3)", &g.observer_sigma_paper),
        ("(34) |s| <= (no obs.)", &g.reaching_s_without_observer),
        ("(42) |e| <= (printed)", &g.sliding_e_printed),
    ] {
        let _ = writeln!(s, "  {label:<22} {}", fmt_row(v));
    }
    for n in &g.notes {
        let _ = writeln!(s, "    - {n}");
    }
}

fn render_equilibria(s: &mut String, r: &CheckReport) {
    if r.sliding_equilibria.is_empty() {
        return;
    }
    let _ = writeln!(s, "\nSliding-motion equilibria (B1 consequence):");
    let mut done: Vec<&str> = Vec::new();
    for e in &r.sliding_equilibria {
        if done.contains(&e.explanation.as_str()) {
            continue;
        }
        done.push(&e.explanation);
        let same: Vec<String> = r
            .sliding_equilibria
            .iter()
            .filter(|x| x.explanation == e.explanation)
            .map(|x| x.index.to_string())
            .collect();
        let _ = writeln!(s, "  coordinates {}: {}", same.join(", "), e.explanation);
    }
    if let Some(e) = r.sliding_equilibria.first() {
        for c in &e.reproduce {
            let _ = writeln!(s, "    reproduce: {c}");
        }
    }
}
