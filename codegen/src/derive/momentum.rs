//! Momentum reduction (steps 3–4 of the method, see [`super`]): the full inertia over the
//! base velocity basis and the joint rates, and, for free-floating bases, the elimination
//! of the base directions by zero momentum — the Schur complement `H_red` and the momentum
//! map `X = H_ee⁻¹ H_er` (eliminated base velocities `= −X q̇`).

use super::ldl::Ldl;
use super::sym::{momentum, project, Sym};
use super::tree::{Tree, TreeData};
use crate::error::{Error, Result};
use crate::expr::{Graph, Id};

/// The full inertia over *(base velocity basis, joint rates)*: entry `(i, j)` is the unit
/// twist of coordinate `i` dotted with the momentum of the subtree moved by coordinate `j`
/// under its unit twist (zero unless the two lie on one branch). The base velocity basis
/// is the base twist in the base frame, so the base columns move the whole tree.
pub(super) fn full_inertia(s: &mut Sym, tree: &Tree, data: &TreeData) -> Vec<Vec<Id>> {
    let comp = &data.kin.comp;
    let nf = tree.n_full();
    let mut full = vec![vec![s.g.zero(); nf]; nf];
    for jcol in 0..nf {
        let (tj, bj) = (data.coordinate_twist(jcol), tree.moved_body(jcol));
        let f = momentum(s, &comp[bj], &tj);
        for icol in 0..=jcol {
            let (ti, bi) = (data.coordinate_twist(icol), tree.moved_body(icol));
            if !tree.on_one_branch(bi, bj) {
                continue;
            }
            // Use the momentum of the deeper subtree projected on the other twist.
            let v = if tree.is_ancestor(bi, bj) {
                project(s, &ti, &f)
            } else {
                let fi = momentum(s, &comp[bi], &ti);
                project(s, &tj, &fi)
            };
            full[icol][jcol] = v;
            full[jcol][icol] = v;
        }
    }
    full
}

/// The eliminated base block `H0` must be positive definite for the momentum reduction:
/// check it numerically with the URDF's parameters at q = 0 (the translational block is
/// the total mass; the rotational block is the locked inertia about the system's centre
/// of mass, which a massless, inertia-free base with a collinear arm makes singular).
pub(super) fn check_base_block(g: &Graph, full: &[Vec<Id>], tree: &Tree) -> Result<()> {
    let (model, dof) = (tree.model, tree.dof);
    let elim = tree.eliminated();
    if elim.is_empty() {
        return Ok(());
    }
    let params = model.default_values();
    let zeros = vec![0.0; dof.max(1)];
    let env = crate::expr::Env {
        params: &params,
        q: &zeros,
        qd: &zeros,
        qdd: &zeros,
        tau: &zeros,
    };
    let ids: Vec<Id> = elim
        .iter()
        .flat_map(|&i| elim.iter().map(move |&j| full[i][j]))
        .collect();
    let v = g.evaluate(&ids, &env);
    let ne = elim.len();
    let mut a: Vec<Vec<f64>> = v.chunks(ne).map(|r| r.to_vec()).collect();
    let scale = (0..ne).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    let names = ["v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"];
    for p in 0..ne {
        let piv = a[p][p];
        if piv.is_nan() || piv <= 1e-12 * scale {
            let what = if model.planar.is_some() {
                [
                    "translation u",
                    "translation w",
                    "rotation about the plane normal",
                ][p.min(2)]
            } else {
                names[p.min(5)]
            };
            return Err(Error::Derivation {
                path: model.urdf_path.clone(),
                message: format!(
                    "base link \"{}\": the base inertia block H0 is singular at q = 0 (LDLᵀ pivot {p}, {what}, is {piv:e}); the momentum reduction needs H0⁻¹ — give the base a positive mass and inertia",
                    model.bodies[0].name
                ),
            });
        }
        for i in (p + 1)..ne {
            let l = a[i][p] / piv;
            for j in (p + 1)..ne {
                a[i][j] -= l * a[p][j];
            }
        }
    }
    Ok(())
}

/// The reduced inertia `H_red = A − B D⁻¹ Bᵀ` (`H_rr − H_re H_ee⁻¹ H_er`) over the kept
/// coordinates (A) and the eliminated base directions (D), by an LDLᵀ of `D` in their
/// order (translations first: their pivots are the constant total mass). Pivots that are
/// constant and ≤ 0 are reported as a singular base.
pub(super) fn schur_complement(
    g: &mut Graph,
    full: &[Vec<Id>],
    tree: &Tree,
) -> Result<Vec<Vec<Id>>> {
    let model = tree.model;
    let (keep, elim) = (tree.kept(), tree.eliminated());
    // Work on the matrix ordered [elim, keep]; Gaussian elimination of the first block.
    let order: Vec<usize> = elim.iter().chain(keep.iter()).copied().collect();
    let n = order.len();
    let mut m: Vec<Vec<Id>> = order
        .iter()
        .map(|&i| order.iter().map(|&j| full[i][j]).collect())
        .collect();
    for p in 0..elim.len() {
        let piv = m[p][p];
        if let Some(v) = g.as_const(piv) {
            if v <= 0.0 || !v.is_finite() {
                return Err(Error::Derivation {
                    path: model.manifest_path.clone(),
                    message: format!(
                        "base link \"{}\": its inertia block is singular (pivot {} of the momentum elimination is {v}); the base needs a positive mass and inertia",
                        model.bodies[0].name, p
                    ),
                });
            }
        }
        let inv = {
            let one = g.one();
            g.div(one, piv)
        };
        for i in (p + 1)..n {
            if g.is_zero(m[i][p]) {
                continue;
            }
            let l = g.mul(m[i][p], inv);
            for j in i..n {
                if g.is_zero(m[p][j]) {
                    continue;
                }
                let t = g.mul(l, m[p][j]);
                m[i][j] = g.sub(m[i][j], t);
                m[j][i] = m[i][j];
            }
        }
    }
    let e = elim.len();
    Ok((0..keep.len())
        .map(|i| (0..keep.len()).map(|j| m[e + i][e + j]).collect())
        .collect())
}

/// The momentum map `X = D⁻¹ B` with `D = H_ee`, `B = H_er` (eliminated base velocities
/// are `−X q̇ᵣ`), by an LDLᵀ of `D`; rows are the eliminated directions, columns the kept
/// coordinates.
pub(super) fn momentum_map(g: &mut Graph, full: &[Vec<Id>], tree: &Tree) -> Vec<Vec<Id>> {
    let (keep, elim) = (tree.kept(), tree.eliminated());
    let d: Vec<Vec<Id>> = elim
        .iter()
        .map(|&i| elim.iter().map(|&j| full[i][j]).collect())
        .collect();
    let ldl = Ldl::factor(g, &d);
    let mut out = vec![vec![g.zero(); keep.len()]; elim.len()];
    for (c, &kc) in keep.iter().enumerate() {
        let b: Vec<Id> = elim.iter().map(|&e| full[e][kc]).collect();
        for (i, x) in ldl.solve(g, &b).into_iter().enumerate() {
            out[i][c] = x;
        }
    }
    out
}
