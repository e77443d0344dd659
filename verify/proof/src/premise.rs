//! The premise of the accuracy chain (Assumptions 1–2: `|Tᵢ| ≤ χ̄ᵢ`, `|Ṫᵢ| ≤ χᵢ` on the
//! window `[t_w, ∞)`), estimated from the model, the uncertainty, the disturbance and the
//! gains before any closed-loop simulation is run.
//!
//! With the nominal model `H₀ = fH`, `C₀ = fC`, `g₀ = fg`, (7) gives
//!
//! ```text
//! T = H₀⁻¹(d − ΔH q̈ − ΔC q̇ − Δg) = (1/f) H⁻¹ (d − (1−f)·ID(q, q̇, q̈))       [lumped]
//! ```
//!
//! with `ID` the model's inverse dynamics. `T` depends on the motion through `q̈`, so the
//! estimate follows motions the closed loop makes:
//!
//! * **the reference**: `q = q_d`, `q̈ = q̈_d`, over one period of the slowest signal;
//! * **the transient**: the *ideal* closed loop of the gains (perfect observer, `σ = 0`),
//!   where every coordinate obeys its own scalar dynamics `ṡ = R(s)` on the surface
//!   `s = ė + F(e)`, i.e. `ë = R(s) − Ḟ(e, ė)`, from the corners of the initial set (all
//!   low, all high, alternating) and two random points; `T` is evaluated along each from
//!   `t_w` on (the premise window, [`crate::bounds::chain`]).
//!
//! Each is taken at the corners of the uncertainty and disturbance classes (`f` at both
//! ends of its range; the largest disturbance amplitude; both ends of its frequency
//! range). The rate and jump of `T` are measured at the premise time scale
//! ([`crate::bounds::PREMISE_TIME_SCALE`], [`RateMeter`]) exactly as the certificate's
//! probe measures them. The maxima are multiplied by the stated safety factor
//! ([`SAFETY_FACTOR`]).
//!
//! **It is an estimate, not a proof**: the real observer error and the motion before
//! `t_w` are not modelled. `verify certify` measures `sup|T|` and `sup|Ṫ|` along every
//! run and reports the premise as failed where a run exceeds it; `verify synthesize`
//! then raises the bounds to the measured values times `fxt_synth::MEASURED_MARGIN`.

use crate::bounds::{DisturbanceBounds, PREMISE_SCALES, PREMISE_TIME_SCALE};
use fxt_control::paper::PaperGains;
use fxt_control::{ArctanReachingLaw, Dynamics, Harmonic, NftsmSurface};
use fxt_sim::scenario::{Experiment, Requirement};
use fxt_sim::sim::RateMeter;
use serde::Serialize;

/// Factor on the sampled maxima.
pub const SAFETY_FACTOR: f64 = 1.5;

/// The estimate and how it was obtained.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PremiseEstimate {
    /// The bounds (sampled maxima times the safety factor) at [`PREMISE_TIME_SCALE`].
    pub bounds: DisturbanceBounds,
    /// The bounds at each of [`PREMISE_SCALES`] (the first is [`Self::bounds`]).
    pub by_scale: Vec<DisturbanceBounds>,
    /// The sampled maxima.
    pub sampled: DisturbanceBounds,
    /// The factor.
    pub safety_factor: f64,
    /// Start of the window the `Ṫ` maxima are taken over (s).
    pub window_start: f64,
    /// Number of states at which `T` was evaluated.
    pub samples: usize,
    /// The method in words.
    pub method: &'static str,
}

/// `T(q, q̇, q̈, t)` of (7) for nominal factor `f` and disturbance `d` ([lumped] above);
/// `None` where `H` is singular.
pub fn lumped<M: Dynamics<N>, const N: usize>(
    model: &M,
    f: f64,
    q: &[f64; N],
    qd: &[f64; N],
    qdd: &[f64; N],
    d: &[f64; N],
) -> Option<[f64; N]> {
    let id = model.inverse_dynamics(q, qd, qdd);
    let g = model.gravity_torque(q);
    // H⁻¹x = FD(q, 0, x + g): forward dynamics at zero velocity subtracts only g.
    let x: [f64; N] = core::array::from_fn(|i| d[i] - (1.0 - f) * id[i] + g[i]);
    let y = model.forward_dynamics(q, &[0.0; N], &x).ok()?;
    Some(core::array::from_fn(|i| y[i] / f))
}

/// The number of premise time scales.
const SCALES: usize = PREMISE_SCALES.len();

