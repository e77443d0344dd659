//! The numeric check at generation time: the derived `H(q)`, `C(q, q̇)` and `g(q)` of a
//! model, evaluated at sampled states, are finite, and `H` is positive definite with a
//! condition number of at most [`MAX_CONDITION`].
//!
//! The URDF's numbers are checked against physical ranges when the model is loaded (see
//! `model::validate`); those ranges rule out overflow, but not a model whose inertia
//! matrix is singular or so ill-conditioned that the forward dynamics `q̈ = H⁻¹(τ − C q̇
//! − g)` (paper eq. (1)) loses all precision: a link whose mass or inertia vanishes
//! beside heavy ones, two joints whose axes coincide, a prismatic joint on a massless
//! chain. docs/derivation.md ("Numeric ranges and the numeric check") gives the
//! decision and its reasons.

use crate::derive::Derivation;
use crate::error::{Error, Result};
use crate::expr::{Env, Id};
use crate::model::{JointKind, Robot};

/// Largest condition number `λ_max / λ_min` of `H` accepted at a sampled configuration.
///
/// The LDLᵀ forward dynamics returns accelerations with a relative error of about
/// `cond(H) · n · ε` (ε = 1.1·10⁻¹⁶ for doubles): at `10¹²` and 14 coordinates that is
/// ~10⁻³, a few correct digits; at `10¹⁶` no digit is left.
pub const MAX_CONDITION: f64 = 1e12;

/// Number of sampled states besides `q = q̇ = 0`.
pub const SAMPLES: usize = 16;

/// Seed of the sampled states (fixed: generation is deterministic).
const SEED: u64 = 0x5eed_f00d_cafe_0020;

/// Check `dynamics` (derived from `model`, in either mode: parameters take the URDF's
/// values) at `q = q̇ = 0` and at [`SAMPLES`] seeded states within the joint limits.
pub fn check(model: &Robot, dynamics: &Derivation) -> Result<()> {
    let mut rng = SplitMix64(SEED);
    let n = dynamics.dof;
    for k in 0..=SAMPLES {
        let (q, qd) = if k == 0 {
            (vec![0.0; n], vec![0.0; n])
        } else {
            sample_state(model, &mut rng)
        };
        check_state(model, dynamics, &q, &qd)?;
    }
    Ok(())
}

/// `H`, `C` and `g` at one state, as evaluated from the symbolic form.
pub struct Evaluated {
    /// Row-major `n × n`.
    pub mass: Vec<f64>,
    /// Row-major `n × n`.
    pub coriolis: Vec<f64>,
    pub gravity: Vec<f64>,
}

/// Evaluate `H`, `C` and `g` of `dynamics` at `(q, qd)` (parameters: the URDF's values).
pub fn evaluate(model: &Robot, dynamics: &Derivation, q: &[f64], qd: &[f64]) -> Evaluated {
    let n = dynamics.dof;
    let params = model.default_values();
    let zeros = vec![0.0; n];
    let env = Env {
        params: &params,
        q,
        qd,
        qdd: &zeros,
        tau: &zeros,
    };
    let mut roots: Vec<Id> = dynamics.mass.iter().flatten().copied().collect();
    roots.extend(dynamics.coriolis.iter().flatten());
    roots.extend(&dynamics.gravity);
    let mut v = dynamics.graph.evaluate(&roots, &env);
    let gravity = v.split_off(2 * n * n);
    let coriolis = v.split_off(n * n);
    Evaluated {
        mass: v,
        coriolis,
        gravity,
    }
}

/// The check at one state: every value finite, `H` positive definite and conditioned.
pub fn check_state(model: &Robot, dynamics: &Derivation, q: &[f64], qd: &[f64]) -> Result<()> {
    let n = dynamics.dof;
    let e = evaluate(model, dynamics, q, qd);
    let at = || format!("at q = {q:?}, q̇ = {qd:?}");
    let entries = [("H", &e.mass), ("C", &e.coriolis)];
    for (name, m) in entries {
        if let Some(k) = m.iter().position(|x| !x.is_finite()) {
            let (i, j) = (k / n, k % n);
            return Err(error(
                model,
                coordinate_element(model, i),
                format!(
                    "{name}[{i}][{j}] = {} {}: the dynamics are not finite",
                    m[k],
                    at()
                ),
            ));
        }
    }
    if let Some(i) = e.gravity.iter().position(|x| !x.is_finite()) {
        return Err(error(
            model,
            coordinate_element(model, i),
            format!(
                "g[{i}] = {} {}: the dynamics are not finite",
                e.gravity[i],
                at()
            ),
        ));
    }
    let (values, vectors) = symmetric_eigen(&e.mass, n);
    let (lo, hi) = (values[0], values[n - 1]);
    // The coordinate that moves most along the (nearly) singular direction.
    let weakest = (0..n)
        .max_by(|&a, &b| vectors[a * n].abs().total_cmp(&vectors[b * n].abs()))
        .unwrap_or(0);
    let condition = hi / lo;
    if lo <= 0.0 || condition.is_nan() || condition > MAX_CONDITION {
        let what = if lo <= 0.0 {
            "is not positive definite".to_string()
        } else {
            format!("has condition number {condition:.3e} > {MAX_CONDITION:e}")
        };
        return Err(error(
            model,
            coordinate_element(model, weakest),
            format!(
                "the inertia matrix H {what} {} (eigenvalues {lo:e} … {hi:e}; this coordinate moves most along the weakest direction): forward dynamics would lose all precision. Check the masses and inertias it moves and whether its axis repeats another joint's",
                at()
            ),
        ));
    }
    Ok(())
}

