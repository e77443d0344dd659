//! Recursions over the tree, in the base frame (no differentiation of the graph): gravity,
//! the Coriolis matrix by the body-level Christoffel factorisation of Echeandia & Wensing
//! (2021), the bias by the recursive Newton–Euler algorithm (RNEA), and, for fixed bases,
//! the full RNEA with accelerations — all projected onto the reduced coordinates.
//!
//! **Full system.** Coordinates are the base velocity basis (kept then eliminated
//! directions, as unit twists `S_b` fixed in the base) followed by the joints. With `S_j`
//! the joint twists, `v_k` the body twists (including the base motion
//! `v_0 = Σ_b S_b ν_b`), `Ṡ_j = v_j × S_j`, `Ic_j` the subtree inertias,
//! `h_j = Σ_{k ∈ sub(j)} I_k v_k` the subtree momenta and
//! `İc_j = Σ_{k ∈ sub(j)} (v_k ×* I_k − I_k v_k ×)`, the body-level factorisation of
//! Echeandia & Wensing (2021, "Numerical methods to compute the Coriolis matrix and
//! Christoffel symbols for rigid-body systems"), `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)` with
//! `B(I, v) = ½[(v ×*) I − I (v ×) + (I v) ×̄*]`, reduces for `i ⪯ j` to
//!
//! ```text
//! C_ij = S_i · P_j,   P_j = Ic_j Ṡ_j + ½ İc_j S_j + ½ S_j ×* h_j
//! C_ji = Ṡ_i · (Ic_j S_j) + S_i · Q_j,   Q_j = ½ İc_j S_j − ½ S_j ×* h_j      (i ≺ j)
//! ```
//!
//! (`B_k S = ½[İ_k S + S ×* (I_k v_k)]` summed over the subtree; `C + Cᵀ = Ḣ` follows).
//! For true coordinates this `C(ν) w` is symmetric in `(ν, w)`: it is the Christoffel
//! matrix. Base velocities in the base frame are quasi-velocities, for which the same
//! formula leaves an antisymmetric part `(Σ_k J_kᵀ I_k)(v_0(ν) × v_0(w))`; taking the base
//! twists' rates as `½ v_0 × S_b` instead of `v_0 × S_b` removes exactly that part and does
//! not change `C(ν) ν` (because `v_0 × v_0 = 0`). The result is the symmetric polarisation
//! `Γ(ν, w)` of the bias `c(ν) = Γ(ν, ν)`.
//!
//! **Reduction.** Zero momentum in the eliminated base directions gives `ν = Z q̇ᵣ`,
//! `Z = [I; −X; I]` with `X = H_ee⁻¹ H_er` (the momentum map), and the reduced bias is
//! `bᵣ = Zᵀ c(Z q̇ᵣ)` (the base equations eliminate the base accelerations). Since the
//! Christoffel matrix of `Hᵣ` is `½ ∂bᵣ/∂q̇ᵣ`, `Cᵣ = Zᵀ Γ(Z q̇ᵣ, ·) Z`. For fixed bases
//! `Z = I`. The inverse dynamics is the recursive Newton–Euler algorithm in the same
//! frame, projected the same way.

use super::sym::{
    cross_matrix, force_add, force_cross, force_scale, momentum, motion_cross, project, Composite,
    Force, Sym, Twist, M3, V3,
};
use super::tree::{Tree, TreeData};
use crate::expr::{Id, Var};
use crate::model::Base;

/// Gravity `g_i = −M_i (g · v_i) − ω_i · (h_i × g)` (fixed bases with gravity; zero
/// otherwise), with `M_i`, `h_i` the mass and first moment of the subtree moved by joint
/// `i` and `(ω_i, v_i)` its twist, from the true kinematics (root joints included).
pub(super) fn gravity(s: &mut Sym, tree: &Tree, data: &TreeData) -> Vec<Id> {
    let mut gravity = vec![s.g.zero(); tree.dof];
    if let Base::Fixed {
        gravity: Some(gvec),
    } = tree.model.base
    {
        let gv = s.vconst(&gvec);
        let kin = data.gravity_kin.as_ref().unwrap_or(&data.kin);
        for k in 1..tree.bodies() {
            let t = kin.twist[k];
            let c = kin.comp[k];
            let gdv = s.dot(&gv, &t.v);
            let a = s.g.mul(c.m, gdv);
            let hxg = s.cross(&c.h, &gv);
            let b = s.dot(&t.w, &hxg);
            let sum = s.g.add(a, b);
            gravity[tree.n_kept_base + k - 1] = s.g.neg(sum);
        }
    }
    gravity
}

