//! `verify synthesize`: gains that meet a requirement — settling budget `T` and accuracy
//! `ε` — for a model, confirmed by a certificate.
//!
//! **What is budgeted.** The settling bound of the accuracy chain
//! ([`fxt_proof::bounds::chain`]), `t_w + T_v + T_m + T_e(ε)` with `t_w = T_v + T_m`, every
//! phase its tightest closed form ([`fxt_proof::bounds::Comparison::tightest`]), and the chain's
//! regions: `|e| ≤ ε` after the bound, under the premise `|Ṫ| ≤ χ` on `t ≥ t_w`.
//!
//! **Per coordinate** (the chain of one coordinate depends only on its own gains and
//! premise, so the problem separates), [`program::Problem`] is a conic program (Clarabel)
//! in the nine gains of [`program::GAINS`] and the observer region `σ̄`, for fixed
//! exponents, proof constants and reaching region `θ`. Around it:
//!
//! 1. both gains that can carry the reaching region ([`program::Carrier`]) are tried;
//! 2. the exponents the paper leaves open are searched per phase over a small grid
//!    ([`EXPONENT_GRID`]: `(η, γ)`, `(v₁, v₂)`, `(b₁, g₁)`), one phase at a time, keeping
//!    what lowers the effort; `B₁` sits at half its bound `2(g₂−1)/π` and `ω_e` at `ε`;
//! 3. the proof constants `γ₀`, `ρ_v`, `η_s` (one set for all coordinates, stored in the
//!    gain file) are searched over [`CONSTANT_GRID`] the same way.
//!
//! **Premise rounds.** The premise depends on the gains (the transient is theirs): it is
//! estimated for the starting gains ([`fxt_proof::premise`]), the gains synthesised, the
//! premise re-estimated for them, and so on until it stops growing. Then `verify certify`
//! runs the result (64 samples by default). If a run exceeds the premise, the bounds are
//! raised to what the runs measured times [`MEASURED_MARGIN`] ([`NEAR_MISS_MARGIN`] after
//! a near miss) and the gains synthesised again. Where the runs exceed the premise by more than [`LOST_LOOP_FACTOR`] right after a
//! near miss, the stronger gains lost the loop, and the rounds stop ([`LostLoop`]). The
//! plant saturates at a torque limit, so a commanded peak above it is no failure (the
//! certificate's `after_saturation` proof); the peaks are reported when the synthesis
//! fails. The gains and the certificate are written only when the certificate passes;
//! otherwise the report says what was tried and the closest requirement met.
//!
//! **Premise time scale.** The premise is stated at a time scale `Δ`
//! (`fxt_sim::assumptions::PREMISE_TIME_SCALE`, whose docs give the decomposition
//! `T = T_L + T_J` it rests on). The estimate and the certificate measure the rate and
//! jump of `T` at every scale of [`bounds::PREMISE_SCALES`], and each scale's candidate
//! premise is raised with what was measured at that scale. Synthesis starts at the
//! default `Δ = 0.01` s. When a certificate first finds the premise exceeded there, the
//! next round takes the scale whose candidate gives the least effort with the last
//! round's exponents and constants, and the later rounds keep it. Once only: on the paper
//! robot's 1 kHz loop with an encoder and the q̈ estimate, rounds that moved the scale
//! again went to 0.3 s, whose larger jumps `δ` (they also hold `Δ` times the drift of `T`)
//! widened the observer region, asked for stronger gains and lost the loop, while a
//! synthesis that kept 0.1 s certified (docs/bounds.md). Decision and reason: in the sampled loop with an
//! encoder, the quantized measurements make the held torque chatter at the control rate,
//! so `T` chatters with it. At `Δ = 0.01` s that chatter counts as a rate of about its
//! amplitude over `Δ`, which the observer gains must then dominate; stronger gains chatter
//! more, and the rounds diverge. At a larger `Δ` it counts as a jump `δ`, which only widens
//! the observer region by `2δ` and leaves the time bounds as they are.

pub mod conic;
pub mod program;
pub mod tradeoff;

use fxt_certify::{self as certify, Certificate, SweepOptions};
use fxt_control::paper::PaperGains;
use fxt_control::GeneratedModel;
use fxt_proof::bounds::{self, DisturbanceBounds, ProofConstants};
use fxt_proof::check::{CheckError, CheckOptions};
use fxt_proof::premise;
use fxt_sim::gains_file::{self, GainFile, RequirementRecord};
use fxt_sim::model::ModelVisitor;
use fxt_sim::request::{ResolvedScenario, ScenarioRequest};
use fxt_sim::scenario::{Experiment, Scenario};
use fxt_sim::source::Source;
use program::{Carrier, Problem, Solved, GAINS, SAMPLED_STIFFNESS};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Factor on measured premise maxima when a certificate's runs exceed the bounds.
pub const MEASURED_MARGIN: f64 = 1.5;

/// Factor on measured premise maxima when the runs exceeded the bounds by at most
/// [`NEAR_MISS_FACTOR`]. Decision: each raise asks for stronger gains, and stronger gains
/// saturate the actuators more (a saturated loop is the one that is lost: on the paper
/// robot at 500 N·m, gains of effort 218 lose it even in the continuous-time ideal, while
/// those of effort 138 miss the premise by 5 % in 1 000 runs). Near a pass the raise covers
/// what was measured and a tenth more, so the gains grow only as much as the measurements
/// ask; far from one, the larger margin saves rounds.
pub const NEAR_MISS_MARGIN: f64 = 1.1;

