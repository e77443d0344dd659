//! Symbolic 3-vectors, 3×3 matrices and spatial (6-D) motion and force vectors on the
//! expression graph, for the derivation passes.
//!
//! Conventions: a motion (twist) is `(ω, v)` at the base origin, in base-frame
//! components; a force is `(linear l, moment k)` about the base origin; a [`Composite`]
//! holds a rigid body's or a subtree's mass `m`, first moment `h = m c` and rotational
//! inertia `I` about the base origin.

use crate::expr::{Graph, Id};
use crate::linalg::{Mat3, Vec3};
use crate::model::Offset;

/// A symbolic 3-vector.
pub(super) type V3 = [Id; 3];
/// A symbolic 3×3 matrix, row-major.
pub(super) type M3 = [[Id; 3]; 3];
/// A spatial force `(linear l, moment k)` about the base origin.
pub(super) type Force = (V3, V3);

/// Builds symbolic vector and matrix expressions on a graph.
pub(super) struct Sym<'a> {
    pub g: &'a mut Graph,
}

impl Sym<'_> {
    /// The constant `x`.
    pub fn c(&mut self, x: f64) -> Id {
        self.g.constant(x)
    }
    /// A constant vector.
    pub fn vconst(&mut self, v: &Vec3) -> V3 {
        [self.c(v[0]), self.c(v[1]), self.c(v[2])]
    }
    /// A constant matrix.
    pub fn mconst(&mut self, m: &Mat3) -> M3 {
        let mut r = [[self.g.zero(); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = self.c(m[i][j]);
            }
        }
        r
    }
    /// `a + b`.
    pub fn vadd(&mut self, a: &V3, b: &V3) -> V3 {
        [0, 1, 2].map(|k| self.g.add(a[k], b[k]))
    }
    /// `s a`.
    pub fn vscale(&mut self, s: Id, a: &V3) -> V3 {
        [0, 1, 2].map(|k| self.g.mul(s, a[k]))
    }
    /// `a · b`.
    pub fn dot(&mut self, a: &V3, b: &V3) -> Id {
        self.g.dot(a, b)
    }
    /// `a × b`.
    pub fn cross(&mut self, a: &V3, b: &V3) -> V3 {
        let g = &mut *self.g;
        let x1 = g.mul(a[1], b[2]);
        let x2 = g.mul(a[2], b[1]);
        let y1 = g.mul(a[2], b[0]);
        let y2 = g.mul(a[0], b[2]);
        let z1 = g.mul(a[0], b[1]);
        let z2 = g.mul(a[1], b[0]);
        [g.sub(x1, x2), g.sub(y1, y2), g.sub(z1, z2)]
    }
    /// `M v`.
    pub fn mv(&mut self, m: &M3, v: &V3) -> V3 {
        [0, 1, 2].map(|i| self.g.dot(&m[i], v))
    }
    /// `Mᵀ v`.
    pub fn mtv(&mut self, m: &M3, v: &V3) -> V3 {
        [0, 1, 2].map(|j| self.g.dot(&[m[0][j], m[1][j], m[2][j]], v))
    }
    /// `A B`.
    pub fn mm(&mut self, a: &M3, b: &M3) -> M3 {
        let mut r = [[self.g.zero(); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let col = [b[0][j], b[1][j], b[2][j]];
                r[i][j] = self.g.dot(&a[i], &col);
            }
        }
        r
    }
    /// `A + B`.
    pub fn madd(&mut self, a: &M3, b: &M3) -> M3 {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.g.add(a[i][j], b[i][j])))
    }
    /// Symmetric `R I Rᵀ`, computing the upper triangle only.
    pub fn congruence(&mut self, r: &M3, i: &M3) -> M3 {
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
    pub fn shift(&mut self, m: Id, p: &V3, rho: &V3) -> M3 {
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
    /// The sum of `offs` (each a constant rotation times parameter components), with the
    /// parameters `par`.
    pub fn offsets(&mut self, offs: &[Offset], par: &[Id]) -> V3 {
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

/// A twist (motion vector) `(ω, v)` at the base origin, in the base frame; a unit twist
/// for a joint axis or a base velocity direction.
#[derive(Clone, Copy)]
pub(super) struct Twist {
    pub w: V3,
    pub v: V3,
}

/// Mass, first moment and rotational inertia about the base origin, in the base frame.
#[derive(Clone, Copy)]
pub(super) struct Composite {
    pub m: Id,
    pub h: V3,
    pub i: M3,
}

/// Spatial motion cross product `v × m` for motion vectors `(ω, v)`.
pub(super) fn motion_cross(s: &mut Sym, a: &Twist, b: &Twist) -> Twist {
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
pub(super) fn force_cross(s: &mut Sym, a: &Twist, (l, k): &Force) -> Force {
    let k1 = s.cross(&a.w, k);
    let k2 = s.cross(&a.v, l);
    let kk = s.vadd(&k1, &k2);
    let ll = s.cross(&a.w, l);
    (ll, kk)
}

/// `f₁ + f₂`.
pub(super) fn force_add(s: &mut Sym, (l1, k1): &Force, (l2, k2): &Force) -> Force {
    (s.vadd(l1, l2), s.vadd(k1, k2))
}

/// `c f`.
pub(super) fn force_scale(s: &mut Sym, c: f64, (l, k): &Force) -> Force {
    let c = s.c(c);
    (s.vscale(c, l), s.vscale(c, k))
}

/// `t · f` for a motion `t = (ω, v)` and a force `f = (linear l, moment k)`: `ω·k + v·l`.
pub(super) fn project(s: &mut Sym, t: &Twist, (l, k): &Force) -> Id {
    let a = s.dot(&t.w, k);
    let b = s.dot(&t.v, l);
    s.g.add(a, b)
}

/// Momentum `I v` of a rigid body or composite (linear `m v + ω × h`, moment `I ω + h × v`).
pub(super) fn momentum(s: &mut Sym, b: &Composite, v: &Twist) -> Force {
    let mu = s.vscale(b.m, &v.v);
    let wh = s.cross(&v.w, &b.h);
    let l = s.vadd(&mu, &wh);
    let jw = s.mv(&b.i, &v.w);
    let hu = s.cross(&b.h, &v.v);
    (l, s.vadd(&jw, &hu))
}

/// `[a]ₓ`.
pub(super) fn cross_matrix(s: &mut Sym, a: &V3) -> M3 {
    let z = s.g.zero();
    let na0 = s.g.neg(a[0]);
    let na1 = s.g.neg(a[1]);
    let na2 = s.g.neg(a[2]);
    [[z, na2, a[1]], [a[2], z, na0], [na1, a[0], z]]
}
