//! Operation counts of the generated functions.

use crate::derive::Derivation;
use crate::expr::Id;

/// Operation counts of one variant, per generated function (what one call evaluates).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Stats {
    pub mass_matrix: usize,
    pub coriolis_matrix: usize,
    pub mass_and_coriolis: usize,
    /// `H` and the bias `C q̇ + g` together (the fused `mass_and_bias`).
    pub mass_and_bias: usize,
    pub gravity_torque: usize,
    pub inverse_dynamics: usize,
    /// The solve and the LDLᵀ pivots it checks.
    pub forward_dynamics: usize,
    /// Free-floating models only.
    pub base_twist: Option<usize>,
    /// Spatial free-floating models only.
    pub generalized_jacobians: Option<usize>,
}

/// Operation counts (add + mul + div + sqrt + sin/cos, shared subexpressions counted once;
/// parameter-only work is free: it is folded in, or precomputed by `Model::new`).
pub fn stats(d: &Derivation) -> Stats {
    let g = &d.graph;
    let ops = |roots: &[Id]| g.op_count(roots, |id| !g.is_stateful(id)).total();
    let c: Vec<Id> = d.coriolis.iter().flatten().copied().collect();
    let mut fwd = d.forward.clone();
    fwd.extend(&d.pivots);
    Stats {
        mass_matrix: ops(&upper(&d.mass)),
        coriolis_matrix: ops(&c),
        mass_and_coriolis: d.mass_and_coriolis_ops(),
        mass_and_bias: d.mass_and_bias_ops(),
        gravity_torque: ops(&d.gravity),
        inverse_dynamics: ops(&d.inverse),
        forward_dynamics: ops(&fwd),
        base_twist: d.base_twist.map(|(w, v)| ops(&[w, v].concat())),
        generalized_jacobians: (!d.leaf_jacobians.is_empty())
            .then(|| ops(&leaf_jacobian_entries(d))),
    }
}

/// Every entry of the generalized Jacobians, leaf by leaf, row-major.
pub(super) fn leaf_jacobian_entries(d: &Derivation) -> Vec<Id> {
    d.leaf_jacobians
        .iter()
        .flat_map(|(_, rows)| rows.iter().flatten().copied())
        .collect()
}

pub(super) fn upper(m: &[Vec<Id>]) -> Vec<Id> {
    let n = m.len();
    (0..n)
        .flat_map(|i| (i..n).map(move |j| (i, j)))
        .map(|(i, j)| m[i][j])
        .collect()
}
