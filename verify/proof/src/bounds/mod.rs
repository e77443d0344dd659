//! Fixed-time bounds of the paper, per coordinate: as printed, corrected, tightest, exact.
//!
//! Every bound in the paper comes from a scalar comparison system
//! `V̇ ≤ −aV − bV^p − cV^q` ([`Comparison`]). For each phase this module reports four
//! numbers per coordinate ([`PhaseBound`]):
//!
//! 1. `as_printed`: the paper's formula with its misprints ([`MISPRINTS`]);
//! 2. `corrected`: the printed formula with its sign and label errors fixed and the
//!    paper's pairing of terms kept — a valid bound of the paper's comparison system;
//! 3. `tightest`: the best closed form of the split family ([`Comparison::tightest`]: the
//!    linear term kept on both sides of the split, at the optimal split point), per form,
//!    combined as the paper combines forms;
//! 4. `exact`: the least bound `T* = ∫₀^∞ dV/(aV + bV^p + cV^q)` of the same systems.
//!
//! `exact ≤ tightest ≤ corrected` always (property test). Where the paper splits one
//! inequality into three forms ((27)–(29), (A12)–(A14)) the phase bound is the max over
//! forms ((33), (A17)). For the observer, `tightest` and `exact` use the direct
//! `V = σ²/2` system, whose coefficients dominate the paper's (A11) term by term
//! ([`observer`]); the (A11) system's own four numbers are `observer_paper_system`.
//!
//! Phases: [`observer`] (A3)–(A18), [`reaching`] (22)–(34), [`sliding`] (35)–(43). The
//! convergence regions are [`regions`]; the settling bound to an accuracy target, with the
//! premise it needs, is [`chain`].

pub mod chain;
pub mod comparison;
pub mod misprints;
pub mod observer;
pub mod quadrature;
pub mod reaching;
pub mod sliding;

pub use chain::{accuracy_chain, Chain, ChainCoordinate};
pub use comparison::Comparison;
pub use misprints::{Misprint, MISPRINTS};
pub use quadrature::{beta_closed_form, comparison_integral, log_term};

use fxt_control::paper::PaperGains;
pub use fxt_sim::assumptions::{
    ConstantCheck, DisturbanceBounds, ProofConstants, MAX_PREMISE_TIME_SCALE, PREMISE_SCALES,
    PREMISE_TIME_SCALE,
};
use serde::Serialize;
use std::f64::consts::PI;

/// One form of a phase's inequality ((27)–(29), (A12)–(A14), or the single (38), (41)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormBound {
    /// Equation label, e.g. `"(27)/(30)-(31): T_s1"`.
    pub label: &'static str,
    /// The comparison system that `tightest` and `exact` are computed on.
    pub system: Comparison,
    /// The printed formula for this form.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub as_printed: f64,
    /// The printed formula with its misprints fixed.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub corrected: f64,
    /// `system.tightest()`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub tightest: f64,
    /// `system.least_bound()`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub exact: f64,
}

impl FormBound {
    /// A form with its `tightest` and `exact` computed from `system`.
    pub fn new(label: &'static str, system: Comparison, as_printed: f64, corrected: f64) -> Self {
        Self {
            label,
            system,
            as_printed,
            corrected,
            tightest: system.tightest(),
            exact: system.least_bound(),
        }
    }
}

/// Bounds of one phase, per coordinate (seconds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseBound {
    /// Equations the bound comes from.
    pub equations: &'static str,
    /// 1. The formula as printed (negative values reveal the misprints).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub as_printed: Vec<f64>,
    /// 2. The printed formula corrected (signs and labels fixed, pairing kept).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub corrected: Vec<f64>,
    /// 3. The best closed form of the split family on the same systems.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub tightest: Vec<f64>,
    /// 4. The exact least bound `T*` of the same systems.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub exact: Vec<f64>,
    /// Per coordinate, the forms combined by `max` (one form for the sliding phase).
    pub forms: Vec<Vec<FormBound>>,
}

