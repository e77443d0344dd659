//! Observer phase `T_v`: FASMDOB (8)–(11), Appendix A (A3)–(A18).
//!
//! Two Lyapunov arguments bound the same observer error `σ = T̂ − T` (A2):
//!
//! * **The paper's** (A3)–(A17): `V₃ = σ²/2 + χ̃²/(2μ)`, which also carries the
//!   adaptation error `χ̃ = χ − χ̂`. It ends in (A11),
//!   `V̇₃ ≤ −K_v4 V₃^p − K_v2 V₃^q − K_v3 V₃ + Π_s` with `K_v1 = min(α_s2^p, 1)`,
//!   `K_v2 = min(β_s2^q, 1)` (capped at 1 by the `χ̃` terms added in (A9)),
//!   `K_v3 = min(2K_s, 2k₁)`, `K_v4 = 2^{1−p}K_v1`, `p = (η+1)/2`, `q = (γ+1)/2`.
//!   Because `χ̂ → |σ|/k₁ ≈ 0` in steady state, `χ̃ → χ` and `Π_s ≥ k₁χ²`: the region
//!   (A18) never shrinks below about `χ/√(1−ρ_v)`, whatever the gains.
//! * **Direct** (used by FXT for `tightest`, `exact` and the convergence region):
//!   `V = σ²/2`. With (10) and `χ̂ ≥ 0` (it starts at 0 and (11) keeps it non-negative),
//!   `V̇ = −α_s|σ|^{η+1} − β_s|σ|^{γ+1} − K_sσ² − χ̂|σ| − σṪ
//!      ≤ −2K_s V − α_s2^p V^p − β_s2^q V^q + Π,  Π = |σ|χ` (Assumption 2).
//!   Its coefficients dominate (A11)'s term by term (no caps, `2K_s ≥ K_v3`,
//!   `α_s2^p ≥ K_v4`, `β_s2^q ≥ K_v2`), so its bounds are smaller, and its region
//!   `χ/((1−ρ_v)K_s)` (or the `α_s`, `β_s` forms) shrinks as the gains grow.
//!
//! Both split (A11)-type inequalities into the three forms (A12)–(A14), moving `ρ_v`
//! onto the linear, the `η` and the `γ` term in turn; the bound is the max over forms
//! (A17), the region the min (A18).
//!
//! [`observer_bound`] reports `as_printed` and `corrected` from the paper's printed
//! (A16)/(A17) on (A11)'s coefficients, and `tightest` and `exact` on the direct system
//! (so `exact ≤ tightest ≤ corrected` holds); [`observer_paper_system_bound`] reports all
//! four on (A11)'s system.

use super::{Comparison, FormBound, PhaseBound, ProofConstants};
use fxt_control::FasmdobGains;
use serde::Serialize;

/// Coefficients of (A10)–(A11) for one coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ObserverCoefficients {
    /// `p = (η+1)/2 > 1`.
    pub p: f64,
    /// `q = (γ+1)/2 < 1`.
    pub q: f64,
    /// `K_v1 = min(α_s 2^p, 1)` (A10).
    pub kv1: f64,
    /// `K_v2 = min(β_s 2^q, 1)` (A10).
    pub kv2: f64,
    /// `K_v3 = min(2K_s, 2k₁)` (A10).
    pub kv3: f64,
    /// `K_v4 = 2^{1−p} K_v1` (A11).
    pub kv4: f64,
    /// `min(1, μ^p)`, `min(1, μ^q)`, `min(1, μ)`: factors that make (A11) hold for
    /// `V₃ = ½σ² + χ̃²/(2μ)` when `μ < 1` ((A10) silently uses `½χ̃²`); 1 for `μ ≥ 1`.
    pub mu_factors: [f64; 3],
}

impl ObserverCoefficients {
    /// `(K_v4, K_v2, K_v3)` of the corrected (A11): the printed ones times [`Self::mu_factors`].
    pub fn corrected(&self) -> (f64, f64, f64) {
        (
            self.kv4 * self.mu_factors[0],
            self.kv2 * self.mu_factors[1],
            self.kv3 * self.mu_factors[2],
        )
    }
}