/// What the recursions give, in derivation order.
pub(super) struct Recursive {
    /// `Cᵣ`.
    pub coriolis: Vec<Vec<Id>>,
    /// `τ = Hᵣ q̈ + bᵣ`, or the fixed-base RNEA when cheaper.
    pub inverse: Vec<Id>,
    /// `bᵣ = Zᵀ c(Z q̇ᵣ) + g`.
    pub bias: Vec<Id>,
    /// Body twists at the base origin, base frame (index 0: the root).
    pub velocities: Vec<Twist>,
}

/// `Cᵣ`, the bias and the inverse dynamics by the recursions of the module docs. `map` is
/// the momentum map `X`, `gravity` and `mass` the reduced `g` and `Hᵣ`.
pub(super) fn coriolis_bias_inverse(
    s: &mut Sym,
    tree: &Tree,
    data: &TreeData,
    map: &[Vec<Id>],
    gravity: &[Id],
    mass: &[Vec<Id>],
) -> Recursive {
    let motion = Motion::new(s, tree, data, map);
    let rates = SubtreeRates::new(s, tree, data, &motion.vel);
    let cfull = full_coriolis(s, tree, data, &motion, &rates);
    let coriolis = reduce_matrix(s, tree, map, &cfull);
    let bias = reduced_bias(s, tree, data, map, &motion, gravity);
    let mut inverse: Vec<Id> = (0..tree.dof)
        .map(|r| {
            let hq = s.g.dot(&mass[r], &motion.qdd);
            s.g.add(hq, bias[r])
        })
        .collect();
    if tree.n_base() == 0 {
        let rnea = fixed_base_rnea(s, tree, data, &motion, gravity);
        let g = &*s.g;
        let free = |id: Id| !g.is_stateful(id);
        if g.op_count(&rnea, free).total() < g.op_count(&inverse, free).total() {
            inverse = rnea;
        }
    }
    Recursive {
        coriolis,
        inverse,
        bias,
        velocities: motion.vel,
    }
}

/// The motion of the full system at `ν = Z q̇ᵣ`.
struct Motion {
    /// `q̇ᵣ`, `q̈ᵣ` (derivation order).
    qd: Vec<Id>,
    qdd: Vec<Id>,
    /// `ν`: rates of the full coordinates.
    nu: Vec<Id>,
    /// Body twists `v_k`.
    vel: Vec<Twist>,
    /// Rates of the coordinate twists: `½ v_0 × S_b` for base directions, `v_j × S_j` for
    /// joints.
    sdot: Vec<Twist>,
}

impl Motion {
    fn new(s: &mut Sym, tree: &Tree, data: &TreeData, map: &[Vec<Id>]) -> Self {
        let (nbase, nr, nf) = (tree.n_base(), tree.dof, tree.n_full());
        let kept = tree.kept();
        let zero3 = [s.g.zero(); 3];
        let zero = Twist { w: zero3, v: zero3 };
        let qd: Vec<Id> = (0..nr)
            .map(|i| s.g.var(Var::Qd(tree.user_index[i] as u32)))
            .collect();
        let qdd: Vec<Id> = (0..nr)
            .map(|i| s.g.var(Var::Qdd(tree.user_index[i] as u32)))
            .collect();
        // Full velocities ν = Z q̇ᵣ.
        let mut nu = vec![s.g.zero(); nf];
        for r in 0..nr {
            nu[kept[r]] = qd[r];
        }
        for (e, x_e) in map.iter().enumerate() {
            let x = s.g.dot(x_e, &qd);
            nu[tree.n_kept_base + e] = s.g.neg(x);
        }
        // Body twists.
        let mut v0 = zero;
        for (b, t) in data.base.iter().enumerate() {
            let w = s.vscale(nu[b], &t.w);
            let v = s.vscale(nu[b], &t.v);
            v0 = Twist {
                w: s.vadd(&v0.w, &w),
                v: s.vadd(&v0.v, &v),
            };
        }
        let mut vel = vec![zero; tree.bodies()];
        vel[0] = v0;
        let mut sdot = vec![zero; nf];
        for (b, t) in data.base.iter().enumerate() {
            let x = motion_cross(s, &v0, t);
            let half = s.c(0.5);
            sdot[b] = Twist {
                w: s.vscale(half, &x.w),
                v: s.vscale(half, &x.v),
            };
        }
        for k in 1..tree.bodies() {
            let p = tree.parent(k);
            let t = data.kin.twist[k];
            let qv = nu[nbase + k - 1];
            let w = s.vscale(qv, &t.w);
            let v = s.vscale(qv, &t.v);
            vel[k] = Twist {
                w: s.vadd(&vel[p].w, &w),
                v: s.vadd(&vel[p].v, &v),
            };
            sdot[nbase + k - 1] = motion_cross(s, &vel[k], &t);
        }
        Motion {
            qd,
            qdd,
            nu,
            vel,
            sdot,
        }
    }
}

