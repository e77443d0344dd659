#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas
//! A fast numeric implementation of H* and C* for spatial free-floating models, written
//! for speed comparisons (issue 3: generated code against "a numeric reference that is
//! written well"): O(n²) recursions in the base frame with nalgebra fixed-size types and
//! scratch buffers allocated once, no dual numbers, no allocation per call.
//!
//! It evaluates numerically the algorithm the generator unrolls symbolically
//! (composite inertias, Schur complement with the momentum map X, the body-level
//! Christoffel factorisation projected by Z = [−X; I]; see `codegen/src/derive/momentum.rs`
//! and `codegen/src/derive/recursion.rs`), so the comparison measures what code
//! generation buys: folded constants, dropped zeros, no loops or indexing. Its results are checked against the slow reference in the tests.

use super::tree::{Motion, Tree};
use super::ReferenceModel;
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::sync::Arc;

type V = Vector3<f64>;

#[derive(Clone, Copy, Default)]
struct Twist {
    w: V,
    v: V,
}

/// (linear, moment) at the base origin.
#[derive(Clone, Copy, Default)]
struct Force {
    l: V,
    k: V,
}

#[derive(Clone, Copy)]
struct Inertia {
    m: f64,
    h: V,
    j: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Inertia {
            m: 0.0,
            h: V::zeros(),
            j: Matrix3::zeros(),
        }
    }
}

impl Inertia {
    fn times(&self, t: &Twist) -> Force {
        Force {
            l: t.v * self.m + t.w.cross(&self.h),
            k: self.j * t.w + self.h.cross(&t.v),
        }
    }
    fn add(&mut self, o: &Inertia) {
        self.m += o.m;
        self.h += o.h;
        self.j += o.j;
    }
}

fn dot(t: &Twist, f: &Force) -> f64 {
    t.w.dot(&f.k) + t.v.dot(&f.l)
}

fn mcross(a: &Twist, b: &Twist) -> Twist {
    Twist {
        w: a.w.cross(&b.w),
        v: a.w.cross(&b.v) + a.v.cross(&b.w),
    }
}

fn fcross(a: &Twist, f: &Force) -> Force {
    Force {
        l: a.w.cross(&f.l),
        k: a.w.cross(&f.k) + a.v.cross(&f.l),
    }
}

fn skew(a: &V) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Fast numeric H* and C* for a spatial free-floating model (attitude free).
pub struct FastFreeFloating {
    tree: Arc<Tree>,
    nj: usize,
    /// Full coordinate (6 + joint index) moved by each body's joint, if movable.
    coord: Vec<Option<usize>>,
    // scratch
    rot: Vec<Matrix3<f64>>,
    pos: Vec<V>,
    body: Vec<Inertia>,
    comp: Vec<Inertia>,
    twist: Vec<Twist>,
    sub: Vec<usize>,
    vel: Vec<Twist>,
    sdot: Vec<Twist>,
    mom: Vec<Force>,
    hdot: Vec<V>,
    jdot: Vec<Matrix3<f64>>,
    full_h: DMatrix<f64>,
    full_c: DMatrix<f64>,
    x: DMatrix<f64>,
    anc: Vec<Vec<bool>>,
}

impl FastFreeFloating {
    /// For a spatial free-floating reference model; `None` otherwise.
    pub fn new(model: &ReferenceModel) -> Option<Self> {
        if model.is_planar() || !matches!(model.base_kind(), super::BaseKind::FreeFloating { .. }) {
            return None;
        }
        let tree = model.tree.clone();
        let nb = tree.bodies.len();
        let nj = tree.n_joints();
        let coord = tree.bodies.iter().map(|b| b.coord.map(|c| 6 + c)).collect();
        let mut anc = vec![vec![false; nb]; nb];
        for (b, row) in anc.iter_mut().enumerate() {
            let mut x = Some(b);
            while let Some(a) = x {
                row[a] = true;
                x = tree.bodies[a].parent;
            }
        }
        let nf = 6 + nj;
        Some(FastFreeFloating {
            nj,
            coord,
            rot: vec![Matrix3::identity(); nb],
            pos: vec![V::zeros(); nb],
            body: vec![Inertia::default(); nb],
            comp: vec![Inertia::default(); nb],
            twist: vec![Twist::default(); nf],
            sub: vec![0; nf],
            vel: vec![Twist::default(); nb],
            sdot: vec![Twist::default(); nf],
            mom: vec![Force::default(); nb],
            hdot: vec![V::zeros(); nb],
            jdot: vec![Matrix3::zeros(); nb],
            full_h: DMatrix::zeros(nf, nf),
            full_c: DMatrix::zeros(nf, nf),
            x: DMatrix::zeros(6, nj),
            anc,
            tree,
        })
    }

