//! `verify synthesize`: gains that meet every constraint and a settling-time budget, at
//! minimum effort, by conic programming (Clarabel).
//!
//! # Formulation
//!
//! Per coordinate (the bounds of one coordinate depend only on its own gains, so the
//! problem separates), with the exponents and the gains that no bound involves fixed from a
//! template (default: Table 2 with `B₁` moved inside its bound), the decision variables are
//! the ten gains of [`DECISION`]: `K₄, L₁, L₂` (reaching), `K₁, K₂, K₃` (surface),
//! `α_s, β_s, K_s, k₁` (observer), each in `[gain_min, gain_max]`.
//!
//! The budget constraint is `T_v + T_m + max(T_e1, T_e2) ≤ budget`
//! ([`Bounds::settling`](crate::bounds::Bounds::settling)), each phase the max over its
//! forms of a bound that is convex in the gains, because every comparison system
//! [`Comparison`](crate::bounds::Comparison) has coefficients `a, b, c` that are positive
//! multiples of single gains (or of `K_v2 = min(β_s2^q, 1)`, `K_v3 = min(2K_s, 2k₁)`,
//! `K_v4 = min(2α_s, 2^{1−p})` — concave, entered through epigraph variables), and
//! `∫ dV / (aV + bV^p + cV^q)` is an integral of `1/(positive affine function)`:
//!
//! * **corrected** (split) bound `ln(1 + a/c)/(a(1−q)) + 1/(b(p−1))`: the `κ/b` term is one
//!   rotated second-order cone `τ·b ≥ 1` (exact). The log term is `∫₀¹ dw/(aw + c)/(1−q)`,
//!   replaced by its **trapezoid sum** on a graded grid `0, w*·10⁻³ … 1` (geometric, ratio
//!   `ratio_w`, around the knee `w* = c/a` of a reference point): the integrand is convex in
//!   `w`, so the trapezoid sum is an upper bound (conservative) and second-order accurate
//!   — better than the left Riemann sum, which is also conservative but first order.
//!   Each node is one cone `τⱼ·(awⱼ + c) ≥ 1`.
//! * **exact** least bound `T* = (1/(1−q))∫₀^∞ du/(c + au + bu^m)` (`u = V^{1−q}`,
//!   `m = (p−q)/(1−q)`): integrand decreasing in `u`, so a **left Riemann sum** on a graded
//!   geometric grid from `u₁ = 10⁻²·(first knee)` to `U = 10²·(last knee)` (ratio `ratio_u`)
//!   is an upper bound; the head `[0, u₁]` is bounded by dropping `b` (a trapezoid in
//!   `w = u/u₁`, convex) and the tail `[U, ∞)` by dropping `c`, which gives
//!   `(1/(m−1))∫₀¹ dw/(aw + bU^{m−1})` (trapezoid again). For `a = 0` (`T_e2`) the bound
//!   has the Beta closed form `κ/(b^θc^{1−θ})`, exact in one power cone.
//!
//! **Scaling.** Gains are scaled by a reference point and every cone is normalised so that
//! its affine argument is 1 at the reference ([`conic::Program::sum_leq`]); the grids are
//! placed around the reference's knees, so no cone carries a weight many decades below the
//! others (a uniform grid over a wide range of `ln V` leaves Clarabel "almost solved").
//! The problem is re-solved with the grid and scaling re-centred on the previous solution
//! until the objective changes by less than `10⁻⁴` (at most `max_rounds`). Every round's
//! solution is feasible for its own conservative surrogate, hence for the true bound.
//!
//! **Re-check.** The result is re-evaluated with the closed-form corrected bounds and the
//! quadrature `T*` of [`crate::bounds`], and every constraint of [`crate::check`] is
//! checked on the file as written, before it is reported. If the budget cannot be met
//! (with gains ≤ `gain_max`), the closest budget that can be met is reported: the minimum
//! of the surrogate settling time, found by the same program with objective `T` instead of
//! effort.
//!
//! **Effort measures** ([`Objective`]): `sum` (default) `Σᵢ Σₖ wₖ·gainᵢₖ` with weights
//! `wₖ = 1` unless given (`--weights K4=2,L1=0.5,…`), or `max`, the largest weighted gain.
//! `--against exact` synthesises against `T*` and reports the effort saved relative to the
//! corrected bound.
//!
//! Debugging: `FXT_SYNTH_DEBUG=1` logs every round's Clarabel status, `FXT_CLARABEL_VERBOSE=1`
//! prints Clarabel's own log.

// Negated comparisons (`!(x <= budget)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod conic;

use crate::bounds::{self, ProofConstants};
use crate::check;
use crate::gains_file;
use clarabel::solver::SolverStatus;
use conic::{combine, eval, Lin, Program, Term};
use fxt_control::paper::PaperGains;
use fxt_control::GainSet;
use serde::Serialize;

/// The decision gains `(section, key)`, in variable order.
pub const DECISION: [(&str, &str); 10] = [
    ("reaching", "K4"),
    ("reaching", "L1"),
    ("reaching", "L2"),
    ("surface", "K1"),
    ("surface", "K2"),
    ("surface", "K3"),
    ("observer", "alpha_s"),
    ("observer", "beta_s"),
    ("observer", "K_s"),
    ("observer", "k1"),
];
const K4: usize = 0;
const L1: usize = 1;
const L2: usize = 2;
const SK1: usize = 3;
const SK2: usize = 4;
const SK3: usize = 5;
const ALPHA: usize = 6;
const BETA: usize = 7;
const KS: usize = 8;
const OK1: usize = 9;

/// Smallest variable scale relative to the largest reference gain (see `Builder::build`).
const SCALE_FLOOR: f64 = 1e-2;

/// Smallest re-centring reference relative to the starting gain (see `Builder::solve`).
const REF_FLOOR: f64 = 0.1;