fn error(model: &Robot, element: String, message: String) -> Error {
    Error::Model {
        path: model.urdf_path.clone(),
        element,
        message,
    }
}

/// `joint "name"` for a joint coordinate, `base "name" attitude` for the base angle.
fn coordinate_element(model: &Robot, i: usize) -> String {
    let names = model.coordinate_names();
    let offset = names.len() - model.joint_count();
    match i.checked_sub(offset) {
        Some(_) => format!("joint \"{}\"", names[i]),
        None => format!("base \"{}\" attitude", model.bodies[0].name),
    }
}

/// A state within the joint limits: revolute coordinates in `[lower, upper]` when that
/// is narrower than a turn (else `[−π, π]`, every orientation), prismatic ones in
/// `[lower, upper]` clipped to `±MAX_LENGTH` (else `[−1, 1]` m); rates in `[−1, 1]`.
fn sample_state(model: &Robot, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>) {
    use std::f64::consts::PI;
    let l = crate::model::MAX_LENGTH;
    let q = model
        .coordinate_limits()
        .iter()
        .map(|(kind, lim)| {
            let (lo, hi) = match (kind, lim.position) {
                (JointKind::Revolute, Some((lo, hi))) if hi - lo <= 2.0 * PI => (lo, hi),
                (JointKind::Revolute, _) => (-PI, PI),
                (JointKind::Prismatic, Some((lo, hi))) => (lo.clamp(-l, l), hi.clamp(-l, l)),
                (JointKind::Prismatic, None) => (-1.0, 1.0),
            };
            lo + (hi - lo) * rng.unit()
        })
        .collect::<Vec<_>>();
    let qd = q.iter().map(|_| 2.0 * rng.unit() - 1.0).collect();
    (q, qd)
}

/// Eigenvalues (ascending) and eigenvectors (column `k` of the row-major result belongs
/// to eigenvalue `k`) of the symmetric `n × n` matrix `a` (row-major), by cyclic Jacobi
/// rotations: accurate to rounding in every eigenvalue, which the condition number needs.
pub fn symmetric_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = a.to_vec();
    let mut v = vec![0.0; n * n];
    (0..n).for_each(|i| v[i * n + i] = 1.0);
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        let diag: f64 = (0..n).map(|i| a[i * n + i] * a[i * n + i]).sum();
        if off <= 1e-36 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for r in p + 1..n {
                jacobi_rotate(&mut a, &mut v, n, p, r);
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| a[x * n + x].total_cmp(&a[y * n + y]));
    let values = order.iter().map(|&k| a[k * n + k]).collect();
    let mut vectors = vec![0.0; n * n];
    for (col, &k) in order.iter().enumerate() {
        for i in 0..n {
            vectors[i * n + col] = v[i * n + k];
        }
    }
    (values, vectors)
}

/// One Jacobi rotation zeroing `a[p][r]`, accumulated into the eigenvectors `v`.
fn jacobi_rotate(a: &mut [f64], v: &mut [f64], n: usize, p: usize, r: usize) {
    let apr = a[p * n + r];
    if apr == 0.0 {
        return;
    }
    let theta = (a[r * n + r] - a[p * n + p]) / (2.0 * apr);
    let t = theta.signum() / (theta.abs() + theta.hypot(1.0));
    let c = 1.0 / (t * t + 1.0).sqrt();
    let s = t * c;
    for k in 0..n {
        let (akp, akr) = (a[k * n + p], a[k * n + r]);
        a[k * n + p] = c * akp - s * akr;
        a[k * n + r] = s * akp + c * akr;
    }
    for k in 0..n {
        let (apk, ark) = (a[p * n + k], a[r * n + k]);
        a[p * n + k] = c * apk - s * ark;
        a[r * n + k] = s * apk + c * ark;
    }
    for k in 0..n {
        let (vkp, vkr) = (v[k * n + p], v[k * n + r]);
        v[k * n + p] = c * vkp - s * vkr;
        v[k * n + r] = s * vkp + c * vkr;
    }
}

/// Steele et al.'s SplitMix64: a tiny seeded generator (no dependency).
struct SplitMix64(u64);

impl SplitMix64 {
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_finds_the_eigenvalues_of_a_known_matrix() {
        // [[2, 1], [1, 2]]: eigenvalues 1 and 3.
        let (v, _) = symmetric_eigen(&[2.0, 1.0, 1.0, 2.0], 2);
        assert!(
            (v[0] - 1.0).abs() < 1e-14 && (v[1] - 3.0).abs() < 1e-14,
            "{v:?}"
        );
        // diag(1e-14, 1) plus coupling: the small eigenvalue keeps its relative accuracy.
        let (v, vec) = symmetric_eigen(&[1.0, 0.0, 0.0, 1e-14], 2);
        assert_eq!(v, vec![1e-14, 1.0]);
        assert_eq!(vec[2].abs(), 1.0, "eigenvector of 1e-14 is (0, 1): {vec:?}");
    }
}
