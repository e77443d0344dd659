//! Nonsingular fixed-time terminal sliding mode (NFTSM) surface, paper (13)–(16).
//!
//! ```text
//! s = ė + K₁e + K₂ sig^{b₁}(e) + K₃ Ξ₁(e)                                   (13)
//!
//! Ξ₁ᵢ(eᵢ) = sig^{g₁ᵢ}(eᵢ)                          if |eᵢ| ≥ ω_eᵢ           (14)
//!         = H₁ᵢ eᵢ + H₂ᵢ Ψᵢ(eᵢ) sig^{g₂ᵢ}(eᵢ)      if |eᵢ| < ω_eᵢ
//! Ψᵢ(e) = 1 + B₁ᵢ cos(π e / (2 ω_eᵢ))
//! H₁ᵢ = (g₂ − πB₁/2 − g₁) ω_e^{g₁−1} / (g₂ − πB₁/2 − 1)
//! H₂ᵢ = (g₁ − 1) ω_e^{g₁−g₂} / (g₂ − πB₁/2 − 1)
//!
//! dΞ₁ᵢ/de = g₁|e|^{g₁−1}                          if |e| ≥ ω_e             (15)
//!         = H₁ + H₂ f_g(e)                         if |e| < ω_e
//! f_g(e) = Ψ g₂|e|^{g₂−1} − B₁ (π/(2ω_e)) sin(πe/(2ω_e)) |e|^{g₂} sgn(e)    (16)
//! ```
//!
//! The paper writes `ω` for both the FASMDOB gain (8) and this threshold; here the threshold
//! is `ω_e` ([`NftsmGains::omega_e`]).
//!
//! **H₁, H₂ are correct as printed.** With `c = g₂ − πB₁/2` (note `Ψ(ω_e) = 1`,
//! `Ψ'(ω_e) = −πB₁/(2ω_e)`), the two conditions `Ξ(ω_e⁻) = ω_e^{g₁}` and
//! `Ξ'(ω_e⁻) = g₁ω_e^{g₁−1}` read `H₁ + H₂ω_e^{g₂−1} = ω_e^{g₁−1}` and
//! `H₁ + cH₂ω_e^{g₂−1} = g₁ω_e^{g₁−1}`, whose solution is exactly the printed pair; the
//! odd symmetry gives the same at `−ω_e`. Tests: `xi_and_slope_continuous_at_threshold`
//! (Table 2 and random gains).
//!
//! **Decision "the condition s̃ = 0 in (14)".** (14) selects `sig^{g₁}(e)` also when
//! `s̃ = 0` (`s̃ = ė + K₁e + K₂sig^{b₁}(e) + K₃sig^{g₁}(e)`), a device from conventional NTSM
//! proofs (on `s̃ = 0`, `|e|^{g₁−1}ė ∝ |e|^{2g₁−1}` stays bounded because `g₁ > ½`). It is
//! *not* implemented: the branch is chosen by `|eᵢ| ≥ ω_eᵢ` alone. Reasons: `s̃` is a continuous
//! quantity that is never exactly `0.0` in floating point, so the literal rule already
//! *is* the threshold rule except on a measure-zero set; a tolerance band `|s̃| ≤ ε` would
//! switch `Ξ` between two different functions inside `|e| < ω_e`, making `s` itself jump
//! (the very discontinuity the piecewise construction exists to avoid) and reintroducing
//! `g₁|e|^{g₁−1}ė → ∞·ė` near `e = 0` whenever `ė` is not exactly on `s̃ = 0`; and Case 1 of
//! the proof ((36)–(39)) only describes the ideal sliding motion, it adds no control action.
//! Test: `branch_is_chosen_by_threshold_only`.
//!
//! **Derivative of the surface.** `ṡ = ë + D(e, ė)` with
//! `D = K₁ė + K₂ b₁|e|^{b₁−1} ė + K₃ Ξ₁'(e) ė` — note the factor `b₁` (from
//! `d/dt sig^{b₁}(e) = b₁|e|^{b₁−1}ė`), which (17), (21) and (23) drop, and the `K₁ė` term,
//! which the first line of (23) drops. See [`crate::laws::reaching_laws`] for the torque.
//!
//! **Finding: Table 2 makes the origin of the sliding motion unstable.** Table 2 has
//! `B₁ = 0.3 > 2(g₂−1)/π ≈ 0.191`, i.e. `c < 1`; with `g₁ = 0.7 < c = 0.829` this gives
//! `H₁ ≈ −1.85 < 0` (and `H₂ ≈ 10.6`). On `s = 0` the error obeys `ė = −F(e)` with
//! `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`, whose slope at the origin is
//! `K₁ + K₃H₁ ≈ −0.85 < 0` ([`NftsmSurface::origin_slope`]): `e = 0` is repelling and the
//! sliding motion settles at the nonzero roots `±e*` of `F`, `e* ≈ 5.10·10⁻⁵` rad
//! ([`NftsmSurface::sliding_equilibrium`]) — the size
//! of the "average tracking errors" the paper reports (5.59·10⁻⁵, 5.63·10⁻⁵, 6.44·10⁻⁵).
//! The bound `B₁ < 2(g₂−1)/π` (i.e. `c > 1`) guarantees `H₁ > 0`, `H₂ < 0`. The law is
//! implemented as printed (so Table 2 reproduces the paper); [`NftsmGains::checks`] flags
//! the violation. Test: `table2_sliding_motion_has_spurious_equilibrium`.

