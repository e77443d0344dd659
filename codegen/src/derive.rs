#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas
//! Symbolic derivation of the reduced dynamics of a [`Model`] on an expression [`Graph`].
//!
//! ## Method
//! 1. **Kinematics** (in the base frame): body orientations `R_k(q)` and origins
//!    `p_k(q)`, composed from the joint origins (constant rotations, parametric offsets)
//!    and the joint motions (Rodrigues rotation about a constant unit axis, or a
//!    translation along it).
//!    With a fixed base the root joints (those attached to the base) are held at zero
//!    for everything but gravity: `H`, `C` and the velocity terms do not depend on their
//!    positions, and this drops one rotation from every chain (iiwa: H+C 3138 → 2633
//!    operations, one `sin_cos` fewer).
//!    With a spatial free-floating base and a free attitude, [`derive`] also derives the
//!    model rooted at the tree's centre ([`crate::reroot`]): the zero-momentum reduced
//!    model does not depend on which body is the root, and a chain rooted at its middle is
//!    half as deep (floating_7dof: H+C 7 326 → 6 359 operations). The form with fewer
//!    H+C operations is kept; coordinates keep the user's order, and the momentum map and
//!    the generalized Jacobians are expressed in the original base frame.
//! 2. **Composite inertias** (the backward pass of the composite-rigid-body algorithm):
//!    for every subtree, its mass, first moment and rotational inertia about the base
//!    origin, in the base frame.
//! 3. **Full inertia** over *(base velocity basis, joint rates)*: entry `(i, j)` is the
//!    unit twist of coordinate `i` dotted with the momentum of the subtree moved by
//!    coordinate `j` under its unit twist. The base velocity basis is the base twist in
//!    the base frame: `(ω, v)` for a spatial base, `(ω·n̂, v·u, v·w)` for a planar one.
//! 4. **Momentum reduction** (free-floating): zero momentum in the eliminated base
//!    directions gives the Schur complement `H_red = H_rr − H_re H_ee⁻¹ H_er`, evaluated
//!    by a symbolic LDLᵀ of `H_ee` (translations first: their pivots are the constant
//!    total mass). The Schur complement does not depend on which basis spans the
//!    eliminated velocities, so using base-frame velocities is exact, and `H_red` depends
//!    on the joint coordinates only.
//! 5. **Coriolis matrix** from the Christoffel symbols of `H_red`:
//!    `C = ½ (Ḣ + A − Aᵀ)`, `A_ij = ∂(H q̇)_i / ∂q_j`, which is
//!    `C_ij = Σ_k ½ (∂_k H_ij + ∂_j H_ik − ∂_i H_jk) q̇_k` term by term. Hence `Ḣ − 2C =
//!    Aᵀ − A` is skew-symmetric by construction. Zero-momentum (Routh) reduction makes
//!    `H_red q̈ + C_red q̇ = τ` the exact equations of the remaining coordinates.
//! 6. **Inverse dynamics**, fused: Lagrange's equation `τ = d/dt (H q̇) − ∂T/∂q + g` with
//!    `T = ½ q̇ᵀ H q̇`, so neither `H` nor `C` is formed as a matrix.
//! 7. **Gravity** (fixed bases): `g_i = −M_i (g · v_i) − ω_i · (h_i × g)` with `M_i`, `h_i`
//!    the mass and first moment of the subtree moved by joint `i`.

use crate::error::{Error, Result};
use crate::expr::{Graph, Id, Var};
use crate::linalg::{Mat3, Vec3};
use crate::model::{Attitude, Base, JointKind, Model, Offset, StrategyChoice};
use std::collections::HashMap;

/// How parameters enter the expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Parameters are leaves `Param(i)`, read from a `Params` value at run time.
    Parametric,
    /// Parameters are the URDF's numbers, folded into constants.
    Specialized,
}

/// The derived dynamics of one model.
pub struct Dynamics {
    pub graph: Graph,
    pub dof: usize,
    /// `H` row-major, `n × n` (symmetric: `h[i][j] == h[j][i]` as node ids).
    pub mass: Vec<Vec<Id>>,
    /// `C` row-major.
    pub coriolis: Vec<Vec<Id>>,
    /// `g(q)`.
    pub gravity: Vec<Id>,
    /// `H q̈ + C q̇ + g` (uses `Qdd` leaves).
    pub inverse: Vec<Id>,
    /// `C q̇ + g`.
    pub bias: Vec<Id>,
    /// Forward dynamics `q̈ = H⁻¹ (τ − C q̇ − g)` by LDLᵀ (uses `Tau` leaves).
    pub forward: Vec<Id>,
    /// The LDLᵀ pivots `D_jj` of `H`, in order; all must be > 0.
    pub pivots: Vec<Id>,
    /// Free-floating bases: the base twist implied by the joint rates (momentum map),
    /// `(ω₀, v₀)` of the base frame origin, in base-frame components.
    pub base_twist: Option<([Id; 3], [Id; 3])>,
    /// Free-floating spatial bases: the generalized Jacobian `J*` of each leaf link,
    /// rows `(ω; v)` of the link frame origin in base-frame components, columns the
    /// reduced coordinates.
    pub leaf_jacobians: Vec<(String, Vec<Vec<Id>>)>,
    /// Which representation of `H` was kept (see [`crate::trig`]).
    pub strategy: Strategy,
    /// The body the derivation was rooted at, when it is not the base (spatial
    /// free-floating models, see [`crate::reroot`]).
    pub root: Option<String>,
}

impl Dynamics {
    /// Operations of `H` and `C` evaluated together (shared subexpressions once,
    /// parameter-only work free).
    pub fn mass_and_coriolis_ops(&self) -> usize {
        let g = &self.graph;
        let mut roots: Vec<Id> = self.mass.iter().flatten().copied().collect();
        roots.extend(self.coriolis.iter().flatten());
        g.op_count(&roots, |id| !g.is_stateful(id)).total()
    }
}

/// Derivation strategy for `H` (chosen per model by operation count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Unrolled composite-rigid-body recursion with constants folded and zeros dropped.
    Recursive,
    /// Fully expanded trigonometric polynomial (exact Fourier form, see [`crate::trig`]).
    Expanded,
}

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

struct Sym<'a> {
    g: &'a mut Graph,
}