/// Per-round trust region: a gain grows at most this factor over its scale in one round.
const TRUST: f64 = 1e3;

fn get<const N: usize>(g: &PaperGains<N>, k: usize, i: usize) -> f64 {
    match k {
        K4 => g.reaching.k4[i],
        L1 => g.reaching.l1[i],
        L2 => g.reaching.l2[i],
        SK1 => g.surface.k1[i],
        SK2 => g.surface.k2[i],
        SK3 => g.surface.k3[i],
        ALPHA => g.observer.alpha_s[i],
        BETA => g.observer.beta_s[i],
        KS => g.observer.k_s[i],
        _ => g.observer.k1[i],
    }
}

fn set<const N: usize>(g: &mut PaperGains<N>, k: usize, i: usize, v: f64) {
    let slot = match k {
        K4 => &mut g.reaching.k4,
        L1 => &mut g.reaching.l1,
        L2 => &mut g.reaching.l2,
        SK1 => &mut g.surface.k1,
        SK2 => &mut g.surface.k2,
        SK3 => &mut g.surface.k3,
        ALPHA => &mut g.observer.alpha_s,
        BETA => &mut g.observer.beta_s,
        KS => &mut g.observer.k_s,
        _ => &mut g.observer.k1,
    };
    slot[i] = v;
}

/// Which bound the budget applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum BoundKind {
    /// The corrected formulas (misprints fixed).
    Corrected,
    /// The exact least bound `T*`.
    Exact,
}

impl std::fmt::Display for BoundKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BoundKind::Corrected => "corrected",
            BoundKind::Exact => "exact",
        })
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Objective::Sum => "sum",
            Objective::Max => "max",
        })
    }
}

/// Effort measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// `Σ wₖ gainₖ` over decision gains and coordinates.
    Sum,
    /// `max wₖ gainₖ`.
    Max,
}

/// Settings of a synthesis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SynthOptions {
    /// Settling-time budget per coordinate (s).
    pub budget: f64,
    /// Bound the budget applies to.
    pub kind: BoundKind,
    /// Effort measure.
    pub objective: Objective,
    /// Weight of each [`DECISION`] gain.
    pub weights: [f64; 10],
    /// `γ₀`, `ρ_v`, `η_s`.
    pub constants: ProofConstants,
    /// Lower bound on every decision gain.
    pub gain_min: f64,
    /// Upper bound on every decision gain.
    pub gain_max: f64,
    /// Geometric ratio of the trapezoid grids (log terms).
    pub ratio_w: f64,
    /// Geometric ratio of the Riemann grids (exact bounds).
    pub ratio_u: f64,
    /// Maximum re-centring rounds.
    pub max_rounds: usize,
    /// Use the exact power-cone form of `T*_e2` (see `LinSystem::exact_terms`).
    pub beta_power_cone: bool,
}

impl Default for SynthOptions {
    fn default() -> Self {
        Self {
            budget: 60.0,
            kind: BoundKind::Corrected,
            objective: Objective::Sum,
            weights: [1.0; 10],
            constants: ProofConstants::default(),
            gain_min: 1e-3,
            gain_max: 1e4,
            ratio_w: 1.05,
            ratio_u: 1.02,
            max_rounds: 6,
            beta_power_cone: false,
        }
    }
}

/// The fixed data of one coordinate.
#[derive(Clone, Copy, Debug)]
struct Fixed {
    eta: f64,
    gamma: f64,
    mu: f64,
    b1: f64,
    g1: f64,
    v1: f64,
    v2: f64,
    l3: f64,
}

/// Variable layout of one coordinate's program.
struct Layout {
    z: [usize; 10],
    /// Scale of each decision gain: physical gain = `scale[j]·x[z[j]]`.
    scale: [f64; 10],
    tv: usize,
    tm: usize,
    te: usize,
}

/// A comparison system with linear coefficients (`a = None` for `a ≡ 0`).
struct LinSystem {
    a: Option<Lin>,
    b: Lin,
    c: Lin,
    p: f64,
    q: f64,
}

/// Trapezoid nodes and weights for `∫₀¹ dw/(aw + c)` graded at the knee `w* = c/a`.
fn lt_grid(a: f64, c: f64, ratio: f64) -> Vec<(f64, f64)> {
    let knee = if a > 0.0 { c / a } else { f64::INFINITY };
    let mut w = vec![0.0];
    if knee >= 1e3 {
        // aw ≤ 10⁻³c: one left-Riemann cell, ∫ ≤ 1/c (near-duplicate cones stall Clarabel).
        return vec![(0.0, 1.0)];
    } else if knee >= 1.0 {
        let n = (32.0 / knee).ceil().clamp(2.0, 32.0) as usize;
        w.extend((1..=n).map(|k| k as f64 / n as f64));
    } else {
        let lo = knee * 1e-3;
        let n = ((1.0 / lo).ln() / ratio.ln()).ceil().max(1.0) as usize;
        w.extend((0..=n).map(|k| lo * (1.0 / lo).powf(k as f64 / n as f64)));
        *w.last_mut().unwrap() = 1.0;
    }
    trapezoid(&w)
}

fn trapezoid(w: &[f64]) -> Vec<(f64, f64)> {
    let n = w.len();
    (0..n)
        .map(|j| {
            let left = if j > 0 { w[j] - w[j - 1] } else { 0.0 };
            let right = if j + 1 < n { w[j + 1] - w[j] } else { 0.0 };
            (w[j], 0.5 * (left + right))
        })
        .collect()
}