/// Subtree sums at the body twists: momenta `h_j = Σ I_k v_k` and inertia rates
/// `İc_j = (ḣ_j, J̇_j)` (rate of the first moment and of the rotational inertia).
struct SubtreeRates {
    momentum: Vec<Force>,
    hdot: Vec<V3>,
    jdot: Vec<M3>,
}

impl SubtreeRates {
    fn new(s: &mut Sym, tree: &Tree, data: &TreeData, vel: &[Twist]) -> Self {
        let nb = tree.bodies();
        let mut momentum_sub: Vec<Force> = Vec::with_capacity(nb);
        let mut hdot_sub: Vec<V3> = Vec::with_capacity(nb);
        let mut jdot_sub: Vec<M3> = Vec::with_capacity(nb);
        for k in 0..nb {
            let (b, v) = (data.kin.body_world[k], vel[k]);
            let (l, kk) = momentum(s, &b, &v);
            momentum_sub.push((l, kk));
            // ḣ = m u + ω × h (= L)
            hdot_sub.push(l);
            jdot_sub.push(rotational_inertia_rate(s, &b, &v));
        }
        for k in (1..nb).rev() {
            let p = tree.parent(k);
            let (mk, mp) = (momentum_sub[k], momentum_sub[p]);
            momentum_sub[p] = force_add(s, &mp, &mk);
            hdot_sub[p] = s.vadd(&hdot_sub[p], &hdot_sub[k]);
            jdot_sub[p] = s.madd(&jdot_sub[p], &jdot_sub[k]);
        }
        if tree.n_kept_base == 0 && tree.n_base() == 6 {
            // Spatial base with every base direction eliminated: the velocities are
            // ν = Z q̇, at which the total momentum is zero by construction
            // (H_ee ν_e + H_er q̇ = 0), and so is its linear part, the rate of the first
            // moment. The expressions are zero only after cancellation; writing the exact
            // zeros drops them.
            let zero3 = [s.g.zero(); 3];
            momentum_sub[0] = (zero3, zero3);
            hdot_sub[0] = zero3;
        }
        SubtreeRates {
            momentum: momentum_sub,
            hdot: hdot_sub,
            jdot: jdot_sub,
        }
    }
}

/// `J̇ = [ω]J − J[ω] − [u][h] − [h][u]`, the rate of a body's rotational inertia `J` about
/// the base origin under its twist `(ω, u)` (`h` its first moment), using
/// `[a][b] + [b][a] = a bᵀ + b aᵀ − 2(a·b)E`.
fn rotational_inertia_rate(s: &mut Sym, b: &Composite, v: &Twist) -> M3 {
    let mut jd = [[s.g.zero(); 3]; 3];
    let wx = cross_matrix(s, &v.w);
    let wj = s.mm(&wx, &b.i);
    let uh = s.dot(&v.v, &b.h);
    for a in 0..3 {
        for c in a..3 {
            let t1 = s.g.add(wj[a][c], wj[c][a]);
            let x = s.g.mul(v.v[a], b.h[c]);
            let y = s.g.mul(b.h[a], v.v[c]);
            let xy = s.g.add(x, y);
            let mut t2 = s.g.neg(xy);
            if a == c {
                let two = s.c(2.0);
                let t = s.g.mul(two, uh);
                t2 = s.g.add(t2, t);
            }
            jd[a][c] = s.g.add(t1, t2);
            jd[c][a] = jd[a][c];
        }
    }
    jd
}

