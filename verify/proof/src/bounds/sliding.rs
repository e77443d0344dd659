//! Sliding phase `T_e`: the NFTSM surface (13)–(16) once `|s| ≤ θ_s`, (35)–(43).
//!
//! On the surface `s = ė + F(e)`, `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`, so
//! `V₂ = e²/2` obeys `V̇₂ = −eF(e) + es ≤ −|e|F(|e|) + |e|θ_s`.
//!
//! * Case 1 (`s̃ = 0`), (38)–(39): `V̇₂ = −2K₁V₂ − 2^{(b₁+1)/2}K₂V₂^{(b₁+1)/2} −
//!   2^{(g₁+1)/2}K₃V₂^{(g₁+1)/2}`; (39) is correct as printed
//!   ([`Comparison::split_low_linear`]).
//! * Case 2 (`|e| ≥ ω_e`), (40)–(43): Lemma 1 with `η_s`; (43) prints `(1−b₁)` for
//!   `(b₁−1)`.
//!
//! **Region (42), decision.** Lemma 1 gives `|e| ≤ min((θ/(K₂(1−η_s)))^{1/b₁},
//! (θ/(K₃(1−η_s)))^{1/g₁})` — for `|e| ≥ ω_e` only, where `Ξ₁ = sig^{g₁}`; the printed
//! `min(ω_e, …)` claims `ω_e` even when the outer region is larger, and says nothing about
//! the inside. FXT instead:
//!
//! 1. keeps every decay term ("tight" Lemma 1: outside the set where
//!    `(1−η_s)(K₁x + K₂x^{b₁} + K₃x^{g₁}) ≤ θ` the decay `η_s(…)` holds and (43) follows),
//!    which gives the outer region `r_out`;
//! 2. if `r_out ≥ ω_e` the region is `r_out`; otherwise `|e|` enters `|e| ≤ ω_e` within
//!    `T_e` and, inside, the exact `F` (inner branch `Ξ₁ = H₁e + H₂Ψ(e)sig^{g₂}(e)`)
//!    decides: the region is `sup{x ≤ ω_e : (1−η_s)F(x) ≤ θ}` and reaching a target
//!    `ε < ω_e` takes the extra `∫_ε^{ω_e} dx/(η_s F(x))` ([`SlidingRegion`]).
//!
//! Synthesised gain sets put `ω_e` at the accuracy target, so that step 2 never adds time.

use super::quadrature;
use super::{Comparison, FormBound, PhaseBound, ProofConstants};
use fxt_control::{NftsmGains, NftsmSurface};
use serde::Serialize;

/// `(2^{(b₁+1)/2}, 2^{(g₁+1)/2})`: (38)'s factors on `K₂`, `K₃`.
pub fn sliding_factors(b1: f64, g1: f64) -> (f64, f64) {
    (2f64.powf(0.5 * (b1 + 1.0)), 2f64.powf(0.5 * (g1 + 1.0)))
}

/// (38): `V̇₂ = −2K₁V − 2^{(b₁+1)/2}K₂V^{(b₁+1)/2} − 2^{(g₁+1)/2}K₃V^{(g₁+1)/2}` (Case 1, `s̃ = 0`).
pub fn sliding_e1_system(k1: f64, k2: f64, k3: f64, b1: f64, g1: f64) -> Comparison {
    let (fb, fg) = sliding_factors(b1, g1);
    Comparison {
        a: 2.0 * k1,
        b: fb * k2,
        p: 0.5 * (b1 + 1.0),
        c: fg * k3,
        q: 0.5 * (g1 + 1.0),
    }
}

/// (41) with Lemma 1's `η_s`: `V̇₂ ≤ −η_s(2^{(b₁+1)/2}K₂V^{(b₁+1)/2} + 2^{(g₁+1)/2}K₃V^{(g₁+1)/2})`
/// (Case 2; the `−2K₁V` term is dropped in (41)).
pub fn sliding_e2_system(k2: f64, k3: f64, b1: f64, g1: f64, eta_s: f64) -> Comparison {
    sliding_e1_system(0.0, k2, k3, b1, g1).scaled(eta_s)
}

