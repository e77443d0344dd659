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

use crate::bounds::{
    self, Bounds, Chain, DisturbanceBounds, ProofConstants, Regions, Settling, PREMISE_TIME_SCALE,
};
use crate::premise::{self, PremiseEstimate};
use fxt_control::paper::PaperGains;
use fxt_control::{GainCheck, GeneratedModel, NftsmSurface, Severity};
use fxt_sim::gains_file::{self, GainFile, GainFileError};
use fxt_sim::json::Explicit;
use fxt_sim::model::{ModelHandle, ModelVisitor, UnknownModel};
use fxt_sim::request::{RequestError, ScenarioRequest};
use fxt_sim::scenario::{Experiment, Requirement, Scenario, ScenarioError};
use fxt_sim::source::{Loaded, Source};
use serde::Serialize;
use std::fmt::Write as _;

/// One checked condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Constraint {
    /// `section.key[i]: requirement`.
    pub name: String,
    /// Verdict.
    pub ok: bool,
    /// The value checked.
    #[serde(serialize_with = "fxt_sim::json::number")]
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
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub b1: f64,
    /// `2(g₂−1)/π`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub b1_limit: f64,
    /// `H₁` (after (14)).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub h1: f64,
    /// `H₂`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub h2: f64,
    /// `K₁ + K₃H₁`: slope of `F` at 0.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub origin_slope: f64,
    /// Root of `F` in `(0, ω_e)`, if the origin is repelling.
    #[serde(serialize_with = "fxt_sim::json::option_number")]
    pub e_star: Option<f64>,
    /// `e(40 s)` of the sliding motion `ė = −F(e)` from `e(0) = 0.3`.
    #[serde(serialize_with = "fxt_sim::json::number")]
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
    pub t_max: Option<Vec<f64>>,
    /// `|Ṫ|` bounds (at the premise time scale), likewise.
    pub t_rate_max: Option<Vec<f64>>,
    /// Jump bounds of `T` at the premise time scale, likewise (default: the gain file's or
    /// the estimate's).
    pub t_jump: Option<Vec<f64>>,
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
            Explicit(limit),
            Explicit(x.h1),
            Explicit(x.h2),
            Explicit(slope),
            Explicit(es),
            Explicit(e)
        ),
        None => format!(
            "B1 = {} outside [0, 2(g2-1)/pi = {:.5}): H1 = {:.4}, H2 = {:.4}; K1 + K3*H1 = {:.4}{}",
            s.big_b1[i],
            Explicit(limit),
            Explicit(x.h1),
            Explicit(x.h2),
            Explicit(slope),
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
    experiment: &Experiment<N>,
    f: &GainFile<N>,
    k: &ProofConstants,
    o: &CheckOptions,
) -> Result<PremiseReport, CheckError> {
    let flags = |name: &str, v: &Option<Vec<f64>>| -> Result<Option<Vec<f64>>, CheckError> {
        v.as_ref().map(|v| per_coordinate(name, v, N)).transpose()
    };
    let (t_flag, r_flag) = (
        flags("--t-max", &o.t_max)?,
        flags("--t-rate-max", &o.t_rate_max)?,
    );
    let j_flag = flags("--t-jump", &o.t_jump)?;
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
        let t_end = experiment
            .scenario
            .duration
            .min(2.0 * settle + 1.0)
            .max(window);
        premise::estimate(&G::specialized(), experiment, &f.gains, window, t_end)
    });
    let base = from_file
        .clone()
        .or_else(|| estimate.as_ref().map(|e| e.bounds.clone()))
        .unwrap_or(DisturbanceBounds {
            t_max: vec![0.0; N],
            t_rate_max: vec![0.0; N],
            t_jump: vec![0.0; N],
            time_scale: PREMISE_TIME_SCALE,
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
            time_scale: base.time_scale,
        },
        estimate,
    })
}