/// The exponents searched, per phase (the first of each is the paper's Table 2).
///
/// The grid stops short of large high powers and small low powers on purpose: `v₂ = 2`
/// (with the arctan amplification `1/P(s) ~ |s|^{v₃}`) or `b₁ = 2` make the reaching
/// transient from the far corners of a joint range so stiff that a fixed-step integrator
/// at `10⁻⁴` s diverges, and `v₁ = 0.3` sharpens the zero crossings of `sig^{v₁}(s)`
/// that the premise's jump term has to cover.
pub const EXPONENT_GRID: ExponentGrid = ExponentGrid {
    observer: &[(1.2, 0.7), (1.5, 0.5), (2.0, 0.5)],
    reaching: &[(0.5, 1.2), (0.5, 1.5), (0.7, 1.5)],
    surface: &[(1.2, 0.7), (1.5, 0.6), (1.5, 0.55)],
};

/// Exponent choices per phase.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ExponentGrid {
    /// `(η, γ)` of (10).
    pub observer: &'static [(f64, f64)],
    /// `(v₁, v₂)` of (18).
    pub reaching: &'static [(f64, f64)],
    /// `(b₁, g₁)` of (13)–(14).
    pub surface: &'static [(f64, f64)],
}

/// A certificate whose runs exceed the premise by more than this factor, right after a
/// round whose runs exceeded it by at most [`NEAR_MISS_FACTOR`], found that the stronger
/// gains lost the loop: the synthesis stops there ([`LostLoop`]).
pub const LOST_LOOP_FACTOR: f64 = 10.0;
/// See [`LOST_LOOP_FACTOR`].
pub const NEAR_MISS_FACTOR: f64 = 2.0;

/// Relative growth of the a-priori premise that makes a round synthesise again.
const ESTIMATE_TOLERANCE: f64 = 0.05;
/// At most this many such rounds.
const ESTIMATE_ROUNDS: usize = 2;

/// The values each proof constant is searched over.
pub const CONSTANT_GRID: [f64; 3] = [0.3, 0.5, 0.7];

/// Settings of a synthesis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SynthOptions {
    /// Effort weight of each gain of [`GAINS`].
    pub weights: [f64; 9],
    /// Box of every decision gain.
    pub gain_box: [f64; 2],
    /// Starting proof constants.
    pub constants: ProofConstants,
    /// Search the exponents ([`EXPONENT_GRID`]).
    pub search_exponents: bool,
    /// Search the proof constants ([`CONSTANT_GRID`]).
    pub search_constants: bool,
    /// Premise rounds (estimate and certificate).
    pub rounds: usize,
    /// Certificate runs (0: no confirmation).
    pub samples: usize,
    /// Certificate seed.
    pub seed: u64,
}

impl Default for SynthOptions {
    fn default() -> Self {
        Self {
            weights: [1.0; 9],
            gain_box: [1e-3, 1e5],
            constants: ProofConstants::default(),
            search_exponents: true,
            search_constants: true,
            rounds: 6,
            samples: certify::DEFAULT_SAMPLES,
            seed: 1,
        }
    }
}

/// One coordinate of the result.
#[derive(Clone, Debug, Serialize)]
pub struct CoordinateResult {
    /// Coordinate.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// The solution.
    pub solved: Solved,
    /// Which gain carries the reaching region.
    pub carrier: Carrier,
    /// `(η, γ)`, `(v₁, v₂)`, `(b₁, g₁)` chosen.
    pub exponents: [(f64, f64); 3],
    /// The loop's largest slopes times the control period (sampled loop only; each at most
    /// [`program::SAMPLED_STIFFNESS`]).
    pub stiffness: Option<program::Stiffness>,
}

/// One premise round.
#[derive(Clone, Debug, Serialize)]
pub struct Round {
    /// The premise used.
    pub premise: DisturbanceBounds,
    /// Where it came from.
    pub source: String,
    /// The constants chosen.
    pub constants: ProofConstants,
    /// Effort of the result (`None`: infeasible).
    pub effort: Option<f64>,
    /// The certificate's failures, if it ran and failed.
    pub certificate_failures: Vec<String>,
}

impl Round {
    /// A round on `premise` (from `source`) with `constants`, before any certificate.
    fn new(
        premise: &DisturbanceBounds,
        source: &str,
        constants: ProofConstants,
        effort: Option<f64>,
    ) -> Self {
        Self {
            premise: premise.clone(),
            source: source.to_string(),
            constants,
            effort,
            certificate_failures: vec![],
        }
    }
}

/// The outcome.
#[derive(Clone, Debug, Serialize)]
pub struct Synthesis<const N: usize> {
    /// The gain file (with `[constants]`, `[premise]`, `[requirement]`), if it passed.
    #[serde(skip)]
    pub file: Option<GainFile<N>>,
    /// Per coordinate, of the last round.
    pub coordinates: Vec<CoordinateResult>,
    /// Every round.
    pub rounds: Vec<Round>,
    /// The certificate of the result (if confirmed).
    #[serde(skip)]
    pub certificate: Option<Certificate>,
    /// When it failed: the smallest budget met at the accuracy target with the last
    /// premise (s), if one was found.
    pub closest_budget: Option<f64>,
    /// When the torque limit stopped it: the last round's measured peak `|τᵢ|` (N·m or N),
    /// the torque limit those gains meet. The program does not shape the gains for a
    /// torque limit; it only confirms one.
    pub closest_torque_limit: Option<Vec<f64>>,
    /// When the premise rounds stopped because the gains lost the loop.
    pub lost_loop: Option<LostLoop>,
    /// Notes on the template.
    pub notes: Vec<String>,
    /// Wall time (s).
    pub seconds: f64,
}

/// A round whose gains lost the loop after a near miss ([`LOST_LOOP_FACTOR`]). Raising
/// the premise to what such runs measure only asks for stronger gains still, so the
/// rounds stop and the report names the near miss.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LostLoop {
    /// The round whose gains lost the loop.
    pub round: usize,
    /// By how much its runs exceeded the premise.
    pub factor: f64,
    /// By how much the previous round's runs exceeded theirs.
    pub previous_factor: f64,
    /// The efforts of the two rounds' gains.
    pub effort: f64,
    /// The previous round's effort.
    pub previous_effort: f64,
}

