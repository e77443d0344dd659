//! Reaching laws `ṡ = R(s)`: the paper's arctangent law (18)–(19) and the double-power law
//! of Zuo's fixed-time NTSMC (FXTNTSMC baseline, see [`crate::laws::zuo_fxtntsmc`]).
//!
//! # Arctangent reaching law (18)–(19)
//!
//! ```text
//! ṡᵢ = −K₄ᵢ sᵢ − (L₁ᵢ/Pᵢ(sᵢ)) sig^{v₁ᵢ}(sᵢ) − (L₂ᵢ/Pᵢ(sᵢ)) sig^{v₂ᵢ}(sᵢ)                (18)
//! Pᵢ(s) = L₃ᵢ (π/2 − arctan(L₄ᵢ |s|^{v₃ᵢ}))                                          (19)
//! ```
//!
//! Combined with the NFTSM surface (`ṡ = ë + D`, [`crate::laws::nftsm_surface`]) the torque is (17)+(20)=(21):
//! `τ = H₀(q̈_d − D(e,ė) + R(s) − T̂) + C₀q̇` — the composition in
//! [`SlidingModeLaw`](crate::laws::SlidingModeLaw) and
//! [`ObserverBasedController`](crate::ObserverBasedController).
//!
//! **Erratum (18) left-hand side.** (18) prints `s̃ᵢ = …`; `s̃` is the conventional surface of
//! (14). The reaching law prescribes `ṡᵢ` (it is substituted as `ṡ` in (24)).
//!
//! **Decision "exponent labels".** (18) puts `v₁` (`0 < v₁ < 1`) on the `L₁` term and `v₂`
//! (`v₂ > 1`) on the `L₂` term; (20) prints `sig^{v₂}` and `sig^{v₃}` instead (`v₃` is the
//! exponent of `P`), (21) prints `v₁`, `v₂` again, and (25)–(26) assert
//! `(v₁+1)/2 > 1`, `(v₂+1)/2 < 1`, i.e. the opposite assignment. We follow (18) (and (21),
//! and Table 2's `v₁ = 0.5`, `v₂ = 1.2` which satisfy (18)'s ranges): `L₁` with `v₁ < 1`, `L₂`
//! with `v₂ > 1`. Test: `tests/closed_loop_identity.rs` compares against an independent
//! implementation of (18).
//!
//! **Numerics of `P`.** `π/2 − arctan(x)` is computed as `arctan(1/x)` for `x > 0` (an exact
//! identity), which avoids cancellation for large `|s|`: the printed form rounds to `0` for
//! `x ≳ 10¹⁶` and `L/P` would become `∞`. Note `P(0) = L₃π/2`, which is `> 1` under the
//! paper's `L₃ > 2/π`; Remark 2's "`0 < P < 1`" holds only for large `|s|`
//! (`arctan(L₄|s|^{v₃}) > π/2 − 1/L₃`). Test: `p_identity_and_large_s`.

use crate::controller::Diagnostics;
use crate::gains::{rule, GainSet, Rule};
use crate::laws::ReachingLaw;
use crate::math::{atan, powf, sgn, PowBase};
use core::f64::consts::{FRAC_2_PI, FRAC_PI_2};

/// Gains of the arctangent reaching law (18)–(19).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArctanReachingGains<const N: usize> {
    /// `K₄ᵢ > 0`, linear term of (18).
    pub k4: [f64; N],
    /// `L₁ᵢ > 0`, weight of the `sig^{v₁}` (finite-time) term of (18).
    pub l1: [f64; N],
    /// `L₂ᵢ > 0`, weight of the `sig^{v₂}` (fixed-time) term of (18).
    pub l2: [f64; N],
    /// `0 < v₁ᵢ < 1`, exponent on the `L₁` term (18).
    pub v1: [f64; N],
    /// `v₂ᵢ > 1`, exponent on the `L₂` term (18).
    pub v2: [f64; N],
    /// `L₃ᵢ > 2/π`, scale of `Pᵢ` (19).
    pub l3: [f64; N],
    /// `L₄ᵢ > 0`, inner gain of the arctangent in `Pᵢ` (19).
    pub l4: [f64; N],
    /// `0 < v₃ᵢ ≤ 1`, exponent inside the arctangent of `Pᵢ` (19).
    pub v3: [f64; N],
}

impl ArctanReachingGains<3> {
    /// Table 2: `K₄ = (1,2,2)`, `L₁ = L₂ = (1,2,2)`, `v₁ = 0.5`, `v₂ = 1.2`, `L₃ = L₄ = 1`,
    /// `v₃ = 0.5`.
    pub fn paper_table2() -> Self {
        Self {
            k4: [1.0, 2.0, 2.0],
            l1: [1.0, 2.0, 2.0],
            l2: [1.0, 2.0, 2.0],
            v1: [0.5; 3],
            v2: [1.2; 3],
            l3: [1.0; 3],
            l4: [1.0; 3],
            v3: [0.5; 3],
        }
    }
}