use crate::controller::Diagnostics;
use crate::gains::{rule, GainCheck, GainError, GainSet, Rule, Severity};
use crate::laws::SlidingSurface;
use crate::math::{powf, sgn, sig, sin_cos, PowBase};
use core::f64::consts::{FRAC_PI_2, PI};

/// Gains of the NFTSM surface (13)–(16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NftsmGains<const N: usize> {
    /// `K₁ = diag(K₁ᵢ)`, linear term of (13); `K₁ᵢ > 0`.
    pub k1: [f64; N],
    /// `K₂ = diag(K₂ᵢ)`, weight of `sig^{b₁}(e)` in (13); `K₂ᵢ > 0`.
    pub k2: [f64; N],
    /// `K₃ = diag(K₃ᵢ)`, weight of `Ξ₁(e)` in (13); `K₃ᵢ > 0`.
    pub k3: [f64; N],
    /// `b₁ᵢ > 1`, exponent of the fast (far-from-origin) term of (13).
    pub b1: [f64; N],
    /// `g₁ᵢ ∈ (0.5, 1)`, terminal exponent of `Ξ₁` outside `|e| < ω_e` (14).
    pub g1: [f64; N],
    /// `g₂ᵢ ∈ (1, 2)`, exponent of the inner polynomial branch of (14).
    pub g2: [f64; N],
    /// `B₁ᵢ ∈ [0, 2(g₂ᵢ−1)/π)`, amplitude of `Ψᵢ = 1 + B₁ᵢcos(πeᵢ/(2ω_eᵢ))` (14).
    pub big_b1: [f64; N],
    /// `ω_eᵢ > 0`, switching threshold of (14) (printed `ωᵢ`; Table 2 "ω₁,ω₂,ω₃ = 0.05").
    pub omega_e: [f64; N],
}

impl NftsmGains<3> {
    /// Table 2: `K₁ = K₂ = K₃ = I`, `b₁ = 1.2`, `g₁ = 0.7`, `g₂ = 1.3`, `B₁ = 0.3`, `ω_e = 0.05`.
    /// (`B₁` violates the paper's own bound `B₁ < 2(g₂−1)/π ≈ 0.191`; see module docs.)
    pub fn paper_table2() -> Self {
        Self {
            k1: [1.0; 3],
            k2: [1.0; 3],
            k3: [1.0; 3],
            b1: [1.2; 3],
            g1: [0.7; 3],
            g2: [1.3; 3],
            big_b1: [0.3; 3],
            omega_e: [0.05; 3],
        }
    }
}

impl<const N: usize> GainSet for NftsmGains<N> {
    const NAME: &'static str = "NftsmGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(k1, Advisory, "K1 > 0 (after (13))", |v| v > 0.0),
        rule!(k2, Advisory, "K2 > 0 (after (13))", |v| v > 0.0),
        rule!(k3, Advisory, "K3 > 0 (after (13))", |v| v > 0.0),
        rule!(
            b1,
            Fatal,
            "b1 >= 1 (b1 < 1 makes b1|e|^(b1-1) infinite at e = 0)",
            |v| v >= 1.0
        ),
        rule!(b1, Advisory, "b1 > 1 (after (13))", |v| v > 1.0),
        rule!(g1, Advisory, "0.5 < g1 < 1 (after (14))", |v| v > 0.5
            && v < 1.0),
        rule!(
            g2,
            Fatal,
            "g2 >= 1 (g2 < 1 makes |e|^(g2-1) infinite at e = 0)",
            |v| v >= 1.0
        ),
        rule!(g2, Advisory, "1 < g2 < 2 (after (14))", |v| v > 1.0
            && v < 2.0),
        rule!(
            big_b1,
            Fatal,
            "g2 - pi*B1/2 != 1 (denominator of H1, H2 after (14))",
            |g, i| g.g2[i] - FRAC_PI_2 * g.big_b1[i] - 1.0 != 0.0
        ),
        rule!(
            big_b1,
            Advisory,
            "0 <= B1 < 2(g2-1)/pi (after (14))",
            |g, i| g.big_b1[i] >= 0.0 && g.big_b1[i] < 2.0 * (g.g2[i] - 1.0) / PI
        ),
        rule!(omega_e, Fatal, "omega_e > 0 (threshold of (14))", |v| v
            > 0.0),
    ];
}