impl LostLoop {
    /// Round `round`'s verdict: its runs exceeded the premise by `factor` (`None`: not at
    /// all) with gains of effort `effort`, after a near miss `(factor, effort)` of the
    /// previous round, if it was one.
    fn after(
        round: usize,
        factor: Option<f64>,
        effort: f64,
        near_miss: Option<(f64, f64)>,
    ) -> Option<Self> {
        let (f, (previous_factor, previous_effort)) = (factor?, near_miss?);
        (f > LOST_LOOP_FACTOR).then_some(Self {
            round,
            factor: f,
            previous_factor,
            effort,
            previous_effort,
        })
    }
}

/// Why a synthesis could not start.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// Bad option value.
    #[error("{0}")]
    Option(String),
    /// The check, scenario or gain file failed.
    #[error(transparent)]
    Check(#[from] CheckError),
    /// The certificate could not be produced.
    #[error(transparent)]
    Certify(#[from] certify::CertifyError),
}

/// The template with `B₁` at half its bound and `ω_e` at the accuracy target (module
/// docs); the notes say what moved.
pub fn prepare_template<const N: usize>(t: &mut PaperGains<N>, accuracy: &[f64]) -> Vec<String> {
    let mut notes = Vec::new();
    let s = &mut t.surface;
    for ((b1, g2), (omega, eps)) in s
        .big_b1
        .iter_mut()
        .zip(&s.g2)
        .zip(s.omega_e.iter_mut().zip(accuracy))
    {
        *b1 = 0.5 * bounds::b1_limit(*g2);
        *omega = *eps;
    }
    notes.push("B1 at half its bound 2(g2-1)/pi, omega_e at the accuracy target".into());
    notes
}

/// The coordinate-`i` problem for exponents `ex`.
fn problem<const N: usize>(
    t: &PaperGains<N>,
    i: usize,
    ex: [(f64, f64); 3],
    k: &ProofConstants,
    premise: &DisturbanceBounds,
    experiment: &Experiment<N>,
    o: &SynthOptions,
) -> Problem {
    let mut one = gains_file::resize::<N, 1>(t);
    gains_file::copy_coordinate(t, i, &mut one, 0);
    (one.observer.eta[0], one.observer.gamma[0]) = ex[0];
    (one.reaching.v1[0], one.reaching.v2[0]) = ex[1];
    (one.surface.b1[0], one.surface.g1[0]) = ex[2];
    Problem {
        template: one,
        constants: *k,
        accuracy: experiment.requirement.accuracy[i],
        premise: DisturbanceBounds {
            t_max: vec![premise.t_max[i]],
            t_rate_max: vec![premise.t_rate_max[i]],
            t_jump: vec![premise.jump(i)],
            time_scale: premise.time_scale,
        },
        budget: experiment.requirement.budget.unwrap_or(f64::INFINITY),
        carrier: Carrier::Linear,
        weights: o.weights,
        gain_box: o.gain_box,
        sampled: sampled_loop(experiment, i),
    }
}

/// The control period and coordinate `i`'s largest `|e(0)|` of a sampled loop
/// ([`program::Stiffness`]); `None` for the continuous-time ideal.
fn sampled_loop<const N: usize>(experiment: &Experiment<N>, i: usize) -> Option<(f64, f64)> {
    match experiment.config.mode {
        fxt_sim::sim::ControlMode::Sampled { rate_hz } => {
            let [lo, hi] = experiment.requirement.initial_error[i];
            Some((1.0 / rate_hz, lo.abs().max(hi.abs())))
        }
        _ => None,
    }
}

/// The better of the two carriers for problem `p` (module docs, step 1).
fn solve_carriers(p: &Problem) -> Option<(Solved, Carrier)> {
    let start = p.start();
    [Carrier::Linear, Carrier::LowPower]
        .into_iter()
        .filter_map(|carrier| {
            Problem {
                carrier,
                ..p.clone()
            }
            .solve(&start)
            .map(|s| (s, carrier))
        })
        .min_by(|a, b| a.0.effort.total_cmp(&b.0.effort))
}

/// Coordinate `i`'s best gains (module docs, steps 1–2).
fn solve_coordinate<const N: usize>(
    t: &PaperGains<N>,
    i: usize,
    k: &ProofConstants,
    premise: &DisturbanceBounds,
    experiment: &Experiment<N>,
    o: &SynthOptions,
) -> Option<CoordinateResult> {
    let o_ex = &EXPONENT_GRID;
    let mut ex = [
        (t.observer.eta[i], t.observer.gamma[i]),
        (t.reaching.v1[i], t.reaching.v2[i]),
        (t.surface.b1[i], t.surface.g1[i]),
    ];
    let run = |ex: [(f64, f64); 3]| solve_carriers(&problem(t, i, ex, k, premise, experiment, o));
    let mut best = run(ex);
    if o.search_exponents {
        for phase in 0..3 {
            let options = [o_ex.observer, o_ex.reaching, o_ex.surface][phase];
            for &choice in options {
                if choice == ex[phase] {
                    continue;
                }
                let mut trial = ex;
                trial[phase] = choice;
                if let Some(r) = run(trial) {
                    if best.as_ref().is_none_or(|b| r.0.effort < b.0.effort) {
                        best = Some(r);
                        ex = trial;
                    }
                }
            }
        }
    }
    best.map(|(solved, carrier)| {
        let stiffness = problem(t, i, ex, k, premise, experiment, o).stiffness(&solved.gains);
        CoordinateResult {
            index: i,
            name: experiment.coordinates[i].clone(),
            solved,
            carrier,
            exponents: ex,
            stiffness,
        }
    })
}

/// Every coordinate for constants `k` (in parallel); `None` if one is infeasible.
fn solve_all<const N: usize>(
    t: &PaperGains<N>,
    k: &ProofConstants,
    premise: &DisturbanceBounds,
    experiment: &Experiment<N>,
    o: &SynthOptions,
) -> Option<Vec<CoordinateResult>> {
    (0..N)
        .into_par_iter()
        .map(|i| solve_coordinate(t, i, k, premise, experiment, o))
        .collect::<Option<Vec<_>>>()
}

/// [`solve_all`] with each coordinate's exponents fixed to `fixed`'s.
fn resolve_all<const N: usize>(
    t: &PaperGains<N>,
    k: &ProofConstants,
    premise: &DisturbanceBounds,
    experiment: &Experiment<N>,
    o: &SynthOptions,
    fixed: &[CoordinateResult],
) -> Option<Vec<CoordinateResult>> {
    fixed
        .par_iter()
        .map(|c| {
            let p = problem(t, c.index, c.exponents, k, premise, experiment, o);
            let (solved, carrier) = solve_carriers(&p)?;
            Some(CoordinateResult {
                stiffness: p.stiffness(&solved.gains),
                solved,
                carrier,
                ..c.clone()
            })
        })
        .collect::<Option<Vec<_>>>()
}

fn effort(r: &[CoordinateResult]) -> f64 {
    r.iter().map(|c| c.solved.effort).sum()
}

/// The best constants and gains for premise `premise` (module docs, step 3).
fn solve_with_constants<const N: usize>(
    t: &PaperGains<N>,
    premise: &DisturbanceBounds,
    experiment: &Experiment<N>,
    o: &SynthOptions,
) -> Option<(ProofConstants, Vec<CoordinateResult>)> {
    let mut k = o.constants;
    let mut best = solve_all(t, &k, premise, experiment, o).map(|r| (k, r));
    if !o.search_constants {
        return best;
    }
    let fixed = best.as_ref()?.1.clone();
    for which in 0..3 {
        for &v in &CONSTANT_GRID {
            let mut trial = k;
            match which {
                0 => trial.gamma0 = v,
                1 => trial.rho_v = v,
                _ => trial.eta_s = v,
            }
            if trial == k {
                continue;
            }
            if let Some(r) = resolve_all(t, &trial, premise, experiment, o, &fixed) {
                if best.as_ref().is_none_or(|b| effort(&r) < effort(&b.1)) {
                    best = Some((trial, r));
                    k = trial;
                }
            }
        }
    }
    best
}

/// The gain set of per-coordinate results `r` on template `t`.
fn assemble<const N: usize>(t: &PaperGains<N>, r: &[CoordinateResult]) -> PaperGains<N> {
    let mut g = *t;
    for c in r {
        let i = c.index;
        (g.observer.eta[i], g.observer.gamma[i]) = c.exponents[0];
        (g.reaching.v1[i], g.reaching.v2[i]) = c.exponents[1];
        (g.surface.b1[i], g.surface.g1[i]) = c.exponents[2];
        for (j, (sec, key)) in GAINS.iter().enumerate() {
            let idx = gains_file::field_index(sec, key).expect("decision gain");
            let mut v = gains_file::field(&g, idx);
            v[i] = c.solved.gains[j];
            gains_file::set_field(&mut g, idx, v);
        }
    }
    g
}

/// `max(a, b)` per coordinate (both at `a`'s time scale).
fn raise(a: &DisturbanceBounds, b: &DisturbanceBounds) -> DisturbanceBounds {
    debug_assert_eq!(a.time_scale, b.time_scale);
    let m = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(x, y)| x.max(*y)).collect();
    DisturbanceBounds {
        t_max: m(&a.t_max, &b.t_max),
        t_rate_max: m(&a.t_rate_max, &b.t_rate_max),
        t_jump: m(&a.t_jump, &b.t_jump),
        time_scale: a.time_scale,
    }
}

