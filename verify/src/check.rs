//! `verify check`: every condition the paper states on the gains, the fixed-time bounds
//! (as printed / corrected / exact) and the convergence regions of one gain set.
//!
//! **Constraints** ([`constraints`]) come from their single homes: the paper's ranges are
//! the `fxt_control` rule tables ([`PaperGains::checks`], including `B₁ < 2(g₂−1)/π`,
//! `L₃ > 2/π` and the non-zero denominator of `H₁`, `H₂`); the derived `K₁ + K₃H₁ > 0` is
//! [`NftsmGains::derived_checks`](fxt_control::NftsmGains::derived_checks); the proof
//! constants are [`ProofConstants::checks`]. Each is reported with its value and verdict.
//!
//! **Consequence of a violated `B₁` bound** ([`SlidingEquilibrium`]): with `H₁ < 0` the
//! origin of the sliding motion `ė = −F(e)`, `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`, is
//! repelling when `K₁ + K₃H₁ < 0`, and the error settles at the root `e*` of `F` in
//! `(0, ω_e)`. `e*` is computed (bisection), and the sliding motion is simulated from
//! `e(0) = 0.3` (RK4, 40 s) to show it ends at `e*`, not 0. The closed-loop reproduction on
//! the paper robot is `verify simulate verify/scenarios/case1.toml` (Table 2: mean `|e|`
//! ≈ 5.6·10⁻⁵ rad ≈ `e*`) against `verify simulate verify/scenarios/case1_b1_in_bound.toml`
//! (`B₁ = 0.1`: ≈ 10⁻⁷ rad); also `cargo test -p fxt-control --test closed_loop_sim
//! paper_setup_table2_fasmdob_nftsmc -- --nocapture` (toy 3-DOF plant).
//!
//! **JSON** ([`CheckReport`]): `ok`, `constraints` (`{name, ok, value, detail, …}`),
//! `bounds` (`observer`, `reaching`, `sliding_e1`, `sliding_e2`, each with `as_printed`,
//! `corrected`, `exact` per coordinate in seconds), plus `settling`, `regions`,
//! `disturbance`, `sliding_equilibria`, `misprints`.

// Negated comparisons (`!(x > 0.0)`) are deliberate throughout: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod lumped;

use crate::bounds::{self, Bounds, DisturbanceBounds, ProofConstants, Regions, Settling};
use crate::gains_file::{self, GainFileError};
use fxt_control::paper::PaperGains;
use fxt_control::{Dynamics, GainCheck, NftsmSurface, Severity};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

pub use lumped::{EstimateOptions, LumpedEstimate};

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

/// Where the disturbance bounds come from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DisturbanceReport {
    /// `estimated` or `given`.
    pub source: &'static str,
    /// The bounds used.
    pub bounds: DisturbanceBounds,
    /// The estimate, if estimated.
    pub estimate: Option<LumpedEstimate>,
}

/// Everything `verify check` reports.
#[derive(Clone, Debug, Serialize)]
pub struct CheckReport {
    /// All constraints hold.
    pub ok: bool,
    /// Model name.
    pub model: String,
    /// Model DOF.
    pub dof: usize,
    /// Gain file.
    pub gains_file: String,
    /// `γ₀`, `ρ_v`, `η_s`.
    pub constants: ProofConstants,
    /// Every check.
    pub constraints: Vec<Constraint>,
    /// Fixed-time bounds per phase and coordinate.
    pub bounds: Bounds,
    /// `T_v + T_m + max(T_e1, T_e2)`.
    pub settling: Settling,
    /// Convergence regions (32)/(34), (42), (A18).
    pub regions: Regions,
    /// Bounds on `T`, `Ṫ` used for the regions.
    pub disturbance: DisturbanceReport,
    /// Coordinates whose sliding origin is repelling.
    pub sliding_equilibria: Vec<SlidingEquilibrium>,
    /// The misprints the corrected bounds fix.
    pub misprints: &'static [bounds::Misprint],
}