impl LinSystem {
    /// Conservative surrogate terms of the split (corrected) bound.
    fn split_terms(&self, x_ref: &[f64], ratio_w: f64) -> Vec<Term> {
        let mut t = vec![Term::Recip {
            w: 1.0 / (self.p - 1.0),
            den: self.b.clone(),
        }];
        match &self.a {
            None => t.push(Term::Recip {
                w: 1.0 / (1.0 - self.q),
                den: self.c.clone(),
            }),
            Some(a) => {
                for (wj, om) in lt_grid(eval(a, x_ref), eval(&self.c, x_ref), ratio_w) {
                    t.push(Term::Recip {
                        w: om / (1.0 - self.q),
                        den: combine(&[(wj, a), (1.0, &self.c)]),
                    });
                }
            }
        }
        t
    }

    /// Conservative surrogate terms of the exact least bound `T*`.
    ///
    /// With `a ≡ 0` (`T_e2`) `T*` has the Beta closed form `κ/(b^θ c^{1−θ})`, exact in a
    /// power cone ([`Term::PowRecip`], `beta_power_cone = true`); by default the same
    /// Riemann construction as for `a > 0` is used instead, because the power cone next to
    /// thousands of second-order cones made Clarabel 0.10 stall ("insufficient progress")
    /// once the grid is re-centred.
    fn exact_terms(&self, x_ref: &[f64], o: &SynthOptions) -> Vec<Term> {
        let (p, q) = (self.p, self.q);
        if self.a.is_none() && o.beta_power_cone {
            let theta = (1.0 - q) / (p - q);
            let kappa = std::f64::consts::PI / ((p - q) * (std::f64::consts::PI * theta).sin());
            return vec![Term::PowRecip {
                w: kappa,
                x: self.b.clone(),
                y: self.c.clone(),
                theta,
            }];
        }
        let zero: Lin = Vec::new();
        let a = self.a.as_ref().unwrap_or(&zero);
        let (a0, b0, c0) = (eval(a, x_ref), eval(&self.b, x_ref), eval(&self.c, x_ref));
        let m = (p - q) / (1.0 - q);
        let k = 1.0 / (1.0 - q);
        let ub = (c0 / b0).powf(1.0 / m);
        let (lo_knee, hi_knee) = if a0 > 0.0 {
            ((c0 / a0).min(ub), ub.max((a0 / b0).powf(1.0 / (m - 1.0))))
        } else {
            (ub, ub)
        };
        let (u1, uu) = (lo_knee * 1e-2, hi_knee * 1e2);
        let mut t = Vec::new();
        // Head [0, u1]: drop b; u1 ∫₀¹ dw/(c + a u1 w), trapezoid (convex in w).
        for (wj, om) in lt_grid(a0 * u1, c0, o.ratio_w) {
            t.push(Term::Recip {
                w: k * u1 * om,
                den: combine(&[(1.0, &self.c), (u1 * wj, a)]),
            });
        }
        // Middle: left Riemann sum on a geometric grid (integrand decreasing in u).
        let n = ((uu / u1).ln() / o.ratio_u.ln()).ceil().max(1.0) as usize;
        let node = |j: usize| u1 * (uu / u1).powf(j as f64 / n as f64);
        for j in 0..n {
            let (u, du) = (node(j), node(j + 1) - node(j));
            t.push(Term::Recip {
                w: k * du,
                den: combine(&[(1.0, &self.c), (u, a), (u.powf(m), &self.b)]),
            });
        }
        // Tail [U, ∞): drop c; (1/(m−1)) ∫₀¹ dw/(a w + b U^{m−1}), trapezoid.
        let um = uu.powf(m - 1.0);
        for (wj, om) in lt_grid(a0, b0 * um, o.ratio_w) {
            t.push(Term::Recip {
                w: k * om / (m - 1.0),
                den: combine(&[(wj, a), (um, &self.b)]),
            });
        }
        t
    }

    fn terms(&self, kind: BoundKind, x_ref: &[f64], o: &SynthOptions) -> Vec<Term> {
        match kind {
            BoundKind::Corrected => self.split_terms(x_ref, o.ratio_w),
            BoundKind::Exact => self.exact_terms(x_ref, o),
        }
    }
}

/// What one coordinate's program minimises.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Goal {
    /// Effort subject to the budget.
    Effort,
    /// Settling time (to find the closest feasible budget).
    Time,
}

/// Result of one coordinate.
#[derive(Clone, Debug, Serialize)]
pub struct CoordResult {
    /// Coordinate.
    pub index: usize,
    /// Decision gains in [`DECISION`] order.
    pub gains: Vec<f64>,
    /// Settling time of the conic surrogate (≥ the true bound).
    pub surrogate_settling: f64,
    /// The true bound (closed-form corrected or quadrature `T*`) at the solution.
    pub true_settling: f64,
    /// Clarabel status of the last accepted round.
    pub status: String,
    /// Rounds solved.
    pub rounds: usize,
    /// Second-order and power cones in the last program.
    pub cones: usize,
    /// Interior-point iterations, summed over rounds.
    pub iterations: u32,
}

struct Builder<'a> {
    fixed: Fixed,
    /// The template restricted to this coordinate.
    template: PaperGains<1>,
    o: &'a SynthOptions,
    kind: BoundKind,
}