/// (39) as printed — which is correct:
/// `T_e1 = 2 ln(1 + 2K₁/(2^{(g₁+1)/2}K₃))/(2K₁(1−g₁)) + 2/(2^{(b₁+1)/2}K₂(b₁−1))`.
pub fn sliding_e1_printed(k1: f64, k2: f64, k3: f64, b1: f64, g1: f64) -> f64 {
    let (fb, fg) = sliding_factors(b1, g1);
    2.0 / (2.0 * k1 * (1.0 - g1)) * (1.0 + 2.0 * k1 / (fg * k3)).ln() + 2.0 / (fb * k2 * (b1 - 1.0))
}

/// (43) as printed: `2/(2^{(b₁+1)/2}K₂η_s(1−b₁)) + 2/(2^{(g₁+1)/2}K₃η_s(1−g₁))`.
pub fn sliding_e2_printed(k2: f64, k3: f64, b1: f64, g1: f64, eta_s: f64) -> f64 {
    let (fb, fg) = sliding_factors(b1, g1);
    2.0 / (fb * k2 * eta_s * (1.0 - b1)) + 2.0 / (fg * k3 * eta_s * (1.0 - g1))
}

/// (43) corrected (Lemma 1 (3) corrected, `(1−b₁) → (b₁−1)`):
/// `2/(2^{(b₁+1)/2}K₂η_s(b₁−1)) + 2/(2^{(g₁+1)/2}K₃η_s(1−g₁))`.
pub fn sliding_e2_corrected(k2: f64, k3: f64, b1: f64, g1: f64, eta_s: f64) -> f64 {
    let (fb, fg) = sliding_factors(b1, g1);
    2.0 / (fb * k2 * eta_s * (b1 - 1.0)) + 2.0 / (fg * k3 * eta_s * (1.0 - g1))
}

/// Sliding-phase bound `T_e1` (38)–(39), per coordinate.
pub fn sliding_e1_bound<const N: usize>(g: &NftsmGains<N>) -> PhaseBound {
    let forms = (0..N)
        .map(|i| {
            let (k1, k2, k3, b1, g1) = (g.k1[i], g.k2[i], g.k3[i], g.b1[i], g.g1[i]);
            let printed = sliding_e1_printed(k1, k2, k3, b1, g1);
            let sys = sliding_e1_system(k1, k2, k3, b1, g1);
            vec![FormBound::new("(38)-(39): T_e1", sys, printed, printed)]
        })
        .collect();
    PhaseBound::from_forms("(35)-(39), Case 1", forms)
}

/// Sliding-phase bound `T_e2` (41)–(43), per coordinate.
pub fn sliding_e2_bound<const N: usize>(g: &NftsmGains<N>, k: &ProofConstants) -> PhaseBound {
    let forms = (0..N)
        .map(|i| {
            let (k2, k3, b1, g1) = (g.k2[i], g.k3[i], g.b1[i], g.g1[i]);
            vec![FormBound::new(
                "(41)-(43): T_e2",
                sliding_e2_system(k2, k3, b1, g1, k.eta_s),
                sliding_e2_printed(k2, k3, b1, g1, k.eta_s),
                sliding_e2_corrected(k2, k3, b1, g1, k.eta_s),
            )]
        })
        .collect();
    PhaseBound::from_forms("(40)-(43), Case 2, Lemma 1 with eta_s", forms)
}

/// (42) as printed, at its fixed point (`|e|θ` on the right-hand side):
/// `min(ω_e, (θ/(K₂(1−η_s)))^{1/b₁}, (θ/(K₃(1−η_s)))^{1/g₁})`.
pub fn region_printed<const N: usize>(g: &NftsmGains<N>, i: usize, eta_s: f64, theta: f64) -> f64 {
    let w = 1.0 - eta_s;
    g.omega_e[i]
        .min((theta / (g.k2[i] * w)).powf(1.0 / g.b1[i]))
        .min((theta / (g.k3[i] * w)).powf(1.0 / g.g1[i]))
}