/// (A10)–(A11) coefficients of coordinate `i`.
pub fn observer_coefficients<const N: usize>(
    g: &FasmdobGains<N>,
    i: usize,
) -> ObserverCoefficients {
    let p = 0.5 * (g.eta[i] + 1.0);
    let q = 0.5 * (g.gamma[i] + 1.0);
    let kv1 = (g.alpha_s[i] * 2f64.powf(p)).min(1.0);
    let mu = g.mu[i];
    ObserverCoefficients {
        p,
        q,
        kv1,
        kv2: (g.beta_s[i] * 2f64.powf(q)).min(1.0),
        kv3: (2.0 * g.k_s[i]).min(2.0 * g.k1[i]),
        kv4: 2f64.powf(1.0 - p) * kv1,
        mu_factors: [mu.powf(p).min(1.0), mu.powf(q).min(1.0), mu.min(1.0)],
    }
}

/// `(2^p, 2^q)`: the direct system's factors on `α_s`, `β_s` (its linear coefficient is
/// `2K_s`).
pub fn direct_factors(eta: f64, gamma: f64) -> (f64, f64) {
    (2f64.powf(0.5 * (eta + 1.0)), 2f64.powf(0.5 * (gamma + 1.0)))
}

/// The direct system of coordinate `i` before the split: `a = 2K_s`, `b = α_s2^p`,
/// `c = β_s2^q`.
pub fn direct_system<const N: usize>(g: &FasmdobGains<N>, i: usize) -> Comparison {
    let (fa, fb) = direct_factors(g.eta[i], g.gamma[i]);
    Comparison {
        a: 2.0 * g.k_s[i],
        b: fa * g.alpha_s[i],
        p: 0.5 * (g.eta[i] + 1.0),
        c: fb * g.beta_s[i],
        q: 0.5 * (g.gamma[i] + 1.0),
    }
}

/// The three forms (A12)–(A14) of a system with linear, `η` and `γ` coefficients
/// `(a, b, c)`: `ρ_v` moves onto the linear, the `η` and the `γ` term in turn. Each
/// coefficient is a fixed multiple of one input.
pub fn observer_forms(base: &Comparison, rho: f64) -> [Comparison; 3] {
    [
        Comparison {
            a: rho * base.a,
            ..*base
        }, // (A12)
        Comparison {
            b: rho * base.b,
            ..*base
        }, // (A13)/(A15)
        Comparison {
            c: rho * base.c,
            ..*base
        }, // (A14)
    ]
}

/// Printed (A16)/(A17): `T_v1`, `T_v2`, `T_v3` with the signs as printed, `(γ−1)`, `(1−η)`.
pub fn observer_as_printed(
    kv3: f64,
    kv4: f64,
    kv2: f64,
    eta: f64,
    gamma: f64,
    rho: f64,
) -> [f64; 3] {
    [
        2.0 * (1.0 + rho * kv3 / kv2).ln() / (rho * kv3 * (gamma - 1.0))
            + 2.0 / (kv4 * (1.0 - eta)),
        2.0 * (1.0 + kv3 / kv2).ln() / (kv3 * (gamma - 1.0)) + 2.0 / (rho * kv4 * (1.0 - eta)),
        2.0 * (1.0 + kv3 / (rho * kv2)).ln() / (kv3 * (gamma - 1.0)) + 2.0 / (kv4 * (1.0 - eta)),
    ]
}

/// (A11)'s system of coordinate `i` (μ-corrected coefficients) before the split.
pub fn paper_system<const N: usize>(g: &FasmdobGains<N>, i: usize) -> Comparison {
    let c = observer_coefficients(g, i);
    let (kv4, kv2, kv3) = c.corrected();
    Comparison {
        a: kv3,
        b: kv4,
        p: c.p,
        c: kv2,
        q: c.q,
    }
}

const LABELS: [&str; 3] = ["(A12): T_v1", "(A13)/(A15)-(A16): T_v2", "(A14): T_v3"];