impl Builder<'_> {
    /// The true settling bound (of `self.kind`) of this coordinate with decision gains `g`.
    fn true_settling(&self, g: &[f64; 10]) -> f64 {
        let mut t = self.template;
        for (j, v) in g.iter().enumerate() {
            set(&mut t, j, 0, *v);
        }
        let s = bounds::bounds(&t, &self.o.constants).settling();
        match self.kind {
            BoundKind::Corrected => s.corrected[0],
            BoundKind::Exact => s.exact[0],
        }
    }

    /// Builds the program around the reference gains `refg` (physical values).
    fn build(&self, refg: &[f64; 10], goal: Goal, time_scale: f64) -> (Program, Layout) {
        let f = &self.fixed;
        let k = &self.o.constants;
        let mut pr = Program::default();
        let z: [usize; 10] = core::array::from_fn(|_| pr.var());
        let (kv4, kv2, kv3) = (pr.var(), pr.var(), pr.var());
        let (tv, tm, te) = (pr.var(), pr.var(), pr.var());
        let lay = Layout {
            z,
            scale: [0.0; 10],
            tv,
            tm,
            te,
        };
        // Physical value of gain j = s[j]·z[j]. The scale is the reference gain, but not
        // below SCALE_FLOOR × the largest reference gain: a gain sitting at its lower bound
        // would otherwise scale its variable (and the box) by up to 1e7 and Clarabel stalls.
        let top = refg.iter().cloned().fold(0.0, f64::max);
        let s: [f64; 10] = refg.map(|v| v.max(SCALE_FLOOR * top));
        let mut lay = lay;
        lay.scale = s;
        let g = |j: usize| -> Lin { vec![(z[j], s[j])] };
        let ol = bounds::observer_linear(f.eta, f.gamma, f.mu);
        let kv_of = |g: &[f64; 10]| {
            (
                (ol.alpha_factor * g[ALPHA]).min(ol.kv4_cap),
                (ol.beta_factor * g[BETA]).min(ol.kv2_cap),
                (ol.ks_factor * g[KS]).min(ol.k1_factor * g[OK1]),
            )
        };
        let (r4, r2, r3) = kv_of(&s);
        // K_v4 ≤ 2min(1,μ^p)α_s, ≤ cap; K_v2 ≤ ..., K_v3 ≤ ... (normalised rows).
        pr.leq(
            vec![(kv4, 1.0), (z[ALPHA], -ol.alpha_factor * s[ALPHA] / r4)],
            0.0,
        );
        pr.leq(vec![(kv4, 1.0)], ol.kv4_cap / r4);
        pr.leq(
            vec![(kv2, 1.0), (z[BETA], -ol.beta_factor * s[BETA] / r2)],
            0.0,
        );
        pr.leq(vec![(kv2, 1.0)], ol.kv2_cap / r2);
        pr.leq(vec![(kv3, 1.0), (z[KS], -ol.ks_factor * s[KS] / r3)], 0.0);
        pr.leq(vec![(kv3, 1.0), (z[OK1], -ol.k1_factor * s[OK1] / r3)], 0.0);
        for j in 0..10 {
            pr.leq(vec![(z[j], -1.0)], -self.o.gain_min / s[j]);
            // Upper bound, capped at a trust region of TRUST × the scale: a right-hand
            // side of ~1e5 makes Clarabel's dual objective huge and it stalls; a gain that
            // needs to grow further does so in the next (re-centred) round.
            pr.leq(vec![(z[j], 1.0)], (self.o.gain_max / s[j]).min(TRUST));
        }
        // Reference point (where grids are centred and cones normalised): the reference
        // gains in scaled units.
        let mut x_ref = vec![1.0; pr.n];
        for j in 0..10 {
            x_ref[z[j]] = refg[j] / s[j];
        }
        let (k4r, k2r, k3r) = kv_of(refg);
        x_ref[kv4] = k4r / r4;
        x_ref[kv2] = k2r / r2;
        x_ref[kv3] = k3r / r3;
        let kv4l: Lin = vec![(kv4, r4)];
        let kv2l: Lin = vec![(kv2, r2)];
        let kv3l: Lin = vec![(kv3, r3)];
        // Forms: multipliers from the bounds module (unit base coefficients).
        let obs = bounds::observer_forms(
            1.0,
            1.0,
            1.0,
            0.5 * (f.eta + 1.0),
            0.5 * (f.gamma + 1.0),
            k.rho_v,
        );
        let obs: Vec<LinSystem> = obs
            .iter()
            .map(|u| LinSystem {
                a: Some(combine(&[(u.a, &kv3l)])),
                b: combine(&[(u.b, &kv4l)]),
                c: combine(&[(u.c, &kv2l)]),
                p: u.p,
                q: u.q,
            })
            .collect();
        let (f1, f2) = bounds::reaching_factors(f.v1, f.v2, f.l3);
        let k5 = combine(&[(2.0, &g(K4))]);
        let lam1 = combine(&[(f1, &g(L1))]);
        let lam2 = combine(&[(f2, &g(L2))]);
        let rea = bounds::reaching_forms(
            1.0,
            1.0,
            1.0,
            0.5 * (f.v2 + 1.0),
            0.5 * (f.v1 + 1.0),
            k.gamma0,
        );
        let rea: Vec<LinSystem> = rea
            .iter()
            .map(|u| LinSystem {
                a: Some(combine(&[(u.a, &k5)])),
                b: combine(&[(u.b, &lam2)]),
                c: combine(&[(u.c, &lam1)]),
                p: u.p,
                q: u.q,
            })
            .collect();
        let e1u = bounds::sliding_e1_system(1.0, 1.0, 1.0, f.b1, f.g1);
        let e1 = LinSystem {
            a: Some(combine(&[(e1u.a, &g(SK1))])),
            b: combine(&[(e1u.b, &g(SK2))]),
            c: combine(&[(e1u.c, &g(SK3))]),
            p: e1u.p,
            q: e1u.q,
        };
        let e2u = bounds::sliding_e2_system(1.0, 1.0, f.b1, f.g1, k.eta_s);
        let e2 = LinSystem {
            a: None,
            b: combine(&[(e2u.b, &g(SK2))]),
            c: combine(&[(e2u.c, &g(SK3))]),
            p: e2u.p,
            q: e2u.q,
        };
        for sys in &obs {
            let t = sys.terms(self.kind, &x_ref, self.o);
            pr.sum_leq(&t, tv, time_scale, &x_ref);
        }
        for sys in &rea {
            let t = sys.terms(self.kind, &x_ref, self.o);
            pr.sum_leq(&t, tm, time_scale, &x_ref);
        }
        for sys in [&e1, &e2] {
            let t = sys.terms(self.kind, &x_ref, self.o);
            pr.sum_leq(&t, te, time_scale, &x_ref);
        }
        match goal {
            Goal::Effort => {
                // Budget (with a 1e-7 relative margin for solver tolerance).
                pr.leq(
                    vec![(tv, 1.0), (tm, 1.0), (te, 1.0)],
                    self.o.budget * (1.0 - 1e-7) / time_scale,
                );
                let w = &self.o.weights;
                let scale: f64 = (0..10).map(|j| w[j] * s[j]).sum::<f64>().max(1e-300);
                match self.o.objective {
                    Objective::Sum => {
                        for j in 0..10 {
                            pr.c[z[j]] = w[j] * s[j] / scale;
                        }
                    }
                    Objective::Max => {
                        let top = pr.var();
                        let mx = (0..10).map(|j| w[j] * s[j]).fold(0.0, f64::max);
                        for j in 0..10 {
                            if w[j] > 0.0 {
                                pr.leq(vec![(z[j], w[j] * s[j] / mx), (top, -1.0)], 0.0);
                            }
                        }
                        pr.c[top] = 1.0;
                    }
                }
            }
            Goal::Time => {
                pr.c[tv] = 1.0;
                pr.c[tm] = 1.0;
                pr.c[te] = 1.0;
            }
        }
        (pr, lay)
    }

    /// Re-centred rounds; `None` if even the first round fails.
    fn solve(&self, start: [f64; 10], goal: Goal) -> Option<CoordResult> {
        let start0 = start.map(|v| v.clamp(self.o.gain_min, self.o.gain_max));
        let mut refg = start0;
        let mut best: Option<CoordResult> = None;
        let mut prev_obj = f64::NAN;
        let mut iterations = 0;
        for round in 0..self.o.max_rounds {
            let time_scale = match goal {
                Goal::Effort => self.o.budget,
                Goal::Time => best
                    .as_ref()
                    .map_or(self.o.budget, |b| b.surrogate_settling),
            };
            let (pr, lay) = self.build(&refg, goal, time_scale);
            let sol = pr.solve();
            iterations += sol.iterations;
            let accepted = matches!(
                sol.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            );
            if std::env::var_os("FXT_SYNTH_DEBUG").is_some() {
                eprintln!(
                    "synth debug: goal {goal:?} round {round}: {:?}, {} iterations, {} cones",
                    sol.status, sol.iterations, pr.n_cones
                );
            }
            if !accepted {
                break;
            }
            let gains: [f64; 10] = core::array::from_fn(|j| {
                (lay.scale[j] * sol.x[lay.z[j]]).clamp(self.o.gain_min, self.o.gain_max)
            });
            let settle = (sol.x[lay.tv] + sol.x[lay.tm] + sol.x[lay.te]) * time_scale;
            // Accept a round only if the true bound confirms the surrogate (it is
            // conservative, so this fails only on solver inaccuracy).
            let truth = self.true_settling(&gains);
            if !(truth <= settle * (1.0 + 1e-6))
                || (goal == Goal::Effort && !(truth <= self.o.budget))
            {
                break;
            }
            let at_trust = (0..10)
                .any(|j| gains[j] >= 0.999 * TRUST * lay.scale[j] && gains[j] < self.o.gain_max);
            let obj: f64 = match goal {
                Goal::Effort => effort(&gains, &self.o.weights, self.o.objective),
                Goal::Time => settle,
            };
            best = Some(CoordResult {
                index: 0,
                gains: gains.to_vec(),
                surrogate_settling: settle,
                true_settling: truth,
                status: format!("{:?}", sol.status),
                rounds: round + 1,
                cones: pr.n_cones,
                iterations,
            });
            let converged = !at_trust && (obj - prev_obj).abs() <= 1e-4 * obj.abs();
            prev_obj = obj;
            // Re-centre on the solution, but not below REF_FLOOR × the start: a gain that
            // went to its lower bound has almost no effect on the bound there, and grids
            // and cone normalisations centred on it make the next program degenerate
            // (Clarabel stalls). The surrogate stays conservative for any centre.
            refg = core::array::from_fn(|j| gains[j].max(REF_FLOOR * start0[j]));
            if converged {
                break;
            }
        }
        best
    }
}