/// The sliding phase's region and inner time for one coordinate (module docs, decision).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SlidingRegion {
    /// Root of `(1−η_s)(K₁x + K₂x^{b₁} + K₃x^{g₁}) = θ` (outer branch, every term kept).
    pub outer: f64,
    /// The region `ē` that `|e|` enters and keeps: `outer` if `≥ ω_e`, else the inner
    /// analysis's `sup{x ≤ ω_e : (1−η_s)F(x) ≤ θ}`.
    pub region: f64,
}

/// `F(x)` of the surface (exact piecewise `Ξ₁`), `x ≥ 0`.
fn position_part<const N: usize>(s: &NftsmSurface<N>, i: usize, x: f64) -> f64 {
    s.position_part(i, x)
}

/// Root of an increasing `h` on `(0, ∞)` by bisection in `ln x` (0 if `h > 0`
/// everywhere it is evaluated, `∞` if `h < 0`).
pub(crate) fn increasing_root(h: impl Fn(f64) -> f64) -> f64 {
    let (mut a, mut b) = (-700.0f64, 700.0f64);
    if h(a.exp()) > 0.0 {
        return 0.0;
    }
    if h(b.exp()) < 0.0 {
        return f64::INFINITY;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if h(m.exp()) <= 0.0 {
            a = m
        } else {
            b = m
        }
    }
    b.exp()
}

/// Largest root of the increasing-at-the-end function `h` on `(lo, hi]` where `h ≤ 0`,
/// found on a geometric grid from `hi` down, then by bisection (`lo` if none).
fn last_crossing(h: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    if h(hi) <= 0.0 {
        return hi;
    }
    const STEPS: usize = 400;
    let ratio = (lo / hi).powf(1.0 / STEPS as f64);
    let mut above = hi;
    for k in 1..=STEPS {
        let x = hi * ratio.powi(k as i32);
        if h(x) <= 0.0 {
            let (mut a, mut b) = (x, above);
            for _ in 0..100 {
                let m = (a * b).sqrt();
                if h(m) <= 0.0 {
                    a = m
                } else {
                    b = m
                }
            }
            return b;
        }
        above = x;
    }
    lo
}

/// [`SlidingRegion`] of coordinate `i` for `|s| ≤ theta` (`None` if the surface gains
/// are undefined, e.g. `ω_e ≤ 0`).
pub fn sliding_region<const N: usize>(
    g: &NftsmGains<N>,
    i: usize,
    eta_s: f64,
    theta: f64,
) -> Option<SlidingRegion> {
    let w = 1.0 - eta_s;
    let f_out = |x: f64| g.k1[i] * x + g.k2[i] * x.powf(g.b1[i]) + g.k3[i] * x.powf(g.g1[i]);
    let outer = increasing_root(|x| w * f_out(x) - theta);
    let omega = g.omega_e[i];
    if outer >= omega {
        return Some(SlidingRegion {
            outer,
            region: outer,
        });
    }
    let s = NftsmSurface::new(*g).ok()?;
    let region = last_crossing(
        |x| w * position_part(&s, i, x) - theta,
        omega * 1e-12,
        omega,
    );
    Some(SlidingRegion { outer, region })
}

/// `∫_ε^{ω_e} dx/(η_s F(x))`: the time from `|e| = ω_e` to `|e| = ε` inside the inner
/// branch (0 for `ε ≥ ω_e`; `∞` if `F` is not positive on `[ε, ω_e]`).
pub fn inner_time<const N: usize>(g: &NftsmGains<N>, i: usize, eta_s: f64, eps: f64) -> f64 {
    let omega = g.omega_e[i];
    if eps >= omega {
        return 0.0;
    }
    let Ok(s) = NftsmSurface::new(*g) else {
        return f64::NAN;
    };
    // x = eˡ: ∫ dx/F = ∫ eˡ dl / F(eˡ); F is smooth on the inner branch.
    let f = |l: f64| {
        let x = l.exp();
        let fx = position_part(&s, i, x);
        if fx > 0.0 {
            x / (eta_s * fx)
        } else {
            f64::INFINITY
        }
    };
    let (lo, hi) = (eps.ln(), omega.ln());
    let n = ((hi - lo) * 4.0).ceil().clamp(1.0, 400.0) as usize;
    let breaks: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    quadrature::adaptive(&f, &breaks, 1e-10)
}
