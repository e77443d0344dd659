#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas
//! Symbolic derivation of the reduced dynamics of a [`Robot`] on an expression [`Graph`].
//!
//! The passes share one `tree::Tree` (the structure, computed once from the model) and
//! one `tree::TreeData` (the symbolic kinematics, computed once on the graph), in the
//! manner of Pinocchio's model/data split. In order:
//!
//! 1. **Kinematics** (`kinematics`), in the base frame: body orientations `R_k(q)` and
//!    origins `p_k(q)`, composed from the joint origins (constant rotations, parametric
//!    offsets) and the joint motions (Rodrigues rotation about a constant unit axis, or a
//!    translation along it); joint twists `S_k`; each body's inertia about the base
//!    origin and the subtree composites (the backward pass of the composite-rigid-body
//!    algorithm). With a fixed base the root joints are held at zero for everything but
//!    gravity: `H`, `C` and the velocity terms do not depend on their positions, and this
//!    drops one rotation from every chain (iiwa: H+C 3 138 → 2 633 operations, one
//!    `sin_cos` fewer). With a spatial free-floating base and a free attitude, [`derive()`]
//!    also derives the model rooted at the tree's centre (`reroot`) and keeps the
//!    form with fewer H+C operations.
//! 2. **Full inertia** (`momentum::full_inertia`) over *(base velocity basis, joint
//!    rates)*: entry `(i, j)` is the unit twist of coordinate `i` dotted with the momentum
//!    of the subtree moved by coordinate `j` under its unit twist. The base velocity basis
//!    is the base twist in the base frame: `(ω, v)` for a spatial base, `(ω·n̂, v·u, v·w)`
//!    for a planar one.
//! 3. **Momentum reduction** (`momentum`, free-floating bases): zero momentum in the
//!    eliminated base directions gives the Schur complement `H_red = H_rr − H_re H_ee⁻¹
//!    H_er`, by a symbolic LDLᵀ of `H_ee` (translations first: their pivots are the
//!    constant total mass), and the momentum map `X = H_ee⁻¹ H_er` (eliminated base
//!    velocities `= −X q̇`). The Schur complement does not depend on which basis spans the
//!    eliminated velocities, so base-frame velocities are exact, and `H_red` depends on the
//!    joint coordinates only. Zero-momentum (Routh) reduction makes
//!    `H_red q̈ + C_red q̇ = τ` the exact equations of the remaining coordinates.
//! 4. **Recursions** (`recursion`): gravity `g_i = −M_i (g · v_i) − ω_i · (h_i × g)`;
//!    the Coriolis matrix by the body-level Christoffel factorisation of Echeandia &
//!    Wensing (2021), `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)`, applied to the full system and
//!    projected, `C_red = Zᵀ Γ(Z q̇, ·) Z` with `Z = [I; −X]`; the bias by the recursive
//!    Newton–Euler algorithm, projected the same way; for fixed bases also the full RNEA
//!    with accelerations as the inverse dynamics.
//! 5. **Representation of `H`** ([`fourier`]): the recursive form, or each entry's
//!    exact Fourier form when that needs fewer operations (manifest key `strategy`).
//! 6. **The differentiated fallback** (`differentiate`), for the expanded form: `C` from
//!    the Christoffel symbols of `H`, `C = ½ (Ḣ + A − Aᵀ)` with `A_ij = ∂(H q̇)_i / ∂q_j`,
//!    and the inverse dynamics from Lagrange's equation; each kept only when cheaper than
//!    the recursion's.
//! 7. **Outputs** (`finish`): the bias `C q̇ + g` and the fused inverse dynamics
//!    (whichever candidate is cheapest), the bias of the fused `mass_and_bias` (the
//!    candidate — Newton–Euler, rows of `C`, or Lagrange's equation, then its Fourier form
//!    for the expanded strategy — with the fewest operations together with `H`: the
//!    Newton–Euler recursion for recursive models), the forward dynamics by an unrolled LDLᵀ of `H`,
//!    and for free-floating bases the base twist (momentum map) and the generalized
//!    Jacobians `J*` of the leaf links, in the original base frame.
//!
//! The passes run in this order on one graph. Node ids follow creation order and order the
//! operands of commutative nodes, so the order of graph operations is part of the emitted
//! code (the golden files in `codegen/tests/golden/` pin it).

