//! The reference and disturbance of a scenario, and each model's documented defaults.
//!
//! **Defaults** (`kind = "model"`, what a scenario gets when it names no signal):
//!
//! * `paper_robot` and `paper_robot_l0` (the two readings of Table 1's base geometry,
//!   [`PAPER_MODELS`]): the paper's reference (44) and disturbance (45) — the paper's own
//!   experiment.
//! * every other model, per coordinate `i` of `N` (phase `φᵢ = 2πi/N`, so the coordinates
//!   do not move in lockstep):
//!   - reference `q_d,i(t) = cᵢ + Aᵢ sin(t + φᵢ)`: `cᵢ` the middle of the URDF's joint
//!     limits (0 where none are stated), `Aᵢ = 0.3 rad` (0.03 m for a prismatic joint),
//!     at most a tenth of the joint's range;
//!   - disturbance `dᵢ(t) = Dᵢ(1 + 0.375 sin(t/4 + φᵢ))` with `Dᵢ = 0.25 s⁻²·Hᵢᵢ(q_d(0))`:
//!     by itself it would accelerate coordinate `i` by about 0.25 rad/s² (or m/s²), the
//!     size and shape of (45) on the paper's base (8 + 3 sin(t/4) N·m on
//!     `H₀₀(0) ≈ 33 kg·m²`).
//!
//! `kind = "paper"` uses (44)/(45) verbatim and needs a model with 3 coordinates: the
//! paper defines no signal for other sizes.

use super::{PerCoord, ScenarioError, SignalKind, SignalSpec};
use fxt_control::{paper, CoordinateKind, Dynamics, GeneratedModel, Harmonic};
use std::f64::consts::TAU;

/// The model whose default scenario is the paper's experiment.
pub const PAPER_MODEL: &str = "paper_robot";

/// Every model whose default scenario is the paper's experiment: [`PAPER_MODEL`] and its
/// variant with joint 1 at Table 1's `L₀ = 1.0 m` (docs/paper-reproduction.md).
pub const PAPER_MODELS: &[&str] = &[PAPER_MODEL, "paper_robot_l0"];

/// `true` for a model of [`PAPER_MODELS`] with 3 coordinates.
fn is_paper_model(name: &str, n: usize) -> bool {
    n == 3 && PAPER_MODELS.contains(&name)
}

/// Reference amplitude of the defaults (rad; m for prismatic joints: a tenth).
pub const DEFAULT_REFERENCE_AMPLITUDE: f64 = 0.3;

/// `Dᵢ/Hᵢᵢ` of the default disturbance (s⁻²).
pub const DEFAULT_DISTURBANCE_ACCELERATION: f64 = 0.25;

fn phase(i: usize, n: usize) -> f64 {
    TAU * i as f64 / n as f64
}

/// `(44)` or `(45)` as an `N`-coordinate signal (an error unless `N = 3`).
fn paper_signal<const N: usize>(
    s: &Harmonic<3>,
    file: &str,
    field: &str,
) -> Result<Harmonic<N>, ScenarioError> {
    if N != 3 {
        return Err(ScenarioError::invalid(
            file,
            field,
            "\"paper\"",
            format!("the paper's signals (44)-(45) are defined for 3 coordinates; this model has {N} (use \"model\" or \"harmonic\")"),
        ));
    }
    let a = |v: &[f64; 3]| core::array::from_fn(|i| v[i]);
    Ok(Harmonic {
        offset: a(&s.offset),
        a_sin: a(&s.a_sin),
        a_cos: a(&s.a_cos),
        omega: s.omega,
    })
}

/// The default reference of model `G` (module docs).
pub fn model_reference<G: GeneratedModel<N>, const N: usize>() -> Harmonic<N> {
    if is_paper_model(G::NAME, N) {
        return paper_signal(&paper::REFERENCE, "", "").unwrap_or(Harmonic::ZERO);
    }
    let mut h = Harmonic::<N>::ZERO;
    h.omega = 1.0;
    for (i, c) in G::COORDINATES.iter().enumerate() {
        let mut amp = match c.kind {
            CoordinateKind::Angle => DEFAULT_REFERENCE_AMPLITUDE,
            CoordinateKind::Length => 0.1 * DEFAULT_REFERENCE_AMPLITUDE,
        };
        if let Some((lo, hi)) = c.limits {
            h.offset[i] = 0.5 * (lo + hi);
            amp = amp.min(0.1 * (hi - lo));
        }
        let (s, co) = phase(i, N).sin_cos();
        h.a_sin[i] = amp * co;
        h.a_cos[i] = amp * s;
    }
    h
}

/// The default disturbance of model `G` for reference `r` (module docs).
pub fn model_disturbance<G: GeneratedModel<N>, const N: usize>(r: &Harmonic<N>) -> Harmonic<N> {
    if is_paper_model(G::NAME, N) {
        return paper_signal(&paper::DISTURBANCE, "", "").unwrap_or(Harmonic::ZERO);
    }
    let h0 = G::specialized().mass_matrix(&r.value(0.0));
    let mut d = Harmonic::<N>::ZERO;
    d.omega = 0.25;
    for (i, row) in h0.iter().enumerate() {
        let big_d = DEFAULT_DISTURBANCE_ACCELERATION * row[i];
        let (s, c) = phase(i, N).sin_cos();
        d.offset[i] = big_d;
        d.a_sin[i] = 0.375 * big_d * c;
        d.a_cos[i] = 0.375 * big_d * s;
    }
    d
}

/// The signal a spec describes; `model` is the model's default for `kind = "model"`.
pub fn resolve<const N: usize>(
    spec: &SignalSpec,
    file: &str,
    section: &str,
    paper: &Harmonic<3>,
    model: Harmonic<N>,
) -> Result<Harmonic<N>, ScenarioError> {
    let arr = |v: &Option<PerCoord>, f: &str| -> Result<[f64; N], ScenarioError> {
        match v {
            Some(v) => v.to_array::<N>(file, &format!("{section}.{f}")),
            None => Ok([0.0; N]),
        }
    };
    Ok(match spec.kind {
        SignalKind::Model => model,
        SignalKind::Paper => paper_signal(paper, file, &format!("{section}.kind"))?,
        SignalKind::None => Harmonic::ZERO,
        SignalKind::Hold => Harmonic {
            offset: arr(&spec.offset, "offset")?,
            ..Harmonic::ZERO
        },
        SignalKind::Harmonic => Harmonic {
            offset: arr(&spec.offset, "offset")?,
            a_sin: arr(&spec.sin, "sin")?,
            a_cos: arr(&spec.cos, "cos")?,
            omega: spec.omega.unwrap_or(1.0),
        },
    })
}