/// The premise at each time scale of [`bounds::PREMISE_SCALES`], raised scale by scale.
#[derive(Clone, Debug)]
struct Candidates(Vec<DisturbanceBounds>);

impl Candidates {
    /// Each candidate raised to `other`'s bound at the same time scale.
    fn raise(&mut self, other: &[DisturbanceBounds]) {
        for c in &mut self.0 {
            if let Some(o) = other.iter().find(|o| o.time_scale == c.time_scale) {
                *c = raise(c, o);
            }
        }
    }

    /// The candidate at time scale `dt`.
    fn at(&self, dt: f64) -> DisturbanceBounds {
        self.0
            .iter()
            .find(|c| c.time_scale == dt)
            .cloned()
            .unwrap_or_else(|| self.0[0].clone())
    }
}

/// The a-priori premise of gains `g` under constants `k`, at every premise time scale.
fn estimate<G: GeneratedModel<N>, const N: usize>(
    experiment: &Experiment<N>,
    g: &PaperGains<N>,
    k: &ProofConstants,
) -> Vec<DisturbanceBounds> {
    let b = bounds::bounds(g, k);
    let window = (0..N)
        .map(|i| b.observer.tightest[i] + b.reaching.tightest[i])
        .fold(0.0, f64::max);
    let settle = b
        .settling_of(bounds::Variant::Tightest)
        .into_iter()
        .fold(0.0, f64::max);
    let t_end = experiment
        .scenario
        .duration
        .min(2.0 * (window + settle) + 1.0)
        .max(window);
    premise::estimate(&G::specialized(), experiment, g, window, t_end).by_scale
}