fn effort(g: &[f64], w: &[f64; 10], o: Objective) -> f64 {
    match o {
        Objective::Sum => g.iter().zip(w).map(|(g, w)| g * w).sum(),
        Objective::Max => g.iter().zip(w).map(|(g, w)| g * w).fold(0.0, f64::max),
    }
}

/// Outcome of a synthesis.
#[derive(Clone, Debug, Serialize)]
pub struct Synthesis<const N: usize> {
    /// Bound the budget was applied to.
    pub kind: BoundKind,
    /// The gain set (template with the decision gains replaced), if the budget was met.
    #[serde(skip)]
    pub gains: Option<PaperGains<N>>,
    /// Per coordinate.
    pub coordinates: Vec<CoordResult>,
    /// Effort of the result (sum or max over coordinates of the per-coordinate measure).
    pub effort: Option<f64>,
    /// Re-checked settling bounds of the result (corrected and exact, per coordinate).
    pub settling: Option<bounds::Settling>,
    /// If the budget cannot be met: the smallest budget this method meets.
    pub closest_budget: Option<f64>,
    /// Per coordinate: the minimal surrogate settling time (only when infeasible).
    pub minimal_settling: Option<Vec<f64>>,
}

/// Why a synthesis could not start.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// Bad option value.
    #[error("{0}")]
    Option(String),
    /// The template's fixed gains violate a range.
    #[error("template: {0}")]
    Template(String),
    /// Gain-file error (template). Boxed: the error is large.
    #[error(transparent)]
    GainFile(Box<gains_file::GainFileError>),
    /// Unknown model.
    #[error("unknown model \"{0}\"; generated models: {1}")]
    UnknownModel(String, String),
}