impl<const N: usize> GainSet for ArctanReachingGains<N> {
    const NAME: &'static str = "ArctanReachingGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(k4, Advisory, "K4 > 0 (after (18))", |v| v > 0.0),
        rule!(l1, Advisory, "L1 > 0 (after (18))", |v| v > 0.0),
        rule!(l2, Advisory, "L2 > 0 (after (18))", |v| v > 0.0),
        rule!(v1, Fatal, "v1 >= 0 (sig^v(0) with v < 0 is inf*0)", |v| v
            >= 0.0),
        rule!(v1, Advisory, "0 < v1 < 1 (after (18))", |v| v > 0.0
            && v < 1.0),
        rule!(v2, Fatal, "v2 >= 0 (sig^v(0) with v < 0 is inf*0)", |v| v
            >= 0.0),
        rule!(v2, Advisory, "v2 > 1 (after (18))", |v| v > 1.0),
        rule!(l3, Fatal, "L3 != 0 (P = 0 divides (18))", |v| v != 0.0),
        rule!(l3, Advisory, "L3 > 2/pi (after (19))", |v| v > FRAC_2_PI),
        rule!(l4, Advisory, "L4 > 0 (after (19))", |v| v > 0.0),
        rule!(
            v3,
            Fatal,
            "v3 >= 0 (v3 < 0 gives P(0) = 0, dividing (18) by 0)",
            |v| v >= 0.0
        ),
        rule!(v3, Advisory, "0 < v3 <= 1 (after (19))", |v| v > 0.0
            && v <= 1.0),
    ];
}

/// `Pᵢ(s) = L₃(π/2 − arctan(L₄|s|^{v₃}))` (19), computed without cancellation.
#[inline]
pub fn arctan_p(s: f64, l3: f64, l4: f64, v3: f64) -> f64 {
    arctan_p_of(l4 * powf(s.abs(), v3), l3)
}

/// `L₃(π/2 − arctan(x))` for `x = L₄|s|^{v₃}` (the body of [`arctan_p`]).
#[inline]
fn arctan_p_of(x: f64, l3: f64) -> f64 {
    if x > 0.0 {
        l3 * atan(1.0 / x) // = π/2 − arctan(x) for x > 0
    } else {
        l3 * (FRAC_PI_2 - atan(x))
    }
}

/// The arctangent reaching law (18)–(19).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArctanReachingLaw<const N: usize> {
    gains: ArctanReachingGains<N>,
}

impl<const N: usize> ArctanReachingLaw<N> {
    /// Builds the law; fails only on gains that make it undefined.
    pub fn new(gains: ArctanReachingGains<N>) -> Result<Self, crate::GainError> {
        gains.check_defined()?;
        Ok(Self { gains })
    }

    /// The gains.
    pub fn gains(&self) -> &ArctanReachingGains<N> {
        &self.gains
    }

    /// `(Rᵢ(s), 1/Pᵢ(s))` for coordinate `i`.
    #[inline]
    pub fn rate_i(&self, i: usize, s: f64) -> (f64, f64) {
        let g = &self.gains;
        // One logarithm for |s|^{v₃}, |s|^{v₁}, |s|^{v₂} (math::PowBase).
        let p = PowBase::new(s.abs());
        let inv_p = 1.0 / arctan_p_of(g.l4[i] * p.pow(g.v3[i]), g.l3[i]);
        let sg = sgn(s);
        let r = -g.k4[i] * s
            - g.l1[i] * inv_p * p.pow(g.v1[i]) * sg
            - g.l2[i] * inv_p * p.pow(g.v2[i]) * sg;
        (r, inv_p)
    }
}

impl<const N: usize> ReachingLaw<N> for ArctanReachingLaw<N> {
    #[inline]
    fn rate(&self, s: &[f64; N]) -> [f64; N] {
        core::array::from_fn(|i| self.rate_i(i, s[i]).0)
    }

    fn diagnose(&self, s: &[f64; N], d: &mut Diagnostics<N>) {
        d.reaching_gain = Some(core::array::from_fn(|i| self.rate_i(i, s[i]).1));
    }
}

/// Gains of the double-power fixed-time reaching law (Zuo 2015, see [`crate::laws::zuo_fxtntsmc`]):
/// `ṡ = −α₂ sig^{r₂}(s) − β₂ sig^{r₃}(s) − k sgn(s)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoublePowerReachingGains<const N: usize> {
    /// `α₂ᵢ > 0`, weight of the high-power term.
    pub alpha2: [f64; N],
    /// `β₂ᵢ > 0`, weight of the low-power term.
    pub beta2: [f64; N],
    /// `r₂ᵢ = m₂/n₂ > 1`.
    pub r2: [f64; N],
    /// `r₃ᵢ = p₂/q₂ ∈ (0, 1)`.
    pub r3: [f64; N],
    /// `kᵢ ≥ 0`, discontinuous gain (`> sup|T − T̂|` for robustness; 0 with a good observer).
    pub k_sw: [f64; N],
}