/// Running maxima of `|T|` and of its rate and jump ([`RateMeter`]) at each premise time
/// scale over sampled motions.
struct Maxima<const N: usize> {
    t_max: [f64; N],
    rate_max: [[f64; N]; SCALES],
    jump_max: [[f64; N]; SCALES],
    samples: usize,
}

impl<const N: usize> Maxima<N> {
    fn new() -> Self {
        Self {
            t_max: [0.0; N],
            rate_max: [[0.0; N]; SCALES],
            jump_max: [[0.0; N]; SCALES],
            samples: 0,
        }
    }

    /// Adds the motion `states` (`(t, q, q̇, q̈)`, increasing `t`) under `(f, d)`.
    fn add_motion<M: Dynamics<N>>(
        &mut self,
        model: &M,
        f: f64,
        d: &Harmonic<N>,
        states: impl Iterator<Item = (f64, [f64; N], [f64; N], [f64; N])>,
    ) {
        let mut meters = PREMISE_SCALES.map(|dt| [RateMeter::new(dt, f64::NEG_INFINITY); N]);
        for (t, q, qd, qdd) in states {
            let Some(tv) = lumped(model, f, &q, &qd, &qdd, &d.value(t)) else {
                continue;
            };
            self.samples += 1;
            for i in 0..N {
                self.t_max[i] = self.t_max[i].max(tv[i].abs());
                meters.iter_mut().for_each(|m| m[i].push(t, tv[i]));
            }
        }
        for (k, scale) in meters.iter().enumerate() {
            for (i, m) in scale.iter().enumerate() {
                self.rate_max[k][i] = self.rate_max[k][i].max(m.rate);
                self.jump_max[k][i] = self.jump_max[k][i].max(m.jump);
            }
        }
    }
}

/// The initial errors and rates the transient part starts from.
fn initial_points<const N: usize>(
    req: &Requirement,
    qd_ref0: &[f64; N],
) -> Vec<([f64; N], [f64; N])> {
    let lo: [f64; N] = core::array::from_fn(|i| req.initial_error[i][0]);
    let hi: [f64; N] = core::array::from_fn(|i| req.initial_error[i][1]);
    let v = |sign: f64| -> [f64; N] {
        core::array::from_fn(|i| sign * req.initial_velocity[i] - qd_ref0[i])
    };
    let alt = |a: &[f64; N], b: &[f64; N]| -> [f64; N] {
        core::array::from_fn(|i| if i % 2 == 0 { a[i] } else { b[i] })
    };
    let mut rng = fxt_sim::rng::Rng::new(0x9e37, 0);
    let random = |r: &mut fxt_sim::rng::Rng| -> ([f64; N], [f64; N]) {
        let e = core::array::from_fn(|i| r.uniform(lo[i], hi[i]));
        let ed = core::array::from_fn(|i| {
            r.uniform(-req.initial_velocity[i], req.initial_velocity[i]) - qd_ref0[i]
        });
        (e, ed)
    };
    vec![
        (lo, v(-1.0)),
        (hi, v(1.0)),
        (alt(&lo, &hi), v(1.0)),
        (alt(&hi, &lo), v(-1.0)),
        random(&mut rng),
        random(&mut rng),
    ]
}

/// The ideal closed loop of one coordinate: `ë = R(s) − Ḟ(e, ė)`, `s = ė + F(e)`.
struct IdealLoop<'a, const N: usize> {
    surface: &'a NftsmSurface<N>,
    law: &'a ArctanReachingLaw<N>,
}

impl<const N: usize> IdealLoop<'_, N> {
    fn accel(&self, i: usize, e: f64, ed: f64) -> f64 {
        let p = self.surface.point(i, e, ed);
        self.law.rate_i(i, p.s).0 - p.drift
    }

    /// `(ė, ë)` after one RK4 step of `h` from `(e, ė)`.
    fn step(&self, i: usize, e: f64, ed: f64, h: f64) -> (f64, f64) {
        let f = |e: f64, ed: f64| (ed, self.accel(i, e, ed));
        let k1 = f(e, ed);
        let k2 = f(e + 0.5 * h * k1.0, ed + 0.5 * h * k1.1);
        let k3 = f(e + 0.5 * h * k2.0, ed + 0.5 * h * k2.1);
        let k4 = f(e + h * k3.0, ed + h * k3.1);
        (
            e + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            ed + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }
}

/// Integration step of the ideal loop (s) and the sampling interval of `T` (s).
const IDEAL_STEP: f64 = 1e-4;
const SAMPLE_EVERY: usize = 10;