/// Runs every check for gain file `f` (read from `gains_file`) on experiment `x` of
/// model `G`.
pub fn check_experiment<G: GeneratedModel<N>, const N: usize>(
    experiment: &Experiment<N>,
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
    let premise = premise_of::<G, N>(experiment, f, &constants, o)?;
    let req = &experiment.requirement;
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
        .map(|c| format!("constraint {} (value {})", c.name, Explicit(c.value)))
        .collect();
    for (i, c) in chain.coordinates.iter().enumerate() {
        // A bound that overflowed or does not exist proves nothing, budget or not.
        if !c.settling_bound.is_finite() {
            failures.push(format!(
                "coordinate {i} ({}): no finite settling bound ({}): the bounds overflow or do not exist for these gains",
                experiment.coordinates[i],
                Explicit(c.settling_bound)
            ));
        }
        if !c.meets_accuracy {
            failures.push(format!(
                "coordinate {i} ({}): region |e| <= {:.3e} misses the accuracy target {:.3e}",
                experiment.coordinates[i],
                Explicit(c.sliding_region),
                Explicit(c.accuracy)
            ));
        }
        if let (Some(b), Some(met)) = (req.budget, &budget_met) {
            if !met[i] {
                failures.push(format!(
                    "coordinate {i} ({}): settling bound {:.4} s exceeds the budget {b} s",
                    experiment.coordinates[i],
                    Explicit(c.settling_bound)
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
        scenario: experiment.file.clone(),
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
    #[error(transparent)]
    UnknownModel(#[from] UnknownModel),
    /// The gain file is bad (the run stops). Boxed: the error is large.
    #[error(transparent)]
    GainFile(Box<GainFileError>),
    /// The scenario is bad.
    #[error(transparent)]
    Scenario(Box<ScenarioError>),
    /// A request value is out of range.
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

impl From<RequestError> for CheckError {
    fn from(e: RequestError) -> Self {
        match e {
            RequestError::UnknownModel(e) => Self::UnknownModel(e),
            RequestError::Scenario(e) => Self::Scenario(e),
            RequestError::Option(m) => Self::Option(m),
        }
    }
}

impl CheckOptions {
    /// The options a front end states: proof constants (`None`: the gain file's, else the
    /// defaults; one given: the defaults for the others) and premise bounds. The
    /// constants are range-checked here; the bounds when the model size is known.
    pub fn new(
        gamma0: Option<f64>,
        rho_v: Option<f64>,
        eta_s: Option<f64>,
        premise: PremiseBounds,
    ) -> Result<Self, CheckError> {
        let constants = ProofConstants::overridden(gamma0, rho_v, eta_s).map_err(|c| {
            CheckError::Option(format!("{} = {}: {}", c.name, c.value, c.requirement))
        })?;
        Ok(Self {
            constants,
            t_max: premise.t_max,
            t_rate_max: premise.t_rate_max,
            t_jump: premise.t_jump,
        })
    }
}

/// Premise bounds stated by the user instead of the gain file's or the estimate: one
/// value or one per coordinate each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PremiseBounds {
    /// `|T|` (Assumption 1).
    pub t_max: Option<Vec<f64>>,
    /// The rate of `T` at the premise time scale (Assumption 2).
    pub t_rate_max: Option<Vec<f64>>,
    /// The jump of `T` within one time-scale cell.
    pub t_jump: Option<Vec<f64>>,
}

/// The gain file's `[requirement]` fills what the scenario leaves unset.
pub fn merge_requirement<const N: usize>(sc: &mut Scenario, f: &GainFile<N>) {
    use fxt_sim::scenario::{PerCoord, TorqueLimitSpec};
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
    merge_flown_loop(sc, r);
}

/// The gain file's loop and initial set fill what the scenario leaves unset: a control
/// rate applies to a continuous scenario (the gains were certified in that loop; a
/// scenario that states `simulation.mode = "sampled"` keeps its own rate).
fn merge_flown_loop(sc: &mut Scenario, r: &fxt_sim::gains_file::RequirementRecord) {
    use fxt_sim::scenario::{AccelKind, ModeKind, PerCoord};
    let each = |v: &Option<Vec<f64>>| v.clone().map(PerCoord::Each);
    if let (Some(hz), ModeKind::Continuous) = (r.control_rate, sc.simulation.mode) {
        sc.simulation.mode = ModeKind::Sampled;
        sc.simulation.rate_hz = hz;
    }
    if let (Some(hz), AccelKind::Plant) = (r.acceleration_cutoff_hz, sc.controller.acceleration) {
        sc.controller.acceleration = AccelKind::Estimated;
        sc.controller.acceleration_cutoff_hz = hz;
    }
    let sensors = &mut sc.sensors;
    for (field, rec) in [
        (&mut sensors.quantization, &r.quantization),
        (&mut sensors.noise_q, &r.noise_q),
        (&mut sensors.noise_qd, &r.noise_qd),
    ] {
        if field.is_none() {
            *field = each(rec);
        }
    }
    if sc.requirement.torque_rate_limit.is_none() {
        sc.requirement.torque_rate_limit = each(&r.torque_rate_limit);
    }
    let set = &mut sc.initial_set;
    if set.e_box.is_none() && r.initial_error.is_some() {
        set.e_box = each(&r.initial_error);
        set.limits = Some(false);
    }
    if set.qd_box.is_none() {
        set.qd_box = each(&r.initial_rate);
    }
}

/// `verify check`: a gain set checked on a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckRequest {
    /// The scenario and its model.
    pub scenario: ScenarioRequest,
    /// The gain file.
    pub gains: Source,
    /// Proof constants and premise bounds.
    pub options: CheckOptions,
}

impl CheckRequest {
    /// Resolves the scenario, reads the gain file once and checks it.
    pub fn run(&self) -> Result<CheckReport, CheckError> {
        let r = self.scenario.resolve()?;
        check(&r.scenario, &r.label, &self.gains, &self.options)
    }
}

/// Checks gain file `gains` (read once) on scenario `sc` (`label`) for the model it names.
pub fn check(
    sc: &Scenario,
    label: &str,
    gains: &Source,
    o: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    ModelHandle::resolve(&sc.model)?.dispatch(CheckOn {
        sc,
        label,
        gains,
        o,
    })
}

struct CheckOn<'a> {
    sc: &'a Scenario,
    label: &'a str,
    gains: &'a Source,
    o: &'a CheckOptions,
}

impl ModelVisitor for CheckOn<'_> {
    type Output = Result<CheckReport, CheckError>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        let f = gains_file::load_source::<N>(self.gains, G::NAME)?;
        check_loaded::<G, N>(self.sc, self.label, &f, self.o)
    }
}

/// Checks gain file `f` (read once) on scenario `sc` (`label`) for model `G`.
pub fn check_loaded<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    label: &str,
    f: &Loaded<GainFile<N>>,
    o: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    let mut sc = sc.clone();
    merge_requirement(&mut sc, &f.value);
    let experiment = Experiment::<N>::with_gains::<G>(&sc, label, &f.value.gains)?;
    check_experiment::<G, N>(&experiment, &f.label, &f.value, o)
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
