//! The conic program of one coordinate: minimum effort subject to the settling budget and
//! the accuracy chain, for fixed exponents, proof constants and reaching region `θ`.
//!
//! **Variables**: the nine decision gains of [`GAINS`] and the phase times `t_v`, `t_m`,
//! `t_e`. Each gain is scaled by its reference value, and every cone normalised at the
//! reference point (well-scaled programs).
//!
//! **Time** (`2t_v + 2t_m + t_e ≤ T`, the chain's settling bound with `t_w = T_v + T_m`):
//! every form's tightest closed form [`Comparison::tightest`](fxt_proof::bounds::Comparison)
//! with its split point `V*` fixed at the reference,
//! `(W/(1−q))∫₀¹dw/(aWw + c) + (U/(p−1))∫₀¹du/(aUu + b)` (`W = V*^{1−q}`, `U = V*^{1−p}`),
//! each integral replaced by its trapezoid sum on a geometric grid graded at the knee:
//! `1/(affine)` is convex, so the sum is an upper bound, and every node is one rotated
//! second-order cone `τ·(aWwⱼ + c) ≥ 1`. Any fixed `V*` gives a valid bound; the true
//! tightest bound at the solution is at most the surrogate.
//!
//! **Regions** (the chain of [`fxt_proof::bounds::chain`], each link implied by one form):
//! observer `K_sσ̄(1−ρ_v) ≥ χ`; reaching `(1−γ₀)K₄θ ≥ σ̄` or `(1−γ₀)L₁θ^{v₁}/P̄ ≥ σ̄`
//! ([`Carrier`]); sliding `(1−η_s)G ≥ θ` with `G = K₁ε + K₂ε^{b₁} + K₃ε^{g₁}` and
//! `ω_e = ε`. Eliminating `σ̄` and `θ` (each link tight) leaves one product constraint,
//! `K_s·K₄·G ≥ χ/((1−ρ_v)(1−γ₀)(1−η_s))` or `K_s·L₁·G^{v₁} ≥ χP̄/((1−ρ_v)(1−γ₀)(1−η_s)^{v₁})`:
//! a weighted geometric mean of positive linear forms bounded below, which is convex (a
//! rotated cone `u² ≤ K_s·K₄`, then a power cone `u^{2/(2+v)}G^{v/(2+v)} ≥ C^{1/(2+v)}`).
//!
//! **Sampled loop** ([`Stiffness`]): with a control period `h`, the largest slopes of the
//! loop's three first-order parts times `h` stay at most [`SAMPLED_STIFFNESS`]: three
//! linear constraints in the gains (module docs of [`Stiffness`] give the decision).

use super::conic::{combine, eval, Lin, Program, Term};
use clarabel::solver::SolverStatus;
use fxt_control::paper::PaperGains;
use fxt_proof::bounds::{self, reaching, sliding, DisturbanceBounds, ProofConstants};
use serde::Serialize;

/// The decision gains `(section, key)`, in variable order.
pub const GAINS: [(&str, &str); 9] = [
    ("observer", "alpha_s"),
    ("observer", "beta_s"),
    ("observer", "K_s"),
    ("reaching", "K4"),
    ("reaching", "L1"),
    ("reaching", "L2"),
    ("surface", "K1"),
    ("surface", "K2"),
    ("surface", "K3"),
];
const ALPHA: usize = 0;
const BETA: usize = 1;
const KS: usize = 2;
const K4: usize = 3;
const L1: usize = 4;
const L2: usize = 5;
const SK1: usize = 6;
const SK2: usize = 7;
const SK3: usize = 8;

/// Per-round trust region: a gain grows at most this factor over its reference in one round.
const TRUST: f64 = 1e3;
/// Smallest variable scale relative to the largest reference gain.
const SCALE_FLOOR: f64 = 1e-2;
/// Geometric ratio of the trapezoid grids.
const GRID_RATIO: f64 = 1.15;
/// Re-centring rounds.
const MAX_ROUNDS: usize = 4;

