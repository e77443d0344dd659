//! Kinematics and the locked (base-twist) mass matrix, generic over the scalar so that
//! the same code runs on `f64` and on forward-mode dual numbers.
//!
//! Everything is expressed in the base (root link) frame. The base velocity is the base
//! twist `ν0 = (v0, ω0)`: the velocity of the base-frame origin and the base angular
//! velocity, both in base-frame coordinates. The locked mass matrix `M(q)` is the
//! `(6+n)×(6+n)` matrix with `T = ½ [ν0; q̇]ᵀ M [ν0; q̇]`.

use nalgebra::{DMatrix, Matrix3, RealField, Vector3};

use super::tree::{Motion, Tree};

/// The scalars the kinematics runs on: `f64` and `num_dual::Dual64`.
pub(crate) trait Real: RealField + Copy {}
impl<T: RealField + Copy> Real for T {}

/// An `f64` constant as a `T`.
#[inline]
pub(crate) fn cst<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// URDF rotation: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub(crate) fn rpy_matrix(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    rot_z(yaw) * rot_y(pitch) * rot_x(roll)
}

/// Elementary rotation about x.
pub(crate) fn rot_x<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = (a.sin(), a.cos());
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(l, o, o, o, c, -s, o, s, c)
}

/// Elementary rotation about y.
pub(crate) fn rot_y<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = (a.sin(), a.cos());
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, o, s, o, l, o, -s, o, c)
}

/// Elementary rotation about z.
pub(crate) fn rot_z<T: Real>(a: T) -> Matrix3<T> {
    let (s, c) = (a.sin(), a.cos());
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, -s, o, s, c, o, o, o, l)
}

/// Skew matrix: `skew(a) b = a × b`.
pub(crate) fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let o = T::zero();
    Matrix3::new(o, -a.z, a.y, a.z, o, -a.x, -a.y, a.x, o)
}

// Small fixed-size products written out by hand: the same arithmetic as nalgebra's
// operators, but several times faster in unoptimised (test) builds.

/// `a · b`.
#[inline]
pub(crate) fn dot3<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> T {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// `a × b`.
#[inline]
pub(crate) fn cross3<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `A b`.
#[inline]
pub(crate) fn mv3<T: Real>(a: &Matrix3<T>, b: &Vector3<T>) -> Vector3<T> {
    let m = a.as_slice(); // column-major
    Vector3::new(
        m[0] * b.x + m[3] * b.y + m[6] * b.z,
        m[1] * b.x + m[4] * b.y + m[7] * b.z,
        m[2] * b.x + m[5] * b.y + m[8] * b.z,
    )
}

/// `A B`.
#[inline]
pub(crate) fn mm3<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let (x, y) = (a.as_slice(), b.as_slice()); // column-major
    let mut out = [T::zero(); 9];
    for j in 0..3 {
        for i in 0..3 {
            out[3 * j + i] = x[i] * y[3 * j] + x[3 + i] * y[3 * j + 1] + x[6 + i] * y[3 * j + 2];
        }
    }
    Matrix3::from_column_slice(&out)
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues).
pub(crate) fn axis_angle<T: Real>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = (angle.sin(), angle.cos());
    let k = skew(axis);
    let v = T::one() - c;
    Matrix3::from_fn(|i, j| {
        let diag = if i == j { c } else { T::zero() };
        diag + k[(i, j)] * s + axis[i] * axis[j] * v
    })
}

/// Positions and orientations of everything, in the base frame, at one configuration.
#[derive(Debug, Clone)]
pub(crate) struct Kinematics<T: Real> {
    /// Orientation of each link frame (columns: link axes in base coordinates).
    pub rot: Vec<Matrix3<T>>,
    /// Origin of each link frame.
    pub pos: Vec<Vector3<T>>,
    /// COM of each link.
    pub com: Vec<Vector3<T>>,
    /// Inertia of each link about its COM, in base-frame axes.
    pub inertia: Vec<Matrix3<T>>,
    /// Unit axis of each movable coordinate.
    pub axis: Vec<Vector3<T>>,
    /// Origin of each movable joint's frame (a point on a revolute axis).
    pub point: Vec<Vector3<T>>,
}