impl Sym<'_> {
    fn c(&mut self, x: f64) -> Id {
        self.g.constant(x)
    }
    fn vconst(&mut self, v: &Vec3) -> V3 {
        [self.c(v[0]), self.c(v[1]), self.c(v[2])]
    }
    fn mconst(&mut self, m: &Mat3) -> M3 {
        let mut r = [[self.g.zero(); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = self.c(m[i][j]);
            }
        }
        r
    }
    fn vadd(&mut self, a: &V3, b: &V3) -> V3 {
        [0, 1, 2].map(|k| self.g.add(a[k], b[k]))
    }
    fn vscale(&mut self, s: Id, a: &V3) -> V3 {
        [0, 1, 2].map(|k| self.g.mul(s, a[k]))
    }
    fn dot(&mut self, a: &V3, b: &V3) -> Id {
        self.g.dot(a, b)
    }
    fn cross(&mut self, a: &V3, b: &V3) -> V3 {
        let g = &mut *self.g;
        let x1 = g.mul(a[1], b[2]);
        let x2 = g.mul(a[2], b[1]);
        let y1 = g.mul(a[2], b[0]);
        let y2 = g.mul(a[0], b[2]);
        let z1 = g.mul(a[0], b[1]);
        let z2 = g.mul(a[1], b[0]);
        [g.sub(x1, x2), g.sub(y1, y2), g.sub(z1, z2)]
    }
    fn mv(&mut self, m: &M3, v: &V3) -> V3 {
        [0, 1, 2].map(|i| self.g.dot(&m[i], v))
    }
    /// `Mᵀ v`.
    fn mtv(&mut self, m: &M3, v: &V3) -> V3 {
        [0, 1, 2].map(|j| self.g.dot(&[m[0][j], m[1][j], m[2][j]], v))
    }
    fn mm(&mut self, a: &M3, b: &M3) -> M3 {
        let mut r = [[self.g.zero(); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let col = [b[0][j], b[1][j], b[2][j]];
                r[i][j] = self.g.dot(&a[i], &col);
            }
        }
        r
    }
    fn madd(&mut self, a: &M3, b: &M3) -> M3 {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.g.add(a[i][j], b[i][j])))
    }
    /// Symmetric `R I Rᵀ`, computing the upper triangle only.
    fn congruence(&mut self, r: &M3, i: &M3) -> M3 {
        let ri = self.mm(r, i);
        let mut out = [[self.g.zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                out[a][b] = self.g.dot(&ri[a], &r[b]);
                out[b][a] = out[a][b];
            }
        }
        out
    }
    /// `m (|c|² E − c cᵀ) + (h-terms)`: inertia shift from a frame origin to another.
    /// Returns `−m[p]ₓ[p]ₓ − [p]ₓ[ρ]ₓ − [ρ]ₓ[p]ₓ` with `ρ` the first moment about the
    /// old origin, both in the same frame.
    fn shift(&mut self, m: Id, p: &V3, rho: &V3) -> M3 {
        // [a]ₓ[b]ₓ = b aᵀ − (a·b) E
        let pp = self.dot(p, p);
        let prho = self.dot(p, rho);
        let mut out = [[self.g.zero(); 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let g = &mut *self.g;
                // −m (p pᵀ − |p|² E)_{ab}
                let ppab = g.mul(p[a], p[b]);
                let mut t = g.neg(ppab);
                if a == b {
                    t = g.add(t, pp);
                }
                let t = g.mul(m, t);
                // −(ρ pᵀ + p ρᵀ − 2 (p·ρ) E)_{ab}
                let r1 = g.mul(rho[a], p[b]);
                let r2 = g.mul(p[a], rho[b]);
                let r12 = g.add(r1, r2);
                let mut u = g.neg(r12);
                if a == b {
                    let two = g.constant(2.0);
                    let tp = g.mul(two, prho);
                    u = g.add(u, tp);
                }
                out[a][b] = g.add(t, u);
                out[b][a] = out[a][b];
            }
        }
        out
    }
    fn offsets(&mut self, offs: &[Offset], par: &[Id]) -> V3 {
        let mut p = [self.g.zero(); 3];
        for o in offs {
            let r = self.mconst(&o.rotation);
            let v = o.xyz.map(|id| par[id.0]);
            let rv = self.mv(&r, &v);
            p = self.vadd(&p, &rv);
        }
        p
    }
}

/// A unit twist at the base origin, in the base frame.
#[derive(Clone, Copy)]
struct Twist {
    w: V3,
    v: V3,
}

/// Mass, first moment and rotational inertia about the base origin, in the base frame.
#[derive(Clone, Copy)]
struct Composite {
    m: Id,
    h: V3,
    i: M3,
}

