//! The last pass: the outputs of the derivation from the forms computed before — the
//! bias and the fused inverse dynamics (the cheapest candidates), the forward dynamics by
//! an unrolled LDLᵀ of `H`, and for free-floating bases the base twist and the generalized
//! Jacobians.

use super::derivation::{BiasForm, Derivation};
use super::differentiate::{lagrange_bias, lagrange_inverse};
use super::ldl::Ldl;
use super::reroot::Rerooted;
use super::sym::{Sym, Twist, M3, V3};
use super::tree::{Tree, TreeData};
use crate::expr::{Graph, Id, Var};
use crate::model::Base;
use std::collections::HashMap;

/// The bias, the fused inverse dynamics and the LDLᵀ forward dynamics. `recursive` is
/// `(inverse, bias)` from the tree recursion; with `lagrange`, the inverse dynamics and
/// the bias by Lagrange's equation are candidates too; and the bias from the entries of
/// `C` always is (it shares them with `coriolis_matrix`). The cheapest candidate of each
/// is kept: for `bias` by itself, for `mass_bias` together with `H` (what the fused
/// `mass_and_bias` evaluates).
pub(super) fn finish(d: &mut Derivation, recursive: (Vec<Id>, Vec<Id>), lagrange: bool) {
    let n = d.dof;
    let (rec_inverse, rec_bias) = recursive;
    let mut inverse = vec![rec_inverse];
    let mut biases = vec![(BiasForm::Rnea, rec_bias)];
    let g = &mut d.graph;
    if lagrange {
        inverse.push(lagrange_inverse(g, &d.mass, &d.gravity));
        biases.push((BiasForm::Lagrange, lagrange_bias(g, &d.mass, &d.gravity)));
    }
    biases.push((
        BiasForm::CoriolisRows,
        bias_from_coriolis(g, &d.coriolis, &d.gravity),
    ));
    let inverse = cheapest(g, inverse, |c| c.clone());
    let bias = cheapest(g, biases.clone(), |(_, c)| c.clone()).1;
    let h: Vec<Id> = d.mass.iter().flatten().copied().collect();
    let (form, mass_bias) = cheapest(g, biases, |(_, c)| [h.as_slice(), c].concat());
    // Forward dynamics: H = L D Lᵀ, then q̈ = H⁻¹ (τ − b).
    let ldl = Ldl::factor(g, &d.mass);
    let rhs: Vec<Id> = (0..n)
        .map(|i| {
            let tau = g.var(Var::Tau(i as u32));
            g.sub(tau, bias[i])
        })
        .collect();
    d.forward = ldl.solve(g, &rhs);
    d.pivots = ldl.pivots;
    d.inverse = inverse;
    d.bias = bias;
    d.mass_bias = mass_bias;
    d.mass_bias_form = form;
}

/// The candidate whose `roots` need the fewest operations (the first of equals).
fn cheapest<T>(g: &Graph, candidates: Vec<T>, roots: impl Fn(&T) -> Vec<Id>) -> T {
    let ops = |c: &T| g.op_count(&roots(c), |id: Id| !g.is_stateful(id)).total();
    let mut best: Option<(usize, T)> = None;
    for c in candidates {
        let k = ops(&c);
        if best.as_ref().is_none_or(|(b, _)| k < *b) {
            best = Some((k, c));
        }
    }
    best.expect("at least one candidate").1
}

/// The bias `C q̇ + g` from the rows of `C`.
fn bias_from_coriolis(g: &mut Graph, c: &[Vec<Id>], gravity: &[Id]) -> Vec<Id> {
    let qd: Vec<Id> = (0..c.len()).map(|i| g.var(Var::Qd(i as u32))).collect();
    c.iter()
        .zip(gravity)
        .map(|(row, &gi)| {
            let cq = g.dot(row, &qd);
            g.add(cq, gi)
        })
        .collect()
}

/// Free-floating bases: the base twist `(ω₀, v₀)` implied by the joint rates (the
/// momentum map), and for spatial models the generalized Jacobians
/// `J* = ∂(ω_k, v_k + ω_k × p_k)/∂q̇` of the leaf bodies; both in base-frame components of
/// the original base, also when the derivation was rooted elsewhere. `velocities` are the
/// body twists of the recursion, at zero momentum.
pub(super) fn base_motion(
    d: &mut Derivation,
    tree: &Tree,
    data: &TreeData,
    rerooted: Option<&Rerooted>,
    velocities: &[Twist],
) {
    let model = tree.model;
    if !matches!(model.base, Base::FreeFloating { .. }) {
        return;
    }
    let (rot, pos) = (&data.kin.rot, &data.kin.pos);
    // The original base frame in the derivation's root frame (the root itself unless
    // re-rooted).
    let (base_rot, base_pos): (M3, V3) = match rerooted {
        Some(r) => {
            let mut sym = Sym { g: &mut d.graph };
            let b = r.base_body;
            let e = sym.mconst(&r.base_frame.rotation);
            let t = sym.offsets(&r.base_frame.translation, &data.par);
            let rt = sym.mv(&rot[b], &t);
            (sym.mm(&rot[b], &e), sym.vadd(&pos[b], &rt))
        }
        None => (rot[0], pos[0]),
    };
    // `(ω, velocity of the point p)` of a body twist, in base-frame components.
    let point_twist = |g: &mut Graph, t: &Twist, p: &V3| -> (V3, V3) {
        let mut sym = Sym { g };
        let wp = sym.cross(&t.w, p);
        let lin = sym.vadd(&t.v, &wp);
        (sym.mtv(&base_rot, &t.w), sym.mtv(&base_rot, &lin))
    };
    let base_body = rerooted.map_or(0, |r| r.base_body);
    d.base_twist = Some(point_twist(&mut d.graph, &velocities[base_body], &base_pos));
    if model.planar.is_some() {
        return;
    }
    let leaves = match rerooted {
        Some(r) => r.leaves.clone(),
        None => super::reroot::leaves(model),
    };
    for k in leaves {
        let g = &mut d.graph;
        let (w, lin) = point_twist(g, &velocities[k], &pos[k]);
        let rows: Vec<Id> = w.iter().chain(lin.iter()).copied().collect();
        let jac: Vec<Vec<Id>> = rows
            .iter()
            .map(|&r| {
                (0..d.dof)
                    .map(|c| {
                        let mut memo = HashMap::new();
                        g.diff(r, Var::Qd(c as u32), &mut memo)
                    })
                    .collect()
            })
            .collect();
        d.leaf_jacobians.push((model.bodies[k].name.clone(), jac));
    }
}