/// Options of `verify check`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckOptions {
    /// `γ₀`, `ρ_v`, `η_s`.
    pub constants: ProofConstants,
    /// Use these bounds on `|T|`, `|Ṫ|` instead of estimating them (per coordinate).
    pub disturbance: Option<DisturbanceBounds>,
    /// Settings of the estimate.
    pub estimate: EstimateOptions,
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
    let e_star = (slope < 0.0 && f(s.omega_e[i]) > 0.0).then(|| {
        let (mut lo, mut hi) = (s.omega_e[i] * 1e-12, s.omega_e[i]);
        if f(lo) >= 0.0 {
            return lo;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    });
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

/// Runs every check for gains `g` on model `model`.
pub fn check<M: Dynamics<N>, const N: usize>(
    model: &M,
    model_name: &str,
    gains_file: &str,
    g: &PaperGains<N>,
    o: &CheckOptions,
) -> CheckReport {
    let constraints = constraints(g, &o.constants);
    let bounds = bounds::bounds(g, &o.constants);
    let settling = bounds.settling();
    let disturbance = match &o.disturbance {
        Some(d) => DisturbanceReport {
            source: "given",
            bounds: d.clone(),
            estimate: None,
        },
        None => {
            let e = lumped::estimate(model, &o.estimate);
            DisturbanceReport {
                source: "estimated",
                bounds: DisturbanceBounds {
                    t_max: e.t_max.clone(),
                    t_rate_max: e.t_rate_max.clone(),
                },
                estimate: Some(e),
            }
        }
    };
    let regions = bounds::regions(g, &o.constants, &disturbance.bounds);
    CheckReport {
        ok: constraints.iter().all(|c| c.ok),
        model: model_name.into(),
        dof: N,
        gains_file: gains_file.into(),
        constants: o.constants,
        constraints,
        bounds,
        settling,
        regions,
        disturbance,
        sliding_equilibria: (0..N).filter_map(|i| sliding_equilibrium(g, i)).collect(),
        misprints: bounds::MISPRINTS,
    }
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
    /// A command-line value is out of range.
    #[error("{0}")]
    Option(String),
}

impl From<GainFileError> for CheckError {
    fn from(e: GainFileError) -> Self {
        Self::GainFile(Box::new(e))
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

/// Loads `path` for the generated model `model` and checks it.
pub fn check_file(model: &str, path: &Path, o: &CheckOptions) -> Result<CheckReport, CheckError> {
    if let Some(d) = &o.disturbance {
        for (name, values) in [("--t-bound", &d.t_max), ("--t-rate-bound", &d.t_rate_max)] {
            if let Some((i, v)) = values
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(CheckError::Option(format!(
                    "{name}: value {} is {v}; disturbance bounds must be finite and >= 0",
                    i + 1
                )));
            }
        }
    }
    let r = fxt_generated::with_model!(model, m => {
        let g = gains_file::load::<{ m::DOF }>(path, model)?;
        let o = broadcast_disturbance::<{ m::DOF }>(o)?;
        Ok::<_, CheckError>(check::<_, { m::DOF }>(&m::Specialized, model, &path.display().to_string(), &g, &o))
    });
    r.ok_or_else(|| CheckError::UnknownModel(model.into(), model_names()))?
}

/// Broadcasts single-value disturbance bounds to `N` coordinates; checks lengths.
fn broadcast_disturbance<const N: usize>(o: &CheckOptions) -> Result<CheckOptions, CheckError> {
    let mut o = o.clone();
    if let Some(d) = &mut o.disturbance {
        d.t_max = per_coordinate("--t-bound", &d.t_max, N)?;
        d.t_rate_max = per_coordinate("--t-rate-bound", &d.t_rate_max, N)?;
    }
    Ok(o)
}

/// The values of flag `name` for `n` coordinates: one value is repeated, `n` are kept,
/// any other count is an error naming the flag.
fn per_coordinate(name: &str, v: &[f64], n: usize) -> Result<Vec<f64>, CheckError> {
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
    let failed = r.constraints.iter().filter(|c| !c.ok).count();
    let _ = writeln!(
        s,
        "verify check: model {} ({} DOF), gains {}\nconstants: gamma0 = {}, rho_v = {}, eta_s = {}\n",
        r.model, r.dof, r.gains_file, r.constants.gamma0, r.constants.rho_v, r.constants.eta_s
    );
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
    let _ = writeln!(
        s,
        "\nFixed-time bounds (s), per coordinate: as printed / corrected / exact least bound T*"
    );
    for (name, p) in [
        ("observer T_v (A17)", &r.bounds.observer),
        ("reaching T_m (33)", &r.bounds.reaching),
        ("sliding T_e1 (39)", &r.bounds.sliding_e1),
        ("sliding T_e2 (43)", &r.bounds.sliding_e2),
    ] {
        let _ = writeln!(s, "  {name}  [{}]", p.equations);
        let _ = writeln!(s, "    as printed {}", fmt_row(&p.as_printed));
        let _ = writeln!(s, "    corrected  {}", fmt_row(&p.corrected));
        let _ = writeln!(s, "    exact      {}", fmt_row(&p.exact));
    }
    let _ = writeln!(s, "  settling = {}", r.settling.definition);
    let _ = writeln!(s, "    corrected  {}", fmt_row(&r.settling.corrected));
    let _ = writeln!(s, "    exact      {}", fmt_row(&r.settling.exact));
    let d = &r.disturbance;
    let _ = writeln!(s, "\nLumped disturbance bounds ({}):", d.source);
    let _ = writeln!(s, "  |T|    <= {}", fmt_row(&d.bounds.t_max));
    let _ = writeln!(s, "  |T'|   <= {}", fmt_row(&d.bounds.t_rate_max));
    if let Some(e) = &d.estimate {
        let _ = writeln!(s, "  {} samples; {}", e.samples, e.method);
    }
    let g = &r.regions;
    let _ = writeln!(s, "\nConvergence regions:");
    let _ = writeln!(
        s,
        "  (A18) |sigma| = |T_hat - T| <= {}",
        fmt_row(&g.observer_sigma)
    );
    let _ = writeln!(
        s,
        "  (32)  |s| <=                    {}",
        fmt_row(&g.reaching_s_32)
    );
    let _ = writeln!(
        s,
        "  (34)  |s| <= (Pi = |s||T|)      {}",
        fmt_row(&g.reaching_s)
    );
    let _ = writeln!(
        s,
        "  (34)  |s| <= (after observer)   {}",
        fmt_row(&g.reaching_s_after_observer)
    );
    let _ = writeln!(
        s,
        "  (42)  |e| <=                    {}",
        fmt_row(&g.sliding_e)
    );
    for n in &g.notes {
        let _ = writeln!(s, "    - {n}");
    }
    if !r.sliding_equilibria.is_empty() {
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
    let _ = writeln!(s, "\nMisprints corrected (see verify/BOUNDS.md):");
    for m in r.misprints {
        let _ = writeln!(s, "  {}: {} -> {}", m.location, m.printed, m.corrected);
    }
    let _ = writeln!(
        s,
        "\n{}",
        if r.ok {
            "ok: every constraint holds".to_string()
        } else {
            format!("NOT ok: {failed} constraint(s) violated")
        }
    );
    s
}

/// Arguments of `verify check`.
#[derive(clap::Args, Clone, Debug)]
pub struct CheckArgs {
    /// Model name (see `verify models`).
    #[arg(long, default_value = "paper_robot")]
    pub model: String,
    /// Gain file (TOML, e.g. verify/gains/paper_table2.toml).
    #[arg(long)]
    pub gains: std::path::PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// gamma0 of (27)-(29), in (0, 1).
    #[arg(long, default_value_t = 0.5)]
    pub gamma0: f64,
    /// rho_v of (A12)-(A14), in (0, 1).
    #[arg(long, default_value_t = 0.5)]
    pub rho_v: f64,
    /// eta_s of (42)-(43), in (0, 1).
    #[arg(long, default_value_t = 0.5)]
    pub eta_s: f64,
    /// Bound on |T| (Assumption 1): one value or one per coordinate, comma-separated.
    /// Estimated from the model if absent.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_bound: Option<Vec<f64>>,
    /// Bound on |dT/dt| (Assumption 2): one value or one per coordinate. Estimated if absent.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub t_rate_bound: Option<Vec<f64>>,
    /// Position margin around the reference for the estimate (rad).
    #[arg(long, default_value_t = 0.3)]
    pub margin_q: f64,
    /// Velocity margin around the reference for the estimate (rad/s).
    #[arg(long, default_value_t = 0.3)]
    pub margin_qd: f64,
    /// Nominal-model factor f (H0 = f H, C0 = f C).
    #[arg(long, default_value_t = 0.8)]
    pub nominal_factor: f64,
}

impl CheckArgs {
    /// The [`CheckOptions`] these arguments describe (partial disturbance bounds are
    /// completed from the estimate in [`check_command`]).
    pub fn options(&self) -> Result<CheckOptions, CheckError> {
        let unit = |n: &str, v: f64| {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(CheckError::Option(format!("--{n} {v} is not finite")))
            }
        };
        let f = unit("nominal-factor", self.nominal_factor)?;
        if !(f > 0.0 && f <= 1.0) {
            return Err(CheckError::Option(format!(
                "--nominal-factor {f} must be in (0, 1]"
            )));
        }
        for (n, m) in [("margin-q", self.margin_q), ("margin-qd", self.margin_qd)] {
            if !(unit(n, m)? >= 0.0) {
                return Err(CheckError::Option(format!("--{n} {m} must be >= 0")));
            }
        }
        Ok(CheckOptions {
            constants: ProofConstants {
                gamma0: unit("gamma0", self.gamma0)?,
                rho_v: unit("rho-v", self.rho_v)?,
                eta_s: unit("eta-s", self.eta_s)?,
            },
            disturbance: match (&self.t_bound, &self.t_rate_bound) {
                (Some(a), Some(b)) => Some(DisturbanceBounds {
                    t_max: a.clone(),
                    t_rate_max: b.clone(),
                }),
                _ => None,
            },
            estimate: EstimateOptions {
                nominal_factor: f,
                margin_q: self.margin_q,
                margin_qd: self.margin_qd,
                ..EstimateOptions::default()
            },
        })
    }
}

/// `verify check`: prints the report (text or JSON); an error if a constraint fails.
pub fn check_command(a: &CheckArgs) -> Result<(), Box<dyn std::error::Error>> {
    let o = a.options()?;
    let mut r = check_file(&a.model, &a.gains, &o)?;
    // A bound given for only one of |T|, |T'|: keep the estimate for the other.
    if r.disturbance.source == "estimated" && (a.t_bound.is_some() || a.t_rate_bound.is_some()) {
        let mut d = r.disturbance.bounds.clone();
        let n = r.dof;
        if let Some(v) = &a.t_bound {
            d.t_max = per_coordinate("--t-bound", v, n)?;
        }
        if let Some(v) = &a.t_rate_bound {
            d.t_rate_max = per_coordinate("--t-rate-bound", v, n)?;
        }
        let o = CheckOptions {
            disturbance: Some(d),
            ..o
        };
        let est = r.disturbance.estimate.take();
        r = check_file(&a.model, &a.gains, &o)?;
        r.disturbance.source = "given and estimated";
        r.disturbance.estimate = est;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", render_text(&r));
    }
    if r.ok {
        Ok(())
    } else {
        let n = r.constraints.iter().filter(|c| !c.ok).count();
        Err(format!("{n} constraint(s) violated (listed above)").into())
    }
}