mod derivation;
mod differentiate;
mod finish;
pub mod fourier;
mod kinematics;
mod ldl;
mod momentum;
mod recursion;
mod reroot;
mod sym;
mod tree;

use crate::error::{Error, Result};
use crate::expr::{Graph, Id};
use crate::model::{Attitude, Base, Robot, StrategyChoice};
pub use derivation::{BiasForm, Derivation, Mode, Strategy};
use reroot::Rerooted;
use sym::Sym;
use tree::{Tree, TreeData};

/// Everything derived for one model: both variants, which the emitted module holds as
/// `Model` (parametric) and `Specialized`.
pub struct Derived {
    pub parametric: Derivation,
    pub specialized: Derivation,
}

/// Derive both variants of a model.
pub fn derive_all(model: &Robot) -> Result<Derived> {
    Ok(Derived {
        parametric: derive(model, Mode::Parametric)?,
        specialized: derive(model, Mode::Specialized)?,
    })
}

/// Derive the dynamics of `model` in the given mode.
pub fn derive(model: &Robot, mode: Mode) -> Result<Derivation> {
    let original = derive_rooted(model, mode, None)?;
    // A spatial base with a free attitude: the reduced model does not depend on which
    // body is the root, and rooting at the tree's centre shortens every chain. Both
    // forms are derived and the one with fewer H+C operations is kept.
    let spatial_free = matches!(
        model.base,
        Base::FreeFloating {
            attitude: Attitude::Free
        }
    ) && model.planar.is_none();
    if !spatial_free {
        return Ok(original);
    }
    let root = reroot::centre(model);
    if root == 0 {
        return Ok(original);
    }
    let rerooted = reroot::reroot(model, root);
    let alt = derive_rooted(&rerooted.model, mode, Some(&rerooted))?;
    Ok(
        if alt.mass_and_coriolis_ops() < original.mass_and_coriolis_ops() {
            alt
        } else {
            original
        },
    )
}

/// The derivation, from `model.bodies[0]`. With `rerooted`, `model` is a re-rooted copy
/// (see `reroot`): joint coordinates are mapped back to the original indices,
/// and the base twist and the generalized Jacobians are expressed in the original base
/// frame.
pub(crate) fn derive_rooted(
    model: &Robot,
    mode: Mode,
    rerooted: Option<&Rerooted>,
) -> Result<Derivation> {
    let tree = Tree::new(model, rerooted)?;
    let mut graph = Graph::new();
    let data = TreeData::new(&mut graph, &tree, mode);
    let mut s = Sym { g: &mut graph };
    let full = momentum::full_inertia(&mut s, &tree, &data);
    momentum::check_base_block(s.g, &full, &tree)?;
    let mass = momentum::schur_complement(s.g, &full, &tree)?;
    let gravity = recursion::gravity(&mut s, &tree, &data);
    let map = momentum::momentum_map(s.g, &full, &tree);
    let rec = recursion::coriolis_bias_inverse(&mut s, &tree, &data, &map, &gravity, &mass);

    // Results in the user's coordinate order (a permutation only when re-rooted).
    let user = |v: &[Id]| to_user_order(&tree.user_index, v);
    let user_matrix = |m: &[Vec<Id>]| {
        to_user_order(
            &tree.user_index,
            &m.iter().map(|row| user(row)).collect::<Vec<_>>(),
        )
    };
    let rec = recursion::Recursive {
        coriolis: user_matrix(&rec.coriolis),
        inverse: user(&rec.inverse),
        bias: user(&rec.bias),
        velocities: rec.velocities,
    };
    let mut dynamics = Derivation {
        graph,
        dof: tree.dof,
        mass: user_matrix(&mass),
        coriolis: vec![],
        gravity: user(&gravity),
        inverse: vec![],
        bias: vec![],
        mass_bias: vec![],
        mass_bias_form: BiasForm::Rnea,
        mass_bias_expanded: false,
        forward: vec![],
        pivots: vec![],
        base_twist: None,
        leaf_jacobians: vec![],
        strategy: Strategy::Recursive,
        root: rerooted.map(|_| model.bodies[0].name.clone()),
    };
    choose_mass_form(&mut dynamics, model, mode)?;
    let differentiated = dynamics.strategy == Strategy::Expanded;
    if differentiated {
        differentiate::christoffel_coriolis(&mut dynamics);
        fourier::expand_coriolis(&mut dynamics, mode);
    }
    finish::base_motion(&mut dynamics, &tree, &data, rerooted, &rec.velocities);
    choose_coriolis(&mut dynamics, rec.coriolis);
    finish::finish(&mut dynamics, (rec.inverse, rec.bias), differentiated);
    if dynamics.strategy == Strategy::Expanded {
        let inv = dynamics.inverse.clone();
        if let Some(better) = fourier::expand_if_cheaper(&mut dynamics, &inv, mode) {
            dynamics.inverse = better;
        }
        // The fused mass_and_bias: the bias's expanded form may share H's harmonics.
        let (bias, h) = (dynamics.mass_bias.clone(), dynamics.mass.concat());
        if let Some(better) = fourier::expand_if_cheaper_with(&mut dynamics, &bias, &h, mode) {
            dynamics.mass_bias = better;
            dynamics.mass_bias_expanded = true;
        }
    }
    Ok(dynamics)
}