/// The premise time scale of the next round, chosen once: when a certificate finds the
/// premise exceeded at the default scale (module docs, "Premise time scale"). Of the
/// candidates, the one with which the last round's exponents and constants `k` give the
/// least effort, re-solved.
fn choose_scale<const N: usize>(
    t: &PaperGains<N>,
    k: &ProofConstants,
    candidates: &Candidates,
    experiment: &Experiment<N>,
    o: &SynthOptions,
    last: &[CoordinateResult],
) -> Option<DisturbanceBounds> {
    candidates
        .0
        .iter()
        .filter_map(|c| resolve_all(t, k, c, experiment, o, last).map(|r| (effort(&r), c)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c.clone())
}

/// Synthesises gains for `experiment` on model `G` from template `template` (module
/// docs). `work` is where the candidate gain file is written for its certificate.
pub fn synthesize<G: GeneratedModel<N>, const N: usize>(
    experiment: &Experiment<N>,
    template: &PaperGains<N>,
    o: &SynthOptions,
    work: &Path,
    observer: &dyn certify::SweepObserver,
) -> Result<Synthesis<N>, SynthError> {
    let started = std::time::Instant::now();
    let Some(budget) = experiment.requirement.budget else {
        return Err(SynthError::Option(
            "a settling budget is required (--budget or requirement.budget)".into(),
        ));
    };
    validate(o)?;
    below_minimum_time(experiment, budget)?;
    below_accuracy_floor(experiment)?;
    let mut t = *template;
    let notes = prepare_template(&mut t, &experiment.requirement.accuracy);
    let mut candidates = Candidates(estimate::<G, N>(experiment, &t, &o.constants));
    let mut premise = candidates.0[0].clone();
    let mut source = "estimated for the template".to_string();
    let mut rounds = Vec::new();
    let mut a_priori = 0;
    let mut last: Option<(ProofConstants, Vec<CoordinateResult>)> = None;
    let mut peaks: Option<Vec<f64>> = None;
    let mut lost_loop = None;
    let mut near_miss: Option<(f64, f64)> = None;
    for _ in 0..o.rounds.max(1) {
        let Some((k, r)) = solve_with_constants(&t, &premise, experiment, o) else {
            rounds.push(Round::new(&premise, &source, o.constants, None));
            break;
        };
        let g = assemble(&t, &r);
        let mut round = Round::new(&premise, &source, k, Some(effort(&r)));
        // The premise of the new gains, a priori: if it grew by more than
        // ESTIMATE_TOLERANCE, synthesise again (at most ESTIMATE_ROUNDS times); smaller
        // changes are left to the certificate, which measures the premise itself.
        if a_priori < ESTIMATE_ROUNDS {
            candidates.raise(&estimate::<G, N>(experiment, &g, &k));
            let est = candidates.at(premise.time_scale);
            if premise_grew(&est, &premise) {
                premise = est;
                source = "estimated for the previous round's gains".into();
                rounds.push(round);
                last = Some((k, r));
                a_priori += 1;
                continue;
            }
        }
        let file = candidate_file(experiment, g, k, &premise, budget);
        if o.samples == 0 {
            rounds.push(round);
            return Ok(done(Some(file), r, rounds, None, None, notes, started));
        }
        let text = gains_file::file_to_toml(&file, &header(experiment, &r, o, &premise, &source));
        let cert = certify_candidate::<G, N>(experiment, o, work, text, observer)?;
        if cert.ok {
            rounds.push(round);
            let s = done(Some(file), r, rounds, Some(cert), None, notes, started);
            return Ok(s);
        }
        round.certificate_failures = cert.failures.clone();
        let factor = (!cert.assumptions.hold).then_some(cert.assumptions.worst_ratio);
        let this_effort = round.effort.unwrap_or(f64::NAN);
        rounds.push(round);
        lost_loop = LostLoop::after(rounds.len() - 1, factor, this_effort, near_miss);
        if lost_loop.is_some() {
            last = Some((k, r));
            break;
        }
        near_miss = factor
            .filter(|f| *f <= NEAR_MISS_FACTOR)
            .map(|f| (f, this_effort));
        let first_failure = factor.is_some() && premise.time_scale == bounds::PREMISE_TIME_SCALE;
        let margin = match near_miss {
            Some(_) => NEAR_MISS_MARGIN,
            None => MEASURED_MARGIN,
        };
        candidates.raise(&measured_premise(&cert, margin));
        (premise, source) = raised_premise(&candidates, &premise, margin, first_failure, || {
            choose_scale(&t, &k, &candidates, experiment, o, &r)
        });
        // The plant saturates at the limit, so a commanded peak above it is not a failure
        // (the certificate's `after_saturation` proof); it is reported if synthesis fails.
        peaks = over_torque_limit(experiment, &cert).then(|| cert.measured.max_abs_torque.clone());
        last = Some((k, r));
    }
    let r = last.map(|l| l.1).unwrap_or_default();
    // The closest budget only where the program itself failed (not the certificate).
    let infeasible = rounds.last().is_some_and(|r| r.effort.is_none());
    let closest = infeasible
        .then(|| closest_budget(&t, &premise, experiment, o, budget))
        .flatten();
    let mut s = done(None, r, rounds, None, closest, notes, started);
    s.closest_torque_limit = peaks.filter(|_| lost_loop.is_none());
    s.lost_loop = lost_loop;
    Ok(s)
}

/// The premise of the next round after a failed certificate: the candidates (raised to
/// the certificate's measurements) at the current time scale, or, on the first premise
/// failure at the default scale, the candidate of least effort (`choose`), with the
/// sentence that says where it came from.
fn raised_premise(
    candidates: &Candidates,
    premise: &DisturbanceBounds,
    margin: f64,
    first_failure: bool,
    choose: impl FnOnce() -> Option<DisturbanceBounds>,
) -> (DisturbanceBounds, String) {
    let raised = candidates.at(premise.time_scale);
    let mut source = format!("raised to the certificate's measured maxima x {margin}");
    match first_failure
        .then(choose)
        .flatten()
        .filter(|c| c.time_scale != premise.time_scale)
    {
        Some(c) => {
            source += &format!(
                "; time scale {} s (of least effort) once the premise failed at {} s",
                c.time_scale, premise.time_scale
            );
            (c, source)
        }
        None => (raised, source),
    }
}

/// Whether the a-priori premise `est` of new gains exceeds `premise` (rate or jump of
/// T) by more than [`ESTIMATE_TOLERANCE`] in some coordinate.
fn premise_grew(est: &DisturbanceBounds, premise: &DisturbanceBounds) -> bool {
    let grew = |e: &[f64], p: &[f64]| {
        e.iter()
            .zip(p)
            .any(|(e, p)| *e > p * (1.0 + ESTIMATE_TOLERANCE))
    };
    grew(&est.t_rate_max, &premise.t_rate_max) || grew(&est.t_jump, &premise.t_jump)
}

/// The gain file of a candidate: gains `g`, constants `k`, its premise and requirement.
fn candidate_file<const N: usize>(
    experiment: &Experiment<N>,
    g: PaperGains<N>,
    k: ProofConstants,
    premise: &DisturbanceBounds,
    budget: f64,
) -> GainFile<N> {
    GainFile {
        gains: g,
        constants: Some(k),
        premise: Some(premise.clone()),
        requirement: Some(RequirementRecord {
            budget: Some(budget),
            accuracy: Some(experiment.requirement.accuracy.clone()),
            torque_limit: experiment.requirement.torque_limit.clone(),
            ..fxt_sim::gains_file::flown_loop_record(experiment)
        }),
    }
}

/// Writes candidate gain file `text` to `work` and certifies it with `o.samples` runs.
fn certify_candidate<G: GeneratedModel<N>, const N: usize>(
    experiment: &Experiment<N>,
    o: &SynthOptions,
    work: &Path,
    text: String,
    observer: &dyn certify::SweepObserver,
) -> Result<Certificate, SynthError> {
    std::fs::write(work, &text).map_err(|source| certify::CertifyError::Io {
        path: work.display().to_string(),
        source,
    })?;
    // Certified from the text just written, parsed once: the certificate hashes it.
    let candidate = Source::Text {
        label: work.display().to_string(),
        text,
    };
    let loaded = gains_file::load_source::<N>(&candidate, G::NAME).map_err(CheckError::from)?;
    let sweep = SweepOptions {
        samples: o.samples,
        seed: o.seed,
        ..SweepOptions::default()
    };
    Ok(certify::certify_model::<G, N>(
        &experiment.scenario,
        &experiment.file,
        &loaded,
        &sweep,
        &CheckOptions::default(),
        observer,
    )?)
}

/// The disturbance bounds a certificate measured at each premise time scale, times
/// `margin` ([`MEASURED_MARGIN`] or [`NEAR_MISS_MARGIN`]).
fn measured_premise(cert: &Certificate, margin: f64) -> Vec<DisturbanceBounds> {
    let margin = |v: &[f64]| v.iter().map(|v| v * margin).collect();
    let m = &cert.measured;
    m.premise_by_scale
        .iter()
        .map(|s| DisturbanceBounds {
            t_max: margin(&m.sup_t),
            t_rate_max: margin(&s.t_rate),
            t_jump: margin(&s.t_jump),
            time_scale: s.time_scale,
        })
        .collect()
}

/// Refuses a budget below the least time the actuators allow
/// (`Requirement::minimum_time`): no gains can meet it.
/// The accuracy the measurements allow on coordinate `i`, a lower estimate: half the
/// encoder step `Δᵢ` (two positions in one encoder cell give the controller the same
/// measurement, so no controller that sees them can hold `|eᵢ|` below `Δᵢ/2` for every
/// reference), and at least the standard deviation `σᵢ` of the position noise (the
/// controller has no filter: it tracks the noisy measurement, whose error is `σᵢ`).
pub fn accuracy_floor(sensors: &fxt_sim::sim::Sensors, i: usize) -> f64 {
    let step = sensors.quantization.get(i).copied().unwrap_or(0.0);
    let noise = sensors.noise_q.get(i).copied().unwrap_or(0.0);
    (step / 2.0).max(noise)
}

/// Refuses an accuracy below [`accuracy_floor`] on some coordinate, with its numbers.
fn below_accuracy_floor<const N: usize>(experiment: &Experiment<N>) -> Result<(), SynthError> {
    let sensors = &experiment.config.sensors;
    let accuracy = &experiment.requirement.accuracy;
    match (0..N).find(|&i| accuracy[i] < accuracy_floor(sensors, i)) {
        Some(i) => Err(SynthError::Option(format!(
            "--accuracy {}: below what the measurements allow on coordinate {i} ({}): {:.4e} \
             (half the encoder step {:?} or the position noise {:?}, the larger; a lower \
             estimate: docs/bounds.md)",
            accuracy[i],
            experiment.coordinates[i],
            accuracy_floor(sensors, i),
            sensors.quantization.get(i).copied().unwrap_or(0.0),
            sensors.noise_q.get(i).copied().unwrap_or(0.0),
        ))),
        None => Ok(()),
    }
}

fn below_minimum_time<const N: usize>(
    experiment: &Experiment<N>,
    budget: f64,
) -> Result<(), SynthError> {
    let Some(mt) = &experiment.requirement.minimum_time else {
        return Ok(());
    };
    match mt.iter().enumerate().find(|(_, t)| **t > budget) {
        Some((i, t)) => Err(SynthError::Option(format!(
            "--budget {budget}: below the least time the actuators allow on coordinate {i} ({}): \
             {t:.4} s to move through the initial set ({:?}) with the torque limit {:?} \
             (requirement.minimum_time, a lower estimate: docs/bounds.md)",
            experiment.coordinates[i],
            experiment.requirement.initial_error[i],
            experiment.requirement.torque_limit
        ))),
        None => Ok(()),
    }
}

/// Whether a certificate's peak |τ| exceeds the requirement's torque limit somewhere.
fn over_torque_limit<const N: usize>(experiment: &Experiment<N>, cert: &Certificate) -> bool {
    experiment
        .requirement
        .torque_limit
        .as_ref()
        .is_some_and(|lim| {
            cert.measured
                .max_abs_torque
                .iter()
                .zip(lim)
                .any(|(m, l)| m > l)
        })
}

fn done<const N: usize>(
    file: Option<GainFile<N>>,
    r: Vec<CoordinateResult>,
    rounds: Vec<Round>,
    certificate: Option<Certificate>,
    closest_budget: Option<f64>,
    notes: Vec<String>,
    started: std::time::Instant,
) -> Synthesis<N> {
    Synthesis {
        file,
        coordinates: r,
        rounds,
        certificate,
        closest_budget,
        closest_torque_limit: None,
        lost_loop: None,
        notes,
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// The smallest budget (doubling, then bisection to 2 %) that the program meets with the
/// last premise, if any up to 1000 times the requested one.
fn closest_budget<const N: usize>(
    t: &PaperGains<N>,
    premise: &DisturbanceBounds,
    experiment: &Experiment<N>,
    o: &SynthOptions,
    budget: f64,
) -> Option<f64> {
    let fast = SynthOptions {
        search_exponents: false,
        search_constants: false,
        ..o.clone()
    };
    let feasible = |b: f64| {
        let mut y = experiment.clone();
        y.requirement.budget = Some(b);
        solve_all(t, &fast.constants, premise, &y, &fast).is_some()
    };
    let mut hi = budget;
    while !feasible(hi) {
        hi *= 2.0;
        if hi > 1000.0 * budget {
            return None;
        }
    }
    let mut lo = hi / 2.0;
    while hi / lo > 1.02 {
        let mid = (lo * hi).sqrt();
        if feasible(mid) {
            hi = mid
        } else {
            lo = mid
        }
    }
    Some(hi)
}

fn validate(o: &SynthOptions) -> Result<(), SynthError> {
    let [lo, hi] = o.gain_box;
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(SynthError::Option(format!(
            "gain box [{lo}, {hi}]: need 0 < min < max < inf"
        )));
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
    Ok(())
}

/// `verify synthesize`: gains for the scenario's requirement, confirmed by a certificate.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthRequest {
    /// The scenario (its requirement: `budget`, `accuracy`, `torque_limit`) and model.
    pub scenario: ScenarioRequest,
    /// Template gain file for the gains the synthesis does not set (default: Table 2).
    pub template: Option<Source>,
    /// The synthesis settings.
    pub options: SynthOptions,
    /// Where to write the gain file (and its certificate next to it) if it passes.
    pub out: Option<PathBuf>,
}

impl SynthRequest {
    /// Resolves the request and synthesises, reporting the confirming sweep to `observer`;
    /// returns the report `verify synthesize --json` prints.
    pub fn run(
        &self,
        observer: &dyn certify::SweepObserver,
    ) -> Result<serde_json::Value, SynthError> {
        let r = self.scenario.resolve().map_err(CheckError::from)?;
        r.model.dispatch(SynthOn {
            r: &r,
            q: self,
            observer,
        })
    }
}

struct SynthOn<'a> {
    r: &'a ResolvedScenario,
    q: &'a SynthRequest,
    observer: &'a dyn certify::SweepObserver,
}

impl ModelVisitor for SynthOn<'_> {
    type Output = Result<serde_json::Value, SynthError>;
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output {
        let template = match &self.q.template {
            Some(t) => {
                gains_file::load_source::<N>(t, G::NAME)
                    .map_err(CheckError::from)?
                    .value
                    .gains
            }
            None => fxt_sim::scenario::default_gains::<N>(),
        };
        synthesize_and_write::<G, N>(
            &self.r.scenario,
            &self.r.label,
            &template,
            &self.q.options,
            self.q.out.as_deref(),
            self.observer,
        )
    }
}