    fn precedes(&self, x: usize, y: usize) -> bool {
        if x < 6 {
            y >= x
        } else if y < 6 {
            false
        } else {
            self.anc[self.sub[y]][self.sub[x]]
        }
    }

    /// H*(q) and C*(q, q̇) into `h`, `c` (n × n).
    pub fn mass_and_coriolis(
        &mut self,
        q: &[f64],
        qd: &[f64],
        h: &mut DMatrix<f64>,
        c: &mut DMatrix<f64>,
    ) {
        self.base_twists();
        self.kinematics(q);
        self.full_inertia();
        self.reduce_inertia(h);
        self.velocities(qd);
        self.full_coriolis();
        self.reduce_coriolis(c);
    }

    /// The six unit twists of the base coordinates (linear, then angular).
    fn base_twists(&mut self) {
        for b in 0..6 {
            let mut e = V::zeros();
            e[b % 3] = 1.0;
            self.twist[b] = if b < 3 {
                Twist {
                    w: V::zeros(),
                    v: e,
                }
            } else {
                Twist {
                    w: e,
                    v: V::zeros(),
                }
            };
            self.sub[b] = 0;
        }
    }

    /// Body poses and joint twists at `q`, the body inertias about the base origin and
    /// their composites.
    fn kinematics(&mut self, q: &[f64]) {
        let tree = self.tree.clone();
        let nb = tree.bodies.len();
        // Kinematics and body inertias about the base origin.
        for (k, bd) in tree.bodies.iter().enumerate() {
            if let Some(p) = bd.parent {
                let r_joint = self.rot[p] * bd.origin_rot;
                let p_joint = self.pos[p] + self.rot[p] * bd.origin_pos;
                match (bd.motion, self.coord[k]) {
                    (Motion::Revolute, Some(x)) => {
                        let a = r_joint * bd.axis;
                        let angle = q[x - 6];
                        let ax = skew(&bd.axis);
                        let (s, co) = angle.sin_cos();
                        let rz = Matrix3::identity() + ax * s + ax * ax * (1.0 - co);
                        self.rot[k] = r_joint * rz;
                        self.pos[k] = p_joint;
                        self.twist[x] = Twist {
                            w: a,
                            v: p_joint.cross(&a),
                        };
                        self.sub[x] = k;
                    }
                    (Motion::Prismatic, Some(x)) => {
                        let a = r_joint * bd.axis;
                        self.rot[k] = r_joint;
                        self.pos[k] = p_joint + a * q[x - 6];
                        self.twist[x] = Twist {
                            w: V::zeros(),
                            v: a,
                        };
                        self.sub[x] = k;
                    }
                    _ => {
                        self.rot[k] = r_joint;
                        self.pos[k] = p_joint;
                    }
                }
            }
            let cw = self.pos[k] + self.rot[k] * bd.com;
            let jc = self.rot[k] * bd.inertia * self.rot[k].transpose();
            let sc = skew(&cw);
            self.body[k] = Inertia {
                m: bd.mass,
                h: cw * bd.mass,
                j: jc - sc * sc * bd.mass,
            };
        }
        self.comp.copy_from_slice(&self.body);
        for k in (1..nb).rev() {
            let p = tree.bodies[k].parent.expect("parent");
            let ck = self.comp[k];
            self.comp[p].add(&ck);
        }
    }

    /// The full inertia over (base twist, joints).
    fn full_inertia(&mut self) {
        let nf = 6 + self.nj;
        self.full_h.fill(0.0);
        for y in 0..nf {
            let f = self.comp[self.sub[y]].times(&self.twist[y]);
            for x in 0..=y {
                if self.precedes(x, y) {
                    let v = dot(&self.twist[x], &f);
                    self.full_h[(x, y)] = v;
                    self.full_h[(y, x)] = v;
                }
            }
        }
    }

    /// The momentum map X = H_bb⁻¹ H_bm and H* = H_mm − H_bmᵀ X into `h`.
    fn reduce_inertia(&mut self, h: &mut DMatrix<f64>) {
        let nj = self.nj;
        let hbb = self.full_h.fixed_view::<6, 6>(0, 0).into_owned();
        let chol = nalgebra::Cholesky::new(hbb).expect("base block positive definite");
        for jcol in 0..nj {
            let col = self.full_h.fixed_view::<6, 1>(0, 6 + jcol).into_owned();
            let sol = chol.solve(&col);
            for r in 0..6 {
                self.x[(r, jcol)] = sol[r];
            }
        }
        for a in 0..nj {
            for b in 0..nj {
                let mut v = self.full_h[(6 + a, 6 + b)];
                for r in 0..6 {
                    v -= self.full_h[(r, 6 + a)] * self.x[(r, b)];
                }
                h[(a, b)] = v;
            }
        }
    }