/// Largest slope × control period of any part of the loop that a synthesis for a sampled
/// loop allows ([`Stiffness`]).
pub const SAMPLED_STIFFNESS: f64 = 0.5;

/// The largest slopes (1/s) of the three first-order parts of the loop, for one
/// coordinate, over `|e| ≤ e_max`.
///
/// * `sliding`: of `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)` (13)–(14), the right-hand side of
///   the sliding motion `ė = −F(e)`: `K₁ + K₂b₁e_max^{b₁−1} + K₃·max(H₁, g₁ω_e^{g₁−1})`
///   (`Ξ₁' = H₁ + H₂f_g` inside `|e| < ω_e` is largest at `e = 0` because `H₂ < 0` under
///   `B₁ < 2(g₂−1)/π`; outside, `g₁|e|^{g₁−1}` is largest at `ω_e`).
/// * `reaching`: `K₄`, the linear part of (18) (the `sig^{v₁}` term's slope is unbounded at
///   `s = 0` in every fixed-time law: its sampled chatter is what the premise's jump covers).
/// * `observer`: `K_s`, the linear part of (10).
///
/// **Decision.** A zero-order-hold loop with period `h` follows `ẋ = −λx` only while `λh`
/// is well below 1: at `λh = 2` the explicit sample-and-hold update `x ← (1 − λh)x`
/// oscillates without decay, and the hold's half-period delay and the q̈ estimate's filter
/// lower that limit. The synthesis for a sampled loop therefore keeps every slope at most
/// [`SAMPLED_STIFFNESS`]`/h` (0.5, i.e. a bandwidth of at most about 1/12 of the control
/// rate, the usual rule for digital control). Measured on the paper robot (1 kHz hold,
/// encoder 2π/2²⁰, q̈ estimate, 500 N·m, docs/bounds.md): gains with `λh = 2.8` in the
/// sliding motion (`K₃ = 30.8`, `H₁ = 89.6`) lose the loop (the torque chatters at the
/// control rate between the limits with `|e| ~ 10⁻⁶`, and the rate of `T` exceeds the
/// premise 16×), the same gains at a 10 kHz hold hold the premise (0.78 of it), and with
/// `K₃ = 10` (`λh = 0.9`) at 1 kHz they hold it too.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stiffness {
    /// Largest slope of the sliding motion's right-hand side (1/s).
    pub sliding: f64,
    /// `K₄` (1/s).
    pub reaching: f64,
    /// `K_s` (1/s).
    pub observer: f64,
}

impl Stiffness {
    /// The slopes of coordinate 0 of `g` over `|e| ≤ e_max`.
    pub fn of(g: &PaperGains<1>, e_max: f64) -> Self {
        let c = sliding_slope_coefficients(g, e_max);
        let s = &g.surface;
        Self {
            sliding: c[0] * s.k1[0] + c[1] * s.k2[0] + c[2] * s.k3[0],
            reaching: g.reaching.k4[0],
            observer: g.observer.k_s[0],
        }
    }

    /// Every slope times `h` (the dimensionless figures [`SAMPLED_STIFFNESS`] bounds).
    pub fn times(&self, h: f64) -> Self {
        Self {
            sliding: self.sliding * h,
            reaching: self.reaching * h,
            observer: self.observer * h,
        }
    }

    /// The largest of the three slopes.
    pub fn largest(&self) -> f64 {
        self.sliding.max(self.reaching).max(self.observer)
    }
}

/// The coefficients of `K₁`, `K₂`, `K₃` in [`Stiffness::sliding`].
fn sliding_slope_coefficients(g: &PaperGains<1>, e_max: f64) -> [f64; 3] {
    let s = &g.surface;
    let (b1, g1, omega) = (s.b1[0], s.g1[0], s.omega_e[0]);
    let (h1, _) = fxt_control::laws::nftsm_surface::h1_h2(g1, s.g2[0], s.big_b1[0], omega);
    let k2 = if b1 > 1.0 {
        b1 * e_max.max(omega).powf(b1 - 1.0)
    } else {
        b1
    };
    [1.0, k2, h1.max(g1 * omega.powf(g1 - 1.0))]
}