/// The paper's printed (A16)/(A17) per form, as printed and corrected (`(γ−1) → (1−γ)`,
/// `(1−η) → (η−1)`, μ-corrected coefficients; equal to
/// [`Comparison::split_low_linear`] of (A11)'s forms).
fn printed<const N: usize>(g: &FasmdobGains<N>, i: usize, rho: f64) -> ([f64; 3], [f64; 3]) {
    let c = observer_coefficients(g, i);
    let printed = observer_as_printed(c.kv3, c.kv4, c.kv2, g.eta[i], g.gamma[i], rho);
    let forms = observer_forms(&paper_system(g, i), rho);
    (printed, forms.map(|f| f.split_low_linear()))
}

fn phase<const N: usize>(
    g: &FasmdobGains<N>,
    k: &ProofConstants,
    system: fn(&FasmdobGains<N>, usize) -> Comparison,
    equations: &'static str,
) -> PhaseBound {
    let forms = (0..N)
        .map(|i| {
            let (as_printed, corrected) = printed(g, i, k.rho_v);
            let systems = observer_forms(&system(g, i), k.rho_v);
            (0..3)
                .map(|f| FormBound::new(LABELS[f], systems[f], as_printed[f], corrected[f]))
                .collect()
        })
        .collect();
    PhaseBound::from_forms(equations, forms)
}

/// Observer bound `T_v` per coordinate: `as_printed`/`corrected` from (A16)/(A17),
/// `tightest`/`exact` on the direct system (module docs).
pub fn observer_bound<const N: usize>(g: &FasmdobGains<N>, k: &ProofConstants) -> PhaseBound {
    phase(
        g,
        k,
        direct_system,
        "(A10)-(A17); tightest and exact on V = sigma^2/2 (direct system)",
    )
}

/// The same four numbers on (A11)'s own system (`tightest`, `exact` of `V₃`).
pub fn observer_paper_system_bound<const N: usize>(
    g: &FasmdobGains<N>,
    k: &ProofConstants,
) -> PhaseBound {
    phase(
        g,
        k,
        paper_system,
        "(A10)-(A17) on V3 = sigma^2/2 + chi_tilde^2/(2 mu)",
    )
}

/// Direct region of `|σ|` after `T_v`: outside it one term of each form absorbs
/// `Π = |σ|χ` ((A12)–(A14) regions at their fixed point), min over forms:
/// `χ/((1−ρ_v)K_s)`, `(χ/((1−ρ_v)α_s))^{1/η}`, `(χ/((1−ρ_v)β_s))^{1/γ}`.
pub fn sigma_region<const N: usize>(g: &FasmdobGains<N>, i: usize, rho: f64, chi: f64) -> f64 {
    let w = 1.0 - rho;
    [
        chi / (w * g.k_s[i]),
        (chi / (w * g.alpha_s[i])).powf(1.0 / g.eta[i]),
        (chi / (w * g.beta_s[i])).powf(1.0 / g.gamma[i]),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

/// `Π_s` of (A10) at `|χ̃| = χ` (the steady state of (11), where `χ̂ → |σ|/k₁ ≈ 0`).
pub fn pi_s<const N: usize>(g: &FasmdobGains<N>, i: usize, chi: f64) -> f64 {
    let c = observer_coefficients(g, i);
    let half = 0.5 * chi * chi;
    half + half.powf(c.p) + half.powf(c.q) + g.k1[i] * chi * chi
}

/// (A18) as printed (μ-corrected coefficients) with `Π_s` of [`pi_s`]: the region of the
/// paper's argument on `|σ|`.
pub fn sigma_region_paper<const N: usize>(
    g: &FasmdobGains<N>,
    i: usize,
    rho: f64,
    chi: f64,
) -> f64 {
    let (kv4, kv2, kv3) = observer_coefficients(g, i).corrected();
    let pi = pi_s(g, i, chi);
    let w = 1.0 - rho;
    [
        (2.0 * pi / (kv3 * w)).sqrt(),
        2f64.sqrt() * (pi / (kv4 * w)).powf(1.0 / (g.eta[i] + 1.0)),
        2f64.sqrt() * (pi / (kv2 * w)).powf(1.0 / (g.gamma[i] + 1.0)),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}
