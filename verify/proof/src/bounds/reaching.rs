//! Reaching phase `T_m`: the arctan reaching law (18)–(19) on the NFTSM surface, (22)–(34).
//!
//! With the controller (21) (estimate entering as `−T̂`), `ṡ = −K₄s − (L₁/P)sig^{v₁}(s) −
//! (L₂/P)sig^{v₂}(s) − σ` with `σ = T̂ − T`, and `V₁ = s²/2` obeys (26):
//!
//! ```text
//! V̇₁ ≤ −K₅V₁ − Λ₁V₁^{(v₁+1)/2} − Λ₂V₁^{(v₂+1)/2} + Π,   K₅ = 2K₄,  Λₖ = (Lₖ/P̄)2^{(vₖ+1)/2}
//! ```
//!
//! where `P(s) ≤ P̄ = L₃π/2` (its value at `s = 0`, the smallest effective gains) and
//! `Π = |s||σ|`. (26) calls `Λ₁`, `Λ₂` "`L₃ᵢ`, `L₄ᵢ`", which clash with the gains of (19),
//! and (25) swaps the exponent labels: with (18)'s `v₁ < 1 < v₂`, `(v₁+1)/2` is the *low*
//! power `q` and `(v₂+1)/2` the high power `p`.
//!
//! The forms (27)–(29) move `γ₀` onto the linear, the `Λ₁` and the `Λ₂` term. Their
//! printed bounds (31)/(33) keep the linear term with the `Λ₂` power; with the signs
//! fixed that is [`Comparison::split_high_linear`] — a valid bound, and the `corrected`
//! one (Table 2: 11.984, 5.992, 5.992 s).

use super::{Comparison, FormBound, PhaseBound, ProofConstants};
use fxt_control::ArctanReachingGains;
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;

/// Coefficients of (26) for one coordinate, with `P(s)` at its largest value `L₃π/2`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReachingCoefficients {
    /// `K₅ = 2K₄` (26).
    pub k5: f64,
    /// `Λ₁ = (L₁/P̄) 2^{(v₁+1)/2}` (the paper's `L₃ᵢ` of (26)).
    pub lambda1: f64,
    /// `Λ₂ = (L₂/P̄) 2^{(v₂+1)/2}` (the paper's `L₄ᵢ` of (26)).
    pub lambda2: f64,
    /// `P̄ = L₃π/2`.
    pub p_max: f64,
    /// `(v₁+1)/2 < 1` (18) — (25) claims `> 1`.
    pub q: f64,
    /// `(v₂+1)/2 > 1` (18) — (25) claims `< 1`.
    pub p: f64,
}

/// `(Λ₁/L₁, Λ₂/L₂)`: the factors of [`ReachingCoefficients`].
pub fn reaching_factors(v1: f64, v2: f64, l3: f64) -> (f64, f64) {
    let p_max = l3 * FRAC_PI_2;
    (
        2f64.powf(0.5 * (v1 + 1.0)) / p_max,
        2f64.powf(0.5 * (v2 + 1.0)) / p_max,
    )
}

/// (26) coefficients of coordinate `i` (worst case `P = L₃π/2`).
pub fn reaching_coefficients<const N: usize>(
    g: &ArctanReachingGains<N>,
    i: usize,
) -> ReachingCoefficients {
    let (f1, f2) = reaching_factors(g.v1[i], g.v2[i], g.l3[i]);
    ReachingCoefficients {
        k5: 2.0 * g.k4[i],
        lambda1: f1 * g.l1[i],
        lambda2: f2 * g.l2[i],
        p_max: g.l3[i] * FRAC_PI_2,
        q: 0.5 * (g.v1[i] + 1.0),
        p: 0.5 * (g.v2[i] + 1.0),
    }
}

impl ReachingCoefficients {
    /// (26) before the split: `a = K₅`, `b = Λ₂`, `c = Λ₁`.
    pub fn system(&self) -> Comparison {
        Comparison {
            a: self.k5,
            b: self.lambda2,
            p: self.p,
            c: self.lambda1,
            q: self.q,
        }
    }
}

/// The three forms (27)–(29): `γ₀` on the linear, the `Λ₁` (`c`) and the `Λ₂` (`b`) term.
pub fn reaching_forms(base: &Comparison, gamma0: f64) -> [Comparison; 3] {
    [
        Comparison {
            a: gamma0 * base.a,
            ..*base
        }, // (27)/(30)
        Comparison {
            c: gamma0 * base.c,
            ..*base
        }, // (28)
        Comparison {
            b: gamma0 * base.b,
            ..*base
        }, // (29)
    ]
}

