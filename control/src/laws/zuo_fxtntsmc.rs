//! Fixed-time nonsingular terminal sliding mode control (FXTNTSMC), the Case 4 baseline
//! ("FXTNTSMC \[37\]", Figs. 16–17).
//!
//! The paper does not print \[37\]'s law. We implement the standard published form of this
//! family: Z. Zuo, "Non-singular fixed-time terminal sliding mode control of non-linear
//! systems", IET Control Theory & Applications 9(4):545–552, 2015 — a double-power surface
//! made nonsingular by a C¹ piecewise replacement of the low-power term near the origin,
//! with a double-power reaching law:
//!
//! ```text
//! s = ė + α₁ sig^{r₁}(e) + β₁ ϕ(e),     r₁ = m₁/n₁ > 1,  r = p₁/q₁ ∈ (½, 1)
//! ϕ(e) = sig^{r}(e)                     if |e| ≥ μ
//!      = l₁ e + l₂ sig²(e)              if |e| < μ,   l₁ = (2−r)μ^{r−1}, l₂ = (r−1)μ^{r−2}
//! ṡ = −α₂ sig^{r₂}(s) − β₂ sig^{r₃}(s) − k sgn(s),   r₂ > 1, r₃ ∈ (0, 1)
//! ```
//!
//! (The original article was not available here; the form follows its reproductions in the
//! secondary literature. The same piecewise construction, with `Ψ ≡ 1` and `g₂ = 2`, is what
//! the paper's (14) generalises: `ϕ` is exactly `Ξ₁` with `K₁ = 0`, `K₂ = α₁`, `b₁ = r₁`,
//! `K₃ = β₁`, `g₁ = r`, `g₂ = 2`, `B₁ = 0`, `ω_e = μ`, and (after (14)) `H₁ = (2−r)μ^{r−1}`,
//! `H₂ = (r−1)μ^{r−2}` — verified by `zuo_surface_is_nftsm_special_case`.) So the law is
//! built from [`NftsmSurface`] and [`DoublePowerReachingLaw`], and the closed loop is
//! `ṡ = R(s) + T − T̂` like the NFTSMC.
//!
//! **Defaults** ([`FxtntsmcGains::paper_like`]): \[37\]'s values are not given. We reuse the
//! Table 2 numbers with a counterpart (`α₁ = K₂`, `β₁ = K₃`, `r₁ = b₁`, `r = g₁`, `μ = ω_e`;
//! `α₂ = L₂`, `r₂ = v₂`, `β₂ = L₁`, `r₃ = v₁`) and `k = 0` (an observer compensates), so the
//! comparison isolates the NFTSMC's additions (the `K₁e` term, `Ψ`, the `K₄s` term and the
//! arctan gain `1/P(s)`).

use crate::gains::{rule, GainError, GainSet, Rule};
use crate::laws::nftsm_surface::{NftsmGains, NftsmSurface};
use crate::laws::reaching_laws::{DoublePowerReachingGains, DoublePowerReachingLaw};
use crate::laws::SlidingModeLaw;

/// Parameters of the FXTNTSMC (Zuo 2015 form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FxtntsmcGains<const N: usize> {
    /// `α₁ᵢ > 0`, weight of `sig^{r₁}(e)` in `s`.
    pub alpha1: [f64; N],
    /// `β₁ᵢ > 0`, weight of `ϕ(e)` in `s`.
    pub beta1: [f64; N],
    /// `r₁ᵢ = m₁/n₁ > 1`.
    pub r1: [f64; N],
    /// `rᵢ = p₁/q₁ ∈ (½, 1)`.
    pub r: [f64; N],
    /// `μᵢ > 0`, switching threshold of `ϕ`.
    pub mu: [f64; N],
    /// `α₂ᵢ > 0`, high-power reaching gain.
    pub alpha2: [f64; N],
    /// `β₂ᵢ > 0`, low-power reaching gain.
    pub beta2: [f64; N],
    /// `r₂ᵢ = m₂/n₂ > 1`.
    pub r2: [f64; N],
    /// `r₃ᵢ = p₂/q₂ ∈ (0, 1)`.
    pub r3: [f64; N],
    /// `kᵢ ≥ 0`, discontinuous reaching gain.
    pub k_sw: [f64; N],
}

