//! The least time the actuators allow: a lower estimate of how long moving a coordinate
//! through its largest initial error takes with the torque limit, whatever the gains.
//!
//! With `|τᵢ| ≤ τ̄ᵢ`, the acceleration is `q̈ = H⁻¹(τ − C q̇ − g)`, so from rest
//! `‖q̈‖ ≤ (‖τ̄‖ + ‖g‖)/λ_min(H)`. Moving coordinate `i` by `|eᵢ|` from rest to rest at
//! most at that acceleration takes at least `2√(|eᵢ|·λ_min(H)/(‖τ̄‖ + ‖g‖))` (bang-bang).
//! `λ_min(H)` and `‖g‖` are taken over the reference's start and eight configurations
//! drawn from the initial set (fixed seed), the smallest and the largest seen.
//!
//! Decision: this uses `λ_min(H)`, the lightest direction, because the heaviest
//! direction's `λ_max` (the form `2√(|e|·λ_max/τ̄)`) bounds only motions along it and is
//! no lower bound for a single coordinate. The estimate ignores the Coriolis term and
//! the disturbance, and the sampled configurations stand for the whole set, so it is a
//! lower *estimate* (reported as such), not a proof: a budget below it cannot be met by
//! any gains, a budget above it may still be unreachable.

use crate::rng::Rng;
use fxt_control::{Dynamics, GeneratedModel};

/// Largest eigenvalue of the symmetric positive definite `a` (power iteration).
fn largest_eigenvalue<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    // A start with a component along every eigenvector of small symmetric examples.
    let mut v: [f64; N] =
        core::array::from_fn(|i| 1.0 + 0.37 * i as f64 * if i % 2 == 0 { 1.0 } else { -1.0 });
    let mut lambda = 0.0;
    for _ in 0..300 {
        let w: [f64; N] = core::array::from_fn(|i| (0..N).map(|j| a[i][j] * v[j]).sum());
        let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return norm;
        }
        lambda = v.iter().zip(&w).map(|(a, b)| a * b).sum();
        v = w.map(|x| x / norm);
    }
    lambda
}

/// Smallest eigenvalue of the symmetric positive definite `h`: the largest of
/// `λ_max·I − h`, subtracted from `λ_max`.
pub fn smallest_eigenvalue<const N: usize>(h: &[[f64; N]; N]) -> f64 {
    let top = largest_eigenvalue(h);
    let shifted: [[f64; N]; N] =
        core::array::from_fn(|i| core::array::from_fn(|j| (i == j) as u8 as f64 * top - h[i][j]));
    top - largest_eigenvalue(&shifted)
}

/// Per coordinate, the least time to move through `max(|lo|, |hi|)` of `initial_error`
/// with `torque_limit`, about the start configuration `q0` (module docs).
pub fn minimum_time<G: GeneratedModel<N>, const N: usize>(
    q0: &[f64; N],
    initial_error: &[[f64; 2]],
    torque_limit: &[f64],
) -> Vec<f64> {
    let model = G::specialized();
    let mut rng = Rng::new(0x6d69_6e5f_7469_6d65, 0);
    let mut lambda_min = f64::INFINITY;
    let mut g_max = 0.0f64;
    for k in 0..9 {
        let q: [f64; N] = core::array::from_fn(|i| {
            let [lo, hi] = initial_error[i];
            q0[i] + if k == 0 { 0.0 } else { rng.uniform(lo, hi) }
        });
        lambda_min = lambda_min.min(smallest_eigenvalue(&model.mass_matrix(&q)));
        let g = model.gravity_torque(&q);
        g_max = g_max.max(g.iter().map(|x| x * x).sum::<f64>().sqrt());
    }
    let tau = torque_limit.iter().map(|x| x * x).sum::<f64>().sqrt();
    let accel = (tau + g_max) / lambda_min;
    initial_error
        .iter()
        .map(|[lo, hi]| 2.0 * (lo.abs().max(hi.abs()) / accel).sqrt())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The eigenvalues of a known symmetric matrix, and the bang-bang time of a unit mass.
    #[test]
    fn eigenvalues_and_the_bang_bang_time() {
        let h = [[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]];
        assert!((smallest_eigenvalue(&h) - 1.0).abs() < 1e-9);
        assert!((largest_eigenvalue(&h) - 5.0).abs() < 1e-9);
        // Unit mass, limit 2, distance 1: t = 2√(1/2).
        let t = 2.0 * (1.0f64 / 2.0).sqrt();
        assert!((2.0 * (1.0 / (2.0 / smallest_eigenvalue(&[[1.0]]))).sqrt() - t).abs() < 1e-12);
    }
}