/// The gain that carries the reaching region (which form of (34) the program uses).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Carrier {
    /// `K₄`: form (27), `|s| ≤ σ̄/((1−γ₀)K₄)`.
    Linear,
    /// `L₁`: form (28), `|s| ≤ (σ̄P̄/((1−γ₀)L₁))^{1/v₁}`.
    LowPower,
}

/// One coordinate's program.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The coordinate's gains outside [`GAINS`] (exponents, `L₃`, `ω_e = ε`, …) and the
    /// starting values of [`GAINS`].
    pub template: PaperGains<1>,
    /// Proof constants.
    pub constants: ProofConstants,
    /// Accuracy `ε`.
    pub accuracy: f64,
    /// Premise `χ ≥ |Ṫ|` (and `χ̄ ≥ |T|`, reported only).
    pub premise: DisturbanceBounds,
    /// Settling budget (s).
    pub budget: f64,
    /// Which gain carries the reaching region.
    pub carrier: Carrier,
    /// Effort weight of each gain.
    pub weights: [f64; 9],
    /// Box of every gain.
    pub gain_box: [f64; 2],
    /// The sampled loop: control period `h` (s) and the largest `|e|` of the initial set;
    /// `None` for the continuous-time ideal ([`Stiffness`]).
    pub sampled: Option<(f64, f64)>,
}

/// A solution of one coordinate's program, confirmed by the true bounds.
#[derive(Clone, Debug, Serialize)]
pub struct Solved {
    /// The gains of [`GAINS`].
    pub gains: [f64; 9],
    /// Weighted effort.
    pub effort: f64,
    /// The true settling bound (tightest).
    pub settling: f64,
    /// The true sliding region.
    pub region: f64,
    /// Second-order cones of the last program.
    pub cones: usize,
    /// Interior-point iterations, summed over rounds.
    pub iterations: u32,
}

/// A comparison system whose coefficients are linear forms of the variables.
struct LinSystem {
    a: Option<Lin>,
    b: Lin,
    p: f64,
    c: Lin,
    q: f64,
}

/// Trapezoid nodes and weights for `∫₀¹ dw/(aw + c)` graded at the knee `w* = c/a`.
fn grid(a: f64, c: f64) -> Vec<(f64, f64)> {
    let knee = if a > 0.0 { c / a } else { f64::INFINITY };
    let mut w = vec![0.0];
    if knee >= 1e3 {
        // aw ≤ 10⁻³c: one left-Riemann cell, ∫ ≤ 1/c.
        return vec![(0.0, 1.0)];
    } else if knee >= 1.0 {
        let n = (16.0 / knee).ceil().clamp(2.0, 16.0) as usize;
        w.extend((1..=n).map(|k| k as f64 / n as f64));
    } else {
        let lo = knee * 1e-3;
        let n = ((1.0 / lo).ln() / GRID_RATIO.ln()).ceil().max(1.0) as usize;
        w.extend((0..=n).map(|k| lo * (1.0 / lo).powf(k as f64 / n as f64)));
        *w.last_mut().expect("nodes") = 1.0;
    }
    (0..w.len())
        .map(|j| {
            let left = if j > 0 { w[j] - w[j - 1] } else { 0.0 };
            let right = if j + 1 < w.len() {
                w[j + 1] - w[j]
            } else {
                0.0
            };
            (w[j], 0.5 * (left + right))
        })
        .collect()
}