impl From<gains_file::GainFileError> for SynthError {
    fn from(e: gains_file::GainFileError) -> Self {
        Self::GainFile(Box::new(e))
    }
}

/// Prepares a template: `B₁` is moved to half its bound if outside `[0, 2(g₂−1)/π)`;
/// every other range on the non-decision fields must hold. Returns the notes.
pub fn prepare_template<const N: usize>(t: &mut PaperGains<N>) -> Result<Vec<String>, SynthError> {
    let mut notes = Vec::new();
    let mut moved = Vec::new();
    for i in 0..N {
        let lim = bounds::b1_limit(t.surface.g2[i]);
        let b = t.surface.big_b1[i];
        if !(b >= 0.0 && b < lim) {
            t.surface.big_b1[i] = 0.5 * lim;
            moved.push(format!(
                "B1[{i}] = {b} -> {:.6} (bound {lim:.6})",
                0.5 * lim
            ));
        }
    }
    if !moved.is_empty() {
        notes.push(format!(
            "template B1 outside [0, 2(g2-1)/pi), moved to half the bound: {}",
            moved.join(", ")
        ));
    }
    let decision_fields: Vec<&str> = DECISION.iter().map(|(_, k)| *k).collect();
    let mut probe = *t;
    for i in 0..N {
        for j in 0..10 {
            set(&mut probe, j, i, 1.0);
        }
    }
    let bad: Vec<String> = check::constraints(&probe, &ProofConstants::default())
        .into_iter()
        .filter(|c| !c.ok && c.group != "constants" && !decision_fields.contains(&c.field.as_str()))
        .map(|c| format!("{} = {}", c.name, c.value))
        .collect();
    if !bad.is_empty() {
        return Err(SynthError::Template(bad.join("; ")));
    }
    Ok(notes)
}

/// Synthesises gains for `N` coordinates from the (prepared) template.
pub fn synthesize<const N: usize>(
    template: &PaperGains<N>,
    o: &SynthOptions,
) -> Result<Synthesis<N>, SynthError> {
    if !(o.budget.is_finite() && o.budget > 0.0) {
        return Err(SynthError::Option(format!(
            "--budget {} must be finite and > 0",
            o.budget
        )));
    }
    if !(o.gain_min > 0.0 && o.gain_max > o.gain_min && o.gain_max.is_finite()) {
        return Err(SynthError::Option(
            "need 0 < gain_min < gain_max < inf".into(),
        ));
    }
    if o.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
        || o.weights.iter().all(|w| *w == 0.0)
    {
        return Err(SynthError::Option(
            "weights must be finite, >= 0 and not all 0".into(),
        ));
    }
    if let Some(c) = o.constants.checks().into_iter().find(|c| !c.ok) {
        return Err(SynthError::Option(format!(
            "{} = {}: {}",
            c.name, c.value, c.requirement
        )));
    }
    let mut coords = Vec::new();
    let mut infeasible = Vec::new();
    let mut minimal = Vec::new();
    for i in 0..N {
        let fixed = Fixed {
            eta: template.observer.eta[i],
            gamma: template.observer.gamma[i],
            mu: template.observer.mu[i],
            b1: template.surface.b1[i],
            g1: template.surface.g1[i],
            v1: template.reaching.v1[i],
            v2: template.reaching.v2[i],
            l3: template.reaching.l3[i],
        };
        let b = Builder {
            fixed,
            template: gains_file::resize::<1, 1>(&coordinate(template, i)),
            o,
            kind: o.kind,
        };
        let start: [f64; 10] = core::array::from_fn(|j| get(template, j, i));
        let mut r = b.solve(start, Goal::Effort);
        if r.is_none() {
            // Infeasible from the template's grid: find the fastest gains, then retry from there.
            let fast = b.solve(start, Goal::Time);
            match fast {
                Some(f) if f.surrogate_settling <= o.budget * (1.0 - 1e-6) => {
                    let s: [f64; 10] = core::array::from_fn(|j| f.gains[j]);
                    r = b.solve(s, Goal::Effort);
                    minimal.push(f.surrogate_settling);
                }
                Some(f) => {
                    minimal.push(f.surrogate_settling);
                    infeasible.push(i);
                }
                None => {
                    minimal.push(f64::NAN);
                    infeasible.push(i);
                }
            }
        } else {
            minimal.push(f64::NAN);
        }
        if let Some(mut r) = r {
            r.index = i;
            coords.push(r);
        } else if !infeasible.contains(&i) {
            infeasible.push(i);
        }
    }
    if !infeasible.is_empty() {
        // Closest budget: the largest minimal settling time, rounded up (4 significant digits).
        let worst = minimal
            .iter()
            .cloned()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let closest = if worst > 0.0 {
            Some(round_up(worst * (1.0 + 1e-6), 4))
        } else {
            None
        };
        return Ok(Synthesis {
            kind: o.kind,
            gains: None,
            coordinates: coords,
            effort: None,
            settling: None,
            closest_budget: closest,
            minimal_settling: Some(minimal),
        });
    }
    let mut g = *template;
    for r in &coords {
        for j in 0..10 {
            set(&mut g, j, r.index, r.gains[j]);
        }
    }
    let b = bounds::bounds(&g, &o.constants);
    let per: Vec<f64> = coords
        .iter()
        .map(|r| effort(&r.gains, &o.weights, o.objective))
        .collect();
    let total = match o.objective {
        Objective::Sum => per.iter().sum(),
        Objective::Max => per.iter().cloned().fold(0.0, f64::max),
    };
    Ok(Synthesis {
        kind: o.kind,
        gains: Some(g),
        coordinates: coords,
        effort: Some(total),
        settling: Some(b.settling()),
        closest_budget: None,
        minimal_settling: None,
    })
}