impl FxtntsmcGains<3> {
    /// Defaults derived from Table 2 (module docs).
    pub fn paper_like() -> Self {
        Self {
            alpha1: [1.0; 3],
            beta1: [1.0; 3],
            r1: [1.2; 3],
            r: [0.7; 3],
            mu: [0.05; 3],
            alpha2: [1.0, 2.0, 2.0],
            beta2: [1.0, 2.0, 2.0],
            r2: [1.2; 3],
            r3: [0.5; 3],
            k_sw: [0.0; 3],
        }
    }
}

impl<const N: usize> FxtntsmcGains<N> {
    /// The equivalent NFTSM surface gains (`K₁ = 0`, `g₂ = 2`, `B₁ = 0`).
    pub fn surface_gains(&self) -> NftsmGains<N> {
        NftsmGains {
            k1: [0.0; N],
            k2: self.alpha1,
            k3: self.beta1,
            b1: self.r1,
            g1: self.r,
            g2: [2.0; N],
            big_b1: [0.0; N],
            omega_e: self.mu,
        }
    }

    /// The reaching-law gains.
    pub fn reaching_gains(&self) -> DoublePowerReachingGains<N> {
        DoublePowerReachingGains {
            alpha2: self.alpha2,
            beta2: self.beta2,
            r2: self.r2,
            r3: self.r3,
            k_sw: self.k_sw,
        }
    }
}

impl<const N: usize> GainSet for FxtntsmcGains<N> {
    const NAME: &'static str = "FxtntsmcGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(alpha1, Advisory, "alpha1 > 0", |v| v > 0.0),
        rule!(beta1, Advisory, "beta1 > 0", |v| v > 0.0),
        rule!(r1, Fatal, "r1 >= 1 (r1|e|^(r1-1) at e = 0)", |v| v >= 1.0),
        rule!(r1, Advisory, "r1 = m1/n1 > 1", |v| v > 1.0),
        rule!(r, Advisory, "1/2 < r = p1/q1 < 1", |v| v > 0.5 && v < 1.0),
        rule!(mu, Fatal, "mu > 0", |v| v > 0.0),
        rule!(alpha2, Advisory, "alpha2 > 0", |v| v > 0.0),
        rule!(beta2, Advisory, "beta2 > 0", |v| v > 0.0),
        rule!(r2, Fatal, "r2 >= 0", |v| v >= 0.0),
        rule!(r2, Advisory, "r2 = m2/n2 > 1", |v| v > 1.0),
        rule!(r3, Fatal, "r3 >= 0", |v| v >= 0.0),
        rule!(r3, Advisory, "0 < r3 = p2/q2 < 1", |v| v > 0.0 && v < 1.0),
        rule!(k_sw, Advisory, "k_sw >= 0", |v| v >= 0.0),
    ];
}

/// The FXTNTSMC tracking law: Zuo surface + double-power reaching law.
pub type FxtntsmcLaw<const N: usize> = SlidingModeLaw<NftsmSurface<N>, DoublePowerReachingLaw<N>>;

/// Builds the FXTNTSMC law; fails only on parameters that make it undefined.
pub fn law<const N: usize>(g: &FxtntsmcGains<N>) -> Result<FxtntsmcLaw<N>, GainError> {
    g.check_defined()?;
    Ok(SlidingModeLaw::new(
        NftsmSurface::new(g.surface_gains())?,
        DoublePowerReachingLaw::new(g.reaching_gains())?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::powf;

    #[test]
    fn zuo_surface_is_nftsm_special_case() {
        let g = FxtntsmcGains::paper_like();
        assert!(g.validate().is_ok());
        let l = law(&g).unwrap();
        let xi = l.surface.xi(0);
        let (r, mu) = (0.7, 0.05);
        assert!((xi.h1 - (2.0 - r) * powf(mu, r - 1.0)).abs() < 1e-12);
        assert!((xi.h2 - (r - 1.0) * powf(mu, r - 2.0)).abs() < 1e-9);
        // ϕ(e) = l1 e + l2 sig²(e) inside.
        let e = -0.02;
        let phi = xi.h1 * e + xi.h2 * e * e.abs();
        assert!((xi.value(e) - phi).abs() < 1e-15);
        // Zuo's construction keeps the origin attracting (l1 > 0).
        assert!(l.surface.origin_slope()[0] > 0.0);
    }
}
