//! Kinematics and inertias in the base frame (steps 1–2 of the method, see the module
//! docs of [`super`]): the base velocity basis, body orientations `R_k(q)`, origins
//! `p_k(q)` and joint twists `S_k`, each body's inertia about the base origin, and the
//! subtree composites of the composite-rigid-body algorithm.

use super::sym::{Composite, Sym, Twist, M3, V3};
use super::tree::Tree;
use crate::expr::{Id, Var};
use crate::linalg::Vec3;
use crate::model::{Base, Body, JointKind, Robot};

/// The base velocity basis, as unit twists fixed in the base frame: the kept directions
/// (the planar attitude, when actuated), then the eliminated ones, translations first.
/// A planar base has `(ω·n̂, v·u, v·w)`, a spatial one `(ω, v)`; a fixed base none.
pub(super) fn base_directions(s: &mut Sym, tree: &Tree) -> Vec<Twist> {
    let model = tree.model;
    let z = [s.g.zero(); 3];
    let (trans, rot) = match model.base {
        Base::Fixed { .. } => return Vec::new(),
        Base::FreeFloating { .. } => {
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
            (trans, rot)
        }
    };
    // Kept first: the attitude when it is a coordinate.
    if tree.n_kept_base > 0 {
        rot.into_iter().chain(trans).collect()
    } else {
        trans.into_iter().chain(rot).collect()
    }
}

/// Body kinematics and inertias in the base frame.
pub(super) struct Kinematics {
    /// Joint twists `S_k` at the base origin (index 0 unused).
    pub twist: Vec<Twist>,
    /// Body frame orientations.
    pub rot: Vec<M3>,
    /// Body frame origins.
    pub pos: Vec<V3>,
    /// Each body's own inertia about the base origin.
    pub body_world: Vec<Composite>,
    /// Subtree (composite) inertias about the base origin.
    pub comp: Vec<Composite>,
}

/// Orientations, origins and twists of the bodies, their inertias about the base origin,
/// and the subtree composites. With `zero_roots` the joints attached to the root are held
/// at zero: H, C and the velocity terms do not depend on them with a fixed base (moving a
/// root joint moves its subtree rigidly, which leaves the kinetic energy unchanged).
pub(super) fn kinematics(s: &mut Sym, tree: &Tree, par: &[Id], zero_roots: bool) -> Kinematics {
    let (rot, pos, twist) = frames(s, tree, par, zero_roots);
    let body_world = body_inertias(s, tree.model, par, &rot, &pos);
    let comp = subtree_composites(s, tree.model, &body_world);
    Kinematics {
        twist,
        rot,
        pos,
        body_world,
        comp,
    }
}

/// Body frame orientations `R_k` and origins `p_k`, and joint twists `S_k` (index 0, the
/// root, has the identity, the origin and no twist): a revolute joint turns by Rodrigues'
/// formula about its constant axis, `S = (a, p × a)`; a prismatic joint moves along it,
/// `S = (0, a)`.
fn frames(
    s: &mut Sym,
    tree: &Tree,
    par: &[Id],
    zero_roots: bool,
) -> (Vec<M3>, Vec<V3>, Vec<Twist>) {
    let model = tree.model;
    let coord = &tree.coord;
    let nb = model.bodies.len();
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
    (rot, pos, twist)
}

/// Each body's own inertia about the base origin, in the base frame. The body's parts (its
/// link and the links merged into it) are combined — parameter-only work — into its mass,
/// centre of mass and inertia about that centre, in the body frame; the base-frame inertia
/// is then `R Ic Rᵀ` plus the parallel-axis shift to the base origin. (A diagonal `Ic`
/// keeps the congruence cheap, which an inertia about the body origin, made dense by the
/// shift, would not.) The root, and a massless body, are summed about the body origin
/// instead.
fn body_inertias(s: &mut Sym, model: &Robot, par: &[Id], rot: &[M3], pos: &[V3]) -> Vec<Composite> {
    let mut out = Vec::with_capacity(model.bodies.len());
    for (k, body) in model.bodies.iter().enumerate() {
        let parts = BodyParts::new(s, body, par);
        out.push(if k == 0 || s.g.as_const(parts.m) == Some(0.0) {
            parts.about_body_origin(s, k, &rot[k], &pos[k])
        } else {
            parts.about_centre_of_mass(s, &rot[k], &pos[k])
        });
    }
    out
}