/// Coordinate `i` of `g` as a one-coordinate gain set.
fn coordinate<const N: usize>(g: &PaperGains<N>, i: usize) -> PaperGains<1> {
    let mut out = gains_file::resize::<N, 1>(g);
    gains_file::copy_coordinate(g, i, &mut out, 0);
    out
}

/// `x` rounded up to `digits` significant digits.
fn round_up(x: f64, digits: i32) -> f64 {
    let e = x.abs().log10().floor() as i32 - digits + 1;
    let f = 10f64.powi(e);
    (x / f).ceil() * f
}

/// Whether a synthesized gain set meets the budget and every constraint (the re-check).
pub fn recheck<const N: usize>(
    g: &PaperGains<N>,
    o: &SynthOptions,
) -> Result<bounds::Settling, String> {
    let failed: Vec<String> = check::constraints(g, &o.constants)
        .into_iter()
        .filter(|c| !c.ok)
        .map(|c| format!("{} = {}", c.name, c.value))
        .collect();
    if !failed.is_empty() {
        return Err(format!("constraints violated: {}", failed.join("; ")));
    }
    if g.observer.violations().next().is_some() {
        return Err("observer gains violate a range".into());
    }
    let s = bounds::bounds(g, &o.constants).settling();
    let v = match o.kind {
        BoundKind::Corrected => &s.corrected,
        BoundKind::Exact => &s.exact,
    };
    if let Some((i, t)) = v.iter().enumerate().find(|(_, t)| !(**t <= o.budget)) {
        return Err(format!(
            "coordinate {i}: {:?} settling bound {t} s exceeds the budget {} s",
            o.kind, o.budget
        ));
    }
    Ok(s)
}

/// Arguments of `verify synthesize`.
#[derive(clap::Args, Clone, Debug)]
pub struct SynthArgs {
    /// Model name (see `verify models`).
    #[arg(long, default_value = "paper_robot")]
    pub model: String,
    /// Settling-time budget per coordinate (s): T_v + T_m + max(T_e1, T_e2).
    #[arg(long)]
    pub budget: f64,
    /// Write the gain file here (TOML, loadable by `verify check`).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Bound the budget applies to; `exact` also runs `corrected` and reports the gain saved.
    #[arg(long, value_enum, default_value_t = BoundKind::Corrected)]
    pub against: BoundKind,
    /// Effort measure: weighted sum of the decision gains, or the largest weighted gain.
    #[arg(long, value_enum, default_value_t = Objective::Sum)]
    pub objective: Objective,
    /// Weights of the decision gains, e.g. `K4=2,L1=0.5` (default 1 each).
    #[arg(long, value_delimiter = ',')]
    pub weights: Vec<String>,
    /// Template gain file for the exponents and the gains no bound involves (default:
    /// Table 2 with B1 moved inside its bound).
    #[arg(long)]
    pub template: Option<std::path::PathBuf>,
    /// gamma0 of (27)-(29).
    #[arg(long, default_value_t = 0.5)]
    pub gamma0: f64,
    /// rho_v of (A12)-(A14).
    #[arg(long, default_value_t = 0.5)]
    pub rho_v: f64,
    /// eta_s of (42)-(43).
    #[arg(long, default_value_t = 0.5)]
    pub eta_s: f64,
    /// Lower bound on every decision gain.
    #[arg(long, default_value_t = 1e-3)]
    pub min_gain: f64,
    /// Upper bound on every decision gain.
    #[arg(long, default_value_t = 1e4)]
    pub max_gain: f64,
    /// Against `exact`: use the exact power-cone form of T*_e2 (Beta closed form) instead of
    /// its Riemann surrogate (can make Clarabel stall; see the module docs).
    #[arg(long)]
    pub beta_power_cone: bool,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The report of `verify synthesize`.
#[derive(Clone, Debug, Serialize)]
pub struct SynthReport {
    /// The budget was met and the result re-checked.
    pub ok: bool,
    /// Model.
    pub model: String,
    /// Budget (s).
    pub budget: f64,
    /// Options.
    pub options: SynthOptions,
    /// Decision gains, `section.key` in [`DECISION`] order.
    pub decision: Vec<String>,
    /// Result against the requested bound.
    pub result: serde_json::Value,
    /// For `--against exact`: the corrected-bound synthesis and the effort saved.
    pub comparison: Option<serde_json::Value>,
    /// Template notes.
    pub notes: Vec<String>,
    /// File written.
    pub out: Option<String>,
}

fn parse_weights(items: &[String]) -> Result<[f64; 10], SynthError> {
    let mut w = [1.0; 10];
    for it in items.iter().filter(|s| !s.is_empty()) {
        let (k, v) = it.split_once('=').ok_or_else(|| {
            SynthError::Option(format!("--weights entry `{it}` is not KEY=VALUE"))
        })?;
        let j = DECISION
            .iter()
            .position(|(_, key)| *key == k.trim())
            .ok_or_else(|| {
                let keys: Vec<&str> = DECISION.iter().map(|(_, k)| *k).collect();
                SynthError::Option(format!(
                    "--weights: unknown gain `{k}`; decision gains: {}",
                    keys.join(", ")
                ))
            })?;
        w[j] = v
            .trim()
            .parse()
            .map_err(|_| SynthError::Option(format!("--weights: `{v}` is not a number")))?;
    }
    Ok(w)
}

fn synthesis_json<const N: usize>(s: &Synthesis<N>) -> serde_json::Value {
    let mut v = serde_json::to_value(s).unwrap_or_default();
    if let Some(g) = &s.gains {
        let mut m = serde_json::Map::new();
        for (j, (sec, key)) in DECISION.iter().enumerate() {
            m.insert(
                format!("{sec}.{key}"),
                serde_json::json!((0..N).map(|i| get(g, j, i)).collect::<Vec<_>>()),
            );
        }
        v["gains"] = serde_json::Value::Object(m);
    }
    v
}

/// `verify synthesize`.
pub fn synthesize_command(a: &SynthArgs) -> Result<(), Box<dyn std::error::Error>> {
    let model = a.model.as_str();
    let r = fxt_generated::with_model!(model, m => synthesize_for::<{ m::DOF }>(a));
    let r = r.ok_or_else(|| SynthError::UnknownModel(a.model.clone(), check::model_names()))??;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    }
    if r.ok {
        Ok(())
    } else {
        Err("the budget cannot be met (see closest_budget)".into())
    }
}