/// `(L/(k))∫₀¹ dw/(A·L·w + C)` as terms (`A = None`: `L/(k·C)`).
fn part(a: Option<&Lin>, c: &Lin, len: f64, k: f64, x: &[f64]) -> Vec<Term> {
    match a {
        None => vec![Term::Recip {
            w: len / k,
            den: c.clone(),
        }],
        Some(a) => grid(len * eval(a, x), eval(c, x))
            .into_iter()
            .map(|(wj, om)| Term::Recip {
                w: om * len / k,
                den: combine(&[(len * wj, a), (1.0, c)]),
            })
            .collect(),
    }
}

impl LinSystem {
    /// Terms of the split bound at the reference's optimal split point.
    fn tightest_terms(&self, x: &[f64]) -> Vec<Term> {
        let (b0, c0) = (eval(&self.b, x), eval(&self.c, x));
        let v = (c0 / b0).powf(1.0 / (self.p - self.q));
        let mut t = part(
            self.a.as_ref(),
            &self.c,
            v.powf(1.0 - self.q),
            1.0 - self.q,
            x,
        );
        t.extend(part(
            self.a.as_ref(),
            &self.b,
            v.powf(1.0 - self.p),
            self.p - 1.0,
            x,
        ));
        t
    }

    /// The same system with one coefficient scaled (`which`: 0 = a, 1 = b, 2 = c).
    fn with_factor(&self, which: usize, k: f64) -> Self {
        let s = |l: &Lin, j: usize| {
            if j == which {
                combine(&[(k, l)])
            } else {
                l.clone()
            }
        };
        Self {
            a: self.a.as_ref().map(|a| s(a, 0)),
            b: s(&self.b, 1),
            p: self.p,
            c: s(&self.c, 2),
            q: self.q,
        }
    }
}

/// Variable layout of one program.
struct Layout {
    z: [usize; 9],
    scale: [f64; 9],
}

impl Problem {
    fn gains_of(&self, g: &[f64; 9]) -> PaperGains<1> {
        let mut t = self.template;
        for (j, (sec, key)) in GAINS.iter().enumerate() {
            let idx = fxt_sim::gains_file::field_index(sec, key).expect("decision gain");
            fxt_sim::gains_file::set_field(&mut t, idx, [g[j]]);
        }
        t
    }

    /// The starting gains (from the template).
    pub fn start(&self) -> [f64; 9] {
        core::array::from_fn(|j| {
            let (sec, key) = GAINS[j];
            let idx = fxt_sim::gains_file::field_index(sec, key).expect("decision gain");
            fxt_sim::gains_file::field(&self.template, idx)[0]
        })
    }

    /// The true (tightest) settling bound and sliding region of gains `g`.
    pub fn truth(&self, g: &[f64; 9]) -> (f64, f64) {
        let (chain, _, _) = bounds::accuracy_chain(
            &self.gains_of(g),
            &self.constants,
            &self.premise,
            &[self.accuracy],
        );
        let c = &chain.coordinates[0];
        (c.settling_bound, c.sliding_region)
    }

    /// The sampled loop's slopes times the control period for gains `g` (`None` for the
    /// continuous-time ideal).
    pub fn stiffness(&self, g: &[f64; 9]) -> Option<Stiffness> {
        self.sampled
            .map(|(h, e_max)| Stiffness::of(&self.gains_of(g), e_max).times(h))
    }

    /// The template with gains `g`.
    pub fn with_gains(&self, g: &[f64; 9]) -> PaperGains<1> {
        self.gains_of(g)
    }

