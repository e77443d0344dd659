//! The finite-time controller (FTC) of the paper's ref. \[21\], as printed in (46).
//!
//! ```text
//! s₁ = a e + N sig^{p/q}(ė)
//! τ_eq = H₀(T̂ + q̈_d − (q/p) a N⁻¹ sig^{2−p/q}(ė)) + C₀q̇
//! τ_sw = H₀(−H_s1 s₁ − H_s2 sig^{ρ_s}(s₁) − H_s3 sig^{(|s₁|/|s₁(0)|)^{−σ_s}}(s₁))
//! τ_FTC = τ_eq + τ_sw                                                       (46)
//! ```
//!
//! `a = diag(aᵢ)`, `aᵢ > 1`; `N = diag(Nᵢ)`, `Nᵢ > 0`; `p, q` positive odd with `1 < p/q < 2`;
//! `H_s1, H_s2, H_s3` positive diagonal; `0 < ρ_s < 1`; `σ_s > 1`.
//!
//! Derivation check: `ṡ₁ = aė + N(p/q)|ė|^{p/q−1}ë`, and with `ë = u + T − T̂` the equivalent
//! term `−(q/p)aN⁻¹sig^{2−p/q}(ė)` cancels `aė` exactly, leaving
//! `ṡ₁ = N(p/q)|ė|^{p/q−1}(u_sw + T − T̂)` — the nonsingular TSM structure (Feng, Yu & Man,
//! Automatica 38(12):2159–2167, 2002): `sig^{2−p/q}(ė)` with `p/q ∈ (1, 2)` is bounded at
//! `ė = 0`. Test: `tests/baselines.rs::ftc_s1_dynamics`.
//!
//! **Sign of `T̂`.** Same misprint as (21): `+T̂` would double the disturbance. It enters as
//! `−T̂` through [`ObserverBasedController`](crate::ObserverBasedController).
//!
//! **Decision "s₁(0)".** The exponent `κ = (|s₁|/|s₁(0)|)^{−σ_s}` needs `s₁(0)`, which is
//! recorded in the controller state ([`FtcState::s1_0`], derivative zero) by
//! `initial_state`. Guards:
//! * `|s₁(0)|` is replaced by `max(|s₁(0)|, s1_0_min)`: if the run starts on the surface
//!   (`s₁(0) = 0`) the printed ratio is `0/0`; its limit for `s₁(0) → 0` is `κ → 0`, i.e. an
//!   `H_s3 sgn(s₁)` term, which the floor approaches continuously.
//! * `κ ≤ kappa_max`: for `|s₁| ≪ |s₁(0)|` the exponent grows without bound; for `|s₁| < 1`
//!   that only makes the term vanish faster (the clamp changes it from ≈0 to ≈0), but for
//!   `|s₁| > 1` (large `s₁(0)`) `|s₁|^κ` overflows. With `κ = ∞` at `s₁ = 0` IEEE gives
//!   `0^κ = 0` anyway.
//!
//! **Defaults** ([`FtcGains::default_choice`]): the paper gives no values. Chosen so that the
//! sliding motion `ė = −(a/N)^{q/p} sig^{q/p}(e)` has roughly the speed of Table 2's NFTSM
//! surface at `|e| = 0.3` and the reaching gains are of the order of Table 2's `K₄, L₁, L₂`
//! scaled by the `N(p/q)|ė|^{p/q−1}` factor: `a = 2`, `N = 1`, `p/q = 5/3`,
//! `H_s1 = H_s2 = H_s3 = 5`, `ρ_s = 0.5`, `σ_s = 1.5`, `s1_0_min = 1e-6`, `kappa_max = 10`.

use crate::controller::state::state_struct;
use crate::controller::{ControlError, Diagnostics};
use crate::gains::{rule, scalar_rule, GainError, GainSet, Rule, Severity};
use crate::laws::TrackingLaw;
use crate::math::{powf, sgn};