impl<const N: usize> NftsmGains<N> {
    /// `dF/de` at `e = 0` for `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)` (the ideal sliding motion
    /// `ė = −F(e)` on `s = 0`): `K₁ + K₃H₁` (plus `K₂` if `b₁ = 1`). See
    /// [`NftsmSurface::origin_slope`].
    pub fn origin_slope(&self) -> [f64; N] {
        core::array::from_fn(|i| {
            let (h1, _) = h1_h2(self.g1[i], self.g2[i], self.big_b1[i], self.omega_e[i]);
            let k2_term = if self.b1[i] == 1.0 { self.k2[i] } else { 0.0 };
            self.k1[i] + k2_term + self.k3[i] * h1
        })
    }

    /// Conditions that follow from the paper's but are not among its stated ranges (so they
    /// are not in [`GainSet::RULES`], whose Table 2 verdict the paper's ranges fix):
    /// `K₁ + K₃H₁ > 0` for every coordinate — the slope of the sliding motion at `e = 0`
    /// inside `|e| < ω_e` ([`Self::origin_slope`]). It holds whenever `B₁ < 2(g₂−1)/π`
    /// (then `H₁ > 0`); Table 2 fails it (`1 + H₁ ≈ −0.85`). Field name `"k1+k3*h1"`.
    pub fn derived_checks(&self) -> impl Iterator<Item = GainCheck> + '_ {
        let slope = self.origin_slope();
        (0..N).map(move |i| {
            let value = slope[i];
            GainCheck {
                gains: <Self as GainSet>::NAME,
                field: "k1+k3*h1",
                index: i,
                value,
                requirement: "K1 + K3*H1 > 0 (e = 0 attracting on s = 0 inside |e| < omega_e; follows from B1 < 2(g2-1)/pi)",
                severity: if value.is_finite() {
                    Severity::Advisory
                } else {
                    Severity::Fatal
                },
                ok: value > 0.0,
            }
        })
    }
}

/// Lower end of the bracket of [`NftsmSurface::sliding_equilibrium`], as a fraction of `ω_e`.
pub const E_STAR_BRACKET_LOW: f64 = 1e-12;

/// Bisection steps of [`NftsmSurface::sliding_equilibrium`]: the bracket is at most `ω_e`
/// wide and floats near a root `r ≥ 10⁻¹²·ω_e` are at least `2⁻⁹²·ω_e` apart, so 200 halvings
/// always end at two adjacent floats.
pub const E_STAR_BISECTION_STEPS: usize = 200;

/// `(H₁, H₂)` of (14), as printed after (14) (they are the continuity solution; module docs).
pub fn h1_h2(g1: f64, g2: f64, big_b1: f64, omega_e: f64) -> (f64, f64) {
    let den = g2 - FRAC_PI_2 * big_b1 - 1.0;
    let h1 = (g2 - FRAC_PI_2 * big_b1 - g1) * powf(omega_e, g1 - 1.0) / den;
    let h2 = (g1 - 1.0) * powf(omega_e, g1 - g2) / den;
    (h1, h2)
}

/// One coordinate of the piecewise function `Ξ₁ᵢ` (14) with its constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xi {
    /// `g₁ᵢ`.
    pub g1: f64,
    /// `g₂ᵢ`.
    pub g2: f64,
    /// `B₁ᵢ`.
    pub big_b1: f64,
    /// `ω_eᵢ`.
    pub omega_e: f64,
    /// `H₁ᵢ`.
    pub h1: f64,
    /// `H₂ᵢ`.
    pub h2: f64,
}

impl Xi {
    /// Builds `Ξ₁ᵢ` with `H₁`, `H₂` from [`h1_h2`].
    pub fn new(g1: f64, g2: f64, big_b1: f64, omega_e: f64) -> Self {
        let (h1, h2) = h1_h2(g1, g2, big_b1, omega_e);
        Self {
            g1,
            g2,
            big_b1,
            omega_e,
            h1,
            h2,
        }
    }

    /// Branch rule of (14) in discrete time: inner iff `|e| < ω_e` (module docs).
    #[inline]
    pub fn is_inner(&self, e: f64) -> bool {
        e.abs() < self.omega_e
    }