impl PhaseBound {
    fn from_forms(equations: &'static str, forms: Vec<Vec<FormBound>>) -> Self {
        let max = |f: &dyn Fn(&FormBound) -> f64| -> Vec<f64> {
            forms
                .iter()
                .map(|fs| fs.iter().map(f).fold(f64::NEG_INFINITY, nan_max))
                .collect()
        };
        Self {
            equations,
            as_printed: max(&|f| f.as_printed),
            corrected: max(&|f| f.corrected),
            tightest: max(&|f| f.tightest),
            exact: max(&|f| f.exact),
            forms,
        }
    }

    /// The values of variant `v`.
    pub fn variant(&self, v: Variant) -> &[f64] {
        match v {
            Variant::AsPrinted => &self.as_printed,
            Variant::Corrected => &self.corrected,
            Variant::Tightest => &self.tightest,
            Variant::Exact => &self.exact,
        }
    }
}

/// Which of the four numbers of a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The printed formula.
    AsPrinted,
    /// The printed formula, corrected.
    Corrected,
    /// The best closed form.
    Tightest,
    /// The exact least bound.
    Exact,
}

impl Variant {
    /// The four variants, in report order.
    pub const ALL: [Variant; 4] = [
        Variant::AsPrinted,
        Variant::Corrected,
        Variant::Tightest,
        Variant::Exact,
    ];
}

/// `max` that propagates NaN (a NaN form makes the phase NaN).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// All phase bounds of a gain set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bounds {
    /// `T_v` (A17); `tightest`/`exact` on the direct system.
    pub observer: PhaseBound,
    /// `T_v` with all four numbers on (A11)'s own `V₃` system.
    pub observer_paper_system: PhaseBound,
    /// `T_m` (33).
    pub reaching: PhaseBound,
    /// `T_e1` (39).
    pub sliding_e1: PhaseBound,
    /// `T_e2` (43).
    pub sliding_e2: PhaseBound,
}

/// Settling time per coordinate, `T_v + T_m + max(T_e1, T_e2)` for each variant.
///
/// The paper states no total; this is the sequential composition — observer converged,
/// then `s` in its region, then `e` in its region. The settling bound to an accuracy
/// target, which synthesis budgets, adds the premise window and the inner time
/// ([`chain`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Settling {
    /// Definition.
    pub definition: &'static str,
    /// From the printed formulas (meaningless where they are negative).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub as_printed: Vec<f64>,
    /// From the corrected formulas.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub corrected: Vec<f64>,
    /// From the tightest closed forms.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub tightest: Vec<f64>,
    /// From the exact least bounds.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub exact: Vec<f64>,
}

impl Bounds {
    /// `T_v + T_m + max(T_e1, T_e2)` of variant `v`, per coordinate.
    pub fn settling_of(&self, v: Variant) -> Vec<f64> {
        (0..self.observer.exact.len())
            .map(|i| {
                self.observer.variant(v)[i]
                    + self.reaching.variant(v)[i]
                    + nan_max(self.sliding_e1.variant(v)[i], self.sliding_e2.variant(v)[i])
            })
            .collect()
    }

    /// [`Settling`] of these bounds.
    pub fn settling(&self) -> Settling {
        Settling {
            definition: "T_v + T_m + max(T_e1, T_e2) (sequential: observer, reaching, sliding)",
            as_printed: self.settling_of(Variant::AsPrinted),
            corrected: self.settling_of(Variant::Corrected),
            tightest: self.settling_of(Variant::Tightest),
            exact: self.settling_of(Variant::Exact),
        }
    }
}

/// Every bound of the paper for gain set `g`.
pub fn bounds<const N: usize>(g: &PaperGains<N>, k: &ProofConstants) -> Bounds {
    Bounds {
        observer: observer::observer_bound(&g.observer, k),
        observer_paper_system: observer::observer_paper_system_bound(&g.observer, k),
        reaching: reaching::reaching_bound(&g.reaching, k),
        sliding_e1: sliding::sliding_e1_bound(&g.surface),
        sliding_e2: sliding::sliding_e2_bound(&g.surface, k),
    }
}

// ---------------------------------------------------------------------------------------
// Convergence regions (32)/(34), (42), (A18)
// ---------------------------------------------------------------------------------------