/// Parameters of the FTC (46).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FtcGains<const N: usize> {
    /// `aᵢ > 1`, position weight of `s₁` (46).
    pub a: [f64; N],
    /// `Nᵢ > 0`, velocity weight of `s₁` (46) (the matrix `N`, not the DOF count).
    pub n_gain: [f64; N],
    /// `p`, positive odd, numerator of the exponent `p/q ∈ (1, 2)` (46).
    pub p: u32,
    /// `q`, positive odd, denominator of `p/q` (46).
    pub q: u32,
    /// `H_s1ᵢ > 0`, linear switching gain (46).
    pub h_s1: [f64; N],
    /// `H_s2ᵢ > 0`, gain of `sig^{ρ_s}(s₁)` (46).
    pub h_s2: [f64; N],
    /// `H_s3ᵢ > 0`, gain of the variable-exponent term (46).
    pub h_s3: [f64; N],
    /// `0 < ρ_s < 1` (46).
    pub rho_s: f64,
    /// `σ_s > 1`, exponent of `|s₁|/|s₁(0)|` (46).
    pub sigma_s: f64,
    /// Floor for `|s₁(0)|` in the ratio (implementation guard, not in the paper).
    pub s1_0_min: f64,
    /// Upper clamp of the exponent `κ` (implementation guard, not in the paper).
    pub kappa_max: f64,
}

impl<const N: usize> FtcGains<N> {
    /// The documented default choice (module docs; the paper gives no values).
    pub fn default_choice() -> Self {
        Self {
            a: [2.0; N],
            n_gain: [1.0; N],
            p: 5,
            q: 3,
            h_s1: [5.0; N],
            h_s2: [5.0; N],
            h_s3: [5.0; N],
            rho_s: 0.5,
            sigma_s: 1.5,
            s1_0_min: 1e-6,
            kappa_max: 10.0,
        }
    }

    /// `p/q`.
    pub fn ratio(&self) -> f64 {
        self.p as f64 / self.q as f64
    }
}

impl<const N: usize> GainSet for FtcGains<N> {
    const NAME: &'static str = "FtcGains";
    const DIM: usize = N;
    const RULES: &'static [Rule<Self>] = &[
        rule!(a, Advisory, "a > 1 (after (46))", |v| v > 1.0),
        rule!(n_gain, Fatal, "N != 0 (N^-1 in (46))", |v| v != 0.0),
        rule!(n_gain, Advisory, "N > 0 (after (46))", |v| v > 0.0),
        scalar_rule!(p, Advisory, "p positive odd (after (46))", |v| v % 2 == 1),
        scalar_rule!(q, Fatal, "q > 0", |v| v > 0),
        scalar_rule!(q, Advisory, "q positive odd (after (46))", |v| v % 2 == 1),
        Rule {
            field: "p/q",
            requirement: "p/q <= 2 (sig^(2-p/q) needs a non-negative exponent)",
            severity: Severity::Fatal,
            per_coordinate: false,
            value: |g: &Self, _| g.ratio(),
            ok: |g: &Self, _| g.ratio() <= 2.0,
        },
        Rule {
            field: "p/q",
            requirement: "1 < p/q < 2 (after (46))",
            severity: Severity::Advisory,
            per_coordinate: false,
            value: |g: &Self, _| g.ratio(),
            ok: |g: &Self, _| g.ratio() > 1.0 && g.ratio() < 2.0,
        },
        rule!(h_s1, Advisory, "H_s1 > 0 (after (46))", |v| v > 0.0),
        rule!(h_s2, Advisory, "H_s2 > 0 (after (46))", |v| v > 0.0),
        rule!(h_s3, Advisory, "H_s3 > 0 (after (46))", |v| v > 0.0),
        scalar_rule!(rho_s, Fatal, "rho_s >= 0 (sig^v(0), v < 0)", |v| v >= 0.0),
        scalar_rule!(rho_s, Advisory, "0 < rho_s < 1 (after (46))", |v| v > 0.0
            && v < 1.0),
        scalar_rule!(sigma_s, Advisory, "sigma_s > 1 (after (46))", |v| v > 1.0),
        scalar_rule!(s1_0_min, Fatal, "s1_0_min > 0", |v| v > 0.0),
        scalar_rule!(kappa_max, Fatal, "kappa_max >= 0", |v| v >= 0.0),
    ];
}

state_struct! {
    /// FTC states: the initial sliding variable (constant).
    FtcState {
        /// `s₁(0)`, needed by the exponent of the `H_s3` term of (46).
        s1_0,
    }
}

/// The FTC (46) as a [`TrackingLaw`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FtcLaw<const N: usize> {
    gains: FtcGains<N>,
    r: f64,
}