/// The inertial parts of one body, in the body frame.
struct BodyParts {
    /// Total mass `m = Σ m_i`.
    m: Id,
    /// First moment `h = Σ m_i c_i` about the body origin.
    h: V3,
    /// Each part's mass, centre of mass `c_i` and inertia `Ic_i` about it.
    parts: Vec<(Id, V3, M3)>,
}

impl BodyParts {
    fn new(s: &mut Sym, body: &Body, par: &[Id]) -> Self {
        let mut m = s.g.zero();
        let mut h = [s.g.zero(); 3];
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
        BodyParts { m, h, parts }
    }

    /// The parts summed about the body origin, then (unless the body is the root, whose
    /// frame is the base frame) rotated and shifted to the base origin.
    fn about_body_origin(&self, s: &mut Sym, k: usize, rot: &M3, pos: &V3) -> Composite {
        let zero3 = [s.g.zero(); 3];
        let (m, h) = (self.m, self.h);
        let mut inertia = [[s.g.zero(); 3]; 3];
        for (pm, c, ic) in &self.parts {
            let sh = s.shift(*pm, c, &zero3);
            let io = s.madd(ic, &sh);
            inertia = s.madd(&inertia, &io);
        }
        if k == 0 {
            return Composite { m, h, i: inertia };
        }
        let i_rot = s.congruence(rot, &inertia);
        let rho = s.mv(rot, &h);
        let sh = s.shift(m, pos, &rho);
        let i0 = s.madd(&i_rot, &sh);
        let mp = s.vscale(m, pos);
        let h0 = s.vadd(&mp, &rho);
        Composite { m, h: h0, i: i0 }
    }

    /// The combined centre of mass `c̄` and inertia `Ic̄` about it (body frame), then
    /// `R Ic̄ Rᵀ` shifted to the base origin.
    fn about_centre_of_mass(&self, s: &mut Sym, rot: &M3, pos: &V3) -> Composite {
        let zero3 = [s.g.zero(); 3];
        let (m, h, parts) = (self.m, self.h, &self.parts);
        let (cbar, icbar) = if parts.len() == 1 {
            (parts[0].1, parts[0].2)
        } else {
            let one = s.g.one();
            let inv_m = s.g.div(one, m);
            let cbar = s.vscale(inv_m, &h);
            let mut icbar = [[s.g.zero(); 3]; 3];
            for (pm, c, ic) in parts {
                let minus = s.g.constant(-1.0);
                let neg = s.vscale(minus, &cbar);
                let d = s.vadd(c, &neg);
                let sh = s.shift(*pm, &d, &zero3);
                let io = s.madd(ic, &sh);
                icbar = s.madd(&icbar, &io);
            }
            (cbar, icbar)
        };
        let rc = s.mv(rot, &cbar);
        let pc = s.vadd(pos, &rc);
        let ic_w = s.congruence(rot, &icbar);
        let sh = s.shift(m, &pc, &zero3);
        let i0 = s.madd(&ic_w, &sh);
        Composite {
            m,
            h: s.vscale(m, &pc),
            i: i0,
        }
    }
}

/// Subtree (composite) inertias: each body's plus those of its descendants (children come
/// after parents in the body order, so one backward sweep sums them).
fn subtree_composites(s: &mut Sym, model: &Robot, body_world: &[Composite]) -> Vec<Composite> {
    let nb = model.bodies.len();
    let mut comp = body_world.to_vec();
    for k in (1..nb).rev() {
        let p = model.bodies[k].parent.expect("parent");
        let (c, pc) = (comp[k], comp[p]);
        comp[p] = Composite {
            m: s.g.add(pc.m, c.m),
            h: s.vadd(&pc.h, &c.h),
            i: s.madd(&pc.i, &c.i),
        };
    }
    comp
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