    fn build(&self, refg: &[f64; 9]) -> (Program, Layout) {
        let t = &self.template;
        let k = &self.constants;
        let mut pr = Program::default();
        let z: [usize; 9] = core::array::from_fn(|_| pr.var());
        let (tv, tm, te) = (pr.var(), pr.var(), pr.var());
        let top = refg.iter().cloned().fold(0.0, f64::max);
        let s: [f64; 9] = refg.map(|v| v.max(SCALE_FLOOR * top));
        let lay = Layout { z, scale: s };
        let g = |j: usize, m: f64| -> Lin { vec![(z[j], m * s[j])] };
        // Reference point in scaled units.
        let mut x_ref = vec![1.0; pr.n];
        for j in 0..9 {
            x_ref[z[j]] = refg[j] / s[j];
        }
        for j in 0..9 {
            pr.leq(vec![(z[j], -1.0)], -self.gain_box[0] / s[j]);
            pr.leq(vec![(z[j], 1.0)], (self.gain_box[1] / s[j]).min(TRUST));
        }
        if let Some((h, e_max)) = self.sampled {
            // Sampled loop: every slope × h ≤ SAMPLED_STIFFNESS (Stiffness).
            let c = sliding_slope_coefficients(t, e_max);
            let lin = (0..3).map(|j| (z[SK1 + j], c[j] * s[SK1 + j])).collect();
            pr.leq(lin, SAMPLED_STIFFNESS / h);
            pr.leq(vec![(z[K4], s[K4])], SAMPLED_STIFFNESS / h);
            pr.leq(vec![(z[KS], s[KS])], SAMPLED_STIFFNESS / h);
        }
        // Observer: direct system, forms (A12)-(A14).
        let o = &t.observer;
        let (fa, fb) = bounds::observer::direct_factors(o.eta[0], o.gamma[0]);
        let obs = LinSystem {
            a: Some(g(KS, 2.0)),
            b: g(ALPHA, fa),
            p: 0.5 * (o.eta[0] + 1.0),
            c: g(BETA, fb),
            q: 0.5 * (o.gamma[0] + 1.0),
        };
        // Reaching (26), forms (27)-(29): gamma0 on a, c, b.
        let r = &t.reaching;
        let (f1, f2) = reaching::reaching_factors(r.v1[0], r.v2[0], r.l3[0]);
        let rea = LinSystem {
            a: Some(g(K4, 2.0)),
            b: g(L2, f2),
            p: 0.5 * (r.v2[0] + 1.0),
            c: g(L1, f1),
            q: 0.5 * (r.v1[0] + 1.0),
        };
        // Sliding (38) and (41).
        let sf = &t.surface;
        let (fkb, fkg) = sliding::sliding_factors(sf.b1[0], sf.g1[0]);
        let e1 = LinSystem {
            a: Some(g(SK1, 2.0)),
            b: g(SK2, fkb),
            p: 0.5 * (sf.b1[0] + 1.0),
            c: g(SK3, fkg),
            q: 0.5 * (sf.g1[0] + 1.0),
        };
        let e2 = LinSystem {
            a: None,
            b: g(SK2, k.eta_s * fkb),
            p: e1.p,
            c: g(SK3, k.eta_s * fkg),
            q: e1.q,
        };
        let budget = self.budget;
        for which in 0..3 {
            let tr = obs.with_factor(which, k.rho_v).tightest_terms(&x_ref);
            pr.sum_leq(&tr, tv, budget, &x_ref);
            let which_r = [0, 2, 1][which];
            let tr = rea.with_factor(which_r, k.gamma0).tightest_terms(&x_ref);
            pr.sum_leq(&tr, tm, budget, &x_ref);
        }
        pr.sum_leq(&e1.tightest_terms(&x_ref), te, budget, &x_ref);
        pr.sum_leq(&e2.tightest_terms(&x_ref), te, budget, &x_ref);
        pr.leq(vec![(tv, 2.0), (tm, 2.0), (te, 1.0)], 1.0 - 1e-7);
        self.region_constraint(&mut pr, &z, &s, refg);
        let norm: f64 = (0..9)
            .map(|j| self.weights[j] * s[j])
            .sum::<f64>()
            .max(1e-300);
        for j in 0..9 {
            pr.c[z[j]] = self.weights[j] * s[j] / norm;
        }
        (pr, lay)
    }