/// Printed (31)/(33): the log term pairs `K₅` with `Λ₂` and `(1−v₂)`, the power term uses
/// `Λ₁` and `(v₁−1)` — both negative for Table 2.
pub fn reaching_as_printed(c: &ReachingCoefficients, v1: f64, v2: f64, gamma0: f64) -> [f64; 3] {
    let (k5, l3p, l4p) = (c.k5, c.lambda1, c.lambda2); // the paper's L3i, L4i of (26)
    [
        2.0 / (gamma0 * k5 * (1.0 - v2)) * (1.0 + gamma0 * k5 / l4p).ln()
            + 2.0 / (l3p * (v1 - 1.0)),
        2.0 * (1.0 + k5 / l4p).ln() / (k5 * (1.0 - v2)) + 2.0 / (gamma0 * l3p * (v1 - 1.0)),
        2.0 * (1.0 + k5 / (gamma0 * l4p)).ln() / (k5 * (1.0 - v2)) + 2.0 / (l3p * (v1 - 1.0)),
    ]
}

/// Corrected (31)/(33): the printed formulas with their signs fixed, `(1−v₂) → (v₂−1)`,
/// `(v₁−1) → (1−v₁)`, the paper's pairing kept:
///
/// ```text
/// T_s1 = 2 ln(1 + γ₀K₅/Λ₂)/(γ₀K₅(v₂−1)) + 2/(Λ₁(1−v₁))
/// T_s2 = 2 ln(1 + K₅/Λ₂)/(K₅(v₂−1))     + 2/(γ₀Λ₁(1−v₁))
/// T_s3 = 2 ln(1 + K₅/(γ₀Λ₂))/(K₅(v₂−1)) + 2/(Λ₁(1−v₁))
/// ```
///
/// = `∫₀¹ dV/(cV^q) + ∫₁^∞ dV/(aV + bV^p)` of each form ([`Comparison::split_high_linear`]).
pub fn reaching_corrected(c: &ReachingCoefficients, v1: f64, v2: f64, gamma0: f64) -> [f64; 3] {
    let (k5, l1, l2) = (c.k5, c.lambda1, c.lambda2);
    [
        2.0 * (1.0 + gamma0 * k5 / l2).ln() / (gamma0 * k5 * (v2 - 1.0)) + 2.0 / (l1 * (1.0 - v1)),
        2.0 * (1.0 + k5 / l2).ln() / (k5 * (v2 - 1.0)) + 2.0 / (gamma0 * l1 * (1.0 - v1)),
        2.0 * (1.0 + k5 / (gamma0 * l2)).ln() / (k5 * (v2 - 1.0)) + 2.0 / (l1 * (1.0 - v1)),
    ]
}

/// Reaching-phase bound `T_m` (26)–(33), per coordinate.
pub fn reaching_bound<const N: usize>(
    g: &ArctanReachingGains<N>,
    k: &ProofConstants,
) -> PhaseBound {
    const LABELS: [&str; 3] = ["(27)/(30)-(31): T_s1", "(28): T_s2", "(29): T_s3"];
    let forms = (0..N)
        .map(|i| {
            let c = reaching_coefficients(g, i);
            let printed = reaching_as_printed(&c, g.v1[i], g.v2[i], k.gamma0);
            let corrected = reaching_corrected(&c, g.v1[i], g.v2[i], k.gamma0);
            let systems = reaching_forms(&c.system(), k.gamma0);
            (0..3)
                .map(|f| FormBound::new(LABELS[f], systems[f], printed[f], corrected[f]))
                .collect()
        })
        .collect();
    PhaseBound::from_forms("(22)-(33), P = L3*pi/2, K5 = 2K4", forms)
}

/// (34) at its fixed point `Π = |s|·d`: the three conditions `(1−γ₀)K₅V ≥ |s|d`,
/// `(1−γ₀)Λ₁V^{(v₁+1)/2} ≥ |s|d`, `(1−γ₀)Λ₂V^{(v₂+1)/2} ≥ |s|d` with `V = s²/2` become
/// `|s| ≥ d/(K₄(1−γ₀))`, `|s| ≥ (dP̄/(L₁(1−γ₀)))^{1/v₁}`, `|s| ≥ (dP̄/(L₂(1−γ₀)))^{1/v₂}`;
/// `|s|` decreases outside the smallest of them.
pub fn reaching_region<const N: usize>(
    g: &ArctanReachingGains<N>,
    i: usize,
    gamma0: f64,
    d: f64,
) -> [f64; 3] {
    let w = 1.0 - gamma0;
    let p_max = g.l3[i] * FRAC_PI_2;
    [
        d / (g.k4[i] * w),
        (d * p_max / (g.l1[i] * w)).powf(1.0 / g.v1[i]),
        (d * p_max / (g.l2[i] * w)).powf(1.0 / g.v2[i]),
    ]
}