/// Convergence regions, per coordinate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Regions {
    /// `|σ| = |T̂ − T|` after `T_v`: the direct system's region with `χ`
    /// ([`observer::sigma_region`]) plus `2δ` ([`PREMISE_TIME_SCALE`]).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub observer_sigma: Vec<f64>,
    /// (A18) of the paper's argument (`Π_s` at `|χ̃| = χ`), for comparison.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub observer_sigma_paper: Vec<f64>,
    /// `Π_s` of (A10) at `|χ̃| = χ`.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub pi_s: Vec<f64>,
    /// (34) with the residual after the observer, `Π = |s|·observer_sigma`.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub reaching_s: Vec<f64>,
    /// (34) with `Π = |s|·χ̄` (the paper's `Πᵢ = sᵢTᵢ`, no observer), at its fixed point.
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub reaching_s_without_observer: Vec<f64>,
    /// `|e|` after `T_e` with `θ_s = reaching_s` ([`sliding::sliding_region`]).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub sliding_e: Vec<f64>,
    /// (42) as printed with `θ_s = reaching_s` (capped at `ω_e`).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub sliding_e_printed: Vec<f64>,
    /// How each entry is obtained.
    pub notes: Vec<&'static str>,
}

/// The notes of [`Regions`].
pub const REGION_NOTES: &[&str] = &[
    "observer_sigma: V = sigma^2/2 with chi_hat >= 0 dropped, Pi = |sigma| chi (chi = t_rate_max at the premise time scale, on the premise window); min over the forms (A12)-(A14), plus 2 t_jump",
    "observer_sigma_paper: (A18) of V3 with Pi_s at |chi_tilde| = chi (steady state of (11)); it cannot fall below about chi/sqrt(1 - rho_v)",
    "reaching_s: (34) with P = L3*pi/2 and Pi = |s| observer_sigma (the torque uses -T_hat), at its fixed point",
    "reaching_s_without_observer: the same with Pi = |s| t_max (the paper's Pi_i = s_i T_i)",
    "sliding_e: every decay term of (41) kept (Lemma 1); below omega_e the inner branch of (14), exact F",
    "sliding_e_printed: (42) as printed, min(omega_e, (theta/(K2(1-eta_s)))^(1/b1), (theta/(K3(1-eta_s)))^(1/g1))",
];

fn min3(a: [f64; 3]) -> f64 {
    a.into_iter().fold(f64::INFINITY, f64::min)
}

/// Convergence regions for gains `g`, constants `k` and disturbance bounds `d`.
pub fn regions<const N: usize>(
    g: &PaperGains<N>,
    k: &ProofConstants,
    d: &DisturbanceBounds,
) -> Regions {
    let mut r = Regions {
        observer_sigma: vec![],
        observer_sigma_paper: vec![],
        pi_s: vec![],
        reaching_s: vec![],
        reaching_s_without_observer: vec![],
        sliding_e: vec![],
        sliding_e_printed: vec![],
        notes: REGION_NOTES.to_vec(),
    };
    for i in 0..N {
        let chi = d.t_rate_max[i];
        let sigma = observer::sigma_region(&g.observer, i, k.rho_v, chi) + 2.0 * d.jump(i);
        let theta = min3(reaching::reaching_region(&g.reaching, i, k.gamma0, sigma));
        let e =
            sliding::sliding_region(&g.surface, i, k.eta_s, theta).map_or(f64::NAN, |s| s.region);
        r.observer_sigma.push(sigma);
        r.observer_sigma_paper
            .push(observer::sigma_region_paper(&g.observer, i, k.rho_v, chi));
        r.pi_s.push(observer::pi_s(&g.observer, i, chi));
        r.reaching_s.push(theta);
        r.reaching_s_without_observer
            .push(min3(reaching::reaching_region(
                &g.reaching,
                i,
                k.gamma0,
                d.t_max[i],
            )));
        r.sliding_e.push(e);
        r.sliding_e_printed
            .push(sliding::region_printed(&g.surface, i, k.eta_s, theta));
    }
    r
}

/// `2(g₂−1)/π`, the paper's upper bound on `B₁` (after (14)).
pub fn b1_limit(g2: f64) -> f64 {
    2.0 * (g2 - 1.0) / PI
}

#[cfg(test)]
mod tests;
