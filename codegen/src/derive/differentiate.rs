//! The differentiated fallback: `C` from the Christoffel symbols of `H` and the inverse
//! dynamics from Lagrange's equation, both by symbolic differentiation of the graph. The
//! tree recursions ([`super::recursion`]) are the primary forms; these are computed for
//! the expanded strategy, where differentiating the Fourier form of `H` can be cheaper,
//! and the cheaper form is kept.

use super::derivation::Derivation;
use crate::expr::{Graph, Id, Var};
use std::collections::HashMap;

/// `C` from the Christoffel symbols of `H`, by symbolic differentiation:
/// `C = ½ (Ḣ + A − Aᵀ)`, `A_ij = ∂(H q̇)_i / ∂q_j`, which is
/// `C_ij = Σ_k ½ (∂_k H_ij + ∂_j H_ik − ∂_i H_jk) q̇_k` term by term; `Ḣ − 2C = Aᵀ − A` is
/// skew-symmetric by construction.
pub(super) fn christoffel_coriolis(d: &mut Derivation) {
    let n = d.dof;
    let g = &mut d.graph;
    let qd: Vec<Id> = (0..n).map(|i| g.var(Var::Qd(i as u32))).collect();
    // p = H q̇
    let p: Vec<Id> = (0..n).map(|i| g.dot(&d.mass[i], &qd)).collect();
    // Ḣ
    let mut tmemo = HashMap::new();
    let hdot: Vec<Vec<Id>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| g.time_derivative(d.mass[i][j], &mut tmemo))
                .collect()
        })
        .collect();
    // A_ij = ∂p_i/∂q_j
    let mut a = vec![vec![g.zero(); n]; n];
    for j in 0..n {
        let mut memo = HashMap::new();
        for (i, &pi) in p.iter().enumerate() {
            a[i][j] = g.diff(pi, Var::Q(j as u32), &mut memo);
        }
    }
    let half = g.constant(0.5);
    let mut c = vec![vec![g.zero(); n]; n];
    for i in 0..n {
        for j in 0..n {
            let s = g.add(hdot[i][j], a[i][j]);
            let s = g.sub(s, a[j][i]);
            c[i][j] = g.mul(half, s);
        }
    }
    d.coriolis = c;
}

/// The rates `q̇`, the momenta `p = H q̇` and the kinetic energy `T = ½ q̇ᵀ H q̇` of
/// Lagrange's equation.
fn kinetic_energy(g: &mut Graph, mass: &[Vec<Id>]) -> (Vec<Id>, Vec<Id>, Id) {
    let n = mass.len();
    let qd: Vec<Id> = (0..n).map(|i| g.var(Var::Qd(i as u32))).collect();
    let p: Vec<Id> = (0..n).map(|i| g.dot(&mass[i], &qd)).collect();
    let half = g.constant(0.5);
    let t_half = g.dot(&p, &qd);
    let t = g.mul(half, t_half);
    (qd, p, t)
}

/// The fused inverse dynamics by Lagrange's equation, `τ = d/dt (H q̇) − ∂T/∂q + g` with
/// `T = ½ q̇ᵀ H q̇`, so that neither `H` nor `C` is formed as a matrix.
pub(super) fn lagrange_inverse(g: &mut Graph, mass: &[Vec<Id>], gravity: &[Id]) -> Vec<Id> {
    let n = mass.len();
    let (_, p, t) = kinetic_energy(g, mass);
    let mut dmemo = HashMap::new();
    let mut lag = Vec::with_capacity(n);
    for i in 0..n {
        let dp = g.time_derivative(p[i], &mut dmemo);
        let mut memo = HashMap::new();
        let dt = g.diff(t, Var::Q(i as u32), &mut memo);
        let x = g.sub(dp, dt);
        lag.push(g.add(x, gravity[i]));
    }
    lag
}

/// The bias by Lagrange's equation without the acceleration term,
/// `b = Ḣ q̇ − ∂T/∂q + g` with `T = ½ q̇ᵀ H q̇` (`Ḣ` depends on `q̇` only, `H` on `q`): the
/// inverse dynamics of [`lagrange_inverse`] at `q̈ = 0`, without its `Qdd` terms.
pub(super) fn lagrange_bias(g: &mut Graph, mass: &[Vec<Id>], gravity: &[Id]) -> Vec<Id> {
    let n = mass.len();
    let (qd, _, t) = kinetic_energy(g, mass);
    let mut tmemo = HashMap::new();
    let mut bias = Vec::with_capacity(n);
    for i in 0..n {
        let hdot: Vec<Id> = (0..n)
            .map(|j| g.time_derivative(mass[i][j], &mut tmemo))
            .collect();
        let hdq = g.dot(&hdot, &qd);
        let mut memo = HashMap::new();
        let dt = g.diff(t, Var::Q(i as u32), &mut memo);
        let x = g.sub(hdq, dt);
        bias.push(g.add(x, gravity[i]));
    }
    bias
}