/// Forward kinematics at joint coordinates `q` (one per movable joint, coordinate order).
pub(crate) fn forward_kinematics<T: Real>(tree: &Tree, q: &[T]) -> Kinematics<T> {
    assert_eq!(q.len(), tree.n_joints(), "joint coordinate vector length");
    let nb = tree.bodies.len();
    let nj = tree.n_joints();
    let mut kin = Kinematics {
        rot: Vec::with_capacity(nb),
        pos: Vec::with_capacity(nb),
        com: Vec::with_capacity(nb),
        inertia: Vec::with_capacity(nb),
        axis: vec![Vector3::zeros(); nj],
        point: vec![Vector3::zeros(); nj],
    };
    for body in &tree.bodies {
        let (rot, pos) = match body.parent {
            None => (Matrix3::identity(), Vector3::zeros()),
            Some(p) => {
                let r_joint = mm3(&kin.rot[p], &body.origin_rot.map(cst::<T>));
                let p_joint = kin.pos[p] + mv3(&kin.rot[p], &body.origin_pos.map(cst::<T>));
                let axis_local = body.axis.map(cst::<T>);
                match (body.motion, body.coord) {
                    (Motion::Fixed, _) => (r_joint, p_joint),
                    (Motion::Revolute, Some(c)) => {
                        kin.axis[c] = mv3(&r_joint, &axis_local);
                        kin.point[c] = p_joint;
                        (mm3(&r_joint, &axis_angle(&axis_local, q[c])), p_joint)
                    }
                    (Motion::Prismatic, Some(c)) => {
                        let a = mv3(&r_joint, &axis_local);
                        kin.axis[c] = a;
                        kin.point[c] = p_joint;
                        (r_joint, p_joint + a * q[c])
                    }
                    _ => unreachable!("movable joint without a coordinate"),
                }
            }
        };
        kin.com.push(pos + mv3(&rot, &body.com.map(cst::<T>)));
        kin.inertia.push(mm3(
            &mm3(&rot, &body.inertia.map(cst::<T>)),
            &rot.transpose(),
        ));
        kin.rot.push(rot);
        kin.pos.push(pos);
    }
    kin
}

/// The nonzero Jacobian columns of body `k`: `(column, ∂v_c/∂ẋ_col, ∂ω/∂ẋ_col)` with the
/// columns of `[v0 (3), ω0 (3), q̇ (n)]`, all in base-frame coordinates (`v_c` is the COM
/// velocity). The six base columns come first, then the joints on the path to `k`.
pub(crate) fn body_columns<T: Real>(
    tree: &Tree,
    kin: &Kinematics<T>,
    k: usize,
) -> Vec<(usize, Vector3<T>, Vector3<T>)> {
    let c = kin.com[k];
    let mut cols = Vec::with_capacity(6 + tree.bodies[k].path_coords.len());
    let units = [Vector3::<T>::x(), Vector3::<T>::y(), Vector3::<T>::z()];
    // v_c = v0 + ω0 × c
    for (i, e) in units.iter().enumerate() {
        cols.push((i, *e, Vector3::zeros()));
    }
    for (i, e) in units.iter().enumerate() {
        cols.push((3 + i, cross3(e, &c), *e));
    }
    for &coord in &tree.bodies[k].path_coords {
        let a = kin.axis[coord];
        let col = 6 + coord;
        match tree.bodies[tree.coord_body[coord]].motion {
            Motion::Revolute => cols.push((col, cross3(&a, &(c - kin.point[coord])), a)),
            Motion::Prismatic => cols.push((col, a, Vector3::zeros())),
            Motion::Fixed => unreachable!("movable coordinate on a fixed joint"),
        }
    }
    cols
}

/// The locked mass matrix `M(q)`, `(6+n)×(6+n)`, for base twist + joint rates:
/// `M = Σ_k m_k J_vᵀ J_v + J_ωᵀ I_k J_ω`.
pub(crate) fn locked_mass_matrix<T: Real>(tree: &Tree, kin: &Kinematics<T>) -> DMatrix<T> {
    let n = 6 + tree.n_joints();
    let mut m = DMatrix::<T>::zeros(n, n);
    for (k, body) in tree.bodies.iter().enumerate() {
        let mass = cst::<T>(body.mass);
        let inertia = kin.inertia[k];
        let cols = body_columns(tree, kin, k);
        let iw: Vec<Vector3<T>> = cols.iter().map(|(_, _, w)| mv3(&inertia, w)).collect();
        for (a, (ca, va, wa)) in cols.iter().enumerate() {
            for (b, (cb, vb, _)) in cols.iter().enumerate().skip(a) {
                let x = dot3(va, vb) * mass + dot3(wa, &iw[b]);
                m[(*ca, *cb)] += x;
                if a != b {
                    m[(*cb, *ca)] += x;
                }
            }
        }
    }
    m
}

/// Schur complement of the leading `nb×nb` block: `D − Bᵀ A⁻¹ B` for `m = [[A, B], [Bᵀ, D]]`.
/// `None` if `A` is not positive definite.
pub(crate) fn schur_complement<T: Real>(m: &DMatrix<T>, nb: usize) -> Option<DMatrix<T>> {
    let n = m.nrows();
    let a = m.view((0, 0), (nb, nb)).clone_owned();
    let b = m.view((0, nb), (nb, n - nb)).clone_owned();
    let d = m.view((nb, nb), (n - nb, n - nb)).clone_owned();
    let chol = a.cholesky()?;
    let x = chol.solve(&b);
    let s = d - b.transpose() * x;
    // exact symmetry (the two triangles differ by rounding only)
    Some((&s + s.transpose()) * cst::<T>(0.5))
}