fn synthesize_for<const N: usize>(
    a: &SynthArgs,
) -> Result<SynthReport, Box<dyn std::error::Error>> {
    let mut template = match &a.template {
        Some(p) => gains_file::load::<N>(p, &a.model)?,
        None => gains_file::resize::<3, N>(&PaperGains::paper_table2()),
    };
    let notes = prepare_template(&mut template)?;
    let o = SynthOptions {
        budget: a.budget,
        kind: a.against,
        objective: a.objective,
        weights: parse_weights(&a.weights)?,
        constants: ProofConstants {
            gamma0: a.gamma0,
            rho_v: a.rho_v,
            eta_s: a.eta_s,
        },
        gain_min: a.min_gain,
        gain_max: a.max_gain,
        beta_power_cone: a.beta_power_cone,
        ..SynthOptions::default()
    };
    let s = synthesize(&template, &o)?;
    let mut out = None;
    let mut ok = false;
    let mut lines = Vec::new();
    if let Some(g) = &s.gains {
        let settling = recheck(g, &o).map_err(|e| format!("re-check failed: {e}"))?;
        let cmd: Vec<String> = std::env::args().collect();
        let header = vec![
            format!("Synthesized by: {}", cmd.join(" ")),
            format!(
                "Budget {} s per coordinate on T_v + T_m + max(T_e1, T_e2), against the {} bound; objective {}, weights {:?} on {:?}",
                o.budget,
                o.kind,
                o.objective,
                o.weights,
                DECISION.iter().map(|(_, k)| *k).collect::<Vec<_>>()
            ),
            format!("Re-checked settling bound (corrected): {:?} s", settling.corrected),
            format!("Re-checked settling bound (exact T*):  {:?} s", settling.exact),
            format!("Effort: {}", s.effort.unwrap_or(f64::NAN)),
            "Exponents and the gains no bound involves come from the template.".into(),
        ];
        let text = gains_file::to_toml(g, &header);
        // Re-check the file as written.
        let back = gains_file::parse::<N>(&text, "(synthesized)", &a.model)?;
        recheck(&back, &o).map_err(|e| format!("re-check of the written file failed: {e}"))?;
        if let Some(p) = &a.out {
            std::fs::write(p, &text)?;
            out = Some(p.display().to_string());
        }
        ok = true;
        lines.push(format!(
            "budget {} s met against the {} bound; effort ({}) = {:.6}",
            o.budget,
            o.kind,
            o.objective,
            s.effort.unwrap_or(f64::NAN)
        ));
        lines.push(format!("  settling corrected: {:?}", settling.corrected));
        lines.push(format!("  settling exact:     {:?}", settling.exact));
        for (j, (sec, key)) in DECISION.iter().enumerate() {
            let v: Vec<String> = (0..N).map(|i| format!("{:.6}", get(g, j, i))).collect();
            lines.push(format!("  {:<18} {}", format!("{sec}.{key}"), v.join(", ")));
        }
        for c in &s.coordinates {
            lines.push(format!(
                "  coordinate {}: {} after {} rounds, {} cones, {} iterations; surrogate settling {:.6} s",
                c.index, c.status, c.rounds, c.cones, c.iterations, c.surrogate_settling
            ));
        }
    } else {
        lines.push(format!(
            "budget {} s cannot be met against the {} bound with gains in [{}, {}]; closest budget that can be met: {} s (minimal settling per coordinate {:?})",
            o.budget,
            o.kind,
            o.gain_min,
            o.gain_max,
            s.closest_budget.map_or("?".into(), |v| v.to_string()),
            s.minimal_settling.clone().unwrap_or_default()
        ));
    }
    let mut comparison = None;
    if o.kind == BoundKind::Exact {
        let oc = SynthOptions {
            kind: BoundKind::Corrected,
            ..o.clone()
        };
        let c = synthesize(&template, &oc)?;
        let saved = match (c.effort, s.effort) {
            (Some(ec), Some(ee)) => Some(1.0 - ee / ec),
            _ => None,
        };
        lines.push(match (c.effort, s.effort) {
            (Some(ec), Some(ee)) => format!(
                "against the corrected bound the same budget needs effort {ec:.6}: the exact bound saves {:.2}% ({ee:.6} vs {ec:.6})",
                100.0 * (1.0 - ee / ec)
            ),
            (None, Some(_)) => format!(
                "against the corrected bound the budget cannot be met at all (closest budget {} s): only the exact bound certifies it",
                c.closest_budget.map_or("?".into(), |v| v.to_string())
            ),
            _ => "the budget cannot be met against either bound".to_string(),
        });
        comparison = Some(serde_json::json!({
            "corrected": synthesis_json(&c),
            "effort_corrected": c.effort,
            "effort_exact": s.effort,
            "saved_fraction": saved,
        }));
    }
    for n in &notes {
        lines.push(format!("  note: {n}"));
    }
    if let Some(p) = &out {
        lines.push(format!(
            "wrote {p} (check it with: verify check --model {} --gains {p})",
            a.model
        ));
    }
    if !a.json {
        for l in &lines {
            println!("{l}");
        }
    }
    Ok(SynthReport {
        ok,
        model: a.model.clone(),
        budget: o.budget,
        options: o,
        decision: DECISION.iter().map(|(s, k)| format!("{s}.{k}")).collect(),
        result: synthesis_json(&s),
        comparison,
        notes,
        out,
    })
}
