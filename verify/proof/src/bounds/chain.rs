//! The settling bound to an accuracy target: what `verify synthesize` budgets and
//! `verify certify` checks.
//!
//! **Premise.** Assumption 2 (`|Ṫᵢ| ≤ χᵢ`) is required on the window `[t_w, ∞)` with
//! `t_w = T_v + T_m` (tightest bounds), and the fixed-time argument is restarted at
//! `t_w`. Decision and reason: the paper lumps the input-gain uncertainty (`H₀ = fH`)
//! into `T`, so `T = (f−1)u + …` contains the commanded acceleration `u` itself — which
//! contains `−T̂` and the reaching law. While the observer converges from `T̂(0) = 0` and
//! while `s` is driven to its region, `u` moves fast and `|Ṫ|` is a multiple of the gains
//! (measured on the paper's robot with gains of order 10–100: `sup|Ṫ|` is 6.8·10³ on
//! `[0, ∞)`, 1.6·10² on `[T_v, ∞)`, 2.6 on `[T_v + T_m, ∞)`). A premise covering that
//! transient grows with the gains that are meant to shrink the regions, so no gain set
//! would meet a small accuracy. The theorem is used from `t_w` on, where the paper's
//! bounds say the transient is over; what happens before `t_w` is not covered by it, and
//! the certificate checks the premise on exactly this window along every run.
//!
//! **Chain** (per coordinate, every phase a fixed-time statement from any state):
//!
//! ```text
//! t ≥ t_w + T_v              |σ| ≤ σ̄  = observer region with χ            (direct system)
//! t ≥ t_w + T_v + T_m        |s| ≤ θ  = (34) with Π = |s|σ̄
//! t ≥ t_w + T_v + T_m + T_e  |e| ≤ ē  = sliding region with θ, and ≤ ε if ē ≤ ε
//! ```
//!
//! `T_e = max(T_e1, T_e2) + ∫_ε^{ω_e} dx/(η_s F(x))` (the second term only when
//! `ε < ω_e`, see [`super::sliding`]). The settling bound is `t_w + T_v + T_m + T_e`; its
//! `tightest` uses the tightest closed form of every phase, `exact` the exact least bounds
//! (with the same window `t_w`).

use super::{bounds, regions, sliding, Bounds, DisturbanceBounds, ProofConstants, Regions};
use fxt_control::paper::PaperGains;
use serde::{Deserialize, Serialize};

/// One coordinate of the chain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainCoordinate {
    /// Accuracy target `ε` (rad or m).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub accuracy: f64,
    /// Start of the premise window `t_w` (s).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub window_start: f64,
    /// `χ` on the window (Assumption 2).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub t_rate_max: f64,
    /// Observer region `σ̄`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub observer_region: f64,
    /// Reaching region `θ`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub reaching_region: f64,
    /// Sliding region `ē`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub sliding_region: f64,
    /// `ē ≤ ε`.
    pub meets_accuracy: bool,
    /// `T_v`, tightest and exact (s).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub observer_time: [f64; 2],
    /// `T_m`, tightest and exact (s).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub reaching_time: [f64; 2],
    /// `T_e` to `ε`, tightest and exact (s).
    #[serde(serialize_with = "fxt_sim::json::numbers")]
    pub sliding_time: [f64; 2],
    /// `∫_ε^{ω_e} dx/(η_s F(x))`, included in `sliding_time` (s).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub inner_time: f64,
    /// `t_w + T_v + T_m + T_e`, tightest (s).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub settling_bound: f64,
    /// The same with the exact least bounds (s).
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub settling_bound_exact: f64,
}

/// The chain for every coordinate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    /// What the settling bound is.
    pub definition: String,
    /// Which bound the budget is compared with.
    pub budget_against: String,
    /// Per coordinate.
    pub coordinates: Vec<ChainCoordinate>,
}

impl Chain {
    /// The settling bounds (tightest), per coordinate.
    pub fn settling_bounds(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.settling_bound).collect()
    }

    /// Every coordinate meets its accuracy target.
    pub fn meets_accuracy(&self) -> bool {
        self.coordinates.iter().all(|c| c.meets_accuracy)
    }
}

/// The chain of gains `g` under premise `d` for targets `accuracy` (one per coordinate),
/// with the bounds and regions it is built from.
pub fn accuracy_chain<const N: usize>(
    g: &PaperGains<N>,
    k: &ProofConstants,
    d: &DisturbanceBounds,
    accuracy: &[f64],
) -> (Chain, Bounds, Regions) {
    let b = bounds(g, k);
    let r = regions(g, k, d);
    let coordinates = (0..N)
        .map(|i| {
            let eps = accuracy[i];
            let inner = sliding::inner_time(&g.surface, i, k.eta_s, eps);
            let te = |v: &[f64], w: &[f64]| v[i].max(w[i]) + inner;
            let tv = [b.observer.tightest[i], b.observer.exact[i]];
            let tm = [b.reaching.tightest[i], b.reaching.exact[i]];
            let tes = [
                te(&b.sliding_e1.tightest, &b.sliding_e2.tightest),
                te(&b.sliding_e1.exact, &b.sliding_e2.exact),
            ];
            let window = tv[0] + tm[0];
            ChainCoordinate {
                accuracy: eps,
                window_start: window,
                t_rate_max: d.t_rate_max[i],
                observer_region: r.observer_sigma[i],
                reaching_region: r.reaching_s[i],
                sliding_region: r.sliding_e[i],
                meets_accuracy: r.sliding_e[i] <= eps,
                observer_time: tv,
                reaching_time: tm,
                sliding_time: tes,
                inner_time: inner,
                settling_bound: window + tv[0] + tm[0] + tes[0],
                settling_bound_exact: window + tv[1] + tm[1] + tes[1],
            }
        })
        .collect();
    (
        Chain {
            definition: "t_w + T_v + T_m + T_e(eps) with the premise window start t_w = T_v + T_m; every phase tightest".into(),
            budget_against: "tightest".into(),
            coordinates,
        },
        b,
        r,
    )
}