    /// Body velocities ν = Z q̇, the twists' derivatives, and the bodies' momenta and
    /// their rates accumulated towards the root.
    fn velocities(&mut self, qd: &[f64]) {
        let tree = self.tree.clone();
        let (nb, nj) = (tree.bodies.len(), self.nj);
        let mut v0 = Twist::default();
        for b in 0..6 {
            let mut nu = 0.0;
            for jcol in 0..nj {
                nu -= self.x[(b, jcol)] * qd[jcol];
            }
            v0.w += self.twist[b].w * nu;
            v0.v += self.twist[b].v * nu;
        }
        for b in 0..6 {
            let x = mcross(&v0, &self.twist[b]);
            self.sdot[b] = Twist {
                w: x.w * 0.5,
                v: x.v * 0.5,
            };
        }
        self.vel[0] = v0;
        for (k, bd) in tree.bodies.iter().enumerate().skip(1) {
            let p = bd.parent.expect("parent");
            let mut v = self.vel[p];
            if let Some(x) = self.coord[k] {
                v.w += self.twist[x].w * qd[x - 6];
                v.v += self.twist[x].v * qd[x - 6];
                self.sdot[x] = mcross(&v, &self.twist[x]);
            }
            self.vel[k] = v;
        }
        for k in 0..nb {
            let (b, v) = (self.body[k], self.vel[k]);
            let f = b.times(&v);
            self.mom[k] = f;
            self.hdot[k] = f.l;
            let (wx, ux, hx) = (skew(&v.w), skew(&v.v), skew(&b.h));
            self.jdot[k] = wx * b.j - b.j * wx - ux * hx - hx * ux;
        }
        for k in (1..nb).rev() {
            let p = tree.bodies[k].parent.expect("parent");
            let (m, hd, jd) = (self.mom[k], self.hdot[k], self.jdot[k]);
            self.mom[p].l += m.l;
            self.mom[p].k += m.k;
            self.hdot[p] += hd;
            self.jdot[p] += jd;
        }
    }

    /// The full Coriolis matrix from the body-level Christoffel factorisation.
    fn full_coriolis(&mut self) {
        let nf = 6 + self.nj;
        self.full_c.fill(0.0);
        for y in 0..nf {
            let (sy, by) = (self.twist[y], self.sub[y]);
            let f = self.comp[by].times(&sy);
            let ic_sdot = self.comp[by].times(&self.sdot[y]);
            let g = Force {
                l: sy.w.cross(&self.hdot[by]),
                k: self.jdot[by] * sy.w + self.hdot[by].cross(&sy.v),
            };
            let w = fcross(&sy, &self.mom[by]);
            let py = Force {
                l: ic_sdot.l + (g.l + w.l) * 0.5,
                k: ic_sdot.k + (g.k + w.k) * 0.5,
            };
            let qy = Force {
                l: (g.l - w.l) * 0.5,
                k: (g.k - w.k) * 0.5,
            };
            for x in 0..=y {
                if !self.precedes(x, y) {
                    continue;
                }
                self.full_c[(x, y)] = dot(&self.twist[x], &py);
                if x < y {
                    self.full_c[(y, x)] = dot(&self.sdot[x], &f) + dot(&self.twist[x], &qy);
                }
            }
        }
    }

    /// C* = Zᵀ C Z with Z = [−X; I] into `c`.
    fn reduce_coriolis(&self, c: &mut DMatrix<f64>) {
        let nj = self.nj;
        for a in 0..nj {
            for b in 0..nj {
                let mut v = self.full_c[(6 + a, 6 + b)];
                for r in 0..6 {
                    v -= self.x[(r, a)] * self.full_c[(r, 6 + b)]
                        + self.full_c[(6 + a, r)] * self.x[(r, b)];
                    for s in 0..6 {
                        v += self.x[(r, a)] * self.full_c[(r, s)] * self.x[(s, b)];
                    }
                }
                c[(a, b)] = v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Attitude, BaseKind};

    #[test]
    fn fast_numeric_matches_the_reference() {
        let dir =
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/spart");
        for file in ["floating_7dof_manipulator.urdf", "SC_3DoF.urdf"] {
            let r = ReferenceModel::from_urdf_file(
                dir.join(file),
                BaseKind::FreeFloating {
                    attitude: Attitude::Free,
                },
            )
            .unwrap();
            let mut f = FastFreeFloating::new(&r).unwrap();
            let n = r.dof();
            let (mut h, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
            let qd: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
            f.mass_and_coriolis(&q, &qd, &mut h, &mut c);
            let (hr, cr) = (r.mass_matrix(&q), r.coriolis_matrix(&q, &qd));
            assert!((&h - &hr).amax() <= 1e-10 * hr.amax(), "{file}: H");
            assert!(
                (&c - &cr).amax() <= 1e-10 * cr.amax().max(1e-12),
                "{file}: C\n{c}\n{cr}"
            );
        }
    }
}