/// Full coordinate `x` precedes `y` (`x ⪯ y`): base directions form a chain above the
/// joints, joints follow the tree.
fn precedes(tree: &Tree, x: usize, y: usize) -> bool {
    let nbase = tree.n_base();
    if x < nbase {
        y >= x
    } else if y < nbase {
        false
    } else {
        tree.is_ancestor(tree.moved_body(x), tree.moved_body(y))
    }
}

/// The Christoffel matrix `Γ(ν, ·)` of the full system: `C_xy = S_x · P_y` and
/// `C_yx = Ṡ_x · (Ic_y S_y) + S_x · Q_y` for `x ⪯ y` (module docs).
fn full_coriolis(
    s: &mut Sym,
    tree: &Tree,
    data: &TreeData,
    motion: &Motion,
    rates: &SubtreeRates,
) -> Vec<Vec<Id>> {
    let nf = tree.n_full();
    let comp = &data.kin.comp;
    let mut cfull = vec![vec![s.g.zero(); nf]; nf];
    for y in 0..nf {
        let sy = data.coordinate_twist(y);
        let by = tree.moved_body(y);
        let f = momentum(s, &comp[by], &sy);
        let ic_sdot = momentum(s, &comp[by], &motion.sdot[y]);
        // G = İc S: K = J̇ a + ḣ × b, L = a × ḣ
        let ja = s.mv(&rates.jdot[by], &sy.w);
        let hb = s.cross(&rates.hdot[by], &sy.v);
        let gk = s.vadd(&ja, &hb);
        let gl = s.cross(&sy.w, &rates.hdot[by]);
        let gvec = (gl, gk);
        let w = force_cross(s, &sy, &rates.momentum[by]);
        let half_g = force_scale(s, 0.5, &gvec);
        let half_w = force_scale(s, 0.5, &w);
        let py = force_add(s, &ic_sdot, &half_g);
        let py = force_add(s, &py, &half_w);
        let neg_half_w = force_scale(s, -0.5, &w);
        let qy = force_add(s, &half_g, &neg_half_w);
        for x in 0..=y {
            if !precedes(tree, x, y) {
                continue;
            }
            let sx = data.coordinate_twist(x);
            cfull[x][y] = project(s, &sx, &py);
            if x < y {
                let a = project(s, &motion.sdot[x], &f);
                let b = project(s, &sx, &qy);
                cfull[y][x] = s.g.add(a, b);
            }
        }
    }
    cfull
}

/// `(Zᵀ v)_r = v[kept r] − Σ_e X[e][r] v[eliminated e]` for the full-coordinate vector
/// `v` given entry by entry.
fn z_transpose(s: &mut Sym, tree: &Tree, map: &[Vec<Id>], r: usize, v: &dyn Fn(usize) -> Id) -> Id {
    let kept = if r < tree.n_kept_base {
        r
    } else {
        r + tree.n_elim_base
    };
    let mut acc = v(kept);
    for (e, x_e) in map.iter().enumerate() {
        let t = s.g.mul(x_e[r], v(tree.n_kept_base + e));
        acc = s.g.sub(acc, t);
    }
    acc
}

/// `Cᵣ = Zᵀ C Z`.
fn reduce_matrix(s: &mut Sym, tree: &Tree, map: &[Vec<Id>], cfull: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let nr = tree.dof;
    // T = C Z (nf × nr)
    let mut tmat = vec![vec![s.g.zero(); nr]; cfull.len()];
    for (x, row) in cfull.iter().enumerate() {
        for c in 0..nr {
            tmat[x][c] = z_transpose(s, tree, map, c, &|y| row[y]);
        }
    }
    let mut coriolis = vec![vec![s.g.zero(); nr]; nr];
    for a in 0..nr {
        for c in 0..nr {
            coriolis[a][c] = z_transpose(s, tree, map, a, &|x| tmat[x][c]);
        }
    }
    coriolis
}