/// Keep the recursion's `C` (`recursive`) unless the differentiated one already in
/// `dynamics` (expanded strategy) needs fewer operations.
fn choose_coriolis(dynamics: &mut Derivation, recursive: Vec<Vec<Id>>) {
    let g = &dynamics.graph;
    let ops = |m: &[Vec<Id>]| {
        let flat: Vec<Id> = m.iter().flatten().copied().collect();
        g.op_count(&flat, |id| !g.is_stateful(id)).total()
    };
    if dynamics.coriolis.is_empty() || ops(&recursive) <= ops(&dynamics.coriolis) {
        dynamics.coriolis = recursive;
    }
}

/// `v` (in derivation order) in the user's coordinate order: entry `r` goes to
/// `user_index[r]`.
fn to_user_order<T: Clone>(user_index: &[usize], v: &[T]) -> Vec<T> {
    let mut out = v.to_vec();
    for (r, x) in v.iter().enumerate() {
        out[user_index[r]] = x.clone();
    }
    out
}

/// Keep the expanded (Fourier) form of `H` when it evaluates in fewer operations, or when
/// the manifest asks for it (an error if it cannot be formed).
fn choose_mass_form(dynamics: &mut Derivation, model: &Robot, mode: Mode) -> Result<()> {
    let choice = model.strategy;
    if choice == StrategyChoice::Recursive {
        return Ok(());
    }
    let Some(expanded) = fourier::expand_mass_matrix(dynamics, mode) else {
        if choice == StrategyChoice::Expanded {
            return Err(Error::Derivation {
                path: model.manifest_path.clone(),
                message: format!(
                    "manifest key `strategy` = \"expanded\": model \"{}\" is too large for the expanded form (an entry of H exceeds {} trigonometric terms, or is not polynomial in sin/cos, as with a free attitude); use strategy = \"recursive\" or \"auto\"",
                    model.name,
                    fourier::MAX_TERMS
                ),
            });
        }
        return Ok(());
    };
    let dof = dynamics.dof;
    let g = &dynamics.graph;
    let upper = |m: &Vec<Vec<Id>>| -> Vec<Id> {
        (0..dof)
            .flat_map(|i| (i..dof).map(move |j| (i, j)))
            .map(|(i, j)| m[i][j])
            .collect()
    };
    let free = |id: Id| !g.is_stateful(id);
    let ops_rec = g.op_count(&upper(&dynamics.mass), free).total();
    let ops_exp = g.op_count(&upper(&expanded), free).total();
    if choice == StrategyChoice::Expanded || ops_exp <= ops_rec {
        dynamics.mass = expanded;
        dynamics.strategy = Strategy::Expanded;
    }
    Ok(())
}