impl<const N: usize> GainSet for DoublePowerReachingGains<N> {
    const NAME: &'static str = "DoublePowerReachingGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(alpha2, Advisory, "alpha2 > 0", |v| v > 0.0),
        rule!(beta2, Advisory, "beta2 > 0", |v| v > 0.0),
        rule!(r2, Fatal, "r2 >= 0 (sig^v(0), v < 0)", |v| v >= 0.0),
        rule!(r2, Advisory, "r2 = m2/n2 > 1", |v| v > 1.0),
        rule!(r3, Fatal, "r3 >= 0 (sig^v(0), v < 0)", |v| v >= 0.0),
        rule!(r3, Advisory, "0 < r3 = p2/q2 < 1", |v| v > 0.0 && v < 1.0),
        rule!(k_sw, Advisory, "k_sw >= 0", |v| v >= 0.0),
    ];
}

/// The double-power reaching law `ṡ = −α₂sig^{r₂}(s) − β₂sig^{r₃}(s) − k sgn(s)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoublePowerReachingLaw<const N: usize> {
    gains: DoublePowerReachingGains<N>,
}

impl<const N: usize> DoublePowerReachingLaw<N> {
    /// Builds the law; fails only on gains that make it undefined.
    pub fn new(gains: DoublePowerReachingGains<N>) -> Result<Self, crate::GainError> {
        gains.check_defined()?;
        Ok(Self { gains })
    }

    /// The gains.
    pub fn gains(&self) -> &DoublePowerReachingGains<N> {
        &self.gains
    }
}

impl<const N: usize> ReachingLaw<N> for DoublePowerReachingLaw<N> {
    #[inline]
    fn rate(&self, s: &[f64; N]) -> [f64; N] {
        let g = &self.gains;
        core::array::from_fn(|i| {
            let a = s[i].abs();
            let sg = sgn(s[i]);
            -(g.alpha2[i] * powf(a, g.r2[i]) + g.beta2[i] * powf(a, g.r3[i]) + g.k_sw[i]) * sg
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p_identity_and_large_s() {
        for &s in &[-3.0, -0.2, 1e-8, 0.7, 5.0] {
            let printed = 1.0 * (FRAC_PI_2 - atan(1.0 * powf(f64::abs(s), 0.5)));
            assert!((arctan_p(s, 1.0, 1.0, 0.5) - printed).abs() < 1e-15);
        }
        assert_eq!(arctan_p(0.0, 1.0, 1.0, 0.5), FRAC_PI_2);
        // Printed form underflows to 0 (then L/P = ∞); the identity stays positive.
        let s = 1e40;
        assert_eq!(FRAC_PI_2 - atan(powf(s, 0.5)), 0.0);
        let p = arctan_p(s, 1.0, 1.0, 0.5);
        assert!(p > 0.0 && (p - 1e-20).abs() < 1e-30);
        let law = ArctanReachingLaw::new(ArctanReachingGains::paper_table2()).unwrap();
        assert!(law.rate(&[1e6, -1e6, 0.0]).iter().all(|v| v.is_finite()));
    }

    #[test]
    fn arctan_law_is_odd_and_amplified_far_from_zero() {
        let law = ArctanReachingLaw::new(ArctanReachingGains::paper_table2()).unwrap();
        let r = law.rate(&[0.5, -0.5, 0.0]);
        assert_eq!(r[2], 0.0);
        let (r1, inv_p) = law.rate_i(1, -0.5);
        assert_eq!(r1, r[1]);
        assert_eq!(law.rate_i(1, 0.5).0, -r1);
        // 1/P grows with |s|: P(0) = π/2 (L3 = 1), so 1/P(0) = 2/π < 1 (Remark 2 is loose).
        assert!((law.rate_i(0, 0.0).1 - FRAC_2_PI).abs() < 1e-15);
        assert!(law.rate_i(0, 10.0).1 > inv_p && inv_p > law.rate_i(0, 0.01).1);
    }

    #[test]
    fn table2_reaching_gains_pass_all_checks() {
        assert!(ArctanReachingGains::paper_table2().validate().is_ok());
        let mut g = ArctanReachingGains::paper_table2();
        g.l3[1] = 0.5; // < 2/π: advisory
        let e = g.validate().unwrap_err();
        assert_eq!((e.field, e.index, e.value), ("l3", 1, 0.5));
        assert!(g.check_defined().is_ok());
        g.l3[1] = 0.0;
        assert!(ArctanReachingLaw::new(g).is_err());
    }
}