/// `bᵣ = Zᵀ c(ν) + g`, with the full bias `c(ν)` by the recursive Newton–Euler algorithm
/// at zero (quasi-)accelerations (`a_0 = Σ_b (v_0 × S_b) ν_b = v_0 × v_0 = 0` for the
/// base).
fn reduced_bias(
    s: &mut Sym,
    tree: &Tree,
    data: &TreeData,
    map: &[Vec<Id>],
    motion: &Motion,
    gravity: &[Id],
) -> Vec<Id> {
    let (nb, nbase) = (tree.bodies(), tree.n_base());
    let body = &data.kin.body_world;
    let zero3 = [s.g.zero(); 3];
    let zero = Twist { w: zero3, v: zero3 };
    let mut acc = vec![zero; nb];
    let mut force: Vec<Force> = vec![(zero3, zero3); nb];
    for k in 0..nb {
        if k > 0 {
            let p = tree.parent(k);
            let qv = motion.nu[nbase + k - 1];
            let sd = motion.sdot[nbase + k - 1];
            let w = s.vscale(qv, &sd.w);
            let v = s.vscale(qv, &sd.v);
            acc[k] = Twist {
                w: s.vadd(&acc[p].w, &w),
                v: s.vadd(&acc[p].v, &v),
            };
        }
        let ia = momentum(s, &body[k], &acc[k]);
        let own = momentum(s, &body[k], &motion.vel[k]);
        let vf = force_cross(s, &motion.vel[k], &own);
        force[k] = force_add(s, &ia, &vf);
    }
    for k in (1..nb).rev() {
        let p = tree.parent(k);
        let (fk, fp) = (force[k], force[p]);
        force[p] = force_add(s, &fp, &fk);
    }
    let cfull_bias: Vec<Id> = (0..tree.n_full())
        .map(|x| {
            let t = data.coordinate_twist(x);
            project(s, &t, &force[tree.moved_body(x)])
        })
        .collect();
    (0..tree.dof)
        .map(|r| {
            let b = z_transpose(s, tree, map, r, &|x| cfull_bias[x]);
            s.g.add(b, gravity[r])
        })
        .collect()
}

/// The full recursive Newton–Euler algorithm of a fixed base, with accelerations:
/// `a_k = a_λ + Ṡ_k q̇_k + S_k q̈_k`, `f_k = I_k a_k + v_k ×* I_k v_k`, `τ_k = S_k · Σ f`.
fn fixed_base_rnea(
    s: &mut Sym,
    tree: &Tree,
    data: &TreeData,
    motion: &Motion,
    gravity: &[Id],
) -> Vec<Id> {
    let nb = tree.bodies();
    let (twist, body) = (&data.kin.twist, &data.kin.body_world);
    let (qd, qdd) = (&motion.qd, &motion.qdd);
    let zero3 = [s.g.zero(); 3];
    let zero = Twist { w: zero3, v: zero3 };
    let mut acc = vec![zero; nb];
    let mut force: Vec<Force> = vec![(zero3, zero3); nb];
    for k in 1..nb {
        let p = tree.parent(k);
        let (sd, t) = (motion.sdot[k - 1], twist[k]);
        let w1 = s.vscale(qd[k - 1], &sd.w);
        let v1 = s.vscale(qd[k - 1], &sd.v);
        let w2 = s.vscale(qdd[k - 1], &t.w);
        let v2 = s.vscale(qdd[k - 1], &t.v);
        let w = s.vadd(&w1, &w2);
        let v = s.vadd(&v1, &v2);
        acc[k] = Twist {
            w: s.vadd(&acc[p].w, &w),
            v: s.vadd(&acc[p].v, &v),
        };
        let ia = momentum(s, &body[k], &acc[k]);
        let own = momentum(s, &body[k], &motion.vel[k]);
        let vf = force_cross(s, &motion.vel[k], &own);
        force[k] = force_add(s, &ia, &vf);
    }
    for k in (2..nb).rev() {
        let p = tree.parent(k);
        if p > 0 {
            let (fk, fp) = (force[k], force[p]);
            force[p] = force_add(s, &fp, &fk);
        }
    }
    (1..nb)
        .map(|k| {
            let t = project(s, &twist[k], &force[k]);
            s.g.add(t, gravity[k - 1])
        })
        .collect()
}