/// The effort weights of `items` (`K4=2`, `K_s=0.1`; the other gains weigh 1).
pub fn weights(items: &[(String, f64)]) -> Result<[f64; 9], SynthError> {
    let mut w = [1.0; 9];
    let keys: Vec<&str> = GAINS.iter().map(|(_, k)| *k).collect();
    for (k, v) in items {
        let j = keys
            .iter()
            .position(|key| *key == k.trim())
            .ok_or_else(|| {
                SynthError::Option(format!(
                    "--weights: unknown gain `{k}`; decision gains: {}",
                    keys.join(", ")
                ))
            })?;
        w[j] = *v;
    }
    Ok(w)
}

/// `KEY=VALUE` items of `--weights` as (gain, weight).
pub fn parse_weight_items(items: &[String]) -> Result<Vec<(String, f64)>, SynthError> {
    items
        .iter()
        .filter(|s| !s.is_empty())
        .map(|it| {
            let (k, v) = it.split_once('=').ok_or_else(|| {
                SynthError::Option(format!("--weights entry `{it}` is not KEY=VALUE"))
            })?;
            let v = v
                .trim()
                .parse()
                .map_err(|_| SynthError::Option(format!("--weights: `{v}` is not a number")))?;
            Ok((k.trim().to_string(), v))
        })
        .collect()
}