    /// `(Ξ₁ᵢ(e), dΞ₁ᵢ/de)`, (14)–(16). `Ξ̇ = (dΞ/de)·ė` (15).
    #[inline]
    pub fn value_and_slope(&self, e: f64) -> (f64, f64) {
        self.value_and_slope_with(e, &PowBase::new(e.abs()))
    }

    /// [`Self::value_and_slope`] with `|e|` prepared for powers (shared with the
    /// `sig^{b₁}` term of (13), see [`PowBase`]).
    #[inline]
    pub fn value_and_slope_with(&self, e: f64, abs_e: &PowBase) -> (f64, f64) {
        if self.is_inner(e) {
            self.inner_branch_with(e, abs_e.pow(self.g2 - 1.0))
        } else {
            let p = abs_e.pow(self.g1 - 1.0); // |e|^{g₁−1}
            (p * e, self.g1 * p)
        }
    }

    /// Outer branch of (14)/(15): `(sig^{g₁}(e), g₁|e|^{g₁−1})` (singular at `e = 0`; only
    /// used for `|e| ≥ ω_e > 0`).
    #[inline]
    pub fn outer_branch(&self, e: f64) -> (f64, f64) {
        let p = powf(e.abs(), self.g1 - 1.0); // |e|^{g₁−1}
        (p * e, self.g1 * p)
    }

    /// Inner branch of (14)/(15)–(16): `(H₁e + H₂Ψ sig^{g₂}(e), H₁ + H₂ f_g(e))`.
    #[inline]
    pub fn inner_branch(&self, e: f64) -> (f64, f64) {
        self.inner_branch_with(e, powf(e.abs(), self.g2 - 1.0))
    }

    /// [`Self::inner_branch`] given `p = |e|^{g₂−1}`.
    #[inline]
    fn inner_branch_with(&self, e: f64, p: f64) -> (f64, f64) {
        let w = FRAC_PI_2 / self.omega_e; // π/(2ω_e)
        let (sn, cs) = sin_cos(w * e);
        let psi = 1.0 + self.big_b1 * cs; // Ψ(e)
        let sig_g2 = p * e; // |e|^{g₂} sgn(e)
        let f_g = psi * self.g2 * p - self.big_b1 * w * sn * sig_g2; // (16)
        (
            self.h1 * e + self.h2 * psi * sig_g2,
            self.h1 + self.h2 * f_g,
        )
    }

    /// `Ξ₁ᵢ(e)` (14).
    pub fn value(&self, e: f64) -> f64 {
        self.value_and_slope(e).0
    }

    /// `dΞ₁ᵢ/de` ((15) divided by `ė`).
    pub fn slope(&self, e: f64) -> f64 {
        self.value_and_slope(e).1
    }
}

/// The NFTSM surface (13)–(16), with `H₁`, `H₂` precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NftsmSurface<const N: usize> {
    gains: NftsmGains<N>,
    xi: [Xi; N],
}

/// `s`, its drift and the parts of (13) for one coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NftsmPoint {
    /// `sᵢ` (13).
    pub s: f64,
    /// `Dᵢ = K₁ė + K₂b₁|e|^{b₁−1}ė + K₃Ξ̇₁` so that `ṡᵢ = ëᵢ + Dᵢ`.
    pub drift: f64,
    /// `Ξ₁ᵢ(eᵢ)` (14).
    pub xi: f64,
    /// `Ξ̇₁ᵢ` (15).
    pub xi_dot: f64,
    /// Whether the inner branch of (14) is active.
    pub inner: bool,
}

impl<const N: usize> NftsmSurface<N> {
    /// Builds the surface; fails only on gains that make it undefined
    /// ([`GainSet::check_defined`]; the paper's ranges are advisory, see [`GainSet::checks`]).
    pub fn new(gains: NftsmGains<N>) -> Result<Self, GainError> {
        gains.check_defined()?;
        let xi = core::array::from_fn(|i| {
            Xi::new(gains.g1[i], gains.g2[i], gains.big_b1[i], gains.omega_e[i])
        });
        for (i, x) in xi.iter().enumerate() {
            for (field, value) in [("h1", x.h1), ("h2", x.h2)] {
                if !value.is_finite() {
                    return Err(GainError {
                        gains: NftsmGains::<N>::NAME,
                        field,
                        index: i,
                        value,
                        requirement: "finite H1, H2 (after (14))",
                        severity: Severity::Fatal,
                    });
                }
            }
        }
        Ok(Self { gains, xi })
    }

    /// The gains.
    pub fn gains(&self) -> &NftsmGains<N> {
        &self.gains
    }

    /// `Ξ₁ᵢ` of coordinate `i` (with its `H₁ᵢ`, `H₂ᵢ`).
    pub fn xi(&self, i: usize) -> &Xi {
        &self.xi[i]
    }