    /// The chain's regions as product constraints (module docs): `K_s · X · G^v ≥ C` with
    /// `X = K₄, v = 1` or `X = L₁, v = v₁`; with a jump `δ` in the premise, half of the
    /// observer region is kept for `2δ`: `K_s·X·G^v ≥ 2C` and `X·G^v ≥ 4δ(1−ρ_v)C/χ`.
    fn region_constraint(&self, pr: &mut Program, z: &[usize; 9], s: &[f64; 9], refg: &[f64; 9]) {
        let k = &self.constants;
        let sf = &self.template.surface;
        let r = &self.template.reaching;
        let eps = self.accuracy;
        let chi = self.premise.t_rate_max[0].max(1e-300);
        let w = (1.0 - k.rho_v) * (1.0 - k.gamma0);
        let ws = 1.0 - k.eta_s;
        let p_max = r.l3[0] * std::f64::consts::FRAC_PI_2;
        let (x, v, c) = match self.carrier {
            Carrier::Linear => (K4, 1.0, chi / (w * ws)),
            Carrier::LowPower => (L1, r.v1[0], chi * p_max / (w * ws.powf(r.v1[0]))),
        };
        // G = K₁ε + K₂ε^{b₁} + K₃ε^{g₁}, each factor normalised at the reference.
        let gcoef = [eps, eps.powf(sf.b1[0]), eps.powf(sf.g1[0])];
        let g0: f64 = (0..3)
            .map(|j| gcoef[j] * refg[SK1 + j])
            .sum::<f64>()
            .max(1e-300);
        let g_lin: Lin = (0..3)
            .map(|j| (z[SK1 + j], gcoef[j] * s[SK1 + j] / g0))
            .collect();
        let (ks0, x0) = (refg[KS].max(1e-300), refg[x].max(1e-300));
        let delta = self.premise.jump(0);
        // σ̄ = χ/((1−ρ)K_s) + 2δ ≤ allowed: χ/((1−ρ)K_s) ≤ allowed/2 and 2δ ≤ allowed/2.
        let half = if delta > 0.0 { 2.0 } else { 1.0 };
        let u = pr.var();
        // u² ≤ (K_s/K_s0)(X/X0); then u^{2/(2+v)} (G/G0)^{v/(2+v)} ≥ (C/(K_s0 X0 G0^v))^{1/(2+v)}.
        pr.geo_mean2(&vec![(z[KS], s[KS] / ks0)], &vec![(z[x], s[x] / x0)], u);
        let alpha = 2.0 / (2.0 + v);
        let rhs = (half * c / (ks0 * x0 * g0.powf(v))).powf(1.0 / (2.0 + v));
        pr.power_at_least(&vec![(u, 1.0)], &g_lin, rhs, alpha);
        if delta > 0.0 {
            // 2δ ≤ allowed/2, allowed = χ/((1−ρ)C)·X·G^v: X·G^v ≥ 4δ(1−ρ)C/χ.
            let rhs =
                (4.0 * delta * (1.0 - k.rho_v) * c / chi / (x0 * g0.powf(v))).powf(1.0 / (1.0 + v));
            pr.power_at_least(&vec![(z[x], s[x] / x0)], &g_lin, rhs, 1.0 / (1.0 + v));
        }
    }