/// Derive the dynamics of `model` in the given mode.
pub fn derive(model: &Model, mode: Mode) -> Result<Dynamics> {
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
    let root = crate::reroot::centre(model);
    if root == 0 {
        return Ok(original);
    }
    let rerooted = crate::reroot::reroot(model, root);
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
/// (see [`crate::reroot`]): joint coordinates are mapped back to the original indices,
/// and the base twist and the generalized Jacobians are expressed in the original base
/// frame.
pub(crate) fn derive_rooted(
    model: &Model,
    mode: Mode,
    rerooted: Option<&crate::reroot::Rerooted>,
) -> Result<Dynamics> {
    let mut graph = Graph::new();
    let par: Vec<Id> = match mode {
        Mode::Parametric => (0..model.params.len()).map(|i| graph.param(i)).collect(),
        Mode::Specialized => model
            .params
            .iter()
            .map(|p| graph.constant(p.value))
            .collect(),
    };
    let mut s = Sym { g: &mut graph };
    let nb = model.bodies.len();
    let nj = nb - 1;

    // Base coordinates kept in the reduced model.
    let (base_kept, base_elim): (Vec<Twist>, Vec<Twist>) = {
        let z = [s.g.zero(); 3];
        match model.base {
            Base::Fixed { .. } => (vec![], vec![]),
            Base::FreeFloating { attitude } => {
                let mut trans = Vec::new();
                let mut rot = Vec::new();
                if let Some(plane) = &model.planar {
                    for d in [plane.u, plane.w] {
                        trans.push(Twist {
                            w: z,
                            v: s.vconst(&d),
                        });
                    }
                    rot.push(Twist {
                        w: s.vconst(&plane.normal),
                        v: z,
                    });
                } else {
                    if attitude == Attitude::Actuated {
                        return Err(Error::Derivation {
                            path: model.manifest_path.clone(),
                            message: format!(
                                "manifest key `attitude` = \"actuated\" is not supported for the spatial model \"{}\": a spatial base attitude is not one coordinate (it needs a parametrisation such as a quaternion, and the Christoffel-symbol C of this crate is defined for true coordinates only). Use attitude = \"free\" (zero total momentum; the generalized inertia H* of SpaceDyn/SPART).",
                                model.name
                            ),
                        });
                    }
                    for k in 0..3 {
                        let mut e = [0.0; 3];
                        e[k] = 1.0;
                        trans.push(Twist {
                            w: z,
                            v: s.vconst(&e),
                        });
                    }
                    for k in 0..3 {
                        let mut e = [0.0; 3];
                        e[k] = 1.0;
                        rot.push(Twist {
                            w: s.vconst(&e),
                            v: z,
                        });
                    }
                }
                match attitude {
                    Attitude::Actuated => (rot, trans),
                    Attitude::Free => {
                        let mut e = trans;
                        e.extend(rot);
                        (vec![], e)
                    }
                }
            }
        }
    };
    let n_kept_base = base_kept.len();
    let dof = n_kept_base + nj;
    // `coord[k]`: the coordinate moved by body k's joint (k ≥ 1), in the user's order.
    let coord: Vec<usize> = match rerooted {
        Some(r) => r.coord.clone(),
        None => (0..nb)
            .map(|k| {
                if k == 0 {
                    usize::MAX
                } else {
                    n_kept_base + k - 1
                }
            })
            .collect(),
    };
    // The user's index of each reduced coordinate in derivation order.
    let user_index: Vec<usize> = (0..n_kept_base).chain((1..nb).map(|k| coord[k])).collect();

    // 1.–2. Kinematics and inertias. With a fixed base, H, C and the velocity terms of the
    //    inverse dynamics do not depend on the root joints' positions (moving a root joint
    //    moves its whole subtree rigidly relative to an inertial frame, which leaves the
    //    kinetic energy unchanged), so they are derived with every root joint at zero: one
    //    rotation fewer in every chain and no sin/cos of the root angles. Gravity does
    //    depend on them and uses the true kinematics. (Tests compare against the numeric
    //    reference at random states, root angles included.)
    let fixed_base = matches!(model.base, Base::Fixed { .. });
    let Kinematics {
        twist,
        rot,
        pos,
        body_world,
        comp,
    } = kinematics(&mut s, model, &par, &coord, fixed_base);
    let true_kinematics = if matches!(model.base, Base::Fixed { gravity: Some(_) }) {
        Some(kinematics(&mut s, model, &par, &coord, false))
    } else {
        None
    };
    // Ancestry: is body a an ancestor of (or equal to) body b?
    let mut ancestors: Vec<Vec<bool>> = vec![vec![false; nb]; nb];
    for b in 0..nb {
        let mut x = Some(b);
        while let Some(a) = x {
            ancestors[b][a] = true;
            x = model.bodies[a].parent;
        }
    }

    // 3. Full inertia over [kept base, eliminated base, joints].
    let momentum = momentum_own;
    // Column descriptors: (twist, body whose subtree moves; 0 = everything for base).
    let mut cols: Vec<(Twist, usize)> = Vec::new();
    for t in base_kept.iter().chain(base_elim.iter()) {
        cols.push((*t, 0));
    }
    let n_base_all = cols.len();
    for (k, t) in twist.iter().enumerate().skip(1) {
        cols.push((*t, k));
    }
    let nf = cols.len();
    let mut full = vec![vec![s.g.zero(); nf]; nf];
    for jcol in 0..nf {
        let (tj, bj) = cols[jcol];
        let f = momentum(&mut s, &comp[bj], &tj);
        for icol in 0..=jcol {
            let (ti, bi) = cols[icol];
            // Non-zero only if the two coordinates lie on one branch.
            let related = ancestors[bj][bi] || ancestors[bi][bj];
            if !related {
                continue;
            }
            // Use the momentum of the deeper subtree projected on the other twist.
            let v = if ancestors[bj][bi] {
                project(&mut s, &ti, &f)
            } else {
                let fi = momentum(&mut s, &comp[bi], &ti);
                project(&mut s, &tj, &fi)
            };
            full[icol][jcol] = v;
            full[jcol][icol] = v;
        }
    }

    // 4. Reduction: keep [kept base, joints], eliminate the rest.
    let keep: Vec<usize> = (0..n_kept_base).chain(n_base_all..nf).collect();
    let elim: Vec<usize> = (n_kept_base..n_base_all).collect();
    check_base_block(s.g, &full, &elim, model, dof)?;
    let mass = schur_complement(s.g, &full, &keep, &elim, model)?;

    // Gravity (fixed base only).
    let mut gravity = vec![s.g.zero(); dof];
    if let Base::Fixed {
        gravity: Some(gvec),
    } = model.base
    {
        let gv = s.vconst(&gvec);
        let (gtwist, gcomp) = match &true_kinematics {
            Some(k) => (&k.twist, &k.comp),
            None => (&twist, &comp),
        };
        for k in 1..nb {
            let t = gtwist[k];
            let c = gcomp[k];
            let gdv = s.dot(&gv, &t.v);
            let a = s.g.mul(c.m, gdv);
            let hxg = s.cross(&c.h, &gv);
            let b = s.dot(&t.w, &hxg);
            let sum = s.g.add(a, b);
            gravity[n_kept_base + k - 1] = s.g.neg(sum);
        }
    }

    // C and the inverse dynamics by recursions over the tree (no differentiation of the
    // graph), see `tree_recursive`; compared below with the differentiated forms.
    let base_twists: Vec<Twist> = cols[..n_base_all].iter().map(|c| c.0).collect();
    let xmap = momentum_map(s.g, &full, &keep, &elim);
    let recursive = Some(tree_recursive(
        &mut s,
        model,
        &base_twists,
        n_kept_base,
        &user_index,
        &xmap,
        &twist,
        &body_world,
        &comp,
        &ancestors,
        &gravity,
        &mass,
    ));

    // Results in the user's coordinate order (a permutation only when re-rooted).
    let (mass, gravity, recursive) = {
        let perm_vec = |v: &[Id]| -> Vec<Id> {
            let mut out = v.to_vec();
            for (r, &x) in v.iter().enumerate() {
                out[user_index[r]] = x;
            }
            out
        };
        let perm_mat = |m: &[Vec<Id>]| -> Vec<Vec<Id>> {
            let mut out = m.to_vec();
            for (r, row) in m.iter().enumerate() {
                out[user_index[r]] = perm_vec(row);
            }
            out
        };
        let rec = recursive.map(|r| Recursive {
            coriolis: perm_mat(&r.coriolis),
            inverse: perm_vec(&r.inverse),
            bias: perm_vec(&r.bias),
            velocities: r.velocities,
        });
        (perm_mat(&mass), perm_vec(&gravity), rec)
    };
    let mut dynamics = Dynamics {
        graph,
        dof,
        mass,
        coriolis: vec![],
        gravity,
        inverse: vec![],
        bias: vec![],
        forward: vec![],
        pivots: vec![],
        base_twist: None,
        leaf_jacobians: vec![],
        strategy: Strategy::Recursive,
        root: rerooted.map(|_| model.bodies[0].name.clone()),
    };
    match model.strategy {
        StrategyChoice::Recursive => {}
        choice => match crate::trig::expand_mass_matrix(&mut dynamics, mode) {
            Some(expanded) => {
                // Keep the expanded form when it evaluates in fewer operations (or when
                // it was asked for).
                let g = &dynamics.graph;
                let flat = |m: &Vec<Vec<Id>>| -> Vec<Id> {
                    (0..dof)
                        .flat_map(|i| (i..dof).map(move |j| (i, j)))
                        .map(|(i, j)| m[i][j])
                        .collect()
                };
                let free = |id: Id| !g.is_stateful(id);
                let ops_rec = g.op_count(&flat(&dynamics.mass), free).total();
                let ops_exp = g.op_count(&flat(&expanded), free).total();
                if choice == StrategyChoice::Expanded || ops_exp <= ops_rec {
                    dynamics.mass = expanded;
                    dynamics.strategy = Strategy::Expanded;
                }
            }
            None if choice == StrategyChoice::Expanded => {
                return Err(Error::Derivation {
                    path: model.manifest_path.clone(),
                    message: format!(
                        "manifest key `strategy` = \"expanded\": model \"{}\" is too large for the expanded form (an entry of H exceeds {} trigonometric terms, or is not polynomial in sin/cos, as with a free attitude); use strategy = \"recursive\" or \"auto\"",
                        model.name,
                        crate::trig::MAX_TERMS
                    ),
                })
            }
            None => {}
        },
    }
    let use_recursive_only = recursive.is_some() && dynamics.strategy == Strategy::Recursive;
    if !use_recursive_only {
        finish_coriolis(&mut dynamics);
        if dynamics.strategy == Strategy::Expanded {
            crate::trig::expand_coriolis(&mut dynamics, mode);
        }
    }
    let mut overrides = None;
    if let Some(rec) = &recursive {
        // The original base frame in the derivation's root frame (the root itself
        // unless re-rooted), to express the base twist and J* in base-frame components.
        let (base_rot, base_pos) = {
            let mut sym = Sym {
                g: &mut dynamics.graph,
            };
            match rerooted {
                Some(r) => {
                    let b = r.base_body;
                    let e = sym.mconst(&r.base_frame.rotation);
                    let t = sym.offsets(&r.base_frame.translation, &par);
                    let rt = sym.mv(&rot[b], &t);
                    (sym.mm(&rot[b], &e), sym.vadd(&pos[b], &rt))
                }
                None => (rot[0], pos[0]),
            }
        };
        // `(ω, velocity of the point p)` of a body twist, in base-frame components.
        let point_twist = |g: &mut Graph, t: &Twist, p: &V3| -> (V3, V3) {
            let mut sym = Sym { g };
            let wp = sym.cross(&t.w, p);
            let lin = sym.vadd(&t.v, &wp);
            (sym.mtv(&base_rot, &t.w), sym.mtv(&base_rot, &lin))
        };
        if let Base::FreeFloating { .. } = model.base {
            let base_body = rerooted.map_or(0, |r| r.base_body);
            let t = rec.velocities[base_body];
            dynamics.base_twist = Some(point_twist(&mut dynamics.graph, &t, &base_pos));
        }
        if let (Base::FreeFloating { .. }, None) = (model.base, &model.planar) {
            // J*: ∂(ω_k, v_k + ω_k × p_k)/∂q̇ for every leaf body k.
            let leaves = match rerooted {
                Some(r) => r.leaves.clone(),
                None => crate::reroot::leaves(model),
            };
            for k in leaves {
                let g = &mut dynamics.graph;
                let (w, lin) = point_twist(g, &rec.velocities[k], &pos[k]);
                let rows: Vec<Id> = w.iter().chain(lin.iter()).copied().collect();
                let jac: Vec<Vec<Id>> = rows
                    .iter()
                    .map(|&r| {
                        (0..dof)
                            .map(|c| {
                                let mut memo = HashMap::new();
                                g.diff(r, Var::Qd(c as u32), &mut memo)
                            })
                            .collect()
                    })
                    .collect();
                dynamics
                    .leaf_jacobians
                    .push((model.bodies[k].name.clone(), jac));
            }
        }
    }
    if let Some(rec) = recursive {
        let g = &dynamics.graph;
        let free = |id: Id| !g.is_stateful(id);
        let flat_rec: Vec<Id> = rec.coriolis.iter().flatten().copied().collect();
        let flat_cur: Vec<Id> = dynamics.coriolis.iter().flatten().copied().collect();
        if use_recursive_only
            || g.op_count(&flat_rec, free).total() <= g.op_count(&flat_cur, free).total()
        {
            dynamics.coriolis = rec.coriolis;
        }
        overrides = Some((rec.inverse, rec.bias));
    }
    finish(&mut dynamics, overrides, !use_recursive_only);
    if dynamics.strategy == Strategy::Expanded {
        let inv = dynamics.inverse.clone();
        if let Some(better) = crate::trig::expand_if_cheaper(&mut dynamics, &inv, mode) {
            dynamics.inverse = better;
        }
    }
    Ok(dynamics)
}

/// Body kinematics and inertias in the base frame.
struct Kinematics {
    /// Joint twists `S_k` at the base origin (index 0 unused).
    twist: Vec<Twist>,
    /// Body frame orientations.
    rot: Vec<M3>,
    /// Body frame origins.
    pos: Vec<V3>,
    /// Each body's own inertia about the base origin.
    body_world: Vec<Composite>,
    /// Subtree (composite) inertias about the base origin.
    comp: Vec<Composite>,
}

/// Steps 1–2 of the method: orientations, origins and twists of the bodies, their
/// inertias about the base origin, and the subtree composites. With `zero_roots` the
/// joints attached to the base are held at zero (see the caller).
fn kinematics(
    s: &mut Sym,
    model: &Model,
    par: &[Id],
    coord: &[usize],
    zero_roots: bool,
) -> Kinematics {
    let nb = model.bodies.len();
    // 1. Kinematics.
    let ident = s.mconst(&crate::linalg::IDENTITY);
    let zero3 = [s.g.zero(); 3];
    let mut rot: Vec<M3> = vec![ident; nb];
    let mut pos: Vec<V3> = vec![zero3; nb];
    let mut twist: Vec<Twist> = vec![Twist { w: zero3, v: zero3 }; nb];
    for k in 1..nb {
        let body = &model.bodies[k];
        let j = body.joint.as_ref().expect("joint");
        let parent = body.parent.expect("parent");
        let qi = coord[k] as u32;
        let q = if zero_roots && parent == 0 {
            s.g.zero()
        } else {
            s.g.var(Var::Q(qi))
        };
        let e = s.mconst(&j.rotation);
        let re = s.mm(&rot[parent], &e); // joint frame orientation before motion
        let t = s.offsets(&j.translation, par);
        let rt = s.mv(&rot[parent], &t);
        let origin = s.vadd(&pos[parent], &rt);
        let axis = s.vconst(&j.axis);
        let axis_base = s.mv(&re, &axis);
        match j.kind {
            JointKind::Revolute => {
                let sq = s.g.sin(q);
                let cq = s.g.cos(q);
                let ra = rodrigues(s, &j.axis, sq, cq);
                rot[k] = s.mm(&re, &ra);
                pos[k] = origin;
                twist[k] = Twist {
                    w: axis_base,
                    v: s.cross(&origin, &axis_base),
                };
            }
            JointKind::Prismatic => {
                rot[k] = re;
                let d = s.vscale(q, &axis_base);
                pos[k] = s.vadd(&origin, &d);
                twist[k] = Twist {
                    w: zero3,
                    v: axis_base,
                };
            }
        }
    }

    // 2. Body inertias. Each body's parts are combined (parameter-only work) into its mass,
    //    centre of mass and inertia about that centre, in the body frame; the base-frame
    //    inertia is then `R Ic Rᵀ` plus the parallel-axis shift to the base origin. (A
    //    diagonal Ic keeps the congruence cheap, which an inertia about the body origin,
    //    made dense by the shift, would not.)
    let mut comp: Vec<Composite> = Vec::with_capacity(nb);
    for (k, body) in model.bodies.iter().enumerate() {
        let mut m = s.g.zero();
        let mut h = zero3;
        let mut parts: Vec<(Id, V3, M3)> = Vec::new();
        for part in &body.parts {
            let Some(inr) = &part.inertial else { continue };
            let pm = par[inr.mass.0];
            let t = s.offsets(&part.translation, par);
            let rp = s.mconst(&part.rotation);
            let com_local = inr.com.map(|id| par[id.0]);
            let rc = s.mv(&rp, &com_local);
            let c = s.vadd(&t, &rc);
            let r_in = crate::linalg::mat_mul(&part.rotation, &inr.com_rotation);
            let r_in = s.mconst(&r_in);
            let [ixx, ixy, ixz, iyy, iyz, izz] = inr.inertia.map(|id| par[id.0]);
            let ic_local = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
            let ic = s.congruence(&r_in, &ic_local);
            m = s.g.add(m, pm);
            let mc = s.vscale(pm, &c);
            h = s.vadd(&h, &mc);
            parts.push((pm, c, ic));
        }
        let in_base = if k == 0 || s.g.as_const(m) == Some(0.0) {
            // About the body (= base) origin.
            let mut inertia = [[s.g.zero(); 3]; 3];
            for (pm, c, ic) in &parts {
                let sh = s.shift(*pm, c, &zero3);
                let io = s.madd(ic, &sh);
                inertia = s.madd(&inertia, &io);
            }
            if k == 0 {
                Composite { m, h, i: inertia }
            } else {
                let i_rot = s.congruence(&rot[k], &inertia);
                let rho = s.mv(&rot[k], &h);
                let sh = s.shift(m, &pos[k], &rho);
                let i0 = s.madd(&i_rot, &sh);
                let mp = s.vscale(m, &pos[k]);
                let h0 = s.vadd(&mp, &rho);
                Composite { m, h: h0, i: i0 }
            }
        } else {
            // Combined centre of mass and inertia about it (body frame).
            let (cbar, icbar) = if parts.len() == 1 {
                (parts[0].1, parts[0].2)
            } else {
                let one = s.g.one();
                let inv_m = s.g.div(one, m);
                let cbar = s.vscale(inv_m, &h);
                let mut icbar = [[s.g.zero(); 3]; 3];
                for (pm, c, ic) in &parts {
                    let minus = s.g.constant(-1.0);
                    let neg = s.vscale(minus, &cbar);
                    let d = s.vadd(c, &neg);
                    let sh = s.shift(*pm, &d, &zero3);
                    let io = s.madd(ic, &sh);
                    icbar = s.madd(&icbar, &io);
                }
                (cbar, icbar)
            };
            let rc = s.mv(&rot[k], &cbar);
            let pc = s.vadd(&pos[k], &rc);
            let ic_w = s.congruence(&rot[k], &icbar);
            let sh = s.shift(m, &pc, &zero3);
            let i0 = s.madd(&ic_w, &sh);
            Composite {
                m,
                h: s.vscale(m, &pc),
                i: i0,
            }
        };
        comp.push(in_base);
    }
    let body_world = comp.clone();
    // Subtree composites (children come after parents in DFS order).
    for k in (1..nb).rev() {
        let p = model.bodies[k].parent.expect("parent");
        let (c, pc) = (comp[k], comp[p]);
        comp[p] = Composite {
            m: s.g.add(pc.m, c.m),
            h: s.vadd(&pc.h, &c.h),
            i: s.madd(&pc.i, &c.i),
        };
    }

    Kinematics {
        twist,
        rot,
        pos,
        body_world,
        comp,
    }
}

/// Rotation by angle `q` (given `sin q`, `cos q`) about the constant unit axis `a`:
/// `R = I + sin q [a]ₓ + (1 − cos q) [a]ₓ²`.
fn rodrigues(s: &mut Sym, a: &Vec3, sq: Id, cq: Id) -> M3 {
    let ax = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    let ax2 = crate::linalg::mat_mul(&ax, &ax);
    let mut r = [[s.g.zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let idv = if i == j { 1.0 } else { 0.0 };
            // idv + ax·s + ax2·(1 − c); written to keep cos q as a single term when the
            // axis is a coordinate axis: idv + ax2 − ax2·c.
            let k0 = s.g.constant(idv + ax2[i][j]);
            let k1 = s.g.constant(ax[i][j]);
            let k2 = s.g.constant(-ax2[i][j]);
            let t1 = s.g.mul(k1, sq);
            let t2 = s.g.mul(k2, cq);
            let t = s.g.add(k0, t1);
            r[i][j] = s.g.add(t, t2);
        }
    }
    r
}

/// The eliminated base block `H0` must be positive definite for the momentum reduction:
/// check it numerically with the URDF's parameters at q = 0 (the translational block is
/// the total mass; the rotational block is the locked inertia about the system's centre
/// of mass, which a massless, inertia-free base with a collinear arm makes singular).
fn check_base_block(
    g: &Graph,
    full: &[Vec<Id>],
    elim: &[usize],
    model: &Model,
    dof: usize,
) -> Result<()> {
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

/// `A − B D⁻¹ Bᵀ` over the index sets `keep` (A) and `elim` (D), by an LDLᵀ of `D` in the
/// given order. Pivots that are constant and ≤ 0 are reported as a singular base.
fn schur_complement(
    g: &mut Graph,
    full: &[Vec<Id>],
    keep: &[usize],
    elim: &[usize],
    model: &Model,
) -> Result<Vec<Vec<Id>>> {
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

/// Derive `C` from `H` by its Christoffel symbols.
fn finish_coriolis(d: &mut Dynamics) {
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

/// Derive the bias, the fused inverse dynamics and the LDLᵀ forward dynamics.
/// `recursive` gives `(inverse, bias)` from the tree recursion when available; the
/// cheaper form of each is kept.
fn finish(d: &mut Dynamics, recursive: Option<(Vec<Id>, Vec<Id>)>, lagrange: bool) {
    let n = d.dof;
    let g = &mut d.graph;
    let c = d.coriolis.clone();
    let qd: Vec<Id> = (0..n).map(|i| g.var(Var::Qd(i as u32))).collect();
    let free_ops = |g: &Graph, ids: &[Id]| g.op_count(ids, |id: Id| !g.is_stateful(id)).total();
    // Candidates for the fused inverse dynamics and the bias; the cheapest is kept.
    let mut inverse: Option<Vec<Id>> = None;
    let mut bias: Option<Vec<Id>> = None;
    let consider = |g: &Graph, slot: &mut Option<Vec<Id>>, cand: Vec<Id>| {
        if slot
            .as_ref()
            .is_none_or(|cur| free_ops(g, &cand) < free_ops(g, cur))
        {
            *slot = Some(cand);
        }
    };
    if let Some((rec_inverse, rec_bias)) = recursive {
        consider(g, &mut inverse, rec_inverse);
        consider(g, &mut bias, rec_bias);
    }
    if lagrange || inverse.is_none() {
        // Lagrange's equation: τ = d/dt(H q̇) − ∂T/∂q + g.
        let p: Vec<Id> = (0..n).map(|i| g.dot(&d.mass[i], &qd)).collect();
        let half = g.constant(0.5);
        let t_half = g.dot(&p, &qd);
        let t = g.mul(half, t_half);
        let mut dmemo = HashMap::new();
        let mut lag = Vec::with_capacity(n);
        for i in 0..n {
            let dp = g.time_derivative(p[i], &mut dmemo);
            let mut memo = HashMap::new();
            let dt = g.diff(t, Var::Q(i as u32), &mut memo);
            let x = g.sub(dp, dt);
            lag.push(g.add(x, d.gravity[i]));
        }
        consider(g, &mut inverse, lag);
    }
    // Bias C q̇ + g from the C entries (shared with coriolis_matrix).
    let from_c: Vec<Id> = (0..n)
        .map(|i| {
            let cq = g.dot(&c[i], &qd);
            g.add(cq, d.gravity[i])
        })
        .collect();
    consider(g, &mut bias, from_c);
    let inverse = inverse.expect("an inverse dynamics candidate");
    let bias = bias.expect("a bias candidate");
    // Forward dynamics: H = L D Lᵀ, then q̈ = H⁻¹ (τ − b).
    let ldl = Ldl::factor(g, &d.mass);
    let rhs: Vec<Id> = (0..n)
        .map(|i| {
            let tau = g.var(Var::Tau(i as u32));
            g.sub(tau, bias[i])
        })
        .collect();
    let x = ldl.solve(g, &rhs);
    let piv = ldl.pivots;
    d.inverse = inverse;
    d.bias = bias;
    d.forward = x;
    d.pivots = piv;
}

/// Results of the fixed-base recursions.
struct Recursive {
    coriolis: Vec<Vec<Id>>,
    inverse: Vec<Id>,
    bias: Vec<Id>,
    /// Body twists at the base origin, base frame (index 0: the base).
    velocities: Vec<Twist>,
}

/// Spatial motion cross product `v × m` for motion vectors `(ω, v)`.
fn motion_cross(s: &mut Sym, a: &Twist, b: &Twist) -> Twist {
    let w = s.cross(&a.w, &b.w);
    let x = s.cross(&a.w, &b.v);
    let y = s.cross(&a.v, &b.w);
    Twist {
        w,
        v: s.vadd(&x, &y),
    }
}

/// Spatial force cross product `v ×* f` for a force `(linear l, moment k)` at the origin:
/// moment `ω × k + v × l`, force `ω × l`.
fn force_cross(s: &mut Sym, a: &Twist, (l, k): &(V3, V3)) -> (V3, V3) {
    let k1 = s.cross(&a.w, k);
    let k2 = s.cross(&a.v, l);
    let kk = s.vadd(&k1, &k2);
    let ll = s.cross(&a.w, l);
    (ll, kk)
}

fn force_add(s: &mut Sym, (l1, k1): &(V3, V3), (l2, k2): &(V3, V3)) -> (V3, V3) {
    (s.vadd(l1, l2), s.vadd(k1, k2))
}

fn force_scale(s: &mut Sym, c: f64, (l, k): &(V3, V3)) -> (V3, V3) {
    let c = s.c(c);
    (s.vscale(c, l), s.vscale(c, k))
}

/// `C` and the inverse dynamics by recursions over the tree, in the base frame, then
/// projected onto the reduced coordinates.
///
/// **Full system.** Coordinates are the base velocity basis (`base`: kept then eliminated
/// directions, as unit twists `S_b` fixed in the base) followed by the joints. With
/// `S_j` the joint twists, `v_k` the body twists (including the base motion
/// `v_0 = Σ_b S_b ν_b`), `Ṡ_j = v_j × S_j`, `Ic_j` the subtree inertias,
/// `h_j = Σ_{k ∈ sub(j)} I_k v_k` the subtree momenta and
/// `İc_j = Σ_{k ∈ sub(j)} (v_k ×* I_k − I_k v_k ×)`, the body-level factorisation of
/// Echeandia & Wensing (2021, "Numerical methods to compute the Coriolis matrix and
/// Christoffel symbols for rigid-body systems"), `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)` with
/// `B(I, v) = ½[(v ×*) I − I (v ×) + (I v) ×̄*]`, reduces for `i ⪯ j` to
///
/// ```text
/// C_ij = S_i · P_j,   P_j = Ic_j Ṡ_j + ½ İc_j S_j + ½ S_j ×* h_j
/// C_ji = Ṡ_i · (Ic_j S_j) + S_i · Q_j,   Q_j = ½ İc_j S_j − ½ S_j ×* h_j      (i ≺ j)
/// ```
///
/// (`B_k S = ½[İ_k S + S ×* (I_k v_k)]` summed over the subtree; `C + Cᵀ = Ḣ` follows).
/// For true coordinates this `C(ν) w` is symmetric in `(ν, w)`: it is the Christoffel
/// matrix. Base velocities in the base frame are quasi-velocities, for which the same
/// formula leaves an antisymmetric part `(Σ_k J_kᵀ I_k)(v_0(ν) × v_0(w))`; taking the base
/// twists' rates as `½ v_0 × S_b` instead of `v_0 × S_b` removes exactly that part and does
/// not change `C(ν) ν` (because `v_0 × v_0 = 0`). The result is the symmetric polarisation
/// `Γ(ν, w)` of the bias `c(ν) = Γ(ν, ν)`.
///
/// **Reduction.** Zero momentum in the eliminated base directions gives
/// `ν = Z q̇ᵣ`, `Z = [I; −X; I]` with `X = H_ee⁻¹ H_er` (the momentum map), and the
/// reduced bias is `bᵣ = Zᵀ c(Z q̇ᵣ)` (the base equations eliminate the base
/// accelerations). Since the Christoffel matrix of `Hᵣ` is `½ ∂bᵣ/∂q̇ᵣ`,
/// `Cᵣ = Zᵀ Γ(Z q̇ᵣ, ·) Z`. For fixed bases `Z = I`. The inverse dynamics is the
/// recursive Newton–Euler algorithm in the same frame, projected the same way.
#[allow(clippy::too_many_arguments)]
fn tree_recursive(
    s: &mut Sym,
    model: &Model,
    base: &[Twist],
    n_kept: usize,
    user_index: &[usize],
    momentum_map: &[Vec<Id>],
    twist: &[Twist],
    body: &[Composite],
    comp: &[Composite],
    ancestors: &[Vec<bool>],
    gravity: &[Id],
    mass: &[Vec<Id>],
) -> Recursive {
    let nb = model.bodies.len();
    let nj = nb - 1;
    let nbase = base.len();
    let ne = nbase - n_kept;
    let nr = n_kept + nj; // reduced coordinates
    let nf = nbase + nj; // full coordinates
    let zero3 = [s.g.zero(); 3];
    let zero = Twist { w: zero3, v: zero3 };
    let qd: Vec<Id> = (0..nr)
        .map(|i| s.g.var(Var::Qd(user_index[i] as u32)))
        .collect();
    let qdd: Vec<Id> = (0..nr)
        .map(|i| s.g.var(Var::Qdd(user_index[i] as u32)))
        .collect();
    // Full-coordinate index of reduced coordinate r, and Z as a function.
    let full_of = |r: usize| if r < n_kept { r } else { r + ne };
    // Full velocities ν = Z q̇ᵣ.
    let mut nu = vec![s.g.zero(); nf];
    for r in 0..nr {
        nu[full_of(r)] = qd[r];
    }
    for e in 0..ne {
        let x = s.g.dot(&momentum_map[e], &qd);
        nu[n_kept + e] = s.g.neg(x);
    }
    // Twists of all full coordinates, and the body each one moves with.
    let coord_twist: Vec<Twist> = base
        .iter()
        .copied()
        .chain(twist[1..].iter().copied())
        .collect();
    // Body twists.
    let mut v0 = zero;
    for (b, t) in base.iter().enumerate() {
        let w = s.vscale(nu[b], &t.w);
        let v = s.vscale(nu[b], &t.v);
        v0 = Twist {
            w: s.vadd(&v0.w, &w),
            v: s.vadd(&v0.v, &v),
        };
    }
    let mut vel = vec![zero; nb];
    vel[0] = v0;
    let mut sdot = vec![zero; nf];
    for (b, t) in base.iter().enumerate() {
        let x = motion_cross(s, &v0, t);
        let half = s.c(0.5);
        sdot[b] = Twist {
            w: s.vscale(half, &x.w),
            v: s.vscale(half, &x.v),
        };
    }
    for k in 1..nb {
        let p = model.bodies[k].parent.expect("parent");
        let t = twist[k];
        let qv = nu[nbase + k - 1];
        let w = s.vscale(qv, &t.w);
        let v = s.vscale(qv, &t.v);
        vel[k] = Twist {
            w: s.vadd(&vel[p].w, &w),
            v: s.vadd(&vel[p].v, &v),
        };
        sdot[nbase + k - 1] = motion_cross(s, &vel[k], &t);
    }
    // Per-body momentum I_k v_k and inertia rate İ_k = (ḣ_k, J̇_k), then subtree sums.
    let mut momentum_sub: Vec<(V3, V3)> = Vec::with_capacity(nb);
    let mut hdot_sub: Vec<V3> = Vec::with_capacity(nb);
    let mut jdot_sub: Vec<M3> = Vec::with_capacity(nb);
    for k in 0..nb {
        let (b, v) = (body[k], vel[k]);
        let (l, kk) = momentum_own(s, &b, &v);
        momentum_sub.push((l, kk));
        // ḣ = m u + ω × h (= L)
        hdot_sub.push(l);
        // J̇ = [ω]J − J[ω] − [u][h] − [h][u]; [a][b] + [b][a] = a bᵀ + b aᵀ − 2(a·b)E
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
        jdot_sub.push(jd);
    }
    for k in (1..nb).rev() {
        let p = model.bodies[k].parent.expect("parent");
        let (mk, mp) = (momentum_sub[k], momentum_sub[p]);
        momentum_sub[p] = force_add(s, &mp, &mk);
        hdot_sub[p] = s.vadd(&hdot_sub[p], &hdot_sub[k]);
        jdot_sub[p] = s.madd(&jdot_sub[p], &jdot_sub[k]);
    }
    if n_kept == 0 && nbase == 6 {
        // Spatial base with every base direction eliminated: the velocities are ν = Z q̇,
        // at which the total momentum is zero by construction (H_ee ν_e + H_er q̇ = 0), and
        // so is its linear part, the rate of the first moment. The expressions are zero
        // only after cancellation; writing the exact zeros drops them.
        momentum_sub[0] = (zero3, zero3);
        hdot_sub[0] = zero3;
    }
    // Body whose subtree a full coordinate moves (0 = everything for base twists).
    let sub_body = |x: usize| if x < nbase { 0 } else { x - nbase + 1 };
    // x ⪯ y in the coordinate order (base twists form a chain above the joints).
    let precedes = |x: usize, y: usize| -> bool {
        if x < nbase {
            y >= x
        } else if y < nbase {
            false
        } else {
            ancestors[sub_body(y)][sub_body(x)]
        }
    };
    let mut cfull = vec![vec![s.g.zero(); nf]; nf];
    for y in 0..nf {
        let sy = coord_twist[y];
        let by = sub_body(y);
        let f = momentum_own(s, &comp[by], &sy);
        let ic_sdot = momentum_own(s, &comp[by], &sdot[y]);
        // G = İc S: K = J̇ a + ḣ × b, L = a × ḣ
        let ja = s.mv(&jdot_sub[by], &sy.w);
        let hb = s.cross(&hdot_sub[by], &sy.v);
        let gk = s.vadd(&ja, &hb);
        let gl = s.cross(&sy.w, &hdot_sub[by]);
        let gvec = (gl, gk);
        let w = force_cross(s, &sy, &momentum_sub[by]);
        let half_g = force_scale(s, 0.5, &gvec);
        let half_w = force_scale(s, 0.5, &w);
        let py = force_add(s, &ic_sdot, &half_g);
        let py = force_add(s, &py, &half_w);
        let neg_half_w = force_scale(s, -0.5, &w);
        let qy = force_add(s, &half_g, &neg_half_w);
        for x in 0..=y {
            if !precedes(x, y) {
                continue;
            }
            cfull[x][y] = project(s, &coord_twist[x], &py);
            if x < y {
                let a = project(s, &sdot[x], &f);
                let b = project(s, &coord_twist[x], &qy);
                cfull[y][x] = s.g.add(a, b);
            }
        }
    }
    // Cᵣ = Zᵀ C Z.
    let zt_times = |s: &mut Sym, col: &dyn Fn(usize) -> Id, r: usize| -> Id {
        // (Zᵀ v)_r = v[full(r)] − Σ_e X[e][r] v[n_kept + e]
        let mut acc = col(full_of(r));
        for e in 0..ne {
            let t = s.g.mul(momentum_map[e][r], col(n_kept + e));
            acc = s.g.sub(acc, t);
        }
        acc
    };
    // T = C Z (nf × nr)
    let mut tmat = vec![vec![s.g.zero(); nr]; nf];
    for (x, row) in cfull.iter().enumerate() {
        for c in 0..nr {
            let v = zt_times(s, &|y| row[y], c);
            tmat[x][c] = v;
        }
    }
    let mut coriolis = vec![vec![s.g.zero(); nr]; nr];
    for a in 0..nr {
        for c in 0..nr {
            coriolis[a][c] = zt_times(s, &|x| tmat[x][c], a);
        }
    }
    // Recursive Newton–Euler with zero (quasi-)accelerations: the full bias c(ν).
    // (a_0 = Σ_b (v_0 × S_b) ν_b = v_0 × v_0 = 0 for the base.)
    let mut acc = vec![zero; nb];
    let mut force: Vec<(V3, V3)> = vec![(zero3, zero3); nb];
    for k in 0..nb {
        if k > 0 {
            let p = model.bodies[k].parent.expect("parent");
            let qv = nu[nbase + k - 1];
            let sd = sdot[nbase + k - 1];
            let w = s.vscale(qv, &sd.w);
            let v = s.vscale(qv, &sd.v);
            acc[k] = Twist {
                w: s.vadd(&acc[p].w, &w),
                v: s.vadd(&acc[p].v, &v),
            };
        }
        let ia = momentum_own(s, &body[k], &acc[k]);
        let own = momentum_own(s, &body[k], &vel[k]);
        let vf = force_cross(s, &vel[k], &own);
        force[k] = force_add(s, &ia, &vf);
    }
    for k in (1..nb).rev() {
        let p = model.bodies[k].parent.expect("parent");
        let (fk, fp) = (force[k], force[p]);
        force[p] = force_add(s, &fp, &fk);
    }
    let cfull_bias: Vec<Id> = (0..nf)
        .map(|x| project(s, &coord_twist[x], &force[sub_body(x)]))
        .collect();
    let bias: Vec<Id> = (0..nr)
        .map(|r| {
            let b = zt_times(s, &|x| cfull_bias[x], r);
            s.g.add(b, gravity[r])
        })
        .collect();
    let mut inverse: Vec<Id> = (0..nr)
        .map(|r| {
            let hq = s.g.dot(&mass[r], &qdd);
            s.g.add(hq, bias[r])
        })
        .collect();
    if nbase == 0 {
        // Fixed base: the full recursive Newton–Euler algorithm with accelerations,
        // a_k = a_λ + Ṡ_k q̇_k + S_k q̈_k, f_k = I_k a_k + v_k ×* I_k v_k.
        let mut acc = vec![zero; nb];
        let mut force: Vec<(V3, V3)> = vec![(zero3, zero3); nb];
        for k in 1..nb {
            let p = model.bodies[k].parent.expect("parent");
            let (sd, t) = (sdot[k - 1], twist[k]);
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
            let ia = momentum_own(s, &body[k], &acc[k]);
            let own = momentum_own(s, &body[k], &vel[k]);
            let vf = force_cross(s, &vel[k], &own);
            force[k] = force_add(s, &ia, &vf);
        }
        for k in (2..nb).rev() {
            let p = model.bodies[k].parent.expect("parent");
            if p > 0 {
                let (fk, fp) = (force[k], force[p]);
                force[p] = force_add(s, &fp, &fk);
            }
        }
        let rnea: Vec<Id> = (1..nb)
            .map(|k| {
                let t = project(s, &twist[k], &force[k]);
                s.g.add(t, gravity[k - 1])
            })
            .collect();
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
        velocities: vel,
    }
}

/// `X = D⁻¹ B` with `D = full[elim][elim]`, `B = full[elim][keep]`: the momentum map
/// (eliminated base velocities are `−X q̇ᵣ`), by an LDLᵀ of `D`.
fn momentum_map(g: &mut Graph, full: &[Vec<Id>], keep: &[usize], elim: &[usize]) -> Vec<Vec<Id>> {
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

/// A symbolic LDLᵀ factorisation `A = L D Lᵀ` (unit lower-triangular `L`), unrolled;
/// zeros of `A` stay zeros of `L` where the structure allows.
struct Ldl {
    l: Vec<Vec<Id>>,
    pivots: Vec<Id>,
    inv_pivots: Vec<Id>,
}

impl Ldl {
    fn factor(g: &mut Graph, a: &[Vec<Id>]) -> Self {
        let n = a.len();
        let one = g.one();
        let mut l = vec![vec![g.zero(); n]; n];
        let mut piv = vec![g.zero(); n];
        let mut inv = vec![g.zero(); n];
        for j in 0..n {
            let mut djj = a[j][j];
            for k in 0..j {
                let t = g.mul(l[j][k], l[j][k]);
                let t = g.mul(t, piv[k]);
                djj = g.sub(djj, t);
            }
            piv[j] = djj;
            inv[j] = g.div(one, djj);
            for i in (j + 1)..n {
                let mut x = a[i][j];
                for k in 0..j {
                    let t = g.mul(l[i][k], l[j][k]);
                    let t = g.mul(t, piv[k]);
                    x = g.sub(x, t);
                }
                l[i][j] = g.mul(x, inv[j]);
            }
        }
        Ldl {
            l,
            pivots: piv,
            inv_pivots: inv,
        }
    }

    /// `A⁻¹ b`: `L y = b`, then `D Lᵀ x = y`.
    fn solve(&self, g: &mut Graph, b: &[Id]) -> Vec<Id> {
        let n = b.len();
        let mut y = vec![g.zero(); n];
        for i in 0..n {
            let mut r = b[i];
            for k in 0..i {
                let t = g.mul(self.l[i][k], y[k]);
                r = g.sub(r, t);
            }
            y[i] = r;
        }
        let mut x = vec![g.zero(); n];
        for i in (0..n).rev() {
            let mut r = g.mul(y[i], self.inv_pivots[i]);
            for k in (i + 1)..n {
                let t = g.mul(self.l[k][i], x[k]);
                r = g.sub(r, t);
            }
            x[i] = r;
        }
        x
    }
}

/// `t · f` for a motion `t = (ω, v)` and a force `f = (linear l, moment k)`: `ω·k + v·l`.
fn project(s: &mut Sym, t: &Twist, (l, k): &(V3, V3)) -> Id {
    let a = s.dot(&t.w, k);
    let b = s.dot(&t.v, l);
    s.g.add(a, b)
}

/// Momentum `I v` of a rigid body or composite (linear `m v + ω × h`, moment `I ω + h × v`).
fn momentum_own(s: &mut Sym, b: &Composite, v: &Twist) -> (V3, V3) {
    let mu = s.vscale(b.m, &v.v);
    let wh = s.cross(&v.w, &b.h);
    let l = s.vadd(&mu, &wh);
    let jw = s.mv(&b.i, &v.w);
    let hu = s.cross(&b.h, &v.v);
    (l, s.vadd(&jw, &hu))
}

/// `[a]ₓ`.
fn cross_matrix(s: &mut Sym, a: &V3) -> M3 {
    let z = s.g.zero();
    let na0 = s.g.neg(a[0]);
    let na1 = s.g.neg(a[1]);
    let na2 = s.g.neg(a[2]);
    [[z, na2, a[1]], [a[2], z, na0], [na1, a[0], z]]
}
