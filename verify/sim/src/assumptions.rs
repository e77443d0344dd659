//! The numbers a gain file states for the proof and the premise: the proof constants
//! ([`ProofConstants`]: `γ₀`, `ρ_v`, `η_s`), the bounds of Assumptions 1–2 on the lumped
//! disturbance ([`DisturbanceBounds`]) and the time scale the premise is measured at
//! ([`PREMISE_TIME_SCALE`]). They are defined here, with the gain file that carries them
//! and the simulator that measures them; `fxt_proof::bounds` re-exports them and computes
//! with them.

use serde::Serialize;

/// The free constants of the proofs: `γ₀` (27)–(29), `ρ_v` (A12)–(A14), `η_s` (42)–(43).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct ProofConstants {
    /// `0 < γ₀ < 1`, split of (26) into (27)–(29).
    pub gamma0: f64,
    /// `0 < ρ_v < 1`, split of (A11) into (A12)–(A14) (the paper states only `ρ_v > 0`).
    pub rho_v: f64,
    /// `0 < η_s < 1`, the `η` of Lemma 1 used for (42)–(43).
    pub eta_s: f64,
}

impl Default for ProofConstants {
    /// `γ₀ = ρ_v = η_s = 0.5`.
    fn default() -> Self {
        Self {
            gamma0: 0.5,
            rho_v: 0.5,
            eta_s: 0.5,
        }
    }
}

/// One range check of a proof constant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstantCheck {
    /// `gamma0`, `rho_v` or `eta_s`.
    pub name: &'static str,
    /// The value.
    pub value: f64,
    /// The requirement.
    pub requirement: &'static str,
    /// Whether it holds.
    pub ok: bool,
}

impl ProofConstants {
    /// The defaults with the given values in their place (`--gamma0`, `--rho-v`, `--eta-s`),
    /// or `None` when none is given; `Err` with the first value that fails [`Self::checks`].
    pub fn overridden(
        gamma0: Option<f64>,
        rho_v: Option<f64>,
        eta_s: Option<f64>,
    ) -> Result<Option<Self>, ConstantCheck> {
        if gamma0.is_none() && rho_v.is_none() && eta_s.is_none() {
            return Ok(None);
        }
        let d = Self::default();
        let k = Self {
            gamma0: gamma0.unwrap_or(d.gamma0),
            rho_v: rho_v.unwrap_or(d.rho_v),
            eta_s: eta_s.unwrap_or(d.eta_s),
        };
        match k.checks().into_iter().find(|c| !c.ok) {
            Some(c) => Err(c),
            None => Ok(Some(k)),
        }
    }

    /// `0 < γ₀, ρ_v, η_s < 1`.
    pub fn checks(&self) -> Vec<ConstantCheck> {
        let unit = |v: f64| v > 0.0 && v < 1.0;
        vec![
            ConstantCheck {
                name: "gamma0",
                value: self.gamma0,
                requirement: "0 < gamma0 < 1 (after (29))",
                ok: unit(self.gamma0),
            },
            ConstantCheck {
                name: "rho_v",
                value: self.rho_v,
                requirement: "0 < rho_v < 1 ((A12)-(A14); the paper states rho_v > 0, (A18) needs 1 - rho_v > 0)",
                ok: unit(self.rho_v),
            },
            ConstantCheck {
                name: "eta_s",
                value: self.eta_s,
                requirement: "0 < eta_s < 1 (after (42))",
                ok: unit(self.eta_s),
            },
        ]
    }
}

/// The premise's time scale `Δ` (s): Assumption 2 is stated for `T` at this scale.
///
/// Decision and reason: under input-gain uncertainty (`H₀ = fH`, `f ≠ 1`) the lumped
/// disturbance contains `(1−f)/f` times the reaching law, whose `sig^{v₁}(s)` with
/// `v₁ < 1` has an unbounded derivative wherever `s` crosses 0. So the pointwise `|Ṫ|` of
/// the paper's own closed loop is unbounded (an integrable singularity: `T` moves by
/// about 10⁻² across a crossing on the paper's robot), and a sampled `sup|Ṫ|` only
/// measures the integrator's step. Instead, `T = T_L + T_J` with `T_L` `χ`-Lipschitz
/// (the interpolation of `T` on a grid of spacing `Δ`, whose slopes are `T`'s difference
/// quotients over `Δ`) and `|T_J| ≤ δ` (the largest oscillation of `T` inside one grid
/// cell). The observer's comparison then holds for `|T̂ − T_L| − δ`, so its region grows
/// by `2δ` (see `fxt_proof::bounds::Regions::observer_sigma`) and its time bound is unchanged.
///
/// The decomposition holds at any `Δ`, so `Δ` is part of the premise
/// ([`DisturbanceBounds::time_scale`], `[premise] time_scale` of a gain file); this is its
/// default. A larger `Δ` moves a fast oscillation of `T` from `χ` (about its amplitude over
/// `Δ`) into `δ` (its amplitude), at the price of `δ` also holding `Δ` times the slow
/// drift. That is the trade of the sampled loop with an encoder: the quantized measurements
/// make the held torque chatter at the control rate, and `T` contains `(H⁻¹ − H₀⁻¹)τ`.
/// `fxt_synth` picks `Δ` from [`PREMISE_SCALES`] when a certificate finds the premise
/// failed (`fxt_synth` module docs).
pub const PREMISE_TIME_SCALE: f64 = 0.01;

/// The time scales (s) the probe and the a-priori estimate measure the premise at, for
/// the synthesis to choose from ([`PREMISE_TIME_SCALE`] first).
pub const PREMISE_SCALES: [f64; 4] = [PREMISE_TIME_SCALE, 0.03, 0.1, 0.3];

/// The largest premise time scale a gain file may state (s).
pub const MAX_PREMISE_TIME_SCALE: f64 = 1.0;

fn default_time_scale() -> f64 {
    PREMISE_TIME_SCALE
}

/// Bounds on the lumped disturbance (Assumptions 1–2), per coordinate, on the premise
/// window.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct DisturbanceBounds {
    /// `χ̄ᵢ ≥ |Tᵢ|` (Assumption 1).
    pub t_max: Vec<f64>,
    /// `χᵢ`: the rate of `Tᵢ` at the time scale [`PREMISE_TIME_SCALE`] (Assumption 2).
    pub t_rate_max: Vec<f64>,
    /// `δᵢ`: the oscillation of `Tᵢ` within one time-scale cell (0 for a smooth `T` at a
    /// vanishing scale).
    #[serde(default)]
    pub t_jump: Vec<f64>,
    /// `Δ` (s): the time scale `t_rate_max` and `t_jump` are stated at
    /// ([`PREMISE_TIME_SCALE`] unless the gain file says otherwise).
    #[serde(default = "default_time_scale")]
    pub time_scale: f64,
}

impl DisturbanceBounds {
    /// `δᵢ` (0 where not given).
    pub fn jump(&self, i: usize) -> f64 {
        self.t_jump.get(i).copied().unwrap_or(0.0)
    }
}