/// [`SynthRequest::run`] for model `G` from template gains `t`.
pub fn synthesize_and_write<G: GeneratedModel<N>, const N: usize>(
    sc: &Scenario,
    label: &str,
    t: &PaperGains<N>,
    o: &SynthOptions,
    out: Option<&Path>,
    observer: &dyn certify::SweepObserver,
) -> Result<serde_json::Value, SynthError> {
    let experiment = Experiment::<N>::new::<G>(sc, label).map_err(CheckError::from)?;
    // Candidates are written next to `out` (or into the temporary folder) and certified
    // there; a passing one is renamed to `out`, so the certificate names the file it
    // certified and its SHA-256 matches.
    let work: PathBuf = out
        .map(|p| p.with_extension("candidate.toml"))
        .unwrap_or_else(|| {
            std::env::temp_dir().join(format!("fxt-synth-{}.toml", std::process::id()))
        });
    let mut s = synthesize::<G, N>(&experiment, t, o, &work, observer)?;
    let mut written = Vec::new();
    match (&s.file, out) {
        (Some(f), Some(out)) => {
            let io = |source| certify::CertifyError::Io {
                path: out.display().to_string(),
                source,
            };
            if s.certificate.is_some() {
                certify::replace_with(&work, out).map_err(io)?;
            } else {
                let last = s.rounds.last().map(|r| r.source.as_str()).unwrap_or("");
                let premise = f.premise.clone().unwrap_or(DisturbanceBounds {
                    t_max: vec![],
                    t_rate_max: vec![],
                    t_jump: vec![],
                    time_scale: fxt_proof::bounds::PREMISE_TIME_SCALE,
                });
                std::fs::write(
                    out,
                    gains_file::file_to_toml(
                        f,
                        &header(&experiment, &s.coordinates, o, &premise, last),
                    ),
                )
                .map_err(io)?;
            }
            written.push(out.display().to_string());
            if let Some(c) = &mut s.certificate {
                c.gains_file = out.display().to_string();
                let cp = out.with_extension("certificate.json");
                certify::write_atomic(&cp, c)?;
                written.push(cp.display().to_string());
            }
        }
        _ => {
            let _ = std::fs::remove_file(&work);
        }
    }
    Ok(serde_json::json!({
        "ok": s.file.is_some(),
        "model": G::NAME,
        "requirement": experiment.requirement,
        "options": o,
        "synthesis": s,
        "gains": s.file.as_ref().map(|f| decision_table(&f.gains)),
        "constants": s.file.as_ref().and_then(|f| f.constants),
        "premise": s.file.as_ref().and_then(|f| f.premise.clone()),
        "certificate": s.certificate.as_ref().map(|c| serde_json::json!({
            "ok": c.ok, "samples": c.runs.len(), "measured": c.measured, "phase_bounds": c.phase_bounds, "bound_to_measured": c.bound_to_measured,
        })),
        "written": written,
    }))
}