    /// Re-centred rounds from `start`; `None` if no round gives gains that the true bounds
    /// confirm (settling within the budget, region within the accuracy).
    pub fn solve(&self, start: &[f64; 9]) -> Option<Solved> {
        let mut refg = start.map(|v| v.clamp(self.gain_box[0], self.gain_box[1]));
        let mut best: Option<Solved> = None;
        let mut iterations = 0;
        for _ in 0..MAX_ROUNDS {
            let (pr, lay) = self.build(&refg);
            let sol = pr.solve();
            iterations += sol.iterations;
            if !matches!(
                sol.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ) {
                break;
            }
            let gains: [f64; 9] = core::array::from_fn(|j| {
                (lay.scale[j] * sol.x[lay.z[j]]).clamp(self.gain_box[0], self.gain_box[1])
            });
            let (settling, region) = self.truth(&gains);
            if !(settling <= self.budget && region <= self.accuracy) {
                break;
            }
            let effort = (0..9).map(|j| self.weights[j] * gains[j]).sum::<f64>();
            let converged = best
                .as_ref()
                .is_some_and(|b| (b.effort - effort).abs() <= 1e-4 * effort);
            if best.as_ref().is_none_or(|b| effort < b.effort) {
                best = Some(Solved {
                    gains,
                    effort,
                    settling,
                    region,
                    cones: pr.n_cones,
                    iterations,
                });
            }
            if converged {
                break;
            }
            refg = gains;
        }
        if let Some(b) = &mut best {
            b.iterations = iterations;
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fxt_control::laws::nftsm_surface::Xi;

    /// The gains of joint 2 that lost the paper robot's 1 kHz loop (docs/bounds.md).
    fn lost_joint2() -> PaperGains<1> {
        let mut g = fxt_sim::gains_file::resize::<3, 1>(&PaperGains::paper_table2());
        let s = &mut g.surface;
        (s.k1[0], s.k2[0], s.k3[0]) = (1e-3, 1.0345573189131436, 30.776204058307066);
        (s.b1[0], s.g1[0], s.g2[0]) = (1.5, 0.55, 1.3);
        (s.big_b1[0], s.omega_e[0]) = (0.5 * 2.0 * 0.3 / core::f64::consts::PI, 1e-3);
        g.reaching.k4[0] = 31.888214210361195;
        g.observer.k_s[0] = 2.6674504482019943;
        g
    }

    /// The largest slope of `F(e) = K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)` on a grid over
    /// `|e| ≤ e_max` (and `e = 0`), by central differences of `Ξ₁`'s values (not its slope
    /// formula).
    fn numeric_sliding_slope(g: &PaperGains<1>, e_max: f64) -> f64 {
        let s = &g.surface;
        let xi = Xi::new(s.g1[0], s.g2[0], s.big_b1[0], s.omega_e[0]);
        let f = |e: f64| {
            s.k1[0] * e
                + s.k2[0] * e.abs().powf(s.b1[0]) * e.signum()
                + s.k3[0] * xi.value_and_slope(e).0
        };
        let n = 200_000;
        (0..=n)
            .map(|k| -e_max + 2.0 * e_max * k as f64 / n as f64)
            .chain([0.0])
            .map(|e| {
                let d = 1e-15_f64.max(e.abs() * 1e-7);
                (f(e + d) - f(e - d)) / (2.0 * d)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_sliding_slope_is_the_largest_slope_of_the_sliding_motion() {
        // Joint 2's lost gains: the slope is at the origin, K₃H₁ ≈ 30.78·89.55 ≈ 2 756 s⁻¹.
        let g = lost_joint2();
        let k = Stiffness::of(&g, 0.5);
        let numeric = numeric_sliding_slope(&g, 0.5);
        assert!(
            (k.sliding - numeric).abs() <= 1e-3 * numeric,
            "formula {} vs grid {numeric}",
            k.sliding
        );
        assert!((k.sliding * 1e-3 - 2.757).abs() < 1e-3, "{}", k.sliding);
        assert_eq!(
            (k.reaching, k.observer),
            (g.reaching.k4[0], g.observer.k_s[0])
        );
        // A set whose largest slope is at |e| = e_max (b₁ = 2, large K₂): the formula
        // still bounds the grid's maximum from above and meets it.
        let mut far = g;
        (far.surface.k2[0], far.surface.b1[0], far.surface.k3[0]) = (4000.0, 2.0, 1.0);
        let (k, numeric) = (Stiffness::of(&far, 0.5), numeric_sliding_slope(&far, 0.5));
        assert!(
            k.sliding >= numeric * (1.0 - 1e-6),
            "{} < {numeric}",
            k.sliding
        );
        assert!(k.sliding <= numeric * 1.05, "{} vs {numeric}", k.sliding);
    }
}