impl<const N: usize> FtcLaw<N> {
    /// Builds the law; fails only on parameters that make it undefined.
    pub fn new(gains: FtcGains<N>) -> Result<Self, GainError> {
        gains.check_defined()?;
        Ok(Self {
            r: gains.ratio(),
            gains,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &FtcGains<N> {
        &self.gains
    }

    /// `s₁ᵢ = aᵢeᵢ + Nᵢ sig^{p/q}(ėᵢ)` (46).
    #[inline]
    pub fn s1_i(&self, i: usize, e: f64, ed: f64) -> f64 {
        self.gains.a[i] * e + self.gains.n_gain[i] * powf(ed.abs(), self.r) * sgn(ed)
    }

    /// The exponent `κ = min((|s₁|/max(|s₁(0)|, s1_0_min))^{−σ_s}, kappa_max)`.
    #[inline]
    pub fn kappa(&self, s1: f64, s1_0: f64) -> f64 {
        let g = &self.gains;
        let ratio = s1.abs() / s1_0.abs().max(g.s1_0_min);
        powf(ratio, -g.sigma_s).min(g.kappa_max)
    }
}

impl<const N: usize> TrackingLaw<N> for FtcLaw<N> {
    type State = FtcState<N>;

    fn initial_state(&self, e: &[f64; N], ed: &[f64; N]) -> FtcState<N> {
        FtcState {
            s1_0: core::array::from_fn(|i| self.s1_i(i, e[i], ed[i])),
        }
    }

    #[inline]
    fn error_acceleration(
        &self,
        e: &[f64; N],
        ed: &[f64; N],
        x: &FtcState<N>,
    ) -> Result<[f64; N], ControlError> {
        let g = &self.gains;
        let mut u = [0.0; N];
        for i in 0..N {
            let s1 = self.s1_i(i, e[i], ed[i]);
            if !s1.is_finite() {
                return Err(ControlError::NonFinite {
                    quantity: "FTC sliding variable s1",
                    index: i,
                    value: s1,
                });
            }
            let a1 = s1.abs();
            let sg = sgn(s1);
            let kappa = self.kappa(s1, x.s1_0[i]);
            let u_eq =
                -(g.a[i] / (self.r * g.n_gain[i])) * powf(ed[i].abs(), 2.0 - self.r) * sgn(ed[i]);
            let u_sw = -g.h_s1[i] * s1
                - g.h_s2[i] * powf(a1, g.rho_s) * sg
                - g.h_s3[i] * powf(a1, kappa) * sg;
            u[i] = u_eq + u_sw;
        }
        Ok(u)
    }

    fn diagnose(&self, e: &[f64; N], ed: &[f64; N], _x: &FtcState<N>, d: &mut Diagnostics<N>) {
        d.s = Some(core::array::from_fn(|i| self.s1_i(i, e[i], ed[i])));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_guards_hold() {
        let g = FtcGains::<3>::default_choice();
        assert!(g.validate().is_ok(), "{:?}", g.validate());
        let law = FtcLaw::new(g).unwrap();
        // Started on the surface: s1(0) = 0, then a later nonzero s1 gives κ → 0 (clamped ratio).
        let x = law.initial_state(&[0.0; 3], &[0.0; 3]);
        assert_eq!(x.s1_0, [0.0; 3]);
        assert!(law.kappa(0.1, 0.0) < 1e-6);
        assert_eq!(law.kappa(0.0, 0.3), 10.0);
        let u = law
            .error_acceleration(&[0.1, 0.0, -0.2], &[0.0, 0.0, 0.3], &x)
            .unwrap();
        assert!(u.iter().all(|v| v.is_finite()));
        assert_eq!(
            law.error_acceleration(&[0.0; 3], &[0.0; 3], &x).unwrap(),
            [0.0; 3]
        );
        // Huge s1(0) and |s1| > 1: the clamp prevents overflow.
        let x = FtcState { s1_0: [1e12; 3] };
        let u = law.error_acceleration(&[10.0; 3], &[0.0; 3], &x).unwrap();
        assert!(u.iter().all(|v| v.is_finite()), "{u:?}");
    }

    #[test]
    fn parameter_checks() {
        let mut g = FtcGains::<2>::default_choice();
        g.p = 7; // 7/3 > 2: fatal
        let e = FtcLaw::new(g).unwrap_err();
        assert_eq!((e.field, e.severity), ("p/q", Severity::Fatal));
        g.p = 4; // even, 4/3: advisory
        assert!(FtcLaw::new(g).is_ok());
        assert_eq!(g.validate().unwrap_err().field, "p");
        g.p = 5;
        g.n_gain[1] = 0.0;
        let e = FtcLaw::new(g).unwrap_err();
        assert_eq!((e.field, e.index), ("n_gain", 1));
    }
}