/// `section.key → values` of every gain the synthesis sets.
fn decision_table<const N: usize>(g: &PaperGains<N>) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (sec, key) in GAINS.iter().chain(&[
        ("observer", "eta"),
        ("observer", "gamma"),
        ("reaching", "v1"),
        ("reaching", "v2"),
        ("surface", "b1"),
        ("surface", "g1"),
        ("surface", "B1"),
        ("surface", "omega_e"),
    ]) {
        let idx = gains_file::field_index(sec, key).expect("known key");
        m.insert(
            format!("{sec}.{key}"),
            serde_json::json!(gains_file::field(g, idx).to_vec()),
        );
    }
    serde_json::Value::Object(m)
}

fn header<const N: usize>(
    experiment: &Experiment<N>,
    coordinates: &[CoordinateResult],
    o: &SynthOptions,
    premise: &DisturbanceBounds,
    source: &str,
) -> Vec<String> {
    let cmd: Vec<String> = std::env::args().collect();
    let mut h = vec![
        format!("Synthesized by: {}", cmd.join(" ")),
        format!(
            "Requirement: budget {:?} s, accuracy {:?}, torque limit {:?}; scenario {}",
            experiment.requirement.budget,
            experiment.requirement.accuracy,
            experiment.requirement.torque_limit,
            experiment.file
        ),
        format!("Effort weights {:?} on {:?}", o.weights, GAINS.map(|g| g.1)),
    ];
    h.push(format!(
        "Premise ({source}): rate of T <= {:?}, jump <= {:?}",
        premise.t_rate_max, premise.t_jump
    ));
    for c in coordinates {
        h.push(format!(
            "coordinate {} ({}): settling bound {:.4} s, region {:.3e}, reaching region carried by {:?}, exponents {:?}",
            c.index, c.name, c.solved.settling, c.solved.region, c.carrier, c.exponents
        ));
        if let Some(s) = &c.stiffness {
            h.push(format!(
                "  sampled loop: slopes x control period {:.3} (sliding), {:.3} (K4), {:.3} (K_s); at most {SAMPLED_STIFFNESS}",
                s.sliding, s.reaching, s.observer
            ));
        }
    }
    h.push(
        "Certified by the certificate file next to this one (verify certify re-runs it).".into(),
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop counts as lost only for a large excess right after a near miss: not for a
    /// large excess on its own (round 0's chatter, or gains that never held), nor for a
    /// small one.
    #[test]
    fn a_lost_loop_is_a_large_excess_after_a_near_miss() {
        let lost = LostLoop::after(3, Some(85.4), 188.0, Some((1.26, 124.0))).unwrap();
        assert_eq!(
            (lost.round, lost.factor, lost.previous_factor),
            (3, 85.4, 1.26)
        );
        assert_eq!((lost.effort, lost.previous_effort), (188.0, 124.0));
        assert!(LostLoop::after(0, Some(13.0), 75.0, None).is_none());
        assert!(LostLoop::after(2, Some(1.2), 110.0, Some((1.5, 100.0))).is_none());
        assert!(LostLoop::after(2, None, 110.0, Some((1.5, 100.0))).is_none());
        assert!(LostLoop::after(2, Some(LOST_LOOP_FACTOR), 1.0, Some((1.0, 1.0))).is_none());
    }
}