    /// `dF/de` at `e = 0` for `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`, the right-hand side of
    /// the ideal sliding motion `ė = −F(e)`: `K₁ + K₃H₁` (plus `K₂` if `b₁ = 1`). Negative
    /// means the origin of the sliding motion is unstable (Table 2; module docs).
    pub fn origin_slope(&self) -> [f64; N] {
        self.gains.origin_slope()
    }

    /// `F(e)` of coordinate `i`: `s = ė + F(e)`.
    pub fn position_part(&self, i: usize, e: f64) -> f64 {
        let g = &self.gains;
        g.k1[i] * e + g.k2[i] * sig(e, g.b1[i]) + g.k3[i] * self.xi[i].value(e)
    }

    /// Surface and drift of coordinate `i`.
    #[inline]
    pub fn point(&self, i: usize, e: f64, ed: f64) -> NftsmPoint {
        let g = &self.gains;
        let abs_e = PowBase::new(e.abs()); // one logarithm for both powers
        let pb = abs_e.pow(g.b1[i] - 1.0); // |e|^{b₁−1}; 0 at e = 0 for b₁ > 1
        let sig_b1 = pb * e; // sig^{b₁}(e)
        let (xi, xi_slope) = self.xi[i].value_and_slope_with(e, &abs_e);
        let xi_dot = xi_slope * ed; // (15)
        NftsmPoint {
            s: ed + g.k1[i] * e + g.k2[i] * sig_b1 + g.k3[i] * xi,
            // Includes the factor b₁ that (17)/(21)/(23) drop and the K₁ė that (23) drops.
            drift: g.k1[i] * ed + g.k2[i] * g.b1[i] * pb * ed + g.k3[i] * xi_dot,
            xi,
            xi_dot,
            inner: self.xi[i].is_inner(e),
        }
    }

    /// `e*` of coordinate `i`: the positive equilibrium of the ideal sliding motion, where
    /// the error settles instead of at `0` when the origin is repelling (module docs,
    /// "Finding"); `None` when there is none to find.
    ///
    /// On `s = 0` (13) the error obeys `ė = −F(e)` with
    /// `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)` ([`Self::position_part`]; the sliding motion of
    /// Case 1 of the paper's proof, (36)–(39)). The paper has no symbol for its root: `e*` is
    /// FXT's name for the root of `F` in `(0, ω_e)` that `e` settles at when
    /// `F'(0) = K₁ + K₃H₁ < 0` ([`Self::origin_slope`]). Table 2 gives
    /// `e* ≈ 5.10·10⁻⁵` rad on every coordinate.
    ///
    /// Method: bisection on the bracket `[ω_e·10⁻¹², ω_e]` for [`E_STAR_BISECTION_STEPS`]
    /// steps, keeping `F(lo) < 0 ≤ F(hi)`; the midpoint of the final bracket is returned.
    /// The bracket ends where the inner branch of (14) ends: outside `|e| < ω_e`, `Ξ₁ = sig^{g₁}`
    /// and `F > 0` for positive gains, so the root is inside. Its lower end is relative to
    /// `ω_e` so that the search does not depend on the units, and small enough
    /// (`10⁻¹²·ω_e`) that below it the error is zero for any purpose, while `F` is still
    /// evaluated on normal numbers. The bisection ends at two adjacent floats with
    /// `F(lo) < 0 ≤ F(hi)`, so a different lower end gives the same result unless rounding
    /// makes `F` change sign more than once near the root (not the case for Table 2, test
    /// `sliding_equilibrium_is_a_sign_change_of_f`).
    ///
    /// Returns
    /// * `None` if the origin is not repelling (`K₁ + K₃H₁ ≥ 0`, or not finite) or
    ///   `F(ω_e) ≤ 0` (no sign change in the bracket; possible only with gains outside the
    ///   paper's ranges);
    /// * `Some(ω_e·10⁻¹²)` if `F(ω_e·10⁻¹²) ≥ 0` already: the root is below the bracket
    ///   (possible when `b₁` is close to 1, where `K₂|e|^{b₁}` overtakes the negative slope
    ///   only at tiny `|e|`), and the lower end is an upper bound on it;
    /// * the root otherwise.
    pub fn sliding_equilibrium(&self, i: usize) -> Option<f64> {
        let omega_e = self.gains.omega_e[i];
        let f = |e: f64| self.position_part(i, e);
        if !(self.origin_slope()[i] < 0.0 && f(omega_e) > 0.0) {
            return None;
        }
        let (mut lo, mut hi) = (omega_e * E_STAR_BRACKET_LOW, omega_e);
        if f(lo) >= 0.0 {
            return Some(lo);
        }
        for _ in 0..E_STAR_BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// Conventional surface `s̃ᵢ = ė + K₁e + K₂sig^{b₁}(e) + K₃sig^{g₁}(e)` (after (14)).
    pub fn s_tilde(&self, i: usize, e: f64, ed: f64) -> f64 {
        let g = &self.gains;
        ed + g.k1[i] * e + g.k2[i] * sig(e, g.b1[i]) + g.k3[i] * powf(e.abs(), g.g1[i]) * sgn(e)
    }
}

impl<const N: usize> SlidingSurface<N> for NftsmSurface<N> {
    #[inline]
    fn evaluate(&self, e: &[f64; N], ed: &[f64; N]) -> ([f64; N], [f64; N]) {
        let mut s = [0.0; N];
        let mut d = [0.0; N];
        for i in 0..N {
            let p = self.point(i, e[i], ed[i]);
            s[i] = p.s;
            d[i] = p.drift;
        }
        (s, d)
    }