/// The estimate for experiment `x` with gains `g`, window start `t_w` and the transient
/// followed up to `t_end`.
pub fn estimate<M: Dynamics<N>, const N: usize>(
    model: &M,
    experiment: &Experiment<N>,
    g: &PaperGains<N>,
    window_start: f64,
    t_end: f64,
) -> PremiseEstimate {
    let req = &experiment.requirement;
    let amp = req.disturbance_amplitude[1];
    let mut m = Maxima::<N>::new();
    let classes: Vec<(f64, Harmonic<N>)> = req
        .nominal_factor
        .iter()
        .flat_map(|&f| {
            req.disturbance_frequency
                .iter()
                .map(move |&k| (f, experiment.disturbance.scaled(amp).sped_up(k)))
        })
        .collect();
    // The reference, over one period of the slowest signal.
    let w_min = [
        experiment.reference.omega,
        experiment.disturbance.omega * req.disturbance_frequency[0],
    ]
    .into_iter()
    .filter(|w| *w > 0.0)
    .fold(f64::INFINITY, f64::min);
    let period = if w_min.is_finite() {
        std::f64::consts::TAU / w_min
    } else {
        1.0
    };
    let n_ref = 4000;
    for (f, d) in &classes {
        let motion = (0..=n_ref).map(|k| {
            let t = window_start + period * k as f64 / n_ref as f64;
            let r = experiment.reference.reference(t);
            (t, r.q, r.qd, r.qdd)
        });
        m.add_motion(model, *f, d, motion);
    }
    // The transient of the ideal closed loop.
    let (Ok(surface), Ok(law)) = (
        NftsmSurface::new(g.surface),
        ArctanReachingLaw::new(g.reaching),
    ) else {
        return finish(m, window_start);
    };
    let ideal = IdealLoop {
        surface: &surface,
        law: &law,
    };
    let steps = ((t_end / IDEAL_STEP).ceil() as usize).max(1);
    for (e0, ed0) in initial_points(req, &experiment.reference.reference(0.0).qd) {
        // One trajectory, sampled every SAMPLE_EVERY steps from the window start.
        let mut traj = Vec::with_capacity(steps / SAMPLE_EVERY + 1);
        let (mut e, mut ed) = (e0, ed0);
        for k in 0..=steps {
            let t = k as f64 * IDEAL_STEP;
            if k % SAMPLE_EVERY == 0 && t >= window_start {
                let r = experiment.reference.reference(t);
                let q: [f64; N] = core::array::from_fn(|i| r.q[i] + e[i]);
                let qd: [f64; N] = core::array::from_fn(|i| r.qd[i] + ed[i]);
                let qdd: [f64; N] =
                    core::array::from_fn(|i| r.qdd[i] + ideal.accel(i, e[i], ed[i]));
                traj.push((t, q, qd, qdd));
            }
            for i in 0..N {
                (e[i], ed[i]) = ideal.step(i, e[i], ed[i], IDEAL_STEP);
            }
            if e.iter().chain(ed.iter()).any(|v| !v.is_finite()) {
                break;
            }
        }
        for (f, d) in &classes {
            m.add_motion(model, *f, d, traj.iter().copied());
        }
    }
    finish(m, window_start)
}

fn finish<const N: usize>(m: Maxima<N>, window_start: f64) -> PremiseEstimate {
    let at = |k: usize| DisturbanceBounds {
        t_max: m.t_max.to_vec(),
        t_rate_max: m.rate_max[k].to_vec(),
        t_jump: m.jump_max[k].to_vec(),
        time_scale: PREMISE_SCALES[k],
    };
    let safe = |b: DisturbanceBounds| {
        let f = |v: &[f64]| v.iter().map(|x| x * SAFETY_FACTOR).collect();
        DisturbanceBounds {
            t_max: f(&b.t_max),
            t_rate_max: f(&b.t_rate_max),
            t_jump: f(&b.t_jump),
            time_scale: b.time_scale,
        }
    };
    let sampled = at(0);
    debug_assert_eq!(sampled.time_scale, PREMISE_TIME_SCALE);
    PremiseEstimate {
        bounds: safe(sampled.clone()),
        by_scale: (0..SCALES).map(|k| safe(at(k))).collect(),
        sampled,
        safety_factor: SAFETY_FACTOR,
        window_start,
        samples: m.samples,
        method: "T = (1/f) H^-1 (d - (1-f) ID(q, qd, qdd)) along the reference (one period of the slowest signal) and along the ideal closed loop of the gains (perfect observer) from the corners of the initial set and two random points, from the window start on; f at both ends of its range, the largest disturbance amplitude, both ends of its frequency range; rate and jump of T at each premise time scale on samples 1 ms apart; maxima times the safety factor. An estimate, not a proof: certificates check it along every run",
    }
}