    fn diagnose(&self, e: &[f64; N], ed: &[f64; N], d: &mut Diagnostics<N>) {
        d.s = Some(self.evaluate(e, ed).0);
        d.s_tilde = Some(core::array::from_fn(|i| self.s_tilde(i, e[i], ed[i])));
        d.inner_branch = Some(core::array::from_fn(|i| self.xi[i].is_inner(e[i])));
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;
    use std::vec::Vec;

    fn table2_xi() -> Xi {
        Xi::new(0.7, 1.3, 0.3, 0.05)
    }

    /// Relative mismatch of value and slope of the two branches at exactly `±ω_e`.
    fn branch_mismatch(x: &Xi) -> (f64, f64) {
        let mut worst = (0.0f64, 0.0f64);
        for sign in [1.0, -1.0] {
            let e = sign * x.omega_e;
            let (vo, so) = x.outer_branch(e);
            let (vi, si) = x.inner_branch(e);
            worst.0 = worst.0.max((vo - vi).abs() / vo.abs());
            worst.1 = worst.1.max((so - si).abs() / so.abs());
        }
        worst
    }

    #[test]
    fn xi_and_slope_continuous_at_threshold() {
        let (dv, ds) = branch_mismatch(&table2_xi());
        assert!(dv < 1e-13, "value jump {dv}");
        assert!(ds < 1e-13, "slope jump {ds}");
        // And through the public function, just inside / outside.
        let x = table2_xi();
        for sign in [1.0, -1.0] {
            let e = sign * x.omega_e;
            let (a, b) = (e * (1.0 - 1e-12), e * (1.0 + 1e-12));
            assert!(x.is_inner(a) && !x.is_inner(b));
            assert!((x.value(a) - x.value(b)).abs() < 1e-12);
            assert!((x.slope(a) - x.slope(b)).abs() < 1e-9);
        }
    }

    proptest! {
        #[test]
        fn xi_continuous_for_random_gains(
            g1 in 0.51f64..0.99, g2 in 1.01f64..1.99, b in 0.0f64..1.0, w in 0.001f64..2.0
        ) {
            // Keep away from the singular denominator g2 − πB/2 = 1.
            prop_assume!((g2 - FRAC_PI_2 * b - 1.0).abs() > 1e-3);
            let (dv, ds) = branch_mismatch(&Xi::new(g1, g2, b, w));
            prop_assert!(dv < 1e-10, "value jump {}", dv);
            prop_assert!(ds < 1e-10, "slope jump {}", ds);
        }
    }

    #[test]
    fn printed_h1_h2_match_derived_continuity_solution() {
        // Solve the 2×2 continuity system directly and compare with the printed formulas.
        for &(g1, g2, b, w) in &[
            (0.7, 1.3, 0.3, 0.05),
            (0.6, 1.8, 0.1, 0.2),
            (0.9, 1.5, 0.0, 1.0),
        ] {
            let c = g2 - FRAC_PI_2 * b;
            // H1 + X = w^{g1-1},  H1 + c X = g1 w^{g1-1},  X = H2 w^{g2-1}
            let r = powf(w, g1 - 1.0);
            let x = (g1 - 1.0) * r / (c - 1.0);
            let (h1, h2) = h1_h2(g1, g2, b, w);
            assert!((h1 - (r - x)).abs() < 1e-12 * r);
            assert!((h2 - x / powf(w, g2 - 1.0)).abs() < 1e-12 * h2.abs().max(1.0));
        }
    }

    #[test]
    fn xi_is_odd_and_matches_sig_outside() {
        let x = table2_xi();
        for &e in &[0.001, 0.02, 0.049, 0.05, 0.3, 2.0] {
            assert_eq!(x.value(-e), -x.value(e));
            assert_eq!(x.slope(-e), x.slope(e));
        }
        assert!((x.value(0.3) - powf(0.3, 0.7)).abs() < 1e-15);
        assert_eq!(x.value(0.0), 0.0);
        assert_eq!(x.slope(0.0), x.h1);
    }

    #[test]
    fn xi_dot_matches_numerical_derivative_along_trajectory() {
        // e(t) = 0.08 cos(3t) + 0.01 sin(11 t) crosses ±ω_e = ±0.05 and 0 repeatedly.
        let x = table2_xi();
        let e = |t: f64| 0.08 * libm::cos(3.0 * t) + 0.01 * libm::sin(11.0 * t);
        let ed = |t: f64| -0.24 * libm::sin(3.0 * t) + 0.11 * libm::cos(11.0 * t);
        let h = 1e-6;
        let mut checked = 0;
        for k in 0..4000 {
            let t = k as f64 * 1e-3;
            let et = e(t);
            // Skip points within h·|ė| of a kink of the second derivative (|e| = ω_e)
            // or of e = 0 where |e|^{g₂−2} makes the O(h²) error bound blow up.
            if (et.abs() - x.omega_e).abs() < 1e-4 || et.abs() < 1e-4 {
                continue;
            }
            let num = (x.value(e(t + h)) - x.value(e(t - h))) / (2.0 * h);
            let ana = x.slope(et) * ed(t); // (15)
            assert!(
                (num - ana).abs() <= 1e-6 * (1.0 + ana.abs()),
                "t={t} e={et}: numerical {num} vs (15) {ana}"
            );
            checked += 1;
        }
        assert!(checked > 3000);
    }

    #[test]
    fn branch_is_chosen_by_threshold_only() {
        // A point with |e| < ω_e and ė chosen so that s̃ = 0 exactly (to rounding): the
        // literal rule of (14) would switch to sig^{g1}; the implemented rule stays inner,
        // and s varies continuously as ė moves through the s̃ = 0 value.
        let srf = NftsmSurface::new(NftsmGains::paper_table2()).unwrap();
        let e = 0.01;
        let ed0 = -(srf.s_tilde(0, e, 0.0));
        assert!(srf.s_tilde(0, e, ed0).abs() < 1e-15);
        let p0 = srf.point(0, e, ed0);
        assert!(p0.inner);
        let p1 = srf.point(0, e, ed0 + 1e-9);
        assert!(
            (p1.s - p0.s - 1e-9).abs() < 1e-15,
            "s is continuous across s̃ = 0"
        );
    }

    #[test]
    fn table2_sliding_motion_has_spurious_equilibrium() {
        let srf = NftsmSurface::new(NftsmGains::paper_table2()).unwrap();
        let x = srf.xi(0);
        assert!(x.h1 < 0.0 && x.h2 > 0.0, "H1 = {}, H2 = {}", x.h1, x.h2);
        let slope = srf.origin_slope()[0];
        assert!((slope - (1.0 + x.h1)).abs() < 1e-15);
        assert!(slope < -0.8 && slope > -0.9, "origin slope {slope}");
        // Root of F on (0, ω_e).
        let f = |e: f64| srf.position_part(0, e);
        let lo = srf.sliding_equilibrium(0).unwrap();
        assert!((lo - 5.10e-5).abs() < 0.01e-5, "e* = {lo}");
        // The ideal sliding motion ė = −F(e) from e(0) = 0.3 ends at e*, not 0.
        let mut e = 0.3;
        let dt = 1e-3;
        for _ in 0..40_000 {
            let k1 = -f(e);
            let k2 = -f(e + 0.5 * dt * k1);
            let k3 = -f(e + 0.5 * dt * k2);
            let k4 = -f(e + dt * k3);
            e += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        // Local slope F'(e*) ≈ 0.25 s⁻¹: slow final approach.
        assert!(
            (e - lo).abs() < 1e-7,
            "sliding motion settled at {e}, e* = {lo}"
        );
        // With B1 inside the paper's bound the origin is attracting.
        let mut g = NftsmGains::paper_table2();
        g.big_b1 = [0.1; 3];
        let ok = NftsmSurface::new(g).unwrap();
        assert!(ok.xi(0).h1 > 0.0 && ok.xi(0).h2 < 0.0);
        assert!(ok.origin_slope()[0] > 1.0);
    }

    /// Bisection of `f` on `[lo, hi]` as [`NftsmSurface::sliding_equilibrium`] does it, for
    /// other brackets.
    fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
        for _ in 0..E_STAR_BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn sliding_equilibrium_is_a_sign_change_of_f() {
        let srf = NftsmSurface::new(NftsmGains::paper_table2()).unwrap();
        for i in 0..3 {
            let f = |e: f64| srf.position_part(i, e);
            let r = srf.sliding_equilibrium(i).unwrap();
            let (below, above) = (r.next_down(), r.next_up());
            assert!(
                (f(r) < 0.0 && f(above) >= 0.0) || (f(below) < 0.0 && f(r) >= 0.0),
                "e* = {r}: F = {}, {}, {}",
                f(below),
                f(r),
                f(above)
            );
            // F has one sign change at this resolution: other brackets find the same float.
            for lo in [1e-15, 1e-9, 0.05e-12, 1e-5] {
                assert_eq!(bisect(f, lo, 0.05).to_bits(), r.to_bits(), "lower end {lo}");
            }
            assert_eq!(bisect(f, 1e-15, 0.01).to_bits(), r.to_bits());
        }
    }

    #[test]
    fn sliding_equilibrium_absent_or_below_the_bracket() {
        // Origin attracting (B1 inside the paper's bound): no e*.
        let mut g = NftsmGains::paper_table2();
        g.big_b1 = [0.1; 3];
        assert_eq!(NftsmSurface::new(g).unwrap().sliding_equilibrium(0), None);
        // F(ω_e) ≤ 0 (K1 far below the paper's range): no sign change in the bracket.
        let mut g = NftsmGains::paper_table2();
        g.k1[1] = -30.0;
        let srf = NftsmSurface::new(g).unwrap();
        assert!(srf.origin_slope()[1] < 0.0 && srf.position_part(1, g.omega_e[1]) <= 0.0);
        assert_eq!(srf.sliding_equilibrium(1), None);
        // b1 close to 1: K2|e|^{b1} overtakes the slope −0.5 only below 10⁻¹²·ω_e, so the
        // lower end is returned as an upper bound on the root.
        let mut g = NftsmGains::paper_table2();
        g.b1[2] = 1.01;
        g.k1[2] = 1.35; // K1 + K3·H1 ≈ −0.5; at e = 5·10⁻¹⁴, K2|e|^{0.01} ≈ 0.74 > 0.5
        let srf = NftsmSurface::new(g).unwrap();
        let lo = g.omega_e[2] * E_STAR_BRACKET_LOW;
        assert!(srf.origin_slope()[2] < 0.0 && srf.position_part(2, lo) >= 0.0);
        assert_eq!(srf.sliding_equilibrium(2), Some(lo));
    }

    #[test]
    fn derived_check_k1_plus_k3_h1() {
        let g = NftsmGains::paper_table2();
        let d: Vec<_> = g.derived_checks().collect();
        assert_eq!(d.len(), 3);
        let srf = NftsmSurface::new(g).unwrap();
        for (i, c) in d.iter().enumerate() {
            assert!(!c.ok && c.index == i && c.severity == Severity::Advisory);
            assert_eq!(c.value, srf.origin_slope()[i]);
        }
        let mut ok = g;
        ok.big_b1 = [0.1; 3];
        assert!(ok.derived_checks().all(|c| c.ok));
        // B1 out of range but K1 large enough: the derived condition can still hold.
        let mut big = g;
        big.k1 = [3.0; 3];
        assert!(big.derived_checks().all(|c| c.ok));
        assert!(big.violations().all(|c| c.field == "big_b1"));
    }

    #[test]
    fn checks_report_table2_b1_violation_only() {
        let g = NftsmGains::paper_table2();
        let v: Vec<_> = g.violations().collect();
        assert_eq!(v.len(), 3, "{v:?}");
        for (i, c) in v.iter().enumerate() {
            assert_eq!(c.field, "big_b1");
            assert_eq!(c.index, i);
            assert_eq!(c.value, 0.3);
            assert_eq!(c.severity, Severity::Advisory);
        }
        assert!(g.check_defined().is_ok());
        let err = g.validate().unwrap_err();
        assert_eq!((err.field, err.index), ("big_b1", 0));
        // Fatal ones.
        let mut bad = g;
        bad.omega_e[2] = 0.0;
        let err = NftsmSurface::new(bad).unwrap_err();
        assert_eq!(
            (err.field, err.index, err.severity),
            ("omega_e", 2, Severity::Fatal)
        );
        let mut bad = g;
        bad.g2[1] = 1.0; // g2 − πB1/2 − 1 = 0 exactly with B1 = 0
        bad.big_b1[1] = 0.0;
        let err = NftsmSurface::new(bad).unwrap_err();
        assert_eq!(
            (err.field, err.index, err.severity),
            ("big_b1", 1, Severity::Fatal)
        );
        let mut bad = g;
        bad.k3[0] = f64::NAN;
        let err = NftsmSurface::new(bad).unwrap_err();
        assert_eq!((err.field, err.requirement), ("k3", "finite"));
    }
}
